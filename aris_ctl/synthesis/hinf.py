"""Gamma-optimal H-infinity synthesis by our own gamma iteration.

No controller is built until the gamma search ends. The general conditions of Glover and
Doyle (1988) are used, so D11 != 0 is allowed: with D1. = [D11 D12], D.1 = [D11; D21],
R = D1.'D1. - diag(g^2 I, 0) and Rt = D.1 D.1' - diag(g^2 I, 0), a controller with
||Tzw||_inf < g exists iff

1. g > max(||(I - D12 D12') D11||, ||D11 (I - D21' D21)||) (Parrott),
2. the X Hamiltonian (A, B = [B1 B2], Q = C1'C1, S = C1'D1., R) is in dom(Ric), X >= 0,
3. the dual Y Hamiltonian is in dom(Ric), Y >= 0,
4. rho(X Y) < g^2,

on the normal form (D22 = 0, D12'D12 = I, D21 D21' = I): the gamma test and the search over it
are :mod:`.gamma_search` (a median of 5 tests to 1e-4 over 300 random plants). The central
controller is built once, at the smallest feasible gamma found (own formulas in E's
singular-vector coordinates when D11 = 0; SLICOT SB10FD for D11 != 0; Parrott's
completion for a plant without states), and verified by the exact norm of its loop
(:func:`build_verified`).

References
----------
.. [1] J. C. Doyle, K. Glover, P. P. Khargonekar, B. A. Francis, "State-space solutions to
   standard H2 and H-infinity control problems", IEEE TAC 34(8), 831-847, 1989.
.. [2] K. Glover, J. C. Doyle, "State-space formulae for all stabilizing controllers that
   satisfy an H-infinity norm bound and relations to risk sensitivity", Systems & Control
   Letters 11, 167-172, 1988.
.. [3] K. Zhou, J. C. Doyle, K. Glover, "Robust and Optimal Control", Prentice Hall 1996,
   ch. 16-17.
"""

from __future__ import annotations

import time

import numpy as np

from ..core.errors import Infeasible, SynthesisError, UnstableDesign
from ..core.lapack import svd
from ..design.plant import PartitionedPlant
from .gamma_search import (
    GammaTest,
    gamma_bounds,
    is_psd,
    narrow_bracket,
    psd_root,
    spectral_radius,
)
from .h2 import check_h2_assumptions, check_h2_pbh, h2_riccati
from .normalize import Normalization
from .result import channel_norms, make_result
from .riccati import ric


def central_controller(p: PartitionedPlant, g: float, X, Y) -> tuple[np.ndarray, ...]:
    """Central controller of a normal-form plant with D11 = 0 (Zhou et al. 1996, ch. 17).

    Built from its descriptor form E xk' = M xk - L y, u = F xk with E = I - Y X / g^2 (the
    textbook Ak = E^-1 M), in the singular-vector coordinates of E = U S V': xk = V xi,
    xi' = S^-1 U' (M V xi - L y). Near the optimum E is nearly singular; forming E^-1 first
    loses its small singular values' digits in every entry, the diagonal S^-1 keeps them (on
    random plants of 48 / 96 states at 1.00002 x the optimal gamma, the achieved norm exceeds
    gamma by 1.5e-4 / 3.5e-2 the textbook way, by 6e-8 / 1.1e-4 this way).
    """
    n = p.n
    F = -(p.B2.T @ X + p.D12.T @ p.C1)
    L = -(Y @ p.C2.T + p.B1 @ p.D21.T)
    g2 = 1.0 / (g * g)
    E = np.eye(n) - g2 * Y @ X
    M = E @ (p.A + g2 * p.B1 @ p.B1.T @ X + p.B2 @ F) + L @ (p.C2 + g2 * p.D21 @ p.B1.T @ X)
    U, sv, Vt = svd(E)
    if n and sv[-1] <= 1e-14 * sv[0]:
        raise np.linalg.LinAlgError("I - Y X / gamma^2 is singular")
    Ak = (U.T @ M @ Vt.T) / sv[:, None]
    Bk = -(U.T @ L) / sv[:, None]
    return Ak, Bk, F @ Vt.T, np.zeros((len(p.u), len(p.y)))


