"""Optimal H2: closed-form single-DOF optimum, python-control h2syn, assumption messages."""

import control
import numpy as np
import pytest

from aris_ctl.core.errors import AssumptionError
from aris_ctl.core.lti import h2_norm
from aris_ctl.design.plant import PartitionedPlant
from aris_ctl.synthesis.h2 import h2syn
from aris_ctl.synthesis.result import close_loop_abcd
from aris_ctl.testing import catalog
from aris_ctl.testing.catalog import damped_mass


def closed_form_h2(c, m, q, r, v):
    """Scalar AREs: 2aX - b^2 X^2 / r + q = 0, 2aY - Y^2 / v + b^2 = 0; J = X b^2 + F^2 r Y."""
    a, b = -c / m, 1.0 / m
    X = r * (a + np.sqrt(a * a + b * b * q / r)) / b ** 2
    Y = v * (a + np.sqrt(a * a + b * b / v))
    F = b * X / r
    return np.sqrt(X * b * b + r * F * F * Y)


@pytest.mark.parametrize("c, m, q, r, v", [(0.5, 1, 1, 1, 1), (0.0, 2, 10, 0.1, 0.01),
                                           (-0.3, 1, 1, 4, 0.5)])
def test_closed_form_single_dof(c, m, q, r, v):
    res = h2syn(damped_mass(c, m, q, r, v))
    assert res.closed_loop_stable
    assert res.h2_norm == pytest.approx(closed_form_h2(c, m, q, r, v), rel=1e-9)


def test_d22_feedthrough_does_not_change_optimum():
    base = h2syn(damped_mass()).h2_norm
    shifted = h2syn(damped_mass(d22=0.7))
    assert shifted.h2_norm == pytest.approx(base, rel=1e-9)


@pytest.mark.parametrize("name", ["two_mass"])
def test_against_h2syn(name):
    p = catalog.generalized(name)
    assert not np.any(p.D22)
    ours = h2syn(p)
    K = control.h2syn(control.ss(p.A, p.B, p.C, p.D), len(p.y), len(p.u))
    ref = h2_norm(*close_loop_abcd(p, K))
    assert ours.h2_norm == pytest.approx(ref, rel=1e-6)


def test_unnormalized_d12_d21_against_h2syn():
    rng = np.random.default_rng(3)
    n = 5
    A = rng.standard_normal((n, n)) - 1.0 * np.eye(n)
    p = PartitionedPlant(A, rng.standard_normal((n, 3)), rng.standard_normal((n, 2)),
                         rng.standard_normal((3, n)), rng.standard_normal((2, n)),
                         np.zeros((3, 3)), [[0, 0], [3, 0.5], [0.2, 0.1]],
                         [[0, 2, 0.3], [0, 0.1, 0.05]], np.zeros((2, 2)),
                         ["w.1", "w.2", "w.3"], ["u.1", "u.2"], ["z.1", "z.2", "z.3"],
                         ["y.1", "y.2"])
    K = control.h2syn(control.ss(p.A, p.B, p.C, p.D), 2, 2)
    assert h2syn(p).h2_norm == pytest.approx(h2_norm(*close_loop_abcd(p, K)), rel=1e-6)


@pytest.mark.parametrize("change, words", [
    ({"D11": [[0.0, 0.0], [0.0, 0.1]]}, "D11 must be 0"),
    ({"D12": [[0.0], [0.0]]}, "D12 does not have full column rank"),
    ({"D21": [[0.0, 0.0]]}, "D21 does not have full row rank"),
    ({"B2": [[0.0]], "A": [[0.1]]}, "not stabilizable"),
    ({"C2": [[0.0]], "A": [[0.1]]}, "not detectable"),
    ({"A": [[0.0]], "C1": [[0.0], [0.0]]}, "imaginary axis"),
])
def test_assumption_messages(change, words):
    with pytest.raises(AssumptionError, match=words):
        h2syn(damped_mass().with_blocks(**{k: np.array(v) for k, v in change.items()}))


