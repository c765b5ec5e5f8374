"""The architecture holds: a pure physics core, lazy heavy imports, documented codes."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

from dgvib.errors import ERROR_CODES
from dgvib.physics.criteria import RULES, WARNINGS

ROOT = Path(__file__).resolve().parent.parent
PHYSICS = ROOT / "src" / "dgvib" / "physics"
README = (ROOT / "README.md").read_text(encoding="utf-8")


@pytest.mark.parametrize("module", sorted(p.name for p in PHYSICS.glob("*.py")))
def test_physics_imports_only_numpy(module: str) -> None:
    """No I/O, no config layer, no CLI or rendering libraries in the physics core."""
    tree = ast.parse((PHYSICS / module).read_text(encoding="utf-8"))
    imported: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            imported.update(a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            imported.add(node.module if node.module.startswith("dgvib") else node.module.split(".")[0])
    allowed = {
        "__future__",
        "numpy",
        "scipy",
        "dataclasses",
        "typing",
        "math",
        "functools",
        "collections",
        "dgvib.physics",
    }
    assert imported <= allowed | {m for m in imported if m.startswith("dgvib.physics")}, imported
    for name in ("open", "print", "input"):
        calls = [n for n in ast.walk(tree) if isinstance(n, ast.Call) and getattr(n.func, "id", None) == name]
        assert not calls, f"{module} calls {name}()"


def test_physics_import_pulls_in_no_front_end() -> None:
    code = (
        "import sys, dgvib.physics.frame, dgvib.physics.modal, dgvib.physics.response, dgvib.physics.criteria\n"
        "bad = [m for m in ('typer', 'rich', 'pydantic', 'pint', 'dgvib.io', 'dgvib.cli') if m in sys.modules]\n"
        "print(bad)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_help_does_not_import_numpy_or_pydantic() -> None:
    code = (
        "import sys\nfrom dgvib.cli import app\n"
        "try:\n    app(['--help'])\nexcept SystemExit:\n    pass\n"
        "print([m for m in ('numpy', 'pydantic', 'pint', 'rich') if m in sys.modules], file=sys.stderr)"
    )
    err = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stderr
    assert err.strip().splitlines()[-1] == "[]"


def test_help_of_every_command_does_not_import_numpy() -> None:
    commands = ("check", "validate", "select", "decompose", "calibrate", "sweep", "plot", "report")
    code = (
        "import sys\nfrom dgvib.cli import app\n"
        f"for c in {commands!r}:\n"
        "    try:\n        app([c, '--help'])\n    except SystemExit:\n        pass\n"
        "print([m for m in ('numpy', 'scipy', 'pint') if m in sys.modules], file=sys.stderr)"
    )
    err = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stderr
    assert err.strip().splitlines()[-1] == "[]"


def readme_table_codes(heading: str) -> set[str]:
    start = README.index(heading)
    block = README[start : README.index("\n\n", README.index("|---", start))]
    return set(re.findall(r"^\| `([A-Z]\d{3})` \|", block, flags=re.M))


def test_every_check_code_is_documented() -> None:
    assert readme_table_codes("### Check codes") == {r.code for r in RULES}


def test_every_warning_code_is_documented() -> None:
    assert readme_table_codes("### Warning codes") == {r.code for r in WARNINGS}


def test_every_error_code_is_documented() -> None:
    assert readme_table_codes("Input errors have codes") == set(ERROR_CODES)


def test_codes_are_unique_and_stable_in_form() -> None:
    codes = [r.code for r in RULES] + [r.code for r in WARNINGS] + list(ERROR_CODES)
    assert len(codes) == len(set(codes))
    assert all(re.fullmatch(r"[SIMEW]\d{3}", c) for c in codes)
