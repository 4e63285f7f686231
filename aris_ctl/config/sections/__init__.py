"""The config sections validated beside the model schema, one module each, and their registry.

The top-level schema (:mod:`aris_ctl.config.schema`) keeps ``design``, ``requirements``,
``controller``, ``uncertainty``, ``disturbances`` and ``simulation`` as plain mappings so that
each section module owns its keys; :data:`SECTIONS` lists (key, parser) in the order
:func:`aris_ctl.config.loader.validate_sections` runs them, which makes every bad key of any
section an error of ``load_config``. Weight specifications
(:mod:`aris_ctl.config.sections.weights`) are part of ``design`` and ``uncertainty``.
"""

from __future__ import annotations

from collections.abc import Callable

from ...core.errors import ConfigError
from .controller import parse_controller
from .design import parse_design
from .environment import parse_disturbances
from .requirements import Requirements, parse_requirements
from .scenarios import Scenario, scenarios_of
from .uncertainty import parse_uncertainty


def _design(config):
    return parse_design(config.design) if config.design is not None else None


SECTIONS: tuple[tuple[str, Callable], ...] = (
    ("disturbances", parse_disturbances),
    ("design", _design),
    ("requirements", parse_requirements),
    ("controller", parse_controller),
    ("uncertainty", parse_uncertainty),
    ("simulation", scenarios_of),
)


def check_references(sections: dict, config=None) -> None:
    """Checks across sections: names that must name something elsewhere in the config.

    ``requirements.time_domain.scenarios`` names scenarios; with ``config``, the ``point`` of
    ``requirements.isolation``, ``requirements.iss_vibratory`` and
    ``design.performance.acceleration`` names one of the model's acceleration outputs (E, cm
    or a ``sensors.points`` name: an unknown one would make check judge nothing there), and
    the ``coils`` of a ``sine_current`` scenario name actuators.

    Parameters
    ----------
    sections : dict
        Section key -> the value its parser of :data:`SECTIONS` returned.
    config : MimConfig or ArisConfig, optional
        The validated top-level config the sections belong to.

    Raises
    ------
    ConfigError
        Naming the entry, e.g. ``requirements.time_domain.scenarios[1]``.
    """
    reqs: Requirements = sections["requirements"]
    known: dict[str, Scenario] = sections["simulation"]
    for i, name in enumerate(reqs.time_domain.scenarios):
        if name not in known:
            raise ConfigError(f"requirements.time_domain.scenarios[{i}]", "not a scenario of "
                              f"simulation: (expected one of {sorted(known) or 'none defined'})",
                              name)
    if config is None:
        return
    points = [("requirements.isolation.point", reqs.isolation.point),
              ("requirements.iss_vibratory.point", reqs.iss_vibratory.point)]
    design = sections.get("design")
    if design is not None and design.performance.acceleration is not None:
        points.append(("design.performance.acceleration.point",
                       design.performance.acceleration.point))
    listing = (("time_domain", reqs.time_domain), ("budgets", reqs.budgets))
    for key, section in listing:
        points += [(f"requirements.{key}.points[{i}]", point)
                   for i, point in enumerate(section.points or [])]
    if design is not None and design.performance.rattlespace is not None:
        points += [(f"design.performance.rattlespace.points[{i}].point", pen.point)
                   for i, pen in enumerate(design.performance.rattlespace.points)]
    if design is not None:
        points += [(f"design.lqg.point_weights[{i}].point", pen.point)
                   for i, pen in enumerate(design.lqg.point_weights)]
    for path, point in points:
        check_point(config, path, point)
    for key, section in listing:
        _check_points_kept(config, key, section)
    _check_coils(config, known)


def _check_points_kept(config, key: str, section) -> None:
    """A ``time_domain.points`` or ``budgets.points`` list that leaves out a named flotor
    point loosens the default (every one judged): refused without ``loosened: true``."""
    listed = section.points
    left_out = [] if listed is None else [n for n in config.acceleration_points()
                                          if n not in listed]
    if left_out and not section.loosened:
        raise ConfigError(f"requirements.{key}.points", f"leaves out {left_out}: loosens "
                          f"the default {key} requirement (every named flotor point); "
                          f"set requirements.{key}.loosened: true to do so explicitly",
                          listed)


def check_point(config, path: str, point: str) -> None:
    """``point`` must be an acceleration output ``a.<point>.*`` of the config's model.

    Raises
    ------
    ConfigError
        At ``path``, listing the names there are (and the one meant, for a case typo).
    """
    names = config.acceleration_points()
    if point in names:
        return
    meant = [n for n in names if n.lower() == str(point).lower()]
    hint = f"; did you mean {meant[0]!r}?" if meant else ""
    raise ConfigError(path, f"names no acceleration output a.<point>.* of the model; expected "
                      f"one of {', '.join(names)} (E: sensors.acceleration_point, cm: the mass "
                      f"centre, others: sensors.points){hint}", point)


def _check_coils(config, scenarios: dict[str, Scenario]) -> None:
    """The coils of a sine_current scenario are actuators of the config."""
    have = [a.name for a in config.actuators]
    form = "scenarios" in (config.simulation or {})
    for name, scenario in scenarios.items():
        for coil in scenario.coils or {}:
            if coil not in have:
                where = f"simulation.scenarios.{name}" if form else "simulation"
                raise ConfigError(f"{where}.coils.{coil}", "names no actuator of the config "
                                  f"(expected one of {', '.join(have) or 'none defined'})", coil)


__all__ = ["SECTIONS", "check_point", "check_references"]
