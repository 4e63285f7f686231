"""The base of every config section and the physical checks the sections share.

A leaf of :mod:`aris_ctl.config`: pydantic and numpy only.
"""

from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict


class Strict(BaseModel):
    """Base of every config section: unknown keys are errors."""

    model_config = ConfigDict(extra="forbid", frozen=True)


def check_spd(matrix: np.ndarray, what: str) -> None:
    if not np.allclose(matrix, matrix.T, rtol=1e-9, atol=1e-12 * max(1.0, np.abs(matrix).max())):
        raise ValueError(f"{what} must be symmetric")
    if np.linalg.eigvalsh(matrix).min() <= 0.0:
        raise ValueError(f"{what} must be positive definite")


def check_psd(matrix: np.ndarray, what: str) -> None:
    # a non-symmetric matrix is allowed (the seed allows full matrices): the config's root
    # validator warns about it, naming the umbilical (members.warn_asymmetric)
    sym = 0.5 * (matrix + matrix.T)
    scale = max(np.abs(matrix).max(), 1e-300)
    if np.linalg.eigvalsh(sym).min() < -1e-9 * scale:
        raise ValueError(f"{what} must be positive semi-definite (its symmetric part has a "
                         f"negative eigenvalue {np.linalg.eigvalsh(sym).min():.4g})")


def check_triangle(moments, what: str) -> None:
    """Principal moments of a rigid body obey I1 <= I2 + I3 (and cyclically).

    They are sums of the mass's second moments (I1 = Syy + Szz, ...), so no body has a moment
    larger than the other two together; equality is a rod or a plate.
    """
    m = np.sort(np.asarray(moments, dtype=float))
    if m[2] > (m[0] + m[1]) * (1.0 + 1e-9) + 1e-300:
        raise ValueError(f"{what}: principal moments {[float(f'{x:.6g}') for x in m]} violate "
                         "the triangle inequality (the largest must not exceed the sum of the "
                         "other two: no rigid body has them)")
