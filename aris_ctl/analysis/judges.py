"""The judges of ``check``: each turns one part of an :class:`~.check.Analysis` into
:class:`~.verdict.RequirementResult` rows (pure functions of the analysis, nothing computed
twice).

References
----------
.. [1] Calhoun & Hampton, AIAA 2002-5020 (isolation requirement).
.. [2] SSP 41000 / PIMS (ISS vibratory requirement); IEC 61260-1 (bands).
"""

from __future__ import annotations

import numpy as np

from ..core.errors import ConfigError
from ..core.signals import from_ct
from .verdict import Analysis, RequirementResult

# result name prefix -> the requirements section whose ``loosened_keys`` the row is judged by
_SECTIONS = {"isolation.": "isolation", "iss_vibratory.": "iss_vibratory",
             "budget.": "budgets", "margins.": "margins", "time_domain.": "time_domain"}


def mark_loosened(requirements, results: list[RequirementResult]) -> None:
    """Say LOOSENED on every row of a requirement the config weakened (``loosened: true``):
    the one marking of check's rows and of a study's light gate."""
    for prefix, section in _SECTIONS.items():
        keys = getattr(requirements, section).loosened_keys()
        if not keys:
            continue
        note = f"LOOSENED by the config: requirements.{section}: {', '.join(keys)}"
        for item in results:
            if item.name.startswith(prefix):
                item.detail = (item.detail + "; " if item.detail else "") + note


def judge_robustness(a: Analysis) -> list[RequirementResult]:
    """The proven robust-stability margin 1/mu_upper against the required one.

    Required but not analysed (a discrete controller: the mu analysis is of the continuous
    loop; or an unstable nominal loop) is a failed row saying why, never a silent pass.
    """
    need, mu = a.requirements.robustness.margin, a.mu
    if mu is None:
        if not a.requirements.robustness.stability:
            return []
        why = ("not proven for a discrete controller: the mu analysis is of the continuous "
               "loop (judge the continuous controller it was sampled from)"
               if a.sampled is not None else "not analysed: the nominal loop is unstable")
        return [RequirementResult("robustness.stability", False, None, why, None, need,
                                  "x ranges", "requirements.robustness")]
    return [RequirementResult(
        "robustness.stability", bool(mu.margin_lower >= need),
        float(20 * np.log10(max(mu.margin_lower, 1e-300) / need)),
        f"mu upper {mu.mu_upper_peak:.4g} at {mu.frequency_hz:.4g} Hz (lower "
        f"{mu.mu_lower_peak:.4g}): stable for at least {mu.margin_lower:.4g} x the "
        f"uncertainty ranges, at most {mu.margin_upper:.4g}", float(mu.margin_lower), need,
        "x ranges", "requirements.robustness (mu upper bound, D-G scalings)")]


def _require_axes(key: str, point: str, found, axes: list[str]) -> None:
    """Every configured axis has its response: a requirement is judged or refused, never
    left out (check must not pass on fewer requirements than the config asks for).

    Raises
    ------
    ConfigError
        At ``requirements.<key>.point`` naming the missing signal pair.
    """
    missing = [ax for ax in axes if ax not in found]
    if missing:
        ax = missing[0]
        raise ConfigError(f"requirements.{key}.point", f"cannot judge {key}.{ax}: the closed "
                          f"loop has no output a.{point}.{ax} or no input w.a_in.{ax} (the "
                          "model must have both)", point)


def judge_isolation(a: Analysis) -> list[RequirementResult]:
    req = a.requirements.isolation
    _require_axes("isolation", req.point, {r.name for r in a.freq.transmissibility}, req.axes)
    limit = req.limit_db(a.freq.f_hz)
    ok = np.isfinite(limit)
    if not ok.any():
        raise ConfigError("requirements.isolation", f"no frequency of the analysis grid "
                          f"({a.freq.f_hz.min():.4g}-{a.freq.f_hz.max():.4g} Hz) lies between "
                          "corner and f_max: nothing to judge")
    out = []
    for resp in a.freq.transmissibility:
        if resp.name not in req.axes:
            continue
        # the row norm: stator motion in any direction, not only along this axis (a
        # controller coupling stator y into flotor z passed on the diagonal alone)
        t_db = resp.db(resp.closed if resp.closed_row is None else resp.closed_row)[ok]
        margin = limit[ok] - t_db
        j = int(np.argmin(margin))
        f = a.freq.f_hz[ok][j]
        out.append(RequirementResult(
            f"isolation.{resp.name}", bool(margin[j] >= req.margin_db), float(margin[j]),
            f"axis {resp.name} at {f:.4g} Hz: |T| = {t_db[j]:.2f} dB (worst stator "
            f"direction), limit {limit[ok][j] + 0.0:.2f} dB", float(t_db[j]),
            float(limit[ok][j]), "dB", req.source))
    return out


