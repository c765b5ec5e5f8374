"""`dgvib select`: the vectorised search against the single-design path and `dgvib check`.

Machine files are built in tmp_path from configs/genset-9l-720.toml (tomllib →
edit → tomli_w): mounts get a ``group``, lose their ``stiffness``, and
``[[select.group]]`` restricts types and/or offers alternative positions.
References are computed here: numpy's eigvalsh/solve for the batch kernels,
Newton's law for the static equilibrium, brute force over small design spaces
with :func:`selection_kernel.evaluate_one`, and `dgvib check` on the written files.
Nothing is compared with numbers copied from the tool's own output.
"""

from __future__ import annotations

import csv
import io
import json
import math
import tomllib
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import pytest
import tomli_w
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

import dgvib
from conftest import PLANE_NINE
from dgvib.analysis import selection, selection_kernel
from dgvib.cli import app
from dgvib.io.catalogue import load_catalogue, merge
from dgvib.physics import modal, response

ROOT = Path(__file__).resolve().parents[1]
GENSET = PLANE_NINE  # the paper's vertical-plane 9L (the spatial selection: test_select_spatial.py)
CATALOGUE = ROOT / "configs" / "catalogues" / "illustrative-conical.toml"
GRAVITY = 9.80665

#: The four types the catalogue's header says suit the 9L set with all 20 mounts alike.
GOOD = ["ILC-42-NR-S", "ILC-42-NR-M", "ILC-45-NR", "ILC-50-NR"]
#: Types far too weak for ~38 kN per mount (rated 10–16 kN).
OVERLOADED = ["ILY-10-NR", "ILC-10-NR", "ILC-16-NR"]
#: Mount keys `--write` fills in.
FILLED = {"stiffness", "loss_factor", "static_stiffness", "rated_load", "max_deflection", "type"}

#: Three groups over the ten mount positions; C may also move 0.1 m towards the engine.
GROUPS3 = ["A"] * 3 + ["B"] * 4 + ["C"] * 3
C_OPTIONS = [[8.1, 9.2, 10.3], [8.0, 9.1, 10.2]]
SMALL_SELECT = [
    {"name": "A", "types": [*GOOD, "ILC-40-CR", "ILC-50-CR"]},
    {"name": "B", "types": [*GOOD, "ILC-35-NR"]},
    {"name": "C", "types": list(GOOD), "x_options": C_OPTIONS},
]
SMALL_SIZE = 6 * 5 * (4 * 2)  # (types × position options) per group


# ---------------------------------------------------------------- helpers


