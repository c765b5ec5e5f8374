"""Bounded work for bounded input: hostile files end fast, with a clear message, in bounded memory.

Each reproduced attack runs as the CI gate runs it, ``python -m dgvib ...`` in a
process of its own, under a 500 MB address-space limit and a timeout: it must
end with exit 2 and a message naming the problem (exit 0 or 1 for the sweep),
never an internal error (E900) or a MemoryError. The limits themselves are
tested in-process: a file at the limit parses, one beyond it is refused fast.
"""

from __future__ import annotations

import math
import random
import resource
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import dgvib
from dgvib.analysis import runup
from dgvib.errors import InputError
from dgvib.io import screen
from dgvib.io.machine import Machine
from dgvib.io.survey import loads_survey
from dgvib.io.units import KINDS, MAX_EXPONENT, Kind, _fast_convert, convert
from dgvib.model import mounted
from dgvib.physics import reduced, response

CONFIGS = Path(__file__).resolve().parent.parent / "configs"
BEAM = (CONFIGS / "uniform-beam.toml").read_text(encoding="utf-8")
RESONANT = (CONFIGS / "genset-bending-resonance.toml").read_text(encoding="utf-8")
MEMORY = 500 * 2**20
TIMEOUT = 20.0


def _limit_memory() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))


def hostile(tmp_path: Path, *args: str) -> tuple[int, str, float]:
    """Exit status, stdout + stderr and wall time of ``dgvib ARGS`` under the memory limit."""
    start = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-m", "dgvib", *args],
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
        preexec_fn=_limit_memory,
        cwd=tmp_path,
        env={"NO_COLOR": "1", "PATH": "/usr/bin:/bin", "OPENBLAS_NUM_THREADS": "1"},
        check=False,
    )
    both = proc.stdout + proc.stderr
    for sign in ("internal error", "E900", "MemoryError", "Traceback"):
        assert sign not in both, both
    return proc.returncode, both, time.perf_counter() - start


def loads_machine(loads: int, modes: int | str = 8) -> str:
    """The failing example set with ``loads`` force excitations of distinct orders and ``modes`` bending modes."""
    base = RESONANT[: RESONANT.index("[[excitations]]")]
    excitations = "".join(
        f'[[excitations]]\nname = "load {i}"\norder = {1.1 + 0.17 * i:.2f}\nforce = {1000 + 10 * i}\n'
        f"x = {0.2 + 0.24 * (i % 50):.2f}\n\n"
        for i in range(loads)
    )
    bending = f'"{modes}"' if isinstance(modes, str) else modes
    return f"{base}[model]\nbending_modes = {bending}\n\n{excitations}"


# --- unit strings ----------------------------------------------------------------------------


def test_an_exponent_tower_is_refused_at_once() -> None:
    start = time.perf_counter()
    with pytest.raises(
        ValueError, match=r'exponent 9\*\*9 is not allowed: give a number and a unit, e\.g\. "4\.5 kN/mm"'
    ):
        convert("9**9**9 N/m", KINDS["stiffness"])
    assert time.perf_counter() - start < 0.5


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("2^10 m", "exponent 2^10 is not allowed"),
        ("9 ** 9 ** 9 m", "exponent 9**9 is not allowed"),
        ("5 m^9", f"unit exponent 9 is not allowed: at most ±{MAX_EXPONENT}"),
        ("5 m⁵", "unit exponent 5 is not allowed"),
        ("5 m**2**3", "one exponent per unit"),
        ("5 m^(1/2)", "cannot read"),
        ("5 (m^3)^2", f"at most ±{MAX_EXPONENT}"),
        ("5 kg/((m))", "parentheses inside parentheses"),
        ("5 (m", "'(' without ')'"),
        ("5 m + 3 m", "expected a unit at '+ 3 m'"),
        ("2*3 m", "expected a unit at '3 m'"),
        ("5 m*", "expected a unit at the end"),
        ("5 furlongs_of_nonsense", "unknown unit 'furlongs_of_nonsense'"),
        ("1e9**1e9 m", "exponent 1e9**1e9 is not allowed"),
    ],
)
def test_strings_outside_the_grammar_are_refused_with_what_to_write(text: str, needle: str) -> None:
    with pytest.raises(ValueError) as err:
        convert(text, KINDS["length"])
    assert needle in str(err.value)


