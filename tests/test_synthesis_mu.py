"""mu synthesis by D-K iteration: the distillation column of Skogestad & Postlethwaite
(sec. 8.12.4), the D-scale fit, basis-independent checks of the closed loop, CLI errors.

Known answers (S&P Table 8.2 / dkpy's doctest of the same plant): the gamma-optimal
H-infinity controller has mu_RP = 1.18; D-K with 4th-order D fits reaches 1.03 (dkpy, 3
iterations; the book reports 0.974 with MATLAB's fits).
"""

from __future__ import annotations

import json
from pathlib import Path

import control
import numpy as np
import pytest
from typer.testing import CliRunner

from aris_ctl.analysis.mu import dg_lmi_bound
from aris_ctl.app.cli import app
from aris_ctl.synthesis.hinf import hinfsyn
from aris_ctl.synthesis.mu import MuStructure, complex_mu, dksyn, verify_mu
from aris_ctl.synthesis.mu_fit import fit_scaling, freqresp, scaled_plant
from aris_ctl.synthesis.result import close_loop_abcd
from aris_ctl.testing.catalog import distillation_rp

from .conftest import ROOT

ST = MuStructure([(1, "complex"), (1, "complex")], 2, 2)
F_HZ = np.logspace(-4, 2, 60) / (2 * np.pi)     # 1e-4 .. 1e2 rad/s


@pytest.fixture(scope="module")
def dk():
    return dksyn(distillation_rp(), ST, iterations=4, order=4, f_hz=F_HZ)


def test_first_step_is_the_hinf_optimum_with_the_book_value(dk):
    p = distillation_rp()
    step0 = dk.steps[0]
    assert step0.gamma == pytest.approx(hinfsyn(p, tol=1e-3).gamma, rel=1e-12)  # measured 0
    # S&P Table 8.2: 1.1818; measured 1.17967 (-2.1e-3: the peak between the 60 grid points)
    assert step0.mu_peak == pytest.approx(1.18, abs=0.01)
    assert step0.mu_peak <= step0.gamma * (1 + 1e-3)            # mu <= H-inf norm (D = I)


def test_dk_improves_mu_over_hinf(dk):
    assert dk.best >= 1
    best = dk.steps[dk.best].mu_peak
    assert best < 0.9 * dk.steps[0].mu_peak
    # dkpy's doctest: 1.03 (two digits); measured 1.03487
    assert best == pytest.approx(1.03, abs=0.02)
    # the scaled H-infinity norm bounds mu of that K step (fits are exact up to fit error);
    # measured mu / gamma - 1 <= -4.7e-7, the bound held to the gamma tolerance 1e-3
    for s in dk.steps[1:]:
        assert s.mu_peak <= s.gamma * (1 + 1e-3)


def test_verified_mu_is_recomputed_independently(dk):
    """Closed loop rebuilt from K and the plant, mu by the analysis' D-G bound and by the
    LMI at the peak: both agree with the iteration's bound."""
    p = distillation_rp()
    upper, lower = verify_mu(p, ST, dk.controller, F_HZ, budget=len(F_HZ))
    assert upper.max() == pytest.approx(dk.mu.max(), rel=5e-3)  # measured 4.2e-4
    assert np.all(lower <= upper * (1 + 1e-9))
    k = int(np.argmax(dk.mu))
    M = freqresp(close_loop_abcd(p, dk.controller), np.array([2 * np.pi * F_HZ[k]]))[:, :, 0]
    lmi = dg_lmi_bound(ST.pad(M), ST.complex_blocks(), rel_tol=1e-4)
    assert lmi == pytest.approx(dk.mu[k], rel=3e-4)  # measured 2.1e-5 (LMI rel_tol 1e-4)
    # the unscaled H-infinity controller does worse on the same independent bound
    k0 = hinfsyn(p, tol=1e-3).controller
    assert verify_mu(p, ST, k0, F_HZ, budget=len(F_HZ))[0].max() > 1.1 * upper.max()


def test_complex_mu_matches_the_lmi_on_random_matrices():
    rng = np.random.default_rng(7)
    st = MuStructure([(1, "complex"), (2, "complex"), (1, "complex")], 2, 3)
    M = rng.standard_normal((6, 7, 3)) + 1j * rng.standard_normal((6, 7, 3))
    mu, d = complex_mu(M, st)
    for k in range(3):
        lmi = dg_lmi_bound(st.pad(M[:, :, k]), st.complex_blocks(), rel_tol=1e-5)
        assert mu[k] == pytest.approx(lmi, rel=6e-5)  # measured 5.2e-6 (LMI rel_tol 1e-5)
        # mu is the sigma_max of the scaled matrix with the returned scalings
        s = np.concatenate([np.repeat(d[:, k], [1, 2, 1]), np.ones(3)])
        Ms = st.pad(M[:, :, k])
        assert np.linalg.svd(s[:, None] * Ms / s[None, :], compute_uv=False)[0] == \
            pytest.approx(mu[k], rel=1e-9)


