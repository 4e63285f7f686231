"""The Scherer-Gahinet-Chilali LMIs of mixed H2/H-infinity synthesis (full-order output
feedback), solved by cvxpy (Clarabel), and the controller reconstructed from their variables.

With Lyapunov blocks X, Y and the controller variables (Ah, Bh, Ch, Dh),

    Acal = [[A X + B2 Ch, A + B2 Dh C2], [Ah, Y A + Bh C2]]
    Bcal_j = [[B1_j + B2 Dh D21_j], [Y B1_j + Bh D21_j]]
    Ccal_j = [C1_j X + D12_j Ch, C1_j + D12_j Dh C2],  Dcal_j = D11_j + D12_j Dh D21_j

H-infinity:  [[Acal + Acal', Bcal, Ccal'], [Bcal', -g I, Dcal'], [Ccal, Dcal, -g I]] < 0
H2:          [[Acal + Acal', Bcal], [Bcal', -I]] < 0,  [[Xcal, Ccal'], [Ccal, Q]] > 0,
             Dcal = 0,  ||T||_2^2 < trace(Q),   Xcal = [[X, I], [I, Y]] > 0.

The LMI variables are never trusted: the controller is reconstructed and both norms are
recomputed from the closed loop (:func:`_acceptable`). The method front, the Riccati
candidates and the choice between them are in :mod:`aris_ctl.synthesis.mixed`.

References
----------
.. [1] C. Scherer, P. Gahinet, M. Chilali, "Multiobjective output-feedback control via LMI
   optimization", IEEE TAC 42(7), 896-911, 1997.
.. [2] P. Gahinet, P. Apkarian, "A linear matrix inequality approach to H-infinity control",
   Int. J. Robust Nonlinear Control 4, 421-448, 1994 (the controller reconstruction).
"""

from __future__ import annotations

import warnings

import numpy as np
import scipy.linalg as sla

from ..core.errors import AssumptionError, Infeasible, SynthesisError
from ..core.lazy import cvxpy as cp
from ..core.lti import h2_norm, hinf_norm
from ..design.plant import PartitionedPlant
from .h2 import h2_riccati
from .normalize import Normalization, balance_states, normalize
from .result import channel_norms, close_loop_abcd


def lmi_normal_form(plant: PartitionedPlant) -> Normalization:
    """The coordinates the LMIs are posed in: normal form (:func:`_normalize_lmi`), balanced
    minimal states (:func:`minimal`; diagonal balancing for an unstable plant) and u/y
    scaled to the size of A (:func:`_io_scale`)."""
    normalization = _normalize_lmi(plant)
    red = minimal(normalization.plant)
    if red is normalization.plant:  # unstable plant: diagonal balancing only
        T = balance_states(red)
        Ti = np.diag(1.0 / np.diag(T))
        red = red.with_blocks(A=Ti @ red.A @ T, B1=Ti @ red.B1, B2=Ti @ red.B2,
                              C1=red.C1 @ T, C2=red.C2 @ T)
    normalization.plant = _io_scale(normalization, red)
    return normalization


def _normalize_lmi(plant: PartitionedPlant) -> Normalization:
    """Normal form for the LMIs: :func:`normalize` when D12/D21 have full rank; otherwise
    (singular problems, e.g. COMPleib's noise-free measurements) loop shift only and u/y
    scaled by the norms of D12/D21 (the SGC LMIs need no rank assumption on D12/D21)."""
    try:
        return normalize(plant, what="mixed", balance=False)
    except AssumptionError:
        pass
    p = plant
    nu, ny = len(p.u), len(p.y)
    n12 = float(np.linalg.norm(p.D12, 2)) if p.D12.size else 0.0
    n21 = float(np.linalg.norm(p.D21, 2)) if p.D21.size else 0.0
    Tu = np.eye(nu) / n12 if n12 > 1e-300 else np.eye(nu)
    Ty = np.eye(ny) / n21 if n21 > 1e-300 else np.eye(ny)
    q = p.with_blocks(B2=p.B2 @ Tu, C2=Ty @ p.C2, D12=p.D12 @ Tu, D21=Ty @ p.D21,
                      D22=np.zeros_like(p.D22))
    return Normalization(q, np.eye(p.n), Tu, Ty, p.D22.copy())


