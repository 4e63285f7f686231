"""Checks of the names a config gives and of its lists, beyond one key at a time.

The names of umbilicals, actuators and ``sensors.points`` become parts of signal names
(``f.<umbilical>.fx``, ``u.<coil>``, ``a.<point>.x``); an axis list names each axis at most
once. These checks run from the root model (:class:`~aris_ctl.config.schema.ConfigBase`),
which knows the full key path of a list entry or a mapping key, so they raise
:class:`~aris_ctl.core.errors.ConfigError` themselves (``actuators[2].name``,
``sensors.points.E``) instead of pydantic's location of the whole model.
"""

from __future__ import annotations

import re
import warnings

import numpy as np

from ..core.errors import ConfigError

# The acceleration outputs a.<point>.* every model has (aris_ctl.models.statespace.output_rows
# emits E and cm first, then one per sensors.points entry): a sensors.points entry of one of
# these names would silently replace the output design and check use.
RESERVED_POINTS = {"E": "sensors.acceleration_point", "cm": "the mass centre"}
# Names that become part of signal names (a.<point>.x, u.<coil>, f.<umbilical>.fx): '.' and
# ':' separate the parts of a signal name, '/' and spaces end up in file and C names.
NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
NAME_RULE = "letters, digits and '_', not starting with a digit"


def unique_axes(v: list[str], empty: str = "") -> list[str]:
    """An axis list: at least one axis, none twice (``[x, x, z]`` would silently drop y).

    ``empty`` says what to do instead of an empty list (appended to the message).

    Raises
    ------
    ValueError
        ``[i]: ...`` for a repeated entry (the loader puts the index after the key path).
    """
    if not v:
        raise ValueError("at least one axis is needed" + (f" ({empty})" if empty else ""))
    for i, axis in enumerate(v):
        if axis in v[:i]:
            raise ValueError(f"[{i}]: axis {axis!r} is given twice (first at "
                             f"[{v.index(axis)}]); expected each of x, y, z at most once")
    return v


def check_name(name: str, path: str) -> None:
    """A name that becomes part of signal names is identifier-like (:data:`NAME`).

    Raises
    ------
    ConfigError
        At ``path``, with the name.
    """
    if not NAME.fullmatch(name):
        raise ConfigError(path, f"expected a name of {NAME_RULE} (it names signals such as "
                          "a.<name>.x, u.<name>, f.<name>.fx)", name)


def check_names(config) -> None:
    """Umbilical and actuator names unique and identifier-like; ``sensors.points`` names
    identifier-like and not reserved.

    Raises
    ------
    ConfigError
        E.g. ``actuators[2].name`` (the second entry of a name), ``sensors.points.E``.
    """
    for key in ("umbilicals", "actuators"):
        first: dict[str, int] = {}
        for i, item in enumerate(getattr(config, key)):
            check_name(item.name, f"{key}[{i}].name")
            if item.name in first:
                raise ConfigError(f"{key}[{i}].name", f"names must be unique: "
                                  f"{key}[{first[item.name]}] has it too", item.name)
            first[item.name] = i
    for name in config.sensors.points:
        path = f"sensors.points.{name}"
        if name in RESERVED_POINTS:
            raise ConfigError(path, f"the name is reserved (a.{name}.* is the acceleration of "
                              f"{RESERVED_POINTS[name]}, which design and check use); expected "
                              "another name", name)
        check_name(name, path)


def require_actuators(config) -> None:
    """At least one actuator, unless ``actuators_underactuated`` (a passive study).

    The 6-DOF authority check of the model build (:mod:`aris_ctl.models.actuation`) lets a
    coil-less model through (verify's flotor_only variant, derived in code, is one); a config
    without coils is refused here as a rank-deficient layout is there.

    Raises
    ------
    ConfigError
        At ``actuators``.
    """
    if config.actuators or config.actuators_underactuated:
        return
    raise ConfigError(
        "actuators", "no coil given: no wrench about the mass centre can be produced (wrench "
        "matrix rank 0 of 6); expected full 6-DOF authority (set actuators_underactuated: "
        "true to build a passive model)",
        [] if "actuators" in config.model_fields_set else None)


def asymmetry(matrix) -> float:
    """max |M - M^T| of a square matrix, 0 when it is symmetric to rtol 1e-9 and atol 1e-12
    of its largest entry (the tolerance of the schema's semi-definiteness check)."""
    m = np.asarray(matrix, float)
    scale = max(np.abs(m).max(), 1e-300)
    if np.allclose(m, m.T, rtol=1e-9, atol=1e-12 * scale):
        return 0.0
    return float(np.abs(m - m.T).max())


def warn_asymmetric(config) -> None:
    """One warning per non-symmetric umbilical stiffness or damping, naming the umbilical and
    the size of the asymmetry (kept as given: the seed allows full matrices)."""
    for i, u in enumerate(config.umbilicals):
        for key, symbol in (("stiffness", "K"), ("damping", "C")):
            gap = asymmetry(getattr(u, key))
            if gap:
                largest = float(np.abs(np.asarray(getattr(u, key))).max())
                warnings.warn(f"umbilicals[{i}].{key} ({u.name}) is not symmetric: max "
                              f"|{symbol} - {symbol}^T| = {gap:.4g} in SI units "
                              f"({gap / largest:.3g} of its largest entry); kept as given "
                              "(the seed allows full matrices)", stacklevel=2)
