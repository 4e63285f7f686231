"""Batch engine (issue 13): a Monte Carlo on ARIS and a design sweep, on 1 and 2 workers.

* Monte Carlo: ``BENCH_MC_SAMPLES`` (default 1000) samples of the ARIS uncertainty section
  with the shipped h2 design, light gate (:mod:`aris_ctl.batch.metrics`).
* Sweep: ``BENCH_SWEEP_POINTS`` (default 200) random points (h2 synthesis + light gate) over
  the rattlespace, acceleration and current weight gains (log-uniform, factor 10 around the
  shipped values).

Each study runs on a fresh ``LocalCluster`` of 1 and of 2 workers (cluster start-up timed
apart). Measured per run: wall time of the study, the sum of the per-point times the workers
report, and the engine's overhead = 1 - (sum of point times) / (workers x wall): the share of
worker time not spent in points (scheduling, pickling, Parquet writes, idle tail). The serial
per-point time is measured in this process (no Dask). The Dask round trip of an empty task
is measured too (the per-task cost the chunking amortizes).

Run: ``.venv/bin/python -m bench.bench_batch`` (``BENCH_MC_SAMPLES=200 BENCH_SWEEP_POINTS=40``
for a shorter run; ``make bench`` runs 200 and 40 unless those are set).
"""

from __future__ import annotations

import os
import statistics
import tempfile
import time
from pathlib import Path

from aris_ctl.app import pipeline, studies
from aris_ctl.batch import engine
from aris_ctl.batch.montecarlo import montecarlo_study
from aris_ctl.batch.sweep import sweep_study
from aris_ctl.config import load_config
from aris_ctl.config.loader import read_yaml
from aris_ctl.core.io import load_controller

from .common import print_table, write_result

ROOT = Path(__file__).resolve().parents[1]
ARIS = ROOT / "configs" / "aris.yaml"
GRID = """\
methods: [h2]
grid:
  design.performance.rattlespace.weight.gain: {low: 1.0, high: 100.0, log: true}
  design.performance.acceleration.weight.gain: {low: 3.0e+3, high: 3.0e+5, log: true}
  design.performance.current.weight.gain: {low: 1.66e+4, high: 1.66e+5, log: true}
"""


def _noop(x):
    return x


def _roundtrip(client, n: int = 200) -> float:
    """Seconds per empty task submitted and gathered one batch at a time."""
    t0 = time.perf_counter()
    client.gather(client.map(_noop, range(n), pure=False))
    return (time.perf_counter() - t0) / n


def _serial_point(study, n: int) -> float:
    for i in range(2):  # warm-up (imports, caches)
        study.run_point(i)
    times = []
    for i in range(2, 2 + n):
        t0 = time.perf_counter()
        study.run_point(i)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def _run(kind: str, workers: int, work: Path, run_study) -> dict:
    t0 = time.perf_counter()
    client = engine.make_client(workers, None)
    start = time.perf_counter() - t0
    client.run(lambda: __import__("aris_ctl.batch.sweep"))  # imports outside the timing
    try:
        rt = _roundtrip(client)
        out = work / f"{kind}-{workers}"
        summary = run_study(out, client)
    finally:
        engine.close_client(client)
    run = summary["run"]
    overhead = 1 - run["point_seconds"] / (workers * run["wall_seconds"])
    return {"study": kind, "workers": workers, "points": run["points"],
            "chunks": run["chunks"], "chunk_size": run.get("chunk_size"),
            "cluster_start_s": start, "wall_s": run["wall_seconds"],
            "points_per_s": run["points"] / run["wall_seconds"],
            "point_s_mean": run["point_seconds"] / run["points"], "overhead": overhead,
            "empty_task_ms": 1e3 * rt, "summary": {k: summary.get(k) for k in (
                "yield", "yield_ci95", "yield_text", "errors", "passed")}}


def run(n_mc: int | None = None, n_sw: int | None = None) -> list[dict]:
    n_mc = n_mc or int(os.environ.get("BENCH_MC_SAMPLES", "1000"))
    n_sw = n_sw or int(os.environ.get("BENCH_SWEEP_POINTS", "200"))
    rows = []
    with tempfile.TemporaryDirectory(prefix="aris-bench-batch-") as tmp:
        work = Path(tmp)
        k = work / "aris_h2.npz"
        pipeline.synthesize_and_save("h2", ARIS, output=k)
        grid = work / "grid.yaml"
        grid.write_text(GRID)
        config = load_config(ARIS)
        mc = montecarlo_study(config, read_yaml(ARIS)[0], load_controller(k)[0], n_mc, seed=0)
        sw = sweep_study(ARIS, grid, n_random=n_sw, seed=0)
        serial = {"montecarlo": _serial_point(mc, 8), "sweep": _serial_point(sw, 4)}
        print(f"serial per point (median, this process): Monte Carlo {serial['montecarlo']:.3f}"
              f" s, sweep {serial['sweep']:.3f} s", flush=True)
        for workers in (1, 2):
            rows.append(_run("montecarlo", workers, work, lambda out, c: studies.montecarlo(
                ARIS, k, out, n_mc, seed=0, client=c, progress=False)))
            print(rows[-1], flush=True)
            rows.append(_run("sweep", workers, work, lambda out, c: studies.sweep(
                ARIS, grid, out, n_random=n_sw, seed=0, client=c, progress=False)))
            print(rows[-1], flush=True)
    for r in rows:
        r["serial_point_s"] = serial[r["study"]]
        one = next(x for x in rows if x["study"] == r["study"] and x["workers"] == 1)
        r["speedup_vs_1"] = one["wall_s"] / r["wall_s"]
    print_table(f"batch engine, ARIS (Monte Carlo {n_mc} samples, sweep {n_sw} points)", rows,
                ["study", "workers", "points", "chunks", "cluster_start_s", "wall_s",
                 "points_per_s", "point_s_mean", "serial_point_s", "overhead",
                 "empty_task_ms", "speedup_vs_1"])
    for r in rows:
        if r["study"] == "montecarlo":
            print(f"{r['workers']} worker(s): {r['summary']['yield_text']}")
    write_result("batch", rows, {"mc_samples": n_mc, "sweep_points": n_sw,
                                 "load_average": os.getloadavg()})
    return rows


if __name__ == "__main__":
    run()