def _sym(M):
    return 0.5 * (M + M.T)


def channel_blocks(p: PartitionedPlant, which: str, scale: float) -> dict:
    """Blocks of one channel scaled by ``scale`` (split evenly between its w and z sides)."""
    wi, zi = p.channel(which)
    r = np.sqrt(scale)
    return {"B1": r * p.B1[:, wi], "C1": r * p.C1[zi, :], "D11": scale * p.D11[np.ix_(zi, wi)],
            "D12": r * p.D12[zi, :], "D21": r * p.D21[:, wi]}


def _acal(p, v):
    """The closed-loop A in the change of variables (congruent to A_cl P_cl, SGC eq. 30)."""
    A, B2, C2 = p.A, p.B2, p.C2
    X, Y, Ah, Bh, Ch, Dh = v["X"], v["Y"], v["Ah"], v["Bh"], v["Ch"], v["Dh"]
    return cp.bmat([[A @ X + B2 @ Ch, A + B2 @ Dh @ C2], [Ah, Y @ A + Bh @ C2]])


def region_lmis(p, v, region: dict | None, eps: float) -> list:
    """Chilali-Gahinet LMI-region constraints on the closed-loop poles, in the SGC variables.

    With ``Acal`` congruent to ``A_cl P`` and ``Pcal = [[X, I], [I, Y]]`` congruent to ``P``,
    the poles lie in the region when (Chilali & Gahinet 1996, Thm. 2.2; SGC 1997, sec. IV.C)

    * damping >= zeta (the conic sector of half-angle t = arccos(zeta) about the negative
      real axis): ``[[sin t (Acal + Acal'), cos t (Acal - Acal')],
      [cos t (Acal' - Acal), sin t (Acal + Acal')]] < 0``;
    * natural frequency <= r (the disc of radius r about 0):
      ``[[-r Pcal, Acal], [Acal', -r Pcal]] < 0``.

    The same Lyapunov matrix serves the norms and the region (conservative, as in MATLAB's
    h2hinfsyn); the poles are checked on the reconstructed loop in any case.
    """
    region = region or {}
    zmin, wmax = region.get("min_damping"), region.get("max_natural_frequency")
    if zmin is None and wmax is None:
        return []
    n = p.n
    Ac = _acal(p, v)
    Pc = cp.bmat([[v["X"], np.eye(n)], [np.eye(n), v["Y"]]])
    cons = []
    if zmin is not None and zmin > 0:
        t = np.arccos(zmin)
        S, K = Ac + Ac.T, Ac - Ac.T
        cons.append(_sym(cp.bmat([[np.sin(t) * S, np.cos(t) * K], [-np.cos(t) * K,
                                                                    np.sin(t) * S]]))
                    << -eps * np.eye(4 * n))
    if wmax is not None:
        cons.append(_sym(cp.bmat([[-wmax * Pc, Ac], [Ac.T, -wmax * Pc]])) << -eps * np.eye(4 * n))
    return cons


def _calligraphic(p, v, ch):
    B2, C2 = p.B2, p.C2
    X, Y, Bh, Ch, Dh = v["X"], v["Y"], v["Bh"], v["Ch"], v["Dh"]
    Acal = _acal(p, v)
    Bcal = cp.bmat([[ch["B1"] + B2 @ Dh @ ch["D21"]], [Y @ ch["B1"] + Bh @ ch["D21"]]])
    Ccal = cp.bmat([[ch["C1"] @ X + ch["D12"] @ Ch, ch["C1"] + ch["D12"] @ Dh @ C2]])
    Dcal = ch["D11"] + ch["D12"] @ Dh @ ch["D21"]
    return Acal, Bcal, Ccal, Dcal


