"""Mount catalogues from makers' CSV tables: bytes -> validated :class:`Catalogue` and its TOML text.

``dgvib catalogue import maker.csv`` (:mod:`dgvib.cli.catalogue`) prints or writes what
:func:`loads_catalogue_csv` returns; nothing here prints. A table looks like::

    # ILLUSTRATIVE: lines starting with '#' are comments (copied into the TOML header)
    Type;Kz [kN/mm];tan δ;Rated load [kN];Max. deflection [mm];Price [EUR]
    ILC-42-NR-S;2,6;0,10;42;22;420

- The file is UTF-8 (a BOM is allowed). The delimiter is ``;`` if the header line has one
  outside quotes, else a tab if it has one, else ``,``; an Excel ``sep=;`` first line
  names it. Cells may be quoted (``"..."``, ``""`` for a quote, line breaks inside).
  Blank lines, rows of empty cells and trailing empty columns are ignored.
- The first row that is not blank or a comment is the header. A header cell is a name
  and an optional unit: ``Stiffness [kN/mm]``, ``stiffness (N/mm)``, ``Rated load kN``,
  ``Max deflection/mm``. Names are matched to catalogue keys ignoring case, spaces and
  punctuation, with common synonyms (:data:`TARGETS`). An unknown column is ignored and
  reported (an error with ``strict``).
- Units go through :func:`dgvib.io.units.convert` (pint for what the fast path does not
  know), are checked against the key's dimension and converted to SI (N/m, N, m). A
  quantity column without a unit in the header needs one in every cell (``2,6 kN/mm``);
  the dimensionless columns (loss factor, damping ratio, dynamic ratio) take none, ``-``
  or ``%``. A price column's unit is a currency, kept as written.
- Numbers: one decimal mark, a point or a comma (a comma in a ``,``-delimited file only
  inside quotes, as CSV must). The delimiter sets the expected mark: a point for ``,``, a
  comma for ``;`` and tab. Digit grouping is read only where it cannot be misread: both
  marks in one number (``1.234,5``, ``1,234.5``), one mark repeated (``1.234.567``), or
  spaces and apostrophes (``1 234,5``), groups of three. A number whose only mark is
  followed by exactly three digits (``1.250``, ``12,500``) may be a thousands separator:
  it is read as a decimal mark only when that is the expected mark and no cell of the
  file uses the other mark as a decimal mark (or either as a grouping); otherwise it is
  refused as ambiguous. NaN, infinities and spreadsheet error values are refused.
- A damping-ratio column (ζ) becomes ``loss_factor`` η = 2ζ, the hysteretic loss factor
  with the same resonant amplification.
- The catalogue order is the row order. Every problem is an :class:`InputError` naming
  the file, the line and the column (``column 3 'Kz [kN/mm]' (stiffness)``).

Limits (README "Hostile input and limits"): :data:`MAX_BYTES`, :data:`MAX_ROWS`,
:data:`MAX_COLUMNS`, :data:`MAX_CELL`, :data:`MAX_UNITS`.
"""

from __future__ import annotations

import difflib
import hashlib
import math
import os
import re
import unicodedata
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from decimal import Decimal, InvalidOperation

from dgvib import __version__
from dgvib.errors import InputError
from dgvib.inert import shown, toml_basic, unforged
from dgvib.io.catalogue import DEFAULT_DYNAMIC_RATIO, Catalogue, CatalogueMount, loads_catalogue
from dgvib.io.loader import decode, read_bytes
from dgvib.io.units import KINDS, convert

__all__ = [
    "MAX_BYTES",
    "MAX_CELL",
    "MAX_COLUMNS",
    "MAX_ROWS",
    "MAX_UNITS",
    "TARGETS",
    "Column",
    "Imported",
    "Target",
    "conversion_table",
    "load_catalogue_csv",
    "loads_catalogue_csv",
]

#: Largest table read (bytes): a maker's catalogue of a few hundred types is some 50 KB.
MAX_BYTES = 4 * 2**20
#: Most data rows: the catalogue written for them (a dozen keys a type at most) stays well inside the TOML
#: limits every dgvib file is read with (100,000 keys, ``dgvib.io.screen``).
MAX_ROWS = 5_000
#: Most columns (after trailing empty ones are dropped); a catalogue has a dozen keys.
MAX_COLUMNS = 64
#: Longest cell, in characters (a type name may have 200, a description more than a line).
MAX_CELL = 1_000
#: Most different unit spellings in cells (``2,6 kN/mm``): each may cost a pint look-up.
MAX_UNITS = 16
#: Problems reported at once (the first leads, the others follow it).
MAX_PROBLEMS = 20


@dataclass(frozen=True)
class Target:
    """A catalogue key a CSV column may give, and the header names that mean it."""

    key: str  #: catalogue key
    kind: str  #: "text", "cost" or a :data:`dgvib.io.units.KINDS` name
    what: str  #: in words, for messages
    spellings: tuple[str, ...]
    required: bool = False
    scale: Decimal = Decimal(1)  #: the damping ratio's 2 (η = 2ζ)
    example: str = ""  #: a header a message may suggest

    @property
    def label(self) -> str:
        """The column's meaning in the report: the key, or what it is converted from."""
        return f"{self.key} (from damping ratio)" if self.scale != 1 else self.key


