"""One-third-octave bands (IEC 61260-1 / ANSI S1.11) and band RMS of a PSD.

aris-ctl uses **base-10** bands by default: octave ratio G = 10^(3/10), exact midband
frequencies f_m = 1000 Hz * G^(x/3) = 1000 * 10^(x/10) Hz for integer x, band edges
f_m * G^(+-1/6) = f_m * 10^(+-1/20). IEC 61260-1:2014 recommends base 10 (base 2 is allowed);
ANSI S1.11-2004 gives both. Base 10 also makes 0.01, 0.1, 1, 10 and 100 Hz, the corner
frequencies of the ISS vibratory requirement, exact band centers.

References
----------
.. [1] IEC 61260-1:2014, Electroacoustics - Octave-band and fractional-octave-band filters -
   Part 1: Specifications, eqs. (1)-(3) and Annex E (nominal midband frequencies).
.. [2] ANSI S1.11-2004, Specification for Octave-Band and Fractional-Octave-Band Analog and
   Digital Filters.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: IEC 61260-1 Annex E nominal one-third-octave midband frequencies within one decade.
NOMINAL_DECADE = (1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0)
EDGE = 1e-6  # relative inset of the sampled band edges


@dataclass(frozen=True)
class Bands:
    """A set of one-third-octave bands (all frequencies in Hz)."""

    index: np.ndarray  # band number x (f_m = 1000 Hz * G^(x/3))
    center: np.ndarray  # exact midband frequency
    lower: np.ndarray
    upper: np.ndarray
    nominal: tuple[str, ...]  # IEC nominal label, e.g. "0.0125", "3.15", "250"
    base: int

    def __len__(self) -> int:
        return len(self.center)


def octave_ratio(base: int) -> float:
    """G of IEC 61260-1: 10^(3/10) for base 10, 2 for base 2."""
    if base == 10:
        return 10 ** 0.3
    if base == 2:
        return 2.0
    raise ValueError("base must be 10 or 2")


def nominal_label(center: float) -> str:
    """IEC 61260-1 nominal midband frequency of an exact base-10 one-third-octave center."""
    exponent = int(np.floor(np.log10(center) + 1e-9))
    mantissa = center / 10.0**exponent
    nearest = min(NOMINAL_DECADE, key=lambda v: abs(np.log10(v / mantissa)))
    value = nearest * 10.0**exponent
    return f"{value:.6g}" if value < 1e6 else f"{value:.0f}"


def third_octave_bands(f_min: float = 0.01, f_max: float = 300.0, base: int = 10) -> Bands:
    """The bands that overlap [f_min, f_max]: upper edge above f_min, lower edge below f_max.

    Parameters
    ----------
    f_min, f_max : float
        Frequency range in Hz (defaults: the ISS vibratory requirement range 0.01-300 Hz,
        which gives 46 base-10 bands, centers 0.01 ... 316.2 Hz).
    base : {10, 2}
        IEC 61260-1 base system.

    Returns
    -------
    Bands

    Examples
    --------
    >>> b = third_octave_bands(0.9, 11)
    >>> b.nominal[:5], round(float(b.center[-1]), 12)
    (('1', '1.25', '1.6', '2', '2.5'), 10.0)
    >>> round(float(b.upper[0] / b.lower[0]), 6)  # base 10: 10**(1/10) wide
    1.258925
    """
    g = octave_ratio(base)
    if not 0 < f_min < f_max:
        raise ValueError("need 0 < f_min < f_max")
    x_lo = int(np.floor(3 * np.log(f_min / 1000.0) / np.log(g))) - 1
    x_hi = int(np.ceil(3 * np.log(f_max / 1000.0) / np.log(g))) + 1
    x = np.arange(x_lo, x_hi + 1)
    center = 1000.0 * g ** (x / 3.0)
    lower, upper = center * g ** (-1 / 6), center * g ** (1 / 6)
    keep = (upper > f_min * (1 + 1e-9)) & (lower < f_max * (1 - 1e-9))
    x, center, lower, upper = x[keep], center[keep], lower[keep], upper[keep]
    return Bands(x, center, lower, upper, tuple(nominal_label(c) for c in center), base)


def band_grid(bands: Bands, points_per_band: int = 48) -> np.ndarray:
    """A log-spaced frequency grid (Hz), ``points_per_band`` points in every band, edges shared."""
    grids = [np.geomspace(lo * (1 + EDGE), hi * (1 - EDGE), points_per_band)
             for lo, hi in zip(bands.lower, bands.upper, strict=False)]
    return np.unique(np.concatenate(grids))


def band_rms(freq_hz: np.ndarray, psd: np.ndarray, bands: Bands) -> np.ndarray:
    """RMS in every band of a one-sided PSD sampled on ``freq_hz``: sqrt(int_lo^hi G df).

    The integral is the trapezoid rule on the samples inside each band plus the band edges
    (log-log interpolation there); use :func:`band_grid` for accurate results.

    Parameters
    ----------
    freq_hz : array, increasing
    psd : array, shape (n,) or (n, m)
        One-sided PSD, e.g. (m/s^2)^2/Hz; columns are independent channels.

    Returns
    -------
    array, shape (n_bands,) or (n_bands, m)
    """
    f = np.asarray(freq_hz, dtype=float)
    g = np.asarray(psd, dtype=float)
    g2 = g.reshape(len(f), -1)
    out = np.zeros((len(bands), g2.shape[1]))
    for i, (lo, hi) in enumerate(zip(bands.lower, bands.upper, strict=False)):
        inside = (f > lo * (1 + EDGE)) & (f < hi * (1 - EDGE))
        ff = np.concatenate([[lo], f[inside], [hi]])
        # edge values from just inside the band: a PSD that steps at a band edge is
        # integrated as the step it is
        lo_in, hi_in = lo * (1 + EDGE), hi * (1 - EDGE)
        cols = [np.concatenate([[loglog_interp(lo_in, f, g2[:, j])], g2[inside, j],
                                [loglog_interp(hi_in, f, g2[:, j])]]) for j in range(g2.shape[1])]
        out[i] = [np.trapezoid(c, ff) for c in cols]
    rms = np.sqrt(np.maximum(out, 0.0))
    return rms[:, 0] if g.ndim == 1 else rms


def loglog_interp(fq, f, g):
    """Log-log interpolation of positive samples ``g(f)`` at ``fq``; 0 outside [f0, fN]."""
    fq = np.asarray(fq, dtype=float)
    g = np.asarray(g, dtype=float)
    positive = g > 0
    if positive.sum() < 2:
        return np.interp(fq, f, g, left=0.0, right=0.0)
    lg = np.interp(np.log(fq), np.log(f[positive]), np.log(g[positive]))
    out = np.exp(lg)
    return np.where((fq < f[0] * (1 - 1e-12)) | (fq > f[-1] * (1 + 1e-12)), 0.0, out)
