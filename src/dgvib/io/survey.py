"""Measurement files (vibration surveys): CSV or TOML -> validated :class:`Survey`, or one InputError.

A survey is the 1× vibration measured at points along the frame: one quantity
(displacement, velocity or acceleration) in one unit and one amplitude convention
(0-pk, r.m.s. or pk-pk), optionally with a phase per point and the frequency.
Positions are given per point (``x``, m, the machine file's coordinates) or as a
point count for equally spaced points from one frame end to the other.

CSV (``.csv``, ``.tsv``, ``.txt`` or any name not ending in ``.toml``)::

    # quantity = velocity
    # unit = mm/s
    # convention = rms
    # frequency = 12 Hz
    # length = 10 m
    # count = 27
    point;value
    1;14,5
    4;15,6

- Settings are comment lines ``# name = value`` (anywhere in the file). Names:
  ``description``, ``quantity``, ``unit``, ``convention``, ``frequency``,
  ``length``, ``count``. Any other ``# name = value`` line is an error (a typo
  must not be ignored); other comment lines are free text.
- The first other line is the header naming the columns: ``point`` (1-based
  number), ``x`` (m), ``value`` (required) and ``phase`` (deg), each optionally
  with a unit in brackets: ``x [mm]``, ``value [mm/s]``, ``phase [rad]``.
- The separator is ``;`` if the header has one, else a tab if it has one, else
  ``,`` (a file of one column has no separator). Decimal commas are accepted
  everywhere (``14,5``); in a comma-separated file they must be quoted (``"14,5"``).
- An empty ``value`` cell, or a point left out, is a point that was not
  measured. With ``count`` and no ``x`` column, point k (1-based) of N sits at
  ``x0 + (k − 1)·L/(N − 1)``: the first point at the frame's first end ``x0``
  (0 without a machine), the last at the other.

TOML: the same names as top-level keys, the columns as arrays of equal length::

    quantity = "velocity"
    unit = "mm/s"
    convention = "rms"
    frequency = "12 Hz"
    count = 27
    point = [1, 4, 5]
    value = [14.5, "15,6", 16]    # numbers, or strings with a decimal comma; "" = not measured

Units: displacement µm (default), mm, m; velocity mm/s (default), m/s;
acceleration m/s² (default; also ``m/s^2``), mm/s². Conventions: ``0-pk``
(also ``peak``), ``rms`` (also ``r.m.s.``), ``pk-pk``; r.m.s. and pk-pk are
converted to 0-pk as for a sinusoid (×√2, ×½).
"""

from __future__ import annotations

import csv
import difflib
import hashlib
import math
import os
import re
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Annotated, Any, Literal

from pydantic import BeforeValidator, Field, PrivateAttr, StrictStr, model_validator
from pydantic_core import PydanticCustomError

from dgvib.errors import InputError
from dgvib.io.loader import decode, format_key, parse, read_bytes, validate_as
from dgvib.io.locate import Path, key_lines, line_of
from dgvib.io.machine import MAX_ITEMS, Count, KeyedError, _q, _Table
from dgvib.io.units import KINDS, convert

if TYPE_CHECKING:
    import numpy as np

QuantityName = Literal["displacement", "velocity", "acceleration"]
Convention = Literal["0-pk", "rms", "pk-pk"]


@dataclass(frozen=True)
class MeasuredQuantity:
    """A measured quantity: its units and how it relates to displacement.

    Attributes
    ----------
    default_unit : str
        Unit of a file that names none.
    units : dict of str to float
        Accepted unit spellings -> size in SI (m, m/s, m/s²).
    labels : dict of str to str
        Accepted spelling -> canonical label for reports.
    power : int
        Displacement = value / ω^power for a sinusoid at ω.
    """

    default_unit: str
    units: dict[str, float]
    labels: dict[str, str]
    power: int