_S = "stiffness"
_ALL_TARGETS: tuple[Target, ...] = (
    Target(
        "name",
        "text",
        "the type name",
        ("name", "type", "model", "designation", "type designation", "mount type", "type name", "mount")
        + ("article", "product", "part number", "part no"),
        required=True,
        example="Type",
    ),
    Target(
        _S,
        _S,
        "the vertical dynamic stiffness of one mount",
        ("stiffness", "kz", "k z", "kz dyn", "kdyn", "cz", "vertical stiffness", "dynamic stiffness", "axial stiffness")
        + ("vertical dynamic stiffness", "dynamic vertical stiffness", "dynamic stiffness kz", "compression stiffness")
        + ("stiffness vertical", "stiffness dynamic", "dyn stiffness", "stiffness kz"),
        required=True,
        example="Stiffness [kN/mm]",
    ),
    Target(
        "static_stiffness",
        _S,
        "the vertical static stiffness of one mount",
        ("static stiffness", "kstat", "kz stat", "static vertical stiffness", "vertical static stiffness")
        + ("stiffness static", "stat stiffness", "static stiffness kz"),
        example="Static stiffness [kN/mm]",
    ),
    Target(
        "stiffness_lateral",
        _S,
        "the lateral dynamic stiffness of one mount (its own y axis)",
        ("stiffness lateral", "lateral", "lateral stiffness", "ky", "k y", "ky dyn", "transverse stiffness")
        + ("transversal stiffness", "lateral dynamic stiffness", "dynamic lateral stiffness", "stiffness y"),
        example="Ky [kN/mm]",
    ),
    Target(
        "stiffness_longitudinal",
        _S,
        "the longitudinal dynamic stiffness of one mount (its own x axis)",
        ("stiffness longitudinal", "longitudinal", "longitudinal stiffness", "kx", "k x", "kx dyn")
        + ("longitudinal dynamic stiffness", "dynamic longitudinal stiffness", "stiffness x"),
        example="Kx [kN/mm]",
    ),
    Target(
        "dynamic_ratio",
        "dimensionless",
        "the dynamic / static stiffness ratio",
        ("dynamic ratio", "dynamic to static ratio", "dynamic static ratio", "dynamic to static stiffness ratio")
        + ("dynamic stiffness ratio", "kdyn/kstat", "kdyn kstat", "dynamic factor"),
        example="Kdyn/Kstat",
    ),
    Target(
        "loss_factor",
        "dimensionless",
        "the loss factor η",
        ("loss factor", "tan delta", "tan δ", "tand", "damping", "eta", "η", "loss tangent", "damping loss factor")
        + ("material loss factor", "hysteretic damping", "loss factor η", "loss factor eta"),
        example="Loss factor",
    ),
    Target(
        "loss_factor",
        "dimensionless",
        "the damping ratio ζ (converted to the loss factor η = 2ζ)",
        ("damping ratio", "zeta", "ζ", "critical damping ratio", "fraction of critical damping", "relative damping")
        + ("viscous damping ratio", "c/cc", "damping ratio ζ", "damping ratio zeta"),
        scale=Decimal(2),
        example="Damping ratio",
    ),
    Target(
        "rated_load",
        "force",
        "the rated static load of one mount",
        ("rated load", "rated static load", "max static load", "maximum static load", "nominal load", "load rating")
        + ("rated load per mount", "static load capacity", "max rated load", "static load max"),
        required=True,
        example="Rated load [kN]",
    ),
    Target(
        "max_deflection",
        "length",
        "the largest static deflection",
        ("max deflection", "maximum deflection", "max static deflection", "maximum static deflection")
        + (
            "deflection max",
            "allowed deflection",
            "allowable deflection",
            "permissible deflection",
            "deflection limit",
        ),
        required=True,
        example="Max deflection [mm]",
    ),
    Target(
        "max_load",
        "force",
        "the largest peak load of one mount (peak load cases)",
        ("max load", "maximum load", "peak load", "max peak load", "maximum peak load", "max dynamic load")
        + ("peak compression load", "max compression load"),
        example="Max load [kN]",
    ),
    Target(
        "tolerance",
        "dimensionless",
        "the manufacturing tolerance of the dynamic stiffness, ± (0.15 for ±15 %)",
        ("tolerance", "stiffness tolerance", "tol", "tolerance of stiffness", "stiffness tol"),
        example="Tolerance",
    ),
    Target(
        "cost",
        "cost",
        "the price of one mount",
        ("cost", "price", "unit price", "price per mount", "list price", "price each", "cost per mount"),
        example="Price [EUR]",
    ),
    Target(
        "description",
        "text",
        "free text",
        ("description", "remarks", "remark", "notes", "note", "comment", "comments"),
    ),
)
#: The columns this dgvib reads: those of the keys its catalogue format has.
TARGETS = tuple(t for t in _ALL_TARGETS if t.key in CatalogueMount.model_fields)
#: Catalogue keys no CSV column gives: a list (the stiffness factors) has no cell of its own.
NO_COLUMN = ("stiffness_factors",)
#: The catalogue keys in the order each ``[[mount]]`` table is written.
#: (tests/test_catalogue_import.py: every catalogue key has its column, so a new key is importable.)
KEY_ORDER = tuple(k for k in CatalogueMount.model_fields if any(t.key == k for t in TARGETS))


def _norm(text: str) -> str:
    """A header name as it is matched: NFKC, case-folded, letters, digits, '/' and '%' only (a unit's '/' and
    '%' are kept, so that "Damping ratio %" is a name and a unit, and "Kdyn/Kstat" one name)."""
    return "".join(ch for ch in unicodedata.normalize("NFKC", text).casefold() if ch.isalnum() or ch in "/%")


def _spellings() -> dict[str, Target]:
    out: dict[str, Target] = {}
    for target in TARGETS:
        for spelling in (target.key, *target.spellings) if target.scale == 1 else target.spellings:
            if out.setdefault(_norm(spelling), target) is not target:
                raise ValueError(f"header name {spelling!r} means two keys")
    return out


SPELLINGS = _spellings()


@dataclass(frozen=True)
class Column:
    """How one CSV column was read: the report's row and the TOML header's."""

    index: int  #: 1-based
    header: str  #: the header cell as written
    target: Target | None  #: None: ignored
    unit: str | None = None  #: as the header writes it (None: none; cells may carry one)
    factor: Decimal | None = None  #: to SI, damping-ratio scale included (None: per cell)
    notes: tuple[str, ...] = ()

    @property
    def si(self) -> str:
        """The SI unit its values are written in ("" for text)."""
        if self.target is None or self.target.kind in ("text", "cost"):
            return ""
        return KINDS[self.target.kind].label

    def name(self) -> str:
        """``column 3 'Kz [kN/mm]' (stiffness)`` for messages (inert when printed)."""
        head = self.header if len(self.header) <= 40 else self.header[:40] + "…"
        key = f" ({self.target.key})" if self.target is not None else ""
        return f"column {self.index} {head!r}{key}"

    def with_notes(self, *notes: str) -> Column:
        return replace(self, notes=self.notes + tuple(n for n in notes if n and n not in self.notes))


