"""The Campbell diagram and the stiffness map of a machine analysed in space carry what the spatial
checks judge: the six rigid-body modes and the spatial model's bending modes (7 on).

The stiffness data are compared with the spatial model itself (at s = 1), the rigid-only model with
scaled mount stiffness and the spatial model of a machine whose mounts' three stiffnesses are scaled;
the Campbell data with the check's frequencies and its separation checks; a vertical-plane machine's
data with what the functions returned before the spatial modes were added (numbers taken from the
code at that point); the drawn lines with the data; the CLI with a parse of the SVG it writes.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose
from typer.testing import CliRunner

import dgvib
from conftest import PLANE_NINE
from dgvib.analysis import pictures
from dgvib.model.spatial import spatial_set
from dgvib.physics import rigid
from dgvib.plot import figures as plots

pytest.importorskip("matplotlib")

ROOT = Path(__file__).resolve().parents[1]
GENSET = ROOT / "configs" / "genset-9l-720.toml"
INCLINED = ROOT / "configs" / "genset-9l-720-inclined.toml"
RESONANT = ROOT / "configs" / "genset-bending-resonance.toml"

#: The same eigenproblem along two code paths (or of the same matrices summed in another order).
RTOL = 1e-9
#: Mount-stiffness factors away from 1 at which the spatial data are checked. [-]
FACTORS = (0.1, 0.25, 3.0, 10.0)


@pytest.fixture(scope="module", params=[GENSET, INCLINED], ids=["conical", "inclined"])
def spatial_machine(request: pytest.FixtureRequest) -> dgvib.Machine:
    machine = dgvib.load(request.param)
    assert machine.spatial
    return machine


@pytest.fixture(scope="module")
def genset() -> dgvib.Machine:
    return dgvib.load(GENSET)


def _scaled(machine: dgvib.Machine, s: float) -> dgvib.Machine:
    """The machine with every mount's three dynamic stiffnesses times s."""
    keys = ("stiffness", "stiffness_lateral", "stiffness_longitudinal")
    mounts = [m.model_copy(update={k: getattr(m, k) * s for k in keys}) for m in machine.mounts]
    return machine.model_copy(update={"mounts": mounts})


def _by_label(ax, label: str):
    lines = [ln for ln in ax.lines if ln.get_label() == label]
    assert len(lines) == 1, (label, [ln.get_label() for ln in ax.lines])
    return lines[0]


# ---------------------------------------------------------------- stiffness map: data


def test_stiffness_map_at_s_1_is_the_spatial_model(spatial_machine: dgvib.Machine) -> None:
    ss = spatial_set(spatial_machine)
    d = pictures.stiffness_data(spatial_machine)
    assert d.spatial
    one = int(np.flatnonzero(d.scale == 1.0)[0])
    assert d.spatial_hz is not None and d.rigid_body_hz is not None
    assert d.spatial_hz.shape == (d.scale.size, ss.mr.shape[0])
    assert d.rigid_body_hz.shape == (d.scale.size, 6)
    assert_allclose(d.spatial_hz[one], ss.coupled.frequencies_hz, rtol=RTOL)
    assert_allclose(d.rigid_body_hz[one], ss.rigid_body.frequencies_hz, rtol=RTOL)
    assert d.spatial_names == ss.coupled.names and d.rigid_body_names == ss.rigid_body.names
    assert sorted(d.spatial_names[6:]) == sorted(
        [
            *(f"bending {k + 1}" for k in range(ss.bending)),
            *(f"lateral {k + 1}" for k in range(ss.lateral_count)),
            *(f"torsion {k + 1}" for k in range(ss.torsion_count)),
        ]
    )
    assert np.all(np.diff(d.spatial_hz, axis=1) >= 0.0) and np.all(np.diff(d.rigid_body_hz, axis=1) >= 0.0)
    # The vertical-plane curves are still there, unchanged in kind: the reduced model's N + 2.
    assert d.frequencies_hz.shape == (d.scale.size, ss.bending + 2)


def test_rigid_six_scale_as_root_s_of_the_rigid_only_model(spatial_machine: dgvib.Machine) -> None:
    ss = spatial_set(spatial_machine)
    d = pictures.stiffness_data(spatial_machine, scales=[1.0, *FACTORS])
    assert d.rigid_body_hz is not None
    for row, s in enumerate(d.scale):
        reference = rigid.rigid_body_modes(ss.mr[:6, :6], s * ss.kr_undamped[:6, :6])[0]
        assert_allclose(d.rigid_body_hz[row], reference, rtol=RTOL)
        assert_allclose(d.rigid_body_hz[row], np.sqrt(s) * ss.rigid_body.frequencies_hz, rtol=RTOL)


