"""Mixed H2/H-infinity synthesis by LMIs (full-order output feedback).

Minimize ||T_{z2 w2}||_2 subject to ||T_{zi wi}||_inf < gamma with the change of variables of
Scherer, Gahinet and Chilali (1997): with Lyapunov blocks X, Y and the controller variables
(Ah, Bh, Ch, Dh),

    Acal = [[A X + B2 Ch, A + B2 Dh C2], [Ah, Y A + Bh C2]]
    Bcal_j = [[B1_j + B2 Dh D21_j], [Y B1_j + Bh D21_j]]
    Ccal_j = [C1_j X + D12_j Ch, C1_j + D12_j Dh C2],  Dcal_j = D11_j + D12_j Dh D21_j

H-infinity:  [[Acal + Acal', Bcal, Ccal'], [Bcal', -g I, Dcal'], [Ccal, Dcal, -g I]] < 0
H2:          [[Acal + Acal', Bcal], [Bcal', -I]] < 0,  [[Xcal, Ccal'], [Ccal, Q]] > 0,
             Dcal = 0,  ||T||_2^2 < trace(Q),   Xcal = [[X, I], [I, Y]] > 0.

Strategy (:func:`mixedsyn`): if the Riccati H2 optimum of the H2 channel meets gamma it is the
mixed optimum and is returned as is. Otherwise Riccati H-infinity central controllers at the
largest admissible level (feasible by construction; the unconstrained H2 optimum is a lower
bound, so the optimality gap is known) compete with the LMI solution. On the ARIS/MIM design
plants the LMIs are intrinsically ill-conditioned (lambda(XY) ~ 1e15 at the optimum, from the
1e-6 sensor noise against metres of stator-following motion; invariant under state, u/y and
channel scaling) and are skipped; on well-conditioned plants they run and usually win.

Solvers (:func:`mixedsyn`, ``solver=``): ``lmi`` is this module's path (:func:`lmi_mixedsyn`);
``youla`` the Q-parametrization of :mod:`aris_ctl.synthesis.youla` (convex in Q, no X/Y
coupling); ``auto`` (default) runs both and returns the better verified H2 norm.

Numerics: the plant is loop-shifted (D22 = 0), D12/D21 scaled and the states balanced
(:func:`~aris_ctl.synthesis.common.normalize`); the H2 channel is scaled by the unconstrained H2
optimum and the H-infinity channel by gamma so that both bounds are of order one. The LMI
variables are never trusted: the controller is reconstructed, and both norms are recomputed
from the closed loop.

References
----------
.. [1] C. Scherer, P. Gahinet, M. Chilali, "Multiobjective output-feedback control via LMI
   optimization", IEEE TAC 42(7), 896-911, 1997.
.. [2] J. C. Doyle, K. Glover, P. P. Khargonekar, B. A. Francis, "State-space solutions to
   standard H2 and H-infinity control problems", IEEE TAC 34(8), 1989.
"""

from __future__ import annotations

import time
import warnings

import cvxpy as cp
import numpy as np
import scipy.linalg as sla

from ..core.errors import ArisError, AssumptionError, Infeasible, SynthesisError
from ..design.plant import PartitionedPlant
from .common import Normalization, balance_states, channel_norms, make_result, normalize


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


def _channel_blocks(p: PartitionedPlant, which: str, scale: float) -> dict:
    """Blocks of one channel scaled by ``scale`` (split evenly between its w and z sides)."""
    wi, zi = p.channel(which)
    r = np.sqrt(scale)
    return {"B1": r * p.B1[:, wi], "C1": r * p.C1[zi, :], "D11": scale * p.D11[np.ix_(zi, wi)],
            "D12": r * p.D12[zi, :], "D21": r * p.D21[:, wi]}


def _calligraphic(p, v, ch):
    A, B2, C2 = p.A, p.B2, p.C2
    X, Y, Ah, Bh, Ch, Dh = v["X"], v["Y"], v["Ah"], v["Bh"], v["Ch"], v["Dh"]
    Acal = cp.bmat([[A @ X + B2 @ Ch, A + B2 @ Dh @ C2], [Ah, Y @ A + Bh @ C2]])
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


