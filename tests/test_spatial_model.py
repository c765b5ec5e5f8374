"""The spatial model (six rigid-body coordinates + the frame's bending, model/spatial.py), against
independent references (issue 14 point 5).

- The vertical-plane analysis is its special case: a set symmetric about the x–z plane with mounts
  and masses at the frame's height has today's bounce/pitch/bending frequencies to 1e-9, and its
  lateral modes decouple exactly.
- Closed forms of the rigid body for a symmetric set with mounts in the plane of the centre of mass.
- The stiffness matrix against the Hessian of the springs' potential energy by finite differences,
  with exact (finite) rotations written here.
- The mass matrix against a brute-force sum over a fine discretisation of every part's kinetic
  energy, rotary inertias included (the model uses the modes' orthogonality instead).
- Invariance under a shift of the x origin and a mirror in y.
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
from scipy.spatial.transform import Rotation

from conftest import vertical_plane
from dgvib.io.machine import Machine
from dgvib.model import mounted, spatial
from dgvib.physics import rigid

CONFIGS = Path(__file__).resolve().parent.parent / "configs"
# The paper's vertical-plane 9L set: each test adds what it studies in space.
NINE = vertical_plane(tomllib.loads((CONFIGS / "genset-9l-720.toml").read_text(encoding="utf-8")))
BEAM = tomllib.loads((CONFIGS / "uniform-beam.toml").read_text(encoding="utf-8"))
VERTICAL = {"z", "ry"}  # with the bending coordinates


def machine(doc: dict[str, Any]) -> Machine:
    return Machine.model_validate(doc)


def spatial_doc(
    doc: dict[str, Any], half_width: float = 0.9, lateral: float = 0.6, longitudinal: float = 0.45
) -> dict[str, Any]:
    """``doc`` with every mount a mirror pair at ±half_width, lateral/longitudinal stiffness as shares of the vertical."""
    out = copy.deepcopy(doc)
    out["frame"]["roll_inertia_per_length"] = [1200.0]  # a box of about 1 m section: μ·r² with r ≈ 0.5 m
    for m in out["mounts"]:
        k = machine(doc).mounts[out["mounts"].index(m)].stiffness
        m.update(y=half_width, count=2, stiffness_lateral=lateral * k, stiffness_longitudinal=longitudinal * k)
    return out


def vertical_modes(ss: spatial.SpatialSet) -> list[int]:
    """The coupled modes whose kinetic energy lies in bounce, pitch and bending."""
    coords = ss.coordinates
    vertical = [j for j, c in enumerate(coords) if c in VERTICAL or c.startswith("bending")]
    shares = ss.coupled.shares
    return [k for k in range(shares.shape[1]) if shares[vertical, k].sum() > 0.5]


# --- the vertical-plane analysis is the special case ------------------------------------------


@pytest.mark.parametrize(("doc", "inclination"), [(NINE, 0.0), (BEAM, 0.0), (NINE, 25.0)], ids=["9L", "beam", "9L-V"])
def test_symmetric_set_has_todays_frequencies_and_decoupled_lateral_modes(
    doc: dict[str, Any], inclination: float
) -> None:
    """Inclined pairs too: the vertical-plane model takes k cos²θ + k_lat sin²θ, the spatial k_zz."""
    sym = spatial_doc(doc)
    for mount in sym["mounts"]:
        mount["inclination"] = inclination
    m = machine(sym)
    ms = mounted.mounted_set(m)
    ss = spatial.spatial_set(m, ms)
    today = np.sort(ms.coupled.p / (2 * math.pi))
    found = np.sort(ss.coupled.frequencies_hz[vertical_modes(ss)])
    assert found.size == today.size
    np.testing.assert_allclose(found, today, rtol=1e-9)
    coords = ss.coordinates
    vertical = [j for j, c in enumerate(coords) if c in VERTICAL or c.startswith("bending")]
    lateral = [j for j, c in enumerate(coords) if j not in vertical]
    shares = ss.coupled.shares
    for k in range(shares.shape[1]):
        in_vertical = abs(shares[vertical, k]).sum()
        assert min(in_vertical, abs(shares[lateral, k]).sum()) < 1e-12, k  # each mode is one or the other


# --- closed forms of the rigid body -----------------------------------------------------------


def test_rigid_body_closed_forms_for_a_symmetric_set() -> None:
    """Uniform beam, four mounts at (±a, ±b) around the centre, all at the centre's height: each mode alone."""
    doc = copy.deepcopy(BEAM)
    doc["frame"]["roll_inertia_per_length"] = [800.0]
    kz, ky, kx = 2.5e6, 1.1e6, 0.7e6
    for m in doc["mounts"]:
        m.update(y=0.8, count=2, stiffness=kz, stiffness_lateral=ky, stiffness_longitudinal=kx)
    ss = spatial.spatial_set(machine(doc))
    mass = 5000.0 * 10.0
    a, b = 4.0, 0.8  # mounts at x = 1, 9 about x_c = 5; y = ±0.8
    i_xx, i_yy = 800.0 * 10.0, mass * 10.0**2 / 12.0
    n = 4
    expected = {
        "surge": math.sqrt(n * kx / mass),
        "sway": math.sqrt(n * ky / mass),
        "bounce": math.sqrt(n * kz / mass),
        "roll": math.sqrt(n * kz * b * b / i_xx),
        "pitch": math.sqrt(n * kz * a * a / i_yy),
        "yaw": math.sqrt(n * (kx * b * b + ky * a * a) / i_yy),
    }
    rb = ss.rigid_body
    found = dict(zip(rb.names, rb.frequencies_hz * 2 * math.pi))
    assert set(found) == set(expected)
    for name, omega in expected.items():
        assert found[name] == pytest.approx(omega, rel=1e-10), name


