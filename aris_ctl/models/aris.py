"""Linearized ARIS model: rack (flotor), 8 actuator assemblies, umbilicals (the ARIS seed).

Coordinates
-----------
Independent coordinates are the flotor's relative pose rho = [dp, theta] (docs/conventions.md).
Every actuator assembly i is a serial chain stator -> pushrod P_i -> arm A_i -> flotor with six
joint angles q^i (section 3 of [1]):

* lower stinger S_i (pushrod relative to stator): q4 about s3, q5 about the moved 2 axis, q6
  about the moved 1 axis, angular velocity u4 s3 + u5 r2 + u6 q1 (eqs. 7-9, 11);
* upper stinger A2^i (arm relative to pushrod): q2 about p1, then q3 about the moved 3 axis,
  angular velocity u2 p1 + u3 t3 (eqs. 5-6, 10);
* cross-flexure F_i (arm relative to flotor): q1 about f3, ^F w^A = u1 f3 (eq. 4), so that
  the flotor's angular velocity is ^S w^F = ^S w^A - u1 f3 (eq. 28; eq. 12 is the arm's).

Section 3's text words the stinger rotations as "-q2 about p1" and "-q4 about s3"; the angular
velocities of eqs. 5, 7, 10-12 and 28 and the linearized eqs. 43, 50 and 55-57 all carry +u2,
+u4, and the module follows those equations (the minus signs read as direction-cosine, i.e.
passive, rotations). The test ``test_seed_eqs_43_56_*`` confirms the two agree.

Geometry at the reference (rows f1, f2, f3 of ``cross_flexure.frame`` in stator components; the
arm frame at the upper stinger and the pushrod and stator frames there, a = p = s, are f^i
turned by the config's ``stinger_rotation`` (section 2's fixed rotation; identity by default,
then p2 = f2, cf. eqs. 38, 43-45 for actuator 1); the pushrod runs along p2):

* upper stinger A2 = F_i + l1 f2 + l2 f1 (eq. 17); lower stinger S_i = A2 - l3 p2 (eq. 18);
* pushrod mass center P* = S_i + p2 p2 (eq. 19); arm mass center A* = A2 + a1 f1 + a2 f2
  (eq. 20); coil point A3 = F_i + (l1 + l4) f2 (eq. 14).

Loop closure
------------
The six joint rates follow from the flotor twist by equating (a) the arm's angular velocity
through the flotor, w_F + u1 f3, with that through the stator chain, eq. 10, and (b) the
velocity of A2 through the flotor and arm, v_A2,F + u1 f3 x r^{F_i A2}, with that through the
pushrod, ^S w^P x l3 f2 (eqs. 11, 18). At the reference this is a linear 6x6 system
J_i u^i = L_i rho_dot, so u^i = U_i rho_dot with U_i = J_i^-1 L_i (:func:`closure_map`). J_i is
singular exactly when l2 = 0 or l3 = 0. Without a stinger rotation, in the frame f^i, with v
the flotor-point velocity of A2: u1 = -v2/l2, u6 = v3/l3, u4 = (l1 u1 - v1)/l3, u5 = w2,
u2 = w1 - u6, u3 = w3 + u1 - u4.

Seed's coordinates vs rho
-------------------------
The seed takes actuator 1's q^1 as independent coordinates (section 5.2). The two choices map
onto each other through the constant 6x6 matrix U_1: q^1_dot = U_1 rho_dot and
rho_dot = U_1^-1 q^1_dot. The seed's linearized umbilical kinematics, eqs. 43, 47 (elongations
and rates) and 56, 57 (twists and rates), are exactly T_j U_1^-1 with T_j =
``frame_twist_map(R_j, r_j)`` of :mod:`.umbilicals` (eqs. 43, 56 in rho). Column r of
T_j U_1^-1 holds the xi^j measure numbers of the seed's partial velocity of F_Uj (eq. 26,
v_ri^Uj) and partial angular velocity of F (section 5.3) for u_r^1, and the seed's umbilical
GAFs of eq. 58, (T_j U_1^-1)^T [F; M], are U_1^-T times ours (T_j^T [F; M]).
:func:`seed_umbilical_twist_map` writes eqs. 43/56 out term by term; the
tests check it against ``frame_twist_map(...) @ inv(U_1)``.

Generalized forces (Kane's method at the reference, :mod:`.rigid`)
-------------------------------------------------------------------
* inertia: flotor plus the 16 assembly bodies, each with V_b, W_b from U_i;
* cross-flexure spring (eq. 15, k1 q1 f3 on the flotor, the opposite on the arm): the relative
  rotation is q1 = g_i rho with g_i = U_i[0], so it adds k1 g_i^T g_i to the stiffness,
  times ``model.actuator_stiffness_scale``; optional stinger joint springs k_j on q2..q6 add
  U_i[1:]^T diag(k_j) U_i[1:] (same scale);
* coil i (eqs. 13-15): sign convention F^C = force_constant * I_i > 0 is the force the flotor
  exerts on the coil along +a1; the coil exerts -F^C a1 on the flotor. Eq. 15 applies it at F_i
  together with the moment -M^C = F^C (l1 + l4) a3 (eq. 14), which is the same as the force
  -F^C a1 at A3 = F_i + (l1 + l4) f2 (since (l1 + l4) f2 x (-F^C f1) = F^C (l1 + l4) f3). With
  ``coil_reaction: arm`` (default) the reaction +F^C a1 acts on the arm at A3 as well, and the
  pair's virtual power is F^C a1 . (u1 f3 x (l1 + l4) a2) = -F^C (l1 + l4) u1: the generalized
  force per ampere is -force_constant (l1 + l4) g_i^T, a push of force_constant (l1 + l4)/l2
  along the pushrod line. ``coil_reaction: none`` keeps only the flotor term;
* umbilicals: eqs. 30-59 through :mod:`.umbilicals` (cost linear in their number);
* direct disturbances at F* and stator acceleration as base motion (:mod:`.rigid`).

Outputs: ``y.q1.<actuator>`` = g_i rho, the arm angles the actuator position sensors see.

References
----------
.. [1] Rupert, J.K., Hampton, R.D., Beech, G.S., "A 'Kane's Dynamics' Model for the Active
   Rack Isolation System, Part Three: Addition of Umbilicals to the Nonlinear Model", NASA TM
   (the ARIS seed): sections 2-4 (eqs. 1-12), eqs. 13-21, 28, 38-59, section 7.
.. [2] Kane, T.R., Levinson, D.A., Dynamics: Theory and Applications, 1985.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..config.schema import frame_matrix
from ..core.errors import ConfigError
from .kinematics import point_map, rotation_map
from .mim import umbilicals_of
from .rigid import Body, OutputRows, SecondOrderModel, assemble


@dataclass(frozen=True)
class AssemblyGeometry:
    """Reference geometry of one assembly, points relative to F*_h, stator components."""

    name: str
    frame: np.ndarray  # rows f1, f2, f3 (the flexure frame f^i = alpha^i at the reference)
    flexure: np.ndarray  # F_i
    upper_stinger: np.ndarray  # A2 (eq. 17)
    lower_stinger: np.ndarray  # S_i (eq. 18)
    coil: np.ndarray  # A3 (eq. 14)
    arm_center: np.ndarray  # A* (eq. 20)
    pushrod_center: np.ndarray  # P* (eq. 19)
    l1: float
    l2: float
    l3: float
    # rows p1, p2, p3 (= a, s frames) at the reference: f^i turned by ``stinger_rotation``
    stinger: np.ndarray | None = None

    @property
    def stinger_frame(self) -> np.ndarray:
        return self.frame if self.stinger is None else self.stinger


def stinger_frame(actuator, flexure_frame: np.ndarray) -> np.ndarray:
    """Rows p1, p2, p3 of the stinger frames at the reference (section 2): the rows of
    ``stinger_rotation`` are a_j in f^i components, so p_j = sum_k R[j, k] f_k."""
    rotation = getattr(actuator, "stinger_rotation", None)
    return flexure_frame if rotation is None else frame_matrix(rotation) @ flexure_frame


def assembly_geometry(actuator, mass_center) -> AssemblyGeometry:
    """Points of eqs. 14 and 17-20 at the reference, from an ``ArisActuator`` config.

    With a ``stinger_rotation`` the pushrod runs along p2 (eq. 18: S_i = A2 - l3 p2; eq. 19:
    P* = S_i + p2 p2); the arm's points stay in the flexure frame (eqs. 14, 17, 20).
    """
    frame = frame_matrix(actuator.cross_flexure.frame)
    f1, f2, _ = frame
    rod = stinger_frame(actuator, frame)
    flexure = np.asarray(actuator.cross_flexure.point, float) - np.asarray(mass_center, float)
    upper = flexure + actuator.l1 * f2 + actuator.l2 * f1
    lower = upper - actuator.l3 * rod[1]
    return AssemblyGeometry(
        actuator.name, frame, flexure, upper, lower,
        coil=flexure + (actuator.l1 + actuator.l4) * f2,
        arm_center=upper + actuator.arm.a1 * f1 + actuator.arm.a2 * f2,
        pushrod_center=lower + actuator.pushrod.p2 * rod[1],
        l1=actuator.l1, l2=actuator.l2, l3=actuator.l3, stinger=rod)


def joint_axes(frame: np.ndarray, stinger: np.ndarray | None = None) -> np.ndarray:
    """3x6: column j is the axis of u_j in ^S w^F = sum_j axis_j u_j (eqs. 4-12, 28).

    u1 about -f3; at the reference p1 = q1 (u2, u6), t3 = s3 = p3 (u3, u4), r2 = p2 (u5).
    """
    f3 = frame[2]
    p1, p2, p3 = frame if stinger is None else stinger
    return np.column_stack([-f3, p1, p3, p3, p2, p1])


def closure_map(geom: AssemblyGeometry) -> np.ndarray:
    """U_i (6x6) with u^i = U_i rho_dot at the reference (eqs. 4-12, 17-18).

    Rows 0-2 of the closure: w_F = -u1 f3 + u2 p1 + u3 t3 + u4 s3 + u5 r2 + u6 q1 (eq. 28).
    Rows 3-5: u1 f3 x r^{F_i A2} - (u4 s3 + u5 r2 + u6 q1) x l3 p2 = -v_A2,F.
    """
    f3 = geom.frame[2]
    p1, p2, p3 = geom.stinger_frame
    jac = np.zeros((6, 6))
    jac[:3] = joint_axes(geom.frame, geom.stinger_frame)
    rod = geom.l3 * p2
    jac[3:, 0] = np.cross(f3, geom.upper_stinger - geom.flexure)
    for j, axis in ((3, p3), (4, p2), (5, p1)):
        jac[3:, j] = -np.cross(axis, rod)
    rhs = np.vstack([rotation_map(), -point_map(geom.upper_stinger)])
    if np.linalg.cond(jac) > 1e12:
        raise ConfigError(f"actuators[{geom.name}]", "singular loop closure (check l2, l3 "
                          "and the cross-flexure frame)")
    return np.linalg.solve(jac, rhs)


def seed_to_rho(geom: AssemblyGeometry) -> np.ndarray:
    """d rho / d q^i = U_i^-1: the seed's coordinates of section 5.2 (actuator 1) to rho."""
    return np.linalg.inv(closure_map(geom))