def test_fit_recovers_a_known_scaling():
    true = control.ss(control.zpk([-0.3, -20.0], [-2.0, -5.0], 4.0))
    w = np.logspace(-3, 3, 80)
    d = np.abs(freqresp((true.A, true.B, true.C, true.D), w)[0, 0])
    fit, err = fit_scaling(w, d, 2)
    assert err < 2e-3            # log10 magnitude: 0.5 %
    A, B, C, D = (np.asarray(m) for m in (fit.A, fit.B, fit.C, fit.D))
    assert np.all(np.linalg.eigvals(A).real < 0)                       # stable
    assert np.all(np.linalg.eigvals(A - B @ C / D[0, 0]).real < 0)     # minimum phase


def test_fit_of_the_iteration_scalings(dk):
    """The D data of the best iterate, fitted at order 4, within 0.1 decade where mu is
    within 10 % of its peak (where the fit matters; the iteration weights it so)."""
    w = 2 * np.pi * F_HZ
    near = dk.mu >= 0.9 * dk.mu.max()
    weight = (dk.mu / dk.mu.max()) ** 4
    for i in range(dk.scalings.shape[0]):
        fit, _ = fit_scaling(w, dk.scalings[i], 4, weight)
        mag = np.abs(freqresp((fit.A, fit.B, fit.C, fit.D), w)[0, 0])
        assert np.max(np.abs(np.log10(mag / dk.scalings[i]))[near]) < 0.1


def test_scaled_plant_is_d_f_dinv():
    """F_l(D P D^-1, K) = D F_l(P, K) D^-1 at any frequency (scales on the uncertainty
    channels only)."""
    p = distillation_rp()
    fits = [control.ss(control.zpk([-1.0], [-3.0], 2.0)), control.ss(control.tf([0.5], [1]))]
    ps = scaled_plant(p, ST, fits)
    K = hinfsyn(p, tol=1e-3).controller
    w = np.array([0.05, 1.3])
    M = freqresp(close_loop_abcd(p, K), w)
    Ms = freqresp(close_loop_abcd(ps, K), w)
    for k, wk in enumerate(w):
        d = [complex(f(1j * wk)) for f in fits]
        D = np.diag(d + [1.0, 1.0])
        assert np.allclose(Ms[:, :, k], D @ M[:, :, k] @ np.linalg.inv(D), atol=1e-9)


def test_structure_checks_the_plant():
    from aris_ctl.core.errors import SynthesisError

    with pytest.raises(SynthesisError, match="uncertainty first"):
        dksyn(distillation_rp(), MuStructure([(1, "complex")], 2, 2))


# --------------------------------------------------------------------------- CLI
def run(*args):
    return CliRunner().invoke(app, list(args))


def test_cli_mu_on_a_plant_file(tmp_path):
    """synthesize mu --plant: structure and options travel in the plant's meta."""
    p = distillation_rp()
    meta = {"mu_structure": {"blocks": [[1, "complex"], [1, "complex"]], "n_perf_z": 2,
                             "n_perf_w": 2},
            "mu": {"iterations": 3, "order": 4, "frequencies": 40, "f_min": 1e-4,
                   "f_max": 1e2}}
    p.save(tmp_path / "P.npz", meta=meta)
    r = run("synthesize", "mu", "--plant", str(tmp_path / "P.npz"), "-o",
            str(tmp_path / "K.npz"), "--json")
    assert r.exit_code == 0, r.output
    s = json.loads(r.stdout)
    assert s["method"] == "mu" and s["closed_loop_stable"]
    assert s["mu_complex_peak"] < 1.1       # plain H-infinity: 1.18
    assert s["mu_verified_upper"] == pytest.approx(s["mu_complex_peak"], rel=0.01)
    assert s["mu_verified_lower"] <= s["mu_verified_upper"]
    # no start given: the best iterate is a K step, and the summary says why D-K stopped
    assert s["best_is_start"] is False and s["best_iteration"] >= 1
    assert s["dk_stop"].startswith(("no improvement", "iteration limit", "K step"))


def _aris_with(tmp_path, old: str, new: str, base=None):
    text = (ROOT / "configs" / "aris.yaml" if base is None else Path(base)).read_text()
    assert old in text
    (tmp_path / "bad.yaml").write_text(text.replace(old, new, 1))
    return str(tmp_path / "bad.yaml")


MU = "  mu:\n    solver: dgq\n    order: 2\n"


