"""Command line: ``python -m fmu build --out DIR [--native] [--satellite F.toml] [--modes N] [--zeta Z] ...``.

Without ``--native``: writes flexsat_plant.fmu, flexsat_controller.fmu and
flexsat_thruster.fmu into DIR (pythonfmu, FMI 2.0 co-simulation; see
`fmu.build`).  With ``--native``: writes the Python-free plant FMU
flexsat_native_plant.fmu (compiled C, Model Exchange and Co-Simulation; see
`fmu.native`), then flexsat_native_controller.fmu and
flexsat_native_thruster.fmu (compiled C, Co-Simulation; see
`fmu.native_loop`), and prints the three paths (a general satellite: the
plant only, the native controller and thruster are single-axis).

Both plant FMUs are built for ``--satellite`` (a TOML file of either
schema; default ATS-D), with ``--modes`` and ``--zeta`` as the start values
of their ``n_modes`` and ``zeta`` parameters (default 10 and 1e-3).  A
general satellite (``[[boom]]`` tables) gives its three-axis plant, whose
signals are scalar FMI variables of the plant's names (``torque_x``,
``attitude_x``, ``<boom>_tip_deflection_1``, ...); the paper's schema also
gives its quantities as FMI parameters (`fmu.build`).  For a general
satellite the pythonfmu controller and thruster FMUs are those of its
three-axis loop (the per-axis PD with inputs ``attitude_x/_y/_z`` and
``attitude_reference_x/_y/_z`` and outputs ``torque_command_x/_y/_z``; the
thruster selection, PWPF modulator and on-off thruster of each of the
satellite's thrusters, one force output per thruster named as the plant's
input), so the three connect by name (`fmu.master.cosimulate`); a general
satellite whose thrusters cannot give torque about every axis gets no
thruster FMU (a one-line warning says why).  For the paper's schema they
are the single-axis loop's, as without ``--satellite``.  ``--station``,
``--nominal-input`` and ``--name`` apply only with ``--native``.

``--fmi 3`` (with ``--native`` only; default ``--fmi 2``) writes the plant as
an FMI 3.0 FMU instead, flexsat_native_plant_fmi3.fmu (Model Exchange and
Co-Simulation, the same variables, from the same modal data), and only the
plant: the native controller and thruster are FMI 2.0 only, so they are not
built (a one-line warning on stderr says so).

Every input is checked before any work: a ``--satellite`` file that does
not exist or is not a valid satellite description is an error.  Errors are
reported in one line naming the option, with a non-zero exit status (2: the
command line does not parse, 1: a value or a build step failed) and no
traceback.  A failed build leaves no output folder it created and no
partial FMU: the FMUs are built in a folder of the run's own inside DIR (a
unique temporary name, so that concurrent builds into one DIR do not
collide) and renamed into place when complete.

``python -m fmu ssp --out LOOP.ssp [--fmus DIR] [--satellite F.toml] [--modes N] [--zeta Z]
[--stop-time S]`` writes the paper satellite's attitude-hold loop as an SSP 1.0 file (`fmu.ssp`),
building the three pythonfmu FMUs (``--native``: the compiled ones) unless ``--fmus`` names a folder
of built ones; the native plant has its satellite compiled in, so one built for another satellite than
``--satellite`` is refused.  A bad value is exit status 2, a failed build 1.
"""

import argparse
import os
import shutil
import sys
import tempfile
from pathlib import Path


class _OneLineParser(argparse.ArgumentParser):
    def error(self, message):
        from .native import one_line
        print(f"error: {one_line(message)}", file=sys.stderr)
        sys.exit(2)


#: the options of both plant FMUs (dest): the other options `fmu.native.add_arguments` adds are native-only
PLANT_OPTIONS = ("satellite", "modes", "zeta")
#: how the errors of `fmu.build.configure_plant` name its arguments here
PLANT_LABELS = {"satellite": "--satellite", "modes": "--modes", "zeta": "--zeta"}


def _build_pythonfmu(args, native):
    """The three pythonfmu FMUs into ``args.out``; returns their paths."""
    from .build import build_fmus, configure_plant
    plant = configure_plant(args.satellite, args.modes, args.zeta, labels=PLANT_LABELS)
    compiler = native.find_compiler(args.cc, "--cc")
    with native.output_folder(args.out, "--out") as out:
        staging = Path(tempfile.mkdtemp(dir=out, prefix=".flexsat_fmus.", suffix=".partial"))
        try:
            written = build_fmus(staging, compiler=compiler, satellite=plant)
            paths = []
            for path in written.values():
                target = out / Path(path).name
                os.replace(path, target)
                paths.append(target)
        finally:
            shutil.rmtree(staging, ignore_errors=True)
    return paths


def _positive_float(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number > 0, got {text!r}") from None
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text}")
    return value