@dataclass(frozen=True)
class Imported:
    """A CSV table read as a catalogue: the validated catalogue, its TOML text and how it was read."""

    catalogue: Catalogue
    toml: str  #: the catalogue file to write: comment header, ``[catalogue]``, one ``[[mount]]`` per row
    file: str
    sha256: str
    delimiter: str
    columns: tuple[Column, ...]
    lines: tuple[int, ...]  #: CSV line of each type, in catalogue order
    notes: tuple[str, ...]  #: what the designer should know (defaults applied, columns missing)


@dataclass(frozen=True)
class _Record:
    line: int
    cells: tuple[str, ...]


@dataclass(frozen=True)
class _Number:
    """A number cell read: canonical decimal text, its decimal mark and grouping, its unit factor."""

    text: str  #: e.g. "-1234.5e3", as Decimal reads it
    mark: str | None  #: decimal mark used
    group: str | None  #: digit grouping used
    ambiguous: bool  #: the mark may be a thousands separator
    factor: Decimal  #: to SI
    unit: str  #: the unit read (header's or cell's), for the TOML comment
    cell: str  #: as written


@dataclass
class _Problems:
    """Problems found so far (the first :data:`MAX_PROBLEMS`)."""

    file: str
    found: list[InputError] = field(default_factory=list)
    count: int = 0

    def add(self, message: str, line: int | None, column: Column | None = None) -> None:
        self.count += 1
        if len(self.found) < MAX_PROBLEMS:
            key = column.name() if column is not None else None
            self.found.append(InputError(message, file=self.file, line=line, key=key, code="E003"))

    def raise_any(self) -> None:
        if not self.found:
            return
        first, *rest = self.found
        if self.count > len(self.found):
            more = self.count - len(self.found)
            rest.append(InputError(f"and {more} more problems", file=self.file, code="E003"))
        raise InputError(
            first.message, file=first.file, line=first.line, key=first.key, code="E003", others=tuple(rest)
        )


# ---------------------------------------------------------------- reading the file


def load_catalogue_csv(
    path: str | os.PathLike[str],
    *,
    name: str | None = None,
    description: str | None = None,
    source: str | None = None,
    strict: bool = False,
) -> Imported:
    """Read a maker's CSV table (at most :data:`MAX_BYTES`) as a catalogue; see :func:`loads_catalogue_csv`."""
    file = os.fspath(path)
    return loads_catalogue_csv(
        read_table(file), file=file, name=name, description=description, source=source, strict=strict
    )


def read_table(file: str) -> bytes:
    """The bytes of a CSV table, refusing directories and files above :data:`MAX_BYTES` before reading them."""
    return read_bytes(file, MAX_BYTES, "CSV table")


def loads_catalogue_csv(
    data: bytes | str,
    file: str = "<string>",
    *,
    name: str | None = None,
    description: str | None = None,
    source: str | None = None,
    strict: bool = False,
) -> Imported:
    """A maker's CSV table (module docs) as a validated catalogue and the TOML text it is written as.

    ``name``, ``description`` and ``source`` fill ``[catalogue]`` (defaults name the file); with
    ``strict`` an unknown column is an error rather than a note.

    Raises
    ------
    InputError
        Naming the file, the line and the column (header and catalogue key) of each problem:
        E001 for a file that cannot be read as text (too large, empty, not UTF-8), else E003.
    """
    raw = data.encode() if isinstance(data, str) else data
    if len(raw) > MAX_BYTES:  # text given directly (stdin, the Python API)
        message = f"file is {len(raw) / 2**20:.1f} MiB; CSV tables are limited to {MAX_BYTES // 2**20} MiB"
        raise InputError(message, file=file, code="E001")
    sha = hashlib.sha256(raw).hexdigest()
    delimiter, records, comments = _records(_text(raw, file), file)
    if not records:
        raise InputError("no header row: name the columns, e.g. 'Type;Stiffness [kN/mm];...'", file=file, code="E003")
    columns = _columns(records[0], file, strict)
    rows = records[1:]
    if not rows:
        raise InputError("no data rows below the header", file=file, line=records[0].line, code="E003")
    table = _Table(file, delimiter, columns, rows)
    values, columns = table.read()
    info = _Info(file, sha, delimiter, name, description, source, tuple(c for _, c in comments))
    text = _toml(info, columns, rows, values)
    catalogue = _validated(text, file, columns, rows)
    notes = _notes(columns, values)
    return Imported(catalogue, text, file, sha, delimiter, tuple(columns), tuple(r.line for r in rows), notes)


def _text(raw: bytes, file: str) -> str:
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise InputError(
            "UTF-16 text (Excel's 'Unicode text'); save the table as 'CSV UTF-8'", file=file, line=1, code="E001"
        )
    return decode(raw, file, "CSV table", "a header row naming the columns, then one row per mount type")


_NEWLINE = re.compile(r"\r\n|\r|\n")
_SEP_LINE = re.compile(r'"?sep=(.?)"?', re.IGNORECASE)
_QUOTED = re.compile(r'"(?:[^"]|"")*"')


def _records(text: str, file: str) -> tuple[str, list[_Record], list[tuple[int, str]]]:
    """The delimiter, the non-empty records (header first) and the comment lines of a table."""
    lines = _NEWLINE.split(text)
    delimiter: str | None = None
    records: list[_Record] = []
    comments: list[tuple[int, str]] = []
    i = 0
    while i < len(lines):
        start, stripped = i + 1, lines[i].strip()
        if not stripped or stripped.startswith("#"):
            if stripped:
                comments.append((start, stripped[1:].strip()))
            i += 1
            continue
        if delimiter is None:
            sep = _SEP_LINE.fullmatch(lines[i].strip(" "))  # "sep=\t": the tab is the delimiter
            delimiter = _explicit(sep.group(1), start, file) if sep else _sniff(lines[i])
            if sep:
                i += 1
                continue
        cells, i = _record(lines, i, delimiter, file)
        while cells and not cells[-1]:
            cells.pop()
        if not cells:
            continue
        _check_record(cells, start, file, len(records))
        records.append(_Record(start, tuple(cells)))
    return delimiter or ",", records, comments