def machine_doc(
    groups: Sequence[str | None],
    select: list[dict[str, Any]] | None = None,
    criteria: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """The 9L set with ``group`` on its mounts (no stiffness where grouped) and a [select] table."""
    doc = tomllib.loads(GENSET.read_text(encoding="utf-8"))
    # A key that must survive the round trip untouched (unicode, unit strings).
    doc["machine"]["description"] = "Prüfstand ±20 % × 2 (round-trip test)"
    doc["criteria"]["max_level_difference"] = "2 mm"
    # The paper's model, the search's own: so that the search and `check` judge the same
    # checks (with more modes, test_designs_that_check_fails_are_not_reported_as_found).
    doc["model"] = {"bending_modes": 1}
    for m, g in zip(doc["mounts"], groups, strict=True):
        if g is not None:
            m["group"] = g
            del m["stiffness"]
            del m["loss_factor"]
    if select is not None:
        doc["select"] = {"group": select}
    if criteria:
        doc["criteria"].update(criteria)
    return doc


def write_doc(path: Path, doc: dict[str, Any]) -> Path:
    path.write_text(tomli_w.dumps(doc), encoding="utf-8")
    return path


def catalogue() -> dict[str, Any]:
    return merge([load_catalogue(CATALOGUE)])


def space_of(path: Path) -> selection.Space:
    return selection.design_space(dgvib.load(path), catalogue())


def invoke(*args: Any):
    result = CliRunner().invoke(app, [str(a) for a in args])
    # A bug must never surface as an exception (a traceback for the user).
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(result.exception)
    return result


def select_json(path: Path, *extra: Any) -> tuple[int, dict[str, Any], str]:
    r = invoke("select", path, "--catalogue", CATALOGUE, "--format", "json", "--jobs", 1, *extra)
    doc = json.loads(r.stdout) if r.stdout.strip() else {}
    return r.exit_code, doc, r.stderr


def check_json(path: Path) -> dict[str, Any]:
    r = invoke("check", path, "--format", "json")
    assert r.exit_code in (0, 1), r.stderr
    (result,) = json.loads(r.stdout)["results"]
    return result


def hull_of_check(result: dict[str, Any]) -> float:
    """Σ count·|force| over the [[mounts]] entries of a check result, in entry order."""
    counts = [m["count"] for m in result["mounts"]]
    return sum(n * f for n, f in zip(counts, result["response"]["mount_forces"], strict=True))


def feasible(metrics: dict[str, float]) -> bool:
    return metrics["margin"] >= 0 and metrics["static_margin"] >= 0 and math.isfinite(metrics["mount_force_sum"])


def brute_force(space: selection.Space) -> list[dict[str, float]]:
    """evaluate_one over every candidate of a (small) space, in index order."""
    return [selection_kernel.evaluate_one(space, space.options(i)) for i in range(space.size)]


def design_id(assignment: dict[str, str], positions: dict[str, list[float]]) -> tuple:
    return tuple(sorted(assignment.items())), tuple(sorted((k, tuple(v)) for k, v in positions.items()))


def index_id(space: selection.Space, index: int) -> tuple:
    options = space.options(index)
    return design_id(selection.assignment(space, options), selection.positions(space, options))


def file_mass(doc: dict[str, Any]) -> float:
    """Total mass from the TOML, independently of dgvib: ∫m dx plus the lumped masses. [kg]"""
    fr = doc["frame"]
    s = fr["stations"]
    distributed = sum(mpl * (b - a) for mpl, a, b in zip(fr["mass_per_length"], s[:-1], s[1:], strict=True))

    def kg(v: Any) -> float:
        if isinstance(v, str):
            number, unit = v.split()
            return float(number) * {"kg": 1.0, "t": 1000.0}[unit]
        return float(v)

    return distributed + sum(kg(m["mass"]) for m in fr.get("masses", []))


@pytest.fixture(scope="module")
def small(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """The 240-candidate space: select --write best.toml once, then check best.toml."""
    folder = tmp_path_factory.mktemp("small")
    machine = write_doc(folder / "ship.toml", machine_doc(GROUPS3, SMALL_SELECT))
    best = folder / "best.toml"
    code, report, err = select_json(machine, "--top", 8, "--write", best)
    space = space_of(machine)
    return {
        "machine": machine,
        "best": best,
        "code": code,
        "report": report,
        "stderr": err,
        "check": check_json(best) if best.exists() else None,
        "space": space,
        "brute": brute_force(space),
    }


# ---------------------------------------------------------------- 1. vectorised vs single-design path


def _agree(name: str, a: float, b: float, scale: float) -> bool:
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    if math.isinf(a) or math.isinf(b):
        return a == b
    if name in ("margin", "static_margin"):  # they cross zero: absolute
        return abs(a - b) <= 1e-12
    if name == "level_difference":
        # max − min of deflections ~20 mm: round-off is relative to the deflections.
        return abs(a - b) <= 1e-12 * max(abs(a), abs(b), scale)
    return abs(a - b) <= 1e-12 * max(abs(a), abs(b))


def test_vectorised_and_single_design_paths_agree(tmp_path: Path) -> None:
    groups = ["A"] * 2 + ["B"] * 3 + ["C"] * 2 + ["D"] * 3
    select = [
        {"name": "A", "x_options": [[0.4, 1.5], [0.0, 1.9]]},
        {
            "name": "D",
            "types": sorted(catalogue())[:12],
            "x_options": [[8.1, 9.2, 10.3], [7.9, 9.0, 10.6], [8.3, 9.4, 10.8]],
        },
    ]
    space = space_of(write_doc(tmp_path / "ship.toml", machine_doc(groups, select)))
    assert len(space.groups) == 4 and space.shape == (48, 24, 24, 36)
    rng = np.random.default_rng(20240611)
    idx = np.unique(np.concatenate([[0, space.size - 1], rng.integers(0, space.size, 3000)]))
    with np.errstate(all="ignore"):
        vec = selection_kernel.evaluate(space, idx)
    assert set(vec) == set(selection_kernel.METRICS)
    bad = []
    for j, i in enumerate(idx):
        one = selection_kernel.evaluate_one(space, space.options(int(i)))
        assert set(one) == set(selection_kernel.METRICS)
        for name in selection_kernel.METRICS:
            a, b = float(vec[name][j]), one[name]
            if not _agree(name, a, b, one["max_deflection"]):
                bad.append((int(i), name, a, b))
    assert not bad, f"{len(bad)} disagreements, e.g. {bad[:5]}"
    # The sample is not degenerate: it has feasible and infeasible designs, both margins' signs.
    ok = (vec["margin"] >= 0) & (vec["static_margin"] >= 0)
    assert 0 < ok.sum() < idx.size
    assert (vec["margin"] < 0).any() and (vec["static_margin"] < 0).any()


# ---------------------------------------------------------------- 2. batch kernels vs numpy


def _rotation(seed: int) -> np.ndarray:
    q, r = np.linalg.qr(np.random.default_rng(seed).standard_normal((3, 3)))
    return q * np.sign(np.diag(r))


@st.composite
def symmetric_matrices(draw: st.DrawFn) -> np.ndarray:
    kind = draw(st.sampled_from(["spectrum", "diagonal", "entries"]))
    scale = 10.0 ** draw(st.integers(-6, 9))
    # Entries of physical size (no 1e-300s, whose squares underflow; eq. (24) never has them).
    value = st.floats(-1.0, 1.0, allow_nan=False).map(lambda v: 0.0 if abs(v) < 1e-30 else v)
    if kind == "entries":
        a = np.array([draw(value) for _ in range(6)])
        m = np.array([[a[0], a[3], a[4]], [a[3], a[1], a[5]], [a[4], a[5], a[2]]])
        return m * scale
    lam = np.array([draw(value) for _ in range(3)])
    pattern = draw(st.sampled_from(["distinct", "two equal", "three equal", "nearly equal", "zero"]))
    if pattern == "two equal":
        lam[1] = lam[0]
    elif pattern == "three equal":
        lam[:] = lam[0]
    elif pattern == "nearly equal":
        lam[1] = lam[0] * (1.0 + 10.0 ** draw(st.integers(-16, -5))) + 10.0 ** draw(st.integers(-17, -8))
    elif pattern == "zero":
        lam[draw(st.integers(0, 2))] = 0.0
    lam = draw(st.permutations(list(lam * scale)))
    if kind == "diagonal":
        return np.diag(lam)
    q = _rotation(draw(st.integers(0, 2**32 - 1)))
    m = (q * np.array(lam)) @ q.T
    return 0.5 * (m + m.T)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(symmetric_matrices(), min_size=1, max_size=12))
def test_symmetric_eigenvalues_match_eigvalsh(mats: list[np.ndarray]) -> None:
    a = np.stack(mats)
    got = modal.symmetric_eigenvalues_3x3(a[:, 0, 0], a[:, 1, 1], a[:, 2, 2], a[:, 0, 1], a[:, 0, 2], a[:, 1, 2])
    ref = np.linalg.eigvalsh(a)
    assert got.shape == ref.shape
    assert np.all(np.diff(got, axis=-1) >= 0), "not ascending"
    norm = np.abs(ref).max(axis=-1, keepdims=True)
    err = np.abs(got - ref)
    assert np.all(err <= 1e-12 * norm), f"worst relative error {np.max(err / np.where(norm > 0, norm, 1)):.3g}"


def test_symmetric_eigenvalues_of_one_matrix_given_as_scalars() -> None:
    """The entries are array_like: six plain floats describe one matrix."""
    a = np.array([[4.0, 1.0, 0.5], [1.0, 3.0, 0.0], [0.5, 0.0, 1.0]])
    got = modal.symmetric_eigenvalues_3x3(4.0, 3.0, 1.0, 1.0, 0.5, 0.0)
    np.testing.assert_allclose(got, np.linalg.eigvalsh(a), rtol=0, atol=1e-13 * 5)


def test_solve_symmetric_3x3_matches_numpy_solve() -> None:
    rng = np.random.default_rng(7)
    n = 4000
    x = rng.standard_normal((n, 3, 3)) + 1j * rng.standard_normal((n, 3, 3))
    a = x + np.swapaxes(x, -1, -2)  # complex symmetric, not Hermitian
    # A few badly scaled rows and columns, as the physical units of eq. (26) give.
    d = 10.0 ** rng.integers(-4, 5, (n, 3))
    a = d[:, :, None] * a * d[:, None, :]
    b = rng.standard_normal((n, 3)) + 1j * rng.standard_normal((n, 3))
    got = response.solve_symmetric_3x3(a[:, 0, 0], a[:, 1, 1], a[:, 2, 2], a[:, 0, 1], a[:, 0, 2], a[:, 1, 2], b)
    ref = np.linalg.solve(a, b[..., None])[..., 0]
    # Forward error of a backward-stable solve: ~ eps · cond; compare after equilibration.
    e = (a / d[:, :, None]) / d[:, None, :]
    cond = np.linalg.cond(e)
    keep = cond < 1e8
    assert keep.mean() > 0.9
    err = np.linalg.norm((got - ref) * d, axis=-1) / np.linalg.norm(ref * d, axis=-1)
    assert np.all(err[keep] <= 1e-13 * cond[keep]), f"worst {np.max(err[keep] / cond[keep]):.3g} · cond"
    # The equilibrated residual D⁻¹(A·x − b) is small against D⁻¹·b.
    resid = np.linalg.norm((np.einsum("nij,nj->ni", a, got) - b) / d, axis=-1)
    scale = np.linalg.norm(e, ord=2, axis=(-2, -1)) * np.linalg.norm(got * d, axis=-1)
    assert np.all(resid[keep] <= 1e-13 * cond[keep] * scale[keep])


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.complex_numbers(max_magnitude=1e3, allow_nan=False, allow_infinity=False), min_size=9, max_size=9),
)
def test_solve_symmetric_3x3_hypothesis(v: list[complex]) -> None:
    a = np.array([[v[0], v[3], v[4]], [v[3], v[1], v[5]], [v[4], v[5], v[2]]])
    b = np.array(v[6:9])
    cond = np.linalg.cond(a)
    assume(np.isfinite(cond) and cond < 1e6 and np.linalg.norm(b) > 1e-3)
    got = response.solve_symmetric_3x3(a[0, 0], a[1, 1], a[2, 2], a[0, 1], a[0, 2], a[1, 2], b)
    ref = np.linalg.solve(a, b)
    assert np.linalg.norm(got - ref) <= 1e-13 * cond * np.linalg.norm(ref)


