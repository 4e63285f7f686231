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
* stop when the peak mu of an iterate does not improve on the best by more than
  ``improvement`` (relative), or after ``iterations`` K steps; the best iterate is returned.

Real parameters are treated as complex (a complex mu upper bound with D-scales only, no G
scalings): the iteration is conservative for real parameters. The result is verified by a
fresh mixed real/complex mu analysis of its closed loop (:func:`verify_mu`, D-G scalings of
:mod:`aris_ctl.analysis.mu`), independent of the iteration's scalings.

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

from ..analysis.mu import Blocks, osborne_scaling
from ..core.errors import SynthesisError
from ..design.plant import PartitionedPlant
from .common import SynthesisResult, closed_loop, make_result
from .hinf import hinfsyn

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
def _freqresp(mats: tuple[np.ndarray, ...], w: np.ndarray) -> np.ndarray:
    """Frequency response (out, in, len(w)) of (A, B, C, D)."""
    A, B, C, D = mats
    out = np.empty(D.shape + (len(w),), dtype=complex)
    eye = np.eye(A.shape[0])
    for k, wk in enumerate(w):
        out[:, :, k] = D + (C @ np.linalg.solve(1j * wk * eye - A, B) if A.size else 0)
    return out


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
    (:func:`aris_ctl.analysis.mu.osborne_scaling`) or the previous frequency's optimum,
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


# --------------------------------------------------------------------------- D fit
def _zpk_mag(theta: np.ndarray, w: np.ndarray, order: int) -> np.ndarray:
    """log |k prod (s + z_i) / (s + p_i)| at s = jw, z_i = exp(.), p_i = exp(.) > 0."""
    out = np.full(w.shape, theta[0])
    for i in range(order):
        out += 0.5 * (np.log(w ** 2 + np.exp(2 * theta[1 + i]))
                      - np.log(w ** 2 + np.exp(2 * theta[1 + order + i])))
    return out


def _own_fit(w: np.ndarray, d: np.ndarray, order: int, weight: np.ndarray) -> control.StateSpace:
    """Stable, minimum-phase fit of |d(jw)| by weighted least squares on log |.| (real poles
    and zeros, parametrized by their logarithms: stable and minimum phase by construction)."""
    from scipy.optimize import least_squares

    logd, sw = np.log(d), np.sqrt(weight)
    if order == 0:
        return control.ss([], [], [], [[float(np.exp(np.average(logd, weights=weight)))]])
    corners = np.log(np.geomspace(w[0], w[-1], order + 2)[1:-1])
    theta0 = np.concatenate([[np.mean(logd)], corners, corners + 1e-3])
    lo, hi = np.log(w[0]), np.log(w[-1])     # corners inside the grid: no slow, fast modes
    bounds = ([-np.inf] + [lo] * 2 * order, [np.inf] + [hi] * 2 * order)
    res = least_squares(lambda t: sw * (_zpk_mag(t, w, order) - logd), theta0, bounds=bounds)
    t = res.x
    zeros, poles = -np.exp(t[1:1 + order]), -np.exp(t[1 + order:])
    gain = np.exp(t[0])    # |k prod (s+z)/(s+p)| -> k at high frequency
    return control.ss(control.zpk(zeros, poles, gain))


def _slicot_fit(w: np.ndarray, d: np.ndarray, order: int) -> control.StateSpace | None:
    try:
        from slycot import sb10yd

        n, A, B, C, D = sb10yd(0, 1, len(w), d.astype(float), np.zeros_like(d), w, order, 0)
    except Exception:  # noqa: BLE001 - slycot missing or SB10YD failed: the own fit remains
        return None
    sys = control.ss(A[:n, :n], B[:n], C[:, :n], D) if n else control.ss([], [], [], D)
    return sys if _stable_minphase(sys, (w[0] / 3, 3 * w[-1])) else None


def _stable_minphase(sys: control.StateSpace, band: tuple[float, float]) -> bool:
    """Poles and zeros in the open left half plane with moduli in ``band`` (rad/s)."""
    D = float(np.asarray(sys.D).ravel()[0])
    if not np.isfinite(D) or abs(D) < 1e-12:
        return False
    if sys.nstates == 0:
        return True
    A, B, C = (np.asarray(m, float) for m in (sys.A, sys.B, sys.C))
    roots = np.concatenate([np.linalg.eigvals(A), np.linalg.eigvals(A - B @ C / D)])
    return bool(np.all(roots.real < 0) and np.all(np.abs(roots) >= band[0])
                and np.all(np.abs(roots) <= band[1]))