@pytest.mark.parametrize("new, key", [
    ("  mu:\n    order: -1\n", "design.mu.order"),
    ("  mu:\n    sweeps: 3\n    order: 2\n", "design.mu.sweeps"),
    ("  mu:\n    f_min: 10 Hz\n    f_max: 1 Hz\n    order: 2\n", "design.mu.f_max"),
])
def test_cli_bad_mu_config_exits_2(tmp_path, new, key):
    r = run("synthesize", "mu", _aris_with(tmp_path, MU, new), "-o", str(tmp_path / "K.npz"))
    assert r.exit_code == 2, r.output
    assert key in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_cli_mu_performance_prefix_must_match(tmp_path):
    """The D-K problem's performance channels (the dgq solver, the shipped default, has its
    own: the isolation requirement)."""
    cfg = _aris_with(tmp_path, "    performance: {inputs: [w.a_in, w.n], outputs: []}\n",
                     "    performance: {inputs: [w.nothing], outputs: []}\n")
    cfg = _aris_with(tmp_path, MU, "  mu:\n    solver: dk\n    order: 2\n", base=cfg)
    r = run("synthesize", "mu", cfg, "-o", str(tmp_path / "K.npz"))
    assert r.exit_code == 2 and "design.mu.performance.inputs" in r.stderr
    assert "w.nothing" in r.stderr


def test_cli_mu_needs_an_uncertainty_section_and_no_gamma(tmp_path):
    text = (ROOT / "configs" / "aris.yaml").read_text()
    (tmp_path / "none.yaml").write_text(text[:text.index("\nuncertainty:\n")] + "\n")
    r = run("synthesize", "mu", str(tmp_path / "none.yaml"), "-o", str(tmp_path / "K.npz"))
    assert r.exit_code == 2 and "needs an uncertainty: section" in r.stderr
    r = run("synthesize", "mu", str(ROOT / "configs" / "aris.yaml"), "--gamma", "2")
    assert r.exit_code == 2 and "--gamma" in r.stderr


def test_a_given_start_is_iterate_zero_and_never_beaten_by_the_result(dk):
    """A start controller is iterate 0: D-K returns it when no K step beats it (measured on
    ARIS: the first scaled K steps from a good start reached complex mu 707 and 148 before
    converging, and the old iteration returned mu 157 against the start's 3.29), and the
    iteration goes on past K steps that are worse than the start."""
    p = distillation_rp()
    good = dk.controller                     # mu 1.035: better than any step from a poor start
    res = dksyn(p, ST, iterations=3, order=4, f_hz=F_HZ, start=good)
    start_mu = complex_mu(freqresp(close_loop_abcd(p, good), 2 * np.pi * F_HZ), ST)[0].max()
    assert res.steps[0].mu_peak == pytest.approx(start_mu, rel=1e-12)
    assert res.steps[res.best].mu_peak <= start_mu * (1 + 1e-12)
    assert res.mu.max() == pytest.approx(res.steps[res.best].mu_peak, rel=1e-12)
    # the returned controller's mu is that of its own closed loop (recomputed, not carried)
    again = complex_mu(freqresp(close_loop_abcd(p, res.controller), 2 * np.pi * F_HZ), ST)[0]
    assert again.max() == pytest.approx(res.mu.max(), rel=1e-6)
    # a poor start (the unscaled H-infinity controller, mu 1.18) is improved on
    k0 = hinfsyn(p, tol=1e-3).controller
    poor = dksyn(p, ST, iterations=4, order=4, f_hz=F_HZ,
                 start=(k0.A, k0.B, k0.C, k0.D))
    assert poor.best >= 1 and poor.steps[poor.best].mu_peak < 0.9 * poor.steps[0].mu_peak


def test_verified_peak_is_not_the_grid_peak():
    """The reported mu_verified_upper bounds mu between the grid points too: on a coarse D-step
    grid (one point per decade) no D-G bound of the result on a dense grid exceeds it by more
    than the bound's own spread (was: the grid maximum; the shipped MIM dk design reported
    3.419 where the D-G bound reaches 3.484 between two of its 40 points)."""
    from aris_ctl.synthesis.mu import musyn_structured

    p = distillation_rp()
    coarse = np.logspace(-4, 2, 7) / (2 * np.pi)
    res = musyn_structured(p, ST, iterations=2, order=2, f_hz=coarse)
    dense = np.logspace(-4, 2, 241) / (2 * np.pi)
    upper = verify_mu(p, ST, tuple(np.asarray(m) for m in (res.controller.A, res.controller.B,
                                                           res.controller.C, res.controller.D)),
                      dense, budget=len(dense))[0]
    assert upper.max() <= res.info["mu_verified_upper"] * (1 + 2e-3)
