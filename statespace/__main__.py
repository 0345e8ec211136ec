"""Command line: ``python -m statespace modes ...`` and ``python -m statespace plot ...``.

A thin layer over `Satellite` (both schemas of a satellite file) and `natural_modes`.  Every option is checked
while it is parsed, before any work; an error is reported in one line on
stderr, exit status 2 for bad input (ValueError) and 1 when the system
refuses (OSError, e.g. an unwritable folder), never with a traceback.
``plot`` writes its figure atomically: a failed run leaves --out as it was.
"""

import argparse
import json
import os
import sys
from pathlib import Path

import numpy as np

from .limits import MAX_MODES
from .modes import natural_modes
from .satellite import Satellite
from .units import unit_system

PRESETS = {"ats-d": Satellite.ats_d}
#: modes one figure of ``plot`` holds: a row of 1.6 in each, so 50 rows make a figure 80 in tall
#: that takes some 10 s to draw; more is past reading
MAX_PLOT_MODES = 50


class _OneLineParser(argparse.ArgumentParser):
    """argparse that reports a bad option in one line on stderr, exit status 2."""

    def error(self, message):
        print(f"error: {message}", file=sys.stderr)
        sys.exit(2)


def _one_line(error):
    lines = [line.strip() for line in str(error).splitlines() if line.strip()]
    return "; ".join(lines) or type(error).__name__


def _count(high):
    """Option type: an integer in [1, high]."""
    def parse(text):
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be an integer in [1, {high}], got {text!r}") from None
        if not 1 <= value <= high:
            raise argparse.ArgumentTypeError(f"must be an integer in [1, {high}], got {value}")
        return value
    return parse


def _satellite_file(text):
    """Option type: the `Satellite` of a TOML file; the library's ValueError names the file or key."""
    try:
        return Satellite.from_toml(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(_one_line(error)) from None


def _figure_file(text):
    """Option type: a figure path in an existing folder, with a format matplotlib writes."""
    from matplotlib.backend_bases import FigureCanvasBase
    formats = FigureCanvasBase.get_supported_filetypes()
    path = Path(text)
    if not text or path.is_dir():
        raise argparse.ArgumentTypeError(f"must be a figure file, got the folder {text!r}")
    if path.suffix[1:].lower() not in formats:
        raise argparse.ArgumentTypeError(f"must end in a figure format ({', '.join(sorted(formats))}), got {text}")
    if not path.parent.is_dir():
        raise argparse.ArgumentTypeError(f"{path.parent} is not an existing folder")
    return path


def _satellite(args):
    if args.satellite is not None:
        return args.satellite
    return PRESETS[args.preset]()


def _add_satellite_options(parser, most):
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--preset", choices=sorted(PRESETS), default="ats-d",
                        help="a built-in satellite (default: ats-d, Frisch 1968 Table 1)")
    source.add_argument("--satellite", metavar="FILE.toml", type=_satellite_file,
                        help="read the satellite from a TOML file")
    parser.add_argument("--count", type=_count(most), default=10,
                        help=f"number of flexible modes, 1 to {most} (default: 10)")


def _general(satellite):
    return not isinstance(satellite, Satellite)


def _save_atomically(modes, path):
    """Plot into a temporary file beside `path`, then rename it: `path` is whole or untouched."""
    from .plotting import plot_general_mode_shapes, plot_mode_shapes
    plot = plot_general_mode_shapes if _general(modes.satellite) else plot_mode_shapes
    temporary = path.parent / f".{path.stem}.{os.getpid()}.partial{path.suffix}"
    try:
        try:
            plot(modes, temporary)
            os.replace(temporary, path)
        except OSError as error:
            raise OSError(f"--out {path}: cannot write the figure: {error.strerror or error}") from None
    finally:
        if os.path.exists(temporary):
            os.unlink(temporary)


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
        "  shapes normalized to generalized mass 1 over the whole system; effective mass and inertia:",
        "  the booms' share of each mode's participation (docs/model.md)",
        "",
        f"{'n':>4} {'family':<14} {'lambda*L0':>12} {'omega rad/s':>13} {'freq. Hz':>12} {'period s':>12} "
        f"{'hub transl.':>12} {'hub rot.':>12} {'tip defl.':>12} {'root moment':>12} "
        f"{'eff. mass':>11} {'eff. inertia':>12}",
    ]
    for m in modes:
        lines.append(
            f"{m.n:>4} {m.family:<14} {m.lambda_L0:>12.7f} {m.omega_rad_s:>13.6g} {m.frequency_hz:>12.6g} "
            f"{m.period_s:>12.6g} {m.hub_translation:>12.4e} {m.hub_rotation:>12.4e} "
            f"{m.tip_deflection:>12.4e} {m.root_bending_moment:>12.4e} {m.effective_mass:>11.4e} "
            f"{m.effective_inertia:>12.4e}")
    return "\n".join(lines)


