"""The FMUs of the three-axis loop of a general satellite: ``python -m fmu build --satellite F.toml``.

- for a general satellite the controller FMU is the three-axis PD
  (inputs ``attitude_x/_y/_z``, ``attitude_reference_x/_y/_z``, outputs
  ``torque_command_x/_y/_z``, parameters ``inertia_x/_y/_z`` starting at the
  satellite's axis inertias) and the thruster FMU the chain of its thrusters
  (input ``torque_command_x/_y/_z``, outputs one force per thruster named as
  the plant's input, ``<name>_firing``, ``side_force_x/_y/_z``); both carry
  the satellite's description and pass fmpy's validation;
- `fmu.master.cosimulate` connects the three by variable name, and the FMU
  loop of two satellites (science_satellite, four_booms_3d: both built and
  run in one process) equals `ClosedLoop` on the blocks of
  ``scenarios/three_axis.py`` to 1e-9 relative on every signal, with the
  same firings; that reference is, signal for signal, the slew
  ``scenarios/three_axis.py`` flies (its ``fly``);
- the controller FMU's torque command equals `ThreeAxisController`'s for a
  given input sequence; the thruster FMU's state round trips;
- bad parameters and a wrong step give fmi2Error naming the cause, never
  fmi2Fatal; a thruster named like a loop variable and thrusters that
  cannot give torque about every axis are refused before any build;
- ``scenarios/closed_loop_fmu.py --satellite F.toml`` (short, on the built
  FMUs) exits 0 and its results.json holds the differences; FMUs of another
  satellite are refused in one line.
"""

import json
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

from fmu.build import THREE_AXIS_CONTROLLER_NAMES, configure_plant, thruster_fmu_problem  # noqa: E402
from fmu.master import (LogCapture, ThreeAxisLoopSpec, closed_loop_reference, connections, cosimulate,  # noqa: E402
                        instantiate, open_fmu, relative_difference)
from statespace import Satellite  # noqa: E402
from statespace.general_plant import general_signals  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
EXAMPLES = REPO / "examples"
SATELLITES = ("science_satellite", "four_booms_3d")
ROLES = ("plant", "controller", "thruster")
MODES = 4
STEPS = 300
SLEW = (0.1, -0.05, 0.08)
FMI_ERROR = 3
DT = 0.1


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """satellite stem -> (folder, {role: LoadedFmu}, the satellite in SI): one build per satellite per module."""
    folders = {}
    for stem in SATELLITES:
        out = tmp_path_factory.mktemp(stem)
        result = subprocess.run([sys.executable, "-m", "fmu", "build", "--out", str(out), "--satellite",
                                 str(EXAMPLES / f"{stem}.toml"), "--modes", str(MODES)], cwd=REPO,
                                capture_output=True, text=True, timeout=600)
        assert result.returncode == 0, result.stderr
        assert sorted(Path(line).name for line in result.stdout.split()) == \
            ["flexsat_controller.fmu", "flexsat_plant.fmu", "flexsat_thruster.fmu"]
        folders[stem] = out
    loaded = {stem: {role: open_fmu(folder / f"flexsat_{role}.fmu") for role in ROLES}
              for stem, folder in folders.items()}
    yield {stem: (folders[stem], loaded[stem], Satellite.from_toml(EXAMPLES / f"{stem}.toml").to_si())
           for stem in SATELLITES}
    for fmus in loaded.values():
        for fmu in fmus.values():
            fmu.close()


def spec_of(satellite, **changes):
    return ThreeAxisLoopSpec(satellite, n_modes=MODES, slew=SLEW, **changes)


# -- the FMUs ------------------------------------------------------------------------------------

