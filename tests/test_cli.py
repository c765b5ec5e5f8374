"""`dgvib check`: exit codes, the JSON document, text output, --output, real subprocess runs.

Numbers in the JSON are checked against values computed here from the TOML
files, independently of dgvib (mass, centre of mass, excitations, margins).
Self-contained: helpers live in this file (no conftest).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from typer.testing import CliRunner

import dgvib
from dgvib.cli import app

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "configs"
PASSING = CONFIGS / "genset-9l-720.toml"
FAILING = CONFIGS / "genset-bending-resonance.toml"
UNIFORM = CONFIGS / "uniform-beam.toml"
EXAMPLES = [PASSING, FAILING, UNIFORM]
ANSI = re.compile(r"\x1b\[")

SEPARATION_CODES = ("S101", "S102", "S103", "S201", "S202", "S203", "S205")
ISOLATION_CODES = ("I101", "I102")
SPATIAL_SEPARATION = ("S301", "S302", "S303", "S304", "S305", "S306", "S315")
SPATIAL_ISOLATION = ("I201", "I202", "I203", "I204", "I205", "I206")


# ---------------------------------------------------------------- helpers


def invoke(*args: str, env: dict[str, str] | None = None):
    result = CliRunner().invoke(app, [str(a) for a in args], env=env)
    # A bug must never surface as an exception (that would be a traceback for the user).
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(result.exception)
    return result


def run_json(*files: Path | str, extra: tuple[str, ...] = ()) -> tuple[int, dict]:
    result = invoke("check", "--format", "json", *extra, *map(str, files))
    return result.exit_code, json.loads(result.stdout, parse_constant=_no_nan)


def _no_nan(name: str):
    raise AssertionError(f"JSON contains {name}, which is not valid JSON")


def bad_file(folder: Path, name: str = "bad.toml") -> tuple[Path, int]:
    """uniform-beam.toml with a speed of the wrong dimension; returns the path and the line of `speed`."""
    text = UNIFORM.read_text(encoding="utf-8")
    lines = text.splitlines(keepends=True)
    number = next(i for i, s in enumerate(lines) if s.startswith("speed ="))
    lines[number] = 'speed = "4 kN"\n'
    path = folder / name
    path.write_text("".join(lines), encoding="utf-8")
    return path, number + 1


def script() -> str:
    """The installed console script next to this interpreter (or on PATH)."""
    candidate = Path(sys.executable).with_name("dgvib")
    if candidate.exists():
        return str(candidate)
    found = shutil.which("dgvib")
    if not found:
        pytest.skip("console script dgvib not installed")
    return found


def run(cmd: list[str], env: dict[str, str] | None = None, cwd: Path = ROOT) -> subprocess.CompletedProcess[str]:
    full_env = {k: v for k, v in os.environ.items() if k not in ("NO_COLOR", "FORCE_COLOR", "DGVIB_DEBUG")}
    full_env.update(env or {})
    proc = subprocess.run(cmd, capture_output=True, text=True, env=full_env, cwd=cwd, timeout=120)
    assert "Traceback" not in proc.stderr, proc.stderr
    assert "Traceback" not in proc.stdout
    return proc


def module(*args: str | Path, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    return run([sys.executable, "-m", "dgvib", *map(str, args)], env=env)


_UNITS = {"t": 1000.0, "kg": 1.0, "rpm": 1.0, "m": 1.0, "kN/mm": 1e6, "N/m": 1.0, "t/m": 1000.0, "kg/m": 1.0}


def si(value) -> float:
    """Plain number or one of the few unit strings the examples use, in the file's documented unit."""
    if isinstance(value, str):
        number, unit = value.split(maxsplit=1)
        return float(number) * _UNITS[unit]
    return float(value)


