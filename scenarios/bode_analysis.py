"""Bode analysis of ATS-D for attitude-control design: the rigid-body PD loop and a robust design beside it.

    python scenarios/bode_analysis.py [--out DIR] [--zeta Z] [--bandwidth W] [--satellite FILE.toml] [--show]

Plots the plant's torque -> attitude and thruster -> root_moment_1 responses
with 2, 6 and 20 flexible modes (exact modal evaluation on a grid that holds
every mode and anti-resonance), and the loop of a PD attitude controller
designed for the rigid inertia, with all its crossovers and margins.

For ATS-D that PD loop is fragile: the lightly damped antisymmetric modes
lift |L| above 1 where the derivative filter has already given back the
controller's phase lead, so the phase margin is set at a flexible crossover
(the scenario checks the PD loop against the targets first and says which
it is).  Beside it
the scenario presents a robust design, computed from the satellite by one
rule (`ROBUST_RULE`): the same PD with a second-order roll-off at
`ROLLOFF_FRACTION` x the first antisymmetric mode and notches at the first k
antisymmetric modes, k the fewest (0 to `MAX_NOTCHES`) that meet the targets
(`TARGETS`: phase margin >= 30 deg, every gain margin >= 6 dB, every
antisymmetric mode gain-stabilized, |L| < -6 dB at its frequency, closed loop
stable), also with every natural frequency 10 % low or high; the bandwidth
is stepped down by 1/sqrt(2) until some k does.  Both designs are
printed side by side with their Bode (loop), |S| and |T|, Nichols and
Nyquist plots, and the plant's poles and zeros, in the loop_plots/
subfolder.

Writes the figures and results.json (poles, zeros, crossovers, margins; the
robust design under "robust_design") to --out (default: out/bode_analysis),
replacing those of the previous run only when the run succeeds.
"""

import math
import sys

import numpy as np

from common import (OUTPUT_HELP, RUN_EPILOG, OneLineParser, OutputFolder, open_figures, output_folder, real,
                    satellite_file, save_figure, scenario_main, write_results)
from controllers.attitude import pd_controller
from statespace import Satellite, natural_modes
from statespace.bode import plot_bode
from statespace.frequency_equation import BoomBoundary, family_roots
from statespace.frequency_response import anti_resonances
from statespace.loop_analysis import analyze_loop
from statespace.loop_plots import critical_crossover, plot_loop as plot_loop_margins, plot_nichols, plot_nyquist, \
    plot_pole_zero, plot_sensitivity
from statespace.plant import plant

ORDERS = (2, 6, 20)
#: the loop plots of both designs and the plant's poles and zeros, in a subfolder of --out
LOOP_PLOTS = "loop_plots"
LOOP_FIGURES = tuple(f"{design}_{kind}.png" for design in ("fragile", "robust")
                     for kind in ("loop", "sensitivity", "nichols", "nyquist")) + ("plant_pole_zero.png",)
OWNED = ("bode_torque_attitude.png", "bode_thruster_root_moment.png", "loop_pd_attitude.png",
         *(f"{LOOP_PLOTS}/{name}" for name in LOOP_FIGURES), "results.json")