def arm_body(actuator, geom: AssemblyGeometry, closure: np.ndarray) -> Body:
    """Arm A_i: w_A = w_F + u1 f3 (eq. 4), mass center A* (eq. 20) turning about F_i."""
    f3 = geom.frame[2]
    angular = rotation_map() + np.outer(f3, closure[0])
    lever = np.cross(f3, geom.arm_center - geom.flexure)
    velocity = point_map(geom.arm_center) + np.outer(lever, closure[0])
    inertia = geom.frame.T @ actuator.arm.inertia_matrix() @ geom.frame
    return Body(f"arm.{geom.name}", actuator.arm.mass, inertia, geom.arm_center, velocity,
                angular)


def pushrod_body(actuator, geom: AssemblyGeometry, closure: np.ndarray) -> Body:
    """Pushrod P_i: ^S w^P = u4 s3 + u5 r2 + u6 q1 (eq. 11), mass center P* (eq. 19)."""
    p1, p2, p3 = rod_frame = geom.stinger_frame
    arm = geom.pushrod_center - geom.lower_stinger
    angular = np.zeros((3, 6))
    velocity = np.zeros((3, 6))
    for j, axis in ((3, p3), (4, p2), (5, p1)):
        angular += np.outer(axis, closure[j])
        velocity += np.outer(np.cross(axis, arm), closure[j])
    inertia = rod_frame.T @ actuator.pushrod.inertia_matrix() @ rod_frame
    return Body(f"pushrod.{geom.name}", actuator.pushrod.mass, inertia, geom.pushrod_center,
                velocity, angular)