# ---------------------------------------------------------------- 3. static equilibrium


def _assert_equilibrium(filled: Path) -> None:
    doc = tomllib.loads(filled.read_text(encoding="utf-8"))
    r = check_json(filled)
    x = np.array([m["x"] for m in doc["mounts"]])
    count = np.array([m["count"] for m in doc["mounts"]], dtype=float)
    cs = np.array([m["static_stiffness"] for m in doc["mounts"]])
    loads = np.array(r["static"]["loads"])
    defl = np.array(r["static"]["deflections"])
    mass, x_c = r["mass"], r["centre_of_mass"]
    assert mass == pytest.approx(file_mass(doc), rel=1e-12)
    weight = mass * GRAVITY
    # Vertical forces and moments about the centre of mass balance.
    assert np.sum(count * loads) == pytest.approx(weight, rel=1e-12)
    moment = np.sum(count * loads * (x - x_c))
    assert abs(moment) <= 1e-12 * np.sum(count * np.abs(loads) * np.abs(x - x_c))
    # Each load is the mount's static stiffness times its deflection; the set is rigid (deflection linear in x).
    np.testing.assert_allclose(loads, cs * defl, rtol=1e-12)
    fit = np.polyfit(x, defl, 1)
    np.testing.assert_allclose(np.polyval(fit, x), defl, rtol=0, atol=1e-12 * np.max(np.abs(defl)))
    assert r["static"]["level_difference"] == pytest.approx(np.ptp(defl), rel=1e-12, abs=1e-15)


