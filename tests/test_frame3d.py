"""The frame's lateral bending and torsion in the spatial model (issue 15), against independent references.

- Closed forms: the free–free lateral modes of a uniform beam (λL = 4.730, 7.853, …, as g) and the twist
  modes of a uniform bar (f_n = n·c/(2L), c = √(G·J_t/ρI_p)), from the machine file.
- Mirror: the same set described with y and z swapped (and the stiffnesses, inertias and mount axes with
  them) has the same coupled frequencies, the vertical and lateral families swapped.
- Ritz: the reduced model's frequencies lie on or above the full 3-D FE frame's and fall toward them as the
  mode counts grow.
- Partial frequencies against their definition on a set whose masses and mounts lie on the frame's axis.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dgvib.io.machine import Machine
from dgvib.model import mounted, spatial
from dgvib.physics import frame3d

LENGTH, MU, EJ, EJ_LAT, GJ, RHO_I = 8.0, 4000.0, 2.0e10, 3.0e10, 4.0e9, 900.0


def uniform_doc(**frame: Any) -> dict[str, Any]:
    """A uniform frame on two mirror pairs and one centre mount (the spatial analysis), SI numbers."""
    return {
        "machine": {"name": "uniform in space"},
        "frame": {
            "stations": [0.0, LENGTH],
            "mass_per_length": [MU],
            "bending_stiffness": [EJ],
            "roll_inertia_per_length": [RHO_I],
            **frame,
        },
        "mounts": [
            {
                "name": f"M{i}",
                "x": x,
                "y": 0.6,
                "count": 2,
                "stiffness": 2e6,
                "stiffness_lateral": 1.5e6,
                "stiffness_longitudinal": 1e6,
                "loss_factor": 0.1,
            }
            for i, x in enumerate((0.5, LENGTH - 0.5))
        ],
        "rotor": {"speed": 720, "x": 6.0, "unbalance": 0.5},
    }


def spatial_set(doc: dict[str, Any]) -> spatial.SpatialSet:
    return spatial.spatial_set(Machine.model_validate(doc))


def test_lateral_modes_of_a_uniform_frame_have_the_beams_closed_form() -> None:
    ss = spatial_set(uniform_doc(lateral_bending_stiffness=[EJ_LAT]) | {"model": {"lateral_modes": 3}})
    assert ss.lateral is not None
    roots = np.array([4.730040744862704, 7.853204624095838, 10.995607838001671])
    exact = roots**2 / (2 * math.pi * LENGTH**2) * math.sqrt(EJ_LAT / MU)
    np.testing.assert_allclose(ss.lateral.free_hz, exact, rtol=1e-6)


def test_twist_modes_of_a_uniform_frame_have_the_bars_closed_form() -> None:
    ss = spatial_set(uniform_doc(torsional_stiffness=[GJ]) | {"model": {"torsion_modes": 3}})
    assert ss.torsion is not None
    c = math.sqrt(GJ / RHO_I)
    np.testing.assert_allclose(ss.torsion.free_hz, [n * c / (2 * LENGTH) for n in (1, 2, 3)], rtol=1e-7)
    # the first twist mode has one node (at the middle of a uniform bar), normalised like g
    theta = ss.torsion.shapes[0::2, 0]
    assert theta[0] == pytest.approx(1.0) and theta[-1] == pytest.approx(-1.0)


def test_partial_frequencies_are_each_mode_alone_on_the_mounts() -> None:
    """Masses and mounts on the frame's axis: M_r's diagonal is the family's modal mass, and the partial
    frequency is √((C + Σ_i (k_y h(x_i)² + k_x y_i² h'(x_i)²))/M) for a lateral mode (eq. 20 in the x–y plane)."""
    doc = uniform_doc(lateral_bending_stiffness=[EJ_LAT], torsional_stiffness=[GJ])
    for m in doc["mounts"]:
        m["z"] = 0.0
    ss = spatial_set(doc)
    assert ss.lateral is not None and ss.torsion is not None
    # a lateral mode moves a mount at y = ±0.6 sideways by h and fore and aft by −y·h' (the section turns)
    h = ss.model.lateral.values(ss.positions[:, 0]) @ ss.lateral.shapes
    dh = ss.model.lateral.slopes(ss.positions[:, 0]) @ ss.lateral.shapes
    on_mounts = 1.5e6 * np.sum(h * h, axis=0) + 1e6 * 0.36 * np.sum(dh * dh, axis=0)
    expected = np.sqrt((ss.lateral.C + on_mounts) / ss.lateral.M) / (2 * math.pi)
    first = 6 + ss.bending
    np.testing.assert_allclose(ss.partial_hz[first : first + ss.lateral_count], expected, rtol=1e-10)
    # a twist mode moves a mount at y = ±0.6 vertically by ±0.6·θ: Σ k_z (0.6 θ)² on the mounts
    t = ss.model.torsion.values(ss.positions[:, 0]) @ ss.torsion.shapes
    expected = np.sqrt((ss.torsion.C + 2e6 * 0.36 * np.sum(t * t, axis=0)) / ss.torsion.M) / (2 * math.pi)
    np.testing.assert_allclose(ss.partial_hz[first + ss.lateral_count :], expected, rtol=1e-10)


def full_fe_hz(ss: spatial.SpatialSet, count: int) -> np.ndarray:
    lam, _ = frame3d.mounted_modes(ss.model, ss.positions, ss.stiffnesses, count)
    return np.sqrt(lam) / (2 * math.pi)


def rich_doc() -> dict[str, Any]:
    """Two sections, lumped masses off the axis (above, to port), mounts below the axis: every coupling."""
    doc = uniform_doc(lateral_bending_stiffness=[EJ_LAT], torsional_stiffness=[GJ])
    doc["frame"].update(
        stations=[0.0, 3.0, LENGTH],
        mass_per_length=[MU, 0.6 * MU],
        bending_stiffness=[EJ, 0.5 * EJ],
        lateral_bending_stiffness=[EJ_LAT, 0.7 * EJ_LAT],
        torsional_stiffness=[GJ, 0.6 * GJ],
        masses=[
            {
                "name": "engine",
                "x": 2.5,
                "mass": 9000.0,
                "z": 0.9,
                "y": 0.1,
                "inertia": 4000.0,
                "inertia_roll": 3000.0,
                "inertia_yaw": 4000.0,
            },
            {
                "name": "generator",
                "x": 6.2,
                "mass": 6000.0,
                "z": 0.7,
                "inertia": 2500.0,
                "inertia_roll": 1500.0,
                "inertia_yaw": 2500.0,
            },
        ],
    )
    for m in doc["mounts"]:
        m["z"] = -0.25
    doc["mounts"].append(
        {
            "name": "Mc",
            "x": 4.0,
            "y": 0.0,
            "z": -0.25,
            "stiffness": 1e6,
            "stiffness_lateral": 8e5,
            "stiffness_longitudinal": 5e5,
            "loss_factor": 0.1,
        }
    )
    return doc


def test_the_reduced_model_converges_to_the_full_fe_from_above() -> None:
    doc = rich_doc()
    errors = []
    for n in (1, 2, 4, 8):
        doc["model"] = {"bending_modes": n, "lateral_modes": n, "torsion_modes": n}
        ss = spatial_set(doc)
        reduced = ss.coupled.frequencies_hz
        full = full_fe_hz(ss, reduced.size + 2)[: reduced.size]
        # A Ritz projection: every frequency on or above the full model's (Courant–Fischer, interlacing).
        assert np.all(reduced >= full * (1 - 1e-12))
        errors.append(float(np.max(reduced[:9] / full[:9] - 1)))  # the lowest 9: in every basis from n = 1
    # Point couples (masses above the axis moving fore and aft) converge slowly, as a point load does.
    assert errors == sorted(errors, reverse=True)
    assert errors[-1] < 1e-4 and errors[0] > 30 * errors[-1]


def swapped(doc: dict[str, Any]) -> dict[str, Any]:
    """The same set with the y and z axes exchanged (a reflection): positions (y, z) → (z, y), the frame's
    vertical and lateral E·J exchanged, the masses' pitch and yaw inertias, the mounts' lateral and vertical
    stiffness. The frame's axis must be at y = z = 0 (it stays there)."""
    out = {k: (dict(v) if isinstance(v, dict) else v) for k, v in doc.items()}
    fr = out["frame"]
    fr["bending_stiffness"], fr["lateral_bending_stiffness"] = (
        doc["frame"]["lateral_bending_stiffness"],
        doc["frame"]["bending_stiffness"],
    )
    fr["masses"] = [
        m
        | {
            "y": m.get("z", 0.0),
            "z": m.get("y", 0.0),
            "inertia": m.get("inertia_yaw", 0.0),
            "inertia_yaw": m.get("inertia", 0.0),
        }
        for m in doc["frame"]["masses"]
    ]
    out["mounts"] = [
        m | {"y": m["z"], "z": m["y"], "stiffness": m["stiffness_lateral"], "stiffness_lateral": m["stiffness"]}
        for m in doc["mounts"]
    ]
    out["model"] = dict(doc["model"])
    return out


@settings(max_examples=8, deadline=None)
@given(
    ys=st.lists(st.floats(0.2, 1.0), min_size=3, max_size=3),
    zs=st.lists(st.floats(-0.6, 0.6), min_size=3, max_size=3),
    ratio=st.floats(0.3, 3.0),
    mass_y=st.floats(-0.4, 0.4),
    mass_z=st.floats(-0.8, 0.8),
)
def test_swapping_y_and_z_swaps_the_vertical_and_lateral_families(
    ys: list[float], zs: list[float], ratio: float, mass_y: float, mass_z: float
) -> None:
    doc = rich_doc()
    doc["frame"]["lateral_bending_stiffness"] = [ratio * EJ, ratio * 0.5 * EJ]
    doc["frame"]["masses"][0].update(y=mass_y, z=mass_z)
    doc["frame"]["masses"][1].update(y=0.0, z=0.0)
    doc["mounts"] = [
        {
            "name": f"M{i}",
            "x": x,
            "y": y,
            "z": z,
            "stiffness": 2e6 * (1 + i),
            "stiffness_lateral": 1.2e6,
            "stiffness_longitudinal": 9e5,
            "loss_factor": 0.1,
        }
        for i, (x, y, z) in enumerate(zip((0.4, 4.0, 7.6), ys, zs))
    ] + [
        {
            "name": "M3",
            "x": 2.0,
            "y": -ys[0],
            "z": 0.3,
            "stiffness": 1.5e6,
            "stiffness_lateral": 1.1e6,
            "stiffness_longitudinal": 8e5,
            "loss_factor": 0.1,
        }
    ]
    doc["model"] = {"bending_modes": 3, "lateral_modes": 3, "torsion_modes": 2}
    a, b = spatial_set(doc), spatial_set(swapped(doc))
    np.testing.assert_allclose(a.coupled.frequencies_hz, b.coupled.frequencies_hz, rtol=1e-8)
    np.testing.assert_allclose(full_fe_hz(a, 14), full_fe_hz(b, 14), rtol=1e-8)
    words = {"bending": "lateral", "lateral": "bending", "torsion": "torsion"}
    renamed = tuple(
        words.get(n.split()[0], "") + n[len(n.split()[0]) :] if n.split()[0] in words else n for n in a.coupled.names
    )
    flexible = [k for k, n in enumerate(renamed) if n.split()[0] in words]
    assert [renamed[k] for k in flexible] == [b.coupled.names[k] for k in flexible]


def test_a_set_without_the_new_keys_keeps_its_model_and_judges_the_left_out_modes() -> None:
    """No lateral or torsional stiffness: the frame is rigid in both (the spatial model I), and the full 3-D
    FE reference still holds the vertical bending with the six rigid motions."""
    doc = rich_doc()
    del doc["frame"]["lateral_bending_stiffness"], doc["frame"]["torsional_stiffness"]
    ms = mounted.mounted_set(Machine.model_validate(doc))
    ss = spatial.spatial_set(Machine.model_validate(doc), ms)
    assert ss.lateral is None and ss.torsion is None
    assert ss.mr.shape == (6 + ms.modes.count,) * 2
    full = full_fe_hz(ss, ss.mr.shape[0] + 2)
    assert np.all(ss.coupled.frequencies_hz >= full[: ss.mr.shape[0]] * (1 - 1e-12))


def spatial_numbers(doc: dict[str, Any]) -> np.ndarray:
    """The spatial coupled frequencies, the families' free–free ones and the full 3-D FE's. [Hz]"""
    ss = spatial_set(doc)
    assert ss.lateral is not None and ss.torsion is not None
    full = full_fe_hz(ss, ss.mr.shape[0] + 2)
    return np.concatenate([ss.coupled.frequencies_hz, ss.lateral.free_hz, ss.torsion.free_hz, full])


def redescribed(
    doc: dict[str, Any], k: int, shift: float, mirror: bool, order: list[int], kilo: bool
) -> dict[str, Any]:
    """The same set described otherwise: every section split in k, the x origin moved by ``shift``, mirrored in
    y, the mounts in another order, the frame's stiffnesses in kN·m²."""
    out = {key: (dict(v) if isinstance(v, dict) else v) for key, v in doc.items()}
    fr = dict(doc["frame"])
    st_ = fr["stations"]
    fr["stations"] = [
        *(float(x) + shift for a, b in zip(st_[:-1], st_[1:]) for x in np.linspace(a, b, k + 1)[:-1]),
        st_[-1] + shift,
    ]
    for key in ("mass_per_length", "bending_stiffness", "lateral_bending_stiffness", "torsional_stiffness"):
        values = [v for v in doc["frame"][key] for _ in range(k)]
        if kilo and key != "mass_per_length":
            fr[key] = [f"{v / 1e3!r} kN*m^2" for v in values]
        else:
            fr[key] = values
    sign = -1.0 if mirror else 1.0
    fr["masses"] = [m | {"x": m["x"] + shift, "y": sign * m.get("y", 0.0)} for m in doc["frame"]["masses"]]
    out["frame"] = fr
    mounts = [
        m | {"x": m["x"] + shift} | ({"y": sign * m["y"]} if m.get("count", 1) == 1 else {}) for m in doc["mounts"]
    ]
    out["mounts"] = [mounts[i] for i in order]
    out["rotor"] = doc["rotor"] | {"x": doc["rotor"]["x"] + shift}
    return out


@settings(max_examples=6, deadline=None)
@given(
    k=st.integers(1, 3),
    shift=st.sampled_from([0.0, -3.25, 120.0]),
    mirror=st.booleans(),
    order=st.permutations(range(3)),
    kilo=st.booleans(),
)
def test_the_elastic_frame_is_the_same_however_it_is_described(
    k: int, shift: float, mirror: bool, order: list[int], kilo: bool
) -> None:
    """Sections split, origin shifted, mirrored in y, mounts reordered, units changed: the same frequencies (the
    mesh follows the stations, so a split moves them by the discretisation's error only)."""
    doc = rich_doc()
    doc["model"] = {"bending_modes": 3, "lateral_modes": 2, "torsion_modes": 2}
    base = spatial_numbers(doc)
    other = spatial_numbers(redescribed(doc, k, shift, mirror, list(order), kilo))
    np.testing.assert_allclose(other, base, rtol=1e-6 if k > 1 else 1e-9)


def test_modes_left_out_are_found_by_shape_not_by_rank() -> None:
    """A uniform frame with four modes in each family: its fifth twist mode (5·c/2L) lies among the kept bending
    and lateral modes. Matched by shape, every coupled mode sits beside its own full mode, and S315 judges the
    twist mode left out: found by the designer probe, where ranks paired bending 3 with torsion 5."""
    import dgvib

    doc = uniform_doc(lateral_bending_stiffness=[EJ_LAT], torsional_stiffness=[GJ])
    doc["model"] = {"bending_modes": 4, "lateral_modes": 4, "torsion_modes": 4}
    fifth_twist = 5 * math.sqrt(GJ / RHO_I) / (2 * LENGTH)
    doc["excitations"] = [{"name": "near the fifth twist", "frequency": round(fifth_twist, 1)}]
    result = dgvib.analyse(Machine.model_validate(doc))
    fs, f = result.frame_in_space, result.frequencies
    assert fs is not None and result.rigid_body is not None
    np.testing.assert_allclose(result.rigid_body.coupled_hz, fs.full_fe_hz, rtol=1e-4)
    assert max(abs(e) for e in fs.reduction_error) < 1e-4
    assert f.spatial_left_out[0] == pytest.approx(fifth_twist, rel=1e-5)
    failing = [c for c in result.checks if c.code == "S315" and c.status == "fail"]
    assert failing and failing[0].frequency_hz == pytest.approx(fifth_twist, rel=1e-5)
    assert result.risk.message.startswith("a mode of the frame the reduced model leaves out fails (S315)")


# --- found by the README-only attacker probe -------------------------------------------------------------


def test_a_frame_with_more_modes_below_f_cut_than_solved_fails_s315() -> None:
    """A frame nearly without torsional stiffness has hundreds of twist modes below f_cut: S315 fails for those
    above the highest solved instead of passing them unjudged."""
    import dgvib

    doc = uniform_doc(torsional_stiffness=[3e4])
    result = dgvib.analyse(Machine.model_validate(doc))
    unresolved = [c for c in result.checks if c.code == "S315" and "not solved" in c.frequency_name]
    assert len(unresolved) == 1 and unresolved[0].status == "fail" and result.status == "fail"


@pytest.mark.parametrize(
    ("change", "key"),
    [
        ({"roll_inertia_per_length": [5e-324]}, "frame.torsional_stiffness"),  # subnormal: a scale of inf, no E900
        ({"roll_inertia_per_length": [0.0]}, "frame.roll_inertia_per_length"),
        ({"torsional_stiffness": [1e-30]}, "frame.torsional_stiffness"),
        ({"lateral_bending_stiffness": [1e30]}, "frame.lateral_bending_stiffness"),
    ],
)
def test_absurd_frame_values_are_refused_naming_the_frame(change: dict[str, Any], key: str) -> None:
    from dgvib.errors import ModelError

    doc = uniform_doc(lateral_bending_stiffness=[EJ_LAT], torsional_stiffness=[GJ])
    doc["frame"].update(change)
    with pytest.raises(ModelError) as err:
        spatial_set(doc)
    assert err.value.key == key


def test_one_section_almost_without_torsional_stiffness_is_refused() -> None:
    """Twelve coupled twist modes at 1e-5 Hz had passed as '0.00 Hz … -100 % pass'."""
    import dgvib
    from dgvib.errors import ModelError

    doc = rich_doc()
    doc["frame"]["torsional_stiffness"] = [GJ, 1e-5]
    with pytest.raises(ModelError, match="almost no stiffness") as err:
        dgvib.analyse(Machine.model_validate(doc))
    assert err.value.key == "frame.torsional_stiffness"


def test_the_spatial_model_refuses_work_beyond_its_bound(monkeypatch: pytest.MonkeyPatch) -> None:
    from dgvib.errors import ModelError

    monkeypatch.setattr(spatial, "MAX_SPATIAL_WORK", 1000)
    with pytest.raises(ModelError, match="beyond the analysis's bound"):
        spatial_set(rich_doc())
