"""Every problem in a file is reported, each with file:line:key, in every format (issue 12 point 3).

A file with three mistakes used to report one "(and 2 more problems)": the author fixed
one, ran the gate again, and met the next. Now each is named at its line; beyond 50 a
count. A misspelt key is reported once (as unknown, with its "did you mean"), not again
as its correct name missing.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from typer.testing import CliRunner

from dgvib.cli import app
from dgvib.io.loader import MAX_PROBLEMS

THREE = """[machine]
nmae = "three mistakes"
[frame]
stations = [0.0, 10.0]
mass_per_length = [-5000.0]
bending_stiffness = [5e9]
[[mounts]]
name = "A"
x = 1.0
stiffness = "abc"
count = 2
[[mounts]]
name = "B"
x = 9.0
stiffness = 2e6
count = 0
[rotor]
speed = 720
x = 9.0
unbalance = 0.2
"""
#: (line, key) of each mistake, in file order.
EXPECTED = [
    (2, "machine.nmae"),
    (5, "frame.mass_per_length[0]"),
    (10, "mounts[0].stiffness"),
    (16, "mounts[1].count"),
]


@pytest.fixture
def three(tmp_path: Path) -> Path:
    path = tmp_path / "three.toml"
    path.write_text(THREE, encoding="utf-8")
    return path


def run(*args: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(app, list(args), env={"NO_COLOR": "1"})
    return result.exit_code, result.stdout, result.stderr


def test_stderr_names_every_problem_at_its_line(three: Path) -> None:
    code, _, err = run("check", str(three))
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == len(EXPECTED)
    for line, (n, key) in zip(lines, EXPECTED):
        assert line.startswith(f"dgvib: {three}:{n}: {key}: ") and line.endswith("[E003]")
    assert "did you mean 'name'" in lines[0] and "machine.name" not in err  # misspelt, not also missing


@pytest.mark.parametrize("fmt", ["json", "json-lines", "sarif", "github", "junit", "markdown"])
def test_every_format_carries_every_problem(three: Path, fmt: str) -> None:
    code, out, _ = run("check", str(three), "--format", fmt)
    assert code == 2
    if fmt in ("json", "json-lines"):
        record = json.loads(out)["results"][0] if fmt == "json" else json.loads(out.splitlines()[0])
        problems = record["error"]["problems"]
        assert [(p["line"], p["key"]) for p in problems] == EXPECTED
    elif fmt == "sarif":
        results = json.loads(out)["runs"][0]["results"]
        assert [r["locations"][0]["physicalLocation"]["region"]["startLine"] for r in results] == [
            n for n, _ in EXPECTED
        ]
    elif fmt == "junit":
        error = ET.fromstring(out).find("testsuite/testcase/error")
        assert error is not None
        assert all(f"{three}:{n}" in (error.text or "") and key in (error.text or "") for n, key in EXPECTED)
    else:
        for n, key in EXPECTED:
            assert key in out and f"{n}" in out


def test_beyond_the_limit_a_count(tmp_path: Path) -> None:
    bad = ", ".join(["-1.0"] * (MAX_PROBLEMS + 20))
    text = THREE.replace("mass_per_length = [-5000.0]", f"mass_per_length = [{bad}]").replace(
        "stations = [0.0, 10.0]", "stations = [" + ", ".join(str(float(i)) for i in range(MAX_PROBLEMS + 21)) + "]"
    )
    text = text.replace(
        "bending_stiffness = [5e9]", "bending_stiffness = [" + ", ".join(["5e9"] * (MAX_PROBLEMS + 20)) + "]"
    )
    path = tmp_path / "many.toml"
    path.write_text(text, encoding="utf-8")
    code, _, err = run("check", str(path))
    lines = err.strip().splitlines()
    # MAX_PROBLEMS problems, then one line with the count of the rest.
    assert code == 2 and len(lines) == MAX_PROBLEMS + 1
    assert lines[-1].endswith(f"and {1 + MAX_PROBLEMS + 20 + 2 - MAX_PROBLEMS} more problems [E003]")  # 73 in all


def test_every_cross_field_problem_at_once(tmp_path: Path) -> None:
    """Duplicate names and positions off the frame: all of them in one run, each at its line."""
    text = """[machine]
name = "dups"
[frame]
stations = [0.0, 10.0]
mass_per_length = [5000.0]
bending_stiffness = [5e9]
[[frame.masses]]
name = "gen"
x = 5.0
mass = 100
[[frame.masses]]
name = "gen"
x = 15.0
mass = 100
[[mounts]]
name = "M"
x = 1.0
stiffness = 2e6
count = 2
[[mounts]]
name = "M"
x = 9.0
stiffness = 2e6
count = 2
[rotor]
speed = 720
x = 12.0
unbalance = 0.2
"""
    path = tmp_path / "dups.toml"
    path.write_text(text, encoding="utf-8")
    code, _, err = run("check", str(path))
    keys = [line.split(": ")[2] for line in err.strip().splitlines()]  # dgvib: FILE:LINE: KEY: …
    assert code == 2
    assert keys == ["frame.masses[1].name", "frame.masses[1].x", "mounts[1].name", "rotor.x"]


def test_field_and_cross_field_problems_in_one_run(tmp_path: Path) -> None:
    """A negative mass per length, a duplicate name and two positions off the frame: one run, all four."""
    text = THREE.replace('nmae = "three mistakes"', 'name = "mixed"').replace('stiffness = "abc"', "stiffness = 2e6")
    text = text.replace('name = "B"', 'name = "A"').replace("count = 0", "count = 2")
    text = text.replace("[rotor]\nspeed = 720\nx = 9.0", '[rotor]\nspeed = 720\nx = "12 m"')
    text = text.replace("x = 9.0\nstiffness = 2e6\ncount = 2", "x = 19.0\nstiffness = 2e6\ncount = 2")
    path = tmp_path / "mixed.toml"
    path.write_text(text, encoding="utf-8")
    code, _, err = run("check", str(path))
    keys = [line.split(": ")[2] for line in err.strip().splitlines()]
    assert code == 2
    assert keys == ["frame.mass_per_length[0]", "mounts[1].name", "mounts[1].x", "rotor.x"], err


def test_waiver_group_and_pitch_problems_beside_a_field_error(tmp_path: Path) -> None:
    """A waiver naming no excitation, a select group naming no mount group, mounts that leave
    pitch free and a bad count: one run, all of them (they were judged only once every field read)."""
    text = """[machine]
