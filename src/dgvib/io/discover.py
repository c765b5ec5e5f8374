"""Which files a ``dgvib check PATH...`` call evaluates.

Like ruff: named files (and named directories themselves) are always checked;
directories are searched recursively for ``*.toml``, skipping hidden folders,
project settings files, mount catalogues (``[catalogue]`` or ``[[mount]]`` in
the first 8 KiB), selection templates (every ``[[mounts]]`` entry a group
without stiffness: input for ``dgvib select``, not for a check), ``--exclude``
patterns and what git would ignore.

Ignore rules are git's, entry by entry as git walks a tree: ``.git/info/exclude``,
then each folder's ``.gitignore`` from the work tree's top down (patterns
relative to the folder of their file, a deeper file's last matching pattern
wins, ``!`` re-includes, a trailing ``/`` matches folders only), and nothing is
re-included below an ignored folder, whose ``.gitignore`` is never read.
Patterns are gitignore patterns compiled by pathspec. ``--exclude`` patterns
(and the settings' ``exclude``) are gitignore patterns too, relative to the
directory being searched. A user's global excludes file (``core.excludesFile``)
is not read, so that a CI gate decides the same on every machine.

A search stays in the searched folder and opens only regular files: a symbolic
link to a file outside it is left out (kind ``outside``), one to a file inside is
checked (once: a link to a file the search finds itself is left out, kind
``link``), a linked folder is never followed (``outside``, or ``link`` when its
target is in the tree and searched where it is; no loop can form), and a FIFO,
socket or device is left out without being opened (``special``). A file named on
the command line is read as given, links and named pipes included (as ``cat``).
"""

from __future__ import annotations

import os
import re
import stat
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from dgvib.errors import InputError

if TYPE_CHECKING:
    from dgvib.io.machine import Machine

#: Files that configure dgvib and are never machine descriptions.
SETTINGS_FILES = frozenset({"dgvib.toml", "pyproject.toml"})
STDIN = "-"


@dataclass(frozen=True)
class Target:
    """A file to check, or a path that yielded none (``error``)."""

    path: str
    error: InputError | None = None


@dataclass(frozen=True)
class Skipped:
    """A file or folder a directory search left out, and why (``dgvib check --verbose``)."""

    path: str
    kind: str  #: settings, catalogue, template, excluded, ignored, hidden, outside, link or special
    reason: str


def targets(
    paths: Sequence[str],
    exclude: Sequence[str] = (),
    gitignore: bool = True,
    *,
    templates: bool = False,
    skipped: list[Skipped] | None = None,
    force_exclude: bool = False,
    settings_exclude: SettingsExclude | None = None,
) -> list[Target]:
    """Expand PATH arguments into files, in a stable order, without duplicates.

    Parameters
    ----------
    paths : sequence of str
        Files, directories or ``-`` (stdin), as the user gave them.
    exclude : sequence of str
        gitignore patterns, relative to each directory searched, excluded from its search.
    gitignore : bool
        Honour ``.gitignore`` files and ``.git/info/exclude`` in directory searches.
    templates : bool
        Keep selection templates found in directories (``dgvib validate``); skipped by default.
    skipped : list, optional
        Receives what directory searches left out, in search order.
    force_exclude : bool
        Skip a file named explicitly by the same rules as a directory search (what
        pre-commit needs: it names every staged TOML file), as ruff's --force-exclude.
    settings_exclude : callable, optional
        ``folder -> (settings file, patterns)``: the ``exclude`` of the settings that apply to
        a folder, gitignore patterns relative to the settings file's own folder, so that what is
        excluded never depends on where the command was started.
    """
    own = _SettingsRules(settings_exclude)
    out: list[Target] = []
    seen: set[str] = set()
    for path in paths:
        if path == STDIN:
            out.append(Target(STDIN))
            continue
        if os.path.isdir(path):
            left_out: list[Skipped] = []
            found = _once(sorted(_walk(path, _Walk(exclude, gitignore, templates, left_out, own))), left_out)
            if skipped is not None:
                skipped.extend(left_out)
            if not found:
                out.append(Target(path, InputError(_nothing_found(left_out), file=path, code="E001")))
            for f in found:
                key = os.path.normpath(f)
                if key not in seen:
                    seen.add(key)
                    out.append(Target(f))
        elif os.path.exists(path) or os.path.islink(path):
            reason = _named_left_out(path, exclude, gitignore, templates, own) if force_exclude else None
            if reason is not None:
                if skipped is not None:
                    skipped.append(Skipped(path, *reason))
                continue
            key = os.path.normpath(path)
            if key not in seen:
                seen.add(key)
                out.append(Target(path))
        else:
            out.append(Target(path, InputError("no such file or directory", file=path, code="E001")))
    return out