def expected_from_toml(path: Path) -> dict:
    """Independent figures from the TOML: mass, centre of mass, excitations, criteria, force."""
    doc = tomllib.loads(path.read_text(encoding="utf-8"))
    fr = doc["frame"]
    s = [si(v) for v in fr["stations"]]
    mpl = [si(v) for v in fr["mass_per_length"]]
    mass = sum(mpl[i] * (s[i + 1] - s[i]) for i in range(len(mpl)))
    moment = sum(mpl[i] * (s[i + 1] - s[i]) * 0.5 * (s[i] + s[i + 1]) for i in range(len(mpl)))
    for lumped in fr.get("masses", []):
        mass += si(lumped["mass"])
        moment += si(lumped["mass"]) * si(lumped["x"])
    rotor = doc["rotor"]
    shaft_hz = si(rotor["speed"]) / 60.0
    excitations = [shaft_hz]
    for e in doc.get("excitations", []):
        f = e["order"] * shaft_hz if "order" in e else si(e["frequency"])
        if f not in excitations:  # one at an earlier one's frequency adds no checks
            excitations.append(f)
    omega = 2 * math.pi * shaft_hz
    if "unbalance" in rotor:
        force = si(rotor["unbalance"]) * omega**2
    else:
        force = si(rotor["mass"]) * rotor["balance_grade"] * 1e-3 * omega
    crit = doc.get("criteria", {})
    return {
        "mass": mass,
        "centre_of_mass": moment / mass,
        "excitation_hz": shaft_hz,
        "excitations": excitations,
        "separation": crit.get("separation", 0.20),
        "isolation_ratio": crit.get("isolation_ratio", 2.5),
        "force": force,
        "mounts": len(doc["mounts"]),
        "length": s[-1] - s[0],
    }


# ---------------------------------------------------------------- exit codes


@pytest.mark.parametrize("fmt", ["text", "json"])
def test_exit_codes_pass_fail(fmt):
    assert invoke("check", "--format", fmt, PASSING).exit_code == 0
    assert invoke("check", "--format", fmt, UNIFORM).exit_code == 0
    assert invoke("check", "--format", fmt, FAILING).exit_code == 1
    assert invoke("check", "--format", fmt, PASSING, FAILING).exit_code == 1
    assert invoke("check", "--format", fmt, FAILING, PASSING).exit_code == 1


@pytest.mark.parametrize("fmt", ["text", "json"])
def test_exit_code_bad_input_wins(tmp_path, fmt):
    bad, _ = bad_file(tmp_path)
    assert invoke("check", "--format", fmt, bad).exit_code == 2
    assert invoke("check", "--format", fmt, PASSING, bad).exit_code == 2
    assert invoke("check", "--format", fmt, bad, FAILING).exit_code == 2
    assert invoke("check", "--format", fmt, FAILING, PASSING, bad).exit_code == 2


@pytest.mark.parametrize(
    "content",
    [b"", b"not = [toml", b"\x00\x01binary", b"\xff\xfe not utf-8", b"[machine]\nname = 'only this'\n"],
    ids=["empty", "syntax", "binary", "not-utf8", "incomplete"],
)
def test_exit_code_unreadable_inputs(tmp_path, content):
    path = tmp_path / "x.toml"
    path.write_bytes(content)
    result = invoke("check", path)
    assert result.exit_code == 2


def test_exit_code_missing_file_and_directory(tmp_path):
    assert invoke("check", tmp_path / "nope.toml").exit_code == 2
    assert invoke("check", tmp_path).exit_code == 2


@pytest.mark.parametrize(
    "args",
    [["check"], ["check", "--bogus", str(PASSING)], ["check", "--format", "xml", str(PASSING)], ["frobnicate"]],
    ids=["no-files", "unknown-option", "bad-format", "unknown-command"],
)
def test_exit_code_usage_errors(args):
    result = invoke(*args)
    assert result.exit_code == 2
    assert "Traceback" not in result.output


# ---------------------------------------------------------------- JSON document

RESULT_KEYS = {
    "file",
    "machine",
    "status",
    "error",
    "excitation_hz",
    "mass",
    "centre_of_mass",
    "frequencies_hz",
    "modal",
    "response",
    "checks",
    "provenance",
}
MODAL_KEYS = {"M", "m", "J", "C", "C0", "Cx", "K", "C1", "C2", "C3", "m1", "m2", "g_xf"}
RESPONSE_KEYS = {"force", "A_phi", "A_y", "A_alpha", "max_deflection", "mount_forces"}
CHECK_KEYS = {"code", "name", "frequency_hz", "excitation_hz", "margin", "required", "status"}


