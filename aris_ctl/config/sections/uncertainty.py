"""The ``uncertainty:`` section: which physical parameters are uncertain, and by how much.

Every range is a *scale factor* on the config's own value (dimensionless, so it does not
depend on ``units:``)::

    uncertainty:
      source: representative            # where the ranges come from (required)
      umbilical_stiffness: {all: [0.5, 2.0]}     # K_j x s, one s for every umbilical
      umbilical_damping:   {each: [0.5, 3.0]}    # C_j x s_j, one s_j per umbilical
      force_constant:      {each: [0.9, 1.1]}    # per coil (ARIS force_constant, MIM coil_length)
      sensor_scale:        {acc: [0.98, 1.02]}   # measurement group scale factors
      unmodelled: {shape: highpass, corner: "50 Hz", gain: 0.5}   # complex full block

Keys of the four scale maps: ``all`` (one parameter shared by every member), ``each`` (one
independent parameter per member) or a member's name (its own parameter); a member named
explicitly is not covered by ``all``/``each``. ``sensor_scale`` keys are measurement groups
(``rel_pos``, ``rel_rot``, ``acc``). ``unmodelled`` is the weight W of an input multiplicative
uncertainty u_actual = (I + W Delta) u with Delta a full complex block, ||Delta|| <= 1: the
umbilical and structural resonances outside the model.

References
----------
.. [1] K. Zhou, J. C. Doyle, K. Glover, *Robust and Optimal Control*, Prentice Hall, 1996,
   ch. 10-11 (LFTs, structured uncertainty).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field, ValidationError

from ...core.errors import ConfigError, validation_to_config_error
from ..schema import Strict
from .weights import WeightSpec

SENSOR_GROUPS = ("rel_pos", "rel_rot", "acc")
SCALE_MAPS = ("umbilical_stiffness", "umbilical_damping", "force_constant", "sensor_scale")


class UncertaintySpec(Strict):
    """The validated ``uncertainty:`` section (every range a scale factor [low, high])."""

    source: str
    umbilical_stiffness: dict[str, tuple[float, float]] = Field(default_factory=dict)
    umbilical_damping: dict[str, tuple[float, float]] = Field(default_factory=dict)
    force_constant: dict[str, tuple[float, float]] = Field(default_factory=dict)
    sensor_scale: dict[str, tuple[float, float]] = Field(default_factory=dict)
    unmodelled: WeightSpec | None = None
    distribution: Literal["uniform", "log_uniform"] = "uniform"


def members(config, kind: str) -> list[str]:
    """What the scale map ``kind`` can name: umbilicals, actuators or measurement groups."""
    if kind.startswith("umbilical"):
        return [u.name for u in config.umbilicals]
    if kind == "force_constant":
        return [a.name for a in config.actuators]
    return list(SENSOR_GROUPS)


def _check_ranges(spec: UncertaintySpec) -> None:
    """Every range a finite scale range 0 < low < high, named by its key path."""
    for kind in SCALE_MAPS:
        for key, (low, high) in getattr(spec, kind).items():
            if not (np.isfinite(low) and np.isfinite(high) and 0 < low < high):
                raise ConfigError(f"uncertainty.{kind}.{key}", "expected a finite scale range "
                                  "[low, high] with 0 < low < high", [low, high])


def _check_keys(config, spec: UncertaintySpec) -> None:
    for kind in SCALE_MAPS:
        names = members(config, kind)
        allowed = set(names) | ({"all", "each"} if kind != "sensor_scale" else set())
        for key in getattr(spec, kind):
            if key not in allowed:
                raise ConfigError(f"uncertainty.{kind}.{key}", "names no "
                                  f"{'measurement group' if kind == 'sensor_scale' else 'member'}"
                                  f" of the config (expected one of {sorted(allowed)})", key)
        if {"all", "each"} <= set(getattr(spec, kind)):
            raise ConfigError(f"uncertainty.{kind}", "give 'all' or 'each', not both")


def parse_uncertainty(config) -> UncertaintySpec | None:
    """Validate the ``uncertainty:`` mapping of a config (None when it has none)."""
    section = getattr(config, "uncertainty", None)
    if section is None:
        return None
    try:
        spec = UncertaintySpec.model_validate(section)
    except ValidationError as exc:
        raise validation_to_config_error(exc, prefix="uncertainty", model=UncertaintySpec) from None
    _check_ranges(spec)
    _check_keys(config, spec)
    if spec.unmodelled is None and not any(getattr(spec, kind) for kind in SCALE_MAPS):
        raise ConfigError("uncertainty", "names nothing uncertain (expected at least one of "
                          f"{', '.join(SCALE_MAPS)} or unmodelled)", sorted(section))
    return spec
