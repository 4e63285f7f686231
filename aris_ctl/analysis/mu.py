"""The D-G upper bound of mu as an LMI (global, slow beyond ~10 x 10).

At one frequency mu(M) <= beta if there are D > 0 commuting with Delta and G Hermitian (real
blocks only) with M^H D M + j (G M - M^H G) - beta^2 D <= 0 (DG). :func:`dg_lmi_bound`
bisects beta on this LMI (cvxpy + Clarabel). The cheap bounds (Osborne, the locally
optimized D-G bound) and the lower bounds are the kernels of :mod:`aris_ctl.synthesis.dscales`,
shared with the D-K iteration.

References
----------
.. [1] Fan, Tits & Doyle (IEEE TAC 1991), the D-G scalings (cited in full in
   :mod:`aris_ctl.synthesis.dscales`, with Young, Newlin & Doyle 1995 for the bounds).
"""

from __future__ import annotations

import numpy as np

from ..synthesis.dscales import Blocks, osborne_bound, osborne_scaling


def _hermitian_basis(blocks: Blocks, n: int, which: str) -> list[np.ndarray]:
    """Real-coefficient basis of the allowed D (``which='d'``) or G (``'g'``) matrices."""
    basis, i = [], 0
    for size, kind in blocks:
        if kind == "complex":
            if which == "d":
                e = np.zeros((n, n), complex)
                e[i:i + size, i:i + size] = np.eye(size)
                basis.append(e)
        else:
            for a in range(size):
                for b in range(a, size):
                    e = np.zeros((n, n), complex)
                    e[i + a, i + b] = e[i + b, i + a] = 1.0
                    basis.append(e)
                    if a != b:
                        e = np.zeros((n, n), complex)
                        e[i + a, i + b], e[i + b, i + a] = 1j, -1j
                        basis.append(e)
        i += size
    return basis


def _real(h: np.ndarray) -> np.ndarray:
    """The real symmetric form [[Re, -Im], [Im, Re]] of a Hermitian matrix (same inertia)."""
    return np.block([[h.real, -h.imag], [h.imag, h.real]])


def _dg_problem(M: np.ndarray, blocks: Blocks):
    """The (DG) feasibility problem at one frequency with beta^2 as a cvxpy Parameter.

    D and G are written in a real basis, so every matrix of the LMI is precomputed and cvxpy
    sees one affine map of two coefficient vectors (fast to canonicalize; DPP in beta^2).
    """
    import cvxpy as cp

    n = M.shape[0]
    Mh = M.conj().T
    dB, gB = _hermitian_basis(blocks, n, "d"), _hermitian_basis(blocks, n, "g")
    stack = lambda mats: np.stack([_real(m).ravel() for m in mats], axis=1)  # noqa: E731
    P = stack([Mh @ e @ M for e in dB])
    E = stack(dB)
    Q = stack([1j * (e @ M - Mh @ e) for e in gB]) if gB else np.zeros((4 * n * n, 0))
    x, t = cp.Variable(len(dB)), cp.Parameter(nonneg=True)
    y = cp.Variable(max(len(gB), 1))
    lhs = P @ x - t * (E @ x) + (Q @ y[:len(gB)] if gB else 0)
    L = cp.reshape(lhs, (2 * n, 2 * n), order="C")
    Dm = cp.reshape(E @ x, (2 * n, 2 * n), order="C")
    # D >= I normalizes the homogeneous LMI; the small margin keeps "feasible" strict
    cons = [0.5 * (L + L.T) << -1e-9 * np.eye(2 * n), 0.5 * (Dm + Dm.T) >> np.eye(2 * n)]
    return cp.Problem(cp.Minimize(0), cons), t


def _feasible(problem) -> bool:
    import cvxpy as cp

    try:
        problem.solve(solver=cp.CLARABEL)
    except cp.SolverError:
        return False
    return problem.status == "optimal"


def dg_lmi_bound(M: np.ndarray, blocks: Blocks, rel_tol: float = 1e-3, lower: float = 0.0) -> float:
    """The D-G upper bound (DG) by bisection on beta between ``lower`` and Osborne's bound."""
    hi = osborne_bound(M, blocks) * (1 + 1e-9) + 1e-300
    if len(blocks) == 1 and blocks[0][1] == "complex":
        return hi  # one full complex block: mu = sigma_max, nothing to gain
    lo = min(lower, hi)
    d = osborne_scaling(M, blocks)   # mu(S M S^-1) = mu(M): the LMI sees a balanced matrix
    problem, t = _dg_problem((d[:, None] * M) / d[None, :], blocks)
    while hi - lo > rel_tol * hi:
        mid = 0.5 * (lo + hi)
        t.value = mid ** 2
        if _feasible(problem):
            hi = mid
        else:
            lo = mid
    return hi
