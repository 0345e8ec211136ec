"""ATS-D under attitude control: holding attitude against the thruster disturbance, and a small slew.

    python scenarios/closed_loop.py [--out DIR] [--modes N] [--zeta Z] [--bandwidth W]
        [--slew RAD] [--hours H] [--satellite FILE.toml] [--show]

The PD controller is designed for the rigid inertia only and flown against
the flexible plant (N modes).  Its torque command drives a pulse-width
pulse-frequency modulator and a pair of on-off thrusters; the ATS-D
microthruster (1 micropound triangular wave at the first antisymmetric
period) disturbs the body at the root of boom 1.  The plant steps with its
exact zero-order-hold update.  Writes plots and results.json (peak root
moments, settling time, fuel as total impulse, firing count) to --out
(default out/closed_loop).
"""

import math
import sys

import numpy as np

from common import (OUTPUT_HELP, RUN_EPILOG, OneLineParser, OutputFolder, count, duration_hours, open_figures,
                    output_folder, real, satellite_file, save_figure, scenario_main, simulation_steps,
                    write_results)
from controllers.attitude import LinearController, discrete_controller, pd_controller
from controllers.closed_loop import ClosedLoop
from controllers.sensors import Sensor
from controllers.thrusters import OnOffThruster, PWPFModulator, TorqueCommand, TriangularIntensity
from statespace import Satellite, natural_modes
from statespace.limits import MAX_MODES, MAX_SIMULATION_STEPS
from statespace.plant import plant

DT = 0.1                       # s, controller and plant step
DISTURBANCE_PEAK = 1e-6        # force unit (lb for ATS-D): Frisch's microthruster
PWPF = dict(gain=4.5, time_constant_s=1.0, on_threshold=0.45, hysteresis=0.36)
NYQUIST = math.pi / DT         # rad/s: a discrete controller's bandwidth lies below it
MAX_TORQUE = 1e3               # satellite units: 1e7 times ATS-D's thrusters; refuses what would overflow
MAX_SENSOR_NOISE = 1.0         # rad: noise beyond a radian measures nothing
OWNED = ("closed_loop_hold.png", "closed_loop_slew.png", "results.json")


def settling_time(t, error, band):
    """First time after which |error| stays within `band` (inf if never)."""
    outside = np.nonzero(np.abs(error) > band)[0]
    if outside.size == 0:
        return 0.0
    if outside[-1] == error.size - 1:
        return math.inf
    return float(t[outside[-1] + 1])


def fly(g, sat, args, slew):
    thruster_torque = args.max_torque
    disturbance_period = float(natural_modes(sat, 2).period_s[1])      # first antisymmetric mode
    controller = discrete_controller(pd_controller(sat.total_inertia, args.bandwidth, 0.7), DT)
    thrusters = OnOffThruster(thrust=thruster_torque / (2 * max(sat.body_radius, 1e-9)),
                              min_on_time_s=0.05, lever_arm=2 * max(sat.body_radius, 1e-9),
                              sample_time_s=DT, output="torque")
    blocks = [
        TriangularIntensity(DISTURBANCE_PEAK, disturbance_period / 3, disturbance_period, output="thruster"),
        Sensor("attitude", noise_std=args.sensor_noise, seed=1),
        LinearController(controller, measurement="measured_attitude",
                         reference=(lambda t: slew) if slew else None, output="torque_command"),
        TorqueCommand(thruster_torque),
        PWPFModulator(**PWPF),
        thrusters,
    ]
    loop = ClosedLoop(g, DT, blocks, record=["attitude", "rate", "torque", "firing", "thruster",
                                             "root_moment_1", "root_moment_2", "tip_deflection_1"])
    steps = simulation_steps(args.hours, DT)
    result = loop.run(steps)
    # settled: within twice the modulator's dead band seen as attitude error
    # (Km E = U_on with E = Kp error / max torque), or 10% of the slew
    kp = sat.total_inertia * args.bandwidth**2
    dead_band = PWPF["on_threshold"] / PWPF["gain"] * thruster_torque / kp
    band = max(0.1 * abs(slew), 2 * dead_band)
    return result, {
        "slew_rad": slew,
        "duration_s": steps * DT,
        "peak_root_moment_1": float(np.max(np.abs(result["root_moment_1"]))),
        "peak_root_moment_2": float(np.max(np.abs(result["root_moment_2"]))),
        "peak_attitude_error_rad": float(np.max(np.abs(result["attitude"] - slew))),
        "settling_time_s": settling_time(result.time, result["attitude"] - slew, band),
        "settling_band_rad": band,
        "total_impulse": thrusters.impulse,
        "firing_count": thrusters.firings,
        "disturbance_period_s": disturbance_period,
    }


