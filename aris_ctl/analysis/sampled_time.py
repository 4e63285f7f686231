"""Closed-loop scenario runs of the sampled-data loop (a discrete controller).

The plant state x, the exosystem xi(t) = c e^{st} of the scenario (the disturbance is
Re(xi) b) and the held command u are discretized exactly over one sample,
[x; u; xi](T) = expm([[A, B_u, B_w b], [0, 0, 0], [0, 0, s]] T) [x; u; xi](0), and closed with
the delayed controller. The loop state z_k (plant, controller, delay line) then obeys
z_{k+1} = F z_k + G xi_k with xi_k = c e^{skT}, so exactly z_k = Z xi_k + F^k (z_0 - Z xi_0)
with Z = (e^{sT} I - F)^-1 G (``start: steady`` keeps Z xi_k only). Outputs are evaluated at the
sampling instant at or just before each time of the scenario's grid; currents are held
between samples, so their peaks are exact; relative displacement between two samples is not
evaluated (the plant passes it through a double integrator, its change over T = 1/f_s is tiny
for the scenarios' frequencies). The real response is the real part of the complex one.

References
----------
.. [1] Franklin, Powell, Workman, *Digital Control of Dynamic Systems*, 3rd ed., sec. 4.3.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la

from ..core.signals import from_ct_list
from .timedomain import ClosedLoopRun, _resolve, _result, with_point_peaks


def _loop_matrices(loop, bw: np.ndarray, s: complex):
    """(F, G, output map) of the loop driven by xi; output map gives [y_all; u] from z, xi."""
    p, k = loop.plant, loop.delayed
    pin, pout = list(p.input_labels), list(p.output_labels)
    cu = [pin.index(n) for n in k.output_labels]
    ry = [pout.index(n) for n in k.input_labels]
    a, b, c, d = (np.asarray(m, float) for m in (p.A, p.B, p.C, p.D))
    n, nu, T = a.shape[0], len(cu), loop.dt
    big = np.zeros((n + nu + 1, n + nu + 1), complex)
    big[:n, :n], big[:n, n:n + nu], big[:n, -1], big[-1, -1] = a, b[:, cu], b @ bw, s
    e = la.expm(big * T)
    phi, gu, gw = e[:n, :n], e[:n, n:n + nu], e[:n, -1]
    ak, bk, ck, dk = (np.atleast_2d(np.asarray(m, float)) for m in (k.A, k.B, k.C, k.D))
    nk = ak.shape[0] if k.nstates else 0
    ak, bk, ck = ak.reshape(nk, nk), bk.reshape(nk, len(ry)), ck.reshape(nu, nk)
    dk = dk.reshape(nu, len(ry))
    cy, dyu, dyw = c[ry], d[ry][:, cu], d[ry] @ bw
    m = np.linalg.inv(np.eye(nu) - dk @ dyu)
    # u_k = Ux z_x + Uk z_k + Uw xi_k ; y_k = cy x + dyu u + dyw xi
    ux, uk, uw = m @ dk @ cy, m @ ck, m @ dk @ dyw
    yx, yk, yw = cy + dyu @ ux, dyu @ uk, dyw + dyu @ uw
    f = np.block([[phi + gu @ ux, gu @ uk], [bk @ yx, ak + bk @ yk]])
    g = np.concatenate([gw + gu @ uw, bk @ yw])
    out_c = np.vstack([np.hstack([c + d[:, cu] @ ux, d[:, cu] @ uk]), np.hstack([ux, uk])])
    out_w = np.concatenate([d @ bw + d[:, cu] @ uw, uw])
    return f, g, out_c, out_w


def sampled_run(loop, plant, scenario, current_limit=None) -> ClosedLoopRun:
    """One scenario on the sampled-data loop (module docstring)."""
    scenario, bw, coef, s = _resolve(loop, plant, scenario)
    ins = list(loop.plant.input_labels)
    b_full = np.zeros(len(ins))
    for lab, v in zip(loop.input_labels, bw, strict=True):
        b_full[ins.index(lab)] = v
    f, g, out_c, out_w = _loop_matrices(loop, b_full, s)
    T = loop.dt
    ks = np.floor(scenario.time() / T + 1e-9).astype(int)
    lam = np.exp(s * T)
    xi = coef * np.exp(s * T * ks)
    try:
        zp = np.linalg.solve(lam * np.eye(f.shape[0]) - f, g)  # particular: z_k = zp xi_k
    except np.linalg.LinAlgError:   # e^{sT} is an eigenvalue of F: no steady state
        ys = _from_rest(f, g, coef, lam, ks) @ out_c.T + np.outer(xi, out_w)
        zp = None
    else:
        ys = np.outer(xi, out_c @ zp + out_w)
    if scenario.start != "steady" and zp is not None:
        h = -zp * coef  # homogeneous part, z_0 = 0
        hom = np.empty((len(ks), f.shape[0]), complex)
        cache, last = {}, 0
        for i, kk in enumerate(ks):
            step = kk - last
            if step not in cache:
                cache[step] = np.linalg.matrix_power(f, step)
            h = cache[step] @ h
            hom[i], last = h, kk
        ys += hom @ out_c.T
    y = np.real(ys)
    names = from_ct_list(loop.plant.output_labels) + from_ct_list(loop.delayed.output_labels)
    iu = list(range(len(loop.plant.output_labels), len(names)))
    cur = y[:, iu]
    over = None
    if current_limit is not None and cur.size:
        over = float(np.mean(np.any(np.abs(cur) > current_limit, axis=1)))
    return _result(scenario, ks * T, names, y, cur, [names[i] for i in iu], over)


def _from_rest(f, g, coef, lam, ks) -> np.ndarray:
    """Loop states z_k at the samples ``ks`` of z_{k+1} = F z_k + G xi_k, xi_k = coef lam^k,
    from z_0 = 0, by recursion: the exact response when (lam I - F) is singular (a decaying
    scenario whose e^{sT} underflows to 0 at a very slow rate, where F is singular too, or a
    forcing at a pole of the loop), with no steady state to start from."""
    want, out = set(int(k) for k in ks), {}
    z, x = np.zeros(f.shape[0], complex), complex(coef)
    for k in range(int(max(ks, default=0)) + 1):
        if k in want:
            out[k] = z
        z, x = f @ z + g * x, x * lam
    return np.array([out[int(k)] for k in ks]).reshape(len(ks), f.shape[0])


def sampled_scenario_runs(config, loop, names=None, current_limit=None) -> list[ClosedLoopRun]:
    """Runs of the config's scenarios (``names``: a subset) on the sampled-data loop."""
    from ..analysis.scenario_response import ScenarioPlant
    from ..config.sections.scenarios import scenarios_of
    from ..models import second_order

    scen = scenarios_of(config)
    wanted = list(scen) if names is None else list(names)
    so = second_order(config)
    plant = ScenarioPlant(loop, so.flotor_mass, so.flotor_inertia, so.mass, so.stiffness)
    return with_point_peaks([sampled_run(loop, plant, scen[n], current_limit)
                             for n in wanted], config)