def test_json_document_shape():
    code, doc = run_json(PASSING, FAILING, UNIFORM)
    assert code == 1
    assert set(doc) == {"dgvib", "results", "summary"}
    assert doc["dgvib"] == dgvib.__version__
    assert doc["summary"] == {"files": 3, "passed": 2, "failed": 1, "errors": 0, "skipped": 0, "skipped_by": {}}
    assert [r["file"] for r in doc["results"]] == [str(PASSING), str(FAILING), str(UNIFORM)]
    assert [r["status"] for r in doc["results"]] == ["pass", "fail", "pass"]
    for r in doc["results"]:
        assert RESULT_KEYS <= set(r), RESULT_KEYS - set(r)
        assert r["error"] is None
        assert isinstance(r["machine"], str) and r["machine"]
        f = r["frequencies_hz"]
        assert set(f) >= {"free_bending", "mounted_bending", "rigid", "coupled", "full_fe"}
        n = r["bending_modes"]
        assert len(f["rigid"]) == 2 and len(f["coupled"]) == len(f["full_fe"]) == n + 2
        assert n >= 1 and (r["mode_cutoff_hz"] is None or r["mode_cutoff_hz"] > max(r["excitations"].values()))
        assert all(
            isinstance(v, float) and v > 0
            for v in [f["free_bending"], f["mounted_bending"], *f["rigid"], *f["coupled"], *f["full_fe"]]
        )
        assert f["coupled"] == sorted(f["coupled"]) and f["full_fe"] == sorted(f["full_fe"])
        assert MODAL_KEYS <= set(r["modal"])
        assert RESPONSE_KEYS <= set(r["response"])
        assert all(isinstance(v, (int, float)) and math.isfinite(v) and v >= 0 for v in r["response"]["mount_forces"])
        assert r["checks"], "no checks"
        for c in r["checks"]:
            assert CHECK_KEYS <= set(c)
            assert c["status"] in ("pass", "fail")
        assert r["provenance"]["dgvib"] == dgvib.__version__
        assert r["provenance"]["format"] == 1


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_json_provenance_sha256(path):
    _, doc = run_json(path)
    assert doc["results"][0]["provenance"]["sha256"] == hashlib.sha256(path.read_bytes()).hexdigest()


def test_json_sha256_follows_the_bytes(tmp_path):
    a = tmp_path / "a.toml"
    b = tmp_path / "b.toml"
    a.write_bytes(UNIFORM.read_bytes())
    b.write_bytes(UNIFORM.read_bytes() + b"\n# a comment changes the hash\n")
    _, doc = run_json(a, b)
    sha = [r["provenance"]["sha256"] for r in doc["results"]]
    assert sha == [hashlib.sha256(a.read_bytes()).hexdigest(), hashlib.sha256(b.read_bytes()).hexdigest()]
    assert sha[0] != sha[1]
    assert doc["results"][0]["frequencies_hz"] == doc["results"][1]["frequencies_hz"]


def test_json_error_result(tmp_path):
    bad, line = bad_file(tmp_path)
    code, doc = run_json(PASSING, bad)
    assert code == 2
    assert doc["summary"] == {"files": 2, "passed": 1, "failed": 0, "errors": 1, "skipped": 0, "skipped_by": {}}
    err = doc["results"][1]
    assert err["file"] == str(bad)
    assert err["status"] == "error"
    assert RESULT_KEYS <= set(err)
    assert err["error"]["key"] == "rotor.speed"
    assert err["error"]["line"] == line
    assert "4 kN" in err["error"]["message"]
    assert err["provenance"]["dgvib"] == dgvib.__version__


def test_json_error_result_has_the_sha256_of_the_file_it_read(tmp_path):
    """The file was read (the error has a line), so its SHA-256 is known and belongs in provenance."""
    bad, _ = bad_file(tmp_path)
    _, doc = run_json(bad)
    assert doc["results"][0]["provenance"]["sha256"] == hashlib.sha256(bad.read_bytes()).hexdigest()


