"""ARIS config inputs: bad assemblies, umbilicals and scenarios give ConfigError with key paths."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from aris_ctl.config import load_config, parse_config, read_yaml
from aris_ctl.core.errors import ConfigError
from aris_ctl.models import second_order

from .conftest import ROOT

ARIS_YAML = ROOT / "configs" / "aris.yaml"


@pytest.fixture(scope="module")
def aris_dict():
    return read_yaml(ARIS_YAML)[0]


@pytest.fixture(scope="module")
def verify_config():
    return load_config(ROOT / "configs" / "verify" / "7_1_impulse_force.yaml")


def _error(data) -> ConfigError:
    with pytest.raises(ConfigError) as info:
        second_order(parse_config(data))
    assert info.value.exit_code == 2
    return info.value


def test_aris_yaml_marks_sources_and_carries_a_design(aris_dict):
    text = ARIS_YAML.read_text()
    assert {"design", "requirements", "simulation"} <= set(aris_dict)
    for tag in ("TM", "public ISPR dimensions", "representative"):
        assert tag in text
    cfg = load_config(ARIS_YAML)
    assert cfg.sensors.acceleration_point is not None

    from aris_ctl.config.sections.scenarios import KINDS, scenarios_of

    assert {s.kind for s in scenarios_of(cfg).values()} == set(KINDS)


@pytest.mark.parametrize("mutate, path", [
    (lambda d: d["actuators"][3].update(l3=-0.2), "actuators[3].l3"),
    (lambda d: d["actuators"][2].update(l2=0.0), "actuators[2].l2"),
    (lambda d: d["actuators"][1]["cross_flexure"].update(
        frame=[[1, 0, 0], [0, 1, 0], [0, 0, -1]]), "actuators[1].cross_flexure.frame"),
    (lambda d: d["actuators"][4]["cross_flexure"].update(
        frame=[[1, 0.1, 0], [0, 1, 0], [0, 0, 1]]), "actuators[4].cross_flexure.frame"),
    (lambda d: d["actuators"][0]["arm"].update(mass=-1.0), "actuators[0].arm.mass"),
    (lambda d: d["actuators"][6]["pushrod"].update(principal=[1e-4, -1e-4, 1e-4]),
     "actuators[6].pushrod.principal"),
    (lambda d: d["actuators"][5].update(flexure_stiffness=-1.0),
     "actuators[5].flexure_stiffness"),
    (lambda d: d["actuators"][5].update(force_constant="2 N/m"), "actuators[5].force_constant"),
    (lambda d: d["actuators"][7].update(coil_reaction="stator"), "actuators[7].coil_reaction"),
    (lambda d: d["actuators"][2].update(coil_reaction="none"), "actuators[2]"),
    (lambda d: d["actuators"][7].update(l5=1.0), "actuators[7].l5"),
    (lambda d: d["actuators"][2].pop("l4"), "actuators[2].l4"),
    (lambda d: d["umbilicals"][2].update(frame=[[1, 0, 0], [0, 2, 0], [0, 0, 1]]),
     "umbilicals[2].frame"),
    (lambda d: d["umbilicals"][4].update(stiffness=(-np.eye(6)).tolist()),
     "umbilicals[4].stiffness"),
    (lambda d: d["umbilicals"][7].update(damping=[1.0] * 5), "umbilicals[7].damping"),
    (lambda d: d["umbilicals"][9].update(flotor_point=[0.0, 0.0]),
     "umbilicals[9].flotor_point"),
    (lambda d: d["umbilicals"][12].update(bias_force=[0.0, "1 m", 0.0]),
     "umbilicals[12].bias_force"),
])
def test_bad_assembly_and_umbilical_inputs_name_the_key(aris_dict, mutate, path):
    data = copy.deepcopy(aris_dict)
    mutate(data)
    assert _error(data).path == path


def test_degenerate_closure_at_build_names_the_actuator(aris_dict):
    # A frame that passes the schema but makes the closure singular cannot occur (J_i is
    # singular only for l2 = 0 or l3 = 0, both rejected); the build check is still keyed.
    from aris_ctl.models.aris import assembly_geometry, closure_map

    cfg = parse_config(copy.deepcopy(aris_dict))
    geom = assembly_geometry(cfg.actuators[0], cfg.flotor.mass_center)
    broken = geom.__class__(**{**geom.__dict__, "l3": 0.0})
    with pytest.raises(ConfigError, match="singular loop closure"):
        closure_map(broken)


@pytest.mark.parametrize("simulation, path", [
    ({"kind": "shake", "amplitude": 1, "duration": 1}, "simulation.kind"),
    ({"kind": "sine_force", "amplitude": "3 m", "frequency": 1, "duration": 1},
     "simulation.amplitude"),
    ({"kind": "sine_force", "amplitude": 3, "duration": 1}, "simulation"),
    ({"kind": "sine_force", "amplitude": 3, "frequency": 1, "duration": -1},
     "simulation.duration"),
    ({"kind": "impulse_force", "amplitude": 3, "duration": 1, "axis": "w"}, "simulation.axis"),
    ({"kind": "impulse_force", "amplitude": 3, "duration": 1, "colour": 1},
     "simulation.colour"),
    ({"scenarios": {"a": {"kind": "base_rotation", "amplitude": "1 m", "frequency": 1,
                          "duration": 1}}}, "simulation.scenarios.a.amplitude"),
])
def test_bad_scenarios_name_the_key(verify_config, simulation, path):
    from aris_ctl.config.sections.scenarios import scenarios_of

    cfg = verify_config.model_copy(update={"simulation": simulation})
    with pytest.raises(ConfigError) as info:
        scenarios_of(cfg)
    assert info.value.path == path
