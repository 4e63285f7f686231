"""The closed-loop pole region of the mixed design (MATLAB h2hinfsyn's REGION).

Damping at least ``min_damping`` and natural frequency at most ``max_natural_frequency``
(rad/s), from ``plant.meta["pole_region"]`` (config keys ``design.mixed.min_damping`` and
``design.mixed.max_natural_frequency``). The LMI path imposes it by the Chilali-Gahinet LMIs
(:func:`aris_ctl.synthesis.mixed_lmi.region_lmis`); every path checks it on the loop it returns.
"""

from __future__ import annotations

import numpy as np

from ..core.errors import SynthesisError
from ..design.plant import PartitionedPlant
from .result import close_loop_abcd


def active(region: dict | None) -> bool:
    """Whether ``region`` constrains anything."""
    return any(v is not None for v in (region or {}).values())


def region_violations(poles: np.ndarray, region: dict | None) -> list[str]:
    """Poles outside {damping >= min_damping, |s| <= max_natural_frequency}, in words."""
    region = region or {}
    zmin, wmax = region.get("min_damping"), region.get("max_natural_frequency")
    bad = []
    for lam in poles:
        wn = abs(lam)
        zeta = -lam.real / wn if wn > 0 else 1.0
        if zmin is not None and zeta < zmin - 1e-12:
            bad.append(f"s = {lam.real:.4g}{lam.imag:+.4g}j (damping {zeta:.3g} < {zmin:.3g})")
        elif wmax is not None and wn > wmax * (1 + 1e-12):
            bad.append(f"s = {lam.real:.4g}{lam.imag:+.4g}j (|s| = {wn:.4g} rad/s > "
                       f"{wmax:.4g})")
    return bad


def check_region(poles: np.ndarray, region: dict | None, what: str) -> None:
    """Raise SynthesisError (exit 3) naming the first pole outside the region."""
    bad = region_violations(poles, region)
    if bad:
        raise SynthesisError(f"{what}: closed-loop pole outside the pole region: {bad[0]}"
                             + (f" (+{len(bad) - 1} more)" if len(bad) > 1 else ""))


def loop_violations(plant: PartitionedPlant, K, region: dict | None) -> list[str]:
    """The closed-loop poles of ``plant`` with ``K`` that lie outside ``region``."""
    if not active(region):
        return []
    return region_violations(np.linalg.eigvals(close_loop_abcd(plant, K)[0]), region)


def in_region(plant: PartitionedPlant, res):
    """``res`` (a SynthesisResult) with the region of ``plant.meta`` checked on its closed
    loop and recorded in its ``info``.

    Raises
    ------
    SynthesisError
        A closed-loop pole lies outside the region (exit 3, naming it).
    """
    region = plant.meta.get("pole_region") or {}
    if active(region):
        poles = np.linalg.eigvals(close_loop_abcd(plant, res.controller)[0])
        check_region(poles, region, f"mixed ({res.info.get('solver', 'lmi')})")
        res.info["pole_region"] = region
    return res


__all__ = ["active", "region_violations", "check_region", "loop_violations", "in_region"]
