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
from dataclasses import dataclass

import numpy as np

# --------------------------------------------------------------------------------------------
# Symbolic derivation (one per structure): sympy is imported only when a structure is
# derived (:mod:`.symbolic_kane`); a cached derivation needs numpy alone (~0.5 s less per
# process: ``simulate``, ``verify``)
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


def derivation_key(n_umbilicals: int, n_actuators: int, full: bool) -> str:
    """The disk-cache key of the derivation of this shape (:mod:`.derivation_cache`)."""
    from . import derivation_cache as cache

    return cache.cache_key("flotor", n_umbilicals=int(n_umbilicals),
                           n_actuators=int(n_actuators), full=bool(full))


@functools.lru_cache(maxsize=None)
def _derive(n_umbilicals: int, n_actuators: int, full: bool) -> Derivation:
    """The derivation from the disk cache (:mod:`.derivation_cache`) or derived and stored."""
    from . import derivation_cache as cache

    start = time.perf_counter()
    key = derivation_key(n_umbilicals, n_actuators, full)
    hit = cache.load(key)
    if hit is not None:
        functions, data = hit
        return Derivation(n_umbilicals, n_actuators, full, [], [], lin_order=data["lin_order"],
                          theta_jacobian=np.array(data["theta_jacobian"], float),
                          seconds=time.perf_counter() - start, **functions)
    from .symbolic_kane import derive_symbolic

    parts = derive_symbolic(n_umbilicals, n_actuators, full)
    deriv = Derivation(n_umbilicals, n_actuators, full, **parts,
                       seconds=time.perf_counter() - start)
    cache.store(key, {name: getattr(deriv, name) for name in _FUNCTIONS},
                {"lin_order": list(deriv.lin_order),
                 "theta_jacobian": deriv.theta_jacobian.tolist()})
    return deriv