def _explicit(sep: str, line: int, file: str) -> str:
    if sep not in (";", ",", "\t"):
        raise InputError(f"sep={sep!r}: the delimiter must be ';', ',' or a tab", file=file, line=line, code="E003")
    return sep


def _sniff(header: str) -> str:
    """';' if the header has one outside quotes, else a tab if it has one, else ','."""
    bare = _QUOTED.sub("", header)
    return ";" if ";" in bare else "\t" if "\t" in bare else ","


def _check_record(cells: list[str], line: int, file: str, before: int) -> None:
    if before > MAX_ROWS:
        message = f"more than {MAX_ROWS:,} data rows; a catalogue import takes at most that many types"
        raise InputError(message, file=file, line=line, code="E003")
    if len(cells) > MAX_COLUMNS:
        raise InputError(f"{len(cells)} columns; at most {MAX_COLUMNS} are read", file=file, line=line, code="E003")
    for i, cell in enumerate(cells, start=1):
        if len(cell) > MAX_CELL:
            raise InputError(
                f"cell in column {i} has {len(cell):,} characters; at most {MAX_CELL:,} are read",
                file=file,
                line=line,
                code="E003",
            )


def _record(lines: list[str], i: int, delimiter: str, file: str) -> tuple[list[str], int]:
    """The stripped cells of the record that starts on line ``i`` (0-based), and the index after it."""
    line = lines[i]
    if '"' not in line:
        head = line.rstrip(delimiter + " \t")
        if head.count(delimiter) >= MAX_COLUMNS:
            raise InputError(f"more than {MAX_COLUMNS} columns", file=file, line=i + 1, code="E003")
        return [c.strip() for c in head.split(delimiter)], i + 1
    cells = _quoted_line(line, delimiter)
    if cells is not None:
        return cells, i + 1
    return _quoted_record(lines, i, delimiter, file)


def _field_pattern(delimiter: str) -> re.Pattern[str]:
    d, blank = (
        re.escape(delimiter),
        "[ ]*" if delimiter == "\t" else "[ \t]*",
    )  # blanks around quotes, never the delimiter
    return re.compile(rf'{blank}"((?:[^"]|"")*)"{blank}(?={d}|$)|([^{d}"]*)(?={d}|$)')


_FIELDS = {d: _field_pattern(d) for d in (";", ",", "\t")}


def _quoted_line(line: str, delimiter: str) -> list[str] | None:
    """The cells of a one-line record with quotes (at regex speed), or None for anything else."""
    pattern, cells, pos = _FIELDS[delimiter], [], 0
    while True:
        match = pattern.match(line, pos)
        if match is None:
            return None  # a quoted cell that goes on on the next line, or a stray quote
        quoted = match.group(1)
        cells.append(quoted.replace('""', '"').strip() if quoted is not None else match.group(2).strip())
        pos = match.end()
        if pos >= len(line):
            return cells
        if len(cells) > MAX_COLUMNS:
            return cells + ([] if not line[pos:].strip(delimiter + " \t") else ["…"] * MAX_COLUMNS)
        pos += 1


def _quoted_record(lines: list[str], i: int, delimiter: str, file: str) -> tuple[list[str], int]:
    """Cells of a record with quoted cells that span lines, or with a quote inside an unquoted cell."""
    cells: list[str] = []
    buf: list[str] = []
    j, k, state, line = i, 0, "start", lines[i]  # state: start | plain | quoted | closed
    while True:
        if k == len(line):
            if state != "quoted":
                cells.append("".join(buf).strip())
                return cells, j + 1
            j += 1
            if j == len(lines):
                raise InputError(
                    f"the quoted cell in column {len(cells) + 1} is never closed (a '\"' is missing)",
                    file=file,
                    line=i + 1,
                    code="E003",
                )
            buf.append("\n")
            line, k = lines[j], 0
            continue
        c, k = line[k], k + 1
        if state == "quoted":
            if c != '"':
                buf.append(c)
            elif line.startswith('"', k):
                buf.append('"')
                k += 1
            else:
                state = "closed"
        elif c == delimiter:
            cells.append("".join(buf).strip())
            buf, state = [], "start"
        elif state == "closed":
            if not c.isspace():
                raise InputError(
                    f"text after the closing quote of the cell in column {len(cells) + 1}",
                    file=file,
                    line=j + 1,
                    code="E003",
                )
        elif c == '"' and state == "start":
            buf, state = [], "quoted"
        else:
            buf.append(c)
            state = "plain" if not c.isspace() else state
        if len(buf) > MAX_CELL:
            raise InputError(
                f"cell in column {len(cells) + 1} has more than {MAX_CELL:,} characters",
                file=file,
                line=i + 1,
                code="E003",
            )


# ---------------------------------------------------------------- the header


_BRACKET = re.compile(r"(.*?)\s*[\[(]\s*([^\[\]()]*?)\s*[\])]")
_DIMENSIONLESS = ("", "-", "–", "—", "1")


def split_header(text: str) -> tuple[Target | None, str | None]:
    """The target and the unit (None: none) of a header cell: ``'Rated load kN'`` -> (rated_load, ``'kN'``)."""
    cell = text.strip()
    bracket = _BRACKET.fullmatch(cell)
    if bracket:
        return _target(bracket.group(1)), bracket.group(2)
    target = _target(cell)
    if target is not None:
        return target, None
    for at in sorted((m.start() for m in re.finditer(r"[/, ]", cell)), reverse=True):
        target, unit = _target(cell[:at]), cell[at + 1 :].strip()
        if target is not None and unit:
            return target, unit
    return None, None


def split_label(text: str) -> str:
    """The name part of a header cell (its unit, if any, cut off)."""
    bracket = _BRACKET.fullmatch(text.strip())
    return bracket.group(1) if bracket else text


def _target(label: str) -> Target | None:
    """The target a header name means: a spelling, or two spellings of one target ("Stiffness Kz")."""
    hit = SPELLINGS.get(_norm(label))
    if hit is not None or not label.strip():
        return hit
    for m in re.finditer(r"\s+", label.strip()):
        left, right = SPELLINGS.get(_norm(label.strip()[: m.start()])), SPELLINGS.get(_norm(label.strip()[m.end() :]))
        if left is not None and left is right:
            return left
    return None


