"""Plausibility warnings W101–W108 (analysis/plausibility.py, README "Warning codes").

The slips a mount designer makes, each found by trying them: they analyse without an
error and pass every check, so only a warning tells. Every warning names key and line,
says which slip is likely, reaches every format, and fails only a strict run.
"""

from __future__ import annotations

import copy
import json
import tomllib
from pathlib import Path
from typing import Any

import pytest
import tomli_w
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

import dgvib
from conftest import CONFIGS, load_dict
from dgvib.cli import app
from dgvib.physics.criteria import RUN_WARNINGS, WARNINGS

NINE = CONFIGS / "genset-9l-720.toml"


def nine() -> dict[str, Any]:
    return tomllib.loads(NINE.read_text(encoding="utf-8"))


def mounts_in_n_per_m(doc: dict[str, Any]) -> dict[str, Any]:
    """stiffness = 2.6 (meant 2.6 kN/mm, the 9L example's mounts): the number without its unit, read as N/m."""
    for m in doc["mounts"]:
        m["stiffness"] = 2.6
    return doc


def positions_in_mm(doc: dict[str, Any]) -> dict[str, Any]:
    """Every position in millimetres, read as metres."""
    fr = doc["frame"]
    fr["stations"] = [1e3 * x for x in fr["stations"]]
    for item in (*fr["masses"], *doc["mounts"], doc["rotor"], *doc.get("excitations", [])):
        if "x" in item:
            item["x"] = 1e3 * item["x"]
    return doc


def soft_frame(doc: dict[str, Any]) -> dict[str, Any]:
    doc["frame"]["bending_stiffness"] = [8.0] * len(doc["frame"]["bending_stiffness"])
    return doc


def speed_in_hz(doc: dict[str, Any]) -> dict[str, Any]:
    doc["rotor"]["speed"] = 15
    return doc


def grade_400(doc: dict[str, Any]) -> dict[str, Any]:
    doc["rotor"]["balance_grade"] = 400
    return doc


def rotor_mass_in_tonnes(doc: dict[str, Any]) -> dict[str, Any]:
    doc["rotor"]["mass"] = 12  # meant 12 t
    return doc


def some_mounts_in_n_per_mm(doc: dict[str, Any]) -> dict[str, Any]:
    """Four entries keep "2.6 kN/mm", six read 2600 (meant N/mm) as N/m: ΣC hardly says so."""
    for m in doc["mounts"][4:]:
        m["stiffness"] = 2600
    return doc


def couple_in_newton_millimetres(doc: dict[str, Any]) -> dict[str, Any]:
    """The 1st-order free couple of 25 kN·m given as 2.5e7 (N·mm) and read as N·m: the frame vibrates centimetres."""
    couple = next(e for e in doc["excitations"] if "moment" in e)
    assert couple["moment"] == "25 kN*m"
    couple["moment"] = 2.5e7
    return doc


def static_stiffness_in_mn_per_mm(doc: dict[str, Any]) -> dict[str, Any]:
    """M typed for k: a static stiffness 1000 times the one meant."""
    doc["mounts"][2]["static_stiffness"] = "2.0 MN/mm"
    return doc


def mount_y_in_millimetres(doc: dict[str, Any]) -> dict[str, Any]:
    """The mounts' lateral position 0.7 m given as 700 (mm) and read as metres."""
    for m in doc["mounts"]:
        m["y"] = 700
    return doc


def lateral_stiffness_in_kilonewton_square_metres(doc: dict[str, Any]) -> dict[str, Any]:
    """The frame's lateral E·J written in kN·m² as plain numbers (read as N·m²: 1000 times too soft)."""
    doc["frame"]["lateral_bending_stiffness"] = [v / 1e3 for v in doc["frame"]["lateral_bending_stiffness"]]
    return doc


def loss_factor_in_percent(doc: dict[str, Any]) -> dict[str, Any]:
    doc["mounts"][3]["loss_factor"] = 8
    return doc


def own_mild_load_cases(doc: dict[str, Any]) -> dict[str, Any]:
    """The class rules' cases replaced by one mild heel (a pull request that would drop them unseen)."""
    doc["load_cases"] = [{"name": "slight list", "heel": 3.0}]
    return doc


