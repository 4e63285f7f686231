"""All ARIS assemblies of a config at once: the chain kinematics, loop closure and terms (C1)
of :mod:`.assembly_chain` as stacked numpy arrays (the simulation's right-hand side).

:class:`~.assembly_chain.ChainAssembly` evaluates sympy's lambdified expressions of one
assembly; a right-hand side call of the integrator needs eight closures (Newton) and their
terms, and the scalar expression trees cost ~1 ms per assembly in Python. Here the same
mechanics is written in terms of the chain's frames and points, evaluated for every assembly
(and any leading batch of states, e.g. all output samples) in a few dozen numpy calls:

* frames: the rotations of :func:`.assembly_chain._chain_frames` (pushrod Rz Ry Rx, arm
  Rx Rz, alpha = arm R_s^T, flotor Rz(-theta1));
* partial velocities (Kane & Levinson 4.4) of a point X of a body: e_k x (X - O_k) for each
  joint k between the stator and the body, e_k its axis and O_k its centre (S for the lower
  stinger, A2 for the upper one, F for the cross-flexure), and e_k for the body's angular
  velocity; this is the chain's J of F*, and the Jacobians of A* (arm) and P* (pushrod);
* Kane's equations of the open chain: M_t = sum_b J_b^T diag(m_b, I_b) J_b and
  f_t = sum_b J_b^T [-m_b (a_in + alpha_in x r_b + c_b); -I_b (alpha_in + c_b) - w_b x I_b w_b]
  + the cross-flexure torque pair and coil pair, which load only theta1 (the pair's points and
  frames differ only through joint 1): -k1 theta1 - kf (l1 + l4) I; c_b = J_b_dot theta_dot by
  one complex step of the kinematics (exact to roundoff, as ``ChainAssembly.bias``).

Everything else (closure start G0 [x; vex(R)], Newton's tolerance, eq. C1) is that of
:class:`~.assembly_chain.ChainAssembly`, which stays the reference (and the linearization's
path); the tests compare the two to roundoff.

References
----------
.. [1] ARIS seed (Rupert, Hampton, Beech, NASA TM, Part Three), sections 2-4, eqs. 4-21.
.. [2] Kane, T.R., Levinson, D.A., Dynamics: Theory and Applications, 1985, sections 4.4 and 6.1.
"""

from __future__ import annotations

import numpy as np

from ..core.errors import OutOfReach
from .assembly_chain import PARAM_NAMES
from .kinematics import body123_matrix, cross, matvec, rotation_pattern, rotations, vex_skew

# joint k of theta: the axis of its elementary rotation and the sign of its angle
# (theta1: -theta1 about alpha3; theta2: p1; theta3: t3; theta4..6: body-fixed 3-2-1)
_JOINTS = rotation_pattern([2, 0, 2, 2, 1, 0], [-1, 1, 1, 1, 1, 1])
# joints between the stator and each body of the Jacobians (flotor F*, arm A*, pushrod P*)
_BODY_JOINTS = np.array([[1, 1, 1, 1, 1, 1], [0, 1, 1, 1, 1, 1], [0, 0, 0, 1, 1, 1]], float)
_E3 = np.array([0.0, 0.0, 1.0])
# joint centres O_k: F for theta1, A2 for theta2-3, S for theta4-6 (rows of _point_map)
_CENTERS = [2, 1, 1, 0, 0, 0]
# a previous closure starts the next one if no joint angle is further than this from the
# first-order start [rad]: well inside the branch (other branches are ~1 rad away), well
# outside the first-order error (~|x|^2: 1e-6 rad at mm motions)
WARM_RADIUS = 1e-2


