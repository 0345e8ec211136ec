"""The pythonfmu FMUs under hostile use: reference counting, bad arguments, fmi2Fatal, bad calls, memory.

- reference accounting (pythonfmu 0.7.0's findClass releases one reference
  to the entry module's namespace per fmi2Instantiate): the namespace's
  reference count stays the same over many instances, every reference to it
  is owned by an object the garbage collector can see, it is freed exactly
  when its module is, and the process exits with status 0 under
  PYTHONMALLOC=debug;
- the status shim refuses NULL arrays, NULL or foreign FMU states, NULL
  output pointers, short buffers and garbage serialized states with
  fmi2Error and a message naming the argument, before pythonfmu sees them;
  after an fmi2Fatal from pythonfmu every call but fmi2FreeInstance returns
  fmi2Error and fmi2FreeInstance does not crash (run in subprocesses: a
  crash fails the test instead of killing pytest);
- non-finite inputs, times and step sizes, overflowing steps, calls out of
  the FMI 2.0 sequence and bad value references give fmi2Error with a
  message naming the variable or argument and what is accepted;
- instantiate/free cycles leave the Python heap and the C heap flat.
"""

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy.fmi1 import FMICallException  # noqa: E402

from fmu.master import LogCapture, instantiate, open_fmu  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
ROLES = ("plant", "controller", "thruster")
FMI_OK, FMI_ERROR = 0, 3
#: value references of each FMU: 0 .. n-1 (plant: 7 satellite quantities, n_modes, zeta, 3 inputs,
#: 7 outputs; controller: 7 parameters, 2 inputs, 1 output; thruster: 11 parameters, 1 input, 3 outputs)
N_VARIABLES = {"plant": 19, "controller": 10, "thruster": 15}


def run_script(source, *args, debug=True, timeout=300):
    """Run `source` in a fresh interpreter (PYTHONMALLOC=debug by default); its last stdout line as JSON."""
    env = {"PATH": "/usr/bin:/bin", "HOME": str(Path.home()), "PYTHONPATH": str(REPO)}
    if debug:
        env["PYTHONMALLOC"] = "debug"
    result = subprocess.run([sys.executable, "-c", textwrap.dedent(source), *map(str, args)], cwd=REPO, env=env,
                            capture_output=True, text=True, timeout=timeout)
    assert result.returncode == 0, (result.returncode, result.stderr[-3000:])
    return json.loads(result.stdout.strip().splitlines()[-1])


# -- reference accounting (pythonfmu's findClass) ------------------------------------------------

ACCOUNTING = """
    import gc, inspect, json, sys, weakref
    from fmu.master import instantiate, open_fmu

    def held_references(target):
        # references to `target` held by objects the garbage collector sees, each counted once per
        # reference (plain loops: a closure's cell would hold `target` itself)
        held = 0
        for holder in gc.get_referrers(target):
            if not inspect.isframe(holder):
                for referent in gc.get_referents(holder):
                    held += referent is target
        return held

    class Probe:
        pass

    folder, count = sys.argv[1], int(sys.argv[2])
    report = {}
    for role in ("plant", "controller", "thruster"):
        fmu = open_fmu(f"{folder}/flexsat_{role}.fmu")
        instantiate(fmu, "first").freeInstance()
        name = next(n for n in sys.modules if n.startswith(f"flexsat_{role}__"))
        counts = [sys.getrefcount(sys.modules[name].__dict__) - 1]
        for k in range(count):
            slave = instantiate(fmu, f"i{k}")
            slave.doStep(0.0, 0.1)
            slave.freeInstance()
            if k % 10 == 9:
                counts.append(sys.getrefcount(sys.modules[name].__dict__) - 1)
        gc.collect()
        held = held_references(sys.modules[name].__dict__)
        probe = Probe()
        sys.modules[name].__dict__["_probe"] = probe
        alive = weakref.ref(probe)
        del probe
        del sys.modules[name]                  # the only owner of the module: module and namespace go
        gc.collect()
        slave = instantiate(fmu, "again")      # the entry module is imported anew
        slave.doStep(0.0, 0.1)
        slave.freeInstance()
        report[role] = {"counts": counts, "held": held, "namespace_freed": alive() is None}
        fmu.close()
    print(json.dumps(report))
"""


