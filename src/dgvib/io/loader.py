"""Read a machine file: bytes -> TOML -> validated :class:`Machine`, or one clear InputError."""

from __future__ import annotations

import difflib
import hashlib
import os
import re
import sys
import tomllib
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from dgvib.errors import InputError
from dgvib.io.locate import Path, key_lines, line_of
from dgvib.io.machine import KeyedError, Machine, Source, toml_type
from dgvib.io.screen import screen

ModelT = TypeVar("ModelT", bound=BaseModel)

#: Files above this size are refused before they are read: a machine file is
#: a few kilobytes, and parsing an accidental multi-gigabyte file would hang CI.
MAX_FILE_BYTES = 10 * 1024 * 1024


def read_bytes(path: str | os.PathLike[str], limit: int = MAX_FILE_BYTES, what: str = "machine file") -> bytes:
    """Read a file, refusing directories, unreadable files and files above ``limit`` bytes with an InputError
    (``what`` the file is, for the messages)."""
    name = os.fspath(path)

    def too_big(size: float) -> InputError:
        message = f"file is {size / 2**20:.1f} MiB; {what}s are limited to {limit // 2**20} MiB"
        return InputError(message, file=name, code="E001")

    try:
        size = os.stat(name).st_size
        if os.path.isdir(name):
            raise InputError(f"is a directory, not a {what}", file=name, code="E001")
        if size > limit:
            raise too_big(size)
        with open(name, "rb") as fh:
            data = fh.read(limit + 1)  # a file that grows, or a device, is cut off here
    except FileNotFoundError:
        raise InputError("no such file", file=name, code="E001") from None
    except PermissionError:
        raise InputError("permission denied: cannot read the file", file=name, code="E001") from None
    except IsADirectoryError:
        raise InputError(f"is a directory, not a {what}", file=name, code="E001") from None
    except OSError as exc:
        raise InputError(f"cannot read the file ({exc.strerror or exc})", file=name, code="E001") from None
    if len(data) > limit:
        raise too_big(len(data))
    return data


def load(path: str | os.PathLike[str]) -> Machine:
    """Read and validate a machine description (TOML, format 1).

    Raises
    ------
    InputError
        Naming the file, the key and the line of the first problem.
    """
    name = os.fspath(path)
    return loads(read_bytes(name), file=name)


def loads(data: bytes | str, file: str = "<string>") -> Machine:
    """Validate a machine description given as TOML bytes or text."""
    raw = data.encode() if isinstance(data, str) else data
    document, text = parse(raw, file)
    return validate_source(document, file=file, raw=raw, text=text)


def validate_source(document: dict[str, Any], *, file: str, raw: bytes, text: str) -> Machine:
    """Validate a document parsed from ``raw`` (see :func:`parse`) and record where it came from.

    For callers that need the TOML document as well as the machine: the
    machine's :attr:`Machine.source` names ``file``, the SHA-256 of ``raw`` and ``text``.
    """
    machine = validate(document, text, file)
    machine.attach_source(Source(file, hashlib.sha256(raw).hexdigest(), text))
    return machine


def parse(raw: bytes, file: str) -> tuple[dict[str, Any], str]:
    """TOML document and text of a file's bytes, or an InputError (E001 / E002).

    The text is screened first (:func:`dgvib.io.screen.screen`): keys of many dotted
    parts and deep nesting are refused before ``tomllib`` would spend quadratic memory.
    """
    text = decode(raw, file)
    screen(text, file)
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        line = _toml_error_line(str(exc))
        message = re.sub(r"\s*\(at line \d+, column \d+\)|\s*\(at end of document\)", "", str(exc))
        raise InputError(f"TOML syntax error: {message}", file=file, line=line, code="E002") from None
    except RecursionError:
        raise InputError("TOML nesting is too deep", file=file, code="E002") from None
    except ValueError:  # not a TOMLDecodeError: an integer of more digits than int() converts
        raise InputError(
            f"TOML syntax error: an integer of more than {sys.get_int_max_str_digits()} digits",
            file=file,
            code="E002",
        ) from None
    return document, text


