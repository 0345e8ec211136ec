"""Build the three flexsat FMUs: ``python -m fmu build --out DIR [--satellite F.toml] [--modes N] [--zeta Z]``.

The plant FMU is built for one satellite (`configure_plant`; default ATS-D):

- the paper's schema (a `statespace.Satellite`): the satellite's seven
  quantities are FMI parameters (SI), whose start values are the file's;
  inputs ``torque``, ``force``, ``thruster``, outputs ``attitude`` ...
  ``root_moment_2`` (`statespace.signals`);
- the general schema (a `statespace.GeneralSatellite`): the FMU carries the
  satellite's SI description in ``resources/flexsat_plant_satellite.json``
  (``GeneralSatellite.as_dict``) and builds its three-axis plant
  (`statespace.general_plant`) at initialization; its inputs and outputs
  are the plant's signals, one scalar variable each, with SI units
  (`statespace.general_plant.general_signals`); no satellite quantity is
  a parameter.

In both, ``n_modes`` and ``zeta`` are parameters, whose start values are
``--modes`` and ``--zeta`` (default 10 and 1e-3).  A plant FMU built for a
file, or with other start values, carries the configuration file in its
resources and a tag of its own (below).

The controller and thruster FMUs (same file names whatever the satellite):

- the paper's schema, or no satellite: the single-axis loop's
  (fmu/slaves/flexsat_controller_model.py: the Tustin PD with its attitude
  sensor, input ``attitude``, output ``torque``;
  fmu/slaves/flexsat_thruster_model.py: the microthruster disturbance and
  the PWPF-modulated thruster pair), whatever the plant's satellite;
- a general satellite: the three-axis loop's, built for that satellite.
  They carry the same configuration file as the plant FMU and their model
  is the three-axis one, staged in place of ``<stem>_model.py``
  (`THREE_AXIS_MODELS`): fmu/slaves/flexsat_controller_three_axis_model.py
  (the per-axis PD of `controllers.three_axis`, Tustin, inputs
  ``attitude_x/_y/_z`` and ``attitude_reference_x/_y/_z``, outputs
  ``torque_command_x/_y/_z``, parameters ``inertia_x/_y/_z`` starting at
  the satellite's axis inertias) and
  fmu/slaves/flexsat_thruster_three_axis_model.py (thruster selection, a
  one-sided PWPF modulator and an on-off thruster per thruster of the
  satellite, inputs ``torque_command_x/_y/_z``, outputs one force per
  thruster named as the thruster -- the plant FMU's inputs -- and
  ``<name>_firing``, ``side_force_x/_y/_z``).  So the three FMUs connect
  by variable name (`fmu.master.cosimulate`).  A satellite whose thrusters
  cannot give torque about every signed axis (or that has none) gets no
  thruster FMU: a warning says why (`thruster_fmu_problem`); a thruster
  whose name is a variable of those FMUs is refused (`configure_plant`).

Why the same names rather than separate three-axis FMUs: one loop is always
flexsat_plant.fmu, flexsat_controller.fmu and flexsat_thruster.fmu built
together for one satellite, as the plant FMU already changes its variables
with the schema; a folder never holds a controller of one loop and a plant
of another.

The reaction-wheel FMU, flexsat_wheel.fmu (`build_wheel_fmu`; model
fmu/slaves/flexsat_wheel_model.py: `controllers.reaction_wheel`, input
``torque_command``, outputs ``torque``, ``wheel_speed``, ``wheel_momentum``),
is the alternative actuator to the thruster FMU's thruster pair, for the
paper's single-axis satellite only.  It is built on its own, not by
`build_fmus`, so that the three FMUs of a loop (and their GUIDs) stay as they
are; it is packaged exactly as they are (below).

Each FMU is built with pythonfmu's `FmuBuilder.build_FMU` from a staged copy
of its slave script and carries everything it needs to run, in
``resources/``:

- the entry module pythonfmu loads, named ``<stem>__<tag>`` (e.g.
  ``flexsat_plant__plant_1a2b3c4d5e``), and the model ``<stem>_model__<tag>``
  (see `fmu/slaves/flexsat_plant.py` for why the two are separate),
- the shared helper ``flexsat_fmu_support__<tag>``,
- the project packages it uses, renamed ``statespace__<tag>`` and
  ``controllers__<tag>``; their relative imports work unchanged, and their
  absolute imports of each other (``from statespace.validation import ...``
  in ``controllers``) are rewritten to the renamed packages (`rewrite_imports`),
- ``requirements.txt`` (numpy, scipy, control: the importer's Python must
  have them; ``pythonfmu deploy`` installs them),
- ``flexsat_python_runtime.txt``, the Python the FMU was built with (its
  shared libpython, PYTHONHOME, standard library and site-packages:
  `python_runtime_record`), which the status shim starts in an importer
  without Python (a C host on the same machine).

``<tag>`` is the FMU's short name and a hash of all the source code the
FMUs carry (``plant_1a2b3c4d5e``), and for an FMU carrying the configuration
file (a configured plant FMU, the three FMUs of a general satellite) also a
hash of that file (``plant_1a2b3c4d5e_0f1e2d3c``): two FMUs of different
satellites never share a module.  pythonfmu imports FMU code by module
name through ``sys.modules``, so in one process two FMUs whose modules share
a name run the first one's code.  With the tag, each FMU runs its own copy
of the project code; instances of one FMU share modules that are identical
by construction; FMUs built from different sources cannot collide; and no
FMU ever picks up the repository's own ``statespace`` (or the reverse), even
in a process that imported it.  (Sharing one copy between the three FMUs
would work while all their extraction folders exist, but a package loaded
from a folder that was since deleted -- ``simulate_fmu`` deletes its folder
when done -- cannot import its remaining submodules.)  Every slave imports
all the project code it uses when its module is first imported, so later
instances need no files from any earlier extraction folder.

The binary: pythonfmu reports every Python exception as fmi2Fatal and has
no way to return fmi2Error.  Each FMU's binary is therefore the small status
shim compiled from ``fmu/shim/status_shim.c`` (needs a C compiler: ``$CC``
or ``cc``), which loads the unmodified pythonfmu binary shipped beside it
(``binaries/<platform>/pythonfmu-export.so``) and returns fmi2Error for a
call during which the slave logged an error.  In an importer without
Python (a C host) it also starts the Python recorded in
``resources/flexsat_python_runtime.txt`` before loading pythonfmu's
binary, which needs the Python C API in the process, and else makes
fmi2Instantiate fail with a message saying what to install or rebuild.
The shim is built for the build machine's platform only; other platforms'
pythonfmu binaries are left out, so an FMU never claims a platform whose
status semantics differ.

pythonfmu version: the slaves compensate for the reference counting of
pythonfmu 0.7.0's binary (see fmu/slaves/flexsat_plant.py), which every FMU
carries; the build refuses any other version (`SUPPORTED_PYTHONFMU`).

The model description: the slaves complete pythonfmu's (units, display
units, bounds, DefaultExperiment, ModelStructure:
`flexsat_fmu_support.model_description`); the build then sets
``generationTool`` (flexsat and its version) and replaces pythonfmu's
time-based GUID (``uuid1``) by a fingerprint, ``{8-4-4-4-12}`` hex digits
of a SHA-256 of the model description without GUID and date and of every
other file of the FMU, pythonfmu's binary and the shim's source
(`finish_model_description`): identical builds give the same GUID, other
sources, satellites or start values another one.  Neither pythonfmu's
binary nor the shim compares the GUID passed to fmi2Instantiate.

Writing: every FMU is built in a private staging folder and moved into
``out`` in one `os.replace` of a file with a unique temporary name in the
same folder, removed if anything fails.  So an FMU in ``out`` is always
complete, and two builds into the same folder at once do not collide
(each file is the complete result of one of them).
"""

