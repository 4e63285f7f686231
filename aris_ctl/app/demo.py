"""``make demo``: the whole pipeline on the shipped default config, one line per step.

build-model -> synthesize (h2 and mixed) -> report -> check, leaving the model, controllers,
plants, the PDF reports, one PNG per figure and summary.json under the output directory.
Each step runs the real CLI command (``--json`` where it has one) and is summarized in a line;
``aris-ctl inspect`` and the reports hold the detail.
"""

from __future__ import annotations

import contextlib
import io
import json
import sys
from pathlib import Path


def _run(args: list[str]) -> tuple[int, str]:
    """Exit code and captured stdout of ``aris-ctl ARGS`` (stderr passes through)."""
    from .cli import app

    out = io.StringIO()
    code = 0
    with contextlib.redirect_stdout(out):
        try:
            app(args, standalone_mode=False)
        except SystemExit as exc:  # typer.Exit from a command
            code = int(exc.code or 0)
        except Exception as exc:  # click exceptions carry an exit code
            print(f"aris-ctl: error: {exc}", file=sys.stderr)
            code = int(getattr(exc, "exit_code", 1))
    return code, out.getvalue()


def _line(step: list[str], stdout: str) -> str:
    """One summary line for a step's output."""
    command = step[0]
    if command == "build-model":
        s = json.loads(stdout)
        return (f"model {s['name']}: {s['n_states']} states, {len(s['inputs'])} inputs, "
                f"{len(s['outputs'])} outputs -> {step[-1]}")
    if command == "synthesize":
        s = json.loads(stdout)
        return (f"{step[1]:6s} controller: order {s['controller_order']}, H2 {s['h2_norm']:.4g}, "
                f"Hinf {s['hinf_norm']:.4g}, closed loop stable {s['closed_loop_stable']} -> "
                f"{step[-1]}")
    if command == "report":
        return f"report -> {step[step.index('-o') + 1]}"
    return stdout.strip().splitlines()[-1] if stdout.strip() else ""


def _steps(config: str, out: Path) -> list[list[str]]:
    k_h2, k_mixed = str(out / "K_h2.npz"), str(out / "K_mixed.npz")
    return [
        ["build-model", config, "--json", "-o", str(out / "model.npz")],
        ["synthesize", "h2", config, "--json", "-o", k_h2],
        ["synthesize", "mixed", config, "--json", "-o", k_mixed],
        ["report", config, "--controller", k_h2, "-o", str(out / "report_h2.pdf"),
         "--png-dir", str(out / "png_h2")],
        ["report", config, "--controller", k_mixed, "-o", str(out / "report_mixed.pdf"),
         "--png-dir", str(out / "png_mixed"), "--summary", str(out / "summary.json"),
         "--compare", k_h2],
        ["check", config, "--controller", k_h2],
        ["check", config, "--controller", k_mixed],
    ]


def main(config: str, out_dir: str) -> int:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    for step in _steps(config, out):
        code, stdout = _run(step)
        if code != 0:
            sys.stdout.write(stdout)
            print(f"demo: step failed with exit code {code}: aris-ctl {' '.join(step)}",
                  file=sys.stderr)
            return code
        print(f"demo: {_line(step, stdout)}", flush=True)
    print(f"demo: done, outputs in {out}/ (report_h2.pdf, report_mixed.pdf, png_*/, "
          "summary.json)")
    return 0


if __name__ == "__main__":
    args = sys.argv[1:] or ["configs/aris.yaml", "reports/aris"]
    sys.exit(main(*args))
