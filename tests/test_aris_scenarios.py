"""Scenarios (simulation: key) and the closed-form linear response."""

from __future__ import annotations

import numpy as np
import pytest

from aris_ctl.analysis.scenario_response import exponential_response, plant_for, run_linear_scenario
from aris_ctl.config import load_config
from aris_ctl.config.sections.scenarios import parse_scenario, scenario_of
from aris_ctl.core.signals import to_ct

from .conftest import ROOT


@pytest.fixture(scope="module")
def aris_config():
    return load_config(ROOT / "configs" / "aris.yaml")


def test_scenario_units_follow_the_config():
    s = parse_scenario({"kind": "base_translation", "amplitude": 0.25 / 12,
                        "frequency": "0.1 Hz", "duration": 10, "axis": [0, 2, 0]}, units="us")
    assert s.amplitude == pytest.approx(0.00635, rel=1e-12)
    assert s.frequency == pytest.approx(2 * np.pi * 0.1, rel=1e-12)
    assert s.axis == [0.0, 1.0, 0.0]
    moment = parse_scenario({"kind": "sine_moment", "amplitude": 0.09, "frequency_ratio": 1,
                             "duration": 1}, units="us")
    assert moment.amplitude == pytest.approx(0.09 * 1.3558179483314004, rel=1e-12)


def test_named_scenarios_and_overrides(aris_config):
    cfg = aris_config.model_copy(update={"simulation": {"scenarios": {
        "kick": {"kind": "impulse_force", "amplitude": 10, "duration": 5, "axis": "x"},
        "shake": {"kind": "base_rotation", "amplitude": "1 mrad", "frequency_ratio": 2,
                  "duration": 30}}}})
    assert scenario_of(cfg, "shake").amplitude == pytest.approx(1e-3)
    s = scenario_of(cfg, "shake", frequency=3.0, duration=None)
    assert s.frequency == 3.0 and s.frequency_ratio is None and s.duration == 30


def test_exponential_response_matches_time_stepping(aris_config):
    # The closed form against python-control's forced_response on a fine grid.
    import control as ct

    scenario = parse_scenario({"kind": "sine_force", "amplitude": 20.0, "frequency": 2.0,
                               "duration": 20.0, "samples": 20001, "axis": [1, 1, 0]})
    plant = plant_for(aris_config)
    result = run_linear_scenario(plant, scenario)
    sys = plant.system.to_control()
    stepped = ct.forced_response(sys, result.time, result.inputs.T)
    out = [list(sys.output_labels).index(to_ct(f"x.x_a.{a}")) for a in "xyz"]
    reference = stepped.outputs[out].T
    assert np.max(np.abs(result.displacement - reference)) <= 1e-5 * np.max(np.abs(reference))
    assert np.all(result.displacement[0] == pytest.approx(0.0, abs=1e-15))


def test_run_linear_scenario_outputs(aris_config):
    scenario = parse_scenario({"kind": "base_translation", "amplitude": 1e-3,
                               "frequency_ratio": 1.0, "duration": 10.0, "samples": 501})
    result = run_linear_scenario(aris_config, scenario)
    assert result.time.shape == (501,) and result.displacement.shape == (501, 3)
    assert result.rotation.shape == (501, 3) and result.acceleration.shape == (501, 3)
    assert result.outputs.shape[0] == 501 and len(result.output_names) == result.outputs.shape[1]
    assert result.natural_frequency > 0 and result.scenario.frequency == pytest.approx(
        result.natural_frequency)
    np.testing.assert_allclose(result.response, result.displacement[:, 1])


def test_undamped_resonance_steady_is_refused_from_rest_grows():
    a = np.array([[0.0, 1.0], [-1.0, 0.0]])
    from aris_ctl.core.errors import ConfigError

    with pytest.raises(ConfigError, match="undamped pole"):
        exponential_response(a, np.array([0.0, 1.0]), np.eye(2), np.zeros(2),
                             np.linspace(0, 1, 3), -1j, 1j, steady=True)
    # x'' + x = sin t from rest: x = (sin t - t cos t) / 2, x' = t sin t / 2 (secular growth)
    t = np.linspace(0.0, 30.0, 3001)
    y = exponential_response(a, np.array([0.0, 1.0]), np.eye(2), np.zeros(2), t, -1j, 1j)
    exact = np.column_stack([(np.sin(t) - t * np.cos(t)) / 2, t * np.sin(t) / 2])
    assert np.abs(y - exact).max() <= 1e-12 * np.abs(exact).max()


