"""JSON Schema of the machine description (format 1), for editors and CI validators.

One source of truth: the schema is generated from :class:`dgvib.io.machine.Machine`
(``Machine.model_json_schema()``) and post-processed so that the tools people point at
a TOML file accept it:

- Taplo / Even Better TOML (a ``#:schema ./dgvib.schema.json`` line gives completion
  and inline errors; its validator is a Rust JSON Schema implementation) and
  ``check-jsonschema`` (Python ``jsonschema``, reads TOML natively);
- so: JSON Schema draft-07, ``definitions`` instead of ``$defs``, ``enum`` instead of
  ``const``, no ``null`` branches (TOML has no null), pydantic's leaked ``gt``/``ge``/
  ``lt``/``le`` on quantities turned into ``exclusiveMinimum``/``minimum``/... of the
  number branch, and ``additionalProperties: false`` on every table.

A quantity is ``anyOf`` a number (in the unit the description names) or a string
"<number> <unit>" (``"4.5 kN/mm"``). The string form is checked only for its shape:
pint decides the unit and its dimension when dgvib reads the file.

Native TOML dates (``waivers.expires = 2027-06-30``) appear as ``{"type": "string",
"format": "date"}``: check-jsonschema turns TOML dates into ISO strings
(``date.isoformat()``) before validating, and Taplo hands them to its validator as
RFC 3339 strings, so a native date and a quoted ``"2027-06-30"`` both validate.

Rules that pydantic cannot put in a schema but JSON Schema can express are added
here, each one mirroring a model validator (tests check both agree): the two
unbalance forms of ``[rotor]``, a ``stiffness`` or a ``group`` on each ``[[mounts]]``
entry, ``order`` xor ``frequency`` of ``[[excitations]]``, at
most one of its ``force``, ``moment`` and ``torque`` and ``moment_axis`` only with a
``moment``, the known check codes of ``[[waivers]] code``; and the spatial analysis
(:func:`dgvib.io.machine.spatial_problems`): ``y`` on every mount or on none, with ``y``
a ``count`` of 1 or 2 and a pair at y > 0, every spatial mount with its lateral and
longitudinal stiffness (unless a group leaves it to `dgvib select`), and without ``y``
no lateral stiffness, a mount's ``z`` and ``inclination`` 0, no torque and no yaw couple.
A quantity string is checked for its shape only, so the number rules (y > 0, z = 0)
hold for plain numbers. Rules JSON Schema cannot express (stations increasing, one
value per section, positions on the frame) stay in the model.
"""

from __future__ import annotations

import copy
import json
import typing
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from pydantic import BaseModel

__all__ = ["DRAFT", "QUANTITY_PATTERN", "machine_schema", "schema_text"]

DRAFT = "http://json-schema.org/draft-07/schema#"

_NUMBER = r"(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
#: A unit starts with something that cannot continue the number (a letter, "/", "(", "%" ...).
_UNIT = r"\s*[^\s\d.+\-eE].*"


def _pattern(signed: bool, unit_required: bool) -> str:
    sign = "[-+]?" if signed else r"\+?"
    unit = _UNIT if unit_required else f"(?:{_UNIT})?"
    return rf"^\s*{sign}{_NUMBER}{unit}$"


#: Shape of a quantity string, "<number> <unit>": "720 rpm", "4.5 kN/mm", "2e9 N*m^2".
QUANTITY_PATTERN = _pattern(signed=True, unit_required=True)

_BOUNDS = {"gt": "exclusiveMinimum", "ge": "minimum", "lt": "exclusiveMaximum", "le": "maximum"}
_NUMBER_AND_STRING = [{"type": "number"}, {"type": "string"}]


#: The kinds of file dgvib reads, for ``dgvib schema --kind``.
KINDS_OF_FILE = ("machine", "catalogue", "settings")


def machine_schema() -> dict[str, Any]:
    """The JSON Schema (draft-07) of a machine description, as a fresh dict."""
    return file_schema("machine")