def fit_scaling(w: np.ndarray, d: np.ndarray, order: int,
                weight: np.ndarray | None = None) -> tuple[control.StateSpace, float]:
    """Stable, minimum-phase SISO D(s) with |D(jw)| ~ d (SB10YD or own fit, the better).

    Parameters
    ----------
    w : ndarray
        Frequencies (rad/s), increasing.
    d : ndarray
        Positive scalings at ``w``.
    order : int
    weight : ndarray, optional
        Relative importance of each frequency in (0, 1] (the iteration uses (mu / peak)^4:
        the fit matters where mu is near its peak); default 1.

    Returns
    -------
    (control.StateSpace, float)
        The fit and its largest weighted log10 magnitude error on the data.
    """
    weight = np.ones_like(d) if weight is None else np.asarray(weight, float)
    cands = [c for c in (_slicot_fit(w, d, order), _own_fit(w, d, order, weight))
             if c is not None]
    best, err = None, np.inf
    for c in cands:
        mag = np.abs(_freqresp((np.asarray(c.A), np.asarray(c.B), np.asarray(c.C),
                                np.asarray(c.D)), w)[0, 0])
        e = float(np.max(weight * np.abs(np.log10(mag / d))))
        if e < err:
            best, err = c, e
    if float(np.asarray(best.D).ravel()[0]) < 0:
        best = -best
    return best, err


def _inverse(sys: control.StateSpace) -> control.StateSpace:
    A, B, C, D = (np.atleast_2d(np.asarray(m, float)) for m in (sys.A, sys.B, sys.C, sys.D))
    Di = 1.0 / D[0, 0]
    if sys.nstates == 0:
        return control.ss([], [], [], [[Di]])
    return control.ss(A - B @ C * Di, B * Di, -C * Di, [[Di]])


def scaled_plant(plant: PartitionedPlant, st: MuStructure, fits: list) -> PartitionedPlant:
    """diag(D(s), I) P diag(D(s)^-1, I): each group's fit on its z and its inverse on its w."""
    left = [control.ss([], [], [], [[1.0]])] * (len(plant.z) + len(plant.y))
    right = [control.ss([], [], [], [[1.0]])] * (len(plant.w) + len(plant.u))
    for g, fit in zip(st.groups(), fits, strict=True):
        inv = _inverse(fit)
        for i in g:
            left[i], right[i] = fit, inv
    L, R = control.append(*left), control.append(*right)
    P = control.ss(plant.A, plant.B, plant.C, plant.D)
    S = L * P * R
    A, B, C, D = (np.asarray(m, float) for m in (S.A, S.B, S.C, S.D))
    nw, nz = len(plant.w), len(plant.z)
    return PartitionedPlant(A, B[:, :nw], B[:, nw:], C[:nz], C[nz:], D[:nz, :nw], D[:nz, nw:],
                            D[nz:, :nw], D[nz:, nw:], plant.w, plant.u, plant.z, plant.y,
                            meta=plant.meta)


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
    M = _freqresp(closed_loop(plant, K), w)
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
        initial D); without it the first K step is :func:`_first_step`.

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
    else:   # the first D-scales from a given controller, then a scaled K step
        mu, d = complex_mu(_freqresp(closed_loop(plant, start), w), st)
        plant, d = _prescaled(plant, st, d)
        K, g, mu, d, sec, err0, _ = _k_step_fallback(plant, st, w, mu, d, order, tol)
    out = DkResult(K, mu, f, [DkStep(g, float(mu.max()), K[0].shape[0],
                                     0.0 if start is None else err0, sec)], 0, d)
    for it in range(1, iterations):
        try:
            K, g, mu, d, sec, err, fits = _k_step_fallback(plant, st, w, mu, d, order, tol)
        except SynthesisError as exc:
            out.stop = f"K step {it} failed: {exc}"
            break
        out.steps.append(DkStep(g, float(mu.max()), K[0].shape[0], err, sec))
        if mu.max() < out.steps[out.best].mu_peak * (1 - improvement):
            out.controller, out.mu, out.best, out.scalings, out.fits = K, mu, it, d, fits
        else:
            out.stop = f"no improvement > {improvement:g} at step {it}"
            break
    return out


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
              budget: int = 40) -> tuple[np.ndarray, np.ndarray]:
    """Fresh mixed real/complex mu bounds of the closed loop (analysis D-G scalings).

    Independent of the iteration: the closed loop is recomputed from ``K`` and the plant, the
    real parameters stay real and the bound is :func:`aris_ctl.analysis.mu.mu_bounds`.

    Returns
    -------
    (upper, lower) : ndarray on ``f_hz``
    """
    from ..analysis.robustness import mu_bounds

    A, B, C, D = closed_loop(plant, K)
    n = st.n_delta + st.perf_size
    Bp = np.zeros((A.shape[0], n))
    Cp = np.zeros((n, A.shape[0]))
    Dp = np.zeros((n, n))
    Bp[:, :B.shape[1]], Cp[:C.shape[0]], Dp[:D.shape[0], :D.shape[1]] = B, C, D
    M = control.ss(A, Bp, Cp, Dp)
    upper, lower, _ = mu_bounds(M, st.mixed_blocks(), np.asarray(f_hz, float), budget)
    return upper, lower


