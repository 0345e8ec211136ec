"""A Python-free plant FMU: FMI 2.0 Model Exchange and Co-Simulation in compiled C.

``python -m fmu.native --out DIR [--satellite FILE.toml] [--modes N] [--zeta Z]
[--station NAME:QUANTITY:POSITION[:BOOM]] [--nominal-input U] [--name NAME] [--cc CC]``
writes ``DIR/flexsat_native_plant.fmu`` (the name always contains ``native``)
and prints its path; `build_native_fmu` does the same from Python.  Errors
are one line on stderr, exit status 1.

The FMU is generated from ``statespace.plant(satellite.to_si(), modes, zeta)``
(every FMU variable is SI):

- ``sources/modal_data.h`` (generated): the natural frequency of every
  modal block, the input gains ``b_j`` (the velocity rows of B), the output
  gains on the positions and velocities (C), the default zeta, the value
  references and variable names, the GUID, and a comment naming the
  satellite, its quantities and a hash of the modal data.
- ``sources/flexsat_native_plant.c`` (fixed, from ``fmu/native/``): every
  FMI 2.0 function; Model Exchange gives the modal first-order ODE,
  Co-Simulation steps each mode exactly with the input held over the step
  (the closed-form zero-order hold of `statespace.discretization.zoh_blocks`,
  ported to C), for any communication step size.
- ``sources/fmi2*.h``: the FMI 2.0 headers (fmpy's copies; in fmi2Functions.h
  the standard ``FMI2_FUNCTION_PREFIX`` rule, which fmpy's copy disables, is
  restored, so that a source-FMU importer can link several FMUs statically).
- ``binaries/<platform>/<modelIdentifier>.so``: compiled here with the
  system C compiler (``$CC`` or ``cc``).  Another platform compiles
  ``sources/flexsat_native_plant.c`` on its own (the source files are also
  listed in the model description, for importers of source FMUs).

Variables: ``zeta`` (parameter, tunable), the inputs ``torque`` [N.m],
``force`` [N], ``thruster`` [N], the seven outputs of `statespace.signals`
(plus any stations), with the names, units and descriptions of the
pythonfmu plant FMU (`fmu/slaves/flexsat_plant_model.py`); the satellite
quantities and ``n_modes`` are ``local`` ``constant`` variables (they are
compiled into the code and cannot be changed without rebuilding); the
continuous states use the plant's state names (``q_rotation``,
``dq_rotation``, ``q_1``, ...) with derivatives ``der(q_1)``, ...; their
``nominal`` values (and fmi2GetNominalsOfContinuousStates) are each mode's
response to a ``nominal_input`` (default 1e-3 N or N m) on its strongest
input, so that a Model Exchange importer's absolute tolerances
(tolerance x nominal) fit the modal coordinates, which span many decades.

A zeta out of [0, 1), a non-finite input or state, a non-positive or
non-finite communication step, a call in the wrong state: fmi2Error with a
logged message naming the function, the variable and the value; the value is
not taken.  See fmu/native/flexsat_native_plant.c for the state machine.
"""

__all__ = ["build_native_fmu", "NativeBuildError", "main", "add_arguments", "run", "MODEL_IDENTIFIER",
           "TEMPLATE"]

import argparse
import hashlib
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import uuid
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np

from statespace.signals import FMI_BASE_UNITS, SATELLITE_QUANTITIES, fmi_unit

HERE = Path(__file__).resolve().parent
TEMPLATE_DIR = HERE / "native"
TEMPLATE = TEMPLATE_DIR / "flexsat_native_plant.c"
SOURCE_NAME = "flexsat_native_plant.c"
HEADER_NAME = "modal_data.h"
FMI_HEADERS = ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h")
MODEL_IDENTIFIER = "flexsat_native_plant"
GENERATION_TOOL = "flexsat fmu.native"
DEFAULT_STEP = 0.1
NOMINAL_INPUT = 1e-3     # N, N m: the input scale behind the states' nominal values

#: unit name -> exponents of the SI base units (one table for every FMU: statespace.signals)
UNITS = FMI_BASE_UNITS


ZETA_DESCRIPTION = "viscous damping ratio of every flexible mode, in [0, 1)"


class NativeBuildError(RuntimeError):
    """A build step failed (message fit for one line)."""


# -- the plant's data -----------------------------------------------------------------

