"""Benchmark: time per Co-Simulation step of the native (compiled C) plant FMU.

    python benchmarks/native_fmu.py [--modes 20] [--steps 20000]

The ATS-D plant with 20 flexible modes (44 states), stepped at dt = 0.1 s, in
one run:
  (a) the native FMU through fmpy (`FMU2Slave.doStep`, ctypes), doStep alone
      and set inputs + doStep + get outputs;
  (b) the native binary stepped by the C host (fmu/native/host.c) in a pure
      C loop: the real per-step cost, and one orbit (86,400 s at 10 Hz,
      864,000 steps) of set + doStep + get;
  (c) the pythonfmu plant FMU (fmu/build.py) through fmpy, if it builds;
  (d) the bare numpy update x = Ad x + Bd u (dense, the exact ZOH matrices).
Printed as microseconds per step and as ratios.  Target: (b) under 1 us per
step, so that one orbit runs in under a second.  BLAS pinned to one thread.
"""

from timing import best_of  # importing timing pins BLAS to one thread

import argparse  # noqa: E402
import os  # noqa: E402
import shutil  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402

from fmu.native import build_native_fmu  # noqa: E402
from statespace import Satellite, discretize, plant  # noqa: E402
from statespace.signals import INPUTS, OUTPUTS  # noqa: E402

DT = 0.1
ORBIT_STEPS = 864_000


def open_slave(path, workdir, name):
    description = read_model_description(str(path))
    unzipped = extract(str(path), unzipdir=str(workdir / name))
    fmu = FMU2Slave(guid=description.guid, unzipDirectory=unzipped,
                    modelIdentifier=description.coSimulation.modelIdentifier, instanceName=name)
    fmu.instantiate()
    vr = {v.name: v.valueReference for v in description.modelVariables}
    return fmu, vr, description, Path(unzipped)


def fmpy_times(fmu, vr, steps, integers=None):
    """(doStep alone, set + doStep + get) in s per step, through fmpy."""
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    for name, value in (integers or {}).items():
        fmu.setInteger([vr[name]], [value])
    fmu.exitInitializationMode()
    inputs = [vr[n] for n in INPUTS]
    outputs = [vr[n] for n in OUTPUTS]
    fmu.setReal(inputs, [1e-3, 0.0, 2e-3])
    clock = {"t": 0.0}

    def steps_only():
        t = clock["t"]
        for _ in range(steps):
            fmu.doStep(t, DT)
            t += DT
        clock["t"] = t

    def round_trips():
        t = clock["t"]
        for k in range(steps):
            fmu.setReal(inputs, [1e-3, 0.0, 2e-3 if k & 1 else -2e-3])
            fmu.doStep(t, DT)
            fmu.getReal(outputs)
            t += DT
        clock["t"] = t

    return best_of(steps_only, 3) / steps, best_of(round_trips, 3) / steps


def numpy_time(system, steps):
    discrete = discretize(system, DT)
    ad, bd = np.ascontiguousarray(discrete.A), np.ascontiguousarray(discrete.B)
    u = np.array([1e-3, 0.0, 2e-3])

    def loop():
        x = np.zeros(ad.shape[0])
        for _ in range(steps):
            x = ad @ x + bd @ u
        return x

    return best_of(loop, 3) / steps


def host_times(unzipped, description, workdir):
    """The C host's (doStep s, round trip s, one-orbit s, steps it ran), or None without a C compiler."""
    compiler = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if not compiler:
        return None
    exe = workdir / "host"
    subprocess.run([compiler, "-std=c99", "-O2", f"-I{unzipped / 'sources'}", "-o", str(exe),
                    str(REPO / "fmu" / "native" / "host.c"), "-ldl", "-lm"], check=True)
    library = unzipped / "binaries" / "linux64" / f"{description.coSimulation.modelIdentifier}.so"
    best = None
    for _ in range(3):
        out = subprocess.run([str(exe), "bench", str(library), description.guid, str(ORBIT_STEPS), repr(DT)],
                             env={}, capture_output=True, text=True, check=True).stdout
        fields = out.split("bench", 1)[1].split()
        values = dict(zip(fields[0::2], fields[1::2]))
        result = (float(values["do_step_ns"]) * 1e-9, float(values["round_trip_ns"]) * 1e-9,
                  float(values["total_round_trip_s"]), int(values["steps"]))
        best = result if best is None or result[1] < best[1] else best
    return best


