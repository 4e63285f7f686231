"""mixsyn from a config: the design.mixsyn section builds the mixed-sensitivity plant from the
physical model's chosen channels and the hinf engine solves it."""

from pathlib import Path

import numpy as np
import pytest

from aris_ctl.core.lti import hinf_norm
from aris_ctl.synthesis.problem import synthesize_from_config
from aris_ctl.synthesis.result import close_loop_abcd

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("name", ["mim", "aris"])
def test_mixsyn_from_config(name):
    from aris_ctl.config.loader import load_config
    from aris_ctl.config.sections.design import parse_design
    from aris_ctl.models import build_model

    config = load_config(ROOT / "configs" / f"{name}.yaml")
    spec = parse_design(config.design)
    assert spec.mixsyn is not None
    res, plant = synthesize_from_config("mixsyn", config, build_model(config))
    assert plant.meta["mixsyn"] == spec.mixsyn.at
    assert plant.meta["mixsyn_plant_outputs"][0].startswith("y.rel_pos")
    assert plant.y == plant.meta["mixsyn_plant_outputs"]
    nu = len(plant.meta["mixsyn_plant_inputs"])
    assert len(plant.u) == nu and all(z.startswith("z.z") for z in plant.z)
    assert res.method == "mixsyn" and res.closed_loop_stable
    A, B, C, D = close_loop_abcd(plant, res.controller)
    assert np.max(np.linalg.eigvals(A).real) < 0
    recomputed = hinf_norm(A, B, C, D)  # ||[W1 S; W2 K S; W3 T]||_inf
    assert res.gamma == pytest.approx(recomputed, rel=1e-4)
    assert res.hinf_norm == pytest.approx(recomputed, rel=1e-8)


def test_mixsyn_schema_rejects_bad_keys():
    from aris_ctl.config.sections.design import parse_design
    from aris_ctl.core.errors import ConfigError

    with pytest.raises(ConfigError):
        parse_design({"mixsyn": {"at": "middle"}})
    with pytest.raises(ConfigError):
        parse_design({"mixsyn": {"outputs": []}})