def _lmis(p, v, h2, hi, gamma, eps):
    """Constraints and objective of the scaled problem."""
    n = p.n
    cons = [cp.bmat([[v["X"], np.eye(n)], [np.eye(n), v["Y"]]]) >> eps * np.eye(2 * n)]
    g = cp.Variable(nonneg=True) if gamma is None else gamma
    if hi is not None:
        Ac, Bc, Cc, Dc = _calligraphic(p, v, hi)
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
    KK = np.linalg.solve(left, mid) @ np.linalg.inv(right)
    return KK[:n, :n], KK[:n, n:], KK[n:, :n], KK[n:, n:]


def _project_d(Kn, h2):
    """Make D12 Dk D21 = 0 exact on the H2 channel (D11 = 0): the solver meets the equality
    only to its tolerance, and any residual feedthrough makes the recomputed H2 norm infinite."""
    if h2 is None or np.any(h2["D11"]):
        return Kn
    Ak, Bk, Ck, Dk = Kn
    P12 = np.linalg.pinv(h2["D12"]) @ h2["D12"]
    P21 = h2["D21"] @ np.linalg.pinv(h2["D21"])
    return Ak, Bk, Ck, Dk - P12 @ Dk @ P21


def _solve(p, h2, hi, gamma, eps, solver, gs, g_opt, bound=None, first=None):
    """One LMI solve; with ``bound`` (second pass: relative margin) keep [[X, I], [I, Y]]
    at least ``bound`` x the smallest eigenvalue of the first X, Y away from singular, within
    0.1 % of the first optimum."""
    # D11 = 0 and full-rank D12/D21: D12 Dh D21 = 0 forces Dh = 0 (fixed, better conditioned);
    # rank-deficient D12/D21 leave Dh free in their null spaces (constraint Dcal = 0 kept)
    zero_d = (h2 is not None and not np.any(h2["D11"])
              and np.linalg.matrix_rank(h2["D12"]) == h2["D12"].shape[1]
              and np.linalg.matrix_rank(h2["D21"]) == h2["D21"].shape[0])
    v = _variables(p, zero_d)
    cons, obj, g = _lmis(p, v, h2, hi, gamma, eps)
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
                prob.solve(solver=solver)
            except cp.SolverError:
                if solver != "CLARABEL":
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


def _acceptable(p, Kn, h2, hi, value, has_h2) -> bool:
    """The reconstructed controller is stabilizing and meets the LMI bounds (1 % slack)."""
    from .common import closed_loop, h2_norm, hinf_norm

    def norms(ch):
        q = PartitionedPlant(p.A, ch["B1"], p.B2, ch["C1"], p.C2, ch["D11"], ch["D12"],
                             ch["D21"], p.D22, [f"w.{i}" for i in range(ch["B1"].shape[1])],
                             p.u, [f"z.{i}" for i in range(ch["C1"].shape[0])], p.y)
        return closed_loop(q, Kn)

    if has_h2:
        if h2_norm(*norms(h2)) ** 2 > value * 1.01 + 1e-12:
            return False
        return hinf_norm(*norms(hi)) <= 1.0 + 1e-3
    return hinf_norm(*norms(hi)) <= value * 1.01


def minimal(plant: PartitionedPlant, tol: float = 1e-10) -> PartitionedPlant:
    """Balanced, minimal state coordinates of a stable plant (square-root balancing).

    Modes uncontrollable from [w u] or unobservable from [z y] (Hankel singular value below
    ``tol`` x the largest, e.g. the 100 Hz accelerometer filter states that feed no output) are
    removed: they are stable and change no closed-loop norm. Balanced coordinates give the
    LMIs well-scaled data. Unstable plants are returned unchanged (diagonal balancing is
    applied later by :func:`~aris_ctl.synthesis.common.normalize`).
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


def _io_scale(norm, p: PartitionedPlant) -> PartitionedPlant:
    """Scale u and y (absorbed in the controller) so that B2 and C2 are of the size of A.

    With cheap control or low sensor noise the orthonormal D12/D21 scaling makes B2, C2 and
    the controller variables huge; the LMIs need no normalized D12/D21.
    """
    a = max(float(np.linalg.norm(p.A, 2)), 1e-12)
    su = a / max(float(np.linalg.norm(p.B2, 2)), 1e-300)
    sy = a / max(float(np.linalg.norm(p.C2, 2)), 1e-300)
    su, sy = min(su, 1.0), min(sy, 1.0)
    norm.Tu = norm.Tu * su
    norm.Ty = norm.Ty * sy
    return p.with_blocks(B2=p.B2 * su, D12=p.D12 * su, C2=p.C2 * sy, D21=p.D21 * sy)


def _psd_factor(W: np.ndarray) -> np.ndarray:
    """L with L L' = W for a positive semi-definite W (eigenvalue factor)."""
    ev, V = np.linalg.eigh(0.5 * (W + W.T))
    return V * np.sqrt(np.clip(ev, 0.0, None))


