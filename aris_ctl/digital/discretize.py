"""Discretization of a continuous controller at the sample rate.

* ``tustin``: s = (2/T)(z - 1)/(z + 1), optionally pre-warped so that the response is exact at
  one frequency w_p (s = (w_p / tan(w_p T/2)) (z - 1)/(z + 1)) [1]_;
* ``zoh``: exact at the samples for a piecewise-constant input, A_d = e^{AT} [1]_;
* ``matched``: poles and finite zeros mapped by z = e^{sT}, low-frequency gain matched (SISO
  only: MIMO transmission zeros do not map channel by channel) [1]_: the DC gain, or for a
  controller with m more zeros than poles at s = 0 (m < 0: integrators) the gain of
  K(s) ~ G0 s^m against K_d(z) ~ G0 ((z - 1)/T)^m
  (:func:`aris_ctl.analysis.matched.matched`).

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

from ..analysis.matched import matched
from ..analysis.sampled import discretize_controller
from ..core.errors import ConfigError

METHODS = ("tustin", "zoh", "matched")
__all__ = ["METHODS", "REPRESENTATION_TOL", "check_rate", "discretize", "matched",
           "relative_errors", "representation_error"]
# the discrete controller's response must be its continuous one's to 1 % up to rate / 1000
REPRESENTATION_TOL = 1e-2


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
    kd = discretize_controller(k, rate, method, prewarp_hz)
    error, f_hz = representation_error(k, kd, method, prewarp_hz)
    if not error <= REPRESENTATION_TOL:
        raise ConfigError("--rate", f"at {rate:g} Hz the discrete controller misses its "
                          f"continuous response by {error:.3g} (relative) at {f_hz:.3g} Hz in "
                          "double precision (its poles crowd z = 1); expected a rate at which "
                          f"it is represented within {REPRESENTATION_TOL:g}", rate_hz)
    return ct.ss(kd.A, kd.B, kd.C, kd.D, 1.0 / rate, inputs=list(controller.input_labels),
                 outputs=list(controller.output_labels))


def representation_error(k: ct.StateSpace, kd: ct.StateSpace, method: str,
                         prewarp_hz: float | None = None,
                         points: int = 60) -> tuple[float, float]:
    """(largest relative error, its frequency in Hz) of the discrete controller ``kd``'s
    double-precision response against the continuous ``k``'s, up to 1e-3 x the rate.

    Tustin maps z = e^{jwT} exactly to s = j c tan(wT/2) (c = 2/T, or w_p / tan(w_p T/2)
    pre-warped), so against K(j c tan(wT/2)) its error is rounding alone; zoh and matched
    are compared at s = jw, where their own error is about wT/2 <= 3.2e-3. Relative per
    frequency by :func:`relative_errors`.
    At rates far above the controller's poles, e^{pT} rounds towards 1 and the response of
    the slow poles is lost first: the ARIS h2 design (poles 0.0094-2940 rad/s) is within
    5e-6 at 1 kHz and off by a factor 2 at 0.0065 Hz at 1 MHz.
    """
    from ..core.fastfreq import freqresp

    T = kd.dt
    f = np.geomspace(min(1e-3, 1e-6 / T), 1e-3 / T, points)
    w = 2 * np.pi * f
    s = 1j * w
    if method == "tustin":
        c = 2 / T if not prewarp_hz else 2 * np.pi * prewarp_hz / np.tan(np.pi * prewarp_hz * T)
        s = 1j * c * np.tan(w * T / 2)
    with np.errstate(all="ignore"):
        hc = freqresp(k.A, k.B, k.C, k.D, s)
        err = relative_errors(hc, freqresp(kd.A, kd.B, kd.C, kd.D, np.exp(1j * w * T)))
    if not np.isfinite(err).all():
        return np.inf, float(f[np.argmin(np.isfinite(err))])
    j = int(np.argmax(err))
    return float(err[j]), float(f[j])


def relative_errors(h: np.ndarray, hq: np.ndarray) -> np.ndarray:
    """sigma_max(H - H_q) / max(sigma_max(H), 1e-3 ||H||_inf) per frequency (responses of
    shape (K, p, m)): relative to the response where the controller acts and to -60 dB of
    its peak elsewhere (a Tustin controller has zeros at Nyquist, where a plain relative
    error is meaningless)."""
    norm = np.linalg.norm(h, 2, axis=(1, 2))
    norm = np.maximum(norm, 1e-3 * norm.max() + 1e-300)
    return np.linalg.norm(h - hq, 2, axis=(1, 2)) / norm

