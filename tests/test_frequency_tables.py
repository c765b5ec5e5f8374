"""Mount properties as tables over frequency (issue 16 point 3): self-consistent natural frequencies, the
response at each load's frequency.

References, each independent of the code under test:
- a flat table is the number it repeats: every number of the check is the same, bit for bit;
- the bounce of a symmetric set on a two-point table, solved by hand: with k(f) = a + b·f between the points,
  (2πf)²·m = n·(a + b·f) is a quadratic in f (the plane's partial system and the six-DOF rigid body alike);
- the definition itself: each reported natural frequency f_j is the j-th frequency of the same machine written
  with every table's value at f_j as a number (analysed on its own);
- each load's response equals that of the machine written with the tables' values at the load's frequency;
- re-description: the same table in other units, its points in another order, or with a point added on one
  of its straight lines gives the same numbers.
"""

from __future__ import annotations

import copy
import math
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from dgvib import analyse
from dgvib.analysis.result import Result
from dgvib.cli import app
from dgvib.errors import InputError
from dgvib.io.loader import loads
from dgvib.io.machine import MAX_TABLE_POINTS, FrequencyTable, Machine
from dgvib.physics import self_consistent

ROOT = Path(__file__).resolve().parent.parent
NINE = tomllib.loads((ROOT / "configs" / "genset-9l-720.toml").read_text(encoding="utf-8"))
#: The record's keys that name the file or echo its text: the rest is the analysis.
ECHO = {"file", "inputs", "provenance", "frequency_tables"}

BEAM = """
[machine]
name = "symmetric beam"
[frame]
stations = [0.0, 10.0]
mass_per_length = [5000.0]
bending_stiffness = [5.0e10]
[[mounts]]
name = "left"
x = 0.0
stiffness = {left}
loss_factor = {eta}
count = 2
[[mounts]]
name = "right"
x = 10.0
stiffness = {right}
loss_factor = {eta}
count = 2
[rotor]
speed = 720
x = 5.0
unbalance = 0.2
[[excitations]]
name = "second order"
order = 2
force = 500
x = 2.0
"""


def beam(left: str, right: str | None = None, eta: str = "0.1") -> Machine:
    return loads(BEAM.format(left=left, right=left if right is None else right, eta=eta))


def record(result: Result) -> dict[str, Any]:
    return {k: v for k, v in result.to_dict().items() if k not in ECHO}


def table(f: list[float], v: list[Any]) -> str:
    return "{frequency = " + str(f) + ", value = " + str(v).replace("'", '"') + "}"


def nine_with(update: dict[str, Any], entries: range | None = None) -> dict[str, Any]:
    doc = copy.deepcopy(NINE)
    for i, m in enumerate(doc["mounts"]):
        if entries is None or i in entries:
            m.update(copy.deepcopy(update))
    return doc


def nine_at(doc: dict[str, Any], f: float) -> dict[str, Any]:
    """``doc`` with every table written as its value at ``f`` (a designer's by-hand machine)."""
    machine = Machine.model_validate(doc)
    out = copy.deepcopy(doc)
    for m, entry in zip(out["mounts"], machine.mounts):
        for key, t in entry.tables.items():
            m[key] = t.at(f)
    return out


# --- the table itself ----------------------------------------------------------------------------------


def test_a_table_is_linear_between_its_points_and_held_beyond_them() -> None:
    t = FrequencyTable(frequency=(10.0, 20.0, 40.0), value=(1.0, 3.0, 4.0))
    assert [t.at(f) for f in (1.0, 10.0, 15.0, 20.0, 30.0, 40.0, 99.0)] == [1.0, 1.0, 2.0, 3.0, 3.5, 4.0, 4.0]
    assert t.scaled(2.0).value == (2.0, 6.0, 8.0) and t.span == (10.0, 40.0)


def test_a_table_reads_units_and_any_order_of_its_points() -> None:
    m = beam(table([30, 5, "10 Hz"], ["2.9 kN/mm", 2.3e6, "2.6e3 N/mm"]))
    t = m.mounts[0].stiffness
    assert isinstance(t, FrequencyTable)
    assert t.frequency == (5.0, 10.0, 30.0)
    assert t.value == pytest.approx((2.3e6, 2.6e6, 2.9e6), rel=1e-15)
    assert m.frequency_dependent and not m.at_frequency(12.0).frequency_dependent
    assert m.at_frequency(20.0).mounts[0].stiffness == pytest.approx(2.75e6, rel=1e-15)


