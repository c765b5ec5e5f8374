"""Every command gets its physics from the same functions: unbalance, harmonic loads, r.m.s., forces.

The reference in each test is `dgvib check` (``analyse``); the other commands
must reproduce its numbers, not merely come close.
"""

from __future__ import annotations

import math
import tomllib
from typing import Any

import numpy as np
import pytest
import tomli_w
from numpy.testing import assert_allclose

import dgvib
from conftest import CONFIGS
from dgvib.analysis import calibration, decomposition, runup, selection
from dgvib.analysis.check import analyse
from dgvib.io.catalogue import load_catalogue, merge
from dgvib.io.survey import loads_survey
from dgvib.model import mounted
from dgvib.standards import iso21940

TWO_PI = 2.0 * math.pi


def genset_document(**rotor: Any) -> dict[str, Any]:
    """The 9L example's TOML document with ``[rotor]`` keys replaced (None deletes a key)."""
    doc = tomllib.loads((CONFIGS / "genset-9l-720.toml").read_text(encoding="utf-8"))
    for key, value in rotor.items():
        if value is None:
            doc["rotor"].pop(key, None)
        else:
            doc["rotor"][key] = value
    return doc


@pytest.fixture(scope="module")
def mass_only() -> tuple[dgvib.Machine, dict[str, Any]]:
    """A rotor given by its mass alone: the ISO 21940-11 default grade applies."""
    doc = genset_document(balance_grade=None)
    return dgvib.loads(tomli_w.dumps(doc), file="mass-only.toml"), doc


def displacement_survey(machine: dgvib.Machine, points: int = 15) -> tuple[str, np.ndarray]:
    """The check model's rotor response at rated speed, as a survey CSV in µm 0-pk (with phases)."""
    ms = mounted.mounted_set(machine)
    x = np.linspace(float(machine.frame.stations[0]), float(machine.frame.stations[-1]), points)
    amp = ms.amplitudes(ms.rotor, [machine.rotor.speed])[0]
    y = ms.deflection(amp, x) / 1e-6
    rows = "\n".join(f"{float(xi)!r};{float(abs(v))!r};{math.degrees(np.angle(v))!r}" for xi, v in zip(x, y))
    head = (
        f"# quantity = displacement\n# unit = µm\n# convention = 0-pk\n# frequency = {machine.rotor.speed / 60:g} Hz\n"
    )
    return head + "x;value;phase\n" + rows + "\n", amp


def test_mass_only_rotor_takes_the_default_grade_in_every_command(mass_only) -> None:
    machine, doc = mass_only
    omega = TWO_PI * machine.rotor.speed / 60.0
    grade = iso21940.default_balance_grade(machine.rotor.speed)
    assert grade == 6.3  # 720 rpm ≤ 950 rpm
    f0 = float(machine.rotor.mass) * grade * 1e-3 * omega  # F0 = m·G·Ω, by hand
    check = analyse(machine)
    assert check.response.force == pytest.approx(f0, rel=1e-14)
    # select: its kernel's force is the check's.
    catalogue = load_catalogue(CONFIGS / "catalogues" / "illustrative-conical.toml")
    select_doc = tomllib.loads((CONFIGS / "genset-9l-720-select.toml").read_text(encoding="utf-8"))
    select_doc["rotor"].pop("balance_grade")
    space = selection.design_space(dgvib.loads(tomli_w.dumps(select_doc)), merge([catalogue]))
    assert space.force == pytest.approx(f0, rel=1e-14)
    # decompose: the model's amplitudes at the survey's frequency are check's.
    text, _ = displacement_survey(machine)
    survey = loads_survey(text, file="survey.csv")
    split = decomposition.decompose(survey, machine)
    assert split.correlation is not None, split.correlation_note
    scale = 1e-6  # the survey is in µm
    got = np.abs(split.correlation.model_amplitudes) * scale
    assert_allclose(got, [check.response.A_phi, check.response.A_y, check.response.A_alpha], rtol=1e-12)
    assert abs(split.correlation.scale) == pytest.approx(1.0, rel=1e-9)
    # calibrate: the same model before any scaling, so the shape matches at factor 1.
    cal = calibration.calibrate(machine, doc, survey=survey, frequencies=check.frequencies.full_fe[:1])
    assert cal.shape_before is not None
    assert abs(cal.shape_before.scale) == pytest.approx(1.0, rel=1e-9)
    assert cal.shape_before.misfit < 1e-9
    assert cal.mount_factor.value == pytest.approx(1.0, abs=1e-6)
    assert cal.frame_factor.value == pytest.approx(1.0, abs=1e-6)