__all__ = ["build_fmus", "FMUS", "THREE_AXIS_MODELS", "source_tag", "SUPPORTED_PYTHONFMU", "configure_plant",
           "build_wheel_fmu", "WHEEL_FMU", "PlantConfiguration", "read_satellite", "thruster_fmu_problem",
           "PLANT_RESOURCE", "RUNTIME_RECORD", "python_runtime_record", "BuildError",
           "fingerprint_guid", "finish_model_description", "flexsat_version"]

import ast
import hashlib
import json
import math
import numbers
import os
import re
import shutil
import stat
import subprocess
import sys
import tempfile
import warnings
import zipfile
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
SLAVES = HERE / "slaves"
SHIM_SOURCE = HERE / "shim" / "status_shim.c"
INNER_LIBRARY = "pythonfmu-export"
SUPPORT = "flexsat_fmu_support"

#: FMU file stem -> (entry script, modelIdentifier, project packages carried,
#: canHandleVariableCommunicationStepSize); the model is ``<stem>_model.py`` beside the entry
FMUS = {
    "flexsat_plant": ("flexsat_plant.py", "FlexsatPlant", ("statespace",), True),
    "flexsat_controller": ("flexsat_controller.py", "FlexsatController", ("statespace", "controllers"), False),
    "flexsat_thruster": ("flexsat_thruster.py", "FlexsatThruster", ("statespace", "controllers"), False),
}

#: FMU file stem -> the model of its three-axis form, staged instead of ``<stem>_model.py`` for a general
#: satellite (the plant model serves both schemas)
THREE_AXIS_MODELS = {
    "flexsat_controller": "flexsat_controller_three_axis_model.py",
    "flexsat_thruster": "flexsat_thruster_three_axis_model.py",
}

#: the reaction-wheel FMU of `build_wheel_fmu`: (stem, model in fmu/slaves, modelIdentifier, project packages
#: carried); it is not in `FMUS` (nor in `source_tag`), so adding it changed none of the three FMUs
WHEEL_FMU = ("flexsat_wheel", "flexsat_wheel_model.py", "FlexsatWheel", ("statespace", "controllers"))

#: the wheel FMU's entry module (staged as ``flexsat_wheel__<tag>.py``): the two-branch body of
#: fmu/slaves/flexsat_thruster.py, which fmu/slaves/flexsat_plant.py explains
WHEEL_ENTRY = '''"""FMI entry module of the flexsat reaction-wheel FMU (written by fmu/build.py: `build_wheel_fmu`).

pythonfmu imports this module (its name is in resources/slavemodule.txt) and
instantiates the Fmi2Slave subclass it finds in it.  The model itself is
`flexsat_wheel_model` (fmu/slaves/flexsat_wheel_model.py).  The two branches
compensate pythonfmu 0.7.0's findClass, as fmu/slaves/flexsat_plant.py explains.
"""

import importlib

_model = importlib.import_module(__name__.replace("flexsat_wheel", "flexsat_wheel_model", 1))
if locals() is not globals():           # executed by pythonfmu's findClass
    _model.support.balance_find_class(globals())
else:                                   # the import
    FlexsatWheel = _model.FlexsatWheel
    globals()[""] = FlexsatWheel
'''

REQUIREMENTS = "numpy>=1.26\nscipy>=1.11\ncontrol>=0.10.1\n"

#: the pythonfmu whose binary the slaves' reference-count compensation is written for
SUPPORTED_PYTHONFMU = "0.7.0"


#: the plant FMU's configuration file in its resources (read by fmu/slaves/flexsat_plant_model.py)
PLANT_RESOURCE = "flexsat_plant_satellite.json"
PLANT_RESOURCE_FORMAT = "flexsat-plant-satellite"
PLANT_RESOURCE_VERSION = 1
DEFAULT_MODES = 10
DEFAULT_ZETA = 1e-3
#: the plant FMU's parameters beside the satellite's: no signal of a general satellite may take these names
PLANT_PARAMETERS = ("n_modes", "zeta")
#: how the errors of `configure_plant` name its arguments (the command line passes its options)
API_LABELS = {"satellite": "satellite", "modes": "modes", "zeta": "zeta"}