#: what the robust design must meet (a reviewer's usual minimum for a flexible spacecraft loop), on the
#: nominal plant and on plants whose natural frequencies are off by each of FREQUENCY_ERRORS
TARGETS = {"phase_margin_deg": 30.0, "gain_margin_db": 6.0, "antisymmetric_modal_gain_db": -6.0}
FREQUENCY_ERRORS = (-0.1, 0.1)
#: the roll-off corner, as a fraction of the first antisymmetric (torque-coupled) mode
ROLLOFF_FRACTION = 0.1
ROLLOFF_DAMPING = 0.7
#: notches tried on the first k antisymmetric modes, k = 0 .. MAX_NOTCHES (structural_filter's width and depth)
MAX_NOTCHES = 3
NOTCH_WIDTH, NOTCH_DEPTH = 0.5, 0.01
#: the bandwidths tried: the requested one, then down in steps of 1/sqrt(2), at most BANDWIDTH_STEPS times
#: (down to 1/256 of the requested bandwidth)
BANDWIDTH_STEPS = 16
ROBUST_RULE = (f"PD (rigid-inertia gains, damping 0.7, derivative filter 10 x bandwidth) x a second-order "
               f"roll-off (damping {ROLLOFF_DAMPING}) at {ROLLOFF_FRACTION:g} x the first antisymmetric mode "
               f"x notches (width {NOTCH_WIDTH:g}, depth {NOTCH_DEPTH:g}) at the first k antisymmetric modes; "
               f"the targets (phase margin >= {TARGETS['phase_margin_deg']:g} deg, every phase crossover >= "
               f"{TARGETS['gain_margin_db']:g} dB from |L| = 1, |L| < {TARGETS['antisymmetric_modal_gain_db']:g} dB "
               f"at every antisymmetric mode, closed loop stable) must hold on the nominal plant and with every "
               f"natural frequency off by " + " and ".join(f"{e:+.0%}" for e in FREQUENCY_ERRORS)
               + f"; the highest bandwidth (the requested one, then down in steps of 1/sqrt(2), at most "
               f"{BANDWIDTH_STEPS} steps) and at it the fewest notches (0..{MAX_NOTCHES}) that meet them")


def clamped_root_frequencies(satellite, count):
    """One boom clamped at the root with its tip mass: the exact zeros of torque -> attitude."""
    boundary = BoomBoundary("symmetric", satellite.tip_mass / satellite.boom_mass, math.inf)
    return family_roots(boundary, count=count)**2 * satellite.frequency_scale


def antisymmetric_numbers(modes):
    """Flexible mode numbers (1 = lowest: the numbering of LoopAnalysis.modal_margins) of the antisymmetric
    family, the modes torque -> attitude sees."""
    return [n + 1 for n, family in enumerate(modes.family) if family == "antisymmetric"]


def robust_controller(sat, bandwidth, first_antisymmetric, notches):
    """The robust design's controller: PD x roll-off at ROLLOFF_FRACTION x the first antisymmetric mode x notches."""
    import control
    from controllers.attitude import structural_filter
    k = pd_controller(sat.total_inertia, bandwidth, 0.7) * structural_filter(
        ROLLOFF_FRACTION * first_antisymmetric, ROLLOFF_DAMPING, tuple(notches), NOTCH_WIDTH, NOTCH_DEPTH)
    return control.tf(k, inputs=["attitude"], outputs=["torque"], name="robust_controller")


def worst_antisymmetric_mode(analysis, numbers):
    """The ModalMargin of largest |L| among the antisymmetric modes `numbers` (None if there is none)."""
    return max((m for m in analysis.modal_margins if m.n in numbers), key=lambda m: m.gain_db, default=None)


def design_checks(analysis, numbers):
    """Each target of TARGETS (and closed-loop stability): met or not."""
    worst = worst_antisymmetric_mode(analysis, numbers)
    return {"phase_margin": bool(analysis.phase_margin_deg >= TARGETS["phase_margin_deg"]),
            "gain_margin": all(abs(c.margin) >= TARGETS["gain_margin_db"] for c in analysis.phase_crossovers),
            "antisymmetric_modes_gain_stabilized": bool(
                worst is None or worst.gain_db < TARGETS["antisymmetric_modal_gain_db"]),
            "closed_loop_stable": bool(analysis.closed_loop_stable)}


def shifted_plants(sat, zeta):
    """{error: plant} with every natural frequency scaled by 1 + error (boom stiffness by (1 + error)^2)."""
    import dataclasses
    return {error: plant(dataclasses.replace(sat, boom_bending_stiffness=sat.boom_bending_stiffness * (1 + error)**2),
                         modes=ORDERS[-1], zeta=zeta, name=f"plant_{error:+.0%}") for error in FREQUENCY_ERRORS}


