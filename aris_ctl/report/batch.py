"""Figures of batch studies: the Monte Carlo transmissibility envelope and the sweep Pareto plot."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from .figures import log_grid


def envelope_figure(f_hz, curves: dict, limit_db=None, title: str = "") -> Figure:
    """Median, 5-95 % band and worst case (max) of |T| in dB per axis over the samples.

    ``curves`` maps an axis name to an array (samples, len(f_hz)) in dB (rows of failed
    points left out); ``limit_db`` is the isolation limit on ``f_hz`` (NaN where none).
    """
    axes_names = list(curves)
    fig = Figure(figsize=(11.7, 4.2 + 0.2 * len(axes_names)))
    axs = fig.subplots(1, max(len(axes_names), 1), sharey=True, squeeze=False)[0]
    for ax, name in zip(axs, axes_names, strict=False):
        t = np.asarray(curves[name], float)
        if t.size:
            p5, p50, p95 = np.nanpercentile(t, [5, 50, 95], axis=0)
            ax.fill_between(f_hz, p5, p95, color="tab:blue", alpha=0.25, label="5-95 %")
            ax.semilogx(f_hz, p50, color="tab:blue", label="median")
            ax.semilogx(f_hz, np.nanmax(t, axis=0), color="tab:red", lw=1, label="worst")
        if limit_db is not None:
            ax.semilogx(f_hz, limit_db, "k--", lw=1, label="requirement")
        ax.set_xscale("log")
        ax.set_title(f"axis {name} ({len(t)} samples)")
        ax.set_xlabel("frequency (Hz)")
        log_grid(ax)
    axs[0].set_ylabel("transmissibility |a_flotor / a_stator| (dB)")
    axs[0].legend(loc="lower left", fontsize=8)
    fig.suptitle(title, fontsize=10, weight="bold")
    fig.tight_layout()
    return fig


def pareto_figure(x, y, front, passed, labels, title: str = "", front_ok=None) -> Figure:
    """Isolation at 1 Hz (dB) against 3-sigma rattlespace (mm); non-dominated designs marked.

    ``front``: non-dominated among every completed design; ``front_ok``: among the designs
    that pass the study's gate (``--checks``).
    """
    x, y = np.asarray(x, float), np.asarray(y, float)
    front, passed = np.asarray(front, bool), np.asarray(passed, bool)
    fig = Figure(figsize=(8.5, 6))
    ax = fig.subplots()
    ax.scatter(x[passed], 1e3 * y[passed], c="tab:green", s=18, label="passes the study's gate")
    ax.scatter(x[~passed], 1e3 * y[~passed], c="tab:gray", s=18, marker="x",
               label="fails the study's gate")
    order = np.argsort(x[front])
    ax.plot(x[front][order], 1e3 * y[front][order], "o-", mfc="none", mec="tab:red",
            color="tab:red", ms=10, label="non-dominated")
    if front_ok is not None and np.any(front_ok):
        front_ok = np.asarray(front_ok, bool)
        order = np.argsort(x[front_ok])
        ax.plot(x[front_ok][order], 1e3 * y[front_ok][order], "s--", mfc="none",
                mec="tab:green", color="tab:green", ms=12,
                label="non-dominated among those passing")
        front = front | front_ok
    for i in np.flatnonzero(front):
        ax.annotate(str(labels[i]), (x[i], 1e3 * y[i]), textcoords="offset points",
                    xytext=(5, 5), fontsize=8)
    ax.set_xlabel("worst-axis transmissibility at 1 Hz (dB, lower is better)")
    ax.set_ylabel("3-sigma rattlespace, worst axis (mm, lower is better)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return fig


def pass_rate_figure(summary: dict, title: str = "") -> Figure:
    """Share of the samples meeting each requirement, with the yield and its interval."""
    per = summary["requirements"]
    names = [n for n in per if per[n]["pass_fraction"] is not None]
    frac = np.array([per[n]["pass_fraction"] for n in names])
    fig = Figure(figsize=(11.7, 0.6 + 0.22 * max(len(names), 8)))
    ax = fig.subplots()
    ax.barh(range(len(names)), 100 * frac,
            color=["tab:green" if f == 1 else "tab:orange" for f in frac])
    ax.set_yticks(range(len(names)), names, fontsize=7)
    ax.invert_yaxis()
    ax.set_xlim(0, 100)
    ax.set_xlabel("samples meeting the requirement (%)")
    lo, hi = summary["yield_ci95"]
    ax.axvline(100 * summary["yield"], color="k", lw=1)
    ax.axvspan(100 * lo, 100 * hi, color="k", alpha=0.1)
    ax.set_title(f"{title}\n{summary['yield_text']} (black line and band)", fontsize=9)
    ax.grid(True, axis="x", alpha=0.3)
    fig.tight_layout()
    return fig


def pdf_bytes(figures) -> bytes:
    """One page per figure: the PDF's bytes (the caller publishes them)."""
    import io

    from matplotlib.backends.backend_pdf import PdfPages

    buf = io.BytesIO()
    with PdfPages(buf) as pdf:
        for fig in figures:
            pdf.savefig(fig)
    return buf.getvalue()