def _add_ssp(commands):
    ssp = commands.add_parser(
        "ssp", help="write the closed loop (plant, controller, thruster FMUs) as an SSP 1.0 file",
        description="Write the paper satellite's closed loop as an SSP 1.0 file: the attitude hold against "
                    "the microthruster (the PD controller's torque on the body, fmu.master.LoopSpec.paper_hold; "
                    "the thruster FMU supplies the disturbance), the plant, controller and thruster FMUs, "
                    "their connections, one parameter set binding every component's "
                    "parameters, and the master's fixed step in the annotation OSP tools read "
                    "(osp:FixedStepAlgorithm) beside flexsat's own.  The FMUs are built (pythonfmu; with "
                    "--native the compiled C ones, no Python needed to run the loop) for --satellite, --modes "
                    "and --zeta unless --fmus names a folder of built ones (for the same --satellite: "
                    "with --native, a plant built for another satellite is refused).")
    ssp.add_argument("--out", required=True, metavar="LOOP.ssp", help="the SSP file to write (ends in .ssp)")
    ssp.add_argument("--fmus", metavar="DIR", help="folder of FMUs built by `python -m fmu build` to pack "
                                                   "(default: build them now)")
    ssp.add_argument("--satellite", metavar="FILE.toml", help="satellite of the paper's schema (default: ATS-D)")
    ssp.add_argument("--modes", type=int, default=10, metavar="N", help="the plant's n_modes (default 10)")
    ssp.add_argument("--zeta", type=float, default=1e-3, metavar="Z", help="modal damping, [0, 1) (default 1e-3)")
    ssp.add_argument("--stop-time", type=_positive_float, metavar="S", help="DefaultExperiment stopTime, s")
    ssp.add_argument("--native", action="store_true",
                     help="pack the native FMUs (flexsat_native_plant.fmu, flexsat_native_controller.fmu, "
                          "flexsat_native_thruster.fmu; `python -m fmu build --native`): the plant built with "
                          "--modes modes")
    ssp.add_argument("--cc", metavar="COMPILER", help="C compiler for the FMUs' status shim, or the native FMUs "
                                                      "(default: $CC or cc)")


def _write_ssp(args):
    """`python -m fmu ssp`: the loop's SSP file; returns its path."""
    from statespace import Satellite
    from .master import FMUS, LoopSpec
    from .ssp import write_ssp
    from . import native
    out = Path(args.out)
    if out.suffix != ".ssp":
        raise ValueError(f"--out must be a file name ending in .ssp, got {args.out!r}")
    if not out.parent.is_dir():
        raise ValueError(f"--out: the folder {str(out.parent)!r} does not exist")
    satellite = Satellite.ats_d() if args.satellite is None else native.load_satellite(args.satellite)
    if not isinstance(satellite, Satellite):
        raise ValueError(f"--satellite {args.satellite!r} is a general satellite: the SSP file is written for the "
                         f"paper satellite's single-axis loop; a general satellite's three FMUs connect by "
                         f"name (python -m fmu build --satellite)")
    from .build import build_fmus, configure_plant
    plant = configure_plant(satellite, args.modes, args.zeta, labels=PLANT_LABELS)     # checks --modes, --zeta
    if args.native:
        from .native_loop import NATIVE_FMUS, NativeLoopSpec, build_native_loop
        fmus, spec = NATIVE_FMUS, NativeLoopSpec.paper_hold(satellite, n_modes=args.modes, zeta=args.zeta)
    else:
        fmus, spec = FMUS, LoopSpec.paper_hold(satellite, n_modes=args.modes, zeta=args.zeta)
    with tempfile.TemporaryDirectory(prefix="flexsat_ssp.") as scratch:
        folder = Path(args.fmus) if args.fmus else Path(scratch)
        if args.fmus:
            missing = [name for name in fmus.values() if not (folder / name).is_file()]
            if missing:
                raise ValueError(f"--fmus {args.fmus!r} lacks {', '.join(missing)} (build them with "
                                 f"`python -m fmu build{' --native' if args.native else ''} --out {args.fmus}`)")
            if args.native:
                from fmpy import read_model_description
                plant_fmu = folder / fmus["plant"]
                description = read_model_description(str(plant_fmu))
                _check_native_modes(plant_fmu.name, description, args.modes)
                _check_native_satellite(plant_fmu.name, description, satellite, args.satellite)
        elif args.native:
            build_native_loop(folder, native.find_compiler(args.cc, "--cc"), satellite=satellite,
                              modes=args.modes, zeta=args.zeta)
        else:
            build_fmus(folder, compiler=native.find_compiler(args.cc, "--cc"), satellite=plant)
        # a staging file of this run's own (concurrent runs writing one --out do not collide), renamed
        # into place when complete
        handle, name = tempfile.mkstemp(dir=out.parent, prefix=f".{out.name}.", suffix=".partial")
        os.close(handle)
        staging = Path(name)
        try:
            write_ssp(staging, folder, spec, stop_time=args.stop_time, fmus=fmus)
            os.replace(staging, out)
        finally:
            staging.unlink(missing_ok=True)
    return out


