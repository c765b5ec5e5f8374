"""Cost of a finely described frame (printed times and ratios, not a timed test).

Target: a frame of 10,000 stations checked (``dgvib.analyse``: bending modes,
full FE frequencies, response, ISO 8528-9) in well under a second, with cost
linear in the number of stations: the time per station at 10,000 at most 2×
that at 1,000. The same frame is described with 100, 1,000 and 10,000
stations (the same physics: a smooth m(x) and EJ(x) sampled finer).

    python benchmarks/mesh.py [--repeat 3]
"""

from __future__ import annotations

import sys

# This folder is first on sys.path, and benchmarks/select.py would shadow the
# stdlib module `select`: take the folder off.
if sys.path and sys.path[0] and __file__.startswith(sys.path[0]):
    sys.path.pop(0)

import argparse  # noqa: E402
import statistics
import time

import numpy as np
import tomli_w

import dgvib

SIZES = (100, 1_000, 10_000)
TARGET_SECONDS = 1.0
TARGET_LINEARITY = 2.0


def machine(stations: int) -> dgvib.Machine:
    """A 10 m frame, heavier and stiffer in the middle, on six mounts, with ``stations`` stations."""
    x = np.linspace(0.0, 10.0, stations)
    mid = 0.5 * (x[:-1] + x[1:])
    bump = np.exp(-(((mid - 5.0) / 3.0) ** 2))
    doc = {
        "machine": {"name": f"{stations} stations"},
        "frame": {
            "stations": x.tolist(),
            "mass_per_length": (3000.0 + 4000.0 * bump).tolist(),
            "bending_stiffness": (1e10 + 2e10 * bump).tolist(),
        },
        "mounts": [{"name": f"M{i}", "x": float(p), "stiffness": 3e6, "count": 2, "loss_factor": 0.1}
                   for i, p in enumerate((0.5, 2.3, 4.1, 5.9, 7.7, 9.5))],
        "rotor": {"speed": 720.0, "x": 8.0, "mass": 9000.0, "balance_grade": 6.3},
    }  # fmt: skip
    return dgvib.loads(tomli_w.dumps(doc))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    dgvib.analyse(machine(SIZES[0]))  # imports and caches out of the timing
    seconds = {}
    for n in SIZES:
        m = machine(n)
        runs = []
        for _ in range(args.repeat):
            t = time.perf_counter()
            dgvib.analyse(m)
            runs.append(time.perf_counter() - t)
        seconds[n] = statistics.median(runs)
        print(f"{n:>6} stations: {seconds[n] * 1e3:8.1f} ms  ({seconds[n] / n * 1e6:6.1f} µs per station)")
    big, mid, small = seconds[SIZES[2]], seconds[SIZES[1]], seconds[SIZES[0]]
    linearity = (big / SIZES[2]) / (mid / SIZES[1])
    print(f"ratio 1,000 / 100 stations: {mid / small:.1f}x; 10,000 / 1,000: {big / mid:.1f}x (linear: 10x)")
    print(
        f"10,000 stations {big:.2f} s (target < {TARGET_SECONDS:g} s) "
        f"{'ok' if big < TARGET_SECONDS else 'ABOVE TARGET'}; time per station 10,000 vs 1,000: "
        f"{linearity:.2f}x (target <= {TARGET_LINEARITY:g}) {'ok' if linearity <= TARGET_LINEARITY else 'NOT LINEAR'}"
    )


if __name__ == "__main__":
    main()
