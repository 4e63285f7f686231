"""Modules imported on first use.

cvxpy takes ~0.2 s to import and is needed only when an LMI or conic program is actually
solved; the Youla and Riccati paths of ``synthesize`` (and every other command that imports
the synthesis package) do not solve one. :data:`cvxpy` stands for the module (``from
..core.lazy import cvxpy as cp``): its first attribute access imports it through
:func:`importlib.import_module`.

Not :class:`importlib.util.LazyLoader`: on Python 3.11 (the oldest this package supports) its
module object is not thread-safe at the first access (python/cpython gh-114763, fixed in
3.12), and a Dask worker with several threads may run two designs at once. The import system's
own locks make this one safe: concurrent first accesses import once and get the same module.

References
----------
.. [1] Python documentation, ``importlib`` -- "Implementing lazy imports".
"""

from __future__ import annotations

import importlib
import importlib.util
import types


class LazyModule:
    """The module ``name``, imported at the first attribute access.

    Raises
    ------
    ModuleNotFoundError
        ``name`` is not installed (found out when the proxy is made, not at first use).

    Examples
    --------
    >>> json = LazyModule("json")
    >>> json.dumps([1])
    '[1]'
    """

    def __init__(self, name: str):
        if importlib.util.find_spec(name) is None:
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        self._name = name
        self._module: types.ModuleType | None = None

    def __getattr__(self, attr: str):
        # only called for names the proxy itself lacks: everything but _name and _module
        module = self._module
        if module is None:
            module = self._module = importlib.import_module(self._name)
        return getattr(module, attr)

    def __repr__(self) -> str:
        state = "imported" if self._module is not None else "not imported yet"
        return f"<lazy module {self._name!r} ({state})>"


cvxpy = LazyModule("cvxpy")  # the LMI and conic programs of synthesis (~0.2 s to import)
