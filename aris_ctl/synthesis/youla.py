"""Mixed H2/H-infinity synthesis by a Youla (Q) parametrization and a convex program.

All stabilizing controllers are ``K = F_l(J, Q)`` with ``Q`` stable, ``J`` the observer-based
H2-optimal controller of the H2 channel with its innovation ``eta = y - C2 xhat`` as an extra
output and ``r`` added to ``u = F xhat + r`` (Boyd & Barratt 1991, ch. 7; Zhou, Doyle & Glover
1996, thm. 12.8). The closed loop of every channel is affine in Q::

    T = T1 + T2 Q T3,   T2 = (A + B2 F, B2, C1 + D12 F, D12),   T3 = (A + L C2, B1 + L D21, C2, D21)

``Q = sum_k Theta_k L_k(s)`` with the orthonormal Laguerre functions
``L_k = sqrt(2a)/(s+a) ((s-a)/(s+a))^(k-1)`` and ``nu x ny`` coefficient matrices. In the normal
form of the H2 channel (D12' D12 = I, D21 D21' = I) and with the H2-optimal F, L, T2 is inner
and T3 co-inner on that channel and T2~ T1 T3~ is anti-causal, so the H2 cost is exactly

    ||T_2||_2^2 = ||T1||_2^2 + ||Q||_2^2 = h2_opt^2 + ||theta||^2

(the Laguerre Gram matrix is the identity; both identities are checked on the realizations
by Lyapunov equations, not by frequency sampling). ``||T_inf(jw)|| <= gamma`` is imposed on a
frequency grid: a second-order cone where the channel is a vector (exact spectral norm), else
the LMI ``[[gamma I, T], [T^H, gamma I]] >= 0`` in its real form (exact spectral norm, not the
conservative Frobenius bound). A matrix channel is solved by cutting planes started at the
H2 optimum theta = 0 (the unconstrained minimizer of the quadratic cost): only the local
maxima of sigma_max(T(jw)) above gamma on a dense grid, evaluated from the factor responses
without forming the affine map, become LMIs, and the frequencies of one verification round
seed the next. Every candidate is verified by the exact H-infinity norm
(slycot AB13DD): if it exceeds gamma the peak frequency is added to the grid and the program
re-solved, and after a few refinements the grid bound is backed off. Nothing unverified is
returned.

References
----------
.. [1] S. P. Boyd, C. H. Barratt, "Linear controller design: limits of performance",
   Prentice Hall 1991 (Q-parametrization, convex closed-loop specifications).
.. [2] C. Scherer, P. Gahinet, M. Chilali, "Multiobjective output-feedback control via LMI
   optimization", IEEE TAC 42(7), 896-911, 1997.
.. [3] K. Zhou, J. C. Doyle, K. Glover, "Robust and Optimal Control", Prentice Hall 1996.
.. [4] B. Wahlberg, "System identification using Laguerre models", IEEE TAC 36(5), 1991.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import control
import cvxpy as cp
import numpy as np
import scipy.linalg as sla

from ..core.errors import AssumptionError, Infeasible, SynthesisError
from ..design.plant import PartitionedPlant
from .common import Normalization, channel_norms, closed_loop, h2_norm, make_result, normalize


# --------------------------------------------------------------------------- parametrization
@dataclass
class YoulaData:
    """The normal-form plant, the H2-optimal gains and the affine closed-loop factors."""

    norm: Normalization
    F: np.ndarray
    L: np.ndarray
    h2_opt: float
    factors: dict      # channel -> (T1, T2, T3) state-space tuples
    inner_residual: float = 0.0
    deadline: float = np.inf   # time.perf_counter() value after which no new solve starts
    original: PartitionedPlant | None = None   # the plant as given (final norms are on it)

    @property
    def plant(self) -> PartitionedPlant:
        return self.norm.plant


def h2_normal_form(plant: PartitionedPlant) -> Normalization:
    """Loop shift and u/y scaling that normalize the H2 channel (D12'D12 = I, D21 D21' = I),
    applied to the whole plant (u and y are shared by both channels)."""
    sub = plant.subplant(*plant.channel("h2"))
    if np.abs(sub.D11).max(initial=0.0) > 1e-12:
        raise AssumptionError("youla: D11 must be 0 on the H2 channel")
    n = normalize(sub, balance=False, what="youla")
    p = plant
    q = p.with_blocks(B2=p.B2 @ n.Tu, C2=n.Ty @ p.C2, D12=p.D12 @ n.Tu, D21=n.Ty @ p.D21,
                      D22=np.zeros_like(p.D22))
    return Normalization(q, np.eye(p.n), n.Tu, n.Ty, p.D22.copy())


def youla_data(plant: PartitionedPlant) -> YoulaData:
    """Normal form, H2-optimal F and L of the H2 channel, and T1, T2, T3 of both channels.

    Raises
    ------
    AssumptionError
        The H2 channel violates the Riccati assumptions (the Youla path needs its optimum).
    """
    from .h2 import h2_riccati

    norm = h2_normal_form(plant)
    q = norm.plant
    sol = h2_riccati(q.subplant(*q.channel("h2")), what="youla")
    F, L = sol["F"], sol["L"]
    K0 = (q.A + q.B2 @ F + L @ q.C2, -L, F, np.zeros((len(q.u), len(q.y))))
    factors = {}
    for ch in ("h2", "hinf"):
        wi, zi = q.channel(ch)
        sub = q.subplant(wi, zi)
        T1 = closed_loop(sub, K0)
        T2 = (q.A + q.B2 @ F, q.B2, sub.C1 + sub.D12 @ F, sub.D12)
        T3 = (q.A + L @ q.C2, sub.B1 + L @ sub.D21, q.C2, sub.D21)
        factors[ch] = (T1, T2, T3)
    h2_opt = h2_norm(*factors["h2"][0])
    if not np.isfinite(h2_opt):
        raise SynthesisError("youla: the H2-optimal closed loop is not stable")
    data = YoulaData(norm, F, L, h2_opt, factors, original=plant)
    data.inner_residual = _check_inner(data)
    return data


def _check_inner(data: YoulaData, tol: float = 1e-4) -> float:
    """T2 inner and T3 co-inner on the H2 channel (the exact quadratic cost relies on it):
    D2'D2 = I and D2'C2 + B2'Wo = 0 with Wo the observability Gramian (dually for T3).
    Returns the largest relative residual (Riccati round-off on ill-conditioned plants; the
    final H2 norm is recomputed from the closed loop in any case)."""
    _, (A2, B2, C2, D2), (A3, B3, C3, D3) = data.factors["h2"]
    Wo = sla.solve_continuous_lyapunov(A2.T, -C2.T @ C2)
    Wc = sla.solve_continuous_lyapunov(A3, -B3 @ B3.T)
    res2 = np.abs(D2.T @ C2 + B2.T @ Wo).max() / max(1.0, np.abs(B2.T @ Wo).max())
    res3 = np.abs(B3 @ D3.T + Wc @ C3.T).max() / max(1.0, np.abs(Wc @ C3.T).max())
    if max(res2, res3) > tol or np.abs(D2.T @ D2 - np.eye(D2.shape[1])).max() > tol \
            or np.abs(D3 @ D3.T - np.eye(D3.shape[0])).max() > tol:
        raise SynthesisError(f"youla: T2/T3 not inner/co-inner (residuals {res2:.2g}, "
                             f"{res3:.2g}); the H2 cost would not be exact")
    return float(max(res2, res3))


def laguerre(a: float, order: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C) of the stacked orthonormal Laguerre functions ``[L_1; ...; L_N]`` (SISO in).

    ``L_1 = sqrt(2a)/(s+a)``, ``L_(k+1) = L_k (s-a)/(s+a)``: a chain of all-pass sections
    ``1 - 2a/(s+a)``; the controllability Gramian makes ``C P C' = I`` (orthonormal in H2).
    """
    A = -a * np.eye(order)
    C = np.zeros((order, order))
    for k in range(order):
        C[k, 0] = 1.0
        C[k, 1:k + 1] = -2.0 * a
    A[1:, :] += C[:-1, :]
    B = np.zeros((order, 1))
    B[0, 0] = np.sqrt(2.0 * a)
    return A, B, C