QUANTITIES: dict[str, MeasuredQuantity] = {
    "displacement": MeasuredQuantity("µm", {"µm": 1e-6, "um": 1e-6, "mm": 1e-3, "m": 1.0}, {"um": "µm"}, 0),
    "velocity": MeasuredQuantity("mm/s", {"mm/s": 1e-3, "m/s": 1.0}, {}, 1),
    "acceleration": MeasuredQuantity(
        "m/s²",
        {"m/s²": 1.0, "m/s^2": 1.0, "m/s2": 1.0, "mm/s²": 1e-3, "mm/s^2": 1e-3, "mm/s2": 1e-3},
        {"m/s^2": "m/s²", "m/s2": "m/s²", "mm/s^2": "mm/s²", "mm/s2": "mm/s²"},
        2,
    ),
}

#: Factor from each convention to the 0-peak amplitude of a sinusoid.
TO_ZERO_PEAK: dict[str, float] = {"0-pk": 1.0, "rms": math.sqrt(2.0), "pk-pk": 0.5}
_CONVENTION_ALIASES = {
    "0-pk": "0-pk",
    "0-peak": "0-pk",
    "peak": "0-pk",
    "pk": "0-pk",
    "0pk": "0-pk",
    "rms": "rms",
    "r.m.s.": "rms",
    "r.m.s": "rms",
    "pk-pk": "pk-pk",
    "peak-peak": "pk-pk",
    "peak-to-peak": "pk-pk",
    "p-p": "pk-pk",
}

#: Setting names of a CSV header / top-level keys of a TOML survey, then the columns.
SETTINGS = ("description", "quantity", "unit", "convention", "frequency", "length", "count")
COLUMNS = ("point", "x", "value", "phase")

# A number with a decimal point or a decimal comma (not both), optional exponent.
_DECIMAL = re.compile(r"[-+]?(?:\d+(?:[.,]\d*)?|[.,]\d+)(?:[eE][-+]?\d+)?")
_LEADING_DECIMAL = re.compile(r"\s*([-+]?(?:\d+,\d*|,\d+))(?=\s|[A-Za-zµ°]|$)")


def parse_number(text: str) -> float:
    """A finite number from text with a decimal point or a decimal comma: ``"14,5"`` -> 14.5.

    Raises
    ------
    ValueError
        For anything else (``"1,234.5"``, ``"abc"``, ``"nan"``).
    """
    t = text.strip()
    if not _DECIMAL.fullmatch(t):
        raise ValueError(f"cannot read {text.strip()!r} as a number")
    return float(t.replace(",", "."))


def decimal_comma(value: Any) -> Any:
    """Before-validator: ``"10,8 m"`` -> ``"10.8 m"`` and ``"10,8"`` -> 10.8; other values unchanged."""
    if not isinstance(value, str):
        return value
    if _DECIMAL.fullmatch(value.strip()):
        return parse_number(value)
    return _LEADING_DECIMAL.sub(lambda m: m.group(1).replace(",", "."), value, count=1)


def _optional_number(value: Any) -> float | None:
    """Before-validator of a measured value: a number, a string number (decimal comma), or "" for none."""
    if value is None or (isinstance(value, str) and not value.strip()):
        return None
    if isinstance(value, bool):
        raise PydanticCustomError("dgvib", "{message}", {"message": "expected a number, got a boolean"})
    if isinstance(value, (int, float)):
        try:
            out = float(value)
        except OverflowError:
            raise PydanticCustomError(
                "dgvib", "{message}", {"message": f"number too large: {str(value)[:20]}…"}
            ) from None
    elif isinstance(value, str):
        try:
            out = parse_number(value)
        except ValueError as exc:
            raise PydanticCustomError("dgvib", "{message}", {"message": str(exc)}) from None
    else:
        raise PydanticCustomError("dgvib", "{message}", {"message": f"expected a number, got {type(value).__name__}"})
    if not math.isfinite(out):
        raise PydanticCustomError("dgvib", "{message}", {"message": f"must be finite, got {value!r}"})
    return out


