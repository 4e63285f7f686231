"""``simulate``: scenario time responses, open and closed loop, published as one file set."""

from __future__ import annotations

from pathlib import Path

from ..core.errors import ConfigError
from ..core.signals import from_ct
from .pipeline import load, load_model_and_controller


class FigureHelper:
    """The process that draws an open-loop simulation's PNG (:mod:`aris_ctl.core.helper`):
    started by :func:`simulate` once the inputs are checked (a bad input spawns nothing) when
    the nonlinear model runs, it imports matplotlib while the runs are integrated (this
    process never does) and draws the figure while the CSVs are written: ~0.5 s of a 4-5 s
    ARIS run. ``pool`` stays None on a one-CPU machine or where no process can start (the
    PNG is then drawn here). Use as a context manager.

    The closed loop draws its own: python-control has imported matplotlib there already, and
    its runs are too short to hide a helper's start (measured: no gain)."""

    def __init__(self):
        self.pool = None

    def start(self) -> None:
        from ..core.helper import start_helper
        from ..report.simplot import warm_up

        if self.pool is None:
            self.pool = start_helper(warm_up, min_cpus=2)

    def close(self) -> None:
        """Let the helper end, beside whatever this process does next."""
        from ..core.helper import dismiss

        if self.pool is not None:
            dismiss(self.pool)
            self.pool = None

    def __enter__(self) -> FigureHelper:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _override_si(text, dimension: str, option: str):
    """A command-line quantity ('0.1 Hz', '3 lbf'; bare numbers in SI) in SI."""
    if text is None:
        return None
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


def scenario_with_overrides(config, scenario_name, amplitude=None, frequency=None,
                            duration=None):
    """The config's scenario ``scenario_name`` with the command-line overrides (strings with
    units or SI numbers; the amplitude's dimension follows the scenario kind) applied.

    Raises
    ------
    ConfigError
        An override of the wrong dimension or sign, or ``--frequency`` for an impulse.
    """
    from ..config.sections.scenarios import AMPLITUDE_DIMENSION, scenario_of

    kind = scenario_of(config, scenario_name).kind
    if frequency is not None and kind.startswith("impulse"):   # not silently ignored
        raise ConfigError("--frequency", f"the scenario is an impulse ({kind}: A e^-dt, no "
                          "frequency); give it to a sine_* or base_* scenario", frequency)
    return scenario_of(
        config, scenario_name,
        amplitude=_override_si(amplitude, AMPLITUDE_DIMENSION[kind], "--amplitude"),
        frequency=_override_si(frequency, "frequency", "--frequency"),
        duration=_override_si(duration, "time", "--duration"))


def simulate(config_path, scenario_name=None, nonlinear=True, amplitude=None, frequency=None,
             duration=None, out_dir=None, helper: FigureHelper | None = None):
    """``simulate``: a scenario on the linear model and (optionally) the nonlinear model.

    ``amplitude``, ``frequency`` and ``duration`` override the scenario; they are strings
    with units (the amplitude's dimension follows the scenario kind) or SI numbers.
    Returns (config, scenario, runs) with runs a dict label -> TimeResponse. The nonlinear
    model has the same physics as the linear one (for ARIS the assemblies: arms, pushrods,
    springs and the coil pair on the arm, :mod:`aris_ctl.models.assembly_chain`), so the two
    are compared directly, current inputs (``sine_current``) included. The sympy derivation
    is cached on disk (:mod:`aris_ctl.models.derivation_cache`). With ``out_dir``, the files
    the runs will be written to are checked first (:func:`check_simulation_outputs`); then
    ``helper`` (if given) is started, with the nonlinear run only: the linear run alone
    (~1.5 s on ARIS) would end before the helper's warm-up does (measured: 1.96 s with it
    against 1.59 s without).
    """
    from ..analysis.scenario_response import run_linear_scenario

    config = load(config_path)
    scenario = scenario_with_overrides(config, scenario_name, amplitude, frequency, duration)
    if out_dir is not None:   # before the runs: they may take minutes
        labels = ["linear", "nonlinear"] if nonlinear else ["linear"]
        check_simulation_outputs(out_dir, scenario.name,
                                 [_table_name(scenario, label) for label in labels],
                                 [("CONFIG", config_path)])
    if helper is not None and nonlinear:   # a linear run alone ends before the helper is up
        helper.start()
    runs = {"linear": run_linear_scenario(config, scenario)}
    if nonlinear:
        from ..simulation.nonlinear import run_nonlinear_scenario

        runs["nonlinear"] = run_nonlinear_scenario(config, scenario,
                                                   runs["linear"].natural_frequency)
    return config, scenario, runs