def test_entry_module_namespace_references_are_balanced(fmu_dir):
    report = run_script(ACCOUNTING, fmu_dir, 40)
    for role, found in report.items():
        counts = found["counts"]
        # the same after 1 and 41 instances: one reference taken per one pythonfmu releases
        assert len(counts) == 5 and len(set(counts)) == 1, (role, counts)
        # and no reference beyond the owned ones (the module's): none to be released twice at exit
        assert counts[0] == found["held"], (role, found)
        # freed with its module, not before (PYTHONMALLOC=debug would crash) nor never (leaked)
        assert found["namespace_freed"], (role, found)


EXIT = """
    import json, sys
    from fmu.master import LoopSpec, cosimulate, open_fmu
    fmus = {role: open_fmu(f"{sys.argv[1]}/flexsat_{role}.fmu") for role in ("plant", "controller", "thruster")}
    for k in range(20):
        run = cosimulate(fmus, LoopSpec.ats_d_hold(), 5)
    print(json.dumps({"steps": len(run.time)}))
"""


def test_a_process_with_many_instances_exits_cleanly_under_debug_malloc(fmu_dir):
    # 60 instantiations, then interpreter shutdown frees every module: a namespace over- or
    # under-counted is freed twice or read after being freed (exit status 139)
    assert run_script(EXIT, fmu_dir) == {"steps": 5}


# -- the status shim: arguments and fmi2Fatal (subprocesses) ----------------------------------------

