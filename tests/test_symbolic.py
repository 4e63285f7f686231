"""sympy KanesMethod derivation (aris_ctl.models.symbolic) against the fast numeric build.

(a) Linearizer vs numeric build (MIM config; random 3-umbilical config with coupled K, C);
(b) nonlinear vs linear time responses, error ~ amplitude^2;
(c) single umbilical at the mass center: sqrt(k/m), sqrt(k_r/J) (MIM seed closed form);
(d) nonlinear equilibrium under a bias vs K^-1 f_bias.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from aris_ctl.config import parse_config
from aris_ctl.models.mim import mim_second_order
from aris_ctl.models.symbolic import derive
from aris_ctl.models.symbolic_model import bare_assemblies, symbolic_second_order
from aris_ctl.simulation.nonlinear import NonlinearModel, simulate_linear, simulate_nonlinear

from .conftest import ROOT, single_umbilical_config

FIELDS = ("mass", "damping", "stiffness", "forcing", "bias")


def _max_rel(a, b) -> float:
    scale = max(np.abs(a).max(), 1e-300)
    return float(np.abs(a - b).max() / scale)


def _spd(rng, n, scale):
    a = rng.normal(size=(n, n))
    return (scale * (a @ a.T + n * np.eye(n))).tolist()


def random_config(seed=3, n_umbilicals=3, bias=True):
    """Off-center mass center and attachment points, rotated frames, full coupled K and C."""
    rng = np.random.default_rng(seed)
    # a random second-moment tensor S (SPD) and the inertia of that body, tr(S) 1 - S: the
    # principal moments then obey the triangle inequality, as a rigid body's must (an SPD
    # matrix alone need not: the loader refuses such an inertia)
    second_moment = np.array(_spd(rng, 3, 0.05))
    inertia = np.trace(second_moment) * np.eye(3) - second_moment
    umbilicals = []
    for j in range(n_umbilicals):
        umbilicals.append({
            "name": f"u{j}", "flotor_point": rng.uniform(-0.3, 0.3, 3).tolist(),
            "frame": Rotation.random(random_state=seed + j).as_matrix().tolist(),
            "stiffness": _spd(rng, 6, 2.0), "damping": _spd(rng, 6, 0.1),
            "bias_force": (rng.normal(size=3) * 0.02 * bias).tolist(),
            "bias_moment": (rng.normal(size=3) * 0.002 * bias).tolist()})
    actuators = []
    for i in range(2):
        d = rng.normal(size=3)
        actuators.append({"name": f"coil{i + 1}", "location": rng.uniform(-0.2, 0.2, 3).tolist(),
                          "current_direction": (d / np.linalg.norm(d)).tolist(),
                          "coil_length": 5.0, "flux_density": rng.normal(size=3).tolist()})
    return parse_config({
        "name": "random", "system": "mim",
        "flotor": {"mass": 15.0, "inertia": inertia.tolist(),
                   "mass_center": rng.uniform(-0.05, 0.05, 3).tolist()},
        "umbilicals": umbilicals, "actuators": actuators, "actuators_underactuated": True,
        "sensors": {"acceleration_point": [0.05, -0.02, 0.1]}})


def _compare(config, full=False) -> dict:
    a, b = mim_second_order(config), symbolic_second_order(config, full)
    assert a.input_names == b.input_names
    return {f: _max_rel(getattr(a, f), getattr(b, f)) for f in FIELDS}


@pytest.mark.slow
def test_linearizer_matches_numeric_build_mim(mim_config):
    errors = _compare(mim_config)
    assert max(errors.values()) <= 1e-9, errors


@pytest.mark.slow
def test_full_linearizer_matches_numeric_build_mim(mim_config):
    # Umbilical law substituted symbolically, everything through sympy's Linearizer.
    errors = _compare(mim_config, full=True)
    assert max(errors.values()) <= 1e-9, errors


@pytest.mark.slow
def test_linearizer_matches_numeric_build_random_three_umbilicals():
    for bias_mode in ("shift", "input"):
        data = random_config()
        cfg = data.model_copy(update={"model": data.model.model_copy(update={"bias": bias_mode})})
        errors = _compare(cfg)
        assert max(errors.values()) <= 1e-9, (bias_mode, errors)
    m = symbolic_second_order(random_config()).mass
    assert np.allclose(m, m.T) and np.linalg.eigvalsh(m).min() > 0


def test_body_angles_map_to_theta_identity():
    # d theta / d(body-123 angles) = I at the reference: rho = [q1..q3, q4..q6] to first order.
    np.testing.assert_allclose(derive(1, 0).theta_jacobian, np.eye(3), atol=1e-15)


def test_single_umbilical_natural_frequencies_from_linearizer():
    k, kr, m, j = 437.8170881161911, 40.67453844994202, 811.4210033086741, 226.15043378167763
    cfg = parse_config(single_umbilical_config(k_t=(k,) * 3, k_r=(kr,) * 3, mass=m,
                                               inertia=(j,) * 3))
    model = symbolic_second_order(cfg)
    wn = np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(model.mass, model.stiffness)).real))
    np.testing.assert_allclose(wn, np.sort([np.sqrt(kr / j)] * 3 + [np.sqrt(k / m)] * 3),
                               rtol=1e-9)


def _unbiased(config):
    raw = config.model_dump()
    for u in raw["umbilicals"]:
        u["bias_force"], u["bias_moment"] = [0.0] * 3, [0.0] * 3
    return parse_config(raw)


def _response_errors(config, amp, t_end=12.0):
    """Nonlinear minus linear, sine disturbances and a smooth moment pulse of size ``amp``."""
    def inputs(t):
        pulse = np.exp(-((t - 1.0) / 0.3) ** 2)
        return {"w.a_d.x": amp * np.sin(1.3 * t), "w.a_d.z": 0.5 * amp * np.cos(0.9 * t),
                "w.alpha_d.y": 3 * amp * pulse, "w.alpha_in.z": amp * np.sin(2.1 * t),
                "w.a_in.y": 0.3 * amp * np.sin(0.5 * t)}

    t = np.linspace(0.0, t_end, 241)
    nl = simulate_nonlinear(config, inputs, (0.0, t_end), t)
    li = simulate_linear(config, inputs, (0.0, t_end), t)
    out = {}
    for key in ("dp", "theta", "velocity", "omega", "accel"):
        a, b = getattr(nl, key), getattr(li, key)
        out[key] = (np.abs(a - b).max(), np.abs(b).max())
    return out


@pytest.mark.slow
def test_nonlinear_matches_linear_at_small_amplitude_and_error_is_quadratic(mim_config):
    cfg = _unbiased(mim_config)
    small, large = _response_errors(cfg, 1e-4), _response_errors(cfg, 1e-3)
    for key in small:
        err_s, peak_s = small[key]
        err_l, peak_l = large[key]
        assert err_s <= 1e-3 * peak_s, (key, err_s, peak_s)  # linear to first order
        ratio = err_l / err_s  # 100 for a genuine second-order nonlinearity
        assert 50 < ratio < 200, (key, ratio)


def test_nonlinear_at_rest_stays_at_rest(mim_config):
    cfg = _unbiased(mim_config)
    res = simulate_nonlinear(cfg, lambda t: {}, (0.0, 1.0), np.linspace(0, 1, 5))
    assert np.abs(res.dp).max() < 1e-14 and np.abs(res.accel).max() < 1e-14


@pytest.mark.parametrize("kind, amplitude", [("base_translation", 0.01),
                                              ("sine_force", 0.02), ("base_rotation", 1e-3)])
def test_nonlinear_steady_start_matches_linear_steady_state(mim_config, kind, amplitude):
    """``start: steady`` (quasi_steady): the nonlinear run starts on the linear steady state,
    so on the unbiased MIM the two agree to first order (it started at rest: 0.9 % off at
    every amplitude on quasi_steady, the free oscillation of the linear run's missing
    transient); the error is second order (10x smaller amplitude: ~10x smaller relative)."""
    from aris_ctl.analysis.scenario_response import run_linear_scenario
    from aris_ctl.config.sections.scenarios import parse_scenario
    from aris_ctl.simulation.nonlinear import run_nonlinear_scenario

    cfg = _unbiased(mim_config)

    def rel_error(a):
        sc = parse_scenario({"kind": kind, "amplitude": a, "frequency": 0.3, "axis": "y",
                             "duration": 30.0, "samples": 301, "start": "steady"})
        lin, nl = run_linear_scenario(cfg, sc), run_nonlinear_scenario(cfg, sc)
        peak = np.abs(lin.response).max()
        return np.abs(nl.response - lin.response).max() / peak

    large, small = rel_error(amplitude), rel_error(amplitude / 10)
    assert large < 5e-3 and small < 5e-4, (large, small)
    assert 5 < large / small < 20, (large, small)


def _scaled_bias(config, eps):
    raw = copy.deepcopy(config.model_dump())
    for u in raw["umbilicals"]:
        u["bias_force"] = (eps * np.array(u["bias_force"])).tolist()
        u["bias_moment"] = (eps * np.array(u["bias_moment"])).tolist()
    return parse_config(raw)


@pytest.mark.slow
def test_bias_equilibrium_matches_linear_shift_to_first_order():
    errors = []
    for eps in (0.1, 0.01):
        cfg = _scaled_bias(random_config(), eps)
        lin = mim_second_order(cfg)
        shift = np.linalg.solve(lin.stiffness, lin.bias)
        x_eq = NonlinearModel(cfg).equilibrium()
        rho = np.concatenate([x_eq[:3], symbolic_theta(cfg, x_eq)])
        errors.append(np.abs(rho - shift).max() / np.abs(shift).max())
    assert errors[1] < 1e-3  # agrees to first order
    assert 5 < errors[0] / errors[1] < 20  # and the rest is second order (relative ~ eps)


def _mode_gap_at_equilibrium(config) -> float:
    """Largest relative gap between the linear model's modes (|eigenvalues| of the seeds'
    linearization at the reference) and those of the nonlinear model linearized at its exact
    static equilibrium under the biases."""
    lin = mim_second_order(config)
    n = lin.mass.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)],
                  [-np.linalg.solve(lin.mass, lin.stiffness),
                   -np.linalg.solve(lin.mass, lin.damping)]])
    nl = NonlinearModel(config)
    zero = np.zeros(nl.n_inputs)
    J = nl.jacobian(0.0, nl.equilibrium(), lambda t: zero)
    e_lin, e_nl = (np.sort(np.abs(np.linalg.eigvals(M))) for M in (A, J))
    return float(np.max(np.abs(e_nl / e_lin - 1.0)))


def test_bias_mode_gap_is_what_the_readme_says(mim_config):
    """The README's model.bias row: the bias loads add no stiffness to the linear model, so
    against the nonlinear model at its exact equilibrium the shipped MIM's modes move by
    0.19 %; without biases the two agree to the Jacobian's finite differences, and the gap
    grows about linearly with the bias (equilibrium angle x umbilical geometry)."""
    gap = _mode_gap_at_equilibrium(mim_config)
    assert 1.5e-3 < gap < 2.3e-3, gap
    assert _mode_gap_at_equilibrium(_scaled_bias(mim_config, 0.0)) < 1e-6
    assert 5.0 < _mode_gap_at_equilibrium(_scaled_bias(mim_config, 10.0)) / gap < 15.0


def symbolic_theta(config, x):
    return np.ravel(NonlinearModel(config).derivation.theta(x[:6]))


@pytest.mark.slow
def test_aris_flotor_umbilicals_coils_match_numeric_build_with_bare_assemblies():
    # ARIS seed eqs. 13-15, 30-59: with massless arms/pushrods, no flexure springs and the coil
    # reaction off, the numeric ARIS build reduces to flotor + 13 umbilicals + coil forces at A3.
    from aris_ctl import load_config
    from aris_ctl.models.aris import aris_second_order

    cfg = bare_assemblies(load_config(ROOT / "configs" / "aris.yaml"))
    a, b = aris_second_order(cfg), symbolic_second_order(cfg)
    assert a.input_names == b.input_names and len(cfg.umbilicals) == 13
    errors = {f: _max_rel(getattr(a, f), getattr(b, f)) for f in FIELDS}
    assert max(errors.values()) <= 1e-9, errors


def test_nonlinear_scenario_matches_linear_scenario(mim_config):
    # The CLI's simulate path: same Scenario on both models (config.sections.scenarios).
    from aris_ctl.analysis.scenario_response import run_linear_scenario
    from aris_ctl.config.sections.scenarios import Scenario
    from aris_ctl.simulation.nonlinear import run_nonlinear_scenario

    cfg = _unbiased(mim_config)
    for kind, amp in (("sine_moment", 1e-3), ("base_translation", 1e-4)):
        sc = Scenario(kind=kind, amplitude=amp, frequency_ratio=1.3, axis=[0.3, 1.0, 0.2],
                      duration=10.0, samples=201)
        nl, li = run_nonlinear_scenario(cfg, sc), run_linear_scenario(cfg, sc)
        assert nl.natural_frequency == pytest.approx(li.natural_frequency, rel=1e-12)
        for key in ("displacement", "rotation", "acceleration", "response"):
            a, b = getattr(nl, key), getattr(li, key)
            assert np.abs(a - b).max() <= 2e-3 * np.abs(b).max(), (kind, key)


def test_nonlinear_torque_free_rotation_conserves_energy_and_momentum():
    # Exact rigid-body dynamics check of the nonlinear model (gyroscopic terms, body-123
    # kinematics): no rotational stiffness, umbilical at F*, no inputs -> Euler's free body.
    inertia = [[0.6, 0.05, -0.02], [0.05, 0.45, 0.03], [-0.02, 0.03, 0.8]]
    raw = single_umbilical_config(k_t=(8.0, 9.0, 12.0), k_r=(0.0, 0.0, 0.0), mass=20.0)
    raw["flotor"] = {"mass": 20.0, "inertia": inertia}
    cfg = parse_config(raw)
    x0 = np.array([0.01, -0.02, 0.005, 0.1, -0.2, 0.3, 0.01, 0.0, -0.02, 0.04, -0.06, 0.05])
    res = simulate_nonlinear(cfg, lambda t: {}, (0.0, 10.0), np.linspace(0, 10, 51), x0=x0)
    q_sf = Rotation.from_euler("XYZ", res.angles).as_matrix()  # S components of F vectors
    j_s = q_sf @ np.array(inertia) @ q_sf.transpose(0, 2, 1)
    momentum = np.einsum("nij,nj->ni", j_s, res.omega)
    energy = 0.5 * np.einsum("ni,ni->n", res.omega, momentum)
    energy += 0.5 * (20.0 * np.sum(res.velocity**2, axis=1)
                     + res.dp**2 @ np.array([8.0, 9.0, 12.0]))
    assert np.abs(momentum - momentum[0]).max() <= 1e-8 * np.abs(momentum[0]).max()
    assert np.abs(energy - energy[0]).max() <= 1e-8 * energy[0]
    assert np.abs(res.angles).max() > 0.4  # large rotations: a genuinely nonlinear run


def test_implicit_methods_take_the_start_jacobian_and_keep_the_trajectory(mim_config,
                                                                          monkeypatch):
    """BDF leans on its Jacobian at every step: with the model's Jacobian at the start (what
    the implicit methods get) it gives LSODA's trajectory, and that of its own
    finite-difference Jacobians, to the tolerance; the Jacobian is the model's derivative."""
    from aris_ctl.simulation import nonlinear as NL

    def inputs(t):
        return {"w.a_d.x": 1e-4 * np.exp(-((t - 1.0) / 0.3) ** 2),
                "w.alpha_d.z": 3e-4 * np.sin(0.9 * t)}

    t = np.linspace(0.0, 10.0, 101)
    given = NL.simulate_nonlinear(mim_config, inputs, (0.0, 10.0), t, method="BDF")
    lsoda = NL.simulate_nonlinear(mim_config, inputs, (0.0, 10.0), t)
    monkeypatch.setattr(NL, "IMPLICIT_METHODS", ())
    own = NL.simulate_nonlinear(mim_config, inputs, (0.0, 10.0), t, method="BDF")
    for key in ("dp", "theta", "accel"):
        peak = np.abs(getattr(lsoda, key)).max()
        for other in (lsoda, own):
            assert np.abs(getattr(given, key) - getattr(other, key)).max() <= 1e-6 * peak, key
    model = NL.NonlinearModel(mim_config)
    x0 = model.equilibrium()
    jac = model.jacobian(0.5, x0, inputs)
    steps = 1e-5 * np.maximum(np.abs(x0), 1e-3)
    central = np.stack([(model.rhs(0.5, x0 + h * e, inputs) - model.rhs(0.5, x0 - h * e, inputs))
                        / (2 * h) for h, e in zip(steps, np.eye(12), strict=True)], -1)
    np.testing.assert_allclose(jac, central, rtol=1e-5, atol=1e-6 * np.abs(central).max())
