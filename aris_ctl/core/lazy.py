"""Modules imported on first use (the standard library's :class:`importlib.util.LazyLoader`).

cvxpy takes ~0.2 s to import and is needed only when an LMI or conic program is actually
solved; the Youla and Riccati paths of ``synthesize`` (and every other command that imports
the synthesis package) do not solve one. ``cp = lazy_module("cvxpy")`` gives a module object
whose first attribute access runs the real import.

References
----------
.. [1] Python documentation, ``importlib`` -- "Implementing lazy imports".
"""

from __future__ import annotations

import importlib.util
import sys
import types


def lazy_module(name: str) -> types.ModuleType:
    """The module ``name``: the imported one if it is loaded, else a lazily loading one.

    Raises
    ------
    ModuleNotFoundError
        ``name`` is not installed (found out now, not at first use).

    Examples
    --------
    >>> json = lazy_module("json")
    >>> json.dumps([1])
    '[1]'
    """
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.find_spec(name)
    if spec is None or spec.loader is None:
        raise ModuleNotFoundError(f"No module named {name!r}", name=name)
    loader = importlib.util.LazyLoader(spec.loader)
    spec.loader = loader
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    loader.exec_module(module)
    return module
