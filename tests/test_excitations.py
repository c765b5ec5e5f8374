"""``[[excitations]]`` as loads: vertical forces and pitching couples (mounted.py, physics/reduced.py).

References, none of them the code under test: the rotor unbalance (a force of the same
size at the same point is the same load); virtual work of a couple as the limit of two
opposite forces; the static equilibrium of the set on its mounts; closed-form r.m.s.
of harmonics; mirror symmetry of the frame.
"""

from __future__ import annotations

import copy
import json
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from typer.testing import CliRunner

import dgvib
from conftest import BETA1, BETA2, CONFIGS, all_frequencies, load_dict, mirrored
from dgvib.cli import app
from dgvib.model import mounted
from dgvib.physics import reduced, response

TWO_PI = 2 * np.pi
SETTINGS = settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow])
#: Uniform beam of configs/uniform-beam.toml: L [m].
L = 10.0
#: The ISO 8528-9 quantities and the power of ω each is of the displacement.
QUANTITIES = {"displacement_mm": (0, 1e3), "velocity_mm_s": (1, 1e3), "acceleration_m_s2": (2, 1.0)}
STATUSES = {"acceptable", "assess", "fail", "not given"}


def config(name: str, excitations: list[dict[str, Any]] | None = None, bending_modes: int = 1) -> dict[str, Any]:
    """An example file as a dict, with these ``[[excitations]]`` (none by default) and N."""
    doc = tomllib.loads((CONFIGS / name).read_text(encoding="utf-8"))
    doc["excitations"] = list(excitations or [])
    doc["model"] = {"bending_modes": bending_modes}
    return doc


def force(name: str, amount: float | str, x: float, order: float = 1.0, **extra: Any) -> dict[str, Any]:
    return {"name": name, "order": order, "force": amount, "x": x, **extra}


def couple(name: str, amount: float | str, x: float, order: float = 1.0, **extra: Any) -> dict[str, Any]:
    return {"name": name, "order": order, "moment": amount, "x": x, **extra}


def harmonic_numbers(h: Any) -> np.ndarray:
    """The response numbers of one result.harmonics entry, flat."""
    return np.array([h.max_deflection, *h.mount_forces, h.net_hull_force, h.mount_force_sum])


# --- 1. a force is a force: the rotor unbalance and an equal excitation ----------------------


@pytest.mark.parametrize("name", ["genset-9l-720.toml", "uniform-beam.toml"])
def test_force_equal_to_the_unbalance_gives_the_same_response(name):
    base = dgvib.analyse(load_dict(config(name)))
    machine = load_dict(config(name))
    f0 = base.response.force
    r = dgvib.analyse(load_dict(config(name, [force("copy of the unbalance", f0, machine.rotor.x)])))
    rotor, copied = r.harmonics
    assert (rotor.kind, copied.kind) == ("unbalance", "force")
    assert copied.frequency_hz == rotor.frequency_hz and copied.load == rotor.load == f0
    # Same load vector, same solve: round-off only.
    assert_allclose(harmonic_numbers(copied), harmonic_numbers(rotor), rtol=1e-12)
    assert_allclose(copied.max_deflection_x, rotor.max_deflection_x, rtol=1e-12)
    # Adding a load at the rotor's x changes no mesh, so not the rotor's response either.
    assert_allclose(harmonic_numbers(rotor), harmonic_numbers(base.harmonics[0]), rtol=1e-12)
    assert_allclose(rotor.max_deflection, r.response.max_deflection, rtol=1e-15)


