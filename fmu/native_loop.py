"""The Python-free closed loop: native (compiled C) controller and thruster FMUs beside the native plant.

`build_native_controller` and `build_native_thruster` write
``flexsat_native_controller.fmu`` and ``flexsat_native_thruster.fmu``: FMI 2.0
Co-Simulation in hand-written C (``fmu/native/flexsat_native_controller.c``,
``fmu/native/flexsat_native_thruster.c``), the twins of the pythonfmu
controller and thruster FMUs (``fmu/slaves/flexsat_controller_model.py``,
``fmu/slaves/flexsat_thruster_model.py``): the same variable names, value
references, causalities, variabilities, units, descriptions, bounds and start
values (`CONTROLLER_VARIABLES`, `THRUSTER_VARIABLES`), the same equations.
`build_native_loop` writes these two and the native plant
(`fmu.native.build_native_fmu`); ``python -m fmu build --native --out DIR``
calls it (`run`) and prints the three paths, plant first.

Differences from the pythonfmu twins, all declared in the model descriptions:

- the controller has no sensor noise: numpy's ``default_rng`` cannot be
  reproduced in C, so ``noise_std`` accepts only 0 (min = max = 0; another
  value is fmi2Error naming noise_std) and ``seed`` is accepted without
  effect;
- the controller has three more variables, the calculated parameters
  ``tustin_pole``, ``tustin_residue``, ``tustin_feedthrough``: the Tustin
  map of the PD with filtered derivative computed in C in closed form, K(z) =
  D + r / (z - p) (see the C file), i.e. the pole A, the residue C B and D of
  ``control.c2d(control.ss(pd_controller(...)), dt, "tustin")``, which has
  one state;
- ``canSerializeFMUstate`` is false (FMU states can be got, set and freed).

Each FMU: a generated header ``sources/<modelIdentifier>_data.h`` (the
variable table: names, kinds, start values and ranges, the value references
as macros, the GUID), the fixed C source, fmpy's FMI 2.0 headers with the
standard prefix rule (`fmu.native.fmi_header`), the binary compiled here with
``$CC`` or ``cc`` (`fmu.native.compile_command`, plus ``-pedantic``), and the
model description (``DefaultExperiment`` stepSize = the default ``dt``, 0.1 s;
``canHandleVariableCommunicationStepSize="false"``: a step other than ``dt`` is
fmi2Error naming the required dt).  The GUID is a fingerprint (`fingerprint`):
a UUID (version 8) from the sha256 of the header and the model description
(each with the GUID left out), the C source, the FMI headers and the compiler
flags; identical builds get the same GUID.

`NativeLoopSpec` is `fmu.master.LoopSpec` for these FMUs: the native plant's
satellite quantities are compiled in (constants, not parameters), so its
parameters are only ``n_modes`` and ``zeta``; with it `fmu.master.cosimulate`
runs the three native FMUs unchanged (the actuated loop: ``max_torque`` set).

``fmu/native/host_loop.c`` runs the same loop with no Python at all (dlopen
of the three binaries; see that file).
"""

__all__ = ["build_native_controller", "build_native_thruster", "build_native_loop", "run", "NativeLoopSpec",
           "CONTROLLER_VARIABLES", "THRUSTER_VARIABLES", "NATIVE_FMUS", "CONTROLLER_IDENTIFIER",
           "THRUSTER_IDENTIFIER", "HOST_LOOP_SOURCE", "fingerprint", "open_native_fmus"]

import hashlib
import math
import os
import shutil
import subprocess
import sys
import tempfile
import uuid
import zipfile
from collections import namedtuple
from pathlib import Path
from xml.etree import ElementTree as ET

from . import native
from .master import LoopSpec

HERE = Path(__file__).resolve().parent
CONTROLLER_IDENTIFIER = "flexsat_native_controller"
THRUSTER_IDENTIFIER = "flexsat_native_thruster"
HOST_LOOP_SOURCE = HERE / "native" / "host_loop.c"
#: the FMI 2.0 layer both models include (instance, logging, checks; the FMI functions), shipped beside them
SHARED_HEADERS = (HERE / "native" / "flexsat_native_cs.h", HERE / "native" / "flexsat_native_cs_api.h")
#: role -> file name written by `build_native_loop`
NATIVE_FMUS = {"plant": f"{native.MODEL_IDENTIFIER}.fmu", "controller": f"{CONTROLLER_IDENTIFIER}.fmu",
               "thruster": f"{THRUSTER_IDENTIFIER}.fmu"}
