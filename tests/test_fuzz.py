"""Property-based fuzzing of the CLI (README, "Exit status"): mutated machine files never crash dgvib.

Valid examples from ``configs/`` are mutated structurally (delete a key, replace a value
by one of another type, duplicate or drop array elements, misspell a key, add an unknown
key) or byte-wise, written to a file, and checked in-process. Whatever the input,
``dgvib check`` exits 0, 1 or 2 without a traceback, and exit 2 names the file.
``DGVIB_DEBUG=1`` makes dgvib re-raise internal errors, and ``catch_exceptions=False``
lets them fail the test with the shrunk example.
"""

from __future__ import annotations

import itertools
import json
import math
import os
import tomllib
from pathlib import Path
from typing import Any

import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from dgvib.cli import app

CONFIGS = Path(__file__).resolve().parent.parent / "configs"
CONFIG_FILES = sorted(CONFIGS.glob("*.toml"))
DOCUMENTS = {p.name: tomllib.loads(p.read_text(encoding="utf-8")) for p in CONFIG_FILES}
RAW = {p.name: p.read_bytes() for p in CONFIG_FILES}
ENV = {"DGVIB_DEBUG": "1", "NO_COLOR": "1", "GITHUB_ACTIONS": None}

# ~150 examples over the module; each runs the whole check (load, analyse, render).
FUZZ = settings(
    max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large]
)
FUZZ_BYTES = settings(FUZZ, max_examples=50)

Path_ = tuple[str | int, ...]

# --- values a TOML file can hold ------------------------------------------------------------

_SPECIAL_FLOATS = [0.0, -0.0, -1.0, math.nan, math.inf, -math.inf, 1e308, -1e308, 5e-324, 1e-300, 2.5]
_SPECIAL_INTS = [0, -1, 1, 2, 10_000, 10_001, 2**63 - 1, -(2**63), 10**400]
_UNIT_STRINGS = [
    "720 rpm",
    "12 Hz",
    "4 kN",
    "2500 mm",
    "3 t/m",
    "2 GN*m^2",
    "400 g*m",
    "4.5 kN/mm",
    "12 t",
    "",
    " ",
    "nan",
    "inf",
    "nan rpm",
    "inf m",
    "-5 kg",
    "0 m",
    "1e999 m",
    "1e-999 m",
    "5 rpm rpm",
    "m",
    "12 Hz/s",
    "3 °C",
    "2 **",
    "1/0 m",
    "(",
    "1e308 km",
    "12 Hz" * 40,
]

scalars = st.one_of(
    st.text(max_size=12),
    st.sampled_from(_UNIT_STRINGS),
    st.integers(min_value=-(2**63), max_value=2**63 - 1),
    st.sampled_from(_SPECIAL_INTS),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from(_SPECIAL_FLOATS),
    st.booleans(),
    st.dates(),
    st.datetimes(),
    st.times(),
)
keys = st.text(min_size=1, max_size=10)
values = st.recursive(
    scalars,
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(keys, inner, max_size=3),
    max_leaves=8,
)


# --- structural mutations -------------------------------------------------------------------


def _paths(node: Any, prefix: Path_ = ()) -> list[Path_]:
    """Every path below ``node`` (dict keys and list indices), depth first."""
    out: list[Path_] = []
    if isinstance(node, dict):
        for key, child in node.items():
            out.append((*prefix, key))
            out.extend(_paths(child, (*prefix, key)))
    elif isinstance(node, list):
        for i, child in enumerate(node):
            out.append((*prefix, i))
            out.extend(_paths(child, (*prefix, i)))
    return out


def _get(node: Any, path: Path_) -> Any:
    for part in path:
        node = node[part]
    return node


