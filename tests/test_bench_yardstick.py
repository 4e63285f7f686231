"""The benchmarks' independent yardstick (bench/independent.py) reads badly scaled loops right.

Unbalanced, its Lyapunov H2 reading of the MIM design plant's H2 loops was 1.2e-4 off, enough
to rank h2syn's controller (1e-4 worse) above ours; the reading now balances the loop and
comes from both Gramians.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from bench.independent import h2_pair


def test_h2_reading_is_invariant_under_a_wide_state_scaling():
    """The same system with its states scaled over 1e4 ... 1e8: both Gramian readings equal
    the well-scaled system's norm to 1e-11 (the plain Lyapunov reading was 5.6e-5 off at a
    1e6 spread)."""
    rng = np.random.default_rng(0)
    n = 12
    A = rng.standard_normal((n, n))
    A -= (np.abs(np.linalg.eigvals(A).real).max() + 0.1) * np.eye(n)
    B, C = rng.standard_normal((n, 2)), rng.standard_normal((3, n))
    P = sla.solve_continuous_lyapunov(A, -B @ B.T)
    ref = np.sqrt(np.trace(C @ P @ C.T))
    for spread in (1e4, 1e6, 1e8):
        t = np.logspace(0, np.log10(spread), n)
        rng.shuffle(t)
        scaled = (A / t[:, None] * t[None, :], B / t[:, None], C * t[None, :], np.zeros((3, 2)))
        for reading in h2_pair(*scaled):
            assert abs(reading - ref) <= 1e-11 * ref


def test_h2_reading_refuses_unstable_loops_and_feedthrough():
    A, B, C = -np.eye(2), np.ones((2, 1)), np.ones((1, 2))
    assert h2_pair(np.eye(2), B, C, np.zeros((1, 1))) == (np.inf, np.inf)
    assert h2_pair(A, B, C, np.ones((1, 1))) == (np.inf, np.inf)
    assert np.allclose(h2_pair(A, B, C, np.zeros((1, 1))), 2 / np.sqrt(2))   # |2/(s+1)|_2
