"""Guards of D,G-Q synthesis: the nominal loop properties a Q step must not give up.

A robust-performance program that sees only the robust-performance points moves Q freely
elsewhere: on ARIS, an unguarded iteration took mu from 0.99 to 0.78 at the requirement
frequencies while the nominal z transmissibility rose 6 dB above the limit at 1.7 Hz and a
rotational loop lost its gain margin. Every guard is a frequency-gridded bound
``sigma_max(T1(jw) + T2(jw) dQ(jw) T3(jw)) <= level(jw)`` on a closed loop of the design model
(the model with its implementation lag, whose u -> y block J was built on), so each is
exactly affine in Q (Zhou, Doyle & Glover 1996, thm. 12.16) and its cutting planes are
exact (:mod:`.youla_cuts`):

* ``input disk``: ``S_i - I/2`` with ``S_i = (I - K G)^-1`` (the simultaneous input disk
  margin is 1 / ||S_i - I/2||_inf, :mod:`aris_ctl.analysis.robust_margins`);
* ``output loop j``: ``[S_o]_jj - 1/2`` with ``S_o = (I - G K)^-1``, the sensitivity of loop
  j broken at the output with the others closed (its disk margin);
* ``isolation AXIS``: the transmissibility ``a_in -> a:POINT`` divided by the limit, on the
  requirement's band.

Each level is the start's own value at that frequency, floored at ``floor`` x its peak (the
sensitivities) or at ``ISOLATION_LEVEL`` (the transmissibility): the result is never worse
than the mixed design where it matters and may change where the start has room.

References
----------
.. [1] K. Zhou, J. C. Doyle, K. Glover, *Robust and Optimal Control*, Prentice Hall 1996,
   thm. 12.16 (closed loops affine in Q).
.. [2] P. Seiler, A. Packard, P. Gahinet, "An introduction to disk margins", IEEE Control
   Systems Magazine 40(5), 2020 (alpha = 1 / ||S - I/2||_inf).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.signals import to_ct_list
from .mu_loop import RpPoint, j_blocks, loop

ISOLATION_LEVEL = 10 ** (-0.5 / 20)   # 0.5 dB inside the isolation limit
SENSITIVITY_FLOOR = 0.9               # a sensitivity may rise to 0.9 x its peak anywhere


@dataclass
class Guard:
    """``sigma_max(T1 + T2 dQ T3) <= level`` on the grid ``w`` (rad/s)."""

    name: str
    w: np.ndarray
    T1: np.ndarray       # (K, m, n)
    T2: np.ndarray       # (K, m, nu)
    T3: np.ndarray       # (K, ny, n)
    level: np.ndarray    # (K,)


def _factors(P_of_w, data, w, Q0_of_w):
    """(M, T2, T3) of the loop at every grid frequency (exact: P22 is J's plant)."""
    out = [loop(RpPoint("", wk / (2 * np.pi), 0.0, P_of_w(k), j_blocks(data, wk)), data,
                Q0_of_w(k)) for k, wk in enumerate(w)]
    return tuple(np.stack([o[i] for o in out]) for i in range(3))


def _levels(T1: np.ndarray, floor: float) -> np.ndarray:
    s = np.linalg.norm(T1, 2, axis=(1, 2))
    return np.maximum(s, floor)


def sensitivity_guards(model, data, w, Q0_of_w) -> list[Guard]:
    """The input disk guard and one output-loop guard per measurement."""
    ys, us = to_ct_list(data.original.y), to_ct_list(data.original.u)
    G = np.moveaxis(np.asarray(model[ys, us](1j * w)).reshape(len(ys), len(us), len(w)), 2, 0)
    nu, ny = len(us), len(ys)
    Iu, Iy = np.eye(nu), np.eye(ny)
    Mi, T2i, T3i = _factors(lambda k: (Iu, Iu, G[k], G[k]), data, w, Q0_of_w)
    Mi = Mi - 0.5 * Iu
    out = [Guard("input disk", w, Mi, T2i, T3i,
                 _levels(Mi, SENSITIVITY_FLOOR * np.linalg.norm(Mi, 2, axis=(1, 2)).max()))]
    Mo, T2o, T3o = _factors(lambda k: (Iy, G[k], Iy, G[k]), data, w, Q0_of_w)
    for j, name in enumerate(ys):
        T1 = Mo[:, j:j + 1, j:j + 1] - 0.5
        peak = np.abs(T1).max()
        out.append(Guard(f"output loop {name}", w, T1, T2o[:, j:j + 1, :], T3o[:, :, j:j + 1],
                         _levels(T1, SENSITIVITY_FLOOR * peak)))
    return out


def _isolation_guard(model, data, w, Q0, lim, point: str, axis: str) -> Guard:
    ys, us = to_ct_list(data.original.y), to_ct_list(data.original.u)
    ins, outs = [f"w:a_in:{axis}"], [f"a:{point}:{axis}"]
    R = np.asarray(model[outs + ys, ins + us](1j * w)).reshape(1 + len(ys), 1 + len(us), len(w))
    R = np.moveaxis(R, 2, 0)
    M, T2, T3 = _factors(lambda k: (R[k, :1, :1] / lim[k], R[k, :1, 1:] / lim[k],
                                    R[k, 1:, :1], R[k, 1:, 1:]), data, w, lambda k: Q0[k])
    return Guard(f"isolation {axis}", w, M, T2, T3,
                 np.maximum(np.abs(M[:, 0, 0]), ISOLATION_LEVEL))


def isolation_guards(model, data, w, Q0, point: str, axes, limits_db) -> list[Guard]:
    """The nominal transmissibility of every axis / limit on the grid ``w`` (rad/s; where the
    limit is finite). ``Q0``: the start's Q(jw) on ``w``, shape (K, nu, ny)."""
    keep = np.isfinite(limits_db)
    lim = 10 ** (np.asarray(limits_db)[keep] / 20)
    return [_isolation_guard(model, data, w[keep], Q0[keep], lim, point, axis)
            for axis in axes]