def coil_reaction_column(actuator, geom: AssemblyGeometry, closure: np.ndarray) -> np.ndarray:
    """Generalized force per ampere of the coil's reaction +F^C a1 on the arm at A3 (eq. 13)."""
    f1, _, f3 = geom.frame
    velocity = point_map(geom.coil) + np.outer(np.cross(f3, geom.coil - geom.flexure),
                                               closure[0])
    return velocity.T @ (actuator.force_constant * f1)


def assembly_closures(config):
    """Yield (actuator config, :class:`AssemblyGeometry`, closure map U_i) per assembly.

    Raises
    ------
    ConfigError
        ``actuators[i]`` when an assembly's loop closure is singular.
    """
    cm = config.flotor.mass_center
    for i, act in enumerate(config.actuators):
        geom = assembly_geometry(act, cm)
        try:
            closure = closure_map(geom)
        except ConfigError as exc:
            raise ConfigError(f"actuators[{i}]", exc.message) from None
        yield act, geom, closure


def aris_second_order(config) -> SecondOrderModel:
    """Eq. R1 of :mod:`.rigid` for an ARIS config (see the module docstring).

    Parameters
    ----------
    config : ArisConfig
        Rack, umbilicals (eqs. 30-59) and actuator assemblies (sections 2-4, eqs. 13-21).

    Returns
    -------
    SecondOrderModel
        M rho_ddot + D rho_dot + K rho = G w with the coil inputs ``u.<actuator>``, base and
        direct inputs, umbilical force outputs and the arm angles ``y.q1.<actuator>``.

    References
    ----------
    ARIS seed eqs. 4-21 (assemblies), 15 (flexure and coil GAFs), 30-59 (umbilicals).
    """
    scale = config.model.actuator_stiffness_scale
    bodies, coils, reactions, q1_rows = [], [], [], []
    stiffness = np.zeros((6, 6))
    for act, geom, closure in assembly_closures(config):
        bodies += [arm_body(act, geom, closure), pushrod_body(act, geom, closure)]
        gradient = closure[0]  # g_i = d q1 / d rho
        stiffness += scale * act.flexure_stiffness * np.outer(gradient, gradient)
        if act.stinger_stiffness is not None:  # joint springs on q2..q6 (section 3)
            stiffness += scale * closure[1:].T @ np.diag(act.stinger_stiffness) @ closure[1:]
        coils.append((act.name, geom.coil, -act.force_constant * geom.frame[0]))
        reactions.append(coil_reaction_column(act, geom, closure)
                         if act.coil_reaction == "arm" else np.zeros(6))
        q1_rows.append(gradient)
    model = assemble(config.flotor.mass, config.flotor.inertia_matrix(), umbilicals_of(config),
                     coils, bodies, extra_stiffness=stiffness,
                     bias_input=config.model.bias == "input")
    for k, column in enumerate(reactions):
        model.forcing[:, k] += column  # coil inputs come first (rigid.assemble)
    if q1_rows:
        names = [f"y.q1.{act.name}" for act in config.actuators]
        model.extra_outputs.append(OutputRows(names, np.array(q1_rows), np.zeros((len(names), 6))))
    return model


