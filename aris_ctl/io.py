"""Model, plant and controller files (.npz with signal names and a JSON ``meta``).

Every write is atomic: the file appears whole or not at all.
"""

from __future__ import annotations

import json
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from .errors import ConfigError


@contextmanager
def atomic_write(path: str | Path, mode: str = "wb"):
    """Open a temporary file next to ``path``; rename it over ``path`` only on success."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        with os.fdopen(fd, mode) as handle:
            yield handle
        os.replace(tmp, target)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def save_npz(path: str | Path, meta: dict | None = None, **arrays) -> None:
    """Write named arrays (and ``meta`` as a JSON string) to ``path`` atomically."""
    payload = {k: np.asarray(v) for k, v in arrays.items()}
    payload["meta"] = np.array(json.dumps(meta or {}, default=_json_default))
    with atomic_write(path) as handle:
        np.savez(handle, **payload)


def _json_default(obj):
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (np.floating, np.integer, np.bool_)):
        return obj.item()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def load_npz(path: str | Path, required: tuple[str, ...] = ("A", "B", "C", "D")) -> dict:
    """Read an aris-ctl .npz file; string arrays become lists, ``meta`` a dict.

    Raises
    ------
    ConfigError
        Missing or unreadable file, or a required array missing.
    """
    p = Path(path)
    if not p.exists():
        raise ConfigError("", f"file not found: {p}")
    try:
        with np.load(p, allow_pickle=False) as data:
            out = {k: data[k] for k in data.files}
    except Exception as exc:  # numpy raises several types for a corrupt file
        raise ConfigError("", f"cannot read {p} as an .npz file ({type(exc).__name__})") from None
    for key in required:
        if key not in out:
            raise ConfigError(key, f"{p} has no array '{key}'")
    result = {}
    for key, value in out.items():
        if key == "meta":
            try:
                result[key] = json.loads(str(value))
            except json.JSONDecodeError:
                raise ConfigError("meta", f"{p}: meta is not valid JSON") from None
        elif value.dtype.kind in "US":
            result[key] = [str(v) for v in value.tolist()]
        else:
            result[key] = np.asarray(value, dtype=float)
    result.setdefault("meta", {})
    return result


def named_statespace(data: dict, what: str = "system"):
    """A named python-control StateSpace from an .npz dict (A, B, C, D and dotted names).

    The one place where file matrices and names become a StateSpace (models, plants' users,
    controllers). Shapes are taken from the name lists, so an empty-state system (a static
    gain) and 1-D arrays read back correctly.

    Raises
    ------
    ConfigError
        When matrices or names are missing or the shapes disagree.
    """
    import control

    from .signals import to_ct_list

    missing = [k for k in ("A", "B", "C", "D", "input_names", "output_names") if k not in data]
    if missing:
        raise ConfigError(what, f"missing {', '.join(missing)}")
    a, b, c, d = (np.atleast_2d(np.asarray(data[k], dtype=float)) for k in "ABCD")
    ins, outs = list(data["input_names"]), list(data["output_names"])
    n = a.shape[0] if a.size else 0
    try:
        a, b, c = a.reshape(n, n), b.reshape(n, len(ins)), c.reshape(len(outs), n)
        d = d.reshape(len(outs), len(ins))
    except ValueError:
        raise ConfigError(what, f"matrix shapes do not match {len(outs)} outputs, "
                          f"{len(ins)} inputs and {n} states") from None
    states = data.get("state_names")
    kwargs = {"states": to_ct_list(states)} if states and len(states) == n else {}
    dt = sample_time(data, what)
    return control.ss(a, b, c, d, dt, inputs=to_ct_list(ins), outputs=to_ct_list(outs),
                      **kwargs)


def sample_time(data: dict, what: str = "system") -> float:
    """The scalar ``dt`` (s) of a discrete controller file, 0 for a continuous one.

    Raises
    ------
    ConfigError
        ``dt`` present but not one positive finite number.
    """
    if "dt" not in data:
        return 0
    dt = np.asarray(data["dt"], dtype=float)
    if dt.size != 1 or not (np.isfinite(dt.item()) and dt.item() > 0):
        raise ConfigError(f"{what}.dt", "expected one positive sample time in seconds",
                          dt.tolist())
    return float(dt.item())
