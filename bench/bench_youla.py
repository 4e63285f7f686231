"""Mixed H2/H-infinity: the Youla solver against the SGC LMI path, one BLAS thread.

* Scherer, Gahinet & Chilali (1997) Example 7 at gamma in {5.5, 6, 7, 8, 9.5}: Youla, the SGC
  LMI candidate alone, and the pre-Youla ``mixed`` (the LMI path's best verified candidate).
* Random plants (aris_ctl.testing.catalog.random_plant) of 24 and 48 states at gamma = 1.2 x the
  H-infinity optimum.
* MIM/ARIS (the plants ``synthesize mixed CONFIG`` designs on): the shipped ``mixed`` design
  (auto), and Youla and auto at an active bound (0.9 x the H2 design's H-infinity norm).
* COMPleib (vendored subset) at gamma = 1.2 x the H-infinity optimum of the H-infinity channel
  (Riccati bisection; where it does not exist, 1.2 x the LMI level of the channel, as in
  tests/test_synthesis_mixed.py): lmi, youla and auto, each in a subprocess with a timeout.

Every norm is recomputed here from the closed loop; "equal gamma" means both solvers were run
at the same bound; "peer failed" marks a row where only one of them returned a controller.
"""

from __future__ import annotations

import os
import tempfile
import time
import warnings
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from aris_ctl.testing.catalog import random_plant  # noqa: E402

from .common import achieved, design_plants, print_table, worker, write_result  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
COMPLEIB = ROOT / "tests" / "data" / "compleib"
GAMMAS = (5.5, 6.0, 7.0, 8.0, 9.5)
TIMEOUT = 60.0   # random n = 24/48 and the design plants at an active gamma (target 30 / 10 s)
TIMEOUT_COMPLEIB = 20.0


def _run(plant, tmp, tag, timeout, **opts):
    r = worker("mixed", plant, timeout, tmp, tag, options=opts)
    n = achieved(plant, r["K"], mixed=True)
    status = r["status"] if r["status"] != "timeout" else f"timeout (> {timeout:.0f} s)"
    return {"status": status, "h2": n["h2_norm"], "hinf": n["hinf_norm"],
            "s": r["seconds"]}


def scherer() -> list[dict]:
    from aris_ctl.synthesis.mixed import lmi_mixedsyn
    from aris_ctl.synthesis.youla import youlasyn
    from aris_ctl.testing.catalog import scherer_ex7

    p, rows = scherer_ex7(), []
    for g in GAMMAS:
        t0 = time.perf_counter()
        y = youlasyn(p, gamma=g)
        ty = time.perf_counter() - t0
        old = lmi_mixedsyn(p, gamma=g)
        sgc = lmi_mixedsyn(p, gamma=g, lmi="always").info["candidate_h2"].get("lmi")
        rows.append({"gamma": g, "youla_h2": y.h2_norm, "youla_hinf": y.hinf_norm,
                     "order": y.info["basis_order"], "K_order": y.controller_order,
                     "youla_s": ty, "sgc_lmi_h2": sgc, "old_mixed_h2": old.h2_norm,
                     "old_hinf": old.hinf_norm})
    return rows


def _gamma_level(p) -> float | None:
    from aris_ctl.core.errors import SynthesisError
    from aris_ctl.synthesis.hinf import hinf_gamma
    from aris_ctl.synthesis.mixed import lmi_mixedsyn

    try:
        return hinf_gamma(p.subplant(*p.channel("hinf")))
    except SynthesisError:
        pass
    try:
        return lmi_mixedsyn(p.with_blocks(meta={"no_h2_channel": True})).hinf_norm
    except SynthesisError:
        return None


def compleib(tmp) -> list[dict]:
    from aris_ctl.design.plant import PartitionedPlant

    rows = []
    for path in sorted(COMPLEIB.glob("*.json")):
        p = PartitionedPlant.from_compleib_json(path)
        level = _gamma_level(p)
        row = {"problem": path.stem, "nx": p.n}
        g = None if level is None or not np.isfinite(level) else 1.2 * level
        row["gamma"] = g
        for solver in ("lmi", "youla", "auto"):
            opts = {"solver": solver} | ({"gamma": g} if g is not None else {})
            r = _run(p, tmp, f"c{path.stem}", TIMEOUT_COMPLEIB, **opts)
            row[f"{solver}_h2"] = r["h2"] if r["status"] == "ok" else None
            row[f"{solver}_s"] = r["s"]
            row[f"{solver}_status"] = r["status"][:60]
        both = row["lmi_h2"] is not None and row["youla_h2"] is not None
        one = (row["lmi_h2"] is None) != (row["youla_h2"] is None)
        row["label"] = "equal gamma" if both else ("peer failed" if one else "both failed")
        rows.append(row)
    return rows


def large(tmp) -> list[dict]:
    from aris_ctl.synthesis import synthesize

    rows = []
    for n in (24, 48):
        p = random_plant(n, seed=n)
        g = 1.2 * synthesize(p, method="hinf").gamma
        for solver in ("youla", "lmi"):
            rows.append({"plant": f"random n={n}", "solver": solver, "gamma": g,
                         **_run(p, tmp, f"r{n}", TIMEOUT, solver=solver, gamma=g)})
    for name, p in design_plants().items():
        rows.append({"plant": f"{name} default", "solver": "auto", "gamma": None,
                     **_run(p, tmp, f"d{name}", TIMEOUT)})
        K = synthesize(p.subplant(*p.channel("h2")), method="h2")
        g = 0.9 * achieved(p, tuple(np.asarray(m) for m in (K.controller.A, K.controller.B,
                                                           K.controller.C, K.controller.D)),
                           mixed=True)["hinf_norm"]
        for solver in ("youla", "auto"):   # the automatic order search, no time budget
            rows.append({"plant": f"{name} active", "solver": solver, "gamma": g,
                         **_run(p, tmp, f"d{name}", TIMEOUT, solver=solver, gamma=g)})
    return rows


