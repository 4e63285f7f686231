"""Robust stability of a closed loop over the config's ``uncertainty:`` section (mu analysis).

The loop seen by the perturbation is M(s): the closed loop (controller on the centre model of
the :class:`~aris_ctl.design.uncertainty.UncertainModel`) from ``w:delta`` to ``z:delta``.
Delta is normalized so that ||Delta|| <= 1 is the whole configured box; the robust-stability
margin k_m = 1 / max_w mu(M(jw)) is the largest box scaling k for which every Delta with
||Delta|| <= k leaves the loop stable (main loop theorem, Zhou-Doyle-Glover thm. 11.8), so
k_m >= 1 means robustly stable over the ranges.

Bounds (:mod:`aris_ctl.synthesis.dscales`): the upper bound is Osborne's scaled sigma_max at every
grid frequency, tightened by the D-G LMI where it sets the peak; the lower bound is the
largest of the single-block exact values per frequency and 1/k of the smallest destabilizing
real perturbation found along trial directions, each verified by rebuilding the model from
the scaled config and closing the loop (:func:`destabilizing_scale`).

References
----------
.. [1] K. Zhou, J. C. Doyle, K. Glover, *Robust and Optimal Control*, 1996, ch. 11.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import control as ct
import numpy as np

from ..design.uncertainty import (
    ROBUST_ISOLATION_HZ,
    ROBUST_STABILITY_HZ,
    UncertainModel,
    perturbed_model,
    smallest_destabilizing,
)
from ..synthesis.dscales import dg_bound, refined_mu_bounds
from .closed_loop import close_loop


@dataclass
class RobustStability:
    f_hz: np.ndarray
    mu_upper: np.ndarray
    mu_lower: np.ndarray
    mu_upper_peak: float
    mu_lower_peak: float
    frequency_hz: float
    destabilizing: dict = field(default_factory=dict)   # parameter -> scale factor
    destabilizing_verified: bool = False
    dg_frequencies: int = 0
    reason: str = ""          # why ``destabilizing`` is what it is (empty set or centre)

    @property
    def margin_lower(self) -> float:
        return 1.0 / self.mu_upper_peak if self.mu_upper_peak > 0 else np.inf

    @property
    def margin_upper(self) -> float:
        return 1.0 / self.mu_lower_peak if self.mu_lower_peak > 0 else np.inf

    @property
    def robustly_stable(self) -> bool:
        return self.margin_lower >= 1.0

    def to_dict(self) -> dict:
        """The JSON of the analysis: peaks, margins, the curves per frequency (JSON has no
        inf: a non-finite number is null, e.g. mu at an unstable centre)."""
        gap = self.mu_upper_peak - self.mu_lower_peak
        return {"mu_upper_peak": _finite(self.mu_upper_peak),
                "mu_lower_peak": _finite(self.mu_lower_peak),
                "frequency_hz": _finite(self.frequency_hz),
                "margin_lower": _finite(self.margin_lower),
                "margin_upper": _finite(self.margin_upper), "gap": _finite(gap),
                "destabilizing": self.destabilizing,
                "destabilizing_verified": self.destabilizing_verified,
                "destabilizing_reason": self.reason,
                "dg_frequencies": self.dg_frequencies, "robustly_stable": self.robustly_stable,
                "f_hz": [float(v) for v in self.f_hz],
                "mu_upper": [_finite(v) for v in self.mu_upper],
                "mu_lower": [_finite(v) for v in self.mu_lower]}


def _finite(v):
    """A float for JSON, None when it is not finite."""
    v = float(v)
    return v if np.isfinite(v) else None


def delta_loop(um: UncertainModel, controller, extra_in=(), extra_out=(),
               closed: ct.StateSpace | None = None) -> ct.StateSpace:
    """M(s): the closed loop from every ``w:delta*`` input (then ``extra_in``) to every
    ``z:delta*`` output (then ``extra_out``); ``closed``: that loop, when already closed."""
    cl = close_loop(um.system, controller) if closed is None else closed
    ins = [n for n in cl.input_labels if n.startswith("w:delta")] + list(extra_in)
    outs = [n for n in cl.output_labels if n.startswith("z:delta")] + list(extra_out)
    return cl[outs, ins]


def _structure(um: UncertainModel) -> list[tuple[int, str]]:
    return [(size, kind) for _, size, kind in um.blocks]


def _closed_poles(um: UncertainModel, controller, deltas: dict) -> np.ndarray:
    return np.linalg.eigvals(close_loop(um.evaluate(deltas), controller).A)


def destabilizing_scale(um: UncertainModel, controller, direction: dict, k_max: float,
                        tol: float = 1e-3, with_frequency: bool = False):
    """Smallest k <= k_max with the loop unstable at deltas = k * direction (None: none).

    With ``with_frequency`` returns (k, f_hz): f_hz is the frequency of the pole that crosses
    the imaginary axis there (real mu is discontinuous in frequency, so the analysis grid
    must contain it).
    """
    k, f_hz = smallest_destabilizing(
        lambda k: _closed_poles(um, controller, {p: k * v for p, v in direction.items()}),
        k_max, tol)
    return (k, f_hz) if with_frequency else k


def robust_stability(um: UncertainModel, controller, config=None, f_hz=None,
                     n_random: int = 8, seed: int = 0, budget: int = 40) -> RobustStability:
    """mu bounds of the loop and the smallest destabilizing real perturbation found.

    With ``config`` the destabilizing point is verified by rebuilding the model from the
    scaled config (:func:`~aris_ctl.design.uncertainty.perturbed_model`).
    """
    f = np.asarray(ROBUST_STABILITY_HZ if f_hz is None else f_hz, float)
    centre = _closed_poles(um, controller, {})
    if centre.real.max(initial=-np.inf) >= 0:
        return _unstable_centre(um, controller, config, f, centre)
    best_k, best_dir, crossings = None, None, []
    for d in um.box_directions(n_random, seed) if um.params else []:
        # tight tolerance: the crossing frequency must be exact for the grid point to see it
        k, f_cross = destabilizing_scale(um, controller, d, um.physical_limit(), tol=1e-9,
                                         with_frequency=True)
        if k is not None:
            crossings.append(max(f_cross, f[0]))
            if best_k is None or k < best_k:
                best_k, best_dir = k, d
    f = np.unique(np.concatenate([f, crossings]))   # the grid holds every crossing found
    f, upper, lower, n_dg = refined_mu_bounds(delta_loop(um, controller), _structure(um), f,
                                              budget)
    lower_peak = float(lower.max(initial=0.0))
    result = RobustStability(f, upper, lower, float(upper.max()), lower_peak,
                             float(f[int(np.argmax(upper))]), dg_frequencies=n_dg)
    if best_k is None:
        result.reason = (f"none found along {len(um.box_directions(n_random, seed))} trial "
                         f"directions up to {um.physical_limit():.4g} x the ranges (where a "
                         "scale factor would reach 0)" if um.params else
                         "no real parameter: only the complex block's per-frequency bound")
    else:
        result.mu_lower_peak = max(lower_peak, 1.0 / best_k)
        deltas = {p: best_k * v for p, v in best_dir.items()}
        result.destabilizing = um.scales(deltas)
        if config is not None:
            result.destabilizing_verified = _verify(config, um, controller, deltas)
    return result


def _unstable_centre(um: UncertainModel, controller, config, f: np.ndarray,
                     poles: np.ndarray) -> RobustStability:
    """The result when the loop is unstable at the centre of the box (every delta 0).

    The main loop theorem needs a stable M(s); here Delta = 0 itself destabilizes, so the
    margin is 0 (mu infinite at every frequency) and the centre is the destabilizing set.
    """
    worst = poles[np.argmax(poles.real)]
    inf = np.full(f.shape, np.inf)
    result = RobustStability(f, inf, inf.copy(), np.inf, np.inf,
                             float(abs(worst.imag) / (2 * np.pi)), destabilizing=um.scales({}),
                             reason="the loop is unstable at the centre of the ranges "
                                    f"(closed-loop pole {worst:.4g})")
    if config is not None:
        result.destabilizing_verified = _verify(config, um, controller, {})
    return result


def _verify(config, um: UncertainModel, controller, deltas: dict) -> bool:
    """Rebuild the model at the destabilizing scales (1.001 x beyond) and close the loop."""
    past = {p: 1.001 * v for p, v in deltas.items()}
    model = perturbed_model(config, um.params, um.scales(past))
    return bool(np.max(np.linalg.eigvals(close_loop(model, controller).A).real) >= 0)



@dataclass
class WorstCase:
    """Worst-case |T| of one transmissibility channel at one frequency over the box."""

    axis: str
    f_hz: float
    nominal_db: float
    lower_db: float          # attained by ``worst`` (a verified parameter set)
    upper_db: float          # mu bound: no parameter set in the box gives more
    limit_db: float
    mu_upper: float          # robust-performance mu with the performance weight 1/limit
    worst: dict = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        return self.upper_db <= self.limit_db


def _gain(um: UncertainModel, controller, deltas: dict, point: str, axis: str, w: float):
    cl = close_loop(um.evaluate(deltas), controller)
    sys = cl[[f"a:{point}:{axis}"], [f"w:a_in:{axis}"]]
    return float(abs(np.asarray(sys(1j * w)).ravel()[0]))


def _worst_parameters(um, controller, point, axis, w, n_random, seed):
    """Largest |T(jw)| over coordinate extremes, random vertices, then one coordinate sweep."""
    names = [n for n, _, kind in um.blocks if kind == "real"]
    cands = [{}, um.nominal_deltas()] + um.box_directions(n_random, seed)
    gains = [_gain(um, controller, d, point, axis, w) for d in cands]
    best = dict(cands[int(np.argmax(gains))])
    g_best = max(gains)
    for n in names:                        # coordinate ascent over the box edges and centre
        for v in (-1.0, 0.0, 1.0):
            trial = {**best, n: v}
            g = _gain(um, controller, trial, point, axis, w)
            if g > g_best:
                g_best, best = g, trial
    return g_best, best


def _rp_mu(M: np.ndarray, blocks, gamma: float, start=None):
    """mu of [[M11, M12], [M21/gamma, M22/gamma]] with a 1x1 complex performance block."""
    scaled = M.copy()
    scaled[-1, :] /= gamma
    return dg_bound(scaled, list(blocks) + [(1, "complex")], start, full=True)


def worst_case_gain(um, controller, point, axis, f_hz, limit_db, n_random=8, seed=0,
                    rel_tol=0.03, closed: ct.StateSpace | None = None) -> WorstCase:
    """Bounds on max over the box of |T(j 2 pi f)| (T: a_in -> a:point on ``axis``).

    Upper: the smallest gamma with robust-performance mu < 1 (main loop theorem with a
    complex performance block; bisection, each step warm-started from the last scalings; mu
    by D-G scalings is an upper bound, so gamma is one too). Lower: the worst parameter set
    found, its gain computed on the closed loop of the LFT. Both are exact at this frequency
    only: the box is searched at fixed w.
    """
    w = 2 * np.pi * f_hz
    M = np.asarray(delta_loop(um, controller, [f"w:a_in:{axis}"], [f"a:{point}:{axis}"],
                              closed)(1j * w))
    blocks = _structure(um)
    nominal = _gain(um, controller, um.nominal_deltas(), point, axis, w)   # the config's values
    g_low, worst = _worst_parameters(um, controller, point, axis, w, n_random, seed)
    lo, hi = g_low, g_low * 1.5
    mu_hi, z = _rp_mu(M, blocks, hi)
    while mu_hi >= 1:
        lo, hi = hi, hi * 3
        mu_hi, z = _rp_mu(M, blocks, hi, z)
    while hi - lo > rel_tol * hi:
        mid = 0.5 * (lo + hi)
        mu_mid, z_mid = _rp_mu(M, blocks, mid, z)
        if mu_mid < 1:
            hi, z = mid, z_mid
        else:
            lo = mid
    db = lambda g: float(20 * np.log10(max(g, 1e-300)))  # noqa: E731
    mu_at_limit = _rp_mu(M, blocks, 10 ** (limit_db / 20), z)[0]
    return WorstCase(axis, f_hz, db(nominal), db(g_low), db(hi), float(limit_db),
                     mu_at_limit, um.scales(worst))


def robust_isolation(um, controller, requirement, f_hz=ROBUST_ISOLATION_HZ) -> list[WorstCase]:
    """Worst-case transmissibility of every isolation axis at the requirement frequencies."""
    closed = close_loop(um.system, controller)   # one loop for every axis and frequency
    out = []
    for axis in requirement.axes:
        for f in f_hz:
            limit = float(requirement.limit_db(np.array([f]))[0])
            if np.isfinite(limit):
                out.append(worst_case_gain(um, controller, requirement.point, axis, f, limit,
                                           closed=closed))
    return out


def robust_performance_summary(cases: list[WorstCase]) -> dict:
    """The JSON of :func:`robust_isolation`: mu bounds and the worst-case table.

    mu_lower: a verified parameter set delta (||delta|| <= 1) with gain g > limit L makes
    diag(delta, L/g) destabilize the loop closed by the performance block, so
    mu_RP >= 1 / max(1, L / g) (Zhou-Doyle-Glover thm. 11.9).
    """
    table: dict = {}
    lower = 0.0
    for c in cases:
        ratio = 10 ** ((c.lower_db - c.limit_db) / 20)
        lower = max(lower, min(1.0, ratio))
        table.setdefault(c.axis, {})[f"{c.f_hz:g} Hz"] = {
            "nominal": c.nominal_db, "lower": c.lower_db, "upper": c.upper_db,
            "limit": c.limit_db, "passed": c.passed, "worst": c.worst}
    return {"mu_upper_peak": max((c.mu_upper for c in cases), default=0.0),
            "mu_lower_peak": lower, "worst_case_transmissibility_db": table,
            "passed": all(c.passed for c in cases)}
