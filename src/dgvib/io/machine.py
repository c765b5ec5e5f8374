"""The machine description, format 1, as a validated model.

One source of truth: this model validates TOML files and notebooks' input
alike. Quantities are stored as floats in the unit the format documents: SI
(m, kg, N/m, N·m², Hz), except shaft speeds in rpm, balance grades in mm/s and
mount inclinations in degrees, which the model layer converts where it builds the model.
Unknown keys are errors, so a typo is never silently ignored.

Axes: x along the frame, y lateral (positive to port), z vertical (up), right-handed.
A file whose every ``[[mounts]]`` entry gives ``y`` is analysed in space
(:attr:`Machine.spatial`); without ``y`` anywhere, in the vertical plane, and the keys
only the spatial analysis uses are refused there (:func:`spatial_problems`).
"""

from __future__ import annotations

import bisect
import datetime as dt
import difflib
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Annotated, Any, ClassVar, Literal

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    PlainSerializer,
    PlainValidator,
    PrivateAttr,
    StrictBool,
    StrictStr,
    WithJsonSchema,
    model_validator,
)
from pydantic_core import PydanticCustomError, PydanticKnownError

from dgvib.io.units import KINDS, convert
from dgvib.physics.criteria import DEFAULT_ISOLATION_RATIO, DEFAULT_LEVEL_DIFFERENCE, DEFAULT_SEPARATION, RULES_BY_CODE

#: Name of the rotor-unbalance excitation (1× shaft speed) in checks and messages.
ROTOR = "rotor 1×"

#: Longest array accepted (stations, sections, mounts, masses): far above any
#: real frame, low enough that a runaway generated file is refused quickly.
MAX_ITEMS = 10_000
#: Most [[mounts]] entries: a set stands on a few dozen; the analysis grows with their square
#: (1,000 take about a second and 170 MB).
MAX_MOUNTS = 1000
#: Most [[excitations]]: every half order of a 20-cylinder four-stroke and the grid's fit; a
#: sweep's peak search grows with their square (32 take under 2 s; plot and report some 5 s).
MAX_EXCITATIONS = 32


@dataclass(frozen=True)
class Source:
    """Where a description came from: the file as named, its SHA-256, and its text.

    ``lines`` (key path -> line) is worked out from the text when first asked for:
    most files are checked without ever needing it.
    """

    file: str
    sha256: str
    text: str = field(default="", compare=False, repr=False)

    @cached_property
    def lines(self) -> dict[tuple[str | int, ...], int]:
        """Line of each table, key and array element (see :func:`dgvib.io.locate.key_lines`)."""
        from dgvib.io.locate import key_lines

        return key_lines(self.text)

    @cached_property
    def tables(self) -> dict[tuple[str | int, ...], int]:
        """Line of each table header only: cheap, for locating check results."""
        from dgvib.io.locate import table_lines

        return table_lines(self.text)


class KeyedError(ValueError):
    """A cross-field error that belongs to a key below the model it is raised in.

    ``others``: further cross-field errors found in the same pass, so that a file
    with two duplicate names and a mount off the frame hears of all three at once.
    """

    def __init__(self, key: tuple[str | int, ...], message: str, others: tuple[KeyedError, ...] = ()) -> None:
        super().__init__(message)
        self.key = key
        self.message = message
        self.others = others


Key = tuple[str | int, ...]


@dataclass(frozen=True)
class Layout:
    """What the cross-field rules look at, read from validated values or from raw ones.

    ``None`` marks a value that does not read (its own error is reported); a rule that
    needs it is not judged, so a bad value never causes a second, misleading problem.
    """

    span: tuple[float, float] | None
    names: list[tuple[str, Key, list[str | None]]]
    placed: list[tuple[Key, float | None]]
    mount_x: list[float | None]
    mount_groups: list[str | None] | None
    waiver_excitations: list[str | None]
    choices: list[tuple[str | None, Sequence[Sequence[float | None]] | None]]

    @property
    def slack(self) -> float:
        """How far outside the frame a position may lie and still count as on it (round-off). [m]"""
        return 0.0 if self.span is None else 1e-9 * (self.span[1] - self.span[0])


def _case_name_problems(layout: Layout, excitations: list[str | None]) -> list[tuple[Key, str]]:
    """A load case's name is what its checks are "against" (as an excitation's name is, which waivers
    match): none may be an excitation's, the rotor's or "gravity", nor differ from another only in case or
    spaces."""
    cases = next((names for table, _, names in layout.names if table == "load_cases"), [])
    taken = {n for n in excitations if n is not None} | {ROTOR, "gravity"}
    out: list[tuple[Key, str]] = []
    folded: dict[str, int] = {}
    for j, name in enumerate(cases):
        if name is None:
            continue
        key: Key = ("load_cases", j, "name")
        if name != name.strip():
            out.append((key, "has spaces at its start or end"))
        elif name in taken:
            out.append(
                (key, f"{name!r} is an excitation's name or dgvib's own ('gravity', the rotor's): choose another")
            )
        first = folded.setdefault(name.strip().casefold(), j)
        if first != j and cases[first] != name:
            out.append((key, f"differs from load_cases[{first}].name only in case or spaces"))
    return out


def cross_field_problems(layout: Layout) -> list[tuple[Key, str]]:
    """(key path, message) of every broken cross-field rule: positions on the frame, names
    unique, waivers naming an excitation, [[select.group]] consistent, pitch restrained."""
    out = [(key, message) for key, x in layout.placed if (message := _off_frame(layout, x))]
    for table, path, names in layout.names:
        first: dict[str, int] = {}
        for i, name in enumerate(names):
            if name is None:
                continue
            if table == "excitations" and name == ROTOR:
                out.append(
                    ((*path, i, "name"), f"{name!r} is the name dgvib gives the rotor unbalance; choose another")
                )
            elif name in first:
                message = f"{name!r} is already the name of {table}[{first[name]}]; names must be unique"
                out.append(((*path, i, "name"), message))
            first.setdefault(name, i)
    excitations = next(names for table, _, names in layout.names if table == "excitations")
    out += _case_name_problems(layout, excitations)
    if None not in excitations:
        known = {n for n in excitations if n is not None} | {ROTOR}
        for i, wanted in enumerate(layout.waiver_excitations):
            if wanted is not None and wanted not in known:
                message = f"no excitation named {wanted!r}; names are {', '.join(sorted(known))}"
                out.append((("waivers", i, "excitation"), message))
    out += _group_problems(layout)
    xs = [x for x in layout.mount_x if x is not None]
    if layout.span is not None and xs and len(xs) == len(layout.mount_x) and max(xs) - min(xs) <= layout.slack:
        message = (
            f"all mounts stand at x = {xs[0]:g} m, so nothing restrains pitch; place mounts at two or more positions"
        )
        out.append((("mounts",), message))
    return out


def _off_frame(layout: Layout, x: float | None) -> str | None:
    """The message for a position off the frame; None when on it or not known."""
    if x is None or layout.span is None:
        return None
    lo, hi = layout.span
    if lo - layout.slack <= x <= hi + layout.slack:
        return None
    return f"x = {x:g} m is outside the frame, which spans {lo:g} m to {hi:g} m"


def _group_problems(layout: Layout) -> list[tuple[Key, str]]:
    """Each [[select.group]] names a mount group once, with one on-frame x per entry in every option."""
    out: list[tuple[Key, str]] = []
    sizes: dict[str, int] | None = None
    if layout.mount_groups is not None:
        sizes = {}
        for g in layout.mount_groups:
            if g is not None:
                sizes[g] = sizes.get(g, 0) + 1
    seen: set[str] = set()
    for j, (name, options) in enumerate(layout.choices):
        where: Key = ("select", "group", j)
        if name is None:
            continue
        if name in seen:
            out.append(((*where, "name"), f"group {name!r} appears twice in [[select.group]]"))
            continue
        seen.add(name)
        if sizes is None:
            continue
        if name not in sizes:
            known = ", ".join(sorted(sizes)) or "none"
            out.append(((*where, "name"), f"no [[mounts]] entry has group = {name!r}; groups are {known}"))
            continue
        for k, option in enumerate(options or []):
            if len(option) != sizes[name]:
                message = f"has {len(option)} positions; group {name!r} has {sizes[name]} [[mounts]] entries"
                out.append(((*where, "x_options", k), message))
            out += [((*where, "x_options", k), m) for x in option if (m := _off_frame(layout, x))]
    return out


# --- rules within one table, judged on validated values or on raw ones -------------------------
# A table's own "after" validator does not run while one of its keys is invalid; the
# loader judges the same rules on the raw values then (raw_cross_field), so one run
# reports every problem. Each takes what decides it: values, or which keys are given.


def _raise_all(problems: list[tuple[Key, str]]) -> None:
    if problems:
        (key, message), *rest = problems
        raise KeyedError(key, message, tuple(KeyedError(k, m) for k, m in rest))