def test_spatial_frequencies_at_s_are_the_spatial_model_of_scaled_mounts(spatial_machine: dgvib.Machine) -> None:
    d = pictures.stiffness_data(spatial_machine, scales=FACTORS)
    assert d.spatial_hz is not None and d.rigid_body_hz is not None
    for row, s in enumerate(FACTORS):
        other = spatial_set(_scaled(spatial_machine, s))  # built from the file's values, not from K
        assert_allclose(d.spatial_hz[row], other.coupled.frequencies_hz, rtol=RTOL)
        assert_allclose(d.rigid_body_hz[row], other.rigid_body.frequencies_hz, rtol=RTOL)
    # The bending modes stiffen with the mounts, but less than the rigid body: √s is the rigid body's.
    assert np.all(np.diff(d.spatial_hz[:, 6:], axis=0) > 0.0)
    assert np.all(d.spatial_hz[-1, 6:] / d.spatial_hz[0, 6:] < np.sqrt(FACTORS[-1] / FACTORS[0]))


def test_the_stiffness_map_shows_where_the_highest_rigid_body_mode_fails_isolation(genset: dgvib.Machine) -> None:
    """The designer's case: the highest rigid-body mode (I206) reaches f_rotor / ratio at s* = (limit / f_6)²;
    the check of the machine with its mounts scaled just below and just above s* passes and fails I206."""
    d = pictures.stiffness_data(genset)
    assert d.rigid_body_hz is not None
    one = int(np.flatnonzero(d.scale == 1.0)[0])
    top = float(d.rigid_body_hz[one, 5])
    assert top < d.isolation_hz  # the design passes
    limit = (d.isolation_hz / top) ** 2
    crossing = float(np.interp(d.isolation_hz, d.rigid_body_hz[:, 5], d.scale))
    assert crossing == pytest.approx(limit, rel=2e-3)  # the drawn curve, between its points
    # The vertical-plane model's curves stay below the limit there: the map without the spatial modes hid it.
    assert all(np.interp(limit, d.scale, d.frequencies_hz[:, j]) < d.isolation_hz for j in (0, 1))
    for factor, status in ((0.99, "pass"), (1.01, "fail")):
        result = dgvib.analyse(_scaled(genset, factor * limit))
        [check] = [c for c in result.checks if c.code == "I206"]
        assert check.status == status, (factor, check)


# ---------------------------------------------------------------- stiffness map: drawing


def test_stiffness_map_draws_the_spatial_modes_and_the_vertical_plane_in_grey(genset: dgvib.Machine) -> None:
    d = pictures.stiffness_data(genset)
    assert d.rigid_body_hz is not None and d.spatial_hz is not None
    ax = plots.draw_stiffness(d).axes[0]
    for k, name in enumerate(d.rigid_body_names):
        drawn = _by_label(ax, f"rigid-body mode {k + 1} ({name})")
        assert_allclose(drawn.get_xdata(), d.scale)
        assert_allclose(drawn.get_ydata(), d.rigid_body_hz[:, k])
        assert drawn.get_color() == f"C{k}"  # the rigid-body picture's colour of the mode
    bending = []
    for j in range(6, d.spatial_hz.shape[1]):
        drawn = _by_label(ax, f"spatial coupled mode {j + 1} ({d.spatial_names[j]} at s = 1)")
        assert_allclose(drawn.get_ydata(), d.spatial_hz[:, j])
        bending.append(drawn.get_color())
    assert len(set(bending)) == len(bending) and not set(bending) & {f"C{k}" for k in range(6)}
    for j, name in enumerate(d.names):
        drawn = _by_label(ax, f"coupled {j + 1} ({name} at s = 1)")
        assert_allclose(drawn.get_ydata(), d.frequencies_hz[:, j])
        assert drawn.get_color() == plots.PLANE_COLOUR and drawn.get_linestyle() == "--"
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    third = d.spatial_names.index("bending 3")
    assert "rigid-body mode 6 (roll)" in legend and f"spatial coupled mode {third + 1} (bending 3 at s = 1)" in legend
    assert not any(t.startswith("coupled ") for t in legend)  # one grey entry for the vertical plane
    assert [t for t in legend if t.startswith("vertical-plane model")]
    one = int(np.flatnonzero(d.scale == 1.0)[0])
    values = {t.get_text() for t in ax.texts}
    assert {f"{f:.2f} Hz" for f in (*d.rigid_body_hz[one], *d.spatial_hz[one, 6:])} <= values
    assert "in space" in ax.get_title(loc="left")
    # Every drawn curve is inside the axes.
    low, high = ax.get_ylim()
    assert low < d.rigid_body_hz.min() and high > d.spatial_hz.max()


