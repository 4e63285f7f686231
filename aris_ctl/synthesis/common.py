"""Shared machinery of every synthesis method.

* :class:`SynthesisResult`: the controller (u = K y, positive feedback) with its signal
  names and the closed-loop figures, always recomputed from the closed loop.
* :func:`closed_loop`, :func:`h2_norm`, :func:`hinf_norm`: closed-loop evaluation.
* :func:`normalize` / :class:`Normalization`: loop shifting of D22 and scaling of D12, D21 to
  orthonormal columns/rows (undone on the controller on the way out), state balancing.
* :func:`ric`: stabilizing Riccati solution from a Hamiltonian by ordered real Schur form.
* :func:`save_controller`, :func:`load_controller`, :func:`synthesize` (dispatcher).

References
----------
.. [1] J. C. Doyle, K. Glover, P. P. Khargonekar, B. A. Francis, "State-space solutions to
   standard H2 and H-infinity control problems", IEEE TAC 34(8), 831-847, 1989.
.. [2] M. G. Safonov, D. J. N. Limebeer, R. Y. Chiang, "Simplifying the H-infinity theory via
   loop-shifting, matrix-pencil and descriptor concepts", Int. J. Control 50(6), 1989.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import control
import numpy as np
import scipy.linalg as sla

from ..core.errors import AssumptionError, ConfigError, SynthesisError, UnstableDesign
from ..core.io import load_npz, named_statespace, save_npz
from ..core.signals import from_ct_list, to_ct_list
from ..design.plant import PartitionedPlant


# --------------------------------------------------------------------------- closed loop
def closed_loop(plant: PartitionedPlant, K) -> tuple[np.ndarray, ...]:
    """Closed loop w -> z of ``plant`` with ``u = K y`` (positive feedback).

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
    Ak, Bk, Ck, Dk = _abcd(K)
    p = plant
    nk = Ak.shape[0]
    nu = len(p.u)
    M = np.eye(nu) - Dk @ p.D22
    if np.linalg.cond(M) > 1e12:
        raise SynthesisError("the feedback loop is ill-posed: I - Dk D22 is singular")
    Mi = np.linalg.inv(M)
    # u = Fu [x; xk] + Gu w ;  y = Fy [x; xk] + Gy w
    Fu = Mi @ np.hstack([Dk @ p.C2, Ck])
    Gu = Mi @ Dk @ p.D21
    Fy = np.hstack([p.C2, np.zeros((len(p.y), nk))]) + p.D22 @ Fu
    Gy = p.D21 + p.D22 @ Gu
    Acl = np.block([[p.A, np.zeros((p.n, nk))], [np.zeros((nk, p.n)), Ak]])
    Acl = Acl + np.vstack([p.B2 @ Fu, Bk @ Fy])
    Bcl = np.vstack([p.B1 + p.B2 @ Gu, Bk @ Gy])
    Ccl = np.hstack([p.C1, np.zeros((len(p.z), nk))]) + p.D12 @ Fu
    Dcl = p.D11 + p.D12 @ Gu
    return Acl, Bcl, Ccl, Dcl


def _abcd(K) -> tuple[np.ndarray, ...]:
    if isinstance(K, control.StateSpace):
        mats = (K.A, K.B, K.C, K.D)
    else:
        mats = K
    Ak, Bk, Ck, Dk = (np.atleast_2d(np.asarray(m, dtype=float)) for m in mats)
    nk = Ak.shape[0] if Ak.size else 0
    Dk = Dk.reshape(Dk.shape)
    if nk == 0:
        Ak = np.zeros((0, 0))
        Bk = np.zeros((0, Dk.shape[1]))
        Ck = np.zeros((Dk.shape[0], 0))
    return Ak, Bk, Ck, Dk


def max_real_pole(A: np.ndarray) -> float:
    """Largest real part of the eigenvalues of ``A`` (-inf for an empty matrix)."""
    return float(np.max(np.linalg.eigvals(A).real)) if A.size else -np.inf


def is_stable(A: np.ndarray) -> bool:
    """Hurwitz test with a small scale-aware margin."""
    if not A.size:
        return True
    ev = np.linalg.eigvals(A)
    scale = max(1.0, float(np.max(np.abs(ev))))
    return bool(np.max(ev.real) < -1e-12 * scale)


def h2_norm(A, B, C, D) -> float:
    """H2 norm of a stable system (inf if unstable or D != 0)."""
    if np.abs(D).max(initial=0.0) > 1e-12 * max(1.0, np.abs(C).max(initial=0.0)):
        return np.inf
    if not is_stable(A):
        return np.inf
    if not A.size:
        return 0.0
    P = sla.solve_continuous_lyapunov(A, -B @ B.T)
    return float(np.sqrt(max(np.trace(C @ P @ C.T), 0.0)))


