"""The machine description, format 1, as a validated model.

One source of truth: this model validates TOML files and notebooks' input
alike. Quantities are stored as floats in the unit the format documents: SI
(m, kg, N/m, N·m², Hz), except shaft speeds in rpm and balance grades in mm/s,
which :mod:`dgvib.model.mounted` converts where it builds the model.
Unknown keys are errors, so a typo is never silently ignored.
"""

from __future__ import annotations

import datetime as dt
import difflib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import cached_property, partial
from typing import TYPE_CHECKING, Annotated, Any, Literal

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    PrivateAttr,
    StrictStr,
    WithJsonSchema,
    model_validator,
)
from pydantic_core import PydanticCustomError

from dgvib.io.units import KINDS, convert
from dgvib.physics.criteria import DEFAULT_ISOLATION_RATIO, DEFAULT_LEVEL_DIFFERENCE, DEFAULT_SEPARATION, RULES_BY_CODE

#: Name of the rotor-unbalance excitation (1× shaft speed) in checks and messages.
ROTOR = "rotor 1×"

#: Longest array accepted (stations, sections, mounts, masses): far above any
#: real frame, low enough that a runaway generated file is refused quickly.
MAX_ITEMS = 10_000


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


def raw_cross_field(document: dict[str, Any]) -> list[tuple[tuple[str | int, ...], str]]:
    """(key path, message) for the cross-field rules the raw values already decide: names unique
    (mounts, lumped masses, excitations) and positions on the frame. Values that do not read
    are left to their own errors. The messages are those of :class:`Machine`'s rules."""
    out: list[tuple[tuple[str | int, ...], str]] = []
    frame = document.get("frame") if isinstance(document.get("frame"), dict) else {}
    tables: list[tuple[str, tuple[str, ...], Any]] = [
        ("mounts", ("mounts",), document.get("mounts")),
        ("frame.masses", ("frame", "masses"), frame.get("masses")),
        ("excitations", ("excitations",), document.get("excitations")),
    ]
    for table, path, entries in tables:
        first: dict[str, int] = {}
        for i, entry in enumerate(entries if isinstance(entries, list) else []):
            name = entry.get("name") if isinstance(entry, dict) else None
            if not isinstance(name, str):
                continue
            if table == "excitations" and name == ROTOR:
                out.append(
                    ((*path, i, "name"), f"{name!r} is the name dgvib gives the rotor unbalance; choose another")
                )
            elif name in first:
                message = f"{name!r} is already the name of {table}[{first[name]}]; names must be unique"
                out.append(((*path, i, "name"), message))
            first.setdefault(name, i)
    stations = [_raw_length(v) for v in frame.get("stations", [])] if isinstance(frame.get("stations"), list) else []
    if len(stations) < 2 or any(v is None for v in stations):
        return out
    lo, hi = float(stations[0] or 0.0), float(stations[-1] or 0.0)
    slack = 1e-9 * abs(hi - lo)
    for table, path, entries in [*tables, ("rotor", ("rotor",), [document.get("rotor")])]:
        for i, entry in enumerate(entries if isinstance(entries, list) else []):
            x = _raw_length(entry.get("x")) if isinstance(entry, dict) else None
            key: tuple[str | int, ...] = (*path, "x") if table == "rotor" else (*path, i, "x")
            if x is not None and not lo - slack <= x <= hi + slack:
                out.append((key, f"x = {x:g} m is outside the frame, which spans {lo:g} m to {hi:g} m"))
    return out


def _raw_length(value: Any) -> float | None:
    """A raw length [m]: a number, or a string with a unit; None when it does not read."""
    if isinstance(value, bool):
        return None
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, str):
        try:
            return float(_quantity("length")(value))
        except Exception:
            return None
    return None


def _fail(key: tuple[str | int, ...], message: str) -> None:
    raise KeyedError(key, message)


def _all_of(checks: Sequence[Callable[[], None]]) -> None:
    """Run every check; raise one KeyedError carrying every problem found (none: return)."""
    found: list[KeyedError] = []
    for check in checks:
        try:
            check()
        except KeyedError as err:
            found.extend((err, *err.others))
    if found:
        raise KeyedError(found[0].key, found[0].message, tuple(found[1:]))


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


