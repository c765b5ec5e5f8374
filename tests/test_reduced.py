"""The reduced model with N bending modes, ``[model] bending_modes = N`` (physics/reduced.py, mounted.py).

References, none of them the code under test: the paper's 3-DOF matrices (eq. 24–25,
physics/modal.py) for N = 1; the Ritz bounds of the full FE beam on springs; closed-form
free–free frequencies and shapes of the uniform beam (roots of cosh βL·cos βL = 1);
and the full FE forced response solved here directly from the FE matrices on a finer mesh.
"""

from __future__ import annotations

import datetime as dt
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from scipy.optimize import brentq
from typer.testing import CliRunner

import dgvib
from conftest import BETA2, CONFIGS, full_fe_harmonic, load_dict, uniform_mode, uniform_mode_slope, with_modes
from dgvib.cli import app
from dgvib.model import mounted
from dgvib.physics import modal, reduced

TWO_PI = 2 * np.pi
SETTINGS = settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow])
#: Uniform beam of configs/uniform-beam.toml: L [m], m [kg/m], EJ [N·m²].
L, MU, EJ = 10.0, 5000.0, 5e9


def config(name: str) -> dict[str, Any]:
    """An example machine file as a plain dict."""
    return tomllib.loads((CONFIGS / name).read_text(encoding="utf-8"))


def free_free_roots(count: int) -> np.ndarray:
    """First ``count`` roots βL of cosh βL·cos βL = 1 (free–free beam), by root finding."""
    f = lambda b: np.cosh(b) * np.cos(b) - 1.0  # noqa: E731
    # Root k lies within 0.02 of its asymptote (k + 1/2)π (4.730 against 4.712 for k = 1).
    return np.array(
        [brentq(f, (k + 0.5) * np.pi - 0.3, (k + 0.5) * np.pi + 0.3, xtol=1e-14) for k in range(1, count + 1)]
    )


def free_free_shape(beta: float, xi: np.ndarray) -> np.ndarray:
    """Closed-form free–free mode for root β, scaled so that g(0) = 1 = max|g|."""
    sigma = (np.cosh(beta) - np.cos(beta)) / (np.sinh(beta) - np.sin(beta))
    return 0.5 * (np.cosh(beta * xi) + np.cos(beta * xi) - sigma * (np.sinh(beta * xi) + np.sin(beta * xi)))


# --- N = 1 is the paper's 3-DOF model ----------------------------------------------------


