"""The ATS-D closed loops (attitude hold and slew) run as three FMUs, compared with the project's own runs.

    python scenarios/closed_loop_fmu.py [--out DIR] [--fmu-dir DIR] [--hours H] [--modes N]
        [--bandwidth W] [--no-ssp]

The actuated loop of ``scenarios/closed_loop.py`` in SI units: a slew of
5e-3 rad (the controller FMU's attitude_reference), the attitude sensor
(noise 1e-6 rad, seed 1) and the PD controller in the controller FMU, the
torque command through saturation at max_torque (1e-4 ft lb = 1.356e-4 N m),
the PWPF modulator (4.5, 1 s, 0.45, 0.36) and the on-off thruster pair
(minimum on-time 0.05 s, lever arm the body diameter) in the thruster FMU,
with the 1-micropound disturbance.  It runs as FMUs (`fmu.master.cosimulate`)
and with the project's fixed-step simulator `controllers.closed_loop.ClosedLoop`
on the same blocks (`fmu.master.closed_loop_reference`); figure
closed_loop_fmu_actuated.png.

The linear loop, the closed loop without its actuator chain: the PD
controller designed for the rigid inertia (bandwidth 0.002 rad/s, Tustin at
dt = 0.1 s) commands the body torque directly, against the flexible plant
(10 modes, zeta = 1e-3) disturbed at the root of boom 1 by the 1-micropound
triangular microthruster at the first antisymmetric period.  The loop runs

- as the plant, controller and thruster FMUs (built with ``python -m fmu
  build`` into OUT/fmus unless --fmu-dir is given) coupled by the
  Gauss-Seidel master `fmu.master.cosimulate`,
- as the python-control closed loop (`fmu.master.python_control_loop`:
  the same exact discretization, the same step),
- and, unless --no-ssp, as the SSP file of the loop (OUT/closed_loop.ssp)
  in fmpy's Jacobi SSP master, for comparison.

Writes closed_loop_fmu.png (attitude and root moment of both runs of the
linear loop and their difference), closed_loop_fmu_actuated.png (the same
for the actuated loop, with the firings) and results.json (maximum differences, run times) to --out
(default out/closed_loop_fmu), replacing those of the previous run (and
OUT/fmus, when it builds them) only when the run succeeds.  SI units
throughout.
"""

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

from common import (OUTPUT_HELP, RUN_EPILOG, OneLineParser, OutputFolder, count, duration_hours, output_folder,
                    real, save_figure, scenario_main, simulation_steps, write_results)
from fmu.master import (ACTUATED_SIGNALS, FMUS, SIGNALS, LoopSpec, closed_loop_reference, cosimulate,
                        python_control_loop, relative_difference)
from statespace.limits import MAX_MODES, MAX_SIMULATION_STEPS

DT = LoopSpec.dt                 # s, the loops' macro step
NYQUIST = math.pi / DT           # rad/s: the discrete controller's bandwidth lies below it
OWNED = ("closed_loop_fmu.png", "closed_loop_fmu_actuated.png", "closed_loop.ssp", "results.json")


def plot(path, fmu_run, reference, spec):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = fmu_run.time / 3600
    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    for ax, name, label in ((axes[0], "attitude", "attitude (rad)"), (axes[1], "root_moment_1", "root moment 1 (N m)")):
        ax.plot(t, reference[name], lw=1.6, color="0.7", label="python-control")
        ax.plot(t, fmu_run[name], lw=0.6, color="C0", label="FMUs (Gauss-Seidel)")
        ax.set_ylabel(label)
        ax.legend(fontsize=7, loc="upper right")
    for ax, name, unit in ((axes[2], "attitude", "rad"), (axes[3], "root_moment_1", "N m")):
        ax.plot(t, fmu_run[name] - reference[name], lw=0.6, color="C3")
        ax.set_ylabel(f"{name.replace('_', ' ')}\nFMU - python-control ({unit})", fontsize=8)
    axes[3].set_xlabel("time (h)")
    for ax in axes:
        ax.grid(True, lw=0.3)
    fig.suptitle(f"ATS-D hold, {spec.n_modes} modes, PD {spec.bandwidth:g} rad/s, dt {spec.dt:g} s: "
                 f"three FMUs against python-control", fontsize=9)
    save_figure(fig, path)


