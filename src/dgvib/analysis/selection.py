"""`dgvib select`: choose mount types (and positions) from catalogues.

The design space is the product, over the mount groups, of (allowed types ×
position options). The frame's bending mode and its constants do not depend on
the mounts, so they are computed once (with FE nodes at every candidate
position); each candidate then costs a few sums, the 3-DOF frequencies, the
forced response and the static equilibrium, evaluated over chunks of
candidates by :mod:`dgvib.analysis.selection_kernel`. For a machine analysed in
space (every mount gives ``y``) the margins include the six rigid-body modes of the
spatial model and the statics are those in space (:mod:`dgvib.analysis.selection_spatial`),
and every type a group may get must give its lateral and longitudinal stiffness. The best designs
are finally re-analysed by
:func:`dgvib.analyse` on the filled-in machine file, so `dgvib check` on the
written file reproduces the reported numbers exactly.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from dgvib.analysis import selection_spatial
from dgvib.analysis.selection_kernel import (
    CHUNK,
    OBJECTIVES,
    Group,
    Objective,
    Scan,
    Space,
    scan,
    table,
)
from dgvib.errors import InputError
from dgvib.io.catalogue import CatalogueMount
from dgvib.io.machine import Machine, Mount
from dgvib.model import mounted
from dgvib.model.mounted import BendingMode, bending_mode, excitations
from dgvib.physics import response

__all__ = ["OBJECTIVES", "Design", "Objective", "Space", "analyse_design", "design_space", "search"]


def _entries_by_group(machine: Machine) -> dict[str, list[int]]:
    """``[[mounts]]`` indices of each group, in file order; an entry without a group is a group of its own."""
    order: dict[str, list[int]] = {}
    for i, m in enumerate(machine.mounts):
        order.setdefault(m.group if m.group is not None else f"{m.name} (mounts[{i}])", []).append(i)
    return order


def _group_types(
    machine: Machine, catalogue: dict[str, CatalogueMount], j: int | None, names: Sequence[str]
) -> tuple[CatalogueMount, ...]:
    """The catalogue types ``names`` allowed for ``[[select.group]]`` entry j (InputError for an unknown one)."""
    unknown = [(k, t) for k, t in enumerate(names) if t not in catalogue]
    if unknown:
        k, t = unknown[0]
        lines = machine.source.lines if machine.source else {}
        key: tuple[str | int, ...] = ("select", "group", int(j or 0), "types", k)
        import difflib

        # Case-insensitive: "ily-10-nr" is a slip of "ILY-10-NR".
        folded = {name.casefold(): name for name in catalogue}
        close = difflib.get_close_matches(t.casefold(), list(folded), n=1, cutoff=0.6)
        hint = f" (did you mean {folded[close[0]]!r}?)" if close else ""
        raise InputError(
            f"type {t!r} is in no catalogue given{hint}",
            file=machine.source.file if machine.source else None,
            key=f"select.group[{j}].types[{k}]",
            line=lines.get(key) or lines.get(key[:-1]),
            code="E003",
        )
    return tuple(catalogue[t] for t in names)


def _groups(machine: Machine, catalogue: dict[str, CatalogueMount]) -> list[Group]:
    """Each mount group with its allowed types and position options (default: every type, the entries' own x)."""
    chosen = {g.name: (j, g) for j, g in enumerate(machine.select.group)}
    groups = []
    for name, entries in _entries_by_group(machine).items():
        j, choice = chosen.get(name, (None, None))
        allowed = choice.types if choice is not None and choice.types is not None else None
        types = _group_types(machine, catalogue, j, allowed if allowed is not None else sorted(catalogue))
        own = (tuple(machine.mounts[i].x for i in entries),)
        x_options = tuple(tuple(o) for o in choice.x_options) if choice is not None and choice.x_options else own
        groups.append(Group(name, tuple(entries), types, x_options))
    return groups


def design_space(machine: Machine, catalogue: dict[str, CatalogueMount], elements: int | None = None) -> Space:
    """Groups, choices and precomputed frame data of a machine and a merged catalogue.

    Raises
    ------
    InputError
        For a type name not in the catalogue, or an empty catalogue.
    """
    if not catalogue:
        raise InputError("no mount types: give at least one --catalogue with [[mount]] entries", code="E003")
    mounted.require_numbers(machine, "`dgvib select`")
    groups = _groups(machine, catalogue)
    if machine.spatial:
        for g in groups:
            for t in g.types:
                t.require_spatial()
    points = sorted({x for g in groups for opt in g.x_options for x in opt} | {machine.rotor.x})
    mode = bending_mode(machine, points, elements) if elements else bending_mode(machine, points)
    space = _space(machine, groups, mode)
    ends = _tolerance_ends(machine, groups)
    if ends is None:
        return space
    return replace(space, spread=(_space(machine, ends[0], mode), _space(machine, ends[1], mode)))


def _space(machine: Machine, groups: Sequence[Group], mode: BendingMode) -> Space:
    """The design space of ``groups`` on the frame's bending mode ``mode``: every per-option table."""
    x_c = mode.model.centre_of_mass
    counts = np.array([m.count for m in machine.mounts], dtype=float)
    turn = np.radians([float(m.inclination) for m in machine.mounts]) if machine.spatial else None
    omega = float(response.circular_frequency(machine.rotor.speed))
    return Space(
        machine=machine,
        groups=tuple(groups),
        mode=mode,
        counts=counts,
        excitation_hz=np.array([e.frequency for e in excitations(machine)]),
        force=float(response.unbalance_force(mounted.rotor_unbalance(machine)[0], omega)),
        omega=omega,
        g_xf=float(mode.at([machine.rotor.x])[0]),
        x_f=machine.rotor.x - x_c,
        tables=tuple(table(g, mode, x_c, counts, turn) for g in groups),
        spatial=selection_spatial.spatial_tables(machine, groups) if machine.spatial else None,
    )


def tolerance_bounds(mount_type: CatalogueMount, entry: Mount) -> tuple[float, float]:
    """The lowest and highest multiplier of ``mount_type``'s dynamic stiffness at ``entry``: the wider of its
    tolerance and the entry's, and every factor of both (what `--write` gives the entry, :func:`filled_values`,
    and `dgvib check` judges it over)."""
    t = max(float(v) for v in (mount_type.tolerance, entry.tolerance, 0.0) if v is not None)
    factors = [
        1.0,
        *(float(f) for f in mount_type.stiffness_factors or ()),
        *(float(f) for f in entry.stiffness_factors or ()),
    ]
    return (1.0 - t) * min(factors), (1.0 + t) * max(factors)


def _tolerance_ends(machine: Machine, groups: Sequence[Group]) -> tuple[list[Group], list[Group]] | None:
    """The groups with every type's dynamic stiffness at each entry at the low and at the high end of its tolerance
    there (:func:`tolerance_bounds`; the static stiffness as it is: the statics stay nominal, as `dgvib check`
    judges them); None without any tolerance."""
    given = any(t.tolerance is not None or t.stiffness_factors is not None for g in groups for t in g.types)
    if not given and all(m.tolerance is None and m.stiffness_factors is None for m in machine.mounts):
        return None
    soft, stiff = [], []
    for g in groups:
        ends = np.array([[tolerance_bounds(t, machine.mounts[i]) for i in g.entries] for t in g.types])  # (T, E, 2)
        soft.append(replace(g, multipliers=ends[:, :, 0]))
        stiff.append(replace(g, multipliers=ends[:, :, 1]))
    return soft, stiff


def filled_values(space: Space, options: Sequence[int]) -> dict[tuple[str | int, ...], Any]:
    """The keys a design sets in the machine file (key path -> value), numbers as the file will hold them.

    A spatial machine's mounts get the type's lateral and longitudinal stiffness too; their y, z and
    inclination are the file's and stay as they are.
    """
    from dgvib.io.writeback import rounded

    values: dict[tuple[str | int, ...], Any] = {}
    spatial = space.machine.spatial
    for group, option in zip(space.groups, options):
        mount_type, xs, _ = group.choice(int(option))
        for i, x in zip(group.entries, xs):
            key: tuple[str | int, ...] = ("mounts", i)
            values[(*key, "type")] = mount_type.name
            values[(*key, "stiffness")] = rounded(float(mount_type.stiffness))
            if spatial:
                values[(*key, "stiffness_lateral")] = rounded(float(mount_type.stiffness_lateral or 0.0))
                values[(*key, "stiffness_longitudinal")] = rounded(float(mount_type.stiffness_longitudinal or 0.0))
            values[(*key, "loss_factor")] = rounded(float(mount_type.loss_factor))
            values[(*key, "static_stiffness")] = rounded(float(mount_type.static))
            values[(*key, "rated_load")] = rounded(float(mount_type.rated_load))
            values[(*key, "max_deflection")] = rounded(float(mount_type.max_deflection))
            if spatial:  # the limit its peak load cases were judged against, so that `check` judges the same
                values[(*key, "max_load")] = rounded(mount_type.peak_load)
            # The type's spread and the entry's own, the wider of the two (a designer's wider tolerance is never
            # narrowed by the catalogue's), which `check` judges the written design over.
            entry = space.machine.mounts[i]
            spread = [t for t in (mount_type.tolerance, entry.tolerance) if t is not None]
            if spread:
                values[(*key, "tolerance")] = rounded(max(float(t) for t in spread))
            factors = {float(f) for f in (*(mount_type.stiffness_factors or ()), *(entry.stiffness_factors or ()))}
            if factors:
                values[(*key, "stiffness_factors")] = [rounded(f) for f in sorted(factors)]
            if float(x) != float(entry.x):  # the design's position, also a group's one explicit option
                values[(*key, "x")] = rounded(float(x))
    return values


def filled_document(document: dict[str, Any], space: Space, options: Sequence[int]) -> dict[str, Any]:
    """The machine file's TOML document with the chosen mounts filled in (:func:`filled_values`); every other key as it was."""
    import copy

    doc = copy.deepcopy(document)
    for (_, i, key), value in filled_values(space, options).items():
        doc["mounts"][i][key] = value
    return doc


def assignment(space: Space, options: Sequence[int]) -> dict[str, str]:
    """{group: type name} of a design."""
    return {g.name: g.choice(int(o))[0].name for g, o in zip(space.groups, options)}


def positions(space: Space, options: Sequence[int]) -> dict[str, list[float]]:
    """{group: x of its entries} for groups with position options (one option other than the file's own too)."""
    own = {g.name: tuple(float(space.machine.mounts[i].x) for i in g.entries) for g in space.groups}
    return {
        g.name: list(g.choice(int(o))[1])
        for g, o in zip(space.groups, options)
        if len(g.x_options) > 1 or tuple(map(float, g.x_options[0])) != own[g.name]
    }


#: The signals that end a run (the CLI turns them into exceptions in the parent).
_ENDING = ("SIGINT", "SIGTERM", "SIGHUP")


@contextmanager
def forking() -> Iterator[None]:
    """Hold back SIGINT, SIGTERM and SIGHUP while worker processes are forked.

    A signal that lands inside ``os.fork`` runs the parent's handler in an after-fork hook,
    where Python ignores the exception it raises ("Exception ignored in _releaseLock"): the
    Ctrl-C would be lost and the run go on; a worker would die before it ignores SIGINT.
    Held back, it is delivered when the forks are done, in ordinary code. The workers unblock
    them in :func:`end_with_parent`.
    """
    import signal

    ending = {getattr(signal, name) for name in _ENDING if hasattr(signal, name)}
    if not hasattr(signal, "pthread_sigmask"):  # Windows: no fork either
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, ending)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def end_with_parent(parent: int, death_signal: bool = True, sigint: Any = None) -> None:
    """Make a forked worker process end with its parent ``parent`` (a pid), whatever ends the parent.

    SIGTERM and SIGHUP get their default action (the parent's handlers raise exceptions meant for the
    parent; a signal ignored, as under ``nohup``, stays ignored) and SIGINT ``sigint`` (default: ignored,
    as Ctrl-C in a terminal reaches the whole process group and the parent ends its workers itself).
    On Linux the kernel kills the worker when the parent dies (``PR_SET_PDEATHSIG``; only when
    ``death_signal``: it fires when the *thread* that forked the worker ends, so only for workers forked
    by the main thread); everywhere a watchdog thread exits the worker within half a second of the
    parent's end, SIGKILL included.
    """
    import os
    import signal
    import threading

    for name in ("SIGTERM", "SIGHUP"):
        signum = getattr(signal, name, None)
        if signum is not None and signal.getsignal(signum) is not signal.SIG_IGN:
            signal.signal(signum, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN if sigint is None else sigint)
    if hasattr(signal, "pthread_sigmask"):  # forked inside forking(): take the signals again
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {getattr(signal, n) for n in _ENDING if hasattr(signal, n)})
    if death_signal:
        _kill_me_with_my_parent()
    if os.getppid() != parent:  # the parent ended before the worker got here
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent,), name="dgvib-parent-watch", daemon=True).start()


