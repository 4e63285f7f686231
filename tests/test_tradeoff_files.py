"""Trade-off curve files: published as one set, read back only for their own config, drawn on
the report's "mixed trade-off" page."""

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from aris_ctl.app.cli import app
from aris_ctl.app.curves import read_curve, tradeoff_page_data
from aris_ctl.core.errors import ConfigError
from aris_ctl.design.plant import save_plant
from aris_ctl.testing.catalog import scherer_ex7

H2_OPT = 7.74835   # Scherer, Gahinet & Chilali (1997) Ex. 7, the H2 channel's optimum


@pytest.fixture(scope="module")
def curve(tmp_path_factory):
    """A two-point curve of Scherer Ex. 7 from a plant file."""
    tmp = tmp_path_factory.mktemp("curve")
    plant = tmp / "p.npz"
    save_plant(scherer_ex7(), plant)
    out = tmp / "curve.csv"
    r = CliRunner().invoke(app, ["tradeoff", "--plant", str(plant), "--gammas", "7,9.5",
                                 "-o", str(out)])
    assert r.exit_code == 0, r.output
    return tmp, plant, out


def test_curve_is_one_set_with_its_bounds_and_source(curve):
    tmp, plant, out = curve
    manifest = json.loads((tmp / "curve.manifest.json").read_text())
    assert set(manifest["members"]) == {"curve.csv", "curve.png"}
    assert manifest["bounds"]["h2_optimum"] == pytest.approx(H2_OPT, rel=1e-5)
    assert manifest["bounds"]["verified_points"] == 2
    assert len(manifest["plant_sha256"]) == 64 and "config_sha256" not in manifest


def test_curve_outputs_are_refused_before_the_sweep(curve, tmp_path):
    """-o onto the plant file (an input), or not a .csv: exit 2, one line, input untouched."""
    _, plant, _ = curve
    odd = tmp_path / "plant.csv"          # an input that is named like a curve
    odd.write_bytes(plant.read_bytes())
    before = odd.read_bytes()
    runner = CliRunner()
    for target, why in ((odd, "also the --plant"), (tmp_path / "curve.txt", "expected a .csv")):
        r = runner.invoke(app, ["tradeoff", "--plant", str(odd), "--gammas", "9.5",
                                "-o", str(target)])
        assert r.exit_code == 2, r.output
        assert len(r.output.strip().splitlines()) == 1 and why in r.output
    assert odd.read_bytes() == before
    assert not list(tmp_path.glob("*.png")) and not list(tmp_path.glob("*.manifest.json"))


def test_a_curve_is_read_only_for_its_own_config(curve, tmp_path):
    _, _, out = curve
    with pytest.raises(ConfigError, match="plant file"):
        read_curve(out, "ab" * 32)     # computed from a plant file, not from this config
    edited = tmp_path / "curve.csv"
    for name in ("curve.csv", "curve.manifest.json", "curve.png"):
        (tmp_path / name).write_bytes((out.parent / name).read_bytes())
    edited.write_text(edited.read_text().replace("verified", "verifiedX", 1))
    with pytest.raises(ConfigError, match="not the one"):
        read_curve(edited, "ab" * 32)
    with pytest.raises(ConfigError, match="no such file"):
        read_curve(tmp_path / "missing.csv", "ab" * 32)


def test_a_curve_of_this_config_reads_back_as_written(tmp_path):
    from aris_ctl.app.curves import write_curve

    rows = [{"gamma": 6.0, "youla_h2": np.nan, "youla_hinf": np.nan, "youla_order": 0,
             "youla_seconds": 1.5, "youla_status": "failed: x, y", "lmi_h2": np.nan,
             "lmi_hinf": np.nan, "lmi_status": "skipped"},
            {"gamma": 8.0, "youla_h2": 7.97, "youla_hinf": 7.99, "youla_order": 12,
             "youla_seconds": 0.5, "youla_status": "verified", "lmi_h2": 8.13,
             "lmi_hinf": 7.9, "lmi_status": "solved"}]
    info = {"h2_optimum": H2_OPT, "hinf_optimum": 5.21506, "hinf_of_h2_design": 11.0}
    write_curve(tmp_path / "c.csv", rows, info, {"config_name": "x", "config_sha256": "cd" * 32})
    back, binfo = read_curve(tmp_path / "c.csv", "cd" * 32)
    assert binfo == info
    for r, b in zip(rows, back, strict=True):
        for k, v in r.items():
            assert (b[k] == v) or (np.isnan(v) and np.isnan(b[k])), k
    with pytest.raises(ConfigError, match="computed for x"):
        read_curve(tmp_path / "c.csv", "ab" * 32)


def test_report_draws_the_tradeoff_page(tmp_path):
    """The page sits after the design summary; a failed point (NaN) is drawn as such."""
    from aris_ctl.report.pdf import write_report
    from aris_ctl.testing.examples import report_config, sdof_isolator, soft_pd

    model, k, cfg = sdof_isolator(fn_hz=0.002, zeta=0.05), soft_pd(), report_config()
    rows = [{"gamma": 6.0, "youla_h2": np.nan, "youla_hinf": np.nan, "lmi_h2": np.nan},
            {"gamma": 8.0, "youla_h2": 7.97, "youla_hinf": 7.99, "lmi_h2": 8.13}]
    info = {"h2_optimum": H2_OPT, "hinf_optimum": 5.21506, "hinf_of_h2_design": 11.0}
    page = {"rows": rows, "info": info,
            "design": {"h2_norm": 7.97, "hinf_norm": 7.99, "label": "this design"}}
    res = write_report(cfg, model, k, {"method": "mixed"}, tmp_path / "r.pdf", tmp_path / "png",
                       png_dpi=40, tradeoff=page)
    assert res.sections[3] == "mixed trade-off"
    assert res.pngs[3].name == "04_mixed_trade_off.png" and res.pngs[3].stat().st_size > 0


