"""Sampled-data stability of the isolation loop at the controller's sample rate.

The continuous model P (coil currents -> the controller's measurements) is discretized exactly
by a zero-order hold at T = 1/f_s; the computational delay is ``n = ceil(tau / T)`` whole
samples (a delay line on the currents: the value computed at step k reaches the coils at
k + n; a fractional delay is rounded up, the conservative side); a continuous controller is
discretized by Tustin, pre-warped at ``prewarp_hz`` when given. The discrete closed loop
u = K_d y is stable iff every eigenvalue lies inside the unit circle. Exact at the sampling
instants for a ZOH plant; intersample ripple is not part of a stability verdict.
Here: the delay line, the controller's discretization and the verdict's record; the loop and
:func:`~aris_ctl.analysis.sampled_loop.sampled_stability` are in ``sampled_loop``.

References
----------
.. [1] Franklin, Powell, Workman, *Digital Control of Dynamic Systems*, 3rd ed., secs. 4.3
   (ZOH equivalent), 6.3 (Tustin with pre-warping), 4.3.4 (delay states).
"""

from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np

from ..core.errors import ConfigError
from .systems import as_statespace

# The computational delay is n whole samples, n x (coils) states of the sampled loop: beyond
# this many, the loop's frequency analysis (margins, disk, transmissibility) takes minutes
# (30 samples on MIM's 8 coils: 35 s; 100: over 5 min) and a rate of 1e300 Hz asks for a
# delay line of 1e297 samples. A delay of more samples is a controller stepped far faster
# than it computes; such a rate is refused with what it puts the delay at.
MAX_DELAY_SAMPLES = 32


@dataclass
class SampledStability:
    sample_rate_hz: float
    delay_samples: int
    method: str
    stable: bool
    max_abs_pole: float
    slowest_pole_hz: float  # equivalent continuous frequency of the largest |z| pole


def delay_samples(delay_s: float, dt: float) -> int:
    """Whole samples of a computational delay (a fraction rounded up: the conservative side).

    Examples
    --------
    >>> delay_samples(1e-3, 1e-3), delay_samples(1.5e-3, 1e-3)
    (1, 2)
    """
    return int(np.ceil(delay_s / dt - 1e-9)) if delay_s > 0 else 0


def checked_delay_samples(delay_s: float, dt: float,
                          key: str = "controller.computational_delay") -> int:
    """:func:`delay_samples`, at most :data:`MAX_DELAY_SAMPLES`.

    Raises
    ------
    ConfigError
        (``key``) naming the delay, the rate and the samples they make.

    Examples
    --------
    >>> checked_delay_samples(1e-3, 1e-4)
    10
    """
    with np.errstate(over="ignore"):
        samples = np.ceil(float(np.float64(delay_s) / np.float64(dt)) - 1e-9)  # inf: too many
    if samples > MAX_DELAY_SAMPLES:
        raise ConfigError(key, f"a computational delay of {delay_s:g} s at {1 / dt:g} Hz is "
                          f"{samples:.4g} samples of delay (at most {MAX_DELAY_SAMPLES} are "
                          "modelled: lower the sample rate or the delay)")
    return delay_samples(delay_s, dt)


def delay_line(n_inputs: int, samples: int, dt: float) -> ct.StateSpace:
    """z^-samples on each of n_inputs channels as a discrete state-space."""
    if samples == 0:
        return ct.ss([], [], [], np.eye(n_inputs), dt)
    n = samples * n_inputs
    a = np.zeros((n, n))
    a[n_inputs:, :-n_inputs] = np.eye(n - n_inputs)
    b = np.zeros((n, n_inputs))
    b[:n_inputs] = np.eye(n_inputs)
    c = np.zeros((n_inputs, n))
    c[:, -n_inputs:] = np.eye(n_inputs)
    return ct.ss(a, b, c, np.zeros((n_inputs, n_inputs)), dt)


def discretize_controller(controller, sample_rate_hz: float, method: str = "tustin",
                          prewarp_hz: float | None = None) -> ct.StateSpace:
    """``controller`` discretized at ``sample_rate_hz`` by ``method`` (tustin, pre-warped at
    ``prewarp_hz`` when given; zoh; matched, SISO only); a discrete one is returned as is.

    Raises
    ------
    ConfigError
        (``controller.discretization``) matched on a MIMO controller.
    """
    k = as_statespace(controller, "controller")
    if k.dt not in (0, None):
        return k
    dt = 1.0 / sample_rate_hz
    if method == "matched":
        from .matched import matched

        if k.ninputs != 1 or k.noutputs != 1:
            raise ConfigError("controller.discretization", "matched pole-zero is defined for "
                              f"SISO controllers (this one is {k.noutputs}x{k.ninputs}); use "
                              "tustin or zoh", method)
        return matched(ct.ss(k.A, k.B, k.C, k.D), dt)
    opts = {"prewarp_frequency": 2 * np.pi * prewarp_hz} \
        if prewarp_hz and method == "tustin" else {}
    return ct.c2d(ct.ss(k.A, k.B, k.C, k.D), dt, method=method, **opts)
