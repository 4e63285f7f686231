"""The ``aris-ctl`` command line: parse, call one pipeline function, print.

Errors become exit codes here and only here: bad input 2 (ConfigError), synthesis failures 3,
failed checks or verifications 1.
"""

from __future__ import annotations

import functools
import json
import math
import os
import sys
from pathlib import Path
from typing import Annotated, Optional

import typer
from typer import _click as click
from typer.core import TyperGroup

from ..core.errors import ArisError, ConfigError, Terminated
from ..core.interrupts import sigterm_raises


class _OneLineErrors(TyperGroup):
    """Usage errors (a bad option value, a missing argument) as one stderr line, exit 2.

    Typer draws them in a multi-line box; the README promises one line for every bad input.
    """

    def main(self, *args, standalone_mode: bool = True, **kwargs):
        if not standalone_mode:
            return super().main(*args, standalone_mode=False, **kwargs)
        try:
            rv = super().main(*args, standalone_mode=False, **kwargs)
        except click.exceptions.ClickException as exc:
            if type(exc).__name__ == "NoArgsIsHelpError":
                exc.show()  # plain help text, as before
                sys.exit(exc.exit_code)
            message = exc.format_message().replace("\n", " ")
            typer.echo(f"aris-ctl: error: {message}", err=True)
            sys.exit(exc.exit_code)
        except typer.Abort:
            typer.echo("aris-ctl: error: interrupted", err=True)
            sys.exit(130)
        sys.exit(rv if isinstance(rv, int) else 0)


app = typer.Typer(cls=_OneLineErrors, add_completion=False, no_args_is_help=True,
                  help="Control-design workbench for microgravity vibration isolation "
                       "(ARIS, MIM/MIM-2).")

ConfigArg = Annotated[Path, typer.Argument(help="YAML configuration file.")]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print JSON only.")]
OutOpt = Annotated[Optional[Path], typer.Option("-o", "--output", help="Output file.")]


def _fail(message: str, code: int) -> None:
    # one line, always: some messages (YAML marks, OS errors) carry their own newlines
    text = " ".join(part.strip() for part in str(message).splitlines() if part.strip())
    typer.echo(f"aris-ctl: error: {text}", err=True)
    raise typer.Exit(code)


def _os_message(exc: OSError) -> str:
    """One line for an error of the OS: what, on which file."""
    where = f": {exc.filename}" if getattr(exc, "filename", None) else ""
    return f"{exc.strerror or type(exc).__name__}{where}"


