"""The isolation report: a multi-page vector PDF, one PNG per figure and ``summary.json``.

``write_report(config, model, controller, controller_meta, out_pdf, png_dir)`` runs the
analysis (:func:`aris_ctl.analysis.check.analyze`), judges it
(:func:`~aris_ctl.analysis.check.evaluate`), draws it (:mod:`.figures`) and publishes the
files as one set (:func:`aris_ctl.core.fileset.publish_set`: written beside their targets, renamed
together, with a ``manifest.json`` in the PNG folder).

References
----------
.. [1] Calhoun & Hampton, AIAA 2002-5020 (isolation requirement).
.. [2] SSP 41000 / PIMS (ISS vibratory requirement, one-third-octave step plots).
.. [3] Rupert, Hampton, Beech, ARIS Kane's model Part Three (seed), sec. 7 (time responses).
"""

from __future__ import annotations

import datetime as _dt
import importlib.metadata as md
import json
import platform
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..analysis.check import analyze, evaluate
from ..analysis.judges import db_margin, split_listed
from ..analysis.margins import pole_table
from ..analysis.timeresp import section7_responses
from ..analysis.verdict import Analysis, CheckResult
from ..core.fileset import publish_set
from ..core.io import _json_default, safe_filename
from ..core.signals import from_ct
from ..core.version import __version__
from . import figures as F
from .pages import PageWriter
from .tables import table_page

DEPENDENCIES = ("control", "slycot", "scipy", "numpy", "matplotlib", "pypdfium2", "pydantic",
                "pint")


@dataclass
class ReportResult:
    """What :func:`write_report` wrote and what it found."""

    pdf: Path
    pngs: list[Path]
    summary_json: Path
    sections: list[str]
    check: CheckResult
    summary: dict = field(default_factory=dict)


def versions() -> dict[str, str]:
    out = {"aris-ctl": __version__, "python": platform.python_version()}
    for name in DEPENDENCIES:
        try:
            out[name] = md.version(name)
        except md.PackageNotFoundError:
            out[name] = "not installed"
    return out


def _config_info(config) -> dict:
    meta = getattr(config, "_meta", None) or {}
    return {"name": getattr(config, "name", "") or "(unnamed)",
            "system": getattr(config, "system", ""), "source": meta.get("source", ""),
            "sha256": meta.get("sha256", "") or "(not loaded from a file)"}


def _fmt(v, spec=".4g") -> str:
    if v is None:
        return "-"
    if isinstance(v, float) and not np.isfinite(v):
        return "inf" if v > 0 else ("-inf" if v < 0 else "nan")
    return format(v, spec) if isinstance(v, (int, float)) else str(v)


def title_page(info: dict, vers: dict, date: str, ok: bool):
    lines = [f"configuration   {info['name']}  ({info['system']})",
             f"file            {info['source']}", f"SHA-256         {info['sha256']}",
             f"date (UTC)      {date}", f"verdict         {'PASS' if ok else 'FAIL'}", "",
             "versions"] + [f"  {k:<12} {v}" for k, v in vers.items()]
    return F.text_page("aris-ctl isolation report", lines)


def model_page(a: Analysis):
    m = a.model
    groups: dict[str, list[str]] = {}
    for n in list(m.input_labels) + list(m.output_labels):
        groups.setdefault(n.split(":")[0], []).append(from_ct(n))
    modes = [p for p in pole_table(a.opened) if p.imag >= 0]
    lines = [f"states {m.nstates}, inputs {m.ninputs}, outputs {m.noutputs}", ""]
    for g, names in groups.items():
        shown = ", ".join(names[:9]) + (f", ... ({len(names)})" if len(names) > 9 else "")
        line = f"{g:>2}: {shown}"
        lines.append(line if len(line) <= 108 else line[:96] + f" ... ({len(names)})")
    lines += ["", "open-loop modes (K = 0):  f [Hz]      damping    real [1/s]"]
    lines += [f"  {p.frequency_hz:24.5g} {p.damping + 0.0:10.4f} {p.real + 0.0:13.4g}"
              for p in modes[:18]]
    if len(modes) > 18:
        lines.append(f"  ... {len(modes) - 18} more")
    return F.text_page("Model summary", lines)


