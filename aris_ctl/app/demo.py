"""``make demo``: the whole pipeline on the shipped default config, one line per step.

build-model -> synthesize (h2 and mixed) -> report -> check, leaving the model, controllers,
plants, the PDF reports, one PNG per figure and summary.json under the output directory.
Each step runs the real CLI command (``--json`` where it has one) and is summarized in a line;
``aris-ctl inspect`` and the reports hold the detail.

The h2 and mixed branches are independent but for the mixed report's ``--compare K_h2``, so
the h2 branch runs in a second process (one worker of :class:`~concurrent.futures.
ProcessPoolExecutor`, spawned: no fork of a process holding BLAS and matplotlib state) while
this one runs the mixed branch: synthesize h2 beside synthesize mixed, then report and check
h2 beside report and check mixed once K_h2 exists. The lines are printed in step order, and
the first failing step (in step order) ends the demo with its exit code.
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
            # without standalone mode click returns a command's exit code (typer.Exit)
            returned = app(args, standalone_mode=False)
            code = returned if isinstance(returned, int) else 0
        except SystemExit as exc:  # sys.exit inside a command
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


def _run_all(steps: list[list[str]]) -> list[tuple[int, str]]:
    """(exit code, stdout) of each step in turn, up to and including the first failure."""
    results = []
    for step in steps:
        results.append(_run(step))
        if results[-1][0] != 0:
            break
    return results


def _report(pairs: list[tuple[list[str], tuple[int, str]]]) -> int:
    """Print one line per (step, result) in order; the exit code of the first failure, or 0."""
    for step, (code, stdout) in pairs:
        if code != 0:
            sys.stdout.write(stdout)
            print(f"demo: step failed with exit code {code}: aris-ctl {' '.join(step)}",
                  file=sys.stderr)
            return code
        print(f"demo: {_line(step, stdout)}", flush=True)
    return 0


def main(config: str, out_dir: str) -> int:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures.process import BrokenProcessPool

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    build, h2, mixed, report_h2, report_mixed, check_h2, check_mixed = _steps(config, out)
    code = _report([(build, _run(build))])
    if code:
        return code
    try:
        with ProcessPoolExecutor(max_workers=1,
                                 mp_context=multiprocessing.get_context("spawn")) as pool:
            h2_run = pool.submit(_run_all, [h2])
            mixed_result = _run(mixed)
            code = _report([(h2, h2_run.result()[0]), (mixed, mixed_result)])
            if code:
                return code
            h2_after = pool.submit(_run_all, [report_h2, check_h2])  # K_h2 exists now
            mixed_after = _run_all([report_mixed, check_mixed])
            h2_after = h2_after.result()
    except BrokenProcessPool as exc:
        print(f"demo: the h2 branch's process died ({exc})", file=sys.stderr)
        return 1
    pairs = [(report_h2, h2_after[0]), (report_mixed, mixed_after[0])]
    pairs += [(check_h2, r) for r in h2_after[1:]] + [(check_mixed, r) for r in mixed_after[1:]]
    code = _report(pairs)
    if code:
        return code
    print(f"demo: done, outputs in {out}/ (report_h2.pdf, report_mixed.pdf, png_*/, "
          "summary.json)")
    return 0


if __name__ == "__main__":
    args = sys.argv[1:] or ["configs/aris.yaml", "reports/aris"]
    sys.exit(main(*args))
