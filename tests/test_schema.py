"""The JSON Schema of the machine description (`dgvib schema`), tested with the real validators.

- ``jsonschema`` (draft-07) on the tomllib-parsed examples, dates converted as
  check-jsonschema converts them;
- ``check-jsonschema`` (reads TOML natively) and ``taplo`` (Even Better TOML's
  validator, a Rust implementation) as command-line tools: every example in
  configs/ is accepted, the bad files the schema can express are rejected;
- every field documented (title, description, unit), additionalProperties false,
  only keywords Taplo knows, deterministic text, every key in the README.

The tool tests are skipped when check-jsonschema or taplo is not installed
(``pip install check-jsonschema taplo``).
"""

from __future__ import annotations

import copy
import datetime as dt
import json
import os
import re
import shutil
import subprocess
import sys
import tomllib
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
import tomli_w

import dgvib
from dgvib.errors import InputError
from dgvib.io.machine import FREQUENCY_KEYS
from dgvib.io.schema import DRAFT, QUANTITY_PATTERN, machine_schema, schema_text
from dgvib.io.template import template

jsonschema = pytest.importorskip("jsonschema")

ROOT = Path(__file__).resolve().parent.parent
CONFIGS = sorted((ROOT / "configs").glob("*.toml"))
README = ROOT / "README.md"


# --------------------------------------------------------------------------- helpers


def for_schema(data: Any) -> Any:
    """TOML data as check-jsonschema validates it (``check_jsonschema.parsers.toml``).

    Dates become ``date.isoformat()``; datetimes and times ``isoformat()``, with a
    "Z" appended when naive. Taplo does the same for dates (RFC 3339 strings).
    """
    if isinstance(data, dict):
        return {k: for_schema(v) for k, v in data.items()}
    if isinstance(data, list):
        return [for_schema(v) for v in data]
    if isinstance(data, (dt.datetime, dt.time)):
        return data.isoformat() + ("Z" if data.tzinfo is None else "")
    if isinstance(data, dt.date):
        return data.isoformat()
    return data


@pytest.fixture(scope="module")
def schema() -> dict[str, Any]:
    return machine_schema()


@pytest.fixture(scope="module")
def validator(schema: dict[str, Any]) -> Any:
    cls = jsonschema.Draft7Validator
    return cls(schema, format_checker=cls.FORMAT_CHECKER)


@pytest.fixture(scope="module")
def schema_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("schema") / "dgvib.schema.json"
    path.write_text(schema_text(), encoding="utf-8")
    return path


def _tool(name: str) -> str | None:
    """An executable installed next to this Python (the venv) or on PATH."""
    here = Path(sys.executable).parent / name
    return str(here) if here.exists() else shutil.which(name)


@pytest.fixture(scope="module")
def taplo() -> str:
    exe = _tool("taplo")
    if exe is None:
        pytest.skip("taplo not installed (pip install taplo)")
    return exe


@pytest.fixture(scope="module")
def check_jsonschema() -> list[str]:
    pytest.importorskip("check_jsonschema")
    return [sys.executable, "-m", "check_jsonschema"]


def run_taplo(taplo: str, file: Path, schema_file: Path | None, *extra: str) -> subprocess.CompletedProcess[str]:
    """``taplo check`` one file; no project config, no online catalogs."""
    args = [taplo, "check", "--no-auto-config", "--colors", "never", *extra]
    if schema_file is not None:
        args += ["--schema", schema_file.resolve().as_uri()]
    env = {**os.environ, "RUST_LOG": "error"}
    return subprocess.run([*args, str(file)], capture_output=True, text=True, cwd=file.parent, env=env, timeout=60)


