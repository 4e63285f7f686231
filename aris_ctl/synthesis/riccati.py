"""Riccati and Hamiltonian tools shared by the synthesis methods.

* :func:`ric`: stabilizing Riccati solution from a Hamiltonian by an ordered real Schur form
  (symplectic balancing first).
* :func:`hamiltonian`: the Hamiltonian of a Riccati equation with cross term.
* :func:`pbh_fails`, :func:`check_stabilizable`: the PBH test of stabilizability/detectability,
  failures said in words.

References
----------
.. [1] J. C. Doyle, K. Glover, P. P. Khargonekar, B. A. Francis, "State-space solutions to
   standard H2 and H-infinity control problems", IEEE TAC 34(8), 831-847, 1989.
.. [2] K. Zhou, J. C. Doyle, K. Glover, "Robust and Optimal Control", Prentice Hall 1996,
   ch. 13 (algebraic Riccati equations, dom(Ric)).
"""

from __future__ import annotations

import numpy as np

from ..core.errors import AssumptionError, SynthesisError
from ..core.lapack import balance_scaling, real_schur, singular_values, solve


def ric(H: np.ndarray, what: str = "Riccati") -> np.ndarray:
    """Stabilizing solution X = X2 X1^-1 of the Riccati equation of Hamiltonian ``H``.

    Raises
    ------
    SynthesisError
        ``H`` has eigenvalues on the imaginary axis (message contains 'imaginary axis') or
        X1 is singular (message contains 'singular').
    """
    n = H.shape[0] // 2
    if not n:   # a plant without states: the empty solution
        return np.zeros((0, 0))
    d = _symplectic_scaling(H)
    d_inv = 1.0 / d
    Hs = H * np.concatenate([d_inv, d])[:, None] * np.concatenate([d, d_inv])
    eps = 1e-11 * max(1.0, float(np.abs(Hs).sum(axis=0).max()))
    if not np.isfinite(eps):   # the scaled H overflowed (H itself is finite: see the scaling)
        raise ValueError("array must not contain infs or NaNs")
    Z, sdim = _stable_schur(Hs, eps)
    if sdim != n:
        raise SynthesisError(f"{what}: Hamiltonian has eigenvalues on the imaginary axis")
    X1, X2 = Z[:n, :n], Z[n:, :n]
    sv = singular_values(X1)              # cond(X1) > 1e12, without np.linalg.cond's
    if n and not sv[0] <= 1e12 * sv[-1]:  # wrapping (a third of a small ric's time)
        raise SynthesisError(f"{what}: stable subspace is not complementary (X1 singular)")
    X = solve(X1.T, X2.T).T / np.multiply.outer(d, d)
    return 0.5 * (X + X.T)


def _symplectic_scaling(H: np.ndarray) -> np.ndarray:
    """d such that diag(1/d, d) H diag(d, 1/d) is balanced and still Hamiltonian."""
    n = H.shape[0] // 2
    if not n:
        return np.ones(0)
    s = balance_scaling(np.abs(H))   # raises ValueError on non-finite entries of H
    d = np.sqrt(s[:n] / s[n:])
    return np.minimum(np.maximum(d, 1e-150), 1e150)


def _stable_schur(H: np.ndarray, eps: float) -> tuple[np.ndarray, int]:
    """(Z, sdim) of the real Schur form of ``H`` ordered with Re < -eps first
    (:func:`~aris_ctl.core.lapack.real_schur`: scipy's to the bit, without its wrapper);
    ``H`` is finite (the caller checked it)."""
    _, Z, sdim = real_schur(H, lambda re, im: re < -eps, check_finite=False)
    return Z, sdim


def hamiltonian(A, B, Q, R, S) -> np.ndarray:
    """Hamiltonian of A'X + XA + Q - (XB + S) R^-1 (B'X + S') = 0 (``R=None``: R = I)."""
    n = A.shape[0]
    if R is None:   # R = I: R^-1 [B' S'] is [B' S'] (and LU of I would return it exactly)
        RiBt, RiSt = B.T, S.T
    else:
        Ri_BS = solve(R, np.hstack([B.T, S.T])) if B.shape[1] else np.zeros((0, 2 * n))
        RiBt, RiSt = Ri_BS[:, :n], Ri_BS[:, n:]
    Ah = A - B @ RiSt
    H = np.empty((2 * n, 2 * n))   # filled in place: np.block costs more than the products
    H[:n, :n], H[:n, n:] = Ah, -B @ RiBt
    H[n:, :n], H[n:, n:] = S @ RiSt - Q, -Ah.T
    return H


def pbh_fails(A, B, eigenvalues: np.ndarray | None = None) -> list[complex]:
    """Eigenvalues of A with Re >= 0 at which rank [A - lambda I, B] < n (PBH test).

    ``eigenvalues``: those of A if the caller has them (not recomputed).
    """
    n = A.shape[0]
    bad = []
    scale = max(1.0, np.abs(A).max(initial=0.0), np.abs(B).max(initial=0.0))
    for lam in (np.linalg.eigvals(A) if eigenvalues is None else eigenvalues):
        if lam.real < -1e-9 * max(1.0, abs(lam)):
            continue
        s = np.linalg.svd(np.hstack([A - lam * np.eye(n), B]), compute_uv=False)
        if s[n - 1] < 1e-9 * scale:
            bad.append(complex(lam))
    return bad


def check_stabilizable(A, B, what: str, dual: bool = False,
                       eigenvalues: np.ndarray | None = None) -> None:
    """Raise AssumptionError if (A, B) is not stabilizable ((C, A) detectable if ``dual``).

    ``eigenvalues``: those of A if the caller has them (A and A' share them).
    """
    bad = pbh_fails(A.T, B.T, eigenvalues) if dual else pbh_fails(A, B, eigenvalues)
    if bad:
        lam = ", ".join(f"{v.real:.3g}{v.imag:+.3g}j" for v in bad[:3])
        if dual:
            raise AssumptionError(f"{what}: (C2, A) is not detectable: the measurements y do "
                                  f"not see the mode(s) at s = {lam}")
        raise AssumptionError(f"{what}: (A, B2) is not stabilizable: the control inputs u "
                              f"cannot reach the mode(s) at s = {lam}")