def test_static_equilibrium_of_written_and_random_designs(small: dict[str, Any], tmp_path: Path) -> None:
    assert small["best"].exists(), small["stderr"]
    _assert_equilibrium(small["best"])
    space = small["space"]
    document = tomllib.loads(small["machine"].read_text(encoding="utf-8"))
    for i in (1, 57, space.size - 1):  # some of these fail checks: equilibrium holds regardless
        path = write_doc(tmp_path / f"d{i}.toml", selection.filled_document(document, space, space.options(i)))
        _assert_equilibrium(path)


# ---------------------------------------------------------------- 4. mount forces


def test_mount_force_sum_is_the_check_results_sum_and_the_minimum(small: dict[str, Any]) -> None:
    assert small["code"] == 0, small["stderr"]
    best = small["report"]["designs"][0]
    assert best["mount_force_sum"] == hull_of_check(small["check"])
    # Brute force over the whole space with the single-design path.
    space, brute = small["space"], small["brute"]
    ok = [i for i, m in enumerate(brute) if feasible(m)]
    assert ok and len(ok) < space.size
    assert small["report"]["feasible"] == len(ok)
    i_min = min(ok, key=lambda i: brute[i]["mount_force_sum"])
    assert design_id(best["assignment"], best["positions"]) == index_id(space, i_min)
    assert best["mount_force_sum"] == pytest.approx(brute[i_min]["mount_force_sum"], rel=1e-7)
    assert all(best["mount_force_sum"] <= brute[i]["mount_force_sum"] * (1 + 1e-7) for i in ok)


def test_select_feasibility_is_check_feasibility(small: dict[str, Any]) -> None:
    """A design select calls feasible passes every check of `dgvib check`, and vice versa."""
    space, brute = small["space"], small["brute"]
    document = tomllib.loads(small["machine"].read_text(encoding="utf-8"))
    for i in range(space.size):
        d = selection.analyse_design(space, document, i)
        assert d.feasible == feasible(brute[i]), (i, d.assignment, d.positions)
        # check meshes the frame at this design's mounts, select at every candidate position:
        # the bending modes differ by the FE discretisation (~1e-9), not more.
        assert d.mount_force_sum == pytest.approx(brute[i]["mount_force_sum"], rel=1e-7)
        assert d.net_hull_force <= d.mount_force_sum * (1 + 1e-12)


# ---------------------------------------------------------------- 5. CLI, --write, round trip


def test_select_json_write_and_check_reproduces(small: dict[str, Any]) -> None:
    rep, chk = small["report"], small["check"]
    assert small["code"] == 0, small["stderr"]
    assert {"evaluated", "feasible", "designs"} <= set(rep)
    assert (
        rep["evaluated"]
        == SMALL_SIZE
        == math.prod(len(g["types"]) * len(g.get("x_options", [None])) for g in SMALL_SELECT)
    )
    assert 0 < rep["feasible"] <= rep["evaluated"]
    designs = rep["designs"]
    assert 0 < len(designs) <= 8
    forces = [d["mount_force_sum"] for d in designs]
    assert forces == sorted(forces)
    for d in designs:
        assert set(d["assignment"]) == {"A", "B", "C"}
        for group in SMALL_SELECT:
            assert d["assignment"][group["name"]] in group["types"]
        assert d["positions"]["C"] in C_OPTIONS
        assert d["status"] == "pass" and d["failed"] == []
        assert {"loads", "deflections"} <= set(d["static"])
        assert len(d["static"]["loads"]) == len(d["static"]["deflections"]) == 10
        assert d["checks"] and all(c["status"] == "pass" for c in d["checks"])
    # `dgvib check best.toml` reproduces the reported numbers exactly.
    best = designs[0]
    assert chk["status"] == "pass"
    assert chk["frequencies_hz"] == best["frequencies_hz"]
    assert chk["static"]["loads"] == best["static"]["loads"]
    assert chk["static"]["deflections"] == best["static"]["deflections"]
    assert hull_of_check(chk) == best["mount_force_sum"]
    assert chk["response"]["mount_force_sum"] == best["mount_force_sum"]
    assert chk["response"]["net_hull_force"] == best["net_hull_force"]
    assert chk["checks"] == best["checks"]  # margins included


