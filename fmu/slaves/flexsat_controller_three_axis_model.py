"""The flexsat controller FMU of a general satellite: the discrete three-axis PD of `controllers.three_axis`.

FMI 2.0 co-simulation slave (pythonfmu).  `fmu.build` stages this file as
the controller FMU's model (``flexsat_controller_model__<tag>``) when the
FMUs are built for a general satellite (``--satellite F.toml`` with
``[[boom]]`` tables); the satellite's SI description is the configuration
file ``flexsat_plant_satellite.json`` beside this module in the FMU's
resources, the plant FMU's own (`fmu.build.PlantConfiguration`).

The law is the one of ``scenarios/three_axis.py``: the continuous PD of
`controllers.three_axis.three_axis_pd` with ``gains="per_axis"`` (axis i:
Kp = J_i w^2, Kd = 2 zeta J_i w, derivative filtered at
``derivative_filter`` w), mapped to discrete time with Tustin at ``dt``
(`controllers.three_axis.discrete_three_axis`, no computation delay),
stepped as `controllers.three_axis.ThreeAxisController` with
``error="rotation"``: each sample the error is the rotation vector from the
measured to the commanded attitude (`controllers.three_axis.attitude_error`,
body axes), the command is C x_k + D e_k, then x_{k+1} = A x_k + B e_k.

Parameters: ``inertia_x``/``_y``/``_z`` (kg m^2; default the rigid inertia
each body axis sees about the centre of mass, 1 / (J^-1)_ii, as
``scenarios/three_axis.py``), ``bandwidth`` (rad/s; default a tenth of the
satellite's first flexible mode that a body torque excites, at most a tenth of the Nyquist frequency
pi / dt of the default dt), ``damping`` (0.7), ``derivative_filter`` (10),
``dt`` (s, 0.1).  Inputs ``attitude_x``/``_y``/``_z`` and
``attitude_reference_x``/``_y``/``_z`` (rad, rotation vectors); outputs
``torque_command_x``/``_y``/``_z`` (N m), the torque that drives the
attitude towards the reference.  Direct feed-through (D is not zero): a
Gauss-Seidel master sets the attitude, reads the torque command, then
steps.  Each ``do_step`` advances exactly one sample: the communication step
must equal ``dt`` (otherwise fmi2Error).  A bad parameter is an fmi2Error
naming it, at ``fmi2ExitInitializationMode``.
"""

import importlib
import math
from pathlib import Path

import numpy as np
from pythonfmu import Fmi2Slave


def _bundled(package):
    """`package` as bundled with this FMU (``<package>__<tag>``), or the installed one at build time."""
    tag = __name__.rpartition(".")[2].partition("__")[2]
    top, dot, rest = package.partition(".")
    return importlib.import_module(f"{top}__{tag}{dot}{rest}" if tag else package)


support = _bundled("flexsat_fmu_support")
statespace = _bundled("statespace")
three_axis = _bundled("controllers.three_axis")
general_plant = _bundled("statespace.general_plant")
Variable = support.Variable

MODEL = "FlexsatController"
STEP_TOLERANCE = 1e-9     # relative: |h - dt| <= this * dt
DEFAULT_DT = 0.1          # s

CONFIGURATION_FILE = support.CONFIGURATION_FILE


def read_satellite(path):
    """The general satellite (SI) of the configuration file at `path`; ValueError if it is not one."""
    return support.read_general_satellite(path, statespace)


SATELLITE = read_satellite(Path(__file__).with_name(CONFIGURATION_FILE))
AXES = three_axis.AXES
#: the rigid inertia each body axis sees about the centre of mass (kg m^2), as scenarios/three_axis.py
AXIS_INERTIA = tuple(float(j) for j in general_plant.axis_inertias(SATELLITE))
FIRST_MODE = general_plant.first_torque_frequency(SATELLITE)
DEFAULT_BANDWIDTH = min(0.1 * FIRST_MODE, math.pi / DEFAULT_DT / 10)

