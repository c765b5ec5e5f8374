"""dgvib as a CI gate: many paths, discovery, settings, waivers, selection, parallel runs."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pytest
import tomli_w
from typer.testing import CliRunner

import dgvib
from dgvib.cli import app

ROOT = Path(__file__).resolve().parent.parent
CONFIGS = ROOT / "configs"
PASSING = CONFIGS / "genset-9l-720.toml"
FAILING = CONFIGS / "genset-bending-resonance.toml"
SELECTABLE = CONFIGS / "genset-9l-720-select.toml"
CATALOGUE = CONFIGS / "catalogues" / "illustrative-conical.toml"

runner = CliRunner()


def without_criteria(path: Path) -> str:
    """The example's text without its own [criteria], so project settings can apply."""
    return path.read_text().split("\n[criteria]")[0] + "\n"


def run(*args: str, input: bytes | None = None, env: dict[str, str] | None = None) -> tuple[int, str, str]:
    result = runner.invoke(app, list(args), input=input, env={"CI": "", "GITHUB_ACTIONS": "", **(env or {})})
    assert "Traceback" not in result.output
    return result.exit_code, result.stdout, result.stderr


def records(stdout: str) -> list[dict]:
    return json.loads(stdout)["results"]


@pytest.fixture
def tree(tmp_path: Path) -> Path:
    """A configuration repository: machines in folders, a .gitignore, a settings file."""
    (tmp_path / ".git").mkdir()
    (tmp_path / "ships" / "a").mkdir(parents=True)
    (tmp_path / "ships" / "b").mkdir(parents=True)
    (tmp_path / "build").mkdir()
    (tmp_path / ".hidden").mkdir()
    (tmp_path / "ships" / "a" / "dg1.toml").write_text(without_criteria(PASSING))
    shutil.copy(FAILING, tmp_path / "ships" / "b" / "dg2.toml")
    shutil.copy(PASSING, tmp_path / "build" / "generated.toml")
    shutil.copy(PASSING, tmp_path / ".hidden" / "x.toml")
    shutil.copy(PASSING, tmp_path / "ships" / "a" / "scratch.toml")
    (tmp_path / ".gitignore").write_text("build/\nscratch.toml\n")
    (tmp_path / "pyproject.toml").write_text('[project]\nname = "configs"\n')
    return tmp_path


def test_directory_is_searched_honouring_gitignore_and_hidden(tree: Path) -> None:
    code, out, _ = run("check", str(tree), "--format", "json")
    files = [Path(r["file"]).relative_to(tree).as_posix() for r in records(out)]
    assert files == ["ships/a/dg1.toml", "ships/b/dg2.toml"]
    assert code == 1


def test_named_files_are_always_checked(tree: Path) -> None:
    ignored = tree / "build" / "generated.toml"
    code, out, _ = run("check", str(ignored), "--exclude", "*.toml", "--format", "json")
    assert [r["file"] for r in records(out)] == [str(ignored)]
    assert code == 0


def test_exclude_globs(tree: Path) -> None:
    _, out, _ = run("check", str(tree), "--exclude", "b", "--format", "json")
    assert [Path(r["file"]).name for r in records(out)] == ["dg1.toml"]
    _, out, _ = run("check", str(tree), "--exclude", "ships/a/*", "--format", "json")
    assert [Path(r["file"]).name for r in records(out)] == ["dg2.toml"]


def test_directory_without_toml_is_an_error(tmp_path: Path) -> None:
    code, out, err = run("check", str(tmp_path))
    assert code == 2
    assert str(tmp_path) in err and "no machine files" in err


def test_one_broken_file_never_stops_the_others(tree: Path) -> None:
    (tree / "ships" / "a" / "broken.toml").write_text("[machine\n")
    code, out, _ = run("check", str(tree), "--format", "json")
    statuses = {Path(r["file"]).name: r["status"] for r in records(out)}
    assert statuses == {"broken.toml": "error", "dg1.toml": "pass", "dg2.toml": "fail"}
    assert code == 2


def test_stdin_with_filename() -> None:
    code, out, _ = run("check", "-", "--stdin-filename", "ship.toml", "--format", "json", input=FAILING.read_bytes())
    (rec,) = records(out)
    assert rec["file"] == "ship.toml" and rec["status"] == "fail"
    assert code == 1


def test_exit_zero() -> None:
    assert run("check", str(FAILING), "--exit-zero")[0] == 0
    assert run("check", str(FAILING), "/does/not/exist", "--exit-zero")[0] == 0


