"""The flexsat reaction-wheel FMU: the alternative actuator to the thruster FMU's thruster pair.

FMI 2.0 co-simulation slave (pythonfmu) of `controllers.reaction_wheel.ReactionWheel`
(one wheel about the paper satellite's single axis; the FMU of a general
satellite's three-axis loop has no wheel).  `fmu.build.build_wheel_fmu`
writes it as flexsat_wheel.fmu.

- input ``torque_command`` (N m): the torque wanted on the body, clipped to
  ``max_torque``; the motor drives the wheel with the opposite torque;
- output ``torque`` (N m): the mean torque on the body over the step from
  the current communication point, -(h_{k+1} - h_k) / dt with h the wheel's
  momentum, computed from the current ``torque_command`` and the wheel's
  speed at that point (direct feed-through, declared in the model
  description): a plant holding it over the step (zero-order hold) receives
  exactly the wheel's angular impulse;
- outputs ``wheel_speed`` (rad/s, relative to the body) and
  ``wheel_momentum`` (N m s, ``wheel_inertia`` times the speed) at the
  current communication point (no feed-through);
- parameters (fixed, SI): ``wheel_inertia``, ``max_torque``, ``max_speed``,
  ``viscous_friction``, ``coulomb_friction``, ``initial_speed``, ``dt``.
  Defaults: the wheel of ``scenarios/closed_loop.py --actuator wheel``
  (ATS-D scale: 2e-3 slug ft^2, 1e-4 ft lb, 600 rad/s, 1e-9 ft lb s/rad,
  1e-7 ft lb) converted to SI with `statespace.units.US`.  Ranges (checked
  at fmi2ExitInitializationMode; a bad one is fmi2Error naming the parameter
  and its range): inertia, torque limit, speed limit, dt > 0; speed limit
  at most `MAX_SPEED` (the scenario's cap); frictions >= 0, Coulomb friction
  below ``max_torque`` (else the motor cannot start the wheel);
  |``initial_speed``| <= ``max_speed``.

The wheel is stepped exactly (`ReactionWheel`: speed and torque limits,
viscous and Coulomb friction, the events within a step in closed form), one
sample ``dt`` per doStep: the communication step must equal ``dt``
(otherwise fmi2Error naming the required step), as the model description
says (``canHandleVariableCommunicationStepSize="false"``, DefaultExperiment
stepSize = the default ``dt``).  The FMU state is the wheel's speed, with
the parameters and inputs; it can be saved, restored and serialized.
"""

import importlib

from pythonfmu import Fmi2Slave


def _bundled(package):
    """`package` as bundled with this FMU (``<package>__<tag>``), or the installed one at build time."""
    tag = __name__.rpartition(".")[2].partition("__")[2]
    top, dot, rest = package.partition(".")
    return importlib.import_module(f"{top}__{tag}{dot}{rest}" if tag else package)


support = _bundled("flexsat_fmu_support")
units = _bundled("statespace.units")
reaction_wheel = _bundled("controllers.reaction_wheel")
Variable = support.Variable

MODEL = "FlexsatWheel"
STEP_TOLERANCE = 1e-9     # relative: |h - dt| <= this * dt
DEFAULT_DT = 0.1          # s: the default sample time (scenarios/closed_loop.py's DT), the DefaultExperiment's stepSize
MAX_SPEED = 1e4           # rad/s: the largest speed limit accepted (scenarios/closed_loop.py's MAX_WHEEL_SPEED)

#: the two units of the wheel that `statespace.signals.FMI_BASE_UNITS` (the plant's, controller's and
#: thruster's units) lacks; added to this FMU's own bundled copy of that table only
WHEEL_UNITS = {"N.m.s": {"kg": 1, "m": 2, "s": -1}, "N.m.s/rad": {"kg": 1, "m": 2, "s": -1, "rad": -1}}
for _name, _exponents in WHEEL_UNITS.items():
    support.UNITS.setdefault(_name, _exponents)

_US = units.US
_TORQUE_SI = _US.n_per_force * _US.m_per_length            # N m per ft lb (also N m s/rad per ft lb s/rad)
_INERTIA_SI = _US.kg_per_mass * _US.m_per_length ** 2      # kg m^2 per slug ft^2

PARAMETERS = ("wheel_inertia", "max_torque", "max_speed", "viscous_friction", "coulomb_friction",
              "initial_speed", "dt")
VARIABLES = (
    Variable("wheel_inertia", "parameter", "spin inertia of the wheel (kg m2; default 2e-3 slug ft^2)",
             unit="kg.m2", start=2e-3 * _INERTIA_SI, minimum=support.POSITIVE),
    Variable("max_torque", "parameter", "motor torque limit: |torque_command| is clipped to it (N m; default "
             "1e-4 ft lb, the thruster pair's torque)", unit="N.m", start=1e-4 * _TORQUE_SI,
             minimum=support.POSITIVE),
    Variable("max_speed", "parameter", f"wheel speed limit, in (0, {MAX_SPEED:g}] (rad/s; default 600)",
             unit="rad/s", start=600.0, minimum=support.POSITIVE, maximum=MAX_SPEED),
    Variable("viscous_friction", "parameter", "viscous friction torque per unit wheel speed (N m s/rad; "
             "default 1e-9 ft lb s/rad)", unit="N.m.s/rad", start=1e-9 * _TORQUE_SI, minimum=0.0),
    Variable("coulomb_friction", "parameter", "Coulomb friction torque, in [0, max_torque) (N m; default "
             "1e-7 ft lb)", unit="N.m", start=1e-7 * _TORQUE_SI, minimum=0.0),
    Variable("initial_speed", "parameter", "wheel speed at the start, in [-max_speed, max_speed] (rad/s)",
             unit="rad/s", start=0.0, minimum=-MAX_SPEED, maximum=MAX_SPEED),
    Variable("dt", "parameter", "sample time of the wheel; the communication step (s)", unit="s",
             start=DEFAULT_DT, minimum=support.POSITIVE),
    Variable("torque_command", "input", "commanded torque on the body (the controller's torque)",
             unit="N.m", start=0.0),
    Variable("torque", "output", "mean torque of the wheel on the body over the step from this communication "
             "point", unit="N.m", depends_on=("torque_command",),
             initial_depends_on=("torque_command",) + PARAMETERS),
    Variable("wheel_speed", "output", "wheel speed relative to the body at this communication point",
             unit="rad/s", initial_depends_on=("initial_speed",)),
    Variable("wheel_momentum", "output", "wheel angular momentum (wheel_inertia times wheel_speed) at this "
             "communication point", unit="N.m.s", initial_depends_on=("wheel_inertia", "initial_speed")),
)


