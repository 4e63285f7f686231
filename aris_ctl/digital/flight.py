"""From a continuous controller to a verified flight controller: reduce, discretize, check.

:func:`flight_controller` reduces (a given order, or ``"auto"``: the smallest order whose
discrete controller passes :func:`~aris_ctl.analysis.check.run_check`), discretizes at the
rate and, with a config, runs the gate on the result. :func:`isolation_loss` compares the
transmissibility of the result (sampled-data loop) with that of the full continuous design,
a basis-independent comparison (transfer functions, not realizations).

Order search: the full order is checked first (when it fails, no order is searched: a
truncation does not repair a loop that fails at full order; the reasons are returned). Then
a bisection over [unstable states, full order] for the smallest passing order, which
assumes that passing is monotone in the order; every order it returns has itself passed
the check (the final confirm is the check of that order).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core.errors import ConfigError
from ..synthesis.reduction import Reduction, reduce_controller, smallest_passing
from .discretize import discretize

LOSS_HZ = (0.1, 1.0, 10.0)
# |z| above this is a pole outside the unit circle, not the rounding of an integrator (z = 1)
UNSTABLE_Z = 1 + 1e-6


@dataclass
class FlightController:
    discrete: object  # control.StateSpace, dt > 0
    reduction: Reduction
    method: str
    rate_hz: float
    prewarp_hz: float | None
    check: object = None  # CheckResult of the discrete controller (with a config)
    searched: list = field(default_factory=list)  # (order, passed)
    isolation_lost_db: dict = field(default_factory=dict)  # f -> worst-axis dB
    warnings: list = field(default_factory=list)  # one line each (rate_warning)


def _checked(config, model, k, order, rate, method, prewarp):
    from ..analysis.check import run_check

    red = reduce_controller(k, order)
    kd = discretize(red.controller, rate, method, prewarp)
    return red, kd, run_check(config, model, kd)


def search_order(config, model, k, rate, method="tustin", prewarp=None):
    """(Reduction, discrete, CheckResult, searched) at the smallest passing order.

    Returns the full-order result (failing) when the full order fails (module docstring).
    """
    from ..synthesis.reduction import hankel_split

    _, nu = hankel_split(k)
    best = _checked(config, model, k, k.nstates, rate, method, prewarp)
    searched = [(best[0].order, best[2].ok)]  # the full order's minimal realization
    if not best[2].ok:
        return (*best, searched)
    def trial(order):
        t = _checked(config, model, k, order, rate, method, prewarp)
        return t[0].order, t[2].ok, t

    lo = max(nu, 1) if k.nstates else 0
    best = smallest_passing(trial, lo, k.nstates, best, searched)
    return (*best, searched)


def isolation_loss(config, model, k_full, kd, f_hz=LOSS_HZ) -> dict:
    """Worst-axis transmissibility increase (dB) of ``kd`` over ``k_full`` at ``f_hz``.

    Translational axes of the isolation point; positive: less isolation than the full
    continuous design.
    """
    from ..analysis.freqresp import frequency_data
    from ..analysis.sampled_loop import sampled_frequency_data, sampled_loop
    from ..config.sections.controller import parse_controller
    from ..config.sections.requirements import parse_requirements

    point = parse_requirements(config).isolation.point
    spec = parse_controller(config)
    f = np.asarray(f_hz, float)
    full = frequency_data(model, k_full, f, point=point)
    amp = spec.amplifier_bandwidth / (2 * np.pi) if spec.amplifier_bandwidth else None
    delay = spec.computational_delay if spec.computational_delay is not None else kd.dt
    from ..analysis.check import anti_alias_of

    loop = sampled_loop(model, kd, delay, amp, anti_alias_of(spec))
    disc = sampled_frequency_data(loop, model, f, point=point)
    lost = np.full(len(f), -np.inf)
    for a, b in zip(full.transmissibility, disc.transmissibility, strict=True):
        if a.name in ("x", "y", "z"):
            lost = np.maximum(lost, a.db(b.closed) - a.db(a.closed))
    return {float(fi): float(v) for fi, v in zip(f, lost, strict=True)}


def parse_order(text) -> int | str | None:
    """``--order``: None, ``auto`` or a non-negative integer (else ConfigError)."""
    if text is None or text == "auto":
        return text
    try:
        value = int(str(text))
    except ValueError:
        raise ConfigError("--order", "expected a number of states or 'auto'", text) from None
    if value < 0:
        raise ConfigError("--order", "expected a non-negative number of states", text)
    return value


def flight_controller(k, rate_hz, order=None, method="tustin", prewarp_hz=None,
                      config=None, model=None) -> FlightController:
    """Reduce (``order``: None keeps the full order, an int, or ``"auto"``), discretize,
    and with ``config``/``model`` check and measure the isolation lost.

    Raises
    ------
    ConfigError
        ``order="auto"`` without a config, a bad order, rate, method or pre-warping.
    """
    if order == "auto" and config is None:
        raise ConfigError("--order", "'auto' needs --config (the requirements to keep)", order)
    warnings = [w for w in [rate_warning(k, rate_hz)] if w]
    searched = []
    if order == "auto":
        red, kd, result, searched = search_order(config, model, k, rate_hz, method,
                                                 prewarp_hz)
    else:
        red = reduce_controller(k, k.nstates if order is None else order)
        kd = discretize(red.controller, rate_hz, method, prewarp_hz)
        if config is None:
            check_stable_alone(kd)
        result = None
        if config is not None:
            from ..analysis.check import run_check

            result = run_check(config, model, kd)
    out = FlightController(kd, red, method, float(rate_hz), prewarp_hz, result, searched,
                           warnings=warnings)
    if config is not None:
        out.isolation_lost_db = isolation_loss(config, model, k, kd)
    return out


def rate_warning(k, rate_hz: float, flat: float = 0.1) -> str | None:
    """A warning when the continuous controller ``k`` is flat below the Nyquist frequency
    (its response within ``flat`` relative of its value at 1e-3 Nyquist), i.e. all its
    dynamics lie above it: the discrete controller is then nearly a static gain (an export
    at 0.001 Hz of a design acting from 0.01 Hz up). Not refused: a gain with a roll-off
    above Nyquist is that by design, and only the loop (``--config``) can tell.

    Returns
    -------
    str or None
        The warning (naming Nyquist and the slowest pole), None when the controller acts
        below Nyquist or is a static gain.
    """
    from ..core.fastfreq import freqresp

    if not k.nstates:
        return None
    nyquist = 0.5 * rate_hz
    f = np.geomspace(1e-3 * nyquist, nyquist, 60)
    with np.errstate(all="ignore"):
        h = freqresp(k.A, k.B, k.C, k.D, 2j * np.pi * f)
        change = np.max(np.linalg.norm(h - h[:1], 2, axis=(1, 2)))
        scale = np.linalg.norm(h[0], 2)
    if not (np.isfinite(change) and change <= flat * scale):
        return None
    wn = np.abs(np.linalg.eigvals(np.asarray(k.A, float))) / (2 * np.pi)
    return (f"the controller is flat below the Nyquist frequency {nyquist:.4g} Hz of "
            f"{rate_hz:g} Hz (its slowest pole at {wn.min():.4g} Hz): the discrete controller "
            "is nearly a static gain; judge it with --config or export at a higher rate")


def max_abs_pole(kd) -> float:
    """The largest |z| of the poles of a discrete controller (0 for a static gain)."""
    if not kd.nstates:
        return 0.0
    return float(np.max(np.abs(np.linalg.eigvals(np.asarray(kd.A, float)))))


def check_stable_alone(kd) -> None:
    """Refuse a discrete controller with poles outside the unit circle when no config says
    what loop it closes: it diverges on its own, which is right only for a loop that is
    stable with it (``--config`` judges that). Integrators (|z| = 1) are kept.

    Raises
    ------
    ConfigError
        (``CONTROLLER``) naming the pole's |z| and its equivalent s = ln|z| / T.
    """
    zmax = max_abs_pole(kd)
    if zmax > UNSTABLE_Z:
        raise ConfigError("CONTROLLER", f"the discrete controller is unstable on its own (a "
                          f"pole at |z| = {zmax:.6g}, s = {np.log(zmax) / kd.dt:+.4g} 1/s, "
                          f"outside the unit circle at {1 / kd.dt:g} Hz): give --config to "
                          "judge the closed loop it is meant for")