@pytest.mark.parametrize("stem", SATELLITES)
def test_the_loop_fmus_are_valid_and_built_for_the_satellite(built, stem):
    _, fmus, satellite = built[stem]
    modules = set()
    for role in ROLES:
        fmu = fmus[role]
        assert validate_fmu(str(fmu.path)) == [], role
        with zipfile.ZipFile(fmu.path) as archive:
            document = json.loads(archive.read("resources/flexsat_plant_satellite.json"))
            modules.add(archive.read("resources/slavemodule.txt").decode().strip())
        assert document["schema"] == "general"
        assert type(satellite).from_mapping(document["satellite"]) == satellite
    assert len(modules) == 3
    controller, thruster = fmus["controller"], fmus["thruster"]
    assert {v.name for v in controller.model_description.modelVariables} == set(THREE_AXIS_CONTROLLER_NAMES)
    assert [v.name for v in controller.model_description.modelVariables if v.causality == "input"] == \
        ["attitude_x", "attitude_y", "attitude_z", "attitude_reference_x", "attitude_reference_y",
         "attitude_reference_z"]
    axis_inertia = 1 / np.diag(np.linalg.inv(satellite.inertia_about_centre_of_mass))
    for a, j in zip("xyz", axis_inertia):
        assert float(controller.variables[f"inertia_{a}"].start) == j
        assert controller.variables[f"torque_command_{a}"].unit == "N.m"
    names = [t.name for t in satellite.thrusters]
    outputs = [u.variable.name for u in thruster.model_description.outputs]
    assert outputs == names + [f"{n}_firing" for n in names] + ["side_force_x", "side_force_y", "side_force_z"]
    plant_inputs, _ = general_signals(satellite)
    assert set(names) <= set(plant_inputs)
    for unknown in thruster.model_description.outputs:        # direct feed-through from the command only
        assert sorted(v.name for v in unknown.dependencies) == ["torque_command_x", "torque_command_y",
                                                               "torque_command_z"]
    assert thruster.variables[names[0]].unit == "N" and thruster.variables["min_on_time"].unit == "s"


def test_two_satellites_fmus_do_not_share_modules(built):
    modules = set()
    for stem in SATELLITES:
        for role in ROLES:
            with zipfile.ZipFile(built[stem][1][role].path) as archive:
                modules.add(archive.read("resources/slavemodule.txt").decode().strip())
    assert len(modules) == 6


def test_the_fmus_connect_by_name(built):
    _, fmus, satellite = built["science_satellite"]
    links = {(target, origin): names for target, names, origin in connections(fmus)}
    assert links == {
        ("controller", "plant"): ["attitude_x", "attitude_y", "attitude_z"],
        ("thruster", "controller"): ["torque_command_x", "torque_command_y", "torque_command_z"],
        ("plant", "thruster"): [t.name for t in satellite.thrusters],
    }
    assert list(links)[-1] == ("plant", "thruster")           # set after every output is read


# -- the loop against ClosedLoop -------------------------------------------------------------------

@pytest.mark.parametrize("stem", SATELLITES)
def test_fmu_loop_equals_closed_loop(built, stem):
    _, fmus, satellite = built[stem]
    spec = spec_of(satellite)
    fmu_run = cosimulate(fmus, spec, STEPS)
    reference, jets = closed_loop_reference(spec, STEPS)
    assert fmu_run.signals.dtype.names == tuple(spec.signals)
    assert np.array_equal(fmu_run.time, reference.time)
    difference = relative_difference(fmu_run, reference, spec.signals)
    worst = max(difference, key=difference.get)
    # measured: science_satellite 0 (bit for bit), four_booms_3d 3e-14 (side force; the rest below 3e-15)
    assert difference[worst] < 1e-9, (worst, difference[worst])
    for name in spec.thruster_names:
        assert np.array_equal(fmu_run[f"{name}_firing"], reference[f"{name}_firing"]), name
        assert np.array_equal(fmu_run[name], reference[name]), name
    assert sum(jet.firings for jet in jets.values()) > 0
    assert all(np.max(np.abs(reference[f"attitude_{a}"])) > 1e-3 for a in "xyz")     # the slew is under way
    assert np.all(np.isfinite(fmu_run.signals.view(float)))


