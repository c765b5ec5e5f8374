"""`dgvib sweep`: the damped response over speed against closed forms and against `dgvib check`."""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

import dgvib
from conftest import with_modes
from dgvib.analysis.runup import sweep
from dgvib.cli import app

CONFIGS = Path(__file__).resolve().parent.parent / "configs"
NINE = CONFIGS / "genset-9l-720.toml"
RESONANT = CONFIGS / "genset-bending-resonance.toml"


def bounce_set(eta: float = 0.1, stiffness: float = 1e6, unbalance: float = 0.1, speed: float = 600.0) -> str:
    """A stiff uniform 4 m frame on two symmetric mount pairs, unbalance at the centre of mass: one bounce mode."""
    return f"""
[machine]
name = "bounce oscillator"
[frame]
stations = [0.0, 1.0, 2.0, 3.0, 4.0]
mass_per_length = [1000, 1000, 1000, 1000]
bending_stiffness = [1e13, 1e13, 1e13, 1e13]
[[mounts]]
name = "A"
x = 0.5
stiffness = {stiffness}
loss_factor = {eta}
[[mounts]]
name = "B"
x = 3.5
stiffness = {stiffness}
loss_factor = {eta}
[rotor]
speed = {speed}
x = 2.0
unbalance = {unbalance}
"""


@settings(max_examples=20, deadline=None)
@given(eta=st.floats(0.02, 0.3), stiffness=st.floats(2e5, 5e6))
def test_peak_of_an_unbalanced_oscillator_is_the_closed_form(eta: float, stiffness: float) -> None:
    # |X| = U·ω² / |k(1 + iη) − m·ω²| is largest at ω² = ω_n²(1 + η²), where
    # |X| = U·√(1 + η²) / (m·η) (hysteretic damping; unbalance force U·ω²).
    m, u = 4000.0, 0.1
    omega_n = math.sqrt(2 * stiffness / m)
    n_peak = 60 / (2 * math.pi) * omega_n * math.sqrt(1 + eta * eta)
    s = sweep(dgvib.loads(bounce_set(eta, stiffness, u)), 0.0, 3 * n_peak, 31)
    assert len(s.peaks) == 1
    p = s.peaks[0]
    assert p.rpm == pytest.approx(n_peak, rel=1e-5)
    assert p.amplitude == pytest.approx(u * math.sqrt(1 + eta * eta) / (m * eta) / math.sqrt(2), rel=1e-4)
    assert p.mode.endswith("(bounce)") and p.natural_frequency_hz == pytest.approx(omega_n / (2 * math.pi), rel=1e-6)


def test_transmissibility_is_one_at_standstill_and_the_closed_form_above() -> None:
    eta, k, m = 0.1, 1e6, 4000.0
    s = sweep(dgvib.loads(bounce_set(eta, k)), 1.0, 2000.0, 200)
    w = 2 * math.pi * s.rpm / 60
    # Net hull force / exciting force of one hysteretic oscillator: |k(1 + iη)| / |k(1 + iη) − m·ω²|.
    expected = abs(k * (1 + 1j * eta)) / np.abs(2 * k * (1 + 1j * eta) - m * w**2) * 2
    np.testing.assert_allclose(s.transmissibility, expected, rtol=1e-5)
    assert s.transmissibility[0] == pytest.approx(1.0, abs=1e-4)


def test_standstill_has_no_unbalance_force() -> None:
    s = sweep(dgvib.load(NINE), 0.0, 100.0, 3)
    assert s.exciting_force[0] == 0 and math.isnan(s.transmissibility[0]) and s.largest[0] == 0


def test_at_rated_speed_the_sweep_is_what_check_reports() -> None:
    machine = dgvib.load(NINE)
    r = dgvib.analyse(machine)
    s = sweep(machine, 360.0, 720.0, 2)  # the last point is the rated speed
    rotor = r.harmonics[0]
    assert r.harmonics[0].name == "rotor 1×" and len(r.harmonics) == 3
    # The mount forces combine the three loads: same frequency in magnitude, then r.m.s.
    loads = {h.name: h for h in r.harmonics}
    one = np.add(rotor.mount_forces, loads["1st-order free couple"].mount_forces)
    two = np.array(loads["2nd-order free couple"].mount_forces)
    np.testing.assert_allclose(s.mount_forces[-1], np.sqrt((one**2 + two**2) / 2), rtol=1e-10)
    # The rotor load alone: exciting force r.m.s. = F0/√2.
    assert s.exciting_force[-1] == pytest.approx(r.response.force / math.sqrt(2), rel=1e-12)


