"""The flexsat controller FMU: the discrete PD attitude controller of `controllers.attitude`.

FMI 2.0 co-simulation slave (pythonfmu).  The continuous PD law designed for
the rigid inertia (`controllers.attitude.pd_controller`: Kp = J w_c^2,
Kd = 2 zeta_c J w_c, derivative filtered at ``derivative_filter`` w_c) is
mapped to discrete time with Tustin at the sample time ``dt``
(`controllers.attitude.discrete_controller`).  Parameters ``inertia``
(kg m^2, default the ATS-D total inertia), ``bandwidth`` (rad/s, default
0.002), ``damping`` (0.7), ``derivative_filter`` (10), ``dt`` (s, 0.1).

The attitude sensor of `controllers.sensors.Sensor` is in front of it:
parameters ``noise_std`` (rad, default 0: none) and ``seed`` (Integer,
default 1); the measured attitude is attitude + noise_std n_k, n_k the k-th
draw of ``numpy.random.default_rng(seed).standard_normal()`` (one per step,
as `Sensor.step`).

Input ``attitude`` (rad) and ``attitude_reference`` (rad, default 0);
output ``torque`` (N m) = -K (measured attitude - attitude_reference): negative
feedback.  The controller has direct feed-through (its D is not zero): the
torque is computed from the controller state and the current inputs, so a
Gauss-Seidel master sets the attitude, reads the torque, then steps.  Each
``do_step`` advances exactly one sample: the communication step must equal
``dt`` (otherwise fmi2Error naming the
required step); the model description says so where importers read it
(``canHandleVariableCommunicationStepSize="false"``, DefaultExperiment
stepSize = the default ``dt``).
"""

import importlib

import numpy as np
from pythonfmu import Fmi2Slave


def _bundled(package):
    """`package` as bundled with this FMU (``<package>__<tag>``), or the installed one at build time."""
    tag = __name__.rpartition(".")[2].partition("__")[2]
    top, dot, rest = package.partition(".")
    return importlib.import_module(f"{top}__{tag}{dot}{rest}" if tag else package)


support = _bundled("flexsat_fmu_support")
statespace = _bundled("statespace")
attitude = _bundled("controllers.attitude")
Variable = support.Variable

MODEL = "FlexsatController"
STEP_TOLERANCE = 1e-9     # relative: |h - dt| <= this * dt

PARAMETERS = ("inertia", "bandwidth", "damping", "derivative_filter", "dt")
SENSOR_PARAMETERS = ("noise_std", "seed")
INPUTS = ("attitude", "attitude_reference")
VARIABLES = (
    Variable("inertia", "parameter", "rigid inertia J the gains are designed for (kg m^2; default the "
             "ATS-D total inertia)", unit="kg.m2", start=statespace.Satellite.ats_d().to_si().total_inertia,
             minimum=support.POSITIVE),
    Variable("bandwidth", "parameter", "closed-loop natural frequency w_c of the rigid design (rad/s)",
             unit="rad/s", start=0.002, minimum=support.POSITIVE),
    Variable("damping", "parameter", "closed-loop damping ratio zeta_c of the rigid design", unit="1",
             start=0.7, minimum=support.POSITIVE),
    Variable("derivative_filter", "parameter", "derivative filter corner as a multiple of w_c", unit="1",
             start=10.0, minimum=support.POSITIVE),
    Variable("dt", "parameter", "sample time of the Tustin discretization; the communication step (s)",
             unit="s", start=0.1, minimum=support.POSITIVE),
    Variable("noise_std", "parameter", "standard deviation of the attitude sensor's white noise (rad)",
             unit="rad", start=0.0, minimum=0.0),
    Variable("seed", "parameter", "seed of the sensor noise generator, numpy.random.default_rng(seed)",
             kind="Integer", start=1, minimum=0, maximum=support.MAX_INTEGER),
    Variable("attitude", "input", "measured attitude of the body", unit="rad", start=0.0),
    Variable("attitude_reference", "input", "commanded attitude", unit="rad", start=0.0),
    Variable("torque", "output", "commanded torque on the body, -K (attitude - attitude_reference)",
             unit="N.m", depends_on=INPUTS, initial_depends_on=INPUTS + PARAMETERS + SENSOR_PARAMETERS),
)


