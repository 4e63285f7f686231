"""The ``aris-ctl`` command line: parse, call one pipeline function, print.

The model, synthesis and judgement commands live here; the study commands in
:mod:`.cli_studies`, ``simulate`` and ``export`` in :mod:`.cli_flight`, what they share
(one-line errors, exit codes, option types) in :mod:`.cli_support`.
"""

# No `from __future__ import annotations` in the CLI modules: typer reads every command's
# annotations on every call, and string annotations cost ~17 ms of eval per call
# (tests/test_cli_startup.py).

import os
from pathlib import Path
from typing import Annotated, Optional

import typer

from . import cli_flight, cli_studies
from .cli_support import (
    ConfigArg,
    ControllerOpt,
    JsonOpt,
    OneLineErrors,
    OutOpt,
    guarded,
    positive_number,
    print_json,
    progress,
    warn_config,
)

# the command line loads no pydantic plugins: finding them scans the entry points of every
# installed distribution, ~30 ms of each start-up (issue 16); set the variable to override
os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")

app = typer.Typer(cls=OneLineErrors, no_args_is_help=True, rich_markup_mode=None,
                  help="Control-design workbench for microgravity vibration isolation "
                       "(ARIS, MIM/MIM-2). Bad input exits 2, a failed check 1, a synthesis "
                       "failure 3.")


def _print_version(value: bool) -> None:
    if value:
        from ..core.version import __version__

        typer.echo(f"aris-ctl {__version__}")
        raise typer.Exit(0)


@app.callback()
def _options(version: Annotated[bool, typer.Option(
        "--version", callback=_print_version, is_eager=True,
        help="Print the version and exit.")] = False) -> None:
    """Control-design workbench for microgravity vibration isolation (ARIS, MIM/MIM-2)."""


def main() -> None:  # pragma: no cover - console entry
    app()


@app.command("build-model")
@guarded
def build_model_cmd(
    config: ConfigArg,
    output: OutOpt = None,
    states: Annotated[Optional[str], typer.Option(help="State set: mim or mim2.")] = None,
    as_json: JsonOpt = False,
):
    """Build the linearized state-space model of a MIM or ARIS config.

    Example: aris-ctl build-model configs/aris.yaml -o model.npz
    """
    from . import pipeline

    sys_, summary = pipeline.build_and_save_model(config, output, states)
    if as_json:
        print_json(summary)
    else:
        warn_config(pipeline.last_config())
        from .console import print_summary

        print_summary(summary, title=f"model {summary.get('name', '')}")
        typer.echo(f"wrote {output}" if output else "nothing written (no -o given)")


@app.command("inspect")
@guarded
def inspect_cmd(file: Annotated[Path, typer.Argument(help="A model, plant or controller .npz.")],
                as_json: JsonOpt = False):
    """Print the summary of a saved model, plant or controller file.

    Example: aris-ctl inspect K_h2.npz --json
    """
    from ..core.summary import file_summary

    summary = file_summary(file)
    if as_json:
        summary.pop("meta", None)
        print_json(summary)
    else:
        from .console import print_summary

        print_summary(summary, title=str(file))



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
    """Reproduce the ARIS seed's section 7 against single-DOF truth models (exit 1 on a fail).

    Example: aris-ctl verify --dir configs/verify --assembly-masses configs/aris.yaml
    """
    from ..simulation.verify import format_table, run_verification

    variants = ("flotor_only", "with_assemblies")
    if assembly_masses is not None:
        variants += ("with_assembly_masses",)
    results = run_verification(config_dir, variants, assembly_masses)
    if as_json:
        print_json({"passed": all(r.passed for r in results),
                     "cases": [r.to_dict() for r in results]})
    else:
        typer.echo(format_table(results))
        failed = sum(not r.passed for r in results)
        typer.echo(f"{len(results) - failed}/{len(results)} cases pass")
    if not all(r.passed for r in results):
        raise typer.Exit(1)



MethodArg = Annotated[str, typer.Argument(help="h2, lqg, hinf, mixed, mixsyn or mu.")]


