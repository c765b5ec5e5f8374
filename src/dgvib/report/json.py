"""The JSON document of ``dgvib check --format json``.

Deterministic: no timestamps, keys in a fixed order, files in the order given. Names and
messages are the file's own (JSON escapes control characters); a file name that is not
UTF-8 has its bytes written as ``\\udcff`` (:func:`dgvib.inert.unicode_data`), so the
document is always valid UTF-8.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from dgvib import __version__
from dgvib.analysis.outcome import Outcome, summary
from dgvib.analysis.result import RECORD_KEYS
from dgvib.inert import dumps, unicode_data


def record(outcome: Outcome) -> dict[str, Any]:
    """One result record: the :meth:`Result.to_dict` of a check, or an error record (every string valid UTF-8)."""
    if outcome.result is not None:
        found = outcome.result.to_dict()
        found["file"] = outcome.file  # as the user named it (stdin: --stdin-filename)
        return dict(unicode_data(found))
    assert outcome.error is not None
    rec: dict[str, Any] = dict.fromkeys(RECORD_KEYS)
    rec.update(file=outcome.file, status="error", error=outcome.error.to_dict())
    rec["provenance"] = {"dgvib": __version__, "format": None, "sha256": outcome.sha256}
    return dict(unicode_data(rec))


def document(outcomes: Sequence[Outcome], skipped: Mapping[str, int] | None = None) -> dict[str, Any]:
    """``{"dgvib": version, "results": [...], "summary": {...}}``; ``skipped``: what searches left out, by kind."""
    return {"dgvib": __version__, "results": [record(o) for o in outcomes], "summary": summary(outcomes, skipped)}


def render(outcomes: Sequence[Outcome], skipped: Mapping[str, int] | None = None) -> str:
    """The JSON document as text, ending in a newline."""
    return dumps(document(outcomes, skipped), indent=2, ensure_ascii=False, allow_nan=False) + "\n"