def _columns(header: _Record, file: str, strict: bool) -> list[Column]:
    """How each header cell is read; InputError for a header that cannot be (duplicates, units, missing keys)."""
    number = next((c for c in header.cells if _looks_numeric(c)), None)
    if number is not None:
        raise InputError(
            f"the first row that is not a comment must be the header naming the columns (it has the number "
            f"{number[:20]!r}), e.g. 'Type;Stiffness [kN/mm];Rated load [kN];Max deflection [mm]'",
            file=file,
            line=header.line,
            code="E003",
        )
    columns: list[Column] = []
    for index, cell in enumerate(header.cells, start=1):
        column = _column(index, cell, header.line, file)
        if column.target is None and strict:
            what = f"unknown column{_suggest(cell)}" if cell else "a column without a header"
            raise InputError(
                f"{what} (--strict: every column must be a catalogue key; {_keys_hint()})",
                file=file,
                line=header.line,
                key=column.name(),
                code="E003",
            )
        first = next((c for c in columns if c.target is not None and c.target.key == _key(column)), None)
        if first is not None:
            raise InputError(
                f"gives {_key(column)} as {first.name()} does: keep one of the two columns",
                file=file,
                line=header.line,
                key=column.name(),
                code="E003",
            )
        columns.append(column)
    _require(columns, header, file)
    return columns


def _key(column: Column) -> str | None:
    return column.target.key if column.target is not None else None


def _column(index: int, cell: str, line: int, file: str) -> Column:
    if not cell:
        return Column(index, cell, None, notes=("no header: ignored",))
    target, unit = split_header(cell)
    if target is None:
        return Column(index, cell, None, notes=(f"unknown column: ignored{_suggest(cell)}",))
    column = Column(index, cell, target, unit)
    if target.scale == 1 and _norm(split_label(cell)) in ("damping", "damping%"):
        column = column.with_notes("read as a loss factor η; a damping ratio ζ is a column 'Damping ratio'")
    if target.kind == "text":
        return column.with_notes(f"unit {unit!r} ignored (text)" if unit else "")
    if target.kind == "cost":
        note = f"currency {unit!r}, not converted" if unit else "any currency, not converted"
        return replace(column, factor=Decimal(1)).with_notes(note)
    if unit is None:
        factor = target.scale if target.kind == "dimensionless" else None
        return replace(column, factor=factor).with_notes("unit in every cell" if factor is None else "")
    try:
        factor = _unit_factor(unit, target)
    except ValueError as exc:
        raise InputError(str(exc), file=file, line=line, key=column.name(), code="E003") from None
    return replace(column, factor=factor * target.scale)


def _unit_factor(unit: str, target: Target) -> Decimal:
    """Size of ``unit`` in the SI unit of ``target`` (15 significant digits); ValueError naming the dimension."""
    kind = KINDS[target.kind]
    if target.kind == "dimensionless" and unit.strip() in _DIMENSIONLESS:
        return Decimal(1)
    try:
        size = convert(f"1 {unit}", kind)
    except ValueError as exc:
        raise ValueError(_unit_problem(unit, target, exc)) from None
    if not math.isfinite(size) or size <= 0:
        raise ValueError(f"unit {unit!r} has size {size:g} {kind.label}; expected a positive unit")
    return Decimal(f"{size:.15g}")


_WORDS = {
    "force": "a force",
    "stiffness": "a stiffness (force per length)",
    "length": "a length",
    "mass": "a mass",
    "dimensionless": "dimensionless",
}
_EXAMPLES = {"stiffness": "kN/mm or N/m", "force": "kN or N", "length": "mm or m", "dimensionless": "none, '-' or '%'"}


def _unit_problem(unit: str, target: Target, exc: ValueError) -> str:
    """Why ``unit`` does not suit ``target``: what it is, what was expected."""
    is_ = next((w for k, w in _WORDS.items() if k != target.kind and _converts(unit, k)), None)
    expected = f"{target.key} needs {_WORDS[target.kind]}, e.g. {_EXAMPLES[target.kind]}"
    if is_ is None:
        hint = " (kilo is a small k: kN)" if "KN" in unit else ""
        return f"cannot read the unit {unit!r}{hint}: {exc}; {expected}"
    extra = ""
    if target.kind == "force" and is_ == "a mass":
        extra = " (if the table means kilogram-force, write [kgf]: 1 kgf = 9.80665 N)"
    return f"the unit {unit!r} is {is_}; {expected}{extra}"


def _converts(unit: str, kind: str) -> bool:
    try:
        convert(f"1 {unit}", KINDS[kind])
    except ValueError:
        return False
    return True


def _suggest(cell: str) -> str:
    known = sorted(SPELLINGS)
    near = difflib.get_close_matches(_norm(split_label(cell)), known, n=1, cutoff=0.75)
    return f" (did you mean {SPELLINGS[near[0]].key}?)" if near else ""


def _keys_hint() -> str:
    return "keys: " + ", ".join(KEY_ORDER) + ", or damping ratio"


def _require(columns: list[Column], header: _Record, file: str) -> None:
    given = {c.target.key for c in columns if c.target is not None}
    for target in TARGETS:
        if target.required and target.key not in given:
            ignored = [c for c in columns if c.target is None and c.header]
            also = f"; ignored columns: {', '.join(repr(c.header[:30]) for c in ignored[:6])}" if ignored else ""
            raise InputError(
                f"no column gives {target.key} ({target.what}): name one e.g. {target.example!r} "
                f"(header names: {', '.join(repr(s) for s in target.spellings[:4])}, …){also}. Lines above "
                "the header (a title) must be comments starting with '#'",
                file=file,
                line=header.line,
                key=target.key,
                code="E003",
            )


def _looks_numeric(cell: str) -> bool:
    return bool(re.fullmatch(r"[-+]?[\d.,' ]*\d[\d.,]*(?:[eE][-+]?\d+)?", cell.strip()))


# ---------------------------------------------------------------- numbers


