"""``[model] bending_modes = "auto"`` and check S205: the check never passes a mode it left out.

Two cases found by trying dgvib as a mount designer would, written as fixtures from
their description, each against a full-FE harmonic solve written here (conftest
``full_fe_harmonic``: the dense FE beam on complex springs, a finer mesh, no reduction):

- an 8-cylinder 900 rpm set whose second bending mode lies 8 % below a 120 Hz
  excitation (twice line frequency): the paper's one-mode model passed it;
- a soft frame with an order-2 couple at its end, whose second-bending resonance at
  1213.6 rpm lies in the swept range: the one-mode sweep reported a tenth of a per
  cent of the amplitude there and said nothing.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import tomli_w
from scipy.optimize import minimize_scalar
from typer.testing import CliRunner

import dgvib
from conftest import CONFIGS, full_fe_harmonic, load_dict, with_modes
from dgvib.analysis.runup import sweep
from dgvib.cli import app
from dgvib.model import mounted
from dgvib.physics import criteria

TWO_PI = 2 * np.pi
LINE = "twice line frequency (60 Hz grid)"


def eight_cylinder(bending_modes: int | str = "auto") -> dict[str, Any]:
    """8L, 900 rpm, 1.8 MW on seven pairs of mounts; the second bending mode near 110 Hz."""
    return {
        "machine": {"name": "8L-900 generating set (test fixture)", "power": "1800 kW"},
        "frame": {
            "stations": [0.0, 0.8, 2.0, 3.4, 4.8, 5.6, 6.6, 7.6, 8.4],
            "mass_per_length": [2500, 7000, 8000, 8000, 4500, 6500, 6500, 2500],
            "bending_stiffness": [2.03e9, 3.38e9, 4.06e9, 4.06e9, 2.71e9, 3.04e9, 3.04e9, 2.03e9],
            "masses": [{"name": "generator rotor", "x": 6.6, "mass": 7000.0, "inertia": 1500.0}],
        },
        "mounts": [
            {"name": f"M{i + 1}", "x": x, "stiffness": "3.2 kN/mm", "count": 2, "loss_factor": 0.1}
            for i, x in enumerate([0.5, 1.7, 2.9, 4.1, 5.3, 6.5, 7.7])
        ],
        "rotor": {"speed": "900 rpm", "x": 6.6, "mass": 7000.0, "balance_grade": 6.3},
        "excitations": [{"name": LINE, "frequency": 120.0}, {"name": "firing order", "order": 4.0}],
        "model": {"bending_modes": bending_modes},
    }


def full_fe_resonance(machine: dgvib.Machine, lo: float, hi: float) -> float:
    """The frequency [Hz] in (lo, hi) where the full FE frame end answers a unit force at the other end most."""
    x0, x1 = float(machine.frame.stations[0]), float(machine.frame.stations[-1])
    mounts = [m.x for m in machine.mounts]

    def receptance(hz: float) -> float:
        fm, u = full_fe_harmonic(machine, mounts, TWO_PI * hz, "force", x0, 1.0)
        return -abs(fm.interpolate(u, [x1])[0])

    res = minimize_scalar(receptance, bounds=(lo, hi), method="bounded", options={"xatol": 1e-6})
    return float(res.x)


def test_a_second_bending_mode_near_an_excitation_fails_by_default() -> None:
    r = dgvib.analyse(load_dict(eight_cylinder()))
    sep = r.criteria["separation"]
    # f_cut = 1.5 × 1.2 × 120 Hz = 216 Hz keeps the second bending mode.
    assert r.mode_cutoff_hz == pytest.approx(float(criteria.mode_cutoff(120.0, sep)), rel=1e-12)
    assert r.bending_modes >= 2
    assert r.status == "fail"
    failed = [c for c in r.failed]
    assert [(c.code, c.excitation) for c in failed] == [("S204", LINE)]
    bending_2 = failed[0]
    assert "bending 2" in bending_2.frequency_name and -0.2 < bending_2.margin < 0
    # Its frequency is the full FE beam's resonance, within 1e-3 (the reduction error is ~1e-5).
    reference = full_fe_resonance(load_dict(eight_cylinder()), 100.0, 118.0)
    assert bending_2.frequency_hz == pytest.approx(reference, rel=1e-3)
    # The risk line names the failure, not the rigid body that is nearest its own limit.
    assert r.risk.partial_system == "bending" and "S204" in r.risk.message and "bending 2" in r.risk.message


def test_the_paper_model_leaves_the_mode_out_and_s205_fails() -> None:
    r = dgvib.analyse(load_dict(eight_cylinder(bending_modes=1)))
    assert r.bending_modes == 1 and r.mode_cutoff_hz is None
    assert [(c.code, c.excitation) for c in r.failed] == [("S205", LINE)]
    s205 = r.failed[0]
    reference = full_fe_resonance(load_dict(eight_cylinder()), 100.0, 118.0)
    assert s205.frequency_hz == pytest.approx(reference, rel=1e-3)
    assert s205.key == "model.bending_modes" and r.risk.partial_system == "bending"
    # Ignoring S205 turns the verdict back to the partial system nearest its limit.
    rest = r.selected(ignore=("S205",))
    assert rest.status == "pass" and "governs" in rest.risk.message


@pytest.mark.parametrize("fmt", ["text", "json", "sarif", "junit", "github", "markdown", "html", "json-lines"])
def test_s205_is_carried_in_every_format(tmp_path: Path, fmt: str) -> None:
    path = tmp_path / "eight.toml"
    path.write_text(tomli_w.dumps(eight_cylinder(bending_modes=1)), encoding="utf-8")
    out = tmp_path / "review.html"
    args = ["report", str(path), "--out", str(out)] if fmt == "html" else ["check", str(path), "--format", fmt]
    result = CliRunner().invoke(app, args, env={"NO_COLOR": "1", "COLUMNS": "200"})
    assert result.exit_code == (0 if fmt == "html" else 1), result.output
    text = out.read_text(encoding="utf-8") if fmt == "html" else result.stdout
    assert "S205" in text


def test_the_report_says_how_many_modes_and_why() -> None:
    doc = eight_cylinder()
    result = CliRunner().invoke(app, ["check", "-", "--stdin-filename", "eight.toml"], input=tomli_w.dumps(doc))
    r = dgvib.analyse(load_dict(doc))
    assert f"reduced model: {r.bending_modes} bending modes" in result.stdout
    assert "= 216.0 Hz" in result.stdout and '"auto"' in result.stdout
    explicit = CliRunner().invoke(
        app, ["check", "-", "--stdin-filename", "one.toml"], input=tomli_w.dumps(eight_cylinder(1))
    )
    assert "reduced model: 1 bending mode (as [model] bending_modes = 1)" in explicit.stdout


def soft_frame_with_end_couple() -> dgvib.Machine:
    """The soft 12.6 m frame of configs/genset-bending-resonance.toml with a 20 kN·m order-2 couple at its end."""
    doc = tomllib.loads((CONFIGS / "genset-bending-resonance.toml").read_text(encoding="utf-8"))
    end = doc["frame"]["stations"][-1]
    doc.setdefault("excitations", []).append({"name": "2nd-order couple", "order": 2, "moment": "20 kN*m", "x": end})
    return load_dict(doc)


def full_fe_rms(machine: dgvib.Machine, rpm: float, x: float) -> float:
    """Overall r.m.s. deflection [m] at x of every harmonic load, each solved on the full FE beam."""
    ms = mounted.mounted_set(with_modes(machine, 1))
    total = 0.0
    for h in ms.harmonics:
        fm, u = full_fe_harmonic(
            machine,
            [m.x for m in machine.mounts],
            TWO_PI * float(h.frequency_at(rpm)),
            h.kind,
            h.x,
            float(h.load_at(rpm, ms.rated_rpm)),
        )
        total += abs(fm.interpolate(u, [x])[0]) ** 2 / 2  # different orders: r.m.s. add
    return float(np.sqrt(total))


def test_sweep_finds_the_second_bending_resonance_by_default() -> None:
    machine = soft_frame_with_end_couple()
    s = sweep(machine, 0.0, 1500.0, 61)
    # The cut-off is set at the top of the range, every order: 4.5 × 1500/60 = 112.5 Hz.
    assert s.mode_cutoff_hz == pytest.approx(1.5 * 1.2 * 112.5, rel=1e-12) and s.bending_modes >= 2
    peak = next(p for p in s.peaks if "bending 2" in p.mode)
    assert peak.harmonic == "2nd-order couple" and 1150 < peak.rpm < 1250
    end = float(machine.frame.stations[-1])
    res = minimize_scalar(
        lambda n: -full_fe_rms(machine, n, end),
        bounds=(peak.rpm - 15, peak.rpm + 15),
        method="bounded",
        options={"xatol": 1e-4},
    )
    # Peak speed and height of the full FE beam, within 1e-3 (measured 1e-6 and 7e-4).
    assert peak.rpm == pytest.approx(float(res.x), rel=1e-3)
    assert peak.amplitude == pytest.approx(-float(res.fun), rel=1e-3)
    # With the paper's one mode the resonance is not there at all: no peak, and 1/300 of the amplitude.
    one = sweep(with_modes(machine, 1), 0.0, 1500.0, 61)
    assert not [p for p in one.peaks if 1150 < p.rpm < 1250]
    assert float(np.interp(peak.rpm, one.rpm, one.largest)) < peak.amplitude / 100
