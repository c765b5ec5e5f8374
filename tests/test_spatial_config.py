"""The spatial model's input keys (issue 14, "Spatial model I"): the config layer only.

Format 1 stays valid: the keys are optional and additive. A file whose every ``[[mounts]]``
entry gives ``y`` is analysed in space; a file without ``y`` anywhere in the vertical plane,
where the keys only the spatial analysis uses are refused. Each rule is checked here for what
it accepts and refuses, each problem at its key and line (lines found by searching the text,
not by trusting dgvib's locator), the raw-value path (a file with a bad value elsewhere) against
the validated one, the JSON Schema against the model, and unit strings against plain numbers.
"""

from __future__ import annotations

import copy
import math
import tomllib
from collections.abc import Callable
from typing import Any

import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dgvib
from conftest import edit
from dgvib import InputError
from dgvib.io.machine import Machine, raw_cross_field
from dgvib.io.schema import machine_schema

jsonschema = pytest.importorskip("jsonschema")

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])

#: A small spatial machine: two mirror pairs, an off-axis mass, every spatial key given once.
SPATIAL = """\
[machine]
name = "spatial beam"

[frame]
stations = [0.0, 4.0, 10.0]
mass_per_length = [5000.0, 4000.0]
bending_stiffness = [5.0e9, 4.0e9]
z = 0.4
roll_inertia_per_length = [300.0]

[[frame.masses]]
name = "generator"
x = 8.0
mass = 1200.0
inertia = 300.0
y = 0.1
z = 0.9
inertia_roll = 200.0
inertia_yaw = 250.0

[[mounts]]
name = "left"
x = 1.0
y = 0.6
z = -0.05
stiffness = 2.5e6
stiffness_lateral = 1.0e6
stiffness_longitudinal = 1.2e6
inclination = 30.0
count = 2
loss_factor = 0.1

[[mounts]]
name = "right"
x = 9.0
y = 0.6
stiffness = 2.5e6
stiffness_lateral = 1.0e6
stiffness_longitudinal = 1.2e6
count = 2

[rotor]
speed = 720.0
x = 9.0
y = 0.0
z = 0.9
rotation = "clockwise"
unbalance = 0.2

[[excitations]]
name = "firing"
order = 4.5
torque = 8000.0

[[excitations]]
name = "free couple"
order = 2
moment = 5000.0
moment_axis = "yaw"
x = 3.0
"""

#: The same set in the vertical plane: no y anywhere, nothing only the spatial analysis uses.
VERTICAL = """\
[machine]
name = "vertical beam"

[frame]
stations = [0.0, 4.0, 10.0]
mass_per_length = [5000.0, 4000.0]
bending_stiffness = [5.0e9, 4.0e9]

[[mounts]]
name = "left"
x = 1.0
stiffness = 2.5e6
count = 2

[[mounts]]
name = "right"
x = 9.0
stiffness = 2.5e6
count = 2

[rotor]
speed = 720.0
x = 9.0
unbalance = 0.2

[[excitations]]
name = "couple"
order = 2
moment = 5000.0
x = 3.0
"""


# ---------------------------------------------------------------- helpers


def line_no(text: str, needle: str, after: str = "") -> int:
    """1-based line of the first line containing ``needle`` at or after the line containing ``after``."""
    lines = text.splitlines()
    begin = next(i for i, s in enumerate(lines) if after in s) if after else 0
    for i in range(begin, len(lines)):
        if needle in lines[i]:
            return i + 1
    raise AssertionError(f"{needle!r} not in text")


def problems(text: str) -> list[tuple[str | None, int | None, str]]:
    """(key, line, message) of every problem dgvib reports for ``text``; [] when it loads."""
    try:
        dgvib.loads(text, file="m.toml")
    except InputError as err:
        return [(e.key, e.line, e.message) for e in (err, *err.others)]
    return []


def only(text: str) -> tuple[str | None, int | None, str]:
    found = problems(text)
    assert len(found) == 1, found
    return found[0]


