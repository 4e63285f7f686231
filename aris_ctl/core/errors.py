"""Domain errors and the exit codes the CLI maps them to.

Only :mod:`aris_ctl.app.cli` turns these into exit codes; library code raises them.
"""

from __future__ import annotations

import re


class ArisError(Exception):
    """Base class of every error aris-ctl reports to the user in one line."""

    exit_code = 1


class ConfigError(ArisError):
    """Bad input: config key, file, unit or shape (exit code 2).

    Parameters
    ----------
    path : str
        Key path in the config, e.g. ``umbilicals[2].stiffness`` (empty for file errors).
    message : str
        What was wrong and what was expected.
    value : object, optional
        The offending value, echoed in the message.
    entry : str, optional
        The index of a vector or matrix entry within the key (``[1]``, ``[0][2]``), shown
        after the key path; ``path`` stays the key itself.
    """

    exit_code = 2

    def __init__(self, path: str, message: str, value: object = None, entry: str = ""):
        self.path = path
        self.message = message
        self.value = value
        self.entry = entry
        text = f"{path}{entry}: " if path else ""
        if value is not None:
            shown = repr(value)
            if len(shown) > 80:
                shown = shown[:77] + "..."
            text += f"{message} (got {shown})"
        else:
            text += message
        super().__init__(text)


class SynthesisError(ArisError):
    """A synthesis that could not be carried out or failed numerically (exit code 3)."""

    exit_code = 3


class Infeasible(SynthesisError):
    """The requested specification (e.g. an H-infinity bound) cannot be met (exit code 3)."""

    def __init__(self, message: str, smallest_feasible_gamma: float | None = None):
        self.smallest_feasible_gamma = smallest_feasible_gamma
        super().__init__(message)


class AssumptionError(SynthesisError):
    """A standing assumption of a Riccati-based method does not hold (exit code 3)."""


class UnstableDesign(SynthesisError):
    """The closed loop is not stable (exit code 3, nothing written)."""


class OutOfReach(ArisError):
    """The flotor left the nonlinear model's domain: the reach of the ARIS assembly chains
    (the loop closure has no solution near the reference) or a MIM point beyond its
    ``stops.gap``. Physically the flotor would be on its stops, and the nonlinear model ends
    there (exit code 1)."""


class Terminated(KeyboardInterrupt):
    """SIGTERM as an exception (exit code 143), so ``finally`` clean-up runs as for Ctrl-C."""


# --- pydantic validation errors as one-line ConfigErrors ------------------------------------

_ELEMENT = re.compile(r"^((?:\[\d+\])+): ")


def format_loc(loc: tuple) -> str:
    """Pydantic error location -> ``umbilicals[2].stiffness`` (union member tags dropped)."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif any(c in str(part) for c in "[(") or str(part) in ("EulerFrame",):
            continue  # the name of a union member, not a key
        else:
            out += ("." if out else "") + str(part)
    return out


def _message(err: dict) -> str:
    kind = err.get("type", "")
    msg = err.get("msg", "invalid value")
    if kind == "extra_forbidden":
        return "unknown key"
    if kind == "missing":
        return "required key is missing"
    return msg.removeprefix("Value error, ")


def _best_error(errors: list[dict]) -> dict:
    # With unions pydantic reports one error per member; the deepest is the most specific.
    return max(errors, key=lambda e: (len(format_loc(e["loc"])), e["type"] != "list_type"))


def _model_at(model, loc: tuple):
    """The pydantic model class reached by following ``loc`` from ``model`` (or None)."""
    import typing

    for part in loc:
        if model is None or isinstance(part, int) or not hasattr(model, "model_fields"):
            continue
        field = model.model_fields.get(str(part))
        if field is None:
            return None
        candidates, found = [field.annotation], None
        while candidates and found is None:  # unwrap Optional / list / dict / Annotated
            kind = candidates.pop()
            if isinstance(kind, type) and hasattr(kind, "model_fields"):
                found = kind
            candidates += list(typing.get_args(kind))
        model = found
    return model


def _suggestion(errors: list[dict], err: dict, model) -> str:
    """`` (did you mean 'name'?)`` for an unknown key close to a known or missing one."""
    import difflib

    loc = tuple(err["loc"])
    known = [str(e["loc"][-1]) for e in errors
             if e.get("type") == "missing" and tuple(e["loc"][:-1]) == loc[:-1]]
    parent = _model_at(model, loc[:-1]) if model is not None else None
    if parent is not None:
        known += list(parent.model_fields)
    close = difflib.get_close_matches(str(loc[-1]), known, n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def validation_to_config_error(exc, prefix: str = "", model=None) -> ConfigError:
    """Turn the most specific pydantic error into a one-line :class:`ConfigError`.

    Parameters
    ----------
    exc : pydantic.ValidationError or list of dict
        The validation error, or its ``errors()`` list (dicts with ``loc``, ``type``,
        ``msg`` and ``input``); pydantic itself is not imported here.
    prefix : str, optional
        The key path of the validated section (``design``, ``simulation.scenarios.a``).
    model : pydantic model class, optional
        The model validated: an unknown key close to one of its keys gets "did you mean".

    Returns
    -------
    ConfigError
        Naming the key path, the message and the offending value.
    """
    errors = exc if isinstance(exc, list) else exc.errors()
    unknown = [e for e in errors if e.get("type") == "extra_forbidden"]
    # a misspelt key is also a missing one: report the spelling, not the absence
    err = unknown[0] if unknown else _best_error(errors)
    path = format_loc(err["loc"])
    message, entry = _message(err), ""
    if unknown:
        message += _suggestion(errors, err, model)
    element = _ELEMENT.match(message)
    if element:  # a vector or matrix entry: the converter names its index
        entry, message = element.group(1), message[element.end():]
    if prefix:
        path = f"{prefix}.{path}" if path else prefix
    value = err.get("input")
    if isinstance(value, dict) or err.get("type") == "missing":
        value = None
    return ConfigError(path or "(top level)", message, value, entry)
