"""The Python-free native plant FMU of a general satellite (fmu/native.py with a GeneralSatellite).

- the three-axis signals of `statespace.general_plant.general_signals` (and
  the stations') are scalar FMI variables of the same names and SI units;
  the states are the plant's (six rigid-body blocks first); no satellite
  constants, ``n_modes`` a fixed parameter, ``zeta`` tunable; the header names the
  satellite and its hash; the sources compile with -pedantic;
- Co-Simulation with piecewise-constant inputs on several inputs equals
  python-control's simulation of the exactly discretized plant to 1e-10
  relative on every output (small and large steps); Model Exchange
  derivatives and outputs equal A x + B u and C x at a state, for a zeta
  set through FMI; the same with ``n_modes`` = k < 6 against
  ``truncate(plant, k)``, and n_modes out of range or set after
  initialization refused;
- a bad zeta set through FMI is fmi2Error with a message (also from
  simulate_fmu), not a crash;
- ``--station`` of the general syntax NAME:QUANTITY:DISTANCE:BOOM; the
  planar syntax on a general satellite and the general one on the paper's
  satellite, bad names, booms, distances and clashes are one-line errors
  naming --station, before any work.

Three FMUs, built once per module: examples/four_booms_3d.toml (by the
documented command, with stations), examples/science_satellite.toml (a
torsion boom, thrusters on the body and on a boom; by `build_native_fmu`)
and examples/sail_cross.toml (a symmetric cross of four booms, whose modes
come in repeated pairs; by `build_native_fmu`, with a station).
"""

import os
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

import fmu.native  # noqa: E402
from fmu.native import build_native_fmu  # noqa: E402
from statespace import Satellite, Station, discretize, plant  # noqa: E402
from statespace.general_plant import BoomStation, general_signals  # noqa: E402
from statespace.plant import truncate  # noqa: E402
from statespace.signals import unit_of_kind  # noqa: E402

from conftest import missing_tool  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
FMI_ERROR = 3
CC = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
MODES = 6
ZETA = 2e-3
FOUR_BOOMS = REPO / "examples" / "four_booms_3d.toml"
SCIENCE = REPO / "examples" / "science_satellite.toml"
SAIL_CROSS = REPO / "examples" / "sail_cross.toml"
FOUR_BOOMS_STATIONS = (BoomStation("a_mid", "a", 3.0, "deflection"),
                       BoomStation("c_torque", "c", 2.5, "torsional_moment"))
SCIENCE_STATIONS = (BoomStation("mag_twist", "magnetometer", 12.0, "twist"),
                    BoomStation("antenna_moment", "antenna_plus_y", 4.0, "bending_moment"))
SAIL_CROSS_STATIONS = (BoomStation("sail_mid", "boom_plus_y", 5.0, "deflection"),)


class Built:
    """A built FMU with its satellite (SI), stations, plant, model description and unzipped folder."""

    def __init__(self, path, satellite, stations, unzip_dir):
        self.path = path
        self.satellite = satellite.to_si()
        self.stations = stations
        self.plant = plant(self.satellite, modes=MODES, zeta=ZETA, stations=stations)
        self.description = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.description.modelVariables}
        self.unzipped = Path(extract(str(path), unzipdir=str(unzip_dir)))
        self.inputs = list(self.plant.input_labels)
        self.outputs = list(self.plant.output_labels)
        self.states = list(self.plant.state_labels)


