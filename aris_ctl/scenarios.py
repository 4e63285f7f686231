"""Simulation scenarios (the ``simulation:`` key) and their exact linear responses.

A scenario is one of the ARIS seed's section 7 test inputs, kept general so that the linear
model here and the nonlinear model of :mod:`aris_ctl.models.symbolic` run the same objects:

=================  ==================================================  ====================
kind               input (t >= 0, zero initial relative state)          amplitude unit
=================  ==================================================  ====================
impulse_force      F = A e^{-d t} n at F* (eq. 60)                      force
impulse_moment     M = A e^{-d t} n (eq. 61)                            moment
sine_force         F = A sin(w t) n at F* (section 7.2)                 force
sine_moment        M = A sin(w t) n (section 7.4)                       moment
base_translation   stator displacement A sin(w t) n (section 7.5)       length
base_rotation      stator rotation A sin(w t) n (section 7.6)           angle
impulse_base       stator acceleration a_in = A e^{-d t} n (a station   acceleration
                   transient such as a crew push-off)
sine_current       coil currents A sin(w t) c_k on the coils named in   current
                   ``coils`` (weights c_k): the current -> motion
                   channel, e.g. the nonlinear ARIS assemblies
=================  ==================================================  ====================

n is the unit ``axis`` (``x``, ``y``, ``z`` of the stator frame or a 3-vector). ``frequency``
(rad/s, or a quantity such as ``"0.1 Hz"``) or ``frequency_ratio`` w/w_n; w_n is the natural
frequency of the excited coordinate (:func:`axis_natural_frequency`) unless the caller gives
one. ``zeta`` is the damping ratio the case is meant to have (the truth model of
:mod:`aris_ctl.simulation.verify` uses it; a simulation ignores it). Values are read in the
config's unit system like every other key.

Every run starts from the zero relative state (flotor at home, at rest relative to the stator),
as the truth models of section 7 do (figs. 4, 13); with base motion A sin(w t) the stator, and so
the flotor, start with the velocity A w n, which shows as a free oscillation at the isolation
modes on top of the steady response.

Forces and moments enter the model as the direct-disturbance accelerations of
docs/conventions.md (a_d = F / m_F, alpha_d = J_F^-1 M), base motion as the stator
acceleration a_in = -A w^2 sin(w t) n (alpha_in likewise).

Every input above is Re(c e^{s t}) times a constant vector, so the response of
x_dot = A x + B u is computed in closed form (:func:`exponential_response`): the particular
solution Re(c (sI - A)^-1 B b e^{s t}) plus the homogeneous solution e^{A t} x_h(0), evaluated
with the exact transition matrix e^{A h} of the uniform grid. No numerical integration.

References
----------
.. [1] ARIS seed (Rupert, Hampton, Beech, NASA TM), section 7, eqs. 60-64.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator
from scipy.linalg import expm

from .config.loader import validation_to_config_error
from .core.errors import ConfigError
from .core.io import check_name
from .core.signals import from_ct_list
from .core.units import to_si

KINDS = ("impulse_force", "impulse_moment", "sine_force", "sine_moment", "base_translation",
         "base_rotation", "impulse_base", "sine_current")
AMPLITUDE_DIMENSION = {"impulse_force": "force", "impulse_moment": "moment",
                       "sine_force": "force", "sine_moment": "moment",
                       "base_translation": "length", "base_rotation": "angle",
                       "impulse_base": "acceleration", "sine_current": "current"}
AXES = "xyz"
MAX_SAMPLES = 1_000_000


class Scenario(BaseModel):
    """One test input (SI values). Build it with :func:`parse_scenario`."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str = "default"
    kind: Literal["impulse_force", "impulse_moment", "sine_force", "sine_moment",
                  "base_translation", "base_rotation", "impulse_base", "sine_current"]
    amplitude: float
    axis: list[float] = Field(default_factory=lambda: [0.0, 1.0, 0.0])
    decay: float = 100.0  # d of eqs. 60-61 [1/s]
    frequency: float | None = None  # w [rad/s]
    frequency_ratio: float | None = None  # w / w_n
    zeta: float | None = None
    duration: float
    samples: int = 2001
    # "rest": every state zero at t = 0 (the start-up transient is part of the run);
    # "steady": the sinusoidal steady state only (quasi-steady base motion, the particular
    # solution of the exact response; an impulse has none, so "steady" is refused for it).
    start: Literal["rest", "steady"] = "rest"
    # the mode w_n of frequency_ratio refers to (1-based, ascending); default: the mode with the
    # largest participation on the excited axis (axis_natural_frequency)
    mode: int | None = None
    # sine_current: weight of each coil's current (name -> weight; the amplitude scales all)
    coils: dict[str, float] | None = None
    description: str = ""

    @field_validator("axis", mode="before")
    @classmethod
    def _unit_axis(cls, v):
        if isinstance(v, str):
            if v not in AXES:
                raise ValueError("axis must be x, y, z or a 3-vector")
            return np.eye(3)[AXES.index(v)].tolist()
        vec = np.asarray(v, dtype=float)
        if vec.shape != (3,) or not np.linalg.norm(vec) > 0:
            raise ValueError("axis must be x, y, z or a nonzero 3-vector")
        return (vec / np.linalg.norm(vec)).tolist()

    @field_validator("decay", "duration")
    @classmethod
    def _positive(cls, v):
        if not v > 0:
            raise ValueError("must be positive")
        return v

    @field_validator("samples")
    @classmethod
    def _enough_samples(cls, v):
        # the response is (samples x outputs) floats: a million rows is ~0.5 GB on ARIS
        if not 2 <= v <= MAX_SAMPLES:
            raise ValueError(f"samples must be between 2 and {MAX_SAMPLES}")
        return v

    @field_validator("zeta", "frequency", "frequency_ratio")
    @classmethod
    def _nonnegative(cls, v):
        if v is not None and v < 0:
            raise ValueError("must not be negative")
        return v

    @model_validator(mode="after")
    def _frequency_given(self):
        sine = not self.kind.startswith("impulse")
        if sine and (self.frequency is None) == (self.frequency_ratio is None):
            raise ValueError(f"{self.kind} needs exactly one of 'frequency' or "
                             "'frequency_ratio'")
        if (self.kind == "sine_current") != (self.coils is not None):
            raise ValueError("'coils' (coil name -> current weight) goes with kind "
                             "sine_current, and only with it")
        if not sine and self.start == "steady":
            raise ValueError("start: steady needs a sinusoidal scenario (an impulse has no "
                             "steady state)")
        return self

    @property
    def is_rotational(self) -> bool:
        return self.kind in ("impulse_moment", "sine_moment", "base_rotation")

    @property
    def is_base_motion(self) -> bool:
        return self.kind.startswith("base_")

    def time(self) -> np.ndarray:
        return np.linspace(0.0, self.duration, self.samples)

    def absolute(self, natural_frequency: float) -> Scenario:
        """The same scenario with ``frequency_ratio`` turned into ``frequency``."""
        if self.frequency_ratio is None:
            return self
        return self.model_copy(update={"frequency": self.frequency_ratio * natural_frequency,
                                       "frequency_ratio": None})

    def exponent(self) -> tuple[complex, complex]:
        """(c, s) with the scalar waveform Re(c e^{s t}); base motion gives its acceleration."""
        if self.kind.startswith("impulse"):
            return complex(self.amplitude), complex(-self.decay)
        if self.frequency is None:
            raise ValueError("resolve frequency_ratio first (Scenario.absolute)")
        w = self.frequency
        if self.is_base_motion:  # d^2/dt^2 (A sin wt) = -A w^2 sin wt = Re(i A w^2 e^{iwt})
            return 1j * self.amplitude * w**2, 1j * w
        return -1j * self.amplitude, 1j * w  # A sin wt = Re(-i A e^{iwt})

    def waveform(self, t) -> np.ndarray:
        """The scalar input of the table above: force, moment or base displacement/rotation."""
        t = np.asarray(t, float)
        if self.kind.startswith("impulse"):
            return self.amplitude * np.exp(-self.decay * t)
        return self.amplitude * np.sin(self.frequency * t)


