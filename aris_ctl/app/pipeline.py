"""One function per CLI command: config -> models -> design -> synthesis -> analysis -> report.

The CLI only parses arguments, calls one of these and prints what they return.
"""

from __future__ import annotations

import math
from pathlib import Path

from ..config import load_config
from ..core.errors import ConfigError
from ..core.signals import from_ct_list
from ..models import build_model_with_info
from ..models.summary import model_meta, save_model, summary_of

_last = {}


def last_config():
    """The config loaded by the last pipeline call (for printing its warnings)."""
    return _last.get("config")


def load(path: str | Path):
    config = load_config(path)
    _last["config"] = config
    return config


def build_and_save_model(config_path, output=None, states=None):
    """``build-model``: load, build, optionally save; return (StateSpace, summary dict)."""
    from ..core.io import check_outputs

    check_outputs(files=[("-o", output)], inputs=[("CONFIG", config_path)])
    config = load(config_path)
    sys, info = build_model_with_info(config, states)
    if output is not None:
        save_model(output, sys, model_meta(config, info))
    summary = summary_of(sys.A, from_ct_list(sys.state_labels), from_ct_list(sys.input_labels),
                         from_ct_list(sys.output_labels))
    return sys, {"name": config.name, **summary, "actuation": info.actuation}


def _controller_path_meta(config, method: str, plant_file: str | None) -> dict:
    from ..config import config_meta

    meta = {"kind": "controller", "method": method}
    if config is not None:
        meta.update(config_name=config.name, config_sha256=config_meta(config)["sha256"])
        if config.design:
            meta["design"] = config.design  # the weights, shown in the report's design summary
    if plant_file:
        meta["plant_file"] = str(plant_file)
    return meta


def plant_path_for(controller_path) -> Path:
    """``K.npz`` -> ``K.plant.npz`` (the generalized plant written next to a controller)."""
    p = Path(controller_path)
    return p.with_name(p.stem + ".plant.npz")


def synthesize_and_save(method: str, config_path=None, plant_path=None, output=None,
                        **options):
    """``synthesize``: config or plant file -> controller file (+ plant file); return result.

    Nothing is written unless the synthesis succeeds with a stable closed loop (or
    ``allow_unstable``).
    """
    from ..core.io import check_outputs, manifest_path_for
    from ..design.plant import load_plant
    from ..synthesis.common import synthesize, synthesize_from_config

    if (config_path is None) == (plant_path is None):
        raise ConfigError("", "give either a CONFIG or --plant P.npz (not both)")
    if output is not None:
        plant_file = [("-o (its plant file)", plant_path_for(output))] if config_path else []
        check_outputs(files=[("-o", output), *plant_file,
                             ("-o (its manifest)", manifest_path_for(output))],
                      inputs=[("CONFIG", config_path), ("--plant", plant_path)])
    options = {k: v for k, v in options.items() if v is not None}
    config = None
    if plant_path is not None:
        plant = load_plant(plant_path)
        result = synthesize(method, plant, **options)
    else:
        config = load(config_path)
        model = build_model_with_info(config)[0]
        result, plant = synthesize_from_config(method, config, model, **options)
        result.info["verdict"] = _verdict(config, model, result.controller)
    if output is not None:
        _publish_controller(output, result, plant if config is not None else None, config,
                            method, plant_path)
    return result


def _publish_controller(output, result, plant, config, method, plant_path) -> None:
    """K.npz (and K.plant.npz) as one set with ``K.manifest.json``: both or neither."""
    from ..config import config_meta
    from ..core.io import manifest_path_for, publish_set
    from ..design.plant import save_plant
    from ..synthesis.common import save_controller

    output = Path(output)
    targets = [output] + ([plant_path_for(output)] if plant is not None else [])
    info = {"method": method}
    if config is not None:
        info.update(config_name=config.name, config_sha256=config_meta(config)["sha256"])
    with publish_set(targets, manifest_path_for(output), info) as files:
        if plant is not None:
            save_plant(plant, files.stage(targets[1]),
                       meta=_controller_path_meta(config, method, None))
        save_controller(files.stage(output), result, meta=_controller_path_meta(
            config, method, targets[1] if plant is not None else plant_path))


def _verdict(config, model, controller) -> dict:
    """The config's requirements judged on a new controller (what ``check`` would say)."""
    from ..analysis.check import run_check

    result = run_check(config, model, controller)
    return {"meets_requirements": result.ok, "failures": result.failure_lines()}