def _yaml_lines(data, limit: int = 34) -> list[str]:
    """A mapping as indented YAML lines for a text page, cut at ``limit`` lines."""
    import yaml

    text = yaml.safe_dump(json.loads(json.dumps(data, default=_json_default)),
                          default_flow_style=None, sort_keys=False, width=110)
    rows = ["  " + r for r in text.splitlines()]
    return rows[:limit] + ([f"  ... {len(rows) - limit} more lines"] if len(rows) > limit else [])


def design_page(a: Analysis, meta: dict | None):
    meta = dict(meta or {})
    keys = ("method", "h2_norm", "hinf_norm", "gamma", "controller_order", "closed_loop_stable",
            "max_real_pole", "solve_seconds")
    lines = [f"controller: {a.controller.nstates} states, inputs "
             f"{', '.join(from_ct(n) for n in a.controller.input_labels[:6])}"
             f"{' ...' if a.controller.ninputs > 6 else ''}", ""]
    lines += [f"{k:<20} {_fmt(meta.get(k))}" for k in keys if k in meta]
    for k in ("weights", "design"):
        if k in meta:
            # the weights only (performance, disturbances, noise): what shaped this design
            shown = {key: v for key, v in meta[k].items()
                     if key in ("performance", "disturbances", "noise", "measurements")} \
                if isinstance(meta[k], dict) else meta[k]
            lines += ["", "weights (the config's design: section):"] + _yaml_lines(shown, 22)
    rest = [k for k in meta if k not in keys + ("weights", "design", "versions")]
    lines += ["", "other meta keys: " + (", ".join(rest) if rest else "(none)")]
    if not meta:
        lines += ["(no controller meta given)"]
    return F.text_page("Design summary", lines)


def budgets_page(a: Analysis, result: CheckResult):
    by_name = {r.name: r for r in result.requirements + result.info}
    rows, status = [], []
    b = a.budgets
    for it in b.displacement + b.current + b.acceleration:
        r = by_name.get(f"budget.{it.name}")
        judged = r is not None and r.judged
        rows.append([it.name, it.unit, _fmt(it.rms), _fmt(it.peak),
                     _fmt(r.limit) if judged else "not configured",
                     _fmt(r.worst_margin_db, ".2f") if judged else "-",
                     ("PASS" if r.passed else "FAIL") if judged else "info"])
        status.append(r.passed if judged else None)
    for row, ok in _point_table_rows(a):
        rows.append(row)
        status.append(ok)
    note = (f"RMS over {b.f_range_hz[0]:g}-{b.f_range_hz[1]:g} Hz of the stator environment "
            f"({a.environment.source}); peak = {b.sigma:g} sigma; rel_disp.<point>.<axis>: "
            "d + theta x (r_P - r_pos) at the named flotor points (budget.rel_disp_points).")
    header = ["budget", "unit", "RMS", f"{b.sigma:g} sigma", "limit", "margin [dB]", "verdict"]
    return table_page("Budgets: relative displacement, coil currents, flotor acceleration",
                        header, rows, status, note)


def _point_table_rows(a: Analysis) -> list[tuple[list[str], bool | None]]:
    """A budgets-table row per named flotor point and axis: judged against the rattlespace
    when requirements.budgets lists the point (all by default), else info."""
    req, out = a.requirements.budgets, []
    names = list(dict.fromkeys(it.name.split(".")[1] for it in a.budgets.points))
    listed = split_listed(names, req.points)[0]
    for it in a.budgets.points:
        judged = req.rattlespace is not None and it.name.split(".")[1] in listed
        margin = db_margin(req.rattlespace, it.peak) if req.rattlespace is not None else None
        out.append(([it.name, it.unit, _fmt(it.rms), _fmt(it.peak),
                     _fmt(req.rattlespace) if req.rattlespace is not None else "not configured",
                     _fmt(margin, ".2f") if margin is not None else "-",
                     ("PASS" if margin >= 0 else "FAIL") if judged else "info"],
                    bool(margin >= 0) if judged else None))
    return out


