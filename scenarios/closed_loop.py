"""ATS-D under attitude control: holding attitude against the thruster disturbance, and a small slew.

    python scenarios/closed_loop.py [--out DIR] [--modes N] [--zeta Z] [--bandwidth W]
        [--slew RAD] [--hours H] [--isp S] [--satellite FILE.toml] [--show]
        [--disturbance-force F] [--pwpf-gain K] [--pwpf-time-constant S] [--pwpf-on-threshold U]
        [--pwpf-hysteresis H] [--profile step|bang-coast-bang|smooth] [--max-rate R]
        [--max-acceleration A] [--actuator thrusters|wheel] [--wheel-inertia I] [--wheel-max-speed W]
        [--wheel-viscous-friction C] [--wheel-coulomb-friction T]

The PD controller is designed for the rigid inertia only and flown against
the flexible plant (N modes).  Its torque command drives a pulse-width
pulse-frequency modulator and a pair of on-off thrusters; the ATS-D
microthruster (a triangular wave at the first antisymmetric period, peak
--disturbance-force in the satellite's force unit, by default Frisch's
1 micropound: 1e-6 lb, or 4.448e-6 N for an SI satellite) disturbs the body
at the root of boom 1.  The slew's command follows --profile (a step, a
bang-coast-bang or the smooth versine profile of `controllers.slew`, within
--max-rate and --max-acceleration), and results.json gives the profile with
its acceleration spectrum at each of the plant's modes.  With --actuator
wheel a reaction wheel (`controllers.reaction_wheel`, torque limit
--max-torque) replaces modulator and thrusters, and results.json reports the
wheel's peak speed and momentum instead of the firings and the fuel.  The
plant steps with its exact zero-order-hold update.  Writes plots and results.json to --out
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

import numpy as np

from common import (OUTPUT_HELP, RUN_EPILOG, OneLineParser, OutputFolder, count, duration_hours, open_figures,
                    output_folder, real, satellite_file, save_figure, scenario_main, simulation_steps,
                    write_results)
from controllers.attitude import LinearController, discrete_controller, pd_controller
from controllers.closed_loop import ClosedLoop
from controllers.metrics import (firing_summary, limit_cycle, overshoot, peak_magnitude, propellant_mass,
                                 settling_time, steady_error)
from controllers.reaction_wheel import ReactionWheel
from controllers.sensors import Sensor
from controllers.slew import PROFILES, make_profile, modal_excitation
from controllers.thrusters import OnOffThruster, PWPFModulator, TorqueCommand, TriangularIntensity
from statespace import Satellite, natural_modes
from statespace.limits import MAX_MODES, MAX_SIMULATION_STEPS
from statespace.plant import plant
from statespace.units import US

DT = 0.1                       # s, controller and plant step
DISTURBANCE_PEAK_LB = 1e-6     # lb: Frisch's microthruster, 1 micropound (converted to the satellite's unit)
MAX_DISTURBANCE = 1e3          # satellite force units: far beyond any microthruster
PWPF = dict(gain=4.5, time_constant_s=1.0, on_threshold=0.45, hysteresis=0.36)
MAX_PWPF_GAIN = 1e3            # filter gain Km
MAX_PWPF_TIME_CONSTANT = 1e4   # s
MAX_RATE = 1.0                 # rad/s: slew profile limits, far beyond a large spacecraft's
MAX_ACCELERATION = 1.0         # rad/s^2
MAX_RATE_DEFAULT = 1e-5        # rad/s: the default profile's rate limit (ATS-D's slews are milliradians)
# the reaction wheel of --actuator wheel, satellite units (ATS-D scale: a small wheel of 2e-3 slug ft^2 at
# 600 rad/s stores 1.2 ft lb s, some hundred times a 5 mrad slew of ATS-D at the default bandwidth)
WHEEL = dict(inertia=2e-3, max_speed_rad_s=600.0, viscous_friction=1e-9, coulomb_friction=1e-7)
MAX_WHEEL_INERTIA = 1e3        # mass length^2
MAX_WHEEL_SPEED = 1e4          # rad/s (about 95,000 rpm)
NYQUIST = math.pi / DT         # rad/s: a discrete controller's bandwidth lies below it
MAX_TORQUE = 1e3               # satellite units: 1e7 times ATS-D's thrusters; refuses what would overflow
MAX_SENSOR_NOISE = 1.0         # rad: noise beyond a radian measures nothing
ISP = 70.0                     # s: cold-gas (nitrogen) thrusters, about 70 s; hydrazine about 220 s
MAX_ISP = 1e4                  # s: beyond any thruster, electric ones included
OWNED = ("closed_loop_hold.png", "closed_loop_slew.png", "results.json")


def frisch_disturbance(sat):
    """Frisch's 1 micropound in the force unit of `sat` (exactly 1e-6 for a US customary satellite)."""
    return DISTURBANCE_PEAK_LB * (US.n_per_force / sat.unit_system.n_per_force)


