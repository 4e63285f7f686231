"""Small-motion rigid-body kinematics shared by every model.

Generalized coordinates rho = [dp, theta]: the relative displacement of the flotor mass center
F* from its home F*_h and the small relative rotation vector, both in stator components
(see docs/conventions.md).

References
----------
.. [1] ARIS seed (Rupert, Hampton, Beech, NASA TM), eqs. 25 and 50-55: linearized partial
   velocities and the small-angle rotation phi n_phi.
.. [2] MIM seed, eq. 68: the skew-symmetric cross-product matrix.

The finite rotations of the nonlinear models (:mod:`.assembly_chain`, :mod:`.assembly_batch`,
:mod:`aris_ctl.simulation.nonlinear`) are at the end: elementary rotations, the flotor's
body-fixed 1-2-3 matrix and the vex of a skew part, all on stacked arrays (..., 3, 3) and
complex-safe (the complex-step linearizations pass complex angles).
"""

from __future__ import annotations

import numpy as np


def skew(r) -> np.ndarray:
    """Cross-product matrix: ``skew(r) @ v == np.cross(r, v)`` (MIM seed eq. 68).

    Examples
    --------
    >>> skew([1, 2, 3]) @ [4, 5, 6]  # r x v
    array([-3.,  6., -3.])
    """
    x, y, z = np.asarray(r, dtype=float)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def point_map(r) -> np.ndarray:
    """3x6 map from rho to the displacement of a flotor point at ``r`` (relative to F*_h).

    dp_P = dp + theta x r = [I, -skew(r)] rho  (the linearized partial velocity of eq. 25).
    """
    return np.hstack([np.eye(3), -skew(r)])


def rotation_map() -> np.ndarray:
    """3x6 map from rho to the flotor rotation vector theta."""
    return np.hstack([np.zeros((3, 3)), np.eye(3)])


def wrench_map(r) -> np.ndarray:
    """6x3 map from a force applied at ``r`` to its generalized force [f; r x f] = point_map^T f."""
    return point_map(r).T


def frame_twist_map(rotation: np.ndarray, r) -> np.ndarray:
    """6x6 map from rho to [x; phi] of a point at ``r`` in a frame with rows ``rotation``.

    This is eqs. 43 and 56 of the ARIS seed in matrix form: x = R (dp + theta x r),
    phi = R theta.
    """
    out = np.zeros((6, 6))
    out[:3] = rotation @ point_map(r)
    out[3:] = rotation @ rotation_map()
    return out


# --------------------------------------------------------------------------------------------
# Finite rotations on stacked arrays (complex-safe)
# --------------------------------------------------------------------------------------------


def rotation_pattern(axes, signs):
    """Constant parts of elementary rotations R_axis(sign * angle): R = E + cos E_c + sin E_s."""
    base, e_c, e_s = (np.zeros((len(axes), 3, 3)) for _ in range(3))
    for k, (axis, sign) in enumerate(zip(axes, signs, strict=True)):
        i, j = [(1, 2), (2, 0), (0, 1)][axis]
        base[k, axis, axis] = e_c[k, i, i] = e_c[k, j, j] = 1.0
        e_s[k, i, j], e_s[k, j, i] = -sign, sign
    return base, e_c, e_s


def rotations(angles, pattern):
    """Elementary rotations (..., k) -> (..., k, 3, 3) of a :func:`rotation_pattern`."""
    base, e_c, e_s = pattern
    return base + np.cos(angles)[..., None, None] * e_c + np.sin(angles)[..., None, None] * e_s


BODY123 = rotation_pattern([0, 1, 2], [1, 1, 1])   # body123_matrix's


def body123_matrix(angles):
    """S components of the flotor frame: Rx(q4) Ry(q5) Rz(q6) (body-fixed 1-2-3),
    (..., 3) -> (..., 3, 3).

    >>> bool(np.allclose(body123_matrix([0.0, 0.0, np.pi / 2]) @ [1, 0, 0], [0, 1, 0]))
    True
    """
    r = rotations(np.asarray(angles), BODY123)
    return r[..., 0, :, :] @ r[..., 1, :, :] @ r[..., 2, :, :]


_CROSS = (np.array([1, 2, 0]), np.array([2, 0, 1]))


def vex_skew(m):
    """vex of the skew part of (stacked) 3x3 matrices (..., 3, 3) -> (..., 3)."""
    i, j = _CROSS
    return 0.5 * (m[..., j, i] - m[..., i, j])


def matvec(m, v):
    """Stacked matrix-vector product (..., i, j) @ (..., j) -> (..., i)."""
    return (m @ v[..., None])[..., 0]
