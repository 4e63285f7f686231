"""The saturated loop integrated exactly: one matrix exponential per mode of the coils, the
switches located to a quantum of time.

Between two instants at which a coil current reaches or leaves its limit the loop of
:mod:`.saturated` is linear and time-invariant once the input level r(t) = Re(c e^{st}) is
made a state. With w = [z; Re(c e^{st}); Im(c e^{st}); 1] and the mode m of the coils (which
are free, which at +L, which at -L)::

    w' = A_m w,   A_m = [[M, e, 0, 0], [0, S, 0], [0, 0, 0]] + [N; 0] P_m,
    S = [[Re s, -Im s], [Im s, Re s]],

with u = P_m w the currents: u_S = +-L on the saturated coils and, on the free ones,
u_F = (I - k_u,FF)^-1 (K_z,F z + k_w,F r + k_u,FS u_S). The mode holds while q = Q_m w stays
within its bounds: a free coil's current inside [-L, L], a saturated coil's unclipped value
v = K_z z + k_w r + k_u u beyond its limit on the same side. So w(t + tau) = e^{A_m tau} w(t)
exactly until the first instant a bound is crossed.

Time is counted in quanta: a sample interval is ``K`` steps h (K a power of two), each
4^LEVELS quanta, h chosen so that h |lambda| <= 1/2 for every eigenvalue of the loop with all
coils free and with all at their limits (the modes between were within it on the ARIS h2
loop: all 194 it visits at h |lambda| <= 0.46). Per mode, once: e^{A h / 4^l} (l = 0 ...
LEVELS), e^{A dt} (by squaring), and the stacked rows Q e^{A j h}, Q A e^{A j h} (j = 0
... K). One product with that stack gives q and q' at the K steps of a sample (of a batch of
samples while the mode holds). A bound crossed at a step, or inside one by the cubic Hermite
interpolant of q from the step's ends, starts a base-4 descent with e^{A h / 4^l} to the
quantum after the crossing, where the mode is read from the state
(:meth:`~.saturated.SaturatedLoop.currents`). Between switches the states are exact to
rounding; a switch is placed to within one quantum (h / 4^8: 2.4e-9 s on the ARIS h2 loop),
which bounds the error by O(quantum^2) per switch. What is not exact: a crossing that starts
and ends inside one step while the cubic through the step's ends stays within the bound (an
excursion shallower than the cubic's error, ~(h |lambda|)^4 / 384 of the fast part of q).

Measured (tests/test_saturated_exact.py): a saturated integrator against its closed form
6e-13 and 3.9e-12 (implicit); a sine-driven loop switching several times between samples
against Radau at rtol 1e-12: 4.9e-12. The ARIS h2 loop's base_translation (97 states, 60 s,
6001 samples, 194 modes, 656 switches located, a coil at its limit in 97 % of the samples):
1.3-1.8 s against 3.2-3.7 s for LSODA with the exact Jacobian; against LSODA at rtol 1e-11
the states within 1.0e-6 of their peak and the currents within 4.8e-5 A, LSODA at its
default rtol 1e-8 within 2.1e-4 and 8.9e-3 A. A run with 5 x finer steps (h |lambda| <= 0.1,
4^9 quanta) differs from the default one by 1.3e-6 of the peak and from the tight LSODA run by
1.1e-6: the default run's error is ~1e-6 of the peak, set by the step grid (the switching
sequence is that sensitive), 200 x below LSODA's at its default tolerance.

References
----------
.. [1] C. Moler, C. Van Loan, "Nineteen dubious ways to compute the exponential of a matrix,
   twenty-five years later", SIAM Review 45(1), 2003 (the input as a state of an augmented
   exponential, sec. 10).
.. [2] W. P. M. H. Heemels, B. De Schutter, A. Bemporad, "Equivalence of hybrid dynamical
   models", Automatica 37(7), 2001 (saturated linear loops as piecewise-affine systems).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm, matrix_balance

LEVELS = 8          # a step h is 4^LEVELS quanta
STEP_RADIUS = 0.5   # h |lambda| at the loop's fastest eigenvalue, at most
MAX_STEPS = 128     # steps h per sample at most (else: the loop is too fast for this method)
MAX_SWITCHES = 200  # per sample: more is chattering this method does not resolve
BOUND_RTOL = 1e-10  # of the limit: how far past a bound q may be read before a switch
FAR = 1e300         # the bound of a saturated coil on its open side
BATCH = (4, 256)    # samples checked at once while a mode holds: first, most
MAX_MODES = 256     # modes kept (~1.6 MB each on the ARIS h2 loop); the oldest go first
THETA = np.linspace(0.0, 1.0, 17)[1:-1, None]   # where a step's cubic is looked at inside
HERMITE = np.hstack([2 * THETA ** 3 - 3 * THETA ** 2 + 1, THETA ** 3 - 2 * THETA ** 2 + THETA,
                     -2 * THETA ** 3 + 3 * THETA ** 2, THETA ** 3 - THETA ** 2])


class NotExact(ValueError):
    """The loop or its run is outside what :func:`exact_states` resolves (the caller falls
    back to LSODA)."""


class _Mode:
    """The propagators and bounds of one mode (signs: -1, 0, +1 per coil)."""

    def __init__(self, run: ExactRun, signs: tuple):
        sg = np.array(signs)
        loop, free = run.loop, sg == 0
        sat = ~free
        p = np.zeros((len(sg), run.A0.shape[0]))   # u = P w
        p[sat, -1] = loop.limit * sg[sat]
        if free.any():
            rhs = run.V[free] + loop.ku[np.ix_(free, sat)] @ p[sat]
            p[free] = np.linalg.solve(np.eye(int(free.sum())) - loop.ku[np.ix_(free, free)],
                                      rhs)
        q = p.copy()
        q[sat] = run.V[sat] + loop.ku[sat] @ p
        a = run.scale_in(run.A0 + run.Nw @ p)
        q = q * run.d[None, :]                           # q = Q w in balanced coordinates
        # margins to the bounds, m = [q - lo; hi - q] >= 0, the bounds a hair wide (a state
        # read into a mode is within them to rounding)
        edge, inner = loop.limit * (1.0 + BOUND_RTOL), loop.limit * (1.0 - BOUND_RTOL)
        self.lo = np.where(sg == 0, -edge, np.where(sg > 0, inner, -FAR))
        self.hi = np.where(sg == 0, edge, np.where(sg > 0, FAR, -inner))
        self.rows = np.vstack([q, q @ a])                # [Q; Q A]: q and q'
        self.levels = _levels(a, run.h)                  # e^{A h / 4^l}, l = 0 ... LEVELS
        powers = _powers(self.levels[0], run.K)          # e^{A h 2^i}, up to e^{A dt}
        self.phi_dt = powers[-1]
        self.stack = _stack(self.rows, powers)

    def margins(self, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(m, m') from rows [q; q'] (last axis: 2 nc)."""
        nc = len(self.lo)
        q, dq = qd[..., :nc], qd[..., nc:]
        return (np.concatenate([q - self.lo, self.hi - q], axis=-1),
                np.concatenate([dq, -dq], axis=-1))

    def within(self, w) -> bool:
        return bool((self.margins(self.rows @ w)[0] >= 0).all())


