"""The MIM flotor's stops (``stops.gap``): the nonlinear model ends where a flotor point reaches
the gap, as the ARIS model ends where its assembly chains lose their reach (exit 1 of
``simulate``, one line, nothing written).

Before, the MIM nonlinear model had no domain: a 2000 N push moved the flotor's magnets
through the stator by metres and ``simulate`` wrote the run with exit 0.
"""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from aris_ctl.app.cli import app
from aris_ctl.core.errors import OutOfReach
from aris_ctl.simulation.nonlinear import NonlinearModel, _arguments
from aris_ctl.simulation.stops import check_stops, point_displacements, stop_points

from .conftest import ROOT

MIM = ROOT / "configs" / "mim.yaml"


def cli(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def _edited(tmp_path, edit):
    data = yaml.safe_load(MIM.read_text())
    edit(data)
    path = tmp_path / "mim.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_a_push_beyond_the_gap_ends_the_nonlinear_run_and_writes_nothing(tmp_path):
    out = tmp_path / "out"
    r = cli("simulate", MIM, "--scenario", "impulse_force", "--amplitude", "2000 N", "-o", out)
    assert r.exit_code == 1, r.output
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "stops.gap" in lines[0] and "on its stops" in lines[0], r.stderr
    assert not out.exists()
    # the linear model has no stops: --no-nonlinear writes its run
    r = cli("simulate", MIM, "--scenario", "impulse_force", "--amplitude", "2000 N",
            "--no-nonlinear", "-o", out)
    assert r.exit_code == 0, r.output


def test_without_stops_the_same_push_runs_through(tmp_path):
    """The stop is what ends it: the config without ``stops`` runs (the earlier behaviour)."""
    path = _edited(tmp_path, lambda d: d.pop("stops"))
    r = cli("simulate", path, "--scenario", "impulse_force", "--amplitude", "2000 N",
            "--duration", "2 s", "-o", tmp_path / "out")
    assert r.exit_code == 0, r.output


def test_the_shipped_scenarios_within_the_gap_still_run(tmp_path):
    r = cli("simulate", MIM, "--scenario", "impulse_force", "-o", tmp_path / "out")
    assert r.exit_code == 0, r.output


def test_point_displacements_are_the_models_own_kinematics(mim_config):
    """point_displacements (q[:3] + (R(q[3:]) - I) b) equals the translation of the sympy
    derivation's twist (the umbilical deformation, eq. 36) at the same body vectors, and the
    run stops between 0.99 and 1.01 of the largest, naming its point and axis."""
    names, body, gap = stop_points(mim_config)
    assert gap == pytest.approx(0.01) and {"actuators.coil1", "E", "mass centre"} <= set(names)
    model = NonlinearModel(mim_config)
    rng = np.random.default_rng(7)
    for _ in range(5):
        q = np.concatenate([rng.normal(scale=2e-3, size=3), rng.normal(scale=0.03, size=3)])
        x = np.concatenate([q, np.zeros(6)])
        twist = model._f["twist"](_arguments(q), _arguments(np.zeros(6)), body.T)[..., 0]
        moved = point_displacements(x, body)
        assert np.max(np.abs(moved - twist[:, :3])) <= 1e-12 * np.max(np.abs(moved))
        worst = np.max(np.abs(moved))
        i, j = divmod(int(np.argmax(np.abs(moved))), 3)
        check_stops(x, names, body, 1.01 * worst)
        with pytest.raises(OutOfReach, match=f"{names[i]} moved .* along {'xyz'[j]}"):
            check_stops(x, names, body, 0.99 * worst)


@pytest.mark.parametrize("gap, says", [("-1 cm", "positive"), ("1 kg", "length"),
                                       (".nan", "finite")])
def test_a_bad_gap_is_refused_naming_the_key(tmp_path, gap, says):
    def edit(d):
        d["stops"]["gap"] = gap if gap != ".nan" else float("nan")
    path = _edited(tmp_path, edit)
    r = cli("simulate", path, "--scenario", "impulse_force", "-o", tmp_path / "out")
    assert r.exit_code == 2, r.output
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "stops.gap" in lines[0] and says in lines[0], r.stderr


def test_stops_are_a_mim_key(tmp_path):
    """ARIS ends at its chains' reach; a stops section there is an unknown key."""
    data = yaml.safe_load((ROOT / "configs" / "aris.yaml").read_text())
    data["stops"] = {"gap": "1 cm"}
    path = tmp_path / "aris.yaml"
    path.write_text(yaml.safe_dump(data))
    r = cli("build-model", path, "-o", tmp_path / "m.npz")
    assert r.exit_code == 2 and "stops" in r.stderr, r.output
