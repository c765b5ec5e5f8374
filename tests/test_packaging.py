"""Packaging: one version, the license, the project links, py.typed, an sdist that tests itself.

The build tests build the sdist with the backend ``[build-system]`` names (in a
throw-away environment holding exactly ``requires``, as ``python -m build`` does),
the wheel from the unpacked sdist, install the wheel into a throw-away venv with
``--no-deps`` (the dependencies come from the running environment's site-packages)
and run a few of the sdist's own tests against that install. Getting the build
requirements needs the package index: without it they skip, saying why.
"""

from __future__ import annotations

import ast
import os
import re
import shutil
import subprocess
import sys
import tarfile
import tomllib
import venv
import zipfile
from pathlib import Path

import pytest

import dgvib
from dgvib.cli.common import plot_extra_hint
from dgvib.errors import ERROR_CODES
from dgvib.physics.criteria import RULES, WARNINGS
from dgvib.report import sarif

ROOT = Path(__file__).resolve().parent.parent
SRC = ROOT / "src" / "dgvib"
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
README = (ROOT / "README.md").read_text(encoding="utf-8")
#: The placeholder project home (no public repository yet): every link starts here.
BASE = "https://github.com/dgvib/dgvib"
#: Folders the sdist carries so that its tests run (tests/test_*.py read them via ROOT).
SDIST_TREES = ("tests", "configs", "docs", "benchmarks")
SDIST_FILES = ("README.md", "LICENSE", "pyproject.toml", "MANIFEST.in", ".pre-commit-hooks.yaml", ".ci/run")
#: A few of the sdist's tests, run against the installed wheel: quick, and they touch the
#: console script, the report formats, the plot-extra hint and the data files.
SDIST_TESTS = (
    "tests/test_packaging.py::test_every_package_directory_has_an_init",
    "tests/test_cli.py::test_real_exit_codes_console_script",
    "tests/test_formats.py::test_sarif_validates_against_the_official_schema",  # tests/data's schema
    "tests/test_formats.py::test_sarif_header_and_rules",
    "tests/test_plots.py::test_plot_without_matplotlib_exits_2",
    "tests/test_plots.py::test_plot_reports_a_bad_machine_file",  # tests/data/bad
)
_CACHES = {"__pycache__", ".hypothesis", ".pytest_cache", ".mypy_cache", ".ruff_cache"}


# --------------------------------------------------------------------------- the tree


def test_every_package_directory_has_an_init() -> None:
    """A folder without __init__.py is a namespace package: setuptools' find leaves it out of the wheel."""
    folders = [p for p in SRC.rglob("*") if p.is_dir() and not _CACHES & set(p.relative_to(SRC).parts)]
    assert folders, "no subpackages found"
    missing = [p.relative_to(ROOT).as_posix() for p in [SRC, *folders] if not (p / "__init__.py").is_file()]
    assert missing == []


def test_py_typed_and_license_exist() -> None:
    assert (SRC / "py.typed").is_file()
    text = (ROOT / "LICENSE").read_text(encoding="utf-8")
    assert text.startswith("MIT License") and "Copyright (c) 2026 dgvib developers" in text
    project = PYPROJECT["project"]
    assert project["license"] == "MIT" and project["license-files"] == ["LICENSE"]
    assert "py.typed" in PYPROJECT["tool"]["setuptools"]["package-data"]["dgvib"]


def test_the_build_backend_can_read_an_spdx_license() -> None:
    """``license = "MIT"`` (a PEP 639 expression) and ``license-files`` need setuptools 77."""
    (req,) = [r for r in PYPROJECT["build-system"]["requires"] if r.startswith("setuptools")]
    match = re.fullmatch(r"setuptools>=(\d+)(\.\d+)*", req.replace(" ", ""))
    assert match and int(match.group(1)) >= 77, req


