"""The flexsat FMUs (fmu/): built once per session, checked with fmpy against python-control.

- every FMU passes `fmpy.validation.validate_fmu`, its model description is
  complete (units, causality, variability, InitialUnknowns, dependencies);
- each FMU carries its code and requirements and runs in a fresh process
  started outside the repository that cannot import the repository's code;
- the Gauss-Seidel co-simulation equals the python-control closed loop to
  1e-10 relative, and the actuated loop (sensor, PWPF modulator, on-off
  thrusters) equals the project's ClosedLoop run of it to 1e-10; one large
  plant step equals many small ones to 1e-12;
- instances are independent, instantiate/free cycles leave memory flat,
  FMU states round trip bit for bit (also serialized, also into another
  instance);
- bad parameters give fmi2Error (not fatal) with a message naming the
  parameter, and a new instance works afterwards;
- the SSP file of the loop runs in fmpy's SSP master and stays close to the
  Gauss-Seidel run (it is a Jacobi master: one step of delay per connection).
"""

import json
import subprocess
import sys
import sysconfig
import textwrap
import zipfile
from pathlib import Path

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

from fmu.master import (ACTUATED_SIGNALS, SIGNALS, LogCapture, closed_loop_reference, LoopSpec, cosimulate, instantiate, open_fmu,  # noqa: E402
                        plant_state, python_control_loop, relative_difference)
from statespace import Satellite, discretize, plant  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
ROLES = ("plant", "controller", "thruster")
FMI_ERROR, FMI_FATAL = 3, 4


@pytest.fixture(scope="module")
def spec():
    return LoopSpec.ats_d_hold()


# -- model descriptions ---------------------------------------------------------------

@pytest.mark.parametrize("role", ROLES)
def test_validate_fmu_reports_no_problem(fmu_dir, role):
    assert validate_fmu(str(fmu_dir / f"flexsat_{role}.fmu")) == []


def test_plant_model_description_is_complete_and_honest(loaded):
    md = loaded["plant"].model_description
    by_name = {v.name: v for v in md.modelVariables}
    parameters = [v for v in md.modelVariables if v.causality == "parameter"]
    assert [v.name for v in parameters] == ["body_mass", "body_inertia", "body_radius", "boom_length",
                                           "boom_mass_per_length", "boom_bending_stiffness", "tip_mass",
                                           "n_modes", "zeta"]
    assert all(v.variability == "fixed" for v in parameters)
    assert by_name["n_modes"].type == "Integer" and by_name["n_modes"].start == "10"
    assert float(by_name["zeta"].start) == 1e-3
    sat = Satellite.ats_d().to_si()
    for name in ("body_mass", "body_inertia", "boom_length", "boom_bending_stiffness", "tip_mass"):
        assert float(by_name[name].start) == getattr(sat, name)          # written to round trip
    units = {"body_mass": "kg", "body_inertia": "kg.m2", "boom_length": "m", "boom_mass_per_length": "kg/m",
             "boom_bending_stiffness": "N.m2", "torque": "N.m", "force": "N", "thruster": "N",
             "attitude": "rad", "rate": "rad/s", "translation": "m", "root_moment_1": "N.m"}
    for name, unit in units.items():
        assert by_name[name].unit == unit, name
    assert all(v.unit is not None for v in md.modelVariables if v.type == "Real")
    assert all(v.description for v in md.modelVariables)
    assert [v.name for v in md.modelVariables if v.causality == "input"] == ["torque", "force", "thruster"]
    outputs = [u.variable.name for u in md.outputs]
    assert outputs == ["attitude", "rate", "translation", "tip_deflection_1", "tip_deflection_2",
                       "root_moment_1", "root_moment_2"]
    # D = 0: no output depends on an input directly, and at initialization (x = 0) on nothing
    assert all(u.dependencies == [] for u in md.outputs)
    assert [u.variable.name for u in md.initialUnknowns] == outputs
    assert all(u.dependencies == [] for u in md.initialUnknowns)
    cs = md.coSimulation
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate and cs.canHandleVariableCommunicationStepSize


def test_controller_declares_its_direct_feed_through(loaded):
    md = loaded["controller"].model_description
    (torque,) = md.outputs
    assert torque.variable.name == "torque" and torque.variable.unit == "N.m"
    assert sorted(v.name for v in torque.dependencies) == ["attitude", "attitude_reference"]
    (initial,) = md.initialUnknowns
    assert {v.name for v in initial.dependencies} == {"attitude", "attitude_reference", "inertia", "bandwidth",
                                                      "damping", "derivative_filter", "dt",
                                                      "noise_std", "seed"}
    assert not md.coSimulation.canHandleVariableCommunicationStepSize      # one sample per step
    thruster = loaded["thruster"].model_description
    assert thruster.outputs[0].dependencies == []                          # a function of time only


