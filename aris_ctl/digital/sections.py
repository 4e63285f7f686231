"""Second-order sections (biquads) of every SISO channel of a discrete controller.

Channel (i, j) is H_ij(z) = c_i (zI - A)^-1 b_j + d_ij. Its minimal realization (SLICOT
TB01PD through ``control.minreal``) gives the poles (eigenvalues) and the zeros (SLICOT AB08ND
through ``control.StateSpace.zeros``); the gain is fixed by matching H_ij at a point of the unit
circle away from the poles, and ``scipy.signal.zpk2sos`` pairs poles with the nearest zeros
into sections ``[b0, b1, b2, 1, a1, a2]`` (direct form, a0 = 1) [1]_. The cascade of the sections
of a channel reproduces H_ij; :func:`sos_response` evaluates it (tests compare it with the
state-space response).

References
----------
.. [1] Oppenheim, Schafer, *Discrete-Time Signal Processing*, 3rd ed., secs. 6.3 (cascade form),
   6.9 (coefficient quantization: why sections, not one high-order polynomial).
"""

from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np
from scipy import signal

from ..analysis.matched import siso_zpk


@dataclass
class ChannelSections:
    output: str
    input: str
    sos: np.ndarray  # (n_sections, 6), a0 = 1


def _channel(kd: ct.StateSpace, i: int, j: int) -> ct.StateSpace:
    a, b, c, d = (np.atleast_2d(np.asarray(m, float)) for m in (kd.A, kd.B, kd.C, kd.D))
    return ct.ss(a, b[:, [j]], c[[i]], d[[i]][:, [j]], kd.dt)


def channel_sos(kd: ct.StateSpace, i: int, j: int) -> np.ndarray:
    """Sections of channel (output i, input j) (module docstring); zero rows dropped."""
    sub = _channel(kd, i, j)
    if sub.nstates == 0 or not np.any(np.asarray(sub.C)) or not np.any(np.asarray(sub.B)):
        return np.array([[float(np.asarray(kd.D)[i, j]), 0, 0, 1, 0, 0]])
    z, p, gain = siso_zpk(sub, radius=1.0)   # the gain read on the unit circle
    sos = signal.zpk2sos(z, p, gain, pairing="nearest" if len(z) <= len(p) else None)
    return delayed(sos, len(p) - len(z))


def delayed(sos: np.ndarray, r: int) -> np.ndarray:
    """The cascade ``sos`` times z^-r (r >= 0).

    ``scipy.signal.zpk2sos`` pads the zeros of a channel with fewer zeros than poles (a
    strictly proper channel: relative degree r, every ZOH channel of a strictly proper
    controller) with r zeros at the origin, which is z^r H(z): the cascade then runs r
    samples ahead of the controller. Each padded zero left a trailing 0 in a numerator
    ``[b0, b1, 0]``; shifting it to ``[0, b0, b1]`` is one factor z^-1 back.

    >>> delayed(np.array([[1.0, 0.0, 0.0, 1.0, -0.5, 0.0]]), 1).tolist()   # 1/(z - 0.5)
    [[0.0, 1.0, 0.0, 1.0, -0.5, 0.0]]
    """
    sos = np.array(sos, float)
    for row in sos:
        while r > 0 and row[2] == 0.0 and np.any(row[:2]):
            row[:3] = (0.0, row[0], row[1])
            r -= 1
    if r:   # not reached through zpk2sos's padding; a pure delay section for the rest
        sos = np.vstack([sos] + [[0.0, 0.0, 1.0, 1.0, 0.0, 0.0]] * (r // 2)
                        + [[0.0, 1.0, 0.0, 1.0, 0.0, 0.0]] * (r % 2))
    return sos


def controller_sections(kd: ct.StateSpace, names_in=None, names_out=None
                        ) -> list[ChannelSections]:
    """Sections of every (output, input) channel of ``kd``."""
    names_in = list(names_in or kd.input_labels)
    names_out = list(names_out or kd.output_labels)
    return [ChannelSections(names_out[i], names_in[j], channel_sos(kd, i, j))
            for i in range(kd.noutputs) for j in range(kd.ninputs)]


def sos_response(sos: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Response of a cascade of sections at the points ``z`` (complex)."""
    z = np.asarray(z, complex)
    h = np.ones_like(z)
    for b0, b1, b2, a0, a1, a2 in np.asarray(sos, float):
        h *= (b0 + b1 / z + b2 / z**2) / (a0 + a1 / z + a2 / z**2)
    return h


def sections_response(sections: list[ChannelSections], outputs, inputs, z) -> np.ndarray:
    """MIMO response (len(z), n_out, n_in) of the channel cascades."""
    outputs, inputs = list(outputs), list(inputs)
    h = np.zeros((len(z), len(outputs), len(inputs)), complex)
    for ch in sections:
        h[:, outputs.index(ch.output), inputs.index(ch.input)] = sos_response(ch.sos, z)
    return h
