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

from .check import Analysis, analyze, evaluate, run_check
from .closed_loop import close_loop, closed_loop_poles, loop_at_a_time, open_loop
from .environment import environment_psd
from .freqresp import frequency_data
from .margins import margin_data
from .scenario_response import TimeResponse
from .timeresp import section7_responses
from .verdict import CheckResult, RequirementResult

__all__ = [
    "Analysis", "CheckResult", "RequirementResult", "TimeResponse", "analyze", "close_loop",
    "closed_loop_poles", "environment_psd", "evaluate", "frequency_data", "loop_at_a_time",
    "margin_data", "open_loop", "run_check", "section7_responses",
]
