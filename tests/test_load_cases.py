"""Load cases of the set at rest in space: inclinations, ship motions, torques (issue 16 point 1).

References, each independent of the code under test:
- equilibrium: the mounts' loads turned back to the set's axes sum to the case's applied load, which the
  test writes down itself: the weight turned by rotation matrices (heel about x, then trim about y), the
  d'Alembert forces of the ship's accelerations and of a roll's angular acceleration about an axis below,
  and the torque's reaction;
- the class table's figures (15°/22.5°/5°/7.5°, emergency 22.5°/22.5°/10°/10°, 500/L over 100 m);
- mirror invariance: a set mirrored in y and heeled the other way carries the mirrored loads;
- re-description: the cases reordered, angles in radians, give the same loads per case.
"""

from __future__ import annotations

import copy
import math
import re
from typing import Any

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from dgvib.errors import InputError
from dgvib.io.loader import loads
from dgvib.io.machine import Machine
from dgvib.model import loadcases, spatial
from dgvib.physics.static import GRAVITY
from test_spatial_statics import NINE, check, global_loads, in_space, with_statics

INCLINATION = 20.0  # deg, the mounts' (a conical pair)


def spatial_nine(**machine: Any) -> dict[str, Any]:
    doc = in_space(with_statics(NINE), half_width=0.7, z=-0.2, inclination=INCLINATION)
    doc.pop("load_cases")  # the class rules' cases unless a test gives its own
    doc["machine"].update(machine)
    doc["frame"]["masses"][0]["y"] = 0.15  # a set that is not symmetric: the signs matter
    return doc


def rotation_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rotation_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def gravity_turned(heel_deg: float, trim_deg: float) -> np.ndarray:
    """Gravity in the set's axes: the ship turned by −heel about x (port side down) then +trim about y."""
    turn = rotation_x(-math.radians(heel_deg)) @ rotation_y(math.radians(trim_deg))
    return turn.T @ np.array([0.0, 0.0, -GRAVITY])


def resultant(doc: dict[str, Any], case: int) -> tuple[np.ndarray, np.ndarray]:
    """Σ F and Σ (p − c) × F of the forces the set puts on its mounts, in the set's axes."""
    r = check(doc)
    assert r.spatial is not None and r.rigid_body is not None
    forces = global_loads(r, case, INCLINATION)
    centre = np.array(r.rigid_body.centre_of_mass)
    positions = np.array([m["position"] for m in r.spatial.mounts])
    return forces.sum(axis=0), np.cross(positions - centre, forces).sum(axis=0)


@settings(max_examples=10, deadline=None)
@given(heel=st.floats(-30.0, 30.0), trim=st.floats(-10.0, 10.0))
def test_a_heel_and_trim_load_the_mounts_with_the_weight_turned(heel: float, trim: float) -> None:
    assume(heel or trim)  # a case of zeros loads nothing and is refused
    doc = spatial_nine()
    doc["load_cases"] = [{"name": "inclined", "heel": heel, "trim": trim}]
    force, moment = resultant(doc, 1)
    mass = check(doc).mass
    np.testing.assert_allclose(force, mass * gravity_turned(heel, trim), atol=1e-8 * mass * GRAVITY)
    np.testing.assert_allclose(moment, 0.0, atol=1e-8 * mass * GRAVITY)


def test_a_roll_with_its_period_adds_the_angular_accelerations_inertia() -> None:
    """At the extreme of a roll φ, period T, about an axis at height z_r: F = m·g(φ) − m·α × (c − p),
    M = −I·α, α = φ·(2π/T)² about +x."""
    doc = spatial_nine()
    roll, period, axis_z = 22.5, 9.0, 4.0
    doc["load_cases"] = [{"name": "roll", "roll": roll, "roll_period": period, "roll_axis_z": axis_z}]
    mass, centre, inertia = spatial.held_mass_properties(Machine.model_validate(doc))
    alpha = np.array([math.radians(roll) * (2 * math.pi / period) ** 2, 0.0, 0.0])
    lever = centre - np.array([centre[0], 0.0, axis_z])
    expected_force = mass * gravity_turned(roll, 0.0) - mass * np.cross(alpha, lever)
    force, moment = resultant(doc, 1)
    np.testing.assert_allclose(force, expected_force, atol=1e-8 * mass * GRAVITY)
    np.testing.assert_allclose(moment, -inertia @ alpha, atol=1e-8 * mass * GRAVITY)