def schema_accepts(doc: dict[str, Any]) -> bool:
    return not list(VALIDATOR.iter_errors(doc))


VALIDATOR = jsonschema.Draft7Validator(machine_schema())


# ---------------------------------------------------------------- what is accepted


def test_the_spatial_example_loads_and_is_spatial() -> None:
    m = dgvib.loads(SPATIAL)
    assert m.spatial
    left, right = m.mounts
    assert (left.y, left.z, left.inclination, left.count) == (0.6, -0.05, 30.0, 2)
    assert (left.stiffness, left.stiffness_lateral, left.stiffness_longitudinal) == (2.5e6, 1.0e6, 1.2e6)
    assert (right.z, right.inclination) == (0.0, 0.0)  # the defaults: the mount plane, upright
    assert (m.frame.z, m.frame.roll_inertia_per_length) == (0.4, [300.0])
    mass = m.frame.masses[0]
    assert (mass.y, mass.z, mass.inertia, mass.inertia_roll, mass.inertia_yaw) == (0.1, 0.9, 300.0, 200.0, 250.0)
    assert (m.rotor.y, m.rotor.z, m.rotor.rotation) == (0.0, 0.9, "clockwise")
    firing, couple = m.excitations
    assert (firing.torque, firing.x, firing.moment, firing.moment_axis) == (8000.0, None, None, None)
    assert (couple.moment, couple.moment_axis) == (5000.0, "yaw")
    # loads of the vertical plane only: a torque and a yaw couple are the spatial analysis's
    assert not firing.loaded and not couple.loaded
    assert schema_accepts(tomllib.loads(SPATIAL))


def test_a_file_without_y_is_the_vertical_plane_with_the_defaults() -> None:
    m = dgvib.loads(VERTICAL)
    assert not m.spatial
    mount = m.mounts[0]
    assert (mount.y, mount.z, mount.inclination, mount.stiffness_lateral, mount.stiffness_longitudinal) == (
        None,
        0.0,
        0.0,
        None,
        None,
    )
    assert (m.frame.z, m.frame.roll_inertia_per_length) == (0.0, None)
    assert (m.rotor.y, m.rotor.z, m.rotor.rotation) == (None, None, "counterclockwise")
    assert (m.excitations[0].torque, m.excitations[0].moment_axis, m.excitations[0].loaded) == (None, None, True)
    assert schema_accepts(tomllib.loads(VERTICAL))


#: The shipped examples analysed in space (every mount with y); the others stay in the vertical plane.
SPATIAL_EXAMPLES = {"genset-9l-720.toml", "genset-9l-720-inclined.toml", "genset-9l-720-select-spatial.toml"}


def test_the_shipped_examples_are_spatial_exactly_where_meant() -> None:
    from pathlib import Path

    for path in sorted((Path(__file__).resolve().parents[1] / "configs").glob("*.toml")):
        assert dgvib.load(path).spatial == (path.name in SPATIAL_EXAMPLES), path.name


#: Descriptions a vertical-plane file may carry: they change nothing there, and mean what they say.
HARMLESS = {
    "frame z": lambda t: edit(t, "[[mounts]]", "z = 0.4\n\n[[mounts]]"),
    "roll inertia": lambda t: edit(t, "[[mounts]]", 'roll_inertia_per_length = ["0.3 t*m^2/m", 200]\n\n[[mounts]]'),
    "mass y, z, inertias": lambda t: edit(
        t,
        "[[mounts]]",
        '[[frame.masses]]\nname = "g"\nx = 8.0\nmass = 900\ny = 0.2\nz = "1 m"\ninertia_roll = 5\n'
        "inertia_yaw = 6\n\n[[mounts]]",
    ),
    "rotor y, z, rotation": lambda t: edit(
        t, "unbalance = 0.2", 'unbalance = 0.2\ny = 0.1\nz = 1\nrotation = "clockwise"'
    ),
    "pitch axis": lambda t: edit(t, "x = 3.0", 'x = 3.0\nmoment_axis = "pitch"'),
    "mount z and inclination 0": lambda t: edit(t, "count = 2", 'count = 2\nz = "0 mm"\ninclination = 0'),
}


