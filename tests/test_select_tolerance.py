"""`dgvib select` ranks by the worst margin over the mounts' stiffness tolerance (issue 16 point 2).

References, each independent of the code under test:
- the catalogue scaled by hand (every type's dynamic stiffness times its low and its high multiplier,
  static stiffness as it is) searched without any tolerance: its frequencies are each candidate's ends
  (Weyl's monotonicity), and the worst margin is worked out here from them by `dgvib check`'s rule;
- the best design by margin over the tolerance is the brute-force maximum of that worst margin;
- a tolerance of 0 is no tolerance;
- every design the search writes is judged by `dgvib check` over the same tolerance.
"""

from __future__ import annotations

import copy
import math
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import tomli_w

import dgvib
from conftest import PLANE_NINE
from dgvib.analysis import selection, selection_kernel
from dgvib.io.catalogue import CatalogueMount, load_catalogue, merge
from dgvib.physics import criteria

ROOT = Path(__file__).resolve().parents[1]
CATALOGUE = ROOT / "configs" / "catalogues" / "illustrative-conical.toml"
SPATIAL_NINE = ROOT / "configs" / "genset-9l-720-select-spatial.toml"
GROUPS = ["A"] * 3 + ["B"] * 4 + ["C"] * 3
SELECT = [
    {"name": "A", "types": ["ILC-42-NR-S", "ILC-42-NR-M", "ILC-45-NR", "ILC-50-NR", "ILC-40-CR", "ILC-35-NR"]},
    {"name": "B", "types": ["ILC-42-NR-S", "ILC-42-NR-M", "ILC-45-NR", "ILC-50-NR", "ILC-35-NR"]},
    {
        "name": "C",
        "types": ["ILC-42-NR-S", "ILC-45-NR", "ILC-50-NR"],
        "x_options": [[8.1, 9.2, 10.3], [8.0, 9.1, 10.2]],
    },
]


def plane_doc() -> dict[str, Any]:
    doc = tomllib.loads(PLANE_NINE.read_text(encoding="utf-8"))
    doc["model"] = {"bending_modes": 1}
    for m, g in zip(doc["mounts"], GROUPS, strict=True):
        m["group"] = g
        for key in ("stiffness", "loss_factor"):
            m.pop(key, None)
    doc["select"] = {"group": SELECT}
    return doc


def catalogue(tolerance: float | None = None, factors: list[float] | None = None) -> dict[str, CatalogueMount]:
    types = merge([load_catalogue(CATALOGUE)])
    update: dict[str, Any] = {}
    if tolerance is not None:
        update["tolerance"] = tolerance
    if factors is not None:
        update["stiffness_factors"] = factors
    return {name: t.model_copy(update=update) for name, t in types.items()} if update else types


def by_hand(types: dict[str, CatalogueMount], factor: float) -> dict[str, CatalogueMount]:
    """Every type's dynamic stiffness times ``factor`` written out, its static stiffness kept, no tolerance."""
    out = {}
    for name, t in types.items():
        update: dict[str, Any] = {"static_stiffness": t.static, "dynamic_ratio": None, "tolerance": None}
        update["stiffness_factors"] = None
        for key in ("stiffness", "stiffness_lateral", "stiffness_longitudinal"):
            if getattr(t, key) is not None:
                update[key] = getattr(t, key) * factor
        out[name] = t.model_copy(update=update)
    return out


def worst_by_hand(low: np.ndarray, high: np.ndarray, fe: np.ndarray, crit: Any, isolated: list[int]) -> np.ndarray:
    """`dgvib check`'s rule over a tolerance: a frequency anywhere in [low, high]; separation at the end nearer the
    excitation (0 when the range holds it), isolation at the high end. Written out loop by loop."""
    out = np.empty(low.shape[0])
    for i in range(low.shape[0]):
        worst = math.inf
        for j in range(low.shape[1]):
            lo, hi = low[i, j], high[i, j]
            for f_e in fe:
                d = 0.0 if lo <= f_e <= hi else min(abs(lo - f_e), abs(hi - f_e)) / f_e
                worst = min(worst, d / crit.separation - 1.0)
            if j in isolated:
                worst = min(worst, (fe[0] / hi) / crit.isolation_ratio - 1.0)
        out[i] = worst
    return out


@pytest.fixture(scope="module")
def plane() -> dgvib.Machine:
    return dgvib.io.loads(tomli_w.dumps(plane_doc()))


