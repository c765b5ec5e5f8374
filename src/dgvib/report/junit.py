"""``dgvib check --format junit``: JUnit XML for GitLab, Jenkins and other CI test reports.

The common JUnit schema (``testsuites > testsuite > testcase > failure | error |
skipped``): a ``<testsuite>`` per file, named by its path as given, with a
``<testcase>`` per check (classname = the file, name = ``"CODE check name"``).
A failed check is a ``<failure type="CODE">``, a waived check is ``<skipped>``
with the sign-off, and a file that could not be evaluated (a TOML syntax error,
an invalid description, ...) is one ``<testcase>`` holding an
``<error type="E00x">``, so broken files show up in the test report, not only on
stderr. Plausibility warnings (W1xx) are ``<properties>`` of the suite
(``warning W104`` = ``key: message``) and lines of its ``<system-out>``; in a
strict run, where they fail it, each is a ``<testcase>`` with a ``<failure>``. Attributes outside the common schema (timestamps, hostnames, file/line
on test cases) are left out: the output depends only on the outcomes, and the
location of a finding is in the text of its failure or error.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence

from dgvib.analysis.outcome import Outcome
from dgvib.analysis.result import Check, Result
from dgvib.errors import ERROR_CODES, InputError
from dgvib.inert import markup_lines, shown
from dgvib.report.text import margin_text


def _xml_text(text: str) -> str:
    """Text for an element: each line shown inert (:func:`dgvib.inert.shown`), the report's own
    line breaks kept. XML 1.0 forbids most control characters even escaped (ElementTree would
    write them as they are, an unparsable file); none is left, nor a bidi override or a lone
    surrogate."""
    return "\n".join(shown(line) for line in text.split("\n"))


def _sub(parent: ET.Element, tag: str, text: str | None = None, **attrib: str) -> ET.Element:
    """A child element; attributes are one line each, shown inert (a name's newline is ``\\n``)."""
    element = ET.SubElement(parent, tag, {k: shown(v) for k, v in attrib.items()})
    if text is not None:
        element.text = _xml_text(text)
    return element


def _where(file: str, key: str | None, line: int | None) -> str:
    """``file:line (key)``, one line: the file's name and the key shown inert."""
    place = f"{shown(file)}:{line}" if line is not None else shown(file)
    return f"{place} ({shown(key)})" if key else place


def testcase_name(check: Check) -> str:
    """``"S101 mounted bending p vs rotor 1×"``."""
    return f"{check.code} {check.name}"


def error_testcase_name(error: InputError) -> str:
    """``"E002 TOML syntax error"``: the code and what it stands for."""
    return f"{error.code} {ERROR_CODES.get(error.code, 'input error')}"


def _check_case(suite: ET.Element, file: str, check: Check) -> None:
    case = _sub(suite, "testcase", classname=file, name=testcase_name(check))
    detail = margin_text(check)
    if check.status == "fail":
        body = f"{_where(file, check.key, check.line)}: {check.code} {shown(check.name)}: {detail}"
        if check.waiver:
            w = check.waiver
            body += "\n" + shown(
                f"waiver expired on {w.get('expires')} (approved by {w.get('approved_by')}: {w.get('reason')})"
            )
        _sub(case, "failure", body, message=f"{check.name}: {detail}", type=check.code)
    elif check.status == "waived":
        w = check.waiver or {}
        _sub(
            case,
            "skipped",
            f"{_where(file, check.key, check.line)}: {check.code} {shown(check.name)}: {detail}",
            message=f"waived: {w.get('reason', '')} ({w.get('approved_by', '')}, {w.get('expires', '')})",
        )


def _error_case(suite: ET.Element, file: str, error: InputError) -> None:
    """One test case for the file, its error text listing every problem, each at its line."""
    case = _sub(suite, "testcase", classname=file, name=error_testcase_name(error))
    what = f"{error.key}: {error.message}" if error.key else error.message
    body = "\n".join(
        f"{_where(file, None, p.line)}: {p.code} {shown(p.key) + ': ' if p.key else ''}{shown(p.message)}"
        for p in error.problems
    )
    _sub(case, "error", body, message=what, type=error.code)


def _model_properties(suite: ET.Element, r: Result) -> None:
    """How many bending modes the reduced model kept, and why, as suite properties (first child)."""
    props = suite.find("properties")
    if props is None:
        props = ET.Element("properties")
        suite.insert(0, props)
    _sub(props, "property", name="bending_modes", value=str(r.bending_modes))
    _sub(props, "property", name="reduced model", value=r.modes_kept)
    note = r.selection.note
    if note is not None:  # which settings file applied, and what it left out
        _sub(props, "property", name="selection", value=note)


def _warnings(suite: ET.Element, outcome: Outcome, counts: dict[str, int]) -> None:
    """Plausibility warnings: suite properties and system-out; failing test cases in a strict run."""
    r = outcome.result
    if r is None or not r.warnings:
        return
    props = ET.Element("properties")
    suite.insert(0, props)  # the schema puts <properties> first
    lines = []
    for w in r.warnings:
        text = f"{w.key}: {w.message}" if w.key else w.message
        _sub(props, "property", name=f"warning {w.code}", value=text)
        lines.append(f"{_where(outcome.file, w.key, w.line)}: {w.code} warning: {shown(w.message)}")
        if r.strict:
            case = _sub(suite, "testcase", classname=outcome.file, name=f"{w.code} {w.summary}")
            _sub(case, "failure", lines[-1], message=text, type=w.code)
            counts["tests"] += 1
            counts["failures"] += 1
    _sub(suite, "system-out", "\n".join(lines))


def tree(outcomes: Sequence[Outcome]) -> ET.Element:
    """The ``<testsuites>`` element."""
    root = ET.Element("testsuites", name="dgvib")
    totals = dict.fromkeys(("tests", "failures", "errors", "skipped"), 0)
    for outcome in outcomes:
        suite = _sub(root, "testsuite", name=outcome.file)
        if outcome.result is not None:
            checks = outcome.result.checks
            counts = {
                "tests": len(checks),
                "failures": sum(c.status == "fail" for c in checks),
                "errors": 0,
                "skipped": sum(c.status == "waived" for c in checks),
            }
            for check in checks:
                _check_case(suite, outcome.file, check)
            _warnings(suite, outcome, counts)
            _model_properties(suite, outcome.result)
        elif outcome.error is None:  # validated only (``dgvib validate``): one passing case
            counts = {"tests": 1, "failures": 0, "errors": 0, "skipped": 0}
            _sub(suite, "testcase", classname=outcome.file, name="valid machine description")
        else:
            counts = {"tests": 1, "failures": 0, "errors": 1, "skipped": 0}
            _error_case(suite, outcome.file, outcome.error)
        # Attribute order of the schema: name, tests, failures, errors, skipped.
        for k, v in counts.items():
            suite.set(k, str(v))
            totals[k] += v
    for k in ("tests", "failures", "errors"):  # <testsuites> has no skipped attribute in the schema
        root.set(k, str(totals[k]))
    return root


def render(outcomes: Sequence[Outcome], skipped: Mapping[str, int] | None = None) -> str:
    """The JUnit XML document, UTF-8, indented, ending in a newline (``skipped``: unused, JUnit has no
    place for files a search left out)."""
    root = tree(outcomes)
    ET.indent(root)
    # A body line starts with the file's name: no CI runner must read it as a workflow command.
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + markup_lines(ET.tostring(root, encoding="unicode")) + "\n"