# ---------------------------------------------------------------- Campbell diagram


def test_campbell_of_a_spatial_machine_is_the_checks_frequencies(spatial_machine: dgvib.Machine) -> None:
    result = dgvib.analyse(spatial_machine)
    freq = result.frequencies
    d = pictures.interference_data(spatial_machine, result)
    assert d.spatial and d.rigid_count == 6
    # the rigid-body modes, then every coupled mode of the frame's own families in ascending order
    frame_modes = [
        (f, n)
        for f, n in zip(result.rigid_body.coupled_hz, result.rigid_body.coupled_names)
        if n.split()[0] in ("bending", "lateral", "torsion")
    ]
    assert d.natural_hz == (*freq.rigid_body, *(f for f, _ in frame_modes))
    assert d.names == (*freq.rigid_body_names, *(n for _, n in frame_modes))
    assert sorted(d.names[6:]) == sorted(
        (*freq.spatial_bending_names, *freq.spatial_lateral_names, *freq.spatial_torsion_names)
    )
    ss = spatial_set(spatial_machine)
    assert_allclose(d.natural_hz[:6], ss.rigid_body.frequencies_hz, rtol=RTOL)
    assert_allclose(d.natural_hz[6:], ss.coupled.frequencies_hz[6:], rtol=RTOL)
    # The default analysis: the same numbers without a result given.
    assert pictures.interference_data(spatial_machine).natural_hz == pytest.approx(d.natural_hz, rel=RTOL)
    _crossings_are_the_spatial_separation_checks(d, result)


def _crossings_are_the_spatial_separation_checks(d: pictures.InterferenceData, result: dgvib.Result) -> None:
    """Every order line meets every drawn mode up to the axis' end, and in the band exactly where S30x/S310 fail."""
    top = float(d.rpm[-1])
    expected = sorted(
        (60.0 * f / line.order, f)
        for line in d.lines
        if line.order is not None
        for f in d.natural_hz
        if 60.0 * f / line.order <= top
    )
    assert_allclose([c.rpm for c in d.crossings], [e[0] for e in expected], rtol=1e-15)
    assert [c.natural_hz for c in d.crossings] == [e[1] for e in expected]
    spatial = {(c.frequency_hz, c.excitation): c.status for c in result.checks if c.code.startswith("S3")}
    for c in d.crossings:
        assert c.in_band == (spatial[(c.natural_hz, c.excitation.split(", ")[0])] == "fail"), c


def test_campbell_marks_a_rigid_body_mode_in_the_operating_band(genset: dgvib.Machine) -> None:
    """Mounts so stiff that the highest rigid-body mode lies at the rotor frequency: its crossing with
    1× is in the band, as the check S306 fails, and drawn as a resonance."""
    first = spatial_set(genset).rigid_body.frequencies_hz[5]
    machine = _scaled(genset, (genset.rotor.speed / 60.0 / first) ** 2)
    result = dgvib.analyse(machine)
    d = pictures.interference_data(machine, result)
    danger = [c for c in d.crossings if c.in_band]
    assert (d.names[5], 1.0) in [(c.mode, c.order) for c in danger]
    _crossings_are_the_spatial_separation_checks(d, result)
    ax = plots.draw_interference(d).axes[0]
    red = _by_label(ax, "crossing IN the operating band (resonance)")
    assert_allclose(red.get_xdata(), [c.rpm for c in danger])


