"""Figure of a robust-stability analysis: mu bounds against frequency (drawing only)."""

from __future__ import annotations

import numpy as np

from .figures import log_grid


def mu_figure(result, title: str):
    """Upper and lower mu bounds, the mu = 1 line (robust stability over the whole box).

    Parameters
    ----------
    result : aris_ctl.analysis.robustness.RobustStability
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 5))
    ax.loglog(result.f_hz, np.maximum(result.mu_upper, 1e-6), "-", color="C3",
              label="mu upper bound (D-G scalings)")
    lower = np.where(result.mu_lower > 0, result.mu_lower, np.nan)
    ax.loglog(result.f_hz, lower, "--", color="C0", label="mu lower bound (per frequency)")
    if result.mu_lower_peak > np.nanmax(lower, initial=0.0):
        ax.axhline(result.mu_lower_peak, color="C0", lw=0.8, ls=":",
                   label=f"lower bound from a verified destabilizing set "
                         f"({result.mu_lower_peak:.3g})")
    ax.axhline(1.0, color="k", lw=1.0, label="mu = 1: the configured ranges")
    ax.plot([result.frequency_hz], [result.mu_upper_peak], "o", color="C3")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("mu of the loop seen by the uncertainty")
    verdict = "robustly stable" if result.robustly_stable else "robust stability NOT proven"
    ax.set_title(f"{title}: {verdict} (margin {result.margin_lower:.3g} to "
                 f"{result.margin_upper:.3g} x the ranges)")
    log_grid(ax)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    return fig