def frame_problems(
    stations: Sequence[float | None],
    mass_values: int | None,
    ej_values: int | None,
    roll_values: int | None = None,
    lateral_values: int | None = None,
    torsion_values: int | None = None,
) -> list[tuple[Key, str]]:
    """Stations strictly increasing; one mass per length and one E·J (vertical, lateral, torsional
    when given) per section; one roll inertia per length per section, or one for all."""
    out: list[tuple[Key, str]] = []
    for i in range(1, len(stations)):
        a, b = stations[i - 1], stations[i]
        if a is not None and b is not None and not b > a:
            out.append((("stations", i), f"stations must be strictly increasing: {b:g} m follows {a:g} m"))
    sections = len(stations) - 1
    per_section = (
        ("mass_per_length", mass_values),
        ("bending_stiffness", ej_values),
        ("lateral_bending_stiffness", lateral_values),
        ("torsional_stiffness", torsion_values),
    )
    for key, n in per_section:
        if n is not None and sections >= 1 and n != sections:
            message = f"has {n} values; expected {sections}, one per section between the {sections + 1} stations"
            out.append(((key,), message))
    if roll_values is not None and sections >= 1 and roll_values not in (1, sections):
        message = f"has {roll_values} values; expected 1 (for every section) or {sections}, one per section"
        if sections == 1:
            message = f"has {roll_values} values; expected 1 (the frame has one section)"
        out.append((("roll_inertia_per_length",), message))
    return out


def mount_problems(
    has_stiffness: bool, has_group: bool, has_y: bool = False, y: float | None = None, count: int | None = 1
) -> list[tuple[Key, str]]:
    """A stiffness, or a group whose type `dgvib select` chooses; with y, one mount at y or a
    mirror pair at ±y (``y``, ``count``: None when not known)."""
    out: list[tuple[Key, str]] = []
    if not (has_stiffness or has_group):
        message = "required key is missing (or give a group to choose the type with `dgvib select`)"
        out.append((("stiffness",), message))
    if has_y and count is not None and count > 2:
        message = (
            f"count = {count} with y: give 1 (one mount at y) or 2 (a mirror pair at +y and −y), "
            "and further mounts entries of their own"
        )
        out.append((("count",), message))
    elif count == 2 and y is not None and not y > 0:
        if y == 0:
            message = "a pair at y = 0 stands in one place: give count = 1 (one mount on the centre line) or y > 0"
        else:
            message = (
                f"y = {y:g} m with count = 2: the pair stands at +y and −y, so give y > 0, "
                f"or count = 1 for one mount at y = {y:g} m"
            )
        out.append((("y",), message))
    return out


def rotor_problems(has_unbalance: bool, has_mass: bool, has_grade: bool) -> list[tuple[Key, str]]:
    """The unbalance as U, or as the rotor's mass with a balance grade: one form."""
    graded = has_mass or has_grade
    if has_unbalance and graded:
        return [(("unbalance",), "give either unbalance, or mass and balance_grade, not both")]
    if not has_unbalance and not graded:
        return [(("unbalance",), "missing: give unbalance (kg·m), or mass (kg) and balance_grade (mm/s)")]
    if graded and not has_mass:
        return [(("mass",), "missing: balance_grade needs the rotor mass")]
    return []


#: The loads an [[excitations]] entry may carry, at most one.
LOADS = ("force", "moment", "torque")
#: The keys of an [[excitations]] entry its rules look at (given or not).
EXCITATION_KEYS = ("order", "frequency", *LOADS, "moment_axis", "x")


def excitation_problems(given: set[str]) -> list[tuple[Key, str]]:
    """Exactly one of order and frequency; at most one of force, moment and torque; x with a force
    or moment (a torque acts about the shaft axis: x optional); moment_axis only with a moment."""
    out: list[tuple[Key, str]] = []
    if ("order" in given) == ("frequency" in given):
        out.append((("order",), "give exactly one of order or frequency"))
    loaded = [k for k in LOADS if k in given]
    if len(loaded) == 2:
        message = f"give either {loaded[0]} or {loaded[1]}, not both (use two [[excitations]])"
        out.append(((loaded[1],), message))
    elif len(loaded) == 3:
        out.append((("torque",), "give one of force, moment or torque (use one [[excitations]] entry each)"))
    placed = [k for k in loaded if k != "torque"]
    if placed and "x" not in given:
        out.append((("x",), f"missing: where the {placed[0]} acts"))
    if "x" in given and not loaded:
        out.append((("x",), "x is only used with force, moment or torque"))
    if "moment_axis" in given and "moment" not in given:
        out.append((("moment_axis",), "moment_axis is only used with moment: the axis of the couple"))
    return out


def waiver_problems(code: str | None, reason: str | None) -> list[tuple[Key, str]]:
    """A known check code, and a reason that says something."""
    out: list[tuple[Key, str]] = []
    if code is not None and code not in RULES_BY_CODE:
        hint = difflib.get_close_matches(code, list(RULES_BY_CODE), n=1, cutoff=0.5)
        extra = f" (did you mean '{hint[0]}'?)" if hint else f"; codes are {', '.join(RULES_BY_CODE)}"
        out.append((("code",), f"unknown check code '{code}'{extra}"))
    if reason is not None and not reason.strip():
        out.append((("reason",), "must say why the failure is acceptable"))
    return out


# --- the spatial analysis: every mount gives y, or none does ---------------------------------

#: Why a key is refused in a file analysed in the vertical plane (no mount gives y).
SPATIAL_ONLY = "only used in the spatial analysis: give every mount a y"
#: The keys of a [[mounts]] entry the spatial rules look at (given or not).
SPATIAL_MOUNT_KEYS = (
    "y",
    "stiffness",
    "group",
    "stiffness_lateral",
    "stiffness_longitudinal",
    "static_stiffness",
    "rated_load",
    "max_deflection",
    "max_load",
    "clearance",
    "tension_allowed",
)
#: The keys of ``[machine]`` that only the load cases in space use (issue 16).
SHIP_KEYS = ("service", "short_circuit_factor", "ship_length")
#: The keys of a ``[[load_cases]]`` entry, and those that make it a peak case (judged against max_load).
LOAD_CASE_KEYS = (
    "name",
    "heel",
    "trim",
    "roll",
    "roll_period",
    "roll_axis_z",
    "pitch",
    "pitch_period",
    "pitch_axis_x",
    "pitch_axis_z",
    "acceleration_vertical",
    "acceleration_transverse",
    "acceleration_longitudinal",
    "torque",
)


@dataclass(frozen=True)
class Spatial:
    """What the spatial rules look at, read from validated values or from raw ones.

    ``mounts``: per [[mounts]] entry, the keys of :data:`SPATIAL_MOUNT_KEYS` it gives and its
    z and inclination (None when they do not read); None for an entry that is not a table.
    ``excitations``: per entry, whether it gives a torque, and its moment_axis (None when not
    given or not a string).
    """

    mounts: list[tuple[frozenset[str], float | None, float | None] | None]
    excitations: list[tuple[bool, str | None]]
    #: The keys of :data:`ELASTIC_FRAME_KEYS` the file gives (in [frame] or [model]; a mode count other than "auto").
    frame_keys: frozenset[str] = frozenset()
    #: The keys of :data:`SHIP_KEYS` and ``power`` that ``[machine]`` gives.
    machine_keys: frozenset[str] = frozenset()
    #: Per ``[[load_cases]]`` entry the keys it gives and its torque (None: not a table); None: no load_cases key.
    load_cases: list[tuple[frozenset[str], object] | None] | None = None


#: The keys of the frame's lateral bending and torsion (issue 15), each with its table.
ELASTIC_FRAME_KEYS = {
    "lateral_bending_stiffness": "frame",
    "torsional_stiffness": "frame",
    "roll_inertia_per_length": "frame",
    "lateral_modes": "model",
    "torsion_modes": "model",
}


