"""Fixes found by the benchmarks (bench/): each test pins one fixed failure.

1. h2 refused every plant with D11 != 0 saying "the H2 norm is infinite", wrong when a
   controller feedthrough cancels D11 (the H2 optimum is then finite). D11 = 0 stays the
   default assumption (issue 4), but the message now says whether D11 could be cancelled
   (COMPleib AC4 and NN13: it cannot), and ``h2syn(plant, cancel_d11=True)`` folds the only
   cancelling feedthrough into the design and solves such plants.
"""

import warnings
from pathlib import Path

import control
import numpy as np
import pytest

from aris_ctl.core.errors import AssumptionError
from aris_ctl.core.lti import h2_norm
from aris_ctl.design.plant import PartitionedPlant
from aris_ctl.synthesis import synthesize
from aris_ctl.synthesis.result import close_loop_abcd

COMPLEIB = Path(__file__).resolve().parent / "data" / "compleib"  # copy of ../shared


def _plant(seed, n=5, nw=2, nz=2, nu=2, ny=2, d11_block=None):
    """z = [C1a x; u + M n], w = [d; n], y = C2 x + n: D12 = [0; I], D21 = [0, I]."""
    rng = np.random.default_rng(seed)
    W, Z = nw + ny, nz + nu
    D11 = np.zeros((Z, W))
    if d11_block is not None:
        D11[nz:, nw:] = d11_block
    return PartitionedPlant(
        rng.standard_normal((n, n)) / np.sqrt(n) - 0.3 * np.eye(n),
        np.hstack([rng.standard_normal((n, nw)), np.zeros((n, ny))]),
        rng.standard_normal((n, nu)),
        np.vstack([rng.standard_normal((nz, n)), np.zeros((nu, n))]),
        rng.standard_normal((ny, n)), D11,
        np.vstack([np.zeros((nz, nu)), np.eye(nu)]), np.hstack([np.zeros((ny, nw)), np.eye(ny)]),
        np.zeros((ny, nu)), [f"w.{i}" for i in range(W)], [f"u.{i}" for i in range(nu)],
        [f"z.{i}" for i in range(Z)], [f"y.{i}" for i in range(ny)])


def test_h2_cancels_a_removable_d11():
    M = np.array([[0.7, -0.2], [0.1, 1.5]])
    p = _plant(3, d11_block=M)
    with pytest.raises(AssumptionError, match="D11 must be 0.*controller feedthrough can "
                                               "cancel it"):
        synthesize(p, method="h2")
    res = synthesize(p, method="h2", cancel_d11=True)
    K = res.controller
    Acl, Bcl, Ccl, Dcl = close_loop_abcd(p, (K.A, K.B, K.C, K.D))
    assert np.abs(Dcl).max() < 1e-10 and res.closed_loop_stable
    # reference: the same problem with the static loop u = -M y + v closed by hand
    # (D22 = 0, D12/D21 already orthonormal), solved by python-control h2syn
    Dk0 = -M                                # D11 + D12 Dk0 D21 = 0
    folded = p.with_blocks(A=p.A + p.B2 @ Dk0 @ p.C2, B1=p.B1 + p.B2 @ Dk0 @ p.D21,
                           C1=p.C1 + p.D12 @ Dk0 @ p.C2, D11=np.zeros_like(p.D11))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        Kr = control.h2syn(control.ss(folded.A, folded.B, folded.C, folded.D), 2, 2)
    ref = h2_norm(*close_loop_abcd(folded, (Kr.A, Kr.B, Kr.C, Kr.D)))
    assert np.isfinite(res.h2_norm)
    assert res.h2_norm == pytest.approx(ref, rel=1e-6)
    # the feedthrough is forced: the closed-loop norm of the original plant is that optimum
    assert h2_norm(Acl, Bcl, Ccl, Dcl) == pytest.approx(ref, rel=1e-6)


@pytest.mark.parametrize("name", ["AC4", "NN13"])
def test_h2_says_when_d11_cannot_be_cancelled(name):
    p = PartitionedPlant.from_compleib_json(COMPLEIB / f"{name}.json")
    for options in ({}, {"cancel_d11": True}):
        with pytest.raises(AssumptionError, match="D11 must be 0.*no controller feedthrough "
                                                   "can cancel it"):
            synthesize(p, method="h2", **options)


def test_machine_speed_reads_both_pieces_of_work():
    # make bench records it at its start and end: runs on a slower machine are told apart
    # from slower code (the demo's 7.1 s and 11.9 s of two runs with the same code).
    from bench.common import machine_speed, speed_text

    speed = machine_speed()
    assert set(speed) == {"python_loop_s", "numpy_small_solves_s", "eigvals_200_s"}
    assert all(0 < v < 60 for v in speed.values())
    assert speed_text(speed).startswith("Python loop of 10^6 additions ")


def test_hinf_floor_is_sampled_hot_and_cold_between_runs_of_ours(monkeypatch):
    # A fake clock: ours takes 10, a floor test 3 right after ours (cold caches) and 1 after
    # another test (hot). The floor's base is the hot time; the cold one is reported beside.
    import bench.bench_hinf as bh

    clock = {"t": 0.0, "cold": False}
    monkeypatch.setattr(bh.time, "perf_counter", lambda: clock["t"])

    def ours():
        clock["t"] += 10.0
        clock["cold"] = True
        return "K"

    def test():
        clock["t"] += 3.0 if clock["cold"] else 1.0
        clock["cold"] = False

    t_ours, result, hot, cold = bh.ours_and_floor(ours, test, runs=4)
    assert (t_ours, result, hot, cold) == (10.0, "K", 1.0, 3.0)