def _nominals(omega, b, scale):
    """Nominal magnitude of each state: its response to an input of `scale` (SI) on the strongest input.

    Flexible mode j: the static deflection max_i |b_ji| scale / w_j^2 and w_j times it; rigid-body
    mode: the motion after 1 s of that force, max|b| scale / 2 and max|b| scale.  Importers
    derive absolute tolerances from these (abstol = reltol * nominal); 1 where a mode is not excited.
    """
    nominal = np.ones(2 * omega.size)
    for j, w in enumerate(omega):
        gain = float(np.max(np.abs(b[j]))) * scale
        if gain == 0:
            continue
        if w == 0:
            nominal[2 * j], nominal[2 * j + 1] = gain / 2, gain
        else:
            nominal[2 * j], nominal[2 * j + 1] = gain / w**2, gain / w
    return nominal


def _modal_data(satellite, modes, zeta, stations, nominal_input):
    """Everything the generated code needs, from `statespace.plant` of the SI satellite."""
    import statespace
    from statespace.plant import modal_parameters
    from statespace.signals import INPUTS, OUTPUTS, signal_description

    if isinstance(modes, bool) or not isinstance(modes, (int, np.integer)) or modes < 0:
        raise ValueError(f"modes must be an integer >= 0 (flexible modes kept), got {modes!r}")
    if not (isinstance(nominal_input, (int, float, np.floating)) and np.isfinite(nominal_input)
            and nominal_input > 0):
        raise ValueError(f"nominal_input = {nominal_input!r} must be a finite number > 0 (N, N m)")
    if isinstance(zeta, bool) or not isinstance(zeta, (int, float, np.floating)) \
            or not (np.isfinite(zeta) and 0 <= zeta < 1):
        raise ValueError(f"zeta = {zeta!r} out of range [0, 1) (one damping ratio for every flexible mode)")
    sat = satellite.to_si()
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
    if rigid != 2 or np.any(omega[:2] != 0):
        raise NativeBuildError("expected the two rigid-body blocks (w = 0) first")
    station_names = [s.name for s in stations]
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
    states = list(system.state_labels)
    return {
        "satellite": sat, "system": system, "modes": int(modes), "zeta": float(zeta),
        "omega": omega, "omega_sq": -a[1::2, 0::2].diagonal().copy(),
        "b": b[1::2].copy(), "c_position": c[:, 0::2].copy(), "c_velocity": c[:, 1::2].copy(),
        "nominal": _nominals(omega, b[1::2], nominal_input),
        "blocks": blocks, "rigid": rigid, "inputs": inputs, "outputs": outputs, "states": states,
    }


def _layout(data):
    """Value references, in ModelVariables order."""
    n_in, n_out, n_x = len(data["inputs"]), len(data["outputs"]), 2 * data["blocks"]
    vr = {"zeta": 0, "input0": 1, "output0": 1 + n_in}
    vr["constant0"] = vr["output0"] + n_out
    vr["n_modes"] = vr["constant0"] + len(SATELLITE_QUANTITIES)
    vr["state0"] = vr["n_modes"] + 1
    vr["derivative0"] = vr["state0"] + n_x
    return vr


def _state_description(label, omega):
    kind, _, mode = label.partition("_")
    what = "rate of " if kind == "dq" else ""
    if mode in ("translation", "rotation"):
        body = f"the rigid-body {mode} mode (mass-normalized mode shape)"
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
    quantities = "\n".join(f" *   {name} = {getattr(sat, name)!r} {unit}" for name, unit, _ in SATELLITE_QUANTITIES)
    names = lambda items: "{" + ", ".join(_c_string(i) for i in items) + "}"   # noqa: E731
    return f"""/*
 * modal_data.h -- GENERATED by {GENERATION_TOOL} (fmu/native.py); do not edit.
 *
 * Satellite: {sat.name} (SI)
{quantities}
 * Flexible modes: {data['modes']}, default zeta = {data['zeta']!r}
 * Modal data sha256: {data_hash}
 *
 * Blocks j = 0 .. N_BLOCKS-1 (rigid translation, rigid rotation, flexible modes 1, 2, ...):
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
#define FLEXSAT_N_REAL_CONSTANTS {len(SATELLITE_QUANTITIES)}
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

/* the satellite's quantities (SI), informative constants */
static const double flexsat_real_constants[FLEXSAT_N_REAL_CONSTANTS] = {_c_array([getattr(sat, n) for n, _, _ in SATELLITE_QUANTITIES])};

static const char *const flexsat_input_names[FLEXSAT_N_INPUTS] = {names(n for n, _, _ in data['inputs'])};
static const char *const flexsat_output_names[FLEXSAT_N_OUTPUTS] = {names(n for n, _, _ in data['outputs'])};
static const char *const flexsat_constant_names[FLEXSAT_N_REAL_CONSTANTS] = {names(n for n, _, _ in SATELLITE_QUANTITIES)};
static const char *const flexsat_state_names[FLEXSAT_N_STATES] = {names(data['states'])};
static const char *const flexsat_derivative_names[FLEXSAT_N_STATES] = {names(f'der({s})' for s in data['states'])};

#endif
"""