def guarded(func):
    """Turn domain errors into one line on stderr and their exit code (never a traceback)."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            with sigterm_raises():
                return func(*args, **kwargs)
        except typer.Exit:
            raise
        except ArisError as exc:
            _fail(str(exc), exc.exit_code)
        except Terminated:
            _fail("terminated", 143)
        except KeyboardInterrupt:
            _fail("interrupted", 130)
        except OSError as exc:  # read-only folder, disk full, name too long: bad input
            _fail(_os_message(exc), 2)
        except RecursionError:
            _fail("input too deeply nested", 2)
        except Exception as exc:  # a bug, not bad input: still one line unless debugging
            if os.environ.get("ARIS_CTL_DEBUG"):
                raise
            _fail(f"internal error: {type(exc).__name__}: {exc} "
                  "(set ARIS_CTL_DEBUG=1 for a traceback)", 1)

    return wrapper


def positive_number(option: str, value: float | None, low: float = 0.0,
                    high: float = 1e20) -> None:
    """A numeric option must be finite and in (``low``, ``high``] (None: not given).

    Raises
    ------
    ConfigError
        Naming the option, the value and the range.
    """
    if value is None:
        return
    if not (math.isfinite(value) and value > 0 and low <= value <= high):
        what = f"in [{low:g}, {high:g}]" if low > 0 else "positive and finite"
        raise ConfigError(option, f"must be {what}", value)


def _print_json(data) -> None:
    sys.stdout.write(json.dumps(data, indent=2, default=float) + "\n")


def _warn_config(config) -> None:
    from ..config import config_meta

    for w in config_meta(config)["warnings"]:
        typer.echo(f"aris-ctl: warning: {w}", err=True)


@app.command("build-model")
@guarded
def build_model_cmd(
    config: ConfigArg,
    output: OutOpt = None,
    states: Annotated[Optional[str], typer.Option(help="State set: mim or mim2.")] = None,
    as_json: JsonOpt = False,
):
    """Build the linearized state-space model of a MIM or ARIS config."""
    from . import pipeline

    sys_, summary = pipeline.build_and_save_model(config, output, states)
    if as_json:
        _print_json(summary)
    else:
        _warn_config(pipeline.last_config())
        from .console import print_summary

        print_summary(summary, title=f"model {summary.get('name', '')}")
        if output:
            typer.echo(f"wrote {output}")


@app.command("inspect")
@guarded
def inspect_cmd(file: Annotated[Path, typer.Argument(help="A model, plant or controller .npz.")],
                as_json: JsonOpt = False):
    """Print the summary of a saved model, plant or controller file."""
    from ..models.summary import file_summary

    summary = file_summary(file)
    if as_json:
        summary.pop("meta", None)
        _print_json(summary)
    else:
        from .console import print_summary

        print_summary(summary, title=str(file))


def main() -> None:  # pragma: no cover - console entry
    app()


@app.command("verify")
@guarded
def verify_cmd(
    config_dir: Annotated[Path, typer.Option("--dir", help="Folder of verification configs.")]
    = Path("configs/verify"),
    assembly_masses: Annotated[Path | None, typer.Option(
        "--assembly-masses", help="Also run every case with the arm and pushrod masses of "
        "this config's same-named assemblies (e.g. configs/aris.yaml).")] = None,
    as_json: JsonOpt = False,
):
    """Reproduce the ARIS seed's section 7 against single-DOF truth models (exit 1 on a fail)."""
    from ..simulation.verify import format_table, run_verification

    variants = ("flotor_only", "with_assemblies")
    if assembly_masses is not None:
        variants += ("with_assembly_masses",)
    results = run_verification(config_dir, variants, assembly_masses)
    if as_json:
        _print_json({"passed": all(r.passed for r in results),
                     "cases": [r.to_dict() for r in results]})
    else:
        typer.echo(format_table(results))
        failed = sum(not r.passed for r in results)
        typer.echo(f"{len(results) - failed}/{len(results)} cases pass")
    if not all(r.passed for r in results):
        raise typer.Exit(1)


MethodArg = Annotated[str, typer.Argument(help="h2, lqg, hinf, mixed, mixsyn or mu.")]


def _progress(enabled: bool, text: str):
    """A rich spinner for long solves, only on a terminal (and never with --json)."""
    import contextlib

    if not enabled or not sys.stdout.isatty():
        return contextlib.nullcontext()
    from rich.console import Console

    return Console().status(text)