def _scales(p: PartitionedPlant, has_h2: bool, gamma: float | None) -> tuple[float, float]:
    """(H2 channel scale, H-infinity channel optimum) from the Riccati methods, 1 if unknown."""
    from .h2 import h2syn
    from .hinf import hinf_gamma

    s2 = 1.0
    if has_h2:
        for sub in (p.subplant(*p.channel("h2")), p):  # the channel alone, else the full plant
            try:
                res = h2syn(sub, allow_unstable=True)
            except (SynthesisError, ValueError):
                continue
            norms = channel_norms(p, res.controller, mixed=True)
            if norms["h2_norm"] is not None and 0 < norms["h2_norm"] < np.inf:
                s2 = 1.0 / norms["h2_norm"]
                break
    try:
        g_opt = hinf_gamma(p.subplant(*p.channel("hinf")))
    except SynthesisError:
        g_opt = None
    return s2, g_opt


def _feasible_gamma(p: PartitionedPlant) -> float | None:
    """An achievable H-infinity-channel level when the channel alone violates the Riccati
    assumptions: its norm under the full-plant H-infinity and H2 controllers."""
    from .h2 import h2syn
    from .hinf import hinfsyn

    levels = []
    for method in (hinfsyn, h2syn):
        try:
            res = method(p, allow_unstable=True)
        except SynthesisError:
            continue
        norms = channel_norms(p, res.controller, mixed=True)
        if norms["closed_loop_stable"] and np.isfinite(norms["hinf_norm"]):
            levels.append(norms["hinf_norm"])
    return min(levels) if levels else None


def _lmi_gamma(p: PartitionedPlant, eps: float, solver: str) -> tuple[float | None, dict]:
    """An achievable H-infinity-channel level from the pure H-infinity LMI (minimize gamma)
    when the Riccati methods give none (rank-deficient D12/D21): the norm recomputed from the
    closed loop of the reconstructed controller, None if it fails or is unstable."""
    hi = _channel_blocks(p, "hinf", 1.0)
    try:
        Kn, _, _, _ = _lmi_design(p, None, hi, False, 1.0, None, eps, solver)
    except SynthesisError:
        return None, {}
    nr = channel_norms(p, Kn, mixed=True)
    if nr["closed_loop_stable"] and np.isfinite(nr["hinf_norm"]) and nr["hinf_norm"] > 0:
        return float(nr["hinf_norm"]), nr
    return None, {}