class BuildError(RuntimeError):
    """A build step failed (message fit for one line)."""


def _one_line(error):
    text = str(error).strip() or type(error).__name__
    return " | ".join(line.strip() for line in text.splitlines() if line.strip())


# -- the plant FMU's satellite ------------------------------------------------------------------

@dataclass(frozen=True)
class PlantConfiguration:
    """What a plant FMU is built for (from `configure_plant`: checked).

    Attributes
    ----------
    satellite : Satellite or GeneralSatellite
        In SI.
    n_modes : int
        Start value of the FMU's ``n_modes``.
    zeta : float
        Start value of its ``zeta``.
    source : str or None
        The satellite file's name, for the FMU's description.
    """

    satellite: object
    n_modes: int
    zeta: float
    source: str = None

    @property
    def schema(self):
        """``"general"`` (a GeneralSatellite) or ``"paper"`` (a Satellite)."""
        from statespace import GeneralSatellite
        return "general" if isinstance(self.satellite, GeneralSatellite) else "paper"

    def resource(self):
        """The configuration file's text (JSON; floats written to round trip exactly)."""
        document = {"format": PLANT_RESOURCE_FORMAT, "version": PLANT_RESOURCE_VERSION, "schema": self.schema,
                    "source": self.source, "n_modes": self.n_modes, "zeta": self.zeta,
                    "satellite": self.satellite.as_dict()}
        return json.dumps(document, indent=1, allow_nan=False) + "\n"

    @classmethod
    def from_resource(cls, text):
        """The configuration of a configuration file's `text` (what `resource` wrote)."""
        from statespace import GeneralSatellite, Satellite
        document = json.loads(text)
        if document.get("format") != PLANT_RESOURCE_FORMAT or document.get("version") != PLANT_RESOURCE_VERSION:
            raise ValueError(f"not a {PLANT_RESOURCE_FORMAT} file of version {PLANT_RESOURCE_VERSION}")
        if document["schema"] == "general":
            satellite = GeneralSatellite.from_mapping(document["satellite"], source=PLANT_RESOURCE)
        else:
            satellite = Satellite(**document["satellite"])
        return cls(satellite, document["n_modes"], document["zeta"], document["source"])


def read_satellite(path, label="satellite"):
    """The satellite of the TOML file `path`, of either schema (`Satellite.from_toml`), in its own units.

    Every failure is a one-line `ValueError` naming `label` and the file:
    no such file, a folder, not a regular file, unreadable, not UTF-8, not
    TOML, a bad key or value (the satellite's own message).
    """
    from statespace import Satellite
    if not isinstance(path, (str, os.PathLike)) or not str(path).strip():
        raise ValueError(f"{label}: the satellite file must be a non-empty path, got {path!r}")
    file = Path(path)
    where = f"{label} {str(path)!r}"
    try:
        info = file.stat()
    except FileNotFoundError:
        raise ValueError(f"{where}: no such file (a TOML satellite description is expected)") from None
    except OSError as error:
        raise ValueError(f"{where}: {error.strerror or error}") from None
    if stat.S_ISDIR(info.st_mode):
        raise ValueError(f"{where}: is a folder, not a TOML satellite description")
    if not stat.S_ISREG(info.st_mode):          # a FIFO would block, a device never end
        raise ValueError(f"{where}: not a regular file (a TOML satellite description is expected)")
    try:
        return Satellite.from_toml(file)
    except UnicodeDecodeError as error:
        raise ValueError(f"{where}: not UTF-8 text (byte {error.object[error.start]:#04x} at offset "
                         f"{error.start}): a TOML file is UTF-8") from None
    except OSError as error:
        raise ValueError(f"{where}: cannot be read ({error.strerror or error})") from None
    except (ValueError, TypeError, ArithmeticError, RecursionError) as error:
        message = _one_line(error)
        for prefix in (f"{file}: ", f"{path}: "):
            if message.startswith(prefix):
                message = message[len(prefix):]
                break
        raise ValueError(f"{where}: {message}") from None


def _most_general_modes(satellite):
    """The most flexible modes the plant of the general `satellite` may keep (the exact solver's bound too).

    The solver's bound is `statespace.general_plant`'s private helper; without it, MAX_MODES (the
    plant itself then refuses a count past the solver's bound).
    """
    from statespace import general_plant
    from statespace.limits import MAX_MODES
    most = getattr(general_plant, "_most_modes", None)
    return MAX_MODES if most is None else min(MAX_MODES, most(satellite))