def test_the_version_is_written_once() -> None:
    """pyproject reads dgvib.__version__ statically: no importlib.metadata at import, right in any checkout."""
    project = PYPROJECT["project"]
    assert "version" not in project and "version" in project["dynamic"]
    assert PYPROJECT["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "dgvib.__version__"}
    tree = ast.parse((SRC / "__init__.py").read_text(encoding="utf-8"))
    assigned = [
        node.value
        for node in tree.body
        if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == "__version__" for t in node.targets)
    ]
    # one literal at module level: what setuptools can read without importing the package
    assert len(assigned) == 1 and isinstance(assigned[0], ast.Constant) and assigned[0].value == dgvib.__version__
    assert re.fullmatch(r"\d+\.\d+\.\d+([ab]|rc|\.dev|\.post)?\d*", dgvib.__version__)


def test_installed_metadata_agrees_with_the_package() -> None:
    """A stale install (metadata of an older version) would show up here."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        installed = version("dgvib")
    except PackageNotFoundError:
        pytest.skip("dgvib is not installed (run from the source tree only)")
    assert installed == dgvib.__version__


# --------------------------------------------------------------------------- links


def github_anchor(heading: str) -> str:
    """GitHub's anchor of a Markdown heading: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"[`*_]", "", heading.strip().lower())
    return re.sub(r"[^\w\- ]", "", text).replace(" ", "-")


def readme_section(anchor: str) -> str:
    """The README text under the heading whose anchor is ``anchor``, up to the next heading."""
    headings = list(re.finditer(r"^#{1,6} (.+)$", README, flags=re.MULTILINE))
    for here, after in zip(headings, [*headings[1:], None]):
        if github_anchor(here.group(1)) == anchor:
            return README[here.end() : after.start() if after else None]
    raise AssertionError(f"README.md has no heading with the anchor #{anchor}")


def test_project_urls_share_one_base() -> None:
    urls = PYPROJECT["project"]["urls"]
    assert set(urls) == {"Homepage", "Documentation", "Source", "Issues"}
    assert all(u == BASE or u.startswith(BASE + "/") for u in urls.values()), urls
    assert sarif.INFORMATION_URI == urls["Documentation"] and sarif.INFORMATION_URI.endswith("/README.md")


def test_sarif_help_uris_name_the_readme_section_of_their_code() -> None:
    """Every rule links to the README section whose table lists its code.

    That the README lists every code is tests/test_architecture.py's: here, a code
    the README lists is in the section its rule links to.
    """
    for rule in sarif.rules():
        uri, _, anchor = rule["helpUri"].partition("#")
        assert uri == sarif.INFORMATION_URI and anchor, rule
        section = readme_section(anchor)
        if f"| `{rule['id']}` |" in README:
            assert f"| `{rule['id']}` |" in section, (rule["id"], anchor)
    assert {sarif.rules()[i]["helpUri"] for i in range(len(RULES))} == {sarif.INFORMATION_URI + "#check-codes"}
    first_warning, first_error = len(RULES), len(RULES) + len(WARNINGS)
    assert sarif.rules()[first_warning]["helpUri"].endswith("#warning-codes")
    assert len(sarif.rules()) == first_error + len(ERROR_CODES)


def test_the_code_links_only_to_pages_that_exist() -> None:
    """No link to a page dgvib does not have (it is not on PyPI): the project base, or a schema's id."""
    allowed = (BASE, "https://json.schemastore.org/", "http://json-schema.org/")
    found = {
        (path.relative_to(ROOT).as_posix(), url)
        for path in SRC.rglob("*.py")
        for url in re.findall(r"https?://[^\s\"'`)>]+", path.read_text(encoding="utf-8"))
    }
    assert found and [f for f in sorted(found) if not f[1].startswith(allowed)] == []


# --------------------------------------------------------------------------- the plot-extra hint


def test_plot_hint_from_a_clone_installs_the_clone(tmp_path: Path) -> None:
    clone = tmp_path / "my clone"
    (clone / "src" / "dgvib").mkdir(parents=True)
    (clone / "pyproject.toml").write_text('[project]\nname = "dgvib"\n')
    hint = plot_extra_hint(clone / "src" / "dgvib")
    assert hint.startswith("needs matplotlib, which is not installed: install the plot extra")
    assert 'pip install -e ".[plot]"' in hint and str(clone.resolve()) in hint and "dgvib[plot]" not in hint