def test_json_missing_file_result(tmp_path):
    missing = tmp_path / "nope.toml"
    code, doc = run_json(missing)
    assert code == 2
    r = doc["results"][0]
    assert r["status"] == "error" and r["file"] == str(missing)
    assert r["error"]["message"]


def test_json_deterministic_in_process():
    first = invoke("check", "--format", "json", PASSING, FAILING, UNIFORM).stdout_bytes
    second = invoke("check", "--format", "json", PASSING, FAILING, UNIFORM).stdout_bytes
    assert first == second


def test_json_deterministic_across_processes():
    """Two real runs, different hash seeds: identical bytes (no timestamps, stable order)."""
    args = ["check", "--format", "json", str(PASSING), str(FAILING), str(UNIFORM)]
    a = module(*args, env={"PYTHONHASHSEED": "1"})
    b = module(*args, env={"PYTHONHASHSEED": "12345"})
    assert a.returncode == b.returncode == 1
    assert a.stdout == b.stdout
    assert a.stdout.encode() == invoke(*args).stdout_bytes


# ---------------------------------------------------------------- JSON numbers vs independent computation


def _frequency_of(code: str, f: dict) -> float:
    if code == "S101":
        return f["mounted_bending"]
    if code in ("S102", "I101"):
        return f["rigid"][0]
    if code in ("S103", "I102"):
        return f["rigid"][1]
    if code == "S205":
        return f["next_full_fe"]
    if code.startswith("S20"):
        return f["coupled"][int(code[-1]) - 1]
    if code.startswith(("S30", "I20")):
        return f["rigid_body"][int(code[-1]) - 1]
    if code == "S315":
        return f["spatial_left_out"][0]
    raise AssertionError(f"unknown check code {code}")


