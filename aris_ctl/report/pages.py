"""A report's pages written to its PDF and PNGs, in this process or shared with a helper.

Drawing a page with matplotlib's PDF backend (~0.12 s on the design reports) and
rasterizing it with PDFium (~0.03 s) hold the GIL, so threads cannot share the work; a second
process can. With ``jobs=2``, :class:`PageWriter` starts a spawned helper when the report
begins (its imports and a warm-up page overlap the analysis). :meth:`PageWriter.write` takes
the pages as they are made and hands each to the helper at once, as a task (a pickled
:class:`~matplotlib.figure.Figure`: artists and data, drawn there exactly as here), so the
helper draws from the front while this process is still making the later pages. Once all
are made, this process takes pages from the back -- every task the helper has not started is
cancelled and drawn here -- so both sides end within about a page of each other whatever the
pages cost. Each side writes one part (a PDF of its pages, then their PNGs, rasterized from
it); PDFium merges the parts into the report's PDF in page order, keeping the document
information (title, creator) of the part it merges into. (A PDF per page instead would cost
~45 ms a page to embed the fonts again.)

A helper that cannot start or dies (a restricted or overloaded machine) costs time, not the
report: the pages it did not deliver are drawn here. Any other error of a helper is raised.

Examples
--------
>>> from matplotlib.figure import Figure
>>> import tempfile, pathlib
>>> d = pathlib.Path(tempfile.mkdtemp())
>>> with PageWriter(jobs=1) as writer:
...     by_helper = writer.write([Figure(), Figure()], d / "r.pdf", [d / "1.png", d / "2.png"],
...                              dpi=20, info={"Title": "two blank pages"})
>>> sorted(p.name for p in d.iterdir()), by_helper
(['1.png', '2.png', 'r.pdf'], [])
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

# zlib level of the PNGs: on the design reports' pages level 3 encodes in 0.72 x the time of
# Pillow's default 6 at the same size (2716 vs 2738 kB for a 19-page report)
PNG_COMPRESS_LEVEL = 3
MAX_JOBS = 2   # this process and one helper (a report has ~20 pages)


class _Part:
    """A PDF that pages are added to as they are drawn (``pages``: their report indices)."""

    def __init__(self, path, info: dict):
        self.path, self.info, self.pages = Path(path), dict(info), []
        self._handle = self._pdf = None

    def add(self, index: int, fig) -> None:
        from matplotlib.backends.backend_pdf import PdfPages

        if self._pdf is None:
            self._handle = open(self.path, "wb")
            self._pdf = PdfPages(self._handle, metadata=self.info)
        self._pdf.savefig(fig)
        self.pages.append(index)

    def close(self) -> None:
        if self._pdf is not None:
            self._pdf.close()
            self._handle.close()
            self._pdf = None

    def write_pngs(self, png_paths, dpi: int) -> None:
        """The PNG of each page (``png_paths``: by report index)."""
        if self.pages:
            write_pngs(self.path, [Path(png_paths[i]) for i in self.pages], dpi)


def draw_part(figures, pdf_path, png_paths, dpi: int, info: dict) -> None:
    """``figures`` as the pages of the PDF ``pdf_path`` (document information ``info``),
    then one PNG per page rasterized from that PDF."""
    part = _Part(pdf_path, info)
    try:
        for i, fig in enumerate(figures):
            part.add(i, fig)
    finally:
        part.close()
    part.write_pngs(png_paths, dpi)


def write_pngs(pdf_path: Path, png_paths: list[Path], dpi: int,
               positions: list[int] | None = None) -> None:
    """One PNG per page of the written PDF, rasterized by PDFium (pypdfium2).

    Every figure is drawn once (the vector PDF); the PNGs are pictures of its very pages.
    Drawing each figure a second time with Agg cost as much as the PDF itself (~0.28 s a page,
    half of a report's time), rasterizing a page costs ~0.03 s. PDFium is not thread-safe, so
    the pages are rasterized here one after the other; the PNG encoding (zlib, which releases
    the GIL: half of the time) runs in two threads beside it. ``positions``: the pages of
    the PDF to rasterize (default all of them), one per PNG.
    """
    from concurrent.futures import ThreadPoolExecutor

    import pypdfium2 as pdfium

    doc = pdfium.PdfDocument(str(pdf_path))
    try:
        positions = list(range(len(doc))) if positions is None else positions
        if len(positions) != len(png_paths) or max(positions, default=0) >= len(doc):
            raise RuntimeError(f"report: pages {positions} of a {len(doc)}-page PDF for "
                               f"{len(png_paths)} PNGs")
        with ThreadPoolExecutor(max_workers=2) as pool:
            bitmaps, saves = [], []
            for i, path in zip(positions, png_paths, strict=True):
                bitmaps.append(doc[i].render(scale=dpi / 72.0))  # alive until saved
                saves.append(pool.submit(bitmaps[-1].to_pil().save, path, format="PNG",
                                         compress_level=PNG_COMPRESS_LEVEL))
            for save in saves:
                save.result()
    finally:
        doc.close()


def merge_parts(parts: list[tuple[Path, list[int]]], out: Path) -> None:
    """One PDF ``out`` of the parts' pages in page order.

    ``parts`` are (PDF, the report index of each of its pages) pairs holding every page
    0..n-1 once. The others are inserted into the largest part whose pages are in
    increasing order (each lands at its index; its document information is kept: PDFium
    cannot write a new one). Where no part is in order (only when one process drew every
    page from the back), the pages are appended in order to the first and its own removed.
    """
    import pypdfium2 as pdfium

    where = {i: (k, j) for k, (_, pages) in enumerate(parts) for j, i in enumerate(pages)}
    if sorted(where) != list(range(sum(len(pages) for _, pages in parts))):
        raise RuntimeError(f"report: the parts hold pages {sorted(where)}, not each once")
    ordered = [k for k, (_, pages) in enumerate(parts) if pages == sorted(pages)]
    docs = [pdfium.PdfDocument(str(path)) for path, _ in parts]
    if ordered:
        base = max(ordered, key=lambda k: len(parts[k][1]))
        merged, stale = docs[base], 0
    else:
        base, merged = None, pdfium.PdfDocument(str(parts[0][0]))
        stale = len(merged)
    try:
        for i in range(len(where)):   # in page order: pages 0..i-1 are in place before i
            k, j = where[i]
            if k != base:
                merged.import_pages(docs[k], pages=[j], index=None if stale else i)
        for _ in range(stale):
            merged.del_page(0)
        merged.save(str(out))
    finally:
        for doc in {id(d): d for d in (*docs, merged)}.values():
            doc.close()


# ------------------------------------------------------------------------- the helper side
_PART: _Part | None = None   # in a helper: the part being drawn


def _helper_add(part_path, info: dict, index: int, fig) -> int:
    """A helper's task: draw page ``index`` into its part (opened at its first page; a part
    of an earlier write that never finished -- its report failed -- is dropped)."""
    global _PART
    if _PART is not None and _PART.path != Path(part_path):
        _PART.close()
        _PART = None
    if _PART is None:
        _PART = _Part(part_path, info)
    _PART.add(index, fig)
    return index


def _helper_finish() -> tuple[Path, list[int]] | None:
    """A helper's task after its last page: close its part; (part, its pages) or None."""
    global _PART
    part, _PART = _PART, None
    if part is None:
        return None
    part.close()
    return part.path, part.pages


