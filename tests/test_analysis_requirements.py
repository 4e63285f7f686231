"""Requirement curves, one-third-octave bands, environment and budgets."""

import numpy as np
import pytest

from aris_ctl.analysis.bands import band_grid, band_rms, third_octave_bands
from aris_ctl.analysis.budgets import budgets
from aris_ctl.analysis.check import run_check
from aris_ctl.analysis.closed_loop import close_loop
from aris_ctl.analysis.environment import environment_psd, representative_band_rms
from aris_ctl.config.sections.environment import UG, parse_environment
from aris_ctl.config.sections.requirements import parse_requirements
from aris_ctl.core.errors import ConfigError
from aris_ctl.testing.examples import pd_controller, sdof_isolator, zero_controller

G0 = 9.80665


def test_isolation_curve_20db_per_decade():
    req = parse_requirements(None).isolation
    assert req.slope_db_per_decade == pytest.approx(20.0)
    got = req.limit_db([0.01, 0.1, 1.0, 10.0])
    np.testing.assert_allclose(got, [0, -20, -40, -60], atol=1e-9)
    assert np.isnan(req.limit_db(0.005)) and np.isnan(req.limit_db(11.0))  # stated 0.01-10 Hz
    wide = parse_requirements({"isolation": {"f_max": "300 Hz"}}).isolation
    np.testing.assert_allclose(wide.limit_db([100.0, 300.0]), [-60, -60])
    assert np.isnan(wide.limit_db(400.0))


def test_iss_curve_levels():
    req = parse_requirements(None).iss_vibratory
    got = req.limit_rms([0.01, 0.05, 0.1, 1.0, 10.0, 100.0, 250.0]) / (1e-6 * G0)
    np.testing.assert_allclose(got, [1.8, 1.8, 1.8, 18, 180, 1800, 1800])
    vehicle = parse_requirements({"iss_vibratory": {"level_ug": 1.6}}).iss_vibratory
    assert vehicle.limit_rms(10.0) / (1e-6 * G0) == pytest.approx(160.0)


def test_bad_requirement_keys_have_paths():
    with pytest.raises(ConfigError) as err:
        parse_requirements({"isolation": {"corner": "-1 Hz"}})
    assert err.value.path == "requirements.isolation.corner"
    with pytest.raises(ConfigError) as err:
        parse_requirements({"budgets": {"rattlespace": "2 kg"}})
    assert err.value.path == "requirements.budgets.rattlespace"
    with pytest.raises(ConfigError) as err:
        parse_environment({"band_rms_ug": {"centers_hz": [1, 2], "x": [1.0]}})
    assert err.value.path.startswith("disturbances.environment")


def test_third_octave_bands_against_iec61260():
    # IEC 61260-1:2014 base 10: f_m = 1000 * 10^(x/10), edges f_m * 10^(+-1/20); Annex E
    # nominal midband frequencies 1000, 1250, 1600, 2000, 2500, 3150, 4000, 5000, 6300, 8000
    b = third_octave_bands(900.0, 9000.0)
    assert b.nominal[:10] == ("1000", "1250", "1600", "2000", "2500", "3150", "4000", "5000",
                              "6300", "8000")
    np.testing.assert_allclose(b.center[:4], [1000.0, 1258.925, 1584.893, 1995.262], rtol=1e-6)
    np.testing.assert_allclose([b.lower[0], b.upper[0]], [891.2509, 1122.0185], rtol=1e-6)
    np.testing.assert_allclose(b.upper[:-1], b.lower[1:], rtol=1e-12)  # contiguous
    iss = third_octave_bands(0.01, 300.0)
    assert len(iss) == 46 and iss.nominal[0] == "0.01" and iss.nominal[-1] == "315"
    for f in (0.1, 1.0, 10.0, 100.0):  # the requirement corners are exact base-10 centers
        assert np.min(np.abs(iss.center / f - 1)) < 1e-12
    base2 = third_octave_bands(900.0, 1100.0, base=2)
    np.testing.assert_allclose(base2.center[0], 1000.0)
    np.testing.assert_allclose(base2.upper[0] / base2.lower[0], 2 ** (1 / 3))


