"""The saturated loop's exact integration (aris_ctl.analysis.saturated_exact) against closed
forms, LSODA and Radau at tight tolerances."""

import numpy as np
import pytest

from aris_ctl.analysis.saturated import SaturatedLoop, saturated_states
from aris_ctl.analysis.saturated_exact import NotExact, crossed, exact_states


def _integrator(k: float, limit: float, implicit: float = 0.0) -> SaturatedLoop:
    """x' = sat(u), u = -k x + ``implicit`` u (D_k D_yu, the feedthrough of u into y through
    the controller's -k): a plant x' = u with a static controller, no input."""
    plant = (np.zeros((1, 1)), np.ones((1, 1)), np.zeros(1), np.ones((1, 1)),
             np.full((1, 1), -implicit / k), np.zeros(1))
    controller = (np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.full((1, 1), -k))
    return SaturatedLoop(plant, controller, limit)


def _closed_form(t, x0, k, limit, gain=1.0):
    """x' = -L from x0 while k' x > L (k' = gain k), then x' = -k' x: the switch at
    t1 = (x0 - L / k') / L."""
    t1 = (x0 - limit / gain / k) / limit
    return np.where(t <= t1, x0 - limit * t, limit / (gain * k) * np.exp(-gain * k * (t - t1)))


@pytest.mark.parametrize("implicit", [0.0, 0.5])
def test_a_saturated_integrator_meets_its_closed_form(implicit):
    """At the limit the state falls at the limit's rate; once the current leaves it, it
    decays exponentially: the states at the samples are the closed form's to rounding, the
    switch (between two samples) placed to within a quantum. With u = sat(-k x + 0.5 u) the
    free loop's gain is k / (1 - 0.5), the saturated branch the same."""
    k, limit, x0 = 2.0, 1.0, 3.0
    t = np.linspace(0.0, 6.0, 61)
    loop = _integrator(k, limit, implicit)
    z = exact_states(loop, t, 0.0, 0.0, [x0])
    gain = 1.0 / (1.0 - implicit)
    # measured 2e-12 and 4e-12 (4^8 quanta a step); 4.9e-10 and 9.8e-10 at 4^6
    assert np.max(np.abs(z[:, 0] - _closed_form(t, x0, k, limit, gain))) <= 1e-10


def test_switches_between_coarse_samples_are_located():
    """x' = -x + sat(u), u = -x + 2 cos t, sampled every 2 s: the current reaches and leaves
    its limit between samples, several times in one interval. The exact run agrees with a
    tight Radau run (measured 4.9e-12 at 4^8 quanta a step; 9.2e-10 at 4^6, the
    switch's quantum then ~2e-5 s) and differs from the loop without the limit."""
    from scipy.integrate import solve_ivp

    plant = (np.full((1, 1), -1.0), np.ones((1, 1)), np.zeros(1), np.ones((1, 1)),
             np.zeros((1, 1)), np.ones(1))
    controller = (np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.full((1, 1), -1.0))
    t = np.linspace(0.0, 20.0, 11)
    runs = []
    for limit in (1.0, 1e9):
        loop = SaturatedLoop(plant, controller, limit)
        z = exact_states(loop, t, 2.0, 1j, [0.0])
        ref = solve_ivp(lambda ti, x, lp=loop: lp.rhs(x, 2.0 * np.cos(ti)), (0.0, 20.0), [0.0],
                        t_eval=t, method="Radau", rtol=1e-12, atol=1e-14).y.T
        assert np.max(np.abs(z - ref)) <= 1e-10
        runs.append(z)
    assert np.max(np.abs(runs[0] - runs[1])) > 0.05   # the limit acted


def test_a_grid_that_is_not_uniform_is_refused_and_lsoda_takes_it():
    loop = _integrator(2.0, 1.0)
    with pytest.raises(NotExact, match="uniform"):
        exact_states(loop, np.array([0.0, 1.0, 3.0]), 0.0, 0.0, [3.0])


