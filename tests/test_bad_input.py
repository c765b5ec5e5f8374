"""Bad input: a clear error, exit 2, nothing lost (README, "Exit status").

Every file in ``tests/data/bad/`` holds one defect and states what ``dgvib check`` must
say about it (see ``tests/data/bad/README.md``): exit status 2, no traceback, and an
error naming the file, the key and the line. Cases that cannot be committed (too large,
unreadable, missing, a directory) are made in ``tmp_path``.

The bulk runs in-process (``CliRunner``, ``catch_exceptions=False`` and ``DGVIB_DEBUG=1``
so that a crash fails the test instead of becoming a polite "internal error"); a handful
run as real subprocesses, as CI would call the tool.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import stat
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
from click.testing import Result
from typer.testing import CliRunner

from dgvib.cli import app

BAD = Path(__file__).resolve().parent / "data" / "bad"
CONFIGS = Path(__file__).resolve().parent.parent / "configs"
ENV = {"DGVIB_DEBUG": "1", "NO_COLOR": "1", "GITHUB_ACTIONS": None}

_HEADER = re.compile(r"# expect: exit=(\d+) key=(\S+) line=(\S+) message=(.+)")
_MARKER = b"# <- error line"


@dataclass(frozen=True)
class Expect:
    """What ``dgvib check`` must report for one bad file."""

    exit: int
    key: str | None
    line: int | None
    message: str


#: Files that cannot carry a ``# expect:`` header (see tests/data/bad/README.md).
HEADERLESS = {
    "empty.toml": Expect(2, None, 1, "empty file"),
    "binary-garbage.toml": Expect(2, None, None, "binary"),
}

#: Error codes (dgvib.errors.ERROR_CODES) checked in the JSON report for a few cases.
CODES = {
    "empty.toml": "E001",
    "binary-garbage.toml": "E001",
    "not-utf8-latin1.toml": "E001",
    "syntax-error.toml": "E002",
    "syntax-duplicate-key.toml": "E002",
    "zero-stiffness.toml": "E003",
    "unknown-key-typo.toml": "E003",
    "stations-not-increasing.toml": "E003",
    "waiver-unknown-code.toml": "E003",
}


def expectation(path: Path) -> Expect:
    """The expectation of a corpus file: its header, or the HEADERLESS table."""
    if path.name in HEADERLESS:
        return HEADERLESS[path.name]
    first = path.read_bytes().split(b"\n", 1)[0].decode("ascii")
    match = _HEADER.fullmatch(first.rstrip())
    assert match, f"{path.name}: first line must be '# expect: exit=.. key=.. line=.. message=..', got {first!r}"
    code, key, line, message = match.groups()
    return Expect(int(code), None if key == "-" else key, None if line == "-" else int(line), message.strip())


CORPUS = sorted(BAD.glob("*.toml"))
IDS = [p.stem for p in CORPUS]


def run(*args: str) -> Result:
    """``dgvib ARGS`` in-process; a crash propagates."""
    return CliRunner().invoke(app, list(args), catch_exceptions=False, env=ENV)


def names_line(output: str, file: str, line: int | None) -> bool:
    """Whether ``output`` names ``file`` with ``line`` (``file:line``), or, for None, with no line."""
    if line is None:
        return re.search(re.escape(file) + r":\d", output) is None
    return f"{file}:{line}" in output


# --- the corpus itself ------------------------------------------------------------------------


def test_corpus_is_complete() -> None:
    """Every bad-input case has a file, and every file has an expectation."""
    assert len(CORPUS) >= 40
    for name in HEADERLESS:
        assert (BAD / name).is_file(), name
    for path in CORPUS:
        expectation(path)
    assert (BAD / "empty.toml").stat().st_size == 0
    assert b"\x00" in (BAD / "binary-garbage.toml").read_bytes()
    latin1 = (BAD / "not-utf8-latin1.toml").read_bytes()
    with pytest.raises(UnicodeDecodeError):
        latin1.decode("utf-8")
    enormous = (BAD / "enormous-array.toml").read_text()
    assert enormous.count(",") > 20_000


@pytest.mark.parametrize("path", [p for p in CORPUS if p.name not in HEADERLESS], ids=lambda p: p.stem)
def test_header_line_matches_marker(path: Path) -> None:
    """The ``line=`` of a header is the line marked ``# <- error line`` (guards corpus edits)."""
    lines = path.read_bytes().split(b"\n")
    marked = [i + 1 for i, text in enumerate(lines) if text.rstrip().endswith(_MARKER)]
    assert marked == ([] if expectation(path).line is None else [expectation(path).line])


