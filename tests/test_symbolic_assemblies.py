"""The nonlinear ARIS with its assemblies (aris_ctl.models.assembly_chain) against the numeric
linear build (aris_ctl.models.aris), the exact chain of aris.py and the bell crank's statics.

(a) linearized nonlinear model = aris_second_order (M, D, K, and B of every input including
    the coil currents), ARIS seed eqs. 4-21;
(b) a coil's generalized force is a push force_constant (l1 + l4) / l2 along the pushrod line
    at A2 (statics of the massless bell crank, eqs. 13-15, 17);
(c) the Newton loop closure equals aris.solve_closure (fsolve on the chain of section 3);
(d) current-driven nonlinear runs against the linear model: small-signal agreement and an
    error growing as amplitude^2;
(e) the stacked evaluation of every assembly (aris_ctl.models.assembly_batch, the
    simulation's) equals the per-assembly sympy functions: closure, M_t, f_t and eq. C1.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from aris_ctl.config import load_config, parse_config
from aris_ctl.models.aris import aris_second_order, assembly_geometry, solve_closure
from aris_ctl.models.assembly_batch import ChainBatch
from aris_ctl.models.assembly_chain import ChainAssembly
from aris_ctl.models.kinematics import body123_matrix, point_map
from aris_ctl.models.symbolic_model import chain_derivation, config_data, symbolic_second_order
from aris_ctl.simulation.nonlinear import simulate_linear, simulate_nonlinear

from .conftest import ROOT

FIELDS = ("mass", "damping", "stiffness", "forcing")


@pytest.fixture(scope="module")
def aris():
    """configs/aris.yaml without umbilical biases (a run about the reference)."""
    raw = load_config(ROOT / "configs" / "aris.yaml").model_dump()
    raw["units"] = "si"
    for u in raw["umbilicals"]:
        u["bias_force"], u["bias_moment"] = [0.0] * 3, [0.0] * 3
    return parse_config(raw)


@pytest.fixture(scope="module")
def linearized(aris):
    return symbolic_second_order(aris)  # one derivation for the module (~25 s)


def _rel(a, b):
    return float(np.abs(a - b).max() / max(np.abs(a).max(), 1e-300))


def test_linearized_assemblies_match_numeric_build(aris, linearized):
    numeric = aris_second_order(aris)
    assert numeric.input_names == linearized.input_names
    errors = {f: _rel(getattr(numeric, f), getattr(linearized, f)) for f in FIELDS
              if np.abs(getattr(numeric, f)).max() > 0}
    assert max(errors.values()) <= 1e-9, errors  # measured 1e-15
    coils = slice(0, len(aris.actuators))
    assert _rel(numeric.forcing[:, coils], linearized.forcing[:, coils]) <= 1e-9
    # the assemblies matter: without them the mass and stiffness differ well beyond that
    flotor = aris_second_order(aris.model_copy(update={"actuators": []}))
    assert _rel(numeric.mass, flotor.mass) > 1e-4
    assert _rel(numeric.stiffness, flotor.stiffness) > 1e-3


def test_coil_force_is_the_bell_crank_push_along_the_pushrod(aris, linearized):
    # Massless arm, torque balance about the flexure: the coil pair kf I (l1 + l4) is carried
    # by the pushrod as a force kf I (l1 + l4) / l2 along +f2 through A2 (eqs. 13-15, 17).
    for k, act in enumerate(aris.actuators):
        geom = assembly_geometry(act, aris.flotor.mass_center)
        push = act.force_constant * (act.l1 + act.l4) / act.l2
        expected = point_map(geom.upper_stinger).T @ (push * geom.frame[1])
        np.testing.assert_allclose(linearized.forcing[:, k], expected, rtol=0,
                                   atol=1e-12 * np.abs(expected).max())


def test_newton_closure_matches_exact_chain(aris):
    rng = np.random.default_rng(4)
    chains = [ChainAssembly(chain_derivation(), n) for _, n in config_data(aris).assemblies]
    for chain, act in zip(chains, aris.actuators, strict=True):
        geom = assembly_geometry(act, aris.flotor.mass_center)
        rho = np.concatenate([rng.uniform(-5e-3, 5e-3, 3), rng.uniform(-0.02, 0.02, 3)])
        rotation = Rotation.from_rotvec(rho[3:]).as_matrix()
        angles = Rotation.from_matrix(rotation).as_euler("XYZ")
        np.testing.assert_allclose(body123_matrix(angles), rotation, atol=1e-15)
        theta = chain.closure(rho[:3], rotation)
        np.testing.assert_allclose(theta, solve_closure(geom, rho), atol=1e-11)


def _random_state(rng, batch=()):
    """A flotor state within the chains' reach (mm, mrad) and random speeds."""
    return (np.concatenate([rng.normal(size=batch + (3,)) * 1e-3,
                            rng.normal(size=batch + (3,)) * 3e-3], -1),
            rng.normal(size=batch + (6,)) * 1e-2)


