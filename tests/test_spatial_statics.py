"""Statics and forced response of the spatial analysis in the result (issue 14 points 3 and 4).

References, each independent of the code under test:
- the vertical-plane statics (a different model: two coordinates, scalar springs) for a set whose
  mounts stand at the height of its centre of mass, where the two must agree exactly;
- equilibrium: the mounts' loads, turned back from their own axes to global ones, sum to the
  weight and their moments about the centre of mass to the applied torque reaction;
- the closed form of a roll moment on a symmetric set, ΔF = T/(n·y) per mount;
- mirror and shift invariance of the loads;
- the vertical-plane forced response, which a symmetric set's spatial one contains.
"""

from __future__ import annotations

import copy
import math
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import vertical_plane
from dgvib import analyse
from dgvib.analysis.result import Result
from dgvib.errors import ModelError
from dgvib.io.machine import Machine
from dgvib.physics import rigid
from dgvib.physics.static import GRAVITY

CONFIGS = Path(__file__).resolve().parent.parent / "configs"
# The paper's vertical-plane 9L set: each test adds what it studies in space.
NINE = vertical_plane(tomllib.loads((CONFIGS / "genset-9l-720.toml").read_text(encoding="utf-8")))
STATIC_SHARE = 0.8  # static / dynamic stiffness
SPEED = Machine.model_validate(NINE).rotor.speed  # rpm


def with_statics(doc: dict[str, Any]) -> dict[str, Any]:
    """``doc`` with a static stiffness on every mount (a share of the dynamic one)."""
    out = copy.deepcopy(doc)
    for i, m in enumerate(out["mounts"]):
        m["static_stiffness"] = STATIC_SHARE * float(Machine.model_validate(doc).mounts[i].stiffness or 0.0)
    return out


def in_space(doc: dict[str, Any], half_width: float = 0.9, z: float = 0.0, inclination: float = 0.0) -> dict[str, Any]:
    """``doc`` with every mount a mirror pair at ±half_width and height z, conical three-axis stiffnesses,
    in its own load cases: gravity and, with power, the rated torque (not the class rules' inclinations,
    which tests/test_load_cases.py studies)."""
    out = copy.deepcopy(doc)
    if all("static_stiffness" in m for m in out["mounts"]):
        out["load_cases"] = (
            [{"name": "gravity + torque reaction", "torque": "rated"}] if "power" in out["machine"] else []
        )
    out["frame"]["roll_inertia_per_length"] = [1200.0]
    for i, m in enumerate(out["mounts"]):
        k = float(Machine.model_validate(doc).mounts[i].stiffness or 0.0)
        m.update(
            y=half_width,
            z=z,
            count=2,
            inclination=inclination,
            stiffness_lateral=0.5 * k,
            stiffness_longitudinal=0.4 * k,
        )
    return out


def check(doc: dict[str, Any]) -> Result:
    return analyse(Machine.model_validate(doc))


def global_loads(r: Result, case: int, inclination: float) -> np.ndarray:
    """The force the set puts on each mount in global axes, from the loads in the mount's own axes (a pair
    inclined +θ at port, −θ at starboard)."""
    assert r.spatial is not None
    side = np.sign([m["position"][1] for m in r.spatial.mounts])
    axes = rigid.rotation_about_x(side * math.radians(inclination))
    local = np.array(r.spatial.static[case].loads) * np.array([1.0, 1.0, -1.0])  # compression → local −z
    return np.einsum("nij,nj->ni", axes, local)


def test_gravity_case_equals_the_vertical_plane_statics() -> None:
    """Mounts at the height of the centre of mass: gravity moves the set in bounce and pitch only."""
    plane = check(with_statics(NINE))
    space = check(in_space(with_statics(NINE)))
    assert plane.static is not None and space.static is not None
    assert space.spatial is not None and space.spatial.static[0].name == "gravity"
    assert space.static.sag == pytest.approx(plane.static.sag, rel=1e-10)
    assert space.static.tilt == pytest.approx(plane.static.tilt, rel=1e-8, abs=1e-15)
    gravity = space.spatial.static[0]
    pairs = np.array(gravity.loads)[:, 2].reshape(-1, 2)  # port, starboard of each entry: alike here
    np.testing.assert_allclose(pairs, np.repeat(np.array(plane.static.loads)[:, None], 2, axis=1), rtol=1e-10)
    levels = np.array(gravity.vertical).reshape(-1, 2)
    np.testing.assert_allclose(levels, np.repeat(np.array(plane.static.deflections)[:, None], 2, axis=1), rtol=1e-10)
    assert space.static.level_difference == pytest.approx(plane.static.level_difference, rel=1e-6, abs=1e-12)


