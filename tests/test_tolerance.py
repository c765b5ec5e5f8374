"""Stiffness tolerances (issue 16 point 2): the frequency and isolation checks judged over them.

References, each independent of the code under test:
- the rigid-body partial systems and the six rigid-body modes scale exactly as √s when every mount
  stiffness is scaled by s (closed form);
- machine files written with the stiffnesses multiplied by hand and analysed on their own (the all-soft
  and all-stiff ends of every frequency's range);
- Weyl's monotonicity: Monte Carlo draws inside the box never widen the range the two corners give;
- re-description: a tolerance t and the factors [1 − t, 1 + t] describe the same box.
"""

from __future__ import annotations

import copy
import datetime as dt
import math
import tomllib
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dgvib import analyse
from dgvib.analysis.result import Result
from dgvib.errors import InputError
from dgvib.io.loader import loads
from dgvib.io.machine import Machine

ROOT = Path(__file__).resolve().parent.parent
NINE = tomllib.loads((ROOT / "configs" / "genset-9l-720.toml").read_text(encoding="utf-8"))
STIFFNESS = ("stiffness", "stiffness_lateral", "stiffness_longitudinal")


def check(doc: dict[str, Any], **kw: Any) -> Result:
    return analyse(Machine.model_validate(doc), **kw)


def with_tolerance(doc: dict[str, Any], t: float | None = None, factors: list[float] | None = None) -> dict[str, Any]:
    out = copy.deepcopy(doc)
    for m in out["mounts"]:
        if t is not None:
            m["tolerance"] = t
        if factors is not None:
            m["stiffness_factors"] = factors
    return out


def scaled(doc: dict[str, Any], s: float) -> dict[str, Any]:
    """``doc`` with every dynamic stiffness multiplied by ``s`` (written out, as a designer would), and the
    nominal analysis's mode counts."""
    out = copy.deepcopy(doc)
    machine = Machine.model_validate(doc)
    for m, entry in zip(out["mounts"], machine.mounts):
        for key in STIFFNESS:
            if getattr(entry, key) is not None:
                m[key] = float(getattr(entry, key)) * s
    nominal = check(doc)
    out["model"] = {"bending_modes": nominal.bending_modes, "lateral_modes": 2, "torsion_modes": 2}
    return out


def by_code(r: Result) -> dict[tuple[str, str, int], Any]:
    seen: dict[tuple[str, str], int] = {}
    out = {}
    for c in r.checks:
        n = seen.get((c.code, c.excitation), 0)
        seen[(c.code, c.excitation)] = n + 1
        out[(c.code, c.excitation, n)] = c
    return out


def test_rigid_body_frequencies_span_the_square_root_of_the_box() -> None:
    t = 0.15
    r = check(with_tolerance(NINE, t))
    assert r.tolerance is not None and r.tolerance.cases == ("all soft", "all stiff")
    nominal = check(NINE)
    for code, f in [("S102", nominal.frequencies.rigid[0]), ("S103", nominal.frequencies.rigid[1])] + [
        (f"S30{k + 1}", f) for k, f in enumerate(nominal.frequencies.rigid_body)
    ]:
        c = next(c for c in r.checks if c.code == code)
        assert c.nominal_hz == pytest.approx(f, rel=1e-12)
        assert c.frequency_range_hz == pytest.approx((f * math.sqrt(1 - t), f * math.sqrt(1 + t)), rel=1e-9)


def test_the_range_ends_are_the_hand_scaled_files() -> None:
    doc = with_tolerance(NINE, 0.1, [0.9, 1.2])
    low, high = 0.9 * 0.9, 1.1 * 1.2
    r = check(doc)
    soft, stiff = by_code(check(scaled(NINE, low))), by_code(check(scaled(NINE, high)))
    for key, c in by_code(r).items():
        if c.frequency_range_hz is None:
            continue
        ends = sorted([soft[key].frequency_hz, stiff[key].frequency_hz])
        assert c.frequency_range_hz == pytest.approx(tuple(ends), rel=1e-9), key


@settings(max_examples=5, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), t=st.floats(0.02, 0.3))
def test_samples_never_widen_the_corners_range(seed: int, t: float) -> None:
    """Weyl: every frequency is non-decreasing in every stiffness, so draws inside the box stay inside."""
    doc = with_tolerance(NINE, t)
    corners = {k: c.frequency_range_hz for k, c in by_code(check(doc)).items()}
    sampled = check(doc, samples=6, seed=seed)
    assert sampled.tolerance is not None and sampled.tolerance.samples == 6
    for key, c in by_code(sampled).items():
        if c.frequency_range_hz is not None:
            assert c.frequency_range_hz == pytest.approx(corners[key], rel=1e-9), key


