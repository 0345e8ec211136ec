"""Three-axis attitude control of any satellite: modes, Bode with cross-axis coupling, PD design, a slew on thrusters.

    python scenarios/three_axis.py [--satellite FILE.toml] [--out DIR] [--modes N] [--zeta Z]
        [--bandwidth W] [--slew X,Y,Z] [--seconds T] [--isp S] [--computation-delay] [--show]

For a satellite of either schema (default: examples/science_satellite.toml):

1. its first N exact flexible modes;
2. the Bode magnitude of torque -> attitude on all nine axis pairs (the
   off-diagonal ones are the cross-axis coupling of the booms and of a
   non-principal inertia), on a grid holding every modal frequency;
3. a PD controller per axis, designed for the rigid inertia that axis
   sees (1 / (J^-1)_ii about the centre of mass), with every crossover and
   margin of each axis' loop, and the stability of the three loops closed
   together on the flexible plant;
4. a slew to the commanded rotation vector flown on the satellite's own
   thrusters: the discrete controller (Tustin; with --computation-delay one
   more sample of delay), with each axis' margins of the sampled loop (exact
   sampled plant, every crossover up to Nyquist), thruster selection (minimum-effort non-negative forces for the
   commanded torque), one pulse-width pulse-frequency modulator and on-off
   thruster per jet, the plant stepped exactly (zero-order hold); its
   metrics (`controllers.metrics`): overshoot per axis, steady error,
   settling time to the band with a note saying why when there is none
   (a slew inside the dead band; a run ending outside the band or in a
   limit cycle), per axis the residual limit cycle of the attitude error
   (amplitude, period, state; ``fast_limit_cycle`` with what is slower than
   the first flexible mode taken off as trend), peak root moments and side
   force, firings, on-time and duty cycle per thruster, total impulse and
   propellant mass at --isp (default 70 s, cold gas).

Writes bode_torque_attitude.png, loops.png, slew.png and results.json to
--out (default out/three_axis), replacing those of the previous run only
when the run succeeds.
"""

import math
import sys
from pathlib import Path

import numpy as np

from common import (OUTPUT_HELP, RUN_EPILOG, OneLineParser, OutputFolder, count, open_figures, output_folder, real,
                    real_list, save_figure, scenario_main, write_results)
from controllers.attitude import discrete_controller, pd_controller
from controllers.closed_loop import ClosedLoop
from controllers.metrics import (firing_summary, limit_cycle, overshoot, peak_magnitude, propellant_mass,
                                 settling_time, steady_error)
from controllers.three_axis import ThreeAxisController, discrete_three_axis, three_axis_pd
from controllers.thruster_selection import ThrusterSelection, thruster_chain
from statespace.frequency_response import evaluate, frequency_grid
from statespace.general_plant import axis_inertias, first_torque_frequency
from statespace.limits import MAX_MODES, MAX_SIMULATION_STEPS
from statespace.loop_analysis import analyze_loop
from statespace.sampled_loop import analyze_sampled_loop
from statespace.plant import plant

AXES = ("x", "y", "z")
DT = 0.1                                   # s, controller sample time and plant step
NYQUIST = math.pi / DT
DAMPING = 0.7
#: second-order roll-off at this multiple of the bandwidth (None: none); at 3 it costs the rigid loop
#: most of its phase margin for a first mode 10 bandwidths up, so the flexible modes are left
#: phase-stabilized by the collocated PD
ROLLOFF = None
DERIVATIVE_FILTER = 10.0
PWPF = dict(gain=4.5, time_constant_s=1.0, on_threshold=0.45, hysteresis=0.36)
MIN_ON_TIME_S = 0.02
ISP = 70.0                                 # s: cold-gas (nitrogen) thrusters, about 70 s; hydrazine about 220 s
MAX_ISP = 1e4                              # s: beyond any thruster, electric ones included
DEFAULT_SATELLITE = Path(__file__).resolve().parents[1] / "examples" / "science_satellite.toml"
OWNED = ("bode_torque_attitude.png", "loops.png", "slew.png", "results.json")