def static_controller(p: PartitionedPlant, g: float) -> tuple[np.ndarray, ...]:
    """The central static gain of a normal-form plant without states (Parrott's completion).

    In orthonormal completions U = [U_perp, D12] of D12's columns and V = [V_perp; D21] of
    D21's rows, U' (D11 + D12 Dk D21) V' = [[X11, X12], [X21, X22 + Dk]] with X = U' D11 V'.
    Its least norm over Dk is Parrott's bound max(||[X11 X12]||, ||[X11; X21]||), and for
    g above it the central completion X22 + Dk = -X21 X11' (g^2 I - X11 X11')^-1 X12 has
    norm <= g (Zhou, Doyle, Glover 1996, sec. 2.11, Theorem 2.23). SLICOT SB10FD, used for
    D11 != 0 otherwise, needs states.
    """
    nu, ny = len(p.u), len(p.y)
    U = np.hstack([_complement(p.D12), p.D12])              # nz x nz, orthogonal
    V = np.vstack([_complement(p.D21.T).T, p.D21])          # nw x nw, orthogonal
    X = U.T @ p.D11 @ V.T
    r, c = X.shape[0] - nu, X.shape[1] - ny
    X11, X12, X21, X22 = X[:r, :c], X[:r, c:], X[r:, :c], X[r:, c:]
    M = g * g * np.eye(r) - X11 @ X11.T
    Dk = -X22 - X21 @ X11.T @ np.linalg.solve(M, X12) if r else -X22
    return np.zeros((0, 0)), np.zeros((0, ny)), np.zeros((nu, 0)), Dk


def _complement(Q: np.ndarray) -> np.ndarray:
    """Orthonormal columns spanning the complement of the orthonormal columns of ``Q``."""
    u, _, _ = np.linalg.svd(Q, full_matrices=True)
    return u[:, Q.shape[1]:]


def _slicot_controller(p: PartitionedPlant, g: float) -> tuple[np.ndarray, ...]:
    from slycot import sb10fd

    n, nw, nu, nz, ny = p.n, len(p.w), len(p.u), len(p.z), len(p.y)
    Ak, Bk, Ck, Dk, _ = sb10fd(n, nw + nu, nz + ny, nu, ny, g, p.A, p.B, p.C, p.D)
    return Ak, Bk, Ck, Dk


def _build(p: PartitionedPlant, g: float, test: GammaTest):
    sol = test.riccatis(g)
    if sol is None:
        return None
    try:
        if p.n == 0:
            return static_controller(p, g)
        if np.abs(p.D11).max(initial=0.0) > 1e-14:
            return _slicot_controller(p, g)
        return central_controller(p, g, *sol)
    except (ArithmeticError, ValueError, np.linalg.LinAlgError):
        return None   # SB10FD's own Riccati test fails, or E is singular, this close to the
                      # optimum: the caller steps gamma up


# gamma = (the search's feasible level) x (1 + step tol), tried in order: at the level itself
# the central controller is nearly singular (I - Y X / gamma^2); each step trades optimality
# for conditioning
BUILD_LADDER = (0, 1, 10, 100, 1000)


def build_verified(plant: PartitionedPlant, normalization: Normalization, test: GammaTest,
                   hi: float, tol: float):
    """The central controller with the smallest verified closed-loop H-infinity level.

    Builds at ``hi * f`` for f in 1, 1 + tol, 1 + 10 tol, ... and keeps the stable loop with
    the smallest ``max(gamma, achieved)``; stops at the first loop that meets its gamma within
    ``tol``, or when the next gamma cannot beat the best level found. ``achieved`` is the
    exact norm (AB13DD) of the loop of the *original* plant and controller; that loop's
    stability, poles and H2 norm come from the same closure (:func:`channel_norms`), and all
    of them are the result's.

    Returns
    -------
    tuple or None
        (controller of the original plant, level, its channel_norms) or None if no factor
        gave a stable loop.
    """
    best = None
    for step in BUILD_LADDER:
        g = hi * (1.0 + step * tol)
        if best is not None and g >= best[1]:
            break
        K = _build(normalization.plant, g, test)
        if K is None:
            continue
        K = normalization.controller(K)
        norms = channel_norms(plant, K)
        achieved = norms["hinf_norm"]
        if np.isfinite(achieved) and (best is None or max(g, achieved) < best[1]):
            best = (K, max(g, achieved), norms)
        if achieved <= g * (1 + tol):
            break
    return best


