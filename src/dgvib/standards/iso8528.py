"""ISO 8528-9 vibration limits for generating sets, and the evaluation against them.

The limit table is data: rows by speed band and rated power, each with the engine
column and the generator value 1 / value 2 columns for overall r.m.s. displacement
[mm], velocity [mm/s] and acceleration [m/s²]. "–" cells are ``None``.

Band ends
---------
Speed bands follow the table's text; the unwritten ends are read so the bands tile
the axis without gaps or overlaps:

* "2000–3600":        2000 ≤ n ≤ 3600
* "1300 ≤ n < 2000":  1300 ≤ n < 2000
* "720 < n < 1300":   720 < n < 1300
* "≤ 720":            n ≤ 720  (720 r/min is in this band, 750 r/min is not [2]_)

Power bands: every range "a–b" is read as a < P ≤ b, consistent with the adjacent
"> 40" / "≤ 40" pair of the 2000–3600 band (upper end inclusive, lower end exclusive):

* "> 40":      P > 40         "≤ 40":       P ≤ 40
* "> 200":     P > 200        "100–200":    100 < P ≤ 200     "40–100":  40 < P ≤ 100
* "> 1000":    P > 1000       "200–1000":   200 < P ≤ 1000

Power is rated power at cos φ = 0.8 [1]_. Combinations the reproduction has no row
for (e.g. ≤ 720 r/min at or below 1000 kW, 1300–2000 r/min at or below 40 kW, above
3600 r/min) give ``None``: "no ISO 8528-9 row", never a guess.

The engine cells of the "720 < n < 1300, > 1000 kW" row are blank in the
reproduction (probably a lost merged cell; likely 0.72 mm / 45 mm/s / 28 m/s² as in
the other rows). They are kept ``None`` and the row is marked ``uncertain`` [2]_.

Evaluation (value 1 and value 2 are read as inclusive maxima): value ≤ value 1 is
"acceptable" (no damage expected), value 1 < value ≤ value 2 is "assess" (structure
and components may need assessment), value > value 2 is "fail" (special designs
needed) [1]_. A value exactly at a limit meets that limit.

References
----------
.. [1] ISO 8528-9, as reproduced in Lloyd's Register, *Ship Vibration and Noise
   Guidance Notes*, ch. 7, Table 7.5.1 (docs/standards.md §1.1).
.. [2] docs/standards.md §1.2–§1.3, notes on the blank engine cells and on 720 r/min.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

Verdict = Literal["acceptable", "assess", "fail", "not given"]

#: What a report says where the table has no row for a speed and power.
NO_ROW = "no ISO 8528-9 row"


@dataclass(frozen=True)
class Interval:
    """A band ``lo < x < hi`` with each end open or closed; ``None`` is unbounded."""

    lo: float | None
    hi: float | None
    lo_closed: bool
    hi_closed: bool

    def contains(self, x: float) -> bool:
        """Whether ``x`` lies in the band."""
        if self.lo is not None and (x < self.lo or (x == self.lo and not self.lo_closed)):
            return False
        if self.hi is not None and (x > self.hi or (x == self.hi and not self.hi_closed)):
            return False
        return True


@dataclass(frozen=True)
class Limits:
    """One quantity's limits: engine column, generator value 1 and value 2. ``None`` = "–"."""

    engine: float | None
    value1: float | None
    value2: float | None


@dataclass(frozen=True)
class Row:
    """One row of the ISO 8528-9 table [1]_.

    Attributes
    ----------
    speed_band, power_band : str
        The bands as written in the table.
    speed, power : Interval
        The bands as intervals of speed [r/min] and rated power [kW].
    displacement : Limits
        Overall r.m.s. displacement limits. [mm]
    velocity : Limits
        Overall r.m.s. velocity limits. [mm/s]
    acceleration : Limits
        Overall r.m.s. acceleration limits. [m/s²]
    by_agreement : bool
        The table marks the generator values "(by agreement)".
    uncertain : bool
        The reproduction is incomplete for this row (see ``note``).
    note : str
        Why the row is uncertain, or empty.
    """

    speed_band: str
    power_band: str
    speed: Interval
    power: Interval
    displacement: Limits
    velocity: Limits
    acceleration: Limits
    by_agreement: bool = False
    uncertain: bool = False
    note: str = ""


