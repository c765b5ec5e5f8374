"""The README's CI snippets and the pre-commit hooks run as documented."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text(encoding="utf-8")


def section(title: str) -> str:
    start = README.index(f"## {title}")
    end = README.find("\n## ", start + 3)
    return README[start : end if end > 0 else None]


def yaml_blocks(text: str) -> list[str]:
    return re.findall(r"```yaml\n(.*?)```", text, flags=re.S)


def dgvib_commands(block: str) -> list[str]:
    """Shell commands of a workflow step (``run:``) or a GitLab ``script`` item that call dgvib."""
    out = []
    for line in block.splitlines():
        m = re.match(r"\s*(?:-\s+run:|-)\s+(dgvib .*)$", line)
        if m:
            out.append(m.group(1).split("  #")[0].strip())
    return out


@pytest.fixture
def workspace(tmp_path: Path) -> Path:
    shutil.copytree(ROOT / "configs", tmp_path / "configs")
    return tmp_path


def shell(command: str, cwd: Path, env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    # The documented commands call `dgvib`; run them with this interpreter's package.
    bindir = Path(sys.executable).parent
    full_env = {**os.environ, "PATH": f"{bindir}{os.pathsep}{os.environ['PATH']}", **env}
    return subprocess.run(["bash", "-c", command], cwd=cwd, env=full_env, capture_output=True, text=True, timeout=120)


def test_github_actions_snippet(workspace: Path) -> None:
    blocks = [b for b in yaml_blocks(section("Use as a CI gate")) if "runs-on" in b]
    assert len(blocks) == 1
    commands = dgvib_commands(blocks[0])
    assert len(commands) == 3
    summary = workspace / "summary.md"
    env = {"GITHUB_ACTIONS": "true", "CI": "true", "GITHUB_STEP_SUMMARY": str(summary)}
    results = [shell(c, workspace, env) for c in commands]
    for c, r in zip(commands, results):
        assert "Traceback" not in r.stderr, c
    # markdown summary and SARIF are report-only (--exit-zero); the gate itself fails on the failing example
    assert [r.returncode for r in results] == [0, 0, 1]
    assert "| file |" in summary.read_text()
    sarif = json.loads((workspace / "dgvib.sarif").read_text())
    assert sarif["version"] == "2.1.0" and sarif["runs"][0]["results"]
    assert re.search(
        r"^::error file=configs/genset-bending-resonance\.toml,line=\d+,title=S101::", results[2].stdout, re.M
    )


def test_gitlab_snippet(workspace: Path) -> None:
    blocks = [b for b in yaml_blocks(section("Use as a CI gate")) if "reports:" in b]
    assert len(blocks) == 1
    (command,) = dgvib_commands(blocks[0])
    r = shell(command, workspace, {"CI": "true", "GITLAB_CI": "true"})
    assert r.returncode == 1 and "Traceback" not in r.stderr
    report = re.search(r"junit:\s*(\S+)", blocks[0]).group(1)  # type: ignore[union-attr]
    suites = ET.parse(workspace / report).getroot()
    assert suites.tag == "testsuites"
    assert len(suites.findall("testsuite")) == len(list((workspace / "configs").glob("*.toml")))
    assert suites.findall(".//failure")


def hooks() -> list[dict[str, str]]:
    out: list[dict[str, str]] = []
    for line in (ROOT / ".pre-commit-hooks.yaml").read_text().splitlines():
        m = re.match(r"(-\s+)?\s*(\w+):\s*(.*)$", line)
        if not m:
            continue
        if m.group(1):
            out.append({})
        out[-1][m.group(2)] = m.group(3).strip()
    return out


def test_pre_commit_hooks(workspace: Path) -> None:
    found = {h["id"]: h for h in hooks()}
    assert set(found) == {"dgvib-check", "dgvib-validate"}
    files = " ".join(sorted(str(p.relative_to(workspace)) for p in (workspace / "configs").glob("*.toml")))
    for hook_id, expected in (("dgvib-check", 1), ("dgvib-validate", 0)):
        hook = found[hook_id]
        assert hook["types"] == "[toml]" and hook["language"] == "python"
        r = shell(f"{hook['entry']} {files}", workspace, {"CI": "true"})
        assert r.returncode == expected, (hook_id, r.stdout, r.stderr)
        assert "Traceback" not in r.stderr
    # No exclude pattern: --force-exclude skips settings, catalogues and other TOML (tests/test_precommit.py).
    assert all("--force-exclude" in h["entry"] and "exclude" not in h for h in found.values())
