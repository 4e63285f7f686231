"""Analysis data -> matplotlib figures (pure: no analysis is computed here).

Every figure is a :class:`matplotlib.figure.Figure` (no pyplot state), A4-landscape sized,
with labelled axes and units, log-frequency axes in Hz, legends outside the data, and
requirement curves drawn as thick red dashed lines over a shaded forbidden region.
"""

from __future__ import annotations

import re

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import LogFormatterSciNotation, LogLocator

from ..core.constants import MICRO_G
from ..core.signals import from_ct

PAGE = (11.69, 8.27)  # A4 landscape, inches
REQ = dict(color="#d62728", lw=2.4, ls="--", zorder=5)
REQ_FILL = dict(color="#d62728", alpha=0.10, lw=0, zorder=1)
OPEN = dict(color="0.55", lw=1.4)
CLOSED = dict(color="#1f77b4", lw=1.8)
STATOR = dict(color="#2ca02c", lw=1.4)
AXIS_NAMES = {"x": "x", "y": "y", "z": "z", "rx": "about x", "ry": "about y", "rz": "about z"}


def _db(h):
    return 20 * np.log10(np.maximum(np.abs(h), 1e-300))


_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


class PlainLogFormatter(LogFormatterSciNotation):
    """Matplotlib's log-axis labels (``10^-3``, ``2 x 10^5``) as plain text with Unicode
    superscripts instead of mathtext.

    Matplotlib parses every distinct mathtext label with pyparsing (~5 ms each, per process
    and size): a fifth of a report's drawing time. A label this cannot write in plain text
    is left as matplotlib's.

    Examples
    --------
    >>> ax = Figure().add_subplot(xscale="log", xlim=(1e-3, 1e3), yscale="log", ylim=(1.5e3, 6e3))
    >>> log_grid(ax)
    >>> major = ax.xaxis.get_major_formatter()
    >>> major.set_locs(ax.xaxis.get_majorticklocs())
    >>> [major(x) for x in (1e-3, 1.0, 1e3)]
    ['10⁻³', '10⁰', '10³']
    >>> minor = ax.yaxis.get_minor_formatter()   # less than a decade: 2 x 10^3 is labelled
    >>> minor.set_locs(ax.yaxis.get_minorticklocs())
    >>> minor(2e3)
    '2×10³'
    """

    def __call__(self, x, pos=None):
        label = super().__call__(x, pos)
        body = re.fullmatch(r"\$\\mathdefault\{(.*)\}\$", label)
        if body is None:
            return label
        text = re.sub(r"\^\{(-?[0-9]+)\}", lambda m: m.group(1).translate(_SUPERSCRIPT),
                      body.group(1).replace(r"\times", "×"))
        return label if any(c in text for c in "\\{}^_$") else text


def log_grid(ax) -> None:
    """Major and minor grid lines; the minor ticks of a log axis at 2 and 5 per decade; its
    labels, and a symlog axis's, in plain text (:class:`PlainLogFormatter`).

    Every tick is a set of matplotlib artists: matplotlib's default 8 minor ticks per decade
    over the reports' 9 decades made tick handling a third of a report's drawing time; the
    1-2-5 grid is as readable.
    """
    for axis in (ax.xaxis, ax.yaxis):
        if axis.get_scale() == "log":
            base = axis.get_transform().base
            axis.set_minor_locator(LogLocator(base, subs=(2.0, 5.0)))
            axis.set_major_formatter(PlainLogFormatter(base))
            axis.set_minor_formatter(PlainLogFormatter(base, labelOnlyBase=False))
        elif axis.get_scale() == "symlog":   # the pole map: its 24 labels were mathtext
            axis.set_major_formatter(PlainLogFormatter(axis.get_transform().base))
    ax.grid(True, which="both", alpha=0.3)


def _legend_below(fig: Figure, ax, ncol: int = 4) -> None:
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=ncol, frameon=False,
               bbox_to_anchor=(0.5, 0.0))