def test_the_reference_run_is_the_slew_of_the_three_axis_scenario(scenario_three_axis):
    """closed_loop_reference runs the loop that scenarios/three_axis.py flies (its fly(), same blocks)."""
    from statespace import plant
    satellite = Satellite.from_toml(EXAMPLES / "four_booms_3d.toml").to_si()
    spec = spec_of(satellite)
    reference, _ = closed_loop_reference(spec, STEPS)
    g = plant(satellite, modes=MODES, zeta=spec.zeta)
    flown, _ = scenario_three_axis.fly(g, satellite, np.array(spec.inertia), spec.bandwidth, np.array(SLEW), STEPS)
    for name in flown.signals.dtype.names:
        assert np.array_equal(flown[name], reference[name]), name


def test_controller_fmu_equals_three_axis_controller(built):
    from controllers.three_axis import ThreeAxisController, discrete_three_axis, three_axis_pd
    _, fmus, satellite = built["four_booms_3d"]
    fmu = fmus["controller"]
    inertia, bandwidth = (120.0, 95.0, 140.0), 0.3
    parameters = {"inertia_x": inertia[0], "inertia_y": inertia[1], "inertia_z": inertia[2],
                  "bandwidth": bandwidth, "damping": 0.6, "derivative_filter": 8.0, "dt": DT}
    system = discrete_three_axis(three_axis_pd(list(inertia), bandwidth, 0.6, derivative_filter=8.0,
                                               gains="per_axis"), DT, delay=False)
    rng = np.random.default_rng(3)
    attitudes = np.cumsum(rng.normal(0, 0.02, (80, 3)), axis=0)
    references = np.repeat(rng.uniform(-0.3, 0.3, (4, 3)), 20, axis=0)
    k = [0]
    block = ThreeAxisController(system, reference=lambda t: references[k[0]], error="rotation")
    slave = instantiate(fmu, "controller", parameters)
    inputs = [fmu.vr(f"attitude_{a}") for a in "xyz"] + [fmu.vr(f"attitude_reference_{a}") for a in "xyz"]
    outputs = [fmu.vr(f"torque_command_{a}") for a in "xyz"]
    try:
        for k[0] in range(len(attitudes)):
            slave.setReal(inputs, list(attitudes[k[0]]) + list(references[k[0]]))
            got = slave.getReal(outputs)
            expected = block.step(DT, dict(zip(("attitude_x", "attitude_y", "attitude_z"), attitudes[k[0]])))
            assert got == [expected[f"torque_command_{a}"] for a in "xyz"], k[0]       # bit for bit
            slave.doStep(k[0] * DT, DT)
    finally:
        slave.terminate()
        slave.freeInstance()


def test_thruster_fmu_state_round_trips_into_another_instance(built):
    _, fmus, satellite = built["science_satellite"]
    fmu = fmus["thruster"]
    commands = [fmu.vr(f"torque_command_{a}") for a in "xyz"]
    outputs = [fmu.vr(u.variable.name) for u in fmu.model_description.outputs if u.variable.type == "Real"]
    firings = [fmu.vr(u.variable.name) for u in fmu.model_description.outputs if u.variable.type == "Integer"]
    assert len(firings) == len(satellite.thrusters)          # the firings are discrete Integers
    slave, other = instantiate(fmu, "a"), instantiate(fmu, "b")

    def drive(instance, start):
        got = []
        for k in range(start, start + 30):
            instance.setReal(commands, [0.4 * np.sin(0.3 * k), -0.3 * np.cos(0.2 * k), 0.5 * np.sin(0.1 * k)])
            got.append(instance.getReal(outputs) + instance.getInteger(firings))
            instance.doStep(k * DT, DT)
        return got

    try:
        drive(slave, 0)
        saved = slave.getFMUstate()
        first = drive(slave, 30)
        assert any(any(row) for row in first)                   # it fires
        copy = other.deSerializeFMUstate(slave.serializeFMUstate(saved))
        other.setFMUstate(copy)
        assert drive(other, 30) == first
        slave.freeFMUstate(saved)
        other.freeFMUstate(copy)
    finally:
        slave.freeInstance()
        other.freeInstance()


