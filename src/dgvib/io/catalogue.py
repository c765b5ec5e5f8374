"""Mount catalogues: the types `dgvib select` may choose from, one ``[[mount]]`` per type.

A catalogue file (TOML) looks like::

    format = 1                      # optional
    [catalogue]                     # optional
    name = "..."
    source = "..."

    [[mount]]
    name = "C40"
    stiffness = "2.6 kN/mm"         # vertical DYNAMIC stiffness of one mount
    stiffness_lateral = "1.3 kN/mm"      # optional; along its own y and x axes: required
    stiffness_longitudinal = "1.3 kN/mm" # for a spatial machine (every mount gives y)
    dynamic_ratio = 1.3             # or static_stiffness = "2.0 kN/mm"
    loss_factor = 0.1
    rated_load = "40 kN"            # static
    max_deflection = "20 mm"        # static
    max_load = "60 kN"              # optional peak (the load cases' peak cases); default rated_load
    cost = 420                      # any currency, plain number

Quantities are plain numbers in SI (N/m, N, m) or strings with a unit, exactly as in
machine files. The lateral and longitudinal stiffness are those of ``[[mounts]]`` in a spatial
machine file (docs/model.md §9): `dgvib select` needs them of every type a spatial machine
may get (:meth:`CatalogueMount.require_spatial`), and ignores them for one analysed in the
vertical plane. Errors are :class:`~dgvib.errors.InputError` with file, key and line,
e.g. ``mount[3].rated_load``.
"""

from __future__ import annotations

import hashlib
import math
import os
from typing import Annotated, Any, Literal

from pydantic import BeforeValidator, Field, PrivateAttr, StrictStr, model_validator
from pydantic_core import PydanticCustomError

from dgvib.errors import InputError
from dgvib.io.loader import parse, read_bytes, validate_as
from dgvib.io.locate import line_of
from dgvib.io.machine import MAX_ITEMS, KeyedError, Name, Source, _Factor, _q, _Table, toml_type

__all__ = [
    "DEFAULT_DYNAMIC_RATIO",
    "Catalogue",
    "CatalogueInfo",
    "CatalogueMount",
    "load_catalogue",
    "loads_catalogue",
    "merge",
]

#: Dynamic / static stiffness ratio assumed when a type gives neither
#: ``static_stiffness`` nor ``dynamic_ratio``: the middle of the 1.2–1.4 that
#: isolator makers give for rubber (docs/standards.md §3.1, "Frequency separation and
#: isolation practice").
DEFAULT_DYNAMIC_RATIO = 1.3

#: Bounds of a dynamic / static stiffness ratio, given or implied.
MIN_DYNAMIC_RATIO = 1.0
MAX_DYNAMIC_RATIO = 5.0