def test_band_rms_of_flat_psd_is_analytic():
    b = third_octave_bands(0.01, 300.0)
    f = band_grid(b)
    g0 = 3e-7
    np.testing.assert_allclose(band_rms(f, np.full_like(f, g0), b),
                               np.sqrt(g0 * (b.upper - b.lower)), rtol=1e-12)
    # a PSD rising as f: int_lo^hi a f df = a (hi^2 - lo^2)/2, trapezoid exact for linear
    # (edge samples sit 1e-6 inside the band: relative error ~1e-6)
    np.testing.assert_allclose(band_rms(f, 2.0 * f, b), np.sqrt(b.upper**2 - b.lower**2),
                               rtol=1e-5)


def test_representative_environment_round_trips_its_bands():
    env = environment_psd(parse_environment(None))
    b = third_octave_bands(0.01, 300.0)
    f = band_grid(b)
    centers, levels = representative_band_rms()
    np.testing.assert_allclose(band_rms(f, env.at(f, "z"), b) / UG, levels, rtol=1e-9)
    assert "representative" in env.source and "NOT measured" in env.source


def test_white_noise_sdof_displacement_rms_is_analytic():
    # x'' + 2 z wn x' + wn^2 x = -a_in, one-sided PSD G0: var = G0 / (8 z wn^3)
    # (Crandall & Mark, Random Vibration in Mechanical Systems, 1963, eq. 2.53)
    fn, zeta, g0_g2 = 1.0, 0.05, 1e-8
    model = sdof_isolator(fn_hz=fn, zeta=zeta)
    cl = close_loop(model, zero_controller(model))
    env = environment_psd(parse_environment(
        {"psd_g2_per_hz": {"frequency_hz": [1e-4, 1e4], "all": [g0_g2, g0_g2]}}))
    b = budgets(cl, env)
    wn, g0 = 2 * np.pi * fn, g0_g2 * G0**2
    expected = np.sqrt(g0 / (8 * zeta * wn**3))
    for item in b.displacement:
        assert item.rms == pytest.approx(expected, rel=1e-3)
        assert item.peak == pytest.approx(3 * expected, rel=1e-3)
    # flotor acceleration (base-excited SDOF): var = G0 pi fn (1 + 4 z^2) / (4 z)
    acc = np.sqrt(g0 * np.pi * fn * (1 + 4 * zeta**2) / (4 * zeta))
    assert b.acceleration[0].rms == pytest.approx(acc, rel=2e-3)


def test_current_budget_of_static_gain():
    # u = -(kp/kf) x  =>  rms(u) = kp/kf * rms(x)
    fn, zeta, kp, kf = 1.0, 0.2, 5.0, 2.0
    model = sdof_isolator(fn_hz=fn, zeta=zeta, force_constant=kf)
    cl = close_loop(model, pd_controller(kp, 0.0, force_constant=kf))
    env = environment_psd(parse_environment(
        {"psd_g2_per_hz": {"frequency_hz": [1e-4, 1e4], "all": [1e-8, 1e-8]}}))
    b = budgets(cl, env)
    assert b.current[0].rms == pytest.approx(kp / kf * b.displacement[0].rms, rel=1e-6)


def _good_controller():
    wn = 2 * np.pi * 0.003
    return pd_controller(kp=20 * wn**2, kd=2 * 0.7 * 20 * wn, kr=0.6 * wn**2,
                         krd=2 * 0.7 * 0.6 * wn)