def _typo(key: str, draw: Any) -> str:
    ops = ["drop", "swap", "double", "insert", "case"]
    op = draw(st.sampled_from(ops))
    i = draw(st.integers(0, max(len(key) - 1, 0)))
    if op == "drop" and len(key) > 1:
        return key[:i] + key[i + 1 :]
    if op == "swap" and len(key) > 1:
        j = min(i + 1, len(key) - 1)
        chars = list(key)
        chars[i], chars[j] = chars[j], chars[i]
        new = "".join(chars)
        return new if new != key else key + "_"
    if op == "double":
        return key[: i + 1] + key[i : i + 1] + key[i + 1 :]
    if op == "case":
        return key.upper() if key.upper() != key else key + "x"
    return key[:i] + draw(st.sampled_from("aeiousx_-")) + key[i:]


@st.composite
def mutated_documents(draw: Any) -> tuple[str, dict[str, Any], list[str]]:
    """A config from configs/ with 1 to 3 structural mutations, and a log of them."""
    name = draw(st.sampled_from(sorted(DOCUMENTS)))
    doc = json.loads(json.dumps(DOCUMENTS[name], default=str))  # deep copy (configs hold no dates)
    log: list[str] = []
    for _ in range(draw(st.integers(1, 3))):
        paths = _paths(doc)
        op = draw(st.sampled_from(["delete", "replace", "duplicate", "drop", "rename", "insert"]))
        if op in ("delete", "replace") and paths:
            path = draw(st.sampled_from(paths))
            parent = _get(doc, path[:-1])
            if op == "delete":
                del parent[path[-1]]
            else:
                parent[path[-1]] = draw(values)
        elif op in ("duplicate", "drop"):
            lists = [p for p in paths if isinstance(_get(doc, p), list) and _get(doc, p)]
            if not lists:
                continue
            path = draw(st.sampled_from(lists))
            array = _get(doc, path)
            i = draw(st.integers(0, len(array) - 1))
            if op == "duplicate":
                array.insert(
                    i, json.loads(json.dumps(array[i], default=str)) if isinstance(array[i], (dict, list)) else array[i]
                )
            else:
                del array[i]
        elif op == "rename":
            named = [p for p in paths if isinstance(p[-1], str)]
            if not named:
                continue
            path = draw(st.sampled_from(named))
            parent = _get(doc, path[:-1])
            new = _typo(path[-1], draw)
            parent[new] = parent.pop(path[-1])
        else:  # insert an unknown key into some table
            tables = [()] + [p for p in paths if isinstance(_get(doc, p), dict)]
            path = draw(st.sampled_from(tables))
            _get(doc, path)[draw(keys | st.sampled_from(["stifness", "unbalence", "sped", "x ", "colour"]))] = draw(
                values
            )
        log.append(f"{op} {path!r}" if op != "insert" else f"insert into {path!r}")
    return name, doc, log


# --- byte mutations ---------------------------------------------------------------------------


@st.composite
def mutated_bytes(draw: Any) -> tuple[str, bytes]:
    """A config's raw bytes with 1 to 4 byte-level mutations."""
    name = draw(st.sampled_from(sorted(RAW)))
    data = bytearray(RAW[name])
    for _ in range(draw(st.integers(1, 4))):
        op = draw(st.sampled_from(["flip", "insert", "delete", "duplicate-line", "truncate", "token"]))
        i = draw(st.integers(0, max(len(data) - 1, 0)))
        if op == "flip" and data:
            data[i] = draw(st.integers(0, 255))
        elif op == "insert":
            data[i:i] = draw(st.binary(min_size=1, max_size=8))
        elif op == "delete":
            del data[i : i + draw(st.integers(1, 64))]
        elif op == "duplicate-line":
            lines = bytes(data).split(b"\n")
            j = draw(st.integers(0, len(lines) - 1))
            lines.insert(j, lines[j])
            data = bytearray(b"\n".join(lines))
        elif op == "truncate":
            del data[i:]
        else:  # splice a TOML-significant token
            data[i:i] = draw(
                st.sampled_from(
                    [b"[", b"]", b"[[", b"=", b'"', b"'''", b"#", b",", b"\n", b"nan", b"-inf", b"\xef\xbb\xbf", b"\r"]
                )
            )
    return name, bytes(data)


# --- the property ---------------------------------------------------------------------------

