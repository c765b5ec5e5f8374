"""`dgvib select` on a machine analysed in space: the six rigid-body modes and the statics in the search.

Machine files are built in tmp_path from configs/genset-9l-720-select-spatial.toml (three
groups, inclined mirror pairs, no [machine] power) and configs/genset-9l-720-inclined.toml
(with power: the torque reaction is a static case). References, each independent of the batched
kernel: :func:`dgvib.model.spatial.spatial_set` (scipy's generalised eigh) and `dgvib check` on
the filled-in or written file; the single-design path :func:`selection_kernel.evaluate_one`
(dense solves); brute force over small design spaces.
"""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

import dgvib
from dgvib.analysis import selection, selection_kernel
from dgvib.cli import app
from dgvib.errors import InputError
from dgvib.io.catalogue import load_catalogue, loads_catalogue, merge
from dgvib.model import spatial
from dgvib.physics import criteria

ROOT = Path(__file__).resolve().parents[1]
SPATIAL = ROOT / "configs" / "genset-9l-720-select-spatial.toml"
INCLINED = ROOT / "configs" / "genset-9l-720-inclined.toml"
CATALOGUE = ROOT / "configs" / "catalogues" / "illustrative-conical.toml"
GOOD = ["ILC-42-NR-S", "ILC-42-NR-M", "ILC-45-NR", "ILC-50-NR"]
#: The keys a spatial --write fills in (y, z and inclination are the file's).
FILLED = {
    "type",
    "stiffness",
    "stiffness_lateral",
    "stiffness_longitudinal",
    "loss_factor",
    "static_stiffness",
    "rated_load",
    "max_deflection",
    "max_load",
}
#: Check codes of the six rigid-body modes.
RIGID_CODES = {*(f"S30{k}" for k in range(1, 7)), *(f"I20{k}" for k in range(1, 7))}


# ---------------------------------------------------------------- helpers


def left_to_select(doc: dict[str, Any], class_cases: bool = False) -> dict[str, Any]:
    """``doc`` with its grouped mounts left to `dgvib select` (no stiffness of any axis, no loss factor;
    y, z and inclination stay), judged with one bending mode, the search's own: select and check judge
    the same checks. Its load cases are gravity and the rated torque (with power), unless
    ``class_cases``: the class rules' inclinations, under which few of the catalogue's types hold."""
    if class_cases:
        doc.pop("load_cases", None)
    else:
        doc["load_cases"] = [{"name": "rated torque", "torque": "rated"}] if "power" in doc["machine"] else []
    for m in doc["mounts"]:
        if "group" in m:
            for key in ("stiffness", "stiffness_lateral", "stiffness_longitudinal", "loss_factor"):
                m.pop(key, None)
    doc["model"] = {"bending_modes": 1}
    return doc


def template(select: list[dict[str, Any]] | None = None) -> dict[str, Any]:
    """The shipped spatial example as a selection template, with ``select`` as its [[select.group]]."""
    doc = left_to_select(tomllib.loads(SPATIAL.read_text(encoding="utf-8")))
    if select is not None:
        doc["select"] = {"group": select}
    return doc


def grouped(path: Path, groups: list[str], class_cases: bool = False) -> dict[str, Any]:
    """``path``'s document with its mounts in ``groups`` (one name per entry), left to `dgvib select`
    (the file's own [[select.group]] choices dropped)."""
    doc = tomllib.loads(path.read_text(encoding="utf-8"))
    doc.pop("select", None)
    for m, g in zip(doc["mounts"], groups, strict=True):
        m["group"] = g
    return left_to_select(doc, class_cases)


def write_doc(path: Path, doc: dict[str, Any]) -> Path:
    path.write_text(tomli_w.dumps(doc), encoding="utf-8")
    return path


def catalogue() -> dict[str, Any]:
    return merge([load_catalogue(CATALOGUE)])