def build_controller(values):
    """(A, B, C, D) of the discrete controller for parameter `values`; ValueError names a bad one."""
    for name, unit in (("inertia", "kg m^2"), ("bandwidth", "rad/s"), ("damping", "1"),
                       ("derivative_filter", "1"), ("dt", "s")):
        support.finite(name, values[name], unit, low=0.0, low_open=True, high=None)
    support.finite("noise_std", values["noise_std"], "rad", low=0.0, high=None)
    if values["seed"] < 0:
        raise ValueError(f"seed = {values['seed']!r} is out of range: accepted range is integers >= 0")
    continuous = attitude.pd_controller(values["inertia"], values["bandwidth"], values["damping"],
                                        derivative_filter=values["derivative_filter"])
    system = attitude.discrete_controller(continuous, values["dt"])
    return (np.ascontiguousarray(system.A, dtype=float), np.asarray(system.B, dtype=float)[:, 0].copy(),
            np.asarray(system.C, dtype=float)[0].copy(), float(np.asarray(system.D)[0, 0]))


@support.standard_slave(MODEL)
class FlexsatController(Fmi2Slave):
    author = "flexsat"
    description = "Discrete (Tustin) PD attitude controller designed for the rigid inertia"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.matrices = None            # (A, B, C, D) of the discrete controller
        self.built_from = None
        self.xc = None                  # controller state, None before initialization
        self.rng = None                 # sensor noise generator, None before initialization
        self.noise = None               # this step's noise sample once drawn (None: not yet)
        support.init_slave(self, VARIABLES, self._output)

    def to_xml(self, model_options=None):
        """The complete model description (runs at build time)."""
        root = super().to_xml(model_options or {})
        return support.model_description(root, VARIABLES, type(self).description, default_step=VARIABLES[4].start)

    @support.guarded()
    def exit_initialization_mode(self):
        support.begin_exit_initialization(self)
        self._build()
        self.xc = np.zeros(self.matrices[0].shape[0])
        self.rng = np.random.default_rng(self.values["seed"])
        self.noise = None
        self.phase = "step"

    @support.guarded(default=lambda t, h: False)
    def do_step(self, current_time, step_size):
        t, h = support.check_step(self, current_time, step_size)
        dt = self.values["dt"]
        if abs(h - dt) > STEP_TOLERANCE * dt:
            raise ValueError(f"fmi2DoStep: communicationStepSize = {h!r} s must equal the controller's sample "
                             f"time dt = {dt!r} s: each doStep advances exactly one sample")
        a, b, _, _ = self.matrices
        with np.errstate(over="ignore", invalid="ignore"):      # checked below
            xc = a @ self.xc + b * self._error()
        if not np.all(np.isfinite(xc)):
            raise ValueError(f"fmi2DoStep: the controller state overflows with attitude = "
                             f"{self.values['attitude']!r} rad, attitude_reference = "
                             f"{self.values['attitude_reference']!r} rad (step not taken)")
        self.xc = xc
        self.noise = None
        self.time = t + h
        return True

    @support.guarded(default=lambda: {"invalid": "the FMU state could not be taken"})
    def _get_fmu_state(self):
        return support.base_state(self, MODEL, x=None if self.xc is None else self.xc.tolist(),
                                  rng=None if self.rng is None else self.rng.bit_generator.state,
                                  noise=self.noise)

    @support.guarded()
    def _set_fmu_state(self, state):
        support.restore_base(self, state, MODEL)
        if state["x"] is None:
            self.xc = self.rng = self.noise = None
            return
        self._build()
        n = self.matrices[0].shape[0]
        xc = np.array(support.finite_list(f"x (the controller's {n} states)", state["x"], n))
        self.xc = xc
        self.rng = np.random.default_rng(self.values["seed"])
        if state.get("rng") is not None:
            self.rng.bit_generator.state = state["rng"]
        self.noise = None if state.get("noise") is None else support.finite_list("noise", [state["noise"]])[0]

    def _build(self):
        parameters = tuple(self.values[name] for name in PARAMETERS)
        if self.matrices is None or parameters != self.built_from:
            self.matrices = build_controller(self.values)
            self.built_from = parameters

    def _measured(self):
        # as controllers.sensors.Sensor.measure (bias 0, no quantization); one draw per step
        value = self.values["attitude"] + 0.0
        noise_std = self.values["noise_std"]
        if noise_std:
            if self.noise is None:
                rng = self.rng if self.rng is not None else np.random.default_rng(self.values["seed"])
                self.noise = float(rng.standard_normal())
            value += noise_std * self.noise
        return value

    def _error(self):
        return self._measured() - self.values["attitude_reference"]

    def _output(self, name):
        # direct feed-through: the torque of the current state and the current inputs
        self._build()
        _, _, c, d = self.matrices
        state = self.xc if self.xc is not None else np.zeros(c.size)
        return float(-(c @ state + d * self._error()))
