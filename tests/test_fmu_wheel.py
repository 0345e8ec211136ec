"""The reaction-wheel FMU (flexsat_wheel.fmu, `fmu.build.build_wheel_fmu`), checked with fmpy.

- `fmpy.validation.validate_fmu` finds no problem; the model description is
  the variable table (SI units, bounds on every parameter, feed-through of
  ``torque_command`` to ``torque`` only, the one step size ``dt``), and its
  defaults are scenarios/closed_loop.py's wheel converted to SI;
- the FMU equals `controllers.reaction_wheel.ReactionWheel` stepped directly
  (same parameters and commands, with saturation, a speed-limit hit, the
  wheel stopping and held by Coulomb friction) to 1e-12 over 500 steps;
- independently of the model: with no friction, a rigid body J theta'' =
  torque (the FMU's torque held over each step, integrated exactly) and the
  wheel keep their total angular momentum to 1e-12 relative;
- a wrong communication step, bad parameters and a bad state give fmi2Error
  (not fatal) naming the cause; the FMU state round trips, also serialized
  into another instance;
- the FMU runs its bundled code, also in a fresh process outside the
  repository; a build in a fresh process (what `build_wheel_fmu` does after
  an FMU's pythonfmu was loaded) gives the same GUID.
"""

import importlib.util
import json
import math
import subprocess
import sys
import sysconfig
import textwrap
import zipfile

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

from controllers.reaction_wheel import ReactionWheel  # noqa: E402
from fmu.master import LogCapture, instantiate, open_fmu  # noqa: E402
from statespace.units import US  # noqa: E402
from conftest import REPO  # noqa: E402

FMI_ERROR = 3
SMALLEST_POSITIVE = sys.float_info.min
#: a wheel whose limits and friction all act within 500 steps of the commands below (SI)
PARAMETERS = {"wheel_inertia": 2e-3, "max_torque": 1e-2, "max_speed": 5.0, "viscous_friction": 1e-5,
              "coulomb_friction": 1e-3, "initial_speed": 0.5, "dt": 0.1}
OUTPUTS = ("torque", "wheel_speed", "wheel_momentum")


@pytest.fixture(scope="module")
def wheel_fmu(tmp_path_factory):
    from fmu.build import build_wheel_fmu
    path = build_wheel_fmu(tmp_path_factory.mktemp("wheel"))
    assert path.name == "flexsat_wheel.fmu"
    fmu = open_fmu(path)
    yield fmu
    fmu.close()


def reference_wheel(parameters):
    return ReactionWheel(parameters["wheel_inertia"], parameters["max_torque"], parameters["max_speed"],
                         viscous_friction=parameters["viscous_friction"],
                         coulomb_friction=parameters["coulomb_friction"],
                         initial_speed_rad_s=parameters["initial_speed"])


def commands(count=500):
    """Saturating pushes both ways (each long enough to reach the speed limit), unsaturated commands,
    coasting, a command the static friction holds."""
    k = np.arange(count)
    u = 1.5e-2 * np.sign(np.sin(2 * np.pi * k / 160)) + 2e-3 * np.sin(0.37 * k)
    u[280:320] = 6e-3 * np.cos(0.15 * k[280:320])     # within the torque limit
    u[320:440] = 0.0                       # coast: friction stops the wheel
    u[440:] = 4e-4                         # below the Coulomb friction: static friction holds it
    return u


def run_fmu(fmu, slave, command, start=0):
    """Per step: set the command, read the outputs, step; then the outputs at the last point."""
    vr_in, vr_out = fmu.vr("torque_command"), [fmu.vr(n) for n in OUTPUTS]
    dt = float(slave.getReal([fmu.vr("dt")])[0])
    rows = []
    for k, u in enumerate(command, start):
        slave.setReal([vr_in], [float(u)])
        rows.append(slave.getReal(vr_out))
        slave.doStep(k * dt, dt)
    slave.setReal([vr_in], [0.0])
    return np.array(rows), np.array(slave.getReal(vr_out))


