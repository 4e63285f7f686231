"""Closed-loop time responses of the config's scenarios and their peaks.

The loop u = K y is closed by name (:func:`~.closed_loop.close_loop`) and driven by a scenario
(:mod:`aris_ctl.scenarios`: impulse force/moment A e^{-dt} on the flotor, sinusoidal force,
moment or base motion) through the same input map as the open-loop runs; the response is the
exact one of :func:`~aris_ctl.scenarios.exponential_response` (particular solution plus the
matrix exponential on the time grid), so the peaks are those at the grid points.

Peaks: relative displacement |y.rel_pos.*| and rotation |y.rel_rot.*| per axis, coil current
|u.*| per coil; with ``current_limit`` the fraction of time a coil would be saturated.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..scenarios import ScenarioPlant, axis_natural_frequency, exponential_response, input_vector
from ..signals import from_ct_list
from .closed_loop import close_loop


@dataclass
class ClosedLoopRun:
    """One scenario on the closed loop (SI; arrays have one row per sample)."""

    name: str
    kind: str
    time: np.ndarray
    displacement: np.ndarray  # (N, 3) y.rel_pos
    rotation: np.ndarray  # (N, 3) y.rel_rot
    currents: np.ndarray  # (N, n_coils)
    coil_names: list[str]
    peak_displacement: float
    peak_rotation: float
    peak_current: float
    peak_current_coil: str
    saturated_fraction: float | None = None  # of samples with any |i| > limit


def _cols(names, prefix):
    return [i for i, n in enumerate(names) if n.startswith(prefix + ".")]


def closed_loop_run(closed, plant: ScenarioPlant, scenario, current_limit=None
                    ) -> ClosedLoopRun:
    """Drive the closed loop ``closed`` (from close_loop) with ``scenario``."""
    wn = axis_natural_frequency(plant.mass, plant.stiffness, scenario.axis,
                                scenario.is_rotational)
    scenario = scenario.absolute(wn)
    b, _ = input_vector(ScenarioPlant(closed, plant.flotor_mass, plant.flotor_inertia,
                                      plant.mass, plant.stiffness), scenario)
    coef, s = scenario.exponent()
    t = scenario.time()
    a, bb, c, d = (np.asarray(m, float) for m in (closed.A, closed.B, closed.C, closed.D))
    y = exponential_response(a, bb @ b, c, d @ b, t, coef, s, steady=scenario.start == "steady")
    names = from_ct_list(closed.output_labels)
    disp, rot = y[:, _cols(names, "y.rel_pos")], y[:, _cols(names, "y.rel_rot")]
    iu = _cols(names, "u")
    cur = y[:, iu]
    coils = [names[i] for i in iu]
    j = int(np.argmax(np.max(np.abs(cur), axis=0))) if cur.size else 0
    sat = None
    if current_limit is not None and cur.size:
        sat = float(np.mean(np.any(np.abs(cur) > current_limit, axis=1)))
    return ClosedLoopRun(
        scenario.name, scenario.kind, t, disp, rot, cur, coils,
        float(np.max(np.abs(disp), initial=0.0)), float(np.max(np.abs(rot), initial=0.0)),
        float(np.max(np.abs(cur), initial=0.0)), coils[j] if coils else "", sat)


def scenario_runs(config, model, controller, names=None, current_limit=None
                  ) -> list[ClosedLoopRun]:
    """Closed-loop runs of the config's scenarios (``names``: a subset; default all)."""
    from ..models import second_order
    from ..scenarios import scenarios_of

    scen = scenarios_of(config)
    wanted = list(scen) if names is None else list(names)
    so = second_order(config)
    closed = close_loop(model, controller)
    plant = ScenarioPlant(closed, so.flotor_mass, so.flotor_inertia, so.mass, so.stiffness)
    return [closed_loop_run(closed, plant, scen[n], current_limit) for n in wanted]
