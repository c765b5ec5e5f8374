"""Mount catalogues: the shipped illustrative catalogue, the file format and its errors, merging."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

import dgvib
from dgvib.errors import InputError
from dgvib.io.catalogue import (
    DEFAULT_DYNAMIC_RATIO,
    Catalogue,
    CatalogueMount,
    load_catalogue,
    loads_catalogue,
    merge,
)

CONFIGS = Path(__file__).resolve().parent.parent / "configs"
SHIPPED = CONFIGS / "catalogues" / "illustrative-conical.toml"
GRAVITY = 9.80665


def entry(name: str = "T1", **fields: object) -> str:
    """One ``[[mount]]`` table; fields override a valid default type."""
    values: dict[str, object] = {
        "stiffness": '"2.6 kN/mm"',
        "rated_load": '"40 kN"',
        "max_deflection": '"20 mm"',
    }
    values.update({k: v for k, v in fields.items() if v is not None})
    for k in [k for k, v in fields.items() if v is None]:
        values.pop(k, None)
    body = "\n".join(f"{k} = {v}" for k, v in values.items())
    return f'[[mount]]\nname = "{name}"\n{body}\n'


def line_containing(text: str, needle: str, occurrence: int = 1) -> int:
    hits = [i for i, line in enumerate(text.splitlines(), start=1) if needle in line]
    return hits[occurrence - 1]


# ---- the shipped catalogue ----------------------------------------------------------


@pytest.fixture(scope="module")
def shipped() -> Catalogue:
    return load_catalogue(SHIPPED)


def test_shipped_catalogue_loads_with_20_or_more_unique_types(shipped: Catalogue) -> None:
    names = [m.name for m in shipped.mount]
    assert len(names) >= 20
    assert len(set(names)) == len(names)
    assert shipped.source is not None and shipped.source.file == str(SHIPPED)
    assert set(shipped.types) == set(names)


def test_shipped_catalogue_says_plainly_it_is_illustrative(shipped: Catalogue) -> None:
    text = SHIPPED.read_text(encoding="utf-8")
    header = []
    for line in text.splitlines():
        if not line.startswith("#"):
            break
        header.append(line.lower())
    head = " ".join(header)
    assert "illustrative" in head
    assert "not any manufacturer's" in head and "must not be used to design" in head
    assert "illustrative" in (shipped.catalogue.description or "").lower()


def test_shipped_figures_are_in_plausible_ranges(shipped: Catalogue) -> None:
    for m in shipped.mount:
        assert 0.8e6 <= m.stiffness <= 8e6, m.name
        assert 1.2 - 1e-9 <= m.ratio <= 1.4 + 1e-9, m.name
        assert 0.05 <= m.loss_factor <= 0.2, m.name
        assert 10e3 <= m.rated_load <= 80e3, m.name
        assert 3e-3 <= m.max_deflection <= 22e-3, m.name
        assert m.cost is not None and 150 <= m.cost <= 900, m.name
    # Most types reach their rated load within their maximum deflection.
    within = [m for m in shipped.mount if m.rated_load / m.static <= m.max_deflection]
    assert len(within) >= 0.85 * len(shipped.mount)


def test_shipped_catalogue_uses_both_static_forms_and_unit_strings(shipped: Catalogue) -> None:
    raw = tomllib.loads(SHIPPED.read_text(encoding="utf-8"))["mount"]
    assert sum("static_stiffness" in m for m in raw) >= 5
    assert sum("dynamic_ratio" in m for m in raw) >= 5
    assert any(isinstance(m["stiffness"], str) for m in raw)
    assert any(isinstance(m["stiffness"], float) for m in raw)
    assert any(isinstance(m["rated_load"], str) for m in raw)
    assert any(isinstance(m["max_deflection"], str) for m in raw)


def _rigid_set(machine: dgvib.Machine) -> tuple[float, float, float]:
    """Mass, centre of mass and pitch inertia about it of the rigid set (file's frame)."""
    s = np.asarray(machine.frame.stations)
    length = np.diff(s)
    ms = np.asarray(machine.frame.mass_per_length) * length
    xs = 0.5 * (s[1:] + s[:-1])
    lumped = machine.frame.masses
    mass = ms.sum() + sum(m.mass for m in lumped)
    com = (ms @ xs + sum(m.mass * m.x for m in lumped)) / mass
    inertia = (ms * (length**2 / 12 + (xs - com) ** 2)).sum() + sum(
        m.inertia + m.mass * (m.x - com) ** 2 for m in lumped
    )
    return float(mass), float(com), float(inertia)


def _uniform_assignment(machine: dgvib.Machine, t: CatalogueMount) -> dict[str, bool]:
    """Every mount of ``machine`` of type ``t``: which requirements hold (README, "Choosing mounts")."""
    mass, com, inertia = _rigid_set(machine)
    x = np.array([m.x for m in machine.mounts]) - com
    n = np.array([m.count for m in machine.mounts], dtype=float)
    # Static equilibrium on the static stiffnesses.
    cs = n * t.static
    a = np.array([[cs.sum(), cs @ x], [cs @ x, cs @ x**2]])
    y, alpha = np.linalg.solve(a, [mass * GRAVITY, 0.0])
    deflection = y + x * alpha
    load = t.static * deflection
    # Rigid-body frequencies on the dynamic stiffnesses.
    cd = n * t.stiffness
    k = np.array([[cd.sum(), cd @ x], [cd @ x, cd @ x**2]])
    m_inv_sqrt = np.diag([mass**-0.5, inertia**-0.5])
    f_rigid = np.sqrt(np.linalg.eigvalsh(m_inv_sqrt @ k @ m_inv_sqrt)) / (2 * math.pi)
    f_rotor = machine.rotor.speed / 60.0
    return {
        "load": bool(load.max() <= t.rated_load),
        "deflection": bool(deflection.max() <= t.max_deflection),
        "level": bool(deflection.max() - deflection.min() <= 0.002),
        "isolation": bool(f_rotor / f_rigid.max() >= machine.criteria.isolation_ratio),
    }


def test_shipped_catalogue_is_a_test_bed_for_the_9l_set(shipped: Catalogue) -> None:
    machine = dgvib.load(CONFIGS / "genset-9l-720.toml")
    mass, com, _ = _rigid_set(machine)
    assert mass == pytest.approx(78.04e3, rel=1e-3) and com == pytest.approx(5.384, abs=1e-3)  # the file's own check
    verdicts = {t.name: _uniform_assignment(machine, t) for t in shipped.mount}
    feasible = {name for name, v in verdicts.items() if all(v.values())}
    # As the catalogue's header says: a handful suit the set, the others fail for
    # each of the reasons a selection has to find.
    assert feasible == {"ILC-42-NR-S", "ILC-42-NR-M", "ILC-45-NR", "ILC-50-NR"}
    assert any(not v["load"] for v in verdicts.values())
    assert any(v["load"] and not v["deflection"] for v in verdicts.values())
    assert any(v["load"] and v["deflection"] and not v["isolation"] for v in verdicts.values())


def test_shipped_catalogue_carries_the_bending_resonance_set(shipped: Catalogue) -> None:
    machine = dgvib.load(CONFIGS / "genset-bending-resonance.toml")
    verdicts = {t.name: _uniform_assignment(machine, t) for t in shipped.mount}
    carried = {name for name, v in verdicts.items() if all(v.values())}
    assert {"ILC-30-NR", "ILC-32-CR", "ILC-35-NR", "ILC-40-CR"} <= carried
    assert len(carried) < len(verdicts)


# ---- the file format ------------------------------------------------------------------


def test_unit_strings_are_converted_to_si() -> None:
    text = entry(
        stiffness='"3.2 kN/mm"',
        static_stiffness='"2.5 kN/mm"',
        rated_load='"25 kN"',
        max_deflection='"8 mm"',
        loss_factor="0.1",
    )
    m = loads_catalogue(text).mount[0]
    assert (m.stiffness, m.static_stiffness, m.rated_load, m.max_deflection) == pytest.approx(
        (3.2e6, 2.5e6, 25e3, 8e-3)
    )
    plain = loads_catalogue(
        entry(stiffness="3.2e6", static_stiffness="2.5e6", rated_load="25000", max_deflection="0.008")
    ).mount[0]
    assert plain.stiffness == pytest.approx(m.stiffness) and plain.static == pytest.approx(m.static)
    assert plain.rated_load == pytest.approx(m.rated_load) and plain.max_deflection == pytest.approx(m.max_deflection)


def test_format_and_catalogue_table_are_optional() -> None:
    bare = loads_catalogue(entry())
    assert bare.format == 1 and bare.catalogue.name is None
    full = loads_catalogue('format = 1\n[catalogue]\nname = "N"\ndescription = "D"\nsource = "S"\n' + entry())
    assert (full.catalogue.name, full.catalogue.description, full.catalogue.source) == ("N", "D", "S")
    with pytest.raises(InputError) as err:
        loads_catalogue("format = 2\n" + entry())
    assert err.value.key == "format"


def test_dynamic_ratio_defaults_to_1_3_and_static_follows() -> None:
    cat = loads_catalogue(
        entry("default")
        + entry("ratio", dynamic_ratio="1.25")
        + entry("given", static_stiffness='"2.1 kN/mm"')
        + entry("plain", stiffness="2.6e6")
    )
    default, ratio, given, _ = cat.mount
    assert DEFAULT_DYNAMIC_RATIO == 1.3
    assert default.dynamic_ratio is None and default.static_stiffness is None
    assert default.static == pytest.approx(2.6e6 / 1.3, rel=1e-15) and default.ratio == 1.3
    assert ratio.static == pytest.approx(2.6e6 / 1.25, rel=1e-15)
    assert given.static == pytest.approx(2.1e6, rel=1e-15) and given.ratio == pytest.approx(2.6 / 2.1)
    assert default.loss_factor == 0.0 and default.cost is None and default.description is None


def test_static_docstring_cites_its_source() -> None:
    doc = CatalogueMount.static.__doc__ or ""
    assert "docs/standards.md" in doc and "1.2–1.4" in doc and "isolator makers' guidance" in doc


def test_both_static_forms_is_an_error_keyed_on_dynamic_ratio() -> None:
    text = entry("ok") + entry("both", static_stiffness='"2 kN/mm"', dynamic_ratio="1.3")
    with pytest.raises(InputError) as err:
        loads_catalogue(text, file="both.toml")
    e = err.value
    assert e.key == "mount[1].dynamic_ratio"
    assert e.file == "both.toml" and e.line == line_containing(text, "dynamic_ratio")
    assert "not both" in e.message and e.code == "E003"


@pytest.mark.parametrize(
    ("fields", "key"),
    [
        ({"dynamic_ratio": "0.9"}, "dynamic_ratio"),
        ({"dynamic_ratio": "5.5"}, "dynamic_ratio"),
        ({"static_stiffness": '"3 kN/mm"'}, "static_stiffness"),  # above the 2.6 kN/mm dynamic
        ({"loss_factor": "-0.1"}, "loss_factor"),
        ({"loss_factor": "11"}, "loss_factor"),
        ({"stiffness": "0"}, "stiffness"),
        ({"max_deflection": '"-2 mm"'}, "max_deflection"),
        ({"cost": "-1"}, "cost"),
        ({"cost": '"300 EUR"'}, "cost"),
        ({"rated_load": '"40 kN/mm"'}, "rated_load"),
        ({"max_deflection": None}, "max_deflection"),
        ({"name": '""'}, "name"),
    ],
)
def test_out_of_range_and_wrong_values_are_keyed(fields: dict[str, str | None], key: str) -> None:
    name = fields.pop("name", None)
    text = entry() + (
        f"[[mount]]\nname = {name}\nstiffness = 1e6\nrated_load = 1\nmax_deflection = 1\n"
        if name
        else entry("T2", **fields)
    )
    with pytest.raises(InputError) as err:
        loads_catalogue(text, file="bad.toml")
    assert err.value.key == f"mount[1].{key}"
    assert err.value.line is not None and err.value.line > 4  # in the second table, not the first


@pytest.mark.parametrize("value", ['"-5 kN"', "-5000", "0", "-5000.0"])
def test_non_positive_rated_load_is_an_error(value: str) -> None:
    text = entry("A") + entry("B") + entry("C") + entry("D", rated_load=value)
    with pytest.raises(InputError) as err:
        loads_catalogue(text, file="neg.toml")
    e = err.value
    assert e.key == "mount[3].rated_load"
    assert e.line == line_containing(text, "rated_load", occurrence=4)
    assert "greater than 0" in e.message
    assert str(e).startswith(f"neg.toml:{e.line}: mount[3].rated_load:")


def test_duplicate_type_names_are_an_error_with_key_and_line() -> None:
    text = entry("C40") + entry("C50") + entry("C40")
    with pytest.raises(InputError) as err:
        loads_catalogue(text, file="dup.toml")
    e = err.value
    assert e.key == "mount[2].name"
    assert e.line == line_containing(text, 'name = "C40"', occurrence=2)
    assert "C40" in e.message and "mount[0]" in e.message


def test_unknown_key_suggests_the_right_one() -> None:
    text = entry("A") + entry("B", rated_laod='"40 kN"', rated_load=None)
    with pytest.raises(InputError) as err:
        loads_catalogue(text, file="typo.toml")
    e = err.value
    assert e.key == "mount[1].rated_laod"
    assert "did you mean 'rated_load'" in e.message
    assert e.line == line_containing(text, "rated_laod")
    with pytest.raises(InputError) as err:
        loads_catalogue('[catalog]\nname = "x"\n' + entry())
    assert err.value.key == "catalog" and "did you mean 'catalogue'" in err.value.message


@pytest.mark.parametrize("text", ["format = 1\n", "mount = []\n", '[catalogue]\nname = "x"\n'])
def test_a_catalogue_needs_at_least_one_type(text: str) -> None:
    with pytest.raises(InputError) as err:
        loads_catalogue(text)
    assert err.value.key == "mount"


def test_load_catalogue_reads_files_and_reports_them(tmp_path: Path) -> None:
    good = tmp_path / "good.toml"
    good.write_text(entry("X"), encoding="utf-8")
    cat = load_catalogue(good)
    assert [m.name for m in cat.mount] == ["X"] and cat.source is not None and cat.source.file == str(good)
    bad = tmp_path / "bad.toml"
    bad.write_text(entry("X", stiffness='"fast"'), encoding="utf-8")
    with pytest.raises(InputError) as err:
        load_catalogue(bad)
    assert (err.value.file, err.value.key, err.value.line) == (str(bad), "mount[0].stiffness", 3)
    with pytest.raises(InputError) as err:
        load_catalogue(tmp_path / "missing.toml")
    assert err.value.code == "E001"
    with pytest.raises(InputError) as err:
        loads_catalogue("[[mount]\n", file="syntax.toml")
    assert err.value.code == "E002" and err.value.file == "syntax.toml"


# ---- merge -----------------------------------------------------------------------------


def test_merge_takes_identical_types_once_in_order() -> None:
    shared = {"stiffness": '"2.8 kN/mm"', "loss_factor": "0.1", "cost": "400"}
    a = loads_catalogue(entry("A") + entry("SHARED", dynamic_ratio="1.4", **shared), file="a.toml")
    # Same figures, static stiffness given instead of the ratio (2.8 / 1.4 is 2 to the
    # last bit only), another description.
    b = loads_catalogue(
        entry("SHARED", static_stiffness='"2 kN/mm"', description='"same mount"', **shared) + entry("B"),
        file="b.toml",
    )
    assert a.mount[1].static != b.mount[0].static and a.mount[1].static == pytest.approx(b.mount[0].static, rel=1e-15)
    merged = merge([a, b])
    assert list(merged) == ["A", "SHARED", "B"]
    assert merged["SHARED"] is a.mount[1]
    assert merge([a]) == a.types and merge([]) == {}


@pytest.mark.parametrize(
    ("fields", "what"),
    [
        ({"stiffness": '"2.7 kN/mm"'}, "stiffness"),
        ({"dynamic_ratio": "1.2"}, "static stiffness"),
        ({"rated_load": '"45 kN"'}, "rated_load"),
        ({"max_deflection": '"18 mm"'}, "max_deflection"),
        ({"loss_factor": "0.2"}, "loss_factor"),
        ({"cost": "1"}, "cost"),
    ],
)
def test_merge_refuses_one_name_with_different_figures(fields: dict[str, str], what: str) -> None:
    a = loads_catalogue(entry("A") + entry("SHARED"), file="first.toml")
    b_text = entry("B") + entry("C") + entry("SHARED", **fields)
    b = loads_catalogue(b_text, file="second.toml")
    with pytest.raises(InputError) as err:
        merge([a, b])
    e = err.value
    assert "first.toml" in str(e) and "second.toml" in str(e)
    assert e.file == "second.toml" and e.key == "mount[2].name"
    assert e.line == line_containing(b_text, 'name = "SHARED"')
    assert "SHARED" in e.message and what in e.message and "mount[1]" in e.message
