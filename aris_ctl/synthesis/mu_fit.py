"""The D fit of the D-K iteration: stable, minimum-phase D(s) with |D(jw)| ~ d, and the
D-scaled plant diag(D(s), I) P diag(D(s)^-1, I).

References
----------
.. [1] G. J. Balas, J. C. Doyle, K. Glover, A. Packard, R. Smith, *mu-Analysis and Synthesis
   Toolbox (mu-Tools) User's Guide*, MUSYN / The MathWorks 1993 (``fitmag``).
.. [2] K. Zhou, J. C. Doyle, K. Glover, *Robust and Optimal Control*, Prentice Hall 1996,
   ch. 11 (D-K iteration).
"""

from __future__ import annotations

import control
import numpy as np

from ..core.fastfreq import freqresp as fast_freqresp
from ..design.plant import PartitionedPlant


def freqresp(mats: tuple[np.ndarray, ...], w: np.ndarray) -> np.ndarray:
    """Frequency response (out, in, len(w)) of (A, B, C, D)
    (:func:`aris_ctl.core.fastfreq.freqresp`, frequency axis last)."""
    return np.moveaxis(fast_freqresp(*mats, 1j * np.asarray(w, float)), 0, -1)


def _zpk_mag(theta: np.ndarray, w: np.ndarray, order: int) -> np.ndarray:
    """log |k prod (s + z_i) / (s + p_i)| at s = jw, z_i = exp(.), p_i = exp(.) > 0."""
    out = np.full(w.shape, theta[0])
    for i in range(order):
        out += 0.5 * (np.log(w ** 2 + np.exp(2 * theta[1 + i]))
                      - np.log(w ** 2 + np.exp(2 * theta[1 + order + i])))
    return out


def _own_fit(w: np.ndarray, d: np.ndarray, order: int, weight: np.ndarray) -> control.StateSpace:
    """Stable, minimum-phase fit of |d(jw)| by weighted least squares on log |.| (real poles
    and zeros, parametrized by their logarithms: stable and minimum phase by construction)."""
    from scipy.optimize import least_squares

    logd, sw = np.log(d), np.sqrt(weight)
    if order == 0:
        return control.ss([], [], [], [[float(np.exp(np.average(logd, weights=weight)))]])
    corners = np.log(np.geomspace(w[0], w[-1], order + 2)[1:-1])
    theta0 = np.concatenate([[np.mean(logd)], corners, corners + 1e-3])
    lo, hi = np.log(w[0]), np.log(w[-1])     # corners inside the grid: no slow, fast modes
    bounds = ([-np.inf] + [lo] * 2 * order, [np.inf] + [hi] * 2 * order)
    res = least_squares(lambda t: sw * (_zpk_mag(t, w, order) - logd), theta0, bounds=bounds)
    t = res.x
    zeros, poles = -np.exp(t[1:1 + order]), -np.exp(t[1 + order:])
    gain = np.exp(t[0])    # |k prod (s+z)/(s+p)| -> k at high frequency
    return control.ss(control.zpk(zeros, poles, gain))


def _slicot_fit(w: np.ndarray, d: np.ndarray, order: int) -> control.StateSpace | None:
    try:
        from slycot import sb10yd

        n, A, B, C, D = sb10yd(0, 1, len(w), d.astype(float), np.zeros_like(d), w, order, 0)
    except Exception:  # noqa: BLE001 - slycot missing or SB10YD failed: the own fit remains
        return None
    sys = control.ss(A[:n, :n], B[:n], C[:, :n], D) if n else control.ss([], [], [], D)
    return sys if _stable_minphase(sys, (w[0] / 3, 3 * w[-1])) else None


def _stable_minphase(sys: control.StateSpace, band: tuple[float, float]) -> bool:
    """Poles and zeros in the open left half plane with moduli in ``band`` (rad/s)."""
    D = float(np.asarray(sys.D).ravel()[0])
    if not np.isfinite(D) or abs(D) < 1e-12:
        return False
    if sys.nstates == 0:
        return True
    A, B, C = (np.asarray(m, float) for m in (sys.A, sys.B, sys.C))
    roots = np.concatenate([np.linalg.eigvals(A), np.linalg.eigvals(A - B @ C / D)])
    return bool(np.all(roots.real < 0) and np.all(np.abs(roots) >= band[0])
                and np.all(np.abs(roots) <= band[1]))


def fit_scaling(w: np.ndarray, d: np.ndarray, order: int,
                weight: np.ndarray | None = None) -> tuple[control.StateSpace, float]:
    """Stable, minimum-phase SISO D(s) with |D(jw)| ~ d (SB10YD or own fit, the better).

    Parameters
    ----------
    w : ndarray
        Frequencies (rad/s), increasing.
    d : ndarray
        Positive scalings at ``w``.
    order : int
    weight : ndarray, optional
        Relative importance of each frequency in (0, 1] (the iteration uses (mu / peak)^4:
        the fit matters where mu is near its peak); default 1.

    Returns
    -------
    (control.StateSpace, float)
        The fit and its largest weighted log10 magnitude error on the data.
    """
    weight = np.ones_like(d) if weight is None else np.asarray(weight, float)
    cands = [c for c in (_slicot_fit(w, d, order), _own_fit(w, d, order, weight))
             if c is not None]
    best, err = None, np.inf
    for c in cands:
        mag = np.abs(freqresp((np.asarray(c.A), np.asarray(c.B), np.asarray(c.C),
                                np.asarray(c.D)), w)[0, 0])
        e = float(np.max(weight * np.abs(np.log10(mag / d))))
        if e < err:
            best, err = c, e
    if float(np.asarray(best.D).ravel()[0]) < 0:
        best = -best
    return best, err


def _inverse(sys: control.StateSpace) -> control.StateSpace:
    A, B, C, D = (np.atleast_2d(np.asarray(m, float)) for m in (sys.A, sys.B, sys.C, sys.D))
    Di = 1.0 / D[0, 0]
    if sys.nstates == 0:
        return control.ss([], [], [], [[Di]])
    return control.ss(A - B @ C * Di, B * Di, -C * Di, [[Di]])


def scaled_plant(plant: PartitionedPlant, st, fits: list) -> PartitionedPlant:
    """diag(D(s), I) P diag(D(s)^-1, I): each group's fit on its z and its inverse on its w
    (``st``: the :class:`aris_ctl.synthesis.mu.MuStructure`, its ``groups()``)."""
    left = [control.ss([], [], [], [[1.0]])] * (len(plant.z) + len(plant.y))
    right = [control.ss([], [], [], [[1.0]])] * (len(plant.w) + len(plant.u))
    for g, fit in zip(st.groups(), fits, strict=True):
        inv = _inverse(fit)
        for i in g:
            left[i], right[i] = fit, inv
    L, R = control.append(*left), control.append(*right)
    P = control.ss(plant.A, plant.B, plant.C, plant.D)
    S = L * P * R
    A, B, C, D = (np.asarray(m, float) for m in (S.A, S.B, S.C, S.D))
    nw, nz = len(plant.w), len(plant.z)
    return PartitionedPlant(A, B[:, :nw], B[:, nw:], C[:nz], C[nz:], D[:nz, :nw], D[:nz, nw:],
                            D[nz:, :nw], D[nz:, nw:], plant.w, plant.u, plant.z, plant.y,
                            meta=plant.meta)