def plot_actuated(path, fmu_run, reference, spec):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = fmu_run.time / 3600
    fig, axes = plt.subplots(5, 1, figsize=(8, 11), sharex=True)
    for ax, name, label in ((axes[0], "attitude", "attitude (rad)"), (axes[1], "root_moment_1", "root moment 1 (N m)")):
        ax.plot(t, reference[name], lw=1.6, color="0.7", label="ClosedLoop (python)")
        ax.plot(t, fmu_run[name], lw=0.6, color="C0", label="FMUs (Gauss-Seidel)")
        ax.set_ylabel(label)
        ax.legend(fontsize=7, loc="upper right")
    axes[2].step(t, fmu_run["firing"], lw=0.5, where="post", color="C2")
    axes[2].set_ylabel("firing (FMU)")
    for ax, name, unit in ((axes[3], "attitude", "rad"), (axes[4], "root_moment_1", "N m")):
        ax.plot(t, fmu_run[name] - reference[name], lw=0.6, color="C3")
        ax.set_ylabel(f"{name.replace('_', ' ')}\nFMU - ClosedLoop ({unit})", fontsize=8)
    axes[4].set_xlabel("time (h)")
    for ax in axes:
        ax.grid(True, lw=0.3)
    fig.suptitle(f"ATS-D slew {spec.slew:g} rad, {spec.n_modes} modes, PD {spec.bandwidth:g} rad/s, PWPF "
                 f"thrusters {spec.max_torque:.3g} N m, dt {spec.dt:g} s: FMUs against ClosedLoop", fontsize=9)
    save_figure(fig, path)


def fmu_folder(text):
    """Option type: a folder holding the three FMUs of `fmu.master.FMUS`."""
    folder = Path(text)
    if not folder.is_dir():
        raise argparse.ArgumentTypeError(f"{folder} is not a folder")
    missing = [name for name in FMUS.values() if not (folder / name).is_file()]
    if missing:
        raise argparse.ArgumentTypeError(f"{folder} lacks {', '.join(missing)} (build with python -m fmu build)")
    return folder


def parse_arguments(argv):
    """The options, each checked against its accepted range before any work (before the FMUs are built)."""
    parser = OneLineParser(description=__doc__.split("\n\n")[0], epilog=RUN_EPILOG)
    parser.add_argument("--out", type=output_folder, default="out/closed_loop_fmu", help=OUTPUT_HELP)
    parser.add_argument("--fmu-dir", metavar="DIR", type=fmu_folder,
                        help="use the FMUs in DIR instead of building them")
    parser.add_argument("--hours", type=duration_hours(DT), default=3.0,
                        help=f"simulated time, at most {MAX_SIMULATION_STEPS} steps of {DT:g} s "
                             "(default: %(default)s)")
    parser.add_argument("--modes", type=count(1, MAX_MODES), default=10,
                        help=f"flexible modes, 1 to {MAX_MODES}, the plant FMU's bound (default: %(default)s)")
    parser.add_argument("--bandwidth", type=real(0, NYQUIST, low_open=True, high_open=True, unit="rad/s"),
                        default=0.002, help=f"PD bandwidth on the rigid inertia, rad/s, below the {NYQUIST:.4g} "
                                            f"rad/s Nyquist frequency of the {DT:g} s controller "
                                            "(default: %(default)s)")
    parser.add_argument("--no-ssp", action="store_true", help="skip the SSP run")
    return parser.parse_args(argv)


@scenario_main
def main(argv=None):
    args = parse_arguments(argv)
    spec = LoopSpec.ats_d_hold(n_modes=args.modes, bandwidth=args.bandwidth)
    actuated = LoopSpec.ats_d_slew(n_modes=args.modes, bandwidth=args.bandwidth)
    with OutputFolder(args.out, OWNED) as out:
        results = compare(args, spec, actuated, out)
    report(results)
    print(f"wrote closed_loop_fmu.png, closed_loop_fmu_actuated.png and results.json to {args.out}/")
    return 0


def report(results):
    """Print the run times and the largest differences."""
    timings, relative = results["timings_s"], results["fmu_vs_python_control"]["max_relative_difference"]
    relative_actuated = results["actuated"]["fmu_vs_closed_loop"]["max_relative_difference"]
    print(f"{results['steps']} steps of {results['dt_s']} s: FMUs {timings['fmu_loop_s']:.1f} s, python-control "
          f"{timings['python_control_s']:.1f} s")
    print(f"FMU vs python-control, max relative difference: attitude {relative['attitude']:.1e}, "
          f"root moment 1 {relative['root_moment_1']:.1e}, root moment 2 {relative['root_moment_2']:.1e}")
    print(f"actuated loop, FMU vs ClosedLoop, max relative difference: attitude "
          f"{relative_actuated['attitude']:.1e}, root moment 1 {relative_actuated['root_moment_1']:.1e}, "
          f"firing {relative_actuated['firing']:.1e} ({results['actuated']['firing_count']} firings)")
    if "ssp_vs_gauss_seidel" in results:
        ssp_rel = results["ssp_vs_gauss_seidel"]["max_relative_difference"]
        print(f"SSP (Jacobi) vs FMUs (Gauss-Seidel): attitude {ssp_rel['attitude']:.1e}, "
              f"root moment 1 {ssp_rel['root_moment_1']:.1e}")


