"""The ``simulation:`` section: the test inputs (scenarios) of ``simulate`` and ``check``.

Validates ``simulation:`` in one of two forms, one scenario (a mapping with ``kind``,
``amplitude``, ``duration`` and optionally ``name``, ``axis``, ``decay``, ``frequency`` or
``frequency_ratio``, ``zeta``, ``samples``, ``start``, ``mode``, ``coils``, ``description``)
or ``scenarios: {name: {...}, ...}``. A scenario is one of the ARIS seed's section 7 test
inputs, kept general so that the linear model (:mod:`aris_ctl.analysis.scenario_response`)
and the nonlinear one (:mod:`aris_ctl.simulation.nonlinear`) run the same objects
(:data:`SECTION7`: the TM's five, the defaults of the report's section-7 page):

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
frequency of the excited coordinate
(:func:`aris_ctl.analysis.scenario_response.axis_natural_frequency`) unless the caller gives
one. ``zeta`` is the damping ratio the case is meant to have (the truth model of
:mod:`aris_ctl.simulation.verify` uses it; a simulation ignores it). Values are read in the
config's unit system like every other key and converted to SI by the project's pint path
(:mod:`aris_ctl.config.quantities`).

References
----------
.. [1] ARIS seed (Rupert, Hampton, Beech, NASA TM), section 7, eqs. 60-64.
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    ValidationInfo,
    field_validator,
    model_validator,
)

from ...core.errors import ConfigError, validation_to_config_error
from ...core.io import check_name
from .. import quantities as q

KINDS = ("impulse_force", "impulse_moment", "sine_force", "sine_moment", "base_translation",
         "base_rotation", "impulse_base", "sine_current")
AMPLITUDE_DIMENSION = {"impulse_force": "force", "impulse_moment": "moment",
                       "sine_force": "force", "sine_moment": "moment",
                       "base_translation": "length", "base_rotation": "angle",
                       "impulse_base": "acceleration", "sine_current": "current"}
AXES = "xyz"
MAX_SAMPLES = 1_000_000
# a sine is sampled at least this often a period, an impulse A e^{-dt} as often per 2 pi / d
# (the samples are exact, the plotted curve and the peaks read from them are not beyond it);
# raised by itself up to AUTO_SAMPLES
SAMPLES_PER_PERIOD = 10
AUTO_SAMPLES = 100_001


class Scenario(BaseModel):
    """One test input (SI values). Build it with :func:`parse_scenario`."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str = "default"
    kind: Literal["impulse_force", "impulse_moment", "sine_force", "sine_moment",
                  "base_translation", "base_rotation", "impulse_base", "sine_current"]
    amplitude: float  # in the unit of AMPLITUDE_DIMENSION[kind] (converted by _amplitude)
    axis: list[float] = Field(default_factory=lambda: [0.0, 1.0, 0.0])
    decay: q.Frequency = 100.0  # d of eqs. 60-61 [1/s]
    frequency: q.Frequency | None = None  # w [rad/s]
    frequency_ratio: q.Dimensionless | None = None  # w / w_n
    zeta: q.Dimensionless | None = None
    duration: q.Time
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

    @field_validator("amplitude", mode="before")
    @classmethod
    def _amplitude(cls, v, info: ValidationInfo):
        kind = info.data.get("kind")
        if kind not in AMPLITUDE_DIMENSION:
            return v  # the kind is reported; nothing to convert against
        return q.quantity_to_si(v, AMPLITUDE_DIMENSION[kind],
                                (info.context or {}).get("units", "si"))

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
        object.__setattr__(self, "samples", self._samples_resolving_the_period())
        return self

    def _samples_resolving_the_period(self) -> int:
        """``samples``, raised to SAMPLES_PER_PERIOD a period 2 pi / w of a sine of known
        frequency, or a "period" 2 pi / d of an impulse A e^{-d t} (up to AUTO_SAMPLES: e.g.
        --frequency '1e9 Hz' drew an aliased curve, its peaks read between the crests; an
        impulse of decay 100 1/s over --duration '1e7 s' fell between the first two samples,
        its peak reported as 5e-21 m instead of 1.6 mm).

        Raises
        ------
        ValueError
            More than AUTO_SAMPLES would be needed (the scenario's own ``samples`` may be set
            up to MAX_SAMPLES).
        """
        impulse = self.kind.startswith("impulse")
        rate = self.decay if impulse else self.frequency
        if rate is None or not rate > 0:
            return self.samples
        periods = rate * self.duration / (2 * math.pi)
        needed = math.ceil(SAMPLES_PER_PERIOD * periods) + 1
        if needed <= self.samples:
            return self.samples
        if needed > AUTO_SAMPLES:
            what = (f"an impulse decaying at {rate:.4g} 1/s" if impulse else
                    f"a sine of {rate / (2 * math.pi):.4g} Hz")
            raise ValueError(f"{what} over {self.duration:.4g} s is {periods:.4g} periods "
                             f"(2 pi / rate): at {SAMPLES_PER_PERIOD} samples a period that is "
                             f"{needed:.4g} samples, more than {AUTO_SAMPLES}; shorten the "
                             f"duration, lower the {'decay' if impulse else 'frequency'} or "
                             f"set samples (<= {MAX_SAMPLES}) in the scenario")
        return needed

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
        out = self.model_copy(update={"frequency": self.frequency_ratio * natural_frequency,
                                      "frequency_ratio": None})
        try:
            object.__setattr__(out, "samples", out._samples_resolving_the_period())
        except ValueError as exc:
            raise ConfigError("simulation", str(exc)) from None
        return out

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
    kind = raw.get("kind")
    if kind not in KINDS:
        raise ConfigError(f"{path}.kind", f"expected one of {', '.join(KINDS)}", kind)
    try:
        scenario = Scenario.model_validate(raw, context={"units": units})
    except ValidationError as exc:
        raise validation_to_config_error(exc, prefix=path, model=Scenario) from None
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
        raise validation_to_config_error(exc, prefix="simulation", model=Scenario) from None