# --- the seed's actuator-1 formulas and the exact (nonlinear) closure, for checks ----------

def seed_umbilical_twist_map(l1, l2, l3, r_from_f1, rotation) -> np.ndarray:
    """Eqs. 43 and 56 as a 6x6 linear map from q^1 to [x; phi] of umbilical j.

    ``r_from_f1`` = (x_FU, y_FU, z_FU), the flotor attachment point from F_1 in f^1 components
    (eq. 39); ``rotation`` = R_j of eq. 1 (rows xi_i in s^1 components). The constants
    C_1..C_3 (eqs. 44-46) vanish when the attachment points are consistent.
    """
    x, y, z = r_from_f1
    eq43 = np.array([
        [y, 0.0, l1 - y, l1 - y - l3, z, 0.0],
        [-x, -z, x - l2, x - l2, 0.0, -z],
        [0.0, y - l1, 0.0, 0.0, l2 - x, y - l1 + l3]])
    eq56 = np.array([[0.0, 1, 0, 0, 0, 1], [0.0, 0, 0, 0, 1, 0], [-1.0, 0, 1, 1, 0, 0]])
    rot = np.asarray(rotation, float)
    return np.vstack([rot @ eq43, rot @ eq56])


def _axis_rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    from scipy.spatial.transform import Rotation  # closure checks only: slow to import

    return Rotation.from_rotvec(angle * np.asarray(axis, float)).as_matrix()