def test_campbell_draws_the_spatial_modes_not_the_vertical_ones(genset: dgvib.Machine) -> None:
    result = dgvib.analyse(genset)
    d = pictures.interference_data(genset, result)
    ax = plots.draw_interference(d).axes[0]
    flat = [float(ln.get_ydata()[0]) for ln in ax.lines if len(ln.get_ydata()) == 2 and np.ptp(ln.get_ydata()) == 0]
    for f in d.natural_hz:
        assert any(np.isclose(f, g, rtol=0, atol=0) for g in flat), f
    # The vertical-plane model's bending 3 (162.7 Hz in the example) is not drawn; S310's (147.4 Hz) is.
    vertical = result.frequencies.coupled[-1]
    assert not any(np.isclose(vertical, g, rtol=1e-6) for g in flat)
    texts = [t.get_text() for t in ax.texts]
    for j, (f, name) in enumerate(zip(d.natural_hz, d.names)):
        kind = "rigid-body mode" if j < 6 else "spatial coupled mode"
        label = f"{kind} {j + 1} ({name}), {f:.2f} Hz"
        assert label in texts, (label, texts)
    # The labels name the modes as the checks do.
    named = {c.frequency_name for c in result.checks if c.code.startswith(("S30", "S310", "S311", "S312"))}
    assert named == {t.rsplit(",", 1)[0] for t in texts if t.startswith(("rigid-body mode", "spatial coupled mode"))}
    assert "in space" in ax.get_title(loc="left") and "replace" in ax.get_title(loc="left")


# ---------------------------------------------------------------- vertical plane: unchanged

#: What interference_data and stiffness_data returned for two vertical-plane machines before the spatial
#: modes were added (commit dcf91dd): natural frequencies [Hz] and names, the crossings (excitation, order,
#: mode, f [Hz], rpm, in band), the stiffness map's rows at s = 0.1, 1, 10 and its column sums [Hz].
BEFORE = {
    RESONANT: {
        "natural_hz": (3.9038454486928567, 4.000638791292938, 13.034395648076856, 40.45489803373253, 70.85498905199456),
        "next_full_fe_hz": 121.78730147251018,
        "crossings": [
            ("firing order", 4.5, "pitch", 3.9038454486928567, 52.051272649238086, False),
            ("firing order", 4.5, "bounce", 4.000638791292938, 53.34185055057251, False),
            ("2nd-order free couple", 2.0, "pitch", 3.9038454486928567, 117.1153634607857, False),
            ("2nd-order free couple", 2.0, "bounce", 4.000638791292938, 120.01916373878815, False),
            ("firing order", 4.5, "bending", 13.034395648076856, 173.79194197435808, False),
            ("rotor 1×", 1.0, "pitch", 3.9038454486928567, 234.2307269215714, False),
            ("rotor 1×", 1.0, "bounce", 4.000638791292938, 240.0383274775763, False),
            ("2nd-order free couple", 2.0, "bending", 13.034395648076856, 391.03186944230566, False),
            ("firing order", 4.5, "bending 2", 40.45489803373253, 539.3986404497671, False),
            ("rotor 1×", 1.0, "bending", 13.034395648076856, 782.0637388846113, True),
        ],
        "rows": {
            0.1: [1.2346806297565467, 1.2661207910802388, 12.348793341333428, 40.233947582076745, 70.74457277518887],
            1.0: [3.9038454486928567, 4.000638791292938, 13.034395648076856, 40.45489803373253, 70.85498905199456],
            10.0: [12.327030333012196, 12.569199793995232, 18.571249279721897, 42.615381324849295, 71.9520787341053],
        },
        "sums": [489.1167703993248, 500.40331280566454, 1392.2936103577472, 4114.66959887114, 7170.88907426203],
        "mount_stiffness": 1.8e6,
    },
    PLANE_NINE: {
        "natural_hz": (4.064472441120833, 4.119208843854388, 33.02481229450529, 88.74967647034306, 162.7198954738228),
        "next_full_fe_hz": 262.2096139824998,
        "crossings": [
            ("firing order", 4.5, "pitch", 4.064472441120833, 54.1929658816111, False),
            ("firing order", 4.5, "bounce", 4.119208843854388, 54.92278458472517, False),
            ("2nd-order free couple", 2.0, "pitch", 4.064472441120833, 121.93417323362497, False),
            ("2nd-order free couple", 2.0, "bounce", 4.119208843854388, 123.57626531563163, False),
            ("rotor 1×, 1st-order free couple", 1.0, "pitch", 4.064472441120833, 243.86834646724995, False),
            ("rotor 1×, 1st-order free couple", 1.0, "bounce", 4.119208843854388, 247.15253063126326, False),
            ("firing order", 4.5, "bending", 33.02481229450529, 440.33083059340385, False),
        ],
        "rows": {
            0.1: [1.2853330102744691, 1.3026181241284756, 32.76749764429504, 88.65668419643474, 162.6775221000224],
            1.0: [4.064472441120833, 4.119208843854388, 33.02481229450529, 88.74967647034306, 162.7198954738228],
            10.0: [12.849595027729306, 13.025103005026926, 35.49534613175493, 89.67467465191562, 163.14319410539287],
        },
        "sums": [509.4282715975928, 516.3188257615661, 3368.4819030418207, 8975.969408057972, 16440.310726116975],
        "mount_stiffness": 2.6e6,
    },
}


