"""Config loading: units to SI, and every bad input -> exit 2 with its key path."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from aris_ctl.app.cli import app
from aris_ctl.config import parse_config
from aris_ctl.core.errors import ConfigError
from aris_ctl.core.units import registry
from aris_ctl.models import build_model

from .conftest import ROOT, freqresp

UREG = registry()


def _us_config():
    """A coupled MIM config with every value in US customary units (bare numbers, units: us)."""
    k = np.diag([30.0, 25.0, 40.0, 12.0, 9.0, 15.0])
    k[0, 4] = k[4, 0] = 3.0  # lbf/rad and lbf*ft/ft coupling
    k[1, 2] = k[2, 1] = 5.0
    return {
        "name": "us", "system": "mim", "units": "us",
        "flotor": {"mass": 2.0, "inertia": [[1.5, 0.1, 0], [0.1, 1.2, 0], [0, 0, 2.0]],
                   "mass_center": [0.01, 0.02, -0.03]},
        "umbilicals": [{"name": "u", "flotor_point": [0.5, 0.0, 0.1],
                        "frame": {"euler": ["20 deg", "-10 deg", "5 deg"]},
                        "stiffness": k.tolist(), "damping": (0.05 * k).tolist(),
                        "bias_force": [0.2, 0.0, 0.0]}],
        "actuators": [{"name": "coil1", "location": [0.6, 0, 0], "current_direction": [0, 0, 1],
                       "coil_length": 30.0, "flux_density": [0, 0.3, 0]}],
        "sensors": {"acceleration_point": [0.1, 0.2, 0.3], "filter_corner": "50 Hz"},
        "actuators_underactuated": True,  # one coil: a partial layout on purpose
    }


def _to_si_config(us: dict) -> dict:
    """The same physical config written in SI, converted element by element with pint."""
    def q(v, unit, si):
        return float(UREG.Quantity(v, unit).to(si).magnitude)

    si = copy.deepcopy(us)
    si["units"] = "si"
    f = si["flotor"]
    f["mass"] = q(us["flotor"]["mass"], "slug", "kg")
    f["inertia"] = [[q(v, "slug*ft**2", "kg*m**2") for v in r] for r in us["flotor"]["inertia"]]
    f["mass_center"] = [q(v, "ft", "m") for v in us["flotor"]["mass_center"]]
    u, uu = si["umbilicals"][0], us["umbilicals"][0]
    u["flotor_point"] = [q(v, "ft", "m") for v in uu["flotor_point"]]
    blocks = {(0, 0): ("lbf/ft", "N/m"), (0, 1): ("lbf", "N"), (1, 0): ("lbf", "N"),
              (1, 1): ("lbf*ft", "N*m")}
    for key, extra in (("stiffness", ""), ("damping", "*s")):
        u[key] = [[q(v, blocks[i // 3, j // 3][0] + extra, blocks[i // 3, j // 3][1] + extra)
                   for j, v in enumerate(row)] for i, row in enumerate(uu[key])]
    u["bias_force"] = [q(v, "lbf", "N") for v in uu["bias_force"]]
    a = si["actuators"][0]
    a["location"] = [q(v, "ft", "m") for v in us["actuators"][0]["location"]]
    a["coil_length"] = q(us["actuators"][0]["coil_length"], "ft", "m")
    si["sensors"]["acceleration_point"] = [q(v, "ft", "m")
                                           for v in us["sensors"]["acceleration_point"]]
    return si


def test_us_and_si_configs_give_the_same_model():
    us = parse_config(_us_config())
    si = parse_config(_to_si_config(_us_config()))
    w = np.logspace(-3, 3, 40)
    r_us, r_si = freqresp(build_model(us), w), freqresp(build_model(si), w)
    assert np.max(np.abs(r_us - r_si)) <= 1e-9 * np.max(np.abs(r_si))
    assert us.flotor.mass == pytest.approx(2.0 * 14.593902937, rel=1e-9)


def test_unit_strings_convert_to_si():
    cfg = _us_config()
    cfg["flotor"]["mass"] = "55.6 slug"
    cfg["sensors"]["filter_corner"] = "1 Hz"
    c = parse_config(cfg)
    assert c.flotor.mass == pytest.approx(811.4210033, rel=1e-9)
    assert c.sensors.filter_corner == pytest.approx(2 * np.pi, rel=1e-12)


# (mutation, expected key path, expected words)
BAD_INPUTS = [
    (lambda d: d["flotor"].update(mass=-3), "flotor.mass", "positive"),
    (lambda d: d["flotor"].update(mass=0), "flotor.mass", "positive"),
    (lambda d: d["flotor"].update(inertia=[[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]),
     "flotor.inertia", "symmetric"),
    (lambda d: d["flotor"].update(inertia=[[1, 0, 0], [0, -1, 0], [0, 0, 1]]),
     "flotor.inertia", "positive definite"),
    (lambda d: d["umbilicals"][0].update(frame=[[1, 0.2, 0], [0, 1, 0], [0, 0, 1]]),
     "umbilicals[0].frame", "orthonormal"),
    (lambda d: d["umbilicals"][0].update(stiffness=[[1, 2, 3]] * 3),
     "umbilicals[0].stiffness", "6x6"),
    (lambda d: d["umbilicals"][0].update(damping=[-1, 0, 0, 0, 0, 0]),
     "umbilicals[0].damping", "positive semi-definite"),
    (lambda d: d["umbilicals"][0].update(stiffness=["30 kg", 1, 1, 1, 1, 1]),
     "umbilicals[0].stiffness", "wrong dimension"),
    (lambda d: d["umbilicals"][0].update(colour="red"), "umbilicals[0].colour", "unknown key"),
    (lambda d: d.update(extra_section={}), "extra_section", "unknown key"),
    (lambda d: d["flotor"].pop("mass"), "flotor.mass", "missing"),
    (lambda d: d["actuators"][0].update(current_direction=[1, 1, 0]),
     "actuators[0].current_direction", "unit vector"),
    (lambda d: d.update(design={"performance": {"acceleration": {"wieght": 1}}}),
     "design.performance.acceleration.wieght", "unknown key"),
    (lambda d: d.update(requirements={"isolation": {"corner": "3 kg"}}),
     "requirements.isolation.corner", "wrong dimension"),
    (lambda d: d.update(disturbances={"enviroment": {}}), "disturbances.enviroment",
     "unknown key"),
]


def _run(args):
    return CliRunner().invoke(app, args)


@pytest.mark.parametrize("mutate,path,words", BAD_INPUTS)
def test_bad_input_exits_2_with_key_path(tmp_path, mutate, path, words):
    data = _us_config()
    mutate(data)
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(data))
    result = _run(["build-model", str(f)])
    assert result.exit_code == 2, result.output
    text = result.stderr.strip()
    assert len(text.splitlines()) == 1 and "Traceback" not in result.output
    assert path in text and words in text


def test_missing_file_and_invalid_yaml_exit_2(tmp_path):
    r = _run(["build-model", str(tmp_path / "nope.yaml")])
    assert r.exit_code == 2 and "not found" in r.stderr
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed\n  system: mim")
    r = _run(["build-model", str(bad)])
    assert r.exit_code == 2 and "invalid YAML" in r.stderr and "line" in r.stderr


def test_build_model_file_and_json(tmp_path):
    out = tmp_path / "m.npz"
    r = _run(["build-model", str(ROOT / "configs" / "mim.yaml"), "-o", str(out), "--json"])
    assert r.exit_code == 0, r.output
    import json

    summary = json.loads(r.stdout)
    assert summary["n_states"] == 15 and set(summary) >= {"states", "inputs", "outputs", "modes"}
    assert summary["inputs"][0] == "u.coil1" and "w.a_in.x" in summary["inputs"]
    data = np.load(out)
    assert data["A"].shape == (15, 15) and "y.rel_pos.x" in list(data["output_names"])
    meta = json.loads(str(data["meta"]))
    assert len(meta["config_sha256"]) == 64 and meta["state_set"] == "mim"
    from aris_ctl.models.summary import load_model

    loaded, _ = load_model(out)
    mim_text = (ROOT / "configs" / "mim.yaml").read_text()
    original = build_model(parse_config(yaml.safe_load(mim_text)))
    w = np.logspace(-2, 2, 10)
    assert np.max(np.abs(freqresp(loaded, w) - freqresp(original, w))) == 0.0
    assert loaded.state_labels == original.state_labels
    r2 = _run(["inspect", str(out), "--json"])
    assert r2.exit_code == 0 and json.loads(r2.stdout)["modes"] == summary["modes"]


def test_structural_damping_is_eta_k_over_w_ref():
    raw = _to_si_config(_us_config())
    u = raw["umbilicals"][0]
    u.pop("damping")
    u.update(loss_factor=0.1, loss_reference="0.5 Hz")
    c = np.array(parse_config(raw).umbilicals[0].damping)
    k = np.array(parse_config(raw).umbilicals[0].stiffness)
    assert np.allclose(c, 0.1 * 0.5 * (k + k.T) / (2 * np.pi * 0.5), rtol=1e-12)
    # per cycle at w_ref, viscous c w pi x^2 equals the hysteretic eta k pi x^2
    w = 2 * np.pi * 0.5
    assert c[0, 0] * w == pytest.approx(0.1 * k[0, 0], rel=1e-12)


@pytest.mark.parametrize("extra", [{"loss_factor": 0.1},
                                   {"loss_factor": -0.1, "loss_reference": "1 Hz"},
                                   {"loss_factor": 0.1, "loss_reference": "1 Hz",
                                    "damping": [1.0] * 6}])
def test_structural_damping_bad_input(extra):
    raw = _to_si_config(_us_config())
    raw["umbilicals"][0].pop("damping")
    raw["umbilicals"][0].update(extra)
    with pytest.raises(ConfigError) as err:
        parse_config(raw)
    assert err.value.path.startswith("umbilicals[0]")


def test_structural_damping_survives_a_dump_and_reload():
    raw = _to_si_config(_us_config())
    raw["umbilicals"][0].pop("damping")
    raw["umbilicals"][0].update(loss_factor=0.05, loss_reference="1 Hz")
    cfg = parse_config(raw)
    again = parse_config(cfg.model_dump())
    assert np.array_equal(np.array(again.umbilicals[0].damping),
                          np.array(cfg.umbilicals[0].damping))


def test_a_misspelt_key_says_did_you_mean(tmp_path):
    """A misspelt required key is reported as the unknown spelling, with the key it resembles
    (not as the required key missing); nested and optional keys too."""
    from aris_ctl.config import load_config
    from aris_ctl.core.errors import ConfigError

    text = (ROOT / "configs" / "mim.yaml").read_text()
    cases = {"\nname: ": ("\nnmae: ", "nmae", "name"),
             "\n  mass: ": ("\n  mas: ", "flotor.mas", "mass"),
             "\nsensors:": ("\nsensor:", "sensor", "sensors"),
             "\n  performance:": ("\n  performence:", "design.performence", "performance")}
    for original, (typo, path, meant) in cases.items():
        bad = tmp_path / "bad.yaml"
        bad.write_text(text.replace(original, typo, 1))
        with pytest.raises(ConfigError) as info:
            load_config(bad)
        assert info.value.path == path
        assert f"unknown key (did you mean {meant!r}?)" in str(info.value)
