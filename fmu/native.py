"""A Python-free plant FMU: FMI 2.0 (or FMI 3.0) Model Exchange and Co-Simulation in compiled C.

``python -m fmu.native --out DIR [--satellite FILE.toml] [--modes N] [--zeta Z]
[--station NAME:QUANTITY:POSITION[:BOOM]] [--nominal-input U] [--name NAME] [--cc CC] [--fmi {2,3}]``
writes ``DIR/flexsat_native_plant.fmu`` (the name always contains ``native``)
and prints its path; `build_native_fmu` does the same from Python.  Errors
are one line on stderr naming the option, exit status 1 (2 when the command
line does not parse, or a ``--station`` is written in the other satellite
schema's syntax), no traceback.

The satellite file may be of either schema: the paper's two-boom satellite
(`statespace.Satellite`) or a general satellite (``[[boom]]`` tables,
`statespace.GeneralSatellite`: a rigid body with any number of booms in
3-D), whose FMU is its three-axis plant (`statespace.general_plant`).
The FMU is generated from ``statespace.plant(satellite.to_si(), modes, zeta)``
(every FMU variable is SI):

- ``sources/modal_data.h`` (generated): the natural frequency of every
  modal block, the input gains ``b_j`` (the velocity rows of B), the output
  gains on the positions and velocities (C), the default zeta, the value
  references and variable names, the GUID (see below), and a comment naming the
  satellite, its quantities (a general satellite: its booms, its number of
  thrusters and a sha256 of its SI description) and a hash of the modal data.
- ``sources/flexsat_native_plant.c`` (fixed, from ``fmu/native/``): every
  FMI 2.0 function; Model Exchange gives the modal first-order ODE,
  Co-Simulation steps each mode exactly with the input held over the step
  (the closed-form zero-order hold of `statespace.discretization.zoh_blocks`,
  ported to C), for any communication step size.
- ``sources/flexsat_native_plant_core.h`` (fixed, from ``fmu/native/``): the
  model both FMI versions share (outputs, derivatives, the zero-order-hold
  step, truncation to n_modes, checks, FMU-state serialization), included by
  the template; shipped in the FMI 2.0 and the FMI 3.0 FMU.
- ``sources/fmi2*.h``: the FMI 2.0 headers (fmpy's copies; in fmi2Functions.h
  the standard ``FMI2_FUNCTION_PREFIX`` rule, which fmpy's copy disables, is
  restored, so that a source-FMU importer can link several FMUs statically).
- ``binaries/<platform>/<modelIdentifier>.so``: compiled here with the
  system C compiler (``$CC`` or ``cc``).  Another platform compiles
  ``sources/flexsat_native_plant.c`` on its own (the source files are also
  listed in the model description, for importers of source FMUs).

FMI 3.0 (``--fmi 3``, ``build_native_fmu(..., fmi_version=3)``; default name
``flexsat_native_plant_fmi3``, so that both builds can share a folder): the
same generated ``sources/modal_data.h`` (`_header`, the same modal data),
compiled with ``fmu/native/flexsat_native_plant_fmi3.c``, which includes
the FMI 2.0 template's model header (``flexsat_native_plant_core.h``), so
that both run the same arithmetic (tests/test_native_fmi3.py checks the two
builds bit for bit);
Model Exchange and Co-Simulation (no event mode, no intermediate update,
never an early return); the variables, value references, causality,
variability, units, display units, bounds and dependencies of the FMI 2.0
build (`_variables`, `_structure`), ``n_modes`` an Int32, plus the
independent variable ``time`` [s] at the value reference after all the
others; instantiationToken the fingerprint (of the FMI 3.0 template, the
shared model header, description and headers);
``binaries/x86_64-linux/<name>.so`` (FMI 3.0's platform tuple), the
standard's headers ``sources/fmi3*.h`` (fmpy's copies, unchanged, with
their BSD-2 license) and ``sources/buildDescription.xml`` naming the
source.  Every function of fmi3Functions.h is exported; those the FMU
does not provide (clocks, configuration mode, directional and adjoint
derivatives, Scheduled Execution, variable types it has none of)
return fmi3Error with a logged message.

Variables: ``zeta`` (parameter, tunable), ``n_modes`` (parameter, fixed,
Integer: see below), the inputs ``torque`` [N.m], ``force`` [N],
``thruster`` [N], the seven outputs of `statespace.signals` (plus any
stations), with the names, units and descriptions of the pythonfmu plant
FMU (`fmu/slaves/flexsat_plant_model.py`); the satellite quantities are
``local`` ``constant`` variables (they are compiled into the code and
cannot be changed without rebuilding); the continuous states use the
plant's state names (``q_rotation``, ``dq_rotation``, ``q_1``, ...) with
derivatives ``der(q_1)``, ...

``n_modes``: the FMU is compiled with N = ``modes`` flexible modes
(``--modes``), the start value of ``n_modes``, which accepts 0 .. N and
keeps the rigid-body modes and the first ``n_modes`` flexible modes: the
plant ``statespace.plant.truncate(plant, n_modes)`` (n_modes = N: the
compiled plant, to the bit).  It is fixed: set before or during
initialization (instantiated, initialization mode).  The dropped modes
stay in the state vector (Model Exchange: 2 (rigid + N) continuous states
whatever n_modes is) with derivatives 0 and states held at 0: no input
reaches them, no output reads them; fmi2SetContinuousStates stores 0 for
them whatever it is given, a start value other than 0 for one of their
states is refused, as is an n_modes that would drop a mode whose state is
not 0.  Out of range, set with fmi2SetReal, or set after initialization:
fmi2Error naming n_modes and the accepted range, the value not taken.  An
FMU state carries n_modes (serialized layout version 2).

A general satellite's FMU: ``zeta`` and ``n_modes`` as above, no
satellite constants (the model description's description names the
satellite and its number of booms and thrusters); the signals of `statespace.general_plant.general_signals` as
scalar variables of the same names, SI units and descriptions: the inputs
``torque_x/_y/_z`` [N.m], ``force_x/_y/_z`` [N] and one per thruster of the
file, named by it [N]; the outputs ``attitude_x/_y/_z`` [rad],
``rate_x/_y/_z`` [rad/s], ``translation_x/_y/_z`` [m], per boom
``<boom>_tip_deflection_1/_2`` [m], ``<boom>_root_moment_1/_2`` [N.m] and,
where it twists, ``<boom>_root_torque`` [N.m], then the stations'; the six
rigid-body states ``q_translation_x/_y/_z``, ``q_rotation_1/_2/_3`` (about
principal axis k of the satellite's inertia) and their ``dq_`` twins come
first, then ``q_1``, ``dq_1``, ...  Its stations are
``--station NAME:QUANTITY:DISTANCE:BOOM`` (`BoomStation`): QUANTITY
deflection or bending_moment (outputs NAME_1, NAME_2, along the boom's a1
and a2), twist [rad] or torsional_moment (output NAME), DISTANCE in m from
the root of the boom named BOOM.

Bounds and defaults, as importers check them: ``zeta`` has min 0 and max
the largest double below 1 (``ZETA_MAX``: FMI's max is inclusive, the
accepted range [0, 1) is open at 1, which fmi2SetReal enforces), ``n_modes``
min 0 and max N; each satellite constant has min 0, or the smallest positive
double where `statespace.Satellite` requires it > 0 (boom length, mass per
length, bending stiffness).  The ``DefaultExperiment`` is startTime 0,
stopTime ``DEFAULT_STOP`` (1000 s) and stepSize ``DEFAULT_STEP`` (the default
communication step, 0.1 s).  Outputs in rad (attitude, twist stations) have
the display unit deg, outputs in rad/s (rate) deg/s (``DisplayUnit`` with
factor 180/pi).  ``generationTool`` is ``flexsat <version> (fmu.native)``, the
version of the installed project flexsat (else pyproject.toml's).

The GUID is a fingerprint (`_fingerprint`): a UUID (version 8) from the
sha256 of the generated modal_data.h and the model description (each with
the GUID left out), the C template and the shared model header
(``CORE_HEADER``), the FMI headers, the nominal input and the compiler
flags: two identical builds get the same GUID (reproducible), builds that
differ in any of these (e.g. the nominal input) different ones.

The states' ``nominal`` values (and fmi2GetNominalsOfContinuousStates) are
each mode's response to a ``nominal_input`` (default 1e-3 N or N m) on its
strongest input, so that a Model Exchange importer's absolute tolerances
(tolerance x nominal) fit the modal coordinates, which span many decades.

A zeta out of [0, 1), a non-finite input or state, a non-positive or
non-finite communication step, a call in the wrong state: fmi2Error with a
logged message naming the function, the variable and the value; the value is
not taken.  A step that would overflow (zero-order-hold factors or states not
finite: a communication step past about 1e154 s, or states past about 1e300)
and a read of an output or derivative that is not finite: fmi2Error with a
logged message, and the instance is left as it was (no error state), so that
the importer can retry with a smaller step or restore an FMU state.
fmi2DoStep is synchronous (never fmi2Pending): a status kind the
fmi2Get*Status functions cannot provide (all but fmi2LastSuccessfulTime of
fmi2GetRealStatus and fmi2Terminated of fmi2GetBooleanStatus) returns
fmi2Discard, as FMI 2.0 (2.1.3) says for a status the slave cannot return,
logged in debug mode only (category logStatusDiscard), the instance left as
it was.  fmi2SetDebugLogging with an unknown category takes the known ones,
logs a warning naming it (logStatusWarning) and returns fmi2Warning.  See
fmu/native/flexsat_native_plant.c for the state machine.

Inputs of a build are checked before any work, each error naming the
parameter (the command-line option) and the accepted range: ``modes`` in
[1, MAX_MODES], at most MAX_STATIONS stations (`statespace.limits`), zeta in
[0, 1), a finite nominal input > 0; station names unique, made of letters,
digits and ``_`` (not starting with a digit) and different from every other
variable of the FMU (inputs, outputs, zeta, n_modes, the satellite's
constants, the states ``q_*``, ``dq_*``; a general satellite: every output a
station gives); station positions finite and on the satellite
(displacement: u in [-(R + L0), R + L0], bending moment: z in [0, L0], in
m; a general satellite: a boom of the satellite, the distance in [0, its
length]); a station of the other schema (a `Station` for a general
satellite, a `BoomStation` for the paper's) refused; the output folder not
an existing file and writable; the C compiler an existing program.  A
failed build leaves no folder it created and no partial file; the FMU is
written under a unique temporary name in the output folder and renamed into
place, so concurrent builds into one folder do not collide.
"""

