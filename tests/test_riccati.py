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


def _gain(a, b, c, d, dt, w) -> float:
    """The largest singular value of the frequency response at w rad/s (sampled: z = e^jw dt)."""
    s = np.exp(1j * w * dt) if dt else 1j * w
    return float(np.linalg.norm(c @ np.linalg.solve(s * np.eye(a.shape[0]) - a, b) + d, 2))


def test_linf_peak_is_the_norm_at_its_peak_and_the_only_ab13dd_call():
    """linf_peak: python-control's number (continuous and sampled, with and without D); the
    gain at the frequency it returns is that number, and a dense sweep finds nothing above
    it. It is the package's one AB13DD call (four call sites used three option sets)."""
    from pathlib import Path

    from aris_ctl.core.lti import linf_peak

    rng = np.random.default_rng(11)
    for n, dt in ((6, None), (20, None), (6, 0.01)):
        for with_d in (False, True):
            a = rng.standard_normal((n, n))
            if dt:
                a = sla.expm(0.3 * (a - (np.abs(np.linalg.eigvals(a).real).max() + 0.5)
                                    * np.eye(n)))
            else:
                a -= (np.abs(np.linalg.eigvals(a).real).max() + 0.2) * np.eye(n)
            b, c = rng.standard_normal((n, 2)), rng.standard_normal((3, n))
            d = rng.standard_normal((3, 2)) if with_d else np.zeros((3, 2))
            norm, w = linf_peak(a, b, c, d, dt=dt)
            sys_ = control.ss(a, b, c, d, dt) if dt else control.ss(a, b, c, d)
            assert norm == pytest.approx(control.norm(sys_, p="inf", tol=1e-10,
                                                      print_warning=False), rel=1e-9)
            assert _gain(a, b, c, d, dt, w) == pytest.approx(norm, rel=1e-8)
            top = np.pi / dt if dt else 1e3
            sweep = max(_gain(a, b, c, d, dt, x) for x in np.linspace(0.0, top, 4001))
            assert sweep <= norm * (1 + 1e-9)
    sources = Path(__file__).resolve().parents[1].joinpath("aris_ctl").rglob("*.py")
    callers = sorted(p.name for p in sources if "ab13dd(" in p.read_text())
    assert callers == ["lti.py"]


def test_hamiltonian_without_r_is_the_one_with_the_identity_to_the_bit():
    """R = None stands for R = I (the H2 Hamiltonians of the normal form): the same matrix
    as solving with I, bit for bit, with and without inputs."""
    rng = np.random.default_rng(5)
    for m in (3, 0):
        A, B = rng.standard_normal((6, 6)), rng.standard_normal((6, m))
        Q, S = rng.standard_normal((6, 6)), rng.standard_normal((6, m))
        H = riccati.hamiltonian(A, B, Q @ Q.T, None, S)
        assert np.array_equal(H, riccati.hamiltonian(A, B, Q @ Q.T, np.eye(m), S))