@pytest.mark.parametrize("case", sorted(HARMLESS))
def test_harmless_descriptions_in_the_vertical_plane(case: str) -> None:
    text = HARMLESS[case](VERTICAL)
    assert problems(text) == []
    assert not dgvib.loads(text).spatial
    assert schema_accepts(tomllib.loads(text))


ACCEPTED = {
    "one mount at negative y": lambda t: edit(t, "y = 0.6\nstiffness", "y = -0.6\nstiffness", after='"right"').replace(
        "count = 2\n", "count = 1\n"
    ),
    "one mount at y = 0": lambda t: edit(t, "y = 0.6\nstiffness", "y = 0\nstiffness", after='"right"').replace(
        "count = 2\n", "count = 1\n"
    ),
    "a group left to select without stiffnesses": lambda t: edit(
        t,
        "stiffness = 2.5e6\nstiffness_lateral = 1.0e6\nstiffness_longitudinal = 1.2e6\n",
        'group = "g"\n',
        after='"right"',
    ),
    "a group with stiffness and its lateral ones": lambda t: edit(t, "count = 2", 'count = 2\ngroup = "g"'),
    "torque at an x on the frame": lambda t: edit(t, "torque = 8000.0", 'torque = "8 kN*m"\nx = 2.0'),
    "negative inclination": lambda t: edit(t, "inclination = 30.0", 'inclination = "-0.5 rad"'),
    "roll inertia per section": lambda t: edit(t, "[300.0]", "[300.0, 250.0]"),
    "a pair at y as a unit string": lambda t: edit(t, "y = 0.6", 'y = "600 mm"'),
}


@pytest.mark.parametrize("case", sorted(ACCEPTED))
def test_spatial_variants_are_accepted(case: str) -> None:
    text = ACCEPTED[case](SPATIAL)
    assert problems(text) == []
    assert dgvib.loads(text).spatial
    assert schema_accepts(tomllib.loads(text))


# ---------------------------------------------------------------- what is refused, at its key and line

