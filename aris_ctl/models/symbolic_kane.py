"""The sympy.physics.mechanics derivation of :mod:`.symbolic` (Kane's equations of the flotor,
their linearization and the lambdified functions); see that module's docstring for the model
and the equations. Imported only when a structure is not in the derivation cache.

References
----------
.. [1] Kane, T.R., Levinson, D.A., Dynamics: Theory and Applications, McGraw-Hill, 1985.
.. [2] ARIS seed (Rupert, Hampton, Beech, NASA TM, Part Three), eqs. 13-16, 30-59.
.. [3] MIM seed, NASA/TM-1999-208906, eqs. 1-48 and 128-204.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp
from sympy.physics import mechanics as me

# the order of _nonlinear_functions' results (fields of symbolic.Derivation)
_NONLINEAR = ("twist_jacobians", "mass", "forcing", "qdot", "twist", "accel", "position",
              "theta", "omega")


def frame_vector(frame, comps):
    """The vector of components ``comps`` in ``frame`` (also :mod:`.assembly_chain_kane`'s)."""
    return comps[0] * frame.x + comps[1] * frame.y + comps[2] * frame.z


def _vex(w: sp.Matrix) -> sp.Matrix:
    return sp.Matrix([w[2, 1], w[0, 2], w[1, 0]])


def _symbol_matrix(name: str, rows: int, cols: int) -> sp.Matrix:
    return sp.Matrix(rows, cols, lambda i, j: sp.Symbol(f"{name}_{i}{j}", real=True))


def _plain(dyn, prefix):
    return [sp.Symbol(f"{prefix}{k}", real=True) for k in range(len(dyn))]


def lambdify_numpy(args, expr):
    """numpy code of ``expr`` with common subexpressions (what the derivation cache stores)."""
    return sp.lambdify(args, expr, modules="numpy", cse=True)


@dataclass
class _Kinematics:
    """Frames, points and the kinematic differential equations."""

    q: list
    u: list
    stator: me.ReferenceFrame
    flotor: me.ReferenceFrame
    origin: me.Point
    cm: me.Point
    kd: list
    dcm: sp.Matrix  # ^S C^F: S components = dcm * F components
    theta_u: sp.Matrix  # umbilical twist angle vector
    theta_u_dot: sp.Matrix


def _kinematics() -> _Kinematics:
    """Body-123 angles q4..q6 of F in S; u4..u6 = F components of ^S omega^F."""
    t = me.dynamicsymbols._t
    q, u = me.dynamicsymbols("q1:7"), me.dynamicsymbols("u1:7")
    stator, flotor = me.ReferenceFrame("S"), me.ReferenceFrame("F")
    flotor.orient_body_fixed(stator, q[3:], "123")
    w_q = flotor.ang_vel_in(stator)
    kd = [q[i].diff(t) - u[i] for i in range(3)]
    kd += [w_q.dot(e) - u[3 + i] for i, e in enumerate((flotor.x, flotor.y, flotor.z))]
    flotor.set_ang_vel(stator, frame_vector(flotor, u[3:]))
    origin = me.Point("O")
    origin.set_vel(stator, 0)
    cm = origin.locatenew("Fstar", frame_vector(stator, q[:3]))
    cm.set_vel(stator, frame_vector(stator, u[:3]))
    dcm = stator.dcm(flotor)
    # Q_dot = Q skew(omega_F) with omega_F = (u4, u5, u6) in F components (exact).
    dcm_dot = dcm * sp.Matrix([[0, -u[5], u[4]], [u[5], 0, -u[3]], [-u[4], u[3], 0]])
    return _Kinematics(q, u, stator, flotor, origin, cm, kd, dcm, _vex(dcm - dcm.T) / 2,
                       _vex(dcm_dot - dcm_dot.T) / 2)


def _output_rotation_vector(dcm: sp.Matrix) -> sp.Matrix:
    """theta = vex(Q - Q^T) / sqrt(1 + tr Q) (ARIS seed eq. 51) = 2 x Euler-parameter vector."""
    return _vex(dcm - dcm.T) / sp.sqrt(1 + dcm.trace())


def _umbilical_twist(j, kin: _Kinematics):
    """Flotor point F_Uj, s = [displacement of F_Uj; theta_u] and its exact rate (S comps).

    ARIS seed eqs. 43, 47, 56, 57 before the rotation into the umbilical frame R_j.
    """
    r = sp.Matrix(sp.symbols(f"ru{j}_0:3", real=True))
    point = kin.cm.locatenew(f"U{j}", frame_vector(kin.flotor, r))
    point.v2pt_theory(kin.cm, kin.stator, kin.flotor)
    disp = point.pos_from(kin.origin).to_matrix(kin.stator) - r
    rate = point.vel(kin.stator).to_matrix(kin.stator)
    return point, list(r), sp.Matrix.vstack(disp, kin.theta_u), sp.Matrix.vstack(
        rate, kin.theta_u_dot)


def _umbilical_loads(j, kin: _Kinematics, full: bool):
    """Loads of umbilical j: placeholder wrench inputs, or eq. 36 substituted (``full``).

    The wrench [F; M] (S components, force at F_Uj, moment on F) is the stator-component form
    of eq. 36: B^T (-(K_j B s + C_j B s_dot) + [F_b; M_b]) = -(Ks s + Cs s_dot) + b_S with
    B = blockdiag(R_j, R_j), Ks = B^T K_j B, Cs = B^T C_j B (eqs. 62-64), b_S = B^T [F_b; M_b].
    With ``full=False`` the wrench enters Kane's equations as six input symbols w_j (Kane's
    generalized active forces are linear in it) and eq. 36 is applied numerically; with
    ``full=True`` it is substituted symbolically (Ks, Cs symbols; b_S inputs).
    """
    point, r, s, s_dot = _umbilical_twist(j, kin)
    if full:
        k, c = _symbol_matrix(f"K{j}", 6, 6), _symbol_matrix(f"C{j}", 6, 6)
        inputs = list(me.dynamicsymbols(f"b{j}_0:6"))
        wrench = -(k * s + c * s_dot) + sp.Matrix(inputs)
        params = r + list(k) + list(c)
    else:
        inputs = list(me.dynamicsymbols(f"w{j}_0:6"))
        wrench, params = sp.Matrix(inputs), r
    loads = [(point, frame_vector(kin.stator, wrench[:3, 0])),
             (kin.flotor, frame_vector(kin.stator, wrench[3:, 0]))]
    return loads, params, inputs


def _actuator_loads(i, kin: _Kinematics):
    """Point force fixed in F, per ampere, at a flotor-fixed point (MIM seed eqs. 13-14)."""
    r = sp.symbols(f"ra{i}_0:3", real=True)
    f = sp.symbols(f"fa{i}_0:3", real=True)
    current = me.dynamicsymbols(f"i{i}")
    point = kin.cm.locatenew(f"A{i}", frame_vector(kin.flotor, r))
    point.v2pt_theory(kin.cm, kin.stator, kin.flotor)
    return [(point, current * frame_vector(kin.flotor, f))], list(r) + list(f), current


def _base_inputs():
    return [me.dynamicsymbols(f"{n}0:3") for n in ("a_in", "alpha_in", "a_d", "alpha_d")]


def _base_and_direct_loads(kin: _Kinematics, mass, dyadic):
    """Base motion a_in, alpha_in as inertia loads (omega_S = 0); direct a_d, alpha_d.

    ^N a^{F*} = ^S a^{F*} + a_in + alpha_in x r^{O F*}, ^N alpha^F = ^S alpha^F + alpha_in;
    F_D = m a_d, M_D = I . alpha_d (MIM seed eqs. 40-42).
    """
    a_in, alpha_in, a_d, alpha_d = _base_inputs()
    s = kin.stator
    acc_base = frame_vector(s, a_in) + frame_vector(s, alpha_in).cross(kin.cm.pos_from(kin.origin))
    loads = [(kin.cm, -mass * acc_base + mass * frame_vector(s, a_d)),
             (kin.flotor, dyadic.dot(frame_vector(s, alpha_d) - frame_vector(s, alpha_in)))]
    return loads, [*a_in, *alpha_in, *a_d, *alpha_d]


def derive_symbolic(n_umbilicals: int, n_actuators: int, full: bool) -> dict:
    """The fields of :class:`~.symbolic.Derivation` for one structure (sympy, ~3-20 s)."""
    kin = _kinematics()
    kane = me.KanesMethod(kin.stator, q_ind=kin.q, u_ind=kin.u, kd_eqs=kin.kd)
    mass = sp.Symbol("m", positive=True)
    moments = sp.symbols("Ixx Iyy Izz Ixy Iyz Izx", real=True)
    dyadic = me.inertia(kin.flotor, *moments)
    body = me.RigidBody("flotor", kin.cm, kin.flotor, mass, (dyadic, kin.cm))
    loads, base = _base_and_direct_loads(kin, mass, dyadic)
    params, currents, umb_inputs = [mass, *moments], [], []
    for i in range(n_actuators):
        more, p, current = _actuator_loads(i, kin)
        loads, params, currents = loads + more, params + p, currents + [current]
    for j in range(n_umbilicals):
        more, p, w = _umbilical_loads(j, kin, full)
        loads, params, umb_inputs = loads + more, params + p, umb_inputs + w
    inputs = currents + base + umb_inputs
    kane.kanes_equations([body], loads)
    linear, lin_order = _linearized(kane, kin, inputs, params)
    out_theta = _output_rotation_vector(kin.dcm)
    jac = out_theta.jacobian(kin.q[3:]).subs({x: 0 for x in kin.q})
    functions = dict(zip(_NONLINEAR, _nonlinear_functions(kane, kin, inputs, params, out_theta),
                         strict=True))
    return {"params": params, "inputs": inputs, "linear": linear, "lin_order": lin_order,
            "theta_jacobian": np.array(jac.evalf(), dtype=float), **functions}


def _linearized(kane, kin: _Kinematics, inputs, params):
    """sympy Linearizer at q = u = 0, every input zero: f(params) -> (M, A, B)."""
    t = me.dynamicsymbols._t
    lin = kane.to_linearizer(linear_solver="LU")
    states = [*kin.q, *kin.u]
    op = {x: 0 for x in states + [x.diff(t) for x in states]}
    op.update({r: 0 for r in lin.r})
    m_lin, a_lin, b_lin = lin.linearize(op_point=op, A_and_B=False)
    order = [list(lin.r).index(r) for r in inputs]
    return lambdify_numpy([params], [m_lin, a_lin, b_lin]), order


def _twist_functions(kin: _Kinematics, plain):
    """Generic umbilical at r: f(r) -> [ds/dq, dsdot/dq, dsdot/du] at 0; f(q, u, r) -> [s; sdot].

    Derived once for a symbolic attachment point, so the cost does not grow with the number
    of umbilicals.
    """
    _, r, s, s_dot = _umbilical_twist("g", kin)
    zero = {x: 0 for x in [*kin.q, *kin.u]}
    jac = [s.jacobian(kin.q).subs(zero), s_dot.jacobian(kin.q).subs(zero),
           s_dot.jacobian(kin.u).subs(zero)]
    stacked = me.msubs(sp.Matrix.vstack(s, s_dot), plain)
    qs, us = [plain[x] for x in kin.q], [plain[x] for x in kin.u]
    return lambdify_numpy([r], jac), lambdify_numpy([qs, us, r], stacked)


def _nonlinear_functions(kane, kin: _Kinematics, inputs, params, out_theta):
    """Lambdified (cse) mass matrix, forcing, kinematics, twists and sensor acceleration."""
    t = me.dynamicsymbols._t
    q, u = kin.q, kin.u
    qs, us, uds, rs = _plain(q, "q"), _plain(u, "u"), _plain(u, "ud"), _plain(inputs, "r")
    plain = {**dict(zip(q, qs, strict=True)), **dict(zip(u, us, strict=True)),
             **dict(zip(inputs, rs, strict=True))}
    qd_to_u = kane.kindiffdict()
    mass = lambdify_numpy([qs, us, params], me.msubs(kane.mass_matrix, plain))
    forcing = lambdify_numpy([qs, us, rs, params], me.msubs(kane.forcing, plain))
    qdot = lambdify_numpy([qs, us], me.msubs(sp.Matrix([qd_to_u[x.diff(t)] for x in q]), plain))
    twist_jacobians, twist = _twist_functions(kin, plain)
    r_e = sp.symbols("rE_0:3", real=True)
    point = kin.cm.locatenew("E", frame_vector(kin.flotor, r_e))
    point.v2pt_theory(kin.cm, kin.stator, kin.flotor)
    a_in, alpha_in = _base_inputs()[:2]
    acc = (point.a2pt_theory(kin.cm, kin.stator, kin.flotor) + frame_vector(kin.stator, a_in)
           + frame_vector(kin.stator, alpha_in).cross(point.pos_from(kin.origin)))
    plain_ud = {x.diff(t): s for x, s in zip(u, uds, strict=True)}
    acc_m = me.msubs(acc.to_matrix(kin.stator), qd_to_u, plain_ud, plain)
    accel = lambdify_numpy([qs, us, uds, rs, params, r_e], acc_m)
    position = lambdify_numpy([qs, r_e],
                         me.msubs(point.pos_from(kin.origin).to_matrix(kin.stator), plain))
    theta = lambdify_numpy([qs], me.msubs(out_theta, plain))
    omega = lambdify_numpy([qs, us],
                      me.msubs(kin.flotor.ang_vel_in(kin.stator).to_matrix(kin.stator), plain))
    return twist_jacobians, mass, forcing, qdot, twist, accel, position, theta, omega