def plot(path, result, title, units):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = result.time / 3600
    fig, axes = plt.subplots(4, 1, figsize=(8, 8), sharex=True)
    axes[0].plot(t, result["attitude"], lw=0.8)
    axes[0].set_ylabel("attitude (rad)")
    axes[1].plot(t, result["rate"], lw=0.8)
    axes[1].set_ylabel("rate (rad/s)")
    axes[2].step(t, result["firing"], lw=0.5, where="post")
    axes[2].set_ylabel("firing")
    axes[3].plot(t, result["root_moment_1"], lw=0.6, label="boom 1")
    axes[3].plot(t, result["root_moment_2"], lw=0.6, label="boom 2")
    axes[3].set_ylabel(f"root moment ({units.moment})")
    axes[3].legend(fontsize=7)
    axes[3].set_xlabel("time (h)")
    for ax in axes:
        ax.grid(True, lw=0.3)
    fig.suptitle(title, fontsize=9)
    save_figure(fig, path)


def parse_arguments(argv):
    """The options, each checked against its accepted range before any work."""
    parser = OneLineParser(description=__doc__.split("\n\n")[0], epilog=RUN_EPILOG)
    parser.add_argument("--out", type=output_folder, default="out/closed_loop", help=OUTPUT_HELP)
    parser.add_argument("--modes", type=count(0, MAX_MODES), default=10,
                        help=f"flexible modes in the plant, 0 to {MAX_MODES} (default: %(default)s)")
    parser.add_argument("--zeta", type=real(0, 1, high_open=True), default=1e-3,
                        help="modal damping ratio, in [0, 1) (default: %(default)s)")
    parser.add_argument("--bandwidth", type=real(0, NYQUIST, low_open=True, high_open=True, unit="rad/s"),
                        default=0.002, help=f"rigid-body closed-loop bandwidth, rad/s, below the {NYQUIST:.4g} rad/s "
                                            f"Nyquist frequency of the {DT:g} s controller (default: %(default)s)")
    parser.add_argument("--max-torque", type=real(0, MAX_TORQUE, low_open=True), default=1e-4,
                        help=f"torque of the control thruster pair, satellite units, in (0, {MAX_TORQUE:g}] "
                             "(default: %(default)s)")
    parser.add_argument("--slew", type=real(-math.pi, math.pi, unit="rad"), default=5e-3,
                        help="slew angle, rad, in [-pi, pi] (default: %(default)s)")
    parser.add_argument("--sensor-noise", type=real(0, MAX_SENSOR_NOISE, unit="rad"), default=1e-6,
                        help=f"attitude sensor noise (standard deviation), rad, in [0, {MAX_SENSOR_NOISE:g}] "
                             "(default: %(default)s)")
    parser.add_argument("--hours", type=duration_hours(DT), default=3.0,
                        help=f"simulated time per run, at most {MAX_SIMULATION_STEPS} steps of {DT:g} s "
                             "(default: %(default)s)")
    parser.add_argument("--satellite", metavar="FILE.toml", type=satellite_file, help="satellite (default: ATS-D)")
    parser.add_argument("--show", action="store_true", help="open the figures when done")
    return parser.parse_args(argv)


@scenario_main
def main(argv=None):
    args = parse_arguments(argv)
    sat = args.satellite if args.satellite is not None else Satellite.ats_d()
    with OutputFolder(args.out, OWNED) as out:
        figures = fly_both(args, sat, out)
    print(f"wrote {len(figures)} figures and results.json to {args.out}/")
    if args.show:
        open_figures([args.out / p.name for p in figures])
    return 0


def fly_both(args, sat, out):
    """The hold and the slew: figures and results.json into `out`; returns the figures."""
    g = plant(sat, modes=args.modes, zeta=args.zeta)
    runs = {}
    figures = []
    for label, slew in (("hold", 0.0), ("slew", args.slew)):
        result, summary = fly(g, sat, args, slew)
        runs[label] = summary
        path = out / f"closed_loop_{label}.png"
        plot(path, result, f"{sat.name}: {label} ({'slew ' + format(slew, 'g') + ' rad, ' if slew else ''}"
                           f"PD {args.bandwidth:g} rad/s on the rigid inertia, {args.modes} modes, "
                           f"PWPF thrusters)", sat.unit_system)
        figures.append(path)
        print(f"{label:>5}: peak root moment {summary['peak_root_moment_1']:.3e} / "
              f"{summary['peak_root_moment_2']:.3e} {sat.unit_system.moment}, "
              f"settling {summary['settling_time_s']:.0f} s, impulse {summary['total_impulse']:.3e} "
              f"{sat.unit_system.force} s, {summary['firing_count']} firings")
    results = {"satellite": sat.as_dict(), "modes": args.modes, "zeta": args.zeta, "dt_s": DT,
               "controller": {"type": "PD, Tustin", "bandwidth_rad_s": args.bandwidth, "damping": 0.7},
               "pwpf": PWPF, "max_torque": args.max_torque, "runs": runs,
               "figures": [p.name for p in figures]}
    write_results(out / "results.json", results)
    return figures


if __name__ == "__main__":
    sys.exit(main())
