"""The values of the synthesis options, checked once at the front door.

:func:`aris_ctl.synthesis.synthesize` refuses an unknown option by name; this module refuses
a known one whose value is outside its range (``gamma=nan``, ``tol=0``,
``allow_unstable="no"``), with the same ranges as the CLI and the config
(``--gamma``, ``--tol`` / ``design.hinf.tolerance``, ``design.mixed.gamma``). Without it a
NaN gamma was taken for "search the optimum", ``tol=0`` or ``tol=-1`` ran the search to
float resolution, ``tol=nan`` ended in a gamma of 8e25, a truthy string allowed an unstable
closed loop, and a method that ignored an option (``order`` on the LMI path) hid the error.

Examples
--------
>>> check_option_values({"gamma": 2.0, "tol": 1e-3, "allow_unstable": False})
>>> check_option_values({"tol": 0.0})
Traceback (most recent call last):
...
aris_ctl.core.errors.ConfigError: tol: expected a number in [1e-12, 1] ... (got 0.0)
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from ..config.sections.design import TOL_MAX, TOL_MIN
from ..core.errors import ConfigError

# options that are flags: True or False (numpy booleans too), never a truthy string
FLAGS = ("allow_unstable", "cancel_d11", "bounded_lmi", "lmi_fallback", "truncate")
# (least value or None for a positive real, None allowed): the Youla basis and budgets, the
# bound, the LMI tuning; max_rounds = 0 is a budget that buys nothing, a legitimate question
NUMBERS = {"gamma": (None, True), "pole": (None, True), "tol_gain": (None, False),
           "time_budget": (None, True), "eps": (None, False),
           "lmi_max_condition": (None, False),
           "order": (1, True), "max_rounds": (0, True), "max_vars": (1, False)}
CHOICES = {"lmi": ("auto", "conditioned", "always", "never")}


def check_option_values(options: dict) -> None:
    """Refuse a synthesis option whose value is outside its range (unknown keys pass).

    Raises
    ------
    ConfigError
        Naming the option, what was expected and the value.
    """
    for key, value in options.items():
        if key == "tol":
            _check_tol(value)
        elif key in FLAGS:
            if not _is_bool(value):
                raise ConfigError(key, "expected True or False", value)
        elif key in NUMBERS:
            least, optional = NUMBERS[key]
            if value is None and optional:
                continue
            _check_number(key, value, least)
        elif key in CHOICES and value not in CHOICES[key]:
            raise ConfigError(key, f"expected one of {CHOICES[key]}", value)


def _is_bool(value) -> bool:
    return isinstance(value, (bool, np.bool_))


def _is_real(value) -> bool:
    return isinstance(value, numbers.Real) and not _is_bool(value)


def _check_tol(value) -> None:
    if not (_is_real(value) and math.isfinite(value) and TOL_MIN <= value <= TOL_MAX):
        raise ConfigError("tol", f"expected a number in [{TOL_MIN:g}, {TOL_MAX:g}] (the "
                          "relative gamma tolerance of the H-infinity search)", value)


def _check_number(key: str, value, least: int | None) -> None:
    if least is not None:
        ok = isinstance(value, numbers.Integral) and not _is_bool(value) and value >= least
        what = "a positive integer" if least else "a non-negative integer"
    else:
        ok = _is_real(value) and math.isfinite(value) and value > 0
        what = "a positive, finite number"
    if not ok:
        raise ConfigError(key, f"expected {what}", value)


__all__ = ["check_option_values"]