def test_jobs_give_the_same_output_in_the_same_order(tmp_path: Path) -> None:
    for i in range(12):
        shutil.copy(FAILING if i % 3 == 0 else PASSING, tmp_path / f"m{i:02d}.toml")
    (tmp_path / "m05.toml").write_text("not = [valid")
    serial = run("check", str(tmp_path), "--format", "json", "--jobs", "1")
    parallel = run("check", str(tmp_path), "--format", "json", "--jobs", "2")
    assert serial == parallel
    assert serial[0] == 2
    lines = run("check", str(tmp_path), "--format", "json-lines", "--jobs", "2")[1].splitlines()
    assert [json.loads(line)["file"] for line in lines] == sorted(str(p) for p in tmp_path.iterdir())


def test_select_and_ignore_by_code_prefix() -> None:
    _, out, _ = run("check", str(FAILING), "--format", "json", "--select", "S1,I")
    codes = {c["code"] for c in records(out)[0]["checks"]}
    assert codes == {"S101", "S102", "S103", "I101", "I102"}
    code, out, _ = run("check", str(FAILING), "--format", "json", "--ignore", "S101", "--ignore", "S203")
    rec = records(out)[0]
    assert {"S101", "S203"}.isdisjoint(c["code"] for c in rec["checks"])
    assert rec["status"] == "pass" and code == 0


def waived(text: str, expires: str, code: str = "S101") -> str:
    return (
        text
        + f'\n[[waivers]]\ncode = "{code}"\nreason = "bending measured on the sister ship"\napproved_by = "A. Engineer"\nexpires = {expires}\n'
    )


def test_waivers_accept_failures_until_they_expire(tmp_path: Path) -> None:
    text = FAILING.read_text()
    both = tmp_path / "both.toml"
    both.write_text(waived(waived(text, "2999-12-31"), "2999-12-31", code="S203"))
    code, out, _ = run("check", str(both), "--format", "json")
    rec = records(out)[0]
    assert code == 0 and rec["status"] == "pass"
    s101 = next(c for c in rec["checks"] if c["code"] == "S101")
    assert s101["status"] == "waived" and s101["waiver"]["approved_by"] == "A. Engineer"

    expired = tmp_path / "expired.toml"
    expired.write_text(waived(waived(text, "2001-01-01"), "2999-12-31", code="S203"))
    code, out, _ = run("check", str(expired), "--format", "json")
    s101 = next(c for c in records(out)[0]["checks"] if c["code"] == "S101")
    assert code == 1 and s101["status"] == "fail" and s101["waiver"]["expired"] == "true"


def test_waiver_without_reason_is_an_input_error(tmp_path: Path) -> None:
    f = tmp_path / "w.toml"
    f.write_text(FAILING.read_text() + '\n[[waivers]]\ncode = "S101"\napproved_by = "A"\nexpires = 2999-01-01\n')
    code, _, err = run("check", str(f))
    assert code == 2 and "waivers[0].reason" in err


def test_project_settings_are_discovered_closest_first(tree: Path) -> None:
    (tree / "dgvib.toml").write_text("[criteria]\nseparation = 0.5\n")
    (tree / "ships" / "b" / "pyproject.toml").write_text("[tool.dgvib.criteria]\nisolation_ratio = 3.5\n")
    _, out, _ = run("check", str(tree), "--format", "json")
    by_name = {Path(r["file"]).name: r for r in records(out)}
    sep_a = {c["required"] for c in by_name["dg1.toml"]["checks"] if c["kind"] == "separation"}
    iso_b = {c["required"] for c in by_name["dg2.toml"]["checks"] if c["kind"] == "isolation"}
    sep_b = {c["required"] for c in by_name["dg2.toml"]["checks"] if c["kind"] == "separation"}
    assert sep_a == {0.5}
    assert iso_b == {3.5} and sep_b == {0.2}  # closest file only: no merging with ../dgvib.toml


def test_machine_criteria_win_over_project_settings(tmp_path: Path) -> None:
    (tmp_path / "dgvib.toml").write_text("[criteria]\nseparation = 0.5\nisolation_ratio = 3.0\n")
    f = tmp_path / "m.toml"
    f.write_text(without_criteria(PASSING) + "\n[criteria]\nseparation = 0.1\n")
    _, out, _ = run("check", str(f), "--format", "json")
    checks = records(out)[0]["checks"]
    assert {c["required"] for c in checks if c["kind"] == "separation"} == {0.1}
    assert {c["required"] for c in checks if c["kind"] == "isolation"} == {3.0}
    _, out, _ = run("check", str(f), "--format", "json", "--isolated")
    assert {c["required"] for c in records(out)[0]["checks"] if c["kind"] == "isolation"} == {2.5}


