"""Order reduction, discretization, sampled-data check and export (issue 12).

Reference values: Tustin (with pre-warping) and ZOH equivalents of a second-order section
against their closed forms (Franklin, Powell, Workman, Digital Control of Dynamic Systems,
3rd ed., secs. 4.3, 6.3); balanced truncation within twice the tail of the Hankel singular
values (Enns 1984; Glover 1984) and above the first truncated one; the fundamental-harmonic
sampled-data response against an independent fine-step simulation of the hybrid loop.
"""

from __future__ import annotations

import json
import shutil
import subprocess

import control as ct
import numpy as np
import pytest
import scipy.linalg as la
from typer.testing import CliRunner

from aris_ctl.analysis.check import run_check
from aris_ctl.analysis.sampled_loop import sampled_loop
from aris_ctl.app.cli import app
from aris_ctl.core.errors import ConfigError
from aris_ctl.core.fastfreq import freqresp
from aris_ctl.core.io import load_npz, named_statespace, save_npz
from aris_ctl.core.signals import from_ct_list
from aris_ctl.digital.discretize import discretize
from aris_ctl.digital.export import rounded
from aris_ctl.digital.sections import controller_sections, sections_response
from aris_ctl.synthesis.reduction import reduce_controller
from aris_ctl.testing.examples import pd_controller, sdof_isolator

from .conftest import ROOT

MIM = str(ROOT / "configs" / "mim.yaml")
WN, ZETA = 2 * np.pi * 5.0, 0.2