def design_robust(sat, modes, full, shifted, bandwidth, band):
    """The robust design by ROBUST_RULE.

    Returns
    -------
    dict
        controller, analysis (nominal), band, bandwidth, notches, shifted ({error: analysis} of the
        last candidate checked on the shifted plants), search (every candidate tried), met.
    """
    anti_w = modes.omega_rad_s[modes.family == "antisymmetric"]
    numbers = antisymmetric_numbers(modes)
    search, last = [], None
    for step in range(BANDWIDTH_STEPS + 1):
        w_c = bandwidth * 2**(-step / 2)
        # the rigid-body crossover stays inside the grid (analyze_loop also widens it where needed)
        loop_band = (min(band[0], 0.1 * w_c), band[1])
        shifted_band = (loop_band[0], loop_band[1] * (1 + max(FREQUENCY_ERRORS)))
        for k in range(min(MAX_NOTCHES, anti_w.size) + 1):
            controller = robust_controller(sat, w_c, anti_w[0], anti_w[:k])
            analysis = analyze_loop(full, controller, "attitude", "torque", band=loop_band)
            nominal = all(design_checks(analysis, numbers).values())
            worst = worst_antisymmetric_mode(analysis, numbers)
            entry = {"bandwidth_rad_s": w_c, "notches": k, "phase_margin_deg": analysis.phase_margin_deg,
                     "gain_margin_db": analysis.gain_margin_db,
                     "max_antisymmetric_modal_gain_db": None if worst is None else worst.gain_db,
                     "closed_loop_stable": analysis.closed_loop_stable, "met_nominal": nominal,
                     "met_with_frequency_errors": None}
            search.append(entry)
            if last is None or nominal:
                others = {error: analyze_loop(g, controller, "attitude", "torque", band=shifted_band)
                          for error, g in shifted.items()} if nominal else {}
                last = {"controller": controller, "analysis": analysis, "band": loop_band, "bandwidth": w_c,
                        "notches": anti_w[:k], "shifted": others, "search": search, "met": False}
            if nominal:
                entry["met_with_frequency_errors"] = all(all(design_checks(a, numbers).values())
                                                         for a in last["shifted"].values())
                if entry["met_with_frequency_errors"]:
                    last["met"] = True
                    return last
    return last


def design_summary(analysis, numbers):
    """The figures of merit of one design, for the side-by-side comparison."""
    worst = worst_antisymmetric_mode(analysis, numbers)
    critical = critical_crossover(analysis)
    crossings = [c.omega_rad_s for c in analysis.gain_crossovers]
    return {"phase_margin_deg": analysis.phase_margin_deg, "gain_margin_db": analysis.gain_margin_db,
            "delay_margin_s": analysis.delay_margin_s, "sensitivity_peak": analysis.sensitivity_peak,
            "sensitivity_peak_rad_s": analysis.sensitivity_peak_omega,
            "complementary_sensitivity_peak": analysis.complementary_sensitivity_peak,
            "complementary_sensitivity_peak_rad_s": analysis.complementary_sensitivity_peak_omega,
            "critical_crossover_rad_s": None if critical is None else critical.omega_rad_s,
            "gain_crossovers_rad_s": crossings,
            # the lowest crossover is the rigid-body one; every other is made by a flexible mode
            "flexible_gain_crossovers_rad_s": crossings[1:],
            "phase_crossovers_rad_s": [c.omega_rad_s for c in analysis.phase_crossovers],
            "max_antisymmetric_modal_gain_db": None if worst is None else worst.gain_db,
            "max_antisymmetric_modal_gain_mode": None if worst is None else worst.n,
            "closed_loop_stable": analysis.closed_loop_stable}


def why_fragile(analysis, numbers, zeta):
    """One sentence: where the PD loop's phase margin is set and why it is small."""
    critical = critical_crossover(analysis)
    if critical is None:
        return "|L| never crosses 1: the loop has no phase margin to speak of."
    rigid = analysis.gain_crossovers[0]
    if critical is rigid:
        return (f"Its phase margin of {critical.margin:.3g} deg is set at the rigid-body crossover "
                f"({rigid.omega_rad_s:.4g} rad/s).")
    anti = [m for m in analysis.modal_margins if m.n in numbers]
    mode = min(anti, key=lambda m: abs(math.log(m.omega_rad_s / critical.omega_rad_s)))
    return (f"Its phase margin of {critical.margin:.3g} deg is set not at the rigid-body crossover "
            f"({rigid.omega_rad_s:.4g} rad/s, {rigid.margin:.3g} deg) but at a flexible one, "
            f"{critical.omega_rad_s:.4g} rad/s beside antisymmetric mode {mode.n} ({mode.omega_rad_s:.4g} rad/s, "
            f"|L| {mode.gain_db:+.1f} dB there): the resonances, damped only by zeta = {zeta:g}, lift |L| above 1 "
            f"at {len(analysis.gain_crossovers) - 1} flexible crossovers, where the derivative filter has given back "
            f"the PD's phase lead and L's phase sits {critical.margin:.3g} deg from -180 deg.")