def test_every_reported_design_is_what_check_gives(small: dict[str, Any], tmp_path: Path) -> None:
    """Fill each reported design in by hand (catalogue figures, chosen x) and check it: the same numbers.

    The figures as `select --write` writes them: 7 significant digits (io/writeback.py).
    """
    from dgvib.io.writeback import rounded

    source = tomllib.loads(small["machine"].read_text(encoding="utf-8"))
    types = catalogue()
    for k, d in enumerate(small["report"]["designs"]):
        doc = tomllib.loads(small["machine"].read_text(encoding="utf-8"))
        xs = {g: list(v) for g, v in d["positions"].items()}
        for m in doc["mounts"]:
            t = types[d["assignment"][m["group"]]]
            m.update(
                stiffness=rounded(t.stiffness),
                loss_factor=rounded(t.loss_factor),
                static_stiffness=rounded(t.static),
                rated_load=rounded(t.rated_load),
                max_deflection=rounded(t.max_deflection),
            )
            if m["group"] in xs:
                m["x"] = xs[m["group"]].pop(0)
        assert doc != source
        chk = check_json(write_doc(tmp_path / f"design{k}.toml", doc))
        assert chk["frequencies_hz"] == d["frequencies_hz"], k
        assert chk["static"]["loads"] == d["static"]["loads"], k
        assert chk["static"]["deflections"] == d["static"]["deflections"], k
        assert hull_of_check(chk) == d["mount_force_sum"], k
        assert [c["status"] for c in chk["checks"]] == [c["status"] for c in d["checks"]], k


def test_written_file_round_trips(small: dict[str, Any]) -> None:
    source = tomllib.loads(small["machine"].read_text(encoding="utf-8"))
    written = tomllib.loads(small["best"].read_text(encoding="utf-8"))
    best = small["report"]["designs"][0]
    types = catalogue()
    moved = {g["name"] for g in SMALL_SELECT if "x_options" in g}
    x_of: dict[str, list[float]] = {g: list(best["positions"][g]) for g in moved}
    for m in written["mounts"]:
        t = types[best["assignment"][m["group"]]]
        assert m["type"] == t.name
        assert (m["stiffness"], m["loss_factor"], m["static_stiffness"], m["rated_load"], m["max_deflection"]) == (
            t.stiffness,
            t.loss_factor,
            t.static,
            t.rated_load,
            t.max_deflection,
        )
        if m["group"] in moved:
            assert m["x"] == x_of[m["group"]].pop(0)

    def strip(doc: dict[str, Any]) -> dict[str, Any]:
        out = dict(doc)
        out["mounts"] = [
            {k: v for k, v in m.items() if k not in FILLED and not (k == "x" and m.get("group") in moved)}
            for m in doc["mounts"]
        ]
        return out

    assert strip(written) == strip(source)


def test_write_refuses_to_overwrite(small: dict[str, Any]) -> None:
    before = small["best"].read_bytes()
    code, _, err = select_json(small["machine"], "--write", small["best"])
    assert code == 2
    assert str(small["best"].name) in err and "--force" in err
    assert small["best"].read_bytes() == before
    code, _, err = select_json(small["machine"], "--write", small["best"], "--force", "--top", 8)
    assert code == 0, err
    assert small["best"].read_bytes() == before  # deterministic: the same best design


# ---------------------------------------------------------------- 6. no feasible design


@pytest.mark.parametrize("case", ["overloaded types", "isolation ratio 50"])
def test_no_feasible_design(tmp_path: Path, case: str) -> None:
    if case == "overloaded types":
        select = [{"name": g, "types": list(OVERLOADED)} for g in "AB"]
        select.append({"name": "C", "types": list(OVERLOADED), "x_options": C_OPTIONS})
        doc, expect = machine_doc(GROUPS3, select), "M101"
    else:
        doc, expect = machine_doc(GROUPS3, SMALL_SELECT, {"isolation_ratio": 50}), "I101"
    machine = write_doc(tmp_path / "ship.toml", doc)
    out = tmp_path / "best.toml"
    code, rep, err = select_json(machine, "--top", 5, "--write", out)
    assert code == 1, err
    assert not out.exists()
    assert rep["feasible"] == 0 and rep["evaluated"] > 0
    designs = rep["designs"]
    assert 0 < len(designs) <= 5
    for d in designs:
        assert d["status"] == "fail"
        fails = sorted({c["code"] for c in d["checks"] if c["status"] == "fail"})
        assert d["failed"] == fails and expect in fails
    # They are the closest candidates: the smallest worst shortfall of any margin.
    space = space_of(machine)
    brute = brute_force(space)
    assert not any(feasible(m) for m in brute)
    shortfall = [max(0.0, -min(m["margin"], m["static_margin"])) for m in brute]
    closest = sorted(range(space.size), key=lambda i: (shortfall[i], i))[: len(designs)]
    assert {design_id(d["assignment"], d["positions"]) for d in designs} == {index_id(space, i) for i in closest}
    # The text report says so too.
    r = invoke("select", machine, "--catalogue", CATALOGUE, "--top", 5)
    assert r.exit_code == 1
    assert "No feasible design" in r.stdout and expect in r.stdout