# --- every corpus file, in-process --------------------------------------------------------


@pytest.mark.parametrize("path", CORPUS, ids=IDS)
def test_text_report(path: Path) -> None:
    """Exit 2, no traceback, one error naming the file, the key, the line and what is wrong."""
    want = expectation(path)
    name = str(path)
    result = run("check", name)
    output = result.output
    assert "Traceback" not in output
    assert "internal error" not in output
    assert result.exit_code == want.exit, output
    assert name in output, output
    if want.key is not None:
        assert want.key in output, output
    assert names_line(output, name, want.line), output
    assert want.message in output, output


@pytest.mark.parametrize("path", CORPUS, ids=IDS)
def test_json_report(path: Path) -> None:
    """``--format json`` carries the error: status "error", error.key, error.line, error.code."""
    want = expectation(path)
    name = str(path)
    result = run("check", "--format", "json", name)
    assert "Traceback" not in result.output
    assert result.exit_code == want.exit, result.output
    document = json.loads(result.stdout)
    assert document["summary"] == {"files": 1, "passed": 0, "failed": 0, "errors": 1, "skipped": 0, "skipped_by": {}}
    (record,) = document["results"]
    assert record["file"] == name
    assert record["status"] == "error"
    error = record["error"]
    assert (error["key"], error["line"]) == (want.key, want.line), error
    assert want.message in error["message"], error
    assert re.fullmatch(r"E\d{3}", error["code"]), error
    if path.name in CODES:
        assert error["code"] == CODES[path.name], error
    # The machine format still leaves one line on stderr for the CI log.
    assert name in result.stderr


def test_whole_corpus_in_one_run_loses_nothing() -> None:
    """All bad files and the valid examples in one call: every file gets its own result, in order."""
    valid = sorted(CONFIGS.glob("*.toml"))
    bad, good = [str(p) for p in CORPUS], [str(p) for p in valid]
    files = bad[:1] + good[:1] + bad[1:20] + good[1:] + bad[20:]  # good files between bad ones
    result = run("check", "--format", "json", *files)
    assert result.exit_code == 2
    document = json.loads(result.stdout)
    assert [r["file"] for r in document["results"]] == files
    for record in document["results"]:
        bad = Path(record["file"]).parent == BAD
        assert (record["status"] == "error") == bad, record["file"]
        if not bad:
            assert record["error"] is None and record["frequencies_hz"] is not None
    assert document["summary"]["errors"] == len(CORPUS)
    assert document["summary"]["files"] == len(files)


# --- a handful as real subprocesses -------------------------------------------------------

SUBPROCESS_CASES = [
    "syntax-error.toml",
    "not-utf8-latin1.toml",
    "binary-garbage.toml",
    "mount-outside-frame.toml",
    "enormous-array.toml",
    "unknown-key-typo.toml",
]


def dgvib(*args: str) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k not in ("DGVIB_DEBUG", "GITHUB_ACTIONS")}
    env["NO_COLOR"] = "1"
    return subprocess.run(
        [sys.executable, "-m", "dgvib", *args], capture_output=True, text=True, env=env, timeout=120, check=False
    )


@pytest.mark.parametrize("name", SUBPROCESS_CASES)
def test_subprocess(name: str) -> None:
    path = BAD / name
    want = expectation(path)
    proc = dgvib("check", str(path))
    both = proc.stdout + proc.stderr
    assert "Traceback" not in both
    assert proc.returncode == want.exit, both
    assert str(path) in both
    if want.key is not None:
        assert want.key in both, both
    assert names_line(both, str(path), want.line), both
    assert want.message in both, both