def test_config_option_and_show_settings(tmp_path: Path) -> None:
    settings = tmp_path / "elsewhere.toml"
    settings.write_text("[criteria]\nisolation_ratio = 4.0\n")
    machine = tmp_path / "m.toml"
    machine.write_text(without_criteria(PASSING))
    code, out, _ = run("check", str(machine), "--config", str(settings), "--show-settings")
    assert code == 0
    assert f"settings file: {settings}" in out and "criteria.isolation_ratio = 4   (" in out
    assert "criteria.separation = 0.2   (built-in default)" in out


def test_python_api_load_applies_project_settings_as_check_does(tmp_path: Path) -> None:
    (tmp_path / "dgvib.toml").write_text("[criteria]\nseparation = 0.3\nisolation_ratio = 3.0\n")
    f = tmp_path / "m.toml"
    f.write_text(without_criteria(PASSING))
    _, out, _ = run("check", str(f), "--format", "json")
    record = records(out)[0]
    found = dgvib.analyse(dgvib.load(f)).to_dict()
    assert {c["required"] for c in record["checks"] if c["kind"] == "separation"} == {0.3}
    assert found["frequencies_hz"] == record["frequencies_hz"]
    assert found["checks"] == record["checks"]
    assert [c["margin"] for c in found["checks"]] == [c["margin"] for c in record["checks"]]
    assert found["status"] == record["status"]
    alone = dgvib.analyse(dgvib.load(f, isolated=True)).to_dict()
    _, out, _ = run("check", str(f), "--format", "json", "--isolated")
    assert alone["checks"] == records(out)[0]["checks"]
    assert {c["required"] for c in alone["checks"] if c["kind"] == "isolation"} == {2.5}
    other = tmp_path / "other.toml"
    other.write_text("[criteria]\nisolation_ratio = 4.0\n")
    chosen = dgvib.analyse(dgvib.load(f, config=other)).to_dict()
    assert {c["required"] for c in chosen["checks"] if c["kind"] == "isolation"} == {4.0}


def select_json(machine: Path, *extra: str) -> dict:
    code, out, err = run(
        "select", str(machine), "-c", str(CATALOGUE), "--format", "json", "--top", "3", "-j", "1", *extra
    )
    assert code in (0, 1), err
    return json.loads(out)


def test_select_applies_project_criteria_as_check_does(tmp_path: Path) -> None:
    document = tomllib.loads(SELECTABLE.read_text(encoding="utf-8"))
    del document["criteria"]
    # Two folders: settings discovery is cached per folder for the life of the process.
    for folder in ("alone", "project"):
        (tmp_path / folder).mkdir()
        (tmp_path / folder / "m.toml").write_text(tomli_w.dumps(document))
    # A stricter isolation ratio (a wider separation would put the second bending mode,
    # 26 % below 120 Hz, inside the band for every design).
    (tmp_path / "project" / "dgvib.toml").write_text("[criteria]\nisolation_ratio = 2.8\n")
    alone = select_json(tmp_path / "alone" / "m.toml")
    written = tmp_path / "project" / "best.toml"
    project = select_json(tmp_path / "project" / "m.toml", "--write", str(written))
    # A stricter criterion leaves fewer feasible designs, and every check of every design uses it.
    assert 0 < project["feasible"] < alone["feasible"]
    assert project["designs"][0]["margin"] < alone["designs"][0]["margin"]
    for design in project["designs"]:
        assert {c["required"] for c in design["checks"] if c["kind"] == "isolation"} == {2.8}
    # The best design, written and checked under the same settings, has the same checks and margins.
    best = project["designs"][0]
    _, out, _ = run("check", str(written), "--format", "json")
    record = records(out)[0]
    assert record["checks"] == best["checks"] and record["frequencies_hz"] == best["frequencies_hz"]
    assert "criteria" not in tomllib.loads(written.read_text())  # the project's criteria stay in dgvib.toml
    _, out, _ = run("check", str(written), "--format", "json", "--isolated")
    isolated = records(out)[0]["checks"]
    assert [c["margin"] for c in isolated] == [c["margin"] for c in best["checks"]]
    assert {c["required"] for c in isolated if c["kind"] == "isolation"} == {2.5}


def test_broken_settings_file_is_exit_2(tmp_path: Path) -> None:
    (tmp_path / "dgvib.toml").write_text("[criteria]\nseparaton = 0.3\n")
    shutil.copy(PASSING, tmp_path / "m.toml")
    code, _, err = run("check", str(tmp_path / "m.toml"))
    assert code == 2 and "dgvib.toml" in err and "separaton" in err


def test_github_format_is_chosen_on_github_actions() -> None:
    code, out, _ = run("check", str(FAILING), env={"GITHUB_ACTIONS": "true"})
    assert code == 1
    assert out.startswith("::error file=") and "title=S101" in out


