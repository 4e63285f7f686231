"""to_si without one pint Quantity per value: the same floats as pint's conversion."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aris_ctl.core.units import DIMENSIONS, registry, to_si, unit_factor


def _pint_to_si(value, dimension: str, system: str) -> float:
    """The former conversion: one pint Quantity per value."""
    ureg = registry()
    si_unit, us_unit = DIMENSIONS[dimension]
    if not isinstance(value, str):
        return float(ureg.Quantity(float(value), us_unit if system == "us" else si_unit)
                     .to(si_unit).magnitude)
    number, _, unit = value.partition(" ")
    quantity = ureg.Quantity(float(number), ureg.parse_units(unit))
    if dimension == "frequency" and any(t in f"{quantity.units}" for t in ("hertz", "cycle",
                                                                           "revolutions")):
        return float(2.0 * math.pi * quantity.to("Hz").magnitude)
    return float(quantity.to(si_unit).magnitude)


@pytest.mark.parametrize("system", ["si", "us"])
def test_bare_numbers_identical(system):
    values = np.random.default_rng(0).standard_normal(50) * 10.0 ** np.arange(-12, 13, 0.5)
    for dimension in DIMENSIONS:
        for v in [0, 1, -3, 150, *values.tolist()]:
            assert to_si(v, dimension, system) == _pint_to_si(v, dimension, system)


@pytest.mark.parametrize("text, dimension", [
    ("30 lbf/ft", "stiffness"), ("2.4e-3 m/s**2", "acceleration"), ("100 1/s", "frequency"),
    ("0.05 Hz", "frequency"), ("-3000 Hz", "frequency"), ("60 rpm", "frequency"),
    ("20 lbf ft", "moment"), ("-90.0 deg", "angle"), ("55.6 slug", "mass"), ("200 s", "time"),
    ("3 ug", "acceleration"), ("12 mm", "length"), ("7.5 lbf*s/ft", "damping"),
])
def test_unit_strings_identical(text, dimension):
    for system in ("si", "us"):
        assert to_si(text, dimension, system) == _pint_to_si(text, dimension, system)


def test_unit_errors_still_raised():
    with pytest.raises(ValueError, match="wrong dimension"):
        to_si("3 kg", "length")
    with pytest.raises(ValueError, match="unknown unit"):
        to_si("3 furlongz", "length")
    with pytest.raises(ValueError, match="expected '<number> <unit>'"):
        to_si("9**9**9 kg", "mass")
    assert unit_factor("ft", "length") == (0.30479999999999996, None)
