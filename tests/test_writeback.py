"""`select --write` and `calibrate --write` change only the values they set (io/writeback.py).

The user's file keeps its comments, key order and array layout; the numbers set are
written with 7 significant digits, and `check` on the written file reproduces what
the command reported.
"""

from __future__ import annotations

import difflib
import json
import math
import re
import tomllib
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from conftest import CONFIGS
from dgvib.cli import app
from dgvib.io.writeback import DIGITS, number_text, rewritten, rounded

TEMPLATE = CONFIGS / "genset-9l-720-select.toml"
CATALOGUE = CONFIGS / "catalogues" / "illustrative-conical.toml"
NINE = CONFIGS / "genset-9l-720.toml"
SET_BY_SELECT = {"type", "stiffness", "loss_factor", "static_stiffness", "rated_load", "max_deflection", "x"}
NUMBER = re.compile(r"(?<![\w.])[-+]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")


def comments(text: str) -> list[str]:
    return [line[line.index("#") :] for line in text.splitlines() if "#" in line and '"' not in line.split("#")[0]]


def changed_lines(before: str, after: str) -> tuple[list[str], list[str]]:
    """The removed and the added lines of a line diff."""
    diff = list(difflib.ndiff(before.splitlines(), after.splitlines()))
    return [d[2:] for d in diff if d.startswith("- ")], [d[2:] for d in diff if d.startswith("+ ")]


def significant(token: str) -> int:
    mantissa = token.lower().split("e")[0].lstrip("+-").replace(".", "").lstrip("0")
    return len(mantissa.rstrip("0")) or 1


@given(st.floats(min_value=1e-9, max_value=1e12))
def test_numbers_are_short_and_exactly_what_is_held(value: float) -> None:
    text = number_text(value)
    assert float(text) == rounded(value)
    assert significant(text) <= DIGITS
    assert math.isclose(float(text), value, rel_tol=0.5 * 10 ** (1 - DIGITS))
    assert tomllib.loads(f"v = {text}")["v"] == rounded(value)  # valid TOML, a float


def test_nothing_to_set_leaves_the_text_byte_for_byte() -> None:
    text = NINE.read_text(encoding="utf-8")
    assert rewritten(text, {}) == text


def test_select_write_changes_only_the_chosen_mounts(tmp_path: Path) -> None:
    out = tmp_path / "best.toml"
    run = CliRunner().invoke(
        app, ["select", str(TEMPLATE), "-c", str(CATALOGUE), "--write", str(out), "--format", "json", "-j", "1"]
    )
    assert run.exit_code == 0, run.output
    before, after = TEMPLATE.read_text(encoding="utf-8"), out.read_text(encoding="utf-8")
    assert comments(after) == comments(before)  # every comment, in order
    removed, added = changed_lines(before, after)
    keys = {line.split("=")[0].strip() for line in [*removed, *added]}
    assert keys <= SET_BY_SELECT, keys
    for line in added:
        for token in NUMBER.findall(line.split("=", 1)[1]):
            assert significant(token) <= DIGITS, line
    # check on the written file gives the design select reported, to the last digit.
    best = json.loads(run.stdout)["designs"][0]
    check = CliRunner().invoke(app, ["check", str(out), "--format", "json"])
    record = json.loads(check.stdout)["results"][0]
    assert record["frequencies_hz"] == best["frequencies_hz"] and record["checks"] == best["checks"]


def test_calibrate_write_changes_only_the_stiffnesses(tmp_path: Path) -> None:
    out = tmp_path / "calibrated.toml"
    freqs = "4.3,4.4"
    run = CliRunner().invoke(
        app, ["calibrate", str(NINE), "--frequencies", freqs, "--write", str(out), "--format", "json", "--force"]
    )
    assert out.exists(), run.output
    before, after = NINE.read_text(encoding="utf-8"), out.read_text(encoding="utf-8")
    assert comments(after) == comments(before)
    assert len(after.splitlines()) == len(before.splitlines())  # arrays keep their lines
    removed, added = changed_lines(before, after)
    # a spatial file: the lateral and longitudinal stiffness scale with the vertical one
    keys = ("stiffness", "stiffness_lateral", "stiffness_longitudinal")
    assert all(line.strip().startswith(tuple(f"{k} =" for k in keys)) or NUMBER.search(line) for line in added)
    assert all("stiffness" in line or line.strip()[0].isdigit() for line in removed), removed
    old, new = tomllib.loads(before), tomllib.loads(after)
    for doc in (old, new):
        del doc["frame"]["bending_stiffness"]
        for m in doc["mounts"]:
            for k in keys:
                m.pop(k, None)
    assert old == new
    # The written file analyses to the frequencies calibrate reported after the fit.
    reported = json.loads(run.stdout)["frequencies"]["full_fe_after"]
    check = json.loads(CliRunner().invoke(app, ["check", str(out), "--format", "json"]).stdout)
    assert check["results"][0]["frequencies_hz"]["full_fe"] == reported


def test_a_crlf_file_stays_crlf_throughout() -> None:
    """The keys select adds (a new mount key, a changed array) end their lines as the file's others do."""
    text = TEMPLATE.read_text(encoding="utf-8").replace("\n", "\r\n")
    out = rewritten(text, {("mounts", 0, "stiffness"): 1.5e6, ("mounts", 0, "loss_factor"): 0.12})
    assert out.count("\n") == out.count("\r\n") and out.count("\n") >= text.count("\n")
    assert tomllib.loads(out)["mounts"][0]["stiffness"] == 1.5e6
    lf = NINE.read_text(encoding="utf-8")
    assert "\r" not in rewritten(lf, {("mounts", 0, "stiffness"): 1.5e6})


@settings(max_examples=60, deadline=None)
@given(st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=30))
def test_a_written_name_reads_back_and_hides_nothing(name: str) -> None:
    """A catalogue type name with bidi overrides, controls or quotes: the same value for a parser, and
    every such character an escape in the file (a reviewer sees it)."""
    from dgvib.inert import _dangerous

    out = rewritten('[[mounts]]\nname = "a"\ntype = "x"  # chosen\n', {("mounts", 0, "type"): name})
    assert tomllib.loads(out)["mounts"][0]["type"] == name
    assert not any(_dangerous(ch) for ch in out if ch not in "\n")
    assert "# chosen" in out
