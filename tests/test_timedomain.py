"""Closed-loop scenario runs: exact linear response vs an independent ODE integration."""

import numpy as np
import pytest

from aris_ctl.analysis.closed_loop import close_loop
from aris_ctl.analysis.scenario_response import ScenarioPlant
from aris_ctl.analysis.timedomain import closed_loop_run, saturated_run
from aris_ctl.config.sections.scenarios import parse_scenario
from aris_ctl.testing.examples import pd_controller, sdof_isolator


def _setup():
    mass, inertia, fn = 20.0, 0.6, 0.05
    model = sdof_isolator(mass=mass, inertia=inertia, fn_hz=fn, zeta=0.05)
    wn = 2 * np.pi * 0.1
    k = pd_controller(kp=mass * wn**2, kd=2 * 0.7 * mass * wn, kr=inertia * wn**2,
                      krd=2 * 0.7 * inertia * wn)
    k = k[list(k.output_labels), [n for n in k.input_labels if not n.startswith("y:acc")]]
    w0 = 2 * np.pi * fn
    m_gen = np.diag([mass] * 3 + [inertia] * 3)
    plant = ScenarioPlant(close_loop(model, k), mass, inertia * np.eye(3), m_gen, m_gen * w0**2)
    return model, k, plant


@pytest.mark.parametrize("raw", [
    {"kind": "impulse_force", "amplitude": 5.0, "decay": 10.0, "axis": "y", "duration": 30.0,
     "samples": 601},
    {"kind": "impulse_base", "amplitude": 9.8e-3, "decay": 10.0, "axis": "x", "duration": 30.0,
     "samples": 601},
    # start: steady -- the saturated run started from rest (a 30 % transient on quasi_steady
    # of configs/mim.yaml with no current near the limit)
    {"kind": "base_translation", "amplitude": 1e-3, "frequency": 0.5, "axis": "x",
     "duration": 30.0, "samples": 601, "start": "steady"},
])
def test_linear_run_matches_ode_with_an_inactive_limit(raw):
    model, k, plant = _setup()
    sc = parse_scenario(raw)
    exact = closed_loop_run(plant.system, plant, sc)
    ode = saturated_run(model, k, plant, sc, limit=1e9)
    assert ode.saturated_fraction == 0.0
    scale = np.max(np.abs(exact.displacement))
    assert np.max(np.abs(ode.displacement - exact.displacement)) <= 1e-6 * scale
    assert ode.peak_current == pytest.approx(exact.peak_current, rel=1e-5)


def test_active_limit_clips_and_changes_the_response():
    model, k, plant = _setup()
    sc = parse_scenario({"kind": "impulse_force", "amplitude": 5.0, "decay": 10.0, "axis": "y",
                         "duration": 30.0, "samples": 601})
    exact = closed_loop_run(plant.system, plant, sc, current_limit=0.05)
    clipped = saturated_run(model, k, plant, sc, limit=0.05)
    assert exact.peak_current > 0.05 and exact.saturated_fraction > 0
    assert clipped.peak_current == pytest.approx(0.05, rel=1e-12)
    assert clipped.peak_displacement > exact.peak_displacement  # less authority: more motion


def test_steady_start_is_the_particular_solution():
    model, k, plant = _setup()
    raw = {"kind": "base_translation", "amplitude": 1e-3, "frequency": 0.5, "axis": "x",
           "duration": 200.0, "samples": 2001}
    steady = closed_loop_run(plant.system, plant, parse_scenario({**raw, "start": "steady"}))
    rest = closed_loop_run(plant.system, plant, parse_scenario(raw))
    # once the start-up transient has decayed the two runs coincide
    late = steady.time > 150
    assert np.allclose(rest.displacement[late], steady.displacement[late], atol=1e-9)
    # steady state is a pure sinusoid: the peak equals the amplitude of the closed-loop gain
    from aris_ctl.analysis.freqresp import response
    w = 0.5
    g = response(plant.system, ["y:rel_pos:x"], ["w:a_in:x"], [w / (2 * np.pi)])[0, 0, 0]
    assert steady.peak_displacement == pytest.approx(abs(g) * 1e-3 * w**2, rel=1e-3)
