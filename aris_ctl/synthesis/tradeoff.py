"""The mixed H2/H-infinity trade-off curve: achieved H2 against the H-infinity bound.

For a sweep of gamma from just above the H-infinity optimum of the H-infinity channel to the
H-infinity norm of the unconstrained H2 design, the Youla synthesis
(:func:`aris_ctl.synthesis.youla.youlasyn`) and the SGC LMI (where it solves) are run; every
point is verified (exact closed-loop norms). Both lower bounds are drawn: the unconstrained H2
optimum (no controller does better in H2) and the H-infinity optimum (no controller does better
in H-infinity).

References
----------
.. [1] S. P. Boyd, C. H. Barratt, "Linear controller design: limits of performance",
   Prentice Hall 1991, ch. 12 (trade-off curves of convex specifications).
.. [2] C. Scherer, P. Gahinet, M. Chilali, "Multiobjective output-feedback control via LMI
   optimization", IEEE TAC 42(7), 896-911, 1997.
"""

from __future__ import annotations

import time

import numpy as np

from ..core.errors import ConfigError, SynthesisError
from ..design.plant import PartitionedPlant

COLUMNS = ("gamma", "youla_h2", "youla_hinf", "youla_order", "youla_seconds", "youla_status",
           "lmi_h2", "lmi_hinf", "lmi_status")


ZERO_OPT_START = 0.7   # sweep start / H2 design's norm where the H-infinity optimum is 0


def default_gammas(g_opt: float, g_h2: float, points: int = 10) -> list[float]:
    """``points`` bounds, geometric from 1.02 x the H-infinity optimum to the H2 design's norm
    (from ``ZERO_OPT_START`` x that norm where the optimum is 0: a geometric sweep cannot
    start at 0, and the design plants' currents channel has optimum 0 at K = 0)."""
    lo, hi = 1.02 * g_opt, g_h2
    if g_opt <= 1e-9 * g_h2:
        lo = ZERO_OPT_START * g_h2
    if not hi > lo:
        return [lo]
    return [float(g) for g in np.geomspace(lo, hi, points)]


def bounds(plant: PartitionedPlant) -> dict:
    """Both lower bounds and the H2 design's H-infinity norm (the end of the sweep)."""
    from ..core.lti import hinf_norm
    from .hinf import hinf_gamma
    from .youla import youla_data

    d = youla_data(plant)
    q = d.plant
    T1 = d.factors["hinf"][0]
    sub = q.subplant(*q.channel("hinf"))
    try:
        g_opt = hinf_gamma(sub)
    except SynthesisError:
        g_opt = _zero_optimum(plant, hinf_norm(*T1))
    return {"h2_optimum": d.h2_opt, "hinf_of_h2_design": hinf_norm(*T1), "hinf_optimum": g_opt}


def _zero_optimum(plant: PartitionedPlant, scale: float) -> float | None:
    """0 where the Riccati bisection cannot run (singular channel) but K = 0 stabilizes the
    plant and gives the H-infinity channel a norm below 1e-9 x ``scale`` (then 0 is the exact
    optimum: no norm is negative, and K = 0 attains it to round-off); else None."""
    from ..core.lti import hinf_norm, is_stable

    if not is_stable(plant.A):
        return None
    wi, zi = plant.channel("hinf")
    sub = plant.subplant(wi, zi)
    level = hinf_norm(sub.A, sub.B1, sub.C1, sub.D11)
    return 0.0 if level <= 1e-9 * scale else None


def _lmi_point(plant, gamma, lmi: str = "conditioned") -> dict:
    """The SGC LMI candidate at ``gamma`` (``lmi="conditioned"``: skipped, with the reason,
    where lambda_max(XY) says the solver cannot resolve the LMIs, as in ``mixed``'s auto)."""
    from .mixed import lmi_mixedsyn
    from .result import channel_norms

    try:
        res = lmi_mixedsyn(plant, gamma=gamma, lmi=lmi)
    except SynthesisError as exc:
        return {"lmi_h2": np.nan, "lmi_hinf": np.nan, "lmi_status": f"failed: {exc}"}
    cand = res.info.get("candidate_h2", {})
    if "lmi" not in cand:
        return {"lmi_h2": np.nan, "lmi_hinf": np.nan,
                "lmi_status": str(res.info.get("lmi_status", "no LMI candidate"))}
    status = "solved" if res.info.get("source") == "lmi" else "solved (not the best)"
    # the LMI candidate's norms: recomputed only when it is the returned controller
    hinf = channel_norms(plant, res.controller, mixed=True)["hinf_norm"] \
        if res.info.get("source") == "lmi" else np.nan
    return {"lmi_h2": cand["lmi"], "lmi_hinf": hinf, "lmi_status": status}


def tradeoff_curve(plant: PartitionedPlant, gammas: list[float] | None = None,
                   points: int = 10, lmi: bool = True,
                   youla_options: dict | None = None) -> tuple[list[dict], dict]:
    """Rows of :data:`COLUMNS` over the gamma sweep and the bounds (``youla_options``:
    passed to :func:`~aris_ctl.synthesis.youla.youlasyn`, e.g. ``order``, ``time_budget``).

    A gamma where Youla fails is kept with NaN norms and its reason; no point is reported
    without an exact H-infinity check (``youla_hinf`` <= gamma). One parametrization serves
    every point: its cutting planes hold for every gamma, so each point starts from the
    cuts of the previous ones.
    """
    from .youla import youla_data, youlasyn

    info = bounds(plant)
    g_opt = info["hinf_optimum"]
    if gammas is not None and g_opt and min(gammas) <= g_opt:
        raise ConfigError("gammas", f"every bound must lie above the H-infinity optimum "
                          f"{g_opt:.6g} of the channel (no controller reaches a smaller one)",
                          min(gammas))
    data = youla_data(plant)
    if gammas is None:
        if info["hinf_optimum"] is None:
            raise SynthesisError("tradeoff: the H-infinity optimum of the channel is unknown "
                                 "(Riccati assumptions fail on it); give the bounds (--gammas)")
        gammas = default_gammas(info["hinf_optimum"], info["hinf_of_h2_design"], points)
    rows = []
    for g in sorted(gammas):
        t0 = time.perf_counter()
        row = {"gamma": g}
        try:
            # untruncated: the curve is what the basis achieves (a truncation may add up to
            # 1e-4 to H2, which would blur the flat end of the curve and its monotonicity)
            r = youlasyn(plant, gamma=g, data=data, **{"truncate": False, **(youla_options or {})})
            if not r.hinf_norm <= g:
                raise SynthesisError(f"exact H-inf {r.hinf_norm:.9g} > gamma")
            row.update(youla_h2=r.h2_norm, youla_hinf=r.hinf_norm,
                       youla_order=r.controller_order, youla_status="verified")
        except SynthesisError as exc:
            row.update(youla_h2=np.nan, youla_hinf=np.nan, youla_order=0,
                       youla_status=f"failed: {exc}")
        row["youla_seconds"] = time.perf_counter() - t0
        row.update(_lmi_point(plant, g) if lmi else
                   {"lmi_h2": np.nan, "lmi_hinf": np.nan, "lmi_status": "not run"})
        rows.append(row)
    h2 = [r["youla_h2"] for r in rows if np.isfinite(r["youla_h2"])]
    info["monotone"] = bool(all(b <= a * (1 + 1e-9) for a, b in zip(h2[:-1], h2[1:], strict=True)))
    info["verified_points"] = len(h2)
    return rows, info


__all__ = ["tradeoff_curve", "default_gammas", "bounds", "COLUMNS"]