_CONVERTED = {"decay": "frequency", "frequency": "frequency", "duration": "time",
              "frequency_ratio": "dimensionless", "zeta": "dimensionless"}


def parse_scenario(raw: dict, units: str = "si", path: str = "simulation") -> Scenario:
    """Validate one scenario mapping (values in ``units`` or quantity strings) -> SI Scenario.

    Raises
    ------
    ConfigError
        With the key path, e.g. ``simulation.amplitude``.
    """
    if not isinstance(raw, dict):
        raise ConfigError(path, "expected a mapping with at least 'kind', 'amplitude', "
                          "'duration'")
    data = dict(raw)
    kind = data.get("kind")
    if kind not in KINDS:
        raise ConfigError(f"{path}.kind", f"expected one of {', '.join(KINDS)}", kind)
    dims = {**_CONVERTED, "amplitude": AMPLITUDE_DIMENSION[kind]}
    for key, dim in dims.items():
        if data.get(key) is not None:
            try:
                data[key] = to_si(data[key], dim, units)
            except ValueError as exc:
                raise ConfigError(f"{path}.{key}", str(exc), raw[key]) from None
    try:
        scenario = Scenario.model_validate(data)
    except ValidationError as exc:
        raise validation_to_config_error(exc, prefix=path) from None
    # the name names the CSV and PNG files of simulate: refused here, not made safe later
    check_name(scenario.name, path if "name" not in raw else f"{path}.name")
    return scenario