@pytest.mark.parametrize(
    ("text", "kind", "expected"),
    [
        ("2 GN·m²", "bending_stiffness", 2e9),
        ("2 GN*m**2", "bending_stiffness", 2e9),
        ("3 t m ^ 2", "inertia", 3e3),
        ("4.5*kN/mm", "stiffness", 4.5e6),
        ("720 /min", "speed", 720.0),
        ("720 1/min", "speed", 720.0),
        ("4.5 kN/(mm)", "stiffness", 4.5e6),
        ("2 kg/(s^2)", "stiffness", 2.0),
        ("2 kg (m/s)^2 s^2 / m^2", "mass", 2.0),
        ("5 m⁻¹ m²", "length", 5.0),
        ("5 m^0.5*m^0.5", "length", 5.0),
        ("10 %", "dimensionless", 0.1),
        ("1 lbf/inch", "stiffness", 4.4482216152605 / 0.0254),
    ],
)
def test_the_grammar_takes_products_quotients_and_small_exponents(text: str, kind: str, expected: float) -> None:
    assert convert(text, KINDS[kind]) == pytest.approx(expected, rel=1e-12)


def test_unit_names_alone_are_looked_up_in_pint_and_agree_with_its_parser() -> None:
    """Strings pint's own parser reads safely: reading them name by name gives pint's value."""
    import pint

    ureg: Any = pint.UnitRegistry()
    names = ["m", "mm", "kN", "N", "lbf", "inch", "hertz", "kilonewton", "minute", "hour", "kg", "t", "foot", "kW"]
    powers = ["", "^2", "**-1", "²", "³", "⁻¹", "^0.5", " ** 3"]
    rng = random.Random(13)
    checked = 0
    for _ in range(300):
        unit = "".join(
            (rng.choice("*/ ·") if i else "") + rng.choice(names) + rng.choice(powers) for i in range(rng.randint(1, 3))
        )
        if rng.random() < 0.3:
            unit += f"/({rng.choice(names)}*{rng.choice(names)})"
        text = f"{rng.uniform(0.1, 100):.6g} {unit}"
        q: Any = ureg.Quantity(text.replace("·", "*").replace("²", "**2").replace("³", "**3").replace("⁻¹", "**-1"))
        dims = dict(q.dimensionality)
        exponents = tuple(float(dims.get(d, 0)) for d in ("[mass]", "[length]", "[time]"))
        if set(dims) - {"[mass]", "[length]", "[time]"} or any(e != int(e) for e in exponents) or len(text) > 64:
            continue
        mass, length, seconds = (int(e) for e in exponents)
        kind = Kind(f"kg**{mass}*m**{length}*s**{seconds}", "SI", (mass, length, seconds))
        assert convert(text, kind) == pytest.approx(q.to_base_units().magnitude, rel=1e-12), text
        fast = _fast_convert(text, Kind("", "SI", (mass, length, seconds)))
        assert fast is None or fast == pytest.approx(q.to_base_units().magnitude, rel=1e-12), text
        checked += 1
    assert checked > 150


def machine_with(old: str, new: str) -> str:
    assert old in BEAM
    return BEAM.replace(old, new, 1)


def test_an_exponent_tower_in_a_machine_file_is_exit_2(tmp_path: Path) -> None:
    path = tmp_path / "tower.toml"
    path.write_text(machine_with("stiffness = 2.5e6", 'stiffness = "9**9**9 N/m"'), encoding="utf-8")
    code, out, seconds = hostile(tmp_path, "check", str(path))
    assert code == 2, out
    assert "mounts[0].stiffness" in out and "exponent 9**9 is not allowed" in out, out
    assert seconds < TIMEOUT


