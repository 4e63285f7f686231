"""Monte Carlo over the config's ``uncertainty:`` section with a fixed controller.

Sample ``i`` of seed ``s`` is a function of (s, i) only: its unit-cube point is
``numpy.random.default_rng([s, i]).random(d)`` (or row ``i`` of a Latin hypercube of all N
samples, generated up front from ``s`` with ``--lhs``), mapped to each parameter's range
uniformly or log-uniformly (``uncertainty.distribution``). So a table does not depend on the
chunking, the worker count or a resume. Each sample rebuilds the physical model
(:func:`aris_ctl.design.uncertainty.perturbed_model`), closes the loop with the controller and
records the gate's metrics (:mod:`.metrics`).

The yield is k/n of the samples that meet every judged requirement (a failed point counts as
not meeting them), with the Clopper-Pearson interval [1]_.

References
----------
.. [1] C. J. Clopper, E. S. Pearson, "The use of confidence or fiducial limits illustrated in
   the case of the binomial", Biometrika 26(4), 404-413, 1934.
"""

from __future__ import annotations

import copy
import hashlib
import json
from dataclasses import dataclass, field

import numpy as np

from ..config.loader import config_meta, parse_config
from ..config.sections.uncertainty import parse_uncertainty
from ..core.errors import ConfigError
from ..design.uncertainty import parameters, perturbed_model
from .engine import check_points, check_seed
from .metrics import CHECKS, point_metrics

_CONFIGS: dict = {}  # per worker process: study key -> parsed config


def unit_to_scale(u: np.ndarray, params, distribution: str) -> np.ndarray:
    """Map unit-cube points (..., d) to scale factors in each parameter's [low, high]."""
    low = np.array([p.low for p in params])
    high = np.array([p.high for p in params])
    if distribution == "log_uniform":
        return np.exp(np.log(low) + u * (np.log(high) - np.log(low)))
    return low + u * (high - low)


def lhs_design(n: int, d: int, seed: int) -> np.ndarray:
    """A Latin hypercube of ``n`` points in [0, 1)^d (scipy.stats.qmc, seeded)."""
    from scipy.stats import qmc

    return qmc.LatinHypercube(d=d, seed=np.random.default_rng([seed, 2**31 - 1])).random(n)


def _digest(*parts) -> str:
    h = hashlib.sha256()
    for p in parts:
        h.update(p if isinstance(p, bytes) else json.dumps(p, sort_keys=True, default=str)
                 .encode())
    return h.hexdigest()[:16]


def controller_digest(K) -> str:
    return _digest(*(np.ascontiguousarray(np.asarray(m, float)).tobytes()
                     for m in (K.A, K.B, K.C, K.D)), list(K.input_labels),
                   list(K.output_labels))


@dataclass
class MonteCarloStudy:
    """The points of a Monte Carlo (see the module docstring); sent once to every worker."""

    raw: dict
    sha256: str
    source: str
    controller: object
    n_points: int
    seed: int = 0
    lhs: bool = False
    checks: str = "light"
    params: list = field(default_factory=list)
    distribution: str = "uniform"
    design: np.ndarray | None = None
    key: str = ""

    def config(self):
        if self.key not in _CONFIGS:
            _CONFIGS[self.key] = parse_config(copy.deepcopy(self.raw), self.sha256, self.source)
        return _CONFIGS[self.key]

    def unit(self, index: int) -> np.ndarray:
        if self.design is not None:
            return self.design[index]
        return np.random.default_rng([self.seed, index]).random(len(self.params))

    def scales(self, index: int) -> dict[str, float]:
        s = unit_to_scale(self.unit(index), self.params, self.distribution)
        return {p.name: float(v) for p, v in zip(self.params, s, strict=True)}

    def failed_row(self, index: int) -> dict:
        return {"seed": self.seed, **{f"scale:{k}": v for k, v in self.scales(index).items()}}

    def run_point(self, index: int) -> dict:
        config = self.config()
        scales = self.scales(index)
        model = perturbed_model(config, self.params, scales)
        return {**self.failed_row(index),
                **point_metrics(config, model, self.controller, self.checks)}