#: name: (edit of SPATIAL or VERTICAL, key, (needle, after) of its line, words of the message,
#: whether the JSON Schema can refuse it too).
REFUSED: dict[str, tuple[str, Callable[[str], str], str, tuple[str, str], str, bool]] = {
    "mixed y": (
        SPATIAL,
        lambda t: edit(t, "y = 0.6\n", "", after='"right"'),
        "mounts[1].y",
        ('name = "right"', ""),  # the entry's header: the key is not in the file
        "required: the other mounts give y, so the analysis is spatial",
        True,
    ),
    "count 3 with y": (
        SPATIAL,
        lambda t: edit(t, "count = 2", "count = 3"),
        "mounts[0].count",
        ("count = 3", ""),
        "give 1 (one mount at y) or 2",
        True,
    ),
    "pair at y = 0": (
        SPATIAL,
        lambda t: edit(t, "y = 0.6", 'y = "0 mm"'),
        "mounts[0].y",
        ('y = "0 mm"', ""),
        "give count = 1 (one mount on the centre line) or y > 0",
        False,  # a string: the schema checks its shape only
    ),
    "pair at negative y": (
        SPATIAL,
        lambda t: edit(t, "y = 0.6", "y = -0.6"),
        "mounts[0].y",
        ("y = -0.6", ""),
        "so give y > 0, or count = 1",
        True,
    ),
    "spatial without lateral stiffness": (
        SPATIAL,
        lambda t: edit(t, "stiffness_lateral = 1.0e6\n", "", after='"right"'),
        "mounts[1].stiffness_lateral",
        ('name = "right"', ""),  # the line above the entry's header...
        "required key is missing: the analysis is spatial",
        True,
    ),
    "spatial group with stiffness, without longitudinal": (
        SPATIAL,
        lambda t: edit(t, "stiffness_longitudinal = 1.2e6\n", 'group = "g"\n'),
        "mounts[0].stiffness_longitudinal",
        ('name = "left"', ""),
        "required key is missing: the analysis is spatial",
        True,
    ),
    "inclination 90": (
        SPATIAL,
        lambda t: edit(t, "inclination = 30.0", "inclination = 90"),
        "mounts[0].inclination",
        ("inclination = 90", ""),
        "less than 90",
        True,
    ),
    "inclination -100 deg": (
        SPATIAL,
        lambda t: edit(t, "inclination = 30.0", 'inclination = "-100 deg"'),
        "mounts[0].inclination",
        ("inclination = ", ""),
        "greater than -90",
        False,
    ),
    "inclination a bare string": (
        SPATIAL,
        lambda t: edit(t, "inclination = 30.0", 'inclination = "30"'),
        "mounts[0].inclination",
        ("inclination = ", ""),
        "is not an angle",
        True,
    ),
    "zero lateral stiffness": (
        SPATIAL,
        lambda t: edit(t, "stiffness_lateral = 1.0e6", "stiffness_lateral = 0"),
        "mounts[0].stiffness_lateral",
        ("stiffness_lateral = 0", ""),
        "greater than 0",
        True,
    ),
    "vertical with lateral stiffness": (
        VERTICAL,
        lambda t: edit(t, "count = 2", "count = 2\nstiffness_lateral = 1e6"),
        "mounts[0].stiffness_lateral",
        ("stiffness_lateral", ""),
        "only used in the spatial analysis: give every mount a y",
        True,
    ),
    "vertical with longitudinal stiffness": (
        VERTICAL,
        lambda t: edit(t, "count = 2", 'count = 2\nstiffness_longitudinal = "1 kN/mm"', after='"right"'),
        "mounts[1].stiffness_longitudinal",
        ("stiffness_longitudinal", ""),
        "only used in the spatial analysis: give every mount a y",
        True,
    ),
    "vertical with mount z": (
        VERTICAL,
        lambda t: edit(t, "count = 2", "count = 2\nz = 0.1"),
        "mounts[0].z",
        ("z = 0.1", ""),
        "z = 0.1 m is only used in the spatial analysis",
        True,
    ),
    "vertical with inclination": (
        VERTICAL,
        lambda t: edit(t, "count = 2", "count = 2\ninclination = 10"),
        "mounts[0].inclination",
        ("inclination = 10", ""),
        "inclination = 10 deg is only used in the spatial analysis",
        True,
    ),
    "vertical with a torque": (
        VERTICAL,
        lambda t: t + '\n[[excitations]]\nname = "firing"\norder = 4.5\ntorque = 8000.0\n',
        "excitations[1].torque",
        ("torque = 8000.0", ""),
        "a torque (a roll moment) is only used in the spatial analysis: give every mount a y",
        True,
    ),
    "vertical with a yaw couple": (
        VERTICAL,
        lambda t: edit(t, "x = 3.0", 'x = 3.0\nmoment_axis = "yaw"'),
        "excitations[0].moment_axis",
        ("moment_axis", ""),
        "a yaw couple is only used in the spatial analysis",
        True,
    ),
    "torque and moment": (
        SPATIAL,
        lambda t: edit(t, "moment = 5000.0", "moment = 5000.0\ntorque = 10.0"),
        "excitations[1].torque",
        ("torque = 10.0", ""),
        "give either moment or torque, not both",
        True,
    ),
    "force and torque": (
        SPATIAL,
        lambda t: edit(t, "torque = 8000.0", "torque = 8000.0\nforce = 10.0\nx = 2.0"),
        "excitations[0].torque",
        ("torque = 8000.0", ""),
        "give either force or torque, not both",
        True,
    ),
    "force, moment and torque": (
        SPATIAL,
        lambda t: edit(t, "torque = 8000.0", "torque = 8000.0\nforce = 10.0\nmoment = 5.0\nx = 2.0"),
        "excitations[0].torque",
        ("torque = 8000.0", ""),
        "give one of force, moment or torque",
        True,
    ),
    "moment_axis without moment": (
        SPATIAL,
        lambda t: edit(t, "torque = 8000.0", 'torque = 8000.0\nmoment_axis = "pitch"'),
        "excitations[0].moment_axis",
        ("moment_axis", ""),
        "only used with moment",
        True,
    ),
    "torque at an x off the frame": (
        SPATIAL,
        lambda t: edit(t, "torque = 8000.0", "torque = 8000.0\nx = 12.0"),
        "excitations[0].x",
        ("x = 12.0", ""),
        "outside the frame",
        False,
    ),
    "unknown moment_axis": (
        SPATIAL,
        lambda t: edit(t, 'moment_axis = "yaw"', 'moment_axis = "roll"'),
        "excitations[1].moment_axis",
        ("moment_axis", ""),
        "'pitch' or 'yaw'",
        True,
    ),
    "unknown rotation": (
        SPATIAL,
        lambda t: edit(t, 'rotation = "clockwise"', 'rotation = "cw"'),
        "rotor.rotation",
        ("rotation", ""),
        "'counterclockwise' or 'clockwise'",
        True,
    ),
    "two roll inertias for three sections": (
        SPATIAL,
        lambda t: (
            edit(t, "stations = [0.0, 4.0, 10.0]", "stations = [0.0, 4.0, 7.0, 10.0]")
            .replace("[5000.0, 4000.0]", "[5000.0, 4000.0, 4000.0]")
            .replace("[5.0e9, 4.0e9]", "[5.0e9, 4.0e9, 4.0e9]")
            .replace("[300.0]", "[300.0, 200.0]")
        ),
        "frame.roll_inertia_per_length",
        ("roll_inertia_per_length", ""),
        "expected 1 (for every section) or 3",
        False,
    ),
    "negative roll inertia": (
        SPATIAL,
        lambda t: edit(t, "[300.0]", "[-1.0]"),
        "frame.roll_inertia_per_length[0]",
        ("roll_inertia_per_length", ""),
        "greater than or equal to 0",
        True,
    ),
    "negative roll inertia of a mass": (
        SPATIAL,
        lambda t: edit(t, "inertia_roll = 200.0", "inertia_roll = -200.0"),
        "frame.masses[0].inertia_roll",
        ("inertia_roll", ""),
        "greater than or equal to 0",
        True,
    ),
    "mass y in kg": (
        SPATIAL,
        lambda t: edit(t, "y = 0.1", 'y = "0.1 kg"'),
        "frame.masses[0].y",
        ('y = "0.1 kg"', ""),
        "expected a quantity in m",
        False,
    ),
}


