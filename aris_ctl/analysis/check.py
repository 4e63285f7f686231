"""The closed-loop gate: analyse a model and a controller, judge every requirement.

``run_check(config, model, controller)`` returns a :class:`CheckResult`; the CLI prints
``result.failure_lines()`` and exits with ``result.exit_code`` (0: stable and every judged
requirement passes, 1: otherwise); bad input raises :class:`~aris_ctl.core.errors.ConfigError`
(exit 2) before anything is judged.

References
----------
.. [1] Calhoun & Hampton, AIAA 2002-5020 (isolation requirement).
.. [2] SSP 41000 / PIMS (ISS vibratory requirement); IEC 61260-1 (bands).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import control as ct
import numpy as np

from ..config.sections.environment import parse_environment
from ..config.sections.requirements import TWO_PI, Requirements, parse_requirements
from .bands import third_octave_bands
from .budgets import BandPrediction, Budgets, budgets, predict_bands
from .closed_loop import close_loop, open_loop
from .environment import EnvironmentPSD, environment_psd
from .freqresp import FrequencyData, frequency_data
from .margins import MarginData, margin_data
from .robust_margins import DelayMargin, DiskMargin, delay_margin, disk_margin, output_loop_margins
from .sampled import SampledStability, sampled_stability
from .systems import as_statespace
from .timedomain import ClosedLoopRun, scenario_runs


@dataclass
class RequirementResult:
    """One judged (or, with ``judged=False``, only reported) requirement."""

    name: str
    passed: bool
    worst_margin_db: float | None  # limit over value in dB (>= margin_db passes)
    where: str
    value: float | None = None
    limit: float | None = None
    unit: str = ""
    source: str = ""
    judged: bool = True
    detail: str = ""


@dataclass
class CheckResult:
    stable: bool
    max_real_pole: float
    requirements: list[RequirementResult] = field(default_factory=list)
    info: list[RequirementResult] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return self.stable and all(r.passed for r in self.requirements)

    @property
    def exit_code(self) -> int:
        return 0 if self.ok else 1

    def failures(self) -> list[RequirementResult]:
        return [r for r in self.requirements if not r.passed]

    def failure_lines(self) -> list[str]:
        """One line per failed requirement: which, where, by how much."""
        lines = []
        for r in self.failures():
            by = f" by {-r.worst_margin_db:.2f} dB" if r.worst_margin_db is not None else ""
            lines.append(f"FAIL {r.name}: {r.where}{by}" + (f" ({r.detail})" if r.detail else ""))
        return lines

    def to_dict(self) -> dict:
        """``{"stable", "max_real_pole", "passed", "requirements": [...], "info": [...]}``."""
        clean = lambda d: {k: _finite(v) for k, v in d.items()}  # noqa: E731
        return {"stable": self.stable, "max_real_pole": _finite(self.max_real_pole),
                "passed": self.ok,
                "requirements": [clean(asdict(r)) for r in self.requirements],
                "info": [clean(asdict(r)) for r in self.info]}


def _finite(v):
    """JSON has no inf/nan: non-finite numbers become null."""
    if isinstance(v, float) and not np.isfinite(v):
        return None
    return v


@dataclass
class RobustData:
    """Multiloop robustness of the loop (``None`` fields: not computed, loop unstable)."""

    controller: object  # ControllerSpec: sample rate, delay, ...
    disks: list[DiskMargin] = field(default_factory=list)
    delay: DelayMargin | None = None
    output_loops: list[tuple] = field(default_factory=list)  # (name, GM dB, f, PM deg, f)
    sampled: SampledStability | None = None
    delay_s: float | None = None  # computational delay the delay margin is judged against
    sample_rate_hz: float | None = None  # rate of the loop (the config's, or the controller's)
    included_lag_s: float = 0.0  # lag already in the analysed loop (discrete: n T + T/2)


def robust_data(config, model, controller, margins: MarginData) -> RobustData:
    """Disk margins (input, output), delay margin, output loops and the sampled-data loop.

    The input disk is the one :func:`~.margins.margin_data` already computed.
    """
    from ..config.sections.controller import parse_controller

    spec = parse_controller(config)
    data = RobustData(spec, delay_s=spec.delay_s, sample_rate_hz=spec.sample_rate_hz)
    if not margins.max_real_pole < 0:
        return data
    data.disks = [margins.multiloop_disk, disk_margin(model, controller, "output")]
    data.delay = delay_margin(model, controller)
    data.output_loops = output_loop_margins(model, controller)
    data.sampled = sampled_stability(model, controller, spec.sample_rate_hz, spec.delay_s,
                                     spec.discretization, _hz(spec.prewarp),
                                     _hz(spec.amplifier_bandwidth))
    return data


def sampled_robust_data(config, loop, margins: MarginData) -> RobustData:
    """:func:`robust_data` of a discrete controller: every margin on the discrete loop.

    The loop already holds the computational delay (n samples) and the hold; the delay margin
    is the extra delay it tolerates, judged as extra + n T + T/2 (the hold's average lag)
    against the same requirement as for a continuous design.
    """
    from ..config.sections.controller import parse_controller

    spec, dt = parse_controller(config), loop.dt
    n = loop.delay_samples
    zmax = loop.max_abs_pole()
    s = loop.equivalent_poles()
    j = int(np.argmax(s.real)) if s.size else 0
    f = float(abs(s[j].imag) / (2 * np.pi)) if s.size else 0.0
    data = RobustData(spec, delay_s=spec.computational_delay or dt, sample_rate_hz=1.0 / dt,
                      included_lag_s=n * dt + 0.5 * dt)
    data.sampled = SampledStability(1.0 / dt, n, "discrete controller", bool(zmax < 1.0), zmax,
                                    f)
    if not margins.max_real_pole < 0:
        return data
    pd, kd = loop.discrete_model, loop.delayed
    data.disks = [margins.multiloop_disk, disk_margin(pd, kd, "output")]
    data.delay = delay_margin(pd, kd)
    data.output_loops = output_loop_margins(pd, kd)
    return data


def anti_alias_of(spec) -> tuple[float, int] | None:
    """(corner Hz, order) of ``controller.anti_alias``, or None."""
    aa = spec.anti_alias
    return None if aa is None else (aa.corner / (2 * np.pi), aa.order)


def _hz(w):
    return None if w is None else w / (2 * np.pi)


@dataclass
class Analysis:
    """Every analysis result the report draws and the check judges."""

    name: str
    model: ct.StateSpace
    controller: ct.StateSpace
    closed: ct.StateSpace
    opened: ct.StateSpace
    requirements: Requirements
    environment: EnvironmentPSD
    freq: FrequencyData
    margins: MarginData
    bands: BandPrediction
    budgets: Budgets
    robust: RobustData | None = None
    runs: list[ClosedLoopRun] = field(default_factory=list)
    mu: object | None = None   # analysis.robustness.RobustStability when requested
    sampled: object = None  # the SampledLoop of a discrete controller (None: continuous)


def analyze(config, model, controller, f_hz=None) -> Analysis:
    """Close the loop and compute every analysis of the report and the check.

    Parameters
    ----------
    config : MimConfig or ArisConfig or None
        Its ``requirements`` and ``disturbances.environment`` are validated here (defaults
        when absent or when ``config`` is None).
    model, controller : control.StateSpace or dict (``aris_ctl.core.io.load_npz`` output)
    f_hz : array, optional
        Frequency grid in Hz (default: see :func:`~aris_ctl.analysis.freqresp.frequency_data`).
    """
    reqs = parse_requirements(config)
    env = environment_psd(parse_environment(config))
    model = as_statespace(model, "model")
    controller = as_statespace(controller, "controller")
    if controller.isdtime(strict=True):
        return analyze_sampled(config, model, controller, reqs, env, f_hz)
    closed, opened = close_loop(model, controller), open_loop(model)
    freq = frequency_data(model, controller, f_hz, point=reqs.isolation.point)
    iss = reqs.iss_vibratory
    bands = third_octave_bands(iss.f_min / TWO_PI, iss.f_max / TWO_PI, iss.band_base)
    margins = margin_data(model, controller, closed, freq.f_hz)
    stable = bool(margins.max_real_pole < 0)
    runs = []
    if config is not None and stable and reqs.time_domain.enabled and reqs.time_domain.scenarios:
        runs = scenario_runs(config, model, controller, reqs.time_domain.scenarios,
                             reqs.budgets.current_limit)
    return Analysis(
        name=getattr(config, "name", "") if config is not None else "",
        model=model, controller=controller, closed=closed, opened=opened,
        requirements=reqs, environment=env, freq=freq,
        margins=margins,
        bands=predict_bands(closed, opened, env, bands, point=iss.point),
        budgets=budgets(closed, env, reqs.budgets.sigma, point=iss.point),
        robust=robust_data(config, model, controller, margins) if reqs.margins.enabled else None,
        runs=runs,
        mu=_mu_analysis(config, controller) if stable and reqs.robustness.stability else None,
    )


def _mu_analysis(config, controller):
    from ..config.sections.uncertainty import parse_uncertainty
    from ..core.errors import ConfigError
    from ..design.uncertainty import uncertain_model
    from .robustness import robust_stability

    spec = parse_uncertainty(config) if config is not None else None
    if spec is None:
        raise ConfigError("requirements.robustness.stability", "needs an uncertainty: "
                          "section (the ranges to be robust against)", True)
    return robust_stability(uncertain_model(config, spec), controller, config)


def judge_robustness(a: Analysis) -> list[RequirementResult]:
    """The proven robust-stability margin 1/mu_upper against the required one."""
    if a.mu is None:
        return []
    need, mu = a.requirements.robustness.margin, a.mu
    return [RequirementResult(
        "robustness.stability", bool(mu.margin_lower >= need),
        float(20 * np.log10(max(mu.margin_lower, 1e-300) / need)),
        f"mu upper {mu.mu_upper_peak:.4g} at {mu.frequency_hz:.4g} Hz (lower "
        f"{mu.mu_lower_peak:.4g}): stable for at least {mu.margin_lower:.4g} x the "
        f"uncertainty ranges, at most {mu.margin_upper:.4g}", float(mu.margin_lower), need,
        "x ranges", "requirements.robustness (mu upper bound, D-G scalings)")]


def analyze_sampled(config, model, controller, reqs, env, f_hz=None) -> Analysis:
    """:func:`analyze` for a discrete controller: the same analyses on the sampled-data loop.

    See :mod:`.sampled_loop` for what is exact and what is approximated.
    """
    from ..config.sections.controller import parse_controller
    from .sampled_loop import sampled_frequency_data, sampled_loop
    from .sampled_time import sampled_scenario_runs

    spec = parse_controller(config)
    delay = spec.computational_delay if spec.computational_delay is not None \
        else float(controller.dt)
    loop = sampled_loop(model, controller, delay, _hz(spec.amplifier_bandwidth),
                        anti_alias_of(spec))
    opened = open_loop(model)
    freq = sampled_frequency_data(loop, model, f_hz, point=reqs.isolation.point)
    iss = reqs.iss_vibratory
    bands = third_octave_bands(iss.f_min / TWO_PI, iss.f_max / TWO_PI, iss.band_base)
    nyquist = 0.5 / loop.dt
    f_margin = freq.f_hz[freq.f_hz < nyquist]
    margins = margin_data(loop.discrete_model, loop.delayed, loop.closed, f_margin)
    stable = bool(margins.max_real_pole < 0)
    runs = []
    if config is not None and stable and reqs.time_domain.enabled and reqs.time_domain.scenarios:
        runs = sampled_scenario_runs(config, loop, reqs.time_domain.scenarios,
                                     reqs.budgets.current_limit)
    return Analysis(
        name=getattr(config, "name", "") if config is not None else "",
        model=model, controller=controller, closed=loop, opened=opened,
        requirements=reqs, environment=env, freq=freq, margins=margins,
        bands=predict_bands(loop, opened, env, bands, point=iss.point),
        budgets=budgets(loop, env, reqs.budgets.sigma, point=iss.point),
        robust=sampled_robust_data(config, loop, margins) if reqs.margins.enabled else None,
        runs=runs, sampled=loop)


def judge_isolation(a: Analysis) -> list[RequirementResult]:
    req = a.requirements.isolation
    out = []
    for resp in a.freq.transmissibility:
        if resp.name not in req.axes:
            continue
        limit = req.limit_db(a.freq.f_hz)
        ok = np.isfinite(limit)
        if not ok.any():
            continue
        margin = limit[ok] - resp.db(resp.closed)[ok]
        j = int(np.argmin(margin))
        f = a.freq.f_hz[ok][j]
        out.append(RequirementResult(
            f"isolation.{resp.name}", bool(margin[j] >= req.margin_db), float(margin[j]),
            f"axis {resp.name} at {f:.4g} Hz: |T| = {resp.db(resp.closed)[ok][j]:.2f} dB, "
            f"limit {limit[ok][j] + 0.0:.2f} dB", float(resp.db(resp.closed)[ok][j]),
            float(limit[ok][j]), "dB", req.source))
    return out


def judge_iss(a: Analysis) -> list[RequirementResult]:
    req, bp = a.requirements.iss_vibratory, a.bands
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
            margin = 20 * np.log10(limit / max(it.peak, 1e-300))
            judged.append(RequirementResult(
                f"budget.{it.name}", bool(margin >= 0), float(margin),
                where + f", {what} {limit:.4g} {it.unit}", it.peak, limit, it.unit,
                f"requirements.budgets ({what})"))
    return judged, info


def _margin_result(name, passed, value, limit, unit, where, req, detail="") -> RequirementResult:
    margin_db = float(value - limit) if unit == "dB" and np.isfinite(value) else None
    if req.loosened and req.loosened_keys():
        detail = (detail + "; " if detail else "") + \
            f"LOOSENED by the config: {', '.join(req.loosened_keys())}"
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
        out.append(_margin_result(
            "margins.gain", abs(w[1]) >= req.gain_db, abs(w[1]), req.gain_db, "dB",
            f"{w[0].replace(':', '.')}: {w[1]:.3g} dB at {w[2]:.4g} Hz "
            f"(minimum {req.gain_db:g} dB each way)", req))
    if req.phase_deg is not None and rows:
        w = min(rows, key=lambda r: r[3])
        out.append(_margin_result(
            "margins.phase", w[3] >= req.phase_deg, w[3], req.phase_deg, "deg",
            f"{w[0].replace(':', '.')}: {w[3]:.3g} deg at {w[4]:.4g} Hz "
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
        out.append(_margin_result(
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
        out.append(_margin_result(
            "margins.delay", have >= need, have * 1e3, need * 1e3,
            "ms", f"same delay on every coil: {have * 1e3:.4g} ms{how} (crossover "
            f"{rob.delay.frequency_hz:.4g} Hz), minimum {need * 1e3:.3g} ms = "
            f"{req.delay_factor:g} x {tau * 1e3:.3g} ms + T/2", req))
    if req.sampled_data and rob.sampled is not None:
        sd = rob.sampled
        out.append(_margin_result(
            "margins.sampled_data", sd.stable, sd.max_abs_pole, 1.0, "|z|",
            f"{sd.sample_rate_hz:g} Hz, {sd.method}, {sd.delay_samples} sample(s) delay: "
            f"max |z| = {sd.max_abs_pole:.6g} (at {sd.slowest_pole_hz:.4g} Hz)", req))
    return out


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
                 f"peak |current| ({run.peak_current_coil.replace(':', '.')})")):
            text = f"scenario {run.name}: {where} {value:.4g} {unit}"
            name = f"time_domain.{run.name}.{what}"
            if limit is None:
                info.append(RequirementResult(name, True, None, text, value, None, unit,
                                              f"no {what} budget configured", False))
                continue
            margin = 20 * np.log10(limit / max(value, 1e-300))
            judged.append(RequirementResult(
                name, bool(margin >= 0), float(margin), text + f", limit {limit:.4g} {unit}",
                value, limit, unit, "requirements.time_domain (closed-loop scenario peak)"))
    return judged, info


def evaluate(a: Analysis) -> CheckResult:
    """Judge an :class:`Analysis` against its requirements (data only, nothing printed)."""
    max_real = a.margins.max_real_pole
    stable = bool(max_real < 0)
    reqs, info = [], []
    r = a.requirements
    if r.isolation.enabled:
        reqs += judge_isolation(a)
    if r.iss_vibratory.enabled:
        reqs += judge_iss(a)
    if r.budgets.enabled:
        judged, info = judge_budgets(a)
        reqs += judged
    if r.margins.enabled:
        reqs += judge_margins(a)
        info += margin_info(a)
    if r.time_domain.enabled:
        judged, td_info = judge_time_domain(a)
        reqs += judged
        info += td_info
    reqs += judge_robustness(a)
    if a.sampled is not None:
        info += _rate_info(a)
    if not stable:
        for item in reqs:
            item.passed = False
            item.detail = "closed loop unstable: steady-state predictions do not apply"
    where = f"max real part of the closed-loop poles {max_real:.4g} 1/s"
    if a.sampled is not None:
        lp = a.sampled
        where = (f"sampled-data loop at {1 / lp.dt:g} Hz ({lp.delay_samples} sample(s) delay, "
                 f"ZOH plant): max |z| = {lp.max_abs_pole():.6g}, equivalent max real pole "
                 f"ln|z|/T = {max_real:.4g} 1/s" + ("" if stable else
                                                    " -- unstable at this sample rate"))
    stab = RequirementResult("stability", stable, None, where, max_real, 0.0, "1/s",
                             "closed-loop poles" if a.sampled is None
                             else "sampled-data closed-loop poles (|z| < 1)")
    return CheckResult(stable, float(max_real), [stab] + reqs, info)


def _rate_info(a: Analysis) -> list[RequirementResult]:
    """The rate of a discrete controller against the config's ``controller.sample_rate``."""
    rate = 1.0 / a.sampled.dt
    spec = a.robust.controller if a.robust is not None else None
    if spec is None or abs(rate - spec.sample_rate_hz) <= 1e-9 * rate:
        return []
    return [RequirementResult("controller.sample_rate", True, None,
                              f"the controller runs at {rate:g} Hz, the config's "
                              f"controller.sample_rate is {spec.sample_rate_hz:g} Hz", rate,
                              spec.sample_rate_hz, "Hz", "not judged: the loop is analysed "
                              "at the controller's rate", False)]


def run_check(config, model, controller, f_hz=None) -> CheckResult:
    """Analyse and judge: the entry point of ``aris-ctl check``.

    Parameters
    ----------
    config : MimConfig or ArisConfig or None
    model : control.StateSpace or dict
        ``aris_ctl.models.build_model(config)`` or a model .npz loaded with ``load_npz``.
    controller : control.StateSpace or dict
        A controller .npz loaded with ``aris_ctl.core.io.load_npz``.

    Returns
    -------
    CheckResult
        ``.to_dict()`` is the ``--json`` payload, ``.failure_lines()`` the text output,
        ``.exit_code`` 0 or 1.

    Raises
    ------
    ConfigError
        Bad requirements/environment keys or controller signals that are not model signals.
    """
    return evaluate(analyze(config, model, controller, f_hz))