def laguerre_freq(a: float, order: int, w: np.ndarray) -> np.ndarray:
    """L_k(jw), shape (len(w), order)."""
    s = 1j * w[:, None]
    k = np.arange(order)[None, :]
    return np.sqrt(2 * a) / (s + a) * ((s - a) / (s + a)) ** k


def q_system(theta: np.ndarray, a: float, order: int, nu: int, ny: int) -> tuple:
    """Q(s) = sum_k Theta_k L_k(s) as (Aq, Bq, Cq, Dq); theta = [vec(Theta_1); ...]."""
    Al, Bl, Cl = laguerre(a, order)
    I = np.eye(ny)
    Theta = np.hstack([theta[k * nu * ny:(k + 1) * nu * ny].reshape((nu, ny), order="F")
                       for k in range(order)])
    return (np.kron(Al, I), np.kron(Bl, I), Theta @ np.kron(Cl, I), np.zeros((nu, ny)))


def youla_controller(data: YoulaData, Qss: tuple) -> tuple[np.ndarray, ...]:
    """K = F_l(J, Q) on the normal-form plant (u = K y), by the shared LFT."""
    q, F, L = data.plant, data.F, data.L
    nu, ny = len(q.u), len(q.y)
    J = PartitionedPlant(q.A + q.B2 @ F + L @ q.C2, -L, q.B2, F, -q.C2, np.zeros((nu, ny)),
                         np.eye(nu), np.eye(ny), np.zeros((ny, nu)),
                         [f"w.y{i}" for i in range(ny)], [f"u.r{i}" for i in range(nu)],
                         [f"z.u{i}" for i in range(nu)], [f"y.e{i}" for i in range(ny)])
    return closed_loop(J, Qss)