def _grid_axes(fig: Figure, n: int, sharey: bool = True):
    cols = min(n, 3)
    rows = int(np.ceil(n / cols))
    axes = fig.subplots(rows, cols, squeeze=False, sharex=True, sharey=sharey).ravel()
    for ax in axes[n:]:
        ax.set_visible(False)
    return axes[:n]


def text_page(title: str, lines: list[str], mono: bool = True) -> Figure:
    """A page of text (title page, summaries)."""
    fig = Figure(figsize=PAGE)
    fig.text(0.06, 0.92, title, fontsize=20, weight="bold", va="top")
    fig.text(0.06, 0.84, "\n".join(lines), fontsize=10.5, va="top",
             family="monospace" if mono else "sans-serif", linespacing=1.45)
    return fig


def transmissibility_figure(f_hz, responses, limit_db=None, title: str = "",
                            ylabel: str = "transmissibility [dB]",
                            req_label: str = "requirement") -> Figure:
    """|H| in dB versus frequency, open vs closed loop (vs requirement), one panel per axis.

    ``limit_db`` is an array on ``f_hz`` (NaN where there is no requirement) or None.
    """
    fig = Figure(figsize=PAGE)
    fig.suptitle(title, fontsize=14, weight="bold")
    axes = _grid_axes(fig, len(responses))
    for ax, r in zip(axes, responses, strict=True):
        ax.semilogx(f_hz, _db(r.open), label="open loop (K = 0)", **OPEN)
        ax.semilogx(f_hz, _db(r.closed), label="closed loop", **CLOSED)
        if limit_db is not None and getattr(r, "closed_row", None) is not None:
            # what the isolation requirement judges: this flotor axis for stator motion in
            # the worst direction (the row norm; on top of the diagonal when uncoupled)
            ax.semilogx(f_hz, _db(r.closed_row), label="closed loop, worst stator direction "
                        "(judged)", color="#9467bd", ls="-.", lw=1.2)
        if limit_db is not None:
            ax.fill_between(f_hz, limit_db, 200, where=np.isfinite(limit_db), **REQ_FILL)
            ax.semilogx(f_hz, limit_db, label=req_label, **REQ)
        ax.set_title(f"axis {AXIS_NAMES.get(r.name, r.name)}: "
                     f"{from_ct(r.output)} / {from_ct(r.input)}", fontsize=10)
        ax.set_xlabel("frequency [Hz]")
        log_grid(ax)
    axes[0].set_ylabel(ylabel)
    lo = min(np.nanmin(_db(r.closed)) for r in responses)
    hi = max(max(np.nanmax(_db(r.open)), np.nanmax(_db(r.closed))) for r in responses)
    # a lightly damped open-loop peak is clipped at +60 dB so the requirement stays readable
    axes[0].set_ylim(max(lo - 10, -180), float(np.clip(hi + 10, 10, 60)))
    fig.subplots_adjust(bottom=0.17, top=0.88, wspace=0.12)
    _legend_below(fig, axes[0])
    return fig


def loop_shapes_figure(f_hz, shapes) -> Figure:
    """Singular values of S, T and L at the plant input."""
    fig = Figure(figsize=PAGE)
    fig.suptitle("Sensitivity, complementary sensitivity and return ratio at the plant input",
                 fontsize=14, weight="bold")
    axes = fig.subplots(1, 3, sharex=True)
    for ax, data, name in zip(axes, (shapes.sensitivity, shapes.complementary, shapes.loop),
                              ("S = (I - K P)^-1", "T = I - S", "L = -K P"), strict=True):
        ax.semilogx(f_hz, _db(data[:, 1:-1]), color="0.75", lw=0.8)
        ax.semilogx(f_hz, _db(data[:, 0]), label="largest singular value", **CLOSED)
        ax.semilogx(f_hz, _db(data[:, -1]), label="smallest singular value", color="#ff7f0e",
                    lw=1.4)
        ax.set_title(name, fontsize=11)
        ax.set_xlabel("frequency [Hz]")
        log_grid(ax)
    axes[0].set_ylabel("singular value [dB]")
    for ax in axes:  # an undamped open-loop mode would otherwise stretch the axes to +-300 dB
        lo, hi = ax.get_ylim()
        ax.set_ylim(max(lo, -120), min(hi, 80))
    axes[0].plot([], [], color="0.75", lw=0.8, label="other singular values")
    fig.subplots_adjust(bottom=0.17, top=0.88, wspace=0.25)
    _legend_below(fig, axes[0], 3)
    return fig


