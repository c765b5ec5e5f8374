"""Harmonic loads and the forced response of the spatial model (model/spatial.py; issue 14 point 3).

- The vertical-plane analysis is the special case: on a set symmetric about the x–z plane with the
  shaft on it, the vertical part (u_z, θ_y, φ) of the response to the unbalance and to a pitch couple
  equals ``mounted.MountedSet.amplitudes`` (mapped: y_c = u_z, α = −θ_y) to 1e-9; the lateral part
  is the response to the lateral component alone, in quadrature, its sign set by the rotation.
- Statics: at ω = 0 the mount forces balance a force, each couple and a torque (net force and
  moment about the centre of mass) on an asymmetric set (mounts below the centre, an inclined pair).
- Superposition, and reciprocity (Maxwell–Betti) for random points and directions.
- Energy: undamped below the first resonance a force's driving-point response is real and positive;
  with damping, the mean power put in by each load is the power the mounts and the frame dissipate.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dgvib.errors import ModelError
from dgvib.io.machine import Machine
from dgvib.model import mounted, spatial
from test_spatial_model import BEAM, NINE, machine, spatial_doc

LATERAL = [1, 3, 5]  # u_y, θ_x, θ_z


def build(doc: dict[str, Any]) -> tuple[Machine, mounted.MountedSet, spatial.SpatialSet]:
    m = machine(doc)
    ms = mounted.mounted_set(m)
    return m, ms, spatial.spatial_set(m, ms)


def as_vertical(a: np.ndarray) -> np.ndarray:
    """Spatial amplitudes in the vertical-plane model's coordinates (φ_1 … φ_N, y_c, α)."""
    return np.concatenate([a[6:], [a[2], -a[4]]])


def asymmetric_doc() -> dict[str, Any]:
    """The 9L set with its mounts 0.4 m below the frame's axis, one inclined pair, an off-axis mass,
    the shaft off the centre plane, frame damping, and a force, both couples and a torque."""
    doc = spatial_doc(NINE)
    for mt in doc["mounts"]:
        mt["z"] = -0.4
    doc["mounts"][3]["inclination"] = 20.0
    doc["mounts"][8]["y"] = 1.1
    doc["frame"]["masses"][0].update(y=0.4, z=1.0, inertia_roll=300.0)
    doc["frame"]["loss_factor"] = 0.03
    doc["rotor"].update(y=0.3, z=0.6, rotation="clockwise")
    doc["excitations"] += [
        {"name": "guide force", "order": 1.5, "force": 8.0e3, "x": 2.0},
        {"name": "yaw couple", "order": 0.5, "moment": 12.0e3, "moment_axis": "yaw", "x": 4.0},
        {"name": "torque", "order": 4.5, "torque": 30.0e3, "speed_law": "quadratic"},
    ]
    return doc


SYMMETRIC = {"9L": build(spatial_doc(NINE)), "beam": build(spatial_doc(BEAM))}
ASYM = build(asymmetric_doc())


def test_the_loads_are_the_vertical_models_harmonics_then_the_spatial_ones() -> None:
    m, ms, ss = ASYM
    loads = spatial.spatial_loads(m, ss)
    assert [ld.kind for ld in loads] == ["unbalance", "pitch", "pitch", "force", "yaw", "torque"]
    assert tuple(ld.harmonic for ld in loads if ld.kind in ("unbalance", "pitch", "force")) == ms.harmonics
    rated = m.rotor.speed
    assert [ld.frequency_hz for ld in loads] == pytest.approx([12.0, 12.0, 24.0, 18.0, 6.0, 54.0])
    assert loads[-1].point == pytest.approx([m.rotor.x, 0.3, 0.6])  # a torque at the rotor's x by default
    half = spatial.spatial_loads(m, ss, rated / 2)
    assert half[0].amplitude == pytest.approx(loads[0].amplitude / 4)  # U·ω²
    assert half[1].amplitude == pytest.approx(loads[1].amplitude / 4)  # quadratic
    assert half[3].amplitude == pytest.approx(loads[3].amplitude)  # constant
    assert half[5].frequency_hz == pytest.approx(27.0)


# --- the vertical-plane analysis is the special case ------------------------------------------