# ---------------------------------------------------------------- 7. objectives, CSV


def test_objective_margin_and_cost(small: dict[str, Any]) -> None:
    space, brute = small["space"], small["brute"]
    ok = [i for i, m in enumerate(brute) if feasible(m)]

    code, rep, err = select_json(small["machine"], "--objective", "margin", "--top", 6)
    assert code == 0, err
    margins = [d["margin"] for d in rep["designs"]]
    assert margins == sorted(margins, reverse=True)
    assert margins[0] == pytest.approx(max(brute[i]["margin"] for i in ok), abs=1e-9)

    prices = {m["name"]: m["cost"] for m in tomllib.loads(CATALOGUE.read_text(encoding="utf-8"))["mount"]}
    counts = {g: sum(m["count"] for m, gm in zip(machine_doc(GROUPS3)["mounts"], GROUPS3) if gm == g) for g in "ABC"}

    def price(assign: dict[str, str]) -> float:
        return sum(prices[t] * counts[g] for g, t in assign.items())

    code, rep, err = select_json(small["machine"], "--objective", "cost", "--top", 6)
    assert code == 0, err
    designs = rep["designs"]
    for d in designs:
        assert d["cost"] == pytest.approx(price(d["assignment"]), rel=1e-12)
    keys = [(d["cost"], d["mount_force_sum"]) for d in designs]
    assert keys == sorted(keys)  # cost ascending, ties by hull force
    cheapest = min(price(selection.assignment(space, space.options(i))) for i in ok)
    assert designs[0]["cost"] == pytest.approx(cheapest, rel=1e-12)


def test_csv_one_row_per_design(small: dict[str, Any]) -> None:
    code, rep, _ = select_json(small["machine"], "--top", 5)
    assert code == 0
    r = invoke("select", small["machine"], "--catalogue", CATALOGUE, "--format", "csv", "--top", 5)
    assert r.exit_code == 0, r.stderr
    rows = list(csv.reader(io.StringIO(r.stdout)))
    header, body = rows[0], rows[1:]
    assert {"rank", "status", "assignment", "mount_force_sum_n", "margin"} <= set(header)
    assert len(body) == len(rep["designs"]) == 5
    col = {name: j for j, name in enumerate(header)}
    for k, (row, d) in enumerate(zip(body, rep["designs"], strict=True)):
        assert len(row) == len(header)
        assert int(row[col["rank"]]) == k + 1
        assert row[col["status"]] == "pass"
        assert float(row[col["mount_force_sum_n"]]) == pytest.approx(d["mount_force_sum"], rel=1e-5)
        assert dict(p.split("=") for p in row[col["assignment"]].split(";")) == d["assignment"]


# ---------------------------------------------------------------- 8. Pareto front


def _dominates(m1: float, f1: float, m2: float, f2: float) -> bool:
    return m1 >= m2 and f1 <= f2 and (m1 > m2 or f1 < f2)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 6), st.integers(0, 6)), max_size=40), st.booleans())
def test_pareto_front(points: list[tuple[int, int]], continuous: bool) -> None:
    # Small integers give many ties on one axis and exact duplicates (which do not
    # dominate each other); scaled for non-integer values.
    rng = np.random.default_rng(len(points))
    margin = np.array([p[0] for p in points], dtype=float)
    force = np.array([p[1] for p in points], dtype=float)
    if continuous:
        margin, force = margin * 0.37 - 1.0 + rng.random(margin.size) * 1e-3, force * 11.0 + 1e-6
    front = selection_kernel.pareto(margin, force)
    on = set(int(i) for i in front)
    assert len(on) == len(front)
    n = margin.size
    for i in on:  # nothing beats a front point
        assert not any(_dominates(margin[j], force[j], margin[i], force[i]) for j in range(n)), i
    for i in set(range(n)) - on:  # every other point is beaten
        assert any(_dominates(margin[j], force[j], margin[i], force[i]) for j in range(n)), (
            f"point {i} ({margin[i]}, {force[i]}) is not dominated but not on the front"
        )


def test_pareto_keeps_exact_duplicates() -> None:
    """Two designs with the same margin and force: neither beats the other, both are on the front.

    (`pareto`'s docstring: "the designs no other beats on both"; two catalogue types with the
    same figures under different names give such twins, and the report should show both.)
    """
    margin = np.array([0.5, 0.5, 0.2, 0.9])
    force = np.array([100.0, 100.0, 150.0, 300.0])
    assert list(selection_kernel.pareto(margin, force)) == [0, 1, 3]


# ---------------------------------------------------------------- 9. bad input


def _bad(tmp_path: Path, doc: dict[str, Any], *extra: Any, command: str = "select") -> tuple[int, str]:
    path = write_doc(tmp_path / "ship.toml", doc)
    if command == "check":
        r = invoke("check", path)
    else:
        r = invoke("select", path, "--catalogue", CATALOGUE, *extra)
    return r.exit_code, r.stderr


