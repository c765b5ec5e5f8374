"""Quantities in machine files: plain numbers in the documented unit, or strings with a unit.

A quantity string is read by a grammar of its own, and nothing in it is evaluated
(pint's parser would evaluate ``"9**9**9 N/m"``, and never finish):

- a number, decimal or exponent notation with an optional sign: ``4.5``, ``-2``, ``2.6e6``;
- then a product or quotient of unit names, each with an optional exponent of at
  most :data:`MAX_EXPONENT` in size, written ``^2``, ``**2``, ``²``, ``³`` or ``⁻¹``
  (decimals too: ``^0.5``), separated by ``*``, ``·``, ``/`` or spaces; ``1/min`` is
  allowed, and one level of parentheses: ``kg/(m*s^2)``. ``/`` divides by the next
  unit or parenthesis only, as in pint (``kN/mm*s`` is kN·s/mm).

The common symbols (mm, kN, t, rpm, Hz, … with SI prefixes) are converted by a
table of their own; other unit names are looked up in pint one name at a time
(``ureg.get_name("lbf")``), pint being imported only then, so files of plain
numbers or common units never pay its import time.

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
    angle : bool
        A plane angle: a unit with radians in it (``deg``, ``rad``), never a bare number
        or ratio (pint would take ``"30"`` as 30 rad).
    """

    unit: str
    label: str
    dims: tuple[int, int, int]
    scale: float = 1.0
    rate: bool = False
    angle: bool = False


