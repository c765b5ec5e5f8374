"""``dgvib check --format markdown``: a summary for a pull-request comment or ``$GITHUB_STEP_SUMMARY``.

A heading with the counts, a table with a row per file (machine, status, the
partial-system frequencies the paper judges, the codes of failed checks), then
the findings: failed checks with their margins, waived checks with their
sign-off, and files that could not be evaluated with ``file:line key message``.
Text from machine files and their names is shown inert (:func:`dgvib.inert.shown`:
no control, bidi or surrogate character, one line), then escaped as literal
Markdown: a ``|`` or a ``*`` in a name cannot break the table or the formatting,
``[x](<url>)``, ``<script>``, ``$math$`` and bare ``<scheme>://`` or ``www.``
addresses are text, not links or markup, and ``@someone`` does not notify anyone.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence

from dgvib.analysis.outcome import EXIT_ERROR, EXIT_FAIL, Outcome, exit_status, selection_notes, summary_line
from dgvib.analysis.result import Check
from dgvib.errors import InputError
from dgvib.inert import shown, unforged
from dgvib.report.text import margin_text

COLUMNS = ("file", "machine", "status", "mounted bending Hz", "p_T1 Hz", "p_T2 Hz", "bending modes", "failed checks")
_VERDICT = {
    0: "all checks pass",
    EXIT_FAIL: "checks fail (or, in a strict run, warnings)",
    EXIT_ERROR: "files could not be evaluated",
}
#: Characters that start Markdown (GFM) markup: emphasis, code, links and images, HTML and
#: entities, tables, strikethrough, headings, math.
_SPECIAL = re.compile(r"([\\`*_\[\]()<>|~&#!$])")
#: What GFM turns into a link without any markup: scheme-and-colon and ``www.`` addresses.
_AUTOLINK = re.compile(r"(?i)(https?|ftp|file|mailto|xmpp|javascript|data)(:)|(www)(\.)")
#: An @mention (a user or a team): GitHub notifies whoever it names.
_MENTION = "@&#8203;"


def escape(text: str) -> str:
    """Text as literal Markdown on one line: shown inert (:func:`dgvib.inert.shown`), markup
    characters backslash-escaped (``|`` → ``\\|``), ``http:``/``www.`` cut from their autolink
    (``http\\:``, ``www\\.``), and ``@`` followed by a zero-width space (``@&#8203;``, as an
    entity: the output stays ASCII there), so ``@octocat`` reads the same but mentions no one."""
    text = _SPECIAL.sub(r"\\\1", shown(text))
    text = _AUTOLINK.sub(lambda m: f"{m[1]}\\:" if m[1] else f"{m[3]}\\.", text)
    return text.replace("@", _MENTION)


def _unique(codes: Sequence[str]) -> list[str]:
    return list(dict.fromkeys(codes))


def _row(o: Outcome) -> list[str]:
    if o.error is not None:
        return [escape(o.file), "", f"error {o.error.code}", "", "", "", "", ""]
    if o.result is None:  # validated only (``dgvib validate``)
        return [escape(o.file), "", "valid", "", "", "", "", ""]
    r = o.result
    failed = _unique([c.code for c in r.checks if c.status == "fail"])
    waived = _unique([c.code for c in r.checks if c.status == "waived"])
    cell = ", ".join(failed)
    if r.strict and r.warnings:  # they fail a strict run
        cell += ("; " if cell else "") + "strict: " + ", ".join(_unique([w.code for w in r.warnings]))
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
        # "auto": the cut-off that chose them (docs/model.md §3.7).
        f"{r.bending_modes}" + (f" (auto, < {r.mode_cutoff_hz:.0f} Hz)" if r.mode_cutoff_hz is not None else ""),
        cell,
    ]


def _place(file: str, line: int | None) -> str:
    return escape(f"{file}:{line}" if line is not None else file)


def render(outcomes: Sequence[Outcome], skipped: Mapping[str, int] | None = None) -> str:
    """The Markdown summary, ending in a newline."""
    out = _heading(outcomes, skipped) + _table(outcomes)
    failed, errors, waived = _findings(outcomes)
    for title, items in (
        ("Failed checks", failed),
        ("Files that could not be evaluated", errors),
        ("Waived checks", waived),
        ("Plausibility warnings", _warning_items(outcomes)),
    ):
        if items:
            out += ["", f"### {title}", "", *items]
    # Escaped text holds no "##[" (a CI runner's legacy command), but a key in a code span may.
    return unforged("\n".join(out)) + "\n"


def _heading(outcomes: Sequence[Outcome], skipped: Mapping[str, int] | None = None) -> list[str]:
    """The heading with the counts, the verdict with the exit status, and the settings that applied."""
    notes = [f"- {escape(note)}" for note in selection_notes(outcomes)]
    return [
        f"## dgvib: {escape(summary_line(outcomes, skipped))}",
        "",
        f"Verdict: {_VERDICT[exit_status(outcomes)]} (exit status {exit_status(outcomes)}).",
        "",
        *([*notes, ""] if notes else []),
    ]


def _table(outcomes: Sequence[Outcome]) -> list[str]:
    """The table, a row per file; the frequency columns right-aligned."""
    return [
        "| " + " | ".join(COLUMNS) + " |",
        "|" + "|".join(["---"] * 3 + ["---:"] * 3 + ["---"] * 2) + "|",
        *("| " + " | ".join(_row(o)) + " |" for o in outcomes),
    ]


def _findings(outcomes: Sequence[Outcome]) -> tuple[list[str], list[str], list[str]]:
    """The list items of the failed checks, the files that could not be evaluated, and the waived checks."""
    failed: list[str] = []
    errors: list[str] = []
    waived: list[str] = []
    for o in outcomes:
        if o.error is not None:
            errors.extend(_error_item(o.file, e) for e in o.error.problems)
        elif o.result is not None:
            for c in o.result.checks:
                if c.status == "fail":
                    failed.append(_failed_item(o.file, c))
                elif c.status == "waived":
                    waived.append(_waived_item(o.file, c))
    return failed, errors, waived


def _warning_items(outcomes: Sequence[Outcome]) -> list[str]:
    """``- file:line **W104** `key`: message`` for every plausibility warning (they fail only a strict run)."""
    items = []
    for o in outcomes:
        for w in o.result.warnings if o.result is not None else ():
            key = _code(w.key)
            strict = " (fails: strict run)" if o.result is not None and o.result.strict else ""
            items.append(f"- {_place(o.file, w.line)} **{w.code}**{key}: {escape(w.message)}{strict}")
    return items


def _code(key: str) -> str:
    """`` `key` `` after a space, shown inert; a key holding a backtick is escaped instead of code-formatted."""
    inert = shown(key)
    return f" `{inert}`" if "`" not in inert else f" {escape(key)}"


def _error_item(file: str, e: InputError) -> str:
    """``- file:line `key`: message (E00x)``; a key holding a backtick is escaped instead of code-formatted."""
    key = _code(e.key) if e.key else ""
    return f"- {_place(file, e.line)}{key}: {escape(e.message)} ({e.code})"


def _check_item(file: str, c: Check) -> str:
    """``- file:line **CODE** name: margin``, the start of a failed or waived item."""
    return f"- {_place(file, c.line)} **{c.code}** {escape(c.name)}: {escape(margin_text(c))}"


def _failed_item(file: str, c: Check) -> str:
    """A failed check with its margin, and the expired waiver if there was one."""
    text = _check_item(file, c)
    w = c.waiver or {}
    if w:
        text += escape(f" (waiver expired on {w.get('expires')}, approved by {w.get('approved_by')})")
    return text


def _waived_item(file: str, c: Check) -> str:
    """A waived check with its margin and the waiver's reason and sign-off."""
    w = c.waiver or {}
    return (
        _check_item(file, c)
        + " — waived: "
        + escape(f"{w.get('reason', '')} ({w.get('approved_by', '')}, {w.get('expires', '')})")
    )