def test_the_bending_resonance_is_found_where_the_mode_meets_the_rotor() -> None:
    machine = dgvib.load(RESONANT)
    r = dgvib.analyse(machine)
    s = sweep(machine)
    bending = [p for p in s.peaks if "bending" in p.mode]
    assert len(bending) == 1
    f = next(m.frequency_hz for m in r.modes if m.name == "bending")
    # Light damping: the peak sits within η of the natural frequency, at the rotor order.
    assert bending[0].rpm == pytest.approx(60 * f, rel=0.02)
    assert bending[0].harmonic == "rotor 1×"
    assert s.rpm[0] == 0 and s.rpm[-1] == pytest.approx(1.25 * machine.rotor.speed)


def test_more_points_do_not_move_the_peaks() -> None:
    machine = dgvib.load(RESONANT)
    coarse, fine = sweep(machine, points=5), sweep(machine, points=400)
    assert [p.rpm for p in coarse.peaks] == pytest.approx([p.rpm for p in fine.peaks], rel=1e-9)


def test_json_and_csv_carry_the_same_numbers() -> None:
    runner = CliRunner()
    js = runner.invoke(app, ["sweep", str(NINE), "--format", "json", "--points", "7"])
    assert js.exit_code == 0, js.output
    doc = json.loads(js.stdout)
    assert [p["rpm"] for p in doc["points"]] == pytest.approx(list(np.linspace(0, 900, 7)))
    assert {"rpm", "mode", "amplitude"} <= set(doc["peaks"][0])
    cs = runner.invoke(app, ["sweep", str(NINE), "--format", "csv", "--points", "7"])
    rows = list(csv.DictReader(io.StringIO(cs.stdout)))
    assert len(rows) == 7
    for row, point in zip(rows, doc["points"]):
        assert float(row["net_hull_force_rms_N"]) == pytest.approx(point["net_hull_force_rms"], rel=1e-5)
        assert float(row["mount_force_sum_rms_N"]) == pytest.approx(point["mount_force_sum_rms"], rel=1e-5)
        assert float(row["displacement_rms_m[M10]"]) == pytest.approx(point["displacement_rms"]["M10"], rel=1e-5)


def test_exit_status_is_a_gate_on_the_operating_band() -> None:
    runner = CliRunner()
    assert runner.invoke(app, ["sweep", str(NINE)]).exit_code == 0
    failing = runner.invoke(app, ["sweep", str(RESONANT)])
    assert failing.exit_code == 1 and "in operating band" in failing.stdout
    assert runner.invoke(app, ["sweep", str(RESONANT), "--exit-zero"]).exit_code == 0


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--from", "900", "--to", "100"], "0 <= from < to"),
        (["--from", "fast"], "--from"),
        (["--to", "-5"], "--to"),
        (["--from", "12 kg"], "--from"),
    ],
)
def test_bad_ranges_exit_2(args: list[str], message: str) -> None:
    r = CliRunner().invoke(app, ["sweep", str(NINE), *args])
    assert r.exit_code == 2 and message in r.stderr and "Traceback" not in r.output


def test_an_undamped_set_is_refused_with_the_key(tmp_path: Path) -> None:
    f = tmp_path / "undamped.toml"
    f.write_text(bounce_set(eta=0.0), encoding="utf-8")
    r = CliRunner().invoke(app, ["sweep", str(f)])
    assert r.exit_code == 2 and "mounts[0].loss_factor" in r.stderr and str(f) in r.stderr


def test_speed_options_take_units_and_decimal_commas() -> None:
    runner = CliRunner()
    a = json.loads(
        runner.invoke(app, ["sweep", str(NINE), "-f", "json", "--from", "5 Hz", "--to", "720,0", "-n", "2"]).stdout
    )
    assert [p["rpm"] for p in a["points"]] == pytest.approx([300.0, 720.0])


def test_output_is_not_clobbered(tmp_path: Path) -> None:
    out = tmp_path / "runup.csv"
    out.write_text("mine", encoding="utf-8")
    runner = CliRunner()
    r = runner.invoke(app, ["sweep", str(NINE), "-f", "csv", "-o", str(out)])
    assert r.exit_code == 2 and out.read_text(encoding="utf-8") == "mine"
    assert runner.invoke(app, ["sweep", str(NINE), "-f", "csv", "-o", str(out), "--force"]).exit_code == 0
    assert out.read_text(encoding="utf-8").startswith("rpm,")