@pytest.mark.parametrize(
    ("stiffness", "key", "words"),
    [
        (table([5], [2e6]), "mounts[0].stiffness.frequency", "2 to 64 allowed"),
        (table([5, 10], [2e6]), "mounts[0].stiffness.value", "one value per frequency"),
        (table([5, 5], [2e6, 2.1e6]), "mounts[0].stiffness.frequency[1]", "repeats 5 Hz"),
        (table([0, 10], [2e6, 2.1e6]), "mounts[0].stiffness.frequency[0]", "greater than 0"),
        (table([5, 10], [2e6, -1]), "mounts[0].stiffness.value[1]", "greater than 0"),
        (table([5, 10], [2e6, "2 kg"]), "mounts[0].stiffness.value[1]", "N/m"),
        (table([5, 10], [2e6, 2e7]), "mounts[0].stiffness.value[1]", "rises more slowly than f^2"),
        # f^1.96 from end to end, but f^2.9 at 2 Hz on the straight line: three roots for the bounce (attacker probe).
        (table([1, 2, 4, 200], [1.8753e6, 1.8753e6, 7.3137e6, 7.3137e6]), "mounts[0].stiffness.value[2]", "f^2.9"),
        ("{frequency = [5, 10], valeu = [1e6, 1e6]}", "mounts[0].stiffness.valeu", "did you mean 'value'?"),
        ("{frequency = [5, 10]}", "mounts[0].stiffness.value", "required key is missing"),
        ("{frequency = [5, 10], value = [1e6, 1e6], unit = 'N/m'}", "mounts[0].stiffness.unit", "unknown key"),
        ("{frequency = 5, value = [1e6, 1e6]}", "mounts[0].stiffness.frequency", "expected an array"),
    ],
)
def test_a_bad_table_is_refused_at_its_key(stiffness: str, key: str, words: str) -> None:
    with pytest.raises(InputError) as err:
        beam(stiffness, "2e6")
    assert err.value.key == key and words in err.value.message, err.value.message


def test_a_loss_factor_table_is_bounded_like_a_loss_factor() -> None:
    with pytest.raises(InputError) as err:
        beam("2e6", eta=table([5, 10], [0.1, 11]))
    assert err.value.key == "mounts[0].loss_factor.value[1]"
    beam("2e6", eta=table([5, 10], [0.1, 0.9]))  # a loss factor may rise steeply


def test_most_points_a_table_takes() -> None:
    f = [1.0 + k for k in range(MAX_TABLE_POINTS + 1)]
    beam(table(f[:-1], [2e6] * MAX_TABLE_POINTS), "2e6")
    with pytest.raises(InputError, match="2 to 64 allowed"):
        beam(table(f, [2e6] * len(f)), "2e6")


# --- the fixed point -------------------------------------------------------------------------------------


@given(a=st.floats(1.0, 1e4), b=st.floats(0.0, 50.0), start=st.floats(0.01, 1e3))
def test_the_fixed_point_of_a_square_root_law(a: float, b: float, start: float) -> None:
    """f = √(a + b·f): f² − b·f − a = 0, whose positive root is (b + √(b² + 4a))/2."""
    found = self_consistent.fixed_point(lambda f: math.sqrt(a + b * f), start)
    assert found == pytest.approx((b + math.sqrt(b * b + 4 * a)) / 2, rel=1e-9)


def test_a_map_without_a_fixed_point_does_not_converge() -> None:
    with pytest.raises(self_consistent.NotConverged):
        self_consistent.fixed_point(lambda f: 3.0 * f, 1.0)


# --- the check ---------------------------------------------------------------------------------------------


def test_a_flat_table_is_the_number_in_the_plane() -> None:
    flat = analyse(beam(table([1, 5000], [2.5e6, 2.5e6]), eta=table([1, 5000], [0.1, 0.1])))
    assert flat.frequency_tables is not None and flat.frequency_tables.model_at_hz == 12.0
    assert record(flat) == record(analyse(beam("2.5e6")))


def test_a_flat_table_is_the_number_in_space() -> None:
    doc = nine_with({"stiffness": {"frequency": [1, 5000], "value": ["2.6 kN/mm"] * 2}})
    assert record(analyse(Machine.model_validate(doc))) == record(analyse(Machine.model_validate(NINE)))


