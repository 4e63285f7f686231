"""Isolation analysis: data only (no plotting). See :mod:`.check` for the CLI entry point.

Public API
----------
- :func:`close_loop` (:mod:`.closed_loop`): model + controller -> closed-loop StateSpace.
- :func:`frequency_data` (:mod:`.freqresp`): transmissibility, compliance, S/T/L.
- :func:`margin_data` (:mod:`.margins`): loop-at-a-time and disk margins, poles.
- :func:`environment_psd` (:mod:`.environment`): the disturbance environment as PSDs.
- :func:`analyze`, :func:`evaluate`, :func:`run_check` (:mod:`.check`).
- :func:`section7_responses` (:mod:`.timeresp`) -> :class:`TimeResponse`
  (:mod:`.scenario_response`), the one result type of a scenario run.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

# public name -> its submodule, imported on first access (PEP 562): importing one analysis
# module (e.g. scenario_response from the config layer's users) does not import them all
_LAZY = {
    "Analysis": "check", "analyze": "check", "evaluate": "check", "run_check": "check",
    "close_loop": "closed_loop", "closed_loop_poles": "closed_loop",
    "loop_at_a_time": "closed_loop", "open_loop": "closed_loop",
    "environment_psd": "environment", "frequency_data": "freqresp", "margin_data": "margins",
    "section7_responses": "timeresp", "CheckResult": "verdict", "RequirementResult": "verdict",
    "TimeResponse": "scenario_response",
}

__all__ = [
    "Analysis", "CheckResult", "RequirementResult", "TimeResponse", "analyze", "close_loop",
    "closed_loop_poles", "environment_psd", "evaluate", "frequency_data", "loop_at_a_time",
    "margin_data", "open_loop", "run_check", "section7_responses",
]

if TYPE_CHECKING:
    from .check import Analysis, analyze, evaluate, run_check
    from .closed_loop import close_loop, closed_loop_poles, loop_at_a_time, open_loop
    from .environment import environment_psd
    from .freqresp import frequency_data
    from .margins import margin_data
    from .scenario_response import TimeResponse
    from .timeresp import section7_responses
    from .verdict import CheckResult, RequirementResult


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
