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
    rate : bool
        A cycles-per-time quantity (shaft speed, frequency); see module docs.
    """

    unit: str
    label: str
    rate: bool = False


KINDS: dict[str, Kind] = {
    "length": Kind("m", "m"),
    "mass": Kind("kg", "kg"),
    "inertia": Kind("kg*m^2", "kg·m²"),
    "mass_per_length": Kind("kg/m", "kg/m"),
    "bending_stiffness": Kind("N*m^2", "N·m²"),
    "stiffness": Kind("N/m", "N/m"),
    "unbalance": Kind("kg*m", "kg·m"),
    "balance_grade": Kind("mm/s", "mm/s"),
    "speed": Kind("rpm", "rpm", rate=True),
    "frequency": Kind("Hz", "Hz", rate=True),
    "dimensionless": Kind("", "–"),
}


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
    import pint

    if not text.strip():
        raise ValueError("empty string; expected a number or a quantity such as '2500 mm'")
    if len(text) > MAX_QUANTITY_LENGTH:
        raise ValueError(f"quantity string longer than {MAX_QUANTITY_LENGTH} characters")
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
        raise ValueError(
            f"{text!r} has dimension {_dimension(q)}; expected a quantity in {kind.label}"
        ) from None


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
