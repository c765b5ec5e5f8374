"""Config layer: unit strings, validation errors (key + line), the Machine model.

Self-contained: the helpers live here (no conftest), and every expected line
number is found by searching the TOML text, not by trusting dgvib's locator.
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
import tomli_w
from pydantic import ValidationError

import dgvib
from conftest import edit
from dgvib import InputError

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "configs"

#: A small machine of plain numbers only (no quantity strings anywhere).
BEAM = """\
# test machine, plain numbers
[machine]
name = "test beam"

[frame]
stations = [0.0, 4.0, 10.0]
mass_per_length = [5000.0, 4000.0]
bending_stiffness = [5.0e9, 4.0e9]

[[frame.masses]]
name = "rotor"
x = 9.0
mass = 1200.0
inertia = 300.0

[[mounts]]
name = "left"
x = 1.0
stiffness = 2.5e6
count = 2
loss_factor = 0.1

[[mounts]]
name = "right"
x = 9.0
stiffness = 2.5e6
count = 2
loss_factor = 0.1

[rotor]
speed = 720.0
x = 9.0
unbalance = 0.2

[[excitations]]
name = "second order"
order = 2

[[excitations]]
name = "line"
frequency = 120.0
"""


# ---------------------------------------------------------------- helpers


def line_no(text: str, needle: str, after: str = "") -> int:
    """1-based line of the first line containing ``needle`` after the line containing ``after``."""
    lines = text.splitlines()
    begin = 0
    if after:
        begin = next(i for i, s in enumerate(lines) if after in s)
    for i in range(begin, len(lines)):
        if needle in lines[i]:
            return i + 1
    raise AssertionError(f"{needle!r} not in text")


def load_error(text: str) -> InputError:
    with pytest.raises(InputError) as info:
        dgvib.loads(text, file="m.toml")
    err = info.value
    assert err.file == "m.toml"
    assert err.message
    return err


def frequencies(text: str) -> dict:
    return dgvib.analyse(dgvib.loads(text, file="m.toml")).to_dict()["frequencies_hz"]


def flat(value) -> list[float]:
    if isinstance(value, dict):
        return [v for k in sorted(value) for v in flat(value[k])]
    if isinstance(value, (list, tuple)):
        return [v for item in value for v in flat(item)]
    return [float(value)]


def test_beam_fixture_is_valid_and_plain():
    m = dgvib.loads(BEAM)
    assert m.rotor.speed == 720.0
    # the base file must really be plain numbers for the pint-import test below
    doc = tomllib.loads(BEAM)
    assert _quantity_strings(doc) == []


# ---------------------------------------------------------------- unit strings


def _speed(m):
    return m.rotor.speed


UNIT_CASES = [
    # (what, old text, new text, after, getter, expected, rel)
    ("speed rpm", "speed = 720.0", 'speed = "720 rpm"', "", _speed, 720.0, 1e-12),
    ("speed Hz is revolutions/s", "speed = 720.0", 'speed = "12 Hz"', "", _speed, 720.0, 1e-12),
    ("speed rad/s", "speed = 720.0", 'speed = "75.398223686 rad/s"', "", _speed, 720.0, 1e-9),
    (
        "stiffness kN/mm",
        "stiffness = 2.5e6",
        'stiffness = "4.5 kN/mm"',
        "",
        lambda m: m.mounts[0].stiffness,
        4.5e6,
        1e-12,
    ),
    ("mass t", "mass = 1200.0", 'mass = "12 t"', "", lambda m: m.frame.masses[0].mass, 12000.0, 1e-12),
    ("inertia", "inertia = 300.0", 'inertia = "300 kg*m^2"', "", lambda m: m.frame.masses[0].inertia, 300.0, 1e-12),
    (
        "mass per length t/m",
        "[5000.0, 4000.0]",
        '["3 t/m", 4000.0]',
        "",
        lambda m: m.frame.mass_per_length[0],
        3000.0,
        1e-12,
    ),
    ("EJ GN*m^2", "[5.0e9, 4.0e9]", '[5.0e9, "2 GN*m^2"]', "", lambda m: m.frame.bending_stiffness[1], 2e9, 1e-12),
    ("unbalance g*m", "unbalance = 0.2", 'unbalance = "400 g*m"', "", lambda m: m.rotor.unbalance, 0.4, 1e-12),
    (
        "station mm in array",
        "[0.0, 4.0, 10.0]",
        '[0.0, "2500 mm", 10.0]',
        "",
        lambda m: m.frame.stations[1],
        2.5,
        1e-12,
    ),
    ("rotor x mm", "x = 9.0\nunbalance", 'x = "9000 mm"\nunbalance', "", lambda m: m.rotor.x, 9.0, 1e-12),
    ("mount x mm", "x = 1.0", 'x = "1000 mm"', "", lambda m: m.mounts[0].x, 1.0, 1e-12),
    (
        "excitation Hz",
        "frequency = 120.0",
        'frequency = "120 Hz"',
        "",
        lambda m: m.excitations[1].frequency,
        120.0,
        1e-12,
    ),
    (
        "excitation rpm",
        "frequency = 120.0",
        'frequency = "7200 rpm"',
        "",
        lambda m: m.excitations[1].frequency,
        120.0,
        1e-12,
    ),
    ("order dimensionless", "order = 2", 'order = "2"', "", lambda m: m.excitations[0].order, 2.0, 1e-12),
    # spelled out: these go past any fast path to pint, where the 2π trap lives
    ("speed hertz (pint)", "speed = 720.0", 'speed = "12 hertz"', "", _speed, 720.0, 1e-12),
    ("speed revolution/minute (pint)", "speed = 720.0", 'speed = "720 revolution/minute"', "", _speed, 720.0, 1e-12),
    ("speed radian/second (pint)", "speed = 720.0", 'speed = "75.398223686 radian/second"', "", _speed, 720.0, 1e-9),
    (
        "excitation revolution/minute (pint)",
        "frequency = 120.0",
        'frequency = "7200 revolution/minute"',
        "",
        lambda m: m.excitations[1].frequency,
        120.0,
        1e-12,
    ),
    (
        "stiffness kilonewton/millimeter (pint)",
        "stiffness = 2.5e6",
        'stiffness = "4.5 kilonewton/millimeter"',
        "",
        lambda m: m.mounts[0].stiffness,
        4.5e6,
        1e-12,
    ),
]


@pytest.mark.parametrize(
    ("what", "old", "new", "after", "get", "expected", "rel"), UNIT_CASES, ids=[c[0] for c in UNIT_CASES]
)
def test_unit_strings(what, old, new, after, get, expected, rel):
    m = dgvib.loads(edit(BEAM, old, new, after))
    assert get(m) == pytest.approx(expected, rel=rel)


def test_balance_grade_units():
    text = edit(BEAM, "unbalance = 0.2", 'mass = "1.2 t"\nbalance_grade = "0.0063 m/s"')
    m = dgvib.loads(text)
    assert m.rotor.mass == pytest.approx(1200.0)
    assert m.rotor.balance_grade == pytest.approx(6.3)  # stored in mm/s


def test_pint_trap_hz_is_revolutions_per_second():
    """pint's own conversion takes 1 rev = 2π rad; dgvib must not."""
    import pint

    ureg = pint.UnitRegistry()
    assert ureg.Quantity("12 Hz").to("rpm").magnitude == pytest.approx(114.59, rel=1e-3)
    m = dgvib.loads(edit(BEAM, "speed = 720.0", 'speed = "12 Hz"'))
    assert m.rotor.speed == pytest.approx(720.0, rel=1e-12)
    r = dgvib.analyse(m)
    assert r.excitation_hz == pytest.approx(12.0, rel=1e-12)


