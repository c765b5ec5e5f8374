"""``dgvib catalogue import``: a maker's CSV table becomes a catalogue, every conversion reported (issue 16.4).

The example table equals the rows of the TOML catalogue it was taken from; the same table
written in any of the ways makers export it (delimiter, decimal mark, column order, units,
header spellings, quoting) gives the same catalogue; bad and hostile input is exit 2 with
file, line and column, never a traceback, and never anything but data.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import subprocess
import sys
from decimal import Decimal
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from dgvib.cli import app
from dgvib.errors import InputError
from dgvib.inert import unforged
from dgvib.io.catalogue import load_catalogue, loads_catalogue
from dgvib.io.catalogue_csv import (
    MAX_BYTES,
    MAX_CELL,
    MAX_COLUMNS,
    MAX_ROWS,
    loads_catalogue_csv,
    read_number,
    split_header,
)

CONFIGS = Path(__file__).resolve().parent.parent / "configs"
EXAMPLE = CONFIGS / "catalogues" / "illustrative-conical.csv"
REFERENCE = CONFIGS / "catalogues" / "illustrative-conical.toml"
runner = CliRunner()

HEADER = "Type;Kz [kN/mm];Rated load [kN];Max deflection [mm]"


def invoke(*args: str, stdin: str | bytes | None = None) -> Any:
    return runner.invoke(app, ["catalogue", "import", *args], input=stdin)


def figures(mount: Any) -> dict[str, Any]:
    """What a type is, without where it was read from."""
    return mount.model_dump()


def close(a: Any, b: Any) -> bool:
    if isinstance(a, float) and isinstance(b, float):
        return math.isclose(a, b, rel_tol=1e-12, abs_tol=0.0)
    return a == b


def imported(text: str, **options: Any) -> Any:
    return loads_catalogue_csv(text.encode("utf-8"), "t.csv", **options)


def problem(text: str | bytes, **options: Any) -> InputError:
    with pytest.raises(InputError) as caught:
        loads_catalogue_csv(text.encode("utf-8") if isinstance(text, str) else text, "t.csv", **options)
    return caught.value


# ---------------------------------------------------------------- the example


def test_example_equals_the_toml_rows() -> None:
    result = loads_catalogue_csv(EXAMPLE.read_bytes(), os.fspath(EXAMPLE))
    reference = load_catalogue(REFERENCE).types
    assert len(result.catalogue.mount) == 12
    for mount in result.catalogue.mount:
        got, want = figures(mount), figures(reference[mount.name])
        assert got.keys() == want.keys()
        different = {k: (got[k], want[k]) for k in got if not close(got[k], want[k])}
        assert not different, (mount.name, different)
    # catalogue order is row order; the TOML lists them in the same order
    order = [m.name for m in load_catalogue(REFERENCE).mount]
    names = [m.name for m in result.catalogue.mount]
    assert names == sorted(names, key=order.index)


def test_example_is_labelled_illustrative_and_the_label_travels() -> None:
    text = EXAMPLE.read_text(encoding="utf-8")
    assert "ILLUSTRATIVE" in text.splitlines()[0]
    toml = loads_catalogue_csv(EXAMPLE.read_bytes(), "illustrative-conical.csv").toml
    assert "#   | ILLUSTRATIVE CATALOGUE" in toml


def test_example_is_a_maker_style_export() -> None:
    result = loads_catalogue_csv(EXAMPLE.read_bytes(), "x.csv")
    assert result.delimiter == ";"
    notes = {c.header: c.notes for c in result.columns}
    assert "decimal commas" in notes["Kz dyn. [kN/mm]"]
    assert any("ignored" in n for n in notes["Weight [kg]"])
    by_header = {c.header: c for c in result.columns}
    assert by_header["Kz dyn. [kN/mm]"].unit == "kN/mm" and by_header["Kz dyn. [kN/mm]"].factor == Decimal(10**6)
    assert by_header["Max. deflection [mm]"].factor == Decimal("0.001")


def test_example_writes_a_catalogue_select_uses(tmp_path: Path) -> None:
    """The imported file works with `dgvib select`, and its best design is the full catalogue's
    (the best 9L design with all 24 types uses ILC-30-NR and ILC-60-NR, both among the 12)."""
    out = tmp_path / "imported.toml"
    result = invoke(os.fspath(EXAMPLE), "--output", os.fspath(out))
    assert result.exit_code == 0, result.output
    machine = os.fspath(CONFIGS / "genset-9l-720-select.toml")
    best = []
    for catalogue in (out, REFERENCE):
        run = runner.invoke(app, ["select", machine, "-c", os.fspath(catalogue), "--format", "json", "--top", "1"])
        assert run.exit_code == 0, run.output
        best.append(json.loads(run.stdout)["designs"][0]["assignment"])
    assert best[0] == best[1]
    for mount in load_catalogue(out).mount:
        mount.require_spatial()  # every type gives its lateral and longitudinal stiffness: a spatial machine takes it


# ---------------------------------------------------------------- the command


def test_stdout_toml_and_report_on_stderr() -> None:
    result = invoke(os.fspath(EXAMPLE))
    assert result.exit_code == 0, result.output
    catalogue = loads_catalogue(result.stdout)
    assert len(catalogue.mount) == 12
    assert "Kz dyn. [kN/mm]" in result.stderr and "-> N/m" in result.stderr and "1e+06" in result.stderr
    assert "Weight [kg]" in result.stderr and "(ignored)" in result.stderr
    assert "wrote" not in result.stderr


def test_quiet_prints_nothing_on_stderr() -> None:
    result = invoke(os.fspath(EXAMPLE), "--quiet")
    assert result.exit_code == 0 and result.stderr == ""
    assert loads_catalogue(result.stdout).mount


def test_written_toml_names_its_source_and_each_conversion(tmp_path: Path) -> None:
    out = tmp_path / "c.toml"
    result = invoke(os.fspath(EXAMPLE), "-o", os.fspath(out), "--name", "Maker 2024", "--source", "price list 3/2024")
    assert result.exit_code == 0, result.output
    text = out.read_text(encoding="utf-8")
    assert hashlib.sha256(EXAMPLE.read_bytes()).hexdigest() in text
    assert os.fspath(EXAMPLE) in text
    assert "Kz dyn. [kN/mm]" in text and "stiffness" in text and "1e+06" in text
    assert "stiffness = 2600000.0                    # 2,6 kN/mm" in text
    catalogue = load_catalogue(out)
    assert catalogue.catalogue.name == "Maker 2024" and catalogue.catalogue.source == "price list 3/2024"
    assert f"wrote {out}" in result.stderr
    assert runner.invoke(app, ["validate", os.fspath(out)]).exit_code == 0


def test_output_is_not_overwritten_without_force(tmp_path: Path) -> None:
    out = tmp_path / "c.toml"
    out.write_text("keep me\n", encoding="utf-8")
    result = invoke(os.fspath(EXAMPLE), "-o", os.fspath(out))
    assert result.exit_code == 2
    assert "exists; not overwritten (use --force" in result.stderr
    assert out.read_text(encoding="utf-8") == "keep me\n"
    result = invoke(os.fspath(EXAMPLE), "-o", os.fspath(out), "--force")
    assert result.exit_code == 0, result.output
    assert len(load_catalogue(out).mount) == 12
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml"]  # no temporary file left


def test_bad_input_writes_nothing(tmp_path: Path) -> None:
    bad, out = tmp_path / "bad.csv", tmp_path / "c.toml"
    bad.write_text(f"{HEADER}\nA;x;1;1\n", encoding="utf-8")
    result = invoke(os.fspath(bad), "-o", os.fspath(out))
    assert result.exit_code == 2 and not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.csv"]


def test_output_directory_is_refused(tmp_path: Path) -> None:
    result = invoke(os.fspath(EXAMPLE), "-o", os.fspath(tmp_path))
    assert result.exit_code == 2 and "is a directory" in result.stderr


def test_stdin() -> None:
    result = invoke("-", "-q", stdin=EXAMPLE.read_bytes())
    assert result.exit_code == 0, result.output
    assert "<stdin>" in result.stdout and len(loads_catalogue(result.stdout).mount) == 12


def test_help_teaches_with_an_example() -> None:
    text = invoke("--help").stdout
    assert "dgvib catalogue import" in text and "Kz [kN/mm]" in text and "--force" in text and "--strict" in text
    top = runner.invoke(app, ["--help"]).stdout
    assert top.index("select") < top.index("catalogue")


def test_help_imports_nothing_heavy() -> None:
    """As test_architecture's for the other commands (typer's own --help machinery imports pydantic)."""
    code = (
        "import sys\nfrom dgvib.cli import app\n"
        "for args in (['catalogue', '--help'], ['catalogue', 'import', '--help']):\n"
        "    try:\n        app(args)\n    except SystemExit:\n        pass\n"
        "print([m for m in ('numpy', 'scipy', 'pint', 'dgvib.io.catalogue') if m in sys.modules], file=sys.stderr)"
    )
    err = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stderr
    assert err.strip().splitlines()[-1] == "[]"


def test_unknown_column_is_a_note_or_with_strict_an_error(tmp_path: Path) -> None:
    table = tmp_path / "t.csv"
    table.write_text("Type;Kz [kN/mm];Weight [kg];Rated load [kN];Max deflection [mm]\nA;2,6;5;40;20\n", "utf-8")
    relaxed = invoke(os.fspath(table))
    assert relaxed.exit_code == 0 and "unknown column: ignored" in relaxed.stderr
    assert "Weight" not in relaxed.stdout.split("format = 1")[1]
    strict = invoke(os.fspath(table), "--strict")
    assert strict.exit_code == 2
    assert "t.csv:1: column 3 'Weight [kg]': unknown column" in strict.stderr


# ---------------------------------------------------------------- bad input


def _big() -> bytes:
    return (HEADER + "\n").encode() + b"A;1;1;1\n" * (MAX_BYTES // 8)


BAD: dict[str, tuple[str | bytes, int | None, str]] = {
    # name: (table, line, what the message must name)
    "missing column": ("Type;Kz [kN/mm];Max deflection [mm]\nA;2,6;20\n", 1, "no column gives rated_load"),
    "wrong dimension": (
        "Type;Stiffness [kN];Rated load [kN];Max deflection [mm]\nA;2,6;40;20\n",
        1,
        "column 2 'Stiffness [kN]' (stiffness): the unit 'kN' is a force",
    ),
    "load in kg": (
        "Type;Kz [kN/mm];Rated load [kg];Max deflection [mm]\nA;2,6;4000;20\n",
        1,
        "column 3 'Rated load [kg]' (rated_load): the unit 'kg' is a mass",
    ),
    "unknown unit": (
        "Type;Kz [KN/mm];Rated load [kN];Max deflection [mm]\nA;2,6;40;20\n",
        1,
        "column 2 'Kz [KN/mm]' (stiffness): cannot read the unit 'KN/mm' (kilo is a small k: kN)",
    ),
    "bad number": (f"{HEADER}\nA;2,6;40;20\nB;2;4O;20\n", 3, "column 3 'Rated load [kN]' (rated_load): cannot read"),
    "two decimal marks": (f"{HEADER}\nA;2,6,1;40;20\n", 2, "column 2 'Kz [kN/mm]' (stiffness)"),
    "NaN": (f"{HEADER}\nA;NaN;40;20\n", 2, "column 2 'Kz [kN/mm]' (stiffness): 'NaN' is not a finite number"),
    "inf": (f"{HEADER}\nA;2;-inf;20\n", 2, "column 3 'Rated load [kN]' (rated_load): '-inf' is not a finite number"),
    "overflow": (f"{HEADER}\nA;2e308;40;20\n", 2, "column 2 'Kz [kN/mm]' (stiffness): '2e308' is out of range"),
    "spreadsheet error": (f"{HEADER}\nA;#DIV/0!;40;20\n", 2, "'#DIV/0!' is a spreadsheet error"),
    "formula in a number": (f"{HEADER}\nA;\"=cmd|' /C calc'!A0\";40;20\n", 2, "(a formula? export the values)"),
    "missing cell": (f"{HEADER}\nA;2,6;;20\n", 2, "column 3 'Rated load [kN]' (rated_load): empty cell"),
    "missing name": (f"{HEADER}\n;2,6;40;20\n", 2, "column 1 'Type' (name): empty cell"),
    "unit missing": (
        "Type;Kz;Rated load [kN];Max deflection [mm]\nA;2,6;40;20\n",
        2,
        "column 2 'Kz' (stiffness): '2,6' has no unit, and the header gives none",
    ),
    "empty file": ("", 1, "empty file"),
    "blank file": ("\n \n\n", 1, "empty file"),
    "header only": (HEADER + "\n", 1, "no data rows below the header"),
    "data first": ("A;2,6;40;20\n", 1, "must be the header naming the columns"),
    "huge file": (_big(), None, f"CSV tables are limited to {MAX_BYTES // 2**20} MiB"),
    "duplicate names": (f"{HEADER}\nA;2,6;40;20\nB;2,6;40;20\nA;2,8;40;20\n", 4, "duplicate type name 'A': line 2"),
    "duplicate columns": (
        "Type;Kz [kN/mm];Dynamic stiffness [N/mm];Rated load [kN];Max deflection [mm]\nA;2,6;2600;40;20\n",
        1,
        "column 3 'Dynamic stiffness [N/mm]' (stiffness): gives stiffness as column 2 'Kz [kN/mm]'",
    ),
    "loss factor twice": (
        "Type;Kz [kN/mm];tan δ;Damping ratio;Rated load [kN];Max deflection [mm]\nA;2,6;0,1;0,05;40;20\n",
        1,
        "gives loss_factor as column 3 'tan δ'",
    ),
    "static stiffness and ratio": (
        "Type;Kz [kN/mm];Kstat [kN/mm];Kdyn/Kstat;Rated load [kN];Max deflection [mm]\nA;2,6;2;1,3;40;20\n",
        2,
        "column 4 'Kdyn/Kstat' (dynamic_ratio): gives both the static stiffness and the dynamic ratio",
    ),
    "ratio out of range": (
        "Type;Kz [kN/mm];Kdyn/Kstat;Rated load [kN];Max deflection [mm]\nA;2,6;1,3;40;20\nB;2,6;7;40;20\n",
        3,
        "column 3 'Kdyn/Kstat' (dynamic_ratio): must be less than or equal to 5",
    ),
    "negative stiffness": (f"{HEADER}\nA;-2,6;40;20\n", 2, "column 2 'Kz [kN/mm]' (stiffness): must be greater than 0"),
    "too many cells": (f"{HEADER}\nA;2,6;40;20;7\n", 2, "a value in column 5, right of the last column"),
    "decimal comma unquoted": (
        "Type,Kz [kN/mm],Rated load [kN],Max deflection [mm]\nA,2,6,40,20\n",
        2,
        'quote the number: "2,6"',
    ),
    "ambiguous thousands": (
        f"{HEADER};Price\nA;2,6;40;20;1.250\n",
        2,
        "column 5 'Price' (cost): '1.250' is ambiguous",
    ),
    "bad grouping": (f"{HEADER};Price\nA;2,6;40;20;1.25.0\n", 2, "digit groups must be of three"),
    "unclosed quote": (f'{HEADER}\n"A;2,6;40;20\nB;1;1;1\n', 2, "is never closed"),
    "text after a quote": (f'{HEADER}\n"A"x;2,6;40;20\n', 2, "text after the closing quote"),
    "too many rows": (HEADER + "\n" + "".join(f"T{i};1;1;1\n" for i in range(MAX_ROWS + 1)), MAX_ROWS + 2, "data rows"),
    "too many columns": (
        ";".join(f"c{i}" for i in range(MAX_COLUMNS + 1)) + "\n",
        1,
        f"more than {MAX_COLUMNS} columns",
    ),
    "long cell": (f"{HEADER}\n{'A' * (MAX_CELL + 1)};2,6;40;20\n", 2, f"at most {MAX_CELL:,} are read"),
    "UTF-16": ("Type;Kz".encode("utf-16"), 1, "UTF-16 text"),
    "not UTF-8": (f"{HEADER}\nA\xe9;2,6;40;20\n".encode("latin-1"), 2, "not UTF-8 text"),
    "bad sep line": (f"sep=|\n{HEADER}\n", 1, "the delimiter must be"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_input_is_exit_2_naming_file_line_and_column(case: str, tmp_path: Path) -> None:
    table, line, expected = BAD[case]
    path = tmp_path / "maker.csv"
    path.write_bytes(table.encode("utf-8") if isinstance(table, str) else table)
    result = invoke(os.fspath(path))
    assert result.exit_code == 2, (case, result.output)
    assert result.stdout == ""
    assert "Traceback" not in result.output
    assert result.exception is None or isinstance(result.exception, SystemExit)
    first = result.stderr.splitlines()[0]
    where = f"dgvib: {path}:{line}:" if line is not None else f"dgvib: {path}:"
    assert first.startswith(where), (case, first)
    assert expected in first, (case, first)
    assert first.endswith(("[E001]", "[E003]")), first


def test_many_problems_are_reported_at_once() -> None:
    exc = problem(f"{HEADER}\nA;x;40;20\nB;2;y;20\nC;2;40;z\n")
    assert [(p.line, p.key) for p in exc.problems] == [
        (2, "column 2 'Kz [kN/mm]' (stiffness)"),
        (3, "column 3 'Rated load [kN]' (rated_load)"),
        (4, "column 4 'Max deflection [mm]' (max_deflection)"),
    ]


def test_the_command_never_shows_a_traceback_for_a_missing_file(tmp_path: Path) -> None:
    result = invoke(os.fspath(tmp_path / "nope.csv"))
    assert result.exit_code == 2 and "no such file [E001]" in result.stderr


def test_the_installed_command_exits_2_without_a_traceback(tmp_path: Path) -> None:
    path = tmp_path / "t.csv"
    path.write_text("Type;Stiffness [kN];Rated load [kN];Max deflection [mm]\nA;2;4;2\n", encoding="utf-8")
    run = subprocess.run(
        [sys.executable, "-m", "dgvib", "catalogue", "import", os.fspath(path)], capture_output=True, text=True
    )
    assert run.returncode == 2 and "Traceback" not in run.stderr
    assert run.stderr.startswith(f"dgvib: {path}:1: column 2 'Stiffness [kN]' (stiffness)")


# ---------------------------------------------------------------- hostile input


HOSTILE = [
    "\x1b[2J\x1b[31mred",
    "abc\u202egnp.exe",
    "two\nlines",
    "=cmd|' /C calc'!A0",
    "@SUM(1+1)*cmd|' /C calc'!A0",
    "##[error]forged",
    "::error::forged",
    'quote " and \\ backslash',
    "\u200bzero width",
]


def test_hostile_names_are_data_and_shown_inert() -> None:
    rows = "".join(f'"{name.replace(chr(34), chr(34) * 2)}";2,6;40;20\n' for name in HOSTILE)
    result = imported(f"{HEADER};\x1b]0;title\x07 [kN]\n{rows}")
    assert [m.name for m in result.catalogue.mount] == HOSTILE  # the real text, as data
    assert [m.name for m in loads_catalogue(result.toml).mount] == HOSTILE
    assert unforged(result.toml) == result.toml  # no line a CI runner reads as a command
    for ch in "\x1b\u202e\u200b\x07":
        assert ch not in result.toml
    assert any("spreadsheet formula" in n and "never evaluated" in n for n in result.notes)


def test_hostile_text_on_stderr_is_inert(tmp_path: Path) -> None:
    path = tmp_path / "t.csv"
    path.write_text(f'{HEADER};\x1b[2J\u202e\n"\x1b[31m\u202eA";2,6;40;20\n"\x1b[31m\u202eA";2,6;40;20\n', "utf-8")
    result = invoke(os.fspath(path))
    assert result.exit_code == 2
    assert "duplicate type name '\\x1b[31m\\u202eA'" in result.stderr
    assert not any(ch in result.stderr for ch in "\x1b\u202e")


def test_the_report_of_a_hostile_table_is_inert(tmp_path: Path) -> None:
    path = tmp_path / "t.csv"
    header = f'{HEADER};\x1b[2J\u202e;"\n::error::x";##[error]y [\x1b[31m]'
    path.write_text(f"{header}\n\"=cmd|' /C calc'!A0\";2,6;40;20\n", encoding="utf-8")
    result = invoke(os.fspath(path))
    assert result.exit_code == 0, result.output
    assert "(ignored)" in result.stderr and "spreadsheet formula" in result.stderr
    assert not any(ch in result.stderr for ch in "\x1b\u202e")
    assert unforged(result.stderr) == result.stderr and unforged(result.stdout) == result.stdout
    assert len(result.stderr.splitlines()) == 2 + 7 + len(imported(path.read_text("utf-8")).notes)


def test_hostile_file_name_is_inert_in_the_toml(tmp_path: Path) -> None:
    result = loads_catalogue_csv(f"{HEADER}\nA;2,6;40;20\n".encode(), "evil\n::error::x\u202e##[y].csv")
    assert unforged(result.toml) == result.toml
    header = result.toml.split("format = 1")[0]
    assert all(line.startswith("#") or not line for line in header.splitlines())
    assert "\u202e" not in result.toml
    assert loads_catalogue(result.toml).catalogue.source.startswith("evil\n::error::x\u202e##[y].csv")


def test_formula_in_a_number_column_is_an_error_never_a_value() -> None:
    for cell in ("=1+1", "+1+1", "@SUM(A1)", '=HYPERLINK("x")'):
        exc = problem(f'{HEADER}\nA;"{cell.replace(chr(34), chr(34) * 2)}";40;20\n')
        assert exc.line == 2 and exc.key == "column 2 'Kz [kN/mm]' (stiffness)"


# ---------------------------------------------------------------- reading makers' exports


def test_bom_crlf_blank_lines_trailing_columns_and_comments() -> None:
    text = "\ufeff# title line\r\n\r\nType;Kz [kN/mm];Rated load [kN];Max deflection [mm];;;\r\n;;;;;\r\n"
    text += "A;2,6;40;20;;;\r\n\r\n# a comment between rows\r\nB;3;50;18\r\n"
    result = imported(text)
    assert [m.name for m in result.catalogue.mount] == ["A", "B"]
    assert result.lines == (5, 8) and result.catalogue.mount[1].stiffness == 3e6


def test_excel_sep_line_and_tab_and_quotes() -> None:
    a = imported('sep=,\n"Type","Kz [kN/mm]","Rated load [kN]","Max deflection [mm]"\n"A","2,6","40","20"\n')
    b = imported("Type\tKz [kN/mm]\tRated load [kN]\tMax deflection [mm]\nA\t2,6\t40\t20\n")
    assert figures(a.catalogue.mount[0]) == figures(b.catalogue.mount[0])
    assert a.delimiter == "," and b.delimiter == "\t" and a.catalogue.mount[0].stiffness == 2.6e6


@pytest.mark.parametrize("delimiter", [";", ",", "\t"])
def test_excel_sep_line_names_the_delimiter(delimiter: str) -> None:
    head = HEADER.replace(";", delimiter)
    result = imported(f"\ufeffsep={delimiter}\n{head}\nA{delimiter}2{delimiter}40{delimiter}20\n")
    assert result.delimiter == delimiter and result.catalogue.mount[0].stiffness == 2e6 and result.lines == (3,)


def test_quoted_cell_across_lines() -> None:
    result = imported(f'{HEADER};Remarks\nA;2,6;40;20;"two\nlines; and ""quotes"""\nB;3;50;18;x\n')
    assert result.catalogue.mount[0].description == 'two\nlines; and "quotes"'
    assert result.lines == (2, 4)


