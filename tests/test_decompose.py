"""`dgvib decompose` and measurement files: the split y(x) = g(x)·A_φ + A_y + x·A_α (paper eq. 2).

References are computed here, independently of dgvib: the uniform free–free mode
from its closed form (conftest.uniform_mode), the least-squares fit with
``numpy.linalg.lstsq`` and the textbook formulas for R², standard errors and the
scaled condition number, the paper's table typed in again from the paper (so the
shipped CSV file is checked as well). The command is registered on a small
Typer app here exactly as cli.py is meant to register it:
``app.command("decompose")(decompose_command)``.
"""

from __future__ import annotations

import csv
import io
import json
import math
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
import tomli_w
import typer
from typer.testing import CliRunner

import dgvib
from conftest import uniform_mode
from dgvib.cli.measure import decompose_command
from dgvib.io.survey import loads_survey, parse_number
from dgvib.model.mounted import bending_mode
from dgvib.physics import shape_fit as phys

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "configs" / "measurements" / "paper-720rpm.csv"
GENSET = ROOT / "configs" / "genset-9l-720.toml"
UNIFORM = ROOT / "configs" / "uniform-beam.toml"

#: The paper's table ("Experimental results"), typed in again from the paper: point -> RMS.
#: Points 2 and 3 have no value there.
PAPER_TABLE = {
    1: 14.5,
    4: 15.6,
    5: 16,
    6: 15,
    7: 15,
    8: 15,
    9: 13,
    10: 12,
    11: 11.8,
    12: 10.5,
    13: 10.5,
    14: 9.8,
    15: 8.8,
    16: 8.6,
    17: 7.6,
    18: 7,
    19: 6.6,
    20: 6,
    21: 5.6,
    22: 5,
    23: 4.6,
    24: 4.25,
    25: 4,
    26: 4,
    27: 3.8,
}

HEADER = "# quantity = velocity\n# unit = mm/s\n# convention = rms\n# frequency = 12 Hz\n"


# ---------------------------------------------------------------- helpers


def make_app() -> typer.Typer:
    app = typer.Typer(add_completion=False, rich_markup_mode=None, pretty_exceptions_enable=False)
    app.command("decompose")(decompose_command)

    @app.command("other")
    def _other() -> None:  # a second command, so that `decompose` is a subcommand as in dgvib
        """Placeholder."""

    return app


APP = make_app()


def invoke(*args: object):
    result = CliRunner().invoke(APP, ["decompose", *map(str, args)])
    # A bug must never surface as an exception (that would be a traceback for the user).
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(result.exception)
    return result


def run_json(*args: object) -> dict:
    result = invoke(*args, "--format", "json")
    assert result.exit_code == 0, result.stderr
    return json.loads(result.stdout)


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def g_uniform(x: np.ndarray, length: float) -> np.ndarray:
    """Closed-form uniform free–free mode normalised to max|g| = 1 (g(0) = 2 before scaling)."""
    return uniform_mode(np.asarray(x) / length) / 2.0


def reference_fit(g: np.ndarray, x: np.ndarray, y: np.ndarray) -> dict:
    """Least squares by numpy.linalg.lstsq and the textbook statistics."""
    a = np.column_stack([g, np.ones_like(x), x])
    coef, *_ = np.linalg.lstsq(a, y, rcond=None)
    r = y - a @ coef
    n = y.size
    s2 = float(r @ r) / (n - 3)
    se = np.sqrt(s2 * np.diag(np.linalg.inv(a.T @ a)))
    r2 = 1.0 - float(r @ r) / float(((y - y.mean()) ** 2).sum())
    return {
        "coef": coef,
        "se": se,
        "r2": r2,
        "rms": math.sqrt(float(r @ r) / n),
        "cond": float(np.linalg.cond(a / np.linalg.norm(a, axis=0))),
        "fitted": a @ coef,
    }


def synthetic_csv(
    x: np.ndarray, values: np.ndarray, length: float | None = None, phase: np.ndarray | None = None
) -> str:
    head = HEADER + (f"# length = {length} m\n" if length is not None else "")
    cols = "x;value" + (";phase" if phase is not None else "")
    rows = [
        f"{float(xi)!r};{float(v)!r}" + (f";{float(p)!r}" if phase is not None else "")
        for xi, v, p in zip(x, values, phase if phase is not None else values)
    ]
    return head + cols + "\n" + "\n".join(rows) + "\n"


def amplitudes(doc: dict) -> np.ndarray:
    return np.array([doc["A_phi"], doc["A_y"], doc["A_alpha"]])


