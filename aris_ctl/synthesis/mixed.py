"""Mixed H2/H-infinity synthesis by LMIs (full-order output feedback).

Minimize ||T_{z2 w2}||_2 subject to ||T_{zi wi}||_inf < gamma. This module is the method
front (:func:`mixedsyn`), the Riccati candidates and the choice between candidates; the
Scherer, Gahinet and Chilali (1997) LMIs (change of variables, solve, reconstruction) are in
:mod:`aris_ctl.synthesis.mixed_lmi`.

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
(:func:`~aris_ctl.synthesis.normalize.normalize`); the H2 channel is scaled by the unconstrained H2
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
from dataclasses import dataclass, field

import numpy as np

from ..core.errors import ArisError, AssumptionError, Infeasible, SynthesisError
from ..core.lazy import cvxpy as cp
from ..design.plant import PartitionedPlant
from .mixed_lmi import channel_blocks, lmi_conditioning, lmi_design, lmi_gamma, lmi_normal_form
from .mixed_riccati import feasible_gamma, riccati_candidates, scales
from .normalize import Normalization
from .region import in_region, loop_violations
from .result import channel_norms, make_result


@dataclass
class MixedProblem:
    """The mixed problem in the coordinates of the LMIs, and what is known about it.

    ``level`` is the H-infinity bound the channels are scaled by (the given or default gamma;
    with no H2 channel and no gamma, the estimated achievable level); ``h2_scale`` scales the
    H2 channel (1 / the H2 norm of a reference design; 1 when none is known).
    """

    plant: PartitionedPlant              # as given: the final norms are recomputed on it
    normalization: Normalization         # normalization.plant: the LMI coordinates
    has_h2: bool
    level: float
    g_opt: float | None                  # the H-infinity channel's optimum (Riccati)
    h2_scale: float
    solver: str
    eps: float
    info: dict = field(default_factory=dict)
    # the verified pure H-infinity LMI controller that gave ``level`` (no gamma, no Riccati
    # level), in LMI coordinates: the no-H2 design falls back on it
    level_controller: tuple | None = None
    bounded: bool = False   # the SGC LMI solves get a bounded effort (mixed_lmi.BOUNDED_MAX_ITER)

    @property
    def p(self) -> PartitionedPlant:
        return self.normalization.plant


def _mixed_problem(plant: PartitionedPlant, gamma: float | None, solver: str,
                   eps: float) -> MixedProblem:
    """Phases 1-2 of :func:`lmi_mixedsyn`: LMI coordinates, the bound and the channel scales.

    Raises
    ------
    Infeasible
        ``gamma`` is below the optimum of the H-infinity channel.
    """
    has_h2 = not plant.meta.get("no_h2_channel", False)
    gamma = gamma if gamma is not None else plant.meta.get("gamma")
    normalization = lmi_normal_form(plant)
    p = normalization.plant
    s2, g_opt = scales(p, has_h2, gamma)
    lmi_norms, level_controller = {}, None
    if gamma is not None and g_opt is not None and gamma < g_opt * (1 - 1e-4):
        raise Infeasible(f"mixed: gamma = {gamma:.6g} is infeasible; the smallest feasible "
                         f"gamma is {g_opt:.6g}", smallest_feasible_gamma=g_opt)
    level = gamma
    if gamma is None:
        level = g_opt if g_opt is not None else feasible_gamma(p)
        if level is None:
            level, lmi_norms, level_controller = lmi_gamma(p, eps, solver)
        if level is None:
            raise SynthesisError("mixed: no gamma given and none could be estimated")
        if has_h2:
            level = 1.1 * level
    if has_h2 and s2 is None:
        # no Riccati H2 optimum (rank-deficient D12/D21): scale the H2 channel by the H2 norm
        # of the pure H-infinity LMI controller (the common-Lyapunov LMIs are not invariant
        # under this scaling; an unscaled H2 channel can make them infeasible)
        if not lmi_norms:
            lmi_norms = lmi_gamma(p, eps, solver)[1]
        h2n = lmi_norms.get("h2_norm")
        if h2n is not None and np.isfinite(h2n) and h2n > 0:
            s2 = 1.0 / h2n
    s2 = 1.0 if s2 is None else s2
    return MixedProblem(plant, normalization, has_h2, level, g_opt, s2, solver, eps,
                        {"gamma_opt_hinf_channel": g_opt, "h2_scale": s2},
                        None if has_h2 else level_controller)


def _lmi_candidate(prob: MixedProblem, cands: list, lmi: str, lmi_max_condition: float):
    """Phase 4: the SGC LMI controller joins ``cands`` (when run and verified); returns the
    LMI's gamma variable (None when the LMIs did not run).

    Raises
    ------
    Infeasible, SynthesisError
        The LMIs fail and there is no other candidate.
    """
    p, gs, info = prob.p, prob.level, prob.info
    region = prob.plant.meta.get("pole_region")
    if lmi == "never":
        info["lmi_status"] = "not run (lmi = 'never')"
        return None
    cond = lmi_conditioning(p) if prob.has_h2 else 1.0
    info["lmi_xy_condition"] = cond
    conditioned = cond <= lmi_max_condition
    if lmi == "auto" and not cands and cond == np.inf and p.n > AUTO_LMI_MAX_STATES:
        raise SynthesisError("mixed: no Riccati candidate meets gamma and the SGC LMIs cannot "
                             "be resolved on this plant (the filter Riccati solution is "
                             "numerically singular: lambda_max(XY) unbounded); use the youla "
                             "or auto solver")
    if not (lmi == "always" or (lmi == "auto" and (conditioned or not cands))
            or (lmi == "conditioned" and conditioned)):
        info["lmi_status"] = (f"skipped: lambda_max(XY) at the H2 optimum is {cond:.3g} > "
                              f"{lmi_max_condition:.3g}")
        return None
    h2 = channel_blocks(p, "h2", prob.h2_scale) if prob.has_h2 else None
    hinf_blocks = channel_blocks(p, "hinf", 1.0 / gs)
    g = None
    try:
        K, solved, g, passes = lmi_design(p, h2, hinf_blocks, prob.has_h2, gs, prob.g_opt, prob.eps,
                                          prob.solver, region=region, bounded=prob.bounded)
        info.update(lmi_status=solved.status, lmi_passes=passes,
                    lmi_objective=float(solved.value))
        outside = loop_violations(p, K, region)
        if outside:   # the region's LMIs held to the solver's tolerance only
            info["lmi_status"] += f" (rejected: pole outside the region, {outside[0]})"
        elif prob.has_h2:
            nr = channel_norms(p, K, mixed=True)
            if nr["closed_loop_stable"] and nr["hinf_norm"] <= gs * (1 + 1e-6):
                cands.append(("lmi", K, nr))
            else:
                info["lmi_status"] += (f" (rejected: ||T||_inf = {nr['hinf_norm']:.6g}, "
                                       f"stable = {nr['closed_loop_stable']})")
        elif channel_norms(p, K, mixed=True)["closed_loop_stable"]:
            cands.append(("lmi", K, None))
        elif prob.level_controller is not None:   # the re-solve at the level lost stability
            info["lmi_status"] += " (unstable; the level's LMI controller is kept)"
            cands.append(("lmi_level", prob.level_controller, None))
        else:
            cands.append(("lmi", K, None))      # rejected, as unstable, by make_result
    except Infeasible:
        if not cands and prob.level_controller is None:
            raise
        info["lmi_status"] = "infeasible (SGC common Lyapunov matrix)"
    except SynthesisError as exc:
        if not cands and prob.level_controller is None:
            raise
        info["lmi_status"] = f"failed: {exc}"
    if not cands and prob.level_controller is not None:
        cands.append(("lmi_level", prob.level_controller, None))
    return g


def _chosen(prob: MixedProblem, cands: list, g, t0: float, allow_unstable: bool):
    """Phase 5: the candidate with the smallest verified H2 norm (no H2 channel: the LMI's),
    its H-infinity bound checked on the plant as given."""
    gs, info = prob.level, prob.info
    if not cands:
        raise SynthesisError(f"mixed: no controller meets gamma = {gs:.6g}")
    if prob.has_h2:
        source, K, _ = min(cands, key=lambda c: c[2]["h2_norm"])
    else:
        source, K, _ = cands[0]
    info["source"] = source
    if prob.has_h2:
        info["candidate_h2"] = {c[0]: float(c[2]["h2_norm"]) for c in cands}
        if "h2_lower_bound" in info:
            best = min(c[2]["h2_norm"] for c in cands)
            info["h2_gap_to_lower_bound"] = best / info["h2_lower_bound"] - 1.0
    K = prob.normalization.controller(K)
    if prob.has_h2:
        achieved = channel_norms(prob.plant, K, mixed=True)["hinf_norm"]
        if not achieved <= gs * (1 + 1e-6):
            raise SynthesisError(f"mixed: the design is inaccurate: the controller gives "
                                 f"||T||_inf = {achieved:.6g} > gamma = {gs:.6g}")
        out_gamma = gs
    elif source == "lmi_level":
        out_gamma = channel_norms(prob.plant, K, mixed=True)["hinf_norm"]
        info["lmi_gamma"] = float(out_gamma)
    else:   # the LMI's bound holds to the solver's tolerance only: never below the achieved
        info["lmi_gamma"] = float(g.value * gs)
        out_gamma = max(info["lmi_gamma"],
                        channel_norms(prob.plant, K, mixed=True)["hinf_norm"])
    return make_result(prob.plant, K, "mixed", out_gamma, t0, allow_unstable=allow_unstable,
                       mixed=True, info=info)


def lmi_mixedsyn(plant: PartitionedPlant, gamma: float | None = None,
                 allow_unstable: bool = False, cvx_solver: str = "CLARABEL", eps: float = 1e-7,
                 lmi: str = "auto", lmi_max_condition: float = 1e10, bounded_lmi: bool = False,
                 **_ignored):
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
       (see :func:`aris_ctl.synthesis.mixed_lmi.lmi_conditioning`): the solver cannot resolve
       them there and would only burn time -- unless there is no other candidate;
       ``"conditioned"`` skips them there even then (the auto mode, whose Youla path covers
       that case), ``lmi = "always"`` forces them, ``"never"`` skips them.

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
    lmi : {"auto", "conditioned", "always", "never"}
    lmi_max_condition : float
    bounded_lmi : bool
        At most ``mixed_lmi.BOUNDED_MAX_ITER`` Clarabel iterations per SGC solve, no
        regularized retry, no SCS fallback (the auto mode: Youla covers the plant, and a
        failing LMI chain cost minutes on random 20-24-state plants).

    Raises
    ------
    Infeasible
        gamma is below the optimum of the H-infinity channel (the smallest feasible gamma is
        attached) or no controller meeting gamma was found and the LMIs are infeasible.
    """
    t0 = time.perf_counter()
    prob = _mixed_problem(plant, gamma, cvx_solver, eps)
    prob.bounded = bounded_lmi
    cands, exact = (riccati_candidates(prob.p, True, prob.level,
                                        plant.meta.get("pole_region")) if prob.has_h2
                    else ([], False))
    if exact:   # phase 3: the H2 optimum meets gamma
        source, K, _ = cands[0]
        prob.info.update(source=source, lmi_status="not needed: the H2 optimum meets gamma")
        return make_result(plant, prob.normalization.controller(K), "mixed", prob.level, t0,
                           allow_unstable=allow_unstable, mixed=True, info=prob.info)
    bound = [c for c in cands if c[0] == "h2_lower_bound"]
    cands = [c for c in cands if c[0] != "h2_lower_bound"]
    if bound:
        prob.info["h2_lower_bound"] = bound[0][2]["h2_norm"]
    g = _lmi_candidate(prob, cands, lmi, lmi_max_condition)
    return _chosen(prob, cands, g, t0, allow_unstable)


SOLVERS = ("auto", "youla", "lmi")
# the work auto grants the Youla path: cutting-plane rounds, no LMI fallback -- a budget of
# work, not of seconds, so that the design (its basis order, hence the controller order) is
# the same on every machine (ARIS at 0.9 x the h2 design's channel norm: 261 rounds, 8 s)
AUTO_YOULA_ROUNDS = 600
# the Youla solve of auto (a budget of work, no slow LMI fallback); dgq mu starts from it
AUTO_YOULA_OPTIONS = {"max_rounds": AUTO_YOULA_ROUNDS, "lmi_fallback": False}
AUTO_LMI_MAX_STATES = 10   # largest plant on which auto runs the SGC LMIs beside Youla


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
        ``AUTO_YOULA_ROUNDS`` cutting-plane rounds without the LMI fallback).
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
        return in_region(plant, youlasyn(plant, gamma=gamma, allow_unstable=allow_unstable,
                                         **options))
    return in_region(plant, _mixed_auto(plant, gamma, solver, allow_unstable, options))