def _levels(a: np.ndarray, h: float) -> list[np.ndarray]:
    """e^{A h / 4^l} for l = 0 ... LEVELS: l = 0 by :func:`scipy.linalg.expm`, l = LEVELS by
    its Taylor series (||A h / 4^LEVELS|| ~ 1e-3 on a balanced A: a few terms are exact to
    rounding), the levels between by squaring that one twice per level."""
    out = [None] * (LEVELS + 1)
    out[0] = expm(a * h)
    out[LEVELS] = _exp_small(a * (h / 4.0 ** LEVELS))
    for level in range(LEVELS - 1, 0, -1):
        half = out[level + 1] @ out[level + 1]
        out[level] = half @ half
    return out


def _exp_small(a: np.ndarray) -> np.ndarray:
    """e^A for ||A||_1 <= 0.05 by its Taylor series to rounding (Horner), else expm."""
    norm = float(np.abs(a).sum(axis=0).max(initial=0.0))
    if norm > 0.05:
        return expm(a)
    eye = np.eye(len(a))
    terms, bound = 1, norm
    while bound > 1e-17 and terms < 12:   # the tail after `terms` terms: ~ norm^(k+1)/(k+1)!
        terms += 1
        bound *= norm / terms
    out = eye + a / terms
    for k in range(terms - 1, 0, -1):
        out = eye + (a @ out) / k
    return out


def _powers(phi: np.ndarray, k: int) -> list[np.ndarray]:
    """[phi, phi^2, phi^4, ..., phi^k], k a power of two, by squaring."""
    out = [phi]
    while 2 ** (len(out) - 1) < k:
        out.append(out[-1] @ out[-1])
    return out


def _stack(rows: np.ndarray, powers: list[np.ndarray]) -> np.ndarray:
    """``rows`` e^{A j h} for j = 0 ... k (``powers``: e^{A h 2^i} up to i = log2 k), stacked
    (j, then the rows), by doubling: the block of j in [2^i, 2^(i+1)) is that of [0, 2^i)
    times e^{A h 2^i}."""
    out = rows
    for phi in powers[:-1]:
        out = np.vstack([out, out @ phi])
    return np.vstack([out, rows @ powers[-1]])