def test_a_resonance_inside_the_range_fails_even_when_both_ends_pass() -> None:
    """p_T runs over 3.56–4.87 Hz at ±15 % and (0.9, 1.25): an excitation at 4.3 Hz lies inside."""
    doc = with_tolerance(NINE, 0.15)
    doc["excitations"] = [*doc.get("excitations", []), {"name": "slow", "frequency": 4.3}]
    doc["waivers"] = []
    r = check(doc)
    inside = [c for c in r.checks if c.excitation == "slow" and c.frequency_range_hz is not None]
    hit = [c for c in inside if c.frequency_range_hz[0] <= 4.3 <= c.frequency_range_hz[1]]
    assert hit and all(c.status == "fail" and c.margin == 0.0 for c in hit)
    assert all(c.worst_case == "a stiffness between all soft and all stiff" for c in hit)
    assert r.status == "fail"


def test_a_tolerance_and_its_factors_describe_the_same_box() -> None:
    a = check(with_tolerance(NINE, 0.12))
    b = check(with_tolerance(NINE, 0.0, [0.88, 1.12]))
    assert a.tolerance is not None and b.tolerance is not None
    assert a.tolerance.low == pytest.approx(b.tolerance.low) and a.tolerance.high == pytest.approx(b.tolerance.high)
    for ca, cb in zip(a.checks, b.checks):
        assert (ca.code, ca.status, ca.frequency_range_hz) == (cb.code, cb.status, pytest.approx(cb.frequency_range_hz))


def test_no_tolerance_no_cost_and_no_fields() -> None:
    r = check(NINE)
    assert r.tolerance is None and all(c.frequency_range_hz is None for c in r.checks)


def test_a_waiver_covers_a_failure_the_tolerance_brings() -> None:
    doc = with_tolerance(NINE, 0.15, [0.9, 1.25])
    failing = {c.code for c in check(doc).checks if c.status == "fail"}
    assert "I206" in failing  # 12 Hz over 5.57 Hz with every mount stiff
    doc["waivers"] = [{"code": "I206", "reason": "shop test", "approved_by": "A", "expires": dt.date(2099, 1, 1)}]
    r = check(doc)
    assert [c.status for c in r.checks if c.code == "I206"] == ["waived"]


@pytest.mark.parametrize(
    ("extra", "key"),
    [
        ("tolerance = 0.6", "mounts[0].tolerance"),
        ("tolerance = -0.1", "mounts[0].tolerance"),
        ("stiffness_factors = []", "mounts[0].stiffness_factors"),
        ("stiffness_factors = [0.0]", "mounts[0].stiffness_factors[0]"),
        ("stiffness_factors = [7]", "mounts[0].stiffness_factors[0]"),
    ],
)
def test_bad_tolerances_name_the_key(extra: str, key: str) -> None:
    text = (ROOT / "configs" / "genset-9l-720.toml").read_text(encoding="utf-8")
    text = text.replace('name = "M1"\n', f'name = "M1"\n{extra}\n', 1)
    with pytest.raises(InputError) as err:
        loads(text, "ship.toml")
    assert key in {e.key for e in (err.value, *err.value.others)}


def test_the_cli_samples_and_seed(tmp_path: Path) -> None:
    import json

    from typer.testing import CliRunner

    from dgvib.cli import app

    text = (ROOT / "configs" / "genset-9l-720.toml").read_text(encoding="utf-8")
    path = tmp_path / "ship.toml"
    path.write_text(text.replace('name = "M1"\n', 'name = "M1"\ntolerance = 0.1\n', 1), encoding="utf-8")
    runs = [
        json.loads(CliRunner().invoke(app, ["check", str(path), "--format", "json", *extra]).stdout)["results"][0]
        for extra in (["--samples", "3", "--seed", "7"], ["--samples", "3", "--seed", "7"], [])
    ]
    assert runs[0] == runs[1]
    assert runs[0]["tolerance"]["cases"] == ["all soft", "all stiff", "sample 1", "sample 2", "sample 3"]
    assert runs[2]["tolerance"]["samples"] == 0
    text_report = CliRunner().invoke(app, ["check", str(path)], env={"NO_COLOR": "1"}).stdout
    assert "Over the mounts' stiffness tolerance" in text_report


