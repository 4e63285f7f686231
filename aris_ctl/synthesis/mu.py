"""mu synthesis by D-K iteration (complex mu upper bound, D-scales only).

The problem is a generalized plant whose first ``n_delta`` inputs and outputs are the
uncertainty channels (``w:delta*`` / ``z:delta*``, block structure ``blocks``) and whose
remaining w -> z channels are the performance channels, closed by one full complex
performance block. Robust performance holds iff mu(F_l(P, K)(jw)) < 1 at every w for the
structure diag(Delta, Delta_p) (main loop theorem, Zhou-Doyle-Glover thm. 11.9).

D-K iteration (Doyle 1985; Zhou-Doyle-Glover ch. 11, Skogestad-Postlethwaite sec. 8.12,
mu-Tools ``dkit``):

* K step: our gamma-optimal :func:`~aris_ctl.synthesis.hinf.hinfsyn` on the D-scaled plant
  diag(D(s), I) P diag(D(s)^-1, I);
* D step: at each grid frequency the complex mu upper bound inf_D sigma_max(D M D^-1) of the
  closed loop on an all-complex structure (every real channel a 1 x 1 complex block, every
  complex block as is, the performance block padded to square, its scaling normalized to 1),
  minimized over log D by L-BFGS from Osborne's balancing (:func:`complex_mu`; convex), then
  each scaling d_i(w) is fitted by a stable, minimum-phase transfer function of order
  ``order`` (SLICOT SB10YD, or a weighted log-magnitude least squares fit of real poles and
  zeros; the better of the two where mu is near its peak), lower orders if the K step fails;
* the first D-scales come from a given controller (``start``: from a config, the H2 design
  of its weights) or from the best of plain H-infinity (D = I) and nominal designs; the
  LFT channels are first scaled by the geometric mean of those D-scales (:func:`_prescaled`);
* stop when the peak mu of a K step does not improve on the previous K step by more than
  ``improvement`` (relative), or after ``iterations`` steps; the best iterate is returned
  (a given start is iterate 0, so the result is never worse than the start).

Real parameters are treated as complex (a complex mu upper bound with D-scales only, no G
scalings): the iteration is conservative for real parameters. The result is verified by a
fresh mixed real/complex mu analysis of its closed loop (:func:`verify_mu`, D-G scalings of
:mod:`aris_ctl.synthesis.dscales`, shared with the robustness analysis), independent of the
iteration's scalings. :mod:`.mu_youla` (``design.mu.solver: dgq``) keeps the real parameters
real, with D-G scalings on the Youla parameter of the mixed design. The D fit and the
D-scaled plant are in :mod:`aris_ctl.synthesis.mu_fit`, the problem of a config
(:func:`aris_ctl.synthesis.problem.mu_problem`) in :mod:`aris_ctl.synthesis.problem`.

References
----------
.. [1] K. Zhou, J. C. Doyle, K. Glover, *Robust and Optimal Control*, Prentice Hall 1996,
   ch. 11 (structured singular value, main loop theorem, D-K iteration).
.. [2] S. Skogestad, I. Postlethwaite, *Multivariable Feedback Control*, 2nd ed., Wiley 2005,
   ch. 8 (robust performance, sec. 8.12 mu synthesis and DK iteration).
.. [3] G. J. Balas, J. C. Doyle, K. Glover, A. Packard, R. Smith, *mu-Analysis and Synthesis
   Toolbox (mu-Tools) User's Guide*, MUSYN / The MathWorks 1993 (``dkit``, ``fitmag``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import control
import numpy as np

from ..core.errors import SynthesisError
from ..core.lti import abcd
from ..design.plant import PartitionedPlant
from .dscales import Blocks, mu_bounds, osborne_scaling, refined_mu_bounds
from .hinf import hinfsyn
from .mu_fit import fit_scaling, freqresp, scaled_plant
from .result import SynthesisResult, close_loop_abcd, make_result

F_DEFAULT = (1e-3, 1e3, 40)    # Hz: first, last, number of the D-step grid
VERIFY_BUDGET = 12             # D-G frequencies of the verification (Osborne's at the rest)


# --------------------------------------------------------------------------- structure
@dataclass(frozen=True)
class MuStructure:
    """Uncertainty blocks of the first channels and the size of the performance block."""

    blocks: Blocks
    n_perf_z: int
    n_perf_w: int

    @property
    def n_delta(self) -> int:
        return int(sum(size for size, _ in self.blocks))

    @property
    def perf_size(self) -> int:
        return max(self.n_perf_z, self.n_perf_w)

    def complex_blocks(self) -> Blocks:
        """The D-K structure: real channels as 1 x 1 complex blocks, + the padded perf block."""
        out: Blocks = []
        for size, kind in self.blocks:
            out += [(1, "complex")] * size if kind == "real" else [(size, "complex")]
        return out + [(self.perf_size, "complex")]

    def mixed_blocks(self) -> Blocks:
        """The true structure (real scalars kept real) + the padded performance block."""
        return list(self.blocks) + [(self.perf_size, "complex")]

    def groups(self) -> list[list[int]]:
        """Uncertainty channel indices that share one D-scale (one per complex-structure block)."""
        out, i = [], 0
        for size, _ in self.complex_blocks()[:-1]:
            out.append(list(range(i, i + size)))
            i += size
        return out

    def pad(self, M: np.ndarray) -> np.ndarray:
        """M (n_delta + nz_p) x (n_delta + nw_p) -> square, zero rows/columns for the perf block."""
        n = self.n_delta + self.perf_size
        out = np.zeros((n, n) + M.shape[2:], dtype=M.dtype)
        out[:M.shape[0], :M.shape[1]] = M
        return out

    def check(self, plant: PartitionedPlant) -> None:
        nz, nw = self.n_delta + self.n_perf_z, self.n_delta + self.n_perf_w
        if len(plant.z) != nz or len(plant.w) != nw:
            raise SynthesisError(f"mu: the plant has {len(plant.w)} w and {len(plant.z)} z; "
                                 f"the structure needs {nw} and {nz} (uncertainty first)")


# --------------------------------------------------------------------------- D step
def _smax_grad(x: np.ndarray, M: np.ndarray, idx: np.ndarray, tau: float):
    """Soft maximum tau log sum exp(sigma_k / tau) of the singular values of D M D^-1,
    D = diag(exp(x[idx])), and its gradient: d sigma / d x_g = sigma sum_{i in g}
    (|u_i|^2 - |v_i|^2) for singular vectors u, v."""
    e = np.exp(x[idx])
    U, sv, Vh = np.linalg.svd((e[:, None] * M) / e[None, :])
    p = np.exp((sv - sv[0]) / tau)
    value = sv[0] + tau * np.log(p.sum())
    p /= p.sum()
    per = (np.abs(U) ** 2 - np.abs(Vh.conj().T) ** 2) @ (p * sv)
    grad = np.bincount(idx, weights=per, minlength=len(x))
    grad[-1] = 0.0                     # the performance block's scaling stays 1
    return value, grad


def _best_scaling(M: np.ndarray, idx: np.ndarray, x0: np.ndarray) -> tuple[float, np.ndarray]:
    """inf over D of sigma_max(D M D^-1) by L-BFGS on the soft maximum (convex in log d)."""
    from scipy.optimize import minimize

    sig = lambda x: np.linalg.svd((np.exp(x[idx])[:, None] * M)  # noqa: E731
                                  / np.exp(x[idx])[None, :], compute_uv=False)[0]
    best, x = sig(x0), x0
    for rel in (1e-2, 1e-3):
        res = minimize(_smax_grad, x, args=(M, idx, rel * best), jac=True, method="L-BFGS-B",
                       options={"maxiter": 200})
        value = sig(res.x)
        if value < best:
            best, x = value, res.x
    return float(best), x


def complex_mu(M: np.ndarray, st: MuStructure) -> tuple[np.ndarray, np.ndarray]:
    """Complex mu upper bound inf_D sigma_max(D M D^-1) (D-scales only), per frequency.

    Every channel of a block shares its scaling (real channels are their own 1 x 1 complex
    blocks); the bound is convex in log D, minimized from Osborne's balancing
    (:func:`aris_ctl.synthesis.dscales.osborne_scaling`) or the previous frequency's optimum,
    whichever is lower. Every D gives a valid upper bound.

    Parameters
    ----------
    M : ndarray (n_delta + nz_p, n_delta + nw_p, nf)
    st : MuStructure

    Returns
    -------
    mu : ndarray (nf,)
    d : ndarray (n_groups, nf)
        The scalings of the uncertainty groups, the performance block's scaled to 1.
    """
    blocks = st.complex_blocks()
    idx = np.repeat(np.arange(len(blocks)), [size for size, _ in blocks])
    starts = np.cumsum([0] + [size for size, _ in blocks])[:-1]
    nf = M.shape[2]
    mu, d = np.empty(nf), np.empty((len(blocks) - 1, nf))
    prev = None
    for k in range(nf):
        Mk = st.pad(M[:, :, k])
        x0 = np.log(osborne_scaling(Mk, blocks)[starts])
        x0 -= x0[-1]
        if prev is not None:
            sig = lambda x: np.linalg.svd((np.exp(x[idx])[:, None] * Mk)  # noqa: E731, B023
                                          / np.exp(x[idx])[None, :], compute_uv=False)[0]
            x0 = min((x0, prev), key=sig)
        mu[k], prev = _best_scaling(Mk, idx, x0)
        d[:, k] = np.exp(prev[:-1] - prev[-1])
    return mu, d


# --------------------------------------------------------------------------- iteration
@dataclass
class DkStep:
    """One K step: the gamma reached on the scaled plant and the mu of the closed loop."""

    gamma: float
    mu_peak: float
    order: int
    fit_error: float           # largest log10 error of the D fits used (0: unscaled)
    seconds: float


@dataclass
class DkResult:
    """The best iterate of :func:`dksyn` and the history."""

    controller: tuple
    mu: np.ndarray             # complex mu upper bound on the grid of the best iterate
    f_hz: np.ndarray
    steps: list[DkStep] = field(default_factory=list)
    best: int = 0
    scalings: np.ndarray | None = None
    fits: list = field(default_factory=list)
    stop: str = "iteration limit"


def _k_step(plant, st, fits, w, tol, start: str = "scaled"):
    """One K step, then the complex mu and D-scales of the unscaled closed loop.

    ``start``: ``scaled`` hinfsyn on the D-scaled plant (``fits``; none: D = I);
    ``nominal`` hinfsyn on the performance channels alone; ``h2`` the H2 optimum of the
    performance channels (a start only: the D-scales of a nominal design).
    """
    t0 = time.perf_counter()
    n = st.n_delta
    if start == "scaled":
        p = plant if not fits else scaled_plant(plant, st, fits)
    else:
        p = plant.subplant(list(range(n, len(plant.w))), list(range(n, len(plant.z))))
    if start == "h2":
        from .h2 import h2syn

        res = h2syn(p)
    else:
        res = hinfsyn(p, tol=tol)
    K = (res.controller.A, res.controller.B, res.controller.C, res.controller.D)
    M = freqresp(close_loop_abcd(plant, K), w)
    mu, d = complex_mu(M, st)
    gamma = res.gamma if res.gamma is not None else res.hinf_norm
    return K, gamma, mu, d, time.perf_counter() - t0


def _first_step(plant, st, w, tol):
    """Iterate 0: the lowest-mu of plain H-infinity on the whole plant (D = I), H-infinity
    and H2 on the performance channels alone (nominal designs: D = I is arbitrary when the
    LFT's channels are in physical units, and a nominal design gives the first D-scales)."""
    out = None
    for start in ("scaled", "nominal", "h2"):
        try:
            step = _k_step(plant, st, [], w, tol, start)
        except SynthesisError:
            continue
        if out is None or step[2].max() < out[2].max():
            out = step
    if out is None:
        raise SynthesisError("mu: no stabilizing controller for the first K step")
    return out


def dksyn(plant: PartitionedPlant, st: MuStructure, iterations: int = 6, order: int = 2,
          f_hz: np.ndarray | None = None, improvement: float = 0.01,
          tol: float = 1e-3, start=None) -> DkResult:
    """D-K iteration (module docstring): the best iterate by peak complex mu on the grid.

    Parameters
    ----------
    plant : PartitionedPlant
        Uncertainty channels first (in the order of ``st.blocks``), then performance.
    st : MuStructure
    iterations : int
        Largest number of K steps (the first is plain H-infinity: :func:`_first_step`).
    order : int
        Order of each D-scale fit.
    f_hz : ndarray, optional
        D-step grid in Hz (default 40 points, 1 mHz to 1 kHz).
    improvement : float
        Stop when the peak mu improves by no more than this fraction on the best.
    tol : float
        Relative gamma tolerance of each K step.
    start : controller, optional
        A stabilizing controller whose closed loop gives the first D-scales (mu-Tools'
        initial D) and which is iterate 0: the result is never worse than it; without it
        the first K step is :func:`_first_step`.

    Returns
    -------
    DkResult
    """
    st.check(plant)
    f = np.geomspace(*F_DEFAULT[:2], F_DEFAULT[2]) if f_hz is None else np.asarray(f_hz, float)
    w = 2 * np.pi * f
    if start is None:
        K, g, mu, d, sec = _first_step(plant, st, w, tol)
        plant, d = _prescaled(plant, st, d)
        out = DkResult(K, mu, f, [DkStep(g, float(mu.max()), K[0].shape[0], 0.0, sec)], 0, d)
    else:   # the start is iterate 0: D-K never returns a controller worse than it was given
        out, plant, d = _start_iterate(plant, st, start, w, f)
        mu = out.mu
    previous = None if start is not None else out.steps[0].mu_peak
    for it in range(1, iterations):
        try:
            K, g, mu, d, sec, err, fits = _k_step_fallback(plant, st, w, mu, d, order, tol)
        except SynthesisError as exc:
            out.stop = f"K step {it} failed: {exc}"
            break
        out.steps.append(DkStep(g, float(mu.max()), K[0].shape[0], err, sec))
        if mu.max() < out.steps[out.best].mu_peak:
            out.controller, out.mu, out.best, out.scalings, out.fits = K, mu, it, d, fits
        # stop when a K step does not improve on the previous K step (not on the start:
        # the first scaled steps from a good start can be worse and then converge below it)
        if previous is not None and not mu.max() < previous * (1 - improvement):
            out.stop = f"no improvement > {improvement:g} at step {it}"
            break
        previous = float(mu.max())
    return out


def _start_iterate(plant, st, start, w, f):
    """Iterate 0 from a given controller: its complex mu and D-scales on the grid (gamma: its
    peak complex mu, the level an ideally scaled K step would have to beat), the prescaled
    plant and the scalings left."""
    t0 = time.perf_counter()
    K = abcd(start)
    mu, d = complex_mu(freqresp(close_loop_abcd(plant, K), w), st)
    step = DkStep(float(mu.max()), float(mu.max()), K[0].shape[0], 0.0, time.perf_counter() - t0)
    scaled, d = _prescaled(plant, st, d)
    return DkResult(K, mu, f, [step], 0, d), scaled, d


def _k_step_fallback(plant, st, w, mu, d, order, tol):
    """A scaled K step with fits of ``order``, or of lower orders when hinfsyn fails on the
    scaled plant (Riccati solvers on ill-conditioned fits); the last error is raised."""
    for o in range(order, -1, -1):
        fits, err = _fits(w, mu, d, o)
        try:
            return (*_k_step(plant, st, fits, w, tol), err, fits)
        except SynthesisError as exc:
            last = exc
    raise last


def _prescaled(plant: PartitionedPlant, st: MuStructure, d: np.ndarray):
    """The plant with constant scalings (the geometric mean of each group's d over the grid)
    on its uncertainty channels, and the scalings left: the LFT's channels are in physical
    units and d can span decades, which the K step's rank tests and Riccati solvers dislike.
    mu, and so the iteration, does not change (constant D commutes with Delta)."""
    d0 = np.exp(np.mean(np.log(d), axis=1))
    fits = [control.ss([], [], [], [[float(v)]]) for v in d0]
    return scaled_plant(plant, st, fits), d / d0[:, None]


def _fits(w, mu, d, order):
    """Fits of every group's scalings, weighted by (mu / peak)^4; and the largest error."""
    weight = (mu / mu.max()) ** 4
    fitted = [fit_scaling(w, d[i], order, weight) for i in range(d.shape[0])]
    return [f for f, _ in fitted], max((e for _, e in fitted), default=0.0)


def verify_mu(plant: PartitionedPlant, st: MuStructure, K, f_hz: np.ndarray,
              budget: int = 40, refine: bool = False) -> tuple[np.ndarray, ...]:
    """Fresh mixed real/complex mu bounds of the closed loop (analysis D-G scalings).

    Independent of the iteration: the closed loop is recomputed from ``K`` and the plant, the
    real parameters stay real and the bound is :func:`aris_ctl.synthesis.dscales.mu_bounds`
    (the kernels of the robustness analysis).

    Returns
    -------
    (upper, lower) : ndarray on ``f_hz``; with ``refine`` (f, upper, lower) on ``f_hz`` plus
        the peak refined between its grid points (:func:`~.dscales.refined_mu_bounds`)
    """
    A, B, C, D = close_loop_abcd(plant, K)
    n = st.n_delta + st.perf_size
    Bp = np.zeros((A.shape[0], n))
    Cp = np.zeros((n, A.shape[0]))
    Dp = np.zeros((n, n))
    Bp[:, :B.shape[1]], Cp[:C.shape[0]], Dp[:D.shape[0], :D.shape[1]] = B, C, D
    M = control.ss(A, Bp, Cp, Dp)
    if refine:
        return refined_mu_bounds(M, st.mixed_blocks(), f_hz, budget)[:3]
    upper, lower, _ = mu_bounds(M, st.mixed_blocks(), np.asarray(f_hz, float), budget)
    return upper, lower


def musyn_structured(plant: PartitionedPlant, st: MuStructure, verify: bool = True,
          reduce_order: int | None = None, **options) -> SynthesisResult:
    """D-K iteration wrapped as a :class:`SynthesisResult` (``gamma``: the best K step's).

    With ``reduce_order`` below the controller's order the best iterate is reduced by
    balanced truncation (:func:`aris_ctl.synthesis.reduction.reduce_controller`) and everything
    after (stability, mu) is of the reduced controller. ``info`` holds the history (gamma,
    complex mu peak, order, fit error per step), the best iterate and, with ``verify``, the
    mixed real/complex mu bounds of :func:`verify_mu` on the same grid (for structures above
    16 channels the D-G bound at the ``VERIFY_BUDGET`` frequencies of largest Osborne bound
    and Osborne's elsewhere: valid, tight where the peak is).
    """
    t0 = time.perf_counter()
    dk = dksyn(plant, st, **options)
    K, mu = dk.controller, dk.mu
    info = {"mu_solver": "dk", "dk_iterations": [s.__dict__ for s in dk.steps],
            "best_iteration": dk.best,
            "dk_stop": dk.stop, "best_is_start": options.get("start") is not None and dk.best == 0,
            "mu_complex_peak_full_order": float(mu.max()),
            "note": "D-K on the complex mu upper bound (real parameters as complex), "
                    "D-scales only"}
    if reduce_order is not None and reduce_order < K[0].shape[0]:
        K = _reduced(plant, K, reduce_order)
        mu = complex_mu(freqresp(close_loop_abcd(plant, K), 2 * np.pi * dk.f_hz), st)[0]
        info["reduced_from"] = int(dk.controller[0].shape[0])
    info["mu_complex_peak"] = float(mu.max())
    if verify:
        small = st.n_delta + st.perf_size <= 16      # D-G everywhere when it is cheap
        f, upper, lower = verify_mu(plant, st, K, dk.f_hz, refine=True,
                                    budget=len(dk.f_hz) if small else VERIFY_BUDGET)
        info.update(mu_verified_upper=float(upper.max()), mu_verified_lower=float(lower.max()),
                    mu_verified_hz=float(f[int(np.argmax(upper))]))
    return make_result(plant, K, "mu", dk.steps[dk.best].gamma, t0, info=info)


def _reduced(plant: PartitionedPlant, K: tuple, order: int) -> tuple:
    from .reduction import reduce_controller

    full = control.ss(*K, inputs=[f"y{i}" for i in range(len(plant.y))],
                      outputs=[f"u{i}" for i in range(len(plant.u))])
    reduced = reduce_controller(full, order).controller
    return tuple(np.asarray(m, float) for m in (reduced.A, reduced.B, reduced.C, reduced.D))


def musyn(plant: PartitionedPlant, tol: float = 1e-3, start=None,
          **_ignored) -> SynthesisResult:
    """mu synthesis (:func:`musyn_structured`) on a plant of
    :func:`aris_ctl.synthesis.problem.mu_problem`: structure and options from its ``meta``.

    Raises
    ------
    ConfigError
        The plant carries no block structure (not made by ``mu_problem``).
    """
    from ..config.sections.design import MuOptions
    from ..core.errors import ConfigError

    meta = plant.meta or {}
    if "mu_structure" not in meta:
        raise ConfigError("--plant", "mu synthesis needs the uncertainty block structure: give "
                          "the CONFIG (or a plant file written by synthesize mu)")
    s = meta["mu_structure"]
    st = MuStructure([(int(n), str(k)) for n, k in s["blocks"]], int(s["n_perf_z"]),
                     int(s["n_perf_w"]))
    o = MuOptions.model_validate(meta.get("mu", {}))
    f_hz = np.geomspace(o.f_min, o.f_max, o.frequencies) / (2 * np.pi)
    return musyn_structured(plant, st, reduce_order=o.reduce_order, iterations=o.iterations,
                 order=o.order, f_hz=f_hz, improvement=o.improvement,
                 tol=max(float(tol), 1e-3), start=start)
