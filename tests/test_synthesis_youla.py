"""Youla-parametrized mixed H2/H-infinity synthesis on Scherer, Gahinet & Chilali (1997) Ex. 7.

Every comparison is basis independent: closed-loop norms recomputed from the closed loop of the
original plant with the returned controller.
"""

import numpy as np
import pytest
import scipy.linalg as sla

from aris_ctl.core.errors import Infeasible
from aris_ctl.synthesis.mixed import lmi_mixedsyn, mixedsyn
from aris_ctl.synthesis.result import channel_norms
from aris_ctl.synthesis.youla import youlasyn
from aris_ctl.synthesis.youla_basis import laguerre, youla_controller, youla_data
from aris_ctl.testing.catalog import scherer_ex7

GAMMAS = (5.5, 6.0, 7.0, 8.0, 9.5)
H2_OPT, HINF_OPT = 7.74835, 5.21506


@pytest.fixture(scope="module")
def plant():
    return scherer_ex7()


@pytest.fixture(scope="module")
def designs(plant):
    """gamma -> (Youla result, norms at twice its basis order, LMI-path results)."""
    out = {}
    for g in GAMMAS:
        res = youlasyn(plant, gamma=g)
        twice = youlasyn(plant, gamma=g, order=2 * res.info["basis_order"],
                         pole=res.info["laguerre_pole"])
        today = lmi_mixedsyn(plant, gamma=g)                    # today's mixed (auto LMI)
        sgc = lmi_mixedsyn(plant, gamma=g, lmi="always")        # the SGC LMI candidate
        out[g] = (res, twice, today, sgc)
    return out


def test_reference_optima(plant):
    d = youla_data(plant)
    assert d.h2_opt == pytest.approx(H2_OPT, rel=1e-5)
    assert d.inner_residual < 1e-8


def test_laguerre_orthonormal():
    A, B, C = laguerre(2.5, 7)
    P = sla.solve_continuous_lyapunov(A, -B @ B.T)
    assert np.allclose(C @ P @ C.T, np.eye(7), atol=1e-12)


def test_zero_q_is_the_h2_controller(plant):
    d = youla_data(plant)
    nu, ny = len(d.plant.u), len(d.plant.y)
    K = youla_controller(d, (np.zeros((0, 0)), np.zeros((0, ny)), np.zeros((nu, 0)),
                             np.zeros((nu, ny))))
    assert channel_norms(d.plant, K, mixed=True)["h2_norm"] == pytest.approx(H2_OPT, rel=1e-5)


@pytest.mark.parametrize("gamma", GAMMAS)
def test_youla_verified_and_better(plant, designs, gamma):
    res, _, today, sgc = designs[gamma]
    norms = channel_norms(plant, res.controller, mixed=True)
    assert norms["closed_loop_stable"]
    assert norms["hinf_norm"] <= gamma                       # exact (AB13DD), no slack
    assert norms["h2_norm"] == pytest.approx(res.h2_norm, rel=1e-9)
    assert H2_OPT * (1 - 1e-6) <= res.h2_norm
    lmi_h2 = sgc.info["candidate_h2"].get("lmi", np.inf)
    assert res.h2_norm <= min(lmi_h2, today.h2_norm)
    assert res.info["h2_cost_mismatch"] < 1e-6               # the quadratic cost is exact


@pytest.mark.parametrize("gamma", GAMMAS)
def test_youla_converged(designs, gamma):
    res, twice, _, _ = designs[gamma]
    assert channel_norms(scherer_ex7(), twice.controller, mixed=True)["hinf_norm"] <= gamma
    assert res.h2_norm <= 1.005 * twice.h2_norm


def test_auto_returns_the_better(plant, designs):
    res = mixedsyn(plant, gamma=8.0)
    assert res.info["solver"] == "youla"
    assert res.h2_norm == pytest.approx(designs[8.0][0].h2_norm, rel=1e-6)
    assert res.info["solver_h2"]["lmi"] >= res.h2_norm


def test_infeasible_gamma(plant):
    with pytest.raises(Infeasible) as err:
        youlasyn(plant, gamma=5.0)
    assert err.value.smallest_feasible_gamma == pytest.approx(HINF_OPT, rel=1e-3)


