"""Command line: ``python -m fmu build --out DIR [--native ...]``.

Without ``--native``: writes flexsat_plant.fmu, flexsat_controller.fmu and
flexsat_thruster.fmu into DIR (pythonfmu, FMI 2.0 co-simulation; see
`fmu.build`).  With ``--native``: writes the Python-free plant FMU
flexsat_native_plant.fmu (compiled C, Model Exchange and Co-Simulation; see
`fmu.native`), with ``--satellite``, ``--modes``, ``--zeta`` and
``--station`` options.  Errors are reported in one line with a non-zero
exit status.
"""

import argparse
import sys


class _OneLineParser(argparse.ArgumentParser):
    def error(self, message):
        print(f"error: {message}", file=sys.stderr)
        sys.exit(2)


def main(argv=None):
    parser = _OneLineParser(prog="python -m fmu", description="Build the flexsat FMUs.")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_OneLineParser)
    build = commands.add_parser("build", help="build the plant, controller and thruster FMUs",
                                description="Build flexsat_plant.fmu, flexsat_controller.fmu and "
                                            "flexsat_thruster.fmu (FMI 2.0 co-simulation), or with "
                                            "--native the compiled, Python-free plant FMU.")
    build.add_argument("--out", required=True, metavar="DIR", help="output folder (created)")
    build.add_argument("--cc", metavar="COMPILER", help="C compiler (default: $CC or cc)")
    build.add_argument("--native", action="store_true",
                       help="build the Python-free plant FMU (Model Exchange and Co-Simulation in C)")
    from . import native
    native_options = build.add_argument_group("with --native")
    native.add_arguments(native_options, out=False)
    args = parser.parse_args(argv)
    if args.native:
        return native.run(args)
    from .build import BuildError, build_fmus
    try:
        written = build_fmus(args.out, compiler=args.cc)
    except (BuildError, OSError, ValueError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    for path in written.values():
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
