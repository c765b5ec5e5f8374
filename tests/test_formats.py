"""CI output formats: json-lines, JUnit, GitHub workflow commands, SARIF 2.1.0, Markdown.

Outcomes come from real analyses of the example machines (one passing, one
failing, one with a waived failure, one with an expired waiver) and real input
errors raised by ``dgvib.loads`` (a TOML syntax error, an unknown key). Each
format is read back with a real consumer: xml.etree and junitparser for JUnit,
the official SARIF 2.1.0 schema (draft-04) for SARIF, a parser of the workflow
command grammar for GitHub, a table splitter for Markdown.
Self-contained: helpers live in this file (no conftest).
"""

from __future__ import annotations

import datetime as dt
import hashlib
import json
import os
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import jsonschema
import junitparser
import pytest

import dgvib
from dgvib.analysis.outcome import Outcome
from dgvib.errors import ERROR_CODES, InputError
from dgvib.inert import shown, unforged
from dgvib.physics.criteria import RULES, WARNINGS
from dgvib.report import github, jsonlines, junit, markdown, sarif
from dgvib.report.json import record

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "configs"
PASSING = CONFIGS / "genset-9l-720.toml"
FAILING = CONFIGS / "genset-bending-resonance.toml"
SARIF_SCHEMA = Path(__file__).resolve().parent / "data" / "sarif-schema-2.1.0.json"
TODAY = dt.date(2030, 1, 1)  # waivers are judged on a fixed day
REASON = "bending margin accepted: site measurement, report VR-42 (100% load, 12 Hz)"


def rel(path: Path) -> str:
    return path.relative_to(ROOT).as_posix()


def outcome_of(text: str, file: str) -> Outcome:
    """Check one machine file text the way the CLI does: a result, or the InputError wrapped."""
    sha = hashlib.sha256(text.encode()).hexdigest()
    try:
        result = dgvib.analyse(dgvib.loads(text, file=file), today=TODAY)
    except InputError as exc:
        return Outcome(file, error=exc, sha256=sha)
    return Outcome(file, result=result, sha256=sha)


def waiver(code: str, expires: str, reason: str = REASON) -> str:
    return (
        f'\n[[waivers]]\ncode = "{code}"\nreason = "{reason}"\n'
        f'approved_by = "A. Engineer, vibration lead"\nexpires = {expires}\n'
    )


FAILING_TEXT = FAILING.read_text(encoding="utf-8")
SYNTAX_ERROR = "[machine\nname = 'broken'\n"
UNKNOWN_KEY = FAILING_TEXT.replace("[machine]\n", "[machine]\nnmae = 'typo'\n", 1)


@pytest.fixture(scope="module")
def cases() -> dict[str, Outcome]:
    def load(path: Path) -> Outcome:
        result = dgvib.analyse(dgvib.load(rel(path)), today=TODAY)
        return Outcome(rel(path), result=result, sha256=hashlib.sha256(path.read_bytes()).hexdigest())

    # Files named relative to the repository root, as a CI job passes them.
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        out = {"pass": load(PASSING), "fail": load(FAILING)}
    finally:
        os.chdir(cwd)
    out["waived"] = outcome_of(FAILING_TEXT + waiver("S101", "2999-12-31"), "waived/genset-bending-resonance.toml")
    out["expired"] = outcome_of(FAILING_TEXT + waiver("S203", "2001-01-31"), "expired/genset-bending-resonance.toml")
    out["syntax"] = outcome_of(SYNTAX_ERROR, "bad/syntax-error.toml")
    out["unknown"] = outcome_of(UNKNOWN_KEY, "bad/unknown-key.toml")
    return out


@pytest.fixture(scope="module")
def outcomes(cases: dict[str, Outcome]) -> list[Outcome]:
    return list(cases.values())


def test_cases_are_what_the_tests_assume(cases: dict[str, Outcome]) -> None:
    assert cases["pass"].status == "pass"
    assert cases["fail"].status == "fail" and {c.code for c in cases["fail"].result.failed} == {"S101", "S203"}
    w = cases["waived"].result
    assert [c.code for c in w.checks if c.status == "waived"] == ["S101"]
    e = cases["expired"].result
    expired = [c for c in e.checks if c.code == "S203" and c.status == "fail"]
    assert expired and expired[0].waiver and expired[0].waiver.get("expired") == "true"
    assert cases["syntax"].error.code == "E002" and cases["syntax"].error.line == 1
    assert cases["unknown"].error.code == "E003" and cases["unknown"].error.key == "machine.nmae"
    assert cases["unknown"].error.line is not None


