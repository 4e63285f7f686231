"""The on-disk cache of aris-ctl: where it lives and the trust rule for reading it.

Two things are cached: the sympy derivations (:mod:`aris_ctl.models.derivation_cache`) and
pint's unit factors (:func:`aris_ctl.core.units.unit_factor`). Both follow one rule: the
directory is created ``0700``; an entry is read only if it and its directory are owned by the
current user and not writable by group or others; entries are written atomically
(:func:`aris_ctl.core.io.atomic_write`); anything unexpected is a miss, never an error.

Location: ``$ARIS_CTL_CACHE`` if set (``off`` disables the cache), else
``$XDG_CACHE_HOME/aris-ctl``, else ``~/.cache/aris-ctl``.
"""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path


def cache_dir() -> Path | None:
    """The cache directory, or None when ``ARIS_CTL_CACHE=off``."""
    env = os.environ.get("ARIS_CTL_CACHE")
    if env is not None:
        return None if env.strip().lower() in ("off", "0", "no", "") else Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "aris-ctl"


def is_private(path: Path) -> bool:
    """Owned by this user and not writable by group or others."""
    info = path.stat()
    return info.st_uid == os.getuid() and not info.st_mode & (stat.S_IWGRP | stat.S_IWOTH)


def read_entry(name: str) -> dict | None:
    """The JSON object of cache entry ``name`` if it exists and may be trusted, else None."""
    folder = cache_dir()
    path = None if folder is None else folder / name
    try:
        if path is None or not path.is_file() or not (is_private(folder) and is_private(path)):
            return None
        entry = json.loads(path.read_text())
        return entry if isinstance(entry, dict) else None
    except (OSError, ValueError):
        return None


def write_entry(name: str, entry: dict) -> Path | None:
    """Write cache entry ``name`` (atomic); None if the cache is off or cannot be written."""
    from .io import atomic_write

    folder = cache_dir()
    if folder is None:
        return None
    try:
        folder.mkdir(mode=0o700, parents=True, exist_ok=True)
        path = folder / name
        with atomic_write(path, "w") as handle:
            json.dump(entry, handle)
        return path
    except OSError:
        return None