@pytest.mark.parametrize("name", ["syntax-error.toml", "mount-outside-frame.toml"])
def test_subprocess_error_line_on_stderr(name: str) -> None:
    """Errors on stderr as one clear line (file, key, line where known) — also in text mode."""
    path = BAD / name
    want = expectation(path)
    proc = dgvib("check", str(path))
    assert proc.returncode == 2
    lines = [ln for ln in proc.stderr.splitlines() if str(path) in ln]
    assert len(lines) == 1, proc.stderr
    assert f"{path}:{want.line}" in lines[0] and want.message in lines[0]
    if want.key is not None:
        assert want.key in lines[0]


def test_subprocess_nesting_beyond_the_parser_limit(tmp_path: Path) -> None:
    """Arrays nested 100,000 deep exceed the parser's recursion limit: exit 2, no traceback, no crash."""
    base = (BAD / "deeply-nested-array.toml").read_text()
    depth = 100_000
    nested = "[" * depth + "0.0" + "]" * depth
    path = tmp_path / "nested-100000.toml"
    path.write_text(re.sub(r"^stations = .*$", f"stations = [{nested}, 5.0, 10.0]", base, count=1, flags=re.M))
    proc = dgvib("check", str(path))
    both = proc.stdout + proc.stderr
    assert proc.returncode == 2, both
    assert "Traceback" not in both
    assert str(path) in both
    assert "nest" in both.lower(), both


# --- cases made at test time --------------------------------------------------------------


def error_of(result: Result) -> dict[str, object]:
    document = json.loads(result.stdout)
    (record,) = document["results"]
    assert record["status"] == "error"
    return record["error"]


def test_file_over_10_mb_is_refused_before_parsing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A valid machine padded with comments to 11 MiB: refused by size, the parser never runs."""
    import dgvib.io.loader as loader

    def no_parse(*args: object, **kwargs: object) -> None:
        raise AssertionError("the parser ran on a file over the size limit")

    monkeypatch.setattr(loader.tomllib, "loads", no_parse)
    path = tmp_path / "huge.toml"
    base = (BAD / "zero-stiffness.toml").read_text().replace("stiffness = 0", "stiffness = 2.5e6")
    pad = ("# " + "x" * 1021 + "\n").encode()
    with open(path, "wb") as fh:
        fh.write(base.encode())
        for _ in range(11 * 1024):
            fh.write(pad)
    assert path.stat().st_size > 11 * 2**20
    for fmt in ("text", "json"):
        result = run("check", "--format", fmt, str(path))
        assert result.exit_code == 2, result.output
        assert "Traceback" not in result.output
        assert str(path) in result.output
        assert re.search(r"10\s?Mi?B", result.output), result.output
    error = error_of(result)
    assert (error["key"], error["line"], error["code"]) == (None, None, "E001")


def test_unreadable_file(tmp_path: Path) -> None:
    path = tmp_path / "unreadable.toml"
    shutil.copy(CONFIGS / "uniform-beam.toml", path)
    path.chmod(0)
    try:
        readable = os.access(path, os.R_OK)
        if not readable:
            try:
                with open(path, "rb"):
                    readable = True
            except PermissionError:
                pass
        if readable:
            pytest.skip("chmod 000 does not stop this user from reading (running as root or with CAP_DAC_OVERRIDE)")
        result = run("check", str(path))
        assert result.exit_code == 2, result.output
        assert "Traceback" not in result.output
        assert str(path) in result.output
        assert "permission denied" in result.output.lower()
        error = error_of(run("check", "--format", "json", str(path)))
        assert (error["key"], error["line"], error["code"]) == (None, None, "E001")
    finally:
        path.chmod(stat.S_IRUSR | stat.S_IWUSR)


def test_unreadable_file_even_as_root(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Root reads chmod-000 files, so the permission error is simulated at open()."""
    import builtins

    path = tmp_path / "unreadable.toml"
    shutil.copy(CONFIGS / "uniform-beam.toml", path)
    real_open = builtins.open

    def guarded(file: Any, *args: Any, **kwargs: Any) -> Any:
        if os.fspath(file) == str(path):
            raise PermissionError(13, "Permission denied", str(path))
        return real_open(file, *args, **kwargs)

    monkeypatch.setattr(builtins, "open", guarded)
    result = run("check", str(path))
    assert result.exit_code == 2
    assert "Traceback" not in result.output
    assert f"{path}: permission denied" in result.output.lower()
    error = error_of(run("check", "--format", "json", str(path)))
    assert (error["key"], error["line"], error["code"]) == (None, None, "E001")


