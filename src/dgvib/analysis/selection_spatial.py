"""The six rigid-body modes and the statics of the spatial model in `dgvib select`, batched over candidates.

For a machine analysed in space (every ``[[mounts]]`` entry gives ``y``, docs/model.md §9)
`dgvib check` judges the six rigid-body modes of the set on its mounts, K φ = ω² M φ with
K = Σ Tᵢᵀ kᵢ Tᵢ over every physical mount (S301–S306 against every excitation, I201–I206
against the rotor). M (6×6, the set's mass and inertia tensor at its centre of mass) does not
depend on the mounts. K is linear in the three stiffnesses of each mount, and one group of
``[[mounts]]`` entries gets one type (k_long, k_lat, k_vert), so a group's share of K is

    K_g = k_long·B_g,x + k_lat·B_g,y + k_vert·B_g,z,

the B's (6×6, positive semi-definite) depending only on the group's position option: the sums
over its physical mounts of Tᵀ R e_a e_aᵀ Rᵀ T (R the mount's inclination about x, a pair at
±y mirrored ±θ, as :func:`dgvib.model.spatial.mounts_in_space`). With M = L Lᵀ (Cholesky, once)
the eigenvalues are those of the symmetric A = L⁻¹ K L⁻ᵀ = Σ_g L⁻¹ K_g L⁻ᵀ: so each option of
each group (type × position option) is tabulated once as the 21 entries of the lower triangle
of L⁻¹ K_g L⁻ᵀ (:func:`spatial_tables`), a candidate's A is a sum of one row per group, and
numpy's batched ``eigvalsh`` gives the six λ = ω² of a whole chunk of candidates at once
(:func:`rigid_body_frequencies`). The margins (:func:`rigid_body_margin`) use the criteria
functions of `dgvib check` (:mod:`dgvib.physics.criteria`), so they are the check's S301–S306
and I201–I206 margins of the written file.

The statics are those of `dgvib check` in space too (M101–M105, docs/model.md §10 "In space"):
the set as a rigid body on the mounts' static stiffnesses (each mount's three dynamic ones
scaled by its type's static / dynamic ratio), in every load case of `dgvib check`
(:mod:`dgvib.model.loadcases`: gravity, the file's or the class rules' inclinations, the torques);
a type's rated_load bounds the peak cases' loads too, as the check does for a mount without
max_load (a catalogue gives none), and its max_deflection the static cases' deflections. The static K is linear in the stiffnesses as well
(tabulated likewise, in N/m), each candidate's K q = F is solved by an LDLᵀ factorisation
vectorised over the candidates (:func:`solve_spd`), and every physical mount's deflection in its
own axes is a fixed 4 × 6 map of q per position option (:func:`static_metrics`). They agree with
`dgvib check` on the written file to the 7 significant digits it holds its static_stiffness in.

:mod:`dgvib.analysis.selection_kernel` solves the statics for every candidate and the six modes
(the costlier part: one 6×6 ``eigvalsh`` each) only where they can change what a scan keeps.

Left to the vertical-plane kernel: the frame's bending. The search judges the bending modes as
the vertical-plane model does (the paper's one mode, S101, S201–S203, on the mounts' vertical
stiffness, their inclination included), not the spatial model's coupled bending modes (S310),
which the re-analysis of the best designs by `dgvib check` judges (with the file's bending
modes, like S204).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from dgvib.io.machine import Machine
from dgvib.model import loadcases, spatial
from dgvib.model.mounted import MIN_RIGID_HZ
from dgvib.physics import criteria, rigid

if TYPE_CHECKING:
    from dgvib.analysis.selection_kernel import Group

#: Rows and columns of the 21 entries of a 6×6 lower triangle, in the order the tables hold them.
LOWER = np.tril_indices(6)


@dataclass(frozen=True)
class StaticTables:
    """What :func:`static_metrics` gathers from, built once per design space.

    loads (cases, 6): the loads of the load cases at the centre of mass [N, N·m], gravity first; steady
    (cases,): True for a static case, False for a peak one (whose deflection M102 does not judge); blocks: per
    group, (21, options) the lower triangle of its static 6×6 stiffness K_s,g [N/m, N, N·m];
    rows: per group, (position options, 4, mounts, 6) the map of q to each physical mount's
    deflection in its own axes (x, y, compression) and its downward deflection in global z;
    compression, rated, peak, maxd: per group, (options,) one mount's static stiffness along its own
    axis [N/m], rated load [N], peak load limit [N] (max_load, or rated_load without one) and largest
    deflection [m]; clearance: per group, (mounts,) each physical mount's clearance, its entry's (inf
    without one: M106 judges an entry with one); pulled: per group, (mounts,) True where the entry has
    tension_allowed (no M104); mounts: the number of physical mounts.
    """

    loads: np.ndarray
    steady: np.ndarray
    blocks: tuple[np.ndarray, ...]
    rows: tuple[np.ndarray, ...]
    compression: tuple[np.ndarray, ...]
    rated: tuple[np.ndarray, ...]
    peak: tuple[np.ndarray, ...]
    maxd: tuple[np.ndarray, ...]
    clearance: tuple[np.ndarray, ...]
    pulled: tuple[np.ndarray, ...]
    mounts: int


@dataclass(frozen=True)
class SpatialTables:
    """What :func:`rigid_body_frequencies` gathers from, built once per design space.

    mass (6, 6): M at the centre of mass [kg, kg·m²]; centre (3,) [m]; factor (6, 6): L⁻¹,
    M = L Lᵀ; blocks: per group, (options, 21) the lower triangle of L⁻¹ K_g L⁻ᵀ of each option
    (type-major, as :meth:`Group.choice`) [1/s²]; axes: per group, (position options, 3, 6, 6)
    the untransformed B_g,x, B_g,y, B_g,z [N/m, N, N·m] (for tests and the single-design path).
    """

    mass: np.ndarray
    centre: np.ndarray
    factor: np.ndarray
    blocks: tuple[np.ndarray, ...]
    axes: tuple[np.ndarray, ...]
    static: StaticTables


def unit_blocks(machine: Machine, entries: Sequence[int], xs: Sequence[float], centre: np.ndarray) -> np.ndarray:
    """B_x, B_y, B_z (3, 6, 6): the 6×6 stiffness at the centre of mass of the physical mounts of
    ``entries`` at positions ``xs`` with a unit stiffness along their own x, y or z axis and none
    along the others (:func:`dgvib.physics.rigid.stiffness_matrix`). [m⁰, m, m²]"""
    where, turn = [], []
    for i, x in zip(entries, xs):
        p, t, _ = spatial.entry_mounts(machine.mounts[i], float(x))
        where.append(p)
        turn.append(t)
    positions, theta = np.concatenate(where), np.concatenate(turn)
    ones = np.ones(theta.size)
    out = np.empty((3, 6, 6))
    for a in range(3):
        unit = np.zeros(3)
        unit[a] = 1.0
        k = rigid.mount_stiffness(unit[0] * ones, unit[1] * ones, unit[2] * ones, theta)
        out[a] = rigid.stiffness_matrix(positions, k, ones, centre)
    return out


def per_entry_blocks(machine: Machine, group: Group, centre: np.ndarray) -> np.ndarray:
    """:func:`unit_blocks` of each entry of ``group`` alone at each position option: (X, E, 3, 6, 6)."""
    return np.stack(
        [
            np.stack([unit_blocks(machine, [i], [x], centre) for i, x in zip(group.entries, xs)])
            for xs in group.x_options
        ]
    )


def type_stiffnesses(types: Sequence[Any]) -> np.ndarray:
    """(types, 3): each catalogue type's (k_long, k_lat, k_vert) of ONE mount. [N/m]"""
    return np.array(
        [[float(t.stiffness_longitudinal or 0.0), float(t.stiffness_lateral or 0.0), float(t.stiffness)] for t in types]
    )


