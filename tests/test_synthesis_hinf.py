"""H-infinity: our gamma iteration against python-control hinfsyn / mixsyn (gamma to 1e-4)."""

import warnings
from pathlib import Path

import control
import numpy as np
import pytest

from aris_ctl.core.errors import AssumptionError, Infeasible
from aris_ctl.core.lti import hinf_norm
from aris_ctl.design import weights as W
from aris_ctl.design.plant import PartitionedPlant
from aris_ctl.synthesis.hinf import hinf_gamma, hinfsyn
from aris_ctl.synthesis.mixsyn import mixsyn_design
from aris_ctl.synthesis.result import close_loop_abcd
from aris_ctl.testing import catalog
from aris_ctl.testing.catalog import random_plant as random_plant_n

COMPLEIB = Path(__file__).resolve().parent / "data" / "compleib"  # copy of ../shared


def reference(p: PartitionedPlant):
    """hinfsyn's gamma and its achieved closed-loop norm (its time is bench.bench_hinf's)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        K, _, gamma, _ = control.hinfsyn(control.ss(p.A, p.B, p.C, p.D), len(p.y), len(p.u))
    return float(gamma), hinf_norm(*close_loop_abcd(p, K))


def random_plant(seed, d11=False):
    rng = np.random.default_rng(seed)
    n, nw, nu, nz, ny = 6, 3, 2, 3, 2
    D12 = np.vstack([np.zeros((1, 2)), np.diag([1.0, 3.0])]) + 0.3 * rng.standard_normal((3, 2))
    D21 = np.hstack([np.zeros((2, 1)), np.diag([2.0, 0.5])]) + 0.3 * rng.standard_normal((2, 3))
    return PartitionedPlant(rng.standard_normal((n, n)), rng.standard_normal((n, nw)),
                            rng.standard_normal((n, nu)), rng.standard_normal((nz, n)),
                            rng.standard_normal((ny, n)),
                            0.2 * rng.standard_normal((nz, nw)) if d11 else np.zeros((3, 3)),
                            D12, D21, np.zeros((ny, nu)), [f"w.{i}" for i in range(nw)],
                            [f"u.{i}" for i in range(nu)], [f"z.{i}" for i in range(nz)],
                            [f"y.{i}" for i in range(ny)])


def compleib(name):
    path = COMPLEIB / f"{name}.json"
    if not path.exists():
        pytest.skip("COMPleib set not present")
    return PartitionedPlant.from_compleib_json(path)


def with_d22(p):
    return p.with_blocks(D22=0.3 * np.ones_like(p.D22))


# hinfsyn (SB10AD) is a usable reference only on well-scaled plants: on the catalog plants
# (small sensor-noise weights) and on EB1/EB4 it returns a gamma its own controller misses.
CASES = {"HE5": lambda: compleib("HE5"), "NN13_d11": lambda: compleib("NN13"),
         "HE5_d22": lambda: with_d22(compleib("HE5"))}


@pytest.mark.parametrize("case", list(CASES))
def test_gamma_matches_hinfsyn(case):
    p = CASES[case]()
    ours = hinfsyn(p)
    g_ref, _ = reference(p)
    assert abs(ours.gamma / g_ref - 1) < 1e-4
    assert ours.hinf_norm <= ours.gamma * (1 + 1e-4)
    assert ours.closed_loop_stable


def test_hinfsyn_reference_can_be_wrong_ours_is_checked_by_lmi():
    """EB1: SB10AD reports a gamma its controller does not achieve; ours is feasible."""
    p = compleib("EB1")
    ours = hinfsyn(p)
    g_ref, achieved_ref = reference(p)
    assert achieved_ref > g_ref * 1.2          # the reference's own closed loop misses it
    assert ours.hinf_norm <= ours.gamma * (1 + 1e-6) < achieved_ref


def test_suboptimal_gamma_and_infeasible():
    p = random_plant(1)
    opt = hinfsyn(p).gamma
    sub = hinfsyn(p, gamma=2 * opt)
    assert sub.gamma == pytest.approx(2 * opt) and sub.hinf_norm <= 2 * opt
    with pytest.raises(Infeasible) as err:
        hinfsyn(p, gamma=0.9 * opt)
    assert err.value.smallest_feasible_gamma == pytest.approx(opt, rel=1e-4)


def test_tolerance_option():
    p = random_plant(2)
    coarse, fine = hinfsyn(p, tol=1e-2), hinfsyn(p, tol=1e-6)
    assert fine.gamma <= coarse.gamma <= fine.gamma * 1.01
    assert fine.info["gamma_tests"] > coarse.info["gamma_tests"]


def test_rank_assumption_in_words():
    p = compleib("AC1")
    with pytest.raises(AssumptionError, match="D12 does not have full column rank"):
        hinfsyn(p)


def test_mixsyn_matches_python_control():
    G = control.tf([200], [10, 1]) * control.tf([1], [0.05, 1]) ** 2
    w1, w2 = W.shelf(1.0, 1e3, 0.5), W.constant(0.1)
    ours, _ = mixsyn_design(G, w1, w2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        _, _, info = control.mixsyn(control.ss(G), control.ss(w1), control.ss(w2))
    assert abs(ours.gamma / info[0] - 1) < 1e-4
    assert ours.method == "mixsyn" and ours.closed_loop_stable


def plain_bisection(p: PartitionedPlant, tol: float) -> float:
    """The smallest feasible gamma by plain log-space bisection on the same gamma test."""
    from aris_ctl.synthesis.gamma_search import gamma_bounds
    from aris_ctl.synthesis.hinf import _gamma_problem, _h2_lower

    normalization, test = _gamma_problem(p)
    lo, hi = gamma_bounds(test, _h2_lower(normalization.plant))
    while hi > lo * (1 + tol):
        mid = np.sqrt(lo * hi)
        lo, hi = (lo, mid) if test(mid) else (mid, hi)
    return hi


@pytest.mark.parametrize("n", [6, 24])
def test_secant_search_same_gamma_fewer_tests(n):
    """The safeguarded secant on the coupling measure ends where plain bisection does (both
    brackets within tol / 4 of each other's) with fewer gamma tests: measured 7 / 6 tests at
    n = 6 / 24 against 20 for bisection."""
    p = random_plant_n(n, seed=n)
    res = hinfsyn(p)
    ref = plain_bisection(p, 2.5e-5)
    assert res.info["gamma_opt"] == pytest.approx(ref, rel=5e-5)
    assert res.info["gamma_lower"] < ref * (1 + 2.5e-5)
    assert res.info["gamma_tests"] <= 8
    feasible = [g for g, ok in res.gamma_history if ok]
    infeasible = [g for g, ok in res.gamma_history if not ok]
    # the test is monotone along the whole search (at n = 24 every level tested is feasible:
    # the lower end is the coupling bound of the last one)
    assert not infeasible or max(infeasible) < min(feasible)


def test_central_controller_accurate_near_optimum():
    """Descriptor form in E's singular-vector coordinates: at the search's feasible level
    (1.4e-5 above the infeasible one) on the n = 48 plant the loop meets gamma to 6.4e-8
    (measured); the textbook E^-1 form misses it by 1.5e-4."""
    from aris_ctl.synthesis.hinf import (
        _gamma_problem,
        _h2_lower,
        central_controller,
        optimal_gamma,
    )

    normalization, test = _gamma_problem(random_plant_n(48, seed=48))
    p = normalization.plant
    _, hi = optimal_gamma(test, _h2_lower(p), 1e-4)
    X, Y = test.riccatis(hi)
    achieved = hinf_norm(*close_loop_abcd(p, central_controller(p, hi, X, Y)))
    assert achieved <= hi * (1 + 1e-6)
    # the textbook form, for contrast: Ak = A + B1 B1' X / g^2 + B2 F + Z L (C2 + ...)
    F = -(p.B2.T @ X + p.D12.T @ p.C1)
    L = -(Y @ p.C2.T + p.B1 @ p.D21.T)
    g2 = hi ** -2
    Z = np.linalg.inv(np.eye(p.n) - g2 * Y @ X)
    Ak = p.A + g2 * p.B1 @ p.B1.T @ X + p.B2 @ F + Z @ L @ (p.C2 + g2 * p.D21 @ p.B1.T @ X)
    textbook = hinf_norm(*close_loop_abcd(p, (Ak, -Z @ L, F, np.zeros((2, 2)))))
    assert textbook > hi * (1 + 1e-5)


def test_gamma_test_pieces_equal_their_definitions():
    """The in-place Hamiltonian equals the np.block formula, rho(XY) by the symmetric form
    equals the general eigenvalue problem's."""
    from aris_ctl.synthesis.gamma_search import psd_root, spectral_radius
    from aris_ctl.synthesis.riccati import hamiltonian

    rng = np.random.default_rng(3)
    n, m = 5, 3
    A, B, S = rng.standard_normal((n, n)), rng.standard_normal((n, m)), rng.standard_normal((n, m))
    Q = rng.standard_normal((n, n))
    Q = Q + Q.T
    R = rng.standard_normal((m, m))
    R = R @ R.T + np.eye(m)
    Ri = np.linalg.inv(R)
    Ah = A - B @ Ri @ S.T
    ref = np.block([[Ah, -B @ Ri @ B.T], [-(Q - S @ Ri @ S.T), -Ah.T]])
    assert np.abs(hamiltonian(A, B, Q, R, S) - ref).max() < 1e-14 * np.abs(ref).max()
    Gx, Gy = rng.standard_normal((n, n)), rng.standard_normal((n, 2))
    X, Y = Gx @ Gx.T, Gy @ Gy.T              # X > 0, Y >= 0 of rank 2
    rho = np.abs(np.linalg.eigvals(X @ Y)).max()
    assert spectral_radius(psd_root(X), Y) == pytest.approx(rho, rel=1e-12)
    assert psd_root(-X) is None


def _random_general_plant(seed: int) -> PartitionedPlant:
    """2-15 states, 1-3 of each signal group, A scaled by 1e-3 ... 1e3, D11 != 0 and D22 != 0
    in about a third of the cases each, unnormalized D12/D21."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 16))
    nw, nu, nz, ny = (int(rng.integers(1, 4)) for _ in range(4))
    nz, nw = nz + nu, nw + ny
    D12 = np.vstack([0.3 * rng.standard_normal((nz - nu, nu)), np.diag(rng.uniform(0.5, 3, nu))])
    D21 = np.hstack([0.3 * rng.standard_normal((ny, nw - ny)), np.diag(rng.uniform(0.5, 3, ny))])
    D11 = 0.3 * rng.standard_normal((nz, nw)) * (rng.random() < 0.3)
    D22 = 0.3 * rng.standard_normal((ny, nu)) * (rng.random() < 0.3)
    return PartitionedPlant(rng.standard_normal((n, n)) * 10.0 ** rng.uniform(-3, 3),
                            rng.standard_normal((n, nw)), rng.standard_normal((n, nu)),
                            rng.standard_normal((nz, n)), rng.standard_normal((ny, n)),
                            D11, D12, D21, D22, [f"w.{i}" for i in range(nw)],
                            [f"u.{i}" for i in range(nu)], [f"z.{i}" for i in range(nz)],
                            [f"y.{i}" for i in range(ny)])


def test_secant_search_never_ends_above_plain_bisection():
    """On 40 random plants of the whole input class the search's feasible level is at most
    plain bisection's (to its tolerance), the loop meets the reported gamma, and it takes
    fewer tests (measured over 300 plants: median 5, against 20 for bisection)."""
    counts = []
    for seed in range(40):
        p = _random_general_plant(seed)
        res = hinfsyn(p)
        ref = plain_bisection(p, 2.5e-5)
        assert res.info["gamma_opt"] <= ref * (1 + 5e-5), seed
        assert res.closed_loop_stable and res.hinf_norm <= res.gamma * (1 + 1e-4), seed
        counts.append(res.info["gamma_tests"])
    assert np.median(counts) <= 6


def test_lower_bounds_without_a_test_are_infeasible():
    """The levels the search never tests -- sqrt(rho(X2 Y2)) of the H2 Riccati solutions
    (from the gamma test's H2 Hamiltonians, as the search computes it, and from h2_riccati's),
    sqrt(rho(X Y)) of each feasible test, and so the bracket's lower end -- fail a fresh gamma
    test, on the random plants of the whole input class whose central controller meets the
    search's level to 1e-5 (50 of the first 60). On the others the gamma test itself is
    unreliable at that level: the only bounds a fresh test contradicts (5 of 300 plants,
    gamma ~ 1e7-1e8) lie 8e-6 ... 2e-5 below the search's level, and their central
    controllers miss it by 4e-5 ... 1.5e-2."""
    from aris_ctl.synthesis.gamma_search import GammaTest
    from aris_ctl.synthesis.hinf import _gamma_problem, _h2_lower, optimal_gamma

    checked = 0
    for seed in range(60):
        p = _random_general_plant(seed)
        normalization, test = _gamma_problem(p)
        q = normalization.plant
        h2_bound = _h2_lower(q, test)   # as the search computes it (GammaTest.affine)
        lo, hi = optimal_gamma(test, h2_bound, 1e-4)
        if hinfsyn(p).gamma > hi * (1 + 1e-5):
            continue   # the loop misses the search's level: the test may be unreliable there
        checked += 1
        assert h2_bound <= lo and test.lower <= lo < hi, seed
        for level in (h2_bound, _h2_lower(q), test.lower, lo):   # _h2_lower(q): h2_riccati's
            assert not GammaTest(q)(level), (seed, level)
        assert GammaTest(q)(hi), seed
        assert lo >= hi / (1 + 2.5e-5) * (1 - 1e-12), seed
    assert checked >= 45


def test_affine_hamiltonians_equal_the_general_formula():
    """With D11 = 0 the gamma test forms H(g) = H2 + W / g^2 (one scaled addition): equal to
    the Hamiltonians of the general R = D1.'D1. - diag(g^2 I, 0) to rounding, at levels across
    five decades; with D11 != 0 the general formula is used."""
    from aris_ctl.synthesis.hinf import _gamma_problem
    from aris_ctl.synthesis.riccati import hamiltonian

    _, test = _gamma_problem(random_plant_n(6, seed=6))
    assert test.affine is not None
    q = test.p
    for g in (0.3, 3.0, 15.2, 1e2, 1e4):
        RX, RY = test.RX0.copy(), test.RY0.copy()
        RX[: test.nw, : test.nw] -= g * g * np.eye(test.nw)
        RY[: test.nz, : test.nz] -= g * g * np.eye(test.nz)
        general = (hamiltonian(q.A, test.B, test.Q, RX, test.S),
                   hamiltonian(q.A.T, test.C.T, test.Qd, RY, test.Sd))
        for ours, ref in zip(test.hamiltonians(g), general, strict=True):
            assert np.abs(ours - ref).max() <= 1e-14 * np.abs(ref).max()
    with_d11 = next(p for p in map(_random_general_plant, range(20)) if np.any(p.D11))
    assert _gamma_problem(with_d11)[1].affine is None


@pytest.mark.parametrize("change, words", [
    ({"D12": [[0.0], [0.0]]}, "D12 does not have full column rank"),
    ({"D21": [[0.0, 0.0]]}, "D21 does not have full row rank"),
    ({"B2": [[0.0]], "A": [[0.1]]}, "not stabilizable"),
    ({"C2": [[0.0]], "A": [[0.1]]}, "not detectable"),
    ({"A": [[0.0]], "C1": [[0.0], [0.0]]}, "imaginary axis"),
])
@pytest.mark.parametrize("gamma", [None, 10.0])
def test_assumption_messages(change, words, gamma):
    """The standing assumptions are said in words by the search and by the fixed-gamma path,
    although the PBH tests run only after a failure (a stable loop proves them)."""
    plant = catalog.damped_mass().with_blocks(**{k: np.array(v) for k, v in change.items()})
    with pytest.raises(AssumptionError, match=words):
        hinfsyn(plant, gamma=gamma)


def test_unreachable_unstable_mode_is_refused_as_an_assumption():
    """An unstable mode the inputs cannot reach, in a plant whose other modes are fine, is
    refused as not stabilizable (the PBH test after the failed search), not as infeasible."""
    p = catalog.generalized("two_mass")
    n = p.n
    grow = lambda M, rows=0, cols=0: np.pad(M, ((0, rows), (0, cols)))  # noqa: E731
    A = grow(p.A, 1, 1)
    A[n, n], A[0, n] = 0.3, 1.0
    q = p.with_blocks(A=A, B1=grow(p.B1, 1), B2=grow(p.B2, 1), C1=grow(p.C1, 0, 1),
                      C2=np.hstack([p.C2, np.ones((p.C2.shape[0], 1))]))
    with pytest.raises(AssumptionError, match="not stabilizable"):
        hinfsyn(q)


def test_zero_optimum_stops_at_a_floor():
    """A disturbance that enters no state of a stable plant (B1 = 0, D11 = 0): every level is
    feasible and the optimum is 0. The search stops at ZERO_LEVEL x its first feasible level
    (lower end 0) instead of running into levels where 1/g^2 overflows; the loop's norm is
    below the level reached."""
    from aris_ctl.synthesis.gamma_search import ZERO_LEVEL

    plant = catalog.damped_mass().with_blocks(B1=np.zeros((1, 2)))
    res = hinfsyn(plant)
    assert res.info["gamma_lower"] == 0.0 and res.gamma <= 1e2 * ZERO_LEVEL
    assert res.closed_loop_stable and res.hinf_norm <= res.gamma
    assert res.info["gamma_tests"] <= 10
    assert 0.0 < hinf_gamma(plant) <= 1e2 * ZERO_LEVEL


def test_a_falsely_feasible_level_does_not_end_the_search():
    """A 17-state plant with square D12 (X = 0) and a P21 zero at s = +9.78: Y(g) of the other
    Riccati branch, -3.8 g^2 I, is semidefinite to the test's absolute 1e-9 below g ~ 1.6e-5,
    so the search ended at 2.4e-8 and raised UnstableDesign. A level whose central controller
    does not stabilize is not feasible: the search resumes above it and finds the optimum
    2.5935. SLICOT SB10FD's controller (independent of our search) is stable within 2.6 at
    2.6 and unstable at 2.58."""
    import slycot

    d = np.load(Path(__file__).parent / "data" / "regression"
                / "hinf_x_zero_unstable_p21_zero.npz")
    P = control.ss(d["A"], d["B"], d["C"], d["D"])
    p = PartitionedPlant.from_counts(P, 1, 3)
    res = hinfsyn(p)
    assert res.closed_loop_stable and res.gamma == pytest.approx(2.5935, rel=2e-4)
    A, B, C, D = close_loop_abcd(p, res.controller)
    assert hinf_norm(A, B, C, D) <= res.gamma * (1 + 1e-4)
    with pytest.raises(Infeasible, match="smallest feasible gamma is about 2.59"):
        hinfsyn(p, gamma=1.0)
    n, m, np_ = P.nstates, P.ninputs, P.noutputs

    def sb10fd_loop(g):   # SLICOT's controller at g (u = K y), closed on the plant
        ak, bk, ck, dk = slycot.sb10fd(n, m, np_, 3, 1, g, np.asarray(P.A), np.asarray(P.B),
                                       np.asarray(P.C), np.asarray(P.D))[:4]
        return close_loop_abcd(p, (ak, bk, ck, dk))

    A, B, C, D = sb10fd_loop(2.6)
    assert np.max(np.linalg.eigvals(A).real) < 0 and hinf_norm(A, B, C, D) <= 2.6
    assert np.max(np.linalg.eigvals(sb10fd_loop(2.58)[0]).real) > 0
