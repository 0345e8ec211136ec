"""The flexsat plant FMU: the truncated modal model of a satellite with flexible booms, stepped exactly.

FMI 2.0 co-simulation slave (pythonfmu), built for one satellite (see
`fmu.build.configure_plant`), read at import from the configuration file
``flexsat_plant_satellite.json`` beside this module in the FMU's
resources (none: ATS-D, ``n_modes`` 10, ``zeta`` 1e-3):

- the paper's double-beam satellite (`statespace.Satellite`): its physical
  quantities in SI are parameters (start values: the file's, default
  ATS-D, ``Satellite.ats_d().to_si()``); inputs ``torque`` (N m),
  ``force`` (N), ``thruster`` (N); outputs ``attitude`` (rad), ``rate``
  (rad/s), ``translation`` (m), ``tip_deflection_1``/``_2`` (m),
  ``root_moment_1``/``_2`` (N m), see `statespace.signals`;
- a general satellite (`statespace.GeneralSatellite`, any booms in 3-D):
  its SI description is the file's; no satellite quantity is a parameter;
  inputs and outputs are the three-axis plant's
  (`statespace.general_plant.general_signals`: ``torque_x/_y/_z``,
  ``force_x/_y/_z``, one per thruster; ``attitude_x/_y/_z``,
  ``rate_x/_y/_z``, ``translation_x/_y/_z``, per boom
  ``<boom>_tip_deflection_1/_2``, ``<boom>_root_moment_1/_2`` and
  ``<boom>_root_torque`` where it twists), one scalar variable each, SI.

Both have the parameters ``n_modes`` (flexible modes kept, in frequency
order) and ``zeta`` (their viscous damping ratio).

The plant is built in ``exit_initialization_mode`` with `statespace.plant`
(invalid parameters: an fmi2Error naming the parameter; a general plant's
modes are kept for the last two parameter sets, shared by the instances).
``do_step`` is the exact zero-order-hold update of
`statespace.discretization.zoh_blocks` (the blocks of
`statespace.discretize`), mode by mode, for inputs held over the step,
cached per step size, so one large communication step equals many small
ones.  The outputs are C x (D = 0: no direct feed-through), computed after
each step; the state starts at rest, so the outputs read 0 in
initialization mode.  The FMU state (get/set/serialize) holds the modal
state x, the time, the inputs, the parameters and the phase.

A step whose exact update is not finite is refused with fmi2Error (nothing
changes): a step size so large that e^{A h} or its input integral
overflows (the rigid-body terms grow as h^2), or inputs so large that the
state overflows.  `n_modes` is at most `statespace.limits.MAX_MODES` (a
general satellite: also within the exact solver's bound, `MAX_N_MODES`).
"""

import importlib
import sys
import threading
from collections import OrderedDict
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
signals = _bundled("statespace.signals")
limits = _bundled("statespace.limits")
discretization = _bundled("statespace.discretization")
plant_module = _bundled("statespace.plant")
general_plant = _bundled("statespace.general_plant")
Variable = support.Variable

MODEL = "FlexsatPlant"
CACHE_SIZE = 16          # step sizes whose exact update is kept
PLANT_CACHE_SIZE = 2     # general plants (their modes) kept for new instances

CONFIGURATION_FILE = support.CONFIGURATION_FILE


def _configuration():
    """The configuration file beside this module as a dict, or None (the default ATS-D plant FMU)."""
    path = Path(__file__).with_name(CONFIGURATION_FILE)
    return support.read_configuration(path) if path.is_file() else None


_CONFIGURATION = _configuration() or {"schema": "paper", "satellite": None, "n_modes": 10, "zeta": 1e-3}
DEFAULT_MODES = int(_CONFIGURATION["n_modes"])
DEFAULT_ZETA = float(_CONFIGURATION["zeta"])

if _CONFIGURATION["schema"] == "general":
    #: the general satellite (SI) whose plant this FMU steps; None: the paper's satellite of the parameters
    GENERAL_SATELLITE = statespace.GeneralSatellite.from_mapping(_CONFIGURATION["satellite"],
                                                                 source=f"resources/{CONFIGURATION_FILE}")
    SATELLITE = GENERAL_SATELLITE
    SATELLITE_PARAMETERS = ()
    # the exact solver's bound (general_plant's helper; without it the plant refuses a count past it)
    _most = getattr(general_plant, "_most_modes", None)
    MAX_N_MODES = limits.MAX_MODES if _most is None else min(limits.MAX_MODES, _most(GENERAL_SATELLITE))
    _inputs, _outputs = general_plant.general_signals(GENERAL_SATELLITE)
    INPUTS = {name: (signals.unit_of_kind(kind, "SI").replace(" ", "."), text)
              for name, (kind, text) in _inputs.items()}
    OUTPUTS = {name: (signals.unit_of_kind(kind, "SI").replace(" ", "."), text)
               for name, (kind, text) in _outputs.items()}
    _booms = len(GENERAL_SATELLITE.booms)
    DESCRIPTION = (f"Truncated three-axis modal model of the satellite {GENERAL_SATELLITE.name!r} (a rigid body "
                   f"with {_booms} flexible boom{'s' if _booms != 1 else ''} in 3-D, described in "
                   f"resources/{CONFIGURATION_FILE}), exact zero-order-hold steps")
    _DEFAULTS_FROM = None
