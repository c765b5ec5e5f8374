"""The unit fast path agrees with pint, the authority, on every string it accepts."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dgvib.io.units import KINDS, _fast_convert, _pint_convert, convert

EVERYDAY = [
    ("720 rpm", "speed", 720.0),
    ("12 Hz", "speed", 720.0),  # pint alone: 114.6 rpm (a revolution is 2π rad)
    ("75.398223686 rad/s", "speed", 720.0),
    ("120 Hz", "frequency", 120.0),
    ("7200 rpm", "frequency", 120.0),
    ("4.5 kN/mm", "stiffness", 4.5e6),
    ("12 t", "mass", 12e3),
    ("3 t/m", "mass_per_length", 3e3),
    ("2 GN*m^2", "bending_stiffness", 2e9),
    ("400 g*m", "unbalance", 0.4),
    ("2500 mm", "length", 2.5),
    ("6.3 mm/s", "balance_grade", 6.3),
    ("3 t*m^2", "inertia", 3e3),
    ("0.1", "dimensionless", 0.1),
]


@pytest.mark.parametrize(("text", "kind", "expected"), EVERYDAY)
def test_everyday_units_both_paths(text: str, kind: str, expected: float) -> None:
    fast = _fast_convert(text, KINDS[kind])
    assert fast is not None, "the fast path should know every unit the README shows"
    # rtol 1e-9: the rad/s literal has 11 digits; otherwise exact up to round-off.
    assert fast == pytest.approx(expected, rel=1e-9)
    assert _pint_convert(text, KINDS[kind]) == pytest.approx(expected, rel=1e-9)


def test_pint_trap_is_avoided() -> None:
    """pint's own conversion of 12 Hz to rpm is 114.6; a shaft at 12 Hz turns at 720 rpm."""
    import pint

    assert pint.UnitRegistry().Quantity("12 Hz").to("rpm").magnitude == pytest.approx(720 / (2 * math.pi))
    assert _pint_convert("12 Hz", KINDS["speed"]) == pytest.approx(720.0)


def test_fallback_to_pint_for_other_units() -> None:
    assert _fast_convert("720 1/min", KINDS["speed"]) is None
    assert convert("720 1/min", KINDS["speed"]) == pytest.approx(720.0)
    assert convert("1 lbf/inch", KINDS["stiffness"]) == pytest.approx(4.4482216152605 / 0.0254)


@pytest.mark.parametrize("text", ["4 kN", "3 m/s", "12 kg"])
def test_wrong_dimension_is_an_error(text: str) -> None:
    with pytest.raises(ValueError, match="dimension"):
        convert(text, KINDS["speed"])


SYMBOLS = [
    "m",
    "mm",
    "cm",
    "km",
    "g",
    "kg",
    "t",
    "s",
    "ms",
    "min",
    "h",
    "N",
    "kN",
    "MN",
    "GN",
    "Hz",
    "kHz",
    "rpm",
    "rad",
]


@settings(max_examples=300, deadline=None)
@given(
    value=st.floats(min_value=1e-6, max_value=1e9, allow_nan=False),
    factors=st.lists(
        st.tuples(
            st.sampled_from(["*", "/", " "]), st.sampled_from(SYMBOLS), st.sampled_from(["", "^2", "^-1", "**3"])
        ),
        min_size=1,
        max_size=3,
    ),
    kind=st.sampled_from(sorted(KINDS)),
)
def test_fast_path_agrees_with_pint(value: float, factors: list[tuple[str, str, str]], kind: str) -> None:
    unit = "".join(f"{op if i else ''}{sym}{pw}" for i, (op, sym, pw) in enumerate(factors))
    text = f"{value!r} {unit}"
    fast = _fast_convert(text, KINDS[kind])
    if fast is None:
        return
    # rtol 1e-12: both multiply the same exact SI factors, in another order.
    assert fast == pytest.approx(_pint_convert(text, KINDS[kind]), rel=1e-12)
