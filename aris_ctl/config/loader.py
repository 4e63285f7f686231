"""Read a YAML config file into a validated :class:`~aris_ctl.config.schema.Config`.

Every failure becomes a :class:`~aris_ctl.core.errors.ConfigError` with a key path, the value and
what was expected; nothing here lets a traceback through for bad input.
"""

from __future__ import annotations

import hashlib
import math
import os
import re
import warnings
from pathlib import Path

import yaml
from pydantic import ValidationError

from ..core.errors import ConfigError, validation_to_config_error
from ..core.units import check_number
from .schema import ArisConfig, MimConfig
from .sections import SECTIONS, check_references
from .yaml_fast import FALLBACK, load_fast

# Structural limits of a config file, checked while it is parsed (before anything is built
# from it): no config needs more, and each bound keeps a hostile file from costing memory or
# time (deep nesting would overflow the recursive composer; aliases expand exponentially).
MAX_DEPTH = 64
MAX_NODES = 200_000
MAX_BYTES = 10 * 2**20

_SCHEMAS = {"mim": MimConfig, "aris": ArisConfig}
_LEADING_NUMBER = re.compile(r"\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*(\*\*|\^)?")


try:  # libyaml's scanner and parser when PyYAML was built with it (the usual wheel)
    from yaml.cyaml import CParser as _Parser
except ImportError:  # pragma: no cover - a PyYAML without libyaml: the pure-Python ones
    _Parser = None

_SCALAR_TAGS = frozenset(f"tag:yaml.org,2002:{t}" for t in ("str", "int", "float", "bool", "null"))


class _ConfigRules:
    """The limits of a config file, on PyYAML's (Python) composer and SafeConstructor.

    Aliases are allowed (``yaml.safe_dump`` writes them for shared objects) but counted as
    what they expand to, while the file is composed and before anything is expanded: a file
    that would expand to more than :data:`MAX_NODES` nodes (a billion-laughs bomb) or nest
    deeper than :data:`MAX_DEPTH` is refused at the node that crosses the limit, before the
    recursive composer recurses further. A key given twice in one mapping is an error naming
    the key and both lines (the last one would otherwise silently win).

    The composer is always PyYAML's Python one (so that these checks run node by node); only
    the scanner and parser under it are libyaml's when available (:class:`ConfigLoader`).
    Implicit tags and immutable scalars are cached per text: a config repeats its numbers.
    """

    def _init_rules(self):
        self._depth = 0
        self._extent: dict[int, tuple[int, int]] = {}  # id(node) -> (expanded nodes, height)
        self._tags: dict[str, str] = {}
        self._scalars: dict[tuple[str, str], object] = {}

    def compose_node(self, parent, index):
        event = self.peek_event()
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise self._limit(f"nesting deeper than {MAX_DEPTH} levels", event)
            node = super().compose_node(parent, index)
        finally:
            self._depth -= 1
        extent = self._extent.get(id(node))
        if extent is None:
            if isinstance(event, yaml.AliasEvent):  # an alias of a node still being composed
                raise self._limit(f"recursive alias *{event.anchor}", event)
            extent = self._measure(node)
        nodes, height = extent
        if nodes > MAX_NODES or self._depth + height > MAX_DEPTH:
            raise self._limit(f"the document expands to more than {MAX_NODES} nodes or "
                              f"{MAX_DEPTH} levels (aliases included)", event)
        return node

    def _measure(self, node) -> tuple[int, int]:
        if node.__class__ is yaml.ScalarNode:
            extent = (1, 1)
        else:
            children = node.value
            if node.__class__ is yaml.MappingNode:
                children = [n for pair in children for n in pair]
            sizes = [self._extent.get(id(c), (1, 0)) for c in children]
            extent = (1 + sum(n for n, _ in sizes), 1 + max((h for _, h in sizes), default=0))
        self._extent[id(node)] = extent
        return extent

    @staticmethod
    def _limit(text: str, event) -> yaml.composer.ComposerError:
        return yaml.composer.ComposerError(None, None, text, event.start_mark)

    def resolve(self, kind, value, implicit):
        if kind is not yaml.ScalarNode or not implicit[0]:
            return super().resolve(kind, value, implicit)
        tag = self._tags.get(value)
        if tag is None:  # no path resolvers: a plain scalar's tag depends on its text only
            tag = self._tags[value] = super().resolve(kind, value, implicit)
        return tag

    def construct_object(self, node, deep=False):
        if node.__class__ is not yaml.ScalarNode:
            return super().construct_object(node, deep=deep)
        try:
            return self._construct_scalar(node, deep)
        except (ValueError, OverflowError) as exc:
            # e.g. a date-like scalar that is no date (2024-13-01: month 13), or an integer of
            # more digits than Python converts: the YAML error handler then gives the line
            raise self._unreadable(node, exc) from None

    def _construct_scalar(self, node, deep):
        if node.tag not in _SCALAR_TAGS:
            return super().construct_object(node, deep=deep)
        key = (node.tag, node.value)
        value = self._scalars.get(key, self)
        if value is self:
            value = self._scalars[key] = super().construct_object(node, deep=deep)
        return value

    @staticmethod
    def _unreadable(node, exc) -> yaml.constructor.ConstructorError:
        kind = node.tag.rsplit(":", 1)[-1]
        hint = " (a date-like scalar; quote it to give text)" if kind == "timestamp" else ""
        text = str(exc).splitlines()[0][:100] if str(exc) else type(exc).__name__
        return yaml.constructor.ConstructorError(
            None, None, f"cannot read {node.value[:40]!r} as YAML {kind}{hint}: {text}",
            node.start_mark)

    def construct_mapping(self, node, deep=False):
        seen: dict = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                known = key in seen
            except TypeError:  # an unhashable key: the base class reports it
                continue
            if known:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {key!r} (first given at line {seen[key] + 1})",
                    key_node.start_mark)
            seen[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep=deep)