@pytest.mark.parametrize("name", ["9L", "beam"])
@pytest.mark.parametrize("rotation", ["counterclockwise", "clockwise"])
def test_unbalance_on_a_symmetric_set_is_the_vertical_model_plus_a_lateral_part_in_quadrature(
    name: str, rotation: str
) -> None:
    doc = spatial_doc(NINE if name == "9L" else BEAM)
    doc["rotor"]["rotation"] = rotation
    m, ms, ss = build(doc)
    sigma = 1.0 if rotation == "counterclockwise" else -1.0
    rpm = m.rotor.speed
    resp = spatial.spatial_response(m, ss).responses[0]
    a = resp.amplitudes
    today = ms.amplitudes(ms.rotor, [rpm])[0]
    np.testing.assert_allclose(as_vertical(a), today, rtol=0, atol=1e-9 * np.abs(today).max())
    # Lateral part: the response to the lateral component alone, F_y = iσ·F0 (quadrature).
    f0 = resp.load.amplitude
    k = spatial.dynamic_stiffness(m, ss)
    omega = 2 * math.pi * rpm / 60
    shaft = spatial.shaft_position(m)
    real_lateral = spatial.solve_amplitudes(ss, k, omega, spatial.load_vector(ss, shaft, [0, f0, 0]))
    vertical_only = spatial.solve_amplitudes(ss, k, omega, spatial.load_vector(ss, shaft, [0, 0, f0]))
    scale = np.abs(a).max()
    np.testing.assert_allclose(a, vertical_only + 1j * sigma * real_lateral, rtol=0, atol=1e-12 * scale)
    assert np.abs(real_lateral[[0, 2, 4, *range(6, a.size)]]).max() <= 1e-12 * scale  # decoupled exactly
    assert np.abs(vertical_only[LATERAL]).max() <= 1e-12 * scale
    if name == "beam":  # undamped: every amplitude real under a real load, so y and z exactly 90° apart
        assert np.abs(a[2].imag) <= 1e-12 * abs(a[2])
        assert np.abs((a[1] / (1j * sigma)).imag) <= 1e-12 * abs(a[1])
        ratio = resp.mount_displacements[:, 1] / resp.mount_displacements[:, 2]
        assert np.all(np.abs(ratio.real) <= 1e-9 * np.abs(ratio))


@pytest.mark.parametrize("rotation", ["counterclockwise", "clockwise"])
def test_the_unbalance_turns_in_the_sense_the_file_gives(rotation: str) -> None:
    """Seen from +x looking toward −x (up = +z, the viewer's right = forward × up), the force vector
    Re(F·e^{iωt}) turns counterclockwise: its angle in the viewer's (right, up) plane grows."""
    doc = spatial_doc(BEAM)
    doc["rotor"]["rotation"] = rotation
    m = machine(doc)
    ld = spatial.spatial_loads(m, SYMMETRIC["beam"][2])[0]
    forward, up = np.array([-1.0, 0, 0]), np.array([0, 0, 1.0])
    right = np.cross(forward, up)
    t = np.linspace(0.0, 0.2, 5)  # ωt, a fifth of a radian
    f = np.real(ld.force[None, :] * np.exp(1j * t)[:, None])
    angle = np.unwrap(np.arctan2(f @ up, f @ right))
    turning = np.sign(np.diff(angle))
    assert np.all(turning == (1 if rotation == "counterclockwise" else -1))
    assert angle[0] == pytest.approx(math.pi / 2)  # the vertical component is the real one, F0 at t = 0


@pytest.mark.parametrize("name", ["9L", "beam"])
def test_reversing_the_rotation_flips_the_lateral_part_only(name: str) -> None:
    doc = spatial_doc(NINE if name == "9L" else BEAM)
    m, _, ss = SYMMETRIC[name]
    doc["rotor"]["rotation"] = "clockwise"
    m2 = machine(doc)
    a = spatial.spatial_response(m, ss).responses[0].amplitudes
    b = spatial.spatial_response(m2, spatial.spatial_set(m2)).responses[0].amplitudes
    vertical = [0, 2, 4, *range(6, a.size)]
    tol = 1e-12 * np.abs(a).max()
    np.testing.assert_allclose(b[vertical], a[vertical], rtol=0, atol=tol)
    np.testing.assert_allclose(b[LATERAL], -a[LATERAL], rtol=0, atol=tol)
    assert np.abs(a[LATERAL]).max() > 0.1 * np.abs(a).max()


