"""The paper's modal constants and frequencies (physics/modal.py, via analyse).

References: docs/model.md §2–§3, §7 (eq. 18, 20, 22, 24–25).
"""

from __future__ import annotations

import decimal

import numpy as np
import pytest
import scipy.linalg
from numpy.testing import assert_allclose

import dgvib
from conftest import lumped, make_machine, mount, uniform_machine, uniform_mode, with_modes
from dgvib.physics import modal

TWO_PI = 2 * np.pi
L, MU = 10.0, 5000.0


def test_symmetric_mounts_closed_form_rigid_frequencies():
    r = dgvib.analyse(uniform_machine())  # 2 × 2 × 2.5e6 N/m at ±4 m, L = 10 m, 5000 kg/m
    c0, k = 4 * 2.5e6, 4 * 2.5e6 * 4.0**2
    m_total, j = MU * L, MU * L**3 / 12
    # Symmetric mounts: Cx = ΣC_i x_i = 0 up to round-off of x_c (~1e-15 L).
    assert abs(r.modal.Cx) <= 1e-12 * c0 * L
    # Uncoupled bounce and pitch, closed forms (docs/model.md §7); rigid-body algebra only,
    # so round-off: 1e-12.
    assert_allclose(r.frequencies.rigid, [np.sqrt(c0 / m_total) / TWO_PI, np.sqrt(k / j) / TWO_PI], rtol=1e-12)
    # g is symmetric, so C3 = ΣC_i g_i x_i = 0 and pitch stays uncoupled in the 3-DOF model
    # too: the coupled pitch frequency is the partial one (round-off against C3 ~ 1e-9·C0·L).
    assert abs(r.modal.C3) <= 1e-9 * c0 * L
    assert_allclose(r.frequencies.coupled[1], r.frequencies.rigid[1], rtol=1e-12)
    # C2 = C0·g(x_i): closed-form mode, FE error ~1e-7 (h⁴).
    assert_allclose(r.modal.C2, c0 * uniform_mode(0.1) / 2, rtol=1e-6)
    # Mounted bending, eq. 20: p² = p_c² + C0·g(x_i)²/M.
    p_c = TWO_PI * r.frequencies.free_bending
    p = np.sqrt(p_c**2 + c0 * (uniform_mode(0.1) / 2) ** 2 / (MU * L / 4))
    assert_allclose(TWO_PI * r.frequencies.mounted_bending, p, rtol=1e-6)


def symmetric_nonuniform(offset: float = 3.2):
    """A frame symmetric about x = 4 m: sections, lumped masses with inertia and mounts mirrored."""
    return make_machine(
        [0.0, 1.0, 3.0, 5.0, 7.0, 8.0],
        [3000.0, 6000.0, 7000.0, 6000.0, 3000.0],
        [3e9, 8e9, 1e10, 8e9, 3e9],
        [mount(4.0 - offset, 2e6, 2), mount(4.0 - 1.0, 1e6, 2), mount(4.0 + 1.0, 1e6, 2), mount(4.0 + offset, 2e6, 2)],
        masses=[lumped(0.5, 2000.0, 400.0), lumped(4.0, 6000.0, 3000.0), lumped(7.5, 2000.0, 400.0)],
        rotor_x=6.5,
    )


def test_symmetric_nonuniform_rigid_frequencies():
    r = dgvib.analyse(symmetric_nonuniform())
    lengths = np.diff([0.0, 1.0, 3.0, 5.0, 7.0, 8.0])
    mus = np.array([3000.0, 6000.0, 7000.0, 6000.0, 3000.0])
    mids = np.array([0.5, 2.0, 4.0, 6.0, 7.5]) - 4.0
    m_total = float(np.sum(mus * lengths) + 10000.0)
    # J = Σ m_s (l_s³/12 + l_s·x_s²) + Σ m_k x_k² + Σ I_k about the centre (x = 4 m).
    j = float(np.sum(mus * (lengths**3 / 12 + lengths * mids**2)) + 2 * 2000.0 * 3.5**2 + 400.0 * 2 + 3000.0)
    c0 = 2 * (4e6 + 2e6)
    k = 2 * (4e6 * 3.2**2 + 2e6 * 1.0**2)
    assert_allclose(r.centre_of_mass, 4.0, rtol=1e-13)
    # Integrals of the consistent mass matrix are exact for piecewise-constant m(x):
    # round-off only.
    assert_allclose([r.modal.m, r.modal.J], [m_total, j], rtol=1e-12)
    assert abs(r.modal.Cx) <= 1e-12 * c0 * 8.0
    assert_allclose(r.frequencies.rigid, np.sqrt([c0 / m_total, k / j]) / TWO_PI, rtol=1e-12)
    assert abs(r.modal.C3) <= 1e-9 * c0 * 8.0
    assert_allclose(
        r.frequencies.coupled[np.argmin(np.abs(np.array(r.frequencies.coupled) - r.frequencies.rigid[1]))],
        r.frequencies.rigid[1],
        rtol=1e-12,
    )


