"""The data of the gate: the :class:`Analysis` that ``check`` judges (and the report draws),
one :class:`RequirementResult` per judged requirement and the :class:`CheckResult` holding
them (data only; the CLI prints ``failure_lines()``)."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import control as ct
import numpy as np

from ..config.sections.requirements import Requirements
from .budgets import BandPrediction, Budgets
from .environment import EnvironmentPSD
from .freqresp import FrequencyData
from .margins import MarginData
from .robust_margins import DelayMargin, DiskMargin
from .sampled import SampledStability
from .timedomain import ClosedLoopRun


@dataclass
class RequirementResult:
    """One judged (or, with ``judged=False``, only reported) requirement."""

    name: str
    passed: bool
    worst_margin_db: float | None  # limit over value in dB (>= margin_db passes)
    where: str
    value: float | None = None
    limit: float | None = None
    unit: str = ""
    source: str = ""
    judged: bool = True
    detail: str = ""


@dataclass
class CheckResult:
    stable: bool
    max_real_pole: float
    requirements: list[RequirementResult] = field(default_factory=list)
    info: list[RequirementResult] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return self.stable and all(r.passed for r in self.requirements)

    @property
    def exit_code(self) -> int:
        return 0 if self.ok else 1

    def failures(self) -> list[RequirementResult]:
        return [r for r in self.requirements if not r.passed]

    def failure_lines(self) -> list[str]:
        """One line per failed requirement: which, where, by how much."""
        lines = []
        for r in self.failures():
            by = f" by {-r.worst_margin_db:.2f} dB" if r.worst_margin_db is not None else ""
            lines.append(f"FAIL {r.name}: {r.where}{by}" + (f" ({r.detail})" if r.detail else ""))
        return lines

    def to_dict(self) -> dict:
        """``{"stable", "max_real_pole", "passed", "requirements": [...], "info": [...]}``."""
        clean = lambda d: {k: _finite(v) for k, v in d.items()}  # noqa: E731
        return {"stable": self.stable, "max_real_pole": _finite(self.max_real_pole),
                "passed": self.ok,
                "requirements": [clean(asdict(r)) for r in self.requirements],
                "info": [clean(asdict(r)) for r in self.info]}


def _finite(v):
    """JSON has no inf/nan: non-finite numbers become null."""
    if isinstance(v, float) and not np.isfinite(v):
        return None
    return v


@dataclass
class RobustData:
    """Multiloop robustness of the loop (``None`` fields: not computed, loop unstable)."""

    controller: object  # ControllerSpec: sample rate, delay, ...
    disks: list[DiskMargin] = field(default_factory=list)
    delay: DelayMargin | None = None
    output_loops: list[tuple] = field(default_factory=list)  # (name, GM dB, f, PM deg, f)
    sampled: SampledStability | None = None
    # continuous design only: the input disk of its loop sampled at the config rate
    sampled_disk: DiskMargin | None = None
    delay_s: float | None = None  # computational delay the delay margin is judged against
    sample_rate_hz: float | None = None  # rate of the loop (the config's, or the controller's)
    included_lag_s: float = 0.0  # lag already in the analysed loop (discrete: n T + T/2)


@dataclass
class Analysis:
    """Every analysis result the report draws and the check judges."""

    name: str
    model: ct.StateSpace
    controller: ct.StateSpace
    closed: ct.StateSpace
    opened: ct.StateSpace
    requirements: Requirements
    environment: EnvironmentPSD
    freq: FrequencyData
    margins: MarginData
    bands: BandPrediction
    budgets: Budgets
    robust: RobustData | None = None
    runs: list[ClosedLoopRun] = field(default_factory=list)
    mu: object | None = None   # analysis.robustness.RobustStability when requested
    sampled: object = None  # the SampledLoop of a discrete controller (None: continuous)