def _kill_me_with_my_parent() -> None:
    """``prctl(PR_SET_PDEATHSIG, SIGKILL)`` on Linux; nothing elsewhere (the watchdog covers it)."""
    import signal
    import sys

    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signal.SIGKILL), 0, 0, 0)  # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):
        pass  # no prctl (another libc): the watchdog alone


def _watch_parent(parent: int) -> None:
    import os
    import time

    while os.getppid() == parent:
        time.sleep(0.5)
    os._exit(1)  # orphaned: the result has nobody to go to


def _worker(
    space: Space,
    span: tuple[int, int],
    objective: Objective,
    top: int,
    done: Any,
    halt: Any,
    queue: Any,
    parent: tuple[int, bool],
) -> None:
    """Scan one block in a child process; report progress through a shared counter.

    Ctrl-C is the parent's: it raises ``halt``, and the scan ends after its current chunk with what it found.
    """

    def tick(n: int) -> None:
        with done.get_lock():
            done.value += n
        if halt.value:
            raise KeyboardInterrupt  # scan() keeps what it found and returns it, marked interrupted

    end_with_parent(*parent)
    queue.put(scan(space, *span, objective, top, tick))


def parent_of_workers() -> tuple[int, bool]:
    """(pid, forked on the main thread) for :func:`end_with_parent` of the workers this thread forks."""
    import os
    import threading

    return os.getpid(), threading.current_thread() is threading.main_thread()


