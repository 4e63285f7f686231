"""Rich tables for the CLI (presentation only)."""

from __future__ import annotations

from rich.console import Console
from rich.markup import escape
from rich.table import Table


def _signal_table(title: str, names: list[str]) -> Table:
    table = Table(title=title, show_lines=False)
    table.add_column("#", justify="right")
    table.add_column("name")
    for i, n in enumerate(names):
        table.add_row(str(i), escape(n))
    return table


def print_summary(summary: dict, title: str = "") -> None:
    """States, inputs, outputs and open-loop modes of a model summary."""
    console = Console()
    console.print(f"[bold]{title}[/bold]: {summary['n_states']} states, "
                  f"{len(summary['inputs'])} inputs, {len(summary['outputs'])} outputs")
    console.print(_signal_table("states", summary["states"]))
    console.print(_signal_table("inputs", summary["inputs"]))
    console.print(_signal_table("outputs", summary["outputs"]))
    modes = Table(title="open-loop modes")
    for col in ("wn [rad/s]", "wn [Hz]", "zeta"):
        modes.add_column(escape(col), justify="right")  # "[rad/s]" is not markup
    for m in summary["modes"]:
        modes.add_row(f"{m['wn_rad_s']:.5g}", f"{m['wn_hz']:.5g}", f"{m['zeta']:.4g}")
    console.print(modes)
    act = summary.get("actuation")
    if act:
        sv = ", ".join(f"{x:.4g}" for x in act["singular_values"])
        cond = act["condition"]
        console.print(f"actuation: wrench rank {act['rank']} of 6, singular values [{sv}] "
                      f"(moments / {act['moment_scale_m']:.3g} m), condition "
                      + (f"{cond:.4g}" if cond is not None else "inf"))