# The ARIS seed's section-7 disturbances, all along or about the second stator axis (xi_2 = y),
# in SI as the TM quotes them (US units in parentheses). Defined only here: the defaults of
# section7_scenarios (and so of the report's time-response page) for a config that has no
# scenario of the kind. The sinusoids are at the seed's natural frequencies, 0.7346 rad/s
# (translation, 7.1) and 0.4241 rad/s (rotation, 7.3), i.e. frequency ratio 1 of figs. 6 and 15,
# as absolute frequencies: a closed loop has no single w_n to take a ratio of.
SECTION7: tuple[dict[str, Any], ...] = (
    {"name": "impulse_force", "kind": "impulse_force", "amplitude": 444.82, "decay": 100.0,
     "description": "impulsive force A e^-dt along y (A = 444.82 N, d = 100/s), seed eq. 60"},
    # eq. 60: F = A e^{-d t}, A = 100 lbf, d = 100 1/s
    {"name": "sine_force", "kind": "sine_force", "amplitude": 13.34, "frequency": 0.7346,
     "description": "sinusoidal force 13.34 N along y at 0.7346 rad/s, seed sec. 7.2"},
    # sec. 7.2: 3 lbf sinusoid at w_n
    {"name": "impulse_moment", "kind": "impulse_moment", "amplitude": 135.58, "decay": 100.0,
     "description": "impulsive moment A e^-dt about y (A = 135.58 N m, d = 100/s), seed eq. 61"},
    # eq. 61: M = A e^{-d t}, A = 100 lbf ft, d = 100 1/s
    {"name": "base_translation", "kind": "base_translation", "amplitude": 0.00635,
     "frequency": 0.7346,
     "description": "stator translation 0.635 cm sin(wt) along y, w = 0.7346 rad/s, sec. 7.5"},
    # sec. 7.5: stator displacement 0.25 in sin(w t)
    {"name": "base_rotation", "kind": "base_rotation", "amplitude": 0.001, "frequency": 0.4241,
     "description": "stator rotation 0.001 rad sin(wt) about y, w = 0.4241 rad/s, sec. 7.6"},
    # sec. 7.6: stator rotation 0.001 rad sin(w t)
)
SECTION7_GRID = {"axis": "y", "duration": 60.0, "samples": 6001}  # 60 s at 0.01 s


def section7_scenarios(config=None) -> list[Scenario]:
    """The five section-7 disturbances of :data:`SECTION7`, in its order.

    For each kind the config's own scenario is taken when it has one (the scenario named after
    the kind, else the first of that kind), otherwise the TM default of :data:`SECTION7` (on
    :data:`SECTION7_GRID`). ``config`` may be None or lack ``simulation``: all defaults.

    Examples
    --------
    >>> [s.name for s in section7_scenarios()]
    ['impulse_force', 'sine_force', 'impulse_moment', 'base_translation', 'base_rotation']
    >>> section7_scenarios()[0].amplitude, section7_scenarios()[0].decay
    (444.82, 100.0)
    """
    have = scenarios_of(config) if getattr(config, "simulation", None) else {}
    chosen = []
    for default in SECTION7:
        kind = default["kind"]
        mine = [s for s in have.values() if s.kind == kind]
        named = have.get(default["name"])
        if named is not None and named.kind == kind:
            chosen.append(named)
        elif mine:
            chosen.append(mine[0])
        else:
            chosen.append(parse_scenario({**SECTION7_GRID, **default}, "si",
                                         f"SECTION7.{default['name']}"))
    return chosen