def test_page_data_of_a_mixed_design_without_a_curve_are_its_bounds():
    """No curve: the bounds of the config's mixed design plant (the same numbers the
    trade-off sweep starts from); a design that is not mixed and no curve: no page."""
    from pathlib import Path

    from aris_ctl import build_model, load_config
    from aris_ctl.config.sections.design import parse_design
    from aris_ctl.synthesis.problem import design_plant
    from aris_ctl.synthesis.tradeoff import bounds

    config = load_config(Path(__file__).resolve().parents[1] / "configs" / "mim.yaml")
    model = build_model(config)
    assert tradeoff_page_data(config, model, {"method": "h2"}) is None
    meta = {"method": "mixed", "h2_norm": 7.2, "hinf_norm": 0.8, "gamma": 0.85}
    data = tradeoff_page_data(config, model, meta)
    ref = bounds(design_plant("mixed", config, model, parse_design(config.design)))
    assert data["rows"] == [] and data["info"] == ref
    assert data["design"]["h2_norm"] == 7.2 and "0.85" in data["design"]["label"]


@pytest.mark.parametrize("args,key", [
    (["--points", "100000"], "--points"), (["--points", "1"], "--points"),
    (["--order", "-1"], "--order"), (["--order", "0"], "--order"),
    (["--budget", "-5"], "--budget"), (["--budget", "nan"], "--budget"),
    (["--budget", "inf"], "--budget")])
def test_sweep_options_out_of_range_are_refused_before_the_sweep(curve, tmp_path, args, key):
    """--points 100000 ran for hours, --order -1 ended in numpy's 'negative dimensions', a
    NaN or negative budget was taken: each is one line and exit 2 now, nothing written."""
    _, plant, _ = curve
    r = CliRunner().invoke(app, ["tradeoff", "--plant", str(plant), *args,
                                 "-o", str(tmp_path / "c.csv")])
    assert r.exit_code == 2, r.output
    line = r.stderr.strip()
    assert len(line.splitlines()) == 1 and line.startswith(f"aris-ctl: error: {key}:"), line
    assert not list(tmp_path.iterdir())


def test_youla_options_are_checked_by_the_solver_too():
    from aris_ctl.synthesis import synthesize

    for key, value in (("order", -1), ("order", 2.5), ("time_budget", float("nan")),
                       ("max_rounds", -1), ("pole", -1.0)):
        with pytest.raises(ConfigError, match=f"^{key}: expected a (positive|non-negative)"):
            synthesize(scherer_ex7(), method="mixed", solver="youla", gamma=9.5,
                       **{key: value})


def test_report_names_the_tradeoff_option(tmp_path):
    from .conftest import ROOT

    k = tmp_path / "K.npz"
    assert CliRunner().invoke(app, ["synthesize", "h2", str(ROOT / "configs" / "mim.yaml"),
                                    "-o", str(k)]).exit_code == 0
    r = CliRunner().invoke(app, ["report", str(ROOT / "configs" / "mim.yaml"), "--controller",
                                 str(k), "--tradeoff", str(k), "-o", str(tmp_path / "r.pdf")])
    assert r.exit_code == 2 and r.stderr.startswith("aris-ctl: error: --tradeoff:"), r.output



def test_bounds_below_the_optimum_or_repeated_are_refused(curve, tmp_path):
    """Scherer Ex. 7's H-infinity optimum is 5.2151: a bound at or below it has no controller
    (rows of NaN were published with exit 0, replacing a good curve); a bound given twice is
    refused too. Nothing is written."""
    _, plant, _ = curve
    runner = CliRunner()
    for gammas, why in (("5.0,7", "above the H-infinity optimum 5.21511"),
                        ("7,9.5,7", "7 is repeated")):
        r = runner.invoke(app, ["tradeoff", "--plant", str(plant), "--gammas", gammas,
                                "-o", str(tmp_path / "c.csv")])
        assert r.exit_code == 2 and why in r.stderr, r.output
        assert len(r.stderr.strip().splitlines()) == 1
    assert not list(tmp_path.iterdir())


def test_a_curve_without_a_verified_point_is_a_failure_and_not_written(curve, tmp_path,
                                                                        monkeypatch):
    from aris_ctl.synthesis import tradeoff as tr

    _, plant, _ = curve
    failed = ([{"gamma": 6.0, "youla_status": "failed: no basis order meets gamma"}],
              {"verified_points": 0})
    monkeypatch.setattr(tr, "tradeoff_curve", lambda *a, **k: failed)
    r = CliRunner().invoke(app, ["tradeoff", "--plant", str(plant), "--gammas", "6",
                                 "-o", str(tmp_path / "c.csv")])
    assert r.exit_code == 3 and "no point of the curve was verified" in r.stderr, r.output
    assert not list(tmp_path.iterdir())
