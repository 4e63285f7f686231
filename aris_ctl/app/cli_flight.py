"""The time-domain and flight-code commands: ``simulate`` and ``export``.

Registered on the ``aris-ctl`` app in :mod:`.cli`.
"""

# No `from __future__ import annotations` in the CLI modules: typer reads every command's
# annotations on every call, and string annotations cost ~17 ms of eval per call
# (tests/test_cli_startup.py).

from pathlib import Path
from typing import Annotated, Optional

import typer

from ..core.signals import from_ct
from .cli_support import ConfigArg, JsonOpt, guarded, print_json, progress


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
    nonlinear: Annotated[Optional[bool], typer.Option(
        "--nonlinear/--no-nonlinear",
        help="Also run the sympy nonlinear model [default: on; with --controller off: the "
        "loop closed around it about doubles a run on ARIS: 4-9 s against 2-3 s].")] = None,
    controller: Annotated[Optional[Path], typer.Option(
        "--controller", help="Close the loop with K.npz (linear, and currents saturated at "
        "the config's current_limit; with --nonlinear also around the nonlinear model, same "
        "clip).")] = None,
    as_json: JsonOpt = False,
):
    """Time responses of a scenario: nonlinear and linear models, CSV and a PNG plot.

    Exit 0 when written, 1 when the nonlinear run leaves the model's domain (the flotor
    would be on its stops: out of the ARIS assembly chains' reach, or a MIM point past
    stops.gap; nothing written), 2 on bad input.

    Example: aris-ctl simulate configs/aris.yaml --scenario sine_force --no-nonlinear -o sim/
    """
    from ..core.fileset import check_outputs
    from . import simulate

    inputs = [("CONFIG", config), ("--controller", controller)]
    check_outputs(folders=[("-o", output_dir)], inputs=inputs)

    if controller is not None:
        with progress(not as_json, "simulating the closed loop..."):
            cfg, found, runs = simulate.simulate_closed_loop(
                config, controller, scenario, output_dir, amplitude=amplitude,
                frequency=frequency, duration=duration, nonlinear=bool(nonlinear))
            summary = simulate.write_closed_loop_simulation(output_dir, cfg, found, runs,
                                                            inputs)
        if as_json:
            print_json(summary)
            return
        width = max(map(len, summary["peaks"]), default=0)
        for label, peak in summary["peaks"].items():
            typer.echo(f"{label:{width}s} peak |rel_pos| {peak['rel_pos_m']:.4g} m, peak |current| "
                       f"{peak['current_a']:.4g} A ({from_ct(peak['coil'])})")
        typer.echo("wrote " + ", ".join(summary["files"]))
        return
    with progress(not as_json, "simulating..."), simulate.FigureHelper() as helper:
        cfg, found, runs = simulate.simulate(config, scenario, nonlinear is not False,
                                             amplitude=amplitude,
                                             frequency=frequency, duration=duration,
                                             out_dir=output_dir, helper=helper)
        summary = simulate.write_simulation(output_dir, cfg, found, runs, inputs[:1], helper)
    if as_json:
        print_json(summary)
        return
    for label, peak in summary["peaks"].items():
        typer.echo(f"peak |response| {label:24s} {peak:.6g}")
    if "nonlinear_vs_linear" in summary:
        d = summary["nonlinear_vs_linear"]
        rel = d["max_relative_difference"]
        typer.echo(f"nonlinear vs {d['reference']}: max difference {d['max_abs_difference']:.3g}"
                   + (f" ({rel:.3g} relative)" if rel is not None else " (zero reference)"))
    typer.echo("wrote " + ", ".join(summary["files"]))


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
    2 on bad input. Example:
    aris-ctl export K_h2.npz --config configs/mim.yaml --order auto -o flight/
    """
    from . import studies

    with progress(not as_json, "reducing, discretizing, checking..."):
        s = studies.export(controller, output, rate, order, method, prewarp, config)
    if as_json:
        print_json(s)
    else:
        print_export(s)
    if "check_passed" in s and not s["check_passed"]:
        raise typer.Exit(1)


def print_export(s: dict) -> None:
    typer.echo(f"order {s['order']} of {s['full_order']} ({s['unstable_states_kept']} "
               f"unstable kept), {s['method']} at {s['rate_hz']:g} Hz")
    # K - K_r is a difference of nearly equal systems: its norm is not read below ~1e-10 ||K||
    # (rounding), so dropping states of negligible Hankel singular values can show an error
    # above their a priori bound; said so rather than left to look like a broken bound
    rounding = s["error_inf"] <= 1e-10 * s["controller_norm_inf"]
    typer.echo(f"||K - K_r||_inf = {s['error_inf']:.4g}"
               + (", the rounding level of ||K||" if rounding else "")
               + f" (a priori bound {s['error_bound_inf']:.4g}; ||K||_inf = "
               f"{s['controller_norm_inf']:.4g})")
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
                   + _float_verdict(p) + (
                       f", float loop max |z| {p['float_loop_max_abs_pole']:.6g}"
                       if "float_loop_max_abs_pole" in p else ""))
    for warning in s.get("warnings", []):
        typer.echo(f"aris-ctl: warning: {warning}", err=True)
    if s["written"]:
        typer.echo("wrote " + ", ".join(s["files"]))
    else:
        typer.echo("aris-ctl: no order passes check; nothing written", err=True)


def _float_verdict(precision: dict) -> str:
    """What the single-precision errors (and the double sections') mean for the form to fly."""
    if not precision.get("sos_double_usable", True):
        return (f" (the sections are not usable even in double, "
                f"{precision['sos_double_max_relative_error']:.2g}: fly the state-space form"
                + ("" if precision.get("ss_float_usable", True) else " in double precision")
                + ")")
    if precision["sos_float_usable"]:
        return ""
    if precision.get("ss_float_usable", True):
        return " (float sections not usable: fly the state-space form)"
    return (" (neither float form is usable at this rate: run the controller in double "
            "precision or lower the rate)")