_NUMBER = re.compile(r"([-+]?)((?:[0-9][0-9.,'’\u00a0\u202f ]*)?[0-9][0-9.,]*|[.,][0-9]+)([eE][-+]?[0-9]{1,3})?")
_GROUPS = frozenset(".,'’\u00a0\u202f ")
_NOT_NUMBERS = frozenset(("nan", "+nan", "-nan", "inf", "+inf", "-inf", "infinity", "+infinity", "-infinity"))


def read_number(cell: str) -> tuple[str, str | None, str | None, bool, str]:
    """The number of a cell: (decimal text, decimal mark, grouping, ambiguous, the unit after it).

    Raises
    ------
    ValueError
        For text that is not one number (module docs), NaN, an infinity or a spreadsheet error.
    """
    if cell.casefold() in _NOT_NUMBERS:
        raise ValueError(f"{cell!r} is not a finite number")
    if re.fullmatch(r"#[A-Z0-9/]+[!?]?|#N/A", cell):
        raise ValueError(f"{cell!r} is a spreadsheet error, not a number")
    match = _NUMBER.match(cell)
    if match is None:
        formula = " (a formula? export the values)" if cell[:1] in "=+-@" else ""
        raise ValueError(f"cannot read {_short(cell)} as a number{formula}")
    sign, body, exponent = match.group(1), match.group(2), match.group(3) or ""
    rest = cell[match.end() :].strip()
    if rest and (rest[0].isdigit() or rest[0] in ".,"):
        raise ValueError(f"cannot read {_short(cell)} as a number")
    digits, mark, group, ambiguous = _digits(body, bool(exponent), cell)
    return f"{sign}{digits}{exponent}", mark, group, ambiguous, rest


def _digits(body: str, exponent: bool, cell: str) -> tuple[str, str | None, str | None, bool]:
    seps = [c for c in body if not c.isdigit()]
    if not seps:
        return body, None, None, False
    last = seps[-1]
    if len(seps) == 1 and last in ".,":
        left, right = body.split(last)
        ambiguous = len(right) == 3 and 1 <= len(left) <= 3 and not left.startswith("0") and not exponent
        return f"{left or '0'}.{right or '0'}", last, None, ambiguous
    if last in ".," and len(set(seps)) == 2 and seps.count(last) == 1:
        mark: str | None = last
        group = next(c for c in seps if c != last)
    elif len(set(seps)) == 1:
        mark, group = None, last
    else:
        raise ValueError(f"cannot read {_short(cell)} as a number (more than one decimal mark?)")
    whole, _, fraction = body.rpartition(mark) if mark else (body, "", "")
    groups = whole.split(group)
    if not (1 <= len(groups[0]) <= 3 and all(len(g) == 3 for g in groups[1:])):
        raise ValueError(f"cannot read {_short(cell)} as a number: digit groups must be of three, e.g. 1.234,5")
    return "".join(groups) + (f".{fraction or '0'}" if mark else ""), mark, group, False


def _short(cell: str) -> str:
    return repr(cell if len(cell) <= 40 else cell[:40] + "…")


# ---------------------------------------------------------------- the rows


Value = str | float


@dataclass
class _Table:
    """The data rows read column by column, once the header is known."""

    file: str
    delimiter: str
    columns: list[Column]
    rows: list[_Record]
    problems: _Problems = field(init=False)
    units: dict[tuple[str, str, Decimal], Decimal] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.problems = _Problems(self.file)

    def read(self) -> tuple[list[dict[str, tuple[Value, str]]], list[Column]]:
        """Each row's values by key (SI value, the cell as written), and the columns with their notes."""
        cells = [self._row(r) for r in self.rows]
        self.problems.raise_any()
        values = self._resolve(cells)
        self._names(values)
        self.problems.raise_any()
        return values, [self._noted(c, cells) for c in self.columns]

    def _row(self, record: _Record) -> dict[int, str | _Number]:
        """Text cells as text, number cells as :class:`_Number` (their decimal mark judged later)."""
        width = len(self.columns)
        if len(record.cells) > width:
            hint = (
                " (a decimal comma in a ','-delimited file? quote the number: \"2,6\")" if self.delimiter == "," else ""
            )
            self.problems.add(
                f"a value in column {len(record.cells)}, right of the last column the header names ({width}){hint}",
                record.line,
            )
            return {}
        out: dict[int, str | _Number] = {}
        for column in self.columns:
            cell = record.cells[column.index - 1] if column.index <= len(record.cells) else ""
            if column.target is None:
                continue
            if not cell:
                if column.target.required:
                    self.problems.add(f"empty cell: every type needs {column.target.what}", record.line, column)
                continue
            try:
                out[column.index] = cell if column.target.kind == "text" else self._number(cell, column)
            except ValueError as exc:
                self.problems.add(str(exc), record.line, column)
        self._one_static_form(record, out)
        return out

    def _number(self, cell: str, column: Column) -> _Number:
        assert column.target is not None
        text, mark, group, ambiguous, unit = read_number(cell)
        factor = column.factor
        if unit and column.target.kind == "cost":
            raise ValueError(f"{_short(cell)}: write the price alone (the header may name the currency)")
        if unit and factor is not None and column.unit is not None:
            raise ValueError(
                f"cannot read {_short(cell)} as a number in {column.unit} (the header's unit): write the number alone"
            )
        if factor is None or (unit and column.target.kind == "dimensionless"):
            factor = self._cell_unit(unit, column.target, cell)
        return _Number(text, mark, group, ambiguous, factor, unit or (column.unit or ""), cell)

    def _cell_unit(self, unit: str, target: Target, cell: str) -> Decimal:
        if not unit:
            raise ValueError(
                f"{_short(cell)} has no unit, and the header gives none: write it in the header, e.g. {target.example!r}"
            )
        key = (unit, target.kind, target.scale)
        if key not in self.units:
            if len(self.units) >= MAX_UNITS:
                raise ValueError(f"more than {MAX_UNITS} different units in cells; give the unit in the header")
            self.units[key] = _unit_factor(unit, target) * target.scale
        return self.units[key]

    def _one_static_form(self, record: _Record, out: dict[int, str | _Number]) -> None:
        given = [c for c in self.columns if c.index in out and _key(c) in ("static_stiffness", "dynamic_ratio")]
        if len(given) == 2:
            self.problems.add(
                f"gives both the static stiffness and the dynamic ratio ({given[0].name()}); a type gives one "
                "(dynamic_ratio = stiffness / static_stiffness): leave the other cell empty",
                record.line,
                given[1],
            )

    def _resolve(self, cells: list[dict[int, str | _Number]]) -> list[dict[str, tuple[Value, str]]]:
        """SI values by key; the ambiguous marks judged against the file's evidence (module docs)."""
        numbers = [n for row in cells for n in row.values() if isinstance(n, _Number)]
        expected = "." if self.delimiter == "," else ","
        marks = {n.mark for n in numbers if n.mark is not None and not n.ambiguous}
        groups = {n.group for n in numbers if n.group is not None}
        evidence = next((n for n in numbers if n.mark is not None and n.mark != expected and not n.ambiguous), None)
        out: list[dict[str, tuple[Value, str]]] = []
        for record, row in zip(self.rows, cells):
            values: dict[str, tuple[Value, str]] = {}
            for column in self.columns:
                cell = row.get(column.index)
                if cell is None or column.target is None:
                    continue
                if isinstance(cell, str):
                    values[column.target.key] = (cell, "")
                    continue
                if cell.ambiguous and (cell.mark != expected or cell.mark in groups or (marks - {expected})):
                    self.problems.add(_ambiguous(cell, expected, evidence, self.delimiter), record.line, column)
                    continue
                try:
                    values[column.target.key] = (_si(cell), _as_written(cell, column))
                except ValueError as exc:
                    self.problems.add(str(exc), record.line, column)
            out.append(values)
        return out

    def _names(self, values: list[dict[str, tuple[Value, str]]]) -> None:
        column = next(c for c in self.columns if _key(c) == "name")
        first: dict[Value, int] = {}
        for record, row in zip(self.rows, values):
            name = row.get("name", ("", ""))[0]
            if name in first:
                self.problems.add(
                    f"duplicate type name {name!r}: line {first[name]} has the same name", record.line, column
                )
            first.setdefault(name, record.line)

    def _noted(self, column: Column, cells: list[dict[int, str | _Number]]) -> Column:
        """The column with what its cells showed: decimal marks, grouping, units in cells, empty cells."""
        numbers = [row[column.index] for row in cells if isinstance(row.get(column.index), _Number)]
        read = [n for n in numbers if isinstance(n, _Number)]
        marks = {n.mark for n in read if n.mark is not None}
        units = list(dict.fromkeys(n.unit for n in read if n.unit and column.unit is None))
        empty = sum(column.index not in row for row in cells)
        target = column.target
        return column.with_notes(
            "η = 2ζ" if target is not None and target.scale != 1 else "",
            "decimal commas" if "," in marks else "",
            "decimal points" if "." in marks else "",
            *(f"digit grouping {g!r}" for g in sorted({n.group for n in read if n.group is not None})),
            f"units in cells: {', '.join(units[:4])}{', …' if len(units) > 4 else ''}" if units else "",
            f"{empty} empty (not given)" if target is not None and empty else "",
        )


