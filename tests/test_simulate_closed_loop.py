"""``simulate --controller``: the scenario overrides apply to the closed loop as to the open one.

The closed loop of a zero (static) controller is the passive plant, so its linear run is linear
in the amplitude: doubling ``--amplitude`` doubles every peak; ``--duration`` sets the grid's
end; a wrong-dimension override is refused (exit 2, one line, nothing written). Before, the
closed-loop path dropped ``--amplitude``, ``--frequency`` and ``--duration`` silently (even
``--amplitude '3 m'`` for a force ran the config's 2 N).
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from aris_ctl.app.cli import app

from .conftest import ROOT

MIM = ROOT / "configs" / "mim.yaml"


def cli(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


@pytest.fixture(scope="module")
def zero_controller(tmp_path_factory):
    from aris_ctl.app.pipeline import build_and_save_model

    _, summary = build_and_save_model(MIM)
    ins = [n for n in summary["outputs"] if n.startswith("y.")]
    outs = [n for n in summary["inputs"] if n.startswith("u.")]
    path = tmp_path_factory.mktemp("k") / "K0.npz"
    np.savez(path, A=np.zeros((0, 0)), B=np.zeros((0, len(ins))), C=np.zeros((len(outs), 0)),
             D=np.zeros((len(outs), len(ins))), input_names=np.array(ins),
             output_names=np.array(outs),
             meta=np.array(json.dumps({"kind": "controller", "method": "zero",
                                       "config_name": "mim-representative"})))
    return path


def _peaks(k, out, *overrides):
    r = cli("simulate", MIM, "--scenario", "impulse_force", "--controller", k, "-o", out,
            "--json", *overrides)
    assert r.exit_code == 0, r.output
    return json.loads(r.stdout)["peaks"]["closed loop (linear)"]


def test_closed_loop_amplitude_and_duration_overrides_apply(zero_controller, tmp_path):
    base = _peaks(zero_controller, tmp_path / "a")                     # config: 2 N
    double = _peaks(zero_controller, tmp_path / "b", "--amplitude", "4 N")
    assert double["rel_pos_m"] == pytest.approx(2 * base["rel_pos_m"], rel=1e-12)
    assert double["rel_rot_rad"] == pytest.approx(2 * base["rel_rot_rad"], rel=1e-12)
    lbf = _peaks(zero_controller, tmp_path / "c", "--amplitude", "3 lbf")
    assert lbf["rel_pos_m"] == pytest.approx(base["rel_pos_m"] * 13.3446648 / 2, rel=1e-8)
    _peaks(zero_controller, tmp_path / "d", "--duration", "5 s")
    t = np.loadtxt(tmp_path / "d" / "impulse_force_closed_loop_linear.csv", delimiter=",",
                   skiprows=1)[:, 0]
    assert t[-1] == pytest.approx(5.0, rel=1e-12) and np.all(np.diff(t) > 0)


@pytest.mark.parametrize("option, value, says", [
    ("--amplitude", "3 m", "wrong dimension"),
    ("--duration", "-1 s", "positive"),
    ("--frequency", "1 Hz", "impulse"),
])
def test_closed_loop_bad_override_is_refused(zero_controller, tmp_path, option, value, says):
    r = cli("simulate", MIM, "--scenario", "impulse_force", "--controller", zero_controller,
            option, value, "-o", tmp_path / "out")
    assert r.exit_code == 2, r.output
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and option in lines[0] and says in lines[0], r.stderr
    assert not (tmp_path / "out").exists()


def _header(path):
    return path.read_text().splitlines()[0].split(",")


@pytest.mark.parametrize("scenario, excitation, response", [
    ("impulse_force", "N", "m"), ("sine_moment", "N m", "rad"),
    ("base_translation", "m", "m"), ("base_rotation", "rad", "rad"),
    ("crew_pushoff", "m/s^2", "m")])
def test_open_loop_csv_columns_carry_their_units(tmp_path, scenario, excitation, response):
    """Every CSV column names its SI unit: the excitation's is the scenario kind's (N, N m,
    m, rad, m/s^2), the response's m or rad; before, 'excitation' and 'response' said none."""
    r = cli("simulate", MIM, "--scenario", scenario, "--no-nonlinear", "-o", tmp_path, "--json")
    assert r.exit_code == 0, r.output
    path = tmp_path / f"{scenario}_linear.csv"
    header = _header(path)
    assert header[:3] == ["t [s]", f"excitation [{excitation}]", f"response [{response}]"]
    assert header[3:] == ([f"disp.{a} [m]" for a in "xyz"] + [f"rot.{a} [rad]" for a in "xyz"]
                          + [f"acc.{a} [m/s^2]" for a in "xyz"])
    t = np.loadtxt(path, delimiter=",", skiprows=1)[:, 0]
    assert t[0] == 0.0 and np.all(np.diff(t) > 0)
    manifest = json.loads((tmp_path / f"{scenario}.manifest.json").read_text())
    assert set(manifest["members"]) == {f"{scenario}_linear.csv", f"{scenario}.png"}