def test_check_passes_a_soft_isolator_and_flags_a_destabilizing_one():
    model = sdof_isolator(fn_hz=0.001, zeta=0.0)
    # The toy PD controller feeds acceleration through statically (no roll-off), so its
    # output disk margin is 0.33 dB at infinite frequency: margins are loosened explicitly
    # here to test the other requirements (test_margin_gate covers margins).
    cfg = {"budgets": {"rattlespace": "5 cm", "current_limit": "3 A"},
           "margins": {"enabled": False, "loosened": True}}
    good = run_check(_cfg(cfg), model, _good_controller())
    assert good.stable and good.exit_code == 0, good.failure_lines()
    names = {r.name for r in good.requirements}
    assert {"stability", "isolation.x", "iss_vibratory.z", "budget.rel_disp.x",
            "budget.current.coil1"} <= names
    # positive position feedback: negative stiffness -> unstable
    bad = run_check(_cfg(cfg), model, pd_controller(kp=-100.0, kd=0.0))
    assert not bad.stable and bad.exit_code == 1 and bad.max_real_pole > 0
    assert bad.failure_lines()[0].startswith("FAIL stability")
    payload = bad.to_dict()
    assert set(payload) >= {"stable", "max_real_pole", "requirements"}
    assert {"name", "passed", "worst_margin_db", "where"} <= set(payload["requirements"][0])


def test_check_reports_iss_band_failure_with_band():
    model = sdof_isolator(fn_hz=0.5, zeta=0.05)  # stiff passive mount: amplifies ~0.5 Hz
    result = run_check(None, model, zero_controller(model))
    fails = [r for r in result.failures() if r.name.startswith("iss_vibratory")]
    assert fails and "band" in fails[0].where and fails[0].worst_margin_db < 0


class _cfg:
    """A minimal stand-in for a config object (requirements + disturbances)."""

    def __init__(self, requirements, disturbances=None):
        self.requirements = requirements
        self.disturbances = disturbances or {}
        self.units = "si"
        self.name = "test"


@pytest.mark.parametrize("section, weaker", [
    ("isolation", {"enabled": False}), ("isolation", {"axes": ["x", "y"]}),
    ("isolation", {"corner": "0.05 Hz"}), ("isolation", {"end": "30 Hz", "f_max": "30 Hz"}),
    ("isolation", {"f_max": "5 Hz", "end": "5 Hz"}), ("isolation", {"attenuation_db": 40}),
    ("isolation", {"margin_db": -3}),
    ("iss_vibratory", {"enabled": False}), ("iss_vibratory", {"level_ug": 50}),
    ("iss_vibratory", {"axes": ["z"]}),
    ("iss_vibratory", {"f_max": "100 Hz", "knee_high": "50 Hz"}),
    ("iss_vibratory", {"knee_low": "0.05 Hz"}), ("iss_vibratory", {"margin_db": -1}),
    ("budgets", {"enabled": False}), ("budgets", {"sigma": 1}),
    ("time_domain", {"enabled": False}),
])
def test_loosening_any_default_requirement_needs_the_flag(section, weaker):
    """Every requirement, not only the margins: a weaker value is refused (naming the key and
    the value) unless ``loosened: true``, and then every row of it says LOOSENED."""
    with pytest.raises(ConfigError, match=rf"requirements\.{section}: .*loosen.*"
                                          rf"requirements\.{section}\.loosened: true"):
        parse_requirements({section: weaker})
    req = getattr(parse_requirements({section: {**weaker, "loosened": True}}), section)
    assert req.loosened_keys()


@pytest.mark.parametrize("section, stricter", [
    ("isolation", {"attenuation_db": 80, "f_max": "300 Hz"}), ("isolation", {"margin_db": 3}),
    ("iss_vibratory", {"level_ug": 1.6}), ("iss_vibratory", {"knee_low": "0.2 Hz"}),
    ("budgets", {"sigma": 4, "rattlespace": "1 cm"}), ("time_domain", {"scenarios": ["a"]}),
])
def test_tightening_needs_no_flag(section, stricter):
    assert getattr(parse_requirements({section: stricter}), section).loosened_keys() == []


def test_a_loosened_requirement_is_marked_on_its_rows():
    model = sdof_isolator(fn_hz=0.001, zeta=0.0)
    cfg = {"isolation": {"axes": ["x", "y"], "loosened": True},
           "margins": {"enabled": False, "loosened": True}}
    rows = [r for r in run_check(_cfg(cfg), model, _good_controller()).requirements
            if r.name.startswith("isolation")]
    assert [r.name for r in rows] == ["isolation.x", "isolation.y"]
    assert all("LOOSENED by the config: requirements.isolation: axes" in r.detail for r in rows)