def test_damping_ratio_becomes_a_loss_factor_and_is_reported() -> None:
    result = imported("Type;Kz [kN/mm];Damping ratio [%];Rated load [kN];Max deflection [mm]\nA;2,6;5;40;20\n")
    assert result.catalogue.mount[0].loss_factor == 0.1
    column = next(c for c in result.columns if c.header.startswith("Damping"))
    assert column.factor == Decimal("0.02") and "η = 2ζ" in column.notes
    assert "damping ratio 5 %" in result.toml
    plain = imported("Type;Kz [kN/mm];zeta;Rated load [kN];Max deflection [mm]\nA;2,6;0,04;40;20\n")
    assert plain.catalogue.mount[0].loss_factor == 0.08


def test_damping_alone_is_a_loss_factor_and_says_so() -> None:
    result = imported("Type;Kz [kN/mm];Damping;Rated load [kN];Max deflection [mm]\nA;2,6;0,1;40;20\n")
    assert result.catalogue.mount[0].loss_factor == 0.1
    assert any("damping ratio" in n for c in result.columns for n in c.notes)


def test_units_in_cells() -> None:
    result = imported(
        "Type;Stiffness;Rated load;Max deflection\nA;2,6 kN/mm;40 kN;20 mm\nB;3000 N/mm;50000 N;0,018 m\n"
    )
    a, b = result.catalogue.mount
    assert (a.stiffness, a.rated_load, a.max_deflection) == (2.6e6, 4e4, 0.02)
    assert (b.stiffness, b.rated_load, b.max_deflection) == (3e6, 5e4, 0.018)
    column = result.columns[1]
    assert column.factor is None and "units in cells: kN/mm, N/mm" in column.notes


