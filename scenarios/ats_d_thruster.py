"""Can the ATS-D microthruster buckle the booms?  (Frisch 1968, section 6)

Drives the satellite with the paper's triangular thruster intensity (peak
1 micropound, rise time one third of the period) at each of the first
natural periods, with viscous modal damping, and compares the steady-state
peak bending moment on the booms with the critical buckling moment.

    python scenarios/ats_d_thruster.py [--out DIR] [--zeta Z] [--modes N]
        [--buckling-moment M] [--satellite FILE.toml] [--show]

Writes figures and results.json to --out (default: out/ats_d_thruster),
replacing those of the previous run only when the run succeeds.
All moments are reported in ft lb and forces in lb, whatever the
satellite's own units.
"""

import argparse
import math
import sys
import time

import numpy as np

from common import (OUTPUT_HELP, RUN_EPILOG, OneLineParser, OutputFolder, count, open_figures, output_folder, real,
                    real_list, satellite_file, save_figure, scenario_main, write_results)
from statespace import Satellite, natural_modes
from statespace.finite_element import finite_element_modes
from statespace.forced_response import PeriodicResponse
from statespace.forcing import triangular_wave
from statespace.limits import MAX_MODES
from statespace.paper import TABLE_2
from statespace.resonance import critical_damping_ratio, resonance_survey, thruster_load

THRUSTER_PEAK_LB = 1e-6          # one micropound, Frisch section 6
RISE_FRACTION = 1 / 3            # t1 = t2 / 3
FE_ELEMENTS_PER_BOOM = 120       # the finite-element cross-check's mesh
MAX_RESONANCES = 4 * FE_ELEMENTS_PER_BOOM   # modes that mesh can give (finite_element_modes' own limit)
MAX_SWEEP = 20                   # damping ratios swept: each one is another resonance survey
OWNED = ("mode_*_shape_curvature.png", "figure_29_resonant_root_moments.png", "resonant_build_up_worst_mode.png",
         "results.json")


def parse_arguments(argv):
    """The options, each checked against its accepted range before any work."""
    parser = OneLineParser(description=__doc__.split("\n\n")[0], epilog=RUN_EPILOG,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=output_folder, default="out/ats_d_thruster", help=OUTPUT_HELP)
    parser.add_argument("--zeta", type=real(0, 1, low_open=True, high_open=True), default=1e-3,
                        help="viscous modal damping ratio of every mode, in (0, 1): an undamped mode driven "
                             "at resonance has no steady state (default: %(default)s)")
    parser.add_argument("--sweep-zeta", type=real_list(0, 1, low_open=True, high_open=True, most=MAX_SWEEP),
                        default="1e-3,1e-4,1e-5",
                        help=f"1 to {MAX_SWEEP} comma-separated damping ratios to sweep, each in (0, 1) "
                             "(default: %(default)s)")
    parser.add_argument("--modes", type=count(1, MAX_RESONANCES), default=10,
                        help=f"number of resonances examined, the first N modes, 1 to {MAX_RESONANCES} "
                             "(the finite-element cross-check's limit) (default: %(default)s)")
    parser.add_argument("--model-modes", type=count(1, MAX_MODES), default=40,
                        help=f"flexible modes summed for the total moment, --modes to {MAX_MODES} "
                             "(default: %(default)s)")
    parser.add_argument("--buckling-moment", type=real(0, math.inf, low_open=True, unit="ft lb"), default=1.0,
                        help="critical buckling moment of a boom, ft lb (default: %(default)s)")
    parser.add_argument("--satellite", metavar="FILE.toml", type=satellite_file,
                        help="any satellite described in TOML (default: ATS-D, Frisch Table 1)")
    parser.add_argument("--show", action="store_true", help="open the figures when done")
    args = parser.parse_args(argv)
    if args.model_modes < args.modes:
        parser.error(f"argument --model-modes: must be >= --modes ({args.modes}), got {args.model_modes}")
    args.sweep = args.sweep_zeta
    return args


