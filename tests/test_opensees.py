"""The full 3-D FE frame on its mounts against an independent general FE engine: OpenSees (issue 15 point 5).

OpenSeesPy (a test-only dependency) builds the same frame from the same file: 3-D elastic beam-columns
with consistent mass between the same nodes (E·I_y the vertical, E·I_z the lateral bending stiffness),
every lumped mass and mount on a rigid link (``rigidLink beam``) to its section, every mount a
``zeroLength`` element of three springs to a fixed node.

- Exactly: dgvib's :class:`~dgvib.physics.frame3d.Frame3D` with its own Hermite bending families and,
  for the frame's axial and torsional motion, linear elements with consistent mass as OpenSees' beam
  has them (the families are pluggable), an elastic E·A and G·J on both sides. Same discretisation, so
  the frequencies agree to round-off (1e-6 asserted): the kinematics of the offsets, the mounts'
  springs, the masses' inertias and the solve are checked against OpenSees'.
- dgvib's own model (rigid along the axis, quadratic twist elements) against OpenSees with E·A and G·J
  far above the mounts: to the penalty's error (OpenSees' transformation handler does not chain an
  equalDOF with rigid links on the same nodes).

Where OpenSeesPy cannot be installed or loaded the tests are skipped with the reason.
"""

from __future__ import annotations

import ctypes
import importlib.util
import math
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from dgvib.io.machine import Machine
from dgvib.model import mounted, spatial
from dgvib.physics import frame, frame3d

#: E·A [N] and G·J [N·m²] of the frame's elastic axial and torsional motion in the exact comparison.
AXIAL, TORSION = 4.0e9, 6.0e8


def _opensees() -> Any:
    """openseespy.opensees, loading the BLAS/LAPACK the Linux wheel ships beside it where the system has none."""
    try:
        import openseespy.opensees as ops  # type: ignore[import-not-found]

        return ops
    except ImportError as err:
        reason = f"openseespy is not installed ({err})"
    except RuntimeError:
        reason = "openseespy does not load"
    spec = importlib.util.find_spec("openseespylinux")
    if spec is None or spec.origin is None:
        pytest.skip(f"{reason}: the independent FE cross-check needs it (pip install openseespy)")
    lib = Path(spec.origin).parent / "lib"
    try:
        for name in ("libgfortran.so.4", "libquadmath.so.0", "libgomp.so.1", "libblas.so.3", "liblapack.so.3"):
            if (lib / name).exists():
                ctypes.CDLL(str(lib / name), mode=ctypes.RTLD_GLOBAL)
        import openseespy.opensees as ops

        return ops
    except (OSError, RuntimeError, ImportError) as err:
        pytest.skip(f"{reason}, nor with the libraries it ships ({err}): the independent FE cross-check is skipped")


def frame_doc(kind: int) -> dict[str, Any]:
    """Three non-trivial frames: sections of different stiffness, masses off the axis, mounts below it."""
    docs = [
        {
            "stations": [0.0, 2.5, 6.0, 8.0],
            "mass_per_length": [3500.0, 5200.0, 2600.0],
            "bending_stiffness": [1.8e10, 3.0e10, 0.9e10],
            "lateral_bending_stiffness": [2.6e10, 4.0e10, 1.5e10],
            "masses": [
                {
                    "name": "engine",
                    "x": 3.0,
                    "mass": 14000.0,
                    "z": 0.9,
                    "y": 0.15,
                    "inertia": 9000.0,
                    "inertia_roll": 5000.0,
                    "inertia_yaw": 9000.0,
                },
                {
                    "name": "generator",
                    "x": 6.8,
                    "mass": 7000.0,
                    "z": 0.6,
                    "inertia": 3000.0,
                    "inertia_roll": 2500.0,
                    "inertia_yaw": 3000.0,
                },
            ],
        },
        {
            "stations": [0.0, 12.0],
            "mass_per_length": [6000.0],
            "bending_stiffness": [4.0e10],
            "lateral_bending_stiffness": [1.2e10],
            "masses": [{"name": "turbo", "x": 0.6, "mass": 3000.0, "z": 1.6, "y": -0.3, "inertia_roll": 1200.0}],
        },
        {
            "stations": [0.0, 1.0, 2.0, 3.0, 4.0, 5.0],
            "mass_per_length": [2000.0, 2400.0, 2400.0, 2400.0, 2000.0],
            "bending_stiffness": [6e9, 8e9, 8e9, 8e9, 6e9],
            "lateral_bending_stiffness": [9e9, 1.1e10, 1.1e10, 1.1e10, 9e9],
            "z": 0.3,
            "masses": [
                {
                    "name": "block",
                    "x": 2.2,
                    "mass": 5000.0,
                    "z": 1.1,
                    "y": 0.2,
                    "inertia": 2000.0,
                    "inertia_roll": 1800.0,
                    "inertia_yaw": 2100.0,
                }
            ],
        },
    ]
    fr = docs[kind]
    length = fr["stations"][-1]
    mounts = [
        {
            "name": f"M{i}",
            "x": x,
            "y": y,
            "z": z,
            "count": 1,
            "stiffness": k,
            "stiffness_lateral": 0.6 * k,
            "stiffness_longitudinal": 0.4 * k,
            "loss_factor": 0.1,
        }
        for i, (x, y, z, k) in enumerate(
            [
                (0.05 * length, 0.7, -0.2, 3e6),
                (0.05 * length, -0.7, -0.2, 3e6),
                (0.5 * length, 0.6, -0.1, 2e6),
                (0.55 * length, -0.65, -0.15, 2.5e6),
                (0.95 * length, 0.7, -0.2, 3.5e6),
                (0.95 * length, -0.7, -0.25, 3e6),
            ]
        )
    ]
    return {
        "machine": {"name": f"frame {kind}"},
        "frame": {**fr, "roll_inertia_per_length": [700.0]},
        "mounts": mounts,
        "rotor": {"speed": 900, "x": 0.7 * length, "unbalance": 0.3},
        "model": {"bending_modes": 3, "lateral_modes": 3},
    }