def print_comparison(fragile, robust, robust_label):
    rows = [("phase margin (deg)", "phase_margin_deg", ".3g"), ("gain margin (dB)", "gain_margin_db", ".3g"),
            ("delay margin (s)", "delay_margin_s", ".4g"), ("peak |S|", "sensitivity_peak", ".3g"),
            ("peak |T|", "complementary_sensitivity_peak", ".3g"),
            ("critical crossover (rad/s)", "critical_crossover_rad_s", ".4g"),
            ("max antisym. modal |L| (dB)", "max_antisymmetric_modal_gain_db", "+.1f")]

    def cell(value, fmt):
        return "inf" if value is None or (isinstance(value, float) and math.isinf(value)) else f"{value:{fmt}}"
    print(f"  {'':30s} {'fragile (PD)':>16s}   {robust_label}")
    for label, key, fmt in rows:
        print(f"  {label:30s} {cell(fragile[key], fmt):>16s}   {cell(robust[key], fmt)}")
    for label, key in (("gain crossovers", "gain_crossovers_rad_s"),
                       ("  of them flexible", "flexible_gain_crossovers_rad_s")):
        print(f"  {label:30s} {len(fragile[key]):>16d}   {len(robust[key])}")
    print(f"  {'closed loop (eigenvalues)':30s} {'stable' if fragile['closed_loop_stable'] else 'UNSTABLE':>16s}   "
          f"{'stable' if robust['closed_loop_stable'] else 'UNSTABLE'}")


def plot_loop(path, analysis, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax_mag, ax_phase) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    w, loop = analysis.omega, analysis.loop
    ax_mag.loglog(w, np.abs(loop), lw=1, label="|L| = |K P|")
    ax_mag.loglog(w, 1 / np.abs(1 + loop), lw=0.8, label="|S| = 1/|1 + L|")
    ax_mag.axhline(1.0, color="k", lw=0.5)
    phase = np.degrees(np.unwrap(np.angle(loop)))
    ax_phase.semilogx(w, phase, lw=1)
    for c in analysis.gain_crossovers:
        ax_mag.plot(c.omega_rad_s, 1.0, "ro", ms=3)
    for c in analysis.phase_crossovers:
        ax_mag.plot(c.omega_rad_s, c.gain, "bs", ms=3)
    ax_mag.set_ylabel("magnitude")
    ax_phase.set_ylabel("phase of L (deg)")
    ax_phase.set_xlabel("frequency (rad/s)")
    ax_mag.legend(fontsize=7)
    ax_mag.grid(True, which="both", lw=0.3)
    ax_phase.grid(True, which="both", lw=0.3)
    fig.suptitle(title, fontsize=9)
    save_figure(fig, path)


