"""aris_ctl.core.lapack against the scipy.linalg calls it stands in for, bit for bit, its
solve / singular values / symmetric eigensolver against numpy's and their defining identities,
and the H2 norm and poles of core.lti (built on it) against the same formula on scipy's calls."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

from aris_ctl.core.lapack import (
    balance_scaling,
    real_schur,
    singular_values,
    solve,
    svd,
    symmetric_eig,
)
from aris_ctl.core.lti import h2_and_poles


def _matrices(n: int, rng) -> list[np.ndarray]:
    """A plain random matrix, a badly scaled one (entries over 1e-8..1e8) and a stable one
    with a lightly damped pair (the shapes of closed loops)."""
    plain = rng.standard_normal((n, n))
    scale = 10.0 ** rng.uniform(-4, 4, n)
    skewed = plain * scale[:, None] / scale[None, :]
    stable = plain - (np.abs(np.linalg.eigvals(plain).real).max() + 0.1) * np.eye(n)
    if n >= 2:
        stable[:2, :2] = [[-1e-3, 50.0], [-50.0, -1e-3]]
    return [plain, skewed, stable]


@pytest.mark.parametrize("n", [1, 2, 5, 24, 97])
def test_schur_and_balance_are_scipys_to_the_bit(n):
    rng = np.random.default_rng(n)
    for a in _matrices(n, rng):
        t, z, sdim = real_schur(a)
        t_ref, z_ref = sla.schur(a, output="real")
        assert sdim == 0 and np.array_equal(t, t_ref) and np.array_equal(z, z_ref)
        t, z, sdim = real_schur(a, lambda re, im: re < -1e-9)
        t_ref, z_ref, sdim_ref = sla.schur(a, output="real", sort=lambda re, im: re < -1e-9)
        assert sdim == sdim_ref and np.array_equal(t, t_ref) and np.array_equal(z, z_ref)
        _, (scale, _) = sla.matrix_balance(a, permute=False, separate=True)
        assert np.array_equal(balance_scaling(a), scale)


def test_the_schur_form_is_one():
    # not only scipy's numbers: a = Z T Z', Z orthogonal, T quasi-triangular
    rng = np.random.default_rng(5)
    a = rng.standard_normal((9, 9))
    t, z, _ = real_schur(a)
    assert np.allclose(z @ t @ z.T, a, atol=1e-12) and np.allclose(z.T @ z, np.eye(9))
    assert np.allclose(np.tril(t, -2), 0.0)


def test_empty_and_non_finite():
    t, z, sdim = real_schur(np.zeros((0, 0)))
    assert t.shape == z.shape == (0, 0) and sdim == 0
    assert balance_scaling(np.zeros((0, 0))).shape == (0,)
    for f in (real_schur, balance_scaling):
        with pytest.raises(ValueError, match="infs or NaNs"):
            f(np.array([[1.0, np.inf], [0.0, 1.0]]))


def _h2_and_poles_on_scipy(A, B, C):
    """core.lti.h2_and_poles's formula on scipy.linalg.matrix_balance and schur."""
    _, (s, _) = sla.matrix_balance(A, permute=False, separate=True)
    T, U = sla.schur(A * (1.0 / s)[:, None] * s[None, :], output="real")
    Bu = U.T @ (B / s[:, None])
    Y, scale, _ = sla.lapack.dtrsyl(T, T, -Bu @ Bu.T, tranb="T")
    Cu = (C * s[None, :]) @ U
    return float(np.sqrt(max(np.trace(Cu @ (Y * scale) @ Cu.T), 0.0))), T


@pytest.mark.parametrize("n", [3, 24, 60])
def test_h2_norm_and_poles_unchanged(n):
    rng = np.random.default_rng(100 + n)
    a = _matrices(n, rng)[2]
    b, c = rng.standard_normal((n, 2)), rng.standard_normal((3, n))
    h2, ev = h2_and_poles(a, b, c, np.zeros((3, 2)))
    h2_ref, t_ref = _h2_and_poles_on_scipy(a, b, c)
    assert h2 == h2_ref
    assert np.allclose(np.sort_complex(ev), np.sort_complex(np.linalg.eigvals(a)), rtol=1e-9)
    assert np.allclose(np.sort(ev.real), np.sort(np.diag(t_ref)))


