"""Small-motion rigid-body kinematics shared by every model.

Generalized coordinates rho = [dp, theta]: the relative displacement of the flotor mass center
F* from its home F*_h and the small relative rotation vector, both in stator components
(see docs/conventions.md).

References
----------
.. [1] ARIS seed (Rupert, Hampton, Beech, NASA TM), eqs. 25 and 50-55: linearized partial
   velocities and the small-angle rotation phi n_phi.
.. [2] MIM seed, eq. 68: the skew-symmetric cross-product matrix.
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
