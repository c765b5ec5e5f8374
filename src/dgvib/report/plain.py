"""The plain-text console of the text reports (a pipe, a file, a CI log), without rich.

Off a terminal the reports used to be laid out by rich (a Console with no colour and soft
wrap, tables with a rule under the heading and no border); importing rich and laying out the
9L report with it took longer than the analysis. :class:`PlainConsole` writes the same bytes
for what the reports print: markup strings, and the :class:`Table` records that
:func:`dgvib.report.console.table` returns. It follows rich 15's rules for that subset
(written down here, not imported):

- markup: ``[style]…[/]`` tags are removed, ``\\[`` is a literal bracket; a string without
  ``[`` is printed exactly as it is (rich's fast path: its backslashes stay);
- a printed string or a table title is never wrapped (soft wrap);
- a table's column widths: each column between its longest word and its longest line (cell
  padding included), widened to its ``min_width``; a table wider than the console narrows its
  widest columns first, then every column evenly, then each column is measured again at the
  width it got (a column never narrower than its ``min_width``: a table may stay wider);
- a cell wraps its words to the column (``fold``: a long word is cut into pieces; ``ellipsis``:
  a long word is cut with ``…``); a number cell of :func:`dgvib.report.console.add_row` is one
  line, cut with ``…`` only when the column is narrower than it;
- cells are padded one space on each inner side, left or right justified, every line as wide
  as its column (trailing spaces included); columns are joined by one space; the heading is
  bottom-aligned, a row top-aligned, and a rule of ``─`` follows the heading.

Only text whose every character is certainly one terminal cell wide is laid out here
(:func:`narrow`); a table holding any other character (CJK, an emoji, a combining mark), an
emoji code (``:name:``) in a cell, markup rich might refuse, or anything else this module
does not know, is handed to rich (``fallback``) for that print, so the bytes are the same.
"""

from __future__ import annotations

import re
import unicodedata
from collections.abc import Callable, Iterable, Sequence
from typing import IO, Any

__all__ = [
    "Column",
    "PlainConsole",
    "Row",
    "Table",
    "escape",
    "narrow",
    "plain_markup",
]

# ---------------------------------------------------------------------------- markup

#: A tag of console markup, with any backslashes before it: ``\\[bold]`` is a literal ``[bold]``.
_TAG = re.compile(r"((\\*)\[([a-z#/@][^[]*?)])")
#: What :func:`escape` makes literal: a bracket that would open a tag, and the backslashes before it.
_OPENS_TAG = re.compile(r"(\\*)(\[[a-z#/@][^[]*?])")
#: What ``Text.from_markup`` may replace with an emoji (``:name:``, ``:name-text:``); wider than
#: rich's own pattern, on purpose: a cell that may hold one is laid out by rich.
_EMOJI_CODE = re.compile(r":\S*?:")


def escape(text: str) -> str:
    """``text`` as console markup that prints as it is (the rule of ``rich.markup.escape``).

    Every ``[`` that would open a tag gets a backslash, the backslashes before it doubled;
    a single trailing backslash is doubled so that it escapes nothing after it."""

    def literal(match: re.Match[str]) -> str:
        backslashes, tag = match.groups()
        return f"{backslashes}{backslashes}\\{tag}"

    text = _OPENS_TAG.sub(literal, text)
    if text.endswith("\\") and not text.endswith("\\\\"):
        text += "\\"
    return text


def plain_markup(markup: str) -> str | None:
    """The characters rich prints for console markup ``markup``, or None where only rich can say.

    Tags are removed and escaped brackets resolved. None: a closing tag that matches no open
    tag as written (rich may match it after normalising the style, or raise MarkupError) or a
    meta tag ``[@…]`` (rich evaluates its parameters)."""
    if "[" not in markup:
        return markup  # rich's fast path: no tag, no escape resolved
    parts: list[str] = []
    open_tags: list[str] = []
    position = 0
    for match in _TAG.finditer(markup):
        whole, backslashes, tag = match.groups()
        start, end = match.span()
        if start > position:
            parts.append(markup[position:start].replace("\\[", "["))
        position = end
        if backslashes:
            pairs, odd = divmod(len(backslashes), 2)
            parts.append("\\" * pairs)  # each pair is one literal backslash
            if odd:  # the tag itself is escaped: literal text
                parts.append(whole[len(backslashes) :])
                continue
        name = tag.partition("=")[0]
        if name.startswith("@"):
            return None
        if not name.startswith("/"):
            open_tags.append(name)
            continue
        closed = name[1:].strip()
        if not closed:  # [/] closes the last open tag
            if not open_tags:
                return None
            open_tags.pop()
        elif closed in open_tags:
            del open_tags[len(open_tags) - 1 - open_tags[::-1].index(closed)]
        else:
            return None
    parts.append(markup[position:].replace("\\[", "["))
    return "".join(parts)


