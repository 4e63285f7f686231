"""Generic LTI helpers: one lower LFT (feedback interconnection u = K y), the same loop closed
by signal name, stability tests and the H2 / H-infinity norms of a realization.

The lower LFT of a partitioned plant P = [[P11, P12], [P21, P22]] with a controller K in
positive feedback (u = K y) is F_l(P, K) = P11 + P12 K (I - P22 K)^-1 P21, realized exactly
(the algebraic loop I - Dk D22 is solved, not approximated). Synthesis closes the loop of a
generalized plant with :func:`lower_lft`; analysis closes the physical loop by signal name
with :func:`connect_by_name`, which calls the same :func:`lower_lft`.

References
----------
.. [1] K. Zhou, J. C. Doyle, K. Glover, *Robust and Optimal Control*, Prentice Hall 1996,
   ch. 10 (linear fractional transformations).
.. [2] docs/conventions.md: model inputs/outputs and the positive-feedback convention.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg as sla

from .errors import ConfigError
from .lapack import balanced, real_schur


def abcd(K) -> tuple[np.ndarray, ...]:
    """(Ak, Bk, Ck, Dk) of a StateSpace or a 4-tuple, as 2-D float arrays (a static gain has
    empty A, B, C of consistent sizes)."""
    if isinstance(K, control.StateSpace):
        mats = (K.A, K.B, K.C, K.D)
    else:
        mats = K
    if all(type(m) is np.ndarray and m.ndim == 2 and m.dtype == np.float64 for m in mats):
        Ak, Bk, Ck, Dk = mats   # already 2-D float (what synthesis passes): no copies
    else:
        Ak, Bk, Ck, Dk = (np.atleast_2d(np.asarray(m, dtype=float)) for m in mats)
    nk = Ak.shape[0] if Ak.size else 0
    if nk == 0:
        Ak = np.zeros((0, 0))
        Bk = np.zeros((0, Dk.shape[1]))
        Ck = np.zeros((Dk.shape[0], 0))
    return Ak, Bk, Ck, Dk


@dataclass
class Loop:
    """A closed loop u = K y: the map w -> z and the maps w -> u, w -> y of the loop signals.

    States are the plant's then the controller's. ``Cu, Du`` give the fed-back u, ``Cy, Dy``
    the measured y (both in closed-loop states and w).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    Cu: np.ndarray
    Du: np.ndarray
    Cy: np.ndarray
    Dy: np.ndarray

    def abcd(self) -> tuple[np.ndarray, ...]:
        return self.A, self.B, self.C, self.D


def lower_lft(A, B1, B2, C1, C2, D11, D12, D21, D22, K, max_cond: float = np.inf) -> Loop:
    """Lower LFT F_l(P, K) of a partitioned plant with ``u = K y`` (positive feedback).

    Parameters
    ----------
    A, B1, B2, C1, C2, D11, D12, D21, D22 : ndarray
        The plant x' = A x + B1 w + B2 u, z = C1 x + D11 w + D12 u, y = C2 x + D21 w + D22 u.
    K : control.StateSpace or tuple (Ak, Bk, Ck, Dk)
    max_cond : float
        Largest condition number of I - Dk D22 accepted.

    Returns
    -------
    Loop

    Raises
    ------
    numpy.linalg.LinAlgError
        The loop is ill-posed (I - Dk D22 singular or worse conditioned than ``max_cond``).
    """
    Ak, Bk, Ck, Dk = abcd(K)
    n, nk = A.shape[0], Ak.shape[0]
    # u = Fu [x; xk] + Gu w ;  y = Fy [x; xk] + Gy w, with (I - Dk D22) u = Dk y0 + Ck xk
    # the blocks are filled in place: np.hstack / np.block cost more than the products here
    Fu = _columns(Dk @ C2, Ck)
    Gu = Dk @ D21
    if D22.any():   # else I - Dk D22 = I: nothing to solve
        M = np.eye(Dk.shape[0]) - Dk @ D22
        if max_cond < np.inf and M.size and np.linalg.cond(M) > max_cond:
            raise np.linalg.LinAlgError("I - Dk D22 is singular")
        Mi = np.linalg.inv(M)
        Fu, Gu = Mi @ Fu, Mi @ Gu
        Fy = D22 @ Fu
        Fy[:, :n] += C2
        Gy = D21 + D22 @ Gu
    else:
        Fy, Gy = _columns(C2, np.zeros((C2.shape[0], nk))), D21.copy()
    Acl = np.empty((n + nk, n + nk))
    Acl[:n], Acl[n:] = B2 @ Fu, Bk @ Fy
    Acl[:n, :n] += A
    Acl[n:, n:] += Ak
    Bcl = np.empty((n + nk, B1.shape[1]))
    Bcl[:n], Bcl[n:] = B1 + B2 @ Gu, Bk @ Gy
    Ccl = D12 @ Fu
    Ccl[:, :n] += C1
    Dcl = D11 + D12 @ Gu
    return Loop(Acl, Bcl, Ccl, Dcl, Fu, Gu, Fy, Gy)


