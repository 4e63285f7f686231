"""H2: our ``h2`` against python-control ``h2syn`` (slycot SB10HD), peers in the same run.

Plants: the MIM and ARIS design plants, seeded random plants of 6 ... 96 states and the
COMPleib set (``tests/data/compleib``, a copy of ``../shared/benchmarks/compleib``).

How it is measured:

* one BLAS thread (``run()`` re-runs this module in a subprocess with
  ``OPENBLAS_NUM_THREADS=OMP_NUM_THREADS=MKL_NUM_THREADS=1`` unless already so);
* ours = a complete ``synthesize(p, method="h2")`` call (with the verification an H2 design
  does: closed loop rebuilt, its stability, its H2 norm); theirs = ``control.h2syn``; the two
  calls alternate, one warm-up each, then the median of as many timed runs of each as
  :func:`~bench.common.repeats_for` gives the slower warm-up (``REPEAT``, more for a
  sub-40-ms call so that the runs span ~0.2 s, as in ``bench_hinf``; the count is the
  row's ``runs``);
* both controllers' closed-loop H2 norms are recomputed here, independently of aris_ctl: the
  closed loop by the plain LFT formula (:func:`bench.independent.closed_loop`), its
  eigenvalues by ``numpy.linalg.eigvals`` and the norm by
  ``scipy.linalg.solve_continuous_lyapunov`` on the balanced loop, from both Gramians
  (:func:`bench.independent.h2_pair`); ``gramian_gap`` is the larger relative gap of the two
  readings over the two loops;
* ``time ratio ours/h2syn`` is given only where both succeed with equal norms (relative
  difference <= ``EQUAL``); every other row is labelled (``peer failed``, ``peer unstable``,
  ``ours refused``, ``both refused``, ``norms not resolved`` where the difference is within
  twice the Gramian gap and so cannot rank the two, ``norms differ``; the errors under
  ``detail_*``) and has no ratio.
"""

from __future__ import annotations

import os
import statistics
import time
import warnings

import numpy as np

from .common import REPEAT, repeats_for
from .independent import h2_check

EQUAL = 1e-6             # relative difference of the two H2 norms counted as equal
RANDOM_ORDERS = (6, 12, 24, 48, 96)


def plants() -> list[tuple[str, object]]:
    from aris_ctl.design.plant import PartitionedPlant
    from aris_ctl.testing.catalog import random_plant

    from .bench_compleib import COMPLEIB
    from .common import design_plants

    out = list(design_plants().items())
    out += [(f"random n={n}", random_plant(n, seed=n)) for n in RANDOM_ORDERS]
    out += [(f"COMPleib {f.stem}", PartitionedPlant.from_compleib_json(f))
            for f in sorted(COMPLEIB.glob("*.json"))]
    return out


def timed_pair(ours, theirs, repeat: int | None = None) -> dict:
    """Alternate ours()/theirs(): one warm-up each, then ``repeat`` timed runs of each
    (default :func:`~bench.common.repeats_for` of the slower warm-up). A call that raises is
    recorded as its error (and not timed again)."""
    out, warm = {}, 0.0
    for tag, func in (("ours", ours), ("theirs", theirs)):
        t0 = time.perf_counter()
        try:
            out[tag] = func()
        except Exception as exc:  # noqa: BLE001 - a failure is a result
            out[tag] = exc
        else:
            warm = max(warm, time.perf_counter() - t0)
    repeat = repeats_for(warm) if repeat is None else repeat
    times = {"ours": [], "theirs": []}
    for _ in range(repeat):
        for tag, func in (("ours", ours), ("theirs", theirs)):
            if isinstance(out[tag], Exception):
                continue
            t0 = time.perf_counter()
            out[tag] = func()
            times[tag].append(time.perf_counter() - t0)
    pair = {tag: (statistics.median(t) if t else None, out[tag]) for tag, t in times.items()}
    return {**pair, "runs": repeat}


def _err(exc: Exception) -> str:
    return f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"[:90]