# -- errors ----------------------------------------------------------------------------------------

@pytest.mark.parametrize("role, parameters, named", [
    ("controller", {"bandwidth": 0.0}, "bandwidth"),
    ("controller", {"inertia_y": -5.0}, "inertia_y"),
    ("controller", {"dt": 0.0}, "dt"),
    ("thruster", {"pwpf_hysteresis": 0.5}, "pwpf_hysteresis"),          # above the on threshold 0.45
    ("thruster", {"min_on_time": 0.2}, "min_on_time"),                  # longer than dt
    ("thruster", {"pwpf_gain": 0.0}, "pwpf_gain"),
])
def test_a_bad_parameter_is_an_error_status_naming_it(built, role, parameters, named):
    fmu = built["science_satellite"][1][role]
    capture = LogCapture()
    with pytest.raises(FMICallException) as caught:
        instantiate(fmu, "bad", parameters, callbacks=capture.callbacks)     # frees the instance
    assert caught.value.status == FMI_ERROR                                 # not fmi2Fatal
    assert caught.value.function == "fmi2ExitInitializationMode"
    errors = capture.errors()
    assert errors and all(status == FMI_ERROR for _, status, _, _ in errors)
    assert any(f"{named} = " in message and "out of range" in message for *_, message in errors), errors
    good = instantiate(fmu, "good")                                          # the importer goes on
    try:
        good.doStep(0.0, DT)
    finally:
        good.freeInstance()


@pytest.mark.parametrize("role", ["controller", "thruster"])
def test_a_step_other_than_dt_is_an_error_status(built, role):
    fmu = built["four_booms_3d"][1][role]
    capture = LogCapture()
    slave = instantiate(fmu, "step", callbacks=capture.callbacks)
    try:
        with pytest.raises(FMICallException) as caught:
            slave.doStep(0.0, 2 * DT)
        assert caught.value.status == FMI_ERROR
        assert any("must equal" in message and "dt = 0.1" in message for *_, message in capture.errors())
    finally:
        slave.freeInstance()


def test_a_thruster_named_like_a_loop_variable_is_refused():
    text = (EXAMPLES / "four_booms_3d.toml").read_text()
    for clash in ("side_force_x", "attitude_reference_y", "pwpf_gain"):
        bad = text.replace('name = "roll_plus_a"', f'name = "{clash}"', 1)
        assert bad != text
        with pytest.raises(ValueError, match=f"thruster '{clash}' has the name of a variable"):
            configure_plant(_from_text(bad, clash))


def _from_text(text, stem):
    import tempfile
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"{stem}.toml"
        path.write_text(text)
        return Satellite.from_toml(path)


def test_thrusters_that_cannot_turn_the_satellite_about_every_axis_are_reported():
    satellite = Satellite.from_toml(EXAMPLES / "four_booms_3d.toml").to_si()
    from dataclasses import replace
    assert thruster_fmu_problem(satellite) is None
    assert thruster_fmu_problem(replace(satellite, thrusters=())) == "it has no [[thruster]] tables"
    roll_only = replace(satellite, thrusters=tuple(t for t in satellite.thrusters if t.name.startswith("roll")))
    assert "cannot produce torque along" in thruster_fmu_problem(roll_only)


# -- the scenario ----------------------------------------------------------------------------------

def run_scenario(*arguments, timeout=300):
    return subprocess.run([sys.executable, str(REPO / "scenarios" / "closed_loop_fmu.py"), *arguments], cwd=REPO,
                          capture_output=True, text=True, timeout=timeout)


