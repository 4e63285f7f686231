"""Design trade studies: a grid (or random search) over dotted config paths and methods.

The grid file maps dotted config paths to lists of values, optionally with the methods::

    methods: [h2]                                   # optional (default: --method)
    grid:
      design.performance.rattlespace.weight.gain: [1, 3, 10, 30]
      design.performance.acceleration.weight.gain: [1.0e+4, 3.0e+4]

A grid is the Cartesian product (the first key varies slowest, the methods slowest of all).
With ``--random N`` point ``i`` picks each key's value from ``default_rng([seed, i])``: an
item of its list, or for a range ``{low: a, high: b, log: true}`` a (log-)uniform number.
Every path and every value is validated against the config schema before any point runs.
Each point synthesizes from the modified config (the steps of :mod:`aris_ctl.synthesis.problem`)
and judges the result (:mod:`.metrics`);
:func:`pareto_front` picks the designs not dominated in (isolation at 1 Hz, 3-sigma
rattlespace).
"""

from __future__ import annotations

import copy
import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from ..config.loader import parse_config, read_yaml
from ..core.errors import ConfigError
from ..models import build_model_with_info
from ..synthesis import METHODS
from ..synthesis.problem import synthesize_from_config
from .engine import check_points, check_seed
from .metrics import CHECKS, point_metrics
from .montecarlo import _digest


def _node_and_leaf(raw: dict, path: str, where: str):
    """The container holding the last segment of ``path`` (parents must exist)."""
    parts = path.split(".")
    node, seen = raw, []
    for part in parts[:-1]:
        if isinstance(node, dict) and part in node:
            node = node[part]
        elif isinstance(node, list) and part.isdigit() and int(part) < len(node):
            node = node[int(part)]
        else:
            have = sorted(map(str, node)) if isinstance(node, dict) else f"list of {len(node)}" \
                if isinstance(node, list) else type(node).__name__
            raise ConfigError(f"{where}{path}", f"no such key in the config: "
                              f"{'.'.join(seen) or '(top level)'} has no '{part}' "
                              f"(it has {have})")
        seen.append(part)
    leaf = parts[-1]
    if isinstance(node, list):
        if not (leaf.isdigit() and int(leaf) < len(node)):
            raise ConfigError(f"{where}{path}", f"{'.'.join(seen)} is a list of {len(node)}")
        return node, int(leaf)
    if not isinstance(node, dict):
        raise ConfigError(f"{where}{path}", f"{'.'.join(seen)} is not a mapping")
    return node, leaf


def with_overrides(raw: dict, overrides: dict, where: str = "") -> dict:
    """A deep copy of ``raw`` with each dotted path set to its value."""
    out = copy.deepcopy(raw)
    for path, value in overrides.items():
        node, leaf = _node_and_leaf(out, path, where)
        node[leaf] = value
    return out


def _is_range(v) -> bool:
    return isinstance(v, dict) and {"low", "high"} <= set(v) <= {"low", "high", "log"}


def read_grid(path) -> tuple[dict, list[str] | None]:
    """``(grid, methods)`` of a grid file (paths -> lists of values or ranges)."""
    data, _ = read_yaml(path)
    methods = data.pop("methods", data.pop("method", None))
    grid = data.pop("grid", None)
    if grid is None:
        grid, data = data, {}
    if data:
        raise ConfigError(f"{path}: {sorted(data)[0]}", "unknown key (expected 'grid' and "
                          "optionally 'methods')")
    if not isinstance(grid, dict) or not grid:
        raise ConfigError(f"{path}: grid", "expected a mapping of dotted config paths to "
                          "lists of values")
    if isinstance(methods, str):
        methods = [methods]
    return grid, methods


@dataclass
class SweepStudy:
    """The points of a sweep (see the module docstring); sent once to every worker."""

    raw: dict
    sha256: str
    source: str
    points: list  # [(method, {path: value})]
    checks: str = "light"
    numeric: dict = field(default_factory=dict)  # path -> True when every value is a number
    key: str = ""

    @property
    def n_points(self) -> int:
        return len(self.points)

    def config_dict(self, index: int) -> dict:
        return with_overrides(self.raw, self.points[index][1])

    def failed_row(self, index: int) -> dict:
        method, values = self.points[index]
        row = {"method": method}
        for path, v in values.items():
            row[f"param:{path}"] = float(v) if self.numeric[path] else param_text(v)
        return row

    def run_point(self, index: int) -> dict:
        method = self.points[index][0]
        config = parse_config(self.config_dict(index), self.sha256, self.source)
        model = build_model_with_info(config)[0]
        result = synthesize_from_config(method, config, model)[0]
        return {**self.failed_row(index), "h2_norm": _f(result.h2_norm),
                "hinf_norm": _f(result.hinf_norm),
                **point_metrics(config, model, result.controller, self.checks)}


def param_text(value) -> str:
    """A non-numeric grid value as one line of YAML (a string as itself: ``15 Hz``).

    >>> param_text("15 Hz"), param_text([1, "a"]), param_text(True)
    ('15 Hz', '[1, a]', 'true')
    """
    if isinstance(value, str):
        return value
    text = yaml.safe_dump(value, default_flow_style=True).strip()
    # a plain scalar is dumped as a document with the end marker "..."
    return text.removesuffix("...").strip()