def tradeoff_rows(points: int = 10, order: int | None = None,
                  budget: float | None = None) -> list[dict]:
    """The ARIS and MIM trade-off curves (``aris-ctl tradeoff CONFIG``), in process. The
    norms are the curve's own (each point's closed loop: H2 by Lyapunov, H-infinity by
    AB13DD); they are not recomputed here, the controllers are not returned."""
    from aris_ctl.synthesis.tradeoff import tradeoff_curve

    rows = []
    for name, p in design_plants().items():
        t0 = time.perf_counter()
        pts, info = tradeoff_curve(p, points=points, lmi=False,
                                   youla_options={"order": order, "time_budget": budget})
        for r in pts:
            rows.append({"plant": name, "gamma": r["gamma"], "youla_h2": r["youla_h2"],
                         "youla_hinf": r["youla_hinf"], "s": r["youla_seconds"],
                         "h2_optimum": info["h2_optimum"], "hinf_optimum": info["hinf_optimum"],
                         "monotone": info["monotone"], "curve_s": time.perf_counter() - t0})
    return rows


def run(compleib_set: bool = True, curves: bool = False) -> dict:
    """All rows; ``make bench`` (bench.run_all) runs it without the COMPleib set (that is
    bench_compleib's) to stay within its time budget."""
    warnings.simplefilter("ignore")
    out = {"scherer": scherer()}
    print_table("Scherer Ex. 7 (one BLAS thread)", out["scherer"], list(out["scherer"][0]))
    with tempfile.TemporaryDirectory() as tmp:
        out["large"] = large(tmp)
        print_table("large plants", out["large"], ["plant", "solver", "gamma", "status", "h2",
                                                   "hinf", "s"])
        if curves:
            out["tradeoff"] = tradeoff_rows()
            print_table("ARIS/MIM trade-off", out["tradeoff"], ["plant", "gamma", "youla_h2",
                                                                "youla_hinf", "s"])
        if not compleib_set:
            write_result("youla_quick", out["large"], {"scherer": out["scherer"],
                                                       "tradeoff": out.get("tradeoff")})
            return out
        out["compleib"] = compleib(tmp)
    cols = ["problem", "nx", "gamma", "lmi_h2", "youla_h2", "auto_h2", "label", "lmi_s",
            "youla_s", "auto_s", "youla_status"]
    print_table("COMPleib at gamma = 1.2 x Hinf optimum", out["compleib"], cols)
    solved = {s: sum(r[f"{s}_h2"] is not None for r in out["compleib"])
              for s in ("lmi", "youla", "auto")}
    print("solved:", solved)
    write_result("youla", out["compleib"], {"scherer": out["scherer"], "large": out["large"],
                                            "solved": solved})
    return out


ORDER_SWEEP = (6, 12, 16, 20, 24, 32, 40, 48)
ORDER_REPEAT = 3


def mixed_by_order() -> dict:
    """Issue 16's mixed target: ``mixed`` (auto) on random plants of 6...48 states at gamma =
    1.2 x the H-infinity optimum, each solve in its own worker (median of ORDER_REPEAT of the
    in-worker solve time), norms recomputed from the returned controller
    (``python -m bench.bench_youla orders``: ``bench/results/youla_orders.json``)."""
    import statistics

    from aris_ctl.synthesis import synthesize

    warnings.simplefilter("ignore")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in ORDER_SWEEP:
            p = random_plant(n, seed=n)
            g = 1.2 * synthesize(p, method="hinf").gamma
            runs = [_run(p, tmp, f"o{n}", TIMEOUT, gamma=g) for _ in range(ORDER_REPEAT)]
            ok = [r for r in runs if r["status"] == "ok"]
            times = [r["s"] for r in ok]
            rows.append({"n": n, "gamma": g, "status": runs[-1]["status"],
                         "h2": ok[-1]["h2"] if ok else None,
                         "hinf_ok": bool(ok) and all(r["hinf"] <= g for r in ok),
                         "median_s": statistics.median(times) if times else None,
                         "max_s": max(times) if times else None})
    print_table("mixed (auto) on random plants at 1.2 x the H-infinity optimum", rows,
                ["n", "gamma", "status", "h2", "hinf_ok", "median_s", "max_s"])
    write_result("youla_orders", rows, {"target": "no point in 6...48 above 10 s, monotone"})
    return {"rows": rows}


def compleib_only() -> dict:
    """The COMPleib set alone (``python -m bench.bench_youla compleib``):
    ``bench/results/youla_compleib.json``."""
    warnings.simplefilter("ignore")
    with tempfile.TemporaryDirectory() as tmp:
        rows = compleib(tmp)
    solved = {s: sum(r[f"{s}_h2"] is not None for r in rows) for s in ("lmi", "youla", "auto")}
    print_table("COMPleib at gamma = 1.2 x Hinf optimum", rows,
                ["problem", "nx", "gamma", "lmi_h2", "youla_h2", "auto_h2", "label", "auto_s"])
    print("solved:", solved)
    write_result("youla_compleib", rows, {"solved": solved})
    return {"rows": rows, "solved": solved}


if __name__ == "__main__":
    import sys

    {"compleib": compleib_only, "orders": mixed_by_order}.get(
        (sys.argv[1:] or [""])[0], run)()
