"""Write changed values back into the user's TOML text, keeping everything else.

``dgvib select --write`` fills in the chosen mounts and ``dgvib calibrate --write``
scales stiffnesses. Re-serialising the whole document would lose the comments,
move tables and explode arrays one number per line; tomlkit edits the parsed
text in place instead, so only the values set change. Numbers are written with
:data:`DIGITS` significant digits (``1.384615e6``, not ``1384615.3846153845``):
:func:`rounded` gives the value the file will hold, so a caller that analyses
the rounded value reports exactly what ``dgvib check`` finds in the written file.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

#: Significant digits of a written number: beyond any catalogue's or measurement's precision.
DIGITS = 7

Path = tuple[str | int, ...]


def rounded(value: float, digits: int = DIGITS) -> float:
    """``value`` to ``digits`` significant digits: the number the written file will hold."""
    return float(f"{value:.{digits}g}") if math.isfinite(value) and value != 0 else float(value)


def number_text(value: float, digits: int = DIGITS) -> str:
    """TOML text of a float with ``digits`` significant digits: ``2.6e6``, ``0.1``, ``1.384615e6``."""
    held = rounded(value, digits)
    # Large and small numbers in exponent form (stiffnesses, E·J): 1.384615e6, not 1384615.0.
    form = "e" if held != 0 and not 1e-3 <= abs(held) < 1e5 else "g"
    text = f"{held:.{digits - 1}e}" if form == "e" else f"{held:.{digits}g}"
    if form == "e":
        mantissa, exponent = text.split("e")
        mantissa = mantissa.rstrip("0").rstrip(".") if "." in mantissa else mantissa
        text = f"{mantissa}e{exponent}"
    if "e" in text:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}e{int(exponent)}"
    elif "." not in text and "inf" not in text and "nan" not in text:
        text += ".0"  # a TOML float, not an integer
    return text


def rewritten(text: str, values: Mapping[Path, Any]) -> str:
    """``text`` with each key path in ``values`` set to its value; comments, order and layout kept.

    A float is written with :func:`number_text`; a list of floats replaces the
    elements of the array in place (its comments and line breaks stay); a new
    key is appended to its table.
    """
    import tomlkit

    document = tomlkit.parse(text)
    for path, value in values.items():
        table: Any = document
        for key in path[:-1]:
            table = table[key]
        last = path[-1]
        current = table[last] if last in table else None  # a tomlkit item (Array, Float …)
        if isinstance(value, (list, tuple)) and isinstance(current, list) and len(current) == len(value):
            for i, v in enumerate(value):
                current[i] = _item(v, current[i])
        elif isinstance(value, (list, tuple)):
            table[last] = [_item(v) for v in value]
        else:
            table[last] = _item(value, current)
    out = str(tomlkit.dumps(document))
    if "\r\n" in text:  # tomlkit writes new lines with \n: keep a CRLF file CRLF throughout
        out = out.replace("\r\n", "\n").replace("\n", "\r\n")
    return out


def _item(value: Any, replaced: Any = None) -> Any:
    """A tomlkit item for ``value``, keeping the comment and spacing of the item it replaces."""
    import tomlkit
    from tomlkit.items import Float, Item, Trivia

    trivia = replaced.trivia if isinstance(replaced, Item) else Trivia()
    if isinstance(value, float):
        return Float(rounded(value), trivia, number_text(value))
    if isinstance(value, str):  # a name from a catalogue: every hidden character escaped in the file
        from tomlkit.items import String, StringType

        from dgvib.inert import toml_basic

        return String(StringType.SLB, value, toml_basic(value)[1:-1], trivia)
    new = tomlkit.item(value)
    if isinstance(replaced, Item):
        new.trivia.comment_ws, new.trivia.comment = trivia.comment_ws, trivia.comment
    return new
