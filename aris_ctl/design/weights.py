"""Frequency weights as transfer functions; their config schema is
:class:`aris_ctl.config.sections.weights.WeightSpec`.

A weight is one SISO transfer function, applied to every channel of a signal group (e.g. the
three axes of the flotor acceleration). Ways to give one in a config::

    {shape: constant, gain: 1e3}                      # W(s) = 1e3
    {shape: lowpass, corner: "0.1 Hz", gain_db: 60}   # 1e3 * wc / (s + wc)
    {shape: lowpass, corner: 2.0, order: 2}           # corner in rad/s (bare number)
    {shape: highpass, corner: "10 Hz", gain: 2}       # 2 * s / (s + wc)
    {shape: bandpass, low: "0.01 Hz", high: "10 Hz"}  # s wh / ((s + wl)(s + wh))
    {shape: shelf, corner: "1 Hz", dc_gain: 100, hf_gain: 0.01}  # hf (s + a)/(s + wc)
    {shape: zpk, zeros: ["-1 Hz"], poles: [-1e-3, -100], gain: 5}  # roots in rad/s or Hz
    {shape: tf, num: [1, 2], den: [1, 3, 2]}          # coefficients in s (rad/s)

Frequencies are bare numbers in rad/s or strings with a unit (``"0.1 Hz"``, ``"100 mHz"``,
``"2 rad/s"``), read by the project's one pint path (:func:`aris_ctl.core.units.to_si`);
``Hz`` means cycles per second and is multiplied by 2 pi. Gains are absolute (``gain``) or in
decibels (``gain_db``, 20 log10). Weights must be stable (H2 and H-infinity synthesis need
their poles in the open left half plane; use a small corner instead of a pure integrator).

Implicit frequency weighting (Hampton; Whorton)
-----------------------------------------------
Relative position, velocity and acceleration of the flotor are kinematically linked: the
acceleration is s^2 times the position. A *constant* weight on the relative position
(rattlespace) is therefore the same as a weight proportional to 1/s^2 on the relative
acceleration, a constant weight on the rate is a 1/s weight on the acceleration, and so on.
The weights one writes on different outputs thus do not act independently: weighting the
position with a constant already penalizes low-frequency acceleration strongly (40 dB per
decade towards DC), which competes with the acceleration weight that is meant to enforce
isolation. Choose the weights together, compare them on a common (acceleration) scale, and
prefer frequency-shaped weights that make each penalty dominate only in its own band: the
acceleration weight (isolation) in the band of interest, the rattlespace weight only near DC
where the stator drifts, the current weight at high frequency (actuator and noise limits).

References
----------
.. [1] R. D. Hampton, "Controller design for microgravity vibration isolation systems",
   (and the MIM/ARIS TMs): implicit frequency weighting in LQ designs.
.. [2] M. S. Whorton, "g-LIMIT: a microgravity vibration isolation system for the
   International Space Station", AIAA 2001; H2 design with kinematically linked weights.
"""

from __future__ import annotations

import control

from ..config.sections.weights import WeightSpec, db
from ..core.units import to_si

__all__ = ["bandpass", "constant", "db", "diag_weight", "frequency", "highpass", "lowpass",
           "shelf", "weight", "zpk"]


def frequency(value) -> float:
    """A frequency in rad/s from a bare number (rad/s) or a quantity (``"100 mHz"``).

    Raises
    ------
    ValueError
        Unreadable value, or a unit that is not a frequency.
    """
    return to_si(value, "frequency")


def constant(gain: float = 1.0) -> control.TransferFunction:
    """W(s) = gain."""
    return weight(WeightSpec(shape="constant", gain=gain))


def lowpass(corner, gain: float = 1.0, order: int = 1) -> control.TransferFunction:
    """W(s) = gain (wc / (s + wc))^order; DC gain ``gain``."""
    return weight(WeightSpec(shape="lowpass", corner=corner, gain=gain, order=order))


def highpass(corner, gain: float = 1.0, order: int = 1) -> control.TransferFunction:
    """W(s) = gain (s / (s + wc))^order; high-frequency gain ``gain``."""
    return weight(WeightSpec(shape="highpass", corner=corner, gain=gain, order=order))


def bandpass(low, high, gain: float = 1.0) -> control.TransferFunction:
    """W(s) = gain s wh / ((s + wl)(s + wh)); about ``gain`` between wl and wh."""
    return weight(WeightSpec(shape="bandpass", low=low, high=high, gain=gain))


def shelf(corner, dc_gain: float, hf_gain: float) -> control.TransferFunction:
    """W(s) = hf (s + wc dc/hf) / (s + wc): gain ``dc_gain`` at DC, ``hf_gain`` at high f."""
    return weight(WeightSpec(shape="shelf", corner=corner, dc_gain=dc_gain, hf_gain=hf_gain))


def zpk(zeros, poles, gain: float = 1.0) -> control.TransferFunction:
    """W(s) = gain prod(s - z) / prod(s - p); roots in rad/s or quantities (``"-1 Hz"``)."""
    return weight(WeightSpec(shape="zpk", zeros=list(zeros), poles=list(poles), gain=gain))


def weight(spec) -> control.TransferFunction:
    """A weight from a WeightSpec, a dict, a number (constant) or a TransferFunction.

    Raises
    ------
    pydantic.ValidationError
        (a ValueError) for a dict that is not a valid weight spec.
    """
    if isinstance(spec, control.TransferFunction):
        return spec
    if isinstance(spec, control.StateSpace):
        return control.ss2tf(spec)
    if isinstance(spec, (int, float)):
        return control.tf([float(spec)], [1.0])
    if isinstance(spec, dict):
        spec = WeightSpec(**spec)
    num, den = spec.coefficients()
    return control.tf(num if num.size else [0.0], den)


def diag_weight(w, n: int, inputs: list[str], outputs: list[str]) -> control.StateSpace:
    """n copies of the SISO weight ``w`` as one named, minimal StateSpace."""
    sys = control.ss(weight(w))
    blocks = [sys] * n
    big = control.append(*blocks) if n > 1 else sys
    return control.ss(big.A, big.B, big.C, big.D, inputs=inputs, outputs=outputs)