def load_controller_for(config, controller_path, option: str = "--controller") -> dict:
    """A controller file, refused when it was synthesized from another config.

    The controller's ``meta`` names the config it came from (``config_name``,
    ``config_sha256``); a controller of another config (a MIM controller judged on ARIS) has
    signals that may even match by name, so the name is compared, not only the signals. An
    edited copy of the same config (same name, other hash) is accepted: that is re-checking
    a design against changed requirements.

    Raises
    ------
    ConfigError
        Naming the option, the file and both configs.
    """
    from ..core.io import load_npz

    controller = load_npz(controller_path, required=("A", "B", "C", "D", "input_names",
                                                     "output_names"))
    made_from = (controller.get("meta") or {}).get("config_name")
    if made_from is not None and made_from != config.name:
        raise ConfigError(option, f"{controller_path} was synthesized from config "
                          f"{made_from!r}, not from {config.name!r} (its signals and "
                          "requirements belong to that config)")
    return controller


def load_model_and_controller(config_path, controller_path):
    config = load(config_path)
    controller = load_controller_for(config, controller_path)
    model = build_model_with_info(config)[0]
    return config, model, controller


def check(config_path, controller_path, discrete: bool = False):
    """``check``: closed-loop stability and every configured requirement.

    A controller file with ``dt`` is judged on the sampled-data loop; ``discrete=True``
    (``--discrete``) requires such a file.
    """
    from ..analysis.check import run_check
    from ..core.errors import ConfigError

    config, model, controller = load_model_and_controller(config_path, controller_path)
    if discrete and "dt" not in controller:
        raise ConfigError("--discrete", f"{controller_path} has no 'dt' (a continuous "
                          "controller); export it first or use --controller")
    return run_check(config, model, controller)


def report(config_path, controller_path, out_pdf, png_dir=None, summary_json=None,
           compare=()):
    """``report``: the PDF, one PNG per figure and summary.json (+ an overlay of ``compare``)."""
    from ..core.errors import ConfigError
    from ..core.io import check_outputs
    from ..report.pdf import write_report

    out_pdf = Path(out_pdf)
    png = Path(png_dir) if png_dir else out_pdf.with_name(out_pdf.stem + "_png")
    inputs = [("CONFIG", config_path), ("--controller", controller_path)] + [
        ("--compare", c) for c in compare]
    check_outputs(files=[("-o", out_pdf), ("--summary", Path(summary_json) if summary_json
                                            else png / "summary.json")],
                  folders=[("--png-dir", png)], inputs=inputs)
    config, model, controller = load_model_and_controller(config_path, controller_path)
    if "dt" in controller:
        raise ConfigError("--controller", f"{controller_path} is discrete (dt); the report "
                          "draws continuous designs: judge it with check --discrete")
    others = []
    for path in compare:
        k = load_controller_for(config, path, "--compare")
        others.append(((k.get("meta") or {}).get("method", Path(path).stem), k))
    return write_report(config, model, controller, controller.get("meta"), out_pdf,
                        png_dir=png_dir, summary_json=summary_json, compare=others)


def _override_si(text, dimension: str, option: str):
    """A command-line quantity ('0.1 Hz', '3 lbf'; bare numbers in SI) in SI."""
    if text is None:
        return None
    from ..core.errors import ConfigError
    from ..core.units import to_si

    try:
        value = float(text)
    except ValueError:
        value = text
    try:
        si = to_si(value, dimension)
    except ValueError as exc:
        raise ConfigError(option, str(exc), text) from None
    if option != "--amplitude" and not si > 0:
        raise ConfigError(option, "must be positive", text)
    return si