def _mixed_auto(plant, gamma, solver, allow_unstable, options):
    """The LMI path, and with ``auto`` the Youla path too: the better verified H2 norm.

    ``auto`` runs the SGC LMIs only where they are well conditioned (``lmi="conditioned"``):
    on the design plants they are not, and forcing them costs tens of minutes and GBs (ARIS
    at an active gamma) where Youla takes seconds. They are forced only as a last resort,
    when the LMI path found nothing else and Youla does not apply (the H2 channel violates
    the Riccati assumptions) or fails on a plant of at most ``AUTO_LMI_MAX_STATES`` states;
    above that, Youla's reason is raised (e.g. the nominal loop's pole outside the region).
    """
    if solver == "lmi":
        base = lmi_mixedsyn(plant, gamma=gamma, allow_unstable=allow_unstable, **options)
        base.info.setdefault("solver", "lmi")
        return base
    base, why = None, None
    try:
        youla = _youla_applies(plant)
        # where Youla applies the SGC LMIs are an optional improvement: bounded, and not run
        # above AUTO_LMI_MAX_STATES (random plants: they cost 0.4 / 1.8 / 4.0 s at 6 / 12 /
        # 16 states and lost to Youla each time; at 20-24 every Clarabel solve failed after
        # 5-13 s; on COMPleib and Scherer Ex. 7 Youla won wherever both solved)
        lmi = "never" if youla and plant.n > AUTO_LMI_MAX_STATES else "conditioned"
        base = lmi_mixedsyn(plant, gamma=gamma, allow_unstable=allow_unstable,
                            **{"lmi": lmi, "bounded_lmi": youla, **options})
        base.info.setdefault("solver", "lmi")
        if lmi == "never" and "lmi" not in options:
            base.info["lmi_status"] = (f"not run: Youla applies and the plant has {plant.n} > "
                                       f"{AUTO_LMI_MAX_STATES} states")
    except Infeasible as exc:
        if exc.smallest_feasible_gamma is not None:   # below the H-infinity optimum
            raise
        why = exc
    except SynthesisError as exc:
        why = exc
    if base is not None and (base.h2_norm is None or base.info.get("source") == "h2"):
        return base
    alt, youla_why = _youla_or_none(plant, base.gamma if base is not None else gamma,
                                    allow_unstable, options, base)
    if alt is None:
        if base is not None:
            return base
        if youla_why is not None and plant.n > AUTO_LMI_MAX_STATES:
            # Youla applies and refused (e.g. the nominal loop has a pole outside the region):
            # its reason stands; forcing the SGC LMIs on such a plant is what auto avoids (the
            # MIM design plant with a 0.9 damping region: > 2 GB and killed after 90 s)
            raise youla_why
        return _forced_lmi(plant, gamma, allow_unstable, options, why)
    if base is None:
        alt.info["lmi_path"] = {"status": f"no candidate: {why}"}
        return alt
    both = {"lmi": base.h2_norm, "youla": alt.h2_norm}
    best = alt if alt.h2_norm < base.h2_norm else base
    best.info.update(solver_h2=both, solver=best.info.get("solver", "youla"))
    if best is alt:
        best.info["lmi_path"] = {k: base.info.get(k) for k in ("source", "lmi_status",
                                                               "candidate_h2")}
    best.solve_seconds = base.solve_seconds + alt.solve_seconds
    return best


