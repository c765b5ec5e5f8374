"""``dgvib check --format markdown``: a summary for a pull-request comment or ``$GITHUB_STEP_SUMMARY``.

A heading with the counts, a table with a row per file (machine, status, the
partial-system frequencies the paper judges, the codes of failed checks), then
the findings: failed checks with their margins, waived checks with their
sign-off, and files that could not be evaluated with ``file:line key message``.
Text from machine files is escaped, so a ``|`` or a ``*`` in a name cannot break
the table or the formatting.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

from dgvib.report.outcome import EXIT_ERROR, EXIT_FAIL, Outcome, exit_status, summary
from dgvib.report.text import margin_text

COLUMNS = ("file", "machine", "status", "mounted bending Hz", "p_T1 Hz", "p_T2 Hz", "failed checks")
_VERDICT = {0: "all checks pass", EXIT_FAIL: "checks fail", EXIT_ERROR: "files could not be evaluated"}
_SPECIAL = re.compile(r"([\\`*_\[\]<>|~&#!])")


def escape(text: str) -> str:
    """Text as literal Markdown on one line: markup characters backslash-escaped (``|`` → ``\\|``)."""
    return _SPECIAL.sub(r"\\\1", re.sub(r"[\r\n]+", " ", text))


def _unique(codes: Sequence[str]) -> list[str]:
    return list(dict.fromkeys(codes))


def _row(o: Outcome) -> list[str]:
    if o.error is not None:
        return [escape(o.file), "", f"error {o.error.code}", "", "", "", ""]
    if o.result is None:  # validated only (``dgvib validate``)
        return [escape(o.file), "", "valid", "", "", "", ""]
    r = o.result
    failed = _unique([c.code for c in r.checks if c.status == "fail"])
    waived = _unique([c.code for c in r.checks if c.status == "waived"])
    cell = ", ".join(failed)
    if waived:
        cell += ("; " if cell else "") + "waived: " + ", ".join(waived)
    f = r.frequencies
    return [
        escape(o.file),
        escape(r.machine),
        r.status,
        f"{f.mounted_bending:.2f}",
        f"{f.rigid[0]:.2f}",
        f"{f.rigid[1]:.2f}",
        cell,
    ]


def _place(file: str, line: int | None) -> str:
    return escape(f"{file}:{line}" if line is not None else file)


def render(outcomes: Sequence[Outcome]) -> str:
    """The Markdown summary, ending in a newline."""
    s = summary(outcomes)
    out = [
        f"## dgvib: {s['files']} files: {s['passed']} passed, {s['failed']} failed, "
        f"{s['errors']} could not be evaluated",
        "",
        f"Verdict: {_VERDICT[exit_status(outcomes)]} (exit status {exit_status(outcomes)}).",
        "",
        "| " + " | ".join(COLUMNS) + " |",
        "|" + "|".join(["---"] * 3 + ["---:"] * 3 + ["---"]) + "|",
    ]
    out += ["| " + " | ".join(_row(o)) + " |" for o in outcomes]

    failed, waived, errors = [], [], []
    for o in outcomes:
        if o.error is not None:
            e = o.error
            key = f" `{e.key}`" if e.key and "`" not in e.key else f" {escape(e.key)}" if e.key else ""
            errors.append(f"- {_place(o.file, e.line)}{key}: {escape(e.message)} ({e.code})")
            continue
        if o.result is None:
            continue
        for c in o.result.checks:
            text = f"- {_place(o.file, c.line)} **{c.code}** {escape(c.name)}: {escape(margin_text(c))}"
            w = c.waiver or {}
            if c.status == "fail":
                if w:
                    text += escape(f" (waiver expired on {w.get('expires')}, approved by {w.get('approved_by')})")
                failed.append(text)
            elif c.status == "waived":
                waived.append(
                    text
                    + " — waived: "
                    + escape(f"{w.get('reason', '')} ({w.get('approved_by', '')}, {w.get('expires', '')})")
                )
    for title, items in (
        ("Failed checks", failed),
        ("Files that could not be evaluated", errors),
        ("Waived checks", waived),
    ):
        if items:
            out += ["", f"### {title}", "", *items]
    return "\n".join(out) + "\n"
