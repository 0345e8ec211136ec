"""The pythonfmu plant FMU of any satellite: ``python -m fmu build --satellite F.toml --modes N --zeta Z``.

- a general satellite (examples/science_satellite.toml: three booms, one
  with torsion, twelve body thrusters and one on a boom): the FMU carries
  its SI description in its resources, its variables are the three-axis
  plant's signals (`statespace.general_plant.general_signals`: names,
  order, SI units, descriptions, causality), ``n_modes`` and ``zeta`` are
  its only parameters, with --modes and --zeta as start values;
- co-simulated with fmpy, a piecewise-constant input on several inputs
  gives every output of python-control's own exact discretization of the
  same plant (`statespace.discretize`) to 1e-10 relative, for three
  general satellites (the science satellite, examples/sail_cross.toml: a
  symmetric cross whose modes come in repeated pairs, and
  examples/four_booms_3d.toml: four unequal booms in 3-D); n_modes and zeta
  set through FMI change the plant accordingly; bad values give fmi2Error
  naming the parameter, never fmi2Fatal;
- a paper-schema file gives the paper's plant FMU whose satellite
  parameters start at the file's values (SI), and runs beside the general
  FMU in one process (each runs its own satellite);
- a --satellite file that does not exist or is invalid: exit status 1, one
  line naming --satellite, no folder left behind.
"""

import json
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

from fmu.master import LogCapture, instantiate, open_fmu, plant_state  # noqa: E402
from statespace import GeneralSatellite, Satellite, discretize, plant  # noqa: E402
from statespace.general_plant import general_signals  # noqa: E402
from statespace.limits import MAX_MODES  # noqa: E402
from statespace.signals import SATELLITE_QUANTITIES, unit_of_kind  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
EXAMPLE = REPO / "examples" / "science_satellite.toml"
#: the general satellites whose plant FMU is checked against python-control: fixture parameter -> file
GENERAL_EXAMPLES = {"science": EXAMPLE, "sail_cross": REPO / "examples" / "sail_cross.toml",
                    "four_booms": REPO / "examples" / "four_booms_3d.toml"}
MODES, ZETA = 6, 2e-3
FMI_ERROR = 3
DT = 0.5

#: the paper's schema in US units (a shorter boom and a lighter tip than ATS-D's)
PAPER_TOML = ('name = "short ATS-D"\nunits = "US"\n[body]\nweight = 641.4\ninertia = 76.9\nradius = 2.0\n'
              '[booms]\nlength = 100.0\nmass_per_length = 0.8125e-3\nbending_stiffness = 26.0\ntip_weight = 12.0\n')


def run_build(*arguments):
    return subprocess.run([sys.executable, "-m", "fmu", "build", *arguments], cwd=REPO, capture_output=True,
                          text=True, timeout=600)


@pytest.fixture(scope="module")
def general_builds(tmp_path_factory):
    """name of GENERAL_EXAMPLES -> (LoadedFmu, the satellite as read from the file it was built from):
    each built on first use, once per module."""
    built = {}

    def get(name):
        if name not in built:
            folder = tmp_path_factory.mktemp(f"general_fmu_{name}")
            source = folder / GENERAL_EXAMPLES[name].name
            shutil.copyfile(GENERAL_EXAMPLES[name], source)     # the file as built: the reference reads the same
            result = run_build("--out", str(folder / "out"), "--satellite", str(source), "--modes", str(MODES),
                               "--zeta", repr(ZETA))
            assert result.returncode == 0, result.stderr
            assert sorted(Path(line).name for line in result.stdout.split()) == \
                ["flexsat_controller.fmu", "flexsat_plant.fmu", "flexsat_thruster.fmu"]
            built[name] = open_fmu(folder / "out" / "flexsat_plant.fmu"), Satellite.from_toml(source)
        return built[name]

    yield get
    for loaded, _ in built.values():
        loaded.close()


@pytest.fixture(scope="module")
def general(general_builds):
    """The science satellite's plant FMU: (LoadedFmu, the satellite as read from the file it was built from)."""
    return general_builds("science")


@pytest.fixture(scope="module", params=list(GENERAL_EXAMPLES))
def any_general(request, general_builds):
    """Each general satellite's plant FMU in turn (the science satellite's is `general`'s)."""
    return general_builds(request.param)