# ---------------------------------------------------------------- json-lines


def test_jsonlines_one_record_per_line(outcomes: list[Outcome]) -> None:
    for o in outcomes:
        text = jsonlines.line(o)
        assert text.endswith("\n") and text.count("\n") == 1
        assert json.loads(text) == json.loads(json.dumps(record(o)))
    lines = jsonlines.render(outcomes).splitlines()
    assert [json.loads(x)["file"] for x in lines] == [o.file for o in outcomes]
    assert [json.loads(x)["status"] for x in lines] == [o.status for o in outcomes]


def test_jsonlines_error_record_carries_code(cases: dict[str, Outcome]) -> None:
    rec = json.loads(jsonlines.line(cases["syntax"]))
    assert rec["status"] == "error" and rec["error"]["code"] == "E002" and rec["error"]["line"] == 1


def test_jsonlines_newline_in_a_value_stays_on_one_line() -> None:
    exc = InputError("two\nlines\u2028and a separator", file="a.toml", code="E003")
    text = jsonlines.line(Outcome("a.toml", error=exc))
    # str.splitlines() also breaks at U+2028: those are written escaped
    assert text.endswith("\n") and len(text.splitlines()) == 1
    assert json.loads(text)["error"]["message"] == exc.message


# ---------------------------------------------------------------- JUnit


def junit_tree(outcomes: list[Outcome]) -> ET.Element:
    return ET.fromstring(junit.render(outcomes).encode("utf-8"))


def test_junit_structure(outcomes: list[Outcome]) -> None:
    root = junit_tree(outcomes)
    assert root.tag == "testsuites"
    suites = list(root)
    assert [s.tag for s in suites] == ["testsuite"] * len(outcomes)
    assert [s.get("name") for s in suites] == [o.file for o in outcomes]
    totals = {"tests": 0, "failures": 0, "errors": 0}
    for suite, o in zip(suites, outcomes):
        # The schema's order: <properties> first, the test cases, <system-out> last.
        tags = [c.tag for c in suite]
        inner = [t for t in tags if t not in ("properties", "system-out")]
        assert tags == ["properties"] * ("properties" in tags) + inner + ["system-out"] * ("system-out" in tags)
        cases = [c for c in suite if c.tag == "testcase"]
        assert len(cases) == len(inner)
        assert all(c.get("classname") == o.file and c.get("name") for c in cases)
        for child in (x for c in cases for x in c):
            assert child.tag in ("failure", "error", "skipped", "system-out", "system-err")
        counts = {
            "tests": len(cases),
            "failures": sum(1 for c in cases if c.find("failure") is not None),
            "errors": sum(1 for c in cases if c.find("error") is not None),
            "skipped": sum(1 for c in cases if c.find("skipped") is not None),
        }
        assert {k: int(suite.get(k)) for k in counts} == counts
        if o.result is not None:
            r = o.result
            assert counts == {
                "tests": len(r.checks),
                "failures": len(r.failed),
                "errors": 0,
                "skipped": sum(c.status == "waived" for c in r.checks),
            }
            assert [c.get("name") for c in cases] == [f"{c.code} {c.name}" for c in r.checks]
        for k in totals:
            totals[k] += counts[k]
    assert {k: int(root.get(k)) for k in totals} == totals


def test_junit_syntax_error_is_an_error_testcase(cases: dict[str, Outcome], outcomes: list[Outcome]) -> None:
    suite = junit_tree(outcomes).find(f"testsuite[@name='{cases['syntax'].file}']")
    assert suite is not None
    (case,) = suite.findall("testcase")
    error = case.find("error")
    assert error is not None and case.find("failure") is None
    assert error.get("type") == "E002"
    assert "TOML syntax error" in error.get("message")
    assert "bad/syntax-error.toml:1" in error.text


def test_junit_unknown_key_names_key(cases: dict[str, Outcome], outcomes: list[Outcome]) -> None:
    suite = junit_tree(outcomes).find(f"testsuite[@name='{cases['unknown'].file}']")
    error = suite.find("testcase/error")
    assert error.get("type") == "E003"
    assert error.get("message").startswith("machine.nmae: ") and "'nmae'" in error.get("message")
    assert f":{cases['unknown'].error.line}" in error.text