def _helper_png(part_path, position: int, png_path, dpi: int) -> None:
    """A helper's task: the PNG of one page of a part."""
    write_pngs(Path(part_path), [Path(png_path)], dpi, [position])


def _warm_up() -> int:
    """Run in a new helper while the parent analyses: import what drawing needs and draw one
    small page, so that the fonts and PDFium are loaded before the first real page (~0.3 s a
    helper would otherwise add to its part)."""
    import io

    import pypdfium2 as pdfium
    from matplotlib.backends.backend_pdf import PdfPages
    from matplotlib.figure import Figure

    from . import figures  # (classes the pickled pages refer to)

    fig = Figure(figsize=(2, 2))
    ax = fig.add_subplot()
    ax.loglog([1e-3, 1e3], [1e-2, 1e2])
    figures.log_grid(ax)
    ax.set_title("warm-up", weight="bold")
    fig.text(0.1, 0.1, "0.5", family="monospace")
    buf = io.BytesIO()
    with PdfPages(buf) as pdf:
        pdf.savefig(fig)
    doc = pdfium.PdfDocument(buf.getvalue())
    doc[0].render(scale=0.5).to_pil().save(io.BytesIO(), format="PNG")
    doc.close()
    return os.getpid()


# ------------------------------------------------------------------------- this side
def _from_the_back(tasks: list, here) -> set[int]:
    """Take the helper's tasks from the back: each one it has not started (or that never
    reached it: None) is cancelled and done with ``here(i)``, one at a time, while the helper
    takes them from the front; the first it has started ends this (it has every earlier one).
    Returns the indices done here."""
    done = set()
    for i in reversed(range(len(tasks))):
        if tasks[i] is not None and not tasks[i].cancel():
            break
        here(i)
        done.add(i)
    return done


_LENT: list = []   # one-worker executors lent to the PageWriters of this process


@contextlib.contextmanager
def lent_helper(pool):
    """Inside, a ``PageWriter(jobs=2)`` of this process takes ``pool`` -- a one-worker
    :class:`~concurrent.futures.ProcessPoolExecutor` -- as its helper instead of starting
    one, and shuts it down (``wait=False``) after its last task: the worker ends as soon as
    that has run. ``make demo`` lends the worker that drew the h2 report (warm, and idle by
    then) to the mixed report; tasks queued on it before run first, and meanwhile this
    process draws the pages the worker has not started."""
    _LENT.append(pool)
    try:
        yield pool
    finally:
        _LENT.remove(pool)


