"""Directory discovery ignores exactly what git ignores, and --exclude patterns are gitignore patterns.

Every tree is built inside a real ``git init`` repository and dgvib's discovered
set is compared with git's own answer for the same tree: ``git ls-files --others
--exclude-standard`` (nothing is committed, so every file is untracked) and
``git check-ignore``. git runs without system or global configuration, so a
developer's ``core.excludesFile`` cannot change the answer (dgvib never reads one).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from collections.abc import Iterable
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from dgvib.cli import app
from dgvib.io.discover import SETTINGS_FILES, targets

GIT = shutil.which("git")
pytestmark = pytest.mark.skipif(GIT is None, reason="git is not installed: discovery is compared with git's answer")


# ---------------------------------------------------------------- helpers


def git(cwd: Path, *args: str, stdin: str | None = None) -> str:
    """Run git in ``cwd`` without system or user configuration (no global excludes file)."""
    home = cwd.anchor  # any directory without a .gitconfig; XDG points at nothing below
    env = {
        **os.environ,
        "GIT_CONFIG_NOSYSTEM": "1",
        "GIT_CONFIG_GLOBAL": os.devnull,
        "HOME": home,
        "XDG_CONFIG_HOME": os.path.join(home, "nonexistent-xdg"),
    }
    env.pop("GIT_DIR", None)
    env.pop("GIT_WORK_TREE", None)
    done = subprocess.run(
        [GIT or "git", *args], cwd=cwd, env=env, input=stdin, capture_output=True, text=True, check=False
    )
    # check-ignore exits 1 when nothing is ignored
    assert done.returncode in (0, 1), done.stderr
    return done.stdout


def build(root: Path, files: Iterable[str], ignores: dict[str, str], info_exclude: str = "") -> None:
    """A git repository at ``root`` with ``files`` (relative, /-separated) and ``.gitignore`` texts by folder."""
    root.mkdir(parents=True, exist_ok=True)
    git(root, "init", "-q", ".")
    for f in files:
        path = root / f
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text("# not a catalogue, not a template\n[machine]\n")
    for folder, text in ignores.items():
        (root / folder).mkdir(parents=True, exist_ok=True)
        (root / folder / ".gitignore").write_text(text)
    if info_exclude:
        (root / ".git" / "info").mkdir(parents=True, exist_ok=True)
        (root / ".git" / "info" / "exclude").write_text(info_exclude)


def candidate(rel: str) -> bool:
    """A path dgvib could discover at all: *.toml, not a settings file, not in a hidden folder."""
    parts = rel.split("/")
    return rel.endswith(".toml") and parts[-1] not in SETTINGS_FILES and not any(p.startswith(".") for p in parts[:-1])


def git_untracked(cwd: Path, *extra: str) -> set[str]:
    """*.toml files git lists as untracked and not ignored, relative to ``cwd``."""
    out = git(cwd, "ls-files", "--others", "-z", *extra)
    return {p for p in out.split("\0") if p and candidate(p)}


def git_ignored(cwd: Path, files: Iterable[str]) -> set[str]:
    """Which of ``files`` (relative to ``cwd``) ``git check-ignore`` says are ignored."""
    listed = "\0".join(files) + "\0"
    out = git(cwd, "check-ignore", "--stdin", "-z", stdin=listed)
    return {p for p in out.split("\0") if p}


def found(searched: Path, exclude: Iterable[str] = ()) -> set[str]:
    """What dgvib's discovery finds below ``searched``, relative to it."""
    out = set()
    for t in targets([str(searched)], list(exclude)):
        if t.error is None:
            out.add(Path(t.path).relative_to(searched).as_posix())
    return out


def all_files(root: Path) -> set[str]:
    return {p.relative_to(root).as_posix() for p in root.rglob("*") if p.is_file() and ".git" not in p.parts}


def assert_same_as_git(searched: Path) -> None:
    every = {f for f in all_files(searched) if candidate(f)}
    expected = git_untracked(searched, "--exclude-standard")
    assert found(searched) == expected
    assert expected == every - git_ignored(searched, sorted(every))  # git agrees with itself


# ---------------------------------------------------------------- a fixed, rich tree