def spatial_tables(machine: Machine, groups: Sequence[Group]) -> SpatialTables:
    """The tables of every group's options for a spatial machine (see the module notes).

    Raises
    ------
    ModelError
        When the set has no inertia about one axis (M not positive definite), as `dgvib check` would.
    """
    mass, centre, inertia = spatial.held_mass_properties(machine)
    m = rigid.mass_matrix(mass, inertia)
    factor = np.linalg.inv(np.linalg.cholesky(m))
    blocks, axes, static_blocks, rows, clearances, pulled = [], [], [], [], [], []
    for g in groups:
        b = np.stack([unit_blocks(machine, g.entries, xs, centre) for xs in g.x_options])  # (X, 3, 6, 6)
        k = type_stiffnesses(g.types)  # (T, 3)
        if g.multipliers is None:
            scaled = np.einsum("ij,xajk,lk->xail", factor, b, factor)  # L⁻¹ B Lᵀ⁻¹
            per_option = np.einsum("ta,xaij->txij", k, scaled).reshape(-1, 6, 6)  # type-major options
            axes.append(b)
        else:  # an end of the stiffness tolerance: each entry's blocks with its own multiplier of each type
            each = per_entry_blocks(machine, g, centre)  # (X, E, 3, 6, 6)
            scaled = np.einsum("ij,xeajk,lk->xeail", factor, each, factor)
            per_option = np.einsum("te,ta,xeaij->txij", g.multipliers, k, scaled).reshape(-1, 6, 6)
            axes.append(each)
        blocks.append(np.ascontiguousarray(per_option[:, LOWER[0], LOWER[1]]))
        ratio = np.array([t.static / t.stiffness for t in g.types])[:, None]
        per_static = np.einsum("ta,xaij->txij", k * ratio, b).reshape(-1, 6, 6)
        static_blocks.append(np.ascontiguousarray(per_static[:, LOWER[0], LOWER[1]].T))
        rows.append(np.stack([mount_rows(machine, g.entries, xs, centre) for xs in g.x_options]))
        clearances.append(mount_clearances(machine, g.entries, g.x_options[0]))
        pulled.append(mount_clearances(machine, g.entries, g.x_options[0], "tension_allowed") > 0)
    # Per option (type-major): each type's figure once per position option.
    per_group = [[np.repeat(np.array(v), len(g.x_options)) for v in _type_figures(g)] for g in groups]
    compression, rated, peak, maxd = (tuple(v) for v in zip(*per_group))
    loads, steady = static_loads(machine, mass, centre, inertia)
    static = StaticTables(
        loads=loads,
        steady=steady,
        blocks=tuple(static_blocks),
        rows=tuple(rows),
        compression=compression,
        rated=rated,
        peak=peak,
        maxd=maxd,
        clearance=tuple(clearances),
        pulled=tuple(pulled),
        mounts=sum(r.shape[2] for r in rows),
    )
    return SpatialTables(m, np.asarray(centre, dtype=float), factor, tuple(blocks), tuple(axes), static)