@pytest.fixture(scope="module")
def four_booms(tmp_path_factory):
    """four_booms_3d.toml, 6 modes, two stations: built by the documented command in a separate process."""
    if CC is None:
        missing_tool("no C compiler (cc): the native FMU is compiled at build time")
    out = tmp_path_factory.mktemp("native_four_booms")
    command = [sys.executable, "-m", "fmu.native", "--out", str(out), "--satellite", str(FOUR_BOOMS),
               "--modes", str(MODES), "--zeta", str(ZETA), "--name", "flexsat_native_four_booms"]
    for s in FOUR_BOOMS_STATIONS:
        command += ["--station", f"{s.name}:{s.quantity}:{s.distance}:{s.boom}"]
    result = subprocess.run(command, cwd=REPO, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    path = Path(result.stdout.strip())
    assert path == out / "flexsat_native_four_booms.fmu"
    return Built(path, Satellite.from_toml(FOUR_BOOMS), FOUR_BOOMS_STATIONS, tmp_path_factory.mktemp("unzipped"))


@pytest.fixture(scope="module")
def science(tmp_path_factory):
    """science_satellite.toml (a torsion boom, 13 thrusters, one on a boom), 6 modes: by build_native_fmu."""
    if CC is None:
        missing_tool("no C compiler (cc): the native FMU is compiled at build time")
    satellite = Satellite.from_toml(SCIENCE)
    path = build_native_fmu(satellite, modes=MODES, zeta=ZETA, out_dir=tmp_path_factory.mktemp("native_science"),
                            stations=SCIENCE_STATIONS, name="flexsat_native_science")
    return Built(path, satellite, SCIENCE_STATIONS, tmp_path_factory.mktemp("unzipped"))


@pytest.fixture(scope="module")
def sail_cross(tmp_path_factory):
    """sail_cross.toml (four identical booms in a cross: repeated frequencies), 6 modes, a station: by
    build_native_fmu."""
    if CC is None:
        missing_tool("no C compiler (cc): the native FMU is compiled at build time")
    satellite = Satellite.from_toml(SAIL_CROSS)
    path = build_native_fmu(satellite, modes=MODES, zeta=ZETA, out_dir=tmp_path_factory.mktemp("native_sail_cross"),
                            stations=SAIL_CROSS_STATIONS, name="flexsat_native_sail_cross")
    return Built(path, satellite, SAIL_CROSS_STATIONS, tmp_path_factory.mktemp("unzipped"))


@pytest.fixture(params=["four_booms", "science", "sail_cross"])
def built(request):
    return request.getfixturevalue(request.param)


class Logger:
    """fmi2 callbacks that record the messages of fmi2Error."""

    def __init__(self):
        self.messages = []
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(self._log)
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)

    def _log(self, environment, instance, status, category, message):
        self.messages.append((status, message.decode()))

    def errors(self):
        return [m for status, m in self.messages if status == FMI_ERROR]


@pytest.fixture
def open_instance():
    """open_instance(built, kind="cs"|"me") -> (fmu, logger); freed at the end of the test."""
    opened = []

    def open_(built, kind="cs"):
        cls = FMU2Slave if kind == "cs" else FMU2Model
        instance = cls(guid=built.description.guid, unzipDirectory=str(built.unzipped),
                       modelIdentifier=built.description.coSimulation.modelIdentifier, instanceName="instance")
        logger = Logger()
        instance.instantiate(callbacks=logger.callbacks)
        opened.append(instance)
        return instance, logger

    yield open_
    for instance in opened:
        instance.freeInstance()


def fmi_unit(kind):
    return unit_of_kind(kind, "SI").replace(" ", ".")


def piecewise_constant_inputs(names, steps, seed=7):
    """(len(names), steps + 1): new values every 10 steps on the body torques and forces and on two
    thrusters (the first and the last: in science_satellite.toml one on a boom), zero on the others."""
    rng = np.random.default_rng(seed)
    driven = [k for k, n in enumerate(names) if n.startswith(("torque_", "force_"))]
    driven += sorted({6, len(names) - 1} & set(range(6, len(names))))      # thrusters, if any
    u = np.zeros((len(names), steps + 1))
    for start in range(0, steps + 1, 10):
        u[driven, start:start + 10] = rng.uniform(-1e-2, 1e-2, (len(driven), 1))
    return u


# -- the model description ------------------------------------------------------------------------

def test_validate_fmu_reports_no_problem(built):
    assert validate_fmu(str(built.path)) == []


def test_angles_and_rates_are_displayed_in_degrees_and_zeta_is_bounded(built):
    by_name = {v.name: v for v in built.description.modelVariables}
    for axis in "xyz":
        assert (by_name[f"attitude_{axis}"].displayUnit, by_name[f"rate_{axis}"].displayUnit) == ("deg", "deg/s")
        assert by_name[f"translation_{axis}"].displayUnit is None
    assert float(by_name["zeta"].max) < 1 and by_name["n_modes"].max is not None
    assert float(built.description.defaultExperiment.stopTime) > 0