name = "all at once"
[frame]
stations = [0.0, 10.0]
mass_per_length = [5000.0]
bending_stiffness = [5e9]
[[mounts]]
name = "A"
x = 5.0
stiffness = 2e6
count = 0
group = "g"
[[mounts]]
name = "B"
x = "5 m"
stiffness = 2e6
group = "g"
[rotor]
speed = 720
x = 9.0
unbalance = 0.2
[[waivers]]
code = "S203"
reason = "signed off"
approved_by = "QA"
expires = 2030-01-01
excitation = "firing"
[[select.group]]
name = "h"
[[select.group]]
name = "g"
x_options = [[1.0, 2.0, 3.0]]
"""
    path = tmp_path / "all.toml"
    path.write_text(text, encoding="utf-8")
    code, _, err = run("check", str(path))
    keys = [line.split(": ")[2] for line in err.strip().splitlines()]
    assert code == 2
    assert sorted(keys) == sorted(
        ["mounts", "mounts[0].count", "waivers[0].excitation", "select.group[0].name", "select.group[1].x_options[0]"]
    ), err
    assert "nothing restrains pitch" in err and "no excitation named 'firing'" in err


def test_a_value_that_does_not_read_is_not_judged_again(tmp_path: Path) -> None:
    """A mount group or excitation name that is not a string leaves the rules that need it unjudged:
    one problem, not a second, misleading one."""
    text = THREE.replace('nmae = "three mistakes"', 'name = "x"').replace('stiffness = "abc"', "stiffness = 2e6")
    text = text.replace("count = 0", "count = 2\ngroup = 7") + '[[select.group]]\nname = "g"\n'
    path = tmp_path / "one.toml"
    path.write_text(text, encoding="utf-8")
    code, _, err = run("check", str(path))
    keys = [line.split(": ")[2] for line in err.strip().splitlines()]
    assert code == 2 and keys == ["frame.mass_per_length[0]", "mounts[1].group"], err


def test_rules_within_a_table_beside_its_invalid_keys(tmp_path: Path) -> None:
    """Stations out of order beside a negative mass per length, and two unbalance forms beside a speed
    in kg: a table's own rules are judged even while one of its keys is invalid."""
    text = (Path(__file__).parents[1] / "configs" / "uniform-beam.toml").read_text(encoding="utf-8")
    text = text.replace("stations = [0.0, 10.0]", "stations = [0.0, 10.0, 9.0]")
    text = text.replace("mass_per_length = [5000.0]", "mass_per_length = [5000.0, -1]")
    text = text.replace("unbalance = 0.2 ", "unbalance = 0.2\nmass = 100 ").replace("speed = 720 ", 'speed = "720 kg" ')
    path = tmp_path / "tables.toml"
    path.write_text(text, encoding="utf-8")
    code, _, err = run("check", str(path))
    keys = [line.split(": ")[2] for line in err.strip().splitlines()]
    assert code == 2
    for key in ("frame.stations[2]", "frame.mass_per_length[1]", "frame.bending_stiffness", "rotor.speed"):
        assert key in keys, (key, err)
    assert "rotor.unbalance" in keys and "not both" in err


def test_a_misspelt_key_is_not_reported_missing_by_a_table_rule(tmp_path: Path) -> None:
    text = (Path(__file__).parents[1] / "configs" / "uniform-beam.toml").read_text(encoding="utf-8")
    text = text.replace("unbalance = 0.2 ", "unbalence = 0.2 ").replace("count = 2\n", "count = 0\n", 1)
    path = tmp_path / "misspelt.toml"
    path.write_text(text, encoding="utf-8")
    code, _, err = run("check", str(path))
    keys = [line.split(": ")[2] for line in err.strip().splitlines()]
    assert code == 2 and sorted(keys) == ["mounts[0].count", "rotor.unbalence"], err


def test_catalogue_names_unique_beside_a_bad_stiffness(tmp_path: Path) -> None:
    text = (Path(__file__).parents[1] / "configs" / "catalogues" / "illustrative-conical.toml").read_text(
        encoding="utf-8"
    )
    first = text.index('name = "ILY-16-NR"')
    text = text[:first] + 'name = "ILY-10-NR"' + text[first + len('name = "ILY-16-NR"') :]
    text = text.replace('stiffness = "4 kN/mm"', 'stiffness = "abc"', 1)
    path = tmp_path / "catalogue.toml"
    path.write_text(text, encoding="utf-8")
    code, out, err = run("validate", str(path))
    assert code == 2
    assert "mount[0].stiffness" in out + err and "mount[1].name: duplicate type name 'ILY-10-NR'" in out + err
