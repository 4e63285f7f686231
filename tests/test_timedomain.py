"""Closed-loop scenario runs: exact linear response vs an independent ODE integration."""

import numpy as np
import pytest

from aris_ctl.analysis.closed_loop import close_loop
from aris_ctl.analysis.saturated import saturated_run
from aris_ctl.analysis.scenario_response import ScenarioPlant
from aris_ctl.analysis.timedomain import closed_loop_run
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


def _implicit_setup(ka_over_mass=0.5):
    """The PD loop with acceleration feedback: the accelerometer sees the coils (D_yu) and the
    controller feeds it through (D_k), so the currents are implicit (||D_k D_yu|| = 0.5)."""
    mass, inertia, fn = 20.0, 0.6, 0.05
    model = sdof_isolator(mass=mass, inertia=inertia, fn_hz=fn, zeta=0.05)
    wn = 2 * np.pi * 0.1
    k = pd_controller(kp=mass * wn**2, kd=2 * 0.7 * mass * wn, ka=ka_over_mass * mass,
                      kr=inertia * wn**2, krd=2 * 0.7 * inertia * wn)
    w0 = 2 * np.pi * fn
    m_gen = np.diag([mass] * 3 + [inertia] * 3)
    plant = ScenarioPlant(close_loop(model, k), mass, inertia * np.eye(3), m_gen, m_gen * w0**2)
    return model, k, plant


def test_implicit_currents_with_an_inactive_limit_match_the_linear_loop():
    model, k, plant = _implicit_setup()
    sc = parse_scenario({"kind": "impulse_force", "amplitude": 5.0, "decay": 10.0, "axis": "y",
                         "duration": 30.0, "samples": 601})
    exact = closed_loop_run(plant.system, plant, sc)
    ode = saturated_run(model, k, plant, sc, limit=1e9)
    scale = np.max(np.abs(exact.displacement))
    assert np.max(np.abs(ode.displacement - exact.displacement)) <= 1e-6 * scale
    assert ode.peak_current == pytest.approx(exact.peak_current, rel=1e-5)


@pytest.mark.parametrize("limit", [1e9, 0.3, 1e-6])   # no coil, some coils, every coil limited
def test_the_jacobian_is_the_derivative_of_the_right_hand_side(limit):
    """The exact Jacobian LSODA is given equals central differences of the right-hand side,
    on the implicit loop (D_k D_yu != 0), at states where no current is near its limit."""
    from aris_ctl.analysis.saturated import _loop_of
    from aris_ctl.analysis.systems import as_statespace

    model, k, _ = _implicit_setup()
    m, kk = as_statespace(model, "model"), as_statespace(k, "controller")
    bw = np.zeros(m.ninputs)
    bw[list(m.input_labels).index("w:a_d:y")] = 1.0
    loop, _ = _loop_of(m, kk, bw, limit)
    rng = np.random.default_rng(3)
    checked = 0
    for _ in range(40):
        z, r = rng.normal(scale=0.05, size=loop.M.shape[0]), float(rng.normal())
        u = loop.currents(z, r)
        demand = loop.Kz @ z + r * loop.kw + loop.ku @ u   # the currents before the clip
        if np.min(np.abs(np.abs(demand) - limit)) < 1e-3 * limit:   # a coil at its switch
            continue
        h = 1e-7
        fd = np.column_stack([(loop.rhs(z + h * e, r) - loop.rhs(z - h * e, r)) / (2 * h)
                              for e in np.eye(z.size)])
        jac = loop.jacobian(z, r)
        assert np.max(np.abs(fd - jac)) <= 1e-6 * np.max(np.abs(jac))
        checked += 1
        saturated = int(np.sum(np.abs(u) >= limit))
    assert checked >= 10
    if limit == 1e-6:
        assert saturated == u.size
    if limit == 1e9:
        assert saturated == 0


def _rescaled(k, scales):
    """The same controller in the state basis x_k = T x_new, T = diag(scales)."""
    import control

    t = np.diag(scales)
    ti = np.diag(1.0 / np.asarray(scales))
    return control.ss(ti @ k.A @ t, ti @ k.B, k.C @ t, k.D, inputs=k.input_labels,
                      outputs=k.output_labels)


@pytest.mark.parametrize("limit", [1e9, 0.05])
def test_a_badly_scaled_controller_realization_gives_the_same_run(limit):
    """The controller states' tolerance is norm-wise (saturated.loop_atol): in a realization
    whose states span eight decades the run is the same, to the integration's accuracy, and
    with an inactive limit the exact linear response."""
    model, k, plant = _implicit_setup()
    sc = parse_scenario({"kind": "impulse_force", "amplitude": 5.0, "decay": 10.0, "axis": "y",
                         "duration": 30.0, "samples": 601})
    scaled = _rescaled(k, np.logspace(-5, 3, k.nstates))
    a, b = (saturated_run(model, c, plant, sc, limit=limit) for c in (k, scaled))
    for field in ("displacement", "rotation", "currents"):
        x, y = getattr(a, field), getattr(b, field)
        assert np.max(np.abs(x - y)) <= 1e-6 * np.max(np.abs(y))
    if limit == 1e9:
        exact = closed_loop_run(plant.system, plant, sc)
        scale = np.max(np.abs(exact.displacement))
        assert np.max(np.abs(b.displacement - exact.displacement)) <= 1e-6 * scale
    else:
        assert a.saturated_fraction > 0


