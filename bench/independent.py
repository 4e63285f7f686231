"""Closed-loop norms recomputed independently of aris_ctl (and of SLICOT AB13DD), for every
controller a benchmark compares, ours and the peers' alike.

* the loop w -> z by the textbook LFT formula (:func:`closed_loop`);
* stability by ``numpy.linalg.eigvals``; the H2 norm by ``scipy.linalg.
  solve_continuous_lyapunov`` on the loop balanced by ``scipy.linalg.matrix_balance``, from
  both Gramians (:func:`h2_pair`, :func:`h2_check`). Unbalanced, the controllability
  Gramian misread the MIM design plant's H2 loops by 1.2e-4 (ours 7.118584 for 7.117698, the
  observability Gramian and a frequency-domain integral agreeing with the latter): enough to
  rank h2syn's controller above ours when it is 1e-4 worse;
* the H-infinity norm by a Hamiltonian level-set iteration (Boyd-Balakrishnan /
  Bruinsma-Steinbuch, :func:`hinf_check`): AB13DD misreads loops with poles at 1e9-1e10 rad/s
  (python-control ``hinfsyn``'s controllers on COMPleib NN14: 9.647 for a norm of 9.4314).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla


def closed_loop(p, K) -> tuple[np.ndarray, ...]:
    """w -> z of plant ``p`` with u = K y (positive feedback), by the textbook formula."""
    Ak, Bk, Ck, Dk = (np.atleast_2d(np.asarray(m, dtype=float)) for m in K)
    Ak = Ak.reshape(Ak.shape[0], -1) if Ak.size else np.zeros((0, 0))
    nk = Ak.shape[0]
    Bk, Ck = Bk.reshape(nk, len(p.y)), Ck.reshape(len(p.u), nk)
    M = np.linalg.inv(np.eye(len(p.u)) - Dk @ p.D22)        # u = M (Dk y0 + Ck xk)
    Ux, Uk, Uw = M @ Dk @ p.C2, M @ Ck, M @ Dk @ p.D21       # u = Ux x + Uk xk + Uw w
    Yx, Yk, Yw = p.C2 + p.D22 @ Ux, p.D22 @ Uk, p.D21 + p.D22 @ Uw
    A = np.block([[p.A + p.B2 @ Ux, p.B2 @ Uk], [Bk @ Yx, Ak + Bk @ Yk]])
    B = np.vstack([p.B1 + p.B2 @ Uw, Bk @ Yw])
    C = np.hstack([p.C1 + p.D12 @ Ux, p.D12 @ Uk])
    return A, B, C, p.D11 + p.D12 @ Uw


def stable(A) -> bool:
    return bool(np.max(np.linalg.eigvals(A).real) < 0) if A.size else True


def h2_pair(A, B, C, D) -> tuple[float, float]:
    """The H2 norm of a loop from its controllability and from its observability Gramian
    (the same number in exact arithmetic; their gap is the reading's accuracy), on the
    realization balanced by ``scipy.linalg.matrix_balance`` (powers of 2: the same system);
    (inf, inf) if unstable or D != 0."""
    if not stable(A) or np.abs(D).max(initial=0.0) > 1e-12:
        return np.inf, np.inf
    if not A.size:
        return 0.0, 0.0
    _, (s, _) = sla.matrix_balance(A, permute=False, separate=True)
    A, B, C = A / s[:, None] * s[None, :], B / s[:, None], C * s[None, :]
    P = sla.solve_continuous_lyapunov(A, -B @ B.T)
    Q = sla.solve_continuous_lyapunov(A.T, -C.T @ C)
    return (float(np.sqrt(max(np.trace(C @ P @ C.T), 0.0))),
            float(np.sqrt(max(np.trace(B.T @ Q @ B), 0.0))))


def h2_of(A, B, C, D) -> float:
    """H2 norm of a loop (:func:`h2_pair`'s controllability reading): inf if unstable or
    D != 0."""
    return h2_pair(A, B, C, D)[0]


def h2_check(p, K) -> tuple[float, bool, float]:
    """(closed-loop H2 norm, stable, relative gap of its two Gramian readings) of ``p`` with
    ``K``; the norm inf if unstable or D != 0 (the gap then 0)."""
    A, B, C, D = closed_loop(p, K)
    h2, h2_obs = h2_pair(A, B, C, D)
    gap = abs(h2 - h2_obs) / max(h2, h2_obs, 1e-300) if np.isfinite(h2) else 0.0
    return h2, stable(A), gap


def _sigma_max(A, B, C, D, w: float) -> float:
    n = A.shape[0]
    G = C @ np.linalg.solve(1j * w * np.eye(n) - A, B) + D
    return float(np.linalg.norm(G, 2))


def hinf_check(A, B, C, D, rtol: float = 1e-7) -> float:
    """||C (sI - A)^-1 B + D||_inf of a loop, here: inf if unstable, else the level-set
    iteration (lower bound at the midpoints of the imaginary-axis crossings of the level-gamma
    Hamiltonian until no crossing is left at (1 + rtol) x the lower bound)."""
    if not stable(A):
        return np.inf
    if not A.size:
        return float(np.linalg.norm(D, 2))
    freqs = [0.0, *np.abs(np.linalg.eigvals(A))]
    low = max(_sigma_max(A, B, C, D, w) for w in freqs)
    for _ in range(60):
        g = low * (1 + 2 * rtol)
        R = g * g * np.eye(D.shape[1]) - D.T @ D
        Ri = np.linalg.inv(R)
        Ah = A + B @ Ri @ D.T @ C
        H = np.block([[Ah, B @ Ri @ B.T],
                      [-C.T @ (np.eye(D.shape[0]) + D @ Ri @ D.T) @ C, -Ah.T]])
        lam = np.linalg.eigvals(H)
        scale = max(1.0, float(np.abs(lam).max()))
        w = np.sort(np.abs(lam[np.abs(lam.real) < 1e-9 * scale].imag))
        if w.size < 2:
            return g
        new = max(_sigma_max(A, B, C, D, 0.5 * (a + b)) for a, b in zip(w[:-1], w[1:], strict=True))
        if new <= low * (1 + rtol):
            return g
        low = new
    return g


def norms(p, K, mixed: bool = False) -> dict:
    """``h2_norm``, ``hinf_norm`` and ``closed_loop_stable`` of ``p`` with ``K`` (None: all
    None), recomputed here; ``mixed``: each norm on its channel of the plant (``p.channel``),
    else both on the whole w -> z."""
    if K is None:
        return {"h2_norm": None, "hinf_norm": None, "closed_loop_stable": None}
    A, B, C, D = closed_loop(p, K)
    every = (list(range(B.shape[1])), list(range(C.shape[0])))
    (w2, z2), (wi, zi) = (p.channel("h2"), p.channel("hinf")) if mixed else (every, every)
    return {"h2_norm": h2_of(A, B[:, w2], C[z2, :], D[np.ix_(z2, w2)]),
            "hinf_norm": hinf_check(A, B[:, wi], C[zi, :], D[np.ix_(zi, wi)]),
            "closed_loop_stable": stable(A)}