#: E·A [N] and G·J [N·m²] of the frame held rigid along its axis and in torsion in OpenSees: the penalty
#: that leaves the least error (~5e-6 here; larger ones lose digits in the eigen-solve).
RIGID_AXIAL, RIGID_TORSION = 1e15, 1e15


def linear_family(nodes: np.ndarray, stiffness: np.ndarray, inertia: np.ndarray) -> frame3d.Family:
    """Linear two-node elements with consistent mass (h/6·[[2, 1], [1, 2]]·inertia) for the frame's axial or
    torsional motion, as OpenSees' elastic beam-column has them: per element E·A or G·J, and μ or ρ·I_p."""
    h = np.diff(nodes)
    band = np.zeros((2, nodes.size))
    np.add.at(band[1], np.arange(h.size), inertia * h / 3.0)
    np.add.at(band[1], np.arange(1, h.size + 1), inertia * h / 3.0)
    band[0, 1:] = inertia * h / 6.0

    def values(x: np.ndarray) -> np.ndarray:
        xx = np.atleast_1d(np.asarray(x, dtype=float))
        e = np.clip(np.searchsorted(nodes, xx, side="right") - 1, 0, h.size - 1)
        s = (xx - nodes[e]) / h[e]
        out = np.zeros((xx.size, nodes.size))
        out[np.arange(xx.size), e] = 1 - s
        out[np.arange(xx.size), e + 1] += s
        return out

    def flexibility(load: np.ndarray) -> np.ndarray:
        f = np.asarray(load, dtype=float)
        carried = np.cumsum(f[::-1], axis=0)[::-1][1:]
        step = carried * (h / stiffness).reshape((-1,) + (1,) * (f.ndim - 1))
        return np.concatenate([np.zeros((1,) + f.shape[1:]), np.cumsum(step, axis=0)], axis=0)

    return frame3d.Family(
        size=nodes.size,
        values=values,
        slopes=lambda x: np.zeros((np.atleast_1d(x).size, nodes.size)),
        line_mass=lambda v: frame.band_product(band, v),
        flexibility=flexibility,
        rigid=np.ones((nodes.size, 1)),
        line=lambda a, b, about: np.full(nodes.size, a),
    )