def test_thruster_declares_the_actuator_feed_through(loaded):
    md = loaded["thruster"].model_description
    outputs = {u.variable.name: u for u in md.outputs}
    assert list(outputs) == ["thruster", "torque", "firing"]
    assert outputs["thruster"].dependencies == []
    for name in ("torque", "firing"):
        assert [v.name for v in outputs[name].dependencies] == ["torque_command"]
    by_name = {v.name: v for v in md.modelVariables}
    # -1, 0 or +1: a discrete Integer, which importers treat as an event-driven signal
    assert (by_name["firing"].type, by_name["firing"].variability) == ("Integer", "discrete")
    assert by_name["torque"].unit == "N.m" and by_name["torque_command"].unit == "N.m"
    assert by_name["lever_arm"].unit == "m" and by_name["min_on_time"].unit == "s"
    assert float(by_name["max_torque"].start) == pytest.approx(1e-4 * 4.4482216152605 * 0.3048, rel=1e-12)
    assert not md.coSimulation.canHandleVariableCommunicationStepSize     # one sample per step


@pytest.mark.parametrize("role", ROLES)
def test_each_fmu_carries_its_code_and_requirements(fmu_dir, role):
    with zipfile.ZipFile(fmu_dir / f"flexsat_{role}.fmu") as archive:
        names = archive.namelist()
        requirements = archive.read("resources/requirements.txt").decode()
        module = archive.read("resources/slavemodule.txt").decode().strip()
    assert {"numpy", "scipy", "control"} <= {line.split(">")[0] for line in requirements.split()}
    assert module.startswith(f"flexsat_{role}__{role}_")
    tag = module.partition("__")[2]
    assert f"resources/{module}.py" in names
    assert f"resources/flexsat_fmu_support__{tag}.py" in names
    assert f"resources/statespace__{tag}/plant.py" in names
    if role != "plant":
        assert f"resources/controllers__{tag}/attitude.py" in names
    assert not any(n.startswith("resources/statespace/") for n in names)     # never under the repo's name
    model_identifier = f"Flexsat{role.capitalize()}"
    assert f"binaries/linux64/{model_identifier}.so" in names               # the status shim
    assert "binaries/linux64/pythonfmu-export.so" in names                  # pythonfmu's binary


def test_fmus_run_their_bundled_code_not_the_repository_s(loaded):
    slave = instantiate(loaded["plant"], "bundled")
    try:
        modules = [m for name, m in sys.modules.items() if name.startswith("statespace__plant_")]
        assert modules
        for module in modules:                  # loaded from an extracted FMU's resources folder
            path = Path(module.__file__).resolve()
            assert REPO not in path.parents and "resources" in path.parts, path
    finally:
        slave.freeInstance()


def test_outputs_are_readable_in_initialization_mode(loaded):
    from fmpy.fmi2 import FMU2Slave

    from controllers.attitude import discrete_controller, pd_controller
    sat = Satellite.ats_d().to_si()
    for role in ROLES:
        fmu = loaded[role]
        md = fmu.model_description
        slave = FMU2Slave(guid=md.guid, unzipDirectory=fmu.unzip_directory,
                          modelIdentifier=md.coSimulation.modelIdentifier, instanceName="init")
        slave.instantiate()
        try:
            slave.setupExperiment(startTime=10.0)
            slave.enterInitializationMode()
            outputs = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
            if role == "controller":
                slave.setReal([fmu.vr("attitude")], [1e-3])
                k = discrete_controller(pd_controller(sat.total_inertia, 0.002, 0.7), 0.1)
                assert slave.getReal(outputs)[0] == pytest.approx(-float(k.D[0, 0]) * 1e-3, rel=1e-12)
            elif role == "thruster":
                peak = 1e-6 * 4.4482216152605
                period = float(md.modelVariables[2].start)
                assert slave.getReal(outputs)[0] == pytest.approx(peak * 10.0 / (period / 3), rel=1e-12)
            else:
                assert slave.getReal(outputs) == [0.0] * 7             # at rest: y = C x0 = 0
            slave.exitInitializationMode()
        finally:
            slave.freeInstance()


# -- fresh process --------------------------------------------------------------------