def margins_page(a: Analysis):
    m = a.margins

    def at(hz):   # no crossover, no frequency
        return _fmt(hz, ".3g") if hz is not None and np.isfinite(hz) else "-"

    rows = [[from_ct(lm.channel), _fmt(lm.gain_margin_db, ".2f"),
             at(lm.gain_margin_hz), _fmt(lm.phase_margin_deg, ".1f"),
             at(lm.phase_margin_hz), _fmt(lm.disk_alpha, ".3f"),
             _fmt(lm.disk_gain_margin_db, ".2f"), _fmt(lm.disk_phase_margin_deg, ".1f")]
            for lm in m.loops]
    rows.append(["all inputs at once (full block)", "-", "-", "-", "-",
                 _fmt(m.multiloop_disk_alpha, ".3f"), _fmt(m.multiloop_disk_gain_margin_db, ".2f"),
                 _fmt(m.multiloop_disk_phase_margin_deg, ".1f")])
    sd = a.robust.sampled_disk if a.robust is not None else None
    if sd is not None:  # a continuous design: the same disk with its flight loop's lag inside
        rows.append([f"all inputs, sampled at {a.robust.sampled.sample_rate_hz:g} Hz", "-",
                     "-", "-", "-", _fmt(sd.alpha, ".3f"), _fmt(sd.gain_margin_db, ".2f"),
                     _fmt(sd.phase_margin_deg, ".1f")])
    header = ["plant input", "GM [dB]", "GM at [Hz]", "PM [deg]", "PM at [Hz]", "disk alpha",
              "disk GM [dB]", "disk PM [deg]"]
    note = ("Loop-at-a-time at the plant input, other loops closed; GM < 0 dB is a lower gain "
            "margin; GM inf: no phase crossover, PM inf: no gain crossover. Disk margins "
            "balanced (skew 0), Seiler et al. 2020; the all-input row is 1/||S - I/2||_inf "
            "(exact peak), a lower bound on the diagonal multiloop margin; the sampled row: the "
            "same on the loop at the controller rate (delay + hold inside). "
            f"Max real pole {m.max_real_pole:.4g} 1/s.")
    return table_page("Stability margins at the plant input", header, rows, None, note)


def robust_margins_page(a: Analysis, result: CheckResult):
    """Every judged margin requirement, the output loops and any loosening (in red)."""
    rows, status = [], []
    for r in result.requirements + result.info:
        if not r.name.startswith("margins."):
            continue
        judged = r.judged
        rows.append([r.name, "PASS" if r.passed and judged else "FAIL" if judged else "info",
                     r.where])
        status.append(r.passed if judged else None)
        if "LOOSENED" in r.detail:
            rows.append([r.name, "LOOSENED", r.detail])
            status.append(False)
    if a.robust is not None:
        for name, gm, f_gm, pm, f_pm in a.robust.output_loops:
            gm_text = f"GM {gm:.3g} dB at {f_gm:.3g} Hz" if np.isfinite(gm) else \
                "GM none (no phase crossover)"
            pm_text = f"PM {pm:.3g} deg at {f_pm:.3g} Hz" if np.isfinite(pm) else \
                "PM none (no gain crossover)"
            rows.append([f"output loop {from_ct(name)}", "-", f"{gm_text}, {pm_text}"])
            status.append(None)
    spec = a.robust.controller if a.robust is not None else None
    note = "" if spec is None else (
        f"controller: {spec.sample_rate_hz:g} Hz, delay {spec.delay_s * 1e3:.3g} ms, "
        f"{spec.discretization}; loop-at-a-time rows break one loop with the others closed "
        "(GM < 0 dB is a lower margin). Sources: " + a.requirements.margins.source)
    return table_page("Robustness margins (judged by default)", ["requirement", "verdict",
                        "value"], rows, status, note)


def passfail_page(result: CheckResult):
    rows = [[r.name, "PASS" if r.passed else "FAIL", _fmt(r.worst_margin_db, ".2f"),
             r.where] for r in result.requirements]
    rows += [[r.name, "info" if r.passed else "info: over", "-", f"{r.where} ({r.source})"]
             for r in result.info]   # "over": beyond its limit, reported but not judged
    status = [r.passed for r in result.requirements] + [None] * len(result.info)
    verdict = "PASS" if result.ok else "FAIL"
    return table_page(f"Requirements: pass/fail (overall {verdict})",
                        ["requirement", "verdict", "worst margin [dB]", "where"], rows, status,
                        "Margin = limit over value in dB; negative fails. "
                        "Sources: see summary.json.")


def _time_responses(config, a: Analysis):
    if getattr(config, "flotor", None) is None:
        return None
    return section7_responses(a.closed, config)  # the config's scenarios, else the TM's