def _hinf_dense_grid(A, B, C, D, points=4000):
    """max sigma(G(jw)) on a dense log grid refined around its peak (a lower bound)."""
    ev = np.abs(np.linalg.eigvals(A))
    lo, hi = np.log10(max(ev.min(), 1e-6)) - 2, np.log10(ev.max()) + 2
    def peak(ws):
        s = [np.linalg.norm(C @ np.linalg.solve(1j * w * np.eye(len(A)) - A, B) + D, 2)
             for w in ws]
        return int(np.argmax(s)), max(s)
    ws = np.concatenate([[0.0], np.logspace(lo, hi, points)])
    for _ in range(3):  # zoom in on the peak
        i, best = peak(ws)
        ws = np.linspace(ws[max(i - 1, 0)], ws[min(i + 1, len(ws) - 1)], 400)
    return max(best, peak(ws)[1])


@pytest.mark.parametrize("name", list(catalog.MODELS))
@pytest.mark.parametrize("method", ["h2", "lqg"])
def test_lazy_hinf_norm_is_the_closed_loop_norm(name, method):
    """h2/lqg do not compute ||Tzw||_inf during the design; on first access it equals an
    independent computation: the loop closed by name (control.interconnect), in another state
    basis, by a dense frequency grid and by AB13DD; summary() carries it."""
    from aris_ctl.synthesis import synthesize

    p = catalog.generalized(name)
    res = synthesize(p, method=method)
    assert res._hinf_source is not None          # not computed by the design
    P = p.to_statespace()
    cl = control.interconnect([P, res.controller], inplist=[s.replace(".", ":") for s in p.w],
                              outlist=[s.replace(".", ":") for s in p.z])
    T = np.random.default_rng(0).standard_normal((cl.nstates, cl.nstates)) + 3 * np.eye(
        cl.nstates)
    Ti = np.linalg.inv(T)
    A, B, C, D = Ti @ cl.A @ T, Ti @ cl.B, cl.C @ T, cl.D
    grid = _hinf_dense_grid(A, B, C, D)
    ab13dd = control.norm(control.ss(A, B, C, D), p="inf", tol=1e-10, print_warning=False)
    value = res.hinf_norm
    assert res._hinf_source is None and res.hinf_norm == value   # computed once, cached
    assert value == pytest.approx(ab13dd, rel=1e-7)
    assert grid <= value * (1 + 1e-7) and grid == pytest.approx(value, rel=1e-4)
    assert res.summary()["hinf_norm"] == pytest.approx(value, rel=1e-12)


def test_hinf_method_computes_its_norm_eagerly():
    from aris_ctl.synthesis import synthesize

    res = synthesize(catalog.generalized("sdof"), method="hinf")
    assert res._hinf_source is None and res.hinf_norm <= res.gamma * (1 + 1e-4)


@pytest.mark.parametrize("allow_unstable", [False, True])
def test_unreachable_unstable_mode_is_still_refused_as_an_assumption(allow_unstable):
    """The PBH tests run only when the design fails or its loop is unstable: an unstable mode
    the inputs cannot reach (in a larger plant) is still refused as not stabilizable."""
    p = catalog.generalized("two_mass")
    n = p.n
    grow = lambda M, rows=0, cols=0: np.pad(M, ((0, rows), (0, cols)))  # noqa: E731
    A = grow(p.A, 1, 1)
    A[n, n] = 0.3
    A[0, n] = 1.0                  # feeds the plant (and is seen), driven by nothing
    q = p.with_blocks(A=A, B1=grow(p.B1, 1), B2=grow(p.B2, 1), C1=grow(p.C1, 0, 1),
                      C2=np.hstack([p.C2, np.ones((p.C2.shape[0], 1))]))
    with pytest.raises(AssumptionError, match="not stabilizable"):
        h2syn(q, allow_unstable=allow_unstable)


@pytest.mark.parametrize("size", [1e-11, 1e-3])
def test_an_uncancellable_d11_is_refused_at_any_size(size):
    """D11 outside the range of D12 (no feedthrough reaches it): every H2 norm is infinite.
    An absolute 1e-9 floor called a 1e-11 one cancellable; cancel_d11 then returned an
    infinite H2 norm without an error."""
    from aris_ctl.testing.catalog import random_plant

    p = random_plant(6, seed=6)
    U = np.linalg.svd(p.D12)[0]
    outside = U[:, -1:]                       # orthogonal to every column of D12
    assert np.abs(outside.T @ p.D12).max() < 1e-12
    d11 = size * outside @ np.ones((1, len(p.w)))
    bad = p.with_blocks(D11=d11)
    for cancel in (False, True):
        with pytest.raises(AssumptionError, match="no controller feedthrough can cancel it"):
            h2syn(bad, cancel_d11=cancel)
