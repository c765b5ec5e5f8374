"""The rigid-body picture of a spatial machine: its data are the spatial model's six modes, the drawn
outline moves by the rigid transform u + θ × d, and `dgvib plot --kind rigid` draws it (or refuses a
machine analysed in the vertical plane); the all-pictures figure, PDF and inline SVGs carry it only
for a spatial machine."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose
from typer.testing import CliRunner

import dgvib
from conftest import PLANE_NINE
from dgvib.analysis import pictures
from dgvib.analysis.runup import sweep
from dgvib.model.spatial import spatial_set
from dgvib.plot import figures as plots
from dgvib.plot.rigid import draw_rigid

pytest.importorskip("matplotlib")

ROOT = Path(__file__).resolve().parents[1]
INCLINED = ROOT / "configs" / "genset-9l-720-inclined.toml"
GENSET = PLANE_NINE  # a vertical-plane machine

#: The same eigenproblem solved along two code paths: round-off only.
RTOL = 1e-12


@pytest.fixture(scope="module")
def inclined() -> dgvib.Machine:
    return dgvib.load(INCLINED)


@pytest.fixture(scope="module")
def genset() -> dgvib.Machine:
    return dgvib.load(GENSET)


@pytest.fixture(scope="module")
def data(inclined: dgvib.Machine) -> pictures.RigidModesData:
    d = pictures.rigid_modes_data(inclined)
    assert d is not None
    return d


def _cross(theta: np.ndarray, d: np.ndarray) -> np.ndarray:
    """θ × d written out by components, for (3,) θ and (n, 3) d: independent of numpy's cross."""
    tx, ty, tz = theta
    dx, dy, dz = d[:, 0], d[:, 1], d[:, 2]
    return np.stack([ty * dz - tz * dy, tz * dx - tx * dz, tx * dy - ty * dx], axis=1)


def _segments(ax, gid: str) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """The end points of every line tagged ``gid`` in ``ax``, as drawn."""
    out = []
    for line in ax.get_lines():
        if line.get_gid() == gid:
            xs, ys = (np.asarray(v, dtype=float) for v in line.get_data())
            out.append(((float(xs[0]), float(ys[0])), (float(xs[1]), float(ys[1]))))
    return out


# ---------------------------------------------------------------- data


def test_six_modes_are_the_spatial_rigid_body(inclined: dgvib.Machine, data: pictures.RigidModesData) -> None:
    ss = spatial_set(inclined)
    rb = ss.rigid_body
    assert data.frequencies_hz.shape == (6,) and data.shapes.shape == (6, 6)
    assert_allclose(data.frequencies_hz, rb.frequencies_hz, rtol=RTOL)
    assert data.names == rb.names and sorted(data.names) == sorted(("surge", "sway", "bounce", "roll", "pitch", "yaw"))
    assert_allclose(data.shapes, rb.shapes, rtol=1e-9, atol=1e-12)
    # The frequencies of the check's result too.
    result = dgvib.analyse(inclined)
    assert result.rigid_body is not None
    assert_allclose(data.frequencies_hz, result.rigid_body.frequencies_hz, rtol=1e-9)
    # The outline: the frame's stations, the mounts' largest |y|, the mount plane to twice the centre's height.
    assert_allclose(data.mounts, ss.positions, rtol=0)
    assert_allclose(data.centre, ss.centre, rtol=0)
    assert data.x_range == (inclined.frame.stations[0], inclined.frame.stations[-1])
    assert data.half_width == pytest.approx(0.85)
    assert data.z_range == pytest.approx((0.0, 2.0 * ss.centre[2]))
    assert data.corners.shape == (8, 3) and len(data.edges) == 12
    for i, j in data.edges:  # each edge joins corners that differ in one coordinate
        assert int(np.count_nonzero(data.corners[i] != data.corners[j])) == 1
    assert data.size == pytest.approx(max(2 * 0.85, 2.0 * ss.centre[2]))


def test_displaced_corners_are_the_rigid_transform(data: pictures.RigidModesData) -> None:
    for k in range(6):
        q = data.scale[k] * data.shapes[:, k]
        d = data.corners - data.centre
        expected = data.corners + q[:3] + _cross(q[3:], d)
        assert_allclose(data.displaced_corners[k], expected, rtol=1e-13, atol=1e-13)
        moved = data.mounts + q[:3] + _cross(q[3:], data.mounts - data.centre)
        assert_allclose(data.displaced_mounts[k], moved, rtol=1e-13, atol=1e-13)
        assert_allclose(data.displaced_centre[k], data.centre + q[:3], rtol=1e-13)
        # Scaled so that the farthest corner moves the stated fraction of the set's size.
        farthest = np.max(np.linalg.norm(data.displaced_corners[k] - data.corners, axis=1))
        assert farthest == pytest.approx(data.fraction * data.size, rel=1e-12)


def test_rigid_motion_by_hand() -> None:
    """A pure roll θ_x lifts the port side (+y) and moves the top toward starboard (−y); yaw moves +x to port."""
    centre = np.array([1.0, 0.0, 0.5])
    points = np.array([[1.0, 1.0, 0.5], [1.0, 0.0, 1.5], [3.0, 0.0, 0.5]])
    roll = pictures.rigid_motion(np.array([0.0, 0.0, 0.0, 0.01, 0.0, 0.0]), points, centre)
    assert_allclose(roll, [[0.0, 0.0, 0.01], [0.0, -0.01, 0.0], [0.0, 0.0, 0.0]], atol=1e-15)
    yaw = pictures.rigid_motion(np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.01]), points, centre)
    assert_allclose(yaw, [[-0.01, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.02, 0.0]], atol=1e-15)
    rng = np.random.default_rng(1)
    q, p = rng.normal(size=6), rng.normal(size=(5, 3))
    assert_allclose(pictures.rigid_motion(q, p, centre), q[:3] + _cross(q[3:], p - centre), rtol=1e-14)