def build_wheel(values):
    """The `ReactionWheel` of parameter `values`; ValueError names a bad one and its range."""
    for name, unit in (("wheel_inertia", "kg m2"), ("max_torque", "N m"), ("dt", "s")):
        support.finite(name, values[name], unit, low=0.0, low_open=True, high=None)
    support.finite("max_speed", values["max_speed"], "rad/s", low=0.0, low_open=True, high=MAX_SPEED,
                   high_open=False)
    support.finite("viscous_friction", values["viscous_friction"], "N m s/rad", low=0.0, high=None)
    support.finite("coulomb_friction", values["coulomb_friction"], "N m", low=0.0, high=values["max_torque"],
                   high_open=True)
    support.finite("initial_speed", values["initial_speed"], "rad/s", low=-values["max_speed"],
                   high=values["max_speed"], high_open=False)
    return reaction_wheel.ReactionWheel(values["wheel_inertia"], values["max_torque"], values["max_speed"],
                                        viscous_friction=values["viscous_friction"],
                                        coulomb_friction=values["coulomb_friction"],
                                        initial_speed_rad_s=values["initial_speed"])


@support.standard_slave(MODEL)
class FlexsatWheel(Fmi2Slave):
    author = "flexsat"
    description = ("Single-axis reaction wheel (torque and speed limits, viscous and Coulomb friction, stepped "
                   "exactly): the alternative actuator to the thruster pair, for the paper's satellite")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.wheel = None               # ReactionWheel of the current parameters
        self.built_from = None
        self.speed = None               # wheel speed (rad/s) at the current communication point
        self.pending = None             # (key, (outputs, speed after the step)) of the last evaluation
        support.init_slave(self, VARIABLES, self._output)

    def to_xml(self, model_options=None):
        """The complete model description (runs at build time)."""
        root = super().to_xml(model_options or {})
        return support.model_description(root, VARIABLES, type(self).description, default_step=DEFAULT_DT)

    @support.guarded()
    def exit_initialization_mode(self):
        support.begin_exit_initialization(self)
        self._build()
        self.speed = self.wheel.initial_speed_rad_s
        self.pending = None
        self.phase = "step"

    @support.guarded(default=lambda t, h: False)
    def do_step(self, current_time, step_size):
        t, h = support.check_step(self, current_time, step_size)
        dt = self.values["dt"]
        if abs(h - dt) > STEP_TOLERANCE * dt:
            raise ValueError(f"fmi2DoStep: communicationStepSize = {h!r} s must equal the wheel's sample "
                             f"time dt = {dt!r} s: each doStep advances exactly one sample")
        _, self.speed = self._evaluate()
        self.pending = None
        self.time = t + h
        return True

    @support.guarded(default=lambda: {"invalid": "the FMU state could not be taken"})
    def _get_fmu_state(self):
        return support.base_state(self, MODEL, wheel=None if self.speed is None else [self.speed])

    @support.guarded()
    def _set_fmu_state(self, state):
        memory = state.get("wheel") if isinstance(state, dict) else None
        if memory is not None:
            memory = support.finite_list("wheel (the wheel speed)", memory, 1)[0]
        support.restore_base(self, state, MODEL)
        self.pending = None
        if memory is None:
            self.speed = None
            return
        self._build()
        if abs(memory) > self.wheel.max_speed_rad_s:
            self.speed = None
            raise ValueError(f"the state's wheel speed {memory!r} rad/s is beyond the speed limit max_speed = "
                             f"{self.wheel.max_speed_rad_s!r} rad/s")
        self.speed = memory

    def _build(self):
        parameters = tuple(self.values[name] for name in PARAMETERS)
        if self.wheel is None or parameters != self.built_from:
            self.wheel = build_wheel(self.values)
            self.built_from = parameters

    def _current_speed(self):
        return self.speed if self.speed is not None else self.wheel.initial_speed_rad_s

    def _evaluate(self):
        """(outputs, speed after the step) of the step from the current point with the current command."""
        self._build()
        speed = self._current_speed()
        key = (self.values["torque_command"], speed, self.built_from)
        if self.pending is not None and self.pending[0] == key:
            return self.pending[1]
        wheel = self.wheel
        wheel.speed_rad_s = speed
        out = wheel.step(self.values["dt"], {"torque_command": self.values["torque_command"]})
        result = ({"torque": float(out["torque"])}, float(out["wheel_speed"]))
        wheel.reset()
        self.pending = (key, result)
        return result

    def _output(self, name):
        if name == "torque":
            return self._evaluate()[0]["torque"]
        self._build()
        speed = self._current_speed()
        return speed if name == "wheel_speed" else self.wheel.inertia * speed