FILES = [
    "top.toml",
    "top-only.toml",
    "a/top-only.toml",  # /top-only.toml is anchored: this one stays
    "x.bak.toml",
    "a/x.bak.toml",
    "sub/x.bak.toml",  # sub/.gitignore re-includes *.bak.toml below sub
    "build/gen.toml",
    "build/keep.toml",  # build/ is ignored: its .gitignore's !keep.toml is never read
    "a/build/deep.toml",  # build/ has no slash in the middle: matches at any depth
    "drafts/d.toml",
    "drafts/keep.toml",
    "a/drafts/d.toml",  # drafts/* is anchored at the root: git keeps this one
    "logs/l.toml",
    "logs/deeper/l.toml",
    "logs/deeper/keep.toml",
    "scratch-1.toml",
    "scratch-keep.toml",
    "a/b/scratch-2.toml",
    "#hash.toml",
    "trailing.toml",
    "only.toml/in.toml",  # a folder named like a file: only.toml/ matches the folder
    "c/only.toml",  # ...not this file
    "sub/anchored.toml",
    "sub/z/anchored.toml",  # /anchored.toml in sub/.gitignore: relative to sub only
    "sub/local/l.toml",
    "sub/deep/local/l.toml",
    "sub/deep/m.toml",
    "sub/deep/keep-me.toml",
    "sub/deep/n.toml",
    "secret.toml",
    "secret-shared.toml",
    "a/secret.toml",
    "everything/e.toml",
    "everything/inner/e.toml",
    "stars/one/two/s.toml",
    "stars/one/s.toml",
    "q/tmp/t.toml",
    "q/tmp.toml",
    "a/pyproject.toml",
    "broken\\",
    "broken.toml",
]
IGNORES = {
    ".": "\n".join(
        [
            "# a comment, and a blank line",
            "",
            "*.bak.toml",
            "build/",
            "/top-only.toml",
            "drafts/*",
            "!drafts/keep.toml",
            "logs/**",
            "!logs/deeper/",
            "!logs/deeper/keep.toml",
            "scratch*",
            "!scratch-keep.toml",
            r"\#hash.toml",
            "trailing.toml   ",
            "only.toml/",
            "!secret-shared.toml",
            "everything/*",
            "!everything/*/",
            "stars/**/two",
            "tmp/",
            "broken\\",  # a trailing backslash: git never matches it, nor does dgvib
        ]
    )
    + "\n",
    "build": "!keep.toml\n",
    "sub": "!*.bak.toml\n/anchored.toml\nlocal/\n",
    "sub/deep": "*.toml\n!keep*.toml\n",
}
INFO_EXCLUDE = "secret*.toml\n"


@pytest.fixture
def repo(tmp_path: Path) -> Path:
    root = tmp_path / "repo"
    build(root, FILES, IGNORES, INFO_EXCLUDE)
    return root


def test_a_rich_tree_matches_git(repo: Path) -> None:
    assert_same_as_git(repo)
    got = found(repo)
    # The cases named in the tree, so a change in git's behaviour would show here too.
    assert {"a/top-only.toml", "a/drafts/d.toml", "drafts/keep.toml", "sub/x.bak.toml", "c/only.toml"} <= got
    assert {"logs/deeper/keep.toml", "secret-shared.toml", "sub/z/anchored.toml", "sub/deep/keep-me.toml"} <= got
    assert not got & {"build/keep.toml", "a/build/deep.toml", "drafts/d.toml", "only.toml/in.toml", "#hash.toml"}
    assert not got & {"trailing.toml", "secret.toml", "a/secret.toml", "sub/anchored.toml", "sub/deep/m.toml"}
    assert not got & {"everything/e.toml", "stars/one/two/s.toml", "q/tmp/t.toml", "logs/l.toml"}
    assert {"everything/inner/e.toml", "stars/one/s.toml", "q/tmp.toml"} <= got


@pytest.mark.parametrize("folder", ["sub", "sub/deep", "a", "logs", "everything"])
def test_searching_a_subfolder_applies_the_rules_above_it(repo: Path, folder: str) -> None:
    """The .gitignore files and info/exclude above the searched folder count, as for git run there."""
    assert_same_as_git(repo / folder)