SHIM = """
    import ctypes, json, sys
    from ctypes import byref, c_double, c_uint, c_void_p, create_string_buffer
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi2 import FMU2Slave, fmi2FMUstate, fmi2String
    from fmu.master import LogCapture, instantiate, open_fmu

    folder = sys.argv[1]
    plant, controller = (open_fmu(f"{folder}/flexsat_{r}.fmu") for r in ("plant", "controller"))
    capture = LogCapture()
    report = {}

    def status(name, function, *args):
        before = len(capture.messages)
        try:
            result = function(*args)
        except FMICallException as error:
            result = error.status
        report[name] = [result, " | ".join(m[3] for m in capture.messages[before:])]

    slave = instantiate(plant, "checked", callbacks=capture.callbacks)
    c = slave.component
    vr = (c_uint * 1)(plant.vr("attitude"))
    out = (c_double * 1)()
    state = slave.getFMUstate()
    status("getReal NULL vr", slave.fmi2GetReal, c, None, 1, out)
    status("getReal NULL value", slave.fmi2GetReal, c, vr, 1, None)
    status("setReal NULL value", slave.fmi2SetReal, c, vr, 1, None)
    status("getReal nvr 0", slave.fmi2GetReal, c, None, 0, None)
    status("setString NULL string", slave.fmi2SetString, c, vr, 1, (fmi2String * 1)(None))
    status("setFMUstate NULL", slave.fmi2SetFMUstate, c, None)
    status("getFMUstate NULL", slave.fmi2GetFMUstate, c, None)
    status("size NULL", slave.fmi2SerializedFMUstateSize, c, state, None)
    status("serialize short", slave.fmi2SerializeFMUstate, c, state, create_string_buffer(4), 4)
    status("serialize NULL buffer", slave.fmi2SerializeFMUstate, c, state, None, 100)
    status("freeFMUstate NULL", slave.fmi2FreeFMUstate, c, None)
    nothing = fmi2FMUstate()
    status("freeFMUstate of NULL", slave.fmi2FreeFMUstate, c, byref(nothing))
    foreign = create_string_buffer(64)
    status("setFMUstate foreign", slave.fmi2SetFMUstate, c, ctypes.cast(foreign, c_void_p))
    data = slave.serializeFMUstate(state)
    freed = fmi2FMUstate(state.value)
    slave.freeFMUstate(state)
    report["freed state pointer cleared"] = state.value is None
    status("setFMUstate freed", slave.fmi2SetFMUstate, c, freed)
    status("deserialize NULL", slave.fmi2DeSerializeFMUstate, c, None, 10, byref(fmi2FMUstate()))
    status("deserialize empty", slave.fmi2DeSerializeFMUstate, c, create_string_buffer(1), 0, byref(fmi2FMUstate()))
    garbage = b"\\x00garbage that is no state" * 3
    status("deserialize garbage", slave.fmi2DeSerializeFMUstate, c, create_string_buffer(garbage, len(garbage)),
           len(garbage), byref(fmi2FMUstate()))
    other = instantiate(controller, "other", callbacks=capture.callbacks)
    foreign_bytes = other.serializeFMUstate(other.getFMUstate())
    status("deserialize another FMU's", slave.fmi2DeSerializeFMUstate, c,
           create_string_buffer(foreign_bytes, len(foreign_bytes)), len(foreign_bytes), byref(fmi2FMUstate()))
    edited = data.replace(b'"time":', b'"time" :', 1)
    status("deserialize edited", slave.fmi2DeSerializeFMUstate, c, create_string_buffer(edited, len(edited)),
           len(edited), byref(fmi2FMUstate()))
    second = instantiate(plant, "second", callbacks=capture.callbacks)
    status("state of another instance", slave.fmi2SetFMUstate, c, second.getFMUstate())
    second.freeInstance()                      # and with it the state it handed out
    reused = slave.getFMUstate()
    previous = fmi2FMUstate(reused.value)
    status("getFMUstate reusing a state", slave.fmi2GetFMUstate, c, byref(reused))
    report["reused state replaced"] = reused.value not in (None, previous.value)
    status("setFMUstate replaced", slave.fmi2SetFMUstate, c, previous)
    status("setFMUstate replacement", slave.fmi2SetFMUstate, c, reused)
    status("getRealStatus NULL", slave.fmi2GetRealStatus, c, 2, None)
    status("setDebugLogging NULL", slave.fmi2SetDebugLogging, c, 1, 2, None)
    status("doStep NULL instance", slave.fmi2DoStep, None, 0.0, 0.1, 1)
    slave.fmi2FreeInstance(None)
    # none of those reached the slave: it steps and round trips its state as before
    status("doStep after", slave.fmi2DoStep, c, 0.0, 0.1, 1)
    restored = slave.deSerializeFMUstate(data)
    status("setFMUstate restored", slave.fmi2SetFMUstate, c, restored)
    slave.freeInstance()
    other.freeInstance()

    for kind, name in ((0, "model exchange"), (1, None)):
        probe = FMU2Slave(guid=plant.model_description.guid, unzipDirectory=plant.unzip_directory,
                          modelIdentifier="FlexsatPlant", instanceName="probe")
        before = len(capture.messages)
        resources = None if name is None else b"file:///nowhere"
        report[f"instantiate {name or 'NULL resources'}"] = [
            probe.fmi2Instantiate(b"probe", kind, plant.model_description.guid.encode(), resources,
                                  byref(capture.callbacks), 0, 0) is None,
            " | ".join(m[3] for m in capture.messages[before:])]

    # fmi2Fatal: a Python exception that reaches pythonfmu (here injected into the slave's do_step)
    broken = instantiate(plant, "broken", callbacks=capture.callbacks)
    healthy = instantiate(plant, "healthy", callbacks=capture.callbacks)
    saved = broken.getFMUstate()
    entry = next(m for n, m in sys.modules.items() if n.startswith("flexsat_plant__"))
    cls = getattr(entry, "")
    original = cls.do_step
    def do_step(self, t, h):
        if self.instance_name == "broken":
            raise RuntimeError("injected failure")
        return original(self, t, h)
    cls.do_step = do_step
    b = broken.component
    status("fatal doStep", broken.fmi2DoStep, b, 0.0, 0.1, 1)
    status("after fatal getReal", broken.fmi2GetReal, b, vr, 1, out)
    status("after fatal setFMUstate", broken.fmi2SetFMUstate, b, saved)
    status("after fatal reset", broken.fmi2Reset, b)
    status("after fatal terminate", broken.fmi2Terminate, b)
    broken.fmi2FreeInstance(b)
    status("healthy doStep", healthy.fmi2DoStep, healthy.component, 0.0, 0.1, 1)
    healthy.freeInstance()
    cls.do_step = original
    fresh = instantiate(plant, "fresh", callbacks=capture.callbacks)
    status("fresh doStep", fresh.fmi2DoStep, fresh.component, 0.0, 0.1, 1)
    fresh.freeInstance()
    print(json.dumps(report))
"""


@pytest.fixture(scope="module")
def shim_report(fmu_dir):
    return run_script(SHIM, fmu_dir)


