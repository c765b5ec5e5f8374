"""The rich console and tables every text report writes to: styled on a terminal, plain text elsewhere."""

from __future__ import annotations

from collections.abc import Collection, Sequence
from typing import IO, Any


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
        file=file,
        force_terminal=color,
        no_color=not color,
        color_system="auto" if color else None,
        highlight=False,
        width=width or (None if color else plain_width),
        emoji=False,
        soft_wrap=True,
    )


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
        # "fold" marks a word column for add_row; a number column never needs to overflow.
        out.add_column(name, justify=justify, overflow="fold" if name in text else "ellipsis", min_width=1)  # type: ignore[arg-type]
    return out


#: Widest word a wrapping column keeps whole. [characters]
WORD = 12


def add_row(table: Any, *cells: str) -> None:
    """Add a row, widening each column's minimum: a number column to its cell, a word column to its longest word."""
    from rich.text import Text

    for column, cell in zip(table.columns, cells):
        plain = Text.from_markup(cell).plain
        if column.overflow == "fold":
            width = min(WORD, max((len(word) for word in plain.split()), default=0))
        else:
            width = Text(plain).cell_len
        column.min_width = max(column.min_width or 0, width)
    table.add_row(*cells)