def _riccati_candidates(p: PartitionedPlant, has_h2: bool, gs: float) -> tuple[list, bool]:
    """Controllers from the Riccati methods that meet the bound, as (source, Kn, norms).

    * ``h2``: the unconstrained H2 optimum of the H2 channel. If it meets ``gs`` it *is* the
      mixed optimum (no controller has a lower H2 norm), reported by the second return value.
    * ``central``: H-infinity central (minimum-entropy) controllers of the H-infinity channel
      at levels g' >= gs; the largest level whose closed loop still meets gs is bisected (the
      central controller tends to the H2 optimum as g' grows, a classical H2/H-infinity
      trade-off, Mustafa & Glover 1990). Every norm is recomputed from the closed loop.
    """
    from .h2 import h2syn
    from .hinf import hinfsyn

    out = []

    def add(source, Kn):
        nr = channel_norms(p, Kn, mixed=True)
        if nr["closed_loop_stable"] and nr["hinf_norm"] <= gs * (1 + 1e-6):
            out.append((source, Kn, nr))
            return nr
        return nr if nr["closed_loop_stable"] else None

    if has_h2:
        try:
            res = h2syn(p.subplant(*p.channel("h2")), allow_unstable=True)
            Kh2 = tuple(np.asarray(m) for m in (res.controller.A, res.controller.B,
                                                res.controller.C, res.controller.D))
            nr = add("h2", Kh2)
            if out:
                return out, True
            if nr is not None:  # a lower bound of the mixed optimum (gamma inactive)
                out.append(("h2_lower_bound", None, nr))
        except (SynthesisError, ValueError, np.linalg.LinAlgError):
            pass
    sub = p.subplant(*p.channel("hinf"))

    def central(level):
        try:
            r = hinfsyn(sub, gamma=level, allow_unstable=True)
        except (SynthesisError, ValueError, np.linalg.LinAlgError):
            return None
        K = tuple(np.asarray(m) for m in (r.controller.A, r.controller.B, r.controller.C,
                                          r.controller.D))
        return add(f"central(g'={level:.6g})", K)

    nr = central(gs * (1 - 1e-4))
    if nr is None or not has_h2:
        return out, False
    lo, hi = np.log(gs), np.log(gs * 1e3)
    nr = central(np.exp(hi))
    if nr is not None and nr["hinf_norm"] <= gs * (1 + 1e-6):
        return out, False
    for _ in range(14):  # bisect the largest admissible level (log space)
        mid = 0.5 * (lo + hi)
        nr = central(np.exp(mid))
        if nr is not None and nr["hinf_norm"] <= gs * (1 + 1e-6):
            lo = mid
        else:
            hi = mid
        if hi - lo < 2e-3:
            break
    return out, False


def _lmi_conditioning(p: PartitionedPlant) -> float:
    """Largest eigenvalue of X Y at the H2 optimum of the H2 channel (basis invariant).

    At the unconstrained optimum the Scherer-Gahinet-Chilali variables are X = Yf + S and
    Y = Yf^-1 (Yf: filter Riccati solution, S: covariance of the state estimate), so
    lambda(XY) = 1 + lambda(S Yf^-1). Values of 1e10 and more (an almost noise-free
    estimate of states that move a lot, e.g. 1e-6 m position noise against metres of
    stator-following motion) make [[X, I], [I, Y]] too ill-conditioned for an interior-point
    solver in double precision: no basis or channel scaling changes this product.
    """
    from .h2 import h2_riccati

    try:
        q = normalize(p.subplant(*p.channel("h2")), what="mixed").plant
        sol = h2_riccati(q)
        S = sla.solve_continuous_lyapunov(q.A + q.B2 @ sol["F"], -sol["L"] @ sol["L"].T)
        ev = sla.eigh(_sym(S), _sym(sol["Y"]), eigvals_only=True)
        return float(1.0 + max(ev.max(), 0.0))
    except (SynthesisError, ValueError, np.linalg.LinAlgError):
        return np.inf


def _lmi_design(p, h2, hi, has_h2, gs, g_opt, eps, solver):
    """SGC LMI solve, reconstruction and up to three re-solves with a margin on [[X,I],[I,Y]]."""
    v, prob, g = _solve(p, h2, hi, None if not has_h2 else 0.998, eps, solver, gs, g_opt)
    Kn = None
    try:
        Kn = _project_d(_reconstruct(p, v), h2)
        ok = _acceptable(p, Kn, h2, hi, prob.value, has_h2)
    except (SynthesisError, np.linalg.LinAlgError):
        ok = False
    passes = 1
    for margin in (1e-3, 1e-4, 1e-2):
        if ok:
            break
        first = dict(v, _value=float(prob.value))
        passes += 1
        try:
            v2, prob2, g2 = _solve(p, h2, hi, None if not has_h2 else 0.998, eps, solver, gs,
                                   g_opt, bound=margin, first=first)
            Kn2 = _project_d(_reconstruct(p, v2), h2)
        except (SynthesisError, np.linalg.LinAlgError):
            continue
        if _acceptable(p, Kn2, h2, hi, prob.value * (1 + 1e-3), has_h2) or Kn is None:
            v, prob, g, Kn = v2, prob2, g2, Kn2
            ok = True
    if Kn is None:
        raise SynthesisError("mixed: could not reconstruct a controller from the LMI solution")
    return Kn, prob, g, passes


