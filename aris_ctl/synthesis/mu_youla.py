"""Robust-performance mu synthesis by D,G-Q iteration (real parameters kept real).

D-K iteration (:mod:`.mu`) scales with complex D only, so the real parameter ranges count as
complex discs; on ARIS that alone costs a factor ~4 in mu (robust stability of the mixed
design at 0.398 Hz: complex mu 1.75, mixed real/complex 0.388). Here the D-G scalings of the
mixed mu upper bound are used as they are, on the Youla parameter of the mixed H2/H-infinity
design, where a fixed scaling makes the robust-performance condition convex in Q:

* start: the config's mixed design ``K0 = F_l(J, Q0)`` (:func:`~.youla.youla_solution`);
* D,G step: at every robust-performance point (isolation axis x requirement frequency,
  :mod:`.mu_loop`) the mixed mu upper bound mu_i of M_i (performance block 1 x 1 complex,
  isolation row / limit) with its scalings (T, G_hat), :func:`~.dscales.dg_bound`:
  ``lambda_max(A^H A + j(G_hat A - A^H G_hat)) = mu_i^2``, ``A = T M T^-1``;
* Q step: for a level beta < max mu_i, with T and G' = G_hat / mu_i fixed,
  ``mu(M) <= beta`` holds wherever (Young, Newlin & Doyle 1995, thm. 3.3; the (DG) form of
  :mod:`.dscales` with G_hat = beta G')::

      sigma_max(X) <= 1,   X = (T M T^-1 / beta - j G') (I + G'^2)^-1/2          (1)

  X is affine in M, so (1) is convex in Q. ``Q = Q0 + dQ``, dQ on a Laguerre basis
  (pole ``pole``, order ``order``): the dQ of least H2 norm (the smallest change of the
  mixed design) under (1) at every point and under the mixed design's H-infinity bound
  ``||T_inf||_inf <= gamma`` (its cutting planes, exact: that channel is affine in Q on the
  design plant), by Kelley's cutting planes (:mod:`.youla_cuts`): the half-spaces
  ``Re(u^H X v) <= 1`` of the singular pairs of X above 1, with M's first-order factors
  (:func:`~.mu_loop.loop`) at the iterate -- a linearization where the analysis model
  differs from the design plant, so every iterate is re-checked on the true loop (1) and
  accepted only when sigma_max(X) <= 1 + tol at every point and the H-infinity bound holds
  on the dense grid;
* robust stability is held too: the same condition (1), without the performance block, at
  robust-stability points (4 per decade, 1 mHz - 1 kHz) at fixed levels (the start's own mu
  there, floored at ``RS_FLOOR`` x its peak), and -- real mu being discontinuous in
  frequency, so a grid misses its peaks -- at every frequency where a real perturbation
  inside the start's margin destabilizes a candidate (:func:`~.mu_loop.rs_crossings`, the
  closed-loop eigenvalues along the box directions), added as points and the Q step
  re-solved; the nominal guards of :mod:`.mu_guards` (disk margins, isolation) likewise;
* beta = ``shrink`` x the current peak (a third of that step where the full one finds no
  dQ); stop when neither finds one, when the verified peak stops improving, or after
  ``iterations`` steps. The best iterate that meets the exact H-infinity bound is returned.

The controller (observer + Q0 + dQ) is balanced-truncated (:func:`~.youla.truncated_controller`:
exact H-infinity bound, H2 and stability verified) at the smallest order whose robust
performance mu is within ``REDUCTION_MU_TOL`` of the full order's (:mod:`.mu_verify`).
Verification is fresh: the loop (:func:`~.mu_loop.controller_loop`) from the controller's own
frequency response, the D-G bound evaluated exactly on it, its optimization started from the
better of Osborne's scaling and the accepted step's own scalings (:mod:`.mu_verify` says why).
The exact H-infinity norm of the design plant's channel is checked on the result (AB13DD, by
:func:`make_result`).

References
----------
.. [1] P. M. Young, M. P. Newlin, J. C. Doyle, "Computing bounds for the mixed mu problem",
   Int. J. Robust Nonlinear Control 5, 573-590, 1995 (the D-G upper bound, eq. (1)).
.. [2] S. P. Boyd, C. H. Barratt, *Linear controller design: limits of performance*,
   Prentice Hall 1991, ch. 14-15 (convex specifications in Q, cutting planes).
.. [3] K. Zhou, J. C. Doyle, K. Glover, *Robust and Optimal Control*, Prentice Hall 1996,
   ch. 11 (mu, robust performance), ch. 12 (all stabilizing controllers).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..core.errors import Infeasible, SynthesisError
from ..design.plant import PartitionedPlant
from ..design.uncertainty import ROBUST_STABILITY_HZ
from .dscales import Blocks, _Scalings, dg_bound
from .mu_guards import Guard, isolation_guards, sensitivity_guards
from .mu_loop import (
    RpPoint,
    delta_closed_loop,
    loop,
    rp_points,
    rs_crossings,
    rs_mu_peak,
)
from .mu_verify import peaks, reduced, verified_mu
from .result import SynthesisResult, channel_norms, make_result
from .youla import minimal_controller, youla_solution
from .youla_basis import (
    YoulaData,
    frequency_grid,
    q_freq,
    q_system,
    youla_controller,
)
from .youla_cuts import (
    SpectralCuts,
    _cut_points,
    _least_norm_under,
    channel_response,
)

ACCEPT_TOL = 2e-3        # sigma_max(X) <= 1 + this counts as met (then re-verified by mu)
CUT_LEVEL = 1 - 1e-3     # mu cuts at this level of (1): iterates land just inside
KELLEY_ROUNDS = 40       # per Q step
RS_FLOOR = 0.9           # robust-stability mu may rise to 0.9 x the start's peak anywhere
RS_POINTS_PER_DECADE = 4
DEFAULT_POLE = 2 * np.pi * 1.0   # rad/s: the Laguerre pole of dQ (configs: design.mu.pole)
CROSSING_ROUNDS = 4      # Q steps re-solved with the crossings found added as points


@dataclass
class _Problem:
    """Everything a Q step needs: the Youla data, the points, the basis of dQ and the cuts
    (the H-infinity ones first, shifted by Q0; mu cuts appended as found)."""

    data: YoulaData
    points: list[RpPoint]     # robust performance first, then robust stability
    blocks: Blocks            # the uncertainty structure (+ the performance block: rp)
    Q0: list[np.ndarray]      # Q0(jw) at every point
    pole: float
    order: int
    gamma: float
    cuts: SpectralCuts
    guards: list[Guard]       # the H-infinity bound and the nominal guards (:mod:`.mu_guards`)

    rs_levels: np.ndarray = None   # fixed mu levels of the robust-stability points
    um: object = None              # the UncertainModel (crossing search)
    sol: object = None             # the start (YoulaSolution)
    rs_start_peak: float = 0.0

    def structure(self, pt: RpPoint) -> Blocks:
        return self.blocks + [(1, "complex")] if pt.axis is not None else self.blocks

    @property
    def n_rp(self) -> int:
        return sum(pt.axis is not None for pt in self.points)

    @property
    def nu(self) -> int:
        return len(self.data.plant.u)

    @property
    def ny(self) -> int:
        return len(self.data.plant.y)

    def dq(self, theta: np.ndarray, w) -> np.ndarray:
        """dQ(jw) at one frequency, or on a grid (shape (K, nu, ny))."""
        return q_freq(theta, self.pole, self.order, self.nu, self.ny, w)


def _hinf_cuts(sol) -> SpectralCuts:
    """The mixed design's H-infinity cuts, valid for Q0 + dQ: c + Re(p^H Q0(jw) q)."""
    hc, data = sol.data.cuts, sol.data
    nu, ny = len(data.plant.u), len(data.plant.y)
    cuts = SpectralCuts.empty(nu, ny)
    if hc is None or not len(hc.w):
        return cuts
    Q0 = _q_on(sol, hc.w)
    cuts.add(hc.w, hc.p, hc.q, hc.c + np.einsum("wi,wij,wj->w", hc.p.conj(), Q0, hc.q).real)
    return cuts


