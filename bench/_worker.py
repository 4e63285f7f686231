"""Subprocess worker: one synthesis call on a plant .npz, bounded by the parent's timeout.

    python -m bench._worker METHOD PLANT.npz OUT.npz [OPTIONS_JSON]

METHOD is ``ct_hinfsyn`` / ``ct_h2syn`` (python-control, slycot SB10AD / SB10HD),
``ct_sb10ad`` (slycot SB10AD itself, bisection started at OPTIONS["gamma"], gtol 1e-4; median of
OPTIONS["repeat"] runs) or one of ours (``hinf``, ``h2``, ``mixed``). Prints one JSON line:
{"ok", "seconds", "gamma", "error"}.
The controller (u = K y, positive feedback, as python-control's lft) is written to OUT.npz;
the parent recomputes every norm from the closed loop.
"""

from __future__ import annotations

import json
import sys
import time
import warnings

import numpy as np


def main(argv: list[str]) -> int:
    method, plant_path, out = argv[:3]
    options = json.loads(argv[3]) if len(argv) > 3 else {}
    warnings.simplefilter("ignore")
    from aris_ctl.design.plant import PartitionedPlant

    plant = PartitionedPlant.load(plant_path)
    res = {"ok": False, "seconds": None, "gamma": None, "error": None}
    try:
        if method.startswith("ct_"):
            import control

            sys_ = control.ss(plant.A, plant.B, plant.C, plant.D)
            t0 = time.perf_counter()
            if method == "ct_sb10ad":
                res["seconds"], res["gamma"], mats = _sb10ad(plant, options)
            elif method == "ct_hinfsyn":
                K, _, gamma, _ = control.hinfsyn(sys_, len(plant.y), len(plant.u))
                res["gamma"] = float(gamma)
            else:
                K = control.h2syn(sys_, len(plant.y), len(plant.u))
            if method != "ct_sb10ad":
                res["seconds"] = time.perf_counter() - t0
                mats = (K.A, K.B, K.C, K.D)
        else:
            from aris_ctl.synthesis import synthesize

            t0 = time.perf_counter()
            r = synthesize(plant, method=method, **options)
            res["seconds"] = time.perf_counter() - t0
            res["gamma"] = None if r.gamma is None else float(r.gamma)
            K = r.controller
            mats = (K.A, K.B, K.C, K.D)
        np.savez(out, A=np.asarray(mats[0]), B=np.asarray(mats[1]), C=np.asarray(mats[2]),
                 D=np.asarray(mats[3]))
        res["ok"] = True
    except Exception as exc:  # noqa: BLE001 - every failure is a benchmark outcome
        res["error"] = f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"
    sys.stdout.write(json.dumps(res) + "\n")
    return 0


def _sb10ad(plant, options: dict) -> tuple[float, float, tuple]:
    """SB10AD (job 1: bisection down from the given gamma), median time of the repeats."""
    import statistics

    from slycot import sb10ad

    p = plant
    times, out = [], None
    for _ in range(int(options.get("repeat", 1))):
        t0 = time.perf_counter()
        out = sb10ad(p.n, len(p.w) + len(p.u), len(p.z) + len(p.y), len(p.u), len(p.y),
                     float(options["gamma"]), p.A, p.B, p.C, p.D, job=1, gtol=1e-4)
        times.append(time.perf_counter() - t0)
    gamma, Ak, Bk, Ck, Dk = out[:5]
    return statistics.median(times), float(gamma), (Ak, Bk, Ck, Dk)


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