# --- the stiffness matrix against the springs' potential energy --------------------------------


def _potential(ss: spatial.SpatialSet, q: np.ndarray) -> float:
    """½ Σ Δᵀ k Δ with each mount's displacement from the exact rotation of its offset, plus the bending."""
    modes = ss.mounted.modes
    u, theta, phi = q[:3], q[3:6], q[6:]
    d = ss.positions - ss.centre
    moved = Rotation.from_rotvec(theta).apply(d) - d + u
    g = modes.at(ss.positions[:, 0])
    slope = modes.at(ss.positions[:, 0], derivative=True)
    moved[:, 0] += -(ss.positions[:, 2] - ss.frame_z) * (slope @ phi)
    moved[:, 2] += g @ phi
    frame = 0.5 * float(np.sum(modes.C * phi * phi))
    return frame + 0.5 * float(np.einsum("na,nab,nb->", moved, ss.stiffnesses, moved))


@settings(max_examples=15, deadline=None)
@given(
    height=st.floats(-0.8, 0.3),
    inclination=st.floats(-40.0, 40.0),
    half_width=st.floats(0.3, 1.5),
)
def test_stiffness_is_the_hessian_of_the_springs_energy(height: float, inclination: float, half_width: float) -> None:
    doc = spatial_doc(NINE, half_width=half_width)
    for m in doc["mounts"]:
        m.update(z=height, inclination=inclination)
    ss = spatial.spatial_set(machine(doc))
    n = ss.kr_undamped.shape[0]
    h = 1e-5
    hess = np.zeros((n, n))
    for i in range(n):
        for j in range(i, n):
            e_i, e_j = np.eye(n)[i] * h, np.eye(n)[j] * h
            v = (
                _potential(ss, e_i + e_j)
                - _potential(ss, e_i - e_j)
                - _potential(ss, -e_i + e_j)
                + _potential(ss, -e_i - e_j)
            ) / (4 * h * h)
            hess[i, j] = hess[j, i] = v
    scale = np.sqrt(np.outer(np.diag(ss.kr_undamped), np.diag(ss.kr_undamped)))
    assert np.max(np.abs(hess - ss.kr_undamped) / scale) < 1e-5


