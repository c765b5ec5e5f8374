"""``dgvib check --format json-lines``: one JSON record per file, streamed.

Each line is the result record of :func:`dgvib.report.json.record` (the same
record as in the ``results`` array of the JSON document), compact, on one line.
No summary line: the CLI writes each line as soon as its file is checked, so a
consumer can read the stream before the run ends.
"""

from __future__ import annotations

from collections.abc import Iterable

from dgvib.analysis.outcome import Outcome
from dgvib.inert import dumps
from dgvib.report.json import record


def line(outcome: Outcome) -> str:
    """One file's record as a single JSON line, ending in ``"\\n"``."""
    # ASCII escapes keep NEL, LINE SEPARATOR and PARAGRAPH SEPARATOR (which
    # str.splitlines() and some readers take as line ends) inside the line.
    return dumps(record(outcome), ensure_ascii=True, allow_nan=False, separators=(",", ":")) + "\n"


def render(outcomes: Iterable[Outcome]) -> str:
    """Every record, one per line (what the stream adds up to)."""
    return "".join(line(o) for o in outcomes)
