"""Multiloop robustness of the isolation loop: exact disk margins, delay margin, output loops.

All at the broken loop of the positive-feedback convention u = K y (docs/conventions.md);
with P the model from the coil currents to the controller's measurements, the
negative-feedback return ratios are L_i = -K P (plant input) and L_o = -P K (plant output).

* **Simultaneous disk margin** (all loops perturbed at once by one full complex block, skew 0):
  alpha = 1 / ||S - I/2||_inf with S = (I + L)^-1 [1]_ (eq. 13 and sec. "multiloop"). The
  norm is the exact H-infinity norm of the state-space S - I/2 (SLICOT AB13DD, which also
  returns the frequency of the peak), not a grid maximum. A full block is the conservative
  (sufficient) form of the multiloop disk margin; ``control.disk_margins`` computes the
  loop-at-a-time disks and, for all loops at once, a grid bound of the same quantity, so it is
  not used for the simultaneous value.
* **Delay margin** (the same delay tau on every coil): det(I + e^{-j w tau} L_i(jw)) = 0 needs
  an eigenvalue lambda of L_i(jw) on the unit circle and w tau = (arg lambda + pi) mod 2 pi.
  The crossings |lambda| = 1 are located on a dense logarithmic grid by the change in the
  number of eigenvalues outside the unit circle and refined by bisection in w; the margin is
  the smallest such tau.
* **Loop-at-a-time at the plant output**: breaking measurement j with the others closed,
  l_j = M_jj - M_jr (I + M_rr)^-1 M_rj with M = L_o [2]_; its classical margins are read from
  crossings refined by bisection (see :func:`classical_from_response`).

References
----------
.. [1] Seiler, Packard, Gahinet, "An Introduction to Disk Margins", IEEE Control Systems
   Magazine 40(5), 2020, eqs. (9)-(13).
.. [2] Skogestad, Postlethwaite, *Multivariable Feedback Control*, 2nd ed., sec. 9.2.
"""

from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np

from ..core.fastfreq import freqresp as fast_freqresp
from ..core.fastfreq import points
from ..core.lti import linf_peak
from .closed_loop import input_loop
from .systems import as_statespace


@dataclass
class DiskMargin:
    """Simultaneous skew-0 disk margin at one loop-breaking point."""

    where: str  # "input" or "output"
    alpha: float
    gain_margin_db: float
    phase_margin_deg: float
    frequency_hz: float  # where ||S - I/2|| peaks


@dataclass
class DelayMargin:
    seconds: float
    frequency_hz: float  # the crossover that limits it


def disk_from_alpha(alpha: float) -> tuple[float, float]:
    """Disk-based (gain margin in dB, phase margin in degrees) of a skew-0 disk of size alpha.

    Examples
    --------
    A disk of size 1 guarantees 9.54 dB (a factor 3) and 53.13 degrees:

    >>> gm, pm = disk_from_alpha(1.0)
    >>> round(gm, 4), round(pm, 2)
    (9.5424, 53.13)
    """
    if not np.isfinite(alpha) or alpha >= 2:
        return float("inf"), 90.0 if not np.isfinite(alpha) else float(
            np.degrees(2 * np.arctan(alpha / 2)))
    gm = 20 * np.log10((2 + alpha) / (2 - alpha))
    return float(gm), float(np.degrees(2 * np.arctan(alpha / 2)))


def loop_system(model, controller, where: str) -> ct.StateSpace:
    """K P (``input``) or P K (``output``) as a state-space, positive-feedback sense."""
    k = as_statespace(controller, "controller")
    if where == "input":
        return input_loop(model, k)
    p = as_statespace(model, "model")[list(k.input_labels), list(k.output_labels)]
    return ct.ss(p.A, p.B, p.C, p.D, p.dt) * ct.ss(k.A, k.B, k.C, k.D, k.dt)


