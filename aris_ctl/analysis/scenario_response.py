"""Exact linear responses of the simulation scenarios (:mod:`aris_ctl.config.sections.scenarios`).

Every run starts from the zero relative state (flotor at home, at rest relative to the stator),
as the truth models of section 7 do (figs. 4, 13); with base motion A sin(w t) the stator, and so
the flotor, start with the velocity A w n, which shows as a free oscillation at the isolation
modes on top of the steady response.

Forces and moments enter the model as the direct-disturbance accelerations of
docs/conventions.md (a_d = F / m_F, alpha_d = J_F^-1 M), base motion as the stator
acceleration a_in = -A w^2 sin(w t) n (alpha_in likewise).

Every input is Re(c e^{s t}) times a constant vector, so the response of
x_dot = A x + B u is computed in closed form (:func:`exponential_response`): the particular
solution Re(c (sI - A)^-1 B b e^{s t}) plus the homogeneous solution e^{A t} x_h(0), evaluated
with the exact transition matrix e^{A h} of the uniform grid. No numerical integration.

References
----------
.. [1] ARIS seed (Rupert, Hampton, Beech, NASA TM), section 7, eqs. 60-64.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.linalg import expm

from ..config.sections.scenarios import AXES, Scenario
from ..core.errors import ConfigError
from ..core.signals import from_ct_list
from ..models import build_model_with_info, second_order

# SI unit of each scenario kind's waveform (Scenario.waveform: force, moment, base displacement
# or rotation, stator acceleration, coil current), for the CSV headers
EXCITATION_UNIT = {"impulse_force": "N", "sine_force": "N", "impulse_moment": "N m",
                   "sine_moment": "N m", "base_translation": "m", "base_rotation": "rad",
                   "impulse_base": "m/s^2", "sine_current": "A"}


@dataclass
class ScenarioPlant:
    """A linear model with what a scenario needs to drive it."""

    system: Any  # A..D with signal labels: NamedMatrices of the mim2 model, or a closed loop
    flotor_mass: float
    flotor_inertia: np.ndarray
    mass: np.ndarray  # generalized mass M (rigid.py eq. R1)
    stiffness: np.ndarray  # generalized stiffness K


def plant_for(config) -> ScenarioPlant:
    """The mass-center-state (``mim2``) model of a config, ready for :func:`run_linear_scenario`.

    The model is the :class:`~aris_ctl.models.statespace.NamedMatrices` of the build (its
    ``to_control()`` gives the StateSpace): a scenario needs only A..D and the signal names,
    and ``simulate`` then never imports python-control (scipy.signal, matplotlib.pyplot: ~2 s).
    """
    model = second_order(config)
    system = build_model_with_info(config, states="mim2", matrices_only=True)[0]
    return ScenarioPlant(system, model.flotor_mass,
                         model.flotor_inertia, model.mass, model.stiffness)


@dataclass
class TimeResponse:
    """Time histories of one scenario run (SI units; arrays have one row per sample).

    The one result type of a scenario, open loop (:func:`run_linear_scenario`, the nonlinear
    :func:`aris_ctl.simulation.nonlinear.run_nonlinear_scenario`) or closed loop
    (:func:`aris_ctl.analysis.timeresp.section7_responses`). ``outputs`` holds the recorded
    outputs named by ``output_names`` (dotted, e.g. ``u.coil1``); a closed-loop run fills
    ``displacement`` / ``rotation`` / ``acceleration`` from its outputs and documents the source.
    """

    scenario: Scenario
    time: np.ndarray
    input_names: list[str]
    inputs: np.ndarray  # (N, k) model inputs actually applied (w.a_d.*, w.alpha_in.*, ...)
    excitation: np.ndarray  # (N,) the scalar waveform of the scenario (force, moment, ...)
    displacement: np.ndarray  # (N, 3) relative displacement of F* (stator components)
    rotation: np.ndarray  # (N, 3) relative rotation theta
    acceleration: np.ndarray  # (N, 3) inertial acceleration of F*
    response: np.ndarray  # (N,) displacement (or rotation) along the scenario axis
    output_names: list[str] = field(default_factory=list)
    outputs: np.ndarray | None = None  # (N, n_out) every output of the model
    natural_frequency: float | None = None  # w_n used for frequency_ratio

    def columns(self) -> tuple[list[str], np.ndarray]:
        """(header, (N, 15) array): time, excitation, response, displacement, rotation and
        acceleration components, e.g. for a CSV file; each name carries its SI unit
        (``t [s]``, ``excitation [N]``: the unit of the scenario kind's amplitude)."""
        rotational = self.scenario.is_rotational
        header = ["t [s]", f"excitation [{EXCITATION_UNIT[self.scenario.kind]}]",
                  f"response [{'rad' if rotational else 'm'}]"]
        for label, unit in (("disp", "m"), ("rot", "rad"), ("acc", "m/s^2")):
            header += [f"{label}.{a} [{unit}]" for a in AXES]
        data = np.column_stack([self.time, self.excitation, self.response, self.displacement,
                                self.rotation, self.acceleration])
        return header, data

    def output(self, name: str) -> np.ndarray | None:
        """The (N,) history of the output ``name`` (either spelling), None if not recorded."""
        name = name.replace(":", ".")
        if self.outputs is None or name not in self.output_names:
            return None
        return self.outputs[:, self.output_names.index(name)]


def axis_natural_frequency(mass: np.ndarray, stiffness: np.ndarray, axis, rotational: bool,
                           mode: int | None = None) -> float:
    """w_n [rad/s] for ``frequency_ratio``: an undamped mode of M rho'' + K rho = 0 (eq. R1).

    By default the mode with the largest effective-mass fraction on the excited coordinate
    e = [n, 0] (or [0, n]): (phi' M e)^2 / ((phi' M phi)(e' M e)); ``mode`` (1-based, modes in
    ascending frequency) picks one explicitly. For the decoupled single-DOF cases of section 7
    this is sqrt(k/m). (The Rayleigh quotient sqrt(e' K e / e' M e) used before is not a mode of
    a coupled flotor: 1.4617 rad/s on ARIS y between modes at 1.265 and 1.705.)
    """
    e = np.zeros(6)
    start = 3 if rotational else 0
    e[start:start + 3] = axis
    m, k = np.asarray(mass, float), np.asarray(stiffness, float)
    lam, phi = np.linalg.eig(np.linalg.solve(m, k))
    order = np.argsort(lam.real)
    lam, phi = lam.real[order], np.real(phi[:, order])
    if mode is not None:
        if not 1 <= mode <= 6:
            raise ConfigError("simulation.mode", "expected a mode number 1..6", mode)
        j = mode - 1
    else:
        share = [(p @ m @ e) ** 2 / max(p @ m @ p, 1e-300) for p in phi.T]
        j = int(np.argmax(share))
    return float(np.sqrt(max(lam[j], 0.0)))


def input_vector(plant: ScenarioPlant, scenario: Scenario) -> tuple[np.ndarray, list[str]]:
    """b with u(t) = b * (scalar input of Scenario.exponent), over the system's inputs."""
    names = from_ct_list(plant.system.input_labels)
    if scenario.kind == "sine_current":
        return _current_vector(names, scenario.coils), names
    n = np.asarray(scenario.axis)
    if scenario.kind.endswith("force"):
        group, values = "w.a_d", n / plant.flotor_mass
    elif scenario.kind.endswith("moment"):
        group, values = "w.alpha_d", np.linalg.solve(plant.flotor_inertia, n)
    elif scenario.kind in ("base_translation", "impulse_base"):
        group, values = "w.a_in", n
    else:
        group, values = "w.alpha_in", n
    b = np.zeros(len(names))
    for axis, value in zip(AXES, values, strict=True):
        if value == 0.0:
            continue  # a model (or closed loop) may lack the inputs a scenario does not drive
        if f"{group}.{axis}" not in names:
            raise ConfigError("simulation.axis", f"the model has no input {group}.{axis}")
        b[names.index(f"{group}.{axis}")] = value
    return b, names


def _current_vector(names: list[str], coils: dict[str, float]) -> np.ndarray:
    b = np.zeros(len(names))
    for coil, weight in coils.items():
        if f"u.{coil}" not in names:
            have = [n.removeprefix("u.") for n in names if n.startswith("u.")]
            raise ConfigError(f"simulation.coils.{coil}", f"no coil of that name; have {have}")
        b[names.index(f"u.{coil}")] = weight
    return b


def exponential_response(a, b, c, d, t, coef: complex, s: complex, steady: bool = False
                         ) -> np.ndarray:
    """Outputs (N, n_out) of x_dot = A x + B u, y = C x + D u, x(0) = 0, u = Re(coef e^{st}) b_vec.

    ``b`` here is B @ b_vec (n,) and ``d`` is D @ b_vec. Exact: particular solution plus
    e^{A t} times the homogeneous initial state, stepped with e^{A h} on the uniform grid ``t``.
    An exponent on an undamped pole of A (resonance) has no particular solution: from rest the
    response (growing as t e^{st}) is that of A augmented with the input's own exosystem
    (:func:`_resonant_response`); with ``steady`` it is refused (ConfigError).
    """
    n = a.shape[0]
    shift = s * np.eye(n) - a
    # an input exponent on a pole of A (undamped, or a pure integrator for s = 0) has no
    # particular solution; judged by the distance to the nearest eigenvalue, not cond(sI - A),
    # which the spread of time scales (mHz centering to kHz filters) alone makes large
    poles = np.linalg.eigvals(a) if n else np.zeros(0)
    if poles.size and np.min(np.abs(poles - s)) <= 1e-9 * max(1.0, abs(s)):
        if not steady:
            return _resonant_response(a, b, c, d, t, coef, s)
        raise ConfigError("simulation.frequency", "the input frequency is an undamped pole of "
                          "the model; the steady response does not exist")
    xp = coef * np.linalg.solve(shift, b.astype(complex))
    growth = np.exp(s * t)
    y_part = np.real(np.outer(growth, c @ xp + d * coef))
    if steady:
        return y_part
    step = expm(a * (t[1] - t[0])) if len(t) > 1 else np.eye(n)
    xh = np.empty((len(t), n))
    xh[0] = -np.real(xp)
    for k in range(1, len(t)):
        xh[k] = step @ xh[k - 1]
    return y_part + xh @ c.T


def _resonant_response(a, b, c, d, t, coef: complex, s: complex) -> np.ndarray:
    """:func:`exponential_response` from rest with s on a pole of A: the input v = coef e^{st}
    is the state (Re v, Im v) of v' = s v, and [x, Re v, Im v] is stepped exactly with the
    matrix exponential of the augmented system on the uniform grid."""
    n = a.shape[0]
    big = np.zeros((n + 2, n + 2))
    big[:n, :n], big[:n, n] = a, b
    big[n:, n:] = [[s.real, -s.imag], [s.imag, s.real]]
    step = expm(big * (t[1] - t[0])) if len(t) > 1 else np.eye(n + 2)
    z = np.empty((len(t), n + 2))
    z[0] = 0.0
    z[0, n:] = coef.real, coef.imag
    for k in range(1, len(t)):
        z[k] = step @ z[k - 1]
    return z[:, :n] @ c.T + np.outer(z[:, n], d)


def _columns(names: list[str], prefix: str) -> list[int]:
    return [names.index(f"{prefix}.{a}") for a in AXES]


def run_linear_scenario(model, scenario: Scenario, natural_frequency: float | None = None
                        ) -> TimeResponse:
    """Exact response of the linear model to a scenario.

    Parameters
    ----------
    model : ScenarioPlant or a config (ArisConfig / MimConfig)
        A config is turned into a plant with :func:`plant_for`.
    scenario : Scenario
        From :func:`scenario_of` / :func:`parse_scenario`.
    natural_frequency : float, optional
        w_n for ``frequency_ratio`` [rad/s]; default :func:`axis_natural_frequency`.

    Returns
    -------
    TimeResponse
    """
    plant = model if isinstance(model, ScenarioPlant) else plant_for(model)
    if natural_frequency is None:
        natural_frequency = axis_natural_frequency(plant.mass, plant.stiffness, scenario.axis,
                                                   scenario.is_rotational, scenario.mode)
    scenario = scenario.absolute(natural_frequency)
    sys = plant.system
    bvec, input_names = input_vector(plant, scenario)
    coef, s = scenario.exponent()
    t = scenario.time()
    y = exponential_response(sys.A, sys.B @ bvec, sys.C, sys.D @ bvec, t, coef, s,
                             steady=scenario.start == "steady")
    out_names = from_ct_list(sys.output_labels)
    disp = y[:, _columns(out_names, "x.x_a")]
    rot = y[:, _columns(out_names, "y.rel_rot")]
    axis = np.asarray(scenario.axis)
    return TimeResponse(
        scenario, t, input_names, np.outer(np.real(coef * np.exp(s * t)), bvec),
        scenario.waveform(t), disp, rot, y[:, _columns(out_names, "a.cm")],
        (rot if scenario.is_rotational else disp) @ axis, out_names, y, natural_frequency)
