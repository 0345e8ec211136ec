"""ATS-D under attitude control: holding attitude against the thruster disturbance, and a small slew.

    python scenarios/closed_loop.py [--out DIR] [--modes N] [--zeta Z] [--bandwidth W]
        [--slew RAD] [--hours H] [--isp S] [--satellite FILE.toml] [--show]

The PD controller is designed for the rigid inertia only and flown against
the flexible plant (N modes).  Its torque command drives a pulse-width
pulse-frequency modulator and a pair of on-off thrusters; the ATS-D
microthruster (1 micropound triangular wave at the first antisymmetric
period) disturbs the body at the root of boom 1.  The plant steps with its
exact zero-order-hold update.  Writes plots and results.json to --out
(default out/closed_loop): per run the peak root moments; the overshoot,
steady error and settling time of the attitude error, with a note saying why
when there is none (a hold has no transient to settle; a run that ends in a
limit cycle has not settled); the residual limit cycle of the attitude error
(``limit_cycle``: amplitude, period, state, over the last quarter of the run
or three periods of the first flexible mode; ``fast_limit_cycle``: the same
with what is slower than the disturbance's period taken off as trend); and
the fuel as firings, on-time, duty cycle, total impulse and propellant mass
at --isp (default 70 s, cold gas).  The metrics and their definitions are
those of `controllers.metrics`.
"""

import math
import sys


from common import (OUTPUT_HELP, RUN_EPILOG, OneLineParser, OutputFolder, count, duration_hours, open_figures,
                    output_folder, real, satellite_file, save_figure, scenario_main, simulation_steps,
                    write_results)
from controllers.attitude import LinearController, discrete_controller, pd_controller
from controllers.closed_loop import ClosedLoop
from controllers.metrics import (firing_summary, limit_cycle, overshoot, peak_magnitude, propellant_mass,
                                 settling_time, steady_error)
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
ISP = 70.0                     # s: cold-gas (nitrogen) thrusters, about 70 s; hydrazine about 220 s
MAX_ISP = 1e4                  # s: beyond any thruster, electric ones included
OWNED = ("closed_loop_hold.png", "closed_loop_slew.png", "results.json")


def fly(g, sat, args, slew):
    thruster_torque = args.max_torque
    periods = natural_modes(sat, 2).period_s
    disturbance_period = float(periods[1])      # first antisymmetric mode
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
    error = result["attitude"] - slew
    # the residual oscillation: over the last quarter of the run against the quarter before, or three
    # periods of the first flexible mode when the run is long enough (ATS-D's is 686 s)
    duration = float(result.time[-1] - result.time[0])
    first_period = float(periods[0]) if args.modes else 0.0
    window = max(DT, min(duration / 2, max(duration / 4, 3 * first_period)))
    # an oscillation of the attitude error within half the dead band is below what the modulator
    # resolves (free flexible ringing, the ripple of a disturbance held at the dead band's edge)
    threshold = 0.5 * dead_band
    cycle = _residual_cycle(result.time, error, window, threshold)
    # and the fast one alone, over the last quarter: what is slower than the disturbance's period (the
    # first mode's swing, a drift) as trend (the moving average is defined half its length in from
    # either end of the run, to a step)
    fast = _residual_cycle(result.time, error, max(DT, min(duration / 4, (duration - disturbance_period) / 2 - DT)),
                           threshold, detrend_s=disturbance_period)
    settling, note = _settling(settling_time(result.time, error, band), (cycle, fast), slew, band, threshold)
    steady = steady_error(result.time, error, window)
    firing = firing_summary(result["firing"], DT)
    return result, {
        "slew_rad": slew,
        "duration_s": steps * DT,
        "peak_root_moment_1": peak_magnitude(result["root_moment_1"]),
        "peak_root_moment_2": peak_magnitude(result["root_moment_2"]),
        "peak_attitude_error_rad": peak_magnitude(error),
        "overshoot_rad": overshoot(result.time, result["attitude"], slew),
        "settling_time_s": settling,
        "settling_note": note,
        "settling_band_rad": band,
        "dead_band_rad": dead_band,
        "steady_error": {"window_s": steady.window_s, "mean_rad": steady.mean, "max_rad": steady.max,
                         "bias_rad": steady.bias},
        "limit_cycle": cycle,
        "fast_limit_cycle": fast,
        "total_impulse": thrusters.impulse,
        "firing_count": firing.firings,
        "on_time_s": firing.on_time_s,
        "duty_cycle": firing.duty_cycle,
        "specific_impulse_s": args.isp,
        "propellant_mass": propellant_mass(thrusters.impulse, args.isp, sat.unit_system.standard_gravity),
        "disturbance_period_s": disturbance_period,
    }


