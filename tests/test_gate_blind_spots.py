"""Controllers that an environment-only, diagonal-only gate passed and a flight reviewer rejects.

* Sensor noise: the budgets and ISS bands are driven by the stator environment and by the
  measurement noise of ``controller`` (aris_ctl.analysis.noise).
* Cross-axis isolation: each flotor axis is judged for stator motion in the worst direction
  (the row norm of the transmissibility), not along its own axis alone.

The references are independent of aris_ctl's loop code: the responses are rebuilt with
python-control from the model and the controller, u = K (P u + n).
"""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from aris_ctl import build_model, load_config, synthesize_from_config
from aris_ctl.analysis.check import run_check
from aris_ctl.core.constants import MICRO_G

from .conftest import ROOT


@pytest.fixture(scope="module")
def mim_h2():
    config = load_config(ROOT / "configs" / "mim.yaml")
    model = build_model(config)
    result, _ = synthesize_from_config("h2", config, model)
    return config, model, result.K


def _with_noise_path(k: ct.StateSpace, gain: float, f0: float = 300.0, order: int = 4,
                     source: str = "y:rel_pos:z") -> ct.StateSpace:
    """k plus a band-pass (``order`` sections at ``f0`` Hz, zeta 0.5) from ``source`` to
    coils 5-8 (``gain`` A/m at the centre). At 300 Hz its loop gain is ~0.02, so margins and
    isolation do not move."""
    w0 = 2 * np.pi * f0
    bp = ct.ss(ct.tf([w0, 0], [1, w0, w0 ** 2]) ** order)
    iz = list(k.input_labels).index(source)
    b = np.zeros((bp.nstates, k.ninputs))
    b[:, iz] = bp.B[:, 0]
    c = np.zeros((k.noutputs, bp.nstates))
    c[4:, :] = gain * bp.C[0]
    a = np.block([[k.A, np.zeros((k.nstates, bp.nstates))],
                  [np.zeros((bp.nstates, k.nstates)), bp.A]])
    return ct.ss(a, np.vstack([k.B, b]), np.hstack([k.C, c]), k.D,
                 inputs=k.input_labels, outputs=k.output_labels)


def _band_rms_independent(model, k, lo_hz, hi_hz, noise_asd, axis="z"):
    """RMS of a_E.<axis> from white measurement noise over [lo, hi] Hz: u = K (P u + n)."""
    ys, us = list(k.input_labels), list(k.output_labels)
    p = model[ys, us]
    pa = model[[f"a:E:{axis}"], us]
    f = np.linspace(lo_hz, hi_hz, 4001)
    w = 2 * np.pi * f
    pf, kf, paf = (np.moveaxis(s.frequency_response(w).complex, -1, 0) for s in (p, k, pa))
    tn = paf @ np.linalg.solve(np.eye(len(us))[None] - kf @ pf, kf)    # n -> a_E
    psd = np.einsum("fij,j->fi", np.abs(tn) ** 2, noise_asd ** 2)[:, 0]
    return float(np.sqrt(np.trapezoid(psd, f)))


def test_shipped_design_meets_the_budgets_with_its_sensor_noise(mim_h2):
    config, model, k = mim_h2
    verdict = run_check(config, model, k)
    assert verdict.ok, verdict.failure_lines()


def test_a_controller_that_amplifies_sensor_noise_fails_current_and_iss(mim_h2):
    """The same loop margins and isolation, but 2e5 A/m from the position sensor to the coils
    at 300 Hz: with the config's 1 um/sqrt(Hz) the coils carry amps of noise and the 315 Hz
    band of a_E.z is ~6.7e4 ug against the 1800 ug ISS limit. An environment-only gate
    passed it."""
    config, model, k = mim_h2
    noisy = _with_noise_path(k, 2e5)
    verdict = run_check(config, model, noisy)
    failed = {r.name for r in verdict.requirements if not r.passed}
    assert "iss_vibratory.z" in failed and "budget.current.coil5" in failed
    assert not {"stability", "margins.gain", "margins.disk_input", "isolation.z"} & failed
    iss = next(r for r in verdict.requirements if r.name == "iss_vibratory.z")
    assert "315 Hz" in iss.where
    asd = np.array([1e-6] * 3 + [2e-6] * 3 + [MICRO_G] * 3)   # the config's noise figures
    order = ["y:rel_pos:x", "y:rel_pos:y", "y:rel_pos:z", "y:rel_rot:x", "y:rel_rot:y",
             "y:rel_rot:z", "y:acc:x", "y:acc:y", "y:acc:z"]
    asd = asd[[order.index(n) for n in noisy.input_labels]]
    edges = 315.0 * 10 ** (np.array([-0.05, 0.05]))   # base-10 one-third-octave band
    ref = _band_rms_independent(model, noisy, *edges, asd) / MICRO_G
    assert iss.value == pytest.approx(ref, rel=0.02), (iss.value, ref)


def test_a_controller_that_couples_stator_y_into_flotor_z_fails_isolation_z(mim_h2):
    """A 1 Hz band-pass from y.rel_pos.y to the vertical coils: the diagonal a_E.z / a_in.z
    hardly moves, but stator y motion reaches the flotor in z ~14 dB above the required
    attenuation at 1 Hz. isolation.z is judged on the row norm (worst stator direction)."""
    config, model, k = mim_h2
    coupled = _with_noise_path(k, -150.0, f0=1.0, order=1, source="y:rel_pos:y")
    verdict = run_check(config, model, coupled)
    row = next(r for r in verdict.requirements if r.name == "isolation.z")
    assert not row.passed and "worst stator direction" in row.where
    # independently: the row norm of a_E.z over w.a_in.{x,y,z} at the reported frequency
    f = float(row.where.split(" at ")[1].split(" Hz")[0])
    ys, us = list(coupled.input_labels), list(coupled.output_labels)
    w = 2 * np.pi * np.array([f])
    ins = ["w:a_in:x", "w:a_in:y", "w:a_in:z"]
    pyu, pyw = model[ys, us], model[ys, ins]
    pzu, pzw = model[["a:E:z"], us], model[["a:E:z"], ins]
    g = {n: s.frequency_response(w).complex[:, :, 0] for n, s in
         (("yu", pyu), ("yw", pyw), ("zu", pzu), ("zw", pzw), ("k", coupled))}
    u = np.linalg.solve(np.eye(len(us)) - g["k"] @ g["yu"], g["k"] @ g["yw"])
    t = g["zw"] + g["zu"] @ u
    assert row.value == pytest.approx(20 * np.log10(np.linalg.norm(t)), abs=0.05)
    assert row.value > row.limit + 6.0
    # the diagonal alone would have passed it
    assert 20 * np.log10(abs(t[0, 2])) < row.limit
