"""Assembly frames (issue 14, ARIS seed section 2): a fixed rotation between the arm frames at
the cross-flexure and at the upper stinger (the pushrod direction is free), and stinger joint
springs. Checked by invariance (zero rotation / zero stiffness = today's model), the
stiffness -> 0 limit, the exact chain, and the independent sympy chain."""

from __future__ import annotations

import numpy as np
import pytest

from aris_ctl.config import load_config, parse_config
from aris_ctl.core.errors import ConfigError
from aris_ctl.models.aris import (
    aris_second_order,
    assembly_geometry,
    closure_map,
    solve_closure,
)
from aris_ctl.models.symbolic_model import symbolic_second_order

from .conftest import ROOT

FIELDS = ("mass", "damping", "stiffness", "forcing", "bias")
STIFF = [0.5, 0.3, 0.2, 0.1, 0.4]  # N m/rad, test values


@pytest.fixture(scope="module")
def raw():
    data = load_config(ROOT / "configs" / "aris.yaml").model_dump()
    data["units"] = "si"
    return data


def _with(raw, rotation=None, stiffness=None):
    data = {**raw, "actuators": [dict(a) for a in raw["actuators"]]}
    for k, act in enumerate(data["actuators"]):
        if rotation is not None:
            act["stinger_rotation"] = {"euler": list(rotation(k)), "sequence": "XYZ"}
        if stiffness is not None:
            act["stinger_stiffness"] = list(stiffness)
    return parse_config(data)


def _rel(a, b):
    return float(np.abs(a - b).max() / max(np.abs(a).max(), 1e-300))


def _turn(k):
    return (0.1 * k, -0.2, 0.35)


def test_zero_rotation_and_zero_stiffness_are_todays_model(raw):
    today = aris_second_order(parse_config(raw))
    same = aris_second_order(_with(raw, rotation=lambda k: (0.0, 0.0, 0.0),
                                   stiffness=[0.0] * 5))
    for f in FIELDS:
        np.testing.assert_allclose(getattr(same, f), getattr(today, f), rtol=0,
                                   atol=1e-12 * np.abs(getattr(today, f)).max())


def test_stinger_stiffness_limit_and_linearity(raw):
    # K(eps k) = K0 + eps (K(k) - K0): a joint spring adds U^T diag(k) U, nothing else moves.
    today = aris_second_order(parse_config(raw))
    full = aris_second_order(_with(raw, stiffness=STIFF))
    tiny = aris_second_order(_with(raw, stiffness=1e-6 * np.array(STIFF)))
    added = full.stiffness - today.stiffness
    assert np.abs(added).max() > 1e-2 * np.abs(today.stiffness).max()
    np.testing.assert_allclose(tiny.stiffness - today.stiffness, 1e-6 * added,
                               atol=1e-12 * np.abs(today.stiffness).max())
    assert _rel(today.mass, full.mass) == 0.0 and _rel(today.forcing, full.forcing) == 0.0
    assert np.linalg.eigvalsh(0.5 * (added + added.T)).min() > -1e-12  # springs store energy


def test_rotated_stinger_pushrod_direction_and_exact_closure(raw):
    config = _with(raw, rotation=_turn)
    direction = np.random.default_rng(11).standard_normal(6)
    for act in config.actuators:
        geom = assembly_geometry(act, config.flotor.mass_center)
        rod = geom.upper_stinger - geom.lower_stinger
        assert abs(rod @ geom.frame[1]) < 0.999 * np.linalg.norm(rod)  # not along f2 any more
        assert np.linalg.norm(rod) == pytest.approx(act.l3, rel=1e-12)
        closure = closure_map(geom)
        errors = [np.abs(solve_closure(geom, e * direction) - closure @ (e * direction)).max()
                  for e in (1e-4, 5e-5)]
        assert errors[0] < 1e-2 * np.abs(closure @ (1e-4 * direction)).max()
        assert 3.0 < errors[0] / errors[1] < 5.0, errors  # exact chain = U rho + O(eps^2)


@pytest.mark.slow
def test_sympy_chain_matches_numeric_build_with_rotation_and_stinger_springs(raw):
    config = _with(raw, rotation=_turn, stiffness=STIFF)
    numeric, chain = aris_second_order(config), symbolic_second_order(config)
    errors = {f: _rel(getattr(numeric, f), getattr(chain, f)) for f in FIELDS}
    assert max(errors.values()) <= 1e-9, errors  # measured 3e-16


@pytest.mark.parametrize("key, value, text", [
    ("stinger_rotation", [[1, 0, 0], [0, 1, 0], [0, 0.5, 1]], "orthonormal"),
    ("stinger_stiffness", [0.1, -0.2, 0.0, 0.0, 0.0], "negative"),
    ("stinger_stiffness", [0.1, 0.2], "5 values"),
])
def test_bad_stinger_keys_are_config_errors(raw, key, value, text):
    data = {**raw, "actuators": [dict(a) for a in raw["actuators"]]}
    data["actuators"][2][key] = value
    with pytest.raises(ConfigError) as info:
        parse_config(data)
    assert info.value.exit_code == 2
    assert f"actuators[2].{key}" in str(info.value) or f"actuators.2.{key}" in str(info.value)
    assert text in str(info.value)


def test_coil_reaction_none_refuses_stinger_springs(raw):
    from aris_ctl.models.symbolic_model import bare_assemblies

    bare = bare_assemblies(parse_config(raw)).model_dump()
    bare["units"] = "si"
    bare["actuators"][0]["stinger_stiffness"] = [0.0, 0.0, 0.1, 0.0, 0.0]
    with pytest.raises(ConfigError, match="stinger_stiffness"):
        parse_config(bare)
