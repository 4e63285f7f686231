"""Pages drawn in two processes are the pages drawn in one: the same PNGs pixel for pixel, the
PDF's pages in order, the document information kept; a helper that is busy, broken or slow
only moves pages to this process."""

import time
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from multiprocessing import get_context

import numpy as np
import pypdfium2 as pdfium
import pytest
from matplotlib.figure import Figure
from PIL import Image

from aris_ctl.report.figures import log_grid
from aris_ctl.report.pages import PageWriter, lent_helper, merge_parts

INFO = {"Title": "aris-ctl isolation report: pages test", "Creator": "aris-ctl test"}


def _pages(n: int = 7) -> list[Figure]:
    """Pages that differ (text, a log plot of varying cost), like a report's."""
    figs = []
    for i in range(n):
        fig = Figure(figsize=(4, 3))
        fig.text(0.1, 0.9, f"page {i}", fontsize=14)
        if i % 2:
            ax = fig.add_subplot()
            f = np.logspace(-3, 3, 200 * i)
            ax.loglog(f, 1 / (1 + (f / (i + 1)) ** 2))
            log_grid(ax)
        figs.append(fig)
    return figs


def _write(tmp_path, name: str, jobs: int, pool=None, n: int = 7):
    out = tmp_path / name
    out.mkdir()
    pngs = [out / f"{i:02d}.png" for i in range(n)]
    if pool is None:
        with PageWriter(jobs) as writer:
            writer.write(iter(_pages(n)), out / "r.pdf", pngs, 40, INFO)
    else:
        with lent_helper(pool), PageWriter(jobs) as writer:
            writer.write(iter(_pages(n)), out / "r.pdf", pngs, 40, INFO)
    return out / "r.pdf", pngs


def _pixels(path):
    return np.asarray(Image.open(path).convert("RGB"))


def _texts(pdf_path) -> list[str]:
    doc = pdfium.PdfDocument(str(pdf_path))
    try:
        return [next(w for w in doc[i].get_textpage().get_text_range().splitlines()
                     if w.startswith("page "))
                for i in range(len(doc))]
    finally:
        doc.close()


def _assert_same_report(one, two):
    (pdf1, png1), (pdf2, png2) = one, two
    for a, b in zip(png1, png2, strict=True):
        assert np.array_equal(_pixels(a), _pixels(b)), b.name
    n = len(png1)
    assert _texts(pdf1) == _texts(pdf2) == [f"page {i}" for i in range(n)]
    doc = pdfium.PdfDocument(str(pdf2))
    try:
        assert len(doc) == n and doc.get_metadata_value("Title") == INFO["Title"]
        for i, png in enumerate(png2):   # each PNG is its page of the merged PDF
            assert np.array_equal(np.asarray(doc[i].render(scale=40 / 72).to_pil()),
                                  _pixels(png))
    finally:
        doc.close()


def test_two_processes_draw_the_pages_of_one(tmp_path):
    _assert_same_report(_write(tmp_path, "one", 1), _write(tmp_path, "two", 2))


def _sleep(seconds):
    time.sleep(seconds)


def _die():
    import os
    os._exit(3)


def _slowly(figs, seconds: float, burst: int = 0):
    """Pages that take a while to make (the helper draws the early ones), the last ``burst``
    made at once: they are still queued when this process turns to the back, so it takes
    some even when a loaded machine lets the helper run ahead (with a delay before the
    last page too, the helper drew all 7 once while a second process held the other core)."""
    figs = list(figs)
    for i, fig in enumerate(figs):
        if i < len(figs) - burst:
            time.sleep(seconds)
        yield fig


def test_both_processes_draw_and_the_split_is_invisible(tmp_path):
    pool = ProcessPoolExecutor(1, mp_context=get_context("spawn"))
    pool.submit(_sleep, 0.0).result()   # started and warm
    out = tmp_path / "split"
    out.mkdir()
    pngs = [out / f"{i:02d}.png" for i in range(7)]
    with lent_helper(pool), PageWriter(2) as writer:
        theirs = writer.write(_slowly(_pages(), 0.15, burst=3), out / "r.pdf", pngs, 40,
                              INFO)
    pool.shutdown(wait=True)
    assert 0 < len(theirs) < 7 and theirs == list(range(len(theirs)))   # a front, and no more
    _assert_same_report(_write(tmp_path, "one", 1), (out / "r.pdf", pngs))