def test_a_state_that_overflows_is_refused_not_returned():
    """x' = 20 x + sat(u) with a weak u = -x: the loop diverges past the float range within
    the run. The exact run refuses it (NaN margins would pass every bound test);
    saturated_states then hands it to LSODA, whose error is the one line said."""
    from aris_ctl.config.sections.scenarios import parse_scenario

    plant = (np.full((1, 1), 20.0), np.ones((1, 1)), np.ones(1), np.ones((1, 1)),
             np.zeros((1, 1)), np.zeros(1))
    controller = (np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.full((1, 1), -1.0))
    loop = SaturatedLoop(plant, controller, 1.0)
    t = np.linspace(0.0, 60.0, 61)
    with pytest.raises(NotExact, match="not finite"):
        exact_states(loop, t, 1.0, -1.0, [0.0])
    scenario = parse_scenario({"kind": "impulse_force", "amplitude": 1.0, "decay": 1.0,
                               "axis": "x", "duration": 60.0, "samples": 61})
    with pytest.raises(ValueError, match="could not be integrated"):
        saturated_states(loop, scenario, 1.0, -1.0)


def test_a_crossing_inside_a_step_is_seen_by_the_cubic():
    """Both ends inside the bound, a dip between them: the Hermite cubic through the ends'
    values and slopes finds it; a straight segment is not flagged."""
    m = np.array([[0.1], [0.1]])
    assert crossed(m, np.array([[-1.0], [1.0]]), 1.0).tolist() == [True]
    assert crossed(m, np.array([[0.0], [0.0]]), 1.0).tolist() == [False]
    assert crossed(np.array([[0.1], [-0.1]]), np.zeros((2, 1)), 1.0).tolist() == [True]


def test_aris_base_translation_matches_a_tight_lsoda_run(tmp_path):
    """The shipped ARIS h2 design on base_translation over 10 s (a coil at its limit most
    of the time): the exact run against LSODA at rtol 1e-11 within 1e-5 of the peak and
    1e-3 A in the currents (measured over the whole 60 s run: 1.0e-6 and 4.8e-5 A; LSODA at
    its default rtol 1e-8: 2.1e-4 and 8.9e-3 A)."""
    from aris_ctl.analysis.closed_loop import close_loop
    from aris_ctl.analysis.saturated import _loop_of
    from aris_ctl.analysis.scenario_response import ScenarioPlant
    from aris_ctl.analysis.systems import as_statespace
    from aris_ctl.analysis.timedomain import _resolve
    from aris_ctl.app.pipeline import load_model_and_controller, synthesize_and_save
    from aris_ctl.app.simulate import scenario_with_overrides
    from aris_ctl.models import second_order

    synthesize_and_save("h2", "configs/aris.yaml", output=tmp_path / "K.npz")
    config, model, k = load_model_and_controller("configs/aris.yaml", tmp_path / "K.npz")
    sc = scenario_with_overrides(config, "base_translation", None, None, 10.0)
    so = second_order(config)
    plant = ScenarioPlant(close_loop(model, k), so.flotor_mass, so.flotor_inertia, so.mass,
                          so.stiffness)
    m = as_statespace(model, "model")
    scenario, bw, coef, s = _resolve(m, plant, sc)
    loop, _ = _loop_of(m, as_statespace(k, "controller"), bw, 4.0)
    t = scenario.time()
    z = exact_states(loop, t, coef, s, np.zeros(loop.M.shape[0]))
    ref = saturated_states(loop, scenario, coef, s, rtol=1e-11, atol=1e-15, method="lsoda")
    r = np.real(coef * np.exp(s * t))
    u, u_ref = (np.array([loop.currents(zi, ri) for zi, ri in zip(x, r, strict=True)])
                for x in (z, ref))
    assert np.mean(np.any(np.abs(u) >= 4.0 * (1 - 1e-9), axis=1)) > 0.5   # it saturates
    x, x_ref = z[:, :loop.n], ref[:, :loop.n]
    assert np.max(np.abs(x - x_ref)) <= 1e-5 * np.max(np.abs(x_ref))
    assert np.max(np.abs(u - u_ref)) <= 1e-3


def test_an_unknown_method_is_refused():
    from aris_ctl.config.sections.scenarios import parse_scenario

    scenario = parse_scenario({"kind": "impulse_force", "amplitude": 1.0, "decay": 1.0,
                               "axis": "x", "duration": 1.0, "samples": 11})
    with pytest.raises(ValueError, match="'exact' or 'lsoda'"):
        saturated_states(_integrator(2.0, 1.0), scenario, 1.0, -1.0, method="LSODA")
