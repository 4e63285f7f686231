"""LAPACK's real Schur form (dgees), diagonal balancing (dgebal), linear solve (dgesv),
singular value decomposition (dgesdd) and symmetric eigensolver (dsyevd), called directly.

``scipy.linalg.schur`` and ``scipy.linalg.matrix_balance`` call these routines after an
array-API dispatch and argument checks that cost ~60 us a call: on the 12 x 12 Hamiltonians of
a small Riccati solve or the 24-state closed loop of a small H2 design, as much as the work.
The functions here call the same routines with the same arguments and workspace, so their
results are those of scipy to the bit (``tests/test_lapack.py``). ``numpy.linalg.solve``,
``svd`` and ``eigh`` / ``eigvalsh`` cost 3-5 us a call on 6 x 6 matrices, 2-4 us of it their
type checks and error-state context; :func:`solve`, :func:`svd`, :func:`singular_values` and
:func:`symmetric_eig` call the same LAPACK routines (numpy's ``eigh`` is dsyevd on the lower
triangle, ``solve`` dgesv, ``svd`` dgesdd) for 1-3 us; they equal numpy's results to
roundoff (``tests/test_lapack.py``; the two packages ship their own OpenBLAS builds).

References
----------
.. [1] E. Anderson et al., LAPACK Users' Guide, 3rd ed., SIAM 1999: DGEES, DGEBAL, DGESV,
   DGESDD, DSYEVD.
"""

from __future__ import annotations

import functools

import numpy as np
import scipy.linalg as sla


@functools.lru_cache(maxsize=None)
def lapack(name: str):
    """The double-precision real LAPACK routine ``name`` (scipy's wrapper of it)."""
    return sla.get_lapack_funcs(name, (np.zeros((1, 1)),))


@functools.lru_cache(maxsize=None)
def gees_lwork(n: int) -> int:
    """The workspace ``scipy.linalg.schur`` queries for an n x n real matrix."""
    work = lapack("gees")(lambda re, im: None, np.zeros((n, n)), lwork=-1)[-2]
    return int(work[0].real)


def real_schur(a: np.ndarray, select=None,
               check_finite: bool = True) -> tuple[np.ndarray, np.ndarray, int]:
    """(T, Z, sdim): ``scipy.linalg.schur(a, output="real", sort=select)`` of a real square
    float array, with ``sdim`` (0 without ``select``).

    ``select(re, im)`` is True for the eigenvalues ordered first. ``check_finite=False``:
    the caller knows ``a`` is finite (LAPACK must not see infs or NaNs).

    Raises
    ------
    ValueError
        ``a`` has non-finite entries (scipy's message).
    numpy.linalg.LinAlgError
        LAPACK cannot reorder or does not converge (scipy's messages).

    Examples
    --------
    >>> t, z, k = real_schur(np.array([[1.0, 2.0], [0.0, -3.0]]), lambda re, im: re < 0)
    >>> float(t[0, 0]), k
    (-3.0, 1)
    """
    if check_finite and not np.isfinite(a).all():
        raise ValueError("array must not contain infs or NaNs")
    n = a.shape[0]
    if n == 0:
        return np.zeros((0, 0)), np.zeros((0, 0)), 0
    rule = select if select is not None else (lambda re, im: None)
    result = lapack("gees")(rule, a, lwork=gees_lwork(n), sort_t=int(select is not None))
    info = result[-1]
    if info < 0:   # pragma: no cover - LAPACK argument error
        raise ValueError(f"illegal value in {-info}-th argument of internal gees")
    if info == n + 1:
        raise np.linalg.LinAlgError("Eigenvalues could not be separated for reordering.")
    if info == n + 2:
        raise np.linalg.LinAlgError("Leading eigenvalues do not satisfy sort condition.")
    if info > 0:
        raise np.linalg.LinAlgError("Schur form not found. Possibly ill-conditioned.")
    return result[0], result[-3], int(result[1])


def balance_scaling(a: np.ndarray) -> np.ndarray:
    """The diagonal scaling of ``scipy.linalg.matrix_balance(a, permute=False,
    separate=True)`` (its ``scale``): D with D^-1 a D balanced (powers of 2).

    Examples
    --------
    >>> a = np.array([[1.0, 1024.0], [1.0 / 1024, 1.0]])
    >>> d = balance_scaling(a)
    >>> b = a * (1.0 / d)[:, None] * d[None, :]  # off-diagonal 1024 : 1/1024 -> 4 : 1
    >>> float(b[0, 1]), float(b[1, 0])
    (2.0, 0.5)
    """
    if not np.isfinite(a).all():
        raise ValueError("array must not contain infs or NaNs")
    if a.shape[0] == 0:
        return np.ones(0)
    # JOB = 'S' (scale, no permutation): ILO = 1, IHI = N, so every entry is a scale factor
    scale, info = lapack("gebal")(a, scale=1, permute=0)[3:]
    if info < 0:   # pragma: no cover - LAPACK argument error
        raise ValueError(f"gebal: illegal value in argument {-info}")
    return scale


