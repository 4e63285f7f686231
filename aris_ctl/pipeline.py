"""One function per CLI command: config -> models -> design -> synthesis -> analysis -> report.

The CLI only parses arguments, calls one of these and prints what they return.
"""

from __future__ import annotations

from pathlib import Path

from .config import load_config
from .models import build_model_with_info
from .models.summary import model_meta, save_model, summary_of
from .signals import from_ct_list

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
    config = load(config_path)
    sys, info = build_model_with_info(config, states)
    if output is not None:
        save_model(output, sys, model_meta(config, info))
    summary = summary_of(sys.A, from_ct_list(sys.state_labels), from_ct_list(sys.input_labels),
                         from_ct_list(sys.output_labels))
    return sys, {"name": config.name, **summary, "actuation": info.actuation}


def _controller_path_meta(config, method: str, plant_file: str | None) -> dict:
    from .config import config_meta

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
    from .design.plant import load_plant, save_plant
    from .errors import ConfigError
    from .synthesis.common import save_controller, synthesize, synthesize_from_config

    if (config_path is None) == (plant_path is None):
        raise ConfigError("", "give either a CONFIG or --plant P.npz (not both)")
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
        written_plant = None
        if config is not None:
            written_plant = plant_path_for(output)
            save_plant(plant, written_plant, meta=_controller_path_meta(config, method, None))
        save_controller(output, result, meta=_controller_path_meta(config, method,
                                                                   written_plant or plant_path))
    return result


def _verdict(config, model, controller) -> dict:
    """The config's requirements judged on a new controller (what ``check`` would say)."""
    from .analysis.check import run_check

    result = run_check(config, model, controller)
    return {"meets_requirements": result.ok, "failures": result.failure_lines()}


def load_model_and_controller(config_path, controller_path):
    from .io import load_npz

    config = load(config_path)
    model = build_model_with_info(config)[0]
    controller = load_npz(controller_path, required=("A", "B", "C", "D", "input_names",
                                                     "output_names"))
    return config, model, controller


def check(config_path, controller_path):
    """``check``: closed-loop stability and every configured requirement."""
    from .analysis.check import run_check

    config, model, controller = load_model_and_controller(config_path, controller_path)
    return run_check(config, model, controller)


def report(config_path, controller_path, out_pdf, png_dir=None, summary_json=None,
           compare=()):
    """``report``: the PDF, one PNG per figure and summary.json (+ an overlay of ``compare``)."""
    from .io import load_npz
    from .report.pdf import write_report

    config, model, controller = load_model_and_controller(config_path, controller_path)
    others = []
    for path in compare:
        k = load_npz(path, required=("A", "B", "C", "D", "input_names", "output_names"))
        others.append(((k.get("meta") or {}).get("method", Path(path).stem), k))
    return write_report(config, model, controller, controller.get("meta"), out_pdf,
                        png_dir=png_dir, summary_json=summary_json, compare=others)


def _override_si(text, dimension: str, option: str):
    """A command-line quantity ('0.1 Hz', '3 lbf'; bare numbers in SI) in SI."""
    if text is None:
        return None
    from .errors import ConfigError
    from .units import to_si

    try:
        value = float(text)
    except ValueError:
        value = text
    try:
        return to_si(value, dimension)
    except ValueError as exc:
        raise ConfigError(option, str(exc), text) from None


def simulate(config_path, scenario_name=None, nonlinear=True, amplitude=None, frequency=None,
             duration=None):
    """``simulate``: a scenario on the linear model and (optionally) the nonlinear model.

    ``amplitude``, ``frequency`` and ``duration`` override the scenario; they are strings
    with units (the amplitude's dimension follows the scenario kind) or SI numbers.
    Returns (config, scenario, runs) with runs a dict label -> TimeResponse. For ARIS the
    nonlinear model has no assembly bodies (see :func:`aris_ctl.models.symbolic.bare_assemblies`),
    so a linear run of the same physics is added for a like-for-like comparison.
    """
    from .scenarios import AMPLITUDE_DIMENSION, run_linear_scenario, scenario_of

    config = load(config_path)
    kind = scenario_of(config, scenario_name).kind
    scenario = scenario_of(
        config, scenario_name,
        amplitude=_override_si(amplitude, AMPLITUDE_DIMENSION[kind], "--amplitude"),
        frequency=_override_si(frequency, "frequency", "--frequency"),
        duration=_override_si(duration, "time", "--duration"))
    runs = {"linear": run_linear_scenario(config, scenario)}
    if nonlinear:
        from .models.symbolic import bare_assemblies, run_nonlinear_scenario

        wn = runs["linear"].natural_frequency
        if config.system == "aris":
            runs["linear (no assemblies)"] = run_linear_scenario(bare_assemblies(config),
                                                                 scenario, wn)
        runs["nonlinear"] = run_nonlinear_scenario(config, scenario, wn)
    return config, scenario, runs


