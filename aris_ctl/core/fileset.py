"""The safe publication of outputs: checked targets, and file sets that appear whole.

The files of one result appear together or not at all (:func:`publish_set`, with a
manifest naming every member, its SHA-256 and the kind of set); a reader holds
:func:`reading_set` so it never sees half of two sets. :func:`check_outputs` refuses, before
anything is computed, an output that would overwrite an input or cannot be written, and a set
published over another kind of set. No input of a command is ever overwritten or removed,
whatever an old manifest lists.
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

from .errors import ConfigError
from .interrupts import held_signals, sigterm_raises
from .io import MANIFEST_KIND, TEMP_PREFIX, TEMP_SUFFIX

_RESERVED = ("kind", "set_kind", "set_id", "created", "members")  # manifest keys of the set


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
            _probe_writable(parent)
            break


def _probe_writable(folder: Path) -> None:
    """Create and remove a temporary file in ``folder`` (the nearest existing folder of a
    target), as the atomic write will: a read-only or pseudo file system (EROFS, EACCES,
    /proc's ENOENT) is found before any work, not after it. Raises OSError."""
    fd, name = tempfile.mkstemp(prefix=TEMP_PREFIX, suffix=TEMP_SUFFIX, dir=folder)
    os.close(fd)
    os.unlink(name)


def expect_suffix(label: str, path, suffix: str, what: str) -> None:
    """Refuse an output path whose name does not end in ``suffix`` (any case): the file is
    ``what`` whatever its name, and e.g. a ``.mat`` name would promise MATLAB's format.

    Raises
    ------
    ConfigError
        Naming the option, the path and the suffix expected.
    """
    if path is not None and Path(path).suffix.lower() != suffix:
        raise ConfigError(label, f"expected a {suffix} path ({what})", str(path))


def check_outputs(files=(), folders=(), inputs=(), possible=(), sets=()) -> None:
    """Refuse outputs that would destroy an input or cannot be written, before any work.

    Parameters
    ----------
    files : iterable of (label, path)
        Files to be written (label: the option, e.g. ``-o``).
    folders : iterable of (label, path)
        Folders to be written into (created when missing).
    inputs : iterable of (label, path)
        Files the command reads.
    possible : iterable of (label, path)
        Files the command may write, depending on its results (a report's page PNGs):
        refused only when one is an input.
    sets : iterable of (label, manifest, kind)
        The sets the command publishes (:func:`publish_set`): the manifest may not be an
        input, nor the manifest of another kind of set (publishing would remove its files).

    Raises
    ------
    ConfigError
        Naming the option and the path: an output is an input, an output file is an existing
        folder (or a folder an existing file), two outputs are one file, a name is longer
        than the file system allows, or a set would replace another kind of set.
    """
    inputs = [(lbl, Path(p)) for lbl, p in inputs if p is not None]
    _check_files([(lbl, Path(p)) for lbl, p in files if p is not None], inputs)
    for label, path in ((lbl, Path(p)) for lbl, p in folders if p is not None):
        if path.exists() and not path.is_dir():
            raise ConfigError(label, f"{path} exists and is not a directory")
        for other, known in inputs:
            if _same_file(path, known):
                raise ConfigError(label, f"{path} is also the {other} of this command")
    for label, path in possible:
        refuse_input(label, Path(path), inputs, ", and a name its outputs may take")
    for label, manifest, kind in sets:
        refuse_input(label, Path(manifest), inputs)
        check_set_kind(label, manifest, kind)


def _check_files(files: list[tuple[str, Path]], inputs: list[tuple[str, Path]]) -> None:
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
        refuse_input(label, path, inputs + seen)
        seen.append((label, path))


def refuse_input(label: str, path: Path, inputs, note: str = "") -> None:
    """Refuse to write ``path`` (an output of option ``label``) when it is one of ``inputs``
    ((label, path) pairs; hard links and symbolic links to an input count as the input).

    Raises
    ------
    ConfigError
        Naming the option, the path and the input it is.
    """
    for other, known in inputs:
        if _same_file(path, Path(known)):
            raise ConfigError(label, f"{path} is also the {other} of this command{note}; "
                              "refusing to overwrite it")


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
    """A set's manifest (None when missing or not an aris-ctl manifest).

    An export manifest written before ``set_kind`` existed says ``"kind": "controller"`` (the
    exported controller's meta overrode the set's kind): it is read as the set it is.
    """
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict):
        return None
    return data if data.get("kind") == MANIFEST_KIND or _old_export(data) else None


def _old_export(data: dict) -> bool:
    return (data.get("kind") == "controller" and "export" in data and "set_id" in data
            and isinstance(data.get("members"), dict))


def set_kind(data: dict | None, manifest: str | Path) -> str | None:
    """The kind of set a manifest describes (see :func:`publish_set`), None when unknown.

    A manifest written before ``set_kind`` was recorded is known by what it holds: the
    layouts aris-ctl wrote then. A hand-made one that matches none is of no known kind.
    """
    if not data:
        return None
    if isinstance(data.get("set_kind"), str):
        return data["set_kind"]
    members = data.get("members")
    suffixes = {Path(m).suffix for m in members if isinstance(m, str)} \
        if isinstance(members, dict) else set()
    if _old_export(data):
        return "export"
    if "bounds" in data:
        return "tradeoff curve"
    if Path(manifest).name == "robustness.manifest.json":
        return "robustness"
    if ".pdf" in suffixes:
        return "report"
    if suffixes == {".npz"}:
        return "controller"
    if ".csv" in suffixes and suffixes <= {".csv", ".png"}:
        return "simulation"
    return None