def test_junit_failures_for_failed_checks(cases: dict[str, Outcome], outcomes: list[Outcome]) -> None:
    root = junit_tree(outcomes)
    failing = root.find(f"testsuite[@name='{cases['fail'].file}']")
    failures = failing.findall("testcase/failure")
    assert sorted(f.get("type") for f in failures) == sorted(c.code for c in cases["fail"].result.failed)
    s101 = next(f for f in failures if f.get("type") == "S101")
    assert "+9%" in s101.get("message") and "±20%" in s101.get("message")
    assert f"{cases['fail'].file}:{cases['fail'].result.failed[0].line}" in s101.text
    passing = root.find(f"testsuite[@name='{cases['pass'].file}']")
    assert passing.findall("testcase/failure") == []
    assert len(passing.findall("testcase")) == len(cases["pass"].result.checks) >= 30  # one per check


def test_junit_waived_and_expired(cases: dict[str, Outcome], outcomes: list[Outcome]) -> None:
    root = junit_tree(outcomes)
    waived = root.find(f"testsuite[@name='{cases['waived'].file}']")
    (skipped,) = waived.findall("testcase/skipped")
    assert skipped.get("message") == f"waived: {REASON} (A. Engineer, vibration lead, 2999-12-31)"
    assert [f.get("type") for f in waived.findall("testcase/failure")] == ["S203"]
    expired = root.find(f"testsuite[@name='{cases['expired'].file}']")
    s203 = next(f for f in expired.findall("testcase/failure") if f.get("type") == "S203")
    assert "waiver expired on 2001-01-31" in s203.text


def test_junit_with_junitparser(outcomes: list[Outcome], tmp_path: Path) -> None:
    path = tmp_path / "report.xml"
    path.write_text(junit.render(outcomes), encoding="utf-8")
    xml = junitparser.JUnitXml.fromfile(str(path))
    suites = list(xml)
    assert [s.name for s in suites] == [o.file for o in outcomes]
    for suite, o in zip(suites, outcomes):
        cases = list(suite)
        kinds = [type(r).__name__ for case in cases for r in case.result]
        assert (suite.tests, suite.failures, suite.errors, suite.skipped) == (
            len(cases),
            kinds.count("Failure"),
            kinds.count("Error"),
            kinds.count("Skipped"),
        )
        if o.error is not None:
            (case,) = cases
            (err,) = case.result
            assert isinstance(err, junitparser.Error) and err.type == o.error.code
        else:
            failed = [case for case in cases if any(isinstance(r, junitparser.Failure) for r in case.result)]
            assert len(failed) == len(o.result.failed)
            assert all(case.classname == o.file for case in cases)
    assert xml.tests == sum(s.tests for s in suites)
    assert xml.errors == 2 and xml.failures == sum(len(o.result.failed) for o in outcomes if o.result)


def test_junit_escapes_markup_and_control_characters(tmp_path: Path) -> None:
    # A quoted TOML key may hold any character, even ones XML 1.0 forbids.
    text = FAILING_TEXT.replace("[machine]\n", '[machine]\n"a<b>&\\"c\\u0001" = 1\n', 1)
    o = outcome_of(text, 'dir/<odd> & "quoted".toml')
    assert o.error is not None and "\x01" in o.error.message
    root = junit_tree([o])
    assert root.find("testsuite").get("name") == 'dir/<odd> & "quoted".toml'
    message = root.find("testsuite/testcase/error").get("message")
    assert 'a<b>&"c\\x01' in message and "\x01" not in message


def test_junit_is_deterministic(outcomes: list[Outcome]) -> None:
    a, b = junit.render(outcomes), junit.render(outcomes)
    assert a == b
    assert a.startswith('<?xml version="1.0" encoding="UTF-8"?>')
    assert "timestamp" not in a and "hostname" not in a


# ---------------------------------------------------------------- SARIF


@pytest.fixture(scope="module")
def sarif_validator():
    schema = json.loads(SARIF_SCHEMA.read_text(encoding="utf-8"))
    jsonschema.Draft4Validator.check_schema(schema)
    return jsonschema.Draft4Validator(schema)


def sarif_doc(outcomes: list[Outcome]) -> dict:
    return json.loads(sarif.render(outcomes))


