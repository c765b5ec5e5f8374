"""The elastic-mode picture of a spatial machine: its data are the spatial model's coupled modes beyond
the six rigid-body ones, the frame axis's lateral and vertical displacement and twist along x scaled to a
fraction of the frame's length, and `dgvib plot --kind elastic` draws it (or refuses a machine analysed
in the vertical plane)."""

from __future__ import annotations

import tomllib
import xml.etree.ElementTree as ET
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import tomli_w
from numpy.testing import assert_allclose
from typer.testing import CliRunner

import dgvib
from conftest import CONFIGS, PLANE_NINE
from dgvib.analysis import pictures
from dgvib.model.spatial import point_maps, spatial_set
from dgvib.plot.elastic import MAX_ROWS, draw_elastic

pytest.importorskip("matplotlib")

EXAMPLE = CONFIGS / "genset-9l-720.toml"
RIGID_BODY = {"surge", "sway", "bounce", "roll", "pitch", "yaw"}


def _spatial_text(*, flexible: bool = True, symmetric: bool = False) -> str:
    """The example spatial set, its frame flexible laterally and in torsion (or rigid in both), every lumped
    mass on the centre line (y = 0) when ``symmetric``."""
    doc: dict[str, Any] = tomllib.loads(EXAMPLE.read_text(encoding="utf-8"))
    frame = doc["frame"]
    sections = len(frame["stations"]) - 1
    frame.pop("lateral_bending_stiffness", None)
    frame.pop("torsional_stiffness", None)
    if flexible:
        frame["lateral_bending_stiffness"] = [3e10] * sections
        frame["torsional_stiffness"] = [5e9] * sections
    if symmetric:
        for mass in frame["masses"]:
            mass.pop("y", None)
    return tomli_w.dumps(doc)