def opensees_frequencies(
    ops: Any,
    machine: Machine,
    nodes: np.ndarray,
    count: int,
    axial: float = RIGID_AXIAL,
    torsion: float = RIGID_TORSION,
) -> np.ndarray:
    """The lowest ``count`` natural frequencies [Hz] of the frame on its mounts, built in OpenSees, with E·A
    ``axial`` [N] and G·J ``torsion`` [N·m²]."""
    fr = machine.frame
    z_f = float(fr.z)
    rho = float((fr.roll_inertia_per_length or [0.0])[0])
    section = frame.section_of_elements(nodes, fr.stations)
    ops.wipe()
    ops.model("basic", "-ndm", 3, "-ndf", 6)
    for i, x in enumerate(nodes):
        ops.node(i + 1, float(x), 0.0, z_f)
    ops.geomTransf("Linear", 1, 0.0, 0.0, 1.0)  # local z = global z: I_y the vertical, I_z the lateral bending
    for e, s in enumerate(section):
        mu = float(fr.mass_per_length[s])
        ej_v = float(fr.bending_stiffness[s])
        ej_l = float(fr.lateral_bending_stiffness[s])  # type: ignore[index]
        # E = 1: A, I_y and I_z are the axial and bending stiffnesses; the consistent mass's torsional term
        # μ·J/A is the roll inertia per length ρ·I_p, and G·J the torsional stiffness.
        j = rho / mu * axial
        ops.element(
            "elasticBeamColumn", e + 1, e + 1, e + 2, axial, 1.0, torsion / j, j, ej_v, ej_l, 1, "-mass", mu, "-cMass"
        )
    tag = nodes.size + 1

    def at_section(x: float) -> int:
        return int(np.argmin(np.abs(nodes - x))) + 1

    for m in fr.masses:
        p = (float(m.x), float(m.y or 0.0), z_f if m.z is None else float(m.z))
        ops.node(tag, *p)
        ops.rigidLink("beam", at_section(p[0]), tag)
        ops.mass(tag, m.mass, m.mass, m.mass, m.inertia_roll, m.inertia, m.inertia_yaw)
        tag += 1
    for k, m in enumerate(machine.mounts):
        p = (float(m.x), float(m.y or 0.0), float(m.z))
        ops.node(tag, *p)
        ops.rigidLink("beam", at_section(p[0]), tag)
        ops.node(tag + 1, *p)
        ops.fix(tag + 1, 1, 1, 1, 1, 1, 1)
        for d, stiffness in enumerate((m.stiffness_longitudinal, m.stiffness_lateral, m.stiffness)):
            ops.uniaxialMaterial("Elastic", 10 * k + d + 1, float(stiffness or 0.0))
        mats = [10 * k + 1, 10 * k + 2, 10 * k + 3]
        ops.element("zeroLength", 1000 + k, tag + 1, tag, "-mat", *mats, "-dir", 1, 2, 3)
        tag += 2
    ops.constraints("Transformation")
    # ARPACK's shift-invert: it holds more digits than the dense non-symmetric solver (-fullGenLapack).
    lam = np.sort(np.asarray(ops.eigen("-genBandArpack", count)))
    ops.wipe()
    return np.sqrt(lam) / (2 * math.pi)


@pytest.mark.parametrize("kind", [0, 1, 2])
def test_the_3d_fe_engine_agrees_with_opensees(kind: int) -> None:
    ops = _opensees()
    machine = Machine.model_validate(frame_doc(kind))
    ms = mounted.mounted_set(machine, elements=24)
    nodes = ms.modes.model.nodes
    fr = machine.frame
    section = frame.section_of_elements(nodes, fr.stations)
    mu = np.asarray(fr.mass_per_length, dtype=float)[section]
    rho = float((fr.roll_inertia_per_length or [0.0])[0])
    model = replace(
        spatial.frame_in_space(machine, nodes),
        axial=linear_family(nodes, np.full(section.size, AXIAL), mu),
        torsion=linear_family(nodes, np.full(section.size, TORSION), np.full(section.size, rho)),
    )
    positions, stiffnesses, _ = spatial.mounts_in_space(machine)
    count = 14
    lam, _ = frame3d.mounted_modes(model, positions, stiffnesses, count)
    ours = np.sqrt(lam) / (2 * math.pi)
    theirs = opensees_frequencies(ops, machine, nodes, count, axial=AXIAL, torsion=TORSION)
    np.testing.assert_allclose(ours, theirs, rtol=1e-6)


@pytest.mark.parametrize("kind", [0, 1, 2])
def test_the_full_fe_reference_agrees_with_opensees_to_its_penalty(kind: int) -> None:
    ops = _opensees()
    machine = Machine.model_validate(frame_doc(kind))
    ms = mounted.mounted_set(machine, elements=24)
    ss = spatial.spatial_set(machine, ms)
    count = 14
    lam, _ = frame3d.mounted_modes(ss.model, ss.positions, ss.stiffnesses, count)
    ours = np.sqrt(lam) / (2 * math.pi)
    theirs = opensees_frequencies(ops, machine, ms.modes.model.nodes, count)
    np.testing.assert_allclose(ours, theirs, rtol=2e-5)
    # the reduced model lies above both, close for the modes it keeps
    reduced = ss.coupled.frequencies_hz
    assert np.all(reduced >= ours[: reduced.size] * (1 - 1e-12))