def disk_margin(model, controller, where: str = "input") -> DiskMargin:
    """Exact simultaneous disk margin alpha = 1 / ||S - I/2||_inf at the input or output."""
    loop = loop_system(model, controller, where)
    n = loop.ninputs
    s = ct.feedback(ct.ss([], [], [], np.eye(n), loop.dt), loop, sign=+1)  # (I - loop)^-1
    a, b, c = (np.asarray(m, float) for m in (s.A, s.B, s.C))
    d = np.asarray(s.D, float) - 0.5 * np.eye(n)
    discrete = loop.isdtime(strict=True)  # a sampled loop: |z| < 1, peak in rad/sample
    eig = np.linalg.eigvals(a)
    if (np.max(np.abs(eig), initial=0.0) >= 1) if discrete else \
            (np.max(eig.real, initial=-np.inf) >= 0):
        return DiskMargin(where, 0.0, 0.0, 0.0, float("nan"))
    peak, w = linf_peak(a, b, c, d, dt=loop.dt if discrete else None)
    alpha = 1.0 / peak if peak > 0 else float("inf")
    gm, pm = disk_from_alpha(alpha)
    return DiskMargin(where, float(alpha), gm, pm, w / (2 * np.pi))


def _frf(loop: ct.StateSpace, f_hz) -> np.ndarray:
    """Frequency response (nf, n_out, n_in) of ``loop`` at ``f_hz`` (scalar or array)."""
    s = points(loop.dt, f_hz)
    a, b, c, d = (np.asarray(m, float) for m in (loop.A, loop.B, loop.C, loop.D))
    if s.size > 8:  # one eigendecomposition of A for the whole grid
        return fast_freqresp(a, b, c, d, s)
    # a bisection step: a linear solve per point is cheaper than the eigendecomposition
    eye = np.eye(a.shape[0])
    return np.array([c @ np.linalg.solve(x * eye - a, b) + d for x in s])


def _loop_eigs(loop: ct.StateSpace, f_hz) -> np.ndarray:
    """Eigenvalues of the return ratio L = -(loop), shape (nf, n)."""
    return np.linalg.eigvals(-_frf(loop, f_hz))


def _outside(loop, f_hz) -> np.ndarray:
    return np.sum(np.abs(_loop_eigs(loop, f_hz)) > 1.0, axis=-1)


def loop_grid(loop: ct.StateSpace, per_decade: int = 300) -> np.ndarray:
    """A log grid from 1e-5 Hz to past the last gain crossover of ``loop``.

    The top starts at max(1e4 Hz, 100 x the fastest pole) and is raised a decade at a time
    until sigma_max(L) < 1/2 there (a strictly proper loop of large gain crosses over far above
    its poles: a grid that stops below the crossover would miss it), at most to 1e12 Hz.
    A discrete loop is periodic in frequency: its grid ends just below the Nyquist frequency.
    """
    if loop.isdtime(strict=True):   # from 5 decades below Nyquist when that is below 1 Hz
        top = 0.5 / loop.dt * (1 - 1e-9)   # (dt = 1e6 s: Nyquist 5e-7 Hz, below 1e-5 Hz)
        low = min(-5.0, np.log10(top) - 5)
        return np.logspace(low, np.log10(top), int(per_decade * (np.log10(top) - low)) + 1)
    poles = np.abs(np.linalg.eigvals(np.asarray(loop.A, float))) if loop.nstates else [0.0]
    top = max(1e4, 100 * float(np.max(poles)) / (2 * np.pi))

    while np.linalg.norm(_frf(loop, top)[0], 2) >= 0.5 and top < 1e12:
        top *= 10.0
    return np.logspace(-5, np.log10(top), int(per_decade * (np.log10(top) + 5)) + 1)


