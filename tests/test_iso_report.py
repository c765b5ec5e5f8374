"""ISO 8528-9 evaluation in `dgvib check`: the numbers follow from the forced response."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

import dgvib

CONFIGS = Path(__file__).resolve().parent.parent / "configs"
# The rotor unbalance alone: the engine couples' load keys removed (one harmonic).
BASE = re.sub(
    r"(?m)^(moment = .*|x = 3\.6|speed_law = .*)$", "", (CONFIGS / "genset-9l-720.toml").read_text(encoding="utf-8")
)


def with_power(power: str | None, speed: float = 720.0) -> dgvib.Result:
    text = re.sub(r"(?m)^power = .*$", "" if power is None else f"power = {power}", BASE, count=1)
    text = re.sub(r"(?m)^speed = .*$", f"speed = {speed}", text, count=1)
    return dgvib.analyse(dgvib.loads(text))


def test_values_follow_from_the_largest_deflection() -> None:
    r = with_power("4500")
    iso = r.iso8528
    assert iso is not None and iso.row == "≤ 720 r/min, > 1000 kW" and not iso.uncertain
    omega = 2 * math.pi * 720 / 60
    d_rms = r.response.max_deflection / math.sqrt(2)  # one harmonic: r.m.s. = 0-peak / √2
    v = iso.values
    assert v["displacement_mm"]["value"] == pytest.approx(d_rms * 1e3, rel=1e-12)
    assert v["velocity_mm_s"]["value"] == pytest.approx(omega * d_rms * 1e3, rel=1e-12)
    assert v["acceleration_m_s2"]["value"] == pytest.approx(omega**2 * d_rms, rel=1e-12)
    # docs/standards.md §1.1, "≤ 720 / > 1000" row: velocity E 45, G1 15, G2 20 mm/s.
    assert (v["velocity_mm_s"]["engine"], v["velocity_mm_s"]["value1"], v["velocity_mm_s"]["value2"]) == (45, 15, 20)
    assert v["velocity_mm_s"]["generator"] == "acceptable"


def test_no_power_no_evaluation() -> None:
    assert with_power(None).iso8528 is None


def test_no_row_is_said_not_guessed() -> None:
    iso = with_power("500").iso8528  # ≤ 720 r/min below 1000 kW: not in the reproduction
    assert iso is not None and iso.row is None and iso.note == "no ISO 8528-9 row"
    assert all(v["generator"] == "not given" for v in iso.values.values())


def test_uncertain_row_is_flagged() -> None:
    iso = with_power("4500", speed=750).iso8528
    assert iso is not None and iso.row == "720 < n < 1300 r/min, > 1000 kW" and iso.uncertain
    assert iso.values["velocity_mm_s"]["engine"] is None


def test_power_unit_string() -> None:
    assert with_power('"4.5 MW"').iso8528 == with_power("4500").iso8528