def decode(raw: bytes, file: str, what: str = "machine description", hint: str = "try `dgvib init`") -> str:
    """UTF-8 text of a file (a BOM is allowed), or an InputError naming ``what`` the file should be."""
    if b"\x00" in raw:
        raise InputError(f"binary file (contains NUL bytes), not a {what}", file=file, code="E001")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise InputError(
            f"not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start}); save the {what} as UTF-8",
            file=file,
            line=line,
            code="E001",
        ) from None
    if not text.strip():
        raise InputError(f"empty file; expected a {what} ({hint})", file=file, line=1, code="E001")
    return text


def validate(document: dict[str, Any], text: str, file: str) -> Machine:
    """Validate a parsed TOML document against :class:`Machine`."""
    return validate_as(Machine, document, text, file)


def validate_as(model: type[ModelT], document: dict[str, Any], text: str, file: str) -> ModelT:
    """Validate a parsed TOML document against any of dgvib's file models."""
    try:
        return model.model_validate(document)
    except ValidationError as exc:
        raise _input_error(exc, text, file, model, document) from None
    except KeyedError as exc:  # raised outside pydantic's wrapping (not expected)
        raise InputError(exc.message, file=file, key=format_key(exc.key)) from None


def format_key(path: Path) -> str:
    """``('mounts', 2, 'stiffness')`` -> ``mounts[2].stiffness``."""
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out


#: Problems reported per file; beyond them, a count.
MAX_PROBLEMS = 50


def _input_error(
    exc: ValidationError,
    text: str,
    file: str,
    model: type[BaseModel],
    document: Any = None,
    *,
    prefix: Path = (),
    code: str | None = None,
) -> InputError:
    """Every problem pydantic found, as one InputError (the first) carrying the others, in file order.

    A machine file's cross-field rules do not run while some key is invalid on its own;
    those that the raw values already decide (names unique, positions on the frame) are
    judged here too, so that one run reports both kinds.
    """
    errors = exc.errors(include_url=False)
    lines = key_lines(text)
    unknown = [e for e in errors if e["type"] == "extra_forbidden"]
    found: list[tuple[Path, str]] = []
    for error in errors:
        if error["type"] == "missing" and _misspelt(error, unknown):
            continue  # a misspelt key shows up twice: as unknown (with the "did you mean") and as missing
        found.extend(_problems(error, model))
    raw_problems = getattr(model, "raw_problems", None)  # the model's own rules, judged on raw values
    if raw_problems is not None and isinstance(document, dict):
        keys = {format_key(path) for path, _ in found}
        misspelt = {tuple(u["loc"][:-1]) for u in unknown}  # "missing" there is the unknown key, misspelt
        found.extend(
            (path, message)
            for path, message in raw_problems(document)
            if format_key(path) not in keys and not ("missing" in message and tuple(path[:-1]) in misspelt)
        )
    problems = [
        InputError(
            message,
            file=file,
            key=format_key((*prefix, *path)) or None,
            line=line_of(lines, (*prefix, *path)),
            code=code,
        )
        for path, message in found
    ]
    # The unknown key first (the likely cause), then the rest in the order of the file.
    problems.sort(key=lambda p: (0 if "unknown key" in p.message else 1, p.line or 0))
    first, rest = problems[0], problems[1:]
    if len(rest) >= MAX_PROBLEMS:
        hidden = len(rest) - (MAX_PROBLEMS - 1)
        rest = [*rest[: MAX_PROBLEMS - 1], InputError(f"and {hidden} more problems", file=file, code=code)]
    return InputError(first.message, file=file, key=first.key, line=first.line, code=code, others=tuple(rest))


def _misspelt(missing: Any, unknown: list[Any]) -> bool:
    """True when a missing key has an unknown sibling: the same key, misspelt."""
    parent = tuple(missing["loc"][:-1])
    return any(tuple(u["loc"][:-1]) == parent for u in unknown)