def emoji_code(markup: str) -> bool:
    """Whether ``markup`` may hold an emoji code, which ``Text.from_markup`` (a row's cells) replaces."""
    return ":" in markup and _EMOJI_CODE.search(markup) is not None


# ------------------------------------------------------------------------- character widths


def _blocks_unsure(code: int) -> bool:
    """Code points whose width rich's tables give as 0 or 2, or changed between Unicode versions,
    though Python calls them narrow: Hangul jamo vowels and finals, the symbols and dingbats where
    emoji live, I Ching and Tai Xuan Jing symbols, and the few older tables zero."""
    return (
        code >= 0x2E80  # CJK and beyond: mostly wide, and not worth the risk
        or 0x1160 <= code <= 0x11FF
        or 0x2600 <= code <= 0x27BF
        or 0x19B0 <= code <= 0x19DF
        or code in (0x06DE, 0x1CF2, 0x1CF3)
    )


def _narrow_character(ch: str) -> bool:
    code = ord(ch)
    return (
        not _blocks_unsure(code)
        and ch.isprintable()  # no control, format, separator (but " "), surrogate, private or unassigned
        and unicodedata.category(ch)[0] != "M"  # no combining mark
        and unicodedata.east_asian_width(ch) not in ("W", "F")
    )


_NARROW: dict[str, bool] = {}


def narrow(text: str) -> bool:
    """Whether every character of ``text`` is certainly one terminal cell wide for rich (every
    Unicode version of its tables): printable, no combining mark, not East Asian wide, no tab."""
    if text.isascii():
        return text.isprintable()
    known = _NARROW
    for ch in text:
        ok = known.get(ch)
        if ok is None:
            ok = known[ch] = _narrow_character(ch)
        if not ok:
            return False
    return True


def _unwrapped(text: str) -> bool:
    """Whether rich prints ``text`` as it is when it does not wrap it (a printed string, a table
    title): no control character, which rich would strip or expand (a tab, a newline)."""
    if text.isascii():
        return text.isprintable()
    return all(unicodedata.category(ch) != "Cc" for ch in text)


# ---------------------------------------------------------------------------- table records


class Column:
    """A column of a :class:`Table`: its heading, ``justify`` ("left" or "right"), whether its
    words wrap and fold (``fold``: names, locations) or it holds numbers, codes and statuses,
    and the width it is never made narrower than (cell padding excluded)."""

    __slots__ = ("header", "justify", "fold", "min_width")

    def __init__(self, header: str, justify: str = "left", fold: bool = False, min_width: int = 1) -> None:
        self.header = header
        self.justify = justify
        self.fold = fold
        self.min_width = min_width

    @property
    def overflow(self) -> str:
        """rich's name of how a long word is cut: "fold" in a word column, "ellipsis" elsewhere."""
        return "fold" if self.fold else "ellipsis"


class Row:
    """The cells of one row (console markup). ``whole``: added by
    :func:`dgvib.report.console.add_row`, whose number cells are one line each; else added by
    :meth:`Table.add_row`, where every cell may wrap."""

    __slots__ = ("cells", "whole")

    def __init__(self, cells: tuple[Any, ...], whole: bool = False) -> None:
        self.cells = cells
        self.whole = whole


class Table:
    """A report table as data, laid out when printed: by :class:`PlainConsole`, or as a rich
    Table (:func:`dgvib.report.console.rich_table`). (Plain classes, not dataclasses: this module
    is imported by every text report, and a dataclass costs a fraction of a millisecond to make.)"""

    __slots__ = ("title", "columns", "rows", "rich_only")

    def __init__(self, title: str | None, columns: list[Column]) -> None:
        self.title = title
        self.columns = columns
        self.rows: list[Row] = []
        #: Only rich can lay this table out (a row's markup or emoji code it alone can read).
        self.rich_only = False

    def add_row(self, *cells: Any) -> None:
        """A row as ``rich.table.Table.add_row`` takes it: every cell may wrap, no minimum width changes."""
        if len(cells) > len(self.columns):
            self.rich_only = True  # rich would add a column
        self.rows.append(Row(tuple("" if c is None else c for c in cells)))


# ------------------------------------------------------------------------------- layout


def _measure_column(cells: Sequence[str], padding: int, min_width: int, limit: int) -> int:
    """The widest a column is laid out at within ``limit`` (``Table._measure_column``'s maximum): its
    longest padded cell, but never below ``min_width`` plus padding (that may exceed ``limit``).

    Only the maximum of rich's measurements sets a width; a cell's is its length plus padding,
    within ``limit``, or all of ``limit`` when the padding leaves no room."""
    if limit < 1:
        return 0
    if limit - padding < 1:
        most = limit
    else:
        most = min(max(map(len, cells)) + padding, limit)
    return max(most, min_width + padding, 0)