# every page a report can have, in report order; the optional ones are drawn for some designs
# only (page_plan): so the PNG names a report may write are known before any analysis
PAGE_ORDER = ("title", "model summary", "design summary", "mixed trade-off",
              "transmissibility translational", "transmissibility rotational", "compliance",
              "loop shapes", "one-third-octave bands", "budgets", "margins",
              "robustness margins", "loop gain and disk margin", "characteristic loci",
              "pole map", "time responses", "closed-loop budgets", "designs compared",
              "pass/fail")
OPTIONAL_PAGES = ("mixed trade-off", "transmissibility rotational", "closed-loop budgets",
                  "designs compared")


def possible_png_names() -> set[str]:
    """Every ``NN_<section>.png`` name a report may write, whichever optional pages it has
    (checked against the inputs before the analysis: the page numbers depend on it)."""
    import itertools

    names = set()
    for n in range(len(OPTIONAL_PAGES) + 1):
        for present in itertools.combinations(OPTIONAL_PAGES, n):
            pages = [p for p in PAGE_ORDER if p not in OPTIONAL_PAGES or p in present]
            names.update(f"{i:02d}_{_slug(p)}.png" for i, p in enumerate(pages, start=1))
    return names


def _check_plan(names: list[str]) -> None:
    """The pages are PAGE_ORDER less some optional ones, so their PNG names are among
    :func:`possible_png_names`, which were checked against the inputs (a page added to
    page_plan alone would escape that check)."""
    mandatory = set(PAGE_ORDER) - set(OPTIONAL_PAGES)
    if names != [p for p in PAGE_ORDER if p in names] or not mandatory <= set(names):
        raise RuntimeError(f"report pages {names} do not follow PAGE_ORDER")


def page_plan(config, a: Analysis, result: CheckResult, meta: dict | None, date: str,
              compare=(), tradeoff: dict | None = None) -> list[tuple[str, object]]:
    """(section name, a function drawing that page's Figure) for every page, in report
    order: the names (the PNG names) are known before any page is drawn, and each page can
    be drawn -- and handed on -- as soon as it is made."""
    f = a.freq
    trans = [r for r in f.transmissibility if not r.name.startswith("r")]
    rot = [r for r in f.transmissibility if r.name.startswith("r")]
    iso = a.requirements.isolation
    iss = a.requirements.iss_vibratory
    plan = [("title", lambda: title_page(_config_info(config), versions(), date, result.ok)),
            ("model summary", lambda: model_page(a)),
            ("design summary", lambda: design_page(a, meta))]
    if tradeoff is not None:
        plan.append(("mixed trade-off", lambda: tradeoff_page(tradeoff)))
    plan.append(("transmissibility translational", lambda: F.transmissibility_figure(
        f.f_hz, trans, iso.limit_db(f.f_hz) if iso.enabled else None,
        f"Translational transmissibility a.{f.point} / a_in (stator)",
        req_label=f"isolation requirement ({iso.slope_db_per_decade:.0f} dB/decade, "
                  "AIAA 2002-5020)")))
    if rot:
        plan.append(("transmissibility rotational", lambda: F.transmissibility_figure(
            f.f_hz, rot, None, "Rotational transmissibility alpha_flotor / alpha_in (stator)")))
    plan += [("compliance", lambda: F.transmissibility_figure(
                 f.f_hz, f.compliance, None, "Direct-disturbance compliance: flotor "
                 "acceleration / (F_D/m, J^-1 M_D)", ylabel="compliance [dB]")),
             ("loop shapes", lambda: F.loop_shapes_figure(f.f_hz, f.loop)),
             ("one-third-octave bands", lambda: F.bands_figure(
                 a.bands, iss.limit_rms(a.bands.bands.center),
                 f"One-third-octave band RMS vs the ISS vibratory requirement "
                 f"({iss.level_ug:g} ug level, base-{iss.band_base} bands)")),
             ("budgets", lambda: budgets_page(a, result)), ("margins", lambda: margins_page(a)),
             ("robustness margins", lambda: robust_margins_page(a, result)),
             ("loop gain and disk margin", lambda: _loop_figure(a)),
             ("characteristic loci", lambda: _loci_figure(a)),
             ("pole map", lambda: F.pole_map_figure(a.margins.poles, pole_table(a.opened),
                                                    pole_table(a.controller))),
             ("time responses", lambda: _time_page(config, a))]
    if a.runs:
        b = a.requirements.budgets
        plan.append(("closed-loop budgets", lambda: F.budget_runs_figure(
            a.runs, b.rattlespace, b.current_limit)))
    if compare:
        label = (meta or {}).get("method", "this design")
        plan.append(("designs compared", lambda: compare_page(a, list(compare), label)))
    plan.append(("pass/fail", lambda: passfail_page(result)))
    return plan


