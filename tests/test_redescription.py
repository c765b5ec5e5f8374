"""The same frame described differently gives the same numbers (docs/model.md §6.1–§6.2).

Every station is a node and nothing is merged or averaged, so splitting sections into
equal sub-sections, or adding stations anywhere (a millimetre from another one, or a
micrometre), describes the same beam: the mass properties are the same exact integrals
(round-off only) and the frequencies differ by the discretisation error of two converged
meshes (< 1e-6).
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

import dgvib
from conftest import CONFIGS, all_frequencies, load_dict
from dgvib.physics import frame
from test_invariants import machines

SETTINGS = settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
FREQUENCY_RTOL = 1e-6
MASS_RTOL = 1e-9


def split(doc: dict[str, Any], k: int) -> dict[str, Any]:
    """Each section split into k equal sub-sections with the same values (every per-section key)."""
    out = copy.deepcopy(doc)
    fr = out["frame"]
    st_ = fr["stations"]
    sections = len(st_) - 1
    fr["stations"] = [*(float(x) for a, b in zip(st_[:-1], st_[1:]) for x in np.linspace(a, b, k + 1)[:-1]), st_[-1]]
    for key in PER_SECTION:
        if key in fr and len(fr[key]) == sections:
            fr[key] = [v for v in fr[key] for _ in range(k)]
    return out


#: The [frame] keys with one value per section.
PER_SECTION = (
    "mass_per_length",
    "bending_stiffness",
    "lateral_bending_stiffness",
    "torsional_stiffness",
    "roll_inertia_per_length",
)


def with_stations(doc: dict[str, Any], positions: list[float]) -> dict[str, Any]:
    """Extra stations at fractions ``positions`` of the frame length, each splitting its section."""
    out = copy.deepcopy(doc)
    fr = out["frame"]
    st_ = np.asarray(fr["stations"], dtype=float)
    for p in positions:
        x = float(st_[0] + p * (st_[-1] - st_[0]))
        if np.any(st_ == x):
            continue
        i = int(np.searchsorted(st_, x)) - 1
        st_ = np.insert(st_, i + 1, x)
        for key in PER_SECTION:
            if key in fr and len(fr[key]) == st_.size - 2:
                fr[key].insert(i, fr[key][i])
    fr["stations"] = st_.tolist()
    return out


def numbers(r: dgvib.Result) -> tuple[np.ndarray, np.ndarray]:
    """Every reported frequency [Hz] and the mass properties (m, x_c, J)."""
    f = r.frequencies
    return np.array([*all_frequencies(r), f.next_full_fe]), np.array([r.modal.m, r.centre_of_mass, r.modal.J])


def assert_same(a: dgvib.Result, b: dgvib.Result) -> None:
    fa, ma = numbers(a)
    fb, mb = numbers(b)
    assert_allclose(fb, fa, rtol=FREQUENCY_RTOL)
    assert_allclose(mb, ma, rtol=MASS_RTOL)


@SETTINGS
@given(doc=machines(), k=st.integers(2, 20))
def test_sections_split_into_k_change_nothing(doc, k):
    assert_same(dgvib.analyse(load_dict(doc)), dgvib.analyse(load_dict(split(doc, k))))


#: Extra stations anywhere, and some closer together than any element (1e-4 … 1e-7 L apart).
EXTRA = st.lists(st.floats(0.0005, 0.9995), min_size=1, max_size=12).flatmap(
    lambda ps: st.lists(st.sampled_from([0.0, 1e-4, 1e-6, 1e-7]), min_size=len(ps), max_size=len(ps)).map(
        lambda gaps: [*ps, *(p + g for p, g in zip(ps, gaps) if g)]
    )
)


@SETTINGS
@given(doc=machines(), extra=EXTRA)
def test_random_extra_stations_change_nothing(doc, extra):
    assert_same(dgvib.analyse(load_dict(doc)), dgvib.analyse(load_dict(with_stations(doc, extra))))


def test_the_9l_example_split_as_in_the_report():
    # The case that was found: every section of the 9L example split into 4, 5 and 20
    # (121 stations at 5) moved the second bending mode by 5.1e-4 and J by 1.6e-5.
    doc = dgvib.load(CONFIGS / "genset-9l-720.toml")
    base = dgvib.analyse(doc)
    raw = __import__("tomllib").loads((CONFIGS / "genset-9l-720.toml").read_text(encoding="utf-8"))
    for k in (4, 5, 20):
        assert_same(base, dgvib.analyse(load_dict(split(raw, k))))


def test_every_station_is_a_node():
    stations = [0.0, 1.0, 1.0 + 1e-6, 3.3, 3.3005, 10.0]
    nodes = frame.mesh_nodes(stations, [1.234, 9.9, 3.3 + 1e-13])
    for x in stations:
        assert np.any(nodes == x), x
    for x in (1.234, 9.9):
        assert np.min(np.abs(nodes - x)) == 0.0
    # A point within round-off of a station is that station, not a node of its own.
    assert not np.any((nodes > 3.3) & (nodes < 3.3 + 1e-12))
    # No element longer than L/elements.
    assert np.max(np.diff(nodes)) <= 10.0 / frame.DEFAULT_ELEMENTS * (1 + 1e-12)