@pytest.mark.parametrize("frame_loss", [0.0, 0.04])
def test_a_pitch_couple_on_a_symmetric_set_is_the_vertical_model(frame_loss: float) -> None:
    doc = spatial_doc(NINE)
    doc["frame"]["loss_factor"] = frame_loss
    m, ms, ss = build(doc)
    for rpm in (m.rotor.speed, 0.8 * m.rotor.speed):
        forced = spatial.spatial_response(m, ss, rpm)
        couples = [r for r in forced.responses if r.load.kind == "pitch"]
        assert len(couples) == 2
        for r, h in zip(couples, ms.harmonics[1:]):
            today = ms.amplitudes(h, [rpm])[0]
            np.testing.assert_allclose(as_vertical(r.amplitudes), today, rtol=0, atol=1e-9 * np.abs(today).max())
            assert np.abs(r.amplitudes[[0, *LATERAL]]).max() <= 1e-12 * np.abs(r.amplitudes).max()
            # The mount forces: the vertical model's per mount, for each of the pair.
            per_mount = ms.mount_forces(today)
            tol = 1e-9 * np.abs(per_mount).max()
            np.testing.assert_allclose(r.mount_forces[0::2, 2], per_mount, rtol=0, atol=tol)
            np.testing.assert_allclose(r.mount_forces[1::2, 2], per_mount, rtol=0, atol=tol)
            assert r.net_force[2] == pytest.approx(ms.hull_force_phasor(today), rel=1e-9, abs=1e-9)


# --- statics: the mounts balance the load --------------------------------------------------------


def test_static_mount_forces_balance_every_load_on_an_asymmetric_set() -> None:
    m, _, ss = ASYM
    k = spatial.dynamic_stiffness(m, ss)
    loads = spatial.spatial_loads(m, ss)
    assert {ld.kind for ld in loads} == {"unbalance", "force", "pitch", "yaw", "torque"}
    for ld in loads:
        r = spatial.respond(ss, k, ld, omega=0.0)
        size = max(np.abs(ld.force).max(), np.abs(ld.couple).max())
        np.testing.assert_allclose(r.net_force, ld.force, rtol=0, atol=1e-9 * size)
        np.testing.assert_allclose(r.net_moment, ld.moment_about(ss.centre), rtol=0, atol=1e-9 * size)
        # The inclined pair and the mounts below the centre do load every direction.
        assert np.abs(r.mount_forces).max() > 1e-3 * size / len(ss.positions)


def test_a_pitch_couple_pushes_the_far_end_up_as_the_vertical_model_does() -> None:
    """The sign convention in words: the file's pitch couple turns +x upward (static, symmetric set)."""
    m, _, ss = SYMMETRIC["beam"]
    ld = spatial.spatial_loads(m, ss)[0]
    couple = spatial.SpatialLoad(
        "couple", "pitch", ld.harmonic, 0.0, 1e4, np.array([5.0, 0, 0]), np.zeros(3, complex),
        np.array([0, -1e4, 0], complex), spatial.load_vector(ss, [5.0, 0, 0], [0, 0, 0], [0, -1e4, 0]),
    )  # fmt: skip
    u = spatial.respond(ss, spatial.dynamic_stiffness(m, ss), couple, omega=0.0).mount_displacements[:, 2].real
    x = ss.positions[:, 0]
    assert np.all(u[x > 5] > 0) and np.all(u[x < 5] < 0)


# --- superposition and reciprocity ------------------------------------------------------------

coordinate = st.floats(-1.0, 1.0)
direction = st.tuples(coordinate, coordinate, coordinate).filter(lambda v: np.linalg.norm(v) > 0.1)


@settings(max_examples=40, deadline=None)
@given(
    a=st.tuples(st.floats(0.0, 10.8), st.floats(-1.2, 1.2), st.floats(-0.5, 1.5)),
    b=st.tuples(st.floats(0.0, 10.8), st.floats(-1.2, 1.2), st.floats(-0.5, 1.5)),
    ea=direction,
    eb=direction,
    hz=st.floats(0.0, 60.0),
    c=st.complex_numbers(max_magnitude=10.0),
)
def test_maxwell_betti_reciprocity_and_superposition(
    a: tuple[float, float, float],
    b: tuple[float, float, float],
    ea: tuple[float, float, float],
    eb: tuple[float, float, float],
    hz: float,
    c: complex,
) -> None:
    m, _, ss = ASYM
    k = spatial.dynamic_stiffness(m, ss)
    omega = 2 * math.pi * hz
    e_a, e_b = np.asarray(ea) / np.linalg.norm(ea), np.asarray(eb) / np.linalg.norm(eb)
    phi_a, phi_b = spatial.point_maps(ss, [a, b])
    from_b = spatial.solve_amplitudes(ss, k, omega, spatial.load_vector(ss, b, e_b))
    from_a = spatial.solve_amplitudes(ss, k, omega, spatial.load_vector(ss, a, e_a))
    u_ab, u_ba = e_a @ phi_a @ from_b, e_b @ phi_b @ from_a
    scale = max(np.linalg.norm(phi_a @ from_b), np.linalg.norm(phi_b @ from_a))
    assert abs(u_ab - u_ba) <= 1e-9 * scale
    both = spatial.solve_amplitudes(ss, k, omega, spatial.load_vector(ss, a, e_a) + c * spatial.load_vector(ss, b, e_b))
    # Round-off scales with the parts, not with their sum (a load and its negative cancel to ~0).
    parts = np.abs(from_a).max() + abs(c) * np.abs(from_b).max()
    np.testing.assert_allclose(both, from_a + c * from_b, rtol=0, atol=1e-9 * parts + 1e-300)