def test_scenario_runs_the_three_axis_loop_of_a_general_satellite(built, tmp_path):
    folder, _, _ = built["science_satellite"]
    out = tmp_path / "out"
    result = run_scenario("--satellite", str(EXAMPLES / "science_satellite.toml"), "--fmu-dir", str(folder),
                          "--modes", str(MODES), "--hours", "0.01", "--out", str(out))
    assert result.returncode == 0, result.stderr
    results = json.loads((out / "results.json").read_text())
    assert results["steps"] == 360 and results["satellite"]["file"] == "science_satellite.toml"
    assert results["slew_rad"] == list(SLEW)
    difference = results["fmu_vs_closed_loop"]
    assert set(difference["max_relative_difference"]) >= {"attitude_x", "torque_command_z", "roll_plus_a",
                                                           "roll_plus_a_firing", "side_force_y"}
    assert difference["largest_relative_difference"] < 1e-9
    assert max(difference["max_relative_difference"].values()) == difference["largest_relative_difference"]
    assert difference["firing_sequences_equal"] and results["firing_count"] > 0
    assert sorted(p.name for p in out.iterdir()) == ["closed_loop_fmu_three_axis.png", "results.json"]
    assert "FMU vs ClosedLoop" in result.stdout


def _import_scenario(stem):
    import importlib.util
    folder = str(REPO / "scenarios")
    sys.path.insert(0, folder)
    try:
        spec = importlib.util.spec_from_file_location(f"{stem}_scenario", REPO / "scenarios" / f"{stem}.py")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(folder)
    return module


@pytest.fixture(scope="module")
def scenario_three_axis():
    """scenarios/three_axis.py imported in process."""
    return _import_scenario("three_axis")


@pytest.fixture(scope="module")
def scenario():
    """scenarios/closed_loop_fmu.py imported in process (its errors are checked without a start-up each)."""
    return _import_scenario("closed_loop_fmu")


def run_in_process(scenario, capsys, arguments):
    """(exit status, stderr lines) of the scenario's main."""
    try:
        status = scenario.main(arguments)
    except SystemExit as stop:                      # argparse
        status = stop.code
    return status, capsys.readouterr().err.strip().splitlines()


def test_scenario_refuses_fmus_built_for_another_satellite(built, tmp_path, scenario, capsys):
    folder, _, _ = built["science_satellite"]
    out = tmp_path / "out"
    status, lines = run_in_process(scenario, capsys, ["--satellite", str(EXAMPLES / "four_booms_3d.toml"),
                                                      "--fmu-dir", str(folder), "--hours", "0.01", "--out", str(out)])
    assert status == 2 and len(lines) == 1 and "is not built for the satellite of" in lines[0], lines
    assert not out.exists()


@pytest.mark.parametrize("arguments, needle", [
    (["--slew", "0.1,0.2,0.3"], "--slew: applies only with a general --satellite"),
    (["--satellite", str(EXAMPLES / "four_booms_3d.toml"), "--slew", "0.1,0.2"], "must be three"),
    (["--satellite", str(EXAMPLES / "four_booms_3d.toml"), "--modes", "0"], "argument --modes"),
    (["--satellite", "no_thrusters"], "it has no [[thruster]] tables"),
])
def test_scenario_option_errors_are_one_line(tmp_path, scenario, capsys, arguments, needle):
    if arguments[-1] == "no_thrusters":
        text = (EXAMPLES / "four_booms_3d.toml").read_text()
        arguments = ["--satellite", str(tmp_path / "no_thrusters.toml")]
        (tmp_path / "no_thrusters.toml").write_text(text.split("[[thruster]]")[0])
    status, lines = run_in_process(scenario, capsys, [*arguments, "--out", str(tmp_path / "out")])
    assert status == 2, lines
    assert len(lines) == 1 and needle in lines[0], lines
    assert not (tmp_path / "out").exists()