def run(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def second_order():
    return ct.ss(ct.tf([WN**2], [1, 2 * ZETA * WN, WN**2]), inputs=["y:rel_pos:x"],
                 outputs=["u:coil1"])


def sdof_pd():
    wn = 2 * np.pi * 0.5
    return sdof_isolator(), pd_controller(kp=20 * wn**2, kd=2 * 0.7 * 20 * wn, kr=0.6 * wn**2,
                                          krd=2 * 0.7 * 0.6 * wn)


def save_controller(path, k):
    save_npz(path, {"kind": "controller"}, A=k.A, B=k.B, C=k.C, D=k.D,
             input_names=from_ct_list(k.input_labels),
             output_names=from_ct_list(k.output_labels))


@pytest.mark.parametrize("prewarp_hz", [None, 40.0])
def test_tustin_of_second_order_section_matches_closed_form(prewarp_hz):
    T = 1 / 200.0
    kd = discretize(second_order(), 200.0, "tustin", prewarp_hz)
    wp = 2 * np.pi * prewarp_hz if prewarp_hz else None
    c = wp / np.tan(wp * T / 2) if wp else 2 / T
    z = np.exp(1j * np.linspace(0.01, 3.1, 50))
    closed = WN**2 * (z + 1) ** 2 / (c**2 * (z - 1) ** 2 + 2 * ZETA * WN * c * (z - 1) * (z + 1)
                                     + WN**2 * (z + 1) ** 2)
    got = freqresp(kd.A, kd.B, kd.C, kd.D, z)[:, 0, 0]
    assert np.max(np.abs(got - closed)) < 1e-10
    if wp:  # pre-warped: exact at the pre-warping frequency
        h_c = WN**2 / ((1j * wp) ** 2 + 2 * ZETA * WN * 1j * wp + WN**2)
        h_d = freqresp(kd.A, kd.B, kd.C, kd.D, np.exp(1j * wp * T))[0, 0, 0]
        assert abs(h_d - h_c) < 1e-10 * abs(h_c)


def test_zoh_of_second_order_section_is_exact_step_response():
    """ZOH equivalent: its step response is the continuous one at t = kT (closed form)."""
    T = 1 / 100.0
    kd = discretize(second_order(), 100.0, "zoh")
    k = np.arange(60)
    wd = WN * np.sqrt(1 - ZETA**2)
    t = k * T
    closed = 1 - np.exp(-ZETA * WN * t) * (np.cos(wd * t) + ZETA / np.sqrt(1 - ZETA**2)
                                            * np.sin(wd * t))
    x, y = np.zeros(kd.nstates), []
    for _ in k:
        y.append(float((kd.C @ x + kd.D @ [1.0])[0]))
        x = kd.A @ x + kd.B @ [1.0]
    assert np.max(np.abs(np.array(y) - closed)) < 1e-12
    # and the double integrator's classic form T^2 (z + 1) / (2 (z - 1)^2)
    di = discretize(ct.ss(ct.tf([1], [1, 0, 0]), inputs=["y:a"], outputs=["u:b"]), 100.0, "zoh")
    z = np.exp(1j * np.linspace(0.05, 3.0, 20))
    ref = T**2 * (z + 1) / (2 * (z - 1) ** 2)
    assert np.max(np.abs(freqresp(di.A, di.B, di.C, di.D, z)[:, 0, 0] / ref - 1)) < 1e-9


def test_matched_is_siso_only_and_maps_poles():
    kd = discretize(second_order(), 100.0, "matched")
    p = np.sort_complex(np.linalg.eigvals(kd.A))
    pc = np.roots([1, 2 * ZETA * WN, WN**2])
    assert np.allclose(p, np.sort_complex(np.exp(pc / 100.0)), atol=1e-12)
    assert abs(freqresp(kd.A, kd.B, kd.C, kd.D, [1.0])[0, 0, 0] - 1.0) < 1e-9  # DC matched
    _, k = sdof_pd()
    with pytest.raises(Exception, match="SISO"):
        discretize(k, 100.0, "matched")


def test_balanced_truncation_within_twice_the_tail_on_a_catalog_plant():
    plant = sdof_isolator(zeta=0.3)
    g = plant[[n for n in plant.output_labels if n.startswith("y:")],
              [n for n in plant.input_labels if n.startswith("u:")]]
    for order in (2, 4, 6, 8, 10):
        red = reduce_controller(g, order)
        assert red.order == order and red.unstable_states == 0
        tail = red.hsv[order:]
        assert red.bound == pytest.approx(2 * tail.sum(), rel=1e-12)
        # Glover: sigma_{r+1} <= ||G - G_r||_inf <= 2 sum(tail)
        assert tail[0] * (1 - 1e-6) <= red.error_inf <= red.bound * (1 + 1e-6)


def test_unstable_part_is_kept_exactly():
    rng = np.random.default_rng(3)
    stable = ct.rss(8, 2, 2, strictly_proper=True)
    a = la.block_diag(np.asarray(stable.A) - 0.5 * np.eye(8), [[0.3]])
    b = np.vstack([stable.B, rng.standard_normal((1, 2))])
    c = np.hstack([stable.C, rng.standard_normal((2, 1))])
    k = ct.ss(a, b, c, np.zeros((2, 2)), inputs=["y:a", "y:b"], outputs=["u:a", "u:b"])
    red = reduce_controller(k, 4)
    assert red.unstable_states == 1 and red.order == 4
    p = np.linalg.eigvals(red.controller.A)
    assert np.min(np.abs(p - 0.3)) < 1e-9
    assert red.error_inf <= red.bound * (1 + 1e-6)
    with pytest.raises(Exception, match="between 1"):
        reduce_controller(k, 0)


def test_fundamental_harmonic_response_matches_a_hybrid_simulation():
    """Independent fine-step simulation of plant + sampler + K_d + delay + hold."""
    model, k = sdof_pd()
    fs, f0 = 20.0, 1.3
    kd = discretize(k, fs)
    loop = sampled_loop(model, kd, 1 / fs)
    T, sub = 1 / fs, 100
    h = T / sub
    p = loop.plant
    pin, pout = list(p.input_labels), list(p.output_labels)
    cu, cw = [pin.index(n) for n in kd.output_labels], pin.index("w:a_in:x")
    ry, ro = [pout.index(n) for n in kd.input_labels], pout.index("a:E:x")
    a, b, c, d = (np.asarray(m, float) for m in (p.A, p.B, p.C, p.D))
    n, nu = a.shape[0], len(cu)
    big = np.zeros((n + nu + 1, n + nu + 1))
    big[:n, :n], big[:n, n:n + nu], big[:n, -1] = a, b[:, cu], b[:, cw]
    e = la.expm(big * h)
    phi, gu, gw = e[:n, :n], e[:n, n:n + nu], e[:n, -1]
    x, xk, held = np.zeros(n), np.zeros(kd.nstates), np.zeros(nu)
    periods = 26  # 20 s: an integer number of periods of f0 and of samples
    steps = int(round(periods / f0 * fs))
    ts, zs = [], []
    for kstep in range(steps):
        t0 = kstep * T
        w0 = np.sin(2 * np.pi * f0 * t0)
        y = c[ry] @ x + d[ry][:, cu] @ held + d[ry, cw] * w0
        new = kd.C @ xk + kd.D @ y  # computed now, applied at the next sample (delay 1)
        xk = kd.A @ xk + kd.B @ y
        for j in range(sub):
            t = t0 + j * h
            wt = np.sin(2 * np.pi * f0 * (t + h / 2))
            ts.append(t)
            zs.append(c[ro] @ x + d[ro, cu] @ held + d[ro, cw] * np.sin(2 * np.pi * f0 * t))
            x = phi @ x + gu @ held + gw * wt
        held = np.asarray(new).ravel()
    ts, zs = np.array(ts), np.array(zs)
    keep = ts >= ts[-1] - 10 / f0 - 1e-9
    basis = np.column_stack([np.sin(2 * np.pi * f0 * ts[keep]), np.cos(2 * np.pi * f0 * ts[keep])])
    sc, cc = np.linalg.lstsq(basis, zs[keep], rcond=None)[0]
    sim = sc + 1j * cc  # response to sin = Im(e^{jwt}): H = sc + j cc
    frf = loop.frf(["a:E:x"], ["w:a_in:x"], [f0])[0, 0, 0]
    assert abs(sim - frf) < 2e-2 * abs(frf), (sim, frf)


def test_check_rejects_a_sampled_unstable_controller_naming_the_reason(tmp_path):
    model, k = sdof_pd()
    assert run_check(None, model, discretize(k, 1000.0)).stable
    bad = run_check(None, model, discretize(k, 5.0))
    assert not bad.ok and not bad.stable
    first = bad.failure_lines()[0]
    assert first.startswith("FAIL stability: sampled-data loop at 5 Hz")
    assert "unstable at this sample rate" in first and "max |z| = 1.1" in first
    names = [r.name for r in bad.requirements]
    assert "margins.sampled_data" in names and "isolation.x" in names  # nothing skipped


def test_discrete_check_reaches_the_continuous_margins_at_a_high_rate(mim_config):
    """At 20 kHz with one sample of delay the discrete-loop margins approach the continuous."""
    from aris_ctl.analysis.check import analyze
    from aris_ctl.models import build_model

    model = build_model(mim_config)
    cfg = mim_config.model_copy(update={"controller": {"sample_rate": "20000 Hz",
                                                       "computational_delay": "50 us"}})
    k = _mim_h2(mim_config)
    cont, disc = analyze(mim_config, model, k), analyze(cfg, model, discretize(k, 20000.0))
    assert disc.sampled is not None and cont.sampled is None
    pm_c = min(m.phase_margin_deg for m in cont.margins.loops)
    pm_d = min(m.phase_margin_deg for m in disc.margins.loops)
    assert pm_d < pm_c and pm_c - pm_d < 2.0  # 50 us + T/2 at the crossover: about 1 degree
    assert abs(disc.margins.multiloop_disk_gain_margin_db
               - cont.margins.multiloop_disk_gain_margin_db) < 0.3


def test_a_discrete_controller_at_another_rate_than_the_config_fails(mim_config):
    """The config's controller.sample_rate is the flight computer's: the same design
    discretized at 2 kHz and judged against the 1 kHz config FAILs, naming both rates; at
    1 kHz no rate row is added (the requirement count of a matching file is unchanged)."""
    from aris_ctl.models import build_model

    model, k = build_model(mim_config), _mim_h2(mim_config)
    at_config = run_check(mim_config, model, discretize(k, 1000.0))
    assert "controller.sample_rate" not in [r.name for r in at_config.requirements]
    other = run_check(mim_config, model, discretize(k, 2000.0))
    row = next(r for r in other.requirements if r.name == "controller.sample_rate")
    assert not row.passed and not other.ok
    assert "2000 Hz" in row.where and "1000 Hz" in row.where


_CACHE = {}


def _mim_h2(config):
    if "k" not in _CACHE:
        from aris_ctl.models import build_model_with_info
        from aris_ctl.synthesis.problem import synthesize_from_config

        result, _ = synthesize_from_config("h2", config, build_model_with_info(config)[0])
        _CACHE["k"] = result.controller
    return _CACHE["k"]


def test_single_precision_keeps_the_loop_stable_and_the_response_close(mim_config):
    """Tolerance: sigma_max(K - K_float) <= 1e-3 sigma_max(K) (floored at -60 dB of the peak)
    on 1 mHz .. Nyquist, and the sampled loop with float coefficients stays stable with
    |z|max within 1e-6 of the double one."""
    from aris_ctl.digital.export import precision_report
    from aris_ctl.models import build_model

    model = build_model(mim_config)
    k = _mim_h2(mim_config)
    kd = discretize(reduce_controller(k, 30).controller, 1000.0)
    report = precision_report(kd, controller_sections(kd))
    assert report["ss_float_max_relative_error"] < 1e-3
    assert report["sos_double_max_relative_error"] < 1e-5
    z64 = sampled_loop(model, kd, 1e-3, 1000.0).max_abs_pole()
    z32 = sampled_loop(model, rounded(kd), 1e-3, 1000.0).max_abs_pole()
    assert z64 < 1 and z32 < 1 and abs(z32 - z64) < 1e-6


def test_export_set_and_the_c_code_reproduces_the_test_vector(tmp_path):
    _, k = sdof_pd()
    src = tmp_path / "K.npz"
    save_controller(src, k)
    out = tmp_path / "flight"
    r = run("export", src, "--rate", "200", "--json", "-o", out)
    assert r.exit_code == 0, r.output
    summary = json.loads(r.stdout)
    names = {p.split("/")[-1] for p in summary["files"]}
    assert names == {"K_d.npz", "K_d.json", "aris_ctl_controller.h", "aris_ctl_controller.c",
                     "test_vector.csv", "manifest.json"}
    data = load_npz(out / "K_d.npz")
    assert float(data["dt"]) == pytest.approx(1 / 200.0)
    kd = named_statespace(data)
    assert kd.dt == pytest.approx(1 / 200.0) and list(kd.input_labels) == list(k.input_labels)
    js = json.loads((out / "K_d.json").read_text())
    assert len(js["sos"]) == kd.noutputs * kd.ninputs
    h = freqresp(kd.A, kd.B, kd.C, kd.D, np.exp(1j * np.linspace(0.01, 3.1, 40)))
    hs = sections_response(controller_sections(kd), kd.output_labels, kd.input_labels,
                           np.exp(1j * np.linspace(0.01, 3.1, 40)))
    assert np.max(np.abs(h - hs)) < 1e-8 * np.max(np.abs(h))
    if shutil.which("cc") is None:
        pytest.skip("no C compiler (cc) on this machine: the exported C code was not compiled")
    exe = tmp_path / "selftest"
    subprocess.run(["cc", "-std=c89", "-Wall", "-Wextra", "-pedantic", "-Werror", "-O2",
                    "-DARIS_CTL_SELFTEST", "-o", str(exe), str(out / "aris_ctl_controller.c"),
                    "-lm"], check=True, capture_output=True)
    res = subprocess.run([str(exe), str(out / "test_vector.csv")], check=True,
                         capture_output=True, text=True)
    words = res.stdout.split()
    vals = {words[i]: float(words[i + 1]) for i in range(0, len(words) - 1, 2)}
    assert vals["rows"] == 1000
    umax = vals["max_abs_u"]
    assert vals["ss_double"] <= 1e-10 * umax
    assert vals["sos_double"] <= 1e-7 * umax
    assert vals["ss_float"] <= 1e-4 * umax


def test_export_cli_bad_input_exits_2_with_one_line(tmp_path):
    _, k = sdof_pd()
    src = tmp_path / "K.npz"
    save_controller(src, k)
    for args, key in ((("--rate", "-5"), "--rate"), (("--rate", "abc"), "--rate"),
                      (("--rate", "100", "--order", "auto"), "--order"),
                      (("--rate", "100", "--order", "x"), "--order"),
                      (("--rate", "100", "--method", "euler"), "--method"),
                      (("--rate", "100", "--prewarp", "60"), "--prewarp"), ((), "--rate")):
        r = run("export", src, *args, "-o", tmp_path / "out")
        assert r.exit_code == 2, (args, r.output)
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and key in lines[0], (args, r.stderr)
    assert not (tmp_path / "out").exists()
    # no file of the set may be an input: nothing is overwritten
    named = tmp_path / "K_d.npz"
    named.write_bytes(src.read_bytes())
    before = src.read_bytes()
    r = run("export", named, "--rate", "100", "-o", tmp_path)
    assert r.exit_code == 2 and "-o" in r.stderr and "is also the CONTROLLER" in r.stderr
    assert named.read_bytes() == before and not (tmp_path / "manifest.json").exists()
    r = run("export", src, "--rate", "100", "-o", src)
    assert r.exit_code == 2 and src.read_bytes() == before


def test_check_discrete_cli(tmp_path):
    _, k = sdof_pd()
    src = tmp_path / "K.npz"
    save_controller(src, k)
    r = run("check", MIM, "--discrete", src)
    assert r.exit_code == 2 and "dt" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    r = run("check", MIM)
    assert r.exit_code == 2


def test_marginal_poles_are_kept_and_the_error_is_finite():
    """An integrator (pole at 0) is kept exactly; the error is that of the stable parts."""
    stable = ct.rss(6, 1, 1, strictly_proper=True)
    a = la.block_diag(np.asarray(stable.A) - 0.5 * np.eye(6), [[0.0]])
    b = np.vstack([stable.B, [[1.0]]])
    c = np.hstack([stable.C, [[2.0]]])
    k = ct.ss(a, b, c, [[0.0]], inputs=["y:a"], outputs=["u:a"])
    red = reduce_controller(k, 3)
    assert red.unstable_states == 1 and np.isfinite(red.error_inf)
    assert red.hsv[2] * (1 - 1e-6) <= red.error_inf <= red.bound * (1 + 1e-6)
    assert np.min(np.abs(np.linalg.eigvals(red.controller.A))) < 1e-9


def test_anti_alias_filter_is_in_series_with_the_measurements():
    """Butterworth magnitude 1/sqrt(1 + (f/fc)^(2n)) on a measurement, other outputs as before."""
    from aris_ctl.analysis.sampled_loop import with_anti_alias

    model, _ = sdof_pd()
    f = np.array([3.0, 30.0, 300.0])
    filt = with_anti_alias(model, ["y:rel_pos:x"], 30.0, 2)
    s = 2j * np.pi * f
    i = list(model.input_labels).index("w:a_in:x")
    for name in ("y:rel_pos:x", "a:E:x"):
        o = list(model.output_labels).index(name)
        h0 = freqresp(model.A, model.B[:, [i]], model.C[[o]], model.D[[o]][:, [i]], s)[:, 0, 0]
        h1 = freqresp(filt.A, filt.B[:, [i]], filt.C[[o]], filt.D[[o]][:, [i]], s)[:, 0, 0]
        want = 1 / np.sqrt(1 + (f / 30.0) ** 4) if name.startswith("y:") else np.ones(3)
        assert np.allclose(np.abs(h1 / h0), want, rtol=1e-9)


def test_auto_order_search_returns_the_smallest_passing_checked_order(monkeypatch):
    """Bisection with the full order first; every returned order was itself checked."""
    from types import SimpleNamespace

    from aris_ctl.digital import flight

    calls = []

    def fake(config, model, k, order, rate, method, prewarp):
        calls.append(order)
        return SimpleNamespace(order=order), None, SimpleNamespace(ok=order >= 7)

    monkeypatch.setattr(flight, "_checked", fake)
    k = ct.ss(np.diag(-np.arange(1.0, 13.0)), np.ones((12, 1)), np.ones((1, 12)), [[0.0]])
    red, _, result, searched = flight.search_order(None, None, k, 100.0)
    assert red.order == 7 and result.ok and (7, True) in searched and calls[0] == 12
    monkeypatch.setattr(flight, "_checked", lambda *a: (SimpleNamespace(order=a[3]), None,
                                                        SimpleNamespace(ok=False)))
    red, _, result, searched = flight.search_order(None, None, k, 100.0)
    assert searched == [(12, False)] and not result.ok  # full order fails: no search


def test_inspect_discrete_file_gives_equivalent_continuous_modes(tmp_path):
    _, k = sdof_pd()
    src = tmp_path / "K.npz"
    save_controller(src, k)
    assert run("export", src, "--rate", "1000", "-o", tmp_path / "f").exit_code == 0
    r = run("inspect", tmp_path / "f" / "K_d.npz", "--json")
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    assert out["dt"] == pytest.approx(1e-3)
    # PD derivative filters: poles at -1/tau; Tustin maps each to z = (1 - T/2tau)/(1 + T/2tau)
    T, tau = 1e-3, 1e-3
    z = (1 - T / (2 * tau)) / (1 + T / (2 * tau))
    assert out["modes"][0]["real"] == pytest.approx(np.log(z) / T, rel=1e-9)


def test_flight_gate_of_a_study_judges_the_sampled_loop_at_the_config_rate(mim_config):
    """``--checks flight``: the controller discretized at controller.sample_rate, judged sampled.

    At 60 Hz with one sample of delay the MIM h2 design (crossover ~17 Hz) has an unstable
    sampled-data loop: the flight gate says so in its stability column, while the continuous
    ``full`` gate keeps a stable continuous loop and fails only the sampled-data margin.
    """
    from aris_ctl.batch.metrics import point_metrics
    from aris_ctl.models import build_model

    model, k = build_model(mim_config), _mim_h2(mim_config)
    slow = mim_config.model_copy(update={"controller": {
        **mim_config.controller, "sample_rate": "60 Hz", "computational_delay": "16.7 ms"}})
    flight = point_metrics(slow, model, k, "flight")
    assert not flight["stable"] and flight["failures"].startswith("stability,")
    full = point_metrics(slow, model, k, "full")
    assert full["stable"] and "margins.sampled_data" in full["failures"].split(",")
    assert not full["pass:margins.sampled_data"] and full["pass:margins.disk_input"]


def test_export_at_a_rate_beyond_float_resolution_reports_it(tmp_path):
    """At 1 GHz the poles sit within float resolution of z = 1: the float sections' response
    overflows. The set is still written (it is exact in double), and the precision report
    says neither float form is usable (was an internal 'SVD did not converge', exit 1)."""
    _, k = sdof_pd()
    src = tmp_path / "K.npz"
    save_controller(src, k)
    r = run("export", src, "--rate", "1e9", "--json", "-o", tmp_path / "out")
    assert r.exit_code == 0, r.output
    p = json.loads(r.stdout)["precision"]
    assert not p["sos_float_usable"] and not p["ss_float_usable"]
    assert p["sos_double_max_relative_error"] < 1e-2   # the double form is the one to run
    text = run("export", src, "--rate", "1e9", "-o", tmp_path / "out2").stdout
    assert "neither float form is usable" in text


def test_export_refuses_a_plant_or_a_model(tmp_path):
    """A generalized plant (w, u -> z, y) or a model file is not a controller: refused in one
    line (a plant file was exported as if it were one)."""
    plant = tmp_path / "P.npz"
    save_npz(plant, {"kind": "controller"}, A=-np.eye(1), B=np.ones((1, 2)), C=np.ones((2, 1)),
             D=np.zeros((2, 2)), input_names=["w.d", "u.f"], output_names=["z.x", "y.x"])
    model = tmp_path / "m.npz"
    assert run("build-model", MIM, "-o", model).exit_code == 0
    for path, what in ((plant, "generalized plant"), (model, "model file")):
        r = run("export", path, "--rate", "200", "-o", tmp_path / "out")
        assert r.exit_code == 2 and what in r.stderr, r.output
        assert len(r.stderr.strip().splitlines()) == 1
        r = run("check", MIM, "--controller", path)
        assert r.exit_code == 2 and what in r.stderr, r.output
    assert not (tmp_path / "out").exists()


def test_export_says_when_the_reduction_error_is_rounding(capsys):
    """An error read at ~1e-10 ||K|| (dropping states of negligible Hankel singular values)
    is said to be rounding, not left to look like a broken a priori bound."""
    from aris_ctl.app.cli_flight import print_export

    base = {"order": 47, "full_order": 62, "unstable_states_kept": 0, "method": "tustin",
            "rate_hz": 200.0, "error_bound_inf": 1.5e-13, "controller_norm_inf": 3207.0,
            "written": False}
    for error, said in ((9.2e-10, True), (1e-3, False)):
        print_export({**base, "error_inf": error})
        first = capsys.readouterr().out.splitlines()[1]
        assert ("the rounding level of ||K||" in first) is said, first


def test_export_refuses_a_controller_of_another_config(tmp_path):
    """--config of another config than the controller's was taken: the set was written and
    judged against the wrong requirements (exit 1, 26 lines); now one line, exit 2, as in
    check and report."""
    _, k = sdof_pd()
    src = tmp_path / "K.npz"
    save_npz(src, {"kind": "controller", "config_name": "aris-ispr-representative"},
             A=k.A, B=k.B, C=k.C, D=k.D, input_names=from_ct_list(k.input_labels),
             output_names=from_ct_list(k.output_labels))
    r = run("export", src, "--config", MIM, "--rate", "1000", "-o", tmp_path / "out")
    assert r.exit_code == 2 and len(r.stderr.strip().splitlines()) == 1, r.output
    assert "--config" in r.stderr and "aris-ispr-representative" in r.stderr
    assert not (tmp_path / "out").exists()



@pytest.mark.parametrize("method", ["zoh", "matched"])
def test_export_refuses_prewarp_with_a_method_that_has_none(tmp_path, method):
    """--prewarp only means something for Tustin: with zoh or matched it was silently
    ignored and still recorded in the manifest (prewarp_hz 10 of a zoh export)."""
    src = tmp_path / "K.npz"
    save_controller(src, second_order())
    r = run("export", src, "--rate", "100", "--method", method, "--prewarp", "10",
            "-o", tmp_path / "out")
    assert r.exit_code == 2, r.output
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "--prewarp" in lines[0] and method in lines[0], r.stderr
    assert not (tmp_path / "out").exists()
    with pytest.raises(ConfigError, match="--prewarp"):
        discretize(second_order(), 100.0, method, 10.0)


def test_sampled_stability_of_a_continuous_design_includes_the_anti_alias_filter(tmp_path):
    """check of a continuous controller judged margins.sampled_data on a loop without the
    configured anti-alias filter: MIM h2 with a 3 Hz 4th-order Butterworth before the ADC
    said max |z| = 0.99998 (stable) while that loop has max |z| = 1.012. The reference: the
    loop built by hand (python-control: Butterworth on every measurement, amplifier lag on
    every coil, ZOH at 1 kHz, one sample of delay, u = K_d y)."""
    from scipy import signal

    from aris_ctl import load_config
    from aris_ctl.models import build_model

    text = (ROOT / "configs" / "mim.yaml").read_text()
    text = text.replace("  amplifier_bandwidth: 1000 Hz",
                        "  anti_alias: {corner: 3 Hz, order: 4}\n  amplifier_bandwidth: 1000 Hz")
    (tmp_path / "mim.yaml").write_text(text)
    config = load_config(tmp_path / "mim.yaml")
    model, k = build_model(config), _mim_h2(load_config(MIM))
    ins, outs = list(k.input_labels), list(k.output_labels)
    p = model[ins, outs]
    m, wa, dt = len(outs), 2 * np.pi * 1000.0, 1e-3
    lag = ct.ss(-wa * np.eye(m), wa * np.eye(m), np.eye(m), np.zeros((m, m)))
    bw = ct.ss(ct.tf(*signal.butter(4, 2 * np.pi * 3.0, analog=True)))
    filt = ct.append(*[bw] * len(ins))
    pd = ct.c2d(filt * ct.ss(p.A, p.B, p.C, p.D) * lag, dt, "zoh")
    kd = discretize(k, 1000.0, "tustin")
    delay = ct.ss(np.zeros((m, m)), np.eye(m), np.eye(m), np.zeros((m, m)), dt)
    loop = ct.feedback(pd, delay * ct.ss(kd.A, kd.B, kd.C, kd.D, dt), sign=1)
    want = float(np.max(np.abs(loop.poles())))
    assert want > 1.001   # the reference loop is unstable: the filter's lag at the crossover
    row = next(r for r in run_check(config, model, k).requirements
               if r.name == "margins.sampled_data")
    assert not row.passed and row.value == pytest.approx(want, rel=1e-9), row


def test_a_rate_that_puts_the_delay_at_too_many_samples_is_refused(tmp_path):
    """The computational delay is n = ceil(tau / T) samples, n x 8 states of MIM's sampled
    loop: export --rate 1e300 with --config asked for a 1e297-sample delay line (internal
    error), --rate 1e5 (100 samples, 800 states) ran for over 5 minutes. Refused before any
    work, naming the option, the delay and the samples; up to 32 samples are judged."""
    src = tmp_path / "K.npz"
    assert run("synthesize", "h2", MIM, "-o", src).exit_code == 0
    for rate, samples in (("1e300", "1e+297"), ("1e5", "100"), ("3.3e4", "33")):
        r = run("export", src, "--rate", rate, "--config", MIM, "-o", tmp_path / "out")
        assert r.exit_code == 2, (rate, r.output)
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("aris-ctl: error: --rate:"), r.stderr
        assert f"{samples} samples" in lines[0] and "0.001 s" in lines[0], lines[0]
    assert not (tmp_path / "out").exists()
    from aris_ctl.analysis.sampled import MAX_DELAY_SAMPLES, checked_delay_samples

    assert checked_delay_samples(1e-3, 1e-3 / MAX_DELAY_SAMPLES) == MAX_DELAY_SAMPLES
    assert checked_delay_samples(1.5e-3, 1e-3) == 2
    with pytest.raises(ConfigError, match="controller.computational_delay"):
        checked_delay_samples(1e-3, 1e-3 / (MAX_DELAY_SAMPLES + 1))
    text = (ROOT / "configs" / "mim.yaml").read_text().replace("  sample_rate: 1000 Hz",
                                                                "  sample_rate: 1 MHz")
    (tmp_path / "fast.yaml").write_text(text)
    r = run("check", tmp_path / "fast.yaml", "--controller", src)
    assert r.exit_code == 2 and "controller.computational_delay" in r.stderr, r.output
    assert "1000 samples" in r.stderr


def test_matched_with_an_integrator_or_a_washout_matches_the_low_frequency_gain(tmp_path):
    """matched pole-zero of a PI controller (pole at s = 0) was an internal error (python-
    control divides by its infinite DC gain: LinAlgError). Closed forms (FPW sec. 6.2), T =
    0.01 s: PI 2 + 3/s -> g (z - e^{-1.5T})/(z - 1), g = 3T/(1 - e^{-1.5T}) (K ~ 3/s, K_d ~
    3T/(z - 1)); washout s/(s + 2) -> g (z - 1)/(z - e^{-2T}), g = (1 - e^{-2T})/(2T); without
    roots at s = 0 the same as python-control's c2d(matched)."""
    dt = 0.01
    pi = ct.ss(ct.tf([2, 3], [1, 0]), inputs=["y:rel_pos:x"], outputs=["u:coil1"])
    washout = ct.ss(ct.tf([1, 0], [1, 2]), inputs=["y:rel_pos:x"], outputs=["u:coil1"])
    for k, num, den in ((pi, [3 * dt / (1 - np.exp(-1.5 * dt)), -3 * dt * np.exp(-1.5 * dt)
                              / (1 - np.exp(-1.5 * dt))], [1, -1]),
                        (washout, [(1 - np.exp(-2 * dt)) / (2 * dt),
                                   -(1 - np.exp(-2 * dt)) / (2 * dt)], [1, -np.exp(-2 * dt)])):
        tf = ct.ss2tf(discretize(k, 1 / dt, "matched"))
        a0 = tf.den[0][0][0]
        assert np.allclose(np.asarray(tf.num[0][0]) / a0, num, rtol=1e-12, atol=1e-14)
        assert np.allclose(np.asarray(tf.den[0][0]) / a0, den, rtol=1e-12, atol=1e-14)
    sec = second_order()
    ours = discretize(sec, 100.0, "matched")
    ref = ct.c2d(ct.ss2tf(ct.ss(sec.A, sec.B, sec.C, sec.D)), dt, method="matched")
    zs = np.exp(1j * np.array([0.01, 0.3, 1.0, 3.0]))
    assert np.allclose([complex(ours(z)) for z in zs], [complex(ref(z)) for z in zs],
                       rtol=1e-10)
    src = tmp_path / "K.npz"
    save_controller(src, pi)
    r = run("export", src, "--rate", "100", "--method", "matched", "-o", tmp_path / "out")
    assert r.exit_code == 0 and not r.stderr, r.output
    kd = named_statespace(load_npz(tmp_path / "out" / "K_d.npz"), "controller")
    z = np.exp(2j * np.pi * 0.01 * dt)   # 0.01 Hz: K_d ~ 3T/(z - 1) ~ K(j w)
    assert abs(complex(kd(z)) / complex(pi(2j * np.pi * 0.01)) - 1) < 1e-3


def test_check_judges_a_continuous_design_discretized_by_matched(tmp_path):
    """controller.discretization: matched made check of a continuous controller an internal
    error (python-control's c2d of a StateSpace has no 'matched'). A SISO loop against its
    closed form: P = b/s (ZOH: bT/(z - 1)), one sample of delay, K = -k (s + a)/(s + c) ->
    K_d = -g (z - e^{-aT})/(z - e^{-cT}), g = k (a/c)(1 - e^{-cT})/(1 - e^{-aT}); u = K y:
    z (z - 1)(z - e^{-cT}) + b T g (z - e^{-aT}) = 0. A MIMO design: one line, exit 2."""
    from aris_ctl.analysis.sampled_loop import sampled_stability

    b, T, a, c = 2.0, 1e-3, 5.0, 50.0
    model = ct.ss([[0.0]], [[b]], [[1.0]], [[0.0]], inputs=["u:coil1"], outputs=["y:acc:x"])
    for gain in (100.0, 2000.0):   # stable (max |z| 0.996), unstable (1.978)
        k = ct.ss(ct.tf([-gain, -gain * a], [1, c]), inputs=["y:acc:x"], outputs=["u:coil1"])
        g = gain * (a / c) * (1 - np.exp(-c * T)) / (1 - np.exp(-a * T))
        poly = np.polyadd(np.polymul([1, 0], np.polymul([1, -1], [1, -np.exp(-c * T)])),
                          b * T * g * np.array([1, -np.exp(-a * T)]))
        res = sampled_stability(model, k, 1 / T, T, "matched")
        assert res.max_abs_pole == pytest.approx(max(abs(np.roots(poly))), rel=1e-9)
        assert res.stable == (gain < 1000)
    src = tmp_path / "K.npz"
    assert run("synthesize", "h2", MIM, "-o", src).exit_code == 0
    text = (ROOT / "configs" / "mim.yaml").read_text().replace("  discretization: tustin",
                                                                "  discretization: matched")
    (tmp_path / "matched.yaml").write_text(text)
    r = run("check", tmp_path / "matched.yaml", "--controller", src)
    errors = [ln for ln in r.stderr.splitlines() if "error" in ln]
    assert r.exit_code == 2 and len(errors) == 1, r.output
    assert "controller.discretization" in errors[0] and "SISO" in errors[0], errors


@pytest.mark.parametrize("method", ["zoh", "tustin"])
def test_sections_run_in_step_with_the_state_space(mim_config, method):
    """Every channel's cascade replays the discrete state space sample for sample. ZOH
    channels of a strictly proper controller have more poles than zeros; zpk2sos padded
    them with zeros at the origin, so the ZOH sections ran one sample ahead: 14 % response
    error at 22 Hz on the MIM h2 design at 1 kHz (|1 - e^{-jwT}|), the C self-test 1.14 A
    off. Reference: scipy.signal.sosfilt of the sections against a numpy run of x+ = Ax + Bu
    on a random input, channel by channel."""
    from scipy import signal as sig

    from aris_ctl.app.cli_flight import _float_verdict
    from aris_ctl.digital.export import precision_report

    kd = discretize(_mim_h2(mim_config), 1000.0, method=method)
    sections = controller_sections(kd)
    u = np.random.default_rng(3).standard_normal((400, kd.ninputs))
    x, y = np.zeros(kd.nstates), np.zeros((400, kd.noutputs))
    for k in range(400):
        y[k] = kd.C @ x + kd.D @ u[k]
        x = kd.A @ x + kd.B @ u[k]
    outs, ins = list(kd.output_labels), list(kd.input_labels)
    y_sos = np.zeros_like(y)
    for ch in sections:
        i, j = outs.index(ch.output), ins.index(ch.input)
        y_sos[:, i] += sig.sosfilt(ch.sos, u[:, j])
    assert np.max(np.abs(y_sos - y)) < 1e-6 * np.max(np.abs(y))
    report = precision_report(kd, sections)
    assert report["sos_double_usable"] and report["sos_double_max_relative_error"] < 1e-6
    assert "even in double" not in _float_verdict(report)


def test_a_cascade_of_a_strictly_proper_channel_keeps_its_delay():
    """1/(z - 0.5): impulse response 0, 1, 0.5, 0.25 (closed form), not 1, 0.5, ..."""
    from scipy import signal as sig

    from aris_ctl.digital.sections import channel_sos

    kd = ct.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]], 0.01)
    sos = channel_sos(kd, 0, 0)
    impulse = sig.sosfilt(sos, np.r_[1.0, np.zeros(4)])
    assert np.allclose(impulse, [0.0, 1.0, 0.5, 0.25, 0.125], atol=1e-14)
    two = ct.ss([[0.5, 0.0], [1.0, 0.2]], [[1.0], [0.0]], [[0.0, 1.0]], [[0.0]], 0.01)
    h = sig.sosfilt(channel_sos(two, 0, 0), np.r_[1.0, np.zeros(5)])   # 1/((z-0.5)(z-0.2))
    ref = [float((two.C @ np.linalg.matrix_power(two.A, k - 1) @ two.B)[0, 0]) if k else 0.0
           for k in range(6)]
    assert np.allclose(h, ref, atol=1e-14)