def run_check_jsonschema(cmd: list[str], files: list[Path], schema_file: Path) -> dict[str, Any]:
    """check-jsonschema on many files at once; its JSON report, with the exit code."""
    proc = subprocess.run(
        [*cmd, "--output-format", "json", "--schemafile", str(schema_file), *map(str, files)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    report = json.loads(proc.stdout)
    report["returncode"] = proc.returncode
    return report


def walk_fields(schema: dict[str, Any]) -> Iterator[tuple[str, str, dict[str, Any]]]:
    """(table, key, property schema) of every key of the format, tables as the README writes them.

    ``("", "format")``, ``("[machine]", "name")``, ``("[[frame.masses]]", "x")`` ...
    """
    defs = schema["definitions"]

    def target(prop: dict[str, Any]) -> tuple[dict[str, Any] | None, bool]:
        if "$ref" in prop:
            return defs[prop["$ref"].rsplit("/", 1)[1]], False
        items = prop.get("items", {})
        if prop.get("type") == "array" and "$ref" in items:
            return defs[items["$ref"].rsplit("/", 1)[1]], True
        return None, False

    def visit(node: dict[str, Any], dotted: str, header: str) -> Iterator[tuple[str, str, dict[str, Any]]]:
        for key, prop in node["properties"].items():
            table, array = target(prop)
            if table is None:
                yield header, key, prop
            else:
                name = f"{dotted}.{key}" if dotted else key
                yield from visit(table, name, f"[[{name}]]" if array else f"[{name}]")

    yield from visit(schema, "", "")


def schema_nodes(node: Any, where: str = "#") -> Iterator[tuple[str, dict[str, Any]]]:
    """Every subschema (not the name maps properties/definitions/dependencies themselves)."""
    if not isinstance(node, dict):
        return
    yield where, node
    for key, value in node.items():
        if key in ("properties", "definitions"):
            for name, sub in value.items():
                yield from schema_nodes(sub, f"{where}/{key}/{name}")
        elif key in ("items", "not", "if", "then", "else", "additionalProperties") and isinstance(value, dict):
            yield from schema_nodes(value, f"{where}/{key}")
        elif key in ("anyOf", "oneOf", "allOf") or (key == "items" and isinstance(value, list)):
            for i, sub in enumerate(value):
                yield from schema_nodes(sub, f"{where}/{key}/{i}")


def valid_doc() -> dict[str, Any]:
    """The uniform-beam example, parsed: the base the bad cases mutate."""
    return tomllib.loads((ROOT / "configs" / "uniform-beam.toml").read_text(encoding="utf-8"))


# --------------------------------------------------------------------------- the examples validate


DOCUMENTS = [pytest.param(p, id=p.name) for p in CONFIGS]


def test_there_are_examples() -> None:
    assert len(CONFIGS) >= 3


@pytest.mark.parametrize("path", DOCUMENTS)
def test_example_validates_with_jsonschema(path: Path, validator: Any) -> None:
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    errors = [f"{list(e.absolute_path)}: {e.message}" for e in validator.iter_errors(for_schema(data))]
    assert errors == []


def test_template_validates_with_jsonschema(validator: Any) -> None:
    assert list(validator.iter_errors(for_schema(tomllib.loads(template())))) == []


def test_check_jsonschema_accepts_examples(check_jsonschema: list[str], schema_file: Path, tmp_path: Path) -> None:
    tpl = tmp_path / "template.toml"
    tpl.write_text(template(), encoding="utf-8")
    report = run_check_jsonschema(check_jsonschema, [*CONFIGS, tpl], schema_file)
    assert report["returncode"] == 0, report
    assert report["status"] == "ok"


@pytest.mark.parametrize("path", DOCUMENTS)
def test_taplo_accepts_example(path: Path, taplo: str, schema_file: Path) -> None:
    proc = run_taplo(taplo, path, schema_file)
    assert proc.returncode == 0, proc.stderr


def test_taplo_reads_schema_line_of_template(taplo: str, schema_file: Path, tmp_path: Path) -> None:
    """`#:schema ./dgvib.schema.json` (what `dgvib init` can write) is found next to the file."""
    shutil.copy(schema_file, tmp_path / "dgvib.schema.json")
    good = tmp_path / "good.toml"
    good.write_text(template(schema="./dgvib.schema.json"), encoding="utf-8")
    assert run_taplo(taplo, good, None).returncode == 0
    bad = tmp_path / "bad.toml"
    bad.write_text(good.read_text(encoding="utf-8").replace("count = 2\n", "count = 2.5\n", 1), encoding="utf-8")
    proc = run_taplo(taplo, bad, None)
    assert proc.returncode != 0
    assert "integer" in proc.stdout + proc.stderr


# --------------------------------------------------------------------------- good variants: all agree


def _waiver(d: dict[str, Any], expires: Any) -> None:
    d["waivers"] = [{"code": "S101", "reason": "shop test R-1", "approved_by": "A. Engineer", "expires": expires}]


GOOD: dict[str, Callable[[dict[str, Any]], None]] = {
    "waiver-native-date": lambda d: _waiver(d, dt.date(2027, 6, 30)),
    "waiver-quoted-date": lambda d: _waiver(d, "2027-06-30"),
    "unit-strings": lambda d: (
        d["frame"].update(stations=["0 mm", "10000 mm"], mass_per_length=["5 t/m"], bending_stiffness=["5 GN*m^2"]),
        d["mounts"][0].update(stiffness="2.5 kN/mm", x="1000 mm"),
        d["rotor"].update(speed="12 Hz", unbalance="200 g*m"),
    ),
    "graded-rotor": lambda d: (d["rotor"].pop("unbalance"), d["rotor"].update(mass="8 t", balance_grade=6.3)),
    "excitations": lambda d: d.update(
        excitations=[{"name": "2nd", "order": 2}, {"name": "line", "frequency": "120 Hz"}]
    ),
    "negative-origin": lambda d: (
        d["frame"].update(stations=[-5.0, 5.0]),
        d["mounts"][0].update(x=-4.0),
        d["mounts"][1].update(x=4.0),
        d["rotor"].update(x=4.0),
    ),
    "format-and-criteria": lambda d: d.update(format=1, criteria={"separation": "20 %", "isolation_ratio": 3}),
    "spatial": lambda d: _spatial(d),
    "frequency-tables": lambda d: d["mounts"][0].update(
        stiffness={"frequency": [40, "2 Hz", 10.0], "value": ["3 kN/mm", 2.2e6, "2.5e3 N/mm"]},
        loss_factor={"frequency": [2, 100], "value": [0.08, "0.15"]},
    ),
    "vertical-plane-descriptions": lambda d: (
        d["frame"].update(z=0.4, roll_inertia_per_length=[300.0]),
        d["rotor"].update(y=0.0, z="900 mm", rotation="clockwise"),
        d["mounts"][0].update(z=0.0, inclination=0),
    ),
}


def _spatial(d: dict[str, Any]) -> None:
    """Every spatial key: mirror pairs, one inclined, a torque and a yaw couple."""
    for m in d["mounts"]:
        m.update(y="600 mm", stiffness_lateral=1e6, stiffness_longitudinal="1.2 kN/mm")
    d["mounts"][0].update(z=-0.05, inclination="30 deg")
    d["frame"].update(z=0.4, roll_inertia_per_length=["0.3 t*m^2/m"])
    d["frame"]["masses"] = [{"name": "g", "x": 8.0, "mass": 900, "y": 0.1, "z": 0.9, "inertia_roll": 5}]
    d["excitations"] = [
        {"name": "firing", "order": 4.5, "torque": "8 kN*m"},
        {"name": "couple", "order": 2, "moment": 5e3, "moment_axis": "yaw", "x": 3.0},
    ]


def _spatial_then(change: Callable[[dict[str, Any]], None]) -> Callable[[dict[str, Any]], None]:
    return lambda d: (_spatial(d), change(d))


def _write_cases(tmp_path: Path, cases: dict[str, Callable[[dict[str, Any]], None]]) -> dict[str, Path]:
    files = {}
    for name, mutate in cases.items():
        doc = valid_doc()
        mutate(doc)
        path = tmp_path / f"{name}.toml"
        path.write_text(tomli_w.dumps(doc), encoding="utf-8")
        files[name] = path
    return files


def test_good_variants_are_accepted_everywhere(tmp_path: Path, validator: Any, schema_file: Path) -> None:
    files = _write_cases(tmp_path, GOOD)
    for name, path in files.items():
        text = path.read_text(encoding="utf-8")
        dgvib.loads(text, file=name)  # the model accepts it
        assert list(validator.iter_errors(for_schema(tomllib.loads(text)))) == [], name
    assert re.search(r"expires = 2027-06-30\b", files["waiver-native-date"].read_text(encoding="utf-8"))  # native
    taplo_exe = _tool("taplo")
    if taplo_exe:
        for name, path in files.items():
            proc = run_taplo(taplo_exe, path, schema_file)
            assert proc.returncode == 0, (name, proc.stdout, proc.stderr)
    try:
        import check_jsonschema  # noqa: F401
    except ImportError:
        return
    report = run_check_jsonschema([sys.executable, "-m", "check_jsonschema"], list(files.values()), schema_file)
    assert report["returncode"] == 0, report


# --------------------------------------------------------------------------- bad files: all reject


def _set(path: tuple[str | int, ...], value: Any) -> Callable[[dict[str, Any]], None]:
    def mutate(d: dict[str, Any]) -> None:
        node: Any = d
        for part in path[:-1]:
            node = node[part]
        node[path[-1]] = value

    return mutate


def _delete(*path: str | int) -> Callable[[dict[str, Any]], None]:
    def mutate(d: dict[str, Any]) -> None:
        node: Any = d
        for part in path[:-1]:
            node = node[part]
        del node[path[-1]]

    return mutate


def _rename(path: tuple[str | int, ...], new: str) -> Callable[[dict[str, Any]], None]:
    def mutate(d: dict[str, Any]) -> None:
        node: Any = d
        for part in path[:-1]:
            node = node[part]
        node[new] = node.pop(path[-1])

    return mutate


BAD: dict[str, Callable[[dict[str, Any]], None]] = {
    "unknown-key": _rename(("mounts", 0, "stiffness"), "stifness"),
    "unknown-top-table": _set(("rotors",), {"speed": 720}),
    "wrong-type-bool": _set(("mounts", 0, "x"), True),
    "wrong-type-table": _set(("rotor", "speed"), {"value": 720}),
    "string-not-quantity": _set(("rotor", "speed"), "fast"),
    "string-without-unit": _set(("mounts", 0, "stiffness"), "12"),
    "number-for-string": _set(("machine", "name"), 42),
    "negative-stiffness": _set(("mounts", 0, "stiffness"), -2.5e6),
    "negative-stiffness-string": _set(("mounts", 0, "stiffness"), "-2.5 kN/mm"),
    "zero-mass-per-length": _set(("frame", "mass_per_length"), [0.0]),
    "negative-loss-factor": _set(("mounts", 0, "loss_factor"), -0.1),
    "table-one-point": _set(("mounts", 0, "stiffness"), {"frequency": [5], "value": [2e6]}),
    "table-negative-value": _set(("mounts", 0, "stiffness"), {"frequency": [5, 10], "value": [2e6, -1.0]}),
    "table-zero-frequency": _set(("mounts", 0, "stiffness"), {"frequency": [0, 10], "value": [2e6, 2e6]}),
    "table-extra-key": _set(("mounts", 0, "stiffness"), {"frequency": [5, 10], "value": [2e6, 2e6], "unit": "N/m"}),
    "table-no-values": _set(("mounts", 0, "stiffness"), {"frequency": [5, 10]}),
    "table-loss-factor-above-10": _set(("mounts", 0, "loss_factor"), {"frequency": [5, 10], "value": [0.1, 11]}),
    "separation-one": _set(("criteria",), {"separation": 1.0}),
    "missing-rotor": _delete("rotor"),
    "missing-frame": _delete("frame"),
    "missing-key": _delete("frame", "bending_stiffness"),
    "no-mounts": _set(("mounts",), []),
    "one-station": _set(("frame", "stations"), [0.0]),
    "count-float": _set(("mounts", 0, "count"), 2.5),
    "count-zero": _set(("mounts", 0, "count"), 0),
    "format-2": _set(("format",), 2),
    "both-unbalance-forms": lambda d: d["rotor"].update(mass=8000.0, balance_grade=6.3),
    "no-unbalance": _delete("rotor", "unbalance"),
    "grade-without-mass": lambda d: d["rotor"].update(balance_grade=6.3),
    "excitation-both": _set(("excitations",), [{"name": "e", "order": 2, "frequency": 24.0}]),
    "excitation-neither": _set(("excitations",), [{"name": "e"}]),
    "waiver-unknown-code": lambda d: (_waiver(d, dt.date(2027, 6, 30)), d["waivers"][0].update(code="S999")),
    "waiver-no-reason": lambda d: (_waiver(d, dt.date(2027, 6, 30)), d["waivers"][0].pop("reason")),
    "waiver-not-a-date": lambda d: _waiver(d, "next summer"),
    "waiver-datetime": lambda d: _waiver(d, dt.datetime(2027, 6, 30, 10, 0, tzinfo=dt.timezone.utc)),
    "mount-without-stiffness-or-group": _delete("mounts", 0, "stiffness"),
    "spatial-mixed-y": _spatial_then(_delete("mounts", 1, "y")),
    "spatial-count-3": _spatial_then(_set(("mounts", 0, "count"), 3)),
    "spatial-pair-at-negative-y": _spatial_then(_set(("mounts", 0, "y"), -0.6)),
    "spatial-without-lateral": _spatial_then(_delete("mounts", 1, "stiffness_lateral")),
    "spatial-inclination-90": _spatial_then(_set(("mounts", 0, "inclination"), 90)),
    "spatial-torque-and-moment": _spatial_then(_set(("excitations", 1, "torque"), 10.0)),
    "spatial-axis-without-moment": _spatial_then(_set(("excitations", 0, "moment_axis"), "pitch")),
    "vertical-lateral-stiffness": _set(("mounts", 0, "stiffness_lateral"), 1e6),
    "vertical-mount-z": _set(("mounts", 0, "z"), 0.1),
    "vertical-torque": _set(("excitations",), [{"name": "firing", "order": 4.5, "torque": 8e3}]),
    "vertical-yaw-couple": _set(
        ("excitations",), [{"name": "couple", "order": 2, "moment": 5e3, "moment_axis": "yaw", "x": 3.0}]
    ),
}


@pytest.fixture(scope="module")
def bad_files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    return _write_cases(tmp_path_factory.mktemp("bad"), BAD)


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_file_rejected_by_model_and_jsonschema(case: str, bad_files: dict[str, Path], validator: Any) -> None:
    text = bad_files[case].read_text(encoding="utf-8")
    with pytest.raises(InputError):
        dgvib.loads(text, file=case)
    assert list(validator.iter_errors(for_schema(tomllib.loads(text)))), f"{case}: the schema accepts it"


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_file_rejected_by_taplo(case: str, bad_files: dict[str, Path], taplo: str, schema_file: Path) -> None:
    proc = run_taplo(taplo, bad_files[case], schema_file)
    assert proc.returncode != 0, f"{case}: taplo accepts it"
    # the schema refuses it, not the TOML syntax (taplo's own final log line is not
    # printed reliably, so compare with a run without the schema)
    assert run_taplo(taplo, bad_files[case], None, "--no-schema").returncode == 0


def test_bad_files_rejected_by_check_jsonschema(
    bad_files: dict[str, Path], check_jsonschema: list[str], schema_file: Path
) -> None:
    report = run_check_jsonschema(check_jsonschema, list(bad_files.values()), schema_file)
    assert report["returncode"] == 1
    assert report["parse_errors"] == []
    rejected = {Path(e["filename"]).name for e in report["errors"]}
    assert sorted(f"{case}.toml" for case in BAD if f"{case}.toml" not in rejected) == []


# --------------------------------------------------------------------------- the schema itself


def test_is_draft07_and_well_formed(schema: dict[str, Any]) -> None:
    assert schema["$schema"] == DRAFT
    jsonschema.Draft7Validator.check_schema(schema)
    text = json.dumps(schema)
    assert "$defs" not in text
    refs = re.findall(r'"\$ref": "([^"]+)"', text)
    assert refs and all(r.startswith("#/definitions/") and r.split("/")[-1] in schema["definitions"] for r in refs)


#: Keywords of draft-07 that Taplo's validator and check-jsonschema both implement, plus
#: annotations; anything else (pydantic's "gt", "discriminator", draft 2019+ keywords)
#: would be ignored by one tool or the other.
KEYWORDS = {
    "$schema",
    "$ref",
    "title",
    "description",
    "default",
    "examples",
    "type",
    "enum",
    "properties",
    "additionalProperties",
    "required",
    "dependencies",
    "definitions",
    "items",
    "minItems",
    "maxItems",
    "minLength",
    "maxLength",
    "pattern",
    "format",
    "minimum",
    "maximum",
    "exclusiveMinimum",
    "exclusiveMaximum",
    "anyOf",
    "oneOf",
    "allOf",
    "not",
    "x-taplo",
}


def test_only_portable_keywords(schema: dict[str, Any]) -> None:
    unknown = {(where, key) for where, node in schema_nodes(schema) for key in node if key not in KEYWORDS}
    assert sorted(unknown) == []
    for where, node in schema_nodes(schema):
        for key in ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum"):
            if key in node:
                assert isinstance(node[key], (int, float)) and not isinstance(node[key], bool), (where, key)


def test_no_null_and_every_table_closed(schema: dict[str, Any]) -> None:
    for where, node in schema_nodes(schema):
        assert node.get("type") != "null", where
        if node.get("type") == "object":
            assert node.get("additionalProperties") is False, where
    assert len([d for d in schema["definitions"].values() if d["type"] == "object"]) >= 8


def test_every_field_has_title_and_description(schema: dict[str, Any]) -> None:
    fields = list(walk_fields(schema))
    assert len(fields) >= 30
    undocumented = [f"{t} {k}".strip() for t, k, p in fields if not p.get("title") or not p.get("description")]
    assert undocumented == []
    for name, node in schema["properties"].items():  # the tables too
        assert node.get("title") and node.get("description"), name
    for name, node in schema["definitions"].items():
        assert node.get("title") and node.get("description"), name


def test_every_quantity_states_its_unit(schema: dict[str, Any]) -> None:
    """A quantity: anyOf number | "<number> <unit>" string, and its unit in [brackets]."""
    quantities = 0
    for table, key, prop in walk_fields(schema):
        node = prop["items"] if prop.get("type") == "array" else prop
        if "anyOf" not in node:
            continue
        quantities += 1
        # A mount's dynamic properties may also be a table over frequency of the same quantity.
        table_too = table == "[[mounts]]" and key in FREQUENCY_KEYS
        assert [o["type"] for o in node["anyOf"]] == ["number", "string", *(["object"] if table_too else [])], (
            table,
            key,
        )
        if table_too:
            columns = node["anyOf"][2]["properties"]
            assert columns["value"]["items"]["anyOf"] == node["anyOf"][:2]
            assert columns["frequency"]["items"]["anyOf"][0]["exclusiveMinimum"] == 0
        assert "pattern" in node["anyOf"][1], (table, key)
        assert re.search(r"\[[^\]]+\]$", prop["description"]), (table, key, prop["description"])
    assert quantities >= 18
    x = schema["definitions"]["Mount"]["properties"]["x"]
    assert x["description"].endswith("[m]")


def test_descriptions_carry_the_right_units(schema: dict[str, Any]) -> None:
    fields = {(t, k): p["description"] for t, k, p in walk_fields(schema)}
    expected = {
        ("[frame]", "stations"): "[m]",
        ("[frame]", "mass_per_length"): "[kg/m]",
        ("[[mounts]]", "stiffness"): "[N/m]",
        ("[rotor]", "speed"): "[rpm]",
        ("[rotor]", "unbalance"): "[kg·m]",
        ("[rotor]", "balance_grade"): "[mm/s]",
        ("[[excitations]]", "frequency"): "[Hz]",
        ("[[frame.masses]]", "inertia"): "[kg·m²]",
        ("[[frame.masses]]", "x"): "[m]",
        ("[rotor]", "x"): "[m]",
    }
    assert {k: fields[k][-len(v) :] for k, v in expected.items()} == expected


def test_bounds_are_draft07_numbers(schema: dict[str, Any]) -> None:
    stiffness = schema["definitions"]["Mount"]["properties"]["stiffness"]["anyOf"][0]
    assert stiffness == {"type": "number", "exclusiveMinimum": 0}
    count = schema["definitions"]["Mount"]["properties"]["count"]
    assert (count["type"], count["minimum"]) == ("integer", 1)
    separation = schema["definitions"]["Criteria"]["properties"]["separation"]["anyOf"][0]
    assert (separation["exclusiveMinimum"], separation["exclusiveMaximum"]) == (0, 1)
    assert schema["properties"]["format"]["enum"] == [1]


def test_expires_is_a_date(schema: dict[str, Any]) -> None:
    """Both tools hand a native TOML date to the validator as an ISO string (see for_schema)."""
    expires = schema["definitions"]["Waiver"]["properties"]["expires"]
    assert (expires["type"], expires["format"]) == ("string", "date")


@pytest.mark.parametrize(
    "text",
    [
        "720 rpm",
        "12 Hz",
        "4.5 kN/mm",
        "12 t",
        "3 t/m",
        "2 GN*m^2",
        "400 g*m",
        "2500 mm",
        "2.6e6 N/m",
        "1e3kg",
        " 5 m ",
        "+3 m",
        ".5 m",
        "-2 m",
    ],
)
def test_pattern_accepts_readme_quantities(text: str) -> None:
    assert re.fullmatch(QUANTITY_PATTERN, text)


@pytest.mark.parametrize("text", ["12", "kN/mm", "", "1.2.3 m", "twelve Hz", "1e5"])
def test_pattern_rejects_non_quantities(text: str) -> None:
    assert not re.fullmatch(QUANTITY_PATTERN, text)


def test_pattern_rejects_only_what_the_model_rejects() -> None:
    """A string the stiffness pattern refuses is refused by dgvib too."""
    pattern = next(
        o for o in machine_schema()["definitions"]["Mount"]["properties"]["stiffness"]["anyOf"] if o["type"] == "string"
    )["pattern"]
    for text in ["12", "-3 kN/mm", "1e5", "x", " "]:
        assert not re.search(pattern, text)
        doc = valid_doc()
        doc["mounts"][0]["stiffness"] = text
        with pytest.raises(InputError):
            dgvib.loads(tomli_w.dumps(doc))


@pytest.mark.parametrize("text", ["1.2.3 kN/mm", "kN/mm"])
def test_model_refuses_what_the_pattern_refuses(text: str) -> None:
    assert not re.fullmatch(QUANTITY_PATTERN, text)
    doc = valid_doc()
    doc["mounts"][0]["stiffness"] = text
    with pytest.raises(InputError):
        dgvib.loads(tomli_w.dumps(doc))


def test_schema_rules_agree_with_model() -> None:
    """The rules added beside pydantic's schema mirror the model: the codes are the model's."""
    from dgvib.physics.criteria import RULES_BY_CODE

    assert machine_schema()["definitions"]["Waiver"]["properties"]["code"]["enum"] == list(RULES_BY_CODE)


def test_round_trip_and_deterministic(schema: dict[str, Any]) -> None:
    text = schema_text()
    assert text.endswith("}\n") and not text.endswith("\n\n")
    assert json.loads(text) == schema == machine_schema()
    assert schema_text() == text
    assert json.dumps(json.loads(text), indent=2, sort_keys=True) + "\n" == text
    assert text.isascii()
    env = {**os.environ, "PYTHONHASHSEED": "12345"}
    fresh = subprocess.run(
        [sys.executable, "-c", "import sys; from dgvib.io.schema import schema_text; sys.stdout.write(schema_text())"],
        capture_output=True,
        text=True,
        env=env,
        check=True,
        timeout=60,
    ).stdout
    assert fresh == text


def test_machine_schema_is_a_fresh_copy() -> None:
    a = machine_schema()
    b = copy.deepcopy(a)
    a["definitions"]["Mount"]["properties"].clear()
    assert machine_schema() == b


# --------------------------------------------------------------------------- README


def readme_keys() -> set[tuple[str, str]]:
    """(table, key) of every row of the README's format reference, e.g. ('[[mounts]]', 'stiffness')."""
    text = README.read_text(encoding="utf-8")
    keys = set()
    for match in re.finditer(r"^\|\s*`(\[\[?[\w.]+\]\]?)?\s*([^`]*)`\s*\|", text, re.M):
        table = match.group(1) or ""
        for key in match.group(2).split(","):
            if key.strip():
                keys.add((table, key.strip()))
    return keys


def test_readme_documents_every_key(schema: dict[str, Any]) -> None:
    documented = readme_keys()
    assert ("[[mounts]]", "stiffness") in documented  # the parser reads the table
    missing = [f"{t} {k}".strip() for t, k, _ in walk_fields(schema) if (t, k) not in documented]
    assert missing == [], f"keys missing from README.md's format reference: {missing}"