def bounce_by_hand(n_mounts: int, mass: float, f1: float, k1: float, f2: float, k2: float) -> float:
    """The positive root of (2πf)²·m = n·(a + b·f), k = a + b·f the line through (f1, k1), (f2, k2)."""
    b = (k2 - k1) / (f2 - f1)
    a = k1 - b * f1
    qa, qb, qc = 4 * math.pi**2 * mass, -n_mounts * b, -n_mounts * a
    return (-qb + math.sqrt(qb * qb - 4 * qa * qc)) / (2 * qa)


def test_the_bounce_on_a_two_point_table_by_hand() -> None:
    r = analyse(beam(table([1, 10], ["1.5 kN/mm", "3 kN/mm"])))
    f = bounce_by_hand(4, 50_000.0, 1.0, 1.5e6, 10.0, 3.0e6)
    assert 1.0 < f < 10.0  # on the table's line, not beyond it
    assert r.frequencies.rigid[0] == pytest.approx(f, rel=1e-9)
    # The same set at the table's value at f, analysed on its own, has that bounce: self-consistent.
    k = 1.5e6 + (3.0e6 - 1.5e6) * (f - 1.0) / 9.0
    assert analyse(beam(repr(k))).frequencies.rigid[0] == pytest.approx(f, rel=1e-9)


def test_the_six_dof_bounce_on_a_two_point_table_by_hand() -> None:
    doc = nine_with(
        {
            "x": 0.0,
            "stiffness": {"frequency": [1, 10], "value": ["1.5 kN/mm", "3 kN/mm"]},
            "stiffness_lateral": "1.3 kN/mm",
            "stiffness_longitudinal": "1.3 kN/mm",
        }
    )
    doc["mounts"] = doc["mounts"][:2]
    doc["mounts"][1]["x"] = 10.8
    doc["frame"]["masses"] = []
    doc["frame"]["mass_per_length"] = [5000.0] * len(doc["frame"]["mass_per_length"])
    doc["frame"]["z"] = 0.0
    doc["frame"]["roll_inertia_per_length"] = [3000.0]
    doc.pop("load_cases", None)
    for m in doc["mounts"]:
        for key in ("static_stiffness", "rated_load", "max_deflection", "max_load", "clearance"):
            m.pop(key, None)
    doc["rotor"].update(x=5.4)
    r = analyse(Machine.model_validate(doc))
    assert r.rigid_body is not None
    mass = 5000.0 * 10.8
    bounce = [f for f, m in zip(r.rigid_body.frequencies_hz, r.rigid_body.modes) if m["name"] == "bounce"]
    assert bounce == [pytest.approx(bounce_by_hand(4, mass, 1.0, 1.5e6, 10.0, 3.0e6), rel=1e-9)]


SLOPED = nine_with(
    {
        "stiffness": {"frequency": [1, 10, 30, 300], "value": ["2.3 kN/mm", "2.6 kN/mm", "2.9 kN/mm", "3.6 kN/mm"]},
        "stiffness_lateral": {"frequency": [1, 300], "value": ["1.2 kN/mm", "1.6 kN/mm"]},
        "loss_factor": {"frequency": [1, 300], "value": [0.08, 0.16]},
    }
)


@pytest.fixture(scope="module")
def sloped() -> Result:
    return analyse(Machine.model_validate(SLOPED))


@pytest.mark.parametrize("mode", [0, 3, 5])
def test_each_rigid_body_frequency_is_the_machine_at_itself(sloped: Result, mode: int) -> None:
    """The definition: f_j of the machine written with every table's value at f_j."""
    assert sloped.rigid_body is not None
    f = sloped.rigid_body.frequencies_hz[mode]
    at_f = analyse(Machine.model_validate(nine_at(SLOPED, f)))
    assert at_f.rigid_body is not None
    assert at_f.rigid_body.frequencies_hz[mode] == pytest.approx(f, rel=1e-9)