def test_variables_are_the_general_signals_with_their_si_units(built):
    inputs, outputs = general_signals(built.satellite, built.stations)
    assert list(inputs) == built.inputs and list(outputs) == built.outputs
    assert built.inputs[:6] == ["torque_x", "torque_y", "torque_z", "force_x", "force_y", "force_z"]
    assert built.inputs[6:] == [t.name for t in built.satellite.thrusters]
    by_name = {v.name: v for v in built.description.modelVariables}
    for signals, causality in ((inputs, "input"), (outputs, "output")):
        chosen = [v.name for v in built.description.modelVariables if v.causality == causality]
        assert chosen == list(signals)
        for name, (kind, text) in signals.items():
            variable = by_name[name]
            assert (variable.type, variable.variability, variable.unit) == ("Real", "continuous", fmi_unit(kind))
            assert variable.description.startswith(text)
    units = {u.name for u in built.description.unitDefinitions}
    assert {fmi_unit(kind) for kind, _ in [*inputs.values(), *outputs.values()]} <= units
    zeta = by_name["zeta"]
    assert (zeta.causality, zeta.variability, float(zeta.start)) == ("parameter", "tunable", ZETA)
    assert [v.name for v in built.description.modelVariables if v.variability == "constant"] == []
    n_modes = by_name["n_modes"]
    assert (n_modes.causality, n_modes.variability, n_modes.type, n_modes.initial) == \
        ("parameter", "fixed", "Integer", "exact")
    assert (int(n_modes.start), int(n_modes.min), int(n_modes.max)) == (MODES, 0, MODES)
    assert built.description.numberOfContinuousStates == 2 * (6 + MODES)
    states = [v.name for v in built.description.modelVariables if v.name.startswith(("q_", "dq_"))]
    assert states == built.states
    assert states[:12] == [f"{d}q_{m}" for m in ("translation_x", "translation_y", "translation_z", "rotation_1",
                                                 "rotation_2", "rotation_3") for d in ("", "d")]
    assert [d.variable.name for d in built.description.derivatives] == [f"der({s})" for s in states]
    assert by_name["q_rotation_2"].description.startswith("modal coordinate of the rigid-body rotation mode about "
                                                          "principal axis 2")
    assert built.satellite.name in built.description.description
    assert "general satellite" in built.description.description


def test_the_header_names_the_satellite_and_its_hash_and_the_sources_compile_pedantically(built, tmp_path):
    header = (built.unzipped / "sources" / "modal_data.h").read_text()
    assert f"Satellite: {built.satellite.name} (SI)" in header
    assert f"Satellite sha256 (its SI description, GeneralSatellite.as_dict as JSON): " \
           f"{fmu.native._satellite_hash(built.satellite)}" in header
    assert "#define FLEXSAT_N_RIGID 6" in header and "#define FLEXSAT_N_REAL_CONSTANTS 0" in header
    result = subprocess.run([CC, "-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", "-fsyntax-only",
                             str(built.unzipped / "sources" / "flexsat_native_plant.c")], capture_output=True,
                            text=True)
    assert result.returncode == 0, result.stderr


# -- simulation against python-control ------------------------------------------------------------

def co_simulate(built, open_instance, dt, steps, n_modes=None):
    """(times, inputs, outputs (outputs, steps + 1), the dropped states (states, steps + 1)) of a Co-Simulation
    with piecewise-constant inputs, n_modes set in initialization mode if given."""
    u = piecewise_constant_inputs(built.inputs, steps)
    t = np.arange(steps + 1) * dt
    instance, logger = open_instance(built, "cs")
    instance.setupExperiment(startTime=0.0)
    instance.enterInitializationMode()
    if n_modes is not None:
        instance.setInteger([built.vr["n_modes"]], [n_modes])
    instance.exitInitializationMode()
    input_vrs = [built.vr[n] for n in built.inputs]
    output_vrs = [built.vr[n] for n in built.outputs]
    dropped = [built.vr[s] for s in built.states[2 * (6 + (MODES if n_modes is None else n_modes)):]]
    result = np.zeros((len(built.outputs), steps + 1))
    held = np.zeros((len(dropped), steps + 1))
    result[:, 0] = instance.getReal(output_vrs)
    for k in range(steps):
        instance.setReal(input_vrs, list(u[:, k]))
        instance.doStep(currentCommunicationPoint=t[k], communicationStepSize=dt)
        result[:, k + 1] = instance.getReal(output_vrs)
        held[:, k + 1] = instance.getReal(dropped) if dropped else []
    assert logger.errors() == []
    return t, u, result, held