__all__ = ["build_native_fmu", "NativeBuildError", "main", "add_arguments", "run", "MODEL_IDENTIFIER",
           "TEMPLATE", "output_folder", "find_compiler", "one_line", "one_line_warnings", "station_options",
           "StationSyntaxError"]

import argparse
import contextlib
import hashlib
import math
import numbers
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import uuid
import warnings
import zipfile
from collections import namedtuple
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np

from statespace.limits import MAX_MODES, MAX_STATIONS
from statespace.satellite import _PARAMETERS as _SATELLITE_PARAMETERS
from statespace.signals import FMI_BASE_UNITS, INPUTS, OUTPUTS, SATELLITE_QUANTITIES, fmi_unit
from statespace.validation import count_at_least

HERE = Path(__file__).resolve().parent
TEMPLATE_DIR = HERE / "native"
TEMPLATE = TEMPLATE_DIR / "flexsat_native_plant.c"
SOURCE_NAME = "flexsat_native_plant.c"
#: the model both templates include (FMI-version independent), shipped beside them in sources/
CORE_HEADER = TEMPLATE_DIR / "flexsat_native_plant_core.h"
HEADER_NAME = "modal_data.h"
FMI_HEADERS = ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h")
MODEL_IDENTIFIER = "flexsat_native_plant"
#: the FMI 3.0 build: its C template (the same generated modal_data.h), the standard's headers, its default name
TEMPLATE_FMI3 = TEMPLATE_DIR / "flexsat_native_plant_fmi3.c"
SOURCE_NAME_FMI3 = "flexsat_native_plant_fmi3.c"
FMI3_HEADERS = ("fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h")
MODEL_IDENTIFIER_FMI3 = "flexsat_native_plant_fmi3"
FMI_VERSIONS = (2, 3)
DEFAULT_STEP = 0.1       # s: the DefaultExperiment's stepSize (the default communication step)
DEFAULT_STOP = 1000.0    # s: the DefaultExperiment's stopTime (a few periods of the slowest ATS-D mode)
DEFAULT_MODES = 10
DEFAULT_ZETA = 1e-3
NOMINAL_INPUT = 1e-3     # N, N m: the input scale behind the states' nominal values

#: unit name -> exponents of the SI base units (one table for every FMU: statespace.signals)
UNITS = FMI_BASE_UNITS
#: unit name -> (display unit, factor): displayed value = factor * value (FMI 2.0 DisplayUnit); every output in
#: rad (attitude, twist) is displayed in deg, every output in rad/s (rate) in deg/s
DISPLAY_UNITS = {"rad": ("deg", 180 / math.pi), "rad/s": ("deg/s", 180 / math.pi)}
#: the largest double below 1: zeta's max (the accepted range [0, 1) is open at 1; FMI's max is inclusive)
ZETA_MAX = math.nextafter(1.0, 0.0)
#: the smallest positive double: the min of a satellite quantity that must be > 0 (FMI's min is inclusive)
SMALLEST_POSITIVE = math.ulp(0.0)
#: satellite quantity -> may it be 0 (`statespace.Satellite`: else it must be > 0); all must be finite
CONSTANT_MAY_BE_ZERO = {name: may_be_zero for name, _, may_be_zero in _SATELLITE_PARAMETERS}
#: a GUID's stand-in while the build inputs it fingerprints are hashed (`_fingerprint`)
GUID_PLACEHOLDER = "{00000000-0000-0000-0000-000000000000}"


def _version():
    """The version of the project flexsat: its installed metadata, else pyproject.toml's."""
    from importlib import metadata
    try:
        return metadata.version("flexsat")
    except metadata.PackageNotFoundError:
        import tomllib
        with open(HERE.parent / "pyproject.toml", "rb") as file:
            return tomllib.load(file)["project"]["version"]


VERSION = _version()
GENERATION_TOOL = f"flexsat {VERSION} (fmu.native)"


ZETA_DESCRIPTION = "viscous damping ratio of every flexible mode, in [0, 1)"
N_MODES_DESCRIPTION = ("number of flexible modes kept, in frequency order (0 .. {n}: this FMU is compiled with {n}; "
                       "the states of the others are held at 0)")


class NativeBuildError(RuntimeError):
    """A build step failed (message fit for one line)."""


def one_line(error):
    """The message of `error` on one line (a compiler's or a parser's multi-line text joined with ' | ')."""
    text = str(error).strip() or type(error).__name__
    return " | ".join(line.strip() for line in text.splitlines() if line.strip())


# -- checks of the build's inputs, before any work ----------------------------------------------

#: the parameter names of `build_native_fmu`, as its errors name them
API_LABELS = {"modes": "modes", "zeta": "zeta", "stations": "stations", "nominal_input": "nominal_input",
              "name": "name", "out_dir": "out_dir", "compiler": "compiler", "fmi_version": "fmi_version"}
#: the same, as the command line's errors name them
CLI_LABELS = {"modes": "--modes", "zeta": "--zeta", "stations": "--station", "nominal_input": "--nominal-input",
              "name": "--name", "out_dir": "--out", "compiler": "--cc", "fmi_version": "--fmi"}

#: the longest modelIdentifier: <name>.fmu and the temporary folder .<name>.XXXXXXXX.partial must fit in the
#: 255 bytes of a file name
MAX_NAME_LENGTH = 200
STATION_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
STATE_NAME = re.compile(r"d?q_(translation|rotation|[0-9]+)\Z")
QUANTITIES = ("displacement", "bending_moment")
#: a general satellite's states: q_translation_x/_y/_z, q_rotation_1/_2/_3 (about principal axis k), q_1, ...
GENERAL_STATE_NAME = re.compile(r"d?q_(translation_[xyz]|rotation_[123]|[0-9]+)\Z")
#: a general satellite's station quantities -> the suffixes of their outputs (statespace.general_plant.BoomStation)
GENERAL_QUANTITIES = {"deflection": ("_1", "_2"), "bending_moment": ("_1", "_2"), "twist": ("",),
                      "torsional_moment": ("",)}
#: the rigid-body blocks of the plant: the paper's satellite (translation, rotation), a general one (six)
RIGID_BLOCKS = {False: 2, True: 6}


def _check_modes(modes, label):
    return count_at_least(label, modes, 1, "flexible modes kept", maximum=MAX_MODES)