def _steps(ax, bands, values, **style):
    edges = np.concatenate([bands.lower, bands.upper[-1:]])
    ax.stairs(values / MICRO_G, edges, baseline=None, **style)


def bands_figure(prediction, limit_rms, title: str) -> Figure:
    """One-third-octave band RMS (ug) per axis as step curves, as PIMS draws them."""
    fig = Figure(figsize=PAGE)
    fig.suptitle(title, fontsize=14, weight="bold")
    axes = _grid_axes(fig, len(prediction.flotor))
    b = prediction.bands
    for ax, ax_name in zip(axes, prediction.flotor, strict=True):
        _steps(ax, b, limit_rms, label="ISS requirement", **REQ)
        _steps(ax, b, prediction.stator[ax_name], label="stator environment", **STATOR)
        _steps(ax, b, prediction.flotor_open[ax_name], label="flotor, open loop", **OPEN)
        _steps(ax, b, prediction.flotor[ax_name], label="flotor, closed loop", **CLOSED)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(f"axis {ax_name}: a.{prediction.point}.{ax_name}", fontsize=10)
        ax.set_xlabel("frequency [Hz] (band edges)")
        log_grid(ax)
    axes[0].set_ylabel("band RMS acceleration [ug]")
    fig.subplots_adjust(bottom=0.17, top=0.88, wspace=0.12)
    _legend_below(fig, axes[0])
    return fig


def pole_map_figure(poles, open_poles=None, controller_poles=None) -> Figure:
    """s-plane pole map (symlog axes: mHz umbilical modes and kHz filters on one page) and
    damping ratio versus natural frequency; open loop, closed loop and controller poles."""
    fig = Figure(figsize=PAGE)
    fig.suptitle("Pole map", fontsize=14, weight="bold")
    axes = fig.subplots(1, 2)
    sets = (("open loop (K = 0)", open_poles or [], dict(marker="o", mfc="none", color="0.5",
                                                          ls="none")),
            ("controller", controller_poles or [], dict(marker="s", mfc="none", ms=5,
                                                        color="#ff7f0e", ls="none")),
            ("closed loop", poles, dict(marker="x", color="#1f77b4", ms=8, mew=1.8, ls="none")))
    for label, ps, style in sets:
        if not ps:
            continue
        axes[0].plot([p.real for p in ps], [p.imag for p in ps], label=label, **style)
        upper = [p for p in ps if p.imag >= 0 and p.frequency_hz > 0]
        axes[1].semilogx([p.frequency_hz for p in upper], [p.damping for p in upper],
                         label=label, **style)
    axes[0].set_xscale("symlog", linthresh=1e-3)
    axes[0].set_yscale("symlog", linthresh=1e-3)
    axes[0].axvline(0, color="#d62728", lw=1.5, ls="--", label="stability boundary")
    axes[1].axhline(0, color="#d62728", lw=1.5, ls="--")
    axes[0].set_xlabel("real part [1/s] (symlog, linear below 1e-3)")
    axes[0].set_ylabel("imaginary part [rad/s] (symlog)")
    axes[0].set_title("s-plane", fontsize=11)
    axes[1].set_xlabel("natural frequency [Hz]")
    axes[1].set_ylabel("damping ratio [-]")
    axes[1].set_title("damping ratio vs natural frequency (upper half plane)", fontsize=11)
    for ax in axes:
        log_grid(ax)
    fig.subplots_adjust(bottom=0.17, top=0.88, wspace=0.25)
    _legend_below(fig, axes[0], 4)
    return fig


