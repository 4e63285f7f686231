"""Structured singular value bounds (D and D-G scalings) for real repeated scalars and full
complex blocks.

The block structure is a list of (size, kind) with kind ``real`` (delta I_size, delta real)
or ``complex`` (a full size x size complex block).

Upper bound (Fan, Tits & Doyle 1991 [1]; Young, Newlin & Doyle 1995 [2]): at one frequency,
mu(M) <= beta if there are D = blkdiag(D_k) > 0 commuting with Delta (a full Hermitian block
per real repeated scalar, d_k I per complex block) and G = blkdiag(G_k) Hermitian (real
blocks only) with

    M^H D M + j (G M - M^H G) - beta^2 D <= 0.                                   (DG)

Two bounds of (DG) are here: sigma_max(S M S^-1) with Osborne's scalings S (cheap, valid
for the same structure since S commutes with Delta) and :func:`dg_bound`, D and G optimized
locally (every iterate a valid bound); :func:`mu_bounds` uses the local one where Osborne's
could raise the peak. The LMI form of (DG), global but slow, is
:func:`aris_ctl.analysis.mu.dg_lmi_bound`. These kernels live in the synthesis layer because
the D-K iteration (:mod:`aris_ctl.synthesis.mu`) scales with them and verifies its result
with :func:`mu_bounds`; the robustness analysis (:mod:`aris_ctl.analysis.robustness`) uses
the same functions.

Lower bound: a perturbation Delta with det(I - M Delta) = 0 gives mu >= 1/||Delta||. For the
complex blocks alone, Delta = v u^H / sigma_1 at each frequency (exact for one full block);
for the real parameters, the smallest destabilizing scaling k of a direction v (closed loop
F_u(M(s), k diag(v)) with a pole on the imaginary axis), bisected on the closed-loop
eigenvalues (:func:`aris_ctl.analysis.robustness.destabilizing_scale`).

Frequencies are a grid: the peak is that of the grid. Real mu can be discontinuous in
frequency, so the analysis adds the crossing frequency of every destabilizing set it finds.

References
----------
.. [1] M. K. H. Fan, A. L. Tits, J. C. Doyle, "Robustness in the presence of mixed parametric
   uncertainty and unmodeled dynamics", IEEE TAC 36(1), 1991.
.. [2] P. M. Young, M. P. Newlin, J. C. Doyle, "Computing bounds for the mixed mu problem",
   Int. J. Robust Nonlinear Control 5, 1995.
.. [3] S. Skogestad, I. Postlethwaite, *Multivariable Feedback Control*, 2nd ed., 2005,
   ch. 8 (the spinning satellite, Example 3.12 / 8.x).
"""

from __future__ import annotations

import control as ct
import numpy as np

Blocks = list[tuple[int, str]]


def _offsets(blocks: Blocks) -> list[slice]:
    out, i = [], 0
    for size, _ in blocks:
        out.append(slice(i, i + size))
        i += size
    return out


def _scaling_groups(blocks: Blocks) -> list[slice]:
    """Index groups that may carry their own positive scalar in D.

    D must commute with Delta: a full complex block allows d I (one group); a real repeated
    scalar delta I_r allows any D_r > 0, so each of its channels is a group of its own.
    """
    groups, i = [], 0
    for size, kind in blocks:
        if kind == "real":
            groups += [slice(i + k, i + k + 1) for k in range(size)]
        else:
            groups.append(slice(i, i + size))
        i += size
    return groups


def osborne_scaling(M: np.ndarray, blocks: Blocks, sweeps: int = 40) -> np.ndarray:
    """Positive diagonal d (constant on each scaling group) balancing |M| (Osborne)."""
    groups = _scaling_groups(blocks)
    A2 = np.abs(M) ** 2
    # block sums of |M_ij|^2 between groups: balancing works on this small matrix
    S = np.array([[A2[gi, gj].sum() for gj in groups] for gi in groups])
    np.fill_diagonal(S, 0.0)
    s = np.ones(len(groups))
    for _ in range(sweeps):
        for k in range(len(groups)):
            col = np.dot(S[:, k], s ** 2)
            row = np.dot(S[k, :], 1.0 / s ** 2)
            if col > 0 and row > 0:
                s[k] = (col / row) ** 0.25   # minimizes s^2 row + col / s^2
    d = np.empty(M.shape[0])
    for k, g in enumerate(groups):
        d[g] = s[k]
    return d


