"""The whole ``make demo`` pipeline: wall time of ``python -m aris_ctl.app.demo configs/aris.yaml
<tmpdir>`` in a subprocess, interpreter start included (median of a few runs)."""

from __future__ import annotations

import statistics
import sys
import tempfile
from pathlib import Path

from .common import print_table, run_bounded, write_result

ROOT = Path(__file__).resolve().parents[1]
REPEAT = 3
TIMEOUT = 120.0


def run() -> list[dict]:
    walls, status = [], "ok"
    for _ in range(REPEAT):
        with tempfile.TemporaryDirectory() as tmp:
            r = run_bounded([sys.executable, "-m", "aris_ctl.app.demo", "configs/aris.yaml", tmp],
                            TIMEOUT, cwd=ROOT)
        if r["timeout"]:
            status = f"timeout (> {TIMEOUT:.0f} s)"
            break
        if r["rc"] != 0:
            tail = (r["stderr"].strip().splitlines() or [""])[-1]
            status = f"failed (exit {r['rc']}): {tail[:100]}"
            break
        walls.append(r["wall"])
    t_import = run_bounded([sys.executable, "-c", "import aris_ctl.app.demo"], TIMEOUT, cwd=ROOT)
    rows = [{"pipeline": "python -m aris_ctl.app.demo configs/aris.yaml", "runs": len(walls),
             "status": status, "median_wall_s": statistics.median(walls) if walls else None,
             "min_wall_s": min(walls) if walls else None,
             "import_only_s": t_import["wall"]}]
    print_table(f"make demo pipeline (median of {REPEAT}, incl. interpreter start)", rows,
                ["pipeline", "runs", "status", "median_wall_s", "min_wall_s", "import_only_s"])
    write_result("demo", rows)
    return rows


if __name__ == "__main__":
    run()
