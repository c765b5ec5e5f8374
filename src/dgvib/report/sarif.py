"""``dgvib check --format sarif``: SARIF 2.1.0 for code-scanning dashboards.

One run; the driver's rules are every check rule (:data:`dgvib.physics.criteria.RULES`),
every plausibility warning (:data:`dgvib.physics.criteria.WARNINGS`), then every
input-error code (:data:`dgvib.errors.ERROR_CODES`), and each result's ``ruleIndex``
points into that array. Results: failed checks (level ``error``), waived checks
(level ``note``, with an external suppression whose justification is the waiver's
reason), plausibility warnings (level ``warning``; ``error`` in a strict run), and
files that could not be evaluated (level ``error``, ruleId ``E00x``). Locations are the file as given, as a
relative URI reference with forward slashes (percent-encoded where a URI needs
it), with ``region.startLine`` where the line is known. Deterministic: no
timestamps, fixed key order.
"""

from __future__ import annotations

import hashlib
import math
import re
from collections.abc import Mapping, Sequence
from typing import Any
from urllib.parse import quote

from dgvib import __version__
from dgvib.analysis.outcome import Outcome, summary
from dgvib.analysis.result import Check, PlausibilityWarning
from dgvib.errors import ERROR_CODES, InputError
from dgvib.inert import dumps
from dgvib.physics.criteria import RULES, WARNINGS
from dgvib.report.text import margin_text

SCHEMA = "https://json.schemastore.org/sarif-2.1.0.json"
VERSION = "2.1.0"
#: Where a reader of the dashboard learns what the tool is: the README at the project
#: home of pyproject.toml's [project.urls] (a placeholder until the repository is public).
INFORMATION_URI = "https://github.com/dgvib/dgvib/blob/HEAD/README.md"
#: Each rule's help: the README section that lists its code (GitHub's heading anchors).
HELP_URI = {
    "check": INFORMATION_URI + "#check-codes",
    "plausibility": INFORMATION_URI + "#warning-codes",
    "input": INFORMATION_URI + "#output-formats",  # the input-error-code table
}

_KIND_TEXT = {
    "separation": (
        "Frequency separation: the natural frequency must lie outside ±(required separation) "
        "of each excitation frequency."
    ),
    "isolation": (
        "Vibration isolation: the rotor frequency divided by the rigid-body frequency "
        "must be at least the isolation ratio."
    ),
    "static": (
        "Static equilibrium under gravity (in a spatial analysis also with the torque reaction) on the "
        "mounts' static stiffnesses: loads, deflections and level difference within the mounts' ratings, "
        "no mount in tension."
    ),
}


def rules() -> list[dict[str, Any]]:
    """The driver's rules: check rules, then error codes (the order ``ruleIndex`` refers to)."""
    out: list[dict[str, Any]] = []
    for rule in RULES:
        out.append(
            {
                "id": rule.code,
                "name": f"{rule.kind}-{rule.frequency}".replace("_", "-"),
                "shortDescription": {"text": rule.summary},
                "fullDescription": {"text": f"{rule.code}: {rule.summary}. {_KIND_TEXT[rule.kind]}"},
                "helpUri": HELP_URI["check"],
                "defaultConfiguration": {"level": "error"},
                "properties": {"kind": rule.kind, "frequency": rule.frequency},
            }
        )
    for rule in WARNINGS:
        out.append(
            {
                "id": rule.code,
                "name": f"plausibility-{rule.code.lower()}",
                "shortDescription": {"text": rule.summary},
                "fullDescription": {
                    "text": f"{rule.code}: {rule.summary} (a plausibility warning: it fails the run only when strict)."
                },
                "helpUri": HELP_URI["plausibility"],
                "defaultConfiguration": {"level": "warning"},
                "properties": {"kind": "plausibility"},
            }
        )
    for code, description in ERROR_CODES.items():
        out.append(
            {
                "id": code,
                "shortDescription": {"text": description},
                "fullDescription": {"text": f"{code}: the machine file cannot be evaluated: {description}."},
                "helpUri": HELP_URI["input"],
                "defaultConfiguration": {"level": "error"},
                "properties": {"kind": "input"},
            }
        )
    return out


def _index() -> dict[str, int]:
    return {rule["id"]: i for i, rule in enumerate(rules())}


def artifact_uri(file: str) -> str:
    """The file as a URI reference: a relative path stays relative; an absolute path becomes ``file://``.

    Percent-encoded from the name's bytes (RFC 3986): UTF-8, and a byte that is not UTF-8 (a file
    name Python holds as a lone surrogate, ``\\udcff``) as itself, ``%FF``; a ``:`` in the first
    segment of a relative path is encoded too, so it cannot read as a URI scheme.
    """
    path = file.replace("\\", "/")
    while path.startswith("./"):
        path = path[2:]
    raw = path.encode("utf-8", "surrogateescape")
    if re.match(r"^[A-Za-z]:/", path):  # Windows drive
        return "file:///" + raw[:2].decode("ascii") + quote(raw[2:], safe="/")
    if path.startswith("/"):
        return "file://" + quote(raw, safe="/")
    return quote(raw, safe="/")