@app.command("synthesize")
@guarded
def synthesize_cmd(
    method: MethodArg,
    config: Annotated[Optional[Path], typer.Argument(help="YAML config (or use --plant).")]
    = None,
    plant: Annotated[Optional[Path], typer.Option("--plant", help="Generalized plant .npz.")]
    = None,
    output: OutOpt = None,
    gamma: Annotated[Optional[float], typer.Option(help="H-infinity bound (hinf, mixed).")]
    = None,
    tol: Annotated[Optional[float], typer.Option(help="Relative gamma tolerance (hinf).")]
    = None,
    allow_unstable: Annotated[bool, typer.Option("--allow-unstable")] = False,
    solver: Annotated[Optional[str], typer.Option(
        help="mixed: youla, lmi or auto (default: both, the better verified result).")]
    = None,
    as_json: JsonOpt = False,
):
    """Synthesize a controller from a config's design section or from a plant file."""
    from ..core.errors import ConfigError
    from . import pipeline

    positive_number("--gamma", gamma)
    positive_number("--tol", tol, low=1e-12, high=1.0)

    if gamma is not None and method == "mu":
        raise ConfigError("--gamma", "mu synthesis takes no --gamma (each D-K step is "
                          "gamma-optimal)", gamma)
    if solver is not None and method != "mixed":
        raise ConfigError("--solver", "only the mixed method takes --solver", solver)
    if solver is not None and solver not in ("youla", "lmi", "auto"):
        raise ConfigError("--solver", "expected youla, lmi or auto", solver)
    with _progress(not as_json, f"synthesizing ({method})..."):
        result = pipeline.synthesize_and_save(method, config, plant, output, gamma=gamma,
                                              tol=tol, allow_unstable=allow_unstable or None,
                                              solver=solver)
    summary = result.summary()
    if as_json:
        _print_json(summary)
        return
    verdict = result.info.get("verdict")
    for key, value in summary.items():
        if key != "failed_requirements":
            typer.echo(f"{key:20s} {value}")
    if output:
        written = [str(output)] + ([str(pipeline.plant_path_for(output))] if config else [])
        typer.echo("wrote " + ", ".join(written))
    if verdict is not None and not verdict["meets_requirements"]:
        fails = verdict["failures"]
        more = f" (+{len(fails) - 1} more)" if len(fails) > 1 else ""
        typer.echo(f"aris-ctl: warning: this {method} controller fails the config's "
                   f"requirements: {fails[0] if fails else 'closed loop'}{more}; "
                   "see aris-ctl check", err=True)


ControllerOpt = Annotated[Path, typer.Option("--controller", help="Controller .npz.")]


def _gamma_list(text: str | None) -> list[float] | None:
    """``"5.5,6,7"`` -> [5.5, 6.0, 7.0]; ConfigError (exit 2) on anything else."""
    from ..core.errors import ConfigError

    if text is None:
        return None
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise ConfigError("--gammas", "expected comma-separated positive numbers",
                          text) from None
    if not values or not all(v > 0 and v < float("inf") for v in values):
        raise ConfigError("--gammas", "expected comma-separated positive numbers", text)
    return values


@app.command("tradeoff")
@guarded
def tradeoff_cmd(
    config: Annotated[Optional[Path], typer.Argument(help="YAML config (or use --plant).")]
    = None,
    plant: Annotated[Optional[Path], typer.Option("--plant", help="Generalized plant .npz.")]
    = None,
    output: Annotated[Path, typer.Option("-o", "--output", help="Curve CSV (+ .png).")]
    = Path("curve.csv"),
    gammas: Annotated[Optional[str], typer.Option(
        help="Comma-separated H-infinity bounds (default: a sweep from the H-infinity "
             "optimum to the H2 design's norm).")] = None,
    points: Annotated[int, typer.Option(help="Points of the default sweep.")] = 10,
    order: Annotated[Optional[int], typer.Option(
        help="Youla basis order at every point (default: the automatic order search).")]
    = None,
    budget: Annotated[Optional[float], typer.Option(
        help="Seconds of Youla solves per point (the best verified design within it).")]
    = None,
    as_json: JsonOpt = False,
):
    """Mixed H2/H-infinity trade-off: Youla and SGC LMI points over a gamma sweep."""
    from ..core.errors import ConfigError
    from . import pipeline

    if points < 2:
        raise ConfigError("--points", "at least 2", points)
    values = _gamma_list(gammas)
    with _progress(not as_json, "trade-off sweep..."):
        opts = {k: v for k, v in (("order", order), ("time_budget", budget)) if v is not None}
        rows, info = pipeline.tradeoff(config, plant, output, values, points, opts)
    if as_json:
        _print_json({"bounds": info, "points": rows})
        return
    g_opt = "unknown" if info["hinf_optimum"] is None else f"{info['hinf_optimum']:.6g}"
    typer.echo(f"H2 optimum {info['h2_optimum']:.6g}; H-inf optimum {g_opt}; "
               f"H2 design's H-inf {info['hinf_of_h2_design']:.6g}")
    for r in rows:
        typer.echo(f"gamma {r['gamma']:10.6g}  youla H2 {r['youla_h2']:10.6g} (H-inf "
                   f"{r['youla_hinf']:.6g})  LMI H2 {r['lmi_h2']:10.6g}")
    typer.echo(f"{info['verified_points']} verified points, monotone: {info['monotone']}; "
               f"wrote {info['csv']}, {info['png']}")


