"""The sympy.physics.mechanics derivation of the generic ARIS assembly of
:mod:`.assembly_chain` (the open chain stator -> pushrod -> arm -> flotor, Kane's equations and
the closure kinematics, lambdified); the chain, its frames and loads are described in that
module's docstring. Imported only when the derivation is not in the cache.

References
----------
.. [1] ARIS seed (Rupert, Hampton, Beech, NASA TM, Part Three), sections 2-4, eqs. 4-21.
.. [2] Kane, T.R., Levinson, D.A., Dynamics: Theory and Applications, 1985, chapter 6.
"""

from __future__ import annotations

import sympy as sp
from sympy.physics import mechanics as me

from .symbolic_kane import frame_vector, lambdify_numpy


def _symbols(names):
    scalars = sp.symbols(" ".join(names), real=True)
    rs = sp.Matrix(3, 3, sp.symbols("rs0:9", real=True))
    c_f = sp.Matrix(sp.symbols("cf0:3", real=True))
    s_loc = sp.Matrix(sp.symbols("sl0:3", real=True))
    j_arm = sp.symbols("ja0:6", real=True)
    j_rod = sp.symbols("jr0:6", real=True)
    params = [*scalars, *rs, *c_f, *s_loc, *j_arm, *j_rod]
    return dict(zip(names, scalars, strict=True)), rs, c_f, s_loc, j_arm, j_rod, params


def _chain_frames(th, rs):
    """Local stator frame (basis p at the reference), pushrod, T, arm (a), alpha, flotor."""
    s = me.ReferenceFrame("Si")
    rod = me.ReferenceFrame("P")
    rod.orient_body_fixed(s, (th[3], th[4], th[5]), "321")
    tee = me.ReferenceFrame("T")
    tee.orient_axis(rod, rod.x, th[1])
    arm_a = me.ReferenceFrame("Aa")
    arm_a.orient_axis(tee, tee.z, th[2])
    alpha = me.ReferenceFrame("Al")
    alpha.orient_explicit(arm_a, rs.T)  # arm_a.dcm(alpha) = R_s^T: alpha_j = sum_k Rs[j,k] a_k
    flotor = me.ReferenceFrame("Fl")
    flotor.orient_axis(alpha, alpha.z, -th[0])
    return s, rod, tee, arm_a, alpha, flotor


def _chain_points(frames, p, c_f, s_loc):
    """Points of eqs. 14, 17-20 along the chain (velocities by the two-point theorem)."""
    s, rod, _, _, alpha, flotor = frames
    origin = me.Point("O")
    origin.set_vel(s, 0)
    lower = origin.locatenew("S", frame_vector(s, s_loc))
    lower.set_vel(s, 0)
    upper = lower.locatenew("A2", p["l3"] * rod.y)
    upper.v2pt_theory(lower, s, rod)
    flexure = upper.locatenew("F", -p["l2"] * alpha.x - p["l1"] * alpha.y)
    flexure.v2pt_theory(upper, s, alpha)
    center = flexure.locatenew("Fstar", -frame_vector(flotor, c_f))
    center.v2pt_theory(flexure, s, flotor)
    arm_cm = upper.locatenew("Astar", p["a1"] * alpha.x + p["a2"] * alpha.y)
    arm_cm.v2pt_theory(upper, s, alpha)
    rod_cm = lower.locatenew("Pstar", p["p2"] * rod.y)
    rod_cm.v2pt_theory(lower, s, rod)
    coil = flexure.locatenew("A3", (p["l1"] + p["l4"]) * alpha.y)
    coil.v2pt_theory(flexure, s, alpha)
    coil_f = flexure.locatenew("A3f", (p["l1"] + p["l4"]) * alpha.y)
    coil_f.v2pt_theory(flexure, s, flotor)  # the flotor's point at A3
    return origin, center, arm_cm, rod_cm, coil, coil_f


def _loads(frames, points, p, bodies, inputs):
    s, _, _, _, alpha, flotor = frames
    origin, _, arm_cm, rod_cm, coil, coil_f = points
    current, a_in, alpha_in = inputs[0], frame_vector(s, inputs[1:4]), frame_vector(s, inputs[4:7])
    th1 = me.dynamicsymbols("th1")
    loads = [(alpha, -p["k1"] * th1 * alpha.z), (flotor, p["k1"] * th1 * alpha.z),
             (coil, p["kf"] * current * alpha.x), (coil_f, -p["kf"] * current * alpha.x)]
    for body, cm in zip(bodies, (arm_cm, rod_cm), strict=True):
        loads.append((cm, -body.mass * (a_in + alpha_in.cross(cm.pos_from(origin)))))
        loads.append((body.frame, -body.central_inertia.dot(alpha_in)))
    return loads


def derive_chain_symbolic(param_names) -> dict:
    """The functions of :class:`~.assembly_chain.ChainDerivation` (sympy, ~6 s); the scalar
    parameters named ``param_names`` (``assembly_chain.PARAM_NAMES``) in that order."""
    t = me.dynamicsymbols._t
    th, w = me.dynamicsymbols("th1:7"), me.dynamicsymbols("w1:7")
    p, rs, c_f, s_loc, j_arm, j_rod, params = _symbols(param_names)
    frames = _chain_frames(th, rs)
    s, rod, _, _, alpha, flotor = frames
    points = _chain_points(frames, p, c_f, s_loc)
    arm = me.RigidBody("arm", points[2], alpha, p["ma"], (me.inertia(alpha, *j_arm), points[2]))
    pushrod = me.RigidBody("rod", points[3], rod, p["mp"], (me.inertia(rod, *j_rod), points[3]))
    inputs = [me.dynamicsymbols("cur"), *me.dynamicsymbols("ain0:3"),
              *me.dynamicsymbols("alin0:3")]
    kane = me.KanesMethod(s, q_ind=th, u_ind=w,
                          kd_eqs=[a.diff(t) - b for a, b in zip(th, w, strict=True)])
    kane.kanes_equations([arm, pushrod], _loads(frames, points, p, [arm, pushrod], inputs))
    ths, ws = [sp.Symbol(f"t{k}") for k in range(6)], [sp.Symbol(f"v{k}") for k in range(6)]
    rr = [sp.Symbol(f"r{k}") for k in range(7)]
    plain = {**dict(zip(th, ths, strict=True)), **dict(zip(w, ws, strict=True)),
             **dict(zip(inputs, rr, strict=True)),
             **{a.diff(t): b for a, b in zip(th, ws, strict=True)}}
    twist = sp.Matrix.vstack(points[1].vel(s).to_matrix(s), flotor.ang_vel_in(s).to_matrix(s))
    jac = me.msubs(twist, plain).jacobian(ws)  # twist = J(theta) theta_dot: linear in ws
    pose = [me.msubs(points[1].pos_from(points[0]).to_matrix(s), plain),
            me.msubs(s.dcm(flotor), plain)]
    mass, forcing = me.msubs(kane.mass_matrix, plain), me.msubs(kane.forcing, plain)
    return {"pose": lambdify_numpy([ths, params], pose),
            "jacobian": lambdify_numpy([ths, params], jac),
            "mass": lambdify_numpy([ths, params], mass),
            "forcing": lambdify_numpy([ths, ws, rr, params], forcing)}
