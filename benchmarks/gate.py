"""CI-gate throughput (printed, not a timed test).

Target: 1,000 generated machine files checked in one `dgvib check`
call at >= 200 files/s on a 2-core machine; also printed, the ratio to running
`dgvib check` once per file (the per-process start-up a naive pipeline pays),
measured here on a sample of the same files. With --spatial the files are
described in space (mounts at +-y with three stiffnesses, the frame's roll
inertia, lateral and torsional stiffness: the full spatial model with its 3-D
FE reference), target >= 100 files/s per core; --jobs passes -j to the gate.

    python benchmarks/gate.py [--files 1000] [--sample 40] [--spatial] [--jobs N]
"""

from __future__ import annotations

import sys

# This folder is first on sys.path, and benchmarks/select.py would shadow the
# stdlib module `select` (imported by subprocess): take the folder off.
if sys.path and sys.path[0] and __file__.startswith(sys.path[0]):
    sys.path.pop(0)

import argparse  # noqa: E402
import os
import random
import subprocess
import tempfile
import time
from pathlib import Path

TARGET_RATE = 200.0
#: Files/s per core for the full spatial model (issue 15).
TARGET_SPATIAL_PER_CORE = 100.0


def spatial(text: str, rng: random.Random, sections: int) -> str:
    """A generated machine described in space: mounts at +-0.7 m with lateral and longitudinal stiffness, the
    frame 0.6 m above them with its roll inertia and its lateral and torsional stiffness."""
    lateral = ", ".join(f"{rng.uniform(2.0, 6.0) * 1e10:.4g}" for _ in range(sections))
    torsion = ", ".join(f"{rng.uniform(0.5, 2.0) * 1e10:.4g}" for _ in range(sections))
    text = text.replace(
        "bending_stiffness = [",
        f"z = 0.6\nroll_inertia_per_length = [3000]\nlateral_bending_stiffness = [{lateral}]\n"
        f"torsional_stiffness = [{torsion}]\nbending_stiffness = [",
        1,
    )
    return text.replace(
        "count = 2\n", 'count = 2\ny = 0.7\nstiffness_lateral = "1.2 kN/mm"\nstiffness_longitudinal = "1.0 kN/mm"\n'
    )


def machine(rng: random.Random, i: int, in_space: bool = False) -> str:
    n = rng.randint(8, 30)
    length = rng.uniform(6.0, 13.0)
    stations = ", ".join(f"{length * k / n:.6g}" for k in range(n + 1))
    mpl = ", ".join(f"{rng.uniform(3000, 9000):.0f}" for _ in range(n))
    ej = ", ".join(f"{rng.uniform(0.5, 3.0) * 1e10:.4g}" for _ in range(n))
    positions = sorted(rng.sample(range(1, 40), rng.randint(4, 10)))
    mounts = "".join(
        f'[[mounts]]\nname = "M{k}"\nx = {length * p / 40:.4f}\nstiffness = "{rng.uniform(1.5, 4.0):.2f} kN/mm"\n'
        f"count = 2\nloss_factor = 0.1\n"
        for k, p in enumerate(positions)
    )
    xr = length * rng.uniform(0.6, 0.95)
    text = (
        f'# generated machine {i}\n[machine]\nname = "generated {i}"\n[frame]\nstations = [{stations}]\n'
        f"mass_per_length = [{mpl}]\nbending_stiffness = [{ej}]\n"
        f'[[frame.masses]]\nname = "rotor"\nx = {xr:.4f}\nmass = {rng.uniform(4, 14):.2f}e3\ninertia = 2000\n'
        f"{mounts}[rotor]\nspeed = 720\nx = {xr:.4f}\nmass = {rng.uniform(4, 14):.2f}e3\nbalance_grade = 6.3\n"
        f'[[excitations]]\nname = "order 2"\norder = 2\n'
    )
    return spatial(text, rng, n) if in_space else text


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--files", type=int, default=1000)
    parser.add_argument("--sample", type=int, default=40, help="files checked one process each")
    parser.add_argument("--spatial", action="store_true", help="files described in space (the full spatial model)")
    parser.add_argument("--jobs", type=int, default=0, help="-j for the gate (0: its default, every core)")
    args = parser.parse_args()
    rng = random.Random(20261213)
    py = sys.executable
    env = {**os.environ, "CI": "true"}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "machines"
        folder.mkdir()
        for i in range(args.files):
            (folder / f"m{i:04d}.toml").write_text(machine(rng, i, args.spatial), encoding="utf-8")
        cmd = [py, "-m", "dgvib", "check", str(folder), "--format", "json-lines"]
        if args.jobs:
            cmd += ["--jobs", str(args.jobs)]
        t = time.perf_counter()
        run = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
        batch = time.perf_counter() - t
        records = run.stdout.count("\n")
        if records != args.files:
            sys.exit(f"expected {args.files} records, got {records}: {run.stderr[:500]}")
        files = sorted(folder.iterdir())[: args.sample]
        t = time.perf_counter()
        for f in files:
            subprocess.run(
                [py, "-m", "dgvib", "check", str(f), "--format", "json"], env=env, capture_output=True, check=False
            )
        single = (time.perf_counter() - t) / len(files)
    rate = args.files / batch
    cores = args.jobs or os.cpu_count() or 1
    target = TARGET_SPATIAL_PER_CORE * cores if args.spatial else TARGET_RATE
    verdict = "ok" if rate >= target else "BELOW TARGET"
    kind = "in space" if args.spatial else "in the vertical plane"
    print(
        f"one call, {args.files} files {kind}, {cores} processes: {batch:.2f} s = {rate:.0f} files/s "
        f"= {rate / cores:.0f} per core (target >= {target:.0f}) {verdict}"
    )
    print(f"one process per file (mean of {len(files)}): {single * 1e3:.0f} ms/file = {1 / single:.1f} files/s")
    print(f"ratio one call / one process per file: {rate * single:.1f}x faster")


if __name__ == "__main__":
    main()