def test_accelerations_and_a_short_circuit_torque() -> None:
    power, factor = 4500.0, 7.0
    doc = spatial_nine(power=power, short_circuit_factor=factor)
    doc["load_cases"] = [
        {"name": "heave", "acceleration_vertical": 0.5, "acceleration_transverse": -0.2},
        {"name": "short circuit", "torque": "short_circuit", "acceleration_longitudinal": 0.1},
    ]
    mass = check(doc).mass
    weight = mass * GRAVITY
    force, moment = resultant(doc, 1)
    np.testing.assert_allclose(force, [0.0, 0.2 * weight, -1.5 * weight], atol=1e-8 * weight)
    np.testing.assert_allclose(moment, 0.0, atol=1e-8 * weight)
    force, moment = resultant(doc, 2)
    torque = factor * power * 1e3 / (2 * math.pi * Machine.model_validate(doc).rotor.speed / 60.0)
    np.testing.assert_allclose(force, [-0.1 * weight, 0.0, -weight], atol=1e-8 * weight)
    np.testing.assert_allclose(moment, [-torque, 0.0, 0.0], atol=1e-8 * weight)  # counterclockwise rotor
    r = check(doc)
    assert r.spatial is not None
    assert [c.peak for c in r.spatial.static] == [False, True, True]


@pytest.mark.parametrize(
    ("machine", "angles"),
    [
        ({}, (15.0, 5.0, 22.5, 7.5)),
        ({"service": "main"}, (15.0, 5.0, 22.5, 7.5)),
        ({"service": "emergency"}, (22.5, 10.0, 22.5, 10.0)),
        ({"ship_length": 200.0}, (15.0, 2.5, 22.5, 7.5)),
        ({"service": "emergency", "ship_length": 200.0}, (22.5, 10.0, 22.5, 10.0)),
    ],
)
def test_the_default_cases_are_the_class_table(machine: dict[str, Any], angles: tuple[float, ...]) -> None:
    heel, trim, roll, pitch = angles
    specs = loadcases.case_specs(Machine.model_validate(spatial_nine(**machine)))
    assert specs[0].name == "gravity"
    static = {(s.heel, s.trim) for s in specs if not s.peak and (s.heel or s.trim)}
    peak = {(s.roll, s.pitch) for s in specs if s.peak}
    assert static == {(a * heel, b * trim) for a in (1, -1) for b in (1, -1)}
    assert peak == {(a * roll, b * pitch) for a in (1, -1) for b in (1, -1)}
    # With power every inclination runs at the rated torque; the short circuit on an upright ship.
    with_torque = loadcases.case_specs(Machine.model_validate(spatial_nine(power=4500.0, short_circuit_factor=6.0)))
    assert [(s.torque, s.peak) for s in with_torque] == [
        (0.0, False),
        *[(1.0, False)] * 4,
        *[(1.0, True)] * 4,
        (6.0, True),
    ]
    without = spatial_nine()
    without["machine"].pop("power")
    assert all(s.torque == 0.0 for s in loadcases.case_specs(Machine.model_validate(without)))  # no power


def test_an_empty_list_leaves_gravity_alone() -> None:
    doc = spatial_nine()
    doc["load_cases"] = []
    r = check(doc)
    assert r.spatial is not None and [c.name for c in r.spatial.static] == ["gravity"]


def _codes(doc: dict[str, Any]) -> dict[str, list[Any]]:
    out: dict[str, list[Any]] = {}
    for c in check(doc).checks:
        out.setdefault(c.code, []).append(c)
    return out