def musyn(plant: PartitionedPlant, st: MuStructure, verify: bool = True,
          reduce_order: int | None = None, **options) -> SynthesisResult:
    """D-K iteration wrapped as a :class:`SynthesisResult` (``gamma``: the best K step's).

    With ``reduce_order`` below the controller's order the best iterate is reduced by
    balanced truncation (:func:`aris_ctl.digital.reduction.reduce_controller`) and everything
    after (stability, mu) is of the reduced controller. ``info`` holds the history (gamma,
    complex mu peak, order, fit error per step), the best iterate and, with ``verify``, the
    mixed real/complex mu bounds of :func:`verify_mu` on the same grid (for structures above
    16 channels the D-G bound at the ``VERIFY_BUDGET`` frequencies of largest Osborne bound
    and Osborne's elsewhere: valid, tight where the peak is).
    """
    t0 = time.perf_counter()
    dk = dksyn(plant, st, **options)
    K, mu = dk.controller, dk.mu
    info = {"dk_iterations": [s.__dict__ for s in dk.steps], "best_iteration": dk.best,
            "dk_stop": dk.stop,
            "mu_complex_peak_full_order": float(mu.max()),
            "note": "D-K on the complex mu upper bound (real parameters as complex), "
                    "D-scales only"}
    if reduce_order is not None and reduce_order < K[0].shape[0]:
        K = _reduced(plant, K, reduce_order)
        mu = complex_mu(_freqresp(closed_loop(plant, K), 2 * np.pi * dk.f_hz), st)[0]
        info["reduced_from"] = int(dk.controller[0].shape[0])
    info["mu_complex_peak"] = float(mu.max())
    if verify:
        small = st.n_delta + st.perf_size <= 16      # D-G everywhere when it is cheap
        upper, lower = verify_mu(plant, st, K, dk.f_hz,
                                 budget=len(dk.f_hz) if small else VERIFY_BUDGET)
        info.update(mu_verified_upper=float(upper.max()), mu_verified_lower=float(lower.max()),
                    mu_verified_hz=float(dk.f_hz[int(np.argmax(upper))]))
    return make_result(plant, K, "mu", dk.steps[dk.best].gamma, t0, info=info)


def _reduced(plant: PartitionedPlant, K: tuple, order: int) -> tuple:
    from ..digital.reduction import reduce_controller

    ks = control.ss(*K, inputs=[f"y{i}" for i in range(len(plant.y))],
                    outputs=[f"u{i}" for i in range(len(plant.u))])
    kr = reduce_controller(ks, order).controller
    return tuple(np.asarray(m, float) for m in (kr.A, kr.B, kr.C, kr.D))


