"""H-infinity: our gamma iteration against python-control hinfsyn / mixsyn (gamma to 1e-4)."""

import warnings
from pathlib import Path

import control
import numpy as np
import pytest

from aris_ctl.core.errors import AssumptionError, Infeasible
from aris_ctl.core.lti import hinf_norm
from aris_ctl.design import weights as W
from aris_ctl.design.plant import PartitionedPlant
from aris_ctl.synthesis.hinf import hinfsyn
from aris_ctl.synthesis.mixsyn import mixsyn_design
from aris_ctl.synthesis.result import close_loop_abcd

COMPLEIB = Path(__file__).resolve().parent / "data" / "compleib"  # copy of ../shared


def reference(p: PartitionedPlant):
    """hinfsyn's gamma and its achieved closed-loop norm (its time is bench.bench_hinf's)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        K, _, gamma, _ = control.hinfsyn(control.ss(p.A, p.B, p.C, p.D), len(p.y), len(p.u))
    return float(gamma), hinf_norm(*close_loop_abcd(p, K))


def random_plant(seed, d11=False):
    rng = np.random.default_rng(seed)
    n, nw, nu, nz, ny = 6, 3, 2, 3, 2
    D12 = np.vstack([np.zeros((1, 2)), np.diag([1.0, 3.0])]) + 0.3 * rng.standard_normal((3, 2))
    D21 = np.hstack([np.zeros((2, 1)), np.diag([2.0, 0.5])]) + 0.3 * rng.standard_normal((2, 3))
    return PartitionedPlant(rng.standard_normal((n, n)), rng.standard_normal((n, nw)),
                            rng.standard_normal((n, nu)), rng.standard_normal((nz, n)),
                            rng.standard_normal((ny, n)),
                            0.2 * rng.standard_normal((nz, nw)) if d11 else np.zeros((3, 3)),
                            D12, D21, np.zeros((ny, nu)), [f"w.{i}" for i in range(nw)],
                            [f"u.{i}" for i in range(nu)], [f"z.{i}" for i in range(nz)],
                            [f"y.{i}" for i in range(ny)])


def compleib(name):
    path = COMPLEIB / f"{name}.json"
    if not path.exists():
        pytest.skip("COMPleib set not present")
    return PartitionedPlant.from_compleib_json(path)


def with_d22(p):
    return p.with_blocks(D22=0.3 * np.ones_like(p.D22))


# hinfsyn (SB10AD) is a usable reference only on well-scaled plants: on the catalog plants
# (small sensor-noise weights) and on EB1/EB4 it returns a gamma its own controller misses.
CASES = {"HE5": lambda: compleib("HE5"), "NN13_d11": lambda: compleib("NN13"),
         "HE5_d22": lambda: with_d22(compleib("HE5"))}


@pytest.mark.parametrize("case", list(CASES))
def test_gamma_matches_hinfsyn(case):
    p = CASES[case]()
    ours = hinfsyn(p)
    g_ref, _ = reference(p)
    assert abs(ours.gamma / g_ref - 1) < 1e-4
    assert ours.hinf_norm <= ours.gamma * (1 + 1e-4)
    assert ours.closed_loop_stable


def test_hinfsyn_reference_can_be_wrong_ours_is_checked_by_lmi():
    """EB1: SB10AD reports a gamma its controller does not achieve; ours is feasible."""
    p = compleib("EB1")
    ours = hinfsyn(p)
    g_ref, achieved_ref = reference(p)
    assert achieved_ref > g_ref * 1.2          # the reference's own closed loop misses it
    assert ours.hinf_norm <= ours.gamma * (1 + 1e-6) < achieved_ref


def test_suboptimal_gamma_and_infeasible():
    p = random_plant(1)
    opt = hinfsyn(p).gamma
    sub = hinfsyn(p, gamma=2 * opt)
    assert sub.gamma == pytest.approx(2 * opt) and sub.hinf_norm <= 2 * opt
    with pytest.raises(Infeasible) as err:
        hinfsyn(p, gamma=0.9 * opt)
    assert err.value.smallest_feasible_gamma == pytest.approx(opt, rel=1e-4)


def test_tolerance_option():
    p = random_plant(2)
    coarse, fine = hinfsyn(p, tol=1e-2), hinfsyn(p, tol=1e-6)
    assert fine.gamma <= coarse.gamma <= fine.gamma * 1.01
    assert fine.info["gamma_tests"] > coarse.info["gamma_tests"]


def test_rank_assumption_in_words():
    p = compleib("AC1")
    with pytest.raises(AssumptionError, match="D12 does not have full column rank"):
        hinfsyn(p)


def test_mixsyn_matches_python_control():
    G = control.tf([200], [10, 1]) * control.tf([1], [0.05, 1]) ** 2
    w1, w2 = W.shelf(1.0, 1e3, 0.5), W.constant(0.1)
    ours, _ = mixsyn_design(G, w1, w2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        _, _, info = control.mixsyn(control.ss(G), control.ss(w1), control.ss(w2))
    assert abs(ours.gamma / info[0] - 1) < 1e-4
    assert ours.method == "mixsyn" and ours.closed_loop_stable
