"""The pictures and the HTML report: the plotted data equal the computed data, and the commands work.

The data functions of :mod:`dgvib.analysis.pictures` are compared with the
analysis they draw (BendingModes, the reduced eigenproblem, Sweep, Result, an
independent analyse of a scaled machine, a decomposition); the Figures drawn by
:mod:`dgvib.plot` are checked to carry exactly those arrays, and the drawing
code to start no analysis; the HTML page is checked to be self-contained and
escaped; the `plot` and `report` commands run on a throwaway typer app (the
main app registers them separately).
"""

from __future__ import annotations

import ast
import re
import sys
from collections import Counter
from html import escape
from pathlib import Path

import numpy as np
import pytest
import typer
from numpy.testing import assert_allclose
from typer.testing import CliRunner

import dgvib
from dgvib.analysis import pictures
from dgvib.analysis.result import ROTOR
from dgvib.analysis.runup import sweep
from dgvib.cli.common import plot_extra_hint
from dgvib.model import mounted
from dgvib.physics import reduced
from dgvib.plot import figures as plots
from dgvib.plot.layout import spread

pytest.importorskip("matplotlib")

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "dgvib"
GENSET = ROOT / "configs" / "genset-9l-720.toml"
RESONANT = ROOT / "configs" / "genset-bending-resonance.toml"
UNIFORM = ROOT / "configs" / "uniform-beam.toml"
BAD = ROOT / "tests" / "data" / "bad" / "unknown-key-typo.toml"
PAPER = ROOT / "configs" / "measurements" / "paper-720rpm.csv"

#: Round-off of the same numbers computed along two code paths (eigen solves of
#: matrices with condition ~1e6 after mass scaling): far below any plotted digit.
RTOL = 1e-10


@pytest.fixture(scope="module")
def genset() -> dgvib.Machine:
    return dgvib.load(GENSET)


@pytest.fixture(scope="module")
def resonant() -> dgvib.Machine:
    return dgvib.load(RESONANT)


@pytest.fixture(scope="module")
def resonant_result(resonant: dgvib.Machine) -> dgvib.Result:
    return dgvib.analyse(resonant)


@pytest.fixture(scope="module")
def resonant_sweep(resonant: dgvib.Machine):
    return sweep(resonant, points=9)


def _by_label(ax, label: str):
    lines = [ln for ln in ax.lines if ln.get_label() == label]
    assert len(lines) == 1, [ln.get_label() for ln in ax.lines]
    return lines[0]


# ---------------------------------------------------------------- modes


def test_modes_g_is_the_bending_mode(genset: dgvib.Machine) -> None:
    ms = mounted.mounted_set(genset)
    d = pictures.modes_data(genset, mounted=ms)
    assert_allclose(d.g, ms.modes.at(d.x), rtol=0, atol=1e-14)
    assert_allclose(d.bending_hz, np.sqrt(ms.modes.C / ms.modes.M) / (2 * np.pi), rtol=RTOL)
    # The frame from end to end, mounts and FE nodes included exactly.
    assert d.x[0] == genset.frame.stations[0] and d.x[-1] == genset.frame.stations[-1]
    assert set(ms.mount_x) <= set(d.x) and set(ms.modes.model.nodes) <= set(d.x)
    # g = 0 at the nodes drawn.
    assert_allclose(ms.modes.at(d.nodes)[:, 0], 0.0, atol=1e-3)
    assert d.g_at_rotor == pytest.approx(float(ms.modes.at([genset.rotor.x])[0, 0]))


