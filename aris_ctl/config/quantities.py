"""Pydantic field types that carry a physical dimension and convert to SI at load.

The unit system of bare numbers is passed in the validation context (``{"units": "us"}``).
"""

from __future__ import annotations

import re
from functools import lru_cache
from typing import Annotated

import numpy as np
from pydantic import BeforeValidator, ValidationInfo

from ..core.units import registry, to_si

# pint treats the radian as dimensionless, so to_si reads '-157 percent' or '-1.57 m/m' as an
# angle. An angle is a bare number or a unit pint roots to the radian; the common spellings
# are known here so that a config of them never imports pint (0.6 s).
ANGLE_UNITS = frozenset({"rad", "radian", "radians", "mrad", "urad", "\u00b5rad", "deg",
                         "degree", "degrees", "\u00b0", "arcmin", "arcminute", "arcsec",
                         "arcsecond", "turn", "turns", "revolution"})
_UNIT_TEXT = re.compile(r"\s*[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?\s*(.*?)\s*")


def quantity_to_si(value, dimension: str, system: str = "si") -> float:
    """:func:`~aris_ctl.core.units.to_si`, and for an angle a unit that is an angle.

    Raises
    ------
    ValueError
        As ``to_si``, or for an angle given in a dimensionless unit that is not an angle
        (``percent``, ``m/m``, ``ppm``).
    """
    si = to_si(value, dimension, system)
    if dimension == "angle" and isinstance(value, str):
        unit = _UNIT_TEXT.fullmatch(value).group(1)  # to_si accepted the '<number> <unit>'
        if unit and not is_angle_unit(unit):
            raise ValueError(f"unit {unit!r} is not an angle: expected an angle unit (rad, "
                             "deg, ...) or a bare number in rad")
    return si


@lru_cache(maxsize=256)
def is_angle_unit(unit: str) -> bool:
    """True when pint reads ``unit`` as one angle unit (its root unit the radian)."""
    if unit in ANGLE_UNITS:
        return True
    ureg = registry()
    units = ureg.parse_units(unit)  # known to parse: to_si converted it
    items = list(ureg.Quantity(1.0, units).unit_items())
    return (len(items) == 1 and items[0][1] == 1
            and str(ureg.get_root_units(units)[1]) == "radian")


def _system(info: ValidationInfo) -> str:
    return (info.context or {}).get("units", "si")


def _entry(value, dimension: str, system: str, index: str) -> float:
    """One vector or matrix entry in SI; an error names the entry (``[2]``, ``[0][1]``)."""
    try:
        return quantity_to_si(value, dimension, system)
    except ValueError as exc:
        # the loader appends the leading index to the key path
        raise ValueError(f"{index}: {exc}") from None


def _scalar(dimension: str):
    def scalar(value, info: ValidationInfo):
        return quantity_to_si(value, dimension, _system(info))

    return BeforeValidator(scalar)


def _vector(dimension: str, length: int):
    def convert(value, info: ValidationInfo):
        if not isinstance(value, (list, tuple)) or len(value) != length:
            raise ValueError(f"expected a list of {length} values")
        return [_entry(v, dimension, _system(info), f"[{i}]") for i, v in enumerate(value)]

    return BeforeValidator(convert)


def _matrix(dimensions: list[list[str]]):
    rows = len(dimensions)
    cols = len(dimensions[0])

    def convert(value, info: ValidationInfo):
        if (
            not isinstance(value, (list, tuple))
            or len(value) != rows
            or any(not isinstance(r, (list, tuple)) or len(r) != cols for r in value)
        ):
            raise ValueError(f"expected a {rows}x{cols} matrix (a list of {rows} rows of {cols})")
        system = _system(info)
        return [
            [_entry(v, dimensions[i][j], system, f"[{i}][{j}]") for j, v in enumerate(row)]
            for i, row in enumerate(value)
        ]

    return BeforeValidator(convert)


def block_dimensions(tt: str, tr: str, rt: str, rr: str) -> list[list[str]]:
    """Dimensions of a 6x6 translation/rotation matrix, element by element."""
    top = [tt] * 3 + [tr] * 3
    bottom = [rt] * 3 + [rr] * 3
    return [list(top) for _ in range(3)] + [list(bottom) for _ in range(3)]


STIFFNESS_BLOCKS = block_dimensions("stiffness", "force_per_rad", "force", "rot_stiffness")
DAMPING_BLOCKS = block_dimensions("damping", "force_s_per_rad", "force_time", "rot_damping")


def six_by_six(blocks: list[list[str]]):
    """A 6x6 matrix, or a 6-vector taken as its diagonal."""
    diagonal_dims = [blocks[i][i] for i in range(6)]
    full = _matrix(blocks)

    def convert(value, info: ValidationInfo):
        if isinstance(value, (list, tuple)) and len(value) == 6 and not any(
            isinstance(v, (list, tuple)) for v in value
        ):
            system = _system(info)
            diag = [_entry(v, diagonal_dims[i], system, f"[{i}]") for i, v in enumerate(value)]
            return np.diag(diag).tolist()
        if isinstance(value, (list, tuple)) and len(value) != 6:
            raise ValueError("expected a 6x6 matrix or a 6-vector (its diagonal)")
        return full.func(value, info)

    return BeforeValidator(convert)


Mass = Annotated[float, _scalar("mass")]
Length = Annotated[float, _scalar("length")]
Angle = Annotated[float, _scalar("angle")]
Frequency = Annotated[float, _scalar("frequency")]
Time = Annotated[float, _scalar("time")]
Force = Annotated[float, _scalar("force")]
Moment = Annotated[float, _scalar("moment")]
Acceleration = Annotated[float, _scalar("acceleration")]
AngularAcceleration = Annotated[float, _scalar("angular_acceleration")]
Current = Annotated[float, _scalar("current")]
RotStiffness = Annotated[float, _scalar("rot_stiffness")]
ForcePerCurrent = Annotated[float, _scalar("force_per_current")]
Dimensionless = Annotated[float, _scalar("dimensionless")]
Point = Annotated[list[float], _vector("length", 3)]
Direction = Annotated[list[float], _vector("dimensionless", 3)]
ForceVector = Annotated[list[float], _vector("force", 3)]
MomentVector = Annotated[list[float], _vector("moment", 3)]
FluxVector = Annotated[list[float], _vector("flux_density", 3)]
PrincipalInertia = Annotated[list[float], _vector("inertia", 3)]
InertiaMatrix = Annotated[list[list[float]], _matrix([["inertia"] * 3] * 3)]
RotationMatrix = Annotated[list[list[float]], _matrix([["dimensionless"] * 3] * 3)]
EulerAngles = Annotated[list[float], _vector("angle", 3)]
StingerStiffness = Annotated[list[float], _vector("rot_stiffness", 5)]
Stiffness6 = Annotated[list[list[float]], six_by_six(STIFFNESS_BLOCKS)]
Damping6 = Annotated[list[list[float]], six_by_six(DAMPING_BLOCKS)]