def judge_iss(a: Analysis) -> list[RequirementResult]:
    req, bp = a.requirements.iss_vibratory, a.bands
    _require_axes("iss_vibratory", req.point, set(bp.flotor), req.axes)
    limit = req.limit_rms(bp.bands.center)
    out = []
    for ax, flotor in bp.flotor.items():
        if ax not in req.axes:
            continue
        margin = 20 * np.log10(limit / np.maximum(flotor, 1e-300))
        j = int(np.argmin(margin))
        ug = 1e6 / 9.80665
        out.append(RequirementResult(
            f"iss_vibratory.{ax}", bool(margin[j] >= req.margin_db), float(margin[j]),
            f"axis {ax}, band {bp.bands.nominal[j]} Hz: {flotor[j] * ug:.4g} ug RMS, "
            f"limit {limit[j] * ug:.4g} ug", float(flotor[j] * ug), float(limit[j] * ug),
            "ug", req.source + f"; environment: {bp.source}"))
    return out


def judge_budgets(a: Analysis) -> tuple[list[RequirementResult], list[RequirementResult]]:
    req, b = a.requirements.budgets, a.budgets
    judged, info = [], []
    groups = ((b.displacement, req.rattlespace, "rattlespace"),
              (b.current, req.current_limit, "current limit"))
    for items, limit, what in groups:
        for it in items:
            where = (f"{it.name}: RMS {it.rms:.4g} {it.unit}, "
                     f"{b.sigma:g} sigma {it.peak:.4g} {it.unit}")
            if limit is None:
                info.append(RequirementResult(f"budget.{it.name}", True, None, where, it.peak,
                                              None, it.unit, f"no {what} configured", False))
                continue
            margin = db_margin(limit, it.peak)
            judged.append(RequirementResult(
                f"budget.{it.name}", bool(margin >= 0), margin,
                where + f", {what} {limit:.4g} {it.unit}", it.peak, limit, it.unit,
                f"requirements.budgets ({what})"))
    rows = _point_budget_rows(b, req.rattlespace, req.points)
    return judged + [r for r in rows if r.judged], info + [r for r in rows if not r.judged]


def _point_budget_rows(b, limit, listed: list[str] | None) -> list[RequirementResult]:
    """The sigma relative displacement of the named flotor points per axis against the
    rattlespace: the worst ``listed`` point judged (every one by default: a rotating rack
    moves its top most), the others reported."""
    if limit is None:
        return []
    rows = []
    for ax in ("x", "y", "z"):
        peaks = {it.name.split(".")[1]: it.peak for it in b.points if it.name.endswith(f".{ax}")}
        rows += _listed_point_rows(
            f"budget.rel_disp_points.{ax}", peaks, listed, limit,
            f"{b.sigma:g} sigma relative displacement", "rattlespace",
            "requirements.budgets (rattlespace at the flotor points)", "budgets")
    return rows


def _listed_point_rows(name, peaks: dict[str, float], listed: list[str] | None, limit,
                       what: str, limit_name: str, source: str,
                       section: str) -> list[RequirementResult]:
    """A judged row for the worst of the ``listed`` points (all when None) and a reported
    ``<name>.unlisted`` row for the worst of the others."""
    rows = []
    for judged, points in zip((True, False), split_listed(list(peaks), listed), strict=True):
        if points:
            rows.append(_worst_point_row(
                name if judged else name + ".unlisted", {p: peaks[p] for p in points}, limit,
                what, limit_name,
                source if judged else f"not judged: left out of requirements.{section}.points",
                judged))
    return rows


def split_listed(names: list[str], listed: list[str] | None) -> tuple[list[str], list[str]]:
    """(judged, unlisted) of the flotor point ``names``: those a requirement's ``points``
    list names (every one when it is None), and the others."""
    judged = list(names) if listed is None else [p for p in listed if p in names]
    return judged, [p for p in names if p not in judged]