@app.command("synthesize")
@guarded
def synthesize_cmd(
    method: MethodArg,
    config: Annotated[Optional[Path], typer.Argument(help="YAML config (or use --plant).")]
    = None,
    plant: Annotated[Optional[Path], typer.Option("--plant", help="Generalized plant .npz.")]
    = None,
    output: OutOpt = None,
    gamma: Annotated[Optional[float], typer.Option(
        help="H-infinity bound on the weighted closed-loop norm (dimensionless, > 0; hinf, "
             "mixed), e.g. --gamma 0.9. Default: hinf searches for the optimum, mixed takes "
             "design.mixed.gamma.")]
    = None,
    tol: Annotated[Optional[float], typer.Option(
        help="Relative gamma tolerance of the hinf search, in [1e-12, 1] (dimensionless), "
             "e.g. --tol 1e-3.")]
    = None,
    allow_unstable: Annotated[bool, typer.Option(
        "--allow-unstable", help="Save the controller even when the closed loop is unstable "
        "(for study; check still fails it). Default: refused, exit 3.")] = False,
    solver: Annotated[Optional[str], typer.Option(
        help="mixed: youla, lmi or auto (default: both, the better verified result); mu: dk "
             "(D-K iteration) or dgq (D,G-Q from the mixed design; default: design.mu.solver).")]
    = None,
    as_json: JsonOpt = False,
):
    """Synthesize a controller from a config's design section or from a plant file.

    The controller closes u = K y (positive feedback, docs/conventions.md). Example:
    aris-ctl synthesize h2 configs/aris.yaml -o K_h2.npz
    """
    from ..core.errors import ConfigError
    from . import pipeline

    positive_number("--gamma", gamma)
    positive_number("--tol", tol, low=1e-12, high=1.0)

    if gamma is not None and method == "mu":
        raise ConfigError("--gamma", "mu synthesis takes no --gamma (each D-K step is "
                          "gamma-optimal)", gamma)
    solvers = {"mixed": ("youla", "lmi", "auto"), "mu": ("dk", "dgq")}
    if solver is not None and method not in solvers:
        raise ConfigError("--solver", "only the mixed and mu methods take --solver", solver)
    if solver is not None and solver not in solvers[method]:
        raise ConfigError("--solver", f"expected {' or '.join(solvers[method])} for {method}",
                          solver)
    with progress(not as_json, f"synthesizing ({method})..."):
        result = pipeline.synthesize_and_save(method, config, plant, output, gamma=gamma,
                                              tol=tol, allow_unstable=allow_unstable or None,
                                              solver=solver)
    summary = result.summary()
    if as_json:
        print_json(summary)
        return
    verdict = result.info.get("verdict")
    for key, value in summary.items():
        if key != "failed_requirements":
            typer.echo(f"{key:20s} {value}")
    if output:
        written = [str(output)] + ([str(pipeline.plant_path_for(output))] if config else [])
        typer.echo("wrote " + ", ".join(written))
    else:
        typer.echo("nothing written (no -o given; -o K.npz saves the controller)")
    if verdict is not None and not verdict["meets_requirements"]:
        fails = verdict["failures"]
        more = f" (+{len(fails) - 1} more)" if len(fails) > 1 else ""
        typer.echo(f"aris-ctl: warning: this {method} controller fails the config's "
                   f"requirements: {fails[0] if fails else 'closed loop'}{more}; "
                   "see aris-ctl check", err=True)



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
    sampled-data loop at its rate with the configured delay and amplifier. Example:
    aris-ctl check configs/aris.yaml --controller K_h2.npz
    """
    from ..core.errors import ConfigError
    from . import pipeline

    if (controller is None) == (discrete is None):
        raise ConfigError("", "give exactly one of --controller K.npz or --discrete K_d.npz")
    result = pipeline.check(config, controller or discrete, discrete is not None)
    for warning in pipeline.last_warnings():
        typer.echo(f"aris-ctl: warning: {warning}", err=True)
    if as_json:
        print_json(result.to_dict())
    else:
        lines = result.failure_lines()
        for line in lines:
            typer.echo(line)
        if not lines:
            typer.echo(f"PASS: closed loop stable (max real pole {result.max_real_pole:.4g}), "
                       f"{len(result.requirements)} requirements met")
        # a verdict against weakened requirements says so, pass or fail
        notes = dict.fromkeys(part.strip() for r in result.requirements
                              for part in r.detail.split(";") if "LOOSENED" in part)
        for note in notes:
            typer.echo(f"LOOSENED: {note.removeprefix('LOOSENED ')}")
        for r in result.info:   # reported beyond its limit, though no requirement judges it
            if not r.passed:
                typer.echo(f"NOT JUDGED: {r.name}: {r.where} ({r.source})")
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
    with --performance, robustly meeting the isolation requirement).

    Example: aris-ctl robustness configs/mim.yaml --controller K_h2.npz -o robust/
    """
    from . import studies

    with progress(not as_json, "mu analysis..."):
        summary = studies.robustness(config, controller, output, performance)
    rs = summary["robust_stability"]
    if as_json:
        print_json(summary)
    else:
        verdict = "PASS: robustly stable" if rs["robustly_stable"] else \
            "FAIL: robust stability not proven"
        g = lambda v: "inf" if v is None else f"{v:.4g}"  # noqa: E731 (JSON null: not finite)
        typer.echo(f"{verdict} over the uncertainty ranges ({summary['source']}): mu upper "
                   f"{g(rs['mu_upper_peak'])} at {g(rs['frequency_hz'])} Hz, lower "
                   f"{g(rs['mu_lower_peak'])}; stability margin {g(rs['margin_lower'])} to "
                   f"{g(rs['margin_upper'])} x the ranges")
        if rs["destabilizing"]:
            worst = ", ".join(f"{k}={v:.4g}" for k, v in rs["destabilizing"].items())
            how = "verified by rebuild" if rs["destabilizing_verified"] else "LFT only"
            typer.echo(f"smallest destabilizing set found ({how}): {worst}")
        if rs["destabilizing_reason"]:
            typer.echo(f"destabilizing set: {rs['destabilizing_reason']}")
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
               png_dir: Annotated[Optional[Path], typer.Option(
                   "--png-dir", help="Folder for one PNG per figure (default: <PDF stem>_png "
                   "beside the PDF).")] = None,
               summary: Annotated[Optional[Path], typer.Option(
                   "--summary", help="summary.json path (default: in the PNG folder).")] = None,
               compare: Annotated[Optional[list[Path]], typer.Option(
                   "--compare", help="Another controller of the same config to overlay "
                   "(repeatable).")] = None,
               tradeoff: Annotated[Optional[Path], typer.Option(
                   "--tradeoff", help="A curve CSV written by 'aris-ctl tradeoff CONFIG' for "
                   "this config: drawn on the mixed trade-off page.")] = None,
               jobs: Annotated[Optional[int], typer.Option(
                   "--jobs", help="Processes drawing the pages: 1, or 2 (a helper draws half; the "
                   "default where two CPUs are available).")] = None,
               as_json: JsonOpt = False):
    """Frequency-response and isolation report (PDF, one PNG per figure, summary.json).

    Example: aris-ctl report configs/aris.yaml --controller K_h2.npz -o report.pdf
    """
    from . import pipeline

    with progress(not as_json, "writing report..."):
        result = pipeline.report(config, controller, output, png_dir, summary, compare or (),
                                 tradeoff, jobs)
    for warning in pipeline.last_warnings():
        typer.echo(f"aris-ctl: warning: {warning}", err=True)
    if as_json:
        print_json(result.summary)
        return
    typer.echo(f"wrote {result.pdf} ({len(result.pngs)} PNGs, {result.summary_json})")
    for line in result.check.failure_lines():
        typer.echo(line)



for _name, _command in (("tradeoff", cli_studies.tradeoff_cmd),
                        ("montecarlo", cli_studies.montecarlo_cmd),
                        ("sweep", cli_studies.sweep_cmd),
                        ("simulate", cli_flight.simulate_cmd),
                        ("export", cli_flight.export_cmd)):
    app.command(_name)(_command)