def simulate_closed_loop(config_path, controller_path, scenario_name=None):
    """``simulate --controller``: the scenario on the closed loop, linear and with currents
    saturated at ``requirements.budgets.current_limit`` (when one is configured)."""
    from .analysis.requirements import parse_requirements
    from .analysis.timedomain import closed_loop_run, saturated_run
    from .errors import ConfigError
    from .scenarios import ScenarioPlant, scenario_of

    config, model, controller = load_model_and_controller(config_path, controller_path)
    from .analysis.closed_loop import close_loop
    from .models import second_order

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


def _write_csv(path, header, data) -> str:
    import numpy as np

    from .io import atomic_write

    with atomic_write(path, "w") as handle:
        np.savetxt(handle, data, delimiter=",", header=",".join(header), comments="")
    return str(path)


def _write_png(path, fig, dpi: int = 110) -> str:
    import io as _io

    from .io import atomic_write

    buf = _io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    with atomic_write(path) as handle:
        handle.write(buf.getvalue())
    return str(path)


def _slug(label: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in label).strip("_").replace("__", "_")


def write_closed_loop_simulation(out_dir, config, scenario, runs) -> dict:
    """CSV per run (time, rel_pos, rel_rot, currents) and one PNG; returns the summary."""
    import numpy as np

    from .analysis.requirements import parse_requirements
    from .report.figures import budget_runs_figure

    out = Path(out_dir)
    files, peaks = [], {}
    for label, run in runs.items():
        header = ["t"] + [f"rel_pos.{a}" for a in "xyz"] + [f"rel_rot.{a}" for a in "xyz"] + [
            c.replace(":", ".") for c in run.coil_names]
        data = np.column_stack([run.time, run.displacement, run.rotation, run.currents])
        files.append(_write_csv(out / f"{scenario.name}_{_slug(label)}.csv", header, data))
        peaks[label] = {"rel_pos_m": run.peak_displacement, "rel_rot_rad": run.peak_rotation,
                        "current_a": run.peak_current, "coil": run.peak_current_coil,
                        "saturated_fraction": run.saturated_fraction}
    b = parse_requirements(config).budgets
    fig = budget_runs_figure(list(runs.values()), b.rattlespace, b.current_limit)
    fig.suptitle(f"{config.name}: scenario {scenario.name}, closed loop "
                 "(" + ", ".join(runs) + ")", fontsize=12, weight="bold")
    files.append(_write_png(out / f"{scenario.name}_closed_loop.png", fig))
    return {"scenario": scenario.name, "kind": scenario.kind, "peaks": peaks, "files": files}


def write_simulation(out_dir, config, scenario, runs) -> dict:
    """CSV per run and one PNG; returns the JSON summary (peaks, differences, files)."""
    from .report.simplot import scenario_figure

    out = Path(out_dir)
    files = [_write_csv(out / f"{scenario.name}_{_slug(label)}.csv", *run.columns())
             for label, run in runs.items()]
    fig = scenario_figure(runs, f"{config.name}: scenario {scenario.name} ({scenario.kind})")
    files.append(_write_png(out / f"{scenario.name}.png", fig))
    return {**simulation_summary(scenario, runs), "files": files}


def simulation_summary(scenario, runs) -> dict:
    import numpy as np

    summary = {"scenario": scenario.name, "kind": scenario.kind,
               "peaks": {k: float(np.max(np.abs(r.response))) for k, r in runs.items()}}
    if "nonlinear" in runs:
        ref_label = "linear (no assemblies)" if "linear (no assemblies)" in runs else "linear"
        ref = runs[ref_label].response
        diff = np.max(np.abs(runs["nonlinear"].response - ref))
        summary["nonlinear_vs_linear"] = {"reference": ref_label,
                                          "max_abs_difference": float(diff),
                                          "max_relative_difference":
                                          float(diff / max(np.max(np.abs(ref)), 1e-300))}
    return summary


# --------------------------------------------------------------------------- batch studies
def _study_dir(out_dir, key: str, inputs) -> Path:
    """The output folder: not an input, and any table in it is of this very study."""
    from .batch.engine import read_results, table_dir
    from .errors import ConfigError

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

    from .io import atomic_write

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

    from .analysis.requirements import parse_requirements
    from .batch.engine import read_results, run_study
    from .batch.metrics import envelope_grid
    from .batch.montecarlo import montecarlo_study, summarize
    from .config.loader import read_yaml
    from .report.batch import envelope_figure, pass_rate_figure, write_pdf
    from .synthesis.common import load_controller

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

    from .batch.engine import read_results, run_study, to_numpy
    from .batch.sweep import pareto_front, sweep_study, write_pareto_configs
    from .report.batch import pareto_figure, write_pdf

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
