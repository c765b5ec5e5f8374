"""ISO 8528-9 limit table, row selection at band boundaries, r.m.s. and unit conversions.

Expected limits come from the repository's own ``docs/standards.md`` §1.1 (ISO 8528-9 as
reproduced in Lloyd's Register, *Ship Vibration and Noise Guidance Notes*, ch. 7,
Table 7.5.1): its markdown table is parsed here, and the code's table is checked
against it cell by cell, never against the module's own output. The remaining tests
(band boundaries, missing rows, r.m.s., conversions, verdicts) are independent of the
page and pin figures from it by hand.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from dgvib.physics.response import overall_rms
from dgvib.standards import iso8528
from dgvib.standards.iso8528 import (
    ISO8528_TABLE,
    acceleration_from_displacement,
    acceleration_from_velocity,
    displacement_from_acceleration,
    displacement_from_velocity,
    evaluate,
    limit_row,
    velocity_from_acceleration,
    velocity_from_displacement,
)

#: The page that documents the table, in this repository (not an outside copy).
STANDARDS = Path(__file__).resolve().parent.parent / "docs/standards.md"

#: Column headings of the table in docs/standards.md §1.1, in order.
HEADER = (
    "speed n (r/min)",
    "rated power P (kW)",
    "displacement E / G1 / G2 (mm)",
    "velocity E / G1 / G2 (mm/s)",
    "acceleration E / G1 / G2 (m/s²)",
)


def _cells(line: str) -> list[str]:
    return [c.strip() for c in line.strip().strip("|").split("|")]


def table_lines(markdown: str) -> list[str]:
    """The body rows of the ISO 8528-9 limit table of docs/standards.md.

    The table is the one whose header row is :data:`HEADER`; its body is every
    table line after the separator, up to the first line that is not a table row.
    """
    lines = markdown.splitlines()
    starts = [i for i, ln in enumerate(lines) if ln.startswith("|") and tuple(_cells(ln)) == HEADER]
    assert len(starts) == 1, f"{STANDARDS}: expected one table with header {HEADER}, found {len(starts)}"
    i = starts[0] + 1
    assert set(lines[i].replace("|", "").strip()) <= {"-", ":", " "}, f"{STANDARDS}: no separator after the header"
    body = []
    for ln in lines[i + 1 :]:
        if not ln.startswith("|"):
            break
        body.append(ln)
    return body


def _cell(text: str) -> tuple[float | None, ...]:
    parts = [p.strip().replace("(by agreement)", "").strip() for p in text.split("/")]
    return tuple(None if p in ("–", "(see note)") else float(p) for p in parts)


def parse_table(lines: list[str]) -> dict[tuple[str, str], dict[str, object]]:
    rows: dict[tuple[str, str], dict[str, object]] = {}
    for line in lines:
        speed, power, disp, vel, acc = _cells(line)
        assert (speed, power) not in rows, f"duplicate row {speed}, {power}"
        rows[(speed, power)] = {
            "displacement": _cell(disp),
            "velocity": _cell(vel),
            "acceleration": _cell(acc),
            "by_agreement": "by agreement" in line,
            "see_note": "see note" in line,
        }
    return rows


STANDARDS_TEXT = STANDARDS.read_text(encoding="utf-8")
EXPECTED = parse_table(table_lines(STANDARDS_TEXT))


def test_docs_table_is_complete_and_names_its_source() -> None:
    # Eight rows in the reproduction, each with three figures (E / G1 / G2) per quantity.
    assert len(EXPECTED) == 8
    for key, row in EXPECTED.items():
        for quantity in ("displacement", "velocity", "acceleration"):
            cells = row[quantity]
            assert isinstance(cells, tuple) and len(cells) == 3, (key, quantity)
    section = STANDARDS_TEXT[STANDARDS_TEXT.index("## 1. ISO 8528-9") : STANDARDS_TEXT.index("## 2. ")]
    assert "Lloyd's Register" in section and "Table 7.5.1" in section


def test_table_has_exactly_the_reproduced_rows() -> None:
    assert [(r.speed_band, r.power_band) for r in ISO8528_TABLE] == list(EXPECTED)


@pytest.mark.parametrize("key", list(EXPECTED), ids=lambda k: f"{k[0]} {k[1]}")
def test_every_cell_matches_docs_standards_md(key: tuple[str, str]) -> None:
    row = {(r.speed_band, r.power_band): r for r in ISO8528_TABLE}[key]
    expected = EXPECTED[key]
    for quantity in ("displacement", "velocity", "acceleration"):
        lim = getattr(row, quantity)
        assert (lim.engine, lim.value1, lim.value2) == expected[quantity], quantity
    assert row.by_agreement == expected["by_agreement"]
    assert row.uncertain == expected["see_note"]


def test_uncertain_row_is_flagged_with_blank_engine_cells() -> None:
    row = limit_row(1000, 2000)
    assert row is not None
    assert (row.speed_band, row.power_band) == ("720 < n < 1300", "> 1000")
    assert row.uncertain and row.note
    assert row.displacement.engine is None and row.velocity.engine is None and row.acceleration.engine is None
    # Generator values are given (docs/standards.md §1.1: 0.29 / 0.35 mm, 18 / 22 mm/s, 11 / 14 m/s²).
    assert (row.velocity.value1, row.velocity.value2) == (18.0, 22.0)
    assert sum(r.uncertain for r in ISO8528_TABLE) == 1


def _band(speed: float, power: float) -> tuple[str, str] | None:
    row = limit_row(speed, power)
    return None if row is None else (row.speed_band, row.power_band)


@pytest.mark.parametrize(
    ("speed", "power", "band"),
    [
        # speed boundaries (docs/standards.md §1.3: 720 r/min is "≤ 720", 750 is "720 < n < 1300")
        (720, 1500, ("≤ 720", "> 1000")),
        (719.9999, 1500, ("≤ 720", "> 1000")),
        (100, 1500, ("≤ 720", "> 1000")),
        (720.0001, 1500, ("720 < n < 1300", "> 1000")),
        (750, 1500, ("720 < n < 1300", "> 1000")),
        (1299.9999, 500, ("720 < n < 1300", "200–1000")),
        (1300, 500, ("1300 ≤ n < 2000", "> 200")),
        (1999.9999, 500, ("1300 ≤ n < 2000", "> 200")),
        (2000, 500, ("2000–3600", "> 40")),
        (3600, 500, ("2000–3600", "> 40")),
        (3600.0001, 500, None),
        # power boundaries: "a–b" is a < P ≤ b, "≤ 40" inclusive
        (3000, 40, ("2000–3600", "≤ 40")),
        (3000, 40.0001, ("2000–3600", "> 40")),
        (1500, 40, None),
        (1500, 40.0001, ("1300 ≤ n < 2000", "40–100")),
        (1500, 100, ("1300 ≤ n < 2000", "40–100")),
        (1500, 100.0001, ("1300 ≤ n < 2000", "100–200")),
        (1500, 200, ("1300 ≤ n < 2000", "100–200")),
        (1500, 200.0001, ("1300 ≤ n < 2000", "> 200")),
        (1000, 200, None),
        (1000, 200.0001, ("720 < n < 1300", "200–1000")),
        (1000, 1000, ("720 < n < 1300", "200–1000")),
        (1000, 1000.0001, ("720 < n < 1300", "> 1000")),
        (720, 1000, None),
        (720, 1000.0001, ("≤ 720", "> 1000")),
    ],
)
def test_row_selection_at_band_boundaries(speed: float, power: float, band: tuple[str, str] | None) -> None:
    assert _band(speed, power) == band


@pytest.mark.parametrize(("speed", "power"), [(720, 500), (600, 10), (750, 100), (1500, 20), (5000, 500)])
def test_missing_rows_return_none(speed: float, power: float) -> None:
    assert limit_row(speed, power) is None
    assert iso8528.NO_ROW == "no ISO 8528-9 row"


@pytest.mark.parametrize(("speed", "power"), [(0, 100), (-720, 100), (720, 0), (math.nan, 100), (720, math.inf)])
def test_bad_speed_or_power_raises(speed: float, power: float) -> None:
    with pytest.raises(ValueError):
        limit_row(speed, power)


def test_overall_rms_against_hand_computation() -> None:
    # 3 and 4 mm/s 0-peak at 12 and 54 Hz: r.m.s. 3/√2, 4/√2 → overall sqrt(9/2 + 16/2) = 5/√2.
    assert overall_rms([3.0, 4.0], [12.0, 54.0]) == pytest.approx(5.0 / math.sqrt(2.0), rel=1e-15)
    # a single harmonic: r.m.s. = 0-peak / √2
    assert overall_rms([10.0], [50.0]) == pytest.approx(5.0 * math.sqrt(2.0), rel=1e-15)
    # several points at once (axis 0 over harmonics); sign of an amplitude does not matter
    out = overall_rms([[1.0, 2.0], [2.0, -2.0], [2.0, 1.0]], [6.0, 12.0, 54.0])
    np.testing.assert_allclose(out, [3.0 / math.sqrt(2.0), 3.0 / math.sqrt(2.0)], rtol=1e-15)


@pytest.mark.parametrize(("amps", "freqs"), [([1.0, 2.0], [12.0]), ([1.0], [-1.0]), ([1.0], [math.nan])])
def test_overall_rms_rejects_bad_input(amps: list[float], freqs: list[float]) -> None:
    with pytest.raises(ValueError):
        overall_rms(amps, freqs)


def test_unit_conversions_against_closed_forms() -> None:
    # 0.1 mm at 12 Hz (720 r/min): v = 2π·12·0.1 = 2.4π mm/s, a = (24π)²·0.1 = 57.6π² mm/s²
    f, d = 12.0, 0.1
    w = 2.0 * math.pi * f
    assert velocity_from_displacement(d, f) == pytest.approx(2.4 * math.pi, rel=1e-14)
    assert acceleration_from_displacement(d, f) == pytest.approx(57.6 * math.pi**2, rel=1e-14)
    assert acceleration_from_velocity(w * d, f) == pytest.approx(w * w * d, rel=1e-14)
    assert displacement_from_velocity(w * d, f) == pytest.approx(d, rel=1e-14)
    assert displacement_from_acceleration(w * w * d, f) == pytest.approx(d, rel=1e-14)
    assert velocity_from_acceleration(w * w * d, f) == pytest.approx(w * d, rel=1e-14)
    # 1 mm/s at 1/(2π) Hz (ω = 1 rad/s): all conversions are the identity
    for fn in (velocity_from_displacement, acceleration_from_velocity, displacement_from_velocity):
        assert fn(1.0, 1.0 / (2.0 * math.pi)) == pytest.approx(1.0, rel=1e-14)
    np.testing.assert_allclose(velocity_from_displacement([1.0, 2.0], [1.0, 2.0]), [2 * math.pi, 8 * math.pi])


@pytest.mark.parametrize(
    ("value", "verdict"),
    [
        (0.0, "acceptable"),
        (17.999, "acceptable"),
        (18.0, "acceptable"),  # exactly value 1 meets value 1
        (18.001, "assess"),
        (21.999, "assess"),
        (22.0, "assess"),  # exactly value 2 meets value 2
        (22.001, "fail"),
        (100.0, "fail"),
    ],
)
def test_evaluate_at_and_around_the_limits(value: float, verdict: str) -> None:
    # value 1 / value 2 = 18 / 22 mm/s: "720 < n < 1300, > 1000 kW" generator velocity (docs/standards.md §1.1)
    assert evaluate(value, 18.0, 22.0) == verdict


def test_evaluate_no_limit_and_engine_single_limit() -> None:
    assert evaluate(5.0, None, None) == "not given"
    # engine column has one limit (45 mm/s, docs/standards.md §1.1): pass it as both values
    assert evaluate(45.0, 45.0, 45.0) == "acceptable"
    assert evaluate(45.001, 45.0, 45.0) == "fail"


@pytest.mark.parametrize(
    ("value", "v1", "v2"), [(-1.0, 18.0, 22.0), (math.nan, 18.0, 22.0), (1.0, None, 22.0), (1.0, 22.0, 18.0)]
)
def test_evaluate_rejects_bad_input(value: float, v1: float | None, v2: float | None) -> None:
    with pytest.raises(ValueError):
        evaluate(value, v1, v2)


def test_evaluate_with_table_row() -> None:
    row = limit_row(720, 1500)  # "≤ 720, > 1000": generator velocity 15 / 20 mm/s (docs/standards.md §1.1)
    assert row is not None
    assert evaluate(14.0, row.velocity.value1, row.velocity.value2) == "acceptable"
    assert evaluate(16.0, row.velocity.value1, row.velocity.value2) == "assess"
    assert evaluate(21.0, row.velocity.value1, row.velocity.value2) == "fail"