def delay_margin(model, controller, f_hz=None) -> DelayMargin:
    """Smallest delay on every coil at once that destabilizes the loop (see module docstring).

    A loop with |lambda(L(j inf))| >= 1 (a feedthrough of gain >= 1) has no delay margin.
    """
    loop = loop_system(model, controller, "input")
    lam_inf = np.linalg.eigvals(-np.atleast_2d(np.asarray(loop.D, float)))
    if lam_inf.size and np.max(np.abs(lam_inf)) >= 1.0:
        return DelayMargin(0.0, float("inf"))
    f_hz = loop_grid(loop) if f_hz is None else f_hz
    counts = _outside(loop, f_hz)
    best = DelayMargin(float("inf"), float("nan"))
    for j in np.flatnonzero(np.diff(counts)):
        lo, hi = float(f_hz[j]), float(f_hz[j + 1])
        for _ in range(40):
            mid = np.sqrt(lo * hi)
            lo, hi = (mid, hi) if _outside(loop, mid)[0] == counts[j] else (lo, mid)
        f = np.sqrt(lo * hi)
        lam = _loop_eigs(loop, f)[0]
        lam = lam[np.argmin(np.abs(np.abs(lam) - 1.0))]
        tau = np.mod(np.angle(lam) + np.pi, 2 * np.pi) / (2 * np.pi * f)
        if tau < best.seconds:
            best = DelayMargin(float(tau), float(f))
    return best


def broken_loop_response(m: np.ndarray, j: int) -> np.ndarray:
    """l_j(jw) for M of shape (nf, n, n): loop j broken, the others closed (module docstring)."""
    n = m.shape[1]
    rest = [i for i in range(n) if i != j]
    if not rest:
        return m[:, j, j]
    mrr = m[:, rest][:, :, rest]
    solve = np.linalg.solve(np.eye(n - 1)[None] + mrr, m[:, rest, j][..., None])[..., 0]
    return m[:, j, j] - np.einsum("fi,fi->f", m[:, j, rest], solve)


def classical_from_response(h: np.ndarray, f_hz: np.ndarray, func=None):
    """(gain margin dB, f, phase margin deg, f) of a SISO return ratio sampled on ``f_hz``.

    Crossings of |h| = 1 (phase margin) and of Im h = 0 with Re h < 0 (gain margin) are
    bracketed on the grid; when ``func`` (f -> h) is given each bracket is refined by
    bisection. A gain margin < 0 dB is a lower (gain-reduction) margin; the one nearest 0 dB
    is kept. With ``func`` the crossing at f = 0 counts too (:func:`_dc_gain_margin`; its
    frequency is reported as 0).
    """
    gm, f_gm, pm, f_pm = float("inf"), float("nan"), float("inf"), float("nan")
    mag = np.abs(h) - 1.0
    for j in np.flatnonzero(np.sign(mag[:-1]) != np.sign(mag[1:])):
        f = _refine(lambda x: abs(func(x)) - 1.0, f_hz[j], f_hz[j + 1]) if func else f_hz[j]
        value = 180.0 - abs(np.degrees(np.angle(func(f) if func else h[j])))
        if value < pm:
            pm, f_pm = float(value), float(f)
    im = h.imag
    for j in np.flatnonzero(np.sign(im[:-1]) != np.sign(im[1:])):
        if h[j].real >= 0 and h[j + 1].real >= 0:
            continue
        f = _refine(lambda x: func(x).imag, f_hz[j], f_hz[j + 1]) if func else f_hz[j]
        val = func(f) if func else h[j]
        if val.real >= 0:
            continue
        value = -20 * np.log10(max(abs(val), 1e-300))
        if abs(value) < abs(gm):
            gm, f_gm = float(value), float(f)
    dc = _dc_gain_margin(func) if func else None
    if dc is not None and abs(dc) < abs(gm):
        gm, f_gm = dc, 0.0
    return gm, f_gm, pm, f_pm


def _dc_gain_margin(func) -> float | None:
    """The gain margin of the crossing at f = 0, where the grid cannot see a sign change of
    Im h: h(0) is real, and if it is negative a gain of 1/|h(0)| puts a closed-loop pole at
    s = 0 (z = 1). A centring loop with some negative-stiffness action has one (the shipped
    MIM h2 design: y.rel_pos.z, h(0) = -0.135, 17.4 dB; the first grid point is 1e-5 Hz).
    None when h(0) is not negative or not finite (an integrator: no finite gain crosses)."""
    try:
        with np.errstate(all="ignore"):
            h0 = complex(func(0.0))
    except (np.linalg.LinAlgError, ValueError, ZeroDivisionError):
        return None
    if not (np.isfinite(h0.real) and h0.real < 0 and abs(h0.real) < 1e12):
        return None
    if abs(h0.imag) > 1e-9 * abs(h0):   # pragma: no cover - a real system is real at f = 0
        return None
    return float(-20 * np.log10(abs(h0.real)))


