"""Compiled kernels of :mod:`.assembly_batch`: one ARIS assembly chain at a time, in loops.

The nonlinear simulation evaluates the eight ARIS assembly chains at every right-hand side of
its integrator: a Newton loop closure, the chain's kinematics (twice: once in complex
arithmetic for J_dot theta_dot) and Kane's equations of the open chain, all on 3 x 3 and
6 x 6 arrays. Written as stacked numpy the work is a few hundred small array calls, and their
per-call overhead (1-3 us each) was the right-hand side's cost: ~0.7 ms of its ~1 ms. Here the
same mechanics is compiled by numba (``cache=True``: compiled once per machine, then loaded
from ``__pycache__``), and a right-hand side of the chains costs tens of microseconds.

Each kernel is the formula of the :mod:`.assembly_batch` docstring for one assembly; the
tables (``Tables``) are those :class:`~.assembly_batch.ChainBatch` builds from the config, and
the tests compare every kernel with sympy's per-assembly functions
(:class:`~.assembly_chain.ChainAssembly`) to roundoff.

The 6 x 6 systems are solved by Gaussian elimination with partial pivoting
(:func:`solve6`), which, unlike numba's ``np.linalg.solve``, reports a zero or non-finite
pivot instead of raising: a flotor outside the chains' reach must become
:class:`~aris_ctl.core.errors.OutOfReach`, not a linear-algebra error.

References
----------
.. [1] ARIS seed (Rupert, Hampton, Beech, NASA TM, Part Three), sections 2-4, eqs. 4-21.
.. [2] Kane, T.R., Levinson, D.A., Dynamics: Theory and Applications, 1985, sections 4.4, 6.1.
.. [3] Golub, G.H., Van Loan, C.F., Matrix Computations, 4th ed., 2013, section 3.4
   (Gaussian elimination with partial pivoting).
"""

from __future__ import annotations

import numpy as np
from numba import njit

# The tables of one config (built by ChainBatch), passed as tuples:
#   kin = (base, e_c, e_s, body_joints, rs_t, c_f, s_loc, lever, point_map):
#     base, e_c, e_s (6, 3, 3), the joints' elementary rotations R = base + cos E_c + sin E_s;
#     body_joints (3, 6); rs_t (n, 3, 3); c_f, s_loc (n, 3); lever (n, 3, 6, 5);
#     point_map (n, 3, 5);
#   frames = (p_ref, r_f), (n, 3, 3) each; g0 (n, 6, 6), the first-order closure;
#   dyn = (mass (n, 2), inertia (n, 2, 3, 3), k1 (n,), coil_arm (n,));
#   stiffness (n, 6), the joint springs;
#   options = (tol, max_iter, warm_radius, h): Newton's tolerance and iterations, the warm
#     start's radius, the complex step.

OK, SINGULAR, NO_CONVERGENCE = 0, 1, 2   # status of a closure


@njit(cache=True)
def _mm(a, b, out):
    """out = a @ b (3 x 3), any mix of real and complex (out of the result's dtype)."""
    for i in range(3):
        for j in range(3):
            out[i, j] = a[i, 0] * b[0, j] + a[i, 1] * b[1, j] + a[i, 2] * b[2, j]
    return out


@njit(cache=True)
def _mm_t(a, b, out):
    """out = a @ b' (3 x 3, real)."""
    for i in range(3):
        for j in range(3):
            out[i, j] = a[i, 0] * b[j, 0] + a[i, 1] * b[j, 1] + a[i, 2] * b[j, 2]
    return out


@njit(cache=True)
def _congruence(g, m, f, m_out, f_out):
    """m_out += g' m g and f_out += g' f (6 x 6)."""
    gm = np.zeros((6, 6))
    for i in range(6):
        for k in range(6):
            for j in range(6):
                gm[i, j] += g[k, i] * m[k, j]
            f_out[i] += g[k, i] * f[k]
    for i in range(6):
        for j in range(6):
            s = 0.0
            for k in range(6):
                s += gm[i, k] * g[k, j]
            m_out[i, j] += s


