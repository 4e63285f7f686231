"""H-infinity: our ``hinf`` against python-control ``hinfsyn`` (slycot SB10AD).

Plants: the MIM and ARIS design plants and seeded random plants of 6, 12, 24 and 48 states.
``hinfsyn`` runs in a subprocess with a timeout (on the design plants it takes more than ten
minutes: its bisection starts at 1e100); ours is timed in-process (median of warm runs). The
closed-loop ||Tzw||_inf of BOTH controllers is recomputed from the closed loop: on badly scaled
plants hinfsyn reports a gamma its own controller does not achieve.
"""

from __future__ import annotations

import tempfile
import warnings
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from aris_ctl.synthesis import synthesize

from .common import (
    achieved,
    design_plants,
    median_time,
    print_table,
    random_plant,
    worker,
    write_result,
)

TIMEOUT_DESIGN = 40.0   # s, hinfsyn on the MIM/ARIS design plants (known to need > 10 min)
TIMEOUT_RANDOM = 40.0   # s, hinfsyn on the random plants
PARALLEL = 2            # hinfsyn subprocesses at a time (ours is timed first, alone)
RANDOM_ORDERS = (6, 12, 24, 48)


def plants() -> list[tuple[str, object, float]]:
    out = [(name, p, TIMEOUT_DESIGN) for name, p in design_plants().items()]
    out += [(f"random n={n}", random_plant(n, seed=n), TIMEOUT_RANDOM) for n in RANDOM_ORDERS]
    return out


def _rel(a, b):
    if a is None or b is None or not (np.isfinite(a) and np.isfinite(b)):
        return None
    return abs(a - b) / max(abs(a), abs(b))


def run() -> list[dict]:
    warnings.simplefilter("ignore")
    rows = []
    cases = plants()
    ours = []
    for _name, p, _ in cases:           # ours first, alone on the machine
        t_ours, res = median_time(lambda p=p: synthesize(p, method="hinf"), repeat=5)
        K = res.controller
        ours.append((t_ours, res, achieved(p, (K.A, K.B, K.C, K.D))))
    with tempfile.TemporaryDirectory() as tmp, ThreadPoolExecutor(PARALLEL) as pool:
        refs = list(pool.map(lambda a: worker("ct_hinfsyn", a[1][1], a[1][2], tmp, f"p{a[0]}"),
                             enumerate(cases)))
    for (name, p, timeout), (t_ours, res, mine), ref in zip(cases, ours, refs, strict=True):
        theirs = achieved(p, ref["K"])
        t_ref = ref["seconds"]
        row = {"plant": name, "states": p.n, "gamma_ours": res.gamma,
               "achieved_ours": mine["hinf_norm"],
               "gamma_hinfsyn": ref["gamma"], "achieved_hinfsyn": theirs["hinf_norm"],
               "stable_hinfsyn": theirs["closed_loop_stable"],
               "rel_diff_gamma": _rel(res.gamma, ref["gamma"]),
               "rel_diff_achieved": _rel(mine["hinf_norm"], theirs["hinf_norm"]),
               "ours_s": t_ours, "hinfsyn_s": t_ref, "hinfsyn_status": ref["status"],
               "gamma_tests": res.info.get("gamma_tests")}
        if ref["status"] == "timeout":
            row["hinfsyn_s"] = f"> {timeout:.0f} (timeout)"
            row["speedup"] = f"> {timeout / t_ours:.0f}"
        elif t_ref is not None:
            row["speedup"] = t_ref / t_ours
        rows.append(row)
    print_table("hinf vs python-control hinfsyn (ours: median of 5; hinfsyn: one run in a "
                "subprocess, 2 at a time)", rows,
                ["plant", "states", "gamma_ours", "achieved_ours", "gamma_hinfsyn",
                 "achieved_hinfsyn", "rel_diff_achieved", "stable_hinfsyn", "ours_s",
                 "hinfsyn_s", "speedup"])
    write_result("hinf", rows, {"timeouts_s": {"design": TIMEOUT_DESIGN,
                                               "random": TIMEOUT_RANDOM},
                                "target": ">= 100x at equal gamma (1e-4 relative)"})
    return rows


if __name__ == "__main__":
    run()
