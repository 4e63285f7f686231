"""The margin gate: loop-at-a-time, disk, delay and sampled-data margins, judged by default.

References are independent of aris_ctl's margin code: the perturbed loops are rebuilt with
python-control in tests/robust_probe.py, disk margins on a dense grid, delays as Pade.
"""

import control as ct
import numpy as np
import pytest

from aris_ctl.analysis.check import analyze, run_check
from aris_ctl.analysis.robust_margins import delay_margin, disk_margin
from aris_ctl.analysis.sampled_loop import sampled_stability
from aris_ctl.config.sections.requirements import parse_requirements
from aris_ctl.core.errors import ConfigError
from aris_ctl.testing.examples import pd_controller, sdof_isolator

from .robust_probe import perturbed_max_real


class _cfg:
    def __init__(self, requirements=None, controller=None):
        self.requirements = requirements
        self.controller = controller
        self.disturbances = {}
        self.units = "si"
        self.name = "gate-test"


def _rolled_off(gain: float = 1.0) -> ct.StateSpace:
    """PD centering on position/rotation with a 2nd-order 5 Hz roll-off on every coil."""
    wn = 2 * np.pi * 0.05
    pd = pd_controller(kp=20 * wn**2, kd=2 * 0.7 * 20 * wn, kr=0.6 * wn**2,
                       krd=2 * 0.7 * 0.6 * wn, force_constant=2.0)
    pd = pd[list(pd.output_labels), [n for n in pd.input_labels if not n.startswith("y:acc")]]
    wc = 2 * np.pi * 5.0
    lp = ct.ss(ct.tf([wc**2], [1, 1.4 * wc, wc**2]))
    roll = ct.append(*([lp] * 6))
    k = gain * ct.ss(roll) * ct.ss(pd)
    return ct.ss(k.A, k.B, k.C, k.D, inputs=pd.input_labels, outputs=pd.output_labels)


def _probe_parts(model, k):
    g = model[list(k.input_labels), list(k.output_labels)]
    return ct.ss(g.A, g.B, g.C, g.D), ct.ss(k.A, k.B, k.C, k.D)


def test_gain_margin_of_half_a_db_fails_and_is_named():
    # axes are decoupled: scaling coil1's row of K moves only coil1's loop-at-a-time margin
    model = sdof_isolator(mass=20.0, fn_hz=0.01, zeta=0.05)
    k0 = _rolled_off()
    gm0 = next(m for m in analyze(_cfg(), model, k0).margins.loops
               if m.channel == "u:coil1").gain_margin_db
    assert 6 < gm0 < 60
    scale = np.ones(6)
    scale[0] = 10 ** ((gm0 - 0.5) / 20)
    k = ct.ss(k0.A, k0.B, np.diag(scale) @ k0.C, np.diag(scale) @ k0.D,
              inputs=k0.input_labels, outputs=k0.output_labels)
    res = run_check(_cfg(), model, k)
    assert res.exit_code == 1
    gain = next(r for r in res.requirements if r.name == "margins.gain")
    assert not gain.passed and gain.value == pytest.approx(0.5, abs=9e-15)  # measured 8.9e-16
    # the SISO axis x: its input (coil1) and output (rel_pos.x) breaks give the same margin
    assert gain.where.split(":")[0] in ("u.coil1", "y.rel_pos.x")
    assert any(line.startswith("FAIL margins.gain") for line in res.failure_lines())
    # independently: +0.6 dB on coil1 destabilizes, +0.4 dB does not
    g, kk = _probe_parts(model, k)
    for db, unstable in ((0.6, True), (0.4, False)):
        gains = np.ones(6)
        gains[0] = 10 ** (db / 20)
        assert (perturbed_max_real(g, kk, gains) > 0) == unstable


def test_margin_defaults_are_judged_and_loosening_needs_the_flag():
    res = run_check(_cfg(), sdof_isolator(fn_hz=0.01), _rolled_off())
    names = {r.name for r in res.requirements}
    assert {"margins.gain", "margins.phase", "margins.disk_input", "margins.delay",
            "margins.sampled_data"} <= names
    # the output disk mixes units (m, rad, m/s^2): reported, not judged
    assert "margins.disk_output" not in names
    assert "margins.disk_output" in {r.name for r in res.info}
    with pytest.raises(ConfigError) as err:
        parse_requirements({"margins": {"gain_db": 3}})
    assert err.value.path.startswith("requirements.margins") and "loosened" in str(err.value)
    with pytest.raises(ConfigError):
        parse_requirements({"margins": {"enabled": False}})
    parse_requirements({"margins": {"gain_db": 10, "phase_deg": 45}})  # tightening is free
    res = run_check(_cfg({"margins": {"gain_db": 3, "loosened": True}}),
                    sdof_isolator(fn_hz=0.01), _rolled_off())
    gain = next(r for r in res.requirements if r.name == "margins.gain")
    assert "LOOSENED" in gain.detail and "gain_db" in gain.detail