@njit(cache=True)
def _cross(a, b, out):
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]
    return out


@njit(cache=True)
def solve6(m, rhs):
    """x with m x = rhs (m (k, k), rhs (k, c)) by partial pivoting; (x, ok), ok False on a
    zero or non-finite pivot (m and rhs are not changed)."""
    a, x = m.copy(), rhs.copy()
    k, c = a.shape[0], x.shape[1]
    for col in range(k):
        piv = col
        for row in range(col + 1, k):
            if abs(a[row, col]) > abs(a[piv, col]):
                piv = row
        p = a[piv, col]
        if not (abs(p) > 0.0 and np.isfinite(p)):
            return x, False
        if piv != col:
            for j in range(k):
                a[col, j], a[piv, j] = a[piv, j], a[col, j]
            for j in range(c):
                x[col, j], x[piv, j] = x[piv, j], x[col, j]
        for row in range(col + 1, k):
            f = a[row, col] / p
            for j in range(col + 1, k):
                a[row, j] -= f * a[col, j]
            for j in range(c):
                x[row, j] -= f * x[col, j]
    for col in range(k - 1, -1, -1):
        for j in range(c):
            s = x[col, j]
            for i in range(col + 1, k):
                s -= a[col, i] * x[i, j]
            x[col, j] = s / a[col, col]
    return x, True


@njit(cache=True)
def chain(theta, i, nb, kin):
    """Kinematics of assembly i at joint angles theta (6,), real or complex, for its first
    ``nb`` bodies (1: the flotor alone, Newton's pose; 3: flotor, arm, pushrod).

    Returns (points (nb, 3): F*, A*, P*; dcm (3, 3); jac (nb, 6, 6); frames (2, 3, 3):
    arm (alpha) and pushrod), in the assembly's local components.
    """
    base, e_c, e_s, body_joints, rs_t, c_f, s_loc, lever, point_map = kin
    dt = theta.dtype
    rot = np.empty((6, 3, 3), dt)
    for k in range(6):
        c, s = np.cos(theta[k]), np.sin(theta[k])
        for r in range(3):
            for q in range(3):
                rot[k, r, q] = base[k, r, q] + c * e_c[k, r, q] + s * e_s[k, r, q]
    frames = np.empty((2, 3, 3), dt)
    tmp, tee, tmp2, dcm = (np.empty((3, 3), dt), np.empty((3, 3), dt), np.empty((3, 3), dt),
                           np.empty((3, 3), dt))
    rod = _mm(_mm(rot[3], rot[4], tmp), rot[5], frames[1])
    _mm(rod, rot[1], tee)
    alpha = _mm(_mm(tee, rot[2], tmp2), rs_t[i], frames[0])
    _mm(alpha, rot[0], dcm)
    vectors = np.empty((5, 3), dt)   # S, p2, alpha1, alpha2, R_F c_F (_chain_points)
    for r in range(3):
        vectors[0, r] = s_loc[i, r]
        vectors[1, r] = rod[r, 1]
        vectors[2, r] = alpha[r, 0]
        vectors[3, r] = alpha[r, 1]
        vectors[4, r] = dcm[r, 0] * c_f[i, 0] + dcm[r, 1] * c_f[i, 1] + dcm[r, 2] * c_f[i, 2]
    axes = np.empty((6, 3), dt)   # e_k of theta_k
    for r in range(3):
        axes[0, r], axes[1, r], axes[2, r] = -alpha[r, 2], rod[r, 0], tee[r, 2]
        axes[3, r], axes[4, r], axes[5, r] = 0.0, rot[3, r, 1], rod[r, 0]
    axes[3, 2] = 1.0
    jac = np.zeros((nb, 6, 6), dt)
    points = np.zeros((nb, 3), dt)
    arm, lin = np.empty(3, dt), np.empty(3, dt)
    for b in range(nb):
        for r in range(3):
            for m in range(5):
                points[b, r] += point_map[i, b, m] * vectors[m, r]
        for k in range(6):
            for r in range(3):
                arm[r] = 0.0
                for m in range(5):
                    arm[r] += lever[i, b, k, m] * vectors[m, r]
            _cross(axes[k], arm, lin)
            for r in range(3):
                jac[b, r, k] = lin[r]
                jac[b, 3 + r, k] = axes[k, r] * body_joints[b, k]
    return points, dcm, jac, frames


