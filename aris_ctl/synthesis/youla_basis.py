"""The Youla parametrization of mixed H2/H-infinity synthesis: the H2-optimal centre J, the
Laguerre basis of Q and the affine closed-loop factors T = T1 + T2 Q T3.

All stabilizing controllers are ``K = F_l(J, Q)`` with ``Q`` stable, ``J`` the observer-based
H2-optimal controller of the H2 channel with its innovation ``eta = y - C2 xhat`` as an extra
output and ``r`` added to ``u = F xhat + r``; ``Q = sum_k Theta_k L_k(s)`` with the orthonormal
Laguerre functions ``L_k = sqrt(2a)/(s+a) ((s-a)/(s+a))^(k-1)``. The program on these factors
is in :mod:`aris_ctl.synthesis.youla_cuts`, the method in :mod:`aris_ctl.synthesis.youla`.

References
----------
.. [1] S. P. Boyd, C. H. Barratt, "Linear controller design: limits of performance",
   Prentice Hall 1991, ch. 7 (Q-parametrization).
.. [2] K. Zhou, J. C. Doyle, K. Glover, "Robust and Optimal Control", Prentice Hall 1996,
   thm. 12.8 (all stabilizing controllers).
.. [3] B. Wahlberg, "System identification using Laguerre models", IEEE TAC 36(5), 1991.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from ..core.errors import AssumptionError, SynthesisError
from ..core.fastfreq import freqresp as fast_freqresp
from ..core.lti import h2_norm
from ..design.plant import PartitionedPlant
from .h2 import h2_riccati
from .normalize import Normalization, normalize
from .result import close_loop_abcd


@dataclass
class YoulaData:
    """The normal-form plant, the H2-optimal gains and the affine closed-loop factors."""

    normalization: Normalization
    F: np.ndarray
    L: np.ndarray
    h2_opt: float
    factors: dict      # channel -> (T1, T2, T3) state-space tuples
    inner_residual: float = 0.0
    deadline: float = np.inf   # time.perf_counter() value after which no new solve starts
    # a work budget that does not depend on the machine: cutting-plane rounds left in this
    # search, and whether a stalled series may go on to the (slow) exact LMIs
    rounds_left: float = np.inf
    lmi_fallback: bool = True
    exhausted: bool = False    # set when the time or round budget ended a solve

    def spend_round(self) -> None:
        """Charge one cutting-plane round.

        Raises
        ------
        SynthesisError
            The time or the round budget is used up (``exhausted`` is set).
        """
        if time.perf_counter() > self.deadline or self.rounds_left <= 0:
            self.exhausted = True
            raise SynthesisError("youla: work budget exhausted")
        self.rounds_left -= 1
    original: PartitionedPlant | None = None   # the plant as given (final norms are on it)
    cuts: object = None   # youla_cuts.SpectralCuts of the H-infinity bound, shared by all solves
    responses: tuple | None = None   # (w, (T1, T2, T3)(jw)) of the H-infinity channel so far

    @property
    def plant(self) -> PartitionedPlant:
        return self.normalization.plant


def h2_normal_form(plant: PartitionedPlant) -> Normalization:
    """Loop shift and u/y scaling that normalize the H2 channel (D12'D12 = I, D21 D21' = I),
    applied to the whole plant (u and y are shared by both channels)."""
    sub = plant.subplant(*plant.channel("h2"))
    if np.abs(sub.D11).max(initial=0.0) > 1e-12:
        raise AssumptionError("youla: D11 must be 0 on the H2 channel")
    normalization = normalize(sub, balance=False, what="youla")
    Tu, Ty = normalization.Tu, normalization.Ty
    p = plant
    q = p.with_blocks(B2=p.B2 @ Tu, C2=Ty @ p.C2, D12=p.D12 @ Tu, D21=Ty @ p.D21,
                      D22=np.zeros_like(p.D22))
    return Normalization(q, np.eye(p.n), Tu, Ty, p.D22.copy())


def youla_data(plant: PartitionedPlant) -> YoulaData:
    """Normal form, H2-optimal F and L of the H2 channel, and T1, T2, T3 of both channels.

    Raises
    ------
    AssumptionError
        The H2 channel violates the Riccati assumptions (the Youla path needs its optimum).
    """
    normalization = h2_normal_form(plant)
    q = normalization.plant
    sol = h2_riccati(q.subplant(*q.channel("h2")), what="youla")
    F, L = sol["F"], sol["L"]
    K0 = (q.A + q.B2 @ F + L @ q.C2, -L, F, np.zeros((len(q.u), len(q.y))))
    factors = {}
    for ch in ("h2", "hinf"):
        wi, zi = q.channel(ch)
        sub = q.subplant(wi, zi)
        T1 = close_loop_abcd(sub, K0)
        T2 = (q.A + q.B2 @ F, q.B2, sub.C1 + sub.D12 @ F, sub.D12)
        T3 = (q.A + L @ q.C2, sub.B1 + L @ sub.D21, q.C2, sub.D21)
        factors[ch] = (T1, T2, T3)
    h2_opt = h2_norm(*factors["h2"][0])
    if not np.isfinite(h2_opt):
        raise SynthesisError("youla: the H2-optimal closed loop is not stable")
    data = YoulaData(normalization, F, L, h2_opt, factors, original=plant)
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


def q_freq(theta: np.ndarray, a: float, order: int, nu: int, ny: int, w) -> np.ndarray:
    """Q(jw) = sum_k Theta_k L_k(jw): shape (nu, ny) at one frequency, (len(w), nu, ny) on a
    grid; theta as in :func:`q_system`."""
    w = np.asarray(w, float)
    Theta = theta.reshape(order, ny, nu).transpose(0, 2, 1)   # vec(Theta_k) column-major
    Q = np.einsum("wk,kij->wij", laguerre_freq(a, order, np.atleast_1d(w)), Theta)
    return Q if w.ndim else Q[0]


def youla_controller(data: YoulaData, Qss: tuple) -> tuple[np.ndarray, ...]:
    """K = F_l(J, Q) on the normal-form plant (u = K y), by the shared LFT."""
    q, F, L = data.plant, data.F, data.L
    nu, ny = len(q.u), len(q.y)
    J = PartitionedPlant(q.A + q.B2 @ F + L @ q.C2, -L, q.B2, F, -q.C2, np.zeros((nu, ny)),
                         np.eye(nu), np.eye(ny), np.zeros((ny, nu)),
                         [f"w.y{i}" for i in range(ny)], [f"u.r{i}" for i in range(nu)],
                         [f"z.u{i}" for i in range(nu)], [f"y.e{i}" for i in range(ny)])
    return close_loop_abcd(J, Qss)


def freqresp(sys: tuple, w: np.ndarray) -> np.ndarray:
    """C (jwI - A)^-1 B + D, shape (len(w), p, m) (:func:`aris_ctl.core.fastfreq.freqresp`)."""
    return fast_freqresp(*sys, 1j * np.asarray(w, float))


def affine_from_responses(resp: tuple, Lk: np.ndarray):
    """T(jw) = T1(jw) + M(jw) theta from the factor responses ``(T1, T2, T3)(jw)`` and the
    basis ``L_k(jw)`` (shape (K, N)) at the same frequencies: returns T1 (K, nz*nw) and M
    (K, nz*nw, N*nu*ny), with column-major vec (vec(T2 Theta T3) = (T3^T kron T2)
    vec(Theta))."""
    G1, G2, G3 = resp
    # (T3^T kron T2)[b*nz + a, j*nu + i] = T3[j, b] T2[a, i]
    kr = np.einsum("wjb,wai->wbaji", G3, G2)
    K, nw, nz, ny, nu = kr.shape
    kr = kr.reshape(K, nw * nz, ny * nu)
    M = (Lk[:, None, :, None] * kr[:, :, None, :]).reshape(K, nw * nz, Lk.shape[1] * ny * nu)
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
