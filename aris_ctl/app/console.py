"""Model summaries for the CLI (presentation only)."""

from __future__ import annotations

import typer


def _columns(title: str, header: tuple[str, ...], rows: list[tuple[str, ...]],
             left: tuple[int, ...] = ()) -> str:
    """A plain fixed-width table (columns in ``left`` left-aligned, the rest right-aligned):
    rich's Table costs ~0.1 s for the ~150 signal rows of an ARIS model, a fifth of
    build-model's wall time (issue 16)."""
    cells = [header] + rows
    widths = [max(len(r[k]) for r in cells) for k in range(len(header))]

    def line(row):
        return "  ".join(c.ljust(w) if k in left else c.rjust(w)
                         for k, (c, w) in enumerate(zip(row, widths, strict=True))).rstrip()

    rule = "  ".join("-" * w for w in widths)
    return "\n".join([f"{title} ({len(rows)})", line(header), rule] + [line(r) for r in rows])


def _signal_table(title: str, names: list[str]) -> str:
    return _columns(title, ("#", "name"), [(str(i), n) for i, n in enumerate(names)], left=(1,))


def print_summary(summary: dict, title: str = "") -> None:
    """States, inputs, outputs and open-loop modes of a model summary."""
    # plain text through typer.echo: rich's Console costs ~30 ms of import for one bold title
    typer.secho(f"{title}: {summary['n_states']} states, {len(summary['inputs'])} inputs, "
                f"{len(summary['outputs'])} outputs", bold=True)
    modes = [(f"{m['wn_rad_s']:.5g}", f"{m['wn_hz']:.5g}", f"{m['zeta']:.4g}")
             for m in summary["modes"]]
    text = "\n\n".join([_signal_table("states", summary["states"]),
                         _signal_table("inputs", summary["inputs"]),
                         _signal_table("outputs", summary["outputs"]),
                         _columns("open-loop modes", ("wn [rad/s]", "wn [Hz]", "zeta"), modes)])
    typer.echo(text)
    act = summary.get("actuation")
    if act:
        sv = ", ".join(f"{x:.4g}" for x in act["singular_values"])
        cond = act["condition"]
        typer.echo(f"actuation: wrench rank {act['rank']} of 6, singular values [{sv}] "
                   f"(moments / {act['moment_scale_m']:.3g} m), condition "
                   + (f"{cond:.4g}" if cond is not None else "inf"))
