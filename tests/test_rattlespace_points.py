"""Rattlespace at the named flotor points: a rack that rotates moves its top farther than its
bottom, where y.rel_pos is measured (time_domain.<scenario>.rattlespace_points), and the
design-side penalty on a point (design.performance.rattlespace.points)."""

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
from aris_ctl.design.generalized import with_point_displacements
from aris_ctl.models import build_model, point_offsets
from aris_ctl.synthesis.problem import synthesize_from_config

from .conftest import ROOT

ARIS = ROOT / "configs" / "aris.yaml"
LIMIT = 0.0127   # configs/aris.yaml budgets.rattlespace


def _variant(edit) -> object:
    raw = copy.deepcopy(yaml.safe_load(ARIS.read_text()))
    edit(raw)
    return parse_config(raw, "sha", str(ARIS))


def _without_point_penalty(raw):   # the ARIS design before 2026-12-24
    raw["design"]["performance"]["rattlespace"].pop("points")


def _mass_centre_only(raw):   # the ARIS design of 2026-12-24 before the budget penalties
    perf = raw["design"]["performance"]
    perf["acceleration"]["weight"]["low"] = "0.01 Hz"
    perf["rattlespace"].update(weight={"shape": "constant", "gain": 10.0},
                               rotation_weight={"shape": "constant", "gain": 3.0},
                               points=[{"point": "cm", "axes": ["x", "y"],
                                        "weight": {"shape": "constant", "gain": 40.0}}])


@pytest.fixture(scope="module")
def designs():
    """(config, model, controller) of the shipped ARIS h2 design, of the same weights
    without the point penalties and of the earlier mass-centre-only design."""
    out = {}
    for tag, config in (("shipped", load_config(ARIS)),
                        ("no_penalty", _variant(_without_point_penalty)),
                        ("cm_only", _variant(_mass_centre_only))):
        model = build_model(config)
        out[tag] = config, model, synthesize_from_config("h2", config, model)[0].controller
    return out


def _loop_response(model, k, s, w_name, outputs):
    """The closed loop's response at ``s`` from ``w_name`` to ``outputs``, by the LFT of the
    model's and the controller's transfer matrices (u = K y), numpy alone. The state-space
    closed loop evaluated at 0.001 Hz loses ~0.5 % to conditioning (python-control's
    interconnect read 0.0052205 where this and the time run read 0.0052420)."""
    ins, outs = list(model.input_labels), list(model.output_labels)
    iu = [ins.index(n) for n in k.output_labels]
    iy = [outs.index(n) for n in k.input_labels]
    a, b, c, d = (np.asarray(m, float) for m in (model.A, model.B, model.C, model.D))

    def g(rows, cols):
        return (c[rows] @ np.linalg.solve(s * np.eye(len(a)) - a, b[:, cols])
                + d[np.ix_(rows, cols)])
    ak, bk, ck, dk = (np.atleast_2d(np.asarray(m, float)) for m in (k.A, k.B, k.C, k.D))
    kf = ck @ np.linalg.solve(s * np.eye(len(ak)) - ak, bk) + dk
    iw, io = [ins.index(w_name)], [outs.index(o) for o in outputs]
    return (g(io, iw) + g(io, iu) @ kf @ np.linalg.solve(np.eye(len(iy)) - g(iy, iu) @ kf,
                                                          g(iy, iw)))[:, 0]


@pytest.mark.parametrize("tag", ["shipped", "no_penalty"])
def test_quasi_steady_peak_at_the_rack_top_is_the_frequency_response(designs, tag):
    """Steady sinusoid at 0.001 Hz: the peak of d_top = d + theta x (0, 0, 2 m) over the run
    equals A w^2 |G_top(jw)| per axis, G_top from the loop's transfer matrices
    (w.a_in.x in; y.rel_pos, y.rel_rot out; :func:`_loop_response`)."""
    config, model, k = designs[tag]
    run = scenario_runs(config, model, k, ["quasi_steady"])[0]
    w = 2 * np.pi * 0.001
    outs = [*[f"y:rel_pos:{a}" for a in "xyz"], *[f"y:rel_rot:{a}" for a in "xyz"]]
    g = _loop_response(model, k, 1j * w, "w:a_in:x", outs)
    top = g[:3] + np.cross(g[3:], [0.0, 0.0, 2.0])
    expected = 0.248 * w**2 * np.max(np.abs(top))
    # 2001 samples over 2 periods: the sampled peak is within 1 - cos(pi / 1000) of it
    assert run.point_peaks["rack_top"] == pytest.approx(expected, rel=1e-5)