def simulate(config_path, scenario_name=None, nonlinear=True, amplitude=None, frequency=None,
             duration=None):
    """``simulate``: a scenario on the linear model and (optionally) the nonlinear model.

    ``amplitude``, ``frequency`` and ``duration`` override the scenario; they are strings
    with units (the amplitude's dimension follows the scenario kind) or SI numbers.
    Returns (config, scenario, runs) with runs a dict label -> TimeResponse. The nonlinear
    model has the same physics as the linear one (for ARIS the assemblies: arms, pushrods,
    springs and the coil pair on the arm, :mod:`aris_ctl.models.assembly_chain`), so the two
    are compared directly, current inputs (``sine_current``) included. The sympy derivation
    is cached on disk (:mod:`aris_ctl.models.derivation_cache`).
    """
    from ..analysis.scenario_response import run_linear_scenario
    from ..config.sections.scenarios import AMPLITUDE_DIMENSION, scenario_of

    config = load(config_path)
    kind = scenario_of(config, scenario_name).kind
    scenario = scenario_of(
        config, scenario_name,
        amplitude=_override_si(amplitude, AMPLITUDE_DIMENSION[kind], "--amplitude"),
        frequency=_override_si(frequency, "frequency", "--frequency"),
        duration=_override_si(duration, "time", "--duration"))
    runs = {"linear": run_linear_scenario(config, scenario)}
    if nonlinear:
        from ..models.symbolic import run_nonlinear_scenario

        runs["nonlinear"] = run_nonlinear_scenario(config, scenario,
                                                   runs["linear"].natural_frequency)
    return config, scenario, runs


def simulate_closed_loop(config_path, controller_path, scenario_name=None):
    """``simulate --controller``: the scenario on the closed loop, linear and with currents
    saturated at ``requirements.budgets.current_limit`` (when one is configured)."""
    from ..analysis.scenario_response import ScenarioPlant
    from ..analysis.timedomain import closed_loop_run, saturated_run
    from ..config.sections.requirements import parse_requirements
    from ..config.sections.scenarios import scenario_of
    from ..core.errors import ConfigError

    config, model, controller = load_model_and_controller(config_path, controller_path)
    from ..analysis.closed_loop import close_loop
    from ..models import second_order

    scenario = scenario_of(config, scenario_name)
    limit = parse_requirements(config).budgets.current_limit
    so = second_order(config)
    closed = close_loop(model, controller)
    plant = ScenarioPlant(closed, so.flotor_mass, so.flotor_inertia, so.mass, so.stiffness)
    runs = {"closed loop (linear)": closed_loop_run(closed, plant, scenario, limit)}
    if limit is not None:
        try:
            runs[f"currents saturated at {limit:g} A"] = saturated_run(model, controller, plant,
                                                                       scenario, limit)
        except ValueError as exc:
            raise ConfigError("controller", str(exc)) from None
    return config, scenario, runs


def _write_csv(path, header, data) -> None:
    import numpy as np

    with open(path, "w") as handle:
        np.savetxt(handle, data, delimiter=",", header=",".join(header), comments="")


def _slug(label: str) -> str:
    from ..core.io import safe_filename

    slug = "".join(c if c.isalnum() else "_" for c in label).strip("_").replace("__", "_")
    return safe_filename(slug)


def _publish_simulation(out_dir, config, set_name: str, tables: dict, figure) -> list[str]:
    """CSV tables (name -> (header, data)) and one PNG as one set in ``out_dir``.

    File names come from the scenario (checked at config load) through
    :func:`aris_ctl.core.io.safe_filename`, so nothing is written outside ``out_dir``.
    """
    from ..config import config_meta
    from ..core.io import check_outputs, publish_set, safe_filename

    out = Path(out_dir)
    stem = safe_filename(set_name)
    csvs = {out / f"{safe_filename(name)}.csv": table for name, table in tables.items()}
    png = out / f"{stem}.png"
    check_outputs(files=[(str(p), p) for p in [*csvs, png]], folders=[("-o", out)],
                  inputs=[("CONFIG", config_meta(config)["source"])])
    info = {"config_name": config.name, "config_sha256": config_meta(config)["sha256"]}
    with publish_set([*csvs, png], out / f"{stem}.manifest.json", info) as files:
        for path, (header, data) in csvs.items():
            _write_csv(files.stage(path), header, data)
        figure.savefig(files.stage(png), format="png", dpi=110)
    return [str(p) for p in [*csvs, png]]