# --------------------------------------------------------------------------- from a config
def mu_problem(config, spec=None) -> tuple[PartitionedPlant, MuStructure, object]:
    """The D-K problem of a config: design plant + uncertainty channels + performance block.

    The design model is the centre model of the config's ``uncertainty:`` LFT
    (:func:`~aris_ctl.models.uncertainty.uncertain_model`) with its ``w:delta*`` inputs and
    ``z:delta*`` outputs passed through the design weights unweighted (the LFT is already
    normalized to ||Delta|| <= 1); the performance channels are those of ``design.mu.
    performance`` (default every design w and z), their outputs times
    ``design.mu.performance_scale``.

    Returns
    -------
    (PartitionedPlant, MuStructure, UncertainModel)

    Raises
    ------
    ConfigError
        No ``uncertainty:`` section, or a performance prefix that matches nothing.
    """
    from ..config.sections.design import mu_design, parse_design
    from ..config.sections.uncertainty import parse_uncertainty
    from ..core.errors import ConfigError
    from ..design.generalized import _select, build_generalized_plant
    from ..design.uncertainty import uncertain_model
    from .common import _design_model

    spec = parse_design(getattr(config, "design", None)) if spec is None else spec
    unc = parse_uncertainty(config)
    if unc is None:
        raise ConfigError("uncertainty", "mu synthesis needs an uncertainty: section (the "
                          "ranges to be robust against)")
    um = uncertain_model(config, unc)
    model = _design_model(config, um.system, spec)
    full = build_generalized_plant(model, mu_design(spec), passthrough=("w:delta", "z:delta"))
    is_delta = lambda n: n.startswith(("w.delta", "z.delta"))  # noqa: E731
    wd = [n for n in full.w if is_delta(n)]
    zd = [n for n in full.z if is_delta(n)]
    perf = spec.mu.performance
    wp = _select([n for n in full.w if not is_delta(n)], perf.inputs)
    zp = _select([n for n in full.z if not is_delta(n)], perf.outputs)
    wp = [n for n in full.w if not is_delta(n)] if wp is None else wp
    zp = [n for n in full.z if not is_delta(n)] if zp is None else zp
    for key, names in (("inputs", wp), ("outputs", zp)):
        if not names:
            raise ConfigError(f"design.mu.performance.{key}", "no signal matches the prefixes",
                              getattr(perf, key))
    plant = full.subplant([full.w.index(n) for n in wd + wp], [full.z.index(n) for n in zd + zp])
    scale = np.concatenate([np.ones(len(zd)), np.full(len(zp), spec.mu.performance_scale)])
    blocks = [(size, kind) for _, size, kind in um.blocks]
    structure = {"blocks": [list(b) for b in blocks], "n_perf_z": len(zp), "n_perf_w": len(wp),
                 "names": [n for n, _, _ in um.blocks]}
    plant = plant.with_blocks(C1=scale[:, None] * plant.C1, D11=scale[:, None] * plant.D11,
                              D12=scale[:, None] * plant.D12,
                              meta={**full.meta, "config": getattr(config, "name", ""),
                                    "mu": spec.mu.model_dump(), "mu_structure": structure})
    return plant, MuStructure(blocks, len(zp), len(wp)), um


def musyn_from_plant(plant: PartitionedPlant, tol: float = 1e-3, start=None,
                     **_ignored) -> SynthesisResult:
    """:func:`musyn` on a plant of :func:`mu_problem`: structure and options from its ``meta``.

    Raises
    ------
    ConfigError
        The plant carries no block structure (not made by :func:`mu_problem`).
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
    return musyn(plant, st, reduce_order=o.reduce_order, iterations=o.iterations,
                 order=o.order, f_hz=f_hz, improvement=o.improvement,
                 tol=max(float(tol), 1e-3), start=start)


def nominal_start(config, spec=None):
    """The first D-scales' controller: the H2 design of the config's own ``design:`` weights
    on the centre model of the uncertainty ranges (None when that design fails)."""
    from ..config.sections.design import parse_design
    from ..config.sections.uncertainty import parse_uncertainty
    from ..design.generalized import build_generalized_plant
    from ..design.uncertainty import uncertain_model
    from .common import _design_model
    from .h2 import h2syn

    spec = parse_design(getattr(config, "design", None)) if spec is None else spec
    unc = parse_uncertainty(config)
    if unc is None:
        return None
    model = _design_model(config, uncertain_model(config, unc).system, spec)
    try:
        return h2syn(build_generalized_plant(model, spec)).controller
    except SynthesisError:
        return None
