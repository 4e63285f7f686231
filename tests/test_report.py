"""The report writes a PDF with every section, one PNG per figure and summary.json."""

import json

import numpy as np
import pytest

from aris_ctl.report.pdf import write_report
from aris_ctl.testing.examples import report_config, sdof_isolator, soft_pd

SECTIONS = ["title", "model summary", "design summary", "transmissibility translational",
            "transmissibility rotational", "compliance", "loop shapes", "one-third-octave bands",
            "budgets", "margins", "robustness margins", "loop gain and disk margin",
            "characteristic loci", "pole map",
            "time responses", "pass/fail"]  # + "closed-loop budgets" with time_domain scenarios


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    model, k = sdof_isolator(fn_hz=0.002, zeta=0.05), soft_pd()
    cfg = report_config({"budgets": {"rattlespace": "5 cm", "current_limit": "3 A"}})
    meta = {"method": "pd (hand-made fixture)", "h2_norm": 1.5, "controller_order": 6}
    return out, write_report(cfg, model, k, meta, out / "r.pdf", out / "png", png_dpi=50)


def test_report_has_every_section_and_one_png_per_page(report):
    out, res = report
    assert res.sections == SECTIONS
    data = res.pdf.read_bytes()
    assert data.startswith(b"%PDF")
    assert len(res.pngs) == len(SECTIONS)
    for p in res.pngs:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(out.rglob("*.tmp"))  # atomic writes leave no temporaries


def test_png_names_are_known_before_the_analysis(report):
    """report checks the page PNG names against its inputs before analysing: every name a
    report writes is one of possible_png_names()."""
    from aris_ctl.report.pdf import PAGE_ORDER, possible_png_names

    _, res = report
    assert {p.name for p in res.pngs} <= possible_png_names()
    assert res.sections == [p for p in PAGE_ORDER if p in res.sections]
    assert "04_mixed_trade_off.png" in possible_png_names()   # an optional page's name


def test_pdf_page_count(report):
    _, res = report
    pages = res.pdf.read_bytes().count(b"/Type /Page") - res.pdf.read_bytes().count(
        b"/Type /Pages")
    assert pages == len(SECTIONS)


def test_summary_json_has_every_pass_fail_number(report):
    _, res = report
    summary = json.loads(res.summary_json.read_text())
    assert summary["config"]["sha256"] == "ab" * 32
    assert summary["stable"] is True and summary["passed"] == res.check.ok
    names = [r["name"] for r in summary["requirements"]]
    assert names == [r.name for r in res.check.requirements]
    for r in summary["requirements"]:
        assert {"name", "passed", "worst_margin_db", "where", "value", "limit"} <= set(r)
    assert "rel_disp.x" in summary["budgets"] and summary["margins"]


def test_each_png_is_its_page_at_the_given_dpi(report):
    """The PNGs are the PDF's pages rasterized (not a second drawing): A4 landscape at the
    report's 50 dpi, in page order, no two alike, none blank."""
    from PIL import Image

    _, res = report
    images = [np.asarray(Image.open(p).convert("L"), dtype=float) for p in res.pngs]
    for im in images:
        # PDFium rounds the page size in points up or down by one pixel
        assert abs(im.shape[0] - 8.27 * 50) <= 1 and abs(im.shape[1] - 11.69 * 50) <= 1
        assert im.min() < 128 < im.max()          # ink on paper
    for a, b in zip(images[:-1], images[1:], strict=True):
        assert np.abs(a - b).mean() > 0.1          # consecutive pages differ


@pytest.mark.parametrize("name", ["01_title.png", "manifest.json"])
def test_summary_onto_a_file_of_the_png_set_is_refused_before_drawing(tmp_path, name):
    from typer.testing import CliRunner

    from aris_ctl.app.cli import app

    from .conftest import ROOT

    r = CliRunner().invoke(app, ["synthesize", "h2", str(ROOT / "configs" / "mim.yaml"),
                                 "-o", str(tmp_path / "K.npz")])
    assert r.exit_code == 0, r.output
    r = CliRunner().invoke(app, ["report", str(ROOT / "configs" / "mim.yaml"), "--controller",
                                 str(tmp_path / "K.npz"), "-o", str(tmp_path / "rp" / "r.pdf"),
                                 "--summary", str(tmp_path / "rp" / "r_png" / name)])
    assert r.exit_code == 2 and r.stderr.startswith("aris-ctl: error: --summary:"), r.output
    assert "PNG set" in r.stderr and not (tmp_path / "rp").exists()


def test_compare_with_the_same_design_is_refused(tmp_path):
    from typer.testing import CliRunner

    from aris_ctl.app.cli import app

    from .conftest import ROOT

    mim = str(ROOT / "configs" / "mim.yaml")
    k = tmp_path / "K.npz"
    assert CliRunner().invoke(app, ["synthesize", "h2", mim, "-o", str(k)]).exit_code == 0
    for extra, why in ((["--compare", str(k)], "is the --controller"),
                       (["--compare", str(tmp_path / "K2.npz")] * 2, "given twice")):
        (tmp_path / "K2.npz").write_bytes(k.read_bytes())
        r = CliRunner().invoke(app, ["report", mim, "--controller", str(k), *extra,
                                     "-o", str(tmp_path / "rp" / "r.pdf")])
        assert r.exit_code == 2 and why in r.stderr, r.output
    assert not (tmp_path / "rp").exists()
