"""Benchmark: time per Co-Simulation step of the native (compiled C) plant FMU.

    python benchmarks/native_fmu.py [--satellite F.toml] [--modes 20] [--steps 20000]

The plant of the satellite (default ATS-D; ``--satellite`` a file of either
schema, e.g. examples/four_booms_3d.toml: 4 booms, 12 thrusters, 18 inputs,
six rigid-body blocks) with 20 flexible modes, stepped at dt = 0.1 s, in one
run, every input set and every output read (the value references read from
the FMU's modelDescription.xml):
  (a) the native FMU through fmpy (`FMU2Slave.doStep`, ctypes), doStep alone
      and set inputs + doStep + get outputs;
  (b) the native binary stepped by the C host (fmu/native/host.c) in a pure
      C loop: the real per-step cost (of the fastest batch of 10,000 steps:
      on a shared machine the others only add time), and the total time of
      one orbit (86,400 s at 10 Hz, 864,000 steps) of set + doStep + get;
      each the best of three runs;
  (c) the pythonfmu plant FMU (fmu/build.py) through fmpy, if it builds;
  (d) the numpy floor: the bare update x = Ad x + Bd u (dense, the exact ZOH
      matrices), and that update with the outputs y = C x.
Printed as microseconds per step and as ratios.  Target: (b)'s set + doStep +
get under 1 us per step, and one orbit in under a second: a PASS/FAIL line.
BLAS pinned to one thread.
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

from fmu.native import build_native_fmu, load_satellite  # noqa: E402
from statespace import Satellite, discretize, plant  # noqa: E402

DT = 0.1
ORBIT_STEPS = 864_000
ZETA = 1e-3
TARGET = 1e-6           # s per set + doStep + get in the C host


def open_slave(path, workdir, name):
    description = read_model_description(str(path))
    unzipped = extract(str(path), unzipdir=str(workdir / name))
    fmu = FMU2Slave(guid=description.guid, unzipDirectory=unzipped,
                    modelIdentifier=description.coSimulation.modelIdentifier, instanceName=name)
    fmu.instantiate()
    vr = {v.name: v.valueReference for v in description.modelVariables}
    return fmu, vr, description, Path(unzipped)


def bench_inputs(n):
    """The inputs of every timing: input i = 1e-3 (1, 0, 2)[i mod 3]; the loops with set + doStep + get flip the
    last one's sign at every step (host.c's `bench` does the same; the planar FMU: 1e-3, 0, +-2e-3)."""
    u = np.array([(1e-3, 0.0, 2e-3)[i % 3] for i in range(n)])
    last = u[-1] if u[-1] != 0 else 2e-3
    return u, last


def fmpy_times(fmu, vr, steps, inputs, outputs, integers=None):
    """(doStep alone, set + doStep + get) in s per step, through fmpy."""
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    for name, value in (integers or {}).items():
        fmu.setInteger([vr[name]], [value])
    fmu.exitInitializationMode()
    input_vrs = [vr[n] for n in inputs]
    output_vrs = [vr[n] for n in outputs]
    u, last = bench_inputs(len(inputs))
    values = [list(u[:-1]) + [last], list(u[:-1]) + [-last]]
    fmu.setReal(input_vrs, values[0])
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
            fmu.setReal(input_vrs, values[(k & 1) ^ 1])
            fmu.doStep(t, DT)
            fmu.getReal(output_vrs)
            t += DT
        clock["t"] = t

    return best_of(steps_only, 3) / steps, best_of(round_trips, 3) / steps


def numpy_times(system, steps):
    """(x = Ad x + Bd u, the same with y = C x) in s per step: the dense floor."""
    discrete = discretize(system, DT)
    ad, bd, c = (np.ascontiguousarray(m, dtype=float) for m in (discrete.A, discrete.B, discrete.C))
    u, _ = bench_inputs(bd.shape[1])

    def update():
        x = np.zeros(ad.shape[0])
        for _ in range(steps):
            x = ad @ x + bd @ u
        return x

    def update_and_outputs():
        x = np.zeros(ad.shape[0])
        for _ in range(steps):
            x = ad @ x + bd @ u
            y = c @ x
        return y

    return best_of(update, 3) / steps, best_of(update_and_outputs, 3) / steps


def host_times(unzipped, description, workdir, input_vrs, output_vrs):
    """The C host's (doStep s, round trip s, one-orbit s, steps it ran), or None without a C compiler."""
    compiler = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if not compiler:
        return None
    exe = workdir / "host"
    subprocess.run([compiler, "-std=c99", "-O2", f"-I{unzipped / 'sources'}", "-o", str(exe),
                    str(REPO / "fmu" / "native" / "host.c"), "-ldl", "-lm"], check=True)
    library = unzipped / "binaries" / "linux64" / f"{description.coSimulation.modelIdentifier}.so"
    runs = []
    for _ in range(3):
        out = subprocess.run([str(exe), "bench", str(library), description.guid, str(ORBIT_STEPS), repr(DT),
                              ",".join(map(str, input_vrs)), ",".join(map(str, output_vrs))],
                             env={}, capture_output=True, text=True, check=True).stdout
        fields = out.split("bench", 1)[1].split()
        values = dict(zip(fields[0::2], fields[1::2]))
        if (int(values["inputs"]), int(values["outputs"])) != (len(input_vrs), len(output_vrs)):
            raise RuntimeError(f"the C host set {values['inputs']} inputs and read {values['outputs']} outputs, "
                               f"expected {len(input_vrs)} and {len(output_vrs)}")
        runs.append((float(values["do_step_ns"]) * 1e-9, float(values["round_trip_ns"]) * 1e-9,
                     float(values["total_round_trip_s"]), int(values["steps"])))
    return tuple(min(column) for column in zip(*runs))