def test_sarif_validates_against_the_official_schema(outcomes: list[Outcome], sarif_validator) -> None:
    doc = sarif_doc(outcomes)
    errors = sorted(sarif_validator.iter_errors(doc), key=lambda e: list(e.path))
    assert not errors, [f"{list(e.path)}: {e.message}" for e in errors]
    # the validator is not a rubber stamp: a wrong level is rejected
    doc["runs"][0]["results"][0]["level"] = "fatal"
    assert list(sarif_validator.iter_errors(doc))


def test_sarif_header_and_rules(outcomes: list[Outcome]) -> None:
    doc = sarif_doc(outcomes)
    assert doc["$schema"] == "https://json.schemastore.org/sarif-2.1.0.json" and doc["version"] == "2.1.0"
    (run,) = doc["runs"]
    driver = run["tool"]["driver"]
    assert driver["name"] == "dgvib" and driver["version"] == dgvib.__version__
    assert driver["informationUri"].startswith("https://")
    ids = [r["id"] for r in driver["rules"]]
    assert ids == [r.code for r in RULES] + [r.code for r in WARNINGS] + list(ERROR_CODES)
    for rule in driver["rules"]:
        assert rule["shortDescription"]["text"] and rule["fullDescription"]["text"]
        assert rule["defaultConfiguration"]["level"] == ("warning" if rule["id"].startswith("W") else "error")


def test_sarif_results_consistent_with_rules(cases: dict[str, Outcome], outcomes: list[Outcome]) -> None:
    (run,) = sarif_doc(outcomes)["runs"]
    rules = run["tool"]["driver"]["rules"]
    results = run["results"]
    expected = sum(1 for o in outcomes if o.error) + sum(
        1 for o in outcomes if o.result for c in o.result.checks if c.status in ("fail", "waived")
    )
    assert len(results) == expected
    for res in results:
        assert rules[res["ruleIndex"]]["id"] == res["ruleId"]
        (loc,) = res["locations"]
        phys = loc["physicalLocation"]
        assert "\\" not in phys["artifactLocation"]["uri"] and not phys["artifactLocation"]["uri"].startswith("/")
        assert isinstance(phys["region"]["startLine"], int) and phys["region"]["startLine"] >= 1
    by_file: dict[str, list[dict]] = {}
    for res in results:
        by_file.setdefault(res["locations"][0]["physicalLocation"]["artifactLocation"]["uri"], []).append(res)
    assert cases["pass"].file not in by_file
    fail = by_file[cases["fail"].file]
    assert sorted(r["ruleId"] for r in fail) == sorted(c.code for c in cases["fail"].result.failed)
    assert all(r["level"] == "error" and "suppressions" not in r for r in fail)
    s101 = next(r for r in fail if r["ruleId"] == "S101")
    assert s101["locations"][0]["physicalLocation"]["region"]["startLine"] == cases["fail"].result.failed[0].line
    (syntax,) = by_file[cases["syntax"].file]
    assert (syntax["ruleId"], syntax["level"]) == ("E002", "error")
    assert syntax["locations"][0]["physicalLocation"]["region"]["startLine"] == 1
    (unknown,) = by_file[cases["unknown"].file]
    assert unknown["ruleId"] == "E003" and "nmae" in unknown["message"]["text"]


def test_sarif_waiver_is_a_suppression(cases: dict[str, Outcome], outcomes: list[Outcome]) -> None:
    (run,) = sarif_doc(outcomes)["runs"]
    waived = [r for r in run["results"] if "suppressions" in r]
    (w,) = waived
    assert w["ruleId"] == "S101" and w["level"] == "note"
    assert w["locations"][0]["physicalLocation"]["artifactLocation"]["uri"] == cases["waived"].file
    (s,) = w["suppressions"]
    assert s["kind"] == "external" and s["justification"] == REASON


def test_sarif_uri_and_missing_line(sarif_validator) -> None:
    exc = InputError("no such file", file="x", code="E001")
    doc = sarif_doc([Outcome("dir\\sub dir\\machine #1.toml", error=exc)])
    assert not list(sarif_validator.iter_errors(doc))
    (res,) = doc["runs"][0]["results"]
    phys = res["locations"][0]["physicalLocation"]
    assert phys["artifactLocation"]["uri"] == "dir/sub%20dir/machine%20%231.toml"
    assert "region" not in phys
    assert doc["runs"][0]["tool"]["driver"]["rules"][res["ruleIndex"]]["id"] == "E001"


