"""Table pages of a report: text whole (wrapped at spaces, never cut), fitted to the page.

Examples
--------
>>> text = "x " * 80 + "(minimum 6 dB)"
>>> fig = table_page("t", ["requirement", "where"], [["margins.gain", text]])
>>> fig.axes[0].tables[0][1, 1].get_text().get_text().endswith("(minimum 6 dB)")
True
"""

from __future__ import annotations

import textwrap

from matplotlib.figure import Figure

from .figures import PAGE

WRAP_CHARS = 100   # a table cell's longest line: longer text wraps at spaces, never cut
NOTE_CHARS = 185   # a table note's line at 8 pt across 0.9 of the page (11.69 in)
WRAPPED_LINE = 0.7   # a wrapped line's height in rows: its text (1.2 x the font) over a row


def table_page(title: str, header: list[str], rows: list[list[str]],
               status: list[bool | None] | None = None, note: str = "") -> Figure:
    """A table page; rows with ``status`` False are red, True green, None grey.

    A cell longer than WRAP_CHARS characters wraps onto more lines of a taller row (a
    requirement's text ends in its limit, which a cut would lose); the font shrinks until the
    table fits the page in width and height.
    """
    fig = Figure(figsize=PAGE)
    fig.text(0.05, 0.95, title, fontsize=16, weight="bold", va="top")
    ax = fig.add_axes([0.03, 0.06, 0.94, 0.82])
    ax.axis("off")
    if not rows:
        ax.text(0.5, 0.5, "(nothing to show)", ha="center")
        return fig
    cells, lines = _wrapped(rows, WRAP_CHARS)
    dense = 1 + sum(lines) >= 22
    table = ax.table(cellText=cells, colLabels=header, loc="upper center", cellLoc="left")
    table.auto_set_font_size(False)
    size = 7 if dense else 9
    table.set_fontsize(size)
    table.scale(1.0, 1.1 if dense else 1.35)
    _pad_columns(table, [header] + cells, lines)
    table.auto_set_column_width(list(range(len(header))))
    _fit_page(fig, ax, table, size)
    colors = {True: "#d8f0d8", False: "#f6d0d0", None: "#eeeeee"}
    for i, st in enumerate(status or []):
        for j in range(len(header)):
            table[i + 1, j].set_facecolor(colors[st])
    for j in range(len(header)):
        table[0, j].set_text_props(weight="bold")
    if note:
        fig.text(0.05, 0.02, textwrap.fill(note, NOTE_CHARS), fontsize=8, va="bottom")
    return fig


def _wrapped(rows: list[list[str]], width: int) -> tuple[list[list[str]], list[int]]:
    """The cells with every text longer than ``width`` wrapped at spaces (a word longer than
    a line stays whole), and the number of lines of each row."""
    cells = [[textwrap.fill(str(c), width, break_long_words=False, break_on_hyphens=False)
              if len(str(c)) > width else str(c) for c in row] for row in rows]
    return cells, [1 + max(c.count("\n") for c in row) for row in cells]


def _pad_columns(table, texts: list[list[str]], lines: list[int]) -> None:
    """Rows of wrapped cells one WRAPPED_LINE taller per line; each column's text about half a
    character from its left edge. (Matplotlib pads by a fraction of the cell's width, 0.1:
    a 100-character column's text started ten characters in.)"""
    widths = [max(len(line) for row in texts for line in row[j].split("\n"))
              for j in range(len(texts[0]))]
    for (i, j), cell in table.get_celld().items():
        cell.PAD = min(0.1, 1.0 / max(widths[j], 1))
        if i > 0:   # a wrapped line adds its text's height, not another row's padding
            cell.set_height(cell.get_height() * (1 + WRAPPED_LINE * (lines[i - 1] - 1)))


def _fit_page(fig, ax, table, size: float) -> None:
    """Shrink the font of a table wider than its axes until it fits (long requirement names
    or texts otherwise run off both edges of the page), and a table taller than its axes
    (rows and font together) so that it ends above the page's note."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    renderer = FigureCanvasAgg(fig).get_renderer()
    for _ in range(4):
        table_box, ax_box = table.get_window_extent(renderer), ax.get_window_extent(renderer)
        wide = table_box.width / max(ax_box.width, 1.0) / 0.96
        tall = table_box.height / max(ax_box.height, 1.0) / 0.98
        if max(wide, tall) <= 1.0:
            return
        if tall > 1.0:   # exact: the rows' heights are set, not measured
            table.scale(1.0, 1.0 / tall)
        size = size / max(wide, tall) * 0.96
        table.set_fontsize(size)   # the auto column widths follow the font at each draw
        if wide <= 1.0:   # it fitted across: a smaller font only narrows it (no new layout,
            return        # ~0.08 s on the pass/fail page)
