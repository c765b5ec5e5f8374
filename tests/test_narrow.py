"""At 80 columns the text reports wrap their words but never cut a number, a code or a status."""

from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

import pytest
from typer.testing import CliRunner

from dgvib.cli import app

ROOT = Path(__file__).resolve().parent.parent
CONFIGS = ROOT / "configs"
CATALOGUE = CONFIGS / "catalogues" / "illustrative-conical.toml"

#: What must survive a narrow terminal whole: numbers (with sign, decimals, exponent, %), codes, statuses.
TOKEN = re.compile(r"[-+±]?\d+(?:[.,]\d+)?(?:e[-+]?\d+)?%?|\b[SIMEW]\d{3}\b|\b(?:pass|fail|waived|PASS|FAIL)\b")


def tokens(text: str) -> Counter[str]:
    """The tokens of every line but table headers (which may be abbreviated: they are words)."""
    lines = text.splitlines()
    headers = {i - 1 for i, line in enumerate(lines) if line.strip().startswith("─")}
    return Counter(t for i, line in enumerate(lines) if i not in headers for t in TOKEN.findall(line))


def render(columns: int, *args: str | Path) -> str:
    result = CliRunner().invoke(app, [str(a) for a in args], env={"COLUMNS": str(columns), "NO_COLOR": "1"})
    assert result.exit_code in (0, 1), result.output
    return result.stdout


COMMANDS = [
    *(
        ("check", CONFIGS / name)
        for name in ("genset-9l-720.toml", "genset-bending-resonance.toml", "uniform-beam.toml")
    ),
    ("sweep", CONFIGS / "genset-9l-720.toml", "--points", "7"),
    ("select", CONFIGS / "genset-9l-720-select.toml", "--catalogue", CATALOGUE, "--top", "5", "--jobs", "1"),
]


@pytest.mark.parametrize("args", COMMANDS, ids=lambda a: f"{a[0]}-{Path(a[1]).stem}")
def test_no_number_code_or_status_is_cut_at_80_columns(args: tuple[str | Path, ...]) -> None:
    wide, narrow = render(400, *args), render(80, *args)
    if args[0] == "select":  # the search time and rate differ between two runs
        wide, narrow = (re.sub(r"evaluated in .*?/s\)", "", t) for t in (wide, narrow))
    missing = tokens(wide) - tokens(narrow)
    assert not missing, f"cut at 80 columns: {dict(missing)}"

    # The tables did get narrower (words wrapped); one may still be wider than 80 where its
    # numbers alone need more room: rich then widens it rather than cut a number.
    def widest_table(text: str) -> int:
        return max(len(line) for line in text.splitlines() if line.strip().startswith("─"))

    assert widest_table(narrow) < widest_table(wide)
