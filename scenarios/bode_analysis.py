"""Bode analysis of ATS-D for attitude-control design.

    python scenarios/bode_analysis.py [--out DIR] [--zeta Z] [--bandwidth W] [--satellite FILE.toml] [--show]

Plots the plant's torque -> attitude and thruster -> root_moment_1 responses
with 2, 6 and 20 flexible modes (exact modal evaluation on a grid that holds
every mode and anti-resonance), and the loop of a PD attitude controller
designed for the rigid inertia, with all its crossovers and margins.
Writes the figures and results.json (poles, zeros, crossovers, margins) to
--out (default: out/bode_analysis), replacing those of the previous run
only when the run succeeds.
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
from statespace.plant import plant

ORDERS = (2, 6, 20)
OWNED = ("bode_torque_attitude.png", "bode_thruster_root_moment.png", "loop_pd_attitude.png", "results.json")


def clamped_root_frequencies(satellite, count):
    """One boom clamped at the root with its tip mass: the exact zeros of torque -> attitude."""
    boundary = BoomBoundary("symmetric", satellite.tip_mass / satellite.boom_mass, math.inf)
    return family_roots(boundary, count=count)**2 * satellite.frequency_scale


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
    parser.add_argument("--bandwidth", type=real(0, math.inf, low_open=True, unit="rad/s"), default=0.003,
                        help="rigid-body closed-loop bandwidth of the PD controller, rad/s, inside the "
                             f"analysed band, 0.1 x the first mode to 1.5 x mode {ORDERS[-1]} (for ATS-D "
                             "0.000916 to 14.9 rad/s) (default: %(default)s)")
    parser.add_argument("--satellite", metavar="FILE.toml", type=satellite_file, help="satellite (default: ATS-D)")
    parser.add_argument("--show", action="store_true", help="open the figures when done")
    args = parser.parse_args(argv)
    args.sat = args.satellite if args.satellite is not None else Satellite.ats_d()
    args.modes = natural_modes(args.sat, ORDERS[-1])
    args.band = (0.1 * args.modes.omega_rad_s[0], 1.5 * args.modes.omega_rad_s[-1])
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
    analysis = analyze_loop(full, controller, "attitude", "torque", band=band)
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
        "figures": [p.name for p in figures],
    }
    write_results(out / "results.json", results)
    return figures


@scenario_main
def main(argv=None):
    args = parse_arguments(argv)
    sat, modes, band = args.sat, args.modes, args.band
    with OutputFolder(args.out, OWNED) as out:
        figures = analyze(args, sat, modes, band, out)
    print(f"wrote {len(figures)} figures and results.json to {args.out}/")
    if args.show:
        open_figures([args.out / p.name for p in figures])
    return 0


if __name__ == "__main__":
    sys.exit(main())