DEFAULT_DT = 0.1           # s: the default sample time, the DefaultExperiment's stepSize
DEFAULT_STOP = 100.0       # s: the DefaultExperiment's stopTime (the pythonfmu twins')
POSITIVE = sys.float_info.min      # the inclusive ``min`` written for "> 0" (as the pythonfmu twins)
MAX_INTEGER = 2**31 - 1
EXTRA_FLAGS = ("-pedantic",)
UNIT_EXPONENTS = native.UNITS
GENERATION_TOOL = f"flexsat {native.VERSION} (fmu.native_loop)"

#: one variable of a native FMU.  kind: parameter, input, output, calculatedParameter; type Real or
#: Integer; low/high: the accepted range (None: unbounded), open or closed; note: appended to the message
#: of a refused value; depends / initial_depends: the ModelStructure dependencies (names)
Variable = namedtuple("Variable", "name kind type unit description start low low_open high high_open note "
                                  "depends initial_depends")


def _variable(name, kind, description, unit=None, type="Real", start=None, low=None, low_open=False, high=None,
              high_open=False, note="", depends=(), initial_depends=()):
    return Variable(name, kind, type, unit, description, start, low, low_open, high, high_open, note,
                    tuple(depends), tuple(initial_depends))


def _positive(name, description, unit, start, **more):
    return _variable(name, "parameter", description, unit, start=start, low=0.0, low_open=True, **more)


def _defaults():
    """The ATS-D start values of the pythonfmu twins (fmu/slaves/flexsat_*_model.py)."""
    import statespace
    from statespace import units
    sat = statespace.Satellite.ats_d().to_si()
    period = float(statespace.natural_modes(sat, 2).period_s[1])
    return {"inertia": sat.total_inertia, "peak": 1e-6 * units.US.n_per_force, "period": period,
            "rise_time": period / 3, "max_torque": 1e-4 * units.US.n_per_force * units.US.m_per_length,
            "lever_arm": 2 * max(sat.body_radius, 1e-9)}


_D = _defaults()
NOISE_NOTE = ("; this C controller has no sensor noise (numpy.random.default_rng cannot be reproduced in C): "
              "only noise_std = 0 is accepted, use the pythonfmu controller for a noisy sensor")
_CONTROLLER_PARAMETERS = ("inertia", "bandwidth", "damping", "derivative_filter", "dt")
_CONTROLLER_INPUTS = ("attitude", "attitude_reference")
CONTROLLER_VARIABLES = (
    _positive("inertia", "rigid inertia J the gains are designed for (kg m^2; default the ATS-D total inertia)",
              "kg.m2", _D["inertia"]),
    _positive("bandwidth", "closed-loop natural frequency w_c of the rigid design (rad/s)", "rad/s", 0.002),
    _positive("damping", "closed-loop damping ratio zeta_c of the rigid design", "1", 0.7),
    _positive("derivative_filter", "derivative filter corner as a multiple of w_c", "1", 10.0),
    _positive("dt", "sample time of the Tustin discretization; the communication step (s)", "s", DEFAULT_DT),
    _variable("noise_std", "parameter", "standard deviation of the attitude sensor's white noise (rad): must be 0, "
              "this C controller has no sensor noise (numpy.random.default_rng cannot be reproduced in C)", "rad",
              start=0.0, low=0.0, high=0.0, note=NOISE_NOTE),
    _variable("seed", "parameter", "seed of the sensor noise generator: accepted for compatibility with the "
              "pythonfmu controller, without effect (noise_std must be 0)", type="Integer", start=1, low=0,
              high=MAX_INTEGER),
    _variable("attitude", "input", "measured attitude of the body", "rad", start=0.0),
    _variable("attitude_reference", "input", "commanded attitude", "rad", start=0.0),
    _variable("torque", "output", "commanded torque on the body, -K (attitude - attitude_reference)", "N.m",
              depends=_CONTROLLER_INPUTS, initial_depends=_CONTROLLER_INPUTS + _CONTROLLER_PARAMETERS),
    _variable("tustin_pole", "calculatedParameter", "pole p of the Tustin controller K(z) = D + r / (z - p): "
              "(2 - w_d dt) / (2 + w_d dt), w_d = derivative_filter w_c", "1",
              initial_depends=_CONTROLLER_PARAMETERS),
    _variable("tustin_residue", "calculatedParameter", "residue r of the Tustin controller K(z) = D + r / (z - p): "
              "-4 K_d w_d^2 dt / (2 + w_d dt)^2, K_d = 2 zeta_c J w_c (N m/rad)", "N.m",
              initial_depends=_CONTROLLER_PARAMETERS),
    _variable("tustin_feedthrough", "calculatedParameter", "feed-through D of the Tustin controller K(z) = D + r / "
              "(z - p): K_p + 2 K_d w_d / (2 + w_d dt), K_p = J w_c^2 (N m/rad)", "N.m",
              initial_depends=_CONTROLLER_PARAMETERS),
)
_INTENSITY_PARAMETERS = ("peak", "rise_time", "period")
_ACTUATOR_PARAMETERS = ("max_torque", "pwpf_gain", "pwpf_time_constant", "pwpf_on_threshold", "pwpf_hysteresis",
                        "min_on_time", "lever_arm", "dt")
