"""Section-7 time responses and input handling of the closed loop."""

import numpy as np
import pytest

from aris_ctl.analysis.closed_loop import close_loop
from aris_ctl.analysis.timeresp import section7_responses
from aris_ctl.core.errors import ConfigError
from aris_ctl.core.signals import from_ct_list
from aris_ctl.testing.examples import pd_controller, sdof_isolator, zero_controller


def test_impulse_force_matches_seed_truth_model():
    # ARIS seed sec. 7.1: m = 811.94 kg, wn = 0.7346 rad/s, no damping, F = A e^{-dt}
    # (A = 444.82 N, d = 100 /s); exact: x'' + wn^2 x = (A/m) e^{-dt} from rest,
    # x(t) = A / (m (d^2 + wn^2)) (e^{-dt} - cos(wn t) + (d / wn) sin(wn t))
    m, wn, amp, d = 811.94, 0.7346, 444.82, 100.0
    model = sdof_isolator(mass=m, inertia=226.34, fn_hz=wn / (2 * np.pi), zeta=0.0)
    cl = close_loop(model, zero_controller(model))
    runs = {r.name: r for r in section7_responses(cl, m, 226.34 * np.eye(3), duration=20.0)}
    x, t = runs["impulse_force"].outputs["x:x_a:y"], runs["impulse_force"].t
    exact = amp / (m * (d**2 + wn**2)) * (np.exp(-d * t) - np.cos(wn * t) + d / wn * np.sin(wn * t))
    peak = np.abs(exact).max()
    assert np.abs(x - exact).max() <= 1e-12 * peak  # measured 9.3e-14
    # the seed's d >> wn approximation (the impulse A/d): x ~ A/(m d wn) sin(wn t)
    assert peak == pytest.approx(amp / (m * d * wn), rel=3e-4)  # measured 2.8e-5
    assert np.abs(runs["impulse_force"].outputs["x:x_a:y"][0]) < 1e-12  # starts at rest
    assert set(runs) == {"impulse_force", "sine_force", "impulse_moment", "base_translation",
                         "base_rotation"}
    # base translation X sin(wt) at w = wn, undamped: resonant growth of the relative motion
    rel = runs["base_translation"].outputs["x:x_a:y"]
    assert np.abs(rel[-200:]).max() > np.abs(rel[:200]).max()


def test_npz_dict_controller_and_bad_signal_names():
    model = sdof_isolator()
    k = pd_controller(1.0, 2.0)
    as_dict = {"A": k.A, "B": k.B, "C": k.C, "D": k.D,
               "input_names": from_ct_list(k.input_labels),
               "output_names": from_ct_list(k.output_labels)}
    a, b = close_loop(model, k), close_loop(model, as_dict)
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(a.A)),
                               np.sort_complex(np.linalg.eigvals(b.A)))
    as_dict["input_names"] = ["y.nonexistent.x"] + as_dict["input_names"][1:]
    with pytest.raises(ConfigError) as err:
        close_loop(model, as_dict)
    assert "y.nonexistent.x" in str(err.value)