else:
    GENERAL_SATELLITE = None
    SATELLITE = (statespace.Satellite(**_CONFIGURATION["satellite"]) if _CONFIGURATION["satellite"] is not None
                 else statespace.Satellite.ats_d().to_si())
    SATELLITE_PARAMETERS = signals.SATELLITE_QUANTITIES
    MAX_N_MODES = limits.MAX_MODES
    INPUTS = {name: (signals.fmi_unit(name), signals.signal_description(name)) for name in signals.INPUTS}
    OUTPUTS = {name: (signals.fmi_unit(name), signals.signal_description(name)) for name in signals.OUTPUTS}
    DESCRIPTION = "Truncated modal model of a satellite with two flexible booms, exact zero-order-hold steps"
    _DEFAULTS_FROM = "ATS-D" if _CONFIGURATION["satellite"] is None else repr(SATELLITE.name)

#: the satellite quantities that must be > 0 (`statespace.Satellite`); the others must be >= 0
POSITIVE_QUANTITIES = ("boom_length", "boom_mass_per_length", "boom_bending_stiffness")
MAX_MODES = MAX_N_MODES          # flexible modes the FMU accepts (the project's bound on a plant)
INPUT_NAMES = tuple(INPUTS)
OUTPUT_NAMES = tuple(OUTPUTS)

VARIABLES = (
    *(Variable(name, "parameter", f"{text} ({unit.replace('.', ' ')}; default {_DEFAULTS_FROM})", unit=unit,
               start=getattr(SATELLITE, name), minimum=support.POSITIVE if name in POSITIVE_QUANTITIES else 0.0)
      for name, unit, text in SATELLITE_PARAMETERS),
    Variable("n_modes", "parameter", "number of flexible modes kept, in frequency order (1 .. "
             f"{MAX_N_MODES})", kind="Integer", start=DEFAULT_MODES, minimum=1, maximum=MAX_N_MODES),
    Variable("zeta", "parameter", "viscous damping ratio of every flexible mode, in [0, 1)", unit="1",
             start=DEFAULT_ZETA, minimum=0.0, maximum=support.BELOW_ONE),
    *(Variable(name, "input", f"{text} (held over each step)", unit=unit, start=0.0)
      for name, (unit, text) in INPUTS.items()),
    *(Variable(name, "output", text, unit=unit) for name, (unit, text) in OUTPUTS.items()),
)
PARAMETER_NAMES = tuple(v.name for v in VARIABLES if v.causality == "parameter")

_PLANTS = OrderedDict()          # (n_modes, zeta) -> the general plant
_PLANTS_LOCK = threading.Lock()


def _general(n_modes, zeta):
    """The plant of GENERAL_SATELLITE (shared by the instances: it is only read)."""
    key = (n_modes, zeta)
    with _PLANTS_LOCK:
        found = _PLANTS.get(key)
        if found is not None:
            _PLANTS.move_to_end(key)
            return found
    found = statespace.plant(GENERAL_SATELLITE, modes=n_modes, zeta=zeta)
    with _PLANTS_LOCK:
        _PLANTS[key] = found
        while len(_PLANTS) > PLANT_CACHE_SIZE:
            _PLANTS.popitem(last=False)
    return found


def build_plant(values):
    """The continuous plant (`control.StateSpace`) for parameter `values`; ValueError names a bad one."""
    n_modes = values["n_modes"]
    if isinstance(n_modes, bool) or int(n_modes) != n_modes or not 1 <= n_modes <= MAX_N_MODES:
        bound = "" if MAX_N_MODES == limits.MAX_MODES else \
            f"; this satellite's exact solver takes at most {MAX_N_MODES}"
        raise ValueError(f"n_modes = {n_modes!r} is out of range: accepted range is 1 .. {MAX_N_MODES} "
                         f"flexible modes (an integer{bound})")
    zeta = support.finite("zeta", values["zeta"], "1", low=0.0, high=1.0)
    if GENERAL_SATELLITE is not None:
        return _general(int(n_modes), zeta)
    satellite = statespace.Satellite(units="SI", name="FMU satellite",
                                     **{name: float(values[name]) for name, _, _ in SATELLITE_PARAMETERS})
    return statespace.plant(satellite, modes=int(n_modes), zeta=zeta)


