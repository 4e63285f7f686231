"""Domain errors and the exit codes the CLI maps them to.

Only :mod:`aris_ctl.app.cli` turns these into exit codes; library code raises them.
"""

from __future__ import annotations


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


class Terminated(KeyboardInterrupt):
    """SIGTERM as an exception (exit code 143), so ``finally`` clean-up runs as for Ctrl-C."""