def test_plot_hint_of_an_installed_package_installs_by_name(tmp_path: Path) -> None:
    site = tmp_path / "lib" / "python3.11" / "site-packages"
    (site / "dgvib").mkdir(parents=True)
    (site / "pyproject.toml").write_text("")  # a stray file there does not make it a clone
    hint = plot_extra_hint(site / "dgvib")
    assert hint.endswith('install the plot extra: pip install "dgvib[plot]"') and ".[plot]" not in hint


def test_plot_hint_of_this_checkout() -> None:
    hint = plot_extra_hint()
    if Path(dgvib.__file__).resolve().parent == SRC.resolve():  # editable install, or PYTHONPATH=src
        assert f'pip install -e ".[plot]" in the clone {ROOT}' in hint
    else:  # the installed wheel (as in the sdist run below)
        assert hint.endswith('pip install "dgvib[plot]"')


# --------------------------------------------------------------------------- sdist and wheel


def _run(cmd: list[str], timeout: float = 180, **kw) -> subprocess.CompletedProcess[str]:
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, check=False, **kw)


def _venv_python(folder: Path) -> Path:
    return folder / ("Scripts/python.exe" if os.name == "nt" else "bin/python")


def _build_python(tmp: Path) -> Path:
    """A Python that has the build requirements: this one if it does, else a fresh venv holding them."""
    requires = PYPROJECT["build-system"]["requires"]
    probe = (
        "import importlib.metadata as m, sys; sys.exit(int(m.version('setuptools').split('.')[0]) < int(sys.argv[1]))"
    )
    (floor,) = [re.search(r">=(\d+)", r).group(1) for r in requires if r.startswith("setuptools")]
    if _run([sys.executable, "-c", probe, floor]).returncode == 0 and len(requires) == 1:
        return Path(sys.executable)
    env = tmp / "build-env"
    venv.create(env, with_pip=True)
    py = _venv_python(env)
    pip = [str(py), "-m", "pip", "install", "-q", "--disable-pip-version-check", "--retries", "0", "--timeout", "15"]
    out = _run([*pip, *requires])
    if out.returncode != 0:
        last = (out.stderr.strip().splitlines() or ["(no output)"])[-1]
        pytest.skip(f"cannot get the build requirements {requires} (offline?): {last}")
    return py


def _backend(py: Path, hook: str, project: Path, outdir: Path) -> Path:
    code = f"import sys; from setuptools import build_meta as b; print(b.{hook}(sys.argv[1]))"
    out = _run([str(py), "-c", code, str(outdir)], cwd=project)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    return outdir / out.stdout.strip().splitlines()[-1]


