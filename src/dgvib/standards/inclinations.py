"""The inclinations machinery on board must withstand: the classification societies' common table.

Main and auxiliary machinery: 15° static and 22.5° dynamic athwartships, 5° static (500/L degrees for a
ship longer than L = 100 m) and 7.5° dynamic fore-and-aft; emergency machinery (emergency generating
sets): 22.5° and 22.5°, 10° and 10°. Athwartships and fore-and-aft inclinations may occur at the same
time (docs/standards.md §4; e.g. Lloyd's Register Rules, Pt 5, Ch 1, Table 1.2.1, and the same figures
as quoted for DNV, IRS and KR in engine makers' installation manuals).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

Service = Literal["main", "auxiliary", "emergency"]


@dataclass(frozen=True)
class Inclinations:
    """One row of the table [deg]: heel (athwartships) and trim (fore-and-aft), static and dynamic."""

    heel: float
    roll: float
    trim: float
    pitch: float


_ROWS: dict[str, Inclinations] = {
    "main": Inclinations(heel=15.0, roll=22.5, trim=5.0, pitch=7.5),
    "auxiliary": Inclinations(heel=15.0, roll=22.5, trim=5.0, pitch=7.5),
    "emergency": Inclinations(heel=22.5, roll=22.5, trim=10.0, pitch=10.0),
}

#: Ship length above which the static fore-and-aft inclination of main and auxiliary machinery is 500/L. [m]
LONG_SHIP = 100.0


def inclinations(service: Service = "auxiliary", ship_length: float | None = None) -> Inclinations:
    """The table's row for ``service``; a main or auxiliary machine in a ship longer than 100 m [m] gets the
    static trim 500/L degrees (smaller than 5°)."""
    row = _ROWS[service]
    if service != "emergency" and ship_length is not None and ship_length > LONG_SHIP:
        return Inclinations(row.heel, row.roll, 500.0 / ship_length, row.pitch)
    return row
