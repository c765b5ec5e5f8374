"""Find the line of a key in TOML text, for error messages.

tomllib gives values, not positions, so this scans the text for table headers
and ``key =`` lines. It is a locator, not a parser: it only has to be right for
files tomllib has already accepted, and it answers ``None`` when unsure.
"""

from __future__ import annotations

import re

Path = tuple[str | int, ...]

_HEADER = re.compile(r"^\s*(\[\[?)\s*([^\]]+?)\s*\]\]?")
_KEY = re.compile(r"^\s*((?:[A-Za-z0-9_-]+|\"[^\"]*\"|'[^']*')(?:\s*\.\s*(?:[A-Za-z0-9_-]+|\"[^\"]*\"|'[^']*'))*)\s*=")


def _split_key(text: str) -> tuple[str, ...]:
    parts = re.findall(r"\"([^\"]*)\"|'([^']*)'|([A-Za-z0-9_-]+)", text)
    return tuple(next(p for p in part if p) if any(part) else "" for part in parts)


def key_lines(text: str) -> dict[Path, int]:
    """Map each table, key and array element path to its first line (1-based)."""
    lines: dict[Path, int] = {}
    counters: dict[tuple[str, ...], int] = {}
    table: Path = ()
    array: Path | None = None  # inside a multi-line array value
    depth = 0
    item = 0
    for number, raw in enumerate(text.splitlines(), start=1):
        line = _strip_comment(raw)
        if array is not None:
            item = _record_items(lines, array, line, number, item)
            depth += line.count("[") - line.count("]")
            if depth <= 0:
                array = None
            continue
        header = _HEADER.match(line)
        if header and not _KEY.match(line):
            names = _split_key(header.group(2))
            if header.group(1) == "[[":
                index = counters.get(names, -1) + 1
                counters[names] = index
                # Deeper arrays of tables restart under a new parent element.
                for other in [k for k in counters if len(k) > len(names) and k[: len(names)] == names]:
                    del counters[other]
                table = (*_resolve(names, counters), index)
                lines.setdefault(table[:-1], number)  # the array of tables as a whole
            else:
                table = _resolve(names, counters)
            lines.setdefault(table, number)
            continue
        key = _KEY.match(line)
        if key:
            path = (*table, *_split_key(key.group(1)))
            lines.setdefault(path, number)
            value = line[key.end() :]
            if value.lstrip().startswith("["):
                depth = value.count("[") - value.count("]")
                item = _record_items(lines, path, value.lstrip()[1:], number, 0)
                if depth > 0:
                    array = path
    return lines


def _resolve(names: tuple[str, ...], counters: dict[tuple[str, ...], int]) -> Path:
    """Insert the current index after every array-of-tables prefix: frame.masses -> frame, masses."""
    out: list[str | int] = []
    for i, name in enumerate(names):
        out.append(name)
        prefix = names[: i + 1]
        if prefix in counters and i < len(names) - 1:
            out.append(counters[prefix])
    return tuple(out)


def _record_items(lines: dict[Path, int], path: Path, text: str, number: int, item: int) -> int:
    """Record the line of each array element that starts in ``text``."""
    for piece in text.split(","):
        token = piece.strip().strip("[]").strip()
        if token:
            lines.setdefault((*path, item), number)
            item += 1
    return item


def _strip_comment(line: str) -> str:
    if "#" not in line:
        return line
    quote = ""
    for i, ch in enumerate(line):
        if quote:
            if ch == quote:
                quote = ""
        elif ch in "\"'":
            quote = ch
        elif ch == "#":
            return line[:i]
    return line


def line_of(lines: dict[Path, int], path: Path) -> int | None:
    """Line of ``path``, or of its closest ancestor that is in the file."""
    for n in range(len(path), 0, -1):
        if path[:n] in lines:
            return lines[path[:n]]
    return None


_TABLE = re.compile(r"^[ \t]*(\[\[?)[ \t]*([A-Za-z0-9_.-]+)[ \t]*\]\]?", re.M)


def table_lines(text: str) -> dict[Path, int]:
    """Lines of the table headers only (``[frame]``, ``[[mounts]]`` ...): a cheap subset of :func:`key_lines`.

    For the locations of check results, which point at tables, not keys.
    """
    out: dict[Path, int] = {}
    counters: dict[str, int] = {}
    line, last = 1, 0
    for match in _TABLE.finditer(text):
        line += text.count("\n", last, match.start())
        last = match.start()
        name = match.group(2)
        if match.group(1) == "[[":
            index = counters.get(name, -1) + 1
            counters[name] = index
            path: Path = (*name.split("."), index)
            out.setdefault(path[:-1], line)
        else:
            path = tuple(name.split("."))
        out.setdefault(path, line)
    return out