def _analyse(pr: _Problem, theta: np.ndarray, starts=None) -> list[tuple[float, np.ndarray]]:
    """(mu upper bound, packed D-G scalings) at every point for Q0 + dQ(theta)."""
    out = []
    for i, pt in enumerate(pr.points):
        M = loop(pt, pr.data, pr.Q0[i] + pr.dq(theta, pt.w))[0]
        out.append(dg_bound(M, pr.structure(pt), None if starts is None else starts[i],
                            full=True))
    return out


def _scaled(pr: _Problem, i: int, theta: np.ndarray, mu0: float, z: np.ndarray,
            beta: float):
    """X of (1) at point i and its cuts: (sigma_max(X), [(p, q, c)] of the pairs above 1)."""
    pt = pr.points[i]
    dq = pr.dq(theta, pt.w)
    M, T2, T3 = loop(pt, pr.data, pr.Q0[i] + dq)
    n = M.shape[0]
    T, G = _Scalings(pr.structure(pt), np.ones(n)).unpack(z)
    G = G / max(mu0, 1e-300)                          # G' of (1)
    ev, V = np.linalg.eigh(np.eye(n) + G @ G)
    S = (V / np.sqrt(ev)) @ V.conj().T                # (I + G'^2)^-1/2
    Ti = np.linalg.inv(T)
    X = (T @ M @ Ti / beta - 1j * G) @ S
    U, s, Vh = np.linalg.svd(X)
    cuts = []
    for j in np.flatnonzero(s > 1.0)[:4] if s[0] > 1.0 else []:
        u, v = U[:, j], Vh[j].conj()
        ut, vt = T.T @ u / beta, Ti @ S @ v            # Re(u^H X v) = Re(ut^H M vt) - ...
        p, q = T2.conj().T @ ut, T3 @ vt
        c = ((ut.conj() @ M @ vt).real - (u.conj() @ (1j * G) @ S @ v).real
             - (p.conj() @ dq @ q).real)
        cuts.append((p, q, c))
    return float(s[0]), cuts