def file_schema(kind: str = "machine") -> dict[str, Any]:
    """The JSON Schema (draft-07) of a machine description, a mount catalogue or a settings file."""
    from dgvib.io.catalogue import Catalogue
    from dgvib.io.machine import Machine
    from dgvib.io.settings import SettingsFile

    choices: dict[str, tuple[type[BaseModel], str]] = {
        "machine": (Machine, "dgvib machine description, format 1"),
        "catalogue": (Catalogue, "dgvib mount catalogue, format 1"),
        "settings": (SettingsFile, "dgvib project settings (dgvib.toml, or [tool.dgvib] of pyproject.toml)"),
    }
    model, title = choices[kind]
    raw = model.model_json_schema(ref_template="#/definitions/{model}")
    models = _models(model)
    definitions = raw.pop("$defs", {})
    # A frequency table is written out where a key takes one (:func:`_frequency_table`), not referenced.
    definitions.pop(TABLE_INPUT, None)

    schema: dict[str, Any] = {"$schema": DRAFT}
    root = _table(raw, model, definitions)
    root["title"] = title
    schema.update(root)
    schema["definitions"] = {
        name: _table(node, models[name], definitions) for name, node in sorted(definitions.items())
    }
    if kind == "machine":
        _add_rules(schema)
    return schema


def schema_text(kind: str = "machine") -> str:
    """:func:`file_schema` as JSON text: indented, keys sorted, one trailing newline."""
    return json.dumps(file_schema(kind), indent=2, sort_keys=True) + "\n"


# --------------------------------------------------------------------------- tables


def _table(node: dict[str, Any], model: type, definitions: dict[str, Any]) -> dict[str, Any]:
    """A model's object schema, made draft-07 and editor friendly."""
    out = {k: v for k, v in node.items() if k != "properties"}
    out["description"] = _clean(out.get("description", ""))
    out["additionalProperties"] = False
    properties = {}
    for key, prop in node.get("properties", {}).items():
        field = model.model_fields[key]  # type: ignore[attr-defined]
        properties[key] = _property(key, prop, field, definitions)
    out["properties"] = properties
    required = out.get("required")
    if required:
        out["x-taplo"] = {"initKeys": list(required)}
    return out


def _property(key: str, prop: dict[str, Any], field: Any, definitions: dict[str, Any]) -> dict[str, Any]:
    prop = _drop_null(copy.deepcopy(prop))
    kind = _kind(field.annotation, field.metadata)
    if "$ref" in prop:
        target = definitions[prop["$ref"].rsplit("/", 1)[1]]
        prop.setdefault("title", key.replace("_", " ").title())
        prop.setdefault("description", _clean(target.get("description", "")))
    if "const" in prop:
        prop["enum"] = [prop.pop("const")]
    if _takes_table(prop):
        prop = _frequency_table(prop, kind)
    elif _is_quantity(prop):
        prop = _quantity(prop, kind)
    elif prop.get("type") == "array" and _is_quantity(prop.get("items", {})):
        prop["items"] = _quantity(prop["items"], kind)
    else:
        _bounds(prop, prop)
    if kind is not None and "[" not in prop.get("description", ""):
        prop["description"] = f"{prop.get('description', key)} [{kind.label}]".strip()
    prop.setdefault("title", key.replace("_", " ").title())
    return prop


def _drop_null(prop: dict[str, Any]) -> dict[str, Any]:
    """``anyOf: [X, {"type": "null"}]`` (an optional key) -> X; TOML has no null."""
    options = prop.get("anyOf")
    if isinstance(options, list) and {"type": "null"} in options:
        rest = [o for o in options if o != {"type": "null"}]
        del prop["anyOf"]
        if prop.get("default", 0) is None:
            del prop["default"]
        if len(rest) == 1:
            inner = rest[0]
            merged = {**inner, **{k: v for k, v in prop.items() if k not in inner or k == "title"}}
            # the inner (annotated) description carries the unit; keep it unless the field has its
            # own (``y: Length | None = Field(description=...)``: the unit is added from its kind)
            if "description" in inner:
                merged["description"] = prop.get("description", inner["description"])
            return merged
        prop["anyOf"] = rest
    return prop