@pytest.mark.parametrize("path", list(BEFORE), ids=["resonant", "plane-nine"])
def test_a_vertical_plane_machines_pictures_are_unchanged(path: Path) -> None:
    before = BEFORE[path]
    machine = dgvib.load(path)
    assert not machine.spatial
    result = dgvib.analyse(machine)
    names = ("pitch", "bounce", "bending", "bending 2", "bending 3")
    c = pictures.interference_data(machine, result)
    assert not c.spatial and c.rigid_count == 0 and c.names == names
    assert_allclose(c.natural_hz, before["natural_hz"], rtol=RTOL)
    assert c.next_full_fe_hz == pytest.approx(before["next_full_fe_hz"], rel=RTOL)
    assert_allclose(c.rpm, [0.0, 900.0])
    got = [(x.excitation, x.order, x.mode, x.in_band) for x in c.crossings]
    assert got == [(e, o, m, b) for e, o, m, _, _, b in before["crossings"]]
    assert_allclose([x.natural_hz for x in c.crossings], [e[3] for e in before["crossings"]], rtol=RTOL)
    assert_allclose([x.rpm for x in c.crossings], [e[4] for e in before["crossings"]], rtol=RTOL)

    s = pictures.stiffness_data(machine, result)
    assert not s.spatial and s.rigid_body_hz is None and s.spatial_hz is None
    assert s.rigid_body_names == () and s.spatial_names == () and s.names == names
    assert s.scale.size == 101 and s.mount_stiffness == pytest.approx(before["mount_stiffness"])
    for factor, row in before["rows"].items():
        assert_allclose(s.frequencies_hz[int(np.argmin(np.abs(s.scale - factor)))], row, rtol=RTOL)
    assert_allclose(s.frequencies_hz.sum(axis=0), before["sums"], rtol=RTOL)

    # Drawn as before: the coupled modes in their colours, labelled as before, no grey family.
    ax = plots.draw_stiffness(s).axes[0]
    for j, name in enumerate(names):
        assert _by_label(ax, f"coupled {j + 1} ({name} at s = 1)").get_color() == f"C{j}"
    assert not [t for t in (x.get_text() for x in ax.get_legend().get_texts()) if "vertical-plane" in t]
    assert ax.get_title(loc="left") == "Stiffness map: natural frequencies vs mount stiffness (frame unchanged)"
    ax = plots.draw_interference(c).axes[0]
    texts = [t.get_text() for t in ax.texts]
    assert all(f"coupled {j + 1} ({n}), {f:.2f} Hz" in texts for j, (n, f) in enumerate(zip(names, c.natural_hz)))
    assert ax.get_title(loc="left") == "Interference (Campbell) diagram: natural frequencies vs excitations"


# ---------------------------------------------------------------- all pictures, CLI


def test_all_pictures_share_one_spatial_set(genset: dgvib.Machine) -> None:
    data = pictures.pictures(genset, sweep=None, sweep_points=9)
    assert data.rigid is not None and data.stiffness.rigid_body_hz is not None
    one = int(np.flatnonzero(data.stiffness.scale == 1.0)[0])
    assert_allclose(data.stiffness.rigid_body_hz[one], data.rigid.frequencies_hz, rtol=RTOL)
    assert_allclose(data.interference.natural_hz[:6], data.rigid.frequencies_hz, rtol=RTOL)
    assert set(plots.svgs(data)) == {"modes", "response", "interference", "stiffness", "rigid", "elastic"}


def _invoke(*args: object):
    from dgvib.cli import app

    result = CliRunner().invoke(app, [str(a) for a in args])
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(result.exception)
    return result


@pytest.mark.parametrize("kind", ["stiffness", "interference"])
def test_plot_of_a_spatial_machine_writes_a_valid_svg(tmp_path: Path, kind: str) -> None:
    target = tmp_path / f"{kind}.svg"
    result = _invoke("plot", "--kind", kind, GENSET, "-o", target)
    assert result.exit_code == 0, result.stderr
    assert result.stdout == "" and result.stderr.strip() == f"wrote {target}"
    text = target.read_text(encoding="utf-8")
    root = ET.fromstring(text)  # well-formed XML
    assert root.tag == "{http://www.w3.org/2000/svg}svg"
    assert text.count('<g id="axes_') >= 1