def _random_loop(seed):
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(5, 5))
    a -= (np.max(np.linalg.eigvals(a).real) + 0.5) * np.eye(5)  # stable, slowest pole -0.5
    g = ct.ss(a, rng.normal(size=(5, 3)), rng.normal(size=(3, 5)), np.zeros((3, 3)))
    # small enough that the loop stays stable (asserted below), large enough to matter
    k = ct.ss([], [], [], 0.03 * rng.normal(size=(3, 3)))
    return g, k


def _named(g, k):
    ins = [f"u:coil{i + 1}" for i in range(g.ninputs)]
    outs = [f"y:acc:{a}" for a in "xyz"][:g.noutputs]
    model = ct.ss(g.A, g.B, g.C, g.D, inputs=ins, outputs=outs)
    ctrl = ct.ss(k.A, k.B, k.C, k.D, inputs=outs, outputs=ins) if k.nstates else \
        ct.ss([], [], [], k.D, inputs=outs, outputs=ins)
    return model, ctrl


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_disk_margin_is_the_exact_peak_of_s_minus_half(seed):
    g, k = _random_loop(seed)
    model, ctrl = _named(g, k)
    assert np.max(np.linalg.eigvals(ct.feedback(g, k, sign=+1).A).real) < 0
    d = disk_margin(model, ctrl, "input")
    f = np.logspace(-3, 3, 20000)
    kj = np.asarray(k.D)
    worst = max(np.linalg.svd(np.linalg.inv(np.eye(3) - kj @ g(2j * np.pi * x))
                              - 0.5 * np.eye(3), compute_uv=False)[0] for x in f)
    assert 1 / d.alpha >= worst * (1 - 1e-9)       # exact peak >= any grid value
    assert 1 / d.alpha == pytest.approx(worst, rel=1e-3)


def test_delay_margin_matches_pade_bisection():
    model = sdof_isolator(mass=20.0, fn_hz=0.01, zeta=0.05)
    k = _rolled_off(3.0)
    tau = delay_margin(model, k).seconds
    g, kk = _probe_parts(model, k)
    assert perturbed_max_real(g, kk, delay=0.97 * tau) < 0
    assert perturbed_max_real(g, kk, delay=1.03 * tau) > 0


def test_sampled_data_of_an_integrator_loop_matches_the_closed_form():
    # P = b/s, K = -k (static): ZOH gives x+ = x + T b u, one sample of delay:
    # z^2 - z + k b T = 0, unstable for k b T > 1.
    b, T = 2.0, 1e-3
    model = ct.ss([[0.0]], [[b]], [[1.0]], [[0.0]], inputs=["u:coil1"], outputs=["y:acc:x"])
    for kbt in (0.9, 1.1):
        k = ct.ss([], [], [], [[-kbt / (b * T)]], inputs=["y:acc:x"], outputs=["u:coil1"])
        res = sampled_stability(model, k, 1 / T, T)
        expected = max(abs(np.roots([1, -1, kbt])))
        assert res.max_abs_pole == pytest.approx(expected, rel=1e-9)
        assert res.stable == (kbt < 1)


def test_delay_margin_sees_a_crossover_far_above_the_loop_poles():
    # L = k wp/(s + wp) with k = 1e4, wp = 2 pi 10 Hz: crossover ~100 kHz, pole 10 Hz;
    # a delay margin of (pi/2 + ...)/wc ~ 1.6 us, not the value of a grid that stops early
    wp, k = 2 * np.pi * 10.0, 1e4
    model = ct.ss([[-wp]], [[wp]], [[1.0]], [[0.0]], inputs=["u:coil1"], outputs=["y:acc:x"])
    ctrl = ct.ss([], [], [], [[-k]], inputs=["y:acc:x"], outputs=["u:coil1"])
    wc = wp * np.sqrt(k**2 - 1)
    expected = (np.pi - np.arctan(wc / wp)) / wc
    assert delay_margin(model, ctrl).seconds == pytest.approx(expected, rel=1e-6)