def run_reference(wheel, command, dt):
    rows = []
    for u in command:
        speed = wheel.speed_rad_s
        torque = wheel.step(dt, {"torque_command": float(u)})["torque"]
        rows.append((torque, speed, wheel.inertia * speed))
    return np.array(rows)


def errors_naming(capture):
    return [message for _, status, _, message in capture.errors() if status == FMI_ERROR]


# -- the model description -----------------------------------------------------------

def test_validate_fmu_finds_no_problem(wheel_fmu):
    assert validate_fmu(str(wheel_fmu.path)) == []


def test_model_description_is_the_variable_table(wheel_fmu):
    md = wheel_fmu.model_description
    v = {var.name: var for var in md.modelVariables}
    table = {"wheel_inertia": ("parameter", "kg.m2"), "max_torque": ("parameter", "N.m"),
             "max_speed": ("parameter", "rad/s"), "viscous_friction": ("parameter", "N.m.s/rad"),
             "coulomb_friction": ("parameter", "N.m"), "initial_speed": ("parameter", "rad/s"),
             "dt": ("parameter", "s"), "torque_command": ("input", "N.m"), "torque": ("output", "N.m"),
             "wheel_speed": ("output", "rad/s"), "wheel_momentum": ("output", "N.m.s")}
    assert {name: (var.causality, var.unit) for name, var in v.items()} == table
    assert all(var.variability == "fixed" for var in v.values() if var.causality == "parameter")
    assert all(var.description for var in v.values()) and all(var.displayUnit is None for var in v.values())
    for name in ("wheel_inertia", "max_torque", "max_speed", "dt"):
        assert float(v[name].min) == SMALLEST_POSITIVE, name
    assert float(v["viscous_friction"].min) == 0.0 and float(v["coulomb_friction"].min) == 0.0
    assert float(v["max_speed"].max) == 1e4
    assert (float(v["initial_speed"].min), float(v["initial_speed"].max)) == (-1e4, 1e4)
    units = {u.name: u for u in md.unitDefinitions}
    assert units["N.m.s"].baseUnit.kg == 1 and units["N.m.s"].baseUnit.s == -1
    assert units["N.m.s/rad"].baseUnit.rad == -1
    outputs = {u.variable.name: [d.name for d in u.dependencies] for u in md.outputs}
    assert outputs == {"torque": ["torque_command"], "wheel_speed": [], "wheel_momentum": []}
    cs = md.coSimulation
    assert cs.modelIdentifier == "FlexsatWheel" and cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    assert cs.canHandleVariableCommunicationStepSize is False
    assert float(md.defaultExperiment.stepSize) == float(v["dt"].start) == 0.1
    assert md.generationTool.startswith("flexsat ")
    with zipfile.ZipFile(wheel_fmu.path) as archive:
        names = archive.namelist()
    assert any(n.startswith("resources/controllers__wheel_") and n.endswith("/reaction_wheel.py") for n in names)


def test_defaults_are_the_closed_loop_scenario_s_wheel_in_si(wheel_fmu):
    folder = str(REPO / "scenarios")
    sys.path.insert(0, folder)
    try:
        spec = importlib.util.spec_from_file_location("closed_loop_scenario", REPO / "scenarios" / "closed_loop.py")
        scenario = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(scenario)
    finally:
        sys.path.remove(folder)
    wheel = scenario.wheel_settings(scenario.parse_arguments(["--actuator", "wheel"]))   # ATS-D: US units
    torque = US.n_per_force * US.m_per_length
    expected = {"wheel_inertia": wheel["inertia"] * US.kg_per_mass * US.m_per_length ** 2,
                "max_torque": wheel["max_torque"] * torque, "max_speed": wheel["max_speed_rad_s"],
                "viscous_friction": wheel["viscous_friction"] * torque,
                "coulomb_friction": wheel["coulomb_friction"] * torque, "initial_speed": 0.0, "dt": scenario.DT}
    starts = {name: float(wheel_fmu.variables[name].start) for name in expected}
    assert starts == pytest.approx(expected, rel=1e-15, abs=0.0)