_S_2000_3600 = Interval(2000.0, 3600.0, True, True)
_S_1300_2000 = Interval(1300.0, 2000.0, True, False)
_S_720_1300 = Interval(720.0, 1300.0, False, False)
_S_LE_720 = Interval(None, 720.0, False, True)


def _above(p: float) -> Interval:
    return Interval(p, None, False, False)


def _range(lo: float | None, hi: float) -> Interval:
    return Interval(lo, hi, False, True)


_UNCERTAIN_NOTE = (
    "engine cells blank in the reproduction (probably a lost merged cell; likely "
    "0.72 mm / 45 mm/s / 28 m/s² as in the other rows): engine limits not given"
)

#: The table as reproduced in [1]_; displacement [mm], velocity [mm/s], acceleration [m/s²].
ISO8528_TABLE: tuple[Row, ...] = (
    Row(
        "2000–3600",
        "> 40",
        _S_2000_3600,
        _above(40.0),
        Limits(None, 0.64, 0.8),
        Limits(None, 40.0, 50.0),
        Limits(None, 25.0, 31.0),
        by_agreement=True,
    ),
    Row(
        "2000–3600",
        "≤ 40",
        _S_2000_3600,
        _range(None, 40.0),
        Limits(None, 0.8, 0.95),
        Limits(None, 50.0, 60.0),
        Limits(None, 31.0, 38.0),
    ),
    Row(
        "1300 ≤ n < 2000",
        "> 200",
        _S_1300_2000,
        _above(200.0),
        Limits(0.72, 0.32, 0.45),
        Limits(45.0, 20.0, 28.0),
        Limits(28.0, 13.0, 18.0),
    ),
    Row(
        "1300 ≤ n < 2000",
        "100–200",
        _S_1300_2000,
        _range(100.0, 200.0),
        Limits(0.72, 0.4, 0.48),
        Limits(45.0, 25.0, 30.0),
        Limits(28.0, 16.0, 19.0),
    ),
    Row(
        "1300 ≤ n < 2000",
        "40–100",
        _S_1300_2000,
        _range(40.0, 100.0),
        Limits(None, 0.4, 0.48),
        Limits(None, 25.0, 30.0),
        Limits(None, 16.0, 19.0),
    ),
    Row(
        "720 < n < 1300",
        "> 1000",
        _S_720_1300,
        _above(1000.0),
        Limits(None, 0.29, 0.35),
        Limits(None, 18.0, 22.0),
        Limits(None, 11.0, 14.0),
        uncertain=True,
        note=_UNCERTAIN_NOTE,
    ),
    Row(
        "720 < n < 1300",
        "200–1000",
        _S_720_1300,
        _range(200.0, 1000.0),
        Limits(0.72, 0.32, 0.39),
        Limits(45.0, 20.0, 24.0),
        Limits(28.0, 13.0, 15.0),
    ),
    Row(
        "≤ 720",
        "> 1000",
        _S_LE_720,
        _above(1000.0),
        Limits(0.72, 0.24, 0.32),
        Limits(45.0, 15.0, 20.0),
        Limits(28.0, 9.5, 13.0),
    ),
)


def _positive_finite(name: str, x: float) -> float:
    x = float(x)
    if not math.isfinite(x) or x <= 0.0:
        raise ValueError(f"{name} must be a positive finite number, got {x!r}")
    return x


