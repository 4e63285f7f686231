"""Independent Kane's-method derivation of the flotor with sympy.physics.mechanics.

This module rederives the equations of motion of the isolated body (MIM flotor, ARIS rack)
with exact rigid-body kinematics and :class:`sympy.physics.mechanics.KanesMethod`, linearizes
them with sympy's :class:`~sympy.physics.mechanics.linearize.Linearizer`, and integrates the
nonlinear equations with :func:`scipy.integrate.solve_ivp`. It shares no code with the fast
numeric build (:mod:`.rigid`, :mod:`.umbilicals`), only the config schema, so the tests can
compare the two entry by entry.

Model (what the derivation contains)
------------------------------------
* Frames: the stator frame S (the frame in which Kane's equations are formed) and the flotor
  frame F, oriented by body-fixed 1-2-3 angles q4, q5, q6. O is the stator point at the home
  position F*_h of the flotor mass center. Coordinates q1..q3 are the S components of
  r^{O F*}; generalized speeds u1..u3 = S components of ^S v^{F*}, u4..u6 = F components of
  ^S omega^F (so the mass matrix is the constant diag(m I, J)).
* Base motion (choice documented here): the stator's angular velocity is neglected
  (docs/conventions.md, both seeds), so for any point P moving relative to S
  ^N a^P = ^S a^P + a_in + alpha_in x r^{OP} and ^N alpha^F = ^S alpha^F + alpha_in,
  ^N omega^F = ^S omega^F. The partial velocities in N and in S coincide because the stator
  motion is prescribed (independent of u). Kane's generalized inertia forces in N therefore
  equal those formed in S plus the loads -m (a_in + alpha_in x r^{OF*}) at F* and
  -I^F . alpha_in on F, which are added as applied loads (the "inertial acceleration written
  as a_S plus relative terms" option) [1]_.
* Umbilical j (ARIS seed eqs. 30-36, 43, 47, 51, 56-57 [2]_): frame rows R_j, flotor point
  F_Uj fixed in F at r_j from F*, s = [r^{O F_Uj} - r_j; theta_u] in S components and its
  exact time derivative s_dot; [x; phi] = B s, B = blockdiag(R_j, R_j). The twist angle is
  theta_u = vex(Q - Q^T) / 2 (Q = ^S C^F): eq. 51 without its sqrt(1 + tr Q) normalization,
  exact to first order (sin(angle) times the axis; the normalized form is exactly
  2 x the Euler-parameter vector, MIM seed eqs. 26-30 [3]_, and is what the simulation
  reports as theta; it only changes third-order terms and makes the rates ~20 times larger
  expressions). Wrench on the flotor (eq. 36 with the restoring sign), in S components:
  B^T (-(K_j B s + C_j B s_dot) + [F_b; M_b]) = -(Ks s + Cs s_dot) + b_S with
  Ks = B^T K_j B, Cs = B^T C_j B (eqs. 62-64) formed numerically from the config's full 6x6
  K_j, C_j; force at F_Uj, moment on F.

  Kane's generalized active forces are linear in the wrench, so by default each umbilical
  enters KanesMethod as six wrench input symbols w_j (one derivation per structure, no K or C
  symbols). The nonlinear model evaluates eq. 36 numerically at every step; the linearization
  is the Linearizer's (for the flotor and the wrench inputs, B_w = the partial velocities at
  the reference) composed with the sympy Jacobians of s, s_dot at the reference:
  K_q = -A_q + B_w (Ks ds/dq + Cs dsdot/dq), D_u = -A_u + B_w Cs dsdot/du (chain rule; the
  wrench is zero at the linearization point so dB_w/dq never enters). ``full=True`` instead
  substitutes eq. 36 with symbolic Ks, Cs (72 symbols per umbilical) and bias inputs b_S
  before KanesMethod, so sympy's Linearizer does everything; it is ~10 s per umbilical and
  serves as a cross-check in the tests (both agree with the numeric build to 1e-15).
* Actuators: a point fixed in F with a force per ampere fixed in F (MIM Lorentz actuators,
  MIM seed eqs. 13-14, 44, 46; ARIS coils with ``coil_reaction: none``, the coil force -F^C a1
  at A3 alone, ARIS seed eqs. 13-14). ARIS assemblies with the coil reaction on the arm (the
  default) are Kane open chains of their own -- arm, pushrod, cross-flexure and stinger
  springs, the coil pair on the arm and the flotor -- closed numerically and embedded in the
  flotor's equations (:mod:`.assembly_chain`, eq. C1 there).
* Direct disturbances (MIM seed eqs. 41-42): F_D = m a_d at F*, M_D = I^F . alpha_d (a_d,
  alpha_d in S components).

Mass, inertia, attachment and actuator points and force vectors are sympy symbols, so one
derivation serves every config with the same numbers of umbilicals and actuators (cached per
structure, :func:`derive`); numbers are substituted by lambdified functions (``cse=True``).
Linearization: at q = u = 0 with every input (currents, base motion, disturbances, umbilical
wrenches or biases) zero, so K excludes the geometric stiffness of the bias loads, as the
linear model does (the bias is treated as first-order). Body-123 angles map to theta with
dtheta/dq = I at zero (checked at derivation time) and the generalized speeds to rho_dot by
the linearized kinematic equations; the result is transformed into rho = [dp, theta]
exactly (:func:`_to_rho`).

Cost: derivation ~3 s for MIM (1 umbilical, 8 actuators), ~20 s for ARIS (13 umbilicals; the
Linearizer's Jacobian with respect to the inputs dominates) plus ~6 s for the generic
assembly; both are cached on disk (:mod:`.derivation_cache`), a later process loads them in
~30 ms.

References
----------
.. [1] Kane, T.R., Levinson, D.A., Dynamics: Theory and Applications, McGraw-Hill, 1985
   (generalized active and inertia forces, chapters 4-6).
.. [2] ARIS seed (Rupert, Hampton, Beech, NASA TM, Part Three), eqs. 13-16, 30-59.
.. [3] MIM seed, NASA/TM-1999-208906, eqs. 1-48 and the Kane derivation, eqs. 128-204.
.. [4] SymPy documentation, sympy.physics.mechanics: KanesMethod, Linearizer
   (``KanesMethod.to_linearizer``, ``Linearizer.linearize``), ``lambdify(cse=True)``.
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass, field

import numpy as np
import sympy as sp
from sympy.physics import mechanics as me

from ..config.schema import frame_matrix
from .rigid import BASE_INPUTS, DIRECT_INPUTS, SecondOrderModel

AXES = "xyz"


# --------------------------------------------------------------------------------------------
# Symbolic derivation (one per structure)
# --------------------------------------------------------------------------------------------


@dataclass
class Derivation:
    """What :func:`derive` builds once per (n_umbilicals, n_actuators, full)."""

    n_umbilicals: int
    n_actuators: int
    full: bool  # True: umbilical laws substituted before the Linearizer
    params: list  # parameter symbols, order of :func:`config_data`
    inputs: list  # input dynamicsymbols: currents, a_in, alpha_in, a_d, alpha_d, umbilical
    linear: object  # f(params) -> [M, A, B] of the Linearizer's implicit form
    lin_order: list  # position in the Linearizer's r of each entry of ``inputs``
    twist_jacobians: object  # f(r_j) -> [ds/dq, dsdot/dq, dsdot/du] at 0, any umbilical
    mass: object  # f(q, u, params) -> 6x6 mass matrix (u basis)
    forcing: object  # f(q, u, r, params) -> 6 (r: inputs, umbilical wrenches)
    qdot: object  # f(q, u) -> qdot
    twist: object  # f(q, u, r_j) -> [s_j; sdot_j] (12) of an umbilical at r_j
    accel: object  # f(q, u, ud, r, params, r_E) -> inertial acceleration of E, S components
    position: object  # f(q, r_E) -> r^{O E}, S components
    theta: object  # f(q) -> rotation vector (eq. 51) = 2 x Euler-parameter vector
    omega: object  # f(q, u) -> ^S omega^F, S components
    theta_jacobian: np.ndarray  # d theta / d(q4..q6) at zero
    seconds: float = 0.0


def _vec(frame, comps):
    return comps[0] * frame.x + comps[1] * frame.y + comps[2] * frame.z


def _vex(w: sp.Matrix) -> sp.Matrix:
    return sp.Matrix([w[2, 1], w[0, 2], w[1, 0]])


def _symbol_matrix(name: str, rows: int, cols: int) -> sp.Matrix:
    return sp.Matrix(rows, cols, lambda i, j: sp.Symbol(f"{name}_{i}{j}", real=True))


def _plain(dyn, prefix):
    return [sp.Symbol(f"{prefix}{k}", real=True) for k in range(len(dyn))]


def _lambdify(args, expr):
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
    flotor.set_ang_vel(stator, _vec(flotor, u[3:]))
    origin = me.Point("O")
    origin.set_vel(stator, 0)
    cm = origin.locatenew("Fstar", _vec(stator, q[:3]))
    cm.set_vel(stator, _vec(stator, u[:3]))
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
    point = kin.cm.locatenew(f"U{j}", _vec(kin.flotor, r))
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
    loads = [(point, _vec(kin.stator, wrench[:3, 0])),
             (kin.flotor, _vec(kin.stator, wrench[3:, 0]))]
    return loads, params, inputs


def _actuator_loads(i, kin: _Kinematics):
    """Point force fixed in F, per ampere, at a flotor-fixed point (MIM seed eqs. 13-14)."""
    r = sp.symbols(f"ra{i}_0:3", real=True)
    f = sp.symbols(f"fa{i}_0:3", real=True)
    current = me.dynamicsymbols(f"i{i}")
    point = kin.cm.locatenew(f"A{i}", _vec(kin.flotor, r))
    point.v2pt_theory(kin.cm, kin.stator, kin.flotor)
    return [(point, current * _vec(kin.flotor, f))], list(r) + list(f), current


def _base_inputs():
    return [me.dynamicsymbols(f"{n}0:3") for n in ("a_in", "alpha_in", "a_d", "alpha_d")]


def _base_and_direct_loads(kin: _Kinematics, mass, dyadic):
    """Base motion a_in, alpha_in as inertia loads (omega_S = 0); direct a_d, alpha_d.

    ^N a^{F*} = ^S a^{F*} + a_in + alpha_in x r^{O F*}, ^N alpha^F = ^S alpha^F + alpha_in;
    F_D = m a_d, M_D = I . alpha_d (MIM seed eqs. 40-42).
    """
    a_in, alpha_in, a_d, alpha_d = _base_inputs()
    s = kin.stator
    acc_base = _vec(s, a_in) + _vec(s, alpha_in).cross(kin.cm.pos_from(kin.origin))
    loads = [(kin.cm, -mass * acc_base + mass * _vec(s, a_d)),
             (kin.flotor, dyadic.dot(_vec(s, alpha_d) - _vec(s, alpha_in)))]
    return loads, [*a_in, *alpha_in, *a_d, *alpha_d]


def derive(n_umbilicals: int, n_actuators: int, full: bool = False) -> Derivation:
    """Kane's equations, their linearization and lambdified functions for one structure.

    Parameters
    ----------
    n_umbilicals, n_actuators : int
        Numbers of umbilicals and of point-force actuators. Cached: every config of this shape
        reuses the result.
    full : bool
        Substitute the umbilical law (eq. 36) symbolically before the Linearizer (slower,
        ~10 s per umbilical; a cross-check of the default chain-rule treatment).

    Returns
    -------
    Derivation

    References
    ----------
    .. [1] Kane & Levinson (1985), chapter 6 (Kane's equations).
    .. [2] SymPy docs, ``KanesMethod.kanes_equations``, ``KanesMethod.to_linearizer``.
    """
    return _derive(int(n_umbilicals), int(n_actuators), bool(full))


_FUNCTIONS = ("linear", "twist_jacobians", "mass", "forcing", "qdot", "twist", "accel",
              "position", "theta", "omega")


@functools.lru_cache(maxsize=None)
def _derive(n_umbilicals: int, n_actuators: int, full: bool) -> Derivation:
    """The derivation from the disk cache (:mod:`.derivation_cache`) or derived and stored."""
    from . import derivation_cache as cache

    start = time.perf_counter()
    key = cache.cache_key("flotor", n_umbilicals=n_umbilicals, n_actuators=n_actuators,
                          full=full)
    hit = cache.load(key)
    if hit is not None:
        functions, data = hit
        return Derivation(n_umbilicals, n_actuators, full, [], [], lin_order=data["lin_order"],
                          theta_jacobian=np.array(data["theta_jacobian"], float),
                          seconds=time.perf_counter() - start, **functions)
    deriv = _derive_symbolic(n_umbilicals, n_actuators, full)
    cache.store(key, {name: getattr(deriv, name) for name in _FUNCTIONS},
                {"lin_order": list(deriv.lin_order),
                 "theta_jacobian": deriv.theta_jacobian.tolist()})
    return deriv


def _derive_symbolic(n_umbilicals: int, n_actuators: int, full: bool) -> Derivation:
    start = time.perf_counter()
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
    deriv = Derivation(n_umbilicals, n_actuators, full, params, inputs, linear, lin_order,
                       *_nonlinear_functions(kane, kin, inputs, params, out_theta),
                       theta_jacobian=np.array(jac.evalf(), dtype=float))
    deriv.seconds = time.perf_counter() - start
    return deriv


def _linearized(kane, kin: _Kinematics, inputs, params):
    """sympy Linearizer at q = u = 0, every input zero: f(params) -> (M, A, B)."""
    t = me.dynamicsymbols._t
    lin = kane.to_linearizer(linear_solver="LU")
    states = [*kin.q, *kin.u]
    op = {x: 0 for x in states + [x.diff(t) for x in states]}
    op.update({r: 0 for r in lin.r})
    m_lin, a_lin, b_lin = lin.linearize(op_point=op, A_and_B=False)
    order = [list(lin.r).index(r) for r in inputs]
    return _lambdify([params], [m_lin, a_lin, b_lin]), order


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
    return _lambdify([r], jac), _lambdify([qs, us, r], stacked)


def _nonlinear_functions(kane, kin: _Kinematics, inputs, params, out_theta):
    """Lambdified (cse) mass matrix, forcing, kinematics, twists and sensor acceleration."""
    t = me.dynamicsymbols._t
    q, u = kin.q, kin.u
    qs, us, uds, rs = _plain(q, "q"), _plain(u, "u"), _plain(u, "ud"), _plain(inputs, "r")
    plain = {**dict(zip(q, qs, strict=True)), **dict(zip(u, us, strict=True)),
             **dict(zip(inputs, rs, strict=True))}
    qd_to_u = kane.kindiffdict()
    mass = _lambdify([qs, us, params], me.msubs(kane.mass_matrix, plain))
    forcing = _lambdify([qs, us, rs, params], me.msubs(kane.forcing, plain))
    qdot = _lambdify([qs, us], me.msubs(sp.Matrix([qd_to_u[x.diff(t)] for x in q]), plain))
    twist_jacobians, twist = _twist_functions(kin, plain)
    r_e = sp.symbols("rE_0:3", real=True)
    point = kin.cm.locatenew("E", _vec(kin.flotor, r_e))
    point.v2pt_theory(kin.cm, kin.stator, kin.flotor)
    a_in, alpha_in = _base_inputs()[:2]
    acc = point.a2pt_theory(kin.cm, kin.stator, kin.flotor) + _vec(kin.stator, a_in) + _vec(
        kin.stator, alpha_in).cross(point.pos_from(kin.origin))
    plain_ud = {x.diff(t): s for x, s in zip(u, uds, strict=True)}
    acc_m = me.msubs(acc.to_matrix(kin.stator), qd_to_u, plain_ud, plain)
    accel = _lambdify([qs, us, uds, rs, params, r_e], acc_m)
    position = _lambdify([qs, r_e],
                         me.msubs(point.pos_from(kin.origin).to_matrix(kin.stator), plain))
    theta = _lambdify([qs], me.msubs(out_theta, plain))
    omega = _lambdify([qs, us],
                      me.msubs(kin.flotor.ang_vel_in(kin.stator).to_matrix(kin.stator), plain))
    return twist_jacobians, mass, forcing, qdot, twist, accel, position, theta, omega


# --------------------------------------------------------------------------------------------
# Numbers of a config
# --------------------------------------------------------------------------------------------


@dataclass
class ConfigData:
    """The numbers of one config, in the order of a :class:`Derivation`'s symbols."""

    params: np.ndarray  # m, inertia (6), actuators (point, force/A), umbilicals (point[, K, C])
    stiffness: list  # Ks_j = B^T K_j B, stator components (6x6 each)
    damping: list  # Cs_j
    bias: list  # b_S,j = B^T [F_b; M_b] (6 each)
    umbilical_points: list  # F_Uj relative to F*_h
    input_names: list  # u.<coil>..., w.a_in.*, w.alpha_in.*, w.a_d.*, w.alpha_d.*
    accel_point: np.ndarray  # E relative to F*_h
    bias_mode: str
    # MIM seed (eqs. 172, 174, 185-186): the biases act at the mass centre, not at F_U
    bias_at_mass_center: bool = False
    # positions in input_names of the point-force currents (the derivation's current inputs)
    point_currents: list = field(default_factory=list)
    # ARIS assemblies with coil_reaction: arm: (position of the current, ChainNumbers)
    assemblies: list = field(default_factory=list)

    def flotor_inputs(self, w) -> np.ndarray:
        """The derivation's inputs (point currents, base, direct) from a vector in
        ``input_names`` order."""
        n_cur = len(self.point_currents) + len(self.assemblies)
        return np.concatenate([np.asarray(w)[self.point_currents], np.asarray(w)[n_cur:]])


def is_point_actuator(config, actuator) -> bool:
    """MIM coils and ARIS coils with ``coil_reaction: none`` are point forces on the flotor;
    ARIS assemblies with the reaction on the arm are chains (:mod:`.assembly_chain`)."""
    return config.system == "mim" or actuator.coil_reaction == "none"


def actuator_points(config) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """(name, point from F*_h, force on the flotor per ampere, fixed in F) of each point actuator.

    MIM: the Lorentz force -L l x B at B_i (MIM seed eq. 14). ARIS with ``coil_reaction: none``
    (massless, stiffness-free assemblies only): the coil force alone, -F^C a1^i at
    A3^i = F_i + (l1 + l4) f2^i with a1^i = f1^i at the reference (ARIS seed eqs. 13-15).
    ARIS assemblies with ``coil_reaction: arm`` are not point actuators (see
    :func:`assembly_numbers`).

    References
    ----------
    .. [1] MIM seed eq. 14; ARIS seed eqs. 13-15.
    """
    cm = np.asarray(config.flotor.mass_center, float)
    out = []
    for a in config.actuators:
        if not is_point_actuator(config, a):
            continue
        if config.system == "mim":
            out.append((a.name, np.asarray(a.location) - cm, a.force_per_amp()))
        else:
            f = frame_matrix(a.cross_flexure.frame)
            point = np.asarray(a.cross_flexure.point) + (a.l1 + a.l4) * f[1]
            out.append((a.name, point - cm, -a.force_constant * f[0]))
    return out


def config_data(config, full: bool = False) -> ConfigData:
    """Numeric parameter vector and umbilical data of ``config`` (SI, from the schema)."""
    cm = np.asarray(config.flotor.mass_center, float)
    j = config.flotor.inertia_matrix()
    params = [config.flotor.mass, j[0, 0], j[1, 1], j[2, 2], j[0, 1], j[1, 2], j[2, 0]]
    actuators = actuator_points(config)
    for _, r, f in actuators:
        params += list(r) + list(f)
    ks, cs, bs, points = [], [], [], []
    for u in config.umbilicals:
        b = np.kron(np.eye(2), frame_matrix(u.frame))  # blockdiag(R_j, R_j)
        ks.append(b.T @ np.asarray(u.stiffness, float) @ b)
        cs.append(b.T @ np.asarray(u.damping, float) @ b)
        bs.append(b.T @ np.concatenate([u.bias_force, u.bias_moment]))
        points.append(np.asarray(u.flotor_point, float) - cm)
        params += list(points[-1])
        if full:
            params += list(ks[-1].ravel()) + list(cs[-1].ravel())
    names = [f"u.{a.name}" for a in config.actuators] + BASE_INPUTS + DIRECT_INPUTS
    acc = config.sensors.acceleration_point
    accel = np.asarray(acc, float) - cm if acc is not None else np.zeros(3)
    point = [k for k, a in enumerate(config.actuators) if is_point_actuator(config, a)]
    return ConfigData(np.asarray(params, float), ks, cs, bs, points, names, accel,
                      config.model.bias, config.system == "mim", point,
                      assembly_numbers(config))


def assembly_numbers(config) -> list:
    """(position of its current, :class:`~.assembly_chain.ChainNumbers`) of every ARIS
    assembly with ``coil_reaction: arm`` (arms, pushrods, cross-flexure and stinger springs,
    coil pair on the arm: ARIS seed eqs. 4-21)."""
    from .assembly_chain import chain_params

    if config.system != "aris":
        return []
    scale = config.model.actuator_stiffness_scale
    return [(k, chain_params(a, config.flotor.mass_center, scale))
            for k, a in enumerate(config.actuators) if not is_point_actuator(config, a)]


def derivation_of(config, full: bool = False) -> Derivation:
    """The (cached) derivation for the shape of ``config`` (its point actuators)."""
    n_point = sum(is_point_actuator(config, a) for a in config.actuators)
    return derive(len(config.umbilicals), n_point, full)


# --------------------------------------------------------------------------------------------
# Linearized model in rho = [dp, theta]
# --------------------------------------------------------------------------------------------


def _qu_form(deriv: Derivation, data: ConfigData):
    """Linearized Kane equations M ud + D u + K q = G r + bias in the (q, u) basis, and P."""
    m_lin, a_lin, b_lin = (np.asarray(x, float) for x in deriv.linear(data.params))
    b_lin = b_lin[:, deriv.lin_order]
    # Kane's equations read Fr + Fr* = 0: the Linearizer's dynamic rows carry -M; flip them
    # so that the mass matrix is positive definite (the sign of a whole row is arbitrary).
    sign = np.sign(np.trace(m_lin[6:, 6:]))
    m_lin[6:], a_lin[6:], b_lin[6:] = sign * m_lin[6:], sign * a_lin[6:], sign * b_lin[6:]
    kin_rows = np.linalg.solve(m_lin[:6, :6], np.hstack([a_lin[:6], b_lin[:6]]))
    if np.abs(kin_rows[:, :6]).max() > 1e-12 or np.abs(kin_rows[:, 12:]).max() > 1e-12:
        raise RuntimeError("unexpected kinematic coupling at the reference")
    p_map = kin_rows[:, 6:12]  # qdot = P u
    mass = m_lin[6:, 6:].copy()
    stiff, damp = -a_lin[6:, :6], -a_lin[6:, 6:]
    n_in = len(data.input_names)
    n_flotor = n_in - len(data.assemblies)  # the derivation's own inputs
    forcing, bias = np.zeros((6, n_in)), np.zeros(6)
    forcing[:, data.point_currents] = b_lin[6:, :len(data.point_currents)]
    forcing[:, n_in - 12:] = b_lin[6:, n_flotor - 12:n_flotor]
    mass, stiff, damp = _add_assemblies(data, mass, stiff, damp, forcing)
    n_in = n_flotor
    for j in range(deriv.n_umbilicals):
        b_w = b_lin[6:, n_in + 6 * j:n_in + 6 * j + 6]
        if deriv.full:  # b_w is the map of the bias inputs b_S
            bias += b_w @ data.bias[j]
            continue
        s_q, sd_q, sd_u = (np.asarray(x, float)
                           for x in deriv.twist_jacobians(data.umbilical_points[j]))
        stiff += b_w @ (data.stiffness[j] @ s_q + data.damping[j] @ sd_q)
        damp += b_w @ data.damping[j] @ sd_u
        bias += b_w @ data.bias[j]
    if data.bias_at_mass_center:
        bias = _bias_at_mass_center(data, forcing)
    return mass, damp, stiff, forcing, bias, p_map


def _add_assemblies(data: ConfigData, mass, stiff, damp, forcing):
    """The assemblies' linear terms (:func:`.assembly_chain.linearize_assembly`), in place for
    the forcing columns of their currents and of the base motion."""
    from .assembly_chain import ChainAssembly, linearize_assembly

    base = slice(len(data.input_names) - 12, len(data.input_names) - 6)
    for k, numbers in data.assemblies:
        m_a, k_a, d_a, b_a = linearize_assembly(ChainAssembly(chain_derivation(), numbers))
        mass, stiff, damp = mass + m_a, stiff + k_a, damp + d_a
        forcing[:, k] += b_a[:, 0]
        forcing[:, base] += b_a[:, 1:]
    return mass, stiff, damp


def chain_derivation():
    """The generic assembly's derivation (:func:`.assembly_chain.derive_chain`), cached."""
    from .assembly_chain import derive_chain

    return derive_chain()


def _bias_at_mass_center(data: ConfigData, forcing: np.ndarray) -> np.ndarray:
    """The biases as a force at F* and a moment: through the partial velocities of the direct
    disturbance inputs (a_d = F/m at F*, alpha_d = J^-1 M), i.e. Kane's own map at F*."""
    names = list(data.input_names)
    i_f = [names.index(f"w.a_d.{a}") for a in "xyz"]
    i_m = [names.index(f"w.alpha_d.{a}") for a in "xyz"]
    m, (j11, j22, j33, j12, j23, j31) = data.params[0], data.params[1:7]
    inertia = np.array([[j11, j12, j31], [j12, j22, j23], [j31, j23, j33]])
    total = sum(data.bias, np.zeros(6))
    return forcing[:, i_f] @ (total[:3] / m) + forcing[:, i_m] @ np.linalg.solve(inertia,
                                                                                 total[3:])


def _to_rho(deriv: Derivation, mass, damp, stiff, forcing, bias, p_map):
    """From (q, u) to rho = [dp, theta]: rho = T q, u = L rho_dot, L = (T P)^-1.

    Generalized forces for rho_dot are L^T times those for u (partial velocities V L).
    """
    t_map = np.eye(6)
    t_map[3:, 3:] = deriv.theta_jacobian
    t_inv = np.linalg.inv(t_map)
    l_map = np.linalg.inv(t_map @ p_map)
    return (l_map.T @ mass @ l_map, l_map.T @ damp @ l_map, l_map.T @ stiff @ t_inv,
            l_map.T @ forcing, l_map.T @ bias)


def symbolic_second_order(config, full: bool = False) -> SecondOrderModel:
    """Linearized equations M rho_ddot + D rho_dot + K rho = G w from sympy's KanesMethod.

    Same coordinates, signs and input order as :func:`aris_ctl.models.rigid.assemble`
    (``w.bias`` column when ``model.bias == "input"``), for MIM and ARIS configs (ARIS:
    flotor, umbilicals and coil forces only, see :func:`actuator_points`).

    Parameters
    ----------
    config : MimConfig or ArisConfig
    full : bool
        Linearize the umbilical law through the Linearizer too (see :func:`derive`).

    Returns
    -------
    SecondOrderModel
        ``umbilicals`` and ``extra_outputs`` are left empty.

    References
    ----------
    .. [1] Kane & Levinson (1985); ARIS seed eqs. 15-16, 30-59; MIM seed eqs. 128-204.
    .. [2] SymPy docs: ``Linearizer.linearize(op_point=..., A_and_B=False)``.
    """
    deriv = derivation_of(config, full)
    data = config_data(config, full)
    mass, damp, stiff, forcing, bias = _to_rho(deriv, *_qu_form(deriv, data))
    names = list(data.input_names)
    if config.model.bias == "input":
        forcing = np.hstack([forcing, bias[:, None]])
        names.append("w.bias")
    return SecondOrderModel(mass, damp, stiff, forcing, names, bias,
                            float(config.flotor.mass), config.flotor.inertia_matrix())


# --------------------------------------------------------------------------------------------
# Nonlinear model and simulation
# --------------------------------------------------------------------------------------------


@dataclass
class SimulationResult:
    """Time histories (rows: samples), S components, absolute (not about the equilibrium).

    ``dp``: displacement of F* from F*_h; ``theta``: rotation vector (eq. 51, = 2 beta);
    ``angles``: body-123 angles (nonlinear) or theta (linear); ``velocity``: ^S v^{F*};
    ``omega``: ^S omega^F; ``accel``: inertial acceleration of the sensor point E
    (``sensors.acceleration_point``, F* if absent), ``accel_cm``: of F*.
    """

    t: np.ndarray
    dp: np.ndarray
    theta: np.ndarray
    angles: np.ndarray
    velocity: np.ndarray
    omega: np.ndarray
    accel: np.ndarray
    accel_cm: np.ndarray  # inertial acceleration of F*
    model: str
    seconds: float
    message: str = ""

    def columns(self) -> dict[str, np.ndarray]:
        """Named columns (``dp.x`` ... ``a.E.z``), e.g. for a CSV file."""
        out = {"t": self.t}
        for key, arr in (("dp", self.dp), ("theta", self.theta), ("v", self.velocity),
                         ("omega", self.omega), ("a.E", self.accel)):
            out.update({f"{key}.{a}": arr[:, k] for k, a in enumerate(AXES)})
        return out


def _input_vector(names: list[str], value) -> np.ndarray:
    """An input sample as a vector in ``names`` order; a dict may give any subset by name."""
    if isinstance(value, dict):
        unknown = set(value) - set(names)
        if unknown:
            raise KeyError(f"unknown inputs {sorted(unknown)}; expected names from {names}")
        return np.array([float(value.get(n, 0.0)) for n in names])
    vec = np.asarray(value, float).ravel()
    if vec.shape != (len(names),):
        raise ValueError(f"expected {len(names)} inputs ({names}), got {vec.shape}")
    return vec


class NonlinearModel:
    """The nonlinear equations of :func:`derive` with the numbers of one config.

    State x = [q (F* position in S, body-123 angles), u (^S v^{F*} in S, ^S omega^F in F)].
    Inputs in ``input_names`` order (as the linear model, without ``w.bias``: the umbilical
    biases are always applied, being physical loads). ARIS assemblies with the coil reaction on
    the arm add their terms of eq. C1 of :mod:`.assembly_chain` (arms, pushrods, flexure and
    stinger springs, coil currents) to the flotor's mass matrix and forcing.

    References
    ----------
    .. [1] Kane & Levinson (1985), chapter 6; ARIS seed eqs. 4-21, 30-36; MIM seed eqs.
       128-204.
    """

    def __init__(self, config):
        from .assembly_chain import ChainAssembly

        self.config = config
        self.derivation = derivation_of(config)
        self.data = config_data(config)
        self.input_names = list(self.data.input_names)
        self.n_inputs = len(self.input_names)
        self.assemblies = [(k, ChainAssembly(chain_derivation(), numbers))
                           for k, numbers in self.data.assemblies]
        self._base = [self.input_names.index(n) for n in BASE_INPUTS]

    @staticmethod
    def input_names_of(config) -> list[str]:
        """Input names of the nonlinear model of ``config`` (no derivation needed)."""
        names = [f"u.{a.name}" for a in config.actuators]
        return names + BASE_INPUTS + DIRECT_INPUTS

    def wrenches(self, q, u) -> np.ndarray:
        """Umbilical wrenches -(Ks s + Cs s_dot) + b_S (S components), stacked (eq. 36)."""
        d = self.data
        out = []
        for j in range(self.derivation.n_umbilicals):
            s = np.asarray(self.derivation.twist(q, u, d.umbilical_points[j]), float).ravel()
            sj, sdj = s[:6], s[6:]
            bias = 0.0 if d.bias_at_mass_center else d.bias[j]
            out.append(-(d.stiffness[j] @ sj + d.damping[j] @ sdj) + bias)
        return np.concatenate(out) if out else np.zeros(0)

    def bias_inputs(self) -> np.ndarray:
        """MIM convention: the biases as direct-disturbance inputs at F* (a_d = F/m,
        alpha_d = J^-1 M, stator components); zeros for ARIS (they act at F_U, in wrenches)."""
        d, w = self.data, np.zeros(self.n_inputs)
        if not d.bias_at_mass_center or not d.bias:
            return w
        total = sum(d.bias, np.zeros(6))
        w[[self.input_names.index(f"w.a_d.{a}") for a in "xyz"]] = total[:3] / d.params[0]
        w[[self.input_names.index(f"w.alpha_d.{a}") for a in "xyz"]] = np.linalg.solve(
            self.config.flotor.inertia_matrix(), total[3:])
        return w

    def derivatives(self, x, w) -> tuple[np.ndarray, np.ndarray]:
        """(qdot, udot) at state x and input vector w."""
        q, u = x[:6], x[6:]
        d, w = self.derivation, np.asarray(w, float)
        r = np.concatenate([self.data.flotor_inputs(w + self.bias_inputs()),
                            self.wrenches(q, u)])
        mass = np.asarray(d.mass(q, u, self.data.params), float)
        forcing = np.asarray(d.forcing(q, u, r, self.data.params), float).ravel()
        for k, chain in self.assemblies:
            m_a, f_a, _ = chain.terms(q, u, np.concatenate([[w[k]], w[self._base]]))
            mass, forcing = mass + m_a, forcing + f_a
        return np.asarray(d.qdot(q, u), float).ravel(), np.linalg.solve(mass, forcing)

    def rhs(self, t, x, inputs_fn) -> np.ndarray:
        w = _input_vector(self.input_names, inputs_fn(t))
        return np.concatenate(self.derivatives(x, w))

    def equilibrium(self, w=None) -> np.ndarray:
        """Static equilibrium state under the biases (and constant inputs ``w``)."""
        from scipy.optimize import fsolve

        w = np.zeros(self.n_inputs) if w is None else _input_vector(self.input_names, w)
        zero = np.zeros(6)

        def residual(q):
            return self.derivatives(np.concatenate([q, zero]), w)[1]

        lin = symbolic_second_order(self.config)
        guess = np.linalg.lstsq(lin.stiffness, lin.bias + lin.forcing[:, :self.n_inputs] @ w,
                                rcond=None)[0]
        q, info, ok, msg = fsolve(residual, guess, xtol=1e-12, full_output=True)
        scale = max(np.abs(residual(np.zeros(6))).max(), 1e-300)
        if np.abs(info["fvec"]).max() > 1e-8 * scale:
            raise RuntimeError(f"no static equilibrium found under the biases: {msg}")
        return np.concatenate([q, zero])

    def outputs(self, t, x, w) -> dict[str, np.ndarray]:
        """Physical outputs at one sample (S components)."""
        d, q, u = self.derivation, x[:6], x[6:]
        _, ud = self.derivatives(x, w)
        r = np.concatenate([self.data.flotor_inputs(w), self.wrenches(q, u)])
        accel = d.accel(q, u, ud, r, self.data.params, self.data.accel_point)
        accel_cm = d.accel(q, u, ud, r, self.data.params, np.zeros(3))
        return {"accel_cm": np.ravel(np.asarray(accel_cm, float)),
                "dp": q[:3], "angles": q[3:], "theta": np.ravel(d.theta(q)),
                "velocity": u[:3], "omega": np.ravel(d.omega(q, u)),
                "accel": np.ravel(np.asarray(accel, float))}


def simulate_nonlinear(config, inputs_fn, t_span, t_eval, x0=None, method: str = "LSODA",
                       rtol: float = 1e-10, atol: float = 1e-13) -> SimulationResult:
    """Integrate the nonlinear Kane model of ``config`` with :func:`scipy.integrate.solve_ivp`.

    Parameters
    ----------
    config : MimConfig or ArisConfig
    inputs_fn : callable
        ``inputs_fn(t)`` -> vector in ``NonlinearModel(config).input_names`` order
        (``u.<coil>`` [A], ``w.a_in.*`` [m/s^2], ``w.alpha_in.*``, ``w.a_d.*``, ``w.alpha_d.*``)
        or a dict giving any of them by name (others zero).
    t_span : (float, float)
    t_eval : array_like
    x0 : array_like, optional
        Initial state [q, u] (12). Default: the static equilibrium under the umbilical biases.
    method, rtol, atol
        Passed to ``solve_ivp`` (LSODA switches to a stiff method when needed).

    Returns
    -------
    SimulationResult

    References
    ----------
    .. [1] SciPy docs, ``scipy.integrate.solve_ivp``.
    """
    from scipy.integrate import solve_ivp

    start = time.perf_counter()
    model = NonlinearModel(config)
    x0 = model.equilibrium() if x0 is None else np.asarray(x0, float)
    sol = solve_ivp(model.rhs, t_span, x0, method=method, t_eval=t_eval, rtol=rtol,
                    atol=atol, args=(inputs_fn,))
    if not sol.success:
        raise RuntimeError(f"nonlinear simulation failed: {sol.message}")
    rows = [model.outputs(t, x, _input_vector(model.input_names, inputs_fn(t)))
            for t, x in zip(sol.t, sol.y.T, strict=True)]
    stacked = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    return SimulationResult(sol.t, stacked["dp"], stacked["theta"], stacked["angles"],
                            stacked["velocity"], stacked["omega"], stacked["accel"],
                            stacked["accel_cm"], "nonlinear", time.perf_counter() - start,
                            sol.message)


def _linear_rows(sys, names: list[str]) -> np.ndarray:
    from ..core.signals import to_ct

    labels = list(sys.output_labels)
    return np.array([labels.index(to_ct(n)) for n in names])


def simulate_linear(config, inputs_fn, t_span, t_eval, method: str = "LSODA",
                    rtol: float = 1e-10, atol: float = 1e-13) -> SimulationResult:
    """Integrate the linear model of :func:`aris_ctl.models.build_model` with the same inputs.

    The ``mim2`` (mass-center) state set is used; with ``model.bias: shift`` the equilibrium
    is added back, with ``input`` the ``w.bias`` input is 1 and the run starts at the biased
    steady state, so the result is comparable with :func:`simulate_nonlinear` (x0=None).
    ``angles`` is theta. Same parameters as :func:`simulate_nonlinear`. Both models include
    the ARIS actuator assemblies (the nonlinear one through :mod:`.assembly_chain`).

    References
    ----------
    .. [1] MIM seed eqs. 96-127 (state sets); SciPy docs, ``solve_ivp``.
    """
    from scipy.integrate import solve_ivp

    from ..core.signals import from_ct
    from . import build_model_with_info

    start = time.perf_counter()
    sys, info = build_model_with_info(config, "mim2")
    a, b, c, d = (np.asarray(m, float) for m in (sys.A, sys.B, sys.C, sys.D))
    names = NonlinearModel.input_names_of(config)
    labels = [from_ct(x) for x in sys.input_labels]
    select = np.zeros((len(labels), len(names)))
    for k, n in enumerate(names):
        select[labels.index(n), k] = 1.0
    const = np.array([1.0 if n == "w.bias" else 0.0 for n in labels])
    x0 = -np.linalg.solve(a, b @ const) if const.any() else np.zeros(a.shape[0])

    def input_of(t):
        return select @ _input_vector(names, inputs_fn(t)) + const

    sol = solve_ivp(lambda t, x: a @ x + b @ input_of(t), t_span, x0, method=method,
                    t_eval=t_eval, rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(f"linear simulation failed: {sol.message}")
    uu = np.array([input_of(t) for t in sol.t])
    y = sol.y.T @ c.T + uu @ d.T
    eq = np.asarray(info.equilibrium) if info.bias_mode == "shift" else np.zeros(6)

    def group(prefix, scale=1.0):
        rows = _linear_rows(sys, [f"{prefix}.{ax}" for ax in AXES])
        return scale * y[:, rows]

    dp, theta = group("x.x_a") + eq[:3], group("x.x_d", 2.0) + eq[3:]
    return SimulationResult(sol.t, dp, theta, theta, group("x.x_b"), group("x.x_e", 2.0),
                            group("a.E"), group("a.cm"), "linear", time.perf_counter() - start,
                            sol.message)


def run_nonlinear_scenario(config, scenario, natural_frequency: float | None = None):
    """A simulation scenario (:mod:`aris_ctl.scenarios`) on the nonlinear model.

    The counterpart of :func:`aris_ctl.scenarios.run_linear_scenario`: the same input
    u(t) = Re(c e^{s t}) b over the same inputs and time grid, the same
    :class:`~aris_ctl.scenarios.TimeResponse` fields. The run starts at rest at the static
    equilibrium under the umbilical biases, and displacement and rotation are reported
    relative to it (the linear model's states with ``model.bias: shift``); ``acceleration``
    is the inertial acceleration of F*.

    Parameters
    ----------
    config : MimConfig or ArisConfig
    scenario : Scenario
        From :func:`aris_ctl.scenarios.scenario_of`.
    natural_frequency : float, optional
        w_n for ``frequency_ratio`` [rad/s]; default that of the linear model of the same
        physics, ``build_model(config)`` (:func:`aris_ctl.scenarios.axis_natural_frequency`).

    Returns
    -------
    TimeResponse

    References
    ----------
    .. [1] ARIS seed section 7, eqs. 60-61 (the scenarios).
    """
    from ..analysis import scenario_response as sc

    plant = sc.plant_for(config)
    if natural_frequency is None:
        natural_frequency = sc.axis_natural_frequency(plant.mass, plant.stiffness,
                                                      scenario.axis, scenario.is_rotational,
                                                      scenario.mode)
    scenario = scenario.absolute(natural_frequency)
    bvec, names = sc.input_vector(plant, scenario)
    coef, s = scenario.exponent()
    model_names = NonlinearModel.input_names_of(config)
    b_model = np.array([bvec[names.index(n)] for n in model_names])

    def inputs(t):
        return np.real(coef * np.exp(s * t)) * b_model

    t = scenario.time()
    model = NonlinearModel(config)
    x_eq = model.equilibrium()
    res = simulate_nonlinear(config, inputs, (t[0], t[-1]), t, x0=x_eq)
    theta_eq = np.ravel(model.derivation.theta(x_eq[:6]))
    disp, rot = res.dp - x_eq[:3], res.theta - theta_eq
    axis = np.asarray(scenario.axis)
    return sc.TimeResponse(scenario, t, names, np.outer(np.real(coef * np.exp(s * t)), bvec),
                           scenario.waveform(t), disp, rot, res.accel_cm,
                           (rot if scenario.is_rotational else disp) @ axis,
                           natural_frequency=natural_frequency)


def bare_assemblies(config):
    """The config with massless, stiffness-free point-force assemblies (ARIS; MIM unchanged).

    Arm and pushrod masses and inertias zero, cross-flexure stiffness zero and the coil
    reaction on the arm off (``coil_reaction: none``): the flotor + umbilicals + coil forces of
    the ARIS seed's eq. 15 alone, the reference the tests compare the flotor derivation with.

    References
    ----------
    .. [1] ARIS seed eqs. 13-21 (assembly masses, flexure stiffness k1, coil force).
    """
    if config.system != "aris":
        return config
    from ..config import parse_config

    raw = config.model_dump()
    for act in raw["actuators"]:
        act["flexure_stiffness"], act["coil_reaction"] = 0.0, "none"
        for body in ("arm", "pushrod"):
            act[body].update(mass=0.0, inertia=None, principal=None)
    return parse_config(raw)