# -- the wheel ------------------------------------------------------------------------

def test_fmu_equals_the_reaction_wheel_stepped_directly(wheel_fmu):
    command = commands()
    slave = instantiate(wheel_fmu, "wheel", PARAMETERS)
    try:
        rows, last = run_fmu(wheel_fmu, slave, command)
    finally:
        slave.freeInstance()
    wheel = reference_wheel(PARAMETERS)
    expected = run_reference(wheel, command, PARAMETERS["dt"])
    # the run covers every regime of the model
    limit = PARAMETERS["max_speed"]
    assert np.any(np.abs(command) > PARAMETERS["max_torque"])                           # saturation
    assert np.sum(np.abs(expected[:, 1]) == limit) > 10                                 # held at the limit
    assert np.any(expected[:, 1] == limit) and np.any(expected[:, 1] == -limit)         # both ways
    held = (expected[:, 1] == 0.0) & (command != 0.0)
    assert held[440:].sum() > 40 and np.all(expected[440:, 0] == 0.0)                  # static friction holds
    coast = slice(320, 440)                                                             # friction stops it
    assert expected[320, 1] != 0.0 and expected[439, 1] == 0.0 and np.any(expected[coast, 0] != 0.0)
    free = (np.abs(command) < PARAMETERS["max_torque"]) & (command != 0.0) & (expected[:, 1] != 0.0) \
        & (np.abs(expected[:, 1]) < limit)
    assert free.sum() > 10                                                              # unsaturated drive
    for j, name in enumerate(OUTPUTS):
        scale = np.max(np.abs(expected[:, j]))
        assert scale > 0
        assert np.max(np.abs(rows[:, j] - expected[:, j])) <= 1e-12 * scale, name
    assert last[1] == pytest.approx(wheel.speed_rad_s, rel=1e-12, abs=0.0)
    assert last[2] == pytest.approx(wheel.momentum, rel=1e-12, abs=1e-300)


def test_body_and_wheel_momentum_are_conserved_without_friction(wheel_fmu):
    # a rigid body J theta'' = torque, the FMU's torque held over each step (zero-order hold): integrated
    # exactly; no friction: the body's momentum J omega plus the wheel's is constant
    parameters = {**PARAMETERS, "viscous_friction": 0.0, "coulomb_friction": 0.0, "initial_speed": -1.25}
    body_inertia, dt = 0.7, parameters["dt"]
    slave = instantiate(wheel_fmu, "momentum", parameters)
    vr_in, vr_torque, vr_h = wheel_fmu.vr("torque_command"), wheel_fmu.vr("torque"), wheel_fmu.vr("wheel_momentum")
    theta, omega = 0.0, 0.3
    totals, wheel_h, torques = [], [], []
    try:
        for k, u in enumerate(commands()[:320]):
            slave.setReal([vr_in], [float(u)])
            torque, h = slave.getReal([vr_torque, vr_h])
            totals.append(body_inertia * omega + h)
            wheel_h.append(h)
            torques.append(torque)
            theta += omega * dt + torque * dt ** 2 / (2 * body_inertia)
            omega += torque * dt / body_inertia
            slave.doStep(k * dt, dt)
        h = slave.getReal([vr_h])[0]
        totals.append(body_inertia * omega + h)
        wheel_h.append(h)
    finally:
        slave.freeInstance()
    totals, wheel_h = np.array(totals), np.array(wheel_h)
    limit_h = parameters["wheel_inertia"] * parameters["max_speed"]
    assert np.any(np.abs(wheel_h) == limit_h) and np.any(np.array(torques) == 0.0)     # the limit was reached
    assert np.max(np.abs(np.array(torques))) == pytest.approx(parameters["max_torque"], rel=1e-12)
    scale = max(np.max(np.abs(wheel_h)), abs(totals[0]))
    assert np.max(np.abs(totals - totals[0])) <= 1e-12 * scale
    assert math.isfinite(theta)


