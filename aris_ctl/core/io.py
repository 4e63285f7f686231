"""Model, plant and controller files (.npz with signal names and a JSON ``meta``), and the
safe publication of outputs.

Every write is atomic: a file appears whole or not at all (:func:`atomic_write`), and the
files of one result appear together or not at all (:func:`publish_set`, with a manifest).
Temporary names are short (``.aris-XXXXXXXX.tmp``) so that a legal target name of up to
NAME_MAX characters stays legal while it is written.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import fcntl
import hashlib
import json
import os
import shutil
import tempfile
import uuid
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from .errors import ConfigError
from .interrupts import held_signals, sigterm_raises

TEMP_PREFIX = ".aris-"
TEMP_SUFFIX = ".tmp"
MANIFEST_KIND = "aris-ctl file set"
_FILE_NAME_CHARS = 120  # a file name made from a config name is cut to this many characters


@contextmanager
def atomic_write(path: str | Path, mode: str = "wb"):
    """Open a temporary file next to ``path``; rename it over ``path`` only on success."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=TEMP_PREFIX, suffix=TEMP_SUFFIX, dir=target.parent)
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
    if not isinstance(result["meta"], dict):
        raise ConfigError("meta", f"{p}: meta must be a JSON object")
    check_arrays(result, p)
    return result


def check_arrays(data: dict, source: str | Path = "") -> None:
    """Every numeric array finite; A, B, C, D (when present) 2-D of consistent sizes.

    A is n x n, B n x m, C p x n, D p x m, and the name lists (when present) have m inputs and
    p outputs. An empty array stands for an empty block (a static gain has no states).

    Raises
    ------
    ConfigError
        Naming the array and the file.
    """
    where = f"{source}: " if source else ""
    for key, value in data.items():
        if isinstance(value, np.ndarray) and not np.all(np.isfinite(value)):
            raise ConfigError(key, f"{where}array {key} has non-finite entries (nan or inf)")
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


# --------------------------------------------------------------------------- output checks
def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve() or (a.exists() and b.exists() and a.samefile(b))
    except OSError:
        return False


def _name_max(folder: Path) -> int:
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    try:
        return os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError):
        return 255


def _check_file_target(label: str, path: Path) -> None:
    if path.is_dir():
        raise ConfigError(label, f"{path} is an existing directory; expected a file path")
    if path.exists() and not path.is_file():
        # a device or a pipe: renaming a new file over it would replace the node itself
        raise ConfigError(label, f"{path} exists and is not a regular file")
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                raise ConfigError(label, f"{parent} is a file, not a directory")
            break


def check_outputs(files=(), folders=(), inputs=()) -> None:
    """Refuse outputs that would destroy an input or cannot be written, before any work.

    Parameters
    ----------
    files : iterable of (label, path)
        Files to be written (label: the option, e.g. ``-o``).
    folders : iterable of (label, path)
        Folders to be written into (created when missing).
    inputs : iterable of (label, path)
        Files the command reads.

    Raises
    ------
    ConfigError
        Naming the option and the path: an output is an input, an output file is an existing
        folder (or a folder an existing file), two outputs are one file, or a name is longer
        than the file system allows.
    """
    inputs = [(lbl, Path(p)) for lbl, p in inputs if p is not None]
    files = [(lbl, Path(p)) for lbl, p in files if p is not None]
    seen: list[tuple[str, Path]] = []
    for label, path in files:
        # the length first: stat() of a name that is too long fails itself
        if len(path.name.encode()) > _name_max(path.parent):
            raise ConfigError(label, f"file name longer than {_name_max(path.parent)} bytes: "
                              f"{path.name[:40]}...")
        try:
            _check_file_target(label, path)
        except OSError as exc:
            raise ConfigError(label, f"cannot write {path}: {exc.strerror}") from None
        for other, known in inputs + seen:
            if _same_file(path, known):
                raise ConfigError(label, f"{path} is also the {other} of this command; "
                                  "refusing to overwrite it")
        seen.append((label, path))
    for label, path in ((lbl, Path(p)) for lbl, p in folders if p is not None):
        if path.exists() and not path.is_dir():
            raise ConfigError(label, f"{path} exists and is not a directory")
        for other, known in inputs:
            if _same_file(path, known):
                raise ConfigError(label, f"{path} is also the {other} of this command")


# --------------------------------------------------------------------------- file sets
def file_sha256(path: str | Path) -> str:
    """SHA-256 of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


@contextmanager
def _locked(folder: Path, shared: bool = False):
    """An advisory lock (flock) on ``folder``: one writer of a set at a time.

    The lock is taken on the folder itself, so no lock file is left behind.
    """
    fd = os.open(folder, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_SH if shared else fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)  # closing releases the lock


@contextmanager
def reading_set(manifest: str | Path):
    """Hold a shared lock on a set's folder while reading it: no commit runs meanwhile.

    A commit renames the members one by one and the manifest last, under the exclusive
    lock; a reader that holds this shared lock sees the old set or the new one, never a mix.
    """
    with _locked(Path(manifest).parent, shared=True):
        yield read_manifest(manifest)


def read_manifest(path: str | Path) -> dict | None:
    """A set's manifest (None when missing or not an aris-ctl manifest)."""
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and data.get("kind") == MANIFEST_KIND else None