def write_closed_loop_simulation(out_dir, config, scenario, runs) -> dict:
    """CSV per run (time, rel_pos, rel_rot, currents) and one PNG; returns the summary."""
    import numpy as np

    from ..config.sections.requirements import parse_requirements
    from ..report.figures import budget_runs_figure

    tables, peaks = {}, {}
    for label, run in runs.items():
        header = ["t"] + [f"rel_pos.{a}" for a in "xyz"] + [f"rel_rot.{a}" for a in "xyz"] + [
            c.replace(":", ".") for c in run.coil_names]
        data = np.column_stack([run.time, run.displacement, run.rotation, run.currents])
        tables[f"{scenario.name}_{_slug(label)}"] = (header, data)
        peaks[label] = {"rel_pos_m": run.peak_displacement, "rel_rot_rad": run.peak_rotation,
                        "current_a": run.peak_current, "coil": run.peak_current_coil,
                        "saturated_fraction": run.saturated_fraction}
    b = parse_requirements(config).budgets
    fig = budget_runs_figure(list(runs.values()), b.rattlespace, b.current_limit)
    fig.suptitle(f"{config.name}: scenario {scenario.name}, closed loop "
                 "(" + ", ".join(runs) + ")", fontsize=12, weight="bold")
    files = _publish_simulation(out_dir, config, f"{scenario.name}_closed_loop", tables, fig)
    return {"scenario": scenario.name, "kind": scenario.kind, "peaks": peaks, "files": files}


def write_simulation(out_dir, config, scenario, runs) -> dict:
    """CSV per run and one PNG; returns the JSON summary (peaks, differences, files)."""
    from ..report.simplot import scenario_figure

    tables = {f"{scenario.name}_{_slug(label)}": run.columns() for label, run in runs.items()}
    fig = scenario_figure(runs, f"{config.name}: scenario {scenario.name} ({scenario.kind})")
    files = _publish_simulation(out_dir, config, scenario.name, tables, fig)
    return {**simulation_summary(scenario, runs), "files": files}


def simulation_summary(scenario, runs) -> dict:
    import numpy as np

    summary = {"scenario": scenario.name, "kind": scenario.kind,
               "peaks": {k: float(np.max(np.abs(r.response))) for k, r in runs.items()}}
    if "nonlinear" in runs:
        ref_label = "linear"
        ref = runs[ref_label].response
        diff = np.max(np.abs(runs["nonlinear"].response - ref))
        summary["nonlinear_vs_linear"] = {"reference": ref_label,
                                          "max_abs_difference": float(diff),
                                          "max_relative_difference":
                                          float(diff / max(np.max(np.abs(ref)), 1e-300))}
    return summary


def robustness(config_path, controller_path, out_dir=None, performance: bool = True) -> dict:
    """``robustness``: mu analysis of the loop over the config's ``uncertainty:`` section.

    With ``performance``, the worst-case transmissibility of every isolation axis at 0.01, 0.1, 1
    and 10 Hz against the isolation requirement (robust performance) too. With ``out_dir``:
    ``robustness.json`` and ``mu.png`` published there as one set
    (``robustness.manifest.json``).
    """
    import json

    from ..analysis.robustness import robust_stability
    from ..config import config_meta
    from ..config.sections.uncertainty import parse_uncertainty
    from ..core.errors import ConfigError
    from ..core.io import check_outputs, publish_set
    from ..design.uncertainty import uncertain_model

    out = Path(out_dir) if out_dir is not None else None
    targets = [out / "robustness.json", out / "mu.png"] if out is not None else []
    check_outputs(files=[(str(t), t) for t in targets], folders=[("-o", out)],
                  inputs=[("CONFIG", config_path), ("--controller", controller_path)])
    config = load(config_path)   # the uncertain model rebuilds the model itself
    controller = load_controller_for(config, controller_path)
    spec = parse_uncertainty(config)
    if spec is None:
        raise ConfigError("uncertainty", f"{config_path} has no uncertainty: section "
                          "(the ranges to analyse)")
    um = uncertain_model(config, spec)
    result = robust_stability(um, controller, config)
    summary = {"config": config.name, "source": spec.source,
               "blocks": [{"name": n, "size": s, "kind": k} for n, s, k in um.blocks],
               "robust_stability": result.to_dict(), "passed": result.robustly_stable}
    if performance and result.robustly_stable:
        from ..analysis.robustness import robust_isolation, robust_performance_summary
        from ..config.sections.requirements import parse_requirements

        cases = robust_isolation(um, controller, parse_requirements(config).isolation)
        summary["robust_performance"] = robust_performance_summary(cases)
        summary["passed"] = summary["passed"] and summary["robust_performance"]["passed"]
    if out is not None:
        from ..report.robustplot import mu_figure

        summary["files"] = [str(t) for t in targets]
        info = {"config_name": config.name, "config_sha256": config_meta(config)["sha256"]}
        with publish_set(targets, out / "robustness.manifest.json", info) as files:
            with open(files.stage(targets[0]), "w") as handle:
                json.dump(summary, handle, indent=2, default=float)
            mu_figure(result, config.name).savefig(files.stage(targets[1]), format="png",
                                                    dpi=110)
    return summary