@njit(cache=True)
def _vex_skew(m, out, at):
    out[at] = 0.5 * (m[2, 1] - m[1, 2])
    out[at + 1] = 0.5 * (m[0, 2] - m[2, 0])
    out[at + 2] = 0.5 * (m[1, 0] - m[0, 1])


@njit(cache=True)
def first_order(x, rotation, g0):
    """The first-order closures G0 [x; vex(R_F)] of every assembly (n, 6)."""
    start = np.empty(6)
    start[:3] = x
    _vex_skew(rotation, start, 3)
    n = g0.shape[0]
    out = np.empty((n, 6))
    for i in range(n):
        for r in range(6):
            out[i, r] = 0.0
            for c in range(6):
                out[i, r] += g0[i, r, c] * start[c]
    return out


@njit(cache=True)
def newton(theta0, i, x, rotation, tol, max_iter, kin, frames):
    """Newton's loop closure of assembly i from theta0: (theta, status, iterations, step)."""
    p_ref, r_f = frames
    x_t, r_t = np.empty(3), np.empty((3, 3))
    tmp = np.empty((3, 3))
    _mm(p_ref[i], rotation, tmp)
    _mm_t(tmp, r_f[i], r_t)
    for r in range(3):
        x_t[r] = p_ref[i, r, 0] * x[0] + p_ref[i, r, 1] * x[1] + p_ref[i, r, 2] * x[2]
    theta = theta0.copy()
    error, step_max = np.empty((6, 1)), np.inf
    for it in range(max_iter):
        points, dcm, jac, _ = chain(theta, i, 1, kin)
        for r in range(3):
            error[r, 0] = x_t[r] - points[0, r]
        _vex_skew(_mm_t(r_t, dcm, tmp), error[:, 0], 3)
        step, ok = solve6(jac[0], error)
        if not ok:
            return theta, SINGULAR, it + 1, step_max
        step_max, scale = 0.0, 1.0
        for r in range(6):
            theta[r] += step[r, 0]
            step_max = max(step_max, abs(step[r, 0]))
            scale = max(scale, abs(theta[r]))
        if step_max <= tol * scale:   # also False for a nan step
            return theta, OK, it + 1, step_max
    return theta, NO_CONVERGENCE, max_iter, step_max


@njit(cache=True)
def closure(x, rotation, warm, use_warm, options, kin, frames, g0):
    """Joint angles (n, 6) of every assembly for the flotor pose (x, R_F): Newton from
    ``warm`` where ``use_warm`` and every angle lies within ``warm_radius`` of the
    first-order start, else (or where that fails) from the first-order start.

    Returns (theta, status, worst, iterations): the first assembly that did not close and
    the Newton iterations of all assemblies.
    """
    tol, max_iter, warm_radius, _ = options
    first = first_order(x, rotation, g0)
    n = first.shape[0]
    start_warm = use_warm and np.abs(warm - first).max() <= warm_radius
    theta = np.empty((n, 6))
    total = 0
    for i in range(n):
        status, t = NO_CONVERGENCE, first[i]
        if start_warm:
            t, status, it, _ = newton(warm[i], i, x, rotation, tol, max_iter, kin, frames)
            total += it
        if status != OK:
            t, status, it, _ = newton(first[i], i, x, rotation, tol, max_iter, kin, frames)
            total += it
        if status != OK:
            return theta, status, i, total
        theta[i] = t
    return theta, OK, -1, total


