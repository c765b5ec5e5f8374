"""The tree is formatted, linted and type-checked as pyproject.toml says (ruff: format, imports, complexity,
arguments; mypy: the package's annotations)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def ruff(*args: str) -> subprocess.CompletedProcess[str]:
    exe = shutil.which("ruff", path=str(Path(sys.executable).parent)) or shutil.which("ruff")
    if exe is None:
        pytest.fail("ruff is not installed: it is part of the test extra (pip install '.[test]')")
    return subprocess.run([exe, *args], cwd=ROOT, capture_output=True, text=True, check=False)


def test_the_tree_is_formatted() -> None:
    out = ruff("format", "--check", "src", "tests", "benchmarks")
    assert out.returncode == 0, out.stdout + out.stderr


def test_ruff_finds_nothing() -> None:
    """Includes C90 (complexity at most 15) and PLR0913 (at most 8 arguments) with their documented exceptions."""
    out = ruff("check", "src", "tests", "benchmarks")
    assert out.returncode == 0, out.stdout + out.stderr


def test_the_package_type_checks(tmp_path: Path) -> None:
    """mypy on src/dgvib with pyproject's settings (the pydantic plugin): type hints that hold, not decoration.

    Against the current releases' type stubs: the floors job (.ci/run, DGVIB_FLOORS) proves the floors at run
    time, and numpy's or pydantic's older stubs describe the same calls differently."""
    if os.environ.get("DGVIB_FLOORS"):
        pytest.skip("the dependency floors' type stubs: the hints are checked against the current releases")
    if shutil.which("mypy", path=str(Path(sys.executable).parent)) is None:
        pytest.fail("mypy is not installed: it is part of the test extra (pip install '.[test]')")
    out = subprocess.run(
        [sys.executable, "-m", "mypy", "--cache-dir", str(tmp_path / "mypy"), "src/dgvib"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    )
    assert out.returncode == 0, out.stdout + out.stderr
