"""Frequency responses of the isolation loop (data only; frequencies in Hz, log grids).

Transmissibility: flotor inertial acceleration over stator acceleration, per axis,
translational ``a:<point>:i / w:a_in:i`` and rotational ``a:alpha:i / w:alpha_in:i``.
Compliance: flotor acceleration over the direct disturbance (``w:a_d:i`` = F_D/m_F,
``w:alpha_d:i`` = J^-1 M_D), dimensionless. Sensitivity S = (I - K P)^-1 and complementary
sensitivity T = I - S at the plant input (positive feedback u = K y), and the singular values of
the return ratio L = -K P.

References
----------
.. [1] Skogestad, Postlethwaite, *Multivariable Feedback Control*, 2nd ed., Wiley 2005,
   sec. 3.3 (singular values, input sensitivity).
.. [2] Calhoun & Hampton, AIAA 2002-5020 (transmissibility as the isolation measure).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import control as ct
import numpy as np

from ..core.constants import AXES
from ..core.fastfreq import freqresp as fast_freqresp
from ..core.fastfreq import points
from .closed_loop import close_loop, closed_loop_poles, input_loop, open_loop
from .systems import as_statespace


def log_grid(f_min: float = 1e-3, f_max: float = 1e3, per_decade: int = 100,
             extra_hz=()) -> np.ndarray:
    """Log-spaced frequencies (Hz), with ``extra_hz`` inside the range merged in (sorted).

    Examples
    --------
    >>> log_grid(0.1, 10, 2)
    array([ 0.1       ,  0.31622777,  1.        ,  3.16227766, 10.        ])
    """
    n = int(round(per_decade * np.log10(f_max / f_min))) + 1
    f = np.geomspace(f_min, f_max, n)
    extra = np.asarray([e for e in np.ravel(extra_hz) if f_min < e < f_max], dtype=float)
    return np.unique(np.concatenate([f, extra]))


def pole_frequencies_hz(sys: ct.StateSpace) -> np.ndarray:
    """Natural frequencies |p|/(2 pi) of the poles, with points at +-half a bandwidth."""
    p = closed_loop_poles(sys)
    p = p[np.abs(p) > 0]
    wn = np.abs(p)
    zeta = np.clip(-p.real / wn, 0.0, 1.0)
    fn = wn / (2 * np.pi)
    # the peak of a lightly damped mode and its half-power points
    return np.concatenate([fn, fn * (1 - zeta), fn * (1 + zeta)])


def response(sys: ct.StateSpace, outputs: list[str], inputs: list[str], f_hz) -> np.ndarray:
    """Complex frequency response, shape (len(f_hz), len(outputs), len(inputs))."""
    if hasattr(sys, "frf"):  # a sampled-data loop (analysis.sampled_loop.SampledLoop)
        return sys.frf(outputs, inputs, f_hz)
    sub = sys[outputs, inputs]
    return fast_freqresp(sub.A, sub.B, sub.C, sub.D, points(sub.dt, f_hz))


@dataclass
class AxisResponse:
    """One scalar transfer, open loop (K = 0) and closed loop, on ``f_hz``."""

    name: str  # e.g. "x", "rx"
    output: str  # python-control label
    input: str
    unit: str  # unit of the ratio, e.g. "-" or "(m/s^2)/(m/s^2)"
    open: np.ndarray
    closed: np.ndarray
    # the closed-loop row over every input of the same kind (w:a_in:x, y, z for a:E:x): its
    # 2-norm, |T| of this output for a unit input in the worst direction (cross-axis
    # transmission included); what the isolation requirement judges. None: not computed
    closed_row: np.ndarray | None = None

    @staticmethod
    def db(h) -> np.ndarray:
        return 20 * np.log10(np.maximum(np.abs(h), 1e-300))


@dataclass
class LoopShapes:
    """Singular values (rows: frequency, columns: largest first) at the plant input."""

    sensitivity: np.ndarray
    complementary: np.ndarray
    loop: np.ndarray
    channels: list[str]


@dataclass
class FrequencyData:
    """Everything the report draws in the frequency domain."""

    f_hz: np.ndarray
    point: str
    transmissibility: list[AxisResponse] = field(default_factory=list)
    compliance: list[AxisResponse] = field(default_factory=list)
    loop: LoopShapes | None = None


def _pairs(labels_out, labels_in, out_fmt: str, in_fmt: str, names):
    pairs = []
    for ax, name in zip(AXES, names, strict=False):
        o, i = out_fmt.format(ax), in_fmt.format(ax)
        if o in labels_out and i in labels_in:
            pairs.append((name, o, i))
    return pairs


def axis_responses(ol, cl, pairs, f_hz, unit: str) -> list[AxisResponse]:
    """Open- and closed-loop responses for (name, output, input) ``pairs``.

    One response per system for all pairs: where the loop is evaluated by one LU solve per
    frequency (ill-conditioned eigenvectors, as on the ARIS loops), a solve per pair would
    repeat the factorization for every pair (12 per report: 3.3 s of a 10 s ARIS check).
    """
    if not pairs:
        return []
    outs = list(dict.fromkeys(o for _, o, _ in pairs))
    ins = list(dict.fromkeys(i for _, _, i in pairs))
    h_ol, h_cl = (response(sys, outs, ins, f_hz) for sys in (ol, cl))

    def row(o, i):
        kind = i.rsplit(":", 1)[0] + ":"
        cols = [j for j, name in enumerate(ins) if name.startswith(kind)]
        return np.sqrt(np.sum(np.abs(h_cl[:, outs.index(o), cols]) ** 2, axis=1))

    return [AxisResponse(name, o, i, unit, h_ol[:, outs.index(o), ins.index(i)],
                         h_cl[:, outs.index(o), ins.index(i)], row(o, i))
            for name, o, i in pairs]


def loop_shapes(model, controller, f_hz) -> LoopShapes:
    """Singular values of S, T = I - S and L = -K P at the plant input."""
    kp = input_loop(model, controller)
    g = response(kp, list(kp.output_labels), list(kp.input_labels), f_hz)
    eye = np.eye(g.shape[1])
    s = np.linalg.inv(eye[None] - g)
    sv = lambda m: np.linalg.svd(m, compute_uv=False)  # noqa: E731
    channels = [n.removeprefix("k:") for n in kp.output_labels]
    return LoopShapes(sv(s), sv(eye[None] - s), sv(-g), channels)


def isolation_pairs(outs, ins, point: str) -> tuple[list, list]:
    """(transmissibility, compliance) channel pairs: a_in / alpha_in and a_d / alpha_d to the
    acceleration at ``point`` and the angular acceleration, per axis."""
    trans = _pairs(outs, ins, f"a:{point}:{{}}", "w:a_in:{}", AXES)
    trans += _pairs(outs, ins, "a:alpha:{}", "w:alpha_in:{}", ("rx", "ry", "rz"))
    comp = _pairs(outs, ins, f"a:{point}:{{}}", "w:a_d:{}", AXES)
    comp += _pairs(outs, ins, "a:alpha:{}", "w:alpha_d:{}", ("rx", "ry", "rz"))
    return trans, comp


def frequency_data(model, controller, f_hz=None, point: str = "E") -> FrequencyData:
    """Transmissibility, compliance and loop shapes of a model and a controller.

    Parameters
    ----------
    model, controller : control.StateSpace or dict
        See :func:`~aris_ctl.analysis.closed_loop.close_loop`.
    f_hz : array, optional
        Frequencies in Hz; default :func:`log_grid` 1 mHz - 1 kHz, 100 per decade, plus the
        open- and closed-loop pole frequencies.
    point : str
        The flotor point whose acceleration is the isolation output (``a:<point>:*``).
    """
    model = as_statespace(model, "model")
    cl, ol = close_loop(model, controller), open_loop(model)
    if f_hz is None:
        f_hz = log_grid(extra_hz=np.concatenate([pole_frequencies_hz(cl),
                                                 pole_frequencies_hz(ol)]))
    f_hz = np.asarray(f_hz, dtype=float)
    trans, comp = isolation_pairs(list(cl.output_labels), list(cl.input_labels), point)
    both = axis_responses(ol, cl, trans + comp, f_hz, "-")
    return FrequencyData(
        f_hz=f_hz, point=point, transmissibility=both[:len(trans)],
        compliance=both[len(trans):], loop=loop_shapes(model, controller, f_hz),
    )