@pytest.mark.parametrize("method, prewarp_hz, bound", [("tustin", None, 1e-12),
                                                       ("tustin", 40.0, 1e-12),
                                                       ("zoh", None, 3.2e-3)])
def test_representation_error_is_rounding_for_tustin_and_the_method_for_zoh(method,
                                                                            prewarp_hz, bound):
    """Tustin against K(j c tan(wT/2)) is exact but for rounding (c = 2/T, or pre-warped);
    zoh against K(jw) up to rate/1000 is off by about wT/2 = pi 1e-3 at most."""
    from aris_ctl.analysis.sampled import discretize_controller
    from aris_ctl.digital.discretize import representation_error

    k = second_order()
    kd = discretize_controller(k, 200.0, method, prewarp_hz)
    error, f_hz = representation_error(k, kd, method, prewarp_hz)
    assert error <= bound and 0 < f_hz <= 0.2


def test_a_rate_at_which_the_controller_is_lost_in_double_is_refused(tmp_path):
    """The raw realization of the shipped ARIS h2 controller (poles 0.0094-2940 rad/s)
    discretized at 1 MHz misses its own response by a factor 2 at 0.0065 Hz in double: it was
    exported with exit 0. discretize refuses it naming --rate; the export CLI, which works on
    a balanced realization, is good to 1e12 Hz and refuses 1e15 Hz writing nothing."""
    from aris_ctl.analysis.sampled import discretize_controller
    from aris_ctl.config import load_config
    from aris_ctl.digital.discretize import REPRESENTATION_TOL, representation_error
    from aris_ctl.models import build_model
    from aris_ctl.synthesis.problem import synthesize_from_config

    config = load_config(ROOT / "configs" / "aris.yaml")
    model = build_model(config)
    k = synthesize_from_config("h2", config, model)[0].controller
    good = representation_error(k, discretize_controller(k, 1e3), "tustin")[0]
    assert good < 1e-8
    with pytest.raises(ConfigError) as err:
        discretize(k, 1e6)
    assert err.value.path == "--rate" and "misses its continuous response" in err.value.message
    assert representation_error(k, discretize_controller(k, 1e6), "tustin")[0] > \
        REPRESENTATION_TOL
    src = tmp_path / "K.npz"
    save_controller(src, k)
    r = run("export", src, "--rate", "1e15", "-o", tmp_path / "out")
    assert r.exit_code == 2 and r.output.count("\n") == 1 and "--rate" in r.output
    assert not (tmp_path / "out").exists()
