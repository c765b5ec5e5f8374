"""Each kind of file dgvib reads is validated as what it is (issue 12 point 6).

`dgvib validate` judged a mount catalogue as a machine file ("unknown key 'mount'");
now a catalogue, a settings file and a machine description are each validated
against their own model, `dgvib schema --kind` gives each one's JSON Schema, and a
misspelt type name in `[[select.group]] types` gets a "did you mean".
"""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import jsonschema
import pytest
import tomli_w
from typer.testing import CliRunner

from conftest import CONFIGS
from dgvib.cli import app

CATALOGUE = CONFIGS / "catalogues" / "illustrative-conical.toml"
TEMPLATE = CONFIGS / "genset-9l-720-select.toml"


def invoke(*args: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(app, list(args), env={"NO_COLOR": "1"})
    return result.exit_code, result.stdout, result.stderr


def test_validate_knows_a_catalogue(tmp_path: Path) -> None:
    code, out, _ = invoke("validate", str(CATALOGUE))
    assert code == 0 and "valid" in out
    broken = tomllib.loads(CATALOGUE.read_text(encoding="utf-8"))
    broken["mount"][1]["stiffnes"] = broken["mount"][1].pop("stiffness")
    path = tmp_path / "broken-catalogue.toml"
    path.write_text(tomli_w.dumps(broken), encoding="utf-8")
    code, out, err = invoke("validate", str(path))
    assert code == 2
    assert "mount[1].stiffnes" in out + err and "did you mean 'stiffness'" in out + err
    assert "allowed here: criteria" not in out + err  # not judged as a machine description


@pytest.mark.parametrize(
    ("text", "valid"),
    [("strict = true\nselect = ['S1']\n", True), ('strict = "yes"\n', False), ("selct = ['S1']\n", False)],
)
def test_validate_knows_a_settings_file(tmp_path: Path, text: str, valid: bool) -> None:
    path = tmp_path / "dgvib.toml"
    path.write_text(text, encoding="utf-8")
    code, out, err = invoke("validate", str(path))
    assert code == (0 if valid else 2), out + err
    if not valid:
        assert "E005" in out + err or "dgvib.toml" in out + err


@pytest.mark.parametrize("kind", ["machine", "catalogue", "settings"])
def test_schema_of_each_kind_accepts_its_shipped_files(kind: str) -> None:
    code, out, _ = invoke("schema", "--kind", kind)
    assert code == 0
    schema = json.loads(out)
    jsonschema.Draft7Validator.check_schema(schema)
    files = {
        "machine": [CONFIGS / "genset-9l-720.toml", CONFIGS / "uniform-beam.toml"],
        "catalogue": [CATALOGUE],
        "settings": [],
    }[kind]
    for f in files:
        jsonschema.validate(tomllib.loads(f.read_text(encoding="utf-8")), schema)
    if kind == "settings":
        jsonschema.validate({"select": ["S1"], "strict": True, "criteria": {"separation": 0.25}}, schema)
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate({"strict": "yes"}, schema)
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate({"selct": []}, schema)


def test_a_misspelt_type_name_gets_a_did_you_mean(tmp_path: Path) -> None:
    doc = tomllib.loads(TEMPLATE.read_text(encoding="utf-8"))
    names = [m["name"] for m in tomllib.loads(CATALOGUE.read_text(encoding="utf-8"))["mount"]]
    doc["select"]["group"][0]["types"] = [names[0].lower()]
    path = tmp_path / "typo.toml"
    path.write_text(tomli_w.dumps(doc), encoding="utf-8")
    code, _, err = invoke("select", str(path), "-c", str(CATALOGUE), "-j", "1")
    assert code == 2
    assert f"did you mean {names[0]!r}" in err and "select.group[0].types[0]" in err


def test_a_search_skips_other_toml_but_never_a_broken_file(tmp_path: Path) -> None:
    (tmp_path / "ruff.toml").write_text("line-length = 100\n", encoding="utf-8")
    (tmp_path / "taplo.toml").write_text("[formatting]\nalign_entries = true\n", encoding="utf-8")
    (tmp_path / "broken.toml").write_text("x = [1, 2\n", encoding="utf-8")  # no machine key, but no TOML either
    (tmp_path / "good.toml").write_bytes((CONFIGS / "genset-9l-720.toml").read_bytes())
    result = CliRunner().invoke(app, ["check", str(tmp_path), "--verbose", "--format", "json"])
    files = {Path(r["file"]).name: r["status"] for r in json.loads(result.stdout)["results"]}
    assert files == {"broken.toml": "error", "good.toml": "pass"}
    assert "ruff.toml: not a machine description" in result.stderr
    assert "taplo.toml: not a machine description" in result.stderr


def _variants(base: str) -> dict[str, str]:
    """A failing machine file dressed up (by a typo or on purpose) to look like something else."""
    lines = base.splitlines()
    mounts_typo = "\n".join("stifness" + ln[len("stiffness") :] if ln.startswith("stiffness") else ln for ln in lines)
    return {
        "hostile.toml": base + '\n[catalogue]\nname = "x"\n',
        "typo_mount.toml": base.replace("[[mounts]]", "[[mount]]"),
        "caps.toml": base.replace("[machine]", "[Machine]").replace("[frame]", "[Frame]").replace("[rotor]", "[Rotor]"),
        "UPPER.TOML": base,
        "typo_stiffness.toml": mounts_typo,
        "empty.toml": "",
    }


@pytest.mark.parametrize("force_exclude", [False, True])
def test_a_failing_machine_file_is_never_skipped_in_silence(tmp_path: Path, force_exclude: bool) -> None:
    """Found by a README-only probe: each of these used to be skipped as a catalogue, a
    template or 'other TOML', and the gate (pre-commit included) passed."""
    base = (CONFIGS / "genset-bending-resonance.toml").read_text(encoding="utf-8")
    names = _variants(base)
    for name, text in names.items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    args = [str(tmp_path / n) for n in names] if force_exclude else [str(tmp_path)]
    extra = ["--force-exclude"] if force_exclude else []
    result = CliRunner().invoke(app, ["check", *args, *extra, "--format", "json"])
    statuses = {Path(r["file"]).name: r["status"] for r in json.loads(result.stdout)["results"]}
    assert set(statuses) == set(names), statuses  # every one judged
    assert statuses["UPPER.TOML"] == "fail"
    assert all(statuses[n] == "error" for n in names if n != "UPPER.TOML")
    assert result.exit_code == 2
