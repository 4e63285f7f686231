"""The one-pass YAML reader (config.yaml_fast) against the checked loader it stands in for."""

from __future__ import annotations

import random
from pathlib import Path

import pytest
import yaml

from aris_ctl.config import loader, yaml_fast
from aris_ctl.config.loader import ConfigLoader
from aris_ctl.config.yaml_fast import FALLBACK, load_fast

ROOT = Path(__file__).resolve().parents[1]
LIMITS = (loader.MAX_DEPTH, loader.MAX_NODES)


def _checked(text: bytes):
    return yaml.load(text, Loader=ConfigLoader)  # noqa: S506 - SafeConstructor only


@pytest.mark.parametrize("path", sorted((ROOT / "configs").rglob("*.yaml")),
                         ids=lambda p: p.name)
def test_every_shipped_config_takes_the_fast_path_with_the_same_data(path):
    raw = path.read_bytes()
    fast = load_fast(raw, *LIMITS)
    assert fast is not FALLBACK
    assert repr(fast) == repr(_checked(raw))  # repr: 1, 1.0 and True differ


PLAIN = """\
name: "007"            # quoted: stays a str
plain: [1, 0x1f, 1_000, -2.5e-3, .inf, -.inf, 1.0, 3, +7]
words: [yes, no, on, off, true, False, ~, null, '', "null", hello world]
nested: {a: [1, {b: [2, [3, []]]}], c: {}}
shared: &k [[1, 2], [3, 4]]
again: *k
scalar: &s 12.5
uses: [*s, *s]
1: int key
1.5: float key
? simple
block: |
  two
  lines
folded: >
  one
  line
"""


def test_plain_yaml_features_equal_the_checked_loader_and_aliases_are_one_object():
    raw = PLAIN.encode()
    fast, checked = load_fast(raw, *LIMITS), _checked(raw)
    assert repr(fast) == repr(checked)
    assert fast["again"] is fast["shared"]  # as PyYAML: one object per anchor
    assert checked["again"] is checked["shared"]
    assert load_fast(b"", *LIMITS) is None and _checked(b"") is None


@pytest.mark.parametrize("text", [
    "a: !!python/object/apply:os.system ['true']\n",   # explicit tags
    "a: !!str 1\n",
    "base: &b {x: 1}\nd:\n  <<: *b\n  y: 2\n",            # merge key
    "when: 2001-12-14\n",                                  # timestamp
    "? [1, 2]\n: complex key\n",
    "a: 1\nb: 2\na: 3\n",                                  # duplicate key
    "a: &x 1\nb: &x 2\n",                                  # duplicate anchor
    "a: *nowhere\n",                                       # undefined alias
    "a: &r [1, *r]\n",                                     # recursive alias
    "a: 1\n---\nb: 2\n",                                   # two documents
    "a: [1, 2\n",                                          # syntax error
    "a:" + " [" * 70 + " ]" * 70 + "\n",                   # nesting beyond the limit
])
def test_anything_outside_the_subset_goes_to_the_checked_loader(text):
    assert load_fast(text.encode(), *LIMITS) is FALLBACK


def test_a_billion_laughs_file_falls_back_without_expanding(monkeypatch):
    # 1e12 nodes once expanded; the reader adds each value of the text once (aliases by
    # their counted extent), so it refuses after at most one value per event of the file
    lines = ["a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, 12)]
    raw = "\n".join(lines).encode()
    added = []
    add = yaml_fast._add
    monkeypatch.setattr(yaml_fast, "_add", lambda *args: (added.append(1), add(*args)))
    assert load_fast(raw, *LIMITS) is FALLBACK
    assert 0 < len(added) <= 12 * 11 * 2


def _random_document(rng: random.Random, depth: int = 0) -> str:
    """A flow-style document with anchors and aliases, nested up to ~7 levels."""
    anchors: list[str] = []

    def node(level: int) -> str:
        pick = rng.random()
        if anchors and pick < 0.2:
            return f"*{rng.choice(anchors)}"
        if level >= 7 or pick < 0.45:
            return rng.choice(["1", "2.5", "x", "'q'", "~", "yes"])
        body = [node(level + 1) for _ in range(rng.randint(0, 4))]
        if rng.random() < 0.5:
            text = "[" + ", ".join(body) + "]"
        else:
            text = "{" + ", ".join(f"k{i}: {b}" for i, b in enumerate(body)) + "}"
        if rng.random() < 0.4:
            anchors.append(f"n{len(anchors)}")
            text = f"&{anchors[-1]} {text}"
        return text

    return "{" + ", ".join(f"top{i}: {node(1)}" for i in range(rng.randint(1, 4))) + "}"


@pytest.mark.parametrize("seed", range(6))
def test_limits_are_those_of_the_checked_loader(seed, monkeypatch):
    # small limits on random documents with aliases: the fast reader falls back exactly when
    # the checked loader refuses the file, and otherwise gives the same data
    rng = random.Random(seed)
    depth, nodes = 5, 40
    monkeypatch.setattr(loader, "MAX_DEPTH", depth)
    monkeypatch.setattr(loader, "MAX_NODES", nodes)
    outcomes = set()
    for _ in range(150):
        raw = _random_document(rng).encode()
        fast = load_fast(raw, depth, nodes)
        try:
            checked = _checked(raw)
        except yaml.YAMLError:
            assert fast is FALLBACK, raw
            outcomes.add("refused")
            continue
        assert fast is not FALLBACK, raw
        assert repr(fast) == repr(checked)
        outcomes.add("accepted")
    assert outcomes == {"accepted", "refused"}  # both sides of the limits were exercised
