"""The Python-free loop (fmu/native_loop.py): native controller and thruster FMUs beside the native plant.

- ``python -m fmu build --native`` writes the three native FMUs; fmpy's
  `validate_fmu` finds no problem in any; the controller and thruster have
  the names, value references, causalities, variabilities, units, bounds and
  start values of their pythonfmu twins (the controller: noise_std only 0,
  seed without effect, three calculated Tustin coefficients more);
- each native FMU equals its pythonfmu twin driven by the same inputs (noise
  0) to 1e-12 relative over 600 (controller) and 1000 (thruster) steps, for
  the default and another parameter set (at the edges of the ranges), with
  identical firings;
- the controller's Tustin coefficients (computed in C) equal control.c2d's;
- the whole native loop in fmpy (`fmu.master.cosimulate` with
  `NativeLoopSpec`) equals the pythonfmu loop (`LoopSpec.ats_d_slew`, noise 0)
  to 1e-12 with identical firings, and the C host (fmu/native/host_loop.c,
  no Python, empty environment) equals that;
- bad parameters, a step other than dt: fmi2Error with a logged message
  naming the parameter; the sources compile with -Wall -Wextra -pedantic
  without a warning; the GUID is a fingerprint of the build.
"""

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
from fmpy import read_model_description  # noqa: E402
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

from controllers.attitude import pd_controller  # noqa: E402
from fmu.master import (ACTUATED_SIGNALS, LogCapture, LoopSpec, cosimulate, instantiate, open_fmu,  # noqa: E402
                        relative_difference)
from fmu.native_loop import (CONTROLLER_IDENTIFIER, HOST_LOOP_SOURCE, NATIVE_FMUS, NativeLoopSpec,  # noqa: E402
                             THRUSTER_IDENTIFIER, build_native_controller, build_native_thruster)

from conftest import missing_tool, require_tool  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
CC = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
FMI_ERROR = 3
TOLERANCE = 1e-12
LOOP_STEPS = 3000
ROLES = ("plant", "controller", "thruster")
STRICT = ["-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic", "-Werror"]


