"""A fixed-step co-simulation master for the three flexsat FMUs, and the python-control run of the same loop.

The closed loop: the thruster FMU's disturbance drives the plant FMU at the
root of boom 1, the plant's attitude goes to the controller FMU, whose
torque acts on the body.  `cosimulate` couples the FMUs through
`fmpy.fmi2.FMU2Slave` in Gauss-Seidel order; one macro step k at
t_k = t_0 + k dt:

1. read the thruster's output at t_k (a function of time),
2. read the plant's outputs y_k = C x_k (no feed-through),
3. set the controller's attitude, read its torque (direct feed-through:
   computed from its state and this attitude, in the same step),
4. set the plant's inputs torque_k, thruster_k (force 0),
5. record, then ``doStep(t_k, dt)`` on all three.

So no connection adds a step of delay, and the loop equals the discrete
closed loop x_{k+1} = Ad x_k + Bd u_k, torque_k = -K(z) attitude_k.
`python_control_loop` computes that closed loop with python-control
(`statespace.discretize` + the Tustin controller, `control.interconnect`,
`control.forced_response`) for the same `LoopSpec`.

Both return a `controllers.closed_loop.SimulationResult` whose fields are
`SIGNALS` (SI units: rad, rad/s, m, N m, N).
"""

__all__ = ["LoopSpec", "SIGNALS", "open_fmu", "instantiate", "cosimulate", "python_control_loop",
           "relative_difference", "plant_state", "LogCapture", "FMUS"]

import ctypes
import shutil
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from controllers.closed_loop import SimulationResult

#: FMU roles -> file names written by ``python -m fmu build``
FMUS = {"plant": "flexsat_plant.fmu", "controller": "flexsat_controller.fmu", "thruster": "flexsat_thruster.fmu"}
PLANT_OUTPUTS = ("attitude", "rate", "translation", "tip_deflection_1", "tip_deflection_2",
                 "root_moment_1", "root_moment_2")
#: recorded signals, in order: plant outputs, the controller's torque, the thruster's force
SIGNALS = PLANT_OUTPUTS + ("torque", "thruster")


@dataclass(frozen=True)
class LoopSpec:
    """The closed loop: satellite (SI), modes, damping, PD design, sample time, disturbance.

    Attributes
    ----------
    satellite : statespace.Satellite
        In SI units (the FMU's parameters are SI).
    n_modes : int
    zeta : float
    bandwidth : float
        PD closed-loop bandwidth (rad/s), designed for the rigid total inertia.
    damping, derivative_filter : float
    dt : float
        Macro step = controller sample time (s).
    peak : float
        Disturbance peak (N).
    rise_time, period : float
        Disturbance timing (s).
    inertia : float, optional
        Inertia the PD gains are designed for (kg m^2); default the
        satellite's total (rigid) inertia.
    """

    satellite: object
    n_modes: int = 10
    zeta: float = 1e-3
    bandwidth: float = 0.002
    damping: float = 0.7
    derivative_filter: float = 10.0
    dt: float = 0.1
    peak: float = None
    rise_time: float = None
    period: float = None
    inertia: float = None

    @classmethod
    def ats_d_hold(cls, **changes):
        """ATS-D holding attitude against its microthruster (1 micropound at the first antisymmetric period)."""
        from statespace import Satellite, natural_modes
        from statespace.units import US
        sat = Satellite.ats_d().to_si()
        period = float(natural_modes(sat, 2).period_s[1])
        spec = cls(satellite=sat, peak=1e-6 * US.n_per_force, rise_time=period / 3, period=period)
        return replace(spec, **changes)

    def __post_init__(self):
        if self.satellite.units != "SI":
            raise ValueError(f"the loop's satellite must be in SI units (the FMU parameters are SI), "
                             f"got {self.satellite.units}: use Satellite.to_si()")
        if self.inertia is None:
            object.__setattr__(self, "inertia", self.satellite.total_inertia)

    def plant_parameters(self):
        """FMU parameter values of the plant."""
        sat = self.satellite
        names = ("body_mass", "body_inertia", "body_radius", "boom_length", "boom_mass_per_length",
                 "boom_bending_stiffness", "tip_mass")
        return {**{n: getattr(sat, n) for n in names}, "n_modes": self.n_modes, "zeta": self.zeta}

    def controller_parameters(self):
        """FMU parameter values of the controller."""
        return {"inertia": self.inertia, "bandwidth": self.bandwidth, "damping": self.damping,
                "derivative_filter": self.derivative_filter, "dt": self.dt}

    def thruster_parameters(self):
        """FMU parameter values of the thruster."""
        return {"peak": self.peak, "rise_time": self.rise_time, "period": self.period}

    def parameters(self):
        """role -> FMU parameter values."""
        return {"plant": self.plant_parameters(), "controller": self.controller_parameters(),
                "thruster": self.thruster_parameters()}