@app.command("check")
@guarded
def check_cmd(config: ConfigArg,
              controller: Annotated[Optional[Path], typer.Option(
                  "--controller", help="Controller .npz (with dt: judged sampled).")] = None,
              discrete: Annotated[Optional[Path], typer.Option(
                  "--discrete", help="Discrete controller .npz (must carry dt).")] = None,
              as_json: JsonOpt = False):
    """Closed-loop gate: exit 0 when stable and every requirement passes, else 1.

    A discrete controller (``--discrete``, or any controller file with ``dt``) is judged on the
    sampled-data loop at its rate with the configured delay and amplifier.
    """
    from ..core.errors import ConfigError
    from . import pipeline

    if (controller is None) == (discrete is None):
        raise ConfigError("", "give exactly one of --controller K.npz or --discrete K_d.npz")
    result = pipeline.check(config, controller or discrete, discrete is not None)
    if as_json:
        _print_json(result.to_dict())
    else:
        lines = result.failure_lines()
        for line in lines:
            typer.echo(line)
        if not lines:
            typer.echo(f"PASS: closed loop stable (max real pole {result.max_real_pole:.4g}), "
                       f"{len(result.requirements)} requirements met")
    raise typer.Exit(result.exit_code)


@app.command("robustness")
@guarded
def robustness_cmd(config: ConfigArg, controller: ControllerOpt,
                   output: Annotated[Optional[Path], typer.Option(
                       "-o", "--output", help="Folder for robustness.json and mu.png.")] = None,
                   performance: Annotated[bool, typer.Option(
                       "--performance/--no-performance",
                       help="Also bound the worst-case transmissibility (robust isolation) "
                            "at 0.01, 0.1, 1, 10 Hz.")] = True,
                   as_json: JsonOpt = False):
    """mu analysis over the config's uncertainty: section: exit 0 when robustly stable (and,
    with --performance, robustly meeting the isolation requirement)."""
    from . import pipeline

    with _progress(not as_json, "mu analysis..."):
        summary = pipeline.robustness(config, controller, output, performance)
    rs = summary["robust_stability"]
    if as_json:
        _print_json(summary)
    else:
        verdict = "PASS: robustly stable" if rs["robustly_stable"] else \
            "FAIL: robust stability not proven"
        typer.echo(f"{verdict} over the uncertainty ranges ({summary['source']}): mu upper "
                   f"{rs['mu_upper_peak']:.4g} at {rs['frequency_hz']:.4g} Hz, lower "
                   f"{rs['mu_lower_peak']:.4g}; stability margin {rs['margin_lower']:.4g} to "
                   f"{rs['margin_upper']:.4g} x the ranges")
        if rs["destabilizing"]:
            worst = ", ".join(f"{k}={v:.4g}" for k, v in rs["destabilizing"].items())
            how = "verified by rebuild" if rs["destabilizing_verified"] else "LFT only"
            typer.echo(f"smallest destabilizing set found ({how}): {worst}")
        for axis, rows in summary.get("robust_performance", {}).get(
                "worst_case_transmissibility_db", {}).items():
            for f, r in rows.items():
                typer.echo(f"isolation.{axis} at {f}: nominal {r['nominal']:.1f} dB, worst "
                           f"case {r['lower']:.1f} to {r['upper']:.1f} dB, limit "
                           f"{r['limit']:.1f} dB: {'PASS' if r['passed'] else 'FAIL'}")
        rp = summary.get("robust_performance")
        if rp is not None:
            typer.echo(f"{'PASS' if rp['passed'] else 'FAIL'}: robust isolation (mu with the "
                       f"performance block {rp['mu_lower_peak']:.3g} to "
                       f"{rp['mu_upper_peak']:.3g}; < 1 proves it)")
    raise typer.Exit(0 if summary["passed"] else 1)


