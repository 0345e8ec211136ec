"""The Python-free plant FMU (fmu/native.py): compiled C, FMI 2.0 Model Exchange and Co-Simulation.

- the model description passes `fmpy.validation.validate_fmu` and is honest
  (both interfaces, tunable zeta, baked-in quantities as constants, states
  and derivatives, dependencies), with the names, units and descriptions of
  the pythonfmu plant FMU;
- fmpy's Co-Simulation equals python-control's `forced_response` of the
  exact ZOH discretization to 1e-10 relative (small and large steps), and
  the pythonfmu plant FMU; Model Exchange (CVode, rtol 1e-10) agrees within
  the solver's accuracy; for ATS-D and three satellites of other shapes;
- wrong calls, bad values and bad states give fmi2Error with a message
  naming the problem; instances are independent; FMU states round trip bit
  for bit (also serialized, also into another instance);
- ``n_modes`` (fixed parameter, 0 .. 10): with k < 10 Co-Simulation equals
  python-control's simulation of ``discretize(truncate(plant, k), dt)`` to
  1e-10 on every output (the dropped modes' states exactly 0), Model
  Exchange gives the truncated A x + B u (0 for the dropped blocks), 10 is
  the compiled plant to the bit; out of range, through fmi2SetReal, after
  initialization, a dropped mode's state not 0: fmi2Error naming n_modes
  and its range, not taken; FMU states carry it (serialization version 2);
- a step, an output or a derivative that would overflow (a communication
  step of 1e200, a state past 1e308) is fmi2Error with a message, never
  fmi2OK with NaN, and leaves the instance as it was (the smaller step that
  follows equals an untouched instance's), also in the C host;
- a C host with no Python runs the binary in an empty environment, and
  under valgrind 1000 instantiate/free cycles leak nothing;
- the sources inside the FMU compile on their own (also with a function
  prefix, for static linking) and hold no mutable static data.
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
from fmpy.fmi2 import (FMU2Model, FMU2Slave, fmi2CallbackAllocateMemoryTYPE,  # noqa: E402
                       fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
from fmpy.validation import validate_fmu  # noqa: E402

from fmu.native import build_native_fmu  # noqa: E402
from statespace import Satellite, Station, discretize, plant  # noqa: E402
from statespace.discretization import ModalStepper  # noqa: E402
from statespace.plant import truncate  # noqa: E402
from statespace.signals import INPUTS, OUTPUTS  # noqa: E402

from conftest import IN_CI, missing_tool, require_tool  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
HOST_SOURCE = REPO / "fmu" / "native" / "host.c"
FMI_ERROR = 3
OUTPUT_NAMES = list(OUTPUTS)
INPUT_NAMES = list(INPUTS)
CC = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")

needs_cc = pytest.mark.skipif(CC is None and not IN_CI, reason="no C compiler (cc) on this machine")


# -- fixtures and helpers ------------------------------------------------------------------

@pytest.fixture(scope="module")
def ats_d_fmu(tmp_path_factory):
    """The ATS-D native FMU (10 modes), built by the documented command in a separate process."""
    if CC is None:
        missing_tool("no C compiler (cc): the native FMU is compiled at build time")
    out = tmp_path_factory.mktemp("native")
    result = subprocess.run([sys.executable, "-m", "fmu.native", "--out", str(out)], cwd=REPO,
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    path = Path(result.stdout.strip())
    assert path.exists() and "native" in path.name and path.suffix == ".fmu"
    return path


@pytest.fixture(scope="module")
def ats_d_plant():
    return plant(Satellite.ats_d().to_si(), modes=10, zeta=1e-3)


@pytest.fixture(scope="module")
def unzipped(ats_d_fmu, tmp_path_factory):
    return Path(extract(str(ats_d_fmu), unzipdir=str(tmp_path_factory.mktemp("unzipped"))))


@pytest.fixture(scope="module")
def description(ats_d_fmu):
    return read_model_description(str(ats_d_fmu))


@pytest.fixture(scope="module")
def pythonfmu_plant(tmp_path_factory):
    """The pythonfmu plant FMU built by fmu/build.py (a build failure fails the test)."""
    from fmu.build import build_fmus
    written = build_fmus(tmp_path_factory.mktemp("pythonfmu"))
    return written["flexsat_plant"]


def zoh_signals(dt, steps):
    """Times t_k = k dt, inputs u_k (3, steps+1) held over [t_k, t_k+1), and fmpy's input table."""
    t = np.arange(steps + 1) * dt
    torque = np.where((t >= 1) & (t < 51), 1e-3, 0.0) - np.where((t >= 51) & (t < 101), 1e-3, 0.0)
    force = np.where(t >= 30, 5e-4, 0.0)
    thruster = 2e-3 * np.sin(2 * np.pi * 0.05 * t)
    u = np.vstack([torque, force, thruster])
    rows = [(t[0], *u[:, 0])]
    for k in range(1, steps + 1):      # a step at every t_k: the value before, then the value held after
        rows.append((t[k], *u[:, k - 1]))
        rows.append((t[k], *u[:, k]))
    table = np.array(rows, dtype=[("time", float)] + [(name, float) for name in INPUT_NAMES])
    return t, u, table


def reference(system, dt, t, u):
    """python-control: forced_response of the exact ZOH discretization; outputs (outputs, len(t))."""
    return control.forced_response(discretize(system, dt), T=t, U=u).outputs


def relative_errors(result, ref, names):
    """max |fmu - ref| / max |ref|, per output."""
    return {name: float(np.max(np.abs(result[name] - ref[k])) / np.max(np.abs(ref[k])))
            for k, name in enumerate(names)}


def simulate(path, kind, dt, steps, names=OUTPUT_NAMES, **options):
    t, u, table = zoh_signals(dt, steps)
    extra = dict(solver="CVode", relative_tolerance=1e-10, record_events=False) if kind == "ModelExchange" else {}
    extra.update(options)
    result = simulate_fmu(str(path), fmi_type=kind, start_time=0.0, stop_time=float(t[-1]), output_interval=dt,
                          input=table, output=names, **extra)
    assert len(result) == steps + 1, "truncated result"
    np.testing.assert_allclose(result["time"], t, rtol=0, atol=1e-9 * max(1.0, t[-1]))
    return t, u, result


class Logger:
    """fmi2 callbacks that record every log message (instance, status, category, message)."""

    def __init__(self):
        self.messages = []
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(self._log)
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)

    def _log(self, environment, instance, status, category, message):
        self.messages.append((instance.decode(), status, category.decode(), message.decode()))

    def errors(self):
        return [m[3] for m in self.messages if m[1] == FMI_ERROR]


@pytest.fixture
def open_instance(unzipped, description):
    """open_instance(kind="cs"|"me", name) -> (fmu, logger); freed at the end of the test."""
    opened = []

    def open_(kind="cs", name="instance"):
        cls = FMU2Slave if kind == "cs" else FMU2Model
        fmu = cls(guid=description.guid, unzipDirectory=str(unzipped),
                  modelIdentifier=description.coSimulation.modelIdentifier, instanceName=name)
        logger = Logger()
        fmu.instantiate(callbacks=logger.callbacks)
        opened.append(fmu)
        return fmu, logger

    yield open_
    for fmu in opened:
        fmu.freeInstance()


@pytest.fixture(scope="module")
def vr(description):
    return {v.name: v.valueReference for v in description.modelVariables}


def initialize(fmu, vr, zeta=None):
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    if zeta is not None:
        fmu.setReal([vr["zeta"]], [zeta])
    fmu.exitInitializationMode()


def real_array(values):
    return (fmpy.fmi2.fmi2Real * len(values))(*values)


def me_vector(getter, n=24):
    """A Model Exchange vector (derivatives, states, nominals) as an ndarray."""
    buffer = real_array(np.zeros(n))
    getter(buffer, n)
    return np.array(buffer[:])


def expect_error(call, *args):
    with pytest.raises(FMICallException) as caught:
        call(*args)
    assert caught.value.status == FMI_ERROR
    return caught.value


# -- model description ---------------------------------------------------------------------

def test_validate_fmu_reports_no_problem(ats_d_fmu):
    assert validate_fmu(str(ats_d_fmu)) == []


def test_fmu_contents_and_interfaces(ats_d_fmu, description):
    names = zipfile.ZipFile(ats_d_fmu).namelist()
    assert "binaries/linux64/flexsat_native_plant.so" in names
    for source in ("flexsat_native_plant.c", "flexsat_native_plant_core.h", "modal_data.h", "fmi2Functions.h",
                   "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"):
        assert f"sources/{source}" in names
    assert not any(n.startswith("resources/") for n in names), "a native FMU needs no resources"
    me, cs = description.modelExchange, description.coSimulation
    assert me.modelIdentifier == cs.modelIdentifier == "flexsat_native_plant"
    for interface in (me, cs):
        assert interface.canGetAndSetFMUstate and interface.canSerializeFMUstate
        assert not interface.providesDirectionalDerivative
    (build,) = description.buildConfigurations                    # both interfaces list the same source
    assert build.modelIdentifier == "flexsat_native_plant"
    assert build.sourceFileSets[0].sourceFiles == ["flexsat_native_plant.c"]
    assert cs.canHandleVariableCommunicationStepSize
    assert description.numberOfContinuousStates == 24 and description.numberOfEventIndicators == 0


