"""Tables that never cut a value: full width off a terminal, wrapped at spaces on a narrow one.

rich shortens a cell that does not fit with ``…`` (``2,065 [2,013-2,08…``). The CLI's tables
are :class:`FitTable`: no column gets narrower than its longest word, so on a narrow terminal
a value wraps only between its words (a step count's median, spread and run count each stay
whole), and a table wider than the terminal first drops its outer border. Off a terminal the
console is unlimited (:class:`~cogarch.cli.common.CliConsole`): every row stays on one line.
"""

from __future__ import annotations

from rich import box
from rich.console import Console, ConsoleOptions, RenderResult
from rich.table import Table

#: Columns whose values are names (left-aligned); all others are numbers (right-aligned).
NAME_COLUMNS = frozenset(
    {"agent", "scenario", "mode", "metric", "rule", "status", "detail", "step"}
)


class FitTable(Table):
    """A rich Table that never cuts a value: it drops its outer border when it does not fit,
    then narrows its widest columns, none below its longest word (a value wraps at spaces)."""

    def __rich_console__(self, console: Console, options: ConsoleOptions) -> RenderResult:
        n = len(self.columns)
        cells = [[str(c.header), *(str(x) for x in c.cells)] for c in self.columns]
        lines = [[ln for cell in col for ln in cell.splitlines() or [""]] for col in cells]
        natural = [max(len(ln) for ln in col) for col in lines]
        words = [max((len(w) for ln in col for w in ln.split()), default=1) for col in lines]
        saved_box, saved_edge = self.box, self.show_edge
        saved_widths: list[int | None] = [c.width for c in self.columns]

        def total(widths: list[int]) -> int:
            pads = sum(self._get_padding_width(i) for i in range(n))
            return sum(widths) + pads + self._extra_width

        widths = list(natural)
        if total(widths) > options.max_width:
            self.box, self.show_edge = box.SIMPLE_HEAD, False
            while total(widths) > options.max_width:
                i = max(range(n), key=lambda j: widths[j] - words[j])
                if widths[i] <= words[i]:
                    break  # every column at its longest word: rich folds what is left
                widths[i] -= 1
            for column, width in zip(self.columns, widths, strict=True):
                column.width = width
        try:
            yield from super().__rich_console__(console, options)
        finally:
            self.box, self.show_edge = saved_box, saved_edge
            for column, saved in zip(self.columns, saved_widths, strict=True):
                column.width = saved


def table(*columns: str, title: str | None = None, caption: str | None = None) -> FitTable:
    """A table with the given column headers; values wrap only at spaces, never with ``…``."""
    # At least as wide as its title, so a short table does not wrap its title.
    t = FitTable(title=title, caption=caption, min_width=len(title or "") or None)
    for name in columns:
        t.add_column(
            name,
            justify="left" if name in NAME_COLUMNS else "right",
            overflow="fold",
        )
    return t