def slew_profile(args, slew):
    """The slew's command profile (`controllers.slew`), starting at t = 0."""
    return make_profile(args.profile, slew, args.max_rate, args.max_acceleration)


def pwpf_settings(args):
    """The modulator's settings as results.json holds them (the keys of `PWPF`)."""
    return dict(gain=args.pwpf_gain, time_constant_s=args.pwpf_time_constant, on_threshold=args.pwpf_on_threshold,
                hysteresis=args.pwpf_hysteresis)


def wheel_settings(args):
    """The reaction wheel's parameters (satellite units); its torque limit is --max-torque."""
    return dict(inertia=args.wheel_inertia, max_torque=args.max_torque, max_speed_rad_s=args.wheel_max_speed,
                viscous_friction=args.wheel_viscous_friction, coulomb_friction=args.wheel_coulomb_friction)


def fly(g, sat, args, slew):
    thruster_torque = args.max_torque
    pwpf = pwpf_settings(args)
    periods = natural_modes(sat, 2).period_s
    disturbance_period = float(periods[1])      # first antisymmetric mode
    controller = discrete_controller(pd_controller(sat.total_inertia, args.bandwidth, 0.7), DT)
    wheel = thrusters = None
    if args.actuator == "wheel":
        wheel = ReactionWheel(**wheel_settings(args))
        actuator = [wheel]
    else:
        thrusters = OnOffThruster(thrust=thruster_torque / (2 * max(sat.body_radius, 1e-9)),
                                  min_on_time_s=0.05, lever_arm=2 * max(sat.body_radius, 1e-9),
                                  sample_time_s=DT, output="torque")
        actuator = [TorqueCommand(thruster_torque), PWPFModulator(**pwpf), thrusters]
    blocks = [
        TriangularIntensity(args.disturbance_force, disturbance_period / 3, disturbance_period, output="thruster"),
        Sensor("attitude", noise_std=args.sensor_noise, seed=1),
        LinearController(controller, measurement="measured_attitude",
                         reference=slew_profile(args, slew) if slew else None, output="torque_command"),
        *actuator,
    ]
    loop = ClosedLoop(g, DT, blocks, record=["attitude", "rate", "torque", "wheel_speed" if wheel else "firing",
                                             "thruster", "root_moment_1", "root_moment_2", "tip_deflection_1"])
    steps = simulation_steps(args.hours, DT)
    result = loop.run(steps)
    # settled: within twice the modulator's dead band seen as attitude error
    # (Km E = U_on with E = Kp error / max torque), or 10% of the slew; a wheel has no dead band, and its
    # runs are measured against the band the thrusters would have, for comparison
    kp = sat.total_inertia * args.bandwidth**2
    dead_band = pwpf["on_threshold"] / pwpf["gain"] * thruster_torque / kp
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
    summary = {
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
    }
    if wheel is not None:
        summary.update({
            "wheel_peak_speed_rad_s": wheel.peak_speed_rad_s,
            "wheel_peak_momentum": wheel.peak_momentum,
            "wheel_final_speed_rad_s": wheel.speed_rad_s,
            "wheel_final_momentum": wheel.momentum,
            "momentum_unit": f"{sat.unit_system.moment} s",
        })
    else:
        firing = firing_summary(result["firing"], DT)
        summary.update({
            "total_impulse": thrusters.impulse,
            "firing_count": firing.firings,
            "on_time_s": firing.on_time_s,
            "duty_cycle": firing.duty_cycle,
            "specific_impulse_s": args.isp,
            "propellant_mass": propellant_mass(thrusters.impulse, args.isp, sat.unit_system.standard_gravity),
        })
    summary["disturbance_period_s"] = disturbance_period
    return result, summary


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


def time_axis(seconds):
    """(scale, unit) for a time axis spanning `seconds`: s up to 20 min, min up to 5 h, h beyond."""
    if seconds <= 1200:
        return 1.0, "s"
    if seconds <= 5 * 3600:
        return 60.0, "min"
    return 3600.0, "h"


def angle_axis(largest_rad):
    """(scale, unit) for angles up to `largest_rad`: arcsec below 0.05 deg (180 arcsec), else deg."""
    return (math.degrees(1) * 3600, "arcsec") if largest_rad < math.radians(0.05) else (math.degrees(1), "deg")