FRESH = textwrap.dedent("""
    import json, sys
    sys.path.append(sys.argv[1])               # the venv's site-packages, without its .pth files
    folder = sys.argv[2]
    import importlib
    found = []
    for name in ("statespace", "controllers", "fmu"):    # the repository's code must not be reachable
        try:
            found.append(importlib.import_module(name).__file__)
        except ImportError:
            pass
    import numpy as np
    from fmpy import simulate_fmu
    inputs = np.array([(0.0, 1e-3, 0.0, 2e-4)], dtype=[("time", float), ("torque", float),
                                                      ("force", float), ("thruster", float)])
    plant = simulate_fmu(f"{folder}/flexsat_plant.fmu", stop_time=20.0, output_interval=0.5,
                         input=inputs, start_values={"n_modes": 4})
    controller = simulate_fmu(f"{folder}/flexsat_controller.fmu", stop_time=1.0, output_interval=0.1,
                              start_values={"attitude_reference": 1e-3})
    thruster = simulate_fmu(f"{folder}/flexsat_thruster.fmu", stop_time=60.0, output_interval=0.1)
    print(json.dumps({"repository_modules": found,
                      "plant_time": plant["time"][-1], "attitude": plant["attitude"][-1],
                      "root_moment_1": plant["root_moment_1"][-1], "torque": controller["torque"][0],
                      "thrust_max": float(thruster["thruster"].max())}))
""")


@pytest.mark.slow
def test_fmus_run_in_a_fresh_process_outside_the_repository(fmu_dir, tmp_path):
    script = tmp_path / "probe.py"
    script.write_text(FRESH)
    env = {"PATH": "/usr/bin:/bin", "HOME": str(tmp_path)}
    site = sysconfig.get_paths()["purelib"]
    # -I: no PYTHONPATH, no user site, no script folder; -S: no site-packages .pth files, so the
    # editable install's finder (which maps statespace to the repository) is not installed
    result = subprocess.run([sys.executable, "-I", "-S", str(script), site, str(fmu_dir)], cwd=tmp_path,
                            env=env, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout.strip().splitlines()[-1])
    assert report["repository_modules"] == []
    assert report["plant_time"] == pytest.approx(20.0)
    # the same numbers from python-control in this process
    g = discretize(plant(Satellite.ats_d().to_si(), modes=4, zeta=1e-3), 0.5)
    x = np.zeros(g.nstates)
    for _ in range(40):
        x = g.A @ x + g.B @ np.array([1e-3, 0.0, 2e-4])
    y = g.C @ x
    assert report["attitude"] == pytest.approx(y[0], rel=1e-12)
    assert report["root_moment_1"] == pytest.approx(y[5], rel=1e-12)
    assert report["torque"] > 0                                     # -K (0 - reference) > 0
    assert report["thrust_max"] == pytest.approx(1e-6 * 4.4482216152605, rel=1e-3)


EXIT = textwrap.dedent("""
    import sys
    sys.path.append(sys.argv[1])
    from fmpy import simulate_fmu              # python-control is first imported inside the FMU
    simulate_fmu(sys.argv[2], stop_time=1.0, output_interval=0.1)
""")


@pytest.mark.slow
def test_a_process_that_used_an_fmu_exits_cleanly(fmu_dir, tmp_path):
    # pythonfmu 0.7.0 frees its interpreter state twice at exit; without the status shim's exit
    # handler about half of these runs abort ("corrupted double-linked list")
    script = tmp_path / "exit.py"
    script.write_text(EXIT)
    site = sysconfig.get_paths()["purelib"]
    for _ in range(4):
        result = subprocess.run([sys.executable, "-I", "-S", str(script), site, str(fmu_dir / "flexsat_plant.fmu")],
                                cwd=tmp_path, env={"PATH": "/usr/bin:/bin", "HOME": str(tmp_path)},
                                capture_output=True, text=True, timeout=300)
        assert result.returncode == 0, (result.returncode, result.stderr[-500:])


# -- exactness ----------------------------------------------------------------------------

def test_cosimulation_matches_python_control(loaded, spec):
    steps = 6000                                   # 600 s: ten disturbance periods
    fmu_run = cosimulate(loaded, spec, steps)
    reference = python_control_loop(spec, steps)
    assert np.array_equal(fmu_run.time, reference.time)
    difference = relative_difference(fmu_run, reference)
    for name in ("attitude", "root_moment_1", "root_moment_2", "torque", "rate", "tip_deflection_1"):
        assert difference[name] < 1e-10, (name, difference[name])
    assert np.max(np.abs(reference["root_moment_1"])) > 0 and np.all(np.isfinite(fmu_run.signals.view(float)))