class PythonConfigLoader(_ConfigRules, yaml.SafeLoader):
    """PyYAML's pure-Python SafeLoader with the limits of a config file."""

    def __init__(self, stream):
        super().__init__(stream)
        self._init_rules()

    def fetch_flow_collection_start(self, TokenClass):
        # the scanner keeps one pending simple key per open '[' or '{' and rescans them all
        # per token (quadratic): refuse deep flow nesting here, before the composer sees it
        if self.flow_level >= MAX_DEPTH:
            raise yaml.scanner.ScannerError(None, None, f"nesting deeper than {MAX_DEPTH} "
                                            "levels", self.get_mark())
        return super().fetch_flow_collection_start(TokenClass)


if _Parser is not None:
    class CConfigLoader(_ConfigRules, yaml.composer.Composer, _Parser,
                        yaml.constructor.SafeConstructor, yaml.resolver.Resolver):
        """libyaml's scanner and parser (C), PyYAML's composer and SafeConstructor (Python).

        The same rules as :class:`PythonConfigLoader`: the composer is the Python one, fed
        libyaml's events, so nesting and alias expansion are counted node by node exactly as
        there. libyaml's scanner has no quadratic rescan of pending flow keys (simple keys
        are bounded by 1024 characters), so the scanner-level flow check is not needed.
        """

        def __init__(self, stream):
            _Parser.__init__(self, stream)
            yaml.composer.Composer.__init__(self)
            yaml.constructor.SafeConstructor.__init__(self)
            yaml.resolver.Resolver.__init__(self)
            self._init_rules()

    ConfigLoader = CConfigLoader
else:  # pragma: no cover
    ConfigLoader = PythonConfigLoader


def check_numbers(data, path: str = "") -> None:
    """The one number rule on every number of a raw config mapping, with its key path.

    Every int and float (not bools) must be finite and within
    :data:`aris_ctl.core.units.MAX_MAGNITUDE`; strings with units are checked by ``to_si`` when
    their key is validated.

    Raises
    ------
    ConfigError
        Naming the key path, e.g. ``disturbances.environment.band_rms_ug.x[3]``.
    """
    if isinstance(data, dict):
        for key, value in data.items():
            check_numbers(value, f"{path}.{key}" if path else str(key))
    elif isinstance(data, (list, tuple)):
        for i, value in enumerate(data):
            check_numbers(value, f"{path}[{i}]")
    elif isinstance(data, str):
        _check_number_text(data, path)
    elif isinstance(data, (int, float)) and not isinstance(data, bool):
        try:
            check_number(data)
        except (ValueError, OverflowError) as exc:
            key, entry = _split_entry(path)
            raise ConfigError(key or "(top level)", str(exc),
                              data if isinstance(data, float) else "a huge integer",
                              entry) from None


def _split_entry(path: str) -> tuple[str, str]:
    """``a.b[2][0]`` -> (``a.b``, ``[2][0]``): the key and the index of an entry in it."""
    key = path.rstrip("]0123456789[")
    while not path.startswith(key + "[") and key != path:  # an index-looking key name
        key = path[:len(key) + 1]
    return key, path[len(key):]


