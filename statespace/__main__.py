"""Command line: ``python -m statespace modes|plot|plant|bode ...``.

A thin layer over `Satellite` (both schemas of a satellite file), `natural_modes`, `plant` and the exact
frequency response.  Every option is checked
while it is parsed, before any work; an error is reported in one line on
stderr, exit status 2 for bad input (ValueError) and 1 when the system
refuses (OSError, e.g. an unwritable folder), never with a traceback.
Every file is written atomically (into a temporary beside it, then renamed):
a failed run leaves --out as it was.

``plant`` exports the damped modal plant (A, B, C, D with the names, units
and descriptions of its signals and states) as .npz, .mat or CSV files;
``bode`` writes the Bode plot of one input/output pair and its values on
the exact modal grid (`statespace.frequency_response.frequency_grid`).
"""

import argparse
import csv
import io
import json
import math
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


def _zeta(text):
    """Option type: a damping ratio in [0, 1)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a damping ratio in [0, 1), got {text!r}") from None
    if not 0 <= value < 1:
        raise argparse.ArgumentTypeError(f"must be a damping ratio in [0, 1), got {text}")
    return value


def _band(text):
    """Option type: LOW,HIGH in rad/s with 0 < LOW < HIGH < inf."""
    parts = text.split(",")
    try:
        low, high = (float(part) for part in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be LOW,HIGH in rad/s (two numbers and a comma), got {text!r}") \
            from None
    if not 0 < low < high < math.inf:
        raise argparse.ArgumentTypeError(f"must be LOW,HIGH in rad/s with 0 < LOW < HIGH < inf, got {text!r}")
    return low, high


#: ``plant --out`` suffixes
PLANT_FORMATS = (".npz", ".mat", ".csv")


def _plant_file(text):
    """Option type: a plant file in an existing folder, its format (.npz, .mat, .csv) from its suffix."""
    path = Path(text)
    if not text or path.is_dir():
        raise argparse.ArgumentTypeError(f"must be a file ending in {', '.join(PLANT_FORMATS)}, got the "
                                         f"folder {text!r}")
    if path.suffix.lower() not in PLANT_FORMATS:
        raise argparse.ArgumentTypeError(f"must end in {', '.join(PLANT_FORMATS)} (numpy, MATLAB, CSV "
                                         f"files), got {text!r}")
    if not path.parent.is_dir():
        raise argparse.ArgumentTypeError(f"{path.parent} is not an existing folder")
    return path


def _folder(text):
    """Option type: a folder, existing or to be created (not an existing file)."""
    path = Path(text)
    if not text:
        raise argparse.ArgumentTypeError("must be a folder, got ''")
    if path.exists() and not path.is_dir():
        raise argparse.ArgumentTypeError(f"must be a folder, got the file {text!r}")
    return path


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


def _add_satellite_options(parser, most, count=("--count", "--modes")):
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--preset", choices=sorted(PRESETS), default="ats-d",
                        help="a built-in satellite (default: ats-d, Frisch 1968 Table 1)")
    source.add_argument("--satellite", metavar="FILE.toml", type=_satellite_file,
                        help="read the satellite from a TOML file (either schema)")
    # `modes` and `plot` take --count (their first spelling) or --modes, as `plant` and `bode` do
    names = (count,) if isinstance(count, str) else count
    parser.add_argument(*names, dest="count", metavar="N", type=_count(most), default=10,
                        help=f"number of flexible modes, 1 to {most} (default: 10)")


def _add_plant_options(parser):
    _add_satellite_options(parser, MAX_MODES, count="--modes")
    parser.add_argument("--zeta", type=_zeta, default=1e-3,
                        help="viscous damping ratio of every flexible mode, [0, 1) (default: 1e-3)")
    parser.add_argument("--static-correction", action="store_true",
                        help="add the truncated modes' quasi-static part (residual flexibility) as D")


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


def _write_atomically(path, write):
    """`write(temporary)` beside `path`, then rename: `path` is whole or untouched."""
    temporary = path.parent / f".{path.stem}.{os.getpid()}.partial{path.suffix}"
    try:
        try:
            write(temporary)
            os.replace(temporary, path)
        except OSError as error:
            raise OSError(f"--out {path}: cannot write: {error.strerror or error}") from None
    finally:
        if os.path.exists(temporary):
            os.unlink(temporary)


def _write_text(path, text):
    _write_atomically(path, lambda temporary: temporary.write_text(text, encoding="utf-8", newline=""))


def _plant_of(satellite, args):
    from .plant import plant
    return plant(satellite, modes=args.count, zeta=args.zeta, static_correction=args.static_correction)


def plant_signals(satellite):
    """The plant's inputs and outputs: two dicts name -> (unit, description), in the satellite's units."""
    from .signals import INPUTS, OUTPUTS, signal_description, signal_unit, unit_of_kind
    if _general(satellite):
        from .general_plant import general_signals
        inputs, outputs = general_signals(satellite)
        return ({name: (unit_of_kind(kind, satellite.units), text) for name, (kind, text) in inputs.items()},
                {name: (unit_of_kind(kind, satellite.units), text) for name, (kind, text) in outputs.items()})
    return ({name: (signal_unit(name, satellite.units), signal_description(name)) for name in INPUTS},
            {name: (signal_unit(name, satellite.units), signal_description(name)) for name in OUTPUTS})


def state_signals(satellite, names):
    """name -> (unit, description) of the plant's states: mass-normalized modal coordinates and their rates."""
    u = unit_system(satellite.units)
    modal = f"sqrt({u.mass}) {u.length}"
    states = {}
    for name in names:
        rate = name.startswith("dq_")
        label = name[3:] if rate else name[2:]
        mode = f"flexible mode {label}" if label.isdigit() else f"the rigid-body {label} mode"
        what = "rate of the modal coordinate" if rate else "modal coordinate"
        states[name] = (modal + "/s" if rate else modal,
                        f"{what} of {mode} (shape normalized to generalized mass 1)")
    return states