def pythonfmu_plant(workdir):
    try:
        from fmu.build import build_fmus
        return build_fmus(workdir / "pythonfmu")["flexsat_plant"], None
    except Exception as error:                         # noqa: BLE001 -- report and go on
        return None, f"{type(error).__name__}: {error}"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--modes", type=int, default=20)
    parser.add_argument("--steps", type=int, default=20_000, help="steps per timing through fmpy / numpy")
    args = parser.parse_args(argv)
    system = plant(Satellite.ats_d().to_si(), modes=args.modes, zeta=1e-3)
    rows = []
    with tempfile.TemporaryDirectory(prefix="flexsat_bench_") as tmp:
        workdir = Path(tmp)
        path = build_native_fmu(Satellite.ats_d(), modes=args.modes, out_dir=workdir / "native")
        fmu, vr, description, unzipped = open_slave(path, workdir, "native")
        native_step, native_round = fmpy_times(fmu, vr, args.steps)
        fmu.terminate()
        fmu.freeInstance()
        host = host_times(unzipped, description, workdir)
        python_path, why = pythonfmu_plant(workdir)
        python_step = python_round = None
        if python_path is not None:
            fmu, vr, _, _ = open_slave(python_path, workdir, "pythonfmu")
            python_step, python_round = fmpy_times(fmu, vr, max(1, args.steps // 10), {"n_modes": args.modes})
            fmu.terminate()
            fmu.freeInstance()
        bare = numpy_time(system, args.steps)

    print(f"ATS-D plant, {args.modes} flexible modes ({system.nstates} states), dt = {DT} s; "
          f"time per Co-Simulation step")
    floor = host[0] if host else native_step
    rows.append(("native FMU, C host loop: doStep", host[0] if host else None))
    rows.append(("native FMU, C host loop: set + doStep + get", host[1] if host else None))
    rows.append(("native FMU via fmpy: doStep", native_step))
    rows.append(("native FMU via fmpy: set + doStep + get", native_round))
    rows.append(("pythonfmu plant FMU via fmpy: doStep", python_step))
    rows.append(("pythonfmu plant FMU via fmpy: set + doStep + get", python_round))
    rows.append(("bare numpy update x = Ad x + Bd u", bare))
    print(f"  {'':50s} {'us/step':>10s} {'/ C doStep' if host else '/ fmpy doStep':>11s} {'/ numpy':>9s}")
    for label, seconds in rows:
        if seconds is None:
            print(f"  {label:50s} {'n/a':>10s}")
            continue
        print(f"  {label:50s} {seconds * 1e6:10.3f} {seconds / floor:10.1f}x {seconds / bare:8.2f}x")
    if python_path is None:
        print(f"  (the pythonfmu plant FMU is not available: {why})")
    if host:
        print(f"one orbit ({host[3]} steps of {DT} s, set + doStep + get) in the C host: {host[2]:.3f} s")
        ok = host[0] < 1e-6 and host[2] < 1.0 and host[3] >= ORBIT_STEPS
        print(f"target (< 1 us per step for {args.modes} modes, one orbit < 1 s): {'met' if ok else 'NOT met'}")
        if python_step:
            print(f"ratios: pythonfmu / native (fmpy doStep) = {python_step / native_step:.1f}; "
                  f"numpy / native C doStep = {bare / host[0]:.1f}; "
                  f"fmpy doStep / C doStep = {native_step / host[0]:.1f}")
    else:
        print("no C compiler: the C host timing is not available")


if __name__ == "__main__":
    main()