def _judged_frequency(c: dict, f: dict) -> float:
    """The frequency a check judges: S204 names its coupled mode ("coupled mode 4 (bending 2)")."""
    if c["code"] == "S204":
        return f["coupled"][int(c["frequency_name"].split()[2]) - 1]
    if c["code"] in ("S310", "S311", "S312"):  # "spatial coupled mode 7 (bending 1)": by its name
        name = c["frequency_name"].split("(")[1].rstrip(")")
        family = {"bending": "spatial_bending", "lateral": "spatial_lateral", "torsion": "spatial_torsion"}[
            name.split()[0]
        ]
        return f[family][f[family + "_names"].index(name)]
    if c["code"] in ("S313", "S314"):  # "partial lateral mode 2"
        _, family, _, k = c["frequency_name"].split()
        return f[f"{family}_partial"][int(k) - 1]
    return _frequency_of(c["code"], f)


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_json_numbers_are_consistent(path):
    exp = expected_from_toml(path)
    code, doc = run_json(path)
    r = doc["results"][0]

    assert r["excitation_hz"] == pytest.approx(exp["excitation_hz"], rel=1e-12)
    assert r["mass"] == pytest.approx(exp["mass"], rel=1e-9)
    assert r["modal"]["m"] == pytest.approx(exp["mass"], rel=1e-9)
    assert r["centre_of_mass"] == pytest.approx(exp["centre_of_mass"], abs=1e-9 * exp["length"])
    assert r["response"]["force"] == pytest.approx(exp["force"], rel=1e-9)
    assert len(r["response"]["mount_forces"]) == exp["mounts"]
    # m1, m2 are round-off small compared with the masses they couple
    assert abs(r["modal"]["m1"]) <= 1e-8 * r["modal"]["m"]
    assert abs(r["modal"]["m2"]) <= 1e-8 * r["modal"]["m"] * exp["length"]

    f = r["frequencies_hz"]
    spatial = r["rigid_body"] is not None
    statics = [c for c in r["checks"] if c["kind"] == "static"]
    checks = [c for c in r["checks"] if c["kind"] != "static"]
    separation = (*SEPARATION_CODES, *(SPATIAL_SEPARATION if spatial else ()))
    isolation = (*ISOLATION_CODES, *(SPATIAL_ISOLATION if spatial else ()))
    seen = {}
    for c in checks:
        assert c["frequency_hz"] == pytest.approx(_judged_frequency(c, f), rel=1e-12), c
        fe, fn = c["excitation_hz"], c["frequency_hz"]
        if c["code"] in (*separation, "S204", "S310", "S311", "S312", "S313", "S314"):
            assert c["margin"] == pytest.approx((fn - fe) / fe, rel=1e-9, abs=1e-12), c
            assert c["required"] == pytest.approx(exp["separation"])
            assert c["status"] == ("pass" if abs(c["margin"]) >= c["required"] else "fail"), c
        else:
            assert c["code"] in isolation
            assert fe == pytest.approx(exp["excitation_hz"], rel=1e-12)
            assert c["margin"] == pytest.approx(fe / fn, rel=1e-9), c
            assert c["required"] == pytest.approx(exp["isolation_ratio"])
            assert c["status"] == ("pass" if c["margin"] >= c["required"] else "fail"), c
        seen.setdefault(c["code"], []).append(fe)
    # every separation rule against every excitation exactly once; isolation once each
    for code_ in separation:
        assert sorted(seen[code_]) == pytest.approx(sorted(exp["excitations"]), rel=1e-12), code_
    for code_ in isolation:
        assert len(seen[code_]) == 1
    higher = r["bending_modes"] - 1  # coupled modes 4 … N + 2, each under S204
    # S310–S312: the spatial coupled modes of the frame's families; S313/S314: the partial lateral and twist ones
    higher += sum(len(f.get(k, ())) for k in ("spatial_bending", "spatial_lateral", "spatial_torsion"))
    higher += sum(len(f.get(k, ())) for k in ("lateral_partial", "torsion_partial"))
    assert len(checks) == (len(separation) + higher) * len(exp["excitations"]) + len(isolation)
    # M101/M102 for each entry with a rating or a largest deflection, M104 for each in space (unless
    # tension_allowed), M105 for each in space with a max_load or rated_load (the class rules' peak cases),
    # M106 for each with a clearance, one M103
    entries = tomllib.loads(path.read_text(encoding="utf-8"))["mounts"]
    if all("static_stiffness" in m for m in entries):
        per_entry = sum(
            ("rated_load" in m)
            + ("max_deflection" in m)
            + spatial * (not m.get("tension_allowed", False))
            + spatial * ("max_load" in m or "rated_load" in m)
            + ("clearance" in m)
            for m in entries
        )
        assert len(statics) == per_entry + 1
    else:
        assert statics == []

    failed = [c for c in checks if c["status"] == "fail"]
    assert r["status"] == ("fail" if failed else "pass")
    assert code == (1 if failed else 0)


def test_failing_example_fails_for_the_bending_resonance():
    _, doc = run_json(FAILING)
    r = doc["results"][0]
    failed = {c["code"] for c in r["checks"] if c["status"] == "fail"}
    assert "S101" in failed
    assert not failed & {"S102", "S103", "I101", "I102"}
    s101 = next(c for c in r["checks"] if c["code"] == "S101" and c["status"] == "fail")
    assert s101["excitation_hz"] == pytest.approx(12.0)
    assert 0 < s101["margin"] < 0.2


def test_unit_string_file_gives_the_same_json_numbers(tmp_path):
    """uniform-beam.toml with every quantity as a unit string: same frequencies and response."""
    text = UNIFORM.read_text(encoding="utf-8")
    for old, new in [
        ("stations = [0.0, 10.0]", 'stations = ["0 mm", "10000 mm"]'),
        ("mass_per_length = [5000.0]", 'mass_per_length = ["5 t/m"]'),
        ("bending_stiffness = [5.0e9]", 'bending_stiffness = ["5 GN*m^2"]'),
        ("stiffness = 2.5e6", 'stiffness = "2.5 kN/mm"'),
        ("speed = 720 ", 'speed = "12 Hz" '),
        ("unbalance = 0.2", 'unbalance = "200 g*m"'),
    ]:
        assert old in text
        text = text.replace(old, new)
    units = tmp_path / "units.toml"
    units.write_text(text, encoding="utf-8")
    _, doc = run_json(UNIFORM, units)
    plain, strings = doc["results"]
    assert strings["status"] == plain["status"] == "pass"
    assert strings["excitation_hz"] == pytest.approx(12.0, rel=1e-12)
    for key in ("free_bending", "mounted_bending", "rigid", "coupled", "full_fe"):
        assert strings["frequencies_hz"][key] == pytest.approx(plain["frequencies_hz"][key], rel=1e-9), key
    assert strings["response"]["force"] == pytest.approx(plain["response"]["force"], rel=1e-9)
    assert strings["response"]["mount_forces"] == pytest.approx(plain["response"]["mount_forces"], rel=1e-9)


