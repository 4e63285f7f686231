"""The study commands: ``tradeoff``, ``montecarlo`` and ``sweep``.

Registered on the ``aris-ctl`` app in :mod:`.cli`.
"""

# No `from __future__ import annotations` in the CLI modules: typer reads every command's
# annotations on every call, and string annotations cost ~17 ms of eval per call
# (tests/test_cli_startup.py).

from pathlib import Path
from typing import Annotated, Optional

import typer

from .cli_support import (
    ChecksOpt,
    ChunkOpt,
    ConfigArg,
    ControllerOpt,
    DirOpt,
    JsonOpt,
    SchedulerOpt,
    WorkersOpt,
    gamma_list,
    guarded,
    print_json,
    progress,
)

MAX_CURVE_POINTS = 100   # ARIS: ~5 s a point, so the largest default sweep takes ~8 min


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
    """Mixed H2/H-infinity trade-off: Youla and SGC LMI points over a gamma sweep.

    Example: aris-ctl tradeoff configs/aris.yaml --points 8 -o curve.csv
    """
    from ..core.errors import ConfigError
    from . import studies

    if not 2 <= points <= MAX_CURVE_POINTS:
        raise ConfigError("--points", f"expected 2 to {MAX_CURVE_POINTS} points (each is a "
                          "verified Youla solve of seconds)", points)
    if order is not None and order < 1:
        raise ConfigError("--order", "expected a positive Youla basis order", order)
    if budget is not None and not (budget > 0 and budget < float("inf")):
        raise ConfigError("--budget", "expected a positive, finite number of seconds", budget)
    values = gamma_list(gammas)
    with progress(not as_json, "trade-off sweep..."):
        opts = {k: v for k, v in (("order", order), ("time_budget", budget)) if v is not None}
        rows, info = studies.tradeoff(config, plant, output, values, points, opts)
    if as_json:
        print_json({"bounds": info, "points": rows})
        return
    g_opt = "unknown" if info["hinf_optimum"] is None else f"{info['hinf_optimum']:.6g}"
    if info["hinf_optimum"] == 0:   # K = 0 attains it (a stable plant, a controller channel)
        g_opt = "0 (attained by K = 0)"
    typer.echo(f"H2 optimum {info['h2_optimum']:.6g}; H-inf optimum {g_opt}; "
               f"H2 design's H-inf {info['hinf_of_h2_design']:.6g}")
    for r in rows:
        typer.echo(f"gamma {r['gamma']:10.6g}  youla H2 {r['youla_h2']:10.6g} (H-inf "
                   f"{r['youla_hinf']:.6g})  LMI H2 {r['lmi_h2']:10.6g}")
    typer.echo(f"{info['verified_points']} verified points, monotone: {info['monotone']}; "
               f"wrote {info['csv']}, {info['png']}")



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
    """Monte Carlo over the config's uncertainty: section with a fixed controller.

    Example: aris-ctl montecarlo configs/mim.yaml --controller K_h2.npz --samples 200 -o mc/
    """
    from . import studies

    summary = studies.montecarlo(config, controller, output, samples, seed, lhs, workers,
                                  scheduler, checks, chunk_size, progress=not as_json)
    for warning in summary.get("warnings", []):
        typer.echo(f"aris-ctl: warning: {warning}", err=True)
    if as_json:
        print_json(summary)
        return
    run = summary["run"]
    typer.echo(summary["yield_text"])
    typer.echo(f"{run['points']} samples run, {run['skipped']} already done, "
               f"{summary['errors']} failed with an error, {summary['unstable']} unstable; "
               f"{run['wall_seconds']:.1f} s wall")
    for line in summary["first_errors"]:
        typer.echo(f"error: {line}", err=True)
    if summary["table_rows"] > summary["samples"]:
        typer.echo(f"note: {summary['files']['table']} holds {summary['table_rows']} samples "
                   f"of this study (an earlier, longer run); the summary covers the first "
                   f"{summary['samples']}")
    typer.echo("wrote " + ", ".join(summary["files"].values()))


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
    """Design trade study: synthesize and check each grid point; Pareto plot and configs.

    Example: aris-ctl sweep configs/aris.yaml --grid grid.yaml -o study/
    """
    from . import studies

    summary = studies.sweep(config, grid, output, method, random, seed, workers, scheduler,
                             checks, chunk_size, progress=not as_json)
    if as_json:
        print_json(summary)
        return
    run = summary["run"]
    typer.echo(f"{summary['points']} designs ({run['points']} run, {run['skipped']} already "
               f"done): {summary['passed']} {_passing(summary.get('checks', 'light'))}, "
               f"{summary['errors']} failed "
               f"with an error, {len(summary['non_dominated'])} non-dominated; "
               f"{run['wall_seconds']:.1f} s wall")
    for line in summary["first_errors"]:
        typer.echo(f"error: {line}", err=True)
    typer.echo("wrote " + ", ".join([summary["files"]["table"], summary["files"]["pareto_plot"],
                                     summary["files"]["summary"]]) +
               f" and {len(summary['files']['pareto_configs'])} configs in pareto/")


def _passing(checks: str) -> str:
    """What a passing point of a study passed: the light gate is a subset of check."""
    if checks == "light":
        return "pass the light gate (a subset of check; --checks full judges every requirement)"
    return f"pass the {checks} gate (every requirement of check)"
