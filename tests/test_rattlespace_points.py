"""Rattlespace at the named flotor points: a rack that rotates moves its top farther than its
bottom, where y.rel_pos is measured (time_domain.<scenario>.rattlespace_points)."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from aris_ctl.analysis.check import run_check
from aris_ctl.analysis.timedomain import scenario_runs
from aris_ctl.app.cli import app
from aris_ctl.config import load_config, parse_config
from aris_ctl.core.errors import ConfigError
from aris_ctl.models import build_model
from aris_ctl.synthesis.problem import synthesize_from_config

from .conftest import ROOT

ARIS = ROOT / "configs" / "aris.yaml"


@pytest.fixture(scope="module")
def aris_h2():
    config = load_config(ARIS)
    model = build_model(config)
    return config, model, synthesize_from_config("h2", config, model)[0].controller


def _loop_response(model, k, s, w_name, outputs):
    """The closed loop's response at ``s`` from ``w_name`` to ``outputs``, by the LFT of the
    model's and the controller's transfer matrices (u = K y), numpy alone. The state-space
    closed loop evaluated at 0.001 Hz loses ~0.5 % to conditioning (python-control's
    interconnect reads 0.0052205 where this and the time run read 0.0052420)."""
    ins, outs = list(model.input_labels), list(model.output_labels)
    iu = [ins.index(n) for n in k.output_labels]
    iy = [outs.index(n) for n in k.input_labels]
    a, b, c, d = (np.asarray(m, float) for m in (model.A, model.B, model.C, model.D))

    def g(rows, cols):
        return c[rows] @ np.linalg.solve(s * np.eye(len(a)) - a, b[:, cols]) + d[np.ix_(rows,
                                                                                     cols)]
    ak, bk, ck, dk = (np.atleast_2d(np.asarray(m, float)) for m in (k.A, k.B, k.C, k.D))
    kf = ck @ np.linalg.solve(s * np.eye(len(ak)) - ak, bk) + dk
    iw, io = [ins.index(w_name)], [outs.index(o) for o in outputs]
    closed = g(iy, iu) @ kf
    return (g(io, iw) + g(io, iu) @ kf @ np.linalg.solve(np.eye(len(iy)) - closed,
                                                          g(iy, iw)))[:, 0]


def test_quasi_steady_peak_at_the_rack_top_is_the_frequency_response(aris_h2):
    """Steady sinusoid at 0.001 Hz: the peak of d_top = d + theta x (0, 0, 2 m) over the run
    equals A w^2 |G_top(jw)| per axis, G_top from the loop's transfer matrices
    (w.a_in.x in; y.rel_pos, y.rel_rot out; :func:`_loop_response`)."""
    config, model, k = aris_h2
    run = scenario_runs(config, model, k, ["quasi_steady"])[0]
    w = 2 * np.pi * 0.001
    outs = [*[f"y:rel_pos:{a}" for a in "xyz"], *[f"y:rel_rot:{a}" for a in "xyz"]]
    g = _loop_response(model, k, 1j * w, "w:a_in:x", outs)
    top = g[:3] + np.cross(g[3:], [0.0, 0.0, 2.0])
    expected = 0.248 * w**2 * np.max(np.abs(top))
    # 2001 samples over 2 periods: the sampled peak is within 1 - cos(pi / 1000) of it
    assert run.point_peaks["rack_top"] == pytest.approx(expected, rel=1e-5)
    assert run.point_peaks["rack_top"] > 3 * run.peak_displacement   # the rotation's share


def _with_points(points):
    raw = yaml.safe_load(ARIS.read_text())
    raw = copy.deepcopy(raw)
    raw["requirements"]["time_domain"]["points"] = points
    return parse_config(raw, "sha", str(ARIS))


def test_listed_points_are_judged_against_the_rattlespace(aris_h2):
    _, model, k = aris_h2
    result = run_check(_with_points(["rack_top", "E"]), model, k)
    rows = {r.name: r for r in result.requirements}
    row = rows["time_domain.quasi_steady.rattlespace_points"]
    assert not row.passed and row.value > 0.0127 and "rack_top" in row.where
    assert not result.ok
    # the same design judged on the default requirements: reported, not judged
    info = {r.name: r for r in run_check(load_config(ARIS), model, k).info}
    unlisted = info["time_domain.quasi_steady.rattlespace_points.unlisted"]
    assert not unlisted.judged and unlisted.value == pytest.approx(row.value, rel=1e-12)


@pytest.mark.parametrize("points, index", [(["Q"], 0), (["E", "top"], 1)])
def test_a_point_that_names_no_flotor_point_is_refused(points, index):
    with pytest.raises(ConfigError, match=rf"requirements\.time_domain\.points\[{index}\]"):
        _with_points(points)


def test_check_says_what_it_did_not_judge(tmp_path):
    path = tmp_path / "K.npz"
    r = CliRunner().invoke(app, ["synthesize", "h2", str(ARIS), "-o", str(path)])
    assert r.exit_code == 0, r.output
    r = CliRunner().invoke(app, ["check", str(ARIS), "--controller", str(path)])
    assert r.exit_code == 0, r.output
    line = [ln for ln in r.output.splitlines() if ln.startswith("NOT JUDGED:")]
    assert line and "quasi_steady.rattlespace_points" in line[0] and "rack_top" in line[0]


def test_a_table_page_with_long_rows_stays_on_the_page():
    """The pass/fail page with the points rows (52-character names) ran off both edges."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from aris_ctl.report.figures import table_page

    rows = [[f"time_domain.scenario_{i}.rattlespace_points.unlisted", "info", "-",
             "scenario: peak relative displacement at rack_top 0.04441 " * 2] for i in range(30)]
    fig = table_page("t", ["requirement", "verdict", "worst margin [dB]", "where"], rows)
    renderer = FigureCanvasAgg(fig).get_renderer()
    fig.draw(renderer)
    box = fig.axes[0].tables[0].get_window_extent(renderer)
    assert box.x0 >= 0 and box.x1 <= fig.bbox.width
