"""Every output is inert: hostile names and file names cannot forge, hide, inject or crash anything.

The gate runs on files from untrusted pull requests. Names (machine, mounts, lumped
masses, excitations, mount types, groups), waiver reasons and sign-offs, unknown keys,
quoted values and file names (with a newline, or bytes that are not UTF-8) are driven
through every command and every format it offers, in and out of CI. Whatever they
hold, the outputs keep their shape: text and logs carry no raw control, bidi or
surrogate character and no line that forges a workflow command; JSON and SARIF parse
and are strict UTF-8; JUnit parses as XML; HTML runs no script; a CSV cell never starts
a formula; Markdown mentions no one and links nowhere; rich markup and mathtext in a
name are printed as they are. And never an internal error.
"""

from __future__ import annotations

import copy
import csv
import io
import json
import os
import re
import subprocess
import sys
import tomllib
import unicodedata
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import pytest
import tomli_w
from hypothesis import given
from hypothesis import strategies as st
from typer.testing import CliRunner

from dgvib.cli import app
from dgvib.inert import shown, spreadsheet, unicode, unicode_data
from dgvib.report import github, markdown, sarif

ROOT = Path(__file__).resolve().parent.parent
CONFIGS = ROOT / "configs"
PASSING = CONFIGS / "genset-9l-720.toml"
SELECT = CONFIGS / "genset-9l-720-select.toml"
CATALOGUE = CONFIGS / "catalogues" / "illustrative-conical.toml"
SURVEY = CONFIGS / "measurements" / "paper-720rpm.csv"

# ---------------------------------------------------------------- the hostile corpus