@pytest.fixture(scope="module")
def paper(tmp_path_factory):
    folder = tmp_path_factory.mktemp("paper_fmu")
    source = folder / "short_ats_d.toml"
    source.write_text(PAPER_TOML)
    result = run_build("--out", str(folder / "out"), "--satellite", str(source), "--modes", "4", "--zeta", "0.01")
    assert result.returncode == 0, result.stderr
    loaded = open_fmu(folder / "out" / "flexsat_plant.fmu")
    yield loaded, Satellite.from_toml(source)
    loaded.close()


def reference_run(satellite, modes, zeta, inputs):
    """Outputs after each step of python-control's exact discretization, inputs (steps, m) held per step."""
    g = discretize(plant(satellite.to_si(), modes=modes, zeta=zeta), DT)
    a, b, c = (np.asarray(m, float) for m in (g.A, g.B, g.C))
    x = np.zeros(a.shape[0])
    outputs = []
    for u in inputs:
        x = a @ x + b @ u
        outputs.append(c @ x)
    return np.array(outputs), g


def piecewise_constant(names, steps):
    """(steps, len(names)) inputs: a different constant on each input, changing every 20 steps."""
    rng = np.random.default_rng(7)
    levels = rng.uniform(-1.0, 1.0, (steps // 20 + 1, len(names)))
    scale = np.array([1e-3 if name.startswith("torque") else 5e-3 for name in names])
    return np.repeat(levels, 20, axis=0)[:steps] * scale


def fmu_run(fmu, names, inputs, parameters=None):
    slave = instantiate(fmu, "run", parameters)
    try:
        input_vrs = [fmu.vr(n) for n in names]
        output_names = [u.variable.name for u in fmu.model_description.outputs]
        output_vrs = [fmu.vr(n) for n in output_names]
        assert slave.getReal(output_vrs) == [0.0] * len(output_vrs)          # at rest
        outputs = []
        for k, u in enumerate(inputs):
            slave.setReal(input_vrs, list(u))
            slave.doStep(k * DT, DT)
            outputs.append(slave.getReal(output_vrs))
        return np.array(outputs), plant_state(slave)
    finally:
        slave.terminate()
        slave.freeInstance()


# -- the general satellite's FMU -----------------------------------------------------------------

def test_general_plant_fmu_is_valid_and_carries_its_satellite(general):
    fmu, satellite = general
    assert validate_fmu(str(fmu.path)) == []
    with zipfile.ZipFile(fmu.path) as archive:
        configuration = json.loads(archive.read("resources/flexsat_plant_satellite.json"))
        module = archive.read("resources/slavemodule.txt").decode().strip()
    assert configuration["schema"] == "general" and configuration["source"] == "science_satellite.toml"
    assert (configuration["n_modes"], configuration["zeta"]) == (MODES, ZETA)
    assert GeneralSatellite.from_mapping(configuration["satellite"]) == satellite.to_si()     # SI, exact
    assert module.startswith("flexsat_plant__plant_")
    assert satellite.name in fmu.model_description.description


def test_general_plant_fmu_variables_are_the_three_axis_signals(general):
    fmu, satellite = general
    md = fmu.model_description
    inputs, outputs = general_signals(satellite)
    assert satellite.thrusters and any(not b.torsionally_rigid for b in satellite.booms)    # every kind of signal
    parameters = [v for v in md.modelVariables if v.causality == "parameter"]
    assert [v.name for v in parameters] == ["n_modes", "zeta"]           # no satellite quantity
    assert all(v.variability == "fixed" for v in parameters)
    n_modes, zeta = parameters
    assert n_modes.type == "Integer" and n_modes.start == str(MODES) and int(n_modes.min) == 1
    assert int(n_modes.max) <= MAX_MODES
    assert zeta.type == "Real" and float(zeta.start) == ZETA and zeta.unit == "1"
    assert [v.name for v in md.modelVariables if v.causality == "input"] == list(inputs)
    assert [u.variable.name for u in md.outputs] == list(outputs)
    assert {v.name for v in md.modelVariables} == {"n_modes", "zeta", *inputs, *outputs}
    for table, causality in ((inputs, "input"), (outputs, "output")):
        for name, (kind, description) in table.items():
            variable = fmu.variables[name]
            assert variable.causality == causality and variable.type == "Real"
            assert variable.unit == unit_of_kind(kind, "SI").replace(" ", "."), name
            assert variable.description.startswith(description), name
            if causality == "input":
                assert float(variable.start) == 0.0 and variable.variability == "continuous"
    assert fmu.variables["magnetometer_root_torque"].unit == "N.m"
    assert fmu.variables["antenna_plus_y_tip_deflection_2"].unit == "m"
    assert "antenna_plus_y_root_torque" not in fmu.variables                # torsionally rigid
    assert all(u.dependencies == [] for u in md.outputs)                     # D = 0
    assert all(u.dependencies == [] for u in md.initialUnknowns)


def test_general_plant_fmu_matches_python_control_on_every_output(any_general):
    fmu, satellite = any_general
    inputs, _ = general_signals(satellite)
    names = ["torque_x", "torque_z", "force_y", "roll_plus_a", "yaw_minus_b"]
    names += [name for name in list(inputs)[-1:] if name not in names]     # the science satellite's boom thruster
    steps = 200
    u = piecewise_constant(names, steps)
    full = np.zeros((steps, len(inputs)))
    for k, name in enumerate(names):
        full[:, list(inputs).index(name)] = u[:, k]
    expected, g = reference_run(satellite, MODES, ZETA, full)
    got, state = fmu_run(fmu, names, u)
    assert state["x"].shape == (2 * (6 + MODES),) and state["time"] == pytest.approx(steps * DT)
    output_names = [v.variable.name for v in fmu.model_description.outputs]
    assert output_names == list(g.output_labels)
    worst = 0.0
    for k, name in enumerate(output_names):
        scale = np.max(np.abs(expected[:, k]))
        assert scale > 0, name                              # every output is excited
        difference = np.max(np.abs(got[:, k] - expected[:, k])) / scale
        worst = max(worst, difference)
        assert difference < 1e-10, (name, difference)
    print(f"largest relative difference FMU vs python-control over {len(output_names)} outputs: {worst:.2e}")


def test_n_modes_and_zeta_set_through_fmi_change_the_plant(general):
    fmu, satellite = general
    names = ["torque_y", "force_z", "pitch_plus_a"]
    steps = 60
    u = piecewise_constant(names, steps)
    inputs, _ = general_signals(satellite)
    full = np.zeros((steps, len(inputs)))
    for k, name in enumerate(names):
        full[:, list(inputs).index(name)] = u[:, k]
    default, _ = fmu_run(fmu, names, u)
    got, state = fmu_run(fmu, names, u, {"n_modes": 3, "zeta": 0.05})
    assert state["x"].shape == (2 * (6 + 3),)
    assert state["values"]["n_modes"] == 3 and state["values"]["zeta"] == 0.05
    expected, _ = reference_run(satellite, 3, 0.05, full)
    assert np.max(np.abs(got - expected)) <= 1e-10 * np.max(np.abs(expected))
    flexible = [k for k, v in enumerate(fmu.model_description.outputs) if "_root_moment_" in v.variable.name]
    assert not np.allclose(got[:, flexible], default[:, flexible], rtol=1e-3, atol=0)
    only_zeta, _ = fmu_run(fmu, names, u, {"zeta": 0.05})
    expected, _ = reference_run(satellite, MODES, 0.05, full)
    assert np.max(np.abs(only_zeta - expected)) <= 1e-10 * np.max(np.abs(expected))


def test_general_plant_fmu_state_round_trips_into_another_instance(general):
    fmu, _ = general
    vrs = [fmu.vr("torque_x"), fmu.vr("magnetometer_tip_z")]
    outputs = [fmu.vr(u.variable.name) for u in fmu.model_description.outputs]
    slave, other = instantiate(fmu, "a"), instantiate(fmu, "b")

    def drive(instance, start):
        for k in range(start, start + 20):
            instance.setReal(vrs, [1e-3 * np.sin(0.1 * k), 1e-2 * np.cos(0.2 * k)])
            instance.doStep(k * DT, DT)
        return instance.getReal(outputs)

    try:
        drive(slave, 0)
        saved = slave.getFMUstate()
        first = drive(slave, 20)
        copy = other.deSerializeFMUstate(slave.serializeFMUstate(saved))
        other.setFMUstate(copy)
        assert drive(other, 20) == first
        slave.freeFMUstate(saved)
        other.freeFMUstate(copy)
    finally:
        slave.freeInstance()
        other.freeInstance()


@pytest.mark.parametrize("parameters, named", [
    ({"zeta": 1.0}, "zeta"),
    ({"zeta": -0.1}, "zeta"),
    ({"n_modes": 0}, "n_modes"),
    ({"n_modes": MAX_MODES + 1}, "n_modes"),
])
def test_bad_parameters_of_the_general_plant_give_an_error_status(general, parameters, named):
    fmu, _ = general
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


# -- the paper's schema --------------------------------------------------------------------------

def test_paper_schema_file_gives_parameters_with_the_file_s_values(paper, general):
    fmu, satellite = paper
    si = satellite.to_si()
    assert si.boom_length != Satellite.ats_d().to_si().boom_length
    md = fmu.model_description
    assert validate_fmu(str(fmu.path)) == []
    parameters = [v for v in md.modelVariables if v.causality == "parameter"]
    assert [v.name for v in parameters] == [name for name, _, _ in SATELLITE_QUANTITIES] + ["n_modes", "zeta"]
    for name, unit, _ in SATELLITE_QUANTITIES:
        assert float(fmu.variables[name].start) == getattr(si, name), name          # exact, in SI
        assert fmu.variables[name].unit == unit
    assert fmu.variables["n_modes"].start == "4" and float(fmu.variables["zeta"].start) == 0.01
    assert [v.name for v in md.modelVariables if v.causality == "input"] == ["torque", "force", "thruster"]
    # it runs its own satellite beside the general plant FMU in this process
    u = np.array([[1e-3, -2e-3, 5e-4]] * 30)
    got, state = fmu_run(fmu, ["torque", "force", "thruster"], u)
    assert state["x"].shape == (2 * (2 + 4),)
    expected, _ = reference_run(satellite, 4, 0.01, u)
    assert np.max(np.abs(got - expected)) <= 1e-12 * np.max(np.abs(expected))
    general_fmu, _ = general
    y, _ = fmu_run(general_fmu, ["torque_x"], np.full((3, 1), 1e-3))
    assert y.shape == (3, len(general_fmu.model_description.outputs))


# -- command-line errors -------------------------------------------------------------------------

@pytest.mark.parametrize("case", ["missing", "invalid", *(pytest.param(c, marks=pytest.mark.slow)
                                                           for c in ("folder", "paper-invalid", "reserved-name"))])
def test_a_bad_satellite_file_is_a_one_line_error_and_leaves_no_folder(tmp_path, case):
    files = {"invalid": EXAMPLE.read_text().replace("length = 20.0", "length = -20.0", 1),
             "paper-invalid": PAPER_TOML.replace("radius = 2.0", 'radius = "big"'),
             "reserved-name": EXAMPLE.read_text().replace('name = "roll_plus_a"', 'name = "zeta"', 1)}
    path = tmp_path / f"{case}.toml"
    if case == "folder":
        path.mkdir()
    elif case in files:
        path.write_text(files[case])
    out = tmp_path / "new" / "deeper" / "out"
    result = run_build("--out", str(out), "--satellite", str(path))
    assert result.returncode == 1, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: --satellite {str(path)!r}: "), result.stderr
    assert "Traceback" not in result.stderr and result.stdout == ""
    needle = {"missing": "no such file", "folder": "is a folder", "invalid": "length",
              "paper-invalid": "radius", "reserved-name": "'zeta'"}[case]
    assert needle in lines[0]
    assert not (tmp_path / "new").exists()


@pytest.mark.parametrize("options, needle", [
    (["--modes", "0"], "--modes must be an integer in [1, 2000]"),
    (["--zeta", "1.5"], "--zeta = 1.5 out of range [0, 1)"),
    (["--zeta", "nan"], "--zeta = nan out of range"),
    (["--station", "s:deflection:1.0:magnetometer"], "--station applies only with --native"),
    (["--name", "my_native"], "--name applies only with --native"),
])
def test_bad_plant_options_without_native_are_one_line_errors(tmp_path, options, needle):
    out = tmp_path / "new" / "out"
    result = run_build("--out", str(out), "--satellite", str(EXAMPLE), *options)
    assert result.returncode in (1, 2), result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], result.stderr
    assert not (tmp_path / "new").exists()