# ---------------------------------------------------------------- text output


def test_text_report_pass():
    result = invoke("check", PASSING)
    assert result.exit_code == 0
    out = result.stdout
    assert not ANSI.search(out)
    assert "0-peak" in out
    assert "PASS" in out and "FAIL" not in out
    assert "Hz" in out and "rpm" in out


def test_text_report_fail():
    result = invoke("check", FAILING)
    assert result.exit_code == 1
    assert not ANSI.search(result.stdout)
    assert "FAIL" in result.stdout
    assert "S101" in result.stdout
    assert "0-peak" in result.stdout


def test_text_report_no_color_env():
    result = invoke("check", PASSING, FAILING, env={"NO_COLOR": "1"})
    assert not ANSI.search(result.stdout)


@pytest.mark.parametrize(
    "env",
    [{}, {"NO_COLOR": "1"}, {"NO_COLOR": "1", "FORCE_COLOR": "1"}, {"FORCE_COLOR": ""}],
    ids=["plain", "NO_COLOR", "NO_COLOR-wins", "empty-FORCE_COLOR"],
)
def test_text_in_a_real_pipe_has_no_escape_codes(env):
    proc = run([script(), "check", str(PASSING), str(FAILING)], env=env)
    assert proc.returncode == 1
    assert not ANSI.search(proc.stdout)
    assert "\x1b" not in proc.stdout
    assert "0-peak" in proc.stdout and "PASS" in proc.stdout and "FAIL" in proc.stdout


def test_force_color_colours_a_real_pipe():
    # force-color.org: a non-empty FORCE_COLOR asks for colour where there is no terminal.
    proc = run([script(), "check", str(PASSING)], env={"TERM": "xterm-256color", "FORCE_COLOR": "1"})
    assert ANSI.search(proc.stdout)


def test_text_report_in_a_pipe_is_not_truncated():
    """Plain text in a pipe must show whole column headers and values (no '…' ellipsis)."""
    result = invoke("check", PASSING)
    truncated = [line for line in result.stdout.splitlines() if "…" in line]
    assert not truncated, truncated


@pytest.mark.parametrize("fmt", ["text", "json"])
def test_error_is_one_line_on_stderr(tmp_path, fmt):
    bad, line = bad_file(tmp_path)
    result = invoke("check", "--format", fmt, bad, PASSING)
    assert result.exit_code == 2
    lines = [s for s in result.stderr.splitlines() if s.strip()]
    assert len(lines) == 1, f"stderr: {result.stderr!r}"
    assert str(bad) in lines[0]
    assert "rotor.speed" in lines[0]
    assert f":{line}" in lines[0]
    assert "Traceback" not in result.stderr


def test_error_in_text_report_names_file_key_line(tmp_path):
    bad, line = bad_file(tmp_path)
    result = invoke("check", bad)
    out = result.stdout + result.stderr
    assert f"{bad}:{line}: rotor.speed:" in out
    assert not ANSI.search(out)


# ---------------------------------------------------------------- --output


def test_output_writes_the_file(tmp_path):
    target = tmp_path / "report.json"
    result = invoke("check", "--format", "json", "--output", target, PASSING)
    assert result.exit_code == 0
    assert result.stdout == ""
    doc = json.loads(target.read_text(encoding="utf-8"))
    assert doc["summary"]["passed"] == 1
    assert target.read_bytes() == invoke("check", "--format", "json", PASSING).stdout_bytes
    assert [p.name for p in tmp_path.iterdir()] == ["report.json"]  # no temporary file left behind


