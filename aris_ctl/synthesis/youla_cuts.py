"""The convex program of the Youla method: min ||theta|| (the H2 cost) subject to the
H-infinity bound on a frequency grid, and the cutting planes that keep that grid small.

``||T_inf(jw)|| <= gamma`` is a second-order cone where the channel is a vector (exact
spectral norm), else the LMI ``[[gamma I, T], [T^H, gamma I]] >= 0`` in its real form (exact
spectral norm, not the conservative Frobenius bound). A matrix channel is solved by cutting
planes started at the H2 optimum theta = 0: only the local maxima of sigma_max(T(jw)) above
gamma on a dense grid, evaluated from the factor responses without forming the affine map,
become LMIs (:func:`solve_on_grid`).

References
----------
.. [1] S. P. Boyd, C. H. Barratt, "Linear controller design: limits of performance",
   Prentice Hall 1991, ch. 14-15 (cutting-plane methods for specifications on a grid).
.. [2] P. Bruinsma, M. Steinbuch, "A fast algorithm to compute the H-infinity norm of a
   transfer function matrix", Systems & Control Letters 14, 1990 (AB13DD).
"""

from __future__ import annotations

import time
import warnings

import cvxpy as cp
import numpy as np

from ..core.errors import Infeasible, SynthesisError
from ..core.lti import is_stable
from .youla_basis import YoulaData, affine_map, freqresp, laguerre_freq


def _hinf_constraints(theta, T1v, M, shape, gamma):
    """||T(jw_k)|| <= gamma at every grid point: SOC if the channel is a vector, else the
    real form of the LMI [[gamma I, T], [T^H, gamma I]] >= 0 (both exact spectral norms)."""
    nz, nw = shape
    K, m, nvar = M.shape
    if min(nz, nw) == 1:
        MR = np.concatenate([M.real, M.imag], axis=1).reshape(K * 2 * m, nvar)
        T1R = np.concatenate([T1v.real, T1v.imag], axis=1).reshape(K * 2 * m)
        X = cp.reshape(MR @ theta + T1R, (K, 2 * m), order="C")
        return [cp.SOC(gamma * np.ones(K), X, axis=1)]
    SR, SI = _real_form_maps(nz, nw)
    msz = 2 * (nz + nw)
    h_id = gamma * np.eye(msz).reshape(-1, order="F")
    cons = []
    for k in range(K):   # one affine matrix expression per frequency (cheap to canonicalize)
        G = SR @ M[k].real + SI @ M[k].imag
        h0 = SR @ T1v[k].real + SI @ T1v[k].imag + h_id
        H = cp.reshape(G @ theta + h0, (msz, msz), order="F")
        cons.append(0.5 * (H + H.T) >> 0)
    return cons


def _real_form_maps(nz: int, nw: int) -> tuple[np.ndarray, np.ndarray]:
    """vec([[Hr, -Hi], [Hi, Hr]]) = SR vec(Re T) + SI vec(Im T) (+ gamma I), the real form of
    the Hermitian [[gamma I, T], [T^H, gamma I]] (column-major vec)."""
    P = nz + nw
    m = 2 * P
    SR, SI = np.zeros((m * m, nz * nw)), np.zeros((m * m, nz * nw))

    def put(S, r, c, j, v):
        S[r + m * c, j] += v

    for b in range(nw):
        for a in range(nz):
            j = a + nz * b
            for r, c in ((a, nz + b), (nz + b, a), (P + a, P + nz + b), (P + nz + b, P + a)):
                put(SR, r, c, j, 1.0)
            for r, c, v in ((a, P + nz + b, -1.0), (nz + b, P + a, 1.0),
                            (P + a, nz + b, 1.0), (P + nz + b, a, -1.0)):
                put(SI, r, c, j, v)
    return SR, SI


def solve_program(data: YoulaData, a: float, order: int, w: np.ndarray,
                  gamma: float, pre: tuple | None = None) -> np.ndarray:
    """theta minimizing ||theta|| (i.e. the H2 cost) subject to the gridded H-infinity bound.

    Raises
    ------
    Infeasible
        No Q of this basis meets the bound on the grid.
    """
    q = data.plant
    remaining = data.deadline - time.perf_counter()
    if remaining <= 0:
        raise SynthesisError("youla: time budget exhausted")
    nvar = order * len(q.u) * len(q.y)
    T1v, M, shape = pre if pre is not None else affine_map(data, "hinf", a, order, w)
    # scaled: theta = s phi, bound 1 (Clarabel's tolerances are absolute; the random plants
    # have gamma ~ 1e4 and the design plants theta ~ 1e-2)
    s = data.h2_opt if data.h2_opt > 0 else 1.0
    theta = cp.Variable(nvar)
    prob = cp.Problem(cp.Minimize(cp.norm(theta, 2)),
                      _hinf_constraints(theta, T1v / gamma, M * (s / gamma), shape, 1.0))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        try:
            kw = {} if not np.isfinite(remaining) else {"time_limit": float(remaining)}
            prob.solve(solver="CLARABEL", **kw)
        except cp.SolverError:
            # Clarabel's NumericalError here is (in every case seen) an objective diverging
            # towards an infeasible grid problem: no bounded Q of this basis was found
            raise Infeasible(f"youla: no bounded order-{order} Q meets gamma = {gamma:.6g} "
                             f"on the grid (the conic solver diverged)") from None
    if prob.status in ("infeasible", "infeasible_inaccurate"):
        raise Infeasible(f"youla: no order-{order} Q meets gamma = {gamma:.6g} on the grid")
    if prob.status not in ("optimal", "optimal_inaccurate") or theta.value is None:
        raise SynthesisError(f"youla: conic solver status '{prob.status}'")
    return s * np.asarray(theta.value, dtype=float)


