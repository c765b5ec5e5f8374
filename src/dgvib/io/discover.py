"""Which files a ``dgvib check PATH...`` call evaluates.

Like ruff: named files are always checked; directories are searched
recursively for ``*.toml``, skipping hidden folders, project settings files,
mount catalogues (``[catalogue]`` or ``[[mount]]`` in the first 8 KiB),
``--exclude`` globs and whatever ``.gitignore`` files (pathspec's git
semantics) say git would ignore.
"""

from __future__ import annotations

import fnmatch
import os
import re
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

from dgvib.errors import InputError

#: Files that configure dgvib and are never machine descriptions.
SETTINGS_FILES = frozenset({"dgvib.toml", "pyproject.toml"})
STDIN = "-"


@dataclass(frozen=True)
class Target:
    """A file to check, or a path that yielded none (``error``)."""

    path: str
    error: InputError | None = None


def targets(paths: Sequence[str], exclude: Sequence[str] = (), gitignore: bool = True) -> list[Target]:
    """Expand PATH arguments into files, in a stable order, without duplicates.

    Parameters
    ----------
    paths : sequence of str
        Files, directories or ``-`` (stdin), as the user gave them.
    exclude : sequence of str
        Glob patterns (matched against the path below the directory and each
        of its parts) excluded from directory searches.
    gitignore : bool
        Honour ``.gitignore`` files in directory searches.
    """
    out: list[Target] = []
    seen: set[str] = set()
    for path in paths:
        if path == STDIN:
            out.append(Target(STDIN))
            continue
        if os.path.isdir(path):
            found = sorted(_walk(path, exclude, gitignore))
            if not found:
                out.append(
                    Target(
                        path, InputError("no machine files (*.toml) found in this directory", file=path, code="E001")
                    )
                )
            for f in found:
                key = os.path.normpath(f)
                if key not in seen:
                    seen.add(key)
                    out.append(Target(f))
        elif os.path.exists(path) or os.path.islink(path):
            key = os.path.normpath(path)
            if key not in seen:
                seen.add(key)
                out.append(Target(path))
        else:
            out.append(Target(path, InputError("no such file or directory", file=path, code="E001")))
    return out


def _excluded(rel: str, patterns: Sequence[str]) -> bool:
    parts = rel.replace(os.sep, "/").split("/")
    return any(
        fnmatch.fnmatchcase(rel.replace(os.sep, "/"), p) or any(fnmatch.fnmatchcase(part, p) for part in parts)
        for p in patterns
    )


def _walk(root: str, exclude: Sequence[str], gitignore: bool) -> Iterator[str]:
    specs = _ancestor_ignores(root) if gitignore else []
    for folder, dirs, files in os.walk(root):
        if gitignore and ".gitignore" in files:
            spec = _read_ignore(os.path.join(folder, ".gitignore"))
            if spec is not None:
                specs.append((folder, spec))
        kept = []
        for d in sorted(dirs):
            full = os.path.join(folder, d)
            if d.startswith(".") or _excluded(os.path.relpath(full, root), exclude) or _ignored(full, specs, True):
                continue
            kept.append(d)
        dirs[:] = kept
        for name in sorted(files):
            if not name.endswith(".toml") or name in SETTINGS_FILES or _is_catalogue(os.path.join(folder, name)):
                continue
            full = os.path.join(folder, name)
            if _excluded(os.path.relpath(full, root), exclude) or _ignored(full, specs, False):
                continue
            yield full


_CATALOGUE = re.compile(rb"^[ \t]*(?:\[catalogue\]|\[\[mount\]\])[ \t]*(?:#.*)?$", re.M)


def _is_catalogue(path: str) -> bool:
    """A mount catalogue (``[catalogue]`` or ``[[mount]]`` near the top) is not a machine file."""
    try:
        with open(path, "rb") as fh:
            head = fh.read(8192)
    except OSError:
        return False  # let the checker report it
    return bool(_CATALOGUE.search(head))


def _ancestor_ignores(root: str) -> list[tuple[str, Any]]:
    """``.gitignore`` files from the enclosing git work tree down to ``root`` (exclusive)."""
    chain: list[str] = []
    folder = os.path.abspath(root)
    while True:
        parent = os.path.dirname(folder)
        if os.path.exists(os.path.join(folder, ".git")) or parent == folder:
            break
        folder = parent
        chain.append(folder)
    if not os.path.exists(os.path.join(folder, ".git")):
        return []  # not in a git work tree: no ancestor .gitignore applies
    specs = []
    for d in reversed(chain):
        spec = _read_ignore(os.path.join(d, ".gitignore"))
        if spec is not None:
            specs.append((d, spec))
    return specs


def _read_ignore(path: str) -> Any:
    try:
        with open(path, encoding="utf-8", errors="replace") as fh:
            lines = fh.read().splitlines()
    except OSError:
        return None
    import pathspec

    return pathspec.GitIgnoreSpec.from_lines(lines)


def _ignored(path: str, specs: list[tuple[str, Any]], is_dir: bool) -> bool:
    absolute = os.path.abspath(path)
    for base, spec in specs:
        rel = os.path.relpath(absolute, os.path.abspath(base))
        if rel.startswith(".."):
            continue
        rel = rel.replace(os.sep, "/") + ("/" if is_dir else "")
        if spec.match_file(rel):
            return True
    return False