def _type_figures(g: Group) -> tuple[list[float], list[float], list[float], list[float]]:
    """Per type of the group: one mount's static stiffness along its axis [N/m], rated load [N], peak load
    limit [N] and largest deflection [m]."""
    types = g.types
    return (
        [t.static for t in types],
        [t.rated_load for t in types],
        [t.peak_load for t in types],
        [t.max_deflection for t in types],
    )


def static_loads(
    machine: Machine, mass: float, centre: np.ndarray, inertia: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(cases, 6): the loads at the centre of mass of every load case of `dgvib check`
    (:func:`dgvib.model.loadcases.case_loads`, gravity first) [N, N·m], and (cases,) which are static
    (not peak) cases."""
    specs, loads = loadcases.case_loads(machine, mass, centre, inertia, spatial.torque_reaction(machine))
    return loads, np.array([not s.peak for s in specs])


def mount_clearances(
    machine: Machine, entries: Sequence[int], xs: Sequence[float], key: str = "clearance"
) -> np.ndarray:
    """(mounts,): every physical mount's clearance [m], its entry's, inf where the entry gives none (``key``
    "tension_allowed": 1 where the entry allows tension, else 0)."""
    out = []
    for i, x in zip(entries, xs):
        p, _, _ = spatial.entry_mounts(machine.mounts[i], float(x))
        value = getattr(machine.mounts[i], key)
        if key == "tension_allowed":
            out.append(np.full(len(p), 1.0 if value else 0.0))
        else:
            out.append(np.full(len(p), math.inf if value is None else float(value)))
    return np.concatenate(out)


def mount_rows(machine: Machine, entries: Sequence[int], xs: Sequence[float], centre: np.ndarray) -> np.ndarray:
    """(4, mounts, 6): for every physical mount of ``entries`` at ``xs``, the map of q to its deflection in its
    own axes, compression positive (Rᵀ T with the third row negated), and to its downward deflection (−T_z)."""
    out = []
    for i, x in zip(entries, xs):
        p, t, _ = spatial.entry_mounts(machine.mounts[i], float(x))
        transfer = rigid.transfer(p - centre)  # (m, 3, 6)
        local = np.einsum("mji,mjk->mik", rigid.rotation_about_x(t), transfer) * np.array([1.0, 1.0, -1.0])[:, None]
        out.append(np.concatenate([local, -transfer[:, 2:3, :]], axis=1))
    return np.concatenate(out).transpose(1, 0, 2).copy()


def rigid_lower(blocks: Sequence[np.ndarray], digits: Sequence[Any], n: int) -> np.ndarray:
    """(n, 21): the lower triangle of L⁻¹ K L⁻ᵀ of n candidates with options ``digits`` (per group an array
    of n, or one int), the sum of one row of each group's table (:attr:`SpatialTables.blocks`, or those of
    some of the groups: their share)."""
    lower = np.zeros((n, 21))
    for block, option in zip(blocks, digits):
        lower += np.take(block, option, axis=0)
    return lower


def static_lower(blocks: Sequence[np.ndarray], digits: Sequence[Any], n: int) -> np.ndarray:
    """(21, n): the lower triangle of the static K of n candidates, entry by entry (as :func:`rigid_lower`,
    from :attr:`StaticTables.blocks`)."""
    lower = np.zeros((21, n))
    for block, option in zip(blocks, digits):
        lower += block[:, int(option), None] if np.ndim(option) == 0 else np.take(block, option, axis=1)
    return lower


def rigid_body_frequencies(tables: SpatialTables, digits: Sequence[Any], lower: np.ndarray | None = None) -> np.ndarray:
    """The six rigid-body frequencies [Hz] (n, 6), ascending, of the candidates whose option of each
    group is ``digits[g]`` (an array, or one int for all of them), by a batched ``eigvalsh``;
    ``lower``: their :func:`rigid_lower`, when the caller has it.

    Eigenvalues within round-off below zero are 0 (an unrestrained motion), as in
    :func:`dgvib.physics.rigid.rigid_body_modes`.
    """
    if lower is None:
        lower = rigid_lower(tables.blocks, digits, max((np.size(d) for d in digits if np.ndim(d)), default=1))
    n = lower.shape[0]
    a = np.zeros((n, 6, 6))
    a[:, LOWER[0], LOWER[1]] = lower
    lam = np.linalg.eigvalsh(a, UPLO="L")
    return np.sqrt(np.clip(lam, 0.0, None)) / (2.0 * np.pi)


def rigid_body_frequencies_one(tables: SpatialTables, groups: Sequence[Group], options: Sequence[int]) -> np.ndarray:
    """The six frequencies [Hz] of one design by the single-design path: K = Σ k_a B_a assembled in
    N/m and the generalised eigenproblem of :func:`dgvib.physics.rigid.rigid_body_modes` (scipy's eigh)."""
    k = np.zeros((6, 6))
    for g, axes, option in zip(groups, tables.axes, options):
        t, p = divmod(int(option), len(g.x_options))
        stiffness = type_stiffnesses([g.types[t]])[0]
        if g.multipliers is None:
            k += np.einsum("a,aij->ij", stiffness, axes[p])
        else:  # each entry with its own multiplier (axes per entry)
            k += np.einsum("e,a,eaij->ij", g.multipliers[t], stiffness, axes[p])
    return rigid.rigid_body_modes(tables.mass, k)[0]


def static_one(
    machine: Machine, tables: SpatialTables, groups: Sequence[Group], options: Sequence[int], limit: float
) -> dict[str, float]:
    """:func:`static_metrics` of one design by the single-design path: the 6×6 static stiffness of every
    physical mount (:func:`dgvib.physics.rigid.stiffness_matrix`), a dense solve per case and the mounts'
    loads and deflections in their own axes, as :func:`dgvib.model.spatial.static_cases` works them out."""
    where, turn, k_static, limits, clearance, pulled = [], [], [], [], [], []
    for g, option in zip(groups, options):
        mount_type, xs, _ = g.choice(int(option))
        k = type_stiffnesses([mount_type])[0] * (mount_type.static / mount_type.stiffness)
        for i, x in zip(g.entries, xs):
            p, t, _ = spatial.entry_mounts(machine.mounts[i], float(x))
            where.append(p)
            turn.append(t)
            k_static.append(rigid.mount_stiffness(k[0], k[1], k[2], t))
            limits += [(mount_type.rated_load, mount_type.peak_load, mount_type.max_deflection)] * t.size
            clear = machine.mounts[i].clearance
            clearance += [math.inf if clear is None else float(clear)] * t.size
            pulled += [bool(machine.mounts[i].tension_allowed)] * t.size
    positions, theta, k_global = np.concatenate(where), np.concatenate(turn), np.concatenate(k_static)
    k6 = rigid.stiffness_matrix(positions, k_global, np.ones(theta.size), tables.centre)
    axes = rigid.rotation_about_x(theta)
    loads, lengths, vertical, local = [], [], [], []
    try:
        for load in tables.static.loads:
            q = rigid.static_deflection(k6, load)
            moved = rigid.mount_deflections(q, positions, tables.centre)
            forces = rigid.mount_forces(q, positions, k_global, tables.centre)
            loads.append(-np.einsum("nj,nj->n", axes[:, :, 2], forces))  # compression along each mount's axis
            local.append(np.einsum("nji,nj->ni", axes, moved))
            lengths.append(np.linalg.norm(local[-1], axis=1))
            vertical.append(-moved[:, 2])
    except np.linalg.LinAlgError:  # nothing holds the set: `dgvib check` refuses it
        return {
            "static_margin": -math.inf,
            **dict.fromkeys(("max_load", "max_deflection", "level_difference"), math.nan),
        }
    rated, peak, maxd = np.array(limits).T
    steady = tables.static.steady
    load, length = np.array(loads), np.array(lengths)[steady]  # (cases, mounts)
    travel = np.abs(np.array(local) - local[0]).max(axis=(0, 2))  # from upright, along one own axis
    held = ~np.array(pulled)
    mean = float(np.mean(loads[0]))
    margins = [
        *criteria.normalised_margin("static", load[steady].max(axis=0), rated),
        *(criteria.normalised_margin("static", load[~steady].max(axis=0), peak) if not steady.all() else []),
        *criteria.normalised_margin("static", length.max(axis=0), maxd),
        *criteria.normalised_margin("static", travel, np.array(clearance)),
        float(criteria.normalised_margin("static", np.ptp(vertical[0]), limit)),
        *([float(criteria.compression_margin(load[:, held].min(), mean))] if held.any() else []),
    ]
    worst = min(margins)
    return {
        "static_margin": -math.inf if math.isnan(worst) else float(worst),
        "max_load": float(load.max()),
        "max_deflection": float(length.max()),
        "level_difference": float(np.ptp(vertical[0])),
    }


def rigid_body_margin(frequencies: np.ndarray, excitation_hz: np.ndarray, crit: Any) -> np.ndarray:
    """The smallest normalised margin (≥ 0 passes) of the six modes' checks, per candidate: S301–S306,
    each frequency clear of every excitation by ``crit.separation``, and I201–I206, the rotor (the first
    excitation) over each frequency at least ``crit.isolation_ratio`` (:mod:`dgvib.physics.criteria`);
    −∞ for a design with a mode below :data:`dgvib.model.mounted.MIN_RIGID_HZ`, which `dgvib check`
    refuses (E004)."""
    f = np.asarray(frequencies, dtype=float)
    sep = criteria.normalised_margin(
        "separation", criteria.separation_margin(f[:, :, None], excitation_hz[None, None, :]), crit.separation
    )
    with np.errstate(divide="ignore"):  # a zero frequency (nothing restrains a motion) isolates: ratio ∞
        ratio = criteria.isolation_ratio(excitation_hz[0], f)
    iso = criteria.normalised_margin("isolation", ratio, crit.isolation_ratio)
    margin = np.nan_to_num(np.minimum(sep.min(axis=(1, 2)), iso.min(axis=1)), nan=-np.inf)
    # A mode the mounts hardly restrain: `dgvib check` refuses the design (E004), so it is no design.
    margin[f.min(axis=1) < MIN_RIGID_HZ] = -np.inf
    return margin


def solve_spd(lower: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """x of K x = b for many symmetric positive definite 6×6 K at once: LDLᵀ without pivoting (stable for
    positive definite K), vectorised over the candidates (one numpy operation per entry, not per matrix).

    ``lower`` (21, n): K's lower triangle in :data:`LOWER` order, entry by entry; ``rhs`` (cases, 6): the
    same loads for every K. Returns (6, cases, n): x entry by entry, case by case; a singular K gives inf
    or NaN.
    """
    a: dict[tuple[int, int], np.ndarray] = {(int(i), int(j)): lower[v] for v, (i, j) in enumerate(zip(*LOWER))}
    ell: dict[tuple[int, int], np.ndarray] = {}
    d: list[np.ndarray] = []
    for j in range(6):
        ld = [ell[j, k] * d[k] for k in range(j)]  # L[j][k]·d[k], reused down column j
        d.append(_minus(a[j, j], [(ell[j, k], ld[k]) for k in range(j)]))
        inv = 1.0 / d[j]
        for i in range(j + 1, 6):
            ell[i, j] = _minus(a[i, j], [(ell[i, k], ld[k]) for k in range(j)]) * inv
    out = np.empty((6, rhs.shape[0], lower.shape[1]))
    for c, b in enumerate(rhs):
        y: list[Any] = []
        for i in range(6):  # L y = b, then D z = y and Lᵀ x = z
            y.append(_minus(float(b[i]), [(ell[i, k], y[k]) for k in range(i)]))
        x: dict[int, np.ndarray] = {}
        for i in range(5, -1, -1):
            x[i] = _minus(y[i] / d[i], [(ell[k, i], x[k]) for k in range(i + 1, 6)])
            out[i, c] = x[i]
    return out


def _minus(first: Any, products: list[tuple[np.ndarray, Any]]) -> Any:
    """first − Σ a·b over ``products``, with one temporary."""
    if not products:
        return first
    (a, b), *rest = products
    total = a * b
    for a, b in rest:
        total += a * b
    return first - total


def static_metrics(
    tables: StaticTables, digits: Sequence[Any], n: int, limit: float, lower: np.ndarray | None = None
) -> dict[str, np.ndarray]:
    """The spatial statics of the candidates with options ``digits`` (per group an array of n, or one int),
    judged as `dgvib check` judges them (M101–M106): ``static_margin``, the smallest normalised margin
    (1 − value / limit, ≥ 0 passes), and ``max_load`` (the largest compression [N]), ``max_deflection`` (the
    largest deflection in a mount's three axes [m]), ``level_difference`` (under gravity [m]).

    ``limit``: the level difference one shim takes up (``[criteria] max_level_difference``) [m];
    ``lower``: their :func:`static_lower`, when the caller has it.
    """
    q = solve_spd(static_lower(tables.blocks, digits, n) if lower is None else lower, tables.loads)  # (6, cases, n)
    cases = q.shape[1]
    load_use, defl_use, worst_load, worst_defl = (np.full(n, -np.inf) for _ in range(4))
    least, travel_use = np.full(n, np.inf), np.full(n, -np.inf)
    groups = _groups(tables, digits)
    total, high, low, upright = _upright(q[:, 0, :], groups, n)
    # The cases in batches side by side (one product and one pass per group and batch), the batch's columns
    # bounded so that memory does not grow with the number of load cases.
    batch = max(1, CASE_COLUMNS // max(n, 1))
    for a in range(0, cases, batch):
        b = min(cases, a + batch)
        every = q[:, a:b, :].reshape(6, (b - a) * n)
        steady = tables.steady[a:b]
        for (rows, compression, rated, peak, maxd, clearance, pulled, option), own_up in zip(groups, upright):
            # One type per group: each figure is one number per candidate, and k > 0 keeps the order of
            # the mounts' compressions, so the group's largest load is k × its largest compression.
            k, dm = np.take(compression, option), np.take(maxd, option)
            m = rows.shape[2]
            # (4·mounts, cases·n): x, y, compression, downward, mount by mount, case by case.
            moved = _moved(every, rows, option if np.ndim(option) == 0 else np.tile(option, b - a))
            along = moved[2 * m : 3 * m]
            by_case = along.max(axis=0).reshape(b - a, n)
            worst_load = np.maximum(worst_load, k * by_case.max(axis=0))
            # Static cases against rated_load, peak cases against the peak limit (M101, M105).
            if steady.any():
                load_use = np.maximum(load_use, np.take(compression / rated, option) * by_case[steady].max(axis=0))
            if not steady.all():
                load_use = np.maximum(load_use, np.take(compression / peak, option) * by_case[~steady].max(axis=0))
            if not pulled.all():  # M104 for the mounts that may not be pulled
                least = np.minimum(least, k * along[~pulled].min(axis=0).reshape(b - a, n).min(axis=0))
            if np.isfinite(clearance).any():  # M106: the travel from upright along each own axis
                own = moved[: 3 * m].reshape(3, m, b - a, n)
                travel = np.abs(own - own_up.reshape(3, m, 1, n)).max(axis=(0, 2))  # (m, n)
                travel_use = np.maximum(travel_use, (travel / clearance[:, None]).max(axis=0))
            if steady.any():
                square = moved[:m] ** 2 + moved[m : 2 * m] ** 2 + along * along
                length = np.sqrt(square.max(axis=0).reshape(b - a, n)[steady].max(axis=0))
                worst_defl = np.maximum(worst_defl, length)
                defl_use = np.maximum(defl_use, length / dm)
    mean = total / tables.mounts
    level = high - low
    margin = np.minimum(
        np.minimum(np.minimum(1.0 - load_use, 1.0 - defl_use), 1.0 - travel_use),
        np.minimum(
            criteria.normalised_margin("static", level, limit),
            criteria.compression_margin(least, mean),
        ),
    )
    return {
        "static_margin": np.nan_to_num(margin, nan=-np.inf),
        "max_load": worst_load,
        "max_deflection": worst_defl,
        "level_difference": level,
    }


def _groups(tables: StaticTables, digits: Sequence[Any]) -> list[tuple[Any, ...]]:
    """Per group: its rows, compression, rated, peak, maxd, clearance, pulled tables and its options."""
    t = tables
    return list(zip(t.rows, t.compression, t.rated, t.peak, t.maxd, t.clearance, t.pulled, digits))


def _upright(
    q: np.ndarray, groups: Sequence[Any], n: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[np.ndarray]]:
    """Gravity, the first case, alone: Σ compression (for the mean share), the highest and lowest mount level,
    and per group the mounts' deflections in their own axes (the upright position the travel is from)."""
    total, high, low = np.zeros(n), np.full(n, -np.inf), np.full(n, np.inf)
    upright = []
    for rows, compression, *_, option in groups:
        moved = _moved(q, rows, option)
        m = rows.shape[2]
        total += np.take(compression, option) * moved[2 * m : 3 * m].sum(axis=0)
        down = moved[3 * m :]
        high, low = np.maximum(high, down.max(axis=0)), np.minimum(low, down.min(axis=0))
        upright.append(moved[: 3 * m])
    return total, high, low, upright


#: Candidate × load-case columns the statics work on at once (each column some 4 × mounts floats).
CASE_COLUMNS = 65_536


def _moved(q: np.ndarray, rows: np.ndarray, option: Any) -> np.ndarray:
    """Every mount's deflections (4·mounts, n) from q (6, n), by the rows (position options, 4, mounts, 6)
    of each column's position option (``option`` modulo their number: type-major options)."""
    positions = rows.shape[0]
    flat = rows.reshape(positions, -1, 6)
    if positions == 1 or np.ndim(option) == 0:
        return flat[int(option) % positions if np.ndim(option) == 0 else 0] @ q
    where = np.asarray(option) % positions
    out = np.empty((flat.shape[1], q.shape[1]))
    for p in range(positions):
        mine = where == p
        if mine.any():
            out[:, mine] = flat[p] @ q[:, mine]
    return out