def _gamma_problem(plant: PartitionedPlant,
                   pbh: bool = True) -> tuple[Normalization, GammaTest]:
    """Normal form of ``plant`` (D11 kept) and its gamma test; ``pbh=False`` leaves the
    stabilizability and detectability tests to the caller (:func:`check_h2_pbh`)."""
    normalization = check_h2_assumptions(plant.with_blocks(D11=0 * plant.D11), what="hinf",
                                         pbh=pbh)
    normalization.plant = normalization.plant.with_blocks(D11=plant.D11)
    return normalization, GammaTest(normalization.plant)


def _h2_lower(p: PartitionedPlant, test: GammaTest | None = None) -> float:
    """A level at or below which every gamma is infeasible: sqrt(rho(X2 Y2)) of the H2
    Riccati solutions of the normal form ``p`` (less a 1e-6 margin for rounding).

    The H-infinity Riccati solutions decrease with gamma towards the H2 ones as gamma grows
    (the w terms of the Hamiltonians vanish; Zhou et al. 1996, ch. 16-17), so
    rho(X(g) Y(g)) >= rho(X2 Y2) at every level where they exist, and the coupling condition
    rho < g^2 fails wherever g^2 <= rho(X2 Y2). Measured: 0.47-0.75 x the optimum on
    COMPleib AC8, HE5, NN13, NN14 (0.003 on AC4, where Parrott's bound is the better one),
    0.64-1.0 on the random plants of 6-48 states, equal to it to 3 digits on half of 20
    random plants of the whole input class (0.19 the least).

    ``test``: the plant's gamma test; when D11 = 0 its H2 Hamiltonians (``GammaTest.affine``,
    the limit of the tested ones as gamma grows) are solved instead of being built again.
    They use D12'D12 and D21 D21', I to rounding on the normal form, where
    :func:`~.h2.h2_riccati` uses I. Measured over 300 random plants of the whole input class:
    the two bounds agree to 1e-8 on most; on the badly conditioned ones (optimal gamma
    1e5-1e8) rho(X2 Y2) is that sensitive to rounding either way and they differ by up to
    1.2e-4, and the search's final gamma by up to 6e-5 (its tolerance is 1e-4).

    Raises
    ------
    AssumptionError
        The H2 Riccati equations fail (a jw-axis zero of P12 or P21).
    """
    X, Y = _h2_solutions(p, test)
    X_root = psd_root(X)
    if X_root is None or not is_psd(Y):
        return 0.0
    return float(np.sqrt(max(spectral_radius(X_root, Y), 0.0))) * (1 - 1e-6)


def _h2_solutions(p: PartitionedPlant, test: GammaTest | None) -> tuple[np.ndarray, ...]:
    """(X2, Y2) of the normal form ``p``, from ``test.affine`` when it has them."""
    if test is None or test.affine is None:
        sol = h2_riccati(p, what="hinf")
        return sol["X"], sol["Y"]
    HX2, _, HY2, _ = test.affine
    try:
        return ric(HX2), ric(HY2)
    except SynthesisError:
        # h2_riccati's own Hamiltonians (R = I exactly): their solutions, or its AssumptionError
        return tuple(h2_riccati(p, what="hinf")[k] for k in "XY")


def optimal_gamma(test: GammaTest, lower: float | None, tol: float) -> tuple[float, float]:
    """The gamma search shared by :func:`hinfsyn` and :func:`hinf_gamma`: bounds
    (:func:`gamma_bounds` from the infeasible level ``lower``), then :func:`narrow_bracket`
    to ``tol / 4``; (infeasible, feasible)."""
    return narrow_bracket(test, *gamma_bounds(test, lower), tol / 4)


