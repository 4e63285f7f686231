"""Model, plant and controller files (.npz with signal names and a JSON ``meta``), and the
safe publication of outputs.

Every write is atomic: a file appears whole or not at all (:func:`atomic_write`), and the
files of one result appear together or not at all (:func:`publish_set`, with a manifest).
Temporary names are short (``.aris-XXXXXXXX.tmp``) so that a legal target name of up to
NAME_MAX characters stays legal while it is written.
"""

from __future__ import annotations

import json
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from .errors import ConfigError

TEMP_PREFIX = ".aris-"
TEMP_SUFFIX = ".tmp"
MANIFEST_KIND = "aris-ctl file set"
_FILE_NAME_CHARS = 120  # a file name made from a config name is cut to this many characters


def default_file_mode() -> int:
    """The mode ``open()`` would give a new file: 0o666 without the process umask bits."""
    mask = os.umask(0o022)  # reading the umask means setting it; put it straight back
    os.umask(mask)
    return 0o666 & ~mask


@contextmanager
def atomic_write(path: str | Path, mode: str = "wb"):
    """Open a temporary file next to ``path``; rename it over ``path`` only on success."""
    target = Path(path)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=TEMP_PREFIX, suffix=TEMP_SUFFIX, dir=target.parent)
    except OSError as exc:   # said of the file asked for, not of the temporary name
        raise OSError(exc.errno, f"cannot write {target}: {exc.strerror}") from None
    try:
        with os.fdopen(fd, mode) as handle:
            yield handle
        os.chmod(tmp, default_file_mode())  # mkstemp makes 0600; a result is an ordinary file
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


CONTROLLER_ARRAYS = ("A", "B", "C", "D", "input_names", "output_names")
_NAME_LISTS = ("input_names", "output_names", "state_names")


def load_npz(path: str | Path, required: tuple[str, ...] = ("A", "B", "C", "D"),
             kind: str | None = None, option: str = "") -> dict:
    """Read an aris-ctl .npz file; name lists become lists of str, ``meta`` a dict.

    Checked before anything is decompressed: the sizes its headers declare
    (:func:`~.filecheck.check_npz_size`); then the arrays (:func:`check_arrays`), the kind
    (``meta.kind``; ``kind`` given: the one ``option`` reads), the signal names and the
    ``meta`` of that kind (:mod:`.filecheck`).

    Raises
    ------
    ConfigError
        Missing, unreadable or oversized file, a required array missing, malformed arrays,
        names or meta, or a file of another kind.
    """
    from . import filecheck

    p = Path(path)
    if not p.exists():
        raise ConfigError("", f"file not found: {p}")
    filecheck.check_npz_size(p)
    try:
        with np.load(p, allow_pickle=False) as data:
            out = {k: data[k] for k in data.files}
    except Exception as exc:  # numpy raises several types for a corrupt file
        raise ConfigError("", f"cannot read {p} as an .npz file ({type(exc).__name__})") from None
    for key in required:
        if key not in out:
            raise ConfigError(key, f"{p} has no array '{key}'")
    result = {key: _converted(key, value, p) for key, value in out.items()}
    # a file made by hand (np.savez of A, B, C, D and the names) may have no meta: its kind
    # then comes from its signal names (filecheck.file_kind)
    result.setdefault("meta", {})
    check_arrays(result, p)
    found = filecheck.file_kind(result, p)
    if kind is not None:
        filecheck.check_kind(result, found, kind, p, option)
    if "dt" in result and found != "controller":
        raise ConfigError("dt", f"{p}: only a controller file is discrete (has dt); this is "
                          f"a {found} file")
    filecheck.check_names(result, found, p)
    filecheck.check_meta(result["meta"], found, p)
    return result


def _converted(key: str, value: np.ndarray, p: Path):
    """One array as load_npz returns it (see there), or ConfigError naming it."""
    if key == "meta":
        try:
            meta = json.loads(str(value))
        except json.JSONDecodeError:
            raise ConfigError("meta", f"{p}: meta is not valid JSON") from None
        if not isinstance(meta, dict):
            raise ConfigError("meta", f"{p}: meta must be a JSON object")
        return meta
    if key in _NAME_LISTS:   # numbers, a single string or a table are no list of names
        if value.dtype.kind not in "US" or value.ndim != 1:
            raise ConfigError(key, f"{p}: expected a 1-D array of signal names (text), got "
                              f"{value.dtype.name} of shape {value.shape}")
        return [str(v) for v in value.tolist()]
    if value.dtype.kind in "US":
        if key in ("A", "B", "C", "D", "dt"):   # [["a"]] was "must be 2-D, shape (1,)"
            raise ConfigError(key, f"{p}: array {key} holds text, expected numbers")
        return [str(v) for v in np.ravel(value).tolist()]
    if value.dtype.kind not in "biuf":   # complex: casting dropped the imaginary part
        raise ConfigError(key, f"{p}: array {key} has dtype {value.dtype}, expected real "
                          "numbers")
    return np.asarray(value, dtype=float)