@dataclass
class LoadedFmu:
    """An FMU extracted once: its model description and the valueReference of every variable."""

    path: Path
    model_description: object
    unzip_directory: str
    variables: dict = field(default_factory=dict)

    def vr(self, name):
        """valueReference of variable `name`."""
        try:
            return self.variables[name].valueReference
        except KeyError:
            raise ValueError(f"{self.path.name} has no variable {name!r}; it has "
                             f"{sorted(self.variables)}") from None

    def close(self):
        """Delete the extraction folder (free every instance first)."""
        shutil.rmtree(self.unzip_directory, ignore_errors=True)


def open_fmu(path):
    """Extract the FMU at `path` and read its model description."""
    from fmpy import extract, read_model_description
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"FMU not found: {path} (build the FMUs with `python -m fmu build --out DIR`)")
    md = read_model_description(str(path))
    if md.coSimulation is None:
        raise ValueError(f"{path.name} is not a co-simulation FMU")
    return LoadedFmu(path, md, extract(str(path)), {v.name: v for v in md.modelVariables})


def instantiate(fmu, instance_name, parameters=None, start_time=0.0, callbacks=None, logging_on=False):
    """A new initialized instance of `fmu` (a `LoadedFmu`): parameters set, initialization done.

    Parameters
    ----------
    fmu : LoadedFmu
    instance_name : str
    parameters : dict, optional
        Variable name -> value (Real or Integer, as declared).
    start_time : float
        s.
    callbacks : fmpy.fmi2.fmi2CallbackFunctions, optional
        Default: fmpy's (prints log messages).
    logging_on : bool

    Returns
    -------
    fmpy.fmi2.FMU2Slave
        In step mode.  Raises `fmpy.fmi1.FMICallException` (after freeing the
        instance) if a call fails, e.g. fmi2Error for a bad parameter.
    """
    from fmpy.fmi2 import FMU2Slave
    md = fmu.model_description
    slave = FMU2Slave(guid=md.guid, unzipDirectory=fmu.unzip_directory,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=instance_name)
    slave.instantiate(callbacks=callbacks, loggingOn=logging_on)
    try:
        slave.setupExperiment(startTime=start_time)
        for name, value in (parameters or {}).items():
            variable = fmu.variables.get(name)
            if variable is None or variable.causality != "parameter":
                raise ValueError(f"{fmu.path.name} has no parameter {name!r}")
            if variable.type == "Integer":
                slave.setInteger([variable.valueReference], [int(value)])
            else:
                slave.setReal([variable.valueReference], [float(value)])
        slave.enterInitializationMode()
        slave.exitInitializationMode()
    except BaseException:
        slave.freeInstance()
        raise
    return slave


