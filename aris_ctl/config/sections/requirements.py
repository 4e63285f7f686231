"""The ``requirements:`` section: requirement schemas and their curves, each with its source.

Config keys (all optional; every requirement has ``enabled: true`` by default)::

    requirements:
      isolation:        {corner: 0.01 Hz, end: 10 Hz, attenuation_db: 60, f_max: 10 Hz,
                         axes: [x, y, z], point: E, margin_db: 0}
      iss_vibratory:    {level_ug: 1.8, f_min: 0.01 Hz, f_max: 300 Hz, band_base: 10,
                         axes: [x, y, z], point: E}
      budgets:          {rattlespace: null, current_limit: null, sigma: 3}
      margins:          {gain_db: 6, phase_deg: 30, disk_gain_db: 6, disk_phase_deg: 35,
                         delay_factor: 2, sampled_data: true, at: [input, output],
                         loosened: false}
      time_domain:      {scenarios: []}                # names of simulation: scenarios
      robustness:       {stability: false, margin: 1.0}

Frequencies follow the project's unit rules (SI rad/s for bare numbers; write ``"0.01 Hz"``).

References
----------
.. [1] Calhoun, P. C., Hampton, R. D., "Optimal Control Design Using an H2 Method for the
   Glovebox Integrated Microgravity Isolation Technology (g-LIMIT)", AIAA 2002-5020: the
   isolation requirement, attenuation of 20 dB/decade from 0.01 Hz to 10 Hz, x1000 at 10 Hz.
.. [2] SSP 41000, *System Specification for the International Space Station*, sec. 3.2.1.1.2
   (ISS vibratory requirement, one-third-octave band RMS, 0.01-300 Hz), as processed and
   plotted by NASA's Principal Investigator Microgravity Services (PIMS), e.g. Jules et al.,
   *ISS Increment 6/8 Microgravity Environment Summary Report*, NASA/TM-2006-213896.
.. [3] IEC 61260-1:2014 / ANSI S1.11-2004 (one-third-octave bands, see
   :mod:`aris_ctl.analysis.bands`).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field, ValidationError, field_validator, model_validator

from ...core.errors import validation_to_config_error
from .. import quantities as q
from ..members import unique_axes
from ..schema import Strict

G0 = 9.80665  # standard gravity, m/s^2 (1 ug = 9.80665e-6 m/s^2)
TWO_PI = 2.0 * np.pi
Axis = Literal["x", "y", "z"]

ISOLATION_SOURCE = ("Calhoun & Hampton, AIAA 2002-5020: 20 dB/decade attenuation from 0.01 Hz "
                    "to 10 Hz, x1000 (-60 dB) at 10 Hz")
ISS_SOURCE = ("ISS vibratory requirement (SSP 41000), one-third-octave band RMS 0.01-300 Hz, "
              "as PIMS processes it: level_ug (f <= 0.1 Hz), 10*level_ug/Hz * f "
              "(0.1-100 Hz), 1000*level_ug (above 100 Hz)")


def _hz(*pairs: tuple[str, float]) -> str:
    """``corner 0.01 Hz, end 20 Hz`` from (key, rad/s) pairs: the values of an order check."""
    return ", ".join(f"{key} {value / TWO_PI:.6g} Hz" for key, value in pairs)


def _require_flag(section: str, requirement) -> None:
    """Loosening a default requirement needs ``loosened: true`` (then check and the report
    print LOOSENED); tightening never does. Raises ValueError naming each weakened key with
    its value."""
    weaker = requirement.loosened_keys()
    if weaker and not requirement.loosened:
        given = ", ".join(f"{k} = {_shown(k, getattr(requirement, k))}" for k in weaker)
        raise ValueError(f"{given} loosen(s) the default {section} requirement; set "
                         f"requirements.{section}.loosened: true to do so explicitly")


def _shown(key: str, value):
    if key in ("corner", "end", "f_max", "f_min", "knee_low", "knee_high"):
        return f"{value / TWO_PI:.4g} Hz"   # rad/s inside
    return [str(v) for v in value] if isinstance(value, list) else value


class IsolationRequirement(Strict):
    """Transmissibility limit |a_flotor / a_stator| per translational axis.

    0 dB at ``corner``, falling linearly in dB versus log10(f) to ``-attenuation_db`` at ``end``
    (the default 60 dB over the three decades 0.01-10 Hz is the 20 dB/decade of [1]_), then
    flat at ``-attenuation_db`` up to ``f_max``. No limit below ``corner`` or above ``f_max``.
    [1]_ states the requirement on 0.01-10 Hz only, so ``f_max`` defaults to ``end`` (10 Hz);
    set ``f_max: 300 Hz`` to hold x1000 up to the top of the ISS band.
    """

    enabled: bool = True
    corner: q.Frequency = TWO_PI * 0.01
    end: q.Frequency = TWO_PI * 10.0
    attenuation_db: float = 60.0
    f_max: q.Frequency = TWO_PI * 10.0
    axes: list[Axis] = Field(default_factory=lambda: ["x", "y", "z"])
    point: str = "E"
    margin_db: float = 0.0
    loosened: bool = False
    source: str = ISOLATION_SOURCE

    @field_validator("corner", "end", "f_max")
    @classmethod
    def _positive(cls, v):
        if not v > 0:
            raise ValueError("frequency must be positive")
        return v

    @field_validator("attenuation_db")
    @classmethod
    def _attenuation(cls, v):
        if not v > 0:
            raise ValueError("must be positive (dB of attenuation at end)")
        return v

    @field_validator("axes")
    @classmethod
    def _axes(cls, v):
        return unique_axes(v, "to judge none, set enabled: false")

    @model_validator(mode="after")
    def _order(self):
        # defaults take part (f_max 10 Hz = end), so this is not a field check
        if not 0 < self.corner < self.end <= self.f_max:
            raise ValueError("need 0 < corner < end <= f_max; have " + _hz(
                ("corner", self.corner), ("end", self.end), ("f_max", self.f_max)))
        return self

    @model_validator(mode="after")
    def _no_silent_loosening(self):
        _require_flag("isolation", self)
        return self

    def loosened_keys(self) -> list[str]:
        """The keys that weaken the default line: off, fewer axes, a later corner, a
        shallower or shorter line, less attenuation or a negative margin."""
        d = IsolationRequirement.model_construct()   # the defaults, unvalidated
        out = [k for k in ("enabled",) if not self.enabled]
        out += ["axes"] if set(self.axes) < {"x", "y", "z"} else []
        out += ["corner"] if self.corner > d.corner * (1 + 1e-12) else []
        out += ["end"] if self.end > d.end * (1 + 1e-12) else []
        out += ["f_max"] if self.f_max < d.f_max * (1 - 1e-12) else []
        out += ["attenuation_db"] if self.attenuation_db < d.attenuation_db else []
        out += ["margin_db"] if self.margin_db < d.margin_db else []
        return out

    @property
    def slope_db_per_decade(self) -> float:
        return self.attenuation_db / np.log10(self.end / self.corner)

    def limit_db(self, f_hz) -> np.ndarray:
        """Limit in dB at ``f_hz`` (NaN outside [corner, f_max])."""
        f = np.asarray(f_hz, dtype=float)
        fc, fe, fm = self.corner / TWO_PI, self.end / TWO_PI, self.f_max / TWO_PI
        slope = -self.slope_db_per_decade * np.log10(np.maximum(f, 1e-300) / fc)
        out = np.where(f <= fe, slope, -self.attenuation_db)
        return np.where((f >= fc * (1 - 1e-12)) & (f <= fm * (1 + 1e-12)), out, np.nan)


class IssVibratoryRequirement(Strict):
    """ISS vibratory requirement: RMS acceleration limit per one-third-octave band [2]_.

    ``level_ug`` is the flat level up to 0.1 Hz; the curve is continuous: ``10*level_ug`` per Hz
    times the band center from 0.1 to 100 Hz, ``1000*level_ug`` above. Default 1.8 ug, the
    level PIMS draws on every ISS one-third-octave plot (the system-level requirement a
    payload's measured or predicted environment is judged against); 1.6 ug is the vehicle-only
    allocation often quoted. Use 1.6 for the stricter vehicle-only figure.
    """

    enabled: bool = True
    level_ug: float = 1.8
    f_min: q.Frequency = TWO_PI * 0.01
    f_max: q.Frequency = TWO_PI * 300.0
    knee_low: q.Frequency = TWO_PI * 0.1
    knee_high: q.Frequency = TWO_PI * 100.0
    band_base: Literal[10, 2] = 10
    axes: list[Axis] = Field(default_factory=lambda: ["x", "y", "z"])
    point: str = "E"
    margin_db: float = 0.0
    loosened: bool = False
    source: str = ISS_SOURCE

    @field_validator("level_ug")
    @classmethod
    def _level(cls, v):
        if not v > 0:
            raise ValueError("must be positive (ug)")
        return v

    @field_validator("axes")
    @classmethod
    def _axes(cls, v):
        return unique_axes(v, "to judge none, set enabled: false")

    @model_validator(mode="after")
    def _order(self):
        if not 0 < self.f_min < self.knee_low < self.knee_high < self.f_max:
            raise ValueError("need 0 < f_min < knee_low < knee_high < f_max; have " + _hz(
                ("f_min", self.f_min), ("knee_low", self.knee_low),
                ("knee_high", self.knee_high), ("f_max", self.f_max)))
        return self

    @model_validator(mode="after")
    def _no_silent_loosening(self):
        _require_flag("iss_vibratory", self)
        return self

    def loosened_keys(self) -> list[str]:
        """The keys that raise or shorten the default curve: off, fewer axes, a higher level,
        a later f_min or earlier f_max, a lower knee_low or a higher knee_high (the curve
        rises from knee_low to knee_high: both widen it), a negative margin."""
        d = IssVibratoryRequirement.model_construct()
        out = [k for k in ("enabled",) if not self.enabled]
        out += ["axes"] if set(self.axes) < {"x", "y", "z"} else []
        out += ["level_ug"] if self.level_ug > d.level_ug else []
        out += ["f_min"] if self.f_min > d.f_min * (1 + 1e-12) else []
        out += ["f_max"] if self.f_max < d.f_max * (1 - 1e-12) else []
        out += ["knee_low"] if self.knee_low < d.knee_low * (1 - 1e-12) else []
        out += ["knee_high"] if self.knee_high > d.knee_high * (1 + 1e-12) else []
        out += ["margin_db"] if self.margin_db < d.margin_db else []
        return out

    def limit_rms(self, center_hz) -> np.ndarray:
        """Band RMS limit in m/s^2 at band centers ``center_hz``."""
        f = np.asarray(center_hz, dtype=float)
        lo, hi = self.knee_low / TWO_PI, self.knee_high / TWO_PI
        shape = np.clip(f, lo, hi) / lo
        return self.level_ug * 1e-6 * G0 * shape


class BudgetRequirement(Strict):
    """Relative-displacement and coil-current budgets from the disturbance environment.

    ``rattlespace`` is the allowed relative displacement (one side, m) of the flotor mass
    center; ``current_limit`` the allowed coil current (A). The ``sigma``-multiple of the RMS
    is compared with the limit (3 sigma: Gaussian peak estimate). A limit left ``null`` is
    computed and reported but not judged. The relative displacement of the named flotor points
    (translation plus rotation times the lever arm, per axis) is judged against the
    rattlespace too (``budget.rel_disp_points.<axis>``): ``points`` null (default) judges
    every one (``E``, ``cm`` and the ``sensors.points``); a list that leaves one out loosens
    the requirement (the others are then reported, ``...unlisted``).
    """

    enabled: bool = True
    rattlespace: q.Length | None = None
    current_limit: q.Current | None = None
    sigma: float = 3.0
    points: list[str] | None = None
    loosened: bool = False

    @model_validator(mode="after")
    def _no_silent_loosening(self):
        _require_flag("budgets", self)
        return self

    def loosened_keys(self) -> list[str]:
        """Off, a smaller multiple of the RMS than 3 sigma (the limits are the config's
        own: any value is a requirement the defaults do not have), or the mass centre or E
        left out of ``points`` (as :meth:`TimeDomainRequirement.loosened_keys`)."""
        return ([k for k in ("enabled",) if not self.enabled]
                + (["sigma"] if self.sigma < 3.0 else []) + _points_loosened(self))

    @field_validator("rattlespace", "current_limit")
    @classmethod
    def _positive(cls, v):
        if v is not None and not v > 0:
            raise ValueError("must be positive (or null: reported, not judged)")
        return v

    @field_validator("sigma")
    @classmethod
    def _sigma(cls, v):
        if not v > 0:
            raise ValueError("must be positive (the multiple of the RMS judged)")
        return v


MARGIN_SOURCE = ("classical 6 dB / 30 deg loop-at-a-time and 6 dB / 35 deg disk margins, "
                 "the usual flight-control minimums (MIL-DTL-9490E sec. 3.1.3.6; Seiler, "
                 "Packard, Gahinet, IEEE CSM 40(5) 2020); delay margin 2 x latency + T/2")
MARGIN_DEFAULTS = {"gain_db": 6.0, "phase_deg": 30.0, "disk_gain_db": 6.0,
                   "disk_phase_deg": 35.0, "delay_factor": 2.0}


class MarginRequirement(Strict):
    """Stability-robustness requirements, judged by default.

    ``gain_db`` / ``phase_deg``: loop-at-a-time classical margins (each way) at every plant
    input and output; ``disk_gain_db`` / ``disk_phase_deg``: the simultaneous (all loops at
    once) disk margin at the plant input and output; ``delay_factor``: the delay margin must
    exceed ``delay_factor`` x the computational delay plus half a sample; ``sampled_data``:
    the loop sampled at ``controller.sample_rate`` with its delay must be stable and, for a
    continuous design, keep the disk minimum at the plant input (``margins.sampled_disk``).

    A config may tighten any value. Loosening one (a smaller number, ``null``, or switching
    a check off) needs ``loosened: true``, and ``check`` and the report then say so.
    """

    enabled: bool = True
    gain_db: float | None = MARGIN_DEFAULTS["gain_db"]
    phase_deg: float | None = MARGIN_DEFAULTS["phase_deg"]
    disk_gain_db: float | None = MARGIN_DEFAULTS["disk_gain_db"]
    disk_phase_deg: float | None = MARGIN_DEFAULTS["disk_phase_deg"]
    delay_factor: float | None = MARGIN_DEFAULTS["delay_factor"]
    sampled_data: bool = True
    at: list[Literal["input", "output"]] = Field(default_factory=lambda: ["input", "output"])
    loosened: bool = False
    source: str = MARGIN_SOURCE

    @model_validator(mode="after")
    def _no_silent_loosening(self):
        for key in MARGIN_DEFAULTS:
            value = getattr(self, key)
            if value is not None and not (np.isfinite(value) and value >= 0):
                raise ValueError(f"{key} must be a finite, non-negative number (or null)")
        _require_flag("margins", self)
        return self

    def loosened_keys(self) -> list[str]:
        """The keys below their defaults (reported in red when ``loosened``)."""
        out = [k for k, d in MARGIN_DEFAULTS.items()
               if getattr(self, k) is None or getattr(self, k) < d]
        out += [k for k in ("enabled", "sampled_data") if not getattr(self, k)]
        return out + (["at"] if set(self.at) != {"input", "output"} else [])


class TimeDomainRequirement(Strict):
    """Closed-loop peaks of the listed ``simulation`` scenarios against the budgets.

    For each scenario the linear closed loop is simulated; the peak relative displacement
    |y.rel_pos| per axis is judged against ``budgets.rattlespace`` and the peak coil current
    against ``budgets.current_limit`` (limits left null are reported only). The peak relative
    displacement of the named flotor points (translation plus rotation times the lever arm)
    is judged against the rattlespace too (``time_domain.<scenario>.rattlespace_points``):
    ``points`` null (default) judges every one (``E``, ``cm`` and the ``sensors.points``);
    a list that leaves one out loosens the requirement (the others are then reported).
    """

    enabled: bool = True
    scenarios: list[str] = Field(default_factory=list)
    points: list[str] | None = None
    loosened: bool = False

    @model_validator(mode="after")
    def _no_silent_loosening(self):
        _require_flag("time_domain", self)
        return self

    def loosened_keys(self) -> list[str]:
        """Off (the listed scenarios' peaks are then not judged), or the mass centre or E
        left out of ``points`` (a ``sensors.points`` name left out: checked with the config,
        :func:`aris_ctl.config.sections.check_references`)."""
        return ([] if self.enabled else ["enabled"]) + _points_loosened(self)


def _points_loosened(requirement) -> list[str]:
    """``["points"]`` when a ``points`` list leaves out the mass centre or E; with
    ``loosened: true`` an explicit list is marked (the config may name more points)."""
    listed = requirement.points
    if listed is not None and (requirement.loosened or not {"E", "cm"} <= set(listed)):
        return ["points"]
    return []


class RobustnessRequirement(Strict):
    """Robust stability over the config's ``uncertainty:`` ranges (mu analysis).

    Off by default (it needs an ``uncertainty:`` section and costs about a minute); when on,
    ``check`` passes it only if the *proven* margin 1/mu_upper is at least ``margin`` times
    the configured ranges (:mod:`aris_ctl.analysis.robustness`).
    """

    stability: bool = False
    margin: float = Field(default=1.0, gt=0, allow_inf_nan=False)


class Requirements(Strict):
    """The ``requirements:`` section."""

    isolation: IsolationRequirement = Field(default_factory=IsolationRequirement)
    iss_vibratory: IssVibratoryRequirement = Field(default_factory=IssVibratoryRequirement)
    budgets: BudgetRequirement = Field(default_factory=BudgetRequirement)
    margins: MarginRequirement = Field(default_factory=MarginRequirement)
    time_domain: TimeDomainRequirement = Field(default_factory=TimeDomainRequirement)
    robustness: RobustnessRequirement = Field(default_factory=RobustnessRequirement)


def parse_requirements(config_or_dict, units: str | None = None) -> Requirements:
    """Validate ``config.requirements`` (or a plain dict); missing means all defaults.

    Raises
    ------
    ConfigError
        With a key path such as ``requirements.isolation.corner``.
    """
    data, units = _section(config_or_dict, "requirements", units)
    try:
        return Requirements.model_validate(data or {}, context={"units": units})
    except ValidationError as exc:
        raise validation_to_config_error(exc, prefix="requirements", model=Requirements) from None


def _section(config_or_dict, key: str, units: str | None):
    if isinstance(config_or_dict, dict) or config_or_dict is None:
        return config_or_dict, units or "si"
    return getattr(config_or_dict, key), units or getattr(config_or_dict, "units", "si")