def test_actuated_cosimulation_matches_the_closed_loop_simulator(loaded):
    # the loop of scenarios/closed_loop.py in SI: sensor noise, slew reference, PWPF, on-off thrusters
    spec = LoopSpec.ats_d_slew()
    steps = 3000
    fmu_run = cosimulate(loaded, spec, steps)
    reference, pair = closed_loop_reference(spec, steps)
    assert fmu_run.signals.dtype.names == ACTUATED_SIGNALS
    assert np.array_equal(fmu_run.time, reference.time)
    difference = relative_difference(fmu_run, reference, ACTUATED_SIGNALS)
    # measured: attitude 6e-15, root moments 1e-14, torque command 9e-16, firing and torque 0
    for name in ("attitude", "rate", "root_moment_1", "root_moment_2", "tip_deflection_1", "torque_command",
                 "torque", "firing", "thruster"):
        assert difference[name] < 1e-10, (name, difference[name])
    assert np.array_equal(fmu_run["firing"], reference["firing"])
    assert pair.firings > 0 and np.count_nonzero(fmu_run["firing"]) > 0
    assert set(np.unique(fmu_run["firing"])) <= {-1.0, 0.0, 1.0}
    assert np.max(np.abs(fmu_run["torque"])) == pytest.approx(spec.max_torque, rel=1e-12)


def test_sensor_noise_is_the_sensor_s(loaded):
    from controllers.sensors import Sensor
    fmu = loaded["controller"]
    slave = instantiate(fmu, "noisy", {"noise_std": 1e-3, "seed": 7})
    quiet = instantiate(fmu, "quiet")
    sensor = Sensor("attitude", noise_std=1e-3, seed=7)
    from controllers.attitude import LinearController, discrete_controller, pd_controller
    sat = Satellite.ats_d().to_si()
    reference = LinearController(discrete_controller(pd_controller(sat.total_inertia, 0.002, 0.7), 0.1),
                                 measurement="measured_attitude")
    try:
        for k in range(20):
            slave.setReal([fmu.vr("attitude")], [1e-4 * k])
            quiet.setReal([fmu.vr("attitude")], [1e-4 * k])
            torque = slave.getReal([fmu.vr("torque")])[0]
            assert slave.getReal([fmu.vr("torque")])[0] == torque         # one draw per step
            expected = reference.step(0.1, sensor.step(0.1, {"attitude": 1e-4 * k}))["torque"]
            assert torque == pytest.approx(expected, rel=1e-12, abs=0)
            assert torque != quiet.getReal([fmu.vr("torque")])[0]
            slave.doStep(k * 0.1, 0.1)
            quiet.doStep(k * 0.1, 0.1)
    finally:
        slave.freeInstance()
        quiet.freeInstance()


def _constant_input_run(fmu, step, count):
    slave = instantiate(fmu, "steps")
    try:
        slave.setReal([fmu.vr("torque"), fmu.vr("force"), fmu.vr("thruster")], [1e-3, -2e-3, 5e-4])
        for k in range(count):
            slave.doStep(k * step, step)
        outputs = slave.getReal([fmu.vr(n) for n in SIGNALS[:7]])
        return plant_state(slave), np.array(outputs)
    finally:
        slave.terminate()
        slave.freeInstance()


def test_one_large_step_equals_many_small_ones(loaded):
    big, y_big = _constant_input_run(loaded["plant"], 100.0, 1)
    small, y_small = _constant_input_run(loaded["plant"], 0.1, 1000)
    assert big["time"] == 100.0 and small["time"] == pytest.approx(100.0, rel=1e-14)
    assert big["x"].shape == (24,)
    assert np.max(np.abs(big["x"] - small["x"])) <= 1e-12 * np.max(np.abs(big["x"]))
    assert np.all(np.abs(y_big - y_small) <= 1e-12 * np.abs(y_big).max() + 1e-12 * np.abs(y_big))
    # and both are the exact zero-order hold of python-control's plant
    g = plant(Satellite.ats_d().to_si(), modes=10, zeta=1e-3)
    gd = discretize(g, 100.0)
    x_exact = gd.B @ np.array([1e-3, -2e-3, 5e-4])
    assert np.max(np.abs(big["x"] - x_exact)) <= 1e-13 * np.max(np.abs(x_exact))


# -- instances, memory, state ------------------------------------------------------------------

def _outputs(fmu, slave):
    return np.array(slave.getReal([fmu.vr(n) for n in SIGNALS[:7]]))


