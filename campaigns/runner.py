"""Running a campaign on Dask: a local cluster of worker processes by default, any cluster by address.

The driver draws every sample's values (`Campaign.table`), cuts the samples
into tasks of `samples_per_task` consecutive samples, and submits them to
a `dask.distributed.Client`; each task evaluates its samples together
(`campaigns.evaluations.evaluate_samples`) and returns their rows.  The
table is sorted by sample number, so it is the same whatever the number of
workers and the order the tasks finish in.  A worker that dies mid-task
loses nothing: the scheduler runs its tasks again elsewhere (Dask's own
bookkeeping; a task is retried up to ``distributed.scheduler.allowed-failures``
times).
"""

__all__ = ["run_campaign", "local_client", "default_samples_per_task"]

import contextlib
import math
import os

from .evaluations import EVALUATIONS, evaluate_samples

#: BLAS threads per worker process: the workers are the parallelism, and threaded BLAS on
#: small matrices only contends with them (benchmarks/timing.py)
_WORKER_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


#: Dask's cost per task (s; benchmarks/campaign.py measures 2-3 ms) and a margins or buckling sample's
#: inside a task (s; about 4 ms with the loops of a task analysed together)
TASK_OVERHEAD_S, SAMPLE_S = 0.003, 0.004


def default_samples_per_task(evaluation, total, workers):
    """Samples per task: enough that Dask's overhead stays small, few enough to keep every worker busy.

    Margins and buckling: 20 to 100 samples a task keep each task's overhead
    under 5 % and leave the last task short (a worker idles at most one
    task's time at the end; measured on 4000 margins samples, 2 workers:
    500 a task 150 samples/s, 100 a task 176).  With many workers the one
    scheduler, which hands out every task (`TASK_OVERHEAD_S` of its time
    each), is the bottleneck: tasks of at least workers o / (0.04 t), about
    19 samples per worker, keep its share of the run under 5 % too (but a small campaign
    still gives every worker a task).  A closed-loop task
    steps its samples together, and its cost per step hardly grows with
    their number: there the tasks are as large as the workers allow (a few
    per worker, at most 500 samples).
    """
    workers = max(workers, 1)
    if evaluation == "closed_loop":
        return max(1, min(500, math.ceil(total / (2 * workers))))
    # 4 %: under 5 % with the last, partial task counted whole
    scheduler_bound = math.ceil(workers * TASK_OVERHEAD_S / (0.04 * SAMPLE_S))
    size = min(max(100, scheduler_bound), max(20, scheduler_bound, math.ceil(total / (8 * workers))))
    return max(1, min(size, math.ceil(total / workers)))        # and a task for every worker


@contextlib.contextmanager
def local_client(workers=None):
    """A `dask.distributed.Client` on a new `LocalCluster` of `workers` single-threaded processes.

    Parameters
    ----------
    workers : int, optional
        Worker processes; default the machine's cores (``os.cpu_count()``).
    """
    from dask.distributed import Client, LocalCluster
    workers = workers or os.cpu_count() or 1
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                      env=_WORKER_ENV) as cluster, Client(cluster) as client:
        yield client


def run_campaign(campaign, client=None, samples_per_task=None, progress=False, on_result=None):
    """Evaluate every sample of `campaign` on a Dask cluster; one row per sample.

    Parameters
    ----------
    campaign : campaigns.Campaign
    client : dask.distributed.Client, optional
        Where to run; default a `local_client` for the duration of the call.
    samples_per_task : int, optional
        Default `default_samples_per_task`.
    progress : bool
        Show a progress bar of samples done (tqdm).
    on_result : callable, optional
        Called with the number of samples done after each task (tests use it to kill a worker).

    Returns
    -------
    pandas.DataFrame
        Sorted by ``sample``: the dispersed quantities, the evaluation's
        figures (`campaigns.evaluations`), ``error`` (empty when none) and
        ``passed`` (no error, and every requirement of the campaign met).
    """
    if client is None:
        with local_client() as local:
            return run_campaign(campaign, local, samples_per_task, progress, on_result)
    from dask.distributed import as_completed
    names, values, seeds = campaign.table()
    total = values.shape[0]
    workers = max(1, len(client.scheduler_info().get("workers", {})))
    if samples_per_task is None:
        samples_per_task = default_samples_per_task(campaign.evaluation, total, workers)
    elif isinstance(samples_per_task, bool) or not isinstance(samples_per_task, int) or samples_per_task < 1:
        raise ValueError(f"samples_per_task must be an integer >= 1, got {samples_per_task!r}")
    # The campaign (a few kB pickled) travels inside each task instead of being scattered: a scattered
    # value has no task that can recompute it, so losing the worker that held the copy a task was
    # to read cancels that task ("lost dependencies"; seen once in CI, under load). Tasks with no
    # dependency are simply run again elsewhere.
    futures = []
    for start in range(0, total, samples_per_task):
        block = slice(start, min(total, start + samples_per_task))
        futures.append(client.submit(evaluate_samples, campaign, list(range(block.start, block.stop)), names,
                                     values[block], seeds[block].tolist(), pure=False))
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=total, desc=f"{campaign.evaluation} campaign", unit="sample", mininterval=0.5)
    rows, done = [], 0
    try:
        for future in as_completed(futures):
            part = future.result()
            rows.extend(part)
            done += len(part)
            if bar is not None:
                bar.update(len(part))
            if on_result is not None:
                on_result(done)
    finally:
        if bar is not None:
            bar.close()
    return results_frame(campaign, rows)


#: figures that are counts or numbers of things: nullable integers in the table
_INTEGER_FIGURES = ("gain_crossovers", "firings", "worst_resonance", "worst_moment_boom")


def results_frame(campaign, rows):
    """The rows as a DataFrame sorted by sample, with ``passed`` from the requirements."""
    import pandas as pd
    frame = pd.DataFrame(rows).sort_values("sample", kind="stable").reset_index(drop=True)
    evaluation = EVALUATIONS[campaign.evaluation]
    if "closed_loop_stable" in frame:
        frame["closed_loop_stable"] = frame["closed_loop_stable"].map(
            lambda v: pd.NA if v is None or (isinstance(v, float) and math.isnan(v)) else bool(v)).astype("boolean")
    for column in _INTEGER_FIGURES:
        if column in frame:            # the same column type whether or not a sample failed (NaN)
            frame[column] = frame[column].astype("Int64")
    passed = frame["error"] == ""
    if "closed_loop_stable" in frame:
        passed &= frame["closed_loop_stable"].fillna(False).astype(bool)
    for requirement in campaign.applied_requirements:
        passed &= requirement.holds(frame[requirement.figure].astype(float).to_numpy())
    frame["passed"] = passed.astype(bool)
    missing = set(evaluation.figures) - set(frame)
    if missing:
        raise RuntimeError(f"rows lack the figures {sorted(missing)}")
    return frame