def check_set_kind(label: str, manifest: str | Path, kind: str) -> None:
    """Refuse to publish a ``kind`` set where the manifest of another kind of set is:
    replacing it would remove that set's files (an export into a report's PNG folder).

    Raises
    ------
    ConfigError
        Naming the option, the manifest and both kinds.
    """
    old = set_kind(read_manifest(manifest), manifest)
    if old is not None and old != kind:
        raise ConfigError(label, f"{manifest} is the manifest of another set (of kind "
                          f"'{old}', not '{kind}'): publishing here would remove or replace "
                          "its files; choose another output")


class FileSet:
    """Files staged for :func:`publish_set`: ``stage(target)`` is where to write ``target``.

    Each target's folder gets one short-named staging folder (``.aris-XXXXXXXX.tmp``), so
    the final renames stay within one file system.
    """

    def __init__(self, targets, manifest: Path, kind: str = "files", inputs=(),
                 label: str = "-o", recorded=()):
        self.targets = [Path(t) for t in targets]
        self.recorded = [Path(r) for r in recorded]
        self.manifest = Path(manifest)
        self.kind = kind
        self.inputs = [(lbl, Path(p)) for lbl, p in inputs if p is not None]
        self.label = label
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
        members.update({os.path.relpath(r, base): file_sha256(r) for r in self.recorded})
        # info never overrides what identifies the set (an export's meta has its own "kind")
        extra = {k: v for k, v in info.items() if k not in _RESERVED}
        return json.dumps({"kind": MANIFEST_KIND, "set_kind": self.kind,
                           "set_id": uuid.uuid4().hex,
                           "created": _dt.datetime.now(_dt.timezone.utc).isoformat(),
                           **extra, "members": members}, indent=2, default=str)

    def prepare(self, info: dict) -> None:
        """Check that every member was written and stage the manifest (written last)."""
        missing = [t for t in self.targets if t not in self._staged or
                   not self._staged[t].exists()]
        if missing:
            raise RuntimeError(f"set member not written: {missing[0]}")
        absent = [r for r in self.recorded if not r.is_file()]
        if absent:
            raise RuntimeError(f"recorded set member missing: {absent[0]}")
        self.stage(self.manifest).write_text(self.manifest_text(info))

    def commit(self) -> None:
        """Rename every staged file over its target, the manifest last (call under the lock).

        Refused (nothing renamed) when a target is an input or the manifest there is of
        another kind of set: :func:`check_outputs` said so before the work, this holds under
        the lock whatever happened meanwhile. Members of the previous set that are not in
        this one are removed (:meth:`stale`), so the folder never holds a mix of two sets.
        On an OS error the targets replaced so far are restored.
        """
        for target in self.targets + [self.manifest]:
            refuse_input(self.label, target, self.inputs)
        check_set_kind(self.label, self.manifest, self.kind)
        stale = self.stale(read_manifest(self.manifest) or {})
        self._replace_all(self.targets + [self.manifest], stale)

    def stale(self, old: dict) -> list[Path]:
        """The members of the previous set (its manifest ``old``) to remove.

        Only what this command itself would have written: members of a set of this kind (a
        manifest of no known kind names files nobody can vouch for), in the folders of this
        set whatever the old manifest says, not replaced by this set, never an input of the
        command, and whose bytes are still the SHA-256 the old manifest recorded -- a file
        the user replaced (or linked), or one the manifest never wrote, is left alone.
        """
        if set_kind(old, self.manifest) != self.kind:
            return []
        folders = {t.parent.resolve() for t in self.targets}
        keep = self.targets + self.recorded + [self.manifest] + [p for _, p in self.inputs]
        members = old.get("members") if isinstance(old.get("members"), dict) else {}
        stale = []
        for name, digest in members.items():
            path = self.manifest.parent / str(name)
            if (path.parent.resolve() in folders and path.is_file() and not path.is_symlink()
                    and all(not _same_file(path, k) for k in keep)
                    and _sha256_or_none(path) == digest):
                stale.append(path)
        return stale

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


def _sha256_or_none(path: Path) -> str | None:
    try:
        return file_sha256(path)
    except OSError:
        return None


@contextmanager
def publish_set(targets, manifest, info: dict | None = None, kind: str = "files",
                inputs=(), label: str = "-o", recorded=()):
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

    A set replaces the previous set of its manifest: its members that the new set does not
    have are removed, but only files of a set of the same ``kind``, never an input, and only
    while they hold the bytes the old manifest recorded (:meth:`FileSet.stale`). A manifest
    of another kind of set is not replaced (:func:`check_set_kind`).

    Parameters
    ----------
    targets : iterable of path
        The files of the set.
    manifest : path
        Where the manifest goes (a member of the set itself).
    info : dict, optional
        Added to the manifest (``config_name``, ``config_sha256``, ...).
    kind : str
        The kind of set, recorded as ``set_kind``: ``controller`` (synthesize), ``report``,
        ``simulation``, ``robustness``, ``tradeoff curve``, ``export``, ``montecarlo study``,
        ``sweep study``; ``files`` by default.
    inputs : iterable of (label, path)
        The command's input files: never overwritten, never removed as stale members.
    label : str
        The option the set's outputs were given by (named in a refusal).
    recorded : iterable of path
        Members already in place, written before the set by the command itself (a study's
        resumable table parts): listed in the manifest with their SHA-256, never renamed,
        never removed as stale.

    Raises
    ------
    ConfigError
        A target is an input, or the manifest is another kind of set's (nothing renamed).
    """
    files = FileSet(targets, manifest, kind, inputs, label, recorded)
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