def test_largest_is_sought_along_the_whole_frame() -> None:
    # At rated speed the largest r.m.s. displacement is check's ISO displacement
    # (all loads) and, for the rotor alone, its largest deflection / √2.
    machine = dgvib.load(NINE)
    r = dgvib.analyse(machine)
    s = sweep(machine, 0.0, machine.rotor.speed, 2)
    assert r.iso8528 is not None
    assert s.largest[-1] * 1e3 == pytest.approx(r.iso8528.values["displacement_mm"]["value"], rel=1e-12)
    one = dgvib.analyse(dgvib.loads(RESONANT.read_text(encoding="utf-8")))
    s1 = sweep(dgvib.load(RESONANT), 600.0, 720.0, 2)
    assert s1.largest[-1] == pytest.approx(one.response.max_deflection / math.sqrt(2), rel=1e-12)
    assert s1.largest_x[-1] == pytest.approx(one.response.max_deflection_x)
    # Between mounts the frame can move more than at any mount or end.
    inner = sweep(dgvib.load(RESONANT), 675.0, 675.0 + 1e-9, 2)
    assert inner.largest[0] > inner.displacement[0].max()


_SPEEDS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-(10**6), 10**6).map(str),
    st.text(max_size=12),
    st.sampled_from(["12 Hz", "720 rpm", "0,5", "1e400", "-0", "nan", "inf", "10 kg", "", " "]),
)


@settings(max_examples=40, deadline=None)
@given(low=_SPEEDS, high=_SPEEDS)
def test_any_speed_options_exit_cleanly(low: str, high: str) -> None:
    r = CliRunner().invoke(app, ["sweep", str(RESONANT), "--from", low, "--to", high, "-n", "3", "-f", "json"])
    assert r.exit_code in (0, 1, 2), r.output
    assert "Traceback" not in r.output and "internal error" not in r.output
    if r.exit_code == 2:
        assert r.stderr.startswith("dgvib: ") and r.stderr.count("\n") == 1
    else:
        doc = json.loads(r.stdout)
        assert doc["points"][0]["rpm"] < doc["points"][-1]["rpm"]


def test_a_wide_range_still_finds_the_narrow_peaks() -> None:
    # 0-100 000 rpm: the even grid alone steps 50 rpm, wider than a resonance. One
    # bending mode, so that both ranges solve the same model ("auto" keeps more for more range).
    machine = with_modes(dgvib.load(RESONANT), 1)
    near, wide = sweep(machine), sweep(machine, 0.0, 1e5, 3)
    assert [p.rpm for p in near.peaks] == pytest.approx([p.rpm for p in wide.peaks][: len(near.peaks)], rel=1e-7)
    assert CliRunner().invoke(app, ["sweep", str(RESONANT), "--to", "2e6"]).exit_code == 2


def test_velocity_of_one_harmonic_is_omega_times_displacement() -> None:
    # The rotor alone: every location's velocity r.m.s. is 2π·(n/60)·displacement r.m.s.
    s = sweep(dgvib.load(RESONANT), 100.0, 900.0, 9)
    omega = 2 * math.pi * s.rpm / 60
    np.testing.assert_allclose(s.velocity, omega[:, None] * s.displacement, rtol=1e-12)
    # Two orders: sqrt(Σ (ω_k·d_k)²/2) lies between ω_1·d and ω_2·d of the combined displacement.
    both = sweep(dgvib.load(NINE), 100.0, 900.0, 9)
    w = 2 * math.pi * both.rpm[:, None] / 60
    assert np.all(both.velocity >= w * both.displacement * (1 - 1e-12))
    assert np.all(both.velocity <= 2 * w * both.displacement * (1 + 1e-12))


@pytest.mark.parametrize("value", ["abc", "5 kg", "-3"])
def test_a_bad_speed_option_is_a_usage_error_not_the_files(value: str) -> None:
    result = CliRunner().invoke(app, ["sweep", str(CONFIGS / "genset-9l-720.toml"), "--from", value])
    assert result.exit_code == 2
    assert result.stderr.startswith("dgvib: --from")
    assert "genset-9l-720.toml" not in result.stderr