def test_the_worst_margin_is_the_hand_scaled_catalogues_ends(plane: dgvib.Machine) -> None:
    t = 0.15
    space = selection.design_space(plane, catalogue(t, [0.9, 1.1]))
    low, high = (1 - t) * 0.9, (1 + t) * 1.1
    soft = selection.design_space(plane, by_hand(catalogue(), low))
    stiff = selection.design_space(plane, by_hand(catalogue(), high))
    assert space.spread is not None and soft.spread is None
    idx = np.arange(space.size)
    got = selection_kernel.evaluate(space, idx)
    ends = [selection_kernel.evaluate(s, idx) for s in (soft, stiff)]
    freqs = [np.column_stack([e[name] for name in selection_kernel.METRICS[:6]]) for e in ends]
    assert np.all(freqs[0] <= freqs[1] * (1 + 1e-12))  # Weyl: soft below stiff, frequency by frequency
    want = worst_by_hand(freqs[0], freqs[1], space.excitation_hz, plane.criteria, isolated=[1, 2])
    np.testing.assert_allclose(got["margin"], want, rtol=0, atol=1e-12)
    nominal = selection_kernel.evaluate(selection.design_space(plane, catalogue()), idx)
    assert np.all(got["margin"] <= nominal["margin"] + 1e-12)  # a tolerance only takes margin away
    assert np.any(got["margin"] < nominal["margin"] - 1e-3)
    for name in ("static_margin", "mount_force_sum", "max_load", *selection_kernel.METRICS[:6]):
        np.testing.assert_array_equal(got[name], nominal[name])  # the rest stays nominal, as check's


def test_a_tolerance_of_zero_is_none(plane: dgvib.Machine) -> None:
    idx = np.arange(0, 180, 7)
    zero = selection_kernel.evaluate(selection.design_space(plane, catalogue(0.0)), idx)
    none = selection_kernel.evaluate(selection.design_space(plane, catalogue()), idx)
    np.testing.assert_allclose(zero["margin"], none["margin"], rtol=0, atol=1e-12)


def test_vectorised_and_single_design_paths_agree_over_the_tolerance(plane: dgvib.Machine) -> None:
    space = selection.design_space(plane, catalogue(0.2))
    idx = np.arange(0, space.size, 5)
    vec = selection_kernel.evaluate(space, idx)
    for j, i in enumerate(idx):
        one = selection_kernel.evaluate_one(space, space.options(int(i)))
        assert abs(one["margin"] - vec["margin"][j]) <= 1e-12, (int(i), one["margin"], vec["margin"][j])


def test_the_best_by_margin_is_the_brute_force_best_over_the_tolerance(plane: dgvib.Machine) -> None:
    space = selection.design_space(plane, catalogue(0.15))
    metrics = selection_kernel.evaluate(space, np.arange(space.size))
    feasible = np.flatnonzero((metrics["margin"] >= 0) & (metrics["static_margin"] >= 0))
    assert 0 < feasible.size < space.size
    found = selection.search(space, objective="margin", top=3)
    assert found.feasible == feasible.size
    best = max(feasible, key=lambda i: (metrics["margin"][i], -i))
    assert metrics["margin"][found.best[0]] == pytest.approx(metrics["margin"][best], abs=1e-12)


def test_the_spatial_search_judges_the_six_modes_over_the_tolerance() -> None:
    machine = dgvib.load(SPATIAL_NINE)
    t = 0.2
    space = selection.design_space(machine, catalogue(t))
    soft = selection.design_space(machine, by_hand(catalogue(), 1 - t))
    stiff = selection.design_space(machine, by_hand(catalogue(), 1 + t))
    idx = np.arange(min(space.size, 400))
    digits = list(np.unravel_index(idx, space.shape))
    got = selection_kernel.rigid_body_margin(space, digits)
    lo, hi = (selection_kernel.rigid_body_hz(s, digits) for s in (soft, stiff))
    want = worst_by_hand(lo, hi, space.excitation_hz, machine.criteria, isolated=list(range(6)))
    want[lo.min(axis=1) < 0.5] = -np.inf
    finite = np.isfinite(want)
    np.testing.assert_allclose(got[finite], want[finite], rtol=0, atol=1e-12)
    assert np.array_equal(np.isfinite(got), finite)
    for i in idx[::40]:
        one = selection_kernel.evaluate_one(space, space.options(int(i)))
        assert one["rigid_body_margin"] == pytest.approx(float(got[i]), abs=1e-9)