def _is_quantity(node: dict[str, Any]) -> bool:
    return node.get("anyOf") == _NUMBER_AND_STRING


def _quantity(node: dict[str, Any], kind: Any) -> dict[str, Any]:
    """Number in the documented unit, or a "<number> <unit>" string."""
    number: dict[str, Any] = {"type": "number"}
    _bounds(node, number)
    lower = number.get("minimum", number.get("exclusiveMinimum"))
    signed = lower is None or lower < 0
    unit_required = kind is None or kind.unit != ""
    string = {
        "type": "string",
        "pattern": _pattern(signed, unit_required),
        "maxLength": _max_quantity_length(),
    }
    out = {k: v for k, v in node.items() if k != "anyOf"}
    out["anyOf"] = [number, string]
    return out


#: The model of a frequency table as a file writes it (:class:`dgvib.io.machine._TableInput`).
TABLE_INPUT = "_TableInput"


def _takes_table(node: dict[str, Any]) -> bool:
    return any(o.get("$ref", "").endswith(f"/{TABLE_INPUT}") for o in node.get("anyOf", ()))


def _frequency_table(node: dict[str, Any], kind: Any) -> dict[str, Any]:
    """A mount property that is a quantity or a table ``{frequency = [...], value = [...]}`` of such quantities
    (:func:`dgvib.io.machine._dependent`): every number and string checked as the plain quantity's."""
    from dgvib.io.machine import MAX_TABLE_POINTS
    from dgvib.io.units import KINDS

    number = next(o for o in node["anyOf"] if o.get("type") == "number")
    short = {
        s: number[k] for s, k in _BOUNDS.items() if k in number
    }  # back to pydantic's gt/ge/…: _quantity moves them
    value = _quantity({"anyOf": copy.deepcopy(_NUMBER_AND_STRING), **short}, kind)
    frequency = _quantity({"anyOf": copy.deepcopy(_NUMBER_AND_STRING), "gt": 0}, KINDS["frequency"])

    def column(items: dict[str, Any], what: str) -> dict[str, Any]:
        return {"type": "array", "items": items, "minItems": 2, "maxItems": MAX_TABLE_POINTS, "description": what}

    table = {
        "type": "object",
        "additionalProperties": False,
        "required": ["frequency", "value"],
        "properties": {
            "frequency": column(frequency, "Frequencies of the measurement [Hz]"),
            "value": column(value, "The value at each frequency"),
        },
    }
    out = {k: v for k, v in node.items() if k != "anyOf"}
    out["anyOf"] = [*value["anyOf"], table]
    return out


def _bounds(source: dict[str, Any], target: dict[str, Any]) -> None:
    """Move pydantic's gt/ge/lt/le (left on nodes it cannot constrain) to draft-07 keywords."""
    for short, keyword in _BOUNDS.items():
        if short in source:
            target[keyword] = source.pop(short)


def _max_quantity_length() -> int:
    from dgvib.io.units import MAX_QUANTITY_LENGTH

    return MAX_QUANTITY_LENGTH


def _clean(text: str) -> str:
    """Docstring-style description -> plain text for an editor tooltip."""
    return " ".join(text.replace("``", "").split())


# --------------------------------------------------------------------------- model introspection


def _models(root: type) -> dict[str, type]:
    """Every pydantic model reachable from ``root``, by class name (the definitions' keys)."""
    from pydantic import BaseModel

    found: dict[str, type] = {}

    def visit(annotation: Any) -> None:
        if isinstance(annotation, type) and issubclass(annotation, BaseModel):
            if annotation.__name__ not in found:
                found[annotation.__name__] = annotation
                for field in annotation.model_fields.values():
                    visit(field.annotation)
            return
        for arg in typing.get_args(annotation):
            visit(arg)

    visit(root)
    return found