def coincident_document() -> dict[str, Any]:
    """The 9L example plus a fixed 24 Hz force, which meets the 2nd-order couple at exactly 720 rpm."""
    doc = genset_document()
    doc["excitations"].append({"name": "fixed 24 Hz force", "frequency": 24.0, "force": 3000.0, "x": 5.0})
    return doc


def test_sweep_at_rated_speed_is_check_at_every_location_with_coincident_loads() -> None:
    machine = dgvib.loads(tomli_w.dumps(coincident_document()))
    check = analyse(machine)
    assert check.iso8528 is not None
    rated = machine.rotor.speed
    run = runup.sweep(machine, rated - 10.0, rated + 10.0, points=3)
    k = int(np.flatnonzero(run.rpm == rated)[0])
    names = [name for name, _ in run.locations]
    got = run.displacement[k]
    want = [p["displacement_mm"] / 1e3 for p in check.iso8528.points if p["name"] in names]
    assert len(want) == len(names)
    assert_allclose(got, want, rtol=1e-12)
    # The rule itself: the rotor and the 1st-order couple (one order) add in magnitude; the
    # fixed 24 Hz force is a source of its own, independent of the 2nd-order couple it meets.
    ms = mounted.mounted_set(machine)
    x = np.array([x for _, x in run.locations])
    y = {h.name: np.abs(ms.deflection(ms.amplitudes(h, [rated])[0], x)) for h in ms.harmonics}
    assert set(y) == {"rotor 1×", "1st-order free couple", "2nd-order free couple", "fixed 24 Hz force"}
    order_1 = y["rotor 1×"] + y["1st-order free couple"]
    by_hand = np.sqrt((order_1**2 + y["2nd-order free couple"] ** 2 + y["fixed 24 Hz force"] ** 2) / 2.0)
    assert_allclose(got, by_hand, rtol=1e-12)


def test_a_fixed_frequency_meeting_an_order_makes_no_peak() -> None:
    """The response is continuous through the speed where the fixed 24 Hz force meets order 2."""
    machine = dgvib.loads(tomli_w.dumps(coincident_document()))
    rated = machine.rotor.speed
    run = runup.sweep(machine, rated - 1.0, rated + 1.0, points=201)
    assert not [p for p in run.peaks if abs(p.rpm - rated) < 5.0]
    step = np.abs(np.diff(run.largest)) / run.largest[:-1]
    assert step.max() < 1e-3


def test_net_hull_force_and_mount_force_sum_are_two_quantities() -> None:
    machine = dgvib.load(CONFIGS / "genset-9l-720.toml")
    ms = mounted.mounted_set(machine)
    amp = ms.amplitudes(ms.rotor, [machine.rotor.speed])[0]
    forces = ms.mount_forces(amp)  # one mount of each entry, complex
    counts = np.array([m.count for m in machine.mounts])
    assert float(ms.net_hull_force(amp)) == pytest.approx(abs(np.sum(counts * forces)), rel=1e-14)
    assert float(ms.mount_force_sum(amp)) == pytest.approx(np.sum(counts * np.abs(forces)), rel=1e-14)
    # The triangle inequality, strict here: the mounts do not all move in phase.
    assert float(ms.net_hull_force(amp)) < float(ms.mount_force_sum(amp))


@pytest.mark.parametrize("separation", [0.2, 0.3, 0.45])
def test_default_sweep_covers_the_operating_band(separation: float) -> None:
    doc = genset_document()
    doc["criteria"]["separation"] = separation
    machine = dgvib.loads(tomli_w.dumps(doc))
    run = runup.sweep(machine, points=11)
    assert run.rpm[-1] >= run.operating_band[1]
    assert run.rpm[-1] >= 1.25 * machine.rotor.speed
