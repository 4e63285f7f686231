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
        return self


PREFIX = "disturbances.environment"


def check_table(env: Environment) -> None:
    """The grid and level lists of a table environment, each error naming its own list.

    Raises
    ------
    ConfigError
        E.g. ``disturbances.environment.band_rms_ug.all`` for a column of the wrong length
        (the list that was given, ``all`` or the axis), or one entry of it that is negative.
    """
    key = "band_rms_ug" if env.band_rms_ug is not None else "psd_g2_per_hz"
    table = getattr(env, key)
    if table is None:
        return
    grid_key = "centers_hz" if key == "band_rms_ug" else "frequency_hz"
    grid = getattr(table, grid_key)
    path = f"{PREFIX}.{key}"
    if len(grid) < 2 or np.any(np.diff(grid) <= 0) or min(grid) <= 0:
        raise ConfigError(f"{path}.{grid_key}", "frequencies must be positive and increasing "
                          "(2 or more)", grid)
    for ax in AXES:
        col, given = table.column(ax), ax if getattr(table, ax) is not None else "all"
        if col is None:
            raise ConfigError(path, f"no levels for axis {ax} (give {ax}: or all:)")
        if len(col) != len(grid):
            raise ConfigError(f"{path}.{given}", f"need {len(grid)} levels, one per "
                              f"{grid_key} entry; have {len(col)}", col)
        for j, level in enumerate(col):
            if level < 0:
                raise ConfigError(f"{path}.{given}", "levels must not be negative", level,
                                  f"[{j}]")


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
        env = Environment.model_validate(data or {"preset": "iss_representative"})
    except ValidationError as exc:
        raise validation_to_config_error(exc, prefix=PREFIX, model=Environment) from None
    check_table(env)
    return env


def parse_disturbances(config) -> Environment:
    """Validate a config's ``disturbances:`` mapping: only ``environment``, and that valid."""
    extra = set(config.disturbances) - {"environment"}
    if extra:
        raise ConfigError(f"disturbances.{sorted(extra)[0]}", "unknown key (expected "
                          "'environment')")
    return parse_environment(config)
