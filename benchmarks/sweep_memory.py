"""Peak memory and time of `dgvib sweep` with many loads and modes (printed, not a timed test).

Target: `dgvib sweep` of a machine with 32 force excitations (the most a file may
hold) and 8 bending modes in under 500 MB peak resident memory and a few seconds
(before the sweep was solved in blocks, 50 loads needed 13 GB and more); printed with
its ratio to a 1-load baseline measured in the same run, each in a fresh process
(ru_maxrss of that process, from os.wait4). ``--modes 24`` is the most modes.

    python benchmarks/sweep_memory.py [--loads 1 32] [--modes 8] [--repeat 1]
"""

from __future__ import annotations

import sys

# This folder is first on sys.path, and benchmarks/select.py would shadow the
# stdlib module `select` (imported by subprocess): take the folder off.
if sys.path and sys.path[0] and __file__.startswith(sys.path[0]):
    sys.path.pop(0)

import argparse  # noqa: E402
import os
import subprocess
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BASE = ROOT / "configs" / "genset-bending-resonance.toml"
TARGET_MB = 500.0


def machine(loads: int, modes: int) -> str:
    """The failing example set with ``modes`` bending modes and ``loads`` force excitations of distinct orders."""
    text = BASE.read_text(encoding="utf-8")
    text = text[: text.index("[[excitations]]")]
    excitations = "".join(
        f'[[excitations]]\nname = "load {i}"\norder = {1.1 + 0.17 * i:.2f}\nforce = {1000 + 10 * i}\n'
        f"x = {0.2 + 0.24 * (i % 50):.2f}\n\n"
        for i in range(loads)
    )
    return f"{text}[model]\nbending_modes = {modes}\n\n{excitations}"


def run(path: Path) -> tuple[float, float, int]:
    """Wall time [s], peak resident memory [MB] and exit status of `dgvib sweep path` in a process of its own."""
    with tempfile.TemporaryFile() as err:
        start = time.perf_counter()
        proc = subprocess.Popen(
            [sys.executable, "-m", "dgvib", "sweep", str(path)], stdout=subprocess.DEVNULL, stderr=err
        )
        _, status, usage = os.wait4(proc.pid, 0)
        elapsed = time.perf_counter() - start
        proc.returncode = code = os.waitstatus_to_exitcode(status)
        err.seek(0)
        message = err.read().decode(errors="replace").strip()
    if code not in (0, 1):
        raise SystemExit(f"dgvib sweep {path.name} exited {code}: {message}")
    return elapsed, usage.ru_maxrss / 1024.0, code  # ru_maxrss is in KiB on Linux


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--loads", type=int, nargs="+", default=[1, 32], help="load counts; the first is the baseline")
    parser.add_argument("--modes", type=int, default=8, help="[model] bending_modes")
    parser.add_argument("--repeat", type=int, default=1, help="runs per case; the smallest time and memory count")
    args = parser.parse_args()
    worst = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        rows = []
        for loads in args.loads:
            path = Path(tmp) / f"sweep-{loads}-loads.toml"
            path.write_text(machine(loads, args.modes), encoding="utf-8")
            runs = [run(path) for _ in range(args.repeat)]
            rows.append((loads, path.stat().st_size, min(r[0] for r in runs), min(r[1] for r in runs)))
        _, _, _, base_mb = rows[0]
        for loads, size, seconds, mb in rows:
            worst = max(worst, mb)
            print(
                f"dgvib sweep, {loads:4d} loads, {args.modes} bending modes ({size / 1024:.1f} KB): "
                f"{seconds:6.2f} s, peak {mb:7.1f} MB, {mb / base_mb:5.2f} x the {rows[0][0]}-load baseline"
            )
    verdict = "ok" if worst < TARGET_MB else "ABOVE TARGET"
    print(f"largest peak {worst:.1f} MB (target < {TARGET_MB:.0f} MB): {verdict}")
    return 0 if worst < TARGET_MB else 1


if __name__ == "__main__":
    raise SystemExit(main())