def montecarlo_study(config, raw: dict, controller, samples: int, seed: int = 0,
                     lhs: bool = False, checks: str = "light") -> MonteCarloStudy:
    """Validate the inputs and set up the study (nothing is run)."""
    check_points("--samples", samples)
    check_seed(seed)
    if checks not in CHECKS:
        raise ConfigError("--checks", f"expected one of {list(CHECKS)}", checks)
    spec = parse_uncertainty(config)
    if spec is None:
        raise ConfigError("uncertainty", "the config has no uncertainty: section to sample")
    params = [p for p in parameters(config, spec)]
    if not params:
        raise ConfigError("uncertainty", "the uncertainty: section has no scale ranges")
    meta = config_meta(config)
    design = lhs_design(samples, len(params), seed) if lhs else None
    key = _digest(meta["sha256"], controller_digest(controller), seed, lhs,
                  samples if lhs else None, checks, spec.distribution,
                  [(p.name, p.low, p.high) for p in params])
    return MonteCarloStudy(raw, meta["sha256"], meta["source"], controller, samples, seed, lhs,
                           checks, params, spec.distribution, design, key)


def clopper_pearson(k: int, n: int, level: float = 0.95) -> tuple[float, float]:
    """Exact binomial confidence interval of k successes in n trials."""
    from scipy.stats import beta

    a = 1 - level
    lo = 0.0 if k == 0 else float(beta.ppf(a / 2, k, n - k + 1))
    hi = 1.0 if k == n else float(beta.ppf(1 - a / 2, k + 1, n - k))
    return lo, hi


def summarize(table, study: MonteCarloStudy, stats: dict) -> dict:
    """``summary.json``: the yield with its 95 % interval, per-requirement pass rates, worst."""
    rows = table.to_pylist()
    n = len(rows)
    k = sum(bool(r["passed"]) for r in rows)
    errors = [r for r in rows if r["error"]]
    lo, hi = clopper_pearson(k, n) if n else (float("nan"), float("nan"))
    reqs = sorted({c.removeprefix("pass:") for c in table.column_names
                   if c.startswith("pass:")})
    per = {}
    for name in reqs:
        ok = [r[f"pass:{name}"] for r in rows if r[f"pass:{name}"] is not None]
        margins = [r[f"margin_db:{name}"] for r in rows
                   if r[f"margin_db:{name}"] is not None and np.isfinite(r[f"margin_db:{name}"])]
        per[name] = {"pass_fraction": float(np.mean(ok)) if ok else None,
                     "worst_margin_db": float(min(margins)) if margins else None}
    return {
        "config": study.source, "config_sha256": study.sha256, "study_key": study.key,
        "samples": n, "seed": study.seed, "lhs": study.lhs, "checks": study.checks,
        "distribution": study.distribution,
        "parameters": [{"name": p.name, "low": p.low, "high": p.high} for p in study.params],
        "passed": k, "errors": len(errors), "unstable": sum(r["stable"] is False for r in rows),
        "yield": k / n if n else None, "yield_ci95": [lo, hi],
        "yield_text": (f"{100 * k / n:.1f} % of {n} samples pass the {study.checks} gate"
                       + (" (a subset of check; --checks full judges every requirement)"
                          if study.checks == "light" else " (every requirement of check)")
                       + f" (95 % Clopper-Pearson interval {100 * lo:.1f}-{100 * hi:.1f} %)")
        if n else "no samples",
        "first_errors": [f"sample {r['index']}: {r['error']}" for r in errors[:5]],
        "requirements": per,
        "mean_point_seconds": float(np.mean([r["seconds"] for r in rows])) if n else None,
        "run": stats,
    }