def search(
    space: Space,
    objective: Objective = "force",
    top: int = 10,
    jobs: int = 1,
    progress: Callable[[int], None] | None = None,
) -> Scan:
    """Evaluate the whole design space on ``jobs`` processes; Ctrl-C returns the best found so far.

    Any other exception (a SIGTERM's, in the CLI) ends the workers at once and propagates.
    """
    size = space.size
    if jobs <= 1 or size < 8 * CHUNK:
        return scan(space, 0, size, objective, top, progress)
    import multiprocessing as mp

    context = mp.get_context("fork" if "fork" in mp.get_all_start_methods() else None)
    done, halt = context.Value("q", 0), context.Value("b", 0)
    results: Any = context.Queue()
    bounds = np.linspace(0, size, jobs + 1).astype(np.int64)
    parent = parent_of_workers()
    workers = [
        context.Process(
            target=_worker, args=(space, (int(a), int(b)), objective, top, done, halt, results, parent), daemon=True
        )
        for a, b in zip(bounds[:-1], bounds[1:])
    ]
    try:
        with forking():
            for w in workers:
                w.start()
        parts, interrupted = _collect(workers, results, done, halt, progress)
        for w in workers:
            w.join(timeout=1)
    finally:
        end_processes(workers)
    total = Scan()
    for part in parts:
        total.merge(part, objective, top)
    total.interrupted |= interrupted or len(parts) < len(workers)
    return total


