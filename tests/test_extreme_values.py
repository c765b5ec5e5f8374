"""Values that make the model numerically meaningless are refused with their cause (issue 13 point 7).

Each case was once a PASS or a wrong message: a frame 1e50 N·m² stiff reported as an
"undamped resonance at the rotor speed", mounts of 1e300 N/m as "place mounts at two or
more positions", an unbalance of 1e300 kg·m as PASS with a deflection of 6.6e295 m, and
mounts 20 nm apart or of 1e-12 N/m as PASS with p_T1 = 0.00 Hz.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dgvib.analysis.check import analyse
from dgvib.errors import ModelError
from dgvib.io.loader import loads

BEAM = (Path(__file__).parents[1] / "configs" / "uniform-beam.toml").read_text(encoding="utf-8")


def beam(**replace: tuple[str, str]) -> str:
    text = BEAM
    for old, new in replace.values():
        assert old in text, old
        text = text.replace(old, new)
    return text


CASES = {
    "tiny mass per length": (
        beam(m=("mass_per_length = [5000.0]", "mass_per_length = [1e-300]")),
        "frame",
        "no finite frequency scale",
    ),
    "huge bending stiffness": (
        beam(ej=("bending_stiffness = [5.0e9]", "bending_stiffness = [1e50]")),
        "frame",
        "times above the set's rigid-body motion",
    ),
    "huge mount stiffness": (
        beam(k=("stiffness = 2.5e6 ", "stiffness = 1e300 "), k2=("stiffness = 2.5e6\n", "stiffness = 1e300\n")),
        "mounts",
        "rigid-body motion on its mounts (about 1.4e+147 Hz)",
    ),
    "tiny mount stiffness": (
        beam(k=("stiffness = 2.5e6 ", "stiffness = 1e-12 "), k2=("stiffness = 2.5e6\n", "stiffness = 1e-12\n")),
        "mounts",
        "below 0.001 Hz: they hold nothing",
    ),
    "huge unbalance": (
        beam(u=("unbalance = 0.2 ", "unbalance = 1e300 ")),
        "rotor",
        "more than its length (10 m)",
    ),
    "mounts 20 nm apart": (
        beam(x=("x = 9.0\nstiffness", "x = 1.00000002\nstiffness")),
        "mounts",
        "within 2e-08 m of one another",
    ),
    "one mount of 1e-12 N/m": (
        beam(k=("stiffness = 2.5e6 ", "stiffness = 1e-12 ")),
        "mounts",
        "mounts[0] holds 4e-19 of the stiffest entry's stiffness",
    ),
    "a frame of 1e-3 N·m²": (
        beam(ej=("bending_stiffness = [5.0e9]", "bending_stiffness = [1e-3]")),
        "frame",
        "the frame has almost no bending stiffness for its length",
    ),
    "everything 1e155 times": (
        beam(
            m=("mass_per_length = [5000.0]", "mass_per_length = [5e158]"),
            ej=("bending_stiffness = [5.0e9]", "bending_stiffness = [5e164]"),
            k=("stiffness = 2.5e6 ", "stiffness = 2.5e161 "),
            k2=("stiffness = 2.5e6\n", "stiffness = 2.5e161\n"),
            u=("unbalance = 0.2 ", "unbalance = 2e154 "),
        ),
        "frame",
        "overflows floating point",
    ),
    "mounts 20 µm apart": (
        beam(x=("x = 9.0\nstiffness", "x = 1.00002\nstiffness")),
        "mounts",
        "below 0.001 Hz: the mounts hardly restrain it",
    ),
}


@pytest.mark.parametrize("case", list(CASES))
def test_a_meaningless_model_is_refused_with_its_cause(case: str) -> None:
    text, key, cause = CASES[case]
    with pytest.raises(ModelError) as caught:
        analyse(loads(text, file="extreme.toml"))
    assert caught.value.code == "E004" and caught.value.key == key
    assert cause in caught.value.message, caught.value.message


def test_the_cases_fail_on_the_command_line_with_exit_2(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from dgvib.cli import app

    files = []
    for i, (text, _, _) in enumerate(CASES.values()):
        files.append(tmp_path / f"case{i}.toml")
        files[-1].write_text(text, encoding="utf-8")
    result = CliRunner().invoke(app, ["check", *map(str, files), "-q"], env={"NO_COLOR": "1"})
    assert result.exit_code == 2
    assert result.stderr.count("[E004]") == len(CASES) and "E900" not in result.stderr
    assert f"0 passed, 0 failed, {len(CASES)} could not be evaluated" in result.stdout + result.stderr


@settings(max_examples=25, deadline=None)
@given(
    mass=st.floats(1e-3, 1e3),
    stiffness=st.floats(1e-3, 1e3),
    spacing=st.floats(0.05, 1.0),
)
def test_engineering_magnitudes_are_never_refused(mass: float, stiffness: float, spacing: float) -> None:
    """No false E004 across six decades of mass and stiffness and any mount spacing from 5 % of the frame:
    the screens sit far outside where sets live."""
    text = beam(
        m=("mass_per_length = [5000.0]", f"mass_per_length = [{5000.0 * mass!r}]"),
        ej=("bending_stiffness = [5.0e9]", f"bending_stiffness = [{5.0e9 * stiffness!r}]"),
        x=("x = 9.0\nstiffness", f"x = {1.0 + 8.0 * spacing!r}\nstiffness"),
    )
    result = analyse(loads(text, file="ordinary.toml"))
    assert min(result.frequencies.rigid) > 1e-3


def test_an_implausible_amplitude_warns() -> None:
    """An unbalance of 1.4e5 kg·m shakes the 10 m frame 9.3 m: below the frame's length, so no E004,
    but W112 says no mounted set runs so."""
    result = analyse(loads(beam(u=("unbalance = 0.2 ", "unbalance = 1.4e5 ")), file="shaken.toml"))
    assert [w.code for w in result.warnings] == ["W112"] and "9.3e+03 mm" in result.warnings[0].message
    assert "W112" not in {w.code for w in analyse(loads(BEAM, file="beam.toml")).warnings}
