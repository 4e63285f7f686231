"""Units: parse configuration values once, to SI.

Configs may give any number as a bare value (read in the config's unit system, ``si`` or
``us``) or as a string with a unit (``"55.6 slug"``, ``"30 lbf/ft"``). Everything inside
aris-ctl is SI: m, kg, s, N, rad, A, T.
"""

from __future__ import annotations

import math
import re
from functools import lru_cache
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import pint

# Physical dimension name -> (SI unit, US-customary unit used by the NASA TMs).
DIMENSIONS: dict[str, tuple[str, str]] = {
    "dimensionless": ("dimensionless", "dimensionless"),
    "length": ("m", "ft"),
    "mass": ("kg", "slug"),
    "inertia": ("kg*m**2", "slug*ft**2"),
    "force": ("N", "lbf"),
    "moment": ("N*m", "lbf*ft"),
    "stiffness": ("N/m", "lbf/ft"),
    "rot_stiffness": ("N*m/rad", "lbf*ft/rad"),
    "damping": ("N*s/m", "lbf*s/ft"),
    "rot_damping": ("N*m*s/rad", "lbf*ft*s/rad"),
    "force_per_rad": ("N/rad", "lbf/rad"),
    "force_s_per_rad": ("N*s/rad", "lbf*s/rad"),
    "force_time": ("N*s", "lbf*s"),
    "angle": ("rad", "rad"),
    "time": ("s", "s"),
    "frequency": ("rad/s", "rad/s"),
    "acceleration": ("m/s**2", "ft/s**2"),
    "angular_acceleration": ("rad/s**2", "rad/s**2"),
    "current": ("A", "A"),
    "flux_density": ("T", "T"),
    "force_per_current": ("N/A", "lbf/A"),
}


@lru_cache(maxsize=1)
def registry() -> pint.UnitRegistry:
    """The one pint registry of aris-ctl (radians are dimensionless in pint)."""
    import pint  # imported on first use: a refused file never pays for it

    ureg = pint.UnitRegistry()
    for definition in REGISTRY_DEFINITIONS:
        ureg.define(definition)
    return ureg


# The one number rule of a config: finite, and small enough that products of a few such
# numbers (m l^2, k / m, ...) cannot overflow a float (1e308). 1e20 in SI is far beyond any
# isolator (a 1e6 kg rack, 1e9 N/m, 1e6 rad/s) and keeps triple products near 1e60.
MAX_MAGNITUDE = 1e20

# ``<number> <unit expression>``: the unit part is names, ``1`` (as in ``1/s``), ``*``, ``/``,
# spaces and single-digit exponents (``**2``, ``^-1``). Nothing else reaches pint, so no
# arithmetic is evaluated (``9**9**9 kg``, ``10**400 kg`` are refused by the pattern).
_NUMBER = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d{1,4})?"
_NAME = r"(?:[A-Za-z_\u00b5\u03bc\u00b0\u2126][A-Za-z0-9_\u00b5\u03bc\u00b0\u2126]*|1)"
_FACTOR = rf"{_NAME}(?:(?:\*\*|\^)[+-]?\d)?"
_UNIT = rf"{_FACTOR}(?:(?:\s*[*/]\s*|\s+){_FACTOR})*"
_QUANTITY = re.compile(rf"\s*({_NUMBER})\s*({_UNIT})?\s*")
_MAX_TEXT = 120  # a quantity string longer than this is not a quantity


def check_number(value: float, what: str = "", bound: float = MAX_MAGNITUDE) -> float:
    """The one number rule: ``value`` finite and at most :data:`MAX_MAGNITUDE` in size.

    Raises
    ------
    ValueError
        Naming what was expected (pydantic or the caller adds the key path).
    """
    x = float(value)
    if not math.isfinite(x):
        raise ValueError(f"{what}: expected a finite number" if what else
                         "expected a finite number")
    if abs(x) > bound:
        text = f"out of range: expected |x| <= {bound:g} (in SI units)"
        raise ValueError(f"{what}: {text}" if what else text)
    return x