def load_case_problems(view: Spatial, spatial: bool) -> list[tuple[Key, str]]:
    """Load cases belong to the spatial statics (a heel needs the mounts' lateral stiffness); a case gives a
    load; a torque case needs ``[machine] power`` (and the short-circuit one its factor); a period or an axis
    needs its angle."""
    if not spatial:
        plane: list[tuple[Key, str]] = [(("machine", k), SPATIAL_ONLY) for k in SHIP_KEYS if k in view.machine_keys]
        return plane + ([(("load_cases",), SPATIAL_ONLY)] if view.load_cases is not None else [])
    given = [m[0] for m in view.mounts if m is not None]
    # An entry in a group gets its static stiffness from the catalogue in `dgvib select`.
    if any("static_stiffness" not in keys and "group" not in keys for keys in given):
        needs = "needs static_stiffness on every mount: the load cases are solved on the static equilibrium"
        refused: list[tuple[Key, str]] = [(("machine", k), needs) for k in SHIP_KEYS if k in view.machine_keys]
        return refused + ([(("load_cases",), needs)] if view.load_cases is not None else [])
    out: list[tuple[Key, str]] = []
    if "short_circuit_factor" in view.machine_keys and "power" not in view.machine_keys:
        message = "needs [machine] power: the short-circuit torque is this factor × the rated torque P/ω"
        out.append((("machine", "short_circuit_factor"), message))
    if view.load_cases is not None:
        own = "used only by the default load cases, and this file gives its own [[load_cases]]"
        out += [(("machine", k), own) for k in ("service", "ship_length") if k in view.machine_keys]
        short = any(case is not None and case[1] == "short_circuit" for case in view.load_cases)
        if "short_circuit_factor" in view.machine_keys and not short:
            message = 'no [[load_cases]] entry has torque = "short_circuit": the factor would go unused'
            out.append((("machine", "short_circuit_factor"), message))
    for j, case in enumerate(view.load_cases or []):
        if case is None:
            continue
        keys, torque = case
        if not keys - {"name"}:
            out.append((("load_cases", j), "gives no load: add heel, trim, roll, pitch, an acceleration or a torque"))
        for extra, angle in (
            ("roll_period", "roll"),
            ("roll_axis_z", "roll_period"),
            ("pitch_period", "pitch"),
            ("pitch_axis_x", "pitch_period"),
            ("pitch_axis_z", "pitch_period"),
        ):
            if extra in keys and angle not in keys:
                out.append((("load_cases", j, extra), f"only used with {angle} (give {angle}, or leave {extra} out)"))
        if torque in ("rated", "short_circuit") and "power" not in view.machine_keys:
            out.append((("load_cases", j, "torque"), "needs [machine] power: the rated torque is P/ω"))
        if torque == "short_circuit" and "short_circuit_factor" not in view.machine_keys:
            message = "needs [machine] short_circuit_factor (the generator maker's, typically 5–8 × the rated torque)"
            out.append((("load_cases", j, "torque"), message))
    return out


def elastic_frame_problems(view: Spatial, spatial: bool) -> list[tuple[Key, str]]:
    """The frame's lateral bending and torsion belong to the spatial analysis: a vertical-plane file may
    describe them (unused, as the frame's roll inertia) but not set their mode counts; a mode count needs
    its stiffness, and torsion the frame's roll inertia per length."""
    keys = view.frame_keys
    if not spatial:
        return [(("model", k), SPATIAL_ONLY) for k in ("lateral_modes", "torsion_modes") if k in keys]
    out: list[tuple[Key, str]] = []
    for count, stiffness in (("lateral_modes", "lateral_bending_stiffness"), ("torsion_modes", "torsional_stiffness")):
        if count in keys and stiffness not in keys:
            out.append((("model", count), f"needs [frame] {stiffness}: without it the frame is rigid in that sense"))
    if "torsional_stiffness" in keys and "roll_inertia_per_length" not in keys:
        out.append(
            (
                ("frame", "roll_inertia_per_length"),
                "required with torsional_stiffness: the frame's own inertia in torsion (kg·m²/m about its axis)",
            )
        )
    return out


def spatial_problems(view: Spatial) -> list[tuple[Key, str]]:
    """Every mount gives y (the spatial analysis, with each mount's lateral and longitudinal
    stiffness unless a group leaves the type to `dgvib select`), or none does (the vertical
    plane, where keys only the spatial analysis uses are refused)."""
    given = [(i, m[0]) for i, m in enumerate(view.mounts) if m is not None]
    without_y = [i for i, keys in given if "y" not in keys]
    if not given or len(without_y) == len(given):
        return _vertical_plane_problems(view)
    if without_y:
        return [
            (("mounts", i, "y"), "required: the other mounts give y, so the analysis is spatial") for i in without_y
        ]
    return [
        (("mounts", i, key), "required key is missing: the analysis is spatial (every mount gives y)")
        for i, keys in given
        if "stiffness" in keys or "group" not in keys
        for key in ("stiffness_lateral", "stiffness_longitudinal")
        if key not in keys
    ]


def static_problems(view: Spatial) -> list[tuple[Key, str]]:
    """A rating (rated_load, max_deflection) is judged on the static equilibrium, which needs every
    mount's static_stiffness: without one the rating would go unjudged, and the gate green. An entry
    whose type `dgvib select` still has to choose (a group, no stiffness) gets it from the catalogue."""
    given = [(i, m[0]) for i, m in enumerate(view.mounts) if m is not None]
    judged = ("rated_load", "max_deflection", "max_load", "clearance", "tension_allowed")
    rated = [(i, k) for i, keys in given for k in judged if k in keys]
    if not rated:
        return []
    i0, k0 = rated[0]
    return [
        (
            ("mounts", i, "static_stiffness"),
            f"required: mounts[{i0}].{k0} is judged on the static equilibrium, which "
            "needs the static stiffness of every mount",
        )
        for i, keys in given
        if "static_stiffness" not in keys and ("stiffness" in keys or "group" not in keys)
    ]


def _vertical_plane_problems(view: Spatial) -> list[tuple[Key, str]]:
    """The keys a vertical-plane analysis would ignore: lateral stiffness, a mount's height or
    inclination other than 0, a torque, a yaw couple."""
    out: list[tuple[Key, str]] = []
    for i, mount in enumerate(view.mounts):
        if mount is None:
            continue
        keys, z, inclination = mount
        only_in_space = ("stiffness_lateral", "stiffness_longitudinal", "max_load", "clearance", "tension_allowed")
        out += [(("mounts", i, k), SPATIAL_ONLY) for k in only_in_space if k in keys]
        if z is not None and z != 0:
            out.append((("mounts", i, "z"), f"z = {z:g} m is {SPATIAL_ONLY} (or leave z out)"))
        if inclination is not None and inclination != 0:
            message = f"inclination = {inclination:g} deg is {SPATIAL_ONLY} (or leave inclination out)"
            out.append((("mounts", i, "inclination"), message))
    for j, (torque, axis) in enumerate(view.excitations):
        if torque:
            out.append((("excitations", j, "torque"), f"a torque (a roll moment) is {SPATIAL_ONLY}"))
        if axis == "yaw":
            message = f'a yaw couple is {SPATIAL_ONLY} (or moment_axis = "pitch")'
            out.append((("excitations", j, "moment_axis"), message))
    return out


def _raw_spatial(document: dict[str, Any]) -> Spatial:
    """The spatial view of an unvalidated document."""
    mounts = document.get("mounts")
    excitations = document.get("excitations")
    view: list[tuple[frozenset[str], float | None, float | None] | None] = []
    for m in mounts if isinstance(mounts, list) else []:
        if not isinstance(m, dict) or not m:
            view.append(None)  # its own error; it might have been anything
            continue
        keys = frozenset(k for k in SPATIAL_MOUNT_KEYS if k in m)
        view.append((keys, _raw_value(m.get("z", 0.0)), _raw_value(m.get("inclination", 0.0), "angle")))
    loads = [e if isinstance(e, dict) else {} for e in excitations] if isinstance(excitations, list) else []
    axes = [e.get("moment_axis") for e in loads]
    tables = {"frame": _table(document.get("frame")), "model": _table(document.get("model"))}
    given = frozenset(k for k, table in ELASTIC_FRAME_KEYS.items() if tables[table].get(k, "auto") != "auto")
    machine = _table(document.get("machine"))
    raw_cases = document.get("load_cases")
    cases: list[tuple[frozenset[str], object] | None] | None = None
    if isinstance(raw_cases, list):
        cases = [
            (frozenset(k for k in LOAD_CASE_KEYS if k in c), c.get("torque")) if isinstance(c, dict) else None
            for c in raw_cases
        ]
    elif "load_cases" in document:
        cases = []  # its own error; the key is there
    return Spatial(
        view,
        [("torque" in e, a if isinstance(a, str) else None) for e, a in zip(loads, axes)],
        given,
        machine_keys=frozenset(k for k in (*SHIP_KEYS, "power") if k in machine),
        load_cases=cases,
    )


def _raw_is_spatial(view: Spatial) -> bool:
    """Whether an unvalidated document is spatial (every mount that reads gives y), as Machine.spatial."""
    given = [m[0] for m in view.mounts if m is not None]
    return bool(given) and all("y" in keys for keys in given)


# --- raw values: what an unvalidated document holds, None or empty where it does not read ----


def _table(value: Any) -> dict[str, Any]:
    return value if isinstance(value, dict) else {}


def _entries(value: Any) -> list[dict[str, Any]]:
    return [_table(v) for v in value] if isinstance(value, list) else []


def _count(value: Any) -> int | None:
    return len(value) if isinstance(value, list) else None


def _text(value: Any) -> str | None:
    return value if isinstance(value, str) else None