def _real(value):
    """`value` as a float if it is a real number (not a bool), else None; an int too large for a float is inf."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return None
    try:
        return float(value)
    except OverflowError:
        return math.inf if value > 0 else -math.inf


def _check_zeta(zeta, label):
    value = _real(zeta)
    if value is None:
        raise ValueError(f"{label} must be a number in [0, 1) (one damping ratio for every flexible mode), "
                         f"got {zeta!r}")
    if not (math.isfinite(value) and 0 <= value < 1):
        raise ValueError(f"{label} = {value!r} out of range [0, 1) (one damping ratio for every flexible mode)")
    return value


def _check_nominal_input(nominal_input, label):
    value = _real(nominal_input)
    if value is None:
        raise ValueError(f"{label} must be a finite number > 0 (N, N m), got {nominal_input!r}")
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{label} = {value!r} out of range: accepted range is (0, inf) (N, N m), finite")
    return value


def _check_name(name, label):
    if not (isinstance(name, str) and name.isidentifier() and name.isascii() and "native" in name
            and len(name) <= MAX_NAME_LENGTH):
        shown = name if not isinstance(name, str) or len(name) <= 60 else f"{name[:40]}... ({len(name)} characters)"
        raise ValueError(f"{label} must be a C identifier (ASCII letters, digits, '_') of 6 to {MAX_NAME_LENGTH} "
                         f"characters containing 'native', got {shown!r}")
    return name


def _reserved(name):
    """What `name` already is in every native FMU (``None`` if it is free for a station)."""
    if name in OUTPUTS:
        return "standard output"
    if name in INPUTS:
        return "input"
    if name in ("zeta", "n_modes"):
        return "parameter"
    if name in {n for n, _, _ in SATELLITE_QUANTITIES}:
        return "constant"
    if STATE_NAME.match(name):
        return "state (q_translation, q_rotation, q_1, ... and dq_*)"
    return None


def _is_general(satellite):
    from statespace.general_satellite import GeneralSatellite
    return isinstance(satellite, GeneralSatellite)


def _general_reserved(satellite):
    """name -> what it already is in the native FMU of the general `satellite` (without stations)."""
    from statespace.general_plant import general_signals
    inputs, outputs = general_signals(satellite)
    reserved = {name: "standard output" for name in outputs}
    reserved.update({name: "input" for name in inputs})
    reserved.update(zeta="parameter", n_modes="parameter")
    return reserved


def _station_where(station, k, label):
    text = getattr(station, "text", None)
    return f"{label} {text!r}" if text is not None else f"{label}[{k}]"


def _check_stations(stations, satellite, label):
    """`stations` checked against the SI `satellite`.

    The paper's satellite: items with name, quantity, position, boom (`statespace.Station`); a general
    satellite: `_check_general_stations`.  Items of the command line also carry their ``text``, which the
    errors quote.
    """
    if _is_general(satellite):
        return _check_general_stations(stations, satellite, label)
    from statespace.general_plant import BoomStation
    stations = tuple(stations)
    for k, station in enumerate(stations):
        if isinstance(station, BoomStation):
            raise ValueError(f"{_station_where(station, k, label)}: a BoomStation is a station of a general "
                             f"satellite; the paper's two-boom satellite takes statespace.Station(name, quantity, "
                             f"position, boom) with quantity 'displacement' or 'bending_moment'")
    if len(stations) > MAX_STATIONS:
        raise ValueError(f"{label}: {len(stations)} stations, at most {MAX_STATIONS} are accepted "
                         f"(statespace.limits.MAX_STATIONS)")
    half = satellite.body_radius + satellite.boom_length
    seen = {}
    for k, station in enumerate(stations):
        where = _station_where(station, k, label)
        name, quantity = getattr(station, "name", None), getattr(station, "quantity", None)
        position, boom = getattr(station, "position", None), getattr(station, "boom", None)
        if not (isinstance(name, str) and STATION_NAME.match(name)):
            raise ValueError(f"{where}: name {name!r} is not a valid variable name for this FMU (ASCII letters, "
                             f"digits and '_', not starting with a digit)")
        kind = _reserved(name)
        if kind:
            raise ValueError(f"{where}: name {name!r} clashes with the FMU's {kind} of that name "
                             f"(station names must differ from every other variable)")
        if name in seen:
            raise ValueError(f"{where}: name {name!r} is already used by {seen[name]} "
                             f"(station names must be unique)")
        seen[name] = where
        if quantity not in QUANTITIES:
            raise ValueError(f"{where}: quantity {quantity!r} must be 'displacement' or 'bending_moment'")
        if isinstance(boom, bool) or not isinstance(boom, numbers.Integral) or boom not in (1, 2):
            raise ValueError(f"{where}: boom {boom!r} must be 1 or 2")
        if quantity == "displacement":
            low, high = -half, half
            what = "u from the centre of mass: [-(R + L0), R + L0]"
        else:
            low, high = 0.0, satellite.boom_length
            what = "z from the root of the boom: [0, L0]"
        value = _real(position)
        slack = 1e-12 * high                    # a tip typed as R + L0 may differ by an ulp
        if value is None or not (math.isfinite(value) and low - slack <= value <= high + slack):
            problem = "off the satellite" if value is not None and math.isfinite(value) else "not a finite number"
            raise ValueError(f"{where}: position {position!r} is {problem}: accepted range is "
                             f"[{low:.12g}, {high:.12g}] m ({what}, in m)")
    return stations


def _check_general_stations(stations, satellite, label):
    """`stations` of the general SI `satellite` (items with name, quantity, boom and distance -- or, from the
    command line, position) checked; returns them as `statespace.general_plant.BoomStation` objects.

    Names: variable names; the outputs they give (``<name>_1``, ``<name>_2`` for deflection and
    bending_moment, ``<name>`` for twist and torsional_moment) unique and different from every other
    variable of the FMU; booms: the satellite's booms' names; distances in [0, length of that boom] (m).
    """
    from statespace import Station
    from statespace.general_plant import BoomStation
    stations = tuple(stations)
    if len(stations) > MAX_STATIONS:
        raise ValueError(f"{label}: {len(stations)} stations, at most {MAX_STATIONS} are accepted "
                         f"(statespace.limits.MAX_STATIONS)")
    reserved = _general_reserved(satellite)
    booms = {boom.name: boom for boom in satellite.booms}
    names, outputs, checked = {}, {}, []
    for k, station in enumerate(stations):
        where = _station_where(station, k, label)
        if isinstance(station, Station):
            raise ValueError(f"{where}: a statespace.Station is a station of the paper's two-boom satellite; "
                             f"{satellite.name!r} is a general satellite, which takes "
                             f"statespace.general_plant.BoomStation(name, boom, distance, quantity)")
        name, quantity = getattr(station, "name", None), getattr(station, "quantity", None)
        boom = getattr(station, "boom", None)
        distance = getattr(station, "distance", getattr(station, "position", None))
        if not (isinstance(name, str) and STATION_NAME.match(name)):
            raise ValueError(f"{where}: name {name!r} is not a valid variable name for this FMU (ASCII letters, "
                             f"digits and '_', not starting with a digit)")
        if not isinstance(quantity, str) or quantity not in GENERAL_QUANTITIES:
            raise ValueError(f"{where}: quantity {quantity!r} must be one of "
                             f"{', '.join(repr(q) for q in GENERAL_QUANTITIES)} (a general satellite)")
        if name in names:
            raise ValueError(f"{where}: name {name!r} is already used by {names[name]} "
                             f"(station names must be unique)")
        names[name] = where
        for output in (name + suffix for suffix in GENERAL_QUANTITIES[quantity]):
            kind = reserved.get(output) or ("state (q_translation_x, ..., q_rotation_1, ..., q_1, ... and "
                                            "dq_*)" if GENERAL_STATE_NAME.match(output) else None)
            if kind:
                raise ValueError(f"{where}: output {output!r} clashes with the FMU's {kind} of that name "
                                 f"(station outputs must differ from every other variable)")
            if output in outputs:
                raise ValueError(f"{where}: output {output!r} is already an output of {outputs[output]} "
                                 f"(station outputs must be unique)")
            outputs[output] = where
        if not isinstance(boom, str) or boom not in booms:
            raise ValueError(f"{where}: boom {boom!r} must be the name of one of the satellite's booms "
                             f"({', '.join(repr(b) for b in booms)})")
        length = booms[boom].length
        value = _real(distance)
        slack = 1e-12 * length
        if value is None or not (math.isfinite(value) and -slack <= value <= length + slack):
            problem = "off the boom" if value is not None and math.isfinite(value) else "not a finite number"
            raise ValueError(f"{where}: distance {distance!r} is {problem}: accepted range is "
                             f"[0, {length:.12g}] m (from the root of boom {boom!r}, in m)")
        checked.append(BoomStation(name, boom, min(max(value, 0.0), length), quantity))
    return tuple(checked)


def find_compiler(compiler=None, label="compiler"):
    """The path of the C compiler: `compiler`, else ``$CC``, else ``cc`` or ``gcc`` on PATH.

    Raises `ValueError` naming `label` (or ``$CC``) if the one asked for is not an executable program,
    `NativeBuildError` if there is none at all.
    """
    if compiler is not None:
        source, program = label, compiler
    elif os.environ.get("CC"):
        source, program = "$CC", os.environ["CC"]
    else:
        found = shutil.which("cc") or shutil.which("gcc")
        if not found:
            raise NativeBuildError(f"no C compiler found (give {label} or set CC): the FMU binaries are "
                                   f"compiled at build time")
        return found
    found = shutil.which(program) if isinstance(program, (str, os.PathLike)) and str(program) else None
    if not found:
        raise ValueError(f"{source} {str(program)!r}: no such C compiler (not an executable file, nor a program "
                         f"on PATH)")
    return found


@contextlib.contextmanager
def output_folder(path, label="out_dir"):
    """The output folder `path`, created if missing; removed again (with the parents created) if the body fails.

    Checked before any work: not an existing file, creatable, writable (a temporary file is made and removed).
    Errors name `label`.  Yields the folder as a `Path`.
    """
    if not isinstance(path, (str, os.PathLike)) or not str(path).strip():
        raise ValueError(f"{label}: the output folder must be a non-empty path, got {path!r}")
    folder = Path(path)
    created = []
    try:
        if folder.exists() and not folder.is_dir():
            raise ValueError(f"{label} {str(folder)!r}: exists and is not a folder")
        probe = folder
        while not probe.exists():
            created.append(probe)
            if probe.parent == probe:
                break
            probe = probe.parent
        if created and not probe.is_dir():
            raise ValueError(f"{label} {str(folder)!r}: {str(probe)!r} is not a folder")
    except OSError as error:
        raise ValueError(f"{label} {str(folder)!r}: {error.strerror or error}") from None

    def remove_created():
        for directory in created:          # deepest first; only if still empty (nothing of anyone else)
            with contextlib.suppress(OSError):
                directory.rmdir()

    try:
        folder.mkdir(parents=True, exist_ok=True)
        handle, probe_file = tempfile.mkstemp(dir=folder, prefix=".flexsat_write_test_")
        os.close(handle)
        os.unlink(probe_file)
    except OSError as error:
        remove_created()
        raise ValueError(f"{label} {str(folder)!r}: cannot write there ({error.strerror or error})") from None
    try:
        yield folder
    except BaseException:
        remove_created()
        raise


# -- the plant's data -----------------------------------------------------------------

def _nominals(omega, b, scale):
    """Nominal magnitude of each state: its response to an input of `scale` (SI) on the strongest input.

    Flexible mode j: the static deflection max_i |b_ji| scale / w_j^2 and w_j times it; rigid-body
    mode: the motion after 1 s of that force, max|b| scale / 2 and max|b| scale.  Importers
    derive absolute tolerances from these (abstol = reltol * nominal); 1 where a mode is not excited.
    """
    nominal = np.ones(2 * omega.size)
    with np.errstate(over="ignore", under="ignore"):     # checked by _build, naming nominal_input
        _fill_nominals(nominal, omega, b, scale)
    return nominal


def _fill_nominals(nominal, omega, b, scale):
    for j, w in enumerate(omega):
        gain = float(np.max(np.abs(b[j]))) * scale
        if gain == 0:
            continue
        if w == 0:
            nominal[2 * j], nominal[2 * j + 1] = gain / 2, gain
        else:
            nominal[2 * j], nominal[2 * j + 1] = gain / w**2, gain / w


def _modal_data(satellite, modes, zeta, stations, nominal_input):
    """Everything the generated code needs, from `statespace.plant` of the SI satellite.

    The paper's satellite: the signals of `statespace.signals`, its quantities as constants; a general
    satellite (`GeneralSatellite`): the signals of `statespace.general_plant.general_signals`, no constants.
    """
    import statespace
    from statespace.plant import modal_parameters

    general = _is_general(satellite)
    sat = satellite.to_si()      # modes, zeta, stations, nominal_input: checked by _build
    system = statespace.plant(sat, modes=int(modes), zeta=float(zeta), stations=tuple(stations))
    omega, _ = modal_parameters(system)
    a = np.asarray(system.A, float)
    b = np.asarray(system.B, float)
    c = np.asarray(system.C, float)
    d = np.asarray(system.D, float)
    if np.any(b[0::2] != 0):
        raise NativeBuildError("the plant's B acts on position states: not the modal form this FMU is built for")
    if np.any(d != 0):
        raise NativeBuildError("the plant has a feed-through D: not supported by the native FMU (D = 0)")
    blocks = omega.size
    rigid = int(np.count_nonzero(omega == 0))
    expected = RIGID_BLOCKS[general]
    if rigid != expected or np.any(omega[:expected] != 0):
        raise NativeBuildError(f"expected the {'six' if general else 'two'} rigid-body blocks (w = 0) first")
    inputs, outputs = (_general_signals if general else _paper_signals)(sat, stations)
    if [n for n, _, _ in inputs] != list(system.input_labels) \
            or [n for n, _, _ in outputs] != list(system.output_labels):
        raise NativeBuildError("the plant's inputs or outputs are not the signals the native FMU names")
    states = list(system.state_labels)
    constants = () if general else SATELLITE_QUANTITIES
    return {
        "satellite": sat, "general": general, "system": system, "modes": int(modes), "zeta": float(zeta),
        "omega": omega, "omega_sq": -a[1::2, 0::2].diagonal().copy(),
        "b": b[1::2].copy(), "c_position": c[:, 0::2].copy(), "c_velocity": c[:, 1::2].copy(),
        "nominal": _nominals(omega, b[1::2], nominal_input),
        "blocks": blocks, "rigid": rigid, "inputs": inputs, "outputs": outputs, "states": states,
        "constants": constants, "constant_values": [float(getattr(sat, n)) for n, _, _ in constants],
        "satellite_hash": _satellite_hash(sat) if general else None,
    }


def _paper_signals(sat, stations):
    """(inputs, outputs) of the paper's satellite: lists of (name, FMI unit, description)."""
    from statespace.signals import INPUTS, OUTPUTS, signal_description

    station_names = [s.name for s in stations]
    if len(set(station_names)) != len(station_names) or set(station_names) & set(OUTPUTS):
        raise NativeBuildError("station names must be unique and differ from the standard outputs")
    outputs = []
    for name in list(OUTPUTS) + station_names:
        if name in OUTPUTS:
            unit = fmi_unit(name)
            description = signal_description(name)
        else:
            station = next(s for s in stations if s.name == name)
            if station.quantity == "displacement":
                unit = "m"
                description = (f"transverse displacement at u = {station.position!r} m from the centre of mass "
                               f"(station)")
            else:
                unit = "N.m"
                description = (f"bending moment at z = {station.position!r} m from the root of boom "
                               f"{station.boom} (station)")
        outputs.append((name, unit, description))
    inputs = [(name, fmi_unit(name), signal_description(name) + " (held over each step)")
              for name in INPUTS]
    return inputs, outputs