def _plant_description(satellite, args):
    u = unit_system(satellite.units)
    return (f"flexsat modal plant of {satellite.name!r}: x' = A x + B u, y = C x + D u; {args.count} flexible "
            f"modes, zeta = {args.zeta:g}, static correction {'on' if args.static_correction else 'off'}; "
            f"{u.name} units ({u.mass}, {u.length}, {u.force}, s, rad); states in pairs (q, dq/dt) of "
            f"mass-normalized modal coordinates (unit sqrt({u.mass}) {u.length}), rigid-body modes first")


def _export(satellite, system, args):
    """The exported plant: matrices, names, units, descriptions (a dict of plain Python and numpy values)."""
    inputs, outputs = plant_signals(satellite)
    names = {"input": list(system.input_labels), "output": list(system.output_labels),
             "state": list(system.state_labels)}
    table = {"input": inputs, "output": outputs, "state": state_signals(satellite, names["state"])}
    return {
        "A": np.asarray(system.A, float), "B": np.asarray(system.B, float),
        "C": np.asarray(system.C, float), "D": np.asarray(system.D, float),
        "names": names,
        "units": {kind: [table[kind][n][0] for n in names[kind]] for kind in names},
        "descriptions": {kind: [table[kind][n][1] for n in names[kind]] for kind in names},
        "description": _plant_description(satellite, args),
    }


def _save_npz(data, satellite, args, path):
    arrays = {key: data[key] for key in "ABCD"}
    for kind in ("input", "output", "state"):
        arrays[f"{kind}_names"] = np.array(data["names"][kind], str)
        arrays[f"{kind}_units"] = np.array(data["units"][kind], str)
        arrays[f"{kind}_descriptions"] = np.array(data["descriptions"][kind], str)
    arrays |= {"satellite": np.array(satellite.name), "unit_system": np.array(satellite.units),
               "modes": np.array(args.count), "zeta": np.array(args.zeta),
               "static_correction": np.array(args.static_correction), "description": np.array(data["description"])}

    def write(temporary):
        with open(temporary, "wb") as file:
            np.savez(file, **arrays)
    _write_atomically(path, write)
    return [path]


def _cellstr(values):
    """A column cell array of char for MATLAB (scipy.io.savemat writes an object array as a cell array)."""
    cells = np.empty((len(values), 1), dtype=object)
    for k, value in enumerate(values):
        cells[k, 0] = value
    return cells


