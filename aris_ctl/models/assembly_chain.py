"""Nonlinear ARIS actuator assemblies by Kane's method: the open chain and its loop closure.

Each assembly i is the serial chain stator -> pushrod P_i -> arm A_i -> flotor of the ARIS
seed's sections 2-4, with the seed's own joint angles theta = q^i as coordinates of the chain:

* lower stinger (pushrod relative to stator): theta4 about s3, theta5 about the moved 2 axis,
  theta6 about the moved 1 axis (body-fixed 3-2-1; eqs. 7-9, 11);
* upper stinger (arm relative to pushrod): theta2 about p1, theta3 about the moved 3 axis
  t3 = a3 (eqs. 5-6, 10); the arm frame at the stinger, a^i, and at the cross-flexure,
  alpha^i (= f^i at the reference), differ by the fixed rotation R_s (section 2: "fixed rotation
  matrices relating the a to the alpha coordinate systems"; columns of R_s: a_j in f^i
  components; ``stinger_rotation`` in the config, identity by default);
* cross-flexure (flotor relative to arm): -theta1 about f3, so ^F w^A = theta1_dot f3 (eq. 4).

At the reference the s, p, a frames coincide, p2 runs from S_i to A2, and the points are those
of eqs. 14 and 17-20: A2 = S_i + l3 p2, F_i = A2 - l2 f1 - l1 f2, A* = A2 + a1 f1 + a2 f2,
P* = S_i + p2 p2, A3 = F_i + (l1 + l4) f2.

sympy's :class:`~sympy.physics.mechanics.KanesMethod` gives the open chain's equations
M_t(theta) theta_ddot = f_t(theta, theta_dot, inputs) for the arm and pushrod with, as loads,

* the cross-flexure spring as a torque pair: -k1 theta1 f3 on the arm, +k1 theta1 f3 on the
  flotor (eq. 15; the flotor is a massless frame of the chain here, its inertia is in the
  flotor's own derivation);
* the coil (eqs. 13-15, ``coil_reaction: arm``): +F^C a1 on the arm at A3 and -F^C a1 on the
  flotor's point coinciding with A3, F^C = force_constant * current (a1 = alpha1, arm-fixed);
* base motion as inertia loads -m (a_in + alpha_in x r^{O b*}) at b* and -I . alpha_in on b
  (stator angular velocity neglected, as in :mod:`.symbolic`);
* optional stinger joint springs -k_j theta_j (j = 2..6, a potential in the joint angles,
  added to f_t numerically).

Loop closure (numeric, exact): the chain's end is the flotor, so its pose is an explicit
function of theta, (x, R_F) = Phi(theta), with twist [v_F*; w_F] = J(theta) theta_dot and
acceleration J theta_ddot + c(theta, theta_dot) (J, c from sympy). For the flotor's pose the
six joint angles follow by Newton's method on Phi; with T = blockdiag(I, R_F) (the flotor's
speeds u4..u6 are flotor components of w_F), theta_dot = G u, G = J^-1 T, and
theta_ddot = J^-1 (T u_dot - c). The chain's partial velocities with respect to u are G times
those with respect to theta_dot, so its contribution to the flotor's Kane equations
M u_dot = f is (Kane & Levinson, constraint embedding)

    M += G^T M_t G,     f += G^T (f_t + M_t J^-1 c).                                (C1)

Linearization at theta = 0: theta = G0 q to first order (G0 = J(0)^-1), so the assembly adds
G0^T M_t(0) G0, G0^T K_t G0 and G0^T B_t (K_t = -d f_t / d theta, B_t = d f_t / d inputs at
zero, sympy Jacobians of the chain) -- the chain rule of :mod:`.symbolic` for the umbilicals.

References
----------
.. [1] ARIS seed (Rupert, Hampton, Beech, NASA TM, Part Three), sections 2-4, eqs. 4-21.
.. [2] Kane, T.R., Levinson, D.A., Dynamics: Theory and Applications, 1985, sections 4.4
   (partial velocities), 6.1 (Kane's equations) and 6.3 (constraint forces do no work).
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass

import numpy as np

from ..config.schema import frame_matrix
from ..core.errors import OutOfReach
from .kinematics import body123_matrix, vex_skew

# parameter order of :func:`chain_params` (and of the symbols in :func:`derive_chain`)
PARAM_NAMES = ("l1", "l2", "l3", "l4", "a1", "a2", "p2", "ma", "mp", "k1", "kf")
N_PARAMS = len(PARAM_NAMES) + 9 + 3 + 3 + 6 + 6  # + R_s, c_F, S_loc, J_arm, J_rod


@dataclass
class ChainDerivation:
    """Lambdified functions of the generic assembly (one derivation for every assembly)."""

    pose: object  # f(theta, p) -> [x_F* (3, local), Si.dcm(Fl) (3x3)]
    jacobian: object  # f(theta, p) -> J (6x6, local components)
    mass: object  # f(theta, p) -> M_t (6x6)
    forcing: object  # f(theta, thetadot, r, p) -> f_t (6); r = [current, a_in, alpha_in]
    seconds: float = 0.0


_FUNCTIONS = ("pose", "jacobian", "mass", "forcing")


@functools.lru_cache(maxsize=None)
def derive_chain() -> ChainDerivation:
    """Kane's equations of the generic open chain, its closure kinematics, lambdified.

    From the disk cache of :mod:`.derivation_cache` when present (else derived, ~6 s, and
    stored).

    Returns
    -------
    ChainDerivation
        Functions of (theta, theta_dot, inputs, parameters in :func:`chain_params` order).

    References
    ----------
    ARIS seed sections 2-4 (eqs. 4-21); SymPy docs, ``KanesMethod.kanes_equations``.
    """
    from . import derivation_cache as cache

    start = time.perf_counter()
    key = cache.cache_key("assembly-chain", n_params=N_PARAMS)
    hit = cache.load(key)
    if hit is not None:
        return ChainDerivation(**hit[0], seconds=time.perf_counter() - start)
    from .assembly_chain_kane import derive_chain_symbolic

    out = ChainDerivation(**derive_chain_symbolic(PARAM_NAMES),
                          seconds=time.perf_counter() - start)
    cache.store(key, {name: getattr(out, name) for name in _FUNCTIONS}, {})
    return out


# --------------------------------------------------------------------------------------------
# Numbers of one assembly, closure, constraint embedding (C1)
# --------------------------------------------------------------------------------------------


def stinger_matrix(actuator) -> np.ndarray:
    """R_s: columns a_j (the arm frame at the upper stinger) in f^i components (section 2)."""
    rotation = getattr(actuator, "stinger_rotation", None)
    return np.eye(3) if rotation is None else frame_matrix(rotation).T


def stinger_stiffness(actuator) -> np.ndarray:
    """[k2, k3, k4, k5, k6] of the stinger joints (zeros when not configured)."""
    values = getattr(actuator, "stinger_stiffness", None)
    return np.zeros(5) if values is None else np.asarray(values, float)


@dataclass
class ChainNumbers:
    """One assembly's parameter vector and constant frames (SI, relative to F*_h)."""

    name: str
    params: np.ndarray  # :data:`PARAM_NAMES`, R_s, c_F, S_loc, J_arm, J_rod
    flexure_frame: np.ndarray  # R_f: rows f_j, S components
    stinger_frame: np.ndarray  # P_ref = R_s^T R_f: rows p_j at the reference, S components
    joint_stiffness: np.ndarray  # diag of the joint springs added to f_t (0, k2..k6)