def test_cli_solver_option(tmp_path, plant):
    from typer.testing import CliRunner

    from aris_ctl.app.cli import app
    from aris_ctl.design.plant import save_plant

    path = tmp_path / "p.npz"
    save_plant(plant, path)
    runner = CliRunner()
    bad = runner.invoke(app, ["synthesize", "mixed", "--plant", str(path), "--solver", "x"])
    assert bad.exit_code == 2
    low = runner.invoke(app, ["synthesize", "mixed", "--plant", str(path), "--gamma", "5",
                              "--solver", "youla"])
    assert low.exit_code == 3


def test_pole_region(plant):
    """Youla loop poles = nominal H2 loop poles + the Laguerre pole: refused when the nominal
    loop is outside the region (naming the pole), else every closed-loop pole is inside."""
    from aris_ctl.core.errors import SynthesisError
    from aris_ctl.synthesis.result import close_loop_abcd

    tight = plant.with_blocks(meta={**plant.meta, "pole_region": {"min_damping": 0.3}})
    with pytest.raises(SynthesisError, match="damping 0.232"):
        mixedsyn(tight, gamma=8.0, solver="youla")
    region = {"min_damping": 0.15, "max_natural_frequency": 6.0}
    ok = plant.with_blocks(meta={**plant.meta, "pole_region": region})
    res = mixedsyn(ok, gamma=8.0, solver="youla", order=8)
    poles = np.linalg.eigvals(close_loop_abcd(plant, res.controller)[0])
    zeta = -poles.real / np.abs(poles)
    assert zeta.min() >= 0.15 and np.abs(poles).max() <= 6.0
    assert res.info["laguerre_pole"] <= 6.0


def test_pole_region_lmis_place_the_poles_where_youla_must_refuse(plant):
    """The LMI path imposes the region (Chilali-Gahinet LMIs with the SGC variables): at
    min_damping 0.25 the nominal H2 loop (damping 0.232) makes Youla refuse, and every
    Riccati candidate is outside, yet auto returns a verified LMI design with every pole
    inside; the price in H2 is that of the region (measured 23.54 against 8.13 without it:
    one Lyapunov matrix certifies H2, H-infinity and the region, as in h2hinfsyn). A disc
    that the unconstrained design violates (|s| 5.09) is met too."""
    from aris_ctl.synthesis.result import close_loop_abcd

    free = mixedsyn(plant, gamma=8.0)
    for region in ({"min_damping": 0.25}, {"max_natural_frequency": 5.0}):
        q = plant.with_blocks(meta={**plant.meta, "pole_region": region})
        res = mixedsyn(q, gamma=8.0)
        assert res.info["source"] == "lmi"
        poles = np.linalg.eigvals(close_loop_abcd(plant, res.controller)[0])
        if "min_damping" in region:
            assert (-poles.real / np.abs(poles)).min() >= 0.25
        else:
            assert np.abs(poles).max() <= 5.0
        assert res.hinf_norm <= 8.0 * (1 + 1e-6)
        assert res.h2_norm >= free.h2_norm * (1 - 1e-9)   # a constraint never helps


def test_pole_region_config_keys():
    from aris_ctl.config.sections.design import Mixed

    m = Mixed.model_validate({"min_damping": 0.2, "max_natural_frequency": "1 Hz"})
    assert m.max_natural_frequency == pytest.approx(2 * np.pi)
    with pytest.raises(ValueError):
        Mixed.model_validate({"min_damping": 1.5})