def export(controller_path, out_dir, rate=None, order=None, method=None, prewarp=None,
           config_path=None):
    """``export``: reduce, discretize, (check), write the flight file set; return a summary.

    Nothing is written when the inputs are bad or ``--order auto`` finds no passing order.
    The output folder may not be, or contain, an input file.
    """
    import hashlib

    import numpy as np

    from ..core.errors import ConfigError
    from ..core.io import load_npz, named_statespace
    from ..digital.discretize import check_rate
    from ..digital.export import file_set, precision_report, publish, refuse_overlap
    from ..digital.flight import flight_controller, parse_order
    from ..digital.sections import controller_sections

    refuse_overlap(out_dir, [controller_path, config_path])
    order = parse_order(order)
    data = load_npz(controller_path, required=("A", "B", "C", "D", "input_names",
                                               "output_names"))
    k = named_statespace(data, "controller")
    if k.isdtime(strict=True):
        raise ConfigError("controller", f"{controller_path} is already discrete (dt = "
                          f"{k.dt:g} s); export a continuous controller")
    config = model = None
    spec = None
    if config_path is not None:
        from ..config.sections.controller import parse_controller

        config = load(config_path)
        model = build_model_with_info(config)[0]
        spec = parse_controller(config)
    if rate is None and spec is None:
        raise ConfigError("--rate", "required (or give --config for controller.sample_rate)")
    rate = check_rate(rate) if rate is not None else spec.sample_rate_hz
    method = method or (spec.discretization if spec else "tustin")
    if prewarp is None and spec is not None and spec.prewarp and method == "tustin":
        prewarp = spec.prewarp / (2 * np.pi)
    fc = flight_controller(k, rate, order, method, prewarp, config, model)
    if order == "auto" and not fc.check.ok:
        return _export_summary(fc, controller_path, config, None, {}, written=False)
    sections = controller_sections(fc.discrete)
    precision = precision_report(fc.discrete, sections)
    if model is not None:
        precision.update(_float_loop(model, fc, spec))
    src = open(controller_path, "rb").read()
    meta = {**{kk: v for kk, v in (data.get("meta") or {}).items()
               if kk in ("method", "config_name", "config_sha256", "design")},
            "kind": "controller", "discrete": True,
            "source_file": str(controller_path),
            "source_sha256": hashlib.sha256(src).hexdigest()}
    summary = _export_summary(fc, controller_path, config, precision, meta, written=True)
    meta["export"] = summary
    files = publish(out_dir, file_set(fc.discrete, sections, meta,
                                      f"{Path(controller_path).name} at {rate:g} Hz"))
    summary["files"] = files
    return summary


def _float_loop(model, fc, spec) -> dict:
    """Stability of the sampled loop with single-precision state-space coefficients."""
    from ..analysis.sampled_loop import sampled_loop
    from ..digital.export import rounded

    amp = spec.amplifier_bandwidth / (2 * math.pi) if spec.amplifier_bandwidth else None
    delay = spec.computational_delay if spec.computational_delay is not None else fc.discrete.dt
    from ..analysis.check import anti_alias_of

    zmax = sampled_loop(model, rounded(fc.discrete), delay, amp,
                        anti_alias_of(spec)).max_abs_pole()
    return {"float_loop_max_abs_pole": zmax, "float_loop_stable": bool(zmax < 1.0)}


def _export_summary(fc, controller_path, config, precision, meta, written) -> dict:
    red = fc.reduction
    out = {"source": str(controller_path), "rate_hz": fc.rate_hz, "method": fc.method,
           "prewarp_hz": fc.prewarp_hz, "order": red.order, "full_order": red.full_order,
           "unstable_states_kept": red.unstable_states,
           "hankel_singular_values": [float(v) for v in red.hsv],
           "error_bound_inf": red.bound, "error_inf": red.error_inf,
           "error_peak_hz": red.error_hz, "controller_norm_inf": red.norm_inf,
           "orders_searched": [[int(o), bool(p)] for o, p in fc.searched],
           "written": written}
    if config is not None:
        out["config"] = config.name
        out["isolation_lost_db"] = {f"{f:g} Hz": v for f, v in fc.isolation_lost_db.items()}
        out["check_passed"] = bool(fc.check.ok)
        out["check_failures"] = fc.check.failure_lines()
    if precision is not None:
        out["precision"] = precision
    return out