def _refused(case: str) -> tuple[str, str, int, str]:
    base, change, key, (needle, after), words, _ = REFUSED[case]
    text = change(base)
    line = line_no(text, needle, after)
    if needle.startswith("name = "):
        line -= 1  # the [[mounts]] header above the name
    return text, key, line, words


@pytest.mark.parametrize("case", sorted(REFUSED))
def test_each_rule_refuses_at_its_key_and_line(case: str) -> None:
    text, key, line, words = _refused(case)
    found = only(text)
    assert found[:2] == (key, line), found
    assert words in found[2], found


@pytest.mark.parametrize("case", sorted(c for c in REFUSED if REFUSED[c][5]))
def test_the_schema_refuses_what_it_can_express(case: str) -> None:
    text, *_ = _refused(case)
    assert not schema_accepts(tomllib.loads(text)), case


def test_mixed_y_names_every_mount_without_y() -> None:
    text = SPATIAL.replace("y = 0.6\n", "", 1).replace("y = 0.6\n", "", 1)
    text = text + '\n[[mounts]]\nname = "third"\nx = 5.0\ny = 0.7\nstiffness = 1e6\n'
    found = problems(text)
    keys = [k for k, _, _ in found]
    assert keys == ["mounts[0].y", "mounts[1].y"], found
    assert all("the other mounts give y" in m for _, _, m in found)


