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


def robustness(config_path, controller_path, out_dir=None) -> dict:
    """``robustness``: mu bounds of the loop over the config's ``uncertainty:`` section.

    With ``out_dir``: ``robustness.json`` and ``mu.png`` written there (each atomically).
    """
    import json

    from .analysis.robustness import robust_stability
    from .config.uncertainty import parse_uncertainty
    from .errors import ConfigError
    from .io import atomic_write
    from .models.uncertainty import uncertain_model

    config, _, controller = load_model_and_controller(config_path, controller_path)
    spec = parse_uncertainty(config)
    if spec is None:
        raise ConfigError("uncertainty", f"{config_path} has no uncertainty: section "
                          "(the ranges to analyse)")
    um = uncertain_model(config, spec)
    result = robust_stability(um, controller, config)
    summary = {"config": config.name, "source": spec.source,
               "blocks": [{"name": n, "size": s, "kind": k} for n, s, k in um.blocks],
               "robust_stability": result.to_dict(), "passed": result.robustly_stable}
    if out_dir is not None:
        from .report.robustplot import mu_figure

        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        summary["files"] = [_write_png(out / "mu.png", mu_figure(result, config.name)),
                            str(out / "robustness.json")]
        with atomic_write(out / "robustness.json", "w") as handle:
            json.dump(summary, handle, indent=2, default=float)
    return summary


def tradeoff(config_path=None, plant_path=None, output=None, gammas=None, points: int = 10):
    """``tradeoff``: the mixed design plant (config or plant file) -> curve CSV + PNG."""
    from .design.plant import load_plant
    from .errors import ConfigError
    from .synthesis import tradeoff as tr

    if (config_path is None) == (plant_path is None):
        raise ConfigError("", "give either a CONFIG or --plant P.npz (not both)")
    if plant_path is not None:
        plant = load_plant(plant_path)
    else:
        plant = _mixed_design_plant(load(config_path))
    rows, info = tr.tradeoff_curve(plant, gammas=gammas, points=points)
    tr.write_csv(rows, output)
    png = Path(output).with_suffix(".png")
    tr.figure(rows, info).savefig(png, dpi=120)
    return rows, {**info, "csv": str(output), "png": str(png)}


def _mixed_design_plant(config):
    """The generalized plant ``synthesize mixed CONFIG`` designs on."""
    from .config.design import parse_design
    from .design.generalized import design_from_config
    from .synthesis.common import _design_model

    model = build_model_with_info(config)[0]
    spec = parse_design(getattr(config, "design", None))
    return design_from_config(config, _design_model(config, model, spec))
