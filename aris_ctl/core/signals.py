"""Signal names: dotted in files and on screen, colon-separated inside python-control.

python-control rejects '.' in signal names, so ``u.coil3`` in a file is ``u:coil3`` in a
:class:`control.StateSpace`. Convert only here.
"""

from __future__ import annotations

from collections.abc import Iterable


def to_ct(name: str) -> str:
    """File/CLI name -> python-control name (``w.a_in.x`` -> ``w:a_in:x``).

    Examples
    --------
    >>> to_ct("y.rel_pos.x")
    'y:rel_pos:x'
    """
    return name.replace(".", ":")


def from_ct(name: str) -> str:
    """python-control name -> file/CLI name (``w:a_in:x`` -> ``w.a_in.x``).

    Examples
    --------
    >>> from_ct("u:coil1")
    'u.coil1'
    """
    return name.replace(":", ".")


def to_ct_list(names: Iterable[str]) -> list[str]:
    return [to_ct(n) for n in names]


def from_ct_list(names: Iterable[str]) -> list[str]:
    return [from_ct(n) for n in names]


def group(names: Iterable[str], prefix: str) -> list[int]:
    """Indices of the names (either spelling) that start with ``prefix`` (e.g. ``w.a_in``)."""
    want = from_ct(prefix)
    return [i for i, n in enumerate(names)
            if from_ct(n) == want or from_ct(n).startswith(want + ".")]
