"""The response in space over speed (`dgvib sweep` of a spatial file; issue 15 point 4).

- At the rated speed it is `check`'s spatial response: the largest motion at a mount, the net force and
  moment into the seating (overall r.m.s. by the one rule).
- Blocks of speeds change nothing (the working memory is bounded, not the answer).
- A lateral mode is crossed: the lateral motion peaks where an order meets it.
- JSON and CSV carry it; a vertical-plane file has none.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import numpy as np
import pytest

import dgvib
from dgvib.analysis import runup
from dgvib.model import spatial
from dgvib.report import runup_tables

EXAMPLE = Path(__file__).resolve().parent.parent / "configs" / "genset-9l-720.toml"


@pytest.fixture(scope="module")
def nine() -> dgvib.Machine:
    return dgvib.load(EXAMPLE)


def test_at_rated_speed_the_sweep_is_the_checks_response(nine: dgvib.Machine) -> None:
    ss = spatial.spatial_set(nine)
    at_rated = spatial.spatial_sweep(nine, ss, [nine.rotor.speed])
    checked = spatial.spatial_response(nine, ss)
    np.testing.assert_allclose(at_rated.largest_vertical[0], checked.largest_vertical_rms, rtol=1e-12)
    np.testing.assert_allclose(at_rated.largest_lateral[0], checked.largest_lateral_rms, rtol=1e-12)
    np.testing.assert_allclose(at_rated.net_force[0], checked.net_force_rms, rtol=1e-12)
    np.testing.assert_allclose(at_rated.net_moment[0], checked.net_moment_rms, rtol=1e-12)
    longest = np.sqrt((checked.mount_forces_rms**2).sum(axis=1)).max()
    np.testing.assert_allclose(at_rated.largest_mount_force[0], longest, rtol=1e-12)


def test_blocks_of_speeds_change_nothing(nine: dgvib.Machine, monkeypatch: pytest.MonkeyPatch) -> None:
    ss = spatial.spatial_set(nine)
    rpm = np.linspace(100.0, 900.0, 37)
    whole = spatial.spatial_sweep(nine, ss, rpm)
    monkeypatch.setattr(spatial, "SWEEP_BLOCK_BYTES", 1)  # one speed a block
    pieces = spatial.spatial_sweep(nine, ss, rpm)
    for a, b in zip(
        (whole.largest_vertical, whole.largest_lateral, whole.net_force),
        (pieces.largest_vertical, pieces.largest_lateral, pieces.net_force),
    ):
        np.testing.assert_allclose(b, a, rtol=1e-13)


def test_the_lateral_motion_peaks_where_an_order_meets_a_lateral_mode(nine: dgvib.Machine) -> None:
    """The firing order (4.5) meets the first lateral bending mode at 60·f/4.5 rpm: the lateral motion at the
    mounts has a local peak there."""
    ss = spatial.spatial_set(nine)
    f_lateral = float(ss.coupled.frequencies_hz[list(ss.coupled.names).index("lateral 1")])
    crossing = 60.0 * f_lateral / 4.5
    rpm = np.linspace(0.8 * crossing, 1.2 * crossing, 401)
    sw = spatial.spatial_sweep(nine, ss, rpm)
    peak = rpm[int(np.argmax(sw.largest_lateral))]
    assert peak == pytest.approx(crossing, rel=0.01)


def test_json_and_csv_carry_the_response_in_space(nine: dgvib.Machine) -> None:
    sw = runup.sweep(nine, 0.0, 900.0, points=7)
    assert sw.spatial is not None
    doc = json.loads(runup_tables.render_json(sw))
    points = doc["spatial"]["points"]
    assert [p["rpm"] for p in points] == [p["rpm"] for p in doc["points"]]
    assert points[-1]["largest_lateral_rms"] == pytest.approx(float(sw.spatial.largest_lateral[-1]))
    assert {m["mode"] for m in doc["spatial"]["natural_frequencies_hz"]} >= {"lateral 1", "torsion 1"}
    rows = list(csv.DictReader(io.StringIO(runup_tables.render_csv(sw))))
    assert float(rows[3]["space_net_force_y_rms_N"]) == pytest.approx(float(sw.spatial.net_force[3, 1]), rel=1e-5)


def test_a_vertical_plane_file_has_no_response_in_space() -> None:
    plane = dgvib.load(Path(__file__).resolve().parent / "data" / "genset-9l-720-plane.toml")
    sw = runup.sweep(plane, 0.0, 900.0, points=5)
    assert sw.spatial is None
    assert json.loads(runup_tables.render_json(sw))["spatial"] is None
    assert "space_" not in runup_tables.render_csv(sw).splitlines()[0]
