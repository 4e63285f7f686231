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


def check_references(sections: dict) -> None:
    """Checks across sections: ``requirements.time_domain.scenarios`` names scenarios.

    Parameters
    ----------
    sections : dict
        Section key -> the value its parser of :data:`SECTIONS` returned.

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


__all__ = ["SECTIONS", "check_references"]