class LumpedMass(_Table):
    """``[[frame.masses]]``: a lumped mass on the frame (generator rotor, flywheel...)."""

    name: Name = Field(description="Name of the mass")
    x: Length = Field(description="Position of its centre")
    mass: _q("mass", "Mass", gt=0)  # type: ignore[valid-type]
    inertia: _q("inertia", "Pitch inertia about its own centre", ge=0) = 0.0  # type: ignore[valid-type]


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

    @model_validator(mode="after")
    def _sections(self) -> Frame:
        for i in range(1, len(self.stations)):
            if not self.stations[i] > self.stations[i - 1]:
                raise KeyedError(
                    ("stations", i),
                    f"stations must be strictly increasing: {self.stations[i]:g} m follows {self.stations[i - 1]:g} m",
                )
        sections = len(self.stations) - 1
        for key in ("mass_per_length", "bending_stiffness"):
            n = len(getattr(self, key))
            if n != sections:
                raise KeyedError(
                    (key,), f"has {n} values; expected {sections}, one per section between the {sections + 1} stations"
                )
        return self

    @property
    def length(self) -> float:
        """Frame length. [m]"""
        return self.stations[-1] - self.stations[0]


class Mount(_Table):
    """``[[mounts]]``: identical resilient mounts at one position along the frame."""

    name: Name = Field(description="Name of the mount position")
    x: Length = Field(description="Position [m]")
    stiffness: (
        _q("stiffness", "Vertical dynamic stiffness of ONE mount; may be left to `dgvib select` in a group", gt=0)
        | None
    ) = None  # type: ignore[valid-type]
    count: Count = Field(default=1, description="Number of identical mounts at this x (port + starboard)")
    loss_factor: _q("dimensionless", "Loss factor η of the rubber, C(1 + iη)", ge=0, le=10) = 0.0  # type: ignore[valid-type]
    group: Name | None = Field(
        default=None, description="Entries of one group get the same mount type in `dgvib select`"
    )
    type: Name | None = Field(
        default=None, description="Catalogue type name of the mount (informational; `dgvib select --write` fills it)"
    )
    static_stiffness: (
        _q("stiffness", "Static stiffness of ONE mount, for the static loads and deflections", gt=0) | None
    ) = None  # type: ignore[valid-type]
    rated_load: _q("force", "Rated static load of ONE mount", gt=0) | None = None  # type: ignore[valid-type]
    max_deflection: _q("length", "Largest allowed static deflection", gt=0) | None = None  # type: ignore[valid-type]

    @model_validator(mode="after")
    def _stiffness_or_group(self) -> Mount:
        if self.stiffness is None and self.group is None:
            raise KeyedError(
                ("stiffness",), "required key is missing (or give a group to choose the type with `dgvib select`)"
            )
        return self