@app.command("report")
@guarded
def report_cmd(config: ConfigArg, controller: ControllerOpt,
               output: Annotated[Path, typer.Option("-o", "--output", help="PDF to write.")],
               png_dir: Annotated[Optional[Path], typer.Option("--png-dir")] = None,
               summary: Annotated[Optional[Path], typer.Option(
                   "--summary", help="summary.json path (default: in the PNG folder).")] = None,
               compare: Annotated[Optional[list[Path]], typer.Option(
                   "--compare", help="Another controller of the same config to overlay "
                   "(repeatable).")] = None,
               as_json: JsonOpt = False):
    """Frequency-response and isolation report (PDF, one PNG per figure, summary.json)."""
    from . import pipeline

    with _progress(not as_json, "writing report..."):
        result = pipeline.report(config, controller, output, png_dir, summary, compare or ())
    if as_json:
        _print_json(result.summary)
        return
    typer.echo(f"wrote {result.pdf} ({len(result.pngs)} PNGs, {result.summary_json})")
    for line in result.check.failure_lines():
        typer.echo(line)


@app.command("simulate")
@guarded
def simulate_cmd(
    config: ConfigArg,
    scenario: Annotated[Optional[str], typer.Option(help="Scenario name in simulation:.")]
    = None,
    output_dir: Annotated[Path, typer.Option("-o", "--output", help="Output folder.")]
    = Path("reports/simulate"),
    amplitude: Annotated[Optional[str], typer.Option(help="Override, e.g. '3 lbf'.")] = None,
    frequency: Annotated[Optional[str], typer.Option(help="Override, e.g. '0.1 Hz'.")] = None,
    duration: Annotated[Optional[str], typer.Option(help="Override, e.g. '60 s'.")] = None,
    nonlinear: Annotated[bool, typer.Option(help="Also run the sympy nonlinear model.")]
    = True,
    controller: Annotated[Optional[Path], typer.Option(
        "--controller", help="Close the loop with K.npz (linear, and currents saturated at "
        "the config's current_limit).")] = None,
    as_json: JsonOpt = False,
):
    """Time responses of a scenario: nonlinear and linear models, CSV and a PNG plot."""
    from ..core.io import check_outputs
    from . import pipeline

    check_outputs(folders=[("-o", output_dir)], inputs=[("CONFIG", config),
                                                        ("--controller", controller)])

    if controller is not None:
        with _progress(not as_json, "simulating the closed loop..."):
            cfg, found, runs = pipeline.simulate_closed_loop(config, controller, scenario)
            summary = pipeline.write_closed_loop_simulation(output_dir, cfg, found, runs)
        if as_json:
            _print_json(summary)
            return
        for label, peak in summary["peaks"].items():
            typer.echo(f"{label:34s} peak |rel_pos| {peak['rel_pos_m']:.4g} m, peak |current| "
                       f"{peak['current_a']:.4g} A ({peak['coil'].replace(':', '.')})")
        typer.echo("wrote " + ", ".join(summary["files"]))
        return
    with _progress(not as_json, "simulating..."):
        cfg, found, runs = pipeline.simulate(config, scenario, nonlinear, amplitude=amplitude,
                                             frequency=frequency, duration=duration)
        summary = pipeline.write_simulation(output_dir, cfg, found, runs)
    if as_json:
        _print_json(summary)
        return
    for label, peak in summary["peaks"].items():
        typer.echo(f"peak |response| {label:24s} {peak:.6g}")
    if "nonlinear_vs_linear" in summary:
        d = summary["nonlinear_vs_linear"]
        typer.echo(f"nonlinear vs {d['reference']}: max difference {d['max_abs_difference']:.3g}"
                   f" ({d['max_relative_difference']:.3g} relative)")
    typer.echo("wrote " + ", ".join(summary["files"]))