def test_every_spatial_problem_of_a_file_at_once() -> None:
    """Missing stiffnesses of two mounts and a torque beside a moment: one run, each at its key."""
    text = SPATIAL.replace("stiffness_lateral = 1.0e6\n", "")
    text = edit(text, "moment = 5000.0", "moment = 5000.0\ntorque = 10.0")
    keys = sorted(k or "" for k, _, _ in problems(text))
    assert keys == ["excitations[1].torque", "mounts[0].stiffness_lateral", "mounts[1].stiffness_lateral"]


# ---------------------------------------------------------------- raw path == validated path


def _bad_elsewhere(text: str) -> str:
    """The same file with a bad value in a table no spatial rule looks at."""
    return edit(text, "speed = 720.0", "speed = -1")


@pytest.mark.parametrize("case", sorted(REFUSED))
def test_a_bad_value_elsewhere_still_reports_the_rule(case: str) -> None:
    """The model's validator does not run beside an invalid key: the raw path judges the same rule,
    with the same key, line and message."""
    text, *_ = _refused(case)
    alone = problems(text)
    beside = problems(_bad_elsewhere(text))
    assert ("rotor.speed", line_no(text, "speed = "), "must be greater than or equal to 1, got -1") in beside
    assert sorted(p for p in beside if p[0] != "rotor.speed") == sorted(alone), (alone, beside)


def test_raw_rules_find_nothing_in_the_good_files() -> None:
    for text in (
        SPATIAL,
        VERTICAL,
        *(f(VERTICAL) for f in HARMLESS.values()),
        *(f(SPATIAL) for f in ACCEPTED.values()),
    ):
        assert raw_cross_field(tomllib.loads(text)) == []


def test_a_mount_that_is_not_a_table_decides_nothing() -> None:
    """An entry of the wrong type is its own error; it neither makes the file mixed nor spatial."""
    doc = tomllib.loads(SPATIAL)
    doc["mounts"].append("third")
    assert raw_cross_field(doc) == []
    doc = tomllib.loads(VERTICAL)
    doc["mounts"].insert(0, 7)
    assert raw_cross_field(doc) == []


# ---------------------------------------------------------------- units, invariance


def _spatial_doc(y: float, z: float, k_lat: float, theta: float, roll: float, torque: float) -> dict[str, Any]:
    doc = tomllib.loads(SPATIAL)
    for m in doc["mounts"]:
        m.update(y=y, z=z, stiffness_lateral=k_lat, inclination=theta)
    doc["frame"]["roll_inertia_per_length"] = [roll]
    doc["frame"]["masses"][0].update(y=-y, z=z + 1.0)
    doc["rotor"].update(y=y / 2, z=z)
    doc["excitations"][0]["torque"] = torque
    return doc


def _with_units(doc: dict[str, Any]) -> dict[str, Any]:
    out = copy.deepcopy(doc)
    for m in out["mounts"]:
        m["y"] = f"{m['y'] * 1000!r} mm"
        m["z"] = f"{m['z'] * 100!r} cm"
        m["stiffness_lateral"] = f"{m['stiffness_lateral'] / 1e6!r} kN/mm"
        m["inclination"] = f"{math.radians(m['inclination'])!r} rad"
    out["frame"]["roll_inertia_per_length"] = [f"{out['frame']['roll_inertia_per_length'][0] / 1000!r} t*m^2/m"]
    mass = out["frame"]["masses"][0]
    mass.update(y=f"{mass['y'] * 1000!r} mm", z=f"{mass['z'] * 1000!r} mm")
    out["rotor"].update(y=f"{out['rotor']['y'] * 1000!r} mm", z=f"{out['rotor']['z'] * 1000!r} mm")
    out["excitations"][0]["torque"] = f"{out['excitations'][0]['torque'] / 1000!r} kN*m"
    return out


