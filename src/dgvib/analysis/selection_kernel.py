"""The vectorised search kernel of `dgvib select`: every candidate design's metrics as numpy arrays.

A candidate costs a few sums, the 3-DOF frequencies, the forced response and
the static equilibrium, evaluated over chunks of candidates (:func:`evaluate`)
from per-group tables built once (:class:`Space`). :func:`evaluate_one` is the
same computation for one design with the single-design functions (eigh, solve);
a test holds the two to 1e-12. No I/O here.

For a machine analysed in space (every mount gives ``y``) the margin includes the six
rigid-body modes of the spatial model (S301–S306, I201–I206), and the statics are those in
space (M101–M104), both of :mod:`dgvib.analysis.selection_spatial`; the frequencies and the
forced response of the vertical plane are those of the mounts' vertical stiffness (their
inclination included), as `dgvib check`'s vertical-plane model takes it. The statics and the
six modes are solved lazily, only where they can change what a scan keeps (:func:`evaluate`'s
``bound``): for a candidate that already fails a check they can only add to a violation that
already rules it out.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from dgvib.analysis import selection_spatial
from dgvib.io.catalogue import CatalogueMount
from dgvib.io.machine import Machine
from dgvib.model.mounted import BendingMode
from dgvib.physics import criteria, modal, reduced, response, static

Objective = Literal["force", "margin", "cost"]


OBJECTIVES: tuple[Objective, ...] = ("force", "margin", "cost")


#: Candidates per vectorised chunk: large enough to amortise numpy's per-call
#: overhead, small enough for the temporaries to stay in cache (~20 MB).
CHUNK = 16384


@dataclass(frozen=True)
class Group:
    """Mount entries that get one type, with the choices for them."""

    name: str
    entries: tuple[int, ...]
    types: tuple[CatalogueMount, ...]
    x_options: tuple[tuple[float, ...], ...]
    #: Multipliers of each type's dynamic stiffness at each entry, (types, entries): an end of the stiffness
    #: tolerance (:attr:`Space.spread`); None: the types' own stiffness.
    multipliers: np.ndarray | None = field(default=None, repr=False, compare=False)

    @property
    def options(self) -> int:
        """Number of (type, position option) choices."""
        return len(self.types) * len(self.x_options)

    def choice(self, option: int) -> tuple[CatalogueMount, tuple[float, ...], int]:
        """Type, positions and position-option index of option ``option``."""
        t, k = divmod(option, len(self.x_options))
        return self.types[t], self.x_options[k], k


@dataclass(frozen=True)
class Space:
    """A design space, with the per-option tables the vectorised evaluation gathers from."""

    machine: Machine
    groups: tuple[Group, ...]
    mode: BendingMode
    counts: np.ndarray
    excitation_hz: np.ndarray
    force: float
    omega: float
    g_xf: float
    x_f: float
    tables: tuple[dict[str, np.ndarray], ...] = field(repr=False)
    #: The spatial model's tables (six rigid-body modes, statics), for a machine analysed in space (else None).
    spatial: selection_spatial.SpatialTables | None = field(default=None, repr=False)
    #: With stiffness tolerances: the same space with every type's dynamic stiffness at the low and at the high
    #: end of its group's tolerance (all soft, all stiff), whose frequencies bound every candidate's (Weyl's
    #: monotonicity, :mod:`dgvib.analysis.tolerance`); the frequency margins are judged over that range.
    spread: tuple[Space, Space] | None = field(default=None, repr=False)

    @property
    def shape(self) -> tuple[int, ...]:
        """Options per group (the mixed radix of candidate indices)."""
        return tuple(g.options for g in self.groups)

    @property
    def size(self) -> int:
        """Number of candidate designs."""
        return math.prod(self.shape)

    def options(self, index: int) -> tuple[int, ...]:
        """Option of each group for candidate ``index``."""
        return tuple(int(v) for v in np.unravel_index(index, self.shape))


def table(
    group: Group, mode: BendingMode, x_c: float, counts: np.ndarray, inclination: np.ndarray | None = None
) -> dict[str, Any]:
    """Per-option values of one group, option = type × position option (type-major).

    The mount sums of eq. (21), (25) and of the static equilibrium are linear in
    the stiffness, and one group has one type: so a group's share of every sum
    is its type's stiffness times a position-only sum, tabulated here once.

    ``inclination`` [rad], per ``[[mounts]]`` entry (a spatial machine): the vertical
    stiffness of an inclined mount is k cos²θ + k_lat sin²θ (``Mount.vertical_stiffness``),
    so each dynamic sum is k times its cos²θ-weighted position sum plus k_lat times the
    sin²θ-weighted one. (The static sums are the vertical plane's, for a machine analysed in it:
    a spatial one's statics are :func:`selection_spatial.static_metrics`.)
    """
    types = group.types
    xo = np.array(group.x_options, dtype=float) - x_c  # (X, entries), from the centre of mass
    go = mode.at((xo + x_c).ravel()).reshape(xo.shape)
    n = counts[list(group.entries)]
    theta = np.zeros(n.size) if inclination is None else inclination[list(group.entries)]
    # Weights of the compression (k) and lateral (k_lat) stiffness in each entry's vertical one.
    parts = [(np.cos(theta) ** 2, np.array([t.stiffness for t in types]))]
    if np.any(theta != 0.0):
        parts.append((np.sin(theta) ** 2, np.array([float(t.stiffness_lateral or 0.0) for t in types])))
    eta = np.array([t.loss_factor for t in types])
    cs = np.array([t.static for t in types])
    table: dict[str, Any] = {}
    for w, c in parts:
        nw = n * w
        if group.multipliers is not None:  # an end of the tolerance: each entry's own multiplier of each type
            _accumulate_per_entry(table, group.multipliers, c, eta, nw, xo, go)
            continue
        geometry = {
            "C0": np.full(len(xo), nw.sum()),
            "Cx": xo @ nw,
            "K": (xo * xo) @ nw,
            "Cg2": (go * go) @ nw,
            "C2": go @ nw,
            "C3": (go * xo) @ nw,
        }
        for key, values in geometry.items():
            _accumulate(table, key, np.outer(c, values).ravel())
            # Complex stiffness C(1 + iη): its sums feed eq. (26) directly.
            _accumulate(table, "z" + key, np.outer(c * (1.0 + 1j * eta), values).ravel())
    for key, values in {"C0": np.full(len(xo), n.sum()), "Cx": xo @ n, "K": (xo * xo) @ n}.items():
        table["s" + key] = np.outer(cs, values).ravel()
    ones = np.ones(len(xo))
    # |C(1 + iη)| of one mount of each entry, as a sum over the stiffness parts: per option, the
    # weight of each part and, per entry, its count times that part's share.
    table["weights"] = tuple(np.outer(c * np.sqrt(1.0 + eta * eta), ones).ravel() for _, c in parts)
    table["counts"] = tuple(n * w for w, _ in parts)
    table.update(
        cs=np.outer(cs, ones).ravel(),
        load_ratio=np.outer(cs / np.array([t.rated_load for t in types]), ones).ravel(),
        maxd=np.outer(np.array([t.max_deflection for t in types]), ones).ravel(),
        cost=np.outer(np.array([t.cost if t.cost is not None else np.nan for t in types]) * n.sum(), ones).ravel(),
        x_low=np.tile(xo.min(axis=1), len(types)),
        x_high=np.tile(xo.max(axis=1), len(types)),
    )
    # Per position option, for the per-mount forces: x, g and counts of the entries,
    # and the rows (g, 1, x) that turn (A_φ, A_y, A_α) into deflections.
    table["x"], table["g"], table["count"] = xo, go, n
    table["basis"] = np.stack([go, np.ones_like(go), xo], axis=1)
    return table


def _accumulate_per_entry(
    table: dict[str, Any],
    multipliers: np.ndarray,
    c: np.ndarray,
    eta: np.ndarray,
    nw: np.ndarray,
    xo: np.ndarray,
    go: np.ndarray,
) -> None:
    """:func:`table`'s dynamic sums where each entry has its own multiplier of each type's stiffness
    (``multipliers`` (types, entries)): Σ_e m_te·n_e·w_e·(1, x, x², g², g, g·x)_e, times the type's c."""
    summands = {
        "C0": np.broadcast_to(nw, xo.shape),
        "Cx": xo * nw,
        "K": xo * xo * nw,
        "Cg2": go * go * nw,
        "C2": go * nw,
        "C3": go * xo * nw,
    }
    for key, per_entry in summands.items():
        sums = multipliers @ per_entry.T  # (types, position options)
        _accumulate(table, key, (c[:, None] * sums).ravel())
        _accumulate(table, "z" + key, ((c * (1.0 + 1j * eta))[:, None] * sums).ravel())


def _accumulate(table: dict[str, Any], key: str, values: np.ndarray) -> None:
    table[key] = table[key] + values if key in table else values


#: Names of the per-candidate metrics of :func:`evaluate` and :func:`evaluate_one`.
METRICS = (
    "mounted_bending",
    "rigid_1",
    "rigid_2",
    "coupled_1",
    "coupled_2",
    "coupled_3",
    "margin",
    "static_margin",
    "mount_force_sum",
    "max_load",
    "max_deflection",
    "level_difference",
    "cost",
)


#: The metrics a spatial space adds (:func:`evaluate`).
SPATIAL_METRICS = ("rigid_body_margin",)


_SUMS = ("C0", "Cx", "K", "Cg2", "C2", "C3", "zC0", "zCx", "zK", "zCg2", "zC2", "zC3", "sC0", "sCx", "sK", "cost")


def evaluate(space: Space, indices: np.ndarray, bound: float = math.inf) -> dict[str, np.ndarray]:
    """Metrics of many candidates at once (vectorised over ``indices``).

    Frequencies in Hz; ``margin``: the smallest normalised frequency margin
    (|f − f_e|/f_e / separation − 1, and isolation ratio / required − 1; ≥ 0
    passes); ``static_margin`` likewise for load, deflection and level
    difference; ``mount_force_sum``: Σ count·|F| over every physical mount
    [N, 0-peak]; ``max_load`` [N], ``max_deflection`` [m], ``level_difference``
    [m] of the static equilibrium; ``cost`` (NaN when a type has none).

    A spatial space adds ``rigid_body_margin``, the smallest normalised margin of the six
    rigid-body modes (S301–S306, I201–I206), and ``margin`` includes it; the static results are
    those in space (M101–M104). Both are solved lazily, only where they can change what a scan
    keeps: the statics for the candidates whose violation of the frequency checks of the vertical
    plane is at most ``bound`` (default ∞: all of them), the six modes for those whose
    :func:`violation` with the statics is. Elsewhere ``static_margin`` is −∞ (the static results
    NaN), ``rigid_body_margin`` NaN and ``margin`` the vertical plane's, an upper bound: their
    violation is more than ``bound`` either way. :func:`scan` passes 0 once a feasible design is
    found (only candidates feasible so far can be), else the violation of the ``top``-th closest
    candidate so far (:meth:`Scan.bound`).
    """
    idx = np.asarray(indices, dtype=np.int64)
    # In a contiguous chunk the slow groups keep one option: use it as a
    # scalar, so their gathers become broadcasts.
    digits: list[Any] = [
        int(d[0]) if d.size and d[0] == d[-1] and np.all(d == d[0]) else d for d in np.unravel_index(idx, space.shape)
    ]
    sums = {key: np.zeros(idx.size, dtype=complex if key[0] == "z" else float) for key in _SUMS}
    for table, option in zip(space.tables, digits):
        for key in _SUMS:
            sums[key] += np.take(table[key], option)
    return _evaluate(space, digits, sums, idx.size, bound)


def evaluate_block(space: Space, block: Block, slow: int, bound: float = math.inf) -> dict[str, np.ndarray]:
    """:func:`evaluate` of the ``block.size`` consecutive candidates from ``slow · block.size``.

    The fastest-varying groups run through all their combinations, whose share
    of every sum is precomputed in ``block``; the other groups are fixed.
    """
    fixed = np.unravel_index(slow, space.shape[: block.first]) if block.first else ()
    digits: list[Any] = [int(d) for d in fixed] + list(block.options)
    sums = {}
    for key in _SUMS:
        total = block.sums[key]
        extra = sum(table[key][int(d)] for table, d in zip(space.tables, fixed))
        sums[key] = total + extra if extra else total  # read-only below
    rb = space.spatial
    if rb is not None:  # the spatial model's stiffness sums, likewise
        head = [int(d) for d in fixed]
        sums["rigid_lower"] = block.sums["rigid_lower"] + selection_spatial.rigid_lower(rb.blocks, head, 1)
        sums["static_lower"] = block.sums["static_lower"] + selection_spatial.static_lower(rb.static.blocks, head, 1)
    return _evaluate(space, digits, sums, block.size, bound)


@dataclass(frozen=True)
class Block:
    """All combinations of the fastest-varying groups, precomputed for :func:`evaluate_block`."""

    first: int
    size: int
    options: tuple[np.ndarray, ...]
    sums: dict[str, np.ndarray]


def block_of(space: Space, smallest: int = 4096, largest: int = 4 * CHUNK) -> Block | None:
    """The block of fastest groups with ``smallest <= size <= largest`` candidates, if there is one."""
    shape = space.shape
    for first in range(len(shape)):
        size = math.prod(shape[first:])
        if size <= largest:
            if size < smallest:
                return None
            options = tuple(np.unravel_index(np.arange(size), shape[first:]))
            sums = {key: np.zeros(size, dtype=complex if key[0] == "z" else float) for key in _SUMS}
            for table, option in zip(space.tables[first:], options):
                for key in _SUMS:
                    sums[key] += table[key][option]
            rb = space.spatial
            if rb is not None:  # a spatial space: its stiffness sums, of these groups alone
                sums["rigid_lower"] = selection_spatial.rigid_lower(rb.blocks[first:], options, size)
                sums["static_lower"] = selection_spatial.static_lower(rb.static.blocks[first:], options, size)
            return Block(first, size, options, sums)
    return None


def _evaluate(
    space: Space, digits: list[Any], sums: dict[str, np.ndarray], n: int, bound: float
) -> dict[str, np.ndarray]:
    """The metrics of :func:`evaluate` from each group's options and the mount sums."""
    mode = space.mode
    c0, cx, k, c2, c3 = sums["C0"], sums["Cx"], sums["K"], sums["C2"], sums["C3"]
    c1 = mode.C + sums["Cg2"]
    p = modal.mounted_bending_frequency(c1, mode.M)
    pt1, pt2 = modal.rigid_body_frequencies(mode.m, mode.J, c0, cx, k)
    coupled = modal.coupled_frequencies((c1, c2, c3, c0, cx, k), (mode.M, mode.m, mode.J))
    # Solved while the sums are fresh in cache (it reads them all again).
    amp = _forced_response(space, sums)
    out = _frequency_margins(space, p, pt1, pt2, coupled)
    if space.spread is not None:  # judged over the tolerance: all soft and all stiff bound each frequency
        soft, stiff = (plane_hz(s, digits) for s in space.spread)
        out["margin"] = np.nan_to_num(interval_margin(space, soft, stiff, isolation=(1, 2)), nan=-np.inf)
    # The search ranks by Σ|F| alone; the reported designs get both hull forces from `dgvib check`.
    out.update(mount_force_sum=_mount_force_sum(space, digits, amp, n), cost=sums["cost"])
    if space.spatial is None:
        out.update(_static_metrics(space, digits, sums, n))
    else:  # the statics in space, as `dgvib check` judges a spatial machine's, then the six modes
        _add_statics(space, digits, out, bound, sums.get("static_lower"))
        _add_rigid_body(space, digits, out, bound, sums.get("rigid_lower"))
    return out


def _add_statics(
    space: Space, digits: list[Any], out: dict[str, np.ndarray], bound: float, lower: np.ndarray | None
) -> None:
    """The statics in space where the violation of the frequency checks alone is at most ``bound``; elsewhere
    ``static_margin`` −∞ and the static results NaN, not solved (``lower``: the candidates'
    :func:`selection_spatial.static_lower`, when the caller has it)."""
    assert space.spatial is not None
    tables, limit = space.spatial.static, space.machine.criteria.max_level_difference
    n = out["margin"].size
    need = np.maximum(0.0, -out["margin"]) <= bound
    if need.all():
        out.update(selection_spatial.static_metrics(tables, digits, n, limit, lower))
        return
    found = {name: np.full(n, np.nan) for name in ("max_load", "max_deflection", "level_difference")}
    found["static_margin"] = np.full(n, -np.inf)
    where = np.flatnonzero(need)
    if where.size:
        part = [d if np.ndim(d) == 0 else d[where] for d in digits]
        solved = selection_spatial.static_metrics(
            tables, part, where.size, limit, None if lower is None else lower[:, where]
        )
        for name, values in solved.items():
            found[name][where] = values
    out.update(found)


def _add_rigid_body(
    space: Space, digits: list[Any], out: dict[str, np.ndarray], bound: float, lower: np.ndarray | None
) -> None:
    """``rigid_body_margin`` where the violation without it is at most ``bound``, and ``margin`` with it
    (``lower``: the candidates' :func:`selection_spatial.rigid_lower`, when the caller has it)."""
    assert space.spatial is not None
    n = out["margin"].size
    need = violation(out) <= bound
    rb = np.full(n, np.nan)
    if need.all():
        rb = rigid_body_margin(space, digits, lower)
        out["margin"] = np.minimum(out["margin"], rb)
    elif need.any():
        where = np.flatnonzero(need)
        part = [d if np.ndim(d) == 0 else d[where] for d in digits]
        rb[where] = rigid_body_margin(space, part, None if lower is None else lower[where])
        out["margin"][where] = np.minimum(out["margin"][where], rb[where])
    out["rigid_body_margin"] = rb


def rigid_body_hz(space: Space, digits: Sequence[Any], lower: np.ndarray | None = None) -> np.ndarray:
    """The six rigid-body frequencies [Hz] (n, 6) of the candidates with options ``digits`` (one array,
    or one int, per group: ``np.unravel_index(indices, space.shape)``) of a spatial space."""
    assert space.spatial is not None, "a machine analysed in the vertical plane has no six rigid-body modes"
    return selection_spatial.rigid_body_frequencies(space.spatial, digits, lower)


def rigid_body_margin(space: Space, digits: Sequence[Any], lower: np.ndarray | None = None) -> np.ndarray:
    """The smallest normalised margin of S301–S306 and I201–I206 of those candidates (≥ 0 passes); over the
    stiffness tolerance where the space has one (:attr:`Space.spread`)."""
    if space.spread is None:
        return selection_spatial.rigid_body_margin(
            rigid_body_hz(space, digits, lower), space.excitation_hz, space.machine.criteria
        )
    soft, stiff = (rigid_body_hz(s, digits) for s in space.spread)
    return _rigid_over_tolerance(space, soft, stiff)


def _rigid_over_tolerance(space: Space, soft: np.ndarray, stiff: np.ndarray) -> np.ndarray:
    """:func:`selection_spatial.rigid_body_margin` over each mode's range [all soft, all stiff] (n, 6) [Hz]; −∞
    where all soft leaves a mode below :data:`dgvib.model.mounted.MIN_RIGID_HZ` (`dgvib check` refuses it)."""
    margin = np.nan_to_num(interval_margin(space, soft, stiff, isolation=tuple(range(6))), nan=-np.inf)
    margin[soft.min(axis=1) < selection_spatial.MIN_RIGID_HZ] = -np.inf
    return margin


def plane_hz(space: Space, digits: Sequence[Any]) -> np.ndarray:
    """The six frequencies of :data:`METRICS` [Hz] (n, 6) of the candidates with options ``digits``: the
    mounted bending p, the partial systems p_T1, p_T2 and the three coupled modes."""
    n = max((np.size(d) for d in digits if np.ndim(d)), default=1)
    sums = {key: np.zeros(n) for key in ("C0", "Cx", "K", "Cg2", "C2", "C3")}
    for table, option in zip(space.tables, digits):
        for key in sums:
            sums[key] += np.take(table[key], option)
    mode = space.mode
    c1 = mode.C + sums["Cg2"]
    p = modal.mounted_bending_frequency(c1, mode.M)
    pt1, pt2 = modal.rigid_body_frequencies(mode.m, mode.J, sums["C0"], sums["Cx"], sums["K"])
    coupled = modal.coupled_frequencies(
        (c1, sums["C2"], sums["C3"], sums["C0"], sums["Cx"], sums["K"]), (mode.M, mode.m, mode.J)
    )
    return np.column_stack([p, pt1, pt2, coupled]) / (2.0 * np.pi)


def interval_margin(space: Space, low: np.ndarray, high: np.ndarray, isolation: tuple[int, ...]) -> np.ndarray:
    """The smallest normalised margin (≥ 0 passes) of frequencies that may lie anywhere in [low, high] (n, m)
    [Hz], as `dgvib check` judges a tolerance: a separation check at the end nearer each excitation, margin 0
    when the range holds it; the isolation of columns ``isolation`` at the highest frequency."""
    crit = space.machine.criteria
    signed = criteria.separation_margin_over(low[:, :, None], high[:, :, None], space.excitation_hz[None, None, :])
    sep = criteria.normalised_margin("separation", signed, crit.separation).min(axis=(1, 2))
    with np.errstate(divide="ignore"):
        ratio = criteria.isolation_ratio(space.excitation_hz[0], high[:, list(isolation)])
    iso = criteria.normalised_margin("isolation", ratio, crit.isolation_ratio).min(axis=1)
    return np.asarray(np.minimum(sep, iso), dtype=float)


def _forced_response(space: Space, sums: dict[str, np.ndarray]) -> np.ndarray:
    """(A_φ, A_y, A_α) of every candidate under the rotor unbalance, eq. (26), complex 0-peak; shape (n, 3)."""
    mode = space.mode
    w2 = space.omega**2
    f0 = space.force
    # Imaginary parts of the sums come from the mounts' loss factors, C(1 + iη).
    return response.solve_symmetric_3x3(
        sums["zCg2"] + (mode.C * (1.0 + 1j * space.machine.frame.loss_factor) - w2 * mode.M),
        sums["zC0"] - w2 * mode.m,
        sums["zK"] - w2 * mode.J,
        sums["zC2"],
        sums["zC3"],
        sums["zCx"],
        np.array([f0 * space.g_xf, f0, f0 * space.x_f]),
    )


def _mount_force_sum(space: Space, digits: list[Any], amp: np.ndarray, n: int) -> np.ndarray:
    """Σ count·|C(1 + iη)·y| over every physical mount of every candidate. [N, 0-peak]"""
    amp_re, amp_im = np.ascontiguousarray(amp.real), np.ascontiguousarray(amp.imag)
    total = np.zeros(n)
    for table, option in zip(space.tables, digits):
        # Deflection y = g·A_φ + A_y + x·A_α at the group's mounts, eq. (2).
        positions = table["x"].shape[0]
        if positions == 1 or np.ndim(option) == 0:
            k_opt = int(option) % positions if np.ndim(option) == 0 else 0
            basis = table["basis"][k_opt]  # (3, entries): rows g, 1, x
            re, im = amp_re @ basis, amp_im @ basis
        else:
            k_opt = option % positions
            xg, gg = table["x"][k_opt], table["g"][k_opt]
            re = amp_re[:, 0:1] * gg + amp_re[:, 1:2] + amp_re[:, 2:3] * xg
            im = amp_im[:, 0:1] * gg + amp_im[:, 1:2] + amp_im[:, 2:3] * xg
        size = np.sqrt(re * re + im * im)
        for weight, count in zip(table["weights"], table["counts"]):
            total += np.take(weight, option) * (size @ count)
    return total


def _static_metrics(space: Space, digits: list[Any], sums: dict[str, np.ndarray], n: int) -> dict[str, np.ndarray]:
    """Static margin, largest load [N] and deflection [m], level difference [m] of every candidate."""
    # The deflection y + x·α of a rigid body is largest at one end of each group.
    ys, alpha = _static(space.mode.m, sums)
    worst_load, worst_defl, load_use, defl_use = (np.full(n, -np.inf) for _ in range(4))
    x_low, x_high = np.full(n, np.inf), np.full(n, -np.inf)
    for table, option in zip(space.tables, digits):
        lo, hi = np.take(table["x_low"], option), np.take(table["x_high"], option)
        dmax = ys + np.where(alpha > 0, alpha * hi, alpha * lo)
        load_use = np.maximum(load_use, np.take(table["load_ratio"], option) * dmax)
        defl_use = np.maximum(defl_use, dmax / np.take(table["maxd"], option))
        worst_load = np.maximum(worst_load, np.take(table["cs"], option) * dmax)
        worst_defl = np.maximum(worst_defl, dmax)
        x_low, x_high = np.minimum(x_low, lo), np.maximum(x_high, hi)
    level = np.abs(alpha) * (x_high - x_low)
    limit = space.machine.criteria.max_level_difference
    static_margin = np.minimum(np.minimum(1.0 - load_use, 1.0 - defl_use), 1.0 - level / limit)
    return {
        "static_margin": np.nan_to_num(static_margin, nan=-np.inf),
        "max_load": worst_load,
        "max_deflection": worst_defl,
        "level_difference": level,
    }


def _static(mass: float, sums: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Sag and tilt from the static sums (the 2×2 system of :func:`static.equilibrium`)."""
    s0, sx, sk = sums["sC0"], sums["sCx"], sums["sK"]
    weight = mass * static.GRAVITY
    det = s0 * sk - sx * sx
    return weight * sk / det, -weight * sx / det


def _frequency_margins(
    space: Space, p: np.ndarray, pt1: np.ndarray, pt2: np.ndarray, coupled: np.ndarray
) -> dict[str, np.ndarray]:
    """Frequencies [Hz] and the smallest normalised margin of the separation and isolation checks."""
    crit = space.machine.criteria
    two_pi = 2.0 * np.pi
    freqs = [
        p / two_pi,
        pt1 / two_pi,
        pt2 / two_pi,
        coupled[:, 0] / two_pi,
        coupled[:, 1] / two_pi,
        coupled[:, 2] / two_pi,
    ]
    fe = space.excitation_hz[:, None]
    inv = 1.0 / fe
    scratch = np.empty((fe.shape[0], p.size))
    margin = np.full(p.shape, np.inf)
    for f in freqs:
        # min over excitations of |f − f_e| / f_e, in place: this runs for every candidate.
        np.subtract(f, fe, out=scratch)
        np.abs(scratch, out=scratch)
        scratch *= inv
        np.minimum(margin, scratch.min(axis=0), out=margin)
    margin = criteria.normalised_margin("separation", margin, crit.separation)
    fr = space.excitation_hz[0]
    for f in freqs[1:3]:
        margin = np.minimum(
            margin, criteria.normalised_margin("isolation", criteria.isolation_ratio(fr, f), crit.isolation_ratio)
        )
    out = dict(zip(METRICS[:6], freqs))
    out["margin"] = np.nan_to_num(margin, nan=-np.inf)
    return out


def _judge(
    space: Space,
    freqs: np.ndarray,
    mount_force_sum: np.ndarray,
    load: np.ndarray,
    defl: np.ndarray,
    level: np.ndarray,
    e: dict[str, np.ndarray],
) -> dict[str, np.ndarray]:
    """Margins of frequencies (n, 6) [Hz] and static results (n, entries) against the criteria."""
    crit = space.machine.criteria
    fe = space.excitation_hz
    sep = criteria.normalised_margin(
        "separation", criteria.separation_margin(freqs[:, :, None], fe[None, None, :]), crit.separation
    )
    iso = criteria.normalised_margin("isolation", criteria.isolation_ratio(fe[0], freqs[:, 1:3]), crit.isolation_ratio)
    margin = np.minimum(sep.min(axis=(1, 2)), iso.min(axis=1))
    static_margin = np.minimum(
        np.minimum(
            criteria.normalised_margin("static", load, e["rated"]).min(axis=1),
            criteria.normalised_margin("static", defl, e["maxd"]).min(axis=1),
        ),
        criteria.normalised_margin("static", level, crit.max_level_difference),
    )
    out = {name: freqs[:, j] for j, name in enumerate(METRICS[:6])}
    out.update(
        margin=np.nan_to_num(margin, nan=-np.inf),
        static_margin=np.nan_to_num(static_margin, nan=-np.inf),
        mount_force_sum=mount_force_sum,
        max_load=load.max(axis=1),
        max_deflection=defl.max(axis=1),
        level_difference=level,
        cost=e["cost"],
    )
    return out


def evaluate_one(space: Space, options: Sequence[int]) -> dict[str, float]:
    """The metrics of :func:`evaluate` for one design, with the single-design functions."""
    machine, mode = space.machine, space.mode
    entries = len(machine.mounts)
    c, eta, cs, rated, maxd, x = (np.empty(entries) for _ in range(6))
    cost = 0.0
    x_c = mode.model.centre_of_mass
    for group, option in zip(space.groups, options):
        mount_type, xs, _ = group.choice(int(option))
        t = int(option) // len(group.x_options)
        for j, (i, xi) in enumerate(zip(group.entries, xs)):
            c[i], eta[i], cs[i] = _vertical(machine.mounts[i], mount_type), mount_type.loss_factor, mount_type.static
            if group.multipliers is not None:  # an end of the stiffness tolerance
                c[i] *= group.multipliers[t, j]
            rated[i], maxd[i], x[i] = mount_type.rated_load, mount_type.max_deflection, xi - x_c
            cost += (mount_type.cost if mount_type.cost is not None else math.nan) * space.counts[i]
    g = mode.at(x + x_c)
    counts = space.counts
    c1 = mode.C + float(np.sum(c * counts * g * g))
    pt = modal.rigid_body_frequencies(mode.m, mode.J, *(float(np.sum(c * counts * x**j)) for j in (0, 1, 2)))
    psi = reduced.coordinates(g[:, None], x)
    mr = reduced.reduced_mass([mode.M], mode.m, mode.J)
    try:
        coupled, _ = reduced.natural_frequencies(reduced.reduced_stiffness([mode.C], psi, c * counts), mr)
    except np.linalg.LinAlgError:
        coupled = np.full(3, np.nan)
    frame_c = mode.C * (1.0 + 1j * machine.frame.loss_factor)
    kd = reduced.reduced_stiffness([frame_c], psi, response.complex_stiffness(c * counts, eta))
    q = reduced.force_load(space.force, reduced.coordinates([[space.g_xf]], [space.x_f])[0])
    amp = reduced.harmonic_amplitudes(kd, mr, [space.omega], q[None])[0]
    per_mount = counts * response.complex_stiffness(c, eta) * (psi @ amp)
    total = float(np.sum(np.abs(per_mount)))
    if not math.isfinite(total):
        total = math.inf
    ys, alpha = static.equilibrium(mode.m, cs * counts, x)
    defl = static.deflections(ys, alpha, x)
    load = static.loads(cs, defl)
    freqs = np.array([[float(modal.mounted_bending_frequency(c1, mode.M)), float(pt[0]), float(pt[1]), *coupled]]) / (
        2.0 * np.pi
    )
    e = {"rated": rated[None, :], "maxd": maxd[None, :], "cost": np.array([cost])}
    out = _judge(space, freqs, np.array([total]), load[None, :], defl[None, :], np.array([np.ptp(defl)]), e)
    one = {k: float(v[0]) for k, v in out.items()}
    if space.spread is not None:  # over the tolerance, each end by the same single-design path
        soft, stiff = (evaluate_one(s, options) for s in space.spread)
        ends = [np.array([[end[name] for name in METRICS[:6]]]) for end in (soft, stiff)]
        one["margin"] = float(np.nan_to_num(interval_margin(space, ends[0], ends[1], isolation=(1, 2)), nan=-np.inf)[0])
    if space.spatial is not None:  # the statics and the six rigid-body modes in space
        limit = machine.criteria.max_level_difference
        one.update(selection_spatial.static_one(machine, space.spatial, space.groups, options, limit))
        one["rigid_body_margin"] = _rigid_body_margin_one(space, options)
        one["margin"] = min(one["margin"], one["rigid_body_margin"])
    return one


def _rigid_body_margin_one(space: Space, options: Sequence[int]) -> float:
    """:func:`rigid_body_margin` of one design by the single-design path (over the tolerance where it has one)."""
    assert space.spatial is not None
    if space.spread is None:
        f = selection_spatial.rigid_body_frequencies_one(space.spatial, space.groups, options)
        return float(selection_spatial.rigid_body_margin(f[None, :], space.excitation_hz, space.machine.criteria)[0])
    soft, stiff = (
        selection_spatial.rigid_body_frequencies_one(s.spatial, s.groups, options)[None, :]
        for s in space.spread
        if s.spatial is not None
    )
    return float(_rigid_over_tolerance(space, soft, stiff)[0])


def _vertical(entry: Any, mount_type: CatalogueMount) -> float:
    """One mount's vertical stiffness with ``mount_type`` at ``entry`` (its inclination). [N/m]"""
    if not getattr(entry, "inclination", 0.0):
        return float(mount_type.stiffness)
    update = {"stiffness": mount_type.stiffness, "stiffness_lateral": mount_type.stiffness_lateral}
    return float(entry.model_copy(update=update).vertical_stiffness)


def objective_key(metrics: dict[str, np.ndarray], objective: Objective) -> np.ndarray:
    """Sort key, smaller is better: the sum of mount forces, minus the margin, or cost (then force)."""
    if objective == "force":
        return metrics["mount_force_sum"]
    if objective == "margin":
        return -metrics["margin"]
    return np.where(np.isnan(metrics["cost"]), np.inf, metrics["cost"]) + 1e-12 * metrics["mount_force_sum"]


def violation(metrics: dict[str, np.ndarray]) -> np.ndarray:
    """How far a candidate is from feasible (0 when feasible): the worst shortfall of any margin."""
    return np.maximum(0.0, -np.minimum(metrics["margin"], metrics["static_margin"]))


@dataclass
class Scan:
    """What a search found: counts, the best feasible candidates, the closest infeasible, the Pareto front."""

    evaluated: int = 0
    feasible: int = 0
    best: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=np.int64))
    best_key: np.ndarray = field(default_factory=lambda: np.empty(0))
    closest: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=np.int64))
    closest_key: np.ndarray = field(default_factory=lambda: np.empty(0))
    front: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=np.int64))
    front_margin: np.ndarray = field(default_factory=lambda: np.empty(0))
    front_force: np.ndarray = field(default_factory=lambda: np.empty(0))
    interrupted: bool = False

    def add(self, indices: np.ndarray, metrics: dict[str, np.ndarray], objective: Objective, top: int) -> None:
        """Fold one evaluated chunk into the running results (bounded memory)."""
        ok = (metrics["margin"] >= 0) & (metrics["static_margin"] >= 0) & np.isfinite(metrics["mount_force_sum"])
        self.evaluated += indices.size
        self.feasible += int(ok.sum())
        if ok.any():
            self.best, self.best_key = _keep(
                np.concatenate([self.best, indices[ok]]),
                np.concatenate([self.best_key, objective_key(metrics, objective)[ok]]),
                top,
            )
            self._front(indices[ok], metrics["margin"][ok], metrics["mount_force_sum"][ok])
        if self.feasible == 0:
            self.closest, self.closest_key = _keep(
                np.concatenate([self.closest, indices]), np.concatenate([self.closest_key, violation(metrics)]), top
            )

    def bound(self, top: int) -> float:
        """The largest violation a candidate may have and still change this scan (:func:`evaluate`'s
        ``bound``): 0 once a design is feasible (only feasible ones count then), else that of the
        ``top``-th closest so far (∞ until there are ``top`` of them)."""
        if self.feasible:
            return 0.0
        if 0 < top <= self.closest_key.size:
            return float(self.closest_key[top - 1])
        return math.inf

    def _front(self, idx: np.ndarray, margin: np.ndarray, force: np.ndarray) -> None:
        idx = np.concatenate([self.front, idx])
        margin = np.concatenate([self.front_margin, margin])
        force = np.concatenate([self.front_force, force])
        keep = pareto(margin, force)
        self.front, self.front_margin, self.front_force = idx[keep], margin[keep], force[keep]

    def merge(self, other: Scan, objective: Objective, top: int) -> None:
        """Combine the scan of another part of the space."""
        self.evaluated += other.evaluated
        self.feasible += other.feasible
        self.best, self.best_key = _keep(
            np.concatenate([self.best, other.best]), np.concatenate([self.best_key, other.best_key]), top
        )
        self.closest, self.closest_key = _keep(
            np.concatenate([self.closest, other.closest]), np.concatenate([self.closest_key, other.closest_key]), top
        )
        if self.feasible:
            self.closest, self.closest_key = self.closest[:0], self.closest_key[:0]
        self._front(other.front, other.front_margin, other.front_force)
        self.interrupted |= other.interrupted