def test_peak_cases_are_judged_against_max_load_else_rated_load() -> None:
    doc = spatial_nine()
    for m in doc["mounts"]:
        m["rated_load"] = 60e3
    checks = _codes(doc)
    assert all("rated_load" in c.name and c.required == 60e3 for c in checks["M105"])
    peak = [c.value for c in checks["M105"]]
    steady = [c.value for c in checks["M101"]]
    assert all(p > s for p, s in zip(peak, steady))  # 22.5° of roll loads the low side more than 15° of heel
    for m, s, p in zip(doc["mounts"], steady, peak):
        m["rated_load"], m["max_load"] = 1.01 * s, 1.01 * p
    checks = _codes(doc)
    assert all(c.status == "pass" for c in checks["M101"])
    assert all("max_load" in c.name and c.status == "pass" for c in checks["M105"])
    doc["mounts"][0]["max_load"] = 0.99 * peak[0]
    checks = _codes(doc)
    assert [c.status for c in checks["M105"]] == ["fail"] + ["pass"] * (len(peak) - 1)
    assert check(doc).status == "fail"


def test_tension_allowed_and_clearance() -> None:
    doc = spatial_nine()
    doc["mounts"][0]["tension_allowed"] = True
    doc["mounts"][1]["clearance"] = 1e-3
    checks = _codes(doc)
    assert "mounts[0]" not in {c.key for c in checks["M104"]}
    (travel,) = checks["M106"]
    assert travel.key == "mounts[1]" and travel.status == "fail" and travel.value > 1e-3


def mirrored(doc: dict[str, Any]) -> dict[str, Any]:
    out = copy.deepcopy(doc)
    for m in out["frame"]["masses"]:
        if "y" in m:
            m["y"] = -m["y"]
    return out


@settings(max_examples=8, deadline=None)
@given(heel=st.floats(-25.0, 25.0))
def test_a_mirrored_set_heeled_the_other_way_carries_the_mirrored_loads(heel: float) -> None:
    doc = spatial_nine()
    doc["load_cases"] = [{"name": "h", "heel": heel, "trim": 3.0}]
    other = mirrored(doc)
    other["load_cases"] = [{"name": "h", "heel": -heel, "trim": 3.0}]
    a, b = check(doc), check(other)
    assert a.spatial is not None and b.spatial is not None
    la, lb = np.array(a.spatial.static[1].loads), np.array(b.spatial.static[1].loads)
    # The mounts come in pairs (port, starboard): mirrored, port and starboard swap and the lateral load turns.
    swapped = lb.reshape(-1, 2, 3)[:, ::-1].reshape(-1, 3) * np.array([1.0, -1.0, 1.0])
    np.testing.assert_allclose(la, swapped, atol=1e-6 * np.abs(la).max())


def test_cases_reordered_and_in_radians_give_the_same_loads() -> None:
    cases = [
        {"name": "a", "heel": 12.0},
        {"name": "b", "trim": -4.0, "acceleration_vertical": 0.3},
        {"name": "c", "roll": 20.0, "roll_period": 8.0},
    ]
    doc = spatial_nine()
    doc["load_cases"] = cases
    other = copy.deepcopy(doc)
    other["load_cases"] = [
        {**cases[2], "roll": f"{math.radians(20.0)!r} rad"},
        {**cases[0], "heel": f"{math.radians(12.0)!r} rad"},
        {**cases[1], "acceleration_vertical": f"{0.3 * GRAVITY!r} m/s^2"},
    ]
    a, b = check(doc), check(other)
    assert a.spatial is not None and b.spatial is not None
    by_name = {c.name: np.array(c.loads) for c in b.spatial.static}
    for c in a.spatial.static:
        np.testing.assert_allclose(np.array(c.loads), by_name[c.name], rtol=1e-12, atol=1e-9)