class PageWriter:
    """Writes pages as a PDF and PNGs in ``jobs`` processes: 1 (this one) or 2 (and a
    spawned helper, started at construction). One :meth:`write` per writer; use as a
    context manager: the helper ends with it."""

    def __init__(self, jobs: int = 1):
        if int(jobs) != jobs or not 1 <= jobs <= MAX_JOBS:
            raise ValueError(f"jobs must be 1 or {MAX_JOBS}, not {jobs!r}")
        self.jobs, self._pool, self._owned, self._dismissed = int(jobs), None, False, False
        if self.jobs > 1:
            self._start()

    def _start(self) -> None:
        from ..core.helper import start_helper

        if _LENT:
            self._pool = _LENT[-1]
            return
        self._owned = True
        # started now: its warm-up overlaps the analysis; None (no processes here): alone
        self._pool = start_helper(_warm_up)
        if self._pool is None:
            self.jobs = 1

    def write(self, figures, pdf_path, png_paths, dpi: int, info: dict) -> list[int]:
        """Pages ``figures`` (an iterable: each is handed on as soon as it is made) to
        ``pdf_path``, one PNG each to ``png_paths`` at ``dpi``. Returns the pages the helper
        drew (none without one)."""
        pdf_path, png_paths = Path(pdf_path), [Path(p) for p in png_paths]
        if self._pool is None:
            draw_part(figures, pdf_path, png_paths, dpi, info)
            return []
        with tempfile.TemporaryDirectory(prefix="aris-ctl-pages-") as tmp:
            figures, tasks = self._hand_on(figures, Path(tmp) / "helper.pdf", info)
            if not figures:   # nothing to draw (as draw_part: no file)
                return []
            mine = _Part(Path(tmp) / "here.pdf", info)
            try:
                _from_the_back(tasks, lambda i: mine.add(i, figures[i]))
            finally:
                finish = self._finish()   # it closes its part beside this side's PNGs
                mine.close()
            mine.write_pngs(png_paths, dpi)
            theirs = self._result(finish)
            if theirs is not None and theirs[1]:
                self._share_pngs(*theirs, png_paths, dpi)
            parts = [p for p in (theirs, (mine.path, mine.pages)) if p is not None and p[1]]
            drawn = {i for _, pages in parts for i in pages}
            lost = [i for i in range(len(figures)) if i not in drawn]   # the helper died
            if lost:
                draw_part([figures[i] for i in lost], Path(tmp) / "rest.pdf",
                          [png_paths[i] for i in lost], dpi, info)
                parts.append((Path(tmp) / "rest.pdf", lost))
            merge_parts(parts, pdf_path)
        return sorted(theirs[1]) if theirs is not None else []

    def _hand_on(self, figures, part_path: Path, info: dict) -> tuple[list, list]:
        """Each figure as it is made, submitted to the helper: (figures, their tasks)."""
        from concurrent.futures.process import BrokenProcessPool

        made, tasks = [], []
        for fig in figures:
            made.append(fig)
            try:
                tasks.append(self._pool.submit(_helper_add, part_path, info, len(tasks), fig))
            except (BrokenProcessPool, RuntimeError):   # broken, or shut down: draw here
                tasks.append(None)
        return made, tasks

    def _finish(self):
        """Ask the helper to close its part (None if it is broken)."""
        from concurrent.futures.process import BrokenProcessPool

        try:
            return self._pool.submit(_helper_finish)
        except (BrokenProcessPool, RuntimeError):
            return None

    def _share_pngs(self, part: Path, pages: list[int], png_paths, dpi: int) -> None:
        """The PNGs of the helper's part: it takes them from the front, this process from
        the back (its part holds the cheap early pages, so its PNGs alone would leave this
        process waiting)."""
        from concurrent.futures.process import BrokenProcessPool

        from ..core.helper import dismiss

        def here(j):
            write_pngs(part, [png_paths[pages[j]]], dpi, [j])

        try:
            tasks = [self._pool.submit(_helper_png, part, j, png_paths[i], dpi)
                     for j, i in enumerate(pages)]
        except (BrokenProcessPool, RuntimeError):   # none could be submitted: all here
            tasks = [None] * len(pages)
        dismiss(self._pool)   # the helper ends as soon as its PNGs do, without a teardown
        self._dismissed = True
        done = _from_the_back(tasks, here)
        for j, task in enumerate(tasks):
            if j not in done:
                try:
                    task.result()
                except BrokenProcessPool:   # the helper died: its PNG is written here
                    here(j)

    @staticmethod
    def _result(finish) -> tuple[Path, list[int]] | None:
        """(part, pages) the helper drew, or None if it could not (its pages are then drawn
        here)."""
        from concurrent.futures.process import BrokenProcessPool

        try:
            return None if finish is None else finish.result()
        except BrokenProcessPool:
            return None

    def close(self) -> None:
        # a dismissed helper is ending already; any other is stopped here, its pages
        # cancelled (a report that failed)
        if self._pool is not None and self._owned and not self._dismissed:
            self._pool.shutdown(wait=True, cancel_futures=True)
        self._pool = None

    def __enter__(self) -> PageWriter:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


__all__ = ["MAX_JOBS", "PageWriter", "draw_part", "lent_helper", "merge_parts", "write_pngs"]