# --------------------------------------------------------------------------- frequency data
def _freqresp(sys: tuple, w: np.ndarray) -> np.ndarray:
    """C (jwI - A)^-1 B + D, shape (len(w), p, m)."""
    A, B, C, D = sys
    if A.shape[0] == 0:
        return np.broadcast_to(D, (len(w),) + D.shape).astype(complex)
    ev, V = np.linalg.eig(A)
    if np.linalg.cond(V) < 1e8:
        Bt, Ct = np.linalg.solve(V, B), C @ V
        return np.einsum("pn,wn,nm->wpm", Ct, 1.0 / (1j * w[:, None] - ev[None, :]), Bt) + D
    n = A.shape[0]
    R = np.linalg.solve(1j * w[:, None, None] * np.eye(n) - A, np.broadcast_to(B, (len(w),)
                                                                               + B.shape))
    return C @ R + D


def affine_map(data: YoulaData, ch: str, a: float, order: int, w: np.ndarray):
    """T(jw) = T1(jw) + M(jw) theta: returns T1 (K, nz*nw) and M (K, nz*nw, N*nu*ny), with
    column-major vec (vec(T2 Theta T3) = (T3^T kron T2) vec(Theta))."""
    T1, T2, T3 = data.factors[ch]
    G1, G2, G3 = _freqresp(T1, w), _freqresp(T2, w), _freqresp(T3, w)
    Lk = laguerre_freq(a, order, w)
    # (T3^T kron T2)[b*nz + a, j*nu + i] = T3[j, b] T2[a, i]
    kr = np.einsum("wjb,wai->wbaji", G3, G2)
    K, nw, nz, ny, nu = kr.shape
    kr = kr.reshape(K, nw * nz, ny * nu)
    M = (Lk[:, None, :, None] * kr[:, :, None, :]).reshape(K, nw * nz, order * ny * nu)
    return G1.transpose(0, 2, 1).reshape(K, nw * nz), M, (nz, nw)


