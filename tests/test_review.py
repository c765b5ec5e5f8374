"""The review essentials (issue 16 point 5): the inputs that produced a result, echoed in every report.

References: the machine file itself (every [[mounts]] entry as tomllib reads it, in SI where the file
gives plain numbers), the file's SHA-256 by hashlib, and the [review] strings as written.
"""

from __future__ import annotations

import hashlib
import json
import tomllib
from pathlib import Path

import pytest
from typer.testing import CliRunner

from dgvib.cli import app

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = sorted(p for p in (ROOT / "configs").glob("*.toml"))
REVIEW = '\n[review]\nproject = "Hull 1234 ::error x"\nrevision = "B [bold]2[/]"\nauthor = "A. Designer"\nchecked_by = "C. Checker"\n'


def run(*args: str) -> str:
    result = CliRunner().invoke(app, list(args), env={"NO_COLOR": "1", "COLUMNS": "160"})
    assert result.exit_code in (0, 1), result.output
    return result.stdout


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_json_echoes_every_mount_entry_as_given(path: Path) -> None:
    doc = tomllib.loads(path.read_text(encoding="utf-8"))
    record = json.loads(run("check", str(path), "--format", "json"))["results"][0]
    mounts = record["inputs"]["mounts"]
    assert [m["name"] for m in mounts] == [m["name"] for m in doc["mounts"]]
    for given, echoed in zip(doc["mounts"], mounts):
        for key, value in given.items():
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                assert echoed[key] == pytest.approx(value, rel=1e-12), key
            else:
                assert key in echoed, key
    assert record["inputs"]["machine"]["sections"] == len(doc["frame"]["stations"]) - 1
    assert record["inputs"]["model"]["bending_modes"] == doc.get("model", {}).get("bending_modes", "auto")


def test_review_fields_head_the_reports_and_stay_inert(tmp_path: Path) -> None:
    path = tmp_path / "ship.toml"
    path.write_text((ROOT / "configs" / "genset-9l-720.toml").read_text(encoding="utf-8") + REVIEW, encoding="utf-8")
    text = run("check", str(path))
    head = text.splitlines()[:4]
    assert any(
        "project Hull 1234 ::error x; revision B [bold]2[/]; author A. Designer; checked by C. Checker" in line
        for line in head
    )
    assert not any(line.startswith("::") for line in text.splitlines())
    record = json.loads(run("check", str(path), "--format", "json"))["results"][0]
    assert record["inputs"]["review"] == {
        "project": "Hull 1234 ::error x",
        "revision": "B [bold]2[/]",
        "author": "A. Designer",
        "checked_by": "C. Checker",
    }
    html_path = tmp_path / "review.html"
    CliRunner().invoke(app, ["report", str(path), "-o", str(html_path)])
    page = html_path.read_text(encoding="utf-8")
    assert "Checked by: <strong>C. Checker</strong>" in page and "<h3>Inputs</h3>" in page
    assert "B [bold]2[/]" in page


def test_verbose_text_echoes_the_inputs_with_the_files_hash(tmp_path: Path) -> None:
    path = ROOT / "configs" / "genset-9l-720.toml"
    sha = hashlib.sha256(path.read_bytes()).hexdigest()
    plain, verbose = run("check", str(path)), run("check", str(path), "--verbose")
    assert "Inputs (SHA-256" not in plain
    assert f"Inputs (SHA-256 of the file {sha})" in verbose
    doc = tomllib.loads(path.read_text(encoding="utf-8"))
    echoed = verbose[verbose.index("Inputs (SHA-256") :]
    for m in doc["mounts"]:
        assert f"\n{m['name']} " in echoed
    assert "criteria: separation 0.2, isolation_ratio 2.5" in echoed


def test_a_review_key_that_does_not_exist_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "ship.toml"
    path.write_text(
        (ROOT / "configs" / "genset-9l-720.toml").read_text(encoding="utf-8") + '\n[review]\nchecker = "X"\n',
        encoding="utf-8",
    )
    result = CliRunner().invoke(app, ["check", str(path)])
    assert result.exit_code == 2 and "review.checker" in result.output