def simulate_closed_loop(config_path, controller_path, scenario_name=None, out_dir=None,
                         amplitude=None, frequency=None, duration=None, nonlinear=False):
    """``simulate --controller``: the scenario on the closed loop, linear and with currents
    saturated at ``requirements.budgets.current_limit`` (when one is configured), and (with
    ``nonlinear``) the controller closed around the nonlinear model with the same clip
    (:mod:`aris_ctl.simulation.nonlinear_loop`). With ``out_dir``, the files the runs will be
    written to are checked first; ``amplitude``, ``frequency``, ``duration``: the overrides
    of :func:`scenario_with_overrides`.

    Raises
    ------
    OutOfReach
        The nonlinear run left the model's domain (the flotor on its stops): nothing written.
    """
    from ..analysis.saturated import saturated_run
    from ..analysis.scenario_response import ScenarioPlant
    from ..analysis.timedomain import closed_loop_run
    from ..config.sections.requirements import parse_requirements
    config, model, controller = load_model_and_controller(config_path, controller_path)
    from ..analysis.closed_loop import close_loop
    from ..models import second_order

    scenario = scenario_with_overrides(config, scenario_name, amplitude, frequency, duration)
    if scenario.kind == "sine_current":   # the closed loop's coils are the controller's
        raise ConfigError("--scenario", f"{scenario.name} is a sine_current scenario: it "
                          "drives the coils open loop, and with --controller the controller "
                          "drives them; expected a disturbance scenario (force, moment or base "
                          "motion), or no --controller", scenario.name)
    if nonlinear:   # before any run: a controller the nonlinear loop cannot close
        from ..analysis.systems import as_statespace
        from ..simulation.nonlinear_loop import check_measured

        check_measured(as_statespace(controller, "controller").input_labels)
    limit = parse_requirements(config).budgets.current_limit
    clipped = f"currents saturated at {limit:g} A" if limit is not None else None
    labels = ["closed loop (linear)"] + ([clipped] if clipped else []) + (
        [f"nonlinear model, {clipped}" if clipped else "nonlinear model"] if nonlinear else [])
    if out_dir is not None:
        check_simulation_outputs(out_dir, _closed_loop_set(scenario),
                                 [_table_name(scenario, label) for label in labels],
                                 [("CONFIG", config_path), ("--controller", controller_path)])
    so = second_order(config)
    closed = close_loop(model, controller)
    plant = ScenarioPlant(closed, so.flotor_mass, so.flotor_inertia, so.mass, so.stiffness)
    runs = {labels[0]: closed_loop_run(closed, plant, scenario, limit)}
    if limit is not None:
        try:
            runs[labels[1]] = saturated_run(model, controller, plant, scenario, limit)
        except ValueError as exc:
            raise ConfigError("controller", str(exc)) from None
    if nonlinear:
        from ..simulation.nonlinear_loop import nonlinear_closed_run

        runs[labels[-1]] = nonlinear_closed_run(config, model, controller, plant, scenario,
                                                limit)
    return config, scenario, runs


def _write_csv(path, header, data) -> None:
    import numpy as np

    with open(path, "w") as handle:
        np.savetxt(handle, data, delimiter=",", header=",".join(header), comments="")


def _slug(label: str) -> str:
    from ..core.io import safe_filename

    slug = "".join(c if c.isalnum() else "_" for c in label).strip("_").replace("__", "_")
    return safe_filename(slug)


def _table_name(scenario, label: str) -> str:
    """The name of a run's CSV (without ``.csv``): the scenario and the run's label."""
    return f"{scenario.name}_{_slug(label)}"


def _closed_loop_set(scenario) -> str:
    return f"{scenario.name}_closed_loop"


def simulation_files(out_dir, set_name: str, table_names) -> tuple[list[Path], Path, Path]:
    """(CSVs, PNG, manifest) of a simulation set in ``out_dir``: ``<table>.csv`` per run,
    ``<set>.png`` and ``<set>.manifest.json``.

    File names come from the scenario (checked at config load) through
    :func:`aris_ctl.core.io.safe_filename`, so nothing is written outside ``out_dir``.
    """
    from ..core.io import safe_filename

    out = Path(out_dir)
    stem = safe_filename(set_name)
    return ([out / f"{safe_filename(name)}.csv" for name in table_names], out / f"{stem}.png",
            out / f"{stem}.manifest.json")


def check_simulation_outputs(out_dir, set_name: str, table_names, inputs) -> None:
    """Refuse a file of the set that is an input ((label, path) pairs) or cannot be written,
    and a manifest of another kind of set (:func:`aris_ctl.core.fileset.check_outputs`)."""
    from ..core.fileset import check_outputs

    csvs, png, manifest = simulation_files(out_dir, set_name, table_names)
    check_outputs(files=[("-o", p) for p in [*csvs, png]], folders=[("-o", Path(out_dir))],
                  inputs=inputs, sets=[("-o", manifest, "simulation")])