def peak(sys: tuple) -> tuple[float, float]:
    """Exact H-infinity norm and peak frequency (slycot AB13DD); (inf, nan) if unstable."""
    import slycot

    A, B, C, D = sys
    if not is_stable(A):
        return np.inf, np.nan
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    g, f = slycot.ab13dd("C", "I", "N", "D", n, m, p, A, np.eye(n), B, C, D, tol=1e-10)
    return float(g), float(f)


def channel_response(data: YoulaData, w: np.ndarray) -> tuple[np.ndarray, ...]:
    """T1(jw), T2(jw), T3(jw) of the H-infinity channel (basis independent), shapes
    (K, nz, nw), (K, nz, nu), (K, ny, nw)."""
    return tuple(freqresp(f, w) for f in data.factors["hinf"])


def grid_sigma(resp: tuple, Phi: np.ndarray, theta: np.ndarray, nu: int,
               ny: int) -> np.ndarray:
    """sigma_max(T1 + T2 Q T3) at every grid point, Q(jw) = sum_k Theta_k Phi_k(jw).

    Evaluated from the factor responses (no (K, nz nw, N nu ny) map is formed), so the dense
    grid costs O(K (nz nu ny + nz ny nw)) per candidate.
    """
    G1, G2, G3 = resp
    order = Phi.shape[1]
    Theta = theta.reshape(order, ny, nu).transpose(0, 2, 1)   # vec(Theta_k) column-major
    Qw = np.einsum("wk,kij->wij", Phi, Theta)
    return np.linalg.norm(G1 + G2 @ Qw @ G3, 2, axis=(1, 2))


def _new_cuts(sig: np.ndarray, gamma: float, active: np.ndarray, seed: int = 0) -> np.ndarray:
    """Grid points to add: the local maxima of sigma above gamma (and the global maximum),
    excluding the points already constrained. ``seed`` > 0 (first round) also spreads up to
    ``seed`` points evenly over each band where sigma exceeds gamma: a flat band (the design
    plants' quasi-static current response) otherwise costs one round per pair of points."""
    over = sig > gamma * (1 + 1e-9)
    peak = over & (sig >= np.roll(sig, 1)) & (sig >= np.roll(sig, -1))
    if over.any():
        peak[np.argmax(sig)] = True
    if seed and over.sum() > 2:
        idx = np.flatnonzero(over)
        peak[idx[np.unique(np.linspace(0, len(idx) - 1, seed).round().astype(int))]] = True
    return peak & ~active


SEED_CUTS = 8   # first-round frequencies spread over each violated band (matrix channels)


def solve_on_grid(data, a, order, w, gamma, max_cuts: int = 40,
                   warm: list | None = None) -> np.ndarray:
    """theta meeting the bound at every point of ``w``.

    A vector channel (SOC) is solved on all of ``w`` at once. A matrix channel (one LMI per
    frequency, the cost driver) by cutting planes started at the H2 optimum theta = 0: the
    local maxima of sigma_max(T(jw)) above gamma on the dense grid (evaluated from the factor
    responses, see :func:`grid_sigma`) are added as LMIs and the program re-solved until no
    grid point exceeds gamma (``warm``: frequencies of a previous solve, constrained from
    the start and updated in place). Only the near-active frequencies are ever constrained
    (typically a handful), which keeps the conic program small (Boyd & Barratt 1991,
    ch. 14-15: cutting-plane methods for specifications on a frequency grid).
    """
    q = data.plant
    nu, ny = len(q.u), len(q.y)
    wi, zi = q.channel("hinf")
    if min(len(wi), len(zi)) == 1:
        return solve_program(data, a, order, w, gamma)
    resp = channel_response(data, w)
    Phi = laguerre_freq(a, order, w)
    theta = np.zeros(order * nu * ny)
    warm = [] if warm is None else warm
    active = np.isin(w, warm)
    for rnd in range(max_cuts):
        new = _new_cuts(grid_sigma(resp, Phi, theta, nu, ny), gamma, active,
                        seed=SEED_CUTS if rnd == 0 and not warm else 0)
        if rnd == 0 and active.any():
            new |= active
            active[:] = False
        if not new.any():
            warm[:] = list(w[active])
            return theta
        active |= new
        idx = np.flatnonzero(active)
        theta = solve_program(data, a, order, w[idx], gamma,
                              pre=_affine_from_resp(resp, Phi, idx))
    raise SynthesisError(f"youla: the cutting planes did not converge in {max_cuts} rounds")


def _affine_from_resp(resp: tuple, Phi: np.ndarray, idx: np.ndarray) -> tuple:
    """:func:`affine_map` at the grid points ``idx`` from precomputed factor responses."""
    G1, G2, G3 = (G[idx] for G in resp)
    Lk = Phi[idx]
    kr = np.einsum("wjb,wai->wbaji", G3, G2)
    K, nw, nz, ny, nu = kr.shape
    kr = kr.reshape(K, nw * nz, ny * nu)
    M = (Lk[:, None, :, None] * kr[:, :, None, :]).reshape(K, nw * nz, Lk.shape[1] * ny * nu)
    return G1.transpose(0, 2, 1).reshape(K, nw * nz), M, (nz, nw)