def output_errors(result, reference):
    """max |fmu - reference| / max |reference| per output; an output the reference holds at 0 must be exactly 0."""
    scale = np.max(np.abs(reference), axis=1)
    difference = np.max(np.abs(result - reference), axis=1)
    return np.where(scale > 0, difference / np.where(scale > 0, scale, 1.0), np.where(difference == 0, 0.0, np.inf))


@pytest.mark.parametrize("dt, steps", [(0.1, 300), (5.0, 40)])
def test_co_simulation_matches_python_control(built, open_instance, dt, steps):
    t, u, result, _ = co_simulate(built, open_instance, dt, steps)
    reference = control.forced_response(discretize(built.plant, dt), T=t, U=u).outputs
    scale = np.max(np.abs(reference), axis=1)
    assert np.all(scale > 0), [n for n, s in zip(built.outputs, scale) if s == 0]
    errors = output_errors(result, reference)
    worst = int(np.argmax(errors))
    assert errors[worst] < 1e-10, (built.outputs[worst], errors[worst])


@pytest.mark.parametrize("k", [0, 2])
@pytest.mark.parametrize("dt, steps", [(0.1, 300), (5.0, 40)])
def test_co_simulation_with_fewer_modes_matches_the_truncated_plant(built, open_instance, k, dt, steps):
    """n_modes = k < 6: python-control's simulation of discretize(truncate(plant(N = 6), k), dt), every output to
    1e-10 (measured below 1e-13); the dropped modes' states stay exactly 0."""
    t, u, result, held = co_simulate(built, open_instance, dt, steps, n_modes=k)
    system = truncate(built.plant, k)
    assert system.nstates == 2 * (6 + k)
    reference = control.forced_response(discretize(system, dt), T=t, U=u).outputs
    errors = output_errors(result, reference)
    worst = int(np.argmax(errors))
    assert errors[worst] < 1e-10, (built.outputs[worst], errors[worst])
    assert held.shape[0] == 2 * (MODES - k) and np.all(held == 0)
    full = control.forced_response(discretize(built.plant, dt), T=t, U=u).outputs
    assert np.max(output_errors(reference, full)) > 1e-6      # the dropped modes are felt


def test_the_sail_cross_keeps_a_repeated_pair_of_frequencies(sail_cross):
    """The symmetric cross's FMU has two flexible blocks of one frequency (which it steps as any other)."""
    from statespace.plant import modal_parameters
    omega = np.sort(modal_parameters(sail_cross.plant)[0][6:])
    assert np.any(np.diff(omega) <= 1e-9 * omega[-1]), omega


def test_model_exchange_derivatives_and_outputs_are_the_plant_at_a_state(built, open_instance):
    zeta = 0.03
    system = plant(built.satellite, modes=MODES, zeta=zeta, stations=built.stations)
    a, b, c = (np.asarray(m, float) for m in (system.A, system.B, system.C))
    rng = np.random.default_rng(3)
    n = len(built.states)
    x = rng.uniform(-1e-3, 1e-3, n)
    u = rng.uniform(-1e-2, 1e-2, len(built.inputs))
    instance, logger = open_instance(built, "me")
    instance.setupExperiment(startTime=0.0)
    instance.enterInitializationMode()
    instance.setReal([built.vr["zeta"]], [zeta])
    instance.setReal([built.vr[s] for s in built.states], list(x))
    instance.setReal([built.vr[i] for i in built.inputs], list(u))
    instance.exitInitializationMode()
    instance.enterContinuousTimeMode()
    buffer = (fmpy.fmi2.fmi2Real * n)()
    instance.getDerivatives(buffer, n)
    expected = a @ x + b @ u
    np.testing.assert_allclose(np.array(buffer[:]), expected, rtol=1e-13, atol=1e-15 * np.max(np.abs(expected)))
    derivatives = instance.getReal([built.vr[f"der({s})"] for s in built.states])
    np.testing.assert_array_equal(derivatives, buffer[:])
    y = c @ x
    np.testing.assert_allclose(instance.getReal([built.vr[o] for o in built.outputs]), y, rtol=1e-13,
                               atol=1e-15 * np.max(np.abs(y)))
    instance.getNominalsOfContinuousStates(buffer, n)
    nominals = np.array(buffer[:])
    assert np.all(np.isfinite(nominals) & (nominals > 0)) and not np.all(nominals == 1.0)
    assert logger.errors() == []


