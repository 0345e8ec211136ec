"""The flexsat thruster FMU: the triangular microthruster disturbance and the control thruster chain.

FMI 2.0 co-simulation slave (pythonfmu) of models of `controllers.thrusters`:

- the disturbance, `TriangularIntensity`: the thrust rises linearly from 0
  to ``peak`` (N) over ``rise_time`` (s), falls back to 0 at ``period`` (s),
  and repeats.  Defaults: the ATS-D microthruster, 1 micropound
  (4.448e-6 N) at the period of the first antisymmetric mode, rising over a
  third of it.  Output ``thruster`` (N) is a function of time only: at each
  communication point t it is the intensity at t, held by the importer over
  the next step (zero-order hold).
- the actuator chain of the controllers issue: input ``torque_command``
  (N m) -> command = saturation(torque_command / max_torque, 1) ->
  `PWPFModulator` (``pwpf_gain``, ``pwpf_time_constant``,
  ``pwpf_on_threshold``, ``pwpf_hysteresis``) -> ``firing`` (-1, 0, +1) ->
  `OnOffThruster` pair (thrust max_torque / lever_arm at ``lever_arm``,
  ``min_on_time``) -> ``torque`` (N m), the mean thruster torque over the
  step.  The outputs of a step are computed from the current
  ``torque_command`` and the state at the start of the step (direct
  feed-through, declared in the model description); ``doStep`` then
  advances the state by one sample: the communication step must equal the
  parameter ``dt`` (otherwise fmi2Error naming the
  required step); the model description says so where importers read it
  (``canHandleVariableCommunicationStepSize="false"``, DefaultExperiment
  stepSize = the default ``dt``).
"""

import importlib

from pythonfmu import Fmi2Slave


def _bundled(package):
    """`package` as bundled with this FMU (``<package>__<tag>``), or the installed one at build time."""
    tag = __name__.rpartition(".")[2].partition("__")[2]
    top, dot, rest = package.partition(".")
    return importlib.import_module(f"{top}__{tag}{dot}{rest}" if tag else package)


support = _bundled("flexsat_fmu_support")
statespace = _bundled("statespace")
units = _bundled("statespace.units")
thrusters = _bundled("controllers.thrusters")
Variable = support.Variable

MODEL = "FlexsatThruster"
STEP_TOLERANCE = 1e-9     # relative: |h - dt| <= this * dt
DEFAULT_DT = 0.1          # s: the default sample time, the DefaultExperiment's stepSize
PARAMETERS = ("peak", "rise_time", "period")
ACTUATOR_PARAMETERS = ("max_torque", "pwpf_gain", "pwpf_time_constant", "pwpf_on_threshold",
                       "pwpf_hysteresis", "min_on_time", "lever_arm", "dt")
_SAT = statespace.Satellite.ats_d().to_si()
_PERIOD = float(statespace.natural_modes(_SAT, 2).period_s[1])
_ARM = 2 * max(_SAT.body_radius, 1e-9)
VARIABLES = (
    Variable("peak", "parameter", "peak thrust (N; default 1 micropound, the ATS-D microthruster)", unit="N",
             start=1e-6 * units.US.n_per_force, minimum=support.POSITIVE),
    Variable("rise_time", "parameter", "time from 0 to the peak, in (0, period) (s)", unit="s",
             start=_PERIOD / 3, minimum=support.POSITIVE),
    Variable("period", "parameter", "period of the triangular wave (s; default the ATS-D first "
             "antisymmetric mode's)", unit="s", start=_PERIOD, minimum=support.POSITIVE),
    Variable("thruster", "output", "thrust at the current communication point (held over the next step)",
             unit="N", initial_depends_on=PARAMETERS),
    Variable("max_torque", "parameter", "torque of the control thruster pair (N m; default 1e-4 ft lb)",
             unit="N.m", start=1e-4 * units.US.n_per_force * units.US.m_per_length, minimum=support.POSITIVE),
    Variable("pwpf_gain", "parameter", "PWPF filter gain Km", unit="1", start=4.5, minimum=support.POSITIVE),
    Variable("pwpf_time_constant", "parameter", "PWPF filter time constant tau (s)", unit="s", start=1.0,
             minimum=support.POSITIVE),
    Variable("pwpf_on_threshold", "parameter", "PWPF trigger on threshold U_on (dead band)", unit="1",
             start=0.45, minimum=support.POSITIVE),
    Variable("pwpf_hysteresis", "parameter", "PWPF trigger hysteresis h in [0, U_on] (off at U_on - h)",
             unit="1", start=0.36, minimum=0.0),
    Variable("min_on_time", "parameter", "minimum on-time of a firing, in [0, dt] (s)", unit="s", start=0.05,
             minimum=0.0),
    Variable("lever_arm", "parameter", "lever arm of the thruster pair (m; default the ATS-D body diameter)",
             unit="m", start=_ARM, minimum=support.POSITIVE),
    Variable("dt", "parameter", "sample time of the actuator chain; the communication step (s)", unit="s",
             start=DEFAULT_DT, minimum=support.POSITIVE),
    Variable("torque_command", "input", "commanded torque on the body (the controller's torque)",
             unit="N.m", start=0.0),
    Variable("torque", "output", "mean torque of the thruster pair over the step from this communication point",
             unit="N.m", depends_on=("torque_command",),
             initial_depends_on=("torque_command",) + ACTUATOR_PARAMETERS),
    Variable("firing", "output", "thruster firing over the step from this communication point: -1, 0 or +1",
             kind="Integer", depends_on=("torque_command",),
             initial_depends_on=("torque_command",) + ACTUATOR_PARAMETERS),
)