def space_of(path: Path, types: dict[str, Any] | None = None) -> selection.Space:
    return selection.design_space(dgvib.load(path), types if types is not None else catalogue())


def filled_machine(space: selection.Space, document: dict[str, Any], index: int) -> dgvib.Machine:
    """Candidate ``index`` filled into the file as `select --write` fills it, read back as `check` reads it."""
    doc = selection.filled_document(document, space, space.options(index))
    return dgvib.loads(tomli_w.dumps(doc))


def digits_of(space: selection.Space, indices: Any) -> list[np.ndarray]:
    return [np.asarray(d) for d in np.unravel_index(np.asarray(indices, dtype=np.int64), space.shape)]


def invoke(*args: Any):
    result = CliRunner().invoke(app, [str(a) for a in args])
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(result.exception)
    return result


def select_json(path: Path, *extra: Any, catalogue_file: Path = CATALOGUE) -> tuple[int, dict[str, Any], str]:
    r = invoke("select", path, "--catalogue", catalogue_file, "--format", "json", "--jobs", 1, *extra)
    return r.exit_code, (json.loads(r.stdout) if r.stdout.strip() else {}), r.stderr


def check_json(path: Path) -> dict[str, Any]:
    r = invoke("check", path, "--format", "json")
    assert r.exit_code in (0, 1), r.stderr
    (result,) = json.loads(r.stdout)["results"]
    return result


def normalised(c: Any) -> float:
    """A check's normalised margin (≥ 0 passes), from a JSON check or a Check."""
    get = c.get if isinstance(c, dict) else lambda k: getattr(c, k)
    if get("reference") is not None:  # M104: the least compression over the mean one
        return float(get("value")) / float(get("reference"))
    judged = get("value") if get("kind") == "static" else get("margin")
    return float(criteria.normalised_margin(get("kind"), float(judged), get("required")))


def rigid_margin_of(checks: Any) -> float:
    return min(normalised(c) for c in checks if (c["code"] if isinstance(c, dict) else c.code) in RIGID_CODES)


def static_margin_of(checks: Any) -> float:
    return min(normalised(c) for c in checks if (c["kind"] if isinstance(c, dict) else c.kind) == "static")


def feasible(metrics: dict[str, float]) -> bool:
    return metrics["margin"] >= 0 and metrics["static_margin"] >= 0 and math.isfinite(metrics["mount_force_sum"])


