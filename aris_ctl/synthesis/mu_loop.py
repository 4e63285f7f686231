"""The robust-performance points of D,G-Q mu synthesis: the loop of an uncertain model closed
by ``K = F_l(J, Q)``, per frequency, with its first-order factors in Q.

At one frequency, with the analysis plant P (uncertainty and isolation channels, physical
u and y: the uncertain model's centre, which need not be the design plant J was built on)
and the observer-based J of :mod:`.youla_basis` (normal form: ``u = Tu ut``, ``yt = Ty
(y - D22 u)``, :mod:`.normalize`), the controller and the loop are::

    Kn = J11 + J12 Q (I - J22 Q)^-1 J21,   K0 = Tu Kn Ty,   K = (I + K0 D22)^-1 K0
    M  = P11 + P12 K (I - P22 K)^-1 P21                                        (1)

and a change dQ of Q changes M, to first order, by ``T2 dQ T3`` with::

    T2 = P12 (I - K P22)^-1 (I + K0 D22)^-1 Tu J12 (I - Q J22)^-1
    T3 = (I - J22 Q)^-1 J21 Ty (I + D22 K0)^-1 (I - P22 K)^-1 P21              (2)

(the derivative of each lower LFT, ``d[(I + X D)^-1 X] = (I + X D)^-1 dX (I + D X)^-1``).
Where P's u -> y block is the design plant's, (1) is affine in Q and (2) exact (Zhou, Doyle
& Glover 1996, thm. 12.16); on ARIS the centre model differs (ranges centred at K x 1.25,
C x 1.75; no implementation lag), so (2) is a linearization, re-evaluated at every iterate
of :mod:`.mu_youla`. The isolation output row is divided by the requirement's limit L, so
mu of M with a 1 x 1 complex performance block below 1 means |T| < L over the whole box
(main loop theorem, Zhou, Doyle & Glover 1996, thm. 11.9).

References
----------
.. [1] K. Zhou, J. C. Doyle, K. Glover, *Robust and Optimal Control*, Prentice Hall 1996,
   thm. 11.9 (robust performance), thm. 12.16 (closed loops affine in Q).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.signals import to_ct_list
from ..design.plant import PartitionedPlant
from ..design.uncertainty import smallest_destabilizing
from .dscales import refined_mu_bounds
from .youla_basis import YoulaData


@dataclass
class RpPoint:
    """One robust-performance point: isolation axis, frequency, the analysis plant's blocks
    (isolation row divided by the limit) and J's blocks at that frequency."""

    axis: str | None   # None: a robust-stability point (uncertainty channels only)
    f_hz: float
    limit_db: float
    P: tuple      # (P11, P12, P21, P22) complex
    J: tuple      # (J11, J12, J21, J22) complex, normal form

    @property
    def w(self) -> float:
        return 2 * np.pi * self.f_hz


def j_blocks(data: YoulaData, w: float) -> tuple:
    """J(jw) of :func:`~.youla_basis.youla_controller` (inputs y, r; outputs u, eta)."""
    q, F, L = data.plant, data.F, data.L
    nu, ny = len(q.u), len(q.y)
    AJ = q.A + q.B2 @ F + L @ q.C2
    R = np.linalg.solve(1j * w * np.eye(AJ.shape[0]) - AJ, np.hstack([-L, q.B2]))
    return (F @ R[:, :ny], F @ R[:, ny:] + np.eye(nu), np.eye(ny) - q.C2 @ R[:, :ny],
            -q.C2 @ R[:, ny:])


def rp_points(system, plant: PartitionedPlant, data: YoulaData, point: str, axes, f_hz,
              limits_db) -> list[RpPoint]:
    """The points of every isolation ``axis`` at every frequency of ``f_hz`` with a finite
    limit. ``system``: the uncertain model's LFT (``w:delta*``/``z:delta*`` channels);
    ``plant``: the design plant (its u and y names, in the controller's order). With
    ``axes = [None]``: robust-stability points (no isolation channel; limits ignored)."""
    ys, us = to_ct_list(plant.y), to_ct_list(plant.u)
    ins_d = [n for n in system.input_labels if n.startswith("w:delta")]
    outs_d = [n for n in system.output_labels if n.startswith("z:delta")]
    out = []
    for axis in axes:
        perf = axis is not None
        ins = ins_d + ([f"w:a_in:{axis}"] if perf else [])
        outs = outs_d + ([f"a:{point}:{axis}"] if perf else [])
        sub = system[outs + ys, ins + us]
        for f, lim in zip(f_hz, limits_db, strict=True):
            if perf and not np.isfinite(lim):
                continue
            w = 2 * np.pi * f
            G = np.asarray(sub(1j * w)).reshape(len(outs) + len(ys), len(ins) + len(us))
            m, k = len(outs), len(ins)
            P11, P12 = G[:m, :k].copy(), G[:m, k:].copy()
            if perf:
                P11[-1] /= 10 ** (lim / 20)
                P12[-1] /= 10 ** (lim / 20)
            out.append(RpPoint(axis, float(f), float(lim), (P11, P12, G[m:, :k], G[m:, k:]),
                               j_blocks(data, w)))
    return out


