"""Gamma-optimal H-infinity synthesis by our own gamma iteration.

Each gamma test is cheap: two Hamiltonian stable subspaces (ordered real Schur forms of
2n x 2n matrices), two symmetric eigenvalue tests and one spectral radius; no controller is
built until the end. The general conditions of Glover and Doyle (1988) are used, so D11 != 0
is allowed: with D1. = [D11 D12], D.1 = [D11; D21], R = D1.'D1. - diag(g^2 I, 0) and
Rt = D.1 D.1' - diag(g^2 I, 0), a controller with ||Tzw||_inf < g exists iff

1. g > max(||(I - D12 D12') D11||, ||D11 (I - D21' D21)||) (Parrott),
2. the X Hamiltonian (A, B = [B1 B2], Q = C1'C1, S = C1'D1., R) is in dom(Ric), X >= 0,
3. the dual Y Hamiltonian is in dom(Ric), Y >= 0,
4. rho(X Y) < g^2,

on the normal form (D22 = 0, D12'D12 = I, D21 D21' = I). The search keeps a bracket (an
infeasible lower level, a feasible upper one) and shrinks it by a safeguarded secant on the
coupling measure 1 - g^2 / rho(XY), smooth and increasing as g falls (:func:`narrow_bracket`).
X and Y grow as g falls, which gives lower bounds without a test: sqrt(rho(X2 Y2)) of the
H2 Riccati solutions (:func:`_h2_lower`), where the search starts, and sqrt(rho(XY)) of every
feasible test (``_GammaTest.lower``). Measured: a median of 5 tests to 1e-4 over 300 random
plants of the whole input class (random n = 6 / 12 / 24 / 48: 6 / 6 / 5 / 5; COMPleib AC4,
AC8, HE5, NN13, NN14: 13, 9, 10, 14, 8), where plain bisection needs 20-24. The central
controller is built once, at the smallest feasible gamma found (own formulas in E's
singular-vector coordinates when D11 = 0; SLICOT SB10FD for D11 != 0), and verified by the
exact norm of its loop (:func:`build_verified`).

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
from ..core.lti import hinf_norm
from ..design.plant import PartitionedPlant
from .h2 import check_h2_assumptions, check_h2_pbh, h2_riccati
from .normalize import Normalization
from .result import close_loop_abcd, make_result
from .riccati import hamiltonian, ric


class _GammaTest:
    """Precomputed blocks of the gamma test on a normal-form plant."""

    def __init__(self, p: PartitionedPlant):
        self.p = p
        nw, nz = len(p.w), len(p.z)
        self.nw, self.nz = nw, nz
        self.D1 = np.hstack([p.D11, p.D12])
        self.Dd = np.vstack([p.D11, p.D21])
        self.B = p.B
        self.C = p.C
        self.Q = p.C1.T @ p.C1
        self.S = p.C1.T @ self.D1
        self.Qd = p.B1 @ p.B1.T
        self.Sd = p.B1 @ self.Dd.T
        self.RX0 = self.D1.T @ self.D1
        self.RY0 = self.Dd @ self.Dd.T
        if np.any(p.D11):
            a = (np.eye(nz) - p.D12 @ p.D12.T) @ p.D11
            b = p.D11 @ (np.eye(nw) - p.D21.T @ p.D21)
            self.parrott, self.affine = max(_snorm(a), _snorm(b)), None
        else:
            self.parrott, self.affine = 0.0, _affine_hamiltonians(p, self)
        self.count = 0
        self.history: list[tuple[float, bool]] = []  # (gamma, feasible) per test
        self.last: tuple | None = None                # (gamma, X, Y) of the last feasible test
        self.coupling: float | None = None  # log(rho(XY) / g^2) of the last test, if X, Y >= 0
        self.lower = 0.0   # a level every gamma at or below which is infeasible (see riccatis)

    def riccatis(self, g: float):
        """(X, Y) at gamma ``g`` or None when a condition fails.

        The solution of the last feasible test is kept (``last``): the central controller at
        the end of the search is built from it without solving the Riccati equations again.

        A feasible test also proves a lower bound (``lower``): X and Y grow as gamma falls
        (Zhou et al. 1996, ch. 16: X(gamma) is the cost matrix of the full-information game,
        nonincreasing in gamma), so rho(X Y) only grows too, and every level g' with
        g'^2 <= rho(X(g) Y(g)) fails the coupling condition or an earlier one. The bound,
        sqrt(rho) less a 1e-6 margin for the rounding of rho, is kept as ``lower``.
        """
        if self.last is not None and self.last[0] == g:
            return self.last[1:]
        self.count += 1
        self.coupling = None
        if g <= self.parrott * (1 + 1e-12):
            return None
        try:
            HX, HY = self.hamiltonians(g)
            X = ric(HX)
            X_root = _psd_root(X)
            if X_root is None:
                return None
            Y = ric(HY)
            if not _psd(Y):
                return None
        except (SynthesisError, np.linalg.LinAlgError, ValueError, ZeroDivisionError):
            return None   # ValueError: a Hamiltonian with non-finite entries (g near 0 or inf)
        rho = _spectral_radius(X_root, Y)
        self.coupling = float(np.log(max(rho, 1e-300) / (g * g)))
        if rho >= g * g * (1 - 1e-12):
            return None
        self.last = (g, X, Y)
        self.lower = max(self.lower, float(np.sqrt(rho)) * (1 - 1e-6))
        return X, Y

    def hamiltonians(self, g: float) -> tuple[np.ndarray, np.ndarray]:
        """The X and Y Hamiltonians at level ``g``."""
        if self.affine is not None:
            HX2, WX, HY2, WY = self.affine
            scale = 1.0 / g / g   # inf below ~1e-154 (the test then fails), never an exception
            return HX2 + WX * scale, HY2 + WY * scale
        p = self.p
        RX = self.RX0.copy()
        RX[: self.nw, : self.nw] -= g * g * np.eye(self.nw)
        RY = self.RY0.copy()
        RY[: self.nz, : self.nz] -= g * g * np.eye(self.nz)
        return (hamiltonian(p.A, self.B, self.Q, RX, self.S),
                hamiltonian(p.A.T, self.C.T, self.Qd, RY, self.Sd))

    def __call__(self, g: float) -> bool:
        feasible = self.riccatis(g) is not None
        self.history.append((float(g), feasible))
        return feasible


def _affine_hamiltonians(p: PartitionedPlant, test: _GammaTest) -> tuple[np.ndarray, ...]:
    """(HX2, WX, HY2, WY) with the Hamiltonians H(g) = H2 + W / g^2 of a plant with D11 = 0.

    There R = D1.'D1. - diag(g^2 I, 0) = blockdiag(-g^2 I, D12'D12) and S = [0, C1'D12], so
    B R^-1 B' = B2 (D12'D12)^-1 B2' - B1 B1' / g^2 and the w terms leave the other blocks:
    H(g) is the H2 Hamiltonian of (A, B2, C1, D12) plus [[0, B1 B1'], [0, 0]] / g^2 (the dual
    one with C1'C1). One scaled addition per test instead of two solves and six products.
    """
    nw, nz, n = test.nw, test.nz, p.n
    HX2 = hamiltonian(p.A, p.B2, test.Q, test.RX0[nw:, nw:], test.S[:, nw:])
    HY2 = hamiltonian(p.A.T, p.C2.T, test.Qd, test.RY0[nz:, nz:], test.Sd[:, nz:])
    WX, WY = np.zeros_like(HX2), np.zeros_like(HY2)
    WX[:n, n:], WY[:n, n:] = test.Qd, test.Q     # B1 B1', C1'C1
    return HX2, WX, HY2, WY


def _snorm(m: np.ndarray) -> float:
    return float(np.linalg.norm(m, 2)) if m.size else 0.0


def _psd_values(ev: np.ndarray) -> bool:
    """Eigenvalues of a symmetric matrix that is positive semidefinite to roundoff."""
    return bool(ev.min() >= -1e-9 * max(1.0, float(np.abs(ev).max())))


def _psd(X: np.ndarray) -> bool:
    return True if not X.size else _psd_values(np.linalg.eigvalsh(X))


def _psd_root(X: np.ndarray) -> np.ndarray | None:
    """A symmetric square root of ``X`` (clipped at 0) if ``X`` is positive semidefinite (the
    tolerance of :func:`_psd`), else None."""
    if not X.size:
        return X
    ev, V = np.linalg.eigh(X)
    if not _psd_values(ev):
        return None
    return (V * np.sqrt(np.clip(ev, 0.0, None))) @ V.T


def _spectral_radius(X_root: np.ndarray, Y: np.ndarray) -> float:
    """rho(X Y) for X = X_root^2 >= 0 and Y >= 0: the largest eigenvalue of the symmetric
    X_root Y X_root (similar to X Y), by a symmetric eigensolver (3-4x cheaper than the
    general one, and real by construction)."""
    if not Y.size:
        return 0.0
    return float(np.linalg.eigvalsh(X_root @ Y @ X_root)[-1])


def gamma_bounds(test: _GammaTest, lower: float | None) -> tuple[float, float]:
    """A feasible upper bound and an infeasible lower bound of the optimal gamma.

    ``lower`` is a level known infeasible (:func:`_h2_lower`), or None. The first level
    tested lies just above the best lower bound known (that, Parrott's, and the coupling
    bound of each feasible test, ``_GammaTest.lower``); each infeasible test moves up by
    FIRST_STEPS, then by 4. Neither the lower bounds nor the levels below them are tested.
    """
    test.lower = max(test.lower, lower or 0.0)
    base = max(test.parrott, test.lower)
    hi = base * FIRST_STEPS[0] if base > 0 else 1.0
    for k in range(200):
        if test(hi):
            break
        hi *= FIRST_STEPS[k + 1] if k + 1 < len(FIRST_STEPS) else 4.0
    else:
        raise Infeasible("hinf: no stabilizing controller found for any gamma up to "
                         f"{hi:.3g}")
    below = [g for g, feasible in test.history if not feasible and g < hi]
    lo = max([test.parrott, test.lower] + below)
    floor = hi * ZERO_LEVEL
    while lo < hi * 1e-2:   # no bound below hi / 100 (e.g. X Y = 0): test levels down
        if hi * 1e-2 < floor:
            return 0.0, hi   # feasible down to the floor: the optimum is 0 to that precision
        if not test(hi * 1e-2):
            lo = hi * 1e-2
            break
        hi *= 1e-2
        lo = max(lo, test.lower)
    return lo, hi


# feasible levels at or below this fraction of the first feasible one make the optimum 0
# (e.g. a disturbance no output sees): the search stops there instead of chasing 0
ZERO_LEVEL = 1e-12


# the first level tested is the lower bound x FIRST_STEPS[0]; the next ones each x the next
FIRST_STEPS = (1.05, 2.0)


def _measure(coupling: float) -> float:
    """The secant's measure of a test, 1 - g^2 / rho(X Y) = 1 - exp(-c): the sign of the
    coupling measure c, but bounded where X, Y blow up near the level at which they cease
    to exist (c -> inf, while g^2 / rho -> 0 about linearly). Over 300 random plants of the
    whole input class the search takes a median of 5 tests with either; on COMPleib AC4,
    whose X blows up at the optimum, 13 with this measure and 20 with c."""
    return -float(np.expm1(-coupling))


def narrow_bracket(test: _GammaTest, lo: float, hi: float, tol: float) -> tuple[float, float]:
    """Shrink the bracket (lo infeasible, hi feasible) until hi / lo <= 1 + tol.

    The gamma test is a step function, but behind it the coupling measure
    m(g) = 1 - g^2 / rho(X Y) (:func:`_measure`) is smooth and decreasing in g where
    X, Y >= 0 exist (X, Y grow as g falls), and the optimum is its zero when the coupling
    condition binds (the generic case). So the next level is the secant zero of m in log g
    through the two latest measured levels (Brent-style safeguards: inside the bracket, away
    from its ends, a bisection step whenever the bracket did not halve over the last two
    tests or no measure is known),
    placed just beyond the estimate so that the estimate's two sides are tested in turn. Every
    level still goes through the full test: hi stays feasible, lo infeasible.

    At most 200 steps (a ratio of 2**(2**-200) is below float resolution): a tolerance at
    or below the float resolution would otherwise never stop.
    """
    tol = max(tol, 1e-15)
    if lo <= 0:   # gamma_bounds found the optimum 0 (to its floor): nothing to narrow
        return lo, hi
    points: list[tuple[float, float]] = []   # (log g, coupling) of the measured tests
    width_before = [np.inf, np.inf]
    for _ in range(200):
        width = np.log(hi) - np.log(lo) if lo > 0 else np.inf
        if not hi > lo * (1.0 + tol):
            break
        mid = _secant_level(points, lo, hi, tol, lo == test.lower) \
            if width < 0.5 * width_before[0] else None
        if mid is None:
            mid = np.sqrt(lo * hi) if lo > 0 else 0.5 * hi
        width_before = [width_before[1], width]
        feasible = test(mid)
        if test.coupling is not None:
            points.append((float(np.log(mid)), _measure(test.coupling)))
        hi, lo = (mid, max(lo, test.lower)) if feasible else (hi, mid)
    return lo, hi


def _secant_level(points, lo: float, hi: float, tol: float,
                  bound: bool = False) -> float | None:
    """The secant zero of the coupling measure through the two latest points, nudged by a
    third of the tolerance towards the unexplored side; None if it is not usable.

    ``bound``: ``lo`` is a feasible test's coupling bound, not a tested level. A zero at or
    below it means that rho(XY) barely grows as gamma falls there (the bound is then nearly
    the optimum), so the level just above it, lo (1 + tol)^(1/2), is tested: feasible, it
    closes the bracket. Over 300 random plants that halves the tests on those that spent up
    to 12 approaching the optimum from above by bisection (median 5 either way).
    """
    if len(points) < 2 or lo <= 0:
        return None
    (x0, c0), (x1, c1) = points[-2], points[-1]
    if c1 == c0 or x1 == x0:
        return None
    root = x1 - c1 * (x1 - x0) / (c1 - c0)
    if bound and root <= np.log(lo) + 0.5 * np.log1p(tol):
        return float(lo * np.sqrt(1.0 + tol))
    nudge = np.log1p(tol) / 3.0
    root += nudge if c1 > 0 else -nudge   # the last test infeasible: aim just above the zero
    margin = 0.05 * (np.log(hi) - np.log(lo))
    margin = min(margin, 0.5 * nudge) if margin > nudge else 0.25 * margin
    if not np.log(lo) + margin < root < np.log(hi) - margin:
        return None
    return float(np.exp(root))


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
    U, sv, Vt = np.linalg.svd(E)
    if n and sv[-1] <= 1e-14 * sv[0]:
        raise np.linalg.LinAlgError("I - Y X / gamma^2 is singular")
    Ak = (U.T @ M @ Vt.T) / sv[:, None]
    Bk = -(U.T @ L) / sv[:, None]
    return Ak, Bk, F @ Vt.T, np.zeros((len(p.u), len(p.y)))


def _slicot_controller(p: PartitionedPlant, g: float) -> tuple[np.ndarray, ...]:
    from slycot import sb10fd

    n, nw, nu, nz, ny = p.n, len(p.w), len(p.u), len(p.z), len(p.y)
    Ak, Bk, Ck, Dk, _ = sb10fd(n, nw + nu, nz + ny, nu, ny, g, p.A, p.B, p.C, p.D)
    return Ak, Bk, Ck, Dk


def _build(p: PartitionedPlant, g: float, test: _GammaTest):
    sol = test.riccatis(g)
    if sol is None:
        return None
    try:
        if np.abs(p.D11).max(initial=0.0) > 1e-14:
            return _slicot_controller(p, g)
        return central_controller(p, g, *sol)
    except (ArithmeticError, ValueError, np.linalg.LinAlgError):
        return None   # SB10FD's own Riccati test fails, or E is singular, this close to the
                      # optimum: the caller steps gamma up


def _achieved(p, K) -> float:
    return hinf_norm(*close_loop_abcd(p, K))


# gamma = (the search's feasible level) x (1 + step tol), tried in order: at the level itself
# the central controller is nearly singular (I - Y X / gamma^2); each step trades optimality
# for conditioning
BUILD_LADDER = (0, 1, 10, 100, 1000)


def build_verified(plant: PartitionedPlant, normalization: Normalization, test: _GammaTest,
                   hi: float, tol: float):
    """The central controller with the smallest verified closed-loop H-infinity level.

    Builds at ``hi * f`` for f in 1, 1 + tol, 1 + 10 tol, ... and keeps the stable loop with
    the smallest ``max(gamma, achieved)``; stops at the first loop that meets its gamma within
    ``tol``, or when the next gamma cannot beat the best level found. ``achieved`` is the
    exact norm (AB13DD) of the loop of the *original* plant and controller, reused as the
    result's H-infinity norm.

    Returns
    -------
    tuple or None
        (controller of the original plant, level, achieved norm) or None if no factor gave
        a stable loop.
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
        achieved = _achieved(plant, K)
        if np.isfinite(achieved) and (best is None or max(g, achieved) < best[1]):
            best = (K, max(g, achieved), achieved)
        if achieved <= g * (1 + tol):
            break
    return best


def _gamma_problem(plant: PartitionedPlant,
                   pbh: bool = True) -> tuple[Normalization, _GammaTest]:
    """Normal form of ``plant`` (D11 kept) and its gamma test; ``pbh=False`` leaves the
    stabilizability and detectability tests to the caller (:func:`check_h2_pbh`)."""
    normalization = check_h2_assumptions(plant.with_blocks(D11=0 * plant.D11), what="hinf",
                                         pbh=pbh)
    normalization.plant = normalization.plant.with_blocks(D11=plant.D11)
    return normalization, _GammaTest(normalization.plant)


def _h2_lower(p: PartitionedPlant) -> float:
    """A level at or below which every gamma is infeasible: sqrt(rho(X2 Y2)) of the H2
    Riccati solutions of the normal form ``p`` (less a 1e-6 margin for rounding).

    The H-infinity Riccati solutions decrease with gamma towards the H2 ones as gamma grows
    (the w terms of the Hamiltonians vanish; Zhou et al. 1996, ch. 16-17), so
    rho(X(g) Y(g)) >= rho(X2 Y2) at every level where they exist, and the coupling condition
    rho < g^2 fails wherever g^2 <= rho(X2 Y2). Measured: 0.47-0.75 x the optimum on
    COMPleib AC8, HE5, NN13, NN14 (0.003 on AC4, where Parrott's bound is the better one),
    0.64-1.0 on the random plants of 6-48 states, equal to it to 3 digits on half of 20
    random plants of the whole input class (0.19 the least).

    Raises
    ------
    AssumptionError
        The H2 Riccati equations fail (a jw-axis zero of P12 or P21).
    """
    sol = h2_riccati(p, what="hinf")
    X_root = _psd_root(sol["X"])
    if X_root is None or not _psd(sol["Y"]):
        return 0.0
    return float(np.sqrt(max(_spectral_radius(X_root, sol["Y"]), 0.0))) * (1 - 1e-6)


def optimal_gamma(test: _GammaTest, lower: float | None, tol: float) -> tuple[float, float]:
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


def _hinf_design(plant: PartitionedPlant, normalization: Normalization, test: _GammaTest,
                 tol: float, gamma: float | None, allow_unstable: bool, t0: float):
    """The gamma search (or the given gamma's test), the verified build, the result."""
    if gamma is not None and test(gamma):
        lo, hi = None, gamma   # a feasible given gamma needs no search (only the build)
    else:
        lo, hi = optimal_gamma(test, _h2_lower(normalization.plant), tol)
        if gamma is not None:   # infeasible: the search names the smallest feasible gamma
            if gamma < hi / (1 + tol):
                raise Infeasible(f"hinf: gamma = {gamma:.6g} is infeasible; the smallest "
                                 f"feasible gamma is about {hi:.6g}", smallest_feasible_gamma=hi)
            hi = max(gamma, hi)  # within the tolerance of the optimum: build there
    built = build_verified(plant, normalization, test, hi, tol)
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
    K, g, achieved = built
    return make_result(plant, K, "hinf", g, t0, info=info, hinf=achieved)


def hinf_gamma(plant: PartitionedPlant, tol: float = 1e-4) -> float:
    """Only the optimal gamma (no controller), e.g. for the smallest feasible mixed bound."""
    normalization, test = _gamma_problem(plant)
    try:
        lower = _h2_lower(normalization.plant)
    except SynthesisError:
        lower = None
    return optimal_gamma(test, lower, tol)[1]