THRUSTER_VARIABLES = (
    _positive("peak", "peak thrust (N; default 1 micropound, the ATS-D microthruster)", "N", _D["peak"]),
    _positive("rise_time", "time from 0 to the peak, in (0, period) (s)", "s", _D["rise_time"]),
    _positive("period", "period of the triangular wave (s; default the ATS-D first antisymmetric mode's)", "s",
              _D["period"]),
    _variable("thruster", "output", "thrust at the current communication point (held over the next step)", "N",
              initial_depends=_INTENSITY_PARAMETERS),
    _positive("max_torque", "torque of the control thruster pair (N m; default 1e-4 ft lb)", "N.m",
              _D["max_torque"]),
    _positive("pwpf_gain", "PWPF filter gain Km", "1", 4.5),
    _positive("pwpf_time_constant", "PWPF filter time constant tau (s)", "s", 1.0),
    _positive("pwpf_on_threshold", "PWPF trigger on threshold U_on (dead band)", "1", 0.45),
    _variable("pwpf_hysteresis", "parameter", "PWPF trigger hysteresis h in [0, U_on] (off at U_on - h)", "1",
              start=0.36, low=0.0),
    _variable("min_on_time", "parameter", "minimum on-time of a firing, in [0, dt] (s)", "s", start=0.05, low=0.0),
    _positive("lever_arm", "lever arm of the thruster pair (m; default the ATS-D body diameter)", "m",
              _D["lever_arm"]),
    _positive("dt", "sample time of the actuator chain; the communication step (s)", "s", DEFAULT_DT),
    _variable("torque_command", "input", "commanded torque on the body (the controller's torque)", "N.m", start=0.0),
    _variable("torque", "output", "mean torque of the thruster pair over the step from this communication point",
              "N.m", depends=("torque_command",), initial_depends=("torque_command",) + _ACTUATOR_PARAMETERS),
    _variable("firing", "output", "thruster firing over the step from this communication point: -1, 0 or +1",
              type="Integer", depends=("torque_command",),
              initial_depends=("torque_command",) + _ACTUATOR_PARAMETERS),
)

CONTROLLER_DESCRIPTION = ("Discrete (Tustin) PD attitude controller designed for the rigid inertia, compiled C "
                          "(Co-Simulation; no sensor noise: noise_std must be 0)")
THRUSTER_DESCRIPTION = ("Periodic triangular microthruster thrust (Frisch 1968), a function of time, and the "
                        "PWPF-modulated on-off control thruster pair, compiled C (Co-Simulation)")
#: modelIdentifier -> (variables, description, C source)
MODELS = {
    CONTROLLER_IDENTIFIER: (CONTROLLER_VARIABLES, CONTROLLER_DESCRIPTION,
                            HERE / "native" / f"{CONTROLLER_IDENTIFIER}.c"),
    THRUSTER_IDENTIFIER: (THRUSTER_VARIABLES, THRUSTER_DESCRIPTION, HERE / "native" / f"{THRUSTER_IDENTIFIER}.c"),
}


# -- generated header and model description ----------------------------------------------------------

def _c_double(value):
    value = float(value)
    if not math.isfinite(value):
        raise native.NativeBuildError(f"non-finite value {value!r}: cannot be compiled")
    return repr(value)


