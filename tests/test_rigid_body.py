"""The six-degree-of-freedom rigid-body model (physics/rigid.py) against independent references.

Closed forms of decoupled and two-degree-of-freedom coupled sets (Harris' Shock and
Vibration Handbook, ch. 3, "Vibration of a resiliently supported rigid body"), the
potential energy of the springs under exact rotations (scipy's Rotation), the
component definitions of the inertia tensor, and invariances of the physics.
Axes: x along the frame, y to port, z up; q = (u_x, u_y, u_z, θ_x, θ_y, θ_z) at C.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

from dgvib.physics import rigid

TWO_PI = 2 * np.pi
FAST = settings(max_examples=60, deadline=None)

# --------------------------------------------------------------------------- helpers


def four_mounts(p: float, w: float, z: float, k: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
    """Four equal mounts at (±p, ±w, z), axes along x, y, z: positions (4, 3), stiffnesses (4, 3, 3)."""
    positions = np.array([[sx * p, sy * w, z] for sx in (1, -1) for sy in (1, -1)], dtype=float)
    return positions, np.array([np.diag(k)] * 4, dtype=float)


def two_dof_eigenvalues(k11: float, k12: float, k22: float, m1: float, m2: float) -> np.ndarray:
    """Roots of det(K − λ diag(m1, m2)) = 0: m1 m2 λ² − (m1 k22 + m2 k11) λ + (k11 k22 − k12²) = 0."""
    b = m1 * k22 + m2 * k11
    disc = np.sqrt((m1 * k22 - m2 * k11) ** 2 + 4 * m1 * m2 * k12**2)
    upper = (b + disc) / (2 * m1 * m2)
    lower = (k11 * k22 - k12**2) / (m1 * m2 * upper)  # Vieta: no cancellation
    return np.array([lower, upper])


def inertia_by_components(masses: np.ndarray, r: np.ndarray) -> np.ndarray:
    """I_xx = Σm(y² + z²), I_xy = −Σm x y, … of point masses about the origin (Goldstein eq. 5.7)."""
    x, y, z = r[:, 0], r[:, 1], r[:, 2]
    s = lambda a: float(np.sum(masses * a))  # noqa: E731
    return np.array(
        [
            [s(y * y + z * z), -s(x * y), -s(x * z)],
            [-s(x * y), s(x * x + z * z), -s(y * z)],
            [-s(x * z), -s(y * z), s(x * x + y * y)],
        ]
    )


@dataclass(frozen=True)
class GenSet:
    """A set described as a user would: frame line, lumped parts, single mounts."""

    stations: np.ndarray
    mu: np.ndarray
    rho: np.ndarray
    z_line: float
    part_mass: np.ndarray
    part_centre: np.ndarray  # (p, 3)
    part_inertia: np.ndarray  # (p, 3): roll, pitch, yaw about own centre
    mount_pos: np.ndarray  # (n, 3)
    mount_k: np.ndarray  # (n, 3): long, lat, compression
    mount_tilt: np.ndarray  # (n,)
    counts: np.ndarray  # (n,)

    def matrices(self) -> tuple[np.ndarray, np.ndarray]:
        line = rigid.inertia_of_line(self.stations, self.mu, self.rho, self.z_line)
        parts = [line] + [
            (float(m), c, np.diag(i)) for m, c, i in zip(self.part_mass, self.part_centre, self.part_inertia)
        ]
        mass, centre, tensor = rigid.combine(parts)
        k = rigid.mount_stiffness(*self.mount_k.T, self.mount_tilt)
        return rigid.mass_matrix(mass, tensor), rigid.stiffness_matrix(self.mount_pos, k, self.counts, centre)

    def frequencies(self) -> np.ndarray:
        return rigid.rigid_body_modes(*self.matrices())[0]


positive = st.floats(0.5, 2.0)


@st.composite
def gensets(draw: st.DrawFn) -> GenSet:
    """Random sets whose mounts span all four quadrants, so K is positive definite."""
    sections = draw(st.integers(1, 4))
    lengths = np.array(draw(st.lists(st.floats(0.3, 2.0), min_size=sections, max_size=sections)))
    stations = draw(st.floats(-1.0, 1.0)) + np.concatenate([[0.0], np.cumsum(lengths)])
    mu = 1000.0 * np.array(draw(st.lists(positive, min_size=sections, max_size=sections)))
    rho = 300.0 * np.array(draw(st.lists(positive, min_size=sections, max_size=sections)))
    p = draw(st.integers(0, 3))
    part_mass = 2000.0 * np.array(draw(st.lists(positive, min_size=p, max_size=p)))
    part_centre = np.array(draw(st.lists(st.tuples(*[st.floats(-1.0, 3.0)] * 3), min_size=p, max_size=p))).reshape(p, 3)
    part_inertia = 500.0 * np.array(draw(st.lists(st.tuples(*[positive] * 3), min_size=p, max_size=p))).reshape(p, 3)
    quadrants = [(1, 1), (1, -1), (-1, 1), (-1, -1)]
    mount_pos = np.array(
        [
            [1.5 + sx * draw(st.floats(0.5, 3.0)), sy * draw(st.floats(0.3, 1.2)), draw(st.floats(-1.0, 0.5))]
            for sx, sy in quadrants
        ]
    )
    mount_k = 1e6 * np.array(draw(st.lists(st.tuples(*[st.floats(0.2, 5.0)] * 3), min_size=4, max_size=4)))
    tilt = np.array(draw(st.lists(st.floats(-0.7, 0.7), min_size=4, max_size=4)))
    counts = np.array(draw(st.lists(st.integers(1, 3), min_size=4, max_size=4)), dtype=float)
    return GenSet(
        stations,
        mu,
        rho,
        draw(st.floats(-0.5, 1.0)),
        part_mass,
        part_centre,
        part_inertia,
        mount_pos,
        mount_k,
        tilt,
        counts,
    )


def assert_same_frequencies(a: np.ndarray, b: np.ndarray, rtol: float = 1e-9) -> None:
    assert_allclose(a, b, rtol=rtol, atol=rtol * float(np.max(b)))


# --------------------------------------------------------------------------- closed forms


M_SET, I_SET = 9000.0, np.array([2100.0, 15000.0, 16500.0])
P, W = 1.7, 0.55  # mounts at (±P, ±W)
K_MOUNT = (1.1e6, 0.7e6, 3.3e6)  # long, lat, vertical, one mount [N/m]


def closed_form_uncoupled(k: tuple[float, float, float], m: float, inertia: np.ndarray) -> dict[str, float]:
    """Each partial frequency of four mounts at (±P, ±W) in the plane of C, Harris ch. 3 [Hz]."""
    kx, ky, kz = (4 * v for v in k)
    omega2 = {
        "surge": kx / m,
        "sway": ky / m,
        "bounce": kz / m,
        "roll": kz * W**2 / inertia[0],
        "pitch": kz * P**2 / inertia[1],
        "yaw": (kx * W**2 + ky * P**2) / inertia[2],
    }
    return {name: np.sqrt(v) / TWO_PI for name, v in omega2.items()}


def test_decoupled_set_matches_closed_forms_and_shares_are_one_hot():
    positions, k = four_mounts(P, W, 0.0, K_MOUNT)
    mass = rigid.mass_matrix(M_SET, np.diag(I_SET))
    stiffness = rigid.stiffness_matrix(positions, k, np.ones(4), np.zeros(3))
    f, shapes, shares = rigid.rigid_body_modes(mass, stiffness)
    expected = closed_form_uncoupled(K_MOUNT, M_SET, I_SET)
    order = sorted(expected, key=expected.__getitem__)
    values = np.array([expected[n] for n in order])
    assert np.all(np.diff(values) > 0.05 * values[1:])  # well separated: each mode is one coordinate
    assert_allclose(f, values, rtol=1e-10)
    assert rigid.mode_names(shares) == tuple(order)
    one_hot = np.zeros((6, 6))
    for mode, name in enumerate(order):
        one_hot[rigid.MODE_NAMES.index(name), mode] = 1.0
    assert_allclose(shares, one_hot, atol=1e-12)
    assert_allclose(np.abs(shapes), one_hot / np.sqrt(np.diag(mass))[:, None], atol=1e-12)


@FAST
@given(
    st.tuples(*[st.floats(1e5, 1e7)] * 3),
    st.floats(1e3, 3e4),
    st.tuples(*[st.floats(5e2, 5e4)] * 3),
)
def test_decoupled_closed_forms_hold_for_any_values(k, m, inertia):
    positions, kk = four_mounts(P, W, 0.0, k)
    f = rigid.rigid_body_modes(
        rigid.mass_matrix(m, np.diag(inertia)), rigid.stiffness_matrix(positions, kk, np.ones(4), np.zeros(3))
    )[0]
    assert_allclose(f, sorted(closed_form_uncoupled(k, m, np.array(inertia)).values()), rtol=1e-10)


def test_mounts_below_the_centre_couple_sway_with_roll_and_surge_with_pitch():
    a = 0.45  # mounts a below C
    kx, ky, kz = K_MOUNT
    positions, k = four_mounts(P, W, -a, K_MOUNT)
    stiffness = rigid.stiffness_matrix(positions, k, np.ones(4), np.zeros(3))
    # Sign: a mount at d = (x, y, −a) moves by u + θ × d, whose y part is u_y + θ_z x + a θ_x and
    # x part u_x − a θ_y − θ_z y. A positive roll (port side up) swings the mount, below C, to
    # port, the same way as a positive sway: K_y,rx = +ΣK_y a. A positive pitch (bow down) swings
    # it aft, against a positive surge: K_x,ry = −ΣK_x a. x and y are symmetric, so nothing else couples.
    assert_allclose(stiffness[1, 3], 4 * ky * a, rtol=1e-12)
    assert_allclose(stiffness[0, 4], -4 * kx * a, rtol=1e-12)
    sway_roll = two_dof_eigenvalues(4 * ky, 4 * ky * a, 4 * kz * W**2 + 4 * ky * a**2, M_SET, I_SET[0])
    surge_pitch = two_dof_eigenvalues(4 * kx, -4 * kx * a, 4 * kz * P**2 + 4 * kx * a**2, M_SET, I_SET[1])
    bounce = 4 * kz / M_SET
    yaw = 4 * (kx * W**2 + ky * P**2) / I_SET[2]
    expected = np.sqrt(np.sort(np.concatenate([sway_roll, surge_pitch, [bounce, yaw]]))) / TWO_PI
    mass = rigid.mass_matrix(M_SET, np.diag(I_SET))
    f, shapes, shares = rigid.rigid_body_modes(mass, stiffness)
    assert_allclose(f, expected, rtol=1e-10)
    # The lower sway–roll mode: (K − λM)φ = 0 gives θ_x/u_y = (λm − K_y)/(K_y a), and the shares
    # m u_y², I_xx θ_x² (M diagonal).
    lam = sway_roll[0]
    mode = int(np.argmin(np.abs(f - np.sqrt(lam) / TWO_PI)))
    ratio = (lam * M_SET - 4 * ky) / (4 * ky * a)
    assert_allclose(shapes[3, mode] / shapes[1, mode], ratio, rtol=1e-9)
    share_y = M_SET / (M_SET + I_SET[0] * ratio**2)
    assert_allclose(shares[[1, 3], mode], [share_y, 1 - share_y], rtol=1e-9)
    assert_allclose(np.delete(shares[:, mode], [1, 3]), 0.0, atol=1e-12)


@FAST
@given(st.floats(1e5, 1e7), st.floats(1e5, 1e7), st.floats(1e5, 1e7), st.floats(-1.2, 1.2), st.floats(0.2, 1.5))
def test_inclined_mirror_pair_has_the_equivalent_stiffness(k_x, k_l, k_c, theta, w):
    positions, k = rigid.mirror_pair((0.7, -w, -0.3), k_x, k_l, k_c, theta)
    assert_allclose(positions, [[0.7, w, -0.3], [0.7, -w, -0.3]])
    c, s = np.cos(theta), np.sin(theta)
    total = k.sum(axis=0)
    scale = max(k_x, k_l, k_c)
    expected = np.diag([2 * k_x, 2 * (k_c * s**2 + k_l * c**2), 2 * (k_c * c**2 + k_l * s**2)])
    assert_allclose(total, expected, rtol=1e-12, atol=1e-12 * scale)  # K_yz of the pair cancels
    # One mount: k = k_l a aᵀ + k_c b bᵀ + k_x e_x e_xᵀ with a, b the local y, z axes rotated by ±θ.
    for tilt, one in zip((theta, -theta), k):
        axes = Rotation.from_euler("x", tilt).apply(np.eye(3))  # rows: the rotated local x, y, z
        reference = sum(kk * np.outer(e, e) for kk, e in zip((k_x, k_l, k_c), axes))
        assert_allclose(one, reference, rtol=1e-12, atol=1e-12 * scale)
        assert_allclose(one[1, 2], (k_l - k_c) * np.sin(tilt) * np.cos(tilt), rtol=1e-10, atol=1e-12 * scale)
    # θ > 0 at +y: the compression axis (0, −sin θ, cos θ) leans inboard, toward −y.
    assert_allclose(k[0] @ np.array([0.0, -s, c]), k_c * np.array([0.0, -s, c]), atol=1e-9 * scale)


# --------------------------------------------------------------------------- an independent model


def spring_energy(q, positions, k_local, tilt, counts, centre):
    """V(q) = ½ Σ count Σ_axes k (e·Δ)², Δ = R(θ) d − d + u with an exact rotation (scipy)."""
    d = positions - centre
    delta = Rotation.from_rotvec(q[3:]).apply(d) - d + q[:3]
    energy = 0.0
    for i in range(d.shape[0]):
        axes = Rotation.from_euler("x", tilt[i]).apply(np.eye(3))
        energy += 0.5 * counts[i] * float(np.sum(k_local[i] * (axes @ delta[i]) ** 2))
    return energy


def hessian(fun, h: float = 1e-6) -> np.ndarray:
    """Central second differences: (V(+i+j) − V(+i−j) − V(−i+j) + V(−i−j)) / 4h²."""
    out = np.empty((6, 6))
    e = np.eye(6) * h
    for i in range(6):
        for j in range(i, 6):
            v = fun(e[i] + e[j]) - fun(e[i] - e[j]) - fun(-e[i] + e[j]) + fun(-e[i] - e[j])
            out[i, j] = out[j, i] = v / (4 * h * h)
    return out


MOUNTS = st.integers(1, 6).flatmap(
    lambda n: st.tuples(
        st.lists(st.tuples(st.floats(-3, 3), st.floats(-1.5, 1.5), st.floats(-1, 1)), min_size=n, max_size=n),
        st.lists(st.tuples(*[st.floats(1e5, 1e7)] * 3), min_size=n, max_size=n),
        st.lists(st.floats(-1.0, 1.0), min_size=n, max_size=n),
        st.lists(st.integers(1, 4), min_size=n, max_size=n),
    )
)


@settings(max_examples=40, deadline=None)
@given(MOUNTS, st.tuples(st.floats(-1, 1), st.floats(-0.3, 0.3), st.floats(-0.5, 1)))
def test_stiffness_matrix_is_the_hessian_of_the_spring_energy(mounts, centre):
    pos, k_local, tilt, counts = (np.array(v, dtype=float) for v in mounts)
    c = np.array(centre)
    k = rigid.mount_stiffness(*k_local.T, tilt)
    stiffness = rigid.stiffness_matrix(pos, k, counts, c)
    reference = hessian(lambda q: spring_energy(q, pos, k_local, tilt, counts, c))
    scale = float(np.max(np.abs(reference)))
    assert_allclose(stiffness, reference, rtol=1e-5, atol=1e-6 * scale)


# --------------------------------------------------------------------------- invariances


@FAST
@given(gensets(), st.floats(-50.0, 50.0))
def test_shifting_the_x_origin_changes_nothing(s, shift):
    moved = replace(
        s,
        stations=s.stations + shift,
        part_centre=s.part_centre + [shift, 0, 0],
        mount_pos=s.mount_pos + [shift, 0, 0],
    )
    assert_same_frequencies(moved.frequencies(), s.frequencies())


@FAST
@given(gensets())
def test_mirroring_port_and_starboard_changes_nothing(s):
    flip = np.array([1.0, -1.0, 1.0])
    mirrored = replace(s, part_centre=s.part_centre * flip, mount_pos=s.mount_pos * flip, mount_tilt=-s.mount_tilt)
    assert_same_frequencies(mirrored.frequencies(), s.frequencies())


@FAST
@given(gensets(), st.floats(0.01, 100.0))
def test_frequencies_scale_as_the_root_of_stiffness_over_mass(s, factor):
    f = s.frequencies()
    assert_same_frequencies(replace(s, mount_k=s.mount_k * factor).frequencies(), f * np.sqrt(factor))
    heavier = replace(s, mu=s.mu * factor, rho=s.rho * factor, part_mass=s.part_mass * factor)
    heavier = replace(heavier, part_inertia=s.part_inertia * factor)
    assert_same_frequencies(heavier.frequencies(), f / np.sqrt(factor))


@FAST
@given(gensets())
def test_shapes_are_m_orthonormal_and_shares_sum_to_one(s):
    mass, stiffness = s.matrices()
    f, shapes, shares = rigid.rigid_body_modes(mass, stiffness)
    assert np.all(np.diff(f) >= 0)
    assert_allclose(shapes.T @ mass @ shapes, np.eye(6), atol=1e-10)
    lam = (TWO_PI * f) ** 2
    assert_allclose(shapes.T @ stiffness @ shapes, np.diag(lam), atol=1e-10 * lam[-1])
    assert_allclose(shares.sum(axis=0), 1.0, rtol=1e-12)
    # The share is the energy of coordinate j: φ_j (Mφ)_j, an independent elementwise product.
    for mode in range(6):
        assert_allclose(shares[:, mode], shapes[:, mode] * (mass @ shapes[:, mode]), rtol=1e-12, atol=1e-15)


@FAST
@given(gensets(), st.lists(st.floats(-1.0, 1.0), min_size=6, max_size=6).filter(lambda v: np.linalg.norm(v) > 1e-3))
def test_rayleigh_quotient_lies_between_the_extreme_eigenvalues(s, trial):
    mass, stiffness = s.matrices()
    lam = (TWO_PI * rigid.rigid_body_modes(mass, stiffness)[0]) ** 2
    v = np.array(trial)
    quotient = (v @ stiffness @ v) / (v @ mass @ v)
    assert lam[0] * (1 - 1e-10) <= quotient <= lam[-1] * (1 + 1e-10)


def test_unrestrained_motion_is_zero_frequency_and_indefinite_stiffness_raises():
    mass = rigid.mass_matrix(M_SET, np.diag(I_SET))
    one = rigid.stiffness_matrix([[0.3, 0.2, -0.4]], [np.diag(K_MOUNT)], [1], np.zeros(3))
    f = rigid.rigid_body_modes(mass, one)[0]
    assert_allclose(f[:3], 0.0, atol=1e-6 * f[-1])  # a single mount restrains three motions only
    assert np.all(f[3:] > 0.1)
    bad = one - 1e3 * np.eye(6)
    with pytest.raises(np.linalg.LinAlgError):
        rigid.rigid_body_modes(mass, bad)


# --------------------------------------------------------------------------- inertia


@FAST
@given(st.floats(0.5, 20.0), st.floats(10.0, 1e4), st.floats(0.0, 500.0), st.floats(-2.0, 2.0), st.floats(-5, 5))
def test_uniform_line_inertia(length, mu, rho, z, x0):
    mass, centre, tensor = rigid.inertia_of_line([x0, x0 + length], [mu], [rho], z)
    assert_allclose(mass, mu * length, rtol=1e-14)
    assert_allclose(centre, [x0 + length / 2, 0.0, z], rtol=1e-14, atol=1e-14 * length)
    expected = np.diag([rho * length, mu * length**3 / 12, mu * length**3 / 12])
    assert_allclose(tensor, expected, rtol=1e-12, atol=1e-12 * mu * length**3)


@FAST
@given(
    st.lists(st.tuples(st.floats(0.1, 3.0), st.floats(10.0, 1e4), st.floats(0.0, 500.0)), min_size=1, max_size=5),
    st.data(),
)
def test_splitting_a_section_changes_nothing(sections, data):
    lengths, mu, rho = (np.array(v) for v in zip(*sections))
    stations = np.concatenate([[0.0], np.cumsum(lengths)])
    i = data.draw(st.integers(0, len(lengths) - 1))
    cut = stations[i] + data.draw(st.floats(0.05, 0.95)) * lengths[i]
    split = np.insert(stations, i + 1, cut)
    whole = rigid.inertia_of_line(stations, mu, rho, 0.4)
    parts = rigid.inertia_of_line(split, np.insert(mu, i, mu[i]), np.insert(rho, i, rho[i]), 0.4)
    assert_allclose(parts[0], whole[0], rtol=1e-12)
    assert_allclose(parts[1], whole[1], rtol=1e-12, atol=1e-12 * stations[-1])
    assert_allclose(parts[2], whole[2], rtol=1e-12, atol=1e-12 * np.max(whole[2]))


@FAST
@given(st.floats(1.0, 1e4), st.tuples(*[st.floats(-3.0, 3.0)] * 3), st.tuples(*[st.floats(-1.0, 1.0)] * 3))
def test_a_point_mass_adds_its_parallel_axis_term(m, d, c0):
    body_mass, body_tensor = 5000.0, np.array([[900.0, -40.0, 25.0], [-40.0, 4000.0, 60.0], [25.0, 60.0, 4200.0]])
    c0, d = np.array(c0), np.array(d)
    total, centre, tensor = rigid.combine([(body_mass, c0, body_tensor), (m, c0 + d, np.zeros((3, 3)))])
    assert_allclose(total, body_mass + m)
    assert_allclose(centre, c0 + m * d / (body_mass + m), atol=1e-14)
    # Carried back from the new centre to c0 (components, Goldstein eq. 5.7): the body's tensor
    # plus the point mass's own term.
    e = centre - c0
    about_c0 = tensor + inertia_by_components(np.array([total]), e[None, :])
    expected = body_tensor + inertia_by_components(np.array([m]), d[None, :])
    assert_allclose(about_c0, expected, rtol=1e-10, atol=1e-10 * np.max(expected))


@FAST
@given(st.lists(st.tuples(st.floats(1.0, 1e3), st.tuples(*[st.floats(-3.0, 3.0)] * 3)), min_size=1, max_size=8))
def test_combined_point_masses_match_the_component_definition(points):
    masses = np.array([p[0] for p in points])
    r = np.array([p[1] for p in points])
    total, centre, tensor = rigid.combine([(m, x, np.zeros((3, 3))) for m, x in zip(masses, r)])
    expected = inertia_by_components(masses, r - np.sum(masses[:, None] * r, axis=0) / masses.sum())
    assert_allclose(tensor, expected, rtol=1e-10, atol=1e-10 * max(1.0, float(np.max(np.abs(expected)))))


# --------------------------------------------------------------------------- statics


def test_weight_on_a_symmetric_set_deflects_bounce_only():
    g = 9.80665
    positions, k = four_mounts(P, W, 0.0, K_MOUNT)
    stiffness = rigid.stiffness_matrix(positions, k, np.ones(4), np.zeros(3))
    q = rigid.static_deflection(stiffness, [0, 0, -M_SET * g, 0, 0, 0])
    assert_allclose(q, [0, 0, -M_SET * g / (4 * K_MOUNT[2]), 0, 0, 0], atol=1e-15)
    forces = rigid.mount_forces(q, positions, k, np.zeros(3))
    assert_allclose(forces, np.tile([0.0, 0.0, -M_SET * g / 4], (4, 1)), atol=1e-9)


@FAST
@given(gensets(), st.tuples(*[st.floats(-1e5, 1e5)] * 6))
def test_mount_forces_balance_the_load(s, load):
    mass, centre, _ = rigid.combine([rigid.inertia_of_line(s.stations, s.mu, s.rho, s.z_line)])
    k = rigid.mount_stiffness(*s.mount_k.T, s.mount_tilt)
    q = rigid.static_deflection(rigid.stiffness_matrix(s.mount_pos, k, s.counts, centre), load)
    deflection = rigid.mount_deflections(q, s.mount_pos, centre)
    # u + θ × d by an explicit small rotation matrix: I + [θ]× applied to d.
    theta = q[3:]
    small = np.array([[0, -theta[2], theta[1]], [theta[2], 0, -theta[0]], [-theta[1], theta[0], 0]])
    d = s.mount_pos - centre
    assert_allclose(deflection, q[:3] + d @ small.T, rtol=1e-12, atol=1e-15)
    f = rigid.mount_forces(q, s.mount_pos, k, centre) * s.counts[:, None]
    resultant = np.concatenate([f.sum(axis=0), np.cross(d, f).sum(axis=0)])
    assert_allclose(resultant, load, rtol=1e-8, atol=1e-8 * max(1.0, float(np.max(np.abs(load)))))


@settings(max_examples=60, deadline=None)
@given(
    st.integers(1, 12).flatmap(
        lambda n: st.lists(st.lists(st.floats(-0.05, 1.0), min_size=n, max_size=n), min_size=n, max_size=n)
    )
)
def test_the_name_assignment_is_the_optimal_one(weights):
    """largest_assignment against scipy.optimize's linear_sum_assignment (an independent solver): the same
    largest total, zeros and slightly negative shares included."""
    from scipy.optimize import linear_sum_assignment

    w = np.asarray(weights)
    rows, cols = rigid.largest_assignment(w)
    assert sorted(cols) == list(range(w.shape[0])) and sorted(rows) == list(range(w.shape[0]))
    r, c = linear_sum_assignment(-w)
    assert w[rows, cols].sum() == pytest.approx(w[r, c].sum(), abs=1e-12)