# -- errors ------------------------------------------------------------------------------

def test_a_wrong_communication_step_is_an_error_naming_dt(wheel_fmu):
    capture = LogCapture()
    slave = instantiate(wheel_fmu, "wrong step", {"dt": 0.2}, callbacks=capture.callbacks)
    try:
        slave.doStep(0.0, 0.2)
        with pytest.raises(FMICallException) as caught:
            slave.doStep(0.2, 0.1)
        assert caught.value.status == FMI_ERROR
        messages = errors_naming(capture)
        assert any("communicationStepSize = 0.1 s" in m and "dt = 0.2 s" in m for m in messages), messages
    finally:
        slave.freeInstance()


@pytest.mark.parametrize("parameters, named", [
    ({"wheel_inertia": 0.0}, "wheel_inertia"),
    ({"wheel_inertia": -1.0}, "wheel_inertia"),
    ({"max_torque": 0.0}, "max_torque"),
    ({"max_speed": 0.0}, "max_speed"),
    ({"max_speed": 2e4}, "max_speed"),
    ({"viscous_friction": -1e-9}, "viscous_friction"),
    ({"coulomb_friction": -1e-9}, "coulomb_friction"),
    ({"coulomb_friction": 1e-2, "max_torque": 1e-2}, "coulomb_friction"),
    ({"initial_speed": 601.0}, "initial_speed"),
    ({"initial_speed": -11.0, "max_speed": 10.0}, "initial_speed"),
    ({"dt": 0.0}, "dt"),
])
def test_bad_parameters_give_an_error_naming_the_parameter_and_its_range(wheel_fmu, parameters, named):
    capture = LogCapture()
    with pytest.raises(FMICallException) as caught:
        instantiate(wheel_fmu, "bad", parameters, callbacks=capture.callbacks)   # frees the instance
    assert caught.value.status == FMI_ERROR and caught.value.function == "fmi2ExitInitializationMode"
    messages = errors_naming(capture)
    assert any(f"{named} = " in m and "accepted range" in m for m in messages), messages
    good = instantiate(wheel_fmu, "good")                                        # the importer goes on
    try:
        good.doStep(0.0, 0.1)
    finally:
        good.freeInstance()


def test_non_finite_parameters_are_refused_when_set(wheel_fmu):
    capture = LogCapture()
    with pytest.raises(FMICallException) as caught:
        instantiate(wheel_fmu, "bad", {"max_speed": float("nan")}, callbacks=capture.callbacks)
    assert caught.value.status == FMI_ERROR and caught.value.function == "fmi2SetReal"
    assert any("max_speed = nan" in m and "finite" in m for m in errors_naming(capture))


# -- state ---------------------------------------------------------------------------------

def test_state_round_trips_also_serialized_into_another_instance(wheel_fmu):
    command = commands()
    slave = instantiate(wheel_fmu, "state", PARAMETERS)
    other = instantiate(wheel_fmu, "other", {"wheel_inertia": 5e-3, "initial_speed": 100.0})   # other parameters
    try:
        run_fmu(wheel_fmu, slave, command[:150])
        saved = slave.getFMUstate()
        data = slave.serializeFMUstate(saved)
        first, last = run_fmu(wheel_fmu, slave, command[150:300], start=150)
        slave.setFMUstate(saved)                                        # roll back
        again, last_again = run_fmu(wheel_fmu, slave, command[150:300], start=150)
        assert np.array_equal(first, again) and np.array_equal(last, last_again)
        copy = other.deSerializeFMUstate(data)                           # into another instance
        other.setFMUstate(copy)
        assert other.getReal([wheel_fmu.vr("wheel_inertia")]) == [PARAMETERS["wheel_inertia"]]
        moved, last_moved = run_fmu(wheel_fmu, other, command[150:300], start=150)
        assert np.array_equal(first, moved) and np.array_equal(last, last_moved)
        slave.freeFMUstate(saved)
        other.freeFMUstate(copy)
    finally:
        slave.freeInstance()
        other.freeInstance()


