"""CI-gate throughput (printed, not a timed test).

Target: 1,000 generated machine files checked in one `dgvib check`
call at >= 200 files/s on a 2-core machine; also printed, the ratio to running
`dgvib check` once per file (the per-process start-up a naive pipeline pays),
measured here on a sample of the same files.

    python benchmarks/gate.py [--files 1000] [--sample 40]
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


def machine(rng: random.Random, i: int) -> str:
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
    return (
        f'# generated machine {i}\n[machine]\nname = "generated {i}"\n[frame]\nstations = [{stations}]\n'
        f"mass_per_length = [{mpl}]\nbending_stiffness = [{ej}]\n"
        f'[[frame.masses]]\nname = "rotor"\nx = {xr:.4f}\nmass = {rng.uniform(4, 14):.2f}e3\ninertia = 2000\n'
        f"{mounts}[rotor]\nspeed = 720\nx = {xr:.4f}\nmass = {rng.uniform(4, 14):.2f}e3\nbalance_grade = 6.3\n"
        f'[[excitations]]\nname = "order 2"\norder = 2\n'
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--files", type=int, default=1000)
    parser.add_argument("--sample", type=int, default=40, help="files checked one process each")
    args = parser.parse_args()
    rng = random.Random(20261213)
    py = sys.executable
    env = {**os.environ, "CI": "true"}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "machines"
        folder.mkdir()
        for i in range(args.files):
            (folder / f"m{i:04d}.toml").write_text(machine(rng, i), encoding="utf-8")
        cmd = [py, "-m", "dgvib", "check", str(folder), "--format", "json-lines"]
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
    verdict = "ok" if rate >= TARGET_RATE else "BELOW TARGET"
    print(
        f"one call, {args.files} files, {os.cpu_count()} cores: {batch:.2f} s = {rate:.0f} files/s (target >= {TARGET_RATE:.0f}) {verdict}"
    )
    print(f"one process per file (mean of {len(files)}): {single * 1e3:.0f} ms/file = {1 / single:.1f} files/s")
    print(f"ratio one call / one process per file: {rate * single:.1f}x faster")


if __name__ == "__main__":
    main()