_counter = itertools.count()


@pytest.fixture(scope="module")
def workdir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("fuzz")


def check_never_crashes(path: Path, fmt: str) -> None:
    result = CliRunner().invoke(app, ["check", "--format", fmt, str(path)], catch_exceptions=False, env=ENV)
    output = result.output
    assert result.exit_code in (0, 1, 2), output
    assert "Traceback" not in output
    assert "internal error" not in output, output
    if fmt == "json":
        document = json.loads(result.stdout)
        (record,) = document["results"]
        assert record["status"] == {0: "pass", 1: "fail", 2: "error"}[result.exit_code]
        if result.exit_code == 2:
            assert record["file"] == str(path)
            assert record["error"]["message"]
    if result.exit_code == 2:
        assert str(path) in output, output


def _with(name: str, path: Path_, value: Any) -> tuple[str, dict[str, Any], list[str]]:
    """A config with one value replaced: an explicit example for a crash the fuzzer found."""
    doc = json.loads(json.dumps(DOCUMENTS[name]))
    _get(doc, path[:-1])[path[-1]] = value
    return name, doc, [f"replace {path!r}"]


@FUZZ
@given(case=mutated_documents(), fmt=st.sampled_from(["text", "json"]))
def test_mutated_documents(workdir: Path, case: tuple[str, dict[str, Any], list[str]], fmt: str) -> None:
    name, doc, _log = case
    path = workdir / f"doc-{next(_counter)}-{name}"
    path.write_text(tomli_w.dumps(doc), encoding="utf-8")
    check_never_crashes(path, fmt)


#: Crashes the fuzzer found, always tried: (config, path, value, format).
REGRESSIONS = [
    ("uniform-beam.toml", ("mounts", 0, "stiffness"), 10**400, "text"),  # OverflowError in float()
    ("uniform-beam.toml", ("frame", "mass_per_length", 0), 1e300, "json"),  # nan in the JSON report
    ("uniform-beam.toml", ("rotor", "speed"), 5e-324, "text"),  # ZeroDivisionError
    ("genset-9l-720.toml", ("excitations", 0, "order"), 5e-324, "json"),  # inf in the JSON report
]


@pytest.mark.parametrize(
    ("name", "path", "value", "fmt"),
    REGRESSIONS,
    ids=["stiffness-10**400", "mass_per_length-1e300", "speed-5e-324", "order-5e-324"],
)
def test_fuzz_regressions(workdir: Path, name: str, path: Path_, value: Any, fmt: str) -> None:
    _name, doc, _log = _with(name, path, value)
    file = workdir / f"regression-{next(_counter)}-{name}"
    file.write_text(tomli_w.dumps(doc), encoding="utf-8")
    check_never_crashes(file, fmt)


@FUZZ_BYTES
@given(case=mutated_bytes(), fmt=st.sampled_from(["text", "json"]))
def test_mutated_bytes(workdir: Path, case: tuple[str, bytes], fmt: str) -> None:
    name, data = case
    path = workdir / f"bytes-{next(_counter)}-{name}"
    path.write_bytes(data)
    check_never_crashes(path, fmt)


def test_strategies_reach_every_outcome(workdir: Path) -> None:
    """Sanity check of the harness: an unmutated example is not exit 2, a broken one is."""
    for name, doc in DOCUMENTS.items():
        path = workdir / f"valid-{name}"
        path.write_text(tomli_w.dumps(doc), encoding="utf-8")
        result = CliRunner().invoke(app, ["check", str(path)], catch_exceptions=False, env=ENV)
        assert result.exit_code in (0, 1), result.output
    broken = workdir / "broken.toml"
    broken.write_bytes(RAW[CONFIG_FILES[0].name][:-40] + b"= [")
    result = CliRunner().invoke(app, ["check", str(broken)], catch_exceptions=False, env=ENV)
    assert result.exit_code == 2 and str(broken) in result.output


# --- every format, with waivers and project settings (issue 13 point 1) ----------------------