def test_each_elastic_and_full_fe_frequency_is_the_machine_at_itself(sloped: Result) -> None:
    fs = sloped.frame_in_space
    assert sloped.rigid_body is not None and fs is not None
    j = sloped.rigid_body.coupled_names.index("bending 1")
    f, full = sloped.rigid_body.coupled_hz[j], fs.full_fe_hz[j]
    assert full is not None
    at_f = analyse(Machine.model_validate(nine_at(SLOPED, f)))
    at_full = analyse(Machine.model_validate(nine_at(SLOPED, full)))
    assert at_f.rigid_body is not None and at_full.frame_in_space is not None
    assert at_f.rigid_body.coupled_hz[j] == pytest.approx(f, rel=1e-9)
    assert at_full.frame_in_space.full_fe_hz[j] == pytest.approx(full, rel=1e-9)
    # A Ritz model's frequency lies above the full model's at every stiffness: so do their fixed points.
    assert f >= full * (1 - 1e-9)
    assert fs.reduction_error[j] == pytest.approx(f / full - 1.0, abs=1e-12)


def test_each_load_is_answered_with_the_stiffness_at_its_frequency(sloped: Result) -> None:
    assert sloped.spatial is not None
    for i, h in enumerate(sloped.spatial.harmonics):
        own = analyse(Machine.model_validate(nine_at(SLOPED, h.frequency_hz)))
        assert own.spatial is not None
        other = own.spatial.harmonics[i]
        assert h.frequency_hz == other.frequency_hz
        np.testing.assert_allclose(h.mount_forces, other.mount_forces, rtol=1e-12)
        assert h.largest_vertical == pytest.approx(other.largest_vertical, rel=1e-12)
    for i, h in enumerate(sloped.harmonics):
        own = analyse(Machine.model_validate(nine_at(SLOPED, h.frequency_hz)))
        assert h.max_deflection == pytest.approx(own.harmonics[i].max_deflection, rel=1e-12)
        np.testing.assert_allclose(h.mount_forces, own.harmonics[i].mount_forces, rtol=1e-12)


def test_the_model_the_result_shows_is_at_the_rotor_frequency(sloped: Result) -> None:
    at_rotor = analyse(Machine.model_validate(nine_at(SLOPED, 12.0)))
    assert sloped.mounts == at_rotor.mounts and sloped.static == at_rotor.static
    assert sloped.spatial is not None and at_rotor.spatial is not None
    assert sloped.spatial.static == at_rotor.spatial.static


@settings(max_examples=12, deadline=None)
@given(
    unit=st.sampled_from(["N/m", "kN/mm", "N/mm"]),
    order=st.permutations(range(3)),
    split=st.floats(0.05, 0.95),
)
def test_the_same_table_described_otherwise_gives_the_same_numbers(unit: str, order: list[int], split: float) -> None:
    """Other units, the points in any order, and a point added on one of the table's straight lines."""
    hz, k = [2.0, 10.0, 40.0], [1.6e6, 2.0e6, 2.6e6]
    reference = analyse(beam(table(hz, k)))
    scale = {"N/m": 1.0, "kN/mm": 1e-6, "N/mm": 1e-3}[unit]
    f_mid = hz[0] + split * (hz[1] - hz[0])
    k_mid = k[0] + split * (k[1] - k[0])
    points = [(hz[i], k[i]) for i in order] + [(f_mid, k_mid)]
    described = table([p[0] for p in points], [f"{p[1] * scale!r} {unit}" for p in points])
    other = analyse(beam(described))
    for a, b in zip(
        (*other.frequencies.rigid, *other.frequencies.coupled, *other.frequencies.full_fe),
        (*reference.frequencies.rigid, *reference.frequencies.coupled, *reference.frequencies.full_fe),
    ):
        assert a == pytest.approx(b, rel=1e-9)
    assert other.response.max_deflection == pytest.approx(reference.response.max_deflection, rel=1e-9)


def test_a_tolerance_scales_every_value_of_a_table() -> None:
    doc = copy.deepcopy(SLOPED)
    for m in doc["mounts"]:
        m["tolerance"] = 0.1
    r = analyse(Machine.model_validate(doc))
    soft = Machine.model_validate(doc).mounts[0]
    assert r.tolerance is not None and r.tolerance.low[0] == pytest.approx(0.9)
    assert isinstance(soft.stiffness, FrequencyTable)
    checks = {c.code: c for c in r.checks if c.frequency_range_hz is not None}
    for c in checks.values():
        low, high = c.frequency_range_hz or (0.0, 0.0)
        assert low <= (c.nominal_hz or 0.0) <= high