class Rotor(_Table):
    """``[rotor]``: the generator rotor whose unbalance excites the set."""

    speed: _q("speed", "Shaft speed", ge=1, le=1e6)  # type: ignore[valid-type]
    x: Length = Field(description="Where the unbalance force acts (x_f)")
    unbalance: _q("unbalance", "Residual unbalance U = m_u·e", gt=0) | None = None  # type: ignore[valid-type]
    mass: _q("mass", "Rotor mass, with balance_grade", gt=0) | None = None  # type: ignore[valid-type]
    balance_grade: (
        _q("balance_grade", "ISO 21940-11 balance grade G, with mass (default G 6.3 up to 950 rpm, G 2.5 above)", gt=0)
        | None
    ) = None  # type: ignore[valid-type]

    @model_validator(mode="after")
    def _one_unbalance_form(self) -> Rotor:
        graded = self.mass is not None or self.balance_grade is not None
        if self.unbalance is not None and graded:
            raise KeyedError(("unbalance",), "give either unbalance, or mass and balance_grade, not both")
        if self.unbalance is None and not graded:
            raise KeyedError(("unbalance",), "missing: give unbalance (kg·m), or mass (kg) and balance_grade (mm/s)")
        if graded and self.mass is None:
            raise KeyedError(("mass",), "missing: balance_grade needs the rotor mass")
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
    moment: _q("moment", "Amplitude (0-peak) of a pitching couple M0, e.g. an engine free couple", gt=0) | None = None  # type: ignore[valid-type]
    x: Length | None = Field(
        default=None, description="Where the force or couple acts (a couple: the engine's crankshaft centre)"
    )
    speed_law: Literal["constant", "quadratic"] = Field(
        default="constant",
        description="How the amplitude varies with shaft speed in `dgvib sweep`: constant, or quadratic (inertia forces and free couples, ∝ n²)",
    )

    @model_validator(mode="after")
    def _one_form(self) -> Excitation:
        if (self.order is None) == (self.frequency is None):
            raise KeyedError(("order",), "give exactly one of order or frequency")
        if self.force is not None and self.moment is not None:
            raise KeyedError(("moment",), "give either force or moment, not both (use two [[excitations]])")
        if (self.force is not None or self.moment is not None) and self.x is None:
            raise KeyedError(("x",), f"missing: where the {'force' if self.force is not None else 'moment'} acts")
        if self.x is not None and self.force is None and self.moment is None:
            raise KeyedError(("x",), "x is only used with force or moment")
        return self

    @property
    def loaded(self) -> bool:
        """True when the excitation is a load, not only a frequency."""
        return self.force is not None or self.moment is not None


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


class Model(_Table):
    """``[model]``: how the frame is reduced."""

    bending_modes: Annotated[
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
    ] = Field(
        default="auto",
        description=(
            'Free-free bending modes in the reduced model: "auto" keeps every mode whose mounted frequency lies below '
            "1.5 × (1 + separation) × the highest excitation; N keeps N (1 = the paper's 3-DOF model, N + 2 coordinates)"
        ),
    )