def _drive(fmu, slave, start, count, dt=0.1):
    for k in range(start, start + count):
        slave.setReal([fmu.vr("torque"), fmu.vr("thruster")], [1e-4 * np.sin(0.01 * k), 1e-5 * np.cos(0.3 * k)])
        slave.doStep(k * dt, dt)
    return _outputs(fmu, slave)


def test_two_plant_instances_with_different_parameters_do_not_interfere(loaded):
    fmu = loaded["plant"]
    other = {"boom_length": 20.0, "tip_mass": 3.0, "n_modes": 4, "zeta": 0.01}

    def alone(parameters):
        slave = instantiate(fmu, "alone", parameters)
        try:
            return _drive(fmu, slave, 0, 200)
        finally:
            slave.freeInstance()

    a_alone, b_alone = alone({}), alone(other)
    a, b = instantiate(fmu, "a"), instantiate(fmu, "b", other)
    try:
        for block in range(4):                      # interleaved
            ya = _drive(fmu, a, 50 * block, 50)
            yb = _drive(fmu, b, 50 * block, 50)
        assert np.array_equal(ya, a_alone) and np.array_equal(yb, b_alone)
        assert not np.allclose(ya, yb)
        assert plant_state(a)["x"].size == 24 and plant_state(b)["x"].size == 12
    finally:
        a.freeInstance()
        b.freeInstance()


def _rss_mb():
    with open("/proc/self/statm") as handle:
        return int(handle.read().split()[1]) * 4096 / 2**20


@pytest.mark.slow
def test_instantiate_free_cycles_leave_memory_flat(loaded):
    fmu = loaded["plant"]

    def cycle(k):
        slave = instantiate(fmu, f"cycle{k}", {"n_modes": 10})
        _drive(fmu, slave, 0, 5)
        state = slave.getFMUstate()
        slave.serializeFMUstate(state)
        slave.freeFMUstate(state)
        slave.terminate()
        slave.freeInstance()

    for k in range(10):                             # warm-up: imports, caches
        cycle(k)
    start = _rss_mb()
    for k in range(100):
        cycle(k)
    middle = _rss_mb()
    for k in range(100):
        cycle(k)
    end = _rss_mb()
    first, last = middle - start, end - middle
    print(f"RSS growth: first 100 cycles {first:.2f} MB, last 100 {last:.2f} MB")
    # RSS through fmpy (which loads the library for every instance): pythonfmu 0.7.0's leaks are
    # compensated by the slaves; tests/test_fmu_robustness.py measures both heaps per cycle exactly
    assert end - start < 5, (start, middle, end)
    assert last < 2, (first, last)
    paths = [p for p in sys.path if p.startswith(str(loaded["plant"].unzip_directory))]
    assert len(paths) <= 1                          # pythonfmu's sys.path insertions are tidied


def test_state_get_set_round_trips_exactly(loaded):
    fmu = loaded["plant"]
    slave = instantiate(fmu, "state")
    fresh = instantiate(fmu, "fresh", {"n_modes": 3})            # different parameters on purpose
    try:
        _drive(fmu, slave, 0, 50)
        saved = slave.getFMUstate()
        data = slave.serializeFMUstate(saved)
        x_saved = plant_state(slave)["x"]
        y_first = _drive(fmu, slave, 50, 50)
        x_first = plant_state(slave)["x"]
        slave.setFMUstate(saved)                                  # roll back
        assert np.array_equal(plant_state(slave)["x"], x_saved)
        y_again = _drive(fmu, slave, 50, 50)
        assert np.array_equal(y_first, y_again) and np.array_equal(plant_state(slave)["x"], x_first)
        restored = slave.deSerializeFMUstate(data)                # from bytes
        slave.setFMUstate(restored)
        assert np.array_equal(_drive(fmu, slave, 50, 50), y_first)
        other = fresh.deSerializeFMUstate(data)                   # into another instance
        fresh.setFMUstate(other)
        assert plant_state(fresh)["values"]["n_modes"] == 10
        assert np.array_equal(_drive(fmu, fresh, 50, 50), y_first)
        slave.freeFMUstate(saved)
        slave.freeFMUstate(restored)
        fresh.freeFMUstate(other)
    finally:
        slave.freeInstance()
        fresh.freeInstance()