def _collect(
    workers: list[Any], results: Any, done: Any, halt: Any, progress: Callable[[int], None] | None
) -> tuple[list[Scan], bool]:
    """Every worker's scan as it arrives, reporting progress; on Ctrl-C the workers send what they have."""
    import queue as queue_mod

    parts: list[Scan] = []
    reported = 0
    interrupted = False
    while len(parts) < len(workers):
        try:
            parts.append(results.get(timeout=0.1))
        except queue_mod.Empty:
            pass
        except KeyboardInterrupt:
            interrupted = True
            _interrupt(halt)
        if progress is not None and done.value > reported:
            now = done.value
            progress(now - reported)
            reported = now
        if not any(w.is_alive() for w in workers) and results.empty() and len(parts) < len(workers):
            break  # a worker died without reporting
    return parts, interrupted


def _interrupt(halt: Any) -> None:
    """Pass Ctrl-C on to the workers (each then reports its best so far, after its current chunk)."""
    halt.value = 1


def end_processes(workers: Sequence[Any]) -> None:
    """Terminate the (multiprocessing) processes still running: SIGTERM, SIGKILL for one that lingers; reap them all."""
    started = [w for w in workers if w.pid is not None]
    for w in started:
        if w.is_alive():
            w.terminate()
    for w in started:
        w.join(timeout=1)
        if w.is_alive():
            w.kill()
            w.join(timeout=1)


