"""The ``controller:`` section: implementation facts of the flight (or lab) controller.

These are the numbers a design is flown with; ``check`` uses them for the delay-margin
requirement and the sampled-data loop, and the report prints them with their sources::

    controller:
      sample_rate: 1000 Hz               # rate of the control law
      computational_delay: 1 ms          # input-to-output latency (default: one sample)
      discretization: tustin             # tustin | zoh | matched (for a continuous design)
      prewarp: null                      # Tustin pre-warping frequency (e.g. "10 Hz")
      amplifier_bandwidth: 1 kHz         # coil current loop, first order (null: ideal)
      anti_alias: {corner: 300 Hz, order: 2}   # analog filter before the ADC (null: none)
      accelerometer_noise_ug_rthz: 1.0   # accelerometer floor, ug/sqrt(Hz)
      position_noise_um_rthz: 1.0        # relative-position sensor, um/sqrt(Hz)
      rotation_noise_urad_rthz: 2.0      # relative-rotation sensing, urad/sqrt(Hz)
      force_constant_tolerance: 0.1      # +-10 % coil force constant
      sources: {sample_rate: representative, ...}

Frequencies follow the config's unit rules (write ``Hz``; a bare number is rad/s). The noise
keys carry their unit in the name, so they do not depend on ``units: si|us``.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field, ValidationError, ValidationInfo, field_validator

from ...core.errors import validation_to_config_error
from .. import quantities as q
from ..base import Strict

NOISE_KEYS = ("accelerometer_noise_ug_rthz", "position_noise_um_rthz", "rotation_noise_urad_rthz")

# Every check is a field validator, so that the error names the key and echoes its value
# (``controller.sample_rate: ... (got '-5 Hz')``); defaults are valid and not re-checked.


class AntiAlias(Strict):
    corner: q.Frequency
    order: int = 2

    @field_validator("corner")
    @classmethod
    def _corner(cls, v):
        if not (v > 0 and np.isfinite(v)):
            raise ValueError("must be a positive frequency")
        return v

    @field_validator("order")
    @classmethod
    def _order(cls, v):
        if not 1 <= v <= 8:
            raise ValueError("must be 1..8")
        return v


class ControllerSpec(Strict):
    """Implementation facts; defaults are representative (marked so in ``sources``)."""

    sample_rate: q.Frequency = 2 * np.pi * 1000.0
    computational_delay: q.Time | None = None
    discretization: Literal["tustin", "zoh", "matched"] = "tustin"
    prewarp: q.Frequency | None = None
    amplifier_bandwidth: q.Frequency | None = None
    anti_alias: AntiAlias | None = None
    accelerometer_noise_ug_rthz: float = 1.0
    position_noise_um_rthz: float = 1.0
    rotation_noise_urad_rthz: float = 2.0
    force_constant_tolerance: float = 0.1
    sources: dict[str, str] = Field(default_factory=dict)

    @field_validator("sample_rate")
    @classmethod
    def _rate(cls, v):
        if not (np.isfinite(v) and v > 0):
            raise ValueError("must be a positive, finite frequency")
        return v

    @field_validator("computational_delay", "prewarp", "amplifier_bandwidth")
    @classmethod
    def _positive_or_null(cls, v):
        if v is not None and not (np.isfinite(v) and v > 0):
            raise ValueError("must be positive and finite (or null)")
        return v

    @field_validator("prewarp")
    @classmethod
    def _below_nyquist(cls, v, info: ValidationInfo):
        rate = info.data.get("sample_rate")  # absent when it was refused itself
        if v is not None and rate is not None and v >= rate / 2:
            raise ValueError(f"must be below the Nyquist frequency (sample_rate / 2 = "
                             f"{rate / (4 * np.pi):.6g} Hz)")
        return v

    @field_validator(*NOISE_KEYS)
    @classmethod
    def _noise(cls, v):
        if not (np.isfinite(v) and v > 0):
            raise ValueError("must be positive and finite")
        return v

    @field_validator("force_constant_tolerance")
    @classmethod
    def _tolerance(cls, v):
        if not 0 <= v < 1:
            raise ValueError("must be in [0, 1) (a relative tolerance)")
        return v

    @property
    def sample_rate_hz(self) -> float:
        return self.sample_rate / (2 * np.pi)

    @property
    def prewarp_hz(self) -> float | None:
        """The Tustin pre-warping frequency in Hz (None: not pre-warped)."""
        return None if self.prewarp is None else self.prewarp / (2 * np.pi)

    @property
    def delay_s(self) -> float:
        """The computational delay in seconds (one sample when not given)."""
        return self.computational_delay if self.computational_delay is not None \
            else 1.0 / self.sample_rate_hz

    @property
    def required_delay_margin_s(self) -> float:
        """Twice the computational delay plus half a sample (the ZOH's average lag)."""
        return 2.0 * self.delay_s + 0.5 / self.sample_rate_hz


def parse_controller(config_or_dict, units: str | None = None) -> ControllerSpec:
    """Validate ``config.controller`` (or a dict); missing means the representative defaults."""
    if isinstance(config_or_dict, dict) or config_or_dict is None:
        data, units = config_or_dict, units or "si"
    else:
        data = getattr(config_or_dict, "controller", None)
        units = units or getattr(config_or_dict, "units", "si")
    try:
        return ControllerSpec.model_validate(data or {}, context={"units": units})
    except ValidationError as exc:
        raise validation_to_config_error(exc, prefix="controller", model=ControllerSpec) from None
