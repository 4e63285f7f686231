"""Vectorized frequency responses against python-control's own evaluation."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as la

from aris_ctl.core.fastfreq import EIG_CONDITION_LIMIT, freqresp
from aris_ctl.models import build_model

from .conftest import freqresp as ct_freqresp


def _compare(sys, w):
    ours = np.moveaxis(freqresp(sys.A, sys.B, sys.C, sys.D, 1j * w), 0, -1)
    ref = ct_freqresp(sys, w)
    return np.max(np.abs(ours - ref)) / np.max(np.abs(ref))


def test_modal_path_matches_python_control_on_aris(tmp_path):
    from aris_ctl import load_config

    from .conftest import ROOT

    sys = build_model(load_config(ROOT / "configs" / "aris.yaml"))
    assert _compare(sys, np.logspace(-3, 4, 300)) < 1e-9


def test_defective_matrix_uses_batched_solve_path():
    import control as ct

    a = np.array([[-1.0, 1.0, 0.0], [0.0, -1.0, 1.0], [0.0, 0.0, -1.0]])  # one Jordan block
    sys = ct.ss(a, [[0.0], [0.0], [1.0]], [[1.0, 0.0, 0.0]], [[0.5]])
    w = np.logspace(-2, 2, 50)
    assert _compare(sys, w) < 1e-12
    expected = 1.0 / (1j * w + 1.0) ** 3 + 0.5
    np.testing.assert_allclose(freqresp(a, sys.B, sys.C, sys.D, 1j * w)[:, 0, 0], expected,
                               rtol=1e-12)


@pytest.fixture(scope="module")
def aris_h2_loop():
    """The ARIS closed loop under the h2 design: badly scaled and strongly non-normal."""
    from aris_ctl import load_config
    from aris_ctl.analysis.closed_loop import close_loop
    from aris_ctl.design.generalized import design_from_config
    from aris_ctl.synthesis import synthesize

    from .conftest import ROOT

    config = load_config(ROOT / "configs" / "aris.yaml")
    model = build_model(config)
    loop = close_loop(model, synthesize(design_from_config(config, model), method="h2").controller)
    return tuple(np.asarray(m, float) for m in (loop.A, loop.B, loop.C, loop.D))


def _thirty_digit_response(a, b, c, s):
    """C (sI - A)^-1 B in 30-digit arithmetic (mpmath LU), rounded to double at the end."""
    import mpmath

    mpmath.mp.dps = 30
    m = mpmath.mpc(s) * mpmath.eye(a.shape[0]) - mpmath.matrix(a.tolist())
    cols = [mpmath.lu_solve(m, mpmath.matrix(b[:, j].tolist())) for j in range(b.shape[1])]
    rows = [mpmath.matrix([c[i].tolist()]) for i in range(c.shape[0])]
    return np.array([[complex((r * x)[0]) for x in cols] for r in rows])


def test_ill_conditioned_path_is_as_accurate_as_an_lu_solve(aris_h2_loop):
    """30-digit reference at 1 mHz, where the low-frequency response of this loop depends on
    its smallest entries: the refined Schur path is within 1e-11 of it (an LU solve per
    frequency on the balanced matrix: 2.4e-12; the unrefined Schur solve: ~1e-9)."""
    a, b, c, _ = aris_h2_loop
    assert np.linalg.cond(np.linalg.eig(a)[1]) > EIG_CONDITION_LIMIT  # the Schur path
    s = 2j * np.pi * 1e-3
    b, c = b[:, :6], c[:6]
    exact = _thirty_digit_response(a, b, c, s)
    scale = np.abs(exact).max()
    for rows, cols in ((slice(0, 6), slice(0, 3)), (slice(0, 2), slice(0, 6))):  # m < p, m > p
        d = np.zeros((c[rows].shape[0], b[:, cols].shape[1]))
        ours = freqresp(a, b[:, cols], c[rows], d, np.array([s]))[0]
        assert np.max(np.abs(ours - exact[rows, cols])) < 1e-11 * scale
    t, z = la.schur(a)  # without the refinement the Schur solve misses by orders of magnitude
    x = z @ np.linalg.solve(s * np.eye(a.shape[0]) - t, z.T @ b)
    assert np.max(np.abs(c @ x - exact)) > 1e-10 * scale


def test_schur_path_is_pointwise_across_chunks():
    """The Schur path works a chunk of frequencies at a time (512 here): each point's value
    is that of evaluating it alone, on both sides of a chunk boundary, both orientations."""
    a = np.diag(-np.ones(5)) + np.diag(np.ones(4), 1)  # one Jordan block: the Schur path
    b, c = np.arange(10.0).reshape(5, 2), np.arange(15.0).reshape(3, 5) - 7
    s = 1j * np.logspace(-3, 3, 1100)
    for bb, cc in ((b, c), (c.T, b.T)):   # 2 inputs < 3 outputs, then the transpose
        d = np.zeros((cc.shape[0], bb.shape[1]))
        grid = freqresp(a, bb, cc, d, s)
        for k in (0, 511, 512, 513, 1099):
            alone = freqresp(a, bb, cc, d, s[k:k + 1])[0]
            np.testing.assert_allclose(grid[k], alone, rtol=1e-13, atol=0)


def test_frequency_on_an_undamped_pole_is_large_but_finite():
    a = np.array([[0.0, 1.0], [-4.0, 0.0]])  # poles +-2j exactly
    b, c, d = np.array([[0.0], [1.0]]), np.array([[1.0, 0.0]]), np.zeros((1, 1))
    g = freqresp(a, b, c, d, np.array([2j, 1j]))
    assert np.all(np.isfinite(g)) and abs(g[0, 0, 0]) > 1e10
    assert g[1, 0, 0] == pytest.approx(1.0 / (4.0 - 1.0), rel=1e-12)
