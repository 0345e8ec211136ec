"""Campaign speed: the batched solver, margins and closed-loop campaigns on Dask, scaling with workers.

    python benchmarks/campaign.py [--samples N] [--closed-loop-runs R] [--steps S] [--quick]

Measured in one run, on the campaign of examples/ats_d_dispersions.toml
(ATS-D dispersed, 20 modes):

1. the modes of 10,000 sample satellites by `statespace.batch_modes` against
   one `natural_modes` call per satellite (on 300 of them, extrapolated);
   the loop analysis of 100 of them by `statespace.batch_loop_analysis`
   against one `analyze_loop` call each (what a margins task does);
2. a margins campaign of N samples (default 10,000) on a 2-worker
   `LocalCluster` (target: under 60 s);
3. a closed-loop campaign of R runs of S steps (default 1,000 x 20,000) on the
   same cluster (target: under 60 s);
4. scaling: samples per second of a plain serial loop (one sample per call,
   no Dask), of Dask with 1 and with 2 workers (efficiency at 2 workers, target
   at least 80 %), Dask's overhead per task (no-op tasks), and from these the
   estimate of a 10^6-sample margins campaign on 64 workers with the task size
   that keeps the overhead under 5 %, on each task and on the one scheduler.

The machines are shared: the figures are wall times of this run, and the
ratios compare runs made minutes apart.
"""

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import timing  # noqa: E402,F401  (one BLAS thread, before numpy loads)

import numpy as np  # noqa: E402

from campaigns import Design, read_campaign, run_campaign  # noqa: E402
from campaigns.design import SatelliteQuantities  # noqa: E402
from campaigns.evaluations import evaluate_samples  # noqa: E402
from campaigns.runner import local_client  # noqa: E402
from controllers.attitude import pd_controller  # noqa: E402
from statespace import analyze_loop, natural_modes, plant  # noqa: E402
from statespace.batch_loop_analysis import batch_analyze_loop  # noqa: E402
from statespace.batch_modes import batch_natural_modes  # noqa: E402

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "ats_d_dispersions.toml"


def verdict(ok):
    return "PASS" if ok else "FAIL"


def campaign_satellites(campaign):
    names, values, _ = campaign.table()
    quantities = SatelliteQuantities(campaign.satellite)
    columns = [k for k, n in enumerate(names) if n.startswith("satellite.")]
    return [quantities.sample({names[k]: float(row[k]) for k in columns}) for row in values]


def batched_modes(count=10_000, loop=300, modes=20):
    campaign = read_campaign(EXAMPLE, samples=count)
    satellites = campaign_satellites(campaign)
    start = time.perf_counter()
    batch = batch_natural_modes(satellites, modes)
    batch_s = time.perf_counter() - start
    start = time.perf_counter()
    single = [natural_modes(s, modes) for s in satellites[:loop]]
    loop_s = (time.perf_counter() - start) / loop * count
    error = max(float(np.max(np.abs(b.omega_rad_s / s.omega_rad_s - 1))) for b, s in zip(batch, single))
    print(f"1. modes of {count} dispersed ATS-D satellites, {modes} modes each: batch {batch_s:.2f} s "
          f"(target < 2 s: {verdict(batch_s < 2)}); one natural_modes call each {loop_s:.1f} s "
          f"(measured on {loop}, extrapolated); ratio {loop_s / batch_s:.0f}; max |omega error| {error:.1e}")


def batched_loop_analysis(count=100, modes=20):
    """One analyze_loop call per dispersed plant against batch_analyze_loop of them all (one core)."""
    campaign = read_campaign(EXAMPLE, samples=count)
    satellites = campaign_satellites(campaign)
    zetas = np.geomspace(1e-4, 1e-2, count)
    plants = [plant(s, m, z) for s, m, z in zip(satellites, batch_natural_modes(satellites, modes), zetas)]
    controller = pd_controller(campaign.satellite.total_inertia, campaign.design.controller_bandwidth_rad_s)
    start = time.perf_counter()
    single = [analyze_loop(g, controller) for g in plants]
    single_s = time.perf_counter() - start
    start = time.perf_counter()
    batch = batch_analyze_loop(plants, controller)
    batch_s = time.perf_counter() - start
    error = max(abs(b.phase_margin_deg / a.phase_margin_deg - 1) for a, b in zip(single, batch))
    print(f"   loop analysis of {count} dispersed plants ({modes} modes, zeta 1e-4 .. 1e-2): analyze_loop each "
          f"{single_s / count * 1e3:.2f} ms, batch_analyze_loop {batch_s / count * 1e3:.2f} ms a plant; ratio "
          f"{single_s / batch_s:.1f}; max phase-margin difference {error:.1e} relative")


def timed_campaign(campaign, client, samples_per_task=None):
    start = time.perf_counter()
    frame = run_campaign(campaign, client, samples_per_task)
    return time.perf_counter() - start, frame


def no_op(x):
    return x


