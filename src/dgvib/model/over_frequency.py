"""The reduced models with the mounts' tables over frequency taken at many frequencies at once (the run-up).

A ``[[mounts]]`` property given as a table (:class:`dgvib.io.machine.FrequencyTable`) is taken at each
load's frequency: at shaft speed n, a load of order k sees the mounts at k·n/60. Only the mounts' part of
the reduced stiffness depends on it; the frame's modes, the mass and the load patterns are those of the
model at the rotor's frequency. The sums here are those of :func:`dgvib.model.mounted.mounted_set` and
:func:`dgvib.model.spatial.spatial_set`, batched over frequencies (so equal to them to round-off), and a
table is read by the arithmetic of :meth:`FrequencyTable.at` (bit for bit). The natural frequencies of a
sweep are each taken with the tables at itself, as ``dgvib check`` takes them
(:mod:`dgvib.physics.self_consistent`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import partial

import numpy as np
from numpy.typing import NDArray

from dgvib.io.machine import FrequencyTable, Machine, scalar
from dgvib.model import mounted, spatial
from dgvib.physics import reduced, rigid

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


def table_at(table: FrequencyTable, f: FloatArray) -> FloatArray:
    """The table at frequencies ``f`` [Hz]: :meth:`FrequencyTable.at`, element by element."""
    fs, vs = np.asarray(table.frequency), np.asarray(table.value)
    k = np.clip(np.searchsorted(fs, f, side="right"), 1, fs.size - 1)
    t = (f - fs[k - 1]) / (fs[k] - fs[k - 1])
    inside = vs[k - 1] + t * (vs[k] - vs[k - 1])
    return np.asarray(np.where(f <= fs[0], vs[0], np.where(f >= fs[-1], vs[-1], inside)), dtype=float)


def entry_values(machine: Machine, key: str, f: FloatArray) -> FloatArray:
    """Each ``[[mounts]]`` entry's ``key`` at frequencies ``f`` [Hz]: shape (len(f), entries) (0 where absent)."""
    out = np.empty((f.size, len(machine.mounts)))
    for i, m in enumerate(machine.mounts):
        value = getattr(m, key)
        out[:, i] = table_at(value, f) if isinstance(value, FrequencyTable) else float(scalar(value) or 0.0)
    return out


def vertical_stiffness(machine: Machine, f: FloatArray) -> FloatArray:
    """ONE mount of each entry along the set's vertical at ``f``: k cos²θ + k_lat sin²θ
    (:attr:`dgvib.io.machine.Mount.vertical_stiffness`), (len(f), entries). [N/m]"""
    k = entry_values(machine, "stiffness", f)
    theta = np.radians([float(m.inclination) for m in machine.mounts])
    inclined = theta != 0.0
    if np.any(inclined):
        lateral = entry_values(machine, "stiffness_lateral", f)
        turned = k * np.cos(theta) ** 2 + lateral * np.sin(theta) ** 2
        k = np.where(inclined, turned, k)
    return k


@dataclass(frozen=True)
class PlaneOverFrequency:
    """The vertical-plane model ``ms`` (its tables at the rotor's frequency) with the tables of ``machine`` at
    any frequency."""

    machine: Machine
    ms: mounted.MountedSet

    def mount_stiffness(self, f: FloatArray) -> ComplexArray:
        """C_i(1 + iη_i) of ONE mount of each entry at ``f`` [Hz], (len(f), entries). [N/m]"""
        eta = entry_values(self.machine, "loss_factor", f)
        return np.asarray(vertical_stiffness(self.machine, f) * (1.0 + 1j * eta), dtype=complex)

    def kr(self, f: FloatArray) -> ComplexArray:
        """The damped reduced stiffness at ``f`` [Hz], (len(f), D, D): eq. (24)–(25) with every table at f."""
        ms = self.ms
        frame = reduced.reduced_stiffness(
            ms.modes.C * (1.0 + 1j * self.machine.frame.loss_factor), ms.mount_rows, np.zeros(ms.counts.size)
        )
        c = self.mount_stiffness(f) * ms.counts
        psi = ms.mount_rows
        return np.asarray(frame[None] + np.einsum("si,id,ie->sde", c, psi, psi, optimize=True), dtype=complex)

    def natural_hz(self, start: FloatArray | None = None) -> FloatArray:
        """The coupled modes' frequencies, each with the tables at itself (:mod:`dgvib.physics.self_consistent`),
        from ``start`` (default: the model's own) [Hz]."""
        from dgvib.physics.self_consistent import fixed_point

        start = self.ms.coupled.p / (2.0 * math.pi) if start is None else start

        def frequency(j: int, f: float) -> float:
            at_f = mounted.restiffened(self.ms, self.machine.at_frequency(f))
            return float(at_f.coupled.p[j] / (2.0 * math.pi))

        return np.array([fixed_point(partial(frequency, j), float(v)) for j, v in enumerate(start)])


@dataclass(frozen=True)
class SpaceOverFrequency:
    """The spatial model ``ss`` (its tables at the rotor's frequency) with the tables of ``machine`` at any
    frequency."""

    machine: Machine
    ss: spatial.SpatialSet

    def springs(self, f: FloatArray) -> ComplexArray:
        """k_i(1 + iη_i) of every physical mount in global axes at ``f`` [Hz], (len(f), n, 3, 3). [N/m]"""
        physical = spatial.physical_mounts(self.machine)
        entries = np.asarray(physical.entries)
        along = [entry_values(self.machine, key, f)[:, entries] for key in spatial.MOUNT_AXES]
        k = rigid.mount_stiffness(along[0], along[1], along[2], physical.inclinations[None, :])
        eta = entry_values(self.machine, "loss_factor", f)[:, entries]
        return np.asarray((1.0 + 1j * eta)[:, :, None, None] * k, dtype=complex)

    def stiffness(self, f: FloatArray) -> tuple[ComplexArray, ComplexArray]:
        """The complex reduced stiffness at ``f`` [Hz], (len(f), D, D) (:func:`spatial.dynamic_stiffness`), and
        the springs it is made of (:meth:`springs`)."""
        ss = self.ss
        springs = self.springs(f)
        phi = ss.mount_maps()
        frame = np.diag(ss.frame_stiffness * (1.0 + 1j * float(self.machine.frame.loss_factor)))
        mounts = np.einsum("naj,snab,nbk->sjk", phi, springs, phi, optimize=True)
        return np.asarray(frame[None] + mounts, dtype=complex), springs

    def natural_hz(self, start: FloatArray | None = None, rigid: bool = False) -> FloatArray:
        """The coupled modes' frequencies in space (``rigid``: the six rigid-body modes'), each with the tables
        at itself, from ``start`` (default: the model's own). [Hz]"""
        from dgvib.physics.self_consistent import fixed_point

        ss = self.ss

        def frequency(j: int, f: float) -> float:
            machine = self.machine.at_frequency(f)
            at_f = spatial.restiffened(ss, machine, mounted.restiffened(ss.mounted, machine))
            return float((at_f.rigid_body if rigid else at_f.coupled).frequencies_hz[j])

        if start is None:
            start = (ss.rigid_body if rigid else ss.coupled).frequencies_hz
        return np.array([fixed_point(partial(frequency, j), float(v)) for j, v in enumerate(start)])
