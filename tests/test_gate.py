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