def hinf_norm(A, B, C, D, tol: float = 1e-10) -> float:
    """H-infinity norm (slycot AB13DD through python-control; inf if unstable)."""
    if not is_stable(A):
        return np.inf
    if not A.size or not B.size or not C.size:
        return float(np.linalg.norm(D, 2)) if D.size else 0.0
    sys = control.ss(A, B, C, D)
    return float(control.norm(sys, p="inf", tol=tol, print_warning=False))


def channel_norms(plant: PartitionedPlant, K, mixed: bool = False) -> dict:
    """Closed-loop norms; for ``mixed`` on the H2 and the H-infinity channel."""
    Acl, Bcl, Ccl, Dcl = closed_loop(plant, K)
    if mixed:
        w2, z2 = plant.channel("h2")
        wi, zi = plant.channel("hinf")
    else:
        w2 = wi = list(range(len(plant.w)))
        z2 = zi = list(range(len(plant.z)))
    has_h2 = not (mixed and plant.meta.get("no_h2_channel"))
    h2 = h2_norm(Acl, Bcl[:, w2], Ccl[z2, :], Dcl[np.ix_(z2, w2)]) if has_h2 else None
    hi = hinf_norm(Acl, Bcl[:, wi], Ccl[zi, :], Dcl[np.ix_(zi, wi)])
    return {"h2_norm": h2, "hinf_norm": hi, "max_real_pole": max_real_pole(Acl),
            "closed_loop_stable": is_stable(Acl)}


