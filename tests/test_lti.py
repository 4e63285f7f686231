"""core.lti.lower_lft against the LFT formula evaluated pointwise in frequency."""

from __future__ import annotations

import numpy as np
import pytest

from aris_ctl.core.lti import lower_lft


def _tf(A, B, C, D, s):
    return C @ np.linalg.solve(s * np.eye(A.shape[0]) - A, B) + D if A.size else D + 0j


@pytest.mark.parametrize("d22", [False, True])
@pytest.mark.parametrize("nk", [0, 4])
def test_lower_lft_is_the_lft_of_the_transfer_matrices(d22, nk):
    """F_l(P, K) = P11 + P12 K (I - P22 K)^-1 P21 at several s, with u = K y and y the
    measured loop signals, for D22 = 0 and != 0 and static and dynamic K."""
    rng = np.random.default_rng(10 * nk + d22)
    n, nw, nu, nz, ny = 5, 3, 2, 4, 2
    A, B1 = rng.standard_normal((n, n)), rng.standard_normal((n, nw))
    B2 = rng.standard_normal((n, nu))
    C1, C2 = rng.standard_normal((nz, n)), rng.standard_normal((ny, n))
    D11, D12 = rng.standard_normal((nz, nw)), rng.standard_normal((nz, nu))
    D21 = rng.standard_normal((ny, nw))
    D22 = 0.3 * rng.standard_normal((ny, nu)) if d22 else np.zeros((ny, nu))
    K = (rng.standard_normal((nk, nk)), rng.standard_normal((nk, ny)),
         rng.standard_normal((nu, nk)), 0.5 * rng.standard_normal((nu, ny)))
    loop = lower_lft(A, B1, B2, C1, C2, D11, D12, D21, D22, K)
    B = np.hstack([B1, B2])
    for s in (0.3j, 1.0 + 2.0j, 7.0j):
        P = _tf(A, B, np.vstack([C1, C2]), np.block([[D11, D12], [D21, D22]]), s)
        P11, P12, P21, P22 = P[:nz, :nw], P[:nz, nw:], P[nz:, :nw], P[nz:, nw:]
        Ks = _tf(*K, s)
        u_of_w = Ks @ np.linalg.solve(np.eye(ny) - P22 @ Ks, P21)   # u = K y, y = P21 w + P22 u
        y_of_w = P21 + P22 @ u_of_w
        assert np.allclose(_tf(loop.A, loop.B, loop.C, loop.D, s), P11 + P12 @ u_of_w,
                           rtol=1e-9, atol=1e-10)
        assert np.allclose(_tf(loop.A, loop.B, loop.Cu, loop.Du, s), u_of_w, atol=1e-10)
        assert np.allclose(_tf(loop.A, loop.B, loop.Cy, loop.Dy, s), y_of_w, atol=1e-10)
    assert loop.Dy is not D21   # the loop's matrices are its own, never the plant's