def test_batched_assemblies_match_per_assembly_terms(aris):
    # the stacked kinematics and Kane equations against sympy's per-assembly functions:
    # measured 5e-16 (M_t, f_t, pose, J) and 1e-14 (closure and eq. C1) relative
    numbers = [n for _, n in config_data(aris).assemblies]
    chains = [ChainAssembly(chain_derivation(), n) for n in numbers]
    batch = ChainBatch(numbers)
    rng = np.random.default_rng(7)
    theta, theta_dot, r = (rng.normal(size=(len(numbers), 6)) * 0.1,
                           rng.normal(size=(len(numbers), 6)), rng.normal(size=(len(numbers), 7)))
    kin = batch.kinematics(theta)
    bias = np.imag(batch.kinematics(theta + 1e-30j * theta_dot)[2]) @ theta_dot[:, None, :, None]
    m_t, f_t = batch.dynamics(theta, theta_dot, r, kin, bias[:, 1:, :, 0] / 1e-30)
    d = chain_derivation()
    for k, n in enumerate(numbers):
        x_loc, dcm = d.pose(theta[k], n.params)
        assert _rel(np.ravel(x_loc), kin[0][k]) <= 1e-13 and _rel(dcm, kin[1][k]) <= 1e-13
        assert _rel(d.jacobian(theta[k], n.params), kin[2][k, 0]) <= 1e-13
        assert _rel(d.mass(theta[k], n.params), m_t[k]) <= 1e-13
        assert _rel(np.ravel(d.forcing(theta[k], theta_dot[k], r[k], n.params)), f_t[k]) <= 1e-13
    for _ in range(3):
        (q, u), inputs = _random_state(rng), rng.normal(size=(len(numbers), 7))
        ref = [c.terms(q, u, w) for c, w in zip(chains, inputs, strict=True)]
        mass, forcing, angles = batch.terms(q, u, inputs)
        assert _rel(sum(t[0] for t in ref), mass) <= 1e-12
        assert _rel(sum(t[1] for t in ref), forcing) <= 1e-12
        assert _rel(np.array([t[2] for t in ref]), angles) <= 1e-12
    # a batch of states (the output samples of a run) is the states one by one
    (q, u), inputs = _random_state(rng, (4,)), rng.normal(size=(4, len(numbers), 7))
    stacked = batch.terms(q, u, inputs)
    for j in range(4):
        single = batch.terms(q[j], u[j], inputs[j])
        assert _rel(single[0], stacked[0][j]) <= 1e-12 and _rel(single[1], stacked[1][j]) <= 1e-12


def test_warm_started_closure_is_the_first_order_started_one(aris):
    """A single pose starts from the previous single pose's angles when they are near: the
    same angles to rounding as a cold start, along a path, in a batch (never warm) and after
    a jump to a far pose (cold: the warm start is out of range)."""
    from aris_ctl.models.kinematics import body123_matrix

    numbers = [n for _, n in config_data(aris).assemblies]
    warm, rng = ChainBatch(numbers), np.random.default_rng(3)
    q0 = _random_state(rng)[0]
    path = [q0 + 1e-7 * k * rng.normal(size=6) for k in range(6)] + [-q0, q0]
    iterations = {"warm": [], "cold": []}
    for q in path:
        cold = ChainBatch(numbers)   # a fresh batch: the first-order start
        rot = body123_matrix(q[3:])
        expected = cold.closure(q[:3], rot)
        iterations["cold"].append(cold.iterations)
        assert np.abs(warm.closure(q[:3], rot) - expected).max() <= 1e-14
        iterations["warm"].append(warm.iterations)
    # along the path (steps of 1e-7) the warm start saves Newton iterations
    assert sum(iterations["warm"][1:6]) < sum(iterations["cold"][1:6])
    assert warm._last is not None
    last = warm._last.copy()
    stacked = np.stack(path[:3])
    batched = warm.closure(stacked[:, :3], body123_matrix(stacked[:, 3:]))
    assert np.array_equal(warm._last, last)   # a batch neither uses nor moves it
    for j in range(3):
        one = ChainBatch(numbers).closure(stacked[j, :3], body123_matrix(stacked[j, 3:]))
        assert np.abs(batched[j] - one).max() <= 1e-14


def test_pose_is_the_flotor_part_of_the_kinematics(aris):
    """Newton's pose (the flotor's x, dcm and Jacobian alone) equals those of the full
    kinematics to rounding, for one pose and a batch."""
    batch, rng = ChainBatch([n for _, n in config_data(aris).assemblies]), np.random.default_rng(5)
    for theta in (0.05 * rng.normal(size=(8, 6)), 0.05 * rng.normal(size=(3, 8, 6))):
        full, pose = batch.kinematics(theta), batch.pose(theta)
        assert pose[2].shape == full[2][..., :1, :, :].shape
        for a, b in zip(full[:2] + (full[2][..., :1, :, :],), pose, strict=True):
            assert np.abs(a - b).max() <= 1e-15 * max(1.0, np.abs(a).max())