# --- the mass matrix against a brute-force sum --------------------------------------------------


def test_mass_matrix_is_the_kinetic_energy_of_every_part() -> None:
    """Lumped masses off the axis (to port, above and below it): Σ over a fine line of frame points and
    every lumped mass of m Φᵀ Φ, and the rotary inertias, without using the modes' orthogonality."""
    doc = spatial_doc(NINE)
    for i, m in enumerate(doc["frame"]["masses"]):
        m.update(y=0.4 * (i + 1), z=0.6 - 0.5 * i, inertia_roll=900.0 * (i + 1), inertia_yaw=1500.0)
    doc["frame"]["roll_inertia_per_length"] = [500.0]
    m = machine(doc)
    ss = spatial.spatial_set(m)
    fr = m.frame
    n = ss.mr.shape[0]
    brute = np.zeros((n, n))
    # The frame: 2,000 cells per section, each a point mass at its midpoint plus its own μh³/12 in pitch
    # and yaw (exact for the rigid part; O(h²) for the bending integrals).
    cells = [np.linspace(a, b, 2001) for a, b in zip(fr.stations[:-1], fr.stations[1:])]
    x = np.concatenate([0.5 * (c[1:] + c[:-1]) for c in cells])
    dx = np.concatenate([np.diff(c) for c in cells])
    mu = np.repeat(np.asarray(fr.mass_per_length, dtype=float), 2000)
    points = np.column_stack([x, np.zeros_like(x), np.full_like(x, ss.frame_z)])
    phi = spatial.point_maps(ss, points)
    brute += np.einsum("p,pai,paj->ij", mu * dx, phi, phi)
    brute[4, 4] += float(np.sum(mu * dx**3 / 12.0))
    brute[5, 5] += float(np.sum(mu * dx**3 / 12.0))
    brute[3, 3] += float(np.sum(500.0 * dx))  # roll inertia of the frame's sections about its axis
    for lm in fr.masses:
        r = np.array([[lm.x, lm.y or 0.0, ss.frame_z if lm.z is None else lm.z]])
        p = spatial.point_maps(ss, r)[0]
        brute += lm.mass * p.T @ p
        # Rotary: roll and yaw about its own centre; pitch θ_y − g'(x)φ (a deflection w turns it by −w').
        g_slope = ss.model.vertical.slopes(np.array([lm.x])) @ ss.basis[ss.model.block("vertical"), 6:]
        rot_y = np.zeros(n)
        rot_y[4] = 1.0
        rot_y[6:] = -g_slope[0]
        brute += lm.inertia * np.outer(rot_y, rot_y)
        brute[3, 3] += lm.inertia_roll
        brute[5, 5] += lm.inertia_yaw
    scale = np.sqrt(np.outer(np.diag(ss.mr), np.diag(ss.mr)))
    assert np.max(np.abs(brute - ss.mr) / scale) < 1e-7


# --- invariance ---------------------------------------------------------------------------------


def shifted(doc: dict[str, Any], shift: float) -> dict[str, Any]:
    """``doc`` with its x origin moved by ``shift`` (every station and position), in SI numbers."""
    out = machine(doc).model_dump(exclude_none=True)
    out["frame"]["stations"] = [v + shift for v in out["frame"]["stations"]]
    for item in (*out["frame"]["masses"], *out["mounts"], out["rotor"], *out["excitations"]):
        if item.get("x") is not None:
            item["x"] += shift
    return out


@settings(max_examples=10, deadline=None)
@given(shift=st.floats(-50.0, 50.0))
def test_shifting_the_x_origin_changes_nothing(shift: float) -> None:
    doc = spatial_doc(NINE)
    doc["mounts"][0].update(count=1, y=0.5, z=-0.3)  # an asymmetric set
    base = spatial.spatial_set(machine(doc)).coupled.frequencies_hz
    moved = spatial.spatial_set(machine(shifted(doc, shift))).coupled.frequencies_hz
    np.testing.assert_allclose(moved, base, rtol=1e-9)