@pytest.mark.parametrize("k", [0, 3])
def test_model_exchange_derivatives_with_fewer_modes_are_the_truncated_plant(built, open_instance, k):
    zeta = 0.03
    system = truncate(plant(built.satellite, modes=MODES, zeta=zeta, stations=built.stations), k)
    a, b, c = (np.asarray(m, float) for m in (system.A, system.B, system.C))
    rng = np.random.default_rng(5)
    n, kept = len(built.states), system.nstates
    x = rng.uniform(-1e-3, 1e-3, n)                    # nonzero on the dropped blocks too: held at 0
    u = rng.uniform(-1e-2, 1e-2, len(built.inputs))
    instance, logger = open_instance(built, "me")
    instance.setInteger([built.vr["n_modes"]], [k])
    instance.setupExperiment(startTime=0.0)
    instance.enterInitializationMode()
    instance.setReal([built.vr["zeta"]], [zeta])
    instance.setReal([built.vr[i] for i in built.inputs], list(u))
    instance.exitInitializationMode()
    instance.enterContinuousTimeMode()
    buffer = (fmpy.fmi2.fmi2Real * n)(*x)
    instance.setContinuousStates(buffer, n)
    instance.getContinuousStates(buffer, n)
    assert np.array(buffer[:]).tobytes() == np.where(np.arange(n) < kept, x, 0.0).tobytes()
    instance.getDerivatives(buffer, n)
    expected = a @ x[:kept] + b @ u
    np.testing.assert_allclose(np.array(buffer[:kept]), expected, rtol=1e-13, atol=1e-15 * np.max(np.abs(expected)))
    assert np.all(np.array(buffer[kept:]) == 0)
    y = c @ x[:kept]
    np.testing.assert_allclose(instance.getReal([built.vr[o] for o in built.outputs]), y, rtol=1e-13,
                               atol=1e-15 * np.max(np.abs(y)))
    assert logger.errors() == []


# -- bad values through FMI --------------------------------------------------------------------

@pytest.mark.parametrize("zeta, text", [(1.5, "1.5"), (-1.0, "-1"), (float("nan"), "nan")])
def test_bad_zeta_is_refused_at_set_real(four_booms, open_instance, zeta, text):
    instance, logger = open_instance(four_booms, "cs")
    instance.setupExperiment(startTime=0.0)
    instance.enterInitializationMode()
    with pytest.raises(FMICallException) as caught:
        instance.setReal([four_booms.vr["zeta"]], [zeta])
    assert caught.value.status == FMI_ERROR
    assert f"fmi2SetReal: zeta = {text} out of range [0, 1) (value not taken)" in logger.errors()
    assert instance.getReal([four_booms.vr["zeta"]]) == [ZETA]


def test_simulate_fmu_with_bad_zeta_raises_error_not_fatal(science):
    with pytest.raises(FMICallException) as caught:
        simulate_fmu(str(science.path), fmi_type="CoSimulation", start_values={"zeta": 1.5}, stop_time=1.0)
    assert caught.value.status == FMI_ERROR


def test_n_modes_is_a_fixed_parameter_of_0_to_the_compiled_count(four_booms, open_instance):
    instance, logger = open_instance(four_booms, "cs")
    instance.setupExperiment(startTime=0.0)
    instance.enterInitializationMode()
    assert instance.getInteger([four_booms.vr["n_modes"]]) == [MODES]
    for value in (MODES + 1, -1):
        with pytest.raises(FMICallException):
            instance.setInteger([four_booms.vr["n_modes"]], [value])
        assert f"fmi2SetInteger: n_modes = {value} out of range 0 .. {MODES} (flexible modes kept, of the {MODES} " \
               f"this FMU is compiled with; value not taken)" in logger.errors()
        assert instance.getInteger([four_booms.vr["n_modes"]]) == [MODES]
        instance.reset()
        instance.setupExperiment(startTime=0.0)
        instance.enterInitializationMode()
    instance.setInteger([four_booms.vr["n_modes"]], [2])
    instance.exitInitializationMode()
    with pytest.raises(FMICallException):
        instance.setInteger([four_booms.vr["n_modes"]], [3])
    assert f"fmi2SetInteger: n_modes = 3: n_modes is a fixed parameter (accepted range 0 .. {MODES}): it can be set " \
           f"only before or during initialization, not in step complete (value not taken)" in logger.errors()
    assert instance.getInteger([four_booms.vr["n_modes"]]) == [2]