def scenarios_of(config) -> dict[str, Scenario]:
    """Every scenario of a config's ``simulation:`` key.

    Two forms: one scenario (a mapping with ``kind``), or ``scenarios: {name: {...}, ...}``.
    """
    sim = config.simulation
    if not sim:
        return {}
    if "scenarios" in sim:
        if not isinstance(sim["scenarios"], dict) or set(sim) - {"scenarios"}:
            raise ConfigError("simulation.scenarios", "expected a mapping of name -> scenario "
                              "(and no other key beside it)")
        return {name: parse_scenario({"name": name, **(body or {})}, config.units,
                                     f"simulation.scenarios.{name}")
                for name, body in sim["scenarios"].items()}
    scenario = parse_scenario(sim, config.units)
    return {scenario.name: scenario}


def scenario_of(config, name: str | None = None, **overrides: Any) -> Scenario:
    """The scenario called ``name`` (the only one if ``name`` is None), with SI overrides.

    ``overrides`` (``amplitude``, ``frequency``, ``duration``, ``samples``, ...) are SI values,
    e.g. from command-line options; None values are ignored.
    """
    found = scenarios_of(config)
    if not found:
        raise ConfigError("simulation", "the config has no scenario")
    if name is None:
        if len(found) > 1:
            raise ConfigError("simulation", f"several scenarios, name one of {sorted(found)}")
        scenario = next(iter(found.values()))
    elif name not in found:
        raise ConfigError("simulation", f"no scenario named {name!r}; have {sorted(found)}")
    else:
        scenario = found[name]
    update = {k: v for k, v in overrides.items() if v is not None}
    if "frequency" in update:
        update["frequency_ratio"] = None
    try:
        return Scenario.model_validate({**scenario.model_dump(), **update})
    except ValidationError as exc:
        raise validation_to_config_error(exc, prefix="simulation") from None


# --- the linear response -------------------------------------------------------------------

@dataclass
class ScenarioPlant:
    """A linear model with what a scenario needs to drive it."""

    system: Any  # control.StateSpace of build_model(config, states="mim2")
    flotor_mass: float
    flotor_inertia: np.ndarray
    mass: np.ndarray  # generalized mass M (rigid.py eq. R1)
    stiffness: np.ndarray  # generalized stiffness K


def plant_for(config) -> ScenarioPlant:
    """The mass-center-state (``mim2``) model of a config, ready for :func:`run_linear_scenario`."""
    from .models import build_model, second_order

    model = second_order(config)
    return ScenarioPlant(build_model(config, states="mim2"), model.flotor_mass,
                         model.flotor_inertia, model.mass, model.stiffness)


@dataclass
class TimeResponse:
    """Time histories of one scenario run (SI units; arrays have one row per sample)."""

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
        acceleration components, e.g. for a CSV file."""
        header = ["t", "excitation", "response"]
        for label in ("disp", "rot", "acc"):
            header += [f"{label}.{a}" for a in AXES]
        data = np.column_stack([self.time, self.excitation, self.response, self.displacement,
                                self.rotation, self.acceleration])
        return header, data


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
    names = from_ct_list(plant.system.input_labels)
    b = np.zeros(len(names))
    for axis, value in zip(AXES, values, strict=True):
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
    """
    n = a.shape[0]
    shift = s * np.eye(n) - a
    # an input exponent on a pole of A (undamped, or a pure integrator for s = 0) has no
    # particular solution; judged by the distance to the nearest eigenvalue, not cond(sI - A),
    # which the spread of time scales (mHz centering to kHz filters) alone makes large
    poles = np.linalg.eigvals(a) if n else np.zeros(0)
    if poles.size and np.min(np.abs(poles - s)) <= 1e-9 * max(1.0, abs(s)):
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