def test_a_state_beyond_the_speed_limit_is_refused(wheel_fmu):
    capture = LogCapture()
    slave = instantiate(wheel_fmu, "state", PARAMETERS, callbacks=capture.callbacks)
    try:
        saved = slave.getFMUstate()
        document = json.loads(bytes(slave.serializeFMUstate(saved)).decode("utf-8"))
        document["wheel"] = [2 * PARAMETERS["max_speed"]]
        data = json.dumps(document, separators=(",", ":")).encode("utf-8")
        with pytest.raises(FMICallException) as caught:
            slave.setFMUstate(slave.deSerializeFMUstate(data))
        assert caught.value.status == FMI_ERROR
        assert any("speed limit" in m and "max_speed" in m for m in errors_naming(capture)), capture.messages
        slave.setFMUstate(saved)                                        # a good state recovers the instance
        slave.doStep(0.0, PARAMETERS["dt"])
        slave.freeFMUstate(saved)
    finally:
        slave.freeInstance()


# -- packaging -------------------------------------------------------------------------------

def test_the_fmu_runs_its_bundled_code(wheel_fmu):
    instantiate(wheel_fmu, "bundled").freeInstance()
    bundled = [name for name in sys.modules if name.startswith("controllers__wheel_")]
    assert any(name.endswith(".reaction_wheel") for name in bundled), bundled


FRESH = textwrap.dedent("""
    import json, sys
    sys.path.append(sys.argv[1])               # the venv's site-packages, without its .pth files
    import importlib
    found = []
    for name in ("statespace", "controllers", "fmu"):    # the repository's code must not be reachable
        try:
            found.append(importlib.import_module(name).__file__)
        except ImportError:
            pass
    import numpy as np
    from fmpy import simulate_fmu
    inputs = np.array([(0.0, 5e-5)], dtype=[("time", float), ("torque_command", float)])
    result = simulate_fmu(sys.argv[2], stop_time=2.0, output_interval=0.1, input=inputs)
    print(json.dumps({"repository_modules": found, "time": result["time"][-1],
                      "wheel_speed": result["wheel_speed"][-1], "torque": result["torque"][-1]}))
""")


@pytest.mark.slow
def test_the_fmu_runs_in_a_fresh_process_outside_the_repository(wheel_fmu, tmp_path):
    script = tmp_path / "probe.py"
    script.write_text(FRESH)
    env = {"PATH": "/usr/bin:/bin", "HOME": str(tmp_path)}
    site = sysconfig.get_paths()["purelib"]
    result = subprocess.run([sys.executable, "-I", "-S", str(script), site, str(wheel_fmu.path)], cwd=tmp_path,
                            env=env, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout.strip().splitlines()[-1])
    assert report["repository_modules"] == [] and report["time"] == pytest.approx(2.0)
    defaults = {name: float(wheel_fmu.variables[name].start) for name in PARAMETERS}
    wheel = reference_wheel(defaults)
    for _ in range(20):
        wheel.step(defaults["dt"], {"torque_command": 5e-5})
    assert report["wheel_speed"] == pytest.approx(wheel.speed_rad_s, rel=1e-12) and wheel.speed_rad_s < 0
    torque = wheel.step(defaults["dt"], {"torque_command": 5e-5})["torque"]     # over the step from t = 2 s
    assert report["torque"] == pytest.approx(torque, rel=1e-12) and 0 < torque < 5e-5      # friction


def test_a_build_in_a_fresh_process_gives_the_same_fmu(wheel_fmu, tmp_path, monkeypatch):
    import fmu.build
    monkeypatch.setattr(fmu.build, "_pythonfmu_usable", lambda: False)        # as after loading an FMU
    path = fmu.build.build_wheel_fmu(tmp_path)
    assert path == tmp_path / "flexsat_wheel.fmu"
    assert fmpy.read_model_description(str(path)).guid == wheel_fmu.model_description.guid
