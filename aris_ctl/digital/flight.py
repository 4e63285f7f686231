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
    searched = []
    if order == "auto":
        red, kd, result, searched = search_order(config, model, k, rate_hz, method,
                                                 prewarp_hz)
    else:
        red = reduce_controller(k, k.nstates if order is None else order)
        kd = discretize(red.controller, rate_hz, method, prewarp_hz)
        result = None
        if config is not None:
            from ..analysis.check import run_check

            result = run_check(config, model, kd)
    out = FlightController(kd, red, method, float(rate_hz), prewarp_hz, result, searched)
    if config is not None:
        out.isolation_lost_db = isolation_loss(config, model, k, kd)
    return out