def test_quantity_strings_and_plain_numbers_give_the_same_analysis():
    strings = BEAM
    for old, new in [
        ("[0.0, 4.0, 10.0]", '["0 mm", "4000 mm", "10 m"]'),
        ("[5000.0, 4000.0]", '["5 t/m", "4000 kg/m"]'),
        ("[5.0e9, 4.0e9]", '["5 GN*m^2", "4e9 N*m^2"]'),
        ("x = 9.0\nmass = 1200.0", 'x = "9 m"\nmass = "1.2 t"'),
        ("inertia = 300.0", 'inertia = "300 kg*m^2"'),
        ("stiffness = 2.5e6", 'stiffness = "2.5 kN/mm"'),
        ("speed = 720.0", 'speed = "12 Hz"'),
        ("unbalance = 0.2", 'unbalance = "200 g*m"'),
        ("frequency = 120.0", 'frequency = "7200 rpm"'),
    ]:
        strings = edit(strings, old, new)
    strings = edit(strings, "stiffness = 2.5e6", 'stiffness = "2500 N/mm"', after='name = "right"')
    assert '"' in strings.split("[rotor]")[1]
    plain = dgvib.analyse(dgvib.loads(BEAM)).to_dict()
    units = dgvib.analyse(dgvib.loads(strings)).to_dict()
    assert flat(units["frequencies_hz"]) == pytest.approx(flat(plain["frequencies_hz"]), rel=1e-9)
    assert units["excitation_hz"] == pytest.approx(plain["excitation_hz"], rel=1e-12)
    assert units["mass"] == pytest.approx(plain["mass"], rel=1e-12)
    assert flat(units["response"]) == pytest.approx(flat(plain["response"]), rel=1e-9)
    assert [c["excitation_hz"] for c in units["checks"]] == pytest.approx(
        [c["excitation_hz"] for c in plain["checks"]], rel=1e-12
    )
    assert [c["status"] for c in units["checks"]] == [c["status"] for c in plain["checks"]]