SURVEY = "# quantity = velocity\n# unit = mm/s\n# convention = rms\n# frequency = {f}\n# count = 3\npoint;value\n1;4\n2;5\n3;6\n"


def test_an_exponent_tower_in_a_survey_header_is_refused() -> None:
    with pytest.raises(InputError) as err:
        loads_survey(SURVEY.format(f="9**9**9 Hz"), file="s.csv")
    assert err.value.line == 4 and "exponent 9**9 is not allowed" in err.value.message
    assert loads_survey(SURVEY.format(f="12 Hz"), file="s.csv").frequency == pytest.approx(12.0)


def test_an_exponent_tower_in_a_survey_header_is_exit_2(tmp_path: Path) -> None:
    path = tmp_path / "survey.csv"
    path.write_text(SURVEY.format(f="9**9**9 Hz"), encoding="utf-8")
    code, out, _ = hostile(tmp_path, "decompose", str(path), "--length", "10")
    assert code == 2, out
    assert "survey.csv:4" in out and "exponent 9**9 is not allowed" in out, out


# --- TOML screening ---------------------------------------------------------------------------


def dotted(parts: int) -> str:
    return ".".join(["a"] * parts) + " = 1\n"


@pytest.mark.parametrize("size", [40_000, 403_000])
def test_a_key_of_thousands_of_dotted_parts_is_exit_2(tmp_path: Path, size: int) -> None:
    """40 KB cost tomllib 2.4 GB, 403 KB 24 GB: refused before parsing."""
    path = tmp_path / "dotted.toml"
    path.write_text(BEAM + dotted(size // 2), encoding="utf-8")
    code, out, _ = hostile(tmp_path, "check", str(path))
    assert code == 2, out
    line = BEAM.count("\n") + 1
    assert f"dotted.toml:{line}" in out and f"key has {size // 2} dotted parts; at most 8 are allowed" in out, out
    assert "[E002]" in out


def test_nesting_a_hundred_thousand_deep_is_exit_2(tmp_path: Path) -> None:
    path = tmp_path / "nested.toml"
    path.write_text(BEAM + "deep = " + "[" * 100_000 + "]" * 100_000 + "\n", encoding="utf-8")
    code, out, _ = hostile(tmp_path, "check", str(path))
    assert code == 2, out
    assert f"nested.toml:{BEAM.count(chr(10)) + 1}" in out and "nested more than 16 deep" in out, out


def refused(text: str) -> InputError:
    start = time.perf_counter()
    with pytest.raises(InputError) as err:
        dgvib.loads(text)
    assert time.perf_counter() - start < 1.0
    assert err.value.code == "E002"
    return err.value


def parses(text: str) -> None:
    """The screen lets it through: any error is the validator's (E003), not the parser's."""
    try:
        dgvib.loads(text)
    except InputError as exc:
        assert exc.code == "E003", exc


def test_dotted_keys_at_the_limit_parse_and_beyond_are_refused() -> None:
    limit = screen.MAX_DOTTED_PARTS
    parses(BEAM + dotted(limit))
    assert "key has 9 dotted parts; at most 8 are allowed" in refused(BEAM + dotted(limit + 1)).message
    parses(BEAM + "[" + ".".join(["t"] * limit) + "]\n")
    header = refused(BEAM + "[[" + ".".join(["t"] * (limit + 1)) + "]]\n")
    assert "table header has 9 dotted parts" in header.message and header.line == BEAM.count("\n") + 1
    assert "key has 9" in refused(BEAM + 'x = {"a" . b.c.d.e.f.g.h.i = 1}\n').message


def test_nesting_at_the_limit_parses_and_beyond_is_refused() -> None:
    limit = screen.MAX_NESTING
    parses(BEAM + "deep = " + "[" * limit + "]" * limit + "\n")
    parses(BEAM + "deep = [" + "{a = " * (limit - 1) + "1" + "}" * (limit - 1) + "]\n")
    err = refused(BEAM + "deep = [\n" + "[" * limit + "]" * limit + "]\n")
    assert err.line == BEAM.count("\n") + 2 and "at most 16 levels" in err.message


def test_keys_at_the_limit_parse_and_beyond_are_refused() -> None:
    own = len(screen._KEY_OR_HEADER.findall(screen._code(BEAM)))  # the beam's own keys and headers count
    limit = screen.MAX_KEYS - own
    many = "".join(f"k{i} = 1\n" for i in range(limit))
    screen.screen(BEAM + many, "many.toml")
    err = refused(BEAM + many + "one_more = 1\n")
    assert "more than 100,000 keys" in err.message and err.line == BEAM.count("\n") + limit + 1


@pytest.mark.parametrize(
    "text",
    [
        'note = "a.b.c.d.e.f.g.h.i.j = [[[[[[[[[[[[[[[[[[ {{{{"\n',
        "note = 'a.b.c.d.e.f.g.h.i.j [[[[[[[[[[[[[[[[[[['\n",
        'note = """\na.b.c.d.e.f.g.h.i.j = [[[[[[[[[[[[[[[[[[\n"""\n',
        "note = '''\na.b.c.d.e.f.g.h.i.j = {{{{{{{{{{{{{{{{{{\n'''\n",
        'note = """quoted ""\na.b.c.d.e.f.g.h.i.j"""""\n',
        'note = "escaped \\" a.b.c.d.e.f.g.h.i.j [[[[[[[[[[[[[[[[[["\n',
        '# a.b.c.d.e.f.g.h.i.j = [[[[[[[[[[[[[[[[[[ "\n',
        "when = 1979-05-27 07:32:00.999999-07:00\nvalues = [1.5, 2.5e3, -3.5, 0.25]\n",
    ],
)
def test_dots_and_brackets_in_strings_comments_and_values_do_not_count(text: str) -> None:
    screen.screen(BEAM + text, "strings.toml")


def test_an_integer_too_long_to_convert_is_a_syntax_error_not_a_crash() -> None:
    err = refused(BEAM + "big = " + "1" * 5000 + "\n")
    assert "integer of more than" in err.message


def test_a_survey_toml_is_screened_too() -> None:
    with pytest.raises(InputError) as err:
        loads_survey(dotted(5000) + 'quantity = "velocity"\nvalue = [1]\n', file="s.toml", kind="toml")
    assert err.value.code == "E002" and "5000 dotted parts" in err.value.message


# --- the sweep in blocks ------------------------------------------------------------------------


def test_the_most_loads_and_eight_modes_sweep_in_bounded_memory(tmp_path: Path) -> None:
    """A 8 KB file of 50 force excitations took 89 s and 13.4 GB (MemoryError with 8 modes); a file now
    holds at most MAX_EXCITATIONS, and those sweep within the limits."""
    from dgvib.io.machine import MAX_EXCITATIONS

    path = tmp_path / "most.toml"
    path.write_text(loads_machine(MAX_EXCITATIONS), encoding="utf-8")
    code, out, _ = hostile(tmp_path, "sweep", str(path))
    assert code in (0, 1), out
    assert f"load {MAX_EXCITATIONS - 1}" in out and "rpm" in out, out


def test_fifty_loads_are_refused_with_the_limit(tmp_path: Path) -> None:
    path = tmp_path / "fifty.toml"
    path.write_text(loads_machine(50), encoding="utf-8")
    code, both, _ = hostile(tmp_path, "sweep", str(path))
    assert code == 2 and "excitations:" in both and "at most 32" in both, both


MIXED = (
    RESONANT[: RESONANT.index("[[excitations]]")]
    + "[model]\nbending_modes = 2\n\n"
    + "".join(
        f'[[excitations]]\nname = "f{i}"\norder = {1.5 + 0.5 * i}\nforce = {900 + 50 * i}\nx = {1 + i}\n\n'
        for i in range(4)
    )
    + '[[excitations]]\nname = "with the rotor"\norder = 1\nforce = 500\nx = 3.0\n\n'
    + '[[excitations]]\nname = "couple"\norder = 1\nmoment = 5000\nx = 6.0\nspeed_law = "quadratic"\n\n'
    + '[[excitations]]\nname = "fixed a"\nfrequency = 20\nforce = 300\nx = 4.0\n\n'
    + '[[excitations]]\nname = "fixed b"\nfrequency = 20\nforce = 200\nx = 9.0\n\n'
)
FIELDS = ("displacement", "velocity", "largest_displacement", "largest_x", "mount_forces", "net_hull_force")


def unblocked(machine: Machine, rpm: np.ndarray) -> dict[str, np.ndarray]:
    """The sweep's numbers as one stack of every harmonic at every speed and point (the formula, no blocks)."""
    top = runup.default_top(machine) * machine.rotor.speed
    ms = mounted.mounted_set(machine, top_rpm=top)
    locations = mounted.locations(machine)
    x = np.concatenate([[loc for _, loc in locations], mounted.frame_points(ms.modes.model.nodes)])
    f = np.stack([h.frequency_at(rpm) for h in ms.harmonics])
    a = [ms.amplitudes(h, rpm) for h in ms.harmonics]
    y = np.stack([ms.deflection(amp, x) for amp in a])
    groups = mounted.coherent_groups(ms.harmonics)
    everywhere = response.overall_rms(y, f, groups)
    return {
        "displacement": everywhere[:, : len(locations)],
        "velocity": response.overall_rms(y, f, groups, 1)[:, : len(locations)],
        "largest_displacement": everywhere.max(axis=1),
        "largest_x": x[everywhere.argmax(axis=1)],
        "mount_forces": response.overall_rms(np.stack([ms.mount_forces(amp) for amp in a]), f, groups),
        "net_hull_force": response.overall_rms(np.stack([ms.hull_force_phasor(amp) for amp in a]), f, groups),
    }


def test_the_blocked_sweep_is_the_unblocked_formula(monkeypatch: pytest.MonkeyPatch) -> None:
    machine = dgvib.loads(MIXED)
    default = runup.sweep(machine, points=61)
    reference = unblocked(machine, default.rpm)
    monkeypatch.setattr(runup, "BLOCK_BYTES", 100_000)  # blocks of a few speeds, one harmonic at a time
    tiny = runup.sweep(machine, points=61)
    solver = runup._Solver(*_solver_args(machine))
    assert solver.pairs < 10 and solver.search_block < 30
    for name in FIELDS:
        np.testing.assert_allclose(getattr(default, name), reference[name], rtol=1e-12, err_msg=name)
        np.testing.assert_allclose(getattr(tiny, name), reference[name], rtol=1e-12, err_msg=name)
    assert len(tiny.peaks) == len(default.peaks) > 3
    for p, q in zip(tiny.peaks, default.peaks):
        assert (p.location, p.harmonic, p.mode) == (q.location, q.harmonic, q.mode)
        assert p.rpm == pytest.approx(q.rpm, rel=1e-9) and p.amplitude == pytest.approx(q.amplitude, rel=1e-9)


def _solver_args(machine: Machine) -> tuple[mounted.MountedSet, np.ndarray, int]:
    top = runup.default_top(machine) * machine.rotor.speed
    ms = mounted.mounted_set(machine, top_rpm=top)
    locations = mounted.locations(machine)
    x = np.concatenate([[loc for _, loc in locations], mounted.frame_points(ms.modes.model.nodes)])
    return ms, x, len(locations)


def test_the_peak_search_is_the_largest_displacement() -> None:
    """The search's quadratic form and modal amplitudes give the direct solve's largest, points chunked or not."""
    solver = runup._Solver(*_solver_args(dgvib.loads(MIXED)))
    rpm = np.linspace(10.0, 1000.0, 397)
    direct, _ = solver.largest(rpm)
    np.testing.assert_allclose(solver.search(rpm), direct, rtol=1e-9)
    np.testing.assert_allclose(solver.search(rpm, modal=False), direct, rtol=1e-12)
    solver.packed_rows, solver.point_chunk = None, 7
    np.testing.assert_allclose(solver.search(rpm), direct, rtol=1e-9)


def test_the_modal_solve_is_the_direct_solve_and_leaves_resonances_to_it() -> None:
    rng = np.random.default_rng(13)
    d = 6
    b = rng.normal(size=(d, d))
    k = b @ b.T + d * np.eye(d)
    m = np.diag(rng.uniform(1.0, 3.0, d))
    kr = k * (1 + 0.05j)
    modal = response.ModalSolve.of(kr, m)
    assert modal is not None
    omega = rng.uniform(0.1, 5.0, 200)
    q = rng.normal(size=(200, d)) + 1j * rng.normal(size=(200, d))
    a, unsure = modal.solve(omega, q @ modal.to_modal.T)
    direct = reduced.harmonic_amplitudes(kr, m, omega, q)
    np.testing.assert_allclose(a[~unsure], direct[~unsure], rtol=1e-9, atol=1e-12 * np.abs(direct).max())
    # Undamped, exactly at a natural frequency: left to the direct solve (which refuses it).
    undamped = response.ModalSolve.of(k, m)
    assert undamped is not None
    at = np.sqrt(np.abs(undamped.eigenvalues[:1]))
    _, flagged = undamped.solve(at, np.ones((1, d)) @ undamped.to_modal.T)
    assert flagged.all()
    assert response.ModalSolve.of(kr, m + 0.1) is None  # a mass matrix that is not diagonal


def test_sums_of_a_few_harmonics_at_a_time_are_overall_rms() -> None:
    rng = np.random.default_rng(7)
    groups = np.array([0, 0, 1, 2, 2, 2, 3, 4, 4])
    f = np.stack([np.full(5, 1.0 + g) for g in groups])
    a = rng.normal(size=(groups.size, 5, 3)) + 1j * rng.normal(size=(groups.size, 5, 3))
    for derivative in (0, 1, 2):
        expected = response.overall_rms(a, f, groups, derivative)
        for step in (1, 2, 4, groups.size):
            total = response.RmsSum(derivative)
            for i in range(0, groups.size, step):
                total.add(a[i : i + step], f[i : i + step], groups[i : i + step])
            np.testing.assert_allclose(total.result(), expected, rtol=1e-13)
    total = response.RmsSum()
    total.add(a[3:4], f[3:4], groups[3:4])
    with pytest.raises(ValueError, match="increasing group"):
        total.add(a[:1], f[:1], groups[:1])


def test_block_sizes_bound_the_working_memory() -> None:
    """Pairs × bytes per pair is about BLOCK_BYTES, however many points, coordinates and mounts."""
    for points, coordinates, mounts in [(400, 3, 2), (1141, 10, 10), (40_001, 26, 10_000)]:
        pairs = runup.block_pairs(points, coordinates, mounts)
        per_pair = 16 * (6 * coordinates**2 + 4 * points + 4 * mounts)
        assert pairs * per_pair <= max(runup.BLOCK_BYTES, per_pair)
        speeds = runup.search_speeds(points, coordinates)
        assert speeds * 8 * (2 * coordinates**2 + 4 * points) <= max(
            runup.BLOCK_BYTES, 8 * (2 * coordinates**2 + 4 * points)
        )
    assert math.isclose(runup.BLOCK_BYTES, 32 * 2**20)


@pytest.mark.parametrize("text", ["1,2 t", "12,5 t", "2,6 kN/mm"])
def test_a_decimal_comma_is_refused_with_a_hint(text: str) -> None:
    """'1,2 t' once read as 12 t (pint's thousands separator): a 10x slip with no warning."""
    from dgvib.io.units import KINDS, convert

    with pytest.raises(ValueError, match="a decimal comma"):
        convert(text, KINDS["stiffness" if "N" in text else "mass"])


@pytest.mark.parametrize("text", ["12 t * 2", "12 t/2/3", "12 t + 1 kg", "1 000 kg"])
def test_arithmetic_in_a_quantity_is_refused(text: str) -> None:
    from dgvib.io.units import KINDS, convert

    with pytest.raises(ValueError, match="cannot read"):
        convert(text, KINDS["mass"])