def _f(v) -> float:
    return float("nan") if v is None else float(v)


def _points(grid: dict, methods: list[str], n_random: int | None, seed: int):
    keys = list(grid)
    check_seed(seed)
    if n_random is None:
        for k in keys:
            if not isinstance(grid[k], list) or not grid[k]:
                raise ConfigError(f"grid.{k}", "expected a non-empty list of values (ranges "
                                  "{low, high} need --random)", grid[k])
        check_points("grid (the product of its lists and methods)",
                     math.prod(len(grid[k]) for k in keys) * len(methods))
        return [(m, dict(zip(keys, combo, strict=True))) for m in methods
                for combo in itertools.product(*(grid[k] for k in keys))]
    check_points("--random", n_random)
    out = []
    for i in range(n_random):
        rng = np.random.default_rng([seed, i])
        m = methods[int(rng.integers(len(methods)))]
        values = {}
        for k in keys:
            v = grid[k]
            if _is_range(v):
                lo, hi = float(v["low"]), float(v["high"])
                u = rng.random()
                values[k] = float(np.exp(np.log(lo) + u * np.log(hi / lo))) if v.get("log") \
                    else lo + u * (hi - lo)
            elif isinstance(v, list) and v:
                values[k] = v[int(rng.integers(len(v)))]
            else:
                raise ConfigError(f"grid.{k}", "expected a non-empty list of values or a range "
                                  "{low, high, log}", v)
        out.append((m, values))
    return out


def _validate(raw: dict, grid: dict, sha: str, source: str) -> None:
    """Every path and every listed value (range ends) on the base config."""
    for path, values in grid.items():
        if _is_range(values):
            lo, hi = values["low"], values["high"]
            if not all(isinstance(x, (int, float)) and not isinstance(x, bool)
                       for x in (lo, hi)):
                raise ConfigError(f"grid.{path}", "range ends must be plain numbers in the "
                                  "config's units (the values drawn between them are plain "
                                  "numbers): e.g. {low: 1, high: 30}, or a list of quantities",
                                  values)
            if not (lo < hi and (not values.get("log") or lo > 0)):
                raise ConfigError(f"grid.{path}", "expected a range with low < high "
                                  "(and low > 0 with log: true)", values)
            values = [lo, hi]
        elif not isinstance(values, list):
            values = [values]
        for v in values:
            data = with_overrides(raw, {path: v}, "grid.")
            try:
                parse_config(data, sha, source)
            except ConfigError as exc:
                raise ConfigError(f"grid.{path}", f"value {v!r} rejected by the config: "
                                  f"{exc}") from None


def sweep_study(config_path, grid_path, method: str | None = None, n_random: int | None = None,
                seed: int = 0, checks: str = "light") -> SweepStudy:
    """Read and validate a config and a grid file; set up the study (nothing is run)."""
    raw, raw_bytes = read_yaml(config_path)
    import hashlib

    sha = hashlib.sha256(raw_bytes).hexdigest()
    parse_config(copy.deepcopy(raw), sha, str(config_path))
    if checks not in CHECKS:
        raise ConfigError("--checks", f"expected one of {list(CHECKS)}", checks)
    grid, methods = read_grid(grid_path)
    label = "--method" if method is not None else f"{grid_path}: methods"
    if method is not None:
        methods = [method]
    methods = methods or ["h2"]
    for m in methods:
        if m not in METHODS:
            raise ConfigError(label, f"unknown synthesis method; expected one of "
                              f"{list(METHODS)}", m)
    _validate(raw, grid, sha, str(config_path))
    points = _points(grid, methods, n_random, seed)
    numeric = {k: all(isinstance(v, (int, float)) and not isinstance(v, bool)
                      for v in (grid[k] if isinstance(grid[k], list) else [0.0]))
               for k in grid}
    key = _digest(sha, [(m, sorted(v.items())) for m, v in points], checks)
    return SweepStudy(raw, sha, str(config_path), points, checks, numeric, key)


def pareto_front(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Boolean mask of the points not dominated when minimizing both ``x`` and ``y``.

    Non-finite points are never on the front.
    """
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    front = np.zeros(len(x), bool)
    for i in np.flatnonzero(ok):
        dominated = ok & (x <= x[i]) & (y <= y[i]) & ((x < x[i]) | (y < y[i]))
        front[i] = not dominated.any()
    return front


def pareto_configs(study: SweepStudy, table, front: np.ndarray, out_dir) -> dict[Path, str]:
    """The config of every non-dominated design: ``{DIR/pareto/point-NNNNN-<method>.yaml:
    text}`` (the caller publishes them with the study's other files)."""
    configs = {}
    index = table.column("index").to_pylist()
    for i in np.flatnonzero(front):
        k = index[i]
        method = study.points[k][0]
        path = Path(out_dir) / "pareto" / f"point-{k:05d}-{method}.yaml"
        configs[path] = (f"# aris-ctl sweep: non-dominated design {k} (method {method}) of "
                         f"{study.source}\n# overrides: {study.points[k][1]}\n"
                         + yaml.safe_dump(study.config_dict(k), sort_keys=False))
    return configs


__all__ = ["SweepStudy", "sweep_study", "pareto_front", "pareto_configs", "read_grid",
           "with_overrides"]