def test_a_linked_work_tree_reads_the_main_repositorys_info_exclude(repo: Path, tmp_path: Path) -> None:
    git(repo, "add", "-A")
    git(repo, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-q", "-m", "tree")
    linked = tmp_path / "linked"
    git(repo, "worktree", "add", "-q", str(linked))
    (linked / "secret-new.toml").write_text("# untracked\n[machine]\n")
    (linked / "new.toml").write_text("# untracked\n[machine]\n")
    got = found(linked)
    assert "new.toml" in got and "secret-new.toml" not in got  # info/exclude: secret*.toml


def test_without_gitignore_everything_is_found(repo: Path) -> None:
    every = {f for f in all_files(repo) if candidate(f)}
    got = {Path(t.path).relative_to(repo).as_posix() for t in targets([str(repo)], gitignore=False)}
    assert got == every


def test_named_files_are_always_checked(repo: Path) -> None:
    named = [str(repo / "build" / "gen.toml"), str(repo / "secret.toml")]
    assert [t.path for t in targets(named, ["*"])] == named


def test_a_named_directory_is_searched_even_when_ignored(repo: Path) -> None:
    """Like ripgrep and ruff: naming it overrides the rule that ignores it; rules still apply inside."""
    assert found(repo / "build") == {"gen.toml", "keep.toml"}
    assert found(repo / "drafts") == {"keep.toml"}  # drafts/* ignores the files themselves


# ---------------------------------------------------------------- random trees against git

SEGMENTS = ["a", "b", "drafts", "build", "*", "x.toml", "*.toml", "keep*", "**", "k?ep.toml", "[ab]"]
DIRS = ["a", "b", "drafts", "build"]
NAMES = ["x.toml", "keep.toml", "a.toml", "b.toml"]

folders = st.lists(st.sampled_from(DIRS), max_size=3).map("/".join)
patterns = st.builds(
    lambda neg, lead, segs, trail: (
        ("!" if neg else "") + ("/" if lead else "") + "/".join(segs) + ("/" if trail else "")
    ),
    st.booleans(),
    st.booleans(),
    st.lists(st.sampled_from(SEGMENTS), min_size=1, max_size=3),
    st.booleans(),
)
ignore_files = st.dictionaries(folders, st.lists(patterns, max_size=4).map(lambda ps: "\n".join(ps) + "\n"), max_size=4)
trees = st.lists(
    st.builds(lambda d, n: f"{d}/{n}" if d else n, folders, st.sampled_from(NAMES)), min_size=1, max_size=12
)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(files=trees, ignores=ignore_files, info=st.lists(patterns, max_size=3).map("\n".join))
def test_random_trees_match_git(files: list[str], ignores: dict[str, str], info: str) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp) / "repo"
        build(root, files, {k or ".": v for k, v in ignores.items()}, info + "\n")
        assert_same_as_git(root)
        for sub in {f.split("/")[0] for f in files if "/" in f}:
            if (root / sub).is_dir() and not git_ignored(root, [sub + "/"]):
                assert_same_as_git(root / sub)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(files=trees, exclude=st.lists(patterns, min_size=1, max_size=4))
def test_exclude_patterns_are_gitignore_patterns(files: list[str], exclude: list[str]) -> None:
    """--exclude P from the top of a tree leaves out what git's own --exclude=P leaves out there."""
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp) / "repo"
        build(root, files, {})
        expected = git_untracked(root, *(f"--exclude={p}" for p in exclude))
        assert found(root, exclude) == expected


# ---------------------------------------------------------------- --exclude and the settings' exclude

runner = CliRunner()


@pytest.fixture
def drafts(tmp_path: Path) -> Path:
    root = tmp_path / "project"
    build(root, ["ship.toml", "drafts/x.toml", "a/drafts/x.toml", "a/drafts/deeper/y.toml"], {})
    return root


def test_an_anchored_exclude_is_relative_to_the_searched_directory(drafts: Path) -> None:
    """drafts/* has a slash in the middle: like git, it matches drafts/ at the top of the search only."""
    assert found(drafts, ["drafts/*"]) == {"ship.toml", "a/drafts/x.toml", "a/drafts/deeper/y.toml"}
    assert found(drafts, ["drafts/*"]) == git_untracked(drafts, "--exclude=drafts/*")
    assert found(drafts / "a", ["drafts/*"]) == set()  # searching a/, its drafts/ is at the top
    # Unanchored: a folder named drafts at any depth.
    for pattern in ("drafts/", "drafts", "**/drafts/*", "**/drafts/"):
        assert found(drafts, [pattern]) == {"ship.toml"}, pattern
        assert git_untracked(drafts, f"--exclude={pattern}") == {"ship.toml"}, pattern


def test_exclude_negation_and_verbose_reason(drafts: Path) -> None:
    assert found(drafts, ["*.toml", "!ship.toml"]) == {"ship.toml"}
    skipped: list = []
    targets([str(drafts)], ["drafts/"], skipped=skipped)
    reasons = {Path(s.path).relative_to(drafts).as_posix(): s.reason for s in skipped}
    assert reasons == {"drafts": "excluded by pattern 'drafts/'", "a/drafts": "excluded by pattern 'drafts/'"}