def test_quiet_in_ci_verbose_on_request() -> None:
    _, quiet, _ = run("check", str(FAILING), env={"CI": "true"})
    assert "Natural frequencies" not in quiet and "S101" in quiet
    _, verbose, _ = run("check", str(FAILING), "--verbose", env={"CI": "true"})
    assert "Natural frequencies" in verbose


def test_validate(tree: Path) -> None:
    code, out, _ = run("validate", str(tree))
    assert code == 0 and "2 files: 2 valid, 0 invalid" in out
    (tree / "ships" / "a" / "bad.toml").write_text("[machine]\nname = 1\n")
    code, out, _ = run("validate", str(tree), "--format", "json")
    doc = json.loads(out)
    assert code == 2 and doc["summary"] == {"files": 3, "valid": 2, "errors": 1}


def test_init_never_overwrites(tmp_path: Path) -> None:
    target = tmp_path / "ship.toml"
    assert run("init", str(target), "--name", "DG 1")[0] == 0
    first = target.read_text()
    assert run("check", str(target))[0] == 0
    target.write_text("mine")
    code, _, err = run("init", str(target))
    assert code == 2 and "--force" in err and target.read_text() == "mine"
    assert run("init", str(target), "--force")[0] == 0 and target.read_text() != "mine"
    assert 'name = "My generating set"' in target.read_text() and 'name = "DG 1"' in first


def test_schema_command_prints_the_schema() -> None:
    code, out, _ = run("schema")
    assert code == 0 and json.loads(out)["title"]


def test_output_is_never_half_written_when_interrupted(tmp_path: Path) -> None:
    """Kill a run that writes a large report with --output: the file is absent or whole."""
    for i in range(60):
        shutil.copy(PASSING, tmp_path / f"m{i:02d}.toml")
    report = tmp_path / "out" / "report.json"
    report.parent.mkdir()
    report.write_text('{"old": true}\n')
    cmd = [
        sys.executable,
        "-m",
        "dgvib",
        "check",
        str(tmp_path),
        "--format",
        "json",
        "--output",
        str(report),
        "--force",
        "-j",
        "1",
    ]
    for delay in (0.5, 1.0, 1.5):
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        time.sleep(delay)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        content = report.read_text()
        doc = json.loads(content)  # whole: the old report or a complete new one
        assert doc == {"old": True} or doc["summary"]["files"] == 60
    leftovers = [p.name for p in report.parent.iterdir() if p.name != "report.json"]
    assert all(name.startswith(".dgvib-") for name in leftovers)  # only a killed temp file may remain
    for name in leftovers:
        os.unlink(report.parent / name)


def test_show_settings_reads_the_file_on_stdin_too() -> None:
    """The file's own [criteria] are named as its own whether it is named or piped."""
    text = PASSING.read_text(encoding="utf-8").replace("isolation_ratio = 2.5", "isolation_ratio = 3.0")
    assert "isolation_ratio = 3.0" in text
    code, out, _ = run("check", "-", "--stdin-filename", "ship.toml", "--show-settings", input=text.encode())
    assert code == 0
    assert "criteria.isolation_ratio = 3   (machine file)" in out


def test_json_lines_on_stdout_names_a_broken_file_on_stderr(tmp_path: Path) -> None:
    broken = tmp_path / "broken.toml"
    broken.write_text("this is = = not toml\n", encoding="utf-8")
    code, out, err = run("check", str(broken), "--format", "json-lines")
    assert code == 2
    assert json.loads(out.splitlines()[0])["status"] == "error"
    assert "broken.toml" in err and "[E002]" in err
    assert len(err.strip().splitlines()) == 1  # once, as with --output


@pytest.mark.parametrize("selector", ["S9", "X", "S1O1", "", "S1,", "S1,,I"])
def test_a_selector_that_matches_no_check_is_a_usage_error(selector: str) -> None:
    """A typo in --select must not turn the gate green with 'all 0 checks pass'."""
    for option in ("--select", "--ignore"):
        code, out, err = run("check", str(FAILING), option, selector)
        assert code == 2, (option, selector, out)
        assert "selects nothing" in err or "matches no check or warning code" in err


@pytest.mark.parametrize("key", ["select", "ignore"])
def test_a_settings_selector_that_matches_no_check_is_refused(tmp_path: Path, key: str) -> None:
    machine = tmp_path / "ship.toml"
    shutil.copy(FAILING, machine)
    (tmp_path / "dgvib.toml").write_text(f'{key} = ["S9"]\n', encoding="utf-8")
    code, out, err = run("check", str(machine), "--format", "json")
    assert code == 2
    assert "E005" in err and "S9" in err


def test_a_known_prefix_still_selects() -> None:
    code, out, _ = run("check", str(FAILING), "--select", "s1", "--format", "json")
    assert code == 1
    assert {c["code"] for c in records(out)[0]["checks"]} <= {"S101", "S102", "S103"}