@njit(cache=True)
def dynamics(theta, theta_dot, r, jac, frames, points, bias, dyn, i):
    """M_t (6, 6) and f_t (6,) of assembly i's open chain (Kane, without the joint springs):
    r (7,) = [current, a_in, alpha_in] local; jac (3, 6, 6), frames, points (2, 3) of the
    full kinematics; bias (2, 6): J_b_dot theta_dot of the arm and the pushrod."""
    mass, inertia, k1, coil_arm = dyn
    m_t, f_t = np.zeros((6, 6)), np.zeros(6)
    inert, tmp = np.empty((3, 3)), np.empty((3, 3))
    twist, spin, force, torque = np.empty(6), np.empty(3), np.empty(3), np.empty(3)
    w_arm, w_spin = np.empty(3), np.empty(3)
    for b in range(2):
        _mm_t(_mm(frames[b], inertia[i, b], tmp), frames[b], inert)
        jb = jac[b + 1]
        for k in range(6):
            for c in range(6):
                s = 0.0
                for p in range(3):
                    s += mass[i, b] * jb[p, k] * jb[p, c]
                    for q in range(3):
                        s += jb[3 + p, k] * inert[p, q] * jb[3 + q, c]
                m_t[k, c] += s
        for p in range(6):
            twist[p] = 0.0
            for k in range(6):
                twist[p] += jb[p, k] * theta_dot[k]
        _cross(r[4:7], points[b], w_arm)
        for p in range(3):
            force[p] = -mass[i, b] * (r[1 + p] + w_arm[p] + bias[b, p])
            spin[p] = 0.0
            torque[p] = 0.0
            for q in range(3):
                spin[p] += inert[p, q] * twist[3 + q]
                torque[p] -= inert[p, q] * (r[4 + q] + bias[b, 3 + q])
        _cross(twist[3:], spin, w_spin)
        for p in range(3):
            torque[p] -= w_spin[p]
        for k in range(6):
            for p in range(3):
                f_t[k] += jb[p, k] * force[p] + jb[3 + p, k] * torque[p]
    f_t[0] -= k1[i] * theta[0] + coil_arm[i] * r[0]
    return m_t, f_t


@njit(cache=True)
def body123(angles, pattern):
    """Rx(q4) Ry(q5) Rz(q6) of :func:`.kinematics.body123_matrix` (its pattern's tables)."""
    base, e_c, e_s = pattern
    rot = np.empty((3, 3, 3))
    for k in range(3):
        c, s = np.cos(angles[k]), np.sin(angles[k])
        for r in range(3):
            for q in range(3):
                rot[k, r, q] = base[k, r, q] + c * e_c[k, r, q] + s * e_s[k, r, q]
    tmp, out = np.empty((3, 3)), np.empty((3, 3))
    return _mm(_mm(rot[0], rot[1], tmp), rot[2], out)


@njit(cache=True)
def _matvec(m, v, out):
    for r in range(m.shape[0]):
        out[r] = 0.0
        for c in range(m.shape[1]):
            out[r] += m[r, c] * v[c]
    return out