def modes_report(satellite, modes, is_ats_d):
    """Rows of the Table 2 comparison, with the finite-element cross-check."""
    fe = finite_element_modes(satellite, len(modes), elements_per_boom=FE_ELEMENTS_PER_BOOM)
    rows = []
    for i, mode in enumerate(modes):
        paper = TABLE_2[i] if is_ats_d and i < len(TABLE_2) else None
        same_family = fe.lambda_L0[fe.family == mode.family]
        index = int(np.sum(modes.family[:i] == mode.family))
        rows.append({
            "n": mode.n, "family": mode.family, "lambda_L0": mode.lambda_L0,
            "lambda_L0_paper": paper[2] if paper else None,
            "omega_rad_s": mode.omega_rad_s, "omega_rad_s_paper": paper[3] if paper else None,
            "period_s": mode.period_s, "period_s_paper": paper[4] if paper else None,
            "lambda_L0_finite_element": float(same_family[index]),
        })
    return rows, fe.elements_per_boom


def print_modes(rows, elements, satellite):
    print(f"Natural modes of {satellite.name}")
    print(f"{'n':>3} {'family':<14} {'lambda*L0':>11} {'paper':>9} {'diff':>8} "
          f"{'omega rad/s':>12} {'paper':>9} {'period s':>10} {'paper':>9}  FE - exact")
    for r in rows:
        diff = f"{r['lambda_L0'] / r['lambda_L0_paper'] - 1:+.2%}" if r["lambda_L0_paper"] else "-"
        paper = lambda key, fmt: format(r[key], fmt) if r[key] is not None else "-"
        fe_diff = r["lambda_L0_finite_element"] / r["lambda_L0"] - 1
        print(f"{r['n']:>3} {r['family']:<14} {r['lambda_L0']:>11.6f} {paper('lambda_L0_paper', '9.5f'):>9} "
              f"{diff:>8} {r['omega_rad_s']:>12.6g} {paper('omega_rad_s_paper', '9.5g'):>9} "
              f"{r['period_s']:>10.5g} {paper('period_s_paper', '9.5g'):>9}  {fe_diff:+.1e}")
    worst = max(abs(r["lambda_L0_finite_element"] / r["lambda_L0"] - 1) for r in rows)
    print("\nWhich is exact: the lambda*L0 column, the roots of the paper's frequency equations\n"
          "solved to round-off (root count by Wittrick-Williams, so none missed or doubled).\n"
          f"Checked here against an independent finite-element model ({elements} Hermite elements\n"
          f"per boom): largest difference {worst:.1e}, which shrinks as h^4 with the mesh;\n"
          "the FE model converges to the exact roots, not to the paper's Table 2, whose\n"
          "values run up to about 1% high.\n")


def print_resonances(peaks, zeta, buckling):
    print(f"Thruster at the root of boom 1, triangular wave, peak {THRUSTER_PEAK_LB:g} lb, "
          f"t1 = t2/3, zeta = {zeta:g}")
    print(f"{'n':>3} {'family':<14} {'t2 = T_n s':>11} {'root M, mode n':>15} {'peak M, mode n':>15} "
          f"{'at z ft':>8} {'root M, total':>14} {'peak M, total':>14}")
    for p in peaks:
        print(f"{p.n:>3} {p.family:<14} {p.period_s:>11.5g} {p.root_moment_mode:>15.4e} "
              f"{p.peak_moment_mode:>15.4e} {p.peak_location_from_root:>8.2f} "
              f"{p.root_moment_total:>14.4e} {p.peak_moment_total:>14.4e}")
    worst = max(peaks, key=lambda p: p.peak_moment_total)
    print(f"(moments in ft lb; z from the boom root; buckling moment {buckling:g} ft lb)")
    return worst