def test_the_static_summary_is_what_m101_and_m102_judge() -> None:
    """Per entry the largest compression and the longest three-axis deflection over every case and mount."""
    r = check(in_space(with_statics(NINE), half_width=0.7, inclination=20.0))
    assert r.static is not None and r.spatial is not None
    entries = [m["entry"] for m in r.spatial.mounts]
    for i, (load, defl) in enumerate(zip(r.static.loads, r.static.deflections)):
        mine = [j for j, e in enumerate(entries) if e == i]
        assert load == max(c.loads[j][2] for c in r.spatial.static for j in mine)
        assert defl == pytest.approx(
            max(math.dist(c.deflections[j], (0, 0, 0)) for c in r.spatial.static for j in mine)
        )


@settings(max_examples=12, deadline=None)
@given(
    inclination=st.floats(0.0, 40.0),
    z=st.floats(-0.8, 0.3),
    half_width=st.floats(0.5, 1.2),
    power=st.floats(500.0, 9000.0),
)
def test_every_case_is_in_equilibrium(inclination: float, z: float, half_width: float, power: float) -> None:
    """Σ F_i = the weight and Σ d_i × F_i = the torque reaction −σ·T·e_x (T = P/ω) about the centre of mass."""
    doc = in_space(with_statics(NINE), half_width=half_width, z=z, inclination=inclination)
    doc["machine"]["power"] = power
    r = check(doc)
    assert r.spatial is not None and r.rigid_body is not None
    names = [c.name for c in r.spatial.static]
    assert names == ["gravity", "gravity + torque reaction"]
    weight = r.mass * GRAVITY
    torque = power * 1e3 / (2 * math.pi * SPEED / 60.0)
    centre = np.array(r.rigid_body.centre_of_mass)
    positions = np.array([m["position"] for m in r.spatial.mounts])
    for k, applied in enumerate([0.0, -torque]):  # counterclockwise: the reaction turns against +x
        forces = global_loads(r, k, inclination)
        np.testing.assert_allclose(forces.sum(axis=0), [0.0, 0.0, -weight], atol=1e-8 * weight)
        moment = np.cross(positions - centre, forces).sum(axis=0)
        np.testing.assert_allclose(moment, [applied, 0.0, 0.0], atol=1e-8 * weight)


def test_a_roll_moment_shares_out_as_the_closed_form() -> None:
    """Upright mounts at the centre's height: the torque reaction adds T/(n·y) to each port mount and takes it
    from each starboard one; the roll angle is T / Σ k_s·y²."""
    doc = in_space(with_statics(NINE), half_width=0.8)
    r = check(doc)
    assert r.spatial is not None
    gravity, torque_case = r.spatial.static
    n = len(r.spatial.mounts)
    torque = NINE["machine"]["power"] * 1e3 / (2 * math.pi * SPEED / 60.0)
    change = np.array(torque_case.loads)[:, 2] - np.array(gravity.loads)[:, 2]
    side = np.sign([m["position"][1] for m in r.spatial.mounts])
    np.testing.assert_allclose(change, side * torque / (n * 0.8), rtol=1e-9)
    k_static = STATIC_SHARE * 2.6e6
    roll = torque_case.rotation[0] - gravity.rotation[0]
    assert roll == pytest.approx(-torque / (n * k_static * 0.8**2), rel=1e-9)