def test_designer_notes() -> None:
    result = imported(f"{HEADER}\nA;2,6;40;20\n")
    notes = " ".join(result.notes)
    assert "no loss factor column" in notes and "dynamic_ratio 1.3 applies" in notes
    assert "vertical plane only" in notes
    high = imported("Type;Kz [kN/mm];tan δ;Rated load [kN];Max deflection [mm]\nA;2,6;10;40;20\n")
    assert any("above 1" in n for n in high.notes)


def test_thousands_separators() -> None:
    def cost(delimiter: str, cell: str) -> float:
        head = HEADER.replace(";", delimiter) + f"{delimiter}Price"
        return imported(f"{head}\nA{delimiter}2{delimiter}40{delimiter}20{delimiter}{cell}\n").catalogue.mount[0].cost

    assert cost(";", "1.250,5") == 1250.5
    assert cost(";", "1.234.567") == 1234567
    assert cost(";", "1 250,5") == 1250.5
    assert cost(";", "1'250") == 1250
    assert cost(",", '"1,234.5"') == 1234.5
    assert cost(";", "1,250") == 1.25  # the comma is a ';'-file's decimal mark
    assert cost(",", "1.250") == 1.25  # and the point a ','-file's
    for delimiter, cell in ((";", "1.250"), (",", '"1,250"')):
        with pytest.raises(InputError, match="ambiguous"):
            cost(delimiter, cell)
    # the file's own usage decides too: decimal points elsewhere make '1,250' ambiguous in a ';' file
    with pytest.raises(InputError, match="ambiguous"):
        imported(f"{HEADER};Price\nA;2.6;40;20;1,250\n")


