"""Discretization of a continuous controller at the sample rate.

* ``tustin``: s = (2/T)(z - 1)/(z + 1), optionally pre-warped so that the response is exact at
  one frequency w_p (s = (w_p / tan(w_p T/2)) (z - 1)/(z + 1)) [1]_;
* ``zoh``: exact at the samples for a piecewise-constant input, A_d = e^{AT} [1]_;
* ``matched``: poles and finite zeros mapped by z = e^{sT}, low-frequency gain matched (SISO
  only: MIMO transmission zeros do not map channel by channel) [1]_: the DC gain, or for a
  controller with m more zeros than poles at s = 0 (m < 0: integrators) the gain of
  K(s) ~ G0 s^m against K_d(z) ~ G0 ((z - 1)/T)^m (:func:`matched`).

Tustin and ZOH use the same python-control ``c2d`` call as the sampled-data check
(:func:`aris_ctl.analysis.sampled.discretize_controller`), so what is exported is what is
checked.

References
----------
.. [1] Franklin, Powell, Workman, *Digital Control of Dynamic Systems*, 3rd ed., secs. 6.2
   (matched pole-zero), 6.3 (Tustin with pre-warping), 4.3 (ZOH equivalent).
"""

from __future__ import annotations

import control as ct
import numpy as np

from ..analysis.sampled import discretize_controller
from ..core.errors import ConfigError

METHODS = ("tustin", "zoh", "matched")


def check_rate(rate_hz, key: str = "--rate") -> float:
    """A positive finite sample rate in Hz, else ConfigError naming ``key``."""
    try:
        rate = float(rate_hz)
    except (TypeError, ValueError):
        raise ConfigError(key, "expected a sample rate in Hz (a positive number)",
                          rate_hz) from None
    if not (np.isfinite(rate) and rate > 0):
        raise ConfigError(key, "expected a positive, finite sample rate in Hz", rate_hz)
    return rate


def discretize(controller: ct.StateSpace, rate_hz: float, method: str = "tustin",
               prewarp_hz: float | None = None) -> ct.StateSpace:
    """The discrete controller (dt = 1/rate_hz) with the continuous one's signal names.

    Parameters
    ----------
    controller : control.StateSpace
        Continuous, named.
    rate_hz : float
        Sample rate in Hz.
    method : {'tustin', 'zoh', 'matched'}
    prewarp_hz : float, optional
        Tustin pre-warping frequency in Hz, below Nyquist.

    Raises
    ------
    ConfigError
        Unknown method, bad rate, pre-warping at or above Nyquist or with another method than
        tustin (zoh and matched have no pre-warping: it would be ignored), matched on a MIMO
        controller.

    Examples
    --------
    Tustin of 1/(s + 1) at 10 Hz: pole (1 - T/2)/(1 + T/2) = 0.9047619...

    >>> import control as ct
    >>> kd = discretize(ct.ss(ct.tf([1], [1, 1])), 10.0, "tustin")
    >>> kd.dt, round(float(kd.A[0, 0]), 7)
    (0.1, 0.9047619)
    """
    rate = check_rate(rate_hz)
    if method not in METHODS:
        raise ConfigError("--method", f"expected one of {', '.join(METHODS)}", method)
    if prewarp_hz is not None and method != "tustin":
        raise ConfigError("--prewarp", f"applies to --method tustin only (not {method}, which "
                          "has no pre-warping)", prewarp_hz)
    if prewarp_hz is not None and not 0 < prewarp_hz < rate / 2:
        raise ConfigError("--prewarp", f"must be in (0, {rate / 2:g}) Hz (below Nyquist)",
                          prewarp_hz)
    k = ct.ss(controller.A, controller.B, controller.C, controller.D)
    if method == "matched":
        if k.ninputs != 1 or k.noutputs != 1:
            raise ConfigError("--method", "matched pole-zero is defined for SISO controllers "
                              f"(this one is {k.noutputs}x{k.ninputs}); use tustin or zoh",
                              method)
        kd = matched(k, 1.0 / rate)
    else:
        kd = discretize_controller(k, rate, method, prewarp_hz if method == "tustin" else None)
    return ct.ss(kd.A, kd.B, kd.C, kd.D, 1.0 / rate, inputs=list(controller.input_labels),
                 outputs=list(controller.output_labels))