# --------------------------------------------------------------------------- result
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
        Closed-loop norms w -> z (mixed: of the H2 and H-infinity channels).
    gamma : float or None
        The H-infinity bound the method worked with (hinf: the gamma reached).
    """

    controller: control.StateSpace
    y_names: list[str]
    u_names: list[str]
    method: str
    h2_norm: float | None
    hinf_norm: float | None
    gamma: float | None
    closed_loop_stable: bool
    max_real_pole: float
    controller_order: int
    solve_seconds: float
    info: dict = field(default_factory=dict)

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
                **{k: (int(self.info[k]) if k == "best_iteration" else _f(self.info[k]))
                   for k in MU_KEYS if k in self.info}}


# the mu figures ``synthesize mu`` adds to the summary (aris_ctl.synthesis.mu.musyn)
MU_KEYS = ("mu_complex_peak", "mu_verified_upper", "mu_verified_lower", "best_iteration")


def _f(v):
    if v is None:
        return None
    v = float(v)
    return v if np.isfinite(v) else None if np.isnan(v) else (1e308 if v > 0 else -1e308)


def make_result(plant: PartitionedPlant, K: tuple, method: str, gamma: float | None,
                t0: float, allow_unstable: bool = False, mixed: bool = False,
                info: dict | None = None) -> SynthesisResult:
    """Wrap (Ak, Bk, Ck, Dk), recompute the closed loop and check its stability.

    Raises
    ------
    UnstableDesign
        The closed loop is unstable (unless ``allow_unstable``).
    """
    Ak, Bk, Ck, Dk = _abcd(K)
    if not all(np.all(np.isfinite(m)) for m in (Ak, Bk, Ck, Dk)):
        raise UnstableDesign(f"{method}: the controller has non-finite entries")
    sys = control.ss(Ak, Bk, Ck, Dk, inputs=to_ct_list(plant.y), outputs=to_ct_list(plant.u),
                     states=[f"xk{i}" for i in range(Ak.shape[0])])
    norms = channel_norms(plant, (Ak, Bk, Ck, Dk), mixed=mixed)
    seconds = time.perf_counter() - t0
    if not norms["closed_loop_stable"] and not allow_unstable:
        raise UnstableDesign(f"{method}: closed loop unstable (max real pole "
                             f"{norms['max_real_pole']:.4g}); no controller written")
    return SynthesisResult(sys, list(plant.y), list(plant.u), method, norms["h2_norm"],
                           norms["hinf_norm"], gamma, norms["closed_loop_stable"],
                           norms["max_real_pole"], Ak.shape[0], seconds, info or {})


# --------------------------------------------------------------------------- files
def save_controller(path: str | Path, result: SynthesisResult, meta: dict | None = None) -> None:
    """Write the controller .npz (A, B, C, D, input_names=y, output_names=u, meta JSON)."""
    import importlib.metadata as md

    versions = {}
    for pkg in ("aris-ctl", "control", "numpy", "scipy", "cvxpy", "slycot"):
        try:
            versions[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            pass
    K = result.controller
    payload = {**result.summary(), "versions": versions, **(meta or {})}
    save_npz(path, meta=payload, A=np.asarray(K.A).reshape(K.nstates, K.nstates),
             B=np.asarray(K.B).reshape(K.nstates, K.ninputs),
             C=np.asarray(K.C).reshape(K.noutputs, K.nstates), D=np.asarray(K.D),
             input_names=np.array(result.y_names), output_names=np.array(result.u_names))


def load_controller(path: str | Path) -> tuple[control.StateSpace, dict]:
    """Read a controller .npz; returns (named StateSpace u = K y, meta)."""
    data = load_npz(path, required=("A", "B", "C", "D", "input_names", "output_names"))
    sys = named_statespace(data, "controller")
    return sys, data["meta"]


# --------------------------------------------------------------------------- normalization
@dataclass
class Normalization:
    """A plant in normal form and the maps back to the original u, y and states.

    The normal form has D22 = 0, D12' D12 = I, D21 D21' = I and balanced states:
    x = T xt, u = Tu ut, yt = Ty (y - D22 u).
    """

    plant: PartitionedPlant
    T: np.ndarray
    Tu: np.ndarray
    Ty: np.ndarray
    D22: np.ndarray

    def controller(self, K) -> tuple[np.ndarray, ...]:
        """Controller of the normal form -> controller of the original plant (u = K y)."""
        Ak, Bk, Ck, Dk = _abcd(K)
        # scaling: u = Tu ut, yt = Ty y0 with y0 = y - D22 u
        Bk, Ck, Dk = Bk @ self.Ty, self.Tu @ Ck, self.Tu @ Dk @ self.Ty
        # loop shift: u = K0 (y - D22 u)
        M = np.eye(Dk.shape[0]) + Dk @ self.D22
        if np.linalg.cond(M) > 1e12:
            raise SynthesisError("cannot undo the D22 loop shift: I + Dk D22 is singular")
        Mi = np.linalg.inv(M)
        A2 = Ak - Bk @ self.D22 @ Mi @ Ck
        B2 = Bk @ (np.eye(Dk.shape[1]) - self.D22 @ Mi @ Dk)
        return A2, B2, Mi @ Ck, Mi @ Dk


def balance_states(p: PartitionedPlant) -> np.ndarray:
    """Diagonal state scaling T (x = T xt) that balances [[A, B], [C, 0]]."""
    n = p.n
    if n == 0:
        return np.zeros((0, 0))
    big = np.zeros((n + 1, n + 1))
    big[:n, :n] = np.abs(p.A)
    big[:n, n] = np.abs(p.B).max(axis=1) if p.B.size else 0.0
    big[n, :n] = np.abs(p.C).max(axis=0) if p.C.size else 0.0
    big[n, n] = 1.0
    _, (scale, _) = sla.matrix_balance(big, permute=False, separate=True)
    s = scale[:n] / scale[n]
    return np.diag(s)


def normalize(plant: PartitionedPlant, balance: bool = True,
              what: str = "synthesis") -> Normalization:
    """Loop-shift D22 away, scale D12/D21 to orthonormal columns/rows, balance the states.

    Raises
    ------
    AssumptionError
        D12 lacks full column rank or D21 full row rank (said in words).
    """
    p = plant
    U12, s12, V12t = np.linalg.svd(p.D12, full_matrices=False)
    U21, s21, V21t = np.linalg.svd(p.D21, full_matrices=False)
    nu, ny = len(p.u), len(p.y)
    r12, r21 = _rank(s12), _rank(s21)
    if r12 < nu:
        raise AssumptionError(f"{what}: D12 does not have full column rank (rank {r12} < "
                              f"nu = {nu}): some control input is not penalized in z (add a "
                              "weight on it)")
    if r21 < ny:
        raise AssumptionError(f"{what}: D21 does not have full row rank (rank {r21} < "
                              f"ny = {ny}): some measurement is noise-free (add sensor noise "
                              "on it)")
    Tu = V12t.T @ np.diag(1.0 / s12)          # u = Tu ut
    Ty = np.diag(1.0 / s21) @ U21.T           # yt = Ty y0
    q = p.with_blocks(B2=p.B2 @ Tu, C2=Ty @ p.C2, D12=p.D12 @ Tu, D21=Ty @ p.D21,
                      D22=np.zeros_like(p.D22))
    T = balance_states(q) if balance else np.eye(p.n)
    Ti = np.diag(1.0 / np.diag(T))
    q = q.with_blocks(A=Ti @ q.A @ T, B1=Ti @ q.B1, B2=Ti @ q.B2, C1=q.C1 @ T, C2=q.C2 @ T)
    return Normalization(q, T, Tu, Ty, p.D22.copy())


def _rank(s: np.ndarray) -> int:
    return int(np.sum(s > 1e-10 * max(1.0, float(s.max(initial=0.0)))))


def ric(H: np.ndarray, what: str = "Riccati") -> np.ndarray:
    """Stabilizing solution X = X2 X1^-1 of the Riccati equation of Hamiltonian ``H``.

    Raises
    ------
    SynthesisError
        ``H`` has eigenvalues on the imaginary axis (message contains 'imaginary axis') or
        X1 is singular (message contains 'singular').
    """
    n = H.shape[0] // 2
    d = _symplectic_scaling(H)
    Hs = H * np.concatenate([1.0 / d, d])[:, None] * np.concatenate([d, 1.0 / d])[None, :]
    eps = 1e-11 * max(1.0, float(np.abs(Hs).sum(axis=0).max()))
    T, Z, sdim = sla.schur(Hs, output="real", sort=lambda re, im: re < -eps)
    if sdim != n:
        raise SynthesisError(f"{what}: Hamiltonian has eigenvalues on the imaginary axis")
    X1, X2 = Z[:n, :n], Z[n:, :n]
    if np.linalg.cond(X1) > 1e12:
        raise SynthesisError(f"{what}: stable subspace is not complementary (X1 singular)")
    X = np.linalg.solve(X1.T, X2.T).T / d[:, None] / d[None, :]
    return 0.5 * (X + X.T)


def _symplectic_scaling(H: np.ndarray) -> np.ndarray:
    """d such that diag(1/d, d) H diag(d, 1/d) is balanced and still Hamiltonian."""
    n = H.shape[0] // 2
    _, (s, _) = sla.matrix_balance(np.abs(H), permute=False, separate=True)
    d = np.sqrt(s[:n] / s[n:])
    return np.clip(d, 1e-150, 1e150)


def hamiltonian(A, B, Q, R, S) -> np.ndarray:
    """Hamiltonian of A'X + XA + Q - (XB + S) R^-1 (B'X + S') = 0."""
    Ri = np.linalg.inv(R)
    Ah = A - B @ Ri @ S.T
    return np.block([[Ah, -B @ Ri @ B.T], [-(Q - S @ Ri @ S.T), -Ah.T]])