def test_closed_loop_csv_columns_carry_their_units(zero_controller, tmp_path):
    _peaks(zero_controller, tmp_path)
    header = _header(tmp_path / "impulse_force_closed_loop_linear.csv")
    assert header[:7] == (["t [s]"] + [f"rel_pos.{a} [m]" for a in "xyz"]
                          + [f"rel_rot.{a} [rad]" for a in "xyz"])
    assert header[7:] == [f"u.coil{k} [A]" for k in range(1, 9)]


def test_zero_amplitude_stays_at_equilibrium_and_has_no_relative_difference(tmp_path):
    """--amplitude 0: the nonlinear run stays at its equilibrium (no drift, roundoff only);
    the relative difference against a zero linear run is undefined (null), not
    diff / 1e-300 (it printed 2.58e+285)."""
    r = cli("simulate", MIM, "--scenario", "sine_force", "--amplitude", "0 N", "-o", tmp_path,
            "--json")
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    assert out["peaks"]["linear"] == 0.0 and out["peaks"]["nonlinear"] < 1e-12
    assert out["nonlinear_vs_linear"]["max_relative_difference"] is None
    r = cli("simulate", MIM, "--scenario", "sine_force", "--amplitude", "0 N", "-o", tmp_path)
    assert r.exit_code == 0 and "zero reference" in r.stdout, r.output


def test_manifest_records_the_scenario_as_run_and_the_inputs(zero_controller, tmp_path):
    """The set's manifest names the scenario actually run (SI, overrides applied: '3 lbf' is
    13.3446648 N) and the SHA-256 of each input (the config, the controller); before, a set
    written with --amplitude could not be told from one of the config's amplitude, and a
    closed-loop set did not say which controller made it."""
    import hashlib

    r = cli("simulate", MIM, "--scenario", "sine_force", "--amplitude", "3 lbf",
            "--no-nonlinear", "-o", tmp_path / "o", "--json")
    assert r.exit_code == 0, r.output
    manifest = json.loads((tmp_path / "o" / "sine_force.manifest.json").read_text())
    assert manifest["scenario"]["amplitude"] == pytest.approx(13.3446648, rel=1e-8)
    assert manifest["scenario"]["frequency"] > 0 and manifest["scenario"]["kind"] == "sine_force"
    sha = hashlib.sha256(MIM.read_bytes()).hexdigest()
    assert manifest["inputs_sha256"] == {"CONFIG": sha}
    _peaks(zero_controller, tmp_path / "c", "--amplitude", "4 N")
    manifest = json.loads((tmp_path / "c" / "impulse_force_closed_loop.manifest.json")
                          .read_text())
    assert manifest["scenario"]["amplitude"] == 4.0
    assert manifest["inputs_sha256"]["--controller"] == hashlib.sha256(
        zero_controller.read_bytes()).hexdigest()


def test_a_coil_drive_scenario_with_a_controller_is_refused_by_name(tmp_path):
    """A sine_current scenario drives the coils open loop; closed, the controller drives
    them. It was refused naming the scenario's first coil ('no coil of that name; have []')."""
    aris = ROOT / "configs" / "aris.yaml"
    k = tmp_path / "K.npz"
    assert cli("synthesize", "h2", aris, "-o", k).exit_code == 0
    r = cli("simulate", aris, "--scenario", "coil_drive", "--controller", k,
            "-o", tmp_path / "out")
    assert r.exit_code == 2, r.output
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "--scenario" in lines[0] and "coil_drive" in lines[0]
    assert "sine_current" in lines[0] and "have []" not in lines[0], r.stderr
    assert not (tmp_path / "out").exists()
