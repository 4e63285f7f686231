"""Frequency responses of state-space systems on many frequencies at once.

G(s) = C (sI - A)^-1 B + D. With a well-conditioned eigendecomposition A = V diag(l) V^-1,
G(s) = (C V) diag(1/(s - l)) (V^-1 B) + D for every s in one vectorized product: O(n p m) per
frequency after one O(n^3) decomposition, against an O(n^3) solve per frequency. When V is
ill-conditioned (defective or nearly defective A), A is balanced (diagonal similarity) and
brought to real Schur form A = Z T Z^T once; each frequency is then a quasi-triangular solve,
O(n^2 m) instead of the O(n^3) LU of python-control's evaluation, vectorized over the
frequencies and refined once against A itself (Laub [1]_ uses the Hessenberg form the same
way). Its error is that of one LU solve per frequency or smaller (tests/test_fastfreq.py
measures both against 30-digit arithmetic).

References
----------
.. [1] A. J. Laub, "Efficient multivariable frequency response computations", IEEE Trans.
   Automatic Control 26(2), 1981, 407-408.
.. [2] N. J. Higham, Accuracy and Stability of Numerical Algorithms, 2nd ed., SIAM 2002.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la

from .lapack import balanced, real_schur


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
    return _schur_path(a, b, c, d, s)


CHUNK_ENTRIES = 1 << 22  # complex entries of one (states, points x inputs) work array: 64 MB


def _schur_path(a, b, c, d, s) -> np.ndarray:
    """Evaluation through the real Schur form of the balanced A, a chunk of points at a time
    (at most 512, fewer when states x inputs is large: bounded memory).

    Solving with the transpose when there are fewer outputs than inputs halves the work:
    G(s)^T = B^T (sI - A^T)^-1 C^T.
    """
    if c.shape[0] < b.shape[1]:
        return _schur_path(a.T, c.T, b.T, d.T, s).transpose(0, 2, 1)
    chunk = int(np.clip(CHUNK_ENTRIES // max(a.shape[0] * b.shape[1], 1), 8, 512))
    a, b, c = balanced(a, b, c)
    t, z, _ = real_schur(a)
    panels = _panels(t)
    return np.concatenate([_refined(a, b, c, t, z, panels, s[i:i + chunk])
                           for i in range(0, len(s), chunk)]) + d[None]


def _refined(a, b, c, t, z, panels, s) -> np.ndarray:
    """C (sI - A)^-1 B at the points ``s`` (no D), with one step of iterative refinement.

    X = Z (sI - T)^-1 Z^T B is backward stable only in norm: on a badly scaled, strongly
    non-normal A (an ARIS closed loop: cond(V) ~ 1e9) it is off by ~1e-8 relative. One
    correction with the residual R = B - (sI - A) X, formed with A itself, brings it to the
    accuracy of an LU solve per point or better ([2]_, section 12.1).
    """
    n, m = b.shape
    s_cols = np.repeat(s, m)  # every column of the (n, len(s) m) right-hand side has its s
    b_cols = np.tile(b, len(s)).astype(complex)
    x = _real_times(z, _quasi_triangular_solve(t, panels, np.tile(z.T @ b, len(s)) + 0j,
                                               s_cols))
    residual = b_cols - s_cols * x + _real_times(a, x)
    correction = _quasi_triangular_solve(t, panels, _real_times(z.T, residual), s_cols)
    g = _real_times(c, x) + _real_times(c @ z, correction)
    return g.reshape(c.shape[0], len(s), m).transpose(1, 0, 2)


def _real_times(m: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Real matrix times complex 2-D C-contiguous array as one real product (half the flops
    of numpy's complex promotion)."""
    return (m @ x.view(np.float64)).view(np.complex128)


def _panels(t: np.ndarray, rows: int = 24) -> list[list[tuple[int, int]]]:
    """The (start, size) of the 1 x 1 and 2 x 2 diagonal blocks of a real Schur form,
    grouped into panels of about ``rows`` rows (a 2 x 2 block is never split)."""
    panels, panel, i = [], [], 0
    while i < t.shape[0]:
        size = 2 if i + 1 < t.shape[0] and t[i + 1, i] != 0.0 else 1
        panel.append((i, size))
        i += size
        if i - panel[0][0] >= rows:
            panels.append(panel)
            panel = []
    return panels + [panel] if panel else panels


def _quasi_triangular_solve(t, panels, rhs, s_cols) -> np.ndarray:
    """Y with (s_j I - T) y_j = rhs_j for every column j, T real quasi-upper-triangular.

    Block back-substitution: a panel's rows one diagonal block at a time (vectorized over
    the columns), then one real matrix product moves the panel into the rows above it.
    ``rhs`` is overwritten.
    """
    y = np.empty_like(rhs)
    for panel in reversed(panels):
        lo, hi = panel[0][0], panel[-1][0] + panel[-1][1]
        for start, size in reversed(panel):
            end = start + size
            acc = rhs[start:end] + _real_times(t[start:end, end:hi], y[end:hi])
            if size == 1:
                y[start] = acc[0] / _guard(s_cols - t[start, start], s_cols, t[start, start])
                continue
            (t00, t01), (t10, t11) = t[start:end, start:end]
            d0, d1 = s_cols - t00, s_cols - t11
            det = _guard(d0 * d1 - t01 * t10, s_cols * s_cols, t00 * t11 - t01 * t10)
            y[start] = (d1 * acc[0] + t01 * acc[1]) / det
            y[start + 1] = (t10 * acc[0] + d0 * acc[1]) / det
        rhs[:lo] += _real_times(t[:lo, lo:hi], y[lo:hi])
    return y


def _guard(diff, s, lam):
    """s - lambda, with exact zeros (s on an undamped pole) replaced by rounding-size values.

    A frequency grid that contains a pole frequency exactly (e.g. the peak of an undamped mode)
    then gives a huge but finite response, as an LU solve in floating point does.
    """
    floor = ROUNDING * (np.abs(s) + np.abs(lam) + 1.0)
    return np.where(np.abs(diff) < floor, floor, diff)
