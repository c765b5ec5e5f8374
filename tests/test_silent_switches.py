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
