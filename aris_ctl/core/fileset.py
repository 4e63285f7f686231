"""The safe publication of outputs: checked targets, and file sets that appear whole.

The files of one result appear together or not at all (:func:`publish_set`, with a
manifest naming every member and its SHA-256); a reader holds :func:`reading_set` so it
never sees half of two sets. :func:`check_outputs` refuses, before anything is computed, an
output that would overwrite an input or cannot be written.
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