def pbh_fails(A, B) -> list[complex]:
    """Eigenvalues of A with Re >= 0 at which rank [A - lambda I, B] < n (PBH test)."""
    n = A.shape[0]
    bad = []
    scale = max(1.0, np.abs(A).max(initial=0.0), np.abs(B).max(initial=0.0))
    for lam in np.linalg.eigvals(A):
        if lam.real < -1e-9 * max(1.0, abs(lam)):
            continue
        s = np.linalg.svd(np.hstack([A - lam * np.eye(n), B]), compute_uv=False)
        if s[n - 1] < 1e-9 * scale:
            bad.append(complex(lam))
    return bad


def check_stabilizable(A, B, what: str, dual: bool = False) -> None:
    """Raise AssumptionError if (A, B) is not stabilizable ((C, A) detectable if ``dual``)."""
    bad = pbh_fails(A.T, B.T) if dual else pbh_fails(A, B)
    if bad:
        lam = ", ".join(f"{v.real:.3g}{v.imag:+.3g}j" for v in bad[:3])
        if dual:
            raise AssumptionError(f"{what}: (C2, A) is not detectable: the measurements y do "
                                  f"not see the mode(s) at s = {lam}")
        raise AssumptionError(f"{what}: (A, B2) is not stabilizable: the control inputs u "
                              f"cannot reach the mode(s) at s = {lam}")


# --------------------------------------------------------------------------- dispatcher
METHODS = ("h2", "lqg", "hinf", "mixed", "mixsyn", "mu")