def hinfsyn(plant: PartitionedPlant, tol: float = 1e-4, gamma: float | None = None,
            allow_unstable: bool = False, **_ignored):
    """Gamma-optimal (or, with ``gamma``, sub-optimal) H-infinity controller.

    Parameters
    ----------
    plant : PartitionedPlant
        General plant (D22 != 0, unnormalized D12/D21, D11 != 0 allowed).
    tol : float
        Relative tolerance of the gamma search (default 1e-4).
    gamma : float, optional
        Build the central controller at this gamma instead of iterating; raises
        :class:`Infeasible` if it is below the optimum (with the optimum found).
    allow_unstable : bool
        Return even an unstable closed loop.

    Returns
    -------
    SynthesisResult
        ``gamma`` is the bound the controller was built for; ``info`` holds ``gamma_lower``
        (an infeasible level), ``gamma_tests``, ``gamma_history`` (every gamma tested and
        whether it was feasible, in order) and the Parrott bound.

    Raises
    ------
    AssumptionError, Infeasible, UnstableDesign

    Notes
    -----
    As in :func:`~aris_ctl.synthesis.h2.h2syn`, the PBH tests of stabilizability and
    detectability run only when the design fails or its closed loop is unstable, and then
    first (the same AssumptionError as before): a stable loop proves both.
    """
    t0 = time.perf_counter()
    normalization, test = _gamma_problem(plant, pbh=False)
    try:
        result = _hinf_design(plant, normalization, test, tol, gamma, allow_unstable, t0)
    except Exception:
        check_h2_pbh(normalization.plant, "hinf")  # a failing standing assumption first
        raise
    if not result.closed_loop_stable:
        check_h2_pbh(normalization.plant, "hinf")
    return result


def _hinf_design(plant: PartitionedPlant, normalization: Normalization, test: GammaTest,
                 tol: float, gamma: float | None, allow_unstable: bool, t0: float):
    """The gamma search (or the given gamma's test), the verified build, the result."""
    if gamma is not None and test(gamma):
        lo, hi = None, gamma   # a feasible given gamma needs no search (only the build)
        built = build_verified(plant, normalization, test, hi, tol)
    else:
        lo, hi, built = _search_and_build(plant, normalization, test, tol)
        if gamma is not None:   # infeasible: the search names the smallest feasible gamma
            if gamma < hi / (1 + tol):
                raise Infeasible(f"hinf: gamma = {gamma:.6g} is infeasible; the smallest "
                                 f"feasible gamma is about {hi:.6g}", smallest_feasible_gamma=hi)
            if gamma > hi:   # within the tolerance of the optimum: build there
                hi, built = gamma, build_verified(plant, normalization, test, gamma, tol)
    info = {"gamma_lower": lo, "gamma_opt": hi if lo is not None else None,
            "gamma_tests": test.count, "parrott": test.parrott,
            "gamma_history": list(test.history)}
    if built is None:   # no stable loop: with allow_unstable, the controller at hi as it is
        K = _build(normalization.plant, hi, test) if allow_unstable else None
        if K is None:
            raise UnstableDesign(f"hinf: no stabilizing central controller near gamma = "
                                 f"{hi:.6g}")
        return make_result(plant, normalization.controller(K), "hinf", hi, t0,
                           allow_unstable=True, info=info)
    K, g, norms = built
    return make_result(plant, K, "hinf", g, t0, info=info, norms=norms)


# how far above a level whose central controller does not stabilize the search resumes, and
# how often: a false feasible test (a Riccati solution of the wrong branch that passes the
# semidefinite test to its absolute floor, e.g. Y = -3.8 g^2 I for g below ~1.6e-5) ends the
# search far below the optimum; x10 per round climbs out of any such range in a few rounds
RESTART_FACTOR, RESTARTS = 10.0, 24


def _search_and_build(plant: PartitionedPlant, normalization: Normalization,
                      test: GammaTest, tol: float):
    """(lo, hi, built): the gamma search, then the verified build at its end; when no loop
    built there is stable, the level was feasible only to the test's tolerance, so the
    search resumes above it (RESTART_FACTOR x hi), at most RESTARTS times.

    On a 17-state plant with square D12 (X = 0) and a P21 zero at +9.78 every level below
    ~1.6e-5 passed the test: the search ended at 2.4e-8 and raised UnstableDesign; it now
    climbs to the optimum 2.5935 in 3 restarts (SLICOT SB10FD's controller is stable at 2.6
    and not at 2.58).
    """
    lower = _h2_lower(normalization.plant, test)
    for _ in range(RESTARTS + 1):
        lo, hi = optimal_gamma(test, lower, tol)
        built = build_verified(plant, normalization, test, hi, tol)
        if built is not None:
            break
        lower = hi * RESTART_FACTOR
    return lo, hi, built


def hinf_gamma(plant: PartitionedPlant, tol: float = 1e-4) -> float:
    """Only the optimal gamma (no controller), e.g. for the smallest feasible mixed bound."""
    normalization, test = _gamma_problem(plant)
    try:
        lower = _h2_lower(normalization.plant, test)
    except SynthesisError:
        lower = None
    return optimal_gamma(test, lower, tol)[1]
