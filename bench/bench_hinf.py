"""H-infinity: our ``hinf`` against its Schur floor, SLICOT SB10AD driven with a good gamma
bracket, and python-control ``hinfsyn`` (SB10AD started at gamma = 1e100).

How it is measured:

* one BLAS thread (``run()`` re-runs this module in a subprocess with one thread unless it
  already has it);
* ours = a complete ``synthesize(p, method="hinf")`` call (gamma search, central controller,
  its closed loop rebuilt and verified), median of :func:`~bench.common.repeats_for` warm
  runs (``REPEAT``, more for a sub-40-ms call so that the runs span ~0.2 s: at 5 runs the
  sub-ms medians of both sides moved up to 30 % between two runs of the bench);
* **floor** = ``FLOOR_TESTS`` gamma tests x the two ordered real Schur forms of the 2n x 2n
  X and Y Hamiltonians each (LAPACK dgees with the stable sort, called directly, timed here
  on this plant at 1.01 x our gamma): what any bisection to 1e-4 from a bracket of about one
  decade must spend. The floor's tests are timed in rounds alternating with ours
  (:func:`ours_and_floor`), hot (back to back, the ratio's base) and cold (right after a
  run of ours, ``floor_cold_s``: what each test of a real search sees);
* **SB10AD bracketed** = slycot ``sb10ad(job=1, gamma=10 x our gamma, gtol=1e-4)`` in a
  subprocess (median of 3 inside it, timeout ``TIMEOUT``): the same Fortran as ``hinfsyn``,
  started where a good driver would start it; **hinfsyn** = ``control.hinfsyn`` as users call
  it (one run, subprocess, timeout);
* every closed loop is rebuilt here by the plain LFT formula and its H-infinity norm
  computed by a Hamiltonian level-set iteration (Boyd-Balakrishnan / Bruinsma-Steinbuch),
  independent of aris_ctl and of AB13DD (:mod:`bench.independent`);
* a time ratio is printed only where the peer's loop is stable and both achieved norms agree
  within ``EQUAL`` ("equal γ"); every other row says why there is none ("peer failed: ...",
  "peer unstable", "peer timeout", "γ differ"). The two kinds are never in one column.
"""

from __future__ import annotations

import os
import statistics
import time
import warnings

import numpy as np

from .common import REPEAT, repeats_for
from .independent import closed_loop, hinf_check

FLOOR_TESTS = 20         # gamma tests of a bisection to 1e-4 from a one-decade bracket
HOT_BLOCK = 5            # floor tests per round of ours_and_floor: the first cold, 4 hot
EQUAL = 1e-3             # relative difference of achieved norms counted as "equal γ"
TIMEOUT = 40.0           # s, each peer subprocess
RANDOM_ORDERS = (6, 12, 24, 48, 96)


def plants() -> list[tuple[str, object]]:
    from aris_ctl.design.plant import PartitionedPlant
    from aris_ctl.testing.catalog import random_plant

    from .bench_compleib import COMPLEIB
    from .common import design_plants

    out = list(design_plants().items())
    out += [(f"random n={n}", random_plant(n, seed=n)) for n in RANDOM_ORDERS]
    out += [(f"COMPleib {k}", PartitionedPlant.from_compleib_json(COMPLEIB / f"{k}.json"))
            for k in ("AC4", "AC8", "HE5", "NN13", "NN14")
            if (COMPLEIB / f"{k}.json").exists()]
    return out


def achieved(p, K) -> float:
    return hinf_check(*closed_loop(p, K))


def floor_test(p, gamma: float):
    """One gamma test's two ordered Schur forms of ``p`` (normal form) at ``gamma``, as a
    callable: the unit of the floor (``FLOOR_TESTS`` of them)."""
    import scipy.linalg as sla

    from aris_ctl.synthesis.hinf import _gamma_problem
    from aris_ctl.synthesis.riccati import hamiltonian

    _, t = _gamma_problem(p)
    q, g = t.p, gamma
    RX, RY = t.RX0.copy(), t.RY0.copy()
    RX[: t.nw, : t.nw] -= g * g * np.eye(t.nw)
    RY[: t.nz, : t.nz] -= g * g * np.eye(t.nz)
    Hs = (hamiltonian(q.A, t.B, t.Q, RX, t.S), hamiltonian(q.A.T, t.C.T, t.Qd, RY, t.Sd))
    # LAPACK's dgees itself (workspace queried once, outside the timing): the compute of an
    # ordered Schur form, without scipy.linalg.schur's wrapper (~60 us of a 12 x 12 call)
    gees = sla.get_lapack_funcs("gees", (Hs[0],))
    lwork = [int(gees(lambda re, im: None, H, lwork=-1)[-2][0].real) for H in Hs]

    def one_test() -> None:
        for H, work in zip(Hs, lwork, strict=True):
            gees(lambda re, im: re < 0.0, H, lwork=work, sort_t=1)

    return one_test


