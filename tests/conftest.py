"""Shared helpers for the physics tests: machines built from parameters, closed forms.

Machines go through the real TOML path (``dgvib.loads``), so the tests exercise what a
user's file does. Positions are file coordinates [m], SI units throughout.
"""

from __future__ import annotations

import os

# The FE matrices are at most a few hundred DOFs: BLAS threads only add overhead, and on
# a loaded 2-core machine OpenBLAS's spinning threads make a 10 ms solve take seconds.
# Set before numpy is first imported; an explicit setting in the environment wins.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import copy  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any, Sequence  # noqa: E402

import numpy as np  # noqa: E402
import pytest  # noqa: E402
import tomli_w  # noqa: E402
from hypothesis import settings as _hypothesis_settings  # noqa: E402
from scipy.optimize import brentq  # noqa: E402

import dgvib  # noqa: E402

CONFIGS = Path(__file__).resolve().parent.parent / "configs"

# In CI the property tests draw the same examples every run: a red build is then
# always reproducible, never a rare draw. Locally they explore new examples.
_hypothesis_settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True)
if os.environ.get("CI", "").lower() not in ("", "0", "false", "no"):
    _hypothesis_settings.load_profile("ci")

#: Uniform free–free beam, first and second roots of cosh βL·cos βL = 1 and the
#: first mode's σ (docs/model.md §6.3, §7; Blevins, *Formulas for natural frequency*, tab. 8-1).
BETA1 = 4.730040745
BETA2 = 7.853204624
SIGMA1 = 0.982502215

Mount = dict[str, Any]


def edit(text: str, old: str, new: str, after: str = "") -> str:
    """Replace the first ``old`` that follows the first occurrence of ``after``."""
    start = text.index(after) if after else 0
    at = text.index(old, start)
    return text[:at] + new + text[at + len(old) :]


def mount(x: float, stiffness: float, count: int = 1, loss_factor: float = 0.0, name: str | None = None) -> Mount:
    """One ``[[mounts]]`` entry: stiffness of ONE mount [N/m], ``count`` mounts at x [m]."""
    return {
        "name": name or f"x={x:g}",
        "x": float(x),
        "stiffness": float(stiffness),
        "count": int(count),
        "loss_factor": float(loss_factor),
    }


def lumped(x: float, mass: float, inertia: float = 0.0, name: str | None = None) -> dict[str, Any]:
    """One ``[[frame.masses]]`` entry: mass [kg] and pitch inertia [kg·m²] at x [m]."""
    return {"name": name or f"m@{x:g}", "x": float(x), "mass": float(mass), "inertia": float(inertia)}


def machine_dict(
    stations: Sequence[float],
    mass_per_length: Sequence[float],
    bending_stiffness: Sequence[float],
    mounts: Sequence[Mount],
    *,
    masses: Sequence[dict[str, Any]] = (),
    rotor_x: float | None = None,
    speed: float = 720.0,
    unbalance: float | None = 0.2,
    rotor_mass: float | None = None,
    balance_grade: float | None = None,
    bending_modes: int | str = 1,
) -> dict[str, Any]:
    """A machine description (format 1) as a plain dict, ready for ``tomli_w``.

    ``bending_modes`` defaults to 1, the paper's model, so that a test sees the
    same coordinates whatever the frequencies (``"auto"`` is tested on its own).
    """
    rotor: dict[str, Any] = {"speed": float(speed), "x": float(stations[-1] if rotor_x is None else rotor_x)}
    if balance_grade is not None:
        rotor.update(mass=float(rotor_mass), balance_grade=float(balance_grade))  # type: ignore[arg-type]
    else:
        rotor["unbalance"] = float(unbalance)  # type: ignore[arg-type]
    return {
        "machine": {"name": "test machine"},
        "frame": {
            "stations": [float(s) for s in stations],
            "mass_per_length": [float(v) for v in mass_per_length],
            "bending_stiffness": [float(v) for v in bending_stiffness],
            "masses": [dict(m) for m in masses],
        },
        "mounts": [dict(m) for m in mounts],
        "rotor": rotor,
        "model": {"bending_modes": bending_modes},
    }


def with_modes(machine: dgvib.Machine, n: int | str) -> dgvib.Machine:
    """The same machine with ``[model] bending_modes = n``."""
    return machine.model_copy(update={"model": machine.model.model_copy(update={"bending_modes": n})})


def load_dict(doc: dict[str, Any]) -> dgvib.Machine:
    """Validate a machine dict through the TOML text path."""
    return dgvib.loads(tomli_w.dumps(doc))


