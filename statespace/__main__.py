"""Command line: ``python -m statespace modes ...`` and ``python -m statespace plot ...``.

A thin layer over `Satellite` and `natural_modes`; errors in the input are
reported in one line with a non-zero exit status.
"""

import argparse
import json
import sys

from .modes import natural_modes
from .satellite import Satellite

PRESETS = {"ats-d": Satellite.ats_d}


def _satellite(args):
    if args.satellite is not None:
        return Satellite.from_toml(args.satellite)
    return PRESETS[args.preset]()


def _add_satellite_options(parser):
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--preset", choices=sorted(PRESETS), default="ats-d",
                        help="a built-in satellite (default: ats-d, Frisch 1968 Table 1)")
    source.add_argument("--satellite", metavar="FILE.toml",
                        help="read the satellite from a TOML file")
    parser.add_argument("--count", type=int, default=10,
                        help="number of flexible modes (default: 10)")


def modes_table(satellite, modes):
    """The readable table printed by ``modes``."""
    u = satellite.unit_system
    r = satellite.ratios
    lines = [
        f"{satellite.name} ({u.name} units)",
        f"  total mass {satellite.total_mass:.6g} {u.mass}, total inertia "
        f"{satellite.total_inertia:.6g} {u.inertia}",
        f"  WT/WB = {r.tip_to_boom_mass:.6g}  Ws/WB = {r.body_to_boom_mass:.6g}  "
        f"Is/IB = {r.body_to_boom_pair_inertia:.6g}  R* = {r.radius_ratio:.6g}",
        "  shapes normalized to generalized mass 1 over the whole system",
        "",
        f"{'n':>4} {'family':<14} {'lambda*L0':>12} {'omega rad/s':>13} {'period s':>12} "
        f"{'hub transl.':>12} {'hub rot.':>12} {'tip defl.':>12} {'root moment':>12}",
    ]
    for m in modes:
        lines.append(
            f"{m.n:>4} {m.family:<14} {m.lambda_L0:>12.7f} {m.omega_rad_s:>13.6g} "
            f"{m.period_s:>12.6g} {m.hub_translation:>12.4e} {m.hub_rotation:>12.4e} "
            f"{m.tip_deflection:>12.4e} {m.root_bending_moment:>12.4e}")
    return "\n".join(lines)


def modes_json(satellite, modes):
    """The JSON document printed by ``modes --json``."""
    return {
        "satellite": satellite.as_dict(),
        "units": satellite.units,
        "total_mass": satellite.total_mass,
        "total_inertia": satellite.total_inertia,
        "ratios": vars(satellite.ratios),
        "normalization": "generalized mass 1 over booms, tips and body",
        "modes": [
            {"n": m.n, "family": m.family, "lambda_L0": m.lambda_L0,
             "omega_rad_s": m.omega_rad_s, "period_s": m.period_s,
             "hub_translation": m.hub_translation, "hub_rotation": m.hub_rotation,
             "tip_deflection": m.tip_deflection,
             "root_bending_moment": m.root_bending_moment}
            for m in modes
        ],
    }


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="python -m statespace",
        description="Exact natural modes of a symmetric double-beam satellite (Frisch 1968).")
    commands = parser.add_subparsers(dest="command", required=True)
    modes_parser = commands.add_parser("modes", help="print the natural modes")
    _add_satellite_options(modes_parser)
    modes_parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    plot_parser = commands.add_parser("plot", help="plot mode shapes and curvatures to a file")
    _add_satellite_options(plot_parser)
    plot_parser.add_argument("--out", default="mode_shapes.png", help="output file (default: mode_shapes.png)")
    args = parser.parse_args(argv)
    try:
        satellite = _satellite(args)
        modes = natural_modes(satellite, args.count)
        if args.command == "modes":
            if args.json:
                print(json.dumps(modes_json(satellite, modes), indent=2))
            else:
                print(modes_table(satellite, modes))
        else:
            from .plotting import plot_mode_shapes
            plot_mode_shapes(modes, args.out)
            print(f"wrote {args.out}")
    except (ValueError, OSError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