# -- fixtures --------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def native_dir(tmp_path_factory):
    """The three native FMUs, built by the documented command in a separate process."""
    if CC is None:
        missing_tool("no C compiler (cc): the native FMUs are compiled at build time")
    out = tmp_path_factory.mktemp("native_loop")
    result = subprocess.run([sys.executable, "-m", "fmu", "build", "--native", "--out", str(out)], cwd=REPO,
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == [str(out / NATIVE_FMUS[role]) for role in ROLES]
    assert sorted(p.name for p in out.iterdir()) == sorted(NATIVE_FMUS.values()), "partial files left"
    return out


@pytest.fixture(scope="module")
def native(native_dir):
    fmus = {role: open_fmu(native_dir / NATIVE_FMUS[role]) for role in ROLES}
    yield fmus
    for fmu in fmus.values():
        fmu.close()


@pytest.fixture(scope="module")
def twins(fmu_dir):
    """The pythonfmu FMUs (tests/conftest.py builds them with `python -m fmu build`)."""
    fmus = {role: open_fmu(fmu_dir / f"flexsat_{role}.fmu") for role in ROLES}
    yield fmus
    for fmu in fmus.values():
        fmu.close()


@pytest.fixture(scope="module")
def loops(native, twins):
    """(native loop in fmpy, pythonfmu loop): the actuated ATS-D slew without sensor noise."""
    python = cosimulate(twins, LoopSpec.ats_d_slew(noise_std=0.0), LOOP_STEPS)
    compiled = cosimulate(native, NativeLoopSpec.ats_d_slew(noise_std=0.0), LOOP_STEPS)
    return compiled, python


def drive(fmu, parameters, inputs, outputs, integer_outputs=(), dt=0.1):
    """Instantiate `fmu` with `parameters`, then per step: set `inputs` (name -> array), read `outputs`
    (Real) and `integer_outputs`, doStep(dt).  Returns name -> array."""
    slave = instantiate(fmu, "driven", parameters)
    steps = len(next(iter(inputs.values())))
    record = {name: np.empty(steps) for name in (*outputs, *integer_outputs)}
    try:
        in_vrs = [fmu.vr(n) for n in inputs]
        out_vrs = [fmu.vr(n) for n in outputs]
        int_vrs = [fmu.vr(n) for n in integer_outputs]
        for k in range(steps):
            slave.setReal(in_vrs, [float(inputs[n][k]) for n in inputs])
            for name, value in zip(outputs, slave.getReal(out_vrs)):
                record[name][k] = value
            for name, value in zip(integer_outputs, slave.getInteger(int_vrs) if int_vrs else []):
                record[name][k] = value
            slave.doStep(k * dt, dt)
    finally:
        slave.terminate()
        slave.freeInstance()
    return record


def relative(a, b):
    scale = float(np.max(np.abs(b)))
    return float(np.max(np.abs(a - b))) / (scale if scale > 0 else 1.0)


def expect_refused(fmu, parameters, needle, **kwargs):
    """Instantiating `fmu` with `parameters` fails with fmi2Error and a logged message containing `needle`."""
    capture = LogCapture()
    with pytest.raises(FMICallException) as caught:
        instantiate(fmu, "refused", parameters, callbacks=capture.callbacks, **kwargs)
    assert caught.value.status == FMI_ERROR
    messages = [m[3] for m in capture.errors()]
    assert any(needle in m for m in messages), (needle, messages)
    return messages


# -- the FMUs and their model descriptions ----------------------------------------------------------------

@pytest.mark.parametrize("role", ROLES)
def test_validate_fmu_reports_no_problem(native_dir, role):
    assert validate_fmu(str(native_dir / NATIVE_FMUS[role])) == []


@pytest.mark.parametrize("role", ["controller", "thruster"])
def test_variables_are_those_of_the_pythonfmu_twin(native, twins, role):
    ours = {v.name: v for v in native[role].model_description.modelVariables}
    theirs = {v.name: v for v in twins[role].model_description.modelVariables}
    extra = {"tustin_pole", "tustin_residue", "tustin_feedthrough"} if role == "controller" else set()
    assert set(ours) == set(theirs) | extra
    for name, twin in theirs.items():
        mine = ours[name]
        for attribute in ("valueReference", "causality", "variability", "type", "unit", "start", "min"):
            assert getattr(mine, attribute) == getattr(twin, attribute), (name, attribute)
        if name not in ("noise_std", "seed"):
            assert mine.description == twin.description, name
    if role == "controller":
        assert ours["noise_std"].max == "0.0" and "must be 0" in ours["noise_std"].description
        assert "without effect" in ours["seed"].description
        assert all(ours[n].causality == "calculatedParameter" for n in extra)
    md = native[role].model_description
    assert md.coSimulation is not None and md.modelExchange is None
    assert md.coSimulation.canHandleVariableCommunicationStepSize is False
    assert md.defaultExperiment.stepSize == "0.1"
    with zipfile.ZipFile(native[role].path) as archive:
        names = set(archive.namelist())
    identifier = md.coSimulation.modelIdentifier
    assert {f"sources/{identifier}.c", f"sources/{identifier}_data.h", "sources/fmi2Functions.h",
            "sources/flexsat_native_cs.h", "sources/flexsat_native_cs_api.h",       # the shared FMI layer
            f"binaries/linux64/{identifier}.so"} <= names
    with zipfile.ZipFile(native[role].path) as archive:
        listed = re.findall(r'<File name="([^"]+)"', archive.read("modelDescription.xml").decode())
    assert listed == [f"{identifier}.c"]


# -- each native FMU equals its pythonfmu twin -----------------------------------------------------------

CONTROLLER_SETS = [{}, {"inertia": 1000.0, "bandwidth": 0.05, "damping": 0.5, "derivative_filter": 4.0,
                        "dt": 0.05}]


@pytest.mark.parametrize("parameters", CONTROLLER_SETS, ids=["defaults", "other"])
def test_native_controller_equals_the_pythonfmu_controller(native, twins, parameters):
    steps = 600
    dt = parameters.get("dt", 0.1)
    k = np.arange(steps)
    inputs = {"attitude": 1e-3 * np.sin(0.05 * k) + 2e-4 * ((k // 50) % 2),
              "attitude_reference": np.where(k >= 100, 5e-3, 0.0)}
    ours = drive(native["controller"], parameters, inputs, ["torque"], dt=dt)
    theirs = drive(twins["controller"], {**parameters, "noise_std": 0.0}, inputs, ["torque"], dt=dt)
    assert relative(ours["torque"], theirs["torque"]) < TOLERANCE
    assert np.max(np.abs(theirs["torque"])) > 0


# the second: the edges min_on_time = dt and pwpf_hysteresis = pwpf_on_threshold (both accepted, as by the twin);
# with min_on_time <= dt (required) a firing always lasts a whole step, so OnOffThruster never holds one
THRUSTER_SETS = [{}, {"dt": 0.01, "min_on_time": 0.01, "pwpf_hysteresis": 0.45, "pwpf_gain": 2.0,
                      "pwpf_time_constant": 0.3, "period": 5.0, "rise_time": 1.0, "max_torque": 2e-4,
                      "lever_arm": 0.7}]


@pytest.mark.parametrize("parameters", THRUSTER_SETS, ids=["defaults", "edges"])
def test_native_thruster_equals_the_pythonfmu_thruster(native, twins, parameters):
    steps = 1000
    dt = parameters.get("dt", 0.1)
    max_torque = parameters.get("max_torque", float(twins["thruster"].variables["max_torque"].start))
    k = np.arange(steps)
    command = max_torque * (2.0 * np.sin(2 * np.pi * k / 300) + 0.3 * np.cos(2 * np.pi * k / 37))
    inputs = {"torque_command": command}
    ours = drive(native["thruster"], parameters, inputs, ["thruster", "torque"], ["firing"], dt=dt)
    theirs = drive(twins["thruster"], parameters, inputs, ["thruster", "torque"], ["firing"], dt=dt)
    for name in ("thruster", "torque"):
        assert relative(ours[name], theirs[name]) < TOLERANCE, name
    np.testing.assert_array_equal(ours["firing"], theirs["firing"])
    assert np.count_nonzero(theirs["firing"] == 1) and np.count_nonzero(theirs["firing"] == -1)


@pytest.mark.parametrize("parameters", [{}, CONTROLLER_SETS[1], {"dt": 2.0, "derivative_filter": 300.0},
                                        {"inertia": 3.5, "bandwidth": 1.2, "damping": 1.4, "dt": 1e-3}])
def test_tustin_coefficients_equal_control_c2d(native, parameters):
    fmu = native["controller"]
    values = {v.name: float(v.start) for v in fmu.model_description.modelVariables
              if v.causality == "parameter" and v.type == "Real"}
    values.update(parameters)
    reference = control.c2d(control.ss(pd_controller(values["inertia"], values["bandwidth"], values["damping"],
                                                     derivative_filter=values["derivative_filter"])),
                            values["dt"], method="tustin")
    a, b, c, d = (np.asarray(m, float) for m in (reference.A, reference.B, reference.C, reference.D))
    assert a.shape == (1, 1)
    slave = instantiate(fmu, "tustin", parameters)
    try:
        pole, residue, feedthrough = slave.getReal([fmu.vr(n) for n in
                                                    ("tustin_pole", "tustin_residue", "tustin_feedthrough")])
    finally:
        slave.freeInstance()
    assert pole == pytest.approx(a[0, 0], rel=1e-13, abs=0)
    assert residue == pytest.approx((c @ b)[0, 0], rel=1e-12, abs=0)
    assert feedthrough == pytest.approx(d[0, 0], rel=1e-13, abs=0)


# -- the whole loop ----------------------------------------------------------------------------------------

def test_native_loop_in_fmpy_equals_the_pythonfmu_loop(loops):
    compiled, python = loops
    errors = relative_difference(compiled.signals, python.signals, ACTUATED_SIGNALS)
    assert max(errors.values()) < TOLERANCE, errors
    np.testing.assert_array_equal(compiled["firing"], python["firing"])
    assert np.count_nonzero(python["firing"]) > 100          # the loop fires
    np.testing.assert_array_equal(compiled.time, python.time)


def test_native_loop_refuses_sensor_noise(native):
    expect_refused(native["controller"], NativeLoopSpec.ats_d_slew().controller_parameters(), "noise_std")


@pytest.fixture(scope="module")
def host_loop(native, tmp_path_factory):
    exe = tmp_path_factory.mktemp("host_loop") / "host_loop"
    include = Path(native["controller"].unzip_directory) / "sources"
    result = subprocess.run([CC, *STRICT, f"-I{include}", "-o", str(exe), str(HOST_LOOP_SOURCE), "-ldl"],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""
    return exe


def host_arguments(native, steps, *settings):
    args = []
    for role in ROLES:
        md = native[role].model_description
        args += [str(Path(native[role].unzip_directory) / "binaries" / "linux64"
                     / f"{md.coSimulation.modelIdentifier}.so"), md.guid]
    return [*args, str(steps), "0.1", *settings]


def test_host_loop_value_references_are_the_model_descriptions(native):
    text = HOST_LOOP_SOURCE.read_text()
    defined = {name: int(value) for name, value in re.findall(r"#define VR_(\w+) (\d+)u", text)}
    roles = {"PLANT": "plant", "CONTROLLER": "controller", "THRUSTER": "thruster"}
    for macro, value in defined.items():
        role_key, _, name = macro.partition("_")
        role = roles[role_key]
        if name == "OUTPUT0":
            outputs = [v for v in native[role].model_description.modelVariables if v.causality == "output"]
            assert [v.valueReference for v in outputs] == list(range(value, value + 7))
            assert [v.name for v in outputs] == list(ACTUATED_SIGNALS[:7])
        else:
            assert native[role].vr(name.lower()) == value, macro


def test_c_host_loop_without_python_equals_the_fmpy_loop(host_loop, native, loops):
    compiled, python = loops
    slew = NativeLoopSpec.ats_d_slew(noise_std=0.0).slew
    vr = native["controller"].vr("attitude_reference")
    result = subprocess.run([str(host_loop), *host_arguments(native, LOOP_STEPS, f"controller:r:{vr}={slew!r}")],
                            env={}, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0] == "# python_in_process 0"
    assert lines[1].split(",") == ["time", *ACTUATED_SIGNALS]
    data = np.loadtxt(lines[2:], delimiter=",", ndmin=2)
    assert data.shape == (LOOP_STEPS, 1 + len(ACTUATED_SIGNALS))
    rows = {name: data[:, 1 + j] for j, name in enumerate(ACTUATED_SIGNALS)}
    for reference in (compiled, python):
        errors = relative_difference(rows, reference.signals, ACTUATED_SIGNALS)
        assert max(errors.values()) < TOLERANCE, errors
        np.testing.assert_array_equal(rows["firing"], reference["firing"])
    np.testing.assert_array_equal(data[:, 0], compiled.time)


def test_c_host_loop_reports_a_refused_parameter(host_loop, native):
    vr = native["controller"].vr("dt")
    result = subprocess.run([str(host_loop), *host_arguments(native, 10, f"controller:r:{vr}=-1")], env={},
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 1
    assert "dt = -1 is out of range" in result.stderr


# -- errors ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("role, parameters, needle", [
    ("controller", {"dt": 0.0}, "dt = 0 is out of range: accepted range is (0, inf)"),
    ("controller", {"dt": -0.1}, "dt = -0.1 is out of range"),
    ("controller", {"bandwidth": -0.002}, "bandwidth = -0.002 is out of range"),
    ("controller", {"damping": -0.7}, "damping = -0.7 is out of range"),
    ("controller", {"inertia": float("nan")}, "inertia = nan is out of range"),
    ("controller", {"derivative_filter": 0.0}, "derivative_filter = 0 is out of range"),
    ("controller", {"noise_std": 1e-6}, "noise_std = 1e-06 is out of range: accepted range is [0, 0]"),
    ("controller", {"seed": -1}, "seed = -1 is out of range"),
    ("controller", {"inertia": 1e300, "bandwidth": 1e10}, "Tustin coefficients"),
    ("thruster", {"dt": 0.0}, "dt = 0 is out of range"),
    ("thruster", {"pwpf_gain": -4.5}, "pwpf_gain = -4.5 is out of range"),
    ("thruster", {"max_torque": -1.0}, "max_torque = -1 is out of range"),
    ("thruster", {"pwpf_hysteresis": 0.46}, "pwpf_hysteresis = 0.46 is out of range: accepted range is "
                                            "[0, pwpf_on_threshold] = [0, 0.45]"),
    ("thruster", {"pwpf_hysteresis": -0.1}, "pwpf_hysteresis = -0.1 is out of range"),
    ("thruster", {"rise_time": 80.0}, "rise_time = 80 s is out of range: accepted range is (0, period)"),
    ("thruster", {"min_on_time": 0.2}, "min_on_time = 0.2 s is out of range: accepted range is [0, dt]"),
    ("thruster", {"lever_arm": float("inf")}, "lever_arm = inf is out of range"),
])
def test_bad_parameters_are_fmi2_errors_naming_them(native, role, parameters, needle):
    expect_refused(native[role], parameters, needle)


def test_hysteresis_equal_to_the_on_threshold_is_accepted_as_by_the_twin(native, twins):
    for fmus in (native, twins):
        slave = instantiate(fmus["thruster"], "edge", {"pwpf_hysteresis": 0.45})
        slave.freeInstance()


@pytest.mark.parametrize("role", ["controller", "thruster"])
def test_a_step_other_than_dt_is_refused_naming_dt(native, role):
    capture = LogCapture()
    slave = instantiate(native[role], "stepped", {}, callbacks=capture.callbacks)
    try:
        slave.doStep(0.0, 0.1)
        with pytest.raises(FMICallException) as caught:
            slave.doStep(0.1, 0.2)
        assert caught.value.status == FMI_ERROR
    finally:
        slave.freeInstance()
    (message,) = [m[3] for m in capture.errors()]
    assert "communicationStepSize = 0.2 s must equal" in message and "dt = 0.1 s" in message


def test_fixed_parameters_cannot_be_set_after_initialization(native):
    fmu = native["controller"]
    capture = LogCapture()
    slave = instantiate(fmu, "fixed", {}, callbacks=capture.callbacks)
    try:
        with pytest.raises(FMICallException):
            slave.setReal([fmu.vr("dt")], [0.2])
    finally:
        slave.freeInstance()
    assert "dt is a fixed parameter" in capture.errors()[0][3]


# -- sources, GUID ----------------------------------------------------------------------------------------

@pytest.mark.parametrize("identifier", [CONTROLLER_IDENTIFIER, THRUSTER_IDENTIFIER])
def test_sources_compile_without_warnings_and_hold_no_mutable_static_data(native, identifier, tmp_path):
    role = "controller" if identifier == CONTROLLER_IDENTIFIER else "thruster"
    sources = Path(native[role].unzip_directory) / "sources"
    obj = tmp_path / f"{identifier}.o"
    result = subprocess.run([CC, *STRICT, "-c", "-fPIC", "-o", str(obj), str(sources / f"{identifier}.c")],
                            capture_output=True, text=True)
    assert result.returncode == 0 and result.stderr == "", result.stderr
    sections = subprocess.run([require_tool("size"), "-A", str(obj)], capture_output=True, text=True).stdout
    sizes = dict(re.findall(r"^(\.\S+)\s+(\d+)", sections, re.M))
    writable = {name: int(size) for name, size in sizes.items()
                if name.startswith((".data", ".bss")) and not name.startswith(".data.rel.ro") and int(size)}
    assert writable == {}, f"mutable static data: {writable}"


def test_guid_is_a_fingerprint_of_the_build(native, tmp_path):
    guids = {}
    for build, role in ((build_native_controller, "controller"), (build_native_thruster, "thruster")):
        again = read_model_description(str(build(tmp_path / role))).guid
        assert again == native[role].model_description.guid, role      # reproducible
        guids[role] = again
    assert guids["controller"] != guids["thruster"]


def test_c_host_loop_under_valgrind_leaks_nothing(host_loop, native):
    vr = native["controller"].vr("attitude_reference")
    args = [require_tool("valgrind"), "--leak-check=full", "--error-exitcode=99", str(host_loop),
            *host_arguments(native, 300, f"controller:r:{vr}=0.005")]
    result = subprocess.run(args, env={}, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "ERROR SUMMARY: 0 errors from 0 contexts" in result.stderr
    assert "All heap blocks were freed -- no leaks are possible" in result.stderr


@pytest.mark.parametrize("role, inputs", [("controller", {"attitude": 1e-3, "attitude_reference": 2e-3}),
                                          ("thruster", {"torque_command": 2e-4})])
def test_fmu_state_round_trips(native, role, inputs):
    """getFMUstate after 30 steps, 30 more, setFMUstate: the 30 steps again give the same outputs, bit for bit."""
    fmu = native[role]
    outputs = [v.name for v in fmu.model_description.modelVariables
               if v.causality == "output" and v.type == "Real"]
    slave = instantiate(fmu, "state", {})
    try:
        slave.setReal([fmu.vr(n) for n in inputs], list(inputs.values()))

        def run(start):
            rows = []
            for k in range(start, start + 30):
                rows.append(slave.getReal([fmu.vr(n) for n in outputs]))
                slave.doStep(k * 0.1, 0.1)
            return rows

        run(0)
        state = slave.getFMUstate()
        first = run(30)
        slave.setFMUstate(state)
        again = run(30)
        slave.freeFMUstate(state)
    finally:
        slave.freeInstance()
    assert first == again
    assert any(any(v != 0 for v in row) for row in first)


# -- the native loop as an SSP file -----------------------------------------------------------------------

def test_the_native_ssp_runs_in_fmpy_as_the_pythonfmu_ssp(native_dir, fmu_dir, tmp_path):
    """Consistency check: the native loop's SSP file in fmpy's SSP master against the pythonfmu loop's
    (the same Jacobi master and loop; the FMUs agree to 1e-12 step by step, see above), 1000 steps:
    measured 1.7e-15."""
    from fmpy.ssp.ssd import read_ssd

    from fmu.master import FMUS
    from fmu.ssp import binding_parameter_set, simulate, write_ssp
    steps = 1000
    native_spec, python_spec = NativeLoopSpec.ats_d_hold(), LoopSpec.ats_d_hold()
    path = write_ssp(tmp_path / "native.ssp", native_dir, native_spec, fmus=NATIVE_FMUS)
    read_ssd(str(path))                                        # the SSD 1.0 schema
    with zipfile.ZipFile(path) as archive:
        assert sorted(archive.namelist()) == ["SystemStructure.ssd"] + sorted(
            f"resources/{name}" for name in NATIVE_FMUS.values())
    bound = {p.name: p.value for p in binding_parameter_set(path).parameters}
    assert bound["plant.n_modes"] == "10" and "plant.boom_length" not in bound    # compiled in
    compiled = simulate(path, steps, native_spec.dt)
    python = simulate(write_ssp(tmp_path / "python.ssp", fmu_dir, python_spec), steps, python_spec.dt)
    difference = relative_difference(compiled.signals, python.signals)
    assert max(difference.values()) < TOLERANCE, difference
    assert np.max(np.abs(compiled.signals["attitude"])) > 0 and np.max(np.abs(compiled.signals["torque"])) > 0
    with pytest.raises(ValueError, match="must name the FMU of each of plant, controller, thruster"):
        write_ssp(tmp_path / "x.ssp", native_dir, native_spec, fmus={"plant": NATIVE_FMUS["plant"]})
    with pytest.raises(ValueError, match="flexsat_native_plant.fmu has no parameter"):
        write_ssp(tmp_path / "x.ssp", native_dir, python_spec, fmus=NATIVE_FMUS)
    assert FMUS["plant"] not in NATIVE_FMUS.values()


def _ssp_command(*args):
    return subprocess.run([sys.executable, "-m", "fmu", "ssp", *map(str, args)], cwd=REPO, capture_output=True,
                          text=True, timeout=300)


def test_ssp_command_packs_the_native_loop(native_dir, fmu_dir, tmp_path):
    """`python -m fmu ssp --native`: from built FMUs, or building them (plant of --modes modes)."""
    from fmu.ssp import binding_parameter_set
    path = tmp_path / "loop.ssp"
    run = _ssp_command("--native", "--fmus", native_dir, "--out", path, "--modes", 6)
    assert run.returncode == 0, run.stderr
    with zipfile.ZipFile(path) as archive:
        assert sorted(archive.namelist()) == ["SystemStructure.ssd"] + sorted(
            f"resources/{name}" for name in NATIVE_FMUS.values())
    assert {p.name: p.value for p in binding_parameter_set(path).parameters}["plant.n_modes"] == "6"
    run = _ssp_command("--native", "--fmus", native_dir, "--out", tmp_path / "x.ssp", "--modes", 12)
    assert run.returncode == 2 and "was built with 10 modes" in run.stderr
    assert len(run.stderr.strip().splitlines()) == 1 and not (tmp_path / "x.ssp").exists()
    run = _ssp_command("--native", "--fmus", fmu_dir, "--out", tmp_path / "x.ssp")
    assert run.returncode == 2 and "lacks flexsat_native_" in run.stderr and "build --native" in run.stderr
    # the native plant has its satellite compiled in: a folder built for another satellite is refused
    same = _ssp_command("--native", "--fmus", native_dir, "--out", tmp_path / "same.ssp",
                        "--satellite", REPO / "examples" / "ats_d.toml")
    assert same.returncode == 0, same.stderr          # the paper's satellite from its file: the same numbers
    stiffer = tmp_path / "stiffer.toml"
    stiffer.write_text((REPO / "examples" / "ats_d.toml").read_text().replace("bending_stiffness = 26.0",
                                                                             "bending_stiffness = 27.0"))
    run = _ssp_command("--native", "--fmus", native_dir, "--out", tmp_path / "x.ssp", "--satellite", stiffer)
    assert run.returncode == 2 and len(run.stderr.strip().splitlines()) == 1, run.stderr
    assert "was built for another satellite (boom_bending_stiffness = 10.74" in run.stderr     # 26 lb ft^2 in N m^2
    assert "N.m2 there, 11.157" in run.stderr                                                  # 27 lb ft^2
    assert f"--satellite {stiffer}" in run.stderr and not (tmp_path / "x.ssp").exists()
    built = tmp_path / "built.ssp"
    run = _ssp_command("--native", "--out", built, "--modes", 4, "--zeta", 0.002)
    assert run.returncode == 0, run.stderr
    with zipfile.ZipFile(built) as archive:
        archive.extract(f"resources/{NATIVE_FMUS['plant']}", tmp_path)
    description = read_model_description(str(tmp_path / "resources" / NATIVE_FMUS["plant"]))
    assert [int(v.max) for v in description.modelVariables if v.name == "n_modes"] == [4]
    bound = {p.name: p.value for p in binding_parameter_set(built).parameters}
    assert bound["plant.n_modes"] == "4" and float(bound["plant.zeta"]) == 0.002
