"""ARIS linear model (ARIS seed sections 2-5): loop closure, assemblies, umbilicals, invariances."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from aris_ctl.config import frame_matrix, parse_config, read_yaml
from aris_ctl.core.signals import from_ct_list
from aris_ctl.models import build_model, second_order
from aris_ctl.models.aris import (
    assembly_geometry,
    chain_points,
    closure_map,
    seed_to_rho,
    seed_umbilical_twist_map,
    solve_closure,
)
from aris_ctl.models.kinematics import frame_twist_map, point_map

from .conftest import ROOT, freqresp

ARIS_YAML = ROOT / "configs" / "aris.yaml"


@pytest.fixture(scope="module")
def aris_dict():
    return read_yaml(ARIS_YAML)[0]


@pytest.fixture(scope="module")
def aris_config(aris_dict):
    return parse_config(copy.deepcopy(aris_dict))


def random_assembly_config(seed: int):
    """One assembly in a random orientation and position, with an off-center umbilical."""
    rng = np.random.default_rng(seed)
    frame = Rotation.random(random_state=seed).as_matrix().T
    actuator = {"name": "coil1", "cross_flexure": {"point": rng.uniform(-1, 1, 3).tolist(),
                                                  "frame": frame.tolist()},
                "l1": 0.05, "l2": -0.04, "l3": 0.2, "l4": 0.06,
                "arm": {"mass": 0.3, "principal": [2e-4, 1e-4, 3e-4], "a1": -0.02, "a2": 0.01},
                "pushrod": {"mass": 0.1, "principal": [3e-4, 1e-6, 3e-4], "p2": 0.1},
                "flexure_stiffness": 0.05, "force_constant": 2.0}
    return parse_config({
        "name": "one-assembly", "system": "aris",
        "flotor": {"mass": 800.0, "principal": [260.0, 280.0, 100.0],
                   "mass_center": rng.uniform(-0.5, 0.5, 3).tolist()},
        "umbilicals": [{"name": "u1", "flotor_point": rng.uniform(-1, 1, 3).tolist(),
                        "frame": Rotation.random(random_state=seed + 1).as_matrix().T.tolist(),
                        "stiffness": [30.0] * 6}],
        "actuators": [actuator], "actuators_underactuated": True})


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_seed_eqs_43_56_are_frame_twist_map_times_seed_to_rho(seed):
    # Eqs. 43 and 56, written in actuator 1's q^1 (section 5.2), equal T_j (d rho / d q^1).
    cfg = random_assembly_config(seed)
    act, umb = cfg.actuators[0], cfg.umbilicals[0]
    geom = assembly_geometry(act, cfg.flotor.mass_center)
    f1_frame = frame_matrix(act.cross_flexure.frame)
    seed_frame = frame_matrix(umb.frame) @ f1_frame.T  # R_j relative to s^1 (eq. 1)
    r_from_f1 = f1_frame @ (np.array(umb.flotor_point) - np.array(act.cross_flexure.point))
    seed_map = seed_umbilical_twist_map(act.l1, act.l2, act.l3, r_from_f1, seed_frame)
    r_from_cm = np.array(umb.flotor_point) - np.array(cfg.flotor.mass_center)
    ours = frame_twist_map(frame_matrix(umb.frame), r_from_cm) @ seed_to_rho(geom)
    np.testing.assert_allclose(ours, seed_map, atol=1e-12)


def test_closure_map_matches_exact_nonlinear_closure(aris_config):
    # Solve the six joint angles for a small flotor pose with scipy: q - U rho = O(eps^2).
    direction = np.random.default_rng(5).standard_normal(6)
    for act in aris_config.actuators:
        geom = assembly_geometry(act, aris_config.flotor.mass_center)
        closure = closure_map(geom)
        errors = []
        for eps in (1e-4, 5e-5):
            rho = eps * direction
            errors.append(np.abs(solve_closure(geom, rho) - closure @ rho).max())
            assert errors[-1] < 1e-2 * np.abs(closure @ rho).max()
        assert 3.0 < errors[0] / errors[1] < 5.0, errors  # second order in eps


def test_body_velocity_maps_match_exact_chain(aris_config):
    # Mass-center displacements and rotations of arm and pushrod from the exact chain vs
    # V_b rho and W_b rho (eqs. 4-12, 19-20): the remainder is second order in eps.
    from aris_ctl.models.aris import arm_body, pushrod_body

    direction = np.random.default_rng(7).standard_normal(6)
    for act in aris_config.actuators:
        geom = assembly_geometry(act, aris_config.flotor.mass_center)
        closure = closure_map(geom)
        bodies = ((arm_body(act, geom, closure), "arm_center", "arm"),
                  (pushrod_body(act, geom, closure), "pushrod_center", "pushrod"))
        remainders = []
        for eps in (1e-5, 5e-6):
            rho = eps * direction
            points = chain_points(geom, solve_closure(geom, rho))
            row = []
            for body, center, rotation in bodies:
                linear = np.concatenate([body.velocity_map @ rho, body.angular_map @ rho])
                exact = np.concatenate([points[center] - body.position,
                                        Rotation.from_matrix(points[rotation]).as_rotvec()])
                row.append(np.abs(exact - linear).max())
                assert row[-1] <= 1e-2 * np.abs(linear).max()
            remainders.append(row)
        ratios = np.array(remainders[0]) / np.array(remainders[1])
        assert np.all((ratios > 3.0) & (ratios < 5.0)), ratios


def test_mass_matrix_spd_and_stiffness_symmetric(aris_dict):
    data = copy.deepcopy(aris_dict)
    for u in data["umbilicals"]:
        u.pop("bias_force", None)
        u.pop("bias_moment", None)
    model = second_order(parse_config(data))
    np.testing.assert_allclose(model.mass, model.mass.T, rtol=0, atol=1e-12)
    assert np.linalg.eigvalsh(model.mass).min() > 0
    np.testing.assert_allclose(model.stiffness, model.stiffness.T, rtol=0, atol=1e-10)
    np.testing.assert_allclose(model.damping, model.damping.T, rtol=0, atol=1e-12)
    assert not np.any(model.bias)


def test_thirteen_umbilicals_build(aris_config):
    assert len(aris_config.umbilicals) == 13 and len(aris_config.actuators) == 8
    sys = build_model(aris_config)
    names = from_ct_list(sys.output_labels)
    assert sum(n.startswith("f.") for n in names) == 13 * 6
    assert [n for n in names if n.startswith("y.q1.")] == [f"y.q1.coil{i}" for i in range(1, 9)]
    assert from_ct_list(sys.input_labels)[:8] == [f"u.coil{i}" for i in range(1, 9)]
    assert sys.nstates == 15 and np.all(sys.poles().real < 0)


def test_off_center_umbilical_is_rigid_body_transfer():
    # K_cm = T^T K T with T = [[R, -R [r x]], [0, R]], written out by hand.
    r = np.array([0.3, -0.4, 0.25])
    rot = Rotation.from_euler("XYZ", [0.2, -0.5, 0.9]).as_matrix().T
    rng = np.random.default_rng(3)
    a = rng.standard_normal((6, 6))
    k = a @ a.T + 6 * np.eye(6)
    c = 0.1 * k
    cfg = parse_config({
        "name": "off-center", "system": "aris",
        "flotor": {"mass": 800.0, "principal": [260.0, 280.0, 100.0], "mass_center": [0, 0, 1.0]},
        "umbilicals": [{"name": "u1", "flotor_point": (r + [0, 0, 1.0]).tolist(),
                        "frame": rot.tolist(), "stiffness": k.tolist(), "damping": c.tolist()}],
        "actuators_underactuated": True})  # no coils: a passive umbilical study
    x, y, z = r
    r_cross = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    t = np.block([[rot, -rot @ r_cross], [np.zeros((3, 3)), rot]])
    model = second_order(cfg)
    np.testing.assert_allclose(model.stiffness, t.T @ k @ t, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(model.damping, t.T @ c @ t, rtol=1e-12, atol=1e-12)


def _rotated_umbilicals(data, seed):
    out = copy.deepcopy(data)
    parsed = parse_config(copy.deepcopy(data))
    for j, u in enumerate(out["umbilicals"]):
        cfg_rot = frame_matrix(parsed.umbilicals[j].frame)
        extra = Rotation.random(random_state=seed + j).as_matrix().T  # R' (eq. 62)
        block = np.kron(np.eye(2), extra)
        k = np.asarray(parsed.umbilicals[j].stiffness)
        c = np.asarray(parsed.umbilicals[j].damping)
        u["frame"] = (extra @ cfg_rot).tolist()
        u["stiffness"] = (block @ k @ block.T).tolist()  # eqs. 63-64
        u["damping"] = (block @ c @ block.T).tolist()
        for key in ("bias_force", "bias_moment"):
            if key in u:
                u[key] = (extra @ np.asarray(u[key], float)).tolist()
    return out


def test_rotating_umbilical_frames_with_k_and_c_leaves_model_unchanged(aris_dict):
    base = parse_config(copy.deepcopy(aris_dict))
    rotated = parse_config(_rotated_umbilicals(aris_dict, seed=11))
    s1, s2 = build_model(base), build_model(rotated)
    np.testing.assert_allclose(np.sort_complex(s1.poles()), np.sort_complex(s2.poles()),
                               rtol=1e-9)
    names = from_ct_list(s1.output_labels)
    keep = [i for i, n in enumerate(names) if not n.startswith("f.")]  # f.* are frame-bound
    w = np.logspace(-3, 3, 40)
    r1, r2 = freqresp(s1, w)[keep], freqresp(s2, w)[keep]
    assert np.max(np.abs(r1 - r2)) <= 1e-9 * np.max(np.abs(r1))
    np.testing.assert_allclose(second_order(rotated).bias, second_order(base).bias, atol=1e-12)


def test_massless_stiffless_assemblies_reproduce_flotor_model_exactly(aris_dict):
    data = copy.deepcopy(aris_dict)
    for act in data["actuators"]:
        act["arm"] = {"mass": 0.0}
        act["pushrod"] = {"mass": 0.0}
        act["flexure_stiffness"] = 0.0
    with_assemblies = second_order(parse_config(data))
    data.update(actuators=[], actuators_underactuated=True)  # the flotor alone: passive
    data["simulation"]["scenarios"].pop("coil_drive")  # it drives coils the flotor lacks
    flotor_only = second_order(parse_config(data))
    for key in ("mass", "stiffness", "damping", "bias"):
        np.testing.assert_array_equal(getattr(with_assemblies, key), getattr(flotor_only, key))
    np.testing.assert_array_equal(with_assemblies.forcing[:, 8:], flotor_only.forcing)
    assert with_assemblies.input_names[8:] == flotor_only.input_names


def test_actuator_stiffness_scale_multiplies_flexure_terms(aris_dict):
    data = copy.deepcopy(aris_dict)
    stiff = {s: second_order(parse_config({**data, "model": {"actuator_stiffness_scale": s}}))
             .stiffness for s in (0.0, 1.0, 3.0)}
    flexure = stiff[1.0] - stiff[0.0]
    assert np.abs(flexure).max() > 0
    np.testing.assert_allclose(stiff[3.0] - stiff[0.0], 3.0 * flexure, atol=1e-9)
    # Each flexure adds k1 g g^T, g = d q1 / d rho (eq. 15).
    cfg = parse_config(data)
    expected = sum(a.flexure_stiffness * np.outer(g, g) for a, g in
                   ((a, closure_map(assembly_geometry(a, cfg.flotor.mass_center))[0])
                    for a in cfg.actuators))
    np.testing.assert_allclose(flexure, expected, atol=1e-9)


def test_coil_force_is_a_push_along_the_pushrod(aris_dict):
    # With the coil on the arm (eqs. 13-15), the flotor feels kF (l1 + l4)/l2 along p2 through
    # A2; without the reaction, -kF a1 at A3 (eq. 14's force-moment pair).
    cfg = parse_config(copy.deepcopy(aris_dict))
    model = second_order(cfg)
    data = copy.deepcopy(aris_dict)
    for act in data["actuators"]:  # 'none' is only allowed on bare assemblies
        act["coil_reaction"], act["flexure_stiffness"] = "none", 0.0
        for body in ("arm", "pushrod"):
            act[body].update(mass=0.0, principal=None, inertia=None)
    flotor_term = second_order(parse_config(data))
    for k, act in enumerate(cfg.actuators):
        geom = assembly_geometry(act, cfg.flotor.mass_center)
        f1, f2, _ = geom.frame
        gain = act.force_constant * (act.l1 + act.l4) / act.l2
        np.testing.assert_allclose(model.forcing[:, k],
                                   point_map(geom.upper_stinger).T @ (gain * f2), atol=1e-12)
        np.testing.assert_allclose(flotor_term.forcing[:, k],
                                   point_map(geom.coil).T @ (-act.force_constant * f1),
                                   atol=1e-12)


def test_arm_angle_outputs_are_closure_rows(aris_config):
    model = second_order(aris_config)
    rows = next(o for o in model.extra_outputs if o.names and o.names[0].startswith("y.q1."))
    for k, act in enumerate(aris_config.actuators):
        geom = assembly_geometry(act, aris_config.flotor.mass_center)
        np.testing.assert_allclose(rows.on_position[k], closure_map(geom)[0], atol=0)
        # In f^i components: u1 = -v2 / l2, v the flotor-point velocity of A2.
        expected = -(geom.frame[1] @ point_map(geom.upper_stinger)) / geom.l2
        np.testing.assert_allclose(rows.on_position[k], expected, atol=1e-12)


def test_umbilical_copies_add_their_terms(aris_dict):
    """Each umbilical adds its own stiffness and damping: c copies of the 13 add c times one
    set's share (the build time against the count is bench.bench_model's linear fit)."""
    def build(copies):
        data = copy.deepcopy(aris_dict)
        data["umbilicals"] = [{**u, "name": f"{u['name']}_{k}"} for k in range(copies)
                              for u in aris_dict["umbilicals"]]
        model = second_order(parse_config(data))
        assert len(model.umbilicals) == 13 * copies
        return model

    one, two, ten = build(1), build(2), build(10)
    for name in ("stiffness", "damping"):
        a1, a2, a10 = (getattr(m, name) for m in (one, two, ten))
        share = a2 - a1  # one set of 13 umbilicals
        assert np.abs(share).max() > 0.5 * np.abs(a1).max()  # measured 0.95 and 1: most of it
        # measured 7.2e-16 of the largest entry
        np.testing.assert_allclose(a10 - a1, 9 * share, rtol=0, atol=8e-15 * np.abs(a10).max())
    np.testing.assert_array_equal(ten.mass, one.mass)  # massless umbilicals