def test_a_mirror_in_y_changes_nothing() -> None:
    doc = spatial_doc(NINE)
    doc["mounts"][0].update(count=1, y=0.5, z=-0.3, inclination=20.0)
    doc["frame"]["masses"][0].update(y=0.3, z=0.5)
    mirrored = copy.deepcopy(doc)
    mirrored["mounts"][0].update(y=-0.5, inclination=-20.0)
    mirrored["frame"]["masses"][0].update(y=-0.3)
    a = spatial.spatial_set(machine(doc)).coupled.frequencies_hz
    b = spatial.spatial_set(machine(mirrored)).coupled.frequencies_hz
    np.testing.assert_allclose(a, b, rtol=1e-10)


# --- through dgvib check -------------------------------------------------------------------------


def test_check_reports_the_six_modes_and_judges_each(tmp_path: Path) -> None:
    import json

    import tomli_w
    from typer.testing import CliRunner

    from dgvib.cli import app

    path = tmp_path / "spatial.toml"
    path.write_text(tomli_w.dumps(spatial_doc(NINE)), encoding="utf-8")
    result = CliRunner().invoke(app, ["check", str(path), "--format", "json"], env={"NO_COLOR": "1"})
    record = json.loads(result.stdout)["results"][0]
    rb = record["rigid_body"]
    direct = spatial.spatial_set(machine(spatial_doc(NINE))).rigid_body
    np.testing.assert_allclose(rb["frequencies_hz"], direct.frequencies_hz, rtol=1e-12)
    assert sorted(m["name"] for m in rb["modes"]) == sorted(rigid.MODE_NAMES)
    assert all(abs(sum(m["shares"].values()) - 1.0) < 1e-12 for m in rb["modes"])
    codes = {c["code"] for c in record["checks"]}
    assert {f"S30{k}" for k in range(1, 7)} <= codes and {f"I20{k}" for k in range(1, 7)} <= codes
    # Roll at 9.1 Hz is not isolated from 12 Hz (ratio 1.32 < 2.5): the gate says so.
    roll = next(c for c in record["checks"] if c["code"].startswith("I20") and "(roll)" in c["name"])
    assert roll["status"] == "fail" and result.exit_code == 1
    plane = tmp_path / "plane.toml"
    plane.write_text(tomli_w.dumps(NINE), encoding="utf-8")
    text = CliRunner().invoke(app, ["check", str(plane)], env={"NO_COLOR": "1"}).stdout
    assert "vertical-plane analysis" in text


def test_a_spatial_set_without_roll_inertia_is_refused() -> None:
    doc = spatial_doc(BEAM)
    del doc["frame"]["roll_inertia_per_length"]
    from dgvib.errors import ModelError

    with pytest.raises(ModelError, match="roll_inertia_per_length"):
        spatial.spatial_set(machine(doc))


def test_a_bending_mode_lowered_in_space_is_judged(tmp_path: Path) -> None:
    """Masses high above the frame's axis move fore and aft as it bends: the spatial bending frequency
    drops into a band the vertical-plane one is clear of, and S310 says so."""
    doc = tomllib.loads((CONFIGS / "genset-9l-720-inclined.toml").read_text(encoding="utf-8"))
    for m in doc["frame"]["masses"]:
        if m["name"] in ("turbocharger", "generator rotor"):
            m["z"] = 2.6 if m["name"] == "turbocharger" else 1.6
    from dgvib.analysis.check import analyse

    result = analyse(machine(doc))
    failing = {c.code for c in result.checks if c.status == "fail"}
    assert "S310" in failing and not any(code.startswith(("S1", "S2")) for code in failing)
    s310 = [c for c in result.checks if c.code == "S310"]
    assert [c.frequency_hz for c in s310][:: len(result.excitations)] == pytest.approx(
        list(result.rigid_body.coupled_hz[6:]), rel=1e-12
    )


