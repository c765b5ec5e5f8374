"""The plain console writes exactly what rich writes, without importing rich.

Off a terminal the text reports are laid out by :mod:`dgvib.report.plain`, not rich (rich's
import and layout cost more than the analysis). Every property here compares the two paths
byte for byte: random tables and markup strings at random widths, and the real reports of
``check``, ``sweep`` and ``select`` at 60 to 400 columns. The rich path is the console rich
builds when the plain one is refused (``_plain_ok`` false), as the reports built it before.
"""

from __future__ import annotations

import io
import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rich.markup import MarkupError
from rich.markup import escape as rich_escape
from rich.markup import render as rich_render
from typer.testing import CliRunner

from dgvib.report import console as report_console
from dgvib.report.console import RichConsole, _Unforged, add_row, literal
from dgvib.report.plain import PlainConsole, Table, escape, narrow, plain_markup

ROOT = Path(__file__).resolve().parent.parent
CONFIGS = ROOT / "configs"
CATALOGUE = CONFIGS / "catalogues" / "illustrative-conical.toml"
WIDTHS = (60, 80, 120, 400)


# ------------------------------------------------------------------------------ both paths


def rich_console(file: io.StringIO, width: int) -> RichConsole:
    return RichConsole(_Unforged(file), color=False, width=width)


def plain_console(file: io.StringIO, width: int) -> PlainConsole:
    stream = _Unforged(file)
    return PlainConsole(stream, width, lambda: RichConsole(stream, color=False, width=width))  # type: ignore[arg-type]


def printed(make: Callable[[io.StringIO, int], Any], width: int, *objects: Any, **options: Any) -> str:
    """What one print writes, or the name of the error it raises."""
    out = io.StringIO()
    try:
        make(out, width).print(*objects, **options)
    except (MarkupError, TypeError, ValueError) as error:
        return f"raised {type(error).__name__}"
    return out.getvalue()


@pytest.fixture
def rich_only(monkeypatch: pytest.MonkeyPatch) -> Callable[[Callable[[], str]], str]:
    """Run a rendering with every console a rich one (the plain console refused)."""

    def run(render: Callable[[], str]) -> str:
        with monkeypatch.context() as m:
            m.setattr(report_console, "_plain_ok", lambda stream: False)
            return render()

    return run


# ------------------------------------------------------------------------ markup and escape

#: Characters of report cells: words, numbers, units, and what markup and escapes are made of.
ALPHABET = "abcxyzABC0123456789 -+%./±–²[]\\"
markup_text = st.text(alphabet=ALPHABET + "/=@#:", max_size=40)


@settings(max_examples=500)
@given(st.text(max_size=60))
def test_escape_is_richs(text: str) -> None:
    assert escape(text) == rich_escape(text)


@settings(max_examples=300)
@given(st.text(max_size=60))
def test_literal_prints_the_text_as_shown(text: str) -> None:
    from dgvib.inert import shown

    assert literal(text) == rich_escape(shown(text))


@settings(max_examples=800)
@given(
    st.lists(
        st.one_of(markup_text, st.sampled_from(["[bold]", "[/]", "[/bold]", "[bold green]", "\\[b]", "\\\\[b]"])),
        max_size=6,
    ).map("".join)
)
def test_plain_markup_is_richs_text(markup: str) -> None:
    """Where the plain reading gives a text, rich reads the same text without error."""
    text = plain_markup(markup)
    if text is not None:
        assert rich_render(markup, emoji=False).plain == text


def test_markup_corners() -> None:
    assert plain_markup("no tag \\ here\\") == "no tag \\ here\\"  # rich's fast path: backslashes stay
    assert plain_markup("a\\[1] [bold]b[/]") == "a[1] b"
    assert plain_markup("\\\\[bold]x[/]") == "\\x"
    assert plain_markup("[/]") is None  # rich raises MarkupError: printed by rich
    assert plain_markup("[bold]x[/italic]") is None
    assert plain_markup("[@click]x[/]") is None
    assert plain_markup(literal("[bold]x[/] \\")) == "[bold]x[/] \\\\"


# -------------------------------------------------------------------------- character widths


def test_narrow_characters_are_one_cell_in_every_unicode_table() -> None:
    """Every character the plain layout takes is one cell wide for rich, whatever UNICODE_VERSION says."""
    pytest.importorskip("rich._unicode_data", reason="rich 15's width tables")
    from rich._unicode_data import load
    from rich._unicode_data._versions import VERSIONS
    from rich.cells import get_character_cell_size

    taken = [chr(c) for c in range(0x110000) if narrow(chr(c))]
    assert len(taken) > 8000 and set("µ²±–Σ×·─°…é") <= set(taken)
    for version in VERSIONS:
        load(version)
        wrong = [hex(ord(ch)) for ch in taken if get_character_cell_size(ch, version) != 1]
        assert not wrong, (version, wrong[:20])