def test_every_flotor_point_is_judged_by_default(designs):
    """The rack bottom alone (y.rel_pos) passed a design whose top moved 44.5 mm."""
    rows = {}
    for tag in designs:
        config, model, k = designs[tag]
        result = run_check(config, model, k)
        rows[tag] = {r.name: r for r in result.requirements}
        assert all(r.judged for r in result.requirements)
    old = rows["no_penalty"]
    assert old["time_domain.quasi_steady.rattlespace"].passed   # 5.2 mm at the bottom
    top = old["time_domain.quasi_steady.rattlespace_points"]
    assert not top.passed and top.value > 3 * LIMIT and "rack_top" in top.where
    new = rows["shipped"]
    assert all(r.passed for r in new.values()), [n for n, r in new.items() if not r.passed]
    assert new["time_domain.quasi_steady.rattlespace_points"].value < 0.9 * LIMIT
    assert len(new) == 33


def _points(points, loosened=False):
    def edit(raw):
        raw["requirements"]["time_domain"]["points"] = points
        if loosened:
            raw["requirements"]["time_domain"]["loosened"] = True
    return edit


@pytest.mark.parametrize("points", [["E", "rack_top"], ["E", "cm"], []])
def test_leaving_a_point_out_is_loosening(points):
    with pytest.raises(ConfigError, match=r"requirements\.time_domain.*loose"):
        _variant(_points(points))


def test_a_point_left_out_is_reported_and_said(designs, tmp_path):
    config = _variant(_points(["E", "cm"], loosened=True))
    _, model, k = designs["no_penalty"]
    result = run_check(config, model, k)
    info = {r.name: r for r in result.info}
    unlisted = info["time_domain.quasi_steady.rattlespace_points.unlisted"]
    assert not unlisted.judged and not unlisted.passed and "rack_top" in unlisted.where
    judged = {r.name: r for r in result.requirements}["time_domain.quasi_steady."
                                                        "rattlespace_points"]
    assert "LOOSENED" in judged.detail and "rack_top" not in judged.where


@pytest.mark.parametrize("path, edit", [
    ("requirements.time_domain.points[2]",
     _points(["E", "cm", "rack_tp"], loosened=True)),
    ("design.performance.rattlespace.points[0].point",
     lambda raw: raw["design"]["performance"]["rattlespace"]["points"][0].update(point="Cm")),
    ("design.lqg.point_weights[0].point",
     lambda raw: raw["design"]["lqg"]["point_weights"][0].update(point="top")),
])
def test_a_point_that_names_no_flotor_point_is_refused(path, edit):
    with pytest.raises(ConfigError, match=path.replace(".", r"\.").replace("[", r"\[")):
        _variant(edit)


def test_point_displacement_outputs_are_the_double_integral_of_the_point_acceleration():
    """With the stator still, d_P'' = a_P: the model's a.cm (inertial acceleration of the
    mass centre) against s^2 d.cm from with_point_displacements, for a force on the flotor."""
    config = load_config(ARIS)
    model = build_model(config)
    offsets = point_offsets(config)
    m = with_point_displacements(model, {"cm": offsets["cm"], "rack_top": offsets["rack_top"]})
    ins, outs = list(m.input_labels), list(m.output_labels)
    for w in ("w:a_d:x", "w:alpha_d:y"):
        for s in (0.3j, 2j):
            h = np.asarray(m(s))[:, ins.index(w)]
            for p in ("cm", "rack_top"):
                d = np.array([h[outs.index(f"d:{p}:{a}")] for a in "xyz"])
                acc = np.array([h[outs.index(f"a:{p}:{a}")] for a in "xyz"])
                assert np.allclose(s**2 * d, acc, rtol=1e-9, atol=1e-12 * np.abs(acc).max())


