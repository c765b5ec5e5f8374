"""`dgvib calibrate`: recover known stiffness factors from synthetic measurements, write the calibrated file.

The synthetic "measured" machine is a shipped config with every mount stiffness × 1.3
and every bending stiffness × 0.8. Its full-FE frequencies (rounded to 4 significant
digits, as a report would give them) and its forced-response shape at the rotor speed
(with 0.3 % complex noise and an arbitrary phase reference) are the measurements; the
original config is calibrated against them.
"""

from __future__ import annotations

import copy
import json
import math
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import typer
from typer.testing import CliRunner

import dgvib
from conftest import PLANE_NINE
from dgvib.analysis.calibration import calibrate, scaled_document
from dgvib.analysis.correlation import rotor_response
from dgvib.cli.measure import CALIBRATE_EPILOG as EPILOG
from dgvib.cli.measure import calibrate_command
from dgvib.io.loader import load, parse, read_bytes, validate
from dgvib.model import mounted

CONFIGS = Path(__file__).resolve().parent.parent / "configs"
GENSET = PLANE_NINE  # the vertical-plane 9L: the tests fit the vertical-plane model
BEAM = CONFIGS / "uniform-beam.toml"
TRUE_C, TRUE_EJ = 1.3, 0.8
NOISE = 0.003
#: Standard errors allowed between the fitted and the true factors (about 1e-4 two-sided for a normal error).
K_SIGMA = 4.0


def make_app() -> typer.Typer:
    app = typer.Typer()
    app.command("calibrate", epilog=EPILOG)(calibrate_command)

    @app.command("other")
    def _other() -> None:  # a second command, so that `calibrate` is a subcommand as in dgvib
        pass

    return app


runner = CliRunner()


def run(*args: str | Path) -> Any:
    return runner.invoke(make_app(), ["calibrate", *map(str, args)])


def document(path: Path) -> dict[str, Any]:
    return parse(read_bytes(path), str(path))[0]


def truth(path: Path) -> dgvib.Machine:
    machine = load(path)
    return validate(scaled_document(document(path), machine, TRUE_C, TRUE_EJ), "", str(path))


def measured_frequencies(machine: dgvib.Machine) -> list[float]:
    # The three lowest: what a survey measures, and what calibrate matches.
    return [float(f"{f:.4g}") for f in dgvib.analyse(machine).frequencies.full_fe[:3]]


