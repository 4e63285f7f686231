"""Refusal time of bomb-like inputs (issue 17: "refused in under a second"), and the disk cache
of the sympy derivations against a fresh derivation.

These were clock assertions in tests/test_reliability.py and tests/test_derivation_cache.py;
the tests keep what they check (exit code 2, one stderr line naming the key, nothing written;
the cache serves a derivation that cannot be derived again) and the times are measured here.

Refusals: the CLI in process (typer's CliRunner, as the tests run it), median of 5 runs after
one warm-up, each input in its own folder. Peers in the same run: an ordinary refusal (a
negative mass, refused by the range check) and the successful ``build-model`` of the shipped
MIM config, so a bomb's time reads against what a plain refusal and a real build cost.

Derivation: ``symbolic._derive`` with its lru_cache bypassed, the disk cache in a fresh
temporary folder: the first call derives with sympy and stores, the next ones load.
"""

from __future__ import annotations

import os
import tempfile
import time
import warnings
from pathlib import Path

from .common import median_time, print_table, write_result

ROOT = Path(__file__).resolve().parents[1]
MIM = ROOT / "configs" / "mim.yaml"
TARGET_S = 1.0  # the README's promise for bomb-like inputs


def _laughs(levels: int = 9) -> str:
    lines = ['l0: &l0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for i in range(1, levels):
        lines.append(f"l{i}: &l{i} [" + ", ".join([f"*l{i - 1}"] * 9) + "]")
    return "\n".join(lines) + "\nname: x\nsystem: mim\n"


def _cases() -> dict[str, tuple[str | None, list[str]]]:
    """label -> (config text or None for the shipped MIM file, extra CLI arguments)."""
    text = MIM.read_text()
    head = "name: x\nsystem: mim\ndescription: "

    def mass(value: str) -> str:
        return text.replace("mass: 20 kg", f"mass: '{value}'")

    return {
        "billion laughs": (_laughs(), []),
        "5000 nested mappings": (head + "{a: " * 5000 + "1" + "}" * 5000 + "\n", []),
        "5000 nested lists": (head + "[" * 5000 + "]" * 5000 + "\n", []),
        "5000-digit integer": ("name: x\nsystem: mim\nflotor:\n  mass: 1" + "0" * 5000 + "\n",
                               []),
        "9**9**9 kg": (mass("9**9**9 kg"), []),
        "10**400 kg": (mass("10**400 kg"), []),
        "1e400 kg": (mass("1e400 kg"), []),
        "synthesize --tol 1e-300": (None, ["--tol", "1e-300"]),
        "peer: mass -1 kg (range check)": (mass("-1 kg"), []),
        "peer: build-model mim.yaml (accepted)": (None, []),
    }


def _refusals() -> list[dict]:
    from typer.testing import CliRunner

    from aris_ctl.app.cli import app

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for i, (label, (text, extra)) in enumerate(_cases().items()):
            work = Path(tmp) / f"c{i}"
            work.mkdir()
            cfg = MIM
            if text is not None:
                cfg = work / "c.yaml"
                cfg.write_text(text)
            if extra:
                args = ["synthesize", "hinf", str(cfg), "-o", str(work / "K.npz"), *extra]
            else:
                args = ["build-model", str(cfg)]
            t, r = median_time(lambda a=args: CliRunner().invoke(app, a))
            rows.append({"input": label, "exit_code": r.exit_code, "median_ms": 1e3 * t,
                         "under_target": t < TARGET_S})
    return rows


def _derivation() -> list[dict]:
    from aris_ctl.models import symbolic

    rows = []
    old = os.environ.get("ARIS_CTL_CACHE")
    with tempfile.TemporaryDirectory() as tmp:
        os.environ["ARIS_CTL_CACHE"] = tmp
        try:
            t0 = time.perf_counter()
            symbolic._derive.__wrapped__(1, 1, False)  # sympy, then stored
            fresh = time.perf_counter() - t0
            cached, _ = median_time(lambda: symbolic._derive.__wrapped__(1, 1, False))
        finally:
            if old is None:
                os.environ.pop("ARIS_CTL_CACHE", None)
            else:
                os.environ["ARIS_CTL_CACHE"] = old
    rows.append({"derivation": "flotor, 1 umbilical, 1 actuator", "fresh_s": fresh,
                 "cached_s": cached, "speedup": fresh / cached})
    return rows


def run() -> dict:
    warnings.simplefilter("ignore")
    refusals = _refusals()
    print_table(f"CLI refusal of bomb-like inputs (median of 5, in process; target "
                f"< {TARGET_S:g} s)", refusals, ["input", "exit_code", "median_ms",
                                                 "under_target"])
    derivation = _derivation()
    print_table("sympy derivation: fresh vs disk cache (median of 5 loads)", derivation,
                ["derivation", "fresh_s", "cached_s", "speedup"])
    write_result("refusals", refusals, {"target_s": TARGET_S, "derivation": derivation})
    return {"refusals": refusals, "derivation": derivation}


if __name__ == "__main__":
    run()