def _flat(value: Any) -> list[Any]:
    if isinstance(value, dict):
        return [v for k in sorted(value) for v in _flat(value[k])]
    if isinstance(value, (list, tuple)):
        return [v for item in value for v in _flat(item)]
    return [value]


@SETTINGS
@given(
    y=st.floats(0.05, 3.0),
    z=st.floats(-0.5, 0.5),
    k_lat=st.floats(1e5, 1e8),
    theta=st.floats(-60.0, 60.0),
    roll=st.floats(0.0, 1e4),
    torque=st.floats(1.0, 1e6),
)
def test_unit_strings_give_the_same_stored_values(
    y: float, z: float, k_lat: float, theta: float, roll: float, torque: float
) -> None:
    plain = _spatial_doc(y, z, k_lat, theta, roll, torque)
    a = Machine.model_validate(plain).model_dump()
    b = Machine.model_validate(_with_units(plain)).model_dump()
    for u, v in zip(_flat(a), _flat(b), strict=True):
        if isinstance(u, float):
            assert v == pytest.approx(u, rel=1e-12, abs=1e-12)
        else:
            assert u == v
    assert Machine.model_validate(plain).mounts[0].y == pytest.approx(y)
    assert schema_accepts(plain) and schema_accepts(_with_units(plain))


# A random file in the space the spatial rules judge: per mount which keys it gives (with plain
# numbers), per excitation which load; an oracle written from the README's rules says whether it
# is valid and where each problem lies.

MOUNT_KEYS = st.fixed_dictionaries(
    {},
    optional={
        "y": st.sampled_from([0.6, -0.6, 0.0]),
        "z": st.sampled_from([0.0, -0.1]),
        "inclination": st.sampled_from([0.0, 25.0]),
        "stiffness_lateral": st.just(1e6),
        "stiffness_longitudinal": st.just(1e6),
        "group": st.just("g"),
    },
)
MOUNTS = st.lists(st.tuples(MOUNT_KEYS, st.sampled_from([1, 2, 3]), st.booleans()), min_size=2, max_size=4)
EXCITATIONS = st.lists(
    st.tuples(
        st.sets(st.sampled_from(["force", "moment", "torque"]), max_size=2),
        st.sampled_from([None, "pitch", "yaw"]),
    ),
    max_size=3,
)


def _random_doc(
    mounts: list[tuple[dict[str, Any], int, bool]], excitations: list[tuple[set[str], str | None]]
) -> dict[str, Any]:
    doc = tomllib.loads(VERTICAL)
    doc["mounts"] = []
    for i, (keys, count, stiff) in enumerate(mounts):
        entry = {"name": f"m{i}", "x": 1.0 + 8.0 * (i % 2), "count": count, **keys}
        if stiff:
            entry["stiffness"] = 2.5e6
        doc["mounts"].append(entry)
    doc["excitations"] = []
    for j, (loads, axis) in enumerate(excitations):
        entry: dict[str, Any] = {"name": f"e{j}", "order": 2.0 + j}
        entry.update({load: 100.0 for load in loads})
        if loads & {"force", "moment"}:
            entry["x"] = 3.0
        if axis is not None:
            entry["moment_axis"] = axis
        doc["excitations"].append(entry)
    return doc