def test_spectral_cuts_are_valid_and_basis_free():
    """A cut from the top singular pair at one theta is tight there (= sigma_max), never
    exceeds sigma_max(T) at any other theta, and its rows give the same Re(u^H T v) in a
    basis of another order and pole (the same Q written in both)."""
    from aris_ctl.synthesis import youla_basis as B
    from aris_ctl.synthesis import youla_cuts as C
    from aris_ctl.testing.catalog import generalized

    p = generalized("two_mass").with_blocks(h2_w=None, h2_z=None, hinf_w=None, hinf_z=None)
    d = B.youla_data(p)
    nu, ny = len(d.plant.u), len(d.plant.y)
    w = np.array([0.05, 0.7, 3.0])
    resp = C.channel_response(d, w)
    rng = np.random.default_rng(5)
    a, N = 0.68, 4
    Phi = B.laguerre_freq(a, N, w)
    theta0 = rng.standard_normal(N * nu * ny)
    cuts = C.SpectralCuts.empty(nu, ny)
    k, pv, qv, c = C._new_cuts(resp, Phi, theta0, np.arange(len(w)), nu, ny)   # top pairs
    assert list(k) == [0, 1, 2]
    cuts.add(w[k], pv, qv, c)
    value = lambda th, aa, NN: cuts.rows(aa, NN) @ th + cuts.c            # noqa: E731
    sig0 = C.grid_sigma(resp, Phi, theta0, nu, ny)
    np.testing.assert_allclose(value(theta0, a, N), sig0, rtol=1e-12)
    for _ in range(20):
        th = rng.standard_normal(N * nu * ny) * rng.uniform(0.1, 10)
        assert np.all(value(th, a, N) <= C.grid_sigma(resp, Phi, th, nu, ny) * (1 + 1e-12))
    # Q of order 2 at pole 0.68 is Q of order 2 with zero higher terms at order 5
    th2 = rng.standard_normal(2 * nu * ny)
    th5 = np.concatenate([th2, np.zeros(3 * nu * ny)])
    np.testing.assert_allclose(value(th2, a, 2), value(th5, a, 5), rtol=1e-12, atol=1e-12)


def test_least_distance_matches_a_conic_solver():
    """min ||x|| s.t. R x <= b by NNLS equals the cvxpy/Clarabel optimum; an empty set is
    reported as None."""
    import cvxpy as cp

    from aris_ctl.synthesis.youla_cuts import least_distance

    rng = np.random.default_rng(11)
    for m, n in ((3, 5), (12, 6), (40, 10)):
        R, x0 = rng.standard_normal((m, n)), rng.standard_normal(n)
        b = R @ x0 + rng.uniform(0.0, 1.0, m)     # feasible (x0), the origin usually not
        x = cp.Variable(n)
        cp.Problem(cp.Minimize(cp.sum_squares(x)), [R @ x <= b]).solve(solver="CLARABEL")
        got = least_distance(R, b)
        np.testing.assert_allclose(got, x.value, atol=1e-5)   # Clarabel's own accuracy
        assert np.all(R @ got <= b + 1e-10)
        assert np.linalg.norm(got) <= np.linalg.norm(x.value) + 1e-5
    R = np.array([[1.0, 0.0], [-1.0, 0.0]])
    assert least_distance(R, np.array([-1.0, -1.0])) is None   # x1 <= -1 and x1 >= 1


def test_mimo_channel_verified():
    """A 3x3 channel (one LMI per frequency, cutting planes): the exact norm meets gamma, and
    auto returns the better of the two paths."""
    from aris_ctl.testing.catalog import generalized

    p = generalized("two_mass").with_blocks(h2_w=None, h2_z=None, hinf_w=None, hinf_z=None)
    base = lmi_mixedsyn(p, gamma=None)
    res = youlasyn(p, gamma=base.gamma, order=4, pole=0.68)
    norms = channel_norms(p, res.controller, mixed=True)
    assert norms["closed_loop_stable"] and norms["hinf_norm"] <= base.gamma
    assert res.h2_norm >= res.info["h2_optimum"] * (1 - 1e-9)
    auto = mixedsyn(p, gamma=base.gamma, order=4, pole=0.68)
    assert auto.h2_norm == pytest.approx(min(base.h2_norm, res.h2_norm), rel=1e-6)


def test_tradeoff_cli(tmp_path, plant):
    """Verified, monotone points between both lower bounds; CSV + PNG; bad --gammas exit 2."""
    import csv

    from typer.testing import CliRunner

    from aris_ctl.app.cli import app
    from aris_ctl.design.plant import save_plant

    path, out = tmp_path / "p.npz", tmp_path / "curve.csv"
    save_plant(plant, path)
    runner = CliRunner()
    for bad in ("6,x", "6,,7", "6,", "-1", "0", "nan", "inf", "1e400"):
        r = runner.invoke(app, ["tradeoff", "--plant", str(path), "--gammas", bad,
                                "-o", str(out)])
        assert r.exit_code == 2 and "--gammas" in r.output, bad
    r = runner.invoke(app, ["tradeoff", "--plant", str(path), "--gammas", "6,7.5,9.5",
                            "-o", str(out)])
    assert r.exit_code == 0, r.output
    rows = list(csv.DictReader(out.open()))
    h2 = [float(x["youla_h2"]) for x in rows]
    assert len(rows) == 3 and h2 == sorted(h2, reverse=True)
    assert all(float(x["youla_hinf"]) <= float(x["gamma"]) for x in rows)
    assert all(H2_OPT * (1 - 1e-6) <= v for v in h2)
    assert out.with_suffix(".png").exists()