def _nothing_found(left_out: Sequence[Skipped]) -> str:
    message = "no machine files (*.toml) found in this directory"
    shown = [s for s in left_out if s.kind != "hidden"]
    if shown:
        kinds = ", ".join(sorted({s.kind for s in shown}))
        message += f" ({len(shown)} skipped: {kinds}; `dgvib check --verbose` lists them)"
    return message


def is_template(machine: Machine) -> bool:
    """A selection template: every mount is a group without stiffness, left to ``dgvib select``."""
    return bool(machine.mounts) and all(m.stiffness is None and m.group is not None for m in machine.mounts)


def template_error(file: str) -> InputError:
    """The E006 a selection template named for a check gets."""
    return InputError(
        "a selection template (every [[mounts]] entry is a group without stiffness), not a design to check: "
        f"choose the mounts with `dgvib select {file} --catalogue CATALOGUE --write CHOSEN.toml`, then check that",
        file=file,
        code="E006",
    )


# --- gitignore rules ----------------------------------------------------------------------------


@dataclass(frozen=True)
class _Rule:
    """One gitignore pattern: its regex (pathspec's), and what a match means."""

    regex: re.Pattern[str]
    ignore: bool  # False for a ``!`` pattern
    dir_only: bool
    pattern: str
    origin: str  # file:line, or the option it came from


@dataclass(frozen=True)
class _Rules:
    """The patterns of one source, relative to ``base`` (an absolute folder ending in a separator)."""

    base: str
    rules: tuple[_Rule, ...]


def _rule(line: str, origin: str) -> _Rule | None:
    """A gitignore line as git reads it (None for blanks and comments)."""
    text = re.sub(r"(?<!\\)[ ]+$", "", line.rstrip("\r\n"))  # trailing spaces count only when escaped
    if not text or text.startswith("#"):
        return None
    body = text
    dir_only = body.endswith("/")
    if dir_only:
        body = body[:-1]  # git: "dir/" is "dir", for folders only; anchoring is decided without it
    if body in ("", "!", "/", "!/"):
        return None
    import pathspec

    try:
        compiled = [p for p in pathspec.GitIgnoreSpec.from_lines([body]).patterns if p.include is not None]
    except (ValueError, re.error):  # e.g. a trailing backslash, a range z-a: git's wildmatch never matches those
        return None
    if not compiled or compiled[0].regex is None:
        return None
    return _Rule(compiled[0].regex, bool(compiled[0].include), dir_only, text, origin)


def _rules(lines: Sequence[str], base: str, origin: str | None = None, *, numbered: bool = True) -> _Rules:
    """Rules of a file (``origin``, named file:line in each rule, or the file alone unless
    ``numbered``) or of --exclude patterns (no origin)."""

    def where(i: int) -> str:
        if origin is None:
            return "--exclude"
        return f"{origin}:{i}" if numbered else origin

    rules = (_rule(line, where(i)) for i, line in enumerate(lines, 1))
    return _Rules(os.path.join(os.path.abspath(base), ""), tuple(r for r in rules if r is not None))


def _read_rules(path: str, base: str) -> _Rules | None:
    if os.path.basename(path) == ".gitignore" and os.path.islink(path):
        return None  # as git (2.32 on) does: a linked .gitignore could point anywhere on the runner
    raw = _read_regular(path)
    if raw is None:
        return None
    rules = _rules(raw.decode("utf-8", errors="replace").splitlines(), base, path)
    return rules if rules.rules else None


def _matches(rule: _Rule, rel: str, is_dir: bool) -> bool:
    """Whether ``rule`` matches the entry ``rel`` itself (not one of its folders: those were decided first)."""
    if rule.dir_only and not is_dir:
        return False
    found = rule.regex.search(rel)
    # pathspec's regexes also match the files below a matching folder: that part is marked ps_d.
    return found is not None and not found.groupdict().get("ps_d")


def _last_match(sources: Sequence[_Rules], path: str, is_dir: bool) -> _Rule | None:
    """The pattern that decides for ``path`` (absolute): the last one to match, later sources winning."""
    decided = None
    for source in sources:
        if not path.startswith(source.base):
            continue
        rel = path[len(source.base) :].replace(os.sep, "/")
        for rule in source.rules:
            if _matches(rule, rel, is_dir):
                decided = rule
    return decided


