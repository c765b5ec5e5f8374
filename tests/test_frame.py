"""The FE frame (physics/frame.py): closed forms, mesh convergence, conditioning.

References: docs/model.md §6–§7. The uniform free–free beam has
p_n = (β_n L)²·√(EJ/(m L⁴)) with β_1 L = 4.730040745, β_2 L = 7.853204624.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

import dgvib
from conftest import (
    BETA1,
    BETA2,
    all_frequencies,
    load_dict,
    lumped,
    machine_dict,
    mirrored,
    mount,
    uniform_machine,
    uniform_mode,
)
from dgvib.physics import frame

L, MU, EJ = 10.0, 5000.0, 5e9


def closed_form(beta: float, length: float = L, mu: float = MU, ej: float = EJ) -> float:
    """Free–free uniform beam frequency (β L)²·√(EJ/(m L⁴)). [rad/s]"""
    return beta**2 * np.sqrt(ej / (mu * length**4))


def test_uniform_first_mode_closed_form():
    fm = frame.frame_model([0.0, L], [MU], [EJ])
    lam, _ = frame.free_modes(fm, 1)
    # Hermite elements converge as h⁴; at the default 48 elements the error is ~6e-8,
    # and βL is given to 10 digits, so 1e-6 is the accuracy docs/model.md §7 promises.
    assert_allclose(np.sqrt(lam[0]), closed_form(BETA1), rtol=1e-6)


def test_uniform_first_mode_through_analyse():
    r = dgvib.analyse(uniform_machine())
    # Same bound as above, through the whole Machine -> Result path (Hz).
    assert_allclose(r.frequencies.free_bending, closed_form(BETA1) / (2 * np.pi), rtol=1e-6)


def test_uniform_second_mode_closed_form():
    fm = frame.frame_model([0.0, L], [MU], [EJ], elements=96)
    lam, _ = frame.free_modes(fm, 2)
    p = np.sqrt(lam)
    # The second mode has twice the curvature wavenumber, so its h⁴ error is ~(7.85/4.73)⁴
    # times the first's: ~5e-7 at 48 elements, ~3e-8 at 96. 1e-6 with 96 elements.
    assert_allclose(p, [closed_form(BETA1), closed_form(BETA2)], rtol=1e-6)


def test_uniform_mode_shape_matches_closed_form():
    fm = frame.frame_model([0.0, L], [MU], [EJ])
    _, shapes = frame.free_modes(fm, 1)
    g = frame.normalise_shape(shapes[:, 0])
    assert g[0] > 0
    assert_allclose(np.max(np.abs(g[0::2])), 1.0, rtol=1e-15)
    # Closed form g(ξ)/g(0) with g(0) = 2; the nodal values of the FE eigenvector
    # converge as h⁴ as well (~1e-7 here); 1e-6 of max|g| = 1.
    assert_allclose(g[0::2], uniform_mode(fm.nodes / L) / 2.0, atol=1e-6)


def test_uniform_orthogonality_m1_m2_vanish():
    r = dgvib.analyse(uniform_machine())
    m_total, j = MU * L, MU * L**3 / 12
    # m1 = ∫m g dx [kg] and m2 = ∫m g x dx [kg·m] are sums of terms of size m·L and J/L
    # (|g| <= 1); exactly zero in exact arithmetic, so only round-off (~1e-16 relative).
    assert abs(r.modal.m1) <= 1e-12 * m_total
    assert abs(r.modal.m2) <= 1e-12 * j / L
    assert_allclose(r.modal.m, m_total, rtol=1e-13)
    assert_allclose(r.modal.J, j, rtol=1e-12)
    # Modal mass of the uniform mode normalised to max|g| = 1: M = m L / 4 (∫g² dξ = 1/4
    # for g(ξ)/2); FE error of order h⁴ as above.
    assert_allclose(r.modal.M, m_total / 4, rtol=1e-6)


def test_rigid_modes_carry_no_strain_energy():
    stations = [0.0, 1.5, 4.0, 7.0]
    fm = frame.frame_model(
        stations,
        [3000.0, 6000.0, 4000.0],
        [2e9, 1e10, 4e9],
        mass_x=[2.0],
        mass=[5000.0],
        inertia=[800.0],
        points=[0.5, 6.5],
    )
    k, m = fm.dense()
    # K R = 0 exactly in exact arithmetic; relative to |K|·|R| round-off only.
    scale = np.linalg.norm(k) * np.linalg.norm(fm.rigid, axis=0)
    assert np.all(np.linalg.norm(k @ fm.rigid, axis=0) <= 1e-13 * scale)
    # The free modes are M-orthogonal to the rigid modes (eq. 12) to round-off.
    _, shapes = frame.free_modes(fm, 3)
    rmz = fm.rigid.T @ m @ shapes
    assert np.max(np.abs(rmz)) <= 1e-12 * np.linalg.norm(m)
    # Total mass and centre of mass from the consistent mass matrix equal the integrals.
    lengths = np.diff(stations)
    mus = np.array([3000.0, 6000.0, 4000.0])
    total = float(np.sum(mus * lengths) + 5000.0)
    centre = float((np.sum(mus * lengths * (np.array(stations[:-1]) + lengths / 2)) + 5000.0 * 2.0) / total)
    one = fm.rigid[:, 0]
    assert_allclose(one @ m @ one, total, rtol=1e-13)
    assert_allclose([fm.properties.mass, fm.centre_of_mass], [total, centre], rtol=1e-13)


# --- mesh convergence: default mesh vs a 4× finer mesh -------------------------------


@pytest.mark.parametrize("which", ["uniform", "genset"])
def test_mesh_convergence_default_vs_4x(which, genset):
    machine = uniform_machine() if which == "uniform" else genset
    coarse = all_frequencies(dgvib.analyse(machine))
    fine = all_frequencies(dgvib.analyse(machine, elements=4 * frame.DEFAULT_ELEMENTS))
    # docs/model.md §6.2: the default mesh must agree with a 4× refined one within 1e-6
    # for every reported frequency (h⁴ convergence puts the real difference near 1e-7).
    assert_allclose(coarse, fine, rtol=1e-6)


# --- conditioning: soft mounts on a stiff frame ----------------------------------------


def stiff_soft_machine():
    """Uniform beam, EJ = 1e10 N·m², on two single 1e5 N/m mounts at ±4 m: κ ~ 1e10 and more."""
    return uniform_machine(bending_stiffness=1e10, stiffness=1e5, count=1)


def test_soft_mounts_rigid_frequencies_match_rigid_limit():
    r = dgvib.analyse(stiff_soft_machine())
    c0 = 2 * 1e5
    m_total = MU * L
    k = c0 * 4.0**2
    j = MU * L**3 / 12
    p_bounce = np.sqrt(c0 / m_total)
    p_pitch = np.sqrt(k / j)
    p_full = 2 * np.pi * np.array(r.frequencies.full_fe[:2])
    # Rayleigh: the rigid shapes are trial vectors of the full FE problem, so the full
    # frequencies can only lie below √(C0/m), √(K/J) (the mounts are symmetric, so the
    # rigid shapes are the partial modes). Allow round-off 1e-12.
    assert p_full[0] <= p_bounce * (1 + 1e-12)
    assert p_full[1] <= p_pitch * (1 + 1e-12)
    # How far below: bounce couples to the symmetric bending mode through C2 = C0·g(x_i);
    # second-order perturbation gives δp/p ≈ −½·C2²/(C0·C) with closed forms
    # g = uniform mode / 2 (max|g| = 1), C = p_c²·M, M = m L/4. Higher symmetric modes
    # add ~1 % ((4.73/11.0)⁴ share), so the shift must match the estimate within 5 %.
    # A conditioning loss (a direct eigh(K + K_s, M) is off by 4e-3 at 384 elements)
    # would be 100× the shift itself.
    g_i = uniform_mode(0.1) / 2
    c = closed_form(BETA1, ej=1e10) ** 2 * m_total / 4
    shift = -0.5 * (c0 * g_i) ** 2 / (c0 * c)
    assert_allclose(p_full[0] / p_bounce - 1, shift, rtol=0.05)
    # Pitch couples only to antisymmetric modes, whose p² >= (7.853/4.730)⁴ p_c² ≈ 7.6 p_c²:
    # |δp/p| <= ½·C0·max g²/(7.6·C) ≈ 1e-5.
    assert p_pitch - p_full[1] <= 0.5 * c0 / (7.6 * c) * p_pitch


def test_soft_mounts_do_not_drift_with_mesh():
    machine = stiff_soft_machine()
    coarse = dgvib.analyse(machine, elements=48).frequencies.full_fe
    fine = dgvib.analyse(machine, elements=384).frequencies.full_fe
    # Discretisation of the rigid-body frequencies converges as h⁴ (~1e-9 here); round-off
    # in the deflated solve stays ~1e-8 at 384 elements, while a solve that subtracts
    # the ~1e14 N/m element stiffnesses loses the 1e5 N/m mounts (errors of 1e-3).
    assert_allclose(coarse, fine, rtol=1e-6)


# --- points close to a section boundary --------------------------------------------


def stepped_frame(doc_points):
    """Two sections with a 3.5× step of m and a 6× step of EJ at x = 3 m, mounts at 1, 9 m + one more."""
    x_mount, x_mass = doc_points
    return machine_dict(
        [0.0, 3.0, 10.0],
        [2000.0, 7000.0],
        [2e9, 1.2e10],
        [mount(1.0, 2.5e6, 2), mount(x_mount, 2.5e6, 2), mount(9.0, 2.5e6, 2)],
        masses=[lumped(x_mass, 3000.0, 400.0)],
        rotor_x=9.0,
    )


NEAR_STATION = {
    # (extra mount x, lumped mass x): within 0.1 element (0.021 m) of the station at 3 m.
    "mount-15mm-before": (2.985, 6.0),
    "mount-15mm-after": (3.015, 6.0),
    "mass-5mm-before": (5.0, 2.995),
}


@pytest.mark.parametrize("case", sorted(NEAR_STATION))
def test_point_near_station_keeps_the_sections(case):
    doc = stepped_frame(NEAR_STATION[case])
    r = dgvib.analyse(load_dict(doc))
    x_mass = NEAR_STATION[case][1]
    # Mass, centre of mass and pitch inertia are integrals of the piecewise-constant m(x)
    # plus the lumped mass: exact for the consistent mass matrix, round-off only.
    parts = [(2000.0 * 3.0, 1.5, 3.0), (7000.0 * 7.0, 6.5, 7.0)]
    m_total = sum(m for m, _, _ in parts) + 3000.0
    x_c = (sum(m * x for m, x, _ in parts) + 3000.0 * x_mass) / m_total
    j = sum(m * (length**2 / 12 + (x - x_c) ** 2) for m, x, length in parts) + 3000.0 * (x_mass - x_c) ** 2 + 400.0
    assert_allclose([r.modal.m, r.centre_of_mass, r.modal.J], [m_total, x_c, j], rtol=1e-12)
    # A mount or mass a few mm from a section boundary must not move or smear the
    # boundary: the default mesh still agrees with a 4× finer one within 1e-6
    # (docs/model.md §6.2), and the mirrored frame gives the same frequencies (both
    # discretisations converged to ~1e-7).
    coarse = all_frequencies(r)
    assert_allclose(all_frequencies(dgvib.analyse(load_dict(doc), elements=192)), coarse, rtol=1e-6)
    assert_allclose(all_frequencies(dgvib.analyse(load_dict(mirrored(doc)))), coarse, rtol=1e-6)


def test_interpolate_shape_is_exact_for_cubics():
    nodes = np.array([0.0, 0.7, 2.0, 3.1])
    x = np.linspace(0.0, 3.1, 31)
    w = lambda s: 1.0 - 2.0 * s + 0.5 * s**2 - 0.3 * s**3  # noqa: E731
    dw = lambda s: -2.0 + s - 0.9 * s**2  # noqa: E731
    shape = np.empty(2 * nodes.size)
    shape[0::2], shape[1::2] = w(nodes), dw(nodes)
    # Hermite cubics reproduce any cubic exactly: round-off only.
    assert_allclose(frame.interpolate_shape(nodes, shape, x), w(x), rtol=1e-13, atol=1e-13)


def dense_mounted_reference(fm: frame.FrameModel, x: np.ndarray, c: np.ndarray, count: int) -> np.ndarray:
    """Lowest p² of the FE frame on springs, dense: basis [R, Z] with RᵀK = 0 set exactly, and the
    inverse problem (Cholesky of the stiffness, largest eigenvalues of L⁻¹ M L⁻ᵀ), as dgvib solved it
    before its flexibility solves: good to ~1e-9 where the springs are within 1e4 of the frame's stiffness."""
    k, m = fm.dense()
    z = np.linalg.qr(m @ fm.rigid, mode="complete")[0][:, 2:]
    t = np.hstack([fm.rigid, z])
    at = fm.rows(x) @ t
    kt = at.T @ (c[:, None] * at)
    kt[2:, 2:] += z.T @ k @ z
    mt = t.T @ m @ t
    inv = np.linalg.inv(np.linalg.cholesky(0.5 * (kt + kt.T)))
    mu = np.linalg.eigvalsh(inv @ (0.5 * (mt + mt.T)) @ inv.T)
    return np.sort(1.0 / mu[::-1][:count])