@pytest.mark.parametrize(
    ("cell", "value", "mark"),
    [
        ("2,6", "2.6", ","),
        ("2.6", "2.6", "."),
        ("-,5", "-0.5", ","),
        ("5.", "5.0", "."),
        ("2,6E6", "2.6E6", ","),
        ("1.234,5", "1234.5", ","),
        ("1,234.5", "1234.5", "."),
        ("12 345 678", "12345678", None),
        ("420", "420", None),
    ],
)
def test_read_number(cell: str, value: str, mark: str | None) -> None:
    text, got_mark, _, _, unit = read_number(cell)
    assert Decimal(text) == Decimal(value) and got_mark == mark and unit == ""


@pytest.mark.parametrize("cell", ["", "abc", "1,2,3", "1.2.3", "12 34", "nan", "Infinity", "1e", "0x10", "1..2", "--1"])
def test_read_number_refuses(cell: str) -> None:
    """Not a number: refused, or read as a number with something after it, which no column takes alone."""
    try:
        *_, rest = read_number(cell)
    except ValueError:
        return
    assert rest, cell


@pytest.mark.parametrize(
    ("header", "key", "unit"),
    [
        ("Stiffness [kN/mm]", "stiffness", "kN/mm"),
        ("stiffness (N/mm)", "stiffness", "N/mm"),
        ("Rated load kN", "rated_load", "kN"),
        ("Max deflection/mm", "max_deflection", "mm"),
        ("Max. static load, kN", "rated_load", "kN"),
        ("  VERTICAL   stiffness  ", "stiffness", None),
        ("Dynamic stiffness Kz [N/m]", "stiffness", "N/m"),
        ("static stiffness", "static_stiffness", None),
        ("Ky", "stiffness_lateral", None),
        ("Lateral [kN/mm]", "stiffness_lateral", "kN/mm"),
        ("longitudinal", "stiffness_longitudinal", None),
        ("Kx [N/mm]", "stiffness_longitudinal", "N/mm"),
        ("Kdyn/Kstat", "dynamic_ratio", None),
        ("Loss factor", "loss_factor", None),
        ("tan delta", "loss_factor", None),
        ("Tan δ [-]", "loss_factor", "-"),
        ("Damping", "loss_factor", None),
        ("Damping ratio %", "loss_factor", "%"),
        ("Model", "name", None),
        ("Designation", "name", None),
        ("Price EUR", "cost", "EUR"),
        ("cost", "cost", None),
        ("max_deflection", "max_deflection", None),
        ("Remarks", "description", None),
        ("Weight [kg]", None, "kg"),
    ],
)
def test_header_names(header: str, key: str | None, unit: str | None) -> None:
    target, got = split_header(header)
    assert (target.key if target else None, got) == (key, unit)


