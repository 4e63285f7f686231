"""Figures of ``simulate``: nonlinear against linear time responses, and the closed-loop runs
against their budgets (drawing only).

:func:`scenario_png` and :func:`closed_loop_png` draw a figure straight to its PNG; the
open-loop one is what ``simulate`` hands to its helper process (:mod:`aris_ctl.core.helper`),
which imports matplotlib (:func:`warm_up`) while the runs are integrated.
"""

from __future__ import annotations

import numpy as np


def scenario_figure(runs: dict, title: str):
    """Excitation, response along the scenario axis, and their difference.

    Parameters
    ----------
    runs : dict of label -> aris_ctl.analysis.scenario_response.TimeResponse
        e.g. ``{"linear (full model)": ..., "nonlinear": ..., "linear (same physics)": ...}``.
    """
    from matplotlib.figure import Figure  # no pyplot: no global figure state, ~0.15 s less

    first = next(iter(runs.values()))
    rotational = first.scenario.is_rotational
    unit = "rad" if rotational else "m"
    fig = Figure(figsize=(9, 8))
    axes = fig.subplots(3, 1, sharex=True)
    axes[0].plot(first.time, first.excitation, color="0.3")
    axes[0].set_ylabel(_excitation_label(first.scenario.kind))
    styles = ["-", "--", ":"]
    for k, (label, run) in enumerate(runs.items()):
        axes[1].plot(run.time, run.response, styles[k % 3], label=label)
    axes[1].set_ylabel(f"relative {'rotation' if rotational else 'displacement'} [{unit}]")
    axes[1].legend(loc="upper right", fontsize=8, framealpha=0.8)
    labels = list(runs)
    if "nonlinear" in runs and len(runs) > 1:
        # Compare like with like: the linear run of the same physics when there is one.
        same = [lbl for lbl in labels if "no assemblies" in lbl]
        ref = same[0] if same else next(lbl for lbl in labels if lbl != "nonlinear")
        diff = runs["nonlinear"].response - runs[ref].response
        axes[2].plot(first.time, diff, color="tab:red")
        axes[2].set_ylabel(f"nonlinear - {ref} [{unit}]")
    else:
        axes[2].plot(first.time, first.acceleration @ np.asarray(first.scenario.axis))
        axes[2].set_ylabel("flotor acceleration [m/s²]")
    axes[2].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(True, alpha=0.4)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def _excitation_label(kind: str) -> str:
    return {"impulse_force": "force [N]", "sine_force": "force [N]",
            "impulse_moment": "moment [N m]", "sine_moment": "moment [N m]",
            "base_translation": "base displacement [m]",
            "base_rotation": "base rotation [rad]"}.get(kind, "excitation")


PNG_DPI = 110


def scenario_png(path, runs: dict, title: str, dpi: int = PNG_DPI) -> str:
    """:func:`scenario_figure` written to the PNG ``path``."""
    scenario_figure(runs, title).savefig(path, format="png", dpi=dpi)
    return str(path)


def closed_loop_png(path, runs: dict, title: str, rattlespace=None, current_limit=None,
                    dpi: int = PNG_DPI) -> str:
    """The closed-loop runs (label -> run) against the budget lines
    (:func:`~aris_ctl.report.figures.budget_runs_figure`, a row per run) to the PNG
    ``path``."""
    from .figures import budget_runs_figure

    fig = budget_runs_figure(list(runs.values()), rattlespace, current_limit,
                             labels=[label.replace(", ", ",\n") for label in runs])
    fig.suptitle(title, fontsize=12, weight="bold")
    fig.savefig(path, format="png", dpi=dpi)
    return str(path)


def warm_up() -> int:
    """A helper's first task: import what drawing and the pickled runs need and draw a small
    PNG (the fonts and Agg loaded), so that the figure itself is all that is left."""
    import io

    from matplotlib.figure import Figure

    from ..analysis import scenario_response  # noqa: F401 - the class of the runs it draws

    fig = Figure(figsize=(2, 2))
    ax = fig.add_subplot()
    ax.plot([0.0, 1.0], [0.0, 1.0], "--", label="warm-up")
    ax.legend()
    ax.set_ylabel("relative displacement [m]")
    fig.suptitle("warm-up")
    fig.tight_layout()
    fig.savefig(io.BytesIO(), format="png", dpi=20)
    return 0