def test_w118_names_a_table_that_does_not_reach(sloped: Result) -> None:
    codes = {(w.code, w.key) for w in sloped.warnings}
    assert ("W118", "mounts[0].stiffness") not in codes  # 1 to 300 Hz holds every frequency the check judges
    short = nine_with({"stiffness": {"frequency": [5, 30], "value": ["2.5 kN/mm", "2.8 kN/mm"]}})
    warned = [w for w in analyse(Machine.model_validate(short)).warnings if w.code == "W118"]
    assert len(warned) == 1 and warned[0].key == "mounts[0].stiffness"
    assert "5 to 30 Hz" in warned[0].message and "on 9 more entries" in warned[0].message


# --- the other commands -----------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def table_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    import tomli_w

    path = tmp_path_factory.mktemp("tables") / "sloped.toml"
    path.write_text(tomli_w.dumps(SLOPED), encoding="utf-8")
    return path


@pytest.mark.parametrize("args", [["calibrate", "--frequencies", "4.0"]], ids=["calibrate"])
def test_commands_that_take_numbers_refuse_a_table_clearly(table_file: Path, args: list[str]) -> None:
    argv = [a.replace("{tmp}", str(table_file.parent)) for a in args]
    result = CliRunner().invoke(app, [argv[0], str(table_file), *argv[1:]], catch_exceptions=False)
    assert result.exit_code == 2, result.output
    assert "mounts[0].stiffness" in result.output and "a table over frequency" in result.output
    assert "Traceback" not in result.output


def test_check_report_and_pictures_take_a_table(table_file: Path) -> None:
    runner = CliRunner()
    text = runner.invoke(app, ["check", str(table_file), "--verbose"], catch_exceptions=False)
    assert text.exit_code == 0, text.output
    assert "each natural frequency is solved with the stiffness at itself" in text.output
    assert "2.3–3.6 @ 1–300 Hz" in text.output
    # The page of a small machine with a table (the spatial pictures' labels: test_pictures_are_labelled_…).
    small = table_file.parent / "beam.toml"
    small.write_text(BEAM.format(left=table([1, 5000], [2.2e6, 3.0e6]), right="2.5e6", eta="0.1"), encoding="utf-8")
    html = table_file.parent / "report.html"
    page = runner.invoke(app, ["report", str(small), "-o", str(html)], catch_exceptions=False)
    assert page.exit_code == 0, page.output
    body = html.read_text(encoding="utf-8")
    assert "Run-up" in body and "No run-up" not in body
    assert "The mounts&#x27; stiffness is a table over frequency: each natural frequency is solved" in body


# --- the run-up ---------------------------------------------------------------------------------------------


def one_load(doc: dict[str, Any]) -> dict[str, Any]:
    """``doc`` with the rotor's unbalance as its only load: each speed has one frequency."""
    out = copy.deepcopy(doc)
    out.pop("excitations", None)
    return out


@pytest.fixture(scope="module")
def swept() -> tuple[dict[str, Any], Any]:
    from dgvib.analysis.runup import sweep

    doc = one_load(SLOPED)
    return doc, sweep(Machine.model_validate(doc), 0.0, 900.0, 7)


def test_the_run_up_at_each_speed_is_the_machine_at_that_frequency(swept: tuple[dict[str, Any], Any]) -> None:
    """Each row of the sweep is that of the machine written with the tables' values at its speed's frequency."""
    from dgvib.analysis.runup import sweep

    doc, s = swept
    assert s.spatial is not None
    for k, n in enumerate(s.rpm):
        if n == 0:
            continue
        own = sweep(Machine.model_validate(nine_at(doc, n / 60.0)), 0.0, 900.0, 7)
        assert own.spatial is not None and own.rpm[k] == n
        for name in ("displacement", "velocity", "mount_forces", "net_hull_force", "largest_displacement"):
            np.testing.assert_allclose(getattr(s, name)[k], getattr(own, name)[k], rtol=1e-10, err_msg=name)
        for name in ("largest_vertical", "largest_lateral", "largest_mount_force", "net_force", "net_moment"):
            np.testing.assert_allclose(
                getattr(s.spatial, name)[k], getattr(own.spatial, name)[k], rtol=1e-10, err_msg=name
            )


