"""Text that came from a file or a file name, made inert for the output it goes to.

The gate runs on files from pull requests: a name may hold a newline that forges a CI
log line (``::error …``), an ESC sequence that clears the terminal, a bidi override that
reorders what a reviewer reads, or bytes that are not UTF-8 (a file name). One rule
for every renderer: :func:`shown` for any text a person reads (terminal, CI log,
stderr, markdown, HTML, CSV, plots), :func:`unicode` for formats that escape their own
control characters (JSON) but must stay valid UTF-8.

The model keeps the real text (a name with a newline is that name in JSON); each
renderer applies the rule where a string from a file enters its output, then its own
format's escaping on top (:func:`spreadsheet` for CSV cells, rich markup, Markdown,
HTML, workflow commands, mathtext).

One line of printable text can still forge a CI log command: the GitHub Actions runner
reads ``::cmd::`` at the start of a line after any blanks (a name that starts a line of
the report, or that a table wraps onto a line of its own), and the legacy ``##[cmd]``
anywhere in a line. Whatever may be printed to a log goes through :func:`unforged`
(text), :func:`dumps` (JSON) or :func:`markup_lines` (XML, HTML) last.
"""

from __future__ import annotations

import json
import re
import unicodedata
from typing import Any

__all__ = ["dumps", "markup_lines", "shown", "spreadsheet", "toml_basic", "unforged", "unicode", "unicode_data"]

_NAMED = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}

#: Unicode categories escaped above U+009F: format characters (bidi overrides and
#: isolates, zero-width characters, the BOM, tags), unpaired surrogates, line and
#: paragraph separators, private use and unassigned code points (noncharacters
#: such as U+FFFE included), which no reader can be trusted to show.
_ESCAPED_CATEGORIES = frozenset(("Cf", "Cs", "Zl", "Zp", "Co", "Cn"))


def _escape(ch: str) -> str:
    if ch in _NAMED:
        return _NAMED[ch]
    code = ord(ch)
    return f"\\x{code:02x}" if code <= 0xFF else f"\\u{code:04x}" if code <= 0xFFFF else f"\\U{code:08x}"


def _dangerous(ch: str) -> bool:
    """C0, DEL, C1, format characters (bidi overrides, zero-width), line/paragraph separators, lone surrogates."""
    code = ord(ch)
    if code < 0x20 or 0x7F <= code <= 0x9F:
        return True
    if code < 0xA0:
        return False
    return unicodedata.category(ch) in _ESCAPED_CATEGORIES


def shown(text: str) -> str:
    """``text`` with every control, format and unpaired-surrogate character written as an escape
    (``\\n``, ``\\x1b``, ``\\u202e``, ``\\udcff`` for a non-UTF-8 byte of a file name).

    The result is one line of printable characters that encodes as UTF-8; printable
    text (ASCII or not) is returned unchanged, and ``shown(shown(t)) == shown(t)``.
    A backslash is kept as it is: the escapes are for reading, not for decoding.
    """
    if text.isascii() and text.isprintable():
        return text  # the common case, at C speed
    return "".join(_escape(ch) if _dangerous(ch) else ch for ch in text)


def toml_basic(text: str) -> str:
    """``text`` as a TOML basic string, quotes included, with every control and format character (bidi
    overrides too, which a TOML writer keeps raw) as a ``\\uXXXX`` escape: the same value for a parser,
    nothing hidden for a reader of the file."""
    body = []
    for ch in text:
        if ch in '"\\':
            body.append("\\" + ch)
        elif _dangerous(ch):
            code = ord(ch)
            body.append(f"\\u{code:04X}" if code <= 0xFFFF else f"\\U{code:08X}")
        else:
            body.append(ch)
    return '"' + "".join(body) + '"'


def unicode(text: str) -> str:
    """``text`` with unpaired surrogates (non-UTF-8 bytes of a file name) written as ``\\udcff``, so
    that it encodes as UTF-8; everything else is left to the format's own escaping."""
    if text.isascii():
        return text
    return "".join(_escape(ch) if unicodedata.category(ch) == "Cs" else ch for ch in text)


