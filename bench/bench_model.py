"""Model-build speed and CLI start-up: ``aris-ctl --help``, ``inspect`` and ``build-model`` on
configs/aris.yaml as subprocesses beside the interpreter's own start-up, and load + build of
ARIS with 1, 100, 1000, 5000 umbilicals (written to YAML, so parsing counts) beside the numpy
assembly floor."""

from __future__ import annotations

import copy
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import yaml

from aris_ctl.config import load_config, parse_config, read_yaml
from aris_ctl.core.errors import ConfigError
from aris_ctl.models import build_model, build_model_with_info

from .common import median_time, print_table, write_result

ROOT = Path(__file__).resolve().parents[1]


def _with_umbilicals(data: dict, count: int, seed: int = 0) -> dict:
    """The config with ``count`` umbilicals: copies of the first, moved along the rack base."""
    rng = np.random.default_rng(seed)
    template = data["umbilicals"][0]
    out = copy.deepcopy(data)
    out["umbilicals"] = []
    for j in range(count):
        u = copy.deepcopy(template)
        u["name"] = f"u{j}"
        u["flotor_point"] = [float(v) for v in rng.uniform(-0.4, 0.4, 3)]
        out["umbilicals"].append(u)
    return out


def _wall(command: list[str], env: dict | None = None, warmup: int = 0) -> float:
    """Median wall time of ``command`` as a subprocess (its output discarded), 5 runs after
    ``warmup`` untimed ones."""
    return median_time(lambda: subprocess.run(command, check=True, stdout=subprocess.DEVNULL,
                                              env=env),
                       warmup=warmup)[0]


def _cached_env(tmp: str) -> dict:
    """The environment of an installed tool's second run: bytecode read from a cache.

    This machine sets PYTHONDONTWRITEBYTECODE=1, so the editable install has no cache and every
    start compiles the ~100 kB of aris_ctl source a command imports (~25 ms). A cache under
    ``tmp`` (PYTHONPYCACHEPREFIX), filled by a warm-up run, is what a user's machine reads.
    """
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["PYTHONPYCACHEPREFIX"] = str(Path(tmp) / "pycache")
    return env


def cli_rows(aris_path: Path, tmp: str) -> list[dict]:
    """The CLI start-up targets of issue 16 (subprocess wall, median of 5), each beside its
    floor: the interpreter starting and exiting (``python -c pass``), which no command of a
    Python CLI can beat. ``seconds`` is with the bytecode cache (:func:`_cached_env`), as a
    user runs it; ``uncached_s`` compiles the source on every start, as this machine does."""
    cli = str(Path(sys.executable).with_name("aris-ctl"))
    model = Path(tmp) / "model.npz"
    subprocess.run([cli, "build-model", str(aris_path), "-o", str(model), "--json"],
                   check=True, stdout=subprocess.DEVNULL)
    cached = _cached_env(tmp)
    floor = _wall([sys.executable, "-c", "pass"], env=cached)
    commands = (("aris-ctl --help", [cli, "--help"], 0.15),
                ("aris-ctl inspect model.npz", [cli, "inspect", str(model)], 0.2),
                ("aris-ctl build-model configs/aris.yaml",
                 [cli, "build-model", str(aris_path), "--json"], 0.5))
    rows = []
    for label, command, target in commands:
        rows.append({"model": f"{label} (subprocess, wall)",
                     "umbilicals": 13 if "build" in label else None,
                     "seconds": _wall(command, env=cached, warmup=1),  # it fills the cache
                     "uncached_s": _wall(command),
                     "target_s": target, "interpreter_floor_s": floor})
    return rows


def _numpy_floor_us(count: int, repeat: int = 5) -> float:
    """The physical limit: numpy assembly of ``count`` 6x6 umbilical K, C into the rack's.

    Per umbilical: its 6x6 K and C (already SI floats) to arrays, the twist map of its
    attachment point (3x3 skew, 6x6) and T^T K T, T^T C T summed; microseconds per umbilical.
    """
    rng = np.random.default_rng(1)
    k = rng.standard_normal((6, 6)).tolist()
    points = rng.uniform(-0.4, 0.4, (count, 3)).tolist()

    def assemble():
        total_k, total_c = np.zeros((6, 6)), np.zeros((6, 6))
        for p in points:
            t = np.eye(6)
            x, y, z = p
            t[:3, 3:] = [[0.0, z, -y], [-z, 0.0, x], [y, -x, 0.0]]
            kk, cc = np.array(k), np.array(k)
            total_k += t.T @ kk @ t
            total_c += t.T @ cc @ t
        return total_k, total_c

    t, _ = median_time(assemble, repeat=repeat)
    return 1e6 * t / count


def run() -> list[dict]:
    rows = []
    aris_path = ROOT / "configs" / "aris.yaml"
    aris, _ = read_yaml(aris_path)
    with tempfile.TemporaryDirectory() as tmp:
        rows += cli_rows(aris_path, tmp)
        for count in (1, 100, 1000, 5000):
            path = Path(tmp) / f"aris_{count}.yaml"
            path.write_text(yaml.safe_dump(_with_umbilicals(aris, count), sort_keys=False))

            def load_build(p=path):
                return build_model_with_info(load_config(p), matrices_only=True)

            row = {"model": f"aris, {count} umbilicals: load_config + build",
                   "umbilicals": count, "numpy_floor_us": _numpy_floor_us(count)}
            try:
                t, _ = median_time(load_build, repeat=3 if count < 5000 else 1)
                row.update(seconds=t, per_umbilical_us=1e6 * t / count)
            except ConfigError as exc:  # 5000 exceeds the 200 000-node rule of a config
                # the reason, not the temporary file's path that the message starts with
                row.update(seconds=f"refused: {str(exc).rsplit(': ', 1)[-1]}"[:72])
            rows.append(row)
    mim, _ = read_yaml(ROOT / "configs" / "mim.yaml")
    config = parse_config(mim)
    t, _ = median_time(lambda: build_model(config), repeat=7)
    rows.append({"model": "mim, build only", "umbilicals": 1, "seconds": t})
    print_table("model build and CLI start-up (median)", rows,
                ["model", "umbilicals", "seconds", "uncached_s", "target_s",
                 "interpreter_floor_s",
                 "per_umbilical_us", "numpy_floor_us"])
    write_result("model_build", rows)
    return rows


if __name__ == "__main__":
    run()