def test_the_run_up_natural_frequencies_are_the_check_s(swept: tuple[dict[str, Any], Any]) -> None:
    doc, s = swept
    r = analyse(Machine.model_validate(doc))
    assert r.rigid_body is not None and s.spatial is not None
    np.testing.assert_allclose(s.natural_frequencies, r.frequencies.coupled, rtol=1e-9)
    np.testing.assert_allclose(s.spatial.natural_frequencies, r.rigid_body.coupled_hz, rtol=1e-9)


def test_a_flat_table_sweeps_as_the_number() -> None:
    from dgvib.analysis.runup import sweep

    flat = sweep(beam(table([1, 5000], [2.5e6, 2.5e6]), eta=table([1, 5000], [0.1, 0.1])), 0.0, 900.0, 31)
    number = sweep(beam("2.5e6"), 0.0, 900.0, 31)
    for name in ("displacement", "mount_forces", "net_hull_force", "largest_displacement", "transmissibility"):
        np.testing.assert_allclose(getattr(flat, name), getattr(number, name), rtol=1e-12, err_msg=name)
    assert flat.natural_frequencies == number.natural_frequencies
    assert [p.rpm for p in flat.peaks] == pytest.approx([p.rpm for p in number.peaks], rel=1e-9)


# --- found by trying it (README-only probes) ---------------------------------------------------------------------


def test_a_falling_table_gives_the_one_self_consistent_frequency_and_a_near_step_is_refused() -> None:
    """Falling as f^-1.9 where it falls most: the root is unique and well posed; falling as a near step (the
    probes' 1e8 -> 1e6 N/m in an octave, 5e7 -> 1e5 in 1e-13 Hz) it is beyond floating point: refused."""
    m = beam(table([1, 2, 100], [3.0e6, 1.58e6, 1.5e6]), "2e6")
    r = analyse(m)
    f = r.frequencies.rigid[0]
    by_hand = loads(BEAM.format(left=repr(m.mounts[0].stiffness.at(f)), right="2e6", eta="0.1"))  # type: ignore[union-attr]
    assert analyse(by_hand).frequencies.rigid[0] == pytest.approx(f, rel=1e-9)
    assert "W119" in {w.code for w in r.warnings}
    for steep in (table([1, 2, 3, 100], [1e8, 1e6, 0.9e6, 0.8e6]), table([2.5, 2.5000000000001], [5e7, 1e5])):
        with pytest.raises(InputError, match="falls from") as err:
            beam(steep, "2e6")
        assert err.value.key is not None and err.value.key.startswith("mounts[0].stiffness.value[")


@given(
    a=st.floats(1.0, 1e4),
    fall=st.floats(0.0, 50.0),
    knee=st.floats(0.5, 50.0),
    start=st.floats(0.01, 1e3),
)
def test_the_fixed_point_of_any_falling_law(a: float, fall: float, knee: float, start: float) -> None:
    """F(f) = √a / (1 + (f/knee)^fall): F falls as steeply as f^−fall, g = ln F − ln f falls strictly, one root."""

    def frequency(f: float) -> float:
        return math.sqrt(a) / (1.0 + (f / knee) ** fall)

    found = self_consistent.fixed_point(frequency, start)
    assert math.log(frequency(found)) - math.log(found) == pytest.approx(0.0, abs=1e-9)


def test_w118_counts_loads_not_bare_excitation_lines_and_the_tolerance_ends() -> None:
    text = BEAM.format(left=table([2.1, 13], [2.4e6, 2.5e6]), right=table([2.1, 13], [2.4e6, 2.5e6]), eta="0.1")
    text += '[[excitations]]\nname = "grid line"\nfrequency = 150\n'
    machine = loads(text)
    warned = [w for w in analyse(machine).warnings if w.code == "W118"]
    assert all("150 Hz" not in w.message for w in warned)  # a separation line, not a load
    doc = tomllib.loads(text)
    for m in doc["mounts"]:
        m["tolerance"] = 0.15
    soft = analyse(Machine.model_validate(doc))
    assert soft.tolerance is not None
    lowest = min(lo for c in soft.checks if (rng := c.frequency_range_hz) is not None for lo in rng)
    assert lowest < 2.1  # all soft takes the table below its first point
    assert any(f"{lowest:.4g} Hz" in w.message or "frequencies" in w.message for w in soft.warnings if w.code == "W118")


