"""Weight specifications: the config form of a frequency weight (no section of its own).

Validates every weight mapping of ``design:`` (``performance.*.weight``, ``disturbances.*.
weight``, ``noise.*``, ``mixsyn.w1``-``w3``, ``lqg`` shaping weights, ``mu.weights``,
``rolloff``) and ``uncertainty.unmodelled``: the keys ``shape``, ``gain``/``gain_db``,
``corner``, ``low``, ``high``, ``order``, ``dc_gain``, ``hf_gain``, ``zeros``, ``poles``,
``num`` and ``den``. Frequencies are bare numbers in rad/s or quantities (``"0.1 Hz"``,
``"100 mHz"``, ``"2 rad/s"``) converted by the project's pint path
(:mod:`aris_ctl.config.quantities`). The shapes, and how weights interact, are described in
:mod:`aris_ctl.design.weights`, which turns a spec into a transfer function.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, field_validator, model_validator

from .. import quantities as q

if TYPE_CHECKING:
    pass

MAX_DB = 400.0
MAX_GAIN = 1e20
NEEDS = {"lowpass": ("corner",), "highpass": ("corner",), "bandpass": ("low", "high"),
         "shelf": ("corner", "dc_gain", "hf_gain"), "tf": ("num", "den")}


def db(value: float) -> float:
    """Decibels (20 log10) -> absolute gain."""
    return float(10.0 ** (value / 20.0))


class WeightSpec(BaseModel):
    """Config form of a weight (see :mod:`aris_ctl.design.weights` for the shapes).

    Frequencies are SI (rad/s) once validated; :meth:`coefficients` gives W(s) as numerator
    and denominator coefficients in s, which the validation checks for stability and
    properness.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    shape: Literal["constant", "lowpass", "highpass", "bandpass", "shelf", "zpk", "tf"] = \
        "constant"
    gain: float | None = None
    gain_db: float | None = None
    corner: q.Frequency | None = None
    low: q.Frequency | None = None
    high: q.Frequency | None = None
    order: int = 1
    dc_gain: float | None = None
    hf_gain: float | None = None
    zeros: list[q.Frequency] = []
    poles: list[q.Frequency] = []
    num: list[float] | None = None
    den: list[float] | None = None

    @field_validator("corner", "low", "high")
    @classmethod
    def _freq(cls, v):
        if v is not None and not v > 0:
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
    def _finite_gain(cls, v, info):
        if v is not None and not (np.isfinite(v) and abs(v) <= MAX_GAIN):
            raise ValueError("gains must be finite (|gain| <= 1e20)")
        # a weight is a magnitude: a negative gain only flips its sign (the same design, a
        # silently different meaning), a zero one removes the channel or puts a zero on the
        # imaginary axis (shelf dc_gain 0: use a highpass); gain_db reaches any level > 0
        if v is not None and not v > 0:
            raise ValueError(f"{info.field_name} must be positive (a weight magnitude > 0)")
        return v

    @field_validator("num", "den")
    @classmethod
    def _finite_coefficients(cls, v):
        if v is not None and not all(np.isfinite(x) and abs(x) <= MAX_GAIN for x in v):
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
        for key in NEEDS.get(self.shape, ()):
            if getattr(self, key) is None:
                raise ValueError(f"a {self.shape} weight needs '{key}'")
        if self.shape == "bandpass" and not self.high > self.low:
            raise ValueError("bandpass needs high > low")
        if self.shape == "zpk" and len(self.zeros) > len(self.poles):
            raise ValueError("a weight must be proper (no more zeros than poles)")
        num, den = self.coefficients()
        if not den.size:
            raise ValueError("den must have a nonzero coefficient")
        poles = np.roots(den)
        if poles.size and np.max(poles.real) >= 0:
            raise ValueError("a weight must be stable (poles in the open left half plane); "
                             "use a small corner instead of an integrator")
        if num.size > den.size:
            raise ValueError("a weight must be proper")
        return self

    def absolute_gain(self) -> float:
        """The gain factor: ``gain``, or ``gain_db`` as an absolute gain, or 1."""
        if self.gain_db is not None:
            return db(self.gain_db)
        return 1.0 if self.gain is None else float(self.gain)

    def coefficients(self) -> tuple[np.ndarray, np.ndarray]:
        """W(s) = num(s) / den(s): coefficients in s (highest power first, leading zeros off)."""
        num, den = _shape_coefficients(self, self.absolute_gain())
        return (np.trim_zeros(np.atleast_1d(np.asarray(num, float)), "f"),
                np.trim_zeros(np.atleast_1d(np.asarray(den, float)), "f"))


def _shape_coefficients(spec: WeightSpec, k: float):
    """(num, den) of each shape, before trimming (the formulas of design.weights)."""
    n = int(spec.order)
    if spec.shape == "constant":
        return [k], [1.0]
    if spec.shape == "lowpass":  # k (wc / (s + wc))^n
        return [k * spec.corner**n], np.poly([-spec.corner] * n)
    if spec.shape == "highpass":  # k (s / (s + wc))^n
        return k * np.poly([0.0] * n), np.poly([-spec.corner] * n)
    if spec.shape == "bandpass":  # k s wh / ((s + wl)(s + wh))
        return [k * spec.high, 0.0], np.polymul([1.0, spec.low], [1.0, spec.high])
    if spec.shape == "shelf":  # hf (s + wc dc / hf) / (s + wc)
        return [spec.hf_gain * k, spec.corner * (spec.dc_gain * k)], [1.0, spec.corner]
    if spec.shape == "zpk":  # k prod(s - z) / prod(s - p)
        num = np.real_if_close(np.poly(spec.zeros)) if spec.zeros else np.array([1.0])
        den = np.real_if_close(np.poly(spec.poles)) if spec.poles else np.array([1.0])
        return k * np.atleast_1d(num), np.atleast_1d(den)
    return k * np.asarray(spec.num, float), np.asarray(spec.den, float)