def _save_mat(data, satellite, args, path):
    from scipy.io import savemat
    names = {"input": "Input", "output": "Output", "state": "State"}
    variables = {key: data[key] for key in "ABCD"}
    for kind, prefix in names.items():
        variables[f"{prefix}Name"] = _cellstr(data["names"][kind])
        variables[f"{prefix}Unit"] = _cellstr(data["units"][kind])
        variables[f"{prefix}Description"] = _cellstr(data["descriptions"][kind])
    variables |= {
        "Description": data["description"] + "; in MATLAB: sys = ss(A, B, C, D, 'InputName', InputName, "
                       "'OutputName', OutputName, 'StateName', StateName, 'InputUnit', InputUnit, "
                       "'OutputUnit', OutputUnit, 'StateUnit', StateUnit)",
        "Satellite": satellite.name, "UnitSystem": satellite.units, "Modes": float(args.count),
        "Zeta": float(args.zeta), "StaticCorrection": float(args.static_correction)}

    def write(temporary):
        with open(temporary, "wb") as file:
            savemat(file, variables, do_compression=True)
    _write_atomically(path, write)
    return [path]


def _csv_text(rows):
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerows(rows)
    return buffer.getvalue()


def _matrix_csv(corner, row_names, column_names, matrix):
    rows = [[corner] + list(column_names)]
    rows += [[name] + [repr(float(v)) for v in row] for name, row in zip(row_names, matrix)]
    return _csv_text(rows)


def _save_csv(data, satellite, args, path):
    """<stem>_A.csv .. <stem>_D.csv (row and column names in the first column and row), <stem>_signals.csv."""
    names = data["names"]
    axes = {"A": ("state", "state"), "B": ("state", "input"), "C": ("output", "state"), "D": ("output", "input")}
    texts = {}
    for key, (rows, columns) in axes.items():
        texts[f"{path.stem}_{key}.csv"] = _matrix_csv(f"{key}: {rows} \\ {columns}", names[rows], names[columns],
                                                      data[key])
    signals = [["name", "kind", "unit", "description"]]
    for kind in ("input", "output", "state"):
        signals += [[n, kind, unit, text] for n, unit, text in
                    zip(names[kind], data["units"][kind], data["descriptions"][kind])]
    texts[f"{path.stem}_signals.csv"] = _csv_text(signals)
    written = []
    for file, text in texts.items():
        _write_text(path.parent / file, text)
        written.append(path.parent / file)
    return written


def export_plant(satellite, args):
    """``plant``: the plant of `satellite` written to args.out; returns the paths written."""
    system = _plant_of(satellite, args)
    data = _export(satellite, system, args)
    save = {".npz": _save_npz, ".mat": _save_mat, ".csv": _save_csv}[args.out.suffix.lower()]
    return save(data, satellite, args, args.out)


def _signal(kind, name, names, satellite):
    if name not in names:
        raise ValueError(f"--{kind} {name!r} is not an {kind} of {satellite.name!r}; accepted: {', '.join(names)}")
    return name


def _ratio_unit(output_unit, input_unit):
    """The unit of |output / input|: rad/(ft lb), (rad/s)/(N m), ft/lb."""
    def group(unit):
        return f"({unit})" if " " in unit or "/" in unit else unit
    return f"{group(output_unit)}/{group(input_unit)}"