@dataclass(frozen=True)
class Design:
    """One candidate, re-analysed as `dgvib check` would analyse the filled-in file.

    mount_force_sum: Σ count·|F| and net_hull_force: |Σ count·F| over every
    physical mount under the rotor unbalance [N, 0-peak], from the check result; margin: the smallest normalised margin of the frequency
    checks (≥ 0 passes); static_margin likewise for the static checks.
    """

    index: int
    options: tuple[int, ...]
    assignment: dict[str, str]
    positions: dict[str, list[float]]
    document: dict[str, Any]
    result: Any  # dgvib.analysis.result.Result
    mount_force_sum: float
    net_hull_force: float
    margin: float
    static_margin: float
    cost: float | None

    @property
    def feasible(self) -> bool:
        """Every check passes (waivers are not applied by `dgvib select`)."""
        return all(c.status == "pass" for c in self.result.checks)


def analyse_design(space: Space, document: dict[str, Any], index: int) -> Design:
    """Fill in candidate ``index`` and analyse it exactly as `dgvib check` analyses the written file."""
    import tomli_w

    from dgvib.analysis.check import analyse
    from dgvib.io.loader import loads
    from dgvib.io.writeback import rewritten

    options = space.options(index)
    doc = filled_document(document, space, options)
    source = space.machine.source
    name = source.file if source else "<select>"
    # The very text `select --write` writes (lines included), analysed as `check` analyses it;
    # with the machine's criteria (project settings included): the mounts change no criterion.
    text = rewritten(source.text, filled_values(space, options)) if source and source.text else tomli_w.dumps(doc)
    filled = loads(text, file=name).model_copy(update={"criteria": space.machine.criteria})
    result = analyse(filled)
    freq_margins = [c.normalised_margin for c in result.checks if c.kind != "static"]
    static_margins = [c.normalised_margin for c in result.checks if c.kind == "static"]
    costs = [group.choice(int(o))[0].cost for group, o in zip(space.groups, options)]
    cost = None
    if all(c is not None for c in costs):
        cost = float(
            sum(float(c or 0.0) * float(space.counts[list(g.entries)].sum()) for c, g in zip(costs, space.groups))
        )
    return Design(
        index=index,
        options=options,
        assignment=assignment(space, options),
        positions=positions(space, options),
        document=doc,
        result=result,
        mount_force_sum=result.response.mount_force_sum,
        net_hull_force=result.response.net_hull_force,
        margin=min(freq_margins),
        static_margin=min(static_margins) if static_margins else math.inf,
        cost=cost,
    )


def design_key(design: Design, objective: Objective) -> tuple[float, int]:
    """Ranking of re-analysed designs (smaller is better), ties by candidate index."""
    if objective == "force":
        return design.mount_force_sum, design.index
    if objective == "margin":
        return -design.margin, design.index
    return (design.cost if design.cost is not None else math.inf) + 1e-12 * design.mount_force_sum, design.index