def lmi_mixedsyn(plant: PartitionedPlant, gamma: float | None = None,
                 allow_unstable: bool = False, cvx_solver: str = "CLARABEL", eps: float = 1e-7,
                 lmi: str = "auto", lmi_max_condition: float = 1e10, **_ignored):
    """Mixed H2/H-infinity controller by the SGC LMIs and Riccati candidates (``solver="lmi"``).

    Order of work (every norm is recomputed from the closed loop of the original plant):

    1. Normal form (loop shift, D12/D21 scaling), balanced minimal coordinates, u/y scaling.
    2. ``gamma`` below the optimum of the H-infinity channel: :class:`Infeasible`.
    3. If the unconstrained H2 optimum of the H2 channel (Riccati) meets gamma, it is the
       mixed optimum: returned (``info["source"] = "h2"``).
    4. Otherwise H-infinity central controllers at the largest admissible level (Riccati,
       feasible by construction) and the SGC LMIs (cvxpy/Clarabel) compete; the controller with
       the smallest verified H2 norm that meets gamma is returned. The LMIs are skipped (``lmi
       = "auto"``) when ``lambda_max(XY)`` at the H2 optimum exceeds ``lmi_max_condition``
       (see :func:`_lmi_conditioning`): the solver cannot resolve them there and would only
       burn time; ``lmi = "always"`` forces them, ``"never"`` skips them.

    Parameters
    ----------
    plant : PartitionedPlant
        With channel subsets ``h2_w/h2_z`` and ``hinf_w/hinf_z`` (all signals if not given).
        ``plant.meta["no_h2_channel"]`` true means: only the H-infinity channel (then gamma is
        minimized by the LMIs).
    gamma : float, optional
        H-infinity bound; default ``plant.meta["gamma"]`` or, if none, 1.1 x the H-infinity
        optimum of the H-infinity channel.
    allow_unstable : bool
    cvx_solver : str
        cvxpy solver (default Clarabel).
    eps : float
        Strictness margin of the LMIs (after scaling).
    lmi : {"auto", "always", "never"}
    lmi_max_condition : float

    Raises
    ------
    Infeasible
        gamma is below the optimum of the H-infinity channel (the smallest feasible gamma is
        attached) or no controller meeting gamma was found and the LMIs are infeasible.
    """
    t0 = time.perf_counter()
    solver = cvx_solver
    has_h2 = not plant.meta.get("no_h2_channel", False)
    gamma = gamma if gamma is not None else plant.meta.get("gamma")
    norm = _normalize_lmi(plant)
    red = minimal(norm.plant)
    if red is norm.plant:  # unstable plant: diagonal balancing only
        T = balance_states(red)
        Ti = np.diag(1.0 / np.diag(T))
        red = red.with_blocks(A=Ti @ red.A @ T, B1=Ti @ red.B1, B2=Ti @ red.B2,
                              C1=red.C1 @ T, C2=red.C2 @ T)
    norm.plant = _io_scale(norm, red)
    p = norm.plant
    s2, g_opt = _scales(p, has_h2, gamma)
    s2_known = s2 != 1.0
    lmi_norms = {}
    if gamma is not None and g_opt is not None and gamma < g_opt * (1 - 1e-4):
        raise Infeasible(f"mixed: gamma = {gamma:.6g} is infeasible; the smallest feasible "
                         f"gamma is {g_opt:.6g}", smallest_feasible_gamma=g_opt)
    if gamma is None:
        level = g_opt if g_opt is not None else _feasible_gamma(p)
        if level is None:
            level, lmi_norms = _lmi_gamma(p, eps, solver)
        if level is None:
            raise SynthesisError("mixed: no gamma given and none could be estimated")
        gamma = 1.1 * level if has_h2 else None
        g_ref = level
    else:
        g_ref = gamma
    gs = gamma if gamma is not None else g_ref
    if has_h2 and not s2_known:
        # no Riccati H2 optimum (rank-deficient D12/D21): scale the H2 channel by the H2 norm
        # of the pure H-infinity LMI controller (the common-Lyapunov LMIs are not invariant
        # under this scaling; an unscaled H2 channel can make them infeasible)
        if not lmi_norms:
            lmi_norms = _lmi_gamma(p, eps, solver)[1]
        h2n = lmi_norms.get("h2_norm")
        if h2n is not None and np.isfinite(h2n) and h2n > 0:
            s2 = 1.0 / h2n
    info = {"gamma_opt_hinf_channel": g_opt, "h2_scale": s2}
    cands, exact = _riccati_candidates(p, has_h2, gs) if has_h2 else ([], False)
    if exact:
        source, Kn, _ = cands[0]
        info.update(source=source, lmi_status="not needed: the H2 optimum meets gamma")
        return make_result(plant, norm.controller(Kn), "mixed", gs, t0,
                           allow_unstable=allow_unstable, mixed=True, info=info)
    bound = [c for c in cands if c[0] == "h2_lower_bound"]
    cands = [c for c in cands if c[0] != "h2_lower_bound"]
    if bound:
        info["h2_lower_bound"] = bound[0][2]["h2_norm"]
    cond = _lmi_conditioning(p) if has_h2 else 1.0
    info["lmi_xy_condition"] = cond
    run_lmi = lmi == "always" or (lmi == "auto" and (cond <= lmi_max_condition or not cands))
    g = None
    if run_lmi:
        h2 = _channel_blocks(p, "h2", s2) if has_h2 else None
        hi = _channel_blocks(p, "hinf", 1.0 / gs)
        try:
            Kn, prob, g, passes = _lmi_design(p, h2, hi, has_h2, gs, g_opt, eps, solver)
            info.update(lmi_status=prob.status, lmi_passes=passes,
                        lmi_objective=float(prob.value))
            if has_h2:
                nr = channel_norms(p, Kn, mixed=True)
                if nr["closed_loop_stable"] and nr["hinf_norm"] <= gs * (1 + 1e-6):
                    cands.append(("lmi", Kn, nr))
                else:
                    info["lmi_status"] += (f" (rejected: ||T||_inf = {nr['hinf_norm']:.6g}, "
                                           f"stable = {nr['closed_loop_stable']})")
            else:
                cands.append(("lmi", Kn, None))
        except Infeasible:
            if not cands:
                raise
            info["lmi_status"] = "infeasible (SGC common Lyapunov matrix)"
        except SynthesisError as exc:
            if not cands:
                raise
            info["lmi_status"] = f"failed: {exc}"
    else:
        info["lmi_status"] = (f"skipped: lambda_max(XY) at the H2 optimum is {cond:.3g} > "
                              f"{lmi_max_condition:.3g}")
    if not cands:
        raise SynthesisError(f"mixed: no controller meets gamma = {gs:.6g}")
    if has_h2:
        source, Kn, _ = min(cands, key=lambda c: c[2]["h2_norm"])
    else:
        source, Kn, _ = cands[0]
    info["source"] = source
    if has_h2:
        info["candidate_h2"] = {c[0]: float(c[2]["h2_norm"]) for c in cands}
    if bound and has_h2:
        best = min(c[2]["h2_norm"] for c in cands)
        info["h2_gap_to_lower_bound"] = best / info["h2_lower_bound"] - 1.0
    K = norm.controller(Kn)
    if has_h2:
        achieved = channel_norms(plant, K, mixed=True)["hinf_norm"]
        if not achieved <= gs * (1 + 1e-6):
            raise SynthesisError(f"mixed: the design is inaccurate: the controller gives "
                                 f"||T||_inf = {achieved:.6g} > gamma = {gs:.6g}")
        out_gamma = gs
    else:
        info["lmi_gamma"] = float(g.value * gs)
        out_gamma = info["lmi_gamma"]
    return make_result(plant, K, "mixed", out_gamma, t0, allow_unstable=allow_unstable,
                       mixed=True, info=info)


