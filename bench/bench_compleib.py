"""COMPleib: h2, hinf and mixed THROUGH THE CLI, and python-control hinfsyn/h2syn, on every
``../shared/benchmarks/compleib/*.json``.

Each problem is converted to a plant .npz; ``aris-ctl synthesize METHOD --plant P.npz -o K.npz
--json`` runs in a subprocess with a timeout (mixed with gamma = 1.2 x the hinf optimum found,
or its own default when hinf failed). A failure is classified from the CLI's one-line error:
assumption violated, infeasible, numerically failed, timeout. hinfsyn/h2syn run in a
subprocess too (bench._worker). Every closed-loop norm in the table, ours and theirs, is
recomputed here by :mod:`bench.independent` (ours from the controller file each CLI call
wrote; hinfsyn's reported gamma is not trusted, nor AB13DD on its loops). Two problems run
at a time; a total budget caps the run.
"""

from __future__ import annotations

import json
import sys
import tempfile
import time
import warnings
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import control
import numpy as np

from aris_ctl.design.plant import PartitionedPlant

from .common import print_table, run_bounded, worker, write_result
from .independent import norms as independent_norms

ROOT = Path(__file__).resolve().parents[1]
# The COMPleib subset is vendored under tests/data (a copy of ../shared/benchmarks/compleib),
# so the benchmark runs from a clean clone.
COMPLEIB = ROOT / "tests" / "data" / "compleib"
TIMEOUT_CLI = 20.0        # s per aris-ctl h2/hinf call
TIMEOUT_MIXED = 20.0      # s per aris-ctl mixed call
TIMEOUT_CT = 15.0         # s per hinfsyn call (it hangs on many singular problems; its solved
                          # cases take <= 9 s); h2syn never hangs and runs in-process
BUDGET = 420.0            # s for the whole COMPleib run; later problems are marked skipped
PARALLEL = 2

ASSUMPTION_WORDS = ("full column rank", "full row rank", "must be 0", "not stabilizable",
                    "not detectable", "loses rank", "imaginary axis", "cannot be cancelled",
                    "can cancel it")
RICCATI_RANK_WORDS = ("full column rank", "full row rank")


def classify(message: str) -> str:
    m = message.lower()
    if any(w in m for w in ASSUMPTION_WORDS):
        return "assumption violated"
    if "infeasible" in m:
        return "infeasible"
    if "unstable" in m:
        return "unstable closed loop"
    return "numerically failed"


def aris_ctl() -> str:
    exe = Path(sys.executable).with_name("aris-ctl")
    return str(exe) if exe.exists() else "aris-ctl"


def cli(method: str, plant_path: Path, timeout: float, gamma: float | None = None) -> dict:
    out = plant_path.with_suffix(f".{method}.K.npz")
    cmd = [aris_ctl(), "synthesize", method, "--plant", str(plant_path), "-o", str(out),
           "--json"]
    if gamma is not None:
        cmd += ["--gamma", repr(float(gamma))]
    r = run_bounded(cmd, timeout, cwd=ROOT)
    res = {"wall_s": r["wall"], "gamma": None, "h2": None, "hinf": None, "solve_s": None}
    if r["timeout"]:
        return {**res, "status": "timeout", "reason": "timeout", "error": f"> {timeout:.0f} s"}
    if r["rc"] == 0:
        try:
            js = json.loads(r["stdout"])
        except json.JSONDecodeError:
            return {**res, "status": "failed", "reason": "numerically failed",
                    "error": "unparsable JSON output"}
        def num(v):  # the CLI's JSON writes inf as 1e308
            return float("inf") if v is not None and abs(v) >= 1e300 else v

        return {**res, "status": "solved", "reason": None, "error": None,
                "gamma": js.get("gamma"), "h2_reported": num(js.get("h2_norm")),
                "hinf_reported": num(js.get("hinf_norm")),
                "solve_s": js.get("solve_seconds"), "stable": js.get("closed_loop_stable"),
                "K_file": str(out)}
    lines = [ln for ln in r["stderr"].strip().splitlines() if ln.strip()]
    msg = lines[-1].strip() if lines else f"exit {r['rc']}"
    if len(lines) > 1:
        msg += f" [stderr had {len(lines)} lines]"
    return {**res, "status": "failed", "reason": classify(msg), "error": msg,
            "exit_code": r["rc"]}


