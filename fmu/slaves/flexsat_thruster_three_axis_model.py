"""The flexsat thruster FMU of a general satellite: thruster selection, PWPF and on-off thrusters per jet.

FMI 2.0 co-simulation slave (pythonfmu).  `fmu.build` stages this file as
the thruster FMU's model (``flexsat_thruster_model__<tag>``) when the FMUs
are built for a general satellite (``--satellite F.toml`` with ``[[boom]]``
tables); the thrusters -- name, point of application on the undeformed
satellite (`statespace.Thruster.point`), direction, rated thrust -- and the
centre of mass the torques are taken about are those of the satellite
described (SI) in the configuration file ``flexsat_plant_satellite.json``
beside this module in the FMU's resources, the plant FMU's own
(`fmu.build.PlantConfiguration`).

The chain is `controllers.thruster_selection.thruster_chain`, stepped as
`controllers.closed_loop.ClosedLoop` steps it (``scenarios/three_axis.py``):
input ``torque_command_x``/``_y``/``_z`` (N m) -> `ThrusterSelection`
(minimum-effort non-negative forces for the commanded torque, each clipped
to its thrust) -> per thruster ``<name>``: `TorqueCommand` (force command /
thrust) -> `OneSidedPWPFModulator` (``pwpf_gain``, ``pwpf_time_constant``,
``pwpf_on_threshold``, ``pwpf_hysteresis``) -> ``<name>_firing`` (0 or 1)
-> `OnOffThruster` (``min_on_time``) -> ``<name>`` (N), the mean force of
the thruster along its direction over the step: the plant FMU's input of
that thruster.  Also ``side_force_x``/``_y``/``_z`` (N), the net force of
the selected force commands (the side effect on translation).

The outputs of a step are computed from the current torque command and
the state at the start of the step (direct feed-through, declared in the
model description); ``doStep`` then advances the state by one sample: the
communication step must equal the parameter ``dt`` (otherwise fmi2Error).
Defaults: PWPF 4.5 / 1 s / 0.45 / 0.36, minimum on-time 0.02 s, dt 0.1 s
(``scenarios/three_axis.py``).  A bad parameter is an fmi2Error naming it,
at ``fmi2ExitInitializationMode``.
"""

import importlib
from pathlib import Path

from pythonfmu import Fmi2Slave


def _bundled(package):
    """`package` as bundled with this FMU (``<package>__<tag>``), or the installed one at build time."""
    tag = __name__.rpartition(".")[2].partition("__")[2]
    top, dot, rest = package.partition(".")
    return importlib.import_module(f"{top}__{tag}{dot}{rest}" if tag else package)


support = _bundled("flexsat_fmu_support")
statespace = _bundled("statespace")
selection_module = _bundled("controllers.thruster_selection")
Variable = support.Variable

MODEL = "FlexsatThruster"
STEP_TOLERANCE = 1e-9     # relative: |h - dt| <= this * dt
DEFAULT_DT = 0.1          # s

CONFIGURATION_FILE = support.CONFIGURATION_FILE


def read_satellite(path):
    """The general satellite (SI) of the configuration file at `path`; ValueError if it is not one."""
    return support.read_general_satellite(path, statespace)


def thruster_selection(satellite):
    """The `ThrusterSelection` of the thrusters of `satellite` about its centre of mass (as scenarios/three_axis.py)."""
    return selection_module.ThrusterSelection.from_satellite(satellite)