def osborne_bound(M: np.ndarray, blocks: Blocks) -> float:
    """sigma_max(S M S^-1) with the Osborne scaling S (commutes with Delta): mu <= it."""
    d = osborne_scaling(M, blocks)
    return float(np.linalg.svd((d[:, None] * M) / d[None, :], compute_uv=False)[0])


class _Scalings:
    """(T, G_hat) of the D-G bound packed in one real vector.

    Per real block a full real T_k (D_k = T_k' T_k) and a full real P_k with
    G_hat_k = (P_k + P_k')/2 + j (P_k - P_k')/2 (Hermitian); per complex block log s_k
    (T = s_k I, G = 0).
    """

    def __init__(self, blocks: Blocks, d0: np.ndarray):
        self.blocks, self.n = blocks, int(sum(size for size, _ in blocks))
        parts, i = [], 0
        for size, kind in blocks:
            if kind == "real":
                parts += [np.diag(d0[i:i + size]).ravel(), np.zeros(size * size)]
            else:
                parts.append([np.log(d0[i])])
            i += size
        self.z0 = np.concatenate(parts)

    def unpack(self, z):
        T = np.zeros((self.n, self.n))
        G = np.zeros((self.n, self.n), complex)
        i = k = 0
        for size, kind in self.blocks:
            sl = slice(i, i + size)
            if kind == "real":
                T[sl, sl] = z[k:k + size * size].reshape(size, size)
                P = z[k + size * size:k + 2 * size * size].reshape(size, size)
                G[sl, sl] = 0.5 * (P + P.T) + 0.5j * (P - P.T)
                k += 2 * size * size
            else:
                T[sl, sl] = np.exp(z[k]) * np.eye(size)
                k += 1
            i += size
        return T, G

    def pack(self, T: np.ndarray, G: np.ndarray) -> np.ndarray:
        """The packed vector of (T, G_hat) (:meth:`unpack`'s inverse; T with the blocks'
        structure, s_k > 0 per complex block)."""
        parts, i = [], 0
        for size, kind in self.blocks:
            sl = slice(i, i + size)
            if kind == "real":
                parts += [T[sl, sl].ravel(), (G[sl, sl].real + G[sl, sl].imag).ravel()]
            else:
                parts.append([np.log(T[i, i])])
            i += size
        return np.concatenate(parts)

    def pack_grad(self, gT: np.ndarray, gS: np.ndarray, gK: np.ndarray) -> np.ndarray:
        out, i = [], 0
        for size, kind in self.blocks:
            sl = slice(i, i + size)
            if kind == "real":
                out += [gT[sl, sl].ravel(),
                        (0.5 * (gS[sl, sl] + gS[sl, sl].T)
                         + 0.5 * (gK[sl, sl] - gK[sl, sl].T)).ravel()]
            else:
                out.append([np.trace(gT[sl, sl])])   # d/dlog s with T = s I: tr(G_X)
            i += size
        return np.concatenate(out)


def _weighted_grad(A, Ti, G, W, sc: _Scalings) -> np.ndarray:
    """Gradient of tr(W H) in the packed scalings for a fixed Hermitian W >= 0.

    With W = v v^H (v a unit eigenvector of H) this is the gradient of that eigenvalue; with
    W = sum_k p_k v_k v_k^H that of the soft maximum (both are linear in v v^H, so one call
    serves every eigenvalue). Per eigenvector, with c = 2 (A - j G) v: d/dX (X = dT T^-1) is
    Re(conj(c) (A v)^T - conj(A^H c) v^T) and d/dG_hat -2 Im / -2 Re of conj(v) (A v)^T.
    """
    Wc = W.conj()
    AjG = A - 1j * G
    gX = np.real(2 * AjG.conj() @ Wc @ A.T - 2 * (A.conj().T @ AjG).conj() @ Wc)
    gT = gX @ Ti.T
    for (_, kind), sl in zip(sc.blocks, _offsets(sc.blocks), strict=True):
        if kind != "real":
            gT[sl, sl] = gX[sl, sl]           # log-scale parameter: d/dlog s = tr(gX)
    vw = Wc @ A.T
    return sc.pack_grad(gT, -2 * vw.imag, -2 * vw.real)