def _reduce(total: int, ratios: list[int], maximums: list[int], values: list[int]) -> list[int]:
    """Take ``total`` off ``values`` in proportion to ``ratios``, each at most its maximum (``ratio_reduce``)."""
    ratios = [r if m else 0 for r, m in zip(ratios, maximums)]
    share = sum(ratios)
    if not share:
        return values[:]
    left = total
    out: list[int] = []
    for ratio, maximum, value in zip(ratios, maximums, values):
        if ratio and share > 0:
            taken = min(maximum, round(ratio * left / share))
            out.append(value - taken)
            left -= taken
            share -= ratio
        else:
            out.append(value)
    return out


def _narrowed(widths: list[int], limit: int) -> list[int]:
    """The widest columns narrowed, step by step to the next widest, until the table fits (or cannot)."""
    total = sum(widths)
    excess = total - limit
    while total and excess > 0:
        widest = max(widths)
        next_widest = max((w for w in widths if w != widest), default=0)
        step = widest - next_widest
        if not step:
            break
        ratios = [1 if w == widest else 0 for w in widths]
        widths = _reduce(excess, ratios, [min(excess, step)] * len(widths), widths)
        total = sum(widths)
        excess = total - limit
    return widths


def _column_widths(columns: Sequence[list[str]], paddings: list[int], mins: list[int], limit: int) -> list[int]:
    """Each column's width, padding included, for a table of at most ``limit`` cells of content."""
    widths = [_measure_column(c, p, m, limit) or 1 for c, p, m in zip(columns, paddings, mins)]
    if sum(widths) > limit:
        widths = _narrowed(widths, limit)
        if sum(widths) > limit:  # last resort: every column alike
            widths = _reduce(sum(widths) - limit, [1] * len(widths), widths, widths)
        widths = [_measure_column(c, p, m, max(0, w)) for c, p, m, w in zip(columns, paddings, mins, widths)]
    return widths


def _breaks(text: str, width: int, fold: bool) -> list[int]:
    """Where a line of narrow text breaks to fit ``width`` (``rich._wrap.divide_line``): before a word
    that does not fit; a word longer than a line is cut in pieces (``fold``) or left whole."""
    breaks: list[int] = []
    offset = 0  # cells used on the current line
    for match in _WORDS.finditer(text):
        start, word = match.start(), match.group()
        length = len(word.rstrip())
        if width - offset >= length:
            offset += len(word)
        elif length > width:
            if fold:
                pieces = [word[i : i + width] for i in range(0, len(word), width)]
                for piece in pieces[:-1]:
                    if start:
                        breaks.append(start)
                    start += len(piece)
                if start:
                    breaks.append(start)
                offset = len(pieces[-1])
            else:
                if start:
                    breaks.append(start)
                offset = len(word)
        elif offset and start:
            breaks.append(start)
            offset = len(word)
    return breaks


#: A word with the blanks around it (the first one's leading blanks included).
_WORDS = re.compile(r"\s*\S+\s*")
_TRAILING_BLANKS = re.compile(r"\s+$")


def _cut(text: str, width: int, ellipsis: bool) -> str:
    """``text`` cut to ``width`` cells, its last one ``…`` when ``ellipsis``."""
    if len(text) <= width:
        return text
    return text[: width - 1] + "…" if ellipsis else text[:width]


def _lines(text: str, width: int, justify: str, fold: bool, whole: bool) -> list[str]:
    """The lines of one cell's narrow text at ``width`` (at least 1), each exactly ``width`` wide."""
    if whole or len(text) <= width:  # one line (a text that fits has no break)
        pieces = [text]
    else:
        cuts = [0, *_breaks(text, width, fold), len(text)]
        pieces = []
        for a, b in zip(cuts, cuts[1:]):
            piece = text[a:b]
            excess = len(piece) - width
            if excess > 0:  # blanks beyond the width go
                blanks = _TRAILING_BLANKS.search(piece)
                if blanks is not None:
                    piece = piece[: len(piece) - min(len(blanks.group()), excess)]
            pieces.append(piece)
    ellipsis = not fold
    if justify == "right":
        return [_cut(p.rstrip(), width, ellipsis).rjust(width) for p in pieces]
    return [_cut(p, width, ellipsis).ljust(width) for p in pieces]


