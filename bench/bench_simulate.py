"""``aris-ctl simulate configs/aris.yaml --scenario NAME`` per scenario: wall time of the CLI in a
subprocess on a second run (the derivation served from the disk cache), interpreter start
included, beside the issue-16 target of 5 s.

One warm-up run first fills the derivation cache (its time is reported apart: it is the first
run of a new code version); then each scenario runs once. A scenario whose nonlinear run leaves
the assembly chains' reach (exit 1, one line) is reported as such, not timed.

Then the same scenarios closed with the shipped h2 design (``--controller``, synthesized once,
untimed): the linear loop and the loop with the currents saturated at the config's limit
(LSODA with the exact Jacobian, :mod:`aris_ctl.analysis.saturated`); and once more with
``--nonlinear``, which adds the controller closed around the nonlinear model
(:mod:`aris_ctl.simulation.nonlinear_loop`; opt-in, so its rows are beside the target, not
the default's).
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import yaml

from .common import print_table, run_bounded, write_result

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "configs" / "aris.yaml"
TARGET_S = 5.0
TIMEOUT = 300.0


def _scenarios() -> list[str]:
    data = yaml.safe_load(CONFIG.read_text())
    return list(data["simulation"]["scenarios"])


def _open_loop_only() -> set[str]:
    """The scenarios that drive the coils themselves (sine_current): with --controller the
    controller drives them, and simulate refuses the pair (exit 2, by design)."""
    data = yaml.safe_load(CONFIG.read_text())["simulation"]["scenarios"]
    return {name for name, sc in data.items() if sc.get("kind") == "sine_current"}


def _cli() -> str:
    return str(Path(sys.executable).with_name("aris-ctl"))


def _simulate(name: str, out: str, controller: str | None = None,
              nonlinear: bool = False) -> dict:
    extra = (["--controller", controller] if controller else []) + (
        ["--nonlinear"] if nonlinear else [])
    return run_bounded([_cli(), "simulate", str(CONFIG), "--scenario", name, "-o", out,
                        "--json"] + extra, TIMEOUT, cwd=ROOT)


def _rows(names: list[str], tmp: str, controller: str | None = None,
          nonlinear: bool = False) -> list[dict]:
    rows = []
    loop = "open" if not controller else "closed (h2)" + (" --nonlinear" if nonlinear else "")
    for name in names:
        if controller and name in _open_loop_only():
            rows.append({"scenario": name, "loop": loop,
                         "status": "open loop only (drives the coils; refused, exit 2)",
                         "wall_s": None, "target_s": TARGET_S, "met": None})
            continue
        r = _simulate(name, str(Path(tmp) / f"{name}_{len(rows)}_{nonlinear}"), controller,
                      nonlinear)
        if r["timeout"]:
            status = f"timeout (> {TIMEOUT:.0f} s)"
        elif r["rc"] == 1:
            status = "left the chains' reach (exit 1)"
        elif r["rc"] != 0:
            status = f"failed (exit {r['rc']})"
        else:
            status = "ok"
        rows.append({"scenario": name, "loop": loop,
                     "status": status, "wall_s": r["wall"] if status == "ok" else None,
                     "target_s": TARGET_S,
                     "met": bool(status == "ok" and r["wall"] <= TARGET_S)})
    return rows


def run() -> list[dict]:
    names = _scenarios()
    with tempfile.TemporaryDirectory() as tmp:
        warm = _simulate(names[0], str(Path(tmp) / "warm"))
        rows = _rows(names, tmp)
        k_h2 = str(Path(tmp) / "K_h2.npz")
        made = run_bounded([_cli(), "synthesize", "h2", str(CONFIG), "-o", k_h2], TIMEOUT,
                           cwd=ROOT)
        if made["rc"] == 0:
            rows += _rows(names, tmp, k_h2)
            rows += _rows(names, tmp, k_h2, nonlinear=True)
    print_table(f"simulate configs/aris.yaml, second run (warm-up {warm['wall']:.1f} s)", rows,
                ["scenario", "loop", "status", "wall_s", "target_s", "met"])
    write_result("simulate", rows, {"warmup_s": warm["wall"]})
    return rows


if __name__ == "__main__":
    run()