def test_tradeoff_zero_hinf_optimum():
    """A stable plant whose H-infinity channel vanishes at K = 0 (the design plants' currents
    channel) has optimum 0; the default sweep then starts at a fraction of the H2 design's
    norm instead of a geometric sweep from 0."""
    from aris_ctl.synthesis.tradeoff import ZERO_OPT_START, _zero_optimum, default_gammas

    p = scherer_ex7()
    assert _zero_optimum(p, 1.0) is None                 # K = 0 leaves a nonzero channel
    g = default_gammas(0.0, 2.0, points=5)
    assert g[0] == pytest.approx(ZERO_OPT_START * 2.0) and g[-1] == pytest.approx(2.0)
    assert g == sorted(g)


def test_cutting_planes_meet_the_grid():
    """Matrix channel: the cutting-plane theta meets the bound at every grid point (dense
    sigma from the factor responses), and a second solve (another order) reuses the cuts."""
    from aris_ctl.synthesis import youla_basis as B
    from aris_ctl.synthesis import youla_cuts as C
    from aris_ctl.testing.catalog import generalized

    p = generalized("two_mass").with_blocks(h2_w=None, h2_z=None, hinf_w=None, hinf_z=None)
    d = B.youla_data(p)
    base = lmi_mixedsyn(p, gamma=None)
    w = B.frequency_grid(d, 0.68)
    nu, ny = len(d.plant.u), len(d.plant.y)
    resp = C.channel_response(d, w)
    theta = C.solve_on_grid(d, 0.68, 4, w, base.gamma)
    sig = C.grid_sigma(resp, B.laguerre_freq(0.68, 4, w), theta, nu, ny)
    assert sig.max() <= base.gamma
    n_cuts = len(d.cuts.w)
    assert n_cuts > 0
    theta8 = C.solve_on_grid(d, 0.68, 8, w, base.gamma)
    assert C.grid_sigma(resp, B.laguerre_freq(0.68, 8, w), theta8, nu, ny).max() <= base.gamma
    assert theta8 @ theta8 <= theta @ theta * (1 + 1e-6)   # a larger basis is no worse


def test_auto_skips_ill_conditioned_lmis_where_youla_applies(plant, monkeypatch):
    """auto does not force the SGC LMIs where lambda_max(XY) says they cannot be resolved
    (on the ARIS design plant that costs tens of minutes and GBs): Youla's verified design
    is returned; only if Youla does not apply are the LMIs forced, as the lmi solver does."""
    from aris_ctl.core.errors import AssumptionError
    from aris_ctl.synthesis import mixed as M

    monkeypatch.setattr(M, "lmi_conditioning", lambda p: 1e20)
    calls = []
    real = M.lmi_design
    monkeypatch.setattr(M, "lmi_design", lambda *a, **k: calls.append(1) or real(*a, **k))
    res = mixedsyn(plant, gamma=8.0)
    assert res.info["solver"] == "youla" and not calls
    assert res.hinf_norm <= 8.0 and res.h2_norm < 8.0

    def no_youla(*a, **k):
        raise AssumptionError("youla: not applicable (test)")

    import aris_ctl.synthesis.youla as Y
    monkeypatch.setattr(Y, "youlasyn", no_youla)
    forced = mixedsyn(plant, gamma=8.0)
    assert forced.info["solver"] == "lmi" and forced.hinf_norm <= 8.0


