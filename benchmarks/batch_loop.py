"""Benchmark: a Monte Carlo batch of closed loops (`BatchClosedLoop`) against one `ClosedLoop` run at a time.

    python benchmarks/batch_loop.py [--samples N] [--steps S] [--modes M] [--scalar-runs R]

N dispersed copies (default 1000) of the loop of scenarios/closed_loop.py
(ATS-D with boom stiffness, boom mass, tip mass and body inertia dispersed
by +-10 %, M flexible modes, default 20; a PD controller of dispersed
bandwidth; a noisy biased sensor, one seed per sample; a dispersed slew; the
PWPF modulator and on-off thrusters, dispersed; the triangular thruster
disturbance at each satellite's first antisymmetric period) are flown S
steps of 0.1 s (default 20,000) by `controllers.batch_loop.BatchClosedLoop`
in one run, then the first R of them (default 3) one at a time by
`controllers.closed_loop.ClosedLoop` with the same scalar blocks: its time
per run is measured on those R runs and extrapolated to N runs (N times the
mean), and the R runs are checked against the batch (attitude, firings).
Target: the batch within 60 s for 1000 x 20,000 x 20 modes.  One timing of
each (a batch run is long enough not to need repeats); set-up (modes,
plants, discretization) timed apart.  BLAS pinned to one thread.
"""

from timing import best_of  # importing timing pins BLAS to one thread

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from controllers.attitude import discrete_controller, pd_controller  # noqa: E402
from controllers.batch_loop import BatchClosedLoop  # noqa: E402
from controllers.closed_loop import ClosedLoop  # noqa: E402
from statespace import Satellite, natural_modes, plant  # noqa: E402

DT = 0.1
TARGET_S = 60.0
RECORD_EVERY = 10


def build(samples, modes, seed=0):
    """The batch of `samples` dispersed loops (and the plants)."""
    rng = np.random.default_rng(seed)
    base = Satellite.ats_d()

    def spread(value, size=None):
        return value * rng.uniform(0.9, 1.1, size)

    sats = [dataclasses.replace(base, boom_bending_stiffness=spread(base.boom_bending_stiffness),
                                boom_mass_per_length=spread(base.boom_mass_per_length),
                                tip_mass=spread(base.tip_mass), body_inertia=spread(base.body_inertia))
            for _ in range(samples)]
    plants = [plant(s, modes=modes, zeta=1e-3) for s in sats]
    bandwidth = 0.002 * rng.uniform(0.8, 1.2, samples)
    controllers = [discrete_controller(pd_controller(s.total_inertia, w, 0.7), DT) for s, w in zip(sats, bandwidth)]
    period = np.array([float(natural_modes(s, 2).period_s[1]) for s in sats])
    max_torque = 1e-4
    arm = 2 * base.body_radius
    loop = BatchClosedLoop(
        plants, DT, controllers, reference=spread(5e-3, samples),
        sensor=dict(bias=rng.normal(0.0, 1e-5, samples), noise_std=spread(1e-6, samples),
                    seed=list(range(samples))),
        max_torque=max_torque,
        pwpf=dict(gain=spread(4.5, samples), time_constant_s=1.0, on_threshold=0.45, hysteresis=0.36),
        thruster=dict(thrust=spread(max_torque / arm, samples), min_on_time_s=0.05, lever_arm=arm),
        disturbance=dict(peak=spread(1e-6, samples), rise_time_s=period / 3, period_s=period),
        record=("attitude", "firing"), record_every=RECORD_EVERY)
    return loop


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--samples", type=int, default=1000, help="N, runs in the batch (default: %(default)s)")
    parser.add_argument("--steps", type=int, default=20_000, help="S, steps of 0.1 s per run (default: %(default)s)")
    parser.add_argument("--modes", type=int, default=20, help="flexible modes per plant (default: %(default)s)")
    parser.add_argument("--scalar-runs", type=int, default=3,
                        help="ClosedLoop runs timed, then extrapolated to N (default: %(default)s)")
    args = parser.parse_args(argv)
    if min(args.samples, args.steps, args.scalar_runs) < 1 or args.modes < 0:
        parser.error("--samples, --steps and --scalar-runs must be >= 1, --modes >= 0")
    scalar_runs = min(args.scalar_runs, args.samples)

    start = time.perf_counter()
    loop = build(args.samples, args.modes)
    t_setup = time.perf_counter() - start

    results = []
    t_batch = best_of(lambda: results.append(loop.run(args.steps)), repeats=1)
    result = results[0]

    scalar_times, differences, same_firings = [], [], []
    for i in range(scalar_runs):
        single = ClosedLoop(loop.plants[i], DT, loop.scalar_blocks(i), record=["attitude", "firing"])
        runs = []
        scalar_times.append(best_of(lambda: runs.append(single.run(args.steps, progress=False)), repeats=1))
        attitude = runs[0]["attitude"][::RECORD_EVERY]
        differences.append(np.max(np.abs(result["attitude"][i] - attitude)) / np.max(np.abs(attitude)))
        same_firings.append(bool(np.array_equal(result["firing"][i], runs[0]["firing"][::RECORD_EVERY])
                                 and result.firing_count[i] == single.blocks[-1].firings))
    t_scalar_run = float(np.mean(scalar_times))
    t_scalar = t_scalar_run * args.samples
    values = args.samples * args.steps

    print(f"batch closed loop: {args.samples} runs x {args.steps} steps x {args.modes} modes, dt = {DT} s, "
          f"PWPF thrusters, noisy sensor, disturbance (one timing each, BLAS on one thread)")
    width = 58
    if args.samples >= 1000 and args.steps >= 20_000 and args.modes >= 20:
        target = f"(target {TARGET_S:g} s: {'met' if t_batch <= TARGET_S else 'NOT met'})"
    else:
        target = f"(the {TARGET_S:g} s target is for 1000 x 20000 x 20 modes: not judged at this size)"
    print(f"  {'set-up (modes, plants, exact discretization, checks)':<{width}} {t_setup:8.2f} s")
    print(f"  {'BatchClosedLoop.run, the whole batch':<{width}} {t_batch:8.2f} s   "
          f"{t_batch / args.steps * 1e6:8.1f} us/step, {t_batch / values * 1e9:6.1f} ns per run-step   "
          + target)
    print(f"  {f'ClosedLoop, one run (mean of {scalar_runs} measured)':<{width}} {t_scalar_run:8.3f} s   "
          f"{t_scalar_run / args.steps * 1e6:8.1f} us/step")
    print(f"  {f'ClosedLoop, {args.samples} runs (extrapolated: {args.samples} x that mean)':<{width}} "
          f"{t_scalar:8.1f} s")
    print(f"  speed-up: ClosedLoop {args.samples} runs / batch = {t_scalar / t_batch:.1f}")
    print(f"  the {scalar_runs} ClosedLoop runs against the batch: attitude to "
          f"{max(differences):.1e} relative (largest), firing sequences and counts "
          f"{'identical' if all(same_firings) else 'DIFFERENT'}; "
          f"{int(np.count_nonzero(result.finite))}/{args.samples} samples finite; median firings "
          f"{np.median(result.firing_count):.0f}, median peak root moment {np.median(result.peak_root_moment_1):.3g}")


if __name__ == "__main__":
    main()