def _oracle(doc: dict[str, Any]) -> set[str]:
    """The keys of every problem, from the rules as the README states them."""
    out: set[str] = set()
    mounts = doc["mounts"]
    with_y = [m for m in mounts if "y" in m]
    spatial = len(with_y) == len(mounts)
    for i, m in enumerate(mounts):
        at = f"mounts[{i}]"
        if "stiffness" not in m and "group" not in m:
            out.add(f"{at}.stiffness")
        if "y" in m and m["count"] > 2:
            out.add(f"{at}.count")
        elif "y" in m and m["count"] == 2 and not m["y"] > 0:
            out.add(f"{at}.y")
        if with_y and not spatial and "y" not in m:
            out.add(f"{at}.y")
        if spatial and ("stiffness" in m or "group" not in m):
            out |= {f"{at}.{k}" for k in ("stiffness_lateral", "stiffness_longitudinal") if k not in m}
        if not with_y:
            out |= {f"{at}.{k}" for k in ("stiffness_lateral", "stiffness_longitudinal") if k in m}
            out |= {f"{at}.{k}" for k in ("z", "inclination") if m.get(k, 0.0) != 0.0}
    for j, e in enumerate(doc["excitations"]):
        at = f"excitations[{j}]"
        loads = [k for k in ("force", "moment", "torque") if k in e]
        if len(loads) == 2:
            out.add(f"{at}.{loads[1]}")
        if "moment_axis" in e and "moment" not in e:
            out.add(f"{at}.moment_axis")
        if not with_y and "torque" in e:
            out.add(f"{at}.torque")
        if not with_y and e.get("moment_axis") == "yaw":
            out.add(f"{at}.moment_axis")
    return out


@SETTINGS
@given(mounts=MOUNTS, excitations=EXCITATIONS)
def test_rules_agree_with_the_oracle_the_schema_and_the_raw_path(
    mounts: list[tuple[dict[str, Any], int, bool]], excitations: list[tuple[set[str], str | None]]
) -> None:
    doc = _random_doc(mounts, excitations)
    text = tomli_w.dumps(doc)
    found = problems(text)
    expected = _oracle(doc)
    assert {k for k, _, _ in found} == expected, found
    # every problem at a line of its own entry (the key's, or the entry's header)
    assert all(line is not None for _, line, _ in found)
    # the JSON Schema mirrors every rule here (plain numbers, x given with force and moment)
    assert schema_accepts(doc) == (not expected), (expected, [e.message for e in VALIDATOR.iter_errors(doc)])
    # the raw path judges the same, beside a bad value elsewhere
    beside = copy.deepcopy(doc)
    beside["rotor"]["speed"] = -1.0
    again = problems(tomli_w.dumps(beside))
    assert sorted(p for p in again if p[0] != "rotor.speed") == sorted(found)
    if not expected:
        assert dgvib.loads(text).spatial == all("y" in m for m in doc["mounts"])


@SETTINGS
@given(mounts=MOUNTS, excitations=EXCITATIONS)
def test_mirroring_single_mounts_changes_no_verdict(
    mounts: list[tuple[dict[str, Any], int, bool]], excitations: list[tuple[set[str], str | None]]
) -> None:
    """y → −y for the count = 1 entries (the set seen in a mirror): the same problems, at the same keys."""
    doc = _random_doc(mounts, excitations)
    mirrored = copy.deepcopy(doc)
    for m in mirrored["mounts"]:
        if m["count"] == 1 and "y" in m:
            m["y"] = -m["y"]
    keys = {k for k, _, _ in problems(tomli_w.dumps(doc))}
    assert {k for k, _, _ in problems(tomli_w.dumps(mirrored))} == keys


def test_the_vertical_plane_test_file_is_the_example_without_its_keys_in_space() -> None:
    """tests/data/genset-9l-720-plane.toml, on which the vertical-plane tests run, cannot drift from the example."""
    import tomllib

    from conftest import CONFIGS, PLANE_NINE, vertical_plane

    example = tomllib.loads((CONFIGS / "genset-9l-720.toml").read_text(encoding="utf-8"))
    assert tomllib.loads(PLANE_NINE.read_text(encoding="utf-8")) == vertical_plane(example)
    assert not dgvib.load(PLANE_NINE).spatial
