"""Section-7 time responses and input handling of the closed loop."""

from pathlib import Path
from types import SimpleNamespace

import control as ct
import numpy as np
import pytest

from aris_ctl.analysis.closed_loop import close_loop
from aris_ctl.analysis.scenario_response import ScenarioPlant, input_vector
from aris_ctl.analysis.timeresp import section7_responses
from aris_ctl.config.sections.scenarios import SECTION7, section7_scenarios
from aris_ctl.core.errors import ConfigError
from aris_ctl.core.signals import from_ct_list, to_ct
from aris_ctl.testing.examples import pd_controller, sdof_isolator, zero_controller

ROOT = Path(__file__).resolve().parents[1]


def _seed_flotor(m=811.94, j=226.34):
    return SimpleNamespace(flotor=SimpleNamespace(mass=m, inertia_matrix=lambda: j * np.eye(3)))


def test_impulse_force_matches_seed_truth_model():
    # ARIS seed sec. 7.1: m = 811.94 kg, wn = 0.7346 rad/s, no damping, F = A e^{-dt}
    # (A = 444.82 N, d = 100 /s); exact: x'' + wn^2 x = (A/m) e^{-dt} from rest,
    # x(t) = A / (m (d^2 + wn^2)) (e^{-dt} - cos(wn t) + (d / wn) sin(wn t))
    m, wn, amp, d = 811.94, 0.7346, 444.82, 100.0
    model = sdof_isolator(mass=m, inertia=226.34, fn_hz=wn / (2 * np.pi), zeta=0.0)
    cl = close_loop(model, zero_controller(model))
    runs = {r.scenario.name: r for r in section7_responses(cl, _seed_flotor(), duration=20.0,
                                                             samples=2001)}
    x, t = runs["impulse_force"].output("x.x_a.y"), runs["impulse_force"].time
    exact = amp / (m * (d**2 + wn**2)) * (np.exp(-d * t) - np.cos(wn * t) + d / wn * np.sin(wn * t))
    peak = np.abs(exact).max()
    assert np.abs(x - exact).max() <= 1e-12 * peak  # measured 9.3e-14
    np.testing.assert_array_equal(runs["impulse_force"].response, x)  # along the axis y
    # the seed's d >> wn approximation (the impulse A/d): x ~ A/(m d wn) sin(wn t)
    assert peak == pytest.approx(amp / (m * d * wn), rel=3e-4)  # measured 2.8e-5
    assert np.abs(x[0]) < 1e-12  # starts at rest
    assert list(runs) == ["impulse_force", "sine_force", "impulse_moment", "base_translation",
                          "base_rotation"]
    # base translation X sin(wt) at w = wn, undamped: resonant growth of the relative motion
    # (X w^2 sin(wt) on an undamped pole: x = X (sin wt - wt cos wt) / 2 from rest)
    base = runs["base_translation"]
    w, big_x = base.scenario.frequency, base.scenario.amplitude
    exact = big_x * (np.sin(w * t) - w * t * np.cos(w * t)) / 2
    assert np.abs(base.output("x.x_a.y") - exact).max() <= 1e-10 * np.abs(exact).max()
    rel = base.output("x.x_a.y")
    assert np.abs(rel[-200:]).max() > np.abs(rel[:200]).max()


def test_section7_defaults_come_from_the_scenario_objects():
    scen = {s.name: s for s in section7_scenarios()}
    assert [d["name"] for d in SECTION7] == list(scen)
    assert scen["impulse_force"].amplitude == 444.82 and scen["impulse_force"].decay == 100.0
    assert scen["impulse_moment"].amplitude == 135.58
    assert scen["sine_force"].amplitude == 13.34 and scen["sine_force"].frequency == 0.7346
    assert scen["base_translation"].amplitude == 0.00635
    assert scen["base_rotation"].frequency == 0.4241
    # the impulses (decay 100 1/s) are sampled 10 times per 2 pi / d: 9551 samples over 60 s
    assert all(s.axis == [0.0, 1.0, 0.0] and s.duration == 60.0 and s.samples ==
               (9551 if s.kind.startswith("impulse") else 6001) for s in scen.values())
    assert "eq. 60" in scen["impulse_force"].description


def test_section7_takes_the_configs_scenarios():
    from aris_ctl.config import load_config

    config = load_config(ROOT / "configs" / "aris.yaml")
    chosen = {s.name: s for s in section7_scenarios(config)}
    # configs/aris.yaml: 1 Hz base translation, frequency_ratio 1 for the sine force
    assert chosen["base_translation"].frequency == pytest.approx(2 * np.pi)
    assert chosen["sine_force"].frequency_ratio == 1.0
    assert chosen["impulse_force"].samples == 9551   # 3001 raised: 10 per 2 pi / (100 1/s)