@settings(max_examples=15, deadline=None)
@given(share=st.floats(0.05, 0.95))
def test_split_force_at_one_frequency_adds_in_magnitude(share):
    # Two forces of the same order at one point are in phase: the worst-case magnitude sum
    # of the ISO combination is then exact, and equals one force of their total.
    doc = config("genset-9l-720.toml")
    x, total = 1.5, 3000.0
    one = dgvib.analyse(load_dict({**doc, "excitations": [force("whole", total, x, 2.0)]}))
    two = dgvib.analyse(
        load_dict({**doc, "excitations": [force("a", share * total, x, 2.0), force("b", (1 - share) * total, x, 2.0)]})
    )
    assert one.iso8528 is not None and two.iso8528 is not None
    for key in QUANTITIES:
        assert_allclose(two.iso8528.values[key]["value"], one.iso8528.values[key]["value"], rtol=1e-12)
    a, b = two.harmonics[1:]
    assert_allclose(harmonic_numbers(a) + harmonic_numbers(b), harmonic_numbers(one.harmonics[1]), rtol=1e-12)


# --- 2. a couple is the limit of two opposite forces ------------------------------------------


def free_free_slope(beta: float, xi: float) -> float:
    """dg/dx of the closed-form free–free mode with root β, scaled to g(0) = 1, on L = 10 m."""
    sigma = (np.cosh(beta) - np.cos(beta)) / (np.sinh(beta) - np.sin(beta))
    b = beta * xi
    return float(0.5 * beta / L * (np.sinh(b) - np.sin(b) - sigma * (np.cosh(b) + np.cos(b))))


def pair_load(ms: mounted.MountedSet, moment: float, x: float, d: float) -> np.ndarray:
    """Generalised force of +M0/d at x + d/2 and −M0/d at x − d/2, from the rows ψ."""
    rows = ms.rows([x - d / 2, x + d / 2])
    return (moment / d) * (rows[1] - rows[0])


def test_couple_is_the_limit_of_a_force_pair():
    m0, x = 2.0e4, 3.0
    ms = mounted.mounted_set(load_dict(config("uniform-beam.toml", [couple("couple", m0, x)], bending_modes=2)))
    h = ms.harmonics[-1]
    q = ms.load(h, [ms.rated_rpm])[0]
    # Virtual work on y' = Σ g_k'·φ_k + α: (M0 g_1'(x), M0 g_2'(x), 0, M0), the slopes from
    # the closed-form modes (FE error, h⁴·k⁴: measured 1e-9 for g_1', 4e-7 for g_2').
    want = m0 * np.array([free_free_slope(BETA1, x / L), free_free_slope(BETA2, x / L), 0.0, 1.0])
    assert_allclose(q, want, rtol=2e-6, atol=1e-9 * m0 / L)
    assert q[2] == 0.0 and q[3] == m0
    # The pair: no net force, moment F·d = M0 exactly (rigid rows are linear in x), and a
    # central difference on the bending rows, whose error falls as d² (the Hermite
    # interpolant is C¹ at the node x; its curvature jump there is negligible on a uniform frame).
    errors = []
    for d in (0.8, 0.4, 0.2, 0.1, 0.05):
        qp = pair_load(ms, m0, x, d)
        assert abs(qp[2]) <= 1e-12 * m0 / d
        assert_allclose(qp[3], m0, rtol=1e-12)
        errors.append(float(np.max(np.abs(qp[:2] - q[:2]))))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert_allclose(ratios, 4.0, rtol=0.05)
    assert errors[-1] <= 1e-5 * np.max(np.abs(q))


def test_couple_pair_limit_on_a_nonuniform_frame():
    m0, x = 2.0e4, 4.0
    ms = mounted.mounted_set(load_dict(config("genset-9l-720.toml", [couple("couple", m0, x)], bending_modes=4)))
    q = ms.load(ms.harmonics[-1], [ms.rated_rpm])[0]
    # Curvature of the FE shapes jumps a little at nodes, so below d ~ one element the
    # central difference converges as d·(jump) instead of d²: measured 3e-6 at d = 6 mm.
    errors = [float(np.max(np.abs(pair_load(ms, m0, x, d)[:4] - q[:4]))) for d in (0.1, 0.01, 0.001)]
    assert errors[0] > errors[1] > errors[2]
    assert errors[-1] <= 1e-5 * np.max(np.abs(q))


# --- 3. the static limit ----------------------------------------------------------------------


