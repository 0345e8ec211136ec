"""Benchmark: wall time of the user-facing scenarios against their 60 s target.

    python benchmarks/scenarios.py

Runs `scenarios/ats_d_thruster.py` (the main job, `make demo`) and
`scenarios/bode_analysis.py` with their defaults, each in a fresh process
as a user runs it, best of 3, and prints each time against the target
(under 60 s each on one core) and as a ratio to the start-up floor
measured in the same run: a fresh interpreter importing what the
scenarios import (numpy, scipy, control, matplotlib, statespace), so a slow
machine shows as a slow floor and not as a slow scenario.
"""

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGET_S = 60.0
ENV = dict(os.environ, MPLBACKEND="Agg", OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
FLOOR = "import numpy, scipy.linalg, control, matplotlib.pyplot, statespace"


def wall_time(arguments, repeats=3):
    """Shortest wall time (s) of `repeats` runs of `python arguments...` from the repository root."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run([sys.executable, *arguments], cwd=ROOT, env=ENV, check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    return min(times)


def main():
    floor = wall_time(["-c", FLOOR])
    print(f"start-up floor (a fresh interpreter importing the scenarios' libraries): {floor:6.2f} s")
    failed = False
    with tempfile.TemporaryDirectory() as scratch:
        for name in ("ats_d_thruster", "bode_analysis"):
            elapsed = wall_time([str(ROOT / "scenarios" / f"{name}.py"), "--out", str(Path(scratch) / name)])
            verdict = "PASS" if elapsed < TARGET_S else "FAIL"
            failed |= elapsed >= TARGET_S
            print(f"scenarios/{name + '.py':20s} {elapsed:6.2f} s  ({elapsed / floor:5.1f} x the floor; "
                  f"target < {TARGET_S:.0f} s: {verdict})")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
