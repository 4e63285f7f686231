"""The exact fallback of the Youla method's matrix channels: one LMI per constrained
frequency, cutting planes on the frequencies.

Kelley's half-spaces (:mod:`.youla_cuts`) converge fast where few singular values of the
H-infinity channel press against gamma, but slowly where a bound far below the H2 design's
norm makes several of them active over a band (they must approximate a curved boundary in
many directions). There the program falls back to the exact spectral-norm bound at a few
frequencies: the real form of the LMI ``[[gamma I, T], [T^H, gamma I]] >= 0`` (not the
conservative Frobenius bound), solved by cvxpy/Clarabel, the frequencies chosen as the local
maxima of sigma_max(T(jw)) above gamma on the dense grid, round by round.

References
----------
.. [1] S. P. Boyd, C. H. Barratt, "Linear controller design: limits of performance",
   Prentice Hall 1991, ch. 14-15 (cutting-plane methods for specifications on a grid).
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from ..core.errors import Infeasible, SynthesisError
from ..core.lazy import cvxpy as cp
from .youla_basis import YoulaData, affine_from_responses


def real_form_maps(nz: int, nw: int) -> tuple[np.ndarray, np.ndarray]:
    """vec([[Hr, -Hi], [Hi, Hr]]) = SR vec(Re T) + SI vec(Im T) (+ gamma I), the real form of
    the Hermitian [[gamma I, T], [T^H, gamma I]] (column-major vec)."""
    P = nz + nw
    m = 2 * P
    SR, SI = np.zeros((m * m, nz * nw)), np.zeros((m * m, nz * nw))
    for b in range(nw):
        for a in range(nz):
            j = a + nz * b
            for r, c in ((a, nz + b), (nz + b, a), (P + a, P + nz + b), (P + nz + b, P + a)):
                SR[r + m * c, j] += 1.0
            for r, c, v in ((a, P + nz + b, -1.0), (nz + b, P + a, 1.0),
                            (P + a, nz + b, 1.0), (P + nz + b, a, -1.0)):
                SI[r + m * c, j] += v
    return SR, SI


def _lmis(theta, T1v, M, shape, gamma) -> list:
    """[[gamma I, T(jw_k)], [T^H, gamma I]] >= 0 (real form) at every given frequency."""
    nz, nw = shape
    SR, SI = real_form_maps(nz, nw)
    msz = 2 * (nz + nw)
    h_id = gamma * np.eye(msz).reshape(-1, order="F")
    cons = []
    for k in range(M.shape[0]):   # one affine matrix expression per frequency
        G = SR @ M[k].real + SI @ M[k].imag
        h0 = SR @ T1v[k].real + SI @ T1v[k].imag + h_id
        H = cp.reshape(G @ theta + h0, (msz, msz), order="F")
        cons.append(0.5 * (H + H.T) >> 0)
    return cons


def _scaled_lmis(T1v, M, shape, level: float):
    """constraints(phi, s) of the LMIs at ``level`` in the scaled variable theta = s phi."""
    return lambda phi, s: _lmis(phi, T1v / level, M * (s / level), shape, 1.0)


def conic_least_norm(data: YoulaData, nvar: int, constraints, gamma: float) -> np.ndarray:
    """theta of least norm under ``constraints(phi, s)`` by cvxpy/Clarabel, scaled as
    theta = s phi with the bound 1 (Clarabel's tolerances are absolute; the random plants have
    gamma ~ 1e4, the design plants theta ~ 1e-2); shared by the SOC and the LMI programs.

    Raises
    ------
    Infeasible
        No Q of this basis meets the bound on the given frequencies.
    """
    remaining = data.deadline - time.perf_counter()
    if remaining <= 0:
        data.exhausted = True
        raise SynthesisError("youla: time budget exhausted")
    s = data.h2_opt if data.h2_opt > 0 else 1.0
    phi = cp.Variable(nvar)
    prob = cp.Problem(cp.Minimize(cp.norm(phi, 2)), constraints(phi, s))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        try:
            kw = {} if not np.isfinite(remaining) else {"time_limit": float(remaining)}
            prob.solve(solver="CLARABEL", **kw)
        except cp.SolverError:
            # Clarabel's NumericalError here is (in every case seen) an objective diverging
            # towards an infeasible grid problem: no bounded Q of this basis was found
            raise Infeasible(f"youla: no bounded Q of this basis meets gamma = {gamma:.6g} "
                             f"on the grid (the conic solver diverged)") from None
    if prob.status in ("infeasible", "infeasible_inaccurate"):
        raise Infeasible(f"youla: no Q of this basis meets gamma = {gamma:.6g} on the grid")
    if prob.status not in ("optimal", "optimal_inaccurate") or phi.value is None:
        raise SynthesisError(f"youla: conic solver status '{prob.status}'")
    return s * np.asarray(phi.value, dtype=float)


def solve_lmi_cuts(data: YoulaData, resp: tuple, Phi: np.ndarray, gamma: float,
                   level: float, theta: np.ndarray, sigma, pick,
                   max_rounds: int = 40) -> np.ndarray:
    """theta meeting ``gamma`` at every grid point, by LMI cutting planes at ``level`` (<=
    gamma) started at the frequencies ``pick(sigma(theta))`` of the given theta (the stalled
    Kelley iterate). ``sigma(theta)``: sigma_max on the grid; ``pick(sig)``: grid indices.
    """
    active = np.zeros(Phi.shape[0], bool)
    for _ in range(max_rounds):
        sig = sigma(theta)
        if not (sig > gamma).any():
            return theta
        new = np.zeros_like(active)
        new[pick(sig)] = True
        if not (new & ~active).any():
            raise SynthesisError("youla: the LMI cutting planes stalled")
        active |= new
        idx = np.flatnonzero(active)
        T1v, M, shape = affine_from_responses(tuple(G[idx] for G in resp), Phi[idx])
        theta = conic_least_norm(data, M.shape[2], _scaled_lmis(T1v, M, shape, level), level)
    raise SynthesisError(f"youla: the LMI cutting planes did not converge in {max_rounds} "
                         f"rounds")
