"""Read a YAML config file into a validated :class:`~aris_ctl.config.schema.Config`.

Every failure becomes a :class:`~aris_ctl.errors.ConfigError` with a key path, the value and
what was expected; nothing here lets a traceback through for bad input.
"""

from __future__ import annotations

import hashlib
import warnings
from pathlib import Path

import yaml
from pydantic import ValidationError

from ..errors import ConfigError
from .schema import ArisConfig, MimConfig

_SCHEMAS = {"mim": MimConfig, "aris": ArisConfig}


def format_loc(loc: tuple) -> str:
    """Pydantic error location -> ``umbilicals[2].stiffness`` (union member tags dropped)."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif any(c in str(part) for c in "[(") or str(part) in ("EulerFrame",):
            continue  # the name of a union member, not a key
        else:
            out += ("." if out else "") + str(part)
    return out


def _message(err: dict) -> str:
    kind = err.get("type", "")
    msg = err.get("msg", "invalid value")
    if kind == "extra_forbidden":
        return "unknown key"
    if kind == "missing":
        return "required key is missing"
    return msg.removeprefix("Value error, ")


def _best_error(errors: list[dict]) -> dict:
    # With unions pydantic reports one error per member; the deepest is the most specific.
    return max(errors, key=lambda e: (len(format_loc(e["loc"])), e["type"] != "list_type"))


def validation_to_config_error(exc: ValidationError, prefix: str = "") -> ConfigError:
    """Turn the most specific pydantic error into a one-line :class:`ConfigError`."""
    err = _best_error(exc.errors())
    path = format_loc(err["loc"])
    if prefix:
        path = f"{prefix}.{path}" if path else prefix
    value = err.get("input")
    if isinstance(value, dict) or err.get("type") == "missing":
        value = None
    return ConfigError(path or "(top level)", _message(err), value)


def read_yaml(path: str | Path) -> tuple[dict, bytes]:
    """Read and parse a YAML mapping; return it with the raw bytes (for the SHA-256)."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise ConfigError("", f"config file not found: {p}") from None
    except OSError as exc:
        raise ConfigError("", f"cannot read config file {p}: {exc.strerror}") from None
    try:
        data = yaml.safe_load(raw)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", exc)
        raise ConfigError("", f"invalid YAML in {p}{where}: {problem}") from None
    if not isinstance(data, dict):
        raise ConfigError("", f"{p} must hold a YAML mapping (key: value) at the top level")
    return data, raw


def parse_config(data: dict, sha256: str = "", source: str = "<dict>"):
    """Validate a config mapping; return the config model (MIM or ARIS schema)."""
    system = data.get("system")
    if system not in _SCHEMAS:
        raise ConfigError("system", "expected 'mim' or 'aris'", system)
    units = data.get("units", "si")
    if units not in ("si", "us"):
        raise ConfigError("units", "expected 'si' or 'us'", units)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            config = _SCHEMAS[system].model_validate(data, context={"units": units})
        except ValidationError as exc:
            raise validation_to_config_error(exc) from None
    validate_sections(config)
    object.__setattr__(config, "_meta", {
        "sha256": sha256,
        "source": source,
        "warnings": [str(w.message) for w in caught],
    })
    return config


def validate_sections(config) -> None:
    """Validate the sections whose schemas live with their users, at load time.

    ``design`` (synthesis), ``requirements`` and ``disturbances`` (analysis) and
    ``simulation`` (scenarios) are plain mappings in the top-level schema so that each module
    owns its keys; checking them here makes every bad key an error of ``load_config``.
    """
    from ..analysis.environment import parse_environment
    from ..analysis.requirements import parse_requirements
    from ..scenarios import scenarios_of
    from .controller import parse_controller
    from .design import parse_design
    from .uncertainty import parse_uncertainty

    extra = set(config.disturbances) - {"environment"}
    if extra:
        raise ConfigError(f"disturbances.{sorted(extra)[0]}", "unknown key (expected "
                          "'environment')")
    if config.design is not None:
        parse_design(config.design)
    reqs = parse_requirements(config)
    parse_controller(config)
    parse_uncertainty(config)
    parse_environment(config)
    known = scenarios_of(config)
    for i, name in enumerate(reqs.time_domain.scenarios):
        if name not in known:
            raise ConfigError(f"requirements.time_domain.scenarios[{i}]", "not a scenario of "
                              f"simulation: (expected one of {sorted(known) or 'none defined'})",
                              name)


def load_config(path: str | Path):
    """Load, validate and convert to SI one YAML config file.

    Parameters
    ----------
    path : str or Path
        The YAML file.

    Returns
    -------
    MimConfig or ArisConfig
        The validated config; ``config_meta(config)`` gives its SHA-256 and warnings.

    Raises
    ------
    ConfigError
        For a missing or unreadable file, invalid YAML, or any invalid key or value.
    """
    data, raw = read_yaml(path)
    return parse_config(data, hashlib.sha256(raw).hexdigest(), str(path))


def config_meta(config) -> dict:
    """SHA-256 of the file, its path and the warnings raised while validating it."""
    return getattr(config, "_meta", {"sha256": "", "source": "<dict>", "warnings": []})
