"""The closed loops of a satellite run as three FMUs, compared with the project's own runs of the same loops.

    python scenarios/closed_loop_fmu.py [--satellite F.toml] [--out DIR] [--fmu-dir DIR] [--hours H]
        [--modes N] [--bandwidth W] [--slew X,Y,Z] [--no-ssp]

Without --satellite (or with a file of the paper's schema): the ATS-D (or
that satellite's) attitude hold and slew, below.  With a general satellite
(a file with [[boom]] and [[thruster]] tables, e.g.
examples/science_satellite.toml): its three-axis slew on its thrusters, as
``scenarios/three_axis.py`` flies it -- the per-axis PD on the rigid axis
inertias (bandwidth a tenth of the first flexible mode unless --bandwidth),
Tustin at dt = 0.1 s, the rotation-vector attitude error, thruster
selection, one PWPF modulator (4.5, 1 s, 0.45, 0.36) and on-off thruster
(minimum on-time 0.02 s) per thruster, the flexible plant (--modes modes,
zeta = 1e-3) -- to the rotation --slew (default 0.1,-0.05,0.08 rad) for
--hours (default 30 / bandwidth seconds).  It runs as the three FMUs built
for that satellite (``python -m fmu build --satellite F.toml``: the plant,
the three-axis controller and the thruster-chain FMU, connected by
variable name, `fmu.master.cosimulate` with a `fmu.master.ThreeAxisLoopSpec`)
and with `controllers.closed_loop.ClosedLoop` on the same blocks
(`fmu.master.closed_loop_reference`); both discretize exactly the same
way, so they agree to round-off.  Writes closed_loop_fmu_three_axis.png
(attitudes of both runs, the firings, their differences) and results.json
(the maximum absolute and relative difference of every signal, firings,
run times); no SSP run.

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
throughout.  A paper-schema --satellite runs these two loops on that
satellite (disturbance at its second mode's period, lever arm its body
diameter).
"""

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

from common import (OUTPUT_HELP, RUN_EPILOG, OneLineParser, OutputFolder, count, duration_hours, output_folder,
                    real, real_list, save_figure, scenario_main, simulation_steps, write_results)
from fmu.master import (ACTUATED_SIGNALS, FMUS, SIGNALS, LoopSpec, ThreeAxisLoopSpec, closed_loop_reference,
                        cosimulate, python_control_loop, relative_difference)
from statespace.limits import MAX_MODES, MAX_SIMULATION_STEPS

DT = LoopSpec.dt                 # s, the loops' macro step
NYQUIST = math.pi / DT           # rad/s: the discrete controller's bandwidth lies below it
HOURS = 3.0                      # h, the paper loops' default simulated time
SLEW = (0.1, -0.05, 0.08)        # rad, the three-axis loop's default rotation (scenarios/three_axis.py's)
AXES = ("x", "y", "z")
OWNED = ("closed_loop_fmu.png", "closed_loop_fmu_actuated.png", "closed_loop_fmu_three_axis.png", "closed_loop.ssp",
         "results.json")