def crossed(m: np.ndarray, dm: np.ndarray, span: float) -> np.ndarray:
    """For each interval between consecutive rows of the margins ``m`` (their time
    derivatives ``dm``; ``span`` the intervals' length): whether a margin is negative at its
    right end or inside, by the cubic Hermite interpolant of the ends. The first row's
    margins are not negative (the caller's state). Leading axes of ``m`` are runs of rows
    of their own: the result has the shape of ``m`` less its last axis and one row."""
    bad = (m[..., 1:, :] < 0).any(axis=-1)
    x0, x1 = m[..., :-1, :], m[..., 1:, :]
    s0, s1 = dm[..., :-1, :] * span, dm[..., 1:, :] * span
    # the cubic stays above min(x0, x1) - (max|s| + |x1 - x0|) / 4 on the interval
    low = np.minimum(x0, x1) - 0.25 * (np.maximum(np.abs(s0), np.abs(s1)) + np.abs(x1 - x0))
    near = np.nonzero(low < 0)
    if near[0].size:
        ends = np.stack([x0[near], s0[near], x1[near], s1[near]])
        dips = ((HERMITE @ ends) < 0).any(axis=0)
        bad[tuple(index[dips] for index in near[:-1])] = True
    return bad


class ExactRun:
    """The exact integration of a :class:`~.saturated.SaturatedLoop` on a uniform grid."""

    def __init__(self, loop, coef, s, dt: float, t0: float = 0.0):
        n, nc = loop.M.shape[0], loop.Kz.shape[0]
        self.loop, self.dt, self.t0, self.modes = loop, float(dt), float(t0), {}
        sig, om = float(np.real(s)), float(np.imag(s))
        a0 = np.zeros((n + 3, n + 3))
        a0[:n, :n], a0[:n, n] = loop.M, loop.e
        a0[n:n + 2, n:n + 2] = [[sig, -om], [om, sig]]
        self.A0 = a0
        self.Nw = np.vstack([loop.N, np.zeros((3, nc))])
        self.V = np.hstack([loop.Kz, loop.kw[:, None], np.zeros((nc, 2))])
        self.coef = complex(coef)
        free_all = a0 + self.Nw @ np.hstack([loop.free_currents(), np.zeros((nc, 2))])
        _, (self.d, _) = matrix_balance(free_all, permute=False, separate=True)
        radius = max(_radius(free_all), _radius(a0))
        steps = max(1.0, self.dt * radius / STEP_RADIUS)
        self.K = 2 ** int(np.ceil(np.log2(steps)))   # a power of two: e^{A dt} by squaring
        if self.K > MAX_STEPS:
            raise NotExact(f"the loop's fastest eigenvalue {radius:.3g} rad/s needs {self.K} "
                           f"steps per sample (at most {MAX_STEPS})")
        self.h = self.dt / self.K
        self.quanta = 4 ** LEVELS   # per step h

    def scale_in(self, a: np.ndarray) -> np.ndarray:
        """A in the balanced coordinates w = D w_b."""
        return a * self.d[None, :] / self.d[:, None]

    def mode_at(self, w) -> _Mode:
        """The mode the currents are in at the balanced state ``w``."""
        n = self.loop.M.shape[0]
        u = self.loop.currents(w[:n] * self.d[:n], w[n] * self.d[n])
        limit = self.loop.limit
        signs = tuple(int(np.sign(ui)) if abs(ui) >= limit else 0 for ui in u)
        if signs not in self.modes:
            if len(self.modes) >= MAX_MODES:
                self.modes.pop(next(iter(self.modes)))
            self.modes[signs] = _Mode(self, signs)
        return self.modes[signs]

    def start(self, z0) -> np.ndarray:
        w = np.concatenate([z0, [self.coef.real, self.coef.imag, 1.0]])
        return w / self.d

    def holds(self, mode: _Mode, out: np.ndarray, first: int, count: int) -> int:
        """Fill ``out`` after sample ``first`` (its state given) for ``count`` samples while
        ``mode`` holds; the sample before its first crossing, else ``first + count``. The
        states are products with e^{A dt}, the crossings looked for in all the intervals at
        once (one product with the stack) instead of sample by sample."""
        w, width = out[first], mode.rows.shape[0]
        for i in range(first + 1, first + count + 1):
            w = out[i] = mode.phi_dt @ w
        _finite(out[first + 1:first + count + 1], self.t0 + (first + 1) * self.dt, self.dt)
        rows = out[first:first + count]
        m, dm = mode.margins((rows @ mode.stack.T).reshape(count, self.K + 1, width))
        bad = crossed(m, dm, self.h).any(axis=-1)   # per sample: a crossing after it
        return first + int(np.argmax(bad)) if bad.any() else first + count

    def sample(self, w, mode: _Mode, t: float) -> tuple[np.ndarray, _Mode]:
        """The state one sample interval on from time ``t``, and the mode there."""
        left, switches = self.K * self.quanta, 0
        while True:
            w, used = self.advance(w, mode, left)
            left -= used
            _finite(w[None, :], t, self.dt)
            if not left:
                return w, (mode if mode.within(w) else self.mode_at(w))
            mode = self.mode_at(w)
            switches += 1
            if switches > MAX_SWITCHES:
                raise NotExact(f"more than {MAX_SWITCHES} switches of the currents in a sample")

    def advance(self, w, mode: _Mode, left: int) -> tuple[np.ndarray, int]:
        """(state, quanta advanced): ``left`` quanta on if the mode holds, else the quantum
        after its first crossing."""
        steps, rest = divmod(left, self.quanta)
        if steps:
            width = mode.rows.shape[0]
            m, dm = mode.margins((mode.stack[:(steps + 1) * width] @ w).reshape(steps + 1,
                                                                                 width))
            bad = crossed(m, dm, self.h)
            if bad.any():
                j = int(np.argmax(bad))
                w_b, used = self.locate(self._steps(w, mode, j), mode, self.quanta)
                return w_b, j * self.quanta + used
            w = mode.phi_dt @ w if steps == self.K else self._steps(w, mode, steps)
        if rest:
            w_end = self._quanta(w, mode, rest)
            if self._crosses(w, w_end, mode, rest):
                w_b, used = self.locate(w, mode, rest)
                return w_b, steps * self.quanta + used
            w = w_end
        return w, left

    @staticmethod
    def _steps(w, mode: _Mode, count: int):
        for _ in range(count):
            w = mode.levels[0] @ w
        return w

    def _quanta(self, w, mode: _Mode, count: int):
        """``count`` (< 4^LEVELS) quanta on, by its base-4 digits."""
        for level in range(LEVELS, 0, -1):
            count, digit = divmod(count, 4)
            for _ in range(digit):
                w = mode.levels[level] @ w
        return w

    def _crosses(self, w0, w1, mode: _Mode, quanta: int) -> bool:
        m, dm = mode.margins(np.stack([mode.rows @ w0, mode.rows @ w1]))
        return bool(crossed(m, dm, quanta * self.h / self.quanta)[0])

    def locate(self, w, mode: _Mode, span: int) -> tuple[np.ndarray, int]:
        """(state, quanta) at the quantum after the first crossing within ``span`` (<= one
        step h) quanta of ``w``: a base-4 descent keeping the crossing ahead."""
        pos = 0
        for level in range(1, LEVELS + 1):
            size = 4 ** (LEVELS - level)
            for _ in range(3):
                if pos + size >= span:
                    break
                w_try = mode.levels[level] @ w
                if self._crosses(w, w_try, mode, size):
                    break
                w, pos = w_try, pos + size
        return mode.levels[LEVELS] @ w, pos + 1