def _vector(values, digits=6):
    return "(" + ", ".join(f"{v:.{digits}g}" for v in values) + ")"


def general_modes_table(satellite, modes):
    """The readable table printed by ``modes`` for a satellite of the general schema."""
    u = unit_system(satellite.units)
    moments = np.linalg.eigvalsh(np.asarray(satellite.inertia_about_centre_of_mass, float))
    lines = [
        f"{satellite.name} ({u.name} units): a rigid body and {len(satellite.booms)} booms",
        f"  total mass {satellite.total_mass:.6g} {u.mass}, centre of mass "
        f"{_vector(satellite.centre_of_mass)} {u.length}",
        f"  principal moments of inertia about the centre of mass {_vector(moments)} {u.inertia}",
        "  6 rigid-body modes; shapes normalized to generalized mass 1 over the whole system;",
        "  effective mass and inertia: the booms' share of each mode (see docs/model.md)",
        "",
        f"{'n':>4} {'omega rad/s':>13} {'freq. Hz':>12} {'period s':>12} "
        f"{'eff. mass x':>12} {'y':>10} {'z':>10} {'eff. inertia x':>15} {'y':>10} {'z':>10}",
    ]
    for m in modes:
        em, ei = m.effective_mass, m.effective_inertia
        lines.append(
            f"{m.n:>4} {m.omega_rad_s:>13.7g} {m.frequency_hz:>12.6g} {m.period_s:>12.6g} "
            f"{em[0]:>12.4e} {em[1]:>10.3e} {em[2]:>10.3e} {ei[0]:>15.4e} {ei[1]:>10.3e} {ei[2]:>10.3e}")
    return "\n".join(lines)


def general_modes_json(satellite, modes):
    """The JSON document printed by ``modes --json`` for a satellite of the general schema."""
    rigid = modes.rigid_body_modes
    return {
        "satellite": satellite.as_dict(),
        "units": satellite.units,
        "total_mass": satellite.total_mass,
        "centre_of_mass": [float(c) for c in satellite.centre_of_mass],
        "inertia_about_centre_of_mass": np.asarray(satellite.inertia_about_centre_of_mass, float).tolist(),
        "normalization": "generalized mass 1 over body, booms and tip bodies",
        "rigid_body_modes": [
            {"label": m.label, "omega_rad_s": 0.0, "body": m.body.tolist()} for m in rigid],
        "modes": [
            {"n": m.n, "omega_rad_s": m.omega_rad_s, "frequency_hz": m.frequency_hz,
             "period_s": m.period_s, "effective_mass": m.effective_mass.tolist(),
             "effective_inertia": m.effective_inertia.tolist(), "body": m.body.tolist()}
            for m in modes
        ],
    }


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
             "omega_rad_s": m.omega_rad_s, "frequency_hz": m.frequency_hz, "period_s": m.period_s,
             "hub_translation": m.hub_translation, "hub_rotation": m.hub_rotation,
             "tip_deflection": m.tip_deflection,
             "root_bending_moment": m.root_bending_moment,
             "effective_mass": m.effective_mass, "effective_inertia": m.effective_inertia}
            for m in modes
        ],
    }


def main(argv=None):
    parser = _OneLineParser(
        prog="python -m statespace",
        description="Exact natural modes of a satellite with flexible booms: the symmetric double-beam "
                    "satellite of Frisch (1968) or any rigid body with booms in three dimensions.")
    commands = parser.add_subparsers(dest="command", required=True)
    modes_parser = commands.add_parser("modes", help="print the natural modes")
    _add_satellite_options(modes_parser, MAX_MODES)
    modes_parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    plot_parser = commands.add_parser("plot", help="plot mode shapes and curvatures to a file")
    _add_satellite_options(plot_parser, MAX_PLOT_MODES)
    plot_parser.add_argument("--out", type=_figure_file, default="mode_shapes.png",
                             help="output file, format from its suffix (default: mode_shapes.png); "
                                  "replaced only when the plot succeeds")
    try:
        args = parser.parse_args(argv)
        satellite = _satellite(args)
        modes = natural_modes(satellite, args.count)
        if args.command == "modes":
            general = _general(satellite)
            if args.json:
                document = (general_modes_json if general else modes_json)(satellite, modes)
                print(json.dumps(document, indent=2))
            else:
                print((general_modes_table if general else modes_table)(satellite, modes))
        else:
            _save_atomically(modes, args.out)
            print(f"wrote {args.out}")
    except ValueError as error:
        print(f"error: {_one_line(error)}", file=sys.stderr)
        return 2
    except OSError as error:
        print(f"error: {_one_line(error)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