def unicode_data(value: Any) -> Any:
    """JSON-like data (dicts, lists, tuples, strings, numbers, None) with :func:`unicode` applied to
    every string, keys included: what ``json.dumps`` then writes is valid UTF-8 (and, with
    ``ensure_ascii``, holds no ``\\udcff`` escape of a lone surrogate that strict parsers refuse)."""
    if isinstance(value, str):
        return unicode(value)
    if isinstance(value, dict):
        return {unicode(k) if isinstance(k, str) else k: unicode_data(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [unicode_data(v) for v in value]
    return value


#: First characters that make a spreadsheet read a cell as a formula (OWASP "CSV
#: injection"), with their full-width forms, which some spreadsheets accept too.
_FORMULA_START = frozenset("=+-@\t\r\uff1d\uff0b\uff0d\uff20")


def spreadsheet(text: str) -> str:
    """A CSV cell of text from a file: :func:`shown`, and a leading ``'`` when it would start a formula
    (``=``, ``+``, ``-``, ``@``, tab, CR), as OWASP recommends. Only for text cells: numbers are
    written as they are (``-1.5`` is a number, not a formula)."""
    cell = shown(text)
    return "'" + cell if cell[:1] in _FORMULA_START else cell


def _ignorable(ch: str) -> bool:
    """Characters a culture-aware string match may skip: marks, format and control characters."""
    return unicodedata.category(ch) in ("Mn", "Me", "Cf", "Cc")


#: A terminal's style sequence (SGR and other CSI): what a coloured report starts a line with.
_CSI = re.compile(r"\x1b\[[0-9;?]*[ -/]*[@-~]")


def _line_command_at(line: str) -> int:
    """Where a line starts a ``::`` workflow command (after blanks and style sequences), or -1."""
    i = 0
    while i < len(line):
        style = _CSI.match(line, i)
        if style:
            i = style.end()
        elif line[i].isspace() or _ignorable(line[i]):
            i += 1
        else:
            break
    if not line.startswith(":", i):
        return -1
    j = i + 1
    while j < len(line) and _ignorable(line[j]):
        j += 1
    return i if line.startswith(":", j) else -1


def _guarded(text: str, colon: str, bracket: str) -> str:
    """``text`` with a line-starting ``::`` and every ``##[`` (marks between them skipped) cut:
    the first colon written ``colon``, the bracket ``bracket``."""
    if ":" not in text and "#" not in text:
        return text
    lines = []
    for line in text.split("\n"):
        at = _line_command_at(line) if ":" in line else -1
        if at >= 0:
            line = line[:at] + colon + line[at + 1 :]
        if "#" in line and "[" in line:
            out, last = [], ""
            for ch in line:
                out.append(bracket if ch == "[" and last == "##" else ch)
                if not _ignorable(ch):
                    last = (last + ch)[-2:]
            line = "".join(out)
        lines.append(line)
    return "\n".join(lines)


def unforged(text: str) -> str:
    """Text output (reports, messages, CSV) that may be printed to a CI log, with no line the GitHub
    Actions runner reads as a workflow command: a line whose first characters after blanks are
    ``::`` gets a backslash before them (``\\::error``), and every ``##[`` (the legacy form, read
    anywhere in a line) is written ``##\\[``. Text without either is returned unchanged."""
    return _guarded(text, "\\:", "\\[")


def markup_lines(text: str) -> str:
    """:func:`unforged` for XML and HTML documents: the colon written ``&#58;`` and the bracket
    ``&#91;``, character references that a parser reads back as the same text."""
    return _guarded(text, "&#58;", "&#91;")


def dumps(value: Any, **options: Any) -> str:
    """``json.dumps`` of data from files: valid UTF-8 (:func:`unicode_data`), and a ``##[`` inside a
    string written ``##\\u005b`` (the same text for a JSON parser, no command for a CI runner). No
    line of JSON starts with ``::``: a string holds no raw newline."""
    return _guarded(json.dumps(unicode_data(value), **options), ":", "\\u005b")