def _kind(annotation: Any, metadata: list[Any]) -> Any:
    """The :class:`~dgvib.io.units.Kind` of a quantity field, or None.

    Read from the closure of the BeforeValidator that ``model._q`` attaches, so a
    field whose own ``Field(description=...)`` hides the unit (``x``) still gets it.
    """
    from pydantic import BeforeValidator

    from dgvib.io.units import Kind

    for meta in [*metadata, *getattr(annotation, "__metadata__", ())]:
        if isinstance(meta, Kind):
            return meta
        if isinstance(meta, BeforeValidator):
            for cell in getattr(meta.func, "__closure__", None) or ():
                try:
                    value = cell.cell_contents
                except ValueError:  # empty cell
                    continue
                if isinstance(value, Kind):
                    return value
    for arg in typing.get_args(annotation):
        kind = _kind(arg, [])
        if kind is not None:
            return kind
    return None


# --------------------------------------------------------------------------- rules


def _add_rules(schema: dict[str, Any]) -> None:
    """Cross-field rules of the model validators that JSON Schema can express."""
    from dgvib.physics.criteria import RULES_BY_CODE

    defs = schema["definitions"]
    rotor = defs.get("Rotor")
    if rotor is not None:
        # exactly one form: unbalance, or mass (with balance_grade, default by speed)
        rotor["oneOf"] = [{"required": ["unbalance"]}, {"required": ["mass"]}]
        rotor["dependencies"] = {"balance_grade": ["mass"]}
    excitation = defs.get("Excitation")
    if excitation is not None:
        excitation["oneOf"] = [{"required": ["order"]}, {"required": ["frequency"]}]
        # at most one load (machine.excitation_problems); the axis only of a couple
        pairs = [["force", "moment"], ["force", "torque"], ["moment", "torque"]]
        excitation["not"] = {"anyOf": [{"required": pair} for pair in pairs]}
        excitation["dependencies"] = {"moment_axis": ["moment"]}
    mount = defs.get("Mount")
    if mount is not None:
        # with y: one mount at y, or a mirror pair at ±y, y > 0 (machine.mount_problems)
        pair_at_y = [
            {"not": {"required": ["count"]}},
            {"properties": {"count": {"maximum": 1}}},
            {"properties": {"y": {"not": {"type": "number", "maximum": 0}}}},  # a string: its shape only
        ]
        mount["dependencies"] = {"y": {"properties": {"count": {"maximum": 2}}, "anyOf": pair_at_y}}
        # a stiffness, or a group whose type `dgvib select` chooses
        mount["anyOf"] = [{"required": ["stiffness"]}, {"required": ["group"]}]
    schema["anyOf"] = _spatial_rules()
    waiver = defs.get("Waiver")
    if waiver is not None and "code" in waiver["properties"]:
        waiver["properties"]["code"]["enum"] = list(RULES_BY_CODE)


def _spatial_rules() -> list[dict[str, Any]]:
    """The two analyses a file may ask for (machine.spatial_problems): spatial, every mount with
    y (and its lateral and longitudinal stiffness, unless a group leaves it to `dgvib select`),
    or the vertical plane, no mount with y and none of the keys only the spatial analysis uses."""
    lateral = ["stiffness_lateral", "stiffness_longitudinal"]
    left_to_select = {"required": ["group"], "not": {"required": ["stiffness"]}}
    spatial_mount = {"required": ["y"], "anyOf": [{"required": lateral}, left_to_select]}
    zero = {"anyOf": [{"type": "string"}, {"type": "number", "minimum": 0, "maximum": 0}]}
    vertical_mount = {
        "not": {"anyOf": [{"required": [key]} for key in ["y", *lateral]]},
        "properties": {"z": zero, "inclination": zero},
    }
    vertical_excitation = {"not": {"required": ["torque"]}, "properties": {"moment_axis": {"enum": ["pitch"]}}}
    return [
        {"title": "spatial analysis", "properties": {"mounts": {"items": spatial_mount}}},
        {
            "title": "vertical-plane analysis",
            "properties": {"mounts": {"items": vertical_mount}, "excitations": {"items": vertical_excitation}},
        },
    ]