def test_a_loss_factor_table_alone_is_said_so() -> None:
    r = analyse(beam("2.5e6", eta=table([1, 5000], [0.08, 0.12])))
    assert r.frequency_tables is not None and not r.frequency_tables.stiffness
    assert r.frequencies.rigid == analyse(beam("2.5e6")).frequencies.rigid  # the modes do not see η


def test_pictures_are_labelled_with_the_check_s_frequencies(sloped: Result) -> None:
    from dgvib.analysis import pictures

    machine = Machine.model_validate(SLOPED)
    assert sloped.rigid_body is not None
    rigid = pictures.picture(machine, "rigid", result=sloped)
    modes = pictures.picture(machine, "modes", result=sloped)
    elastic = pictures.picture(machine, "elastic", result=sloped)
    stiffness = pictures.picture(machine, "stiffness", result=sloped)
    assert list(rigid.frequencies_hz) == list(sloped.rigid_body.frequencies_hz)  # type: ignore[union-attr]
    assert list(modes.frequencies_hz) == list(sloped.frequencies.coupled)  # type: ignore[union-attr]
    numbers = np.asarray(elastic.numbers) - 1  # type: ignore[union-attr]
    assert list(elastic.frequencies_hz) == [sloped.rigid_body.coupled_hz[j] for j in numbers]  # type: ignore[union-attr]
    one = int(np.argmin(np.abs(stiffness.scale - 1.0)))  # type: ignore[union-attr]
    np.testing.assert_allclose(stiffness.frequencies_hz[one], sloped.frequencies.coupled, rtol=1e-9)  # type: ignore[union-attr]
    np.testing.assert_allclose(stiffness.rigid_body_hz[one], sloped.rigid_body.frequencies_hz, rtol=1e-9)  # type: ignore[union-attr]


def test_the_sweep_says_it_takes_tables_and_warns_where_they_do_not_reach() -> None:
    from dgvib.analysis.runup import sweep

    short = one_load(nine_with({"stiffness": {"frequency": [5, 30], "value": ["2.5 kN/mm", "2.8 kN/mm"]}}))
    s = sweep(Machine.model_validate(short), 0.0, 900.0, 5)
    assert s.frequency_tables
    assert [w.key for w in s.warnings if w.code == "W118"] == ["mounts[0].stiffness"]


def test_calibrate_names_the_file_and_takes_a_loss_factor_table(tmp_path: Path) -> None:
    import tomli_w

    path = tmp_path / "beam.toml"
    path.write_text(BEAM.format(left=table([1, 50], [2e6, 2.4e6]), right="2e6", eta="0.1"), encoding="utf-8")
    refused = CliRunner().invoke(app, ["calibrate", str(path), "--frequencies", "2.0"], catch_exceptions=False)
    assert refused.exit_code == 2 and f"{path}:" in refused.output, refused.output
    doc = tomllib.loads(BEAM.format(left="2e6", right="2e6", eta=table([1, 50], [0.08, 0.12])))
    path.write_text(tomli_w.dumps(doc), encoding="utf-8")
    taken = CliRunner().invoke(app, ["calibrate", str(path), "--frequencies", "2.0,3.0"], catch_exceptions=False)
    assert taken.exit_code in (0, 1), taken.output


def test_every_problem_of_a_table_is_reported_at_once() -> None:
    with pytest.raises(InputError) as err:
        beam('{frequency = [2, -10], value = [-1, "x"], valu = 3}', "2e6")
    keys = [e.key for e in (err.value, *err.value.others)]  # type: ignore[attr-defined]
    assert keys == [
        "mounts[0].stiffness.valu",
        "mounts[0].stiffness.frequency[1]",
        "mounts[0].stiffness.value[0]",
        "mounts[0].stiffness.value[1]",
    ]


@given(
    points=st.lists(
        st.tuples(st.floats(0.1, 500.0), st.floats(1e5, 1e7)), min_size=2, max_size=8, unique_by=lambda p: p[0]
    ),
    f=st.lists(st.floats(0.01, 1000.0), min_size=1, max_size=20),
)
def test_the_batched_reading_of_a_table_is_its_own_bit_for_bit(
    points: list[tuple[float, float]], f: list[float]
) -> None:
    from dgvib.model.over_frequency import table_at

    points.sort()
    t = FrequencyTable(frequency=tuple(p[0] for p in points), value=tuple(p[1] for p in points))
    assert table_at(t, np.array(f)).tolist() == [t.at(x) for x in f]