def _dg_value_grad(M: np.ndarray, sc: _Scalings, z: np.ndarray, tau: float = 0.0):
    """Soft maximum tau log sum exp(lambda_i / tau) of the eigenvalues of
    H = A^H A + j(G A - A^H G), A = T M T^-1 (tau = 0: lambda_max), and its gradient."""
    T, G = sc.unpack(z)
    try:
        Ti = np.linalg.inv(T)
    except np.linalg.LinAlgError:
        return np.inf, np.zeros_like(z)
    A = T @ M @ Ti
    H = A.conj().T @ A + 1j * (G @ A - A.conj().T @ G)
    lam, vecs = np.linalg.eigh(0.5 * (H + H.conj().T))
    if tau <= 0:
        v = vecs[:, -1]
        return lam[-1], _weighted_grad(A, Ti, G, np.outer(v, v.conj()), sc)
    x = (lam - lam[-1]) / tau
    p = np.exp(x)
    value = lam[-1] + tau * np.log(p.sum())
    p /= p.sum()
    W = (vecs * p) @ vecs.conj().T                    # sum_k p_k v_k v_k^H
    return value, _weighted_grad(A, Ti, G, W, sc)


LBFGS_ITERATIONS = 150    # per temperature of one round of dg_bound
RECENTRE_ROUNDS = 8       # tighten_peak's rounds, while a round runs out of iterations
RECENTRE_GAIN = 1e-4      # ... and lowers the bound (squared) by this, relative


def dg_bound(M: np.ndarray, blocks: Blocks, start: np.ndarray | None = None,
             full: bool = False, rounds: int = 1):
    """mu upper bound from D-G scalings optimized locally (valid for every iterate).

    Substituting D = T^H T, G = T^H G_hat T in (DG) gives the equivalent condition
    lambda_max(A^H A + j (G_hat A - A^H G_hat)) <= beta^2 with A = T M T^-1, for any T
    commuting with Delta (full per real repeated block, s I per complex block) and Hermitian
    G_hat (real blocks). Every (T, G_hat) thus gives a valid bound, and a local minimization
    only tightens it: L-BFGS on a soft maximum of the eigenvalues (smooth; its temperature
    lowered in steps) with the exact gradient, started at Osborne's scaling or at ``start``
    (the packed scalings of a neighbouring frequency), whichever bounds lower.

    With ``rounds`` > 1, where a round runs out of iterations the minimization is
    re-centred (T absorbed into M, L-BFGS restarted at T = I with the same G_hat) for up to
    ``rounds`` rounds, while a round gains more than ``RECENTRE_GAIN``: in one coordinate
    system it crawls where T grows ill-conditioned. On configs/aris.yaml's mixed design
    2000 iterations stopped 2.6 % and 7.7 % above the LMI optimum at two robust-performance
    points, where 8 re-centred rounds of 150 reach it (0.93856 against the LMI certificate's
    0.93908, 0.87259 against 0.87381) -- at 2.5x the evaluations over all 37 points, so
    :func:`tighten_peak` spends them on the peak only. Robust-stability points (31 x 31,
    ten real blocks and an 8 x 8 complex one) are harder: 0.470 after 8 rounds, 0.423
    after 32, where an LMI certificate evaluated exactly gives 0.249 -- a valid but
    conservative bound there. :func:`dg_lmi_bound` solves the same problem as an LMI
    (global; ~4 s a feasibility test at that size).

    Returns
    -------
    float, or (float, ndarray) with ``full``
        The bound (and the packed scalings that reach it, in M's coordinates, to
        warm-start a neighbour).
    """
    sc = _Scalings(blocks, osborne_scaling(M, blocks))
    starts = [sc.z0] + ([start] if start is not None and start.shape == sc.z0.shape else [])
    values = [_dg_value_grad(M, sc, z)[0] for z in starts]
    best, z = min(zip(values, starts, strict=True), key=lambda t: t[0])
    T_total, G = sc.unpack(z)          # the best scalings so far, in M's coordinates
    M_c, T_acc, eye = M, np.eye(len(M)), np.eye(len(M))
    temperatures = (1e-1, 1e-2)
    for _ in range(rounds):            # the first round in M's own coordinates
        value, z, crawled = _descend(M_c, sc, z, best, temperatures)
        gained = best - value if value < best else 0.0
        if gained > 0:                 # absorb this round's T into M; G_hat stays
            best = value
            T, G = sc.unpack(z)
            M_c, T_acc = T @ M_c @ np.linalg.inv(T), T @ T_acc
            T_total = T_acc
        if not (crawled and gained > RECENTRE_GAIN * best):
            break
        z, temperatures = sc.pack(eye, G), (1e-2,)
    bound = float(np.sqrt(max(best, 0.0)))
    return (bound, sc.pack(T_total, G)) if full else bound