def _problems(error: Any, model: type[BaseModel]) -> list[tuple[Path, str]]:
    """Key path and message of each problem in one pydantic error, in the words of a machine file
    (a cross-field error of a model carries every problem its rules found)."""
    path: Path = tuple(p for p in error["loc"] if isinstance(p, (str, int)))
    ctx = error.get("ctx") or {}
    if error["type"] == "value_error" and isinstance(ctx.get("error"), KeyedError):
        keyed: KeyedError = ctx["error"]
        return [((*path, *k.key), k.message) for k in (keyed, *keyed.others)]
    if error["type"] == "extra_forbidden":
        return [(path, _unknown_key(model, path))]
    return [(path, _message(error))]


_TYPE_ERRORS = ("string_type", "int_type", "float_type", "bool_type")
_EXPECTED = {
    "model_type": "a table",
    "model_attributes_type": "a table",
    "dict_type": "a table",
    "list_type": "an array",
}


def _message(error: Any) -> str:
    """pydantic's message for one error in the words of a machine file (expected what, got what)."""
    kind, value = error["type"], error.get("input")
    if kind == "missing":
        return "required key is missing"
    if kind in _EXPECTED:
        return f"expected {_EXPECTED[kind]}, got {_describe(value)}"
    if kind in _TYPE_ERRORS:
        return f"{error['msg'].replace('Input should be', 'expected')}, got {_describe(value)}"
    if kind == "dgvib":
        return str(error["msg"])
    if kind == "date_type":
        got = f"a date-time {value.isoformat()}" if hasattr(value, "isoformat") else _describe(value)
        return f"expected a TOML date such as 2027-06-30 (unquoted, no time of day), got {got}"
    message = str(error["msg"]).replace("Input should be", "must be")
    if kind in ("too_short", "too_long") and isinstance(value, (list, str)):
        bound = (error.get("ctx") or {}).get("max_length" if kind == "too_long" else "min_length")
        what = "entries" if isinstance(value, list) else "characters"
        if bound is not None:
            return f"has {len(value)} {what}; at {'most' if kind == 'too_long' else 'least'} {bound} allowed"
        return message + f" (it has {len(value)})"
    if not isinstance(value, (dict, list)):
        return message + f", got {_short(value)}"
    return message


#: Characters of a rejected value a message repeats; a longer one is cut, with its length.
SHOWN_VALUE = 60


def _short(value: Any) -> str:
    """``repr(value)``, cut to :data:`SHOWN_VALUE` characters (a 9 MB name must not become a 9 MB message)."""
    text = repr(value)
    if len(text) <= SHOWN_VALUE:
        return text
    size = f"{len(value)} characters" if isinstance(value, str) else f"{len(text)} characters written"
    return f"{text[: SHOWN_VALUE - 1]}… ({size})"


def _unknown_key(root: type[BaseModel], path: Path) -> str:
    key = str(path[-1])
    allowed = _fields_at(root, path[:-1])
    lowered = {a.lower(): a for a in allowed}
    hint = [lowered[h] for h in difflib.get_close_matches(key.lower(), list(lowered), n=1, cutoff=0.6)]
    suggestion = (
        f" (did you mean '{hint[0]}'?)" if hint else f"; allowed here: {', '.join(sorted(allowed))}" if allowed else ""
    )
    return f"unknown key '{key}'{suggestion}"


def _fields_at(root: type[BaseModel], path: Path) -> list[str]:
    """Keys allowed in the table at ``path`` of a file validated by ``root``."""
    model: Any = root
    for part in path:
        if isinstance(part, int):
            continue
        field = model.model_fields.get(part)
        if field is None:
            return []
        model = _model_in(field.annotation)
        if model is None:
            return []
    return list(model.model_fields)


def _model_in(annotation: Any) -> type[BaseModel] | None:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in getattr(annotation, "__args__", ()):
        found = _model_in(arg)
        if found is not None:
            return found
    return None


def _describe(value: Any) -> str:
    kind = toml_type(value)
    if isinstance(value, (dict, list)):
        return kind
    return f"{kind} {_short(value)}"


def _toml_error_line(message: str) -> int | None:
    match = re.search(r"at line (\d+)", message)
    return int(match.group(1)) if match else None