def parse_arguments(argv):
    """The options, each checked against its accepted range before any work."""
    parser = OneLineParser(description=__doc__.split("\n\n")[0], epilog=RUN_EPILOG)
    parser.add_argument("--out", type=output_folder, default="out/bode_analysis", help=OUTPUT_HELP)
    parser.add_argument("--zeta", type=real(0, 1, low_open=True, high_open=True), default=1e-3,
                        help="modal damping ratio, in (0, 1): undamped resonances have no finite peak to "
                             "plot (default: %(default)s)")
    parser.add_argument("--bandwidth", type=real(0, math.inf, low_open=True, unit="rad/s"), default=None,
                        help="rigid-body closed-loop bandwidth of the PD controller (the robust design starts "
                             "from it and lowers it until its targets are met), rad/s, inside the "
                             f"analysed band, 0.1 x the first mode to 1.5 x mode {ORDERS[-1]} (for ATS-D "
                             "0.000916 to 14.9 rad/s) (default: 0.003 for ATS-D, a third of the first mode, "
                             "to 3 digits, for another satellite)")
    parser.add_argument("--satellite", metavar="FILE.toml", type=satellite_file, help="satellite (default: ATS-D)")
    parser.add_argument("--show", action="store_true", help="open the figures when done")
    args = parser.parse_args(argv)
    args.sat = args.satellite if args.satellite is not None else Satellite.ats_d()
    args.modes = natural_modes(args.sat, ORDERS[-1])
    args.band = (0.1 * args.modes.omega_rad_s[0], 1.5 * args.modes.omega_rad_s[-1])
    if args.bandwidth is None:
        args.bandwidth = 0.003 if args.satellite is None else float(f"{args.modes.omega_rad_s[0] / 3:.3g}")
    low, high = (float(f"{edge:.3g}") for edge in args.band)      # the edges as the message shows them
    if not low <= args.bandwidth <= high:
        parser.error(f"argument --bandwidth: must be in [{low:g}, {high:g}] rad/s, the band analysed for "
                     f"{args.sat.name} (0.1 x its first mode to 1.5 x mode {ORDERS[-1]}), got {args.bandwidth:g}")
    return args