KINDS: dict[str, Kind] = {
    "length": Kind("m", "m", (0, 1, 0)),
    "mass": Kind("kg", "kg", (1, 0, 0)),
    "inertia": Kind("kg*m^2", "kg·m²", (1, 2, 0)),
    "inertia_per_length": Kind("kg*m^2/m", "kg·m²/m", (1, 1, 0)),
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
    "angle": Kind("degree", "deg", (0, 0, 0), math.pi / 180.0, angle=True),
    "time": Kind("s", "s", (0, 0, 1)),
    # Ship motions are stated in g: a plain number is in standard gravity, "3 m/s^2" is converted.
    "acceleration": Kind("standard_gravity", "g", (0, 1, -2), 9.80665),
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
# The grammar of a quantity string: a number, then a product or quotient of unit
# names, each with an optional small exponent. Nothing is evaluated: pint is asked
# about single unit names only (pint's own parser evaluates "9**9**9", forever).
_NUMBER_TEXT = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
# A number, then the end, a space or the start of a unit: not "kN/mm" (pint: 1 kN/mm)
# nor "1.2.3" (pint: 1.2 × .3).
_LEADING_NUMBER = re.compile(rf"\s*({_NUMBER_TEXT})(?![\d.eE])")
_SUPERSCRIPTS = "⁰¹²³⁴⁵⁶⁷⁸⁹"
# A unit name: letters (µ, Greek), underscores inside, no digits; "%" and "°" alone.
_NAME = re.compile(rf"°?[^\W\d_{_SUPERSCRIPTS}][^\W\d{_SUPERSCRIPTS}]*+|%|°")
_EXPONENT = re.compile(r"[ \t]*(?:\^|\*\*)[ \t]*([-+]?(?:\d+\.?\d*|\.\d+))")
_SUPERSCRIPT = re.compile(rf"[⁺⁻]?[{_SUPERSCRIPTS}]+")
_OPERATOR = re.compile(r"[ \t]*([*·/])[ \t]*|[ \t]+")
_POWER_OF_NUMBER = re.compile(rf"[ \t]*(?:\^|\*\*)[ \t]*(?:{_NUMBER_TEXT})?")
# The unit 1, as in "720 1/min": not the start of another number or of a power.
_ONE = re.compile(rf"1(?![\d.eE^{_SUPERSCRIPTS}⁺⁻]|[ \t]*\*\*)")
#: Largest unit exponent, written m^4 (an area moment of inertia); kg*m^2 needs 2.
MAX_EXPONENT = 4
_EXAMPLE = 'give a number and a unit, e.g. "4.5 kN/mm"'
#: Names pint knows by another spelling.
_ALIASES = {"%": "percent", "°": "degree", "°C": "degC", "°F": "degF"}


def _parse(text: str) -> tuple[float, tuple[tuple[str, float], ...]]:
    """The number and the (unit name, exponent) factors of ``"<number> <unit>"``; "1" is the unit 1.

    Raises
    ------
    ValueError
        For anything outside the grammar (module docs), with what to write instead.
    """
    number = _LEADING_NUMBER.match(text)
    if not number:
        raise ValueError(f"cannot read {text!r} as a quantity: expected a number, then a unit, e.g. '4.5 kN/mm'")
    pos = number.end()
    power = _POWER_OF_NUMBER.match(text, pos)
    if power and power.group().strip():
        raise ValueError(f"exponent {number.group(1)}{_squeeze(power.group())} is not allowed: {_EXAMPLE}")
    factors: list[tuple[str, float]] = []
    rest = text[pos:].rstrip()
    if rest.strip():
        _units(text, rest, factors)
    return float(number.group(1)), tuple(factors)


def _units(text: str, rest: str, factors: list[tuple[str, float]]) -> None:
    """Append the factors of ``rest``, the unit part of ``text``; at most one level of parentheses."""
    i, depth, sign, group, outer = 0, 0, 1.0, 0, 1.0
    lead = _OPERATOR.match(rest, i)
    if lead:  # "4.5*kN" and "720 /min" as pint reads them
        sign, i = (-1.0 if lead.group(1) == "/" else 1.0), lead.end()
    while True:
        if rest.startswith("(", i):
            if depth:
                raise ValueError(f"cannot read {text!r} as a quantity: parentheses inside parentheses; {_EXAMPLE}")
            depth, group, outer, sign, i = 1, len(factors), sign, 1.0, i + 1
            continue
        i = _factor(text, rest, i, sign, factors)
        if depth and rest.startswith(")", i):
            exponent, i = _exponent(rest, i + 1)
            factors[group:] = [(name, p * exponent * outer) for name, p in factors[group:]]
            if any(abs(p) > MAX_EXPONENT for _, p in factors[group:]):
                raise ValueError(f'unit exponents of at most ±{MAX_EXPONENT} are allowed, e.g. "3 t*m^2"')
            depth = 0
        if i >= len(rest):
            break
        op = _OPERATOR.match(rest, i)
        if not op:
            raise ValueError(f"cannot read {text!r} as a quantity: unexpected {_excerpt(rest[i:])}; {_EXAMPLE}")
        sign, i = (-1.0 if op.group(1) == "/" else 1.0), op.end()
    if depth:
        raise ValueError(f"cannot read {text!r} as a quantity: '(' without ')'; {_EXAMPLE}")


def _factor(text: str, rest: str, i: int, sign: float, factors: list[tuple[str, float]]) -> int:
    """Read one unit name (or the unit 1) at ``i`` with its exponent; the position after it."""
    name = _NAME.match(rest, i)
    if name:
        exponent, end = _exponent(rest, name.end())
        factors.append((name.group(), sign * exponent))
        return end
    if _ONE.match(rest, i):
        factors.append(("1", sign))
        return i + 1
    found = f"at {_excerpt(rest[i:])}" if rest[i:] else "at the end"
    if re.match(r",\d", rest[i:]) and re.search(r"\d$", text[: len(text) - len(rest) + i]):
        # "1,2 t" is 1.2 t in much of Europe: say so rather than "expected a unit"
        hint = "; a decimal comma? write the number with a point, e.g. 1.2"
        raise ValueError(f"cannot read {text!r} as a quantity: expected a unit {found}{hint}")
    raise ValueError(f"cannot read {text!r} as a quantity: expected a unit {found}; {_EXAMPLE}")


def _excerpt(rest: str) -> str:
    return repr(rest if len(rest) <= 12 else rest[:12] + "…")


def _squeeze(found: str) -> str:
    return re.sub(r"\s+", "", found)


def _exponent(rest: str, i: int) -> tuple[float, int]:
    """The exponent written at ``i`` (1 if none) and the position after it; small numbers only."""
    match = _EXPONENT.match(rest, i)
    if match:
        written, end = match.group(1), match.end()
    else:
        sup = _SUPERSCRIPT.match(rest, i)
        if not sup:
            return 1.0, i
        written, end = sup.group().translate(str.maketrans(_SUPERSCRIPTS + "⁺⁻", "0123456789+-")), sup.end()
    value = float(written)
    if abs(value) > MAX_EXPONENT:
        raise ValueError(f'unit exponent {written} is not allowed: at most ±{MAX_EXPONENT}, e.g. "3 t*m^2"')
    again = _POWER_OF_NUMBER.match(rest, end)
    if (again and again.group().strip()) or _SUPERSCRIPT.match(rest, end):
        raise ValueError(f'exponent {_squeeze(rest[i:])} is not allowed: one exponent per unit, e.g. "2 GN*m^2"')
    return value, end


@lru_cache(maxsize=1)
def _registry() -> Any:
    import pint  # lazy: ~0.4 s, only when a unit string is present

    return pint.UnitRegistry()


#: "0.3 g" or "0.3 G" for an acceleration: standard gravity, not the gram (a mass).
_IN_G = re.compile(r"(\s*[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*[gG]\s*")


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
    if kind.dims == (0, 1, -2) and (in_g := _IN_G.fullmatch(text)) is not None:
        return float(in_g.group(1)) * 9.80665 / kind.scale
    value, factors = _parse(text)
    if kind.dims == KINDS["power"].dims and any(name.endswith("VA") for name, _ in factors):
        # pint reads a volt-ampere as a watt; a generator's kVA rating is apparent power
        raise ValueError(
            f"{text.strip()!r} is apparent power (VA); give the rated active power in kW: kVA × cos φ (0.8 for a "
            "generator's rating)"
        )
    fast = _fast_value(value, factors, kind)
    if fast is not None:
        return fast
    return _pint_value(value, factors, text, kind)


def _fast_convert(text: str, kind: Kind) -> float | None:
    """Convert common "<number> <unit>" strings without pint; None when unsure."""
    try:
        value, factors = _parse(text)
    except ValueError:
        return None
    return _fast_value(value, factors, kind)


def _fast_value(value: float, factors: tuple[tuple[str, float], ...], kind: Kind) -> float | None:
    size, dims, angle = 1.0, [0, 0, 0], {"rev": 0, "rad": 0}
    for name, exponent in factors:
        base = _symbol(name)
        if base is None or exponent != int(exponent):
            return None
        power = int(exponent)
        f, d, a = base
        size *= f**power
        for i in range(3):
            dims[i] += d[i] * power
        if a:
            angle[a] += power
    if tuple(dims) != kind.dims:
        return None
    if kind.angle:  # radians once, no revolutions; degrees and the rest go to pint
        return value * size / kind.scale if angle == {"rev": 0, "rad": 1} else None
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
    """Convert with pint's units (looked up by name, one at a time): the authority on every unit."""
    value, factors = _parse(text)
    return _pint_value(value, factors, text, kind)


@lru_cache(maxsize=256)
def _pint_unit(name: str) -> Any:
    """pint's unit of one name ("kN", "inch", "kilonewtons"); pint parses only its own canonical name."""
    ureg = _registry()
    return ureg.Unit(ureg.get_name(_ALIASES.get(name, name)))


def _pint_value(value: float, factors: tuple[tuple[str, float], ...], text: str, kind: Kind) -> float:
    import pint

    ureg = _registry()
    unit = ureg.Unit("")
    for name, exponent in factors:
        if name == "1":
            continue
        try:
            unit = unit * _pint_unit(name) ** (int(exponent) if exponent == int(exponent) else exponent)
        except Exception:  # pint raises UndefinedUnitError, and more for odd names
            raise ValueError(f"cannot read {text!r} as a quantity: unknown unit {name!r}") from None
    try:
        q = ureg.Quantity(value, unit)
    except Exception as exc:  # offset units (°C) do not multiply
        raise ValueError(f"cannot read {text!r} as a quantity ({_first_line(exc)})") from None
    if kind.rate:
        return _convert_rate(q, text, kind)
    if kind.angle:
        return _convert_angle(q, text, kind)
    if kind.unit == "" and q.dimensionless:
        return float(q.to("").magnitude)
    try:
        return float(q.to(kind.unit).magnitude)
    except pint.errors.DimensionalityError:
        raise ValueError(f"{text!r} has dimension {_dimension(q)}; expected a quantity in {kind.label}") from None
    except Exception as exc:  # offset units (°C) and the like
        raise ValueError(f"cannot read {text!r} as a quantity ({_first_line(exc)})") from None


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


def _convert_angle(q: Any, text: str, kind: Kind) -> float:
    """An angle in ``kind.unit``: its unit must be radians once (deg, rad, arcmin…), not a bare ratio."""
    ureg = _registry()
    _, root = ureg.get_root_units(q.units)
    if root != ureg.Unit("radian"):
        raise ValueError(f"{text!r} is not an angle; expected a quantity in {kind.label}, e.g. '30 deg'")
    return float(q.to(kind.unit).magnitude)


def _dimension(q: Any) -> str:
    dim = str(q.dimensionality)
    return "dimensionless" if dim == "dimensionless" else dim


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__
