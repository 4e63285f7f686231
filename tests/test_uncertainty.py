"""The uncertain model: F_u(N, Delta) equals models rebuilt from configs with scaled values."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from aris_ctl import load_config
from aris_ctl.app.cli import app
from aris_ctl.config.sections.uncertainty import UncertaintySpec, parse_uncertainty
from aris_ctl.design.uncertainty import close_delta, parameters, perturbed_model, uncertain_model

from .conftest import ROOT

SPEC = {"source": "test", "umbilical_stiffness": {"all": [0.5, 2.0]},
        "umbilical_damping": {"each": [0.5, 3.0]}, "force_constant": {"each": [0.9, 1.1]},
        "sensor_scale": {"acc": [0.98, 1.02], "rel_pos": [0.9, 1.05]}}


def _abcd(sys, n):
    return np.block([[sys.A[:n, :n], sys.B[:n]], [sys.C[:, :n], sys.D]])


@pytest.mark.parametrize("name", ["mim.yaml", "aris.yaml"])
def test_lft_equals_rebuilt_models(name):
    config = load_config(ROOT / "configs" / name)
    um = uncertain_model(config, UncertaintySpec.model_validate(SPEC))
    rng = np.random.default_rng(7)
    cases = [{p.name: rng.uniform(-1, 1) for p in um.params} for _ in range(3)]
    cases += [{p.name: s for p in um.params} for s in (-1.0, 1.0)]   # box corners
    for deltas in cases:
        rebuilt = perturbed_model(config, um.params, um.scales(deltas))
        m = _abcd(rebuilt, rebuilt.nstates)
        lft = _abcd(um.evaluate(deltas), rebuilt.nstates)
        assert np.abs(lft - m).max() <= 1e-9 * np.abs(m).max()
        assert list(um.evaluate(deltas).output_labels) == list(rebuilt.output_labels)


def test_parameter_expansion_all_each_and_named():
    config = load_config(ROOT / "configs" / "aris.yaml")
    first = config.umbilicals[0].name
    spec = UncertaintySpec.model_validate({
        "source": "test", "umbilical_stiffness": {first: [0.8, 1.2], "all": [0.5, 2.0]},
        "force_constant": {"each": [0.9, 1.1]}})
    ps = {p.name: p for p in parameters(config, spec)}
    assert ps[f"umbilical_stiffness.{first}"].members == (first,)
    assert first not in ps["umbilical_stiffness.all"].members
    assert len(ps["umbilical_stiffness.all"].members) == len(config.umbilicals) - 1
    assert sum(p.startswith("force_constant.") for p in ps) == len(config.actuators)


def test_real_block_ranks_follow_the_physics():
    """One scale on every umbilical K perturbs the 6 flotor DOF (rank 6); a coil's force
    constant one column of B (rank 1); a sensor scale one row per axis."""
    config = load_config(ROOT / "configs" / "mim.yaml")
    um = uncertain_model(config, UncertaintySpec.model_validate(SPEC))
    sizes = {name: size for name, size, _ in um.blocks}
    assert sizes["umbilical_stiffness.all"] == 6
    assert sizes["force_constant.coil1"] == 1
    assert sizes["sensor_scale.acc"] == 3


def test_unmodelled_block_is_input_multiplicative():
    """Closing the complex block with delta I (constant weight g) scales the currents' effect
    by 1 + g delta."""
    config = load_config(ROOT / "configs" / "mim.yaml")
    g, delta = 0.3, -0.6
    spec = UncertaintySpec.model_validate({"source": "test",
                                           "unmodelled": {"shape": "constant", "gain": g}})
    um = uncertain_model(config, spec)
    assert um.blocks == [("unmodelled", 8, "complex")]
    closed = close_delta(um.system, delta * np.eye(8))
    nominal = perturbed_model(config, [], {})
    coils = [i for i, n in enumerate(nominal.input_labels) if n.startswith("u:")]
    np.testing.assert_allclose(closed.B[:, coils], (1 + g * delta) * nominal.B[:, coils],
                               atol=1e-12 * np.abs(nominal.B).max())
    np.testing.assert_allclose(closed.D[:, coils], (1 + g * delta) * nominal.D[:, coils],
                               atol=1e-12 * max(1.0, np.abs(nominal.D).max()))


BAD = [({"umbilical_stiffness": {"all": [-0.5, 2.0]}}, "uncertainty.umbilical_stiffness.all: "),
       ({"umbilical_damping": {"all": [1.0, 1.0]}}, "uncertainty.umbilical_damping.all: "),
       ({"force_constant": {"each": [1.2, 0.8]}}, "uncertainty.force_constant.each: "),
       ({"umbilical_stiffness": {"no_such_umbilical": [0.5, 2.0]}},
        "uncertainty.umbilical_stiffness.no_such_umbilical"),
       ({"sensor_scale": {"gyro": [0.9, 1.1]}}, "uncertainty.sensor_scale.gyro"),
       ({"umbilical_stiffness": {"all": [0.5, 2.0], "each": [0.5, 2.0]}},
        "uncertainty.umbilical_stiffness"),
       ({"umbilical_stiffness": {"all": [0.5, ".inf"]}}, "uncertainty.umbilical_stiffness.all"),
       ({"color": "red"}, "uncertainty.color"),
       ({}, "uncertainty: names nothing uncertain"),
       ({"umbilical_stiffness": {}, "distribution": "uniform"},
        "uncertainty: names nothing uncertain")]


@pytest.mark.parametrize("section, path", BAD)
def test_bad_uncertainty_exits_2_with_key_path(tmp_path, section, path):
    data = yaml.safe_load((ROOT / "configs" / "mim.yaml").read_text())
    data["uncertainty"] = {"source": "test", **section}
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(data).replace("'.inf'", ".inf"))
    r = CliRunner().invoke(app, ["build-model", str(f)])
    assert r.exit_code == 2, r.output
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and path in lines[0], lines


def test_shipped_configs_have_tagged_uncertainty():
    for name in ("mim.yaml", "aris.yaml"):
        spec = parse_uncertainty(load_config(ROOT / "configs" / name))
        assert spec is not None and spec.source == "representative"
