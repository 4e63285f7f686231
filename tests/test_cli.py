"""End-to-end CLI commands: simulate, verify, synthesize -> check/report exit codes."""

from __future__ import annotations

import json

import numpy as np
from typer.testing import CliRunner

from aris_ctl.app.cli import app

from .conftest import ROOT

MIM = str(ROOT / "configs" / "mim.yaml")


def run(*args):
    return CliRunner().invoke(app, list(args))


def test_simulate_writes_csv_and_png_and_nonlinear_matches_linear(tmp_path):
    r = run("simulate", MIM, "--scenario", "sine_moment", "-o", str(tmp_path), "--json")
    assert r.exit_code == 0, r.output
    summary = json.loads(r.stdout)
    files = summary["files"]
    assert any(f.endswith(".png") for f in files) and sum(f.endswith(".csv") for f in files) == 2
    # A 0.002 N m moment is a small motion: the nonlinear model agrees with the linear one.
    assert summary["nonlinear_vs_linear"]["max_relative_difference"] < 2e-2
    data = np.loadtxt(tmp_path / "sine_moment_linear.csv", delimiter=",", skiprows=1)
    assert data.shape[1] == 12 and data.shape[0] == 3001


def test_simulate_overrides_with_units_and_bad_scenario(tmp_path):
    r = run("simulate", MIM, "--scenario", "base_rotation", "--frequency", "0.2 Hz",
            "--duration", "10 s", "--no-nonlinear", "-o", str(tmp_path), "--json")
    assert r.exit_code == 0, r.output
    r = run("simulate", MIM, "--scenario", "nope", "-o", str(tmp_path))
    assert r.exit_code == 2 and "no scenario named" in r.stderr
    r = run("simulate", MIM, "--scenario", "sine_force", "--amplitude", "3 kg",
            "-o", str(tmp_path))
    assert r.exit_code == 2 and "wrong dimension" in r.stderr


def test_simulate_refuses_a_frequency_for_an_impulse(tmp_path):
    # an override the scenario cannot use is refused, not silently ignored
    r = run("simulate", str(ROOT / "configs" / "mim.yaml"), "--scenario", "impulse_force",
            "--frequency", "1 Hz", "--no-nonlinear", "-o", str(tmp_path / "out"))
    assert r.exit_code == 2 and "--frequency" in r.stderr and "impulse" in r.stderr
    assert not (tmp_path / "out").exists()


def test_verify_json_every_case_passes():
    r = run("verify", "--dir", str(ROOT / "configs" / "verify"), "--json")
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    assert out["passed"] and len(out["cases"]) >= 32
    seeds = {round(c["seed_frequency"], 4) for c in out["cases"]}
    assert seeds == {0.7346, 0.4241}


def test_simulate_aris_coil_currents_nonlinear_with_assemblies(tmp_path):
    # The current -> motion channel through the nonlinear assemblies (issue 14): the runs
    # agree to the second-order difference of a ~1 mm motion (c ~ 29 /m times the peak).
    r = run("simulate", str(ROOT / "configs" / "aris.yaml"), "--scenario", "coil_drive",
            "--duration", "6 s", "-o", str(tmp_path), "--json")
    assert r.exit_code == 0, r.output
    summary = json.loads(r.stdout)
    assert set(summary["peaks"]) == {"linear", "nonlinear"}
    assert summary["peaks"]["linear"] > 1e-4
    assert summary["nonlinear_vs_linear"]["max_relative_difference"] < 0.1


def test_simulate_aris_flotor_out_of_reach_is_a_one_line_result(tmp_path):
    # TM 7.2 (3 lbf at resonance) grows to metres in the linear model; the nonlinear model
    # ends where no assembly closure exists (here near 3.5 cm at t ~ 4.4 s): one line, exit 1,
    # nothing written -- not an internal error
    r = run("simulate", str(ROOT / "configs" / "aris.yaml"), "--scenario", "sine_force",
            "--duration", "10 s", "-o", str(tmp_path / "out"))
    assert r.exit_code == 1, r.output
    assert "left the reach of the assembly chains" in r.stderr
    assert "internal error" not in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_sine_current_needs_known_coils(tmp_path):
    text = (ROOT / "configs" / "aris.yaml").read_text().replace("coils: {coil1: 1.0,",
                                                                 "coils: {coil9: 1.0,")
    (tmp_path / "bad.yaml").write_text(text)
    r = run("simulate", str(tmp_path / "bad.yaml"), "--scenario", "coil_drive",
            "--no-nonlinear", "-o", str(tmp_path))
    # refused at load, naming the scenario (every command, not only simulate)
    assert r.exit_code == 2 and "simulation.scenarios.coil_drive.coils.coil9" in r.stderr
    assert run("build-model", str(tmp_path / "bad.yaml")).exit_code == 2
    text = text.replace("coils: {coil9: 1.0, coil3: 1.0, coil5: 1.0, coil7: 1.0}, ", "")
    (tmp_path / "bad.yaml").write_text(text)
    r = run("simulate", str(tmp_path / "bad.yaml"), "--scenario", "coil_drive",
            "--no-nonlinear", "-o", str(tmp_path))
    assert r.exit_code == 2 and "coils" in r.stderr