def pythonfmu_plant(workdir, satellite_file):
    try:
        from fmu.build import build_fmus
        return build_fmus(workdir / "pythonfmu", satellite=satellite_file)["flexsat_plant"], None
    except Exception as error:                         # noqa: BLE001 -- report and go on
        return None, f"{type(error).__name__}: {error}"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--satellite", metavar="F.toml", help="satellite file, either schema (default: ATS-D)")
    parser.add_argument("--modes", type=int, default=20)
    parser.add_argument("--steps", type=int, default=20_000, help="steps per timing through fmpy / numpy")
    args = parser.parse_args(argv)
    satellite = load_satellite(args.satellite) if args.satellite else Satellite.ats_d()
    system = plant(satellite.to_si(), modes=args.modes, zeta=ZETA)
    inputs, outputs = list(system.input_labels), list(system.output_labels)
    rigid = 2 if isinstance(satellite, Satellite) else 6
    rows = []
    with tempfile.TemporaryDirectory(prefix="flexsat_bench_") as tmp:
        workdir = Path(tmp)
        path = build_native_fmu(satellite, modes=args.modes, zeta=ZETA, out_dir=workdir / "native")
        fmu, vr, description, unzipped = open_slave(path, workdir, "native")
        described = ([v.name for v in description.modelVariables if v.causality == "input"],
                     [v.name for v in description.modelVariables if v.causality == "output"])
        if described != (inputs, outputs):
            raise RuntimeError("the native FMU's inputs and outputs are not the plant's")
        native_step, native_round = fmpy_times(fmu, vr, args.steps, inputs, outputs)
        fmu.terminate()
        fmu.freeInstance()
        host = host_times(unzipped, description, workdir, [vr[n] for n in inputs], [vr[n] for n in outputs])
        python_path, why = pythonfmu_plant(workdir, args.satellite)
        python_step = python_round = None
        if python_path is not None:
            fmu, vr, _, _ = open_slave(python_path, workdir, "pythonfmu")
            python_step, python_round = fmpy_times(fmu, vr, max(1, args.steps // 10), inputs, outputs,
                                                   {"n_modes": args.modes})
            fmu.terminate()
            fmu.freeInstance()
        bare, bare_outputs = numpy_times(system, args.steps)

    print(f"{satellite.name} plant, {rigid} rigid-body + {args.modes} flexible blocks ({system.nstates} states, "
          f"{len(inputs)} inputs, {len(outputs)} outputs), dt = {DT} s; time per Co-Simulation step")
    floor = host[0] if host else native_step
    rows.append(("native FMU, C host loop: doStep", host[0] if host else None))
    rows.append(("native FMU, C host loop: set + doStep + get", host[1] if host else None))
    rows.append(("native FMU via fmpy: doStep", native_step))
    rows.append(("native FMU via fmpy: set + doStep + get", native_round))
    rows.append(("pythonfmu plant FMU via fmpy: doStep", python_step))
    rows.append(("pythonfmu plant FMU via fmpy: set + doStep + get", python_round))
    rows.append(("numpy floor: x = Ad x + Bd u", bare))
    rows.append(("numpy floor: x = Ad x + Bd u, y = C x", bare_outputs))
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
        print(f"ratios: numpy (x, y) / C set + doStep + get = {bare_outputs / host[1]:.1f}; "
              f"fmpy doStep / C doStep = {native_step / host[0]:.1f}"
              + (f"; pythonfmu / native (fmpy doStep) = {python_step / native_step:.1f}" if python_step else ""))
        ok = host[1] < TARGET and host[2] < 1.0 and host[3] >= ORBIT_STEPS
        print(f"{'PASS' if ok else 'FAIL'}: C host set + doStep + get {host[1] * 1e6:.3f} us per step "
              f"(target < {TARGET * 1e6:g} us for {args.modes} modes), one orbit {host[2]:.3f} s (target < 1 s)")
    else:
        print("no C compiler: the C host timing is not available")


if __name__ == "__main__":
    main()
