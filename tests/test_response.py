"""Forced response to the rotor unbalance (physics/response.py, eq. 23–26 via analyse).

The reference solve is written here from docs/model.md §4.1–§4.2 alone: the damped dynamic
stiffness is built by hand from the reported modal constants and solved by Cramer's rule.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

import dgvib
from conftest import lumped, make_machine, mount, uniform_machine, uniform_node, with_modes
from dgvib.errors import ModelError
from dgvib.standards import iso21940

TWO_PI = 2 * np.pi
L = 10.0


def cramer(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve a 3×3 complex system by Cramer's rule."""
    det = np.linalg.det
    d = det(a)
    out = np.empty(3, dtype=complex)
    for i in range(3):
        ai = a.copy()
        ai[:, i] = b
        out[i] = det(ai) / d
    return out


def dynamic_stiffness(r: dgvib.Result, omega: float, sums: tuple) -> np.ndarray:
    """K_r − ω²·M_r from mount sums (C0, Cx, K, ΣC_i g_i², C2, C3), complex with damping."""
    c0, cx, k, cg2, c2, c3 = sums
    md = r.modal
    kr = np.array([[md.C + cg2, c2, c3], [c2, c0, cx], [c3, cx, k]])
    return kr - omega**2 * np.diag([md.M, md.m, md.J])


def uniform_eta_sums(r: dgvib.Result, eta: float) -> tuple:
    """Mount sums when every mount has the same η: each reported sum times (1 + iη)."""
    md, d = r.modal, 1 + 1j * eta
    return (md.C0 * d, md.Cx * d, md.K * d, (md.C1 - md.C) * d, md.C2 * d, md.C3 * d)


def station_sums(c: np.ndarray, eta: np.ndarray, x: np.ndarray, g: np.ndarray) -> tuple:
    """Mount sums of eq. 21, 25 written out, with complex stiffness c(1 + iη) per station."""
    cc = c * (1 + 1j * eta)
    return (cc.sum(), (cc * x).sum(), (cc * x * x).sum(), (cc * g * g).sum(), (cc * g).sum(), (cc * g * x).sum())


def load(r: dgvib.Result, force: float, x_f: float) -> np.ndarray:
    """Generalised force F0·(g(x_f), 1, x_f) with x_f from the centre of mass (eq. 26)."""
    return force * np.array([r.modal.g_xf, 1.0, x_f - r.centre_of_mass])


def two_station_g(r: dgvib.Result, x: np.ndarray, c: np.ndarray) -> np.ndarray:
    """g at two mount stations (x from the centre of mass), from C2 = Σc_i g_i and C3 = Σc_i g_i x_i."""
    return np.linalg.solve(np.array([c, c * x]), [r.modal.C2, r.modal.C3])


def asymmetric_machine():
    """Non-uniform frame, lumped masses with inertia, two unequal stations with different η."""
    return make_machine(
        [0.0, 2.0, 6.0, 8.0],
        [3000.0, 7000.0, 4000.0],
        [4e9, 1.2e10, 3e9],
        [mount(0.6, 3e6, 2, 0.05, "A"), mount(7.1, 2e6, 3, 0.2, "B")],
        masses=[lumped(1.0, 2500.0, 600.0), lumped(7.0, 6000.0, 2000.0)],
        rotor_x=7.0,
        speed=720.0,
        unbalance=0.5,
    )