class ChainBatch:
    """Every ARIS assembly of a config (a list of :class:`~.assembly_chain.ChainNumbers`)."""

    def __init__(self, numbers):
        par = np.array([n.params for n in numbers], float)  # (n, N_PARAMS)
        scalars = dict(zip(PARAM_NAMES, par.T, strict=False))
        self.names = [n.name for n in numbers]
        self.length = {k: scalars[k] for k in ("l1", "l2", "l3", "a1", "a2", "p2")}
        self.coil_arm = scalars["kf"] * (scalars["l1"] + scalars["l4"])
        self.k1, self.mass = scalars["k1"], np.stack([scalars["ma"], scalars["mp"]], -1)
        off = len(PARAM_NAMES)
        self.rs_t = par[:, off:off + 9].reshape(-1, 3, 3).transpose(0, 2, 1)
        self.c_f, self.s_loc = par[:, off + 9:off + 12], par[:, off + 12:off + 15]
        self.inertia = np.stack([_inertia(par[:, off + 15:off + 21]),
                                 _inertia(par[:, off + 21:off + 27])], 1)  # (n, 2, 3, 3)
        self.p_ref = np.array([n.stinger_frame for n in numbers])  # S -> local components
        self.r_f = np.array([n.flexure_frame for n in numbers])
        self.joint_stiffness = np.array([n.joint_stiffness for n in numbers])
        self.point_map, self.lever = _point_maps(scalars)
        self._flotor_tables = (self.lever[:, :1].copy(), _BODY_JOINTS[:1],
                               self.point_map[:, :1].copy())
        jac = self.kinematics(np.zeros((len(numbers), 6)))[2][..., 0, :, :]
        self.g0 = np.linalg.inv(_blockdiag(np.swapaxes(self.p_ref, -1, -2)) @ jac)
        self._last = None        # the angles of the last single pose closed (a warm start)
        self._last_pose = None   # their pose (x, dcm, jac) once evaluated (remember_pose)

    def kinematics(self, theta):
        """Flotor pose and the twist Jacobians of the chain at joint angles theta (..., n, 6).

        Returns
        -------
        x, dcm, jac, frames, points
            x (..., n, 3): F* and dcm (..., n, 3, 3): Si.dcm(Fl), local components (those of
            ``ChainDerivation.pose``); jac (..., n, 3, 6, 6): [v; w] per theta_dot of the
            flotor (F*), the arm (A*) and the pushrod (P*); frames (..., n, 2, 3, 3): arm
            (alpha) and pushrod; points (..., n, 2, 3): A*, P* from the stator origin.
        """
        return self._chain(theta, self.lever, _BODY_JOINTS, self.point_map)

    def pose(self, theta):
        """(x, dcm, jac) of :meth:`kinematics` with jac (..., n, 1, 6, 6) of the flotor alone:
        what the loop closure needs, the same numbers without the arm's and pushrod's
        Jacobians and points (the frames are the same work: 29.9 against 32.7 us for the
        eight ARIS assemblies)."""
        return self._chain(theta, *self._flotor_tables)[:3]

    def _chain(self, theta, lever, body_joints, point_map):
        """:meth:`kinematics` for the bodies of ``lever``, ``body_joints``, ``point_map``."""
        rot = rotations(theta, _JOINTS)
        shape = theta.shape[:-1]
        frames = np.empty(shape + (2, 3, 3), rot.dtype)  # alpha, pushrod
        rod = np.matmul(rot[..., 3, :, :] @ rot[..., 4, :, :], rot[..., 5, :, :],
                        out=frames[..., 1, :, :])
        tee = rod @ rot[..., 1, :, :]
        alpha = np.matmul(tee @ rot[..., 2, :, :], self.rs_t, out=frames[..., 0, :, :])
        dcm = alpha @ rot[..., 0, :, :]
        # the chain's points are sums of S, p2, alpha1, alpha2 and R_F c_F (_chain_points)
        vectors = np.empty(shape + (5, 3), rot.dtype)
        vectors[..., 0, :], vectors[..., 1, :] = self.s_loc, rod[..., 1]
        vectors[..., 2:4, :] = alpha[..., :2].swapaxes(-1, -2)
        vectors[..., 4, :] = matvec(dcm, self.c_f)
        axes = np.empty(shape + (6, 3), rot.dtype)  # e_k of theta_k, k = 1..6
        axes[..., 0, :], axes[..., 1, :], axes[..., 2, :] = -alpha[..., 2], rod[..., 0], tee[..., 2]
        axes[..., 3, :], axes[..., 4, :], axes[..., 5, :] = _E3, rot[..., 3, :, 1], rod[..., 0]
        arms = (lever @ vectors[..., None, :, :])  # (..., n, bodies, 6 joints, 3)
        jac = np.empty(shape + (len(body_joints), 6, 6), rot.dtype)
        jac[..., :3, :] = cross(axes[..., None, :, :], arms).swapaxes(-1, -2)
        jac[..., 3:, :] = axes.swapaxes(-1, -2)[..., None, :, :] * body_joints[:, None, :]
        points = point_map @ vectors  # F*, A*, P*
        return points[..., 0, :], dcm, jac, frames, points[..., 1:, :]

    def closure(self, x, rotation, tol=1e-12, max_iter=30):
        """Joint angles (..., n, 6) of every assembly for the flotor pose (x, R_F) (..., 3),
        (..., 3, 3) in S components: :meth:`.assembly_chain.ChainAssembly.closure` for all.

        Newton's method in local components (the same iterates: J_S^-1 e_S = J^-1 e_local)
        from the first-order closure G0 [x; vex(R_F)], the branch continuous with the
        reference; it iterates until every assembly's step meets the tolerance. A single pose
        starts instead from the angles of the previous single pose where those lie within
        WARM_RADIUS of the first-order start (the same branch): an integrator's successive
        right-hand sides are close, and crew_pushoff's then need 2.3 iterations instead of 3.
        The tolerance is the same, so the angles agree to rounding either way. The pose of
        the previous angles is known when :meth:`terms` evaluated the kinematics there
        (:meth:`remember_pose`): Newton's first step from them then needs no evaluation.
        """
        start = np.concatenate([x, vex_skew(rotation)], -1)
        first = matvec(self.g0, start[..., None, :])
        single = first.ndim == 2
        warm = self._last if single else None
        theta = None
        if (warm is not None and warm.dtype == first.dtype
                and np.abs(warm - first).max() <= WARM_RADIUS):
            try:
                theta = self._newton(warm, x, rotation, tol, max_iter, self._last_pose)
            except OutOfReach:   # not from there: the first-order start decides
                theta = None
        if theta is None:
            theta = self._newton(first, x, rotation, tol, max_iter)
        if single:   # new angles: their pose is not known until remember_pose
            self._last, self._last_pose = theta, None
        return theta

    def remember_pose(self, theta, kin) -> None:
        """Keep the pose (x, dcm, jac) of :meth:`kinematics` at the angles :meth:`closure`
        returned last (a single pose): the next closure's first Newton step starts there."""
        if theta is self._last:
            self._last_pose = kin[:3]

    def _newton(self, theta, x, rotation, tol, max_iter, known=None):
        """Newton's iteration from theta; ``known`` the pose (x, dcm, jac) at theta, if
        evaluated already."""
        x_t = matvec(self.p_ref, x[..., None, :])
        r_t = self.p_ref @ rotation[..., None, :, :] @ _mt(self.r_f)
        for _ in range(max_iter):
            x_c, dcm, jac = self.pose(theta) if known is None else known
            known = None
            error = np.concatenate([x_t - x_c, vex_skew(r_t @ _mt(dcm))], -1)
            step = np.linalg.solve(jac[..., 0, :, :], error[..., None])[..., 0]
            theta = theta + step
            scale = np.maximum(1.0, np.abs(theta).max(-1))
            if np.all(np.abs(step).max(-1) <= tol * scale):
                return theta
        worst = int(np.argmax(np.abs(step).max(-1).reshape(-1, step.shape[-2]).max(0)))
        raise OutOfReach(f"the flotor left the reach of the assembly chains (no loop closure "
                         f"for assembly {worst + 1} at flotor position "
                         f"{np.array2string(np.ravel(x)[:3], precision=4)} m)")

    def dynamics(self, theta, theta_dot, r, kin, bias):
        """M_t (..., n, 6, 6) and f_t (..., n, 6) of the open chains (Kane, without the joint
        springs); r (..., n, 7) = [current, a_in, alpha_in] local; kin at theta; bias
        (..., n, 2, 6): J_b_dot theta_dot of the arm and pushrod."""
        jac, frames, points = kin[2][..., 1:, :, :], kin[3], kin[4]
        lin, ang = jac[..., :3, :], jac[..., 3:, :]
        inertia = frames @ self.inertia @ _mt(frames)  # (..., n, 2, 3, 3), S (local) comps
        mass = self.mass[..., None, None]
        m_t = (mass * (_mt(lin) @ lin) + _mt(ang) @ inertia @ ang).sum(-3)
        twist = matvec(jac, theta_dot[..., None, :])
        a_in, alpha_in = r[..., None, 1:4], r[..., None, 4:7]
        force = -self.mass[..., None] * (a_in + cross(alpha_in, points) + bias[..., :3])
        spin = matvec(inertia, twist[..., 3:])
        torque = -matvec(inertia, alpha_in + bias[..., 3:]) - cross(twist[..., 3:], spin)
        f_t = (matvec(_mt(lin), force) + matvec(_mt(ang), torque)).sum(-2)
        f_t[..., 0] -= self.k1 * theta[..., 0] + self.coil_arm * r[..., 0]
        return m_t, f_t

    def terms(self, q, u, inputs, h=1e-30):
        """(M_a, f_a) of eq. C1 summed over the assemblies, and theta (..., n, 6).

        q, u (..., 6) flotor state; inputs (..., n, 7): [current, a_in, alpha_in] (S) of each
        assembly (:meth:`.assembly_chain.ChainAssembly.terms` for all, real states only).
        """
        rotation = body123_matrix(q[..., 3:])
        theta = self.closure(q[..., :3], rotation)
        kin = self.kinematics(theta)
        self.remember_pose(theta, kin)
        jac = kin[2][..., 0, :, :]
        twist_map = np.zeros(jac.shape)
        twist_map[..., :3, :3] = self.p_ref
        twist_map[..., 3:, 3:] = self.p_ref @ rotation[..., None, :, :]
        g = np.linalg.solve(jac, twist_map)  # theta_dot = g u (T = blockdiag(I, R_F))
        theta_dot = matvec(g, u[..., None, :])
        # c = J_dot theta_dot of F*, A*, P*: one complex step of the kinematics
        jac_c = self.kinematics(theta + 1j * h * theta_dot)[2]
        bias = matvec(np.imag(jac_c), theta_dot[..., None, :]) / h  # (..., n, 3, 6)
        r = np.concatenate([inputs[..., :1], matvec(self.p_ref, inputs[..., 1:4]),
                            matvec(self.p_ref, inputs[..., 4:7])], -1)
        m_t, f_t = self.dynamics(theta, theta_dot, r, kin, bias[..., 1:, :])
        f_t = f_t - self.joint_stiffness * theta
        rhs = f_t + matvec(m_t, np.linalg.solve(jac, bias[..., 0, :, None])[..., 0])
        return (_mt(g) @ m_t @ g).sum(-3), matvec(_mt(g), rhs).sum(-2), theta


