"""The result of every synthesis method and the closed-loop figures it carries.

* :func:`close_loop_abcd`: the lower LFT of a generalized plant and a controller
  (:func:`aris_ctl.core.lti.lower_lft`), :func:`channel_norms`: its norms.
* :class:`SynthesisResult`: the controller (u = K y, positive feedback) with its signal names
  and the closed-loop figures, always recomputed from the closed loop (:func:`make_result`).

References
----------
.. [1] J. C. Doyle, K. Glover, P. P. Khargonekar, B. A. Francis, "State-space solutions to
   standard H2 and H-infinity control problems", IEEE TAC 34(8), 831-847, 1989.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import control
import numpy as np

from ..core.errors import SynthesisError, UnstableDesign
from ..core.lti import abcd, h2_and_poles, hinf_norm, lower_lft, stable_eigenvalues
from ..core.signals import to_ct_list
from ..design.plant import PartitionedPlant


def close_loop_abcd(plant: PartitionedPlant, K) -> tuple[np.ndarray, ...]:
    """Close ``u = K y`` (positive feedback) on a generalized plant: the w -> z matrices.

    The same operation as :func:`aris_ctl.analysis.closed_loop.close_loop` (which closes the
    physical loop by signal name and returns a StateSpace), on a PartitionedPlant.

    Parameters
    ----------
    plant : PartitionedPlant
    K : control.StateSpace or tuple (Ak, Bk, Ck, Dk)

    Returns
    -------
    tuple of ndarray
        (Acl, Bcl, Ccl, Dcl).

    Raises
    ------
    SynthesisError
        The loop is ill-posed (I - Dk D22 singular).
    """
    p = plant
    try:
        loop = lower_lft(p.A, p.B1, p.B2, p.C1, p.C2, p.D11, p.D12, p.D21, p.D22, K,
                         max_cond=1e12)
    except np.linalg.LinAlgError:
        raise SynthesisError("the feedback loop is ill-posed: I - Dk D22 is singular") from None
    return loop.abcd()


def channel_norms(plant: PartitionedPlant, K, mixed: bool = False, hinf: bool = True) -> dict:
    """Closed-loop norms; for ``mixed`` on the H2 and the H-infinity channel.

    Stability, the largest real pole and the H2 norm come from one real Schur form of the
    closed-loop A (:func:`~aris_ctl.core.lti.h2_and_poles`); the H-infinity norm (slycot
    AB13DD) only with ``hinf`` (else ``hinf_norm`` is None: see :func:`channel_hinf`).
    """
    Acl, Bcl, Ccl, Dcl = close_loop_abcd(plant, K)
    has_h2 = not (mixed and plant.meta.get("no_h2_channel"))
    if mixed:
        w2, z2, wi, zi = _channels(plant, mixed)
        h2_map = (Acl, Bcl[:, w2], Ccl[z2, :], Dcl[np.ix_(z2, w2)])
        hinf_map = (Acl, Bcl[:, wi], Ccl[zi, :], Dcl[np.ix_(zi, wi)])
    else:   # both channels are all of w -> z
        h2_map = hinf_map = (Acl, Bcl, Ccl, Dcl)
    h2, ev = h2_and_poles(*h2_map)
    stable = stable_eigenvalues(ev)
    hinf = hinf_norm(*hinf_map, stable=stable, eigenvalues=ev) if hinf else None
    return {"h2_norm": h2 if has_h2 else None, "hinf_norm": hinf,
            "max_real_pole": float(np.max(ev.real)) if ev.size else -np.inf,
            "closed_loop_stable": stable}


def channel_hinf(plant: PartitionedPlant, K, mixed: bool = False) -> float:
    """The closed-loop H-infinity norm of :func:`channel_norms` alone."""
    Acl, Bcl, Ccl, Dcl = close_loop_abcd(plant, K)
    _, _, wi, zi = _channels(plant, mixed)
    return hinf_norm(Acl, Bcl[:, wi], Ccl[zi, :], Dcl[np.ix_(zi, wi)])


def _channels(plant: PartitionedPlant, mixed: bool) -> tuple[list[int], ...]:
    """(w2, z2, wi, zi): the H2 and the H-infinity channel (mixed) or all w, z twice."""
    if mixed:
        return (*plant.channel("h2"), *plant.channel("hinf"))
    w, z = list(range(len(plant.w))), list(range(len(plant.z)))
    return w, z, w, z


@dataclass
class SynthesisResult:
    """A controller and the closed-loop figures recomputed from the closed loop.

    Attributes
    ----------
    controller : control.StateSpace
        u = K y (positive feedback); inputs are the y names, outputs the u names (colon form).
    y_names, u_names : list of str
        Dotted names of the controller inputs/outputs.
    h2_norm, hinf_norm : float or None
        Closed-loop norms w -> z (mixed: of the H2 and H-infinity channels). For the methods
        that do not need it (h2, lqg) ``hinf_norm`` is computed on first access, from the
        design plant and controller of the synthesis (:func:`channel_hinf`), then cached.
    gamma : float or None
        The H-infinity bound the method worked with (hinf: the gamma reached).
    """

    controller: control.StateSpace
    y_names: list[str]
    u_names: list[str]
    method: str
    h2_norm: float | None
    _hinf_norm: float | None
    gamma: float | None
    closed_loop_stable: bool
    max_real_pole: float
    controller_order: int
    solve_seconds: float
    info: dict = field(default_factory=dict)
    plant: PartitionedPlant | None = field(default=None, repr=False)
    # (plant, (Ak, Bk, Ck, Dk), mixed) of a hinf_norm still to compute, or None
    _hinf_source: tuple | None = field(default=None, repr=False, compare=False)

    @property
    def hinf_norm(self) -> float | None:
        """Closed-loop H-infinity norm (computed on first access if the method did not)."""
        if self._hinf_source is not None:
            plant, K, mixed = self._hinf_source
            self._hinf_norm = channel_hinf(plant, K, mixed=mixed)
            self._hinf_source = None
        return self._hinf_norm

    @hinf_norm.setter
    def hinf_norm(self, value: float | None) -> None:
        self._hinf_norm, self._hinf_source = value, None

    @property
    def K(self) -> control.StateSpace:
        """The controller (u = K y, positive feedback): python-control's name for it."""
        return self.controller

    @property
    def CL(self) -> control.StateSpace:
        """The closed loop w -> z of the design plant with this controller, named."""
        if self.plant is None:
            raise AttributeError("CL: this result carries no plant")
        Acl, Bcl, Ccl, Dcl = close_loop_abcd(self.plant, self.controller)
        return control.ss(Acl, Bcl, Ccl, Dcl, inputs=to_ct_list(self.plant.w),
                          outputs=to_ct_list(self.plant.z))

    @property
    def gamma_history(self) -> list[tuple[float, bool]]:
        """Every gamma the method tested and whether it was feasible (hinf, mixsyn)."""
        return list(self.info.get("gamma_history", []))

    def __repr__(self) -> str:
        def num(v):
            return "-" if v is None else f"{v:.6g}"
        return (f"<SynthesisResult {self.method}: controller of order {self.controller_order} "
                f"({len(self.y_names)} y -> {len(self.u_names)} u), H2 {num(self.h2_norm)}, "
                f"Hinf {num(self.hinf_norm)}, gamma {num(self.gamma)}, closed loop "
                f"{'stable' if self.closed_loop_stable else 'UNSTABLE'} (max real pole "
                f"{self.max_real_pole:.4g}), {self.solve_seconds:.3g} s>")

    def _repr_html_(self) -> str:
        import html

        rows = "".join(f"<tr><td>{html.escape(str(k))}</td><td>{html.escape(str(v))}</td></tr>"
                       for k, v in self.summary().items())
        return f"<table><caption>SynthesisResult ({self.method})</caption>{rows}</table>"

    def summary(self) -> dict:
        """The JSON summary the CLI prints (``meets_requirements`` when judged on a config)."""
        verdict = self.info.get("verdict")
        extra = {} if verdict is None else {
            "meets_requirements": bool(verdict["meets_requirements"]),
            "failed_requirements": [ln.split(":")[0].removeprefix("FAIL ")
                                    for ln in verdict["failures"]]}
        return {**extra, "method": self.method, "h2_norm": _f(self.h2_norm),
                "hinf_norm": _f(self.hinf_norm), "gamma": _f(self.gamma),
                "closed_loop_stable": bool(self.closed_loop_stable),
                "max_real_pole": _f(self.max_real_pole),
                "controller_order": int(self.controller_order),
                "solve_seconds": float(self.solve_seconds),
                **{k: _mu_value(k, self.info[k]) for k in MU_KEYS if k in self.info}}