# --- git work trees -----------------------------------------------------------------------------


def _git_dir(folder: str) -> str | None:
    """The git directory of a work tree whose top is ``folder`` (``.git``, or where a ``.git`` file points)."""
    dot_git = os.path.join(folder, ".git")
    if os.path.isdir(dot_git):
        return dot_git
    raw = _read_regular(dot_git)
    first = raw.decode("utf-8", errors="replace").partition("\n")[0].strip() if raw is not None else ""
    if not first.startswith("gitdir:"):
        return None
    git_dir = os.path.join(folder, first[len("gitdir:") :].strip())
    common = _read_regular(
        os.path.join(git_dir, "commondir")
    )  # a linked work tree: info/exclude is the main repository's
    return os.path.join(git_dir, common.decode("utf-8", errors="replace").strip()) if common is not None else git_dir


def _repo_rules(top: str) -> list[_Rules]:
    """``.git/info/exclude`` of the work tree at ``top`` (lowest precedence), if it has one."""
    git_dir = _git_dir(top)
    found = _read_rules(os.path.join(git_dir, "info", "exclude"), top) if git_dir else None
    return [found] if found else []


def _ancestor_rules(root: str) -> list[_Rules]:
    """Rules from the enclosing work tree's top down to ``root`` (exclusive): info/exclude, ``.gitignore`` files."""
    chain: list[str] = []
    folder = os.path.abspath(root)
    while not os.path.exists(os.path.join(folder, ".git")):
        parent = os.path.dirname(folder)
        if parent == folder:
            return []  # not in a git work tree: only the .gitignore files below root apply
        folder = parent
        chain.append(folder)
    sources = _repo_rules(folder)
    for d in reversed(chain):
        found = _read_rules(os.path.join(d, ".gitignore"), d)
        if found:
            sources.append(found)
    return sources


# --- the walk -----------------------------------------------------------------------------------


@dataclass
class _Walk:
    """What one directory search skips, and where it records what it left out."""

    exclude: Sequence[str]
    gitignore: bool
    templates: bool
    skipped: list[Skipped]
    settings: _SettingsRules


#: ``folder -> (settings file, its exclude patterns)``, or None where no settings file applies.
SettingsExclude = Callable[[str], "tuple[str, Sequence[str]] | None"]


class _SettingsRules:
    """The settings' exclude rules that apply in each folder, compiled once per settings file."""

    def __init__(self, lookup: SettingsExclude | None) -> None:
        self._lookup = lookup
        self._compiled: dict[str, _Rules] = {}

    def at(self, folder: str) -> list[_Rules]:
        found = self._lookup(folder) if self._lookup else None
        if found is None or not found[1]:
            return []
        source, patterns = found
        if source not in self._compiled:
            self._compiled[source] = _rules(patterns, os.path.dirname(os.path.abspath(source)), source, numbered=False)
        return [self._compiled[source]]


def _walk(root: str, how: _Walk) -> Iterator[str]:
    """Machine files below ``root``, folder by folder as os.walk visits them (names sorted)."""
    excluded = [_rules(how.exclude, root)] if how.exclude else []
    sources: dict[str, list[_Rules]] = {}
    top = os.path.abspath(root)
    sources[top] = _ancestor_rules(root) if how.gitignore else []
    tree = os.path.realpath(root)
    for folder, dirs, files in os.walk(root):  # never into a linked folder (followlinks=False)
        here = os.path.abspath(folder)
        chain = sources.pop(here, [])
        excluded_here = [*excluded, *how.settings.at(here)]
        if how.gitignore:
            if here != top and os.path.exists(os.path.join(here, ".git")):
                chain = _repo_rules(here)  # a nested repository has its own rules
            own = _read_rules(os.path.join(here, ".gitignore"), here) if ".gitignore" in files else None
            chain = [*chain, own] if own else chain
        kept = []
        for d in sorted(dirs):
            full = os.path.join(folder, d)
            reason = _left_out(full, True, chain, excluded_here) or _linked_folder(full, tree)
            if reason is None:
                kept.append(d)
                sources[os.path.abspath(full)] = chain
            elif d != ".git":
                how.skipped.append(Skipped(os.path.join(full, ""), *reason))
        dirs[:] = kept
        for name in sorted(files):
            if not name.lower().endswith(".toml"):
                continue
            full = os.path.join(folder, name)
            reason = (
                _left_out(full, False, chain, excluded_here)
                or _not_in_tree(full, tree)
                or _not_a_machine(full, how.templates)
            )
            if reason is None:
                yield full
            else:
                how.skipped.append(Skipped(full, *reason))