def _variables(p: PartitionedPlant, zero_d: bool = False) -> dict:
    n, nu, ny = p.n, len(p.u), len(p.y)
    if zero_d:  # strictly proper controller: the H2 channel has D = 0 exactly
        return {"X": cp.Variable((n, n), symmetric=True),
                "Y": cp.Variable((n, n), symmetric=True), "Ah": cp.Variable((n, n)),
                "Bh": cp.Variable((n, ny)), "Ch": cp.Variable((nu, n)),
                "Dh": cp.Constant(np.zeros((nu, ny)))}
    return {"X": cp.Variable((n, n), symmetric=True), "Y": cp.Variable((n, n), symmetric=True),
            "Ah": cp.Variable((n, n)), "Bh": cp.Variable((n, ny)), "Ch": cp.Variable((nu, n)),
            "Dh": cp.Variable((nu, ny))}


def _lmis(p, v, h2, hinf_blocks, gamma, eps, region=None):
    """Constraints and objective of the scaled problem (+ the pole region's LMIs)."""
    n = p.n
    cons = [cp.bmat([[v["X"], np.eye(n)], [np.eye(n), v["Y"]]]) >> eps * np.eye(2 * n)]
    cons += region_lmis(p, v, region, eps)
    g = cp.Variable(nonneg=True) if gamma is None else gamma
    if hinf_blocks is not None:
        Ac, Bc, Cc, Dc = _calligraphic(p, v, hinf_blocks)
        nw, nz = Bc.shape[1], Cc.shape[0]
        M = cp.bmat([[Ac + Ac.T, Bc, Cc.T], [Bc.T, -g * np.eye(nw), Dc.T],
                     [Cc, Dc, -g * np.eye(nz)]])
        cons.append(_sym(M) << -eps * np.eye(2 * n + nw + nz))
    objective = g
    if h2 is not None:
        Ac, Bc, Cc, Dc = _calligraphic(p, v, h2)
        nw, nz = Bc.shape[1], Cc.shape[0]
        Q = cp.Variable((nz, nz), symmetric=True)
        cons.append(_sym(cp.bmat([[Ac + Ac.T, Bc], [Bc.T, -np.eye(nw)]]))
                    << -eps * np.eye(2 * n + nw))
        cons.append(_sym(cp.bmat([[cp.bmat([[v["X"], np.eye(n)], [np.eye(n), v["Y"]]]), Cc.T],
                                  [Cc, Q]])) >> eps * np.eye(2 * n + nz))
        if not isinstance(Dc, np.ndarray):
            cons.append(Dc == 0)
        objective = cp.trace(Q)
    return cons, objective, g


def _reconstruct(p: PartitionedPlant, v: dict) -> tuple[np.ndarray, ...]:
    """Controller (u = K y) from the LMI variables: solve the change of variables."""
    X, Y = v["X"].value, v["Y"].value
    X, Y = _sym(X), _sym(Y)
    n, nu, ny = p.n, len(p.u), len(p.y)
    U, s, Vt = np.linalg.svd(np.eye(n) - X @ Y)
    if s.min() < 1e-12 * max(1.0, s.max()):
        raise SynthesisError("mixed: I - XY is singular; cannot reconstruct the controller")
    M, N = U * np.sqrt(s), Vt.T * np.sqrt(s)          # M N' = I - X Y
    left = np.block([[N, Y @ p.B2], [np.zeros((nu, n)), np.eye(nu)]])
    right = np.block([[M.T, np.zeros((n, ny))], [p.C2 @ X, np.eye(ny)]])
    mid = np.block([[v["Ah"].value - Y @ p.A @ X, v["Bh"].value],
                    [v["Ch"].value, v["Dh"].value]])
    K = np.linalg.solve(left, mid) @ np.linalg.inv(right)   # [[Ak, Bk], [Ck, Dk]]
    return K[:n, :n], K[:n, n:], K[n:, :n], K[n:, n:]


def _project_d(K, h2):
    """Make D12 Dk D21 = 0 exact on the H2 channel (D11 = 0): the solver meets the equality
    only to its tolerance, and any residual feedthrough makes the recomputed H2 norm infinite."""
    if h2 is None or np.any(h2["D11"]):
        return K
    Ak, Bk, Ck, Dk = K
    P12 = np.linalg.pinv(h2["D12"]) @ h2["D12"]
    P21 = h2["D21"] @ np.linalg.pinv(h2["D21"])
    return Ak, Bk, Ck, Dk - P12 @ Dk @ P21