def _finite(v) -> bool:
    return v is not None and bool(np.isfinite(v)) and v < 1e300


def reference(method: str, plant, tmp: Path, tag: str) -> dict:
    """python-control: hinfsyn in a subprocess (timeout), h2syn in-process; norms recomputed.
    Solved means: a controller with a stable closed loop and a finite achieved norm."""
    if method == "ct_hinfsyn":
        r = worker(method, plant, TIMEOUT_CT, tmp, tag)
    else:
        r = {"status": "ok", "gamma": None}
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                t0 = time.perf_counter()
                K = control.h2syn(control.ss(plant.A, plant.B, plant.C, plant.D),
                                  len(plant.y), len(plant.u))
                r["seconds"] = time.perf_counter() - t0
            r["K"] = (K.A, K.B, K.C, K.D)
        except Exception as exc:  # noqa: BLE001
            r = {"status": f"failed: {type(exc).__name__}: {exc}"[:160], "K": None}
    norms = independent_norms(plant, r["K"])
    key = "hinf_norm" if method == "ct_hinfsyn" else "h2_norm"
    if r["status"] == "ok":
        good = norms["closed_loop_stable"] and _finite(norms[key])
        status = "solved" if good else "failed"
        reason = None if good else ("closed loop unstable" if not norms["closed_loop_stable"]
                                    else "achieved norm infinite (D11 ignored)")
    elif r["status"] == "timeout":
        status, reason = "timeout", "timeout"
    else:
        status, reason = "failed", r["status"][len("failed: "):]
    return {"status": status, "reason": reason, "gamma_reported": r.get("gamma"),
            "h2": norms["h2_norm"], "hinf": norms["hinf_norm"], "seconds": r.get("seconds")}


def one(path: Path, tmp: Path, deadline: float) -> dict:
    p = PartitionedPlant.from_compleib_json(path)
    name = path.stem
    row = {"problem": name, "nx": p.n, "nw": len(p.w), "nu": len(p.u), "nz": len(p.z),
           "ny": len(p.y)}
    if time.perf_counter() > deadline:
        row["skipped"] = "time budget exhausted"
        return row
    plant_path = tmp / f"{name}.npz"
    p.save(plant_path)
    row["h2"] = _recomputed(p, cli("h2", plant_path, TIMEOUT_CLI))
    row["hinf"] = _recomputed(p, cli("hinf", plant_path, TIMEOUT_CLI))
    g = row["hinf"]["gamma"]
    row["mixed_gamma"] = 1.2 * g if g else None
    row["mixed"] = _recomputed(p, cli("mixed", plant_path, TIMEOUT_MIXED,
                                      gamma=row["mixed_gamma"]), mixed=True)
    row["hinfsyn"] = reference("ct_hinfsyn", p, tmp, name)
    row["h2syn"] = reference("ct_h2syn", p, tmp, name)
    err = row["mixed"].get("error") or ""
    row["mixed_needless_refusal"] = bool(row["mixed"]["status"] == "failed" and any(
        w in err for w in RICCATI_RANK_WORDS))
    return row


def _recomputed(p, res: dict, mixed: bool = False) -> dict:
    """A solved CLI result with its norms recomputed here from the controller file it wrote
    (:mod:`bench.independent`, as the peers' are), the CLI's own beside them."""
    if res["status"] != "solved":
        return res
    with np.load(res.pop("K_file"), allow_pickle=False) as k:
        K = tuple(np.asarray(k[m], dtype=float) for m in "ABCD")
    n = independent_norms(p, K, mixed=mixed)
    return {**res, "h2": n["h2_norm"], "hinf": n["hinf_norm"]}


def _disagreement(rows: list[dict]) -> dict:
    """Largest relative difference between a norm the CLI reported and its recomputation,
    where it is and both values; and the largest among norms above 1e-4 (below that a norm is
    at the noise level of the plant's own scaling: COMPleib AC12's mixed H2 is ~1e-6)."""
    found = []
    for r in rows:
        for key in ("h2", "hinf", "mixed"):
            res = r.get(key) or {}
            for name in ("h2", "hinf"):
                a, b = res.get(f"{name}_reported"), res.get(name)
                if _finite(a) and _finite(b):
                    found.append((abs(a - b) / max(abs(b), 1e-300),
                                  f"{r['problem']} {key} {name}: {a:.6g} vs {b:.6g}", b))
    worst = max(found, default=(0.0, "-", 0.0))
    above = max((f for f in found if abs(f[2]) > 1e-4), default=(0.0, "-", 0.0))
    return {"max": worst[0], "where": worst[1], "max_above_1e-4": above[0],
            "where_above_1e-4": above[1]}