def _point_maps(p):
    """Coefficients of the chain's points in [S, p2, alpha1, alpha2, R_F c_F] (eqs. 14, 17-20):
    (n, 3, 5) for F*, A*, P*, and (n, 3, 6, 5) for X_b - O_k (zero where joint k does not move
    body b: its partial velocity e_k x (X_b - O_k) vanishes with it)."""
    one, nil = np.ones_like(p["l1"]), np.zeros_like(p["l1"])
    rows = [[one, nil, nil, nil, nil], [one, p["l3"], nil, nil, nil],  # S, A2
            [one, p["l3"], -p["l2"], -p["l1"], nil], [one, p["l3"], -p["l2"], -p["l1"], -one],
            [one, p["l3"], p["a1"], p["a2"], nil], [one, p["p2"], nil, nil, nil]]  # F, F*, A*, P*
    coef = np.moveaxis(np.array(rows), (0, 1), (1, 2))  # (n, 6 points, 5)
    body = coef[:, 3:]
    lever = (body[:, :, None, :] - coef[:, _CENTERS][:, None, :, :]) * _BODY_JOINTS[..., None]
    return body, lever


def _inertia(entries):
    """[xx, yy, zz, xy, yz, zx] (..., 6) -> symmetric (..., 3, 3) (``me.inertia``'s order)."""
    xx, yy, zz, xy, yz, zx = np.moveaxis(entries, -1, 0)
    return np.stack([np.stack([xx, xy, zx], -1), np.stack([xy, yy, yz], -1),
                     np.stack([zx, yz, zz], -1)], -2)


def _blockdiag(m):
    """blockdiag(m, m) of stacked 3x3 matrices: (..., 3, 3) -> (..., 6, 6)."""
    out = np.zeros(m.shape[:-2] + (6, 6), dtype=m.dtype)
    out[..., :3, :3] = out[..., 3:, 3:] = m
    return out


def _mt(m):
    return m.swapaxes(-1, -2)