def _left_out(path: str, is_dir: bool, chain: Sequence[_Rules], excluded: Sequence[_Rules]) -> tuple[str, str] | None:
    """(kind, reason) when a hidden folder, an --exclude pattern or an ignore rule leaves ``path`` out."""
    if is_dir and os.path.basename(path).startswith("."):
        return "hidden", "hidden folder"
    absolute = os.path.abspath(path)
    rule = _last_match(excluded, absolute, is_dir)
    if rule is not None and rule.ignore:
        origin = "" if rule.origin == "--exclude" else f" of {rule.origin}"
        return "excluded", f"excluded by pattern {rule.pattern!r}{origin}"
    rule = _last_match(chain, absolute, is_dir)
    if rule is not None and rule.ignore:
        return "ignored", f"ignored by git: {rule.origin}: {rule.pattern}"
    return None


def _inside(path: str, tree: str) -> bool:
    """Whether the real path ``path`` lies in the real folder ``tree``."""
    try:
        return os.path.commonpath([path, tree]) == tree
    except ValueError:  # another drive
        return False


def _linked_folder(path: str, tree: str) -> tuple[str, str] | None:
    """(kind, reason) for a symbolic link to a folder: never followed (no loops, nothing outside, nothing twice)."""
    if not os.path.islink(path):
        return None
    if not _inside(os.path.realpath(path), tree):
        return "outside", "symbolic link to a folder outside the searched folder"
    return "link", "symbolic link to a folder inside the searched folder (not followed: searched where it is)"


def _not_in_tree(path: str, tree: str) -> tuple[str, str] | None:
    """(kind, reason) for a file the search must not open: a symbolic link to a file outside ``tree``
    (the real searched folder) or a FIFO, socket or device, which is left out without being opened.

    A link to a file inside is followed; a broken link or a loop is left to the checker's E001."""
    try:
        st = os.lstat(path)
        if stat.S_ISLNK(st.st_mode):
            if not _inside(os.path.realpath(path), tree):
                return "outside", "symbolic link to a file outside the searched folder"
            st = os.stat(path)
    except OSError:
        return None  # gone, broken or a loop: the checker reports it (without waiting for anything)
    if stat.S_ISREG(st.st_mode):
        return None
    return "special", f"not a regular file ({_special_kind(st.st_mode)}): not opened by a search"


def _special_kind(mode: int) -> str:
    if stat.S_ISFIFO(mode):
        return "a named pipe"
    if stat.S_ISSOCK(mode):
        return "a socket"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    return "a folder" if stat.S_ISDIR(mode) else "not a file"


def _once(found: Sequence[str], skipped: list[Skipped]) -> list[str]:
    """``found`` (sorted) with each file once: a symbolic link to a file the search finds itself (or
    through an earlier link) is left out, kind ``link``; the file is checked under its own name."""
    if not any(os.path.islink(f) for f in found):
        return list(found)
    own = {os.path.realpath(f): f for f in found if not os.path.islink(f)}
    out: list[str] = []
    for f in found:
        real = os.path.realpath(f)
        first = own.setdefault(real, f)
        if first != f:
            skipped.append(Skipped(f, "link", f"symbolic link to {first}, which is checked"))
        else:
            out.append(f)
    return out


def _read_regular(path: str, limit: int = -1) -> bytes | None:
    """Up to ``limit`` bytes of ``path`` (all: -1) if it is a regular file, else None (unreadable too).

    A FIFO (which would wait for a writer), a socket or a device is never read: judged by its
    status before it is opened (opening a FIFO would release a writer waiting for the real reader),
    then by what was opened, without blocking, should it have been replaced meanwhile.
    """
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0) | getattr(os, "O_NOCTTY", 0)
    try:
        if not stat.S_ISREG(os.stat(path).st_mode):
            return None
        fd = os.open(path, flags)
    except OSError:
        return None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            return None
        with os.fdopen(fd, "rb", closefd=False) as fh:
            return fh.read(limit)
    except OSError:
        return None
    finally:
        os.close(fd)