def frequency_grid(data: YoulaData, a: float, points: int = 160) -> np.ndarray:
    """Log grid over the closed-loop and basis poles, refined near lightly damped poles."""
    T1 = data.factors["hinf"][0]
    ev = np.linalg.eigvals(T1[0]) if T1[0].size else np.array([-a])
    mag = np.abs(ev[np.abs(ev) > 1e-9])
    lo = min(mag.min(initial=a), a) / 30.0
    hi = max(mag.max(initial=a), a) * 30.0
    w = [np.logspace(np.log10(lo), np.log10(hi), points), [0.0]]
    for lam in ev:
        wn = abs(lam)
        zeta = -lam.real / wn if wn > 0 else 1.0
        if lam.imag > 0 and zeta < 0.3:
            d = max(zeta, 1e-4) * wn
            w.append(abs(lam.imag) + d * np.array([-2, -1, -0.5, 0, 0.5, 1, 2]))
    w = np.concatenate(w)
    return np.unique(w[w >= 0])


# --------------------------------------------------------------------------- convex program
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


def _peak(sys: tuple) -> tuple[float, float]:
    """Exact H-infinity norm and peak frequency (slycot AB13DD); (inf, nan) if unstable."""
    import slycot

    from .common import is_stable

    A, B, C, D = sys
    if not is_stable(A):
        return np.inf, np.nan
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    g, f = slycot.ab13dd("C", "I", "N", "D", n, m, p, A, np.eye(n), B, C, D, tol=1e-10)
    return float(g), float(f)


def channel_response(data: YoulaData, w: np.ndarray) -> tuple[np.ndarray, ...]:
    """T1(jw), T2(jw), T3(jw) of the H-infinity channel (basis independent), shapes
    (K, nz, nw), (K, nz, nu), (K, ny, nw)."""
    return tuple(_freqresp(f, w) for f in data.factors["hinf"])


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