def write_survey(machine: dgvib.Machine, path: Path, *, points: int = 27, seed: int = 6, phases: bool = True) -> Path:
    """The machine's forced response at the rotor speed at ``points`` equally spaced points, as a survey CSV (µm 0-pk)."""
    fr = machine.frame
    x = np.linspace(float(fr.stations[0]), float(fr.stations[0]) + float(fr.length), points)
    ms = mounted.mounted_set(machine)
    frequency = machine.rotor.speed / 60.0
    y = ms.deflection(rotor_response(ms, frequency), x) / 1e-6  # µm
    rng = np.random.default_rng(seed)
    rms = float(np.linalg.norm(y)) / math.sqrt(points)
    y = y + NOISE * rms * (rng.standard_normal(points) + 1j * rng.standard_normal(points)) / math.sqrt(2)
    y = y * np.exp(1j * np.deg2rad(37.0))  # the survey's phase reference is arbitrary
    lines = [
        "# quantity = displacement",
        "# unit = µm",
        "# convention = 0-pk",
        f"# frequency = {frequency:g} Hz",
        f"# count = {points}",
        "point;value;phase" if phases else "point;value",
    ]
    for k, v in enumerate(y, start=1):
        lines.append(
            f"{k};{abs(v):.6g};{math.degrees(math.atan2(v.imag, v.real)):.4f}" if phases else f"{k};{abs(v):.6g}"
        )
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def genset_run(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """One CLI calibration of the genset against its stiffened/softened twin, with --write and JSON."""
    tmp = tmp_path_factory.mktemp("calibrate")
    true = truth(GENSET)
    survey = write_survey(true, tmp / "survey.csv")
    freqs = measured_frequencies(true)
    out = tmp / "calibrated.toml"
    res = run(
        GENSET,
        "--survey",
        survey,
        "--frequencies",
        ",".join(f"{f:g}" for f in freqs),
        "--write",
        out,
        "--format",
        "json",
    )
    assert res.exit_code == 0, res.output
    return {"json": json.loads(res.stdout), "written": out, "measured": freqs, "tmp": tmp, "survey": survey}


def test_recovers_known_factors_from_frequencies_and_shape(genset_run: dict[str, Any]) -> None:
    data = genset_run["json"]
    for key, true in (("mount_stiffness_factor", TRUE_C), ("bending_stiffness_factor", TRUE_EJ)):
        fitted, sigma = data[key]["value"], data[key]["sigma"]
        assert sigma is not None and 0 < sigma < 0.01, (key, sigma)  # the data pin the factor down to about 1 %
        assert abs(fitted - true) <= K_SIGMA * sigma, (key, fitted, sigma)
        assert not data[key]["at_bound"]
    assert data["dof"] == 3 + 2 * 27 - 2
    assert data["converged"]
    assert data["residual"] < data["residual_before"]
    # Residuals are noise: about NOISE per shape point (two parts of NOISE/√2 each).
    assert data["residual"] / math.sqrt(data["dof"]) == pytest.approx(NOISE / math.sqrt(2), rel=0.3)
    assert data["shape_after"]["mac"] > 0.999
    assert data["shape_after"]["compared"] == "complex"
    assert data["frequencies"]["matched_to"] == "full_fe"
    for measured, after in zip(genset_run["measured"], data["frequencies"]["after"]):
        assert after == pytest.approx(measured, rel=2e-3)


def test_recovers_factors_from_frequencies_only() -> None:
    machine = load(BEAM)
    true = truth(BEAM)
    cal = calibrate(machine, document(BEAM), frequencies=list(dgvib.analyse(true).frequencies.full_fe[:3]))
    # Exact frequencies: the factors come back to the solver's tolerance.
    assert cal.mount_factor.value == pytest.approx(TRUE_C, rel=1e-6)
    assert cal.frame_factor.value == pytest.approx(TRUE_EJ, rel=1e-6)
    assert cal.residual < 1e-8
    assert cal.dof == 1


def test_magnitudes_only_survey(tmp_path: Path) -> None:
    true = truth(GENSET)
    survey = write_survey(true, tmp_path / "mag.csv", phases=False)
    freqs = measured_frequencies(true)
    res = run(GENSET, "--survey", survey, "--frequencies", f"{freqs[0]:g},{freqs[2]:g}", "--format", "json")
    data = json.loads(res.stdout)
    # The stiffer calibrated mounts no longer isolate the rotor, and the softer frame brings
    # bending 3 near 120 Hz: the calibration says so and exits 1.
    assert res.exit_code == 1, res.output
    assert data["failures"] and all(f.startswith(("I101", "I102", "S204")) for f in data["failures"])
    assert any(f.startswith("I10") for f in data["failures"])
    assert data["shape_after"]["compared"] == "magnitudes"
    assert data["dof"] == 2 + 27 - 2
    for key, value in (("mount_stiffness_factor", TRUE_C), ("bending_stiffness_factor", TRUE_EJ)):
        assert abs(data[key]["value"] - value) <= K_SIGMA * data[key]["sigma"], data[key]


def test_write_round_trip(genset_run: dict[str, Any]) -> None:
    data, written = genset_run["json"], genset_run["written"]
    before, after = document(GENSET), tomllib.loads(written.read_text(encoding="utf-8"))
    s_c = data["mount_stiffness_factor"]["value"]
    s_ej = data["bending_stiffness_factor"]["value"]
    machine = load(GENSET)
    # Only the scaled stiffnesses differ, by the fitted factors (in SI), written with 7 significant
    # digits (io/writeback.py): 5e-7 relative at most.
    for i, (old, new, m) in enumerate(zip(before["mounts"], after["mounts"], machine.mounts)):
        assert new["stiffness"] == pytest.approx(float(m.stiffness or 0) * s_c, rel=5e-7), i
        assert {k: v for k, v in old.items() if k != "stiffness"} == {k: v for k, v in new.items() if k != "stiffness"}
    assert after["frame"]["bending_stiffness"] == pytest.approx(
        [v * s_ej for v in machine.frame.bending_stiffness], rel=5e-7
    )
    rest_old, rest_new = copy.deepcopy(before), copy.deepcopy(after)
    for doc in (rest_old, rest_new):
        for m in doc["mounts"]:
            del m["stiffness"]
        del doc["frame"]["bending_stiffness"]
    assert rest_old == rest_new
    # The written file analyses to the fitted frequencies.
    result = dgvib.analyse(load(written))
    assert list(result.frequencies.full_fe) == pytest.approx(data["frequencies"]["full_fe_after"], rel=1e-12)
    assert list(result.frequencies.full_fe[:3]) == pytest.approx(data["frequencies"]["after"], rel=1e-12)


def test_refuses_to_overwrite(genset_run: dict[str, Any]) -> None:
    target = genset_run["tmp"] / "existing.toml"
    target.write_text("keep me\n", encoding="utf-8")
    res = run(GENSET, "--frequencies", "4.5,4.6,30", "--write", target)
    assert res.exit_code == 2
    assert "exists" in res.stderr and "--force" in res.stderr
    assert target.read_text(encoding="utf-8") == "keep me\n"
    res = run(BEAM, "--frequencies", "2.5,3.3,34", "--write", target, "--force")
    assert res.exit_code == 0, res.output
    assert dgvib.analyse(load(target)).frequencies.full_fe[2] == pytest.approx(34, rel=1e-3)


def test_text_report() -> None:
    res = run(BEAM, "--frequencies", "2.5,3.3,34")
    assert res.exit_code == 0, res.output
    out = res.stdout
    assert "mount stiffness" in out and "frame bending stiffness" in out and "±" in out
    assert "measured" in out and "before" in out and "after" in out
    assert "full FE" in out


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ((BEAM,), "--survey"),
        ((BEAM, "--frequencies", "2.5,abc"), "cannot read"),
        ((BEAM, "--frequencies", "2.5,-3"), "not a natural frequency"),
        ((BEAM, "--frequencies", "3.3,2.5"), "ascending"),
        ((BEAM, "--frequencies", "1,2,3,4"), "4 frequencies"),
        ((BEAM, "--frequencies", "2.5"), "at least two"),
        ((CONFIGS / "missing.toml", "--frequencies", "2.5,3.3"), "no such file"),
        ((BEAM, "--survey", CONFIGS / "missing.csv"), "no such file"),
        ((BEAM, "--frequencies", "2.5,3.3", "--format", "xml"), "xml"),
    ],
)
def test_bad_input_exits_2(args: tuple[Any, ...], message: str) -> None:
    res = run(*args)
    assert res.exit_code == 2, res.output
    assert message in res.output


