"""Frequency response of the ARIS closed loop on 2,000 frequencies: ours vs python-control,
beside the per-frequency LU floor."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from aris_ctl import build_model, load_config
from aris_ctl.analysis.closed_loop import close_loop
from aris_ctl.core.fastfreq import freqresp
from aris_ctl.design.generalized import design_from_config
from aris_ctl.synthesis import synthesize

from .common import median_time, print_table, write_result

ROOT = Path(__file__).resolve().parents[1]


def _lu_floor(a, b, w) -> float:
    """The physical limit: one LU of (jw I - A) and its solve with B per frequency, nothing
    else (no C X + D, no input checks), as one stacked LAPACK call; median seconds."""
    a, b = np.asarray(a, complex), np.asarray(b, complex)
    eye = np.eye(a.shape[0])
    stack = 1j * w[:, None, None] * eye - a
    t, _ = median_time(lambda: np.linalg.solve(stack, b))
    return t


def run() -> list[dict]:
    config = load_config(ROOT / "configs" / "aris.yaml")
    model = build_model(config)
    result = synthesize(design_from_config(config, model), method="h2")
    loop = close_loop(model, result.controller)
    w = 2 * np.pi * np.logspace(-3, 3, 2000)
    t_ours, ours = median_time(lambda: freqresp(loop.A, loop.B, loop.C, loop.D, 1j * w))
    t_ct, ref = median_time(lambda: loop.frequency_response(w).frdata, repeat=3)
    t_floor = _lu_floor(loop.A, loop.B, w)
    err = float(np.max(np.abs(np.moveaxis(ours, 0, -1) - ref)) / np.max(np.abs(ref)))
    rows = [{"system": f"ARIS closed loop ({loop.nstates} states, {loop.noutputs}x"
                       f"{loop.ninputs})", "frequencies": len(w), "ours_s": t_ours,
             "python_control_s": t_ct, "speedup": t_ct / t_ours, "max_rel_diff": err,
             "lu_floor_s": t_floor, "ours_over_floor": t_ours / t_floor}]
    print_table("frequency response, 2000 points (median)", rows,
                ["system", "lu_floor_s", "ours_s", "ours_over_floor", "python_control_s",
                 "speedup", "max_rel_diff"])
    write_result("freqresp", rows)
    return rows


if __name__ == "__main__":
    run()