def chain_points(geom: AssemblyGeometry, q) -> dict[str, np.ndarray]:
    """Exact rotations and points of the chain with joint angles q (relative to F*_h).

    Rotations in the order of section 3 with the signs of eqs. 4-12: pushrod q4 about s3, q5
    about the moved 2, q6 about the moved 1; arm q2 about the moved p1, q3 about the moved 3;
    flotor -q1 about the moved f3. Keys: ``pushrod``, ``arm``, ``flotor`` (rotation matrices),
    ``upper_stinger``, ``flexure``, ``center`` (F*), ``arm_center``, ``pushrod_center``.
    """
    f3 = geom.frame[2]
    p1, p2, p3 = geom.stinger_frame
    rod = _axis_rotation(p3, q[3]) @ _axis_rotation(p2, q[4]) @ _axis_rotation(p1, q[5])
    arm = rod @ _axis_rotation(p1, q[1]) @ _axis_rotation(p3, q[2])
    flotor = arm @ _axis_rotation(f3, -q[0])
    upper = geom.lower_stinger + rod @ (geom.l3 * p2)  # eq. 18
    flexure = upper - arm @ (geom.upper_stinger - geom.flexure)  # eq. 17
    return {"pushrod": rod, "arm": arm, "flotor": flotor, "upper_stinger": upper,
            "flexure": flexure, "center": flexure - flotor @ geom.flexure,
            "arm_center": upper + arm @ (geom.arm_center - geom.upper_stinger),
            "pushrod_center": geom.lower_stinger + rod @ (geom.pushrod_center
                                                          - geom.lower_stinger)}


def chain_pose(geom: AssemblyGeometry, q) -> tuple[np.ndarray, np.ndarray]:
    """Exact flotor pose (F* displacement, rotation matrix) reached through the chain."""
    points = chain_points(geom, q)
    return points["center"], points["flotor"]


def solve_closure(geom: AssemblyGeometry, rho, guess=None) -> np.ndarray:
    """Joint angles q^i for the flotor pose rho (dp, rotation vector theta), exactly."""
    from scipy.optimize import fsolve  # closure checks only: not on the model-build path
    from scipy.spatial.transform import Rotation

    rho = np.asarray(rho, float)
    target = Rotation.from_rotvec(rho[3:])

    def residual(q):
        center, flotor = chain_pose(geom, q)
        rot_error = (target.inv() * Rotation.from_matrix(flotor)).as_rotvec()
        return np.concatenate([center - rho[:3], rot_error])

    start = closure_map(geom) @ rho if guess is None else guess
    solution, info, _, _ = fsolve(residual, start, xtol=1e-15, full_output=True)
    if np.abs(info["fvec"]).max() > 1e-12 * max(1.0, np.abs(rho).max()):
        raise ValueError("the loop closure did not converge for this flotor pose")
    return solution