def parse_quantity(text: str) -> pint.Quantity:
    """``"<number> <unit>"`` -> a pint Quantity, without evaluating any expression.

    Raises
    ------
    ValueError
        When the text is not a finite number followed by a unit expression of names, ``*``,
        ``/`` and single-digit powers, or pint does not know a unit.

    Examples
    --------
    >>> parse_quantity("100 mHz")
    <Quantity(100.0, 'millihertz')>
    """
    match = _QUANTITY.fullmatch(text) if len(text) <= _MAX_TEXT else None
    if match is None:
        raise ValueError("expected '<number> <unit>' (e.g. '55.6 slug', '30 lbf/ft', "
                         "'2.4e-3 m/s**2')")
    magnitude = check_number(float(match.group(1)), "", math.inf)
    ureg = registry()
    if not match.group(2):
        return ureg.Quantity(magnitude, "dimensionless")
    try:
        units = ureg.parse_units(match.group(2))
    except Exception as exc:  # pint raises several types for an unknown unit
        raise ValueError(f"unknown unit {match.group(2)!r} ({type(exc).__name__})") from None
    return ureg.Quantity(magnitude, units)


def to_si(value, dimension: str, system: str = "si") -> float:
    """Convert one configuration value to a float in SI.

    Parameters
    ----------
    value : float, int or str
        A bare number (read in ``system``) or a string ``"<number> <unit>"``.
    dimension : str
        A key of :data:`DIMENSIONS`; the unit given must have this dimension.
    system : {"si", "us"}
        Unit system of bare numbers.

    Returns
    -------
    float
        The value in SI units, finite and within :data:`MAX_MAGNITUDE`.

    Raises
    ------
    ValueError
        With a message saying which unit was expected (pydantic turns it into a key path).

    Examples
    --------
    >>> round(to_si("3 lbf", "force"), 6)
    13.344665
    >>> to_si("0.1 Hz", "frequency")  # frequencies are rad/s inside
    0.6283185307179586
    """
    return check_number(_convert(value, dimension, system))


def _convert(value, dimension: str, system: str) -> float:
    si_unit, us_unit = DIMENSIONS[dimension]
    if isinstance(value, bool):
        raise ValueError(f"expected a number or a quantity in {si_unit}")
    if isinstance(value, (int, float)):
        return _bare(check_number(value, bound=math.inf), dimension, system)
    if not isinstance(value, str):
        raise ValueError(f"expected a number or a quantity string in {si_unit}")
    match = _QUANTITY.fullmatch(value) if len(value) <= _MAX_TEXT else None
    if match is None:
        parse_quantity(value)  # raises the message of a malformed quantity
    magnitude = check_number(float(match.group(1)), "", math.inf)
    if not match.group(2):  # a number in a string: a bare number
        return magnitude if dimension in ("dimensionless", "angle") else _bare(
            magnitude, dimension, system)
    factor, cycles = unit_factor(match.group(2), dimension)
    return magnitude * factor if cycles is None else cycles * (magnitude * factor)


def _bare(magnitude: float, dimension: str, system: str) -> float:
    """A bare number in ``system``: SI as it is; US through pint's factor of the dimension's
    US unit (:func:`unit_factor`, cached: one pint parse per dimension, never for SI)."""
    si_unit, us_unit = DIMENSIONS[dimension]
    if system != "us" or us_unit == si_unit:
        return magnitude
    return magnitude * unit_factor(us_unit, dimension)[0]


@lru_cache(maxsize=1024)
def unit_factor(unit: str, dimension: str) -> tuple[float, float | None]:
    """pint's conversion of the unit text ``unit`` to the SI unit of ``dimension``, cached.

    Returns ``(factor, cycles)``: the value in SI is ``magnitude * factor``, or
    ``cycles * (magnitude * factor)`` for a frequency in hertz (pint treats rad as
    dimensionless, so Hz and rad/s would convert 1:1; ``cycles`` is 2 pi and ``factor`` is to
    Hz). The same floats as converting each Quantity with pint, which multiplies by the same
    factor; one pint parse per distinct unit text instead of one Quantity per value.

    Factors pint has computed once are kept on disk (:func:`stored_factors`, the trust rule of
    :mod:`aris_ctl.core.cache`, keyed by pint's version and this registry's definitions), so
    a config whose unit texts were all seen before never imports pint (0.6 s of start-up).
    Refusals are never stored: an unknown unit or a wrong dimension always goes to pint.

    Raises
    ------
    ValueError
        For a unit pint does not know or a unit of another dimension.
    """
    key = f"{dimension}|{DIMENSIONS[dimension][0]}|{unit}"
    stored = stored_factors().get(key)
    if stored is not None:
        return stored
    result = _pint_factor(unit, dimension)
    _remember(key, result)
    return result