SATELLITE = read_satellite(Path(__file__).with_name(CONFIGURATION_FILE))
NAMES = tuple(thruster_selection(SATELLITE).names)     # checked here: the thrusters give torque about every axis
AXES = ("x", "y", "z")
COMMANDS = tuple(f"torque_command_{a}" for a in AXES)
FIRINGS = tuple(f"{name}_firing" for name in NAMES)
SIDE_FORCES = tuple(f"side_force_{a}" for a in AXES)
PARAMETERS = ("pwpf_gain", "pwpf_time_constant", "pwpf_on_threshold", "pwpf_hysteresis", "min_on_time", "dt")
_FEED_THROUGH = dict(depends_on=COMMANDS, initial_depends_on=COMMANDS + PARAMETERS)
VARIABLES = (
    Variable("pwpf_gain", "parameter", "PWPF filter gain Km of each thruster's modulator", unit="1", start=4.5,
             minimum=support.POSITIVE),
    Variable("pwpf_time_constant", "parameter", "PWPF filter time constant tau (s)", unit="s", start=1.0,
             minimum=support.POSITIVE),
    Variable("pwpf_on_threshold", "parameter", "PWPF trigger on threshold U_on (dead band)", unit="1",
             start=0.45, minimum=support.POSITIVE),
    Variable("pwpf_hysteresis", "parameter", "PWPF trigger hysteresis h in [0, U_on] (off at U_on - h)",
             unit="1", start=0.36, minimum=0.0),
    Variable("min_on_time", "parameter", "minimum on-time of a firing, in [0, dt] (s)", unit="s", start=0.02,
             minimum=0.0),
    Variable("dt", "parameter", "sample time of the thruster chain; the communication step (s)", unit="s",
             start=DEFAULT_DT, minimum=support.POSITIVE),
    *(Variable(name, "input", f"commanded torque about body axis {a} (the controller's)", unit="N.m", start=0.0)
      for name, a in zip(COMMANDS, AXES)),
    *(Variable(t.name, "output", f"mean force of thruster {t.name!r} along its direction over the step from "
               f"this communication point (rated {t.thrust:g} N)", unit="N", **_FEED_THROUGH)
      for t in SATELLITE.thrusters),
    *(Variable(name, "output", f"firing of thruster {t.name!r} over the step from this communication point: "
               f"0 or 1", kind="Integer", **_FEED_THROUGH) for name, t in zip(FIRINGS, SATELLITE.thrusters)),
    *(Variable(name, "output", f"net force along body axis {a} of the selected force commands (before "
               f"modulation)", unit="N", **_FEED_THROUGH) for name, a in zip(SIDE_FORCES, AXES)),
)
OUTPUTS = tuple(v.name for v in VARIABLES if v.causality == "output")


def build_chain(values):
    """The blocks of `thruster_chain` for parameter `values` (the selection first); ValueError names a bad one."""
    for name, unit in (("pwpf_gain", "1"), ("pwpf_time_constant", "s"), ("pwpf_on_threshold", "1"), ("dt", "s")):
        support.finite(name, values[name], unit, low=0.0, low_open=True, high=None)
    support.finite("pwpf_hysteresis", values["pwpf_hysteresis"], "1", low=0.0,
                   high=values["pwpf_on_threshold"], high_open=False)
    support.finite("min_on_time", values["min_on_time"], "s", low=0.0, high=values["dt"], high_open=False)
    # a selection of its own (it keeps scratch arrays): instances never share a mutable block
    return selection_module.thruster_chain(thruster_selection(SATELLITE), values["pwpf_gain"],
                                           values["pwpf_time_constant"], values["pwpf_on_threshold"],
                                           values["pwpf_hysteresis"], min_on_time_s=values["min_on_time"],
                                           sample_time_s=values["dt"])


def _jets(chain):
    """(modulator, on-off thruster) of each thruster, in order (the chain: selection, then 3 blocks each)."""
    return [(chain[2 + 3 * k], chain[3 + 3 * k]) for k in range(len(NAMES))]


def chain_state(chain):
    """The memory of the chain: per thruster (filter, trigger output, level, on-time, force, impulse, firings)."""
    return tuple((m.filter, m.trigger.state, t.level, t.on_for, t.force, t.impulse, t.firings)
                 for m, t in _jets(chain))