def _label(spec):
    """The satellite's name in the figures' titles: ATS-D's is shortened."""
    name = spec.satellite.name
    return "ATS-D" if name.startswith("ATS-D") else name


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
    fig.suptitle(f"{_label(spec)} hold, {spec.n_modes} modes, PD {spec.bandwidth:g} rad/s, dt {spec.dt:g} s: "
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
    fig.suptitle(f"{_label(spec)} slew {spec.slew:g} rad, {spec.n_modes} modes, PD {spec.bandwidth:g} rad/s, PWPF "
                 f"thrusters {spec.max_torque:.3g} N m, dt {spec.dt:g} s: FMUs against ClosedLoop", fontsize=9)
    save_figure(fig, path)


def plot_three_axis(path, fmu_run, reference, spec):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = fmu_run.time
    names = spec.thruster_names
    booms = [b.name for b in spec.satellite.booms]
    fig, axes = plt.subplots(5, 1, figsize=(9, 12), sharex=True)
    for i, a in enumerate(AXES):
        name = f"attitude_{a}"
        axes[0].plot(t, reference[name], lw=1.6, color="0.75", label="ClosedLoop" if i == 0 else None)
        axes[0].plot(t, fmu_run[name], lw=0.7, color=f"C{i}", label=f"{name} (FMUs)")
        axes[0].axhline(spec.slew[i], color=f"C{i}", lw=0.4, ls="--")
    axes[0].set_ylabel("attitude (rad)")
    axes[0].legend(fontsize=7, loc="best")
    for boom in booms:
        moment = np.hypot(fmu_run[f"{boom}_root_moment_1"], fmu_run[f"{boom}_root_moment_2"])
        axes[1].plot(t, moment, lw=0.6, label=boom)
    axes[1].set_ylabel("|root moment| (N m, FMUs)")
    axes[1].legend(fontsize=7, loc="best")
    for k, name in enumerate(names):
        on = t[fmu_run[f"{name}_firing"] > 0]
        axes[2].plot(on, np.full(on.size, k), "|", ms=4, color="k")
    axes[2].set_yticks(range(len(names)))
    axes[2].set_yticklabels(names, fontsize=6)
    axes[2].set_ylabel("firing (FMUs)")
    for i, a in enumerate(AXES):
        name = f"attitude_{a}"
        axes[3].plot(t, fmu_run[name] - reference[name], lw=0.6, color=f"C{i}", label=name)
    axes[3].set_ylabel("attitude\nFMU - ClosedLoop (rad)", fontsize=8)
    axes[3].legend(fontsize=7, loc="best")
    for boom in booms:
        worst = np.maximum(*(np.abs(fmu_run[f"{boom}_root_moment_{i}"] - reference[f"{boom}_root_moment_{i}"])
                             for i in (1, 2)))
        axes[4].plot(t, worst, lw=0.6, label=boom)
    axes[4].set_ylabel("|root moment|\nFMU - ClosedLoop (N m)", fontsize=8)
    axes[4].legend(fontsize=7, loc="best")
    axes[4].set_xlabel("time (s)")
    for ax in axes:
        ax.grid(True, lw=0.3)
    fig.suptitle(f"{spec.satellite.name}: slew to {np.round(spec.slew, 4).tolist()} rad on {len(names)} thrusters "
                 f"(PWPF), {spec.n_modes} modes, PD {spec.bandwidth:.3g} rad/s, dt {spec.dt:g} s: three FMUs "
                 f"against ClosedLoop", fontsize=9)
    save_figure(fig, path)


def satellite_option(text):
    """Option type: a satellite file of either schema; a general one must have thrusters for the three-axis loop.

    Returns (satellite, path).
    """
    from common import one_line
    from fmu.build import thruster_fmu_problem
    from statespace import GeneralSatellite, Satellite
    from statespace.modes import check_satellite
    try:
        satellite = Satellite.from_toml(text)
        if not isinstance(satellite, GeneralSatellite):
            check_satellite(satellite)
    except ValueError as error:
        raise argparse.ArgumentTypeError(one_line(error)) from None
    if isinstance(satellite, GeneralSatellite):
        problem = thruster_fmu_problem(satellite.to_si())
        if problem:
            raise argparse.ArgumentTypeError(f"{text}: the three-axis loop flies on the satellite's thrusters, "
                                             f"but {problem}")
    return satellite, Path(text)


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
    parser.add_argument("--satellite", metavar="F.toml", type=satellite_option, default=None,
                        help="satellite file (default: ATS-D).  The paper's schema: the hold and slew loops on that "
                             "satellite; a general satellite ([[boom]] and [[thruster]] tables): its three-axis "
                             "slew on its thrusters, with the FMUs built for it")
    parser.add_argument("--out", type=output_folder, default="out/closed_loop_fmu", help=OUTPUT_HELP)
    parser.add_argument("--fmu-dir", metavar="DIR", type=fmu_folder,
                        help="use the FMUs in DIR instead of building them (for a general --satellite: built "
                             "with python -m fmu build --satellite for that satellite)")
    parser.add_argument("--hours", type=duration_hours(DT), default=None,
                        help=f"simulated time, at most {MAX_SIMULATION_STEPS} steps of {DT:g} s (default: {HOURS:g}; "
                             "for a general --satellite 30 / bandwidth seconds)")
    parser.add_argument("--modes", type=count(1, MAX_MODES), default=10,
                        help=f"flexible modes, 1 to {MAX_MODES}, the plant FMU's bound (default: %(default)s)")
    parser.add_argument("--bandwidth", type=real(0, NYQUIST, low_open=True, high_open=True, unit="rad/s"),
                        default=None, help=f"PD bandwidth on the rigid inertia, rad/s, below the {NYQUIST:.4g} "
                                           f"rad/s Nyquist frequency of the {DT:g} s controller (default: 0.002; "
                                           f"for a general --satellite a tenth of its first flexible mode, at most "
                                           f"{NYQUIST / 10:.3g})")
    parser.add_argument("--slew", type=real_list(-0.5, 0.5, most=3), default=None,
                        help="general --satellite only: commanded rotation vector, rad, three comma-separated "
                             "components in [-0.5, 0.5] (default: " + ",".join(f"{v:g}" for v in SLEW) + ")")
    parser.add_argument("--no-ssp", action="store_true", help="skip the SSP run (the paper's loops; the "
                                                              "three-axis loop has none)")
    args = parser.parse_args(argv)
    general = args.satellite is not None and _is_general(args.satellite[0])
    if args.slew is not None:
        if not general:
            parser.error("argument --slew: applies only with a general --satellite (the three-axis loop)")
        if len(args.slew) != 3:
            parser.error(f"argument --slew: must be three comma-separated components, got {len(args.slew)}")
    return args


def _is_general(satellite):
    from statespace import GeneralSatellite
    return isinstance(satellite, GeneralSatellite)


@scenario_main
def main(argv=None):
    args = parse_arguments(argv)
    if args.satellite is not None and _is_general(args.satellite[0]):
        return main_three_axis(args)
    bandwidth = 0.002 if args.bandwidth is None else args.bandwidth
    if args.hours is None:
        args.hours = HOURS
    if args.satellite is None:
        spec = LoopSpec.ats_d_hold(n_modes=args.modes, bandwidth=bandwidth)
        actuated = LoopSpec.ats_d_slew(n_modes=args.modes, bandwidth=bandwidth)
    else:
        spec = LoopSpec.paper_hold(args.satellite[0], n_modes=args.modes, bandwidth=bandwidth)
        actuated = LoopSpec.paper_slew(args.satellite[0], n_modes=args.modes, bandwidth=bandwidth)
    with OutputFolder(args.out, OWNED) as out:
        results = compare(args, spec, actuated, out)
    report(results)
    print(f"wrote closed_loop_fmu.png, closed_loop_fmu_actuated.png and results.json to {args.out}/")
    return 0


def main_three_axis(args):
    """The three-axis loop of a general --satellite: FMUs against ClosedLoop."""
    from fmu.build import configure_plant
    satellite, source = args.satellite
    configuration = None
    if not args.fmu_dir:                  # checked before any work: a bad --modes names the option
        configuration = configure_plant(satellite, args.modes, None,
                                        labels={"satellite": "--satellite", "modes": "--modes", "zeta": "--zeta"})
    spec = ThreeAxisLoopSpec(satellite.to_si(), n_modes=args.modes, bandwidth=args.bandwidth,
                             slew=tuple(args.slew) if args.slew is not None else SLEW)
    seconds = 30.0 / spec.bandwidth if args.hours is None else args.hours * 3600
    steps = max(1, min(MAX_SIMULATION_STEPS, int(round(seconds / spec.dt))))
    if args.fmu_dir:
        _check_built_for(args.fmu_dir, spec.satellite, source)
    with OutputFolder(args.out, OWNED) as out:
        results = compare_three_axis(args, spec, steps, configuration, source, out)
    difference = results["fmu_vs_closed_loop"]
    print(f"{spec.satellite.name}: {steps} steps of {spec.dt:g} s, {results['firing_count']} firings: FMUs "
          f"{results['timings_s']['fmu_loop_s']:.1f} s, ClosedLoop {results['timings_s']['closed_loop_s']:.1f} s")
    print(f"FMU vs ClosedLoop, max relative difference over {len(difference['max_relative_difference'])} signals: "
          f"{difference['largest_relative_difference']:.1e} ({difference['largest_relative_difference_signal']}); "
          f"firing sequences {'equal' if difference['firing_sequences_equal'] else 'DIFFER'}")
    print(f"wrote closed_loop_fmu_three_axis.png and results.json to {args.out}/")
    return 0


def _check_built_for(folder, satellite, source):
    """ValueError unless every FMU in `folder` carries `satellite` (SI): FMUs of another loop would not connect."""
    import json
    import zipfile
    from fmu.build import PLANT_RESOURCE
    from statespace import GeneralSatellite
    for name in FMUS.values():
        try:
            with zipfile.ZipFile(folder / name) as archive:
                document = json.loads(archive.read(f"resources/{PLANT_RESOURCE}"))
            built = GeneralSatellite.from_mapping(document["satellite"]) if document.get("schema") == "general" \
                else None
        except (KeyError, ValueError, OSError, zipfile.BadZipFile):
            built = None
        if built != satellite:
            raise ValueError(f"--fmu-dir {folder}: {name} is not built for the satellite of {source} (build the "
                             f"FMUs with python -m fmu build --out DIR --satellite {source})")


def compare_three_axis(args, spec, steps, configuration, source, out):
    """Build the FMUs (unless --fmu-dir), run the three-axis loop both ways; figure and results.json into `out`."""
    timings = {}
    if args.fmu_dir:
        fmu_dir = fmu_dir_shown = args.fmu_dir
    else:
        from fmu.build import BuildError, build_fmus
        fmu_dir, fmu_dir_shown = out / "fmus", args.out / "fmus"
        start = time.perf_counter()
        try:
            build_fmus(fmu_dir, satellite=configuration)
        except BuildError as error:
            raise ValueError(str(error)) from None
        timings["build_s"] = time.perf_counter() - start
    start = time.perf_counter()
    fmu_run = cosimulate(fmu_dir, spec, steps)
    timings["fmu_loop_s"] = time.perf_counter() - start
    start = time.perf_counter()
    reference, jets = closed_loop_reference(spec, steps)
    timings["closed_loop_s"] = time.perf_counter() - start
    signals = spec.signals
    relative = relative_difference(fmu_run, reference, signals)
    worst = max(relative, key=relative.get)
    firings = [f"{n}_firing" for n in spec.thruster_names]
    results = {
        "loop": "three-axis slew on thrusters (scenarios/three_axis.py)",
        "satellite": {"name": spec.satellite.name, "file": source.name, "thrusters": spec.thruster_names,
                      "booms": [b.name for b in spec.satellite.booms]},
        "satellite_si": spec.satellite.as_dict(), "n_modes": spec.n_modes, "zeta": spec.zeta, "dt_s": spec.dt,
        "steps": steps, "duration_s": steps * spec.dt, "slew_rad": list(spec.slew),
        "controller": {"type": "PD per axis on the rigid axis inertia, Tustin, rotation-vector error",
                       "bandwidth_rad_s": spec.bandwidth, "damping": spec.damping,
                       "derivative_filter": spec.derivative_filter,
                       "axis_inertia_kg_m2": dict(zip(AXES, spec.inertia))},
        "thrusters": {"pwpf": {"gain": spec.pwpf_gain, "time_constant_s": spec.pwpf_time_constant,
                               "on_threshold": spec.pwpf_on_threshold, "hysteresis": spec.pwpf_hysteresis},
                      "min_on_time_s": spec.min_on_time},
        "fmu_vs_closed_loop": {
            "max_abs_difference": {n: float(np.max(np.abs(fmu_run[n] - reference[n]))) for n in signals},
            "max_relative_difference": relative,
            "relative_means": "max |FMU - ClosedLoop| / max |ClosedLoop| (the absolute difference where ClosedLoop "
                              "is identically 0)",
            "largest_relative_difference": relative[worst], "largest_relative_difference_signal": worst,
            "firing_sequences_equal": bool(all(np.array_equal(fmu_run[n], reference[n]) for n in firings))},
        "firing_count": int(sum(jet.firings for jet in jets.values())),
        "firings": {name: jet.firings for name, jet in jets.items()},
        "total_impulse_N_s": float(sum(jet.impulse for jet in jets.values())),
        "final_attitude_rad": [float(reference[f"attitude_{a}"][-1]) for a in AXES],
        "peaks": {n: float(np.max(np.abs(reference[n]))) for n in signals},
        "fmu_dir": str(fmu_dir_shown), "figures": ["closed_loop_fmu_three_axis.png"],
        "timings_s": timings,
    }
    plot_three_axis(out / "closed_loop_fmu_three_axis.png", fmu_run, reference, spec)
    write_results(out / "results.json", results)
    return results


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
            if args.satellite is None:
                build_fmus(fmu_dir)
            else:                          # a paper-schema file: its plant FMU starts at its values
                build_fmus(fmu_dir, satellite=args.satellite[0], modes=args.modes)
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