def test_real_form_lmi_is_the_spectral_norm():
    from aris_ctl.synthesis.youla_lmi import real_form_maps

    rng = np.random.default_rng(3)
    T = rng.standard_normal((3, 2)) + 1j * rng.standard_normal((3, 2))
    s = np.linalg.norm(T, 2)
    SR, SI = real_form_maps(3, 2)
    for g, psd in ((1.001 * s, True), (0.999 * s, False)):
        v = SR @ T.real.reshape(-1, order="F") + SI @ T.imag.reshape(-1, order="F")
        H = (v + g * np.eye(10).reshape(-1, order="F")).reshape((10, 10), order="F")
        assert np.allclose(H, H.T)
        assert (np.linalg.eigvalsh(H).min() >= 0) == psd


def test_stalled_cutting_planes_fall_back_to_the_exact_lmis(monkeypatch):
    """With Kelley stopped after one round, the LMI cutting planes finish the job: the grid
    meets gamma and the H2 cost agrees with Kelley's own converged solution (both solve the
    same grid program; Kelley's cuts sit CUT_RTOL below gamma)."""
    from aris_ctl.synthesis import youla_basis as B
    from aris_ctl.synthesis import youla_cuts as C
    from aris_ctl.testing.catalog import generalized

    p = generalized("two_mass").with_blocks(h2_w=None, h2_z=None, hinf_w=None, hinf_z=None)
    gamma = lmi_mixedsyn(p, gamma=None).gamma
    d = B.youla_data(p)
    w = B.frequency_grid(d, 0.68)
    nu, ny = len(d.plant.u), len(d.plant.y)
    resp, Phi = C.channel_response(d, w), B.laguerre_freq(0.68, 4, w)
    kelley = C.solve_on_grid(d, 0.68, 4, w, gamma)
    monkeypatch.setattr(C, "KELLEY_ROUNDS", 1)
    d2 = B.youla_data(p)
    lmi = C.solve_on_grid(d2, 0.68, 4, w, gamma)
    assert C.grid_sigma(resp, Phi, lmi, nu, ny).max() <= gamma
    assert np.sqrt(d.h2_opt ** 2 + lmi @ lmi) == pytest.approx(
        np.sqrt(d.h2_opt ** 2 + kelley @ kelley), rel=1e-4)


def test_least_distance_survives_scipy_nnls(monkeypatch):
    """An empty working set is the origin (scipy's NNLS crashes on an empty matrix), and a
    wrong NNLS answer (scipy issue 25389: suboptimal point, false zero residual) is caught
    by the recomputed residual / feasibility and re-solved by Clarabel."""
    from aris_ctl.synthesis import youla_cuts as C

    assert np.array_equal(C.least_distance(np.zeros((0, 3)), np.zeros(0)), np.zeros(3))
    rng = np.random.default_rng(2)
    R, x0 = rng.standard_normal((8, 4)), rng.standard_normal(4)
    b = R @ x0 + 0.1
    good = C.least_distance(R, b)
    monkeypatch.setattr(C, "nnls", lambda E, f, maxiter=None: (np.zeros(E.shape[1]), 0.0))
    np.testing.assert_allclose(C.least_distance(R, b), good, atol=1e-5)
    # a feasible but suboptimal answer (u from another problem) fails complementary slackness
    u_bad = np.abs(rng.standard_normal(8))
    monkeypatch.setattr(C, "nnls", lambda E, f, maxiter=None: (u_bad, 0.0))
    np.testing.assert_allclose(C.least_distance(R, b), good, atol=1e-5)


