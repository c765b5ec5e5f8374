"""Quantities in machine files: plain numbers in the documented unit, or strings with a unit.

``"4.5 kN/mm"`` is converted with pint, which is imported only when a string is
met, so files of plain numbers never pay its import time.

Shaft speeds and frequencies need care: pint takes a revolution as 2π rad, so
``Quantity("12 Hz").to("rpm")`` is 114.6. Here a rate with an angle in it
(rpm, rad/s) is turned into cycles by dividing by 2π, and a plain rate (Hz,
1/s, 1/min) is taken as cycles already: ``"12 Hz"`` is 720 rpm.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

__all__ = ["Kind", "KINDS", "convert"]

#: Longest unit string accepted; "4.5 kN/mm" needs a dozen characters.
MAX_QUANTITY_LENGTH = 64


@dataclass(frozen=True)
class Kind:
    """A physical quantity as a machine file states it.

    Attributes
    ----------
    unit : str
        The unit a plain number is in (pint syntax).
    label : str
        How the README and messages write that unit.
    dims : tuple of int
        Exponents of (mass, length, time).
    scale : float
        Size of ``unit`` in SI (cycles per second for rates).
    rate : bool
        A cycles-per-time quantity (shaft speed, frequency); see module docs.
    """

    unit: str
    label: str
    dims: tuple[int, int, int]
    scale: float = 1.0
    rate: bool = False


KINDS: dict[str, Kind] = {
    "length": Kind("m", "m", (0, 1, 0)),
    "mass": Kind("kg", "kg", (1, 0, 0)),
    "inertia": Kind("kg*m^2", "kg·m²", (1, 2, 0)),
    "mass_per_length": Kind("kg/m", "kg/m", (1, -1, 0)),
    "bending_stiffness": Kind("N*m^2", "N·m²", (1, 3, -2)),
    "stiffness": Kind("N/m", "N/m", (1, 0, -2)),
    "force": Kind("N", "N", (1, 1, -2)),
    "moment": Kind("N*m", "N·m", (1, 2, -2)),
    "power": Kind("kW", "kW", (1, 2, -3), 1e3),
    "unbalance": Kind("kg*m", "kg·m", (1, 1, 0)),
    "balance_grade": Kind("mm/s", "mm/s", (0, 1, -1), 1e-3),
    "speed": Kind("rpm", "rpm", (0, 0, -1), 1.0 / 60.0, rate=True),
    "frequency": Kind("Hz", "Hz", (0, 0, -1), rate=True),
    "dimensionless": Kind("", "–", (0, 0, 0)),
}

# Fast path for the everyday units, so that a file with "4.5 kN/mm" does not pay
# pint's start-up (~0.5 s). Anything it does not know goes to pint, which stays
# the authority: tests/test_units_table.py checks every symbol against pint, and
# tests/test_quantities.py whole strings.
# symbol: (size in SI, (mass, length, time) exponents, angle: "", "rev" or "rad")
_BASES: dict[str, tuple[float, tuple[int, int, int], str]] = {
    "m": (1.0, (0, 1, 0), ""),
    "g": (1e-3, (1, 0, 0), ""),
    "t": (1e3, (1, 0, 0), ""),
    "s": (1.0, (0, 0, 1), ""),
    "min": (60.0, (0, 0, 1), ""),
    "h": (3600.0, (0, 0, 1), ""),
    "N": (1.0, (1, 1, -2), ""),
    "W": (1.0, (1, 2, -3), ""),
    "Hz": (1.0, (0, 0, -1), ""),
    "rpm": (1.0 / 60.0, (0, 0, -1), "rev"),
    "rps": (1.0, (0, 0, -1), "rev"),
    "rad": (1.0, (0, 0, 0), "rad"),
}
_PREFIXED = ("m", "g", "t", "s", "N", "Hz", "W")
_PREFIXES = {"G": 1e9, "M": 1e6, "k": 1e3, "c": 1e-2, "m": 1e-3, "µ": 1e-6, "u": 1e-6, "n": 1e-9}
# Prefix + symbol spellings that pint reads as another unit: they go to pint, which
# converts them as it reads them (5 ct = 1 g) or rejects the dimension (5 kt, a speed).
_PINT_READS_OTHERWISE = {"ct": "carat", "kt": "knot"}
#: Every symbol the fast path accepts; tests/test_units_table.py checks each against pint.
_SYMBOLS: dict[str, tuple[float, tuple[int, int, int], str]] = {
    **{
        prefix + name: (size * scale, dims, angle)
        for prefix, scale in _PREFIXES.items()
        for name, (size, dims, angle) in _BASES.items()
        if name in _PREFIXED and prefix + name not in _PINT_READS_OTHERWISE
    },
    **_BASES,
}
_NUMBER = re.compile(r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")
# A number, then the end, a space or the start of a unit: not "kN/mm" (pint: 1 kN/mm)
# nor "1.2.3" (pint: 1.2 × .3).
_LEADING_NUMBER = re.compile(r"\s*[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?(?![\d.eE])")
_FACTOR = re.compile(r"\s*([*/·]?)\s*([A-Za-zµ]+)(?:\s*(?:\^|\*\*)\s*([-+]?\d))?")


@lru_cache(maxsize=1)
def _registry() -> Any:
    import pint  # lazy: ~0.4 s, only when a unit string is present

    return pint.UnitRegistry()


def convert(text: str, kind: Kind) -> float:
    """Convert ``"<number> <unit>"`` to a float in ``kind.unit``.

    Raises
    ------
    ValueError
        For text that is not a quantity, or of the wrong dimension.
    """
    if not text.strip():
        raise ValueError("empty string; expected a number or a quantity such as '2500 mm'")
    if len(text) > MAX_QUANTITY_LENGTH:
        raise ValueError(f"quantity string longer than {MAX_QUANTITY_LENGTH} characters")
    if not _LEADING_NUMBER.match(text):
        raise ValueError(f"cannot read {text!r} as a quantity: expected a number, then a unit, e.g. '4.5 kN/mm'")
    fast = _fast_convert(text, kind)
    if fast is not None:
        return fast
    return _pint_convert(text, kind)


def _fast_convert(text: str, kind: Kind) -> float | None:
    """Convert common "<number> <unit>" strings without pint; None when unsure."""
    match = _NUMBER.fullmatch(text)
    if not match:
        return None
    value = float(match.group(1))
    rest = match.group(2)
    size, dims, angle = 1.0, [0, 0, 0], {"rev": 0, "rad": 0}
    pos = 0
    while pos < len(rest):
        factor = _FACTOR.match(rest, pos)
        if not factor or (pos == 0 and factor.group(1) in "*/·" and factor.group(1)):
            return None
        base = _symbol(factor.group(2))
        if base is None:
            return None
        power = int(factor.group(3) or 1) * (-1 if factor.group(1) == "/" else 1)
        f, d, a = base
        size *= f**power
        for i in range(3):
            dims[i] += d[i] * power
        if a:
            angle[a] += power
        pos = factor.end()
    if tuple(dims) != kind.dims:
        return None
    if kind.rate:
        if angle["rev"] + angle["rad"] > 1 or min(angle.values()) < 0:
            return None
        if angle["rad"]:
            size /= 2.0 * math.pi
    elif any(angle.values()):
        return None
    return value * size / kind.scale


def _symbol(name: str) -> tuple[float, tuple[int, int, int], str] | None:
    """Size in SI, (mass, length, time) exponents and angle of a fast-path symbol; None for pint."""
    return _SYMBOLS.get(name)


def _pint_convert(text: str, kind: Kind) -> float:
    import pint

    ureg = _registry()
    try:
        q = ureg.Quantity(text.strip())
    except Exception as exc:  # pint's parser raises anything from KeyError to AssertionError
        raise ValueError(f"cannot read {text!r} as a quantity ({_first_line(exc)})") from None
    if not isinstance(q.magnitude, (int, float)) or isinstance(q.magnitude, bool):
        raise ValueError(f"cannot read {text!r} as a quantity")
    if kind.rate:
        return _convert_rate(q, text, kind)
    if kind.unit == "" and q.dimensionless:
        return float(q.to("").magnitude)
    try:
        return float(q.to(kind.unit).magnitude)
    except pint.errors.DimensionalityError:
        raise ValueError(f"{text!r} has dimension {_dimension(q)}; expected a quantity in {kind.label}") from None


def _convert_rate(q: Any, text: str, kind: Kind) -> float:
    """Cycles per second of a rate, counting 'Hz' as cycles and 'rpm' as revolutions."""
    ureg = _registry()
    if q.dimensionality != ureg.Quantity("1/s").dimensionality:
        raise ValueError(f"{text!r} has dimension {_dimension(q)}; expected a rate in {kind.label}")
    _, root = ureg.get_root_units(q.units)
    per_second = float(q.to("1/s").magnitude)
    if "radian" in str(root):
        per_second /= 2.0 * math.pi
    return per_second * 60.0 if kind.unit == "rpm" else per_second


def _dimension(q: Any) -> str:
    dim = str(q.dimensionality)
    return "dimensionless" if dim == "dimensionless" else dim


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__
