"""``make demo``: the whole pipeline on the shipped default config, one line per step.

build-model -> synthesize (h2 and mixed) -> report -> check, leaving the model, controllers,
plants, the PDF reports, one PNG per figure and summary.json under the output directory.
Each step runs the real CLI command (``--json`` where it has one) and is summarized in a line;
``aris-ctl inspect`` and the reports hold the detail.

The h2 and mixed branches are independent but for the mixed report's ``--compare K_h2``, so
the h2 branch runs in a second process (one worker of :class:`~concurrent.futures.
ProcessPoolExecutor`, spawned: no fork of a process holding BLAS and matplotlib state) while
this one runs the mixed branch, the longer one, from the start:

- worker: build-model, synthesize h2 (K_h2 exists), then report h2 (``--jobs 1``: both cores
  are busy) and check h2;
- this process: synthesize mixed, then -- once K_h2 exists -- report mixed and check mixed.
  The report runs with ``--jobs 2`` and the worker lent as its helper
  (:func:`~aris_ctl.report.pages.lent_helper`): warm from the h2 report, the worker draws
  pages of the mixed report as soon as its own branch is done, and no third process starts.

Every step's stdout and stderr are captured; the lines are printed in step order, each step's
own messages (warnings) with it, and the first failing step (in step order) ends the demo
with its output and its exit code. A bad config fails build-model and synthesize mixed at
once; only the first, build-model, is reported.
"""

from __future__ import annotations

import contextlib
import io
import json
import sys
from pathlib import Path


def _run(args: list[str]) -> tuple[int, str, str]:
    """Exit code, captured stdout and captured stderr of ``aris-ctl ARGS``."""
    from .cli import app

    out, err = io.StringIO(), io.StringIO()
    code = 0
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            # without standalone mode click returns a command's exit code (typer.Exit)
            returned = app(args, standalone_mode=False)
            code = returned if isinstance(returned, int) else 0
        except SystemExit as exc:  # sys.exit inside a command
            code = int(exc.code or 0)
        except Exception as exc:  # click exceptions carry an exit code
            print(f"aris-ctl: error: {exc}", file=sys.stderr)
            code = int(getattr(exc, "exit_code", 1))
    return code, out.getvalue(), err.getvalue()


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
    lines = stdout.strip().splitlines()
    if command == "check":   # the verdict, and what check reported but did not judge
        verdict = [ln for ln in lines if ln.startswith(("PASS", "FAIL"))]
        unjudged = [ln.split(":")[1].strip() for ln in lines if ln.startswith("NOT JUDGED:")]
        return ((verdict[0] if verdict else "") + (
            f"; NOT JUDGED beyond its limit: {', '.join(unjudged)}" if unjudged else ""))
    return lines[-1] if lines else ""


def _steps(config: str, out: Path) -> list[list[str]]:
    k_h2, k_mixed = str(out / "K_h2.npz"), str(out / "K_mixed.npz")
    return [
        ["build-model", config, "--json", "-o", str(out / "model.npz")],
        ["synthesize", "h2", config, "--json", "-o", k_h2],
        ["synthesize", "mixed", config, "--json", "-o", k_mixed],
        ["report", config, "--controller", k_h2, "-o", str(out / "report_h2.pdf"),
         "--png-dir", str(out / "png_h2"), "--jobs", "1"],
        ["report", config, "--controller", k_mixed, "-o", str(out / "report_mixed.pdf"),
         "--png-dir", str(out / "png_mixed"), "--summary", str(out / "summary.json"),
         "--compare", k_h2, "--jobs", "2"],
        ["check", config, "--controller", k_h2],
        ["check", config, "--controller", k_mixed],
    ]


def _run_all(steps: list[list[str]]) -> list[tuple[int, str, str]]:
    """The result of each step in turn, up to and including the first failure."""
    results = []
    for step in steps:
        results.append(_run(step))
        if results[-1][0] != 0:
            break
    return results


_BRANCH_FAILED = False   # in the worker: a step of its branch failed (later tasks run none)


def _run_branch(steps: list[list[str]]) -> list[tuple[int, str, str]]:
    """:func:`_run_all` for the next part of the worker's branch: nothing once a step of an
    earlier part failed (K_h2 may be missing, or stale from an earlier run)."""
    global _BRANCH_FAILED
    if _BRANCH_FAILED:
        return []
    results = _run_all(steps)
    _BRANCH_FAILED = results[-1][0] != 0
    return results


def _report(pairs: list[tuple[list[str], tuple[int, str, str]]]) -> int:
    """Print one line per (step, result) in order; the exit code of the first failure, or 0."""
    for step, (code, stdout, stderr) in pairs:
        sys.stderr.write(stderr)
        if code != 0:
            sys.stdout.write(stdout)
            print(f"demo: step failed with exit code {code}: aris-ctl {' '.join(step)}",
                  file=sys.stderr)
            return code
        print(f"demo: {_line(step, stdout)}", flush=True)
    return 0


def _results(steps, future) -> list:
    """(step, result) pairs of a worker's branch; a missing result (an earlier step of the
    branch failed) ends the list."""
    return list(zip(steps, future.result(), strict=False))


def main(config: str, out_dir: str) -> int:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures.process import BrokenProcessPool

    from ..core.helper import dismiss
    from ..report.pages import lent_helper

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    build, h2, mixed, report_h2, report_mixed, check_h2, check_mixed = _steps(config, out)
    try:
        with ProcessPoolExecutor(max_workers=1,
                                 mp_context=multiprocessing.get_context("spawn")) as pool:
            # one worker runs its tasks in order: the second starts once K_h2 exists
            first = pool.submit(_run_branch, [build, h2])
            after = pool.submit(_run_branch, [report_h2, check_h2])
            mixed_result = _run(mixed)
            pairs = _results([build, h2], first)
            if len(pairs) < 2 or pairs[-1][1][0] != 0:   # the worker's branch failed
                return _report(pairs)
            code = _report(pairs + [(mixed, mixed_result)])
            if code:
                return code
            with lent_helper(pool):   # the worker draws pages of the mixed report once free
                mixed_after = _run_all([report_mixed])
            dismiss(pool)   # the worker ends beside the last check (no teardown waited for)
            if mixed_after[0][0] == 0:
                mixed_after += _run_all([check_mixed])
            h2_after = _results([report_h2, check_h2], after)
    except BrokenProcessPool as exc:
        print(f"demo: the h2 branch's process died ({exc})", file=sys.stderr)
        return 1
    mixed_after = list(zip([report_mixed, check_mixed], mixed_after, strict=False))
    code = _report(h2_after[:1] + mixed_after[:1] + h2_after[1:] + mixed_after[1:])
    if code:
        return code
    print(f"demo: done, outputs in {out}/ (report_h2.pdf, report_mixed.pdf, png_*/, "
          "summary.json)")
    return 0


if __name__ == "__main__":
    import gc

    args = sys.argv[1:] or ["configs/aris.yaml", "reports/aris"]
    code = main(*args)
    # every output is published and closed: the collection of this process's ~10^6 objects
    # at exit (~0.25 s) would find nothing to finalize (Python does not promise to finalize
    # objects alive at exit either)
    gc.freeze()
    sys.exit(code)