def _ambiguous(cell: _Number, expected: str, evidence: _Number | None, delimiter: str) -> str:
    whole, fraction = cell.cell.split(cell.mark or ".", 1)
    why = (
        f"the file also writes {evidence.cell!r} with a decimal {_mark(evidence.mark)}"
        if evidence is not None
        else f"a {delimiter!r}-delimited file writes decimal {_mark(expected)}s"
    )
    return (
        f"{cell.cell!r} is ambiguous: the {_mark(cell.mark)} may be a decimal mark or a thousands separator ({why}); "
        f"write {whole}{fraction} or {whole}{expected}{fraction.rstrip('0') or '0'}"
    )


def _mark(mark: str | None) -> str:
    return "comma" if mark == "," else "point"


def _si(number: _Number) -> float:
    try:
        value = float(Decimal(number.text) * number.factor)
    except InvalidOperation:  # not expected: the text is of the number grammar
        raise ValueError(f"cannot read {_short(number.cell)} as a number") from None
    if not math.isfinite(value):
        raise ValueError(f"{_short(number.cell)} is out of range (not a finite number in SI)")
    return value


def _as_written(number: _Number, column: Column) -> str:
    """The cell as the TOML comment shows it: ``2,6 kN/mm``, ``damping ratio 0,05``, ``420 EUR``."""
    text = number.cell if column.unit is None else f"{number.cell} {column.unit}"
    scaled = column.target is not None and column.target.scale != 1
    return f"damping ratio {text}" if scaled else text


# ---------------------------------------------------------------- the catalogue file


@dataclass(frozen=True)
class _Info:
    file: str
    sha256: str
    delimiter: str
    name: str | None
    description: str | None
    source: str | None
    comments: tuple[str, ...]


_DELIMITERS = {";": "';'", ",": "','", "\t": "tab"}


def conversion_table(columns: Iterable[Column]) -> list[str]:
    """The conversion of each column, one line each after a heading: CSV column -> key, unit -> SI, factor, notes.

    Every line is inert (:func:`dgvib.inert.shown`); the TOML header and ``dgvib catalogue import``'s
    report print the same lines."""
    columns = list(columns)
    width = min(32, max([len(shown(c.header)) for c in columns] + [6])) + 3
    key_width = max([len(c.target.label) for c in columns if c.target is not None] + [9])
    unit_width = max([len(shown(_unit_shown(c))) for c in columns] + [4])
    rows = [f"{'column':<{width}} {'key':<{key_width}}  {'unit':<{unit_width}} -> SI    factor   notes"]
    for c in columns:
        head = f"{c.index:>2} {shown(c.header) if len(c.header) <= 32 else shown(c.header[:31]) + '…'}"
        key = c.target.label if c.target is not None else "(ignored)"
        si = f"-> {c.si or '–':<5} {_factor(c):<8}" if c.target is not None and c.target.kind != "text" else " " * 17
        rows.append(
            f"{head:<{width}} {key:<{key_width}}  {shown(_unit_shown(c)):<{unit_width}} {si} {'; '.join(c.notes)}"
        )
    return [shown(r.rstrip()) for r in rows]