def _short(r: dict | None) -> str:
    if not r:
        return "-"
    if r["status"] == "solved":
        return "ok"
    return {"assumption violated": "assumption", "numerically failed": "num. failed",
            "infeasible": "infeasible", "timeout": "timeout"}.get(r["reason"], "failed")


def run() -> list[dict]:
    warnings.simplefilter("ignore")
    files = sorted(COMPLEIB.glob("*.json"))
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmpdir:
        tmp = Path(tmpdir)
        with ThreadPoolExecutor(PARALLEL) as pool:
            rows = list(pool.map(lambda f: one(f, tmp, t0 + BUDGET), files))
    elapsed = time.perf_counter() - t0
    table = []
    for r in rows:
        if "skipped" in r:
            table.append({"problem": r["problem"], "nx": r["nx"], "h2": "skipped"})
            continue
        hs, hi, mx = r["h2"], r["hinf"], r["mixed"]
        table.append({
            "problem": r["problem"], "nx": r["nx"],
            "h2": _short(hs), "H2 norm": hs["h2"], "h2 s": hs["solve_s"],
            "hinf": _short(hi), "gamma": hi["gamma"], "hinf achieved": hi["hinf"],
            "hinf s": hi["solve_s"],
            "mixed": _short(mx), "mixed H2": mx["h2"], "mixed Hinf": mx["hinf"],
            "mixed s": mx["solve_s"],
            "hinfsyn": _short(r["hinfsyn"]), "hinfsyn achieved": r["hinfsyn"]["hinf"],
            "hinfsyn s": r["hinfsyn"]["seconds"],
            "h2syn": _short(r["h2syn"]), "h2syn H2": r["h2syn"]["h2"],
            "h2syn s": r["h2syn"]["seconds"]})
    cols = ["problem", "nx", "h2", "H2 norm", "hinf", "gamma", "hinf achieved", "hinf s",
            "mixed", "mixed H2",
            "mixed Hinf", "mixed s", "hinfsyn", "hinfsyn achieved", "hinfsyn s", "h2syn",
            "h2syn H2", "h2syn s"]
    print_table(f"COMPleib ({len(rows)} problems, CLI subprocess per call)", table, cols)
    counts = {}
    for key in ("h2", "hinf", "mixed", "hinfsyn", "h2syn"):
        counts[key] = sum(1 for r in rows if key in r and r[key]["status"] == "solved")
    reasons = {}
    for key in ("h2", "hinf", "mixed"):
        c = {}
        for r in rows:
            if key in r and r[key]["status"] != "solved":
                c[r[key]["reason"]] = c.get(r[key]["reason"], 0) + 1
        reasons[key] = c
    needless = [r["problem"] for r in rows if r.get("mixed_needless_refusal")]
    print(f"solved out of {len(rows)}: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    print("failure reasons: " + json.dumps(reasons))
    print(f"mixed refuses on a D12/D21 rank (Riccati) assumption the LMI route does not need: "
          f"{len(needless)} problems: {', '.join(needless)}")
    gap = _disagreement(rows)
    print("every norm above recomputed by bench.independent (ours from the K.npz each CLI call "
          f"wrote); largest relative difference from what the CLI reported: {gap['max']:.2g} "
          f"({gap['where']}); among norms above 1e-4: {gap['max_above_1e-4']:.2g} "
          f"({gap['where_above_1e-4']})")
    print(f"COMPleib run: {elapsed:.1f} s")
    write_result("compleib", rows, {"solved": counts, "failure_reasons": reasons,
                                    "mixed_needless_refusals": needless, "table": table,
                                    "elapsed_s": elapsed,
                                    "reported_vs_recomputed": _disagreement(rows),
                                    "timeouts_s": {"cli": TIMEOUT_CLI, "mixed": TIMEOUT_MIXED,
                                                   "python_control": TIMEOUT_CT},
                                    "budget_s": BUDGET, "parallel": PARALLEL})
    return rows


if __name__ == "__main__":
    run()