def _worst_point_row(name, peaks: dict[str, float], limit, what: str, limit_name: str,
                     source: str, judged: bool) -> RequirementResult:
    """One row for the worst of the named points' ``peaks`` (m) against ``limit``."""
    worst = max(peaks, key=peaks.get)
    where = (f"{what} at {worst} {peaks[worst]:.4g} m ("
             + ", ".join(f"{p} {v:.4g}" for p, v in peaks.items())
             + f"), {limit_name} {limit:.4g} m")
    margin = db_margin(limit, peaks[worst])
    return RequirementResult(name, bool(margin >= 0), margin, where, peaks[worst], limit, "m",
                             source, judged)


def db_margin(limit: float, value: float) -> float:
    """20 log10(limit / value): >= 0 passes."""
    return float(20 * np.log10(limit / max(value, 1e-300)))


def margin_result(name, passed, value, limit, unit, where, req, detail="") -> RequirementResult:
    margin_db = float(value - limit) if unit == "dB" and np.isfinite(value) else None
    return RequirementResult(name, bool(passed), margin_db, where, float(value), float(limit),
                             unit, req.source, detail=detail)


def _classical_rows(a: Analysis) -> list[tuple[str, float, float, float, float]]:
    """(channel, GM dB, f, PM deg, f) of every judged loop-at-a-time break point."""
    req = a.requirements.margins
    rows = []
    if "input" in req.at:
        rows += [(m.channel, m.gain_margin_db, m.gain_margin_hz, m.phase_margin_deg,
                  m.phase_margin_hz) for m in a.margins.loops]
    if "output" in req.at and a.robust is not None:
        rows += list(a.robust.output_loops)
    return rows


def judge_margins(a: Analysis) -> list[RequirementResult]:
    """Loop-at-a-time, disk, delay and sampled-data margins (see MarginRequirement)."""
    req, rob = a.requirements.margins, a.robust
    out = []
    rows = _classical_rows(a)
    if req.gain_db is not None and rows:
        w = min(rows, key=lambda r: abs(r[1]))
        out.append(margin_result(
            "margins.gain", abs(w[1]) >= req.gain_db, abs(w[1]), req.gain_db, "dB",
            f"{from_ct(w[0])}: {w[1]:.3g} dB at {w[2]:.4g} Hz "
            f"(minimum {req.gain_db:g} dB each way)", req))
    if req.phase_deg is not None and rows:
        w = min(rows, key=lambda r: r[3])
        out.append(margin_result(
            "margins.phase", w[3] >= req.phase_deg, w[3], req.phase_deg, "deg",
            f"{from_ct(w[0])}: {w[3]:.3g} deg at {w[4]:.4g} Hz "
            f"(minimum {req.phase_deg:g} deg)", req))
    if rob is None:
        return out
    for d in rob.disks:
        # The simultaneous disk is judged at the plant input only: the coils share one unit
        # (A), so a full complex block there is a physical perturbation. At the output it
        # would mix positions, rotations and accelerations (m, rad, m/s^2) in one block and
        # its size would depend on the units; it is reported (info), not judged.
        if d.where != "input" or req.disk_gain_db is None and req.disk_phase_deg is None:
            continue
        gmin, pmin = req.disk_gain_db or 0.0, req.disk_phase_deg or 0.0
        out.append(margin_result(
            f"margins.disk_{d.where}", d.gain_margin_db >= gmin and d.phase_margin_deg >= pmin,
            d.gain_margin_db, gmin, "dB",
            f"all loops at the plant {d.where} at once: alpha {d.alpha:.3g}, "
            f"{d.gain_margin_db:.3g} dB / {d.phase_margin_deg:.3g} deg, limited at "
            f"{d.frequency_hz:.4g} Hz (minimum {gmin:g} dB / {pmin:g} deg)", req))
    if req.delay_factor is not None and rob.delay is not None:
        tau, fs = rob.delay_s, rob.sample_rate_hz
        need = req.delay_factor * tau + 0.5 / fs
        have = rob.delay.seconds + rob.included_lag_s
        how = (f" = {rob.delay.seconds * 1e3:.4g} ms extra on the sampled loop + "
               f"{rob.included_lag_s * 1e3:.3g} ms in it (delay samples + T/2)"
               if rob.included_lag_s else "")
        out.append(margin_result(
            "margins.delay", have >= need, have * 1e3, need * 1e3,
            "ms", f"same delay on every coil: {have * 1e3:.4g} ms{how} (crossover "
            f"{rob.delay.frequency_hz:.4g} Hz), minimum {need * 1e3:.3g} ms = "
            f"{req.delay_factor:g} x {tau * 1e3:.3g} ms + T/2", req))
    if req.sampled_data and rob.sampled is not None:
        sd = rob.sampled
        out.append(margin_result(
            "margins.sampled_data", sd.stable, sd.max_abs_pole, 1.0, "|z|",
            f"{sd.sample_rate_hz:g} Hz, {sd.method}, {sd.delay_samples} sample(s) delay: "
            f"max |z| = {sd.max_abs_pole:.6g} (at {sd.slowest_pole_hz:.4g} Hz)", req))
    if req.sampled_data and rob.sampled_disk is not None and (
            req.disk_gain_db is not None or req.disk_phase_deg is not None):
        out.append(_sampled_disk(rob.sampled_disk, rob.sampled, req))
    return out