# ---------------------------------------------------------------- the same table, written every way

Table = list[dict[str, Any]]

# (header spellings, unit choices: (header unit, SI per header unit as an exact Decimal))
STIFFNESS_UNITS = [
    ("kN/mm", Decimal(10) ** 6),
    ("N/mm", Decimal(10) ** 3),
    ("N/m", Decimal(1)),
    ("MN/m", Decimal(10) ** 6),
]
FORCE_UNITS = [("kN", Decimal(10) ** 3), ("N", Decimal(1))]
LENGTH_UNITS = [("mm", Decimal("0.001")), ("m", Decimal(1)), ("cm", Decimal("0.01"))]
COLUMNS: dict[str, tuple[tuple[str, ...], list[tuple[str, Decimal]]]] = {
    "name": (("Type", "model", "Designation"), [("", Decimal(1))]),
    "stiffness": (("Kz", "Stiffness", "vertical dynamic stiffness"), STIFFNESS_UNITS),
    "stiffness_lateral": (("Ky", "Lateral stiffness"), STIFFNESS_UNITS),
    "static_stiffness": (("Kstat", "Static stiffness"), STIFFNESS_UNITS),
    "dynamic_ratio": (("Kdyn/Kstat", "dynamic ratio"), [("", Decimal(1))]),
    "loss_factor": (("tan δ", "Loss factor"), [("", Decimal(1)), ("%", Decimal("0.01"))]),
    "rated_load": (("Rated load", "max static load"), FORCE_UNITS),
    "max_deflection": (("Max deflection", "Maximum deflection"), LENGTH_UNITS),
    "cost": (("Price", "cost"), [("", Decimal(1))]),
}