# configs/aris.yaml's design before its flight-loop redesign: no implementation lag in the
# design plant, +40 dB/dec current weight from 80 Hz, no coil disturbance
_ARIS_BEFORE = [
    ("design:\n  implementation_delay: true\n", "design:\n"),
    ('current: {weight: {shape: zpk, zeros: ["-0.3 Hz", "-400 Hz"], poles: ["-60 Hz", '
     '"-3000 Hz"], gain: 214.5}}',
     'current: {weight: {shape: zpk, zeros: ["-0.3 Hz", "-80 Hz"], poles: ["-3000 Hz", '
     '"-3000 Hz"], gain: 5.25e+4}}'),
    ('    input: {weight: {shape: highpass, corner: "15 Hz", order: 2, gain: 2.0e-3}}', ""),
]


@pytest.mark.slow
def test_sampled_disk_rejects_a_design_whose_delay_margin_passes(tmp_path):
    """The gap the sampled disk closes: the old ARIS h2 design tolerates 2.8 ms of delay on
    every coil (>= 2 x 1 ms + T/2) and has 6.4 dB of continuous disk, yet with the 1.5 ms of
    its own 1 kHz loop inside, the simultaneous disk is 1.5 dB. The gate's value is the disk
    of ``check --discrete`` on the same controller discretized at full order."""
    from aris_ctl.config import load_config
    from aris_ctl.digital.discretize import discretize
    from aris_ctl.models import build_model_with_info
    from aris_ctl.synthesis.problem import synthesize_from_config

    from .conftest import ROOT

    text = (ROOT / "configs" / "aris.yaml").read_text()
    for new, old in _ARIS_BEFORE:
        assert text.count(new) == 1, new
        text = text.replace(new, old)
    path = tmp_path / "aris_before.yaml"
    path.write_text(text)
    config = load_config(path)
    model = build_model_with_info(config)[0]
    k = synthesize_from_config("h2", config, model)[0].controller
    judged = {r.name: r for r in run_check(config, model, k).requirements}
    assert judged["margins.delay"].passed and judged["margins.disk_input"].passed
    assert judged["margins.sampled_data"].passed  # stable when sampled, but:
    disk = judged["margins.sampled_disk"]
    assert not disk.passed and disk.value < 3.0
    flown = {r.name: r for r in run_check(config, model, discretize(k, 1000.0)).requirements}
    assert disk.value == pytest.approx(flown["margins.disk_input"].value, abs=1e-6)


def test_analysis_is_remembered_by_content_and_recomputed_on_any_change():
    """analyze() returns the same Analysis for the same content (a fresh copy of the model
    and controller, as check after synthesize loads them) and a new one when the controller,
    the grid or the config changes; a config it cannot dump is never remembered."""
    model, k = sdof_isolator(fn_hz=0.01), _rolled_off()
    first = analyze(None, model, k)
    copy_m, copy_k = (ct.ss(s.A.copy(), s.B.copy(), s.C.copy(), s.D.copy(),
                            inputs=list(s.input_labels), outputs=list(s.output_labels))
                      for s in (model, k))
    assert analyze(None, copy_m, copy_k) is first
    louder = _rolled_off(gain=1.0 + 1e-12)
    assert analyze(None, model, louder) is not first
    assert analyze(None, model, k, f_hz=np.logspace(-3, 2, 50)) is not first
    assert analyze(_cfg(), model, k) is not analyze(_cfg(), model, k)


def test_gain_margin_counts_the_crossing_at_zero_frequency():
    """Closed form: G = 1/(s + 1), u = 0.5 y (positive feedback), L = -K G, L(0) = -0.5 and
    Im L(jw) > 0 for every w > 0: no grid sign change, yet a gain of 2 (6.02 dB) puts the
    closed-loop pole at s = 0."""
    from aris_ctl.analysis.robust_margins import classical_from_response

    def h(f):
        return -0.5 / (2j * np.pi * np.asarray(f) + 1.0)

    f = np.logspace(-5, 3, 400)
    gm, f_gm, _, _ = classical_from_response(h(f), f, lambda x: complex(h(x)))
    assert gm == pytest.approx(20 * np.log10(2.0), rel=1e-12) and f_gm == 0.0
    assert classical_from_response(h(f), f)[0] == np.inf      # the grid alone misses it
    # an integrator (h(0) infinite) has no finite crossing there
    gm_int = classical_from_response(-1 / (2j * np.pi * f), f,
                                     lambda x: complex(-1 / (2j * np.pi * x)))[0]
    assert gm_int == np.inf
