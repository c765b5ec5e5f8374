"""Streams and terminals (issue 12 point 10): ``-`` for stdin and stdout, colour rules, completion, progress.

``-`` reads the machine file from stdin and writes an output to stdout for every
command; NO_COLOR and FORCE_COLOR mean the same to every command (no-color.org: a
non-empty NO_COLOR turns colour off, an empty one does not); completion is on; a
sweep reports its progress.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

import dgvib
from conftest import CONFIGS
from dgvib.analysis.runup import sweep
from dgvib.cli import app
from dgvib.cli.check import PROGRESS_FILES
from dgvib.cli.common import show_progress, use_color

NINE = CONFIGS / "genset-9l-720.toml"
RESONANT = CONFIGS / "genset-bending-resonance.toml"
ANSI = "\x1b["


def invoke(*args: str, stdin: bytes | None = None, env: dict[str, str] | None = None) -> Any:
    return CliRunner().invoke(app, list(args), input=stdin, env=env or {})


@pytest.fixture
def cwd(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A scratch working directory, so that a file wrongly named '-' would show up there."""
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_sweep_reads_the_machine_from_stdin() -> None:
    by_name = json.loads(invoke("sweep", str(RESONANT), "--format", "json").stdout)
    piped = json.loads(invoke("sweep", "-", "--format", "json", stdin=RESONANT.read_bytes()).stdout)
    assert [p["rpm"] for p in piped["peaks"]] == [p["rpm"] for p in by_name["peaks"]]


@pytest.mark.parametrize(
    "args",
    [
        ("schema", "-o", "-"),
        ("check", str(NINE), "--format", "json", "-o", "-"),
        ("plot", str(NINE), "--out", "-"),
        ("report", str(NINE), "--out", "-"),
    ],
    ids=["schema", "check", "plot", "report"],
)
def test_dash_writes_to_stdout_not_to_a_file(cwd: Path, args: tuple[str, ...]) -> None:
    result = invoke(*args)
    assert result.exit_code in (0, 1), result.output
    assert result.stdout.strip() and not (cwd / "-").exists()
    assert "wrote" not in result.stderr


def test_select_write_dash_puts_the_file_on_stdout_and_the_report_on_stderr(cwd: Path) -> None:
    template = CONFIGS / "genset-9l-720-select.toml"
    catalogue = CONFIGS / "catalogues" / "illustrative-conical.toml"
    result = invoke("select", str(template), "-c", str(catalogue), "--write", "-", "-j", "1")
    assert result.exit_code == 0, result.output
    written = dgvib.loads(result.stdout)  # stdout is a machine file
    assert all(m.stiffness is not None for m in written.mounts)
    assert "Best" in result.stderr and not (cwd / "-").exists()


def test_calibrate_reads_stdin_and_writes_stdout(cwd: Path) -> None:
    result = invoke("calibrate", "-", "--frequencies", "4.2,4.3", "--write", "-", "--force", stdin=NINE.read_bytes())
    assert result.exit_code in (0, 1), result.output
    assert "[frame]" in result.stdout and not (cwd / "-").exists()


@pytest.mark.parametrize(
    ("env", "tty", "expected"),
    [
        ({}, True, True),
        ({}, False, False),
        ({"NO_COLOR": "1"}, True, False),
        ({"NO_COLOR": ""}, True, True),  # empty: as if unset
        ({"FORCE_COLOR": "1"}, False, True),
        ({"FORCE_COLOR": ""}, False, False),
        ({"NO_COLOR": "1", "FORCE_COLOR": "1"}, True, False),
        ({"TERM": "dumb"}, True, False),
    ],
)
def test_colour_rules(monkeypatch: pytest.MonkeyPatch, env: dict[str, str], tty: bool, expected: bool) -> None:
    for key in ("NO_COLOR", "FORCE_COLOR", "TERM"):
        monkeypatch.delenv(key, raising=False)
    for key, value in env.items():
        monkeypatch.setenv(key, value)

    class Stream:
        def isatty(self) -> bool:
            return tty

    assert use_color(Stream()) is expected


@pytest.mark.parametrize("env", [{"FORCE_COLOR": "1"}, {"FORCE_COLOR": "1", "NO_COLOR": ""}, {"NO_COLOR": "1"}])
def test_check_and_sweep_agree_on_colour(env: dict[str, str]) -> None:
    wanted = "NO_COLOR" not in env or not env["NO_COLOR"]
    base = {k: "" for k in ("NO_COLOR", "FORCE_COLOR")} | {"CI": ""}
    check = invoke("check", str(NINE), env=base | env).stdout
    run_up = invoke("sweep", str(RESONANT), "--points", "5", env=base | env).stdout
    assert (ANSI in check) is wanted and (ANSI in run_up) is wanted


def test_shell_completion_is_offered() -> None:
    assert "--install-completion" in invoke("--help").stdout


def test_progress_only_on_a_terminal_outside_ci(monkeypatch: pytest.MonkeyPatch) -> None:
    # Under pytest stderr is no terminal: no bar; and in CI never.
    assert not show_progress()
    monkeypatch.setenv("CI", "true")
    assert not show_progress()


def test_sweep_reports_progress_up_to_every_speed() -> None:
    seen: list[tuple[int, int]] = []
    s = sweep(dgvib.load(NINE), 100.0, 900.0, 2500, progress=lambda done, total: seen.append((done, total)))
    totals = {t for _, t in seen}
    assert totals == {s.rpm.size}
    done = np.array([d for d, _ in seen])
    assert np.all(np.diff(done) > 0) and done[-1] == s.rpm.size


def test_no_file_named_dash_is_ever_left(cwd: Path) -> None:
    invoke("schema", "-o", "-")
    invoke("plot", str(NINE), "--out", "-")
    assert sorted(os.listdir(cwd)) == []


@pytest.mark.skipif(shutil.which("script") is None, reason="util-linux `script` (a pseudo-terminal) is not installed")
def test_check_of_many_files_shows_progress_on_a_terminal_only(tmp_path: Path) -> None:
    folder = tmp_path / "many"
    folder.mkdir()
    for i in range(PROGRESS_FILES):
        (folder / f"m{i:03d}.toml").write_bytes((CONFIGS / "uniform-beam.toml").read_bytes())
    exe = shutil.which("dgvib", path=str(Path(sys.executable).parent)) or "dgvib"
    command = f"{exe} check {folder} -q > /dev/null"
    base = {k: v for k, v in os.environ.items() if k not in ("CI", "GITHUB_ACTIONS", "NO_COLOR")}
    on_terminal = subprocess.run(["script", "-qec", command, "/dev/null"], capture_output=True, text=True, env=base)
    in_ci = subprocess.run(
        ["script", "-qec", command, "/dev/null"], capture_output=True, text=True, env={**base, "CI": "true"}
    )
    assert "checking" in on_terminal.stdout
    assert "checking" not in in_ci.stdout