def configure_plant(satellite=None, modes=None, zeta=None, labels=None):
    """Check what the plant FMU is built for; None if nothing is given (the default ATS-D plant FMU).

    Parameters
    ----------
    satellite : str, Path, Satellite or GeneralSatellite, optional
        A satellite file of either schema (`read_satellite`) or a satellite;
        default ATS-D (`Satellite.ats_d`).
    modes : int, optional
        Start value of ``n_modes``, 1 .. `statespace.limits.MAX_MODES` (a
        general satellite: also within the exact solver's bound); default 10.
    zeta : float, optional
        Start value of ``zeta``, [0, 1); default 1e-3.
    labels : dict, optional
        How errors name ``satellite``, ``modes`` and ``zeta`` (the command
        line: ``--satellite`` ...).

    Returns
    -------
    PlantConfiguration or None

    Raises
    ------
    ValueError
        One line naming the argument.  The plant is built once here with
        these values (`statespace.plant`), so an FMU whose start values
        cannot be initialized is never written.  A general satellite's
        thruster named like a variable of the three-axis controller or
        thruster FMU is refused (the FMUs connect by name).
    """
    from statespace import GeneralSatellite, Satellite, plant
    from statespace.limits import MAX_MODES
    from statespace.modes import check_satellite
    from statespace.validation import count_at_least
    labels = {**API_LABELS, **(labels or {})}
    if satellite is None and modes is None and zeta is None:
        return None
    source = None
    if satellite is None:
        satellite = Satellite.ats_d()
        where = "ATS-D"
    elif isinstance(satellite, (str, os.PathLike)):
        source = Path(satellite).name
        where = f"{labels['satellite']} {str(satellite)!r}"
        satellite = read_satellite(satellite, labels["satellite"])
    elif isinstance(satellite, (Satellite, GeneralSatellite)):
        where = f"{labels['satellite']} {satellite.name!r}"
    else:
        raise ValueError(f"{labels['satellite']} must be a satellite file, a Satellite or a GeneralSatellite, "
                         f"got {type(satellite).__name__}")
    general = isinstance(satellite, GeneralSatellite)
    if not general:
        try:
            check_satellite(satellite)
        except ValueError as error:
            raise ValueError(f"{where}: {_one_line(error)}") from None
    else:
        inputs, outputs = _general_signal_names(satellite)
        for name in PLANT_PARAMETERS:
            if name in inputs or name in outputs:
                raise ValueError(f"{where}: signal {name!r} clashes with the plant FMU's parameter {name!r}: "
                                 f"rename that thruster or boom")
        clash = _three_axis_names_problem(satellite)
        if clash:
            raise ValueError(f"{where}: {clash}")
    most = _most_general_modes(satellite) if general else MAX_MODES
    n_modes = count_at_least(labels["modes"], DEFAULT_MODES if modes is None else modes, 1,
                             "flexible modes kept" + (f", at most {most} for this satellite" if most < MAX_MODES
                                                      else ""), maximum=most)
    zeta = DEFAULT_ZETA if zeta is None else zeta
    if isinstance(zeta, bool) or not isinstance(zeta, numbers.Real):
        raise ValueError(f"{labels['zeta']} must be a number in [0, 1) (the damping ratio of every flexible "
                         f"mode), got {zeta!r}")
    try:
        zeta = float(zeta)
    except OverflowError:
        zeta = math.inf
    if not (math.isfinite(zeta) and 0 <= zeta < 1):
        raise ValueError(f"{labels['zeta']} = {zeta!r} out of range [0, 1) (the damping ratio of every flexible "
                         f"mode)")
    si = satellite.to_si()
    try:
        plant(si, modes=n_modes, zeta=zeta)
    except (ValueError, ArithmeticError) as error:
        raise ValueError(f"{where}: its plant with {labels['modes']} {n_modes} cannot be built: "
                         f"{_one_line(error)}") from None
    return PlantConfiguration(si, n_modes, zeta, source)


#: the fixed variable names of the three-axis controller and thruster FMUs (the models in fmu/slaves
#: define them; the tests check the built FMUs against these)
_AXES = ("x", "y", "z")
THREE_AXIS_CONTROLLER_NAMES = (tuple(f"inertia_{a}" for a in _AXES) + ("bandwidth", "damping", "derivative_filter",
                               "dt") + tuple(f"{p}_{a}" for p in ("attitude", "attitude_reference", "torque_command")
                                             for a in _AXES))
THREE_AXIS_THRUSTER_NAMES = (("pwpf_gain", "pwpf_time_constant", "pwpf_on_threshold", "pwpf_hysteresis",
                              "min_on_time", "dt") + tuple(f"{p}_{a}" for p in ("torque_command", "side_force")
                                                           for a in _AXES))


def thruster_fmu_problem(satellite):
    """Why the thrusters of the general `satellite` cannot make the three-axis thruster FMU, or None.

    The thruster selection needs thrusters whose torques about the centre
    of mass reach every signed body axis (`controllers.thruster_selection`).
    """
    from controllers.thruster_selection import ThrusterSelection
    thrusters = satellite.thrusters
    if not thrusters:
        return "it has no [[thruster]] tables"
    try:
        ThrusterSelection.from_satellite(satellite)
    except ValueError as error:
        return _one_line(error)
    return None


def _three_axis_names_problem(satellite):
    """A message if a thruster's name clashes with a variable of the three-axis loop's FMUs, or None.

    The master connects the FMUs by variable name: a thruster's force is the
    plant input and the thruster FMU output of its name, its firing
    ``<name>_firing``; neither may be another variable of those FMUs or of
    the controller FMU.
    """
    names = [t.name for t in satellite.thrusters]
    taken = set(THREE_AXIS_CONTROLLER_NAMES) | set(THREE_AXIS_THRUSTER_NAMES)
    for name in names:
        if name in taken:
            return (f"thruster {name!r} has the name of a variable of the three-axis controller or thruster FMU "
                    f"({name!r}): rename that thruster")
        if f"{name}_firing" in names:
            return (f"thruster {name + '_firing'!r} has the name of the firing output of thruster {name!r} in the "
                    f"three-axis thruster FMU: rename one of them")
    return None


def _general_signal_names(satellite):
    from statespace.general_plant import general_signals
    inputs, outputs = general_signals(satellite)
    return set(inputs), set(outputs)


def _package_files(package):
    root = REPO / package
    return sorted(p for p in root.rglob("*.py") if "__pycache__" not in p.parts)


def source_tag():
    """Hash (10 hex digits) of every source file an FMU carries: the module-name tag."""
    digest = hashlib.sha256()
    files = [SHIM_SOURCE, SLAVES / f"{SUPPORT}.py"]
    for stem, (script, *_) in FMUS.items():
        files += [SLAVES / script, SLAVES / f"{stem}_model.py"]
    files += [SLAVES / model for model in THREE_AXIS_MODELS.values()]
    for package in ("statespace", "controllers"):
        files += _package_files(package)
    for path in files:
        digest.update(str(path.relative_to(REPO)).encode())
        digest.update(path.read_bytes())
    import pythonfmu
    digest.update(pythonfmu.__version__.encode())
    return digest.hexdigest()[:10]