def limit_row(speed_rpm: float, power_kw: float) -> Row | None:
    """The ISO 8528-9 row for a rated speed and rated power, or ``None`` [1]_.

    Parameters
    ----------
    speed_rpm : float
        Rated speed. [r/min]
    power_kw : float
        Rated power (at cos φ = 0.8). [kW]

    Returns
    -------
    Row or None
        ``None`` where the reproduction has no row ("no ISO 8528-9 row", :data:`NO_ROW`).

    Raises
    ------
    ValueError
        If speed or power is not a positive finite number.
    """
    n = _positive_finite("speed_rpm", speed_rpm)
    p = _positive_finite("power_kw", power_kw)
    for row in ISO8528_TABLE:
        if row.speed.contains(n) and row.power.contains(p):
            return row
    return None


def _omega(frequency_hz: ArrayLike) -> NDArray[np.float64]:
    return 2.0 * np.pi * np.asarray(frequency_hz, dtype=float)


def velocity_from_displacement(displacement: ArrayLike, frequency_hz: ArrayLike) -> NDArray[np.float64]:
    """Harmonic velocity amplitude v = ω·d (d in L → v in L/s). [L/s]"""
    return _omega(frequency_hz) * np.asarray(displacement, dtype=float)


def acceleration_from_displacement(displacement: ArrayLike, frequency_hz: ArrayLike) -> NDArray[np.float64]:
    """Harmonic acceleration amplitude a = ω²·d (d in L → a in L/s²). [L/s²]"""
    return _omega(frequency_hz) ** 2 * np.asarray(displacement, dtype=float)


def acceleration_from_velocity(velocity: ArrayLike, frequency_hz: ArrayLike) -> NDArray[np.float64]:
    """Harmonic acceleration amplitude a = ω·v (v in L/s → a in L/s²). [L/s²]"""
    return _omega(frequency_hz) * np.asarray(velocity, dtype=float)


def displacement_from_velocity(velocity: ArrayLike, frequency_hz: ArrayLike) -> NDArray[np.float64]:
    """Harmonic displacement amplitude d = v/ω (v in L/s → d in L). [L]"""
    return np.asarray(velocity, dtype=float) / _omega(frequency_hz)


def displacement_from_acceleration(acceleration: ArrayLike, frequency_hz: ArrayLike) -> NDArray[np.float64]:
    """Harmonic displacement amplitude d = a/ω² (a in L/s² → d in L). [L]"""
    return np.asarray(acceleration, dtype=float) / _omega(frequency_hz) ** 2


def velocity_from_acceleration(acceleration: ArrayLike, frequency_hz: ArrayLike) -> NDArray[np.float64]:
    """Harmonic velocity amplitude v = a/ω (a in L/s² → v in L/s). [L/s]"""
    return np.asarray(acceleration, dtype=float) / _omega(frequency_hz)


def evaluate(value: float, value1: float | None, value2: float | None) -> Verdict:
    """Judge an overall r.m.s. value against value 1 / value 2 [1]_.

    Limits are inclusive maxima: ``value <= value1`` is "acceptable",
    ``value1 < value <= value2`` is "assess", ``value > value2`` is "fail". Both limits
    ``None`` (a "–" cell) give "not given". For the engine column, which has a single
    limit, pass it as both ``value1`` and ``value2``.

    Parameters
    ----------
    value : float
        Overall r.m.s. value, in the unit of the limits (mm, mm/s or m/s²).
    value1, value2 : float or None
        Value 1 and value 2 of the table.

    Raises
    ------
    ValueError
        If ``value`` is negative or not finite, only one limit is ``None``, or
        ``value1 > value2``.
    """
    v = float(value)
    if not math.isfinite(v) or v < 0.0:
        raise ValueError(f"value must be a non-negative finite number, got {v!r}")
    if value1 is None and value2 is None:
        return "not given"
    if value1 is None or value2 is None:
        raise ValueError("value 1 and value 2 must both be given or both be None")
    if value1 > value2:
        raise ValueError(f"value 1 ({value1}) must not exceed value 2 ({value2})")
    if v <= value1:
        return "acceptable"
    if v <= value2:
        return "assess"
    return "fail"