# Clarabel iterations of a bounded LMI solve (mixed auto, where Youla covers the plant): the
# solves that succeed need 15-40; the failing ones on random 20-24-state plants ran 5-8 s
# each, then SCS 27-32 s, four times over (180 s for a candidate that was then rejected)
BOUNDED_MAX_ITER = 60


def _solve(p, h2, hinf_blocks, gamma, eps, solver, gs, g_opt, bound=None, first=None,
           region=None, bounded=False):
    """One LMI solve; with ``bound`` (second pass: relative margin) keep [[X, I], [I, Y]]
    at least ``bound`` x the smallest eigenvalue of the first X, Y away from singular, within
    0.1 % of the first optimum."""
    # D11 = 0 and full-rank D12/D21: D12 Dh D21 = 0 forces Dh = 0 (fixed, better conditioned);
    # rank-deficient D12/D21 leave Dh free in their null spaces (constraint Dcal = 0 kept)
    zero_d = (h2 is not None and not np.any(h2["D11"])
              and np.linalg.matrix_rank(h2["D12"]) == h2["D12"].shape[1]
              and np.linalg.matrix_rank(h2["D21"]) == h2["D21"].shape[0])
    v = _variables(p, zero_d)
    cons, obj, g = _lmis(p, v, h2, hinf_blocks, gamma, eps, region)
    if bound is not None:
        n = p.n
        lam = min(np.linalg.eigvalsh(_sym(first["X"].value)).min(),
                  np.linalg.eigvalsh(_sym(first["Y"].value)).min())
        delta = bound * max(lam, 0.0)
        cons += [obj <= first["_value"] * (1 + 1e-3),
                 cp.bmat([[v["X"], np.eye(n)], [np.eye(n), v["Y"]]]) >> delta * np.eye(2 * n)]
    prob = cp.Problem(cp.Minimize(obj), cons)
    try:
        with warnings.catch_warnings():  # 'inaccurate' is judged on the closed loop instead
            warnings.simplefilter("ignore", UserWarning)
            try:
                prob.solve(solver=solver, **({"max_iter": BOUNDED_MAX_ITER}
                                             if bounded and solver == "CLARABEL" else {}))
            except cp.SolverError:
                if solver != "CLARABEL" or bounded:   # bounded: no retries, no SCS
                    raise
                try:  # KKT factorization failed: more static regularization
                    prob.solve(solver="CLARABEL", static_regularization_constant=1e-6)
                except cp.SolverError:  # last resort: first-order SCS
                    prob.solve(solver="SCS", eps=1e-7, max_iters=20000)
    except cp.SolverError as exc:
        raise SynthesisError(f"mixed: the LMI solver failed ({exc})") from None
    if prob.status in ("infeasible", "infeasible_inaccurate"):
        raise Infeasible(f"mixed: the LMIs are infeasible at gamma = {gs:.6g}",
                         smallest_feasible_gamma=g_opt)
    if prob.status not in ("optimal", "optimal_inaccurate"):
        raise SynthesisError(f"mixed: LMI solver status '{prob.status}'")
    return v, prob, g


def _acceptable(p, K, h2, hinf_blocks, value, has_h2) -> bool:
    """The reconstructed controller is stabilizing and meets the LMI bounds (1 % slack)."""
    def norms(ch):
        q = PartitionedPlant(p.A, ch["B1"], p.B2, ch["C1"], p.C2, ch["D11"], ch["D12"],
                             ch["D21"], p.D22, [f"w.{i}" for i in range(ch["B1"].shape[1])],
                             p.u, [f"z.{i}" for i in range(ch["C1"].shape[0])], p.y)
        return close_loop_abcd(q, K)

    if has_h2:
        if h2_norm(*norms(h2)) ** 2 > value * 1.01 + 1e-12:
            return False
        return hinf_norm(*norms(hinf_blocks)) <= 1.0 + 1e-3
    return hinf_norm(*norms(hinf_blocks)) <= value * 1.01