def test_survey_off_the_frame_exits_2(tmp_path: Path) -> None:
    survey = tmp_path / "off.csv"
    survey.write_text("# quantity = displacement\n# convention = 0-pk\nx;value\n1;10\n5;12\n12;9\n", encoding="utf-8")
    res = run(BEAM, "--survey", survey)
    assert res.exit_code == 2
    assert "outside the frame" in res.stderr


def test_mount_without_stiffness_exits_2(tmp_path: Path) -> None:
    import tomli_w

    doc = document(BEAM)
    for m in doc["mounts"]:
        del m["stiffness"]
        m["group"] = "all"
    path = tmp_path / "unchosen.toml"
    path.write_text(tomli_w.dumps(doc), encoding="utf-8")
    res = run(path, "--frequencies", "2.5,3.3,34")
    assert res.exit_code == 2, res.output
    assert "no stiffness" in res.stderr and "dgvib select" in res.stderr


def test_a_factor_on_its_bound_fails_and_writes_nothing(tmp_path: Path) -> None:
    """Measured frequencies 20× the model's: the mount factor would be 400, the bound is 10."""
    target = tmp_path / "calibrated.toml"
    full = dgvib.analyse(load(GENSET)).frequencies.full_fe
    measured = ",".join(f"{20 * f:.6g}" for f in full[:2])
    res = run(GENSET, "--frequencies", measured, "--write", target)
    assert res.exit_code == 1, res.output
    assert "ended on a bound" in res.stderr and "not written" in res.stderr
    assert not target.exists()
    forced = run(GENSET, "--frequencies", measured, "--write", target, "--force", "--format", "json")
    assert forced.exit_code == 1 and target.exists()
    assert json.loads(forced.stdout)["failures"]