@st.composite
def mount_sets(draw: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Random mounts: complex stiffness C(1 + iη) [N/m], x from the centre [m], g at the mounts [-]."""
    n = draw(st.integers(2, 6))
    # Distinct positions on a 5 cm grid (two positions restrain pitch); g nonzero values
    # of engineering size (|g| < 1e-154 would underflow in the squares).
    x = 0.05 * np.array(draw(st.lists(st.integers(-160, 160), min_size=n, max_size=n, unique=True)))
    c = np.array(draw(st.lists(st.floats(1e5, 5e7), min_size=n, max_size=n)))
    eta = np.array(draw(st.lists(st.floats(0.0, 0.5), min_size=n, max_size=n)))
    shape = st.just(0.0) | st.floats(-1.0, -1e-6) | st.floats(1e-6, 1.0)
    g = np.array(draw(st.lists(shape, min_size=n, max_size=n)))
    return c * (1 + 1j * eta), x, g


@SETTINGS
@given(
    mounts=mount_sets(),
    big_c=st.floats(1e7, 1e10),
    big_m=st.floats(1e3, 5e4),
    m=st.floats(1e4, 2e5),
    j=st.floats(1e4, 2e6),
)
def test_one_mode_is_the_papers_three_dof_model(mounts, big_c, big_m, m, j):
    c, x, g = mounts
    psi = reduced.coordinates(g[:, None], x)
    kr = reduced.reduced_stiffness([big_c], psi, c)
    mr = reduced.reduced_mass([big_m], m, j)
    c0, cx, k, cg2, c2, c3 = modal.mount_sums(c, x, g)
    # The paper's eq. (24), written out here as an independent reference.
    kr3 = np.array([[big_c + cg2, c2, c3], [c2, c0, cx], [c3, cx, k]])
    mr3 = np.diag([big_m, m, j])
    # Sums Σ c_i a_i b_i in a different order: round-off ~n·eps of Σ|c_i||a_i||b_i|, which
    # Cauchy–Schwarz bounds by sqrt(D_a·D_b), D = Σ|c|a² (+ C on the bending diagonal).
    d = np.abs(c) @ (psi * psi)
    d[0] += big_c
    assert np.all(np.abs(kr - kr3) <= 1e-12 * np.sqrt(np.outer(d, d))), (kr, kr3)
    assert_allclose(mr, mr3, rtol=1e-15)
    # Frequencies of the real part by two different solvers (eigh vs cyclic Jacobi).
    p, modes = reduced.natural_frequencies(kr.real, mr)
    kre = kr3.real
    pj = modal.coupled_frequencies((kre[0, 0], kre[0, 1], kre[0, 2], kre[1, 1], kre[1, 2], kre[2, 2]), (big_m, m, j))
    # Two solvers, two round-offs: on hypothesis's most ill-conditioned draws (soft mounts far
    # from the centre) they differ by up to ~1.2e-10 relative.
    assert_allclose(p, pj, rtol=1e-9)
    # Mass-normalised modes: Φᵀ M_r Φ = I, Φᵀ K_r Φ = diag(p²).
    assert_allclose(modes.T @ mr @ modes, np.eye(3), atol=1e-10)
    assert_allclose(modes.T @ kr.real @ modes, np.diag(p**2), rtol=1e-9, atol=1e-9 * p[-1] ** 2)


# --- convergence and Ritz bounds ---------------------------------------------------------

COUNTS = (1, 2, 3, 4)


@pytest.fixture(scope="module", params=["genset-9l-720.toml", "uniform-beam.toml"])
def ladder(request: pytest.FixtureRequest) -> dict[int, dgvib.Result]:
    """One example analysed with bending_modes = 1 … 4."""
    machine = dgvib.load(CONFIGS / request.param)
    return {n: dgvib.analyse(with_modes(machine, n)) for n in COUNTS}


def test_reduced_frequencies_bound_full_fe_and_converge(ladder):
    # Round-off of the two eigen-solves on relative frequencies (tests/test_invariants.py).
    tol = 1e-9
    for n, r in ladder.items():
        f = r.frequencies
        assert r.bending_modes == n
        assert len(f.coupled) == len(f.full_fe) == len(r.modes) == len(r.reduction_error) == n + 2
        # Ritz: the reduced model is the projection of the full FE beam on springs onto
        # (g_1 … g_N, 1, x), so every coupled frequency bounds the full one of its rank.
        assert np.all(np.array(f.coupled) >= np.array(f.full_fe) * (1 - tol))
        assert_allclose(r.reduction_error, np.array(f.coupled) / np.array(f.full_fe) - 1, rtol=1e-9, atol=1e-13)
        # The full FE reference does not depend on N: only more of it (the mesh gets more
        # elements for more modes; both converged: 3e-8 for bending 2 at 120 elements).
        assert_allclose(f.full_fe, ladder[4].frequencies.full_fe[: n + 2], rtol=1e-7)
        assert f.next_full_fe > f.full_fe[-1]
    for n in COUNTS[:-1]:
        # Nested Ritz spaces: each error can only fall as modes are added, so the largest does too.
        lo, hi = np.array(ladder[n].reduction_error), np.array(ladder[n + 1].reduction_error)
        assert np.all(hi[: n + 2] <= lo + tol)
        assert np.max(np.abs(hi)) <= np.max(np.abs(lo)) + tol
    # The paper's 3-DOF errors are reported unchanged whatever N (the same first mode; the
    # mesh has more elements for more modes, which moves these ~1e-5 errors by ~2e-11).
    for r in ladder.values():
        assert_allclose(r.paper_reduction_error, ladder[1].reduction_error, rtol=0, atol=1e-10)


def test_modes_are_named_bending_k(ladder):
    for n, r in ladder.items():
        names = ("bending", *(f"bending {k}" for k in range(2, n + 1)), "bounce", "pitch")
        for mode in r.modes:
            assert set(mode.shares) == set(names)
            assert_allclose(sum(mode.shares.values()), 1.0, rtol=1e-12)
        # Bending, bounce and pitch are weakly coupled in these examples: every coordinate
        # dominates exactly one mode, and the bending modes come in order of k.
        got = [m.name for m in r.modes]
        assert sorted(got) == sorted(names)
        bending = [got.index(name) for name in names[:n]]
        assert bending == sorted(bending)


def test_second_free_free_mode_on_soft_mounts():
    doc = config("uniform-beam.toml")
    doc["model"] = {"bending_modes": 2}
    p2 = BETA2**2 * np.sqrt(EJ / (MU * L**4))
    # Closed-form lift of p2² by the springs to first order: Σ C_i g2(x_i)² / M2, with
    # M2 = m·L/4 (∫g² = L/4 for g(0) = 1) and C_i the total stiffness at each station.
    g2 = free_free_shape(BETA2, np.array([m["x"] / L for m in doc["mounts"]]))
    c = np.array([m["stiffness"] * m["count"] for m in doc["mounts"]])
    lift = float(c @ g2**2) / (MU * L / 4) / p2**2 / 2  # relative frequency lift, ~5.5e-5
    r = dgvib.analyse(load_dict(doc))
    p4 = TWO_PI * r.frequencies.coupled[3]
    assert r.modes[3].name == "bending 2"
    # The second-order coupling to pitch and the FE error (5e-7 at 48 elements) are ~1e-2 of the lift.
    assert_allclose(p4 / p2 - 1, lift, rtol=2e-2)
    # 100 times softer mounts: the 4th coupled frequency is the free–free one. FE (upper
    # bound, ~5e-7) plus the lift (~6e-7) leave it within 2e-6, and never below.
    for m in doc["mounts"]:
        m["stiffness"] *= 1e-2
    p4 = TWO_PI * dgvib.analyse(load_dict(doc)).frequencies.coupled[3]
    assert p4 >= p2 * (1 - 1e-12)
    assert_allclose(p4, p2, rtol=2e-6)


# --- S204: coupled modes 4 and above -------------------------------------------------------

PROBE = "98 Hz probe"  # close to the uniform beam's second bending mode, 98.16 Hz


def probed(n: int, waivers: tuple[dict[str, Any], ...] = ()) -> dgvib.Machine:
    doc = config("uniform-beam.toml")
    doc["model"] = {"bending_modes": n}
    doc["excitations"] = [{"name": PROBE, "frequency": 98.0}, {"name": "order 2", "order": 2.0}]
    doc["waivers"] = list(waivers)
    return load_dict(doc)


def waiver(expires: dt.date, excitation: str | None = None) -> dict[str, Any]:
    w = {
        "code": "S204",
        "reason": "second bending mode measured on the sister set",
        "approved_by": "A. Engineer",
        "expires": expires,
    }
    return {**w, "excitation": excitation} if excitation else w


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_s204_once_per_higher_mode_and_excitation(n):
    r = dgvib.analyse(probed(n))
    s204 = [c for c in r.checks if c.code == "S204"]
    excitations = ["rotor 1×", PROBE, "order 2"]
    assert len(s204) == (n - 1) * len(excitations)
    # One check per coupled mode 4 … N + 2 against every excitation, on that mode's frequency.
    pairs = sorted((c.frequency_hz, c.excitation) for c in s204)
    assert pairs == sorted((f, e) for f in r.frequencies.coupled[3:] for e in excitations)
    for c in s204:
        assert_allclose(c.margin, (c.frequency_hz - c.excitation_hz) / c.excitation_hz, rtol=1e-14)
        assert c.status == ("pass" if abs(c.margin) >= 0.2 else "fail")
    # The probe sits 0.2 % below bending 2: S204 against it fails when N > 1, and with
    # N = 1 it is the first full-FE mode left out, which S205 holds clear.
    failing = {(c.code, c.excitation) for c in r.failed}
    assert failing == ({("S205", PROBE)} if n == 1 else {("S204", PROBE)})
    assert r.status == "fail"


def test_s204_can_be_waived():
    today = dt.date(2030, 1, 1)
    held = dgvib.analyse(probed(2, (waiver(dt.date(2031, 1, 1)),)), today=today)
    (c,) = [c for c in held.checks if c.code == "S204" and c.excitation == PROBE]
    assert c.status == "waived" and c.waiver is not None and c.waiver["approved_by"] == "A. Engineer"
    assert held.status == "pass"
    # An expired waiver keeps the failure and says so.
    expired = dgvib.analyse(probed(2, (waiver(dt.date(2029, 12, 31)),)), today=today)
    (c,) = [c for c in expired.checks if c.code == "S204" and c.excitation == PROBE]
    assert c.status == "fail" and c.waiver is not None and c.waiver["expired"] == "true"
    assert expired.status == "fail"
    # A waiver for another excitation does not cover it.
    other = dgvib.analyse(probed(2, (waiver(dt.date(2031, 1, 1), "order 2"),)), today=today)
    (c,) = [c for c in other.checks if c.code == "S204" and c.excitation == PROBE]
    assert c.status == "fail" and c.waiver is None


# --- the free–free modes ---------------------------------------------------------------------


def test_bending_modes_are_mass_orthogonal(genset):
    points = [m.x for m in genset.mounts] + [genset.rotor.x]
    bm = mounted.bending_modes(genset, points, 4)
    fm = bm.model
    length = genset.frame.length
    assert bm.count == 4
    gram = bm.g.T @ fm.dense()[1] @ bm.g
    assert_allclose(np.diag(gram), bm.M, rtol=1e-14)
    # Mass orthogonality to each other and to bounce and pitch (eq. 12) to round-off, on
    # the scales sqrt(M_j M_k), sqrt(m M_k) and sqrt(J M_k) of the products.
    off = gram / np.sqrt(np.outer(bm.M, bm.M)) - np.eye(4)
    assert np.max(np.abs(off)) <= 1e-10
    assert np.all(np.abs(bm.m1) <= 1e-11 * np.sqrt(bm.m * bm.M))
    assert np.all(np.abs(bm.m2) <= 1e-11 * np.sqrt(bm.J * bm.M))
    assert np.all(np.abs(bm.m1) <= 1e-11 * bm.m) and np.all(np.abs(bm.m2) <= 1e-11 * bm.J / length)
    # Stiffness orthogonality, from the FE stiffness (its ~EJ/h³ entries cancel: 1e-8).
    kg = bm.g.T @ fm.dense()[0] @ bm.g
    assert_allclose(kg, np.diag(bm.C), rtol=0, atol=1e-8 * np.max(bm.C))
    # Normalised to max|g| = 1 over the nodes, positive at the first station, ascending.
    w = bm.g[0::2]
    assert_allclose(np.max(np.abs(w), axis=0), 1.0, rtol=1e-15)
    assert np.all(w[0] > 0)
    assert np.all(np.diff(bm.C / bm.M) > 0)
    # The first mode does not depend on how many are asked for (the mesh does: more
    # elements for more modes; both converged, so the h⁴ difference is ~1e-9).
    one = mounted.bending_modes(genset, points, 1)
    x = one.model.nodes
    assert_allclose(one.at(x)[:, 0], bm.at(x)[:, 0], atol=1e-8)
    assert_allclose(one.C[0] / one.M[0], bm.C[0] / bm.M[0], rtol=1e-8)


def test_uniform_free_free_modes_closed_form(uniform_config):
    bm = mounted.bending_modes(uniform_config, [1.0, 9.0], 4)
    beta = free_free_roots(4)
    # βL of Blevins (conftest.BETA2) and the root found here agree to the 10 digits given.
    assert_allclose(beta[1], BETA2, rtol=1e-10)
    p = beta**2 * np.sqrt(EJ / (MU * L**4))
    # Hermite elements converge as h⁴ and as (mode number)⁴: 6e-8 … 5e-6 at 48 elements.
    assert_allclose(np.sqrt(bm.C / bm.M), p, rtol=1e-5)
    assert np.all(np.sqrt(bm.C / bm.M) >= p * (1 - 1e-12))  # FE: upper bounds
    # M_k = m·L/4 for every free–free mode scaled to g(0) = 1.
    assert_allclose(bm.M, MU * L / 4, rtol=5e-5)
    xi = bm.model.nodes / L
    for k, b in enumerate(beta):
        assert_allclose(bm.g[0::2, k], free_free_shape(b, xi), atol=2e-6)
    # The first mode and its slope are the conftest closed forms (g = g_conftest / 2).
    assert_allclose(bm.at(xi * L)[:, 0], uniform_mode(xi) / 2, atol=1e-7)
    assert_allclose(bm.at(xi * L, derivative=True)[:, 0], uniform_mode_slope(xi) / (2 * L), atol=1e-7 / L)


# --- forced response against the full FE beam on springs ---------------------------------


def full_fe_deflection(
    machine: dgvib.Machine, ms: mounted.MountedSet, harmonic: mounted.Harmonic, rpm: float, elements: int = 192
) -> tuple[np.ndarray, complex]:
    """Deflection at the mounts and net hull force of the full FE beam on complex springs (conftest)."""
    omega = TWO_PI * float(harmonic.frequency_at(rpm))
    amplitude = float(harmonic.load_at(rpm, ms.rated_rpm))
    fm, u = full_fe_harmonic(machine, list(ms.mount_x), omega, harmonic.kind, harmonic.x, amplitude, elements)
    y = fm.interpolate(u, ms.mount_x)
    c = ms.mount_stiffness * ms.counts  # C_i(1 + iη_i) × count
    return y, complex(np.sum(c * y))


def couple_genset() -> dgvib.Machine:
    """The 9L example with one more load: a 20 kN·m couple at 24 Hz, x = 4 m."""
    doc = config("genset-9l-720.toml")
    doc["excitations"].append({"name": "couple", "order": 2.0, "moment": "20 kN*m", "x": 4.0})
    return load_dict(doc)


#: Largest deflection error at the mounts, relative to the largest deflection, allowed
#: at N = 1 and N = 4. 720 rpm (12 Hz; 24 Hz for the couple) lies between the rigid-body
#: modes (~4 Hz) and bending (33 Hz). Measured: unbalance 6.0e-3 and 5.0e-4, couple 3.9e-2
#: and 7.8e-3: a couple's modal series converges more slowly (it loads the slopes g_k',
#: which grow with k, where a force loads g_k).
ALLOWED = {"unbalance": (1e-2, 1e-3), "couple": (5e-2, 1e-2)}


@pytest.mark.parametrize("load", sorted(ALLOWED))
def test_forced_response_converges_to_full_fe(genset, load):
    machine = genset if load == "unbalance" else couple_genset()
    rpm = machine.rotor.speed
    errors, hull = {}, {}
    for n in (1, 2, 4):
        ms = mounted.mounted_set(machine, bending=n)
        h = ms.harmonics[0 if load == "unbalance" else -1]
        assert h.kind == ("unbalance" if load == "unbalance" else "moment")
        y_fe, hull_fe = full_fe_deflection(machine, ms, h, rpm)
        a = ms.amplitudes(h, [rpm])[0]
        errors[n] = float(np.max(np.abs(ms.deflection(a, ms.mount_x) - y_fe)) / np.max(np.abs(y_fe)))
        hull[n] = abs(complex(ms.hull_force_phasor(a)) - hull_fe) / abs(hull_fe)
    n1, n4 = ALLOWED[load]
    assert errors[1] <= n1
    assert errors[4] <= n4
    assert errors[4] <= errors[2] <= errors[1]
    assert errors[4] <= errors[1] / 4
    assert hull[4] < hull[1]


# --- the text report with N > 2 -------------------------------------------------------------


def test_text_report_with_three_bending_modes(tmp_path: Path):
    # Coupled modes 4 and 5 share the code S204 (at HEAD af8dc7b the report looked up
    # "S205" and crashed).
    doc = config("uniform-beam.toml")
    doc["model"] = {"bending_modes": 3}
    path = tmp_path / "three.toml"
    path.write_text(tomli_w.dumps(doc), encoding="utf-8")
    result = CliRunner().invoke(app, ["check", str(path)], env={"NO_COLOR": "1"})
    assert result.exit_code == 0, result.output
    assert "bending 3" in result.stdout


# --- the first mode the reduced model leaves out --------------------------------------------

BETA3 = 10.99560784  # third root of cos βL·cosh βL = 1


@pytest.mark.parametrize(("n", "beta"), [(1, BETA2), (2, BETA3)])
def test_first_mode_left_out_is_the_next_free_free_mode(n: int, beta: float) -> None:
    # On very soft mounts the full FE beam's (N + 3)-th frequency is the (N + 1)-th free–free bending mode.
    doc = config("uniform-beam.toml")
    doc["model"] = {"bending_modes": n}
    for m in doc["mounts"]:
        m["stiffness"] *= 1e-2
    r = dgvib.analyse(load_dict(doc))
    assert_allclose(TWO_PI * r.frequencies.next_full_fe, beta**2 * np.sqrt(EJ / (MU * L**4)), rtol=1e-5)


def test_report_says_when_the_paper_model_is_not_enough() -> None:
    # An excitation near the second bending mode (98.16 Hz). With bending_modes = 1 the
    # mode is left out, and S205 fails and says what to do; by default ("auto") it is kept
    # (f_cut = 1.5 × 1.2 × 90 Hz = 162 Hz) and judged by S204.
    doc = config("uniform-beam.toml")
    doc["excitations"] = [{"name": "probe", "frequency": 90.0}]
    doc["model"] = {"bending_modes": 1}
    out = CliRunner().invoke(app, ["check", "-", "--stdin-filename", "probe.toml"], input=tomli_w.dumps(doc))
    assert out.exit_code == 1, out.output
    assert 'set [model] bending_modes = "auto" or 2 to check it' in out.stdout, out.output
    r = dgvib.analyse(load_dict(doc))
    assert {(c.code, c.excitation) for c in r.failed} == {("S205", "probe")}
    assert "S205" in r.risk.message and r.risk.partial_system == "bending"
    del doc["model"]
    auto = dgvib.analyse(load_dict(doc))
    assert auto.bending_modes == 2 and auto.mode_cutoff_hz == pytest.approx(162.0)
    assert {(c.code, c.excitation) for c in auto.failed} == {("S204", "probe")}
    clear = CliRunner().invoke(app, ["check", str(CONFIGS / "uniform-beam.toml")])
    assert "are clear of every excitation by ±20% (S205)" in clear.stdout


@pytest.mark.parametrize("eta", [0.01, 0.05])
def test_frame_damping_matches_a_full_fe_solve_with_complex_ej(eta: float) -> None:
    """E·J(1 + iη) of the frame: the damped bending peak against the FE beam with the same complex E·J."""
    from dgvib.analysis.runup import sweep

    doc = config("genset-bending-resonance.toml")
    doc["frame"]["loss_factor"] = eta
    doc["model"] = {"bending_modes": 4}
    damped = load_dict(doc)
    ms = mounted.mounted_set(damped)
    peaks = [p for p in sweep(damped, 300, 1000, points=51).peaks if "bending" in p.mode]
    assert peaks, "the bending resonance lies in the range"
    rpm = peaks[0].rpm
    rotor = ms.harmonics[0]
    y = ms.deflection(ms.amplitudes(rotor, [rpm])[0], ms.mount_x)
    y_fe, hull_fe = full_fe_deflection(damped, ms, rotor, rpm)
    # Four modes: the reduction error at the mounts is of order 1e-3 (see ALLOWED above).
    assert np.max(np.abs(y - y_fe)) <= 2e-3 * np.max(np.abs(y_fe))
    # More frame damping, a lower peak; with none, only the mounts damp it.
    doc["frame"]["loss_factor"] = 0.0
    undamped = mounted.mounted_set(load_dict(doc))
    y0 = undamped.deflection(undamped.amplitudes(undamped.harmonics[0], [rpm])[0], undamped.mount_x)
    assert np.max(np.abs(y)) < np.max(np.abs(y0))