def _header(model_identifier, variables, guid):
    kinds = {"parameter": "KIND_PARAMETER", "input": "KIND_INPUT", "output": "KIND_OUTPUT",
             "calculatedParameter": "KIND_CALCULATED"}
    rows, macros = [], []
    for vr, v in enumerate(variables):
        macros.append(f"#define FLEXSAT_VR_{v.name.upper()} {vr}")
        start = 0.0 if v.start is None else v.start
        rows.append("    {" + ", ".join([
            native._c_string(v.name), kinds[v.kind], "TYPE_INTEGER" if v.type == "Integer" else "TYPE_REAL",
            _c_double(start), "1" if v.low is not None else "0", "1" if v.low_open else "0",
            _c_double(0.0 if v.low is None else v.low), "1" if v.high is not None else "0",
            "1" if v.high_open else "0", _c_double(0.0 if v.high is None else v.high),
            native._c_string(v.note)]) + "}")
    return (f"/*\n * {model_identifier}_data.h -- GENERATED by {GENERATION_TOOL} (fmu/native_loop.py); "
            f"do not edit.\n *\n * The variable table of {model_identifier}: value reference = index; name, kind, "
            f"type, start value,\n * accepted range (has_low, low_open, low, has_high, high_open, high), the note "
            f"of a refused value.\n */\n"
            f"#ifndef FLEXSAT_NATIVE_DATA_H\n#define FLEXSAT_NATIVE_DATA_H\n\n"
            f"#define FLEXSAT_MODEL_IDENTIFIER {native._c_string(model_identifier)}\n"
            f"#define FLEXSAT_GUID {native._c_string(guid)}\n"
            f"#define FLEXSAT_N_VARIABLES {len(variables)}\n\n" + "\n".join(macros) + "\n\n"
            "static const VariableInfo flexsat_variables[FLEXSAT_N_VARIABLES] = {\n" + ",\n".join(rows)
            + "\n};\n\n#endif\n")


def _bound(value):
    return repr(float(value))