def ours_and_floor(ours, test, runs: int) -> tuple[float, object, float, float]:
    """(ours median, its last result, hot floor test, cold floor test), sampled alternately.

    Each round times one ``ours()`` and then ``HOT_BLOCK`` floor tests back to back: the
    first of them runs on the caches ``ours`` left (cold: what each test of a real search
    sees), the others on their own (hot: the floor's definition, the least any bisection can
    spend per test). Alternating puts a slow minute of the machine on both sides of the
    ratio: measured one after the other, the small COMPleib plants' ratios differed by up to
    1.7 x between two runs of the same code.
    """
    t_ours, hot, cold, result = [], [], [], None
    for _ in range(runs):
        t0 = time.perf_counter()
        result = ours()
        t_ours.append(time.perf_counter() - t0)
        block = []
        for _ in range(HOT_BLOCK):
            t0 = time.perf_counter()
            test()
            block.append(time.perf_counter() - t0)
        cold.append(block[0])
        hot.append(statistics.median(block[1:]))
    return (statistics.median(t_ours), result, statistics.median(hot),
            statistics.median(cold))



def _peer_status(ref: dict, theirs: float | None, ours: float) -> tuple[str, bool]:
    """(label, ratio allowed) of one peer result against our achieved norm."""
    if ref["status"] == "timeout":
        return f"peer timeout (> {TIMEOUT:.0f} s)", False
    if ref["status"] != "ok":
        return "peer failed: " + ref["status"].removeprefix("failed: ")[:60], False
    if theirs is None or not np.isfinite(theirs):
        return "peer unstable", False
    if abs(theirs - ours) <= EQUAL * max(theirs, ours):
        return "equal γ", True
    return f"γ differ ({'ours' if ours < theirs else 'peer'} lower)", False


def _peer_columns(tag: str, p, ref: dict, ours_norm: float, t_ours: float) -> dict:
    theirs = achieved(p, ref["K"]) if ref.get("K") is not None else None
    label, ratio = _peer_status(ref, theirs, ours_norm)
    out = {f"{tag}_achieved": theirs, f"{tag}_s": ref.get("seconds"), f"{tag}_status": label}
    if ratio:
        out[f"ratio_{tag}_over_ours"] = ref["seconds"] / t_ours
    return out


def row_for(name: str, p, tmp: str, index: int) -> dict:
    from aris_ctl.synthesis import synthesize

    from .common import worker

    t0 = time.perf_counter()
    gamma = synthesize(p, method="hinf").gamma   # a first run: caches, and the test level
    runs = repeats_for(time.perf_counter() - t0)
    t_ours, res, t_hot, t_cold = ours_and_floor(lambda: synthesize(p, method="hinf"),
                                                floor_test(p, 1.01 * gamma), runs)
    K = res.controller
    ours_norm = achieved(p, (K.A, K.B, K.C, K.D))
    floor = FLOOR_TESTS * t_hot
    row = {"plant": name, "states": p.n, "gamma_ours": res.gamma, "achieved_ours": ours_norm,
           "gamma_tests": res.info.get("gamma_tests"), "floor_s": floor,
           "floor_cold_s": FLOOR_TESTS * t_cold, "ours_s": t_ours,
           "ours_over_floor": t_ours / floor}
    bracket = worker("ct_sb10ad", p, TIMEOUT, tmp, f"p{index}",
                     options={"gamma": 10.0 * res.gamma, "repeat": 3})
    row.update(_peer_columns("sb10ad", p, bracket, ours_norm, t_ours))
    plain = worker("ct_hinfsyn", p, TIMEOUT, tmp, f"p{index}")
    row.update(_peer_columns("hinfsyn", p, plain, ours_norm, t_ours))
    return row


def _run_here() -> list[dict]:
    import tempfile

    from .common import THREAD_VARS, print_table, write_result

    warnings.simplefilter("ignore")
    with tempfile.TemporaryDirectory() as tmp:
        rows = [row_for(name, p, tmp, i) for i, (name, p) in enumerate(plants())]
    print_table(f"hinf: ours vs its Schur floor ({FLOOR_TESTS} tests x 2 ordered Schur forms), "
                "SB10AD bracketed at 10x our gamma, hinfsyn (1 BLAS thread; achieved norms "
                "recomputed here; ratios peer/ours only at equal γ)", rows,
                ["plant", "states", "achieved_ours", "gamma_tests", "floor_s",
                 "floor_cold_s", "ours_s", "ours_over_floor", "sb10ad_achieved", "sb10ad_s",
                 "ratio_sb10ad_over_ours", "sb10ad_status", "hinfsyn_s",
                 "ratio_hinfsyn_over_ours", "hinfsyn_status"])
    summary = {"blas_threads": {v: os.environ.get(v) for v in THREAD_VARS}, "repeat": REPEAT,
               "floor_tests": FLOOR_TESTS, "equal": EQUAL, "timeout_s": TIMEOUT,
               "max_ours_over_floor": max(r["ours_over_floor"] for r in rows)}
    print(f"max ours/floor: {summary['max_ours_over_floor']:.2f}")
    write_result("hinf", rows, summary)
    return rows


def run() -> list[dict]:
    """Run at one BLAS thread (in a subprocess unless this process already is)."""
    from .common import at_one_thread

    return at_one_thread("bench.bench_hinf", "hinf", _run_here)


if __name__ == "__main__":
    run()
