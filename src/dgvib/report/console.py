"""The rich console and tables every text report writes to: styled on a terminal, plain text elsewhere."""

from __future__ import annotations

from collections.abc import Collection, Sequence
from typing import IO, Any, cast

from dgvib.inert import shown, unforged


def console(file: IO[str], *, color: bool, width: int | None = None, plain_width: int = 120) -> Any:
    """A rich console for ``file``: colour and the terminal's width when ``color``, else plain text.

    Plain text is ``plain_width`` wide unless ``COLUMNS`` says otherwise (a CI log's width).
    """
    import os

    from rich.console import Console

    columns = os.environ.get("COLUMNS", "")
    if not color and width is None and columns.isdigit() and 20 <= int(columns) <= 1000:
        width = int(columns)

    return Console(
        file=cast("IO[str]", _Unforged(file)),
        force_terminal=color,
        no_color=not color,
        color_system="auto" if color else None,
        highlight=False,
        width=width or (None if color else plain_width),
        emoji=False,
        soft_wrap=True,
    )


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


def table(title: str | None, columns: Sequence[tuple[str, str]], *, text: Collection[str] = ()) -> Any:
    """A rich table with a rule under the heading and no outer border; ``columns`` are (name, justify).

    Columns named in ``text`` (names, locations, loads) wrap their words to fit a
    narrow terminal; every other column holds numbers, codes or statuses and is
    never cut: :func:`add_row` keeps it as wide as its widest cell. Headers are
    words and wrap in every column.
    """
    from rich import box
    from rich.table import Table

    out = Table(title=title, title_justify="left", box=box.SIMPLE_HEAD, pad_edge=False, show_edge=False)
    for name, justify in columns:
        # "fold" marks a word column for add_row: a long name (even one word of 120 characters)
        # wraps, then folds, inside its column. A number column never needs to overflow: add_row
        # keeps it as wide as its widest cell, and its cells never wrap. (Not no_wrap on the
        # column: rich would then neither wrap its header nor narrow it, and a narrow terminal
        # would lose the name column instead.)
        out.add_column(name, justify=justify, overflow="fold" if name in text else "ellipsis", min_width=1)  # type: ignore[arg-type]
    return out


def literal(text: object) -> str:
    """Text from a file (a name, a key, a file name) for rich markup: shown inert
    (:func:`dgvib.inert.shown`: no control, bidi or surrogate character) and printed as it is,
    so ``[bold]`` or ``[link=…]`` in a name is text, not markup."""
    from rich.markup import escape

    return escape(shown(str(text)))


#: Widest word a wrapping column keeps whole. [characters]
WORD = 12


def add_row(table: Any, *cells: str) -> None:
    """Add a row, widening each column's minimum: a number column to its cell, a word column to its longest word."""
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
