"""Closed-loop time responses of the config's scenarios and their peaks.

The loop u = K y is closed by name (:func:`~.closed_loop.close_loop`) and driven by a scenario
(:mod:`aris_ctl.config.sections.scenarios`: impulse force/moment A e^{-dt} on the flotor,
sinusoidal force, moment or base motion) through the same input map as the open-loop runs; the
response is the exact one of :func:`~.scenario_response.exponential_response` (particular
solution plus the matrix exponential on the time grid), so the peaks are those at the grid
points.

Peaks: relative displacement |y.rel_pos.*| and rotation |y.rel_rot.*| per axis, coil current
|u.*| per coil; with ``current_limit`` the fraction of time a coil would be saturated; and the
relative displacement of every named flotor point P (``E``, ``cm``, ``sensors.points``),
d_P = d + theta x (r_P - r_pos) from the same run (small rotations, as the model's outputs):
a rack that rotates moves its top farther than its bottom, where y.rel_pos is measured.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core.signals import from_ct_list
from .closed_loop import close_loop
from .scenario_response import (
    ScenarioPlant,
    axis_natural_frequency,
    exponential_response,
    input_vector,
)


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
    point_peaks: dict[str, float] = field(default_factory=dict)  # named point -> peak |d_P|


def _cols(names, prefix):
    return [i for i, n in enumerate(names) if n.startswith(prefix + ".")]


def _resolve(system, plant: ScenarioPlant, scenario):
    """(scenario with w_n resolved, input vector over ``system``'s inputs, c, s) of a run."""
    wn = axis_natural_frequency(plant.mass, plant.stiffness, scenario.axis,
                                scenario.is_rotational, scenario.mode)
    scenario = scenario.absolute(wn)
    b, _ = input_vector(ScenarioPlant(system, plant.flotor_mass, plant.flotor_inertia,
                                      plant.mass, plant.stiffness), scenario)
    return (scenario, b, *scenario.exponent())


def _result(scenario, t, names, y, cur, coils, limited) -> ClosedLoopRun:
    """Peaks of a run; ``names`` (dotted) label the columns of ``y``; ``limited`` is the
    fraction of samples with a coil at/over its limit (None: no limit)."""
    disp, rot = y[:, _cols(names, "y.rel_pos")], y[:, _cols(names, "y.rel_rot")]
    j = int(np.argmax(np.max(np.abs(cur), axis=0))) if cur.size else 0
    return ClosedLoopRun(
        scenario.name, scenario.kind, t, disp, rot, cur, coils,
        float(np.max(np.abs(disp), initial=0.0)), float(np.max(np.abs(rot), initial=0.0)),
        float(np.max(np.abs(cur), initial=0.0)), coils[j] if coils else "", limited)


def closed_loop_run(closed, plant: ScenarioPlant, scenario, current_limit=None
                    ) -> ClosedLoopRun:
    """Drive the closed loop ``closed`` (from close_loop) with ``scenario``."""
    scenario, b, coef, s = _resolve(closed, plant, scenario)
    t = scenario.time()
    a, bb, c, d = (np.asarray(m, float) for m in (closed.A, closed.B, closed.C, closed.D))
    y = exponential_response(a, bb @ b, c, d @ b, t, coef, s, steady=scenario.start == "steady")
    names = from_ct_list(closed.output_labels)
    iu = _cols(names, "u")
    cur = y[:, iu]
    over = None
    if current_limit is not None and cur.size:
        over = float(np.mean(np.any(np.abs(cur) > current_limit, axis=1)))
    return _result(scenario, t, names, y, cur, [names[i] for i in iu], over)


def scenario_runs(config, model, controller, names=None, current_limit=None
                  ) -> list[ClosedLoopRun]:
    """Closed-loop runs of the config's scenarios (``names``: a subset; default all)."""
    from ..config.sections.scenarios import scenarios_of
    from ..models import second_order

    scen = scenarios_of(config)
    wanted = list(scen) if names is None else list(names)
    so = second_order(config)
    closed = close_loop(model, controller)
    plant = ScenarioPlant(closed, so.flotor_mass, so.flotor_inertia, so.mass, so.stiffness)
    return with_point_peaks([closed_loop_run(closed, plant, scen[n], current_limit)
                             for n in wanted], config)


def with_point_peaks(runs: list[ClosedLoopRun], config) -> list[ClosedLoopRun]:
    """``runs`` with :attr:`ClosedLoopRun.point_peaks` filled (module docstring).

    >>> import numpy as np
    >>> run = ClosedLoopRun("r", "k", np.zeros(1), np.array([[1e-3, 0, 0]]),
    ...                     np.array([[0, 2e-3, 0]]), np.zeros((1, 0)), [], 1e-3, 2e-3, 0, "")
    >>> top = {"top": np.array([0.0, 0.0, 2.0])}   # theta_y 2 mrad moves x at 2 m by 4 mm
    >>> round(point_peaks(run, top)["top"], 6)
    0.005
    """
    from ..models import point_offsets

    offsets = point_offsets(config)
    for run in runs:
        run.point_peaks = point_peaks(run, offsets)
    return runs


def point_peaks(run: ClosedLoopRun, offsets: dict[str, np.ndarray]) -> dict[str, float]:
    """Peak |component| of d_P = d + theta x r_P over the run, for each offset r_P."""
    if not run.displacement.size or run.rotation.shape != run.displacement.shape:
        return {}
    return {name: float(np.max(np.abs(run.displacement + np.cross(run.rotation, r)),
                               initial=0.0)) for name, r in offsets.items()}