def balanced(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, ...]:
    """(D^-1 a D, D^-1 b, c D) with D = :func:`balance_scaling` of ``a``: the same system
    with its state scaled for the eigenvalue and Schur computations (powers of 2: exact).

    Examples
    --------
    >>> a = np.array([[1.0, 1024.0], [1.0 / 1024, 1.0]])
    >>> ab, bb, cb = balanced(a, np.ones((2, 1)), np.ones((1, 2)))
    >>> float(ab[0, 1]), float(ab[1, 0]), float((cb @ bb)[0, 0])   # c b unchanged
    (2.0, 0.5, 2.0)
    """
    d = balance_scaling(a)
    return a * (1.0 / d)[:, None] * d[None, :], b / d[:, None], c * d[None, :]



def solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """x with ``a @ x = b`` for a square ``a`` (LAPACK dgesv, LU with partial pivoting).

    Raises
    ------
    numpy.linalg.LinAlgError
        ``a`` is exactly singular (a zero pivot), as ``numpy.linalg.solve`` says it.

    Examples
    --------
    >>> solve(np.array([[2.0, 0.0], [0.0, 4.0]]), np.array([[2.0], [2.0]])).ravel().tolist()
    [1.0, 0.5]
    """
    if not a.size:
        return np.zeros((0,) + b.shape[1:])
    _, _, x, info = lapack("gesv")(a, b)
    if info > 0:
        raise np.linalg.LinAlgError("Singular matrix")
    return x


@functools.lru_cache(maxsize=None)
def _gesdd_lwork(m: int, n: int, vectors: bool) -> int:
    query = sla.get_lapack_funcs("gesdd_lwork", (np.zeros((1, 1)),))
    return int(sla.lapack._compute_lwork(query, m, n, compute_uv=int(vectors), full_matrices=0))


def _gesdd(a: np.ndarray, vectors: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    u, s, vt, info = lapack("gesdd")(a, compute_uv=int(vectors), full_matrices=0,
                                     lwork=_gesdd_lwork(*a.shape, vectors))
    if info != 0:
        raise np.linalg.LinAlgError("SVD did not converge")
    return u, s, vt


def svd(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The thin SVD (U, s, Vt) of a real matrix, s largest first (LAPACK dgesdd, as
    ``numpy.linalg.svd(a, full_matrices=False)``).

    Raises
    ------
    numpy.linalg.LinAlgError
        dgesdd does not converge.

    Examples
    --------
    >>> u, s, vt = svd(np.array([[0.0, 2.0], [1.0, 0.0]]))
    >>> s.tolist(), bool(np.allclose(u * s @ vt, [[0.0, 2.0], [1.0, 0.0]]))
    ([2.0, 1.0], True)
    """
    m, n = a.shape
    if not min(m, n):
        return np.zeros((m, 0)), np.zeros(0), np.zeros((0, n))
    return _gesdd(a, vectors=True)


def singular_values(a: np.ndarray) -> np.ndarray:
    """The singular values of :func:`svd` without the vectors (dgesdd; raises as it does).

    >>> singular_values(np.array([[3.0, 0.0], [0.0, -4.0]])).tolist()
    [4.0, 3.0]
    """
    return _gesdd(a, vectors=False)[1] if a.size else np.zeros(0)


def symmetric_eig(a: np.ndarray, vectors: bool = False):
    """Eigenvalues (ascending) of a real symmetric matrix from its lower triangle, with the
    orthonormal eigenvectors as columns if ``vectors`` (LAPACK dsyevd, as ``numpy.linalg.eigh``).

    Raises
    ------
    numpy.linalg.LinAlgError
        dsyevd does not converge.

    Examples
    --------
    >>> symmetric_eig(np.array([[2.0, 1.0], [1.0, 2.0]])).tolist()
    [1.0, 3.0]
    """
    if not a.size:
        return (np.zeros(0), np.zeros((0, 0))) if vectors else np.zeros(0)
    w, v, info = lapack("syevd")(a, compute_v=int(vectors), lower=1)
    if info != 0:
        raise np.linalg.LinAlgError("Eigenvalues did not converge")
    return (w, v) if vectors else w
