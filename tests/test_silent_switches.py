"""Nothing switches the gate off silently (issue 13 point 5).

A pull request can add a dgvib.toml; a CI runner's workspace can hold one above the
repository. Every report names the settings file that applied and the checks it left
out; a settings file that leaves a family of checks empty warns (W110); one above the
repository's top is not read unless --config names it.
"""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest
from typer.testing import CliRunner

from dgvib.cli import app

CONFIGS = Path(__file__).parents[1] / "configs"
runner = CliRunner()


def check_json(*args: str, cwd: Path | None = None) -> tuple[int, dict]:
    import os

    old = os.getcwd()
    if cwd is not None:
        os.chdir(cwd)
    try:
        result = runner.invoke(app, ["check", "--format", "json", *args], env={"NO_COLOR": "1", "CI": ""})
    finally:
        os.chdir(old)
    return result.exit_code, json.loads(result.stdout)


@pytest.fixture
def repo(tmp_path: Path) -> Path:
    """outside/dgvib.toml ignoring everything it can, above a git repository holding a failing design."""
    outside = tmp_path / "outside"
    root = outside / "repo"
    (root / "machines").mkdir(parents=True)
    shutil.copy(CONFIGS / "genset-bending-resonance.toml", root / "machines" / "ship.toml")
    (outside / "dgvib.toml").write_text('ignore = ["S1", "S2"]\n', encoding="utf-8")
    subprocess.run(["git", "init", "-q", str(root)], check=True)
    return root


def test_settings_above_the_repository_are_not_used(repo: Path) -> None:
    code, doc = check_json(str(repo / "machines" / "ship.toml"))
    record = doc["results"][0]
    assert code == 1 and record["status"] == "fail"
    assert record["selection"]["settings_file"] is None and record["selection"]["deselected"] == []


def test_settings_above_the_repository_apply_when_named(repo: Path) -> None:
    settings = repo.parent / "dgvib.toml"
    code, doc = check_json(str(repo / "machines" / "ship.toml"), "--config", str(settings))
    record = doc["results"][0]
    assert record["selection"]["settings_file"] == str(settings)
    assert {"S101", "S203"} <= set(record["selection"]["deselected"])
    assert code == 0  # the failing checks were deselected, as the named file says; and the report says so
    assert [w["code"] for w in record["warnings"]] == ["W110"]


def test_a_settings_file_in_the_repository_is_named_with_what_it_left_out(repo: Path) -> None:
    (repo / "dgvib.toml").write_text('ignore = ["I"]\n', encoding="utf-8")
    code, doc = check_json(str(repo / "machines" / "ship.toml"))
    selection = doc["results"][0]["selection"]
    assert selection["settings_file"] == str(repo / "dgvib.toml")
    assert selection == {**selection, "origin": "settings file", "ignore": ["I"], "deselected": ["I101", "I102"]}
    warnings = doc["results"][0]["warnings"]
    assert [w["code"] for w in warnings] == ["W110"] and "no I check (isolation)" in warnings[0]["message"]


def test_w110_is_not_removed_by_a_selection_and_does_not_fail_a_strict_run(repo: Path) -> None:
    (repo / "dgvib.toml").write_text('ignore = ["I", "W"]\nstrict = true\n', encoding="utf-8")
    shutil.copy(CONFIGS / "genset-9l-720.toml", repo / "machines" / "ship.toml")
    code, doc = check_json(str(repo / "machines" / "ship.toml"))
    record = doc["results"][0]
    assert [w["code"] for w in record["warnings"]] == ["W110"]
    assert code == 0 and record["status"] == "pass"


def test_a_command_line_selection_is_recorded_without_w110(repo: Path) -> None:
    code, doc = check_json(str(repo / "machines" / "ship.toml"), "--ignore", "I")
    record = doc["results"][0]
    assert record["selection"]["origin"] == "command line" and record["selection"]["deselected"] == ["I101", "I102"]
    assert all(w["code"] != "W110" for w in record["warnings"])


def test_a_mixed_selection_names_both_origins(repo: Path) -> None:
    (repo / "dgvib.toml").write_text('select = ["S", "I"]\n', encoding="utf-8")
    code, doc = check_json(str(repo / "machines" / "ship.toml"), "--ignore", "I101")
    selection = doc["results"][0]["selection"]
    assert selection["origin"] == "settings file and command line"
    assert selection["deselected"] == ["I101"]  # this file has no M checks: select = ["S", "I"] leaves none out
    assert all(w["code"] != "W110" for w in doc["results"][0]["warnings"])


@pytest.mark.parametrize(
    ("settings", "args"),
    [('ignore = ["S", "I"]\n', []), ("", ["--select", "M"]), ('select = ["s1 "]\nignore = ["S"]\n', [])],
    ids=["settings-leave-only-M", "command-line-M", "settings-case-and-blanks"],
)
def test_a_selection_that_leaves_a_file_no_check_is_an_error(repo: Path, settings: str, args: list[str]) -> None:
    """This file has no M checks (no static stiffness): selecting M alone judges nothing in it, so the
    file is an error (E005, exit 2), never "PASS: all 0 checks pass"."""
    if settings:
        (repo / "dgvib.toml").write_text(settings, encoding="utf-8")
    code, doc = check_json(str(repo / "machines" / "ship.toml"), *args)
    record = doc["results"][0]
    assert code == 2 and record["status"] == "error" and record["error"]["code"] == "E005", record
    assert "a gate that judges nothing" in record["error"]["message"]