@pytest.mark.parametrize("j", [0, 1])
def test_unknown_type_names_its_key(tmp_path: Path, j: int) -> None:
    select = [dict(g) for g in SMALL_SELECT]
    select[j]["types"] = [GOOD[0], GOOD[1], "NO-SUCH-TYPE"]
    code, err = _bad(tmp_path, machine_doc(GROUPS3, select))
    assert code == 2
    assert f"select.group[{j}].types[2]" in err and "NO-SUCH-TYPE" in err


def test_wrong_number_of_positions_names_its_key(tmp_path: Path) -> None:
    select = [dict(g) for g in SMALL_SELECT]
    select[2]["x_options"] = [[8.1, 9.2, 10.3], [8.0, 9.1]]
    code, err = _bad(tmp_path, machine_doc(GROUPS3, select))
    assert code == 2
    assert "select.group[2].x_options[1]" in err


def test_check_of_grouped_mount_without_stiffness(tmp_path: Path) -> None:
    groups: list[str | None] = [None] * 10
    groups[3] = groups[4] = "B"
    code, err = _bad(tmp_path, machine_doc(groups), command="check")
    assert code == 2
    assert "mounts[3].stiffness" in err


def test_space_over_max_candidates_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "best.toml"
    # Three groups of all 24 types: 13,824 candidates.
    code, err = _bad(tmp_path, machine_doc(GROUPS3), "--max-candidates", 13823, "--write", out)
    assert code == 2
    assert "13,824" in err and "--max-candidates" in err
    assert not out.exists()
    code, _ = _bad(tmp_path, machine_doc(GROUPS3), "--max-candidates", 13824, "--format", "json")
    assert code == 0


# ---------------------------------------------------------------- 10. interrupt


def test_interrupt_keeps_the_best_of_the_first_chunk(tmp_path: Path) -> None:
    groups = ["A"] * 3 + ["B"] * 4 + ["C"] * 2 + ["D"]
    select = [{"name": "D", "types": ["ILC-45-NR"], "x_options": [[10.3 + 0.02 * k] for k in range(6)]}]
    space = space_of(write_doc(tmp_path / "ship.toml", machine_doc(groups, select)))
    assert space.size == 24**3 * 6 > 4 * selection_kernel.CHUNK
    calls: list[int] = []

    def progress(n: int) -> None:
        calls.append(n)
        raise KeyboardInterrupt

    top = 7
    found = selection_kernel.scan(space, 0, space.size, "force", top, progress)
    # The first chunk: a block of the fastest groups' combinations, or a plain chunk.
    block = selection_kernel.block_of(space)
    first = block.size if block is not None else selection_kernel.CHUNK
    assert first < space.size
    assert found.interrupted
    assert calls == [first]
    assert found.evaluated == first

    # What the first chunk holds, by the single-design path on its feasible candidates.
    idx = np.arange(first)
    with np.errstate(all="ignore"):
        m = selection_kernel.evaluate(space, idx)
    maybe = idx[(m["margin"] > -1e-9) & (m["static_margin"] > -1e-9)]
    one = {int(i): selection_kernel.evaluate_one(space, space.options(int(i))) for i in maybe}
    ok = sorted((i for i, v in one.items() if feasible(v)), key=lambda i: (one[i]["mount_force_sum"], i))
    assert len(ok) > top
    assert found.feasible == len(ok)
    assert list(found.best) == ok[:top]
    assert np.all(found.front < first)
    assert len(found.closest) == 0


def test_parallel_search_equals_serial_scan(tmp_path: Path) -> None:
    """search over 2 processes merges to what one scan finds."""
    groups = ["A"] * 3 + ["B"] * 4 + ["C"] * 2 + ["D"]
    select = [{"name": "D", "types": ["ILC-45-NR"], "x_options": [[10.3 + 0.05 * k] for k in range(10)]}]
    space = space_of(write_doc(tmp_path / "ship.toml", machine_doc(groups, select)))
    assert space.size >= 8 * selection_kernel.CHUNK
    serial = selection_kernel.scan(space, 0, space.size, "force", 10)
    parallel = selection.search(space, "force", 10, jobs=2)
    assert not serial.interrupted and not parallel.interrupted
    assert (
        (parallel.evaluated, parallel.feasible) == (serial.evaluated, serial.feasible) == (space.size, serial.feasible)
    )
    assert serial.feasible > 0
    assert list(parallel.best) == list(serial.best)
    assert sorted(parallel.front) == sorted(serial.front)


