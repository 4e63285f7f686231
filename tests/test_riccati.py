"""The direct LAPACK calls of aris_ctl.synthesis.riccati and core.lti.hinf_norm against the
library calls they stand in for (bit for bit), and ric against the Riccati equation."""

from __future__ import annotations

import control
import numpy as np
import pytest
import scipy.linalg as sla

from aris_ctl.core.lti import hinf_norm
from aris_ctl.synthesis import riccati


def _hamiltonian(rng, n: int) -> np.ndarray:
    a = rng.standard_normal((n, n))
    b = rng.standard_normal((n, 2))
    return riccati.hamiltonian(a, b, np.eye(n), np.eye(2), np.zeros((n, 2)))


@pytest.mark.parametrize("n", [1, 2, 6, 24, 96])
def test_ordered_schur_and_balance_are_scipys_to_the_bit(n):
    rng = np.random.default_rng(n)
    for _ in range(3):
        h = _hamiltonian(rng, n)
        eps = 1e-11 * max(1.0, float(np.abs(h).sum(axis=0).max()))
        z, sdim = riccati._stable_schur(h, eps)
        _, z_ref, sdim_ref = sla.schur(h, output="real", sort=lambda re, im, e=eps: re < -e)
        assert sdim == sdim_ref and np.array_equal(z, z_ref)
        _, (scale, _) = sla.matrix_balance(np.abs(h), permute=False, separate=True)
        expected = np.clip(np.sqrt(scale[:n] / scale[n:]), 1e-150, 1e150)
        assert np.array_equal(riccati._symplectic_scaling(h), expected)


def test_ric_solves_the_riccati_equation_and_refuses_what_scipy_refuses():
    rng = np.random.default_rng(7)
    n = 8
    a, b = rng.standard_normal((n, n)), rng.standard_normal((n, 3))
    q, r = np.eye(n), np.eye(3)
    x = riccati.ric(riccati.hamiltonian(a, b, q, r, np.zeros((n, 3))))
    residual = a.T @ x + x @ a + q - x @ b @ np.linalg.solve(r, b.T) @ x
    assert np.abs(residual).max() <= 1e-9 * np.abs(x).max()
    assert np.allclose(x, sla.solve_continuous_are(a, b, q, r), rtol=1e-9, atol=1e-10)
    for bad in (np.nan, np.inf):   # refused before LAPACK sees them (by the scaling)
        h = np.eye(4)
        h[1, 2] = bad
        with pytest.raises(ValueError, match="infs or NaNs"):
            riccati.ric(h)
    with pytest.raises(riccati.SynthesisError, match="imaginary axis"):
        riccati.ric(np.array([[0.0, 1.0], [-1.0, 0.0]]))  # eigenvalues +-j


def test_hinf_norm_is_python_controls_number():
    rng = np.random.default_rng(3)
    for n in (1, 5, 30):
        for with_d in (False, True):
            a = rng.standard_normal((n, n))
            a -= (np.abs(np.linalg.eigvals(a).real).max() + 0.5) * np.eye(n)
            b, c = rng.standard_normal((n, 3)), rng.standard_normal((2, n))
            d = rng.standard_normal((2, 3)) if with_d else np.zeros((2, 3))
            reference = control.norm(control.ss(a, b, c, d), p="inf", tol=1e-10,
                                     print_warning=False)
            assert hinf_norm(a, b, c, d) == float(reference)
    # a pole on the imaginary axis: infinite, as python-control says
    a = np.diag([0.0, -1.0])
    assert hinf_norm(a, np.ones((2, 1)), np.ones((1, 2)), np.zeros((1, 1)), stable=True) == np.inf