def _platform():
    import pythonfmu.osutil as osutil
    return osutil.get_platform(), osutil.get_lib_extension()


def compile_shim(dest, compiler=None):
    """Compile the status shim to `dest` (a shared library); raise BuildError without a compiler."""
    import fmpy
    headers = Path(fmpy.__file__).parent / "c-code"
    platform, extension = _platform()
    if platform == "win64":
        raise BuildError("the status shim is built with a POSIX C compiler; building FMUs on Windows "
                         "is not supported")
    compiler = compiler or os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if not compiler:
        raise BuildError("no C compiler found (set CC): it is needed to build the FMUs' status shim")
    command = [compiler, "-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic", "-fPIC", "-shared", "-pthread",
               "-fvisibility=hidden", f"-I{headers}", f'-DINNER_LIBRARY="{INNER_LIBRARY}.{extension}"', str(SHIM_SOURCE),
               "-o", str(dest)]
    if platform.startswith("linux"):
        command.append("-ldl")
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise BuildError(f"compiling the status shim failed: {result.stderr.strip() or result.stdout.strip()}")
    return Path(dest)


def rewrite_imports(source, packages, tag, where="<source>"):
    """`source` with every absolute ``from <package>... import`` of `packages` renamed ``<package>__<tag>``.

    Only real import statements are touched (found with `ast`, so text in
    docstrings stays as it is).  ``import <package>`` statements cannot be
    renamed without changing the names the code uses: they raise BuildError.
    """
    lines = source.splitlines(keepends=True)
    for node in ast.walk(ast.parse(source, filename=where)):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] in packages:
                    raise BuildError(f"{where}:{node.lineno}: 'import {alias.name}' cannot be bundled; use "
                                     f"'from {alias.name} import ...' or a relative import")
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module \
                and node.module.split(".")[0] in packages:
            line = lines[node.lineno - 1]
            top = node.module.split(".")[0]
            head, keyword, rest = line[:node.col_offset], line[node.col_offset:node.col_offset + 4], \
                line[node.col_offset + 4:]
            if keyword != "from" or not rest.lstrip().startswith(top):
                raise BuildError(f"{where}:{node.lineno}: cannot rewrite the import of {node.module}")
            spaces = rest[:len(rest) - len(rest.lstrip())]
            lines[node.lineno - 1] = f"{head}from{spaces}{top}__{tag}{rest.lstrip()[len(top):]}"
    return "".join(lines)


def _copy_package(package, target, packages, tag):
    for path in _package_files(package):
        destination = target / path.relative_to(REPO / package)
        destination.parent.mkdir(parents=True, exist_ok=True)
        text = path.read_text(encoding="utf-8")
        destination.write_text(rewrite_imports(text, packages, tag, str(path.relative_to(REPO))),
                               encoding="utf-8")


def _stage(staging, stem, tag, resources=None, model=None):
    """Copy the entry, the model, the helper and the packages into `staging` under tagged names.

    `resources`: more files for ``resources/``, name -> text.  `model`: the
    model's source file in fmu/slaves (default ``<stem>_model.py``), staged
    as ``<stem>_model__<tag>.py`` whichever it is.
    """
    script, _, packages, _ = FMUS[stem]
    folder = staging / stem
    folder.mkdir()
    slave = folder / f"{stem}__{tag}.py"
    shutil.copy2(SLAVES / script, slave)
    files = [folder / f"{stem}_model__{tag}.py", folder / f"{SUPPORT}__{tag}.py"]
    shutil.copy2(SLAVES / (model or f"{stem}_model.py"), files[0])
    shutil.copy2(SLAVES / f"{SUPPORT}.py", files[1])
    for package in packages:
        target = folder / f"{package}__{tag}"
        _copy_package(package, target, packages, tag)
        files.append(target)
    requirements = folder / "requirements.txt"
    requirements.write_text(REQUIREMENTS)
    files.append(requirements)
    for name, text in (resources or {}).items():
        path = folder / name
        path.write_text(text, encoding="utf-8")
        files.append(path)
    return slave, files


def _wheel_tag(digest):
    """The wheel FMU's module tag: ``wheel_<source_tag>_<hash of its model and entry module>``."""
    model = (SLAVES / WHEEL_FMU[1]).read_bytes()
    return f"wheel_{digest}_{hashlib.sha256(model + WHEEL_ENTRY.encode()).hexdigest()[:8]}"


def _stage_wheel(staging, tag):
    """Stage the wheel FMU as `_stage` stages the others: (entry script, project files)."""
    stem, model, _, packages = WHEEL_FMU
    folder = staging / stem
    folder.mkdir()
    slave = folder / f"{stem}__{tag}.py"
    slave.write_text(WHEEL_ENTRY, encoding="utf-8")
    files = [folder / f"{stem}_model__{tag}.py", folder / f"{SUPPORT}__{tag}.py"]
    shutil.copy2(SLAVES / model, files[0])
    shutil.copy2(SLAVES / f"{SUPPORT}.py", files[1])
    for package in packages:
        target = folder / f"{package}__{tag}"
        _copy_package(package, target, packages, tag)
        files.append(target)
    requirements = folder / "requirements.txt"
    requirements.write_text(REQUIREMENTS)
    files.append(requirements)
    return slave, files


def _temporary_beside(path):
    """A new empty file with a unique name in the folder of `path` (for an atomic os.replace onto it)."""
    handle, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(handle)
    return Path(name)


def flexsat_version():
    """The flexsat version (the installed distribution's, else pyproject.toml's)."""
    try:
        from importlib.metadata import PackageNotFoundError, version
        return version("flexsat")
    except PackageNotFoundError:
        import tomllib
        return tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))["project"]["version"]


