"""Loop-at-a-time classical and disk margins at the plant input; closed-loop poles.

For channel i the return ratio L_i (negative-feedback sense, every other loop closed) gives the
classical gain and phase margins (grid-bracketed, bisection-refined crossings) and the balanced
(skew 0) disk margin alpha_i = 1 / max_w |S_i(jw) - 1/2|, S_i = 1/(1 + L_i), with the
disk-based gain margin (2 + alpha)/(2 - alpha) and phase margin 2 atan(alpha/2). The
simultaneous (all-channel) value 1 / max_w sigma_max(S - I/2) is a lower bound on the
multiloop disk margin (the exact value needs mu); it is the exact H-infinity norm of S - I/2
(:func:`~.robust_margins.disk_margin`). The loop-at-a-time disk margins are evaluated on the
given frequency grid.

References
----------
.. [1] Seiler, Packard, Gahinet, "An Introduction to Disk Margins", IEEE Control Systems
   Magazine 40(5), 2020, eqs. (9)-(13).
.. [2] Skogestad, Postlethwaite, *Multivariable Feedback Control*, 2nd ed., sec. 2.4.
"""

from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np

from .closed_loop import closed_loop_poles, loop_at_a_time
from .freqresp import response
from .robust_margins import (
    _frf,
    broken_loop_response,
    classical_from_response,
    disk_from_alpha,
    disk_margin,
    loop_grid,
    loop_system,
)
from .systems import as_statespace


@dataclass
class LoopMargin:
    """Margins of one plant-input channel (inf: no crossing / no limit)."""

    channel: str
    gain_margin_db: float
    gain_margin_hz: float  # frequency of the phase crossover where the gain margin is
    phase_margin_deg: float
    phase_margin_hz: float  # frequency of the |L| = 1 crossover where the phase margin is
    disk_alpha: float
    disk_gain_margin_db: float
    disk_phase_margin_deg: float
    disk_frequency_hz: float


@dataclass
class Pole:
    real: float
    imag: float
    frequency_hz: float
    damping: float


@dataclass
class MarginData:
    loops: list[LoopMargin]
    multiloop_disk_alpha: float
    multiloop_disk_gain_margin_db: float
    multiloop_disk_phase_margin_deg: float
    poles: list[Pole]
    max_real_pole: float
    multiloop_disk: object = None  # the robust_margins.DiskMargin behind the three numbers


def _classical(loop: ct.StateSpace) -> tuple[float, float, float, float]:
    """(gain margin dB, its frequency Hz, phase margin deg, its frequency Hz) of a SISO loop.

    Crossings of |L| = 1 and of the negative real axis are bracketed on a grid that reaches past
    the last gain crossover and refined by bisection
    (:func:`~.robust_margins.classical_from_response`, also used at the plant output).
    ``control.stability_margins`` is not used: on these 40-60-state loops it missed crossings
    (a coil of the shipped ARIS design: inf reported, 24 dB at 102 Hz actual).
    """
    f = loop_grid(loop, 100)
    return classical_from_response(_frf(loop, f)[:, 0, 0], f,
                                   lambda x: complex(_frf(loop, x)[0, 0, 0]))


@dataclass
class InputLoopResponse:
    """The return ratio L = -K P at the plant input on two grids, shared by every channel:
    ``grid`` (past the last gain crossover, for the classical crossings) and ``f_hz`` (the
    disk margins). Each channel's L_i (others closed) follows from L by a Schur complement
    (:func:`~.robust_margins.broken_loop_response`), so one LU per frequency serves all
    channels instead of one per channel and frequency."""

    loop: ct.StateSpace   # K P, positive-feedback sense (robust_margins.loop_system)
    grid: np.ndarray
    on_grid: np.ndarray   # L on ``grid``, (nf, n, n)
    on_f: np.ndarray      # L on ``f_hz``

    @classmethod
    def of(cls, model, controller, f_hz) -> InputLoopResponse:
        loop = loop_system(model, controller, "input")
        grid = loop_grid(loop, 100)
        both = -_frf(loop, np.concatenate([grid, np.asarray(f_hz, float)]))
        return cls(loop, grid, both[:len(grid)], both[len(grid):])

    def channel(self, j: int, f) -> complex:
        """L_j at one frequency (a bisection step)."""
        return complex(broken_loop_response(-_frf(self.loop, f), j)[0])


def loop_margin(model, controller, channel: str, f_hz,
                shared: InputLoopResponse | None = None) -> LoopMargin:
    """Classical and disk margins of one channel (see the module docstring); ``shared``: the
    MIMO return ratio of :func:`margin_data` (else the channel's loop is built alone)."""
    if shared is None:
        loop = loop_at_a_time(model, controller, channel)
        gm_db, f_gm, pm, f_pm = _classical(loop)
        h = response(loop, list(loop.output_labels), list(loop.input_labels), f_hz)[:, 0, 0]
    else:
        j = list(shared.loop.input_labels).index(channel)
        gm_db, f_gm, pm, f_pm = classical_from_response(
            broken_loop_response(shared.on_grid, j), shared.grid,
            lambda x: shared.channel(j, x))
        h = broken_loop_response(shared.on_f, j)
    dist = np.abs(1.0 / (1.0 + h) - 0.5)
    j = int(np.argmax(dist))
    alpha = 1.0 / dist[j] if dist[j] > 0 else float("inf")
    dgm, dpm = disk_from_alpha(alpha)
    return LoopMargin(channel, gm_db, f_gm, pm, f_pm, float(alpha), dgm, dpm, float(f_hz[j]))


def pole_table(sys: ct.StateSpace) -> list[Pole]:
    """Poles with natural frequency (Hz) and damping ratio, least stable first."""
    out = []
    for p in closed_loop_poles(sys):
        wn = abs(p)
        zeta = -p.real / wn if wn > 0 else 1.0
        out.append(Pole(float(p.real), float(p.imag), float(wn / (2 * np.pi)), float(zeta)))
    return out


def margin_data(model, controller, closed_loop: ct.StateSpace, f_hz) -> MarginData:
    """Margins of every plant-input channel, the multiloop disk bound and the pole table."""

    k = as_statespace(controller, "controller")
    shared = InputLoopResponse.of(model, k, f_hz)
    loops = [loop_margin(model, k, u, f_hz, shared) for u in k.output_labels]
    multi = disk_margin(model, k, "input")  # exact H-infinity peak, not a grid maximum
    alpha, dgm, dpm = multi.alpha, multi.gain_margin_db, multi.phase_margin_deg
    poles = pole_table(closed_loop)
    max_real = max((p.real for p in poles), default=float("-inf"))
    return MarginData(loops, float(alpha), dgm, dpm, poles, float(max_real), multi)