SOLVERS = ("auto", "youla", "lmi")
AUTO_YOULA_BUDGET = 10.0   # seconds of conic solves the auto mode grants the Youla path


def mixedsyn(plant: PartitionedPlant, gamma: float | None = None, solver: str = "auto",
             allow_unstable: bool = False, **options):
    """Mixed H2/H-infinity controller: minimize ||T_2||_2 subject to ||T_inf||_inf <= gamma.

    Parameters
    ----------
    plant : PartitionedPlant
        With the ``h2``/``hinf`` channel split (see :func:`lmi_mixedsyn`).
    gamma : float, optional
        The bound (default ``plant.meta["gamma"]`` or 1.1 x the channel optimum).
    solver : {"auto", "youla", "lmi"}
        ``youla``: :func:`aris_ctl.synthesis.youla.youlasyn` (convex in Q, exact H2 cost,
        verified exact H-infinity norm); ``lmi``: :func:`lmi_mixedsyn` (SGC LMIs where well
        conditioned, Riccati H2 / central H-infinity candidates); ``auto``: both, the verified
        result with the smaller H2 norm (the LMI path alone when the H2 optimum already meets
        gamma or there is no H2 channel; Youla is skipped where the H2 channel violates the
        Riccati assumptions, e.g. COMPleib's noise-free measurements, and given
        ``AUTO_YOULA_BUDGET`` seconds).
    **options
        Passed on (``lmi``, ``order``, ``pole``, ``cvx_solver``, ...).

    References
    ----------
    .. [1] S. P. Boyd, C. H. Barratt, "Linear controller design: limits of performance",
       Prentice Hall 1991.
    .. [2] C. Scherer, P. Gahinet, M. Chilali, IEEE TAC 42(7), 896-911, 1997.
    """
    from ..core.errors import ConfigError
    from .youla import youlasyn

    if solver not in SOLVERS:
        raise ConfigError("solver", f"unknown mixed solver; expected one of {SOLVERS}", solver)
    if solver == "youla":
        return _in_region(plant, youlasyn(plant, gamma=gamma, allow_unstable=allow_unstable,
                                          **options))
    return _in_region(plant, _mixed_auto(plant, gamma, solver, allow_unstable, options))


