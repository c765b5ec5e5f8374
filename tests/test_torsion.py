"""The frame in torsion (physics/torsion.py) against closed forms and invariants (issue 15 point 1).

- A uniform free–free bar: f_n = n·c/(2L), c = √(G·J_t/ρI_p), with shapes cos(nπx/L).
- A lumped roll inertia at the middle leaves the odd modes (a node there) unchanged and lowers the even ones.
- Re-description: a section split in two, the frame mirrored in x, a shifted origin: the same frequencies.
- Scaling: frequencies as √(G·J_t) and 1/√(inertia).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dgvib.physics import torsion

LENGTH, GJ, RHO_I = 10.0, 2.0e9, 800.0


def frequencies(model: torsion.TorsionModel, count: int = 4) -> np.ndarray:
    lam, _ = torsion.free_torsion_modes(model, count)
    return np.sqrt(lam) / (2 * math.pi)


def uniform(**extra: object) -> torsion.TorsionModel:
    return torsion.torsion_model([0.0, LENGTH], [RHO_I], [GJ], **extra)  # type: ignore[arg-type]


def test_a_uniform_free_bar_has_the_closed_form_frequencies_and_shapes() -> None:
    c = math.sqrt(GJ / RHO_I)
    exact = np.array([n * c / (2 * LENGTH) for n in (1, 2, 3, 4)])
    # quadratic elements: the error grows as (n·h)⁴, 8e-10 for the first mode at 96 elements
    np.testing.assert_allclose(frequencies(uniform()), exact, rtol=3e-7)
    assert abs(frequencies(uniform())[0] / exact[0] - 1) < 2e-9
    model = uniform()
    _, shapes = torsion.free_torsion_modes(model, 2)
    x = np.linspace(0.0, LENGTH, 41)
    for n in (1, 2):
        theta = model.interpolate(torsion.normalise_twist(shapes[:, n - 1]), x)
        np.testing.assert_allclose(theta, np.cos(n * math.pi * x / LENGTH), atol=1e-5)  # interpolation: h³


def test_the_first_mode_has_one_node_and_no_rigid_roll() -> None:
    model = uniform(mass_x=[2.0], roll_inertia=[300.0])
    _, shapes = torsion.free_torsion_modes(model, 3)
    x = np.linspace(0.0, LENGTH, 2001)
    first = model.interpolate(shapes[:, 0], x)
    assert np.count_nonzero(np.diff(np.sign(first)) != 0) == 1
    # M-orthogonal to the roll of the whole frame, and M-orthonormal among themselves
    np.testing.assert_allclose(shapes.T @ model.mass_times(np.ones(shapes.shape[0])), 0.0, atol=1e-9)
    np.testing.assert_allclose(shapes.T @ model.mass_times(shapes), np.eye(3), atol=1e-9)


def test_an_inertia_at_the_middle_moves_only_the_modes_that_turn_there() -> None:
    """Odd modes of a free bar have a node at the middle: a disc there does not see them."""
    bare = frequencies(uniform())
    disc = frequencies(uniform(mass_x=[LENGTH / 2], roll_inertia=[0.3 * RHO_I * LENGTH]))
    np.testing.assert_allclose(disc[[0, 2]], bare[[0, 2]], rtol=1e-9)
    assert disc[1] < 0.95 * bare[1] and disc[3] < bare[3]


def test_splitting_a_section_mirroring_and_shifting_change_nothing() -> None:
    stations = [0.0, 3.0, 7.5, 10.0]
    rho, gj = [700.0, 950.0, 600.0], [1.5e9, 2.5e9, 1.0e9]
    masses = {"mass_x": [1.0, 8.0], "roll_inertia": [200.0, 900.0]}
    base = frequencies(torsion.torsion_model(stations, rho, gj, **masses))  # type: ignore[arg-type]
    split = torsion.torsion_model(
        [0.0, 3.0, 5.0, 7.5, 10.0],
        [700.0, 950.0, 950.0, 600.0],
        [1.5e9, 2.5e9, 2.5e9, 1.0e9],
        **masses,  # type: ignore[arg-type]
    )
    mirrored = torsion.torsion_model(
        [0.0, 2.5, 7.0, 10.0], rho[::-1], gj[::-1], mass_x=[2.0, 9.0], roll_inertia=[900.0, 200.0]
    )
    shifted = torsion.torsion_model(
        [x - 40.0 for x in stations], rho, gj, mass_x=[-39.0, -32.0], roll_inertia=[200.0, 900.0]
    )
    for other in (split, mirrored, shifted):
        np.testing.assert_allclose(frequencies(other), base, rtol=1e-7)


@settings(max_examples=25, deadline=None)
@given(stiffer=st.floats(0.01, 100.0), heavier=st.floats(0.01, 100.0))
def test_frequencies_scale_as_the_root_of_stiffness_over_inertia(stiffer: float, heavier: float) -> None:
    base = frequencies(uniform(mass_x=[3.0], roll_inertia=[400.0]))
    scaled = torsion.torsion_model(
        [0.0, LENGTH], [heavier * RHO_I], [stiffer * GJ], mass_x=[3.0], roll_inertia=[heavier * 400.0]
    )
    np.testing.assert_allclose(frequencies(scaled), base * math.sqrt(stiffer / heavier), rtol=1e-9)


def test_asking_for_more_modes_than_the_mesh_has_is_refused() -> None:
    model = torsion.torsion_model([0.0, 1.0], [1.0], [1.0], elements=1)
    with pytest.raises(ValueError, match="at most"):
        torsion.free_torsion_modes(model, 3)


def test_the_flexibility_is_the_exact_solve_of_the_assembled_model() -> None:
    """K·(G·f) = f for every load once the held end's reaction is taken: the condensation is exact."""
    model = torsion.torsion_model([0.0, 3.0, 7.0, LENGTH], [RHO_I], [GJ, 0.5 * GJ, 2 * GJ], elements=12)
    k, _ = model.dense()
    rng = np.random.default_rng(1)
    f = rng.standard_normal((model.size, 3))
    theta = model.flexibility(f)
    np.testing.assert_allclose(theta[0], 0.0)
    np.testing.assert_allclose((k @ theta)[1:], f[1:], rtol=1e-9, atol=1e-9 * np.abs(f).max())