def _guard_cuts(pr: _Problem, g: Guard, theta: np.ndarray) -> int:
    """Add the cuts of guard g where sigma_max(T(jw)) > level(jw) (scaled to the common
    level); returns how many points were cut."""
    dQ = pr.dq(theta, g.w)
    T = g.T1 + g.T2 @ dQ @ g.T3
    U, S, Vh = np.linalg.svd(T, full_matrices=False)
    ratio = S[:, 0] / g.level
    if not (ratio > 1).any():
        return 0
    idx = _cut_points(ratio, 1 - 1e-4)
    u, v = U[idx, :, 0], Vh[idx, 0, :].conj()
    p = np.einsum("wai,wa->wi", g.T2[idx].conj(), u)
    q = np.einsum("wjb,wb->wj", g.T3[idx], v)
    c = (np.einsum("wa,wab,wb->w", u.conj(), T[idx], v).real
         - np.einsum("wi,wij,wj->w", p.conj(), dQ[idx], q).real)
    scale = (pr.gamma / g.level[idx])[:, None]        # to the common level gamma (1 - 1e-4)
    pr.cuts.add(g.w[idx], p * scale, q, c * scale[:, 0])
    return len(idx)


def _add_mu_cuts(pr: _Problem, i: int, cuts: list) -> None:
    """Append point i's cuts, scaled to the H-infinity cuts' level (one level for all)."""
    scale = pr.gamma * (1 - 1e-4) / CUT_LEVEL
    for p, q, c in cuts:
        pr.cuts.add(np.array([pr.points[i].w]), (scale * p)[None], q[None],
                    np.array([scale * c]))


def _q_step(pr: _Problem, theta: np.ndarray, scalings: list, beta: float):
    """The least-norm dQ meeting (1) at level beta at every robust-performance point (at
    its fixed level at every robust-stability point) and every guard on its grid (Kelley;
    module docstring), or None when the cuts are inconsistent or the rounds run out."""
    phi = None
    betas = np.concatenate([np.full(pr.n_rp, beta), pr.rs_levels])
    for _ in range(KELLEY_ROUNDS):
        violated = False
        for i, (mu0, z) in enumerate(scalings):
            s, cuts = _scaled(pr, i, theta, mu0, z, betas[i])
            if s > 1 + ACCEPT_TOL:
                violated = True
                _add_mu_cuts(pr, i, cuts)
        for g in pr.guards:
            violated = _guard_cuts(pr, g, theta) > 0 or violated
        if not violated:
            return theta
        try:
            phi = _least_norm_under(pr.cuts, pr.pole, pr.order, pr.gamma * (1 - 1e-4), 1.0,
                                    pr.gamma, phi)
        except Infeasible:
            return None
        theta = phi
    return None