_GUID = re.compile(r'(<fmiModelDescription\b[^>]*?\sguid=")([^"]*)(")')
_GENERATION_TOOL = re.compile(r'(<fmiModelDescription\b[^>]*?\sgenerationTool=")([^"]*)(")')
_GENERATION_DATE = re.compile(r'\sgenerationDateAndTime="[^"]*"')


def fingerprint_guid(model_description, inputs):
    """The GUID of an FMU: a hash of its `model_description` (text) without GUID and date, and of `inputs`.

    `inputs` is an iterable of (name, bytes): everything else the FMU is
    built from.  The model description's ``guid`` and
    ``generationDateAndTime`` attributes are left out (the one is the
    result, the other differs between identical builds).  Formatted as FMI
    GUIDs are, ``{8-4-4-4-12}`` hex digits (an RFC 9562 version 8 UUID: the
    first 122 bits of a SHA-256).
    """
    digest = hashlib.sha256()
    text = _GENERATION_DATE.sub("", _GUID.sub(r"\1\3", model_description, count=1), count=1)
    for name, data in (("modelDescription.xml", text.encode("utf-8")), *sorted(inputs)):
        for part in (name.encode("utf-8"), data):
            digest.update(len(part).to_bytes(8, "big"))
            digest.update(part)
    h = digest.hexdigest()
    h = h[:12] + "8" + h[13:16] + "89ab"[int(h[16], 16) & 3] + h[17:32]
    return f"{{{h[:8]}-{h[8:12]}-{h[12:16]}-{h[16:20]}-{h[20:32]}}}"


def finish_model_description(text, inputs):
    """pythonfmu's modelDescription.xml `text` with flexsat's ``generationTool`` and the fingerprint GUID.

    ``generationTool`` names flexsat and its version (and the pythonfmu it
    is built with); the GUID is `fingerprint_guid` of the result and
    `inputs`, so identical builds give the same GUID and FMUs built from
    other sources, satellites or parameter start values different ones.
    pythonfmu's binary and the status shim do not compare the GUID an
    importer passes to fmi2Instantiate; importers read it from this file.
    """
    import pythonfmu
    tool = f"flexsat {flexsat_version()} (PythonFMU {pythonfmu.__version__})"
    text, found = _GENERATION_TOOL.subn(lambda m: m.group(1) + tool + m.group(3), text, count=1)
    if not found:
        raise BuildError("pythonfmu's modelDescription.xml has no generationTool attribute")
    guid = fingerprint_guid(text, inputs)
    text, found = _GUID.subn(lambda m: m.group(1) + guid + m.group(3), text, count=1)
    if not found:
        raise BuildError("pythonfmu's modelDescription.xml has no guid attribute")
    return text


#: the record of the Python runtime in every FMU's resources (read by the status shim in a host without Python)
RUNTIME_RECORD = "flexsat_python_runtime.txt"
RUNTIME_FORMAT = "flexsat-python-runtime 1"


def _shared_libpython():
    """The shared libpython of this interpreter, or None (a static build has none)."""
    import sysconfig
    if not sysconfig.get_config_var("Py_ENABLE_SHARED"):
        return None
    libdir, soname = sysconfig.get_config_var("LIBDIR"), sysconfig.get_config_var("INSTSONAME")
    if not libdir or not soname:
        return None
    # Debian's and Ubuntu's Pythons keep it in the multiarch folder below LIBDIR
    for folder in (libdir, os.path.join(libdir, sysconfig.get_config_var("MULTIARCH") or "")):
        if os.path.isfile(os.path.join(folder, soname)):
            return os.path.join(folder, soname)
    return None


def python_runtime_record():
    """The text of ``resources/flexsat_python_runtime.txt``: the Python this build runs on.

    A pythonfmu binary uses the Python C API of the process that loads it;
    in a process without Python the status shim loads and starts the
    runtime named here (see fmu/shim/status_shim.c): ``library``, the
    shared libpython (empty for a Python without one); ``home``,
    PYTHONHOME (``sys.base_prefix``, with ``:sys.base_exec_prefix`` when
    that differs); ``stdlib``, the standard library (the shim checks its
    ``os.py`` before starting Python, which aborts the process without
    it); one ``path`` line per site-packages folder of this interpreter
    (a venv's: numpy, scipy and control; pythonfmu itself is in the FMU's
    resources), which become PYTHONPATH.  One ``key value`` per line.
    """
    import site
    import sysconfig
    home = sys.base_prefix if sys.base_exec_prefix == sys.base_prefix else \
        f"{sys.base_prefix}:{sys.base_exec_prefix}"
    entries = [("version", f"{sys.version_info[0]}.{sys.version_info[1]}"),
               ("library", _shared_libpython() or ""), ("home", home), ("stdlib", sysconfig.get_path("stdlib"))]
    seen = set()
    for folder in site.getsitepackages():
        if folder not in seen and os.path.isdir(folder):
            seen.add(folder)
            entries.append(("path", folder))
    lines = ["# The Python runtime this FMU was built with (flexsat fmu/build.py). The FMU's binary, the",
             "# status shim, starts it in a host process without Python (a C importer).",
             f"format {RUNTIME_FORMAT}"]
    for key, value in entries:
        if "\n" in value or "\r" in value or (key == "path" and ":" in value):
            raise BuildError(f"the Python {key} {value!r} cannot be recorded in {RUNTIME_RECORD} (it holds a line "
                             f"break{' or a colon' if key == 'path' else ''}): build with a Python installed "
                             f"elsewhere")
        lines.append(f"{key} {value}")
    return "\n".join(lines) + "\n"