def hull_moment(ms: mounted.MountedSet, amplitudes: np.ndarray) -> complex:
    """Moment Σ n_i F_i (x_i − x_c) of the mount forces on the hull, n_i mounts of force F_i per entry."""
    return complex((ms.counts * ms.mount_forces(amplitudes)) @ (ms.mount_x - ms.centre_of_mass))


@SETTINGS
@given(x=st.floats(0.0, 10.8), kind=st.sampled_from(["force", "moment"]), n=st.integers(1, 4))
def test_static_limit_transmits_the_load(x, kind, n):
    machine = load_dict(config("genset-9l-720.toml", bending_modes=n))  # η = 0.1 at every mount
    ms = mounted.mounted_set(machine)
    size = 5e3
    h = mounted.Harmonic("load", kind, size, x, 1.0, None, "constant")
    q = ms.load(h, [720.0])[0]
    arm = x - ms.centre_of_mass
    # Statics: the mounts carry the load, F into the hull with moment F·(x − x_c); a couple
    # puts no net force into the hull, only its moment M0 (the damping changes nothing at ω = 0).
    force_want, moment_want = (size, size * arm) if kind == "force" else (0.0, size)
    deviations = []
    for omega in (0.5, 0.05, 1e-4):
        a = reduced.harmonic_amplitudes(ms.kr, ms.mr, [omega], q[None])[0]
        hull, moment = complex(ms.hull_force_phasor(a)), hull_moment(ms, a)
        deviations.append(abs(hull - force_want) / size + abs(moment - moment_want) / (size * 10.8))
    # ω = 1e-4 rad/s, 2.5e5 times below p_T1: the dynamic part ω²/p_T1² ~ 1e-11.
    assert deviations[-1] <= 1e-9
    # Approached as ω² (the first dynamic term of the mass-spring system).
    assert_allclose(deviations[0] / deviations[1], 100.0, rtol=0.05)


# --- 4. linearity and speed laws -------------------------------------------------------------


def test_doubling_the_load_doubles_the_response():
    for load in (force, couple):
        one = dgvib.analyse(load_dict(config("genset-9l-720.toml", [load("e", 2.0e3, 2.7, 2.0)], bending_modes=2)))
        two = dgvib.analyse(load_dict(config("genset-9l-720.toml", [load("e", 4.0e3, 2.7, 2.0)], bending_modes=2)))
        assert_allclose(harmonic_numbers(two.harmonics[1]), 2 * harmonic_numbers(one.harmonics[1]), rtol=1e-12)
        assert two.harmonics[1].load == 2 * one.harmonics[1].load
        # The rotor's response is not touched.
        assert_allclose(harmonic_numbers(two.harmonics[0]), harmonic_numbers(one.harmonics[0]), rtol=1e-12)


@SETTINGS
@given(
    rpm=st.lists(st.floats(100.0, 1500.0), min_size=1, max_size=5),
    amplitude=st.floats(1.0, 1e5),
    kind=st.sampled_from(["force", "moment"]),
    order=st.sampled_from([None, 0.5, 1.0, 2.0]),
)
def test_speed_laws(rpm, amplitude, kind, order):
    n = np.array(rpm)
    rated = 720.0
    fixed = 37.0 if order is None else None
    quadratic = mounted.Harmonic("q", kind, amplitude, 3.0, order, fixed, "quadratic")
    constant = mounted.Harmonic("c", kind, amplitude, 3.0, order, fixed, "constant")
    assert_allclose(quadratic.load_at(n, rated), amplitude * (n / rated) ** 2, rtol=1e-15)
    assert_allclose(constant.load_at(n, rated), amplitude, rtol=1e-15)
    assert_allclose(quadratic.load_at(rated, rated), amplitude, rtol=1e-15)
    assert_allclose(quadratic.frequency_at(n), 37.0 if order is None else order * n / 60, rtol=1e-15)
    # Amplitudes: the loads differ by (n/n_rated)² at the same frequency, so the
    # responses do too (η = 0.1: no resonance makes them singular).
    ms = mounted.mounted_set(load_dict(config("genset-9l-720.toml", bending_modes=2)))
    aq, ac = ms.amplitudes(quadratic, n), ms.amplitudes(constant, n)
    assert_allclose(aq, ac * ((n / rated) ** 2)[:, None], rtol=1e-12, atol=0)