def _general_signals(sat, stations):
    """(inputs, outputs) of a general satellite (`general_signals`): lists of (name, FMI unit, description)."""
    from statespace.general_plant import general_signals
    from statespace.signals import unit_of_kind

    def unit(kind):
        return unit_of_kind(kind, "SI").replace(" ", ".")

    inputs, outputs = general_signals(sat, stations)
    return ([(name, unit(kind), description + " (held over each step)") for name, (kind, description)
             in inputs.items()],
            [(name, unit(kind), description) for name, (kind, description) in outputs.items()])


def _satellite_hash(sat):
    """sha256 of a general satellite's description (`GeneralSatellite.as_dict`, JSON with sorted keys)."""
    import json
    return hashlib.sha256(json.dumps(sat.as_dict(), sort_keys=True).encode()).hexdigest()


def _layout(data):
    """Value references, in ModelVariables order."""
    n_in, n_out, n_x = len(data["inputs"]), len(data["outputs"]), 2 * data["blocks"]
    vr = {"zeta": 0, "input0": 1, "output0": 1 + n_in}
    vr["constant0"] = vr["output0"] + n_out
    vr["n_modes"] = vr["constant0"] + len(data["constants"])
    vr["state0"] = vr["n_modes"] + 1
    vr["derivative0"] = vr["state0"] + n_x
    vr["time"] = vr["derivative0"] + n_x      # FMI 3.0 only: its independent variable, after all the others
    return vr


def _state_description(label, omega):
    kind, _, mode = label.partition("_")
    what = "rate of " if kind == "dq" else ""
    rigid, _, axis = mode.partition("_")
    if mode in ("translation", "rotation"):
        body = f"the rigid-body {mode} mode (mass-normalized mode shape)"
    elif rigid == "translation":
        body = f"the rigid-body translation mode along {axis} (mass-normalized mode shape)"
    elif rigid == "rotation":
        body = (f"the rigid-body rotation mode about principal axis {axis} of the satellite's inertia "
                f"(mass-normalized mode shape)")
    else:
        body = f"flexible mode {mode} (w = {omega:.6g} rad/s, mass-normalized mode shape)"
    return f"{what}modal coordinate of {body}"


# -- generated C ---------------------------------------------------------------------------

def _c_double(value):
    value = float(value)
    if not np.isfinite(value):
        raise NativeBuildError(f"non-finite modal data {value!r}: cannot be compiled")
    return repr(value)


def _c_string(text):
    if not all(32 <= ord(ch) < 127 for ch in text):
        raise NativeBuildError(f"name {text!r}: only printable ASCII can go into the generated C code")
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _c_comment(text):
    """`text` safe inside a C comment: printable ASCII (others as \\uXXXX), '/' and '*' escaped (no comment
    end or nested comment start, which -Wcomment reports)."""
    safe = "".join(ch if 32 <= ord(ch) < 127 else f"\\u{ord(ch):04x}" for ch in text)
    return safe.replace("/", "\\/").replace("*", "\\*")


_XML_INVALID = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")


def _xml_text(text):
    """`text` with the characters XML 1.0 cannot hold (control characters) written as \\xNN."""
    return _XML_INVALID.sub(lambda m: f"\\x{ord(m.group()):02x}", text)


def _c_array(values, per_line=3):
    items = [_c_double(v) for v in values]
    lines = [", ".join(items[k:k + per_line]) for k in range(0, len(items), per_line)]
    return "{\n    " + ",\n    ".join(lines) + "\n}"


def _c_matrix(rows):
    return "{\n" + ",\n".join("    " + _c_array(row).replace("\n", "\n    ") for row in rows) + "\n}"


def _data_hash(data):
    digest = hashlib.sha256()
    for key in ("omega", "omega_sq", "b", "c_position", "c_velocity"):
        digest.update(np.ascontiguousarray(data[key], dtype="<f8").tobytes())
    digest.update(repr((data["zeta"], data["inputs"], data["outputs"], data["states"])).encode())
    return digest.hexdigest()


def _header(data, vr, guid, model_identifier, data_hash):
    sat = data["satellite"]
    constants = data["constants"]
    if data["general"]:
        booms = ", ".join(boom.name for boom in sat.booms)
        about = (f" * General satellite (three-axis plant): {len(sat.booms)} booms ({_c_comment(booms)}), "
                 f"{len(sat.thrusters)} thrusters\n"
                 f" * Satellite sha256 (its SI description, GeneralSatellite.as_dict as JSON): "
                 f"{data['satellite_hash']}")
        rigid = "rigid translations x, y, z, rigid rotations about principal axes 1, 2, 3"
    else:
        about = "\n".join(f" *   {name} = {getattr(sat, name)!r} {unit}" for name, unit, _ in constants)
        rigid = "rigid translation, rigid rotation"
    names = lambda items: "{" + ", ".join(_c_string(i) for i in items) + "}"   # noqa: E731
    if constants:
        constant_arrays = f"""/* the satellite's quantities (SI), informative constants */
static const double flexsat_real_constants[FLEXSAT_N_REAL_CONSTANTS] = {_c_array(data['constant_values'])};
static const char *const flexsat_constant_names[FLEXSAT_N_REAL_CONSTANTS] = {names(n for n, _, _ in constants)};"""
    else:     # C has no empty arrays: one placeholder each, never read (no value reference maps to it)
        constant_arrays = """/* no Real constants (a general satellite): placeholders, never read */
static const double flexsat_real_constants[1] = {0.0};
static const char *const flexsat_constant_names[1] = {""};"""
    return f"""/*
 * modal_data.h -- GENERATED by {GENERATION_TOOL} (fmu/native.py); do not edit.
 *
 * Satellite: {_c_comment(sat.name)} (SI)
{about}
 * Flexible modes: {data['modes']} (the parameter n_modes keeps 0 .. {data['modes']}), default zeta = {data['zeta']!r}
 * Modal data sha256: {data_hash}
 *
 * Blocks j = 0 .. N_BLOCKS-1 ({rigid}, flexible modes 1, 2, ...):
 * states x[2j] = q_j, x[2j+1] = dq_j; der(dq_j) = -omega_sq[j] q_j - 2 zeta omega[j] dq_j + b[j] . u;
 * outputs y[k] = sum_j c_position[k][j] q_j + c_velocity[k][j] dq_j.
 */
#ifndef FLEXSAT_MODAL_DATA_H
#define FLEXSAT_MODAL_DATA_H

#define FLEXSAT_MODEL_IDENTIFIER {_c_string(model_identifier)}
#define FLEXSAT_GUID {_c_string(guid)}

#define FLEXSAT_N_BLOCKS {data['blocks']}
#define FLEXSAT_N_RIGID {data['rigid']}
#define FLEXSAT_N_FLEXIBLE {data['modes']}
#define FLEXSAT_N_STATES {2 * data['blocks']}
#define FLEXSAT_N_INPUTS {len(data['inputs'])}
#define FLEXSAT_N_OUTPUTS {len(data['outputs'])}
#define FLEXSAT_N_REAL_CONSTANTS {len(constants)}
#define FLEXSAT_ZETA_DEFAULT {_c_double(data['zeta'])}

/* value references (modelDescription.xml) */
#define FLEXSAT_VR_ZETA {vr['zeta']}u
#define FLEXSAT_VR_INPUT0 {vr['input0']}u
#define FLEXSAT_VR_OUTPUT0 {vr['output0']}u
#define FLEXSAT_VR_CONSTANT0 {vr['constant0']}u
#define FLEXSAT_VR_N_MODES {vr['n_modes']}u
#define FLEXSAT_VR_STATE0 {vr['state0']}u
#define FLEXSAT_VR_DERIVATIVE0 {vr['derivative0']}u

/* natural frequencies (rad/s), 0 for the rigid-body blocks, and their squares (-A[2j+1][2j]) */
static const double flexsat_omega[FLEXSAT_N_BLOCKS] = {_c_array(data['omega'])};
static const double flexsat_omega_sq[FLEXSAT_N_BLOCKS] = {_c_array(data['omega_sq'])};

/* generalized force of a unit input on each mass-normalized mode: B[2j+1][i] */
static const double flexsat_b[FLEXSAT_N_BLOCKS][FLEXSAT_N_INPUTS] = {_c_matrix(data['b'])};

/* output gains on the modal positions C[k][2j] and velocities C[k][2j+1] */
static const double flexsat_c_position[FLEXSAT_N_OUTPUTS][FLEXSAT_N_BLOCKS] = {_c_matrix(data['c_position'])};
static const double flexsat_c_velocity[FLEXSAT_N_OUTPUTS][FLEXSAT_N_BLOCKS] = {_c_matrix(data['c_velocity'])};

/* nominal values of the states (fmi2GetNominalsOfContinuousStates): see fmu/native.py _nominals */
static const double flexsat_nominal[FLEXSAT_N_STATES] = {_c_array(data['nominal'])};

{constant_arrays}

static const char *const flexsat_input_names[FLEXSAT_N_INPUTS] = {names(n for n, _, _ in data['inputs'])};
static const char *const flexsat_output_names[FLEXSAT_N_OUTPUTS] = {names(n for n, _, _ in data['outputs'])};
static const char *const flexsat_state_names[FLEXSAT_N_STATES] = {names(data['states'])};
static const char *const flexsat_derivative_names[FLEXSAT_N_STATES] = {names(f'der({s})' for s in data['states'])};

#endif
"""