def _reference(closed, scenario, t, mass, inertia):
    """Independent of the module: python-control on the same closed loop and the same input."""
    ins = list(closed.input_labels)
    n = np.asarray(scenario.axis)
    kind = scenario.kind
    gain, group = {"impulse_force": (n / mass, "w:a_d"), "sine_force": (n / mass, "w:a_d"),
                   "impulse_moment": (np.linalg.solve(inertia, n), "w:alpha_d"),
                   "base_translation": (n, "w:a_in"), "base_rotation": (n, "w:alpha_in")}[kind]
    b = np.zeros(len(ins))
    for ax, v in zip("xyz", gain, strict=True):
        b[ins.index(f"{group}:{ax}")] = v * scenario.amplitude
    if kind.startswith("impulse"):  # exact: the impulse response of the loop * 1 / (s + d)
        filt = ct.ss([[-scenario.decay]], [[1.0]], b[:, None], np.zeros((len(ins), 1)))
        r = ct.impulse_response(ct.series(filt, closed), T=t)
        return np.atleast_2d(np.squeeze(r.outputs)).T
    # sinusoids: forced_response interpolates the input linearly between samples (error
    # (w dt)^2 / 12 of the amplitude: 4.5e-6 at dt = 0.01 s), so on a grid 10x finer
    w = scenario.frequency
    fine = np.linspace(0.0, t[-1], 10 * (len(t) - 1) + 1)
    wave = np.sin(w * fine) * (-w**2 if scenario.is_base_motion else 1.0)
    r = ct.forced_response(closed, T=fine, U=np.outer(b, wave))
    return r.outputs[:, ::10].T


def _pd_loop():
    """A 20 kg, 0.6 kg m^2 isolator under a PD centering loop: (closed loop, m, j)."""
    m, j = 20.0, 0.6
    wn = 2 * np.pi * 0.004
    model = sdof_isolator(mass=m, inertia=j, fn_hz=0.002, zeta=0.05)
    k = pd_controller(kp=20 * wn**2, kd=2 * 0.7 * 20 * wn, kr=0.6 * wn**2,
                      krd=2 * 0.7 * 0.6 * wn)
    return close_loop(model, k), m, j


@pytest.mark.parametrize("case", ["sdof_pd", "seed"])
def test_section7_matches_python_control_on_the_same_loop(case):
    if case == "seed":
        m, j = 811.94, 226.34
        model = sdof_isolator(mass=m, inertia=j, fn_hz=0.7346 / (2 * np.pi), zeta=0.02)
        cl = close_loop(model, zero_controller(model))
    else:
        cl, m, j = _pd_loop()
    for run in section7_responses(cl, mass=m, inertia=j * np.eye(3), duration=30.0,
                                  samples=3001, start="rest"):
        labels = list(cl.output_labels)
        ref = _reference(cl, run.scenario, run.time, m, j * np.eye(3))
        ref = ref[:, [labels.index(to_ct(n)) for n in run.output_names]]
        peak = np.abs(ref).max(axis=0)
        worst = np.max(np.abs(run.outputs - ref).max(axis=0) / np.where(peak > 0, peak, 1))
        assert worst <= 1e-6, (run.scenario.name, worst)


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


def test_section7_sinusoids_start_in_the_periodic_steady_state_on_a_stable_loop():
    """On a stable loop the sinusoids are the steady state: y(t) = Re(G(jw) b c e^{jwt}),
    checked against the loop's frequency response (control.evalfr), and no drift."""
    cl, m, j = _pd_loop()
    labels = list(cl.output_labels)
    runs = section7_responses(cl, mass=m, inertia=j * np.eye(3), duration=30.0, samples=301)
    sines = [r for r in runs if not r.scenario.kind.startswith("impulse")]
    assert len(sines) == 3 and all(r.scenario.start == "steady" for r in sines)
    for run in sines:
        coef, s = run.scenario.exponent()
        plant = ScenarioPlant(cl, m, j * np.eye(3), None, None)
        bvec, names = input_vector(plant, run.scenario)
        b = np.zeros(len(labels_in := list(cl.input_labels)))
        for name, value in zip(names, bvec, strict=True):
            b[labels_in.index(to_ct(name))] = value
        rows = [labels.index(to_ct(n)) for n in run.output_names]
        g = np.asarray(ct.evalfr(cl, s))[rows] @ b
        ref = np.real(np.outer(coef * np.exp(s * run.time), g))
        peak = np.abs(ref).max(axis=0)
        err = np.abs(run.outputs - ref).max(axis=0) / np.where(peak > 0, peak, 1)
        assert err.max() <= 5e-12, (run.scenario.name, err.max())  # measured 4.0e-13
    rest = section7_responses(cl, mass=m, inertia=j * np.eye(3), duration=30.0, samples=301,
                              start="rest")
    assert all(r.scenario.start == "rest" for r in rest)

