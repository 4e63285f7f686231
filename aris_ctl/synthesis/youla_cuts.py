"""The convex program of the Youla method: min ||theta|| (the H2 cost) subject to the
H-infinity bound on a frequency grid.

``||T_inf(jw)|| <= gamma`` is a second-order cone where the channel is a vector (exact
spectral norm, all grid points at once: :func:`solve_program`). A matrix channel is solved
by Kelley's cutting planes (:func:`solve_on_grid`): the half-spaces
``Re(u^H T(jw) v) <= gamma`` of the singular pairs above gamma at the local maxima of
``sigma_max(T(jw))`` above gamma, evaluated on a dense grid from the factor responses, each
program a least-distance problem solved exactly by NNLS. The cuts are valid for every basis
and every gamma, so one plant's cuts serve all its solves.

References
----------
.. [1] S. P. Boyd, C. H. Barratt, "Linear controller design: limits of performance",
   Prentice Hall 1991, ch. 14-15 (cutting-plane methods for specifications on a grid).
.. [2] P. Bruinsma, M. Steinbuch, "A fast algorithm to compute the H-infinity norm of a
   transfer function matrix", Systems & Control Letters 14, 1990 (AB13DD).
.. [3] J. E. Kelley, "The cutting-plane method for solving convex programs", J. SIAM 8(4),
   703-712, 1960.
.. [4] C. L. Lawson, R. J. Hanson, "Solving least squares problems", SIAM 1995, ch. 23
   (least distance programming through NNLS).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import nnls

from ..core.errors import Infeasible, SynthesisError
from ..core.lazy import cvxpy as cp
from ..core.lti import is_stable, linf_peak
from .youla_basis import YoulaData, affine_from_responses, freqresp, laguerre_freq
from .youla_lmi import conic_least_norm, solve_lmi_cuts


def _soc_constraints(theta, T1v, M, gamma):
    """||T(jw_k)|| <= gamma at every grid point of a vector channel: one second-order cone
    per frequency (the exact spectral norm of a vector)."""
    K, m, nvar = M.shape
    MR = np.concatenate([M.real, M.imag], axis=1).reshape(K * 2 * m, nvar)
    T1R = np.concatenate([T1v.real, T1v.imag], axis=1).reshape(K * 2 * m)
    X = cp.reshape(MR @ theta + T1R, (K, 2 * m), order="C")
    return [cp.SOC(gamma * np.ones(K), X, axis=1)]


def solve_program(data: YoulaData, a: float, order: int, w: np.ndarray,
                  gamma: float) -> np.ndarray:
    """theta minimizing ||theta|| (i.e. the H2 cost) subject to the gridded H-infinity bound
    of a vector channel (second-order cones on all of ``w``).

    Raises
    ------
    Infeasible
        No Q of this basis meets the bound on the grid.
    """
    T1v, M, _ = affine_from_responses(channel_response(data, w), laguerre_freq(a, order, w))
    return conic_least_norm(data, M.shape[2], lambda phi, sc: _soc_constraints(
        phi, T1v / gamma, M * (sc / gamma), 1.0), gamma)


def peak(sys: tuple) -> tuple[float, float]:
    """Exact H-infinity norm and peak frequency in rad/s (:func:`~aris_ctl.core.lti.linf_peak`,
    the AB13DD call of every reported norm); (inf, nan) if unstable."""
    A, B, C, D = sys
    if not is_stable(A):
        return np.inf, np.nan
    return linf_peak(A, B, C, D)


def channel_response(data: YoulaData, w: np.ndarray) -> tuple[np.ndarray, ...]:
    """T1(jw), T2(jw), T3(jw) of the H-infinity channel (basis independent), shapes
    (K, nz, nw), (K, nz, nu), (K, ny, nw).

    Kept in ``data.responses`` by frequency: every solve on the plant (each verification
    round, order, pole and gamma) evaluates only the frequencies not seen before -- the
    grids of successive rounds differ by the few points added at the peaks. A kept value is
    the value a new evaluation would give, bit for bit: :func:`~aris_ctl.core.fastfreq.
    freqresp` evaluates every frequency alone after one decomposition of A.
    """
    w = np.asarray(w, dtype=float)
    known_w, known = data.responses or (np.empty(0), None)
    new = np.setdiff1d(w, known_w)
    if new.size:
        fresh = tuple(freqresp(f, new) for f in data.factors["hinf"])
        if known is not None:
            fresh = tuple(np.concatenate(pair) for pair in zip(known, fresh, strict=True))
        known_w = np.concatenate([known_w, new])
        order = np.argsort(known_w)
        known_w, known = known_w[order], tuple(f[order] for f in fresh)
        data.responses = (known_w, known)
    at = np.searchsorted(known_w, w)
    return tuple(k[at] for k in known)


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


# --------------------------------------------------------------------------- matrix channels
@dataclass
class SpectralCuts:
    """Supporting half-spaces of the bound ``sigma_max(T(jw)) <= gamma``, in a basis-free form.

    For unit vectors u, v, ``Re(u^H T(jw) v) <= sigma_max(T(jw))``, so every
    ``Re(u^H T(jw) v) <= gamma`` holds for every Q that meets the bound at w: a valid cut for
    every basis order, Laguerre pole and gamma. With ``T = T1 + T2 Q T3`` it is affine in the
    coefficients of Q: ``Re(u^H T1 v) + Re(sum_k L_k(jw) p^H Theta_k q) <= gamma`` with
    ``p = T2(jw)^H u`` and ``q = T3(jw) v``. Stored as ``(w, p, q, c = Re u^H T1 v)``.
    """

    w: np.ndarray
    p: np.ndarray   # (m, nu)
    q: np.ndarray   # (m, ny)
    c: np.ndarray   # (m,)
    _rows: dict = field(default_factory=dict, repr=False)   # {(a, N): rows of the first cuts}
    active: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))   # at the last solve

    @classmethod
    def empty(cls, nu: int, ny: int) -> SpectralCuts:
        return cls(np.zeros(0), np.zeros((0, nu), complex), np.zeros((0, ny), complex),
                   np.zeros(0))

    def add(self, w, p, q, c) -> None:
        self.w = np.concatenate([self.w, w])
        self.p, self.q = np.vstack([self.p, p]), np.vstack([self.q, q])
        self.c = np.concatenate([self.c, c])
        self.active = np.concatenate([self.active, np.ones(len(w), bool)])

    def truncate(self, n: int) -> None:
        """Keep the first ``n`` cuts (drop those added since: cuts of a failed attempt whose
        level was tighter than the next one's)."""
        self.w, self.p, self.q, self.c = self.w[:n], self.p[:n], self.q[:n], self.c[:n]
        self.active = self.active[:n]
        self._rows = {key: rows[:n] for key, rows in self._rows.items()}

    def rows(self, a: float, order: int) -> np.ndarray:
        """(m, N nu ny): cut j is ``rows[j] @ theta + c[j] <= gamma`` in the order-N basis of
        pole a (theta = [vec(Theta_1); ...], column-major, as in :func:`q_system`); the rows
        of earlier cuts are remembered per basis (cuts are only ever appended)."""
        done = self._rows.get((a, order), np.zeros((0, order * self.p.shape[1]
                                                    * self.q.shape[1])))
        k = done.shape[0]
        if k < len(self.w):
            Phi = laguerre_freq(a, order, self.w[k:])
            new = np.einsum("mk,mj,mi->mkji", Phi, self.q[k:], self.p[k:].conj()).real
            done = np.vstack([done, new.reshape(len(self.w) - k, -1)])
            self._rows = {(a, order): done}   # one basis at a time (memory)
        return done


def least_distance(R: np.ndarray, b: np.ndarray) -> np.ndarray | None:
    """argmin ||x|| subject to R x <= b, or None if the set is empty.

    Lawson & Hanson's least-distance program through their NNLS: with ``E = [-R^T; -b^T]``
    and ``f = e_(n+1)``, the residual ``r = E u - f`` of ``min ||E u - f||, u >= 0`` gives
    ``x = -r[:n] / r[n]``; a zero residual is a Farkas certificate that the constraints are
    inconsistent (``u >= 0``, ``R^T u = 0``, ``b^T u = -1``) (Lawson & Hanson 1995, ch. 23).
    scipy's NNLS is not trusted blindly (its C reimplementation has returned suboptimal
    points with a false zero residual, scipy issues 25389 and 26180, and crashes on an
    empty matrix): the residual is recomputed here, the point is accepted only with its KKT
    conditions met (feasible, multipliers >= 0, complementary slackness), else the program
    is re-solved as a QP by Clarabel.
    """
    m, n = R.shape
    if m == 0:
        return np.zeros(n)
    E = np.vstack([-R.T, -b[None, :]])
    f = np.zeros(n + 1)
    f[-1] = 1.0
    try:
        u, _ = nnls(E, f, maxiter=max(10 * m, 100))
    except RuntimeError:   # NNLS iteration limit
        return _least_distance_qp(R, b)
    r = E @ u - f
    if np.linalg.norm(r) < 1e-10 and u.min(initial=0.0) >= 0:
        return None
    if -r[-1] < 1e-12:
        return _least_distance_qp(R, b)
    # x = -R^T lam with lam = u / |r[n]|: stationarity holds by construction; primal
    # feasibility, lam >= 0 and complementary slackness make it a certified optimum
    x, lam = -r[:-1] / r[-1], u / -r[-1]
    slack = b - R @ x
    tol = 1e-9 * (1.0 + np.abs(b))
    if np.any(slack < -tol) or lam.min() < 0 or np.any(lam * np.abs(slack) > tol * (1 + lam)):
        return _least_distance_qp(R, b)
    return x


def _least_distance_qp(R: np.ndarray, b: np.ndarray) -> np.ndarray | None:
    """The same program by cvxpy/Clarabel (the fallback of :func:`least_distance`)."""
    x = cp.Variable(R.shape[1])
    prob = cp.Problem(cp.Minimize(cp.sum_squares(x)), [R @ x <= b])
    try:
        prob.solve(solver="CLARABEL")
    except cp.SolverError as exc:
        raise SynthesisError(f"youla: least-distance program not solved ({exc})") from None
    if prob.status in ("infeasible", "infeasible_inaccurate"):
        return None
    if x.value is None:
        raise SynthesisError(f"youla: least-distance program status '{prob.status}'")
    return np.asarray(x.value, dtype=float)


CUT_RTOL = 1e-4   # cuts are placed at gamma (1 - CUT_RTOL): the grid then meets gamma
KELLEY_ROUNDS = 150   # then the exact LMI fallback (youla_lmi)
NEAR_ACTIVE = 1e-8   # slack (normalized cut) below which a cut joins the working set


def _cut_points(sig: np.ndarray, level: float, spread: int = 8) -> np.ndarray:
    """Grid points to cut at: the local maxima of sigma above ``level``, its global maximum
    and ``spread`` points spread over the violated set (a flat band -- the design plants'
    quasi-static current response -- otherwise gains one cut per round)."""
    over = np.flatnonzero(sig > level)
    pick = (sig > level) & (sig >= np.roll(sig, 1)) & (sig >= np.roll(sig, -1))
    pick[np.argmax(sig)] = True
    pick[over[np.unique(np.linspace(0, len(over) - 1, spread).round().astype(int))]] = True
    return np.flatnonzero(pick)


def _new_cuts(resp: tuple, Phi: np.ndarray, theta: np.ndarray, idx: np.ndarray,
              nu: int, ny: int, level: float | None = None) -> tuple:
    """The cuts of the singular pairs of T(jw) above ``level`` (the top pair at least) at
    the grid points ``idx`` (w excluded: returned as the frequency index of each cut)."""
    G1, G2, G3 = (G[idx] for G in resp)
    Theta = theta.reshape(Phi.shape[1], ny, nu).transpose(0, 2, 1)
    T = G1 + G2 @ np.einsum("wk,kij->wij", Phi[idx], Theta) @ G3
    U, S, Vh = np.linalg.svd(T, full_matrices=False)
    take = S > (np.inf if level is None else level)
    take[:, 0] = True
    k, j = np.nonzero(take)
    u, v = U[k, :, j], Vh[k, j, :].conj()
    p = np.einsum("wai,wa->wi", G2[k].conj(), u)
    q = np.einsum("wjb,wb->wj", G3[k], v)
    c = np.einsum("wa,wab,wb->w", u.conj(), G1[k], v).real
    return k, p, q, c


def solve_on_grid(data: YoulaData, a: float, order: int, w: np.ndarray,
                  gamma: float) -> np.ndarray:
    """theta (H2 cost ``h2_opt^2 + ||theta||^2``) meeting the bound at every point of ``w``.

    A vector channel (SOC) is solved on all of ``w`` at once. A matrix channel by Kelley's
    cutting planes: the least-norm theta under the cuts collected so far, then the
    supporting half-spaces of the singular pairs above the bound (the top one at least) at
    the local maxima of ``sigma_max(T(jw))`` above it are added, until no grid point exceeds
    gamma; after KELLEY_ROUNDS without that, the exact LMIs of :mod:`.youla_lmi` take over
    from the last iterate. The
    cuts are kept in ``data.cuts`` and reused by every later solve on the same plant (other
    orders, poles, gamma, refined grids): they are valid for all of them
    (:class:`SpectralCuts`). Each program is a least-distance problem solved exactly by NNLS
    (:func:`least_distance`), far cheaper than one LMI per frequency (Boyd & Barratt 1991,
    ch. 14-15; Kelley 1960).

    Raises
    ------
    Infeasible
        The cuts are inconsistent: no Q of this basis meets the bound on the grid.
    """
    q = data.plant
    nu, ny = len(q.u), len(q.y)
    wi, zi = q.channel("hinf")
    if min(len(wi), len(zi)) == 1:
        return solve_program(data, a, order, w, gamma)
    if data.cuts is None:
        data.cuts = SpectralCuts.empty(nu, ny)
    resp = channel_response(data, w)
    Phi = laguerre_freq(a, order, w)
    level = gamma * (1 - CUT_RTOL)
    # scaled: theta = s phi (the design plants have theta ~ 1e-2, random plants ~ 1e4)
    s = data.h2_opt if data.h2_opt > 0 else 1.0
    theta, phi = np.zeros(order * nu * ny), None
    for _ in range(KELLEY_ROUNDS):
        if len(data.cuts.w):
            phi = _least_norm_under(data.cuts, a, order, level, s, gamma, phi)
            theta = s * phi
        sig = grid_sigma(resp, Phi, theta, nu, ny)
        if not (sig > gamma).any():
            return theta
        data.spend_round()
        idx = _cut_points(sig, level)
        k, p, qv, c = _new_cuts(resp, Phi, theta, idx, nu, ny, level)
        data.cuts.add(w[idx][k], p, qv, c)
    # stalled: several singular values active over a band -- the exact LMIs from here
    if not data.lmi_fallback:
        data.exhausted = True
        raise SynthesisError(f"youla: cutting planes stalled after {KELLEY_ROUNDS} rounds "
                             f"(the LMI fallback is off)")
    return solve_lmi_cuts(data, resp, Phi, gamma, level, theta,
                          lambda th: grid_sigma(resp, Phi, th, nu, ny),
                          lambda sig: _cut_points(sig, level))


def _least_norm_under(cuts: SpectralCuts, a: float, order: int, level: float, s: float,
                      gamma: float, start: np.ndarray | None = None) -> np.ndarray:
    """phi = theta / s of least norm under every cut at ``level`` (rows normalized).

    Solved on a working set -- the cuts within NEAR_ACTIVE of ``start`` (the previous
    solution of the same basis), which includes the new ones, or else those active at the
    last solve in any basis -- grown by every violated cut until none is: the optimum of the
    working set is then that of all cuts, at the cost of the near-active ones only.
    """
    R = cuts.rows(a, order) * s
    nr = np.linalg.norm(R, axis=1)
    if np.any(cuts.c[nr <= 1e-300] > level):   # a cut no Q can move
        raise Infeasible(f"youla: no order-{order} Q meets gamma = {gamma:.6g} on the grid")
    nr = np.maximum(nr, 1e-300)
    R, b = R / nr[:, None], (level - cuts.c) / nr
    # the cuts added since start are violated there, so they are in the working set; without
    # a start (a new basis), the cuts active at the last solve of any basis and the new ones
    work = cuts.active.copy() if start is None else b - R @ start <= NEAR_ACTIVE
    while True:
        phi = least_distance(R[work], b[work])
        if phi is None:
            raise Infeasible(f"youla: no order-{order} Q meets gamma = {gamma:.6g} on the "
                             f"grid")
        slack = b - R @ phi
        cuts.active = slack <= NEAR_ACTIVE
        viol = (slack < -1e-9) & ~work
        if not viol.any():
            return phi
        work |= viol
