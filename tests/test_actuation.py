"""Actuation authority: the coil wrench matrix about the mass centre must have rank 6."""

import copy
import subprocess
import sys

import numpy as np
import pytest
import yaml

from aris_ctl import load_config
from aris_ctl.config.loader import parse_config
from aris_ctl.core.errors import ConfigError
from aris_ctl.models import build_model, build_model_with_info, config_actuation
from aris_ctl.models.actuation import actuation

from .conftest import ROOT

# The first MIM layout: coil1/2 and coil3/4 pushed radially (along lines through the centre).
RADIAL = [
    {"name": "coil1", "location": [0.20, 0.0, 0.0], "flux_density": [0, 0.2, 0]},
    {"name": "coil2", "location": [-0.20, 0.0, 0.0], "flux_density": [0, 0.2, 0]},
    {"name": "coil3", "location": [0.0, 0.20, 0.0], "flux_density": [0.2, 0, 0]},
    {"name": "coil4", "location": [0.0, -0.20, 0.0], "flux_density": [0.2, 0, 0]},
]


def _mim_dict():
    return yaml.safe_load((ROOT / "configs" / "mim.yaml").read_text())


def _radial_dict():
    d = _mim_dict()
    for a, r in zip(d["actuators"][:4], RADIAL, strict=True):
        a.update(r)
    return d


@pytest.mark.parametrize("name", ["mim.yaml", "aris.yaml"])
def test_shipped_configs_have_full_authority(name):
    cfg = load_config(ROOT / "configs" / name)
    act = config_actuation(cfg)
    assert act.rank == 6
    assert act.condition < 10  # well conditioned, not just barely rank 6
    _, info = build_model_with_info(cfg)
    assert info.actuation["rank"] == 6


def test_mim_wrench_matrix_is_lorentz_force_and_its_moment():
    # independent: F_i = -L l x B (MIM seed eq. 14), M_i = (B_i - F*) x F_i
    cfg = load_config(ROOT / "configs" / "mim.yaml")
    cm = np.asarray(cfg.flotor.mass_center)
    cols = []
    for a in cfg.actuators:
        f = -a.coil_length * np.cross(a.current_direction, a.flux_density)
        cols.append(np.concatenate([f, np.cross(np.asarray(a.location) - cm, f)]))
    assert np.allclose(config_actuation(cfg).wrench, np.array(cols).T, rtol=0, atol=1e-12)


def test_radial_layout_misses_yaw_and_is_rejected():
    with pytest.raises(ConfigError) as err:
        build_model(parse_config(_radial_dict()))
    assert err.value.path == "actuators"
    assert "Mz" in str(err.value) and "rank 5" in str(err.value)


def test_underactuated_flag_builds_and_reports_the_deficiency():
    d = _radial_dict()
    d["actuators_underactuated"] = True
    _, info = build_model_with_info(parse_config(d))
    assert info.actuation["rank"] == 5
    assert info.actuation["singular_values"][-1] < 1e-9 * info.actuation["singular_values"][0]
    # the missing direction is (almost) a pure yaw moment
    assert abs(info.actuation["missing_directions"][0][5]) > 0.99


def test_rank_does_not_depend_on_the_moment_scale():
    w = config_actuation(parse_config({**_radial_dict(), "actuators_underactuated": True})).wrench
    assert {actuation(w, length).rank for length in (1e-3, 0.2, 1.0, 50.0)} == {5}


def test_cli_rejects_underactuated_layout_with_one_line(tmp_path):
    path = tmp_path / "radial.yaml"
    path.write_text(yaml.safe_dump(copy.deepcopy(_radial_dict())))
    run = subprocess.run([sys.executable, "-m", "aris_ctl", "build-model", str(path)],
                         capture_output=True, text=True)
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and "actuators" in lines[0] and "Mz" in lines[0]