def rating_in_meganewtons(doc: dict[str, Any]) -> dict[str, Any]:
    """rated_load = "60 MN" for 60 kN: a rating no design reaches, M101 off."""
    doc["mounts"][0]["rated_load"] = "60 MN"
    doc["mounts"][0]["max_load"] = "70 MN"
    return doc


def table_measured_short(doc: dict[str, Any]) -> dict[str, Any]:
    """A maker's stiffness table measured to 20 Hz, taken at the set's modes and orders above it."""
    doc["mounts"][0]["stiffness"] = {"frequency": [2, 20], "value": ["2.4 kN/mm", "2.7 kN/mm"]}
    return doc


def table_reversed(doc: dict[str, Any]) -> dict[str, Any]:
    """A maker's stiffness table with its values in reverse order: stiffness falling with frequency."""
    doc["mounts"][0]["stiffness"] = {"frequency": [2, 300], "value": ["3.0 kN/mm", "2.4 kN/mm"]}
    return doc


#: (slip, the warnings it must raise, the key of the first, words of its hint)
SLIPS = {
    "table-reversed": (table_reversed, {"W119"}, "mounts[0].stiffness", "in the order of the frequencies"),
    "table-short": (table_measured_short, {"W118"}, "mounts[0].stiffness", "extend the table with the maker's data"),
    "rating-mn": (rating_in_meganewtons, {"W117"}, "mounts[0].rated_load", "check its unit: N"),
    "own-load-cases": (own_mild_load_cases, {"W116"}, "load_cases", "the class table asks 15°"),
    "stiffness-4": (mounts_in_n_per_m, {"W104", "W105"}, "mounts[0].stiffness", "did you mean 2.6 kN/mm?"),
    "positions-mm": (positions_in_mm, {"W101", "W102"}, "frame.stations", "did you mean 10.8 m?"),
    "bending-stiffness-8": (soft_frame, {"W108"}, "frame.bending_stiffness", "frame.bending_stiffness"),
    "speed-15": (speed_in_hz, {"W103"}, "rotor.speed", "did you mean 15 Hz (900 rpm)?"),
    "grade-400": (grade_400, {"W106"}, "rotor.balance_grade", "G 400"),
    "loss-factor-8": (loss_factor_in_percent, {"W107"}, "mounts[3].loss_factor", "did you mean 0.08 (8 %)?"),
    "rotor-mass-12": (rotor_mass_in_tonnes, {"W109"}, "rotor.mass", "did you mean 12 t?"),
    "some-mounts-2600": (some_mounts_in_n_per_mm, {"W104"}, "mounts[4].stiffness", "did you mean 2600 N/mm?"),
    "couple-n-mm": (couple_in_newton_millimetres, {"W112"}, "excitations[0].moment", "this load's amplitude"),
    "static-mn-mm": (static_stiffness_in_mn_per_mm, {"W113"}, "mounts[2].static_stiffness", "check its unit"),
    "mount-y-mm": (mount_y_in_millimetres, {"W114"}, "mounts[0].y", "did you mean 0.7 m (700 mm)?"),
    "lateral-kn-m2": (
        lateral_stiffness_in_kilonewton_square_metres,
        {"W115", "W108"},
        "frame.lateral_bending_stiffness[0]",
        "check its unit: N·m²",
    ),
}


def test_the_shipped_examples_raise_no_warning() -> None:
    for path in sorted(CONFIGS.glob("*.toml")):
        if "select" in path.name:
            continue  # mounts left to `dgvib select`
        assert dgvib.analyse(dgvib.load(path)).warnings == (), path.name


@pytest.mark.parametrize("slip", sorted(SLIPS))
def test_each_slip_is_warned_with_key_line_and_hint(slip: str) -> None:
    change, codes, key, hint = SLIPS[slip]
    r = dgvib.analyse(load_dict(change(nine())))
    assert {w.code for w in r.warnings} >= codes, [w.message for w in r.warnings]
    first = next(w for w in r.warnings if w.key == key)
    assert hint in first.message, first.message
    assert first.line is not None and first.line > 0
    # A warning never fails the run by itself.
    assert r.status == "pass" or r.failed