def _decimal(low: int, high: int, places: int) -> st.SearchStrategy[Decimal]:
    return st.builds(lambda n, p: Decimal(n).scaleb(-p), st.integers(low, high), st.integers(0, places))


@st.composite
def tables(draw: st.DrawFn) -> Table:
    """Mount types in the SI units of the catalogue, as exact decimals (so any unit writes them exactly)."""
    count = draw(st.integers(1, 6))
    names = draw(
        st.lists(st.from_regex(r"[A-Z]{1,3}-[0-9]{1,3}", fullmatch=True), min_size=count, max_size=count, unique=True)
    )
    out = []
    for name in names:
        stiffness = draw(_decimal(500, 9000, 1)) * 1000  # N/m, 0.5 - 9 kN/mm
        row: dict[str, Any] = {"name": name, "stiffness": stiffness}
        row["stiffness_lateral"] = stiffness * draw(st.sampled_from([Decimal("0.3"), Decimal("0.5"), Decimal("0.55")]))
        ratio = draw(st.sampled_from([Decimal("1.2"), Decimal("1.25"), Decimal("1.3"), Decimal("1.4")]))
        if draw(st.booleans()):
            row["dynamic_ratio"] = ratio
        else:
            row["static_stiffness"] = stiffness / ratio if (stiffness / ratio).as_tuple().exponent >= -3 else stiffness
        row["loss_factor"] = Decimal(draw(st.integers(1, 30))) / 100  # 0.01 - 0.3
        row["rated_load"] = draw(_decimal(5, 100, 1)) * 1000  # N
        row["max_deflection"] = draw(_decimal(2, 25, 1)) / 1000  # m
        row["cost"] = Decimal(draw(st.integers(50, 999)))
        out.append(row)
    return out


