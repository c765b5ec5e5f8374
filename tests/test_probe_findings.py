"""What an attacker's probe of the load cases, tolerances and catalogue import found, pinned.

Each test is a reproduction from the probe, with what must hold instead.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from dgvib.cli import app
from dgvib.errors import InputError
from dgvib.io.loader import loads

ROOT = Path(__file__).resolve().parent.parent
NINE = (ROOT / "configs" / "genset-9l-720.toml").read_text(encoding="utf-8")
CSV = ROOT / "configs" / "catalogues" / "illustrative-conical.csv"


def keys_of(text: str) -> set[str | None]:
    with pytest.raises(InputError) as err:
        loads(text, "ship.toml")
    return {e.key for e in (err.value, *err.value.others)}


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
@pytest.mark.parametrize("kind", ["fifo", "symlink", "dangling symlink"])
def test_force_never_replaces_what_is_not_a_regular_file(tmp_path: Path, kind: str) -> None:
    target = tmp_path / "out.txt"
    if kind == "fifo":
        os.mkfifo(target)
    elif kind == "symlink":
        (tmp_path / "real.txt").write_text("mine", encoding="utf-8")
        target.symlink_to(tmp_path / "real.txt")
    else:
        target.symlink_to(tmp_path / "nowhere.txt")
    for args in (
        ["check", str(ROOT / "configs" / "uniform-beam.toml"), "-q", "-o", str(target), "--force"],
        ["catalogue", "import", str(CSV), "-q", "-o", str(target), "--force"],
    ):
        result = CliRunner().invoke(app, args)
        assert result.exit_code == 2 and "E001" in result.output, result.output
    assert target.is_symlink() == (kind != "fifo")
    if kind == "symlink":
        assert (tmp_path / "real.txt").read_text(encoding="utf-8") == "mine"


@pytest.mark.parametrize(
    ("change", "key"),
    [
        (("power = 4500", "short_circuit_factor = 20"), "machine.short_circuit_factor"),
        (("power = 4500", "power = 4500\nship_length = 1e9"), "machine.ship_length"),
        (('clearance = "20 mm"', "clearance = 5e-324"), "mounts[0].clearance"),
        (('name = "M1"\n', 'name = "M1"\ntension_allowed = "yes"\n'), "mounts[0].tension_allowed"),
        (('name = "M1"\n', 'name = "M1"\ntension_allowed = 1\n'), "mounts[0].tension_allowed"),
    ],
)
def test_keys_that_would_switch_a_check_off_are_refused(change: tuple[str, str], key: str) -> None:
    assert key in keys_of(NINE.replace(*change, 1))


@pytest.mark.parametrize("name", ["rotor 1×", "gravity", " a", "firing order"])
def test_a_load_case_cannot_borrow_another_name(name: str) -> None:
    assert "load_cases[0].name" in keys_of(NINE + f'\n[[load_cases]]\nname = "{name}"\nheel = 5\n')


def test_cases_differing_in_case_only_are_refused() -> None:
    text = NINE + '\n[[load_cases]]\nname = "h"\nheel = 5\n[[load_cases]]\nname = "H"\nheel = 6\n'
    assert "load_cases[1].name" in keys_of(text)


def test_a_case_that_loads_nothing_is_refused() -> None:
    assert "load_cases[0].name" in keys_of(NINE + '\n[[load_cases]]\nname = "z"\nheel = 0\nroll = 0\n')


def test_own_cases_below_the_class_table_warn() -> None:
    out = CliRunner().invoke(app, ["check", str(ROOT / "configs" / "genset-9l-720-select-spatial.toml"), "-q"])
    assert "W116" in out.output
    assert "W116" not in CliRunner().invoke(app, ["check", str(ROOT / "configs" / "genset-9l-720.toml"), "-q"]).output


def test_tension_allowed_needs_the_statics() -> None:
    text = re.sub(r"^static_stiffness = .*\n", "", NINE, flags=re.M)
    text = re.sub(r"^(rated_load|max_deflection|max_load|clearance) = .*\n", "", text, flags=re.M)
    text = text.replace('name = "M1"\n', 'name = "M1"\ntension_allowed = true\n', 1)
    assert any(k is not None and k.endswith("static_stiffness") for k in keys_of(text))


def test_a_rejected_long_value_is_not_echoed_whole(tmp_path: Path) -> None:
    path = tmp_path / "long.toml"
    path.write_text(NINE + f'\n[[load_cases]]\nname = "{"A" * 100_000}"\nheel = 3\n', encoding="utf-8")
    result = CliRunner().invoke(app, ["check", str(path), "-q"])
    assert result.exit_code == 2 and len(result.output) < 2000 and "(100000 characters)" in result.output


@pytest.mark.skipif(os.name == "nt", reason="POSIX file names are bytes")
def test_an_undecodable_file_name_imports(tmp_path: Path) -> None:
    name = os.fsdecode(b"maker\xff.csv")
    path = tmp_path / name
    path.write_bytes(CSV.read_bytes())
    result = CliRunner().invoke(app, ["catalogue", "import", str(path), "-q"])
    assert result.exit_code == 0, result.output
    assert 'name = "Imported from maker\\\\xff.csv"' in result.stdout