@pytest.mark.parametrize(
    ("fmt", "needle"),
    [
        ("text", "Plausibility warnings"),
        ("json", '"code": "W104"'),
        ("json-lines", '"code":"W104"'),
        ("sarif", '"level": "warning"'),
        ("github", "::warning file="),
        ("junit", 'property name="warning W104"'),
        ("markdown", "### Plausibility warnings"),
    ],
)
def test_warnings_reach_every_format_and_do_not_fail(tmp_path: Path, fmt: str, needle: str) -> None:
    path = tmp_path / "slip.toml"
    path.write_text(tomli_w.dumps(mounts_in_n_per_m(nine())), encoding="utf-8")
    result = CliRunner().invoke(app, ["check", str(path), "--format", fmt], env={"NO_COLOR": "1", "COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    assert needle in result.stdout and "W104" in result.stdout


def test_strict_fails_the_run_and_select_ignore_choose_warnings(tmp_path: Path) -> None:
    path = tmp_path / "slip.toml"
    path.write_text(tomli_w.dumps(loss_factor_in_percent(nine())), encoding="utf-8")
    run = CliRunner().invoke
    assert run(app, ["check", str(path), "-q"]).exit_code == 0
    strict = run(app, ["check", str(path), "-q", "--strict"])
    assert strict.exit_code == 1 and "W107" in strict.stdout
    assert run(app, ["check", str(path), "--strict", "--ignore", "W107"]).exit_code == 0
    chosen = ["check", str(path), "--format", "json", "--select", "W,S101"]
    only = json.loads(run(app, chosen).stdout)["results"][0]
    assert {c["code"] for c in only["checks"]} == {"S101"} and [w["code"] for w in only["warnings"]] == ["W107"]
    # Warnings alone would be a gate that passes every design: refused.
    assert run(app, ["check", str(path), "--select", "W"]).exit_code == 2
    sarif = json.loads(run(app, ["check", str(path), "--format", "sarif", "--strict"]).stdout)
    assert [r["level"] for r in sarif["runs"][0]["results"] if r["ruleId"] == "W107"] == ["error"]
    junit = run(app, ["check", str(path), "--format", "junit", "--strict"]).stdout
    assert '<failure message="mounts[3].loss_factor' in junit and 'type="W107"' in junit
    # The project's `strict = true` does what --strict does (a new folder: settings
    # discovery is cached per folder for the life of the process).
    project = tmp_path / "project"
    project.mkdir()
    (project / "dgvib.toml").write_text("strict = true\n", encoding="utf-8")
    inside = project / "slip.toml"
    inside.write_bytes(path.read_bytes())
    assert run(app, ["check", str(inside), "-q"]).exit_code == 1
    assert run(app, ["check", str(inside), "-q", "--isolated"]).exit_code == 0
    assert run(app, ["check", str(path), "--select", "W10X"]).exit_code == 2


def test_every_warning_code_has_a_slip_here() -> None:
    found: set[str] = set()
    for change, codes, _, _ in SLIPS.values():
        found |= {w.code for w in dgvib.analyse(load_dict(change(nine()))).warnings} & codes
    assert found == {r.code for r in WARNINGS if r.code not in RUN_WARNINGS}  # W110: tests/test_silent_switches.py


@settings(max_examples=25, deadline=None)
@given(factor=st.floats(0.5, 2.0))
def test_any_mount_stiffness_given_in_n_per_m_is_caught(factor: float) -> None:
    """kN/mm values written as plain numbers (N/m): always W104 with the kN/mm hint, however scaled."""
    doc = mounts_in_n_per_m(nine())
    for m in doc["mounts"]:
        m["stiffness"] *= factor
    r = dgvib.analyse(load_dict(doc))
    w104 = [w for w in r.warnings if w.code == "W104"]
    # One per entry, each naming its own key and the slip.
    assert [w.key for w in w104] == [f"mounts[{i}].stiffness" for i in range(len(doc["mounts"]))]
    assert all("kN/mm?" in w.message for w in w104)
    assert "W105" in {w.code for w in r.warnings}


def test_a_plausible_design_near_the_edges_is_not_warned() -> None:
    # Soft but real mounts (sag 48 mm, rigid body at 2.3 Hz) and a slow set (300 rpm): inside every range.
    doc = copy.deepcopy(nine())
    doc["rotor"]["speed"] = 300
    for m in doc["mounts"]:
        m["stiffness"] = "0.8 kN/mm"
        m["static_stiffness"] = "0.6 kN/mm"
        m["stiffness_lateral"] = m["stiffness_longitudinal"] = "0.4 kN/mm"
    r = dgvib.analyse(load_dict(doc))
    assert r.warnings == ()
