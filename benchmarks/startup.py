"""Start-up and analysis time of `dgvib check` (printed ratios, not a timed test).

Target: cold `dgvib check configs/<example>.toml` wall time <= 1.5 x
`python -c "import numpy, scipy.linalg"`, both measured here in the same run,
interleaved, median of repeats; the analysis itself well under 20 ms for a
30-section frame.

    python benchmarks/startup.py [--repeat 9]
"""

from __future__ import annotations

import sys

# This folder is first on sys.path, and benchmarks/select.py would shadow the
# stdlib module `select` (imported by subprocess): take the folder off.
if sys.path and sys.path[0] and __file__.startswith(sys.path[0]):
    sys.path.pop(0)

import argparse  # noqa: E402
import statistics
import subprocess
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ("genset-9l-720.toml", "uniform-beam.toml")
TARGET_RATIO = 1.5


def wall(cmd: list[str]) -> float:
    t = time.perf_counter()
    subprocess.run(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
    return time.perf_counter() - t


def thirty_sections() -> str:
    n = 30
    stations = ", ".join(f"{10.0 * i / n:.6g}" for i in range(n + 1))
    mpl = ", ".join(f"{6000 + 150 * (i % 7):.0f}" for i in range(n))
    ej = ", ".join(f"{(1.0 + 0.05 * (i % 5)) * 1e10:.4g}" for i in range(n))
    mounts = "\n".join(
        f'[[mounts]]\nname = "M{k}"\nx = {0.5 + k:.2f}\nstiffness = 2.5e6\ncount = 2\nloss_factor = 0.1\n'
        for k in range(10)
    )
    return (
        f'[machine]\nname = "30 sections"\n[frame]\nstations = [{stations}]\nmass_per_length = [{mpl}]\n'
        f'bending_stiffness = [{ej}]\n[[frame.masses]]\nname = "rotor"\nx = 8.5\nmass = 9000\ninertia = 3000\n'
        f"{mounts}[rotor]\nspeed = 720\nx = 8.5\nmass = 9000\nbalance_grade = 6.3\n"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=9)
    args = parser.parse_args()
    py = sys.executable
    base_cmd = [py, "-c", "import numpy, scipy.linalg"]
    cmds = {name: [py, "-m", "dgvib", "check", f"configs/{name}"] for name in EXAMPLES}
    wall(base_cmd)  # warm the OS file cache for both sides
    for cmd in cmds.values():
        wall(cmd)
    base: list[float] = []
    runs: dict[str, list[float]] = {name: [] for name in cmds}
    for _ in range(args.repeat):
        base.append(wall(base_cmd))
        for name, cmd in cmds.items():
            runs[name].append(wall(cmd))
    b = statistics.median(base)
    print(f"baseline  python -c 'import numpy, scipy.linalg'   {b * 1e3:7.1f} ms (median of {args.repeat})")
    for name, times in runs.items():
        t = statistics.median(times)
        ratio = t / b
        verdict = "ok" if ratio <= TARGET_RATIO else "ABOVE TARGET"
        print(
            f"dgvib check configs/{name:28s} {t * 1e3:7.1f} ms  ratio {ratio:.2f} (target <= {TARGET_RATIO}) {verdict}"
        )

    sys.path.insert(0, str(ROOT / "src"))
    import dgvib

    machine = dgvib.loads(thirty_sections())
    dgvib.analyse(machine)
    times = []
    for _ in range(50):
        t = time.perf_counter()
        dgvib.analyse(machine)
        times.append(time.perf_counter() - t)
    print(
        f"analyse() of a 30-section frame, 10 mount positions: {statistics.median(times) * 1e3:.2f} ms (median of 50)"
    )


if __name__ == "__main__":
    main()