def _add_crossings(pr: _Problem, candidate: np.ndarray, theta: np.ndarray,
                   scalings: list) -> bool:
    """Robust-stability points at the frequencies where a real perturbation inside the
    start's margin destabilizes the candidate's loop (:func:`~.mu_loop.rs_crossings`);
    ``scalings`` gets theirs at the current iterate ``theta``. False when there is none."""
    K = pr.data.normalization.controller(_full_controller(pr, pr.sol, candidate))
    limit = pr.um.physical_limit() if pr.um.params else np.inf
    k_max = min(1.0 / max(pr.rs_start_peak, 1e-12), limit)
    f = [x for x in rs_crossings(pr.um, delta_closed_loop(pr.um, pr.data.original, K), k_max)
         if not any(abs(x - pt.f_hz) <= 1e-6 * x for pt in pr.points[pr.n_rp:])]
    if not f:
        return False
    new = rp_points(pr.um.system, pr.data.original, pr.data, "", [None], f, f)
    for pt in new:
        Q0 = _q_on(pr.sol, pt.w)
        mu_start = dg_bound(loop(pt, pr.data, Q0)[0], pr.blocks)
        pr.points.append(pt)
        pr.Q0.append(Q0)
        pr.rs_levels = np.append(pr.rs_levels, max(mu_start, RS_FLOOR * pr.rs_start_peak))
        scalings.append(dg_bound(loop(pt, pr.data, Q0 + pr.dq(theta, pt.w))[0], pr.blocks,
                                 full=True))
    return True


@dataclass
class DgqStep:
    beta: float          # the Q step's level
    mu_peak: float       # verified peak after the D,G step
    dq_norm: float       # ||dQ||_2 = ||theta||
    cuts: int
    seconds: float


def _step_at(pr: _Problem, theta, scalings: list, level: float):
    """The Q step at ``level`` with the real-parameter crossings it meets added as points,
    or None; the cuts of a failed attempt are dropped (its mu cuts ask for a lower mu than
    a later, higher level does, and would make that one infeasible)."""
    kept = len(pr.cuts.w)
    new = _q_step(pr, theta, scalings, level)
    for _ in range(CROSSING_ROUNDS):   # real-parameter peaks between the RS points
        if new is None or not _add_crossings(pr, new, theta, scalings):
            break
        new = _q_step(pr, theta, scalings, level)
    if new is None:
        pr.cuts.truncate(kept)
    return new


def dgq_iterate(pr: _Problem, iterations: int = 8, shrink: float = 0.97,
                improvement: float = 0.005):
    """The D,G-Q iteration from dQ = 0: ((theta, packed D-G scalings per point) of the
    improving steps, best first; the steps)."""
    theta = np.zeros(pr.order * pr.nu * pr.ny)
    scalings = _analyse(pr, theta)
    rp_peak = lambda sc: max(m for m, _ in sc[:pr.n_rp])  # noqa: E731
    rs = np.array([m for m, _ in scalings[pr.n_rp:]])
    pr.rs_start_peak = float(rs.max(initial=0.0))
    pr.rs_levels = np.maximum(rs, RS_FLOOR * pr.rs_start_peak)   # never worse than K0
    t0 = time.perf_counter()
    steps = [DgqStep(np.nan, rp_peak(scalings), 0.0, len(pr.cuts.w), 0.0)]
    accepted = []                 # (peak, theta, scalings) of every Q step that improved
    # a smaller step where the full one fails (linearization, or the rounds run out); once
    # the full one has failed, the later steps start at the smaller one (a failed attempt
    # costs its Kelley rounds: 8 to 137 s on configs/aris.yaml)
    ratios = [shrink, (2 + shrink) / 3]
    for _ in range(iterations):
        peak = rp_peak(scalings)
        for j, ratio in enumerate(ratios):
            level = ratio * peak
            new = _step_at(pr, theta, scalings, level)
            if new is not None:
                ratios = ratios[j:]
                break
        if new is None:
            break
        theta = new
        scalings = _analyse(pr, theta, [z for _, z in scalings])
        steps.append(DgqStep(level, rp_peak(scalings),
                             float(np.linalg.norm(theta)), len(pr.cuts.w),
                             time.perf_counter() - t0))
        if steps[-1].mu_peak < peak:
            accepted.append((steps[-1].mu_peak, theta, [z for _, z in scalings]))
        if not steps[-1].mu_peak < peak * (1 - improvement):
            break
    return [(t, z) for _, t, z in sorted(accepted, key=lambda a: a[0])], steps


