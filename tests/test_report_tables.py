"""Table pages of the report: every cell's text whole (wrapped, never cut), inside its cell,
and the table inside the page."""

from types import SimpleNamespace

import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg

from aris_ctl.report.pdf import passfail_page
from aris_ctl.report.tables import WRAP_CHARS, table_page

LONG = ("all loops at the plant input at once: alpha 0.814, 7.5 dB / 44.3 deg, limited at "
        "0.4293 Hz, sampled at 1000 Hz (tustin, 1 sample(s) delay + hold) (minimum 6 dB / 35 deg)")


def _drawn(fig):
    renderer = FigureCanvasAgg(fig).get_renderer()
    fig.draw(renderer)
    return renderer, fig.axes[0].tables[0]


def _cell_texts(table):
    return {key: cell.get_text().get_text() for key, cell in table.get_celld().items()}


@pytest.mark.parametrize("n_rows", [3, 40])
def test_long_cells_wrap_whole_and_stay_inside_their_cells_and_the_page(n_rows):
    rows = [[f"margins.disk_input_{i}", "PASS", "1.50", LONG if i % 2 else "short"]
            for i in range(n_rows)]
    fig = table_page("t", ["requirement", "verdict", "worst margin [dB]", "where"], rows,
                     note="a note " * 60)
    renderer, table = _drawn(fig)
    texts = _cell_texts(table)
    for i, row in enumerate(rows):
        shown = texts[i + 1, 3]
        assert shown.replace("\n", " ") == row[3]   # whole: the limit at its end is there
        assert max(len(line) for line in shown.split("\n")) <= WRAP_CHARS
    assert "\n" in texts[2, 3] and "\n" not in texts[1, 3]
    page, axes = fig.bbox, fig.axes[0].get_window_extent(renderer)
    box = table.get_window_extent(renderer)
    assert box.x0 >= page.x0 and box.x1 <= page.x1
    assert box.y0 >= axes.y0 - 1 and box.y1 <= axes.y1 + 1   # above the note, below the title
    for cell in table.get_celld().values():   # wrapped text fits its taller row
        inner, outer = cell.get_text().get_window_extent(renderer), cell.get_window_extent(renderer)
        assert outer.x0 <= inner.x0 and inner.x1 <= outer.x1 + 0.5
        assert outer.y0 <= inner.y0 + 0.5 and inner.y1 <= outer.y1 + 0.5


def test_text_starts_near_its_cells_left_edge_in_a_wide_column():
    """Matplotlib pads by a tenth of the cell's width: a 100-character column's text began ten
    characters in."""
    fig = table_page("t", ["a", "b"], [["x", LONG[:90]], ["y", "z"]])
    renderer, table = _drawn(fig)
    cell = table[1, 1]
    gap = cell.get_text().get_window_extent(renderer).x0 - cell.get_window_extent(renderer).x0
    assert gap < 0.02 * cell.get_window_extent(renderer).width


def test_the_pass_fail_page_shows_each_requirement_whole():
    """It sliced the text at 95 / 70 characters, losing the limit ('(minimum 6 dB / 35')."""
    req = SimpleNamespace(name="margins.disk_input", passed=True, worst_margin_db=1.5,
                          where=LONG, source="Seiler et al. 2020")
    info = SimpleNamespace(name="margins.disk_output", passed=True, where=LONG, source="info")
    result = SimpleNamespace(requirements=[req], info=[info], ok=True)
    _, table = _drawn(passfail_page(result))
    texts = [t.replace("\n", " ") for t in _cell_texts(table).values()]
    assert LONG in texts and f"{LONG} (info)" in texts