def _publish_simulation(out_dir, config, set_name: str, tables: dict, draw: tuple,
                        inputs=(), scenario=None, pool=None) -> list[str]:
    """CSV tables (name -> (header, data)) and one PNG as one set in ``out_dir``
    (:func:`simulation_files`; ``inputs``: the command's input files, default the config).
    ``draw`` = (fn, args): ``fn(png_path, *args)`` writes the PNG, handed to ``pool`` (a
    :class:`FigureHelper`'s executor; None: drawn here) while the CSVs are written here.
    The manifest records the scenario as run (SI, overrides applied) and the SHA-256 of
    every input file."""
    import hashlib

    from ..config import config_meta
    from ..core.fileset import publish_set
    from ..core.helper import Beside

    paths, png, manifest = simulation_files(out_dir, set_name, tables)
    csvs = dict(zip(paths, tables.values(), strict=True))
    inputs = list(inputs) or [("CONFIG", config_meta(config)["source"])]
    check_simulation_outputs(out_dir, set_name, tables, inputs)
    info = {"config_name": config.name, "config_sha256": config_meta(config)["sha256"],
            "inputs_sha256": {label: hashlib.sha256(Path(path).read_bytes()).hexdigest()
                              for label, path in inputs if path is not None}}
    if scenario is not None:
        info["scenario"] = scenario.model_dump()
    with publish_set([*csvs, png], manifest, info, "simulation", inputs) as files:
        fn, args = draw
        drawing = Beside(pool, fn, (files.stage(png), *args))
        for path, (header, data) in csvs.items():
            _write_csv(files.stage(path), header, data)
        drawing.result()   # the PNG is complete before the set is published
    return [str(p) for p in [*csvs, png]]


def write_closed_loop_simulation(out_dir, config, scenario, runs, inputs=()) -> dict:
    """CSV per run (time, rel_pos, rel_rot, currents) and one PNG; returns the summary
    (``inputs``: the command's (label, path) input files, never touched)."""
    import numpy as np

    from ..config.sections.requirements import parse_requirements
    from ..report.simplot import closed_loop_png

    tables, peaks = {}, {}
    for label, run in runs.items():
        header = (["t [s]"] + [f"rel_pos.{a} [m]" for a in "xyz"]
                  + [f"rel_rot.{a} [rad]" for a in "xyz"]
                  + [f"{from_ct(c)} [A]" for c in run.coil_names])
        data = np.column_stack([run.time, run.displacement, run.rotation, run.currents])
        tables[_table_name(scenario, label)] = (header, data)
        peaks[label] = {"rel_pos_m": run.peak_displacement, "rel_rot_rad": run.peak_rotation,
                        "current_a": run.peak_current, "coil": run.peak_current_coil,
                        "saturated_fraction": run.saturated_fraction}
    b = parse_requirements(config).budgets
    title = (f"{config.name}: scenario {scenario.name}, closed loop ({len(runs)} runs, one "
             "per row)")
    files = _publish_simulation(out_dir, config, _closed_loop_set(scenario), tables,
                                (closed_loop_png, (runs, title, b.rattlespace,
                                                   b.current_limit)),
                                inputs, runs_scenario(runs, scenario))
    return {"scenario": scenario.name, "kind": scenario.kind, "peaks": peaks, "files": files}


def write_simulation(out_dir, config, scenario, runs, inputs=(),
                     helper: FigureHelper | None = None) -> dict:
    """CSV per run and one PNG (drawn by ``helper`` if given, see
    :func:`_publish_simulation`); returns the JSON summary (peaks, differences, files)."""
    from dataclasses import replace

    from ..report.simplot import scenario_png

    tables = {_table_name(scenario, label): run.columns() for label, run in runs.items()}
    title = f"{config.name}: scenario {scenario.name} ({scenario.kind})"
    # the figure does not read the model's outputs (9 of the 14 MB an ARIS impulse run
    # would send the helper)
    drawn = {label: replace(run, outputs=None, output_names=[]) for label, run in runs.items()}
    files = _publish_simulation(out_dir, config, scenario.name, tables,
                                (scenario_png, (drawn, title)), inputs,
                                runs_scenario(runs, scenario),
                                None if helper is None else helper.pool)
    return {**simulation_summary(scenario, runs), "files": files}


def runs_scenario(runs, scenario):
    """The scenario as run (a ``frequency_ratio`` resolved), else ``scenario``."""
    first = next(iter(runs.values()), None)
    return getattr(first, "scenario", None) or scenario


def simulation_summary(scenario, runs) -> dict:
    import numpy as np

    summary = {"scenario": scenario.name, "kind": scenario.kind,
               "peaks": {k: float(np.max(np.abs(r.response))) for k, r in runs.items()}}
    if "nonlinear" in runs:
        ref_label = "linear"
        ref = runs[ref_label].response
        diff, peak = np.max(np.abs(runs["nonlinear"].response - ref)), np.max(np.abs(ref))
        # a zero reference (--amplitude 0) has no relative difference (was diff / 1e-300)
        summary["nonlinear_vs_linear"] = {"reference": ref_label,
                                          "max_abs_difference": float(diff),
                                          "max_relative_difference":
                                          float(diff / peak) if peak > 0 else None}
    return summary