def _along(r, group: str):
    """(N,) of the recorded output ``group`` (e.g. ``a.E``) along the scenario axis, or None."""
    cols = [r.output(f"{group}.{a}") for a in "xyz"]
    if any(c is None for c in cols):
        return None
    return np.column_stack(cols) @ np.asarray(r.scenario.axis)


def _scenario_rows(r):
    """(motion label, motion, acceleration label, acceleration, units) of a TimeResponse."""
    axis = np.asarray(r.scenario.axis)
    k = int(np.argmax(np.abs(axis)))
    ax = "xyz"[k] if abs(axis[k]) == 1.0 else "n"
    if r.scenario.is_rotational:
        return f"y.rel_rot.{ax}", r.response, f"a.alpha.{ax}", _along(r, "a.alpha"), \
            ("rad", "rad/s^2")
    group = "x.x_a" if r.output("x.x_a.x") is not None else "y.rel_pos"
    return f"{group}.{ax}", r.response, f"a.E.{ax}", _along(r, "a.E"), ("m", "m/s^2")


def time_figure(responses) -> Figure:
    """Section-7 responses (TimeResponse of :func:`aris_ctl.analysis.section7_responses`):
    relative motion and flotor acceleration along the scenario axis, coil currents."""
    fig = Figure(figsize=PAGE)
    fig.suptitle("Closed-loop time responses (ARIS seed sec. 7 disturbances)",
                 fontsize=13, weight="bold")
    axes = fig.subplots(len(responses), 3, sharex="row", squeeze=False)
    for row, r in zip(axes, responses, strict=True):
        m_label, motion, a_label, accel, (mu, au) = _scenario_rows(r)
        for ax, label, data, unit in ((row[0], m_label, motion, mu), (row[1], a_label, accel, au)):
            if data is not None:
                ax.plot(r.time, data, lw=1.2, color="#1f77b4")
                ax.set_ylabel(f"{label}\n[{unit}]", fontsize=7)
        for k, name in enumerate(r.output_names):
            if name.startswith("u."):
                row[2].plot(r.time, r.outputs[:, k], lw=0.9)
        row[2].set_ylabel("currents [A]", fontsize=7)
        row[0].set_title(r.scenario.name.replace("_", " "), fontsize=8, loc="left",
                         weight="bold")
        for ax in row:
            ax.grid(True, alpha=0.3)
            ax.tick_params(labelsize=7)
    fig.text(0.2, 0.925, "relative motion (flotor - stator)", fontsize=9, ha="center")
    axes[0, 1].set_title("flotor inertial acceleration", fontsize=9)
    axes[0, 2].set_title("coil currents (every coil)", fontsize=9)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.subplots_adjust(left=0.08, right=0.98, top=0.9, bottom=0.07, hspace=0.45, wspace=0.3)
    return fig


def loop_margin_figure(curves, alpha_required: float, nyquist_hz: float | None = None
                       ) -> Figure:
    """Loop gain / controller gain with crossover and Nyquist, and disk size vs frequency."""
    fig = Figure(figsize=PAGE)
    fig.suptitle("Loop at the plant input: gain, roll-off and disk margin", fontsize=14,
                 weight="bold")
    top, bottom = fig.subplots(2, 1, sharex=True)
    f = curves.f_hz
    top.semilogx(f, _db(curves.loop_sigma_max), color="#1f77b4", lw=1.8,
                 label="sigma_max(L) = sigma_max(K P)")
    top.semilogx(f, _db(curves.loop_sigma_min), color="#1f77b4", lw=1.0, ls=":",
                 label="smallest nonzero sigma(L)")
    top.semilogx(f, _db(curves.controller_sigma_max), color="#ff7f0e", lw=1.4,
                 label="sigma_max(K) [A per measured unit]")
    top.axhline(0, color="0.3", lw=0.8)
    if np.isfinite(curves.crossover_hz):
        top.axvline(curves.crossover_hz, color="#2ca02c", ls="--", lw=1.2,
                    label=f"crossover {curves.crossover_hz:.3g} Hz")
    if nyquist_hz:
        for ax in (top, bottom):
            ax.axvline(nyquist_hz, color="#d62728", ls=":", lw=1.4)
        top.text(nyquist_hz, top.get_ylim()[1], " Nyquist", color="#d62728", va="top",
                 fontsize=8)
    top.set_ylabel("gain [dB]")
    top.legend(fontsize=8, loc="lower left")
    bottom.semilogx(f, curves.disk_alpha, color="#1f77b4", lw=1.8,
                    label="alpha(f) = 1 / sigma_max(S - I/2), all coils at once")
    bottom.axhline(alpha_required, **REQ, label=f"required alpha {alpha_required:.3g}")
    bottom.fill_between(f, 0, alpha_required, **REQ_FILL)
    bottom.set_ylim(0, max(2.0, 1.1 * alpha_required))
    bottom.set_ylabel("disk size alpha [-]")
    bottom.set_xlabel("frequency [Hz]")
    bottom.legend(fontsize=8, loc="lower left")
    for ax in (top, bottom):
        log_grid(ax)
    fig.subplots_adjust(left=0.08, right=0.97, top=0.91, bottom=0.08, hspace=0.12)
    return fig