def test_biquadratic_roots_match_2x2_eigenproblem():
    # Asymmetric mounts: eq. 22 is det([[C0, Cx], [Cx, K]] − p²·diag(m, J)) = 0.
    m_total, j = 7.8e4, 6.1e5
    c0, cx, k = 5.2e7, -3.3e7, 1.9e9
    d = np.diag(1 / np.sqrt([m_total, j]))
    ref = np.sqrt(np.linalg.eigvalsh(d @ np.array([[c0, cx], [cx, k]]) @ d))
    got = modal.rigid_body_frequencies(m_total, j, c0, cx, k)
    # Two independent formulations of the same 2×2 problem: round-off, 1e-12.
    assert_allclose(got, ref, rtol=1e-12)


def test_biquadratic_nearly_singular_small_root():
    # C0·K − Cx² ≈ 1e-14·C0·K with inputs chosen so that it is formed exactly in floating
    # point (C0·K = 2²²·1e8 + 4, Cx² = (2.048e7)² = 2²²·1e8): p_T1²/p_T2² ~ 2e-15, where
    # the textbook root (b − √(b² − 4ac))/2a cancels to 2e-3 relative error; eq. 22 via
    # Vieta's product must not.
    # Reference: the same inputs in 50-digit decimal arithmetic.
    m_total, j, c0, k, cx = 3.0e4, 5.0e5, 2.0**22, 1.0e8 + 2.0**-20, 2.048e7
    D = decimal.Decimal
    with decimal.localcontext() as ctx:
        ctx.prec = 50
        a, b, c = D(m_total) * D(j), D(m_total) * D(k) + D(j) * D(c0), D(c0) * D(k) - D(cx) ** 2
        disc = (b * b - 4 * a * c).sqrt()
        ref = [float(((b - disc) / (2 * a)).sqrt()), float(((b + disc) / (2 * a)).sqrt())]
    got = modal.rigid_body_frequencies(m_total, j, c0, cx, k)
    # Every input and C0·K − Cx² are exact, so only a few roundings remain: 1e-12.
    assert_allclose(got, ref, rtol=1e-12)


# --- mode naming by kinetic energy -----------------------------------------------------


@pytest.mark.parametrize("machine", ["uniform", "stiff", "genset"])
def test_energy_shares_sum_to_one(machine, genset):
    m = {
        "uniform": uniform_machine,
        "stiff": lambda: uniform_machine(bending_stiffness=5e11),
        "genset": lambda: genset,
    }[machine]()
    r = dgvib.analyse(m)
    for mode in r.modes:
        shares = np.array(list(mode.shares.values()))
        assert np.all(shares >= 0)
        # Shares are energy/total: round-off only.
        assert_allclose(shares.sum(), 1.0, rtol=1e-13)
        assert mode.name == max(mode.shares, key=mode.shares.get)
    assert_allclose([m.frequency_hz for m in r.modes], r.frequencies.coupled, rtol=0)


@pytest.mark.parametrize("machine", ["uniform", "genset"])
def test_coupled_modes_and_shares_from_modal_constants(machine, genset):
    # The paper's 3-DOF model (eq. 24): one bending mode.
    r = dgvib.analyse(uniform_machine() if machine == "uniform" else with_modes(genset, 1))
    md = r.modal
    kr = np.array([[md.C1, md.C2, md.C3], [md.C2, md.C0, md.Cx], [md.C3, md.Cx, md.K]])
    mr = np.diag([md.M, md.m, md.J])
    lam, vec = scipy.linalg.eigh(kr, mr)
    # Eq. 24 solved independently (LAPACK generalised solver): round-off, 1e-12.
    assert_allclose(r.frequencies.coupled, np.sqrt(lam) / TWO_PI, rtol=1e-12)
    # Kinetic-energy share of coordinate i in mode j: M_ii·a_ij² / Σ_i M_ii·a_ij².
    energy = np.diag(mr)[:, None] * vec**2
    shares = energy / energy.sum(axis=0)
    for j, mode in enumerate(r.modes):
        got = [mode.shares[k] for k in ("bending", "bounce", "pitch")]
        # Eigenvectors of well-separated eigenvalues: round-off ~1e-12 absolute on the
        # shares (the pitch and bounce of the genset are 1.3 % apart: still 1e-10).
        assert_allclose(got, shares[:, j], atol=1e-10)


def test_mode_names_stiff_frame_bounce_below_pitch():
    # Mounts at ±4 m > L/√12 = 2.89 m from the centre: K/J > C0/m, bounce below pitch.
    r = dgvib.analyse(uniform_machine(bending_stiffness=5e11))
    assert r.frequencies.rigid[0] < r.frequencies.rigid[1]
    assert [m.name for m in r.modes] == ["bounce", "pitch", "bending"]
    # A stiff frame couples weakly (C2²/(C0·C) ~ 3e-5): each mode is almost pure.
    assert r.modes[0].shares["bounce"] > 0.999
    assert r.modes[1].shares["pitch"] > 0.999
    assert r.modes[2].shares["bending"] > 0.999


def test_mode_names_stiff_frame_pitch_below_bounce():
    # Mounts at ±2 m < L/√12: pitch is the lower rigid-body mode.
    r = dgvib.analyse(uniform_machine(bending_stiffness=5e11, mount_offset=2.0, rotor_x=9.0))
    assert [m.name for m in r.modes] == ["pitch", "bounce", "bending"]
    assert_allclose(r.frequencies.coupled[0], np.sqrt(4 * 2.5e6 * 4.0 / (MU * L**3 / 12)) / TWO_PI, rtol=1e-12)