class FileSet:
    """Files staged for :func:`publish_set`: ``stage(target)`` is where to write ``target``.

    Each target's folder gets one short-named staging folder (``.aris-XXXXXXXX.tmp``), so
    the final renames stay within one file system.
    """

    def __init__(self, targets, manifest: Path):
        self.targets = [Path(t) for t in targets]
        self.manifest = Path(manifest)
        self._staging: dict[Path, Path] = {}
        self._staged: dict[Path, Path] = {}
        self._created: list[Path] = []

    def _folder(self, parent: Path) -> Path:
        if parent not in self._staging:
            missing = [p for p in [parent, *parent.parents] if not p.exists()]
            parent.mkdir(parents=True, exist_ok=True)
            self._created += missing  # removed again if the set is not published
            self._staging[parent] = Path(tempfile.mkdtemp(prefix=TEMP_PREFIX,
                                                          suffix=TEMP_SUFFIX, dir=parent))
        return self._staging[parent]

    def stage(self, target) -> Path:
        """The staged path to write ``target`` to (one of the set's targets)."""
        target = Path(target)
        if target not in self._staged:
            folder = self._folder(target.parent)
            self._staged[target] = folder / f"f{len(self._staged)}"
        return self._staged[target]

    def cleanup(self, published: bool) -> None:
        for folder in self._staging.values():
            shutil.rmtree(folder, ignore_errors=True)
        if not published:
            for folder in sorted(self._created, key=lambda p: len(p.parts), reverse=True):
                with contextlib.suppress(OSError):
                    folder.rmdir()  # only if still empty

    def manifest_text(self, info: dict) -> str:
        base = self.manifest.parent
        members = {os.path.relpath(t, base): file_sha256(self._staged[t]) for t in self.targets}
        return json.dumps({"kind": MANIFEST_KIND, "set_id": uuid.uuid4().hex,
                           "created": _dt.datetime.now(_dt.timezone.utc).isoformat(),
                           **info, "members": members}, indent=2, default=str)

    def prepare(self, info: dict) -> None:
        """Check that every member was written and stage the manifest (written last)."""
        missing = [t for t in self.targets if t not in self._staged or
                   not self._staged[t].exists()]
        if missing:
            raise RuntimeError(f"set member not written: {missing[0]}")
        self.stage(self.manifest).write_text(self.manifest_text(info))

    def commit(self) -> None:
        """Rename every staged file over its target, the manifest last (call under the lock).

        Members of the previous set (named by its manifest) that are not in this one are
        removed, so the folder never holds a mix of two sets; only files in the folders of
        this set are removed, whatever an old manifest says. On an OS error the targets
        replaced so far are restored.
        """
        old = read_manifest(self.manifest) or {}
        folders = {t.parent.resolve() for t in self.targets}
        stale = [(self.manifest.parent / m) for m in old.get("members", {})
                 if isinstance(m, str)]
        stale = [p for p in stale if p.parent.resolve() in folders and p.is_file()
                 and all(not _same_file(p, t) for t in self.targets + [self.manifest])]
        self._replace_all(self.targets + [self.manifest], stale)

    def _replace_all(self, targets: list[Path], stale: list[Path]) -> None:
        backups: list[tuple[Path, Path | None]] = []
        try:
            for i, target in enumerate(targets):
                backup = self._staging[target.parent] / f"b{i}"
                try:
                    os.link(target, backup)
                except OSError:  # no previous file (or no hard links here): nothing to restore
                    backup = None
                os.replace(self._staged[target], target)
                backups.append((target, backup))
            for path in stale:
                with contextlib.suppress(FileNotFoundError):
                    os.unlink(path)
        except OSError:
            for target, backup in reversed(backups):
                with contextlib.suppress(OSError):
                    os.replace(backup, target) if backup else os.unlink(target)
            raise


@contextmanager
def publish_set(targets, manifest, info: dict | None = None):
    """Write a set of files so that readers see the old set or the new one, never a mix.

    Usage::

        with publish_set([pdf, png, summary], folder / "manifest.json", {...}) as files:
            write(files.stage(pdf)); ...

    Every member is written to a temporary folder beside its target; when the block ends
    without an error, the members are renamed into place and the manifest (members with
    their SHA-256, the set id, ``info`` such as the config hash) is written last, while an
    advisory lock (``fcntl.flock``) on the manifest's folder serializes writers and SIGINT /
    SIGTERM are held back. On an error or an interrupt nothing is renamed and the temporary
    files are removed: the previous set stays intact.

    Parameters
    ----------
    targets : iterable of path
        The files of the set.
    manifest : path
        Where the manifest goes (a member of the set itself).
    info : dict, optional
        Added to the manifest (``config_name``, ``config_sha256``, ...).
    """
    files = FileSet(targets, manifest)
    published = False
    with sigterm_raises():
        try:
            yield files
            files.prepare(info or {})
            # lock first (waiting for another writer stays interruptible), then hold signals
            with _locked(files.manifest.parent), held_signals():
                files.commit()
                published = True
                files.cleanup(True)
        finally:
            if not published:
                with held_signals():
                    files.cleanup(False)


def manifest_path_for(target: str | Path, suffix: str = ".manifest.json") -> Path:
    """``K.npz`` -> ``K.manifest.json`` (the manifest of the set a file leads)."""
    p = Path(target)
    return p.with_name(p.stem + suffix)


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
    payload = {**result.summary(), "versions": versions, **(meta or {})}
    save_npz(path, meta=payload, A=np.asarray(K.A).reshape(K.nstates, K.nstates),
             B=np.asarray(K.B).reshape(K.nstates, K.ninputs),
             C=np.asarray(K.C).reshape(K.noutputs, K.nstates), D=np.asarray(K.D),
             input_names=np.array(result.y_names), output_names=np.array(result.u_names))


def load_controller(path: str | Path):
    """Read a controller .npz; returns (named StateSpace u = K y, meta)."""
    data = load_npz(path, required=("A", "B", "C", "D", "input_names", "output_names"))
    return named_statespace(data, "controller"), data["meta"]
