"""Selection templates in directory searches: skipped like catalogues, listed by --verbose, E006 when named.

A selection template is a machine file whose every ``[[mounts]]`` entry is a
group without stiffness: input for ``dgvib select``, which writes the checkable
design. A directory search skips it (as it skips mount catalogues); named on the
command line it is an input error of its own, E006, that says what to do.
"""

from __future__ import annotations

import json
import shutil
import tomllib
from pathlib import Path
from typing import Any

import pytest
import tomli_w
from typer.testing import CliRunner

from dgvib.cli import app
from dgvib.errors import ERROR_CODES
from dgvib.io.discover import Skipped, targets

ROOT = Path(__file__).resolve().parent.parent
CONFIGS = ROOT / "configs"
PASSING = CONFIGS / "genset-9l-720.toml"
SELECTABLE = CONFIGS / "genset-9l-720-select.toml"
CATALOGUE = CONFIGS / "catalogues" / "illustrative-conical.toml"

runner = CliRunner()


def run(*args: str, input: bytes | None = None) -> tuple[int, str, str]:
    result = runner.invoke(app, list(args), input=input, env={"CI": "", "GITHUB_ACTIONS": ""})
    assert "Traceback" not in result.output
    return result.exit_code, result.stdout, result.stderr


def selectable() -> dict[str, Any]:
    with open(SELECTABLE, "rb") as fh:
        return tomllib.load(fh)


def template() -> dict[str, Any]:
    """The selection example with every mount's stiffness left to `dgvib select`."""
    doc = selectable()
    for m in doc["mounts"]:
        assert m.get("group"), "the selection example groups every mount"
        m.pop("stiffness", None)
    return doc


@pytest.fixture
def tree(tmp_path: Path) -> Path:
    (tmp_path / "ships").mkdir()
    shutil.copy(PASSING, tmp_path / "ships" / "dg1.toml")
    (tmp_path / "ships" / "dg1-select.toml").write_text(tomli_w.dumps(template()))
    shutil.copy(CATALOGUE, tmp_path / "mounts.toml")
    return tmp_path


def files_of(stdout: str) -> list[str]:
    return [Path(r["file"]).name for r in json.loads(stdout)["results"]]


def test_a_directory_search_skips_templates_and_catalogues(tree: Path) -> None:
    code, out, err = run("check", str(tree), "--format", "json")
    assert files_of(out) == ["dg1.toml"]
    assert code == 0, err
    assert "skipped" not in err  # only --verbose lists them


def test_verbose_lists_what_was_skipped_and_why(tree: Path) -> None:
    code, _, err = run("check", str(tree), "--verbose", "--format", "json")
    assert code == 0
    lines = [line for line in err.splitlines() if line.startswith("dgvib: skipped ")]
    assert len(lines) == 2  # one line per file
    (template_line,) = [line for line in lines if "dg1-select.toml" in line]
    (catalogue_line,) = [line for line in lines if "mounts.toml" in line]
    assert "selection template" in template_line and "dgvib select" in template_line
    assert "mount catalogue" in catalogue_line


def test_a_named_template_is_e006_saying_to_run_select(tree: Path) -> None:
    named = tree / "ships" / "dg1-select.toml"
    code, out, err = run("check", str(named), "--format", "json")
    assert code == 2
    (record,) = json.loads(out)["results"]
    assert record["status"] == "error" and record["error"]["code"] == "E006"
    assert "dgvib select" in record["error"]["message"] and str(named) in record["error"]["message"]
    assert "[E006]" in err
    assert "E006" in ERROR_CODES


def test_a_template_on_stdin_is_e006_too(tree: Path) -> None:
    raw = (tree / "ships" / "dg1-select.toml").read_bytes()
    code, out, _ = run("check", "-", "--stdin-filename", "t.toml", "--format", "json", input=raw)
    assert code == 2 and json.loads(out)["results"][0]["error"]["code"] == "E006"


def test_validate_still_validates_templates(tree: Path) -> None:
    """A template is a valid machine description; only the check has nothing to evaluate."""
    code, out, _ = run("validate", str(tree / "ships"))
    assert code == 0
    assert "dg1-select.toml: valid" in out and "dg1.toml: valid" in out


def test_only_a_template_in_a_directory_says_why_nothing_was_found(tmp_path: Path) -> None:
    (tmp_path / "t.toml").write_text(tomli_w.dumps(template()))
    code, _, err = run("check", str(tmp_path))
    assert code == 2
    assert "no machine files" in err and "template" in err and "--verbose" in err


def test_grouped_mounts_with_stiffness_are_a_design_to_check(tmp_path: Path) -> None:
    """The selection example has its current stiffnesses: it is checked, not skipped."""
    (tmp_path / "m.toml").write_text(tomli_w.dumps(selectable()))
    assert [t.path for t in targets([str(tmp_path)])] == [str(tmp_path / "m.toml")]


def test_a_partial_template_is_not_skipped(tmp_path: Path) -> None:
    """Only a file whose mounts ALL wait for `dgvib select` is a template; one fixed mount makes it a design."""
    doc = template()
    doc["mounts"][0]["stiffness"] = "2.6 kN/mm"
    (tmp_path / "m.toml").write_text(tomli_w.dumps(doc))
    skipped: list[Skipped] = []
    assert [t.path for t in targets([str(tmp_path)], skipped=skipped)] == [str(tmp_path / "m.toml")]
    assert skipped == []


def test_inline_mount_tables_are_recognised(tmp_path: Path) -> None:
    doc = template()
    text = tomli_w.dumps({k: v for k, v in doc.items() if k != "mounts"})
    inline = ", ".join("{ " + tomli_w.dumps(m).strip().replace("\n", ", ") + " }" for m in doc["mounts"])
    (tmp_path / "t.toml").write_text(f"mounts = [{inline}]\n" + text)
    assert tomllib.loads((tmp_path / "t.toml").read_text())["mounts"] == doc["mounts"]
    skipped: list[Skipped] = []
    found = targets([str(tmp_path)], skipped=skipped)
    assert found[0].error is not None  # nothing left to check
    assert [(Path(s.path).name, s.kind) for s in skipped] == [("t.toml", "template")]


def test_the_word_group_alone_makes_no_template(tmp_path: Path) -> None:
    text = PASSING.read_text().replace("[machine]", '# group = "x"\n[machine]', 1)
    (tmp_path / "m.toml").write_text(text)
    assert len(targets([str(tmp_path)])) == 1 and targets([str(tmp_path)])[0].error is None


def test_checking_the_configs_folder_evaluates_every_file() -> None:
    """`dgvib check configs/` has no input error, whatever the selection example holds."""
    code, out, err = run("check", str(CONFIGS), "--format", "json")
    assert code in (0, 1), err
    assert all(r["status"] != "error" for r in json.loads(out)["results"])