def _inertia_entries(matrix) -> list[float]:
    m = np.asarray(matrix, float)
    return [m[0, 0], m[1, 1], m[2, 2], m[0, 1], m[1, 2], m[2, 0]]


def chain_params(actuator, mass_center, stiffness_scale: float = 1.0) -> ChainNumbers:
    """The numbers of an ``ArisActuator`` in the order of :func:`derive_chain`'s symbols."""
    a = actuator
    r_f = frame_matrix(a.cross_flexure.frame)
    r_s = stinger_matrix(a)
    p_ref = r_s.T @ r_f
    flexure = np.asarray(a.cross_flexure.point, float) - np.asarray(mass_center, float)
    upper = flexure + a.l2 * r_f[0] + a.l1 * r_f[1]  # eq. 17
    lower = upper - a.l3 * p_ref[1]  # eq. 18, p2 from S_i to A2
    scalars = [a.l1, a.l2, a.l3, a.l4, a.arm.a1, a.arm.a2, a.pushrod.p2, a.arm.mass,
               a.pushrod.mass, stiffness_scale * a.flexure_stiffness, a.force_constant]
    params = np.array([*scalars, *r_s.ravel(), *(r_f @ flexure), *(p_ref @ lower),
                       *_inertia_entries(a.arm.inertia_matrix()),
                       *_inertia_entries(a.pushrod.inertia_matrix())], float)
    joints = np.concatenate([[0.0], stiffness_scale * stinger_stiffness(a)])
    return ChainNumbers(a.name, params, r_f, p_ref, joints)