def _unit_shown(column: Column) -> str:
    if column.target is None or column.target.kind == "text":
        return ""
    if column.unit is not None:
        return column.unit
    return "–" if column.factor is not None and column.target.kind == "dimensionless" else "in cells"


def _factor(column: Column) -> str:
    return "per cell" if column.factor is None else f"{float(column.factor):g}"


def _toml(info: _Info, columns: list[Column], rows: list[_Record], values: list[dict[str, tuple[Value, str]]]) -> str:
    """The catalogue file: a comment header (source, SHA-256, conversions), ``[catalogue]``, the mounts."""
    base = os.path.basename(info.file) or info.file
    out = [
        "# dgvib mount catalogue, format 1",
        "#",
        f"# Imported by `dgvib catalogue import` (dgvib {__version__}) from a CSV table:",
        f"#   file     {_comment(info.file)}",
        f"#   SHA-256  {info.sha256}",
        f"#   read     delimiter {_DELIMITERS[info.delimiter]}; {len(rows)} types from lines "
        f"{rows[0].line}-{rows[-1].line}, in row order; values in SI (N/m, N, m)",
        "# Each column's conversion (check the figures against the maker's data sheets):",
        *(f"#   {_comment(line)}" for line in conversion_table(columns)),
    ]
    if info.comments:
        out += ["#", "# Comments in the CSV table:", *(f"#   | {_comment(c)}".rstrip() for c in info.comments[:200])]
    out += [
        "",
        "format = 1",
        "",
        "[catalogue]",
        f"name = {_string(info.name if info.name is not None else f'Imported from {base}')}",
        f"description = {_string(info.description if info.description is not None else _DESCRIPTION)}",
        f"source = {_string(info.source if info.source is not None else f'{info.file} (SHA-256 {info.sha256})')}",
    ]
    for record, row in zip(rows, values):
        out += ["", f"# CSV line {record.line}", "[[mount]]"]
        for key in KEY_ORDER:
            if key in row:
                out.append(_entry(key, *row[key]))
    return "\n".join(out) + "\n"


_DESCRIPTION = "Imported from a maker's CSV table by dgvib catalogue import; check it against the maker's data sheets"


def _entry(key: str, value: Value, written: str) -> str:
    if isinstance(value, str):
        return f"{key} = {_string(value)}"
    line = f"{key} = {value!r}"
    return f"{line:<40} # {_comment(written)}" if written else line


def _string(text: str) -> str:
    """A TOML basic string (control and bidi characters escaped) that no CI runner reads as a command; a file
    name's undecodable bytes (surrogate escapes, which TOML cannot hold) written as \\xNN."""
    text = text.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")
    return toml_basic(text).replace("##[", "##\\u005B")


def _comment(text: str) -> str:
    """Text in a TOML comment: one line, inert, no ``##[`` (a line of it starts with ``#``, never ``::``)."""
    return unforged(shown(text))


def _validated(text: str, file: str, columns: list[Column], rows: list[_Record]) -> Catalogue:
    """The catalogue the TOML text describes; its problems located in the CSV table (line, column)."""
    try:
        return loads_catalogue(text, file=file)
    except InputError as exc:
        located = [_located(p, file, columns, rows) for p in exc.problems]
        first, *rest = located
        raise InputError(
            first.message, file=file, line=first.line, key=first.key, code=first.code, others=tuple(rest)
        ) from None


def _located(problem: InputError, file: str, columns: list[Column], rows: list[_Record]) -> InputError:
    at = re.fullmatch(r"mount\[(\d+)\]\.(\w+)", problem.key or "")
    if at is None or int(at.group(1)) >= len(rows):
        option = {"catalogue.name": "--name", "catalogue.description": "--description", "catalogue.source": "--source"}
        key = option.get(problem.key or "", problem.key)
        return InputError(problem.message, file=file, key=key, code=problem.code)
    column = next((c for c in columns if _key(c) == at.group(2)), None)
    line = rows[int(at.group(1))].line
    return InputError(
        problem.message, file=file, line=line, key=column.name() if column else at.group(2), code=problem.code
    )


def _notes(columns: list[Column], values: list[dict[str, tuple[Value, str]]]) -> tuple[str, ...]:
    """What a designer should know of the catalogue as read: defaults that apply, figures it lacks."""
    keys = {_key(c) for c in columns}
    n = len(values)
    out: list[str] = []
    if "loss_factor" not in keys:
        out.append("no loss factor column: every type gets loss_factor 0 (no damping; `dgvib sweep` needs some)")
    elif missing := sum("loss_factor" not in v for v in values):
        out.append(f"{missing} of {n} types have no loss factor: 0 (no damping)")
    if default := sum("static_stiffness" not in v and "dynamic_ratio" not in v for v in values):
        out.append(
            f"{default} of {n} types give neither a static stiffness nor a dynamic ratio: the catalogue default "
            f"dynamic_ratio {DEFAULT_DYNAMIC_RATIO} applies"
        )
    if not {"stiffness_lateral", "stiffness_longitudinal"} <= keys:
        out.append(
            "no lateral and longitudinal stiffness columns: for machines analysed in the vertical plane only "
            "(a machine analysed in space needs stiffness_lateral and stiffness_longitudinal)"
        )
    high = [v["loss_factor"] for v in values if _above_one(v.get("loss_factor"))]
    if high:
        out.append(
            f"{_count(len(high), 'type')} of {n} with a loss factor above 1 (e.g. {high[0][1]!r}): "
            "percentages? then give the unit in the header, e.g. 'tan δ [%]'"
        )
    formulas = [str(v["name"][0]) for v in values if str(v["name"][0])[:1] in "=+-@"]
    if formulas:
        out.append(
            f"{_count(len(formulas), 'type name')} starting like a spreadsheet formula (e.g. {formulas[0][:30]!r}): "
            "kept as text, never evaluated"
        )
    return tuple(out)


def _above_one(value: tuple[Value, str] | None) -> bool:
    return value is not None and isinstance(value[0], float) and value[0] > 1


def _count(n: int, thing: str) -> str:
    return f"{n} {thing}{'' if n == 1 else 's'}"
