"""The metrics of one batch point: the closed-loop gate, full or light.

``full`` is :func:`aris_ctl.analysis.check.run_check` (every requirement; 6-9 s per ARIS
sample on the 2-core machine). ``light`` (the default of a study) judges the requirements a
Monte Carlo needs with the same judges on coarser grids, ~0.5 s per ARIS sample:

* stability: the closed-loop poles;
* isolation: transmissibility on the requirement range, 25 points per decade plus the
  closed-loop pole frequencies (and their half-power points) and 1 Hz;
* ISS bands: one-third-octave band RMS, 16 points per band (the gate: 48);
* budgets: 3-sigma rattlespace and coil currents, 16 points per band (the gate: 64), one
  frequency response for every budget output;
* margins: the simultaneous input disk margin (exact, AB13DD).

Loop-at-a-time gain/phase, delay and sampled-data margins and the time-domain scenarios are
``full`` and ``flight`` only. ``flight`` is the whole gate on the controller as it would fly:
discretized at the config's ``controller.sample_rate`` by its ``controller.discretization``
(full order, the continuous design's pre-warping) and judged on the sampled-data loop
(:func:`aris_ctl.analysis.check.run_check` with a discrete controller: margins with the
computational delay and the hold inside the loop), the check of ``aris-ctl export --config``.
Each metric is a flat column: ``margin_db:<requirement>`` (limit over value,
>= 0 passes), ``value:<requirement>`` and ``pass:<requirement>``; ``T_db:<axis>`` is the
transmissibility on the study's fixed envelope grid (:func:`envelope_grid`).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from ..analysis.bands import band_grid, band_rms, third_octave_bands
from ..analysis.budgets import (
    BandPrediction,
    BudgetItem,
    Budgets,
    environment_grid,
    output_psd,
)
from ..analysis.check import run_check
from ..analysis.closed_loop import close_loop
from ..analysis.environment import environment_psd
from ..analysis.freqresp import AxisResponse, FrequencyData, pole_frequencies_hz, response
from ..analysis.judges import (
    judge_budgets,
    judge_isolation,
    judge_iss,
    margin_result,
    mark_loosened,
)
from ..analysis.noise import with_noise, with_noise_inputs
from ..analysis.robust_margins import disk_margin
from ..analysis.systems import as_statespace
from ..analysis.verdict import RequirementResult
from ..config.sections.environment import parse_environment
from ..config.sections.requirements import TWO_PI, parse_requirements
from ..core.constants import AXES

CHECKS = ("light", "full", "flight")
ENVELOPE_PER_DECADE = 25


def envelope_grid(config) -> np.ndarray:
    """The fixed frequency grid (Hz) of the stored transmissibility: 1 mHz - 1 kHz, 25/decade."""
    del config
    return np.geomspace(1e-3, 1e3, 6 * ENVELOPE_PER_DECADE + 1)


def _transmissibility(closed, point: str, f_hz) -> list[AxisResponse]:
    outs, ins = list(closed.output_labels), list(closed.input_labels)
    pairs = [(ax, f"a:{point}:{ax}", f"w:a_in:{ax}") for ax in AXES
             if f"a:{point}:{ax}" in outs and f"w:a_in:{ax}" in ins]
    if not pairs:
        return []
    h = response(closed, [p[1] for p in pairs], [p[2] for p in pairs], f_hz)
    row = np.sqrt(np.sum(np.abs(h) ** 2, axis=2))   # the worst stator direction, as check
    return [AxisResponse(name, o, i, "-", h[:, k, k], h[:, k, k], row[:, k])
            for k, (name, o, i) in enumerate(pairs)]


def _light_budgets(closed, env, sigma: float, point: str) -> Budgets:
    outs = list(closed.output_labels)
    disp = [f"x:x_a:{ax}" for ax in AXES if f"x:x_a:{ax}" in outs] or [
        f"y:rel_pos:{ax}" for ax in AXES if f"y:rel_pos:{ax}" in outs]
    cur = [o for o in outs if o.startswith("u:")]
    acc = [f"a:{point}:{ax}" for ax in AXES if f"a:{point}:{ax}" in outs]
    labels = disp + cur + acc
    f, _ = environment_grid(env, closed, points_per_band=16)
    # environment and sensor noise (env.noise, where closed has its inputs), as the full gate
    rms = np.sqrt(np.trapezoid(output_psd(closed, labels, env, f), f, axis=0))
    last = lambda lab: lab.split(":")[-1]  # noqa: E731

    def items(group, unit, fmt):
        return [BudgetItem(fmt(last(lab)), lab, float(rms[labels.index(lab)]),
                           float(sigma * rms[labels.index(lab)]), unit) for lab in group]

    return Budgets(items(disp, "m", "rel_disp.{}".format), items(cur, "A", "current.{}".format),
                   items(acc, "m/s^2", "accel.{}".format), sigma,
                   (float(env.freq_hz[0]), float(env.freq_hz[-1])))


def _light_bands(closed, env, req) -> BandPrediction:
    bands = third_octave_bands(req.f_min / TWO_PI, req.f_max / TWO_PI, req.band_base)
    f = band_grid(bands, 16)
    outs = [f"a:{req.point}:{ax}" for ax in AXES if f"a:{req.point}:{ax}" in closed.output_labels]
    psd = output_psd(closed, outs, env, f)
    flotor = {o.split(":")[-1]: band_rms(f, psd[:, k], bands) for k, o in enumerate(outs)}
    return BandPrediction(bands, {}, flotor, flotor, req.point, env.source)


def light_check(config, model, controller) -> tuple[list[RequirementResult], dict]:
    """The light requirement set (see the module docstring); returns (results, extras)."""
    reqs = parse_requirements(config)
    env = environment_psd(parse_environment(config))
    closed = close_loop(model, controller)
    # the budgets and bands: environment and sensor noise (analysis.noise), as the full gate
    noisy = close_loop(with_noise_inputs(model), controller)
    env_noise = with_noise(env, config)
    max_real = float(np.max(np.linalg.eigvals(np.asarray(closed.A)).real, initial=-np.inf))
    stable = max_real < 0
    out = [RequirementResult("stability", stable, None, f"max real pole {max_real:.4g} 1/s",
                             max_real, 0.0, "1/s", "closed-loop poles")]
    iso = reqs.isolation
    f_env = envelope_grid(config)
    f_lo, f_hi = iso.corner / TWO_PI, iso.f_max / TWO_PI
    poles = pole_frequencies_hz(closed)
    f = np.unique(np.concatenate([f_env, [1.0], poles[(poles > f_lo) & (poles < f_hi)]]))
    trans = _transmissibility(closed, iso.point, f)
    extras = {f"T_db:{t.name}": AxisResponse.db(t.closed)[np.searchsorted(f, f_env)]
              for t in trans}
    j1 = int(np.searchsorted(f, 1.0))
    extras["isolation_1hz_db"] = max((float(AxisResponse.db(t.closed)[j1]) for t in trans),
                                     default=float("nan"))
    if not stable:
        extras["rattlespace_3sigma_m"] = float("nan")
        return out, extras
    a = SimpleNamespace(requirements=reqs, freq=FrequencyData(f, iso.point, trans))
    if iso.enabled:
        out += judge_isolation(a)
    if reqs.iss_vibratory.enabled:
        a.bands = _light_bands(noisy, env_noise, reqs.iss_vibratory)
        out += judge_iss(a)
    a.budgets = _light_budgets(noisy, env_noise, reqs.budgets.sigma, reqs.iss_vibratory.point)
    extras["rattlespace_3sigma_m"] = max((it.peak for it in a.budgets.displacement),
                                         default=float("nan"))
    if reqs.budgets.enabled:
        out += judge_budgets(a)[0]
    m = reqs.margins
    if m.enabled and (m.disk_gain_db is not None or m.disk_phase_deg is not None):
        d = disk_margin(model, controller, "input")
        gmin, pmin = m.disk_gain_db or 0.0, m.disk_phase_deg or 0.0
        out.append(margin_result("margins.disk_input", d.gain_margin_db >= gmin and
                                  d.phase_margin_deg >= pmin, d.gain_margin_db, gmin, "dB",
                                  "simultaneous input disk", m))
    mark_loosened(reqs, out)
    return out, extras


def point_metrics(config, model, controller, checks: str = "light") -> dict:
    """Flat metric columns of one closed loop (``passed``, ``failures`` and per requirement)."""
    if checks in ("full", "flight"):
        judged = as_flown(config, controller) if checks == "flight" else controller
        results = list(run_check(config, model, judged).requirements)
        _, extras = light_check(config, model, controller)  # envelope and Pareto columns
    else:
        results, extras = light_check(config, model, controller)
    stable = bool(results[0].passed)
    if not stable:
        for r in results[1:]:
            r.passed = False
    row = {"stable": stable, "max_real_pole": float(results[0].value)}
    for r in results[1:]:
        row[f"pass:{r.name}"] = bool(r.passed)
        row[f"margin_db:{r.name}"] = _num(r.worst_margin_db)
        row[f"value:{r.name}"] = _num(r.value)
    row["passed"] = stable and all(r.passed for r in results)
    row["failures"] = ",".join(r.name for r in results if not r.passed)
    for k, v in extras.items():
        row[k] = np.asarray(v, dtype=float).tolist() if k.startswith("T_db:") else float(v)
    return row


def as_flown(config, controller):
    """``controller`` discretized at the config's rate by its method, at full order (``aris-ctl
    export`` without ``--order`` also drops the non-minimal states first)."""
    from ..config.sections.controller import parse_controller
    from ..digital.discretize import discretize

    spec = parse_controller(config)
    return discretize(as_statespace(controller, "controller"), spec.sample_rate_hz,
                      spec.discretization,
                      spec.prewarp_hz if spec.discretization == "tustin" else None)


def _num(v) -> float:
    return float("nan") if v is None else float(v)
