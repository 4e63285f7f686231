"""Mixed H2/H-infinity synthesis by a Youla (Q) parametrization and a convex program.

Modules: :mod:`.youla_basis` (the parametrization and its factors), :mod:`.youla_cuts` (the
gridded conic program, cutting planes), this one (verification, basis order and pole search,
pole region, the method :func:`youlasyn`).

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
by Kelley's cutting planes started at the H2 optimum theta = 0 (the unconstrained minimizer
of the quadratic cost): the half-spaces ``Re(u^H T v) <= gamma`` of the top singular pairs at
the local maxima of sigma_max(T(jw)) above gamma on a dense grid, each program a
least-distance problem solved by NNLS; the cuts are valid for every basis and gamma and are
shared by all solves on the plant (:mod:`.youla_cuts`). Every candidate is verified by the
exact H-infinity norm (slycot AB13DD): if it exceeds gamma the peak frequency is added to the
grid and the program re-solved, and after a few refinements the grid bound is backed off.
Nothing unverified is returned.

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
import numpy as np

from ..core.errors import AssumptionError, Infeasible, SynthesisError
from ..core.lti import h2_gramian_gap, h2_norm
from ..design.plant import PartitionedPlant
from .options import check_option_values
from .region import check_region, loop_violations, region_violations
from .result import channel_hinf, channel_norms, close_loop_abcd, make_result
from .youla_basis import YoulaData, freqresp, frequency_grid, q_system, youla_controller, youla_data
from .youla_cuts import peak, solve_on_grid


def _verified(data, a, order, w, gamma, rounds: int = 8, warm: list | None = None):
    """Solve, verify the exact norm, refine the grid at the peak and back off until the
    closed loop meets gamma. Returns (theta, K, h2, hinf, grid size, rounds used).
    ``warm``: peak frequencies of earlier verifications, added to the grid (updated)."""
    q = data.plant
    nu, ny = len(q.u), len(q.y)
    wi, zi = q.channel("hinf")
    g_grid = gamma
    warm = [] if warm is None else warm
    w = np.unique(np.concatenate([w, warm]))
    for rnd in range(rounds):
        theta = solve_on_grid(data, a, order, w, g_grid)
        K = youla_controller(data, q_system(theta, a, order, nu, ny))
        hinf, fpk = _reported_peak(data, K)
        if hinf <= gamma:
            Acl, Bcl, Ccl, Dcl = close_loop_abcd(q, K)
            w2, z2 = q.channel("h2")
            h2 = h2_norm(Acl, Bcl[:, w2], Ccl[z2, :], Dcl[np.ix_(z2, w2)])
            return theta, K, h2, hinf, len(w), rnd + 1
        if np.isfinite(fpk):
            w = np.unique(np.concatenate([w, fpk * np.array([0.995, 1.0, 1.005])]))
            warm.append(fpk)
        if rnd >= 1 or not np.isfinite(fpk):   # grid refinement alone did not do it: back off
            g_grid *= min(gamma / hinf, 1.0) * (1 - 1e-6) if np.isfinite(hinf) else 0.99
    raise SynthesisError(f"youla: order {order}: could not verify ||T||_inf <= {gamma:.6g}")


def _matrix_channel(data: YoulaData) -> bool:
    wi, zi = data.plant.channel("hinf")
    return min(len(wi), len(zi)) > 1


def _reported_peak(data: YoulaData, K: tuple) -> tuple[float, float]:
    """Exact H-infinity norm and peak frequency of the candidate's loop on the plant as given
    (the norm every result reports), or on the normal form where that is the plant.

    One AB13DD per verification round: the normal-form loop is the same map (the
    normalization is a change of signal coordinates), so its norm would only repeat this one
    to rounding -- ~1e-6 on the design plants, whose C1 ~ 1e5 -- at the same cost.
    """
    p, k = ((data.plant, K) if data.original is None
            else (data.original, data.normalization.controller(K)))
    Acl, Bcl, Ccl, Dcl = close_loop_abcd(p, k)
    wi, zi = p.channel("hinf")
    return peak((Acl, Bcl[:, wi], Ccl[zi, :], Dcl[np.ix_(zi, wi)]))


def _pole_candidates(data: YoulaData, gamma: float | None = None) -> list[float]:
    """Laguerre poles to try: around the geometric mean of the closed-loop pole magnitudes.

    Matrix channels (each trial is a cutting-plane series): the upper edge of the band where
    the H2 design violates gamma, and 3 x it -- the bandwidth Q must have (the design plants
    violate it only in a quasi-static band far below their pole magnitudes' mean).
    """
    ev = np.linalg.eigvals(data.factors["hinf"][0][0])
    mag = np.abs(ev[np.abs(ev) > 1e-9])
    wc = float(np.exp(np.mean(np.log(mag)))) if mag.size else 1.0
    if gamma is not None and _matrix_channel(data):
        w = frequency_grid(data, wc)
        sig = np.linalg.norm(freqresp(data.factors["hinf"][0], w), 2, axis=(1, 2))
        edge = w[sig > gamma].max(initial=0.0)
        if edge > 0:
            return [edge, 3.0 * edge]
    return [wc / 3.0, wc, 3.0 * wc]


def _order_search(data, gamma, a, orders, tol_gain, max_vars, known=None):
    """Increase the basis order until the H2 gain per step is below ``tol_gain`` (twice in
    a row: one small step can be a plateau of a slowly converging basis). ``known``: order
    -> result already computed for this pole."""
    nuy = len(data.plant.u) * len(data.plant.y)
    best, history, small, warm = None, [], 0, []   # warm: verified peaks, order to order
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
            if best is None or not (data.exhausted or time.perf_counter() >= data.deadline):
                raise
            break   # out of budget: keep the best verified design
        history.append((N, res[2]))
        small = small + 1 if best is not None and best[2] - res[2] < tol_gain * best[2] else 0
        best = res + (N,) if best is None or res[2] < best[2] else best
        if small >= 2:   # two successive steps gained less than tol_gain
            break
    return best, history


def _nominal_poles(data: YoulaData) -> np.ndarray:
    """Poles of every Youla closed loop besides Q's own: eig(A + B2 F) and eig(A + L C2)."""
    q = data.plant
    return np.concatenate([np.linalg.eigvals(q.A + q.B2 @ data.F),
                           np.linalg.eigvals(q.A + data.L @ q.C2)])


# --------------------------------------------------------------------------- minimal form
def minimal_controller(plant: PartitionedPlant, K: tuple, ref: dict, gamma: float,
                       tol: float = 1e-9) -> tuple[tuple, str]:
    """Minimal realization of K (slycot TB01PD via :func:`control.minreal`), kept only if the
    closed-loop H2 norm is unchanged to 1e-6 (relative; ``ref["h2_norm"]``, K's own) and the
    exact H-infinity norm still meets gamma; otherwise the full realization is returned."""
    Ak, Bk, Ck, Dk = K
    if Ak.shape[0] == 0:
        return K, "empty"
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = control.minreal(control.ss(Ak, Bk, Ck, Dk), tol=tol, verbose=False)
    except (ValueError, np.linalg.LinAlgError, ImportError):
        return K, "minreal failed"
    reduced = tuple(np.atleast_2d(np.asarray(m, dtype=float)) for m in (r.A, r.B, r.C, r.D))
    if reduced[0].shape[0] >= Ak.shape[0]:
        return K, "already minimal"
    if reduced[0].size == 0:
        reduced = (np.zeros((0, 0)), np.zeros((0, Bk.shape[1])), np.zeros((Ck.shape[0], 0)), Dk)
    nr = channel_norms(plant, reduced, mixed=True)
    ok = (nr["closed_loop_stable"] and nr["hinf_norm"] <= gamma
          and abs(nr["h2_norm"] - ref["h2_norm"]) <= 1e-6 * ref["h2_norm"])
    return (reduced, "minreal (verified)") if ok else (K, "minreal rejected by verification")


TRUNCATION_H2_TOL = 1e-4   # H2 a balanced truncation may add (relative), verified


# the H2 of a truncation must be known to a tenth of what it may add: the two Gramians' values
# within this (the design loops show 2e-9 - 1e-6; the refused MIM truncation 2.1e-4)
H2_GRAMIAN_GAP = TRUNCATION_H2_TOL / 10


def truncated_controller(plant: PartitionedPlant, K: tuple, ref: dict, gamma: float,
                         region: dict | None = None,
                         h2_floor: float = 0.0) -> tuple[tuple, dict]:
    """The smallest balanced truncation of K (:func:`~.reduction.reduce_controller`) whose
    closed loop is stable, meets gamma exactly (AB13DD), adds at most TRUNCATION_H2_TOL to
    the H2 norm of ``ref`` (Lyapunov) and keeps every pole in ``region`` (a truncation moves
    the poles: the nominal-plus-basis placement no longer holds), by bisection over the
    order; K itself when none does.

    A truncation is also refused when its closed-loop H2 norm is not known to the accuracy
    the test needs: the two Gramians disagree by more than H2_GRAMIAN_GAP, or the value lies
    below ``h2_floor`` (the unconstrained H2 optimum: no stabilizing controller is below it).
    Seen on the MIM design plant: a truncation whose nearly defective loop (eigenvector
    condition 7e18) gave H2 6.72142 by one Gramian and 6.72383 by the other, below the optimum
    6.72335 -- it would have passed on the first.

    The Q-augmented controller carries the observer (n states) and Q (N x min(nu, ny)
    states); much of it is balanced-truncatable at no measurable cost (ARIS at gamma 0.26:
    150 -> 70 states, H2 +3.7e-6, the exact bound still met).
    """
    from .reduction import hankel_split, reduce_controller, smallest_passing

    Ak, Bk, Ck, Dk = K
    n = Ak.shape[0]
    if n == 0:
        return K, {"orders_searched": []}
    k = control.ss(Ak, Bk, Ck, Dk)
    limit = ref["h2_norm"] * (1 + TRUNCATION_H2_TOL)

    def trial(order):
        red = reduce_controller(k, order, measure=False)
        c = red.controller
        Kr = tuple(np.atleast_2d(np.asarray(m, dtype=float)) for m in (c.A, c.B, c.C, c.D))
        if Kr[0].size == 0:
            Kr = (np.zeros((0, 0)), np.zeros((0, Bk.shape[1])), np.zeros((Ck.shape[0], 0)), Dk)
        nr = channel_norms(plant, Kr, mixed=True, hinf=False)
        ok = (nr["closed_loop_stable"] and h2_floor * (1 - 1e-9) <= nr["h2_norm"] <= limit
              and _h2_known(plant, Kr) and not loop_violations(plant, Kr, region)
              and channel_hinf(plant, Kr, mixed=True) <= gamma)   # the costly test last
        return red.order, bool(ok), Kr

    try:
        _, unstable = hankel_split(k)
        searched: list = []
        best = smallest_passing(trial, max(unstable, 1), n, K, searched)
    except (ValueError, np.linalg.LinAlgError, ArithmeticError):
        return K, {"orders_searched": [], "truncation": "failed"}
    return best, {"orders_searched": searched}


def _h2_known(plant: PartitionedPlant, K: tuple) -> bool:
    """The closed-loop H2 norm of the H2 channel agrees between its two Gramians."""
    A, B, C, D = close_loop_abcd(plant, K)
    wi, zi = plant.channel("h2")
    return h2_gramian_gap(A, B[:, wi], C[zi], D[np.ix_(zi, wi)]) <= H2_GRAMIAN_GAP


@dataclass
class YoulaSolution:
    """The verified design of the Youla program before reduction: ``best`` is (theta, K, h2,
    hinf, grid size, rounds, order) in the normal form of ``data``; ``pole`` the Laguerre
    pole; ``g_opt`` the H-infinity optimum of the channel (None if unknown)."""

    data: YoulaData
    best: tuple
    history: list
    pole: float
    gamma: float
    g_opt: float | None

    @property
    def theta(self) -> np.ndarray:
        return self.best[0]

    @property
    def order(self) -> int:
        return int(self.best[-1])


def _check_options(order, pole, tol_gain, time_budget, max_rounds) -> None:
    """Refuse options outside their range before any work (``order=-1`` ended in numpy's
    'negative dimensions are not allowed', a NaN budget was never reached): the ranges of
    :mod:`.options`, which :func:`aris_ctl.synthesis.synthesize` checks for every method.

    Raises
    ------
    ConfigError
        Naming the option, the value and the range.
    """
    check_option_values({"order": order, "max_rounds": max_rounds, "pole": pole,
                         "tol_gain": tol_gain, "time_budget": time_budget})


def youla_solution(plant: PartitionedPlant, gamma: float | None = None, order: int | None = None,
                   pole: float | None = None, tol_gain: float = 1e-3, max_vars: int = 800,
                   time_budget: float | None = None, max_rounds: int | None = None,
                   lmi_fallback: bool = True, data: YoulaData | None = None) -> YoulaSolution:
    """The program of :func:`youlasyn` up to its verified design (no reduction, no result):
    the start of methods that go on from the mixed design's Q (:mod:`.mu_youla`). The
    parameters and exceptions are those of :func:`youlasyn`."""
    from .hinf import hinf_gamma

    _check_options(order, pole, tol_gain, time_budget, max_rounds)
    t0 = time.perf_counter()
    data = youla_data(plant) if data is None else data
    data.deadline, data.exhausted = np.inf, False
    data.rounds_left = np.inf if max_rounds is None else max_rounds
    data.lmi_fallback = lmi_fallback
    region = plant.meta.get("pole_region") or {}
    check_region(_nominal_poles(data), region, "youla (nominal H2 loop)")
    if time_budget is not None:
        data.deadline = t0 + time_budget
    q = data.plant
    gamma = gamma if gamma is not None else plant.meta.get("gamma")
    try:
        g_opt, unknown = hinf_gamma(q.subplant(*q.channel("hinf"))), ""
    except (SynthesisError, AssumptionError) as exc:
        g_opt, unknown = None, str(exc)
    if gamma is None:
        if g_opt is None:
            raise SynthesisError("youla: no gamma given and the H-infinity optimum is unknown")
        gamma = 1.1 * g_opt
    if g_opt is not None and gamma < g_opt * (1 - 1e-4):
        raise Infeasible(f"youla: gamma = {gamma:.6g} is infeasible; the smallest feasible "
                         f"gamma is {g_opt:.6g}", smallest_feasible_gamma=g_opt)
    try:
        best, history, a = _best_design(data, gamma, order, pole, tol_gain, max_vars,
                                        region.get("max_natural_frequency"))
    except SynthesisError as exc:
        if g_opt is not None or isinstance(exc, Infeasible):
            raise
        # without the channel's optimum an infeasible gamma and a hard one look the same
        raise SynthesisError(f"{exc}; no verified design at gamma = {gamma:.6g}, and the "
                             "H-infinity channel's optimum is not known for this plant "
                             f"({unknown}), so gamma may be below it: try a larger gamma") \
            from None
    return YoulaSolution(data, best, history, a, float(gamma), g_opt)


# --------------------------------------------------------------------------- entry point
ORDERS = (2, 4, 6, 8, 10, 12, 16, 20, 24, 32)
MATRIX_ORDERS = (4, 8, 12, 16)   # matrix channels: every order is a cutting-plane series


def youlasyn(plant: PartitionedPlant, gamma: float | None = None, order: int | None = None,
             pole: float | None = None, tol_gain: float = 1e-3, max_vars: int = 800,
             time_budget: float | None = None, max_rounds: int | None = None,
             lmi_fallback: bool = True, truncate: bool = True, allow_unstable: bool = False,
             data: YoulaData | None = None, **_ignored):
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
        kept; :class:`SynthesisError` if there is none). The result then depends on the
        machine's speed; ``max_rounds`` does not.
    max_rounds : int, optional
        Cutting-plane rounds the whole search may spend (a budget of work: the same result
        on every machine); the best verified design is kept when it runs out.
    lmi_fallback : bool
        Let a stalled cutting-plane series (strongly active bounds) go on to the exact
        per-frequency LMIs, which can take minutes per order; without it that basis counts
        as out of budget.
    truncate : bool
        Balanced-truncate the controller as far as verified (:func:`truncated_controller`);
        a trade-off curve, which reports what the basis achieves, turns it off.
    data : YoulaData, optional
        ``youla_data(plant)`` of an earlier call on the same plant (a gamma sweep): its
        cutting planes, valid for every gamma, are reused.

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
    t0 = time.perf_counter()
    sol = youla_solution(plant, gamma, order, pole, tol_gain, max_vars, time_budget,
                         max_rounds, lmi_fallback, data)
    data, gamma, g_opt, history, a = sol.data, sol.gamma, sol.g_opt, sol.history, sol.pole
    region = plant.meta.get("pole_region") or {}
    q = data.plant
    theta, K, h2, hinf, npts, rounds, N = sol.best
    # the H2 norms the reductions are held to (their H-infinity norms: the verification's)
    ref = channel_norms(q, K, mixed=True, hinf=False)
    K, how = minimal_controller(q, K, ref, gamma)
    # truncated and verified on the plant as given (its norms are the ones reported)
    K = data.normalization.controller(K)
    n_min, before = K[0].shape[0], channel_norms(plant, K, mixed=True, hinf=False)
    K, searched = (truncated_controller(plant, K, before, gamma, region, data.h2_opt)
                   if truncate else (K, {"orders_searched": []}))
    searched["h2_before_truncation"] = before["h2_norm"]
    if K[0].shape[0] < n_min:
        how += f"; balanced truncation {n_min} -> {K[0].shape[0]} states (verified)"
    info = {"solver": "youla", "basis_order": int(N), "laguerre_pole": float(a),
            "h2_optimum": data.h2_opt, "gamma_opt_hinf_channel": g_opt,
            "order_history": history, "grid_points": int(npts),
            "verification_rounds": int(rounds), "reduction": how, **searched,
            "inner_residual": data.inner_residual,
            "h2_cost_mismatch": abs(np.sqrt(data.h2_opt ** 2 + theta @ theta) - h2) / h2,
            "source": "youla"}
    res = make_result(plant, K, "mixed", gamma, t0,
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
                         f"(order, H2 tried: {[h for (_, h), _ in results]})")
    r, h, a = min(found, key=lambda t: t[0][2])
    return r, h, a


__all__ = ["youlasyn", "check_region", "region_violations", "minimal_controller"]