def test_loop_atol_is_normwise_on_the_controller_states():
    from aris_ctl.analysis.saturated import CONTROLLER_ATOL, _loop_of, loop_atol
    from aris_ctl.analysis.systems import as_statespace

    model, k, _ = _implicit_setup()
    m, kk = as_statespace(model, "model"), as_statespace(k, "controller")
    loop, _ = _loop_of(m, kk, np.zeros(m.ninputs), 1.0)
    z = np.zeros((3, loop.M.shape[0]))
    z[1, loop.n + 2], z[2, 0] = -40.0, 1e6   # the plant's states do not scale it
    atol = loop_atol(loop, z, 1e-8, 1e-12)
    assert np.all(atol[:loop.n] == 1e-12)
    assert np.allclose(atol[loop.n:], CONTROLLER_ATOL * 1e-8 * 40.0, rtol=1e-15)
    assert np.all(loop_atol(loop, 0 * z, 1e-8, 1e-12) == 1e-12)   # never below atol


def test_an_unstable_unsaturated_loop_keeps_the_componentwise_tolerance():
    """With the feedback's sign flipped the unsaturated loop diverges: its states give no scale
    (they would loosen the controller's tolerance without bound), the limits hold the
    saturated run, and every state keeps ``atol``."""
    import control

    from aris_ctl.analysis.saturated import _loop_of, loop_atol, unsaturated_states
    from aris_ctl.analysis.systems import as_statespace

    model, k, _ = _setup()
    flipped = control.ss(k.A, k.B, -k.C, -k.D, inputs=k.input_labels,
                         outputs=k.output_labels)
    m, kk = as_statespace(model, "model"), as_statespace(flipped, "controller")
    bw = np.zeros(m.ninputs)
    bw[list(m.input_labels).index("w:a_d:y")] = 1.0
    loop, _ = _loop_of(m, kk, bw, 0.05)
    sc = parse_scenario({"kind": "impulse_force", "amplitude": 5.0, "decay": 10.0, "axis": "y",
                         "duration": 30.0, "samples": 601})
    assert unsaturated_states(loop, sc, 1.0, -10.0) is None
    assert np.all(loop_atol(loop, None, 1e-8, 1e-12) == 1e-12)
    stable, _ = _loop_of(m, as_statespace(k, "controller"), bw, 0.05)
    assert unsaturated_states(stable, sc, 1.0, -10.0) is not None


@pytest.mark.parametrize("implicit", [False, True])
def test_a_switching_run_matches_a_tight_independent_integration(implicit):
    """With the currents switching at their limit the run (odeint's LSODA with the exact
    Jacobian, :func:`~aris_ctl.analysis.saturated.saturated_states`) agrees with Radau at
    rtol 1e-11 driven by solve_ivp on the same right-hand side, with no Jacobian given: the
    driver, the Jacobian and the tolerances are checked at once."""
    from scipy.integrate import solve_ivp

    from aris_ctl.analysis.saturated import _loop_of, saturated_states
    from aris_ctl.analysis.systems import as_statespace
    from aris_ctl.analysis.timedomain import _resolve

    model, k, plant = _implicit_setup() if implicit else _setup()
    sc = parse_scenario({"kind": "impulse_force", "amplitude": 5.0, "decay": 10.0,
                         "axis": "y", "duration": 30.0, "samples": 601})
    m, kk = as_statespace(model, "model"), as_statespace(k, "controller")
    scenario, bw, coef, s = _resolve(m, plant, sc)
    limit = 0.05
    loop, _ = _loop_of(m, kk, bw, limit)
    assert loop.implicit == implicit
    t = scenario.time()
    z = saturated_states(loop, scenario, coef, s)
    ref = solve_ivp(lambda ti, x: loop.rhs(x, float(np.real(coef * np.exp(s * ti)))),
                    (t[0], t[-1]), np.zeros(loop.M.shape[0]), t_eval=t, method="Radau",
                    rtol=1e-11, atol=1e-14).y.T
    u = np.array([loop.currents(zi, float(np.real(coef * np.exp(s * ti))))
                  for zi, ti in zip(z, t, strict=True)])
    assert np.mean(np.any(np.abs(u) >= limit * (1 - 1e-9), axis=1)) > 0.05   # it switches
    x, x_ref = z[:, :loop.n], ref[:, :loop.n]
    # measured 2.4e-7 and 1.7e-7 of the peak at the loop's rtol 1e-8
    assert np.max(np.abs(x - x_ref)) <= 2e-6 * np.max(np.abs(x_ref))