def test_a_busy_lent_helper_leaves_its_pages_to_this_process(tmp_path):
    """The helper's earlier task runs first; meanwhile this process draws from the back."""
    pool = ProcessPoolExecutor(1, mp_context=get_context("spawn"))
    busy = pool.submit(_sleep, 1.0)
    try:
        out = tmp_path / "busy"
        out.mkdir()
        pngs = [out / f"{i:02d}.png" for i in range(7)]
        with lent_helper(pool), PageWriter(2) as writer:
            theirs = writer.write(_pages(), out / "r.pdf", pngs, 40, INFO)
        two = out / "r.pdf", pngs
    finally:
        pool.shutdown(wait=True)
    # all drawn here from the back but the front tasks the executor had already queued for
    # its worker (it queues max_workers + 1 = 2 calls, which cannot be cancelled: page 0
    # beside the sleep when the worker had not started it yet, pages 0 and 1 when it had --
    # seen in full-suite runs, where making the pages gives the spawned worker time to start)
    assert busy.done() and theirs in ([], [0], [0, 1])
    _assert_same_report(_write(tmp_path, "one", 1), two)


def test_a_broken_helper_costs_time_not_the_report(tmp_path):
    pool = ProcessPoolExecutor(1, mp_context=get_context("spawn"))
    with pytest.raises(BrokenProcessPool):
        pool.submit(_die).result()
    two = _write(tmp_path, "broken", 2, pool)
    pool.shutdown(wait=True)
    _assert_same_report(_write(tmp_path, "one", 1), two)


def test_merge_keeps_page_order_from_any_split(tmp_path):
    """Parts from the front, from the back (descending), or only descending."""
    parts = {}
    for name, pages in (("front", [0, 1, 2]), ("back", [6, 5, 4, 3]), ("all_back", [6, 5, 4, 3,
                                                                                  2, 1, 0])):
        path = tmp_path / f"{name}.pdf"
        from aris_ctl.report.pages import _Part
        part = _Part(path, INFO)
        figs = _pages()
        for i in pages:
            part.add(i, figs[i])
        part.close()
        parts[name] = (path, pages)
    for split in (["front", "back"], ["back", "front"], ["all_back"]):
        out = tmp_path / f"merged_{'_'.join(split)}.pdf"
        merge_parts([parts[k] for k in split], out)
        assert _texts(out) == [f"page {i}" for i in range(7)]
    with pytest.raises(RuntimeError, match="not each once"):
        merge_parts([parts["front"], parts["front"]], tmp_path / "bad.pdf")


def test_jobs_is_one_or_two():
    for bad in (0, 3, 1.5):
        with pytest.raises(ValueError, match="jobs must be 1 or 2"):
            PageWriter(bad)


def test_cli_jobs_out_of_range_is_one_line_exit_2(tmp_path):
    from typer.testing import CliRunner

    from aris_ctl.app.cli import app

    res = CliRunner().invoke(app, ["report", "configs/mim.yaml", "--controller",
                                   str(tmp_path / "K.npz"), "-o", str(tmp_path / "r.pdf"),
                                   "--jobs", "3"])
    assert res.exit_code == 2
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and "--jobs" in lines[0] and "3" in lines[0]


def test_log_axis_labels_need_no_mathtext():
    """Every label log_grid's formatters write is plain text (no mathtext to parse)."""
    for lim in ((1e-5, 1e4), (1e-3, 1e-1), (1.5e3, 6e3), (0.2, 0.9)):
        fig = Figure()
        ax = fig.add_subplot(xscale="log", yscale="log", xlim=lim, ylim=lim)
        log_grid(ax)
        fig.canvas.draw() if hasattr(fig.canvas, "draw") else None
        labels = [t.get_text() for axis in (ax.xaxis, ax.yaxis)
                  for t in axis.get_ticklabels(which="both")]
        assert labels and all("$" not in s and "\\" not in s for s in labels)
        assert any(s for s in labels)


def test_symlog_axis_labels_need_no_mathtext():
    """The pole map's symlog axes: their 24 mathtext labels were a third of its drawing time
    (0.56 s against 0.17 s); the plain labels read the same (-10³, 0, 10⁻²)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = Figure()
    ax = fig.add_subplot()
    ax.plot([-3e3, -1e-2, 0.0, 1e-4], [-2e3, 5.0, 0.0, 3e2], "o")
    ax.set_xscale("symlog", linthresh=1e-3)
    ax.set_yscale("symlog", linthresh=1e-3)
    log_grid(ax)
    FigureCanvasAgg(fig).draw()
    labels = [t.get_text() for axis in (ax.xaxis, ax.yaxis) for t in axis.get_ticklabels()]
    assert labels and all("$" not in s and "\\" not in s for s in labels)
    assert {"-10³", "0", "10⁻²"} <= set(labels)
