"""The CI gate: every shipped config's default design passes `aris-ctl check`, and a
destabilized controller fails it (exit 1). A change that breaks stability or isolation of a
shipped design therefore fails `make test`."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from aris_ctl.app.cli import app
from aris_ctl.core.io import load_npz, save_npz

from .conftest import ROOT

SHIPPED = ["mim.yaml", "aris.yaml"]


def run(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


@pytest.fixture(scope="module", params=SHIPPED)
def shipped_design(request, tmp_path_factory):
    out = tmp_path_factory.mktemp("gate") / "K.npz"
    config = ROOT / "configs" / request.param
    r = run("synthesize", "h2", config, "-o", out, "--json")
    assert r.exit_code == 0, r.output
    return config, out, json.loads(r.stdout)


def test_shipped_design_passes_check(shipped_design, tmp_path):
    from .robust_probe import loop_parts, perturbed_max_real

    config, controller, _ = shipped_design
    r = run("check", config, "--controller", controller, "--json")
    assert r.exit_code == 0, r.output
    verdict = json.loads(r.stdout)
    assert verdict["stable"] and verdict["max_real_pole"] < 0
    # the physical loop (the synthesis summary's poles are those of the design plant, which
    # may hold the implementation lag): closed independently from the saved files
    assert run("build-model", config, "-o", tmp_path / "m.npz").exit_code == 0
    g, k = loop_parts(tmp_path / "m.npz", controller)
    nominal = perturbed_max_real(g, k, np.ones(k.noutputs), 0.0)
    assert verdict["max_real_pole"] == pytest.approx(nominal, rel=1e-6)
    names = {q["name"].split(".")[0] for q in verdict["requirements"]}
    assert {"isolation", "iss_vibratory"} <= names
    assert all(q["passed"] for q in verdict["requirements"] if q.get("judged", True))


def test_reported_norms_recompute_from_saved_files(shipped_design):
    from aris_ctl.core.io import load_controller
    from aris_ctl.design.plant import load_plant
    from aris_ctl.synthesis.result import channel_norms

    _, controller, summary = shipped_design
    plant = load_plant(str(controller).replace(".npz", ".plant.npz"))
    k, _ = load_controller(controller)
    norms = channel_norms(plant, (k.A, k.B, k.C, k.D))
    assert norms["h2_norm"] == pytest.approx(summary["h2_norm"], rel=1e-6)
    assert norms["closed_loop_stable"]


@pytest.mark.parametrize("change", ["flip_sign", "gain_x100"])
def test_destabilized_controller_fails_check(shipped_design, tmp_path, change):
    config, controller, _ = shipped_design
    data = load_npz(controller)
    c, d = np.asarray(data["C"]), np.asarray(data["D"])
    factor = -1.0 if change == "flip_sign" else 100.0
    bad = tmp_path / "bad.npz"
    save_npz(bad, meta=data["meta"], A=data["A"], B=data["B"], C=factor * c, D=factor * d,
             input_names=np.array(data["input_names"]),
             output_names=np.array(data["output_names"]))
    r = run("check", config, "--controller", bad)
    assert r.exit_code == 1, r.output
    assert "stability" in r.stdout, "a failing check names what failed"
    verdict = json.loads(run("check", config, "--controller", bad, "--json").stdout)
    assert not verdict["stable"] and verdict["max_real_pole"] > 0


def test_check_bad_controller_file_exits_2(tmp_path):
    r = run("check", ROOT / "configs" / "mim.yaml", "--controller", tmp_path / "none.npz")
    assert r.exit_code == 2 and "not found" in r.stderr


@pytest.mark.parametrize("signal", ["a.E.x", "x.x_a.x", "y.rel_pos.x"])
def test_controller_reading_an_unmeasured_or_repeated_signal_is_bad_input(shipped_design,
                                                                         tmp_path, signal):
    """A controller input that is a model output but no sensor (the ideal acceleration a.E,
    a state) could not be built; a name given twice is ambiguous: exit 2, naming it."""
    config, controller, _ = shipped_design
    data = load_npz(controller)
    names = [str(n) for n in data["input_names"]]
    if signal in names:        # the repeated case: the first input's name given twice
        names[1] = names[0] = signal
    else:
        names[0] = signal
    bad = tmp_path / "bad.npz"
    save_npz(bad, meta=data["meta"], A=data["A"], B=data["B"], C=data["C"], D=data["D"],
             input_names=np.array(names), output_names=np.array(data["output_names"]))
    r = run("check", config, "--controller", bad)
    assert r.exit_code == 2, r.output
    assert "controller.input_names" in r.stderr and signal in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_reported_gain_margin_is_where_the_loop_goes_unstable(shipped_design, tmp_path):
    """margins.gain is the smallest loop-at-a-time margin: every loop (a coil: its controller
    row; a measurement: its column) scaled either way by the reported margin -0.5 dB stays
    stable, and the loop it names scaled by +0.5 dB does not. The loop is rebuilt from the
    saved files with python-control alone. On the shipped MIM h2 design the smallest is the
    crossing at 0 Hz of y.rel_pos.z (17.4 dB), which the frequency grid alone did not see
    (19.3 dB at y.rel_rot.z was reported)."""
    import control as ct

    from .robust_probe import loop_parts

    config, controller, _ = shipped_design
    verdict = json.loads(run("check", config, "--controller", controller, "--json").stdout)
    row = next(q for q in verdict["requirements"] if q["name"] == "margins.gain")
    named, gm = row["where"].split(":")[0], row["value"]
    assert run("build-model", config, "-o", tmp_path / "m.npz").exit_code == 0
    g, k = loop_parts(tmp_path / "m.npz", controller)
    data = load_npz(controller)
    ins, outs = [str(n) for n in data["input_names"]], [str(n) for n in data["output_names"]]

    def unstable(signal, db):
        left, right = np.ones(len(outs)), np.ones(len(ins))
        if signal in outs:
            left[outs.index(signal)] = 10 ** (db / 20)
        else:
            right[ins.index(signal)] = 10 ** (db / 20)
        kk = ct.ss(k.A, k.B * right, left[:, None] * k.C, left[:, None] * k.D * right)
        return np.max(np.linalg.eigvals(ct.feedback(g, kk, sign=+1).A).real) > 0

    for signal in outs + ins:
        for sign in (1.0, -1.0):
            assert not unstable(signal, sign * (abs(gm) - 0.5)), (signal, sign, gm)
    assert unstable(named, np.sign(gm) * (abs(gm) + 0.5)), (named, gm)