def _residual_cycle(time, error, window, threshold, detrend_s=None):
    """`limit_cycle` of the attitude error as results.json holds it, or why it was not measured."""
    try:
        cycle = limit_cycle(time, error, window, min_amplitude=threshold, detrend_s=detrend_s)
    except ValueError as reason:       # a run too short for two windows (or for the detrending)
        return {"state": None, "amplitude_rad": None, "period_s": None, "threshold_rad": threshold,
                "detrend_s": detrend_s, "note": f"not measured: {reason}"}
    return {**cycle.as_dict("rad"), "threshold_rad": threshold, "detrend_s": detrend_s}


def _settling(time, cycles, slew, band, threshold):
    """The settling time to report and why it is what it is: (seconds or None, note).

    A settling time is claimed only when the error starts outside the band, ends inside it and does
    not end in a limit cycle (a sustained or growing oscillation larger than `threshold`, in either of
    `cycles`, the entries of `_residual_cycle`).
    """
    found = [c for c in cycles if c["state"] in ("sustained", "growing")]
    # the same cycle seen on both scales (a fast cycle with no slow swing) is told once
    found = [c for i, c in enumerate(found)
             if not any(abs(c["period_s"] - d["period_s"]) <= 0.05 * d["period_s"] for d in found[:i])]
    ending = "; ".join(f"the error ends in a {c['state']} limit cycle of amplitude {c['amplitude_rad']:.3g} rad, "
                       f"period {c['period_s']:.3g} s" for c in found)
    if time is None:
        what = "a hold" if slew == 0 else f"the slew ({slew:g} rad)"
        return None, (f"no settling time: {what} starts with its error inside the {band:.3g} rad band, so there "
                      f"is no transient to settle" + (f"; {ending}" if ending else ""))
    if time == math.inf:
        return None, "not settled: the run ends outside the band" + (f"; {ending}" if ending else "")
    if found:
        return None, f"not settled: {ending} (inside the band from {time:.0f} s on)"
    return time, (f"settled: inside the {band:.3g} rad band from {time:.0f} s to the end, no limit cycle above "
                  f"{threshold:.3g} rad")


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
    parser.add_argument("--isp", type=real(0, MAX_ISP, low_open=True, unit="s"), default=ISP,
                        help=f"specific impulse of the thrusters, s, in (0, {MAX_ISP:g}], for the propellant mass "
                             "(default: %(default)s, cold gas)")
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
        units = sat.unit_system
        settled = summary["settling_time_s"]
        print(f"{label:>5}: peak root moment {summary['peak_root_moment_1']:.3e} / "
              f"{summary['peak_root_moment_2']:.3e} {units.moment}, "
              f"{'settling ' + format(settled, '.0f') + ' s' if settled is not None else summary['settling_note']}, "
              f"impulse {summary['total_impulse']:.3e} {units.force} s ({summary['propellant_mass']:.3e} "
              f"{units.mass} at {args.isp:g} s), {summary['firing_count']} firings")
    results = {"satellite": sat.as_dict(), "modes": args.modes, "zeta": args.zeta, "dt_s": DT,
               "controller": {"type": "PD, Tustin", "bandwidth_rad_s": args.bandwidth, "damping": 0.7},
               "pwpf": PWPF, "max_torque": args.max_torque, "specific_impulse_s": args.isp,
               "propellant_mass_unit": sat.unit_system.mass, "runs": runs,
               "figures": [p.name for p in figures]}
    write_results(out / "results.json", results)
    return figures


if __name__ == "__main__":
    sys.exit(main())
