"""`dgvib select` throughput (printed ratios, not a timed test).

Targets: >= 2,000,000 candidate designs per second per core for
frequencies + margins + static loads + hull force; >= 40x a straightforward
loop over candidates calling the single-design functions, measured in the same
run; peak memory < 500 MB for a 10^8-candidate space (peak RSS printed).

The spatial analysis (issue 14): the same design space on the 9L example as it
is (mounts at ±y; the six rigid-body modes and the statics in space, with the
torque reaction) searched at >= 0.25 x the
vertical-plane designs/s, both timed in the same run, one process each. Printed
too: the spatial kernel with the six modes solved for every candidate (the worst
case: the search solves them only where they can change what it keeps).

    python benchmarks/select.py [--quick]
"""

from __future__ import annotations

import sys

# This file's folder is first on sys.path and its name shadows the stdlib
# module `select` (imported by subprocess, socket, ...): take the folder off.
if sys.path and sys.path[0] and __file__.startswith(sys.path[0]):
    sys.path.pop(0)

import argparse  # noqa: E402
import os  # noqa: E402
import resource  # noqa: E402
import time  # noqa: E402
import tomllib  # noqa: E402
from pathlib import Path  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "src"))
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import tomli_w  # noqa: E402

import dgvib  # noqa: E402
from dgvib.analysis import selection, selection_kernel  # noqa: E402
from dgvib.io.catalogue import load_catalogue, merge  # noqa: E402

TARGET_RATE = 2_000_000
TARGET_RATIO = 40.0
TARGET_RSS_MB = 500.0
#: Spatial designs/s over vertical-plane designs/s, same space, same run (issue 14).
TARGET_SPATIAL = 0.25


def space(position_options: int, *, in_space: bool = False) -> selection.Space:
    """The 9L example, its 10 mount positions in 5 groups of 2, 24 types each, x options on one group;
    analysed in the vertical plane (the mounts' y left out) unless ``in_space``."""
    doc = tomllib.loads((ROOT / "configs" / "genset-9l-720.toml").read_text())
    for i, m in enumerate(doc["mounts"]):
        m["group"] = f"G{i // 2}"
        for key in ("stiffness", "stiffness_lateral", "stiffness_longitudinal", *(() if in_space else ("y",))):
            m.pop(key, None)
    if not in_space:  # a roll torque is a load of the spatial analysis only
        for e in doc.get("excitations", []):
            e.pop("torque", None)
    first = [m["x"] for m in doc["mounts"][:2]]
    doc["select"] = {
        "group": [{"name": "G0", "x_options": [[x + 0.02 * k for x in first] for k in range(position_options)]}]
    }
    machine = dgvib.loads(tomli_w.dumps(doc))
    catalogue = merge([load_catalogue(ROOT / "configs" / "catalogues" / "illustrative-conical.toml")])
    return selection.design_space(machine, catalogue)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="skip the full 10^8 search")
    args = parser.parse_args()
    full = space(12)
    print(f"design space: {full.size:,} candidates, groups {full.shape}")

    # Baseline: a loop calling the single-design functions.
    n_loop = 2000
    t = time.perf_counter()
    for i in range(n_loop):
        selection_kernel.evaluate_one(full, full.options(i * 7919))
    loop_rate = n_loop / (time.perf_counter() - t)

    # Vectorised, one process (per core).
    n_vec = 2_000_000
    t = time.perf_counter()
    found = selection_kernel.scan(full, 0, n_vec, "force", 10)
    vec_rate = found.evaluated / (time.perf_counter() - t)
    verdict = "ok" if vec_rate >= TARGET_RATE else "BELOW TARGET"
    print(f"vectorised, 1 process: {vec_rate:,.0f} candidates/s (target >= {TARGET_RATE:,}) {verdict}")
    ratio = vec_rate / loop_rate
    print(
        f"loop over evaluate_one: {loop_rate:,.0f} candidates/s; ratio {ratio:.0f}x (target >= {TARGET_RATIO:.0f}x) "
        f"{'ok' if ratio >= TARGET_RATIO else 'BELOW TARGET'}"
    )
    in_space_set = spatial_search(full, n_vec)

    if not args.quick:
        jobs = os.cpu_count() or 1
        for name, s in (("full search", full), ("full spatial search", in_space_set)):
            t = time.perf_counter()
            result = selection.search(s, "force", 10, jobs)
            dt = time.perf_counter() - t
            rss = (
                max(
                    resource.getrusage(resource.RUSAGE_SELF).ru_maxrss,
                    resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss,
                )
                / 1024
            )
            print(
                f"{name}, {jobs} processes: {result.evaluated:,} candidates in {dt:.1f} s = "
                f"{result.evaluated / dt:,.0f}/s ({result.evaluated / dt / jobs:,.0f}/s per core); "
                f"{result.feasible:,} feasible"
            )
            print(
                f"peak RSS (largest process so far): {rss:.0f} MB (target < {TARGET_RSS_MB:.0f}) "
                f"{'ok' if rss < TARGET_RSS_MB else 'ABOVE TARGET'}"
            )


def spatial_search(plane: selection.Space, n: int) -> selection.Space:
    """The spatial search of the same space (the 9L with its mounts at ±y), timed against the vertical-plane
    one in turn (best of three each, so that a busy moment of the machine does not decide the ratio)."""
    import numpy as np

    in_space_set = space(len(plane.groups[0].x_options), in_space=True)
    assert in_space_set.spatial is not None and in_space_set.shape == plane.shape
    rates: dict[str, list[float]] = {"vertical": [], "spatial": []}
    for _ in range(3):
        for name, s in (("vertical", plane), ("spatial", in_space_set)):
            t = time.perf_counter()
            found = selection_kernel.scan(s, 0, n, "force", 10)
            rates[name].append(found.evaluated / (time.perf_counter() - t))
    vertical, spatial = max(rates["vertical"]), max(rates["spatial"])
    ratio = spatial / vertical
    print(
        f"spatial search (six rigid-body modes, statics in space), 1 process: {spatial:,.0f} candidates/s against "
        f"{vertical:,.0f}/s in the vertical plane: ratio {ratio:.2f} (target >= {TARGET_SPATIAL}) "
        f"{'ok' if ratio >= TARGET_SPATIAL else 'BELOW TARGET'}"
    )
    # The worst case: the six modes solved for every candidate (the bound the search passes, at infinity).
    block = selection_kernel.block_of(in_space_set)
    assert block is not None
    blocks = max(1, min(n // block.size, 40))
    t = time.perf_counter()
    with np.errstate(all="ignore"):
        for slow in range(blocks):
            selection_kernel.evaluate_block(in_space_set, block, slow)
    every = blocks * block.size / (time.perf_counter() - t)
    print(
        f"  spatial kernel with the six modes of every candidate solved: {every:,.0f} candidates/s ({every / vertical:.2f} x)"
    )
    return in_space_set


if __name__ == "__main__":
    main()