def test_coupled_shapes_are_the_eigenvectors(genset: dgvib.Machine) -> None:
    ms = mounted.mounted_set(genset)
    result = dgvib.analyse(genset)
    d = pictures.modes_data(genset, result, mounted=ms)
    p, vectors = reduced.natural_frequencies(ms.kr_undamped, ms.mr)
    assert_allclose(d.frequencies_hz, result.frequencies.coupled, rtol=RTOL)
    assert_allclose(d.frequencies_hz, p / (2 * np.pi), rtol=RTOL)
    assert d.names == tuple(m.name for m in result.modes)
    at_mounts = np.searchsorted(d.x, ms.mount_x)
    for j in range(p.size):
        # The drawn shape at the mounts is the eigenvector's deflection, scaled to max|y| = 1 over the frame.
        y = ms.deflection(vectors[:, j], ms.mount_x).real
        y_all = ms.deflection(vectors[:, j], d.x).real
        scale = 1.0 / y_all[np.argmax(np.abs(y_all))]
        assert_allclose(d.shapes[at_mounts, j], scale * y, rtol=1e-12, atol=1e-14)
        assert_allclose(
            ms.deflection(d.amplitudes[:, j], ms.mount_x).real, d.shapes[at_mounts, j], rtol=1e-12, atol=1e-14
        )
        assert np.max(np.abs(d.shapes[:, j])) == pytest.approx(1.0) and d.shapes[:, j].max() == pytest.approx(1.0)


def test_more_bending_modes_are_drawn(resonant: dgvib.Machine) -> None:
    machine = resonant.model_copy(update={"model": resonant.model.model_copy(update={"bending_modes": 2})})
    result = dgvib.analyse(machine)
    d = pictures.modes_data(machine, result, points=101)
    assert d.g.shape == (d.x.size, 2) and d.shapes.shape == (d.x.size, 4)
    assert d.names == ("pitch", "bounce", "bending", "bending 2")
    fig = plots.draw_modes(d)
    ax_g, ax_y = fig.axes[1], fig.axes[2]
    g_lines = [ln for ln in ax_g.lines if ln.get_label().startswith("g_")]
    assert len(g_lines) == 2
    for k, ln in enumerate(g_lines):
        assert_allclose(ln.get_xdata(), d.x)
        assert_allclose(ln.get_ydata(), d.g[:, k])
    shape_lines = [ln for ln in ax_y.lines if ln.get_label().startswith("coupled")]
    assert len(shape_lines) == 4
    for j, ln in enumerate(shape_lines):
        assert f"{d.frequencies_hz[j]:.2f} Hz" in ln.get_label() and d.names[j] in ln.get_label()
        assert_allclose(ln.get_ydata(), d.shapes[:, j])


# ---------------------------------------------------------------- response


def test_response_data_is_the_sweep(resonant_sweep) -> None:
    d = pictures.response_data(resonant_sweep)
    assert_allclose(d.rpm, resonant_sweep.rpm)
    assert_allclose(d.largest, resonant_sweep.largest, rtol=1e-15)
    assert_allclose(d.per_location, resonant_sweep.displacement, rtol=1e-15)
    assert_allclose(d.natural_rpm, 60.0 * np.array(resonant_sweep.natural_frequencies))
    assert d.band_rpm == pytest.approx((720 * 0.8, 720 * 1.2))
    assert [p.rpm for p in d.peaks] == [p.rpm for p in resonant_sweep.peaks]
    assert_allclose([p.amplitude for p in d.peaks], [p.amplitude for p in resonant_sweep.peaks])

    fig = plots.draw_response(d)
    ax = fig.axes[0]
    largest = _by_label(ax, "largest along the frame")
    assert_allclose(largest.get_xdata(), resonant_sweep.rpm)
    assert_allclose(largest.get_ydata(), d.largest * 1e6)  # drawn in µm
    assert ax.get_yscale() == "log"
    # The bending resonance of this design (≈ 782 rpm) is drawn inside the operating band.
    bending = [ln for ln in ax.lines if "bending" in str(ln.get_label())]
    assert bending and all(d.band_rpm[0] < ln.get_xdata()[0] < d.band_rpm[1] for ln in bending)
    texts = [t.get_text() for t in ax.texts]
    assert any("coupled 3 (bending)" in t and "rpm" in t for t in texts)


