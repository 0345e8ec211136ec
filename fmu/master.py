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

The actuated loop (a `LoopSpec` with ``max_torque``, e.g.
`LoopSpec.ats_d_slew`): the controller FMU (with its attitude sensor and the
slew as ``attitude_reference``) commands the thruster FMU's actuator chain
(saturation, PWPF modulator, on-off thruster pair), whose torque acts on
the body.  One macro step of `cosimulate` is then: thruster disturbance
out; plant outputs; controller attitude in, torque (the torque command)
out; thruster torque_command in, torque and firing out (direct
feed-through); plant inputs; record; ``doStep`` on all three.  The fields
are `ACTUATED_SIGNALS`.  `closed_loop_reference` runs the same loop with
the project's simulator (`controllers.closed_loop.ClosedLoop`, the blocks
of ``scenarios/closed_loop.py``).

The three-axis loop of a general satellite (a `ThreeAxisLoopSpec`, the FMUs
built with ``python -m fmu build --satellite F.toml``): the plant FMU's
``attitude_x/_y/_z`` drive the three-axis controller FMU (its
``attitude_reference_x/_y/_z`` are the commanded rotation), whose
``torque_command_x/_y/_z`` drive the thruster FMU (thruster selection, PWPF
modulator and on-off thruster per thruster), whose one force per thruster
drives the plant input of the thruster's name.  `cosimulate` finds these
connections by variable name (`connections`: every input of an FMU that is
an output of exactly one other FMU), and steps the FMUs in Gauss-Seidel
order plant, controller, thruster: one macro step reads the plant's
outputs (no feed-through), sets and reads the controller, then the
thruster (direct feed-through, so no step of delay), then sets the plant's
inputs, records every output of the three, and calls ``doStep`` on all
three.  The fields are `ThreeAxisLoopSpec.signals`.  `closed_loop_reference`
runs that loop with `ClosedLoop` and the blocks of ``scenarios/three_axis.py``
(`controllers.three_axis.ThreeAxisController`, `thruster_chain`): both
discretize the same way, so the two agree to round-off.
"""

__all__ = ["LoopSpec", "ThreeAxisLoopSpec", "SIGNALS", "ACTUATED_SIGNALS", "closed_loop_reference", "open_fmu",
           "instantiate", "cosimulate", "connections", "python_control_loop", "relative_difference", "plant_state",
           "LogCapture", "FMUS"]

import ctypes
import shutil
import zipfile
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from controllers.closed_loop import SimulationResult
from statespace.limits import MAX_SIMULATION_STEPS
from statespace.validation import count_at_least

#: FMU roles -> file names written by ``python -m fmu build``
FMUS = {"plant": "flexsat_plant.fmu", "controller": "flexsat_controller.fmu", "thruster": "flexsat_thruster.fmu"}
PLANT_OUTPUTS = ("attitude", "rate", "translation", "tip_deflection_1", "tip_deflection_2",
                 "root_moment_1", "root_moment_2")
#: recorded signals, in order: plant outputs, the controller's torque, the thruster's force
SIGNALS = PLANT_OUTPUTS + ("torque", "thruster")
#: recorded signals of the actuated loop: plant outputs, the controller's torque (the command), the
#: thrusters' mean torque and firing, the disturbance force
ACTUATED_SIGNALS = PLANT_OUTPUTS + ("torque_command", "torque", "firing", "thruster")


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
    max_torque : float, optional
        Torque of the control thruster pair (N m).  None (default): the
        linear loop, the controller's torque acts on the body directly;
        otherwise the actuated loop through the thruster FMU's PWPF
        modulator and on-off thrusters.
    pwpf_gain, pwpf_time_constant, pwpf_on_threshold, pwpf_hysteresis : float
        PWPF modulator (actuated loop).
    min_on_time : float
        Minimum on-time of a firing (s; actuated loop).
    lever_arm : float, optional
        Lever arm of the thruster pair (m); default the body diameter.
    noise_std : float
        Attitude sensor noise (rad); seed: its generator's seed.
    slew : float
        Attitude reference (rad), constant from t_0.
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
    max_torque: float = None
    pwpf_gain: float = 4.5
    pwpf_time_constant: float = 1.0
    pwpf_on_threshold: float = 0.45
    pwpf_hysteresis: float = 0.36
    min_on_time: float = 0.05
    lever_arm: float = None
    noise_std: float = 0.0
    seed: int = 1
    slew: float = 0.0

    @classmethod
    def ats_d_hold(cls, **changes):
        """ATS-D holding attitude against its microthruster (1 micropound at the first antisymmetric period)."""
        from statespace import Satellite
        return cls.paper_hold(Satellite.ats_d(), **changes)

    @classmethod
    def ats_d_slew(cls, **changes):
        """The actuated ATS-D loop of ``scenarios/closed_loop.py`` in SI: slew 5e-3 rad, thrusters 1e-4 ft lb.

        PWPF 4.5 / 1 s / 0.45 / 0.36, minimum on-time 0.05 s, lever arm the
        body diameter, attitude sensor noise 1e-6 rad (seed 1), disturbance
        1 micropound as in `ats_d_hold`.
        """
        from statespace import Satellite
        return cls.paper_slew(Satellite.ats_d(), **changes)

    @classmethod
    def paper_hold(cls, satellite, **changes):
        """`ats_d_hold` for any satellite of the paper's schema (converted to SI).

        The microthruster disturbance is 1 micropound at the period of the
        satellite's second flexible mode (ATS-D's first antisymmetric one),
        rising over a third of it; the PD is designed for its total inertia.
        """
        from statespace import natural_modes
        from statespace.units import US
        sat = satellite.to_si()
        period = float(natural_modes(sat, 2).period_s[1])
        spec = cls(satellite=sat, peak=1e-6 * US.n_per_force, rise_time=period / 3, period=period)
        return replace(spec, **changes)

    @classmethod
    def paper_slew(cls, satellite, **changes):
        """`ats_d_slew` for any satellite of the paper's schema: `paper_hold` with ATS-D's actuators.

        Lever arm the satellite's body diameter.
        """
        from statespace.units import US
        spec = cls.paper_hold(satellite, max_torque=1e-4 * US.n_per_force * US.m_per_length, slew=5e-3,
                              noise_std=1e-6)
        return replace(spec, **changes)

    @property
    def actuated(self):
        """True for the loop through the PWPF modulator and on-off thrusters."""
        return self.max_torque is not None

    @property
    def signals(self):
        """The recorded signals of this loop."""
        return ACTUATED_SIGNALS if self.actuated else SIGNALS

    def __post_init__(self):
        if self.satellite.units != "SI":
            raise ValueError(f"the loop's satellite must be in SI units (the FMU parameters are SI), "
                             f"got {self.satellite.units}: use Satellite.to_si()")
        if self.inertia is None:
            object.__setattr__(self, "inertia", self.satellite.total_inertia)
        if self.lever_arm is None:
            object.__setattr__(self, "lever_arm", 2 * max(self.satellite.body_radius, 1e-9))

    def plant_parameters(self):
        """FMU parameter values of the plant."""
        sat = self.satellite
        names = ("body_mass", "body_inertia", "body_radius", "boom_length", "boom_mass_per_length",
                 "boom_bending_stiffness", "tip_mass")
        return {**{n: getattr(sat, n) for n in names}, "n_modes": self.n_modes, "zeta": self.zeta}

    def controller_parameters(self):
        """FMU parameter values of the controller."""
        return {"inertia": self.inertia, "bandwidth": self.bandwidth, "damping": self.damping,
                "derivative_filter": self.derivative_filter, "dt": self.dt, "noise_std": self.noise_std,
                "seed": self.seed}

    def thruster_parameters(self):
        """FMU parameter values of the thruster."""
        values = {"peak": self.peak, "rise_time": self.rise_time, "period": self.period, "dt": self.dt}
        if self.actuated:
            values.update(max_torque=self.max_torque, pwpf_gain=self.pwpf_gain,
                          pwpf_time_constant=self.pwpf_time_constant, pwpf_on_threshold=self.pwpf_on_threshold,
                          pwpf_hysteresis=self.pwpf_hysteresis, min_on_time=self.min_on_time,
                          lever_arm=self.lever_arm)
        return values

    def parameters(self):
        """role -> FMU parameter values."""
        return {"plant": self.plant_parameters(), "controller": self.controller_parameters(),
                "thruster": self.thruster_parameters()}


@dataclass(frozen=True)
class ThreeAxisLoopSpec:
    """The three-axis loop of a general satellite on its thrusters (``scenarios/three_axis.py``'s slew).

    Attributes
    ----------
    satellite : statespace.GeneralSatellite
        In SI units, with thrusters that give torque about every signed axis.
    n_modes : int
    zeta : float
    bandwidth : float, optional
        Closed-loop natural frequency of each axis' rigid design (rad/s);
        default a tenth of the first flexible mode a body torque excites, at most a tenth of the
        controller's Nyquist frequency pi / dt (as ``scenarios/three_axis.py``).
    damping, derivative_filter : float
        Of the per-axis PD (`controllers.three_axis.three_axis_pd`, per-axis gains).
    dt : float
        Macro step = controller and thruster sample time (s).
    inertia : tuple of 3 floats, optional
        The inertia the gains of each axis are designed for (kg m^2); default
        1 / (J^-1)_ii, the rigid inertia each body axis sees about the
        centre of mass.
    slew : tuple of 3 floats
        The commanded rotation vector (rad), constant from t_0: the
        controller FMU's ``attitude_reference_x/_y/_z``.
    pwpf_gain, pwpf_time_constant, pwpf_on_threshold, pwpf_hysteresis : float
        The PWPF modulator of every thruster.
    min_on_time : float
        Minimum on-time of a firing (s).
    """

    satellite: object
    n_modes: int = 10
    zeta: float = 1e-3
    bandwidth: float = None
    damping: float = 0.7
    derivative_filter: float = 10.0
    dt: float = 0.1
    inertia: tuple = None
    slew: tuple = (0.0, 0.0, 0.0)
    pwpf_gain: float = 4.5
    pwpf_time_constant: float = 1.0
    pwpf_on_threshold: float = 0.45
    pwpf_hysteresis: float = 0.36
    min_on_time: float = 0.02

    def __post_init__(self):
        from statespace import GeneralSatellite
        if not isinstance(self.satellite, GeneralSatellite):
            raise ValueError(f"the three-axis loop needs a GeneralSatellite (a file with [[boom]] tables), got "
                             f"{type(self.satellite).__name__}")
        if self.satellite.units != "SI":
            raise ValueError(f"the loop's satellite must be in SI units (the FMUs are SI), got "
                             f"{self.satellite.units}: use to_si()")
        if not self.satellite.thrusters:
            raise ValueError(f"the satellite {self.satellite.name!r} has no thrusters to fly the loop on")
        slew = tuple(float(v) for v in np.asarray(self.slew, float).reshape(-1))
        if len(slew) != 3 or not all(np.isfinite(slew)):
            raise ValueError(f"slew must be 3 finite numbers (a rotation vector, rad), got {self.slew!r}")
        object.__setattr__(self, "slew", slew)
        from statespace.general_plant import axis_inertias, first_torque_frequency
        if self.inertia is None:
            object.__setattr__(self, "inertia", tuple(float(v) for v in axis_inertias(self.satellite)))
        if self.bandwidth is None:
            first = first_torque_frequency(self.satellite)
            object.__setattr__(self, "bandwidth", min(0.1 * first, np.pi / self.dt / 10))

    @property
    def actuated(self):
        """True: the loop runs through the thrusters."""
        return True

    @property
    def thruster_names(self):
        return [t.name for t in self.satellite.thrusters]

    @property
    def signals(self):
        """The recorded signals, in order: the plant's outputs, the controller's, the thruster FMU's."""
        from statespace.general_plant import general_signals
        axes = ("x", "y", "z")
        names = self.thruster_names
        return (list(general_signals(self.satellite)[1]) + [f"torque_command_{a}" for a in axes] + names
                + [f"{n}_firing" for n in names] + [f"side_force_{a}" for a in axes])

    def reference_inputs(self):
        """The controller FMU's reference inputs: name -> value (rad)."""
        return {f"attitude_reference_{a}": v for a, v in zip(("x", "y", "z"), self.slew)}

    def parameters(self):
        """role -> FMU parameter values."""
        controller = {f"inertia_{a}": j for a, j in zip(("x", "y", "z"), self.inertia)}
        controller.update(bandwidth=self.bandwidth, damping=self.damping, derivative_filter=self.derivative_filter,
                          dt=self.dt)
        thruster = {"pwpf_gain": self.pwpf_gain, "pwpf_time_constant": self.pwpf_time_constant,
                    "pwpf_on_threshold": self.pwpf_on_threshold, "pwpf_hysteresis": self.pwpf_hysteresis,
                    "min_on_time": self.min_on_time, "dt": self.dt}
        return {"plant": {"n_modes": self.n_modes, "zeta": self.zeta}, "controller": controller,
                "thruster": thruster}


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
    if not zipfile.is_zipfile(path):
        raise ValueError(f"{path} is not an FMU (not a zip archive); build the FMUs with "
                         f"`python -m fmu build --out DIR`")
    try:
        md = read_model_description(str(path))
    except Exception as error:              # noqa: BLE001 -- fmpy raises anything from a broken archive
        raise ValueError(f"{path}: not a readable FMU: {error}") from None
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
        ``time`` t_k and the ``spec.signals`` (`SIGNALS`, or `ACTUATED_SIGNALS`
        for an actuated spec) at t_k (before the step from t_k).

    Notes
    -----
    `spec` may be a `ThreeAxisLoopSpec` (FMUs built for a general
    satellite): the FMUs are then connected by variable name (`connections`)
    and stepped in the order `ORDER`; the fields are ``spec.signals``.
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
        if isinstance(spec, ThreeAxisLoopSpec):
            links = connections(fmus)
            for role in ORDER:
                instances[role] = instantiate(fmus[role], role, parameters[role], start_time)
            reference = spec.reference_inputs()
            fmu = fmus["controller"]
            instances["controller"].setReal([fmu.vr(n) for n in reference], list(reference.values()))
            return _run_connected(fmus, instances, links, spec.signals, spec.dt, steps, start_time, progress)
        for role in ("thruster", "plant", "controller"):
            instances[role] = instantiate(fmus[role], role, parameters[role], start_time)
        if spec.slew:
            fmu = fmus["controller"]
            instances["controller"].setReal([fmu.vr("attitude_reference")], [float(spec.slew)])
        if spec.actuated:
            return _run_actuated(fmus, instances, spec.dt, steps, start_time, progress)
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


#: the Gauss-Seidel order of the three-axis loop: the plant (no feed-through) first, then along the signal flow
ORDER = ("plant", "controller", "thruster")


def _variables(fmu, causality, kind=None):
    """Names of the variables of `causality` (and of type `kind`, "Real" or "Integer", if given)."""
    return [v.name for v in fmu.model_description.modelVariables
            if v.causality == causality and (kind is None or v.type == kind)]


def _integers(n):
    return (ctypes.c_int * n)()


def connections(fmus, order=ORDER):
    """The connections of FMUs by variable name: each input that is an output of exactly one other FMU.

    Parameters
    ----------
    fmus : dict
        role -> `LoadedFmu`.
    order : sequence of str
        The roles in stepping order (Gauss-Seidel).

    Returns
    -------
    list of (str, list of str, str)
        (target role, input names, source role), in the order the master
        sets them: for each role in `order`, the inputs whose source comes
        before it in the order (set just before its outputs are read), then
        the inputs from later sources (set after every output is read).  An
        input no FMU outputs is left at its start value (or set by the
        master, like the controller's reference).

    Raises
    ------
    ValueError
        A name output by two FMUs, an FMU without a role of `order`, or an
        input taken from a later FMU by an FMU whose outputs depend on it
        directly (its outputs would be read before the input is set).
    """
    missing = [role for role in order if role not in fmus]
    if missing:
        raise ValueError(f"no FMU for the role(s) {', '.join(missing)}: the loop needs {', '.join(order)}")
    source = {}
    for role in order:
        for name in _variables(fmus[role], "output"):
            if name in source:
                raise ValueError(f"{name!r} is an output of both {fmus[source[name]].path.name} and "
                                 f"{fmus[role].path.name}: the FMUs cannot be connected by name")
            source[name] = role
    rank = {role: k for k, role in enumerate(order)}
    forward, feedback = [], []
    for role in order:
        fmu = fmus[role]
        direct = {dependency.name for unknown in fmu.model_description.outputs
                  for dependency in (unknown.dependencies or [])}
        by_source = {}
        for name in _variables(fmu, "input"):
            if source.get(name) not in (None, role):
                by_source.setdefault(source[name], []).append(name)
        for origin, names in by_source.items():
            if rank[origin] < rank[role]:
                forward.append((role, names, origin))
                continue
            fed_through = [n for n in names if n in direct]
            if fed_through:
                raise ValueError(f"{fmu.path.name}'s outputs depend directly on {fed_through[0]!r}, an output of "
                                 f"{fmus[origin].path.name} stepped after it: an algebraic loop in the order "
                                 f"{', '.join(order)}")
            feedback.append((role, names, origin))
    return forward + feedback


def _run_connected(fmus, instances, links, record, dt, steps, start_time, progress, order=ORDER):
    """The Gauss-Seidel loop of `connections` `links`; records the outputs named in `record`."""
    source = {name: role for role in order for name in _variables(fmus[role], "output")}
    unknown = [name for name in record if name not in source]
    if unknown:
        raise ValueError(f"no FMU outputs {unknown[0]!r} (the FMUs are not built for this loop's satellite?)")
    reads = {role: _variables(fmus[role], "output", "Real") for role in order}
    position = {role: {n: k for k, n in enumerate(reads[role])} for role in order}
    buffers = {role: _reals(len(reads[role])) for role in order}
    read_vrs = {role: _vrs(fmus[role], reads[role]) for role in order}
    # Integer outputs (the thrusters' firings) are recorded, never connected: no input takes them
    integer_reads = {role: _variables(fmus[role], "output", "Integer") for role in order}
    integer_position = {role: {n: k for k, n in enumerate(integer_reads[role])} for role in order}
    integer_buffers = {role: _integers(len(integer_reads[role])) for role in order}
    integer_vrs = {role: _vrs(fmus[role], integer_reads[role]) for role in order}
    rank = {role: k for k, role in enumerate(order)}
    plan = []               # per connection: (target, vrs, buffer, source buffer, source positions, forward?)
    for target, names, origin in links:
        integer = [n for n in names if n in integer_position[origin]]
        if integer:
            raise ValueError(f"{integer[0]!r} is an Integer output of {fmus[origin].path.name}: this master "
                             f"connects Real variables only")
        plan.append((target, _vrs(fmus[target], names), _reals(len(names)), buffers[origin],
                     [position[origin][n] for n in names], rank[origin] < rank[target]))
    columns = [(integer_buffers[source[n]], integer_position[source[n]][n]) if n in integer_position[source[n]]
               else (buffers[source[n]], position[source[n]][n]) for n in record]
    integer_roles = [role for role in order if integer_reads[role]]
    components = {role: instances[role].component for role in order}
    integer_getters = {role: instances[role].fmi2GetInteger for role in integer_roles}
    getters = {role: instances[role].fmi2GetReal for role in order}
    setters = {role: instances[role].fmi2SetReal for role in order}
    steppers = [(instances[role].fmi2DoStep, components[role]) for role in order]
    before = {role: [p for p in plan if p[0] == role and p[5]] for role in order}
    after = [p for p in plan if not p[5]]
    data = np.empty((steps, len(record)))
    iterator = range(steps)
    if progress or (progress is None and steps > 20_000):
        from tqdm import tqdm
        iterator = tqdm(iterator, desc="co-simulation", unit="step", mininterval=0.5)

    def set_inputs(connection):
        target, vrs, values, origin, positions, _ = connection
        for j, k in enumerate(positions):
            values[j] = origin[k]
        setters[target](components[target], vrs, len(positions), values)

    for k in iterator:
        t = start_time + k * dt
        for role in order:
            for connection in before[role]:
                set_inputs(connection)
            getters[role](components[role], read_vrs[role], len(reads[role]), buffers[role])
            if role in integer_getters:         # read with its Real outputs, from the same inputs
                integer_getters[role](components[role], integer_vrs[role], len(integer_reads[role]),
                                      integer_buffers[role])
        for connection in after:
            set_inputs(connection)
        row = data[k]
        for j, (buffer, index) in enumerate(columns):
            row[j] = buffer[index]
        for step, component in steppers:
            step(component, t, dt, 1)
    return _result(start_time + np.arange(steps) * dt, data, tuple(record))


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


def _run_actuated(fmus, instances, dt, steps, start_time, progress):
    plant, controller, thruster = instances["plant"], instances["controller"], instances["thruster"]
    pc, cc, tc = plant.component, controller.component, thruster.component
    plant_out = _vrs(fmus["plant"], PLANT_OUTPUTS)
    plant_in = _vrs(fmus["plant"], ("torque", "thruster"))
    attitude_in = _vrs(fmus["controller"], ("attitude",))
    command_out = _vrs(fmus["controller"], ("torque",))
    command_in = _vrs(fmus["thruster"], ("torque_command",))
    actuator_out = _vrs(fmus["thruster"], ("torque",))
    firing_out = _vrs(fmus["thruster"], ("firing",))                # an Integer
    thrust_out = _vrs(fmus["thruster"], ("thruster",))
    y, u, e, tq, act, f = _reals(len(PLANT_OUTPUTS)), _reals(2), _reals(1), _reals(1), _reals(1), _reals(1)
    firing = _integers(1)
    n_out = len(PLANT_OUTPUTS)
    data = np.empty((steps, len(ACTUATED_SIGNALS)))
    iterator = range(steps)
    if progress or (progress is None and steps > 20_000):
        from tqdm import tqdm
        iterator = tqdm(iterator, desc="co-simulation", unit="step", mininterval=0.5)
    get_t, get_p, get_c = thruster.fmi2GetReal, plant.fmi2GetReal, controller.fmi2GetReal
    get_firing = thruster.fmi2GetInteger
    set_c, set_p, set_t = controller.fmi2SetReal, plant.fmi2SetReal, thruster.fmi2SetReal
    step_t, step_p, step_c = thruster.fmi2DoStep, plant.fmi2DoStep, controller.fmi2DoStep
    for k in iterator:
        t = start_time + k * dt
        get_t(tc, thrust_out, 1, f)                 # disturbance at t_k
        get_p(pc, plant_out, n_out, y)              # y_k = C x_k
        e[0] = y[0]
        set_c(cc, attitude_in, 1, e)
        get_c(cc, command_out, 1, tq)               # torque command (feed-through)
        set_t(tc, command_in, 1, tq)
        get_t(tc, actuator_out, 1, act)             # thruster torque (feed-through)
        get_firing(tc, firing_out, 1, firing)
        u[0], u[1] = act[0], f[0]
        set_p(pc, plant_in, 2, u)
        row = data[k]
        row[:n_out] = y
        row[n_out] = tq[0]
        row[n_out + 1] = act[0]
        row[n_out + 2] = firing[0]
        row[n_out + 3] = f[0]
        step_t(tc, t, dt, 1)
        step_p(pc, t, dt, 1)
        step_c(cc, t, dt, 1)
    return _result(start_time + np.arange(steps) * dt, data, ACTUATED_SIGNALS)


def closed_loop_reference(spec, steps):
    """The loop of an actuated `spec` run by `controllers.closed_loop.ClosedLoop` (the project's simulator).

    Blocks, in order: `TriangularIntensity` disturbance (at t_k = k dt), `Sensor` (noise_std,
    seed), `LinearController` (the Tustin PD, reference the slew),
    saturation of torque / max_torque, `PWPFModulator`, `OnOffThruster`;
    the plant is `statespace.plant` stepped with its exact zero-order hold.

    Returns
    -------
    (controllers.closed_loop.SimulationResult, controllers.thrusters.OnOffThruster)
        The `ACTUATED_SIGNALS` at t_k = k dt, and the thruster pair after
        the run (``firings``, ``impulse``).

    For a `ThreeAxisLoopSpec`: the blocks of ``scenarios/three_axis.py``,
    `controllers.three_axis.ThreeAxisController` (the Tustin per-axis PD,
    rotation error, reference the slew) and
    `controllers.thruster_selection.thruster_chain` (selection, then per
    thruster TorqueCommand, OneSidedPWPFModulator, OnOffThruster); returns
    the ``spec.signals`` and a dict thruster name -> its `OnOffThruster`
    after the run.
    """
    from controllers.attitude import LinearController, discrete_controller, pd_controller
    from controllers.closed_loop import ClosedLoop
    from controllers.sensors import Sensor
    from controllers.thrusters import OnOffThruster, PWPFModulator, TorqueCommand, TriangularIntensity
    from statespace import plant

    if isinstance(spec, ThreeAxisLoopSpec):
        return _three_axis_reference(spec, steps)
    if not spec.actuated:
        raise ValueError("closed_loop_reference needs an actuated LoopSpec (max_torque set)")
    controller = discrete_controller(pd_controller(spec.inertia, spec.bandwidth, spec.damping,
                                                   derivative_filter=spec.derivative_filter), spec.dt)
    slew = float(spec.slew)
    pair = OnOffThruster(thrust=spec.max_torque / spec.lever_arm, min_on_time_s=spec.min_on_time,
                         lever_arm=spec.lever_arm, sample_time_s=spec.dt, output="torque")
    blocks = [
        TriangularIntensity(spec.peak, spec.rise_time, spec.period, output="thruster"),
        Sensor("attitude", noise_std=spec.noise_std, seed=spec.seed),
        LinearController(controller, measurement="measured_attitude",
                         reference=(lambda t: slew) if slew else None, output="torque_command"),
        TorqueCommand(spec.max_torque),
        PWPFModulator(spec.pwpf_gain, spec.pwpf_time_constant, spec.pwpf_on_threshold, spec.pwpf_hysteresis),
        pair,
    ]
    loop = ClosedLoop(plant(spec.satellite, modes=spec.n_modes, zeta=spec.zeta), spec.dt, blocks,
                      record=list(ACTUATED_SIGNALS))
    return loop.run(steps, progress=False), pair


def three_axis_blocks(spec):
    """The `ClosedLoop` blocks of the three-axis loop of `spec` (a `ThreeAxisLoopSpec`), in stepping order."""
    from controllers.three_axis import ThreeAxisController, discrete_three_axis, three_axis_pd
    from controllers.thruster_selection import ThrusterSelection, thruster_chain
    sat = spec.satellite
    continuous = three_axis_pd(list(spec.inertia), spec.bandwidth, spec.damping,
                               derivative_filter=spec.derivative_filter, gains="per_axis")
    controller = discrete_three_axis(continuous, spec.dt, delay=False)
    slew = np.array(spec.slew, float)
    selection = ThrusterSelection.from_satellite(sat)
    chain = thruster_chain(selection, spec.pwpf_gain, spec.pwpf_time_constant, spec.pwpf_on_threshold,
                           spec.pwpf_hysteresis, min_on_time_s=spec.min_on_time, sample_time_s=spec.dt)
    return [ThreeAxisController(controller, reference=lambda t: slew, error="rotation")] + chain


def _three_axis_reference(spec, steps):
    from controllers.closed_loop import ClosedLoop
    from statespace import plant
    blocks = three_axis_blocks(spec)
    loop = ClosedLoop(plant(spec.satellite, modes=spec.n_modes, zeta=spec.zeta), spec.dt, blocks,
                      record=spec.signals)
    result = loop.run(steps, progress=False)
    jets = {name: block for name, block in zip(spec.thruster_names, blocks[4::3])}
    return result, jets


def _result(time, data, names=SIGNALS):
    record = np.empty(len(time), dtype=[(n, float) for n in names])
    for j, name in enumerate(names):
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

    if spec.actuated or spec.noise_std or spec.slew:
        raise ValueError("python_control_loop runs the linear loop only (no max_torque, noise_std or slew); "
                         "use closed_loop_reference for the actuated loop")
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
    steps = count_at_least("steps", steps, 1, "fixed steps of the run", maximum=MAX_SIMULATION_STEPS)
    # python-control infers the sample time from T, so it needs two samples; the loop is causal,
    # so the first sample of a two-step run is the one-step run
    time = start_time + np.arange(max(steps, 2)) * spec.dt
    thrust = TriangularIntensity(spec.peak, spec.rise_time, spec.period).value(time)
    response = control.forced_response(closed, T=time - start_time, U=np.vstack([thrust, np.zeros_like(thrust)]))
    data = np.column_stack([np.asarray(response.outputs).reshape(len(SIGNALS) - 1, -1).T, thrust])
    return _result(time[:steps], data[:steps])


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
