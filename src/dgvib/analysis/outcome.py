"""What checking one file produced: a result, or the input error that stopped it."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

from dgvib.analysis.result import Result
from dgvib.errors import InputError

#: Exit status of a run: 0 every check passes, 1 a check fails, 2 a file could not be evaluated.
EXIT_PASS, EXIT_FAIL, EXIT_ERROR = 0, 1, 2


@dataclass(frozen=True)
class Outcome:
    """The outcome of checking one file."""

    file: str
    result: Result | None = None
    error: InputError | None = None
    sha256: str | None = None
    valid: bool = False  # validated only (``dgvib validate``), not analysed

    @property
    def status(self) -> Literal["pass", "fail", "error"]:
        """pass, fail, or error (could not be evaluated); a validated-only file counts as pass."""
        if self.result is not None:
            return self.result.status
        return "pass" if self.valid and self.error is None else "error"


def summary(outcomes: Sequence[Outcome], skipped: Mapping[str, int] | None = None) -> dict[str, Any]:
    """Counts of files by status: ``{"files", "passed", "failed", "errors", "skipped", "skipped_by"}``.

    ``skipped``: how many files and folders directory searches left out, by kind
    (catalogue, template, excluded, ignored …): a gate says what it did not look at.
    """
    statuses = [o.status for o in outcomes]
    by_kind = dict(sorted((skipped or {}).items()))
    return {
        "files": len(statuses),
        "passed": statuses.count("pass"),
        "failed": statuses.count("fail"),
        "errors": statuses.count("error"),
        "skipped": sum(by_kind.values()),
        "skipped_by": by_kind,
    }


def summary_line(outcomes: Sequence[Outcome], skipped: Mapping[str, int] | None = None) -> str:
    """``N files: P passed, F failed, E could not be evaluated; K skipped (…)``, as every report writes it."""
    s = summary(outcomes, skipped)
    line = f"{s['files']} files: {s['passed']} passed, {s['failed']} failed, {s['errors']} could not be evaluated"
    if s["skipped"]:
        kinds = ", ".join(f"{n} {kind}" for kind, n in s["skipped_by"].items())
        line += f"; {s['skipped']} skipped ({kinds}; --verbose lists them)"
    return line


def selection_notes(outcomes: Sequence[Outcome]) -> list[str]:
    """Each distinct :attr:`Selection.note` of a run with the number of files it applied to: a report
    names every switch that changed what the gate judged."""
    counts: dict[str, int] = {}
    for o in outcomes:
        note = o.result.selection.note if o.result is not None else None
        if note is not None:
            counts[note] = counts.get(note, 0) + 1
    return [f"{note} ({n} file{'s' if n > 1 else ''})" for note, n in counts.items()]


def exit_status(outcomes: Sequence[Outcome]) -> int:
    """2 if any file could not be evaluated, else 1 if any check failed, else 0."""
    statuses = {o.status for o in outcomes}
    if "error" in statuses:
        return EXIT_ERROR
    return EXIT_FAIL if "fail" in statuses else EXIT_PASS