def _time_page(config, a: Analysis):
    responses = _time_responses(config, a)
    if responses is None:
        return F.text_page("Time responses", [
            "not computed: the config has no flotor mass/inertia"])
    return F.time_figure(responses)


def tradeoff_page(data: dict):
    """The mixed H2/H-infinity trade-off: the curve (if one was given), both lower bounds and
    this design's point, with the numbers that place it between them."""
    from .tradeoffplot import tradeoff_figure

    info, design, rows = data["info"], data["design"], data["rows"]
    fig = tradeoff_figure(rows, info, design, size=F.PAGE,
                          title="Mixed H2/H-infinity trade-off (design plant channels)")
    lines = [f"H2 optimum {info['h2_optimum']:.6g}; H-inf optimum "
             f"{_fmt(info.get('hinf_optimum'))}; the H2 design's H-inf "
             f"{info['hinf_of_h2_design']:.6g}"]
    if design is not None:
        lines.append(f"this design: H2 {design['h2_norm']:.6g} "
                     f"(+{100 * (design['h2_norm'] / info['h2_optimum'] - 1):.3g} % over the "
                     f"optimum), H-inf {design['hinf_norm']:.6g}")
    lines.append(f"curve: {sum(np.isfinite(r['youla_h2']) for r in rows)} verified of "
                 f"{len(rows)} points" if rows else
                 "no curve given: 'aris-ctl tradeoff CONFIG -o curve.csv', then "
                 "'aris-ctl report ... --tradeoff curve.csv'")
    fig.subplots_adjust(bottom=0.2)
    fig.text(0.06, 0.03, "\n".join(lines), fontsize=9, family="monospace", va="bottom")
    return fig


def _required_alpha(a: Analysis) -> float:
    req = a.requirements.margins
    gm = 10 ** ((req.disk_gain_db or 0.0) / 20)
    return max(2 * (gm - 1) / (gm + 1), 2 * np.tan(np.radians(req.disk_phase_deg or 0.0) / 2))


def _loci_figure(a: Analysis):
    from ..analysis.robust_margins import characteristic_loci

    loci = characteristic_loci(a.model, a.controller, np.logspace(-5, 4, 1500))
    return F.loci_figure(loci, _required_alpha(a))


def compare_page(a: Analysis, others: list[tuple[str, object]], label: str):
    """Overlay of this design and ``others`` ((label, controller) pairs) on one page."""
    from ..analysis.closed_loop import close_loop
    from ..analysis.freqresp import response
    from ..analysis.robust_margins import loop_curves

    f = a.freq.f_hz
    designs = []
    for name, k in [(label, a.controller)] + list(others):
        cl = close_loop(a.model, k)
        resp = {ax: response(cl, [f"a:{a.freq.point}:{ax}"], [f"w:a_in:{ax}"], f)[:, 0, 0]
                for ax in "xyz" if f"a:{a.freq.point}:{ax}" in cl.output_labels}
        designs.append((name, f, resp, loop_curves(a.model, k, np.logspace(-4, 3.3, 500))))
    iso = a.requirements.isolation
    return F.compare_figure(designs, iso.limit_db(f) if iso.enabled else None)


def _loop_figure(a: Analysis):
    from ..analysis.robust_margins import loop_curves

    alpha = _required_alpha(a)
    top = max(1e3, 2 * a.robust.controller.sample_rate_hz) if a.robust is not None else 1e3
    curves = loop_curves(a.model, a.controller, np.logspace(-4, np.log10(top), 700))
    nyq = a.robust.controller.sample_rate_hz / 2 if a.robust is not None else None
    return F.loop_margin_figure(curves, alpha, nyq)