def test_check_prints_what_it_left_unjudged(tmp_path):
    cfg = tmp_path / "aris_loose.yaml"
    raw = yaml.safe_load(ARIS.read_text())
    raw["design"]["performance"]["rattlespace"].pop("points")
    raw["requirements"]["time_domain"].update(points=[], loosened=True)
    raw["requirements"]["budgets"].update(points=[], loosened=True)
    cfg.write_text(yaml.safe_dump(raw, sort_keys=False))
    path = tmp_path / "K.npz"
    r = CliRunner().invoke(app, ["synthesize", "h2", str(cfg), "-o", str(path)])
    assert r.exit_code == 0, r.output
    r = CliRunner().invoke(app, ["check", str(cfg), "--controller", str(path)])
    assert r.exit_code == 0, r.output
    line = [ln for ln in r.output.splitlines()
            if ln.startswith("NOT JUDGED: time_domain.quasi_steady.rattlespace_points")]
    assert line and "rack_top" in line[0]
    line = [ln for ln in r.output.splitlines()
            if ln.startswith("NOT JUDGED: budget.rel_disp_points.y.unlisted")]
    assert line and "rack_top" in line[0]
    assert any(ln.startswith("LOOSENED:") for ln in r.output.splitlines())


def test_a_table_page_with_long_rows_stays_on_the_page():
    """The pass/fail page with the points rows (52-character names) ran off both edges."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from aris_ctl.report.tables import table_page

    rows = [[f"time_domain.scenario_{i}.rattlespace_points.unlisted", "info", "-",
             "scenario: peak relative displacement at rack_top 0.04441 " * 2] for i in range(30)]
    fig = table_page("t", ["requirement", "verdict", "worst margin [dB]", "where"], rows)
    renderer = FigureCanvasAgg(fig).get_renderer()
    fig.draw(renderer)
    box = fig.axes[0].tables[0].get_window_extent(renderer)
    assert box.x0 >= 0 and box.x1 <= fig.bbox.width


def test_the_lqg_cost_reads_the_point_displacement():
    """design.lqg.point_weights: z.point_pos.cm.x|y in the LQG plant, sqrt(900) = 30 times
    the mass centre's relative displacement (its rows against the d.cm rows); the rack top's
    band-limited entries are z.point_pos.rack_top.x|y."""
    from aris_ctl.config.sections.design import parse_design
    from aris_ctl.synthesis.problem import design_plant

    config = load_config(ARIS)
    model = build_model(config)
    plant = design_plant("lqg", config, model, parse_design(config.design))
    z = [n for n in plant.z if n.startswith("z.point_pos")]
    assert z == ["z.point_pos.cm.x", "z.point_pos.cm.y", "z.point_pos.rack_top.x",
                 "z.point_pos.rack_top.y"]
    d = with_point_displacements(model, {"cm": point_offsets(config)["cm"]})
    h_plant = np.asarray(plant.to_statespace()(0.5j))
    h_model = np.asarray(d(0.5j))
    w = list(plant.w).index("w.a_in.x")
    row = h_plant[list(plant.to_statespace().output_labels).index("z:point_pos:cm:x"), w]
    ref = h_model[list(d.output_labels).index("d:cm:x"), list(d.input_labels).index("w:a_in:x")]
    from aris_ctl.design.weights import weight

    shaping = complex(weight(config.design["lqg"]["process_noise"]["a_in"])(0.5j))
    # open loop (u = 0): sqrt(900) times the model's d.cm.x, times the a_in noise shaping
    assert row == pytest.approx(30.0 * ref * shaping, rel=1e-9)


def test_budgets_judge_the_sigma_displacement_of_every_flotor_point(designs):
    """The 3 sigma budgets at the named points are judged beside the x_a one. ARIS's x_a
    states are the mass centre's displacement, so the budget's rel_disp (from the states) and
    the cm entry (y.rel_pos + theta x r, another derivation) must agree."""
    config, model, k = designs["shipped"]
    result = run_check(config, model, k)
    judged = {r.name: r for r in result.requirements}
    assert result.ok
    for ax in "xyz":
        row = judged[f"budget.rel_disp_points.{ax}"]
        assert row.judged and row.passed and row.limit == pytest.approx(LIMIT)
        cm = float(row.where.split("cm ")[1].split(",")[0].split(")")[0])
        assert cm == pytest.approx(judged[f"budget.rel_disp.{ax}"].value, rel=2e-3)
    assert "rack_top" in judged["budget.rel_disp_points.y"].where


def test_the_mass_centre_only_design_fails_at_the_rack_top(designs):
    """The design shipped before the budget penalties held its mass centre (6.5 mm) but its
    rack top moved 15.3 mm (3 sigma, y) against the 12.7 mm rattlespace: check now FAILs it
    there, on the judged row, while the x_a budget alone passed."""
    config, model, k = designs["cm_only"]
    result = run_check(config, model, k)
    rows = {r.name: r for r in result.requirements}
    assert all(rows[f"budget.rel_disp.{ax}"].passed for ax in "xyz")
    top = rows["budget.rel_disp_points.y"]
    assert not top.passed and "at rack_top" in top.where
    assert top.value == pytest.approx(0.0153, abs=3e-4)
    assert [r.name for r in result.failures()] == ["budget.rel_disp_points.x",
                                                   "budget.rel_disp_points.y"]


def _points_listed(points, loosened):
    def edit(raw):
        raw["requirements"]["budgets"].update(points=points)
        if loosened:
            raw["requirements"]["budgets"]["loosened"] = True
    return edit


def test_a_budget_points_list_that_leaves_one_out_is_loosening():
    with pytest.raises(ConfigError) as err:
        _variant(_points_listed(["E", "cm"], False))
    assert err.value.path == "requirements.budgets.points"
    assert "rack_top" in err.value.message and "loosened: true" in err.value.message
    with pytest.raises(ConfigError) as err:
        _variant(_points_listed(["E", "cm", "rack_tpo"], True))
    assert err.value.path == "requirements.budgets.points[2]"
    assert _variant(_points_listed(["E", "cm", "rack_top"], False)).requirements


def test_budget_points_left_out_are_reported_not_judged(designs):
    """With loosened: true the points left out get a `.unlisted` info row (worst of them)."""
    _, model, k = designs["cm_only"]
    config = _variant(lambda raw: (_mass_centre_only(raw),
                                   _points_listed(["E", "cm"], True)(raw)))
    result = run_check(config, model, k)
    assert result.ok
    info = {r.name: r for r in result.info}
    row = info["budget.rel_disp_points.y.unlisted"]
    assert not row.judged and not row.passed and "rack_top" in row.where


def test_a_point_and_axis_penalized_twice_is_refused():
    """Two entries on one point and axis were two design outputs of one name: an internal
    error deep in the plant construction. Now exit 2 at the config, naming both entries."""
    def edit(raw):
        raw["design"]["performance"]["rattlespace"]["points"].append(
            {"point": "cm", "axes": ["y"], "weight": {"shape": "constant", "gain": 1.0}})
    with pytest.raises(ConfigError) as err:
        _variant(edit)
    assert err.value.path == "design.performance.rattlespace.points"
    assert "[0] and [3]" in err.value.message and "cm on axis y" in err.value.message

    def edit_lqg(raw):
        raw["design"]["lqg"]["point_weights"].append({"point": "rack_top", "axes": ["x"]})
    with pytest.raises(ConfigError) as err:
        _variant(edit_lqg)
    assert err.value.path == "design.lqg.point_weights"


def test_the_report_budget_table_shows_every_point_as_judged(designs):
    """The report's budgets page has a row per point and axis: PASS/FAIL where check judges
    the point (its worst equals the judged row), info where a loosened list leaves it out."""
    from aris_ctl.analysis.check import analyze
    from aris_ctl.report.pdf import _point_table_rows

    config, model, k = designs["cm_only"]
    rows = {r[0]: (r, ok) for r, ok in _point_table_rows(analyze(config, model, k))}
    judged = {r.name: r for r in run_check(config, model, k).requirements}
    top, ok = rows["rel_disp.rack_top.y"]
    assert top[-1] == "FAIL" and ok is False
    assert float(top[5]) == pytest.approx(judged["budget.rel_disp_points.y"].worst_margin_db,
                                          abs=5e-3)
    assert rows["rel_disp.cm.x"][0][-1] == "PASS"
    loose = _variant(lambda raw: (_mass_centre_only(raw), _points_listed(["E", "cm"], True)(raw)))
    rows = {r[0]: (r, ok) for r, ok in _point_table_rows(analyze(loose, model, k))}
    assert rows["rel_disp.rack_top.y"][0][-1] == "info" and rows["rel_disp.rack_top.y"][1] is None