# --------------------------------------------------------------------------- batch studies
def _write_png(path, fig, dpi: int = 110) -> str:
    """One figure as a PNG, written atomically (study folders stream their table, so their
    figures are single files, not a published set)."""
    import io as _io

    from ..core.io import atomic_write

    buf = _io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    with atomic_write(path) as handle:
        handle.write(buf.getvalue())
    return str(path)


def _study_dir(out_dir, key: str, inputs) -> Path:
    """The output folder: not an input, and any table in it is of this very study."""
    from ..batch.engine import read_results, table_dir
    from ..core.errors import ConfigError

    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ConfigError("-o", "expected a folder, not an existing file", str(out))
    for p in inputs:
        if p is not None and Path(p).resolve() in (out.resolve(), table_dir(out).resolve()):
            raise ConfigError("-o", "the output folder would overwrite an input", str(out))
    table = read_results(out)
    if table is not None:
        other = set(table.column("study_key").to_pylist()) - {key}
        if other:
            raise ConfigError("-o", f"{table_dir(out)} holds the results of another study "
                              "(different config, controller, seed, sampling or grid); "
                              "give a new folder", str(out))
    return out


def _write_json(path, data) -> str:
    import json

    from ..core.io import atomic_write

    with atomic_write(path, "w") as fh:
        json.dump(data, fh, indent=2, default=float)
        fh.write("\n")
    return str(path)


def montecarlo(config_path, controller_path, out_dir, samples: int, seed: int = 0,
               lhs: bool = False, workers: int = 2, scheduler: str | None = None,
               checks: str = "light", chunk_size: int | None = None, progress: bool = True,
               client=None) -> dict:
    """``montecarlo``: sample the uncertainty section, run, plot the envelope, write summary.

    Returns the summary dict (also ``DIR/summary.json``); the table is ``DIR/results.parquet``,
    the envelope ``DIR/envelope.png``.
    """
    import numpy as np

    from ..batch.engine import read_results, run_study
    from ..batch.metrics import envelope_grid
    from ..batch.montecarlo import montecarlo_study, summarize
    from ..config.loader import read_yaml
    from ..config.sections.requirements import parse_requirements
    from ..report.batch import envelope_figure, pass_rate_figure, write_pdf
    from ..synthesis.common import load_controller

    config = load(config_path)
    raw, _ = read_yaml(config_path)
    controller, _ = load_controller(controller_path)
    study = montecarlo_study(config, raw, controller, samples, seed, lhs, checks)
    out = _study_dir(out_dir, study.key, (config_path, controller_path))
    stats = run_study(study, out, workers, scheduler, chunk_size, progress, client,
                      meta={"config_sha256": study.sha256})
    table = read_results(out, study.key)
    table = table.filter(np.asarray(table.column("index").to_pylist()) < samples)
    summary = summarize(table, study, stats)
    f = envelope_grid(config)
    curves = {}
    for col in table.column_names:
        if col.startswith("T_db:"):
            good = [v for v in table.column(col).to_pylist() if v is not None]
            curves[col.removeprefix("T_db:")] = np.array(good).reshape(len(good), len(f))
    iso = parse_requirements(config).isolation
    title = (f"{config.name}: transmissibility over {table.num_rows} uncertain models\n"
             f"{summary['yield_text']}")
    fig = envelope_figure(f, curves, iso.limit_db(f) if iso.enabled else None, title)
    rates = pass_rate_figure(summary, f"{config.name}: requirements over the samples")
    summary["files"] = {"table": str(out / "results.parquet"),
                        "envelope": _write_png(out / "envelope.png", fig),
                        "pass_rates": _write_png(out / "pass_rates.png", rates),
                        "report": write_pdf(out / "report.pdf", [fig, rates])}
    summary["files"]["summary"] = str(out / "summary.json")
    _write_json(out / "summary.json", summary)
    return summary