def test_settings_exclude_works_as_the_readme_shows(drafts: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """README: ``exclude = ["drafts/*"]`` in dgvib.toml; `dgvib check .` there leaves drafts/ out."""
    (drafts / "dgvib.toml").write_text('exclude = ["drafts/*"]\n')
    monkeypatch.chdir(drafts)
    result = runner.invoke(app, ["check", ".", "--show-settings"], env={"CI": "", "GITHUB_ACTIONS": ""})
    shown = {line.split(": ", 1)[1] for line in result.stdout.splitlines() if line.startswith("machine file: ")}
    assert shown == {os.path.join(".", p) for p in ("ship.toml", "a/drafts/x.toml", "a/drafts/deeper/y.toml")}


def _checked_from(cwd: Path, target: Path, root: Path, *extra: str) -> set[str]:
    """The machine files `dgvib check TARGET --show-settings` names when started in ``cwd``, relative to ``root``."""
    old = os.getcwd()
    os.chdir(cwd)
    try:
        result = runner.invoke(
            app, ["check", str(target), "--show-settings", *extra], env={"CI": "", "GITHUB_ACTIONS": ""}
        )
    finally:
        os.chdir(old)
    assert result.exit_code == 0, result.output
    names = [line.split(": ", 1)[1] for line in result.stdout.splitlines() if line.startswith("machine file: ")]
    return {Path(n).resolve().relative_to(root.resolve()).as_posix() for n in names}


def test_settings_exclude_does_not_depend_on_where_the_run_starts(drafts: Path, tmp_path: Path) -> None:
    """The settings' patterns are relative to the settings file's folder, whatever the current
    folder and whichever folder is searched: a CI job started elsewhere decides the same."""
    (drafts / "dgvib.toml").write_text('exclude = ["drafts/*"]\n')
    expected = {"ship.toml", "a/drafts/x.toml", "a/drafts/deeper/y.toml"}
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    for cwd in (drafts, drafts / "a", elsewhere, tmp_path):
        assert _checked_from(cwd, drafts, drafts) == expected, cwd
        # Searching a/ only: a/drafts is not drafts/ at the settings file's folder, so it stays in.
        assert _checked_from(cwd, drafts / "a", drafts) == {"a/drafts/x.toml", "a/drafts/deeper/y.toml"}, cwd
    assert _checked_from(elsewhere, drafts, drafts, "--isolated") == {*expected, "drafts/x.toml"}


def test_the_closest_settings_file_decides_in_its_folder(drafts: Path, tmp_path: Path) -> None:
    """A dgvib.toml in a/ governs a/ and below with its own patterns, relative to a/."""
    (drafts / "dgvib.toml").write_text('exclude = ["drafts/*"]\n')
    (drafts / "a" / "dgvib.toml").write_text('exclude = ["drafts/deeper/"]\n')
    assert _checked_from(tmp_path, drafts, drafts) == {"ship.toml", "a/drafts/x.toml"}
    skipped: list = []
    from dgvib.workflow import Options, find_targets

    find_targets([str(drafts)], [], Options(), skipped)
    reasons = {Path(s.path).relative_to(drafts).as_posix(): s.reason for s in skipped if s.kind == "excluded"}
    assert reasons == {
        "drafts/x.toml": f"excluded by pattern 'drafts/*' of {drafts / 'dgvib.toml'}",
        "a/drafts/deeper": f"excluded by pattern 'drafts/deeper/' of {drafts / 'a' / 'dgvib.toml'}",
    }


def test_validate_leaves_out_what_the_settings_exclude_as_check_does(drafts: Path, tmp_path: Path) -> None:
    """The check and validate hooks of pre-commit decide alike: a broken draft the settings exclude
    is skipped by both, in a search and with --force-exclude."""
    (drafts / "dgvib.toml").write_text('exclude = ["drafts/"]\n')
    broken = drafts / "drafts" / "x.toml"
    broken.write_text("x = [\n")
    old = os.getcwd()
    os.chdir(drafts)
    try:
        for command in ("check", "validate"):
            named = runner.invoke(app, [command, "--force-exclude", "-q", "drafts/x.toml"], env={"CI": ""})
            assert named.exit_code == 0 and "x.toml" not in named.output, (command, named.output)
        searched = runner.invoke(app, ["validate", "."], env={"CI": ""})
    finally:
        os.chdir(old)
    assert "ship.toml" in searched.output and "drafts" not in searched.output  # drafts/ matches at any depth