def _install_shim(built, dest, model_identifier, shim):
    """Write `dest` from the FMU `built`: the shim becomes the binary, pythonfmu's binary moves beside it.

    The Python runtime record (`python_runtime_record`) is added to the
    resources.  The model description gets its GUID and ``generationTool``
    (`finish_model_description`): the GUID's inputs are every file of the
    FMU but the binaries (the staged sources, the pythonfmu copy, the
    resources such as the satellite file and the runtime record: another
    Python gives another GUID, since the binary loads it), pythonfmu's
    binary and the shim's source.  Written to a unique temporary file
    beside `dest`, then
    moved onto it in one step; the temporary file is removed if anything
    fails.
    """
    platform, extension = _platform()
    binary = f"binaries/{platform}/{model_identifier}.{extension}"
    inner = f"binaries/{platform}/{INNER_LIBRARY}.{extension}"
    rewritten = _temporary_beside(dest)
    try:
        with zipfile.ZipFile(built) as source, zipfile.ZipFile(rewritten, "w", zipfile.ZIP_DEFLATED) as target:
            names = source.namelist()
            if binary not in names:
                raise BuildError(f"pythonfmu wrote no {binary} into {built.name} (platform {platform})")
            record = f"resources/{RUNTIME_RECORD}"
            if record in names:
                raise BuildError(f"{built.name} already has a {record}: a staged file must not take its name")
            runtime = python_runtime_record().encode("utf-8")
            inputs = [(name, source.read(name)) for name in names
                      if not name.startswith("binaries/") and name != "modelDescription.xml"]
            inputs.append((record, runtime))
            inputs += [(inner, source.read(binary)), (str(SHIM_SOURCE.relative_to(REPO)), SHIM_SOURCE.read_bytes())]
            for item in source.infolist():
                if item.filename.startswith("binaries/"):
                    continue
                data = source.read(item.filename)
                if item.filename == "modelDescription.xml":
                    data = finish_model_description(data.decode("utf-8"), inputs).encode("utf-8")
                target.writestr(item, data)
            target.writestr(record, runtime)
            target.writestr(inner, source.read(binary))
            target.write(shim, binary)
        os.chmod(rewritten, 0o644)
        os.replace(rewritten, dest)
    except BaseException:
        rewritten.unlink(missing_ok=True)
        raise
    return dest


def _pythonfmu_usable():
    """True if the pythonfmu imported in this process is an installed one (it has its binaries).

    pythonfmu FMUs carry a copy of the pythonfmu package in ``resources/``,
    and pythonfmu puts that folder first on sys.path: in a process that
    loaded such an FMU before importing pythonfmu itself, ``pythonfmu`` is
    the FMU's copy, which has no binaries to build with.
    """
    import pythonfmu
    return (Path(pythonfmu.__file__).parent / "resources" / "binaries").is_dir()


#: `build_fmus` in a fresh process (argv: out, compiler or "", configuration file or "")
_SUBPROCESS_BUILD = """
import sys
from pathlib import Path
from fmu.build import BuildError, PlantConfiguration, build_fmus
out, compiler, configuration = sys.argv[1:4]
try:
    plant = PlantConfiguration.from_resource(Path(configuration).read_text(encoding="utf-8")) if configuration else None
    written = build_fmus(out, compiler or None, satellite=plant)
except (BuildError, OSError, ValueError, ArithmeticError) as error:
    print(str(error).replace(chr(10), " | "), file=sys.stderr)
    sys.exit(1)
print(chr(10).join(str(path) for path in written.values()))
"""


def _require_supported_pythonfmu():
    import pythonfmu
    if pythonfmu.__version__ != SUPPORTED_PYTHONFMU:
        raise BuildError(f"pythonfmu {pythonfmu.__version__} is installed; the FMUs are written for pythonfmu "
                         f"{SUPPORTED_PYTHONFMU}, whose binary they carry and whose reference counting the "
                         f"slaves compensate: pip install pythonfmu=={SUPPORTED_PYTHONFMU}")


#: `build_wheel_fmu` in a fresh process (argv: out, compiler or "")
_SUBPROCESS_WHEEL_BUILD = """
import sys
from fmu.build import BuildError, build_wheel_fmu
out, compiler = sys.argv[1:3]
try:
    written = build_wheel_fmu(out, compiler or None)
except (BuildError, OSError, ValueError, ArithmeticError) as error:
    print(str(error).replace(chr(10), " | "), file=sys.stderr)
    sys.exit(1)
print(written)
"""


def _build_in_subprocess(out, compiler, plant):
    with tempfile.TemporaryDirectory(prefix="flexsat_fmu_configuration_") as tmp:
        configuration = ""
        if plant is not None:
            configuration = str(Path(tmp) / PLANT_RESOURCE)
            Path(configuration).write_text(plant.resource(), encoding="utf-8")
        command = [sys.executable, "-c", _SUBPROCESS_BUILD, str(out), compiler or "", configuration]
        result = subprocess.run(command, cwd=REPO, capture_output=True, text=True)
    if result.returncode != 0:
        raise BuildError(result.stderr.strip().splitlines()[-1] if result.stderr.strip() else
                         f"the FMU build failed with status {result.returncode}")
    return {Path(line).stem: Path(line) for line in result.stdout.split()}