def _q_on(sol, w: np.ndarray) -> np.ndarray:
    """Q0(jw) of the start at one frequency, or on a grid (shape (K, nu, ny))."""
    nu, ny = len(sol.data.plant.u), len(sol.data.plant.y)
    return q_freq(sol.theta, sol.pole, sol.order, nu, ny, w)


def _guards(sol, model, requirement, pole) -> list[Guard]:
    """The H-infinity bound on the dense grid, then the nominal guards of :mod:`.mu_guards`
    (sensitivities on the design grid, isolation at 20 points per decade of its band)."""
    data = sol.data
    w = np.unique(np.concatenate([frequency_grid(data, sol.pole, 400),
                                  frequency_grid(data, pole, 200)]))
    w = w[w > 0]
    Q0 = _q_on(sol, w)
    G1, G2, G3 = channel_response(data, w)
    out = [Guard("hinf", w, G1 + G2 @ Q0 @ G3, G2, G3, np.full(len(w), sol.gamma))]
    out += sensitivity_guards(model, data, w, lambda k: Q0[k])
    f_lo, f_hi = requirement.corner / (2 * np.pi), requirement.f_max / (2 * np.pi)
    f = np.geomspace(f_lo, f_hi, max(2, int(20 * np.log10(f_hi / f_lo)) + 1))
    Qi = _q_on(sol, 2 * np.pi * f)
    out += isolation_guards(model, data, 2 * np.pi * f, Qi, requirement.point,
                            requirement.axes, requirement.limit_db(f))
    return out


def _problem(sol, model, um, requirement, f_hz, pole, order,
             rs_band_hz=(1e-3, 1e3)) -> _Problem:
    data, system = sol.data, um.system
    blocks = [(size, kind) for _, size, kind in um.blocks]
    points = rp_points(system, data.original, data, requirement.point, requirement.axes, f_hz,
                       requirement.limit_db(np.asarray(f_hz, float)))
    if not points:
        raise SynthesisError("mu (dgq): the isolation requirement has no finite limit at "
                             f"{list(f_hz)} Hz")
    lo, hi = np.log10(rs_band_hz)
    f_rs = np.logspace(lo, hi, int(RS_POINTS_PER_DECADE * (hi - lo)) + 1)
    points += rp_points(system, data.original, data, "", [None], f_rs, f_rs)
    Q0 = [_q_on(sol, pt.w) for pt in points]
    return _Problem(data, points, blocks, Q0, pole, order, sol.gamma,
                    _hinf_cuts(sol), _guards(sol, model, requirement, pole),
                    um=um, sol=sol)


def _controller(pr: _Problem, sol, theta: np.ndarray) -> tuple:
    """K = F_l(J, Q0 + dQ) in the normal form made minimal (:func:`~.youla.minimal_controller`)."""
    q = pr.data.plant
    K = _full_controller(pr, sol, theta)
    return minimal_controller(q, K, channel_norms(q, K, mixed=True, hinf=False), pr.gamma)[0]


def _full_controller(pr: _Problem, sol, theta: np.ndarray) -> tuple:
    """K = F_l(J, Q0 + dQ) in the normal form (the two Laguerre chains in parallel)."""
    nu, ny = pr.nu, pr.ny
    A0, B0, C0, _ = q_system(sol.theta, sol.pole, sol.order, nu, ny)
    A1, B1, C1, _ = q_system(theta, pr.pole, pr.order, nu, ny)
    Q = (np.block([[A0, np.zeros((A0.shape[0], A1.shape[0]))],
                   [np.zeros((A1.shape[0], A0.shape[0])), A1]]),
         np.vstack([B0, B1]), np.hstack([C0, C1]), np.zeros((nu, ny)))
    return youla_controller(pr.data, Q)


def _first_within_gamma(plant, gamma: float, candidates) -> tuple:
    """The first (K, scalings) of ``candidates`` (best first) whose exact H-infinity norm
    meets gamma, or (None, None)."""
    for K, scalings in candidates:
        if channel_norms(plant, K, mixed=True)["hinf_norm"] <= gamma:
            return K, scalings
    return None, None