def _location(file: str, line: int | None) -> dict[str, Any]:
    physical: dict[str, Any] = {"artifactLocation": {"uri": artifact_uri(file)}}
    if line is not None and line >= 1:
        physical["region"] = {"startLine": line}
    return {"physicalLocation": physical}


def _number(value: float | None) -> float | None:
    """A finite number, or None (JSON has no NaN or infinity)."""
    return value if value is not None and math.isfinite(value) else None


def _fingerprint(*parts: str) -> str:
    return hashlib.sha256("\0".join(parts).encode("utf-8", "surrogatepass")).hexdigest()


def _check_result(file: str, check: Check, index: dict[str, int]) -> dict[str, Any]:
    message = f"{check.name}: {margin_text(check)}"
    waiver = check.waiver or {}
    if check.status == "fail" and waiver:
        message += (
            f" (waiver expired on {waiver.get('expires')}, approved by "
            f"{waiver.get('approved_by')}: {waiver.get('reason')})"
        )
    result: dict[str, Any] = {
        "ruleId": check.code,
        "ruleIndex": index[check.code],
        "level": "error" if check.status == "fail" else "note",
        "message": {"text": message},
        "locations": [_location(file, check.line)],
        "partialFingerprints": {"dgvibFinding/v1": _fingerprint(file, check.code, check.name)},
        "properties": {
            "status": check.status,
            "kind": check.kind,
            "frequency_hz": _number(check.frequency_hz),
            "excitation": check.excitation,
            "excitation_hz": _number(check.excitation_hz),
            "margin": _number(check.margin),
            "value": _number(check.value),
            "required": _number(check.required),
            "key": check.key,
        },
    }
    if check.status == "waived":
        result["suppressions"] = [
            {
                "kind": "external",
                "status": "accepted",
                "justification": waiver.get("reason", ""),
                "properties": {"approved_by": waiver.get("approved_by", ""), "expires": waiver.get("expires", "")},
            }
        ]
    return result


def _warning_result(file: str, w: PlausibilityWarning, strict: bool, index: dict[str, int]) -> dict[str, Any]:
    """A plausibility warning: level warning (error in a strict run, where it fails)."""
    return {
        "ruleId": w.code,
        "ruleIndex": index[w.code],
        "level": "error" if strict else "warning",
        "message": {"text": f"{w.key}: {w.message}" if w.key else w.message},
        "locations": [_location(file, w.line)],
        "partialFingerprints": {"dgvibFinding/v1": _fingerprint(file, w.code, w.key)},
        "properties": {"key": w.key, "kind": "plausibility"},
    }


def _error_result(file: str, error: InputError, index: dict[str, int]) -> dict[str, Any]:
    what = f"{error.key}: {error.message}" if error.key else error.message
    result: dict[str, Any] = {"ruleId": error.code}
    if error.code in index:
        result["ruleIndex"] = index[error.code]
    result.update(
        {
            "level": "error",
            "message": {"text": what},
            "locations": [_location(file, error.line)],
            "partialFingerprints": {"dgvibFinding/v1": _fingerprint(file, error.code, error.key or "")},
            "properties": {"key": error.key},
        }
    )
    return result


def document(outcomes: Sequence[Outcome]) -> dict[str, Any]:
    """The SARIF log as a dict."""
    index = _index()
    results: list[dict[str, Any]] = []
    for o in outcomes:
        if o.error is not None:
            results.extend(_error_result(o.file, e, index) for e in o.error.problems)
        if o.result is None:  # an input error, or validated only (nothing to report)
            continue
        results.extend(_check_result(o.file, c, index) for c in o.result.checks if c.status in ("fail", "waived"))
        results.extend(_warning_result(o.file, w, o.result.strict, index) for w in o.result.warnings)
    return {
        "$schema": SCHEMA,
        "version": VERSION,
        "runs": [
            {
                "tool": {
                    "driver": {
                        "name": "dgvib",
                        "version": __version__,
                        "semanticVersion": __version__,
                        "informationUri": INFORMATION_URI,
                        "rules": rules(),
                    },
                },
                "columnKind": "unicodeCodePoints",
                # Each analysed file with how its reduced model was built (for dashboards that show passes too).
                "artifacts": [
                    {
                        "location": {"uri": artifact_uri(o.file)},
                        "properties": {
                            "status": o.result.status,
                            "bending_modes": o.result.bending_modes,
                            "mode_cutoff_hz": _number(o.result.mode_cutoff_hz),
                            "reduced_model": o.result.modes_kept,
                            "selection": o.result.selection.note,
                        },
                    }
                    for o in outcomes
                    if o.result is not None
                ],
                "results": results,
            }
        ],
    }


def render(outcomes: Sequence[Outcome], skipped: Mapping[str, int] | None = None) -> str:
    """The SARIF log as JSON text, ending in a newline."""
    # Messages keep the file's text (JSON escapes control characters); a file name that is not
    # UTF-8 has its bytes written as \udcff, so the log is valid UTF-8 (the URIs are percent-encoded).
    log = document(outcomes)
    log["runs"][0]["properties"] = {"summary": summary(outcomes, skipped)}  # files checked and left out
    return dumps(log, indent=2, ensure_ascii=False, allow_nan=False) + "\n"