# -- the station syntax and the satellite file ---------------------------------------------------

def st(text):
    return ["--station", text]


SCIENCE_ARGS = ["--satellite", str(SCIENCE)]
# (id, options, exit status, what the one-line message must contain)
STATION_CASES = [
    ("planar-displacement-on-general", SCIENCE_ARGS + st("s:displacement:1.0"), 2,
     ["argument --station", "'s:displacement:1.0'", "station syntax of the paper's two-boom satellite",
      "NAME:QUANTITY:DISTANCE:BOOM"]),
    ("planar-boom-number-on-general", SCIENCE_ARGS + st("m:bending_moment:1.0:2"), 2,
     ["argument --station", "'m:bending_moment:1.0:2'", "paper's two-boom satellite", "general satellite"]),
    ("planar-no-boom-on-general", SCIENCE_ARGS + st("m:bending_moment:1.0"), 2,
     ["argument --station", "BOOM is missing", "NAME:QUANTITY:DISTANCE:BOOM"]),
    ("general-on-planar", st("t:twist:1.0:magnetometer"), 2,
     ["argument --station", "'t:twist:1.0:magnetometer'", "station syntax of a general satellite",
      "NAME:QUANTITY:POSITION[:BOOM]"]),
    ("general-boom-name-on-planar", st("m:bending_moment:1.0:magnetometer"), 2,
     ["argument --station", "BOOM 'magnetometer' must be 1 or 2", "general satellite"]),
    ("syntax", SCIENCE_ARGS + st("m:deflection"), 2, ["argument --station", "NAME:QUANTITY:DISTANCE:BOOM"]),
    ("distance-text", SCIENCE_ARGS + st("m:deflection:tip:magnetometer"), 2,
     ["argument --station", "DISTANCE 'tip' is not a number"]),
    ("unknown-quantity", SCIENCE_ARGS + st("m:torsion:1.0:magnetometer"), 1,
     ["--station 'm:torsion:1.0:magnetometer': quantity 'torsion' must be one of 'deflection', 'bending_moment', "
      "'twist', 'torsional_moment'"]),
    ("unknown-boom", SCIENCE_ARGS + st("m:deflection:1.0:mast"), 1,
     ["--station 'm:deflection:1.0:mast': boom 'mast' must be the name of one of the satellite's booms",
      "'magnetometer', 'antenna_plus_y', 'antenna_minus_y'"]),
    ("beyond-tip", SCIENCE_ARGS + st("m:twist:20.5:magnetometer"), 1,
     ["--station 'm:twist:20.5:magnetometer': distance 20.5 is off the boom", "[0, 20] m"]),
    ("before-root", SCIENCE_ARGS + st("m:twist:-0.1:antenna_plus_y"), 1, ["distance -0.1 is off the boom",
                                                                         "[0, 12] m"]),
    ("distance-nan", SCIENCE_ARGS + st("m:twist:nan:magnetometer"), 1, ["distance nan is not a finite number"]),
    ("name-not-identifier", SCIENCE_ARGS + st("1st:twist:1.0:magnetometer"), 1,
     ["name '1st' is not a valid variable name"]),
    ("clashes-output", SCIENCE_ARGS + st("attitude_x:twist:1.0:magnetometer"), 1,
     ["output 'attitude_x' clashes with the FMU's standard output"]),
    ("clashes-boom-output", SCIENCE_ARGS + st("magnetometer_root_moment:deflection:1.0:magnetometer"), 1,
     ["output 'magnetometer_root_moment_1' clashes with the FMU's standard output"]),
    ("clashes-thruster-input", SCIENCE_ARGS + st("magnetometer_tip_z:twist:1.0:magnetometer"), 1,
     ["output 'magnetometer_tip_z' clashes with the FMU's input"]),
    ("clashes-zeta", SCIENCE_ARGS + st("zeta:twist:1.0:magnetometer"), 1, ["'zeta' clashes with the FMU's parameter"]),
    ("clashes-n-modes", SCIENCE_ARGS + st("n_modes:twist:1.0:magnetometer"), 1,
     ["'n_modes' clashes with the FMU's parameter"]),
    ("clashes-state", SCIENCE_ARGS + st("q:deflection:1.0:magnetometer"), 1,
     ["output 'q_1' clashes with the FMU's state"]),
    ("clashes-rigid-state", SCIENCE_ARGS + st("dq_rotation_3:twist:1.0:magnetometer"), 1,
     ["'dq_rotation_3' clashes with the FMU's state"]),
    ("duplicate-name", SCIENCE_ARGS + st("s:twist:1.0:magnetometer") + st("s:twist:2.0:magnetometer"), 1,
     ["--station 's:twist:2.0:magnetometer': name 's' is already used by --station 's:twist:1.0:magnetometer'"]),
    ("duplicate-output", SCIENCE_ARGS + st("s:deflection:1.0:magnetometer") + st("s_2:twist:2.0:magnetometer"), 1,
     ["--station 's_2:twist:2.0:magnetometer': output 's_2' is already an output of --station "
      "'s:deflection:1.0:magnetometer'"]),
    ("satellite-missing", ["--satellite", "{tmp}/missing.toml"], 1, ["--satellite", "missing.toml", "no such file"]),
]


