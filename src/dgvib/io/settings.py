"""Project settings: default criteria and rule selection for a tree of machine files.

Discovery is ruff's: the closest ``dgvib.toml``, or ``pyproject.toml`` with a
``[tool.dgvib]`` table, in the machine file's folder or above it applies, and
only that one (no merging of several files). ``--config FILE`` names one for
every file; ``--isolated`` ignores them all. A machine file's own
``[criteria]`` keys override the project's, which override the built-in defaults.
"""

from __future__ import annotations

import difflib
import os
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, StrictBool, ValidationError

from dgvib.errors import InputError
from dgvib.io.locate import key_lines, line_of
from dgvib.io.machine import Criteria, Machine
from dgvib.io.screen import screen
from dgvib.physics.criteria import RULES_BY_CODE, WARNINGS_BY_CODE


class _Table(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class SettingsCriteria(_Table):
    """``[criteria]`` of a settings file: like a machine file's, every key optional."""

    separation: float | None = Field(default=None, gt=0, lt=1, allow_inf_nan=False)
    isolation_ratio: float | None = Field(default=None, gt=0, le=100, allow_inf_nan=False)


class SettingsFile(_Table):
    """A ``dgvib.toml`` (or ``[tool.dgvib]``)."""

    criteria: SettingsCriteria = Field(default_factory=SettingsCriteria)
    select: list[str] = Field(default_factory=list, description="Check code prefixes to run (all when empty)")
    ignore: list[str] = Field(default_factory=list, description="Check code prefixes to skip")
    exclude: list[str] = Field(
        default_factory=list,
        description="Gitignore patterns skipped in directory searches, relative to this settings file's folder",
    )
    strict: StrictBool = Field(default=False, description="Plausibility warnings (W1xx) fail the run, as --strict")


def empty_selection(select: Sequence[str], ignore: Sequence[str]) -> str | None:
    """Why ``select`` minus ``ignore`` leaves no check (S, I, M code), or None.

    ``--select S205 --ignore S205`` would turn the gate into "all 0 checks pass", and
    ``--select W`` (or ``ignore = ["S", "I", "M"]`` in a pull request's dgvib.toml) into
    a gate that only warns.
    """
    wanted = tuple(v.strip().upper() for v in select)
    dropped = tuple(v.strip().upper() for v in ignore)

    def left(codes: Sequence[str]) -> list[str]:
        return [c for c in codes if (not wanted or c.startswith(wanted)) and not (dropped and c.startswith(dropped))]

    chosen = f"--select {','.join(select) or '(all)'}" + (f" with --ignore {','.join(ignore)}" if ignore else "")
    if not left(list(RULES_BY_CODE)):
        # Warnings alone never fail a run that is not strict: such a gate passes every design.
        extra = " (only warnings)" if left(list(WARNINGS_BY_CODE)) else ""
        return f"{chosen} leaves no check{extra}: a gate that judges nothing passes every design"
    return None


def unknown_selector(selectors: Sequence[str]) -> str | None:
    """Why one of ``selectors`` (check codes or prefixes, as --select/--ignore take them) selects nothing, or None.

    A selector that matches no check would turn a gate off without a word: an
    empty one, or a typo such as ``S9``, is refused, with the closest code.
    """
    codes = sorted([*RULES_BY_CODE, *WARNINGS_BY_CODE])
    prefixes = sorted({c[:k] for c in codes for k in range(1, len(c) + 1)})
    for selector in selectors:
        wanted = selector.strip().upper()
        if wanted and any(code.startswith(wanted) for code in codes):
            continue
        hint = difflib.get_close_matches(wanted, prefixes, n=1, cutoff=0.5)
        did_you_mean = f" (did you mean {hint[0]!r}?)" if hint else ""
        return f"{selector!r} matches no check or warning code{did_you_mean}; codes are {', '.join(codes)}"
    return None


@dataclass(frozen=True)
class Settings:
    """The settings that apply to a machine file, and where they came from."""

    source: str | None = None
    criteria: dict[str, float] = field(default_factory=dict)
    select: tuple[str, ...] = ()
    ignore: tuple[str, ...] = ()
    exclude: tuple[str, ...] = ()
    strict: bool = False


DEFAULTS = Settings()

#: Largest pyproject.toml read to look for a [tool.dgvib] table (a settings file is a few hundred bytes).
MAX_SETTINGS_BYTES = 10 * 1024 * 1024


def read_settings(path: str) -> Settings:
    """Read a ``dgvib.toml`` or a ``pyproject.toml`` (its ``[tool.dgvib]``)."""
    try:
        with open(path, "rb") as fh:
            raw = fh.read(MAX_SETTINGS_BYTES + 1)
    except OSError as exc:
        raise InputError(f"cannot read settings ({exc.strerror or exc})", file=path, code="E005") from None
    if len(raw) > MAX_SETTINGS_BYTES:
        raise InputError(f"settings file over {MAX_SETTINGS_BYTES // 2**20} MiB", file=path, code="E005")
    return parse_settings(raw, path)


def parse_settings(raw: bytes, path: str) -> Settings:
    """The settings in a ``dgvib.toml`` or ``pyproject.toml``'s bytes; ``path`` names the file (and its kind)."""
    try:
        text = raw.decode("utf-8-sig")
        screen(text, path, code="E005")  # constructs whose parsing cost grows faster than the text
        document = tomllib.loads(text)
    except (tomllib.TOMLDecodeError, UnicodeDecodeError, ValueError) as exc:
        raise InputError(f"TOML syntax error in settings: {exc}", file=path, code="E005") from None
    table: Any = document
    prefix = ""
    if os.path.basename(path) == "pyproject.toml":
        table = document.get("tool", {}).get("dgvib", {})
        prefix = "tool.dgvib."
    try:
        parsed = SettingsFile.model_validate(table)
    except ValidationError as exc:
        from dgvib.io.loader import _input_error

        at = ("tool", "dgvib") if prefix else ()
        raise _input_error(exc, text, path, SettingsFile, table, prefix=at, code="E005") from None
    lines = key_lines(text)
    for key in ("select", "ignore"):
        problem = unknown_selector(getattr(parsed, key))
        if problem is not None:
            raise InputError(problem, file=path, key=prefix + key, line=_line(lines, prefix, key), code="E005")
    select, ignore = _codes(parsed.select), _codes(parsed.ignore)
    problem = empty_selection(select, ignore)
    if problem is not None:
        line = _line(lines, prefix, "select" if parsed.select else "ignore")
        raise InputError(problem.replace("--", ""), file=path, key=prefix + "select", line=line, code="E005")
    return Settings(
        source=path,
        criteria={k: v for k, v in parsed.criteria.model_dump().items() if v is not None},
        select=select,
        ignore=ignore,
        exclude=tuple(parsed.exclude),
        strict=parsed.strict,
    )


def _codes(values: Sequence[str]) -> tuple[str, ...]:
    """Selectors as the command line reads them: case and surrounding blanks do not matter."""
    return tuple(v.strip().upper() for v in values)


def _line(lines: dict[tuple[str | int, ...], int], prefix: str, key: str) -> int | None:
    return line_of(lines, (*(("tool", "dgvib") if prefix else ()), key))


@lru_cache(maxsize=1024)
def _settings_in(folder: str) -> Settings | None:
    """The settings file in ``folder`` itself, or None."""
    own = os.path.join(folder, "dgvib.toml")
    if os.path.isfile(own):
        _refuse_link_out(own)
        return read_settings(own)
    pyproject = os.path.join(folder, "pyproject.toml")
    if os.path.isfile(pyproject):
        _refuse_link_out(pyproject)
        try:
            with open(pyproject, "rb") as fh:
                text = fh.read(MAX_SETTINGS_BYTES + 1).decode("utf-8-sig")
            screen(text, pyproject)
            has_table = len(text) <= MAX_SETTINGS_BYTES and "dgvib" in tomllib.loads(text).get("tool", {})
        except (OSError, tomllib.TOMLDecodeError, UnicodeDecodeError, ValueError, InputError):
            has_table = False  # someone else's broken pyproject is not ours to judge
        if has_table:
            return read_settings(pyproject)
    return None


def _refuse_link_out(path: str) -> None:
    """E005 for a settings file that is a symbolic link to a file outside its repository (the top of
    its git work tree, or its own folder outside one): a pull request could point it at any file on
    the runner and have its keys and values echoed, or settings from outside applied."""
    if not os.path.islink(path):
        return
    folder = os.path.dirname(os.path.abspath(path))
    top = folder
    while not _is_work_tree_top(top):
        parent = os.path.dirname(top)
        if parent == top:
            top = folder  # not in a work tree: the link may point within its own folder only
            break
        top = parent
    target = os.path.realpath(path)
    if os.path.commonpath([os.path.realpath(top), target]) != os.path.realpath(top):
        raise InputError(
            "is a symbolic link to a file outside the repository; not read (name a settings file with --config)",
            file=path,
            code="E005",
        )


def discover(machine_file: str) -> Settings:
    """Settings for ``machine_file``: the closest settings file at or above its folder, up to the
    top of its git work tree (the folder holding ``.git``).

    A settings file above the repository is not the repository's: a pull request cannot
    place one there, but a CI runner's home or workspace can hold anything.
    """
    folder = os.path.dirname(os.path.abspath(machine_file))
    while True:
        found = _settings_in(folder)
        if found is not None:
            return found
        parent = os.path.dirname(folder)
        if parent == folder or _is_work_tree_top(folder):
            return DEFAULTS
        folder = parent


@lru_cache(maxsize=1024)
def _is_work_tree_top(folder: str) -> bool:
    return os.path.exists(os.path.join(folder, ".git"))


def apply_criteria(machine: Machine, settings: Settings) -> Machine:
    """The machine with project criteria filled in where its own file is silent."""
    if not settings.criteria:
        return machine
    given = machine.criteria.model_fields_set
    merged = {**settings.criteria, **{k: getattr(machine.criteria, k) for k in given}}
    return machine.model_copy(update={"criteria": Criteria(**merged)})


def describe(machine_file: str, settings: Settings, machine: Machine | None) -> list[str]:
    """Lines for ``--show-settings``: each setting, its value and where it comes from."""
    lines = [f"machine file: {machine_file}", f"settings file: {settings.source or '(none: built-in defaults)'}"]
    given = machine.criteria.model_fields_set if machine is not None else set()
    for name, f in Criteria.model_fields.items():
        if name in given and machine is not None:
            value, origin = getattr(machine.criteria, name), "machine file"
        elif name in settings.criteria:
            value, origin = settings.criteria[name], settings.source or ""
        else:
            value, origin = f.default, "built-in default"
        lines.append(f"criteria.{name} = {value:g}   ({origin})")
    lines.append(f"select = {list(settings.select)}")
    lines.append(f"ignore = {list(settings.ignore)}")
    lines.append(f"strict = {'true' if settings.strict else 'false'}")
    lines.append(f"exclude = {list(settings.exclude)}")
    return lines