def sweep(config_path, grid_path, out_dir, method: str | None = None,
          n_random: int | None = None, seed: int = 0, workers: int = 2,
          scheduler: str | None = None, checks: str = "light", chunk_size: int | None = None,
          progress: bool = True, client=None) -> dict:
    """``sweep``: synthesize and check every grid point; Pareto plot and non-dominated configs.

    Every path and value of the grid is validated before any point runs.
    """
    import numpy as np

    from ..batch.engine import read_results, run_study, to_numpy
    from ..batch.sweep import pareto_front, sweep_study, write_pareto_configs
    from ..report.batch import pareto_figure, write_pdf

    study = sweep_study(config_path, grid_path, method, n_random, seed, checks)
    out = _study_dir(out_dir, study.key, (config_path, grid_path))
    stats = run_study(study, out, workers, scheduler, chunk_size, progress, client,
                      meta={"config_sha256": study.sha256})
    table = read_results(out, study.key)
    x, y = to_numpy(table, "isolation_1hz_db"), to_numpy(table, "rattlespace_3sigma_m")
    ok = np.array([e is None for e in table.column("error").to_pylist()])
    passed = np.array(table.column("passed").to_pylist(), bool)
    front = pareto_front(np.where(ok, x, np.nan), np.where(ok, y, np.nan))
    front_ok = pareto_front(np.where(passed, x, np.nan), np.where(passed, y, np.nan))
    index = table.column("index").to_pylist()
    fig = pareto_figure(x, y, front, passed, index,
                        f"{Path(config_path).name}: {len(index)} designs, "
                        f"{int(front.sum())} non-dominated, {int(front_ok.sum())} among "
                        "those meeting every requirement", front_ok)
    files = {"table": str(out / "results.parquet"),
             "pareto_plot": _write_png(out / "pareto.png", fig),
             "report": write_pdf(out / "report.pdf", [fig]),
             "pareto_configs": write_pareto_configs(study, table, front | front_ok, out)}
    rows = table.to_pylist()

    def entries(mask):
        return [{"index": index[i], "method": rows[i]["method"],
                 "isolation_1hz_db": float(x[i]), "rattlespace_3sigma_m": float(y[i]),
                 "passed": bool(passed[i]), "overrides": study.points[index[i]][1]}
                for i in np.flatnonzero(mask)]

    summary = {"config": str(config_path), "grid": str(grid_path), "study_key": study.key,
               "points": len(rows), "passed": int(passed.sum()), "errors": int((~ok).sum()),
               "first_errors": [f"point {r['index']}: {r['error']}" for r in rows
                                if r["error"]][:5],
               "pareto_axes": ["isolation_1hz_db (worst axis |T(1 Hz)|, dB)",
                               "rattlespace_3sigma_m (worst axis, m)"],
               "non_dominated": entries(front),
               "non_dominated_meeting_requirements": entries(front_ok),
               "run": stats, "files": files}
    files["summary"] = _write_json(out / "summary.json", summary)
    return summary


def tradeoff(config_path=None, plant_path=None, output=None, gammas=None, points: int = 10,
             youla_options: dict | None = None):
    """``tradeoff``: the mixed design plant (config or plant file) -> curve CSV + PNG
    (``youla_options``: per-point Youla options, e.g. ``order``, ``time_budget``)."""
    from ..core.errors import ConfigError
    from ..design.plant import load_plant
    from ..synthesis import tradeoff as tr

    if (config_path is None) == (plant_path is None):
        raise ConfigError("", "give either a CONFIG or --plant P.npz (not both)")
    if plant_path is not None:
        plant = load_plant(plant_path)
    else:
        plant = _mixed_design_plant(load(config_path))
    rows, info = tr.tradeoff_curve(plant, gammas=gammas, points=points,
                                   youla_options=youla_options)
    tr.write_csv(rows, output)
    png = Path(output).with_suffix(".png")
    tr.figure(rows, info).savefig(png, dpi=120)
    return rows, {**info, "csv": str(output), "png": str(png)}


def _mixed_design_plant(config):
    """The generalized plant ``synthesize mixed CONFIG`` designs on."""
    from ..config.sections.design import parse_design
    from ..design.generalized import design_from_config
    from ..synthesis.common import _design_model

    model = build_model_with_info(config)[0]
    spec = parse_design(getattr(config, "design", None))
    return design_from_config(config, _design_model(config, model, spec))