# ---------------------------------------------------------------- Campbell


def test_crossings_are_natural_frequency_times_60_over_order(resonant: dgvib.Machine, resonant_result) -> None:
    d = pictures.interference_data(resonant, resonant_result)
    orders = {line.order for line in d.lines if line.order is not None}
    assert orders == {1.0, 2.0, 4.5}
    expected = sorted(
        (60.0 * f / o, f) for o in orders for f in resonant_result.frequencies.coupled if 60.0 * f / o <= 1.25 * 720
    )
    assert_allclose([c.rpm for c in d.crossings], [e[0] for e in expected], rtol=1e-15)
    assert_allclose([c.natural_hz for c in d.crossings], [e[1] for e in expected], rtol=0)
    # A crossing in the operating band is exactly a failed separation check of that coupled mode.
    checks = {(c.frequency_hz, c.excitation): c.status for c in resonant_result.checks if c.code.startswith("S2")}
    for c in d.crossings:
        excitation = c.excitation.split(", ")[0]
        assert c.in_band == (checks[(c.natural_hz, excitation)] == "fail"), c
    danger = [c for c in d.crossings if c.in_band]
    assert [(c.mode, c.order) for c in danger] == [("bending", 1.0)]
    assert danger[0].rpm == pytest.approx(60.0 * resonant_result.frequencies.coupled[2])

    fig = plots.draw_interference(d)
    ax = fig.axes[0]
    assert_allclose(ax.get_xlim(), (0.0, 900.0))
    for line in d.lines:
        drawn = _by_label(ax, f"{line.order:g}×: {line.name}")
        assert_allclose(drawn.get_xdata(), d.rpm)
        assert_allclose(drawn.get_ydata(), line.order * d.rpm / 60.0)
    for f in d.natural_hz:
        assert any(np.allclose(ln.get_ydata(), [f, f]) and np.allclose(ln.get_xdata(), d.rpm) for ln in ax.lines)
    red = _by_label(ax, "crossing IN the operating band (resonance)")
    assert_allclose(red.get_xdata(), [c.rpm for c in danger])
    assert_allclose(red.get_ydata(), [c.natural_hz for c in danger])
    dots = _by_label(ax, "crossing outside the operating band")
    assert len(dots.get_xdata()) == len(d.crossings) - len(danger)


def test_excitation_lines_merge_one_order_and_keep_fixed_frequencies(genset: dgvib.Machine) -> None:
    lines = pictures.excitation_lines(genset)
    by_order = {line.order: line.name for line in lines if line.order is not None}
    assert by_order[1.0] == f"{ROTOR}, 1st-order free couple"  # one line for both
    fixed = [line for line in lines if line.order is None]
    assert [(line.frequency_hz, line.name) for line in fixed] == [(120.0, "twice line frequency (60 Hz grid)")]
    assert_allclose(fixed[0].at(np.array([0.0, 900.0])), [120.0, 120.0])
    d = pictures.interference_data(genset)
    assert not any(c.in_band for c in d.crossings)  # the passing design


# ---------------------------------------------------------------- stiffness map


def _scaled_mounts(machine: dgvib.Machine, s: float) -> dgvib.Machine:
    mounts = [m.model_copy(update={"stiffness": m.stiffness * s}) for m in machine.mounts]
    return machine.model_copy(update={"mounts": mounts})


