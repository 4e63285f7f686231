"""``make demo``: the whole pipeline on the shipped default config.

build-model -> synthesize (h2 and mixed) -> report, leaving the model, controllers, plants,
the PDF report, one PNG per figure and summary.json under the output directory. Steps whose
modules are not installed yet are skipped with a note.
"""

from __future__ import annotations

import sys
from pathlib import Path


def _run(args: list[str]) -> int:
    from .cli import app

    print("$ aris-ctl " + " ".join(args), flush=True)
    try:
        app(args, standalone_mode=False)
    except SystemExit as exc:  # typer.Exit from a command
        return int(exc.code or 0)
    except Exception as exc:  # click exceptions carry an exit code
        code = getattr(exc, "exit_code", 1)
        print(f"aris-ctl: error: {exc}", file=sys.stderr)
        return int(code)
    return 0


def main(config: str, out_dir: str) -> int:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    steps = [["build-model", config, "-o", str(out / "model.npz")]]
    from .cli import app

    commands = {c.name for c in app.registered_commands}
    if "synthesize" in commands:
        steps += [["synthesize", "h2", config, "-o", str(out / "K_h2.npz")],
                  ["synthesize", "mixed", config, "-o", str(out / "K_mixed.npz")]]
    if "report" in commands:
        steps += [["report", config, "--controller", str(out / "K_h2.npz"),
                   "-o", str(out / "report_h2.pdf"), "--png-dir", str(out / "png_h2")],
                  ["report", config, "--controller", str(out / "K_mixed.npz"),
                   "-o", str(out / "report_mixed.pdf"), "--png-dir", str(out / "png_mixed"),
                   "--summary", str(out / "summary.json"), "--compare", str(out / "K_h2.npz")]]
    for step in steps:
        code = _run(step)
        if code != 0:
            print(f"demo: step failed with exit code {code}: {' '.join(step)}", file=sys.stderr)
            return code
    if "check" in commands:
        for name in ("K_h2", "K_mixed"):
            code = _run(["check", config, "--controller", str(out / f"{name}.npz")])
            if code != 0:
                print(f"demo: {name} fails its requirements (exit {code})", file=sys.stderr)
                return code
    print(f"demo: done, outputs in {out}/ (report_h2.pdf, report_mixed.pdf, png_*/, "
          "summary.json)")
    return 0


if __name__ == "__main__":
    args = sys.argv[1:] or ["configs/aris.yaml", "reports/aris"]
    sys.exit(main(*args))