def test_version_and_every_command_help_has_an_example():
    """The front door: --version, and each command's --help ends with an example of itself."""
    from aris_ctl.core.version import __version__

    result = run("--version")
    assert result.exit_code == 0 and result.output.strip() == f"aris-ctl {__version__}"
    assert len(app.registered_commands) >= 12
    for command in app.registered_commands:
        text = run(command.name, "--help").output
        assert "Example" in text, command.name
        assert f"aris-ctl {command.name}" in text.split("Example")[-1], command.name


def test_synthesize_without_output_says_nothing_was_written(tmp_path):
    from aris_ctl.testing.catalog import generalized

    plant = tmp_path / "sdof.npz"
    generalized("sdof").save(plant)
    result = run("synthesize", "h2", "--plant", str(plant))
    assert result.exit_code == 0, result.output
    assert "nothing written" in result.output
    assert not list(tmp_path.glob("K*.npz"))


def test_check_refuses_foreign_signals_and_warns_on_an_edited_config(tmp_path):
    """A controller must read the model's outputs and drive its inputs (exit 2, first name);
    one made from another version of the same config is judged with a one-line warning."""
    import os
    import stat

    k = tmp_path / "K.npz"
    assert run("synthesize", "h2", MIM, "-o", str(k)).exit_code == 0
    mode = stat.S_IMODE(os.stat(k).st_mode)
    umask = os.umask(0)
    os.umask(umask)
    assert mode == 0o666 & ~umask  # not mkstemp's 0600
    kinds = [json.loads(str(np.load(f)["meta"]))["kind"] for f in (k, tmp_path / "K.plant.npz")]
    assert kinds == ["controller", "plant"]   # the plant file was labelled a controller

    data = dict(np.load(k))
    names = list(data["input_names"])
    names[1] = "y.rel_pos.q"
    data["input_names"] = np.array(names)
    bad = tmp_path / "K_bad.npz"
    np.savez(bad, **data)
    r = run("check", MIM, "--controller", str(bad))
    assert r.exit_code == 2
    assert r.stderr.strip().count("\n") == 0 and "'y.rel_pos.q'" in r.stderr
    assert "input_names" in r.stderr

    edited = tmp_path / "mim.yaml"
    edited.write_text((ROOT / "configs" / "mim.yaml").read_text() + "\n# edited\n")
    r = run("check", str(edited), "--controller", str(k))
    assert r.exit_code == 0, r.output
    assert "config hash differs" in r.stderr and r.stderr.count("warning") == 1


def test_an_oserror_no_os_call_raised_is_a_bug_not_bad_input(monkeypatch, capsys):
    """OSError from a failed OS call (a file, a folder) is bad input, exit 2; an OSError with
    neither errno nor filename is a library's misuse of the class (python-control raises one
    for a bad StateSpace index) and so a bug: exit 1, 'internal error', one line."""
    import pytest
    import typer

    from aris_ctl.app.cli_support import guarded

    monkeypatch.delenv("ARIS_CTL_DEBUG", raising=False)
    cases = [(FileNotFoundError(2, "No such file or directory", "K.npz"), 2, "K.npz"),
             (OSError("must provide indices of length 2 for state space"), 1, "internal error")]
    for exc, code, text in cases:
        def raiser(exc=exc):
            raise exc
        with pytest.raises(typer.Exit) as out:
            guarded(raiser)()
        err = capsys.readouterr().err
        assert out.value.exit_code == code and text in err and len(err.strip().splitlines()) == 1


def test_demo_stops_at_the_first_failing_step_with_its_exit_code(tmp_path, capsys):
    # a bad config fails build-model (the worker's first step, exit 2) and synthesize mixed
    # (this process's) at once: only the first in step order is reported, with its one line
    from aris_ctl.app import demo

    bad = tmp_path / "bad.yaml"
    bad.write_text("system: aris\nname: x\nunknown_key: 1\n")
    assert demo.main(str(bad), str(tmp_path / "out")) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1] == f"demo: step failed with exit code 2: aris-ctl build-model {bad} --json " \
                      f"-o {tmp_path / 'out' / 'model.npz'}"
    assert len(err) == 2 and err[0].startswith("aris-ctl: error: ") and "unknown_key" in err[0]
    assert not (tmp_path / "out" / "model.npz").exists()