@st.composite
def layouts(draw: st.DrawFn) -> dict[str, Any]:
    """How a maker writes the table: delimiter (and so the decimal mark), column order, spellings, units, quoting."""
    keys = list(COLUMNS)
    return {
        "delimiter": draw(st.sampled_from([",", ";", "\t"])),
        "order": draw(st.permutations(keys)),
        "spelling": {k: draw(st.sampled_from(COLUMNS[k][0])) for k in keys},
        "unit": {k: draw(st.sampled_from(COLUMNS[k][1])) for k in keys},
        "case": draw(st.sampled_from([str, str.upper, str.lower])),
        "quote": draw(st.booleans()),
        "brackets": draw(st.sampled_from(["[{}]", "({})", " {}", "/{}"])),
    }


def _number(value: Decimal, mark: str) -> str:
    text = format(value.normalize(), "f")
    return text.replace(".", mark)


def render(table: Table, layout: dict[str, Any], rows: list[int] | None = None) -> str:
    d, mark = layout["delimiter"], "." if layout["delimiter"] == "," else ","
    quote = layout["quote"] or (d == "," and mark == ",")

    def cell(text: str) -> str:
        return f'"{text}"' if quote or d in text else text

    head = []
    for key in layout["order"]:
        unit = layout["unit"][key][0]
        name = layout["case"](layout["spelling"][key])
        head.append(cell(name + (layout["brackets"].format(unit) if unit else "")))
    lines = [d.join(head)]
    for i in rows if rows is not None else range(len(table)):
        row = table[i]
        cells = []
        for key in layout["order"]:
            value = row.get(key)
            if value is None:
                cells.append("")
            elif key == "name":
                cells.append(cell(value))
            else:
                cells.append(cell(_number(value / layout["unit"][key][1], mark)))
        lines.append(d.join(cells))
    return "\n".join(lines) + "\n"


def expected(table: Table) -> list[dict[str, Any]]:
    """The catalogue's figures of a table: SI floats, each the exact decimal rounded once."""
    return [{k: (v if k == "name" else float(v)) for k, v in row.items()} for row in table]


def catalogue_of(text: str) -> list[dict[str, Any]]:
    result = imported(text)
    return [
        {k: v for k, v in figures(m).items() if v is not None and k != "description"} for m in result.catalogue.mount
    ]


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(table=tables(), first=layouts(), second=layouts())
def test_any_layout_gives_the_same_catalogue(table: Table, first: dict[str, Any], second: dict[str, Any]) -> None:
    """Delimiter ',' (decimal points) vs ';' or tab (decimal commas), columns permuted, header spellings, case,
    units (N/mm, kN/mm, N/m, MN/m; N, kN; mm, cm, m) with the values scaled, quoting: one catalogue, equal to
    the table's SI figures exactly (each written number is exact, and converted with one rounding)."""
    want = expected(table)
    for layout in (first, second):
        got = catalogue_of(render(table, layout))
        assert got == want, render(table, layout)


@settings(max_examples=60, deadline=None)
@given(table=tables(), layout=layouts(), data=st.data())
def test_rows_permuted_give_the_same_types_in_row_order(
    table: Table, layout: dict[str, Any], data: st.DataObject
) -> None:
    """Catalogue order is row order: permuting the rows permutes the [[mount]] list the same way, nothing else."""
    order = data.draw(st.permutations(range(len(table))))
    straight = catalogue_of(render(table, layout))
    permuted = catalogue_of(render(table, layout, rows=list(order)))
    assert permuted == [straight[i] for i in order]


