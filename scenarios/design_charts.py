"""Frisch's design charts (Figures 3-7), regenerated from the exact frequency equations.

    python scenarios/design_charts.py [--out DIR] [--satellite FILE.toml] [--show]

Figure 3: symmetric modes, WT/WB against lambda*L0 for a family of Ws/WB.
Figures 4, 5: antisymmetric modes, Is/IB against lambda*L0 for a family of
R*, with the tip pinned (WT/WB = inf) and free (WT/WB = 0).
Figures 6, 7: antisymmetric modes, WT/WB against lambda*L0 for a family of
Is/IB, at R* = 0.01 and R* = 0.10.
The given satellite (default ATS-D) is marked at its exact roots.  Writes
PNG files and results.json to --out (default: out/design_charts), replacing
those of the previous run only when the run succeeds.
"""

import sys

import numpy as np

from common import (OUTPUT_HELP, RUN_EPILOG, OneLineParser, OutputFolder, open_figures, output_folder,
                    satellite_file, save_figure, scenario_main, write_results)
from statespace import Satellite, natural_modes
from statespace.design_charts import body_to_boom_pair_inertia_at_root, tip_to_boom_mass_at_root

BETA = np.linspace(0.02, 8.0, 4000)
WS_WB = (0.0, 1.0, 3.0, 10.0, 30.0, 100.0, np.inf)
R_STAR = (0.001, 0.005, 0.010, 0.025, 0.050, 0.075, 0.100)
IS_IB = (0.0, 0.01, 0.03, 0.1, 0.3, 1.0, np.inf)
OWNED = ("figure_[3-7]_*.png", "results.json")



def _curve(ax, x, y, label):
    # break the curve where it leaves the plotted range or changes branch
    y = np.where((y > 0) & np.isfinite(y), y, np.nan)
    jump = np.abs(np.diff(np.log(y))) > 2
    y[1:][jump] = np.nan
    ax.plot(x, y, lw=1, label=label)


def chart(out, name, title, ylabel, curves, marks):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for label, values in curves:
        _curve(ax, BETA, values, label)
    for i, (x, y, label) in enumerate(marks):
        ax.plot([x], [y], "k*", ms=10)
        if i == 0:
            ax.annotate(label, (x, y), textcoords="offset points", xytext=(5, 5), fontsize=7)
    ax.set_yscale("log")
    ax.set_ylim(1e-3, 1e3)
    ax.set_xlim(0, BETA[-1])
    ax.set_xlabel("lambda L0 (rad)")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=7, loc="lower right")
    return save_figure(fig, out / name)


def parse_arguments(argv):
    """The options, each checked before any work."""
    parser = OneLineParser(description=__doc__.split("\n\n")[0], epilog=RUN_EPILOG)
    parser.add_argument("--out", type=output_folder, default="out/design_charts", help=OUTPUT_HELP)
    parser.add_argument("--satellite", metavar="FILE.toml", type=satellite_file,
                        help="satellite to mark (default: ATS-D)")
    parser.add_argument("--show", action="store_true", help="open the figures when done")
    return parser.parse_args(argv)


@scenario_main
def main(argv=None):
    args = parse_arguments(argv)
    sat = args.satellite if args.satellite is not None else Satellite.ats_d()
    with OutputFolder(args.out, OWNED) as out:
        figures = charts(sat, out)
    print(f"wrote {len(figures)} charts and results.json to {args.out}/")
    if args.show:
        open_figures([args.out / p.name for p in figures])
    return 0


def charts(sat, out):
    """Figures 3-7 with `sat` marked, and results.json, into `out`; returns the figures."""
    r = sat.ratios
    modes = natural_modes(sat, 6)
    sym = modes.lambda_L0[modes.family == "symmetric"]
    anti = modes.lambda_L0[modes.family == "antisymmetric"]
    label = sat.name
    figures = [
        chart(out, "figure_3_symmetric.png",
              "Figure 3: symmetric modes, WT/WB vs lambda L0 for Ws/WB", "WT/WB",
              [(f"Ws/WB = {w:g}", tip_to_boom_mass_at_root(BETA, "symmetric", w)) for w in WS_WB],
              [(b, r.tip_to_boom_mass, f"{label} (Ws/WB = {r.body_to_boom_mass:.3g})")
               for b in sym if b < BETA[-1]]),
        chart(out, "figure_4_antisymmetric_pinned_tip.png",
              "Figure 4: antisymmetric modes, Is/IB vs lambda L0 for R*, WT/WB = inf", "Is/IB",
              [(f"R* = {x:g}", body_to_boom_pair_inertia_at_root(BETA, np.inf, x)) for x in R_STAR], []),
        chart(out, "figure_5_antisymmetric_free_tip.png",
              "Figure 5: antisymmetric modes, Is/IB vs lambda L0 for R*, WT/WB = 0", "Is/IB",
              [(f"R* = {x:g}", body_to_boom_pair_inertia_at_root(BETA, 0.0, x)) for x in R_STAR], []),
    ]
    # the satellite is marked on the chart whose R* is nearest its own (in log)
    nearest = min((0.01, 0.10), key=lambda x: abs(np.log(max(r.radius_ratio, 1e-6) / x)))
    for number, r_star in ((6, 0.01), (7, 0.10)):
        marks = [(b, r.tip_to_boom_mass, f"{label} (Is/IB = {r.body_to_boom_pair_inertia:.3g}, "
                                         f"R* = {r.radius_ratio:.3g})")
                 for b in anti if b < BETA[-1]] if r_star == nearest else []
        figures.append(chart(
            out, f"figure_{number}_antisymmetric_R{r_star:g}.png",
            f"Figure {number}: antisymmetric modes, WT/WB vs lambda L0 for Is/IB, R* = {r_star:g}", "WT/WB",
            [(f"Is/IB = {i:g}", tip_to_boom_mass_at_root(BETA, "antisymmetric",
                                                          body_to_boom_pair_inertia=i, radius_ratio=r_star))
             for i in IS_IB], marks))
    results = {"satellite": sat.as_dict(), "ratios": vars(r),
               "symmetric_lambda_L0": sym.tolist(), "antisymmetric_lambda_L0": anti.tolist(),
               "figures": [p.name for p in figures]}
    write_results(out / "results.json", results)
    return figures


if __name__ == "__main__":
    sys.exit(main())
