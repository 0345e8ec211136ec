"""The native plant as an FMI 3.0 FMU (fmu/native.py ``fmi_version=3``, fmu/native/flexsat_native_plant_fmi3.c).

Compared with what, to what tolerance:

- schema and semantics: `fmpy.validation.validate_fmu` (fmpy's FMI 3.0 XSD and its model-structure
  checks) reports no problem, for ATS-D and a general satellite (examples/four_booms_3d.toml);
- consistency checks against the FMI 2.0 build of the same satellite: the same variables (names,
  value references, causality, variability, units, display units, bounds, start and nominal values,
  dependencies; plus FMI 3.0's independent ``time``), the same generated modal_data.h but for the
  GUID, and fmpy's Co-Simulation on a piecewise-constant signal on every input equal to the FMI 2.0
  build's to 1e-15 relative on every output (measured: 0, bit for bit), also with n_modes < N;
- independent references: Co-Simulation against python-control's ``forced_response`` of the exact
  zero-order-hold discretization (1e-10 relative, as the FMI 2.0 tests); Model Exchange derivatives at
  a set state against ``A x + B u`` of `statespace.plant` (rtol 1e-13) and equal to the FMI 2.0 FMU's
  to the bit; fmpy's Model Exchange simulation (CVode, rtol 1e-10) within 1e-7 of the Co-Simulation;
- bad requests (zeta = 1.5, n_modes out of range, eventModeUsed, unsupported functions, wrong
  sequence, wrong nValues) are fmi3Error with a logged message naming them, never a crash; every
  function of the standard's fmi3Functions.h is exported;
- the shipped sources compile with gcc (and clang where installed) under -Wall -Wextra -pedantic
  -Werror, also with an FMI3_FUNCTION_PREFIX and without mutable static data; the C host
  fmu/native/host_fmi3.c runs the binary with no Python (against python-control and A x + B u) and
  runs clean under valgrind (in CI a missing valgrind fails instead of skipping).
"""

import ctypes
import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import control
import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy import extract, read_model_description, simulate_fmu  # noqa: E402
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.fmi2 import FMU2Model  # noqa: E402
from fmpy.fmi3 import FMU3Model, FMU3Slave, fmi3Float64  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

from fmu.native import build_native_fmu, load_satellite  # noqa: E402
from statespace import Satellite, discretize, plant  # noqa: E402
from statespace.general_plant import general_plant  # noqa: E402
from statespace.signals import INPUTS, OUTPUTS  # noqa: E402

from conftest import missing_tool, require_tool  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
HOST_SOURCE = REPO / "fmu" / "native" / "host_fmi3.c"
FOUR_BOOMS = REPO / "examples" / "four_booms_3d.toml"
GENERAL_MODES = 6
FMI_ERROR = 3
OUTPUT_NAMES = list(OUTPUTS)
INPUT_NAMES = list(INPUTS)
CC = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
PLATFORM = "x86_64-linux"
LIBRARY = f"binaries/{PLATFORM}/flexsat_native_plant_fmi3.so"


def _need_cc():
    if CC is None:
        missing_tool("no C compiler (cc): the native FMU is compiled at build time")