# --- energy -------------------------------------------------------------------------------------


@settings(max_examples=25, deadline=None)
@given(
    p=st.tuples(st.floats(0.0, 10.0), st.floats(-1.0, 1.0), st.floats(-0.5, 1.0)),
    e=direction,
    share=st.floats(0.0, 0.95),
)
def test_undamped_below_the_first_resonance_a_force_moves_its_point_in_phase(
    p: tuple[float, float, float], e: tuple[float, float, float], share: float
) -> None:
    m, _, ss = SYMMETRIC["beam"]  # no loss factor anywhere
    omega = share * 2 * math.pi * ss.coupled.frequencies_hz[0]
    unit = np.asarray(e) / np.linalg.norm(e)
    amplitudes = spatial.solve_amplitudes(ss, spatial.dynamic_stiffness(m, ss), omega, spatial.load_vector(ss, p, unit))
    u = spatial.point_maps(ss, p)[0] @ amplitudes
    assert np.abs(u.imag).max() <= 1e-12 * np.abs(u).max()
    assert unit @ u.real > 0  # K − ω²M positive definite: the force does positive work


def test_mean_power_put_in_is_the_power_the_mounts_and_frame_dissipate() -> None:
    m, _, ss = ASYM
    forced = spatial.spatial_response(m, ss)
    for r in forced.responses:
        ld = r.load
        omega = 2 * math.pi * ld.frequency_hz
        moved = spatial.point_maps(ss, ld.point)[0] @ r.amplitudes
        turned = spatial.rotation_map(ss, ld.point[0]) @ r.amplitudes
        # <F·v> = ½ Re(F̄·iωu) for harmonic F and u.
        power_in = 0.5 * np.real(np.conj(ld.force) @ (1j * omega * moved) + np.conj(ld.couple) @ (1j * omega * turned))
        # Hysteretic spring f = k(1 + iη)δ: ½ ω Im(δ̄·f); the frame's modes C_k(1 + iη_f).
        mounts = 0.5 * omega * np.sum(np.imag(np.conj(r.mount_displacements) * r.mount_forces))
        frame = 0.5 * omega * m.frame.loss_factor * np.sum(ss.frame_stiffness * np.abs(r.amplitudes) ** 2)
        assert power_in > 0
        assert power_in == pytest.approx(mounts + frame, rel=1e-9)


# --- totals and refusals ------------------------------------------------------------------------


def test_totals_are_overall_rms_by_coherent_groups() -> None:
    m, _, ss = ASYM
    forced = spatial.spatial_response(m, ss)
    f = np.stack([r.mount_forces for r in forced.responses])
    # Unbalance and 1st-order couple share 12 Hz (one group, magnitudes add); the others rss.
    groups = [np.abs(f[0]) + np.abs(f[1]), *(np.abs(f[j]) for j in range(2, 6))]
    expected = np.sqrt(sum(g * g for g in groups) / 2)
    np.testing.assert_allclose(forced.mount_forces_rms, expected, rtol=1e-12)
    assert forced.amplitudes.shape == (6, 6 + ss.bending)
    z = np.stack([np.abs(r.mount_displacements[:, 2]) for r in forced.responses])
    zz = np.sqrt(((z[0] + z[1]) ** 2 + (z[2:] ** 2).sum(axis=0)) / 2)
    assert forced.largest_vertical_rms == pytest.approx(zz.max(), rel=1e-12)
    assert forced.largest_lateral_rms > 0 and np.all(forced.net_moment_rms > 0)
    for r in forced.responses:
        assert r.largest_vertical == pytest.approx(np.abs(r.mount_displacements[:, 2]).max())


def test_an_undamped_resonance_is_refused() -> None:
    m, _, ss = SYMMETRIC["beam"]  # no loss factor
    at = 60.0 * float(ss.coupled.frequencies_hz[2])
    with pytest.raises(ModelError, match="undamped resonance"):
        spatial.spatial_response(m, ss, at)
    assert np.all(np.isfinite(spatial.spatial_response(m, ss, 1.01 * at).amplitudes))
