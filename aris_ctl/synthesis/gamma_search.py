"""The gamma test of the H-infinity problem and the search over it (gamma iteration).

A test at level g (:class:`GammaTest`) decides the conditions of Glover and Doyle (1988) on a
normal-form plant (:mod:`.hinf`): Parrott's bound, X and Y in dom(Ric) and >= 0,
rho(X Y) < g^2. Each test is two Hamiltonian stable subspaces (ordered real Schur forms of
2n x 2n matrices), two symmetric eigenvalue tests and one spectral radius; no controller is
built. The search keeps a bracket (an infeasible lower level, a feasible upper one) and
shrinks it by a safeguarded secant on the coupling measure 1 - g^2 / rho(XY), smooth and
increasing as g falls (:func:`narrow_bracket`). X and Y grow as g falls, which gives lower
bounds without a test: sqrt(rho(X2 Y2)) of the H2 Riccati solutions, where the search starts
(:func:`gamma_bounds`), and sqrt(rho(XY)) of every feasible test (``GammaTest.lower``).
Measured: a median of 5 tests to 1e-4 over 300 random plants of the whole input class
(random n = 6 / 12 / 24 / 48: 6 / 6 / 5 / 5; COMPleib AC4, AC8, HE5, NN13, NN14: 13, 9, 10,
14, 8), where plain bisection needs 20-24.

References
----------
.. [1] K. Glover, J. C. Doyle, "State-space formulae for all stabilizing controllers that
   satisfy an H-infinity norm bound and relations to risk sensitivity", Systems & Control
   Letters 11, 167-172, 1988.
.. [2] K. Zhou, J. C. Doyle, K. Glover, "Robust and Optimal Control", Prentice Hall 1996,
   ch. 16-17 (the monotonicity of X and Y in gamma).
"""

from __future__ import annotations

import math

import numpy as np

from ..core.errors import Infeasible, SynthesisError
from ..core.lapack import symmetric_eig
from ..design.plant import PartitionedPlant
from .riccati import hamiltonian, ric


class GammaTest:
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
            X_root = psd_root(X)
            if X_root is None:
                return None
            Y = ric(HY)
            if not is_psd(Y):
                return None
        except (SynthesisError, np.linalg.LinAlgError, ValueError, ZeroDivisionError):
            return None   # ValueError: a Hamiltonian with non-finite entries (g near 0 or inf)
        rho = spectral_radius(X_root, Y)
        # log(rho / g^2) as a difference: neither quotient overflows nor underflows
        self.coupling = math.log(max(rho, 1e-300)) - 2.0 * math.log(g)
        if rho >= g * g * (1 - 1e-12):
            return None
        self.last = (g, X, Y)
        self.lower = max(self.lower, math.sqrt(rho) * (1 - 1e-6))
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
        # a level near 0 or inf overflows the Hamiltonian (the test then fails): not a warning
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            feasible = self.riccatis(g) is not None
        self.history.append((float(g), feasible))
        return feasible


def _affine_hamiltonians(p: PartitionedPlant, test: GammaTest) -> tuple[np.ndarray, ...]:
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
    """Eigenvalues (ascending, as :func:`~aris_ctl.core.lapack.symmetric_eig` gives them) of a
    symmetric matrix that is positive semidefinite to roundoff: the least >= -1e-9 x
    max(1, the largest magnitude). NaN is never semidefinite."""
    least, most = float(ev[0]), float(ev[-1])
    return least >= -1e-9 * max(1.0, -least, most) and most == most


def is_psd(X: np.ndarray) -> bool:
    return True if not X.size else _psd_values(symmetric_eig(X))


def psd_root(X: np.ndarray) -> np.ndarray | None:
    """A symmetric square root of ``X`` (clipped at 0) if ``X`` is positive semidefinite (the
    tolerance of :func:`is_psd`), else None."""
    if not X.size:
        return X
    ev, V = symmetric_eig(X, vectors=True)
    if not _psd_values(ev):
        return None
    return (V * np.sqrt(np.maximum(ev, 0.0))) @ V.T


def spectral_radius(X_root: np.ndarray, Y: np.ndarray) -> float:
    """rho(X Y) for X = X_root^2 >= 0 and Y >= 0: the largest eigenvalue of the symmetric
    X_root Y X_root (similar to X Y), by a symmetric eigensolver (3-4x cheaper than the
    general one, and real by construction)."""
    if not Y.size:
        return 0.0
    return float(symmetric_eig(X_root @ Y @ X_root)[-1])


def gamma_bounds(test: GammaTest, lower: float | None) -> tuple[float, float]:
    """A feasible upper bound and an infeasible lower bound of the optimal gamma.

    ``lower`` is a level known infeasible (``hinf._h2_lower``), or None. The first level
    tested lies just above the best lower bound known (that, Parrott's, and the coupling
    bound of each feasible test, ``GammaTest.lower``); each infeasible test moves up by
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
    return -math.expm1(-coupling)


def narrow_bracket(test: GammaTest, lo: float, hi: float, tol: float) -> tuple[float, float]:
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
    width_before = [math.inf, math.inf]
    for _ in range(200):
        width = math.log(hi) - math.log(lo) if lo > 0 else math.inf
        if not hi > lo * (1.0 + tol):
            break
        mid = _secant_level(points, lo, hi, tol, lo == test.lower) \
            if width < 0.5 * width_before[0] else None
        if mid is None:
            mid = math.sqrt(lo * hi) if lo > 0 else 0.5 * hi
        width_before = [width_before[1], width]
        feasible = test(mid)
        if test.coupling is not None:
            points.append((math.log(mid), _measure(test.coupling)))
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
    if bound and root <= math.log(lo) + 0.5 * math.log1p(tol):
        return float(lo * math.sqrt(1.0 + tol))
    nudge = math.log1p(tol) / 3.0
    root += nudge if c1 > 0 else -nudge   # the last test infeasible: aim just above the zero
    margin = 0.05 * (math.log(hi) - math.log(lo))
    margin = min(margin, 0.5 * nudge) if margin > nudge else 0.25 * margin
    if not math.log(lo) + margin < root < math.log(hi) - margin:
        return None
    return math.exp(root)