def errors(doc: dict) -> np.ndarray:
    return np.array([doc["standard_error"][k] for k in ("A_phi", "A_y", "A_alpha")])


# ---------------------------------------------------------------- the bending shape


def test_uniform_mode_is_the_closed_form_normalised_and_orthogonal() -> None:
    length = 7.0
    x = np.linspace(0.0, length, 2001)
    g = phys.uniform_free_free_mode(x, length)
    np.testing.assert_allclose(g, g_uniform(x, length), rtol=0, atol=1e-12)
    assert g[0] > 0 and abs(np.max(np.abs(g)) - 1.0) < 1e-7
    # Orthogonal to bounce and to pitch about the midpoint (eq. 12, uniform mass); the trapezoid
    # rule on 2000 intervals is exact to ~1e-7 for this smooth integrand.
    assert abs(np.trapezoid(g, x)) / length < 1e-6
    assert abs(np.trapezoid(g * (x - length / 2), x)) / length**2 < 1e-6
    with pytest.raises(ValueError):
        phys.uniform_free_free_mode([length * 1.01], length)


def test_uniform_mode_agrees_with_the_fe_mode_of_a_uniform_machine() -> None:
    """The closed form and `dgvib check`'s FE shape (48 Hermite elements) of a uniform 10 m frame."""
    machine = dgvib.load(UNIFORM)
    bm = bending_mode(machine, [*(m.x for m in machine.mounts), machine.rotor.x])
    x = np.linspace(0.0, 10.0, 101)
    np.testing.assert_allclose(bm.at(x), g_uniform(x, 10.0), atol=1e-5)
    assert bm.model.centre_of_mass == pytest.approx(5.0, abs=1e-12)


# ---------------------------------------------------------------- the paper's data


def test_shipped_csv_holds_the_papers_table() -> None:
    survey = loads_survey(PAPER.read_bytes(), file=str(PAPER))
    pts = survey.points(length=1.0)
    assert dict(zip(pts.label, pts.value.tolist())) == PAPER_TABLE
    assert pts.missing == (2, 3)
    assert (survey.quantity, survey.convention, survey.count, survey.frequency) == ("velocity", "rms", 27, 12.0)