def _keep(indices: np.ndarray, key: np.ndarray, top: int) -> tuple[np.ndarray, np.ndarray]:
    """The ``top`` smallest keys, ties broken by candidate index (deterministic)."""
    order = np.lexsort((indices, key))[:top]
    return indices[order], key[order]


def pareto(margin: np.ndarray, force: np.ndarray) -> np.ndarray:
    """Indices of the designs no other beats on both margin (higher) and sum of mount forces (lower).

    Exact duplicates do not dominate each other: all of them are kept.
    """
    if margin.size == 0:
        return np.empty(0, dtype=np.int64)
    pairs, inverse = np.unique(np.stack([force, -margin], axis=1), axis=0, return_inverse=True)
    # Sorted by force, then by margin (descending): a pair is on the front when
    # its margin beats every pair of lower force.
    m = -pairs[:, 1]
    prior = np.concatenate([[-np.inf], np.maximum.accumulate(m)[:-1]])
    on_front = m > prior
    return np.flatnonzero(on_front[inverse.ravel()])


def scan(
    space: Space,
    start: int,
    stop: int,
    objective: Objective,
    top: int,
    progress: Callable[[int], None] | None = None,
    chunk: int = CHUNK,
) -> Scan:
    """Evaluate candidates ``start`` ... ``stop − 1`` chunk by chunk; Ctrl-C keeps what was found."""
    result = Scan()
    block = block_of(space)
    try:
        lo = start
        while lo < stop:
            bound = result.bound(top)
            if block is not None and lo % block.size == 0 and lo + block.size <= stop:
                idx = np.arange(lo, lo + block.size, dtype=np.int64)
                with np.errstate(all="ignore"):
                    metrics = evaluate_block(space, block, lo // block.size, bound)
            else:
                # Up to the next block boundary (or a plain chunk without blocks).
                end = min(stop, lo + chunk) if block is None else min(stop, (lo // block.size + 1) * block.size)
                idx = np.arange(lo, end, dtype=np.int64)
                with np.errstate(all="ignore"):
                    metrics = evaluate(space, idx, bound)
            result.add(idx, metrics, objective, top)
            lo = int(idx[-1]) + 1
            if progress is not None:
                progress(idx.size)
    except KeyboardInterrupt:
        result.interrupted = True
    return result