def make_machine(*args: Any, **kwargs: Any) -> dgvib.Machine:
    """:func:`machine_dict` → TOML text → validated Machine."""
    return load_dict(machine_dict(*args, **kwargs))


def uniform_machine(
    length: float = 10.0,
    mass_per_length: float = 5000.0,
    bending_stiffness: float = 5e9,
    mount_offset: float = 4.0,
    stiffness: float = 2.5e6,
    count: int = 2,
    loss_factor: float = 0.0,
    **kwargs: Any,
) -> dgvib.Machine:
    """Uniform beam on two mount stations symmetric about the centre (±mount_offset)."""
    c = 0.5 * length
    mounts = [
        mount(c - mount_offset, stiffness, count, loss_factor, "left"),
        mount(c + mount_offset, stiffness, count, loss_factor, "right"),
    ]
    kwargs.setdefault("rotor_x", c + mount_offset)
    return make_machine([0.0, length], [mass_per_length], [bending_stiffness], mounts, **kwargs)


def scaled(doc: dict[str, Any], *, mounts: float = 1.0, mass: float = 1.0, ej: float = 1.0) -> dict[str, Any]:
    """Copy of a machine with mount stiffnesses, all masses and inertias, or EJ scaled."""
    fr = doc["frame"]
    out = {
        **doc,
        "frame": {
            **fr,
            "mass_per_length": [v * mass for v in fr["mass_per_length"]],
            "bending_stiffness": [v * ej for v in fr["bending_stiffness"]],
            "masses": [{**m, "mass": m["mass"] * mass, "inertia": m["inertia"] * mass} for m in fr["masses"]],
        },
    }
    out["mounts"] = [{**m, "stiffness": m["stiffness"] * mounts} for m in doc["mounts"]]
    return out


def mirrored(doc: dict[str, Any]) -> dict[str, Any]:
    """The frame reversed end for end: x -> L − x, sections reversed, masses and mounts mirrored."""
    fr = doc["frame"]
    st_ = fr["stations"]
    x0, x1 = st_[0], st_[-1]
    flip = lambda x: x0 + x1 - x  # noqa: E731
    return {
        **doc,
        "frame": {
            "stations": [flip(x) for x in reversed(st_)],
            "mass_per_length": list(reversed(fr["mass_per_length"])),
            "bending_stiffness": list(reversed(fr["bending_stiffness"])),
            "masses": [{**m, "x": flip(m["x"])} for m in fr["masses"]],
        },
        "mounts": [{**m, "x": flip(m["x"])} for m in reversed(doc["mounts"])],
        "rotor": {**doc["rotor"], "x": flip(doc["rotor"]["x"])},
    }


def all_frequencies(result: dgvib.Result) -> np.ndarray:
    """Every reported natural frequency, flat: free, mounted, rigid ×2, coupled ×3, full FE ×3. [Hz]"""
    f = result.frequencies
    return np.array([f.free_bending, f.mounted_bending, *f.rigid, *f.coupled, *f.full_fe])


def uniform_mode(xi: np.ndarray | float) -> np.ndarray:
    """First free–free mode of the uniform beam, g(ξ) = cosh βξ + cos βξ − σ(sinh βξ + sin βξ) (g(0) = 2)."""
    b, s = BETA1, SIGMA1
    xi = np.asarray(xi, dtype=float)
    return np.cosh(b * xi) + np.cos(b * xi) - s * (np.sinh(b * xi) + np.sin(b * xi))


def uniform_mode_slope(xi: np.ndarray | float) -> np.ndarray:
    """dg/dξ of :func:`uniform_mode`."""
    b, s = BETA1, SIGMA1
    xi = np.asarray(xi, dtype=float)
    return b * (np.sinh(b * xi) - np.sin(b * xi) - s * (np.cosh(b * xi) + np.cos(b * xi)))


def uniform_node() -> float:
    """First node ξ of the uniform free–free mode (≈ 0.2242), by root finding on the closed form."""
    return float(brentq(uniform_mode, 0.1, 0.4, xtol=1e-15))


@pytest.fixture(scope="session")
def genset() -> dgvib.Machine:
    """The realistic, non-uniform 9-cylinder example (lumped masses with inertias)."""
    return dgvib.load(CONFIGS / "genset-9l-720.toml")


@pytest.fixture(scope="session")
def uniform_config() -> dgvib.Machine:
    return dgvib.load(CONFIGS / "uniform-beam.toml")