def test_sarif_is_deterministic(outcomes: list[Outcome]) -> None:
    assert sarif.render(outcomes) == sarif.render(outcomes)


# ---------------------------------------------------------------- GitHub

COMMAND = re.compile(r"^::(?P<cmd>error|warning|notice)(?: (?P<props>[^:]*))?::(?P<message>.*)$")


def unescape(text: str) -> str:
    for escaped, char in (("%0D", "\r"), ("%0A", "\n"), ("%3A", ":"), ("%2C", ","), ("%25", "%")):
        text = text.replace(escaped, char)
    return text


def parse_commands(text: str) -> list[dict]:
    assert text.endswith("\n")
    out = []
    for line in text.splitlines():
        m = COMMAND.match(line)
        assert m, f"not a workflow command: {line!r}"
        props = {}
        if m["props"]:
            for item in m["props"].split(","):
                key, _, value = item.partition("=")
                props[key] = unescape(value)
        out.append({"cmd": m["cmd"], "message": unescape(m["message"]), **props})
    return out


def test_github_one_command_per_finding(cases: dict[str, Outcome], outcomes: list[Outcome]) -> None:
    cmds = parse_commands(github.render(outcomes))
    n_fail = sum(len(o.result.failed) for o in outcomes if o.result)
    n_waived = sum(c.status == "waived" for o in outcomes if o.result for c in o.result.checks)
    assert len(cmds) == n_fail + n_waived + 2 + 1  # + two input errors + the summary
    assert cmds[-1]["cmd"] == "notice" and "6 files" in cmds[-1]["message"] and "file" not in cmds[-1]
    findings = cmds[:-1]
    assert not any(c["file"] == cases["pass"].file for c in findings)
    fail = [c for c in findings if c["file"] == cases["fail"].file]
    assert sorted(c["title"] for c in fail) == sorted(c.code for c in cases["fail"].result.failed)
    assert all(c["cmd"] == "error" and c["line"] == str(cases["fail"].result.failed[0].line) for c in fail)
    (syntax,) = [c for c in findings if c["file"] == cases["syntax"].file]
    assert syntax == {
        "cmd": "error",
        "file": "bad/syntax-error.toml",
        "line": "1",
        "title": "E002",
        "message": cases["syntax"].error.message,
    }
    (unknown,) = [c for c in findings if c["file"] == cases["unknown"].file]
    assert unknown["title"] == "E003" and unknown["line"] == str(cases["unknown"].error.line)
    assert unknown["message"] == f"machine.nmae: {cases['unknown'].error.message}"
    waived = [c for c in findings if c["cmd"] == "notice"]
    assert [(c["file"], c["title"]) for c in waived] == [(cases["waived"].file, "S101")]
    assert f"waived: {REASON} (A. Engineer, vibration lead, 2999-12-31)" in waived[0]["message"]


def test_github_line_omitted_when_unknown() -> None:
    exc = InputError("no such file", file="gone.toml", code="E001")
    (cmd, _summary) = parse_commands(github.render([Outcome("gone.toml", error=exc)]))
    assert cmd == {"cmd": "error", "file": "gone.toml", "title": "E001", "message": "no such file"}


@pytest.mark.parametrize(
    "message",
    [
        "100% sure",
        "line one\nline two",
        "cr\r\nlf",
        "a, b, c",
        "key: value",
        "%0A is not a newline",
        "::error::injected",
        "all of them: 50%,\n::warning file=x::y\r",
    ],
)
def test_github_escaping_round_trips(message: str) -> None:
    file = "dir, with: 100% odd\nname.toml"
    exc = InputError(message, file=file, line=7, code="E003")
    text = github.render([Outcome(file, error=exc)])
    assert len(text.splitlines()) == 2  # the finding and the summary: nothing broke out of its line
    (cmd, _summary) = parse_commands(text)
    # What the runner reads back is the text shown inert (a line break written \n), exactly; a message
    # that would start a command ("::error::…", were it on a line of its own) starts with a backslash.
    shown_file, shown_message = shown(file), unforged(shown(message))
    assert cmd == {"cmd": "error", "file": shown_file, "line": "7", "title": "E003", "message": shown_message}


def test_github_escape_rules() -> None:
    assert github.escape_data("%\r\n,:") == "%25%0D%0A,:"
    assert github.escape_property("%\r\n,:") == "%25%0D%0A%2C%3A"


