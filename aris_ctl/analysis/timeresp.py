"""Closed-loop time responses to the ARIS seed's section-7 verification disturbances.

The five disturbances are :class:`~aris_ctl.config.sections.scenarios.Scenario` objects, from
:func:`~aris_ctl.config.sections.scenarios.section7_scenarios`: the config's own scenario of each
kind (``impulse_force``, ``sine_force``, ``impulse_moment``, ``base_translation``,
``base_rotation``) when it has one, otherwise the TM default of
:data:`~aris_ctl.config.sections.scenarios.SECTION7` (along/about y: F = A e^{-dt} with
A = 444.82 N, d = 100 1/s, eq. 60; 13.34 N sin(wt), sec. 7.2; M = A e^{-dt} with A = 135.58 N m,
eq. 61; stator translation 0.635 cm sin(wt), sec. 7.5; stator rotation 0.001 rad sin(wt),
sec. 7.6; w the seed's 0.7346 and 0.4241 rad/s, frequency ratio 1 of figs. 6 and 15).

Each is simulated exactly on the closed loop with
:func:`~aris_ctl.analysis.scenario_response.exponential_response`: u(t) = Re(c e^{st}) b with
(c, s) of :meth:`Scenario.exponent` and b of
:func:`~aris_ctl.analysis.scenario_response.input_vector` (``w:a_d`` = F/m_F,
``w:alpha_d`` = J_F^-1 M, base motion as the stator acceleration ``w:a_in`` = -X w^2 sin(wt) n,
the stator starting at rest relative to a uniformly moving frame). A ``frequency_ratio`` refers
to the passive plant's mode (:func:`~aris_ctl.analysis.scenario_response.axis_natural_frequency`
of the config), as in :mod:`.timedomain`.

The impulses start from the zero state. The sinusoids start, by default, from the loop's
periodic steady state when the loop is asymptotically stable (``start="auto"``): from rest,
a sinusoid of zero mean still leaves a mean velocity (X w for a base translation X sin(wt),
F/(m w) for a force), and the flotor drifts with it until the centering loop catches up --
on the shipped ARIS design about 1 m in 60 s for 0.25 in at 1 Hz, which says nothing about
isolation. ``start="rest"`` gives the from-rest runs of the TM's open-loop cases.

References
----------
.. [1] Rupert, Hampton, Beech, "A Kane's Dynamics Model for the Active Rack Isolation System,
   Part Three", NASA TM (the ARIS seed), sec. 7, eqs. 60-61.
"""

from __future__ import annotations

import control as ct
import numpy as np

from ..config.sections.scenarios import AXES, Scenario, section7_scenarios
from ..core.errors import ConfigError
from ..core.signals import from_ct_list
from .scenario_response import (
    ScenarioPlant,
    TimeResponse,
    axis_natural_frequency,
    exponential_response,
    input_vector,
)

# output groups kept in TimeResponse.outputs: relative motion, accelerations, every current
RECORDED = ("x.x_a", "y.rel_pos", "y.rel_rot", "a.E", "a.cm", "a.alpha", "u")


def recorded_outputs(closed: ct.StateSpace) -> list[str]:
    """Dotted names of the recorded outputs (groups :data:`RECORDED`), in the loop's order."""
    return [n for n in from_ct_list(closed.output_labels)
            if any(n.startswith(g + ".") for g in RECORDED)]


def _vector_output(names: list[str], y: np.ndarray, groups: tuple[str, ...]) -> np.ndarray:
    """(N, 3) of the first group whose x, y, z outputs are all recorded, else zeros."""
    for g in groups:
        cols = [f"{g}.{a}" for a in AXES]
        if all(c in names for c in cols):
            return y[:, [names.index(c) for c in cols]]
    return np.zeros((y.shape[0], 3))


