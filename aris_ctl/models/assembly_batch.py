"""All ARIS assemblies of a config at once: the chain kinematics, loop closure and terms (C1)
of :mod:`.assembly_chain` (the simulation's right-hand side).

:class:`~.assembly_chain.ChainAssembly` evaluates sympy's lambdified expressions of one
assembly; a right-hand side call of the integrator needs eight closures (Newton) and their
terms, and the scalar expression trees cost ~1 ms per assembly in Python. Here the same
mechanics is written in terms of the chain's frames and points, for every assembly (and any
leading batch of states, e.g. all output samples); :class:`ChainBatch` builds the tables and
the compiled kernels of :mod:`.chain_kernel` evaluate them, one assembly at a time (written
as stacked numpy, the few hundred small array calls of a right-hand side cost ~0.7 ms; the
kernels ~0.09 ms for the eight ARIS assemblies):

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
from . import chain_kernel as ck
from .assembly_chain import PARAM_NAMES
from .kinematics import BODY123, rotation_pattern

# joint k of theta: the axis of its elementary rotation and the sign of its angle
# (theta1: -theta1 about alpha3; theta2: p1; theta3: t3; theta4..6: body-fixed 3-2-1)
_JOINTS = rotation_pattern([2, 0, 2, 2, 1, 0], [-1, 1, 1, 1, 1, 1])
# joints between the stator and each body of the Jacobians (flotor F*, arm A*, pushrod P*)
_BODY_JOINTS = np.array([[1, 1, 1, 1, 1, 1], [0, 1, 1, 1, 1, 1], [0, 0, 0, 1, 1, 1]], float)
# joint centres O_k: F for theta1, A2 for theta2-3, S for theta4-6 (rows of _point_map)
_CENTERS = [2, 1, 1, 0, 0, 0]
# a previous closure starts the next one if no joint angle is further than this from the
# first-order start [rad]: well inside the branch (other branches are ~1 rad away), well
# outside the first-order error (~|x|^2: 1e-6 rad at mm motions)
WARM_RADIUS = 1e-2


class ChainBatch:
    """Every ARIS assembly of a config (a list of :class:`~.assembly_chain.ChainNumbers`).

    The tables are built here; the work is done by the compiled kernels of
    :mod:`.chain_kernel`, one assembly at a time (the formulas of this module's docstring).
    """

    def __init__(self, numbers):
        par = np.array([n.params for n in numbers], float)  # (n, N_PARAMS)
        scalars = dict(zip(PARAM_NAMES, par.T, strict=False))
        self.names = [n.name for n in numbers]
        self.length = {k: scalars[k] for k in ("l1", "l2", "l3", "a1", "a2", "p2")}
        off = len(PARAM_NAMES)
        point_map, lever = _point_maps(scalars)
        self._kin = tuple(np.ascontiguousarray(a, float) for a in (
            *_JOINTS, _BODY_JOINTS, par[:, off:off + 9].reshape(-1, 3, 3).transpose(0, 2, 1),
            par[:, off + 9:off + 12], par[:, off + 12:off + 15], lever, point_map))
        self._frames = tuple(np.ascontiguousarray(a, float) for a in (
            [n.stinger_frame for n in numbers], [n.flexure_frame for n in numbers]))
        # the flotor's Jacobian at the reference (each assembly by the kernel the closure
        # uses: the batch kernel of kinematics() would be one more compilation)
        jac = np.array([ck.chain(np.zeros(6), i, 1, self._kin)[2][0]
                        for i in range(len(numbers))])
        p_ref = self._frames[0]
        self._g0 = np.linalg.inv(_blockdiag(np.swapaxes(p_ref, -1, -2)) @ jac)
        inertia = np.stack([_inertia(par[:, off + 15:off + 21]),
                            _inertia(par[:, off + 21:off + 27])], 1)  # (n, 2, 3, 3)
        self._dyn = tuple(np.ascontiguousarray(a, float) for a in (
            np.stack([scalars["ma"], scalars["mp"]], -1), inertia, scalars["k1"],
            scalars["kf"] * (scalars["l1"] + scalars["l4"])))
        self._stiffness = np.array([n.joint_stiffness for n in numbers], float)
        self._body123 = tuple(np.ascontiguousarray(a) for a in BODY123)
        self._last = None     # the angles of the last single pose closed (a warm start)
        self.iterations = 0   # Newton iterations of the last closure, all assemblies

    def kinematics(self, theta, bodies: int = 3):
        """Flotor pose and the twist Jacobians of the chain at joint angles theta (..., n, 6),
        real or complex.

        Returns
        -------
        x, dcm, jac, frames, points
            x (..., n, 3): F* and dcm (..., n, 3, 3): Si.dcm(Fl), local components (those of
            ``ChainDerivation.pose``); jac (..., n, bodies, 6, 6): [v; w] per theta_dot of the
            flotor (F*), the arm (A*) and the pushrod (P*); frames (..., n, 2, 3, 3): arm
            (alpha) and pushrod; points (..., n, bodies - 1, 3): A*, P* from the stator origin.
        """
        theta = np.asarray(theta)
        theta = theta.astype(complex if np.iscomplexobj(theta) else float, copy=False)
        lead = theta.shape[:-1]
        out = ck.kinematics(np.ascontiguousarray(theta.reshape(-1, *lead[-1:], 6)), bodies,
                            self._kin)
        points, dcm, jac, frames = (a.reshape(lead + a.shape[2:]) for a in out)
        return points[..., 0, :], dcm, jac, frames, points[..., 1:, :]

    def pose(self, theta):
        """(x, dcm, jac) of :meth:`kinematics` with jac (..., n, 1, 6, 6) of the flotor alone:
        what the loop closure needs."""
        return self.kinematics(theta, 1)[:3]

    def closure(self, x, rotation, tol=1e-12, max_iter=30):
        """Joint angles (..., n, 6) of every assembly for the flotor pose (x, R_F) (..., 3),
        (..., 3, 3) in S components: :meth:`.assembly_chain.ChainAssembly.closure` for all.

        Newton's method in local components (the same iterates: J_S^-1 e_S = J^-1 e_local)
        from the first-order closure G0 [x; vex(R_F)], the branch continuous with the
        reference; each assembly iterates until its step meets the tolerance. A single pose
        starts instead from the angles of the previous single pose where those lie within
        WARM_RADIUS of the first-order start (the same branch; an assembly that does not
        close from there starts again from the first-order start): an integrator's
        successive right-hand sides are close, and crew_pushoff's then need 2.3 iterations
        instead of 3. The tolerance is the same, so the angles agree to rounding either way.

        Raises
        ------
        OutOfReach
            An assembly does not close (the flotor has left the chains' reach).
        """
        x, rotation = np.asarray(x, float), np.asarray(rotation, float)
        if x.ndim > 1:   # a batch: each from its first-order start, the warm one untouched
            flat = [self._closed(xk, rk, None, tol, max_iter)[0] for xk, rk in
                    zip(x.reshape(-1, 3), rotation.reshape(-1, 3, 3), strict=True)]
            return np.array(flat).reshape(x.shape[:-1] + (len(self.names), 6))
        theta, self.iterations = self._closed(x, rotation, self._last, tol, max_iter)
        self._last = theta
        return theta

    def _closed(self, x, rotation, warm, tol, max_iter):
        options = (float(tol), int(max_iter), WARM_RADIUS, 0.0)
        theta, status, worst, iterations = ck.closure(
            x, rotation, self._no_warm() if warm is None else warm, warm is not None, options,
            self._kin, self._frames, self._g0)
        if status != ck.OK:
            raise _out_of_reach(worst, x)
        return theta, iterations

    def _no_warm(self):
        return np.zeros((len(self.names), 6))

    def dynamics(self, theta, theta_dot, r, kin, bias):
        """M_t (n, 6, 6) and f_t (n, 6) of the open chains (Kane, without the joint springs);
        r (n, 7) = [current, a_in, alpha_in] local; kin of :meth:`kinematics` at theta;
        bias (n, 2, 6): J_b_dot theta_dot of the arm and pushrod."""
        _, _, jac, frames, points = kin
        out = [ck.dynamics(theta[i], theta_dot[i], r[i], jac[i], frames[i], points[i],
                           bias[i], self._dyn, i) for i in range(len(self.names))]
        return np.array([o[0] for o in out]), np.array([o[1] for o in out])

    def terms(self, q, u, inputs, h=1e-30):
        """(M_a, f_a) of eq. C1 summed over the assemblies, and theta (..., n, 6).

        q, u (..., 6) flotor state; inputs (..., n, 7): [current, a_in, alpha_in] (S) of each
        assembly (:meth:`.assembly_chain.ChainAssembly.terms` for all, real states only). A
        single state is closed from the previous one (:meth:`closure`), a batch (the output
        samples of a run) from the first-order start.

        Raises
        ------
        OutOfReach
            The flotor has left the chains' reach.
        """
        q, u, inputs = (np.ascontiguousarray(a, float) for a in (q, u, inputs))
        options = (1e-12, 30, WARM_RADIUS, float(h))
        tables = (self._body123, self._kin, self._frames, self._g0, self._dyn, self._stiffness)
        if q.ndim == 1:
            use_warm = self._last is not None
            m_a, f_a, theta, status, worst, self.iterations = ck.terms(
                q, u, inputs, self._last if use_warm else self._no_warm(), use_warm, options,
                *tables)
            if status != ck.OK:
                raise _out_of_reach(worst, q)
            self._last = theta
            return m_a, f_a, theta
        lead = q.shape[:-1]
        m_a, f_a, theta, status, sample, worst = ck.terms_batch(
            *(np.ascontiguousarray(a.reshape(-1, *a.shape[len(lead):])) for a in (q, u, inputs)),
            options, *tables)
        if status != ck.OK:
            raise _out_of_reach(worst, q.reshape(-1, 6)[sample])
        return (m_a.reshape(lead + (6, 6)), f_a.reshape(lead + (6,)),
                theta.reshape(lead + theta.shape[1:]))


def _out_of_reach(worst, x) -> OutOfReach:
    return OutOfReach(f"the flotor left the reach of the assembly chains (no loop closure for "
                      f"assembly {worst + 1} at flotor position "
                      f"{np.array2string(np.ravel(x)[:3], precision=4)} m)")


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


def compile_kernels() -> None:
    """Compile (or load from numba's cache) the kernels a simulation calls, on made-up
    assemblies: ``make setup`` runs it once, so that no command pays the compilation
    (~10-40 s, by the machine) on its first ARIS simulation."""
    from .assembly_chain import N_PARAMS, ChainNumbers

    rng = np.random.default_rng(0)
    frame = np.eye(3)
    numbers = [ChainNumbers(f"a{k}", 0.1 + rng.random(N_PARAMS), frame, frame, np.zeros(6))
               for k in range(2)]
    batch = ChainBatch(numbers)
    state, inputs = np.zeros(6), np.zeros((len(numbers), 7))
    for q, u, w in ((state, state, inputs),
                    (np.zeros((2, 6)), np.zeros((2, 6)), np.zeros((2, len(numbers), 7)))):
        try:
            batch.terms(q, u, w)
        except OutOfReach:   # made-up chains need not close: the types are what compiles
            pass
