"""mu synthesis: our D-K iteration against dkpy on the same small problem (issue 11).

Problem: the distillation column with diagonal input uncertainty and a 2 x 2 performance block
(Skogestad & Postlethwaite sec. 8.12.4; :func:`aris_ctl.testing.catalog.distillation_rp`, the
plant of dkpy's own doctest). Both get the same plant, the same 61-point grid 1e-3..1e3 rad/s,
4th-order D fits and up to 4 K steps (dkpy: ``DkIterFixedOrder`` with ``HinfSynSlicot``,
``SsvLmiBisection`` and ``DScaleFitSlicot``, 3 D-K iterations after its first K step). The
achieved mu of BOTH controllers is recomputed on one yardstick, independent of either
iteration: :func:`aris_ctl.synthesis.mu.verify_mu` (D-G bound of the analysis, every grid
point) on the closed loop rebuilt from the controller. Run with one BLAS thread
(``OPENBLAS_NUM_THREADS=1``; ``make bench`` sets nothing, run_all inherits the shell's).

dkpy is optional (``pip install dkpy``; not a dependency of aris-ctl): without it the row says
"peer skipped: dkpy not installed".
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from aris_ctl.synthesis.mu import MuStructure, dksyn, verify_mu
from aris_ctl.testing.catalog import distillation_rp

from .common import print_table, write_result

OMEGA = np.logspace(-3, 3, 61)         # rad/s (dkpy's doctest grid)
ST = MuStructure([(1, "complex"), (1, "complex")], 2, 2)


def ours(p):
    t0 = time.perf_counter()
    dk = dksyn(p, ST, iterations=4, order=4, f_hz=OMEGA / (2 * np.pi))
    return time.perf_counter() - t0, dk.controller, {
        "iterations": len(dk.steps), "mu_reported": float(dk.steps[dk.best].mu_peak),
        "order": int(dk.controller[0].shape[0])}


def peer(p):
    """dkpy on the same plant (StateSpace, y and u last); None, reason when it cannot run."""
    try:
        import dkpy
    except ImportError:
        return None, "peer skipped: dkpy not installed"
    import control

    P = control.ss(p.A, p.B, p.C, p.D)
    it = dkpy.DkIterFixedOrder(controller_synthesis=dkpy.HinfSynSlicot(),
                               structured_singular_value=dkpy.SsvLmiBisection(n_jobs=1),
                               d_scale_fit=dkpy.DScaleFitSlicot(), n_iterations=3, fit_order=4)
    blocks = [dkpy.ComplexFullBlock(1, 1), dkpy.ComplexFullBlock(1, 1),
              dkpy.ComplexFullBlock(2, 2)]
    t0 = time.perf_counter()
    try:
        K, _, mu, _, _ = it.synthesize(P, len(p.y), len(p.u), OMEGA, blocks)
    except Exception as exc:  # noqa: BLE001 - the peer's failure is the result
        return None, f"peer failed: {type(exc).__name__}: {str(exc)[:100]}"
    if K is None:
        return None, "peer failed: no controller"
    Kt = tuple(np.atleast_2d(np.asarray(m, float)) for m in (K.A, K.B, K.C, K.D))
    return (time.perf_counter() - t0, Kt, {"mu_reported": float(mu),
                                           "order": int(K.nstates)}), "ok"


def run() -> list[dict]:
    warnings.simplefilter("ignore")
    p = distillation_rp()
    f = OMEGA / (2 * np.pi)
    rows = []
    t, K, info = ours(p)
    mu = float(verify_mu(p, ST, K, f, budget=len(f))[0].max())
    rows.append({"tool": "aris-ctl dksyn", "seconds": t, "mu_verified": mu, "status": "ok",
                 **info})
    res, status = peer(p)
    if res is None:
        rows.append({"tool": "dkpy", "status": status})
    else:
        t, K, info = res
        mu = float(verify_mu(p, ST, K, f, budget=len(f))[0].max())
        rows.append({"tool": "dkpy", "seconds": t, "mu_verified": mu, "status": status,
                     **info})
    write_result("mu", rows, {"problem": "Skogestad & Postlethwaite distillation, RP"})
    print_table("mu synthesis (distillation RP, 61 points)", rows,
                ["tool", "seconds", "mu_verified", "mu_reported", "iterations", "order",
                 "status"])
    return rows


if __name__ == "__main__":
    run()