def _model_description(model_identifier, variables, description, guid):
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "2.0", "modelName": model_identifier, "guid": guid, "description": description,
        "author": "flexsat", "generationTool": GENERATION_TOOL,
        "variableNamingConvention": "flat", "numberOfEventIndicators": "0"})
    cs = ET.SubElement(root, "CoSimulation", {
        "modelIdentifier": model_identifier, "needsExecutionTool": "false",
        "canHandleVariableCommunicationStepSize": "false", "canInterpolateInputs": "false",
        "maxOutputDerivativeOrder": "0", "canRunAsynchronuously": "false",
        "canBeInstantiatedOnlyOncePerProcess": "false", "canNotUseMemoryManagementFunctions": "false",
        "canGetAndSetFMUstate": "true", "canSerializeFMUstate": "false", "providesDirectionalDerivative": "false"})
    ET.SubElement(ET.SubElement(cs, "SourceFiles"), "File", name=f"{model_identifier}.c")
    units = ET.SubElement(root, "UnitDefinitions")
    for name in sorted({v.unit for v in variables if v.unit}):
        unit = ET.SubElement(units, "Unit", name=name)
        ET.SubElement(unit, "BaseUnit", {k: str(e) for k, e in UNIT_EXPONENTS[name].items()})
        if name == "rad":
            ET.SubElement(unit, "DisplayUnit", name="deg", factor=repr(180 / math.pi))
    categories = ET.SubElement(root, "LogCategories")
    for name, text in (("logStatusError", "Errors: every fmi2Error, naming the function, the variable and the "
                                          "value (on by default)"),
                       ("logStatusWarning", "Warnings: every fmi2Warning (an unknown log category; on by default)"),
                       ("logCalls", "Trace of the FMI calls (debug logging)"),
                       ("logAll", "All of the above")):
        ET.SubElement(categories, "Category", name=name, description=text)
    ET.SubElement(root, "DefaultExperiment", startTime="0.0", stopTime=repr(DEFAULT_STOP), stepSize=repr(DEFAULT_DT))
    model_variables = ET.SubElement(root, "ModelVariables")
    index = {v.name: k + 1 for k, v in enumerate(variables)}
    for vr, v in enumerate(variables):
        attributes = {"name": v.name, "valueReference": str(vr), "description": v.description, "causality": v.kind}
        if v.kind == "parameter":
            attributes.update(variability="fixed", initial="exact")
        elif v.kind == "calculatedParameter":
            attributes.update(variability="fixed", initial="calculated")
        elif v.kind == "input":
            attributes.update(variability="discrete" if v.type == "Integer" else "continuous")
        else:
            attributes.update(variability="discrete" if v.type == "Integer" else "continuous", initial="calculated")
        node = ET.SubElement(model_variables, "ScalarVariable", attributes)
        typed = {}
        if v.type == "Real" and v.unit:
            typed["unit"] = v.unit
            if v.unit == "rad" and v.kind in ("input", "output"):
                typed["displayUnit"] = "deg"
        if v.low is not None:
            typed["min"] = (str(int(v.low)) if v.type == "Integer"
                            else _bound(POSITIVE if v.low_open and v.low == 0 else v.low))
        if v.high is not None:
            typed["max"] = str(int(v.high)) if v.type == "Integer" else _bound(v.high)
        if v.start is not None and v.kind in ("parameter", "input"):
            typed["start"] = str(int(v.start)) if v.type == "Integer" else repr(float(v.start))
        ET.SubElement(node, v.type, typed)
    structure = ET.SubElement(root, "ModelStructure")
    outputs = ET.SubElement(structure, "Outputs")
    for v in variables:
        if v.kind == "output":
            ET.SubElement(outputs, "Unknown", index=str(index[v.name]),
                          dependencies=" ".join(str(index[n]) for n in v.depends))
    initial = ET.SubElement(structure, "InitialUnknowns")
    for v in variables:
        if v.kind in ("output", "calculatedParameter"):
            ET.SubElement(initial, "Unknown", index=str(index[v.name]),
                          dependencies=" ".join(str(i) for i in sorted(index[n] for n in v.initial_depends)))
    ET.indent(root, space="  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"


def _flags():
    """The compiler flags of every binary (without the compiler and the paths)."""
    return native.compile_command("CC", "SOURCE", "OUTPUT", extra=EXTRA_FLAGS)[1:-4] + ["-lm"]


def fingerprint(header, description, source):
    """The GUID: a UUID (version 8) from the sha256 of the generated header and the model description (each
    with `fmu.native.GUID_PLACEHOLDER` for the GUID), the C source, the shared FMI layer (`SHARED_HEADERS`),
    the FMI headers and the compiler flags."""
    digest = hashlib.sha256()
    parts = [header.encode("ascii"), description, source, *(path.read_bytes() for path in SHARED_HEADERS),
             *(native.fmi_header(h) for h in native.FMI_HEADERS), " ".join(_flags()).encode()]
    for part in parts:
        digest.update(len(part).to_bytes(8, "little") + part)
    value = int.from_bytes(digest.digest()[:16], "big")
    value = (value & ~(0xF << 76)) | (0x8 << 76)        # version 8
    value = (value & ~(0x3 << 62)) | (0x2 << 62)        # variant RFC 9562
    return "{" + str(uuid.UUID(int=value)) + "}"


# -- building -----------------------------------------------------------------------------------------

def _compile(compiler, source, output, label):
    command = native.compile_command(compiler, source, output, extra=EXTRA_FLAGS)
    try:
        result = subprocess.run(command, capture_output=True, text=True, errors="replace")
    except OSError as error:
        raise native.NativeBuildError(f"cannot run the C compiler {compiler!r}: {error.strerror or error}") from None
    if result.returncode != 0:
        lines = [line.strip() for line in (result.stderr or result.stdout).splitlines() if line.strip()]
        first = next((line for line in lines if "error" in line.lower()), lines[0] if lines else "no message")
        more = f" (and {len(lines) - 1} more lines)" if len(lines) > 1 else ""
        raise native.NativeBuildError(f"compiling {label} with {compiler} failed (exit status "
                                      f"{result.returncode}): {first}{more}")


def _build(model_identifier, out_dir, compiler, labels):
    variables, description, source_path = MODELS[model_identifier]
    compiler = native.find_compiler(compiler, labels["compiler"])
    platform_name, extension = native._platform()
    source = source_path.read_bytes()
    guid = fingerprint(_header(model_identifier, variables, native.GUID_PLACEHOLDER),
                       _model_description(model_identifier, variables, description, native.GUID_PLACEHOLDER), source)
    header = _header(model_identifier, variables, guid)
    xml = _model_description(model_identifier, variables, description, guid)
    with native.output_folder(out_dir, labels["out_dir"]) as out:
        target = out / f"{model_identifier}.fmu"
        if target.exists() and not target.is_file():
            raise ValueError(f"{labels['out_dir']} {str(out)!r}: {target.name} there is a folder, not a file")
        partial = Path(tempfile.mkdtemp(dir=out, prefix=f".{model_identifier}.", suffix=".partial"))
        try:
            with tempfile.TemporaryDirectory(prefix="flexsat_native_") as tmp:
                root = Path(tmp)
                sources = root / "sources"
                sources.mkdir()
                (sources / source_path.name).write_bytes(source)
                for path in SHARED_HEADERS:
                    (sources / path.name).write_bytes(path.read_bytes())
                (sources / f"{model_identifier}_data.h").write_text(header, encoding="ascii")
                for name in native.FMI_HEADERS:
                    (sources / name).write_bytes(native.fmi_header(name))
                binaries = root / "binaries" / platform_name
                binaries.mkdir(parents=True)
                _compile(compiler, sources / source_path.name, binaries / f"{model_identifier}{extension}",
                         model_identifier)
                (root / "modelDescription.xml").write_bytes(xml)
                written = partial / target.name
                with zipfile.ZipFile(written, "w", zipfile.ZIP_DEFLATED) as archive:
                    for path in sorted(p for p in root.rglob("*") if p.is_file()):
                        archive.write(path, path.relative_to(root).as_posix())
            os.replace(written, target)
        finally:
            shutil.rmtree(partial, ignore_errors=True)
    return target


def build_native_controller(out_dir=".", compiler=None):
    """Write ``flexsat_native_controller.fmu`` into `out_dir` (created); returns its path.

    `compiler`: the C compiler (default ``$CC``, else ``cc``).  Errors: `ValueError` naming
    ``out_dir`` or ``compiler``, `fmu.native.NativeBuildError` for a failed build step.
    """
    return _build(CONTROLLER_IDENTIFIER, out_dir, compiler, native.API_LABELS)


def build_native_thruster(out_dir=".", compiler=None):
    """Write ``flexsat_native_thruster.fmu`` into `out_dir` (created); returns its path (see
    `build_native_controller`)."""
    return _build(THRUSTER_IDENTIFIER, out_dir, compiler, native.API_LABELS)


def build_native_loop(out_dir=".", compiler=None, **plant_options):
    """Write the three native FMUs into `out_dir`: the plant (`fmu.native.build_native_fmu` with
    `plant_options`), the controller and the thruster.  Returns role -> path (`NATIVE_FMUS`)."""
    plant = native.build_native_fmu(out_dir=out_dir, compiler=compiler, **plant_options)
    return {"plant": plant, "controller": build_native_controller(out_dir, compiler),
            "thruster": build_native_thruster(out_dir, compiler)}


def run(args):
    """``python -m fmu build --native``: the native plant (`fmu.native.run`: its options, its errors), then the
    native controller and thruster into ``args.out``; prints each path; returns the exit status.

    A general satellite (``--satellite`` with ``[[boom]]`` tables) gets its native three-axis plant only: the
    native controller and thruster are single-axis (a one-line warning says so).  Each FMU is written
    atomically (a partial file of its own, renamed into place); a controller or thruster build that fails
    after the plant was written leaves the plant (and the error is one line, status 1).
    """
    status = native.run(args)
    if status != 0:
        return status
    try:
        if args.satellite is not None and native._is_general(native.load_satellite(args.satellite)):
            print("warning: the native controller and thruster FMUs are single-axis (the paper's satellite): "
                  "not built for a general satellite", file=sys.stderr)
            return 0
        for model_identifier in (CONTROLLER_IDENTIFIER, THRUSTER_IDENTIFIER):
            print(_build(model_identifier, args.out, getattr(args, "cc", None), native.CLI_LABELS))
    except (native.NativeBuildError, OSError, ValueError) as error:
        print(f"error: {native.one_line(error)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    return 0


# -- the loop -------------------------------------------------------------------------------------------

class NativeLoopSpec(LoopSpec):
    """`fmu.master.LoopSpec` for the native FMUs: the plant's parameters are ``n_modes`` and ``zeta`` only
    (its satellite quantities are compiled in: the spec's satellite must be the one it was built for)."""

    def plant_parameters(self):
        return {"n_modes": self.n_modes, "zeta": self.zeta}


def open_native_fmus(folder):
    """role -> `fmu.master.LoadedFmu` of the three native FMUs in `folder` (close each when done)."""
    from .master import open_fmu
    return {role: open_fmu(Path(folder) / name) for role, name in NATIVE_FMUS.items()}