class ChainAssembly:
    """One assembly of a config: loop closure and its terms (C1) in the flotor's equations."""

    def __init__(self, derivation: ChainDerivation, numbers: ChainNumbers):
        self.d, self.n = derivation, numbers
        block = np.zeros((6, 6))
        block[:3, :3] = block[3:, 3:] = numbers.stinger_frame.T
        self._to_stator = block  # local (p_ref) components -> S components
        self._g0 = np.linalg.inv(self.jacobian(np.zeros(6)))  # first-order closure

    def pose(self, theta):
        """(x_F*, R_F) in S components reached through the chain with joint angles theta."""
        x_loc, dcm = self.d.pose(theta, self.n.params)
        p_ref = self.n.stinger_frame
        x = p_ref.T @ np.ravel(np.asarray(x_loc))
        return x, p_ref.T @ np.asarray(dcm) @ self.n.flexure_frame

    def jacobian(self, theta) -> np.ndarray:
        """J (6x6): [v_F*; w_F] in S components per theta_dot."""
        return self._to_stator @ np.asarray(self.d.jacobian(theta, self.n.params))

    def closure(self, x, rotation, tol=1e-12, max_iter=30) -> np.ndarray:
        """Joint angles for the flotor pose (x, R_F) by Newton's method (complex-safe).

        The start is the first-order closure G0 [x; vex(R_F)] (G0 = J(0)^-1), so the solution
        is the branch continuous with the reference (a warm start from the last call could
        follow a trial step of the integrator onto another branch of the closure).
        """
        start = np.concatenate([x, vex_skew(rotation)])
        theta = self._g0 @ start
        for _ in range(max_iter):
            x_c, r_c = self.pose(theta)
            error = np.concatenate([x - x_c, vex_skew(rotation @ r_c.T)])
            step = np.linalg.solve(self.jacobian(theta), error)
            theta = theta + step
            if np.abs(step).max() <= tol * max(1.0, np.abs(theta).max()):
                return theta
        raise OutOfReach(f"the flotor left the reach of assembly {self.n.name} (no loop "
                         f"closure at flotor position {np.array2string(np.real(x), precision=4)}"
                         f" m)")

    def bias(self, theta, theta_dot, h=1e-30) -> np.ndarray:
        """c = (d J / d theta . theta_dot) theta_dot by a complex step (exact to roundoff)."""
        if np.iscomplexobj(theta_dot):  # linearization: c is quadratic in theta_dot
            return np.zeros(6, complex)
        return np.imag(self.jacobian(theta + 1j * h * theta_dot)) @ theta_dot / h

    def terms(self, q, u, inputs, theta=None):
        """(M_a, f_a, theta) of eq. C1 at flotor state (q, u); inputs [I, a_in, alpha_in] (S)."""
        rotation = body123_matrix(q[3:])
        theta = self.closure(q[:3], rotation) if theta is None else theta
        jac = self.jacobian(theta)
        twist_map = np.zeros((6, 6), dtype=np.result_type(rotation, float))
        twist_map[:3, :3], twist_map[3:, 3:] = np.eye(3), rotation
        g = np.linalg.solve(jac, twist_map)
        theta_dot = g @ u
        p_ref = self.n.stinger_frame
        r = np.concatenate([[inputs[0]], p_ref @ inputs[1:4], p_ref @ inputs[4:7]])
        m_t = np.asarray(self.d.mass(theta, self.n.params))
        f_t = np.ravel(np.asarray(self.d.forcing(theta, theta_dot, r, self.n.params)))
        f_t = f_t - self.n.joint_stiffness * theta
        c = self.bias(theta, theta_dot)
        return g.T @ m_t @ g, g.T @ (f_t + m_t @ np.linalg.solve(jac, c)), theta


def linearize_assembly(chain: ChainAssembly, h: float = 1e-30):
    """(M_a, K_a, D_a, B_a) of eq. C1 at the reference, in the flotor's (q, u) basis.

    M_a = G0^T M_t(0) G0; K_a = -d f_a / d q and D_a = -d f_a / d u by complex steps through the
    closure (exact to roundoff; c is quadratic in theta_dot and drops out); B_a = d f_a / d r for
    r = [current, a_in, alpha_in] (f_a is linear in r at rest): columns current, a_in, alpha_in.
    """
    zero6, zero7 = np.zeros(6), np.zeros(7)
    mass, _, _ = chain.terms(zero6, zero6, zero7, theta=zero6)
    stiff, damp = np.zeros((6, 6)), np.zeros((6, 6))
    for k in range(6):
        step = np.zeros(6, complex)
        step[k] = 1j * h
        stiff[:, k] = -np.imag(chain.terms(step, zero6.astype(complex), zero7)[1]) / h
        damp[:, k] = -np.imag(chain.terms(zero6.astype(complex), step, zero7)[1]) / h
    forcing = np.column_stack([chain.terms(zero6, zero6, np.eye(7)[j], theta=zero6)[1]
                               for j in range(7)])
    return mass, stiff, damp, forcing