def _refine(g, lo: float, hi: float) -> float:
    """The crossing of ``g`` between the grid points ``lo`` < ``hi`` (a sign change on the
    grid) by Brent's method in log f, to 1e-13 relative in f (~10 evaluations: the 50
    bisection steps it replaces were half of a verdict's margin work).

    When ``g``, evaluated pointwise, has the same sign at both ends (a grid sign change of
    rounding size), the end nearer zero is returned.
    """
    from scipy.optimize import brentq

    g_lo, g_hi = g(lo), g(hi)
    if np.sign(g_lo) == np.sign(g_hi) or g_lo == 0 or g_hi == 0:
        return float(lo if abs(g_lo) <= abs(g_hi) else hi)
    root = brentq(lambda x: g(np.exp(x)), np.log(lo), np.log(hi), xtol=1e-13)
    return float(np.exp(root))


def output_loop_margins(model, controller, f_hz=None) -> list[tuple[str, float, float, float,
                                                                        float]]:
    """Loop-at-a-time classical margins at each measurement: (name, GM dB, f, PM deg, f)."""
    k = as_statespace(controller, "controller")
    loop = loop_system(model, k, "output")
    f_hz = loop_grid(loop, 100) if f_hz is None else f_hz
    m = -_frf(loop, f_hz)
    out = []
    for j, name in enumerate(k.input_labels):
        def func(f, j=j):
            return complex(broken_loop_response(-_frf(loop, f), j)[0])
        out.append((name, *classical_from_response(broken_loop_response(m, j), f_hz, func)))
    return out


@dataclass
class LoopCurves:
    """Frequency curves of the input loop: disk size alpha(f), sigma(L) and sigma(K)."""

    f_hz: np.ndarray
    disk_alpha: np.ndarray  # 1 / sigma_max(S_i(jw) - I/2)
    loop_sigma_max: np.ndarray  # sigma_max(L_i(jw))
    loop_sigma_min: np.ndarray  # smallest nonzero singular value of L_i(jw)
    controller_sigma_max: np.ndarray  # sigma_max(K(jw))
    crossover_hz: float  # highest f with sigma_max(L) >= 1


def loop_curves(model, controller, f_hz) -> LoopCurves:
    """The curves the report draws for the margins (see :class:`LoopCurves`)."""
    k = as_statespace(controller, "controller")
    loop = loop_system(model, k, "input")
    f_hz = np.asarray(f_hz, float)
    h, hk = _frf(loop, f_hz), _frf(ct.ss(k.A, k.B, k.C, k.D, k.dt), f_hz)
    eye = np.eye(loop.ninputs)
    sens = np.linalg.inv(eye[None] - h)
    dist = np.linalg.svd(sens - 0.5 * eye[None], compute_uv=False)[:, 0]
    sv = np.linalg.svd(h, compute_uv=False)
    tol = 1e-9 * np.maximum(sv[:, :1], 1e-300)
    smin = np.array([row[row > t].min() if np.any(row > t) else 0.0
                     for row, t in zip(sv, tol[:, 0], strict=True)])
    above = np.flatnonzero(sv[:, 0] >= 1.0)
    return LoopCurves(f_hz, 1.0 / np.maximum(dist, 1e-300), sv[:, 0], smin,
                      np.linalg.svd(hk, compute_uv=False)[:, 0],
                      float(f_hz[above[-1]]) if above.size else float("nan"))


def characteristic_loci(model, controller, f_hz) -> np.ndarray:
    """Eigenvalues of the return ratio L_i(jw) = -K P(jw), shape (len(f_hz), n_coils).

    Generalized Nyquist: the loop is stable iff these loci (with the open-loop unstable-pole
    count) encircle -1 correctly; their distance to -1 is what the disk margin bounds.
    """
    return _loop_eigs(loop_system(model, controller, "input"), f_hz)
