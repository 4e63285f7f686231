"""Frequency weights as transfer functions, and their config schema.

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

Frequencies are bare numbers in rad/s or strings with a unit (``"0.1 Hz"``, ``"2 rad/s"``);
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

import re
from typing import Literal

import control
import numpy as np
from pydantic import BaseModel, ConfigDict, field_validator, model_validator

MAX_DB = 400.0
_FREQ = re.compile(r"^\s*([-+0-9.eE]+)\s*(hz|rad/s|rad/sec|1/s)?\s*$", re.IGNORECASE)


def frequency(value) -> float:
    """A frequency in rad/s from a bare number (rad/s) or ``"<x> Hz"`` / ``"<x> rad/s"``.

    Raises
    ------
    ValueError
        Unreadable value or unit.
    """
    if isinstance(value, bool):
        raise ValueError("expected a frequency (number in rad/s or '<x> Hz')")
    if isinstance(value, (int, float)):
        if not np.isfinite(value) or abs(value) > 1e20:
            raise ValueError(f"frequency {value!r} must be finite (|x| <= 1e20)")
        return float(value)
    m = _FREQ.match(str(value))
    if not m:
        raise ValueError(f"cannot read {value!r} as a frequency ('<x> Hz' or '<x> rad/s')")
    try:
        x = float(m.group(1))
    except ValueError:
        raise ValueError(f"cannot read {value!r} as a frequency ('<x> Hz' or '<x> rad/s')") \
            from None
    if not np.isfinite(x) or abs(x) > 1e20:
        raise ValueError(f"frequency {value!r} must be finite (|x| <= 1e20)")
    unit = (m.group(2) or "rad/s").lower()
    return 2 * np.pi * x if unit == "hz" else x


def db(value: float) -> float:
    """Decibels (20 log10) -> absolute gain."""
    return float(10.0 ** (value / 20.0))


def constant(gain: float = 1.0) -> control.TransferFunction:
    """W(s) = gain."""
    return control.tf([float(gain)], [1.0])


def lowpass(corner, gain: float = 1.0, order: int = 1) -> control.TransferFunction:
    """W(s) = gain (wc / (s + wc))^order; DC gain ``gain``."""
    wc = frequency(corner)
    return control.tf([float(gain)], [1.0]) * control.tf([wc], [1.0, wc]) ** int(order)


def highpass(corner, gain: float = 1.0, order: int = 1) -> control.TransferFunction:
    """W(s) = gain (s / (s + wc))^order; high-frequency gain ``gain``."""
    wc = frequency(corner)
    return control.tf([float(gain)], [1.0]) * control.tf([1.0, 0.0], [1.0, wc]) ** int(order)


def bandpass(low, high, gain: float = 1.0) -> control.TransferFunction:
    """W(s) = gain s wh / ((s + wl)(s + wh)); about ``gain`` between wl and wh."""
    wl, wh = frequency(low), frequency(high)
    if not wh > wl:
        raise ValueError("bandpass needs high > low")
    return control.tf([float(gain) * wh, 0.0], np.polymul([1.0, wl], [1.0, wh]))


def shelf(corner, dc_gain: float, hf_gain: float) -> control.TransferFunction:
    """W(s) = hf (s + wc dc/hf) / (s + wc): gain ``dc_gain`` at DC, ``hf_gain`` at high f."""
    wc = frequency(corner)
    return control.tf([hf_gain, wc * dc_gain], [1.0, wc])


def zpk(zeros, poles, gain: float = 1.0) -> control.TransferFunction:
    """W(s) = gain prod(s - z) / prod(s - p); roots in rad/s or ``"<x> Hz"`` strings."""
    z = [frequency(v) if not isinstance(v, complex) else v for v in zeros]
    p = [frequency(v) if not isinstance(v, complex) else v for v in poles]
    if len(z) > len(p):
        raise ValueError("a weight must be proper (no more zeros than poles)")
    num = np.real_if_close(np.poly(z)) if z else np.array([1.0])
    den = np.real_if_close(np.poly(p)) if p else np.array([1.0])
    return control.tf(float(gain) * np.atleast_1d(num), np.atleast_1d(den))


class WeightSpec(BaseModel):
    """Config form of a weight (see the module docstring for the shapes)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    shape: Literal["constant", "lowpass", "highpass", "bandpass", "shelf", "zpk", "tf"] = \
        "constant"
    gain: float | None = None
    gain_db: float | None = None
    corner: float | str | None = None
    low: float | str | None = None
    high: float | str | None = None
    order: int = 1
    dc_gain: float | None = None
    hf_gain: float | None = None
    zeros: list[float | str] = []
    poles: list[float | str] = []
    num: list[float] | None = None
    den: list[float] | None = None

    @field_validator("corner", "low", "high")
    @classmethod
    def _freq(cls, v):
        if v is not None:
            w = frequency(v)
            if not w > 0:
                raise ValueError("corner frequencies must be positive")
        return v

    @field_validator("gain_db")
    @classmethod
    def _db(cls, v):
        # 20 log10: 400 dB is a gain of 1e20, the one number rule's bound (10**(10000/20)
        # overflows a float)
        if v is not None and not (np.isfinite(v) and abs(v) <= MAX_DB):
            raise ValueError(f"gain_db must be finite with |gain_db| <= {MAX_DB:g} dB")
        return v

    @field_validator("gain", "dc_gain", "hf_gain")
    @classmethod
    def _finite_gain(cls, v):
        if v is not None and not (np.isfinite(v) and abs(v) <= 1e20):
            raise ValueError("gains must be finite (|gain| <= 1e20)")
        return v

    @field_validator("num", "den")
    @classmethod
    def _finite_coefficients(cls, v):
        if v is not None and not all(np.isfinite(x) and abs(x) <= 1e20 for x in v):
            raise ValueError("coefficients must be finite (|c| <= 1e20)")
        return v

    @field_validator("order")
    @classmethod
    def _order(cls, v):
        if not 1 <= v <= 6:
            raise ValueError("order must be between 1 and 6")
        return v

    @model_validator(mode="after")
    def _check(self):
        if self.gain is not None and self.gain_db is not None:
            raise ValueError("give 'gain' or 'gain_db', not both")
        need = {"lowpass": ("corner",), "highpass": ("corner",), "bandpass": ("low", "high"),
                "shelf": ("corner", "dc_gain", "hf_gain"), "tf": ("num", "den")}
        for key in need.get(self.shape, ()):
            if getattr(self, key) is None:
                raise ValueError(f"a {self.shape} weight needs '{key}'")
        w = self.tf()
        poles = control.poles(w)
        if poles.size and np.max(poles.real) >= 0:
            raise ValueError("a weight must be stable (poles in the open left half plane); "
                             "use a small corner instead of an integrator")
        num, den = w.num[0][0], w.den[0][0]
        if len(np.trim_zeros(num, "f")) > len(np.trim_zeros(den, "f")):
            raise ValueError("a weight must be proper")
        return self

    def absolute_gain(self) -> float:
        if self.gain_db is not None:
            return db(self.gain_db)
        return 1.0 if self.gain is None else float(self.gain)

    def tf(self) -> control.TransferFunction:
        """The weight as a python-control TransferFunction."""
        k = self.absolute_gain()
        if self.shape == "constant":
            return constant(k)
        if self.shape == "lowpass":
            return lowpass(self.corner, k, self.order)
        if self.shape == "highpass":
            return highpass(self.corner, k, self.order)
        if self.shape == "bandpass":
            return bandpass(self.low, self.high, k)
        if self.shape == "shelf":
            return shelf(self.corner, self.dc_gain * k, self.hf_gain * k)
        if self.shape == "zpk":
            return zpk(self.zeros, self.poles, k)
        return control.tf(k * np.asarray(self.num, float), np.asarray(self.den, float))


def weight(spec) -> control.TransferFunction:
    """A weight from a WeightSpec, a dict, a number (constant) or a TransferFunction."""
    if isinstance(spec, control.TransferFunction):
        return spec
    if isinstance(spec, control.StateSpace):
        return control.ss2tf(spec)
    if isinstance(spec, (int, float)):
        return constant(float(spec))
    if isinstance(spec, dict):
        spec = WeightSpec(**spec)
    return spec.tf()


def diag_weight(w, n: int, inputs: list[str], outputs: list[str]) -> control.StateSpace:
    """n copies of the SISO weight ``w`` as one named, minimal StateSpace."""
    sys = control.ss(weight(w))
    blocks = [sys] * n
    big = control.append(*blocks) if n > 1 else sys
    return control.ss(big.A, big.B, big.C, big.D, inputs=inputs, outputs=outputs)