def general_satellite_file(text):
    """Option type: a satellite file of either schema, as a `GeneralSatellite` with thrusters."""
    import argparse
    from common import one_line
    from statespace import GeneralSatellite, Satellite
    try:
        satellite = Satellite.from_toml(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(one_line(error)) from None
    if not isinstance(satellite, GeneralSatellite):
        raise argparse.ArgumentTypeError(
            f"{text}: a satellite of the paper's schema has no thrusters; write it with [[boom]] and "
            f"[[thruster]] tables (examples/ats_d_general.toml is ATS-D so written)")
    if not satellite.thrusters:
        raise argparse.ArgumentTypeError(f"{text}: the satellite has no [[thruster]] tables to fly the slew on")
    return satellite


def _decoupled(system):
    """`system` without the modal blocks that its inputs do not drive or its outputs do not see."""
    import control
    b, c = np.asarray(system.B, float), np.asarray(system.C, float)
    # relative to the strongest block: a block coupled at round-off (1e-17) is decoupled
    driven = np.abs(b[1::2]).max(axis=1)
    seen = (np.abs(c[:, 0::2]) + np.abs(c[:, 1::2])).max(axis=0)
    driven, seen = driven > 1e-12 * driven.max(), seen > 1e-12 * seen.max()
    keep = np.repeat(driven & seen, 2)
    return control.ss(system.A[np.ix_(keep, keep)], b[keep], c[:, keep], system.D)


def design(g, satellite, bandwidth, band, delay_steps=0):
    """Per-axis PD: each axis' continuous loop and the sampled loop that flies (Tustin at DT, zero-order
    hold, `delay_steps` of computation delay), and the three continuous loops closed together."""
    import control
    inertia = axis_inertias(satellite)
    axes = {}
    for i, a in enumerate(AXES):
        controller = pd_controller(float(inertia[i]), bandwidth, DAMPING, derivative_filter=DERIVATIVE_FILTER,
                                   rolloff_rad_s=None if ROLLOFF is None else ROLLOFF * bandwidth)
        analysis = analyze_loop(g, controller, output=f"attitude_{a}", input=f"torque_{a}", band=band)
        sampled = analyze_sampled_loop(g, discrete_controller(controller, DT), output=f"attitude_{a}",
                                       input=f"torque_{a}", delay_steps=delay_steps, low=band[0])
        axes[a] = (controller, analysis, sampled)
    # all three loops closed on the flexible plant (u = -K y); decoupled blocks would stay at their poles
    pair = _decoupled(g[[f"attitude_{a}" for a in AXES], [f"torque_{a}" for a in AXES]])
    mimo = control.append(*(control.ss(axes[a][0]) for a in AXES))
    closed = control.feedback(pair, mimo)
    poles = np.linalg.eigvals(np.asarray(control.ss(closed).A, float))
    return inertia, axes, bool(np.all(poles.real < 0)), float(poles.real.max())


def dead_band(selection, inertia, bandwidth):
    """The attitude error (rad, per axis) below which no thruster fires: the modulators' dead band.

    A modulator fires once its normalized command reaches U_on / K_m; the
    selection is positively homogeneous, so along axis i the torque that
    first gets there is (U_on / K_m) / max_k (f_k(e_i) / thrust_k), and the
    PD's proportional gain J_i w^2 turns it into an attitude error.
    """
    threshold = PWPF["on_threshold"] / PWPF["gain"]
    # a torque small enough that no thruster saturates: the selection is linear along a ray there
    probe = 1e-9 * float(np.min(selection.thrust))
    errors = []
    for i in range(3):
        unit = np.eye(3)[i]
        most = max(float(np.max(selection.select(sign * probe * unit).forces / selection.thrust)) / probe
                   for sign in (1, -1))
        errors.append(threshold / most / (inertia[i] * bandwidth**2))
    return np.array(errors)


def fly(g, satellite, inertia, bandwidth, slew, steps, delay=False, isp=ISP):
    """The slew on thrusters: the recorded run and its summary (propellant at specific impulse `isp`, s)."""
    continuous = three_axis_pd(inertia, bandwidth, DAMPING, derivative_filter=DERIVATIVE_FILTER,
                               rolloff_rad_s=None if ROLLOFF is None else ROLLOFF * bandwidth, gains="per_axis")
    controller = discrete_three_axis(continuous, DT, delay=delay)
    thrusters = satellite.thrusters
    selection = ThrusterSelection.from_satellite(satellite)
    chain = thruster_chain(selection, **PWPF, min_on_time_s=MIN_ON_TIME_S, sample_time_s=DT)
    blocks = [ThreeAxisController(controller, reference=lambda t: slew)] + chain
    booms = [b.name for b in satellite.booms]
    record = ([f"attitude_{a}" for a in AXES] + [f"rate_{a}" for a in AXES]
              + [f"torque_command_{a}" for a in AXES] + [f"side_force_{a}" for a in AXES]
              + [f"{b}_root_moment_{i}" for b in booms for i in (1, 2)]
              + [f"{t.name}_firing" for t in thrusters])
    result = ClosedLoop(g, DT, blocks, record=record).run(steps)
    attitude = np.column_stack([result[f"attitude_{a}"] for a in AXES])
    error = attitude - slew
    dead = dead_band(selection, inertia, bandwidth)
    # settled: within 10 % of the commanded rotation, or twice the modulators' dead band; a band holding
    # the initial error (the whole slew) says nothing (no settling time), a run that ends outside it has
    # not settled, and neither has one that ends in a limit cycle
    band = max(0.1 * float(np.linalg.norm(slew)), 2 * float(np.linalg.norm(dead)))
    settling = settling_time(result.time, error, band)
    cycles, fast = residual_cycles(result.time, error, dead, 2 * math.pi / first_torque_frequency(satellite))
    # a residual oscillation larger in the last window than in the one before it: a sampled loop going
    # unstable (or a limit cycle building up), whatever the band says
    growing = any(c["state"] == "growing" for c in (*cycles.values(), *fast.values()))
    settling, note = _settling(settling, cycles, fast, band)
    on_off = [block for block in chain if hasattr(block, "impulse")]
    firings = {t.name: firing_summary(result[f"{t.name}_firing"], DT) for t in thrusters}
    total_impulse = float(sum(block.impulse for block in on_off))
    window = cycles[AXES[0]]["window_s"] or DT
    steady = steady_error(result.time, error, window)
    summary = {
        "commanded_rotation_rad": list(slew),
        "duration_s": steps * DT,
        "final_error_rad": float(np.linalg.norm(error[-1])),
        # past the target, in the direction of the slew (for a component of 0: either way)
        "peak_overshoot_rad": overshoot(result.time, attitude, slew).tolist(),
        "settling_time_s": settling,
        "settling_note": note,
        "slew_inside_dead_band": settling is None,
        "residual_oscillation_rad": [cycles[a]["amplitude_rad"] for a in AXES],
        "residual_oscillation_growing": growing,
        "limit_cycle": cycles,
        "fast_limit_cycle": fast,
        "steady_error": {"window_s": steady.window_s, "mean_rad": steady.mean, "max_rad": steady.max,
                         "bias_rad": steady.bias.tolist()},
        "settling_band_rad": band,
        "dead_band_rad": dead.tolist(),
        "peak_root_moment": {b: float(max(peak_magnitude(np.column_stack([result[f"{b}_root_moment_{i}"]
                                                                          for i in (1, 2)]))))
                             for b in booms},
        "peak_side_force": peak_magnitude(np.column_stack([result[f"side_force_{a}"] for a in AXES]), norm=True),
        "impulse": {t.name: block.impulse for t, block in zip(thrusters, on_off)},
        "total_impulse": total_impulse,
        "firings": {name: f.firings for name, f in firings.items()},
        "on_time_s": {name: f.on_time_s for name, f in firings.items()},
        "duty_cycle": {name: f.duty_cycle for name, f in firings.items()},
        "specific_impulse_s": isp,
        "propellant_mass": propellant_mass(total_impulse, isp, satellite.unit_system.standard_gravity),
        "propellant_mass_unit": satellite.unit_system.mass,
    }
    return result, summary


def residual_cycles(time, error, dead, first_period):
    """Per axis, `limit_cycle` of the attitude error as results.json holds it: (whole, fast).

    Whole: the last quarter of the run against the quarter before (or three periods of the first flexible
    mode a torque excites, `first_period` s, when the run is long enough).  Fast: the last quarter with
    what is slower than `first_period` taken off as trend (the rigid-body motion, whose bandwidth is a
    tenth of that mode's frequency by default).  An oscillation within half an axis' dead band is the
    free flexible ringing the thrusters leave: not counted (its amplitude and period are still given).
    """
    duration = float(time[-1] - time[0])
    window = max(DT, min(duration / 2, max(duration / 4, 3 * first_period)))
    # (the moving average is defined half its length in from either end of the run, to a step)
    fast_window = max(DT, min(duration / 4, (duration - first_period) / 2 - DT))
    whole, fast = {}, {}
    for i, a in enumerate(AXES):
        whole[a] = _cycle(time, error[:, i], window, 0.5 * dead[i])
        fast[a] = _cycle(time, error[:, i], fast_window, 0.5 * dead[i], first_period)
    return whole, fast


def _cycle(time, signal, window, threshold, detrend_s=None):
    try:
        cycle = limit_cycle(time, signal, window, min_amplitude=threshold, detrend_s=detrend_s)
    except ValueError as reason:       # a run too short for two windows (or for the detrending)
        return {"state": None, "amplitude_rad": None, "period_s": None, "window_s": None,
                "threshold_rad": threshold, "detrend_s": detrend_s, "note": f"not measured: {reason}"}
    return {**cycle.as_dict("rad"), "threshold_rad": threshold, "detrend_s": detrend_s}


def _settling(settling, cycles, fast, band):
    """The settling time to report and a note saying why: inf when the run ends in a limit cycle."""
    found = [(a, c) for table in (cycles, fast) for a, c in table.items() if c["state"] in ("sustained", "growing")]
    # the same cycle of an axis seen on both scales (a fast cycle with no slow swing) is told once
    found = [(a, c) for i, (a, c) in enumerate(found)
             if not any(a == b and abs(c["period_s"] - d["period_s"]) <= 0.05 * d["period_s"] for b, d in found[:i])]
    ending = "; ".join(f"axis {a}: a {c['state']} limit cycle of amplitude {c['amplitude_rad']:.3g} rad, period "
                       f"{c['period_s']:.3g} s" for a, c in found)
    if settling is None:
        return None, (f"no settling time: the slew starts with its error inside the {band:.3g} rad band "
                      f"(the modulators' dead band), so there is no transient to settle"
                      + (f"; it ends in {ending}" if ending else ""))
    if settling == math.inf:
        return settling, "not settled: the run ends outside the band" + (f"; it ends in {ending}" if ending else "")
    if found:
        return math.inf, f"not settled: it ends in {ending} (inside the band from {settling:.1f} s on)"
    return settling, f"settled: inside the {band:.3g} rad band from {settling:.1f} s to the end, no limit cycle"


def plot_bode(path, g, band, title, units):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    pair = g[[f"attitude_{a}" for a in AXES], [f"torque_{a}" for a in AXES]]
    omega = frequency_grid(pair, band, points=1500)
    response = np.abs(evaluate(pair, omega))
    fig, axes = plt.subplots(3, 3, figsize=(10, 8), sharex=True, sharey=True)
    for i in range(3):
        for j in range(3):
            ax = axes[i, j]
            ax.loglog(omega, response[i, j], lw=0.8 if i == j else 0.6, color="C0" if i == j else "C1")
            ax.grid(True, which="both", lw=0.3)
            ax.set_title(f"torque_{AXES[j]} -> attitude_{AXES[i]}", fontsize=8)
            if j == 0:
                ax.set_ylabel(f"rad / ({units.moment})", fontsize=8)
            if i == 2:
                ax.set_xlabel("frequency (rad/s)", fontsize=8)
    fig.suptitle(title, fontsize=9)
    save_figure(fig, path)


def plot_loops(path, axes_design, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 3, figsize=(11, 6), sharex=True)
    for k, a in enumerate(AXES):
        analysis = axes_design[a][1]
        w, loop = analysis.omega, analysis.loop
        axes[0, k].loglog(w, np.abs(loop), lw=0.8, label="|L|")
        axes[0, k].loglog(w, 1 / np.abs(1 + loop), lw=0.6, label="|S|")
        axes[0, k].axhline(1.0, color="k", lw=0.5)
        for c in analysis.gain_crossovers:
            axes[0, k].plot(c.omega_rad_s, 1.0, "ro", ms=3)
        axes[1, k].semilogx(w, np.degrees(np.unwrap(np.angle(loop))), lw=0.8)
        axes[0, k].set_title(f"axis {a}: PM {analysis.phase_margin_deg:.1f} deg, "
                             f"GM {analysis.gain_margin_db:.1f} dB", fontsize=8)
        axes[1, k].set_xlabel("frequency (rad/s)")
        for ax in axes[:, k]:
            ax.grid(True, which="both", lw=0.3)
    axes[0, 0].set_ylabel("magnitude")
    axes[1, 0].set_ylabel("phase of L (deg)")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(title, fontsize=9)
    save_figure(fig, path)


def plot_slew(path, result, satellite, slew, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    units = satellite.unit_system
    t = result.time
    fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    for i, a in enumerate(AXES):
        axes[0].plot(t, result[f"attitude_{a}"], lw=0.8, color=f"C{i}", label=f"attitude_{a}")
        axes[0].axhline(slew[i], color=f"C{i}", lw=0.5, ls="--")
        axes[1].plot(t, result[f"rate_{a}"], lw=0.8, color=f"C{i}", label=f"rate_{a}")
    for boom in satellite.booms:
        moment = np.hypot(result[f"{boom.name}_root_moment_1"], result[f"{boom.name}_root_moment_2"])
        axes[2].plot(t, moment, lw=0.6, label=boom.name)
    for k, thruster in enumerate(satellite.thrusters):
        firing = result[f"{thruster.name}_firing"]
        on = t[firing > 0]
        axes[3].plot(on, np.full(on.size, k), "|", ms=4, color="k")
    axes[3].set_yticks(range(len(satellite.thrusters)))
    axes[3].set_yticklabels([th.name for th in satellite.thrusters], fontsize=6)
    axes[0].set_ylabel("attitude (rad)")
    axes[1].set_ylabel("rate (rad/s)")
    axes[2].set_ylabel(f"|root moment| ({units.moment})")
    axes[3].set_ylabel("firing")
    axes[3].set_xlabel("time (s)")
    for ax in axes[:3]:
        ax.legend(fontsize=7)
    for ax in axes:
        ax.grid(True, lw=0.3)
    fig.suptitle(title, fontsize=9)
    save_figure(fig, path)


def parse_arguments(argv):
    """The options, each checked against its accepted range before any work."""
    parser = OneLineParser(description=__doc__.split("\n\n")[0], epilog=RUN_EPILOG)
    parser.add_argument("--satellite", metavar="FILE.toml", type=general_satellite_file,
                        default=None, help=f"satellite with [[boom]] and [[thruster]] tables "
                                           f"(default: examples/{DEFAULT_SATELLITE.name})")
    parser.add_argument("--out", type=output_folder, default="out/three_axis", help=OUTPUT_HELP)
    parser.add_argument("--modes", type=count(1, MAX_MODES), default=12,
                        help=f"flexible modes in the plant, 1 to {MAX_MODES} (default: %(default)s)")
    parser.add_argument("--zeta", type=real(0, 1, low_open=True, high_open=True), default=1e-3,
                        help="modal damping ratio, in (0, 1) (default: %(default)s)")
    parser.add_argument("--bandwidth", type=real(0, NYQUIST / 10, low_open=True, unit="rad/s"), default=None,
                        help=f"rigid-body closed-loop bandwidth of each axis, rad/s, in (0, {NYQUIST / 10:.3g}] "
                             "(a tenth of the controller's Nyquist frequency); default a tenth of the first "
                             "flexible mode that a body torque excites")
    parser.add_argument("--slew", type=real_list(-0.5, 0.5, most=3), default=[0.1, -0.05, 0.08],
                        help="commanded rotation vector, rad, three comma-separated components in [-0.5, 0.5] "
                             "(default: 0.1,-0.05,0.08)")
    parser.add_argument("--seconds", type=real(DT, MAX_SIMULATION_STEPS * DT, unit="s"), default=None,
                        help=f"simulated time of the slew, s, in [{DT:g}, {MAX_SIMULATION_STEPS * DT:g}] "
                             "(default: 30 / bandwidth)")
    parser.add_argument("--isp", type=real(0, MAX_ISP, low_open=True, unit="s"), default=ISP,
                        help=f"specific impulse of the thrusters, s, in (0, {MAX_ISP:g}], for the propellant mass "
                             "(default: %(default)s, cold gas)")
    parser.add_argument("--computation-delay", action="store_true",
                        help=f"hold each torque command one more step ({DT:g} s of computation delay)")
    parser.add_argument("--show", action="store_true", help="open the figures when done")
    args = parser.parse_args(argv)
    if len(args.slew) != 3:
        parser.error(f"argument --slew: must be three comma-separated components, got {len(args.slew)}")
    if args.satellite is None:
        args.satellite = general_satellite_file(str(DEFAULT_SATELLITE))
    return args


@scenario_main
def main(argv=None):
    from statespace import natural_modes
    args = parse_arguments(argv)
    sat = args.satellite
    modes = natural_modes(sat, args.modes)
    slew = np.array(args.slew, float)
    g = plant(sat, modes=args.modes, zeta=args.zeta)
    first = first_torque_frequency(sat)
    bandwidth = args.bandwidth if args.bandwidth is not None else min(0.1 * first, NYQUIST / 10)
    seconds = args.seconds if args.seconds is not None else 30.0 / bandwidth
    steps = max(1, min(MAX_SIMULATION_STEPS, int(round(seconds / DT))))
    band = (0.1 * bandwidth, 1.5 * float(modes.omega_rad_s[-1]))
    inertia, axes_design, stable, slowest = design(g, sat, bandwidth, band, int(args.computation_delay))
    result, summary = fly(g, sat, inertia, bandwidth, slew, steps, delay=args.computation_delay, isp=args.isp)
    with OutputFolder(args.out, OWNED) as out:
        figures = [out / "bode_torque_attitude.png", out / "loops.png", out / "slew.png"]
        plot_bode(figures[0], g, band, f"{sat.name}: torque -> attitude, {args.modes} modes, zeta {args.zeta:g}",
                  sat.unit_system)
        plot_loops(figures[1], axes_design, f"{sat.name}: PD per axis, {bandwidth:.3g} rad/s on the rigid inertia")
        plot_slew(figures[2], result, sat, slew, f"{sat.name}: slew to {np.round(slew, 4).tolist()} rad on "
                                                 f"{len(sat.thrusters)} thrusters (PWPF), {args.modes} modes")
        write_results(out / "results.json", {
            "satellite": {"name": sat.name, "units": sat.units, "total_mass": sat.total_mass,
                          "centre_of_mass": sat.centre_of_mass.tolist(),
                          "inertia_about_centre_of_mass": sat.inertia_about_centre_of_mass.tolist(),
                          "thrusters": [t.name for t in sat.thrusters]},
            "modes": [{"n": int(m.n), "omega_rad_s": m.omega_rad_s, "frequency_hz": m.frequency_hz,
                       "effective_mass": m.effective_mass.tolist(),
                       "effective_inertia": m.effective_inertia.tolist()} for m in modes],
            "zeta": args.zeta, "dt_s": DT,
            "design": {"type": "PD per axis (derivative filter 10 x bandwidth), Tustin"
                               + (", one-sample computation delay" if args.computation_delay else ""),
                       "sampled_loops_stable": all(axes_design[a][2].closed_loop_stable for a in AXES),
                       "bandwidth_rad_s": bandwidth, "damping": DAMPING,
                       "axis_inertia": dict(zip(AXES, inertia.tolist())),
                       "three_loops_closed_stable": stable, "slowest_closed_loop_pole_real_part": slowest,
                       "axes": {a: _loop_summary(axes_design[a][1]) for a in AXES},
                       "sampled_axes": {a: _loop_summary(axes_design[a][2]) for a in AXES}},
            "pwpf": PWPF, "min_on_time_s": MIN_ON_TIME_S, "specific_impulse_s": args.isp,
            "slew": summary,
            "figures": [p.name for p in figures]})
    for a in AXES:
        _, analysis, sampled = axes_design[a]
        print(f"axis {a}: phase margin {analysis.phase_margin_deg:.1f} deg, gain margin "
              f"{analysis.gain_margin_db:.1f} dB, {len(analysis.gain_crossovers)} crossovers; sampled at {DT:g} s: "
              f"{sampled.phase_margin_deg:.1f} deg, {sampled.gain_margin_db:.1f} dB, delay margin "
              f"{sampled.delay_margin_s:.3g} s, {'stable' if sampled.closed_loop_stable else 'UNSTABLE'}")
    unstable = [a for a in AXES if not axes_design[a][2].closed_loop_stable]
    if unstable:
        print(f"warning: the sampled loop of axis {', '.join(unstable)} is unstable (eigenvalues of the discrete "
              f"closed loop): the slew will not settle there")
    if summary["residual_oscillation_growing"]:
        outcome = "the slew does not settle: its residual oscillation grows"
    elif summary["settling_time_s"] is None:
        outcome = "the slew lies inside the modulators' dead band (no settling time)"
    elif summary["settling_time_s"] == math.inf:
        outcome = f"the slew does not settle ({summary['settling_note'].removeprefix('not settled: ')})"
    else:
        outcome = f"slew settles in {summary['settling_time_s']:.1f} s"
    units = sat.unit_system
    print(f"three loops closed together: {'stable' if stable else 'UNSTABLE'}; {outcome} on "
          f"{summary['total_impulse']:.3g} {units.force} s ({summary['propellant_mass']:.3g} {units.mass} of "
          f"propellant at {args.isp:g} s)")
    print(f"wrote {len(figures)} figures and results.json to {args.out}/")
    if args.show:
        open_figures(figures)
    return 0


def _loop_summary(analysis):
    return {"gain_margin_db": analysis.gain_margin_db, "phase_margin_deg": analysis.phase_margin_deg,
            "delay_margin_s": analysis.delay_margin_s, "sensitivity_peak": analysis.sensitivity_peak,
            "sensitivity_peak_rad_s": analysis.sensitivity_peak_omega,
            "closed_loop_stable": analysis.closed_loop_stable,
            "gain_crossovers": [{"omega_rad_s": c.omega_rad_s, "phase_deg": c.phase_deg,
                                 "phase_margin_deg": c.margin} for c in analysis.gain_crossovers],
            "phase_crossovers": [{"omega_rad_s": c.omega_rad_s, "gain": c.gain, "gain_margin_db": c.margin}
                                 for c in analysis.phase_crossovers],
            "modal_margins": [{"mode": m.n, "omega_rad_s": m.omega_rad_s, "loop_gain_db": m.gain_db,
                               "loop_phase_deg": m.phase_deg, "distance_to_minus_one": m.distance_to_critical}
                              for m in analysis.modal_margins]}


if __name__ == "__main__":
    sys.exit(main())