def build_intensity(values):
    """The `TriangularIntensity` of parameter `values`; ValueError names a bad one."""
    peak = support.finite("peak", values["peak"], "N", low=0.0, low_open=True, high=None)
    period = support.finite("period", values["period"], "s", low=0.0, low_open=True, high=None)
    rise = support.finite("rise_time", values["rise_time"], "s", low=0.0, low_open=True, high=period)
    return thrusters.TriangularIntensity(peak, rise, period, output="thruster")


def build_actuator(values):
    """(PWPFModulator, OnOffThruster) of parameter `values`; ValueError names a bad one."""
    positive = (("max_torque", "N m"), ("pwpf_gain", "1"), ("pwpf_time_constant", "s"),
                ("pwpf_on_threshold", "1"), ("lever_arm", "m"), ("dt", "s"))
    for name, unit in positive:
        support.finite(name, values[name], unit, low=0.0, low_open=True, high=None)
    support.finite("pwpf_hysteresis", values["pwpf_hysteresis"], "1", low=0.0,
                   high=values["pwpf_on_threshold"], high_open=False)
    support.finite("min_on_time", values["min_on_time"], "s", low=0.0, high=values["dt"], high_open=False)
    modulator = thrusters.PWPFModulator(values["pwpf_gain"], values["pwpf_time_constant"],
                                        values["pwpf_on_threshold"], values["pwpf_hysteresis"])
    pair = thrusters.OnOffThruster(thrust=values["max_torque"] / values["lever_arm"],
                                   min_on_time_s=values["min_on_time"], lever_arm=values["lever_arm"],
                                   sample_time_s=values["dt"], output="torque")
    return modulator, pair


def actuator_state(modulator, pair):
    """The memory of the chain: (filter, trigger output, level, on-time, force, impulse, firings)."""
    return (modulator.filter, modulator.trigger.state, pair.level, pair.on_for, pair.force, pair.impulse,
            pair.firings)


def restore_actuator(modulator, pair, state):
    (modulator.filter, modulator.trigger.state, pair.level, pair.on_for, pair.force, pair.impulse,
     pair.firings) = state


@support.standard_slave(MODEL)
class FlexsatThruster(Fmi2Slave):
    author = "flexsat"
    description = ("Periodic triangular microthruster thrust (Frisch 1968), a function of time, and the "
                   "PWPF-modulated on-off control thruster pair")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.intensity = None
        self.built_from = None
        self.actuator = None            # (PWPFModulator, OnOffThruster)
        self.actuator_from = None
        self.memory = None              # actuator_state at the current communication point
        self.pending = None             # (torque_command, memory) -> (outputs, memory after the step)
        support.init_slave(self, VARIABLES, self._output)

    def to_xml(self, model_options=None):
        """The complete model description (runs at build time)."""
        root = super().to_xml(model_options or {})
        return support.model_description(root, VARIABLES, type(self).description, default_step=DEFAULT_DT)

    @support.guarded()
    def exit_initialization_mode(self):
        support.begin_exit_initialization(self)
        self._build()
        self.actuator[0].reset()
        self.actuator[1].reset()
        self.memory = actuator_state(*self.actuator)
        self.pending = None
        self.phase = "step"

    @support.guarded(default=lambda t, h: False)
    def do_step(self, current_time, step_size):
        t, h = support.check_step(self, current_time, step_size)
        dt = self.values["dt"]
        if abs(h - dt) > STEP_TOLERANCE * dt:
            raise ValueError(f"fmi2DoStep: communicationStepSize = {h!r} s must equal the thruster's sample "
                             f"time dt = {dt!r} s: each doStep advances exactly one sample")
        _, self.memory = self._evaluate()
        self.pending = None
        self.time = t + h
        return True

    @support.guarded(default=lambda: {"invalid": "the FMU state could not be taken"})
    def _get_fmu_state(self):
        return support.base_state(self, MODEL, actuator=None if self.memory is None else list(self.memory))

    @support.guarded()
    def _set_fmu_state(self, state):
        support.restore_base(self, state, MODEL)
        self.pending = None
        memory = state.get("actuator")
        if memory is None:
            self.memory = None
            return
        if not isinstance(memory, list) or len(memory) != 7 or isinstance(memory[6], bool) \
                or not isinstance(memory[6], int):
            raise ValueError("the state's actuator must be a list of 6 finite numbers and the firing count")
        self._build()
        self.memory = tuple(support.finite_list("actuator", memory[:6], 6)) + (memory[6],)

    def _build(self):
        parameters = tuple(self.values[name] for name in PARAMETERS)
        if self.intensity is None or parameters != self.built_from:
            self.intensity = build_intensity(self.values)
            self.built_from = parameters
        parameters = tuple(self.values[name] for name in ACTUATOR_PARAMETERS)
        if self.actuator is None or parameters != self.actuator_from:
            self.actuator = build_actuator(self.values)
            self.actuator_from = parameters

    def _evaluate(self):
        """(outputs, memory after the step) of the step from the current point with the current command."""
        self._build()
        memory = self.memory if self.memory is not None else actuator_state(*self.actuator)
        key = (self.values["torque_command"], memory, self.actuator_from)
        if self.pending is not None and self.pending[0] == key:
            return self.pending[1]
        modulator, pair = self.actuator
        restore_actuator(modulator, pair, memory)
        dt = self.values["dt"]
        command = thrusters.saturation(self.values["torque_command"] / self.values["max_torque"], 1.0)
        firing = modulator.step(dt, {"command": command})["firing"]
        torque = pair.step(dt, {"firing": firing})["torque"]
        result = ({"torque": float(torque), "firing": float(firing)}, actuator_state(modulator, pair))
        restore_actuator(modulator, pair, memory)
        self.pending = (key, result)
        return result

    def _output(self, name):
        if name == "thruster":
            self._build()
            return float(self.intensity.value(self.time))
        return self._evaluate()[0][name]