def _in_region(plant: PartitionedPlant, res):
    """The pole region of ``plant.meta`` checked on the returned closed loop (exit 3)."""
    from .common import closed_loop
    from .youla import check_region

    region = plant.meta.get("pole_region") or {}
    if any(v is not None for v in region.values()):
        poles = np.linalg.eigvals(closed_loop(plant, res.controller)[0])
        check_region(poles, region, f"mixed ({res.info.get('solver', 'lmi')})")
        res.info["pole_region"] = region
    return res


def _mixed_auto(plant, gamma, solver, allow_unstable, options):
    """The LMI path, and with ``auto`` the Youla path too: the better verified H2 norm."""
    from .youla import youlasyn

    base = lmi_mixedsyn(plant, gamma=gamma, allow_unstable=allow_unstable, **options)
    base.info.setdefault("solver", "lmi")
    if solver == "lmi" or base.h2_norm is None or base.info.get("source") == "h2":
        return base
    try:
        opts = {"time_budget": AUTO_YOULA_BUDGET, **options}
        alt = youlasyn(plant, gamma=base.gamma, allow_unstable=allow_unstable, **opts)
    except (ArisError, np.linalg.LinAlgError, ValueError, ArithmeticError,
            cp.error.SolverError) as exc:   # optional improvement: the LMI result stands
        base.info["youla_status"] = f"not used: {exc}"
        return base
    both = {"lmi": base.h2_norm, "youla": alt.h2_norm}
    best = alt if alt.h2_norm < base.h2_norm else base
    best.info.update(solver_h2=both, solver=best.info.get("solver", "youla"))
    if best is alt:
        best.info["lmi_path"] = {k: base.info.get(k) for k in ("source", "lmi_status",
                                                               "candidate_h2")}
    best.solve_seconds = base.solve_seconds + alt.solve_seconds
    return best


__all__ = ["mixedsyn", "lmi_mixedsyn", "SOLVERS", "AssumptionError"]