def _youla_applies(plant) -> bool:
    """The H2 channel meets the Youla path's assumptions (D11 = 0, D12/D21 full rank): then
    the SGC LMIs are an optional improvement and get a bounded effort; otherwise they are the
    only path and get the full one (retries, SCS)."""
    from .youla_basis import h2_normal_form

    try:
        h2_normal_form(plant)
    except AssumptionError:
        return False
    return True


def _youla_or_none(plant, gamma, allow_unstable, options, base):
    """(The Youla design, None), or (None, the reason) where it does not apply or fails (the
    reason also recorded in ``base.info``); the reason is None where Youla's assumptions do
    not hold (the LMI path is then the only one)."""
    from .youla import youlasyn

    try:
        opts = {**AUTO_YOULA_OPTIONS, **options}
        return youlasyn(plant, gamma=gamma, allow_unstable=allow_unstable, **opts), None
    except (ArisError, np.linalg.LinAlgError, ValueError, ArithmeticError,
            cp.error.SolverError) as exc:   # optional improvement: the LMI result stands
        if base is not None:
            base.info["youla_status"] = f"not used: {exc}"
        return None, (None if isinstance(exc, AssumptionError) else exc)


def _forced_lmi(plant, gamma, allow_unstable, options, why):
    """The LMI path with the SGC LMIs run even where ill conditioned (nothing else found)."""
    res = lmi_mixedsyn(plant, gamma=gamma, allow_unstable=allow_unstable,
                       **{**options, "lmi": options.get("lmi", "auto")})
    res.info.setdefault("solver", "lmi")
    res.info["conditioned_lmi_path"] = f"no candidate: {why}"
    return res


__all__ = ["mixedsyn", "lmi_mixedsyn", "SOLVERS", "AssumptionError"]
