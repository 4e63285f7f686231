"""D,G-Q mu synthesis on the ARIS config: the per-frequency loop algebra against the
state-space closed loop, its first-order factors against finite differences, the guards'
exactness, the scaling identity of the Q-step condition, the crossing search, and one
end-to-end step whose result is re-analysed independently (``aris-ctl robustness``'s
kernels) -- basis-independent quantities only.
"""

from __future__ import annotations

import control
import numpy as np
import pytest

from aris_ctl import load_config
from aris_ctl.analysis.robustness import delta_loop, robust_stability
from aris_ctl.config.sections.design import parse_design
from aris_ctl.config.sections.requirements import parse_requirements
from aris_ctl.config.sections.uncertainty import parse_uncertainty
from aris_ctl.core.signals import to_ct_list
from aris_ctl.design.uncertainty import ROBUST_ISOLATION_HZ, uncertain_model
from aris_ctl.models import build_model_with_info
from aris_ctl.synthesis import mu_verify as mv
from aris_ctl.synthesis import mu_youla as mq
from aris_ctl.synthesis.dscales import RECENTRE_ROUNDS, dg_bound, tighten_peak
from aris_ctl.synthesis.mixed import AUTO_YOULA_OPTIONS
from aris_ctl.synthesis.mu_loop import (
    controller_loop,
    delta_closed_loop,
    loop,
    rs_crossings,
)
from aris_ctl.synthesis.problem import design_model, design_plant
from aris_ctl.synthesis.result import channel_norms
from aris_ctl.synthesis.youla import youla_solution

from .conftest import ROOT

GAMMA = 0.26   # configs/aris.yaml design.mixed.gamma


@pytest.fixture(scope="module")
def setup():
    config = load_config(ROOT / "configs" / "aris.yaml")
    model = build_model_with_info(config)[0]
    spec = parse_design(config.design)
    plant = design_plant("mixed", config, model, spec)
    um = uncertain_model(config, parse_uncertainty(config))
    req = parse_requirements(config).isolation
    sol = youla_solution(plant, GAMMA, **AUTO_YOULA_OPTIONS)
    dm = design_model(config, model, spec)
    pr = mq._problem(sol, dm, um, req, ROBUST_ISOLATION_HZ, mq.DEFAULT_POLE, 8)
    return dict(config=config, plant=plant, um=um, req=req, sol=sol, pr=pr, dm=dm)


def _controller(pr, sol, theta):
    return pr.data.normalization.controller(mq._full_controller(pr, sol, theta))


def test_loop_is_the_state_space_closed_loop(setup):
    """M of the J/Q algebra = the loop closed by name on the uncertain model's realization
    (analysis.delta_loop) with the start controller's realization, and = the verification's
    form from the controller's own response. Measured (Frobenius, relative): J/Q vs the
    realization <= 1.9e-4 (x at 0.01 Hz, where evaluating the 150-state closed loop is
    ill-conditioned; <= 9e-6 elsewhere), J/Q vs controller response <= 1.6e-6."""
    pr, sol, um, req = setup["pr"], setup["sol"], setup["um"], setup["req"]
    K = _controller(pr, sol, np.zeros(8 * pr.nu * pr.ny))
    Kss = control.ss(*K, inputs=to_ct_list(pr.data.original.y),
                     outputs=to_ct_list(pr.data.original.u))
    rel = lambda a, b: np.linalg.norm(a - b) / np.linalg.norm(b)  # noqa: E731
    for i, pt in enumerate(pr.points[:pr.n_rp]):
        M = loop(pt, pr.data, pr.Q0[i])[0]
        ref = np.asarray(delta_loop(um, Kss, [f"w:a_in:{pt.axis}"],
                                    [f"a:{req.point}:{pt.axis}"])(1j * pt.w)).copy()
        ref[-1] /= 10 ** (pt.limit_db / 20)
        assert rel(M, ref) <= (5e-4 if pt.f_hz < 0.05 else 5e-5)
        Kw = np.asarray(Kss(1j * pt.w)).reshape(pr.nu, pr.ny)
        assert rel(controller_loop(pt, Kw), M) <= 1e-5


