"""H2: our ``h2`` against python-control ``h2syn`` (slycot SB10HD): closed-loop H2 norms
(recomputed from the closed loop for both controllers) and times on the same plants as the
H-infinity benchmark. Both are timed in-process (h2syn never hangs), median of warm runs."""

from __future__ import annotations

import warnings

import control

from aris_ctl.synthesis import synthesize

from .bench_hinf import plants
from .common import achieved, median_time, print_table, write_result


def run() -> list[dict]:
    warnings.simplefilter("ignore")
    rows = []
    for name, p, _ in plants():
        t_ours, res = median_time(lambda p=p: synthesize(p, method="h2"), repeat=5)
        K = res.controller
        ours = achieved(p, (K.A, K.B, K.C, K.D))
        sys_ = control.ss(p.A, p.B, p.C, p.D)
        row = {"plant": name, "states": p.n, "ours_s": t_ours, "h2_ours": ours["h2_norm"]}
        try:
            t_ref, Kr = median_time(lambda s=sys_, p=p: control.h2syn(s, len(p.y), len(p.u)),
                                    repeat=5)
            theirs = achieved(p, (Kr.A, Kr.B, Kr.C, Kr.D))
            row.update(h2_h2syn=theirs["h2_norm"], h2syn_s=t_ref, h2syn_status="ok",
                       speedup=t_ref / t_ours)
            if theirs["h2_norm"] and ours["h2_norm"]:
                row["rel_diff"] = abs(ours["h2_norm"] - theirs["h2_norm"]) / theirs["h2_norm"]
        except Exception as exc:  # noqa: BLE001
            row["h2syn_status"] = f"failed: {type(exc).__name__}: {exc}"[:120]
        rows.append(row)
    print_table("h2 vs python-control h2syn (median of 5, closed-loop H2 norms)", rows,
                ["plant", "states", "h2_ours", "h2_h2syn", "rel_diff", "ours_s", "h2syn_s",
                 "speedup"])
    write_result("h2", rows)
    return rows


if __name__ == "__main__":
    run()