def test_unbalance_speed_law_is_u_omega_squared(genset):
    ms = mounted.mounted_set(genset)
    rotor = ms.harmonics[0]
    n = np.array([300.0, 720.0, 1000.0])
    u = rotor.amplitude  # kg·m
    assert_allclose(rotor.load_at(n, ms.rated_rpm), u * (TWO_PI * n / 60) ** 2, rtol=1e-14)
    assert_allclose(rotor.load_at(720.0, 720.0), dgvib.analyse(genset).response.force, rtol=1e-14)


# --- 5. overall r.m.s. --------------------------------------------------------------------------

# Magnitude and phase; engineering magnitudes (squares of |A| < 1e-154 m would underflow).
complex_amplitudes = st.builds(
    lambda r, t: r * np.exp(1j * t), st.just(0.0) | st.floats(1e-12, 1e-2), st.floats(0.0, TWO_PI)
)
frequencies = st.floats(0.1, 500.0)


def rms_rtol(derivative: int, f: float) -> float:
    """Round-off of the squares, sums and the ω scaling."""
    return 1e-13 * (1 + derivative)


@SETTINGS
@given(a=complex_amplitudes, f=frequencies, derivative=st.sampled_from([0, 1, 2]))
def test_rms_of_one_harmonic(a, f, derivative):
    got = response.overall_rms(np.array([a]), np.array([f]), derivative=derivative)
    assert_allclose(got, abs(a) * (TWO_PI * f) ** derivative / np.sqrt(2), rtol=rms_rtol(derivative, f))


@SETTINGS
@given(
    a=complex_amplitudes,
    b=complex_amplitudes,
    f=frequencies,
    ratio=st.floats(1.001, 10.0),
    derivative=st.sampled_from([0, 1, 2]),
)
def test_rms_of_two_harmonics(a, b, f, ratio, derivative):
    g = f * ratio
    amps = np.array([a, b])
    got = response.overall_rms(amps, np.array([f, g]), derivative=derivative)
    # Independent sources: sqrt((A² + B²)/2) of the derivatives (×ω each).
    wa, wb = (TWO_PI * f) ** derivative, (TWO_PI * g) ** derivative
    rtol = rms_rtol(derivative, f)
    assert_allclose(got, np.sqrt(((wa * abs(a)) ** 2 + (wb * abs(b)) ** 2) / 2), rtol=rtol, atol=1e-300)
    # One coherent group (one order): magnitudes add first (phase unknown, the worst case).
    same = response.overall_rms(amps, np.array([f, f]), [0, 0], derivative)
    assert_allclose(same, wa * (abs(a) + abs(b)) / np.sqrt(2), rtol=rtol, atol=1e-300)
    # Worst case bounds every actual phase: |A + B e^{iθ}| ≤ |A| + |B|.
    assert same * (1 + rtol) >= wa * abs(a + b) / np.sqrt(2)
    # Two sources at one frequency whose phase drifts: the r.m.s. is the phase average of |A + B e^{iθ}|.
    theta = np.linspace(0.0, TWO_PI, 4097)[:-1]
    averaged = np.sqrt(np.mean(np.abs(a + b * np.exp(1j * theta)) ** 2) / 2) * wa
    independent = response.overall_rms(amps, np.array([f, f]), [0, 1], derivative)
    assert_allclose(independent, averaged, rtol=1e-9, atol=1e-300)
    # Order of the harmonics does not matter; points broadcast along the other axes.
    assert_allclose(response.overall_rms(amps[::-1], np.array([g, f]), derivative=derivative), got, rtol=1e-14)
    grid = np.stack([amps, 2 * amps], axis=1)  # two points
    both = response.overall_rms(grid, np.array([f, g]), derivative=derivative)
    assert_allclose(both, [got, 2 * got], rtol=1e-14, atol=1e-300)