def test_not_narrow() -> None:
    for text in ("a\tb", "a\nb", "機", "e\u0301", "🙂", "\u200b", "\u1160", "\x1b"):
        assert not narrow(text), text
    assert narrow("Σ|F| N ± 2.5 m/s² – µm ─ °C")


# -------------------------------------------------------------------------- random tables

#: Words of cells the plain console lays out: text, numbers, long words, styles, names from a file.
plain_words = st.one_of(
    st.text(alphabet=ALPHABET, min_size=0, max_size=14),
    st.text(alphabet="abcdefghij", min_size=13, max_size=45),  # longer than WORD
    st.sampled_from(["[bold green]pass[/]", "[bold red]FAIL[/]", "[bold]x[/bold]", "+12%", "±15%", "–", "S101"]),
    st.text(alphabet=ALPHABET + "µΣ|×·°", max_size=20).map(literal),
)
#: Words only rich lays out: wide, combining and control characters, emoji codes, any text.
rich_words = st.one_of(
    st.sampled_from(["機械 mount", "e\u0301", "🙂 ok", ":smile: x", "a:b:c"]),
    st.text(max_size=20).map(literal),
)


def cells(words: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
    return st.lists(words, min_size=0, max_size=4).map(" ".join)


names = st.lists(st.text(alphabet="abcdefgh xyz%/²µ", min_size=1, max_size=12), min_size=1, max_size=3).map(" ".join)


@st.composite
def tables(draw: st.DrawFn) -> tuple[Any, ...]:
    """(title, columns, word columns, rows); one table in five may hold words only rich lays out."""
    words = st.one_of(plain_words, rich_words) if draw(st.integers(0, 4)) == 0 else plain_words
    count = draw(st.integers(1, 8))
    columns = [(draw(names), draw(st.sampled_from(["left", "right"]))) for _ in range(count)]
    text = {name for name, _ in columns if draw(st.booleans())}
    title = draw(st.one_of(st.none(), st.lists(words, max_size=3).map(" ".join)))
    rows = [
        (draw(st.booleans()), [draw(cells(words)) for _ in range(draw(st.integers(0, count)))])
        for _ in range(draw(st.integers(0, 6)))
    ]
    return title, columns, text, rows


def build(title: str | None, columns: Any, text: Any, rows: Any) -> Table | str:
    """The record, with rows from add_row (whole) or Table.add_row; the error name if add_row raises."""
    record = report_console.table(title, columns, text=text)
    for whole, row in rows:
        try:
            if whole:
                add_row(record, *row)
            else:
                record.add_row(*row)
        except MarkupError:
            return "raised MarkupError"
    return record


@settings(max_examples=600, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tables(), st.integers(20, 200))
def test_a_random_table_is_laid_out_as_rich_does(spec: tuple[Any, ...], width: int) -> None:
    plain, rich = build(*spec), build(*spec)
    if isinstance(plain, str):
        assert plain == rich
        return
    assert printed(plain_console, width, plain) == printed(rich_console, width, rich)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.one_of(markup_text, cells(plain_words)), max_size=3), st.integers(20, 200), st.booleans())
def test_printed_strings_are_richs(strings: list[str], width: int, markup: bool) -> None:
    options = {} if markup else {"markup": False}
    assert printed(plain_console, width, *strings, **options) == printed(rich_console, width, *strings, **options)


@settings(max_examples=200, deadline=None)
@given(st.text(max_size=30), st.integers(20, 120))
def test_any_printed_text_is_richs(text: str, width: int) -> None:
    """Control characters, wide and combining ones: the plain console prints them as rich does (or lets rich)."""
    assert printed(plain_console, width, text, markup=False) == printed(rich_console, width, text, markup=False)
    assert printed(plain_console, width, literal(text)) == printed(rich_console, width, literal(text))


def test_a_table_and_strings_in_one_print() -> None:
    record = report_console.table("T", [("name", "left"), ("Hz", "right")], text=("name",))
    add_row(record, "a long name of a mount", "12.50")
    for width in (20, 80):
        assert printed(plain_console, width, "before", record, "after", sep="|") == printed(
            rich_console, width, "before", record, "after", sep="|"
        )
        assert printed(plain_console, width) == printed(rich_console, width) == "\n"


def test_narrow_tables_keep_numbers_whole() -> None:
    """At a width the numbers alone exceed, rich widens the table rather than cut a number: so does plain."""
    record = report_console.table(None, [(f"c{i}", "right") for i in range(8)], text=())
    add_row(record, *(f"{1234.5678 * i:.4f}" for i in range(8)))
    record.add_row(*(f"{1234.5678 * i:.4f}" for i in range(8)))  # a raw row may wrap
    for width in range(1, 90, 7):
        assert printed(plain_console, width, record) == printed(rich_console, width, record), width


# ----------------------------------------------------------------------------- real reports


def check_outcomes() -> list[Any]:
    from dgvib.io.discover import Target
    from dgvib.workflow import evaluate

    return [evaluate(Target(str(path))) for path in sorted(CONFIGS.glob("*.toml"))]


