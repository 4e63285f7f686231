"""The Riccati side of the mixed H2/H-infinity LMI path: channel scales, an achievable level
where the channel alone violates the Riccati assumptions, and the Riccati candidates (the H2
optimum, which is the mixed optimum when it meets the bound, and H-infinity central
controllers at the largest admissible level).

References
----------
.. [1] D. Mustafa, K. Glover, "Minimum entropy H-infinity control", Springer 1990 (the central
   controller tends to the H2 optimum as its level grows).
.. [2] J. C. Doyle, K. Glover, P. P. Khargonekar, B. A. Francis, "State-space solutions to
   standard H2 and H-infinity control problems", IEEE TAC 34(8), 1989.
"""

from __future__ import annotations

import numpy as np

from ..core.errors import SynthesisError
from ..design.plant import PartitionedPlant
from .region import loop_violations
from .result import channel_norms


def scales(p: PartitionedPlant, has_h2: bool, gamma: float | None) -> tuple[float, float]:
    """(H2 channel scale, H-infinity channel optimum) from the Riccati methods (None where
    unknown)."""
    from .h2 import h2syn
    from .hinf import hinf_gamma

    s2 = None
    if has_h2:
        for sub in (p.subplant(*p.channel("h2")), p):  # the channel alone, else the full plant
            try:
                res = h2syn(sub, allow_unstable=True)
            except (SynthesisError, ValueError):
                continue
            norms = channel_norms(p, res.controller, mixed=True)
            if norms["h2_norm"] is not None and 0 < norms["h2_norm"] < np.inf:
                s2 = 1.0 / norms["h2_norm"]
                break
    try:
        g_opt = hinf_gamma(p.subplant(*p.channel("hinf")))
    except SynthesisError:
        g_opt = None
    return s2, g_opt


def feasible_gamma(p: PartitionedPlant) -> float | None:
    """An achievable H-infinity-channel level when the channel alone violates the Riccati
    assumptions: its norm under the full-plant H-infinity and H2 controllers."""
    from .h2 import h2syn
    from .hinf import hinfsyn

    levels = []
    for method in (hinfsyn, h2syn):
        try:
            res = method(p, allow_unstable=True)
        except SynthesisError:
            continue
        norms = channel_norms(p, res.controller, mixed=True)
        if norms["closed_loop_stable"] and np.isfinite(norms["hinf_norm"]):
            levels.append(norms["hinf_norm"])
    return min(levels) if levels else None


def riccati_candidates(p: PartitionedPlant, has_h2: bool, gs: float,
                        region: dict | None = None) -> tuple[list, bool]:
    """Controllers from the Riccati methods that meet the bound (and have every closed-loop
    pole in ``region``), as (source, K, norms).

    * ``h2``: the unconstrained H2 optimum of the H2 channel. If it meets ``gs`` it *is* the
      mixed optimum (no controller has a lower H2 norm), reported by the second return value.
    * ``central``: H-infinity central (minimum-entropy) controllers of the H-infinity channel
      at levels g' >= gs; the largest level whose closed loop still meets gs is bisected (the
      central controller tends to the H2 optimum as g' grows, a classical H2/H-infinity
      trade-off, Mustafa & Glover 1990). Every norm is recomputed from the closed loop.
    """
    from .h2 import h2syn
    from .hinf import hinfsyn

    out = []

    def add(source, K):
        nr = channel_norms(p, K, mixed=True)
        if (nr["closed_loop_stable"] and nr["hinf_norm"] <= gs * (1 + 1e-6)
                and not loop_violations(p, K, region)):
            out.append((source, K, nr))
            return nr
        return nr if nr["closed_loop_stable"] else None

    if has_h2:
        try:
            res = h2syn(p.subplant(*p.channel("h2")), allow_unstable=True)
            K = tuple(np.asarray(m) for m in (res.controller.A, res.controller.B,
                                              res.controller.C, res.controller.D))
            nr = add("h2", K)
            if out:
                return out, True
            if nr is not None:  # a lower bound of the mixed optimum (gamma/region inactive)
                out.append(("h2_lower_bound", None, nr))
        except (SynthesisError, ValueError, np.linalg.LinAlgError):
            pass
    sub = p.subplant(*p.channel("hinf"))

    def central(level):
        try:
            r = hinfsyn(sub, gamma=level, allow_unstable=True)
        except (SynthesisError, ValueError, np.linalg.LinAlgError):
            return None
        K = tuple(np.asarray(m) for m in (r.controller.A, r.controller.B, r.controller.C,
                                          r.controller.D))
        return add(f"central(g'={level:.6g})", K)

    nr = central(gs * (1 - 1e-4))
    if nr is None or not has_h2:
        return out, False
    lo, hi = np.log(gs), np.log(gs * 1e3)
    nr = central(np.exp(hi))
    if nr is not None and nr["hinf_norm"] <= gs * (1 + 1e-6):
        return out, False
    for _ in range(14):  # bisect the largest admissible level (log space)
        mid = 0.5 * (lo + hi)
        nr = central(np.exp(mid))
        if nr is not None and nr["hinf_norm"] <= gs * (1 + 1e-6):
            lo = mid
        else:
            hi = mid
        if hi - lo < 2e-3:
            break
    return out, False


__all__ = ["scales", "feasible_gamma", "riccati_candidates"]