def test_controller_state_round_trips_exactly(loaded):
    fmu = loaded["controller"]
    slave = instantiate(fmu, "controller")
    vr_in, vr_out = fmu.vr("attitude"), fmu.vr("torque")

    def run(start):
        torques = []
        for k in range(start, start + 30):
            slave.setReal([vr_in], [1e-4 * np.sin(0.1 * k)])
            torques.append(slave.getReal([vr_out])[0])
            slave.doStep(k * 0.1, 0.1)
        return torques

    try:
        run(0)
        saved = slave.getFMUstate()
        first = run(30)
        slave.setFMUstate(slave.deSerializeFMUstate(slave.serializeFMUstate(saved)))
        assert run(30) == first
        slave.freeFMUstate(saved)
    finally:
        slave.freeInstance()


def test_thruster_and_noisy_controller_states_round_trip_exactly(loaded):
    for role, parameters, vr_in, vr_out in (("thruster", {}, "torque_command", ("torque", "firing")),
                                            ("controller", {"noise_std": 1e-4}, "attitude", ("torque",))):
        fmu = loaded[role]
        slave = instantiate(fmu, role, parameters)
        other = instantiate(fmu, "other", parameters)

        def run(instance, start):
            outputs = []
            for k in range(start, start + 40):
                instance.setReal([fmu.vr(vr_in)], [1.5e-4 * np.sin(0.2 * k)])
                outputs.append(instance.getReal([fmu.vr(n) for n in vr_out if n != "firing"])
                               + (instance.getInteger([fmu.vr("firing")]) if "firing" in vr_out else []))
                instance.doStep(k * 0.1, 0.1)
            return outputs

        try:
            run(slave, 0)
            saved = slave.getFMUstate()
            first = run(slave, 40)
            if role == "thruster":
                assert any(row[1] != 0 for row in first)                  # it fires
            slave.setFMUstate(saved)
            assert run(slave, 40) == first
            copy = other.deSerializeFMUstate(slave.serializeFMUstate(saved))
            other.setFMUstate(copy)
            assert run(other, 40) == first
            slave.freeFMUstate(saved)
            other.freeFMUstate(copy)
        finally:
            slave.freeInstance()
            other.freeInstance()


def test_thruster_steps_one_sample(loaded):
    fmu = loaded["thruster"]
    capture = LogCapture()
    slave = instantiate(fmu, "steps", {"dt": 0.2}, callbacks=capture.callbacks)
    try:
        slave.doStep(0.0, 0.2)
        with pytest.raises(FMICallException) as caught:
            slave.doStep(0.2, 0.1)
        assert caught.value.status == FMI_ERROR
        assert "dt" in capture.errors()[-1][3]
    finally:
        slave.freeInstance()


# -- errors ------------------------------------------------------------------------------

@pytest.mark.parametrize("role, parameters, named", [
    ("plant", {"boom_length": -1.0}, "boom_length"),
    ("plant", {"n_modes": 0}, "n_modes"),
    ("plant", {"zeta": 1.0}, "zeta"),
    ("plant", {"zeta": -0.1}, "zeta"),
    ("controller", {"dt": 0.0}, "dt"),
    ("controller", {"bandwidth": -1.0}, "bandwidth"),
    ("thruster", {"rise_time": 100.0, "period": 50.0}, "rise_time"),
    ("thruster", {"pwpf_hysteresis": 0.5, "pwpf_on_threshold": 0.45}, "pwpf_hysteresis"),
    ("thruster", {"pwpf_hysteresis": -0.1}, "pwpf_hysteresis"),
    ("thruster", {"max_torque": 0.0}, "max_torque"),
    ("thruster", {"max_torque": -1e-4}, "max_torque"),
    ("thruster", {"pwpf_gain": 0.0}, "pwpf_gain"),
    ("thruster", {"pwpf_on_threshold": 0.0}, "pwpf_on_threshold"),
    ("thruster", {"min_on_time": 0.2}, "min_on_time"),
    ("thruster", {"dt": 0.0}, "dt"),
    ("controller", {"noise_std": -1e-6}, "noise_std"),
    ("controller", {"seed": -1}, "seed"),
])
def test_bad_parameters_give_an_error_status_naming_the_parameter(loaded, role, parameters, named):
    fmu = loaded[role]
    capture = LogCapture()
    with pytest.raises(FMICallException) as caught:
        instantiate(fmu, "bad", parameters, callbacks=capture.callbacks)   # frees the instance
    assert caught.value.status == FMI_ERROR                                 # not fmi2Fatal
    assert caught.value.function == "fmi2ExitInitializationMode"
    errors = capture.errors()
    assert errors and all(status == FMI_ERROR for _, status, _, _ in errors)
    assert any(named in message for *_, message in errors), errors
    good = instantiate(fmu, "good")                                          # the importer goes on
    try:
        good.doStep(0.0, 0.1)
    finally:
        good.freeInstance()