def task_overhead(client, tasks=2000):
    """Wall time per no-op task through the scheduler (s): the cost a task adds whatever it computes."""
    client.gather(client.map(no_op, range(100), pure=False))       # warm up
    start = time.perf_counter()
    client.gather(client.map(no_op, range(tasks), pure=False))
    return (time.perf_counter() - start) / tasks


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--samples", type=int, default=10_000, help="margins samples (default 10000)")
    parser.add_argument("--closed-loop-runs", type=int, default=1000, help="closed-loop runs (default 1000)")
    parser.add_argument("--steps", type=int, default=20_000, help="steps per closed-loop run (default 20000)")
    parser.add_argument("--quick", action="store_true", help="a tenth of every size (a smoke run)")
    args = parser.parse_args(argv)
    scale = 10 if args.quick else 1
    samples, runs, steps = args.samples // scale, args.closed_loop_runs // scale, args.steps // scale
    print(f"campaign benchmark on {os.cpu_count()} cores; examples/ats_d_dispersions.toml, 20 modes")
    batched_modes(10_000 // scale, 300 // scale)
    batched_loop_analysis(100 // scale)

    margins = read_campaign(EXAMPLE, samples=samples)
    closed = read_campaign(EXAMPLE, samples=runs, evaluation="closed_loop").with_options(
        design=Design(modes=20, steps=steps))
    warm_up = margins.with_options(samples=8)
    with local_client(2) as two:
        # the workers import the libraries on their first task: not part of any figure below
        timed_campaign(warm_up, two, 4)
        timed_campaign(closed.with_options(samples=4), two, 2)
        elapsed, frame = timed_campaign(margins, two)
        failed = int((~frame["passed"]).sum())
        rate = samples / elapsed
        print(f"2. margins campaign, {samples} samples on 2 workers: {elapsed:.1f} s, {rate:.0f} samples/s "
              f"(target 10000 in < 60 s, {10_000 / 60:.0f} samples/s: {verdict(rate >= 10_000 / 60)}); "
              f"{failed} below the requirements")
        elapsed_cl, frame_cl = timed_campaign(closed, two)
        rate_cl = runs * steps / elapsed_cl
        print(f"3. closed-loop campaign, {runs} runs x {steps} steps on 2 workers: {elapsed_cl:.1f} s, "
              f"{rate_cl / 1e3:.0f} thousand run-steps/s (target 1000 x 20000 in < 60 s, {2e7 / 60 / 1e3:.0f} "
              f"thousand/s: {verdict(rate_cl >= 2e7 / 60)}); {int((frame_cl['error'] != '').sum())} errors")
        overhead_s = task_overhead(two)
        # scaling on a sample of the margins campaign: the same tasks with 1 and 2 workers
        subset = margins.with_options(samples=max(200, samples // 10))
        count = subset.samples
        rate_two = count / timed_campaign(subset, two, 20)[0]
    with local_client(1) as one:
        timed_campaign(warm_up, one, 4)
        rate_one = count / timed_campaign(subset, one, 20)[0]
    names, values, seeds = subset.table()
    serial = min(count, 200)
    start = time.perf_counter()
    for i in range(serial):
        evaluate_samples(subset, [i], names, values[i:i + 1], seeds[i:i + 1])
    per_sample_s = (time.perf_counter() - start) / serial
    efficiency = rate_two / (2 * rate_one)
    print(f"4. scaling, margins, {count} samples in tasks of 20: serial loop (one sample per call, no Dask) "
          f"{1 / per_sample_s:.1f} samples/s; Dask 1 worker {rate_one:.1f}, 2 workers {rate_two:.1f} samples/s: "
          f"efficiency at 2 workers {efficiency:.0%} (target >= 80 %: {verdict(efficiency >= 0.8)})")
    print(f"   Dask overhead per task {overhead_s * 1e3:.2f} ms (no-op tasks, one scheduler)")
    # 10^6 samples on 64 workers: compute spread over the workers, a task of m samples costs m t + o on
    # its worker; the one scheduler hands out every task, o of its time each, one task after another, so
    # its share (tasks x o) must stay a small part of the wall time too.  Both under 5 %:
    #   o / (m t) <= 0.05  and  (10^6 / m) o <= 0.05 (10^6 t / 64), i.e. m >= 64 o / (0.05 t)
    # (t: a sample's cost inside a task, with the modes of the task solved together: 1 / the 1-worker rate)
    workers, in_task_s = 64, 1 / rate_one
    task_size = max(1, int(np.ceil(max(overhead_s, workers * overhead_s) / (0.05 * in_task_s))))
    tasks = int(np.ceil(1e6 / task_size))
    estimate_s = max(1e6 * in_task_s / workers * (1 + overhead_s / (task_size * in_task_s)), tasks * overhead_s)
    print(f"   estimate, 10^6 margins samples on {workers} workers: {estimate_s / 60:.1f} min with tasks of >= "
          f"{task_size} samples ({tasks} tasks: the overhead <= 5 % of each task's {task_size * in_task_s * 1e3:.0f} "
          f"ms, and the scheduler's {tasks * overhead_s:.0f} s for all tasks <= 5 % of the run; assumes "
          f"{workers} workers as fast as one here and one scheduler at the overhead measured)")

if __name__ == "__main__":
    main()