INERTIAS = tuple(f"inertia_{a}" for a in AXES)
PARAMETERS = INERTIAS + ("bandwidth", "damping", "derivative_filter", "dt")
MEASURED = tuple(f"attitude_{a}" for a in AXES)
REFERENCE = tuple(f"attitude_reference_{a}" for a in AXES)
INPUTS = MEASURED + REFERENCE
OUTPUTS = tuple(f"torque_command_{a}" for a in AXES)
VARIABLES = (
    *(Variable(name, "parameter", f"rigid inertia about body axis {a} the gains are designed for (kg m^2; "
               f"default 1 / (J^-1)_{a}{a} of {SATELLITE.name!r} about its centre of mass)", unit="kg.m2",
               start=j, minimum=support.POSITIVE) for name, a, j in zip(INERTIAS, AXES, AXIS_INERTIA)),
    Variable("bandwidth", "parameter", "closed-loop natural frequency w of each axis' rigid design (rad/s; "
             "default a tenth of the first flexible mode a body torque excites)", unit="rad/s", start=DEFAULT_BANDWIDTH, minimum=support.POSITIVE),
    Variable("damping", "parameter", "closed-loop damping ratio of each axis' rigid design", unit="1",
             start=0.7, minimum=support.POSITIVE),
    Variable("derivative_filter", "parameter", "derivative filter corner as a multiple of w", unit="1",
             start=10.0, minimum=support.POSITIVE),
    Variable("dt", "parameter", "sample time of the Tustin discretization; the communication step (s)",
             unit="s", start=DEFAULT_DT, minimum=support.POSITIVE),
    *(Variable(name, "input", f"attitude of the body, rotation vector component {a}", unit="rad", start=0.0)
      for name, a in zip(MEASURED, AXES)),
    *(Variable(name, "input", f"commanded attitude, rotation vector component {a}", unit="rad", start=0.0)
      for name, a in zip(REFERENCE, AXES)),
    *(Variable(name, "output", f"commanded torque about body axis {a}, K e with e the rotation from the "
               f"attitude to the reference (body axes)", unit="N.m", depends_on=INPUTS,
               initial_depends_on=INPUTS + PARAMETERS) for name, a in zip(OUTPUTS, AXES)),
)


def build_controller(values):
    """(A, B, C, D) of the discrete controller for parameter `values`; ValueError names a bad one."""
    units = dict.fromkeys(INERTIAS, "kg m^2") | {"bandwidth": "rad/s", "damping": "1", "derivative_filter": "1",
                                                 "dt": "s"}
    for name in PARAMETERS:
        support.finite(name, values[name], units[name], low=0.0, low_open=True, high=None)
    continuous = three_axis.three_axis_pd([values[name] for name in INERTIAS], values["bandwidth"],
                                          values["damping"], derivative_filter=values["derivative_filter"],
                                          gains="per_axis")
    system = three_axis.discrete_three_axis(continuous, values["dt"], delay=False)
    # as ThreeAxisController holds them: the same arrays give the same products, bit for bit
    matrices = tuple(np.asarray(m, float) for m in (system.A, system.B, system.C, system.D))
    if not all(np.all(np.isfinite(m)) for m in matrices):
        raise ValueError(f"the discrete controller of {', '.join(f'{n} = {values[n]!r}' for n in PARAMETERS)} "
                         f"is not finite")
    return matrices


@support.standard_slave(MODEL)
class FlexsatController(Fmi2Slave):
    author = "flexsat"
    description = (f"Discrete (Tustin) three-axis PD attitude controller of the satellite {SATELLITE.name!r}, "
                   f"per-axis gains on the rigid inertia, rotation-vector attitude error")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.matrices = None            # (A, B, C, D) of the discrete controller
        self.built_from = None
        self.xc = None                  # controller state, None before initialization
        self.last_error = None          # (inputs, the attitude error of those inputs)
        support.init_slave(self, VARIABLES, self._output)

    def to_xml(self, model_options=None):
        """The complete model description (runs at build time)."""
        root = super().to_xml(model_options or {})
        return support.model_description(root, VARIABLES, type(self).description, default_step=DEFAULT_DT)

    @support.guarded()
    def exit_initialization_mode(self):
        support.begin_exit_initialization(self)
        self._build()
        self.xc = np.zeros(self.matrices[0].shape[0])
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
            xc = a @ self.xc + b @ self._error()
        if not np.all(np.isfinite(xc)):
            inputs = ", ".join(f"{name} = {self.values[name]!r}" for name in INPUTS)
            raise ValueError(f"fmi2DoStep: the controller state overflows with {inputs} rad (step not taken)")
        self.xc = xc
        self.time = t + h
        return True

    @support.guarded(default=lambda: {"invalid": "the FMU state could not be taken"})
    def _get_fmu_state(self):
        return support.base_state(self, MODEL, x=None if self.xc is None else self.xc.tolist())

    @support.guarded()
    def _set_fmu_state(self, state):
        support.restore_base(self, state, MODEL)
        if state.get("x") is None:
            self.xc = None
            return
        self._build()
        n = self.matrices[0].shape[0]
        self.xc = np.array(support.finite_list(f"x (the controller's {n} states)", state["x"], n))

    def _build(self):
        parameters = tuple(self.values[name] for name in PARAMETERS)
        if self.matrices is None or parameters != self.built_from:
            self.matrices = build_controller(self.values)
            self.built_from = parameters

    def _error(self):
        # as ThreeAxisController.step with error="rotation" and a reference; kept for the inputs it is of
        inputs = tuple(self.values[name] for name in INPUTS)
        if self.last_error is None or self.last_error[0] != inputs:
            measured = np.array(inputs[:3], float)
            commanded = np.asarray(inputs[3:], float)
            self.last_error = (inputs, three_axis.attitude_error(commanded, measured))
        return self.last_error[1]

    def _output(self, name):
        # direct feed-through: the command of the current state and the current inputs
        self._build()
        _, _, c, d = self.matrices
        state = self.xc if self.xc is not None else np.zeros(c.shape[1])
        u = c @ state + d @ self._error()
        return float(u[OUTPUTS.index(name)])
