"""mixsyn from a config: the design.mixsyn section builds the mixed-sensitivity plant from the
physical model's chosen channels and the hinf engine solves it."""

from pathlib import Path

import numpy as np
import pytest

from aris_ctl.core.lti import hinf_norm
from aris_ctl.synthesis.problem import synthesize_from_config
from aris_ctl.synthesis.result import close_loop_abcd

ROOT = Path(__file__).resolve().parents[1]


_DESIGNS = {}


def _design(name):
    from aris_ctl.config.loader import load_config
    from aris_ctl.models import build_model

    if name not in _DESIGNS:
        config = load_config(ROOT / "configs" / f"{name}.yaml")
        res, plant = synthesize_from_config("mixsyn", config, build_model(config))
        A, B, C, D = close_loop_abcd(plant, res.controller)
        _DESIGNS[name] = (config, res, plant, (A, B, C, D), hinf_norm(A, B, C, D))
    return _DESIGNS[name]


@pytest.mark.parametrize("name", ["mim", "aris"])
def test_mixsyn_from_config(name):
    from aris_ctl.config.sections.design import parse_design

    config, res, plant, (A, B, C, D), recomputed = _design(name)
    spec = parse_design(config.design)
    assert spec.mixsyn is not None
    assert plant.meta["mixsyn"] == spec.mixsyn.at
    assert plant.meta["mixsyn_plant_outputs"][0].startswith("y.rel_pos")
    assert plant.y == plant.meta["mixsyn_plant_outputs"]
    nu = len(plant.meta["mixsyn_plant_inputs"])
    assert len(plant.u) == nu and all(z.startswith("z.z") for z in plant.z)
    assert res.method == "mixsyn" and res.closed_loop_stable
    assert np.max(np.linalg.eigvals(A).real) < 0
    # recomputed = ||[W1 S; W2 K S; W3 T]||_inf; gamma is a verified level above it
    assert res.hinf_norm == pytest.approx(recomputed, rel=1e-8)
    assert res.gamma >= recomputed * (1 - 1e-8)


# ARIS with its implementation lag: the filter Riccati solution Y of this mixed-sensitivity
# plant is zero to ~3e-9 of either sign (the output disturbance barely reaches the lightly
# damped rotation modes rel_pos cannot see), so the plain semidefiniteness test decides the
# gamma test by rounding: every level below 1.5626 is rejected, while the central controller
# built there achieves 0.668 (a dense-grid check agrees). A coupling-based slack lets the
# search go down to 0.363, where no stabilizing central controller exists: not fixed yet.
_NOT_TIGHT = {"aris": "hinf gamma test on the lagged ARIS mixsyn plant: Y = 0 +- 3e-9 "
                      "(semidefiniteness decided by rounding); reported 1.56, achieved 0.668"}


@pytest.mark.parametrize("name", [
    pytest.param(n, marks=[pytest.mark.xfail(reason=_NOT_TIGHT[n], strict=True)]
                 if n in _NOT_TIGHT else []) for n in ["mim", "aris"]])
def test_mixsyn_gamma_is_the_achieved_norm(name):
    _, res, _, _, recomputed = _design(name)
    assert res.gamma == pytest.approx(recomputed, rel=1e-4)


def test_mixsyn_schema_rejects_bad_keys():
    from aris_ctl.config.sections.design import parse_design
    from aris_ctl.core.errors import ConfigError

    with pytest.raises(ConfigError):
        parse_design({"mixsyn": {"at": "middle"}})
    with pytest.raises(ConfigError):
        parse_design({"mixsyn": {"outputs": []}})