def _pint_factor(unit: str, dimension: str) -> tuple[float, float | None]:
    """:func:`unit_factor` by pint itself."""
    import pint

    si_unit, us_unit = DIMENSIONS[dimension]
    ureg = registry()
    try:
        units = ureg.parse_units(unit)
    except Exception as exc:  # pint raises several types for an unknown unit
        raise ValueError(f"unknown unit {unit!r} ({type(exc).__name__})") from None
    quantity = ureg.Quantity(1.0, units)
    if dimension == "frequency" and quantity.check("[frequency]"):
        cycles = _frequency_cycles(quantity)
        if cycles is not None:
            return float(quantity.to("Hz").magnitude), cycles
    if dimension == "flux_density" and quantity.check(_GAUSSIAN_FLUX_DENSITY):
        # pint's gauss is the CGS-Gaussian unit (its own dimension, convertible to tesla
        # only through the "Gaussian" context, whose constants make 1 G = 0.99999999993e-4 T);
        # as an SI value 1 G is 1e-4 T exactly (BIPM SI Brochure, 9th ed., table 9)
        return float(quantity.to("gauss").magnitude) * 1e-4, None
    try:
        return float(quantity.to(si_unit).magnitude), None
    except pint.DimensionalityError:
        other = "Hz" if dimension == "frequency" else us_unit
        examples = si_unit if other == si_unit else f"{si_unit} or {other}"   # time: s only
        raise ValueError(
            f"unit {quantity.units:~} has the wrong dimension: expected {dimension} "
            f"(e.g. {examples})"
        ) from None


def _frequency_cycles(quantity) -> float | None:
    """2 pi for a frequency in hertz (kHz, mHz, ...): pint's hertz is 1/s and its radian is
    dimensionless, so a hertz value converted by pint would be read as rad/s. None for every
    other frequency unit: rad/s, 1/s, deg/s, and the units that carry their angle (turn/s,
    cycle/s, rpm, rps: pint's turn is 2 pi rad), which pint converts to rad/s itself.

    Raises
    ------
    ValueError
        For a count rate (pint's ``cps`` is counts per second, not cycles per second).
    """
    names = [name for name, _ in quantity.unit_items()]
    if any("count" in name for name in names):
        raise ValueError(f"unit {quantity.units:~} is a count rate, not a frequency: give "
                         "Hz or rad/s")
    return 2.0 * math.pi if any(name.endswith("hertz") for name in names) else None


# the dimension of pint's gauss (CGS-Gaussian: g^0.5 cm^-0.5 s^-1), not that of tesla
_GAUSSIAN_FLUX_DENSITY = "[mass] ** 0.5 / [length] ** 0.5 / [time]"

# what the stored factors depend on besides pint's version: the registry's own definitions
REGISTRY_DEFINITIONS = ("micro_g = 1e-6 * g_0 = ug",)
# 2: rpm and rps were stored 2 pi too large by format 1 (they carry their angle)
FACTORS_FORMAT = 2


def _factors_entry_name() -> str:
    from importlib.metadata import version

    return f"unit-factors-pint-{version('pint')}.json"


@lru_cache(maxsize=1)
def stored_factors() -> dict[str, tuple[float, float | None]]:
    """The unit factors pint computed in earlier runs (empty if none, foreign or corrupt).

    Only well-formed entries are taken: a finite positive factor and cycles None or 2 pi.
    """
    from .cache import read_entry

    entry = read_entry(_factors_entry_name())
    if (entry is None or entry.get("format") != FACTORS_FORMAT
            or entry.get("registry") != list(REGISTRY_DEFINITIONS)
            or not isinstance(entry.get("factors"), dict)):
        return {}
    out = {}
    for key, value in entry["factors"].items():
        if (isinstance(value, list) and len(value) == 2 and isinstance(value[0], float)
                and math.isfinite(value[0]) and value[0] > 0
                and value[1] in (None, 2.0 * math.pi)):
            out[key] = (value[0], value[1])
    return out


def _remember(key: str, result: tuple[float, float | None]) -> None:
    """Add one pint result to the stored factors (best effort: a failed write is a miss)."""
    from .cache import write_entry

    factors = stored_factors()
    factors[key] = result
    write_entry(_factors_entry_name(), {
        "format": FACTORS_FORMAT, "registry": list(REGISTRY_DEFINITIONS),
        "factors": {k: list(v) for k, v in factors.items()}})