def _toml_with(extra: str, spatial_file: bool = True) -> str:
    from pathlib import Path

    text = (Path(__file__).resolve().parent.parent / "configs" / "genset-9l-720.toml").read_text(encoding="utf-8")
    if not spatial_file:
        text = (Path(__file__).resolve().parent / "data" / "genset-9l-720-plane.toml").read_text(encoding="utf-8")
    return text + "\n" + extra


@pytest.mark.parametrize(
    ("extra", "key", "words"),
    [
        ('[[load_cases]]\nname = "nothing"\n', "load_cases[0]", "gives no load"),
        ('[[load_cases]]\nname = "p"\nroll_period = 8\n', "load_cases[0].roll_period", "only used with roll"),
        ('[[load_cases]]\nname = "p"\nheel = 50\n', "load_cases[0].heel", "45"),
        ('[[load_cases]]\nname = "p"\ntorque = "short_circuit"\n', "load_cases[0].torque", "short_circuit_factor"),
        (
            '[[load_cases]]\nname = "p"\nheel = 5\n[[load_cases]]\nname = "p"\ntrim = 2\n',
            "load_cases[1].name",
            "unique",
        ),
        ('[[load_cases]]\nname = "p"\nacceleration_vertical = "3 kg"\n', "load_cases[0].acceleration_vertical", ""),
        ('[[load_cases]]\nname = "p"\nheel = 30\nroll = 20\n', "load_cases[0].roll", "beyond ±45°"),
        ('[[load_cases]]\nname = "p"\nroll = 10\nroll_period = 0.001\n', "load_cases[0].roll_period", "1"),
        (
            '[[load_cases]]\nname = "p"\nroll = 10\nroll_period = 8\nroll_axis_z = 1e6\n',
            "load_cases[0].roll_axis_z",
            "100",
        ),
    ],
)
def test_bad_load_cases_name_the_key(extra: str, key: str, words: str) -> None:
    with pytest.raises(InputError) as err:
        loads(_toml_with(extra), "ship.toml")
    found = [err.value, *err.value.others]
    assert any(e.key == key and words in e.message for e in found), [(e.key, e.message) for e in found]


def test_load_cases_belong_to_the_spatial_analysis() -> None:
    with pytest.raises(InputError) as err:
        loads(_toml_with('[[load_cases]]\nname = "h"\nheel = 15\n', spatial_file=False), "plane.toml")
    found = [err.value, *err.value.others]
    assert any(e.key == "load_cases" and "spatial" in e.message for e in found)


def test_what_the_load_cases_would_leave_unused_is_refused() -> None:
    """A key the load cases would ignore is an error, never a silent no-op."""
    base = _toml_with("")
    own = '[[load_cases]]\nname = "h"\nheel = 5\n'
    cases = {
        "machine.service": base.replace("power = 4500", 'power = 4500\nservice = "emergency"') + own,
        "machine.short_circuit_factor": base.replace("power = 4500", "power = 4500\nshort_circuit_factor = 7") + own,
        "load_cases": re.sub(
            r"^static_stiffness = .*\n",
            "",
            re.sub(r"^(rated_load|max_deflection|max_load|clearance) = .*\n", "", base, flags=re.M),
            flags=re.M,
        )
        + own,
    }
    for key, text in cases.items():
        with pytest.raises(InputError) as err:
            loads(text, "ship.toml")
        assert key in {e.key for e in (err.value, *err.value.others)}, key
    loads(base.replace("power = 4500", "power = 4500\nshort_circuit_factor = 7"), "ship.toml")  # the defaults use it


def test_an_acceleration_in_g() -> None:
    doc = spatial_nine()
    doc["load_cases"] = [{"name": "a", "acceleration_vertical": "0.3 g"}, {"name": "b", "acceleration_vertical": 0.3}]
    r = check(doc)
    assert r.spatial is not None
    np.testing.assert_allclose(r.spatial.static[1].loads, r.spatial.static[2].loads, rtol=1e-15)