def budget_runs_figure(runs, rattlespace=None, current_limit=None, labels=None) -> Figure:
    """Closed-loop scenario runs judged by requirements.time_domain, with the budget lines;
    each row is labelled with its entry of ``labels`` (default the run's scenario name)."""
    fig = Figure(figsize=PAGE)
    fig.suptitle("Closed-loop scenarios judged against the budgets (requirements.time_domain)",
                 fontsize=13, weight="bold")
    axes = fig.subplots(max(len(runs), 1), 2, squeeze=False)
    labels = [run.name for run in runs] if labels is None else list(labels)
    for row, run, label in zip(axes, runs, labels, strict=False):
        for j, ax_name in enumerate("xyz"):
            row[0].plot(run.time, run.displacement[:, j] * 1e3, lw=1.1,
                        label=f"rel_pos.{ax_name}")
        for j, coil in enumerate(run.coil_names):
            row[1].plot(run.time, run.currents[:, j], lw=0.8,
                        label=from_ct(coil) if j < 8 else None)
        for ax, limit, scale in ((row[0], rattlespace, 1e3), (row[1], current_limit, 1.0)):
            if limit is not None:
                for sign in (1, -1):
                    ax.axhline(sign * limit * scale, **REQ)
            ax.grid(True, alpha=0.3)
            ax.tick_params(labelsize=7)
        row[0].set_ylabel(f"{label}\nrel. displacement [mm]", fontsize=8)
        row[1].set_ylabel("coil current [A]", fontsize=8)
        sat = "" if run.saturated_fraction is None else \
            f", at the limit {100 * run.saturated_fraction:.2g} % of samples"
        coil = from_ct(run.peak_current_coil)
        row[1].set_title(f"peak {run.peak_current:.3g} A ({coil}){sat}", fontsize=8, loc="left")
        row[0].set_title(f"peak {run.peak_displacement * 1e3:.3g} mm", fontsize=8, loc="left")
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    axes[0, 0].legend(fontsize=7, loc="upper right")
    axes[0, 1].legend(fontsize=6, loc="upper right", ncol=2)
    fig.subplots_adjust(left=0.08, right=0.98, top=0.9, bottom=0.08, hspace=0.45, wspace=0.25)
    return fig


