"""The template that `dgvib init` writes: valid, passing, and explaining every key."""

from __future__ import annotations

import re
import tomllib

import pytest

import dgvib
from dgvib.io.schema import machine_schema
from dgvib.io.template import template


def test_template_validates() -> None:
    machine = dgvib.loads(template(), file="template.toml")
    assert machine.machine.name == "My generating set"
    assert len(machine.mounts) == 4 and all(m.count == 2 for m in machine.mounts)
    assert machine.rotor.speed == 720 and machine.rotor.balance_grade == 6.3 and machine.rotor.unbalance is None
    assert [e.order for e in machine.excitations] == [2, 4.5]


def test_template_passes_every_check() -> None:
    result = dgvib.analyse(dgvib.loads(template()))
    assert result.status == "pass"
    assert result.checks and [c.code for c in result.checks if c.status != "pass"] == []
    assert {c.code for c in result.checks} >= {"S101", "S102", "S103", "S201", "S202", "S203", "I101", "I102"}
    # clear by a margin, not by luck: separation >= 0.3, isolation >= 2.7 (criteria 0.2, 2.5)
    assert min(abs(c.margin) for c in result.checks if c.kind == "separation") > 0.3
    assert min(c.margin for c in result.checks if c.kind == "isolation") > 2.7


@pytest.mark.parametrize("name", ['Set "A" \\ 2', "Ærø 720 rpm", "tab\there", "x" * 200])
def test_name_is_written_as_toml_data(name: str) -> None:
    assert dgvib.loads(template(name)).machine.name == name


@pytest.mark.parametrize("name", ["", "   ", "x" * 201])
def test_refuses_a_name_the_format_refuses(name: str) -> None:
    with pytest.raises(ValueError):
        template(name)


def test_schema_line_only_when_asked() -> None:
    plain = template()
    assert "#:schema" not in plain
    with_schema = template(schema="./dgvib.schema.json")
    assert with_schema.splitlines()[0] == "#:schema ./dgvib.schema.json"
    assert with_schema.splitlines()[1:] == plain.splitlines()
    assert tomllib.loads(with_schema) == tomllib.loads(plain)
    with pytest.raises(ValueError):
        template(schema="a\nb")


def test_deterministic_and_ends_with_newline() -> None:
    assert template() == template()
    assert template().endswith("\n") and not template().endswith("\n\n")


def test_every_key_is_explained() -> None:
    """Each key of the schema appears in the template, as data or commented out, under its table."""
    schema = machine_schema()
    text = template()
    defs = schema["definitions"]

    def tables(node: dict, dotted: str):
        for key, prop in node["properties"].items():
            ref = prop.get("$ref") or prop.get("items", {}).get("$ref")
            if ref:
                name = f"{dotted}.{key}" if dotted else key
                yield name, defs[ref.rsplit("/", 1)[1]]
                yield from tables(defs[ref.rsplit("/", 1)[1]], name)

    assert re.search(r"^format = 1$", text, re.M)
    for name, table in tables(schema, ""):
        header = re.search(rf"^(# )?\[\[?{re.escape(name)}\]\]?$", text, re.M)
        assert header, name
        section = text[header.start() :]
        for key in table["properties"]:
            assert re.search(rf"^(# )?{key} = |\b{key}\b", section, re.M), (name, key)


def test_every_data_key_has_a_comment() -> None:
    """The first occurrence of each key in a table has a comment line directly above it."""
    lines = template().splitlines()
    seen: set[tuple[str, str]] = set()
    table = ""
    for i, line in enumerate(lines):
        if line.startswith("["):
            table = line.strip("[]")
            continue
        match = re.match(r"(\w+) = ", line)
        if match and (table, match.group(1)) not in seen:
            seen.add((table, match.group(1)))
            assert lines[i - 1].startswith("#"), (table, line)
    assert len(seen) >= 23