# -- fixtures ---------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def fmu3(tmp_path_factory):
    """ATS-D, FMI 3.0, built by the documented command in a separate process."""
    _need_cc()
    out = tmp_path_factory.mktemp("fmi3")
    result = subprocess.run([sys.executable, "-m", "fmu", "build", "--native", "--fmi", "3", "--out", str(out)],
                            cwd=REPO, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines() == [str(out / "flexsat_native_plant_fmi3.fmu")]
    assert "controller and thruster FMUs are FMI 2.0 only" in result.stderr
    return out / "flexsat_native_plant_fmi3.fmu"


@pytest.fixture(scope="module")
def fmu2(tmp_path_factory):
    """ATS-D, FMI 2.0, the same build inputs."""
    _need_cc()
    return build_native_fmu(out_dir=tmp_path_factory.mktemp("fmi2"))


@pytest.fixture(scope="module")
def general(tmp_path_factory):
    """four_booms_3d.toml, 6 modes: (FMI 2.0 FMU, FMI 3.0 FMU, SI satellite)."""
    _need_cc()
    satellite = load_satellite(FOUR_BOOMS)
    out = tmp_path_factory.mktemp("general")
    two = build_native_fmu(satellite, modes=GENERAL_MODES, out_dir=out)
    three = build_native_fmu(satellite, modes=GENERAL_MODES, out_dir=out, fmi_version=3)
    assert (two.name, three.name) == ("flexsat_native_plant.fmu", "flexsat_native_plant_fmi3.fmu")
    return two, three, satellite.to_si()


@pytest.fixture(scope="module")
def ats_d_plant():
    return plant(Satellite.ats_d().to_si(), modes=10, zeta=1e-3)


@pytest.fixture(scope="module")
def description3(fmu3):
    return read_model_description(str(fmu3))


@pytest.fixture(scope="module")
def description2(fmu2):
    return read_model_description(str(fmu2))


@pytest.fixture(scope="module")
def unzipped3(fmu3, tmp_path_factory):
    return Path(extract(str(fmu3), unzipdir=str(tmp_path_factory.mktemp("unzipped3"))))


@pytest.fixture(scope="module")
def vr(description3):
    return {v.name: v.valueReference for v in description3.modelVariables}


class Log:
    """An fmi3 logMessage callback that records (status, category, message)."""

    def __init__(self):
        self.messages = []

    def __call__(self, environment, status, category, message):
        self.messages.append((status, category.decode(), message.decode()))

    def errors(self):
        return [m for s, _, m in self.messages if s == FMI_ERROR]


@pytest.fixture
def open_instance(unzipped3, description3):
    """open_instance("cs"|"me", **instantiate options) -> (fmu, log); freed at the end of the test."""
    opened = []

    def open_(kind="cs", **options):
        cls = FMU3Slave if kind == "cs" else FMU3Model
        fmu = cls(guid=description3.guid, unzipDirectory=str(unzipped3),
                  modelIdentifier=description3.coSimulation.modelIdentifier, instanceName="instance")
        log = Log()
        fmu.instantiate(logMessage=log, **options)
        opened.append(fmu)
        return fmu, log

    yield open_
    for fmu in opened:
        fmu.freeInstance()


def expect_error(call, *args):
    with pytest.raises(FMICallException) as caught:
        call(*args)
    assert caught.value.status == FMI_ERROR
    return caught.value


def piecewise_constant(names, dt, steps):
    """A different piecewise-constant signal on every input (steps, pulses, a sampled sine), as fmpy's input
    table (a step at every t_k: the value before, then the value held after) and as an array (inputs, t)."""
    t = np.arange(steps + 1) * dt
    u = np.empty((len(names), t.size))
    for i in range(len(names)):
        scale = 1e-3 * (1 + 0.37 * i)
        pulse = np.where((t >= 1 + 3 * i) & (t < 40 + 5 * i), scale, 0.0)
        u[i] = pulse - np.where(t >= 60 + 7 * i, 0.5 * scale, 0.0) + 0.3 * scale * np.sin(0.05 * (i + 1) * t)
    rows = [(t[0], *u[:, 0])]
    for k in range(1, steps + 1):
        rows.append((t[k], *u[:, k - 1]))
        rows.append((t[k], *u[:, k]))
    return t, u, np.array(rows, dtype=[("time", float)] + [(n, float) for n in names])


def signals(description):
    inputs = [v.name for v in description.modelVariables if v.causality == "input"]
    outputs = [v.name for v in description.modelVariables if v.causality == "output"]
    return inputs, outputs


def simulate(path, kind, dt, steps, inputs, outputs, **options):
    t, u, table = piecewise_constant(inputs, dt, steps)
    extra = dict(solver="CVode", relative_tolerance=1e-10, record_events=False) if kind == "ModelExchange" else {}
    extra.update(options)
    result = simulate_fmu(str(path), fmi_type=kind, start_time=0.0, stop_time=float(t[-1]), output_interval=dt,
                          input=table, output=outputs, **extra)
    assert len(result) == steps + 1, "truncated result"
    np.testing.assert_allclose(result["time"], t, rtol=0, atol=1e-9 * max(1.0, t[-1]))
    return t, u, result


def relative_differences(result, other, names):
    """max |a - b| / max |b| per output (an output that is 0 throughout: max |a - b|)."""
    return {n: float(np.max(np.abs(result[n] - other[n])) / (np.max(np.abs(other[n])) or 1.0)) for n in names}


# -- the model description ---------------------------------------------------------------------------

def test_validate_fmu_reports_no_problem(fmu3, general):
    for path in (fmu3, general[1]):
        assert read_model_description(str(path)).fmiVersion == "3.0"
        assert validate_fmu(str(path)) == []


def test_zip_layout_and_interfaces(fmu3, description3):
    names = zipfile.ZipFile(fmu3).namelist()
    assert LIBRARY in names                                  # FMI 3.0 platform tuple
    assert not any(n.startswith("binaries/linux64") for n in names)
    for source in ("flexsat_native_plant_fmi3.c", "flexsat_native_plant_core.h", "modal_data.h",
                   "fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h", "buildDescription.xml"):
        assert f"sources/{source}" in names
    with zipfile.ZipFile(fmu3) as archive:
        for header in ("fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h"):   # the standard's
            text = archive.read(f"sources/{header}").decode()
            assert "Modelica Association" in text and "2-Clause BSD License" in text
    me, cs = description3.modelExchange, description3.coSimulation
    assert me.modelIdentifier == cs.modelIdentifier == "flexsat_native_plant_fmi3"
    assert cs.canHandleVariableCommunicationStepSize and not cs.hasEventMode
    assert not cs.providesIntermediateUpdate and not cs.mightReturnEarlyFromDoStep
    for interface in (me, cs):
        assert interface.canGetAndSetFMUstate and interface.canSerializeFMUstate     # fmpy spells them so
    (build,) = description3.buildConfigurations
    assert build.sourceFileSets[0].sourceFiles == ["flexsat_native_plant_fmi3.c"]
    assert description3.numberOfContinuousStates == 24
    assert description3.generationTool.startswith("flexsat ") and "(fmu.native)" in description3.generationTool
    experiment = description3.defaultExperiment
    assert (experiment.startTime, experiment.stopTime, experiment.stepSize) == ("0.0", "1000.0", "0.1")
    assert re.fullmatch(r"\{[0-9a-f]{8}-[0-9a-f]{4}-8[0-9a-f]{3}-[89ab][0-9a-f]{3}-[0-9a-f]{12}\}",
                        description3.guid)


FMI3_TYPES = {"Real": "Float64", "Integer": "Int32"}
COMPARED = ("valueReference", "description", "causality", "variability", "initial", "unit", "displayUnit",
            "min", "max", "start", "nominal")


def _same_variables(two, three):
    time, *rest = three.modelVariables
    assert (time.name, time.causality, time.variability, time.type, time.unit) == \
        ("time", "independent", "continuous", "Float64", "s")
    assert time.valueReference == max(v.valueReference for v in two.modelVariables) + 1
    assert [v.name for v in rest] == [v.name for v in two.modelVariables]
    for v2, v3 in zip(two.modelVariables, rest):
        assert FMI3_TYPES[v2.type] == v3.type, v2.name
        for attribute in COMPARED:
            assert getattr(v2, attribute) == getattr(v3, attribute), (v2.name, attribute)
        assert (v2.derivative and v2.derivative.name) == (v3.derivative and v3.derivative.name), v2.name
    units = lambda d: {(u.name, tuple((x.name, x.factor) for x in u.displayUnits)) for u in d.unitDefinitions}  # noqa
    assert units(three) - units(two) <= {("s", ())} and units(two) <= units(three)

    def structure(description, kind):
        return [(u.variable.name, sorted(d.name for d in u.dependencies)) for u in getattr(description, kind)]
    for kind in ("outputs", "derivatives"):
        assert structure(two, kind) == structure(three, kind), kind
    assert sorted(structure(two, "initialUnknowns")) == sorted(structure(three, "initialUnknowns"))


def test_same_variables_units_bounds_and_dependencies_as_the_fmi2_build(description2, description3, general):
    _same_variables(description2, description3)
    _same_variables(*(read_model_description(str(p)) for p in general[:2]))


def test_built_from_the_same_generated_modal_data(fmu2, fmu3, description2, description3):
    headers = [zipfile.ZipFile(p).read("sources/modal_data.h").decode() for p in (fmu2, fmu3)]
    assert f'#define FLEXSAT_GUID "{description3.guid}"' in headers[1]
    assert description2.guid != description3.guid

    def modal_data(text):
        return [line for line in text.splitlines()
                if not line.startswith(("#define FLEXSAT_GUID ", "#define FLEXSAT_MODEL_IDENTIFIER "))]
    assert modal_data(headers[0]) == modal_data(headers[1])
    assert "static const double flexsat_omega[" in headers[1]


def test_guid_is_reproducible_and_differs_from_the_fmi2_build(fmu3, description3, tmp_path):
    again = build_native_fmu(out_dir=tmp_path / "again", fmi_version=3)
    other = build_native_fmu(out_dir=tmp_path / "other", fmi_version=3, nominal_input=2e-3)
    tokens = [read_model_description(str(p)).guid for p in (again, other)]
    assert tokens[0] == description3.guid != tokens[1]


# -- Co-Simulation: the FMI 2.0 build and python-control ----------------------------------------------

@pytest.mark.parametrize("dt, steps", [(0.1, 2000), (50.0, 40)])
def test_co_simulation_equals_the_fmi2_build(fmu2, fmu3, description3, dt, steps):
    inputs, outputs = signals(description3)
    _, _, three = simulate(fmu3, "CoSimulation", dt, steps, inputs, outputs)
    _, _, two = simulate(fmu2, "CoSimulation", dt, steps, inputs, outputs)
    differences = relative_differences(three, two, outputs)
    assert max(differences.values()) <= 1e-15, differences
    assert all(np.max(np.abs(two[n])) > 0 for n in outputs)     # every output is driven


def test_general_satellite_co_simulation_equals_the_fmi2_build(general):
    two_path, three_path, sat = general
    inputs, outputs = signals(read_model_description(str(three_path)))
    assert len(inputs) == len(general_plant(sat, modes=GENERAL_MODES).input_labels)
    _, _, three = simulate(three_path, "CoSimulation", 0.2, 1000, inputs, outputs)
    _, _, two = simulate(two_path, "CoSimulation", 0.2, 1000, inputs, outputs)
    differences = relative_differences(three, two, outputs)
    assert max(differences.values()) <= 1e-15, differences


@pytest.mark.parametrize("n_modes", [0, 3])
def test_co_simulation_with_fewer_modes_equals_the_fmi2_build(fmu2, fmu3, description3, n_modes):
    inputs, outputs = signals(description3)
    _, _, three = simulate(fmu3, "CoSimulation", 0.1, 1000, inputs, outputs, start_values={"n_modes": n_modes})
    _, _, two = simulate(fmu2, "CoSimulation", 0.1, 1000, inputs, outputs, start_values={"n_modes": n_modes})
    _, _, full = simulate(fmu3, "CoSimulation", 0.1, 1000, inputs, outputs)
    assert max(relative_differences(three, two, outputs).values()) <= 1e-15
    assert max(relative_differences(three, full, outputs).values()) > 1e-6     # the modes were dropped


def test_co_simulation_matches_python_control(fmu3, description3, ats_d_plant):
    inputs, outputs = signals(description3)
    dt = 0.1
    t, u, result = simulate(fmu3, "CoSimulation", dt, 2000, inputs, outputs)
    reference = control.forced_response(discretize(ats_d_plant, dt), T=t, U=u).outputs
    errors = {n: float(np.max(np.abs(result[n] - reference[k])) / np.max(np.abs(reference[k])))
              for k, n in enumerate(outputs)}
    assert max(errors.values()) < 1e-10, errors


# -- Model Exchange --------------------------------------------------------------------------------

def _derivatives_at(fmu, set_inputs, u, x):
    set_inputs(u)
    fmu.exitInitializationMode()
    fmu.enterContinuousTimeMode()
    n = len(x)
    states = (fmi3Float64 * n)(*x)
    fmu.setContinuousStates(states, n)
    buffer = (fmi3Float64 * n)()
    if isinstance(fmu, FMU3Model):
        fmu.getContinuousStateDerivatives(buffer, n)
    else:
        fmu.getDerivatives(buffer, n)
    return np.array(buffer[:])


def test_model_exchange_derivatives_are_a_x_plus_b_u(open_instance, vr, ats_d_plant, fmu2, description2, tmp_path):
    fmu, log = open_instance("me")
    assert fmu.getNumberOfContinuousStates() == 24 and fmu.getNumberOfEventIndicators() == 0
    fmu.enterInitializationMode(startTime=0.0)
    u = np.array([1e-3, -2e-4, 5e-4])
    x = np.linspace(-1e-4, 2e-4, 24)
    dx = _derivatives_at(fmu, lambda u: fmu.setFloat64([vr[n] for n in INPUT_NAMES], list(u)), u, x)
    np.testing.assert_allclose(dx, np.asarray(ats_d_plant.A) @ x + np.asarray(ats_d_plant.B) @ u,
                               rtol=1e-13, atol=1e-22)
    nominals = (fmi3Float64 * 24)()
    fmu.getNominalsOfContinuousStates(nominals, 24)
    assert not np.all(np.array(nominals[:]) == 1.0)
    # the FMI 2.0 FMU's derivatives at the same state: the same code, the same doubles
    unzipped2 = extract(str(fmu2), unzipdir=str(tmp_path / "two"))
    model2 = FMU2Model(guid=description2.guid, unzipDirectory=unzipped2, modelIdentifier="flexsat_native_plant",
                       instanceName="two")
    model2.instantiate()
    try:
        model2.setupExperiment(startTime=0.0)
        model2.enterInitializationMode()
        dx2 = _derivatives_at(model2, lambda u: model2.setReal([vr[n] for n in INPUT_NAMES], list(u)), u, x)
    finally:
        model2.freeInstance()
    assert np.array_equal(dx, dx2)
    assert log.errors() == []


def test_model_exchange_simulation_is_close_to_co_simulation(fmu3, description3):
    # CVode at rtol 1e-10 (absolute tolerance 1e-10 x each state's nominal value); measured: 4e-9 relative
    inputs, outputs = signals(description3)
    _, _, me = simulate(fmu3, "ModelExchange", 0.5, 400, inputs, outputs)
    _, _, cs = simulate(fmu3, "CoSimulation", 0.5, 400, inputs, outputs)
    differences = relative_differences(me, cs, outputs)
    assert max(differences.values()) < 1e-7, differences


def test_model_exchange_rules(open_instance, vr):
    fmu, log = open_instance("me")
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    assert fmu.updateDiscreteStates() == (False, False, False, False, False, 0.0)
    fmu.enterContinuousTimeMode()
    assert fmu.completedIntegratorStep() == (False, False)
    fmu.setTime(2.5)
    assert fmu.getFloat64([vr["time"]]) == [2.5]
    expect_error(fmu.setFloat64, [vr["zeta"]], [0.01])     # tunable: not in continuous-time mode
    assert any("zeta is a tunable parameter" in m for m in log.errors())
    bad = (fmi3Float64 * 24)(*([0.0] * 3 + [float("nan")] + [0.0] * 20))
    fmu.reset()
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    fmu.enterContinuousTimeMode()
    expect_error(fmu.setContinuousStates, bad, 24)
    assert any("continuousStates[3] (dq_rotation) = nan must be a finite number" in m for m in log.errors())


# -- bad requests --------------------------------------------------------------------------------------

@pytest.mark.parametrize("kind", ["cs", "me"])
def test_bad_zeta_is_an_error_naming_it(open_instance, vr, kind):
    fmu, log = open_instance(kind)
    expect_error(fmu.setFloat64, [vr["zeta"]], [1.5])
    assert log.errors() == ["fmi3SetFloat64: zeta = 1.5 out of range [0, 1) (value not taken)"]


@pytest.mark.parametrize("value", [11, -1])
def test_n_modes_out_of_range_is_an_error_naming_it(open_instance, vr, value):
    fmu, log = open_instance()
    fmu.enterInitializationMode(startTime=0.0)
    expect_error(fmu.setInt32, [vr["n_modes"]], [value])
    (message,) = log.errors()
    assert message.startswith(f"fmi3SetInt32: n_modes = {value} out of range 0 .. 10")


@pytest.mark.parametrize("start_values, text", [({"zeta": 1.5}, "zeta = 1.5 out of range [0, 1)"),
                                                ({"n_modes": 12}, "n_modes = 12 out of range 0 .. 10")])
def test_simulate_fmu_with_a_bad_parameter_raises_an_error_with_its_message(fmu3, start_values, text):
    log = Log()
    with pytest.raises(FMICallException) as caught:
        simulate_fmu(str(fmu3), fmi_type="CoSimulation", stop_time=1.0, start_values=start_values,
                     logger=log)
    assert caught.value.status == FMI_ERROR
    assert any(text in m for m in log.errors()), log.messages


@pytest.mark.parametrize("options, text", [({"eventModeUsed": True}, "no event mode in Co-Simulation"),
                                           ({"requiredIntermediateVariables": [0]}, "provides no intermediate update")])
def test_event_mode_and_intermediate_variables_are_refused_at_instantiation(unzipped3, description3, options, text):
    fmu = FMU3Slave(guid=description3.guid, unzipDirectory=str(unzipped3), modelIdentifier="flexsat_native_plant_fmi3",
                    instanceName="x")
    log = Log()
    with pytest.raises(Exception, match="Failed to instantiate"):
        fmu.instantiate(logMessage=log, **options)
    assert len(log.errors()) == 1 and text in log.errors()[0]


def test_wrong_token_is_refused_with_a_message(unzipped3, description3):
    fmu = FMU3Slave(guid="{00000000-0000-8000-8000-000000000000}", unzipDirectory=str(unzipped3),
                    modelIdentifier="flexsat_native_plant_fmi3", instanceName="x")
    log = Log()
    with pytest.raises(Exception, match="Failed to instantiate"):
        fmu.instantiate(logMessage=log)
    assert any("does not match this FMU's" in m for m in log.errors())


def test_unsupported_functions_and_bad_calls_are_errors_with_a_message(open_instance, vr):
    fmu, log = open_instance()
    calls = [
        (lambda: fmu.getFloat64([vr["attitude"]]), "not allowed in instantiated"),
        (lambda: fmu.setFloat64([vr["attitude"]], [1.0]), "attitude is computed by the FMU"),
        (lambda: fmu.setFloat64([vr["time"]], [1.0]), "time is the independent variable"),
        (lambda: fmu.setFloat64([vr["n_modes"]], [3.0]), "n_modes is an Int32 parameter"),
        (lambda: fmu.setFloat64([vr["body_inertia"]], [1.0]), "body_inertia is a constant built into the generated"),
        (lambda: fmu.setBoolean([0], [True]), "this FMU has no Boolean variables"),
        (lambda: fmu.setString([0], ["text"]), "this FMU has no String variables"),
        (lambda: fmu.setFloat64([vr["zeta"]], [0.1, 0.2]), "nValues = 2, expected nValueReferences = 1"),
        (lambda: fmu.enterConfigurationMode(), "no structural parameters"),
        (lambda: fmu.enterStepMode(), "not allowed in"),
        (lambda: fmu.getClock([0]), "this FMU has no clocks"),
        (lambda: fmu.getDirectionalDerivative([vr["attitude"]], [vr["torque"]], [1.0]),
         "providesDirectionalDerivatives = false"),
    ]
    for call, text in calls:
        fmu.reset()
        expect_error(call)
        assert text in log.errors()[-1], (text, log.errors()[-1])
    fmu.reset()
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    expect_error(fmu.doStep, 0.0, 1e200)
    assert "is too large: the exact zero-order hold" in log.errors()[-1]
    fmu.doStep(0.0, 0.1)       # the overflow left the instance as it was (not the error state)
    expect_error(fmu.doStep, 0.1, 0.0)
    assert "communicationStepSize = 0 must be a finite number > 0" in log.errors()[-1]


def standard_functions():
    """The names of every function fmi3Functions.h (the standard's header, fmpy's copy) declares: 75."""
    header = (Path(fmpy.__file__).parent / "c-code" / "fmi3Functions.h").read_text()
    return set(re.findall(r"^#define (fmi3\w+)\s+fmi3FullName\(\1\)", header, re.M))


def test_every_function_of_the_standard_is_exported(unzipped3):
    names = standard_functions()
    assert len(names) == 75
    library = ctypes.CDLL(str(unzipped3 / LIBRARY))
    missing = [name for name in names if not hasattr(library, name)]
    assert missing == []


# -- FMU state --------------------------------------------------------------------------------------

def test_co_simulation_state_round_trips_bitwise(open_instance, vr, description3):
    inputs, outputs = signals(description3)
    refs = [vr[n] for n in outputs]

    def started():
        fmu, _ = open_instance()
        fmu.enterInitializationMode(startTime=0.0)
        fmu.setFloat64([vr[n] for n in inputs], [1e-3, 2e-4, -5e-4])
        fmu.exitInitializationMode()
        for k in range(50):
            fmu.doStep(k * 0.1, 0.1)
        return fmu

    fmu = started()
    state = fmu.getFMUState()
    serialized = fmu.serializeFMUState(state)
    after = [fmu.doStep(5.0 + k * 0.1, 0.1) and fmu.getFloat64(refs) for k in range(20)][-1]
    fmu.setFMUState(state)
    again = [fmu.doStep(5.0 + k * 0.1, 0.1) and fmu.getFloat64(refs) for k in range(20)][-1]
    fmu.freeFMUState(state)
    other, _ = open_instance()
    restored = other.deserializeFMUState(serialized)
    other.setFMUState(restored)
    elsewhere = [other.doStep(5.0 + k * 0.1, 0.1) and other.getFloat64(refs) for k in range(20)][-1]
    other.freeFMUState(restored)
    assert after == again == elsewhere


# -- C: compilers, a host without Python, valgrind -----------------------------------------------------

def _compilers():
    found = [CC] if CC else []
    clang = shutil.which("clang")
    return found + ([clang] if clang and clang not in found else [])


def test_sources_compile_without_warnings(unzipped3, tmp_path):
    compilers = _compilers()
    if not compilers:
        missing_tool("no C compiler (cc)")
    sources = unzipped3 / "sources"
    for compiler in compilers:
        for source, extra in ((sources / "flexsat_native_plant_fmi3.c", ["-shared", "-fPIC"]),
                              (HOST_SOURCE, [f"-I{sources}"])):
            command = [compiler, "-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic", "-Werror", *extra,
                       "-o", str(tmp_path / f"{Path(compiler).name}_{source.stem}"), str(source), "-ldl", "-lm"]
            result = subprocess.run(command, capture_output=True, text=True)
            assert result.returncode == 0 and result.stderr == "", (command, result.stderr)


def test_sources_compile_with_a_function_prefix_and_hold_no_mutable_static_data(unzipped3, tmp_path):
    if CC is None:
        missing_tool("no C compiler (cc)")
    obj = tmp_path / "plant.o"
    command = [CC, "-std=c99", "-O2", "-c", "-fPIC", "-Wall", "-Wextra", "-pedantic", "-Werror",
               "-DFMI3_FUNCTION_PREFIX=flexsat_native_plant_fmi3_", "-o", str(obj),
               str(unzipped3 / "sources" / "flexsat_native_plant_fmi3.c")]
    result = subprocess.run(command, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    nm, size = require_tool("nm"), require_tool("size")
    symbols = subprocess.run([nm, "--defined-only", str(obj)], capture_output=True, text=True).stdout
    exported = {line.split()[2] for line in symbols.splitlines() if line.split()[1] == "T"}
    assert exported == {f"flexsat_native_plant_fmi3_{name}" for name in standard_functions()}
    sections = subprocess.run([size, "-A", str(obj)], capture_output=True, text=True).stdout
    sizes = dict(re.findall(r"^(\.\S+)\s+(\d+)", sections, re.M))
    writable = {name: int(n) for name, n in sizes.items()
                if name.startswith((".data", ".bss")) and not name.startswith(".data.rel.ro") and int(n)}
    assert writable == {}, f"mutable static data: {writable}"


@pytest.fixture(scope="module")
def host(unzipped3, tmp_path_factory):
    if CC is None:
        missing_tool("no C compiler (cc)")
    exe = tmp_path_factory.mktemp("host3") / "host_fmi3"
    command = [CC, "-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic", "-Werror", f"-I{unzipped3 / 'sources'}",
               "-o", str(exe), str(HOST_SOURCE), "-ldl", "-lm"]
    result = subprocess.run(command, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    return exe


def host_commands(unzipped3, description3, vr):
    library, token = str(unzipped3 / LIBRARY), description3.guid
    return {
        "run": ["run", library, token, "1000", "0.1", str(vr["torque"]), "3", str(vr["attitude"]), "7"],
        "me": ["me", library, token, "24"],
        "errors": ["errors", library, token, str(vr["n_modes"])],
        "cycles": ["cycles", library, token, "200"],
    }


def host_inputs(t):
    """host_fmi3.c's inputs at the step starts `t`."""
    torque = np.where((t >= 1) & (t < 51), 1e-3, np.where((t >= 51) & (t < 101), -1e-3, 0.0))
    return np.vstack([torque, np.where(t >= 30, 5e-4, 0.0), 2e-3 * np.sin(2 * 3.141592653589793 * 0.05 * t)])


def test_c_host_runs_the_binary_without_python(host, unzipped3, description3, vr, ats_d_plant):
    commands = host_commands(unzipped3, description3, vr)
    result = subprocess.run([str(host), *commands["run"]], env={}, capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    rows = np.array([[float(v) for v in line.split()[1:]] for line in result.stdout.splitlines()])
    assert rows.shape == (1000, 8)
    dt = 0.1
    t = np.arange(1001) * dt
    reference = control.forced_response(discretize(ats_d_plant, dt), T=t, U=host_inputs(t)).outputs[:, 1:]
    np.testing.assert_allclose(rows[:, 0], t[1:], rtol=1e-12)
    errors = np.max(np.abs(rows[:, 1:].T - reference), axis=1) / np.max(np.abs(reference), axis=1)
    assert np.max(errors) < 1e-10, errors

    result = subprocess.run([str(host), *commands["me"]], env={}, capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    dx_line, round_trip = result.stdout.splitlines()
    dx = np.array([float(v) for v in dx_line.split()[1:]])
    x, u = 1e-5 * np.arange(1, 25), np.full(3, 1e-3)
    np.testing.assert_allclose(dx, np.asarray(ats_d_plant.A) @ x + np.asarray(ats_d_plant.B) @ u,
                               rtol=1e-13, atol=1e-22)
    assert round_trip == "round_trip 1"


def test_c_host_bad_requests_are_refused_with_one_message_each(host, unzipped3, description3, vr):
    commands = host_commands(unzipped3, description3, vr)
    result = subprocess.run([str(host), *commands["errors"]], env={}, capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.strip() == "refused 15 of 15 errors_logged 14"    # the NULL instance logs nothing


@pytest.mark.parametrize("command", ["run", "me", "errors", "cycles"])
def test_valgrind_reports_no_leak_and_no_invalid_access(host, unzipped3, description3, vr, command):
    args = [require_tool("valgrind"), "--leak-check=full", "--show-leak-kinds=all", "--error-exitcode=99",
            "--errors-for-leak-kinds=definite,indirect", str(host), *host_commands(unzipped3, description3, vr)[command]]
    result = subprocess.run(args, env={}, capture_output=True, text=True, timeout=600)
    report = result.stderr
    assert result.returncode == 0, report[-3000:]
    assert "ERROR SUMMARY: 0 errors from 0 contexts" in report
    assert "All heap blocks were freed -- no leaks are possible" in report, report[-3000:]


# -- the command line and the API ---------------------------------------------------------------------

def test_fmi_option_needs_native_and_a_known_version(tmp_path):
    result = subprocess.run([sys.executable, "-m", "fmu", "build", "--fmi", "3", "--out", str(tmp_path / "x")],
                            cwd=REPO, capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and "--fmi 3 applies only with --native" in result.stderr
    assert not (tmp_path / "x").exists()
    result = subprocess.run([sys.executable, "-m", "fmu", "build", "--native", "--fmi", "4", "--out",
                             str(tmp_path / "y")], cwd=REPO, capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and "--fmi" in result.stderr and len(result.stderr.splitlines()) == 1
    with pytest.raises(ValueError, match="fmi_version must be 2 .* or 3 .*, got 4"):
        build_native_fmu(out_dir=tmp_path / "z", fmi_version=4)
    assert not (tmp_path / "z").exists()


def test_fmu_native_command_builds_fmi3_with_options(tmp_path):
    result = subprocess.run([sys.executable, "-m", "fmu.native", "--fmi", "3", "--out", str(tmp_path), "--modes",
                             "4", "--zeta", "0.02", "--name", "my_native_fmi3", "--station",
                             "mid:displacement:10.0"], cwd=REPO, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    path = Path(result.stdout.strip())
    assert path == tmp_path / "my_native_fmi3.fmu"
    assert validate_fmu(str(path)) == []
    description = read_model_description(str(path))
    by_name = {v.name: v for v in description.modelVariables}
    assert by_name["zeta"].start == "0.02" and by_name["n_modes"].max == "4" and by_name["mid"].unit == "m"
    assert f"binaries/{PLATFORM}/my_native_fmi3.so" in zipfile.ZipFile(path).namelist()