def test_stiffness_map_is_the_analysis_of_scaled_mounts(genset: dgvib.Machine) -> None:
    result = dgvib.analyse(genset)
    d = pictures.stiffness_data(genset, result)
    assert d.scale[0] == pytest.approx(0.1) and d.scale[-1] == pytest.approx(10.0) and d.scale.size >= 100
    one = int(np.flatnonzero(d.scale == 1.0)[0])
    assert_allclose(d.frequencies_hz[one], result.frequencies.coupled, rtol=RTOL)
    for s in (0.25, 3.0):
        other = pictures.stiffness_data(genset, result, scales=[s])
        independent = dgvib.analyse(_scaled_mounts(genset, s))
        assert_allclose(other.frequencies_hz[0], independent.frequencies.coupled, rtol=RTOL)
    # Bands: every excitation f_e·(1 ± separation); isolation limit f_rotor / ratio.
    assert [(b.name, b.frequency_hz) for b in d.bands] == [
        (ROTOR, 12.0),
        ("2nd-order free couple", 24.0),
        ("firing order", 54.0),
        ("twice line frequency (60 Hz grid)", 120.0),
    ]
    assert all(
        b.low_hz == pytest.approx(0.8 * b.frequency_hz) and b.high_hz == pytest.approx(1.2 * b.frequency_hz)
        for b in d.bands
    )
    assert d.isolation_hz == pytest.approx(12.0 / 2.5)
    assert d.mount_stiffness == pytest.approx(2.6e6)

    fig = plots.draw_stiffness(d)
    ax = fig.axes[0]
    assert ax.get_xscale() == "log"
    for j, name in enumerate(d.names):
        drawn = _by_label(ax, f"coupled {j + 1} ({name} at s = 1)")
        assert_allclose(drawn.get_xdata(), d.scale)
        assert_allclose(drawn.get_ydata(), d.frequencies_hz[:, j])


def test_rigid_frequencies_scale_as_root_s_when_bending_is_stiff(genset: dgvib.Machine) -> None:
    frame = genset.frame
    stiff = genset.model_copy(
        update={"frame": frame.model_copy(update={"bending_stiffness": [v * 1e4 for v in frame.bending_stiffness]})}
    )
    s = np.array([0.1, 0.5, 1.0, 4.0, 10.0])
    d = pictures.stiffness_data(stiff, scales=s)
    # docs/model.md §7: all C_i × s ⇒ p_T × √s. The rigid modes' coupling to a bending
    # mode 800× higher shifts them by ~(p_T/p)² ≈ 1e-6 at most: rtol 1e-6.
    assert_allclose(d.frequencies_hz[:, :2] / d.frequencies_hz[2, :2], np.sqrt(s)[:, None] * np.ones((1, 2)), rtol=1e-6)


# ---------------------------------------------------------------- figures, files


def test_all_in_one_figure(resonant: dgvib.Machine, resonant_result, resonant_sweep) -> None:
    data = pictures.pictures(resonant, resonant_result, sweep=resonant_sweep)
    assert data.sweep is resonant_sweep
    fig = plots.draw_all(data)
    assert len(fig.subfigs) == 4 and all(sub.axes for sub in fig.subfigs)
    assert len(fig.axes) >= 6  # modes has three, the others one each (plus a secondary axis)
    with pytest.raises(ValueError):
        plots.to_bytes(fig, "jpg")


def test_undamped_machine_draws_all_but_the_response() -> None:
    machine = dgvib.load(UNIFORM)
    data = pictures.pictures(machine)
    assert data.response is None and data.sweep is None and "loss_factor" in data.response_note
    with pytest.raises(dgvib.InputError):  # ModelError
        pictures.picture(machine, "response")
    assert set(plots.svgs(data)) == {"modes", "interference", "stiffness"}


def test_svg_for_inline_html_has_unique_resolvable_ids(resonant: dgvib.Machine, resonant_result) -> None:
    d = pictures.interference_data(resonant, resonant_result)
    a = plots.to_svg(plots.draw_interference(d), "p1")
    b = plots.to_svg(plots.draw_interference(d), "p2")
    for svg in (a, b):
        assert svg.startswith("<svg") and "<!DOCTYPE" not in svg and "<metadata>" not in svg
    ids = Counter(re.findall(r'\bid="([^"]+)"', a + b))
    assert ids and max(ids.values()) == 1
    refs = set(re.findall(r'href="#([^"]+)"', a + b)) | set(re.findall(r"url\(#([^)]+)\)", a + b))
    assert refs and refs <= set(ids)