def test_settings_selectors_read_as_the_command_line_reads_them(repo: Path) -> None:
    (repo / "dgvib.toml").write_text('select = ["s1 ", "i"]\n', encoding="utf-8")
    code, doc = check_json(str(repo / "machines" / "ship.toml"))
    record = doc["results"][0]
    assert code == 1 and record["selection"]["select"] == ["S1", "I"]
    assert {c["code"] for c in record["checks"]} == {"S101", "S102", "S103", "I101", "I102"}


def test_settings_problems_each_at_their_line(repo: Path) -> None:
    (repo / "dgvib.toml").write_text('selct = ["S1"]\nstrict = "yes"\n[criteria]\nseparaton = 2\n', encoding="utf-8")
    result = runner.invoke(app, ["check", str(repo / "machines" / "ship.toml")], env={"NO_COLOR": "1", "CI": ""})
    lines = [line for line in result.stderr.splitlines() if "[E005]" in line]
    assert result.exit_code == 2 and len(lines) == 3
    assert any(":1: selct: unknown key 'selct' (did you mean 'select'?)" in line for line in lines)
    assert any(":4: criteria.separaton:" in line for line in lines) and any(":2: strict:" in line for line in lines)


@pytest.mark.parametrize("fmt", ["text", "quiet", "json", "json-lines", "sarif", "junit", "github", "markdown"])
def test_every_format_names_the_settings_file_and_what_it_left_out(repo: Path, fmt: str) -> None:
    (repo / "dgvib.toml").write_text('ignore = ["I"]\n', encoding="utf-8")
    shutil.copy(CONFIGS / "genset-9l-720.toml", repo / "machines" / "ship.toml")
    args = ["check", str(repo / "machines")] + (["-q"] if fmt == "quiet" else ["--format", fmt])
    result = runner.invoke(app, args, env={"NO_COLOR": "1", "CI": "", "GITHUB_ACTIONS": ""})
    assert result.exit_code == 0, result.output
    out = result.stdout.replace("\\", "") if fmt == "markdown" else result.stdout  # markdown escapes _ ( )
    assert str(repo / "dgvib.toml") in out, out
    assert "I101" in out and "I102" in out, out


@pytest.mark.parametrize("fmt", ["text", "quiet", "json", "github", "markdown", "sarif"])
def test_files_a_search_left_out_are_counted_in_the_summary(repo: Path, fmt: str) -> None:
    machines = repo / "machines"
    shutil.copy(CONFIGS / "catalogues" / "illustrative-conical.toml", machines / "catalogue.toml")
    (machines / "drafts").mkdir()
    shutil.copy(CONFIGS / "uniform-beam.toml", machines / "drafts" / "draft.toml")
    (repo / ".gitignore").write_text("drafts/\n", encoding="utf-8")
    args = ["check", str(machines)] + (["-q"] if fmt == "quiet" else ["--format", fmt])
    result = runner.invoke(app, args, env={"NO_COLOR": "1", "CI": "", "GITHUB_ACTIONS": ""})
    assert result.exit_code == 1, result.output
    if fmt in ("json", "sarif"):
        doc = json.loads(result.stdout)
        found = doc["summary"] if fmt == "json" else doc["runs"][0]["properties"]["summary"]
        assert found["skipped"] == 2 and found["skipped_by"] == {"catalogue": 1, "ignored": 1}
    else:
        out = result.stdout.replace("\\", "") if fmt == "markdown" else result.stdout
        assert "2 skipped (1 catalogue, 1 ignored; --verbose lists them)" in out, out


@pytest.mark.parametrize(
    ("criteria", "keys"),
    [
        ("separation = 1e-300\nisolation_ratio = 1e-300\n", ["criteria.separation", "criteria.isolation_ratio"]),
        ("separation = 0.05\n", ["criteria.separation"]),
    ],
)
def test_criteria_that_switch_checks_off_are_named_and_warned(repo: Path, criteria: str, keys: list[str]) -> None:
    """A pull request's dgvib.toml with [criteria] separation = 1e-300 passes every design: the reports say
    which criteria the settings set, and W111 (which no selection removes) says what it means."""
    (repo / "dgvib.toml").write_text("ignore = ['W']\n[criteria]\n" + criteria, encoding="utf-8")
    code, doc = check_json(str(repo / "machines" / "ship.toml"))
    record = doc["results"][0]
    w111 = [w for w in record["warnings"] if w["code"] == "W111"]
    assert [w["key"] for w in w111] == keys
    assert record["selection"]["criteria"] and record["selection"]["criteria"][0][0] in (
        "isolation_ratio",
        "separation",
    )
    result = runner.invoke(app, ["check", str(repo / "machines" / "ship.toml"), "-q"], env={"NO_COLOR": "1", "CI": ""})
    assert "(criteria " in result.stdout and "W111" in result.stdout