def test_a_mount_in_tension_fails_m104_and_the_example_passes() -> None:
    """Mounts close together under a large torque: the starboard mounts lift off."""
    doc = in_space(with_statics(NINE), half_width=0.12)
    doc["machine"]["power"] = 20000.0
    r = check(doc)
    m104 = [c for c in r.checks if c.code == "M104"]
    assert len(m104) == len(NINE["mounts"])
    assert all(c.status == "fail" for c in m104)
    assert all(c.normalised_margin < 0 for c in m104)
    assert all(c.key == f"mounts[{i}]" and "torque" in c.excitation for i, c in enumerate(m104))
    assert r.status == "fail"
    fine = check(in_space(with_statics(NINE)))
    assert [c.status for c in fine.checks if c.code == "M104"] == ["pass"] * len(NINE["mounts"])
    # the normalised margin is the least compression over the mean load
    assert fine.spatial is not None
    least = min(load[2] for case in fine.spatial.static for load in case.loads)
    mean = np.mean([load[2] for load in fine.spatial.static[0].loads])
    assert min(c.normalised_margin for c in fine.checks if c.code == "M104") == pytest.approx(least / mean, rel=1e-12)


@settings(max_examples=10, deadline=None)
@given(shift=st.floats(-20.0, 20.0), inclination=st.floats(0.0, 30.0), offset=st.floats(-0.2, 0.2))
def test_loads_are_invariant_under_shift_and_mirror(shift: float, inclination: float, offset: float) -> None:
    """x origin moved and the set mirrored in y (a mirrored rotor turns the other way): the same loads, port
    and starboard swapped."""
    doc = in_space(with_statics(NINE), z=-0.4, inclination=inclination)
    doc["frame"]["masses"][0]["y"] = offset  # a lumped mass off the centre line: the set is not symmetric
    moved = copy.deepcopy(doc)
    moved["frame"]["stations"] = [x + shift for x in moved["frame"]["stations"]]
    for part in (*moved["frame"]["masses"], *moved["mounts"], moved["rotor"], *moved.get("excitations", [])):
        if "x" in part:
            part["x"] += shift
    moved["frame"]["masses"][0]["y"] = -offset
    moved["rotor"]["rotation"] = "clockwise"
    a, b = check(doc), check(moved)
    assert a.spatial is not None and b.spatial is not None
    for ca, cb in zip(a.spatial.static, b.spatial.static):
        la, lb = np.array(ca.loads), np.array(cb.loads)
        swapped = lb.reshape(-1, 2, 3)[:, ::-1, :].reshape(-1, 3)
        swapped[:, 1] *= -1.0  # the lateral axis of a mirrored mount points the other way
        np.testing.assert_allclose(la, swapped, rtol=1e-7, atol=1e-9 * abs(la).max())


def test_forced_response_of_a_symmetric_set_contains_the_vertical_planes() -> None:
    """Bounce, pitch and bending amplitudes of every load equal the vertical-plane model's."""
    plane = check(NINE)
    space = check(in_space(NINE))
    assert space.spatial is not None and plane.spatial is None
    rotor = space.spatial.harmonics[0]
    assert rotor.kind == "unbalance"
    assert rotor.rigid["z"] == pytest.approx(plane.response.A_y, rel=1e-9)
    assert rotor.rigid["ry"] == pytest.approx(plane.response.A_alpha, rel=1e-9)
    assert rotor.bending[0] == pytest.approx(plane.response.A_phi, rel=1e-9)
    # the lateral half of the unbalance moves the set sideways too
    assert rotor.rigid["y"] > 0.1 * rotor.rigid["z"]
    assert [h.name for h in space.spatial.harmonics] == [h.name for h in plane.harmonics]


def test_json_carries_the_spatial_record_and_null_in_the_plane() -> None:
    space = check(in_space(with_statics(NINE))).to_dict()
    plane = check(NINE).to_dict()
    assert plane["spatial"] is None and plane["rigid_body"] is None
    sp = space["spatial"]
    assert set(sp) == {
        "mounts",
        "static",
        "harmonics",
        "mount_forces_rms",
        "net_force_rms",
        "net_moment_rms",
        "largest_vertical_rms",
        "largest_lateral_rms",
        "torque_reaction",
        "load_cases_from",
    }
    assert sp["torque_reaction"] == pytest.approx(NINE["machine"]["power"] * 1e3 / (2 * math.pi * SPEED / 60.0))
    rotor = sp["harmonics"][0]
    assert len(rotor["mount_forces"]) == len(sp["mounts"]) and len(rotor["mount_forces"][0]) == 3
    assert len(sp["mounts"]) == 2 * len(NINE["mounts"]) == len(sp["mount_forces_rms"])
    assert sp["static"][0]["name"] == "gravity" and len(sp["static"][0]["loads"][0]) == 3