def test_rad_per_second_speed_gives_the_same_frequencies():
    plain = frequencies(BEAM)
    rad = frequencies(edit(BEAM, "speed = 720.0", 'speed = "75.398223686 rad/s"'))
    assert flat(rad) == pytest.approx(flat(plain), rel=1e-9)


# ---------------------------------------------------------------- pint is lazy


def _quantity_strings(node, path=()):
    """Paths of string values that are not names/descriptions."""
    out = []
    if isinstance(node, dict):
        for k, v in node.items():
            out += _quantity_strings(v, (*path, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out += _quantity_strings(v, (*path, i))
    elif isinstance(node, str) and path[-1] not in ("name", "description"):
        out.append(path)
    return out


_PINT_PROBE = """
import sys
import dgvib
from dgvib.workflow import check_file
from dgvib.report import json as json_report
result = dgvib.analyse(dgvib.load(sys.argv[1]))
result.to_dict()
json_report.render([check_file(sys.argv[1])])
print('pint' in sys.modules)
"""


def _pint_imported(path: Path) -> bool:
    proc = subprocess.run(
        [sys.executable, "-c", _PINT_PROBE, str(path)], capture_output=True, text=True, timeout=120, cwd=ROOT
    )
    assert proc.returncode == 0, proc.stderr
    return proc.stdout.strip().splitlines()[-1] == "True"


def test_pint_not_imported_without_quantity_strings(tmp_path):
    source = CONFIGS / "uniform-beam.toml"
    assert _quantity_strings(tomllib.loads(source.read_text(encoding="utf-8"))) == [], "uniform-beam.toml has strings"
    copy = tmp_path / "uniform-beam.toml"
    shutil.copy(source, copy)
    assert _pint_imported(copy) is False
    own = tmp_path / "beam.toml"
    own.write_text(BEAM, encoding="utf-8")
    assert _pint_imported(own) is False


def test_pint_imported_with_a_quantity_string(tmp_path):
    """Control for the test above: the probe does see pint when it is needed.

    Common units may be converted without pint (a fast path), so the control uses
    a unit spelled out in full, which only pint knows.
    """
    path = tmp_path / "units.toml"
    path.write_text(edit(BEAM, "x = 1.0", 'x = "1 meter"'), encoding="utf-8")
    assert _pint_imported(path) is True


# ---------------------------------------------------------------- input errors


def test_wrong_dimension_names_key_and_line():
    text = edit(BEAM, "speed = 720.0", 'speed = "4 kN"')
    err = load_error(text)
    assert err.key == "rotor.speed"
    assert err.line == line_no(text, "speed =")
    assert "4 kN" in err.message
    assert "rotor.speed" in str(err) and f":{err.line}:" in str(err)


@pytest.mark.parametrize(
    ("old", "new", "after", "key", "needle"),
    [
        ("stiffness = 2.5e6", 'stiffness = "2 kN"', 'name = "right"', "mounts[1].stiffness", "stiffness ="),
        ("mass = 1200.0", 'mass = "1.2 m"', "", "frame.masses[0].mass", "mass = "),
        ("[0.0, 4.0, 10.0]", '[0.0, "4 kg", 10.0]', "", "frame.stations[1]", "stations ="),
        ("frequency = 120.0", 'frequency = "3 m"', "", "excitations[1].frequency", "frequency ="),
        ("unbalance = 0.2", 'unbalance = "0.2 kg"', "", "rotor.unbalance", "unbalance ="),
        ("speed = 720.0", 'speed = "12 parsecs of nonsense"', "", "rotor.speed", "speed ="),
    ],
)
def test_bad_quantity_strings(old, new, after, key, needle):
    text = edit(BEAM, old, new, after)
    err = load_error(text)
    assert err.key == key
    assert err.line == line_no(text, needle, after=after)


def test_misspelt_key_gives_did_you_mean_hint():
    """`stifness` instead of `stiffness` in the second mount: the typo must be what is reported."""
    text = edit(BEAM, "stiffness = 2.5e6", "stifness = 2.5e6", after='name = "right"')
    err = load_error(text)
    assert "did you mean 'stiffness'" in err.message, err.message
    assert err.key == "mounts[1].stifness"
    assert err.line == line_no(text, "stifness")


def test_unknown_key_next_to_the_right_one():
    text = edit(BEAM, "stiffness = 2.5e6", "stiffness = 2.5e6\nstifness = 2.5e6", after='name = "right"')
    err = load_error(text)
    assert "did you mean 'stiffness'" in err.message
    assert err.key == "mounts[1].stifness"
    assert err.line == line_no(text, "stifness")


@pytest.mark.parametrize(
    ("old", "new", "key", "hint"),
    [
        ("[rotor]", "[rotr]", "rotr", "rotor"),
        ("unbalance = 0.2", "unbalence = 0.2", "rotor.unbalence", "unbalance"),
        ("inertia = 300.0", "inertai = 300.0", "frame.masses[0].inertai", "inertia"),
        ("frequency = 120.0", "frequncy = 120.0", "excitations[1].frequncy", "frequency"),
    ],
)
def test_unknown_keys_elsewhere(old, new, key, hint):
    text = edit(BEAM, old, new)
    err = load_error(text)
    assert err.key == key
    assert f"did you mean '{hint}'" in err.message
    assert err.line == line_no(text, new.split(" ")[0])


def test_missing_required_key():
    text = edit(BEAM, "speed = 720.0\n", "")
    err = load_error(text)
    assert err.key == "rotor.speed"
    assert "missing" in err.message
    assert err.line == line_no(text, "[rotor]")  # the table it belongs in


def test_missing_required_table():
    text = BEAM.split("[[mounts]]")[0] + "[rotor]" + BEAM.split("[rotor]")[1]
    err = load_error(text)
    assert err.key == "mounts"
    assert "missing" in err.message


def test_missing_machine_name():
    text = edit(BEAM, 'name = "test beam"\n', "")
    err = load_error(text)
    assert err.key == "machine.name"
    assert err.line == line_no(text, "[machine]")


@pytest.mark.parametrize(
    ("old", "new", "after", "key", "needle"),
    [
        ("unbalance = 0.2", "unbalance = true", "", "rotor.unbalance", "unbalance ="),
        ("stiffness = 2.5e6", "stiffness = false", 'name = "right"', "mounts[1].stiffness", "stiffness ="),
        ("[0.0, 4.0, 10.0]", "[false, 4.0, 10.0]", "", "frame.stations[0]", "stations ="),
        ("count = 2", "count = true", "", "mounts[0].count", "count ="),
        ("x = 9.0\nunbalance", "x = true\nunbalance", "", "rotor.x", "x = true"),
    ],
)
def test_booleans_where_numbers_belong(old, new, after, key, needle):
    text = edit(BEAM, old, new, after)
    err = load_error(text)
    assert err.key == key
    assert "boolean" in err.message
    assert err.line == line_no(text, needle, after=after)


@pytest.mark.parametrize("value", ["nan", "inf", "-inf", "+inf", '"nan N/m"', '"inf kN/mm"'])
def test_nan_and_inf_stiffness(value):
    text = edit(BEAM, "stiffness = 2.5e6", f"stiffness = {value}", after='name = "right"')
    err = load_error(text)
    assert err.key == "mounts[1].stiffness"
    assert err.line == line_no(text, "stiffness =", after='name = "right"')


@pytest.mark.parametrize(
    ("old", "new", "key", "needle"),
    [
        ("[0.0, 4.0, 10.0]", "[0.0, 4.0, inf]", "frame.stations[2]", "stations ="),
        ("[0.0, 4.0, 10.0]", "[0.0, nan, 10.0]", "frame.stations[1]", "stations ="),
        ("speed = 720.0", "speed = inf", "rotor.speed", "speed ="),
        ("unbalance = 0.2", "unbalance = nan", "rotor.unbalance", "unbalance ="),
        ("x = 1.0", "x = nan", "mounts[0].x", "x = nan"),
        ("loss_factor = 0.1", "loss_factor = nan", "mounts[0].loss_factor", "loss_factor ="),
        ("[5.0e9, 4.0e9]", "[5.0e9, inf]", "frame.bending_stiffness[1]", "bending_stiffness ="),
    ],
)
def test_nan_and_inf_elsewhere(old, new, key, needle):
    text = edit(BEAM, old, new)
    err = load_error(text)
    assert err.key == key
    assert err.line == line_no(text, needle)


@pytest.mark.parametrize("value", ["0", "0.0", "-2.5e6", '"-2.5 kN/mm"', '"0 N/m"'])
def test_zero_and_negative_stiffness(value):
    text = edit(BEAM, "stiffness = 2.5e6", f"stiffness = {value}", after='name = "right"')
    err = load_error(text)
    assert err.key == "mounts[1].stiffness"
    assert err.line == line_no(text, "stiffness =", after='name = "right"')
    assert "greater than 0" in err.message or "> 0" in err.message or "positive" in err.message


@pytest.mark.parametrize(
    ("old", "new", "key"),
    [
        ("[5000.0, 4000.0]", "[5000.0]", "frame.mass_per_length"),
        ("[5000.0, 4000.0]", "[5000.0, 4000.0, 3000.0]", "frame.mass_per_length"),
        ("[5.0e9, 4.0e9]", "[5.0e9]", "frame.bending_stiffness"),
    ],
)
def test_section_count_mismatch(old, new, key):
    text = edit(BEAM, old, new)
    err = load_error(text)
    assert err.key == key
    assert err.line == line_no(text, key.split(".")[1] + " =")
    assert "2" in err.message  # the expected number of sections


@pytest.mark.parametrize("stations", ["[0.0, 10.0, 4.0]", "[0.0, 4.0, 4.0]"])
def test_stations_not_increasing(stations):
    text = edit(BEAM, "[0.0, 4.0, 10.0]", stations)
    err = load_error(text)
    assert err.key == "frame.stations[2]"
    assert err.line == line_no(text, "stations =")


def test_stations_not_increasing_multiline_array_points_at_the_element():
    text = edit(BEAM, "[0.0, 4.0, 10.0]", "[\n  0.0,\n  10.0,\n  4.0,   # wrong\n]")
    err = load_error(text)
    assert err.key == "frame.stations[2]"
    assert err.line == line_no(text, "4.0,   # wrong")


def test_bad_unit_string_in_multiline_array_points_at_the_element():
    text = edit(BEAM, "[5000.0, 4000.0]", '[\n  5000.0,\n  "4 t",\n]')
    err = load_error(text)
    assert err.key == "frame.mass_per_length[1]"
    assert err.line == line_no(text, '"4 t"')


@pytest.mark.parametrize("x", ["-0.5", "10.5", '"11 m"'])
def test_mount_outside_the_frame(x):
    text = edit(BEAM, "x = 9.0", f"x = {x}", after='name = "right"')
    err = load_error(text)
    assert err.key == "mounts[1].x"
    assert err.line == line_no(text, "x =", after='name = "right"')
    assert "outside" in err.message


def test_mount_at_the_frame_end_is_allowed():
    dgvib.loads(edit(BEAM, "x = 9.0", "x = 10.0", after='name = "right"'))


def test_mass_and_rotor_outside_the_frame():
    text = edit(BEAM, "x = 9.0", "x = 12.0", after="[[frame.masses]]")
    err = load_error(text)
    assert err.key == "frame.masses[0].x"
    assert err.line == line_no(text, "x = 12.0")
    text = edit(BEAM, "x = 9.0\nunbalance", "x = -1.0\nunbalance")
    err = load_error(text)
    assert err.key == "rotor.x"
    assert err.line == line_no(text, "x = -1.0")


def test_all_mounts_at_one_x():
    text = edit(BEAM, "x = 9.0", "x = 1.0", after='name = "right"')
    err = load_error(text)
    assert err.key == "mounts"
    assert "pitch" in err.message
    # The line is known: the mounts' tables (or their x lines) are in the file.
    mount_lines = {
        n for n, s in enumerate(text.splitlines(), start=1) if s.strip() == "[[mounts]]" or s.startswith("x = 1.0")
    }
    assert err.line in mount_lines, f"line {err.line} is not a line of the mounts"


def test_single_mount_entry_is_refused():
    text = BEAM.split('[[mounts]]\nname = "right"')[0] + "[rotor]" + BEAM.split("[rotor]")[1]
    err = load_error(text)
    assert err.key == "mounts"
    assert "pitch" in err.message


def test_both_unbalance_forms():
    text = edit(BEAM, "unbalance = 0.2", "unbalance = 0.2\nmass = 1200.0\nbalance_grade = 6.3")
    err = load_error(text)
    assert err.key.startswith("rotor.")
    assert err.key in ("rotor.unbalance", "rotor.mass", "rotor.balance_grade")
    assert err.line == line_no(text, err.key.split(".")[1] + " =", after="[rotor]")


def test_neither_unbalance_form():
    text = edit(BEAM, "unbalance = 0.2\n", "")
    err = load_error(text)
    assert err.key in ("rotor", "rotor.unbalance")
    assert err.line == line_no(text, "[rotor]")
    assert "unbalance" in err.message and "balance_grade" in err.message


def test_balance_grade_without_mass_is_an_error():
    text = edit(BEAM, "unbalance = 0.2", "balance_grade = 6.3")
    err = load_error(text)
    assert err.key == "rotor.mass"
    assert err.line == line_no(text, "[rotor]")


@pytest.mark.parametrize(("speed", "grade"), [(720, 6.3), (950, 6.3), (951, 2.5), (1800, 2.5)])
def test_rotor_mass_alone_takes_the_iso_21940_default_grade(speed, grade):
    """ISO 21940-11 (docs/standards.md §2.1): generators G 6.3 up to 950 r/min, G 2.5 above; the report says so."""
    import math
    import re

    text = edit(BEAM, "unbalance = 0.2", "mass = 1200.0")
    text = re.sub(r"(?m)^speed = .*$", f"speed = {speed}", text, count=1)
    result = dgvib.analyse(dgvib.loads(text))
    omega = 2 * math.pi * speed / 60
    assert result.response.force == pytest.approx(1200.0 * grade * 1e-3 * omega, rel=1e-12)
    assert f"G {grade:g}" in result.unbalance_basis and "assumed" in result.unbalance_basis


@pytest.mark.parametrize("count", ["2.5", "2.0", '"2"', "0", "-1"])
def test_count_not_a_positive_integer(count):
    text = edit(BEAM, "count = 2", f"count = {count}", after='name = "right"')
    err = load_error(text)
    assert err.key == "mounts[1].count"
    assert err.line == line_no(text, "count =", after='name = "right"')


def test_excitation_with_both_order_and_frequency():
    text = edit(BEAM, "order = 2", "order = 2\nfrequency = 50.0")
    err = load_error(text)
    assert err.key in ("excitations[0].order", "excitations[0].frequency", "excitations[0]")
    first = line_no(text, 'name = "second order"') - 1  # the [[excitations]] header
    assert err.line in (first, line_no(text, "order = 2"), line_no(text, "frequency = 50.0"))


def test_excitation_with_neither_order_nor_frequency():
    text = edit(BEAM, "frequency = 120.0\n", "")
    err = load_error(text)
    assert err.key.startswith("excitations[1]")
    assert err.line == line_no(text, 'name = "line"') - 1


def test_criteria_out_of_range():
    text = BEAM + "\n[criteria]\nseparation = 1.5\n"
    err = load_error(text)
    assert err.key == "criteria.separation"
    assert err.line == line_no(text, "separation =")


def test_toml_syntax_error_has_a_line():
    text = edit(BEAM, "speed = 720.0", "speed = = 720.0")
    err = load_error(text)
    assert err.line == line_no(text, "speed = =")


def test_error_string_is_one_line_with_file_line_key():
    text = edit(BEAM, "stiffness = 2.5e6", "stiffness = -1", after='name = "right"')
    err = load_error(text)
    s = str(err)
    assert "\n" not in s
    assert s.startswith(f"m.toml:{err.line}: mounts[1].stiffness: ")


# ---------------------------------------------------------------- the Machine model

MINIMAL = {
    "machine": {"name": "minimal"},
    "frame": {"stations": [0.0, 10.0], "mass_per_length": [5000.0], "bending_stiffness": [5e9]},
    "mounts": [
        {"name": "a", "x": 1.0, "stiffness": 2.5e6},
        {"name": "b", "x": 9.0, "stiffness": 2.5e6},
    ],
    "rotor": {"speed": 720.0, "x": 9.0, "unbalance": 0.2},
}


def test_machine_defaults():
    m = dgvib.Machine.model_validate(MINIMAL)
    assert m.criteria.separation == 0.20
    assert m.criteria.isolation_ratio == 2.5
    assert [mt.count for mt in m.mounts] == [1, 1]
    assert [mt.loss_factor for mt in m.mounts] == [0.0, 0.0]
    assert m.excitations == []
    assert m.frame.masses == []
    assert m.format == 1
    assert m.machine.description is None
    mass = dgvib.loads(BEAM.replace("inertia = 300.0\n", "")).frame.masses[0]
    assert mass.inertia == 0.0


def test_machine_defaults_from_toml_file():
    m = dgvib.load(CONFIGS / "uniform-beam.toml")
    assert m.criteria.separation == pytest.approx(0.20)
    assert m.criteria.isolation_ratio == pytest.approx(2.5)
    assert all(mt.loss_factor == 0.0 for mt in m.mounts)


def test_machine_model_accepts_unit_strings_from_python():
    data = {**MINIMAL, "rotor": {"speed": "12 Hz", "x": "9000 mm", "unbalance": "200 g*m"}}
    m = dgvib.Machine.model_validate(data)
    assert (m.rotor.speed, m.rotor.x, m.rotor.unbalance) == (
        pytest.approx(720.0),
        pytest.approx(9.0),
        pytest.approx(0.2),
    )


def test_machine_model_forbids_extra_keys_from_python():
    data = {**MINIMAL, "rotor": {**MINIMAL["rotor"], "sped": 700}}
    with pytest.raises(ValidationError):
        dgvib.Machine.model_validate(data)


def test_machine_is_frozen():
    m = dgvib.loads(BEAM)
    with pytest.raises(ValidationError):
        m.rotor.speed = 1.0
    with pytest.raises(ValidationError):
        m.criteria.separation = 0.5
    with pytest.raises(ValidationError):
        m.mounts[0].stiffness = 1.0
    with pytest.raises(ValidationError):
        m.frame = m.frame
    assert m.rotor.speed == 720.0 and m.mounts[0].stiffness == 2.5e6


def test_load_records_the_source(tmp_path):
    import hashlib

    path = tmp_path / "beam.toml"
    path.write_bytes(BEAM.encode())
    m = dgvib.load(path)
    assert m.source is not None
    assert m.source.sha256 == hashlib.sha256(BEAM.encode()).hexdigest()
    assert m.source.file == os.fspath(path)


def test_load_missing_file_is_an_input_error(tmp_path):
    with pytest.raises(InputError) as info:
        dgvib.load(tmp_path / "nope.toml")
    assert info.value.file == os.fspath(tmp_path / "nope.toml")


def test_examples_load():
    for path in sorted(CONFIGS.glob("*.toml")):
        m = dgvib.load(path)
        assert m.machine.name
        assert math.isfinite(m.rotor.speed)


@pytest.mark.parametrize(
    "name", sorted(p.name for p in Path(__file__).resolve().parents[1].joinpath("configs").glob("*.toml"))
)
def test_table_lines_agree_with_key_lines(name):
    """The cheap header scan used for check locations gives the same lines as the full locator."""
    from dgvib.io.locate import key_lines, table_lines

    text = (Path(__file__).resolve().parents[1] / "configs" / name).read_text(encoding="utf-8")
    tables = table_lines(text)
    full = key_lines(text)
    assert tables and all(full.get(k) == v for k, v in tables.items())
    assert ("mounts",) in tables and ("mounts", 0) in tables and ("frame",) in tables


@pytest.mark.parametrize(
    ("old", "new", "after", "key"),
    [
        ('name = "right"', 'name = "left"', "", "mounts[1].name"),
        ('name = "line"', 'name = "second order"', "", "excitations[1].name"),
        ('name = "line"', 'name = "rotor 1×"', "", "excitations[1].name"),
    ],
)
def test_names_are_unique(old: str, new: str, after: str, key: str) -> None:
    """Two mounts or two excitations of one name would collapse in reports and waivers."""
    text = edit(BEAM, old, new, after)
    err = load_error(text)
    assert err.code == "E003" and err.key == key
    # The line of the second entry of that name (the first is named in the message).
    assert err.line == [i + 1 for i, line in enumerate(text.splitlines()) if new in line][-1]
    assert "already the name of" in err.message or "rotor unbalance" in err.message


def test_lumped_mass_names_are_unique() -> None:
    doc = tomllib.loads(BEAM)
    doc["frame"]["masses"] = [{"name": "rotor", "x": 1.0, "mass": 100.0}, {"name": "rotor", "x": 2.0, "mass": 50.0}]
    err = load_error(tomli_w.dumps(doc))
    assert err.key == "frame.masses[1].name" and "frame.masses[0]" in err.message
