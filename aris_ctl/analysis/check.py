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

import hashlib
import os
from collections import OrderedDict

import control as ct
import numpy as np

from ..config.sections.environment import parse_environment
from ..config.sections.requirements import TWO_PI, parse_requirements
from .bands import third_octave_bands
from .budgets import budgets, predict_bands
from .closed_loop import close_loop, open_loop
from .environment import environment_psd
from .freqresp import frequency_data
from .judges import (
    judge_budgets,
    judge_isolation,
    judge_iss,
    judge_margins,
    judge_rate,
    judge_robustness,
    judge_time_domain,
    margin_info,
    mark_loosened,
)
from .margins import MarginData, margin_data
from .noise import with_noise, with_noise_inputs
from .robust_margins import delay_margin, disk_margin, output_loop_margins
from .sampled import SampledStability
from .sampled_loop import sampled_stability
from .systems import as_statespace
from .timedomain import scenario_runs
from .verdict import Analysis, CheckResult, RequirementResult, RobustData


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
                                     spec.discretization, spec.prewarp_hz,
                                     _hz(spec.amplifier_bandwidth), anti_alias_of(spec))
    if data.sampled.stable:
        data.sampled_disk = sampled_input_disk(model, controller, spec)
    return data


def sampled_input_disk(model, controller, spec):
    """Input disk margin of the continuous design as it would fly: discretized at the config's
    rate by its method, in the sampled-data loop of ``check --discrete`` (ZOH plant with the
    amplifier and the anti-alias filter, the computational delay in whole samples).

    The continuous input disk leaves the implementation lag out; the delay margin bounds it
    only one loop direction at a time. This is the disk with the lag inside, judged against
    the same minimum (``margins.sampled_disk``).
    """
    from .sampled import discretize_controller
    from .sampled_loop import sampled_loop

    k = as_statespace(controller, "controller")
    kd = discretize_controller(k, spec.sample_rate_hz, spec.discretization, spec.prewarp_hz)
    kd = ct.ss(kd.A, kd.B, kd.C, kd.D, kd.dt, inputs=list(k.input_labels),
               outputs=list(k.output_labels))
    loop = sampled_loop(model, kd, spec.delay_s, _hz(spec.amplifier_bandwidth),
                        anti_alias_of(spec))
    return disk_margin(loop.discrete_model, loop.delayed, "input")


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


_MEMO: OrderedDict[str, Analysis] = OrderedDict()  # the last few analyses of this process
_MEMO_SIZE = 4


def _memo_key(config, model, controller, f_hz) -> str | None:
    """Content digest of an analysis' inputs (None: a config that cannot be dumped)."""
    if config is not None and not hasattr(config, "model_dump_json"):
        return None
    h = hashlib.sha256(b"none" if config is None else config.model_dump_json().encode())
    for sys in (model, controller):
        for m in (sys.A, sys.B, sys.C, sys.D):
            h.update(np.ascontiguousarray(m, dtype=float).tobytes() + b"|")
        h.update(repr((sys.dt, list(sys.input_labels), list(sys.output_labels))).encode())
    h.update(b"grid" if f_hz is None else np.asarray(f_hz, dtype=float).tobytes())
    return h.hexdigest()


def budget_model(model, config):
    """The model the budgets and bands are computed on: the sensor-noise inputs
    (:mod:`.noise`) and, with a config, the displacement ``d:<point>:*`` of every named
    flotor point (reported beside the budgets: a rotating rack moves its top most)."""
    from ..design.generalized import with_point_displacements
    from ..models import point_offsets

    noisy = with_noise_inputs(model)
    offsets = point_offsets(config)
    if not offsets or not {"y:rel_pos:x", "y:rel_rot:x"} <= set(noisy.output_labels):
        return noisy
    return with_point_displacements(noisy, offsets)


def analyze(config, model, controller, f_hz=None) -> Analysis:
    """Close the loop and compute every analysis of the report and the check.

    The result is remembered by the content of the inputs (config, model and controller
    matrices and names, grid): ``synthesize`` (its verdict), ``report`` and ``check`` of the
    same design in one process (``make demo``) analyse it once. An Analysis is not modified
    after it is built.

    Parameters
    ----------
    config : MimConfig or ArisConfig or None
        Its ``requirements`` and ``disturbances.environment`` are validated here (defaults
        when absent or when ``config`` is None).
    model, controller : control.StateSpace or dict (``aris_ctl.core.io.load_npz`` output)
    f_hz : array, optional
        Frequency grid in Hz (default: see :func:`~aris_ctl.analysis.freqresp.frequency_data`).
    """
    model = as_statespace(model, "model")
    controller = as_statespace(controller, "controller")
    key = _memo_key(config, model, controller, f_hz)
    if key in _MEMO:
        _MEMO.move_to_end(key)
        return _MEMO[key]
    result = _analyze(config, model, controller, f_hz)
    if key is not None:
        _MEMO[key] = result
        while len(_MEMO) > _MEMO_SIZE:
            _MEMO.popitem(last=False)
    return result


def _analyze(config, model, controller, f_hz) -> Analysis:
    reqs = parse_requirements(config)
    env = environment_psd(parse_environment(config))
    if controller.isdtime(strict=True):
        return analyze_sampled(config, model, controller, reqs, env, f_hz)
    closed, opened = close_loop(model, controller), open_loop(model)
    # the budgets and bands see the sensor noise too (analysis.noise), on their own loop
    noisy, env_noise = close_loop(budget_model(model, config), controller), with_noise(env,
                                                                                     config)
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
        bands=predict_bands(noisy, opened, env_noise, bands, point=iss.point),
        budgets=budgets(noisy, env_noise, reqs.budgets.sigma, point=iss.point),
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
    # sensor noise enters before the anti-alias filter and the sampler (analysis.noise)
    noisy = sampled_loop(budget_model(model, config), controller, delay,
                         _hz(spec.amplifier_bandwidth), anti_alias_of(spec))
    env_noise = with_noise(env, config)
    opened = open_loop(model)
    freq = sampled_frequency_data(loop, model, f_hz, point=reqs.isolation.point)
    iss = reqs.iss_vibratory
    bands = third_octave_bands(iss.f_min / TWO_PI, iss.f_max / TWO_PI, iss.band_base)
    f_margin = _margin_grid(freq.f_hz, 0.5 / loop.dt)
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
        bands=predict_bands(noisy, opened, env_noise, bands, point=iss.point),
        budgets=budgets(noisy, env_noise, reqs.budgets.sigma, point=iss.point),
        robust=sampled_robust_data(config, loop, margins) if reqs.margins.enabled else None,
        runs=runs, sampled=loop)


def _margin_grid(f_hz: np.ndarray, nyquist: float, points: int = 200) -> np.ndarray:
    """The analysis grid below Nyquist, where a discrete loop's margins live; a log grid of
    its own up to Nyquist when fewer than ``points`` / 10 of it are: a rate whose Nyquist
    lies below the analysis band (an export at 0.001 Hz) is judged, not left without a grid."""
    below = f_hz[f_hz < nyquist]
    if below.size >= points // 10:
        return below
    return np.geomspace(nyquist * 1e-5, nyquist * (1 - 1e-9), points)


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
        reqs += judge_rate(a)
    mark_loosened(r, reqs)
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
        Bad requirements/environment keys, controller signals that are not model signals,
        or a ``config`` that is a path or a mapping (not a loaded config).
    """
    if isinstance(config, (str, os.PathLike, dict)):   # None: the default requirements
        from ..config.loader import require_config

        require_config(config)
    return evaluate(analyze(config, model, controller, f_hz))
