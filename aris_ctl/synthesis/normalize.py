"""Normal form of a generalized plant: loop shifting of D22, scaling of D12, D21 to orthonormal
columns/rows (undone on the controller on the way out), state balancing.

References
----------
.. [1] M. G. Safonov, D. J. N. Limebeer, R. Y. Chiang, "Simplifying the H-infinity theory via
   loop-shifting, matrix-pencil and descriptor concepts", Int. J. Control 50(6), 1989.
.. [2] K. Zhou, J. C. Doyle, K. Glover, "Robust and Optimal Control", Prentice Hall 1996,
   sec. 17.2 (relaxing the assumptions: loop shifting and scaling).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.errors import AssumptionError, SynthesisError
from ..core.lapack import balance_scaling, svd
from ..core.lti import abcd
from ..design.plant import PartitionedPlant


@dataclass
class Normalization:
    """A plant in normal form and the maps back to the original u, y and states.

    The normal form has D22 = 0, D12' D12 = I, D21 D21' = I and balanced states:
    x = T xt, u = Tu ut, yt = Ty (y - D22 u).
    """

    plant: PartitionedPlant
    T: np.ndarray
    Tu: np.ndarray
    Ty: np.ndarray
    D22: np.ndarray

    def controller(self, K) -> tuple[np.ndarray, ...]:
        """Controller of the normal form -> controller of the original plant (u = K y)."""
        Ak, Bk, Ck, Dk = abcd(K)
        # scaling: u = Tu ut, yt = Ty y0 with y0 = y - D22 u
        Bk, Ck, Dk = Bk @ self.Ty, self.Tu @ Ck, self.Tu @ Dk @ self.Ty
        if not self.D22.any():   # no loop shift to undo
            return Ak, Bk, Ck, Dk
        # loop shift: u = K0 (y - D22 u)
        M = np.eye(Dk.shape[0]) + Dk @ self.D22
        if np.linalg.cond(M) > 1e12:
            raise SynthesisError("cannot undo the D22 loop shift: I + Dk D22 is singular")
        Mi = np.linalg.inv(M)
        A2 = Ak - Bk @ self.D22 @ Mi @ Ck
        B2 = Bk @ (np.eye(Dk.shape[1]) - self.D22 @ Mi @ Dk)
        return A2, B2, Mi @ Ck, Mi @ Dk


def balance_states(p: PartitionedPlant) -> np.ndarray:
    """Diagonal state scaling T (x = T xt) that balances [[A, B], [C, 0]]."""
    return np.diag(_balance_scaling(p.A, (p.B,), (p.C,)))


def _balance_scaling(A: np.ndarray, Bs: tuple, Cs: tuple) -> np.ndarray:
    """The diagonal of :func:`balance_states` from A and the column blocks ``Bs`` of B and
    the row blocks ``Cs`` of C (not stacked: only their largest entries per row / column)."""
    n = A.shape[0]
    if n == 0:
        return np.zeros(0)
    big = np.zeros((n + 1, n + 1))
    big[:n, :n] = np.abs(A)
    for B in Bs:
        if B.size:
            np.maximum(big[:n, n], np.abs(B).max(axis=1), out=big[:n, n])
    for C in Cs:
        if C.size:
            np.maximum(big[n, :n], np.abs(C).max(axis=0), out=big[n, :n])
    big[n, n] = 1.0
    scale = balance_scaling(big)
    return scale[:n] / scale[n]


def normalize(plant: PartitionedPlant, balance: bool = True,
              what: str = "synthesis") -> Normalization:
    """Loop-shift D22 away, scale D12/D21 to orthonormal columns/rows, balance the states.

    Raises
    ------
    AssumptionError
        D12 lacks full column rank or D21 full row rank (said in words).
    """
    p = plant
    U12, s12, V12t = svd(p.D12)
    U21, s21, V21t = svd(p.D21)
    nu, ny = len(p.u), len(p.y)
    r12, r21 = _rank(s12), _rank(s21)
    if r12 < nu:
        raise AssumptionError(f"{what}: D12 does not have full column rank (rank {r12} < "
                              f"nu = {nu}): some control input is not penalized in z (add a "
                              "weight on it)")
    if r21 < ny:
        raise AssumptionError(f"{what}: D21 does not have full row rank (rank {r21} < "
                              f"ny = {ny}): some measurement is noise-free (add sensor noise "
                              "on it)")
    Tu = V12t.T * (1.0 / s12)[None, :]        # u = Tu ut (= V12 diag(1/s12))
    Ty = (1.0 / s21)[:, None] * U21.T         # yt = Ty y0 (= diag(1/s21) U21')
    B2, C2 = p.B2 @ Tu, Ty @ p.C2
    t = _balance_scaling(p.A, (p.B1, B2), (p.C1, C2)) if balance else np.ones(p.n)
    ti = 1.0 / t
    q = p.with_blocks(A=ti[:, None] * p.A * t[None, :], B1=ti[:, None] * p.B1,
                      B2=ti[:, None] * B2, C1=p.C1 * t[None, :], C2=C2 * t[None, :],
                      D12=p.D12 @ Tu, D21=Ty @ p.D21, D22=np.zeros_like(p.D22))
    T = np.diag(t)
    return Normalization(q, T, Tu, Ty, p.D22.copy())


def _rank(s: np.ndarray) -> int:
    """Numerical rank from singular values in descending order (dgesdd's)."""
    if not s.size:
        return 0
    return int(np.count_nonzero(s > 1e-10 * max(1.0, float(s[0]))))