def plot_figures(out, satellite, modes, peaks, sweep_peaks, buckling, zeta, worst, model):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from statespace.plotting import plot_mode_shapes

    written = []
    for i in range(len(peaks)):
        path = out / f"mode_{modes.n[i]:02d}_shape_curvature.png"
        plot_mode_shapes(modes[i:i + 1], path)
        written.append(path)

    # Figure 29: peak root moment contributed by each mode at its own resonance
    fig, ax = plt.subplots(figsize=(8, 4.5))
    n = np.array([p.n for p in peaks])
    ax.bar(n, [p.root_moment_mode for p in peaks], color=["C0" if p.family == "symmetric" else "C1"
                                                          for p in peaks], label=f"mode n alone, zeta = {zeta:g}")
    ax.plot(n, [p.peak_moment_total for p in peaks], "kx", label="all modes, peak on the booms")
    for j, (z, sp) in enumerate(sweep_peaks.items()):
        if z != zeta:
            ax.plot(n, [p.root_moment_mode for p in sp], "o", mfc="none", color=f"C{j + 2}",
                    label=f"mode n alone, zeta = {z:g}")
    ax.axhline(buckling, color="r", ls="--", label=f"buckling moment {buckling:g} ft lb")
    ax.set_yscale("log")
    ax.set_xticks(n)
    ax.set_xlabel("mode n driven at its natural period (blue: symmetric, orange: antisymmetric)")
    ax.set_ylabel("peak root bending moment (ft lb)")
    ax.set_title(f"{satellite.name}: peak root moment at each resonance (Frisch Figure 29)", fontsize=9)
    ax.legend(fontsize=7)
    path = save_figure(fig, out / "figure_29_resonant_root_moments.png")
    written.append(path)

    # build-up from rest of the root moment at the worst resonance
    i = worst.n - 1
    forcing = triangular_wave(THRUSTER_PEAK_LB, RISE_FRACTION * worst.period_s, worst.period_s, 60)
    response = PeriodicResponse(model, thruster_load(satellite, 1.0), forcing, zeta)
    e_fold = 1 / (zeta * model.omega_rad_s[i]) if zeta > 0 else 1e3 * worst.period_s
    periods = int(min(max(6 * e_fold / worst.period_s, 20), 3000))
    t = np.linspace(0, periods * worst.period_s, periods * 24 + 1)
    root = response.bending_moment([0.0], t, boom=1, from_rest=True)[0]
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(t / 3600, root, lw=0.4)
    ax.axhline(worst.root_moment_total, color="k", ls=":", label="steady-state peak (closed form)")
    ax.axhline(-worst.root_moment_total, color="k", ls=":")
    ax.set_xlabel("time from rest (h)")
    ax.set_ylabel("root bending moment, boom 1 (ft lb)")
    ax.set_title(f"Build-up at the worst resonance: mode {worst.n}, t2 = {worst.period_s:.4g} s, "
                 f"zeta = {zeta:g} (e-folding {e_fold / 3600:.3g} h)", fontsize=9)
    ax.legend(fontsize=7)
    path = save_figure(fig, out / "resonant_build_up_worst_mode.png")
    written.append(path)
    return written


