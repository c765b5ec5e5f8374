"""The file tree is the architecture: which package may import which, and small functions.

Layers, lowest first (a package may import its own modules and those of the
layers below it):

    physics, standards     pure functions over numpy arrays: no I/O, no dgvib layer above
    io                     TOML, catalogues, surveys, settings, discovery, atomic writes
    model                  the mounted set built from a validated machine
    analysis               check, run-up, selection, decomposition, calibration, picture data
    workflow               reads a file, applies project settings, runs an analysis
    report, plot           render results they are given: no analysis is started there
    cli                    typer commands, one module per command family

Imports under ``if TYPE_CHECKING:`` are type hints, not dependencies, and do not count.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parent.parent / "src" / "dgvib"

#: What each package may import from dgvib at run time (besides itself, dgvib.errors, dgvib.inert and dgvib.__version__).
ALLOWED: dict[str, set[str]] = {
    "physics": set(),
    "standards": {"physics"},
    "io": {"physics", "standards"},
    "model": {"physics", "standards", "io"},
    "analysis": {"physics", "standards", "io", "model"},
    "workflow": {"physics", "standards", "io", "model", "analysis"},
    # Renderers get results: the records they render, the rule table, the atomic writer.
    "report": {
        "analysis.result",
        "analysis.outcome",
        "physics.criteria",
        "standards.iso8528",
        "io.atomic",
        "io.machine",
    },
    "plot": {"analysis.result", "io.atomic"},
    "cli": {"physics", "standards", "io", "model", "analysis", "workflow", "report", "plot"},
}
#: Third-party packages the pure core may use.
PURE = {"numpy", "scipy", "math", "bisect", "dataclasses", "typing", "collections", "functools", "__future__"}
MAX_LINES = 60


def modules() -> list[Path]:
    return sorted(p for p in SRC.rglob("*.py") if p.name != "__main__.py")


def layered_modules() -> list[Path]:
    """Every module but the package's lazy ``__init__``, ``errors`` and ``inert`` (which every layer may use)."""
    return [p for p in modules() if p.parent != SRC or p.stem not in ("__init__", "errors", "inert")]


def package_of(path: Path) -> str:
    rel = path.relative_to(SRC)
    return rel.parts[0] if len(rel.parts) > 1 else rel.stem


def runtime_imports(tree: ast.Module) -> list[tuple[int, str]]:
    """(line, module) of every import outside ``if TYPE_CHECKING:`` blocks."""
    skipped: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            skipped.update(id(n) for child in node.body for n in ast.walk(child))
    out: list[tuple[int, str]] = []
    for node in ast.walk(tree):
        if id(node) in skipped:
            continue
        if isinstance(node, ast.Import):
            out.extend((node.lineno, a.name) for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.extend(
                (node.lineno, f"{node.module}.{a.name}" if node.module in ("dgvib",) else node.module)
                for a in node.names
            )
    return out


def layer_of(module: str) -> str | None:
    """The dgvib layer an imported name belongs to (``analysis.result``, ``io``…), or None outside dgvib."""
    if module != "dgvib" and not module.startswith("dgvib."):
        return None
    parts = module.split(".")[1:]
    return ".".join(parts[:2]) if parts else ""


def allowed(package: str, layer: str) -> bool:
    if layer.split(".")[0] in (package, "errors", "inert", "__version__", ""):
        return True
    permitted = ALLOWED.get(package, set())
    return any(layer == p or layer.startswith(p + ".") or layer.split(".")[0] == p for p in permitted)


@pytest.mark.parametrize("path", layered_modules(), ids=lambda p: str(p.relative_to(SRC)))
def test_imports_follow_the_layers(path: Path) -> None:
    package = package_of(path)
    assert package in ALLOWED, f"{path.relative_to(SRC)}: a module outside every layer"
    tree = ast.parse(path.read_text(encoding="utf-8"))
    wrong = [
        (line, m) for line, m in runtime_imports(tree) if (lay := layer_of(m)) is not None and not allowed(package, lay)
    ]
    assert not wrong, f"{path.relative_to(SRC)} imports across layers: {wrong}"


@pytest.mark.parametrize("package", ["physics", "standards"])
def test_the_core_is_pure(package: str) -> None:
    """No I/O, no validation or CLI libraries, no print/open in the physics and standards."""
    for path in (SRC / package).glob("*.py"):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        third_party = {m.split(".")[0] for _, m in runtime_imports(tree) if layer_of(m) is None}
        assert third_party <= PURE, (path.name, third_party - PURE)
        calls = [n.func.id for n in ast.walk(tree) if isinstance(n, ast.Call) and isinstance(n.func, ast.Name)]
        assert not {"open", "print", "input"} & set(calls), path.name


def test_no_cli_module_imports_another_command_module() -> None:
    shared = {"dgvib.cli.common"}
    for path in (SRC / "cli").glob("*.py"):
        if path.name in ("__init__.py", "common.py"):
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        others = {m for _, m in runtime_imports(tree) if m.startswith("dgvib.cli")} - shared
        assert not others, (path.name, others)


def body_lines(node: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    """Lines of a function's body after its docstring."""
    body = node.body
    first = (
        body[1]
        if len(body) > 1 and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant)
        else body[0]
    )
    return (node.end_lineno or node.lineno) - first.lineno + 1


@pytest.mark.parametrize("path", modules(), ids=lambda p: str(p.relative_to(SRC)))
def test_functions_are_small(path: Path) -> None:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    long = [
        (n.name, body_lines(n))
        for n in ast.walk(tree)
        if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef) and body_lines(n) > MAX_LINES
    ]
    assert not long, f"{path.relative_to(SRC)}: functions over {MAX_LINES} lines: {long}"


def test_no_private_attribute_of_another_object_is_set() -> None:
    """``obj._x = …`` only on ``self``: other objects are changed through their own methods."""
    offenders = []
    for path in modules():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            targets = node.targets if isinstance(node, ast.Assign) else []
            for t in targets:
                if isinstance(t, ast.Attribute) and t.attr.startswith("_") and not t.attr.startswith("__"):
                    base = ast.unparse(t.value)
                    if base != "self":
                        offenders.append(f"{path.relative_to(SRC)}:{node.lineno} {base}.{t.attr}")
    assert not offenders, offenders


def test_every_package_has_an_init_with_a_docstring() -> None:
    for folder in [p for p in SRC.rglob("*") if p.is_dir() and p.name != "__pycache__"]:
        init = folder / "__init__.py"
        assert init.is_file(), folder
        assert ast.get_docstring(ast.parse(init.read_text(encoding="utf-8"))), init


@pytest.mark.parametrize("leaf", ["errors", "inert"])
def test_errors_import_no_dgvib_layer(leaf: str) -> None:
    """errors and inert (the one rule that makes text from files inert) are leaves every layer may use:
    errors imports only inert, inert nothing of dgvib."""
    tree = ast.parse((SRC / f"{leaf}.py").read_text(encoding="utf-8"))
    assert not [m for _, m in runtime_imports(tree) if layer_of(m) not in (None, "inert")]
    if leaf == "inert":
        assert not [m for _, m in runtime_imports(tree) if layer_of(m) is not None]