@pytest.fixture(scope="module")
def shipped_space() -> tuple[selection.Space, dict[str, Any]]:
    """The shipped spatial example (24 × 24 × 48 candidates) and its document."""
    return space_of(SPATIAL), tomllib.loads(SPATIAL.read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def written(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """`select --write best.toml` on a spatial template (no stiffness of any axis on its mounts), then check."""
    folder = tmp_path_factory.mktemp("spatial")
    select = [
        {"name": "free end", "types": [*GOOD, "ILC-40-CR", "ILC-35-NR"]},
        {"name": "engine", "types": [*GOOD, "ILC-50-CR"]},
        {"name": "generator", "types": GOOD, "x_options": [[8.1, 9.2, 10.3], [8.0, 9.1, 10.2]]},
    ]
    machine = write_doc(folder / "ship.toml", template(select=select))
    best = folder / "best.toml"
    code, report, err = select_json(machine, "--top", 6, "--write", best)
    return {
        "machine": machine,
        "best": best,
        "code": code,
        "report": report,
        "stderr": err,
        "check": check_json(best) if best.exists() else None,
        "space": space_of(machine),
    }


# ---------------------------------------------------------------- 1. the batched kernel vs the spatial model


def test_kernel_rigid_body_frequencies_are_the_spatial_models(shipped_space: Any) -> None:
    space, document = shipped_space
    assert space.spatial is not None
    rng = np.random.default_rng(14)
    idx = np.unique(np.concatenate([[0, space.size - 1], rng.integers(0, space.size, 40)]))
    got = selection_kernel.rigid_body_hz(space, digits_of(space, idx))
    assert got.shape == (idx.size, 6)
    for j, i in enumerate(idx):
        ref = spatial.spatial_set(filled_machine(space, document, int(i))).rigid_body.frequencies_hz
        np.testing.assert_allclose(got[j], ref, rtol=1e-9, atol=0, err_msg=f"candidate {i}")
    # Not degenerate: the candidates' modes differ (types and positions), and lie where mounts put them.
    assert np.ptp(got[:, 0]) > 0.5 and 0.5 < got.min() and got.max() < 15.0


def test_kernel_margins_are_checks_margins_of_the_filled_file(shipped_space: Any) -> None:
    """rigid_body_margin is S301–S306 and I201–I206 of `dgvib check`, static_margin its M101–M104."""
    space, document = shipped_space
    rng = np.random.default_rng(7)
    idx = np.unique(rng.integers(0, space.size, 12))
    with np.errstate(all="ignore"):
        vec = selection_kernel.evaluate(space, idx)
    assert set(vec) == {*selection_kernel.METRICS, *selection_kernel.SPATIAL_METRICS}
    for j, i in enumerate(idx):
        result = dgvib.analyse(filled_machine(space, document, int(i)))
        assert abs(vec["rigid_body_margin"][j] - rigid_margin_of(result.checks)) <= 1e-9, i
        # The written static_stiffness has 7 significant digits (stiffness / dynamic_ratio).
        assert abs(vec["static_margin"][j] - static_margin_of(result.checks)) <= 1e-5, i


def test_vectorised_and_single_design_paths_agree(tmp_path: Path) -> None:
    """evaluate (batched eigvalsh, LDLᵀ) and evaluate_one (scipy's eigh, dense solves) to 1e-12, on a
    set with static and peak load cases (a heel with trim, a roll with its period about an axis above, the
    torque), single mounts at ±y and a group whose entries are inclined differently."""
    doc = grouped(INCLINED, ["A"] * 3 + ["B"] * 4 + ["C"] * 3)
    doc["load_cases"] = [
        {"name": "heel", "heel": 5.0, "trim": -2.0},
        {"name": "roll", "roll": 10.0, "roll_period": 9.0, "roll_axis_z": 3.0},
        {"name": "rated torque", "torque": "rated"},
    ]
    for i, m in enumerate(doc["mounts"]):
        if i in (3, 5):  # two of B's entries inclined otherwise
            m["inclination"] = 30.0
    # One pair replaced by two single mounts, port and starboard, of different heights.
    port = dict(doc["mounts"][8], name="M9 port", count=1, y=0.85, z=0.05)
    starboard = dict(doc["mounts"][8], name="M9 starboard", count=1, y=-0.85, inclination=-25.0)
    doc["mounts"][8:9] = [port, starboard]
    doc["select"] = {
        "group": [
            {"name": "A", "x_options": [[0.4, 1.5, 2.6], [0.3, 1.6, 2.6]]},
            {
                "name": "C",
                "types": [*GOOD, "ILC-30-NR", "ILC-35-NR", "ILC-40-CR", "ILC-50-CR", "ILC-60-NR", "ILY-40-CR"],
            },
        ]
    }
    space = space_of(write_doc(tmp_path / "ship.toml", doc))
    assert space.spatial is not None and space.spatial.static.loads.shape == (4, 6)
    assert list(space.spatial.static.steady) == [True, True, False, True]
    rng = np.random.default_rng(20260611)
    with np.errstate(all="ignore"):
        every = selection_kernel.evaluate(space, np.arange(space.size))
    ok = np.flatnonzero((every["margin"] >= 0) & (every["static_margin"] >= 0))
    idx = np.unique(
        np.concatenate([[0, space.size - 1], rng.integers(0, space.size, 300), ok[:: max(1, ok.size // 60)]])
    )
    with np.errstate(all="ignore"):
        vec = selection_kernel.evaluate(space, idx)
    names = (*selection_kernel.METRICS, *selection_kernel.SPATIAL_METRICS)
    bad = []
    for j, i in enumerate(idx):
        one = selection_kernel.evaluate_one(space, space.options(int(i)))
        assert set(one) == set(names)
        for name in names:
            a, b = float(vec[name][j]), one[name]
            tol = 1e-12 if "margin" in name else 1e-12 * max(abs(a), abs(b))
            if name == "level_difference":  # max − min of deflections ~20 mm
                tol = 1e-12 * max(one["max_deflection"], abs(b))
            if not (a == b or abs(a - b) <= tol):
                bad.append((int(i), name, a, b))
    assert not bad, f"{len(bad)} disagreements, e.g. {bad[:5]}"
    ok = (vec["margin"] >= 0) & (vec["static_margin"] >= 0)
    assert 0 < ok.sum() < idx.size
    assert (vec["rigid_body_margin"] < 0).any() and (vec["static_margin"] < 0).any()


def test_block_path_equals_the_general_vectorised_path(tmp_path: Path) -> None:
    doc = grouped(SPATIAL, ["A"] * 3 + ["B"] * 4 + ["C"] * 2 + ["D"])
    doc["select"] = {"group": [{"name": "A", "x_options": [[0.4, 1.5, 2.6], [0.5, 1.6, 2.7]]}]}
    space = space_of(write_doc(tmp_path / "ship.toml", doc))
    block = selection_kernel.block_of(space)
    assert block is not None and block.first >= 1
    for slow in (0, space.size // block.size - 1):
        fast = selection_kernel.evaluate_block(space, block, slow)
        with np.errstate(all="ignore"):
            plain = selection_kernel.evaluate(space, np.arange(slow * block.size, (slow + 1) * block.size))
        for name in (*selection_kernel.METRICS, *selection_kernel.SPATIAL_METRICS):
            a, b = fast[name], plain[name]
            assert np.array_equal(np.isfinite(a), np.isfinite(b)), name
            both = np.isfinite(a) & np.isfinite(b)
            np.testing.assert_allclose(
                a[both], b[both], rtol=1e-12, atol=1e-12 if "margin" in name else 0, err_msg=name
            )


# ---------------------------------------------------------------- 2. the lazy six modes change nothing a scan finds


def _brute(space: selection.Space) -> dict[str, np.ndarray]:
    with np.errstate(all="ignore"):
        return selection_kernel.evaluate(space, np.arange(space.size))  # every candidate solved in full


@pytest.mark.parametrize("isolation", [2.5, 3.6])
def test_scan_finds_what_the_full_evaluation_finds(tmp_path: Path, isolation: float) -> None:
    """A scan solves the six modes only where they can matter (:meth:`Scan.bound`): the same feasible
    count, best designs, Pareto front and, with nothing feasible (isolation 3.6), closest candidates."""
    doc = grouped(SPATIAL, ["A"] * 3 + ["B"] * 4 + ["C"] * 2 + ["D"])
    doc["criteria"]["isolation_ratio"] = isolation
    space = space_of(write_doc(tmp_path / "ship.toml", doc))
    block = selection_kernel.block_of(space)
    assert block is not None and space.size >= 20 * block.size  # many blocks: most solved lazily
    full = _brute(space)
    with np.errstate(all="ignore"):
        plane = selection_kernel.evaluate(space, np.arange(space.size), bound=-1.0)  # the vertical plane alone
    assert np.isnan(plane["rigid_body_margin"]).all() and np.isneginf(plane["static_margin"]).all()
    top = 7
    for objective in ("force", "margin"):
        found = selection_kernel.scan(space, 0, space.size, objective, top)
        ok = (full["margin"] >= 0) & (full["static_margin"] >= 0) & np.isfinite(full["mount_force_sum"])
        idx = np.arange(space.size)
        assert found.feasible == int(ok.sum())
        key = selection_kernel.objective_key(full, objective)
        best = idx[ok][np.lexsort((idx[ok], key[ok]))][:top]
        assert list(found.best) == list(best)
        front = idx[ok][selection_kernel.pareto(full["margin"][ok], full["mount_force_sum"][ok])]
        assert sorted(found.front) == sorted(front)
        if not ok.any():
            v = selection_kernel.violation(full)
            assert list(found.closest) == list(idx[np.lexsort((idx, v))][:top])
            np.testing.assert_allclose(found.closest_key, np.sort(v)[:top], rtol=1e-12)  # block sums: 1 ulp
    assert (isolation > 3) == (not ok.any())
    # The six modes matter here: some candidates pass every other check and fail on them alone.
    passes_without = (plane["margin"] >= 0) & (full["static_margin"] >= 0)
    assert (passes_without & (full["rigid_body_margin"] < 0)).any() or isolation > 3


@pytest.mark.parametrize("bound", [0.0, 0.05, 0.3])
def test_what_evaluate_leaves_unsolved_cannot_be_kept(shipped_space: Any, bound: float) -> None:
    """evaluate(bound): every candidate it solves has the full evaluation's numbers, and every one it does
    not has a violation above ``bound`` (so no scan with that bound keeps it)."""
    space, _ = shipped_space
    idx = np.arange(space.size)
    full = _brute(space)
    with np.errstate(all="ignore"):
        lazy = selection_kernel.evaluate(space, idx, bound)
    solved = ~np.isnan(lazy["rigid_body_margin"])
    statics = np.isfinite(lazy["static_margin"])
    assert solved.any() and not solved.all() and (statics & ~solved).any()
    for name in ("margin", "rigid_body_margin", "static_margin"):
        np.testing.assert_array_equal(lazy[name][solved], full[name][solved], err_msg=name)
    np.testing.assert_array_equal(lazy["static_margin"][statics], full["static_margin"][statics])
    assert np.all(selection_kernel.violation(full)[~solved] > bound)
    assert np.all(selection_kernel.violation(lazy)[~solved] > bound)


def test_parallel_search_equals_serial_scan(tmp_path: Path) -> None:
    doc = grouped(SPATIAL, ["A"] * 3 + ["B"] * 4 + ["C"] * 2 + ["D"])
    doc["select"] = {"group": [{"name": "D", "types": GOOD, "x_options": [[10.3 + 0.05 * k] for k in range(6)]}]}
    space = space_of(write_doc(tmp_path / "ship.toml", doc))
    assert space.size >= 8 * selection_kernel.CHUNK
    serial = selection_kernel.scan(space, 0, space.size, "force", 10)
    parallel = selection.search(space, "force", 10, jobs=2)
    assert (
        (parallel.evaluated, parallel.feasible) == (serial.evaluated, serial.feasible) == (space.size, serial.feasible)
    )
    assert serial.feasible > 0
    assert list(parallel.best) == list(serial.best)
    assert sorted(parallel.front) == sorted(serial.front)


# ---------------------------------------------------------------- 3. select --write, and check on the written file


def test_written_spatial_file_has_every_axis_and_keeps_the_geometry(written: dict[str, Any]) -> None:
    assert written["code"] == 0, written["stderr"]
    source = tomllib.loads(written["machine"].read_text(encoding="utf-8"))
    best = tomllib.loads(written["best"].read_text(encoding="utf-8"))
    types = catalogue()
    assignment = written["report"]["designs"][0]["assignment"]
    for before, after in zip(source["mounts"], best["mounts"], strict=True):
        assert FILLED <= set(after), after["name"]
        t = types[assignment[after["group"]]]
        assert after["type"] == t.name
        assert (
            after["stiffness_lateral"] == t.stiffness_lateral
            and after["stiffness_longitudinal"] == t.stiffness_longitudinal
        )
        assert after["stiffness"] == t.stiffness
        for key in ("y", "z", "inclination", "count", "name", "group"):
            assert after[key] == before[key], (after["name"], key)
    assert dgvib.loads(written["best"].read_text(encoding="utf-8")).spatial


def test_best_designs_margins_are_checks_on_the_written_file(written: dict[str, Any]) -> None:
    """The reported numbers are `dgvib check`'s on the written file, and the search's own agree with them."""
    assert written["code"] == 0, written["stderr"]
    chk, best = written["check"], written["report"]["designs"][0]
    assert chk["status"] == "pass" and best["status"] == "pass"
    assert chk["checks"] == best["checks"]  # every margin, the six modes' and the spatial statics' included
    assert chk["frequencies_hz"] == best["frequencies_hz"]
    assert {c["code"] for c in chk["checks"]} >= RIGID_CODES | {"M101", "M102", "M103", "M104"}
    assert best["margin"] == min(normalised(c) for c in chk["checks"] if c["kind"] != "static")
    assert best["static_margin"] == static_margin_of(chk["checks"])
    # The search found this design with the six modes' and the statics' margins of check.
    space = written["space"]
    (index,) = [
        i
        for i in range(space.size)
        if selection.assignment(space, space.options(i)) == best["assignment"]
        and selection.positions(space, space.options(i)) == best["positions"]
    ]
    metrics = selection_kernel.evaluate_one(space, space.options(index))
    assert metrics["rigid_body_margin"] == pytest.approx(rigid_margin_of(chk["checks"]), abs=1e-9)
    assert metrics["static_margin"] == pytest.approx(best["static_margin"], abs=1e-6)
    assert feasible(metrics)


def test_every_design_the_search_finds_feasible_passes_check(written: dict[str, Any]) -> None:
    """The six modes and the statics in space are the search's, so its feasible designs are check's."""
    rep = written["report"]
    assert rep["feasible"] > 0 and rep["confirmed"] == len(rep["designs"])
    assert all(d["status"] == "pass" for d in rep["designs"])


def test_select_feasibility_is_check_feasibility(tmp_path: Path) -> None:
    """Over a sample of the shipped example: feasible for the search exactly when `dgvib check` passes
    (with bending_modes = 1, the search's bending model), whatever fails."""
    doc = tomllib.loads(SPATIAL.read_text(encoding="utf-8"))
    doc["model"] = {"bending_modes": 1}
    path = write_doc(tmp_path / "one-mode.toml", doc)
    space, document = space_of(path), doc
    with np.errstate(all="ignore"):
        vec = selection_kernel.evaluate(space, np.arange(space.size))
    ok = np.flatnonzero((vec["margin"] >= 0) & (vec["static_margin"] >= 0))
    near = np.flatnonzero((np.abs(vec["static_margin"]) < 0.05) | (np.abs(vec["rigid_body_margin"]) < 0.05))
    rng = np.random.default_rng(3)
    sample = np.unique(np.concatenate([ok[:20], rng.choice(near, 20, replace=False), rng.integers(0, space.size, 10)]))
    for i in sample:
        d = selection.analyse_design(space, document, int(i))
        fails = sorted({c.code for c in d.result.checks if c.status == "fail"})
        assert d.feasible == bool(i in set(ok)), (int(i), fails)


@pytest.mark.parametrize("extra", ["class rules", "clearance and tension"])
def test_the_load_cases_are_judged_as_check_judges_them(tmp_path: Path, extra: str) -> None:
    """In the class rules' load cases (static heel and trim vs rated_load, peak roll and pitch vs max_load),
    and with an entry's clearance (M106) and another's tension_allowed (no M104), the search's static margin
    is check's on the filled-in file, for designs near and far from feasible."""
    doc = left_to_select(tomllib.loads(SPATIAL.read_text(encoding="utf-8")), class_cases=True)
    if extra != "class rules":
        doc["load_cases"] = [{"name": "heel", "heel": 8.0}, {"name": "roll", "roll": 12.0, "roll_period": 8.0}]
        doc["mounts"][0]["clearance"] = 0.004
        doc["mounts"][3]["tension_allowed"] = True
    path = write_doc(tmp_path / "class.toml", doc)
    space = space_of(path)
    assert space.spatial is not None and not space.spatial.static.steady.all()
    with np.errstate(all="ignore"):
        vec = selection_kernel.evaluate(space, np.arange(space.size))
    order = np.argsort(-vec["static_margin"])
    sample = np.unique(np.concatenate([order[:6], np.random.default_rng(5).integers(0, space.size, 6)]))
    for i in sample:
        d = selection.analyse_design(space, doc, int(i))
        codes = {c.code for c in d.result.checks}
        assert {"M101", "M105"} <= codes and (extra == "class rules" or "M106" in codes)
        # To the 7 significant digits the filled-in file holds its stiffnesses in.
        assert vec["static_margin"][i] == pytest.approx(static_margin_of(d.result.checks), rel=1e-6, abs=1e-6)


# ---------------------------------------------------------------- 4. catalogue order


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_reordering_the_catalogue_changes_no_choice(data: st.DataObject) -> None:
    """The chosen design does not depend on the order of the catalogue's [[mount]] entries, nor on that of
    a group's types in [[select.group]]."""
    text = CATALOGUE.read_text(encoding="utf-8")
    head, *entries = text.split("[[mount]]\n")
    order = data.draw(st.permutations(range(len(entries))))
    shuffled = head + "".join("[[mount]]\n" + entries[k].rstrip("\n") + "\n\n" for k in order)
    free_end = data.draw(st.permutations([*GOOD, "ILC-40-CR", "ILC-35-NR", "ILC-50-CR"]))
    select = [
        {"name": "free end", "types": list(free_end)},
        {"name": "engine", "types": GOOD},
        {"name": "generator", "x_options": [[8.1, 9.2, 10.3], [8.0, 9.1, 10.2]], "types": GOOD},
    ]
    machine = dgvib.loads(tomli_w.dumps(template(select=select)))
    reference = dgvib.loads(tomli_w.dumps(template(select=[dict(s, types=sorted(s["types"])) for s in select])))
    objective = data.draw(st.sampled_from(selection_kernel.OBJECTIVES))
    chosen = []
    for m, types in ((reference, catalogue()), (machine, merge([loads_catalogue(shuffled, file="shuffled.toml")]))):
        space = selection.design_space(m, types)
        found = selection_kernel.scan(space, 0, space.size, objective, 3)
        assert found.feasible > 0
        chosen.append(
            [
                (selection.assignment(space, space.options(int(i))), selection.positions(space, space.options(int(i))))
                for i in found.best
            ]
        )
    assert chosen[0] == chosen[1]


# ---------------------------------------------------------------- 5. bad input


def _catalogue_without(tmp_path: Path, name: str, key: str) -> tuple[Path, int, int]:
    """The shipped catalogue with ``key`` removed from type ``name``: (file, its [[mount]] index, line)."""
    lines = CATALOGUE.read_text(encoding="utf-8").splitlines(keepends=True)
    where = next(i for i, line in enumerate(lines) if line.strip() == f'name = "{name}"')
    end = next((i for i in range(where, len(lines)) if lines[i].startswith("[[mount]]")), len(lines))
    drop = next(i for i in range(where, end) if lines[i].startswith(f"{key} ="))
    index = sum(line.startswith("[[mount]]") for line in lines[:where]) - 1
    path = tmp_path / "partial.toml"
    path.write_text("".join(lines[:drop] + lines[drop + 1 :]), encoding="utf-8")
    return path, index, where  # the table's header is the line above `name` (1-based: where)


@pytest.mark.parametrize("key", ["stiffness_lateral", "stiffness_longitudinal"])
def test_a_type_without_lateral_stiffness_is_refused_for_a_spatial_machine(tmp_path: Path, key: str) -> None:
    cat, index, header = _catalogue_without(tmp_path, "ILC-45-NR", key)
    machine = write_doc(tmp_path / "ship.toml", template())
    out = tmp_path / "best.toml"
    r = invoke("select", machine, "--catalogue", cat, "--write", out)
    assert r.exit_code == 2
    assert f"{cat}:" in r.stderr and f"mount[{index}].{key}" in r.stderr and "ILC-45-NR" in r.stderr
    assert "E003" in r.stderr and not out.exists()
    with pytest.raises(InputError) as err:
        space_of(machine, merge([load_catalogue(cat)]))
    e = err.value
    assert (e.file, e.key, e.code) == (str(cat), f"mount[{index}].{key}", "E003")
    assert e.line == header  # the [[mount]] table, the key being absent
    # Only the types a group may get need it: restricted to the others, the search runs.
    select = [{"name": g, "types": [t for t in GOOD if t != "ILC-45-NR"]} for g in ("free end", "engine", "generator")]
    code, rep, err_text = select_json(write_doc(tmp_path / "some.toml", template(select=select)), catalogue_file=cat)
    assert code == 0 and rep["feasible"] > 0, err_text


def test_a_vertical_plane_machine_ignores_lateral_stiffness(tmp_path: Path) -> None:
    """The same catalogue (with lateral stiffnesses) for the vertical-plane example: nothing spatial is written."""
    out = tmp_path / "best.toml"
    r = invoke("select", ROOT / "configs" / "genset-9l-720-select.toml", "--catalogue", CATALOGUE, "--write", out)
    assert r.exit_code == 0, r.stderr
    best = tomllib.loads(out.read_text(encoding="utf-8"))
    assert not any({"stiffness_lateral", "stiffness_longitudinal", "y"} & set(m) for m in best["mounts"])
    assert check_json(out)["status"] == "pass"


def test_catalogue_lateral_stiffness_takes_units_and_is_validated() -> None:
    entry = '[[mount]]\nname = "T"\nstiffness = "2.6 kN/mm"\nrated_load = "40 kN"\nmax_deflection = "20 mm"\n'
    m = loads_catalogue(entry + 'stiffness_lateral = "1.3 kN/mm"\nstiffness_longitudinal = 1.1e6\n').mount[0]
    assert (m.stiffness_lateral, m.stiffness_longitudinal) == pytest.approx((1.3e6, 1.1e6))
    assert loads_catalogue(entry).mount[0].stiffness_lateral is None
    for bad, what in (("0", "greater than 0"), ('"1.3 kN"', ""), ('"-1 kN/mm"', "greater than 0")):
        with pytest.raises(InputError) as err:
            loads_catalogue(entry + f"stiffness_lateral = {bad}\n", file="bad.toml")
        assert err.value.key == "mount[0].stiffness_lateral" and what in err.value.message
    # Two catalogues that differ in a lateral stiffness only: one name, different figures.
    a = loads_catalogue(entry + "stiffness_lateral = 1.3e6\n", file="a.toml")
    b = loads_catalogue(entry + "stiffness_lateral = 1.2e6\n", file="b.toml")
    with pytest.raises(InputError) as err:
        merge([a, b])
    assert "stiffness_lateral" in err.value.message and "a.toml" in str(err.value)


def test_shipped_catalogue_gives_every_type_its_lateral_stiffness() -> None:
    """Every shipped type is usable in space: about half the vertical stiffness across a conical mount."""
    for t in load_catalogue(CATALOGUE).mount:
        assert t.stiffness_lateral is not None and t.stiffness_longitudinal is not None, t.name
        ratio = t.stiffness_lateral / t.stiffness
        assert (0.45 <= ratio <= 0.55) if t.name.startswith("ILC") else (0.2 <= ratio <= 0.4), t.name
