"""One pass from libyaml's events to Python data, for the plain YAML a config is made of.

PyYAML turns events into nodes (its Python composer, where :mod:`.loader` checks the limits of
a config file) and nodes into data (its Python constructor): ~10 us per node, 1.2 s of the
1.4 s a 1000-umbilical config takes to read (libyaml's events alone: 0.25 s). Here the events
are turned into dicts, lists and scalars directly, under the same rules, for the subset of
YAML every config uses: untagged mappings, sequences and scalars whose implicit tag is str,
int, float, bool or null, anchors and aliases (the same object, as PyYAML gives), one
document.

Anything else returns :data:`FALLBACK`, and the caller reads the file again through the
checked loader (:class:`~.loader.ConfigLoader`), which gives the data or the one error message
of that file: an explicit tag, a merge key, a timestamp, a complex key, a duplicate key or
anchor, an undefined or recursive alias, a second document, a syntax error, or a file beyond
the limits (nesting deeper than ``max_depth``, more than ``max_nodes`` nodes with aliases
counted as what they expand to). Those limits are checked as the events arrive, with the
expanded size of every anchored value kept beside it (never expanded), so a billion-laughs
file costs its length here too.

References
----------
.. [1] YAML 1.1 (PyYAML's resolver), sections 3.2.1 (representation graph) and 4.3 (tags).
.. [2] PyYAML ``composer.py`` / ``constructor.py`` (the semantics reproduced: resolution of
   plain scalars, one object per anchor, SafeConstructor's scalar constructors).
"""

from __future__ import annotations

import yaml

try:
    from yaml._yaml import CParser
except ImportError:  # pragma: no cover - a PyYAML without libyaml
    CParser = None

FALLBACK = object()  # "read this file with the checked loader"

_TAG = "tag:yaml.org,2002:"
_STR = _TAG + "str"
_PLAIN_TAGS = frozenset(_TAG + t for t in ("str", "int", "float", "bool", "null"))
_EV = yaml.events


class _Unsupported(Exception):
    """Outside the subset (or an error): the checked loader decides."""


class _Scalars:
    """Implicit tags and values of plain scalars, cached per text (a config repeats them)."""

    def __init__(self):
        self._resolver = yaml.resolver.Resolver()
        self._constructor = yaml.constructor.SafeConstructor()
        self._plain: dict[str, object] = {}

    def value(self, event):
        if event.tag is not None:
            raise _Unsupported
        text = event.value
        if not event.implicit[0]:  # quoted or block scalar: always a str
            return text
        try:
            return self._plain[text]
        except KeyError:
            pass
        tag = self._resolver.resolve(yaml.ScalarNode, text, (True, False))
        if tag not in _PLAIN_TAGS:
            raise _Unsupported
        node = yaml.ScalarNode(tag, text)
        value = text if tag == _STR else self._constructor.yaml_constructors[tag](
            self._constructor, node)
        self._plain[text] = value
        return value


def load_fast(raw: bytes, max_depth: int, max_nodes: int):
    """The data of a one-document YAML text, or :data:`FALLBACK` (see the module docstring)."""
    if CParser is None:  # pragma: no cover
        return FALLBACK
    try:
        return _build(CParser(raw), max_depth, max_nodes)
    except (_Unsupported, yaml.YAMLError, ValueError, OverflowError, RecursionError,
            MemoryError, TypeError):
        return FALLBACK


def _build(parser, max_depth: int, max_nodes: int):
    scalars = _Scalars()
    anchors: dict[str, tuple] = {}  # anchor -> (value, nodes, height); None while open
    # an open collection: [container, is_mapping, key, has_key, nodes, height, anchor]
    stack: list[list] = []
    result = [FALLBACK, 0]  # root value, documents seen
    get = parser.get_event
    while True:
        event = get()
        kind = type(event)
        if kind is _EV.ScalarEvent:
            if event.anchor is not None:
                _open_anchor(anchors, event.anchor)
            _add(stack, result, scalars.value(event), 1, 1, event.anchor, anchors)
        elif kind is _EV.MappingStartEvent or kind is _EV.SequenceStartEvent:
            if event.tag is not None or len(stack) >= max_depth:
                raise _Unsupported
            if event.anchor is not None:
                _open_anchor(anchors, event.anchor)
            stack.append([{} if kind is _EV.MappingStartEvent else [],
                          kind is _EV.MappingStartEvent, None, False, 1, 1, event.anchor])
        elif kind is _EV.MappingEndEvent or kind is _EV.SequenceEndEvent:
            container, _, _, has_key, nodes, height, anchor = stack.pop()
            if has_key or nodes > max_nodes or len(stack) + height > max_depth:
                raise _Unsupported
            _add(stack, result, container, nodes, height, anchor, anchors)
        elif kind is _EV.AliasEvent:
            target = anchors.get(event.anchor)
            if target is None:  # undefined, or an alias inside its own anchor (recursive)
                raise _Unsupported
            _add(stack, result, *target, None, anchors)
        elif kind is _EV.DocumentStartEvent:
            result[1] += 1
            if result[1] > 1:
                raise _Unsupported
        elif kind is _EV.StreamEndEvent:
            return None if result[0] is FALLBACK else result[0]
        elif kind is not _EV.StreamStartEvent and kind is not _EV.DocumentEndEvent:
            raise _Unsupported


def _open_anchor(anchors: dict, anchor: str) -> None:
    if anchor in anchors:  # a duplicate anchor: PyYAML's composer refuses it
        raise _Unsupported
    anchors[anchor] = None


def _add(stack, result, value, nodes, height, anchor, anchors) -> None:
    """Put a finished value (its expanded node count and height) into the open collection."""
    if anchor is not None:
        anchors[anchor] = (value, nodes, height)
    if not stack:
        if result[0] is not FALLBACK:
            raise _Unsupported
        result[0] = value
        return
    frame = stack[-1]
    frame[4] += nodes
    frame[5] = max(frame[5], height + 1)
    if not frame[1]:
        frame[0].append(value)
    elif not frame[3]:
        if isinstance(value, (dict, list)) or value in frame[0]:
            raise _Unsupported  # a complex key, or a key given twice
        frame[2], frame[3] = value, True
    else:
        frame[0][frame[2]] = value
        frame[3] = False