def dgqsyn(plant: PartitionedPlant, model, um, requirement, f_hz, gamma: float,
           pole: float = DEFAULT_POLE, order: int = 8, iterations: int = 8,
           shrink: float = 0.97, **youla_options) -> SynthesisResult:
    """Robust-performance mu synthesis by D,G-Q iteration (module docstring).

    Parameters
    ----------
    plant : PartitionedPlant
        The mixed H2/H-infinity design plant (``h2`` and ``hinf`` channels).
    model : control.StateSpace
        The design model the plant was built on (its u -> y block; the guards' loops).
    um : UncertainModel
        The uncertain model (:class:`~aris_ctl.design.uncertainty.UncertainModel`): its LFT
        has the ``w:delta*``/``z:delta*`` channels, ``w:a_in:*`` inputs, ``a:POINT:*``
        outputs and the plant's u and y.
    requirement
        The isolation requirement (``point``, ``axes``, ``limit_db(f_hz)`` and its band
        ``corner`` to ``f_max`` in rad/s).
    f_hz : sequence of float
        The robust-performance frequencies (Hz).
    gamma : float
        The mixed design's H-infinity bound (kept).
    pole, order
        Laguerre pole (rad/s) and order of dQ.
    iterations, shrink
        Largest number of D,G-Q steps; each Q step's level is ``shrink`` x the peak.

    Returns
    -------
    SynthesisResult
        ``info``: ``mu_rp_start`` / ``mu_rp`` (verified peak of the start, full order, and of
        the result), ``mu_rp_points`` (axis, Hz, mu), ``mu_rp_scalings`` (per point, from
        which ``verified_mu`` re-derives ``mu_rp``), ``h2_start`` / ``h2_price`` (the
        nominal price: the design plant's H2 norm, relative increase), ``dgq_steps``.
    """
    t0 = time.perf_counter()
    sol = youla_solution(plant, gamma, **youla_options)
    pr = _problem(sol, model, um, requirement, f_hz, pole, order)
    physical = pr.data.normalization.controller
    K_start = physical(_controller(pr, sol, np.zeros(order * pr.nu * pr.ny)))
    mu_start = verified_mu(pr, K_start)
    candidates, steps = dgq_iterate(pr, iterations, shrink)
    K, scalings = _first_within_gamma(plant, gamma, (
        (physical(_controller(pr, sol, theta)), z) for theta, z in candidates))
    if K is None:
        raise SynthesisError(f"mu (dgq): no D,G-Q step improves on the mixed design (robust "
                             f"performance mu {peaks(pr, mu_start)[0]:.4g}) within gamma")
    region = plant.meta.get("pole_region") or {}
    # started at the step's own scalings, which certify its level at every point
    verified_full = verified_mu(pr, K, scalings, full=True)
    K, (mu, mu_scalings) = reduced(pr, plant, K, verified_full, region)
    mu_full = verified_full[0]
    crossings = rs_crossings(um, delta_closed_loop(um, plant, K), 1.0)   # inside the box
    h2_start = channel_norms(plant, K_start, mixed=True)["h2_norm"]
    rp0, rp = peaks(pr, mu_start)[0], peaks(pr, mu)[0]
    # robust stability as the analysis reports it: its grid, the points, refined peak
    f_rs = np.unique(np.concatenate([ROBUST_STABILITY_HZ, crossings,
                                     [pt.f_hz for pt in pr.points[pr.n_rp:]]]))
    rs0, rs = (rs_mu_peak(um, plant, k, f_rs) for k in (K_start, K))
    info = {"solver": "dgq", "mu_solver": "dgq", "mu_rp_start": rp0, "mu_rp": rp,
            "mu_rs_start": rs0, "mu_rs": rs, "mu_rp_full_order": peaks(pr, mu_full)[0],
            "rs_points": len(pr.points) - pr.n_rp, "destabilizing_hz_in_box": crossings,
            "mu_rp_points": [[pt.axis, pt.f_hz, float(m)] for pt, m in zip(pr.points, mu,
                                                                            strict=True)
                             if pt.axis is not None],
            "mu_rp_scalings": mu_scalings,
            "h2_start": float(h2_start), "dgq_steps": [s.__dict__ for s in steps],
            "laguerre_pole": float(pole), "basis_order": int(order),
            "start_basis": {"pole": float(sol.pole), "order": sol.order}}
    res = make_result(plant, K, "mu", gamma, t0, mixed=True, info=info)
    res.info["h2_price"] = float(res.h2_norm / h2_start - 1)
    if not res.hinf_norm <= gamma:   # never report a bound that was not verified
        raise SynthesisError(f"mu (dgq): the result gives ||T_inf||_inf = {res.hinf_norm:.9g}"
                             f" > gamma = {gamma:.9g}")
    return res