def _sampled_disk(d, sd, req) -> RequirementResult:
    """The input disk of the continuous design's sampled-data loop (check.sampled_input_disk)."""
    gmin, pmin = req.disk_gain_db or 0.0, req.disk_phase_deg or 0.0
    return margin_result(
        "margins.sampled_disk", d.gain_margin_db >= gmin and d.phase_margin_deg >= pmin,
        d.gain_margin_db, gmin, "dB",
        f"{d.gain_margin_db:.3g} dB / {d.phase_margin_deg:.3g} deg at {d.frequency_hz:.4g} Hz, "
        f"all input loops, sampled at {sd.sample_rate_hz:g} Hz ({sd.method}, "
        f"{sd.delay_samples} sample(s) delay + hold), alpha {d.alpha:.3g} "
        f"(minimum {gmin:g} dB / {pmin:g} deg)", req)


def margin_info(a: Analysis) -> list[RequirementResult]:
    """Margins reported but not judged (the output disk: see judge_margins)."""
    if a.robust is None:
        return []
    return [RequirementResult(
        f"margins.disk_{d.where}", True, None,
        f"all loops at the plant {d.where} at once (full block over mixed units): alpha "
        f"{d.alpha:.3g}, {d.gain_margin_db:.3g} dB / {d.phase_margin_deg:.3g} deg at "
        f"{d.frequency_hz:.4g} Hz", d.alpha, None, "", "not judged: unit-dependent", False)
        for d in a.robust.disks if d.where == "output"]


def judge_time_domain(a: Analysis) -> tuple[list[RequirementResult], list[RequirementResult]]:
    """Peak |rel_pos| and |current| of each listed scenario against the budgets."""
    b = a.requirements.budgets
    judged, info = [], []
    for run in a.runs:
        for what, value, limit, unit, where in (
                ("rattlespace", run.peak_displacement, b.rattlespace, "m", "peak |rel_pos|"),
                ("current", run.peak_current, b.current_limit, "A",
                 f"peak |current| ({from_ct(run.peak_current_coil)})")):
            text = f"scenario {run.name}: {where} {value:.4g} {unit}"
            name = f"time_domain.{run.name}.{what}"
            if limit is None:
                info.append(RequirementResult(name, True, None, text, value, None, unit,
                                              f"no {what} budget configured", False))
                continue
            margin = db_margin(limit, value)
            judged.append(RequirementResult(
                name, bool(margin >= 0), margin, text + f", limit {limit:.4g} {unit}",
                value, limit, unit, "requirements.time_domain (closed-loop scenario peak)"))
        if b.rattlespace is None:
            continue
        rows = _listed_point_rows(
            f"time_domain.{run.name}.rattlespace_points", run.point_peaks,
            a.requirements.time_domain.points, b.rattlespace,
            f"scenario {run.name}: peak relative displacement", "limit",
            "requirements.time_domain (closed-loop scenario peak at the flotor points)",
            "time_domain")
        judged += [r for r in rows if r.judged]
        info += [r for r in rows if not r.judged]
    return judged, info


def judge_rate(a: Analysis) -> list[RequirementResult]:
    """A discrete controller must run at the config's ``controller.sample_rate``: the flight
    computer's rate. At another rate its coefficients are another control law (a file
    exported at 2 kHz and stepped at 1 kHz fails isolation and the disk margin), so a
    mismatch FAILs; a matching rate adds no row."""
    rate = 1.0 / a.sampled.dt
    spec = a.robust.controller if a.robust is not None else None
    if spec is None or abs(rate - spec.sample_rate_hz) <= 1e-9 * rate:
        return []
    return [RequirementResult("controller.sample_rate", False, None,
                              f"the controller runs at {rate:g} Hz, the config's "
                              f"controller.sample_rate is {spec.sample_rate_hz:g} Hz", rate,
                              spec.sample_rate_hz, "Hz", "the flight rate (controller."
                              "sample_rate): re-export the controller at it")]
