"""Coerce models and controllers to named python-control StateSpace objects.

A model or controller may arrive as a :class:`control.StateSpace` (colon-separated names,
see :mod:`aris_ctl.core.signals`) or as the dict that :func:`aris_ctl.core.io.load_npz` returns
(``A, B, C, D, input_names, output_names, meta`` with dotted names).
"""

from __future__ import annotations

import control as ct
import numpy as np

from ..core.constants import AXES
from ..core.errors import ConfigError
from ..core.io import named_statespace


def as_statespace(obj, what: str = "system") -> ct.StateSpace:
    """Return ``obj`` as a named StateSpace.

    Parameters
    ----------
    obj : control.StateSpace or dict
        A StateSpace, or a dict with ``A, B, C, D, input_names, output_names``.
    what : str
        Used in error messages (``"model"``, ``"controller"``).

    Returns
    -------
    control.StateSpace
        With python-control (colon) signal names.

    Raises
    ------
    ConfigError
        When a dict lacks matrices or names, or the shapes disagree.
    """
    if isinstance(obj, ct.StateSpace):
        return obj
    for attr in ("sys", "ss", "system", "statespace"):
        inner = getattr(obj, attr, None)
        if isinstance(inner, ct.StateSpace):
            return inner
    if not isinstance(obj, dict):
        raise ConfigError(what, "expected a StateSpace or an .npz dict", type(obj).__name__)
    return named_statespace(obj, what)


def labels_with(names, prefix: str) -> list[str]:
    """Labels that start with ``prefix`` followed by ':' (colon spelling)."""
    return [n for n in names if n.startswith(prefix + ":")]


def index_of(names, label: str) -> int | None:
    names = list(names)
    return names.index(label) if label in names else None


def add_angular_acceleration(model: ct.StateSpace) -> ct.StateSpace:
    """Append outputs ``a:alpha:x|y|z``: inertial angular acceleration of the flotor.

    The relative rotation is theta = 2 beta = 2 x_d, so the relative angular acceleration is
    2 d(x_e)/dt = 2 (c_e A x + c_e B u) with c_e the output rows ``x:x_e:*``; adding the
    stator angular acceleration ``w:alpha_in:*`` (stator angular velocity negligible,
    docs/conventions.md) gives the inertial flotor angular acceleration.

    Returns the model unchanged when it has no ``x:x_e`` outputs or already has ``a:alpha``.
    """
    outs, ins = list(model.output_labels), list(model.input_labels)
    rows = [index_of(outs, f"x:x_e:{ax}") for ax in AXES]
    if any(r is None for r in rows) or "a:alpha:x" in outs:
        return model
    a, b, c, d = (np.asarray(m, dtype=float) for m in (model.A, model.B, model.C, model.D))
    ce = c[rows]
    c_new, d_new = 2.0 * ce @ a, 2.0 * ce @ b
    for i, ax in enumerate(AXES):
        j = index_of(ins, f"w:alpha_in:{ax}")
        if j is not None:
            d_new[i, j] += 1.0
    return ct.ss(a, b, np.vstack([c, c_new]), np.vstack([d, d_new]), inputs=ins,
                 outputs=outs + [f"a:alpha:{ax}" for ax in AXES], name=model.name)