def row_for(name: str, p) -> dict:
    import control

    from aris_ctl.synthesis import synthesize

    P = control.ss(p.A, p.B, p.C, p.D)
    r = timed_pair(lambda: synthesize(p, method="h2"),
                   lambda: control.h2syn(P, len(p.y), len(p.u)))
    (t_ours, ours), (t_ref, ref) = r["ours"], r["theirs"]
    row = {"plant": name, "states": p.n, "ours_s": t_ours, "h2syn_s": t_ref, "runs": r["runs"]}
    gaps = []
    if not isinstance(ours, Exception):
        K = ours.controller
        row["h2_ours"], _, gap = h2_check(p, (K.A, K.B, K.C, K.D))
        gaps.append(gap)
    if not isinstance(ref, Exception):
        row["h2_h2syn"], row["h2syn_stable"], gap = h2_check(p, (ref.A, ref.B, ref.C, ref.D))
        gaps.append(gap)
    row["gramian_gap"] = max(gaps, default=None)
    if isinstance(ours, Exception):
        row["detail_ours"] = _err(ours)
    if isinstance(ref, Exception):
        row["detail_h2syn"] = _err(ref)
    if isinstance(ours, Exception) and isinstance(ref, Exception):
        row["status"] = "both refused"
    elif isinstance(ours, Exception):
        row["status"] = "ours refused"
    elif isinstance(ref, Exception):
        row["status"] = "peer failed"
    elif not row["h2syn_stable"]:
        row["status"] = "peer unstable"
    else:
        a, b = row["h2_ours"], row["h2_h2syn"]
        row["rel_diff"] = abs(a - b) / max(abs(a), abs(b)) if np.isfinite(a + b) else None
        if row["rel_diff"] is not None and row["rel_diff"] <= EQUAL:
            row["status"] = "equal norms"
            row["ratio_ours_over_h2syn"] = t_ours / t_ref
        elif row["rel_diff"] is not None and row["rel_diff"] <= 2 * row["gramian_gap"]:
            row["status"] = "norms not resolved (Gramian gap)"   # the readings cannot rank them
        else:
            row["status"] = "norms differ, " + ("ours lower" if a < b else "h2syn lower")
    return row


def _run_here() -> list[dict]:
    from .common import THREAD_VARS, print_table, write_result

    warnings.simplefilter("ignore")
    rows = [row_for(name, p) for name, p in plants()]
    equal = [r for r in rows if "ratio_ours_over_h2syn" in r]
    summary = {"blas_threads": {v: os.environ.get(v) for v in THREAD_VARS}, "repeat": REPEAT,
               "equal_norm_rows": len(equal),
               "max_ratio_ours_over_h2syn": max((r["ratio_ours_over_h2syn"] for r in equal),
                                                default=None)}
    print_table(f"h2 vs python-control h2syn (1 BLAS thread, medians of >= {REPEAT} "
                "alternating runs; closed-loop H2 norms recomputed here by Lyapunov; time "
                "ratio ours/h2syn only where both succeed with equal norms)", rows,
                ["plant", "states", "h2_ours", "h2_h2syn", "rel_diff", "gramian_gap", "ours_s",
                 "h2syn_s", "runs", "ratio_ours_over_h2syn", "status"])
    both = [r["plant"] for r in rows if r["status"] == "both refused"]
    print(f"both refused ({len(both)}; errors in bench/results/h2.json): {', '.join(both)}")
    for r in rows:
        if r["status"] != "both refused" and ("detail_ours" in r or "detail_h2syn" in r):
            print(f"  {r['plant']}: {r['status']}; ours: {r.get('detail_ours', 'ok')}; h2syn: "
                  f"{r.get('detail_h2syn', 'ok')}")
    print(f"equal-norm rows: {len(equal)}; max time ratio ours/h2syn over them: "
          f"{summary['max_ratio_ours_over_h2syn']}")
    write_result("h2", rows, summary)
    return rows


def run() -> list[dict]:
    """Run at one BLAS thread (in a subprocess unless this process already is)."""
    from .common import at_one_thread

    return at_one_thread("bench.bench_h2", "h2", _run_here)


if __name__ == "__main__":
    run()