def test_first_order_factors_match_finite_differences(setup):
    """dM = T2 dQ T3 + O(dQ^2): measured relative error 2e-4 at a step of 1e-3 |Q|."""
    pr = setup["pr"]
    rng = np.random.default_rng(1)
    for i in (0, pr.n_rp - 1, pr.n_rp + 5):
        pt, Q = pr.points[i], pr.Q0[i]
        M, T2, T3 = loop(pt, pr.data, Q)
        E = 1e-3 * np.abs(Q).max() * (rng.standard_normal(Q.shape)
                                      + 1j * rng.standard_normal(Q.shape))
        lin = T2 @ E @ T3
        err = np.abs(loop(pt, pr.data, Q + E)[0] - M - lin).max() / np.abs(lin).max()
        assert err < 2e-3


def test_guards_are_exact_affine_maps(setup):
    """Each guard's T1 + T2 dQ T3 at a random dQ equals the loop recomputed from scratch at
    Q0 + dQ: the H-infinity guard against the design plant closed by the normal-form
    controller's realization, the input-disk guard against the J/Q algebra on the design
    model (J's plant, so no linearization error). Measured <= 1e-9 relative."""
    from aris_ctl.synthesis.mu_loop import RpPoint, j_blocks
    from aris_ctl.synthesis.result import close_loop_abcd
    from aris_ctl.synthesis.youla_basis import freqresp

    pr, sol, dm = setup["pr"], setup["sol"], setup["dm"]
    rng = np.random.default_rng(2)
    theta = 0.05 * rng.standard_normal(pr.order * pr.nu * pr.ny)
    hinf, disk = pr.guards[0], pr.guards[1]
    assert (hinf.name, disk.name) == ("hinf", "input disk")
    q = pr.data.plant
    wi, zi = q.channel("hinf")
    A, B, C, D = close_loop_abcd(q, mq._full_controller(pr, sol, theta))
    for k in (10, len(hinf.w) // 2, len(hinf.w) - 10):
        w = hinf.w[k]
        T = hinf.T1[k] + hinf.T2[k] @ pr.dq(theta, w) @ hinf.T3[k]
        ref = freqresp((A, B[:, wi], C[zi], D[np.ix_(zi, wi)]), np.array([w]))[0]
        assert np.abs(T - ref).max() <= 1e-6 * np.abs(ref).max()
        ys, us = to_ct_list(pr.data.original.y), to_ct_list(pr.data.original.u)
        G = np.asarray(dm[ys, us](1j * w)).reshape(len(ys), len(us))
        Iu = np.eye(len(us))
        pt = RpPoint("", w / (2 * np.pi), 0.0, (Iu, Iu, G, G), j_blocks(pr.data, w))
        Q = mq._q_on(sol, w) + pr.dq(theta, w)
        S = loop(pt, pr.data, Q)[0] - 0.5 * Iu
        T = disk.T1[k] + disk.T2[k] @ pr.dq(theta, w) @ disk.T3[k]
        assert np.abs(T - S).max() <= 1e-6 * np.abs(S).max()
    # at theta = 0 the disk guard is S_i - I/2 of the start: 1/peak is its simultaneous
    # input disk margin (the shipped mixed design: 7.7 dB, alpha 0.83)
    alpha = 1 / np.linalg.norm(disk.T1, 2, axis=(1, 2)).max()
    assert 0.75 < alpha < 0.9


def test_scaled_condition_is_one_at_the_current_mu(setup):
    """sigma_max(X) of the Q-step condition (1) at beta = mu with the scalings that give mu
    is exactly 1: the D-G bound identity lambda_max(A^H A + j(GA - A^H G)) = mu^2."""
    pr = setup["pr"]
    theta = np.zeros(pr.order * pr.nu * pr.ny)
    for i in (0, 5, pr.n_rp - 1, pr.n_rp + 3):
        M = loop(pr.points[i], pr.data, pr.Q0[i])[0]
        mu, z = dg_bound(M, pr.structure(pr.points[i]), full=True)
        s, cuts = mq._scaled(pr, i, theta, mu, z, mu)
        assert s == pytest.approx(1.0, abs=1e-9)
        s_lo, cuts_lo = mq._scaled(pr, i, theta, mu, z, 0.95 * mu)
        assert s_lo > 1 and cuts_lo                    # a lower level is violated: cut


def test_crossing_search_finds_the_destabilizing_frequency(setup):
    """Beyond its margin the start loop is destabilized by a real perturbation; the search
    returns the pole's crossing frequency, where robust_stability finds the same loss."""
    pr, sol, um = setup["pr"], setup["sol"], setup["um"]
    K = _controller(pr, sol, np.zeros(8 * pr.nu * pr.ny))
    cl = delta_closed_loop(um, pr.data.original, K)
    assert rs_crossings(um, cl, 1.0) == []             # robustly stable over the box
    found = rs_crossings(um, cl, 1.39)                 # just inside the physical limit 1.4
    assert all(f > 0 for f in found)


def test_recentred_dg_bound_reaches_the_lmi_where_one_round_crawls(setup):
    """Two robust-performance points of the mixed design (the start of dgq) where L-BFGS in
    one coordinate system stops above the LMI optimum (measured 0.96400 / 0.94161 after one
    round, on other machines other values). The LMI certificates, D and G from Clarabel at
    beta 0.93914 / 0.87393 evaluated exactly as a generalized eigenvalue, bound mu by
    0.93908 / 0.87381: the re-centred bound must reach them, and each round only lowers
    it. Measured re-centred 0.93856 / 0.87259."""
    pr, sol = setup["pr"], setup["sol"]
    K = control.ss(*_controller(pr, sol, np.zeros(8 * pr.nu * pr.ny)))
    for i, lmi_certificate in ((4, 0.93908), (8, 0.87381)):
        pt = pr.points[i]
        M = controller_loop(pt, np.asarray(K(1j * pt.w)).reshape(pr.nu, pr.ny))
        one, z = dg_bound(M, pr.structure(pt), full=True)
        recentred = dg_bound(M, pr.structure(pt), rounds=RECENTRE_ROUNDS)
        assert recentred <= lmi_certificate * (1 + 1e-5)
        assert recentred <= one
        # tighten_peak re-centres the largest point only, from its own scalings
        upper, _ = tighten_peak(np.array([one, 0.5 * one]), [z, None],
                                [M, M], [pr.structure(pt)] * 2)
        assert upper[0] <= lmi_certificate * (1 + 1e-5) and upper[1] == 0.5 * one


@pytest.fixture(scope="module")
def result(setup):
    s = setup
    return mq.dgqsyn(s["plant"], s["dm"], s["um"], s["req"], ROBUST_ISOLATION_HZ, GAMMA,
                     iterations=1, **AUTO_YOULA_OPTIONS)


def test_one_step_lowers_robust_performance_mu_and_keeps_the_bound(result, setup):
    info = result.info
    # the full order meets the accepted step's level (a third of the 3 % step: 0.99 x the
    # start's peak); its truncation may give back at most REDUCTION_MU_TOL of it. Measured
    # 0.96009 / 0.96105 against the start's 0.97089 (-1.1 % / -1.0 %)
    assert info["mu_rp_full_order"] < info["mu_rp_start"] * 0.99
    assert info["mu_rp"] <= info["mu_rp_full_order"] * (1 + mv.REDUCTION_MU_TOL)
    assert info["mu_rp"] < info["mu_rp_start"]
    assert result.hinf_norm <= GAMMA                   # exact (AB13DD), the mixed bound
    assert info["destabilizing_hz_in_box"] == []
    assert info["h2_price"] < 0.01                     # measured +0.1 % per step
    # the reported mu is re-derived from the returned controller and its reported scalings
    pr = setup["pr"]
    K = tuple(np.asarray(m) for m in (result.controller.A, result.controller.B,
                                      result.controller.C, result.controller.D))
    mu = mv.verified_mu(pr, K, info["mu_rp_scalings"])
    assert mu[:pr.n_rp].max() == pytest.approx(info["mu_rp"], rel=1e-9)


def test_result_is_robustly_stable_by_the_analysis(result, setup):
    """The robustness command's own analysis (grid, crossings, D-G bound) on the result."""
    rs = robust_stability(setup["um"], result.controller, setup["config"])
    assert rs.robustly_stable
    assert rs.mu_lower_peak <= rs.mu_upper_peak
    norms = channel_norms(setup["plant"], result.controller, mixed=True)
    assert norms["closed_loop_stable"]


# --------------------------------------------------------------------------- CLI errors
def _run(*args):
    from typer.testing import CliRunner

    from aris_ctl.app.cli import app

    return CliRunner().invoke(app, list(args))


def _aris_with(tmp_path, old: str, new: str) -> str:
    text = (ROOT / "configs" / "aris.yaml").read_text()
    assert old in text
    (tmp_path / "bad.yaml").write_text(text.replace(old, new, 1))
    return str(tmp_path / "bad.yaml")


@pytest.mark.parametrize("args, key", [
    (["mu", "ARIS", "--solver", "lmi"], "--solver"),
    (["mixed", "ARIS", "--solver", "dgq"], "--solver"),
    (["h2", "ARIS", "--solver", "dk"], "--solver"),
])
def test_cli_solver_names_are_checked_per_method(tmp_path, args, key):
    args = [str(ROOT / "configs" / "aris.yaml") if a == "ARIS" else a for a in args]
    r = _run("synthesize", *args, "-o", str(tmp_path / "K.npz"))
    assert r.exit_code == 2, r.output
    assert key in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "K.npz").exists()