CASES = {
    # name: (machine factory, stations as (x, stiffness of one mount, count, η))
    "uniform": (lambda: uniform_machine(), ((1.0, 2.5e6, 2, 0.0), (9.0, 2.5e6, 2, 0.0))),
    "uniform-damped": (
        lambda: uniform_machine(loss_factor=0.15, speed=900.0),
        ((1.0, 2.5e6, 2, 0.15), (9.0, 2.5e6, 2, 0.15)),
    ),
    "asymmetric": (asymmetric_machine, ((0.6, 3e6, 2, 0.05), (7.1, 2e6, 3, 0.2))),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_forced_response_matches_independent_solve(case):
    factory, stations = CASES[case]
    machine = factory()
    r = dgvib.analyse(machine)
    x, per_mount, count, eta = (np.array(v, dtype=float) for v in zip(*stations))
    xm, c = x - r.centre_of_mass, per_mount * count
    omega = TWO_PI * machine.rotor.speed / 60
    force = machine.rotor.unbalance * omega**2
    # F0 = U·ω²: a product of floats, round-off only.
    assert_allclose(r.response.force, force, rtol=1e-14)
    g = two_station_g(r, xm, c)
    # The recovered g_i must also give C1 − C = ΣC_i g_i² (C1 − C loses ~3 digits of
    # C's ~1e-16 round-off: 1e-10).
    assert_allclose(r.modal.C1 - r.modal.C, np.sum(c * g * g), rtol=1e-10)
    a = cramer(dynamic_stiffness(r, omega, station_sums(c, eta, xm, g)), load(r, force, machine.rotor.x))
    got = [r.response.A_phi, r.response.A_y, r.response.A_alpha]
    # Same equations, different 3×3 solver (LU vs Cramer): round-off times the condition
    # of the dynamic stiffness away from resonance (~1e3), so 1e-10.
    assert_allclose(got, np.abs(a), rtol=1e-10)
    # Mount forces in ONE mount: C_i·|1 + iη_i|·|y(x_i)|, y = g A_φ + A_y + x A_α.
    y = g * a[0] + a[1] + xm * a[2]
    assert_allclose(r.response.mount_forces, per_mount * np.abs(1 + 1j * eta) * np.abs(y), rtol=1e-10)
    # The largest deflection along the frame is at least the deflection at every mount.
    assert r.response.max_deflection >= np.max(np.abs(y)) * (1 - 1e-12)
    assert 0.0 <= r.response.max_deflection_x <= machine.frame.stations[-1]


def test_forced_response_genset_matches_independent_solve(genset):
    # The paper's 3-DOF model, eq. (26): one bending mode.
    r = dgvib.analyse(with_modes(genset, 1))
    omega = TWO_PI * 720 / 60
    # G 6.3 on a 12 t rotor: F0 = m_r·G·ω = 12000·0.0063·75.40 = 5.70 kN (file's comment).
    assert_allclose(r.response.force, 12000 * 6.3e-3 * omega, rtol=1e-14)
    a = cramer(dynamic_stiffness(r, omega, uniform_eta_sums(r, 0.1)), load(r, r.response.force, genset.rotor.x))
    # As above: round-off times the condition of the dynamic stiffness.
    assert_allclose([r.response.A_phi, r.response.A_y, r.response.A_alpha], np.abs(a), rtol=1e-10)


# --- force at a node of g ------------------------------------------------------------


def test_force_at_node_drives_bending_only_through_coupling():
    xi = uniform_node()
    # Closed-form node of the uniform first mode (docs/model.md §7: ≈ 0.2242 L).
    assert_allclose(xi, 0.2242, atol=1e-4)
    at_node = dgvib.analyse(uniform_machine(rotor_x=xi * L))
    at_end = dgvib.analyse(uniform_machine(rotor_x=0.0))
    # FE nodal values of g converge as h⁴ (~1e-7 of max|g| = 1 here).
    assert abs(at_node.modal.g_xf) <= 1e-6
    # max|g| = 1 is taken at x = 0 or x = L, equal by symmetry up to eigenvector
    # round-off (~1e-11).
    assert_allclose(at_end.modal.g_xf, 1.0, rtol=1e-9)
    # Symmetric mounts: C3 = 0, so row 1 of eq. 26 leaves A_φ = −C2·A_y/(C1 − ω²M), and
    # A_y ≈ F0/(C0 − ω²m). Against a force at the end (g = 1, A_φ ≈ F0/(C1 − ω²M)) the
    # ratio is ≈ C2/|C0 − ω²m| ≈ 0.02 at 720 rpm (coupling corrections are O(C2²/C0·C)).
    md = at_node.modal
    omega = TWO_PI * 12.0
    ratio = at_node.response.A_phi / at_end.response.A_phi
    assert ratio < 0.05
    assert_allclose(ratio, md.C2 / abs(md.C0 - omega**2 * md.m), rtol=0.05)


def test_force_and_mounts_at_nodes_excite_no_bending():
    xi = uniform_node()
    nodes = dict(mount_offset=(0.5 - xi) * L)
    at_node = dgvib.analyse(uniform_machine(rotor_x=xi * L, **nodes))
    at_end = dgvib.analyse(uniform_machine(rotor_x=0.0, **nodes))
    # Mounts at the nodes of g: C2 = C0·g(x_i) ≈ 0 (FE error of g ~1e-7), C3 = 0 by symmetry.
    assert abs(at_node.modal.C2) <= 1e-6 * at_node.modal.C0
    # With g(x_f) = C2 = C3 = 0 exactly, A_φ = 0; here only the ~1e-7 residuals remain,
    # so A_φ is at least 1e5 times smaller than for the force at the end.
    assert at_node.response.A_phi <= 1e-5 * at_end.response.A_phi


# --- resonance and damping -----------------------------------------------------------

DOMINANT = {"bounce": "A_y", "pitch": "A_alpha", "bending": "A_phi"}


@pytest.mark.parametrize("mode", [0, 1, 2])
def test_damping_keeps_resonance_finite(mode):
    modes = dgvib.analyse(uniform_machine()).modes
    f = modes[mode].frequency_hz
    key = DOMINANT[modes[mode].name]

    def amplitude_per_force(speed):
        r = dgvib.analyse(uniform_machine(loss_factor=0.1, speed=speed))
        return getattr(r.response, key) / r.response.force

    at = amplitude_per_force(60 * f)
    assert np.isfinite(at) and at > 0
    # Off resonance (±25 % in speed) the receptance of the resonant coordinate is smaller:
    # with η = 0.1 the peak is ~1/η = 10 times the static level (and a mode 25 % away
    # responds at ~1/|1 − 1.56| ≈ 2).
    assert at > 2 * amplitude_per_force(0.8 * 60 * f)
    assert at > 2 * amplitude_per_force(1.25 * 60 * f)


@pytest.mark.parametrize("mode", [0, 1, 2])
def test_undamped_resonance_is_a_model_error(mode):
    f = dgvib.analyse(uniform_machine()).frequencies.coupled[mode]
    with pytest.raises(ModelError):
        dgvib.analyse(uniform_machine(loss_factor=0.0, speed=60 * f))


def test_bounce_resonance_amplitude_closed_form():
    # Stiff frame, symmetric mounts: at the bounce resonance ω² = C0/m the bounce row of
    # eq. 26 is iη·C0·A_y = F0 = U·ω², so |A_y| = U/(η·m), up to the coupling to bending
    # (C2²/(C0·C) ~ 1e-6 with EJ = 5e11).
    base = uniform_machine(bending_stiffness=5e11)
    f = dgvib.analyse(base).modes[0].frequency_hz
    r = dgvib.analyse(uniform_machine(bending_stiffness=5e11, loss_factor=0.1, speed=60 * f))
    assert_allclose(r.response.A_y, 0.2 / (0.1 * 5000 * L), rtol=1e-4)


# --- unbalance from the balance grade ------------------------------------------------


@pytest.mark.parametrize("grade, e_um, f0", [(6.3, 83.6, 475.0), (2.5, 33.2, 188.0)])
def test_unbalance_from_balance_grade(grade, e_um, f0):
    r = dgvib.analyse(uniform_machine(unbalance=None, rotor_mass=1000.0, balance_grade=grade))
    omega = TWO_PI * 720 / 60
    e = r.response.force / (1000.0 * omega**2)  # e = U/m_r, F0 = U·ω²
    # docs/standards.md §2.2 gives e and F0 per tonne at 720 rpm to 3 significant figures:
    # half a unit in the last digit is 0.05 µm and 0.5 N.
    assert_allclose(e * 1e6, e_um, atol=0.05)
    assert_allclose(r.response.force, f0, atol=0.5)
    # Practical form U [g·mm] = 9549·G·m/n (9549 ≈ 60000/2π, 4 digits: rtol 1e-4).
    u = float(iso21940.permissible_unbalance(1000.0, grade * 1e-3, omega))
    assert_allclose(u * 1e6, 9549 * grade * 1000.0 / 720, rtol=1e-4)