@pytest.mark.parametrize(("lateral", "outcome"), [(1e-3, "E004"), (2e3, "W105")])
def test_mounts_without_lateral_stiffness_are_refused_or_warned(lateral: float, outcome: str) -> None:
    """A lateral stiffness in N/m where kN/mm was meant: no answer (below 1e-3 Hz), or warning W105 (below 1 Hz)."""
    doc = in_space(NINE)
    for m in doc["mounts"]:
        m["stiffness_lateral"] = m["stiffness_longitudinal"] = lateral
    if outcome == "E004":
        with pytest.raises(ModelError, match="stiffness_lateral") as caught:
            check(doc)
        assert caught.value.key == "mounts"
    else:
        r = check(doc)
        assert r.rigid_body is not None and min(r.rigid_body.frequencies_hz) < 1.0
        assert any(w.code == "W105" and "lateral" in w.message for w in r.warnings)


def test_the_html_report_of_a_spatial_file_shows_it_in_space(tmp_path: Path) -> None:
    """The rigid-body table and picture, each load's response in space and every static case."""
    import tomli_w
    from typer.testing import CliRunner

    from dgvib.cli import app

    source = tmp_path / "set.toml"
    source.write_text(tomli_w.dumps(in_space(with_statics(NINE), inclination=20.0)), encoding="utf-8")
    out = tmp_path / "set.html"
    run = CliRunner().invoke(app, ["report", str(source), "-o", str(out)])
    assert run.exit_code == 0, run.output
    page = out.read_text(encoding="utf-8")
    assert "Rigid-body modes (six degrees of freedom)" in page
    assert "Rigid-body modes in plan" in page  # the picture's caption
    assert "Forced response in space" in page
    for case in ("gravity", "gravity + torque reaction"):
        assert f"Load case (static): {case}" in page
    r = check(in_space(with_statics(NINE), inclination=20.0))
    assert r.spatial is not None
    assert all(m["name"] in page for m in r.spatial.mounts)


def test_m104_reports_the_least_compression_itself() -> None:
    """JSON value is the least compression load [N] of the entry's mounts in the worst case, required 0,
    reference the mean load; a mount in tension has a negative value."""
    for half_width, power in ((0.9, 4500.0), (0.12, 20000.0)):
        doc = in_space(with_statics(NINE), half_width=half_width)
        doc["machine"]["power"] = power
        r = check(doc)
        assert r.spatial is not None
        entries = [m["entry"] for m in r.spatial.mounts]
        mean = np.mean([load[2] for load in r.spatial.static[0].loads])
        for c in (c for c in r.checks if c.code == "M104"):
            i = int(c.key[len("mounts[") : -1])
            least = min(case.loads[j][2] for case in r.spatial.static for j, e in enumerate(entries) if e == i)
            assert c.value == pytest.approx(least, rel=1e-12) and c.required == 0.0
            assert c.reference == pytest.approx(mean, rel=1e-12)
            assert c.status == ("pass" if least >= 0 else "fail")
            record = next(x for x in r.to_dict()["checks"] if x["code"] == "M104" and x["key"] == c.key)
            assert record["value"] == c.value and record["reference"] == c.reference


@pytest.mark.parametrize(("side", "words"), [(0.6, "port down"), (-0.6, "starboard down")])
def test_a_mass_to_one_side_sinks_that_side_in_words(side: float, words: str) -> None:
    """A heavy mass off the centre line: the side it is on goes down (roll), as the report says in words."""
    doc = in_space(with_statics(NINE))
    doc["machine"].pop("power")  # gravity alone
    doc["load_cases"] = []
    doc["frame"]["masses"][1]["y"] = side
    r = check(doc)
    assert r.spatial is not None
    gravity = r.spatial.static[0]
    for j in range(0, len(r.spatial.mounts), 2):  # each pair: port, then starboard, at one x
        port, starboard = gravity.vertical[j], gravity.vertical[j + 1]
        assert (port > starboard) == (side > 0)
    assert words in gravity.tilt_words