def _solve_on_grid(data, a, order, w, gamma, max_cuts: int = 40,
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


def _verified(data, a, order, w, gamma, rounds: int = 8, warm: list | None = None):
    """Solve, verify the exact norm, refine the grid at the peak and back off until the
    closed loop meets gamma. Returns (theta, Kn, h2, hinf, grid size, rounds used).
    ``warm``: constrained frequencies carried between calls (matrix channels; updated)."""
    q = data.plant
    nu, ny = len(q.u), len(q.y)
    wi, zi = q.channel("hinf")
    g_grid = gamma
    warm = [] if warm is None else warm
    w = np.unique(np.concatenate([w, warm]))
    for rnd in range(rounds):
        theta = _solve_on_grid(data, a, order, w, g_grid, warm=warm)
        Kn = youla_controller(data, q_system(theta, a, order, nu, ny))
        Acl, Bcl, Ccl, Dcl = closed_loop(q, Kn)
        hi, fpk = _peak((Acl, Bcl[:, wi], Ccl[zi, :], Dcl[np.ix_(zi, wi)]))
        hi = max(hi, _original_peak(data, Kn))
        if hi <= gamma:
            w2, z2 = q.channel("h2")
            h2 = h2_norm(Acl, Bcl[:, w2], Ccl[z2, :], Dcl[np.ix_(z2, w2)])
            return theta, Kn, h2, hi, len(w), rnd + 1
        if np.isfinite(fpk):
            w = np.unique(np.concatenate([w, fpk * np.array([0.995, 1.0, 1.005])]))
            warm.append(fpk)
        if rnd >= 1 or not np.isfinite(fpk):   # grid refinement alone did not do it: back off
            g_grid *= min(gamma / hi, 1.0) * (1 - 1e-6) if np.isfinite(hi) else 0.99
    raise SynthesisError(f"youla: order {order}: could not verify ||T||_inf <= {gamma:.6g}")


def _matrix_channel(data: YoulaData) -> bool:
    wi, zi = data.plant.channel("hinf")
    return min(len(wi), len(zi)) > 1


def _original_peak(data: YoulaData, Kn: tuple) -> float:
    """The exact H-infinity norm on the plant as given (the reported one): on badly scaled
    plants (the design plants' C1 ~ 1e5) it differs from the normal-form value by ~1e-6."""
    if data.original is None:
        return 0.0
    p = data.original
    Acl, Bcl, Ccl, Dcl = closed_loop(p, data.norm.controller(Kn))
    wi, zi = p.channel("hinf")
    return _peak((Acl, Bcl[:, wi], Ccl[zi, :], Dcl[np.ix_(zi, wi)]))[0]


def _pole_candidates(data: YoulaData, gamma: float | None = None) -> list[float]:
    """Laguerre poles to try: around the geometric mean of the closed-loop pole magnitudes.

    Matrix channels (each trial is a cutting-plane SDP): the upper edge of the band where
    the H2 design violates gamma, and 3 x it -- the bandwidth Q must have (the design plants
    violate it only in a quasi-static band far below their pole magnitudes' mean).
    """
    ev = np.linalg.eigvals(data.factors["hinf"][0][0])
    mag = np.abs(ev[np.abs(ev) > 1e-9])
    wc = float(np.exp(np.mean(np.log(mag)))) if mag.size else 1.0
    if gamma is not None and _matrix_channel(data):
        w = frequency_grid(data, wc)
        sig = np.linalg.norm(_freqresp(data.factors["hinf"][0], w), 2, axis=(1, 2))
        edge = w[sig > gamma].max(initial=0.0)
        if edge > 0:
            return [edge, 3.0 * edge]
    return [wc / 3.0, wc, 3.0 * wc]


def _order_search(data, gamma, a, orders, tol_gain, max_vars, known=None):
    """Increase the basis order until the H2 gain per step is below ``tol_gain`` (twice in
    a row: one small step can be a plateau of a slowly converging basis). ``known``: order
    -> result already computed for this pole."""
    nuy = len(data.plant.u) * len(data.plant.y)
    best, history, small, warm = None, [], 0, []   # warm: active frequencies, order to order
    for N in orders:
        if N * nuy > max_vars:
            break
        grid = frequency_grid(data, a)
        try:
            res = (known or {}).get(N) or _verified(data, a, N, grid, gamma, warm=warm)
        except Infeasible:
            history.append((N, None))
            continue
        except SynthesisError:
            if best is None or time.perf_counter() < data.deadline:
                raise
            break   # out of time: keep the best verified design
        history.append((N, res[2]))
        small = small + 1 if best is not None and best[2] - res[2] < tol_gain * best[2] else 0
        best = res + (N,) if best is None or res[2] < best[2] else best
        if small >= 2:   # two successive steps gained less than tol_gain
            break
    return best, history


# --------------------------------------------------------------------------- pole region
def region_violations(poles: np.ndarray, region: dict | None) -> list[str]:
    """Poles outside {damping >= min_damping, |s| <= max_natural_frequency}, in words."""
    region = region or {}
    zmin, wmax = region.get("min_damping"), region.get("max_natural_frequency")
    bad = []
    for lam in poles:
        wn = abs(lam)
        zeta = -lam.real / wn if wn > 0 else 1.0
        if zmin is not None and zeta < zmin - 1e-12:
            bad.append(f"s = {lam.real:.4g}{lam.imag:+.4g}j (damping {zeta:.3g} < {zmin:.3g})")
        elif wmax is not None and wn > wmax * (1 + 1e-12):
            bad.append(f"s = {lam.real:.4g}{lam.imag:+.4g}j (|s| = {wn:.4g} rad/s > "
                       f"{wmax:.4g})")
    return bad


def check_region(poles: np.ndarray, region: dict | None, what: str) -> None:
    """Raise SynthesisError (exit 3) naming the first pole outside the region."""
    bad = region_violations(poles, region)
    if bad:
        raise SynthesisError(f"{what}: closed-loop pole outside the pole region: {bad[0]}"
                             + (f" (+{len(bad) - 1} more)" if len(bad) > 1 else ""))


def _nominal_poles(data: YoulaData) -> np.ndarray:
    """Poles of every Youla closed loop besides Q's own: eig(A + B2 F) and eig(A + L C2)."""
    q = data.plant
    return np.concatenate([np.linalg.eigvals(q.A + q.B2 @ data.F),
                           np.linalg.eigvals(q.A + data.L @ q.C2)])


# --------------------------------------------------------------------------- minimal form
def minimal_controller(plant: PartitionedPlant, K: tuple, ref: dict, gamma: float,
                       tol: float = 1e-9) -> tuple[tuple, str]:
    """Minimal realization of K (slycot TB01PD via :func:`control.minreal`), kept only if the
    closed-loop H2 norm is unchanged to 1e-6 (relative) and the exact H-infinity norm still
    meets gamma; otherwise the full realization is returned."""
    Ak, Bk, Ck, Dk = K
    if Ak.shape[0] == 0:
        return K, "empty"
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = control.minreal(control.ss(Ak, Bk, Ck, Dk), tol=tol, verbose=False)
    except (ValueError, np.linalg.LinAlgError, ImportError):
        return K, "minreal failed"
    Kr = tuple(np.atleast_2d(np.asarray(m, dtype=float)) for m in (r.A, r.B, r.C, r.D))
    if Kr[0].shape[0] >= Ak.shape[0]:
        return K, "already minimal"
    if Kr[0].size == 0:
        Kr = (np.zeros((0, 0)), np.zeros((0, Bk.shape[1])), np.zeros((Ck.shape[0], 0)), Dk)
    nr = channel_norms(plant, Kr, mixed=True)
    ok = (nr["closed_loop_stable"] and nr["hinf_norm"] <= gamma
          and abs(nr["h2_norm"] - ref["h2_norm"]) <= 1e-6 * ref["h2_norm"])
    return (Kr, "minreal (verified)") if ok else (K, "minreal rejected by verification")


# --------------------------------------------------------------------------- entry point
ORDERS = (2, 4, 6, 8, 10, 12, 16, 20, 24, 32)
MATRIX_ORDERS = (4, 8, 12, 16)   # matrix channels: every order is a cutting-plane SDP series


def youlasyn(plant: PartitionedPlant, gamma: float | None = None, order: int | None = None,
             pole: float | None = None, tol_gain: float = 1e-3, max_vars: int = 800,
             time_budget: float | None = None, allow_unstable: bool = False, **_ignored):
    """Mixed H2/H-infinity controller by the Youla parametrization (see the module docstring).

    Parameters
    ----------
    plant : PartitionedPlant
        With the ``h2`` and ``hinf`` channels; the H2 channel must meet the Riccati
        assumptions (its optimum is the centre of the parametrization).
    gamma : float, optional
        H-infinity bound; default ``plant.meta["gamma"]`` or 1.1 x the channel optimum.
    order, pole : optional
        Fix the Laguerre order N and pole a; by default a is the best of three candidates at
        N = 8 (fewer on large plants) and N grows (2, 4, 6, ...) until the H2 gain per step
        is below ``tol_gain`` twice in a row.
    max_vars : int
        Largest number of scalar Q coefficients (N nu ny).
    time_budget : float, optional
        Seconds after which no new conic solve starts (the best verified design so far is
        kept; :class:`SynthesisError` if there is none).

    Returns
    -------
    SynthesisResult
        ``info``: ``basis_order``, ``laguerre_pole``, ``h2_optimum``, ``order_history``,
        ``grid_points``, ``verification_rounds``, ``reduction``, ``h2_cost_mismatch`` (the
        exact quadratic cost vs the recomputed closed-loop H2 norm).

    Raises
    ------
    AssumptionError
        The H2 channel violates the Riccati assumptions.
    Infeasible
        gamma is below the H-infinity optimum, or no basis order up to the limit meets it.
    """
    from .hinf import hinf_gamma

    t0 = time.perf_counter()
    data = youla_data(plant)
    region = plant.meta.get("pole_region") or {}
    check_region(_nominal_poles(data), region, "youla (nominal H2 loop)")
    if time_budget is not None:
        data.deadline = t0 + time_budget
    q = data.plant
    gamma = gamma if gamma is not None else plant.meta.get("gamma")
    try:
        g_opt = hinf_gamma(q.subplant(*q.channel("hinf")))
    except (SynthesisError, AssumptionError):
        g_opt = None
    if gamma is None:
        if g_opt is None:
            raise SynthesisError("youla: no gamma given and the H-infinity optimum is unknown")
        gamma = 1.1 * g_opt
    if g_opt is not None and gamma < g_opt * (1 - 1e-4):
        raise Infeasible(f"youla: gamma = {gamma:.6g} is infeasible; the smallest feasible "
                         f"gamma is {g_opt:.6g}", smallest_feasible_gamma=g_opt)
    best, history, a = _best_design(data, gamma, order, pole, tol_gain, max_vars,
                                    region.get("max_natural_frequency"))
    theta, Kn, h2, hi, npts, rounds, N = best
    ref = channel_norms(q, Kn, mixed=True)
    Kn, how = minimal_controller(q, Kn, ref, gamma)
    info = {"solver": "youla", "basis_order": int(N), "laguerre_pole": float(a),
            "h2_optimum": data.h2_opt, "gamma_opt_hinf_channel": g_opt,
            "order_history": history, "grid_points": int(npts),
            "verification_rounds": int(rounds), "reduction": how,
            "inner_residual": data.inner_residual,
            "h2_cost_mismatch": abs(np.sqrt(data.h2_opt ** 2 + theta @ theta) - h2) / h2,
            "source": "youla"}
    res = make_result(plant, data.norm.controller(Kn), "mixed", gamma, t0,
                      allow_unstable=allow_unstable, mixed=True, info=info)
    if not res.hinf_norm <= gamma:   # never report a bound that was not verified
        raise SynthesisError(f"youla: the returned controller gives ||T||_inf = "
                             f"{res.hinf_norm:.9g} > gamma = {gamma:.9g}")
    return res


def _best_design(data, gamma, order, pole, tol_gain, max_vars, wmax=None):
    """The verified design for a fixed (order, pole) or from the automatic search (Laguerre
    poles kept inside the region: -a is real, damping 1, natural frequency a)."""
    poles = [pole] if pole is not None else _pole_candidates(data, gamma)
    if wmax is not None:
        poles = sorted({min(a, wmax) for a in poles})
    big = _matrix_channel(data)
    orders = (order,) if order is not None else (MATRIX_ORDERS if big else ORDERS)
    nuy = len(data.plant.u) * len(data.plant.y)
    known = {}
    if len(poles) > 1:   # pick the pole at a moderate order (cheap, yet informative)
        scores = []
        n_pick = orders[0] if big else max(2, min(8, max_vars // (4 * nuy)))
        for a in poles:
            try:
                res, _ = _order_search(data, gamma, a, (n_pick,), tol_gain, max_vars)
            except SynthesisError:   # solver trouble or out of time: not this pole
                res = None
            scores.append(np.inf if res is None else res[2])
            known[a] = {} if res is None else {n_pick: res[:-1]}
        if np.isfinite(min(scores)):
            poles = [poles[int(np.argmin(scores))]]
    results = [(_order_search(data, gamma, a, orders, tol_gain, max_vars, known.get(a)), a)
               for a in poles]
    found = [(r, h, a) for (r, h), a in results if r is not None]
    if not found:
        raise Infeasible(f"youla: no basis order up to the limit meets gamma = {gamma:.6g} "
                         f"(orders tried: {[h for _, h in results]})")
    r, h, a = min(found, key=lambda t: t[0][2])
    return r, h, a


__all__ = ["youlasyn", "youla_data", "laguerre", "youla_controller", "solve_program"]