def loci_figure(loci, alpha_required: float) -> Figure:
    """Characteristic loci of L = -K P with -1, the unit circle and the required disk.

    Drawn on a log-polar map (radius log10|lambda| + 3, clipped at 1e-3) so that loop gains of
    1e4 and the neighbourhood of -1 are readable on one page.
    """
    fig = Figure(figsize=PAGE)
    fig.suptitle("Characteristic loci of L = -K P (generalized Nyquist), log-polar radius",
                 fontsize=13, weight="bold")
    ax = fig.add_subplot(1, 1, 1, aspect="equal")

    def warp(z):
        r = np.log10(np.maximum(np.abs(z), 1e-3)) + 3.0
        return r * np.cos(np.angle(z)), r * np.sin(np.angle(z))

    # eigenvalues are not tracked across frequency (their order is arbitrary), so the loci
    # are drawn as points, not joined
    x, y = warp(loci.ravel())
    ax.plot(x, y, ".", ms=1.6, color="#1f77b4", label="loci (w > 0)")
    xc, yc = warp(np.conj(loci.ravel()))
    ax.plot(xc, yc, ".", ms=1.0, color="#1f77b4", alpha=0.3, label="mirror (w < 0)")
    th = np.linspace(0, 2 * np.pi, 400)
    ux, uy = warp(np.exp(1j * th))
    ax.plot(ux, uy, color="0.4", lw=1.0, ls=":", label="|lambda| = 1")
    # the skew-0 disk of size alpha excludes the real interval [-(2+a)/(2-a), -(2-a)/(2+a)]
    a = alpha_required
    lo, hi = -(2 + a) / (2 - a), -(2 - a) / (2 + a)
    c, r = (lo + hi) / 2, (hi - lo) / 2
    dx, dy = warp(c + r * np.exp(1j * th))
    ax.fill(dx, dy, **REQ_FILL)
    ax.plot(dx, dy, **{**REQ, "lw": 1.6}, label=f"excluded disk (alpha {a:.3g})")
    mx, my = warp(np.array([-1.0 + 0j]))
    ax.plot(mx, my, "r+", ms=14, mew=2, label="-1")
    ax.set_xlabel("(log10|lambda| + 3) cos(arg lambda)")
    ax.set_ylabel("(log10|lambda| + 3) sin(arg lambda)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    fig.subplots_adjust(left=0.08, right=0.78, top=0.9, bottom=0.08)
    return fig


def compare_figure(designs, limit_db=None) -> Figure:
    """Overlay of several designs: translational transmissibility per axis and disk size.

    ``designs``: list of (label, f_hz, {axis: closed-loop transfer}, LoopCurves).
    """
    fig = Figure(figsize=PAGE)
    fig.suptitle("Designs compared: transmissibility a.E / a_in and simultaneous input disk",
                 fontsize=13, weight="bold")
    axes = fig.subplots(2, 3, squeeze=False)
    colors = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd"]
    for (label, f_hz, resp, curves), color in zip(designs, colors, strict=False):
        for ax, axis in zip(axes[0], "xyz", strict=True):
            if axis in resp:
                ax.semilogx(f_hz, _db(resp[axis]), color=color, lw=1.5, label=label)
        axes[1, 0].semilogx(curves.f_hz, curves.disk_alpha, color=color, lw=1.5, label=label)
        axes[1, 1].semilogx(curves.f_hz, _db(curves.loop_sigma_max), color=color, lw=1.5,
                            label=label)
    for ax, axis in zip(axes[0], "xyz", strict=True):
        if limit_db is not None:
            ax.semilogx(designs[0][1], limit_db, **REQ, label="isolation requirement")
        ax.set_title(f"axis {axis}", fontsize=9)
        ax.set_ylabel("|a.E / a_in| [dB]", fontsize=8)
    axes[1, 0].set_ylim(0, 2)
    axes[1, 0].set_ylabel("disk size alpha [-]", fontsize=8)
    axes[1, 1].set_ylabel("sigma_max(K P) [dB]", fontsize=8)
    axes[1, 1].axhline(0, color="0.3", lw=0.8)
    axes[1, 2].set_visible(False)
    for ax in list(axes[0]) + [axes[1, 0], axes[1, 1]]:
        log_grid(ax)
        ax.tick_params(labelsize=7)
        ax.set_xlabel("frequency [Hz]", fontsize=8)
    axes[0, 0].legend(fontsize=7)
    fig.subplots_adjust(left=0.07, right=0.98, top=0.9, bottom=0.08, hspace=0.35, wspace=0.3)
    return fig