@support.standard_slave(MODEL)
class FlexsatPlant(Fmi2Slave):
    author = "flexsat"
    description = DESCRIPTION

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.system = None              # continuous plant, built at exit_initialization_mode
        self.built_from = None          # the parameter values it was built from
        self.c = None
        self.x = None                   # modal state (q_j, dq_j/dt pairs), None before initialization
        self.y = np.zeros(len(OUTPUT_NAMES))
        self._cache = OrderedDict()     # step size (s) -> the modal update over it (see step_matrices)
        self._modal = None              # (omega, zeta, B on the velocities) of the plant
        self._output_index = {name: k for k, name in enumerate(OUTPUT_NAMES)}
        support.init_slave(self, VARIABLES, self._output)

    def to_xml(self, model_options=None):
        """The complete model description (runs at build time)."""
        root = super().to_xml(model_options or {})
        return support.model_description(root, VARIABLES, type(self).description, default_step=0.1)

    @support.guarded()
    def exit_initialization_mode(self):
        support.begin_exit_initialization(self)
        self._build()
        self.x = np.zeros(self.system.nstates)
        self.y = self.c @ self.x
        self.phase = "step"

    @support.guarded(default=lambda t, h: False)
    def do_step(self, current_time, step_size):
        t, h = support.check_step(self, current_time, step_size)
        phi, gamma_b_position, gamma_b_velocity = self.step_matrices(h)
        u = np.array([self.values[name] for name in INPUT_NAMES])
        q, v = self.x[0::2], self.x[1::2]
        x = np.empty_like(self.x)
        with np.errstate(over="ignore", invalid="ignore"):      # checked below
            # mode by mode (cost and memory linear in the modes, as statespace.ModalStepper)
            x[0::2] = phi[:, 0, 0] * q + phi[:, 0, 1] * v + gamma_b_position @ u
            x[1::2] = phi[:, 1, 0] * q + phi[:, 1, 1] * v + gamma_b_velocity @ u
            y = self.c @ x
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
            inputs = ", ".join(f"{name} = {self.values[name]!r}" for name in INPUT_NAMES)
            raise ValueError(f"fmi2DoStep: the state overflows over the step of {h!r} s with the inputs "
                             f"{inputs}: the exact response is not finite (step not taken)")
        self.x, self.y = x, y
        self.time = t + h
        return True

    @support.guarded(default=lambda: {"invalid": "the FMU state could not be taken"})
    def _get_fmu_state(self):
        return support.base_state(self, MODEL, x=None if self.x is None else self.x.tolist())

    @support.guarded()
    def _set_fmu_state(self, state):
        support.restore_base(self, state, MODEL)
        if state["x"] is None:
            self.x = None
            self.y = np.zeros(len(OUTPUT_NAMES))
            return
        self._build()
        x = np.array(support.finite_list(f"x (the plant's {self.system.nstates} modal states)", state["x"],
                                         self.system.nstates))
        self.x = x
        self.y = self.c @ self.x

    def _build(self):
        parameters = tuple(self.values[name] for name in PARAMETER_NAMES)
        if self.system is not None and parameters == self.built_from:
            return
        self.system = build_plant(self.values)
        self.built_from = parameters
        self.c = np.ascontiguousarray(self.system.C, dtype=float)
        omega, zeta = plant_module.modal_parameters(self.system)
        self._modal = (omega, zeta, np.asarray(self.system.B, dtype=float)[1::2])
        self._cache.clear()

    def step_matrices(self, h):
        """The exact zero-order-hold update over `h` of each mode (cached per h).

        Returns (phi, gamma b on q, gamma b on dq/dt) of
        `statespace.discretization.zoh_blocks`, shapes (n, 2, 2), (n, inputs),
        (n, inputs): memory linear in the modes, where the dense e^{A h} of
        2000 modes would take 128 MB per step size.  ValueError names the
        step size if they are not finite.
        """
        found = self._cache.get(h)
        if found is None:
            omega, zeta, b = self._modal
            try:
                phi, gamma = discretization.zoh_blocks(omega, zeta, h)
                found = (phi, gamma[:, 0:1] * b, gamma[:, 1:2] * b)
                problem = None if all(np.all(np.isfinite(part)) for part in found) \
                    else "its input integral is not finite"
            except ValueError as error:             # zoh_blocks refuses an overflowing step
                problem = str(error)
            if problem is not None:
                raise ValueError(f"fmi2DoStep: communicationStepSize = {h!r} s is too large: the exact "
                                 f"discretization over it overflows ({problem}); accepted range is (0, about "
                                 f"{self.largest_step():.3g}) s")
            self._cache[h] = found
            if len(self._cache) > CACHE_SIZE:
                self._cache.popitem(last=False)
        else:
            self._cache.move_to_end(h)
        return found

    def largest_step(self):
        """About the largest step whose discretization is finite: the rigid-body terms h^2 and h^2/2 b.

        The flexible modes' terms stay bounded (their growth is w h, which
        overflows only beyond 1e300 s).
        """
        b = float(np.max(np.abs(np.asarray(self.system.B, dtype=float))))
        big = sys.float_info.max
        return float(min(np.sqrt(big), np.sqrt(2.0) * np.sqrt(big / max(b, 1e-300))))

    def _output(self, name):
        return float(self.y[self._output_index[name]])
