"""The mixed H2/H-infinity trade-off figure (pure: draws given points and bounds).

The curve is what :func:`aris_ctl.synthesis.tradeoff.tradeoff_curve` returns (one row per
gamma); the bounds are :func:`aris_ctl.synthesis.tradeoff.bounds`: the unconstrained H2
optimum (no controller has a lower H2 norm) and the H-infinity optimum of the channel (no
controller has a lower H-infinity norm). Both are lines the curve may approach, never cross.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

SMALL = (7.0, 4.8)


def tradeoff_figure(rows: list[dict], info: dict, design: dict | None = None,
                    size: tuple = SMALL, title: str = "") -> Figure:
    """H2 against the exact H-infinity norm of every verified point, with both lower bounds.

    Parameters
    ----------
    rows : list of dict
        ``gamma``, ``youla_h2``, ``youla_hinf``, ``lmi_h2`` (NaN where a point failed).
    info : dict
        ``h2_optimum``, ``hinf_optimum`` (None when unknown), ``hinf_of_h2_design``.
    design : dict, optional
        ``h2_norm``, ``hinf_norm`` and ``label`` of a design to mark on the curve.
    """
    fig = Figure(figsize=size)
    ax = fig.add_subplot()
    if title:
        ax.set_title(title)
    yh = np.array([[r["youla_hinf"], r["youla_h2"]] for r in rows], dtype=float).reshape(-1, 2)
    ok = np.isfinite(yh).all(axis=1)
    if ok.any():
        ax.plot(yh[ok, 0], yh[ok, 1], "o-", label=f"Youla ({int(ok.sum())} verified points: "
                                                  "exact H-inf, H2)")
    lm = np.array([[r["gamma"], r["lmi_h2"]] for r in rows], dtype=float).reshape(-1, 2)
    if np.isfinite(lm[:, 1]).any():
        ax.plot(lm[:, 0], lm[:, 1], "s", mfc="none", label="SGC LMI (at its gamma)")
    failed = [r["gamma"] for r, good in zip(rows, ok, strict=True) if not good]
    for g in failed:
        ax.axvline(g, color="0.6", ls=":", lw=0.8)
    if failed:
        ax.plot([], [], color="0.6", ls=":", label=f"gamma not solved ({len(failed)})")
    ax.axhline(info["h2_optimum"], color="k", ls="--", lw=0.8,
               label=f"H2 optimum {info['h2_optimum']:.5g}")
    if info.get("hinf_optimum") is not None:
        ax.axvline(info["hinf_optimum"], color="r", ls="--", lw=0.8,
                   label=f"H-inf optimum {info['hinf_optimum']:.4g}")
    if info.get("hinf_of_h2_design") is not None:
        ax.plot([info["hinf_of_h2_design"]], [info["h2_optimum"]], "kx", ms=8,
                label="H2 design")
    if design is not None:
        ax.plot([design["hinf_norm"]], [design["h2_norm"]], "*", color="#d62728", ms=14,
                label=design.get("label", "this design"), zorder=6)
    ax.set_xlabel("closed-loop H-infinity norm (H-inf channel)")
    ax.set_ylabel("closed-loop H2 norm (H2 channel)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return fig


__all__ = ["tradeoff_figure"]