def _finite(rows: np.ndarray, t0: float, dt: float) -> None:
    """Raise NotExact at the first row (sample t0 + i dt) that is not finite: a NaN margin
    compares as inside every bound, so the run must not go on."""
    bad = ~np.isfinite(rows).all(axis=1)
    if bad.any():
        raise NotExact(f"the state is not finite from t = {t0 + np.argmax(bad) * dt:.6g}")


def _radius(a: np.ndarray) -> float:
    return float(np.abs(np.linalg.eigvals(a)).max(initial=0.0))


def exact_states(loop, t: np.ndarray, coef, s, z0) -> np.ndarray:
    """The loop's state z at every sample of the uniform grid ``t`` (rows), from ``z0``,
    under the input level r(t) = Re(c e^{st}) (module docstring).

    Raises
    ------
    NotExact
        The grid is not uniform, the loop too fast for MAX_STEPS steps a sample, the
        currents switch more than MAX_SWITCHES times in one sample, or the state overflows.
    """
    t = np.asarray(t, float)
    dt = np.diff(t)
    if t.size < 2 or not np.allclose(dt, dt[0], rtol=1e-12, atol=0.0) or dt[0] <= 0:
        raise NotExact("the samples are not uniform")
    run = ExactRun(loop, coef * np.exp(s * t[0]), s, dt[0], t[0])
    w = run.start(np.asarray(z0, float))
    mode = run.mode_at(w)
    out = np.empty((t.size, len(w)))
    out[0] = w
    i, size = 0, BATCH[0]
    with np.errstate(over="ignore", invalid="ignore"):   # a diverging run: NotExact says it
        while i < t.size - 1:   # batches of samples while the mode holds, else one by one
            count = min(size, t.size - 1 - i)
            j = run.holds(mode, out, i, count)
            if j == i + count:
                i, size = j, min(2 * size, BATCH[1])
                continue
            out[j + 1], mode = run.sample(out[j], mode, t[j])
            i, size = j + 1, BATCH[0]
    return (out * run.d[None, :])[:, :-3]