def test_drawn_outline_is_the_displaced_box(data: pictures.RigidModesData) -> None:
    fig = draw_rigid(data)
    axes = list(fig.axes)
    assert len(axes) == 12
    for k in range(6):
        plan, end = axes[2 * k], axes[2 * k + 1]
        title = f"{k + 1} {data.names[k]} {data.frequencies_hz[k]:.2f} Hz"
        assert plan.get_title(loc="left") == title and end.get_title(loc="left") == title
        assert "plan" in plan.get_title(loc="right") and "+x" in end.get_title(loc="right")
        for ax, (a, b) in ((plan, (0, 1)), (end, (1, 2))):
            moved = data.displaced_corners[k]
            drawn = _segments(ax, "displaced")
            expected = [((moved[i, a], moved[i, b]), (moved[j, a], moved[j, b])) for i, j in data.edges]
            assert_allclose(np.asarray(drawn), np.asarray(expected), rtol=0, atol=0)
            rest = _segments(ax, "at rest")
            assert_allclose(
                np.asarray(rest),
                np.asarray(
                    [
                        ((data.corners[i, a], data.corners[i, b]), (data.corners[j, a], data.corners[j, b]))
                        for i, j in data.edges
                    ]
                ),
                rtol=0,
            )
            mounts = [ln for ln in ax.get_lines() if ln.get_gid() == "mounts"]
            assert len(mounts) == 1
            assert_allclose(mounts[0].get_xdata(), data.mounts[:, a])
            assert_allclose(mounts[0].get_ydata(), data.mounts[:, b])
        # To scale in both views.
        assert plan.get_aspect() == 1.0 and end.get_aspect() == 1.0


def test_one_picture_of_kind_rigid(inclined: dgvib.Machine, data: pictures.RigidModesData) -> None:
    d = pictures.picture(inclined, "rigid")
    assert type(d) is pictures.RigidModesData and d.picture == "rigid"
    assert_allclose(d.displaced_corners, data.displaced_corners, rtol=0)
    assert plots.render(d, "svg") == plots.to_bytes(draw_rigid(d), "svg")


# ---------------------------------------------------------------- vertical plane


def test_a_vertical_plane_machine_has_no_rigid_picture(genset: dgvib.Machine) -> None:
    assert not genset.spatial
    assert pictures.rigid_modes_data(genset) is None
    with pytest.raises(dgvib.InputError) as caught:
        pictures.picture(genset, "rigid")
    assert caught.value.code == "E004" and caught.value.key == "mounts" and "y" in caught.value.message


def _invoke(*args: object):
    from dgvib.cli import app

    result = CliRunner().invoke(app, [str(a) for a in args])
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(result.exception)
    return result


def test_plot_rigid_of_a_vertical_plane_machine_exits_2(tmp_path: Path) -> None:
    target = tmp_path / "rigid.svg"
    result = _invoke("plot", "--kind", "rigid", GENSET, "-o", target)
    assert result.exit_code == 2 and not target.exists()
    line = result.stderr.strip()
    assert len(line.splitlines()) == 1, line
    assert line.startswith(f"dgvib: {GENSET}") and "mounts: " in line and "spatial" in line, line
    assert "give every [[mounts]] entry its lateral position y" in line and line.endswith("[E004]"), line


def test_plot_rigid_writes_a_valid_svg(tmp_path: Path) -> None:
    target = tmp_path / "rigid.svg"
    result = _invoke("plot", "--kind", "rigid", INCLINED, "-o", target)
    assert result.exit_code == 0, result.stderr
    assert result.stderr.strip() == f"wrote {target}"
    text = target.read_text(encoding="utf-8")
    root = ET.fromstring(text)  # well-formed XML
    assert root.tag == "{http://www.w3.org/2000/svg}svg"
    assert text.count('<g id="axes_') == 12  # six modes, two views each


def test_help_lists_the_rigid_kind() -> None:
    result = _invoke("plot", "--help")
    assert result.exit_code == 0
    assert "rigid" in result.stdout and "--kind rigid" in result.stdout


# ---------------------------------------------------------------- all pictures, inline SVG


@pytest.fixture(scope="module")
def spatial_pictures(inclined: dgvib.Machine) -> pictures.Pictures:
    return pictures.pictures(inclined, sweep=sweep(inclined, points=9))


def test_svgs_have_rigid_only_for_a_spatial_machine(spatial_pictures: pictures.Pictures, genset: dgvib.Machine) -> None:
    assert spatial_pictures.rigid is not None
    found = plots.svgs(spatial_pictures)
    assert set(found) == {"modes", "response", "interference", "stiffness", "rigid", "elastic"}
    assert found["rigid"].startswith('<svg class="dgvib-rigid"') and 'id="dgvib-rigid-' in found["rigid"]
    vertical = pictures.pictures(genset, sweep=sweep(genset, points=9))
    assert vertical.rigid is None
    assert not {"rigid", "elastic"} & set(plots.svgs(vertical))


def test_all_pictures_carry_the_rigid_modes_of_a_spatial_machine(spatial_pictures: pictures.Pictures) -> None:
    fig = plots.draw_all(spatial_pictures)
    assert len(fig.subfigs) == 3  # the four, the rigid-body modes and the elastic modes beside them
    four, side, elastic = fig.subfigs
    assert len(four.subfigs) == 4 and len(side.axes) == 12 and elastic.axes
    pdf = plots.render(spatial_pictures, "pdf")
    assert len(re.findall(rb"/Type\s*/Page\b", pdf)) == 6  # the four, the rigid-body and the elastic modes