def analyze(args, sat, modes, band, out):
    """Plants, Bode plots, loop analysis; figures and results.json into `out`; returns the figures."""
    u = sat.unit_system
    plants = {f"{n} modes": plant(sat, modes=n, zeta=args.zeta, name=f"plant_{n}") for n in ORDERS}
    full = plants[f"{ORDERS[-1]} modes"]
    figures = []
    path = out / "bode_torque_attitude.png"
    plot_bode(plants, "attitude", "torque", path, band=band, rigid_inertia=sat.total_inertia,
              title=f"{sat.name}: torque ({u.moment}) -> attitude (rad), zeta = {args.zeta:g}")
    figures.append(path)
    path = out / "bode_thruster_root_moment.png"
    plot_bode(plants, "root_moment_1", "thruster", path, band=band,
              title=f"{sat.name}: thruster ({u.force}) -> root moment of boom 1 ({u.moment})")
    figures.append(path)

    controller = pd_controller(sat.total_inertia, args.bandwidth, 0.7)
    # analyze_loop widens the band by whole decades until it holds every gain crossover
    analysis = analyze_loop(full, controller, "attitude", "torque", band=band)
    pd_band = (float(analysis.omega[0]), float(analysis.omega[-1]))
    path = out / "loop_pd_attitude.png"
    plot_loop(path, analysis, f"{sat.name}: PD attitude loop, rigid bandwidth {args.bandwidth:g} rad/s, "
                              f"{ORDERS[-1]} modes")
    figures.append(path)

    anti = modes.family == "antisymmetric"
    zeros = anti_resonances(full, "attitude", "torque")
    clamped = clamped_root_frequencies(sat, zeros.size)
    print(f"{sat.name}: torque -> attitude, {ORDERS[-1]} flexible modes, zeta = {args.zeta:g}")
    print(f"  poles (antisymmetric modes), rad/s: {np.array2string(modes.omega_rad_s[anti], precision=5)}")
    print(f"  zeros (anti-resonances), rad/s:     {np.array2string(zeros, precision=5)}")
    print(f"  clamped-root boom frequencies:      {np.array2string(clamped, precision=5)}")
    print(f"PD controller, rigid bandwidth {args.bandwidth:g} rad/s, damping 0.7:")
    for c in analysis.gain_crossovers:
        print(f"  gain crossover  {c.omega_rad_s:10.5g} rad/s: phase {c.phase_deg:8.2f} deg, margin {c.margin:7.2f} deg")
    for c in analysis.phase_crossovers:
        print(f"  phase crossover {c.omega_rad_s:10.5g} rad/s: |L| {c.gain:10.4g}, margin {c.margin:7.2f} dB")
    print(f"  gain margin {analysis.gain_margin_db:.3g} dB, phase margin {analysis.phase_margin_deg:.3g} deg, "
          f"delay margin {analysis.delay_margin_s:.4g} s, peak |S| {analysis.sensitivity_peak:.3g} "
          f"at {analysis.sensitivity_peak_omega:.4g} rad/s; closed loop "
          f"{'stable' if analysis.closed_loop_stable else 'UNSTABLE'} (eigenvalues)")
    numbers = antisymmetric_numbers(modes)
    shifted_models = shifted_plants(sat, args.zeta)
    # the PD loop judged by the same targets, nominal and with the frequency errors: fragile or not
    pd_shifted_band = (pd_band[0], pd_band[1] * (1 + max(FREQUENCY_ERRORS)))
    pd_meets = all(design_checks(analysis, numbers).values()) and all(
        all(design_checks(analyze_loop(g, controller, "attitude", "torque", band=pd_shifted_band), numbers).values())
        for g in shifted_models.values())
    design = design_robust(sat, modes, full, shifted_models, args.bandwidth, band)
    robust_analysis, robust_band, robust_bandwidth = design["analysis"], design["band"], design["bandwidth"]
    notches, met, search = design["notches"], design["met"], design["search"]
    fragile_summary, robust_summary = design_summary(analysis, numbers), design_summary(robust_analysis, numbers)
    reason = why_fragile(analysis, numbers, args.zeta) if not pd_meets else (
        f"it is not: its phase margin of {analysis.phase_margin_deg:.3g} deg and every other target hold, also "
        f"with the natural frequencies {min(FREQUENCY_ERRORS):+.0%} and {max(FREQUENCY_ERRORS):+.0%}")
    shifted = [{"frequency_error": error, **design_summary(a, numbers),
                "met": all(design_checks(a, numbers).values())} for error, a in design["shifted"].items()]
    rolloff = ROLLOFF_FRACTION * modes.omega_rad_s[modes.family == "antisymmetric"][0]
    label = (f"{'robust' if met else 'best tried, targets NOT met'}: PD {robust_bandwidth:.3g} rad/s + roll-off "
             f"+ {len(notches)} notch{'' if len(notches) == 1 else 'es'}")
    print(f"Is the PD loop fragile? {'No, ' if pd_meets else 'Yes. '}{reason}")
    print(f"Robust design, by the rule: {ROBUST_RULE}.")
    verdict = ("targets met" if met else "targets NOT met by any candidate: shown, the last one meeting them on "
               "the nominal plant (else the first tried); see search in results.json")
    print(f"  bandwidth {robust_bandwidth:.4g} rad/s, roll-off {rolloff:.4g} rad/s, notches at "
          f"{np.array2string(np.asarray(notches), precision=5)} rad/s; {verdict} ({len(search)} candidates tried)")
    print_comparison(fragile_summary, robust_summary, label)
    for check in shifted:
        print(f"  robust design with natural frequencies {check['frequency_error']:+.0%}: phase margin "
              f"{check['phase_margin_deg']:.3g} deg, gain margin {check['gain_margin_db']:.3g} dB, max antisym. "
              f"modal |L| {check['max_antisymmetric_modal_gain_db']:+.1f} dB, closed loop "
              f"{'stable' if check['closed_loop_stable'] else 'UNSTABLE'}: "
              f"{'targets met' if check['met'] else 'targets NOT met'}")

    (out / LOOP_PLOTS).mkdir()
    loop_figures = []
    for name, result, what in (("fragile", analysis, f"PD, bandwidth {args.bandwidth:g} rad/s"),
                               ("robust", robust_analysis, label)):
        title = ("PD" if pd_meets else "fragile PD") if name == "fragile" else ("robust" if met else "candidate")
        head = f"{sat.name}, {title} design ({what}), {ORDERS[-1]} modes, zeta = {args.zeta:g}"
        loop_figures += [
            plot_loop_margins(result, out / LOOP_PLOTS / f"{name}_loop.png", f"{head}: loop L = K P",
                              modes=numbers),
            plot_sensitivity(result, out / LOOP_PLOTS / f"{name}_sensitivity.png", f"{head}: |S| and |T|"),
            plot_nichols(result, out / LOOP_PLOTS / f"{name}_nichols.png",
                         f"{head}: Nichols chart (arrows: increasing frequency)"),
            plot_nyquist(result, out / LOOP_PLOTS / f"{name}_nyquist.png",
                         f"{head}: Nyquist near -1, |L| clipped at 3"),
        ]
    loop_figures.append(plot_pole_zero(full, out / LOOP_PLOTS / "plant_pole_zero.png",
                                       f"{sat.name}: torque -> attitude poles and zeros, {ORDERS[-1]} modes, "
                                       f"zeta = {args.zeta:g}", output="attitude", input="torque"))
    loop_names = [f"{LOOP_PLOTS}/{p.name}" for p in loop_figures]
    figures += [out / name for name in loop_names]

    results = {
        "satellite": sat.as_dict(), "zeta": args.zeta, "orders": list(ORDERS),
        "poles_rad_s": {"symmetric": modes.omega_rad_s[~anti].tolist(),
                        "antisymmetric": modes.omega_rad_s[anti].tolist()},
        "zeros_torque_attitude_rad_s": zeros.tolist(),
        "clamped_root_frequencies_rad_s": clamped.tolist(),
        "controller": {"type": "PD with filtered derivative", "bandwidth_rad_s": args.bandwidth,
                       "damping": 0.7, "inertia": sat.total_inertia},
        "gain_crossovers": [vars(c) for c in analysis.gain_crossovers],
        "phase_crossovers": [vars(c) for c in analysis.phase_crossovers],
        "gain_margin_db": analysis.gain_margin_db, "phase_margin_deg": analysis.phase_margin_deg,
        "delay_margin_s": analysis.delay_margin_s, "sensitivity_peak": analysis.sensitivity_peak,
        "sensitivity_peak_rad_s": analysis.sensitivity_peak_omega,
        "modal_margins": [vars(m) for m in analysis.modal_margins],
        "closed_loop_stable": analysis.closed_loop_stable,
        "figures": [p.relative_to(out).as_posix() for p in figures],
        "robust_design": {
            "rule": ROBUST_RULE, "targets": TARGETS, "frequency_errors": list(FREQUENCY_ERRORS), "met_targets": met,
            "checks": design_checks(robust_analysis, numbers),
            "controller": {"type": "PD with filtered derivative, second-order roll-off and notches",
                           "bandwidth_rad_s": robust_bandwidth, "damping": 0.7, "derivative_filter": 10.0,
                           "inertia": sat.total_inertia, "rolloff_rad_s": rolloff,
                           "rolloff_fraction_of_first_antisymmetric_mode": ROLLOFF_FRACTION,
                           "rolloff_damping": ROLLOFF_DAMPING, "notches_rad_s": list(notches),
                           "notch_width": NOTCH_WIDTH, "notch_depth": NOTCH_DEPTH},
            "band_rad_s": list(robust_band), "antisymmetric_modes": numbers,
            "gain_crossovers": [vars(c) for c in robust_analysis.gain_crossovers],
            "phase_crossovers": [vars(c) for c in robust_analysis.phase_crossovers],
            **robust_summary,
            "modal_margins": [vars(m) for m in robust_analysis.modal_margins],
            "comparison": {"fragile": fragile_summary, "robust": robust_summary, "why_fragile": reason,
                           "pd_meets_targets": pd_meets},
            "frequency_error_checks": shifted,
            "search": search,
            "figures": loop_names,
        },
    }
    write_results(out / "results.json", results)
    return [p.relative_to(out) for p in figures]


@scenario_main
def main(argv=None):
    args = parse_arguments(argv)
    sat, modes, band = args.sat, args.modes, args.band
    with OutputFolder(args.out, OWNED) as out:
        figures = analyze(args, sat, modes, band, out)
    print(f"wrote {len(figures)} figures and results.json to {args.out}/")
    if args.show:
        open_figures([args.out / p for p in figures])
    return 0


if __name__ == "__main__":
    sys.exit(main())