def test_output_text_has_no_escape_codes(tmp_path):
    target = tmp_path / "report.txt"
    result = invoke("check", "-o", target, FAILING)
    assert result.exit_code == 1
    text = target.read_text(encoding="utf-8")
    assert not ANSI.search(text)
    assert "FAIL" in text and "0-peak" in text


def test_output_refuses_to_overwrite(tmp_path):
    target = tmp_path / "report.json"
    target.write_text("precious\n", encoding="utf-8")
    result = invoke("check", "--format", "json", "--output", target, PASSING)
    assert result.exit_code == 2
    assert target.read_text(encoding="utf-8") == "precious\n"
    assert "--force" in result.stderr
    assert str(target) in result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.json"]


def test_output_refuses_to_overwrite_text_too(tmp_path):
    target = tmp_path / "report.txt"
    target.write_text("precious\n", encoding="utf-8")
    assert invoke("check", "-o", target, FAILING).exit_code == 2
    assert target.read_text(encoding="utf-8") == "precious\n"


def test_output_force_replaces_atomically(tmp_path):
    target = tmp_path / "report.json"
    target.write_text("old\n", encoding="utf-8")
    inode = target.stat().st_ino
    keep = tmp_path / "hardlink"
    os.link(target, keep)  # an in-place rewrite would change this link too; a rename does not
    result = invoke("check", "--format", "json", "--output", target, "--force", FAILING)
    assert result.exit_code == 1
    doc = json.loads(target.read_text(encoding="utf-8"))
    assert doc["summary"]["failed"] == 1
    assert keep.read_text(encoding="utf-8") == "old\n"
    assert target.stat().st_ino != inode
    assert sorted(p.name for p in tmp_path.iterdir()) == ["hardlink", "report.json"]


def test_output_into_a_missing_folder_is_exit_2(tmp_path):
    result = invoke("check", "--format", "json", "--output", tmp_path / "no" / "such" / "r.json", PASSING)
    assert result.exit_code == 2
    assert "Traceback" not in result.output


def test_output_to_a_directory_is_exit_2(tmp_path):
    result = invoke("check", "--output", tmp_path, "--force", PASSING)
    assert result.exit_code == 2
    assert tmp_path.is_dir()


# ---------------------------------------------------------------- real processes


def test_version_python_m():
    proc = module("--version")
    assert proc.returncode == 0
    assert dgvib.__version__ in proc.stdout


def test_real_exit_codes_python_m(tmp_path):
    bad, line = bad_file(tmp_path)
    assert module("check", PASSING).returncode == 0
    proc = module("check", "--format", "json", FAILING, bad)
    assert proc.returncode == 2
    doc = json.loads(proc.stdout)
    assert [r["status"] for r in doc["results"]] == ["fail", "error"]
    assert f"{bad}:{line}: rotor.speed" in proc.stderr


def test_real_exit_codes_console_script(tmp_path):
    exe = script()
    assert run([exe, "check", str(FAILING)]).returncode == 1
    assert run([exe, "check", str(UNIFORM)]).returncode == 0
    proc = run([exe, "check", str(tmp_path / "nope.toml")])
    assert proc.returncode == 2
    proc = run([exe, "check", "--bogus", str(PASSING)])
    assert proc.returncode == 2
    assert run([exe, "check"]).returncode == 2
    assert dgvib.__version__ in run([exe, "--version"]).stdout


@pytest.mark.parametrize(
    "selection", [["--select", "S1"], ["--select", "I"], ["--select", "M,I"], ["--ignore", "S201"]]
)
def test_text_report_of_a_selection(selection: list[str]) -> None:
    # The text report must not assume a kind of check survived --select/--ignore.
    r = CliRunner().invoke(app, ["check", str(CONFIGS / "uniform-beam.toml"), *selection])
    assert r.exit_code == 0, r.output
    assert "separation ±20% required" in r.stdout and "internal error" not in r.output