def _descend(M, sc: _Scalings, z, best: float, temperatures):
    """(lambda_max, packed z, crawled) after L-BFGS at each temperature (relative to
    ``best``) from z; z itself where nothing lowers the exact maximum. ``crawled``: the last
    minimization ran out of iterations (a re-centred round may go further)."""
    from scipy.optimize import minimize

    crawled = False
    for rel in temperatures:
        tau = rel * max(best, 1e-300)
        with np.errstate(over="ignore"):   # best ~ 0: exp(-inf) = 0 is the soft maximum's
            res = minimize(lambda q: _dg_value_grad(M, sc, q, tau), z,  # noqa: B023
                           jac=True, method="L-BFGS-B", options={"maxiter": LBFGS_ITERATIONS})
        value = _dg_value_grad(M, sc, res.x)[0]
        crawled = res.nit >= LBFGS_ITERATIONS
        if value < best:
            best, z = value, res.x
    return best, z, crawled


def tighten_peak(upper: np.ndarray, scalings: list, mats: list, structures: list
                 ) -> tuple[np.ndarray, list]:
    """Re-centred D-G bounds (:func:`dg_bound`, ``RECENTRE_ROUNDS`` rounds) at the largest of
    ``upper`` until the largest is a re-centred one; each started from its ``scalings``
    (packed, or None: Osborne's). Returns the new (upper, scalings); the other points keep
    theirs (valid bounds either way), so the peak costs what it needs."""
    upper, scalings, done = np.array(upper, float), list(scalings), set()
    while len(upper):
        i = int(np.argmax(upper))
        if i in done:
            break
        bound, scalings[i] = dg_bound(mats[i], structures[i], scalings[i], full=True,
                                      rounds=RECENTRE_ROUNDS)
        upper[i] = min(upper[i], bound)
        done.add(i)
    return upper, scalings


def complex_lower_bound(M: np.ndarray, blocks: Blocks) -> float:
    """max over complex blocks of sigma_max(M_kk): Delta = v u^H / sigma on that block alone."""
    best = 0.0
    for ik, (_, kind) in zip(_offsets(blocks), blocks, strict=True):
        if kind == "complex":
            best = max(best, float(np.linalg.svd(M[ik, ik], compute_uv=False)[0]))
    return best


def real_scalar_lower_bound(M: np.ndarray, blocks: Blocks) -> float:
    """mu of the real blocks from the real eigenvalues of M restricted to them, per scalar.

    A real eigenvalue lambda of M_kk (one real repeated block alone) gives det(I - M delta)
    = 0 with delta = 1/lambda, so mu >= |lambda|: exact for a single real scalar block.
    """
    best = 0.0
    for ik, (_, kind) in zip(_offsets(blocks), blocks, strict=True):
        if kind == "real":
            lam = np.linalg.eigvals(M[ik, ik])
            real = lam[np.abs(lam.imag) <= 1e-9 * np.maximum(1.0, np.abs(lam))]
            if real.size:
                best = max(best, float(np.abs(real.real).max()))
    return best