def _cell(text: str, width: int, left: int, right: int, column: Column, whole: bool) -> list[str]:
    """The lines of a padded cell in a column ``width`` wide; none when there is no room."""
    inner = width - left - right
    if width < 1 or inner < 1:
        return []
    pad_left, pad_right = " " * left, " " * right
    return [pad_left + line + pad_right for line in _lines(text, inner, column.justify, column.fold, whole)]


def layout(table: Table, width: int) -> str | None:
    """The text rich prints for ``table`` on a console ``width`` wide, or None when only rich can lay it out."""
    if table.rich_only or not table.columns:
        return None
    title = None
    if table.title:
        title = plain_markup(table.title)
        if title is None or not _unwrapped(title):
            return None
    count = len(table.columns)
    headers: list[str] = []
    for column in table.columns:
        header = plain_markup(column.header)
        if header is None or not narrow(header):
            return None
        headers.append(header)
    rows: list[tuple[list[str], bool]] = []
    for row in table.rows:
        cells: list[str] = []
        for cell in (*row.cells, *("",) * (count - len(row.cells))):
            text = plain_markup(cell) if isinstance(cell, str) else None
            if text is None or not narrow(text):
                return None
            cells.append(text)
        rows.append((cells, row.whole))
    if width < 1:
        return ""

    extra = count - 1  # one space between columns, no outer border
    paddings = [(0 if i == 0 else 1, 0 if i == count - 1 else 1) for i in range(count)]
    by_column = [[headers[i], *(cells[i] for cells, _ in rows)] for i in range(count)]
    widths = _column_widths(
        by_column, [a + b for a, b in paddings], [c.min_width for c in table.columns], max(0, width - extra)
    )
    total = sum(widths) + extra

    out: list[str] = []
    if title is not None and total >= 1:
        out.append(title + "\n")
    for index, (cells, whole) in enumerate([(headers, False), *rows]):
        rendered = [
            _cell(text, w, left, right, column, whole and not column.fold)
            for text, w, (left, right), column in zip(cells, widths, paddings, table.columns)
        ]
        height = max(len(lines) for lines in rendered)
        for lines, w in zip(rendered, widths):
            blank = [" " * w] * (max(height, 1) - len(lines))
            lines[:] = blank + lines if index == 0 else lines + blank  # the heading sits on the rule
        out.extend(" ".join(line) + "\n" for line in zip(*rendered))
        if index == 0:
            out.append("─" * total + "\n")
    return "".join(out)


# ------------------------------------------------------------------------------ the console


class PlainConsole:
    """What the text reports print to off a terminal: ``print(*objects)`` of markup strings and
    :class:`Table` records, written to ``file`` as a rich Console with no colour, soft wrap and
    ``width`` columns writes them. Whatever this module cannot lay out exactly goes to the
    console ``fallback()`` returns (a rich one with the same settings), for that print only."""

    def __init__(self, file: IO[str], width: int, fallback: Callable[[], Any]) -> None:
        self.file = file
        self.width = width
        self._fallback = fallback
        self._rich: Any = None
        self.quiet = False

    def print(self, *objects: Any, sep: str = " ", end: str = "\n", markup: bool | None = None, **options: Any) -> None:
        """Print ``objects`` as rich's ``Console.print`` does (strings joined by ``sep``, then ``end``)."""
        text = None if options else self._render(objects, sep, end, markup is not False)
        if text is None:
            if self._rich is None:
                self._rich = self._fallback()
            self._rich.print(*objects, sep=sep, end=end, markup=markup, **options)
            return
        if self.quiet:
            return
        try:
            try:
                self.file.write(text)
            except UnicodeEncodeError as error:
                error.reason = f"{error.reason}\n*** You may need to add PYTHONIOENCODING=utf-8 to your environment ***"
                raise
            self.file.flush()
        except BrokenPipeError:
            self._broken_pipe()

    def _render(self, objects: Iterable[Any], sep: str, end: str, markup: bool) -> str | None:
        """The text of one print, or None when rich must print it."""
        if not objects:
            return "\n" if end == "\n" else end
        out: list[str] = []
        texts: list[str] = []
        for obj in objects:
            if isinstance(obj, str):
                text = plain_markup(obj) if markup else obj
                if text is None or not _unwrapped(text):
                    return None
                texts.append(text)
            elif isinstance(obj, Table) and markup:
                if texts:
                    out.append(sep.join(texts) + end)
                    texts.clear()
                laid = layout(obj, self.width)
                if laid is None:
                    return None
                out.append(laid)
            else:
                return None
        if texts:
            out.append(sep.join(texts) + end)
        return "".join(out)

    def _broken_pipe(self) -> None:
        """As rich does on a closed pipe (``dgvib check … | head``): quiet, stdout to /dev/null, exit 1."""
        import os
        import sys

        self.quiet = True
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        raise SystemExit(1)