@pytest.mark.parametrize("role, name, value", [
    ("plant", "boom_bending_stiffness", float("nan")),
    ("thruster", "pwpf_time_constant", float("inf")),
    ("thruster", "lever_arm", float("nan")),
    ("controller", "inertia", -float("inf")),
])
def test_non_finite_parameters_are_refused_when_set(loaded, role, name, value):
    fmu = loaded[role]
    capture = LogCapture()
    with pytest.raises(FMICallException) as caught:
        instantiate(fmu, "bad", {name: value}, callbacks=capture.callbacks)
    assert caught.value.status == FMI_ERROR and caught.value.function == "fmi2SetReal"
    (message,) = [m for *_, m in capture.errors()]
    assert f"{name} = {value!r}" in message and "finite" in message


def test_misuse_gives_error_statuses_not_fatal(loaded):
    controller = loaded["controller"]
    capture = LogCapture()
    slave = instantiate(controller, "steps", callbacks=capture.callbacks)
    try:
        with pytest.raises(FMICallException) as caught:
            slave.doStep(0.0, 0.25)                                          # not one sample
        assert caught.value.status == FMI_ERROR
        assert "dt" in capture.errors()[-1][3]
    finally:
        slave.freeInstance()
    plant_fmu = loaded["plant"]
    slave = instantiate(plant_fmu, "fixed", callbacks=capture.callbacks)
    try:
        with pytest.raises(FMICallException) as caught:                      # fixed after init
            slave.setReal([plant_fmu.vr("boom_length")], [10.0])
        assert caught.value.status == FMI_ERROR
        assert "boom_length" in capture.errors()[-1][3]
    finally:
        slave.freeInstance()


def test_logging_off_still_reports_errors_and_hides_the_rest(loaded):
    capture = LogCapture()
    with pytest.raises(FMICallException):
        instantiate(loaded["plant"], "quiet", {"n_modes": -3}, callbacks=capture.callbacks, logging_on=False)
    assert [m[1] for m in capture.messages] == [FMI_ERROR]


# -- SSP ----------------------------------------------------------------------------------

def test_ssp_runs_in_fmpy_and_stays_close_to_gauss_seidel(fmu_dir, loaded, spec, tmp_path):
    from fmpy.ssp.ssd import read_ssd

    from fmu.ssp import binding_parameter_set, simulate, write_ssp
    steps = 3000
    path = write_ssp(tmp_path / "closed_loop.ssp", fmu_dir, spec, stop_time=steps * spec.dt)
    ssd = read_ssd(str(path))                                  # validates against the SSD 1.0 schema
    assert sorted(c.name for c in ssd.system.elements) == ["controller", "plant", "thruster"]
    assert len(ssd.system.connections) == 3
    bound = {p.name: p.value for p in binding_parameter_set(path).parameters}
    assert float(bound["plant.boom_length"]) == spec.satellite.boom_length
    assert bound["plant.n_modes"] == "10" and float(bound["controller.dt"]) == spec.dt
    jacobi = simulate(path, steps, spec.dt)
    assert np.all(np.isfinite(jacobi.signals.view(float)))
    gauss_seidel = cosimulate(loaded, spec, steps + 1)         # Jacobi rows hold t_1 .. t_steps
    assert np.allclose(jacobi.time, gauss_seidel.time[1:], rtol=0, atol=1e-9)
    difference = relative_difference(jacobi.signals, gauss_seidel.signals[1:])
    # measured over 300 s: attitude 6.7e-3, rate 1.9e-2, root moments 1.0e-3 / 1.2e-3, torque 8.8e-3
    # (the controller sees the attitude one step late), translation 5e-15 (no loop in it)
    assert difference["attitude"] < 2e-2 and difference["root_moment_1"] < 1e-2
    assert difference["root_moment_2"] < 1e-2 and difference["torque"] < 5e-2
    assert difference["thruster"] < 1e-9
    assert difference["attitude"] > 1e-8                       # it is not the same discrete loop