def restore_chain(chain, state):
    for (m, t), memory in zip(_jets(chain), state):
        m.filter, m.trigger.state, t.level, t.on_for, t.force, t.impulse, t.firings = memory


@support.standard_slave(MODEL)
class FlexsatThruster(Fmi2Slave):
    author = "flexsat"
    description = (f"Thruster selection, one-sided PWPF modulators and on-off thrusters of the {len(NAMES)} "
                   f"thrusters of the satellite {SATELLITE.name!r}")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.chain = None               # the blocks of thruster_chain
        self.chain_from = None          # the parameter values it was built from
        self.memory = None              # chain_state at the current communication point
        self._memory_version = 0                # changes with the memory (the key of `pending`)
        self.pending = None             # (key, (outputs, memory after the step))
        support.init_slave(self, VARIABLES, self._output)

    def to_xml(self, model_options=None):
        """The complete model description (runs at build time)."""
        root = super().to_xml(model_options or {})
        return support.model_description(root, VARIABLES, type(self).description, default_step=DEFAULT_DT)

    @support.guarded()
    def exit_initialization_mode(self):
        support.begin_exit_initialization(self)
        self._build()
        for block in self.chain:
            if hasattr(block, "reset"):
                block.reset()
        self._remember(chain_state(self.chain))
        self.phase = "step"

    @support.guarded(default=lambda t, h: False)
    def do_step(self, current_time, step_size):
        t, h = support.check_step(self, current_time, step_size)
        dt = self.values["dt"]
        if abs(h - dt) > STEP_TOLERANCE * dt:
            raise ValueError(f"fmi2DoStep: communicationStepSize = {h!r} s must equal the thruster chain's "
                             f"sample time dt = {dt!r} s: each doStep advances exactly one sample")
        _, memory = self._evaluate()
        self._remember(memory)
        self.time = t + h
        return True

    @support.guarded(default=lambda: {"invalid": "the FMU state could not be taken"})
    def _get_fmu_state(self):
        return support.base_state(self, MODEL, chain=None if self.memory is None else [list(m) for m in self.memory])

    @support.guarded()
    def _set_fmu_state(self, state):
        support.restore_base(self, state, MODEL)
        memory = state.get("chain")
        if memory is None:
            self._remember(None)
            return
        if not isinstance(memory, list) or len(memory) != len(NAMES) or not all(
                isinstance(m, list) and len(m) == 7 and isinstance(m[6], int) and not isinstance(m[6], bool)
                for m in memory):
            raise ValueError(f"the state's chain must be a list of {len(NAMES)} lists (one per thruster) of 6 "
                             f"finite numbers and the firing count")
        self._build()
        self._remember(tuple(tuple(support.finite_list("chain", m[:6], 6)) + (m[6],) for m in memory))

    def _remember(self, memory):
        self.memory = memory
        self._memory_version += 1
        self.pending = None

    def _build(self):
        parameters = tuple(self.values[name] for name in PARAMETERS)
        if self.chain is None or parameters != self.chain_from:
            self.chain = build_chain(self.values)
            self.chain_from = parameters
            self.pending = None

    def _evaluate(self):
        """(outputs, memory after the step) of the step from the current point with the current command."""
        self._build()
        command = tuple(self.values[name] for name in COMMANDS)
        key = (command, self._memory_version, self.chain_from)
        if self.pending is not None and self.pending[0] == key:
            return self.pending[1]
        chain = self.chain
        memory = self.memory if self.memory is not None else chain_state(chain)
        restore_chain(chain, memory)
        dt = self.values["dt"]
        # as ClosedLoop steps the blocks: each reads the signals written before it
        signals = dict(zip(COMMANDS, command))
        for block in chain:
            signals.update(block.step(dt, signals))
        outputs = {name: float(signals[name]) for name in OUTPUTS}
        result = (outputs, chain_state(chain))
        restore_chain(chain, memory)
        self.pending = (key, result)
        return result

    def _output(self, name):
        return self._evaluate()[0][name]