@pytest.fixture(scope="module")
def outcomes() -> list[Any]:
    found = check_outcomes()
    assert sum(o.result is not None for o in found) >= 5
    return found


@pytest.mark.parametrize("width", WIDTHS)
def test_check_reports(outcomes: list[Any], width: int, rich_only: Callable[[Callable[[], str]], str]) -> None:
    from dgvib.report import text

    def render(chosen: list[Any]) -> Callable[[], str]:
        def run() -> str:
            out = io.StringIO()
            text.render(chosen, out, color=False, width=width)
            return out.getvalue()

        return run

    for o in outcomes:
        plain = render([o])()
        assert plain == rich_only(render([o])), o.file
        assert "─" in plain and "[bold" not in plain
    assert render(outcomes)() == rich_only(render(outcomes))


def test_check_report_at_the_width_of_columns(
    outcomes: list[Any], monkeypatch: pytest.MonkeyPatch, rich_only: Callable[[Callable[[], str]], str]
) -> None:
    from dgvib.report import text

    def run() -> str:
        out = io.StringIO()
        text.render(outcomes[:2], out, color=False)
        return out.getvalue()

    for columns in ("20", "57", "1000", "19", "x"):
        monkeypatch.setenv("COLUMNS", columns)
        assert run() == rich_only(run), columns


@pytest.mark.parametrize("width", WIDTHS)
def test_sweep_report(width: int, rich_only: Callable[[Callable[[], str]], str]) -> None:
    from dgvib.analysis.runup import sweep
    from dgvib.report import runup_tables
    from dgvib.workflow import load_machine

    s = sweep(load_machine(CONFIGS / "genset-9l-720.toml"), points=7)

    def run() -> str:
        out = io.StringIO()
        runup_tables.render_text(s, out, color=False, width=width)
        return out.getvalue()

    assert run() == rich_only(run)


def test_select_report(monkeypatch: pytest.MonkeyPatch, rich_only: Callable[[Callable[[], str]], str]) -> None:
    from dgvib.cli import app
    from dgvib.report import selection_tables

    reports: list[Any] = []
    monkeypatch.setattr(selection_tables, "render_text", lambda rep, *a, **k: reports.append(rep))
    args = ["select", str(CONFIGS / "genset-9l-720-select.toml"), "--catalogue", str(CATALOGUE)]
    result = CliRunner().invoke(app, [*args, "--top", "5", "--jobs", "1"], env={"NO_COLOR": "1"})
    assert result.exit_code in (0, 1), result.output
    monkeypatch.undo()
    (rep,) = reports
    for width in WIDTHS:
        monkeypatch.setenv("COLUMNS", str(width))

        def run() -> str:
            out = io.StringIO()
            selection_tables.render_text(rep, out, color=False)
            return out.getvalue()

        assert run() == rich_only(run), width


def test_colour_still_goes_through_rich() -> None:
    from dgvib.report import text

    out = io.StringIO()
    text.render(check_outcomes()[:1], out, color=True, width=100)
    assert "\x1b[" in out.getvalue() and "─" in out.getvalue()


def test_a_cjk_name_in_a_table_is_laid_out_by_rich(rich_only: Callable[[Callable[[], str]], str]) -> None:
    record = report_console.table("Mounts", [("mount", "left"), ("x m", "right")], text=("mount",))
    add_row(record, literal("前 mount 機械 [bold]"), "1.000")
    add_row(record, literal("aft"), "9.000")
    for width in (20, 40):
        out = printed(plain_console, width, record)
        assert out == printed(rich_console, width, record) and "前" in out


# ------------------------------------------------------------------------------ no rich


def test_the_plain_report_does_not_import_rich() -> None:
    code = (
        "import io, sys\n"
        "from dgvib.io.discover import Target\n"
        "from dgvib.workflow import evaluate\n"
        "from dgvib.report import text\n"
        f"o = evaluate(Target({str(CONFIGS / 'genset-9l-720.toml')!r}))\n"
        "out = io.StringIO()\n"
        "text.render([o], out, color=False)\n"
        "assert out.getvalue().count(chr(10)) > 100\n"
        "print(sorted(m for m in sys.modules if m == 'rich' or m.startswith('rich.')))\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "COLUMNS"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env).stdout
    assert out.strip() == "[]"


def test_the_check_command_in_a_pipe_does_not_import_rich() -> None:
    code = (
        "import sys\nfrom dgvib.cli import app\n"
        f"try:\n    app(['check', {str(CONFIGS / 'genset-9l-720.toml')!r}])\nexcept SystemExit:\n    pass\n"
        "print([m for m in sys.modules if m == 'rich' or m.startswith('rich.')], file=sys.stderr)"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("FORCE_COLOR", "COLUMNS")}
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert "PASS" in run.stdout or "FAIL" in run.stdout
    assert run.stderr.strip().splitlines()[-1] == "[]"