@pytest.mark.parametrize("options, status, needles", [c[1:] for c in STATION_CASES], ids=[c[0] for c in STATION_CASES])
def test_bad_stations_are_one_line_errors_before_any_work(tmp_path, capsys, monkeypatch, options, status, needles):
    def no_work(*args, **kwargs):
        raise AssertionError("the modal data were computed for a request that is refused")

    monkeypatch.setattr(fmu.native, "_modal_data", no_work)
    out = tmp_path / "out"
    options = [o.replace("{tmp}", str(tmp_path)) for o in options]
    try:
        returned = fmu.native.main(["--out", str(out), *options])
    except SystemExit as exit_:          # argparse's own errors
        returned = exit_.code
    captured = capsys.readouterr()
    assert returned == status
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), captured.err
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    assert captured.out == "" and not out.exists()


def test_the_command_refuses_the_planar_station_syntax_on_a_general_satellite(tmp_path):
    result = subprocess.run([sys.executable, "-m", "fmu.native", "--out", str(tmp_path / "out"), *SCIENCE_ARGS,
                             *st("mid:displacement:5.0")], cwd=REPO, capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and result.stdout == "" and "Traceback" not in result.stderr
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith("error: argument --station: station 'mid:displacement:5.0': that is the station syntax "
                           "of the paper's two-boom satellite")
    assert not (tmp_path / "out").exists()


def test_build_native_fmu_refuses_a_station_of_the_other_schema(tmp_path, monkeypatch):
    monkeypatch.setattr(fmu.native, "_modal_data", None)       # refused before any work
    general = Satellite.from_toml(SCIENCE)
    with pytest.raises(ValueError, match=r"stations\[0\]: a statespace.Station is a station of the paper's "
                                         r"two-boom satellite; 'science satellite' is a general satellite"):
        build_native_fmu(general, out_dir=tmp_path / "out", stations=[Station("s", "displacement", 1.0)])
    with pytest.raises(ValueError, match=r"stations\[0\]: a BoomStation is a station of a general satellite"):
        build_native_fmu(Satellite.ats_d(), out_dir=tmp_path / "out", stations=[BoomStation("s", "a", 1.0)])
    with pytest.raises(ValueError, match=r"stations\[1\]: distance 30.0 is off the boom"):
        build_native_fmu(general, out_dir=tmp_path / "out",
                         stations=[SCIENCE_STATIONS[0], BoomStation("s", "magnetometer", 30.0)])
    assert not (tmp_path / "out").exists()


def test_load_satellite_takes_both_schemas():
    assert fmu.native.load_satellite(SCIENCE) == Satellite.from_toml(SCIENCE)
    assert type(fmu.native.load_satellite(REPO / "examples" / "ats_d_general.toml")).__name__ == "GeneralSatellite"


def test_the_fmu_holds_its_sources_and_a_binary(four_booms):
    with zipfile.ZipFile(four_booms.path) as archive:
        names = set(archive.namelist())
    platform_name, extension = fmu.native._platform()
    assert {"modelDescription.xml", "sources/flexsat_native_plant.c", "sources/modal_data.h",
            f"binaries/{platform_name}/flexsat_native_four_booms{extension}"} <= names