def plot(path, result, title, units, summary, command, dt=DT):
    """Attitude with its command and settling band, rate, the actuator's effort, the disturbance, root moments.

    `command`: the attitude command at each recorded time (rad).  A limit cycle at the end of the
    run is flagged on the attitude panel; thrusters show their cumulative angular impulse and duty
    cycle (a moving average over 100 steps) rather than the firings themselves.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    scale_t, unit_t = time_axis(float(result.time[-1] - result.time[0]))
    t = result.time / scale_t
    attitude = result["attitude"]
    scale_a, unit_a = angle_axis(float(max(np.max(np.abs(attitude)), np.max(np.abs(command)), 1e-12)))
    fig, axes = plt.subplots(5, 1, figsize=(8, 10), sharex=True,
                             gridspec_kw={"height_ratios": [2, 1, 1, 0.7, 1]})
    ax = axes[0]
    band = summary["settling_band_rad"]
    ax.fill_between(t, (command - band) * scale_a, (command + band) * scale_a, color="C2", alpha=0.15, lw=0,
                    label=f"settling band +-{band * scale_a:.3g} {unit_a}")
    ax.plot(t, command * scale_a, "k--", lw=0.8, label="command")
    ax.plot(t, attitude * scale_a, lw=0.8, label="attitude")
    if summary["settling_time_s"] is not None:
        ax.axvline(summary["settling_time_s"] / scale_t, color="C2", lw=0.8, ls=":",
                   label=f"settled at {summary['settling_time_s']:.0f} s")
    cycles = [c for c in (summary["limit_cycle"], summary["fast_limit_cycle"])
              if c.get("state") in ("sustained", "growing")]
    if cycles:
        c = cycles[0]
        ax.text(0.99, 0.05, f"{c['state']} limit cycle: {c['amplitude_rad'] * scale_a:.3g} {unit_a}, "
                            f"period {c['period_s']:.3g} s", transform=ax.transAxes, ha="right", fontsize=7,
                color="r", bbox={"facecolor": "w", "edgecolor": "r", "lw": 0.5})
    ax.set_ylabel(f"attitude ({unit_a})")
    ax.legend(fontsize=6, loc="upper right")
    axes[1].plot(t, result["rate"] * scale_a, lw=0.8)
    axes[1].set_ylabel(f"rate ({unit_a}/s)")
    ax = axes[2]
    if "firing" in result.signals.dtype.names:
        impulse = np.cumsum(np.abs(result["torque"])) * dt
        ax.plot(t, impulse, lw=0.8, color="C1")
        ax.set_ylabel(f"angular impulse\n({units.moment} s)", fontsize=8)
        duty = np.convolve(np.abs(result["firing"]), np.ones(100) / 100, mode="same")
        twin = ax.twinx()
        twin.plot(t, 100 * duty, lw=0.5, color="C4", alpha=0.7)
        twin.set_ylabel("duty cycle (%)", fontsize=8, color="C4")
    else:
        ax.plot(t, result["wheel_speed"], lw=0.8)
        ax.set_ylabel("wheel speed (rad/s)", fontsize=8)
    axes[3].plot(t, result["thruster"], lw=0.5, color="C3")
    axes[3].set_ylabel(f"disturbance\n({units.force})", fontsize=8)
    axes[4].plot(t, result["root_moment_1"], lw=0.6, label="boom 1")
    axes[4].plot(t, result["root_moment_2"], lw=0.6, label="boom 2")
    axes[4].set_ylabel(f"root moment\n({units.moment})", fontsize=8)
    axes[4].legend(fontsize=7)
    axes[4].set_xlabel(f"time ({unit_t})")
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
                        help=f"torque of the control thruster pair (with --actuator wheel: the wheel's torque "
                             f"limit), satellite units, in (0, {MAX_TORQUE:g}] (default: %(default)s)")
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
    parser.add_argument("--disturbance-force", metavar="F", type=real(0, MAX_DISTURBANCE, low_open=True),
                        help=f"peak force of the microthruster disturbance, in the satellite's force unit (lb for "
                             f"ATS-D and US customary files, N for SI ones), in (0, {MAX_DISTURBANCE:g}] "
                             f"(default: Frisch's 1 micropound, i.e. {DISTURBANCE_PEAK_LB:g} lb or "
                             f"{DISTURBANCE_PEAK_LB * US.n_per_force:.4g} N)")
    modulator = parser.add_argument_group("PWPF modulator (--actuator thrusters)")
    modulator.add_argument("--pwpf-gain", metavar="KM", type=real(0, MAX_PWPF_GAIN, low_open=True),
                           default=PWPF["gain"], help=f"filter gain Km, in (0, {MAX_PWPF_GAIN:g}] "
                                                      "(default: %(default)s)")
    modulator.add_argument("--pwpf-time-constant", metavar="S",
                           type=real(0, MAX_PWPF_TIME_CONSTANT, low_open=True, unit="s"),
                           default=PWPF["time_constant_s"],
                           help=f"filter time constant, s, in (0, {MAX_PWPF_TIME_CONSTANT:g}] (default: %(default)s)")
    modulator.add_argument("--pwpf-on-threshold", metavar="U", type=real(0, MAX_PWPF_GAIN, low_open=True),
                           default=PWPF["on_threshold"],
                           help="trigger's on threshold U_on, in (0, Km) (below the gain, else a full command "
                                "never fires) (default: %(default)s)")
    modulator.add_argument("--pwpf-hysteresis", metavar="H", type=real(0, MAX_PWPF_GAIN), default=PWPF["hysteresis"],
                           help="trigger's hysteresis h, in [0, U_on) (off threshold U_on - h > 0) "
                                "(default: %(default)s)")
    profile = parser.add_argument_group("slew profile")
    profile.add_argument("--profile", choices=sorted(PROFILES), default="step",
                         help="the slew's command: a step to --slew at t = 0, bang-coast-bang, or smooth (versine "
                              "acceleration pulses: continuous jerk, spectrum falling as w^-3) (default: %(default)s)")
    profile.add_argument("--max-rate", metavar="RAD_S", type=real(0, MAX_RATE, low_open=True, unit="rad/s"),
                         default=MAX_RATE_DEFAULT,
                         help=f"the profile's rate limit, rad/s, in (0, {MAX_RATE:g}] (default: %(default)s)")
    profile.add_argument("--max-acceleration", metavar="RAD_S2",
                         type=real(0, MAX_ACCELERATION, low_open=True, unit="rad/s^2"),
                         help=f"the profile's acceleration limit, rad/s^2, in (0, {MAX_ACCELERATION:g}] (default: "
                              "half --max-torque over the satellite's total inertia)")
    wheel = parser.add_argument_group("actuator")
    wheel.add_argument("--actuator", choices=("thrusters", "wheel"), default="thrusters",
                       help="PWPF-modulated on-off thrusters, or a reaction wheel (default: %(default)s)")
    wheel.add_argument("--wheel-inertia", metavar="I", type=real(0, MAX_WHEEL_INERTIA, low_open=True),
                       default=WHEEL["inertia"], help=f"wheel spin inertia, satellite units (slug ft^2 or kg m^2), in "
                                                      f"(0, {MAX_WHEEL_INERTIA:g}] (default: %(default)s)")
    wheel.add_argument("--wheel-max-speed", metavar="RAD_S", type=real(0, MAX_WHEEL_SPEED, low_open=True, unit="rad/s"),
                       default=WHEEL["max_speed_rad_s"],
                       help=f"wheel speed limit, rad/s, in (0, {MAX_WHEEL_SPEED:g}] (default: %(default)s, "
                            "about 5700 rpm)")
    wheel.add_argument("--wheel-viscous-friction", metavar="C", type=real(0, MAX_TORQUE),
                       default=WHEEL["viscous_friction"],
                       help=f"wheel viscous friction, torque per rad/s (satellite units), in [0, {MAX_TORQUE:g}] "
                            "(default: %(default)s)")
    wheel.add_argument("--wheel-coulomb-friction", metavar="T", type=real(0, MAX_TORQUE),
                       default=WHEEL["coulomb_friction"],
                       help="wheel Coulomb friction torque (satellite units), in [0, --max-torque) "
                            "(default: %(default)s)")
    args = parser.parse_args(argv)
    # the ranges that depend on another option, reported as argparse reports the others
    if not args.pwpf_on_threshold < args.pwpf_gain:
        parser.error(f"argument --pwpf-on-threshold: must be in (0, {args.pwpf_gain:g}) (below --pwpf-gain), "
                     f"got {args.pwpf_on_threshold:g}")
    if not args.pwpf_hysteresis < args.pwpf_on_threshold:
        parser.error(f"argument --pwpf-hysteresis: must be in [0, {args.pwpf_on_threshold:g}) (below "
                     f"--pwpf-on-threshold), got {args.pwpf_hysteresis:g}")
    if args.actuator == "wheel" and not args.wheel_coulomb_friction < args.max_torque:
        parser.error(f"argument --wheel-coulomb-friction: must be in [0, {args.max_torque:g}) (below --max-torque, "
                     f"so the wheel can start), got {args.wheel_coulomb_friction:g}")
    return args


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
    """The hold and the slew: figures and results.json into `out`; returns the figures.

    The defaults that depend on the satellite (--disturbance-force, --max-acceleration) are set in `args`.
    """
    if args.disturbance_force is None:
        args.disturbance_force = frisch_disturbance(sat)
    if args.max_acceleration is None:
        args.max_acceleration = 0.5 * args.max_torque / sat.total_inertia
    g = plant(sat, modes=args.modes, zeta=args.zeta)
    runs = {}
    figures = []
    for label, slew in (("hold", 0.0), ("slew", args.slew)):
        result, summary = fly(g, sat, args, slew)
        runs[label] = summary
        path = out / f"closed_loop_{label}.png"
        profile = f"{args.profile} " if slew and args.profile != "step" else ""
        actuator = "reaction wheel" if args.actuator == "wheel" else "PWPF thrusters"
        reference = slew_profile(args, slew) if slew else (lambda t: 0.0)
        command = np.array([reference(float(t)) for t in result.time])
        plot(path, result, f"{sat.name}: {label} ({profile + 'slew ' + format(slew, 'g') + ' rad, ' if slew else ''}"
                           f"PD {args.bandwidth:g} rad/s on the rigid inertia, {args.modes} modes, "
                           f"{actuator})", sat.unit_system, summary, command)
        figures.append(path)
        units = sat.unit_system
        settled = summary["settling_time_s"]
        if args.actuator == "wheel":
            spent = (f"wheel peak speed {summary['wheel_peak_speed_rad_s']:.3e} rad/s, peak momentum "
                     f"{summary['wheel_peak_momentum']:.3e} {summary['momentum_unit']}")
        else:
            spent = (f"impulse {summary['total_impulse']:.3e} {units.force} s ({summary['propellant_mass']:.3e} "
                     f"{units.mass} at {args.isp:g} s), {summary['firing_count']} firings")
        print(f"{label:>5}: peak root moment {summary['peak_root_moment_1']:.3e} / "
              f"{summary['peak_root_moment_2']:.3e} {units.moment}, "
              f"{'settling ' + format(settled, '.0f') + ' s' if settled is not None else summary['settling_note']}, "
              f"{spent}")
    results = {"satellite": sat.as_dict(), "modes": args.modes, "zeta": args.zeta, "dt_s": DT,
               "controller": {"type": "PD, Tustin", "bandwidth_rad_s": args.bandwidth, "damping": 0.7},
               "pwpf": pwpf_settings(args), "max_torque": args.max_torque, "specific_impulse_s": args.isp,
               "propellant_mass_unit": sat.unit_system.mass, "runs": runs,
               "figures": [p.name for p in figures],
               "disturbance_peak": args.disturbance_force, "disturbance_unit": sat.unit_system.force,
               "actuator": args.actuator,
               "profile": profile_summary(args, sat)}
    if args.actuator == "wheel":
        results["wheel"] = {**wheel_settings(args), "inertia_unit": sat.unit_system.inertia,
                            "torque_unit": sat.unit_system.moment}
    write_results(out / "results.json", results)
    return figures


def profile_summary(args, sat):
    """The slew's profile and its acceleration spectrum |A(w)| at each flexible mode of the plant.

    ``residual_rad`` = |A(w)| / w: the amplitude an undamped mode driven by the commanded angular
    acceleration (per unit of its participation) keeps after the profile (`controllers.slew`).
    """
    profile = slew_profile(args, args.slew)
    modes = natural_modes(sat, args.modes) if args.modes else None
    excitation = []
    if modes is not None:
        omega = modes.omega_rad_s
        spectrum = modal_excitation(profile, omega)
        # a body torque drives only the modes that turn the hub (effective inertia > 0: the antisymmetric ones)
        excitation = [{"n": int(n), "family": str(f), "omega_rad_s": float(w), "spectrum_rad_s": float(a),
                       "residual_rad": float(a / w), "effective_inertia": float(j)}
                      for n, f, w, a, j in zip(modes.n, modes.family, omega, spectrum, modes.effective_inertia)]
    return {**profile.as_dict(), "modal_excitation": excitation,
            "note": "spectrum_rad_s: |Fourier transform| of the commanded angular acceleration at the mode; "
                    "residual_rad: spectrum / omega, an undamped mode's amplitude after the profile; "
                    f"effective_inertia ({sat.unit_system.inertia}): the mode's share of the body's rotation, "
                    "0 for a mode a body torque does not drive"}


if __name__ == "__main__":
    sys.exit(main())