def test_path_that_does_not_exist(tmp_path: Path) -> None:
    path = tmp_path / "no-such-machine.toml"
    result = run("check", str(path))
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    assert str(path) in result.output
    assert "no such file" in result.output.lower()
    error = error_of(run("check", "--format", "json", str(path)))
    assert (error["key"], error["line"], error["code"]) == (None, None, "E001")


def test_missing_path_does_not_stop_the_others(tmp_path: Path) -> None:
    missing = str(tmp_path / "no-such-machine.toml")
    good = str(CONFIGS / "uniform-beam.toml")
    result = run("check", "--format", "json", missing, good)
    assert result.exit_code == 2
    records = json.loads(result.stdout)["results"]
    assert [(r["file"], r["status"]) for r in records] == [(missing, "error"), (good, "pass")]


_NO_MACHINE_FILES = re.compile(r"\bno\b[^\n]*\b(machine|toml)\b[^\n]*\bfiles?\b", re.IGNORECASE)


def test_directory_without_toml_files(tmp_path: Path) -> None:
    """Directories are searched for ``*.toml``: none found is exit 2 with a message saying so."""
    folder = tmp_path / "machines"
    (folder / "sub").mkdir(parents=True)
    (folder / "README.md").write_text("# not a machine\n")
    (folder / "notes.txt").write_text("speed = 720\n")
    (folder / "sub" / "data.json").write_text("{}\n")
    result = run("check", str(folder))
    assert "Traceback" not in result.output
    assert result.exit_code == 2, result.output
    assert str(folder) in result.output, result.output
    assert _NO_MACHINE_FILES.search(result.output), result.output


# --- numbers at the edge of float range (found by tests/test_fuzz.py) ------------------------


def _uniform_with(old: str, new: str) -> str:
    text = (CONFIGS / "uniform-beam.toml").read_text(encoding="utf-8")
    assert text.count(old) == 1, old
    return text.replace(old, new)


#: (case, text, key the error must name or None when any key or none will do)
EXTREME = [
    # A 401-digit integer literal is valid TOML; float() of it overflows.
    (
        "integer-beyond-float",
        _uniform_with("stiffness = 2.5e6               #", "stiffness = 1" + "0" * 400 + " #"),
        "mounts[0].stiffness",
    ),
    # Valid by the model's rules (> 0, finite), but the analysis overflows to nan.
    ("mass-per-length-1e300", _uniform_with("mass_per_length = [5000.0]", "mass_per_length = [1e300]"), None),
    # A subnormal shaft speed: the excitation frequency underflows to 0, margins divide by it.
    ("speed-5e-324", _uniform_with("speed = 720 ", "speed = 5e-324 "), None),
    ("speed-1e-320", _uniform_with("speed = 720 ", "speed = 1e-320 "), None),
]


@pytest.mark.parametrize("fmt", ["json", "text"])
@pytest.mark.parametrize(("case", "text", "key"), EXTREME, ids=[c[0] for c in EXTREME])
def test_extreme_numbers_are_input_errors(tmp_path: Path, case: str, text: str, key: str | None, fmt: str) -> None:
    """Exit 2 with an input or model error (not E900 "internal error", no nan/inf report), and the
    valid file checked in the same run keeps its result."""
    path = tmp_path / f"{case}.toml"
    path.write_text(text, encoding="utf-8")
    good = str(CONFIGS / "uniform-beam.toml")
    proc = dgvib("check", "--format", fmt, str(path), good)
    both = proc.stdout + proc.stderr
    assert "Traceback" not in both
    assert "internal error" not in both, both
    assert proc.returncode == 2, both
    if fmt == "text":
        assert str(path) in both and good in both, both
        return
    records = json.loads(proc.stdout)["results"]
    assert [(r["file"], r["status"]) for r in records] == [(str(path), "error"), (good, "pass")], both
    error = records[0]["error"]
    assert error["code"] in ("E003", "E004"), error
    if key is not None:
        line = next(i for i, ln in enumerate(text.splitlines(), 1) if ln.startswith(key.rsplit(".", 1)[-1] + " = 1000"))
        assert (error["key"], error["line"]) == (key, line), error