def test_rms_refuses_a_group_that_mixes_frequencies() -> None:
    with pytest.raises(ValueError):
        response.overall_rms(np.array([1.0, 2.0]), np.array([12.0, 24.0]), [0, 0])
    with pytest.raises(ValueError):
        response.overall_rms(np.array([1.0, 2.0]), np.array([12.0]))


# --- 6. ISO 8528-9 over all harmonics ---------------------------------------------------------


def worst(statuses: list[str]) -> str:
    order = ["not given", "acceptable", "assess", "fail"]
    return max(statuses, key=order.index)


def verdict(value: float, value1: float | None, value2: float | None) -> str:
    """ISO 8528-9 reading of one value: inclusive limits value 1 and value 2."""
    if value1 is None and value2 is None:
        return "not given"
    if value1 is None:
        value1 = value2
    assert value1 is not None and value2 is not None
    return "acceptable" if value <= value1 else "assess" if value <= value2 else "fail"


def single_rms(h: Any, power: int, unit: float) -> float:
    """r.m.s. of one harmonic at its largest deflection, ω^power · 0-peak / √2, in the ISO unit."""
    return float((TWO_PI * h.frequency_hz) ** power * h.max_deflection / np.sqrt(2) * unit)


@pytest.mark.parametrize("order", [2.0, 1.0])
def test_iso_evaluation_combines_all_harmonics(order):
    doc = config("genset-9l-720.toml", bending_modes=2)
    alone = dgvib.analyse(load_dict(doc))
    excitation = force("free force", 4.0e3, 0.0, order)
    machine = load_dict({**doc, "excitations": [excitation]})
    both = dgvib.analyse(machine)
    assert alone.iso8528 is not None and both.iso8528 is not None
    rotor, extra = both.harmonics
    for key, (power, unit) in QUANTITIES.items():
        # One harmonic: r.m.s. = ω^k · 0-peak / √2, at the largest deflection.
        assert_allclose(alone.iso8528.values[key]["value"], single_rms(alone.harmonics[0], power, unit), rtol=1e-12)
        v = both.iso8528.values[key]["value"]
        vr, ve = single_rms(rotor, power, unit), single_rms(extra, power, unit)
        # At least either harmonic alone at its worst point; at most both at their worst
        # points: r.s.s. at distinct frequencies, the magnitude sum at one.
        assert v >= max(vr, ve) * (1 - 1e-12)
        assert v > alone.iso8528.values[key]["value"]
        bound = np.hypot(vr, ve) if order != 1.0 else vr + ve
        assert v <= bound * (1 + 1e-12)
        if order != 1.0:
            assert v < vr + ve  # the r.s.s. rule is not the magnitude sum
    # At the frame ends and mounts, from the complex response of each harmonic.
    ms = mounted.mounted_set(machine)
    points = both.iso8528.points
    fr = machine.frame
    assert [p["x"] for p in points] == [fr.stations[0], *(m.x for m in machine.mounts), fr.stations[-1]]
    assert [p["name"] for p in points[1:-1]] == [m.name for m in machine.mounts]
    assert points[0]["name"].startswith("frame end") and points[-1]["name"].startswith("frame end")
    x = np.array([p["x"] for p in points])
    y = np.stack([ms.deflection(ms.amplitudes(h, [720.0])[0], x) for h in ms.harmonics])
    f = np.array([h.frequency_hz for h in both.harmonics])
    for key, (power, unit) in QUANTITIES.items():
        w = (TWO_PI * f[:, None]) ** power
        if order == 1.0:
            want = np.abs(y).sum(axis=0) * w[0] / np.sqrt(2) * unit
        else:
            want = np.sqrt(np.sum((w * np.abs(y)) ** 2, axis=0) / 2) * unit
        assert_allclose([p[key] for p in points], want, rtol=1e-10)
    values = both.iso8528.values
    for p in points:
        assert p["generator"] in STATUSES and p["engine_status"] in STATUSES
        assert p["generator"] == worst([verdict(p[k], values[k]["value1"], values[k]["value2"]) for k in QUANTITIES])
        assert p["engine_status"] == worst(
            [verdict(p[k], values[k]["engine"], values[k]["engine"]) for k in QUANTITIES]
        )
    for key in QUANTITIES:
        assert values[key]["generator"] == verdict(values[key]["value"], values[key]["value1"], values[key]["value2"])