def build_fmus(out, compiler=None, satellite=None, modes=None, zeta=None):
    """Build flexsat_plant.fmu, flexsat_controller.fmu and flexsat_thruster.fmu into `out`.

    For a general satellite the three FMUs are those of its three-axis loop
    (see the module); a general satellite whose thrusters cannot give torque
    about every signed axis gets no thruster FMU (a `UserWarning` says why).
    The reaction-wheel FMU is not among them: `build_wheel_fmu` builds it.

    Parameters
    ----------
    out : str or Path
        Output folder (created).
    compiler : str, optional
        C compiler for the status shim (default ``$CC``, else ``cc``).
    satellite : str, Path, Satellite, GeneralSatellite or PlantConfiguration, optional
        The plant FMU's satellite (a file of either schema, or a satellite;
        default ATS-D), see `configure_plant`; or a configuration it
        returned (then without `modes` and `zeta`).
    modes, zeta : optional
        Start values of the plant FMU's ``n_modes`` and ``zeta`` (default 10, 1e-3).

    Returns
    -------
    dict
        FMU stem -> path of the written ``.fmu``.

    Raises
    ------
    ValueError
        A bad satellite, `modes` or `zeta` (before anything is written).
    BuildError
        A build step failed.

    Notes
    -----
    In a process where ``pythonfmu`` was imported from an FMU's resources
    (see `_pythonfmu_usable`) the build runs in a fresh process.
    """
    if isinstance(satellite, PlantConfiguration):
        if modes is not None or zeta is not None:
            raise ValueError("modes and zeta are part of a PlantConfiguration: give them to configure_plant")
        plant = satellite
    else:
        plant = configure_plant(satellite, modes, zeta)
    three_axis = plant is not None and plant.schema == "general"
    problem = thruster_fmu_problem(plant.satellite) if three_axis else None
    skipped = {"flexsat_thruster"} if problem else set()
    if problem:
        warnings.warn(f"no flexsat_thruster.fmu for the satellite {plant.satellite.name!r}: {problem} (the plant "
                      f"and controller FMUs are built)", stacklevel=2)
    if not _pythonfmu_usable():
        return _build_in_subprocess(out, compiler, plant)
    _require_supported_pythonfmu()
    from pythonfmu.builder import FmuBuilder

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    digest = source_tag()
    written = {}
    saved_path = list(sys.path)
    saved_modules = set(sys.modules)
    try:
        with tempfile.TemporaryDirectory(prefix="flexsat_fmu_build_") as tmp:
            staging = Path(tmp)
            shim = compile_shim(staging / "status_shim.so", compiler)
            for stem, (_, model_identifier, _, variable_step) in FMUS.items():
                if stem in skipped:
                    continue
                tag = f"{stem.partition('_')[2]}_{digest}"
                resources, model = {}, None
                # the plant FMU of any configured satellite; all three of a general one (the three-axis loop)
                if plant is not None and (stem == "flexsat_plant" or three_axis):
                    text = plant.resource()
                    tag += "_" + hashlib.sha256(text.encode()).hexdigest()[:8]
                    resources[PLANT_RESOURCE] = text
                    model = THREE_AXIS_MODELS.get(stem) if three_axis else None
                slave, files = _stage(staging, stem, tag, resources, model)
                built = FmuBuilder.build_FMU(
                    slave, dest=staging / f"{stem}.fmu", project_files=files,
                    canGetAndSetFMUstate=True, canSerializeFMUstate=True,
                    canHandleVariableCommunicationStepSize=variable_step)
                written[stem] = _install_shim(Path(built), out / f"{stem}.fmu", model_identifier, shim)
    finally:
        # the builder imports the staged modules and leaves their folder on sys.path
        sys.path[:] = saved_path
        for name in set(sys.modules) - saved_modules:
            if f"_{digest}" in name:
                del sys.modules[name]
    return written


def build_wheel_fmu(out, compiler=None):
    """Build flexsat_wheel.fmu, the reaction-wheel FMU, into `out`; returns its path.

    The wheel (fmu/slaves/flexsat_wheel_model.py, `controllers.reaction_wheel`)
    is the single-axis actuator of the paper's satellite (`statespace.Satellite`,
    default ATS-D): the alternative to the thruster FMU's thruster pair
    (input ``torque_command``, output ``torque``, as that pair).  It is not
    built for general satellites, whose three-axis loop has no wheel, and
    carries no satellite: its parameters (SI, defaults the ATS-D-scale wheel
    of ``scenarios/closed_loop.py``) are the wheel's.  It is packaged as the
    FMUs of `build_fmus` are (tagged bundled code, status shim, fingerprint
    GUID, one atomic write), and built apart from them so that their files,
    GUIDs and `build_fmus`' result stay the three FMUs of a loop.

    Parameters
    ----------
    out : str or Path
        Output folder (created).
    compiler : str, optional
        C compiler for the status shim (default ``$CC``, else ``cc``).

    Returns
    -------
    Path
        The written ``flexsat_wheel.fmu``.

    Raises
    ------
    BuildError
        A build step failed.
    """
    if not _pythonfmu_usable():
        command = [sys.executable, "-c", _SUBPROCESS_WHEEL_BUILD, str(out), compiler or ""]
        result = subprocess.run(command, cwd=REPO, capture_output=True, text=True)
        if result.returncode != 0:
            raise BuildError(result.stderr.strip().splitlines()[-1] if result.stderr.strip() else
                             f"the wheel FMU build failed with status {result.returncode}")
        return Path(result.stdout.strip())
    _require_supported_pythonfmu()
    from pythonfmu.builder import FmuBuilder

    stem, _, model_identifier, _ = WHEEL_FMU
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    digest = source_tag()
    saved_path = list(sys.path)
    saved_modules = set(sys.modules)
    try:
        with tempfile.TemporaryDirectory(prefix="flexsat_fmu_build_") as tmp:
            staging = Path(tmp)
            shim = compile_shim(staging / "status_shim.so", compiler)
            slave, files = _stage_wheel(staging, _wheel_tag(digest))
            built = FmuBuilder.build_FMU(
                slave, dest=staging / f"{stem}.fmu", project_files=files,
                canGetAndSetFMUstate=True, canSerializeFMUstate=True,
                canHandleVariableCommunicationStepSize=False)
            return _install_shim(Path(built), out / f"{stem}.fmu", model_identifier, shim)
    finally:
        # the builder imports the staged modules and leaves their folder on sys.path
        sys.path[:] = saved_path
        for name in set(sys.modules) - saved_modules:
            if f"_{digest}" in name:
                del sys.modules[name]