def _table_problems(document: dict[str, Any]) -> list[tuple[Key, str]]:
    """The rules within each table, on the raw values of an unvalidated document."""

    out: list[tuple[Key, str]] = []
    frame = _table(document.get("frame"))
    stations = frame.get("stations")
    if isinstance(stations, list):
        found = frame_problems(
            [_raw_length(v) for v in stations],
            _count(frame.get("mass_per_length")),
            _count(frame.get("bending_stiffness")),
            _count(frame.get("roll_inertia_per_length")),
            _count(frame.get("lateral_bending_stiffness")),
            _count(frame.get("torsional_stiffness")),
        )
        out += [(("frame", *key), message) for key, message in found]
    for i, m in enumerate(_entries(document.get("mounts"))):
        if m:
            n = m.get("count", 1)
            found = mount_problems(
                "stiffness" in m,
                "group" in m,
                "y" in m,
                _raw_value(m.get("y")),
                n if isinstance(n, int) and not isinstance(n, bool) else None,
            )
            out += [(("mounts", i, *key), msg) for key, msg in found]
    rotor = document.get("rotor")
    if isinstance(rotor, dict):
        found = rotor_problems("unbalance" in rotor, "mass" in rotor, "balance_grade" in rotor)
        out += [(("rotor", *key), message) for key, message in found]
    for i, e in enumerate(_entries(document.get("excitations"))):
        if e:
            given: set[str] = {k for k in EXCITATION_KEYS if k in e}
            out += [(("excitations", i, *key), message) for key, message in excitation_problems(given)]
    for i, w in enumerate(_entries(document.get("waivers"))):
        found = waiver_problems(_text(w.get("code")), _text(w.get("reason")))
        out += [(("waivers", i, *key), message) for key, message in found]
    return out


def raw_cross_field(document: dict[str, Any]) -> list[tuple[Key, str]]:
    """The cross-field problems that the raw values of a file already decide, for a file whose
    fields do not all validate (values that do not read are left to their own errors)."""
    return [
        *_table_problems(document),
        *cross_field_problems(_raw_layout(document)),
        *spatial_problems(_raw_spatial(document)),
        *static_problems(_raw_spatial(document)),
        *elastic_frame_problems(_raw_spatial(document), _raw_is_spatial(_raw_spatial(document))),
        *load_case_problems(_raw_spatial(document), _raw_is_spatial(_raw_spatial(document))),
    ]


def _raw_layout(document: dict[str, Any]) -> Layout:
    """The cross-field view of an unvalidated document: None wherever a value does not read."""

    frame = _table(document.get("frame"))
    mounts = _entries(document.get("mounts"))
    masses = _entries(frame.get("masses"))
    excitations = _entries(document.get("excitations"))
    raw_stations = frame.get("stations")
    stations = [_raw_length(v) for v in raw_stations] if isinstance(raw_stations, list) else []
    span = None
    if len(stations) >= 2 and None not in stations:
        span = (float(stations[0] or 0.0), float(stations[-1] or 0.0))
    groups: list[str | None] | None = [_text(m.get("group")) for m in mounts]
    if any("group" in m and not isinstance(m["group"], str) for m in mounts):
        groups = None  # a group that does not read might be any group
    choices: list[tuple[str | None, Sequence[Sequence[float | None]] | None]] = []
    for c in _entries(_table(document.get("select")).get("group")):
        options = c.get("x_options")
        positions = None
        if isinstance(options, list) and all(isinstance(o, list) for o in options):
            positions = [[_raw_length(x) for x in o] for o in options]
        choices.append((_text(c.get("name")), positions))
    rotor = _table(document.get("rotor"))
    return Layout(
        span=span,
        names=[
            ("mounts", ("mounts",), [_text(m.get("name")) for m in mounts]),
            ("frame.masses", ("frame", "masses"), [_text(m.get("name")) for m in masses]),
            ("excitations", ("excitations",), [_text(e.get("name")) for e in excitations]),
            ("load_cases", ("load_cases",), [_text(c.get("name")) for c in _entries(document.get("load_cases"))]),
        ],
        placed=[
            *((("frame", "masses", i, "x"), _raw_length(m.get("x"))) for i, m in enumerate(masses)),
            *((("mounts", i, "x"), _raw_length(m.get("x"))) for i, m in enumerate(mounts)),
            (("rotor", "x"), _raw_length(rotor.get("x"))),
            *((("excitations", i, "x"), _raw_length(e.get("x"))) for i, e in enumerate(excitations)),
        ],
        mount_x=[_raw_length(m.get("x")) for m in mounts],
        mount_groups=groups,
        waiver_excitations=[_text(w.get("excitation")) for w in _entries(document.get("waivers"))],
        choices=choices,
    )


def _raw_length(value: Any) -> float | None:
    """A raw length [m]: a number, or a string with a unit; None when it does not read."""
    return _raw_value(value, "length")


def _raw_value(value: Any, kind: str = "length") -> float | None:
    """A raw quantity of a :data:`KINDS` entry: a number, or a string with a unit; None when it does not read."""
    if isinstance(value, bool):
        return None
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, str):
        try:
            return float(_quantity(kind)(value))
        except Exception:
            return None
    return None


def _fail(key: tuple[str | int, ...], message: str) -> None:
    raise KeyedError(key, message)


def _quantity(kind_name: str) -> Callable[[Any], float]:
    kind = KINDS[kind_name]

    def parse(value: Any) -> float:
        if isinstance(value, bool):
            raise PydanticCustomError(
                "dgvib", "{message}", {"message": f"expected a number in {kind.label}, got a boolean"}
            )
        if isinstance(value, (int, float)):
            try:
                return float(value)
            except OverflowError:  # a TOML integer beyond any float
                raise PydanticCustomError(
                    "dgvib", "{message}", {"message": f"number too large: {str(value)[:20]}…"}
                ) from None
        if isinstance(value, str):
            try:
                return convert(value, kind)
            except ValueError as exc:
                raise PydanticCustomError("dgvib", "{message}", {"message": str(exc)}) from None
        raise PydanticCustomError(
            "dgvib",
            "{message}",
            {"message": f"expected a number in {kind.label} or a string with a unit, got {toml_type(value)}"},
        )

    return parse