# the mu figures ``synthesize mu`` adds to the summary (aris_ctl.synthesis.mu.musyn); "dk_stop"
# says why the iteration ended, "best_is_start" that no K step improved on the start; the dgq
# solver's (aris_ctl.synthesis.mu_youla): robust-performance / robust-stability mu of the
# result and of its start (the mixed design), the nominal H2 price (relative)
MU_KEYS = ("mu_complex_peak", "mu_verified_upper", "mu_verified_lower", "best_iteration",
           "best_is_start", "dk_stop", "mu_solver", "mu_rp", "mu_rp_start", "mu_rs", "mu_rs_start",
           "h2_start", "h2_price")


def _mu_value(key: str, value):
    if key == "mu_solver":
        return str(value)
    if key == "best_iteration":
        return int(value)
    if key == "best_is_start":
        return bool(value)
    return str(value) if key == "dk_stop" else _f(value)


def _f(v):
    if v is None:
        return None
    v = float(v)
    return v if np.isfinite(v) else None if np.isnan(v) else (1e308 if v > 0 else -1e308)


def make_result(plant: PartitionedPlant, K: tuple, method: str, gamma: float | None,
                t0: float, allow_unstable: bool = False, mixed: bool = False,
                info: dict | None = None, norms: dict | None = None) -> SynthesisResult:
    """Wrap (Ak, Bk, Ck, Dk), recompute the closed loop and check its stability.

    Every method gets the closed-loop stability and H2 norm here; the H-infinity norm is
    computed on first access for the methods in :data:`LAZY_HINF`, here for the others.
    ``norms``: the caller's :func:`channel_norms` of ``plant`` closed with this same ``K``
    (with ``mixed`` as here and the H-infinity norm), not recomputed: hinf verifies each
    controller it builds that way.

    Raises
    ------
    UnstableDesign
        The closed loop is unstable (unless ``allow_unstable``).
    """
    Ak, Bk, Ck, Dk = abcd(K)
    if not all(np.all(np.isfinite(m)) for m in (Ak, Bk, Ck, Dk)):
        raise UnstableDesign(f"{method}: the controller has non-finite entries")
    sys = control.ss(Ak, Bk, Ck, Dk, inputs=to_ct_list(plant.y), outputs=to_ct_list(plant.u),
                     states=[f"xk{i}" for i in range(Ak.shape[0])])
    eager = method not in LAZY_HINF
    if norms is None:
        norms = channel_norms(plant, (Ak, Bk, Ck, Dk), mixed=mixed, hinf=eager)
    seconds = time.perf_counter() - t0
    if not norms["closed_loop_stable"] and not allow_unstable:
        raise UnstableDesign(f"{method}: closed loop unstable (max real pole "
                             f"{norms['max_real_pole']:.4g}); no controller written")
    return SynthesisResult(sys, list(plant.y), list(plant.u), method, norms["h2_norm"],
                           norms["hinf_norm"], gamma, norms["closed_loop_stable"],
                           norms["max_real_pole"], Ak.shape[0], seconds, info or {}, plant,
                           None if eager else (plant, (Ak, Bk, Ck, Dk), mixed))


# the methods whose design does not need the closed-loop H-infinity norm: it is computed on
# first access of SynthesisResult.hinf_norm (hinf, mixed, mixsyn, mu compute it eagerly)
LAZY_HINF = frozenset({"h2", "lqg"})
