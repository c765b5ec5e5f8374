"""Discovery stays in the tree (issue 13, point 6).

A directory search follows no symbolic link out of the searched folder (files: kind ``outside``;
folders are never followed: ``outside``, or ``link`` for one into the tree), checks a link to a file
inside once (a link to a file the search finds itself: kind ``link``), never opens a FIFO, socket or
device (``special``), and cannot loop. A file named on the command line is read as given.
Every run is a subprocess with a timeout: a search that waits on a FIFO fails the test, never hangs it.
"""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
import threading
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
MACHINE = ROOT / "configs" / "genset-9l-720.toml"

pytestmark = pytest.mark.skipif(not hasattr(os, "mkfifo") or sys.platform == "win32", reason="POSIX links and FIFOs")

#: Key names of the files outside the tree: they must never show in a search's output.
SECRETS = ("secret_key_name", "secret_table_name", "leaked_folder_key")


def dgvib(*args: str | Path, cwd: Path, timeout: float = 60) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "dgvib", *map(str, args)],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,  # a search that opened the FIFO would wait here for ever
        env={**os.environ, "CI": "", "NO_COLOR": "1"},
    )


@pytest.fixture
def tree(tmp_path: Path) -> Path:
    """``tmp/tree`` (searched) next to ``tmp/outside`` (not to be read)::

    outside/secret.toml           TOML-ish text with key names
    outside/dir/m.toml            a machine file with an unknown key
    tree/a.toml                   a machine file
    tree/.hidden/b.toml           a machine file the search does not find itself
    tree/b-link.toml   -> .hidden/b.toml          inside: followed
    tree/same.toml     -> a.toml                  inside, found itself: checked once
    tree/sub/alias.toml -> ../a.toml              likewise
    tree/x.toml        -> ../outside/secret.toml  outside (relative link)
    tree/y.toml        -> /…/outside/secret.toml  outside (absolute link)
    tree/linked        -> ../outside/dir          a folder outside
    tree/sub/up        -> ..                      a folder loop
    tree/pipe.toml, tree/sub/.gitignore           FIFOs
    tree/sock.toml                                a socket
    """
    outside = tmp_path / "outside"
    (outside / "dir").mkdir(parents=True)
    (outside / "secret.toml").write_text('secret_key_name = "hunter2"\n[secret_table_name]\nvalue = 1\n')
    (outside / "dir" / "m.toml").write_text(MACHINE.read_text() + "\nleaked_folder_key = 1\n")
    root = tmp_path / "tree"
    (root / "sub").mkdir(parents=True)
    (root / ".hidden").mkdir()
    shutil.copy(MACHINE, root / "a.toml")
    shutil.copy(MACHINE, root / ".hidden" / "b.toml")
    links = {
        "b-link.toml": ".hidden/b.toml",
        "same.toml": "a.toml",
        "sub/alias.toml": "../a.toml",
        "x.toml": "../outside/secret.toml",
        "y.toml": str(outside / "secret.toml"),
        "linked": "../outside/dir",
        "sub/up": "..",
    }
    for name, target in links.items():
        os.symlink(target, root / name)
    os.mkfifo(root / "pipe.toml")
    os.mkfifo(root / "sub" / ".gitignore")
    return root


def skipped_lines(stderr: str) -> dict[str, str]:
    """``dgvib: skipped PATH: REASON`` lines of --verbose, by path."""
    out = {}
    for line in stderr.splitlines():
        if line.startswith("dgvib: skipped "):
            path, _, reason = line[len("dgvib: skipped ") :].partition(": ")
            out[path] = reason
    return out


def test_a_search_stays_in_the_tree(tree: Path) -> None:
    sock = socket.socket(socket.AF_UNIX)
    if len(str(tree / "sock.toml")) < 100:  # else too long for a socket's address: the FIFOs stand for it
        sock.bind(str(tree / "sock.toml"))
    try:
        done = dgvib("check", "--format", "json", "--verbose", "tree", cwd=tree.parent, timeout=60)
    finally:
        sock.close()
    assert done.returncode == 0, done.stderr
    checked = sorted(r["file"] for r in json.loads(done.stdout)["results"])
    assert checked == ["tree/a.toml", "tree/b-link.toml"]  # b.toml once, under its link's name
    for secret in SECRETS:
        assert secret not in done.stdout + done.stderr
    skipped = skipped_lines(done.stderr)
    assert skipped["tree/x.toml"] == "symbolic link to a file outside the searched folder"
    assert skipped["tree/y.toml"] == "symbolic link to a file outside the searched folder"
    assert skipped["tree/linked/"] == "symbolic link to a folder outside the searched folder"
    assert skipped["tree/sub/up/"].startswith("symbolic link to a folder inside the searched folder")
    assert skipped["tree/pipe.toml"].startswith("not a regular file (a named pipe)")
    if (tree / "sock.toml").exists():
        assert skipped["tree/sock.toml"].startswith("not a regular file (a socket)")
    assert skipped["tree/same.toml"] == "symbolic link to tree/a.toml, which is checked"
    assert skipped["tree/sub/alias.toml"] == "symbolic link to tree/a.toml, which is checked"


def test_the_default_report_names_no_outside_key(tree: Path) -> None:
    done = dgvib("check", "tree", cwd=tree.parent)
    assert done.returncode == 0, done.stderr
    for secret in SECRETS:
        assert secret not in done.stdout + done.stderr


API = """
import json, os, sys
from dgvib.io.discover import targets
skipped = []
found = targets([sys.argv[1]], skipped=skipped)
print(json.dumps({"found": [t.path for t in found], "skipped": [[s.path, s.kind] for s in skipped]}))
"""