def _columns(left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """[left, right] (``np.hstack`` of two 2-D float blocks with as many rows)."""
    out = np.empty((left.shape[0], left.shape[1] + right.shape[1]))
    out[:, :left.shape[1]], out[:, left.shape[1]:] = left, right
    return out


def connect_by_name(plant: control.StateSpace, k: control.StateSpace, inputs: list[str],
                    outputs: list[str], broken: tuple[str, ...] = ()) -> control.StateSpace:
    """Close u = K y by signal name (:func:`lower_lft`, the algebraic loop solved exactly).

    ``inputs`` are plant input labels kept external; ``outputs`` are plant output labels,
    controller output labels (the fed-back currents) or ``k:<u>`` for a ``broken`` channel,
    whose controller output is not fed back but returned.

    Raises
    ------
    ConfigError
        A discrete controller on a continuous plant, or an ill-posed loop.
    """
    if bool(plant.dt) != bool(k.dt):
        raise ConfigError("controller", "a discrete controller (dt) and a continuous model "
                          "cannot be connected directly; check judges a discrete controller on "
                          "the sampled-data loop (aris_ctl.analysis.sampled_loop)")
    a, b, c, d = (np.asarray(m, dtype=float) for m in (plant.A, plant.B, plant.C, plant.D))
    ak, bk, ck, dk = (np.asarray(m, dtype=float).reshape(s) for m, s in zip(
        (k.A, k.B, k.C, k.D), ((k.nstates, k.nstates), (k.nstates, k.ninputs),
                               (k.noutputs, k.nstates), (k.noutputs, k.ninputs)), strict=False))
    pin, pout, kout = list(plant.input_labels), list(plant.output_labels), list(k.output_labels)
    rows_y = [pout.index(n) for n in k.input_labels]
    conn = [i for i, n in enumerate(kout) if n not in broken]
    cols_u = [pin.index(kout[i]) for i in conn]
    cols_w = [pin.index(n) for n in inputs]
    rows_z = [pout.index(n) for n in outputs if n in pout]
    try:
        loop = lower_lft(a, b[:, cols_w], b[:, cols_u], c[rows_z], c[rows_y],
                         d[np.ix_(rows_z, cols_w)], d[np.ix_(rows_z, cols_u)],
                         d[np.ix_(rows_y, cols_w)], d[np.ix_(rows_y, cols_u)],
                         (ak, bk, ck[conn], dk[conn]))
    except np.linalg.LinAlgError:
        raise ConfigError("controller", "the loop is ill-posed: I - D_K D_yu is singular") from None
    yx = loop.Cy
    c_rows, d_rows = [], []
    for name in outputs:
        if name in pout:
            r = rows_z.index(pout.index(name))
            c_rows.append(loop.C[r])
            d_rows.append(loop.D[r])
        elif name in kout and name not in broken:
            j = conn.index(kout.index(name))
            c_rows.append(loop.Cu[j])
            d_rows.append(loop.Du[j])
        else:
            j = kout.index(name.removeprefix("k:"))
            c_rows.append(dk[j] @ yx + np.concatenate([np.zeros(a.shape[0]), ck[j]]))
            d_rows.append(dk[j] @ loop.Dy)
    n = loop.A.shape[0]
    c_cl = np.array(c_rows).reshape(len(outputs), n)
    d_cl = np.array(d_rows).reshape(len(outputs), len(inputs))
    return control.ss(loop.A, loop.B, c_cl, d_cl, plant.dt, inputs=inputs, outputs=outputs)


def max_real_pole(A: np.ndarray) -> float:
    """Largest real part of the eigenvalues of ``A`` (-inf for an empty matrix)."""
    return float(np.max(np.linalg.eigvals(A).real)) if A.size else -np.inf


def is_stable(A: np.ndarray) -> bool:
    """Hurwitz test with a small scale-aware margin."""
    if not A.size:
        return True
    return stable_eigenvalues(np.linalg.eigvals(A))


def stable_eigenvalues(ev: np.ndarray) -> bool:
    """The margin of :func:`is_stable` on given eigenvalues: max Re < -1e-12 max(1, |ev|)."""
    if not ev.size:
        return True
    scale = max(1.0, float(np.max(np.abs(ev))))
    return bool(np.max(ev.real) < -1e-12 * scale)


def h2_norm(A, B, C, D) -> float:
    """H2 norm of a stable system (inf if unstable or D != 0)."""
    return h2_and_poles(A, B, C, D)[0]


def h2_and_poles(A, B, C, D) -> tuple[float, np.ndarray]:
    """H2 norm (inf if unstable or D != 0) and the eigenvalues of ``A``, from ONE real Schur
    form of the diagonally balanced ``A``: its diagonal blocks are the eigenvalues (the
    stability test of :func:`is_stable`), and the same form solves the Lyapunov equation
    A P + P A' + B B' = 0 (Bartels-Stewart, LAPACK trsyl, as
    ``scipy.linalg.solve_continuous_lyapunov``), ||G||_2^2 = trace(C P C')."""
    if not A.size:
        return (np.inf if _has_feedthrough(C, D) else 0.0), np.zeros(0, dtype=complex)
    Ab, Bb, Cb = balanced(A, B, C)
    T, U, _ = real_schur(Ab)
    ev = _quasi_triangular_eigenvalues(T)
    if _has_feedthrough(C, D) or not stable_eigenvalues(ev):
        return np.inf, ev
    Bu = U.T @ Bb
    Y, scale, info = sla.lapack.dtrsyl(T, T, -Bu @ Bu.T, tranb="T")
    if info < 0:
        raise ValueError(f"dtrsyl: illegal value in argument {-info}")
    Cu = Cb @ U
    return float(np.sqrt(max(np.trace(Cu @ (Y * scale) @ Cu.T), 0.0))), ev


def h2_gramian_gap(A, B, C, D) -> float:
    """Relative disagreement of the H2 norm from the controllability Gramian
    (trace C P C') and from the observability Gramian (trace B' Q B) of a stable system.

    Both are the same number in exact arithmetic; on a nearly defective A (eigenvector
    condition ~1e18, e.g. a truncated controller mode that almost cancels a plant mode) the
    Lyapunov solutions lose digits and the two differ: a value beyond ~1e-8 says the H2 norm of
    this realization is not known to that accuracy. inf when unstable or D != 0.
    """
    if not A.size:
        return 0.0
    Ab, Bb, Cb = balanced(A, B, C)
    T, U, _ = real_schur(Ab)
    if _has_feedthrough(C, D) or not stable_eigenvalues(_quasi_triangular_eigenvalues(T)):
        return np.inf
    Bu, Cu = U.T @ Bb, Cb @ U
    P, sp, _ = sla.lapack.dtrsyl(T, T, -Bu @ Bu.T, tranb="T")
    Q, sq, _ = sla.lapack.dtrsyl(T, T, -Cu.T @ Cu, trana="T")
    hc = np.sqrt(max(np.trace(Cu @ (P * sp) @ Cu.T), 0.0))
    ho = np.sqrt(max(np.trace(Bu.T @ (Q * sq) @ Bu), 0.0))
    return float(abs(hc - ho) / max(hc, ho, 1e-300))


def _has_feedthrough(C, D) -> bool:
    return bool(np.abs(D).max(initial=0.0) > 1e-12 * max(1.0, np.abs(C).max(initial=0.0)))


def _quasi_triangular_eigenvalues(T: np.ndarray) -> np.ndarray:
    """Eigenvalues of a standardized real Schur form (LAPACK: a 2x2 block [[a, b], [c, a]]
    with b c < 0 has the eigenvalues a +- j sqrt(-b c))."""
    # w[i] = 0 unless a block starts at row i (its subdiagonal entry is 0 otherwise), and the
    # blocks are disjoint: row i gets +w[i], row i + 1 gets -w[i], no row gets two
    w = np.sqrt(np.abs(T.diagonal(-1) * T.diagonal(1)))
    imag = np.zeros(T.shape[0])
    imag[:-1] = w
    imag[1:] -= w
    return T.diagonal() + 1j * imag


def hinf_norm(A, B, C, D, tol: float = 1e-10, stable: bool | None = None,
              eigenvalues: np.ndarray | None = None) -> float:
    """H-infinity norm (slycot AB13DD; inf if unstable).

    ``stable``: the caller's verdict of :func:`is_stable` on ``A`` if it has one (not redone);
    ``eigenvalues``: those of ``A`` if the caller has them (e.g. from
    :func:`h2_and_poles`; not recomputed). The norm is that of
    ``control.norm(ss(A, B, C, D), "inf", tol)`` (its imaginary-axis pole test, then AB13DD
    as :func:`linf_peak` calls it), without building a StateSpace: ~0.3 ms less on a small
    loop. The eigenvalues of ``A`` are computed at most once, for the stability verdict and
    that pole test.
    """
    A = np.asarray(A, float)
    ev = eigenvalues
    if stable is None:
        if ev is None:
            ev = np.linalg.eigvals(A) if A.size else np.zeros(0)
        stable = stable_eigenvalues(ev)
    if not stable:
        return np.inf
    if not A.size or not B.size or not C.size:
        return float(np.linalg.norm(D, 2)) if D.size else 0.0
    ev = np.linalg.eigvals(A) if ev is None else ev
    if np.any(np.isclose(ev.real, 0.0)):  # python-control's own test
        return np.inf
    return linf_peak(A, B, C, D, tol)[0]


def linf_peak(A, B, C, D, tol: float = 1e-10, dt: float | None = None) -> tuple[float, float]:
    """(L-infinity norm, peak frequency in rad/s) of a realization by SLICOT AB13DD: the
    H-infinity norm when A is stable (continuous) or Schur (``dt``: sampled, the peak
    converted from rad/sample). The one AB13DD call of the package (norms, peaks, margins).

    AB13DD is called as ``control.norm(sys, "inf")`` calls it: balanced (EQUIL = 'S') and,
    when D = 0, told so (JOBD = 'Z'). On the 258-state loop of a Youla design of the MIM
    plant, the unbalanced call with the zero D passed as a matrix ('N', 'D') missed the peak
    at 0.0617 rad/s (0.790646 against 0.790782; balanced with 'D' 0.790711; a dense sweep
    0.790780), so a verification built on it passed a loop above its bound.

    Raises
    ------
    slycot.exceptions.SlycotArithmeticError
        A pole on the stability boundary (AB13DD's own test).
    """
    from slycot import ab13dd

    A, B, C, D = (np.atleast_2d(np.asarray(m, float)) for m in (A, B, C, D))
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    if n == 0:
        return (float(np.linalg.norm(D, 2)) if D.size else 0.0), 0.0
    jobd = "Z" if not D.any() else "D"
    norm, w = ab13dd("D" if dt else "C", "I", "S", jobd, n, m, p, A, np.eye(n), B, C,
                     D.reshape(p, m), tol)
    return float(norm), float(w) / (dt if dt else 1.0)