def closed_loop_response(closed: ct.StateSpace, scenario: Scenario, mass: float, inertia,
                         natural_frequency: float | None = None) -> TimeResponse:
    """Exact response of the closed loop to one scenario, from the zero state.

    Parameters
    ----------
    closed : control.StateSpace
        From :func:`~aris_ctl.analysis.closed_loop.close_loop` (inputs ``w:*``).
    scenario : Scenario
    mass, inertia : float, array (3, 3)
        Flotor mass m_F [kg] and central inertia J_F [kg m^2] (the input map).
    natural_frequency : float, optional
        w_n of a ``frequency_ratio`` scenario [rad/s].

    Returns
    -------
    TimeResponse
        ``outputs``: the :func:`recorded_outputs`. ``displacement``: ``x.x_a`` (the relative
        displacement of F*), or the sensed ``y.rel_pos`` when the loop has no ``x.x_a``;
        ``rotation``: ``y.rel_rot``; ``acceleration``: ``a.cm``; each zeros when the loop has
        no such output. ``response``: displacement (rotation) along the scenario axis.
    """
    if scenario.frequency_ratio is not None:
        if natural_frequency is None:
            raise ConfigError(f"simulation.scenarios.{scenario.name}.frequency_ratio",
                              "needs the natural frequency of a config's model")
        scenario = scenario.absolute(natural_frequency)
    # the generalized mass and stiffness are not needed to drive the loop
    plant = ScenarioPlant(closed, float(mass), np.asarray(inertia, float), None, None)
    bvec, input_names = input_vector(plant, scenario)
    names = recorded_outputs(closed)
    rows = [from_ct_list(closed.output_labels).index(n) for n in names]
    a, b, c, d = (np.asarray(m, float) for m in (closed.A, closed.B, closed.C, closed.D))
    coef, s = scenario.exponent()
    t = scenario.time()
    y = exponential_response(a, b @ bvec, c[rows], d[rows] @ bvec, t, coef, s,
                             steady=scenario.start == "steady")
    disp = _vector_output(names, y, ("x.x_a", "y.rel_pos"))
    rot = _vector_output(names, y, ("y.rel_rot",))
    return TimeResponse(
        scenario, t, input_names, np.outer(np.real(coef * np.exp(s * t)), bvec),
        scenario.waveform(t), disp, rot, _vector_output(names, y, ("a.cm",)),
        (rot if scenario.is_rotational else disp) @ np.asarray(scenario.axis), names, y,
        natural_frequency)


def _natural_frequencies(config, scenarios: list[Scenario]) -> list[float | None]:
    """w_n of every ``frequency_ratio`` scenario (the passive plant's mode), else None."""
    if all(s.frequency_ratio is None for s in scenarios):
        return [None] * len(scenarios)
    from ..models import second_order

    so = second_order(config)
    return [None if s.frequency_ratio is None else
            axis_natural_frequency(so.mass, so.stiffness, s.axis, s.is_rotational, s.mode)
            for s in scenarios]


def section7_responses(closed: ct.StateSpace, config=None, *, mass: float | None = None,
                       inertia=None, duration: float | None = None,
                       samples: int | None = None, start: str = "auto") -> list[TimeResponse]:
    """The five section-7 scenarios (module docstring) on the closed loop.

    Parameters
    ----------
    closed : control.StateSpace
        From :func:`~aris_ctl.analysis.closed_loop.close_loop` (inputs ``w:*``).
    config : ArisConfig or MimConfig, optional
        Its scenarios of the five kinds replace the TM defaults
        (:func:`~aris_ctl.config.sections.scenarios.section7_scenarios`); its flotor gives
        ``mass`` and ``inertia``. Anything with ``flotor`` (and optionally ``simulation``) will do.
    mass, inertia : float, array (3, 3), optional
        Flotor mass m_F [kg] and central inertia J_F [kg m^2]; default the config's flotor.
    duration, samples : optional
        Override every scenario's time grid.
    start : {"auto", "rest", "steady"}
        Where the sinusoids start (module docstring): ``auto`` is ``steady`` on an
        asymptotically stable loop, ``rest`` otherwise.

    Returns
    -------
    list of TimeResponse
        In the order of :data:`~aris_ctl.config.sections.scenarios.SECTION7`; see
        :func:`closed_loop_response`.
    """
    flotor = getattr(config, "flotor", None)
    if mass is None or inertia is None:
        if flotor is None:
            raise ConfigError("flotor", "section7_responses needs the flotor mass and inertia")
        mass = float(flotor.mass) if mass is None else mass
        inertia = flotor.inertia_matrix() if inertia is None else inertia
    if start not in ("auto", "rest", "steady"):
        raise ConfigError("start", "expected auto, rest or steady", start)
    if start == "auto":
        stable = closed.nstates == 0 or np.linalg.eigvals(closed.A).real.max() < 0
        start = "steady" if stable else "rest"
    grid = {k: v for k, v in (("duration", duration), ("samples", samples)) if v is not None}
    scenarios = [s.model_copy(update={**grid, "start": "rest" if s.kind.startswith("impulse")
                                      else start}) for s in section7_scenarios(config)]
    return [closed_loop_response(closed, s, mass, inertia, w)
            for s, w in zip(scenarios, _natural_frequencies(config, scenarios), strict=True)]