@app.command("export")
@guarded
def export_cmd(
    controller: Annotated[Path, typer.Argument(help="Continuous controller .npz.")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Folder of the file set.")],
    rate: Annotated[Optional[str], typer.Option(
        "--rate", help="Sample rate in Hz (default: the config's controller.sample_rate).")]
    = None,
    order: Annotated[Optional[str], typer.Option(
        "--order", help="States of the reduced controller, or 'auto' (needs --config).")]
    = None,
    method: Annotated[Optional[str], typer.Option(
        "--method", help="tustin, zoh or matched (default: the config's, else tustin).")]
    = None,
    prewarp: Annotated[Optional[float], typer.Option(
        "--prewarp", help="Tustin pre-warping frequency in Hz.")] = None,
    config: Annotated[Optional[Path], typer.Option(
        "--config", help="Config: --order auto, the discrete check, the isolation lost.")]
    = None,
    as_json: JsonOpt = False,
):
    """Reduce, discretize and export a controller: npz, JSON, C header and code, test vector.

    Exit 0 when written (and, with --config, the discrete controller passes check), 1 when the
    check fails (the set is still written, except for --order auto with no passing order),
    2 on bad input.
    """
    from . import pipeline

    with _progress(not as_json, "reducing, discretizing, checking..."):
        s = pipeline.export(controller, output, rate, order, method, prewarp, config)
    if as_json:
        _print_json(s)
    else:
        _print_export(s)
    if "check_passed" in s and not s["check_passed"]:
        raise typer.Exit(1)


def _print_export(s: dict) -> None:
    typer.echo(f"order {s['order']} of {s['full_order']} ({s['unstable_states_kept']} "
               f"unstable kept), {s['method']} at {s['rate_hz']:g} Hz")
    typer.echo(f"||K - K_r||_inf = {s['error_inf']:.4g} (a priori bound "
               f"{s['error_bound_inf']:.4g}; ||K||_inf = {s['controller_norm_inf']:.4g})")
    if s.get("orders_searched"):
        typer.echo("orders checked: " + ", ".join(
            f"{o} {'pass' if p else 'fail'}" for o, p in s["orders_searched"]))
    if "isolation_lost_db" in s:
        typer.echo("isolation lost (worst axis) vs the continuous design: " + ", ".join(
            f"{v:+.3g} dB at {f}" for f, v in s["isolation_lost_db"].items()))
        for line in s["check_failures"]:
            typer.echo(line)
        if s["check_passed"]:
            typer.echo(f"PASS: check (discrete, {s['config']})")
    if s.get("precision"):
        p = s["precision"]
        typer.echo(f"single precision: state-space response within "
                   f"{p['ss_float_max_relative_error']:.2g} (relative), sections "
                   f"{p['sos_float_max_relative_error']:.2g}"
                   + ("" if p["sos_float_usable"] else
                      " (float sections not usable: fly the state-space form)") + (
                       f", float loop max |z| {p['float_loop_max_abs_pole']:.6g}"
                       if "float_loop_max_abs_pole" in p else ""))
    if s["written"]:
        typer.echo("wrote " + ", ".join(s["files"]))
    else:
        typer.echo("aris-ctl: no order passes check; nothing written", err=True)


WorkersOpt = Annotated[int, typer.Option(
    "--workers", help="LocalCluster worker processes (one BLAS thread each); 0: serial, "
    "in this process.")]
SchedulerOpt = Annotated[Optional[str], typer.Option(
    "--scheduler", help="Address of an existing Dask scheduler, e.g. tcp://host:8786 "
    "(--workers is then unused).")]
ChecksOpt = Annotated[str, typer.Option(
    "--checks", help="light: stability, isolation, ISS bands, budgets, input disk margin "
    "(~0.2 s/point on ARIS); full: the whole gate of aris-ctl check (~6-9 s/point).")]
ChunkOpt = Annotated[Optional[int], typer.Option(
    "--chunk-size", help="Points per Dask task (default: ~8 tasks per worker, <= 50).")]
DirOpt = Annotated[Path, typer.Option("-o", "--output", help="Study folder (results.parquet, "
                                      "plots, summary.json); a rerun resumes.")]


@app.command("montecarlo")
@guarded
def montecarlo_cmd(
    config: ConfigArg,
    controller: ControllerOpt,
    output: DirOpt,
    samples: Annotated[int, typer.Option("--samples", help="Number of samples.")] = 100,
    seed: Annotated[int, typer.Option("--seed", help="Seed: sample i is drawn from "
                                      "(seed, i) only.")] = 0,
    lhs: Annotated[bool, typer.Option("--lhs", help="Latin hypercube over all samples.")]
    = False,
    workers: WorkersOpt = 2,
    scheduler: SchedulerOpt = None,
    checks: ChecksOpt = "light",
    chunk_size: ChunkOpt = None,
    as_json: JsonOpt = False,
):
    """Monte Carlo over the config's uncertainty: section with a fixed controller."""
    from . import pipeline

    summary = pipeline.montecarlo(config, controller, output, samples, seed, lhs, workers,
                                  scheduler, checks, chunk_size, progress=not as_json)
    if as_json:
        _print_json(summary)
        return
    run = summary["run"]
    typer.echo(summary["yield_text"])
    typer.echo(f"{run['points']} samples run, {run['skipped']} already done, "
               f"{summary['errors']} failed with an error, {summary['unstable']} unstable; "
               f"{run['wall_seconds']:.1f} s wall")
    for line in summary["first_errors"]:
        typer.echo(f"error: {line}", err=True)
    typer.echo("wrote " + ", ".join(summary["files"].values()))


@app.command("sweep")
@guarded
def sweep_cmd(
    config: ConfigArg,
    grid: Annotated[Path, typer.Option("--grid", help="Grid YAML: dotted config paths -> "
                                       "lists of values (optional methods:).")],
    output: DirOpt,
    method: Annotated[Optional[str], typer.Option(
        "--method", help="Synthesis method (overrides the grid's methods; default h2).")]
    = None,
    random: Annotated[Optional[int], typer.Option(
        "--random", help="N random points instead of the full grid.")] = None,
    seed: Annotated[int, typer.Option("--seed", help="Seed of --random.")] = 0,
    workers: WorkersOpt = 2,
    scheduler: SchedulerOpt = None,
    checks: ChecksOpt = "light",
    chunk_size: ChunkOpt = None,
    as_json: JsonOpt = False,
):
    """Design trade study: synthesize and check each grid point; Pareto plot and configs."""
    from . import pipeline

    summary = pipeline.sweep(config, grid, output, method, random, seed, workers, scheduler,
                             checks, chunk_size, progress=not as_json)
    if as_json:
        _print_json(summary)
        return
    run = summary["run"]
    typer.echo(f"{summary['points']} designs ({run['points']} run, {run['skipped']} already "
               f"done): {summary['passed']} meet every requirement, {summary['errors']} failed "
               f"with an error, {len(summary['non_dominated'])} non-dominated; "
               f"{run['wall_seconds']:.1f} s wall")
    for line in summary["first_errors"]:
        typer.echo(f"error: {line}", err=True)
    typer.echo("wrote " + ", ".join([summary["files"]["table"], summary["files"]["pareto_plot"],
                                     summary["files"]["summary"]]) +
               f" and {len(summary['files']['pareto_configs'])} configs in pareto/")