@pytest.mark.parametrize("call, named", [
    ("getReal NULL vr", "vr[] is NULL, but nvr = 1"),
    ("getReal NULL value", "value[] is NULL, but nvr = 1"),
    ("setReal NULL value", "value[] is NULL, but nvr = 1"),
    ("setString NULL string", "value[0] is NULL"),
    ("setFMUstate NULL", "fmi2SetFMUstate: FMUstate is NULL"),
    ("getFMUstate NULL", "fmi2GetFMUstate: FMUstate (where the state is stored) must not be NULL"),
    ("size NULL", "fmi2SerializedFMUstateSize: size (where the size is stored) must not be NULL"),
    ("serialize short", "size = 4 bytes, but the serialized state has"),
    ("serialize NULL buffer", "serializedState[] must not be NULL"),
    ("freeFMUstate NULL", "fmi2FreeFMUstate: FMUstate (the address of the state to free) must not be NULL"),
    ("setFMUstate foreign", "is not an FMU state of this instance"),
    ("setFMUstate freed", "is not an FMU state of this instance"),
    ("state of another instance", "is not an FMU state of this instance"),
    ("setFMUstate replaced", "is not an FMU state of this instance"),
    ("deserialize NULL", "serializedState[] must not be NULL"),
    ("deserialize empty", "size = 0"),
    ("deserialize garbage", "are not an FMU state serialized by FlexsatPlant"),
    ("deserialize another FMU's", "are not an FMU state serialized by FlexsatPlant"),
    ("deserialize edited", "are not an FMU state serialized by FlexsatPlant"),
    ("getRealStatus NULL", "fmi2GetRealStatus: value (where the status is stored) must not be NULL"),
    ("setDebugLogging NULL", "categories[] is NULL, but nCategories = 2"),
])
def test_the_shim_refuses_bad_arguments_with_a_message(shim_report, call, named):
    status, messages = shim_report[call]
    assert status == FMI_ERROR, (call, status, messages)
    assert named in messages, (call, messages)


def test_refused_arguments_never_reach_the_slave(shim_report):
    for call in ("getReal nvr 0", "freeFMUstate of NULL", "doStep after", "setFMUstate restored",
                 "getFMUstate reusing a state", "setFMUstate replacement"):
        assert shim_report[call] == [FMI_OK, ""], call
    assert shim_report["freed state pointer cleared"]
    assert shim_report["reused state replaced"]            # FMI 2.0: *FMUstate != NULL is reused
    assert shim_report["doStep NULL instance"][0] == FMI_ERROR       # nothing to log to


def test_the_shim_refuses_what_pythonfmu_cannot_instantiate(shim_report):
    refused, message = shim_report["instantiate model exchange"]
    assert refused and "fmuType = 0: FlexsatPlant implements Co-Simulation only" in message
    refused, message = shim_report["instantiate NULL resources"]
    assert refused and "fmuResourceLocation must not be NULL" in message


def test_after_fmi2fatal_the_instance_answers_errors_and_frees_safely(shim_report):
    status, message = shim_report["fatal doStep"]
    assert status == FMI_ERROR                       # pythonfmu's fatal concerns this instance only
    assert "injected failure" in message and "pythonfmu reported fmi2Fatal" in message
    for call in ("after fatal getReal", "after fatal setFMUstate", "after fatal reset", "after fatal terminate"):
        status, message = shim_report[call]
        assert status == FMI_ERROR and "unusable since pythonfmu reported fmi2Fatal in fmi2DoStep" in message, call
    # the process survived fmi2FreeInstance of the broken instance (the script ran to its end),
    # and the other instances were not affected
    assert shim_report["healthy doStep"] == [FMI_OK, ""]
    assert shim_report["fresh doStep"] == [FMI_OK, ""]


# -- non-finite values, steps and calls out of order (in process: errors, not crashes) -----------------

def _expect_error(call, *args, capture):
    before = len(capture.messages)
    with pytest.raises(FMICallException) as caught:
        call(*args)
    assert caught.value.status == FMI_ERROR
    messages = [m[3] for m in capture.messages[before:] if m[1] >= FMI_ERROR]
    assert messages
    return messages[-1]


@pytest.mark.parametrize("role, name", [("plant", "torque"), ("plant", "thruster"), ("controller", "attitude"),
                                        ("controller", "attitude_reference"), ("thruster", "torque_command")])