def _strip(value: Any) -> Any:
    return value.strip() if isinstance(value, str) else value


def _lower(value: Any) -> Any:
    return value.strip().lower() if isinstance(value, str) else value


def _convention(value: Any) -> Any:
    if isinstance(value, str):
        return _CONVENTION_ALIASES.get(value.strip().lower(), value)
    return value


def _point_number(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise PydanticCustomError(
            "dgvib", "{message}", {"message": f"expected a point number (integer), got {value!r}"}
        )
    return value


if TYPE_CHECKING:
    Length = float
    Frequency = float
    FrameLength = float
else:
    Length = Annotated[
        _q("length", "Position along the frame, machine file coordinates"), BeforeValidator(decimal_comma)
    ]
    Frequency = Annotated[
        _q("frequency", "Frequency of the measured vibration", gt=0, le=1e6), BeforeValidator(decimal_comma)
    ]
    FrameLength = Annotated[_q("length", "Frame length", gt=0), BeforeValidator(decimal_comma)]
Value = Annotated[float | None, BeforeValidator(_optional_number, json_schema_input_type=float | str)]
PointNumber = Annotated[int, BeforeValidator(_point_number, json_schema_input_type=int), Field(ge=1, le=MAX_ITEMS)]


@dataclass(frozen=True)
class SurveySource:
    """Where a survey came from: the file as named, its SHA-256, its format and key -> line."""

    file: str
    sha256: str
    kind: Literal["csv", "toml"]
    lines: dict[Path, int] = field(default_factory=dict, compare=False, repr=False)

    def line(self, path: Path) -> int | None:
        return line_of(self.lines, path)

    def key(self, path: Path) -> str:
        """``value[3]`` in a TOML file; the column name (the line says which row) in a CSV file."""
        if self.kind == "csv":
            return str(path[0])
        return format_key(path)


@dataclass(frozen=True)
class Points:
    """The measured points, sorted by position.

    Attributes
    ----------
    label : tuple of int
        Point numbers (the file's ``point``, else 1, 2, ... in file order).
    x : ndarray
        Positions, machine file coordinates. [m]
    value : ndarray
        Amplitudes in the survey's unit and convention (magnitudes, or signed
        values if the file gives negative ones). [unit]
    phase : ndarray or None
        Phase of each point. [deg]
    entry : tuple of int
        Index of each point's entry in the file (for line numbers).
    missing : tuple of int
        Point numbers listed or implied without a value.
    """

    label: tuple[int, ...]
    x: np.ndarray
    value: np.ndarray
    phase: np.ndarray | None
    entry: tuple[int, ...]
    missing: tuple[int, ...]


class Survey(_Table):
    """A vibration survey: amplitudes of one quantity at points along the frame."""

    description: StrictStr | None = Field(
        default=None, max_length=10_000, description="Free text: what, where, when, with what"
    )
    quantity: Annotated[QuantityName, BeforeValidator(_lower)] = Field(
        description="displacement, velocity or acceleration"
    )
    unit: Annotated[StrictStr, BeforeValidator(_strip)] | None = Field(
        default=None, description="Unit of the values (default µm, mm/s or m/s² by quantity)"
    )
    convention: Annotated[Convention, BeforeValidator(_convention)] = Field(
        description="Amplitude convention: 0-pk, rms or pk-pk"
    )
    frequency: Frequency | None = Field(default=None, description="Frequency of the measured vibration [Hz]")
    length: FrameLength | None = Field(
        default=None, description="Frame length over which `count` points are equally spaced [m]"
    )
    count: Count | None = Field(
        default=None, description="Number of equally spaced points, first and last at the frame ends"
    )
    point: list[PointNumber] | None = Field(default=None, max_length=MAX_ITEMS, description="Point numbers (1-based)")
    x: list[Length] | None = Field(default=None, max_length=MAX_ITEMS, description="Point positions [m]")
    value: list[Value] = Field(min_length=1, max_length=MAX_ITEMS, description="Amplitudes; empty: not measured")
    phase: list[Value] | None = Field(default=None, max_length=MAX_ITEMS, description="Phase of each point [deg]")
    _source: SurveySource | None = PrivateAttr(default=None)

    def attach_source(self, source: SurveySource) -> None:
        """Record the file this was read from: for messages (key → line) and provenance (SHA-256)."""
        self._source = source

    @property
    def source(self) -> SurveySource | None:
        return self._source

    @property
    def unit_label(self) -> str:
        """The values' unit as reports write it (µm, mm/s, m/s², ...)."""
        q = QUANTITIES[self.quantity]
        unit = self.unit or q.default_unit
        return q.labels.get(unit, unit)

    @model_validator(mode="after")
    def _consistent(self) -> Survey:
        self._check_unit_and_values()
        self._check_positions()
        self._check_points()
        self._check_unique_x()
        self._check_phases()
        return self

    def _check_unit_and_values(self) -> None:
        q = QUANTITIES[self.quantity]
        if self.unit is not None and self.unit not in q.units:
            raise KeyedError(
                ("unit",), f"'{self.unit}' is not a {self.quantity} unit; use one of {', '.join(_spellings(q))}"
            )
        if all(v is None for v in self.value):
            raise KeyedError(("value",), "no measured values (every value is empty)")
        n = len(self.value)
        for name in ("point", "x", "phase"):
            column = getattr(self, name)
            if column is not None and len(column) != n:
                raise KeyedError((name,), f"has {len(column)} entries; value has {n}")

    def _check_positions(self) -> None:
        """Exactly one of x (a position per point) and count (equally spaced points)."""
        if self.x is not None and self.count is not None:
            raise KeyedError(
                ("count",), "give either x (a position per point) or count (equally spaced points), not both"
            )
        if self.x is None and self.count is None:
            raise KeyedError(
                ("x",),
                "missing: give x (the position of each point, m) or count (equally spaced points over the frame)",
            )
        if self.count is not None:
            if self.count < 2:
                raise KeyedError(("count",), "must be at least 2 for equally spaced points")
            if self.point is None and len(self.value) != self.count:
                raise KeyedError(
                    ("value",),
                    f"has {len(self.value)} entries but count = {self.count}: give a point number for each value to leave points out",
                )

    def _check_points(self) -> None:
        """Point numbers are unique and, with count, within it."""
        seen: dict[int, int] = {}
        for i, p in enumerate(self.point or ()):
            if p in seen:
                raise KeyedError(("point", i), f"point {p} appears twice")
            seen[p] = i
            if self.count is not None and p > self.count:
                raise KeyedError(("point", i), f"point {p} is beyond count = {self.count}")

    def _check_unique_x(self) -> None:
        where: dict[float, int] = {}
        for i, x in enumerate(self.x or ()):
            if x in where:
                raise KeyedError(("x", i), f"x = {x:g} m appears twice (entries {where[x] + 1} and {i + 1})")
            where[x] = i

    def _check_phases(self) -> None:
        """With phases, every measured point has one and values are magnitudes."""
        if self.phase is None:
            return
        for i, (v, ph) in enumerate(zip(self.value, self.phase)):
            if v is not None and ph is None:
                raise KeyedError(("phase", i), "missing: give a phase for every measured point, or none at all")
            if v is not None and v < 0:
                raise KeyedError(("value", i), f"must be a magnitude (>= 0) when phases are given, got {v:g}")

    def points(self, length: float | None, start: float = 0.0) -> Points:
        """The measured points, sorted by x.

        Parameters
        ----------
        length : float or None
            Frame length for equally spaced points (the file's ``length`` is
            used first). [m]
        start : float
            Position of the frame's first end. [m]

        Raises
        ------
        InputError
            For equally spaced points without any frame length.
        """
        import numpy as np

        labels = list(self.point) if self.point is not None else list(range(1, len(self.value) + 1))
        xs = [float(v) for v in self.x] if self.x is not None else self._spaced(labels, length, start)
        measured = [i for i, v in enumerate(self.value) if v is not None]
        order = sorted(measured, key=lambda i: xs[i])
        phase = None if self.phase is None else np.array([float(self.phase[i] or 0.0) for i in order])
        return Points(
            label=tuple(labels[i] for i in order),
            x=np.array([xs[i] for i in order]),
            value=np.array([float(self.value[i] or 0.0) for i in order]),
            phase=phase,
            entry=tuple(order),
            missing=tuple(sorted(self._missing(labels))),
        )

    def _spaced(self, labels: list[int], length: float | None, start: float) -> list[float]:
        """Positions of equally spaced points ``labels`` (1 and count at the frame's ends). [m]"""
        span = self.length if self.length is not None else length
        if span is None:
            raise self.error(
                ("count",),
                "equally spaced points need the frame length: give `length` in the file, --length L or --machine FILE",
            )
        count = int(self.count or 0)
        return [start + (k - 1) * span / (count - 1) for k in labels]

    def _missing(self, labels: list[int]) -> list[int]:
        """Points not measured: empty values, and numbers of count that no row names."""
        missing = [labels[i] for i, v in enumerate(self.value) if v is None]
        if self.x is None and self.point is not None:
            given = set(self.point)
            missing += [k for k in range(1, int(self.count or 0) + 1) if k not in given]
        return missing

    def zero_peak_factor(self) -> float:
        """Factor from the file's convention to 0-peak amplitudes (sinusoid). [-]"""
        return TO_ZERO_PEAK[self.convention]

    def displacement_factor(self, frequency: float | None = None) -> float | None:
        """Metres of 0-peak displacement per unit of value; None without a frequency for velocity or acceleration.

        d = v / ω^k (k = 0, 1, 2 for displacement, velocity, acceleration), ω = 2π·f,
        f the survey's frequency unless ``frequency`` [Hz] is given.
        """
        q = QUANTITIES[self.quantity]
        si = q.units[self.unit or q.default_unit]
        if q.power == 0:
            return si * self.zero_peak_factor()
        f = frequency if frequency is not None else self.frequency
        if f is None:
            return None
        omega = 2.0 * math.pi * float(f)
        return si * self.zero_peak_factor() / omega**q.power

    def error(self, path: Path, message: str, code: str = "E003") -> InputError:
        """An InputError about ``path`` of this survey, with its file, key and line."""
        src = self._source
        if src is None:
            return InputError(message, key=format_key(path), code=code)
        return InputError(message, file=src.file, key=src.key(path), line=src.line(path), code=code)


def _spellings(q: MeasuredQuantity) -> list[str]:
    return list(dict.fromkeys(q.units))


# ---------------------------------------------------------------- reading


def load_survey(path: str | os.PathLike[str]) -> Survey:
    """Read and validate a measurement file: TOML if its name ends in ``.toml``, else CSV.

    Raises
    ------
    InputError
        Naming the file, the key or column and the line of the first problem.
    """
    name = os.fspath(path)
    try:
        raw = read_bytes(name)
    except InputError as exc:
        exc.message = exc.message.replace("machine file", "measurement file")
        raise
    kind: Literal["csv", "toml"] = "toml" if name.lower().endswith(".toml") else "csv"
    return loads_survey(raw, file=name, kind=kind)


def loads_survey(data: bytes | str, file: str = "<string>", kind: Literal["csv", "toml"] = "csv") -> Survey:
    """Validate a survey given as CSV or TOML bytes or text."""
    raw = data.encode() if isinstance(data, str) else data
    text = decode(raw, file, what="measurement file", hint="CSV or TOML")
    sha = hashlib.sha256(raw).hexdigest()
    if kind == "toml":
        document, text = parse(raw, file)
        survey = validate_as(Survey, document, text, file)
        survey.attach_source(SurveySource(file, sha, "toml", key_lines(text)))
        return survey
    document, lines = _read_csv(text, file)
    source = SurveySource(file, sha, "csv", lines)
    try:
        survey = validate_as(Survey, document, "", file)
    except InputError as exc:
        path = _parse_key(exc.key)
        if path:
            exc.key = source.key(path)
            exc.line = source.line(path)
        raise
    survey.attach_source(source)
    return survey


def _parse_key(key: str | None) -> Path:
    """``value[3]`` -> ``('value', 3)``."""
    if not key:
        return ()
    match = re.fullmatch(r"([A-Za-z_]+)(?:\[(\d+)\])?.*", key)
    if not match:
        return ()
    return (match.group(1), int(match.group(2))) if match.group(2) else (match.group(1),)


_SETTING = re.compile(r"#\s*([A-Za-z_][A-Za-z0-9_-]*)\s*=\s*(.*?)\s*")
_HEADER_CELL = re.compile(r"([A-Za-z_]+)\s*(?:[\[(]\s*(.*?)\s*[\])])?")
_INTEGER = re.compile(r"[+]?\d+")


def _read_csv(text: str, file: str) -> tuple[dict[str, Any], dict[Path, int]]:
    """The survey document of a CSV file, and the line of each setting, column and cell."""
    document: dict[str, Any] = {}
    lines: dict[Path, int] = {}
    header: list[str] | None = None
    factors: dict[str, float] = {}
    delimiter = ","
    rows: list[tuple[int, list[str]]] = []
    for number, raw_line in enumerate(text.splitlines(), start=1):
        line = raw_line.strip()
        if not line:
            continue
        if line.startswith("#"):
            setting = _SETTING.fullmatch(line)
            if setting:
                _setting(document, lines, setting.group(1), setting.group(2), number, file)
            continue
        if header is None:
            delimiter = ";" if ";" in line else "\t" if "\t" in line else ","
            header = _header(next(csv.reader([line], delimiter=delimiter)), number, file, document, lines, factors)
            continue
        # One column: the whole line is the cell, so "4,5" is a decimal comma, not two fields.
        rows.append((number, [line] if len(header) == 1 else next(csv.reader([line], delimiter=delimiter))))
    if header is None:
        raise InputError("no header row: name the columns, e.g. 'point;value' or 'x;value'", file=file, code="E003")
    if not rows:
        raise InputError("no data rows below the header", file=file, line=lines.get(("value",)), code="E003")
    columns: dict[str, list[Any]] = {name: [] for name in header}
    for i, (number, cells) in enumerate(rows):
        cells = [c.strip() for c in cells]
        if len(cells) > len(header) and any(cells[len(header) :]):
            hint = (
                " (a decimal comma in a comma-separated file? use ';' as the separator or quote the number)"
                if delimiter == ","
                else ""
            )
            raise InputError(
                f"row has {len(cells)} fields, the header names {len(header)}{hint}",
                file=file,
                line=number,
                code="E003",
            )
        cells += [""] * (len(header) - len(cells))
        for col, (name, cell) in enumerate(zip(header, cells), start=1):
            lines[(name, i)] = number
            columns[name].append(_cell(name, cell, factors.get(name, 1.0), number, col, file))
    document.update(columns)
    return document, lines


def _setting(document: dict[str, Any], lines: dict[Path, int], name: str, value: str, number: int, file: str) -> None:
    key = name.lower()
    if key not in SETTINGS:
        hint = difflib.get_close_matches(key, SETTINGS, n=1, cutoff=0.6)
        suggestion = f" (did you mean '{hint[0]}'?)" if hint else f"; settings are {', '.join(SETTINGS)}"
        raise InputError(
            f"unknown setting '{name}'{suggestion}. For a plain comment, do not write 'name = value'",
            file=file,
            line=number,
            key=name,
            code="E003",
        )
    if key in document:
        raise InputError(f"set twice (first on line {lines[(key,)]})", file=file, line=number, key=key, code="E003")
    if len(value) >= 2 and value[0] == value[-1] and value[0] in "\"'":
        value = value[1:-1]
    parsed: Any = value
    if key == "count" and _INTEGER.fullmatch(value):
        parsed = int(value)
    elif key in ("frequency", "length") and _DECIMAL.fullmatch(value):
        parsed = parse_number(value)
    document[key] = parsed
    lines[(key,)] = number


def _header(
    cells: list[str],
    number: int,
    file: str,
    document: dict[str, Any],
    lines: dict[Path, int],
    factors: dict[str, float],
) -> list[str]:
    names: list[str] = []
    for col, cell in enumerate(cells, start=1):
        match = _HEADER_CELL.fullmatch(cell.strip())
        name = match.group(1).lower() if match else ""
        if name not in COLUMNS:
            if not cell.strip():
                message = f"column {col} of the header is empty"
            else:
                if _DECIMAL.fullmatch(cell.strip()):
                    message = (
                        "the first row that is not a comment must be the header naming the columns, e.g. 'point;value'"
                    )
                else:
                    hint = difflib.get_close_matches(name or cell.strip().lower(), COLUMNS, n=1, cutoff=0.6)
                    extra = f" (did you mean '{hint[0]}'?)" if hint else f"; columns are {', '.join(COLUMNS)}"
                    message = f"unknown column '{cell.strip()}'{extra}"
            raise InputError(message, file=file, line=number, code="E003")
        if name in names:
            raise InputError(
                f"column '{name}' appears twice in the header", file=file, line=number, key=name, code="E003"
            )
        unit = match.group(2) if match else None
        if unit:
            factors[name] = _column_unit(name, unit, number, file, document, lines)
        names.append(name)
        lines[(name,)] = number
    if "value" not in names:
        raise InputError("the header has no 'value' column", file=file, line=number, code="E003")
    return names


def _column_unit(
    name: str, unit: str, number: int, file: str, document: dict[str, Any], lines: dict[Path, int]
) -> float:
    """Factor to the column's documented unit (x: m, phase: deg); a value unit becomes the survey's unit."""
    if name == "value":
        if "unit" in document and document["unit"].strip() != unit:
            raise InputError(
                f"the header says [{unit}] but line {lines[('unit',)]} says unit = {document['unit']}",
                file=file,
                line=number,
                key="unit",
                code="E003",
            )
        document["unit"] = unit
        lines[("unit",)] = number
        return 1.0
    if name == "phase":
        factors = {"deg": 1.0, "°": 1.0, "degree": 1.0, "degrees": 1.0, "rad": 180.0 / math.pi}
        if unit not in factors:
            raise InputError(f"phase unit [{unit}]: use deg or rad", file=file, line=number, key="phase", code="E003")
        return factors[unit]
    if name == "point":
        raise InputError("point numbers have no unit", file=file, line=number, key="point", code="E003")
    try:
        return convert(f"1 {unit}", KINDS["length"])
    except ValueError as exc:
        raise InputError(f"x unit [{unit}]: {exc}", file=file, line=number, key="x", code="E003") from None


def _cell(name: str, cell: str, factor: float, number: int, col: int, file: str) -> Any:
    if name == "point":
        if not _INTEGER.fullmatch(cell):
            what = "empty" if not cell else f"{cell!r}"
            raise InputError(
                f"expected a point number (a positive integer), got {what} (column {col})",
                file=file,
                line=number,
                key=name,
                code="E003",
            )
        return int(cell)
    if not cell:
        if name == "x":
            raise InputError(
                f"empty position (column {col}); every row needs its x", file=file, line=number, key=name, code="E003"
            )
        return ""
    try:
        value = parse_number(cell)
    except ValueError:
        raise InputError(
            f"cannot read {cell!r} as a number (column {col})", file=file, line=number, key=name, code="E003"
        ) from None
    return value * factor