def test_model_description_is_honest(description, ats_d_plant):
    by_name = {v.name: v for v in description.modelVariables}
    zeta = by_name["zeta"]
    assert (zeta.causality, zeta.variability, zeta.unit, float(zeta.start)) == ("parameter", "tunable", "1", 1e-3)
    for name in INPUT_NAMES:
        assert by_name[name].causality == "input" and float(by_name[name].start) == 0.0
    assert [v.name for v in description.modelVariables if v.causality == "output"] == OUTPUT_NAMES
    # the baked-in quantities cannot look settable
    sat = Satellite.ats_d().to_si()
    for name in ("body_mass", "body_inertia", "body_radius", "boom_length", "boom_mass_per_length",
                 "boom_bending_stiffness", "tip_mass"):
        v = by_name[name]
        assert (v.causality, v.variability) == ("local", "constant")
        assert float(v.start) == getattr(sat, name)
    n_modes = by_name["n_modes"]
    assert (n_modes.causality, n_modes.variability, n_modes.type, n_modes.initial) == \
        ("parameter", "fixed", "Integer", "exact")
    assert (int(n_modes.start), int(n_modes.min), int(n_modes.max)) == (10, 0, 10)
    assert [v.name for v in description.modelVariables if v.causality == "parameter"] == ["zeta", "n_modes"]
    # states: the plant's state names, each with its derivative
    states = [v.name for v in description.modelVariables if v.derivative is None and v.name in ats_d_plant.state_labels]
    assert states == list(ats_d_plant.state_labels)
    derivatives = {u.variable.derivative.name for u in description.derivatives}
    assert derivatives == set(ats_d_plant.state_labels)
    # outputs depend only on the states they read (D = 0: no input)
    c = np.asarray(ats_d_plant.C)
    for k, unknown in enumerate(description.outputs):
        assert unknown.variable.name == OUTPUT_NAMES[k]
        expected = {ats_d_plant.state_labels[i] for i in np.flatnonzero(c[k])}
        assert {d.name for d in unknown.dependencies} == expected
    initial = {u.variable.name for u in description.initialUnknowns}
    assert initial == set(OUTPUT_NAMES) | {f"der({s})" for s in ats_d_plant.state_labels}
    # at initialization a flexible mode's acceleration depends on zeta and on n_modes (0 if it is dropped)
    reads = {u.variable.name: {d.name for d in u.dependencies} for u in description.initialUnknowns}
    assert {"zeta", "n_modes"} <= reads["der(dq_1)"] and not {"zeta", "n_modes"} & reads["der(dq_rotation)"]


def test_names_units_descriptions_match_pythonfmu_plant(description, pythonfmu_plant):
    theirs = {v.name: v for v in read_model_description(str(pythonfmu_plant)).modelVariables}
    ours = {v.name: v for v in description.modelVariables}
    for name in ["zeta", *INPUT_NAMES, *OUTPUT_NAMES]:
        assert (ours[name].causality, ours[name].unit, ours[name].description) == \
               (theirs[name].causality, theirs[name].unit, theirs[name].description), name
    assert (ours["n_modes"].causality, ours["n_modes"].type) == (theirs["n_modes"].causality, theirs["n_modes"].type)
    for name in ("body_mass", "body_inertia", "body_radius", "boom_length", "boom_mass_per_length",
                 "boom_bending_stiffness", "tip_mass", "n_modes"):
        assert ours[name].unit == theirs[name].unit
        assert float(ours[name].start) == float(theirs[name].start), name


# -- agreement ------------------------------------------------------------------------------

@pytest.mark.parametrize("dt, steps", [(0.1, 2000), (50.0, 40)])
def test_co_simulation_matches_python_control(ats_d_fmu, ats_d_plant, dt, steps):
    t, u, result = simulate(ats_d_fmu, "CoSimulation", dt, steps)
    errors = relative_errors(result, reference(ats_d_plant, dt, t, u), OUTPUT_NAMES)
    assert max(errors.values()) < 1e-10, errors


def test_model_exchange_matches_python_control_within_solver_accuracy(ats_d_fmu, ats_d_plant):
    # CVode at relative tolerance 1e-10, absolute tolerance 1e-10 x each state's nominal value
    # (the response to a 1 mN input); measured: 5e-12 .. 8e-9 relative
    dt = 0.5
    t, u, result = simulate(ats_d_fmu, "ModelExchange", dt, 400)
    errors = relative_errors(result, reference(ats_d_plant, dt, t, u), OUTPUT_NAMES)
    assert max(errors.values()) < 1e-7, errors


def test_co_simulation_matches_pythonfmu_plant(ats_d_fmu, pythonfmu_plant):
    dt = 0.1
    _, _, native = simulate(ats_d_fmu, "CoSimulation", dt, 1000)
    _, _, python = simulate(pythonfmu_plant, "CoSimulation", dt, 1000)
    errors = relative_errors(native, [python[name] for name in OUTPUT_NAMES], OUTPUT_NAMES)
    assert max(errors.values()) < 1e-10, errors


def test_one_large_step_equals_many_small(open_instance, vr):
    outputs = [vr[n] for n in OUTPUT_NAMES]
    large, _ = open_instance("cs", "large")
    small, _ = open_instance("cs", "small")
    for fmu in (large, small):
        initialize(fmu, vr)
        fmu.setReal([vr["torque"], vr["thruster"]], [1e-3, 2e-3])
    large.doStep(0.0, 40.0)
    for k in range(400):
        small.doStep(k * 0.1, 0.1)
    a, b = np.array(large.getReal(outputs)), np.array(small.getReal(outputs))
    assert np.max(np.abs(a - b) / np.abs(a)) < 1e-11


SATELLITES = {
    "no_tip_mass": dict(tip_mass=0.0),
    "no_hub_radius": dict(body_radius=0.0),
    "heavy_hub": dict(body_mass=100 * 290.934146118, body_inertia=100 * 104.26240022668468),
}


@pytest.mark.parametrize("shape", sorted(SATELLITES))
def test_other_satellites_against_python_control(shape, tmp_path):
    base = Satellite.ats_d().to_si().as_dict()
    base.update(units="SI", name=f"test satellite: {shape}", **SATELLITES[shape])
    satellite = Satellite(**base)
    path = build_native_fmu(satellite, modes=8, zeta=2e-3, out_dir=tmp_path, name=f"flexsat_native_{shape}")
    assert validate_fmu(str(path)) == []
    system = plant(satellite, modes=8, zeta=2e-3)
    for dt, steps in ((0.2, 1000), (25.0, 40)):
        t, u, result = simulate(path, "CoSimulation", dt, steps)
        errors = relative_errors(result, reference(system, dt, t, u), OUTPUT_NAMES)
        assert max(errors.values()) < 1e-10, (dt, errors)
    t, u, result = simulate(path, "ModelExchange", 0.5, 200)
    errors = relative_errors(result, reference(system, 0.5, t, u), OUTPUT_NAMES)
    assert max(errors.values()) < 1e-6, errors


