"""Order reduction of a controller by balanced truncation.

The controller K is split into its stable part (poles with Re < 0) and the rest (unstable and
imaginary-axis poles, kept exactly). The stable part is reduced by square-root balanced
truncation (SLICOT AB09MD, which performs the split itself); D is kept. For the stable part
G of order n with Hankel singular values s_1 >= ... >= s_n, truncation to order r obeys

    ||G - G_r||_inf <= 2 (s_{r+1} + ... + s_n)

(the "twice the tail" bound [1]_), and since the unstable part is kept exactly the same bound
holds for ||K - K_r||_inf. The achieved error is the exact H-infinity norm of the difference of
the stable parts, which is K - K_r (SLICOT AB13DD, [2]_; the stable parts by an additive
spectral split, :func:`stable_part`, so that marginal poles kept in both do not make the
error system's norm infinite).

References
----------
.. [1] Enns, "Model reduction with balanced realizations: an error bound and a frequency
   weighted generalization", Proc. 23rd IEEE CDC, 1984; Glover, Int. J. Control 39(6), 1984.
.. [2] Bruinsma, Steinbuch, "A fast algorithm to compute the H-infinity norm of a transfer
   function matrix", Systems & Control Letters 14, 1990 (AB13DD).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import control as ct
import numpy as np

from ..core.errors import ConfigError
from ..core.lti import linf_peak


@dataclass
class Reduction:
    """A reduced controller and what the reduction cost."""

    controller: ct.StateSpace
    order: int  # states of the reduced controller (stable part + kept unstable part)
    full_order: int
    unstable_states: int  # kept exactly
    hsv: np.ndarray  # Hankel singular values of the stable part, largest first
    bound: float  # a priori: 2 x sum of the truncated HSVs
    error_inf: float  # achieved ||K - K_r||_inf
    error_hz: float  # where it peaks
    norm_inf: float  # ||K||_inf, for the relative error


def peak_gain(sys: ct.StateSpace) -> tuple[float, float]:
    """(L-infinity norm, peak frequency in Hz) of a continuous or discrete state-space.

    SLICOT AB13DD on the realization (:func:`~aris_ctl.core.lti.linf_peak`); inf when a
    pole lies on the stability boundary.
    """
    dt = sys.dt if sys.isdtime(strict=True) else None
    try:
        peak, w = linf_peak(sys.A, sys.B, sys.C, sys.D, dt=dt)
    except Exception:  # slycot raises when A has eigenvalues on the boundary
        return float("inf"), float("nan")
    return peak, w / (2 * np.pi)


def stable_part(k: ct.StateSpace) -> ct.StateSpace:
    """The strictly proper part of ``k`` with poles Re < 0 (additive spectral split).

    Ordered real Schur form T = Z' A Z = [[A11, A12], [0, A22]] (A11 stable), then the
    Sylvester equation A11 X - X A22 = -A12 block-diagonalizes it [3]_; the stable part is
    (A11, (Z'B)_1 - X (Z'B)_2, (C Z)_1).

    References
    ----------
    .. [3] Golub, Van Loan, *Matrix Computations*, 4th ed., sec. 7.6 (block diagonalization).
    """
    import scipy.linalg as la

    a, b, c = (np.asarray(m, float) for m in (k.A, k.B, k.C))
    if a.size == 0:
        return ct.ss(np.zeros((0, 0)), np.zeros((0, k.ninputs)), np.zeros((k.noutputs, 0)),
                     np.zeros((k.noutputs, k.ninputs)))
    t, z, ns = la.schur(a, output="real", sort="lhp")
    zb, cz = z.T @ b, c @ z
    x = la.solve_sylvester(t[:ns, :ns], -t[ns:, ns:], -t[:ns, ns:])
    return ct.ss(t[:ns, :ns], zb[:ns] - x @ zb[ns:], cz[:, :ns],
                 np.zeros((k.noutputs, k.ninputs)))


def _ab09md(*args, **kwargs):
    """SLICOT AB09MD; an arithmetic failure of it is the controller's (bad input).

    Raises
    ------
    ConfigError
        The stable part cannot be split off (eigenvalues too close to tell apart, as for a
        controller file with A scaled by 1e50).
    """
    from slycot import ab09md
    from slycot.exceptions import SlycotArithmeticError

    try:
        return ab09md(*args, **kwargs)
    except SlycotArithmeticError as exc:
        reason = " ".join(str(exc).split()) or type(exc).__name__
        raise ConfigError("controller", "balanced truncation cannot split this controller "
                          f"into its stable and unstable parts (SLICOT AB09MD: {reason}); its "
                          "A is numerically ill-conditioned") from None


def hankel_split(k: ct.StateSpace) -> tuple[np.ndarray, int]:
    """(Hankel singular values of the stable part, number of non-stable states)."""
    a, b, c = (np.asarray(m, float) for m in (k.A, k.B, k.C))
    n = a.shape[0]
    if n == 0:   # a static gain: AB09MD refuses empty arrays
        return np.zeros(0), 0
    with warnings.catch_warnings():  # "order greater than the minimal order": expected here
        warnings.simplefilter("ignore")
        *_, ns, hsv = _ab09md("C", "B", "N", n, k.ninputs, k.noutputs, a, b, c, alpha=0.0,
                              nr=n, tol=0.0)
    return np.asarray(hsv[:ns], float), n - int(ns)


def reduce_controller(controller, order: int, measure: bool = True) -> Reduction:
    """Balanced truncation of ``controller`` to ``order`` states (module docstring).

    Parameters
    ----------
    controller : control.StateSpace
        Continuous-time, named (``y:*`` inputs, ``u:*`` outputs).
    order : int
        Target order; at least the number of non-stable states, at most the full order. The
        result is a balanced realization; at (or near) full order it is the minimal one, so
        ``Reduction.order`` may be below ``order`` (SLICOT drops states whose Hankel singular
        values are at rounding level).
    measure : bool
        Compute the achieved error and ||K||_inf (two AB13DD runs); without it both are NaN
        (an order search that judges each truncation on the closed loop instead).

    Returns
    -------
    Reduction

    Raises
    ------
    ConfigError
        ``--order`` outside [unstable states, full order] or a discrete controller.
    """
    k = controller
    if k.isdtime(strict=True):
        raise ConfigError("--order", "reduce the continuous controller, before discretizing")
    n = k.nstates
    hsv, nu = hankel_split(k)
    if not (nu <= order <= n):
        raise ConfigError("--order", f"must be between {nu} (the controller's unstable and "
                          f"marginal states, kept exactly) and {n} (its full order)", order)
    a, b, c = (np.asarray(m, float) for m in (k.A, k.B, k.C))
    if n == 0:
        kr = ct.ss(a, b, c, k.D)
    else:
        with warnings.catch_warnings():  # SLICOT lowers the order to the minimal one when the
            warnings.simplefilter("ignore")  # tail HSVs are at rounding level (e.g. full order)
            nr, ar, br, cr, *_ = _ab09md("C", "B", "N", n, k.ninputs, k.noutputs, a.copy(),
                                         b.copy(), c.copy(), alpha=0.0, nr=order, tol=0.0)
        order = int(nr)
        kr = ct.ss(ar[:nr, :nr], br[:nr], cr[:, :nr], k.D)
    kr = ct.ss(kr.A, kr.B, kr.C, kr.D, inputs=list(k.input_labels),
               outputs=list(k.output_labels))
    tail = hsv[order - nu:]
    if not measure:
        return Reduction(kr, order, n, nu, hsv, float(2 * tail.sum()), np.nan, np.nan, np.nan)
    full_norm = peak_gain(ct.ss(k.A, k.B, k.C, k.D))[0]
    # the unstable parts are identical (kept), so K - K_r is the difference of stable parts
    err, f = peak_gain(stable_part(k) - stable_part(kr))
    return Reduction(kr, order, n, nu, hsv, float(2 * tail.sum()), err, f, full_norm)


def smallest_passing(trial, lo: int, hi: int, best, searched: list):
    """The result at the smallest order in [lo, hi] that ``trial`` passes, by bisection.

    ``trial(order)`` returns (order reached, passed, result) -- a truncation may reach a
    lower order than asked (:func:`reduce_controller`); ``best`` is the passing result at
    ``hi``, returned when no smaller order passes; every (order, passed) is appended to
    ``searched``. Assumes that passing is monotone in the order; whatever is returned has
    itself passed.
    """
    while lo < hi:
        mid = (lo + hi) // 2
        reached, ok, result = trial(mid)
        searched.append((reached, ok))
        if ok:
            best, hi = result, min(mid, reached)
        elif reached < mid - 1:   # saturated (the minimal order): every higher order gives
            break                 # ``reached`` again (a pair kept together costs one state)
        else:
            lo = mid + 1
    return best