def compare(args, spec, actuated, out):
    """Build the FMUs (unless --fmu-dir), run both loops both ways; figures and results.json into `out`.

    Returns the results (what results.json holds).
    """
    timings = {}
    if args.fmu_dir:
        fmu_dir = fmu_dir_shown = args.fmu_dir
    else:
        from fmu.build import BuildError, build_fmus
        fmu_dir, fmu_dir_shown = out / "fmus", args.out / "fmus"
        start = time.perf_counter()
        try:
            build_fmus(fmu_dir)
        except BuildError as error:
            raise ValueError(str(error)) from None
        timings["build_s"] = time.perf_counter() - start
    steps = simulation_steps(args.hours, spec.dt)
    start = time.perf_counter()
    fmu_run = cosimulate(fmu_dir, spec, steps)
    timings["fmu_loop_s"] = time.perf_counter() - start
    start = time.perf_counter()
    reference = python_control_loop(spec, steps)
    timings["python_control_s"] = time.perf_counter() - start
    relative = relative_difference(fmu_run, reference)
    start = time.perf_counter()
    fmu_actuated = cosimulate(fmu_dir, actuated, steps)
    timings["fmu_actuated_loop_s"] = time.perf_counter() - start
    start = time.perf_counter()
    reference_actuated, pair = closed_loop_reference(actuated, steps)
    timings["closed_loop_actuated_s"] = time.perf_counter() - start
    relative_actuated = relative_difference(fmu_actuated, reference_actuated, ACTUATED_SIGNALS)
    absolute = {n: float(np.max(np.abs(fmu_run[n] - reference[n]))) for n in SIGNALS}
    results = {
        "satellite_si": spec.satellite.as_dict(), "n_modes": spec.n_modes, "zeta": spec.zeta, "dt_s": spec.dt,
        "steps": steps, "duration_s": steps * spec.dt,
        "controller": {"type": "PD, Tustin", "bandwidth_rad_s": spec.bandwidth, "damping": spec.damping,
                       "derivative_filter": spec.derivative_filter, "inertia_kg_m2": spec.inertia},
        "disturbance": {"peak_N": spec.peak, "rise_time_s": spec.rise_time, "period_s": spec.period},
        "fmu_vs_python_control": {"max_abs_difference": absolute, "max_relative_difference": relative,
                                  "relative_means": "max |FMU - python-control| / max |python-control|"},
        "peaks": {n: float(np.max(np.abs(reference[n]))) for n in SIGNALS},
        "actuated": {
            "slew_rad": actuated.slew, "max_torque_N_m": actuated.max_torque,
            "pwpf": {"gain": actuated.pwpf_gain, "time_constant_s": actuated.pwpf_time_constant,
                     "on_threshold": actuated.pwpf_on_threshold, "hysteresis": actuated.pwpf_hysteresis},
            "min_on_time_s": actuated.min_on_time, "lever_arm_m": actuated.lever_arm,
            "sensor": {"noise_std_rad": actuated.noise_std, "seed": actuated.seed},
            "fmu_vs_closed_loop": {
                "max_abs_difference": {n: float(np.max(np.abs(fmu_actuated[n] - reference_actuated[n])))
                                       for n in ACTUATED_SIGNALS},
                "max_relative_difference": relative_actuated,
                "relative_means": "max |FMU - ClosedLoop| / max |ClosedLoop|",
                "firing_sequences_equal": bool(np.array_equal(fmu_actuated["firing"],
                                                              reference_actuated["firing"]))},
            "firing_count": pair.firings, "total_impulse_N_s": pair.impulse,
            "peaks": {n: float(np.max(np.abs(reference_actuated[n]))) for n in ACTUATED_SIGNALS},
        },
        "fmu_dir": str(fmu_dir_shown), "figures": ["closed_loop_fmu.png", "closed_loop_fmu_actuated.png"],
    }
    if not args.no_ssp:
        from fmu.ssp import simulate, write_ssp
        ssp = write_ssp(out / "closed_loop.ssp", fmu_dir, spec, stop_time=steps * spec.dt)
        start = time.perf_counter()
        jacobi = simulate(ssp, steps - 1, spec.dt)
        timings["ssp_s"] = time.perf_counter() - start
        results["ssp_vs_gauss_seidel"] = {
            "max_relative_difference": relative_difference(jacobi.signals, fmu_run.signals[1:]),
            "note": "fmpy's SSP master is Jacobi: one step of delay per connection; not the same discrete loop"}
        results["ssp_file"] = ssp.name
    results["timings_s"] = timings
    plot(out / "closed_loop_fmu.png", fmu_run, reference, spec)
    plot_actuated(out / "closed_loop_fmu_actuated.png", fmu_actuated, reference_actuated, actuated)
    write_results(out / "results.json", results)
    return results


if __name__ == "__main__":
    sys.exit(main())
