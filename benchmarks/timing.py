"""Timing helpers shared by the benchmarks (one thread for BLAS: the machines are shared)."""

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import statistics  # noqa: E402
import time  # noqa: E402


def best_of(function, repeats=5):
    """Shortest wall time of `repeats` calls of `function` (s)."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def median_time(function, repeats=7, number=None):
    """Median wall time of one call, in seconds, over `repeats` batches of `number` calls."""
    function()
    if number is None:
        start = time.perf_counter()
        function()
        number = max(1, int(0.05 / max(time.perf_counter() - start, 1e-6)))
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(number):
            function()
        samples.append((time.perf_counter() - start) / number)
    return statistics.median(samples)