def test_a_calibration_that_breaks_a_check_fails(tmp_path: Path) -> None:
    """A bending frequency of 13 Hz brings p within 20 % of the 12 Hz rotor: S101 passed before, fails after."""
    full = dgvib.analyse(load(GENSET)).frequencies.full_fe
    target = tmp_path / "calibrated.toml"
    res = run(GENSET, "--frequencies", f"{full[0]:.6g},{full[1]:.6g},13", "--write", target)
    assert res.exit_code == 1, res.output
    assert "S101" in res.stderr and "passed before calibration and fails after" in res.stderr
    assert not target.exists()


def test_write_to_stdout_is_the_machine_file_alone(genset_run: dict[str, Any]) -> None:
    """--write -: stdout is the calibrated file (valid TOML, the same as written to a file); the report
    goes to stderr."""
    true = truth(GENSET)
    freqs = ",".join(f"{f:g}" for f in measured_frequencies(true))
    res = run(GENSET, "--frequencies", freqs, "--write", "-", "--force")
    assert res.exit_code in (0, 1), res.output  # --force: written even when a check fails after it
    written = tomllib.loads(res.stdout)
    assert written["machine"] == document(GENSET)["machine"]
    assert "frame bending stiffness" in res.stderr and "Calibration of" not in res.stdout


@pytest.mark.parametrize("value", ["1e-300", "0.001", "1e7"])
def test_a_frequency_no_set_can_have_is_a_usage_error(value: str) -> None:
    """1e-300 Hz once ended in an internal error (NaN in the fit)."""
    res = run(GENSET, "--frequencies", f"4.1,{value}")
    assert res.exit_code == 2 and "not a natural frequency between 0.01 and 1e+06 Hz" in res.output
    assert "internal error" not in res.output


def test_a_spatial_file_scales_every_direction_of_its_mounts() -> None:
    """s_c on the lateral and longitudinal stiffness too: a spatial set keeps its mounts' proportions, and
    its static loads (static stiffness as given) do not move."""
    path = CONFIGS / "genset-9l-720.toml"
    machine = load(path)
    assert machine.spatial
    doc = scaled_document(document(path), machine, 1.25, 1.0)
    scaled = dgvib.Machine.model_validate(doc)
    for before, after in zip(machine.mounts, scaled.mounts):
        for key in ("stiffness", "stiffness_lateral", "stiffness_longitudinal"):
            assert float(getattr(after, key)) == pytest.approx(1.25 * float(getattr(before, key)), rel=1e-12)
    a, b = dgvib.analyse(machine), dgvib.analyse(scaled)
    assert a.rigid_body is not None and b.rigid_body is not None
    np.testing.assert_allclose(
        b.rigid_body.frequencies_hz, np.sqrt(1.25) * np.array(a.rigid_body.frequencies_hz), rtol=1e-9
    )
    assert a.spatial is not None and b.spatial is not None
    np.testing.assert_allclose(b.spatial.static[0].loads, a.spatial.static[0].loads, rtol=1e-9, atol=1e-6)