def test_ctrl_c_prints_the_best_so_far_and_exits_130(tmp_path: Path) -> None:
    """A real SIGINT to a running `dgvib select` on a large space (~2e8 candidates)."""
    import signal
    import subprocess
    import sys
    import time

    doc = tomllib.loads(PLANE_NINE.read_text())
    for i, m in enumerate(doc["mounts"]):
        if i < 8:
            m["group"] = f"G{i // 2}"
    machine = tmp_path / "big.toml"
    machine.write_text(tomli_w.dumps(doc))
    cmd = [sys.executable, "-m", "dgvib", "select", str(machine), "--catalogue", str(CATALOGUE), "--format", "json"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    time.sleep(4.0)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err.decode()
    assert b"Traceback" not in err
    report = json.loads(out)
    assert report["interrupted"] is True
    assert 0 < report["evaluated"] < report["space"]
    # The best found so far: feasible designs if any were found yet, else the closest ones.
    assert report["designs"]
    if report["feasible"]:
        assert all(d["status"] == "pass" for d in report["designs"])


def test_block_path_equals_the_general_vectorised_path(tmp_path: Path) -> None:
    """evaluate_block (precomputed sums of the fastest groups) gives what evaluate gives."""
    groups = ["A"] * 3 + ["B"] * 4 + ["C"] * 2 + ["D"]
    select = [{"name": "A", "x_options": [[0.4, 1.5, 2.6], [0.5, 1.6, 2.7], [0.3, 1.4, 2.5]]}]
    space = space_of(write_doc(tmp_path / "ship.toml", machine_doc(groups, select)))
    block = selection_kernel.block_of(space)
    assert block is not None and block.first >= 1
    for slow in (0, 1, space.size // block.size - 1):
        fast = selection_kernel.evaluate_block(space, block, slow)
        with np.errstate(all="ignore"):
            plain = selection_kernel.evaluate(space, np.arange(slow * block.size, (slow + 1) * block.size))
        for name in selection_kernel.METRICS:
            a, b = fast[name], plain[name]
            both = np.isfinite(a) & np.isfinite(b)
            assert np.array_equal(np.isfinite(a), np.isfinite(b)), name
            # rtol 1e-12 with atol 1e-12 for the margins, which cross zero.
            np.testing.assert_allclose(
                a[both], b[both], rtol=1e-12, atol=1e-12 if "margin" in name else 0, err_msg=name
            )


def test_designs_that_check_fails_are_not_reported_as_found(tmp_path: Path) -> None:
    """The search uses one bending mode; with more, a design it finds may fail S204 in `dgvib check`.

    The shipped template with [model] bending_modes = 2 and separation 0.3: the second
    bending mode (88.8 Hz) lies within 30 % of 120 Hz for every design, so none is found.
    """
    doc = tomllib.loads((ROOT / "configs" / "genset-9l-720-select.toml").read_text(encoding="utf-8"))
    doc["model"] = {"bending_modes": 2}
    doc.setdefault("criteria", {})["separation"] = 0.3
    code, rep, _ = select_json(write_doc(tmp_path / "bm2.toml", doc), "--write", tmp_path / "best.toml")
    assert rep["feasible"] > 0  # by the search's one-mode model
    assert rep["confirmed"] == 0
    assert all(d["status"] == "fail" and "S204" in d["failed"] for d in rep["designs"])
    assert code == 1
    assert not (tmp_path / "best.toml").exists()


def test_frame_damping_enters_the_search_as_it_enters_check(tmp_path: Path) -> None:
    """[frame] loss_factor: the vectorised kernel, the single-design path and check agree on Σ|F|."""
    doc = machine_doc(["A"] * 5 + ["B"] * 5)
    doc["frame"]["loss_factor"] = 0.04
    path = write_doc(tmp_path / "damped.toml", doc)
    space = space_of(path)
    idx = np.arange(0, space.size, max(1, space.size // 200))
    vec = selection_kernel.evaluate(space, idx)
    undamped = machine_doc(["A"] * 5 + ["B"] * 5)
    plain = selection_kernel.evaluate(space_of(write_doc(tmp_path / "plain.toml", undamped)), idx)
    assert not np.allclose(vec["mount_force_sum"], plain["mount_force_sum"], rtol=1e-6)
    document = tomllib.loads(path.read_text(encoding="utf-8"))
    for j in (0, len(idx) // 2, len(idx) - 1):
        one = selection_kernel.evaluate_one(space, space.options(int(idx[j])))
        assert one["mount_force_sum"] == pytest.approx(float(vec["mount_force_sum"][j]), rel=1e-9)
        d = selection.analyse_design(space, document, int(idx[j]))
        assert d.mount_force_sum == pytest.approx(one["mount_force_sum"], rel=1e-7)


def test_an_ill_posed_candidate_is_left_out_not_fatal(tmp_path: Path) -> None:
    """A position option that stands every mount at one x: that candidate is named and skipped."""
    doc = tomllib.loads((ROOT / "configs" / "genset-9l-720-select.toml").read_text(encoding="utf-8"))
    for m in doc["mounts"]:
        m["group"] = "all"
    n = len(doc["mounts"])
    spread = [round(0.4 + 1.1 * i, 6) for i in range(n)]
    doc["select"] = {"group": [{"name": "all", "types": ["ILY-10-NR", "ILY-16-NR"], "x_options": [[5.0] * n, spread]}]}
    code, rep, stderr = select_json(write_doc(tmp_path / "ill.toml", doc))
    assert code in (0, 1) and rep, stderr
    assert "left out" in stderr and "nothing restrains pitch" in stderr
    assert all(d["positions"]["all"] == spread for d in rep["designs"])