def mu_bounds(M: ct.StateSpace, blocks, f_hz: np.ndarray, budget: int = 40
              ) -> tuple[np.ndarray, np.ndarray, int]:
    """Upper and lower mu bounds on the grid.

    Osborne's bound everywhere; the D-G bound at the frequencies in descending order of it
    until the next Osborne value cannot raise the peak (or ``budget`` is spent: the rest keep
    Osborne's, still valid), then the peak re-centred (:func:`tighten_peak`). Returns
    (upper, lower, number of D-G frequencies).
    """
    resp = M.frequency_response(2 * np.pi * f_hz).complex
    mats = [resp[:, :, i] for i in range(len(f_hz))]
    upper = np.array([osborne_bound(m, blocks) for m in mats])
    lower = np.array([max(complex_lower_bound(m, blocks), real_scalar_lower_bound(m, blocks))
                      for m in mats])
    order = np.argsort(-upper)
    done, peak, solved = 0, 0.0, {}
    for i in order:
        if upper[i] <= peak or done >= budget:
            break
        near = min(solved, key=lambda j: abs(j - i)) if solved else None  # noqa: B023
        bound, z = dg_bound(mats[i], blocks, solved.get(near), full=True)
        upper[i] = min(upper[i], bound)
        solved[i] = z
        peak = max(peak, upper[i])
        done += 1
    if any(upper[j] > peak for j in range(len(mats)) if j not in solved):
        return upper, np.minimum(lower, upper), done   # the budget ran out above the peak
    # the peak re-centred (its own start, or Osborne's where the loop above stopped first)
    before = set(solved)
    upper, z = tighten_peak(upper, [solved.get(i) for i in range(len(mats))], mats,
                            [blocks] * len(mats))
    done += sum(1 for i, zi in enumerate(z) if zi is not None and i not in before)
    return upper, np.minimum(lower, upper), done


def _golden_max(g, a: float, b: float, rounds: int) -> tuple[float, float]:
    """(x, g(x)): golden-section maximum of ``g`` on [a, b] (the bracket shrinks to
    0.618^rounds of its width)."""
    r = 0.5 * (np.sqrt(5.0) - 1.0)
    c, d = b - r * (b - a), a + r * (b - a)
    gc, gd = g(c), g(d)
    for _ in range(rounds):
        if gc >= gd:
            b, d, gd = d, c, gc
            c = b - r * (b - a)
            gc = g(c)
        else:
            a, c, gc = c, d, gd
            d = a + r * (b - a)
            gd = g(d)
    return (c, gc) if gc >= gd else (d, gd)


def refine_peak(M: ct.StateSpace, blocks, f_hz: np.ndarray, upper: np.ndarray,
                intervals: int = 3, rounds: int = 12) -> tuple[float, float]:
    """(f, bound): the D-G bound maximized in log f inside the ``intervals`` grid intervals
    whose larger end bound is largest (golden section, ``rounds`` steps each).

    A grid peak is that of the grid: a resonance between two points is under-reported (and
    need not lie next to the largest grid value), so the peak claimed over frequency is the
    larger of the grid's and this refined one.
    """
    f_hz, upper = np.asarray(f_hz, float), np.asarray(upper, float)
    i = int(np.argmax(upper))
    if f_hz.size < 2:
        return float(f_hz[i]), float(upper[i])

    def bound(x):
        return dg_bound(np.asarray(M(2j * np.pi * np.exp(x))).reshape(M.noutputs, M.ninputs),
                        blocks)

    ends = np.maximum(upper[:-1], upper[1:])
    best = (float(f_hz[i]), float(upper[i]))
    for j in np.argsort(-ends)[:intervals]:
        x, value = _golden_max(bound, np.log(f_hz[j]), np.log(f_hz[j + 1]), rounds)
        if value > best[1]:
            best = (float(np.exp(x)), float(value))
    return best


def refined_mu_bounds(M: ct.StateSpace, blocks, f_hz: np.ndarray, budget: int = 40
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """:func:`mu_bounds` on ``f_hz`` plus the frequency of :func:`refine_peak` (the peak
    between two grid points): (grid, upper, lower, number of D-G frequencies)."""
    f_hz = np.asarray(f_hz, float)
    upper, lower, n_dg = mu_bounds(M, blocks, f_hz, budget)
    f_pk = refine_peak(M, blocks, f_hz, upper)[0]
    if np.any(np.abs(f_hz - f_pk) <= 1e-9 * f_pk):
        return f_hz, upper, lower, n_dg
    up, low, _ = mu_bounds(M, blocks, np.array([f_pk]), 1)
    order = np.argsort(np.append(f_hz, f_pk))
    return (np.append(f_hz, f_pk)[order], np.append(upper, up)[order],
            np.append(lower, low)[order], n_dg + 1)
