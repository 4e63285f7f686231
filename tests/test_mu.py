"""mu bounds against closed forms and textbook cases, and the robustness margin bracket."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from aris_ctl.analysis.mu import dg_lmi_bound
from aris_ctl.analysis.robustness import delta_loop, destabilizing_scale
from aris_ctl.design.uncertainty import UncertainModel
from aris_ctl.synthesis.dscales import (
    complex_lower_bound,
    dg_bound,
    mu_bounds,
    osborne_bound,
    real_scalar_lower_bound,
)

from .conftest import ROOT


def _gain_uncertain(plant: ct.StateSpace, h: float, name: str = "k") -> UncertainModel:
    """u_actual = (1 + h delta_i) u_i on every input of ``plant`` (one real scalar each)."""
    n_u, n_y = plant.ninputs, plant.noutputs
    A, B, C, D = plant.A, plant.B, plant.C, plant.D
    sys = ct.ss(A, np.hstack([B, h * B]), np.vstack([C, np.zeros((n_u, A.shape[0]))]),
                np.block([[D, h * D], [np.eye(n_u), np.zeros((n_u, n_u))]]),
                inputs=[f"u:coil{i + 1}" for i in range(n_u)] +
                       [f"w:delta:{name}{i}:0" for i in range(n_u)],
                outputs=[f"y:rel_pos:{'xyz'[i]}" for i in range(n_y)] +
                        [f"z:delta:{name}{i}:0" for i in range(n_u)])
    return UncertainModel(sys, [(f"{name}{i}", 1, "real") for i in range(n_u)])


def _static(gain: np.ndarray, n_u: int, n_y: int) -> ct.StateSpace:
    return ct.ss([], [], [], gain, inputs=[f"y:rel_pos:{'xyz'[i]}" for i in range(n_y)],
                 outputs=[f"u:coil{i + 1}" for i in range(n_u)])


def test_real_scalar_closed_form():
    """k0 (1 + delta) / (s + 1)^3 in unit negative feedback, k0 = 2: unstable for
    k0 (1 + delta) >= 8 (delta = 3, at w = sqrt 3) or <= -1 (delta = -1.5, at w = 0); a real
    scalar has mu = |M| where M(jw) is real and 0 elsewhere."""
    plant = ct.ss(ct.tf([2.0], [1, 3, 3, 1]))
    um = _gain_uncertain(plant, 1.0)
    K = _static(-np.eye(1), 1, 1)
    M = delta_loop(um, K)
    blocks = [(1, "real")]
    at = {0.0: 2 / 3, np.sqrt(3): 1 / 3}
    for w, exact in at.items():
        m = M(1j * w) if w else M(0)
        m = np.atleast_2d(m)
        assert real_scalar_lower_bound(m, blocks) == pytest.approx(exact, rel=1e-9)
        assert dg_bound(m, blocks) == pytest.approx(exact, rel=1e-6)
    # where M is complex the G scaling removes the bound (exact mu = 0), sigma does not
    m = np.atleast_2d(M(1j * 1.0))
    assert osborne_bound(m, blocks) > 0.1 and dg_bound(m, blocks) < 1e-2
    assert destabilizing_scale(um, K, {"k0": 1.0}, 5.0, tol=1e-6) == pytest.approx(3.0, rel=1e-5)
    assert destabilizing_scale(um, K, {"k0": -1.0}, 5.0, tol=1e-6) == pytest.approx(1.5, rel=1e-5)
    assert destabilizing_scale(um, K, {"k0": 1.0}, 2.9) is None


def _satellite(a: float = 10.0) -> ct.StateSpace:
    """Skogestad & Postlethwaite Example 3.12: the spinning satellite, K = I."""
    A = np.array([[0, a], [-a, 0]])
    C = np.array([[1, a], [-a, 1]])
    return ct.ss(A, np.eye(2), C, np.zeros((2, 2)))


def test_spinning_satellite_simultaneous_gains_destabilize():
    """Each loop alone tolerates any gain change in [0.1, 1.9] (loop-at-a-time margins look
    fine), but simultaneous real gain changes of about 10 % destabilize: mu ~ 10."""
    um = _gain_uncertain(_satellite(), 1.0)
    K = _static(-np.eye(2), 2, 2)
    for d in ({"k0": 1.0}, {"k0": -1.0}, {"k1": 1.0}, {"k1": -1.0}):
        assert destabilizing_scale(um, K, d, 0.9) is None
    k = destabilizing_scale(um, K, {"k0": 1.0, "k1": -1.0}, 0.9, tol=1e-6)
    assert k is not None and 0.09 < k < 0.11
    f = np.logspace(-4, 2, 121)
    upper, lower, _ = mu_bounds(delta_loop(um, K), [(1, "real"), (1, "real")], f)
    assert upper.max() >= (1 / k) * (1 - 1e-3)        # the margin 1/mu_upper <= k
    assert np.all(upper >= lower - 1e-12)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_local_dg_bound_is_valid_and_near_the_lmi(seed):
    """Random matrices with a mixed structure: lower <= LMI optimum <= local D-G <= Osborne."""
    rng = np.random.default_rng(seed)
    blocks = [(2, "real"), (1, "real"), (2, "complex")]
    m = rng.normal(size=(5, 5)) + 1j * rng.normal(size=(5, 5))
    lo = max(real_scalar_lower_bound(m, blocks), complex_lower_bound(m, blocks))
    lmi = dg_lmi_bound(m, blocks, rel_tol=1e-4)
    local = dg_bound(m, blocks)
    assert lo <= lmi * (1 + 1e-6)
    assert lmi * (1 - 2e-4) <= local <= osborne_bound(m, blocks) * (1 + 1e-9)
    assert local <= 1.2 * lmi


@pytest.fixture(scope="module")
def mim_h2(tmp_path_factory):
    from aris_ctl.app import pipeline

    out = tmp_path_factory.mktemp("mu") / "K.npz"
    pipeline.synthesize_and_save("h2", config_path=ROOT / "configs" / "mim.yaml", output=out)
    return out


def test_margin_brackets_the_destabilizing_scale_of_rebuilt_models(mim_h2):
    """A common force-constant scale in [1, 9] (centre 5, half-width 4): the mu margin
    [1/mu_upper, 1/mu_lower] brackets the smallest destabilizing scale, found here by
    bisection on models rebuilt from the scaled config (no LFT)."""
    from aris_ctl import load_config
    from aris_ctl.analysis.closed_loop import close_loop
    from aris_ctl.analysis.robustness import robust_stability
    from aris_ctl.config.sections.uncertainty import UncertaintySpec
    from aris_ctl.core.io import load_npz
    from aris_ctl.design.uncertainty import perturbed_model, uncertain_model

    config = load_config(ROOT / "configs" / "mim.yaml")
    spec = UncertaintySpec.model_validate({"source": "test", "force_constant": {"all": [1, 9]}})
    um = uncertain_model(config, spec)
    K = load_npz(mim_h2)
    res = robust_stability(um, K, config, f_hz=np.logspace(-2, 3, 61))

    def unstable(scale):
        model = perturbed_model(config, um.params, {"force_constant.all": scale})
        return np.linalg.eigvals(close_loop(model, K).A).real.max() >= 0

    lo, hi = 5.0, 9.0                       # stable at the centre, unstable at the top
    assert not unstable(lo) and unstable(hi)
    while hi - lo > 1e-4:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if unstable(mid) else (mid, hi)
    k_rebuild = (hi - 5.0) / 4.0
    assert res.margin_lower <= k_rebuild * (1 + 1e-3)
    assert k_rebuild <= res.margin_upper * (1 + 1e-3)
    assert res.destabilizing_verified
    assert res.destabilizing["force_constant.all"] == pytest.approx(hi, rel=2e-3)
    assert np.all(res.mu_upper >= res.mu_lower - 1e-12)


def test_robustness_cli(tmp_path, mim_h2):
    import json

    from typer.testing import CliRunner

    from aris_ctl.app.cli import app

    cfg = ROOT / "configs" / "mim.yaml"
    r = CliRunner().invoke(app, ["robustness", str(cfg), "--controller", str(mim_h2),
                                 "--json", "--no-performance", "-o", str(tmp_path / "rob")])
    assert r.exit_code in (0, 1), r.output
    data = json.loads(r.stdout)
    rs = data["robust_stability"]
    for key in ("mu_upper_peak", "mu_lower_peak", "frequency_hz", "margin_lower",
                "margin_upper", "destabilizing"):
        assert key in rs
    assert rs["mu_upper_peak"] >= rs["mu_lower_peak"]
    assert (r.exit_code == 0) == data["passed"] == (rs["margin_lower"] >= 1)
    assert (tmp_path / "rob" / "mu.png").stat().st_size > 0
    bare = tmp_path / "bare.yaml"
    text = cfg.read_text()
    bare.write_text(text[:text.index("\nuncertainty:")] + "\n")
    r = CliRunner().invoke(app, ["robustness", str(bare), "--controller", str(mim_h2)])
    assert r.exit_code == 2 and "uncertainty" in r.stderr


@pytest.mark.parametrize("scale_range, passes", [([0.8, 1.2], True), ([1.0, 10.0], False)])
def test_check_judges_robust_stability_when_required(tmp_path, mim_h2, scale_range, passes):
    """requirements.robustness.stability: a common force-constant scale up to 1.2 is proven
    safe; up to 10 it is not (the loop goes unstable between 7 and 9, see the bracket test)."""
    import yaml
    from typer.testing import CliRunner

    from aris_ctl.app.cli import app

    data = yaml.safe_load((ROOT / "configs" / "mim.yaml").read_text())
    data["uncertainty"] = {"source": "test", "force_constant": {"all": scale_range}}
    data["requirements"]["robustness"] = {"stability": True}
    cfg = tmp_path / "robust.yaml"
    cfg.write_text(yaml.safe_dump(data))
    r = CliRunner().invoke(app, ["check", str(cfg), "--controller", str(mim_h2)])
    assert (r.exit_code == 0) == passes, r.output
    if not passes:
        assert "robustness.stability" in r.output


def test_worst_case_transmissibility_bounds_hold_on_rebuilt_models(mim_h2):
    """Robust isolation at 1 Hz on z with a +-20 % common force-constant range: the lower
    bound is attained by a model rebuilt at the worst scales, and no rebuilt sample of the box
    exceeds the upper bound."""
    from aris_ctl import load_config
    from aris_ctl.analysis.closed_loop import close_loop
    from aris_ctl.analysis.robustness import worst_case_gain
    from aris_ctl.config.sections.uncertainty import UncertaintySpec
    from aris_ctl.core.io import load_npz
    from aris_ctl.design.uncertainty import perturbed_model, uncertain_model

    config = load_config(ROOT / "configs" / "mim.yaml")
    spec = UncertaintySpec.model_validate({"source": "test",
                                           "umbilical_stiffness": {"all": [0.5, 2.0]}})
    um = uncertain_model(config, spec)
    K = load_npz(mim_h2)
    wc = worst_case_gain(um, K, "E", "z", 0.1, -20.0)

    def gain_db(scales):
        cl = close_loop(perturbed_model(config, um.params, scales), K)
        t = cl[["a:E:z"], ["w:a_in:z"]](2j * np.pi * 0.1)
        return 20 * np.log10(abs(np.asarray(t).ravel()[0]))

    assert wc.nominal_db <= wc.lower_db + 1e-9 <= wc.upper_db + 1e-9
    # matrices agree to 1e-15; (jwI - A) at 0.1 Hz is ill-conditioned, hence 1e-3 dB
    assert gain_db(wc.worst) == pytest.approx(wc.lower_db, abs=1e-3)
    for s in np.linspace(0.5, 2.0, 7):
        assert gain_db({"umbilical_stiffness.all": s}) <= wc.upper_db + 1e-9


def test_unstable_centre_of_the_box_has_margin_zero(mim_h2):
    """A common stiffness scale in [0.5, 60]: the h2 loop is stable at the config's values
    (scale 1) but unstable at the box centre 30.25 (a pole near 1 Hz, checked here on a model
    rebuilt from the scaled config). The main loop theorem needs a stable centre, so the margin
    is 0, the centre is the verified destabilizing set and nothing claims robust stability
    (was: ZeroDivisionError from a destabilizing scale k = 0)."""
    import json

    from aris_ctl import load_config
    from aris_ctl.analysis.closed_loop import close_loop
    from aris_ctl.analysis.robustness import robust_stability
    from aris_ctl.config.sections.uncertainty import UncertaintySpec
    from aris_ctl.core.io import load_npz
    from aris_ctl.design.uncertainty import perturbed_model, uncertain_model

    config = load_config(ROOT / "configs" / "mim.yaml")
    spec = UncertaintySpec.model_validate({"source": "test",
                                           "umbilical_stiffness": {"all": [0.5, 60.0]}})
    um = uncertain_model(config, spec)
    K = load_npz(mim_h2)
    centre = perturbed_model(config, um.params, {"umbilical_stiffness.all": 30.25})
    assert np.linalg.eigvals(close_loop(centre, K).A).real.max() > 0
    res = robust_stability(um, K, config, f_hz=np.logspace(-2, 2, 21))
    assert not res.robustly_stable
    assert res.margin_lower == 0.0 and res.margin_upper == 0.0
    assert res.destabilizing == {"umbilical_stiffness.all": 30.25} and res.destabilizing_verified
    data = json.loads(json.dumps(res.to_dict()), parse_constant=lambda c: 1 / 0)  # strict JSON
    assert data["mu_upper_peak"] is None and "centre" in data["destabilizing_reason"]
    assert len(data["f_hz"]) == len(data["mu_upper"]) == len(data["mu_lower"]) == 21


def test_robustness_json_has_the_curves_and_says_why_no_set_was_found(mim_h2):
    """The shipped MIM section and h2 design: no destabilizing real set in the box; the JSON
    says why and holds the bounds per frequency (lower <= upper at each), in strict JSON."""
    import json

    from typer.testing import CliRunner

    from aris_ctl.app.cli import app

    r = CliRunner().invoke(app, ["robustness", str(ROOT / "configs" / "mim.yaml"),
                                 "--controller", str(mim_h2), "--json", "--no-performance"])
    assert r.exit_code == 0, r.output
    rs = json.loads(r.stdout, parse_constant=lambda c: 1 / 0)["robust_stability"]
    assert rs["destabilizing"] == {} and "trial directions" in rs["destabilizing_reason"]
    up, low = np.array(rs["mu_upper"]), np.array(rs["mu_lower"])
    assert len(rs["f_hz"]) == up.size == low.size >= 61
    assert np.all(low <= up) and up.max() == rs["mu_upper_peak"]
    assert rs["f_hz"][int(np.argmax(up))] == rs["frequency_hz"]


def test_check_of_a_discrete_controller_never_passes_robustness_unjudged(tmp_path, mim_h2):
    """requirements.robustness.stability with a discrete controller: the mu analysis is of the
    continuous loop, so check must not pass the requirement by leaving it out (it did: 27
    rows, no robustness.stability, exit 0 even with a box whose centre is unstable)."""
    import yaml
    from typer.testing import CliRunner

    from aris_ctl.app.cli import app

    out = tmp_path / "flight"
    r = CliRunner().invoke(app, ["export", str(mim_h2), "-o", str(out), "--config",
                                 str(ROOT / "configs" / "mim.yaml")])
    assert r.exit_code == 0, r.output
    data = yaml.safe_load((ROOT / "configs" / "mim.yaml").read_text())
    data["requirements"]["robustness"] = {"stability": True}
    cfg = tmp_path / "robust.yaml"
    cfg.write_text(yaml.safe_dump(data))
    r = CliRunner().invoke(app, ["check", str(cfg), "--controller", str(out / "K_d.npz")])
    assert r.exit_code == 1, r.output
    assert "FAIL robustness.stability" in r.output and "discrete" in r.output
