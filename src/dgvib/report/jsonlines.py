"""``dgvib check --format json-lines``: one JSON record per file, streamed.

Each line is the result record of :func:`dgvib.report.json.record` (the same
record as in the ``results`` array of the JSON document), compact, on one line.
No summary line: the CLI writes each line as soon as its file is checked, so a
consumer can read the stream before the run ends.
"""

from __future__ import annotations

import json
from collections.abc import Iterable

from dgvib.report.json import record
from dgvib.report.outcome import Outcome

#: Characters outside JSON's own escapes that still end a line for some readers.
#: They can only occur inside JSON strings, where \uXXXX means the same.
_LINE_BREAKS = {0x85: "\\u0085", 0x2028: "\\u2028", 0x2029: "\\u2029"}


def line(outcome: Outcome) -> str:
    """One file's record as a single JSON line, ending in ``"\\n"``."""
    # json.dumps escapes control characters (including newlines) inside strings;
    # NEL, LINE SEPARATOR and PARAGRAPH SEPARATOR are escaped too, because
    # str.splitlines() and some JSON-lines readers break lines at them.
    text = json.dumps(record(outcome), ensure_ascii=False, allow_nan=False, separators=(",", ":"))
    return text.translate(_LINE_BREAKS) + "\n"


def render(outcomes: Iterable[Outcome]) -> str:
    """Every record, one per line (what the stream adds up to)."""
    return "".join(line(o) for o in outcomes)
