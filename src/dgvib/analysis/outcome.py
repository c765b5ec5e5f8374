"""What checking one file produced: a result, or the input error that stopped it."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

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


def summary(outcomes: Sequence[Outcome]) -> dict[str, int]:
    """Counts of files by status: ``{"files", "passed", "failed", "errors"}``."""
    statuses = [o.status for o in outcomes]
    return {
        "files": len(statuses),
        "passed": statuses.count("pass"),
        "failed": statuses.count("fail"),
        "errors": statuses.count("error"),
    }


def exit_status(outcomes: Sequence[Outcome]) -> int:
    """2 if any file could not be evaluated, else 1 if any check failed, else 0."""
    statuses = {o.status for o in outcomes}
    if "error" in statuses:
        return EXIT_ERROR
    return EXIT_FAIL if "fail" in statuses else EXIT_PASS