def _plain_number(value: Any) -> float:
    """A cost: an int or float, not a string (a currency is not a unit pint knows)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        shown = f" {value!r}" if isinstance(value, (str, bool)) else ""
        raise PydanticCustomError(
            "dgvib",
            "{message}",
            {"message": f"expected a plain number (in any currency), got {toml_type(value)}{shown}"},
        )
    try:
        return float(value)
    except OverflowError:
        raise PydanticCustomError("dgvib", "{message}", {"message": f"number too large: {str(value)[:20]}…"}) from None


Cost = Annotated[
    float,
    BeforeValidator(_plain_number, json_schema_input_type=float),
    Field(ge=0, allow_inf_nan=False, description="Price of ONE mount, any currency (plain number)"),
]
Text = Annotated[StrictStr, Field(max_length=10_000)]


class CatalogueInfo(_Table):
    """``[catalogue]``: what the catalogue is and where its figures come from."""

    name: Text | None = Field(default=None, description="Name of the catalogue")
    description: Text | None = Field(default=None, description="Free text")
    source: Text | None = Field(default=None, description="Where the figures come from (maker, document, date)")


class CatalogueMount(_Table):
    """``[[mount]]``: one mount type of a catalogue, figures for ONE mount."""

    name: Name = Field(description="Type name, unique across the catalogue")
    stiffness: _q("stiffness", "Vertical dynamic stiffness of ONE mount", gt=0)  # type: ignore[valid-type]
    stiffness_lateral: (
        _q("stiffness", "Dynamic stiffness of ONE mount along its own y axis (spatial analysis)", gt=0) | None  # type: ignore[valid-type]
    ) = None
    stiffness_longitudinal: (
        _q("stiffness", "Dynamic stiffness of ONE mount along its own x axis (spatial analysis)", gt=0) | None  # type: ignore[valid-type]
    ) = None
    static_stiffness: _q("stiffness", "Vertical static stiffness of ONE mount (or give dynamic_ratio)", gt=0) | None = (  # type: ignore[valid-type]
        None  # type: ignore[valid-type]
    )
    dynamic_ratio: (
        _q(  # type: ignore[valid-type]
            "dimensionless",
            f"Dynamic / static stiffness (or give static_stiffness); {DEFAULT_DYNAMIC_RATIO} when neither is given",
            ge=MIN_DYNAMIC_RATIO,
            le=MAX_DYNAMIC_RATIO,
        )
        | None
    ) = None
    loss_factor: _q("dimensionless", "Loss factor η of the rubber, C(1 + iη)", ge=0, le=10) = 0.0  # type: ignore[valid-type]
    rated_load: _q("force", "Rated static load of ONE mount", gt=0)  # type: ignore[valid-type]
    max_deflection: _q("length", "Largest allowed static deflection", gt=0)  # type: ignore[valid-type]
    max_load: (
        _q("force", "Largest peak compression load of ONE mount, for the peak load cases (default: rated_load)", gt=0)  # type: ignore[valid-type]
        | None
    ) = None  # type: ignore[valid-type]
    tolerance: (
        _q("dimensionless", "Manufacturing tolerance of the dynamic stiffness, ± (0.15 for ±15 %)", ge=0, le=0.5) | None  # type: ignore[valid-type]
    ) = None  # type: ignore[valid-type]
    stiffness_factors: list[_Factor] | None = Field(  # type: ignore[valid-type]
        default=None, min_length=1, max_length=16, description="Multipliers of the dynamic stiffness to cover"
    )
    cost: Cost | None = None
    description: Text | None = Field(default=None, description="Free text")
    #: The catalogue file and the index of this ``[[mount]]`` in it (for messages).
    _origin: tuple[Source | None, int] = PrivateAttr(default=(None, 0))

    @model_validator(mode="after")
    def _one_static_form(self) -> CatalogueMount:
        if self.max_load is not None and self.max_load < self.rated_load:
            raise KeyedError(
                ("max_load",), f"is below rated_load ({self.rated_load:g} N): a peak limit is at least the static one"
            )
        if self.static_stiffness is not None and self.dynamic_ratio is not None:
            raise KeyedError(("dynamic_ratio",), "give either static_stiffness or dynamic_ratio, not both")
        if self.static_stiffness is not None:
            ratio = self.stiffness / self.static_stiffness
            if not MIN_DYNAMIC_RATIO <= ratio <= MAX_DYNAMIC_RATIO:
                raise KeyedError(
                    ("static_stiffness",),
                    f"implies a dynamic / static stiffness ratio of {ratio:.3g} (stiffness {self.stiffness:g} N/m / "
                    f"static_stiffness {self.static_stiffness:g} N/m); it must lie between "
                    f"{MIN_DYNAMIC_RATIO:g} and {MAX_DYNAMIC_RATIO:g} (rubber: 1.2–1.4)",
                )
        return self

    @property
    def peak_load(self) -> float:
        """The largest compression of ONE mount in a peak load case: max_load, or rated_load without one. [N]"""
        return float(self.max_load if self.max_load is not None else self.rated_load)

    @property
    def ratio(self) -> float:
        """Dynamic / static stiffness ratio, given, implied or the default 1.3. [–]"""
        if self.static_stiffness is not None:
            return self.stiffness / self.static_stiffness
        return self.dynamic_ratio if self.dynamic_ratio is not None else DEFAULT_DYNAMIC_RATIO

    @property
    def static(self) -> float:
        """Static stiffness of ONE mount, for static loads and deflections. [N/m]

        ``static_stiffness`` when the catalogue gives it, otherwise ``stiffness /
        dynamic_ratio``, the ratio defaulting to :data:`DEFAULT_DYNAMIC_RATIO` (1.3).
        Rubber is stiffer under vibration than under a steady load: the rubber
        dynamic / static stiffness ratio is 1.2–1.4 (isolator makers' guidance, as
        listed in docs/standards.md §3.1, "Frequency separation and isolation practice"); 1.3
        is the middle of that range, not a property of any particular compound.
        """
        if self.static_stiffness is not None:
            return self.static_stiffness
        return self.stiffness / (self.dynamic_ratio if self.dynamic_ratio is not None else DEFAULT_DYNAMIC_RATIO)

    def attach_origin(self, source: Source | None, index: int) -> None:
        """Record the catalogue file this type was read from and its ``[[mount]]`` index in it (for messages)."""
        self._origin = (source, index)

    def require_spatial(self) -> None:
        """InputError (E003, naming the catalogue file, key and line) unless this type gives its lateral and
        longitudinal stiffness, which the spatial analysis of a machine whose mounts give y needs."""
        missing = [k for k in ("stiffness_lateral", "stiffness_longitudinal") if getattr(self, k) is None]
        if not missing:
            return
        source, i = self._origin
        key = ("mount", i, missing[0])
        lines = source.lines if source is not None else {}
        raise InputError(
            f"type {self.name!r} has no {' and no '.join(missing)}: the machine is analysed in space (its mounts give "
            "y), so every type its groups may get needs stiffness_lateral and stiffness_longitudinal (ONE mount "
            "along its own y and x axes); give them, or restrict the groups' types in [[select.group]]",
            file=source.file if source is not None else "<catalogue>",
            key=f"mount[{i}].{missing[0]}",
            line=line_of(lines, key),  # the key, or (absent) its [[mount]] table
            code="E003",
        )

    def data(self) -> dict[str, float | None]:
        """The figures `dgvib select` uses, in SI (static stiffness in effect, not its form)."""
        return {
            "stiffness": self.stiffness,
            "stiffness_lateral": self.stiffness_lateral,
            "stiffness_longitudinal": self.stiffness_longitudinal,
            "static": self.static,
            "loss_factor": self.loss_factor,
            "rated_load": self.rated_load,
            "max_deflection": self.max_deflection,
            "max_load": self.max_load,
            "cost": self.cost,
        }


def _name_problems(names: list[str | None]) -> list[tuple[tuple[str | int, ...], str]]:
    """Each mount type named once (None: a name that does not read)."""
    seen: dict[str, int] = {}
    out: list[tuple[tuple[str | int, ...], str]] = []
    for i, name in enumerate(names):
        if name is None:
            continue
        if name in seen:
            out.append((("mount", i, "name"), f"duplicate type name {name!r}: mount[{seen[name]}] has the same name"))
        seen.setdefault(name, i)
    return out


class Catalogue(_Table):
    """A mount catalogue file (format 1): mount types by name."""

    format: Literal[1] = Field(default=1, description="Format version of the catalogue")
    catalogue: CatalogueInfo = Field(default_factory=CatalogueInfo, description="What the catalogue is")
    mount: list[CatalogueMount] = Field(min_length=1, max_length=MAX_ITEMS, description="Mount types, one table each")
    _source: Source | None = PrivateAttr(default=None)

    def attach_source(self, source: Source) -> None:
        """Record the file this was read from: for messages (key → line) and provenance (SHA-256)."""
        self._source = source
        for i, m in enumerate(self.mount):
            m.attach_origin(source, i)

    @model_validator(mode="after")
    def _unique_names(self) -> Catalogue:
        problems = _name_problems([m.name for m in self.mount])
        if problems:
            (key, message), *rest = problems
            raise KeyedError(key, message, tuple(KeyedError(k, m) for k, m in rest))
        return self

    @staticmethod
    def raw_problems(document: dict[str, Any]) -> list[tuple[tuple[str | int, ...], str]]:
        """Type names unique and one static form per type, judged on raw values (beside invalid keys)."""
        entries = document.get("mount")
        if not isinstance(entries, list):
            return []
        tables = [e if isinstance(e, dict) else {} for e in entries]
        out = _name_problems([t.get("name") if isinstance(t.get("name"), str) else None for t in tables])
        out += [
            (("mount", i, "dynamic_ratio"), "give either static_stiffness or dynamic_ratio, not both")
            for i, t in enumerate(tables)
            if "static_stiffness" in t and "dynamic_ratio" in t
        ]
        return out

    @property
    def source(self) -> Source | None:
        """The file this catalogue was loaded from, if any."""
        return self._source

    @property
    def types(self) -> dict[str, CatalogueMount]:
        """Mount types by name, in file order."""
        return {m.name: m for m in self.mount}


def load_catalogue(path: str | os.PathLike[str]) -> Catalogue:
    """Read and validate a mount catalogue (TOML, format 1).

    Raises
    ------
    InputError
        Naming the file, the key (e.g. ``mount[3].rated_load``) and the line of the
        first problem.
    """
    name = os.fspath(path)
    return loads_catalogue(read_bytes(name), file=name)


def loads_catalogue(data: bytes | str, file: str = "<string>") -> Catalogue:
    """Validate a mount catalogue given as TOML bytes or text."""
    raw = data.encode() if isinstance(data, str) else data
    document, text = parse(raw, file)
    catalogue = validate_as(Catalogue, document, text, file)
    catalogue.attach_source(Source(file, hashlib.sha256(raw).hexdigest(), text))
    return catalogue


def merge(catalogues: list[Catalogue]) -> dict[str, CatalogueMount]:
    """Mount types of several catalogues by name, in order of first appearance.

    A type listed in more than one catalogue is taken once when its figures agree
    (:meth:`CatalogueMount.data`: dynamic and effective static stiffness, loss
    factor, rated load, maximum deflection, cost; descriptions may differ).

    Raises
    ------
    InputError
        When one type name has different figures in two catalogues; it names both
        files, and points at the second one's entry.
    """
    merged: dict[str, CatalogueMount] = {}
    origin: dict[str, tuple[Catalogue, int]] = {}
    for cat in catalogues:
        for i, m in enumerate(cat.mount):
            if m.name not in merged:
                merged[m.name] = m
                origin[m.name] = (cat, i)
                continue
            first_cat, j = origin[m.name]
            differ = _differences(merged[m.name], m)
            if differ:
                first = _file(first_cat)
                key = ("mount", i, "name")
                lines = cat.source.lines if cat.source is not None else {}
                raise InputError(
                    f"type {m.name!r} is also in {first} (mount[{j}]) with different figures: {'; '.join(differ)}. "
                    f"Rename one of them, or remove one of the two catalogues",
                    file=_file(cat),
                    key=f"mount[{i}].name",
                    line=line_of(lines, key),
                )
    return merged


def _differences(a: CatalogueMount, b: CatalogueMount) -> list[str]:
    units = {
        "stiffness": "N/m",
        "stiffness_lateral": "N/m",
        "stiffness_longitudinal": "N/m",
        "static": "N/m",
        "rated_load": "N",
        "max_deflection": "m",
        "max_load": "N",
    }
    out = []
    for field, x in a.data().items():
        y = b.data()[field]
        same = x == y or (field == "static" and x is not None and y is not None and math.isclose(x, y, rel_tol=1e-12))
        if not same:
            label = "static stiffness" if field == "static" else field
            unit = f" {units[field]}" if field in units else ""
            out.append(f"{label} {_show(x)}{unit} vs {_show(y)}{unit}")
    return out


def _show(value: float | None) -> str:
    return "not given" if value is None else f"{value:g}"


def _file(cat: Catalogue) -> str:
    return cat.source.file if cat.source is not None else "<catalogue>"
