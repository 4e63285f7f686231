"""Stator disturbance environment (config ``disturbances.environment``) as one-sided PSDs.

The section is validated by :mod:`aris_ctl.config.sections.environment`. Band RMS levels are
spread flat over each band (base-10 one-third-octave edges around the given centers). The
environment is the stator translational acceleration ``w.a_in`` at the flotor home mass
center; stator angular acceleration is taken as zero.

The shipped ``iss_representative`` environment is **representative, not measured**: a
synthetic one-third-octave spectrum with the shape PIMS reports for ISS racks (below the
requirement in the quasi-steady region, exceeding it by about 3-10x between 1 and 100 Hz where
crew, fans, pumps and structural modes dominate), see DeLombard & McPherson, *Microgravity
Environment Description Handbook*, NASA TM-107486 (1997), and Jules et al., NASA/TM-2006-213896.
Replace it with measured PIMS data for a real design.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..config.sections.environment import AXES, UG, Environment
from ..config.sections.requirements import G0, IssVibratoryRequirement
from .bands import loglog_interp, octave_ratio, third_octave_bands

REPRESENTATIVE_SOURCE = (
    "representative ISS environment (synthetic, NOT measured): one-third-octave RMS = "
    "factor(f) x the 1.8 ug ISS requirement, factor 0.5 below 0.1 Hz rising to 5 at 1-50 Hz, "
    "10 in the 16-25 Hz bands (equipment tones), 2 at 300 Hz; shape after PIMS ISS summaries "
    "(NASA TM-107486, NASA/TM-2006-213896)")


@dataclass(frozen=True)
class EnvironmentPSD:
    """Stator acceleration PSD per axis, (m/s^2)^2/Hz, sampled on ``freq_hz``."""

    freq_hz: np.ndarray
    psd: dict[str, np.ndarray]
    source: str
    # white sensor noise: input label w:n:<measurement> -> one-sided PSD (SI^2/Hz), an input
    # of the loops built from analysis.noise.with_noise_inputs (empty: environment alone)
    noise: dict[str, float] = field(default_factory=dict)

    def at(self, f_hz, axis: str) -> np.ndarray:
        """Log-log interpolated PSD at ``f_hz`` (0 outside the tabulated range)."""
        return loglog_interp(f_hz, self.freq_hz, self.psd[axis])


def representative_factor(f_hz) -> np.ndarray:
    """Ratio of the representative environment to the 1.8 ug requirement (see module doc)."""
    f = np.asarray(f_hz, dtype=float)
    pts_f = [0.01, 0.1, 1.0, 50.0, 300.0]
    pts_v = [0.5, 0.5, 5.0, 5.0, 2.0]
    fac = np.exp(np.interp(np.log(f), np.log(pts_f), np.log(pts_v)))
    return np.where((f > 14.0) & (f < 28.0), 10.0, fac)


def representative_band_rms() -> tuple[np.ndarray, np.ndarray]:
    """Band centers (Hz) and band RMS (ug) of the shipped representative ISS environment."""
    bands = third_octave_bands(0.01, 300.0, 10)
    req = IssVibratoryRequirement().limit_rms(bands.center) / UG
    return bands.center, req * representative_factor(bands.center)


def _bands_to_psd(centers, levels_ug: dict[str, np.ndarray]):
    half = octave_ratio(10) ** (1 / 6)
    lo, hi = centers / half, centers * half
    # flat within each band: a step PSD sampled just inside both edges
    f = np.ravel(np.column_stack([lo * (1 + 1e-7), hi * (1 - 1e-7)]))
    psd = {ax: np.repeat((np.asarray(v) * UG) ** 2 / (hi - lo), 2) for ax, v in levels_ug.items()}
    return f, psd


def environment_psd(env: Environment) -> EnvironmentPSD:
    """The environment as per-axis stator acceleration PSDs in (m/s^2)^2/Hz."""
    if env.psd_g2_per_hz is not None:
        t = env.psd_g2_per_hz
        f = np.asarray(t.frequency_hz, dtype=float)
        psd = {ax: np.asarray(t.column(ax), dtype=float) * G0**2 for ax in AXES}
        return EnvironmentPSD(f, psd, env.source or "config: disturbances.environment PSD")
    if env.band_rms_ug is not None:
        t = env.band_rms_ug
        centers = np.asarray(t.centers_hz, dtype=float)
        f, psd = _bands_to_psd(centers, {ax: t.column(ax) for ax in AXES})
        return EnvironmentPSD(f, psd, env.source or "config: disturbances.environment bands")
    centers, levels = representative_band_rms()
    f, psd = _bands_to_psd(centers, {ax: levels for ax in AXES})
    return EnvironmentPSD(f, psd, env.source or REPRESENTATIVE_SOURCE)