def test_ssp_command_writes_the_loop_with_the_osp_step_and_one_parameter_set(fmu_dir, tmp_path):
    """`python -m fmu ssp`: libcosim's step annotation, one named parameter set, fmpy reads it back."""
    import xml.etree.ElementTree as ET
    from fmpy.ssp.ssd import read_ssd

    from fmu.ssp import OSP_NS, binding_parameter_set
    path = tmp_path / "loop.ssp"
    run = subprocess.run([sys.executable, "-m", "fmu", "ssp", "--fmus", str(fmu_dir), "--out", str(path),
                          "--modes", "6", "--stop-time", "50"],
                         cwd=REPO, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == str(path) and not list(tmp_path.glob(".*partial"))
    with zipfile.ZipFile(path) as archive:
        root = ET.fromstring(archive.read("SystemStructure.ssd"))
        assert sorted(archive.namelist()) == ["SystemStructure.ssd", "resources/flexsat_controller.fmu",
                                              "resources/flexsat_plant.fmu", "resources/flexsat_thruster.fmu"]
    ssd_ns, ssc_ns = "http://ssp-standard.org/SSP1/SystemStructureDescription", \
        "http://ssp-standard.org/SSP1/SystemStructureCommon"
    experiment = root.find(f"{{{ssd_ns}}}DefaultExperiment")
    assert float(experiment.get("stopTime")) == 50.0
    [osp] = [a for a in experiment.iter(f"{{{ssc_ns}}}Annotation") if a.get("type") == "com.opensimulationplatform"]
    step = osp.find(f"{{{OSP_NS}}}Algorithm/{{{OSP_NS}}}FixedStepAlgorithm")
    spec = LoopSpec.ats_d_hold()
    assert float(step.get("baseStepSize")) == spec.dt
    # libcosim matches the element names with their "osp:" prefix, so the prefix itself matters
    assert b"<osp:FixedStepAlgorithm" in zipfile.ZipFile(path).read("SystemStructure.ssd")
    names = {p.get("name") for p in root.iter("{http://ssp-standard.org/SSP1/SystemStructureParameterValues}"
                                              "ParameterSet")}
    assert names == {"flexsat_loop"}
    read_ssd(str(path))                                    # the SSD 1.0 schema
    bound = {p.name: p.value for p in binding_parameter_set(path).parameters}
    assert bound["plant.n_modes"] == "6" and float(bound["thruster.peak"]) == pytest.approx(spec.peak)
    assert float(bound["controller.dt"]) == spec.dt
    with pytest.raises(ValueError, match="writes the linear attitude hold"):
        from fmu.ssp import write_ssp
        write_ssp(tmp_path / "slew.ssp", fmu_dir, LoopSpec.ats_d_slew())


@pytest.mark.parametrize("args, message", [
    (["--out", "loop.zip"], "--out must be a file name ending in .ssp"),
    (["--out", "no/such/folder/loop.ssp"], "does not exist"),
    (["--out", "x.ssp", "--fmus", "/nonexistent"], "lacks flexsat_"),
    (["--out", "x.ssp", "--zeta", "1.5"], "--zeta"),
    (["--out", "x.ssp", "--loop", "slew"], "unrecognized arguments: --loop"),
    (["--out", "x.ssp", "--satellite", "examples/four_booms_3d.toml"], "is a general satellite"),
    (["--out", "x.ssp", "--stop-time", "-1"], "argument --stop-time"),
])
def test_ssp_command_bad_options_are_one_line(tmp_path, args, message):
    run = subprocess.run([sys.executable, "-m", "fmu", "ssp", *[a.replace("x.ssp", str(tmp_path / "x.ssp"))
                                                               for a in args]],
                         cwd=REPO, capture_output=True, text=True, timeout=120)
    assert run.returncode == 2, run.stderr
    assert message in run.stderr and len(run.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "x.ssp").exists()


@pytest.mark.slow
def test_build_works_in_a_process_that_loaded_an_fmu(loaded, tmp_path):
    from fmu.build import build_fmus
    instantiate(loaded["plant"], "first").freeInstance()   # pythonfmu may now be an FMU's copy
    written = build_fmus(tmp_path)
    assert sorted(written) == ["flexsat_controller", "flexsat_plant", "flexsat_thruster"]
    assert all(validate_fmu(str(path)) == [] for path in written.values())


def test_build_command_reports_errors_in_one_line(tmp_path):
    run = subprocess.run([sys.executable, "-m", "fmu"], cwd=REPO, capture_output=True, text=True)
    assert run.returncode == 2 and len(run.stderr.strip().splitlines()) == 1
    run = subprocess.run([sys.executable, "-m", "fmu", "build", "--out", str(tmp_path), "--cc",
                          str(tmp_path / "no-such-compiler")], cwd=REPO, capture_output=True, text=True)
    assert run.returncode == 1 and run.stderr.startswith("error:")
    assert len(run.stderr.strip().splitlines()) == 1
