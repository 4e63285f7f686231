"""The ``disturbances:`` section: the stator disturbance environment.

Validates ``disturbances.environment`` (the only key of ``disturbances:``), in exactly one of
the forms::

    disturbances:
      environment: {preset: iss_representative}          # the default
      environment: {band_rms_ug: {centers_hz: [...], x: [...], y: [...], z: [...]}}
      environment: {psd_g2_per_hz: {frequency_hz: [...], x: [...], all: [...]}}

``all`` applies to every axis not given; ``source`` says where the numbers come from. The
PSDs these describe are computed by :mod:`aris_ctl.analysis.environment`.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import ValidationError, model_validator

from ...core.errors import ConfigError, validation_to_config_error
from ..schema import Strict
from .requirements import G0

AXES = ("x", "y", "z")
UG = 1e-6 * G0


class _AxisTable(Strict):
    x: list[float] | None = None
    y: list[float] | None = None
    z: list[float] | None = None
    all: list[float] | None = None

    def column(self, axis: str) -> list[float] | None:
        return getattr(self, axis) if getattr(self, axis) is not None else self.all


class BandTable(_AxisTable):
    """Band RMS levels in ug at one-third-octave band centers (Hz)."""

    centers_hz: list[float]


class PsdTable(_AxisTable):
    """One-sided acceleration PSD in g^2/Hz at frequencies (Hz, increasing)."""

    frequency_hz: list[float]


class Environment(Strict):
    """The ``disturbances.environment`` section."""

    preset: Literal["iss_representative"] | None = None
    band_rms_ug: BandTable | None = None
    psd_g2_per_hz: PsdTable | None = None
    source: str = ""

    @model_validator(mode="after")
    def _exactly_one(self):
        given = [k for k in ("preset", "band_rms_ug", "psd_g2_per_hz") if getattr(self, k)]
        if len(given) > 1:
            raise ValueError("give exactly one of preset, band_rms_ug, psd_g2_per_hz")
        table = self.band_rms_ug or self.psd_g2_per_hz
        if table is not None:
            grid = table.centers_hz if self.band_rms_ug else table.frequency_hz
            if len(grid) < 2 or np.any(np.diff(grid) <= 0) or min(grid) <= 0:
                raise ValueError("frequencies must be positive and increasing (2 or more)")
            for ax in AXES:
                col = table.column(ax)
                if col is None:
                    raise ValueError(f"no levels for axis {ax} (give {ax}: or all:)")
                if len(col) != len(grid) or min(col) < 0:
                    raise ValueError(f"axis {ax}: need {len(grid)} non-negative levels")
        return self


def parse_environment(config_or_dict) -> Environment:
    """Validate ``config.disturbances['environment']`` (or the section itself as a dict).

    Raises
    ------
    ConfigError
        With a key path such as ``disturbances.environment.band_rms_ug.x``.
    """
    if isinstance(config_or_dict, dict) or config_or_dict is None:
        data = config_or_dict
    else:
        data = (config_or_dict.disturbances or {}).get("environment")
    try:
        return Environment.model_validate(data or {"preset": "iss_representative"})
    except ValidationError as exc:
        raise validation_to_config_error(exc, prefix="disturbances.environment",
                                         model=Environment) from None


def parse_disturbances(config) -> Environment:
    """Validate a config's ``disturbances:`` mapping: only ``environment``, and that valid."""
    extra = set(config.disturbances) - {"environment"}
    if extra:
        raise ConfigError(f"disturbances.{sorted(extra)[0]}", "unknown key (expected "
                          "'environment')")
    return parse_environment(config)