def test_the_python_api_records_the_kinds(tree: Path) -> None:
    # In a subprocess: a discovery that opened the FIFO would hang the test run, not fail it.
    done = subprocess.run(
        [sys.executable, "-c", API, str(tree)], capture_output=True, text=True, timeout=60, check=True
    )
    result = json.loads(done.stdout)
    assert sorted(os.path.basename(p) for p in result["found"]) == ["a.toml", "b-link.toml"]
    kinds = {os.path.relpath(path.rstrip(os.sep), tree): kind for path, kind in result["skipped"]}
    assert kinds["x.toml"] == kinds["y.toml"] == kinds["linked"] == "outside"
    assert kinds["sub/up"] == kinds["same.toml"] == kinds["sub/alias.toml"] == "link"
    assert kinds["pipe.toml"] == "special"
    assert kinds[".hidden"] == "hidden"


def test_a_linked_tree_is_searched_as_the_tree_it_points_to(tree: Path) -> None:
    """The searched folder given as a link: what lies in its target is inside."""
    os.symlink(tree, tree.parent / "via-link")
    done = dgvib("check", "--format", "json", "via-link", cwd=tree.parent)
    assert done.returncode == 0, done.stderr
    assert sorted(r["file"] for r in json.loads(done.stdout)["results"]) == ["via-link/a.toml", "via-link/b-link.toml"]


def test_link_loops_end_quickly_and_are_reported(tmp_path: Path) -> None:
    """Files that link to each other cannot be read: E001 for each, at once (folder loops are never followed)."""
    shutil.copy(MACHINE, tmp_path / "a.toml")
    os.symlink("loop2.toml", tmp_path / "loop1.toml")
    os.symlink("loop1.toml", tmp_path / "loop2.toml")
    os.symlink("self.toml", tmp_path / "self.toml")
    os.symlink(".", tmp_path / "here")
    os.symlink("missing.toml", tmp_path / "dangling.toml")
    done = dgvib("check", "-q", ".", cwd=tmp_path, timeout=30)
    assert done.returncode == 2
    for name in ("loop1.toml", "loop2.toml", "self.toml"):
        assert f"{name}: cannot read the file" in done.stderr, done.stderr
    assert "dangling.toml: no such file" in done.stderr
    assert "5 files: 1 passed, 0 failed, 4 could not be evaluated" in done.stdout + done.stderr


def test_named_files_are_read_as_given(tree: Path) -> None:
    """Links named on the command line are followed wherever they point; a named FIFO is read like `cat` reads it."""
    done = dgvib("check", "-q", "tree/same.toml", "tree/b-link.toml", cwd=tree.parent)
    assert done.returncode == 0, done.stderr
    assert "2 files: 2 passed" in done.stdout + done.stderr
    outside = dgvib("check", "-q", "tree/x.toml", cwd=tree.parent)
    assert outside.returncode == 2 and "secret_key_name" in outside.stderr  # named: read, and judged


def test_a_named_fifo_is_read(tree: Path) -> None:
    writer = threading.Thread(target=lambda: (tree / "pipe.toml").write_bytes(MACHINE.read_bytes()), daemon=True)
    writer.start()
    try:
        done = dgvib("check", "-q", "--force-exclude", "tree/pipe.toml", cwd=tree.parent, timeout=60)
    finally:
        if writer.is_alive():  # the run never opened it: release the writer
            with open(tree / "pipe.toml", "rb") as fh:
                fh.read()
        writer.join(timeout=5)
    assert done.returncode == 0, done.stderr
    assert "1 files: 1 passed" in done.stdout + done.stderr


def test_a_settings_file_linked_outside_the_repository_is_not_read(tmp_path: Path) -> None:
    """A pull request's dgvib.toml -> a file on the runner: E005, and nothing of that file is echoed."""
    import shutil

    from typer.testing import CliRunner

    from dgvib.cli import app

    secret = tmp_path / "runner" / "secret.env"
    secret.parent.mkdir()
    secret.write_text('API_KEY = "s3cr3t-value"\n[criteria]\nseparation = "hunter2"\n', encoding="utf-8")
    repo = tmp_path / "repo"
    (repo / ".git").mkdir(parents=True)
    shutil.copy(Path(__file__).parents[1] / "configs" / "uniform-beam.toml", repo / "ship.toml")
    (repo / "dgvib.toml").symlink_to(secret)
    result = CliRunner().invoke(app, ["check", str(repo)], env={"NO_COLOR": "1", "CI": ""})
    assert result.exit_code == 2 and "[E005]" in result.stderr
    assert "outside the repository" in result.stderr
    assert "API_KEY" not in result.output and "hunter2" not in result.output and "s3cr3t" not in result.output
    inside = repo / "shared.toml"
    inside.write_text('ignore = ["I"]\n', encoding="utf-8")
    (repo / "dgvib.toml").unlink()
    (repo / "dgvib.toml").symlink_to(inside)  # a link within the repository is read
    result = CliRunner().invoke(app, ["check", str(repo / "ship.toml")], env={"NO_COLOR": "1", "CI": ""})
    assert result.exit_code == 0 and "W110" in result.stdout


def test_a_linked_gitignore_is_not_followed(tmp_path: Path) -> None:
    from dgvib.io.discover import targets

    outside = tmp_path / "outside.gitignore"
    outside.write_text("*.toml\n", encoding="utf-8")
    repo = tmp_path / "repo"
    (repo / ".git").mkdir(parents=True)
    (repo / "ship.toml").write_text("[machine]\n", encoding="utf-8")
    (repo / ".gitignore").symlink_to(outside)
    assert [Path(t.path).name for t in targets([str(repo)])] == ["ship.toml"]
