"""Pydantic field types that carry a physical dimension and convert to SI at load.

The unit system of bare numbers is passed in the validation context (``{"units": "us"}``).
"""

from __future__ import annotations

from typing import Annotated

import numpy as np
from pydantic import BeforeValidator, ValidationInfo

from ..core.units import to_si


def _system(info: ValidationInfo) -> str:
    return (info.context or {}).get("units", "si")


def _entry(value, dimension: str, system: str, index: str) -> float:
    """One vector or matrix entry in SI; an error names the entry (``[2]``, ``[0][1]``)."""
    try:
        return to_si(value, dimension, system)
    except ValueError as exc:
        # the loader appends the leading index to the key path
        raise ValueError(f"{index}: {exc}") from None


def _scalar(dimension: str):
    def convert(value, info: ValidationInfo):
        return to_si(value, dimension, _system(info))

    return BeforeValidator(convert)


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