def test_select_writes_a_types_tolerance_and_check_judges_the_design_over_it(tmp_path: Path) -> None:
    import re as regex

    from typer.testing import CliRunner

    from dgvib.cli import app

    text = (ROOT / "configs" / "catalogues" / "illustrative-conical.toml").read_text(encoding="utf-8")
    catalogue = tmp_path / "spread.toml"
    catalogue.write_text(
        regex.sub(r"^(rated_load = .*)$", r"\1\ntolerance = 0.05\nstiffness_factors = [0.95]", text, flags=regex.M),
        encoding="utf-8",
    )
    out = tmp_path / "best.toml"
    args = ["select", str(ROOT / "configs" / "genset-9l-720-select.toml"), "-c", str(catalogue), "--top", "1"]
    result = CliRunner().invoke(app, [*args, "--jobs", "1", "--write", str(out)])
    assert result.exit_code in (0, 1), result.output
    if not out.exists():
        pytest.skip("no design held within the spread: nothing written to check")
    written = tomllib.loads(out.read_text(encoding="utf-8"))
    grouped = [m for m in written["mounts"] if "group" in m]
    assert grouped and all(m["tolerance"] == 0.05 and m["stiffness_factors"] == [0.95] for m in grouped)
    r = analyse(loads(out.read_text(encoding="utf-8"), str(out)))
    assert r.tolerance is not None and min(r.tolerance.low) == pytest.approx(0.95 * 0.95)


def test_the_designers_wider_tolerance_survives_select(tmp_path: Path) -> None:
    """An entry's ±15 % is never narrowed to its type's ±5 % by --write; the factors of both are kept."""
    import re as regex

    from typer.testing import CliRunner

    from dgvib.cli import app

    text = (ROOT / "configs" / "catalogues" / "illustrative-conical.toml").read_text(encoding="utf-8")
    catalogue = tmp_path / "spread.toml"
    catalogue.write_text(regex.sub(r"^(rated_load = .*)$", r"\1\ntolerance = 0.05", text, flags=regex.M), "utf-8")
    machine = (ROOT / "configs" / "genset-9l-720-select.toml").read_text(encoding="utf-8")
    machine = regex.sub(
        r"^(\[\[mounts\]\])$", r"\1\ntolerance = 0.15\nstiffness_factors = [1.02]", machine, flags=regex.M
    )
    path = tmp_path / "ship.toml"
    path.write_text(machine, encoding="utf-8")
    out = tmp_path / "best.toml"
    CliRunner().invoke(
        app, ["select", str(path), "-c", str(catalogue), "--top", "40", "--jobs", "1", "--write", str(out)]
    )
    if not out.exists():
        pytest.skip("no design held within the spread: nothing written")
    written = tomllib.loads(out.read_text(encoding="utf-8"))
    assert all(m["tolerance"] == 0.15 and m["stiffness_factors"] == [1.02] for m in written["mounts"])


def test_messages_say_the_tolerance_judged_them_and_bad_flags_are_usage_errors(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from dgvib.cli import app

    text = (ROOT / "configs" / "genset-9l-720.toml").read_text(encoding="utf-8")
    path = tmp_path / "ship.toml"
    path.write_text(text.replace("loss_factor = 0.1\n", "loss_factor = 0.1\ntolerance = 0.15\n"), encoding="utf-8")
    quiet = CliRunner().invoke(app, ["check", str(path), "-q"]).output
    assert "(over the stiffness tolerance:" in quiet and "judged at all stiff" in quiet
    assert CliRunner().invoke(app, ["check", str(path), "--seed", "-1"]).exit_code == 2
    plain = CliRunner().invoke(app, ["check", str(ROOT / "configs" / "uniform-beam.toml"), "--samples", "3", "-q"])
    assert "no mount gives a tolerance" in plain.output


def test_a_range_is_judged_at_its_worst() -> None:
    """Check's rule over a stiffness tolerance, and select's: 0 when the range holds the excitation, else the
    nearer end's (f − f_e)/f_e."""
    from dgvib.physics.criteria import separation_margin_over

    assert separation_margin_over(10.0, 14.0, 12.0) == 0.0
    assert separation_margin_over(13.0, 20.0, 12.0) == pytest.approx(1.0 / 12.0)
    assert separation_margin_over(5.0, 9.0, 12.0) == pytest.approx(-3.0 / 12.0)
    assert separation_margin_over(5.0, 5.0, 12.0) == pytest.approx(-7.0 / 12.0)
