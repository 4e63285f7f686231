"""Frequency responses of state-space systems on many frequencies at once.

G(s) = C (sI - A)^-1 B + D. With a well-conditioned eigendecomposition A = V diag(l) V^-1,
G(s) = (C V) diag(1/(s - l)) (V^-1 B) + D for every s in one vectorized product: O(n p m) per
frequency after one O(n^3) decomposition, against an O(n^3) solve per frequency. When V is
ill-conditioned (defective or nearly defective A), A is balanced (diagonal similarity) and
one LU solve per frequency runs batched inside numpy: the same accuracy as python-control's
evaluation, without a Python-level loop.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la


def points(dt, f_hz) -> np.ndarray:
    """Where a system is evaluated at ``f_hz``: s = j 2 pi f, or z = e^{j 2 pi f dt} when
    ``dt`` is a sample time (> 0)."""
    w = 2 * np.pi * np.atleast_1d(np.asarray(f_hz, dtype=float))
    return np.exp(1j * w * dt) if dt else 1j * w


EIG_CONDITION_LIMIT = 1e6  # beyond this, modal evaluation loses too many digits
ROUNDING = 1e-15


def freqresp(a, b, c, d, s) -> np.ndarray:
    """Complex response at the points ``s``: array (len(s), outputs, inputs).

    Examples
    --------
    1/(s + 1) at s = j:

    >>> import numpy as np
    >>> one = np.array([[1.0]])
    >>> freqresp(-one, one, one, 0 * one, np.array([1j]))
    array([[[0.5-0.5j]]])
    """
    a, b, c, d = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (a, b, c, d))
    s = np.atleast_1d(np.asarray(s, dtype=complex))
    if a.size == 0:
        return np.broadcast_to(d, (len(s), *d.shape)).astype(complex)
    lam, vec = la.eig(a)
    if np.linalg.cond(vec) < EIG_CONDITION_LIMIT:
        left = c @ vec
        right = la.solve(vec, b)
        resolvent = 1.0 / _guard(s[:, None] - lam[None, :], s[:, None], lam[None, :])
        return np.einsum("pn,fn,nm->fpm", left, resolvent, right) + d[None]
    return _batched(a, b, c, d, s)


def _batched(a, b, c, d, s, chunk: int = 256) -> np.ndarray:
    """One LAPACK solve per frequency, batched in C (numpy stacks), after balancing A."""
    ab, (scale, perm) = la.matrix_balance(a, permute=False, separate=True)
    bb = b / scale[:, None]
    cb = c * scale[None, :]
    n = a.shape[0]
    eye = np.eye(n)
    out = np.empty((len(s), c.shape[0], b.shape[1]), dtype=complex)
    for start in range(0, len(s), chunk):
        part = s[start:start + chunk]
        shifted = part[:, None, None] * eye[None] - ab[None]
        try:
            solved = np.linalg.solve(shifted, bb[None])
        except np.linalg.LinAlgError:  # a frequency exactly on a pole: nudge it by rounding
            bump = ROUNDING * (np.abs(part) + np.abs(ab).max() + 1.0)
            solved = np.linalg.solve(shifted + bump[:, None, None] * eye[None], bb[None])
        out[start:start + chunk] = cb @ solved + d[None]
    return out


def _guard(diff, s, lam):
    """s - lambda, with exact zeros (s on an undamped pole) replaced by rounding-size values.

    A frequency grid that contains a pole frequency exactly (e.g. the peak of an undamped mode)
    then gives a huge but finite response, as an LU solve in floating point does.
    """
    floor = ROUNDING * (np.abs(s) + np.abs(lam) + 1.0)
    return np.where(np.abs(diff) < floor, floor, diff)
