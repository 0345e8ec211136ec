"""Benchmark: time per macro step of the closed loop as FMUs, as an SSP run, and as a bare numpy loop.

    python benchmarks/cosim.py [--fmu-dir DIR] [--steps N]

The same loop (ATS-D plant with 10 flexible modes stepped exactly at
dt = 0.1 s, discrete PD controller, triangular thruster disturbance) is run
in the same process by

- the three-FMU Gauss-Seidel master (`fmu.master.cosimulate`, fmpy),
- the SSP file of the loop in fmpy's SSP master (`fmu.ssp.simulate`, Jacobi),
- python-control's `forced_response` on the interconnected loop (context),
- a bare numpy loop doing the same exact update (the floor).

Each is timed for a short and a long run; the difference over the extra
steps is the time per macro step (set-up -- extraction, instantiation,
python-control's interconnect -- cancels).  Printed per step and as ratios
to the floor.  The FMUs are built into a temporary folder unless --fmu-dir
is given.  BLAS pinned to one thread.
"""

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from controllers.attitude import discrete_controller, pd_controller  # noqa: E402
from controllers.thrusters import TriangularIntensity  # noqa: E402
from fmu.master import LoopSpec, cosimulate, open_fmu, python_control_loop  # noqa: E402
from statespace import discretize, plant  # noqa: E402


def best_of(function, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def per_step(run, short, long, repeats=3):
    """Seconds per step: (T(long) - T(short)) / (long - short), best of `repeats` each."""
    return (best_of(lambda: run(long), repeats) - best_of(lambda: run(short), repeats)) / (long - short)


def bare_loop(spec):
    g = discretize(plant(spec.satellite, modes=spec.n_modes, zeta=spec.zeta), spec.dt)
    k = discrete_controller(pd_controller(spec.inertia, spec.bandwidth, spec.damping,
                                          derivative_filter=spec.derivative_filter), spec.dt)
    ad, bd, c = np.asarray(g.A), np.asarray(g.B), np.asarray(g.C)
    ka, kb, kc, kd = np.asarray(k.A), np.asarray(k.B)[:, 0], np.asarray(k.C)[0], float(np.asarray(k.D)[0, 0])
    disturbance = TriangularIntensity(spec.peak, spec.rise_time, spec.period)

    def run(steps):
        d = disturbance.value(np.arange(steps) * spec.dt)
        x = np.zeros(ad.shape[0])
        xc = np.zeros(ka.shape[0])
        u = np.zeros(3)
        out = np.empty((steps, 9))
        for i in range(steps):
            y = c @ x
            e = y[0]
            u[0] = -(kc @ xc + kd * e)
            u[2] = d[i]
            xc = ka @ xc + kb * e
            out[i, :7] = y
            out[i, 7], out[i, 8] = u[0], u[2]
            x = ad @ x + bd @ u
        return out
    return run


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--fmu-dir", metavar="DIR", help="prebuilt FMUs (default: build into a temporary folder)")
    parser.add_argument("--steps", type=int, default=20_000, help="extra steps of the long runs (default: %(default)s)")
    args = parser.parse_args(argv)
    warnings.simplefilter("ignore")
    spec = LoopSpec.ats_d_hold()
    with tempfile.TemporaryDirectory(prefix="flexsat_cosim_bench_") as tmp:
        folder = Path(args.fmu_dir) if args.fmu_dir else None
        if folder is None:
            from fmu.build import build_fmus
            folder = Path(tmp) / "fmus"
            start = time.perf_counter()
            build_fmus(folder)
            print(f"built the FMUs in {time.perf_counter() - start:.1f} s")
        from fmu.ssp import simulate, write_ssp
        ssp = write_ssp(Path(tmp) / "closed_loop.ssp", folder, spec)
        fmus = {role: open_fmu(folder / f"flexsat_{role}.fmu") for role in ("plant", "controller", "thruster")}
        short, long = 1000, 1000 + args.steps
        try:
            t_fmu = per_step(lambda n: cosimulate(fmus, spec, n, progress=False), short, long)
        finally:
            for fmu in fmus.values():
                fmu.close()
        t_ssp = per_step(lambda n: simulate(ssp, n, spec.dt), short, long, repeats=2)
        t_control = per_step(lambda n: python_control_loop(spec, n), short, long)
        t_floor = per_step(bare_loop(spec), short, long)
    print(f"closed loop: ATS-D, {spec.n_modes} modes, dt = {spec.dt} s, PD {spec.bandwidth} rad/s; "
          f"time per macro step over {args.steps} steps")
    rows = [("three FMUs, Gauss-Seidel master (fmpy)", t_fmu), ("SSP file, fmpy SSP master (Jacobi)", t_ssp),
            ("python-control forced_response", t_control), ("bare numpy loop, same exact update", t_floor)]
    for label, seconds in rows:
        print(f"  {label:<42s} {seconds * 1e6:8.2f} us/step   {seconds / t_floor:6.1f} x floor")
    print(f"  SSP / three-FMU master: {t_ssp / t_fmu:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