def _integer(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise PydanticCustomError(
            "dgvib", "{message}", {"message": f"expected an integer, got {toml_type(value)} {value!r}"}
        )
    return value


def toml_type(value: Any) -> str:
    """How a TOML user names the type of ``value``: 'a string', 'an array', ..."""
    names = {str: "a string", int: "an integer", float: "a float", bool: "a boolean", list: "an array", dict: "a table"}
    return names.get(type(value), type(value).__name__)


def _q(kind: str, description: str, **constraints: Any) -> Any:
    """Annotated float quantity of a :data:`KINDS` entry, finite, with constraints."""
    unit = KINDS[kind].label
    return Annotated[
        float,
        BeforeValidator(_quantity(kind), json_schema_input_type=float | str),
        Field(description=f"{description} [{unit}]", allow_inf_nan=False, **constraints),
    ]


if TYPE_CHECKING:
    Length = float
else:
    Length = _q("length", "Position along the frame, file coordinates")
Name = Annotated[StrictStr, Field(min_length=1, max_length=200)]
Count = Annotated[int, BeforeValidator(_integer, json_schema_input_type=int), Field(ge=1, le=10_000)]


class _Table(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=False)


class MachineInfo(_Table):
    """``[machine]``: what the set is."""

    name: Name = Field(description="Name of the generating set")
    description: StrictStr | None = Field(default=None, max_length=10_000, description="Free text")
    power: _q("power", "Rated power at cos φ = 0.8, selects the ISO 8528-9 limit row", gt=0, le=1e6) | None = None  # type: ignore[valid-type]
    service: Literal["main", "auxiliary", "emergency"] | None = Field(
        default=None,
        description='Spatial: the class rules\' inclination row of the default load cases: "main" or "auxiliary" '
        'machinery (the default) or an "emergency" generating set',
    )
    short_circuit_factor: (
        _q(  # type: ignore[valid-type]
            "dimensionless",
            "Spatial: the generator's short-circuit torque over its rated torque (maker's)",
            gt=1,
            le=20,
        )
        | None
    ) = None  # type: ignore[valid-type]
    ship_length: (
        _q(  # type: ignore[valid-type]
            "length",
            "Spatial: the ship's length; above 100 m the static trim of the class rules is 500/L degrees",
            gt=0,
            le=600,  # the longest ships are some 460 m
        )
        | None
    ) = None  # type: ignore[valid-type]


class LumpedMass(_Table):
    """``[[frame.masses]]``: a lumped mass on the frame (generator rotor, flywheel...)."""

    name: Name = Field(description="Name of the mass")
    x: Length = Field(description="Position of its centre")
    mass: _q("mass", "Mass", gt=0)  # type: ignore[valid-type]
    inertia: _q("inertia", "Pitch inertia about its own centre (y axis)", ge=0) = 0.0  # type: ignore[valid-type]
    y: Length | None = Field(default=None, description="Lateral position of its centre, positive to port (default 0)")
    z: Length | None = Field(default=None, description="Height of its centre (default: the frame's z)")
    inertia_roll: _q("inertia", "Roll inertia about its own centre (x axis)", ge=0) = 0.0  # type: ignore[valid-type]
    inertia_yaw: _q("inertia", "Yaw inertia about its own centre (z axis)", ge=0) = 0.0  # type: ignore[valid-type]


class Frame(_Table):
    """``[frame]``: the common frame with engine and generator, as a beam of sections."""

    stations: list[Length] = Field(
        min_length=2, max_length=MAX_ITEMS, description="Section boundaries, strictly increasing [m]"
    )
    mass_per_length: list[_q("mass_per_length", "Mass per length of a section", gt=0)] = Field(  # type: ignore[valid-type]
        min_length=1, max_length=MAX_ITEMS, description="One per section [kg/m]"
    )
    bending_stiffness: list[_q("bending_stiffness", "Bending stiffness E·J of a section", gt=0)] = Field(  # type: ignore[valid-type]
        min_length=1, max_length=MAX_ITEMS, description="E·J, one per section [N·m²]"
    )
    masses: list[LumpedMass] = Field(default_factory=list, max_length=MAX_ITEMS, description="Lumped masses")
    loss_factor: _q("dimensionless", "Structural loss factor η of the frame, E·J(1 + iη)", ge=0, le=10) = 0.0  # type: ignore[valid-type]
    z: Length = Field(default=0.0, description="Height of the frame's axis and its distributed mass")
    roll_inertia_per_length: (
        list[_q("inertia_per_length", "Roll inertia per length of a section about the frame's axis", ge=0)] | None  # type: ignore[valid-type]
    ) = Field(
        default=None,
        min_length=1,
        max_length=MAX_ITEMS,
        description="Mass moment of inertia per length about the frame's axis: one per section, or one for all [kg·m²/m]",
    )

    lateral_bending_stiffness: (
        list[_q("bending_stiffness", "Lateral bending stiffness E·J of a section", gt=0)] | None  # type: ignore[valid-type]
    ) = Field(  # type: ignore[valid-type]
        default=None,
        min_length=1,
        max_length=MAX_ITEMS,
        description="Spatial: E·J about the vertical axis (bending in the x–y plane), one per section; "
        "without it the frame is rigid laterally [N·m²]",
    )
    torsional_stiffness: list[_q("bending_stiffness", "Torsional stiffness G·J_t of a section", gt=0)] | None = Field(  # type: ignore[valid-type]
        default=None,
        min_length=1,
        max_length=MAX_ITEMS,
        description="Spatial: G·J_t, one per section; without it the frame is rigid in torsion [N·m²]",
    )

    @model_validator(mode="after")
    def _sections(self) -> Frame:
        def count(v: list[float] | None) -> int | None:
            return None if v is None else len(v)

        found = frame_problems(
            self.stations,
            len(self.mass_per_length),
            len(self.bending_stiffness),
            count(self.roll_inertia_per_length),
            count(self.lateral_bending_stiffness),
            count(self.torsional_stiffness),
        )
        _raise_all(found)
        return self

    @property
    def length(self) -> float:
        """Frame length. [m]"""
        return self.stations[-1] - self.stations[0]


#: Largest stiffness tolerance a mount may give (±50 %), and most stiffness factors.
MAX_TOLERANCE = 0.5
MAX_FACTORS = 16
if TYPE_CHECKING:
    _Factor = float
else:
    _Factor = _q("dimensionless", "A multiplier of the dynamic stiffness", ge=0.2, le=5)


#: Most points of a frequency table: a maker's measurement over frequency (ISO 10846) has a few dozen.
MAX_TABLE_POINTS = 64
#: A dynamic stiffness table may rise (or fall) with frequency more slowly than this, |d ln k / d ln f| anywhere on
#: its straight segments (rubber rises as 0.05–0.3). Rising below 2, each natural frequency found with the
#: stiffness at its own frequency is unique; falling above −2 too, and the iteration a contraction
#: (docs/model.md §12): a steeper fall is a step the frequencies cannot resolve in floating point.
MAX_LOG_SLOPE = 2.0


class FrequencyTable(_Table):
    """A mount property over frequency, as makers measure it (ISO 10846): straight lines between the points,
    the end values held beyond them. frequency [Hz], ascending; value in the unit of the key it is given for."""

    frequency: tuple[float, ...]
    value: tuple[float, ...]

    def at(self, f: float) -> float:
        """The value at ``f`` [Hz]: linear between the two points around it, the end value beyond the table."""
        fs, vs = self.frequency, self.value
        if f <= fs[0]:
            return vs[0]
        if f >= fs[-1]:
            return vs[-1]
        k = bisect.bisect_right(fs, f)
        t = (f - fs[k - 1]) / (fs[k] - fs[k - 1])
        return vs[k - 1] + t * (vs[k] - vs[k - 1])

    def scaled(self, factor: float) -> FrequencyTable:
        """Every value times ``factor`` (a stiffness tolerance)."""
        return FrequencyTable(frequency=self.frequency, value=tuple(v * factor for v in self.value))

    @property
    def span(self) -> tuple[float, float]:
        """The first and last frequency of the table. [Hz]"""
        return self.frequency[0], self.frequency[-1]


#: What a mount property may be: a number, or a table over frequency.
Dependent = float | FrequencyTable

#: The ``[[mounts]]`` keys that may be a table over frequency (the dynamic ones).
FREQUENCY_KEYS = ("stiffness", "stiffness_lateral", "stiffness_longitudinal", "loss_factor")


def _bounded(value: float, gt: float | None = None, ge: float | None = None, le: float | None = None) -> float:
    """``value`` within the bounds, else pydantic's own error for it (the messages read as for any number)."""
    if not math.isfinite(value):
        raise PydanticKnownError("finite_number")
    if gt is not None and not value > gt:
        raise PydanticKnownError("greater_than", {"gt": gt})
    if ge is not None and not value >= ge:
        raise PydanticKnownError("greater_than_equal", {"ge": ge})
    if le is not None and not value <= le:
        raise PydanticKnownError("less_than_equal", {"le": le})
    return value


def _table_of(
    value: dict[str, Any], parse: Callable[[Any], float], bounds: dict[str, float], steep: bool
) -> FrequencyTable:
    """A ``{frequency = [...], value = [...]}`` table read and checked; every problem keyed below the table."""
    found = _shape_problems(value)
    raw_f, raw_v = value.get("frequency"), value.get("value")
    hz = _quantity("frequency")
    for name, column, read, limits in (
        ("frequency", raw_f, hz, {"gt": 0.0, "le": 1e5}),
        ("value", raw_v, parse, bounds),
    ):
        for i, v in enumerate(column if isinstance(column, list) else ()):
            try:
                _bounded(read(v), **limits)
            except (PydanticCustomError, PydanticKnownError) as exc:
                found.append(((name, i), _said(exc, v)))
    points: list[tuple[float, float, int]] = []
    if not found and isinstance(raw_f, list) and isinstance(raw_v, list):
        # The same measurement listed in any order is the same table.
        points = sorted(
            (_bounded(hz(f), gt=0.0, le=1e5), _bounded(parse(v), **bounds), i)
            for i, (f, v) in enumerate(zip(raw_f, raw_v))
        )
        found += _segment_problems(points, steep)
    if found:
        (where, message), *rest = found
        raise KeyedError(where, message, tuple(KeyedError(k, m) for k, m in rest))
    return FrequencyTable(frequency=tuple(p[0] for p in points), value=tuple(p[1] for p in points))


def _shape_problems(value: dict[str, Any]) -> list[tuple[Key, str]]:
    """A frequency table's keys and columns: ``frequency`` and ``value``, arrays of one length, 2 to
    :data:`MAX_TABLE_POINTS` entries."""
    found: list[tuple[Key, str]] = []
    for extra in sorted(set(value) - {"frequency", "value"}):
        close = difflib.get_close_matches(str(extra), ["frequency", "value"], n=1, cutoff=0.6)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        found.append(
            (
                (extra,),
                f"unknown key{hint}: a table here is a frequency table {{frequency = [...], value = [...]}}; a "
                'number\'s unit goes in a string ("2.5 kN/mm")',
            )
        )
    for name in ("frequency", "value"):
        if name not in value:
            found.append(((name,), "required key is missing (a table is {frequency = [...], value = [...]})"))
        elif not isinstance(value[name], list):
            found.append(((name,), f"expected an array, got {toml_type(value[name])}"))
    raw_f, raw_v = value.get("frequency"), value.get("value")
    if isinstance(raw_f, list) and not 2 <= len(raw_f) <= MAX_TABLE_POINTS:
        found.append((("frequency",), f"has {_entries_count(len(raw_f))}; 2 to {MAX_TABLE_POINTS} allowed"))
    if isinstance(raw_f, list) and isinstance(raw_v, list) and len(raw_v) != len(raw_f):
        found.append((("value",), f"has {_entries_count(len(raw_v))}, frequency {len(raw_f)}: one value per frequency"))
    return found


def _segment_problems(points: list[tuple[float, float, int]], steep: bool) -> list[tuple[Key, str]]:
    """A frequency twice, and (``steep``: a stiffness) a straight segment rising or falling as steeply as f^±2
    anywhere: on k(f) = k0 + b·(f − f0) the local d ln k / d ln f = b·f / k(f) is largest in size at one of its
    ends."""
    found: list[tuple[Key, str]] = []
    for (f0, v0, i0), (f1, v1, i1) in zip(points, points[1:]):
        if f1 == f0:
            found.append((("frequency", max(i0, i1)), f"repeats {f1:g} Hz: one value per frequency"))
            continue
        if not steep or v1 == v0:
            continue
        b = (v1 - v0) / (f1 - f0)
        local = max(b * f0 / v0, b * f1 / v1, key=abs)
        if local <= -MAX_LOG_SLOPE:
            found.append(
                (
                    ("value", i1),
                    f"falls from {v0:.4g} at {f0:g} Hz to {v1:.4g} at {f1:g} Hz, on the straight line between them "
                    f"as steeply as f^{local:.4g}: a dynamic stiffness does not fall (rubber stiffens with "
                    f"frequency), and one falling faster than f^-{MAX_LOG_SLOPE:g} leaves the natural frequencies "
                    "beyond floating point; check the order of the values, or add points",
                )
            )
        elif local >= MAX_LOG_SLOPE:
            found.append(
                (
                    ("value", i1),
                    f"rises from {v0:.4g} at {f0:g} Hz to {v1:.4g} at {f1:g} Hz, on the straight line between them "
                    f"as steeply as f^{local:.4g}: a dynamic stiffness rises more slowly than f^{MAX_LOG_SLOPE:g} "
                    "(rubber: f^0.05 to f^0.3), or a mode could have several natural frequencies; check the values "
                    "and their unit, or add points",
                )
            )
    return found


def _entries_count(n: int) -> str:
    return f"{n} entry" if n == 1 else f"{n} entries"


def _said(exc: PydanticCustomError | PydanticKnownError, value: Any) -> str:
    message = exc.message().replace("Input should be", "must be")
    return message if isinstance(exc, PydanticCustomError) else f"{message}, got {value!r}"[:200]


class _TableInput(_Table):
    """A frequency table as a file writes it (the JSON Schema's view: numbers or strings with a unit)."""

    frequency: list[float | str] = Field(description="Frequencies of the measurement [Hz]")
    value: list[float | str] = Field(description="The value at each frequency")


def _dumped(value: Dependent) -> float | dict[str, list[float]]:
    """A number as itself, a table as the file writes it ({frequency = [...], value = [...]}, SI units)."""
    if isinstance(value, FrequencyTable):
        return {"frequency": list(value.frequency), "value": list(value.value)}
    return value


def _dependent(kind: str, description: str, *, steep: bool = False, **bounds: float) -> Any:
    """A mount property that may be a number (as :func:`_q`) or a :class:`FrequencyTable` of such numbers
    over frequency; ``steep``: refuse a table rising as fast as f^:data:`MAX_LOG_SLOPE` (a stiffness)."""
    parse = _quantity(kind)

    def validate(value: Any) -> Dependent:
        if isinstance(value, FrequencyTable):
            return value
        if isinstance(value, dict):
            return _table_of(value, parse, bounds, steep)
        return _bounded(parse(value), **bounds)

    unit = KINDS[kind].label
    number = Annotated[float, Field(allow_inf_nan=False, **bounds)]
    return Annotated[
        Dependent,
        PlainValidator(validate, json_schema_input_type=number | str | _TableInput),
        PlainSerializer(_dumped, return_type=float | dict[str, list[float]]),
        KINDS[kind],  # for the JSON Schema's unit (dgvib.io.schema)
        Field(
            description=f"{description}; a number, or a table over frequency {{frequency = [...], value = [...]}} [{unit}]"
        ),
    ]


def scalar(value: Dependent | None) -> float | None:
    """A mount property that must be a number here: the analyses take tables at a frequency
    (:meth:`Machine.at_frequency`) before they build a model."""
    if isinstance(value, FrequencyTable):
        raise TypeError("a frequency table reached a model builder: take the machine at a frequency first")
    return value


if TYPE_CHECKING:
    _Vertical = Dependent
    _Lateral = Dependent
    _Longitudinal = Dependent
    _Loss = Dependent
else:
    _Vertical = _dependent(
        "stiffness",
        "Dynamic stiffness of ONE mount along its own vertical (compression) axis; may be left to `dgvib select` "
        "in a group",
        steep=True,
        gt=0,
    )
    _Lateral = _dependent("stiffness", "Dynamic stiffness of ONE mount along its own y axis", steep=True, gt=0)
    _Longitudinal = _dependent("stiffness", "Dynamic stiffness of ONE mount along its own x axis", steep=True, gt=0)
    _Loss = _dependent("dimensionless", "Loss factor η of the rubber, C(1 + iη)", ge=0, le=10)


class Mount(_Table):
    """``[[mounts]]``: identical resilient mounts at one position along the frame.

    With ``y`` (on every entry: the spatial analysis) ``count`` is 1, one mount at y, or 2,
    a mirror pair at +y and −y whose inclinations are +θ and −θ. The mount's own axes are the
    frame's turned by ``inclination`` about x; ``stiffness`` is along its own vertical.
    """

    name: Name = Field(description="Name of the mount position")
    x: Length = Field(description="Position [m]")
    stiffness: _Vertical | None = None
    count: Count = Field(
        default=1,
        description="Number of identical mounts at this x (port + starboard); with y: 1 (at y) or 2 (a pair at ±y)",
    )
    y: Length | None = Field(
        default=None,
        description="Lateral position of the elastic centre, positive to port (a pair: +y and −y); "
        "given on every mount, the analysis is spatial",
    )
    z: Length = Field(default=0.0, description="Height of the elastic centre (spatial analysis; 0: the mount plane)")
    stiffness_lateral: _Lateral | None = None
    stiffness_longitudinal: _Longitudinal | None = None
    inclination: _q("angle", "Rotation of its axes about x; a pair: +θ at +y, −θ at −y", gt=-90, lt=90) = 0.0  # type: ignore[valid-type]
    loss_factor: _Loss = 0.0
    group: Name | None = Field(
        default=None, description="Entries of one group get the same mount type in `dgvib select`"
    )
    type: Name | None = Field(
        default=None, description="Catalogue type name of the mount (informational; `dgvib select --write` fills it)"
    )
    static_stiffness: (
        _q("stiffness", "Static stiffness of ONE mount, for the static loads and deflections", gt=0) | None  # type: ignore[valid-type]
    ) = None  # type: ignore[valid-type]
    rated_load: _q("force", "Rated static load of ONE mount", gt=0) | None = None  # type: ignore[valid-type]
    max_deflection: _q("length", "Largest allowed static deflection", gt=0) | None = None  # type: ignore[valid-type]
    max_load: (
        _q("force", "Spatial: largest allowed peak compression load of ONE mount, for the peak load cases", gt=0) | None  # type: ignore[valid-type]
    ) = None  # type: ignore[valid-type]
    clearance: (
        _q(  # type: ignore[valid-type]
            "length",
            "Spatial: free travel of ONE mount to its buffer or snubber from its upright position",
            ge=1e-4,
            le=1,
        )
        | None
    ) = None  # type: ignore[valid-type]
    tension_allowed: StrictBool | None = Field(
        default=None, description="Spatial: the mount may be pulled (bonded and rated for it): no tension check"
    )
    tolerance: (
        _q(  # type: ignore[valid-type]
            "dimensionless",
            "Manufacturing tolerance of the dynamic stiffness, ± (0.15 for ±15 %)",
            ge=0,
            le=MAX_TOLERANCE,
        )
        | None
    ) = None  # type: ignore[valid-type]
    stiffness_factors: list[_Factor] | None = Field(  # type: ignore[valid-type]
        default=None,
        min_length=1,
        max_length=MAX_FACTORS,
        description="Multipliers of the dynamic stiffness to cover (temperature, ageing), e.g. [0.85, 1.2]",
    )

    @model_validator(mode="after")
    def _stiffness_or_group(self) -> Mount:
        found = mount_problems(
            self.stiffness is not None, self.group is not None, self.y is not None, self.y, self.count
        )
        if self.max_load is not None and self.rated_load is not None and self.max_load < self.rated_load:
            found.append(
                (("max_load",), f"is below rated_load ({self.rated_load:g} N): a peak limit is at least the static one")
            )
        _raise_all(found)
        return self

    @property
    def vertical_stiffness(self) -> float | None:
        """The stiffness of ONE mount along the set's vertical: an inclined mount's compression and
        lateral stiffness turned by its inclination θ, k cos²θ + k_lat sin²θ (as the spatial model's
        k_zz). [N/m] The vertical-plane model uses it, so both views agree on the vertical."""
        k = scalar(self.stiffness)
        if k is None:
            return None
        if not self.inclination:
            return float(k)
        theta = math.radians(float(self.inclination))
        lateral = float(scalar(self.stiffness_lateral) or 0.0)
        return float(k) * math.cos(theta) ** 2 + lateral * math.sin(theta) ** 2

    @property
    def tables(self) -> dict[str, FrequencyTable]:
        """The properties this entry gives over frequency, by key (:data:`FREQUENCY_KEYS`)."""
        return {k: v for k in FREQUENCY_KEYS if isinstance(v := getattr(self, k), FrequencyTable)}

    def at_frequency(self, f: float) -> Mount:
        """This entry with every table taken at ``f`` [Hz] (itself when it has none)."""
        tables = self.tables
        return self.model_copy(update={k: t.at(f) for k, t in tables.items()}) if tables else self


class Rotor(_Table):
    """``[rotor]``: the generator rotor whose unbalance excites the set."""

    speed: _q("speed", "Shaft speed", ge=1, le=1e6)  # type: ignore[valid-type]
    x: Length = Field(description="Where the unbalance force acts (x_f)")
    unbalance: _q("unbalance", "Residual unbalance U = m_u·e", gt=0) | None = None  # type: ignore[valid-type]
    mass: _q("mass", "Rotor mass, with balance_grade", gt=0) | None = None  # type: ignore[valid-type]
    balance_grade: (
        _q("balance_grade", "ISO 21940-11 balance grade G, with mass (default G 6.3 up to 950 rpm, G 2.5 above)", gt=0)  # type: ignore[valid-type]
        | None
    ) = None  # type: ignore[valid-type]
    y: Length | None = Field(default=None, description="Lateral position of the shaft axis (default 0)")
    z: Length | None = Field(default=None, description="Height of the shaft axis (default: the frame's z)")
    rotation: Literal["counterclockwise", "clockwise"] = Field(
        default="counterclockwise", description="Sense of rotation seen from +x looking toward −x"
    )

    @model_validator(mode="after")
    def _one_unbalance_form(self) -> Rotor:
        _raise_all(rotor_problems(self.unbalance is not None, self.mass is not None, self.balance_grade is not None))
        return self


class Excitation(_Table):
    """``[[excitations]]``: a further excitation, checked for separation; with a force or couple also a load.

    Without ``force`` or ``moment`` it only names a frequency to keep clear of.
    With one, it is also a harmonic load solved like the rotor unbalance (e.g. an
    engine's free couple). The amplitude is 0-peak at the rotor's rated speed.
    """

    name: Name = Field(description="Name, e.g. 'firing order 4.5'")
    order: _q("dimensionless", "Multiple of the shaft speed", ge=0.01, le=1000) | None = None  # type: ignore[valid-type]
    frequency: _q("frequency", "Fixed frequency", ge=0.01, le=1e6) | None = None  # type: ignore[valid-type]
    force: _q("force", "Amplitude (0-peak) of a vertical force at x", gt=0) | None = None  # type: ignore[valid-type]
    moment: _q("moment", "Amplitude (0-peak) of a couple M0 about moment_axis, e.g. a free couple", gt=0) | None = None  # type: ignore[valid-type]
    torque: _q("moment", "Amplitude (0-peak) of a roll moment about the shaft axis", gt=0) | None = None  # type: ignore[valid-type]
    moment_axis: Literal["pitch", "yaw"] | None = Field(
        default=None, description='Axis of the couple, with moment: "pitch" (default, about y) or "yaw" (about z)'
    )
    x: Length | None = Field(
        default=None,
        description="Where the force or couple acts (a couple: the engine's crankshaft centre); "
        "with a torque optional, where its reaction enters the frame (default: the rotor's x)",
    )
    speed_law: Literal["constant", "quadratic"] = Field(
        default="constant",
        description="How the amplitude varies with shaft speed in `dgvib sweep`: constant, or quadratic (inertia forces and free couples, ∝ n²)",
    )

    @model_validator(mode="after")
    def _one_form(self) -> Excitation:
        given = {k for k in EXCITATION_KEYS if getattr(self, k) is not None}
        _raise_all(excitation_problems(given))
        return self

    @property
    def loaded(self) -> bool:
        """True when the excitation is a load in the vertical plane: a force, or a pitching couple.
        (A torque or a yaw couple loads the spatial analysis only.)"""
        return self.force is not None or (self.moment is not None and self.moment_axis != "yaw")


#: Most bending modes the reduced model takes, chosen or "auto".
MAX_BENDING_MODES = 24


def _mode_count(value: Any) -> int | str:
    if value == "auto":
        return "auto"
    if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= MAX_BENDING_MODES:
        got = f"{toml_type(value)} {value!r}"
        raise PydanticCustomError(
            "dgvib",
            "{message}",
            {"message": f'expected "auto" or a whole number of modes from 1 to {MAX_BENDING_MODES}, got {got}'},
        )
    return int(value)


#: A number of modes: "auto" or 1 … MAX_BENDING_MODES.
_ModeCount = Annotated[
    int | Literal["auto"],
    BeforeValidator(_mode_count),
    WithJsonSchema(
        {
            "oneOf": [
                {"type": "integer", "minimum": 1, "maximum": MAX_BENDING_MODES},
                {"type": "string", "enum": ["auto"]},
            ]
        }
    ),
]


#: Most ``[[load_cases]]`` entries.
MAX_LOAD_CASES = 100


#: Largest inclination of a load case, static and dynamic together, about either axis [deg]: beyond the
#: class rules' 22.5° with margin; a ship that lists further has capsized, not loaded its mounts.
MAX_TILT = 45.0
#: Shortest roll or pitch period [s]: ships roll in 5–30 s and pitch in 3–15 s.
MIN_PERIOD = 1.0
#: How far a ship's roll or pitch axis may lie from the file's origin, in height and along x [m].
_AXIS_Z, _AXIS_X = {"ge": -100.0, "le": 100.0}, {"ge": -500.0, "le": 500.0}


def _angle(what: str) -> Any:
    return _q("angle", what, ge=-MAX_TILT, le=MAX_TILT) | None


class LoadCase(_Table):
    """``[[load_cases]]``: one load case of the set at rest on its mounts (spatial analysis), with gravity.

    Every key it gives acts at once. A case with a dynamic angle (roll, pitch), an acceleration or the
    short-circuit torque is a peak case: its mount loads are judged against ``max_load``; the others
    against ``rated_load``. Signs: heel and roll positive with the port (+y) side down, trim and pitch
    with the +x end down; an acceleration is the ship's at the set, and loads the set the other way.
    """

    name: Name = Field(description="Name of the case, as the report shows it")
    heel: _angle("Static heel, positive with the port (+y) side down") = None  # type: ignore[valid-type]
    trim: _angle("Static trim, positive with the +x end down") = None  # type: ignore[valid-type]
    roll: _angle("Dynamic roll amplitude, positive with the port (+y) side down at the extreme") = None  # type: ignore[valid-type]
    roll_period: (
        _q("time", "Roll period: adds the inertia of the roll's angular acceleration", ge=MIN_PERIOD, le=1000) | None  # type: ignore[valid-type]
    ) = None  # type: ignore[valid-type]
    roll_axis_z: (
        _q("length", "Height of the ship's roll axis (at y = 0; default: through the centre of mass)", **_AXIS_Z) | None  # type: ignore[valid-type]
    ) = None  # type: ignore[valid-type]
    pitch: _angle("Dynamic pitch amplitude, positive with the +x end down at the extreme") = None  # type: ignore[valid-type]
    pitch_period: (
        _q("time", "Pitch period: adds the inertia of the pitch's angular acceleration", ge=MIN_PERIOD, le=1000) | None  # type: ignore[valid-type]
    ) = None  # type: ignore[valid-type]
    pitch_axis_x: (
        _q("length", "Position of the ship's pitch axis along x (default: the centre of mass)", **_AXIS_X) | None  # type: ignore[valid-type]
    ) = None  # type: ignore[valid-type]
    pitch_axis_z: _q("length", "Height of the ship's pitch axis (default: the centre of mass)", **_AXIS_Z) | None = None  # type: ignore[valid-type]
    acceleration_vertical: _q("acceleration", "The ship's upward acceleration at the set", ge=-10, le=10) | None = None  # type: ignore[valid-type]
    acceleration_transverse: (
        _q("acceleration", "The ship's acceleration to port (+y) at the set", ge=-10, le=10) | None  # type: ignore[valid-type]
    ) = None  # type: ignore[valid-type]
    acceleration_longitudinal: (
        _q("acceleration", "The ship's acceleration along +x at the set", ge=-10, le=10) | None  # type: ignore[valid-type]
    ) = None  # type: ignore[valid-type]
    torque: Literal["rated", "short_circuit"] | None = Field(
        default=None,
        description='The generator torque\'s reaction: "rated" (P/ω) or "short_circuit" (short_circuit_factor × P/ω, a peak)',
    )

    @model_validator(mode="after")
    def _tilt(self) -> LoadCase:
        if self.torque is None and not any((self.heel, self.trim, self.roll, self.pitch, *self._accelerations)):
            # Keys that are all 0 would make a case that judges the upright ship under another name.
            raise KeyedError(("name",), "gives no load (every angle and acceleration is 0, and no torque)")
        for static, dynamic in (("heel", "roll"), ("trim", "pitch")):
            total = float(getattr(self, static) or 0.0) + float(getattr(self, dynamic) or 0.0)
            if abs(total) > MAX_TILT:
                message = f"{static} + {dynamic} = {total:g}° tilts the set beyond ±{MAX_TILT:g}°"
                raise KeyedError((dynamic if getattr(self, dynamic) is not None else static,), message)
        return self

    @property
    def _accelerations(self) -> tuple[float | None, float | None, float | None]:
        return (self.acceleration_vertical, self.acceleration_transverse, self.acceleration_longitudinal)

    @property
    def peak(self) -> bool:
        """A transient case (dynamic angles, accelerations, the short-circuit torque): judged against max_load."""
        dynamic = (self.roll, self.pitch, self.acceleration_vertical, self.acceleration_transverse)
        return any(v is not None for v in (*dynamic, self.acceleration_longitudinal)) or self.torque == "short_circuit"


class Model(_Table):
    """``[model]``: how the frame is reduced."""

    bending_modes: _ModeCount = Field(
        default="auto",
        description=(
            'Free-free bending modes in the reduced model: "auto" keeps every mode whose mounted frequency lies below '
            "1.5 × (1 + separation) × the highest excitation; N keeps N (1 = the paper's 3-DOF model, N + 2 coordinates)"
        ),
    )
    lateral_modes: _ModeCount = Field(
        default="auto",
        description='Spatial: free-free lateral bending modes in the reduced model ("auto": the cut-off rule, or N); '
        "needs [frame] lateral_bending_stiffness",
    )
    torsion_modes: _ModeCount = Field(
        default="auto",
        description='Spatial: free-free torsion modes in the reduced model ("auto": the cut-off rule, or N); '
        "needs [frame] torsional_stiffness",
    )


class Criteria(_Table):
    """``[criteria]``: acceptance criteria."""

    separation: _q(  # type: ignore[valid-type]
        "dimensionless", "Required relative separation of every natural frequency from every excitation", gt=0, lt=1
    ) = DEFAULT_SEPARATION  # type: ignore[valid-type]
    isolation_ratio: _q("dimensionless", "Required rotor frequency / rigid-body frequency", gt=0, le=100) = (  # type: ignore[valid-type]
        DEFAULT_ISOLATION_RATIO  # type: ignore[valid-type]
    )
    max_level_difference: _q(  # type: ignore[valid-type]
        "length", "Largest difference of static deflection between mounts (one shim each)", gt=0, le=1
    ) = DEFAULT_LEVEL_DIFFERENCE  # type: ignore[valid-type]


class SelectGroup(_Table):
    """``[[select.group]]``: what `dgvib select` may choose for one group."""

    name: Name = Field(description="The group, as in [[mounts]] group")
    types: list[Name] | None = Field(
        default=None, min_length=1, max_length=MAX_ITEMS, description="Catalogue types allowed (default: all)"
    )
    x_options: list[list[Length]] | None = Field(
        default=None,
        min_length=1,
        max_length=1000,
        description="Alternative positions: each a list with one x per entry of the group, in file order [m]",
    )


class Select(_Table):
    """``[select]``: the design space of `dgvib select`."""

    group: list[SelectGroup] = Field(default_factory=list, max_length=MAX_ITEMS, description="Per-group choices")


class Waiver(_Table):
    """``[[waivers]]``: an engineering sign-off that accepts a failing check until a date."""

    code: StrictStr = Field(description="Check code the waiver accepts, e.g. S203")
    reason: Annotated[StrictStr, Field(min_length=1, max_length=10_000)] = Field(
        description="Why the failure is acceptable"
    )
    approved_by: Name = Field(description="Who signed it off")
    expires: dt.date = Field(description="Last day the waiver holds (TOML date, e.g. 2027-06-30)")
    excitation: StrictStr | None = Field(default=None, description="Only for checks against this excitation (its name)")

    @model_validator(mode="after")
    def _known(self) -> Waiver:
        _raise_all(waiver_problems(self.code, self.reason))
        return self


class Review(_Table):
    """``[review]``: who made and who checked the design, for the report's header (all optional)."""

    project: Name | None = Field(default=None, description="Project (ship, hull number)")
    revision: Name | None = Field(default=None, description="Revision of the design")
    author: Name | None = Field(default=None, description="Who made the design")
    checked_by: Name | None = Field(default=None, description="Who checked it")


class Machine(_Table):
    """A resiliently mounted generating set, as described by a machine file (format 1)."""

    format: Literal[1] = Field(default=1, description="Format version of the machine description")
    machine: MachineInfo
    frame: Frame
    mounts: list[Mount] = Field(min_length=1, max_length=MAX_MOUNTS, description="Mount positions")
    rotor: Rotor
    excitations: list[Excitation] = Field(
        default_factory=list, max_length=MAX_EXCITATIONS, description="Further excitations"
    )
    model: Model = Field(default_factory=Model, description="Reduced-model options")
    criteria: Criteria = Field(default_factory=Criteria, description="Acceptance criteria")
    waivers: list[Waiver] = Field(default_factory=list, max_length=1000, description="Signed-off exceptions")
    load_cases: list[LoadCase] | None = Field(
        default=None,
        max_length=MAX_LOAD_CASES,
        description="Spatial: the static and peak load cases (default: the class rules' inclinations for "
        "[machine] service, and the torques [machine] power and short_circuit_factor give)",
    )
    select: Select = Field(default_factory=Select, description="Design space for `dgvib select`")
    review: Review = Field(default_factory=Review, description="Project, revision, author and checker, for the reports")
    _source: Source | None = PrivateAttr(default=None)

    def attach_source(self, source: Source) -> None:
        """Record the file this was read from: for messages (key → line) and provenance (SHA-256)."""
        self._source = source

    #: The rules of this model judged on an unvalidated document (for a file with invalid keys too).
    raw_problems: ClassVar[Callable[[dict[str, Any]], list[tuple[Key, str]]]] = staticmethod(raw_cross_field)

    @property
    def source(self) -> Source | None:
        """The file this description was loaded from, if any."""
        return self._source

    @property
    def spatial(self) -> bool:
        """True when every mount gives y: the set is analysed in space, not in the vertical plane."""
        return all(m.y is not None for m in self.mounts)

    @property
    def frequency_dependent(self) -> bool:
        """True when a mount gives a property as a table over frequency (:class:`FrequencyTable`)."""
        return any(m.tables for m in self.mounts)

    def at_frequency(self, f: float) -> Machine:
        """This machine with every mount's tables taken at ``f`` [Hz], its source kept (itself without tables)."""
        if not self.frequency_dependent:
            return self
        out = self.model_copy(update={"mounts": [m.at_frequency(f) for m in self.mounts]})
        if self._source is not None:
            out.attach_source(self._source)
        return out

    @model_validator(mode="after")
    def _cross_field(self) -> Machine:
        # Every cross-field rule, each problem reported (not only the first).
        view = self._spatial_view()
        _raise_all(
            [
                *cross_field_problems(self._layout()),
                *spatial_problems(view),
                *static_problems(view),
                *elastic_frame_problems(view, self.spatial),
                *load_case_problems(view, self.spatial),
            ]
        )
        return self

    def _spatial_view(self) -> Spatial:
        return Spatial(
            mounts=[
                (frozenset(k for k in SPATIAL_MOUNT_KEYS if getattr(m, k) is not None), m.z, m.inclination)
                for m in self.mounts
            ],
            excitations=[(e.torque is not None, e.moment_axis) for e in self.excitations],
            frame_keys=frozenset(
                k
                for k, table in ELASTIC_FRAME_KEYS.items()
                if getattr(self.frame if table == "frame" else self.model, k) not in (None, "auto")
            ),
            machine_keys=frozenset(k for k in (*SHIP_KEYS, "power") if getattr(self.machine, k) is not None),
            load_cases=None
            if self.load_cases is None
            else [
                (frozenset(k for k in LOAD_CASE_KEYS if getattr(c, k) is not None), c.torque) for c in self.load_cases
            ],
        )

    def _layout(self) -> Layout:
        return Layout(
            span=(self.frame.stations[0], self.frame.stations[-1]),
            names=[
                ("mounts", ("mounts",), [m.name for m in self.mounts]),
                ("frame.masses", ("frame", "masses"), [m.name for m in self.frame.masses]),
                ("excitations", ("excitations",), [e.name for e in self.excitations]),
                ("load_cases", ("load_cases",), [c.name for c in self.load_cases or []]),
            ],
            placed=[
                *((("frame", "masses", i, "x"), m.x) for i, m in enumerate(self.frame.masses)),
                *((("mounts", i, "x"), m.x) for i, m in enumerate(self.mounts)),
                (("rotor", "x"), self.rotor.x),
                *((("excitations", i, "x"), e.x) for i, e in enumerate(self.excitations)),
            ],
            mount_x=[m.x for m in self.mounts],
            mount_groups=[m.group for m in self.mounts],
            waiver_excitations=[w.excitation for w in self.waivers],
            choices=[(c.name, c.x_options) for c in self.select.group],
        )
