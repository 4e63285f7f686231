"""Mixed H2/H-infinity (LMIs, cvxpy): solve time and achieved norms against plant order,
Clarabel against SCS, and the H2 cost along a sweep of gamma (trade-off curve PNG).

Every mixed solve runs in a subprocess with a timeout (bench._worker), so the benchmark stays
bounded whatever the LMI solver does; both norms are recomputed here from the closed loop
(H2 norm of the H2 channel, H-infinity norm of the H-infinity channel). On the MIM and ARIS
design plants the run is the default design (channels and gamma from the config's design
section, stored in the plant's meta).
"""

from __future__ import annotations

import tempfile
import warnings

import numpy as np

from aris_ctl.synthesis import synthesize
from aris_ctl.testing.catalog import random_plant

from .common import (
    RESULTS,
    achieved,
    design_plants,
    print_table,
    worker,
    write_result,
)

TIMEOUT_DESIGN = 60.0     # s per solve on the MIM/ARIS design plants (target < 10 s)
TIMEOUT_RANDOM = 25.0     # s per solve on the random plants
RANDOM_ORDERS = (6, 12, 24)
SOLVERS = ("CLARABEL", "SCS")
SWEEP_FACTORS = (1.02, 1.05, 1.1, 1.2, 1.35, 1.5, 2.0, 3.0, 5.0, 10.0)
SWEEP_ORDER = 6


def _solve(p, tmp, tag, solver, timeout, gamma=None):
    opts = {"solver": "lmi", "cvx_solver": solver}
    if gamma is not None:
        opts["gamma"] = gamma
    r = worker("mixed", p, timeout, tmp, tag, options=opts)
    norms = achieved(p, r["K"], mixed=True)
    status = r["status"] if r["status"] != "timeout" else f"timeout (> {timeout:.0f} s)"
    return {"status": status, "gamma": r["gamma"], "h2_norm": norms["h2_norm"],
            "hinf_norm": norms["hinf_norm"], "stable": norms["closed_loop_stable"],
            "solve_s": r["seconds"], "wall_s": r["wall"]}


def run() -> list[dict]:
    warnings.simplefilter("ignore")
    rows = []
    cases = [(n, p, TIMEOUT_DESIGN) for n, p in design_plants().items()]
    cases += [(f"random n={n}", random_plant(n, seed=n), TIMEOUT_RANDOM)
              for n in RANDOM_ORDERS]
    with tempfile.TemporaryDirectory() as tmp:
        for i, (name, p, timeout) in enumerate(cases):
            for solver in SOLVERS:
                r = _solve(p, tmp, f"m{i}", solver, timeout)
                rows.append({"plant": name, "states": p.n, "solver": solver, **r})
        print_table("mixed H2/Hinf by LMIs (one run each, subprocess; solve_s inside, wall_s "
                    "incl. interpreter start)", rows,
                    ["plant", "states", "solver", "status", "gamma", "h2_norm", "hinf_norm",
                     "solve_s", "wall_s"])
        # trade-off: H2 cost against gamma from the hinf optimum upward
        p = random_plant(SWEEP_ORDER, seed=SWEEP_ORDER)
        g_opt = synthesize(p, method="hinf").gamma
        h2_opt = synthesize(p, method="h2").h2_norm
        sweep = []
        for f in SWEEP_FACTORS:
            r = _solve(p, tmp, "sweep", "CLARABEL", TIMEOUT_RANDOM, gamma=f * g_opt)
            sweep.append({"gamma_factor": f, "gamma": f * g_opt, **r})
        print_table(f"mixed trade-off on random n={SWEEP_ORDER} (hinf optimum {g_opt:.5g}, "
                    f"h2 optimum {h2_opt:.5g})", sweep,
                    ["gamma_factor", "gamma", "status", "h2_norm", "hinf_norm", "solve_s"])
    _plot(sweep, g_opt, h2_opt)
    write_result("mixed", rows, {"tradeoff": {"plant": f"random n={SWEEP_ORDER}",
                                              "gamma_hinf_opt": g_opt, "h2_opt": h2_opt,
                                              "rows": sweep},
                                 "target": "default ARIS mixed design < 10 s"})
    return rows


def _plot(sweep, g_opt, h2_opt):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = [r for r in sweep if r["h2_norm"] is not None and r["hinf_norm"] is not None]
    fig, ax = plt.subplots(figsize=(6, 4))
    if ok:
        ax.plot([r["gamma"] for r in ok], [r["h2_norm"] for r in ok], "o-",
                label="mixed: achieved H2 norm")
        ax.plot([r["hinf_norm"] for r in ok], [r["h2_norm"] for r in ok], "x",
                color="gray", label="(achieved Hinf norm, same H2)")
    ax.axhline(h2_opt, color="k", ls="--", label=f"h2 optimum {h2_opt:.4g}")
    ax.axvline(g_opt, color="r", ls=":", label=f"hinf optimum {g_opt:.4g}")
    ax.set_xscale("log")
    ax.set_xlabel("H-infinity bound gamma")
    ax.set_ylabel("closed-loop H2 norm (H2 channel)")
    ax.set_title(f"mixed H2/Hinf trade-off, random plant n={SWEEP_ORDER}")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    RESULTS.mkdir(parents=True, exist_ok=True)
    fig.savefig(RESULTS / "mixed_tradeoff.png", dpi=110)
    plt.close(fig)
    return np.nan


if __name__ == "__main__":
    run()