@pytest.mark.parametrize("n", [1, 2, 6, 24, 97])
def test_solve_svd_and_symmetric_eig_are_numpys_to_roundoff(n):
    rng = np.random.default_rng(200 + n)
    for a in _matrices(n, rng):
        b = rng.standard_normal((n, 3))
        x = solve(a, b)
        assert np.allclose(a @ x, b, rtol=0, atol=1e-9 * np.abs(a).max() * np.abs(x).max())
        assert np.allclose(x, np.linalg.solve(a, b), rtol=1e-8, atol=1e-12 * np.abs(x).max())
        wide = np.hstack([a, b])
        for m in (a, wide, wide.T):
            s = singular_values(m)
            ref = np.linalg.svd(m, compute_uv=False)
            assert s.shape == ref.shape and np.allclose(s, ref, rtol=1e-12, atol=1e-14 * ref[0])
            u, sv, vt = svd(m)
            k = min(m.shape)
            assert u.shape == (m.shape[0], k) and vt.shape == (k, m.shape[1])
            assert np.allclose(sv, ref, rtol=1e-12, atol=1e-14 * ref[0])
            assert np.allclose((u * sv) @ vt, m, atol=1e-12 * ref[0])
            assert np.allclose(u.T @ u, np.eye(k), atol=1e-12)
            assert np.allclose(vt @ vt.T, np.eye(k), atol=1e-12)
        sym = a + a.T
        w, v = symmetric_eig(sym, vectors=True)
        assert np.allclose(w, np.linalg.eigvalsh(sym), rtol=1e-12, atol=1e-13 * np.abs(w).max())
        assert np.allclose(symmetric_eig(sym), w, rtol=0, atol=1e-12 * np.abs(w).max())
        assert np.all(np.diff(w) >= 0)
        assert np.allclose(v @ np.diag(w) @ v.T, sym, atol=1e-12 * np.abs(w).max())
        assert np.allclose(v.T @ v, np.eye(n), atol=1e-12)


def test_solve_svd_and_eig_edge_cases():
    with pytest.raises(np.linalg.LinAlgError, match="Singular"):
        solve(np.array([[1.0, 2.0], [2.0, 4.0]]), np.ones((2, 1)))
    a = np.array([[4.0, 1.0], [2.0, 3.0]])
    before = a.copy()
    solve(a, np.ones((2, 2)))
    singular_values(a)
    symmetric_eig(a + a.T, vectors=True)
    assert np.array_equal(a, before)   # inputs are never overwritten
    # only the lower triangle is read, as numpy.linalg.eigh reads it
    assert np.allclose(symmetric_eig(np.array([[1.0, 99.0], [0.0, 1.0]])), [1.0, 1.0])
    assert solve(np.zeros((0, 0)), np.zeros((0, 2))).shape == (0, 2)
    assert singular_values(np.zeros((0, 3))).shape == (0,)
    assert [m.shape for m in svd(np.zeros((3, 0)))] == [(3, 0), (0,), (0, 0)]
    w, v = symmetric_eig(np.zeros((0, 0)), vectors=True)
    assert w.shape == (0,) and v.shape == (0, 0)


@pytest.mark.parametrize("n", [1, 2, 7, 30])
def test_schur_block_eigenvalues_are_the_eigenvalues(n):
    """The eigenvalues read from a real Schur form's 1 x 1 and 2 x 2 blocks (conjugate pairs
    in adjacent rows, the + one first) are numpy's, on matrices with real and complex ones."""
    from aris_ctl.core.lti import _quasi_triangular_eigenvalues

    rng = np.random.default_rng(300 + n)
    for a in (rng.standard_normal((n, n)), np.kron(np.eye(n), [[0.0, 1.0], [-1.0, 0.0]])):
        t = real_schur(a)[0]
        ev = _quasi_triangular_eigenvalues(t)
        ref = np.linalg.eigvals(a)
        assert np.allclose(np.sort_complex(ev), np.sort_complex(ref), atol=1e-9)
        pairs = np.flatnonzero(np.diag(t, -1))
        assert np.all(ev[pairs].imag > 0) and np.all(ev[pairs + 1] == ev[pairs].conj())
        rest = np.setdiff1d(np.arange(len(ev)), np.concatenate([pairs, pairs + 1]))
        assert np.all(ev[rest].imag == 0)