def test_round_budget_is_a_budget_of_work_not_of_time(monkeypatch):
    """``max_rounds`` charges cutting-plane rounds, not seconds: the same budget gives the
    same design however slow the machine (a clock that jumps 1e6 s per call changes nothing);
    a budget too small for the first order is an error, and one that runs out later keeps the
    best verified order; a stalled series without the LMI fallback ends the search there."""
    import itertools

    from aris_ctl.core.errors import SynthesisError
    from aris_ctl.synthesis import youla_cuts as C
    from aris_ctl.testing.catalog import generalized

    p = generalized("two_mass").with_blocks(h2_w=None, h2_z=None, hinf_w=None, hinf_z=None)
    gamma = lmi_mixedsyn(p, gamma=None).gamma
    free = youlasyn(p, gamma=gamma, pole=0.68)
    rounds = _rounds_used(monkeypatch, p, gamma)
    assert rounds > 2
    same = youlasyn(p, gamma=gamma, pole=0.68, max_rounds=rounds)
    assert same.h2_norm == pytest.approx(free.h2_norm, rel=1e-12)
    assert same.info["order_history"] == free.info["order_history"]
    with pytest.raises(SynthesisError, match="budget"):
        youlasyn(p, gamma=gamma, pole=0.68, max_rounds=0)
    short = youlasyn(p, gamma=gamma, pole=0.68, max_rounds=rounds - 1)   # ends in the last order
    assert short.hinf_norm <= gamma and short.info["basis_order"] < free.info["basis_order"]
    assert short.h2_norm >= free.h2_norm * (1 - 1e-12)
    clock = itertools.count(0.0, 1e6)   # a very slow machine: the round budget ignores it
    monkeypatch.setattr("time.perf_counter", lambda: float(next(clock)))
    slow = youlasyn(p, gamma=gamma, pole=0.68, max_rounds=rounds)
    assert slow.h2_norm == pytest.approx(free.h2_norm, rel=1e-12)
    monkeypatch.undo()
    monkeypatch.setattr(C, "KELLEY_ROUNDS", 1)
    with pytest.raises(SynthesisError, match="stalled|budget"):
        youlasyn(p, gamma=gamma, pole=0.68, order=4, lmi_fallback=False)


def _rounds_used(monkeypatch, p, gamma, **options) -> int:
    from aris_ctl.synthesis import youla_basis as B

    used = []
    spend = B.YoulaData.spend_round
    monkeypatch.setattr(B.YoulaData, "spend_round", lambda self: (used.append(1), spend(self)))
    youlasyn(p, gamma=gamma, pole=0.68, **options)
    monkeypatch.undo()
    return len(used)


def test_truncation_is_verified_and_bounded(plant):
    """The Youla controller is balanced-truncated only as far as its closed loop stays
    stable, meets gamma and adds at most TRUNCATION_H2_TOL to H2 (on the plant as given)."""
    from aris_ctl.synthesis.youla import TRUNCATION_H2_TOL

    res = youlasyn(plant, gamma=8.0)
    norms = channel_norms(plant, res.controller, mixed=True)
    assert norms["closed_loop_stable"] and norms["hinf_norm"] <= 8.0
    before = res.info["h2_before_truncation"]
    # (a truncation may also lower H2 a little: it leaves the Q basis the design optimized)
    assert H2_OPT * (1 - 1e-6) <= norms["h2_norm"] <= before * (1 + TRUNCATION_H2_TOL)
    for order, passed in res.info["orders_searched"]:
        if passed:
            assert res.controller_order <= order


def test_a_truncation_whose_h2_is_not_known_is_refused():
    """Regression (MIM design plant): a truncated controller whose loop is nearly defective
    (eigenvector condition 7e18) had H2 6.72142 by the controllability Gramian -- below the
    H2 optimum 6.72335 -- and 6.72383 by the observability one. The Gramian gap flags it; the
    h2 design's loop on the same plant is known to 2.4e-7."""
    from pathlib import Path

    from aris_ctl.core.lti import h2_gramian_gap
    from aris_ctl.design.plant import load_plant
    from aris_ctl.synthesis.h2 import h2syn
    from aris_ctl.synthesis.result import close_loop_abcd
    from aris_ctl.synthesis.youla import H2_GRAMIAN_GAP, _h2_known

    data = Path(__file__).resolve().parent / "data" / "regression"
    p = load_plant(data / "mim_design_plant.npz")
    k = np.load(data / "mim_truncated_defective_K.npz")
    bad = (k["A"], k["B"], k["C"], k["D"])
    good = h2syn(p.subplant(*p.channel("h2"))).controller
    good = tuple(np.asarray(m) for m in (good.A, good.B, good.C, good.D))
    wi, zi = p.channel("h2")

    def gap(K):
        A, B, C, D = close_loop_abcd(p, K)
        return h2_gramian_gap(A, B[:, wi], C[zi], D[np.ix_(zi, wi)])

    assert gap(bad) > 1e-4 > H2_GRAMIAN_GAP        # measured 2.1e-4
    assert gap(good) < 1e-6                         # measured 2.4e-7
    assert not _h2_known(p, bad) and _h2_known(p, good)
    assert channel_norms(p, bad, mixed=True)["h2_norm"] < channel_norms(p, good,
                                                                      mixed=True)["h2_norm"]