def test_terms_keep_the_closed_angles_for_the_next_single_pose(aris):
    """:meth:`ChainBatch.terms` of one state keeps its closed angles as the next closure's
    warm start (fewer Newton iterations nearby, the same angles as a cold closure); a batch
    of states neither uses nor keeps them."""
    from aris_ctl.models.kinematics import body123_matrix

    numbers = [n for _, n in config_data(aris).assemblies]
    rng = np.random.default_rng(7)
    (q, u), inputs = _random_state(rng), rng.normal(size=(len(numbers), 7))
    nxt = q + 1e-7 * rng.normal(size=6)
    batch, cold = ChainBatch(numbers), ChainBatch(numbers)
    batch.terms(q, u, inputs)
    first = batch.terms(q, u, inputs)[2]
    assert batch.iterations == len(numbers)   # closed already: one step each
    warm_angles = batch.closure(nxt[:3], body123_matrix(nxt[3:]))
    cold_angles = cold.closure(nxt[:3], body123_matrix(nxt[3:]))
    assert batch.iterations < cold.iterations
    assert np.abs(warm_angles - cold_angles).max() <= 1e-14   # Newton's tolerance
    last = batch._last.copy()
    stacked = batch.terms(np.stack([q, q]), np.stack([u, u]), np.stack([inputs, inputs]))
    assert np.array_equal(batch._last, last)
    assert np.abs(stacked[2][0] - first).max() <= 1e-14


def test_out_of_reach_is_named_for_one_state_and_a_batch(aris):
    """A flotor pose no assembly chain reaches is OutOfReach (never a linear-algebra error or
    NaNs), for one state and inside a batch of states."""
    from aris_ctl.core.errors import OutOfReach

    numbers = [n for _, n in config_data(aris).assemblies]
    batch, rng = ChainBatch(numbers), np.random.default_rng(8)
    (q, u), inputs = _random_state(rng), rng.normal(size=(len(numbers), 7))
    far = q.copy()
    far[:3] = [0.5, -0.4, 0.3]   # half a metre: beyond every chain
    with pytest.raises(OutOfReach, match="reach of the assembly chains"):
        batch.terms(far, u, inputs)
    with pytest.raises(OutOfReach, match=r"at flotor position \[ 0\.5"):
        batch.terms(np.stack([q, far]), np.stack([u, u]), np.stack([inputs, inputs]))
    bad = q.copy()
    bad[0] = np.nan
    with pytest.raises(OutOfReach):
        batch.terms(bad, u, inputs)


def test_solve6_is_gaussian_elimination_with_a_pivot_report():
    """The kernels' 6 x 6 solve equals numpy's to rounding and reports a zero or non-finite
    pivot instead of raising."""
    from aris_ctl.models.chain_kernel import solve6

    rng = np.random.default_rng(9)
    for _ in range(5):
        m, rhs = rng.normal(size=(6, 6)), rng.normal(size=(6, 3))
        x, ok = solve6(m, rhs)
        assert ok and np.abs(x - np.linalg.solve(m, rhs)).max() <= 1e-12 * np.abs(x).max()
    singular = rng.normal(size=(6, 6))
    singular[3] = singular[1]
    assert not solve6(singular, rhs)[1]
    singular[0, 0] = np.inf
    assert not solve6(singular, rhs)[1]


def _current_pulse(model, amplitude):
    """Coil currents giving a static displacement ``amplitude`` along z (I = B^+ K e_z),
    switched on and off as a raised cosine over 8 s."""
    coils = slice(0, 8)
    unit = np.linalg.pinv(model.forcing[:, coils]) @ model.stiffness @ np.eye(6)[2]

    def inputs(t):
        shape = 0.5 * (1 - np.cos(2 * np.pi * t / 8.0)) if t < 8.0 else 0.0
        return np.concatenate([amplitude * shape * unit, np.zeros(12)])
    return inputs


def _current_run(config, model, amplitude):
    t = np.linspace(0.0, 12.0, 121)
    fn = _current_pulse(model, amplitude)
    nl = simulate_nonlinear(config, fn, (0.0, 12.0), t, x0=np.zeros(12), atol=1e-13)
    li = simulate_linear(config, fn, (0.0, 12.0), t, atol=1e-13)
    peak = np.abs(li.dp).max()
    return float(np.abs(nl.dp - li.dp).max()), float(peak)


@pytest.mark.slow
def test_current_driven_motion_small_signal_and_second_order_growth(aris, linearized):
    # The current -> motion channel nonlinearly: the difference grows as amplitude^2 (the bell
    # crank's lever ratio changes with the arm angle, first order in the motion), so the
    # relative difference is c * peak with c ~ 29 /m: 3e-5 at 1 um, 1e-6 at 30 nm (the
    # linearization itself agrees to 1e-15, test above).
    small, large = _current_run(aris, linearized, 1e-6), _current_run(aris, linearized, 1e-4)
    assert small[0] <= 1e-4 * small[1], small  # measured 3.2e-5
    ratio = (large[0] / large[1] ** 2) / (small[0] / small[1] ** 2)
    assert 0.9 < ratio < 1.1, ratio  # measured 0.99
    assert large[0] > 1e-3 * large[1]  # a genuine nonlinearity, not integration noise