def _check_number_text(text: str, path: str) -> None:
    """A string that starts as a number: finite, and no power right after it.

    Caught here, before any section is parsed, so that ``'9**9**9 kg'`` or ``'1e400 Hz'``
    anywhere is refused at once; ``to_si`` checks the full ``<number> <unit>`` form where the
    key is validated.
    """
    match = _LEADING_NUMBER.match(text)
    if match is None:
        return
    if match.group(2):
        raise ConfigError(path or "(top level)", "expected '<number> <unit>' (no arithmetic "
                          "such as powers of numbers)", text)
    if not math.isfinite(float(match.group(1))):
        raise ConfigError(path or "(top level)", "expected a finite number", text)


def read_yaml(path: str | Path) -> tuple[dict, bytes]:
    """Read and parse a YAML mapping; return it with the raw bytes (for the SHA-256)."""
    p = Path(path)
    try:
        if p.is_dir():
            raise ConfigError("", f"config file {p} is a directory")
        if p.stat().st_size > MAX_BYTES:
            raise ConfigError("", f"config file {p} is larger than {MAX_BYTES >> 20} MiB")
        raw = p.read_bytes()
    except FileNotFoundError:
        raise ConfigError("", f"config file not found: {p}") from None
    except OSError as exc:
        raise ConfigError("", f"cannot read config file {p}: {exc.strerror}") from None
    data = load_fast(raw, MAX_DEPTH, MAX_NODES)  # plain YAML; anything else: the checked loader
    try:
        if data is FALLBACK:
            data = yaml.load(raw, Loader=ConfigLoader)  # noqa: S506 - SafeConstructor only
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", exc)
        if problem == "exceeded maximum nesting depth":  # libyaml's own limit (1000 levels)
            problem = f"nesting deeper than {MAX_DEPTH} levels"
        raise ConfigError("", f"invalid YAML in {p}{where}: {problem}") from None
    except (ValueError, OverflowError, RecursionError, MemoryError) as exc:
        # e.g. an integer of more digits than Python converts, or a date that does not exist
        raise ConfigError("", f"invalid YAML in {p}: {type(exc).__name__}: "
                          f"{str(exc).splitlines()[0][:100] if str(exc) else ''}") from None
    if not isinstance(data, dict):
        raise ConfigError("", f"{p} must hold a YAML mapping (key: value) at the top level")
    return data, raw


def parse_config(data: dict, sha256: str = "", source: str = "<dict>"):
    """Validate a config mapping; return the config model (MIM or ARIS schema)."""
    system = data.get("system")
    if system not in _SCHEMAS:
        raise ConfigError("system", "expected 'mim' or 'aris'", system)
    check_numbers(data)
    units = data.get("units", "si")
    if units not in ("si", "us"):
        raise ConfigError("units", "expected 'si' or 'us'", units)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            config = _SCHEMAS[system].model_validate(data, context={"units": units})
        except ValidationError as exc:
            raise validation_to_config_error(exc, model=_SCHEMAS[system]) from None
    validate_sections(config)
    object.__setattr__(config, "_meta", {
        "sha256": sha256,
        "source": source,
        "warnings": [str(w.message) for w in caught],
    })
    return config


def validate_sections(config) -> dict:
    """Validate the sections of :data:`aris_ctl.config.sections.SECTIONS`, at load time.

    ``design``, ``requirements``, ``controller``, ``uncertainty``, ``disturbances`` and
    ``simulation`` are plain mappings in the top-level schema so that each section module
    owns its keys; checking them here makes every bad key an error of ``load_config``.

    Returns
    -------
    dict
        Section key -> its validated value.
    """
    sections = {key: parse(config) for key, parse in SECTIONS}
    check_references(sections, config)
    return sections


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


def require_config(config, what: str = "config") -> None:
    """Refuse what is not a loaded config: a path, a mapping, None (a function that reads
    ``config.design`` with a default would design with the default weights, silently).

    Raises
    ------
    ConfigError
        Naming ``what``, the type given and how to get a config.
    """
    if isinstance(config, (str, os.PathLike)):
        hint = f"; load the file with aris_ctl.load_config({str(config)!r})"
    elif isinstance(config, dict):
        hint = "; validate a mapping with aris_ctl.config.parse_config"
    elif getattr(config, "system", None) not in _SCHEMAS:
        hint = ""
    else:
        return
    raise ConfigError(what, f"expected a config from aris_ctl.load_config (a MimConfig or "
                      f"ArisConfig){hint}", type(config).__name__)


def config_meta(config) -> dict:
    """SHA-256 of the file, its path and the warnings raised while validating it."""
    return getattr(config, "_meta", {"sha256": "", "source": "<dict>", "warnings": []})