def bode(satellite, args):
    """``bode``: the figure and CSV of one pair in args.out; returns the paths written."""
    from .bode import plot_bode
    from .frequency_response import evaluate, frequency_grid
    inputs, outputs = plant_signals(satellite)
    _signal("input", args.input, list(inputs), satellite)
    _signal("output", args.output, list(outputs), satellite)
    if args.zeta == 0:
        raise ValueError("--zeta must be > 0 for bode: the undamped response is infinite at the modal "
                         "frequencies its grid holds")
    system = _plant_of(satellite, args)
    o, i = system.output_labels.index(args.output), system.input_labels.index(args.input)
    pair = system[o, i]
    omega = frequency_grid(pair, args.band)
    values = evaluate(pair, omega)[0, 0]
    magnitude = np.abs(values)
    if not np.any(magnitude > 0):
        raise ValueError(f"--output {args.output!r} does not respond to --input {args.input!r} (every mode's "
                         f"gain on the pair is zero): nothing to plot")
    unit = _ratio_unit(outputs[args.output][0], inputs[args.input][0])
    with np.errstate(divide="ignore"):
        db = 20 * np.log10(magnitude)
    phase = np.degrees(np.unwrap(np.angle(values)))
    rows = [["omega [rad/s]", "frequency [Hz]", f"magnitude [{unit}]", "magnitude [dB]", "phase [deg]"]]
    rows += [[repr(float(v)) for v in row] for row in zip(omega, omega / (2 * np.pi), magnitude, db, phase)]
    stem = f"bode_{args.output}_{args.input}"
    try:
        args.out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise OSError(f"--out {args.out}: cannot create the folder: {error.strerror or error}") from None
    figure, table = args.out / f"{stem}.png", args.out / f"{stem}.csv"
    title = (f"{satellite.name}: {args.input} -> {args.output}, {args.count} flexible modes, zeta = {args.zeta:g}"
             f"{', static correction' if args.static_correction else ''} (exact modal response)")
    _write_atomically(figure, lambda temporary: plot_bode(
        {f"{args.count} modes": system}, args.output, args.input, path=temporary, band=args.band,
        title=title, db=args.db, hz=args.hz, unit=unit))
    _write_text(table, _csv_text(rows))
    return [figure, table]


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
    plant_parser = commands.add_parser(
        "plant", help="export the damped modal plant (A, B, C, D, signal names and units)",
        description="Export the truncated damped modal plant x' = A x + B u, y = C x + D u of a satellite "
                    "in its own unit system (US: slug, ft, lb, s, rad; SI: kg, m, N, s, rad).  States come "
                    "in pairs (q, dq/dt) of mass-normalized modal coordinates (unit sqrt(mass) length), "
                    "the rigid-body modes first.",
        epilog="formats: FILE.npz: numpy arrays A, B, C, D, input_/output_/state_names, _units and "
               "_descriptions, satellite, unit_system, modes, zeta, static_correction, description. "
               "FILE.mat (MATLAB load): A, B, C, D, InputName, OutputName, StateName, InputUnit, "
               "OutputUnit, StateUnit, InputDescription, ... as cellstr columns, Description, Satellite, "
               "UnitSystem, Modes, Zeta, StaticCorrection. FILE.csv: writes FILE_A.csv, FILE_B.csv, "
               "FILE_C.csv, FILE_D.csv (first row the column names, first column the row names: states, "
               "inputs, outputs) and FILE_signals.csv (name, kind input|output|state, unit, description); "
               "FILE.csv itself is not written.")
    _add_plant_options(plant_parser)
    plant_parser.add_argument("--out", type=_plant_file, required=True, metavar="FILE.npz|FILE.mat|FILE.csv",
                              help="output file, format from its suffix (see below)")
    bode_parser = commands.add_parser(
        "bode", help="Bode plot and table of one input/output pair on the exact modal grid",
        description="Write bode_<output>_<input>.png and bode_<output>_<input>.csv into --out: the exact "
                    "response of the modal plant on a log grid over the band that holds every modal "
                    "frequency, its half-power points and every anti-resonance of the pair.  CSV columns: "
                    "omega (rad/s), frequency (Hz), magnitude (output unit per input unit), magnitude (dB), "
                    "phase (deg, unwrapped along the grid).")
    _add_plant_options(bode_parser)
    bode_parser.add_argument("--input", required=True, help="input name (e.g. torque, or torque_x for a "
                                                            "[[boom]] satellite)")
    bode_parser.add_argument("--output", required=True, help="output name (e.g. attitude, or attitude_x)")
    bode_parser.add_argument("--db", action="store_true", help="plot the magnitude in dB")
    bode_parser.add_argument("--hz", action="store_true", help="plot against frequency in Hz (--band stays "
                                                               "in rad/s)")
    bode_parser.add_argument("--band", type=_band, metavar="LOW,HIGH",
                             help="frequency band in rad/s (default: a decade below the first flexible mode "
                                  "to a decade above the last)")
    bode_parser.add_argument("--out", type=_folder, required=True, metavar="DIR",
                             help="folder for the figure and the CSV (created if missing)")
    try:
        args = parser.parse_args(argv)
        satellite = _satellite(args)
        if args.command in ("plant", "bode"):
            written = (export_plant if args.command == "plant" else bode)(satellite, args)
            print("wrote " + ", ".join(str(path) for path in written))
            return 0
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