#: Pairs of payloads; each field of a machine file gets one pair (rotated over the files),
#: so every payload reaches every kind of name.
PAYLOADS: tuple[str, ...] = (
    # Workflow commands: at the start of a line (a name that starts one, or wrapped onto one),
    # after a newline, and the legacy form that a runner reads anywhere in a line.
    "::error file=a::forged ::add-mask::secret x\n::error file=a,line=1::forged\r\n::warning::w ##[error]legacy",
    # Terminal: clear screen, OSC 8 hyperlink, hidden text, C1 CSI, DEL, NUL, BEL.
    "\x1b[2J\x1b]8;;http://evil\x1b\\link\x1b]8;;\x1b\\ \x1b[8mhidden\x1b[0m \x9b31m\x7f\x00\x07",
    # Bidi overrides and isolates, zero-width characters, line/paragraph separators, NEL.
    "\u202eevil\u202c \u2066iso\u2069 \u200b\ufeff ls\u2028ps\u2029 nel\x85",
    # mathtext, rich markup, XML terminators.
    "$\\frac{a}{b}$ $\\frac{$ [bold red]x[/] [link=http://evil]l[/link] ]]></testcase><x>",
    # HTML and a spreadsheet formula.
    '<script>alert(1)</script><img src=x onerror=alert(2)> =HYPERLINK("http://evil","x")',
    # Markdown: a mention, links, an image, a table, an autolink, markup, an entity.
    "@octocat [x](http://evil) | a | ![i](http://e/i.png) www.evil.com *b* `c` &amp;",
)
PAIRS = tuple(f"{PAYLOADS[2 * i]} {PAYLOADS[2 * i + 1]}" for i in range(len(PAYLOADS) // 2))
#: Names that start a spreadsheet formula (for the CSV columns that begin with a name).
FORMULAS = ('=HYPERLINK("http://evil","x")', "+1+2 grp", "-3+4 grp", "@SUM(1) grp")
#: What a forged workflow command looks like at the start of a line.
FORGED = re.compile(r"^\s*::(?:add-mask|error file=a|warning::w|stop-commands)|##\[(?:error|add-mask)", re.M)
#: The commands dgvib emits: the property values and the message escaped (no raw ``::`` in properties).
COMMAND = re.compile(r"^::(?:error|warning|notice)(?: [a-z]+=[^:,]*(?:,[a-z]+=[^:,]*)*)?::")
#: Characters a text output must not hold raw (its own newlines aside).
BANNED = frozenset(("Cc", "Cf", "Cs", "Zl", "Zp", "Co", "Cn"))
DATE_OK, DATE_OLD = "2999-12-31", "2001-01-31"


def pair(file: int, field: int) -> str:
    return PAIRS[(file + field) % len(PAIRS)]


def hostile_machine(k: int) -> dict[str, Any]:
    """genset-9l-720 with payload ``k`` in every name, two failing checks against hostile excitations,
    one waived (and one waiver expired) with hostile sign-offs, and a plausibility warning."""
    doc = tomllib.loads(PASSING.read_text(encoding="utf-8"))
    doc["machine"]["name"] = pair(k, 0)
    doc["machine"]["description"] = pair(k, 1)
    for j, mass in enumerate(doc["frame"]["masses"]):
        mass["name"] = f"{pair(k, 2 + j)} m{j}"
    for j, mount in enumerate(doc["mounts"][:4]):
        mount["name"] = f"{pair(k, j)} M{j + 1}"
    doc["mounts"][0]["loss_factor"] = 1.5  # W107: a plausibility warning on a hostile mount
    near_bending, near_rigid = f"{pair(k, 1)} e33", f"{pair(k, 2)} e4"
    for j, exc in enumerate(doc["excitations"]):
        exc["name"] = f"{pair(k, j)} x{j}"
    doc["excitations"] += [{"name": near_bending, "frequency": 33.0}, {"name": near_rigid, "frequency": 4.1}]
    doc["waivers"] = [
        waiver("S101", pair(k, 0), pair(k, 1), DATE_OK, near_bending),
        waiver("S102", pair(k, 2), pair(k, 0), DATE_OLD, near_rigid),
    ]
    return doc


def waiver(code: str, reason: str, approved_by: str, expires: str, excitation: str) -> dict[str, Any]:
    import datetime as dt

    return {
        "code": code,
        "reason": reason,
        "approved_by": approved_by,
        "expires": dt.date.fromisoformat(expires),
        "excitation": excitation,
    }


def write_toml(path: Path | bytes, doc: dict[str, Any], extra: str = "") -> None:
    text = tomli_w.dumps(doc) + extra
    assert tomllib.loads(text) is not None  # TOML holds every payload (escaped)
    with open(path, "wb") as fh:
        fh.write(text.encode("utf-8"))


def toml_key(text: str) -> str:
    """A quoted TOML key holding any text: control characters as \\uXXXX escapes."""
    body = "".join(c if c.isascii() and c.isprintable() and c not in '"\\' else f"\\u{ord(c):04x}" for c in text)
    return f'"{body}"'


#: A file that cannot be evaluated: an unknown key and a value of the wrong type, both echoed.
BROKEN_KEYS = (
    f"\n[model]\n{toml_key(PAYLOADS[1] + ' ' + PAYLOADS[0])} = 1\n"
    f"{toml_key(PAYLOADS[2] + ' ' + PAYLOADS[3])} = 2\n{toml_key(PAYLOADS[5])} = 3\n"
)


@pytest.fixture(scope="module")
def hostile(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Hostile files: machines (one folder), a broken machine, a select problem and catalogue."""
    base = tmp_path_factory.mktemp("hostile")
    machines = base / "machines"
    machines.mkdir()
    for k in range(len(PAIRS)):
        write_toml(machines / f"hostile-{k}.toml", hostile_machine(k))
    broken = copy.deepcopy(hostile_machine(0))
    broken["mounts"][1]["count"] = PAYLOADS[1] + PAYLOADS[0]  # a wrong type: its value is quoted
    write_toml(machines / "broken.toml", broken, BROKEN_KEYS)
    # A hidden folder with a hostile name: `check -v` names what the search skipped.
    hidden = machines / f".hidden {PAYLOADS[1]} {PAYLOADS[2]}".replace("\x00", "").replace("/", "")
    hidden.mkdir()
    write_toml(hidden / "skipped.toml", hostile_machine(1))
    return {
        "machines": machines,
        "one": machines / "hostile-0.toml",
        "two": machines / "hostile-1.toml",
        "broken": machines / "broken.toml",
        **select_files(base),
    }


def select_files(base: Path) -> dict[str, Path]:
    """The selection example with hostile group names and a catalogue of hostile mount types."""
    doc = tomllib.loads(SELECT.read_text(encoding="utf-8"))
    doc["machine"]["name"] = PAIRS[0]
    groups = {"free end": FORMULAS[0], "engine": FORMULAS[1], "generator": FORMULAS[2] + " " + PAIRS[1]}
    for mount in doc["mounts"]:
        mount["group"] = groups[mount["group"]]
    for group in doc["select"]["group"]:
        group["name"] = groups[group["name"]]
    write_toml(base / "select.toml", doc)
    cat = tomllib.loads(CATALOGUE.read_text(encoding="utf-8"))
    cat["catalogue"]["name"] = PAIRS[2]
    names = [FORMULAS[3], *PAIRS, *FORMULAS[:3]]
    cat["mount"] = [dict(m, name=f"{names[i]} t{i}") for i, m in enumerate(cat["mount"][: len(names)])]
    write_toml(base / "catalogue.toml", cat)
    return {"select": base / "select.toml", "catalogue": base / "catalogue.toml"}


# ---------------------------------------------------------------- what inert means


def assert_inert_text(text: str, what: str) -> None:
    """No raw control, format, bidi, separator or surrogate character (the output's own newlines
    aside), no forged workflow command, and no internal error."""
    raw = {f"U+{ord(c):04X}" for c in text if c != "\n" and unicodedata.category(c) in BANNED}
    assert not raw, f"{what}: raw {sorted(raw)} in {text[:2000]!r}"
    assert not FORGED.search(text), f"{what}: a forged workflow command: {text[:2000]!r}"
    assert_no_bug(text, what)


def assert_no_bug(text: str, what: str) -> None:
    assert "E900" not in text and "internal error" not in text and "Traceback" not in text, f"{what}: {text!r}"


def strict_utf8(data: bytes, what: str) -> str:
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:  # pragma: no cover - the failure is the message
        raise AssertionError(f"{what}: not UTF-8: {exc}") from None


def assert_json(text: str, what: str, *, lines: bool = False) -> list[Any]:
    """Parses (each line, for JSON lines), and encodes back as strict UTF-8 (no lone surrogate)."""
    assert "##[" not in text, f"{what}: a legacy workflow command"  # written ##\u005b: the same text
    docs = [json.loads(line) for line in text.splitlines()] if lines else [json.loads(text)]
    for doc in docs:
        json.dumps(doc, ensure_ascii=False).encode("utf-8")  # raises on a lone surrogate
    assert docs, what
    return docs


def assert_csv(text: str, what: str) -> None:
    """No cell starts a formula unless it is a number (``-1.5e-05``)."""
    assert_inert_text(text, what)
    rows = [row for row in csv.reader(io.StringIO(text)) if row and not row[0].startswith("# ")]
    assert len(rows) > 1, what
    for row in rows:
        for cell in row:
            if cell[:1] in ("=", "+", "-", "@", "\t", "\r"):
                try:
                    float(cell)
                except ValueError:
                    raise AssertionError(f"{what}: a formula cell {cell!r}") from None


def assert_markdown(text: str, what: str) -> None:
    """No mention, link, image, HTML or autolink outside code spans (where all text is literal)."""
    assert_inert_text(text, what)
    prose = re.sub(r"`[^`\n]*`", "", text)
    assert not re.search(r"@[A-Za-z0-9]", prose), f"{what}: an @mention"
    assert not re.search(r"(?<!\\)\]\(|(?<!\\)<[a-z]", prose), f"{what}: a link or HTML"
    assert "http://" not in prose and "www.evil" not in prose, f"{what}: an autolink"


def assert_github(text: str, what: str) -> None:
    assert_inert_text(text, what)
    for line in text.splitlines():
        # Each line is one command of dgvib's own; a name's "::add-mask::" is inside its message.
        assert COMMAND.match(line), f"{what}: not a command dgvib emits: {line!r}"


def assert_junit(text: str, what: str) -> None:
    root = ET.fromstring(text.encode("utf-8"))
    assert root.tag == "testsuites", what
    assert_inert_text(text, what)
    assert "<x>" not in text and "<script" not in text, what


def assert_html(text: str, what: str) -> None:
    assert_inert_text(text, what)
    assert "\x00" not in text and not re.search(r"<\s*(script|img)\b", text, re.I), f"{what}: markup from a name"


# ---------------------------------------------------------------- running the CLI


def run(*args: Any, env: dict[str, str] | None = None, codes: tuple[int, ...] = (0, 1, 2)) -> Any:
    """The command in-process: an allowed exit status, no exception, strict UTF-8, no bug, stderr inert."""
    environment = {"NO_COLOR": "1", "GITHUB_ACTIONS": "", "CI": "", "COLUMNS": "80", **(env or {})}
    result = CliRunner().invoke(app, [os.fspath(a) if isinstance(a, Path) else str(a) for a in args], env=environment)
    what = " ".join(map(str, args[:2]))
    assert result.exception is None or isinstance(result.exception, SystemExit), f"{what}: {result.exception!r}"
    assert result.exit_code in codes, f"{what}: exit {result.exit_code}: {result.stderr}"
    strict_utf8(result.stdout_bytes, what)
    assert_inert_text(strict_utf8(result.stderr_bytes, what), f"{what} (stderr)")
    return result


CHECK_FORMATS = ("text", "json", "json-lines", "junit", "github", "sarif", "markdown")


def assert_format(fmt: str, text: str, what: str) -> None:
    """The inertness of one output, by its format."""
    if fmt in ("json", "sarif"):
        (doc,) = assert_json(text, what)
        if fmt == "sarif":
            uris = [
                loc["physicalLocation"]["artifactLocation"]["uri"]
                for r in doc["runs"][0]["results"]
                for loc in r["locations"]
            ]
            assert uris and all(u.isascii() and u.isprintable() and " " not in u for u in uris), uris
    elif fmt == "json-lines":
        assert_json(text, what, lines=True)
    elif fmt == "junit":
        assert_junit(text, what)
    elif fmt == "github":
        assert_github(text, what)
    elif fmt == "markdown":
        assert_markdown(text, what)
    elif fmt == "csv":
        assert_csv(text, what)
    else:
        assert_inert_text(text, what)


@pytest.mark.parametrize("ci", [False, True], ids=["local", "ci"])
@pytest.mark.parametrize("fmt", CHECK_FORMATS)
def test_check_every_format(hostile: dict[str, Path], fmt: str, ci: bool) -> None:
    env = {"CI": "true"} if ci else {}
    result = run("check", hostile["machines"], "--format", fmt, "--jobs", "1", env=env)
    assert result.exit_code in (1, 2)  # failing checks, and a file that cannot be evaluated
    assert_format(fmt, result.stdout, f"check --format {fmt}")
    if fmt == "text" and not ci:  # the full report: rich markup in a name is printed as it is
        assert "[bold red]x[/]" in result.stdout and "[link=http://evil]l[/link]" in result.stdout
        assert "::error file=a" in result.stdout  # the name is there, escaped: "x\n::error file=a…"
    if fmt == "json":  # JSON keeps the real names, with JSON's own escaping
        (doc,) = assert_json(result.stdout, fmt)
        assert PAIRS[0] in {r["machine"] for r in doc["results"]}


@pytest.mark.parametrize("args", [("-q",), ("--verbose",), ("--show-settings",)], ids=lambda a: a[0])
def test_check_quiet_verbose_and_settings(hostile: dict[str, Path], args: tuple[str, ...]) -> None:
    result = run("check", hostile["machines"], *args, "--jobs", "1")
    assert_inert_text(result.stdout, f"check {args[0]}")
    if args[0] == "--verbose":
        assert "skipped" in result.stderr and ".hidden" in result.stderr


def test_check_text_report_written_to_a_file(hostile: dict[str, Path], tmp_path: Path) -> None:
    for quiet in ((), ("-q",)):
        out = tmp_path / f"report{len(quiet)}.txt"
        run("check", hostile["machines"], "--output", out, "--jobs", "1", *quiet)
        assert_inert_text(strict_utf8(out.read_bytes(), "report"), f"check --output {quiet}")


def test_check_in_colour_writes_only_its_own_escapes(hostile: dict[str, Path]) -> None:
    result = run("check", hostile["one"], env={"FORCE_COLOR": "1", "NO_COLOR": ""})
    assert "\x1b[" in result.stdout  # rich's own styles
    text = re.sub(r"\x1b\[[0-9;]*m", "", result.stdout)  # rich's SGR sequences, and nothing else
    assert_inert_text(text, "check in colour")


def test_a_long_name_keeps_every_column_at_80(tmp_path: Path) -> None:
    """A 120-character name (one word, or many) wraps in its column: the numbers, code and status stay."""
    doc = tomllib.loads(PASSING.read_text(encoding="utf-8"))
    word, words = "firing-order-" + "x" * 107, ("very long mount name " * 6).strip()
    doc["excitations"][2]["name"], doc["mounts"][0]["name"] = word, words
    write_toml(tmp_path / "long.toml", doc)
    for env in ({"COLUMNS": "80"}, {"COLUMNS": ""}):  # a CI log's width, and a pipe's default
        lines = run("check", tmp_path / "long.toml", env=env, codes=(0,)).stdout.splitlines()
        # the further-excitations table; the forced response in space lists the firing torque later
        excitation = next(line for line in lines if line.startswith(word[:12]))
        assert re.search(r"54\.00 .* 73\.07 .* \+35% +S311 +pass", excitation), excitation
        (mount,) = [line for line in lines if line.startswith("very long") and "0.400" in line]
        assert re.search(r"0\.400 +2 +2\.6 +\d+\.\d+$", mount.rstrip()), mount


@pytest.mark.parametrize("fmt", ["text", "json", "github"])
def test_validate(hostile: dict[str, Path], fmt: str) -> None:
    for quiet in ((), ("-q",)):
        result = run("validate", hostile["machines"], "--format", fmt, *quiet, codes=(2,))
        assert_format(fmt, result.stdout, f"validate --format {fmt}")


@pytest.mark.parametrize("fmt", ["text", "json", "csv"])
def test_sweep(hostile: dict[str, Path], fmt: str) -> None:
    result = run("sweep", hostile["one"], "--points", "9", "--format", fmt)
    assert_format(fmt, result.stdout, f"sweep --format {fmt}")


def test_sweep_of_a_broken_file(hostile: dict[str, Path]) -> None:
    result = run("sweep", hostile["broken"], codes=(2,))
    assert "dgvib:" in result.stderr


@pytest.mark.parametrize("fmt", ["text", "json", "csv"])
def test_select(hostile: dict[str, Path], fmt: str, tmp_path: Path) -> None:
    out = tmp_path / "best.toml"
    args = ("select", hostile["select"], "-c", hostile["catalogue"], "--top", "3", "--jobs", "1", "--format", fmt)
    result = run(*args, "--write", out)
    assert_format(fmt, result.stdout, f"select --format {fmt}")
    if fmt == "csv":  # the names that start a formula are there, neutralised
        assert "'=HYPERLINK" in result.stdout or "'@SUM" in result.stdout
    if out.exists():  # the machine file written keeps the real names (TOML escapes them)
        assert tomllib.loads(out.read_text(encoding="utf-8"))["machine"]["name"] == PAIRS[0]


@pytest.mark.parametrize("fmt", ["text", "json", "csv"])
def test_decompose(hostile: dict[str, Path], fmt: str) -> None:
    result = run("decompose", SURVEY, "--machine", hostile["one"], "--format", fmt)
    assert_format(fmt, result.stdout, f"decompose --format {fmt}")


@pytest.mark.parametrize("fmt", ["text", "json"])
def test_calibrate(hostile: dict[str, Path], fmt: str, tmp_path: Path) -> None:
    result = run(
        "calibrate", hostile["one"], "--frequencies", "4.0,4.1", "--format", fmt, "--write", tmp_path / "c.toml"
    )
    assert_format(fmt, result.stdout, f"calibrate --format {fmt}")


# ---------------------------------------------------------------- pictures and the HTML report


def test_plot_draws_mathtext_and_markup_as_text(hostile: dict[str, Path], tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    out = tmp_path / "all.svg"
    run("plot", hostile["one"], "--out", out, codes=(0,))
    svg = strict_utf8(out.read_bytes(), "plot")
    ET.fromstring(svg.encode("utf-8"))  # well-formed: no NUL or control character from a name
    assert_inert_text(svg, "plot")


def test_report_html(hostile: dict[str, Path], tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    out = tmp_path / "review.html"
    run("report", hostile["two"], "--out", out, codes=(0,))
    page = strict_utf8(out.read_bytes(), "report")
    assert_html(page, "report")
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in page  # the name, as text


def test_decompose_plot(hostile: dict[str, Path], tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    out = tmp_path / f"shape {PAYLOADS[3][:14]}.svg".replace("/", "")
    run("decompose", SURVEY, "--machine", hostile["one"], "--plot", out, codes=(0,))
    ET.fromstring(out.read_bytes())


# ---------------------------------------------------------------- file names: newline, ESC, not UTF-8


@pytest.fixture(scope="module")
def odd_names(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder of hostile machines whose NAMES are hostile too: a newline that starts a workflow
    command, an ESC sequence, a bidi override, and a byte that is not UTF-8."""
    folder = tmp_path_factory.mktemp("names")
    raw = os.fsencode(folder)
    names = [
        b"bad\xff\xfe.toml",
        b"evil\n::error file=x,line=1::forged\n::add-mask::secret.toml",
        b"esc\x1b[2J\x1b]8;;http:evil\x1b\\.toml",
        "bidi\u202eLMTH.toml".encode(),
        b"=HYPERLINK(x) @octocat [a](http:evil).toml",
    ]
    for k, name in enumerate(names):
        write_toml(os.path.join(raw, name), hostile_machine(k % len(PAIRS)))
    write_toml(os.path.join(raw, b"broken\xff\n::error::x.toml"), hostile_machine(0), BROKEN_KEYS)
    return folder


def cli(*args: str | bytes | Path, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[bytes]:
    """``python -m dgvib`` in a subprocess: real stdio, the real ``main()``."""
    environment = {**os.environ, "NO_COLOR": "1", "GITHUB_ACTIONS": "", "CI": "true", **(env or {})}
    environment.pop("DGVIB_DEBUG", None)
    argv = [sys.executable, "-m", "dgvib", *(os.fsencode(a) if not isinstance(a, bytes) else a for a in args)]
    proc = subprocess.run(argv, capture_output=True, env=environment, timeout=300)
    assert proc.returncode in (0, 1, 2), proc.stderr
    assert_inert_text(strict_utf8(proc.stderr, "stderr"), f"{args[:2]} (stderr)")
    return proc


@pytest.mark.parametrize("fmt", [*CHECK_FORMATS, "quiet"])
def test_check_hostile_file_names(odd_names: Path, fmt: str) -> None:
    args = ("-q",) if fmt == "quiet" else ("--format", fmt, "--verbose")
    proc = cli("check", odd_names, "--jobs", "1", *args)
    text = strict_utf8(proc.stdout, fmt)
    assert_format("text" if fmt == "quiet" else fmt, text, f"check --format {fmt} (file names)")
    if fmt == "json":
        (doc,) = assert_json(text, fmt)
        files = {r["file"] for r in doc["results"]}
        assert any("\\udcff" in f for f in files)  # the byte that is not UTF-8, as an escape
        assert any("\n::error file=x" in f for f in files)  # JSON keeps the real name, escaped by JSON
    if fmt == "sarif":
        assert "%FF%FE.toml" in text  # percent-encoded from the name's own bytes


@pytest.mark.parametrize("fmt", ["text", "json", "github"])
def test_validate_hostile_file_names(odd_names: Path, fmt: str) -> None:
    proc = cli("validate", odd_names, "--format", fmt)
    assert proc.returncode == 2
    assert_format(fmt, strict_utf8(proc.stdout, fmt), f"validate --format {fmt} (file names)")


def test_named_file_that_is_not_utf8(odd_names: Path) -> None:
    path = os.path.join(os.fsencode(odd_names), b"bad\xff\xfe.toml")
    for args in (("check", path), ("sweep", path, "--points", "5", "--format", "csv"), ("check", path + b".missing")):
        proc = cli(*args)
        assert_inert_text(strict_utf8(proc.stdout, "stdout"), f"{args[0]} (a name not UTF-8)")


def test_init_refuses_a_schema_line_break(tmp_path: Path) -> None:
    result = run("init", tmp_path / "m.toml", "--schema", "a\nb", codes=(2,))
    assert "schema" in result.stderr and not (tmp_path / "m.toml").exists()
    result = run("init", tmp_path / "n.toml", "--name", "x" * 201, codes=(2,))
    assert "name" in result.stderr
    result = run("init", tmp_path / f"{PAYLOADS[1][:8]}.toml", "--name", PAIRS[0], codes=(0,))
    written = next(tmp_path.glob("*.toml"))
    assert tomllib.loads(written.read_text(encoding="utf-8"))["machine"]["name"] == PAIRS[0]


# ---------------------------------------------------------------- the rules themselves


@given(st.text())
def test_shown_is_printable_and_idempotent(text: str) -> None:
    out = shown(text)
    assert not {unicodedata.category(c) for c in out} & {"Cc", "Cf", "Cs", "Zl", "Zp"}
    assert "\n" not in out and shown(out) == out
    out.encode("utf-8")  # never a lone surrogate


@given(st.text(st.characters(min_codepoint=0x20, max_codepoint=0x7E)))
def test_shown_is_the_identity_on_printable_ascii(text: str) -> None:
    assert shown(text) == text


@given(st.text(st.characters(blacklist_categories=("Cc", "Cf", "Cs", "Zl", "Zp", "Co", "Cn"))))
def test_shown_keeps_printable_unicode(text: str) -> None:
    assert shown(text) == text


def test_shown_escapes() -> None:
    assert shown("a\nb\r\t") == "a\\nb\\r\\t"
    assert shown("\x1b[2J\x00\x7f\x9b") == "\\x1b[2J\\x00\\x7f\\x9b"
    assert shown("\u202e\u2066\u200b\ufeff\u2028\u2029") == "\\u202e\\u2066\\u200b\\ufeff\\u2028\\u2029"
    assert shown("bad\udcff.toml") == "bad\\udcff.toml"
    assert shown("\U000e0041") == "\\U000e0041"  # a tag character (Cf) outside the BMP
    assert shown("9L-720 Wärtsilä 1× ±20% µm") == "9L-720 Wärtsilä 1× ±20% µm"


@given(st.text())
def test_unicode_only_removes_lone_surrogates(text: str) -> None:
    out = unicode(text)
    out.encode("utf-8")
    if not any(0xD800 <= ord(c) <= 0xDFFF for c in text):
        assert out == text


def test_unicode_data_reaches_keys_and_nested_values() -> None:
    data = {"a\udcff": ["x\udcfe", ("y", 1.5, None)], "n": {"k": "\udcff"}}
    assert unicode_data(data) == {"a\\udcff": ["x\\udcfe", ["y", 1.5, None]], "n": {"k": "\\udcff"}}


@pytest.mark.parametrize("start", ["=", "+", "-", "@", "\uff1d"])
def test_spreadsheet_neutralises_formulas(start: str) -> None:
    cell = spreadsheet(f'{start}HYPERLINK("http://evil")')
    assert cell == "'" + shown(f'{start}HYPERLINK("http://evil")')
    assert spreadsheet("M1 = 2") == "M1 = 2" and spreadsheet("") == ""


@pytest.mark.parametrize("start", ["\t", "\r", "\n"])
def test_spreadsheet_shows_a_leading_control_character(start: str) -> None:
    assert spreadsheet(f"{start}=1+1") == shown(f"{start}=1+1")  # "\\t=1+1": no formula


def test_github_command_is_one_line_whatever_the_text() -> None:
    line = github.command("error", PAIRS[0], file=PAYLOADS[0], line=3, title="S101")
    assert "\n" not in line and "\r" not in line and line.startswith("::error file=%3A%3Aerror file=a%3A%3Aforged")
    assert COMMAND.match(line) and line.count("::") == 2 + PAIRS[0].count("::")


def test_markdown_escape_is_literal() -> None:
    text = markdown.escape(PAIRS[2])
    assert "@&#8203;octocat" in text and "\\[x\\]\\(http\\://evil\\)" in text and "www\\.evil" in text
    assert "\\<script\\>" in text and "\\|" in text and "\\$" in markdown.escape(PAIRS[1])


def test_sarif_uri_is_percent_encoded_from_the_bytes() -> None:
    assert sarif.artifact_uri("dir/bad\udcff.toml") == "dir/bad%FF.toml"
    assert sarif.artifact_uri("x:y\n.toml") == "x%3Ay%0A.toml"
    assert sarif.artifact_uri("/abs/é.toml") == "file:///abs/%C3%A9.toml"


def test_a_file_named_with_the_legacy_command_forges_nothing_in_github_properties(tmp_path: Path) -> None:
    """A file (or folder) named ``a##[group]b.toml``: the runner reads ``##[`` anywhere in a line."""
    import shutil

    folder = tmp_path / "d##[group]x"
    folder.mkdir()
    shutil.copy(Path(__file__).parents[1] / "configs" / "genset-bending-resonance.toml", folder / "a##[group]b.toml")
    result = CliRunner().invoke(app, ["check", str(folder), "--format", "github"], env={"NO_COLOR": "1"})
    assert result.exit_code == 1 and result.stdout.count("::error ") >= 2
    assert "##[" not in result.stdout, result.stdout