def test_one_kind_of_picture_is_drawn_from_its_data(resonant: dgvib.Machine, resonant_result, resonant_sweep) -> None:
    kinds = {
        "modes": pictures.ModesData,
        "response": pictures.ResponseData,
        "interference": pictures.InterferenceData,
        "stiffness": pictures.StiffnessData,
    }
    for kind, cls in kinds.items():
        assert type(pictures.picture(resonant, kind, result=resonant_result, sweep=resonant_sweep)) is cls
    d = pictures.picture(resonant, "interference", result=resonant_result)
    same = pictures.interference_data(resonant, resonant_result)
    assert d.crossings == same.crossings and d.lines == same.lines and np.array_equal(d.rpm, same.rpm)
    assert plots.render(d, "svg") == plots.to_bytes(plots.draw_interference(d), "svg")
    with pytest.raises(ValueError, match="unknown kind"):
        pictures.picture(resonant, "campbell", result=resonant_result)  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        plots.draw(resonant_result)  # type: ignore[arg-type]


def test_decomposition_picture_is_the_fit() -> None:
    from dgvib.analysis.decomposition import decompose
    from dgvib.io.survey import load_survey
    from dgvib.plot.measured_shape import draw_decomposition, render_decomposition

    d = decompose(load_survey(PAPER), None, 4.0)
    data = pictures.decomposition_data(d)
    a_phi, a_y, a_alpha = d.result.amplitudes
    assert data.x[0] == 0.0 and data.x[-1] == 4.0 and data.x.size == pictures.DECOMPOSITION_POINTS
    np.testing.assert_array_equal(data.bending, np.real(d.shape_at(data.x) * a_phi))
    np.testing.assert_array_equal(data.rigid, np.real(a_y + (data.x - d.x_ref) * a_alpha))
    assert_allclose(data.total, data.rigid + data.bending, rtol=1e-12, atol=1e-12)
    # Where a measured point lies on the drawn grid, the drawn total is the fitted value there.
    on_grid = np.isin(d.points.x, data.x)
    assert on_grid.sum() >= 3
    at = np.searchsorted(data.x, d.points.x[on_grid])
    assert_allclose(data.total[at], np.real(d.result.fitted[on_grid]), rtol=1e-12)
    np.testing.assert_array_equal(data.measured_x, d.points.x)
    np.testing.assert_array_equal(data.measured, np.real(d.y))
    assert data.values == "signed (in phase)" and data.x_ref == 2.0 and data.x_ref_is == "midpoint"

    ax = draw_decomposition(data).axes[0]
    assert_allclose(_by_label(ax, "fitted total").get_ydata(), data.total, rtol=0)
    assert_allclose(_by_label(ax, "bending part g·A_φ").get_ydata(), data.bending, rtol=0)
    measured = _by_label(ax, "measured")
    assert_allclose(measured.get_xdata(), data.measured_x, rtol=0)
    assert_allclose(measured.get_ydata(), data.measured, rtol=0)
    assert f"R² = {d.result.r2:.3f}" in ax.get_title() and d.unit in ax.get_ylabel()
    png = render_decomposition(data, "png")
    assert png.startswith(b"\x89PNG") and png == render_decomposition(data, "png")


#: What the drawing and page code may import at run time: the result records and each other, no analysis.
#: dgvib.inert: the rule that makes text from files inert (labels, titles), which every renderer uses.
RENDERER_IMPORTS = ("dgvib.analysis.result", "dgvib.plot.", "dgvib.inert", "dgvib.report.wording")