@pytest.mark.parametrize("value", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_inputs_are_refused(loaded, role, name, value):
    fmu = loaded[role]
    capture = LogCapture()
    slave = instantiate(fmu, "nan", callbacks=capture.callbacks)
    try:
        message = _expect_error(slave.setReal, [fmu.vr(name)], [value], capture=capture)
        assert f"fmi2SetReal: {name} = {value!r}" in message and "not a finite number" in message
    finally:
        slave.freeInstance()


STEP_CASES = [
    (float("nan"), 0.1, "currentCommunicationPoint = nan s"),
    (float("inf"), 0.1, "currentCommunicationPoint = inf s"),
    (0.0, float("nan"), "communicationStepSize = nan s"),
    (0.0, float("inf"), "communicationStepSize = inf s"),
    (0.0, 0.0, "communicationStepSize = 0.0 s"),
    (0.0, -0.1, "communicationStepSize = -0.1 s"),
    (1.7e308, 1.7e308, "overflows"),
]


@pytest.mark.parametrize("role", ["plant", "controller", "thruster"])
@pytest.mark.parametrize("t, h, named", STEP_CASES)
def test_non_finite_or_non_positive_steps_are_refused(loaded, role, t, h, named):
    fmu = loaded[role]
    capture = LogCapture()
    slave = instantiate(fmu, "steps", callbacks=capture.callbacks)
    try:
        message = _expect_error(slave.doStep, t, h, capture=capture)
        assert named in message, message
        if named != "overflows":
            assert "accepted range is" in message
    finally:
        slave.freeInstance()


def test_a_step_whose_discretization_overflows_is_refused_and_not_taken(loaded):
    fmu = loaded["plant"]
    capture = LogCapture()
    slave = instantiate(fmu, "huge", callbacks=capture.callbacks)
    outputs = [fmu.vr(n) for n in ("attitude", "rate", "root_moment_1")]
    try:
        slave.setReal([fmu.vr("torque")], [1e-3])
        slave.doStep(0.0, 10.0)
        before = slave.getReal(outputs)
        message = _expect_error(slave.doStep, 10.0, 1e200, capture=capture)
        assert "communicationStepSize = 1e+200 s is too large" in message and "overflows" in message
        # h^2 of the rigid-body terms overflows beyond sqrt(DBL_MAX) = 1.34e154 s (|b| < 2 here)
        assert "accepted range is (0, about 1.34e+154) s" in message
        after = slave.getReal(outputs)                # readable in the error state, unchanged, finite
        assert after == before and np.all(np.isfinite(after))
    finally:
        slave.freeInstance()


def test_huge_finite_inputs_that_overflow_the_state_are_refused(loaded):
    fmu = loaded["plant"]
    capture = LogCapture()
    slave = instantiate(fmu, "huge-input", callbacks=capture.callbacks)
    try:
        slave.setReal([fmu.vr("torque")], [1.7e308])
        message = _expect_error(slave.doStep, 0.0, 1e6, capture=capture)
        assert "the state overflows" in message and "torque = 1.7e+308" in message
    finally:
        slave.freeInstance()
    controller = loaded["controller"]
    slave = instantiate(controller, "huge-attitude", callbacks=capture.callbacks)
    try:
        slave.setReal([controller.vr("attitude")], [1.7e308])
        message = _expect_error(slave.getReal, [controller.vr("torque")], capture=capture)
        assert "fmi2GetReal: torque = " in message and "is not finite" in message        # never OK with inf/NaN
    finally:
        slave.freeInstance()


def _fresh(fmu, capture, name="sequence"):
    from fmpy.fmi2 import FMU2Slave
    md = fmu.model_description
    slave = FMU2Slave(guid=md.guid, unzipDirectory=fmu.unzip_directory,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    slave.instantiate(callbacks=capture.callbacks)
    return slave


@pytest.mark.parametrize("role", ROLES)
def test_calls_out_of_order_are_errors_with_a_message(loaded, role):
    fmu = loaded[role]
    capture = LogCapture()
    cases = [
        (lambda s: s.exitInitializationMode(), "fmi2ExitInitializationMode is not allowed when the instance is "
                                               "instantiated", "call fmi2EnterInitializationMode first"),
        (lambda s: s.doStep(0.0, 0.1), "fmi2DoStep is not allowed when the instance is instantiated",
         "fmi2ExitInitializationMode first"),
        (lambda s: s.terminate(), "fmi2Terminate is not allowed when the instance is instantiated", ""),
        (lambda s: (s.enterInitializationMode(), s.enterInitializationMode()),
         "fmi2EnterInitializationMode is not allowed when the instance is initialization mode", ""),
        (lambda s: (s.enterInitializationMode(), s.exitInitializationMode(), s.setupExperiment(startTime=0.0)),
         "fmi2SetupExperiment is not allowed when the instance is step mode", "before fmi2EnterInitializationMode"),
        (lambda s: (s.setupExperiment(startTime=float("nan"))), "fmi2SetupExperiment: startTime = nan s", ""),
        (lambda s: (s.setupExperiment(startTime=5.0, stopTime=1.0)),
         "fmi2SetupExperiment: stopTime = 1.0 s is out of range: accepted range is [5, inf) s", ""),
        (lambda s: (s.setupExperiment(tolerance=-1.0)), "fmi2SetupExperiment: tolerance = -1.0", ""),
    ]
    for action, message, hint in cases:
        slave = _fresh(fmu, capture)
        try:
            before = len(capture.messages)
            with pytest.raises(FMICallException) as caught:
                action(slave)
            assert caught.value.status == FMI_ERROR
            text = capture.messages[-1][3]
            assert len(capture.messages) > before and message in text and hint in text, (message, text)
            # the instance is in its error state: further calls are refused with the first error named
            with pytest.raises(FMICallException):
                slave.doStep(0.0, 0.1)
            assert "the instance is in its error state after" in capture.messages[-1][3]
        finally:
            slave.freeInstance()


def test_a_terminated_instance_takes_no_inputs(loaded):
    fmu = loaded["plant"]
    capture = LogCapture()
    slave = instantiate(fmu, "terminated", callbacks=capture.callbacks)
    try:
        slave.doStep(0.0, 0.1)
        slave.terminate()
        message = _expect_error(slave.setReal, [fmu.vr("torque")], [1.0], capture=capture)
        assert "torque cannot be set after fmi2Terminate" in message
    finally:
        slave.freeInstance()


@pytest.mark.parametrize("role", ROLES)
def test_bad_value_references_are_named_with_the_valid_range(loaded, role):
    fmu = loaded[role]
    capture = LogCapture()
    last = N_VARIABLES[role] - 1
    model = fmu.model_description.coSimulation.modelIdentifier
    output = next(v for v in fmu.model_description.modelVariables if v.causality == "output")
    integer = next((v for v in fmu.model_description.modelVariables if v.type == "Integer"), None)
    cases = [
        (lambda s: s.getReal([9999]), f"fmi2GetReal: vr[0] = 9999 is not a value reference of {model}: "
                                      f"its value references are 0 .. {last}"),
        (lambda s: s.setReal([0, 4294967295], [1.0, 2.0]), "fmi2SetReal: vr[1] = 4294967295 is not a value "
                                                           f"reference of {model}: its value references are 0 .. {last}"),
        (lambda s: s.setReal([output.valueReference], [1.0]),
         f"vr[0] = {output.valueReference} is {output.name}, an output: it is computed by the FMU and cannot be set"),
        (lambda s: s.getBoolean([0]), f"fmi2GetBoolean: vr[0] = 0 is {fmu.model_description.modelVariables[0].name}"),
        (lambda s: s.setString([0], ["x"]), f"{model} has no String variables"),
    ]
    if integer is not None:
        cases.append((lambda s: s.setReal([integer.valueReference], [3.0]),
                      f"vr[0] = {integer.valueReference} is {integer.name}, an Integer variable: use fmi2SetInteger"))
    for action, message in cases:
        slave = instantiate(fmu, "vr", callbacks=capture.callbacks)
        try:
            with pytest.raises(FMICallException) as caught:
                action(slave)
            assert caught.value.status == FMI_ERROR
            assert message in capture.messages[-1][3], (message, capture.messages[-1][3])
        finally:
            slave.freeInstance()


def test_a_refused_set_call_takes_none_of_its_values(loaded):
    fmu = loaded["plant"]
    capture = LogCapture()
    slave = instantiate(fmu, "atomic", callbacks=capture.callbacks)
    try:
        state = slave.getFMUstate()
        before = slave.serializeFMUstate(state)
        with pytest.raises(FMICallException):
            slave.setReal([fmu.vr("torque"), fmu.vr("force")], [1.0, float("nan")])
        slave.setFMUstate(state)                      # out of the error state, back to the saved one
        assert slave.serializeFMUstate(slave.getFMUstate()) == before
        slave.doStep(0.0, 0.1)
        assert slave.getReal([fmu.vr("attitude")]) == [0.0]      # torque 1.0 was not taken
    finally:
        slave.freeInstance()


# -- memory ---------------------------------------------------------------------------------------

MEMORY = """
    import ctypes, gc, json, sys
    from fmpy.fmi2 import FMU2Slave
    from fmu.master import open_fmu

    folder, cycles, full_cycles = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    libc = ctypes.CDLL("libc.so.6")
    class MallInfo2(ctypes.Structure):
        _fields_ = [(n, ctypes.c_size_t) for n in ("arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks",
                                                   "fsmblks", "uordblks", "fordblks", "keepcost")]
    libc.mallinfo2.restype = MallInfo2

    def measure(cycle, count, warm_up):
        for k in range(warm_up):
            cycle()
        gc.collect()
        blocks, heap = sys.getallocatedblocks(), libc.mallinfo2().uordblks
        for k in range(count):
            cycle()
        gc.collect()
        return {"blocks": (sys.getallocatedblocks() - blocks) / count,
                "bytes": (libc.mallinfo2().uordblks - heap) / count}

    report = {}
    for role in ("plant", "controller", "thruster"):
        fmu = open_fmu(f"{folder}/flexsat_{role}.fmu")
        md = fmu.model_description
        # one library load for all cycles: fmpy's own per-load allocations are not counted
        slave = FMU2Slave(guid=md.guid, unzipDirectory=fmu.unzip_directory,
                          modelIdentifier=md.coSimulation.modelIdentifier, instanceName=role)
        outputs = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Real"]

        def instance_cycle():
            slave.instantiate()
            slave.setupExperiment(startTime=0.0)
            slave.getReal(outputs)
            slave.fmi2FreeInstance(slave.component)

        def full_cycle():
            slave.instantiate()
            slave.setupExperiment(startTime=0.0)
            slave.enterInitializationMode()
            slave.exitInitializationMode()
            slave.doStep(0.0, 0.1)
            slave.getReal(outputs)
            state = slave.getFMUstate()
            slave.setFMUstate(slave.deSerializeFMUstate(slave.serializeFMUstate(state)))
            slave.terminate()
            slave.fmi2FreeInstance(slave.component)     # frees both states too

        report[role] = {"instance": measure(instance_cycle, cycles, 1000)}
        if role == "plant":
            report[role]["full"] = measure(full_cycle, full_cycles, full_cycles)
        slave.freeLibrary()
        fmu.close()
    print(json.dumps(report))
"""


@pytest.mark.slow
def test_instantiate_free_cycles_leave_the_heaps_flat(fmu_dir):
    report = run_script(MEMORY, fmu_dir, 2000, 400, debug=False)
    print(json.dumps(report, indent=1))
    for role, found in report.items():
        # Before the fix pythonfmu's findClass and constructor leaked 12.3 Python objects (about 860
        # bytes) per fmi2Instantiate; measured after (1000 cycles' warm-up): -0.06 .. 0.01 objects per cycle.
        # One object per cycle leaked would give 1.0: the bound 0.25 catches any per-cycle leak.
        assert found["instance"]["blocks"] < 0.25, (role, found)
        # The C heap (pythonfmu's C++ objects, the shim): measured 0.0-0.6 bytes per cycle after warm-up;
        # the smallest glibc chunk is 32 bytes, so a C object leaked every cycle gives >= 32.
        assert found["instance"]["bytes"] < 16, (role, found)
    full = report["plant"]["full"]
    # A whole life (initialization, a step, FMU states through the shim's checks): after 400 cycles'
    # warm-up measured 0.0-0.2 objects and 0-50 bytes of C heap per cycle, still falling (the plant's
    # mode computation settles its caches: the same without any FMU; after 1100 cycles -0.09 .. 0.004
    # objects and 0-4.5 bytes).  One object leaked per cycle gives >= 1, the C++ objects of one leaked
    # pythonfmu instance some 400 bytes.
    assert full["blocks"] < 0.5 and full["bytes"] < 200, full