def test_written_designs_are_judged_by_check_over_the_same_tolerance(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from dgvib.cli import app

    cat = tmp_path / "cat.toml"
    doc = tomllib.loads(CATALOGUE.read_text(encoding="utf-8"))
    for m in doc["mount"]:
        m["tolerance"] = 0.1
    cat.write_text(tomli_w.dumps(doc), encoding="utf-8")
    ship = tmp_path / "ship.toml"
    ship.write_text(tomli_w.dumps(plane_doc()), encoding="utf-8")
    best = tmp_path / "best.toml"
    run = CliRunner().invoke(
        app, ["select", str(ship), "--catalogue", str(cat), "--objective", "margin", "--write", str(best)]
    )
    assert run.exit_code == 0, run.output
    written = dgvib.load(best)
    assert all(m.tolerance == 0.1 for m in written.mounts)
    result = dgvib.analyse(written)
    judged = [c for c in result.checks if c.frequency_range_hz is not None]
    assert judged and result.tolerance is not None
    space = selection.design_space(dgvib.io.loads(tomli_w.dumps(plane_doc())), catalogue(0.1))
    metrics = selection_kernel.evaluate(space, np.arange(space.size))
    feasible = (metrics["margin"] >= 0) & (metrics["static_margin"] >= 0)
    worst = min(criteria.normalised_margin(c.kind, c.margin or 0.0, c.required) for c in judged if c.kind != "static")
    # The paper's model is the search's own (bending_modes = 1): check's worst margin over the tolerance is the
    # best the search found among the feasible designs.
    assert float(worst) == pytest.approx(float(metrics["margin"][feasible].max()), abs=1e-6)


def test_entries_tolerance_joins_the_types(plane: dgvib.Machine) -> None:
    doc = copy.deepcopy(plane_doc())
    for m in doc["mounts"]:
        m["tolerance"] = 0.25
    widest = dgvib.io.loads(tomli_w.dumps(doc))
    a = selection_kernel.evaluate(selection.design_space(widest, catalogue(0.1)), np.arange(30))
    b = selection_kernel.evaluate(selection.design_space(plane, catalogue(0.25)), np.arange(30))
    np.testing.assert_allclose(a["margin"], b["margin"], rtol=0, atol=1e-12)


SELECT_EXAMPLE = ROOT / "configs" / "genset-9l-720-select.toml"


def _select_and_check(tmp_path: Path, doc: dict[str, Any]) -> tuple[Any, dict[str, Any], dgvib.Machine]:
    from typer.testing import CliRunner

    from dgvib.cli import app

    ship = tmp_path / "ship.toml"
    ship.write_text(tomli_w.dumps(doc), encoding="utf-8")
    best = tmp_path / "best.toml"
    run = CliRunner().invoke(
        app,
        [
            "select",
            str(ship),
            "--catalogue",
            str(CATALOGUE),
            "--objective",
            "margin",
            "--write",
            str(best),
            "--format",
            "json",
        ],
    )
    import json

    return run, json.loads(run.stdout), dgvib.load(best) if best.exists() else None  # type: ignore[return-value]


def test_entries_with_their_own_tolerances_are_judged_each_at_its_own(tmp_path: Path) -> None:
    """The re-probe's false red: M3 ±10 % × 1.4 and M5 ±25 % in one group, the rest without; the search judges
    each entry over its own box, as `check` judges the written file (no longer the group's widest)."""
    doc = tomllib.loads(SELECT_EXAMPLE.read_text(encoding="utf-8"))
    doc["model"] = {"bending_modes": 1}
    doc["mounts"][2].update(tolerance=0.1, stiffness_factors=[1.4])
    doc["mounts"][4].update(tolerance=0.25)
    run, report, written = _select_and_check(tmp_path, doc)
    assert run.exit_code == 0, run.output
    assert report["feasible"] > 0 and report["margins_over_tolerance"]
    result = dgvib.analyse(written)
    judged = [c for c in result.checks if c.kind != "static" and c.frequency_hz is not None]
    worst = min(float(criteria.normalised_margin(c.kind, c.margin or 0.0, c.required)) for c in judged)
    assert result.status == "pass"
    assert worst == pytest.approx(report["designs"][0]["margin"], abs=1e-6)


def test_one_explicit_position_option_is_the_one_written(tmp_path: Path) -> None:
    """The re-probe found a group's single x_options entry evaluated but not written."""
    doc = tomllib.loads(SELECT_EXAMPLE.read_text(encoding="utf-8"))
    doc["select"]["group"][0]["x_options"] = [[8.0, 9.1, 10.2]]
    run, report, written = _select_and_check(tmp_path, doc)
    assert run.exit_code == 0, run.output
    name = doc["select"]["group"][0]["name"]
    entries = [i for i, m in enumerate(doc["mounts"]) if m.get("group") == name]
    assert [written.mounts[i].x for i in entries] == [8.0, 9.1, 10.2]
    assert report["designs"][0]["positions"] == {name: [8.0, 9.1, 10.2]}


@pytest.mark.parametrize("path", [PLANE_NINE, SPATIAL_NINE], ids=["plane", "spatial"])
def test_vectorised_and_single_design_paths_agree_with_entry_tolerances(path: Path) -> None:
    doc = plane_doc() if path == PLANE_NINE else tomllib.loads(path.read_text(encoding="utf-8"))
    doc["mounts"][0].update(tolerance=0.3)
    doc["mounts"][1].update(stiffness_factors=[0.8, 1.3])
    machine = machine_of(doc)
    space = selection.design_space(machine, catalogue(0.05))
    idx = np.arange(0, space.size, max(1, space.size // 60))
    vec = selection_kernel.evaluate(space, idx)
    for j, i in enumerate(idx):
        one = selection_kernel.evaluate_one(space, space.options(int(i)))
        assert abs(one["margin"] - vec["margin"][j]) <= 1e-9, (int(i), one["margin"], vec["margin"][j])


def machine_of(doc: dict[str, Any]) -> dgvib.Machine:
    from dgvib.io.loader import loads

    return loads(tomli_w.dumps(doc))