def check_arrays(data: dict, source: str | Path = "") -> None:
    """Every numeric array finite; A, B, C, D (when present) 2-D of consistent sizes.

    A is n x n, B n x m, C p x n, D p x m, and the name lists (when present) have m inputs and
    p outputs. An empty array stands for an empty block (a static gain has no states).

    Raises
    ------
    ConfigError
        Naming the array and the file.
    """
    from .filecheck import MAX_MAGNITUDE

    where = f"{source}: " if source else ""
    for key, value in data.items():
        if not isinstance(value, np.ndarray):
            continue
        if not np.all(np.isfinite(value)):
            raise ConfigError(key, f"{where}array {key} has non-finite entries (nan or inf)")
        if value.size and np.max(np.abs(value)) > MAX_MAGNITUDE:
            raise ConfigError(key, f"{where}array {key} has entries up to "
                              f"{np.max(np.abs(value)):.3g} in size; expected at most "
                              f"{MAX_MAGNITUDE:g} (the products every analysis forms would "
                              "overflow double precision)")
    if not all(k in data for k in "ABCD"):
        return
    shapes = {k: np.shape(data[k]) for k in "ABCD"}
    for key, shape in shapes.items():
        if len(shape) != 2 and np.size(data[key]) > 0:
            raise ConfigError(key, f"{where}array {key} must be 2-D, got shape {shape}")
    n = shapes["A"][0] if np.size(data["A"]) else 0
    m = _width(data, "B", "D", 1)
    p_out = _width(data, "C", "D", 0)
    for key, count in (("input_names", m), ("output_names", p_out)):
        if isinstance(data.get(key), list) and len(data[key]) != count:
            raise ConfigError(key, f"{where}{key} has {len(data[key])} names for {count} "
                              "signals")
    if isinstance(data.get("state_names"), list) and data["state_names"] and \
            len(data["state_names"]) != n:
        raise ConfigError("state_names", f"{where}state_names has {len(data['state_names'])} "
                          f"names for {n} states")
    expected = {"A": (n, n), "B": (n, m), "C": (p_out, n), "D": (p_out, m)}
    for key, shape in expected.items():
        got = shapes[key] if np.size(data[key]) else None
        if got is not None and got != shape:
            raise ConfigError(key, f"{where}array {key} has shape {got}, expected {shape} "
                              f"({n} states, {m} inputs, {p_out} outputs)")


def _width(data: dict, first: str, second: str, axis: int) -> int:
    """Number of inputs (axis 1) or outputs (axis 0) from the arrays (an empty one says 0)."""
    for key in (first, second):
        if np.ndim(data[key]) == 2 and np.shape(data[key])[axis] > 0:
            return np.shape(data[key])[axis]
    return 0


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


# --------------------------------------------------------------------------- safe names
def safe_filename(name: str, what: str = "name") -> str:
    """The one way a name from a config (a scenario, a label) becomes part of a file name.

    Letters, digits, ``-``, ``_`` and inner ``.`` are kept, anything else (separators,
    spaces) becomes ``_``; the result never is ``.``/``..``, never starts with a dot and is at
    most 120 characters, so it can only name a file inside the output folder.

    Raises
    ------
    ConfigError
        When nothing usable is left (an empty name or one of separators only).
    """
    text = "".join(c if c.isascii() and (c.isalnum() or c in "-_.") else "_" for c in str(name))
    text = text.replace("..", "_").strip("._")[:_FILE_NAME_CHARS].rstrip("._")
    if not text:
        raise ConfigError(what, "cannot be made into a file name", name)
    return text


def check_name(name: str, what: str) -> str:
    """A config name that will name files: refused unless :func:`safe_filename` keeps it.

    Raises
    ------
    ConfigError
        For a name with a path separator, ``..``, a leading dot, characters other than
        letters, digits, ``-``, ``_``, ``.``, or more than 120 characters.
    """
    if not isinstance(name, str) or safe_filename(name, what) != name:
        raise ConfigError(what, "a name that names files must be 1-120 letters, digits, "
                          "'-', '_' or inner '.', without '/' or '..'", name)
    return name


def save_controller(path: str | Path, result, meta: dict | None = None) -> None:
    """Write a synthesis result's controller .npz (A, B, C, D, input_names = y, output_names
    = u, meta JSON: ``result.summary()``, package versions, ``meta``)."""
    import importlib.metadata as md

    versions = {}
    for pkg in ("aris-ctl", "control", "numpy", "scipy", "cvxpy", "slycot"):
        try:
            versions[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            pass
    K = result.controller
    # labelled: a file without meta.kind is refused on reading (core.filecheck)
    payload = {"kind": "controller", **result.summary(), "versions": versions, **(meta or {})}
    save_npz(path, meta=payload, A=np.asarray(K.A).reshape(K.nstates, K.nstates),
             B=np.asarray(K.B).reshape(K.nstates, K.ninputs),
             C=np.asarray(K.C).reshape(K.noutputs, K.nstates), D=np.asarray(K.D),
             input_names=np.array(result.y_names), output_names=np.array(result.u_names))


def check_controller_kind(data: dict, path, option: str = "--controller") -> None:
    """Refuse a model or generalized-plant file given as a controller (y -> u).

    :func:`load_npz` with ``kind="controller"`` does this on reading; this is for a dict
    read without it.

    Raises
    ------
    ConfigError
        Naming the option, the file and what it holds.
    """
    from .filecheck import check_kind, file_kind

    check_kind(data, file_kind(data, path), "controller", path, option)


def load_controller_file(path: str | Path, option: str = "--controller") -> dict:
    """A controller file as :func:`load_npz` reads it, checked to be a controller's (its
    kind, y. inputs and u. outputs, meta; refused naming ``option``).

    Raises
    ------
    ConfigError
        The file is missing or malformed, or holds a model or a plant.
    """
    return load_npz(path, required=CONTROLLER_ARRAYS, kind="controller", option=option)


def load_controller(path: str | Path, option: str = "--controller"):
    """Read a controller .npz; returns (named StateSpace u = K y, meta).

    Raises
    ------
    ConfigError
        The file is missing or malformed, or holds a model or a plant.
    """
    data = load_controller_file(path, option)
    return named_statespace(data, "controller"), data["meta"]