# ---------------------------------------------------------------- Markdown


def table_rows(text: str) -> list[list[str]]:
    rows = [line for line in text.splitlines() if line.startswith("|")]
    return [[cell.strip() for cell in re.split(r"(?<!\\)\|", row)[1:-1]] for row in rows]


def modes_cell(r: dgvib.Result) -> str:
    """The bending-modes cell: the count, and the cut-off when "auto" chose it."""
    return f"{r.bending_modes}" + (f" (auto, < {r.mode_cutoff_hz:.0f} Hz)" if r.mode_cutoff_hz is not None else "")


def test_markdown_table_has_a_row_per_file(cases: dict[str, Outcome], outcomes: list[Outcome]) -> None:
    text = markdown.render(outcomes)
    header, rule, *rows = table_rows(text)
    assert header == [
        "file",
        "machine",
        "status",
        "mounted bending Hz",
        "p_T1 Hz",
        "p_T2 Hz",
        "bending modes",
        "failed checks",
    ]
    assert all(re.fullmatch(r"-+:?", c) for c in rule)
    assert len(rows) == len(outcomes) and all(len(r) == 8 for r in rows)
    assert [r[0] for r in rows] == [markdown.escape(o.file) for o in outcomes]
    row = dict(zip([o.file for o in outcomes], rows))
    f = cases["fail"].result.frequencies
    assert row[cases["fail"].file][2:] == [
        "fail",
        f"{f.mounted_bending:.2f}",
        f"{f.rigid[0]:.2f}",
        f"{f.rigid[1]:.2f}",
        modes_cell(cases["fail"].result),
        "S101, S203",
    ]
    assert row[cases["pass"].file][2] == "pass" and row[cases["pass"].file][7] == ""
    assert row[cases["waived"].file][7] == "S203; waived: S101"
    assert row[cases["syntax"].file][2] == "error E002"


def test_markdown_heading_and_findings(cases: dict[str, Outcome], outcomes: list[Outcome]) -> None:
    text = markdown.render(outcomes)
    assert text.splitlines()[0] == "## dgvib: 6 files: 1 passed, 3 failed, 2 could not be evaluated"
    fail = cases["fail"]
    line = fail.result.failed[0].line
    assert re.search(rf"^- {re.escape(markdown.escape(f'{fail.file}:{line}'))} \*\*S101\*\* .*\+9%", text, re.M)
    e = cases["unknown"].error
    assert f"- {markdown.escape(f'bad/unknown-key.toml:{e.line}')} `machine.nmae`: " in text
    assert f"- {markdown.escape('bad/syntax-error.toml:1')}: TOML syntax error: " in text
    assert "waived: " + markdown.escape(REASON) in text


def test_markdown_escapes_pipes_in_cells() -> None:
    text = FAILING_TEXT.replace('name = "720 rpm genset', 'name = "A | B *bold* genset', 1)
    o = outcome_of(text, "pipes|in|name.toml")
    assert o.result is not None and "|" in o.result.machine
    (_header, _rule, row) = table_rows(markdown.render([o]))
    assert len(row) == len(markdown.COLUMNS)
    assert row[0] == "pipes\\|in\\|name.toml" and row[1].startswith("A \\| B \\*bold\\*")


# ---------------------------------------------------------------- validated only (dgvib validate)


def test_validated_only_outcomes_are_not_findings(cases: dict[str, Outcome], sarif_validator) -> None:
    valid = Outcome(cases["pass"].file, sha256=cases["pass"].sha256, valid=True)
    outcomes = [valid, cases["syntax"]]
    cmds = parse_commands(github.render(outcomes))
    assert [c["title"] for c in cmds] == ["E002", "dgvib"]
    assert cmds[-1]["message"] == "2 files: 1 valid, 1 invalid"
    doc = sarif_doc(outcomes)
    assert not list(sarif_validator.iter_errors(doc))
    assert [r["ruleId"] for r in doc["runs"][0]["results"]] == ["E002"]
    suite = junit_tree(outcomes).find("testsuite")
    assert (suite.get("name"), suite.get("tests"), suite.get("failures"), suite.get("errors")) == (
        valid.file,
        "1",
        "0",
        "0",
    )
    (_header, _rule, *rows) = table_rows(markdown.render(outcomes))
    assert [r[2] for r in rows] == ["valid", "error E002"]