# -- model description ---------------------------------------------------------------------

def _description(data):
    """The modelDescription's description: the satellite, the modes, the interfaces."""
    sat = data["satellite"]
    tail = (f"{data['modes']} flexible modes), compiled C: Model Exchange (modal ODE) and Co-Simulation (exact "
            f"zero-order-hold steps)")
    if not data["general"]:
        return f"Truncated modal model of a satellite with two flexible booms ({_xml_text(sat.name)}, {tail}"
    return (f"Truncated three-axis modal model of a general satellite: a rigid body with {len(sat.booms)} "
            f"flexible booms in 3-D and {len(sat.thrusters)} thrusters ({_xml_text(sat.name)}, six rigid-body "
            f"modes, {tail}")


def _variables(data, vr):
    """The FMU's variables in ModelVariables order: (attributes, FMI 2.0 type, type attributes) each; a
    derivative's ``derivative`` attribute holds its state's name (each FMI version writes its own reference)."""
    sat = data["satellite"]
    variables = []

    def add(name, value_reference, description, causality, variability, kind="Real", initial=None, **typed):
        attributes = {"name": name, "valueReference": str(value_reference), "description": description,
                      "causality": causality, "variability": variability}
        if initial:
            attributes["initial"] = initial
        variables.append((attributes, kind, {k: v for k, v in typed.items() if v is not None}))

    add("zeta", vr["zeta"], ZETA_DESCRIPTION, "parameter", "tunable", initial="exact",
        unit="1", min="0.0", max=repr(ZETA_MAX), start=repr(data["zeta"]))
    for k, (name, unit, description) in enumerate(data["inputs"]):
        add(name, vr["input0"] + k, description, "input", "continuous", unit=unit, start="0.0")
    for k, (name, unit, description) in enumerate(data["outputs"]):
        add(name, vr["output0"] + k, description, "output", "continuous", initial="calculated",
            unit=unit, displayUnit=DISPLAY_UNITS[unit][0] if unit in DISPLAY_UNITS else None)
    for k, (name, unit, text) in enumerate(data["constants"]):
        add(name, vr["constant0"] + k, f"{text} ({unit.replace('.', ' ')}; built into this FMU: {_xml_text(sat.name)})",
            "local", "constant", initial="exact", unit=unit,
            min="0.0" if CONSTANT_MAY_BE_ZERO[name] else repr(SMALLEST_POSITIVE),
            start=repr(data["constant_values"][k]))
    add("n_modes", vr["n_modes"], N_MODES_DESCRIPTION.format(n=data["modes"]), "parameter", "fixed",
        kind="Integer", initial="exact", min="0", max=str(data["modes"]), start=str(data["modes"]))
    states = data["states"]
    for k, label in enumerate(states):
        add(label, vr["state0"] + k, _state_description(label, data["omega"][k // 2]), "local", "continuous",
            initial="exact", start="0.0", nominal=repr(float(data["nominal"][k])))
    for k, label in enumerate(states):
        add(f"der({label})", vr["derivative0"] + k, f"time derivative of {label}", "local", "continuous",
            initial="calculated", derivative=label)
    assert len(variables) == vr["derivative0"] + 2 * data["blocks"]
    return variables


def _structure(data):
    """Which knowns each unknown reads, by variable name: (outputs, derivatives, initial unknowns), each a list
    of (unknown, [known, ...]) in ModelVariables order."""
    input_names = [n for n, _, _ in data["inputs"]]
    states = data["states"]
    b, cq, cv = data["b"], data["c_position"], data["c_velocity"]
    omega_sq, omega = data["omega_sq"], data["omega"]

    def output_dependencies(k):
        found = []
        for j in range(data["blocks"]):
            if cq[k, j] != 0:
                found.append(states[2 * j])
            if cv[k, j] != 0:
                found.append(states[2 * j + 1])
        return found

    def derivative_dependencies(k, initial):
        j = k // 2
        if k % 2 == 0:
            return [states[k + 1]]
        found = []
        if omega_sq[j] != 0:
            found.append(states[k - 1])
        if omega[j] != 0:
            found.append(states[k])
        found += [input_names[i] for i in range(len(input_names)) if b[j, i] != 0]
        if initial and omega[j] != 0:
            found += ["zeta", "n_modes"]      # a dropped flexible block's is 0
        return found

    outputs = [(name, output_dependencies(k)) for k, (name, _, _) in enumerate(data["outputs"])]
    derivatives = [(f"der({label})", derivative_dependencies(k, initial=False)) for k, label in enumerate(states)]
    initial = outputs + [(f"der({label})", derivative_dependencies(k, initial=True)) for k, label in enumerate(states)]
    return outputs, derivatives, initial


def _unit_definitions(root, variables):
    units = ET.SubElement(root, "UnitDefinitions")
    used = sorted({t.get("unit") for _, _, t in variables if t.get("unit")})
    for name in used:
        unit = ET.SubElement(units, "Unit", name=name)
        ET.SubElement(unit, "BaseUnit", {k: str(e) for k, e in UNITS[name].items()})
        if name in DISPLAY_UNITS:
            display, factor = DISPLAY_UNITS[name]
            ET.SubElement(unit, "DisplayUnit", name=display, factor=repr(factor))


def _model_description(data, vr, guid, model_identifier):
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "2.0",
        "modelName": model_identifier,
        "guid": guid,
        "description": _description(data),
        "author": "flexsat",
        "generationTool": GENERATION_TOOL,
        "variableNamingConvention": "flat",
        "numberOfEventIndicators": "0",
    })
    common = {"modelIdentifier": model_identifier, "needsExecutionTool": "false",
              "canBeInstantiatedOnlyOncePerProcess": "false", "canNotUseMemoryManagementFunctions": "false",
              "canGetAndSetFMUstate": "true", "canSerializeFMUstate": "true",
              "providesDirectionalDerivative": "false"}
    me = ET.SubElement(root, "ModelExchange", {**common, "completedIntegratorStepNotNeeded": "true"})
    cs = ET.SubElement(root, "CoSimulation", {**common, "canHandleVariableCommunicationStepSize": "true",
                                             "canInterpolateInputs": "false", "maxOutputDerivativeOrder": "0",
                                             "canRunAsynchronuously": "false"})
    for element in (me, cs):
        files = ET.SubElement(element, "SourceFiles")
        ET.SubElement(files, "File", name=SOURCE_NAME)

    variables = _variables(data, vr)
    index = {attributes["name"]: k + 1 for k, (attributes, _, _) in enumerate(variables)}     # FMI 2.0: 1-based
    _unit_definitions(root, variables)
    categories = ET.SubElement(root, "LogCategories")
    ET.SubElement(categories, "Category", name="logStatusError",
                  description="Errors: every fmi2Error, naming the function, the variable and the value "
                              "(on by default)")
    ET.SubElement(categories, "Category", name="logStatusWarning",
                  description="Warnings: every fmi2Warning (an unknown log category; on by default)")
    ET.SubElement(categories, "Category", name="logStatusDiscard",
                  description="Discards: every fmi2Discard (a status an fmi2Get*Status call cannot provide; shown "
                              "in debug mode only)")
    ET.SubElement(categories, "Category", name="logCalls", description="Trace of the FMI calls (debug logging)")
    ET.SubElement(categories, "Category", name="logAll", description="All of the above")
    ET.SubElement(root, "DefaultExperiment", startTime="0.0", stopTime=repr(DEFAULT_STOP),
                  stepSize=repr(DEFAULT_STEP))

    model_variables = ET.SubElement(root, "ModelVariables")
    for attributes, kind, typed in variables:
        node = ET.SubElement(model_variables, "ScalarVariable", attributes)
        if "derivative" in typed:
            typed = {**typed, "derivative": str(index[typed["derivative"]])}
        ET.SubElement(node, kind, typed)

    def unknown(parent, name, dependencies):
        ET.SubElement(parent, "Unknown", index=str(index[name]),
                      dependencies=" ".join(str(i) for i in sorted({index[d] for d in dependencies})))

    outputs, derivatives, initial = _structure(data)
    structure = ET.SubElement(root, "ModelStructure")
    for tag, unknowns in (("Outputs", outputs), ("Derivatives", derivatives),
                          ("InitialUnknowns", sorted(initial, key=lambda item: index[item[0]]))):
        parent = ET.SubElement(structure, tag)
        for name, dependencies in unknowns:
            unknown(parent, name, dependencies)
    ET.indent(root, space="  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"


#: FMI 2.0 type -> FMI 3.0 type of the FMU's variables
FMI3_TYPES = {"Real": "Float64", "Integer": "Int32"}
TIME_DESCRIPTION = "simulation time (the independent variable)"


def _model_description_fmi3(data, vr, token, model_identifier):
    """The FMI 3.0 modelDescription.xml: the variables of the FMI 2.0 build (names, value references,
    causality, variability, units, bounds; n_modes an Int32) and the independent variable ``time``."""
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "3.0",
        "modelName": model_identifier,
        "instantiationToken": token,
        "description": _description(data),
        "author": "flexsat",
        "generationTool": GENERATION_TOOL,
        "variableNamingConvention": "flat",
    })
    common = {"modelIdentifier": model_identifier, "needsExecutionTool": "false",
              "canBeInstantiatedOnlyOncePerProcess": "false", "canGetAndSetFMUState": "true",
              "canSerializeFMUState": "true", "providesDirectionalDerivatives": "false",
              "providesAdjointDerivatives": "false", "providesPerElementDependencies": "false"}
    ET.SubElement(root, "ModelExchange", {**common, "needsCompletedIntegratorStep": "false",
                                          "providesEvaluateDiscreteStates": "false"})
    ET.SubElement(root, "CoSimulation", {**common, "canHandleVariableCommunicationStepSize": "true",
                                         "maxOutputDerivativeOrder": "0", "providesIntermediateUpdate": "false",
                                         "mightReturnEarlyFromDoStep": "false",
                                         "canReturnEarlyAfterIntermediateUpdate": "false", "hasEventMode": "false",
                                         "providesEvaluateDiscreteStates": "false"})
    time = ({"name": "time", "valueReference": str(vr["time"]), "description": TIME_DESCRIPTION,
             "causality": "independent", "variability": "continuous"}, "Real", {"unit": "s"})
    variables = [time] + _variables(data, vr)
    reference = {attributes["name"]: int(attributes["valueReference"]) for attributes, _, _ in variables}
    _unit_definitions(root, variables)
    categories = ET.SubElement(root, "LogCategories")
    ET.SubElement(categories, "Category", name="logStatusError",
                  description="Errors: every fmi3Error, naming the function, the variable and the value "
                              "(on by default)")
    ET.SubElement(categories, "Category", name="logStatusWarning",
                  description="Warnings: every fmi3Warning (an unknown log category; on by default)")
    ET.SubElement(categories, "Category", name="logCalls", description="Trace of the FMI calls (debug logging)")
    ET.SubElement(categories, "Category", name="logAll", description="All of the above")
    ET.SubElement(root, "DefaultExperiment", startTime="0.0", stopTime=repr(DEFAULT_STOP),
                  stepSize=repr(DEFAULT_STEP))

    model_variables = ET.SubElement(root, "ModelVariables")
    for attributes, kind, typed in variables:
        if "derivative" in typed:
            typed = {**typed, "derivative": str(reference[typed["derivative"]])}
        ET.SubElement(model_variables, FMI3_TYPES[kind], {**attributes, **typed})

    def unknown(parent, tag, name, dependencies):
        ET.SubElement(parent, tag, valueReference=str(reference[name]),
                      dependencies=" ".join(str(r) for r in sorted({reference[d] for d in dependencies})))

    outputs, derivatives, initial = _structure(data)
    structure = ET.SubElement(root, "ModelStructure")
    for tag, unknowns in (("Output", outputs), ("ContinuousStateDerivative", derivatives),
                          ("InitialUnknown", sorted(initial, key=lambda item: reference[item[0]]))):
        for name, dependencies in unknowns:
            unknown(structure, tag, name, dependencies)
    ET.indent(root, space="  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"


def _build_description_fmi3(model_identifier):
    """sources/buildDescription.xml: the FMI 3.0 place of the source file list (2.0: SourceFiles)."""
    root = ET.Element("fmiBuildDescription", fmiVersion="3.0")
    configuration = ET.SubElement(root, "BuildConfiguration", modelIdentifier=model_identifier)
    files = ET.SubElement(configuration, "SourceFileSet", language="C99")
    ET.SubElement(files, "SourceFile", name=SOURCE_NAME_FMI3)
    ET.indent(root, space="  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"


# -- compiling and packaging -----------------------------------------------------------------

def _platform():
    system, machine = platform.system(), platform.machine().lower()
    if system == "Linux" and machine in ("x86_64", "amd64"):
        return "linux64", ".so"
    if system == "Darwin":
        return "darwin64", ".dylib"
    raise NativeBuildError(f"no binary for {system} {machine}: the native FMU is compiled here for linux64 "
                           f"(x86_64) or darwin64; elsewhere compile sources/{SOURCE_NAME} yourself")


def _platform_fmi3():
    """FMI 3.0's platform tuple (binaries/<architecture>-<operating system>/) and the library's extension."""
    system, machine = platform.system(), platform.machine().lower()
    if system == "Linux" and machine in ("x86_64", "amd64"):
        return "x86_64-linux", ".so"
    if system == "Darwin":
        return ("aarch64-darwin" if machine in ("arm64", "aarch64") else "x86_64-darwin"), ".dylib"
    raise NativeBuildError(f"no binary for {system} {machine}: the native FMI 3.0 FMU is compiled here for "
                           f"x86_64-linux or darwin; elsewhere compile sources/{SOURCE_NAME_FMI3} yourself")


def fmi_headers_dir():
    """fmpy's copy of the FMI 2.0 and FMI 3.0 headers."""
    import fmpy
    return Path(fmpy.__file__).resolve().parent / "c-code"


_FMPY_NO_PREFIX = b"""/* 
Macro to construct the real function name.
This definition has been changed to add no prefix.
*/
#define fmi2FullName(name) name
"""
_STANDARD_PREFIX = b"""/*
Macro to construct the real function name (the rule of the FMI 2.0 standard's header, restored by
flexsat fmu.native: fmpy's copy always adds no prefix).  Define FMI2_FUNCTION_PREFIX, e.g.
-DFMI2_FUNCTION_PREFIX=MyModel_, to compile a source FMU for static linking.
*/
#if !defined(FMI2_FUNCTION_PREFIX)
#define fmi2FullName(name) name
#else
#define fmi2Paste(a,b)     a ## b
#define fmi2PasteB(a,b)    fmi2Paste(a,b)
#define fmi2FullName(name) fmi2PasteB(FMI2_FUNCTION_PREFIX, name)
#endif
"""


def fmi_header(header_name):
    """The FMI 2.0 header `header_name` shipped in sources/: fmpy's copy, with the standard prefix rule."""
    text = (fmi_headers_dir() / header_name).read_bytes()
    if header_name == "fmi2Functions.h" and b"FMI2_FUNCTION_PREFIX)" not in text:
        if _FMPY_NO_PREFIX not in text.replace(b"\r\n", b"\n"):
            raise NativeBuildError("fmpy's fmi2Functions.h has an unexpected function-name macro: "
                                   "cannot restore the standard FMI2_FUNCTION_PREFIX rule")
        text = text.replace(b"\r\n", b"\n").replace(_FMPY_NO_PREFIX, _STANDARD_PREFIX)
    return text


def fmi3_header(header_name):
    """The FMI 3.0 header `header_name` shipped in sources/: fmpy's copy of the standard's header, unchanged (it
    keeps the standard's FMI3_FUNCTION_PREFIX rule and the Modelica Association's BSD-2 license)."""
    return (fmi_headers_dir() / header_name).read_bytes()


def compile_command(compiler, source, output, include=None, extra=()):
    """The command that compiles `source` into the shared library `output`."""
    command = [compiler, "-std=c99", "-O2", "-shared", "-fPIC", "-fvisibility=hidden", "-Wall", "-Wextra",
               *extra]
    if include:
        command.append(f"-I{include}")
    return command + ["-o", str(output), str(source), "-lm"]


def _compile(compiler, sources, output, source=None, source_name=SOURCE_NAME):
    """Compile ``sources/<source_name>`` with `compiler` (a path, see `find_compiler`, given as `source`: an
    option or $CC); a failure is one line (the first error)."""
    command = compile_command(compiler, sources / source_name, output)
    try:
        result = subprocess.run(command, capture_output=True, text=True, errors="replace")
    except OSError as error:
        raise NativeBuildError(f"cannot run the C compiler {compiler!r}: {error.strerror or error}") from None
    if result.returncode != 0:
        lines = [line.strip() for line in (result.stderr or result.stdout).splitlines() if line.strip()]
        first = next((line for line in lines if "error" in line.lower()), lines[0] if lines else "no message")
        more = f" (and {len(lines) - 1} more lines)" if len(lines) > 1 else ""
        given = f" ({source})" if source else ""
        raise NativeBuildError(f"compiling the native FMU with {compiler}{given} failed (exit status "
                               f"{result.returncode}): {first}{more}")
    return result.stderr.strip()


def _fingerprint(header, description, template, nominal_input, headers=None):
    """The GUID: a UUID (version 8, RFC 9562: custom) from the sha256 of every build input that changes the
    binary or its data: the generated modal_data.h and the model description (each with `GUID_PLACEHOLDER`
    for the GUID), the C template, the model header it includes (`CORE_HEADER`), the FMI headers, the nominal
    input and the compiler flags.  Identical builds get the same GUID; any other build another one.  `headers`:
    the FMI headers' bytes (default the FMI 2.0 headers; the FMI 3.0 build passes its own)."""
    digest = hashlib.sha256()
    flags = compile_command("CC", "SOURCE", "OUTPUT")[1:-4] + ["-lm"]     # without the compiler and the paths
    headers = [fmi_header(h) for h in FMI_HEADERS] if headers is None else list(headers)
    parts = [header.encode("ascii"), description, template, CORE_HEADER.read_bytes(), *headers,
             repr(float(nominal_input)).encode(), " ".join(flags).encode()]
    for part in parts:      # each part's length first: no two different lists of parts hash alike
        digest.update(len(part).to_bytes(8, "little") + part)
    value = int.from_bytes(digest.digest()[:16], "big")
    value = (value & ~(0xF << 76)) | (0x8 << 76)        # version 8
    value = (value & ~(0x3 << 62)) | (0x2 << 62)        # variant RFC 9562
    return "{" + str(uuid.UUID(int=value)) + "}"


def build_native_fmu(satellite=None, modes=DEFAULT_MODES, zeta=DEFAULT_ZETA, out_dir=".", stations=(),
                     name=None, compiler=None, nominal_input=NOMINAL_INPUT, fmi_version=2):
    """Generate, compile and package the native plant FMU (FMI 2.0, or FMI 3.0 with ``fmi_version=3``).

    Parameters
    ----------
    satellite : statespace.Satellite or statespace.GeneralSatellite, optional
        Any unit system (converted to SI); default ATS-D.  A `GeneralSatellite` gives the
        three-axis plant (`statespace.general_plant`), with its signals.
    modes : int
        Flexible modes compiled in, in [1, statespace.limits.MAX_MODES]: the start value and
        the maximum of the FMU's ``n_modes`` parameter (0 .. modes).
    zeta : float
        Default (start) value of the tunable damping ratio, [0, 1).
    out_dir : str or Path
        Output folder (created; removed again if the build fails and it was created).
    stations : sequence of statespace.Station or statespace.general_plant.BoomStation
        Extra outputs, at most statespace.limits.MAX_STATIONS, with unique names (ASCII letters,
        digits, '_') that differ from the FMU's other variables; positions in m (the FMU is SI), on the
        satellite.  The paper's satellite: `Station`, u in [-(R + L0), R + L0] (displacement), z in
        [0, L0] (bending moment).  A general satellite: `BoomStation` (deflection, bending_moment,
        twist, torsional_moment), its distance in [0, length of its boom].
    name : str, optional
        modelIdentifier and file stem; must contain ``native`` and be a C identifier.  Default
        ``flexsat_native_plant`` (FMI 2.0), ``flexsat_native_plant_fmi3`` (FMI 3.0: both builds can
        share a folder).
    compiler : str, optional
        C compiler (default ``$CC``, else ``cc``).
    nominal_input : float
        The input magnitude (N, N m) that sets the states' nominal values (Model Exchange:
        importers derive each state's absolute tolerance from them, abstol = tolerance * nominal).
        Default 1e-3, the scale of the ATS-D microthruster and attitude torques.
    fmi_version : int
        2 (default): FMI 2.0, ``flexsat_native_plant.c``; 3: FMI 3.0 Model Exchange and
        Co-Simulation, ``flexsat_native_plant_fmi3.c``, from the same generated ``modal_data.h``, with
        the same variables and value references plus the independent variable ``time``.

    Returns
    -------
    Path
        The written ``<name>.fmu``.

    Raises
    ------
    ValueError
        A parameter out of range (checked before any work), naming it and the accepted range.
    NativeBuildError
        A build step failed.
    """
    return _build(satellite, modes, zeta, out_dir, stations, name, compiler, nominal_input, API_LABELS,
                  fmi_version)


def _check_fmi_version(fmi_version, label):
    if isinstance(fmi_version, bool) or fmi_version not in FMI_VERSIONS:
        raise ValueError(f"{label} must be 2 (FMI 2.0) or 3 (FMI 3.0), got {fmi_version!r}")
    return int(fmi_version)


def _build(satellite, modes, zeta, out_dir, stations, name, compiler, nominal_input, labels, fmi_version=2):
    from statespace import Satellite, Station
    from statespace.general_satellite import GeneralSatellite

    # every check first: nothing is computed, created or compiled for a request that will be refused
    fmi_version = _check_fmi_version(fmi_version, labels.get("fmi_version", "fmi_version"))
    if name is None:
        name = MODEL_IDENTIFIER if fmi_version == 2 else MODEL_IDENTIFIER_FMI3
    name = _check_name(name, labels["name"])
    modes = _check_modes(modes, labels["modes"])
    zeta = _check_zeta(zeta, labels["zeta"])
    nominal_input = _check_nominal_input(nominal_input, labels["nominal_input"])
    satellite = Satellite.ats_d() if satellite is None else satellite
    if not isinstance(satellite, (Satellite, GeneralSatellite)):
        raise ValueError(f"satellite must be a statespace.Satellite or a statespace.GeneralSatellite, got "
                         f"{type(satellite).__name__}")
    if isinstance(satellite, GeneralSatellite):      # BoomStation objects, checked
        stations = _check_stations(stations, satellite.to_si(), labels["stations"])
    else:
        stations = tuple(s if isinstance(s, Station) else Station(s.name, s.quantity, s.position, s.boom)
                         for s in _check_stations(stations, satellite.to_si(), labels["stations"]))
    compiler_source = labels["compiler"] if compiler is not None else "$CC" if os.environ.get("CC") else None
    compiler = find_compiler(compiler, labels["compiler"])
    platform_name, extension = _platform() if fmi_version == 2 else _platform_fmi3()

    with output_folder(out_dir, labels["out_dir"]) as out:
        target = out / f"{name}.fmu"
        if target.exists() and not target.is_file():
            raise ValueError(f"{labels['out_dir']} {str(out)!r}: {target.name} there is a folder, not a file: "
                             f"the FMU cannot replace it")
        # a folder of this build's own beside the target: concurrent builds into `out` never share a name,
        # and the FMU appears under its name only when complete (os.replace)
        partial = Path(tempfile.mkdtemp(dir=out, prefix=f".{name}.", suffix=".partial"))
        try:
            data = _modal_data(satellite, modes, zeta, stations, nominal_input)
            unusable = ~(np.isfinite(data["nominal"]) & (data["nominal"] >= np.finfo(float).tiny))
            if np.any(unusable):
                k = int(np.flatnonzero(unusable)[0])
                raise ValueError(f"{labels['nominal_input']} = {nominal_input!r} N makes the nominal value of "
                                 f"{data['states'][k]} {float(data['nominal'][k])!r}: the nominal values must be "
                                 f"finite normal numbers > 0 (give a nominal input nearer the satellite's inputs, "
                                 f"default {NOMINAL_INPUT!r})")
            vr = _layout(data)
            data_hash = _data_hash(data)
            if fmi_version == 2:
                source_name, template = SOURCE_NAME, TEMPLATE.read_bytes()
                headers = {h: fmi_header(h) for h in FMI_HEADERS}
                describe = _model_description
            else:
                source_name, template = SOURCE_NAME_FMI3, TEMPLATE_FMI3.read_bytes()
                headers = {h: fmi3_header(h) for h in FMI3_HEADERS}
                describe = _model_description_fmi3
            guid = _fingerprint(_header(data, vr, GUID_PLACEHOLDER, name, data_hash),
                                describe(data, vr, GUID_PLACEHOLDER, name), template, nominal_input,
                                headers=None if fmi_version == 2 else headers.values())
            header = _header(data, vr, guid, name, data_hash)
            description = describe(data, vr, guid, name)
            with tempfile.TemporaryDirectory(prefix="flexsat_native_") as tmp:
                root = Path(tmp)
                sources = root / "sources"
                sources.mkdir()
                (sources / source_name).write_bytes(template)
                (sources / CORE_HEADER.name).write_bytes(CORE_HEADER.read_bytes())     # found beside the template
                (sources / HEADER_NAME).write_text(header, encoding="ascii")
                for header_name, text in headers.items():
                    (sources / header_name).write_bytes(text)
                if fmi_version == 3:
                    (sources / "buildDescription.xml").write_bytes(_build_description_fmi3(name))
                binaries = root / "binaries" / platform_name
                binaries.mkdir(parents=True)
                _compile(compiler, sources, binaries / f"{name}{extension}", compiler_source, source_name)
                (root / "modelDescription.xml").write_bytes(description)
                written = partial / target.name
                with zipfile.ZipFile(written, "w", zipfile.ZIP_DEFLATED) as archive:
                    for path in sorted(p for p in root.rglob("*") if p.is_file()):
                        archive.write(path, path.relative_to(root).as_posix())
            os.replace(written, target)
        finally:
            shutil.rmtree(partial, ignore_errors=True)
    return target


# -- command line -----------------------------------------------------------------------------

#: a --station option as written: interpreted for its satellite by `station_options`, then checked (with the
#: build's other inputs) by `_check_stations`
StationOption = namedtuple("StationOption", "name quantity position boom text")

PAPER_STATION_SYNTAX = "NAME:QUANTITY:POSITION[:BOOM] with QUANTITY displacement or bending_moment"
GENERAL_STATION_SYNTAX = ("NAME:QUANTITY:DISTANCE:BOOM with QUANTITY deflection, bending_moment, twist or "
                          "torsional_moment (DISTANCE in m from the root of the boom named BOOM)")


class StationSyntaxError(ValueError):
    """A --station written in the syntax of the other satellite schema (a command-line error: status 2)."""


def _station(text):
    """NAME:QUANTITY:POSITION[:BOOM] -> StationOption (BOOM as written, or None): the syntax both satellite
    schemas share; `station_options` interprets it for the satellite, the build checks the values."""
    parts = text.split(":")
    if len(parts) not in (3, 4):
        raise argparse.ArgumentTypeError(f"station {text!r}: expected NAME:QUANTITY:POSITION[:BOOM] (the paper's "
                                         f"satellite) or NAME:QUANTITY:DISTANCE:BOOM (a general satellite)")
    name, quantity = parts[0], parts[1]
    try:
        position = float(parts[2])
    except ValueError:
        what = "DISTANCE" if quantity in GENERAL_QUANTITIES and quantity not in QUANTITIES else "POSITION"
        raise argparse.ArgumentTypeError(f"station {text!r}: {what} {parts[2]!r} is not a number (m)") from None
    return StationOption(name, quantity, position, parts[3] if len(parts) == 4 else None, text)


def station_options(options, satellite):
    """The --station `options` (`StationOption`) interpreted for `satellite` (None: ATS-D).

    The paper's satellite: BOOM (bending_moment only) the number 1 or 2, default 1; a general
    satellite: BOOM a boom's name, required.  A station in the other schema's syntax raises
    `StationSyntaxError` (one line, quoting the option).
    """
    general = _is_general(satellite)
    interpreted = []
    for option in options:
        text, quantity, boom = option.text, option.quantity, option.boom
        if general:
            if quantity in QUANTITIES and quantity not in GENERAL_QUANTITIES \
                    or boom is not None and re.fullmatch(r"\s*[+-]?[0-9]+\s*", boom):
                raise StationSyntaxError(f"station {text!r}: that is the station syntax of the paper's two-boom "
                                         f"satellite ({PAPER_STATION_SYNTAX}, BOOM 1 or 2); {satellite.name!r} is "
                                         f"a general satellite: {GENERAL_STATION_SYNTAX}")
            if boom is None:
                raise StationSyntaxError(f"station {text!r}: BOOM is missing: {satellite.name!r} is a general "
                                         f"satellite, whose stations name their boom: {GENERAL_STATION_SYNTAX} "
                                         f"(NAME:QUANTITY:POSITION is the paper's two-boom satellite's syntax)")
            interpreted.append(option)
            continue
        if quantity in GENERAL_QUANTITIES and quantity not in QUANTITIES:
            raise StationSyntaxError(f"station {text!r}: that is the station syntax of a general satellite "
                                     f"(NAME:QUANTITY:DISTANCE:BOOM); the paper's two-boom satellite takes "
                                     f"{PAPER_STATION_SYNTAX}")
        if boom is None:
            boom = 1
        elif quantity != "bending_moment":
            raise StationSyntaxError(f"station {text!r}: BOOM is given for a bending_moment station only "
                                     f"(a displacement station's position u names its boom by its sign)")
        else:
            try:
                boom = int(boom)
            except ValueError:
                named = (" (a boom's name is the station syntax of a general satellite)"
                         if boom.isidentifier() else "")
                raise StationSyntaxError(f"station {text!r}: BOOM {boom!r} must be 1 or 2{named}") from None
        interpreted.append(option._replace(boom=boom))
    return interpreted


def _number(parse):
    """An argparse type: `parse(text)`, or the text itself when it does not parse (the build names the range)."""
    def convert(text):
        try:
            return parse(text)
        except ValueError:
            return text
    convert.__name__ = parse.__name__
    return convert


class _OneLineParser(argparse.ArgumentParser):
    def error(self, message):
        print(f"error: {one_line(message)}", file=sys.stderr)
        sys.exit(2)


#: the options `add_arguments` adds with ``out=False`` (dest, option): given without --native they are refused
NATIVE_OPTIONS = (("satellite", "--satellite"), ("modes", "--modes"), ("zeta", "--zeta"), ("station", "--station"),
                  ("nominal_input", "--nominal-input"), ("name", "--name"))


def add_arguments(parser, out=True, fmi=True):
    """Add the native build's options to `parser`.

    With ``out=False`` only the native-specific ones (``--satellite``, ``--modes``, ``--zeta``,
    ``--station``, ``--nominal-input``, ``--name``), for a parser that already has ``--out`` and
    ``--cc`` (``python -m fmu build --native``); `run` reads ``args.out`` and ``args.cc``.  Every
    native option is ``None`` (``--station``: empty) when not given; `run` supplies the defaults.
    With ``fmi=True`` also ``--fmi {2,3}`` (the plant FMU's FMI version; `run` reads ``args.fmi``, None: 2).
    """
    if out:
        parser.add_argument("--out", required=True, metavar="DIR",
                            help="output folder (created; removed again if the build fails)")
        parser.add_argument("--cc", metavar="COMPILER", help="C compiler (default: $CC or cc)")
    parser.add_argument("--satellite", metavar="FILE.toml", help="satellite description (default: ATS-D)")
    parser.add_argument("--modes", type=_number(int), metavar="N",
                        help=f"flexible modes compiled in, 1 .. {MAX_MODES} (default {DEFAULT_MODES}); the FMU's "
                             f"n_modes parameter keeps 0 .. that many")
    parser.add_argument("--zeta", type=_number(float), metavar="Z",
                        help=f"default damping ratio of every flexible mode, [0, 1) (tunable; default "
                             f"{DEFAULT_ZETA:g})")
    parser.add_argument("--station", type=_station, action="append", default=[],
                        metavar="NAME:QUANTITY:POSITION[:BOOM]",
                        help="extra output: QUANTITY displacement (POSITION u from the centre of mass, m, in "
                             "[-(R + L0), R + L0]) or bending_moment (POSITION z from the root of BOOM 1 or 2, m, "
                             "in [0, L0]); for a general satellite NAME:QUANTITY:DISTANCE:BOOM, QUANTITY "
                             "deflection, bending_moment (outputs NAME_1, NAME_2), twist or torsional_moment "
                             "(output NAME), DISTANCE from the root of the boom named BOOM, m; NAME unique, "
                             f"letters, digits and '_'; repeatable, at most {MAX_STATIONS}")
    parser.add_argument("--nominal-input", type=_number(float), metavar="U",
                        help="input magnitude (N, N m) behind the states' nominal values, which importers use "
                             f"for absolute tolerances in Model Exchange (default {NOMINAL_INPUT:g})")
    parser.add_argument("--name",
                        help=f"modelIdentifier and file stem, must contain 'native' (default {MODEL_IDENTIFIER}; "
                             f"with --fmi 3 {MODEL_IDENTIFIER_FMI3})")
    if fmi:
        parser.add_argument("--fmi", type=int, choices=FMI_VERSIONS, metavar="{2,3}",
                            help="FMI version of the plant FMU: 2 (default) or 3 (FMI 3.0 Model Exchange and "
                                 "Co-Simulation, from the same modal data)")
    return parser


def load_satellite(path, label="--satellite"):
    """`Satellite.from_toml(path)` (a `Satellite` or a `GeneralSatellite`), every failure a one-line
    `ValueError` naming `label` and the file."""
    from statespace import Satellite
    where = f"{label} {str(path)!r}"
    file = Path(path)
    if not str(path).strip():
        raise ValueError(f"{label}: the satellite file must not be an empty path")
    try:
        if not file.exists():
            raise ValueError(f"{where}: no such file (a TOML satellite description is expected)")
        if file.is_dir():
            raise ValueError(f"{where}: is a folder, not a TOML satellite description")
        if not file.is_file():      # a FIFO or a device would block or never end
            raise ValueError(f"{where}: not a regular file (a TOML satellite description is expected)")
    except OSError as error:
        raise ValueError(f"{where}: {error.strerror or error}") from None
    try:
        return Satellite.from_toml(file)    # a Satellite (the paper's schema) or a GeneralSatellite
    except UnicodeDecodeError as error:
        raise ValueError(f"{where}: not UTF-8 text (byte {error.object[error.start]:#04x} at offset "
                         f"{error.start}): a TOML file is UTF-8") from None
    except OSError as error:
        raise ValueError(f"{where}: cannot be read ({error.strerror or error})") from None
    except (ValueError, TypeError, ArithmeticError) as error:
        message = one_line(error)
        if message.startswith(f"{file}: "):
            message = message[len(f"{file}: "):]
        raise ValueError(f"{where}: {message}") from None


@contextlib.contextmanager
def one_line_warnings():
    """A context in which every Python warning is printed as one line ``warning: ...`` on stderr."""
    def show(message, category, filename, lineno, file=None, line=None):
        print(f"warning: {one_line(message)} ({category.__name__})", file=sys.stderr)

    with warnings.catch_warnings():          # restores showwarning on exit
        warnings.showwarning = show
        yield


def run(args):
    """Build from parsed `args`; print the path; return the exit status (errors: one line, status 1)."""
    with one_line_warnings():
        return _run(args)


def _run(args):
    try:
        satellite = load_satellite(args.satellite) if args.satellite is not None else None
        try:
            stations = station_options(args.station, satellite)
        except StationSyntaxError as error:      # as argparse reports a --station that does not parse
            print(f"error: argument {CLI_LABELS['stations']}: {one_line(error)}", file=sys.stderr)
            return 2
        path = _build(satellite, DEFAULT_MODES if args.modes is None else args.modes,
                      DEFAULT_ZETA if args.zeta is None else args.zeta, args.out, stations,
                      args.name, getattr(args, "cc", None),
                      NOMINAL_INPUT if args.nominal_input is None else args.nominal_input, CLI_LABELS,
                      getattr(args, "fmi", None) or 2)
    except (NativeBuildError, OSError, ValueError, ArithmeticError) as error:
        print(f"error: {one_line(error)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    print(path)
    return 0


def main(argv=None):
    """``python -m fmu.native --out DIR [--satellite FILE.toml] [--modes N] [--zeta Z] ...``"""
    parser = add_arguments(_OneLineParser(
        prog="python -m fmu.native",
        description="Build the Python-free plant FMU (FMI 2.0, or with --fmi 3 FMI 3.0; Model Exchange and "
                    "Co-Simulation, compiled C)."))
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