def test_auto_bounds_the_lmi_stage_where_youla_applies():
    """Where Youla applies, auto's SGC LMIs are an optional improvement: not run above
    AUTO_LMI_MAX_STATES (random plants of 20-24 states spent minutes in failing Clarabel/SCS
    chains; Youla won at every size measured) and bounded below; where Youla does not apply
    (COMPleib's noise-free measurements) they keep their full effort."""
    from pathlib import Path

    from aris_ctl.design.plant import PartitionedPlant
    from aris_ctl.synthesis import mixed as M
    from aris_ctl.synthesis import synthesize
    from aris_ctl.testing.catalog import random_plant

    p = random_plant(12, seed=12)
    g = 1.2 * synthesize(p, method="hinf").gamma
    res = mixedsyn(p, gamma=g)
    assert res.info["source"] == "youla" and res.hinf_norm <= g
    assert res.info["lmi_path"]["lmi_status"].startswith("not run")
    assert res.h2_norm == pytest.approx(mixedsyn(p, gamma=g, solver="youla").h2_norm, rel=1e-12)
    he1 = PartitionedPlant.from_compleib_json(
        Path(__file__).resolve().parent / "data" / "compleib" / "HE1.json")
    assert M._youla_applies(p) and not M._youla_applies(he1)


def test_region_the_nominal_loop_violates_is_refused_on_a_design_plant(monkeypatch):
    """MIM design plant (46 states) with a region its nominal H2 loop violates: auto refuses
    with Youla's reason (the violating pole, exit 3), it does not force the SGC LMIs (that
    took > 2 GB and was killed after 90 s), whichever bound is violated."""
    from pathlib import Path

    from aris_ctl.core.errors import SynthesisError
    from aris_ctl.design.plant import load_plant
    from aris_ctl.synthesis import mixed

    def forced(*_a, **_k):
        raise AssertionError("the SGC LMIs were forced on a design plant")

    monkeypatch.setattr(mixed, "_forced_lmi", forced)
    p = load_plant(Path(__file__).resolve().parent / "data" / "regression"
                   / "mim_design_plant.npz")
    for region, what in (({"min_damping": 0.9}, "damping"),
                         ({"max_natural_frequency": 2 * np.pi * 1e-3}, "|s|")):
        q = p.with_blocks(meta={**p.meta, "pole_region": region})
        with pytest.raises(SynthesisError, match="outside the pole region") as err:
            mixedsyn(q, gamma=0.79)
        assert what in str(err.value) and err.value.exit_code == 3


def test_channel_responses_are_kept_by_frequency_and_equal_a_new_evaluation(monkeypatch):
    """Successive grids (a round adds points at the peaks) evaluate only the new frequencies,
    and every kept value equals its evaluation on a grid of its own, bit for bit."""
    from aris_ctl.synthesis import youla_basis as B
    from aris_ctl.synthesis import youla_cuts as C
    from aris_ctl.testing.catalog import generalized

    p = generalized("two_mass").with_blocks(h2_w=None, h2_z=None, hinf_w=None, hinf_z=None)
    d = B.youla_data(p)
    w = B.frequency_grid(d, 0.68)
    evaluated = []
    real = C.freqresp
    monkeypatch.setattr(C, "freqresp", lambda f, x: evaluated.append(len(x)) or real(f, x))
    first = C.channel_response(d, w)
    wider = np.unique(np.concatenate([w, w[40] * np.array([0.995, 1.0, 1.005])]))
    second = C.channel_response(d, wider[::-1])        # any order, repeats included
    assert evaluated == [len(w)] * 3 + [2] * 3          # T1, T2, T3: then the 2 new points
    fresh = tuple(real(f, wider[::-1]) for f in d.factors["hinf"])
    for kept, new in zip(second, fresh, strict=True):
        assert np.array_equal(kept, new)
    at = np.searchsorted(wider, w)
    for a, b in zip(first, second, strict=True):
        assert np.array_equal(a, b[::-1][at])