def synthesize(method: str, plant: PartitionedPlant, **options) -> SynthesisResult:
    """Run one synthesis method on a generalized plant.

    Parameters
    ----------
    method : {"h2", "lqg", "hinf", "mixed", "mixsyn", "mu"}
        ``lqg`` solves the plant as an LQG problem (LQR and Kalman filter with cross terms);
        ``mixsyn`` expects a mixed-sensitivity plant (see
        :func:`aris_ctl.synthesis.mixsyn.mixsyn_plant`) and runs the H-infinity engine;
        ``mu`` expects a plant from :func:`aris_ctl.synthesis.mu.mu_problem` (its block
        structure and D-K options in ``meta``) and runs the D-K iteration.
    plant : PartitionedPlant
    **options
        Passed to the method (``gamma``, ``tol``, ``allow_unstable``, ...).
    """
    from . import h2, hinf, lqg, mixed, mixsyn, mu

    table = {"h2": h2.h2syn, "lqg": lqg.lqg_plant_syn, "hinf": hinf.hinfsyn,
             "mixed": mixed.mixedsyn, "mixsyn": mixsyn.mixsyn_from_plant,
             "mu": mu.musyn_from_plant}
    if method not in table:
        raise ConfigError("method", f"unknown synthesis method; expected one of {METHODS}",
                          method)
    return table[method](plant, **options)


__all__ = ["SynthesisResult", "closed_loop", "h2_norm", "hinf_norm", "channel_norms",
           "save_controller", "load_controller", "synthesize", "normalize", "ric",
           "from_ct_list", "METHODS"]


def synthesize_from_config(method: str, config, model, **options):
    """Synthesize from a loaded config and its physical model.

    ``lqg`` uses Hampton's formulation from ``design.lqg`` (state and current weights, noise
    intensities, :func:`aris_ctl.design.generalized.lqg_generalized_plant`); ``mu`` the design
    plant with the ``uncertainty:`` channels (:func:`aris_ctl.synthesis.mu.mu_problem`, its
    own model: the centre of the uncertainty ranges); every other method
    uses the weighted generalized plant of the ``design:`` section
    (:func:`aris_ctl.design.generalized.design_from_config`), except ``mixsyn`` with a
    ``design.mixsyn`` section: the mixed-sensitivity plant of the chosen model channels
    (:func:`aris_ctl.synthesis.mixsyn.mixsyn_from_config_plant`). ``mixed`` takes gamma from
    ``options`` or ``design.mixed.gamma``; ``hinf``/``mixsyn`` take ``tol`` from
    ``design.hinf.tolerance`` unless given.

    Returns
    -------
    tuple
        (SynthesisResult, PartitionedPlant): save the plant next to the controller with
        :func:`aris_ctl.design.plant.save_plant` (``K.plant.npz``).
    """
    from ..config.sections.design import parse_design

    spec = parse_design(getattr(config, "design", None))
    plant = _config_plant(method, config, model, spec)
    if method in ("hinf", "mixsyn", "mu"):
        options.setdefault("tol", spec.hinf.tolerance)
    if method == "mu" and spec.mu.start == "h2":
        from .mu import nominal_start

        options.setdefault("start", nominal_start(config, spec))
    if options.get("gamma") is None:
        options.pop("gamma", None)
    result = synthesize(method, plant, **options)
    if spec.rolloff is not None and method != "mixsyn":
        from ..design.implementation import with_output_filter

        result.controller = with_output_filter(result.controller, spec.rolloff.tf())
        result.controller_order = result.controller.nstates
        result.info["rolloff"] = "controller = rolloff filter x design controller"
    return result, plant


def _config_plant(method: str, config, model, spec) -> PartitionedPlant:
    """The generalized plant ``method`` designs on (see :func:`synthesize_from_config`)."""
    from ..design.generalized import design_from_config, lqg_generalized_plant

    if method == "mu":
        from .mu import mu_problem

        return mu_problem(config, spec)[0]
    model = _design_model(config, model, spec)
    if method == "lqg":
        return lqg_generalized_plant(model, spec)
    if method == "mixsyn" and spec.mixsyn is not None:
        from .mixsyn import mixsyn_from_config_plant

        return mixsyn_from_config_plant(model, spec.mixsyn, getattr(config, "name", ""))
    return design_from_config(config, model)


def _design_model(config, model, spec):
    """The model the design sees: + implementation lag and roll-off filter on the coils.

    The roll-off filter is part of the design plant (so the synthesis accounts for its phase)
    and of the controller that is returned; the implementation lag (delay + T/2 of the
    ``controller:`` section) only of the design plant: the flight loop supplies it.
    """
    from ..design.implementation import delayed_model, filtered_model, implementation_lag

    if spec.implementation_delay:
        from ..config.sections.controller import parse_controller

        model = delayed_model(model, implementation_lag(parse_controller(config)))
    if spec.rolloff is not None:
        model = filtered_model(model, spec.rolloff.tf(), "rolloff")
    return model
