"""Markdown tables of the latest bench/results/*.json (for bench/README.md):
``python -m bench.tables``."""

from __future__ import annotations

import json

from .common import RESULTS, speed_text


def _fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        if v != v:
            return "-"
        if abs(v) >= 1e300:
            return "inf"
        return f"{v:.4g}"
    return " ".join(str(v).split()).replace("|", "/")


def md(rows: list[dict], columns: list[str], header: list[str] | None = None) -> str:
    header = header or columns
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(columns)]
    for r in rows:
        out.append("| " + " | ".join(_fmt(r.get(c)) for c in columns) + " |")
    return "\n".join(out)


def load(name: str) -> dict | None:
    path = RESULTS / f"{name}.json"
    return json.loads(path.read_text()) if path.exists() else None


def _gap_text(gap: dict | None) -> str:
    """The COMPleib run's largest difference between reported and recomputed norms."""
    if not isinstance(gap, dict):
        return ""
    return (f"; largest relative difference from the CLI's own {gap['max']:.2g} "
            f"({gap['where']}), among norms above 1e-4 {gap['max_above_1e-4']:.2g} "
            f"({gap['where_above_1e-4']})")


def main() -> None:
    parts = []
    d = load("run_all")
    if d:
        m = d["machine"]
        parts.append(f"Machine: {m['cores']} cores, {m['cpu']}, Python {m['python']}; "
                     + ", ".join(f"{k} {v}" for k, v in m["versions"].items()) + ".\n")
        parts.append(f"`make bench` total: {d['total_s']:.0f} s ({d['total_s'] / 60:.1f} min); "
                     f"failed benchmarks: {d['failed'] or 'none'}.\n")
        for when, speed in (d.get("machine_speed") or {}).items():
            parts.append(f"Machine speed at the {when}: {speed_text(speed)} (the same "
                         "work every run: the machine's speed).\n")
        parts.append(md(d["rows"], ["benchmark", "seconds"]))
    d = load("hinf")
    if d:
        parts.append("### H-infinity: hinf vs its Schur floor, SB10AD bracketed, hinfsyn (1 BLAS "
                     "thread; achieved norms recomputed by a level-set iteration; ratios "
                     "peer/ours only at equal γ)\n")
        parts.append(md(d["rows"], ["plant", "states", "achieved_ours", "gamma_tests",
                                    "floor_s", "floor_cold_s", "ours_s", "ours_over_floor",
                                    "sb10ad_s",
                                    "ratio_sb10ad_over_ours", "sb10ad_status", "hinfsyn_s",
                                    "ratio_hinfsyn_over_ours", "hinfsyn_status"]))
    d = load("h2")
    if d:
        parts.append("### H2: h2 vs h2syn (1 BLAS thread, same run; time ratio ours/h2syn "
                     "only where both succeed with equal norms)\n")
        parts.append(md(d["rows"], ["plant", "states", "h2_ours", "h2_h2syn", "rel_diff",
                                    "gramian_gap", "ours_s", "h2syn_s", "runs",
                                    "ratio_ours_over_h2syn", "status"]))
    d = load("mixed")
    if d:
        parts.append("### Mixed H2/H-infinity (LMIs)\n")
        parts.append(md(d["rows"], ["plant", "states", "solver", "status", "gamma", "h2_norm",
                                    "hinf_norm", "solve_s", "wall_s"]))
        t = d["tradeoff"]
        parts.append(f"\nTrade-off on {t['plant']} (hinf optimum {t['gamma_hinf_opt']:.5g}, "
                     f"h2 optimum {t['h2_opt']:.5g}), `mixed_tradeoff.png`:\n")
        parts.append(md(t["rows"], ["gamma_factor", "gamma", "status", "h2_norm", "hinf_norm",
                                    "solve_s"]))
    d = load("compleib")
    if d:
        parts.append("### COMPleib (through `aris-ctl synthesize METHOD --plant`)\n")
        parts.append("Solved: " + ", ".join(f"{k} {v}" for k, v in d["solved"].items())
                     + f" of {len(d['rows'])}; run {d['elapsed_s']:.0f} s "
                     f"(timeouts {d['timeouts_s']}). Every norm recomputed by "
                     "`bench.independent` (ours from the controller files)"
                     + _gap_text(d.get("reported_vs_recomputed")) + ".\n")
        parts.append(md(d["table"], ["problem", "nx", "h2", "H2 norm", "hinf", "gamma",
                                     "hinf achieved", "hinf s", "mixed", "mixed H2",
                                     "mixed Hinf", "mixed s",
                                     "hinfsyn", "hinfsyn achieved", "hinfsyn s", "h2syn",
                                     "h2syn H2"]))
        msgs = {}
        for r in d["rows"]:
            for k in ("h2", "hinf", "mixed"):
                if k in r and r[k].get("error"):
                    msg = r[k]["error"].replace("aris-ctl: error: ", "")
                    msg = msg.split(" (rank")[0] if "rank" in msg else msg
                    msgs.setdefault(msg[:140], []).append(f"{r['problem']}")
        parts.append("\nOne-line CLI errors (grouped):\n")
        for msg, who in sorted(msgs.items(), key=lambda kv: -len(kv[1])):
            parts.append(f"- `{msg}`: {len(who)} ({', '.join(sorted(set(who)))})")
        parts.append("\nmixed refuses on a D12/D21 rank assumption it does not need: "
                     + ", ".join(d["mixed_needless_refusals"]))
    for name, title, cols in (("model_build", "Model build and CLI start-up",
                               ["model", "umbilicals", "seconds", "uncached_s", "target_s",
                                "interpreter_floor_s", "per_umbilical_us", "numpy_floor_us"]),
                              ("freqresp", "Frequency response", ["system", "lu_floor_s",
                                                                  "ours_s", "ours_over_floor",
                                                                  "python_control_s",
                                                                  "speedup", "max_rel_diff"]),
                              ("demo", "make demo", ["pipeline", "runs", "status",
                                                     "median_wall_s", "min_wall_s",
                                                     "import_only_s"]),
                              ("simulate", "simulate on ARIS (second run)",
                               ["scenario", "loop", "status", "wall_s", "target_s",
                                "met"])):
        d = load(name)
        if d:
            parts.append(f"### {title}\n")
            parts.append(md(d["rows"], cols))
    print("\n".join(parts))


if __name__ == "__main__":
    main()
