"""Matched pole-zero equivalent of a SISO controller (Franklin, Powell, Workman, *Digital
Control of Dynamic Systems*, 3rd ed., sec. 6.2): poles and finite zeros mapped by z = e^{sT},
the low-frequency gain matched (the DC gain, or with roots at s = 0 that of G0 s^m).

Here (not in :mod:`aris_ctl.digital`) because the sampled-data check of a continuous design
discretizes it by the config's ``controller.discretization`` too.
"""

from __future__ import annotations

import control as ct
import numpy as np

# a pole or zero with |s| T below this maps to z = 1 within rounding: it is taken at s = 0
ORIGIN_ST = 1e-10


def siso_zpk(k: ct.StateSpace, radius: float | None = None
             ) -> tuple[np.ndarray, np.ndarray, float]:
    """(finite zeros, poles, gain) of a SISO state-space, from its minimal realization:
    zeros by SLICOT AB08ND, poles by eig, the gain from the response at a point away from
    both (not from transfer-function coefficients, whose rounded leading terms would add
    spurious zeros near infinity).

    The point is the first of eight on the circle of ``radius`` (default 1 + the largest
    |root|; 1, the unit circle, for a discrete channel) farther than 1e-3 ``radius`` from
    every root (the last one if none is).
    """
    scale = max(float(np.abs(k.B).max() * np.abs(k.C).max()), 1e-300)
    k = ct.minreal(ct.ss(k.A, k.B, k.C, k.D, k.dt), tol=1e-10 * np.sqrt(scale),
                   verbose=False)
    poles = np.linalg.eigvals(np.asarray(k.A, float)) if k.nstates else np.zeros(0)
    zeros = np.atleast_1d(k.zeros()) if k.nstates else np.zeros(0)
    zeros = zeros[np.isfinite(zeros)]
    roots = np.concatenate([poles, zeros])
    if radius is None:
        radius = 1.0 + (np.abs(roots).max() if roots.size else 0.0)
    for s0 in radius * np.exp(1j * (0.377 + 0.5 * np.arange(8))):
        if roots.size == 0 or np.min(np.abs(roots - s0)) > 1e-3 * radius:
            break
    h0 = complex(np.squeeze(k(s0)))
    return zeros, poles, float(np.real(h0 / (np.prod(s0 - zeros) / np.prod(s0 - poles))))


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
    zeros, poles, g = siso_zpk(k)
    if g == 0:   # no transfer at all (K = 0): the zero system
        return ct.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[0.0]], dt)
    z0, p0 = np.abs(zeros) * dt < ORIGIN_ST, np.abs(poles) * dt < ORIGIN_ST
    zn, pn, m = zeros[~z0], poles[~p0], int(z0.sum() - p0.sum())
    g0 = g * np.prod(-zn) / np.prod(-pn)
    gd = g0 * dt ** (-m) * np.prod(1 - np.exp(pn * dt)) / np.prod(1 - np.exp(zn * dt))
    zd = np.where(z0, 1.0, np.exp(zeros * dt))
    pd = np.where(p0, 1.0, np.exp(poles * dt))
    return ct.ss(ct.tf(np.real(gd * np.poly(zd)), np.real(np.poly(pd)), dt))