def test_the_verification_norm_is_the_reported_norm_at_an_active_bound():
    """The Youla verification and the result's check use the one AB13DD call
    (core.lti.linf_peak). On the MIM design plant at 0.9 x the H2 design's H-infinity norm
    the verification's former call (unbalanced, the zero D passed as a matrix) read a loop of
    0.790782 as 0.790646 and passed it for gamma = 0.790676, and the result's check refused
    it: the design failed. Now the design meets its bound, by the same number."""
    from pathlib import Path

    from aris_ctl import build_model, load_config
    from aris_ctl.config.sections.design import parse_design
    from aris_ctl.core.lti import abcd
    from aris_ctl.synthesis import synthesize
    from aris_ctl.synthesis.problem import design_plant
    from aris_ctl.synthesis.result import close_loop_abcd
    from aris_ctl.synthesis.youla_cuts import peak

    config = load_config(Path(__file__).resolve().parents[1] / "configs" / "mim.yaml")
    p = design_plant("mixed", config, build_model(config), parse_design(config.design))
    h2 = synthesize(p.subplant(*p.channel("h2")), method="h2")
    gamma = 0.9 * channel_norms(p, abcd(h2.controller), mixed=True)["hinf_norm"]
    res = youlasyn(p, gamma=gamma)
    assert res.closed_loop_stable and res.hinf_norm <= gamma
    Acl, Bcl, Ccl, Dcl = close_loop_abcd(p, res.controller)
    wi, zi = p.channel("hinf")   # the verification's reading of the returned loop
    assert peak((Acl, Bcl[:, wi], Ccl[zi, :], Dcl[np.ix_(zi, wi)]))[0] == res.hinf_norm


def test_failure_without_the_channel_optimum_says_gamma_may_be_infeasible(monkeypatch):
    """Where the H-infinity channel's optimum cannot be computed (the MIM design plant: its
    channel's D21 lacks full row rank), a gamma below it is not refused as Infeasible; a
    failed search then says so and why, instead of only 'cutting planes stalled' (MIM at
    gamma 0.5). With the optimum known the search's own message stands."""
    from aris_ctl.core.errors import AssumptionError, SynthesisError
    from aris_ctl.synthesis import youla

    def stalled(*args, **kwargs):
        raise SynthesisError("youla: cutting planes stalled after 150 rounds")

    monkeypatch.setattr(youla, "_best_design", stalled)
    with pytest.raises(SynthesisError, match="stalled") as known:
        youlasyn(scherer_ex7(), gamma=9.5)
    assert "may be below it" not in str(known.value)

    def unknown(plant, tol=1e-4):
        raise AssumptionError("hinf: D21 does not have full row rank")

    monkeypatch.setattr("aris_ctl.synthesis.hinf.hinf_gamma", unknown)
    with pytest.raises(SynthesisError, match=r"stalled after 150 rounds; no verified design at "
                                             r"gamma = 9\.5, .*\(hinf: D21 does not have full "
                                             r"row rank\), so gamma may be below it"):
        youlasyn(scherer_ex7(), gamma=9.5)


def test_truncated_cuts_are_the_cuts_kept():
    """SpectralCuts.truncate(n) leaves the set (and its remembered rows) as if only the first n
    cuts had been added: the D,G-Q iteration drops a failed level's cuts this way (they asked
    for a lower mu than the next level does, and made its retry infeasible)."""
    from aris_ctl.synthesis.youla_cuts import SpectralCuts

    rng = np.random.default_rng(3)
    nu, ny, a, order = 2, 3, 0.7, 4

    def cuts(k):
        return (rng.uniform(0.1, 10, k), rng.normal(size=(k, nu)) + 1j * rng.normal(size=(k, nu)),
                rng.normal(size=(k, ny)) + 1j * rng.normal(size=(k, ny)), rng.normal(size=k))

    first, later = cuts(5), cuts(4)
    grown, fresh = SpectralCuts.empty(nu, ny), SpectralCuts.empty(nu, ny)
    grown.add(*first)
    fresh.add(*first)
    grown.rows(a, order)               # rows remembered before the later cuts
    grown.add(*later)
    assert grown.rows(a, order).shape[0] == 9
    grown.truncate(5)
    assert np.array_equal(grown.rows(a, order), fresh.rows(a, order))
    assert np.array_equal(grown.c, fresh.c) and grown.active.shape == (5,)
    grown.add(*later)                  # and it grows again from there
    assert grown.rows(a, order).shape[0] == 9
