"""Figure of a ``simulate`` run: nonlinear against linear time responses (drawing only)."""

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
