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
# plant is 0 in exact arithmetic (the disturbance enters through the measurement only,
# B1 (I - D21'D21) = 0) and 0 +- 4e-9 computed: its stable subspace is accurate to about
# eps ||H|| / sep = 1.8e-9 (the lightly damped modes put Hamiltonian eigenvalues 5.6e-4 from
# the imaginary axis). So the semidefiniteness test of Y, at 1e-9, is decided by rounding at
# each level, and where the search ends moves with the rounding of the Riccati solutions:
# measured 0.43313 (achieved 0.43306, 1.7e-4 apart) at c40390d, 0.426920 (= achieved) after the
# direct LAPACK solves. A tolerance from that bound is not used: the same first-order bound on
# X near the optimum is 12 at gamma 0.4269 (X1 condition 1.6e5) and would admit clearly
# indefinite X. What holds either way, and is asserted: the reported gamma is a
# verified level of a stable loop, within 1e-4 of it on MIM, within the 1.5 % rounding
# spread on ARIS.
_TIGHT = {"mim": 1e-4, "aris": 2e-2}


@pytest.mark.parametrize("name", ["mim", "aris"])
def test_mixsyn_gamma_is_the_achieved_norm(name):
    _, res, _, _, recomputed = _design(name)
    assert recomputed * (1 - 1e-8) <= res.gamma <= recomputed * (1 + _TIGHT[name])


def test_mixsyn_schema_rejects_bad_keys():
    from aris_ctl.config.sections.design import parse_design
    from aris_ctl.core.errors import ConfigError

    with pytest.raises(ConfigError):
        parse_design({"mixsyn": {"at": "middle"}})
    with pytest.raises(ConfigError):
        parse_design({"mixsyn": {"outputs": []}})


def test_mixsyn_refuses_a_channel_entry_that_matches_nothing():
    """[y.rel_pos, y.rel_rott]: the typo would drop the rotation channel silently."""
    import copy

    from aris_ctl.config.loader import load_config
    from aris_ctl.core.errors import ConfigError
    from aris_ctl.models import build_model

    config = load_config(ROOT / "configs" / "mim.yaml")
    design = copy.deepcopy(config.design)
    design["mixsyn"]["outputs"] = ["y.rel_pos", "y.rel_rott"]
    bad = config.model_copy(update={"design": design})
    with pytest.raises(ConfigError) as err:
        synthesize_from_config("mixsyn", bad, build_model(config))
    assert str(err.value).startswith("design.mixsyn.outputs[1]") and "y.rel_rott" in str(err.value)
