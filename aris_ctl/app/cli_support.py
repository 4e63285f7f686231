"""What every ``aris-ctl`` command shares: one-line errors, exit codes, option types, output.

Errors become exit codes here and only here: bad input 2 (ConfigError), synthesis failures 3,
failed checks or verifications 1, interrupted 130, terminated 143.
"""

# No `from __future__ import annotations` in the CLI modules: typer reads every command's
# annotations on every call, and string annotations cost ~17 ms of eval per call
# (tests/test_cli_startup.py).

import functools
import json
import math
import os
import sys
from pathlib import Path
from typing import Annotated, Optional

import typer
from typer import _click as click
from typer.core import TyperGroup

from ..core.errors import ArisError, ConfigError, Terminated
from ..core.interrupts import sigterm_raises


class OneLineErrors(TyperGroup):
    """Usage errors (a bad option value, a missing argument) as one stderr line, exit 2.

    Typer draws them in a multi-line box; the README promises one line for every bad input.
    """

    def main(self, *args, standalone_mode: bool = True, **kwargs):
        if not standalone_mode:
            return super().main(*args, standalone_mode=False, **kwargs)
        try:
            rv = super().main(*args, standalone_mode=False, **kwargs)
        except click.exceptions.ClickException as exc:
            if type(exc).__name__ == "NoArgsIsHelpError":
                exc.show()  # plain help text, as before
                sys.exit(exc.exit_code)
            message = exc.format_message().replace("\n", " ")
            typer.echo(f"aris-ctl: error: {message}", err=True)
            sys.exit(exc.exit_code)
        except typer.Abort:
            typer.echo("aris-ctl: error: interrupted", err=True)
            sys.exit(130)
        sys.exit(rv if isinstance(rv, int) else 0)


ConfigArg = Annotated[Path, typer.Argument(help="YAML configuration file.")]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print JSON only.")]
OutOpt = Annotated[Optional[Path], typer.Option(
    "-o", "--output", help="File to write (.npz). Default: none; the summary is printed and "
    "a note says nothing was written.")]

ControllerOpt = Annotated[Path, typer.Option("--controller", help="Controller .npz.")]


def fail(message: str, code: int) -> None:
    # one line, always: some messages (YAML marks, OS errors) carry their own newlines
    text = " ".join(part.strip() for part in str(message).splitlines() if part.strip())
    typer.echo(f"aris-ctl: error: {text}", err=True)
    raise typer.Exit(code)


def os_message(exc: OSError) -> str:
    """One line for an error of the OS: what, on which file."""
    where = f": {exc.filename}" if getattr(exc, "filename", None) else ""
    return f"{exc.strerror or type(exc).__name__}{where}"


def guarded(func):
    """Turn domain errors into one line on stderr and their exit code (never a traceback)."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            with sigterm_raises():
                return func(*args, **kwargs)
        except typer.Exit:
            raise
        except ArisError as exc:
            fail(str(exc), exc.exit_code)
        except Terminated:
            fail("terminated", 143)
        except KeyboardInterrupt:
            fail("interrupted", 130)
        except OSError as exc:
            if exc.errno is None and exc.filename is None:   # no OS call failed: a bug (e.g.
                internal(exc)           # python-control raises OSError for a bad index)
            fail(os_message(exc), 2)    # read-only folder, disk full, name too long: bad input
        except RecursionError:
            fail("input too deeply nested", 2)
        except Exception as exc:  # a bug, not bad input: still one line unless debugging
            internal(exc)

    return wrapper


def internal(exc: Exception) -> None:
    """A bug, not bad input: one line and exit 1 (the traceback with ARIS_CTL_DEBUG=1)."""
    if os.environ.get("ARIS_CTL_DEBUG"):
        raise exc
    fail(f"internal error: {type(exc).__name__}: {exc} "
         "(set ARIS_CTL_DEBUG=1 for a traceback)", 1)


def positive_number(option: str, value: float | None, low: float = 0.0,
                    high: float = 1e20) -> None:
    """A numeric option must be finite and in (``low``, ``high``] (None: not given).

    Raises
    ------
    ConfigError
        Naming the option, the value and the range.
    """
    if value is None:
        return
    if not (math.isfinite(value) and value > 0 and low <= value <= high):
        what = f"in [{low:g}, {high:g}]" if low > 0 else f"positive and at most {high:g}"
        raise ConfigError(option, f"must be {what}", value)


def print_json(data) -> None:
    sys.stdout.write(json.dumps(data, indent=2, default=float) + "\n")


def warn_config(config) -> None:
    from ..config import config_meta

    for w in config_meta(config)["warnings"]:
        typer.echo(f"aris-ctl: warning: {w}", err=True)


def progress(enabled: bool, text: str):
    """A rich spinner for long solves, only on a terminal (and never with --json)."""
    import contextlib

    if not enabled or not sys.stdout.isatty():
        return contextlib.nullcontext()
    from rich.console import Console

    return Console().status(text)


def gamma_list(text: str | None) -> list[float] | None:
    """``"5.5,6,7"`` -> [5.5, 6.0, 7.0]; ConfigError (exit 2) on anything else."""
    from ..core.errors import ConfigError

    if text is None:
        return None
    try:
        values = [float(v) for v in text.split(",")]   # an empty entry ("1,,2") is refused
    except ValueError:
        raise ConfigError("--gammas", "expected comma-separated positive numbers",
                          text) from None
    if not values or not all(v > 0 and v < float("inf") for v in values):
        raise ConfigError("--gammas", "expected comma-separated positive numbers", text)
    repeated = sorted({v for v in values if values.count(v) > 1})
    if repeated:   # one curve point per bound (two runs of one bound differ only by rounding)
        raise ConfigError("--gammas", f"each bound at most once; {repeated[0]:g} is repeated",
                          text)
    return values


WorkersOpt = Annotated[int, typer.Option(
    "--workers", help="LocalCluster worker processes (one BLAS thread each; at most 4 "
    "per core, and no more than the points to run); 0: serial, in this process.")]
SchedulerOpt = Annotated[Optional[str], typer.Option(
    "--scheduler", help="Address of an existing Dask scheduler, e.g. tcp://host:8786 "
    "(--workers is then unused).")]
ChecksOpt = Annotated[str, typer.Option(
    "--checks", help="light: stability, isolation, ISS bands, budgets, input disk margin "
    "(~0.2 s/point on ARIS); full: the whole gate of aris-ctl check (~6-9 s/point); flight: "
    "the whole gate on the controller discretized at controller.sample_rate (sampled-data "
    "loop, margins with the delay inside).")]
ChunkOpt = Annotated[Optional[int], typer.Option(
    "--chunk-size", help="Points per Dask task (default: ~8 tasks per worker, <= 50).")]
DirOpt = Annotated[Path, typer.Option("-o", "--output", help="Study folder (results.parquet, "
                                      "plots, summary.json); a rerun resumes.")]