# --- 7. bad input -----------------------------------------------------------------------------

ENV = {"DGVIB_DEBUG": "1", "NO_COLOR": "1", "GITHUB_ACTIONS": None}


def check(tmp_path: Path, doc: dict[str, Any], *args: str) -> Any:
    path = tmp_path / "machine.toml"
    path.write_text(tomli_w.dumps(doc), encoding="utf-8")
    return CliRunner().invoke(app, ["check", str(path), *args], catch_exceptions=False, env=ENV)


BAD = {
    "force-and-moment": (
        {"excitations": [{"name": "e", "order": 2.0, "force": 1e3, "moment": 1e3, "x": 5.0}]},
        "excitations[0].moment",
        "not both",
    ),
    "force-without-x": ({"excitations": [{"name": "e", "order": 2.0, "force": 1e3}]}, "excitations[0].x", "missing"),
    "moment-without-x": ({"excitations": [{"name": "e", "order": 2.0, "moment": 1e3}]}, "excitations[0].x", "missing"),
    "x-without-load": ({"excitations": [{"name": "e", "order": 2.0, "x": 5.0}]}, "excitations[0].x", "only used with"),
    "x-outside-frame": (
        {"excitations": [{"name": "e", "order": 2.0, "force": 1e3, "x": 10.5}]},
        "excitations[0].x",
        "outside the frame",
    ),
    "negative-force": (
        {"excitations": [{"name": "e", "order": 2.0, "force": -1e3, "x": 5.0}]},
        "excitations[0].force",
        "greater than 0",
    ),
    "moment-wrong-unit": (
        {"excitations": [{"name": "e", "order": 2.0, "moment": "20 kN", "x": 5.0}]},
        "excitations[0].moment",
        "expected a quantity in N·m",
    ),
    "bad-speed-law": (
        {"excitations": [{"name": "e", "order": 2.0, "force": 1e3, "x": 5.0, "speed_law": "cubic"}]},
        "excitations[0].speed_law",
        "'constant' or 'quadratic'",
    ),
    "bending-modes-0": ({"model": {"bending_modes": 0}}, "model.bending_modes", 'expected "auto" or a whole number'),
    "bending-modes-25": ({"model": {"bending_modes": 25}}, "model.bending_modes", "from 1 to 24, got an integer 25"),
    "bending-modes-2.5": ({"model": {"bending_modes": 2.5}}, "model.bending_modes", "got a float 2.5"),
    "bending-modes-string": ({"model": {"bending_modes": "2"}}, "model.bending_modes", "got a string '2'"),
    "bending-modes-typo": ({"model": {"bending_modes": "Auto"}}, "model.bending_modes", "got a string 'Auto'"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_excitation_or_model_is_an_input_error(tmp_path, case):
    change, key, message = BAD[case]
    doc = {**config("uniform-beam.toml"), **change}
    result = check(tmp_path, doc)
    assert "Traceback" not in result.output
    assert result.exit_code == 2, result.output
    assert key in result.stderr, result.stderr
    assert message in result.stderr, result.stderr


def test_moment_with_a_unit_and_eight_modes_are_accepted(tmp_path):
    doc = config("uniform-beam.toml", [couple("couple", "20 kN*m", 5.0, 2.0)], bending_modes=8)
    result = check(tmp_path, doc, "--format", "json")
    assert result.exit_code in (0, 1), result.output
    (record,) = json.loads(result.stdout)["results"]
    assert record["bending_modes"] == 8 and len(record["frequencies_hz"]["coupled"]) == 10
    rotor, moment = record["harmonics"]
    assert moment["kind"] == "moment" and moment["load"] == 20e3 and moment["frequency_hz"] == 24.0


# --- 8. mirror symmetry ---------------------------------------------------------------------


def mirror(doc: dict[str, Any]) -> dict[str, Any]:
    """conftest.mirrored, and the excitations' x mirrored too."""
    out = mirrored(doc)
    x0, x1 = doc["frame"]["stations"][0], doc["frame"]["stations"][-1]
    out["excitations"] = [{**e, "x": x0 + x1 - e["x"]} if "x" in e else dict(e) for e in doc["excitations"]]
    return out


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    n=st.integers(1, 3),
    kind=st.sampled_from(["force", "moment"]),
    station=st.integers(0, 24),
    order=st.sampled_from([0.5, 2.0, 3.0]),
    amount=st.floats(1e3, 5e4),
)
def test_mirror_symmetry_with_excitations(n, kind, station, order, amount):
    doc = config("genset-9l-720.toml", bending_modes=n)
    # On a station (multiples of 0.45 m), so that no breakpoint comes within a sliver of another.
    x = doc["frame"]["stations"][station]
    doc["excitations"] = [(force if kind == "force" else couple)("load", amount, x, order)]
    flipped = mirror(copy.deepcopy(doc))
    a, b = dgvib.analyse(load_dict(doc)), dgvib.analyse(load_dict(flipped))
    # The same mesh mirrored, up to the round-off of L − x (tests/test_invariants.py).
    assert_allclose(all_frequencies(b), all_frequencies(a), rtol=1e-8)
    for ha, hb in zip(a.harmonics, b.harmonics):
        assert_allclose(hb.max_deflection, ha.max_deflection, rtol=1e-7)
        scale = max(ha.mount_forces)
        assert_allclose(hb.mount_forces, ha.mount_forces[::-1], rtol=1e-7, atol=1e-7 * scale)
        # A couple's net hull force is a small difference of the mount forces.
        assert_allclose(hb.net_hull_force, ha.net_hull_force, rtol=1e-7, atol=1e-7 * scale)
        assert_allclose(hb.mount_force_sum, ha.mount_force_sum, rtol=1e-7, atol=1e-7 * scale)
    # The complex response mirrors: y'(L − x) = y(x) for a force; a positive couple seen
    # in the mirror turns the other way, so y'(L − x) = −y(x).
    ma, mb = mounted.mounted_set(load_dict(doc)), mounted.mounted_set(load_dict(flipped))
    ya = ma.deflection(ma.amplitudes(ma.harmonics[-1], [720.0])[0], ma.mount_x)
    yb = mb.deflection(mb.amplitudes(mb.harmonics[-1], [720.0])[0], mb.mount_x)
    sign = 1.0 if kind == "force" else -1.0
    assert_allclose(yb[::-1], sign * ya, rtol=1e-7, atol=1e-7 * np.max(np.abs(ya)))


@pytest.mark.parametrize("command", ["check", "sweep"])
@pytest.mark.parametrize("amount", [1e200, 1e308])
def test_absurd_loads_are_refused_with_their_key_and_line(tmp_path: Path, command: str, amount: float) -> None:
    # The example plus one absurd couple.
    base = (CONFIGS / "genset-9l-720.toml").read_text(encoding="utf-8")  # with power: the ISO r.m.s. overflows
    text = base + f'\n[[excitations]]\nname = "huge couple"\norder = 2\nx = 3.0\nmoment = {amount!r}\n'
    f = tmp_path / "huge.toml"
    f.write_text(text, encoding="utf-8")
    index = tomllib.loads(text)["excitations"].__len__() - 1
    line = len(text.splitlines())
    r = CliRunner().invoke(app, [command, str(f)])
    assert r.exit_code == 2, r.output
    assert (
        f"{f}:{line}: excitations[{index}].moment:" in r.stderr
        and "overflows" in r.stderr
        and "Traceback" not in r.output
    )