# a pole or zero with |s| T below this maps to z = 1 within rounding: it is taken at s = 0
ORIGIN_ST = 1e-10


def _zpk(k: ct.StateSpace) -> tuple[np.ndarray, np.ndarray, float]:
    """(finite zeros, poles, gain) of a SISO state-space, from its minimal realization:
    zeros by SLICOT AB08ND, poles by eig, the gain from the response at a point away from
    both (not from transfer-function coefficients, whose rounded leading terms would add
    spurious zeros near infinity)."""
    scale = max(float(np.abs(k.B).max() * np.abs(k.C).max()), 1e-300)
    k = ct.minreal(ct.ss(k.A, k.B, k.C, k.D), tol=1e-10 * np.sqrt(scale), verbose=False)
    poles = np.linalg.eigvals(np.asarray(k.A, float)) if k.nstates else np.zeros(0)
    zeros = np.atleast_1d(k.zeros()) if k.nstates else np.zeros(0)
    zeros = zeros[np.isfinite(zeros)]
    roots = np.concatenate([poles, zeros])
    size = 1.0 + (np.abs(roots).max() if roots.size else 0.0)
    s0 = next(s for s in size * np.exp(1j * (0.377 + 0.5 * np.arange(8)))
              if roots.size == 0 or np.min(np.abs(roots - s)) > 1e-3 * size)
    h0 = complex(np.squeeze(k(s0)))
    return zeros, poles, float(np.real(h0 * np.prod(s0 - poles) / np.prod(s0 - zeros)))


def matched(k: ct.StateSpace, dt: float) -> ct.StateSpace:
    """Matched pole-zero equivalent of a SISO ``k`` (module docstring) at sample time ``dt``.

    K(s) = g prod(s - z_i) / prod(s - p_i); the roots at s = 0 (|s| T < ``ORIGIN_ST``) are
    taken apart: with m = (zeros at 0) - (poles at 0) and the others z_n, p_n,
    K(s) ~ G0 s^m near s = 0, G0 = g prod(-z_n) / prod(-p_n), and
    K_d(z) = g_d prod(z - e^{z_i T}) / prod(z - e^{p_i T}) with
    g_d = G0 T^-m prod(1 - e^{p_n T}) / prod(1 - e^{z_n T}), so that K_d(z) ~ G0 ((z - 1)/T)^m
    near z = 1 (for m = 0 the DC gains are equal).

    Examples
    --------
    PI 2 + 3/s at 100 Hz: pole z = 1, zero e^{-0.015}, gain 0.03 / (1 - e^{-0.015}).

    >>> import control as ct
    >>> kd = matched(ct.ss(ct.tf([2, 3], [1, 0])), 0.01)
    >>> round(float(ct.ss2tf(kd).num[0][0][0]), 6), round(float(0.03 / (1 - np.exp(-0.015))), 6)
    (2.015037, 2.015037)
    """
    if not k.nstates:
        return ct.ss([], [], [], k.D, dt)
    zeros, poles, g = _zpk(k)
    if g == 0:   # no transfer at all (K = 0): the zero system
        return ct.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[0.0]], dt)
    z0, p0 = np.abs(zeros) * dt < ORIGIN_ST, np.abs(poles) * dt < ORIGIN_ST
    zn, pn, m = zeros[~z0], poles[~p0], int(z0.sum() - p0.sum())
    g0 = g * np.prod(-zn) / np.prod(-pn)
    gd = g0 * dt ** (-m) * np.prod(1 - np.exp(pn * dt)) / np.prod(1 - np.exp(zn * dt))
    zd = np.where(z0, 1.0, np.exp(zeros * dt))
    pd = np.where(p0, 1.0, np.exp(poles * dt))
    return ct.ss(ct.tf(np.real(gd * np.poly(zd)), np.real(np.poly(pd)), dt))