def minimal(plant: PartitionedPlant, tol: float = 1e-10) -> PartitionedPlant:
    """Balanced, minimal state coordinates of a stable plant (square-root balancing).

    Modes uncontrollable from [w u] or unobservable from [z y] (Hankel singular value below
    ``tol`` x the largest, e.g. the 100 Hz accelerometer filter states that feed no output) are
    removed: they are stable and change no closed-loop norm. Balanced coordinates give the
    LMIs well-scaled data. Unstable plants are returned unchanged (diagonal balancing is
    applied later by :func:`~aris_ctl.synthesis.normalize.normalize`).
    """
    A, B, C = plant.A, plant.B, plant.C
    if plant.n == 0 or np.max(np.linalg.eigvals(A).real) >= -1e-9:
        return plant
    try:
        Wc = sla.solve_continuous_lyapunov(A, -B @ B.T)
        Wo = sla.solve_continuous_lyapunov(A.T, -C.T @ C)
        Lc = _psd_factor(Wc)
        Lo = _psd_factor(Wo)
        U, hsv, Vt = np.linalg.svd(Lo.T @ Lc)
    except (np.linalg.LinAlgError, ValueError):
        return plant
    keep = hsv > tol * hsv[0]
    S = np.diag(hsv[keep] ** -0.5)
    T = Lc @ Vt.T[:, keep] @ S          # x = T xb
    Ti = S @ U[:, keep].T @ Lo.T         # xb = Ti x
    nw, nz = len(plant.w), len(plant.z)
    Bb, Cb = Ti @ B, C @ T
    return plant.with_blocks(A=Ti @ A @ T, B1=Bb[:, :nw], B2=Bb[:, nw:], C1=Cb[:nz],
                             C2=Cb[nz:])


def _io_scale(normalization: Normalization, p: PartitionedPlant) -> PartitionedPlant:
    """Scale u and y (absorbed in the controller) so that B2 and C2 are of the size of A.

    With cheap control or low sensor noise the orthonormal D12/D21 scaling makes B2, C2 and
    the controller variables huge; the LMIs need no normalized D12/D21.
    """
    a = max(float(np.linalg.norm(p.A, 2)), 1e-12)
    su = a / max(float(np.linalg.norm(p.B2, 2)), 1e-300)
    sy = a / max(float(np.linalg.norm(p.C2, 2)), 1e-300)
    su, sy = min(su, 1.0), min(sy, 1.0)
    normalization.Tu = normalization.Tu * su
    normalization.Ty = normalization.Ty * sy
    return p.with_blocks(B2=p.B2 * su, D12=p.D12 * su, C2=p.C2 * sy, D21=p.D21 * sy)


def _psd_factor(W: np.ndarray) -> np.ndarray:
    """L with L L' = W for a positive semi-definite W (eigenvalue factor)."""
    ev, V = np.linalg.eigh(0.5 * (W + W.T))
    return V * np.sqrt(np.clip(ev, 0.0, None))


# the pure H-infinity LMI's optimum can sit at the edge of feasibility (rank-deficient D12 or
# D21: I - XY near singular, the reconstruction unstable); fixed levels this much above it give
# an interior solution whose controller verifies
LEVEL_BACKOFF = (1.01, 1.03, 1.1, 1.3)


def lmi_gamma(p: PartitionedPlant, eps: float,
              solver: str) -> tuple[float | None, dict, tuple | None]:
    """An achievable H-infinity-channel level from the pure H-infinity LMI (minimize gamma)
    when the Riccati methods give none (rank-deficient D12/D21): the norm recomputed from the
    closed loop of the reconstructed controller, its norms and the controller (in ``p``'s
    coordinates); (None, {}, None) if it fails or is unstable.

    Where the minimizer's controller does not verify, the LMI is solved as a feasibility
    problem at ``LEVEL_BACKOFF`` x its optimum (an interior point: I - XY well conditioned);
    the level is then the verified closed-loop norm of that controller.
    """
    hinf_blocks = channel_blocks(p, "hinf", 1.0)
    try:
        K, _, _, _ = lmi_design(p, None, hinf_blocks, False, 1.0, None, eps, solver)
    except SynthesisError:
        return None, {}, None
    level = _verified_level(p, K)
    if level[0] is not None:
        return level
    try:
        g_min = float(_solve(p, None, hinf_blocks, None, eps, solver, 1.0, None)[1].value)
    except SynthesisError:
        return level
    for factor in LEVEL_BACKOFF:
        try:
            v, _, _ = _solve(p, None, hinf_blocks, factor * g_min, eps, solver, 1.0, None)
            level = _verified_level(p, _reconstruct(p, v))
        except (SynthesisError, np.linalg.LinAlgError):
            continue
        if level[0] is not None:
            break
    return level


