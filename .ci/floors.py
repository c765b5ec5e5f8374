"""Print a pip constraints file pinning every `>=` floor of pyproject.toml exactly.

CI installs the package and its test extra with these constraints and runs the
whole test suite, so the floors in pyproject are proven, not hoped for. Pins
that are already exact (`==`) are kept; the build requirements are pinned too,
so the oldest setuptools allowed must build the package.

    python .ci/floors.py > constraints.txt
"""

from __future__ import annotations

import re
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
REQUIREMENT = re.compile(r"^\s*([A-Za-z0-9_.-]+)(?:\[[^\]]*\])?\s*(>=|==)\s*([^,;\s]+)")


def pins(requirements: list[str]) -> dict[str, str]:
    """``{name: version}`` of each requirement with a ``>=`` or ``==`` bound."""
    out = {}
    for text in requirements:
        match = REQUIREMENT.match(text)
        if match is None:
            sys.exit(f"floors: {text!r} has no >= or == bound to pin")
        out[match.group(1).lower()] = match.group(3)
    return out


def main() -> None:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    found = pins(project["build-system"]["requires"])
    found |= pins(project["project"]["dependencies"])
    for extra in project["project"].get("optional-dependencies", {}).values():
        found |= pins(extra)
    sys.stdout.write("".join(f"{name}=={version}\n" for name, version in sorted(found.items())))


if __name__ == "__main__":
    main()