def test_stations_and_zeta_from_the_command_line(tmp_path):
    result = subprocess.run([sys.executable, "-m", "fmu.native", "--out", str(tmp_path), "--modes", "4",
                             "--zeta", "0.01", "--station", "mid_boom:displacement:19.0",
                             "--station", "moment_2:bending_moment:5.0:2"], cwd=REPO, capture_output=True,
                            text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    path = Path(result.stdout.strip())
    assert validate_fmu(str(path)) == []
    names = OUTPUT_NAMES + ["mid_boom", "moment_2"]
    units = {v.name: v.unit for v in read_model_description(str(path)).modelVariables}
    assert (units["mid_boom"], units["moment_2"]) == ("m", "N.m")
    system = plant(Satellite.ats_d().to_si(), modes=4, zeta=0.01,
                   stations=[Station("mid_boom", "displacement", 19.0), Station("moment_2", "bending_moment", 5.0, 2)])
    t, u, sim = simulate(path, "CoSimulation", 0.1, 500, names=names)
    errors = relative_errors(sim, reference(system, 0.1, t, u), names)
    assert max(errors.values()) < 1e-10, errors


def test_satellite_from_a_toml_file_in_us_units(tmp_path):
    toml = tmp_path / "light.toml"
    toml.write_text('name = "light tips"\nunits = "US"\n[body]\nweight = 641.4\ninertia = 76.9\nradius = 2.0\n'
                    '[booms]\nlength = 123.5\nmass_per_length = 0.8125e-3\nbending_stiffness = 26.0\n'
                    'tip_weight = 4.0\n')
    result = subprocess.run([sys.executable, "-m", "fmu.native", "--out", str(tmp_path), "--satellite", str(toml),
                             "--modes", "6"], cwd=REPO, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    path = Path(result.stdout.strip())
    satellite = Satellite.from_toml(toml)
    start = {v.name: v.start for v in read_model_description(str(path)).modelVariables}
    assert float(start["tip_mass"]) == satellite.to_si().tip_mass
    system = plant(satellite.to_si(), modes=6, zeta=1e-3)
    t, u, sim = simulate(path, "CoSimulation", 0.5, 400)
    errors = relative_errors(sim, reference(system, 0.5, t, u), OUTPUT_NAMES)
    assert max(errors.values()) < 1e-10, errors


def test_bad_build_options_are_one_line_errors(tmp_path):
    # the full table of hostile inputs: tests/test_native_cli.py
    for options, needle in ((["--zeta", "1.5"], "--zeta = 1.5 out of range [0, 1)"),
                            (["--modes", "-1"], "--modes must be an integer in [1, 2000]")):
        result = subprocess.run([sys.executable, "-m", "fmu.native", "--out", str(tmp_path), *options], cwd=REPO,
                                capture_output=True, text=True, timeout=120)
        assert result.returncode == 1
        assert needle in result.stderr and len(result.stderr.strip().splitlines()) == 1


def test_fmu_build_native_command(tmp_path):
    """`python -m fmu build --native` (wired in fmu/__main__.py) writes the same FMU."""
    result = subprocess.run([sys.executable, "-m", "fmu", "build", "--native", "--out", str(tmp_path)], cwd=REPO,
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    written = [Path(line) for line in result.stdout.split()]
    native = [p for p in written if "native" in p.name]
    assert native and validate_fmu(str(native[0])) == []


# -- robustness ------------------------------------------------------------------------------

@pytest.mark.parametrize("value", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_input_is_refused(open_instance, vr, value):
    fmu, logger = open_instance("cs")
    initialize(fmu, vr)
    fmu.setReal([vr["torque"]], [1e-3])
    expect_error(fmu.setReal, [vr["torque"], vr["thruster"]], [2e-3, value])
    text = {True: "nan"}.get(np.isnan(value), "inf" if value > 0 else "-inf")
    assert f"fmi2SetReal: thruster = {text} must be a finite number (value not taken)" in logger.errors()
    assert fmu.getReal([vr["torque"], vr["thruster"]]) == [1e-3, 0.0], "a refused call took a value"
    expect_error(fmu.doStep, 0.0, 0.1)               # the instance is in its error state
    fmu.reset()                                      # ... and reset recovers it
    initialize(fmu, vr)
    fmu.doStep(0.0, 0.1)


@pytest.mark.parametrize("step, text", [(0.0, "0"), (-0.1, "-0.1"), (float("nan"), "nan"), (float("inf"), "inf")])
def test_bad_communication_step_is_refused(open_instance, vr, step, text):
    fmu, logger = open_instance("cs")
    initialize(fmu, vr)
    expect_error(fmu.doStep, 0.0, step)
    assert f"fmi2DoStep: communicationStepSize = {text} must be a finite number > 0" in logger.errors()


@pytest.mark.parametrize("point, text", [(float("nan"), "nan"), (float("inf"), "inf"), (-float("inf"), "-inf")])
def test_non_finite_communication_point_is_refused(open_instance, vr, point, text):
    fmu, logger = open_instance("cs")
    initialize(fmu, vr)
    expect_error(fmu.doStep, point, 0.1)
    assert f"fmi2DoStep: currentCommunicationPoint = {text} must be a finite number" in logger.errors()
    expect_error(fmu.doStep, 0.0, 0.1)               # the error state, as for every other bad argument


# -- overflow: refused, and the instance left as it was ----------------------------------------------

LARGEST_SQUARABLE = float(np.sqrt(np.finfo(float).max))   # h above it: the rigid-body factor h^2/2 is inf


def snapshot(fmu):
    """The serialized FMU state (mode, time, zeta, inputs, states): equal bytes, equal instances."""
    state = fmu.getFMUstate()
    data = fmu.serializeFMUstate(state)
    fmu.freeFMUstate(state)
    return data


def started(open_instance, vr, name):
    """A Co-Simulation instance after one 0.1 s step under a 1 mN m torque."""
    fmu, logger = open_instance("cs", name)
    initialize(fmu, vr)
    fmu.setReal([vr["torque"]], [1e-3])
    fmu.doStep(0.0, 0.1)
    return fmu, logger


@pytest.mark.parametrize("step, text", [(1e200, "1e+200"), (1.5e154, "1.5e+154"),
                                        (np.finfo(float).max, "1.7976931348623157e+308")])
def test_a_step_too_large_for_the_zero_order_hold_is_refused_and_changes_nothing(open_instance, vr, step, text):
    # before: fmi2DoStep(0, 1e200) returned fmi2OK with NaN outputs, and every later step too
    assert step > LARGEST_SQUARABLE
    outputs = [vr[n] for n in OUTPUT_NAMES]
    fmu, logger = started(open_instance, vr, "refused")
    before, y_before = snapshot(fmu), fmu.getReal(outputs)
    expect_error(fmu.doStep, 0.1, step)
    (message,) = logger.errors()
    assert message.startswith(f"fmi2DoStep: communicationStepSize = {text} is too large: ")
    assert "the exact zero-order hold of the mode of q_translation, dq_translation (w = 0 rad/s) is not finite " \
           "(overflow)" in message
    assert "the instance is unchanged" in message
    assert snapshot(fmu) == before and fmu.getReal(outputs) == y_before
    assert fmu.getRealStatus(fmpy.fmi2.fmi2LastSuccessfulTime) == 0.1
    # not the error state: the importer retries with a smaller step, and gets what an untouched instance gets
    fmu.doStep(0.1, 0.1)
    untouched, _ = started(open_instance, vr, "untouched")
    untouched.doStep(0.1, 0.1)
    assert fmu.getReal(outputs) == untouched.getReal(outputs)
    assert np.all(np.isfinite(fmu.getReal(outputs)))


def test_the_largest_step_with_finite_factors_is_taken(open_instance, vr):
    outputs = [vr[n] for n in OUTPUT_NAMES]
    fmu, logger = started(open_instance, vr, "largest")
    fmu.doStep(0.1, 0.99 * LARGEST_SQUARABLE)
    y = np.array(fmu.getReal(outputs))
    assert np.all(np.isfinite(y)) and logger.errors() == []
    assert y[OUTPUT_NAMES.index("attitude")] > 1e290     # a torque held for 1.3e154 s: (h^2 / 2) b u / sqrt(I)


def test_a_step_that_makes_a_state_overflow_is_refused_and_changes_nothing(open_instance, vr):
    fmu, logger = started(open_instance, vr, "states")
    fmu.setReal([vr["torque"]], [1e300])             # finite, so taken; 1e10 s of it overflows q_rotation
    before = snapshot(fmu)
    expect_error(fmu.doStep, 0.1, 1e10)
    (message,) = logger.errors()
    assert message.startswith("fmi2DoStep: the step of communicationStepSize = 10000000000 from t = 0.1 makes q_")
    assert "= inf (overflow); step refused, the instance is unchanged (retry with a smaller step)" in message
    assert snapshot(fmu) == before
    fmu.doStep(0.1, 1e-3)                            # the smaller step is taken
    assert fmu.getRealStatus(fmpy.fmi2.fmi2LastSuccessfulTime) == 0.1 + 1e-3


def test_a_step_whose_end_time_overflows_is_refused(open_instance, vr):
    fmu, logger = started(open_instance, vr, "time")
    before = snapshot(fmu)
    expect_error(fmu.doStep, 1e308, 1e308)
    assert "fmi2DoStep: currentCommunicationPoint + communicationStepSize = 1e+308 + 1e+308 is not finite " \
           "(overflow); step refused, the instance is unchanged" in logger.errors()
    assert snapshot(fmu) == before


def test_simulate_fmu_with_a_step_of_1e200_raises_instead_of_returning_nan(ats_d_fmu):
    with pytest.raises(FMICallException) as caught:
        simulate_fmu(str(ats_d_fmu), fmi_type="CoSimulation", start_values={"torque": 1e-3}, stop_time=2e200,
                     output_interval=1e200)
    assert caught.value.status == FMI_ERROR


def test_an_output_that_overflows_is_refused_at_read(open_instance, vr, ats_d_plant):
    # finite states, each taken, whose sum through tip_deflection_1's gains (sum |c| = 7.3) exceeds 1.8e308
    c = np.asarray(ats_d_plant.C)[OUTPUT_NAMES.index("tip_deflection_1")]
    assert np.sum(np.abs(c)) > np.finfo(float).max / 1e308
    fmu, logger = open_instance("cs")
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([vr[s] for s in ats_d_plant.state_labels], list(1e308 * np.sign(c)))
    before = snapshot(fmu)
    expect_error(fmu.getReal, [vr["tip_deflection_1"]])
    assert "fmi2GetReal: tip_deflection_1 = inf is not finite (overflow: the states are too large for its gains); " \
           "the instance is unchanged" in logger.errors()
    assert snapshot(fmu) == before
    fmu.setReal([vr[s] for s in ats_d_plant.state_labels], [0.0] * 24)
    fmu.exitInitializationMode()                     # not the error state
    assert fmu.getReal([vr["tip_deflection_1"]]) == [0.0]


@pytest.mark.parametrize("time, text", [(float("nan"), "nan"), (float("inf"), "inf"), (-float("inf"), "-inf")])
def test_model_exchange_non_finite_time_is_refused(open_instance, vr, time, text):
    fmu, logger = open_instance("me")
    initialize(fmu, vr)
    fmu.setTime(0.5)
    expect_error(fmu.setTime, time)
    assert f"fmi2SetTime: time = {text} must be a finite number" in logger.errors()
    state = fmu.getFMUstate()
    assert fmu.serializeFMUstate(state)[-8 * (2 + 3 + 24):][:8] == np.array([0.5]).tobytes(), "time not kept"
    fmu.freeFMUstate(state)


@pytest.mark.parametrize("value, text", [(float("inf"), "inf"), (-float("inf"), "-inf"), (float("nan"), "nan")])
def test_model_exchange_non_finite_states_are_refused_and_not_taken(open_instance, vr, value, text):
    fmu, logger = open_instance("me")
    initialize(fmu, vr)
    fmu.enterContinuousTimeMode()
    x = np.linspace(1e-5, 3e-4, 24)
    fmu.setContinuousStates(real_array(x), 24)
    bad = x * 2
    bad[5] = value
    expect_error(fmu.setContinuousStates, real_array(bad), 24)
    assert f"fmi2SetContinuousStates: x[5] (dq_1) = {text} must be a finite number (states not taken)" \
        in logger.errors()
    assert me_vector(fmu.getContinuousStates).tobytes() == x.tobytes()


def test_model_exchange_derivatives_that_overflow_are_refused(open_instance, vr, ats_d_plant):
    fmu, logger = open_instance("me")
    initialize(fmu, vr)
    fmu.enterContinuousTimeMode()
    fmu.setContinuousStates(real_array(np.full(24, 1e308)), 24)   # finite: taken; w^2 q overflows
    with np.errstate(over="ignore"):
        expected = np.asarray(ats_d_plant.A) @ np.full(24, 1e308)
    first = int(np.flatnonzero(~np.isfinite(expected))[0])
    expect_error(fmu.getDerivatives, real_array(np.zeros(24)), 24)
    label = ats_d_plant.state_labels[first]
    assert f"fmi2GetDerivatives: der({label}) = -inf is not finite (overflow: the states or inputs are too " \
           f"large); the instance is unchanged" in logger.errors()
    expect_error(fmu.getReal, [vr[f"der({label})"]])
    assert f"fmi2GetReal: der({label}) = -inf is not finite (overflow: the states or inputs are too large); " \
           f"the instance is unchanged" in logger.errors()
    x = np.linspace(-1e-4, 2e-4, 24)
    fmu.setContinuousStates(real_array(x), 24)       # not the error state: the solver goes on
    np.testing.assert_allclose(me_vector(fmu.getDerivatives), np.asarray(ats_d_plant.A) @ x, rtol=1e-13,
                               atol=1e-22)


def test_calls_in_the_wrong_state_are_refused(open_instance, vr):
    fmu, logger = open_instance("cs")
    expect_error(fmu.doStep, 0.0, 0.1)
    assert "fmi2DoStep: not allowed in instantiated (illegal call sequence)" in logger.errors()
    me, me_logger = open_instance("me", "me")
    initialize(me, vr)
    do_step = me.dll.fmi2DoStep                      # fmpy's FMU2Model binds no Co-Simulation function
    do_step.argtypes, do_step.restype = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int], ctypes.c_int
    assert do_step(me.component, 0.0, 0.1, 1) == FMI_ERROR
    assert "fmi2DoStep is a Co-Simulation function; this instance was instantiated for Model Exchange" \
        in me_logger.errors()
    cs, cs_logger = open_instance("cs", "cs")
    initialize(cs, vr)
    get_derivatives = cs.dll.fmi2GetDerivatives
    get_derivatives.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_double), ctypes.c_size_t]
    get_derivatives.restype = ctypes.c_int
    assert get_derivatives(cs.component, real_array(np.zeros(24)), 24) == FMI_ERROR
    assert any("fmi2GetDerivatives is a Model Exchange function" in m for m in cs_logger.errors())


@pytest.mark.parametrize("zeta, text", [(1.5, "1.5"), (1.0, "1"), (-1.0, "-1"), (float("nan"), "nan")])
def test_bad_zeta_is_refused_at_set_real(open_instance, vr, zeta, text):
    fmu, logger = open_instance("cs")
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    expect_error(fmu.setReal, [vr["zeta"]], [zeta])
    assert f"fmi2SetReal: zeta = {text} out of range [0, 1) (value not taken)" in logger.errors()
    assert fmu.getReal([vr["zeta"]]) == [1e-3]


def test_simulate_fmu_with_bad_zeta_raises_error_not_fatal(ats_d_fmu):
    with pytest.raises(FMICallException) as caught:
        simulate_fmu(str(ats_d_fmu), fmi_type="CoSimulation", start_values={"zeta": 1.5}, stop_time=1.0)
    assert caught.value.status == FMI_ERROR


def test_constants_outputs_and_unknown_references_cannot_be_set(open_instance, vr):
    fmu, logger = open_instance("cs")
    expect_error(fmu.setReal, [vr["body_mass"]], [1.0])
    assert "fmi2SetReal: body_mass is a constant built into the generated code of this FMU; rebuild the FMU " \
           "to change it" in logger.errors()
    fmu.reset()
    expect_error(fmu.setReal, [vr["attitude"]], [1.0])
    fmu.reset()
    expect_error(fmu.setInteger, [vr["n_modes"]], [11])
    fmu.reset()
    expect_error(fmu.setReal, [100000], [1.0])
    assert any("vr[0] = 100000 is not the value reference of a Real variable" in m for m in logger.errors())


def test_wrong_guid_fails_instantiation_with_a_message(unzipped, description):
    fmu = FMU2Slave(guid="{not-this-fmu}", unzipDirectory=str(unzipped),
                    modelIdentifier=description.coSimulation.modelIdentifier, instanceName="wrong")
    logger = Logger()
    with pytest.raises(Exception, match="Failed to instantiate"):
        fmu.instantiate(callbacks=logger.callbacks)
    assert any("does not match this FMU's guid" in m for m in logger.errors())
    fmu.freeLibrary()


def test_a_new_instance_works_after_an_error(open_instance, vr, ats_d_plant):
    broken, _ = open_instance("cs", "broken")
    initialize(broken, vr)
    expect_error(broken.doStep, 0.0, float("nan"))
    fresh, logger = open_instance("cs", "fresh")
    initialize(fresh, vr)
    fresh.setReal([vr["torque"]], [1e-3])
    stepper = ModalStepper(ats_d_plant, 0.1)
    for k in range(50):
        fresh.doStep(k * 0.1, 0.1)
        stepper.step(np.array([1e-3, 0.0, 0.0]))
    y = np.array(fresh.getReal([vr[n] for n in OUTPUT_NAMES]))
    assert np.max(np.abs(y - stepper.output())) <= 1e-12 * np.max(np.abs(stepper.output()))
    assert logger.errors() == []


def test_instances_are_independent(open_instance, vr):
    system = {z: plant(Satellite.ats_d().to_si(), modes=10, zeta=z) for z in (1e-3, 0.05)}
    a, _ = open_instance("cs", "a")
    b, _ = open_instance("cs", "b")
    initialize(a, vr, zeta=1e-3)
    initialize(b, vr, zeta=0.05)
    steppers = {z: ModalStepper(system[z], 0.1) for z in system}
    for k in range(300):
        ua, ub = np.array([1e-3, 0, 0]), np.array([0, 0, 2e-3 * np.sin(0.1 * k)])
        a.setReal([vr[n] for n in INPUT_NAMES], list(ua))
        b.setReal([vr[n] for n in INPUT_NAMES], list(ub))
        a.doStep(k * 0.1, 0.1)
        b.doStep(k * 0.1, 0.1)
        steppers[1e-3].step(ua)
        steppers[0.05].step(ub)
    for fmu, z in ((a, 1e-3), (b, 0.05)):
        y = np.array(fmu.getReal([vr[n] for n in OUTPUT_NAMES]))
        ref = steppers[z].output()
        assert np.max(np.abs(y - ref)) <= 1e-10 * np.max(np.abs(ref))


def test_zeta_is_tunable_between_steps(open_instance, vr):
    fmu, _ = open_instance("cs")
    initialize(fmu, vr)
    fmu.setReal([vr["thruster"]], [2e-3])
    first = ModalStepper(plant(Satellite.ats_d().to_si(), modes=10, zeta=1e-3), 0.1)
    second = ModalStepper(plant(Satellite.ats_d().to_si(), modes=10, zeta=0.2), 0.1)
    u = np.array([0.0, 0.0, 2e-3])
    for k in range(100):
        fmu.doStep(k * 0.1, 0.1)
        first.step(u)
    fmu.setReal([vr["zeta"]], [0.2])
    second.state = first.state
    for k in range(100, 200):
        fmu.doStep(k * 0.1, 0.1)
        second.step(u)
    y = np.array(fmu.getReal([vr[n] for n in OUTPUT_NAMES]))
    assert np.max(np.abs(y - second.output())) <= 1e-10 * np.max(np.abs(second.output()))


def test_outputs_are_readable_in_initialization_mode(open_instance, vr, ats_d_plant):
    fmu, _ = open_instance("cs")
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    x0 = np.linspace(-1e-3, 1e-3, 24)
    fmu.setReal([vr[s] for s in ats_d_plant.state_labels], list(x0))
    y = np.array(fmu.getReal([vr[n] for n in OUTPUT_NAMES]))
    np.testing.assert_allclose(y, np.asarray(ats_d_plant.C) @ x0, rtol=1e-14, atol=1e-20)
    fmu.exitInitializationMode()
    expect_error(fmu.setReal, [vr["q_1"]], [0.0])      # a state's start value: not after initialization


def test_model_exchange_derivatives_and_mode_rules(open_instance, vr, ats_d_plant):
    fmu, logger = open_instance("me")
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    u = np.array([1e-3, -2e-4, 5e-4])
    fmu.setReal([vr[n] for n in INPUT_NAMES], list(u))
    fmu.exitInitializationMode()
    fmu.enterContinuousTimeMode()
    x = np.linspace(-1e-4, 2e-4, 24)
    fmu.setContinuousStates(real_array(x), 24)
    dx = me_vector(fmu.getDerivatives)
    np.testing.assert_allclose(dx, np.asarray(ats_d_plant.A) @ x + np.asarray(ats_d_plant.B) @ u,
                               rtol=1e-13, atol=1e-22)
    assert not np.all(me_vector(fmu.getNominalsOfContinuousStates) == 1.0)
    expect_error(fmu.setReal, [vr["zeta"]], [0.01])     # tunable: in event mode only
    assert any("zeta is a tunable parameter" in m for m in logger.errors())
    fmu.reset()
    initialize(fmu, vr)                                 # -> event mode
    fmu.setReal([vr["zeta"]], [0.01])
    fmu.enterContinuousTimeMode()
    bad = x.copy()
    bad[3] = np.nan
    expect_error(fmu.setContinuousStates, real_array(bad), 24)
    assert any("x[3] (dq_rotation) = nan must be a finite number" in m for m in logger.errors())


# -- FMU state -----------------------------------------------------------------------------------

SERIAL_VERSION_AT = 8           # the serialized state's header: magic (8 bytes), then 32-bit integers:
SERIAL_N_MODES_AT = 8 + 6 * 4   # version, byte order, size, states, interface type, mode, n_modes; the GUID


def u32(value):
    return int(value).to_bytes(4, sys.byteorder)



def test_co_simulation_state_round_trips_bitwise(open_instance, vr):
    outputs = [vr[n] for n in OUTPUT_NAMES]
    fmu, _ = open_instance("cs", "original")
    initialize(fmu, vr, zeta=0.004)
    fmu.setReal([vr["torque"], vr["thruster"]], [1e-3, 1e-3])
    for k in range(30):
        fmu.doStep(k * 0.1, 0.1)
    state = fmu.getFMUstate()
    serialized = fmu.serializeFMUstate(state)

    def run(instance):
        instance.setReal([vr["force"]], [3e-4])
        rows = []
        for k in range(30, 60):
            instance.doStep(k * 0.1, 0.1)
            rows.append(instance.getReal(outputs))
        return np.array(rows)

    first = run(fmu)
    fmu.setFMUstate(state)
    assert fmu.getReal([vr["force"], vr["zeta"]]) == [0.0, 0.004]
    again = run(fmu)
    other, _ = open_instance("cs", "other")
    restored = other.deSerializeFMUstate(serialized)
    other.setFMUstate(restored)
    elsewhere = run(other)
    assert first.tobytes() == again.tobytes() == elsewhere.tobytes()
    assert other.serializeFMUstate(restored) == serialized
    other.freeFMUstate(restored)
    fmu.freeFMUstate(state)


def test_model_exchange_state_round_trips_bitwise(open_instance, vr):
    fmu, _ = open_instance("me", "me")
    initialize(fmu, vr)
    fmu.enterContinuousTimeMode()
    x = np.linspace(1e-5, 3e-4, 24)
    fmu.setContinuousStates(real_array(x), 24)
    state = fmu.getFMUstate()
    serialized = fmu.serializeFMUstate(state)
    fmu.setContinuousStates(real_array(np.zeros(24)), 24)
    fmu.setFMUstate(state)
    assert me_vector(fmu.getContinuousStates).tobytes() == x.tobytes()
    other, _ = open_instance("me", "other")
    restored = other.deSerializeFMUstate(serialized)
    other.setFMUstate(restored)               # restores the mode too: continuous-time mode
    assert me_vector(other.getContinuousStates).tobytes() == x.tobytes()
    assert me_vector(other.getDerivatives).tobytes() == me_vector(fmu.getDerivatives).tobytes()
    fmu.freeFMUstate(state)
    other.freeFMUstate(restored)


def test_bad_serialized_states_are_refused(open_instance, vr):
    cs, logger = open_instance("cs", "cs")
    initialize(cs, vr)
    state = cs.getFMUstate()
    good = cs.serializeFMUstate(state)
    cs.freeFMUstate(state)
    for bad, needle in ((good[:-8], "size ="), (b"X" + good[1:], "not a serialized state"),
                        (good[:40] + b"{0" + good[42:], "belongs to another FMU")):
        expect_error(cs.deSerializeFMUstate, bad)
        assert any(needle in m for m in logger.errors()), (needle, logger.errors())
        cs.reset()
    # the layout of version 2 only (version 1 had no n_modes); n_modes out of range; a dropped mode's state not 0
    assert good[SERIAL_VERSION_AT:SERIAL_VERSION_AT + 4] == u32(2) and good[SERIAL_N_MODES_AT:][:4] == u32(10)
    old = good[:SERIAL_VERSION_AT] + u32(1) + good[SERIAL_VERSION_AT + 4:]
    moved = bytearray(good)
    moved[SERIAL_N_MODES_AT:SERIAL_N_MODES_AT + 4] = u32(11)
    dropped = bytearray(good)
    dropped[SERIAL_N_MODES_AT:SERIAL_N_MODES_AT + 4] = u32(3)
    dropped[-8:] = np.array([1e-3]).tobytes()                 # dq_10
    for bad, needle in ((old, "fmi2DeSerializeFMUstate: serialization version 1, this FMU reads version 2"),
                        (bytes(moved), "fmi2DeSerializeFMUstate: invalid FMU state: its n_modes is out of range "
                                       "0 .. 10"),
                        (bytes(dropped), "fmi2DeSerializeFMUstate: invalid FMU state: a state of a mode dropped by "
                                         "its n_modes is not 0")):
        expect_error(cs.deSerializeFMUstate, bad)
        assert needle in logger.errors(), (needle, logger.errors())
        cs.reset()
    dropped[-8:] = np.array([0.0]).tobytes()                   # n_modes = 3 with the dropped states 0: taken
    restored = cs.deSerializeFMUstate(bytes(dropped))
    cs.setFMUstate(restored)
    assert cs.getInteger([vr["n_modes"]]) == [3]
    cs.freeFMUstate(restored)
    # a state with a NaN in it
    nan = bytearray(good)
    nan[-8:] = np.array([np.nan]).tobytes()
    expect_error(cs.deSerializeFMUstate, bytes(nan))
    assert any("a state is not finite" in m for m in logger.errors())
    # a Co-Simulation state into a Model Exchange instance
    me, me_logger = open_instance("me", "me")
    restored = me.deSerializeFMUstate(good)
    expect_error(me.setFMUstate, restored)
    assert any("taken from a Co-Simulation instance" in m for m in me_logger.errors())


# -- n_modes: a fixed parameter, 0 .. the 10 flexible modes compiled in --------------------------------

def dropped_states(k, blocks=12, rigid=2):
    """The state names of the blocks n_modes = k drops (flexible modes k + 1, ..., of the 10)."""
    return [f"{d}q_{m}" for m in range(k + 1, blocks - rigid + 1) for d in ("", "d")]


def truncated_errors(result, ref, names):
    """max |fmu - ref| / max |ref| per output; an output the truncated plant holds at 0 (e.g. a root moment of
    the rigid body alone) must be exactly 0: its error is then max |fmu| (0 or inf)."""
    errors = {}
    for k, name in enumerate(names):
        scale = np.max(np.abs(ref[k]))
        difference = np.max(np.abs(result[name] - ref[k]))
        errors[name] = float(difference / scale) if scale > 0 else (0.0 if difference == 0 else np.inf)
    return errors


@pytest.mark.parametrize("k", [0, 1, 4, 9])
@pytest.mark.parametrize("dt, steps", [(0.1, 1000), (50.0, 40)])
def test_co_simulation_with_fewer_modes_matches_the_truncated_plant(ats_d_fmu, ats_d_plant, k, dt, steps):
    """n_modes = k: python-control's simulation of discretize(truncate(plant(N = 10), k), dt), every output
    to 1e-10 (measured below 1e-13); the dropped modes' states stay exactly 0."""
    held = dropped_states(k)
    t, u, result = simulate(ats_d_fmu, "CoSimulation", dt, steps, names=OUTPUT_NAMES + held,
                            start_values={"n_modes": k})
    system = truncate(ats_d_plant, k)
    assert system.nstates == 2 * (2 + k)
    ref = reference(system, dt, t, u)
    errors = truncated_errors(result, ref, OUTPUT_NAMES)
    assert max(errors.values()) < 1e-10, errors
    assert all(np.all(result[name] == 0) for name in held)
    # not the compiled plant's response: the dropped modes are felt
    full = reference(ats_d_plant, dt, t, u)
    assert max(np.max(np.abs(full[i] - ref[i])) / np.max(np.abs(full[i])) for i in range(len(OUTPUT_NAMES))) > 1e-6


def test_n_modes_equal_to_the_compiled_count_is_the_compiled_plant_to_the_bit(ats_d_fmu):
    dt = 0.1
    _, _, default = simulate(ats_d_fmu, "CoSimulation", dt, 1000)
    _, _, given = simulate(ats_d_fmu, "CoSimulation", dt, 1000, start_values={"n_modes": 10})
    assert all(default[name].tobytes() == given[name].tobytes() for name in OUTPUT_NAMES)


def test_model_exchange_with_fewer_modes_matches_the_truncated_plant(ats_d_fmu, ats_d_plant):
    # CVode (a difference-quotient Jacobian perturbs the held states too, to no effect); measured: at most 4e-8
    dt = 0.5
    t, u, result = simulate(ats_d_fmu, "ModelExchange", dt, 400, names=OUTPUT_NAMES + dropped_states(4),
                            start_values={"n_modes": 4})
    errors = truncated_errors(result, reference(truncate(ats_d_plant, 4), dt, t, u), OUTPUT_NAMES)
    assert max(errors.values()) < 1e-7, errors
    assert all(np.all(result[name] == 0) for name in dropped_states(4))


@pytest.mark.parametrize("k", [0, 3, 9])
def test_model_exchange_derivatives_with_fewer_modes_are_the_truncated_plant(open_instance, vr, ats_d_plant, k):
    fmu, logger = open_instance("me")
    fmu.setInteger([vr["n_modes"]], [k])              # instantiated
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    u = np.array([1e-3, -2e-4, 5e-4])
    fmu.setReal([vr[n] for n in INPUT_NAMES], list(u))
    fmu.exitInitializationMode()
    fmu.enterContinuousTimeMode()
    x = np.linspace(-1e-4, 2e-4, 24)                  # nonzero on the dropped blocks too: they are held at 0
    fmu.setContinuousStates(real_array(x), 24)
    kept = 2 * (2 + k)
    held = np.where(np.arange(24) < kept, x, 0.0)
    assert me_vector(fmu.getContinuousStates).tobytes() == held.tobytes()
    system = truncate(ats_d_plant, k)
    a, b, c = (np.asarray(m, float) for m in (system.A, system.B, system.C))
    dx = me_vector(fmu.getDerivatives)
    np.testing.assert_allclose(dx[:kept], a @ x[:kept] + b @ u, rtol=1e-13, atol=1e-22)
    assert np.all(dx[kept:] == 0)
    assert fmu.getReal([vr[f"der({s})"] for s in ats_d_plant.state_labels]) == list(dx)
    np.testing.assert_allclose(fmu.getReal([vr[n] for n in OUTPUT_NAMES]), c @ x[:kept], rtol=1e-13, atol=1e-22)
    assert fmu.getInteger([vr["n_modes"]]) == [k] and logger.errors() == []
    assert me_vector(fmu.getNominalsOfContinuousStates).tobytes() == \
        me_vector(open_instance("me", "full")[0].getNominalsOfContinuousStates).tobytes()


@pytest.mark.parametrize("value", [-1, 11, 2**31 - 1, -2**31])
def test_n_modes_out_of_range_is_refused_and_not_taken(open_instance, vr, value):
    fmu, logger = open_instance("cs")
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setInteger([vr["n_modes"]], [7])
    expect_error(fmu.setInteger, [vr["n_modes"]], [value])
    assert f"fmi2SetInteger: n_modes = {value} out of range 0 .. 10 (flexible modes kept, of the 10 this FMU is " \
           f"compiled with; value not taken)" in logger.errors()
    assert fmu.getInteger([vr["n_modes"]]) == [7]
    expect_error(fmu.doStep, 0.0, 0.1)               # the error state, as for every other bad value
    fmu.reset()                                      # ... which reset leaves, with n_modes back at its start
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    assert fmu.getInteger([vr["n_modes"]]) == [10]


def test_n_modes_set_with_set_real_is_refused(open_instance, vr):
    fmu, logger = open_instance("cs")
    expect_error(fmu.setReal, [vr["n_modes"]], [2.5])
    assert "fmi2SetReal: n_modes = 2.5: n_modes is an Integer parameter, set by fmi2SetInteger to an integer in " \
           "0 .. 10 (value not taken)" in logger.errors()
    assert fmu.getInteger([vr["n_modes"]]) == [10]


def test_simulate_fmu_with_n_modes_out_of_range_raises_error_not_fatal(ats_d_fmu):
    with pytest.raises(FMICallException) as caught:
        simulate_fmu(str(ats_d_fmu), fmi_type="CoSimulation", start_values={"n_modes": 11}, stop_time=1.0)
    assert caught.value.status == FMI_ERROR


@pytest.mark.parametrize("kind, where, text", [("cs", "step", "step complete"), ("cs", "terminated", "terminated"),
                                               ("me", "event", "event mode"),
                                               ("me", "continuous", "continuous-time mode")])
def test_n_modes_is_fixed_after_initialization(open_instance, vr, kind, where, text):
    fmu, logger = open_instance(kind)
    fmu.setInteger([vr["n_modes"]], [5])             # instantiated: taken
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setInteger([vr["n_modes"]], [4])             # initialization mode: taken
    fmu.exitInitializationMode()
    if where == "step":
        fmu.doStep(0.0, 0.1)
    elif where == "terminated":
        fmu.terminate()
    elif where == "continuous":
        fmu.enterContinuousTimeMode()
    expect_error(fmu.setInteger, [vr["n_modes"]], [3])
    assert f"fmi2SetInteger: n_modes = 3: n_modes is a fixed parameter (accepted range 0 .. 10): it can be set " \
           f"only before or during initialization, not in {text} (value not taken)" in logger.errors()
    assert fmu.getInteger([vr["n_modes"]]) == [4]


def test_the_states_of_dropped_modes_are_held_at_zero(open_instance, vr):
    fmu, logger = open_instance("cs")
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([vr["q_5"]], [1e-4])
    expect_error(fmu.setInteger, [vr["n_modes"]], [4])      # would drop mode 5, whose state is not 0
    assert "fmi2SetInteger: n_modes = 4 (accepted range 0 .. 10) would drop flexible mode 5, whose state q_5 = " \
           "0.0001 is not 0 (the states of a dropped mode are held at 0; value not taken)" in logger.errors()
    assert fmu.getInteger([vr["n_modes"]]) == [10] and fmu.getReal([vr["q_5"]]) == [1e-4]
    fmu.reset()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    assert fmu.getInteger([vr["n_modes"]]) == [10] and fmu.getReal([vr["q_5"]]) == [0.0]
    fmu.setInteger([vr["n_modes"]], [4])
    fmu.setReal([vr["q_4"], vr["dq_4"], vr["q_5"], vr["dq_10"]], [1e-4, 2e-4, 0.0, -0.0])   # 0 is accepted
    expect_error(fmu.setReal, [vr["q_1"], vr["dq_5"]], [1e-4, 3e-4])
    assert "fmi2SetReal: dq_5 = 0.0003: flexible mode 5 is dropped by n_modes = 4 (accepted range 0 .. 10), its " \
           "states are held at 0 (value not taken)" in logger.errors()
    assert fmu.getReal([vr["q_1"], vr["q_4"], vr["dq_4"], vr["dq_5"]]) == [0.0, 1e-4, 2e-4, 0.0]
    assert np.signbit(fmu.getReal([vr["dq_10"]])[0]) == False    # noqa: E712 -- held at +0


def test_fmu_state_carries_n_modes(open_instance, vr):
    """An FMU state of n_modes = 4 restores n_modes = 4 into an instance of 10 (also serialized), and the
    instance's own state of 10 brings its 10 back: each continues as the instance it was taken from, bit for
    bit."""
    outputs = [vr[n] for n in OUTPUT_NAMES]

    def started(name, k, torque):
        fmu, _ = open_instance("cs", name)
        if k is not None:
            fmu.setInteger([vr["n_modes"]], [k])
        initialize(fmu, vr, zeta=0.004)
        fmu.setReal([vr["torque"], vr["thruster"]], [torque, 1e-3])
        for step in range(30):
            fmu.doStep(step * 0.1, 0.1)
        return fmu

    def run(instance):
        instance.setReal([vr["force"]], [3e-4])
        rows = []
        for step in range(30, 60):
            instance.doStep(step * 0.1, 0.1 if step % 7 else 2.5)
            rows.append(instance.getReal(outputs))
        return np.array(rows)

    four = started("four", 4, 1e-3)
    state = four.getFMUstate()
    serialized = four.serializeFMUstate(state)
    assert serialized[SERIAL_N_MODES_AT:SERIAL_N_MODES_AT + 4] == u32(4)
    first = run(four)
    ten = started("ten", None, -1e-3)
    own = ten.getFMUstate()
    restored = ten.deSerializeFMUstate(serialized)
    ten.setFMUstate(restored)
    assert ten.getInteger([vr["n_modes"]]) == [4]
    assert run(ten).tobytes() == first.tobytes()
    ten.setFMUstate(own)                             # its own state: n_modes 10 again
    assert ten.getInteger([vr["n_modes"]]) == [10]
    untouched = started("untouched", None, -1e-3)
    assert run(ten).tobytes() == run(untouched).tobytes()
    four.setFMUstate(state)                          # in memory too, after the steps
    assert four.getInteger([vr["n_modes"]]) == [4] and run(four).tobytes() == first.tobytes()
    for instance, saved in ((four, state), (ten, own), (ten, restored)):
        instance.freeFMUstate(saved)


# -- no Python: the C host ----------------------------------------------------------------------

@pytest.fixture(scope="module")
def host(unzipped, tmp_path_factory):
    if CC is None:
        missing_tool("no C compiler (cc)")
    exe = tmp_path_factory.mktemp("host") / "host"
    command = [CC, "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", f"-I{unzipped / 'sources'}",
               "-o", str(exe), str(HOST_SOURCE), "-ldl", "-lm"]
    result = subprocess.run(command, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    return exe


@pytest.fixture(scope="module")
def library(unzipped):
    return str(unzipped / "binaries" / "linux64" / "flexsat_native_plant.so")


def host_inputs(dt, steps):
    t = np.arange(steps + 1) * dt
    torque = np.where((t >= 1) & (t < 51), 1e-3, np.where((t >= 51) & (t < 101), -1e-3, 0.0))
    return t, np.vstack([torque, np.where(t >= 30, 5e-4, 0.0), 2e-3 * np.sin(2 * 3.141592653589793 * 0.05 * t)])


def test_c_host_runs_the_binary_without_python(host, library, description, ats_d_plant):
    steps, dt = 1000, 0.1
    result = subprocess.run([str(host), "run", library, description.guid, str(steps), repr(dt), "0.001"],
                            env={}, capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0] == "python_in_process 0"
    rows = np.array([[float(v) for v in line.split()[3:]] for line in lines[1:] if line.startswith("y ")])
    assert rows.shape == (steps, 7)
    t, u = host_inputs(dt, steps)
    ref = reference(ats_d_plant, dt, t, u)[:, 1:]
    errors = np.max(np.abs(rows.T - ref), axis=1) / np.max(np.abs(ref), axis=1)
    assert np.max(errors) < 1e-10, errors


def test_c_host_instantiate_free_cycles(host, library, description):
    result = subprocess.run([str(host), "cycles", library, description.guid, "1000", "24"], env={},
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert "cycles 1000 errors_logged 6000" in result.stdout


def test_c_host_overflow_is_refused_and_changes_nothing(host, library, description):
    """host.c's `overflow`: 1e200 and 1e308 + 1e308 steps, a step whose states overflow, NaN and inf
    communication points, NaN and -inf times, an inf state, derivatives that overflow: each fmi2Error with one
    message; after an overflow the instance is unchanged and the smaller step equals an untouched instance's."""
    result = subprocess.run([str(host), "overflow", library, description.guid, "24"], env={},
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert "overflow refused 9 errors_logged 9" in result.stdout


@pytest.mark.parametrize("command", [["cycles", "1000", "24"], ["run", "1000", "0.1", "0.001"], ["overflow", "24"]])
def test_valgrind_reports_no_leak_and_no_invalid_access(host, library, description, command):
    args = [require_tool("valgrind"), "--leak-check=full", "--show-leak-kinds=all", "--error-exitcode=99",
            "--errors-for-leak-kinds=definite,indirect", str(host), command[0], library, description.guid,
            *command[1:]]
    result = subprocess.run(args, env={}, capture_output=True, text=True, timeout=600)
    report = result.stderr
    assert result.returncode == 0, report[-3000:]
    assert "ERROR SUMMARY: 0 errors from 0 contexts" in report
    assert "Invalid read" not in report and "Invalid write" not in report
    assert "All heap blocks were freed -- no leaks are possible" in report, report[-3000:]


# -- the sources on their own --------------------------------------------------------------------

@needs_cc
def test_sources_compile_on_their_own_and_run(ats_d_fmu, tmp_path, ats_d_plant):
    with zipfile.ZipFile(ats_d_fmu) as archive:
        archive.extractall(tmp_path / "fmu")
    sources = tmp_path / "sources"
    shutil.copytree(tmp_path / "fmu" / "sources", sources)
    binary = tmp_path / "fmu" / "binaries" / "linux64" / "flexsat_native_plant.so"
    binary.unlink()
    command = [CC, "-std=c99", "-O2", "-shared", "-fPIC", "-Wall", "-Wextra", "-pedantic", "-Werror",
               "-o", str(binary), str(sources / "flexsat_native_plant.c"), "-lm"]
    result = subprocess.run(command, capture_output=True, text=True, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    dt = 0.1
    t, u, sim = simulate(tmp_path / "fmu", "CoSimulation", dt, 300)
    errors = relative_errors(sim, reference(ats_d_plant, dt, t, u), OUTPUT_NAMES)
    assert max(errors.values()) < 1e-10, errors


@needs_cc
def test_sources_compile_with_a_function_prefix_and_hold_no_mutable_static_data(unzipped, tmp_path):
    obj = tmp_path / "plant.o"
    command = [CC, "-std=c99", "-O2", "-c", "-fPIC", "-Wall", "-Wextra", "-Werror",
               "-DFMI2_FUNCTION_PREFIX=flexsat_native_plant_", "-o", str(obj),
               str(unzipped / "sources" / "flexsat_native_plant.c")]
    result = subprocess.run(command, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    require_tool("nm"), require_tool("size")
    symbols = subprocess.run(["nm", "--defined-only", str(obj)], capture_output=True, text=True).stdout
    exported = sorted(line.split()[2] for line in symbols.splitlines() if line.split()[1] == "T")
    assert len(exported) == 44 and all(name.startswith("flexsat_native_plant_fmi2") for name in exported)
    sections = subprocess.run(["size", "-A", str(obj)], capture_output=True, text=True).stdout
    sizes = dict(re.findall(r"^(\.\S+)\s+(\d+)", sections, re.M))
    writable = {name: int(size) for name, size in sizes.items()
                if (name.startswith((".data", ".bss")) and not name.startswith(".data.rel.ro")) and int(size)}
    assert writable == {}, f"mutable static data: {writable}"


def test_a_missing_tool_fails_the_run_in_ci_and_skips_elsewhere(monkeypatch):
    """CI installs cc, valgrind and binutils (.ci/run); there a test that lacks one must not pass by skipping."""
    import conftest
    monkeypatch.setattr(conftest, "IN_CI", True)
    with pytest.raises(pytest.fail.Exception, match="no-such-tool-flexsat is not installed; CI must have it"):
        conftest.require_tool("no-such-tool-flexsat")
    monkeypatch.setattr(conftest, "IN_CI", False)
    with pytest.raises(pytest.skip.Exception):
        conftest.require_tool("no-such-tool-flexsat")


# -- conformance: what every importer checks (issue "FMUs that every tool accepts") -----------

FMI_OK, FMI_WARNING, FMI_DISCARD = 0, 1, 2
DO_STEP_STATUS, PENDING_STATUS, LAST_SUCCESSFUL_TIME, TERMINATED = 0, 1, 2, 3     # fmi2StatusKind


def raw_status_call(fmu, function, kind, value_type):
    """fmi2Get<Type>Status called directly (fmpy raises on fmi2Discard): (status, value)."""
    call = getattr(fmu.dll, function)
    call.argtypes, call.restype = [ctypes.c_void_p, ctypes.c_int, ctypes.POINTER(value_type)], ctypes.c_int
    value = value_type()
    return call(fmu.component, kind, ctypes.byref(value)), value


STATUS_FUNCTIONS = {"fmi2GetStatus": ctypes.c_int, "fmi2GetRealStatus": ctypes.c_double,
                    "fmi2GetIntegerStatus": ctypes.c_int, "fmi2GetBooleanStatus": ctypes.c_int,
                    "fmi2GetStringStatus": ctypes.c_char_p}
#: function -> the status kinds it cannot provide (fmi2DoStep is synchronous: never fmi2Pending)
UNSUPPORTED_KINDS = {"fmi2GetStatus": (DO_STEP_STATUS, PENDING_STATUS, LAST_SUCCESSFUL_TIME, TERMINATED),
                     "fmi2GetRealStatus": (DO_STEP_STATUS, PENDING_STATUS, TERMINATED),
                     "fmi2GetIntegerStatus": (DO_STEP_STATUS, PENDING_STATUS, LAST_SUCCESSFUL_TIME, TERMINATED),
                     "fmi2GetBooleanStatus": (DO_STEP_STATUS, PENDING_STATUS, LAST_SUCCESSFUL_TIME),
                     "fmi2GetStringStatus": (DO_STEP_STATUS, PENDING_STATUS, LAST_SUCCESSFUL_TIME, TERMINATED)}


@pytest.mark.parametrize("logging_on", [False, True])
@pytest.mark.parametrize("function", list(STATUS_FUNCTIONS))
def test_an_unsupported_status_kind_is_discarded_and_the_instance_goes_on(open_instance, vr, function, logging_on):
    """FMI 2.0, 2.1.3: fmi2Discard "is returned also if the slave is not able to return the required status
    information"; the message is shown in debug mode only; the next step is taken."""
    fmu, logger = open_instance("cs")
    if logging_on:
        fmu.setDebugLogging(True, [])
    initialize(fmu, vr)
    fmu.doStep(0.0, 0.1)
    for kind in UNSUPPORTED_KINDS[function]:
        status, _ = raw_status_call(fmu, function, kind, STATUS_FUNCTIONS[function])
        assert status == FMI_DISCARD, (function, kind)
    fmu.doStep(0.1, 0.1)                                 # not in an error state
    assert fmu.getRealStatus(LAST_SUCCESSFUL_TIME) == pytest.approx(0.2)
    assert fmu.getBooleanStatus(TERMINATED) is False
    discards = [m for m in logger.messages if m[1] == FMI_DISCARD]
    assert not logger.errors()
    if logging_on:
        assert len(discards) == len(UNSUPPORTED_KINDS[function])
        assert all(m[2] == "logStatusDiscard" and m[3].startswith(f"{function}: status kind") for m in discards)
    else:
        assert discards == []


def test_an_unknown_log_category_is_a_warning_and_the_known_ones_are_taken(open_instance, vr):
    fmu, logger = open_instance("cs")
    set_debug_logging = fmu.dll.fmi2SetDebugLogging
    set_debug_logging.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_size_t, ctypes.POINTER(ctypes.c_char_p)]
    set_debug_logging.restype = ctypes.c_int
    categories = (ctypes.c_char_p * 2)(b"logEvents", b"logCalls")
    assert set_debug_logging(fmu.component, 1, 2, categories) == FMI_WARNING
    warnings_ = [m for m in logger.messages if m[1] == FMI_WARNING]
    assert len(warnings_) == 1 and warnings_[0][2] == "logStatusWarning"
    assert 'unknown log category "logEvents" ignored' in warnings_[0][3]
    initialize(fmu, vr)                                  # the instance goes on, logCalls is on
    fmu.doStep(0.0, 0.1)
    assert any(m[2] == "logCalls" for m in logger.messages)
    assert not logger.errors()


def test_log_categories_are_declared(description):
    assert [c.name for c in description.logCategories] == ["logStatusError", "logStatusWarning", "logStatusDiscard",
                                                         "logCalls", "logAll"]


def test_bounds_default_experiment_display_units_and_generation_tool(ats_d_fmu, description):
    from importlib import metadata

    import math
    by_name = {v.name: v for v in description.modelVariables}
    assert (by_name["n_modes"].min, by_name["n_modes"].max) == ("0", "10")
    zeta = by_name["zeta"]
    assert float(zeta.min) == 0 and float(zeta.max) == math.nextafter(1.0, 0.0) < 1
    satellite = Satellite.ats_d().to_si()
    positive = {"boom_length", "boom_mass_per_length", "boom_bending_stiffness"}
    for name in ("body_mass", "body_inertia", "body_radius", "tip_mass", *positive):
        variable = by_name[name]
        assert float(variable.start) == getattr(satellite, name)
        assert variable.min is not None and (float(variable.min) > 0) == (name in positive), name
        assert float(variable.min) <= float(variable.start)
    experiment = description.defaultExperiment
    assert (float(experiment.startTime), float(experiment.stopTime), float(experiment.stepSize)) == (0, 1000, 0.1)
    units = {u.name: u for u in description.unitDefinitions}
    for unit, display in (("rad", "deg"), ("rad/s", "deg/s")):
        (shown,) = units[unit].displayUnits
        assert shown.name == display and shown.factor == pytest.approx(180 / math.pi, rel=1e-15)
    assert by_name["attitude"].declaredType is None
    assert (by_name["attitude"].displayUnit, by_name["rate"].displayUnit) == ("deg", "deg/s")
    assert by_name["translation"].displayUnit is None
    assert description.generationTool == f"flexsat {metadata.version('flexsat')} (fmu.native)"
    assert validate_fmu(str(ats_d_fmu)) == []            # fmpy's schema check and its rules


def test_guid_is_a_fingerprint_of_the_build(ats_d_fmu, description, tmp_path):
    """Identical builds get the same GUID (reproducible, here the command line and the API), a build that
    differs in its nominal input another one, formatted {8-4-4-4-12} (a UUID)."""
    same = build_native_fmu(out_dir=tmp_path / "same")
    other = build_native_fmu(out_dir=tmp_path / "other", nominal_input=2e-3)
    guids = [read_model_description(str(p)).guid for p in (ats_d_fmu, same, other)]
    assert guids[0] == description.guid == guids[1] != guids[2]
    for guid in guids:
        assert re.fullmatch(r"\{[0-9a-f]{8}-[0-9a-f]{4}-8[0-9a-f]{3}-[89ab][0-9a-f]{3}-[0-9a-f]{12}\}", guid)
    with zipfile.ZipFile(same) as archive:
        assert f'#define FLEXSAT_GUID "{guids[1]}"'.encode() in archive.read("sources/modal_data.h")
    assert validate_fmu(str(other)) == []


def test_guid_changes_with_the_template_and_the_compiler_flags(monkeypatch):
    import fmu.native as native
    args = ("/* header */", b"<description/>", b"/* template */", 1e-3)
    base = native._fingerprint(*args)
    assert native._fingerprint(*args) == base
    assert native._fingerprint("/* header 2 */", *args[1:]) != base
    assert native._fingerprint(args[0], b"<description />", *args[2:]) != base
    assert native._fingerprint(*args[:2], b"/* template 2 */", args[3]) != base
    assert native._fingerprint(*args[:3], 2e-3) != base
    original = native.compile_command
    monkeypatch.setattr(native, "compile_command", lambda *a, **k: original(*a, extra=("-ffast-math",), **k))
    assert native._fingerprint(*args) != base