class Criteria(_Table):
    """``[criteria]``: acceptance criteria."""

    separation: _q(
        "dimensionless", "Required relative separation of every natural frequency from every excitation", gt=0, lt=1
    ) = DEFAULT_SEPARATION  # type: ignore[valid-type]
    isolation_ratio: _q("dimensionless", "Required rotor frequency / rigid-body frequency", gt=0, le=100) = (
        DEFAULT_ISOLATION_RATIO  # type: ignore[valid-type]
    )
    max_level_difference: _q(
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
        if self.code not in RULES_BY_CODE:
            hint = difflib.get_close_matches(self.code, list(RULES_BY_CODE), n=1, cutoff=0.5)
            extra = f" (did you mean '{hint[0]}'?)" if hint else f"; codes are {', '.join(RULES_BY_CODE)}"
            raise KeyedError(("code",), f"unknown check code '{self.code}'{extra}")
        if not self.reason.strip():
            raise KeyedError(("reason",), "must say why the failure is acceptable")
        return self


class Machine(_Table):
    """A resiliently mounted generating set, as described by a machine file (format 1)."""

    format: Literal[1] = Field(default=1, description="Format version of the machine description")
    machine: MachineInfo
    frame: Frame
    mounts: list[Mount] = Field(min_length=1, max_length=MAX_ITEMS, description="Mount positions")
    rotor: Rotor
    excitations: list[Excitation] = Field(default_factory=list, max_length=1000, description="Further excitations")
    model: Model = Field(default_factory=Model, description="Reduced-model options")
    criteria: Criteria = Field(default_factory=Criteria, description="Acceptance criteria")
    waivers: list[Waiver] = Field(default_factory=list, max_length=1000, description="Signed-off exceptions")
    select: Select = Field(default_factory=Select, description="Design space for `dgvib select`")
    _source: Source | None = PrivateAttr(default=None)

    def attach_source(self, source: Source) -> None:
        """Record the file this was read from: for messages (key → line) and provenance (SHA-256)."""
        self._source = source

    @property
    def source(self) -> Source | None:
        """The file this description was loaded from, if any."""
        return self._source

    @model_validator(mode="after")
    def _on_frame(self) -> Machine:
        # Every cross-field rule, each problem reported (not only the first).
        _all_of(
            [
                *(partial(self._require_on_frame, key, x) for key, x in self._placed()),
                self._check_unique_names,
                self._check_waiver_excitations,
                self._check_select_groups,
                self._check_pitch_restrained,
            ]
        )
        return self

    def _check_pitch_restrained(self) -> None:
        xs = [m.x for m in self.mounts]
        if max(xs) - min(xs) <= self._slack:
            raise KeyedError(
                ("mounts",),
                f"all mounts stand at x = {xs[0]:g} m, so nothing restrains pitch; place mounts at two or more positions",
            )

    @property
    def _slack(self) -> float:
        """How far outside the frame a position may lie and still count as on it (round-off). [m]"""
        return 1e-9 * (self.frame.stations[-1] - self.frame.stations[0])

    def _require_on_frame(self, key: tuple[str | int, ...], x: float) -> None:
        lo, hi = self.frame.stations[0], self.frame.stations[-1]
        if not lo - self._slack <= x <= hi + self._slack:
            raise KeyedError(key, f"x = {x:g} m is outside the frame, which spans {lo:g} m to {hi:g} m")

    def _placed(self) -> list[tuple[tuple[str | int, ...], float]]:
        """Where lumped masses, mounts, the rotor and loads stand: each must be on the frame."""
        return [
            *((("frame", "masses", i, "x"), m.x) for i, m in enumerate(self.frame.masses)),
            *((("mounts", i, "x"), m.x) for i, m in enumerate(self.mounts)),
            (("rotor", "x"), self.rotor.x),
            *((("excitations", i, "x"), e.x) for i, e in enumerate(self.excitations) if e.x is not None),
        ]

    def _check_unique_names(self) -> None:
        """Mounts, lumped masses and excitations are named once each: reports and waivers refer to them by name."""
        tables: list[tuple[str, list[str], set[str]]] = [
            ("mounts", [m.name for m in self.mounts], set()),
            ("frame.masses", [m.name for m in self.frame.masses], set()),
            ("excitations", [e.name for e in self.excitations], {ROTOR}),
        ]
        checks: list[Callable[[], None]] = []
        for table, names, reserved in tables:
            first: dict[str, int] = {}
            for i, name in enumerate(names):
                key: tuple[str | int, ...] = (*table.split("."), i, "name")
                if name in reserved:
                    message = f"{name!r} is the name dgvib gives the rotor unbalance; choose another"
                    checks.append(partial(_fail, key, message))
                elif name in first:
                    message = f"{name!r} is already the name of {table}[{first[name]}]; names must be unique"
                    checks.append(partial(_fail, key, message))
                first.setdefault(name, i)
        _all_of(checks)

    def _check_waiver_excitations(self) -> None:
        names = {e.name for e in self.excitations} | {ROTOR}
        for i, w in enumerate(self.waivers):
            if w.excitation is not None and w.excitation not in names:
                raise KeyedError(
                    ("waivers", i, "excitation"),
                    f"no excitation named {w.excitation!r}; names are {', '.join(sorted(names))}",
                )

    def _check_select_groups(self) -> None:
        """Each [[select.group]] names a mount group once, with one on-frame x per entry in every option."""
        groups: dict[str, list[int]] = {}
        for i, m in enumerate(self.mounts):
            groups.setdefault(m.group or f"#{i}", []).append(i)
        seen: set[str] = set()
        for j, choice in enumerate(self.select.group):
            where: tuple[str | int, ...] = ("select", "group", j)
            if choice.name in seen:
                raise KeyedError((*where, "name"), f"group {choice.name!r} appears twice in [[select.group]]")
            seen.add(choice.name)
            if choice.name not in groups:
                known = ", ".join(sorted(g for g in groups if not g.startswith("#"))) or "none"
                raise KeyedError(
                    (*where, "name"), f"no [[mounts]] entry has group = {choice.name!r}; groups are {known}"
                )
            for k, option in enumerate(choice.x_options or []):
                size = len(groups[choice.name])
                if len(option) != size:
                    raise KeyedError(
                        (*where, "x_options", k),
                        f"has {len(option)} positions; group {choice.name!r} has {size} [[mounts]] entries",
                    )
                for x in option:
                    self._require_on_frame((*where, "x_options", k), x)