def run(args, out):
    """The survey, its figures and results.json (written into `out`); returns the results."""
    given = args.satellite if args.satellite is not None else Satellite.ats_d()
    # the thruster and buckling moment are given in lb and ft lb: work in US units
    satellite = given.in_units("US")
    is_ats_d = args.satellite is None

    model = natural_modes(satellite, args.model_modes)
    modes = model[:args.modes]
    rows, elements = modes_report(satellite, modes, is_ats_d)
    print_modes(rows, elements, satellite)

    peaks = resonance_survey(satellite, args.modes, args.model_modes, args.zeta, THRUSTER_PEAK_LB,
                             RISE_FRACTION, modes=model)
    worst = print_resonances(peaks, args.zeta, args.buckling_moment)
    exceeds = worst.peak_moment_total >= args.buckling_moment
    verdict = "exceeds" if exceeds else "safe"
    margin = args.buckling_moment / worst.peak_moment_total
    print(f"\nVerdict: {verdict.upper()}. The worst resonance is mode {worst.n} "
          f"(t2 = {worst.period_s:.5g} s): peak {worst.peak_moment_total:.3e} ft lb at "
          f"{worst.peak_location_total_from_root:.1f} ft from the root, "
          + (f"{1 / margin:.3g} times" if exceeds else f"{margin:.3g} times below")
          + f" the buckling moment {args.buckling_moment:g} ft lb.")

    sweep = sorted(set(args.sweep) | {args.zeta}, reverse=True)
    sweep_peaks = {z: resonance_survey(satellite, args.modes, args.model_modes, z, THRUSTER_PEAK_LB,
                                       RISE_FRACTION, modes=model) for z in sweep}
    print("\nDamping sweep (worst resonance, all modes, peak on the booms):")
    for z, sp in sweep_peaks.items():
        w = max(sp, key=lambda p: p.peak_moment_total)
        print(f"  zeta = {z:<8g} mode {w.n:>2}: {w.peak_moment_total:.3e} ft lb")
    zeta_critical = critical_damping_ratio(satellite, args.buckling_moment, args.modes, args.model_modes,
                                           THRUSTER_PEAK_LB, RISE_FRACTION, modes=model)
    print(f"  the worst resonance reaches {args.buckling_moment:g} ft lb only for zeta <= {zeta_critical:.3g}")

    load = thruster_load(satellite, 1.0)
    forcing = triangular_wave(THRUSTER_PEAK_LB, RISE_FRACTION * worst.period_s, worst.period_s, 60)
    response = PeriodicResponse(model, load, forcing, args.zeta)
    translation, rotation = response.rigid_body_motion([worst.period_s])
    rigid = {
        "mean_force_lb": THRUSTER_PEAK_LB / 2,
        "mean_acceleration_ft_s2": THRUSTER_PEAK_LB / 2 / satellite.total_mass,
        "mean_angular_acceleration_rad_s2":
            THRUSTER_PEAK_LB / 2 * satellite.body_radius / satellite.total_inertia,
        "translation_after_one_period_ft": float(translation[0]),
        "rotation_after_one_period_rad": float(rotation[0]),
        "note": "rigid-body drift of the worst resonance's forcing, from rest; carries no bending moment",
    }
    print(f"\nRigid-body part (reported apart, no bending moment): mean acceleration "
          f"{rigid['mean_acceleration_ft_s2']:.3e} ft/s^2, angular {rigid['mean_angular_acceleration_rad_s2']:.3e} "
          f"rad/s^2; after one period {rigid['translation_after_one_period_ft']:.3e} ft, "
          f"{rigid['rotation_after_one_period_rad']:.3e} rad")

    figures = plot_figures(out, satellite, modes, peaks, sweep_peaks, args.buckling_moment, args.zeta,
                           worst, model)
    results = {
        "satellite": given.as_dict(),
        "modes": rows,
        "resonance": [{
            "n": p.n, "family": p.family, "period_s": p.period_s,
            "root_moment_mode_ft_lb": p.root_moment_mode,
            "peak_moment_mode_ft_lb": p.peak_moment_mode,
            "peak_location_from_root_ft": p.peak_location_from_root,
            "root_moment_total_ft_lb": p.root_moment_total,
            "peak_moment_total_ft_lb": p.peak_moment_total,
            "peak_location_total_from_root_ft": p.peak_location_total_from_root,
        } for p in peaks],
        "zeta": args.zeta,
        "zeta_sweep": [{"zeta": z, "worst_n": max(sp, key=lambda p: p.peak_moment_total).n,
                        "worst_peak_moment_ft_lb": max(p.peak_moment_total for p in sp)}
                       for z, sp in sweep_peaks.items()],
        "zeta_at_buckling": zeta_critical,
        "buckling_moment_ft_lb": args.buckling_moment,
        "thruster": {"peak_lb": THRUSTER_PEAK_LB, "rise_fraction": RISE_FRACTION,
                     "station": "body, at the root of boom 1"},
        "model_modes": args.model_modes,
        "rigid_body": rigid,
        "verdict": verdict,
        "figures": [p.name for p in figures],
    }
    write_results(out / "results.json", results)
    return results


@scenario_main
def main(argv=None):
    args = parse_arguments(argv)
    started = time.perf_counter()
    with OutputFolder(args.out, OWNED) as out:
        results = run(args, out)
    print(f"\nWrote {len(results['figures'])} figures and results.json to {args.out}/ "
          f"in {time.perf_counter() - started:.1f} s")
    if args.show:
        open_figures([args.out / name for name in results["figures"]])
    return 0


if __name__ == "__main__":
    sys.exit(main())