@pytest.mark.parametrize("scale", [1e-2, 1.0, 1e2, 1e4])
def test_full_fe_frequencies_on_mounts_against_a_dense_solve(scale):
    machine = uniform_machine()
    from dgvib.model import mounted

    ms = mounted.mounted_set(machine, elements=48)
    fm = ms.modes.model
    c = ms.mount_stiffness.real * ms.counts * scale
    assert_allclose(frame.mounted_modes(fm, ms.mount_x, c, 5), dense_mounted_reference(fm, ms.mount_x, c, 5), rtol=1e-8)


@pytest.mark.parametrize("scale", [1e-8, 1e-6])
def test_full_fe_frequencies_on_very_soft_mounts_reach_the_limits(genset, scale):
    """Rigid-body frequencies 1e4 below the bending ones, where a factorised K loses the mounts.

    As the springs soften, bounce and pitch tend to the rigid-body partial frequencies of eq. (22)
    (coupling to bending shifts p² by ~C0·g²/C ~ scale·1e-3 relative) and the bending
    frequencies to the free–free ones (shift ~ scale relative).
    """
    from dgvib.model import mounted

    ms = mounted.mounted_set(genset, bending=2)
    fm, bm = ms.modes.model, ms.modes
    c = ms.mount_stiffness.real * ms.counts * scale
    lam = frame.mounted_modes(fm, ms.mount_x, c, 4)
    xs = ms.mount_x - fm.centre_of_mass
    c0, cx, kk = np.sum(c), np.sum(c * xs), np.sum(c * xs * xs)
    from dgvib.physics import modal

    p_t = np.array(modal.rigid_body_frequencies(bm.m, bm.J, c0, cx, kk))
    assert_allclose(np.sqrt(lam[:2]), p_t, rtol=10 * scale)
    assert_allclose(lam[2:], bm.C / bm.M, rtol=10 * scale)