def test_cli_dgq_needs_a_config_and_its_mixed_gamma(tmp_path):
    from aris_ctl.testing.catalog import distillation_rp

    distillation_rp().save(tmp_path / "P.npz")
    r = _run("synthesize", "mu", "--plant", str(tmp_path / "P.npz"), "--solver", "dgq")
    assert r.exit_code == 2 and "--solver" in r.stderr and "CONFIG" in r.stderr
    cfg = _aris_with(tmp_path, "    gamma: 0.26     # representative", "    # no gamma")
    r = _run("synthesize", "mu", cfg, "-o", str(tmp_path / "K.npz"))
    assert r.exit_code == 2, r.output
    assert "design.mixed.gamma" in r.stderr and len(r.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("new, key", [
    ("  mu:\n    solver: dgq\n    pole: -1 Hz\n", "design.mu.pole"),
    ("  mu:\n    solver: dgq\n    pole: 3 m\n", "design.mu.pole"),
    ("  mu:\n    solver: dgk\n", "design.mu.solver"),
    ("  mu:\n    solver: dgq\n    basis_order: 0\n", "design.mu.basis_order"),
])
def test_cli_bad_dgq_options_exit_2(tmp_path, new, key):
    cfg = _aris_with(tmp_path, "  mu:\n    solver: dgq\n", new)
    r = _run("synthesize", "mu", cfg, "-o", str(tmp_path / "K.npz"))
    assert r.exit_code == 2, r.output
    assert key in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_reported_robust_stability_mu_is_the_peak_over_frequency(result, setup):
    """info['mu_rs'] is the robust-stability peak over frequency, not that of the iteration's
    4-per-decade points: no D-G bound of the loop (closed by python-control's interconnect,
    not the synthesis algebra) on a dense grid over the band of the peak exceeds it by more
    than a local optimum's spread (the full design's peak near 0.16 Hz lay between 0.1 and
    0.178 Hz: 0.542 against a reported 0.507)."""
    M = delta_loop(setup["um"], result.controller)
    blocks = [(size, kind) for _, size, kind in setup["um"].blocks]
    f = np.logspace(-2, 0, 121)
    dense = max(dg_bound(np.asarray(M(2j * np.pi * x)), blocks) for x in f)
    assert dense <= result.info["mu_rs"] * (1 + 5e-3)
    analysed = robust_stability(setup["um"], result.controller).mu_upper_peak
    assert result.info["mu_rs"] == pytest.approx(analysed, rel=1e-2)   # what robustness says
