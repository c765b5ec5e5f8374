"""The pre-commit hooks (.pre-commit-hooks.yaml) on a small repository (issue 12 point 5).

pre-commit names every staged TOML file. The hooks must judge the machine files only:
a mount catalogue and a ruff.toml are skipped exactly as a directory search skips them
(--force-exclude), and the output is one line per finding (--quiet).

`pre-commit try-repo` builds the hook's own environment with pip, so it needs the
package index (or a local mirror). Where pre-commit is not installed, or its install
step cannot reach an index, the test is skipped with that reason.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

from conftest import CONFIGS

ROOT = Path(__file__).resolve().parent.parent
PRE_COMMIT = shutil.which("pre-commit")


def git(repo: Path, *args: str) -> None:
    env = {**os.environ, "GIT_CONFIG_NOSYSTEM": "1", "GIT_CONFIG_GLOBAL": os.devnull}
    subprocess.run(["git", *args], cwd=repo, check=True, capture_output=True, env=env)


@pytest.fixture(scope="module")
def repo(tmp_path_factory: pytest.TempPathFactory) -> Path:
    if PRE_COMMIT is None or shutil.which("git") is None:
        pytest.skip("pre-commit or git is not installed")
    repo = tmp_path_factory.mktemp("configs-repo")
    shutil.copy(CONFIGS / "genset-9l-720.toml", repo / "good.toml")
    shutil.copy(CONFIGS / "genset-bending-resonance.toml", repo / "failing.toml")
    shutil.copy(CONFIGS / "catalogues" / "illustrative-conical.toml", repo / "catalogue.toml")
    (repo / "ruff.toml").write_text("line-length = 100\n", encoding="utf-8")
    git(repo, "init", "-q")
    git(repo, "add", ".")
    return repo


def try_repo(repo: Path, hook: str, home: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PRE_COMMIT_HOME": str(home), "NO_COLOR": "1", "GIT_CONFIG_NOSYSTEM": "1"}
    result = subprocess.run(
        [str(PRE_COMMIT), "try-repo", str(ROOT), hook, "--all-files", "--color", "never"],
        cwd=repo,
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )
    if "CalledProcessError" in result.stdout + result.stderr and "pip" in result.stdout + result.stderr:
        pytest.skip("pre-commit could not install the hook environment (no package index reachable?)")
    return result


@pytest.fixture(scope="module")
def home(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One pre-commit home for both hooks: the hook environment is built once."""
    return tmp_path_factory.mktemp("pre-commit-home")


def test_check_hook_judges_the_machine_files_only(repo: Path, home: Path) -> None:
    result = try_repo(repo, "dgvib-check", home)
    out = result.stdout
    assert result.returncode == 1, out + result.stderr  # failing.toml fails its checks
    assert "failing.toml:" in out and "S101" in out
    # Neither the catalogue nor ruff.toml is judged as a machine description.
    assert "catalogue.toml" not in out and "ruff.toml" not in out and "E003" not in out
    # Quiet: one line per finding and the summary, not the full report.
    assert "Natural frequencies" not in out
    assert "2 files: 1 passed, 1 failed" in out


def test_validate_hook_passes_the_valid_files(repo: Path, home: Path) -> None:
    result = try_repo(repo, "dgvib-validate", home)
    assert result.returncode == 0, result.stdout + result.stderr