@njit(cache=True)
def assembly_terms(theta, u, inputs, rotation, h, i, kin, p_ref, dyn, stiffness):
    """(M_t, f_t - K_j theta + M_t J^-1 c_F, g, ok) of assembly i at its closed angles theta:
    its part of eq. C1 is (g' M_t g, g' (...)), theta_dot = g u, g = J^-1 blockdiag(P, P R_F)."""
    points, _, jac, frames = chain(theta, i, 3, kin)
    twist_map = np.zeros((6, 6))
    tmp = np.empty((3, 3))
    _mm(p_ref[i], rotation, tmp)
    twist_map[:3, :3], twist_map[3:, 3:] = p_ref[i], tmp
    g, ok = solve6(jac[0], twist_map)
    theta_dot = _matvec(g, u, np.empty(6))
    # c = J_dot theta_dot of F*, A*, P*: one complex step of the kinematics
    jac_c = chain(theta + 1j * h * theta_dot, i, 3, kin)[2]
    bias = np.empty((3, 6))
    for b in range(3):
        _matvec(jac_c[b].imag, theta_dot, bias[b])
    bias /= h
    r = np.empty(7)
    r[0] = inputs[0]
    _matvec(p_ref[i], inputs[1:4], r[1:4])
    _matvec(p_ref[i], inputs[4:7], r[4:7])
    m_t, f_t = dynamics(theta, theta_dot, r, jac, frames, points[1:], bias[1:], dyn, i)
    corr, ok_c = solve6(jac[0], bias[:1].T.copy())
    rhs = f_t - stiffness[i] * theta + _matvec(m_t, corr[:, 0], np.empty(6))
    return m_t, rhs, g, ok and ok_c


@njit(cache=True)
def terms(q, u, inputs, warm, use_warm, options, b123, kin, frames, g0, dyn, stiffness):
    """(M_a (6, 6), f_a (6,), theta (n, 6), status, worst, iterations) of eq. C1 summed over
    the assemblies at flotor state q, u (6,) and inputs (n, 7) (S components); the closure
    starts from ``warm`` if ``use_warm`` (:func:`closure`)."""
    rotation = body123(q[3:], b123)
    theta, status, worst, iterations = closure(q[:3], rotation, warm, use_warm, options, kin,
                                               frames, g0)
    m_a, f_a = np.zeros((6, 6)), np.zeros(6)
    if status != OK:
        return m_a, f_a, theta, status, worst, iterations
    for i in range(theta.shape[0]):
        m_i, f_i, g, ok = assembly_terms(theta[i], u, inputs[i], rotation, options[3], i, kin,
                                         frames[0], dyn, stiffness)
        if not ok:
            return m_a, f_a, theta, SINGULAR, i, iterations
        _congruence(g, m_i, f_i, m_a, f_a)
    return m_a, f_a, theta, OK, -1, iterations


@njit(cache=True)
def kinematics(theta, nb, kin):
    """:func:`chain` of every state and assembly, theta (N, n, 6): points (N, n, nb, 3),
    dcm (N, n, 3, 3), jac (N, n, nb, 6, 6), frames (N, n, 2, 3, 3)."""
    big, n = theta.shape[0], theta.shape[1]
    dt = theta.dtype
    points, dcm = np.empty((big, n, nb, 3), dt), np.empty((big, n, 3, 3), dt)
    jac, frames = np.empty((big, n, nb, 6, 6), dt), np.empty((big, n, 2, 3, 3), dt)
    for k in range(big):
        for i in range(n):
            points[k, i], dcm[k, i], jac[k, i], frames[k, i] = chain(theta[k, i], i, nb, kin)
    return points, dcm, jac, frames


@njit(cache=True)
def terms_batch(q, u, inputs, options, b123, kin, frames, g0, dyn, stiffness):
    """:func:`terms` of N states q, u (N, 6), inputs (N, n, 7), each from its first-order
    start (``options``' warm radius unused): (M_a, f_a, theta, status, sample, worst)."""
    big, n = q.shape[0], g0.shape[0]
    m_a, f_a, theta = np.zeros((big, 6, 6)), np.zeros((big, 6)), np.zeros((big, n, 6))
    no_warm = np.zeros((n, 6))
    for k in range(big):
        m_k, f_k, t_k, status, worst, _ = terms(q[k], u[k], inputs[k], no_warm, False, options,
                                                b123, kin, frames, g0, dyn, stiffness)
        if status != OK:
            return m_a, f_a, theta, status, k, worst
        m_a[k], f_a[k], theta[k] = m_k, f_k, t_k
    return m_a, f_a, theta, OK, -1, -1