def _runtime_imports(path: Path) -> list[tuple[str, list[str]]]:
    """(module, names) of every import of ``path`` outside ``if TYPE_CHECKING:`` blocks."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    typing_only = {
        id(n)
        for node in ast.walk(tree)
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)
        for n in ast.walk(node)
    }
    out: list[tuple[str, list[str]]] = []
    for node in ast.walk(tree):
        if id(node) in typing_only:
            continue
        if isinstance(node, ast.ImportFrom) and node.module:
            out.append((node.module, [a.name for a in node.names]))
        elif isinstance(node, ast.Import):
            out += [(a.name, []) for a in node.names]
    return out


def test_renderers_start_no_analysis() -> None:
    """plot/ and the HTML page import nothing that computes (the data they draw are type hints only)."""
    files = [*sorted((SRC / "plot").glob("*.py")), SRC / "report" / "html.py"]
    assert len(files) >= 5
    for path in files:
        for module, _ in _runtime_imports(path):
            assert not module.startswith("dgvib") or module.startswith(RENDERER_IMPORTS), (path.name, module)
    # The data side needs no matplotlib and no drawing code at all.
    data_side = [m for m, _ in _runtime_imports(SRC / "analysis" / "pictures.py")]
    assert not [m for m in data_side if m.startswith(("matplotlib", "dgvib.plot", "dgvib.report"))]


def test_spread_keeps_labels_apart_and_in_range() -> None:
    out = spread([0.50, 0.505, 0.51, 0.9, 0.99], 0.05, 0.0, 1.0)
    assert min(np.diff(sorted(out))) >= 0.05 - 1e-12
    assert 0.0 <= min(out) and max(out) <= 1.0
    assert spread([0.1, 0.6], 0.05) == [0.1, 0.6]


# ---------------------------------------------------------------- HTML report


@pytest.fixture(scope="module")
def page(resonant_result, resonant_sweep) -> str:
    text = (
        RESONANT.read_text(encoding="utf-8")
        .replace(
            'name = "720 rpm genset on a soft, long frame (fails: bending resonance)"',
            'name = "<script>x</script> & Co"',
            1,
        )
        .replace('name = "M1"', 'name = "M1 <b>port</b>"', 1)
    )
    machine = dgvib.loads(text, file="evil.toml")
    from dgvib.report import html

    result = dgvib.analyse(machine)
    data = pictures.pictures(machine, result, sweep=sweep(machine, points=9))
    return html.render(
        result,
        svgs=plots.svgs(data),
        sweep=data.sweep,
        sweep_note=data.response_note,
        description=machine.machine.description,
    )


def test_html_is_self_contained(page: str) -> None:
    assert page.startswith("<!DOCTYPE html>")
    assert page.count("<svg") == 4
    links = re.findall(r"https?://[^\s\"'<>]+", page)
    assert set(links) <= {"http://www.w3.org/2000/svg", "http://www.w3.org/1999/xlink"}
    for attr in re.findall(r"(\w[\w:-]*)=\"https?://", page):
        assert attr in ("xmlns", "xmlns:xlink")
    assert "<script" not in page and "<link" not in page and "<img" not in page and "@import" not in page
    ids = Counter(re.findall(r'\bid="([^"]+)"', page))
    assert max(ids.values()) == 1


def test_html_escapes_the_users_strings(page: str) -> None:
    assert "&lt;script&gt;x&lt;/script&gt; &amp; Co" in page
    assert "M1 &lt;b&gt;port&lt;/b&gt;" in page and "<b>port</b>" not in page


def test_html_has_every_check_and_the_numbers(page: str, resonant_result) -> None:
    r = resonant_result
    for code in {c.code for c in r.checks}:
        assert f'<td class="code">{code}</td>' in page
    assert page.count('<tr class="fail">') >= len(r.failed)
    assert re.search(r'class="hash">[0-9a-f]{64}<', page)
    assert f"dgvib version</th><td>{dgvib.__version__}" in page
    assert f"{r.frequencies.next_full_fe:.3f}" in page
    for e in r.reduction_error:
        assert f"{e:+.1e}" in page
    assert "not evaluated" in page.lower()  # no [machine] power: no ISO 8528-9 row
    assert "Resonance peaks" in page and "IN the operating band" in page
    assert "FAIL" in page


def test_html_iso_and_harmonics(genset: dgvib.Machine) -> None:
    from dgvib.report import html

    r = dgvib.analyse(genset)
    text = html.render(r)  # tables only
    assert "≤ 720 r/min, &gt; 1000 kW" in text and "acceptable" in text
    for h in r.harmonics:
        assert escape(h.name) in text
    assert "<svg" not in text and "PASS" in text


# ---------------------------------------------------------------- commands


def make_app() -> typer.Typer:
    from dgvib.cli.runup import PLOT_EPILOG, REPORT_EPILOG, plot_command, report_command

    app = typer.Typer(add_completion=False, rich_markup_mode=None, pretty_exceptions_enable=False)
    app.command("plot", epilog=PLOT_EPILOG)(plot_command)
    app.command("report", epilog=REPORT_EPILOG)(report_command)
    return app


def invoke(*args: object):
    result = CliRunner().invoke(make_app(), [str(a) for a in args])
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(result.exception)
    return result


@pytest.mark.parametrize(
    ("suffix", "kind", "magic"),
    [("png", "interference", b"\x89PNG\r\n\x1a\n"), ("svg", "stiffness", b"<?xml"), ("pdf", "modes", b"%PDF")],
)
def test_plot_writes_each_format(tmp_path: Path, suffix: str, kind: str, magic: bytes) -> None:
    target = tmp_path / f"pic.{suffix}"
    result = invoke("plot", RESONANT, "--out", target, "--kind", kind)
    assert result.exit_code == 0, result.stderr
    assert target.read_bytes().startswith(magic)
    assert result.stdout == "" and result.stderr.strip() == f"wrote {target}"
    if suffix == "svg":
        assert "<svg" in target.read_text(encoding="utf-8")


def test_plot_all_as_pdf_is_one_page_per_picture(tmp_path: Path) -> None:
    target = tmp_path / "review.pdf"
    assert invoke("plot", RESONANT, "--out", target).exit_code == 0
    assert len(re.findall(rb"/Type\s*/Page\b", target.read_bytes())) == 4


def test_plot_refuses_to_overwrite_without_force(tmp_path: Path) -> None:
    target = tmp_path / "pic.png"
    target.write_bytes(b"keep")
    result = invoke("plot", RESONANT, "--out", target, "--kind", "interference")
    assert result.exit_code == 2 and "exists" in result.stderr and "--force" in result.stderr
    assert target.read_bytes() == b"keep"
    assert invoke("plot", RESONANT, "--out", target, "--kind", "interference", "--force").exit_code == 0
    assert target.read_bytes().startswith(b"\x89PNG")


def test_plot_refuses_an_unknown_suffix(tmp_path: Path) -> None:
    result = invoke("plot", RESONANT, "--out", tmp_path / "pic.jpg")
    assert result.exit_code == 2 and "unknown format '.jpg'" in result.stderr and ".png, .svg or .pdf" in result.stderr
    assert not (tmp_path / "pic.jpg").exists()


def test_plot_reports_a_bad_machine_file(tmp_path: Path) -> None:
    result = invoke("plot", BAD, "--out", tmp_path / "pic.png")
    assert result.exit_code == 2
    line = result.stderr.strip()
    assert len(line.splitlines()) == 1
    assert re.match(rf"dgvib: {re.escape(str(BAD))}:\d+: mounts\[1\]\.stifness: unknown key", line), line
    assert line.endswith("[E003]") and not (tmp_path / "pic.png").exists()


def test_plot_reports_an_ill_posed_response(tmp_path: Path) -> None:
    result = invoke("plot", UNIFORM, "--out", tmp_path / "r.png", "--kind", "response")
    assert result.exit_code == 2 and "loss_factor" in result.stderr and "[E004]" in result.stderr
    assert str(UNIFORM) in result.stderr


def test_plot_without_matplotlib_exits_2(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib -> ImportError
    for command, name in (("plot", "pic.png"), ("report", "r.html")):
        result = invoke(command, RESONANT, "--out", tmp_path / name)
        # "pip install ..." for a clone or an installed package: tests/test_packaging.py
        assert result.exit_code == 2 and plot_extra_hint() in result.stderr and '[plot]"' in result.stderr


def test_report_writes_html_and_refuses_other_suffixes(tmp_path: Path) -> None:
    target = tmp_path / "review.html"
    result = invoke("report", RESONANT, "--out", target)
    assert result.exit_code == 0, result.stderr
    text = target.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>") and text.count("<svg") == 4 and "waivers judged on" in text
    assert invoke("report", RESONANT, "--out", target).exit_code == 2  # exists
    bad = invoke("report", RESONANT, "--out", tmp_path / "review.txt")
    assert bad.exit_code == 2 and ".html" in bad.stderr
    missing = invoke("report", tmp_path / "nope.toml", "--out", tmp_path / "x.html")
    assert missing.exit_code == 2 and "no such file" in missing.stderr


def test_help_teaches_with_examples() -> None:
    for command in ("plot", "report"):
        result = invoke(command, "--help")
        assert result.exit_code == 0 and f"dgvib {command} configs/genset-9l-720.toml --out" in result.stdout
        assert "Exit status" in result.stdout


def test_imports_stay_lazy() -> None:
    """The picture modules need no matplotlib until they draw; the command module needs no numpy for --help."""
    import subprocess

    def loaded(code: str) -> str:
        return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()

    modules = (
        "dgvib.analysis.pictures, dgvib.plot.figures, dgvib.plot.measured_shape, dgvib.report.html, dgvib.cli.runup"
    )
    assert loaded(f"import sys, {modules}; print('matplotlib' in sys.modules)") == "False"
    assert loaded("import sys, dgvib.cli.runup; print('numpy' in sys.modules or 'pydantic' in sys.modules)") == "False"


def test_same_input_same_file(resonant: dgvib.Machine, resonant_result) -> None:
    """No dates in the files: drawing the same data again writes the same bytes."""
    d = pictures.interference_data(resonant, resonant_result)
    assert plots.to_bytes(plots.draw_interference(d), "svg") == plots.to_bytes(plots.draw_interference(d), "svg")


def test_peak_markers_lie_on_the_drawn_curve() -> None:
    """Every peak marker of the response picture sits on the plotted curve (read back from the figure)."""
    machine = dgvib.load(RESONANT, isolated=True)
    fig = plots.draw(pictures.picture(machine, "response"))
    ax = fig.axes[0]
    lines = [ln for ln in ax.get_lines() if ln.get_label() == "largest along the frame"]
    assert len(lines) == 1
    curve_x, curve_y = (np.asarray(v, dtype=float) for v in lines[0].get_data())
    markers = [ln for ln in ax.get_lines() if ln.get_marker() == "o"]
    assert markers
    for m in markers:
        (x,), (y,) = m.get_data()
        assert float(x) in curve_x  # the peak's speed is one of the curve's points
        assert float(np.interp(x, curve_x, curve_y)) == pytest.approx(float(y), rel=1e-12)


@pytest.mark.parametrize("command", ["plot", "report"])
def test_an_output_in_a_missing_folder_is_e001_not_a_bug(tmp_path: Path, command: str) -> None:
    pytest.importorskip("matplotlib")
    from typer.testing import CliRunner

    from dgvib.cli import app

    out = tmp_path / "missing" / ("x.svg" if command == "plot" else "x.html")
    beam = Path(__file__).resolve().parent.parent / "configs" / "uniform-beam.toml"
    result = CliRunner().invoke(app, [command, str(beam), "--out", str(out)])
    assert result.exit_code == 2 and "[E001]" in result.output and "E900" not in result.output, result.output