@pytest.mark.parametrize(
    "place",
    [
        lambda m, i: m.update(count=1, y=0.5),  # along the frame
        lambda m, i: m.update(count=1, y=0.5, inclination=30.0),  # inclined: a rotation about the line still moves none
        lambda m, i: m.update(count=1, y=0.1 * m["x"] - 0.5, z=0.05 * m["x"]),  # a skew line
    ],
    ids=["along x", "inclined", "skew"],
)
def test_mounts_on_one_straight_line_leave_a_rotation_free(place: Any) -> None:
    doc = spatial_doc(BEAM)
    for i, m in enumerate(doc["mounts"]):
        place(m, i)
    from dgvib.errors import ModelError

    with pytest.raises(ModelError, match="one straight line"):
        spatial.spatial_set(machine(doc))
    # the independent reference: K has a zero eigenvalue for that rotation (no ModelError in rigid.py)
    m = machine(doc)
    mass, centre, inertia = spatial.mass_properties(m)
    positions, stiffnesses, _ = spatial.mounts_in_space(m)
    k = rigid.stiffness_matrix(positions, stiffnesses, np.ones(len(positions)), centre)
    lam = np.linalg.eigvalsh(k)
    assert abs(lam[0]) < 1e-9 * lam[-1]


@settings(max_examples=20, deadline=None)
@given(offset=st.floats(-1.0, 1.0), height=st.floats(-0.6, 0.6))
def test_each_rigid_body_mode_gets_its_own_name(offset: float, height: float) -> None:
    doc = spatial_doc(NINE)
    doc["mounts"][0].update(count=1, y=offset, z=height)
    doc["frame"]["masses"][0].update(y=offset, z=height + 1.0)
    names = spatial.spatial_set(machine(doc)).rigid_body.names
    assert sorted(names) == sorted(rigid.MODE_NAMES)


def test_the_inclined_example_passes_as_its_header_says() -> None:
    """configs/genset-9l-720-inclined.toml says it is meant to PASS every check, roll governing."""
    from dgvib.analysis.check import analyse
    from dgvib.io.loader import load

    result = analyse(load(CONFIGS / "genset-9l-720-inclined.toml"))
    assert result.status == "pass" and result.warnings == ()
    assert result.risk.message.startswith("rigid-body motion on the mounts governs (I206)")
    assert result.rigid_body is not None and max(result.rigid_body.frequencies_hz) < 12.0 / 2.5


def test_splitting_a_frame_section_changes_nothing() -> None:
    """The uniform beam's one section as two (the same μ, EJ and roll inertia): the same spatial modes."""
    doc = spatial_doc(BEAM)
    split = copy.deepcopy(doc)
    split["frame"].update(
        stations=[0.0, 3.7, 10.0],
        mass_per_length=[5000.0, 5000.0],
        bending_stiffness=[5.0e9, 5.0e9],
        roll_inertia_per_length=[1200.0, 1200.0],
    )
    a = spatial.spatial_set(machine(doc))
    b = spatial.spatial_set(machine(split))
    np.testing.assert_allclose(b.rigid_body.frequencies_hz, a.rigid_body.frequencies_hz, rtol=1e-12)
    np.testing.assert_allclose(b.coupled.frequencies_hz, a.coupled.frequencies_hz, rtol=1e-9)


@settings(max_examples=15, deadline=None)
@given(height=st.floats(0.0, 6.0))
def test_each_coupled_mode_gets_its_own_name(height: float) -> None:
    """Masses high above the frame couple bending, pitch and surge strongly: still one name per mode."""
    doc = spatial_doc(NINE)
    for m in doc["frame"]["masses"]:
        m["z"] = height
    ss = spatial.spatial_set(machine(doc))
    names = ss.coupled.names
    assert len(set(names)) == len(names)
    assert set(names) == {*rigid.MODE_NAMES, *(f"bending {k + 1}" for k in range(ss.bending))}
