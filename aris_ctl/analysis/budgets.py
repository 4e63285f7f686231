"""Environment-driven predictions: flotor band RMS, displacement and current budgets.

The stator acceleration ``w:a_in:{x,y,z}`` is modelled as three independent stationary random
processes with one-sided PSDs G_j(f) (:mod:`.environment`). For any closed-loop output o,
G_o(f) = sum_j |H_oj(j 2 pi f)|^2 G_j(f) and RMS_o = sqrt(int G_o df) (trapezoid rule on a
one-third-octave-aligned log grid, 64 points per band, plus the pole frequencies). The peak
estimate is sigma x RMS (3 sigma for a Gaussian process).

References
----------
.. [1] Bendat, Piersol, *Random Data*, 4th ed., Wiley 2010, sec. 6.1 (output PSD of a linear
   system driven by uncorrelated inputs).
.. [2] SSP 41000 / PIMS one-third-octave band RMS (see :mod:`.requirements`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import control as ct
import numpy as np

from ..core.constants import AXES
from .bands import Bands, band_grid, band_rms, third_octave_bands
from .environment import EnvironmentPSD
from .freqresp import pole_frequencies_hz, response


@dataclass
class BandPrediction:
    """One-third-octave band RMS (m/s^2) per axis: stator environment and predicted flotor."""

    bands: Bands
    stator: dict[str, np.ndarray]
    flotor: dict[str, np.ndarray]
    flotor_open: dict[str, np.ndarray]
    point: str
    source: str


@dataclass
class BudgetItem:
    name: str  # e.g. "rel_disp.x", "current.coil3"
    output: str  # closed-loop output label
    rms: float
    peak: float  # sigma x rms
    unit: str


@dataclass
class Budgets:
    displacement: list[BudgetItem]
    current: list[BudgetItem]
    acceleration: list[BudgetItem]
    sigma: float
    f_range_hz: tuple[float, float]
    # d:<point>:* outputs of the loop (analysis.check adds them): the named flotor points
    points: list[BudgetItem] = field(default_factory=list)


def _inputs(sys) -> list[str]:
    return [f"w:a_in:{ax}" for ax in AXES if f"w:a_in:{ax}" in sys.input_labels]


def output_psd(sys: ct.StateSpace, outputs: list[str], env: EnvironmentPSD, f_hz) -> np.ndarray:
    """PSD of each output, shape (len(f_hz), len(outputs)), (unit of output)^2/Hz: the
    stator environment and, where ``sys`` has the inputs, the sensor noise of ``env.noise``
    (:mod:`.noise`), all independent."""
    ins = _inputs(sys)
    labels = set(sys.input_labels)
    noise = [i for i in env.noise if i in labels and env.noise[i] > 0]
    h = response(sys, outputs, ins + noise, f_hz)
    f = np.asarray(f_hz, float)
    g = np.column_stack([env.at(f, i.split(":")[-1]) for i in ins]
                        + [np.full(f.shape, env.noise[i]) for i in noise])
    return np.einsum("foj,fj->fo", np.abs(h) ** 2, g)


def environment_grid(env: EnvironmentPSD, sys: ct.StateSpace | None = None,
                     points_per_band: int = 64) -> tuple[np.ndarray, Bands]:
    """Integration grid over the environment's range, aligned with base-10 band edges."""
    bands = third_octave_bands(float(env.freq_hz[0]), float(env.freq_hz[-1]), 10)
    f = band_grid(bands, points_per_band)
    if sys is not None:
        extra = pole_frequencies_hz(sys)
        f = np.unique(np.concatenate([f, extra[(extra > f[0]) & (extra < f[-1])]]))
    f = f[(f >= env.freq_hz[0]) & (f <= env.freq_hz[-1])]
    return f, bands


def predict_bands(closed, opened, env: EnvironmentPSD, bands: Bands,
                  point: str = "E") -> BandPrediction:
    """Band RMS of the stator environment and of the flotor acceleration ``a:<point>:*``."""
    f = band_grid(bands, 48)
    outs = [f"a:{point}:{ax}" for ax in AXES if f"a:{point}:{ax}" in closed.output_labels]
    axes = [o.split(":")[-1] for o in outs]
    g_cl, g_ol = output_psd(closed, outs, env, f), output_psd(opened, outs, env, f)
    stator = {ax: band_rms(f, env.at(f, ax), bands) for ax in axes}
    flotor = {ax: band_rms(f, g_cl[:, i], bands) for i, ax in enumerate(axes)}
    flotor_open = {ax: band_rms(f, g_ol[:, i], bands) for i, ax in enumerate(axes)}
    return BandPrediction(bands, stator, flotor, flotor_open, point, env.source)


def rms(sys: ct.StateSpace, outputs: list[str], env: EnvironmentPSD) -> np.ndarray:
    """RMS of each output over the environment's frequency range."""
    f, _ = environment_grid(env, sys)
    return np.sqrt(np.trapezoid(output_psd(sys, outputs, env, f), f, axis=0))


def _items(labels, values, sigma, unit, fmt) -> list[BudgetItem]:
    return [BudgetItem(fmt(lab), lab, float(values[lab]), float(sigma * values[lab]), unit)
            for lab in labels]


def budgets(closed: ct.StateSpace, env: EnvironmentPSD, sigma: float = 3.0,
            point: str = "E") -> Budgets:
    """Relative displacement (``x:x_a:*``, else ``y:rel_pos:*``), coil current (``u:*``) and
    flotor acceleration RMS and sigma-peak from the environment."""
    outs = list(closed.output_labels)
    disp = [f"x:x_a:{ax}" for ax in AXES if f"x:x_a:{ax}" in outs] or [
        f"y:rel_pos:{ax}" for ax in AXES if f"y:rel_pos:{ax}" in outs]
    cur = [o for o in outs if o.startswith("u:")]
    acc = [f"a:{point}:{ax}" for ax in AXES if f"a:{point}:{ax}" in outs]
    pts = [o for o in outs if o.startswith("d:")]
    last = lambda lab: lab.split(":")[-1]  # noqa: E731
    labels = list(dict.fromkeys(disp + cur + acc + pts))
    # one response for every budget output: one LU per frequency, not one per kind
    values = dict(zip(labels, rms(closed, labels, env), strict=True)) if labels else {}
    return Budgets(
        displacement=_items(disp, values, sigma, "m", lambda s: f"rel_disp.{last(s)}"),
        current=_items(cur, values, sigma, "A", lambda s: f"current.{last(s)}"),
        acceleration=_items(acc, values, sigma, "m/s^2", lambda s: f"accel.{last(s)}"),
        sigma=sigma, f_range_hz=(float(env.freq_hz[0]), float(env.freq_hz[-1])),
        points=_items(pts, values, sigma, "m", lambda s: "rel_disp." + ".".join(
            s.split(":")[1:])))