@settings(max_examples=40, deadline=None)
@given(table=tables())
def test_decimal_point_and_comma_in_a_semicolon_file(table: Table) -> None:
    """A ';'-file may write decimal points too, where no number is ambiguous (three decimals)."""
    layout = {
        "delimiter": ";",
        "order": list(COLUMNS),
        "spelling": {k: v[0][0] for k, v in COLUMNS.items()},
        "unit": {k: v[1][0] for k, v in COLUMNS.items()},
        "case": str,
        "quote": False,
        "brackets": "[{}]",
    }
    comma = render(table, layout)
    point = "\n".join(line if i == 0 else line.replace(",", ".") for i, line in enumerate(comma.splitlines())) + "\n"
    try:
        got = catalogue_of(point)
    except InputError as exc:
        assert "ambiguous" in exc.message  # a number like 1.250: refused, never misread
        return
    assert got == catalogue_of(comma) == expected(table)


# ---------------------------------------------------------------- more of the README's promises


def test_every_catalogue_key_has_its_column() -> None:
    """A key added to the catalogue format needs its header names in TARGETS (and the README's table)."""
    from dgvib.io.catalogue import CatalogueMount
    from dgvib.io.catalogue_csv import KEY_ORDER, NO_COLUMN, TARGETS

    assert set(KEY_ORDER) == set(CatalogueMount.model_fields) - set(NO_COLUMN) == {t.key for t in TARGETS}
    readme = (CONFIGS.parent / "README.md").read_text(encoding="utf-8")
    section = readme[readme.index("## Importing a maker's table") :]
    assert all(f"| `{key}`" in section for key in KEY_ORDER)


def test_units_pint_knows() -> None:
    result = imported("Type;Kz [lbf/in];Rated load [kgf];Max deflection [in]\nA;10000;4000;0,5\n")
    mount = result.catalogue.mount[0]
    assert math.isclose(mount.stiffness, 10000 * 4.4482216152605 / 0.0254, rel_tol=1e-12)
    assert math.isclose(mount.rated_load, 4000 * 9.80665, rel_tol=1e-12)
    assert math.isclose(mount.max_deflection, 0.0127, rel_tol=1e-12)


def test_unit_spellings_in_cells_are_limited() -> None:
    units = ["N/m", "N/mm", "kN/mm", "kN/m", "MN/m", "N/cm", "kN/cm", "daN/mm", "N/um", "mN/um", "GN/m", "kN/um"]
    units += ["lbf/in", "lbf/ft", "kgf/mm", "kgf/cm", "N/km"]
    rows = "".join(f"T{i};1 {u};40;20\n" for i, u in enumerate(units))
    exc = problem(f"Type;Kz;Rated load [kN];Max deflection [mm]\n{rows}")
    assert exc.line == 2 + 16 and "more than 16 different units" in exc.message


def test_catalogue_refusals_point_at_the_csv() -> None:
    exc = problem(f"{HEADER}\n{'N' * 201};2,6;40;20\n")
    assert (exc.line, exc.key) == (2, "column 1 'Type' (name)") and "200" in exc.message
    exc = problem("Type;Kz [kN/mm];Kstat [kN/mm];Rated load [kN];Max deflection [mm]\nA;2,6;0,1;40;20\n")
    assert (exc.line, exc.key) == (2, "column 3 'Kstat [kN/mm]' (static_stiffness)") and "ratio of 26" in exc.message
    exc = problem(f"{HEADER}\nA;2,6;40;20\n", name="x" * 10_001)
    assert exc.key == "--name" and exc.line is None


def test_every_value_names_its_cell_in_the_toml() -> None:
    toml = imported("Type;Kz [kN/mm];Kdyn/Kstat;tan δ [%];Rated load kN;Max deflection/mm\nA;2,6;1,3;10;40;20\n").toml
    body = toml.split("[[mount]]")[1]
    assert "stiffness = 2600000.0                    # 2,6 kN/mm" in body
    assert "dynamic_ratio = 1.3                      # 1,3" in body
    assert "loss_factor = 0.1                        # 10 %" in body
    assert "rated_load = 40000.0                     # 40 kN" in body


@settings(max_examples=300, deadline=None)
@given(data=st.data())
def test_a_mutated_example_is_a_catalogue_or_an_input_error(data: st.DataObject) -> None:
    """Never another exception (the CLI would print E900): bytes changed, cut or inserted anywhere."""
    raw = bytearray(EXAMPLE.read_bytes())
    for _ in range(data.draw(st.integers(1, 8))):
        at = data.draw(st.integers(0, len(raw)))
        piece = data.draw(
            st.sampled_from([b";", b",", b'"', b"\n", b"\r", b"\t", b"#", b"", b"1.250", b"\xff", b"[kN]"])
        )
        cut = data.draw(st.integers(0, 3))
        raw[at : at + cut] = piece
    try:
        result = loads_catalogue_csv(bytes(raw), "m.csv")
    except InputError as exc:
        assert all(str(p) for p in exc.problems)
        return
    assert loads_catalogue(result.toml).mount


_PIECES = [*';,\t\n"# 0123456789.eE-+ABkNm/[]()%', "Type", "Kz", "kN/mm", "Rated load", "Max deflection", "\r\n"]


@settings(max_examples=200, deadline=None)
@given(pieces=st.lists(st.sampled_from(_PIECES), max_size=120))
def test_any_text_is_a_catalogue_or_an_input_error(pieces: list[str]) -> None:
    try:
        loads_catalogue_csv("".join(pieces).encode(), "t.csv")
    except InputError:
        pass