FORMATS = ["text", "quiet", "json", "json-lines", "sarif", "junit", "github", "markdown"]
_CODES = ["S101", "S203", "S204", "S205", "I101", "M101", "S9", "", "W104", "s101"]
_SELECTORS = ["S", "I", "M", "W", "S1", "S2", "I101", "W104", "", "X", "s", "S9"]


@st.composite
def waivers(draw: Any) -> list[dict[str, Any]]:
    """0 to 3 waivers: known and unknown codes, expired and current, with and without an excitation."""
    import datetime as dt

    out = []
    for _ in range(draw(st.integers(0, 3))):
        waiver: dict[str, Any] = {
            "code": draw(st.sampled_from(_CODES)),
            "reason": draw(st.sampled_from(["signed off", "", " ", "x" * 50])),
            "approved_by": draw(st.sampled_from(["QA", ""])),
            "expires": draw(st.sampled_from([dt.date(2000, 1, 1), dt.date(2999, 1, 1)])),
        }
        if draw(st.booleans()):
            waiver["excitation"] = draw(st.sampled_from(["rotor 1×", "firing order", "nope", ""]))
        out.append(waiver)
    return out


@st.composite
def project_settings(draw: Any) -> dict[str, Any] | None:
    """None (no settings file) or a dgvib.toml: selections valid and not, strictness, criteria."""
    if draw(st.booleans()):
        return None
    out: dict[str, Any] = {}
    for key in ("select", "ignore"):
        if draw(st.booleans()):
            out[key] = draw(st.lists(st.sampled_from(_SELECTORS), max_size=3))
    if draw(st.booleans()):
        out["strict"] = draw(st.sampled_from([True, False, "yes"]))
    if draw(st.booleans()):
        out["criteria"] = {"separation": draw(st.sampled_from([0.1, 0.3, 0.0, 2.0, "20 %"]))}
    return out


def check_every_format(folder: Path, fmt: str) -> None:
    import xml.etree.ElementTree as ET

    args = ["check", "-q" if fmt == "quiet" else "--format", *([] if fmt == "quiet" else [fmt]), "."]
    old = os.getcwd()
    os.chdir(folder)
    try:
        result = CliRunner().invoke(app, [a for a in args if a], catch_exceptions=False, env=ENV)
    finally:
        os.chdir(old)
    assert result.exit_code in (0, 1, 2), result.output
    out = result.stdout
    assert "Traceback" not in result.output, result.output
    if fmt == "sarif":  # its rule list names E900: look at the results
        found = [r["ruleId"] for run in json.loads(out)["runs"] for r in run["results"]]
        assert "E900" not in found, out
    else:
        assert "E900" not in result.output and "internal error" not in result.output, result.output
    if fmt == "json":
        json.loads(out)
    elif fmt == "json-lines":
        for line in out.splitlines():
            json.loads(line)
    elif fmt == "junit" and out.strip():
        ET.fromstring(out)
    elif fmt == "github":
        assert all(line.startswith("::") for line in out.splitlines() if line.strip()), out


@FUZZ
@given(
    case=mutated_documents(),
    waived=waivers(),
    project=project_settings(),
    fmt=st.sampled_from(FORMATS),
)
def test_files_waivers_and_settings_in_every_format(
    workdir: Path, case: tuple[str, dict[str, Any], list[str]], waived: list[dict[str, Any]], project: Any, fmt: str
) -> None:
    """Whatever the file, its waivers and the project's settings: exit 0, 1 or 2, never an internal
    error, and the machine-readable formats well formed."""
    name, doc, _log = case
    folder = workdir / f"gate-{next(_counter)}"
    folder.mkdir()
    (folder / ".git").mkdir()  # the top of a work tree: no settings from above
    if waived:
        doc["waivers"] = waived
    (folder / name).write_text(tomli_w.dumps(doc), encoding="utf-8")
    if project is not None:
        (folder / "dgvib.toml").write_text(tomli_w.dumps(project), encoding="utf-8")
    check_every_format(folder, fmt)
