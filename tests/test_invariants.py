"""Invariants of the model on random frames (hypothesis): scaling laws, mirror symmetry,
orthogonality, Ritz and Rayleigh bounds (docs/model.md §2, §3.5–§3.6, §6, §7).

Random machines: 1–4 sections with random m(x) and EJ(x), 0–3 lumped masses with pitch
inertia, 2–5 mount stations, on a grid of L/40 (tests/test_redescription.py adds
stations anywhere).
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

import dgvib
from conftest import BETA1, SIGMA1, all_frequencies, load_dict, lumped, machine_dict, mirrored, mount, scaled
from dgvib.physics import frame

SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
GRID = 40


@st.composite
def machines(draw: Any) -> dict[str, Any]:
    """A random machine description as a dict (see :func:`conftest.machine_dict`)."""
    length = draw(st.floats(2.0, 15.0))
    cuts = sorted(draw(st.sets(st.integers(1, GRID - 1), max_size=3)))
    stations = [0.0, *(length * c / GRID for c in cuts), length]
    n = len(stations) - 1
    mu = draw(st.lists(st.floats(1000.0, 8000.0), min_size=n, max_size=n))
    ej = draw(st.lists(st.floats(1e9, 2e10), min_size=n, max_size=n))
    masses = [
        lumped(length * k / GRID, draw(st.floats(100.0, 1e4)), draw(st.floats(0.0, 3000.0)))
        for k in draw(st.lists(st.integers(0, GRID), max_size=3, unique=True))
    ]
    mounts = [
        mount(length * k / GRID, draw(st.floats(1e5, 1e7)), draw(st.integers(1, 3)), 0.1)
        for k in sorted(draw(st.sets(st.integers(0, GRID), min_size=2, max_size=5)))
    ]
    rotor_x = length * draw(st.integers(0, GRID)) / GRID
    return machine_dict(stations, mu, ej, mounts, masses=masses, rotor_x=rotor_x, unbalance=draw(st.floats(0.05, 1.0)))


def analyse(doc: dict[str, Any]) -> dgvib.Result:
    return dgvib.analyse(load_dict(doc))


# Scaling K -> s·K or M -> s·M is exact in exact arithmetic; in floating point every
# matrix entry is rounded once (eps ~ 1e-16) and the deflated inverse eigen-solve
# amplifies that by its conditioning (~1e-8 at worst, docs/model.md §6.2). 1e-8 covers it.
SCALE_RTOL = 1e-8


@SETTINGS
@given(doc=machines(), s=st.floats(0.1, 10.0))
def test_mount_stiffness_scaling(doc, s):
    a, b = analyse(doc), analyse(scaled(doc, mounts=s))
    assert_allclose(b.frequencies.rigid, np.sqrt(s) * np.array(a.frequencies.rigid), rtol=SCALE_RTOL)
    # p_c does not see the mounts at all (the same FE problem).
    assert_allclose(b.frequencies.free_bending, a.frequencies.free_bending, rtol=SCALE_RTOL)


@SETTINGS
@given(doc=machines(), s=st.floats(0.1, 10.0))
def test_mass_scaling(doc, s):
    a, b = analyse(doc), analyse(scaled(doc, mass=s))
    assert_allclose(all_frequencies(b), all_frequencies(a) / np.sqrt(s), rtol=SCALE_RTOL)


@SETTINGS
@given(doc=machines(), s=st.floats(0.1, 10.0))
def test_bending_stiffness_scaling(doc, s):
    a, b = analyse(doc), analyse(scaled(doc, ej=s))
    assert_allclose(b.frequencies.free_bending, np.sqrt(s) * a.frequencies.free_bending, rtol=SCALE_RTOL)
    # The rigid-body partial system has nothing to do with EJ.
    assert_allclose(b.frequencies.rigid, a.frequencies.rigid, rtol=SCALE_RTOL)
    # EJ and mounts × s together: every frequency × √s.
    c = analyse(scaled(doc, ej=s, mounts=s))
    assert_allclose(all_frequencies(c), np.sqrt(s) * all_frequencies(a), rtol=SCALE_RTOL)


@SETTINGS
@given(doc=machines())
def test_mirror_symmetry(doc):
    a, b = analyse(doc), analyse(mirrored(doc))
    # The mirrored mesh is the same mesh up to the round-off of L − x, so only
    # round-off differs (see SCALE_RTOL).
    assert_allclose(all_frequencies(b), all_frequencies(a), rtol=SCALE_RTOL)
    # The frame's own quantities mirror too.
    assert_allclose(b.centre_of_mass, doc["frame"]["stations"][-1] - a.centre_of_mass, rtol=1e-12, atol=1e-12)
    assert_allclose([b.modal.m, b.modal.J, b.modal.M], [a.modal.m, a.modal.J, a.modal.M], rtol=SCALE_RTOL)
    # The forced response mirrors: |A_φ| (g may flip sign), |A_y|, |A_α| (pitch flips),
    # and the mount forces in reverse order. With η = 0.1 the dynamic stiffness has a
    # condition below ~1e3, so round-off grows to ~1e-10 at most; 1e-7.
    ra, rb = a.response, b.response
    assert_allclose(
        [rb.A_phi, rb.A_y, rb.A_alpha, rb.max_deflection], [ra.A_phi, ra.A_y, ra.A_alpha, ra.max_deflection], rtol=1e-7
    )
    # A mount near a node of the deflection carries a force that is a small difference of
    # large terms: compare it on the scale of the largest mount force.
    assert_allclose(rb.mount_forces, ra.mount_forces[::-1], rtol=1e-7, atol=1e-7 * max(ra.mount_forces))


@SETTINGS
@given(doc=machines(), shift=st.floats(-50.0, 50.0))
def test_translation_invariance(doc, shift):
    # Moving the file's origin (x -> x + d everywhere) is a change of coordinates only.
    moved = copy.deepcopy(doc)
    fr = moved["frame"]
    fr["stations"] = [x + shift for x in fr["stations"]]
    for item in (*fr["masses"], *moved["mounts"], moved["rotor"]):
        item["x"] += shift
    a, b = analyse(doc), analyse(moved)
    # Round-off of x + d (|d| <= 50 m against L >= 2 m: ~25·eps relative), as SCALE_RTOL.
    assert_allclose(all_frequencies(b), all_frequencies(a), rtol=SCALE_RTOL)
    assert_allclose(b.centre_of_mass - shift, a.centre_of_mass, rtol=1e-9, atol=1e-9)


@SETTINGS
@given(doc=machines())
def test_orthogonality_and_bounds(doc):
    r = analyse(doc)
    md, f = r.modal, r.frequencies
    length = doc["frame"]["stations"][-1]
    # m1 [kg], m2 [kg·m] vanish for the exact FE mode: round-off against m and J/L
    # (sums of terms that size with |g| <= 1); the deflated basis keeps them ~1e-15.
    assert abs(md.m1) <= 1e-11 * md.m
    assert abs(md.m2) <= 1e-11 * md.J / length
    # Ritz: the 3-DOF model is the projection of the full FE beam on springs onto
    # (g, 1, x), so each coupled frequency bounds the full one of the same rank from
    # above. Allow round-off of the two eigen-solves (1e-9).
    assert np.all(np.array(f.coupled) >= np.array(f.full_fe) * (1 - 1e-9))
    assert np.all(np.array(r.reduction_error) >= -1e-9)
    # Mounts only add stiffness: p >= p_c (eq. 20).
    assert f.mounted_bending >= f.free_bending * (1 - 1e-12)
    # Cauchy interlacing for the 3×3 problem against its rigid 2×2 block (eq. 22):
    # coupled_1 <= p_T1 <= coupled_2 <= p_T2 <= coupled_3, and coupled_3 >= p.
    c1, c2, c3 = f.coupled
    t1, t2 = f.rigid
    tol = 1 + 1e-9
    assert c1 <= t1 * tol and t1 <= c2 * tol and c2 <= t2 * tol and t2 <= c3 * tol
    assert c3 * tol >= f.mounted_bending
    # Energy shares of each coupled mode sum to 1.
    for mode in r.modes:
        assert_allclose(sum(mode.shares.values()), 1.0, rtol=1e-12)


def assumed_mode(nodes: np.ndarray, x0: float, length: float) -> np.ndarray:
    """Uniform-beam mode g(ξ), ξ = (x − x0)/L, as a DOF vector w = g, θ = dg/dx."""
    b, s = BETA1, SIGMA1
    xi = (nodes - x0) / length
    v = np.empty(2 * nodes.size)
    v[0::2] = np.cosh(b * xi) + np.cos(b * xi) - s * (np.sinh(b * xi) + np.sin(b * xi))
    v[1::2] = b / length * (np.sinh(b * xi) - np.sin(b * xi) - s * (np.cosh(b * xi) + np.cos(b * xi)))
    return v


def rayleigh_quotient(fm: frame.FrameModel, x0: float, length: float) -> float:
    """Rayleigh quotient gᵀKg/gᵀMg of the assumed uniform mode, rigid motion projected out."""
    g = assumed_mode(fm.nodes, x0, length)
    # Project out rigid motion for the real m(x) (docs/model.md §2): R about the centre of
    # mass is M-orthogonal (m3 = 0), so g <- g − Σ r (rᵀMg)/(rᵀMr) gives m1 = m2 = 0.
    r = fm.rigid
    k, m = fm.dense()
    g = g - r @ ((r.T @ m @ g) / np.einsum("ij,ik,kj->j", r, m, r))
    assert np.all(np.abs(r.T @ m @ g) <= 1e-10 * np.sqrt(np.diag(r.T @ m @ r) * (g @ m @ g)))
    return float((g @ k @ g) / (g @ m @ g))


def test_rayleigh_quotient_uniform_beam_is_the_closed_form():
    fm = frame.frame_model([0.0, 10.0], [5000.0], [5e9])
    p_c = BETA1**2 * np.sqrt(5e9 / (5000.0 * 10.0**4))
    # The assumed mode is the exact mode here: its quotient is p_c² up to the Hermite
    # interpolation error (h⁴, ~1e-7) and the round-off of gᵀKg (~1e-9).
    assert_allclose(rayleigh_quotient(fm, 0.0, 10.0), p_c**2, rtol=1e-6)


@SETTINGS
@given(doc=machines())
def test_rayleigh_bound_of_assumed_uniform_mode(doc):
    fr = doc["frame"]
    x_mounts = [m["x"] for m in doc["mounts"]]
    fm = frame.frame_model(
        fr["stations"],
        fr["mass_per_length"],
        fr["bending_stiffness"],
        mass_x=[m["x"] for m in fr["masses"]],
        mass=[m["mass"] for m in fr["masses"]],
        inertia=[m["inertia"] for m in fr["masses"]],
        points=[*x_mounts, doc["rotor"]["x"]],
    )
    quotient = rayleigh_quotient(fm, fr["stations"][0], fr["stations"][-1] - fr["stations"][0])
    lam, _ = frame.free_modes(fm, 1)
    p_c = 2 * np.pi * analyse(doc).frequencies.free_bending
    assert_allclose(p_c**2, lam[0], rtol=1e-12)
    # Rayleigh: any shape free of rigid motion has quotient >= the lowest elastic
    # eigenvalue. gᵀKg is formed from ~EJ/h³ entries with cancellation (~1e-9 relative),
    # hence the allowance; for a uniform frame without lumped masses the two are equal.
    assert quotient >= lam[0] * (1 - 1e-8)