def loop(pt: RpPoint, data: YoulaData, Q: np.ndarray) -> tuple[np.ndarray, ...]:
    """(M, T2, T3) of (1)-(2) at the point for Q = Q(jw)."""
    P11, P12, P21, P22 = pt.P
    J11, J12, J21, J22 = pt.J
    n = data.normalization
    nu, ny = Q.shape
    Iu, Iy = np.eye(nu), np.eye(ny)
    Kn = J11 + J12 @ Q @ np.linalg.solve(Iy - J22 @ Q, J21)
    K0 = n.Tu @ Kn @ n.Ty
    K = np.linalg.solve(Iu + K0 @ n.D22, K0)
    right = np.linalg.solve(Iy - P22 @ K, P21)            # (I - P22 K)^-1 P21
    M = P11 + P12 @ K @ right
    T2 = P12 @ np.linalg.inv(Iu - K @ P22) @ np.linalg.inv(Iu + K0 @ n.D22) @ n.Tu @ J12 \
        @ np.linalg.inv(Iu - Q @ J22)
    T3 = np.linalg.solve(Iy - J22 @ Q, J21 @ n.Ty @ np.linalg.solve(Iy + n.D22 @ K0, right))
    return M, T2, T3


def controller_loop(pt: RpPoint, K: np.ndarray) -> np.ndarray:
    """M of (1) for a physical controller response K(jw) (the verification: no J, no Q)."""
    P11, P12, P21, P22 = pt.P
    return P11 + P12 @ K @ np.linalg.solve(np.eye(P22.shape[0]) - P22 @ K, P21)


def delta_closed_loop(um, plant: PartitionedPlant, K: tuple) -> tuple[np.ndarray, ...]:
    """(A, B, C, D) of the loop seen by Delta: the uncertain model closed by ``K`` (tuple,
    the plant's u = K y), from the ``w:delta*`` inputs to the ``z:delta*`` outputs."""
    from .result import close_loop_abcd

    sys = um.system
    ys, us = to_ct_list(plant.y), to_ct_list(plant.u)
    ins = [n for n in sys.input_labels if n.startswith("w:delta")]
    outs = [n for n in sys.output_labels if n.startswith("z:delta")]
    sub = sys[outs + ys, ins + us]
    A, B, C, D = (np.asarray(m, float) for m in (sub.A, sub.B, sub.C, sub.D))
    m, k = len(outs), len(ins)
    pp = PartitionedPlant(A, B[:, :k], B[:, k:], C[:m], C[m:], D[:m, :k], D[:m, k:],
                          D[m:, :k], D[m:, k:], [f"w.d{i}" for i in range(k)],
                          [f"u.u{i}" for i in range(len(us))], [f"z.d{i}" for i in range(m)],
                          [f"y.y{i}" for i in range(len(ys))])
    return close_loop_abcd(pp, K)


def _poles(loop_abcd: tuple, delta: np.ndarray) -> np.ndarray:
    """The closed-loop poles with the real perturbation diag(delta)."""
    A, B, C, D = loop_abcd
    closed = np.linalg.solve(np.eye(len(delta)) - D * delta[None, :], C)
    return np.linalg.eigvals(A + (B * delta[None, :]) @ closed)


def rs_crossings(um, loop_abcd: tuple, k_max: float, tol: float = 1e-3) -> list[float]:
    """Frequencies (Hz) where a real perturbation k d (d a box direction of
    :meth:`~aris_ctl.design.uncertainty.UncertainModel.box_directions`, k <= k_max)
    destabilizes the loop: the imaginary part of the crossing pole at the smallest such k
    (:func:`~aris_ctl.design.uncertainty.smallest_destabilizing`, here on the closed delta
    loop, one LFT per trial). Real mu is discontinuous in frequency, so a grid misses these
    peaks; the D,G-Q iteration adds them as points."""
    out = []
    for d in um.box_directions():
        v = um.delta_vector(d)
        f_hz = smallest_destabilizing(lambda k, v=v: _poles(loop_abcd, k * v), k_max, tol)[1]
        if f_hz is not None:
            out.append(f_hz)
    return sorted(set(np.round(out, 9)))


def rs_mu_peak(um, plant: PartitionedPlant, K: tuple, f_hz) -> float:
    """Robust-stability mu (D-G upper bound) peak of the loop closed by ``K`` (tuple, the
    plant's u = K y): on ``f_hz`` and refined between its points
    (:func:`~.dscales.refined_mu_bounds`), as ``aris-ctl robustness`` computes it."""
    import control

    M = control.ss(*delta_closed_loop(um, plant, K))
    blocks = [(size, kind) for _, size, kind in um.blocks]
    return float(refined_mu_bounds(M, blocks, np.asarray(f_hz, float))[1].max())
