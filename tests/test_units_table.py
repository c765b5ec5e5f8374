"""Every symbol the unit fast path accepts is the unit pint reads, with pint's size in SI."""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dgvib.io import units
from dgvib.io.units import (
    _BASES,
    _PINT_READS_OTHERWISE,
    _PREFIXES,
    _SYMBOLS,
    KINDS,
    Kind,
    _fast_convert,
    _symbol,
    convert,
)

# Every spelling the tables can make, kept if the parser's own lookup takes it: a
# change to the lookup or the tables is walked here without editing this list.
ACCEPTED = sorted(
    name
    for name in {*_SYMBOLS, *_BASES, *(prefix + base for prefix in _PREFIXES for base in _BASES)}
    if _symbol(name) is not None
)
ANGLE_FREE = [name for name in ACCEPTED if not _SYMBOLS[name][2]]
DIMS = ("[mass]", "[length]", "[time]")


@lru_cache(maxsize=1)
def ureg() -> Any:
    """A registry of the test's own, with pint's defaults: not the one dgvib caches."""
    import pint

    return pint.UnitRegistry()


def dims(q: Any) -> tuple[int, int, int]:
    """(mass, length, time) exponents of a pint quantity; the fast path knows no others."""
    dim = dict(q.dimensionality)
    assert set(dim) <= set(DIMS), f"{q.units} has dimension {q.dimensionality}"
    mass, length, time = (int(dim.get(d, 0)) for d in DIMS)
    return mass, length, time


def test_the_table_has_the_everyday_units() -> None:
    """The walk below is only worth something if the table is there to walk."""
    assert {"mm", "kN", "t", "kg", "GN", "rpm", "Hz", "rad", "min"} <= set(ACCEPTED)


@pytest.mark.parametrize("name", ACCEPTED)
def test_symbol_is_pints_unit(name: str) -> None:
    size, dim, angle = _symbol(name)
    q = ureg().Quantity(f"1 {name}")
    # The table counts rpm in revolutions; pint's SI angle is the radian.
    si = size * (2.0 * math.pi if angle == "rev" else 1.0)
    assert si == pytest.approx(q.to_base_units().magnitude, rel=1e-12), f"{name} is {q.units} in pint"
    assert dim == dims(q), f"{name} is {q.units} in pint"
    # A rate's angle decides cycles or radians (_convert_rate asks pint the same).
    _, root = ureg().get_root_units(q.units)
    assert bool(angle) == ("radian" in str(root)), f"{name} is {q.units} in pint"


@pytest.mark.parametrize(("name", "pint_name"), sorted(_PINT_READS_OTHERWISE.items()))
def test_spellings_pint_reads_otherwise_are_left_to_pint(name: str, pint_name: str) -> None:
    """A prefix + symbol the table could make but pint reads as another unit (ct: carat, not centitonne)."""
    assert _symbol(name) is None
    # If pint stops reading it so, the exclusion (and its comment) is out of date.
    assert ureg().parse_units(name) == ureg().parse_units(pint_name)


def test_five_carats_are_a_gram() -> None:
    """'ct' was centitonne here (50 kg) and is carat in pint (1 g)."""
    assert convert("5 ct", KINDS["mass"]) == pytest.approx(ureg().Quantity("5 ct").to("kg").magnitude, rel=1e-12)
    assert convert("5 ct", KINDS["mass"]) == pytest.approx(1e-3, rel=1e-12)


def test_five_knots_are_a_speed_not_kilotonnes() -> None:
    """'kt' was kilotonne here (5e6 kg) and is knot in pint: wrong for a mass, a speed elsewhere."""
    with pytest.raises(ValueError, match="dimension"):
        convert("5 kt", KINDS["mass"])
    # balance_grade is the one speed (not rate) a machine file has: 5 kn = 2572 mm/s.
    assert convert("5 kt", KINDS["balance_grade"]) == pytest.approx(5 * 1852 / 3.6, rel=1e-12)


ORDINARY = [
    ("2.6 kN/mm", "stiffness"),
    ("8 t", "mass"),
    ("900 rpm", "speed"),
    ("20 kN*m", "moment"),
    ("5000 kg/m", "mass_per_length"),
    ("3.1e9 N*m^2", "bending_stiffness"),
    ("2 mm", "length"),
]


@pytest.mark.parametrize(("text", "kind"), ORDINARY)
def test_ordinary_inputs_match_pint(text: str, kind: str) -> None:
    # On the fast path, so that this compares it with pint, not pint with itself.
    assert _fast_convert(text, KINDS[kind]) is not None
    expected = ureg().Quantity(text).to(KINDS[kind].unit).magnitude
    assert convert(text, KINDS[kind]) == pytest.approx(expected, rel=1e-12)


@settings(max_examples=300, deadline=None)
@given(
    value=st.floats(min_value=1e-6, max_value=1e9),
    sign=st.sampled_from(["", "-", "+"]),
    factors=st.lists(
        st.tuples(
            st.sampled_from(["*", "/", " ", "·"]),
            st.sampled_from(ANGLE_FREE),
            st.sampled_from(["", "^2", "^-1", "**3", " ^ -2"]),
        ),
        min_size=1,
        max_size=3,
    ),
)
def test_random_numbers_times_table_units_match_pint(
    value: float, sign: str, factors: list[tuple[str, str, str]]
) -> None:
    """Any number times any product of table units: the fast path takes it and gives pint's SI value.

    Angles are left out: pint's SI value of rpm is in rad/s, the fast path's in cycles;
    the walk above checks their factors, tests/test_quantities.py their conversion.
    """
    unit = "".join(f"{op if i else ''}{sym}{pw}" for i, (op, sym, pw) in enumerate(factors))
    text = f"{sign}{value!r} {unit}"
    q = ureg().Quantity(text)
    # A kind of whatever dimension pint finds, in SI: the fast path must not fall back.
    fast = _fast_convert(text, Kind("", "SI", dims(q)))
    assert fast is not None, text
    # rtol 1e-12: both multiply the same exact SI factors, in another order.
    assert fast == pytest.approx(q.to_base_units().magnitude, rel=1e-12), text


@pytest.mark.parametrize("text", ["4.5 MVA", "4500 kVA", "4.5e6 VA"])
def test_apparent_power_is_not_read_as_rated_power(text: str) -> None:
    """pint reads a volt-ampere as a watt: 5625 kVA at cos φ 0.8 would be 25 % over the rating (the torque reaction too)."""
    with pytest.raises(ValueError, match="apparent power"):
        units.convert(text, units.KINDS["power"])
    assert units.convert("4.5 MW", units.KINDS["power"]) == 4500.0