@pytest.fixture(scope="module")
def twisting_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("elastic") / "twisting.toml"
    path.write_text(_spatial_text(), encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def twisting(twisting_file: Path) -> dgvib.Machine:
    return dgvib.load(twisting_file)


@pytest.fixture(scope="module")
def data(twisting: dgvib.Machine) -> pictures.ElasticModesData:
    d = pictures.elastic_modes_data(twisting)
    assert d is not None
    return d


# ---------------------------------------------------------------- data


def test_the_drawn_modes_are_the_coupled_ones_from_the_seventh(
    twisting: dgvib.Machine, data: pictures.ElasticModesData
) -> None:
    coupled = spatial_set(twisting).coupled
    assert data.picture == "elastic" and data.machine == twisting.machine.name
    assert data.names == coupled.names[6:]
    assert not RIGID_BODY & set(data.names) and set(coupled.names[:6]) == RIGID_BODY
    assert {n.split()[0] for n in data.names} == {"bending", "lateral", "torsion"}
    assert data.numbers == tuple(range(7, len(coupled.names) + 1))
    assert_allclose(data.frequencies_hz, coupled.frequencies_hz[6:], rtol=1e-12)
    assert np.all(np.diff(data.frequencies_hz) > 0)
    # ~200 stations over the frame, from its first station to its last.
    stations = twisting.frame.stations
    assert 150 <= data.x.size <= 250 and data.x[0] == stations[0] and data.x[-1] == stations[-1]
    assert data.length == pytest.approx(stations[-1] - stations[0])
    assert data.lateral.shape == data.vertical.shape == data.twist.shape == (data.count, data.x.size)


def test_the_axis_motion_is_the_mode_vector_through_the_point_maps(
    twisting: dgvib.Machine, data: pictures.ElasticModesData
) -> None:
    ss = spatial_set(twisting)
    on_axis = np.column_stack([data.x, np.zeros_like(data.x), np.full_like(data.x, ss.frame_z)])
    maps = point_maps(ss, on_axis)  # (n, 3, n_r)
    turns = ss.model.rotations(data.x)[:, 0, :] @ ss.basis  # the sections' twist, every x at once
    radius = 0.5 * (ss.positions[:, 1].max() - ss.positions[:, 1].min())
    assert data.radius == pytest.approx(0.7) and radius == pytest.approx(0.7)
    target = data.fraction * data.length
    assert data.fraction == pictures.ELASTIC_DISPLACEMENT == 0.08
    for k in range(data.count):
        shape = ss.coupled.shapes[:, data.numbers[k] - 1]
        u_y, u_z = maps[:, 1, :] @ shape, maps[:, 2, :] @ shape
        theta = turns @ shape
        s = s_t = target / max(np.abs(u_y).max(), np.abs(u_z).max(), np.abs(theta).max() * radius)
        # The mode vector's own sign: a positive factor on it.
        assert_allclose(data.lateral[k], s * u_y, rtol=1e-9, atol=1e-12 * target)
        assert_allclose(data.vertical[k], s * u_z, rtol=1e-9, atol=1e-12 * target)
        assert_allclose(data.twist[k], s_t * theta, rtol=1e-9, atol=1e-12 * target / radius)
        assert data.scale[k] == pytest.approx(s, rel=1e-12) and data.twist_scale[k] == pytest.approx(s_t, rel=1e-12)


def test_the_scaling_rule(twisting: dgvib.Machine, data: pictures.ElasticModesData) -> None:
    for d in (data, pictures.elastic_modes_data(twisting, fraction=0.05)):
        assert d is not None
        target = d.fraction * d.length
        translation = np.maximum(np.abs(d.lateral).max(axis=1), np.abs(d.vertical).max(axis=1))
        # one scale for the whole mode: the larger of its translation and its twist at the lever arm is the target
        assert_allclose(np.maximum(translation, np.abs(d.twist).max(axis=1) * d.radius), target, rtol=1e-12)
        assert np.all(d.scale > 0) and np.all(d.twist_scale == d.scale)
        assert_allclose(d.relative_twist, d.twist_scale / d.scale, rtol=0)


def test_a_pure_lateral_mode_hardly_moves_vertically() -> None:
    """Every mass on the centre line and the mounts in pairs at ±y: lateral and vertical motion decouple.
    The lateral modes move the axis sideways, the bending modes up and down, and a bending mode has no
    twist (round-off, drawn on the translations' scale rather than magnified)."""
    symmetric = dgvib.loads(_spatial_text(symmetric=True))
    d = pictures.elastic_modes_data(symmetric)
    assert d is not None
    lateral = [k for k, name in enumerate(d.names) if name.startswith("lateral")]
    bending = [k for k, name in enumerate(d.names) if name.startswith("bending")]
    assert lateral and bending
    for k in lateral:
        assert np.abs(d.vertical[k]).max() < 1e-6 * np.abs(d.lateral[k]).max()
    for k in bending:
        assert np.abs(d.lateral[k]).max() < 1e-6 * np.abs(d.vertical[k]).max()
        assert d.relative_twist[k] == 1.0 and np.abs(d.twist[k]).max() * d.radius < 1e-6 * d.fraction * d.length


def test_a_frame_rigid_laterally_and_in_torsion_has_bending_modes_only() -> None:
    rigid_frame = dgvib.loads(_spatial_text(flexible=False))
    d = pictures.elastic_modes_data(rigid_frame)
    assert d is not None and d.count >= 1
    assert all(name.startswith("bending") for name in d.names)
    assert d.names == spatial_set(rigid_frame).coupled.names[6:]


def test_a_vertical_plane_machine_has_no_elastic_picture() -> None:
    genset = dgvib.load(PLANE_NINE)
    assert not genset.spatial
    assert pictures.elastic_modes_data(genset) is None
    with pytest.raises(dgvib.InputError) as caught:
        pictures.elastic_picture(genset)
    assert caught.value.code == "E004" and caught.value.key == "mounts" and "y" in caught.value.message


# ---------------------------------------------------------------- drawing


def test_drawn_rows_are_the_data(data: pictures.ElasticModesData) -> None:
    fig = draw_elastic(data)
    axes = list(fig.axes)
    assert len(axes) == 3 * data.count
    for k in range(data.count):
        plan, side, twist = axes[3 * k : 3 * k + 3]
        title = f"mode {data.numbers[k]}: {data.names[k]}, {data.frequencies_hz[k]:.2f} Hz"
        assert plan.get_title(loc="left") == title
        for ax, rest, moved in (
            (plan, 0.0, data.lateral[k]),
            (side, data.frame_z, data.vertical[k]),
            (twist, 0.0, data.twist[k]),
        ):
            (at_rest,) = [ln for ln in ax.get_lines() if ln.get_gid() == "at rest"]
            (displaced,) = [ln for ln in ax.get_lines() if ln.get_gid() == "displaced"]
            assert_allclose(at_rest.get_ydata(), rest, rtol=0)
            assert_allclose(displaced.get_xdata(), data.x, rtol=0)
            assert_allclose(displaced.get_ydata(), rest + moved, rtol=0)
        assert plan.get_aspect() == 1.0 and side.get_aspect() == 1.0  # plan and elevation to scale


def test_at_most_twelve_rows_and_a_note(data: pictures.ElasticModesData) -> None:
    many = 2 * data.count
    assert many > MAX_ROWS
    twice = {
        name: np.concatenate([getattr(data, name)] * 2)
        for name in ("frequencies_hz", "lateral", "vertical", "twist", "scale")
    }
    doubled = replace(data, names=data.names * 2, numbers=data.numbers * 2, **twice)
    fig = draw_elastic(doubled)
    assert len(fig.axes) == 3 * MAX_ROWS
    note = fig.get_supxlabel()
    assert f"the {MAX_ROWS} lowest of {many} modes drawn" in note


# ---------------------------------------------------------------- the command line


def _invoke(*args: object):
    from dgvib.cli import app

    result = CliRunner().invoke(app, [str(a) for a in args])
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(result.exception)
    return result


def test_plot_elastic_writes_an_svg(twisting_file: Path, data: pictures.ElasticModesData, tmp_path: Path) -> None:
    target = tmp_path / "x.svg"
    result = _invoke("plot", twisting_file, "--out", target, "--kind", "elastic")
    assert result.exit_code == 0, result.stderr
    assert result.stderr.strip() == f"wrote {target}"
    text = target.read_text(encoding="utf-8")
    assert "<svg" in text
    assert ET.fromstring(text).tag == "{http://www.w3.org/2000/svg}svg"  # well-formed
    assert text.count('<g id="axes_') == 3 * data.count


def test_plot_elastic_of_a_vertical_plane_machine_exits_2(tmp_path: Path) -> None:
    target = tmp_path / "x.svg"
    result = _invoke("plot", PLANE_NINE, "--out", target, "--kind", "elastic")
    assert result.exit_code == 2 and not target.exists()
    line = result.stderr.strip()
    assert "Traceback" not in result.output + result.stderr
    assert len(line.splitlines()) == 1, line
    assert line.startswith(f"dgvib: {PLANE_NINE}") and "mounts: " in line and "spatial" in line, line
    assert "give every [[mounts]] entry its lateral position y" in line and line.endswith("[E004]"), line


def test_all_pictures_of_a_spatial_machine_have_the_elastic_modes(
    twisting_file: Path, data: pictures.ElasticModesData
) -> None:
    """`--kind all` and the report draw the elastic modes beside the others (figures.draw_all, _pages, svgs)."""
    every = pictures.pictures(dgvib.load(twisting_file))
    assert every.elastic is not None and every.elastic.names == data.names
    assert pictures.picture(dgvib.load(twisting_file), "elastic").names == data.names  # type: ignore[union-attr]


def test_help_lists_the_elastic_kind() -> None:
    result = _invoke("plot", "--help")
    assert result.exit_code == 0
    assert "elastic" in result.stdout and "--kind elastic" in result.stdout
