"""A linear scan of TOML text before ``tomllib`` parses it: bounded work for untrusted files.

``tomllib`` costs time and memory quadratic in the number of parts of one
dotted key: a 40 KB line ``a.a.a…a = 1`` of 20,000 parts takes 1.5 GB and 5 s,
a 400 KB one exhausts any machine. Nesting is bounded only by the interpreter's
recursion limit. :func:`screen` refuses such text first, in time linear in its
length and with the line of the offence:

- a dotted key (also a table header ``[a.b.c]``) of more than
  :data:`MAX_DOTTED_PARTS` parts; a machine file needs at most 4;
- arrays and inline tables nested more than :data:`MAX_NESTING` deep; a
  machine file needs 2 (``x_options``);
- more than :data:`MAX_KEYS` keys and table headers in one file (a machine
  file at every ``MAX_ITEMS`` limit has fewer).

Strings (basic, literal, multi-line) and comments are removed before the scan,
so a ``.``, ``[`` or ``=`` inside them does not count. The scan is conservative
where TOML is not valid anyway (an unterminated string is scanned as code):
it never refuses a valid file within the limits, and ``tomllib`` reports every
other syntax error.
"""

from __future__ import annotations

import re

from dgvib.errors import InputError

__all__ = ["MAX_DOTTED_PARTS", "MAX_KEYS", "MAX_NESTING", "screen"]

#: Parts of one dotted key or table header, ``a.b.c`` has 3.
MAX_DOTTED_PARTS = 8
#: Arrays and inline tables inside each other, ``[[1]]`` is 2 deep.
MAX_NESTING = 16
#: Keys (``key = value``) and table headers (``[t]``, ``[[t]]``) in one file.
MAX_KEYS = 100_000

# Strings and comments, in the order TOML reads them: whichever starts first wins, so
# a '#' in a string is text and a quote in a comment is comment. Multi-line strings
# may end in up to two quotes of their own (""""a"""" is 'a"'). Possessive
# quantifiers: no backtracking, linear time.
_STRINGS_AND_COMMENTS = re.compile(
    r'"""(?:[^"\\]++|\\[\s\S]|"{1,2}+(?!"))*+"{3,5}'
    r"|'''(?:[^']++|'{1,2}+(?!'))*+'{3,5}"
    r'|"(?:[^"\\\n]++|\\.)*+"'
    r"|'[^'\n]*+'"
    r"|#[^\n]*+"
)
# A chain of more than MAX_DOTTED_PARTS atoms (bare keys or the 'S' left for a quoted
# one) joined by dots. Values have at most one dot (1.5, 07:32:00.999): at 3 parts or
# more a chain is a key or not TOML at all.
_ATOM = r"(?:[A-Za-z0-9_-]++)"
_LONG_CHAIN = re.compile(rf"(?<![A-Za-z0-9_-]){_ATOM}(?:[ \t]*+\.[ \t]*+{_ATOM}){{{MAX_DOTTED_PARTS},}}+")
_KEY_OR_HEADER = re.compile(r"=|^[ \t]*+\[", re.MULTILINE)
_NOT_BRACKET = re.compile(r"[^\[\]{}\n]++")


def screen(text: str, file: str, code: str = "E002") -> None:
    """Refuse TOML text whose parse would cost more than its size: InputError ``code`` naming the line.

    ``code``: E002 for machine files, catalogues and surveys; a settings file may give E005.

    Raises
    ------
    InputError
        For a key of more than :data:`MAX_DOTTED_PARTS` parts, nesting deeper than
        :data:`MAX_NESTING` or more than :data:`MAX_KEYS` keys.
    """
    bare = _code(text)
    try:
        _check_dotted(bare, file)
        _check_nesting(bare, file)
        _check_keys(bare, file)
    except InputError as exc:
        exc.code = code
        raise


def _code(text: str) -> str:
    """The text without strings and comments: each string becomes ``S`` and keeps its newlines."""

    def blank(match: re.Match[str]) -> str:
        found = match.group()
        return "" if found.startswith("#") else "S" + "\n" * found.count("\n")

    return _STRINGS_AND_COMMENTS.sub(blank, text)


def _line(code: str, pos: int) -> int:
    return code.count("\n", 0, pos) + 1


def _check_dotted(code: str, file: str) -> None:
    match = _LONG_CHAIN.search(code)
    if match is None:
        return
    parts = match.group().count(".") + 1
    before = code[code.rfind("\n", 0, match.start()) + 1 : match.start()].strip(" \t")
    what = "table header" if before in ("[", "[[") else "key"
    raise InputError(
        f"{what} has {parts} dotted parts; at most {MAX_DOTTED_PARTS} are allowed",
        file=file,
        line=_line(code, match.start()),
        code="E002",
    )


def _check_nesting(code: str, file: str) -> None:
    """Arrays and inline tables at most MAX_NESTING deep; a closer too many is tomllib's to report."""
    depth, line = 0, 1
    for char in _NOT_BRACKET.sub("", code):
        if char == "\n":
            line += 1
        elif char in "[{":
            depth += 1
            if depth > MAX_NESTING:
                raise InputError(
                    f"arrays and inline tables nested more than {MAX_NESTING} deep; at most {MAX_NESTING} levels are allowed",
                    file=file,
                    line=line,
                    code="E002",
                )
        elif depth:
            depth -= 1


def _check_keys(code: str, file: str) -> None:
    for count, match in enumerate(_KEY_OR_HEADER.finditer(code), start=1):
        if count > MAX_KEYS:
            raise InputError(
                f"more than {MAX_KEYS:,} keys and table headers in one file; at most {MAX_KEYS:,} are allowed",
                file=file,
                line=_line(code, match.start()),
                code="E002",
            )
