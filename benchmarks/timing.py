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



def best_per_call(runs, repeats=9, budget=0.05):
    """Shortest time of one call (s) of each of `runs`: `run(k)` makes k calls.

    k is set for each run so that a batch takes about `budget` s.  The
    batches are interleaved (round r times one batch of every run), so that
    a burst of load from other users slows one batch of each run rather than
    every batch of one; the minimum over the `repeats` rounds is kept, since
    on a shared machine the noise only adds time.
    """
    numbers = []
    for run in runs:
        run(1)
        start = time.perf_counter()
        run(10)
        numbers.append(max(10, int(budget / max((time.perf_counter() - start) / 10, 1e-9))))
    best = [float("inf")] * len(runs)
    for _ in range(repeats):
        for j, (run, number) in enumerate(zip(runs, numbers)):
            start = time.perf_counter()
            run(number)
            best[j] = min(best[j], (time.perf_counter() - start) / number)
    return best
