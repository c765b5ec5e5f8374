"""The console and tables every text report writes to: styled by rich on a terminal, plain text elsewhere.

:func:`table` returns a :class:`dgvib.report.plain.Table` record, laid out when it is printed:
by :class:`dgvib.report.plain.PlainConsole` off a terminal (rich is not even imported: it
costs more than the analysis of a file), by rich on a terminal. Both write the same bytes
when there is no colour; whatever the plain console cannot lay out exactly (a CJK name in a
table) is printed by rich.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Collection, Sequence
from typing import IO, Any, cast

from dgvib.inert import shown, unforged
from dgvib.report.plain import Column, PlainConsole, Row, Table, emoji_code, escape, plain_markup


def console(file: IO[str], *, color: bool, width: int | None = None, plain_width: int = 120) -> Any:
    """A console for ``file``: rich with colour and the terminal's width when ``color``, else plain text.

    Plain text is ``plain_width`` wide unless ``COLUMNS`` says otherwise (a CI log's width).
    """
    columns = os.environ.get("COLUMNS", "")
    if not color and width is None and columns.isdigit() and 20 <= int(columns) <= 1000:
        width = int(columns)
    stream = _Unforged(file)
    if color:
        return RichConsole(stream, color=True, width=width)
    width = width or plain_width
    if not _plain_ok(stream):
        return RichConsole(stream, color=False, width=width)
    return PlainConsole(cast("IO[str]", stream), width, lambda: RichConsole(stream, color=False, width=width))


def _plain_ok(stream: _Unforged) -> bool:
    """Whether rich would write to ``stream`` as :class:`PlainConsole` does: a UTF encoding (else
    rich draws its rules in ASCII), not Windows (a legacy console narrows every line by one), not
    Jupyter (rich displays there instead of writing to the file)."""
    import builtins

    return (
        stream.encoding.lower().startswith("utf") and sys.platform != "win32" and not hasattr(builtins, "get_ipython")
    )


class RichConsole:
    """A rich Console as the reports always used (no highlighting, no emoji codes, soft wrap),
    printing :class:`Table` records as the rich tables they describe."""

    def __init__(self, stream: _Unforged, *, color: bool, width: int | None) -> None:
        from rich.console import Console

        self.console = Console(
            file=cast("IO[str]", stream),
            force_terminal=color,
            no_color=not color,
            color_system="auto" if color else None,
            highlight=False,
            width=width,
            emoji=False,
            soft_wrap=True,
        )

    def print(self, *objects: Any, **options: Any) -> None:
        self.console.print(*(rich_table(o) if isinstance(o, Table) else o for o in objects), **options)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.console, name)


class _Unforged:
    """The console's stream: each line :func:`dgvib.inert.unforged` on its way to ``file``.

    A name is one inert line, but it may still start a line of the report (the heading) or be
    wrapped by a table onto a line of its own: a CI runner must not read ``::error`` there.
    Lines are passed on whole (a partial line waits for its end, or for :meth:`flush`)."""

    def __init__(self, file: IO[str]) -> None:
        self._file = file
        self._partial = ""

    def write(self, text: str) -> int:
        head, newline, tail = (self._partial + text).rpartition("\n")
        if newline:
            self._file.write(unforged(head) + "\n")
        self._partial = tail
        return len(text)

    def flush(self) -> None:
        if self._partial:
            self._file.write(unforged(self._partial))
            self._partial = ""
        self._file.flush()

    def isatty(self) -> bool:
        return bool(getattr(self._file, "isatty", lambda: False)())

    def fileno(self) -> int:
        return int(self._file.fileno())

    @property
    def encoding(self) -> str:
        return str(getattr(self._file, "encoding", None) or "utf-8")


def table(title: str | None, columns: Sequence[tuple[str, str]], *, text: Collection[str] = ()) -> Table:
    """A table with a rule under the heading and no outer border; ``columns`` are (name, justify).

    Columns named in ``text`` (names, locations, loads) wrap their words to fit a
    narrow terminal; every other column holds numbers, codes or statuses and is
    never cut: :func:`add_row` keeps it as wide as its widest cell. Headers are
    words and wrap in every column.
    """
    # A word column's long name (even one word of 120 characters) wraps, then folds, inside its
    # column. A number column never needs to overflow: add_row keeps it as wide as its widest
    # cell, and its cells never wrap. (Not no_wrap on the column: rich would then neither wrap
    # its header nor narrow it, and a narrow terminal would lose the name column instead.)
    return Table(title, [Column(name, justify, fold=name in text) for name, justify in columns])


def rich_table(record: Table) -> Any:
    """The rich Table ``record`` describes: each row added as it was (:func:`add_row` or ``Table.add_row``)."""
    from rich import box
    from rich.table import Table as RichTable

    out = RichTable(title=record.title, title_justify="left", box=box.SIMPLE_HEAD, pad_edge=False, show_edge=False)
    for column in record.columns:
        out.add_column(column.header, justify=column.justify, overflow=column.overflow, min_width=1)  # type: ignore[arg-type]
    for row in record.rows:
        if row.whole:
            _add_rich_row(out, *row.cells)
        else:
            out.add_row(*row.cells)
    return out


def literal(text: object) -> str:
    """Text from a file (a name, a key, a file name) for console markup: shown inert
    (:func:`dgvib.inert.shown`: no control, bidi or surrogate character) and printed as it is,
    so ``[bold]`` or ``[link=…]`` in a name is text, not markup (``rich.markup.escape``'s rule)."""
    return escape(shown(str(text)))


#: Widest word a wrapping column keeps whole. [characters]
WORD = 12


def add_row(table: Any, *cells: str) -> None:
    """Add a row, widening each column's minimum: a number column to its cell, a word column to its longest word."""
    if not isinstance(table, Table):  # a rich Table
        _add_rich_row(table, *cells)
        return
    for column, cell in zip(table.columns, cells):
        text = plain_markup(cell) if isinstance(cell, str) and not emoji_code(cell) else None
        if text is None:  # markup or an emoji code only rich reads (it raises MarkupError as it always did)
            column.min_width = _rich_min_width(column, cell)
            table.rich_only = True
            continue
        if column.fold:
            width = min(WORD, max((len(word) for word in text.split()), default=0))
        else:
            width = len(text)  # a cell that is not narrow() is laid out by rich, which measures it again
        column.min_width = max(column.min_width, width)
    table.rows.append(Row(tuple(cells[: len(table.columns)]), whole=True))


def _rich_min_width(column: Column, cell: Any) -> int:
    """``column``'s min_width once rich has read ``cell`` into a table like it."""
    from rich.table import Table as RichTable

    probe = RichTable()
    probe.add_column(column.header, overflow=column.overflow, min_width=column.min_width)  # type: ignore[arg-type]
    _add_rich_row(probe, cell)
    return int(probe.columns[0].min_width or 0)


def _add_rich_row(table: Any, *cells: str) -> None:
    """add_row on a rich Table: a number cell a one-line Text, each column's min_width widened."""
    from rich.text import Text

    row: list[Any] = []
    for column, cell in zip(table.columns, cells):
        text = Text.from_markup(cell)
        if column.overflow == "fold":
            width = min(WORD, max((len(word) for word in text.plain.split()), default=0))
            row.append(cell)
        else:  # a number, a code or a status: one line, whole
            width = text.cell_len
            text.no_wrap = True
            row.append(text)
        column.min_width = max(column.min_width or 0, width)
    table.add_row(*row)