def _named_left_out(
    path: str, exclude: Sequence[str], gitignore: bool, templates: bool, settings: _SettingsRules
) -> tuple[str, str] | None:
    """Why a directory search from the current folder would leave out the named file ``path``, or None."""
    if not path.lower().endswith(".toml"):
        return "other", "not a .toml file"
    excluded = [_rules(exclude, os.getcwd())] if exclude else []
    excluded += settings.at(os.path.dirname(os.path.abspath(path)))
    chain = _ancestor_rules(path) if gitignore else []
    # Its folders first: nothing is re-included below an ignored folder.
    folder, parents = os.path.dirname(os.path.abspath(path)), []
    while folder != os.path.dirname(folder) and not os.path.exists(os.path.join(folder, ".git")):
        parents.append(folder)
        folder = os.path.dirname(folder)
    for d in reversed(parents):
        reason = _left_out(d, True, chain, excluded)
        if reason is not None and reason[0] != "hidden":
            return reason
    return _left_out(path, False, chain, excluded) or _not_a_machine(path, templates)


def is_catalogue_text(raw: bytes) -> bool:
    """True for a mount catalogue: a ``[catalogue]`` table or ``[[mount]]`` entries in the first 8 KiB."""
    return _CATALOGUE.search(raw[:8192]) is not None


def _not_a_machine(path: str, templates: bool) -> tuple[str, str] | None:
    """(kind, reason) for a settings file, a mount catalogue, (unless ``templates``) a selection
    template, or other TOML; None for a machine description or anything the checker must judge.

    A file is skipped only when it IS what it looks like: a catalogue that validates as a
    catalogue and has no machine table, a template that validates as a machine file, other
    TOML that parses and has no table a machine file has (in any case, or misspelt nearby).
    An empty file, one that does not parse, a machine file with a ``[catalogue]`` table added,
    or one whose mounts all lost their stiffness to a typo is reported, never skipped.
    """
    if os.path.basename(path) in SETTINGS_FILES:
        return "settings", "project settings file"
    raw = _read_regular(path, _MAX_SCAN + 1)
    if raw is None:
        return None  # unreadable, or not a regular file (never opened here): let the checker judge it
    if len(raw) > _MAX_SCAN or not raw.strip():
        return None  # the checker's E001
    document = _document(raw, path)
    if document is None:
        return None  # the checker's E002
    machine_like = any(_machine_key(k) for k in document)
    if not machine_like and ("catalogue" in document or "mount" in document):
        return ("catalogue", "mount catalogue") if _valid_catalogue(raw, path) else None
    if not machine_like:
        return "other", "not a machine description (valid TOML without [machine], [frame], [[mounts]] or [rotor])"
    if not templates and _is_template(document, raw, path):
        return "template", "selection template (every mount a group without stiffness): run `dgvib select` on it"
    return None


#: The top-level tables of a machine file.
_MACHINE_KEYS = ("machine", "frame", "mounts", "rotor")


def _machine_key(key: str) -> bool:
    """A machine table's name, in any case or misspelt close to it ([Machine], [frmae], [[mount s]])."""
    import difflib

    folded = key.casefold().replace(" ", "")
    if key in ("mount", "catalogue"):  # a catalogue's own tables, exactly as written
        return False
    return folded in _MACHINE_KEYS or bool(difflib.get_close_matches(folded, _MACHINE_KEYS, n=1, cutoff=0.75))


def _document(raw: bytes, path: str) -> dict[str, Any] | None:
    from dgvib.io.loader import parse

    try:
        document, _ = parse(raw, path)
    except InputError:
        return None
    return document


def _valid_catalogue(raw: bytes, path: str) -> bool:
    from dgvib.io.catalogue import loads_catalogue

    try:
        loads_catalogue(raw, file=path)
    except InputError:
        return False
    return True


def _is_template(document: dict[str, Any], raw: bytes, path: str) -> bool:
    """Every ``[[mounts]]`` entry a group without stiffness, and otherwise a valid machine file."""
    mounts = document.get("mounts")
    grouped = (
        isinstance(mounts, list)
        and bool(mounts)
        and all(isinstance(m, dict) and "stiffness" not in m and m.get("group") is not None for m in mounts)
    )
    if not grouped:
        return False
    from dgvib.io.loader import loads

    try:
        loads(raw, file=path)
    except InputError:
        return False  # a typo, not a template: the checker reports it
    return True


#: The loader's limit (dgvib.io.loader.MAX_FILE_BYTES), not imported here: discovery stays light.
_MAX_SCAN = 10 * 1024 * 1024
_CATALOGUE = re.compile(rb"^[ \t]*(?:\[catalogue\]|\[\[mount\]\])[ \t]*(?:#.*)?$", re.M)