def test_paper_data_decomposes_as_an_independent_least_squares_fit() -> None:
    length = 4.0
    doc = run_json(PAPER, "--length", length)
    k = np.array(list(PAPER_TABLE))
    y = np.array(list(PAPER_TABLE.values()), dtype=float)
    x = (k - 1) / 26 * length  # 27 equally spaced points from end to end
    ref = reference_fit(g_uniform(x, length), x - length / 2, y)
    np.testing.assert_allclose(amplitudes(doc), ref["coef"], rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(errors(doc), ref["se"], rtol=1e-10)
    assert doc["r2"] == pytest.approx(ref["r2"], rel=1e-12)
    assert doc["residual"] == pytest.approx(ref["rms"], rel=1e-10)
    assert doc["condition"] == pytest.approx(ref["cond"], rel=1e-10)
    assert doc["points_measured"] == 25 and doc["points_missing"] == [2, 3]
    assert [p["point"] for p in doc["points"]] == list(PAPER_TABLE)
    np.testing.assert_allclose([p["x"] for p in doc["points"]], x, rtol=0, atol=1e-12)
    # What the data say: the rigid part (bounce + pitch) explains most of the shape.
    assert 0.9 < doc["r2"] <= 1.0
    assert doc["rms"]["rigid"] > 0.95 * doc["rms"]["measured"]
    assert doc["rms"]["bending"] < 0.1 * doc["rms"]["rigid"]
    # The magnitudes fall from ~15 to ~4 without a V-shaped minimum: no sign change.
    assert doc["mode"] == "magnitudes" and "no sign change" in doc["note"]


def test_paper_split_does_not_depend_on_the_assumed_length() -> None:
    """The paper gives no frame length: A_phi, A_y and R² are the same for any L, A_alpha·L too."""
    a, b = run_json(PAPER, "--length", 1), run_json(PAPER, "--length", "7,3")
    for key in ("A_phi", "A_y", "r2", "residual", "condition"):
        assert a[key] == pytest.approx(b[key], rel=1e-9), key
    assert a["A_alpha"] * 1.0 == pytest.approx(b["A_alpha"] * 7.3, rel=1e-9)


def test_velocity_rms_is_converted_to_zero_peak_displacement() -> None:
    """displacement_0pk = value [mm/s] · 1e-3 · √2 / (2π·12 Hz), the paper's assumed quantity."""
    doc = run_json(PAPER, "--length", 4)
    factor = 1e-3 * math.sqrt(2.0) / (2 * math.pi * 12.0)
    for key in ("A_phi", "A_y", "A_alpha"):
        assert doc["displacement_0pk"][key] == pytest.approx(doc[key] * factor, rel=1e-12)


# ---------------------------------------------------------------- synthetic data


TRUE = np.array([2.0, 5.0, -0.8])  # A_phi, A_y [mm/s], A_alpha [mm/s per m]


def test_standard_errors_cover_the_true_parts_at_the_stated_rate() -> None:
    """Over 400 noisy surveys the true parts lie within 1.96 standard errors ~95 % of the time.

    Gaussian noise σ = 0.05 mm/s on 30 points: with 27 degrees of freedom the t-quantile for
    1.96 gives 94.1 % coverage; the binomial spread over 400 trials is ±1.2 %, so [0.90, 0.98]
    fails only for standard errors wrong by ~20 % or more.
    """
    length = 10.0
    x = np.linspace(0.0, length, 30)
    g = g_uniform(x, length)
    xr = x - length / 2
    clean = g * TRUE[0] + TRUE[1] + xr * TRUE[2]
    rng = np.random.default_rng(20240611)
    inside = np.zeros(3)
    trials = 400
    for _ in range(trials):
        fit = phys.fit_shape(g, xr, clean + rng.normal(0.0, 0.05, x.size))
        inside += np.abs(fit.amplitudes - TRUE) <= 1.96 * fit.standard_errors
    assert np.all((inside / trials > 0.90) & (inside / trials < 0.98)), inside / trials


def test_synthetic_survey_with_noise_recovers_known_parts(tmp_path: Path) -> None:
    """Through the CSV file and the command: within 4 standard errors (p ≈ 1e-4 per parameter)."""
    length = 10.0
    x = np.linspace(0.0, length, 30)
    clean = g_uniform(x, length) * TRUE[0] + TRUE[1] + (x - length / 2) * TRUE[2]
    noisy = clean + np.random.default_rng(7).normal(0.0, 0.05, x.size)
    assert np.all(noisy > 0)  # magnitudes: no sign change in this shape
    doc = run_json(write(tmp_path, "s.csv", synthetic_csv(x, noisy, length)))
    assert np.all(np.abs(amplitudes(doc) - TRUE) <= 4 * errors(doc)), (amplitudes(doc), errors(doc))
    # The noise level itself comes back: rms residual ≈ σ·sqrt((n − 3)/n) within its scatter.
    assert 0.035 < doc["residual"] < 0.065
    assert doc["r2"] > 0.999


def test_exact_synthetic_shape_on_a_machine_frame_is_recovered(tmp_path: Path) -> None:
    """With --machine: g from the frame as `dgvib check` meshes it, x about the centre of mass."""
    machine = dgvib.load(GENSET)
    bm = bending_mode(machine, [*(m.x for m in machine.mounts), machine.rotor.x])
    x = np.linspace(0.2, 10.6, 14)
    x_c = bm.model.centre_of_mass
    y = bm.at(x) * 0.7 + 3.0 + (x - x_c) * 0.2
    doc = run_json(write(tmp_path, "m.csv", synthetic_csv(x, y)), "--machine", GENSET)
    np.testing.assert_allclose(amplitudes(doc), [0.7, 3.0, 0.2], rtol=1e-9)
    assert doc["x_ref_is"] == "centre of mass" and doc["x_ref"] == pytest.approx(x_c, rel=1e-12)
    assert doc["r2"] == pytest.approx(1.0, abs=1e-12)
    assert doc["frame"] == {"start": 0.0, "length": pytest.approx(10.8)}


def test_machine_and_length_agree_for_a_uniform_frame(tmp_path: Path) -> None:
    x = np.linspace(0.0, 10.0, 21)
    y = g_uniform(x, 10.0) * 1.5 + 2.0 + (x - 5.0) * 0.3 + 0.01 * np.sin(7 * x)
    path = write(tmp_path, "u.csv", synthetic_csv(x, y))
    a, b = run_json(path, "--machine", UNIFORM), run_json(path, "--length", 10)
    # FE (48 elements) vs closed form: shapes agree to ~1e-6, so do the amplitudes.
    np.testing.assert_allclose(amplitudes(a), amplitudes(b), rtol=1e-5)


def test_magnitudes_through_a_node_are_signed_by_continuity(tmp_path: Path) -> None:
    """Pitch-dominated shape crossing zero near x = 7.6 m: |y| alone, signs recovered by the search."""
    length = 10.0
    x = np.linspace(0.0, length, 26)
    true = np.array([0.3, 1.0, -0.5])
    y = g_uniform(x, length) * true[0] + true[1] + (x - 5.0) * true[2]
    assert y[0] > 0 and np.any(y < 0)
    noisy = np.abs(y + np.random.default_rng(3).normal(0.0, 0.01, x.size))
    doc = run_json(write(tmp_path, "n.csv", synthetic_csv(x, noisy, length)))
    assert "sign changes between points" in doc["note"] and doc["note"].startswith(phys_note())
    assert np.all(np.abs(amplitudes(doc) - true) <= 4 * errors(doc))
    signed = np.array([p["measured"] for p in doc["points"]])
    np.testing.assert_array_equal(np.sign(signed), np.sign(y))
    # Taking the magnitudes as all positive would fit badly.
    plain = reference_fit(g_uniform(x, length), x - 5.0, noisy)
    assert doc["r2"] > 0.999 > plain["r2"]


def phys_note() -> str:
    return "magnitudes only: treated as in phase, signed by continuity"


def test_sign_search_keeps_positive_magnitudes_without_a_node() -> None:
    x = np.linspace(-5.0, 5.0, 20)
    g = g_uniform(x + 5.0, 10.0)
    m = 5.0 + 0.3 * x + 0.5 * g + 0.2 * np.cos(3 * x)  # positive, with shallow interior minima
    assert phys.sign_by_continuity(g, x, m).changes == ()


def test_phases_give_a_complex_fit(tmp_path: Path) -> None:
    length = 10.0
    x = np.linspace(0.0, length, 15)
    true = np.array([1.2, 4.0, -0.6])
    z = (g_uniform(x, length) * true[0] + true[1] + (x - 5.0) * true[2]) * np.exp(1j * np.deg2rad(30.0))
    doc = run_json(write(tmp_path, "p.csv", synthetic_csv(x, np.abs(z), length, np.degrees(np.angle(z)))))
    assert doc["mode"] == "phase"
    np.testing.assert_allclose(amplitudes(doc), np.abs(true), rtol=1e-9)
    expected_phase = [30.0, 30.0, 30.0 - 180.0]  # a negative A_alpha is 180° out of phase
    np.testing.assert_allclose([doc["phase_deg"][k] for k in ("A_phi", "A_y", "A_alpha")], expected_phase, atol=1e-7)


def test_negative_values_are_taken_as_signed(tmp_path: Path) -> None:
    x = np.linspace(0.0, 10.0, 12)
    y = 1.0 - 0.5 * (x - 5.0) + 0.2 * g_uniform(x, 10.0)
    doc = run_json(write(tmp_path, "s.csv", synthetic_csv(x, y, 10.0)))
    assert doc["mode"] == "signed" and "signed values given" in doc["note"]
    np.testing.assert_allclose(amplitudes(doc), [0.2, 1.0, -0.5], rtol=1e-9)


def test_fit_refuses_too_few_points_and_a_rank_deficient_design() -> None:
    with pytest.raises(ValueError, match="at least 3"):
        phys.fit_shape([1.0, -0.5], [-1.0, 1.0], [1.0, 2.0])
    x = np.linspace(-1.0, 1.0, 6)
    with pytest.raises(ValueError, match="rank deficient"):
        phys.fit_shape(0.5 + 0.25 * x, x, np.ones(6))  # g a combination of bounce and pitch


# ---------------------------------------------------------------- file format


def paper_rows(sep: str, decimal: str, quote: bool = False) -> str:
    out = []
    for k, v in PAPER_TABLE.items():
        text = f"{v:g}".replace(".", decimal)
        out.append(f"{k}{sep}" + (f'"{text}"' if quote and decimal == "," else text))
    return "\n".join(out) + "\n"


@pytest.mark.parametrize(
    "name, text",
    [
        ("semicolon-comma.csv", HEADER + "# count = 27\npoint;value\n" + paper_rows(";", ",")),
        ("comma-quoted.csv", HEADER + "# count = 27\npoint,value\n" + paper_rows(",", ",", quote=True)),
        ("tab-comma.tsv", HEADER + "# count = 27\npoint\tvalue\n" + paper_rows("\t", ",")),
        (
            "toml-strings.toml",
            'quantity = "velocity"\nconvention = "rms"\nfrequency = "12 Hz"\ncount = 27\n'
            f"point = {list(PAPER_TABLE)}\nvalue = [{', '.join(repr(f'{v:g}'.replace('.', ',')) for v in PAPER_TABLE.values())}]\n",
        ),
    ],
)
def test_decimal_commas_are_read(tmp_path: Path, name: str, text: str) -> None:
    reference = run_json(
        write(tmp_path, "dots.csv", HEADER + "# count = 27\npoint,value\n" + paper_rows(",", ".")), "--length", 4
    )
    doc = run_json(write(tmp_path, name, text), "--length", "4,0")
    assert [p["measured"] for p in doc["points"]] == list(PAPER_TABLE.values())
    np.testing.assert_array_equal(amplitudes(doc), amplitudes(reference))


def test_parse_number_reads_decimal_commas_and_refuses_ambiguity() -> None:
    assert parse_number("14,5") == 14.5 and parse_number(" -0,25 ") == -0.25 and parse_number("1e-3") == 0.001
    for bad in ("1,234.5", "1.2.3", "nan", "inf", "", "12 mm/s"):
        with pytest.raises(ValueError):
            parse_number(bad)


def test_missing_points_blank_or_left_out_are_the_same(tmp_path: Path) -> None:
    left_out = run_json(PAPER, "--length", 2.6)
    blank_rows = HEADER + "# count = 27\npoint;value\n1;14,5\n2;\n3;\n" + paper_rows(";", ",").split("\n", 1)[1]
    blank = run_json(write(tmp_path, "blank.csv", blank_rows), "--length", 2.6)
    assert blank["points_missing"] == left_out["points_missing"] == [2, 3]
    assert blank["points"] == left_out["points"]
    # Point 4 of 27 over 2.6 m: 3 spacings of 0.1 m.
    assert left_out["points"][1]["point"] == 4 and left_out["points"][1]["x"] == pytest.approx(0.3, abs=1e-12)


def test_equally_spaced_points_from_count_and_length(tmp_path: Path) -> None:
    rows = "value\n5\n4,5\n4\n3,5\n3\n"
    doc = run_json(write(tmp_path, "five.csv", HEADER + "# count = 5\n# length = 8 m\n" + rows))
    assert [p["x"] for p in doc["points"]] == [0.0, 2.0, 4.0, 6.0, 8.0]
    assert doc["x_ref"] == 4.0 and doc["frame"]["length"] == 8.0
    # With --machine and no length: over the machine's frame, 0 to 10 m.
    doc = run_json(write(tmp_path, "five-m.csv", HEADER + "# count = 5\n" + rows), "--machine", UNIFORM)
    assert [p["x"] for p in doc["points"]] == [0.0, 2.5, 5.0, 7.5, 10.0]


def test_explicit_positions_with_units(tmp_path: Path) -> None:
    text = HEADER + "x [mm];value [mm/s]\n0;3\n2500;2,5\n5000;2\n7500;1,8\n10000;1,5\n"
    text = text.replace("# unit = mm/s\n", "")
    doc = run_json(write(tmp_path, "mm.csv", text), "--length", 10)
    assert [p["x"] for p in doc["points"]] == [0.0, 2.5, 5.0, 7.5, 10.0]
    assert doc["unit"] == "mm/s"


# ---------------------------------------------------------------- bad input


BAD_CSV = [
    # (name, text, line, fragment)
    (
        "not-a-number",
        HEADER + "# count = 5\npoint;value\n1;3\n2;abc\n",
        8,
        "value: cannot read 'abc' as a number (column 2)",
    ),
    (
        "comma-in-comma-csv",
        HEADER + "# count = 5\npoint,value\n1,3\n2,4,5\n",
        8,
        "decimal comma in a comma-separated file",
    ),
    (
        "setting-typo",
        HEADER.replace("convention", "convension"),
        3,
        "unknown setting 'convension' (did you mean 'convention'?)",
    ),
    (
        "wrong-unit",
        HEADER.replace("mm/s", "mm") + "# count = 5\nvalue\n1\n2\n3\n4\n5\n",
        2,
        "unit: 'mm' is not a velocity unit",
    ),
    ("point-beyond-count", HEADER + "# count = 5\npoint;value\n1;3\n6;4\n", 8, "point 6 is beyond count = 5"),
    ("point-twice", HEADER + "# count = 5\npoint;value\n1;3\n2;4\n1;5\n", 9, "point 1 appears twice"),
    ("point-not-integer", HEADER + "# count = 5\npoint;value\n1;3\n2,5;4\n", 8, "expected a point number"),
    ("count-mismatch", HEADER + "# count = 5\nvalue\n1\n2\n3\n", 6, "has 3 entries but count = 5"),
    ("unknown-column", HEADER + "# count = 5\npoint;valeu\n1;3\n", 6, "unknown column 'valeu' (did you mean 'value'?)"),
    ("no-header", HEADER + "# count = 3\n1;3\n2;4\n", 6, "must be the header"),
    (
        "bad-quantity",
        HEADER.replace("velocity", "speed") + "# count = 4\nvalue\n1\n2\n3\n4\n",
        1,
        "quantity: must be 'displacement', 'velocity' or 'acceleration'",
    ),
    ("set-twice", HEADER + "# convention = 0-pk\n", 5, "set twice (first on line 3)"),
    (
        "x-outside-frame",
        HEADER + "# length = 10 m\nx;value\n0;1\n5;2\n10;3\n12;4\n",
        10,
        "x = 12 m is outside the frame",
    ),
    ("too-few-points", HEADER + "# length = 10 m\nx;value\n0;1\n5;2\n10;3\n", 6, "the split needs at least 4"),
    ("x-and-count", HEADER + "# count = 3\n# length = 10 m\nx;value\n0;1\n5;2\n10;3\n", 5, "give either x"),
    ("no-length", HEADER + "x;value\n0;1\n5;2\n10;3\n7;4\n", 5, "no frame length"),
    ("length-conflict", HEADER + "# length = 9 m\nx;value\n0;1\n5;2\n9;3\n7;4\n", 5, "but --length 10 m"),
]


@pytest.mark.parametrize("name, text, line, fragment", BAD_CSV, ids=[b[0] for b in BAD_CSV])
def test_bad_csv_files_exit_2_naming_file_and_line(
    tmp_path: Path, name: str, text: str, line: int, fragment: str
) -> None:
    path = write(tmp_path, f"{name}.csv", text)
    args = [path, "--length", 10] if name == "length-conflict" else [path]
    result = invoke(*args)
    assert result.exit_code == 2
    err = result.stderr.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in result.output, err
    assert err.startswith(f"dgvib: {path}:{line}: "), err
    assert fragment in err and err.endswith("]"), err
    assert result.stdout == ""


def test_missing_required_setting_names_the_key(tmp_path: Path) -> None:
    path = write(
        tmp_path, "noconv.csv", HEADER.replace("# convention = rms\n", "") + "# count = 5\nvalue\n1\n2\n3\n4\n5\n"
    )
    result = invoke(path, "--length", 10)
    assert result.exit_code == 2
    assert result.stderr.strip() == f"dgvib: {path}: convention: required key is missing [E003]"


@pytest.mark.parametrize(
    "text, line, fragment",
    [
        (
            'quantity = "velocity"\nconvention = "rms"\ncount = 4\nlength = 10\nvalue = [1, 2,\n  "x", 4]\n',
            6,
            "value[2]: cannot read 'x' as a number",
        ),
        (
            'quantity = "velocity"\nconvention = "rms"\nlength = 10\nx = [0, 1, 2, 3]\nvalue = [1, 2, 3]\n',
            4,
            "x: has 4 entries; value has 3",
        ),
        (
            'quantity = "velocity"\nconvention = "rms"\nlength = 10\nx = [0, 1, 2, 3]\nvalue = [1, 2, 3, 4]\nvalu = 3\n',
            6,
            "unknown key 'valu'",
        ),
        (
            'quantity = "velocity"\nconvention = "rms"\nlength = 10\nx = [0, 1, 2, 3]\nvalue = [1, 2, 3, 4]\nphase = [0, 10, "", 5]\n',
            6,
            "phase[2]: missing",
        ),
        ('quantity = "velocity"\nconvention = = "rms"\n', 2, "TOML syntax error"),
    ],
)
def test_bad_toml_surveys_name_key_and_line(tmp_path: Path, text: str, line: int, fragment: str) -> None:
    path = write(tmp_path, "bad.toml", text)
    result = invoke(path)
    assert result.exit_code == 2
    err = result.stderr.strip()
    assert err.startswith(f"dgvib: {path}:{line}: ") and fragment in err, err


@pytest.mark.parametrize(
    "content, fragment",
    [
        (b"", "empty file; expected a measurement file"),
        (b"\x00\x01", "binary file"),
        (b"# quantity = velocity\n\xff\n", "not UTF-8"),
    ],
)
def test_unreadable_surveys(tmp_path: Path, content: bytes, fragment: str) -> None:
    path = tmp_path / "x.csv"
    path.write_bytes(content)
    result = invoke(path, "--length", 10)
    assert result.exit_code == 2 and fragment in result.stderr and "[E001]" in result.stderr


def test_missing_file_and_directory(tmp_path: Path) -> None:
    result = invoke(tmp_path / "nope.csv", "--length", 10)
    assert result.exit_code == 2 and "nope.csv: no such file [E001]" in result.stderr
    result = invoke(tmp_path, "--length", 10)
    assert result.exit_code == 2 and "is a directory, not a measurement file" in result.stderr


def test_bad_usage_exits_2(tmp_path: Path) -> None:
    for args, fragment in [
        ((PAPER, "--machine", GENSET, "--length", 4), "give --machine FILE or --length L, not both"),
        ((PAPER, "--length", "abc"), "--length"),
        ((PAPER, "--length", "-3"), "--length must be a positive length"),
        ((PAPER, "--length", 4, "--plot", tmp_path / "x.jpg"), "unknown format '.jpg'"),
        ((PAPER, "--machine", tmp_path / "none.toml"), "none.toml: no such file"),
    ]:
        result = invoke(*args)
        assert result.exit_code == 2 and fragment in result.stderr, (args, result.stderr)
        assert len(result.stderr.strip().splitlines()) == 1


# ---------------------------------------------------------------- output formats


def test_json_keys() -> None:
    doc = run_json(PAPER, "--length", 4)
    required = {
        "A_y",
        "A_alpha",
        "A_phi",
        "r2",
        "residual",
        "note",
        "standard_error",
        "condition",
        "units",
        "quantity",
        "unit",
        "convention",
        "x_ref",
        "x_ref_is",
        "points",
        "points_missing",
        "displacement_0pk",
    }
    assert required <= doc.keys()
    assert doc["note"].startswith("magnitudes only: treated as in phase, signed by continuity")
    assert doc["units"] == {"A_phi": "mm/s", "A_y": "mm/s", "A_alpha": "mm/s/m"}
    assert {"point", "x", "x_about_ref", "g", "measured", "fitted", "rigid", "bending", "residual"} <= doc["points"][
        0
    ].keys()
    for p in doc["points"]:
        assert p["fitted"] == pytest.approx(p["rigid"] + p["bending"], abs=1e-12)
        assert p["residual"] == pytest.approx(p["measured"] - p["fitted"], abs=1e-12)
        assert p["bending"] == pytest.approx(p["g"] * doc["A_phi"], abs=1e-12)
    assert run_json(PAPER, "--length", 4) == doc  # deterministic


def test_csv_output_matches_json() -> None:
    doc = run_json(PAPER, "--length", 4)
    result = invoke(PAPER, "--length", 4, "--format", "csv")
    assert result.exit_code == 0
    lines = result.stdout.splitlines()
    settings = dict(line[2:].split(" = ", 1) for line in lines if line.startswith("# "))
    assert float(settings["A_y"].split()[0]) == pytest.approx(doc["A_y"], rel=1e-5)
    rows = list(csv.DictReader(io.StringIO("\n".join(line for line in lines if not line.startswith("#")))))
    assert len(rows) == 25 and rows[0]["point"] == "1"
    np.testing.assert_allclose([float(r["fitted"]) for r in rows], [p["fitted"] for p in doc["points"]], rtol=1e-5)


def test_text_output_says_what_was_assumed() -> None:
    result = invoke(PAPER, "--length", 4)
    assert result.exit_code == 0
    out = result.stdout
    assert "treated as in phase, signed by continuity" in out and "R² = 0.95" in out
    assert "not measured: 2, 3" in out and "velocity rms [mm/s]" in out and "x about the midpoint" in out


def test_help_of_the_registered_command() -> None:
    result = CliRunner().invoke(APP, ["decompose", "--help"])
    assert result.exit_code == 0
    for option in ("--machine", "--length", "--format", "--plot", "--force", "SURVEY"):
        assert option in result.stdout


# ---------------------------------------------------------------- --plot


def test_plot_without_matplotlib_exits_2(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib -> ImportError
    target = tmp_path / "shape.png"
    result = invoke(PAPER, "--length", 4, "--plot", target)
    assert result.exit_code == 2 and "--plot needs matplotlib" in result.stderr
    assert not target.exists() and result.stdout == ""


def test_plot_refuses_to_overwrite(tmp_path: Path) -> None:
    target = tmp_path / "shape.svg"
    target.write_text("keep")
    result = invoke(PAPER, "--length", 4, "--plot", target)
    assert result.exit_code == 2 and "exists; not overwritten" in result.stderr
    assert target.read_text() == "keep"


@pytest.mark.parametrize("suffix, magic", [("png", b"\x89PNG"), ("svg", b"<?xml"), ("pdf", b"%PDF")])
def test_plot_writes_the_figure(tmp_path: Path, suffix: str, magic: bytes) -> None:
    pytest.importorskip("matplotlib")
    target = tmp_path / f"shape.{suffix}"
    result = invoke(PAPER, "--machine", GENSET, "--plot", target)
    assert result.exit_code == 0, result.stderr
    assert target.read_bytes().startswith(magic)
    target.write_bytes(b"old")
    assert invoke(PAPER, "--machine", GENSET, "--plot", target, "--force").exit_code == 0
    assert target.read_bytes().startswith(magic)


# ---------------------------------------------------------------- model correlation (--machine)


def test_mac_and_scale_factor_closed_forms() -> None:
    a = np.array([1.0, 2.0, -0.5])
    assert phys.modal_assurance(a, 3.0 * np.exp(0.7j) * a) == pytest.approx(1.0, abs=1e-15)
    assert phys.modal_assurance([1.0, 0.0], [0.0, 2.0]) == 0.0
    assert phys.modal_assurance([1.0, 0.0], [1.0, 1.0]) == pytest.approx(0.5, abs=1e-15)
    assert phys.scale_factor(2.5 * a, a) == pytest.approx(2.5, rel=1e-15)
    assert phys.scale_factor([1.0, 1.0], [1.0, 0.0]) == pytest.approx(1.0)  # least squares: (1·1 + 0·1) / 1


def test_model_response_at_rotor_speed_is_the_check_response() -> None:
    from dgvib.analysis.correlation import rotor_response
    from dgvib.model import mounted

    machine = dgvib.load(GENSET)
    ms = mounted.mounted_set(machine)
    amp = rotor_response(ms, machine.rotor.speed / 60.0)
    n = ms.modes.count
    r = dgvib.analyse(machine).response
    np.testing.assert_allclose(np.abs(amp[[0, n, n + 1]]), [r.A_phi, r.A_y, r.A_alpha], rtol=1e-10)


def model_survey(tmp_path: Path, factor: complex, with_phase: bool) -> tuple[Path, np.ndarray]:
    """Velocity r.m.s. [mm/s] at 12 Hz, = factor × the model's displacement converted by hand."""
    from dgvib.analysis.correlation import rotor_response
    from dgvib.model import mounted

    machine = dgvib.load(GENSET)
    ms = mounted.mounted_set(machine)
    x = np.linspace(0.0, 10.8, 19)
    d = ms.deflection(rotor_response(ms, 12.0), x)  # m, 0-pk
    v = factor * d * (2 * np.pi * 12.0) * 1e3 / math.sqrt(2.0)  # mm/s r.m.s. (the 90° lead is a common phase)
    phase = np.degrees(np.angle(v)) if with_phase else None
    return write(tmp_path, "model.csv", synthetic_csv(x, np.abs(v), phase=phase)), np.abs(v)


@pytest.mark.parametrize("with_phase", [False, True])
def test_correlation_recovers_the_scale_of_a_survey_made_from_the_model(tmp_path: Path, with_phase: bool) -> None:
    path, v = model_survey(tmp_path, 2.5 * np.exp(0.4j), with_phase)
    doc = run_json(path, "--machine", GENSET)
    c = doc["correlation"]
    assert c["compared"] == ("complex" if with_phase else "magnitudes") and c["frequency_from"] == "survey"
    assert c["scale"] == pytest.approx(2.5, rel=1e-9)
    assert c["mac"] == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose([p["model"] * 2.5 for p in c["points"]], v, rtol=1e-9)
    np.testing.assert_allclose([p["error"] for p in c["points"]], v * (1 - 1 / 2.5), rtol=1e-9)


def test_correlation_of_the_model_itself_has_no_error(tmp_path: Path) -> None:
    path, _ = model_survey(tmp_path, 1.0, True)
    c = run_json(path, "--machine", GENSET)["correlation"]
    assert c["scale"] == pytest.approx(1.0, rel=1e-9) and c["rms_error"] < 1e-9 * max(p["model"] for p in c["points"])


def test_no_correlation_without_a_machine_or_mount_stiffness(tmp_path: Path) -> None:
    assert run_json(PAPER, "--length", 4)["correlation"] is None
    machine = tomllib.loads(GENSET.read_text(encoding="utf-8"))
    for m in machine["mounts"]:
        m.pop("stiffness")
        m["group"] = "A"
    doc = run_json(PAPER, "--machine", write(tmp_path, "groups.toml", tomli_w.dumps(machine)))
    assert doc["correlation"] is None and "some mounts have no stiffness" in doc["correlation_note"]
    assert doc["A_y"] > 0  # the split itself still works: g depends on the frame only