def test_frequency_ratio_refers_to_a_mode_not_the_rayleigh_quotient(aris_config):
    from aris_ctl.analysis.scenario_response import axis_natural_frequency
    from aris_ctl.models import second_order

    so = second_order(aris_config)
    modes = np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(so.mass, so.stiffness)).real))
    e = np.array([0.0, 1.0, 0.0, 0, 0, 0])
    rayleigh = np.sqrt(e @ so.stiffness @ e / (e @ so.mass @ e))
    assert np.min(np.abs(modes - rayleigh)) > 0.1  # the old choice was between two modes
    w = axis_natural_frequency(so.mass, so.stiffness, [0, 1, 0], False)
    assert np.min(np.abs(modes - w)) <= 1e-9 * w  # the default is one of the modes
    for k in range(1, 7):  # mode: N picks the N-th in ascending order
        assert axis_natural_frequency(so.mass, so.stiffness, [0, 1, 0], False, k) == \
            pytest.approx(modes[k - 1], rel=1e-9)
    run = run_linear_scenario(aris_config, parse_scenario(
        {"kind": "sine_force", "amplitude": 1.0, "frequency_ratio": 1.0, "mode": 3, "axis": "y",
         "duration": 5.0, "samples": 51}))
    assert run.scenario.frequency == pytest.approx(modes[2], rel=1e-9)


def test_a_sine_is_sampled_at_least_ten_times_a_period():
    """The samples rise to 10 a period of a known sine (an override of '20 Hz' over 60 s drew
    an aliased curve from 3001 samples and read its peak between the crests), up to 100001;
    beyond, the scenario is refused with the numbers; a frequency ratio is resolved likewise
    once the mode is known."""
    from aris_ctl.core.errors import ConfigError

    base = {"kind": "sine_force", "amplitude": 1.0, "duration": 60.0, "samples": 3001}
    assert parse_scenario({**base, "frequency": "0.5 Hz"}).samples == 3001   # 100 a period
    assert parse_scenario({**base, "frequency": "20 Hz"}).samples == 12001
    with pytest.raises(ConfigError, match=r"1e\+09 Hz over 60 s is 6e\+10 periods"):
        parse_scenario({**base, "frequency": "1e9 Hz"})
    assert parse_scenario({**base, "frequency": "1e9 Hz", "duration": 1e-6,
                           "samples": 20001}).samples == 20001   # set by hand: kept
    ratio = parse_scenario({**base, "frequency_ratio": 2.0})
    assert ratio.absolute(2 * np.pi * 10.0).samples == 12001      # 20 Hz once resolved
    with pytest.raises(ConfigError, match="periods"):
        ratio.absolute(2 * np.pi * 1e6)


def test_an_impulse_is_sampled_ten_times_per_two_pi_over_its_decay():
    """An impulse A e^{-dt} gets SAMPLES_PER_PERIOD samples per 2 pi / d as a sine per
    period: on configs/mim.yaml (2 N, decay 100 1/s, 2001 samples over 40 s) the closed-loop
    current peak read from the grid was 0.1919 A against 0.1963 A resolved (2.2 % low, a
    current limit judged on it); over --duration '1e7 s' the impulse fell between the first
    two samples (peak 5e-21 m for 1.6 mm) -- now refused with the numbers."""
    from aris_ctl.core.errors import ConfigError

    base = {"kind": "impulse_force", "amplitude": 1.0, "decay": 100.0, "duration": 40.0,
            "samples": 2001}
    s = parse_scenario(base)
    assert s.samples == int(np.ceil(10 * 100.0 * 40.0 / (2 * np.pi))) + 1 == 6368
    assert np.diff(s.time())[0] <= 2 * np.pi / 100.0 / 10
    assert parse_scenario({**base, "decay": 1.0}).samples == 2001          # already resolved
    with pytest.raises(ConfigError, match=r"impulse decaying at 100 1/s over 1e\+07 s"):
        parse_scenario({**base, "duration": 1e7})
    # the linear response on the raised grid against a 10x finer one: the peak acceleration
    # of the impulse (at t = 0) and the peak displacement agree
    cfg = load_config(ROOT / "configs" / "mim.yaml")
    fine = parse_scenario({**base, "samples": 10 * (s.samples - 1) + 1})
    a, b = run_linear_scenario(cfg, s), run_linear_scenario(cfg, fine)
    assert np.abs(a.response).max() == pytest.approx(np.abs(b.response).max(), rel=1e-4)
