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


def _linear_steady_state(a, bw_plant, plant_maps, controller, bw, coef, s) -> np.ndarray:
    """[x; x_k] at t = 0 of the unsaturated loop's sinusoidal steady state (``start:
    steady``): Re(c (sI - A_cl)^-1 B_cl b), the loop closed as in :func:`saturated_run`.

    ``plant_maps`` = (B_u, C_y, D_yu, D_yw) of the model, ``controller`` = (A_k, B_k, C_k, D_k),
    ``bw_plant`` the model's B over every input, ``bw`` the scenario's input vector.
    """
    bu, cy, dyu, dyw = plant_maps
    ak, bk, ck, dk = controller
    m = np.linalg.inv(np.eye(dk.shape[0]) - dk @ dyu)   # u = m (C_k x_k + D_k (C_y x + D_yw w))
    ux, uk, uw = m @ dk @ cy, m @ ck, m @ dk @ dyw @ bw
    a_cl = np.block([[a + bu @ ux, bu @ uk], [bk @ (cy + dyu @ ux), ak + bk @ dyu @ uk]])
    b_cl = np.concatenate([bw_plant @ bw + bu @ uw, bk @ (dyw @ bw + dyu @ uw)])
    return np.real(coef * np.linalg.solve(s * np.eye(len(a_cl)) - a_cl, b_cl.astype(complex)))


def saturated_run(model, controller, plant: ScenarioPlant, scenario, limit: float
                  ) -> ClosedLoopRun:
    """The same scenario with every coil current clipped at +-``limit`` (nonlinear loop).

    x' = A x + B_u sat(u) + B_w w(t), y = C_y x + D_yu sat(u) + D_yw w(t), controller
    x_k' = A_k x_k + B_k y, u = C_k x_k + D_k y, integrated with scipy's LSODA on the scenario
    grid. A controller feedthrough D_k with the accelerometer's D_yu makes u implicit; it is
    solved by fixed-point iteration (a contraction when ||D_k D_yu|| < 1, checked). The run
    starts at rest, or (``start: steady``) at the unsaturated loop's steady state, as
    :func:`closed_loop_run` does: the two agree while no current reaches the limit.
    """
    from scipy.integrate import solve_ivp

    from .systems import as_statespace

    m, k = as_statespace(model, "model"), as_statespace(controller, "controller")
    scenario, bw, coef, s = _resolve(m, plant, scenario)
    ins, outs = list(m.input_labels), list(m.output_labels)
    iu, iy = [ins.index(n) for n in k.output_labels], [outs.index(n) for n in k.input_labels]
    a, b, c, d = (np.asarray(x, float) for x in (m.A, m.B, m.C, m.D))
    ak, bk, ck, dk = (np.asarray(x, float).reshape(sh) for x, sh in zip(
        (k.A, k.B, k.C, k.D), ((k.nstates,) * 2, (k.nstates, k.ninputs),
                               (k.noutputs, k.nstates), (k.noutputs, k.ninputs)), strict=True))
    bu, dyu, cy = b[:, iu], d[np.ix_(iy, iu)], c[iy]
    if dk.size and np.linalg.norm(dk @ dyu, 2) >= 1:
        raise ValueError("controller feedthrough x accelerometer feedthrough >= 1: "
                         "the saturated loop is not well posed")
    n = a.shape[0]

    def currents(x, xk, w):
        u = ck @ xk + dk @ (cy @ x + d[iy] @ w)
        for _ in range(50 if dk.any() else 1):
            u_new = ck @ xk + dk @ (cy @ x + dyu @ np.clip(u, -limit, limit) + d[iy] @ w)
            if np.allclose(u_new, u, rtol=1e-12, atol=1e-15):
                break
            u = u_new
        return np.clip(u, -limit, limit)

    def rhs(t, z):
        x, xk = z[:n], z[n:]
        w = np.real(coef * np.exp(s * t)) * bw
        u = currents(x, xk, w)
        y = cy @ x + dyu @ u + d[iy] @ w
        return np.concatenate([a @ x + bu @ u + b @ w, ak @ xk + bk @ y])

    t = scenario.time()
    z0 = np.zeros(n + k.nstates)
    if scenario.start == "steady":
        z0 = _linear_steady_state(a, b, (bu, cy, dyu, d[iy]), (ak, bk, ck, dk), bw, coef, s)
    sol = solve_ivp(rhs, (t[0], t[-1]), z0, t_eval=t, method="LSODA", rtol=1e-8, atol=1e-12)
    if not sol.success:
        raise ValueError(f"the saturated loop could not be integrated: {sol.message}")
    z = sol.y.T
    w_t = np.outer(np.real(coef * np.exp(s * t)), bw)
    u_t = np.array([currents(zi[:n], zi[n:], wi) for zi, wi in zip(z, w_t, strict=True)])
    y_all = z[:, :n] @ c.T + u_t @ d[:, iu].T + w_t @ d.T
    at_limit = float(np.mean(np.any(np.abs(u_t) >= limit * (1 - 1e-9), axis=1)))
    return _result(scenario, t, from_ct_list(outs), y_all, u_t,
                   from_ct_list(k.output_labels), at_limit)
