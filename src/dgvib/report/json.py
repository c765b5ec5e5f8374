"""The JSON document of ``dgvib check --format json``.

Deterministic: no timestamps, keys in a fixed order, files in the order given.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import Any

from dgvib import __version__
from dgvib.analysis.outcome import Outcome, summary
from dgvib.analysis.result import RECORD_KEYS


def record(outcome: Outcome) -> dict[str, Any]:
    """One result record: the :meth:`Result.to_dict` of a check, or an error record."""
    if outcome.result is not None:
        found = outcome.result.to_dict()
        found["file"] = outcome.file  # as the user named it (stdin: --stdin-filename)
        return found
    assert outcome.error is not None
    rec: dict[str, Any] = dict.fromkeys(RECORD_KEYS)
    rec.update(file=outcome.file, status="error", error=outcome.error.to_dict())
    rec["provenance"] = {"dgvib": __version__, "format": None, "sha256": outcome.sha256}
    return rec


def document(outcomes: Sequence[Outcome]) -> dict[str, Any]:
    """``{"dgvib": version, "results": [...], "summary": {...}}``."""
    return {"dgvib": __version__, "results": [record(o) for o in outcomes], "summary": summary(outcomes)}


def render(outcomes: Sequence[Outcome]) -> str:
    """The JSON document as text, ending in a newline."""
    return json.dumps(document(outcomes), indent=2, ensure_ascii=False, allow_nan=False) + "\n"