@pytest.fixture(autouse=True)
def _not_in_ci(monkeypatch: pytest.MonkeyPatch) -> None:
    """Tests see dgvib as a developer runs it; a test that wants CI behaviour sets it.

    CI itself runs with CI=true, which makes the text report concise, and GitHub
    Actions sets GITHUB_ACTIONS, which switches the default format.
    """
    for var in ("CI", "GITHUB_ACTIONS", "GITLAB_CI", "NO_COLOR", "FORCE_COLOR"):
        monkeypatch.delenv(var, raising=False)


def full_fe_harmonic(
    machine: dgvib.Machine,
    points: Sequence[float],
    omega: float,
    kind: str,
    x: float,
    amplitude: float,
    elements: int = 192,
) -> tuple[Any, np.ndarray]:
    """Independent reference: the full FE beam on complex springs under one harmonic load.

    (K(1 + iη_frame) + K_s − ω²M)·u = F·N(x)ᵀ (or M0·N'(x)ᵀ for kind "moment"), dense,
    on a finer mesh than dgvib's, in the basis [R, Z] of the rigid modes and a QR
    complement (RᵀK = 0 exactly there), independent of dgvib's flexibility solves.
    Returns the FE model and the complex DOF vector u. [m, rad]
    """
    from dgvib.physics import frame as fe

    fr = machine.frame
    fm = fe.frame_model(
        fr.stations,
        fr.mass_per_length,
        fr.bending_stiffness,
        mass_x=[m.x for m in fr.masses],
        mass=[m.mass for m in fr.masses],
        inertia=[m.inertia for m in fr.masses],
        points=[*points, x],
        elements=elements,
    )
    k, m = fm.dense()
    r = fm.rigid
    z = np.linalg.qr(m @ r, mode="complete")[0][:, 2:]
    t = np.hstack([r, z])
    kt = np.zeros((t.shape[1], t.shape[1]), dtype=complex)
    kt[2:, 2:] = (z.T @ k @ z) * (1.0 + 1j * fr.loss_factor)
    mt = t.T @ m @ t
    xm = np.array([mo.x for mo in machine.mounts])
    c = np.array([float(mo.stiffness or 0.0) * mo.count * (1 + 1j * mo.loss_factor) for mo in machine.mounts])
    at_mounts = fm.rows(xm) @ t
    kt += at_mounts.T @ (c[:, None] * at_mounts)
    row = fm.rows([x], derivative=kind == "moment")[0] @ t
    return fm, t @ np.linalg.solve(kt - omega**2 * mt, amplitude * row)


#: The keys that describe a set in space (issue 14), by table: without them a file is analysed in the
#: vertical plane, and the 9L example is the paper's set.
SPATIAL_KEYS: dict[str, tuple[str, ...]] = {
    "frame": ("z", "roll_inertia_per_length", "lateral_bending_stiffness", "torsional_stiffness"),
    "masses": ("y", "z", "inertia_roll", "inertia_yaw"),
    "mounts": ("y", "z", "stiffness_lateral", "stiffness_longitudinal", "inclination", "max_load", "clearance"),
    "rotor": ("y", "z", "rotation"),
    "excitations": ("moment_axis", "torque"),
    "machine": ("service", "short_circuit_factor", "ship_length"),
}
#: The mounts' static keys (they add the M1xx checks).
STATIC_KEYS = ("static_stiffness", "rated_load", "max_deflection")


def vertical_plane(doc: dict[str, Any], *, statics: bool = False) -> dict[str, Any]:
    """``doc`` without its description in space (and, unless ``statics``, without the mounts' static
    keys): a vertical-plane file. An excitation that only had a torque keeps its frequency (a
    frequency-only excitation, judged for separation)."""
    out = copy.deepcopy(doc)
    parts = {
        "frame": [out.get("frame", {})],
        "masses": out.get("frame", {}).get("masses", []),
        "mounts": out.get("mounts", []),
        "rotor": [out.get("rotor", {})],
        "excitations": out.get("excitations", []),
        "machine": [out.get("machine", {})],
    }
    for table, keys in SPATIAL_KEYS.items():
        for part in parts[table]:
            for key in keys:
                part.pop(key, None)
    out.pop("load_cases", None)
    for m in out.get("mounts", []) if not statics else []:
        for key in STATIC_KEYS:
            m.pop(key, None)
    return out


#: configs/genset-9l-720.toml without its keys in space and its static keys: the paper's set, as
#: the tests of the vertical-plane model and of the commands built on it use it.
PLANE_NINE = Path(__file__).resolve().parent / "data" / "genset-9l-720-plane.toml"