@pytest.fixture(scope="module")
def built(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The sdist (built from a copy of the tree), the wheel built from the unpacked sdist, and both unpacked."""
    tmp = tmp_path_factory.mktemp("packaging")
    py = _build_python(tmp)
    source = tmp / "source"  # a copy: the build writes egg-info, and others may be working in ROOT
    ignore = shutil.ignore_patterns(".git", "*.egg-info", "build", "dist", "venv", ".venv", "*.py[cod]", *_CACHES)
    shutil.copytree(ROOT, source, ignore=ignore)
    sdist = _backend(py, "build_sdist", source, tmp / "dist")
    with tarfile.open(sdist) as tar:
        if hasattr(tarfile, "data_filter"):  # Python 3.11.4+
            tar.extractall(tmp / "unpacked", filter="data")
        else:
            tar.extractall(tmp / "unpacked")  # noqa: S202 (our own archive)
    (unpacked,) = (tmp / "unpacked").iterdir()
    wheel = _backend(py, "build_wheel", unpacked, tmp / "dist")
    return {"tmp": tmp, "sdist": sdist, "unpacked": unpacked, "wheel": wheel}


def test_sdist_has_what_its_tests_need(built: dict[str, Path]) -> None:
    with tarfile.open(built["sdist"]) as tar:
        names = {Path(*Path(n).parts[1:]).as_posix() for n in tar.getnames()}
    assert built["sdist"].name == f"dgvib-{dgvib.__version__}.tar.gz"
    assert [f for f in (*SDIST_FILES, "PKG-INFO", "src/dgvib/py.typed", "tests/data/README.md") if f not in names] == []
    for tree in SDIST_TREES:
        files = [
            p.relative_to(ROOT).as_posix()
            for p in (ROOT / tree).rglob("*")
            if p.is_file() and not _CACHES & set(p.parts) and p.suffix not in (".pyc", ".pyo")
        ]
        assert files and [f for f in files if f not in names] == [], tree
    assert not [n for n in names if "__pycache__" in n or n.endswith(".pyc") or ".hypothesis" in n]


def test_wheel_has_py_typed_and_the_license(built: dict[str, Path]) -> None:
    with zipfile.ZipFile(built["wheel"]) as whl:
        names = set(whl.namelist())
        info = f"dgvib-{dgvib.__version__}.dist-info"
        metadata = whl.read(f"{info}/METADATA").decode()
    assert "dgvib/py.typed" in names and f"{info}/licenses/LICENSE" in names
    assert not [n for n in names if n.split("/")[0] in ("tests", "configs", "docs", "benchmarks")]
    assert f"Version: {dgvib.__version__}\n" in metadata and "License-Expression: MIT\n" in metadata
    assert "License-File: LICENSE\n" in metadata
    for name, url in PYPROJECT["project"]["urls"].items():
        assert f"Project-URL: {name}, {url}\n" in metadata


def test_sdist_tests_pass_against_the_installed_wheel(built: dict[str, Path]) -> None:
    """The wheel in a throw-away venv (--no-deps: this environment's packages on its path); the sdist's tests."""
    env = built["tmp"] / "install-env"
    venv.create(env, with_pip=True)
    py = _venv_python(env)
    pip = [str(py), "-m", "pip", "install", "-q", "--disable-pip-version-check", "--no-deps", "--no-index"]
    out = _run([*pip, str(built["wheel"])])
    assert out.returncode == 0, out.stderr
    # Then this environment's packages, after the venv's own site-packages (so the wheel wins over
    # any dgvib here; added after the install, so that pip does not see that dgvib as installed).
    there = _run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"]).stdout.strip()
    parents = [p for p in sys.path if Path(p).name in ("site-packages", "dist-packages") and Path(p).is_dir()]
    (Path(there) / "_dgvib_test_parent_env.pth").write_text("".join(f"{p}\n" for p in parents))
    environ = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    environ["PATH"] = os.pathsep.join([str(py.parent), environ.get("PATH", "")])
    unpacked = built["unpacked"]

    where = _run([str(py), "-c", "import dgvib; print(dgvib.__file__)"], env=environ, cwd=unpacked)
    assert Path(where.stdout.strip()).is_relative_to(Path(there)), where.stdout + where.stderr

    # the installed package's hint: by name, not from a clone
    blocked = "import sys; sys.modules['matplotlib'] = None; from dgvib.cli import main; main()"
    genset = unpacked / "configs" / "genset-9l-720.toml"
    hint = _run([str(py), "-c", blocked, "plot", str(genset), "--out", str(built["tmp"] / "x.png")], env=environ)
    assert hint.returncode == 2 and 'install the plot extra: pip install "dgvib[plot]"' in hint.stderr, hint.stderr

    tests = _run(
        [str(py), "-m", "pytest", "-q", "-p", "no:cacheprovider", "-x", *SDIST_TESTS], env=environ, cwd=unpacked
    )
    assert tests.returncode == 0, tests.stdout[-4000:] + tests.stderr[-2000:]
    assert " passed" in tests.stdout.splitlines()[-1], tests.stdout[-2000:]