def _check_native_modes(fmu_name, description, modes):
    """--modes against the n_modes range the native plant FMU (its fmpy model description) was compiled for."""
    [variable] = [v for v in description.modelVariables if v.name == "n_modes"]
    if variable.max is not None and modes > int(variable.max):
        raise ValueError(f"--modes {modes}: {fmu_name} was built with {int(variable.max)} modes, so its "
                         f"n_modes is 0 .. {int(variable.max)} (rebuild it with `python -m fmu build --native "
                         f"--modes {modes}`)")


def _check_native_satellite(fmu_name, description, satellite, satellite_file):
    """The satellite built into the native plant FMU (the constants of its model description) against
    --satellite's.

    A pythonfmu plant takes the satellite as parameters, bound in the SSP
    file; the native plant has it compiled in, so a folder built for another
    satellite would run the loop on that one, under this one's name.
    """
    built = {v.name: (v.start, v.unit or "") for v in description.modelVariables if v.variability == "constant"}
    expected = "ATS-D (no --satellite)" if satellite_file is None else f"--satellite {satellite_file}"
    rebuild = (f"rebuild it with `python -m fmu build --native"
               f"{'' if satellite_file is None else f' --satellite {satellite_file}'} --out DIR`")
    if not built:                             # a general satellite's plant has its satellite as a fingerprint only
        raise ValueError(f"--fmus: {fmu_name} was built for a general satellite, not for {expected}; {rebuild}")
    si = satellite.to_si()                    # what the build compiled in (FMU variables are SI)
    for name, (start, unit) in built.items():
        value = float(getattr(si, name))
        if float(start) != value:             # both written with repr(): exact
            raise ValueError(f"--fmus: {fmu_name} was built for another satellite ({name} = {float(start)!r} "
                             f"{unit} there, {value!r} {unit} in {expected}); {rebuild}")


def main(argv=None):
    parser = _OneLineParser(prog="python -m fmu", description="Build the flexsat FMUs and the loop's SSP file.")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_OneLineParser)
    build = commands.add_parser("build", help="build the plant, controller and thruster FMUs",
                                description="Build flexsat_plant.fmu, flexsat_controller.fmu and "
                                            "flexsat_thruster.fmu (FMI 2.0 co-simulation), or with "
                                            "--native the compiled, Python-free plant FMU.  The plant FMU "
                                            "is built for --satellite (either schema; a general satellite "
                                            "gives its three-axis plant, and its three-axis controller and "
                                            "thruster FMUs, which connect to the plant by variable name), "
                                            "--modes and --zeta set the start values of its n_modes and "
                                            "zeta parameters.")
    build.add_argument("--out", required=True, metavar="DIR",
                       help="output folder (created; removed again if the build fails)")
    build.add_argument("--cc", metavar="COMPILER", help="C compiler (default: $CC or cc)")
    build.add_argument("--native", action="store_true",
                       help="build the Python-free FMUs: the plant (Model Exchange and Co-Simulation in C), "
                            "the controller and the thruster (Co-Simulation in C)")
    from . import native
    native_options = build.add_argument_group("the plant FMU (--station, --nominal-input and --name: only "
                                              "with --native)")
    native.add_arguments(native_options, out=False, fmi=False)
    build.add_argument("--fmi", type=int, choices=native.FMI_VERSIONS, metavar="{2,3}",
                       help="FMI version of the native plant FMU, with --native only: 2 (default) or 3 (FMI 3.0 "
                            "Model Exchange and Co-Simulation; the plant only: the native controller and "
                            "thruster FMUs are FMI 2.0 only and are not built)")
    _add_ssp(commands)
    args = parser.parse_args(argv)
    if args.command == "ssp":
        from .build import BuildError
        try:
            with native.one_line_warnings():
                print(_write_ssp(args))
        except ValueError as error:
            print(f"error: {native.one_line(error)}", file=sys.stderr)
            return 2
        except (BuildError, native.NativeBuildError, OSError, ArithmeticError) as error:
            print(f"error: {native.one_line(error)}", file=sys.stderr)
            return 1
        except KeyboardInterrupt:
            print("error: interrupted", file=sys.stderr)
            return 130
        return 0
    if args.fmi is not None and args.fmi != 2 and not args.native:
        parser.error(f"--fmi {args.fmi} applies only with --native (the pythonfmu FMUs are FMI 2.0 only)")
    if args.native and args.fmi == 3:
        status = native.run(args)
        if status == 0:
            print("warning: --fmi 3 writes the FMI 3.0 plant FMU only: the native controller and thruster FMUs "
                  "are FMI 2.0 only (build them without --fmi 3)", file=sys.stderr)
        return status
    if args.native:
        from . import native_loop
        return native_loop.run(args)
    given = [option for dest, option in native.NATIVE_OPTIONS
             if dest not in PLANT_OPTIONS and getattr(args, dest) not in (None, [])]
    if given:
        parser.error(f"{given[0]} applies only with --native (it sets up the native plant FMU)")
    from .build import BuildError
    try:
        with native.one_line_warnings():
            written = _build_pythonfmu(args, native)
    except (BuildError, native.NativeBuildError, OSError, ValueError, ArithmeticError) as error:
        print(f"error: {native.one_line(error)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    for path in written:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
