"""Verification of a D,G-Q result (:mod:`.mu_youla`): the robust-performance mu of a
controller from its own frequency response, and its balanced truncation where that keeps mu.

Every bound is the D-G upper bound of :func:`~.dscales.dg_bound` evaluated exactly on the
loop of :func:`~.mu_loop.controller_loop`, so a start of its local optimization changes only
how tight it is. The accepted D,G-Q step's own scalings certify its level at every point;
from Osborne's scaling alone the optimization stops up to 8 % above the LMI optimum where it
converges slowly (configs/aris.yaml, the mixed design: 0.9640 / 0.9416 against the LMI's
0.9391 / 0.8738 at two points; 2000 L-BFGS iterations do not close it), which made the
reported peak depend on the machine. So the result is verified from both, the truncation
from the full order's, and the largest point of each peak (robust performance, robust
stability) re-centred (:func:`~.dscales.tighten_peak`) until the largest is a re-centred one.

References
----------
.. [1] P. M. Young, M. P. Newlin, J. C. Doyle, "Computing bounds for the mixed mu problem",
   Int. J. Robust Nonlinear Control 5, 573-590, 1995.
"""

from __future__ import annotations

import control
import numpy as np

from .dscales import dg_bound, tighten_peak
from .mu_loop import controller_loop
from .result import channel_norms
from .youla import truncated_controller

REDUCTION_MU_TOL = 0.01  # a truncation may raise the robust-performance peak by 1 %


def verified_mu(pr, K: tuple, starts: list | None = None, full: bool = False):
    """Fresh robust-performance mu upper bounds of the loop with controller K (tuple, plant
    coordinates) at every point: K(jw) from its own realization, D-G from Osborne's scaling
    or the packed ``starts`` (one per point; exact on this loop either way, a start sets only
    how tight: module docstring); with ``full`` also the packed scalings reached."""
    sys = control.ss(*K)
    structures = [pr.structure(pt) for pt in pr.points]
    mats = [controller_loop(pt, np.asarray(sys(1j * pt.w)).reshape(pr.nu, pr.ny))
            for pt in pr.points]
    out = [dg_bound(m, b, None if starts is None else starts[i], full=True)
           for i, (m, b) in enumerate(zip(mats, structures, strict=True))]
    mu, zs = np.array([m for m, _ in out]), [z for _, z in out]
    for part in (slice(0, pr.n_rp), slice(pr.n_rp, len(mats))):   # both peaks re-centred
        mu[part], zs[part] = tighten_peak(mu[part], zs[part], mats[part], structures[part])
    return (mu, zs) if full else mu


def peaks(pr, mu: np.ndarray) -> tuple[float, float]:
    """(robust-performance peak, robust-stability peak) of per-point bounds."""
    return float(mu[:pr.n_rp].max()), float(mu[pr.n_rp:].max(initial=0.0))


def reduced(pr, plant, K, verified: tuple, region) -> tuple[tuple, tuple]:
    """The balanced truncation of :func:`truncated_controller` when both its mu peaks are
    within REDUCTION_MU_TOL of the full order's, else K itself; with its (mu, scalings) of
    :func:`verified_mu` (``verified``: the full order's)."""
    ref = channel_norms(plant, K, mixed=True, hinf=False)   # the H2 norm truncation keeps
    Kr, _ = truncated_controller(plant, K, ref, pr.gamma, region, pr.data.h2_opt)
    if Kr[0].shape[0] < K[0].shape[0]:
        mu_r, z_r = verified_mu(pr, Kr, verified[1], full=True)
        if all(r <= f * (1 + REDUCTION_MU_TOL)
               for r, f in zip(peaks(pr, mu_r), peaks(pr, verified[0]), strict=True)):
            return Kr, (mu_r, z_r)
    return K, verified