def _verified_level(p: PartitionedPlant, K) -> tuple[float | None, dict, tuple | None]:
    """(closed-loop H-infinity norm, norms, K) of a stabilizing ``K``; (None, {}, None) if not."""
    nr = channel_norms(p, K, mixed=True)
    if nr["closed_loop_stable"] and np.isfinite(nr["hinf_norm"]) and nr["hinf_norm"] > 0:
        return float(nr["hinf_norm"]), nr, K
    return None, {}, None


def lmi_conditioning(p: PartitionedPlant) -> float:
    """Largest eigenvalue of X Y at the H2 optimum of the H2 channel (basis invariant).

    At the unconstrained optimum the Scherer-Gahinet-Chilali variables are X = Yf + S and
    Y = Yf^-1 (Yf: filter Riccati solution, S: covariance of the state estimate), so
    lambda(XY) = 1 + lambda(S Yf^-1). Values of 1e10 and more (an almost noise-free
    estimate of states that move a lot, e.g. 1e-6 m position noise against metres of
    stator-following motion) make [[X, I], [I, Y]] too ill-conditioned for an interior-point
    solver in double precision: no basis or channel scaling changes this product.

    Returns NaN where it is unknown (no H2 optimum: the Riccati assumptions fail, e.g.
    rank-deficient D12/D21) and inf where Yf is numerically singular (the MIM and ARIS design
    plants: Cholesky of Yf fails; forcing the LMIs there took > 2 GB on MIM, 14 GB and > 10 min
    on ARIS).
    """
    try:
        q = normalize(p.subplant(*p.channel("h2")), what="mixed").plant
        sol = h2_riccati(q)
        S = sla.solve_continuous_lyapunov(q.A + q.B2 @ sol["F"], -sol["L"] @ sol["L"].T)
    except (SynthesisError, ValueError, np.linalg.LinAlgError):
        return np.nan
    try:
        ev = sla.eigh(_sym(S), _sym(sol["Y"]), eigvals_only=True)
    except np.linalg.LinAlgError:
        return np.inf
    return float(1.0 + max(ev.max(), 0.0))


def lmi_design(p, h2, hinf_blocks, has_h2, gs, g_opt, eps, solver, region=None,
               bounded=False):
    """SGC LMI solve, reconstruction and up to three re-solves with a margin on [[X,I],[I,Y]]
    (``region``: the pole region's LMIs join every solve; ``bounded``: BOUNDED_MAX_ITER
    Clarabel iterations per solve, no retries)."""
    v, prob, g = _solve(p, h2, hinf_blocks, None if not has_h2 else 0.998, eps, solver, gs, g_opt,
                        region=region, bounded=bounded)
    K = None
    try:
        K = _project_d(_reconstruct(p, v), h2)
        ok = _acceptable(p, K, h2, hinf_blocks, prob.value, has_h2)
    except (SynthesisError, np.linalg.LinAlgError):
        ok = False
    passes = 1
    for margin in (1e-3, 1e-4, 1e-2):
        if ok:
            break
        first = dict(v, _value=float(prob.value))
        passes += 1
        try:
            v2, prob2, g2 = _solve(p, h2, hinf_blocks, None if not has_h2 else 0.998, eps,
                                   solver, gs, g_opt, bound=margin, first=first, region=region,
                                   bounded=bounded)
            candidate = _project_d(_reconstruct(p, v2), h2)
        except (SynthesisError, np.linalg.LinAlgError):
            continue
        if _acceptable(p, candidate, h2, hinf_blocks, prob.value * (1 + 1e-3), has_h2):
            v, prob, g, K = v2, prob2, g2, candidate
            ok = True
        elif K is None:  # a controller to return at least; the next margin may do better
            v, prob, g, K = v2, prob2, g2, candidate
    if K is None:
        raise SynthesisError("mixed: could not reconstruct a controller from the LMI solution")
    return K, prob, g, passes
