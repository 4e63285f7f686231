"""The controller closed around the nonlinear model (``simulate --controller K --nonlinear``).

Checked against two independent results: with a zero controller the loop is the open-loop
nonlinear run of ``simulate`` (another integration, of the model alone, at rtol 1e-10); with
the MIM and the ARIS h2 designs and the umbilical biases removed, its difference from the
exact linear loop falls with the amplitude as the nonlinearity's does (a hundredth of the
amplitude, a hundredth of the relative difference). The CLI adds the run only when asked,
and a run that puts the flotor on its stops is exit 1 with nothing written.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from aris_ctl.analysis.closed_loop import close_loop
from aris_ctl.analysis.scenario_response import ScenarioPlant
from aris_ctl.analysis.timedomain import closed_loop_run
from aris_ctl.app.simulate import load_model_and_controller, scenario_with_overrides
from aris_ctl.models import second_order
from aris_ctl.simulation.nonlinear import run_nonlinear_scenario
from aris_ctl.simulation.nonlinear_loop import nonlinear_closed_run

from .conftest import ROOT
from .test_simulate_closed_loop import cli, zero_controller  # noqa: F401 - a fixture

MIM = ROOT / "configs" / "mim.yaml"


def _loop(config_path, k_path, scenario, amplitude=None, duration=None):
    """(nonlinear closed run, exact linear closed run, config) of a scenario."""
    config, model, controller = load_model_and_controller(config_path, k_path)
    sc = scenario_with_overrides(config, scenario, amplitude, None, duration)
    so = second_order(config)
    closed = close_loop(model, controller)
    plant = ScenarioPlant(closed, so.flotor_mass, so.flotor_inertia, so.mass, so.stiffness)
    return (nonlinear_closed_run(config, model, controller, plant, sc),
            closed_loop_run(closed, plant, sc), config, sc)


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def test_a_zero_controller_gives_the_open_loop_nonlinear_run(zero_controller):  # noqa: F811
    run, _, config, sc = _loop(MIM, zero_controller, "impulse_force", duration="10 s")
    open_loop = run_nonlinear_scenario(config, sc)
    assert _rel(run.rotation, open_loop.rotation) <= 1e-5
    assert np.max(np.abs(run.currents)) == 0.0


# (config, two crew_pushoff amplitudes 100x apart, the larger one's relative difference);
# on ARIS the shipped amplitude's difference (7.1e-3) still has an 11 % second-order part
CASES = {"mim": ("mim.yaml", ("2.4e-3 m/s**2", "2.4e-5 m/s**2"), (1e-4, 1e-2)),
         "aris": ("aris.yaml", ("2.4e-5 m/s**2", "2.4e-7 m/s**2"), (1e-5, 1e-3))}


@pytest.fixture(scope="module", params=sorted(CASES))
def unbiased(request, tmp_path_factory):
    """A shipped config without its umbilical biases, its h2 design and its case."""
    name, amplitudes, bounds = CASES[request.param]
    raw = yaml.safe_load((ROOT / "configs" / name).read_text())
    for umbilical in raw["umbilicals"]:
        umbilical.pop("bias_force", None), umbilical.pop("bias_moment", None)
    folder = tmp_path_factory.mktemp("unbiased")
    path = folder / name
    path.write_text(yaml.safe_dump(raw))
    k = folder / "K.npz"
    r = cli("synthesize", "h2", path, "-o", k, "--json")
    assert r.exit_code == 0, r.output
    return path, k, amplitudes, bounds


def test_the_difference_from_the_linear_loop_falls_with_the_amplitude(unbiased, monkeypatch):
    """At rtol 1e-9: at the run's own 1e-7 the integration error (~4e-6 of the peak) is
    what a hundredth of the amplitude leaves (the ratio read 59 instead of 100)."""
    import aris_ctl.simulation.nonlinear_loop as loop

    monkeypatch.setattr(loop, "RTOL", 1e-9)
    monkeypatch.setattr(loop, "ATOL", 1e-13)
    path, k, amplitudes, (low, high) = unbiased
    diffs = []
    for amplitude in amplitudes:
        run, linear, _, _ = _loop(path, k, "crew_pushoff", amplitude, "10 s")
        diffs.append(_rel(run.displacement, linear.displacement))
    assert low < diffs[0] < high             # visible (MIM 5.3e-4, ARIS 6.4e-5)
    assert 90 < diffs[0] / diffs[1] < 110    # O(amplitude): the nonlinearity, not the loop


def test_the_cli_adds_the_nonlinear_loop_only_when_asked(zero_controller, tmp_path):  # noqa: F811
    runs = {}
    for flag in ((), ("--nonlinear",)):
        out = tmp_path / ("with" if flag else "without")
        r = cli("simulate", MIM, "--scenario", "impulse_force", "--controller", zero_controller,
                "--duration", "5 s", "-o", out, "--json", *flag)
        assert r.exit_code == 0, r.output
        runs[flag] = json.loads(r.stdout)["peaks"]
    assert list(runs[()]) == ["closed loop (linear)", "currents saturated at 2 A"]
    assert list(runs[("--nonlinear",)]) == list(runs[()]) + [
        "nonlinear model, currents saturated at 2 A"]
    nonlinear = runs[("--nonlinear",)]["nonlinear model, currents saturated at 2 A"]
    linear = runs[()]["closed loop (linear)"]
    assert nonlinear["rel_pos_m"] == pytest.approx(linear["rel_pos_m"], rel=0.05)


def test_the_flotor_on_its_stops_is_exit_1_with_nothing_written(zero_controller, tmp_path):  # noqa: F811
    out = tmp_path / "out"
    r = cli("simulate", MIM, "--scenario", "impulse_force", "--amplitude", "2000 N",
            "--controller", zero_controller, "--nonlinear", "-o", out)
    assert r.exit_code == 1, r.output
    assert len(r.output.strip().splitlines()) == 1 and "stops.gap" in r.output
    assert not out.exists() or not any(out.iterdir())


def test_a_controller_reading_what_the_nonlinear_loop_does_not_measure_is_refused(tmp_path):
    """The ARIS joint angles y.q1.* are model outputs but not measured on the nonlinear state:
    exit 2 at controller before any run, nothing written; without --nonlinear it runs."""
    from aris_ctl.app.pipeline import build_and_save_model

    aris = ROOT / "configs" / "aris.yaml"
    _, summary = build_and_save_model(aris)
    ins = [n for n in summary["outputs"] if n.startswith("y.")]
    outs = [n for n in summary["inputs"] if n.startswith("u.")]
    assert "y.q1.coil1" in ins
    path = tmp_path / "Kq.npz"
    np.savez(path, A=np.zeros((0, 0)), B=np.zeros((0, len(ins))), C=np.zeros((len(outs), 0)),
             D=np.zeros((len(outs), len(ins))), input_names=np.array(ins),
             output_names=np.array(outs),
             meta=np.array(json.dumps({"kind": "controller", "method": "zero",
                                       "config_name": "aris-ispr-representative"})))
    out = tmp_path / "out"
    r = cli("simulate", aris, "--scenario", "crew_pushoff", "--controller", path, "--nonlinear",
            "--duration", "1 s", "-o", out)
    assert r.exit_code == 2, r.output
    assert len(r.output.strip().splitlines()) == 1
    assert "controller" in r.output and "y.q1.coil1" in r.output
    assert not out.exists()
    r = cli("simulate", aris, "--scenario", "crew_pushoff", "--controller", path,
            "--duration", "1 s", "-o", out)
    assert r.exit_code == 0, r.output