class LogCapture:
    """FMI 2.0 callbacks that collect the FMUs' log messages.

    Pass ``capture.callbacks`` to `instantiate` (with ``logging_on=True`` to
    also receive messages below fmi2Error).  ``capture.messages`` is a list
    of ``(instance_name, status, category, message)``, status an int
    (0 OK .. 4 fatal).  Keep the capture alive as long as an instance using
    it exists.

    The message is taken as plain text with ``%%`` read as ``%`` (what the
    flexsat FMUs send): the variadic arguments of a C format string cannot
    reach a ctypes callback.  fmpy's ``addLoggerProxy``, which formats them,
    is not used: it keeps one process-wide logger, so it would redirect the
    messages of every other FMU using fmpy's default callbacks here, and
    crash them once this capture is gone.
    """

    def __init__(self, echo=False):
        from fmpy import calloc, free
        from fmpy.fmi2 import (fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                               fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
        self.echo = echo
        self.messages = []
        self._keep = (fmi2CallbackLoggerTYPE(self._log), fmi2CallbackAllocateMemoryTYPE(calloc),
                      fmi2CallbackFreeMemoryTYPE(free))
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger, self.callbacks.allocateMemory, self.callbacks.freeMemory = self._keep

    def _log(self, environment, instance_name, status, category, message):
        text = message.decode("utf-8", "replace").replace("%%", "%") if message else ""
        entry = (instance_name.decode("utf-8", "replace") if instance_name else "", int(status),
                 category.decode("utf-8", "replace") if category else "", text)
        self.messages.append(entry)
        if self.echo:
            print(f"[{entry[1]}] {entry[0]}: {text}")

    def errors(self):
        """The messages of status fmi2Error or worse."""
        return [m for m in self.messages if m[1] >= 3]


def _reals(n):
    return (ctypes.c_double * n)()


def _vrs(fmu, names):
    return (ctypes.c_uint * len(names))(*(fmu.vr(n) for n in names))


def cosimulate(fmus, spec, steps, start_time=0.0, progress=None):
    """Run the closed loop of `spec` for `steps` macro steps on the three FMUs (Gauss-Seidel).

    Parameters
    ----------
    fmus : dict
        role (``"plant"``, ``"controller"``, ``"thruster"``) -> `LoadedFmu`, or
        a folder holding the files of `FMUS`.
    spec : LoopSpec
    steps : int
    start_time : float
        t_0 (s).
    progress : bool, optional
        tqdm progress bar; default on for runs over 20,000 steps.

    Returns
    -------
    controllers.closed_loop.SimulationResult
        ``time`` t_k and the `SIGNALS` at t_k (before the step from t_k).
    """
    steps = int(steps)
    if steps < 1:
        raise ValueError(f"steps must be >= 1, got {steps}")
    owned = False
    if not isinstance(fmus, dict):
        folder = Path(fmus)
        fmus = {role: open_fmu(folder / name) for role, name in FMUS.items()}
        owned = True
    instances = {}
    try:
        parameters = spec.parameters()
        for role in ("thruster", "plant", "controller"):
            instances[role] = instantiate(fmus[role], role, parameters[role], start_time)
        return _run(fmus, instances, spec.dt, steps, start_time, progress)
    finally:
        for slave in instances.values():
            try:
                slave.terminate()
            except Exception:       # noqa: BLE001 -- free it anyway; the first error is the one raised
                pass
            slave.freeInstance()
        if owned:
            for fmu in fmus.values():
                fmu.close()


def _run(fmus, instances, dt, steps, start_time, progress):
    plant, controller, thruster = instances["plant"], instances["controller"], instances["thruster"]
    pc, cc, tc = plant.component, controller.component, thruster.component
    plant_out = _vrs(fmus["plant"], PLANT_OUTPUTS)
    plant_in = _vrs(fmus["plant"], ("torque", "thruster"))
    attitude_in = _vrs(fmus["controller"], ("attitude",))
    torque_out = _vrs(fmus["controller"], ("torque",))
    thrust_out = _vrs(fmus["thruster"], ("thruster",))
    y, u, e, tq, f = _reals(len(PLANT_OUTPUTS)), _reals(2), _reals(1), _reals(1), _reals(1)
    n_out = len(PLANT_OUTPUTS)
    data = np.empty((steps, len(SIGNALS)))
    iterator = range(steps)
    if progress or (progress is None and steps > 20_000):
        from tqdm import tqdm
        iterator = tqdm(iterator, desc="co-simulation", unit="step", mininterval=0.5)
    get_t, get_p, get_c = thruster.fmi2GetReal, plant.fmi2GetReal, controller.fmi2GetReal
    set_c, set_p = controller.fmi2SetReal, plant.fmi2SetReal
    step_t, step_p, step_c = thruster.fmi2DoStep, plant.fmi2DoStep, controller.fmi2DoStep
    for k in iterator:
        t = start_time + k * dt
        get_t(tc, thrust_out, 1, f)
        get_p(pc, plant_out, n_out, y)
        e[0] = y[0]
        set_c(cc, attitude_in, 1, e)
        get_c(cc, torque_out, 1, tq)
        u[0], u[1] = tq[0], f[0]
        set_p(pc, plant_in, 2, u)
        row = data[k]
        row[:n_out] = y
        row[n_out] = tq[0]
        row[n_out + 1] = f[0]
        step_t(tc, t, dt, 1)
        step_p(pc, t, dt, 1)
        step_c(cc, t, dt, 1)
    return _result(start_time + np.arange(steps) * dt, data)


def _result(time, data):
    record = np.empty(len(time), dtype=[(n, float) for n in SIGNALS])
    for j, name in enumerate(SIGNALS):
        record[name] = data[:, j]
    return SimulationResult(time, record)


def python_control_loop(spec, steps, start_time=0.0):
    """The closed loop of `spec` with python-control: exact discretization, Tustin PD, forced response.

    Returns
    -------
    controllers.closed_loop.SimulationResult
        The `SIGNALS` at t_k = t_0 + k dt, k = 0 .. steps - 1.
    """
    import control

    from controllers.attitude import discrete_controller, pd_controller
    from controllers.thrusters import TriangularIntensity
    from statespace import discretize, plant

    g = discretize(plant(spec.satellite, modes=spec.n_modes, zeta=spec.zeta), spec.dt)
    k = discrete_controller(pd_controller(spec.inertia, spec.bandwidth, spec.damping,
                                          derivative_filter=spec.derivative_filter), spec.dt)
    feedback = control.ss(k.A, k.B, -k.C, -k.D, spec.dt, inputs=["attitude"], outputs=["torque"],
                          name="controller")
    closed = control.interconnect([g, feedback], inplist=["thruster", "force"], outlist=list(SIGNALS[:-1]),
                                  name="closed_loop")
    time = start_time + np.arange(int(steps)) * spec.dt
    thrust = TriangularIntensity(spec.peak, spec.rise_time, spec.period).value(time)
    response = control.forced_response(closed, T=time - start_time, U=np.vstack([thrust, np.zeros_like(thrust)]))
    data = np.column_stack([np.asarray(response.outputs).reshape(len(SIGNALS) - 1, -1).T, thrust])
    return _result(time, data)


def relative_difference(a, b, names=SIGNALS):
    """name -> max |a - b| / max |b| over the run (0 if b is identically 0)."""
    out = {}
    for name in names:
        scale = float(np.max(np.abs(b[name])))
        diff = float(np.max(np.abs(a[name] - b[name])))
        out[name] = diff / scale if scale > 0 else diff
    return out


def plant_state(slave):
    """The plant FMU's modal state x, its time and phase, decoded from a serialized FMU state.

    The state is the FMU's own (``fmi2GetFMUstate`` + ``fmi2SerializeFMUstate``):
    JSON with ``x`` (modal coordinates and rates, states of `statespace.plant`),
    ``time`` (s), ``values`` (parameters and inputs), ``phase``.
    """
    import json
    state = slave.getFMUstate()
    try:
        data = json.loads(slave.serializeFMUstate(state).decode("utf-8"))
    finally:
        slave.freeFMUstate(state)
    data["x"] = None if data["x"] is None else np.array(data["x"])
    return data