def summary_dict(config, a: Analysis, result: CheckResult, date: str) -> dict:
    """Every number of the pass/fail table plus budgets, margins and provenance."""
    out = {"config": _config_info(config), "date": date, "versions": versions(),
           **result.to_dict()}
    out["budgets"] = {it.name: {"rms": it.rms, "peak": it.peak, "unit": it.unit}
                      for it in a.budgets.displacement + a.budgets.current
                      + a.budgets.acceleration}
    out["margins"] = [{k: (None if isinstance(v, float) and not np.isfinite(v) else v)
                       for k, v in vars(lm).items()} for lm in a.margins.loops]
    out["environment_source"] = a.environment.source
    return out


def _slug(name: str) -> str:
    """A section name as a file name: every non-alphanumeric character becomes ``_``."""
    return safe_filename("".join(c if c.isalnum() else "_" for c in name))


def write_report(config, model, controller, controller_meta: dict | None, out_pdf,
                 png_dir=None, summary_json=None, png_dpi: int = 110,
                 compare=(), tradeoff: dict | None = None, jobs: int = 1,
                 inputs=()) -> ReportResult:
    """Analyse, judge and draw one design; write the PDF, PNGs and ``summary.json``.

    Parameters
    ----------
    config : MimConfig or ArisConfig
        Supplies the name, SHA-256, flotor mass/inertia (time responses), requirements and
        ``disturbances.environment``.
    model, controller : control.StateSpace or dict (``aris_ctl.core.io.load_npz`` output)
    controller_meta : dict or None
        The controller file's ``meta`` (method, norms, weights) for the design summary.
    out_pdf : path
    png_dir : path, optional
        One ``NN_<section>.png`` per page; default ``<out_pdf without suffix>_png/``.
    summary_json : path, optional
        Default ``<png_dir>/summary.json``.
    compare : sequence of (label, controller)
        Other designs of the same model, overlaid on a "designs compared" page.
    tradeoff : dict, optional
        ``rows``, ``info`` (bounds) and ``design`` of the mixed trade-off page
        (:func:`aris_ctl.app.curves.tradeoff_page_data`); no page when None.
    jobs : int
        Processes that draw the pages (:class:`~.pages.PageWriter`): this one and
        ``jobs - 1`` helpers, started before the analysis so that their start-up overlaps it.
        The pages are the same for every ``jobs``.
    inputs : iterable of (label, path)
        The files the report was made from: never overwritten nor removed by the set.

    Returns
    -------
    ReportResult
    """
    with PageWriter(jobs) as writer:
        return _write_report(writer, config, model, controller, controller_meta, out_pdf,
                             png_dir, summary_json, png_dpi, compare, tradeoff, inputs)


def _write_report(writer: PageWriter, config, model, controller, controller_meta, out_pdf,
                  png_dir, summary_json, png_dpi, compare, tradeoff, inputs) -> ReportResult:
    out_pdf = Path(out_pdf)
    png_dir = Path(png_dir) if png_dir else out_pdf.with_name(out_pdf.stem + "_png")
    summary_path = Path(summary_json) if summary_json else png_dir / "summary.json"
    date = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC")
    a = analyze(config, model, controller)
    result = evaluate(a)
    plan = page_plan(config, a, result, controller_meta, date, compare, tradeoff)
    _check_plan([name for name, _ in plan])
    pngs = [png_dir / f"{i:02d}_{_slug(name)}.png" for i, (name, _) in
            enumerate(plan, start=1)]
    summary = summary_dict(config, a, result, date)
    info = {"config_name": _config_info(config)["name"],
            "config_sha256": _config_info(config)["sha256"], "date": date}
    # one set: PDF, PNGs and summary.json appear together (manifest in the PNG folder)
    with publish_set([out_pdf, *pngs, summary_path], png_dir / "manifest.json", info,
                     "report", inputs, "--png-dir") as files:
        writer.write((make() for _, make in plan), files.stage(out_pdf),
                     [files.stage(p) for p in pngs], png_dpi,
                     {"Title": f"aris-ctl isolation report: {info['config_name']}",
                      "Creator": f"aris-ctl {__version__}"})
        with open(files.stage(summary_path), "w") as handle:
            json.dump(summary, handle, indent=2, default=_json_default)
    return ReportResult(out_pdf, pngs, summary_path, [n for n, _ in plan], result, summary)