def _set_mounts(key: str, value: float) -> Any:
    def edit(doc: dict[str, Any]) -> None:
        for m in doc["mounts"]:
            m[key] = value

    return edit


#: Values far outside engineering magnitudes, each in one place of the spatial description.
ABSURD: dict[str, Any] = {
    "mount y 1e200": _set_mounts("y", 1e200),
    "mount z 1e200": _set_mounts("z", 1e200),
    "mount z -1e6": _set_mounts("z", -1e6),
    "frame z 1e200": lambda d: d["frame"].update(z=1e200),
    "mass y 1e200": lambda d: d["frame"]["masses"][0].update(y=1e200),
    "mass y 1e6": lambda d: d["frame"]["masses"][0].update(y=1e6),
    "roll inertia 1e300": lambda d: d["frame"].update(roll_inertia_per_length=[1e300]),
    "lateral 1e22": lambda d: d["mounts"][0].update(stiffness_lateral=1e22),
    "longitudinal 1e30": _set_mounts("stiffness_longitudinal", 1e30),
    "lateral 1e-300": lambda d: [
        m.update(stiffness_lateral=1e-300, stiffness_longitudinal=1e-300) for m in d["mounts"]
    ],
}


def test_a_static_stiffness_of_nothing_fails_and_warns() -> None:
    """1e-300 N/m: the set sinks without end; the statics fail and W113 names the unit."""
    doc = in_space(with_statics(NINE))
    _set_mounts("static_stiffness", 1e-300)(doc)
    r = check(doc)
    assert r.status == "fail" and any(w.code == "W113" for w in r.warnings)


@pytest.mark.parametrize("name", list(ABSURD))
def test_absurd_magnitudes_in_space_are_a_clear_e004(name: str, tmp_path: Path) -> None:
    """Never an internal error (E900), never a raw Python warning on stderr: one dgvib message, exit 2."""
    import subprocess
    import sys

    import tomli_w

    doc = in_space(with_statics(NINE))
    ABSURD[name](doc)
    path = tmp_path / "absurd.toml"
    path.write_text(tomli_w.dumps(doc), encoding="utf-8")
    run = subprocess.run(
        [sys.executable, "-m", "dgvib", "check", str(path)], capture_output=True, text=True, check=False
    )
    assert run.returncode == 2, (run.returncode, run.stdout[-500:], run.stderr)
    assert "E900" not in run.stderr and "Warning" not in run.stderr and "Traceback" not in run.stderr, run.stderr
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("dgvib: ") and lines[0].endswith(("[E004]", "[E003]")), lines


def test_a_name_that_collides_with_a_pairs_mount_is_refused() -> None:
    doc = in_space(with_statics(NINE))
    extra = copy.deepcopy(doc["mounts"][1])
    extra.update(name=f"{doc['mounts'][0]['name']} port", count=1, y=0.9)
    doc["mounts"].append(extra)
    with pytest.raises(ModelError, match="both be called") as caught:
        check(doc)
    assert caught.value.key == f"mounts[{len(doc['mounts']) - 1}].name"


def test_each_loads_mount_forces_are_the_vertical_models_for_a_symmetric_set() -> None:
    """A pitch couple on a set symmetric about its centre plane moves it in the vertical plane only: every
    mount's |F_z| is the vertical-plane model's force in one mount of its entry, and F_y is round-off."""
    plane = check(NINE)
    space = check(in_space(NINE))
    assert space.spatial is not None
    couple = next(j for j, h in enumerate(plane.harmonics) if h.kind == "moment")
    spatial_couple = space.spatial.harmonics[couple]
    assert spatial_couple.kind == "pitch"
    entries = [m["entry"] for m in space.spatial.mounts]
    fz = [f[2] for f in spatial_couple.mount_forces]
    expected = [plane.harmonics[couple].mount_forces[e] for e in entries]
    np.testing.assert_allclose(fz, expected, rtol=1e-9)
    assert max(f[1] for f in spatial_couple.mount_forces) <= 1e-9 * max(fz)