# -- model description ---------------------------------------------------------------------

def _model_description(data, vr, guid, model_identifier):
    sat = data["satellite"]
    n_x = 2 * data["blocks"]
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "2.0",
        "modelName": model_identifier,
        "guid": guid,
        "description": (f"Truncated modal model of a satellite with two flexible booms ({sat.name}, "
                        f"{data['modes']} flexible modes), compiled C: Model Exchange (modal ODE) and "
                        f"Co-Simulation (exact zero-order-hold steps)"),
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

    variables = []          # (attributes, type, type attributes)

    def add(name, value_reference, description, causality, variability, kind="Real", initial=None, **typed):
        attributes = {"name": name, "valueReference": str(value_reference), "description": description,
                      "causality": causality, "variability": variability}
        if initial:
            attributes["initial"] = initial
        variables.append((attributes, kind, {k: v for k, v in typed.items() if v is not None}))
        return len(variables)          # 1-based index

    index = {}
    index["zeta"] = add("zeta", vr["zeta"], ZETA_DESCRIPTION, "parameter", "tunable", initial="exact",
                        unit="1", min="0.0", start=repr(data["zeta"]))
    for k, (name, unit, description) in enumerate(data["inputs"]):
        index[name] = add(name, vr["input0"] + k, description, "input", "continuous", unit=unit, start="0.0")
    for k, (name, unit, description) in enumerate(data["outputs"]):
        index[name] = add(name, vr["output0"] + k, description, "output", "continuous", initial="calculated",
                          unit=unit)
    for k, (name, unit, text) in enumerate(SATELLITE_QUANTITIES):
        index[name] = add(name, vr["constant0"] + k,
                          f"{text} ({unit.replace('.', ' ')}; built into this FMU: {sat.name})",
                          "local", "constant", initial="exact", unit=unit, start=repr(float(getattr(sat, name))))
    index["n_modes"] = add("n_modes", vr["n_modes"], "number of flexible modes kept, in frequency order (built "
                           "into this FMU)", "local", "constant", kind="Integer", initial="exact",
                           start=str(data["modes"]))
    states = data["states"]
    for k, label in enumerate(states):
        index[label] = add(label, vr["state0"] + k, _state_description(label, data["omega"][k // 2]),
                           "local", "continuous", initial="exact", start="0.0", nominal=repr(float(data["nominal"][k])))
    for k, label in enumerate(states):
        index[f"der({label})"] = add(f"der({label})", vr["derivative0"] + k, f"time derivative of {label}",
                                     "local", "continuous", initial="calculated", derivative=str(index[label]))

    units = ET.SubElement(root, "UnitDefinitions")
    used = sorted({t.get("unit") for _, _, t in variables if t.get("unit")})
    for name in used:
        unit = ET.SubElement(units, "Unit", name=name)
        ET.SubElement(unit, "BaseUnit", {k: str(e) for k, e in UNITS[name].items()})
    categories = ET.SubElement(root, "LogCategories")
    ET.SubElement(categories, "Category", name="logStatusError",
                  description="Errors: every fmi2Error, naming the function, the variable and the value "
                              "(on by default)")
    ET.SubElement(categories, "Category", name="logCalls", description="Trace of the FMI calls (debug logging)")
    ET.SubElement(categories, "Category", name="logAll", description="All of the above")
    ET.SubElement(root, "DefaultExperiment", startTime="0.0", stepSize=repr(DEFAULT_STEP))

    model_variables = ET.SubElement(root, "ModelVariables")
    for attributes, kind, typed in variables:
        node = ET.SubElement(model_variables, "ScalarVariable", attributes)
        ET.SubElement(node, kind, typed)

    # -- structure: which knowns each unknown reads
    input_names = [n for n, _, _ in data["inputs"]]
    b, cq, cv = data["b"], data["c_position"], data["c_velocity"]
    omega_sq, omega = data["omega_sq"], data["omega"]

    def output_dependencies(k):
        found = []
        for j in range(data["blocks"]):
            if cq[k, j] != 0:
                found.append(index[states[2 * j]])
            if cv[k, j] != 0:
                found.append(index[states[2 * j + 1]])
        return found

    def derivative_dependencies(k, initial):
        j = k // 2
        if k % 2 == 0:
            return [index[states[k + 1]]]
        found = []
        if omega_sq[j] != 0:
            found.append(index[states[k - 1]])
        if omega[j] != 0:
            found.append(index[states[k]])
        found += [index[input_names[i]] for i in range(len(input_names)) if b[j, i] != 0]
        if initial and omega[j] != 0:
            found.append(index["zeta"])
        return found

    def unknown(parent, position, dependencies):
        ET.SubElement(parent, "Unknown", index=str(position),
                      dependencies=" ".join(str(i) for i in sorted(set(dependencies))))

    structure = ET.SubElement(root, "ModelStructure")
    outputs_node = ET.SubElement(structure, "Outputs")
    for k, (name, _, _) in enumerate(data["outputs"]):
        unknown(outputs_node, index[name], output_dependencies(k))
    derivatives_node = ET.SubElement(structure, "Derivatives")
    for k, label in enumerate(states):
        unknown(derivatives_node, index[f"der({label})"], derivative_dependencies(k, initial=False))
    initial_node = ET.SubElement(structure, "InitialUnknowns")
    initial = [(index[name], output_dependencies(k)) for k, (name, _, _) in enumerate(data["outputs"])]
    initial += [(index[f"der({label})"], derivative_dependencies(k, initial=True)) for k, label in enumerate(states)]
    for position, dependencies in sorted(initial):
        unknown(initial_node, position, dependencies)

    assert len(variables) == vr["derivative0"] + n_x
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


def fmi_headers_dir():
    """fmpy's copy of the FMI 2.0 headers."""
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


def compile_command(compiler, source, output, include=None, extra=()):
    """The command that compiles `source` into the shared library `output`."""
    command = [compiler, "-std=c99", "-O2", "-shared", "-fPIC", "-fvisibility=hidden", "-Wall", "-Wextra",
               *extra]
    if include:
        command.append(f"-I{include}")
    return command + ["-o", str(output), str(source), "-lm"]


def _compile(compiler, sources, output):
    compiler = compiler or os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if not compiler:
        raise NativeBuildError("no C compiler found (set CC): the native FMU's binary is compiled at build time")
    command = compile_command(compiler, sources / SOURCE_NAME, output)
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise NativeBuildError(f"compiling the native FMU failed ({' '.join(command)}): "
                               f"{(result.stderr or result.stdout).strip()}")
    return result.stderr.strip()


def build_native_fmu(satellite=None, modes=10, zeta=1e-3, out_dir=".", stations=(), name=MODEL_IDENTIFIER,
                     compiler=None, nominal_input=NOMINAL_INPUT):
    """Generate, compile and package the native plant FMU.

    Parameters
    ----------
    satellite : statespace.Satellite, optional
        Any unit system (converted to SI); default ATS-D.
    modes : int
        Flexible modes kept (>= 0).
    zeta : float
        Default (start) value of the tunable damping ratio, [0, 1).
    out_dir : str or Path
        Output folder (created).
    stations : sequence of statespace.Station
        Extra outputs; positions in m (the FMU is SI).
    name : str
        modelIdentifier and file stem; must contain ``native`` and be a C identifier.
    compiler : str, optional
        C compiler (default ``$CC``, else ``cc``).
    nominal_input : float
        The input magnitude (N, N m) that sets the states' nominal values (Model Exchange:
        importers derive each state's absolute tolerance from them, abstol = tolerance * nominal).
        Default 1e-3, the scale of the ATS-D microthruster and attitude torques.

    Returns
    -------
    Path
        The written ``<name>.fmu``.
    """
    from statespace import Satellite

    if not (isinstance(name, str) and name.isidentifier() and name.isascii() and "native" in name):
        raise ValueError(f"name must be a C identifier containing 'native', got {name!r}")
    satellite = Satellite.ats_d() if satellite is None else satellite
    stations = tuple(stations)
    data = _modal_data(satellite, modes, zeta, stations, nominal_input)
    vr = _layout(data)
    data_hash = _data_hash(data)
    template = TEMPLATE.read_bytes()
    guid_digest = hashlib.sha256(data_hash.encode() + name.encode() + template).digest()
    guid = "{" + str(uuid.UUID(bytes=guid_digest[:16], version=4)) + "}"
    header = _header(data, vr, guid, name, data_hash)
    description = _model_description(data, vr, guid, name)
    platform_name, extension = _platform()

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / f"{name}.fmu"
    with tempfile.TemporaryDirectory(prefix="flexsat_native_") as tmp:
        root = Path(tmp)
        sources = root / "sources"
        sources.mkdir()
        (sources / SOURCE_NAME).write_bytes(template)
        (sources / HEADER_NAME).write_text(header)
        for header_name in FMI_HEADERS:
            (sources / header_name).write_bytes(fmi_header(header_name))
        binaries = root / "binaries" / platform_name
        binaries.mkdir(parents=True)
        _compile(compiler, sources, binaries / f"{name}{extension}")
        (root / "modelDescription.xml").write_bytes(description)
        partial = target.with_name(target.name + ".partial")
        with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as archive:
            for path in sorted(p for p in root.rglob("*") if p.is_file()):
                archive.write(path, path.relative_to(root).as_posix())
        os.replace(partial, target)
    return target


# -- command line -----------------------------------------------------------------------------

def _station(text):
    from statespace import Station
    parts = text.split(":")
    if len(parts) not in (3, 4):
        raise argparse.ArgumentTypeError(f"station {text!r}: expected NAME:QUANTITY:POSITION[:BOOM]")
    try:
        position = float(parts[2])
        boom = int(parts[3]) if len(parts) == 4 else 1
        return Station(parts[0], parts[1], position, boom)
    except ValueError as error:
        raise argparse.ArgumentTypeError(f"station {text!r}: {error}") from None


class _OneLineParser(argparse.ArgumentParser):
    def error(self, message):
        print(f"error: {message}", file=sys.stderr)
        sys.exit(2)


def add_arguments(parser, out=True):
    """Add the native build's options to `parser`.

    With ``out=False`` only the native-specific ones (``--satellite``, ``--modes``, ``--zeta``,
    ``--station``, ``--nominal-input``, ``--name``), for a parser that already has ``--out`` and
    ``--cc`` (``python -m fmu build --native``); `run` reads ``args.out`` and ``args.cc``.
    """
    if out:
        parser.add_argument("--out", required=True, metavar="DIR", help="output folder (created)")
        parser.add_argument("--cc", metavar="COMPILER", help="C compiler (default: $CC or cc)")
    parser.add_argument("--satellite", metavar="FILE.toml", help="satellite description (default: ATS-D)")
    parser.add_argument("--modes", type=int, default=10, metavar="N", help="flexible modes kept (default 10)")
    parser.add_argument("--zeta", type=float, default=1e-3, metavar="Z",
                        help="default damping ratio of every flexible mode, [0, 1) (tunable; default 0.001)")
    parser.add_argument("--station", type=_station, action="append", default=[],
                        metavar="NAME:QUANTITY:POSITION[:BOOM]",
                        help="extra output: QUANTITY displacement (POSITION u from the centre of mass, m) or "
                             "bending_moment (POSITION z from the root of BOOM 1 or 2, m); repeatable")
    parser.add_argument("--nominal-input", type=float, default=NOMINAL_INPUT, metavar="U",
                        help="input magnitude (N, N m) behind the states' nominal values, which importers use "
                             f"for absolute tolerances in Model Exchange (default {NOMINAL_INPUT:g})")
    parser.add_argument("--name", default=MODEL_IDENTIFIER,
                        help=f"modelIdentifier and file stem, must contain 'native' (default {MODEL_IDENTIFIER})")
    return parser


def run(args):
    """Build from parsed `args`; print the path; return the exit status."""
    from statespace import Satellite
    try:
        satellite = Satellite.from_toml(args.satellite) if args.satellite else Satellite.ats_d()
        path = build_native_fmu(satellite, modes=args.modes, zeta=args.zeta, out_dir=args.out,
                                stations=args.station, name=args.name, compiler=getattr(args, "cc", None),
                                nominal_input=args.nominal_input)
    except (NativeBuildError, OSError, ValueError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    print(path)
    return 0


def main(argv=None):
    """``python -m fmu.native --out DIR [--satellite FILE.toml] [--modes N] [--zeta Z] ...``"""
    parser = add_arguments(_OneLineParser(
        prog="python -m fmu.native",
        description="Build the Python-free plant FMU (FMI 2.0 Model Exchange and Co-Simulation, compiled C)."))
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
