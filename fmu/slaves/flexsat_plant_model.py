"""The flexsat plant FMU: the truncated modal model of a double-beam satellite, stepped exactly.

FMI 2.0 co-simulation slave (pythonfmu).  Parameters are the satellite's
physical quantities in SI (defaults: ATS-D, ``Satellite.ats_d().to_si()``),
the number of flexible modes ``n_modes`` (default 10) and their viscous
damping ratio ``zeta`` (default 1e-3).  Inputs ``torque`` (N m), ``force``
(N), ``thruster`` (N); outputs ``attitude`` (rad), ``rate`` (rad/s),
``translation`` (m), ``tip_deflection_1``/``_2`` (m), ``root_moment_1``/``_2``
(N m), see `statespace.signals`.

The plant is built in ``exit_initialization_mode`` with `statespace.plant`
(invalid parameters: an fmi2Error naming the parameter).  ``do_step`` is the
exact zero-order-hold update of `statespace.discretization.zoh_blocks` (the
blocks of `statespace.discretize`), mode by mode, for inputs held over the
step, cached per step size, so one large communication step equals many
small ones.  The outputs are C x (D = 0: no direct feed-through), computed
after each step; the state starts at rest, so the outputs read 0 in
initialization mode.  The FMU state (get/set/serialize) holds the modal
state x, the time, the inputs, the parameters and the phase.

A step whose exact update is not finite is refused with fmi2Error (nothing
changes): a step size so large that e^{A h} or its input integral
overflows (the rigid-body terms grow as h^2), or inputs so large that the
state overflows.  `n_modes` is at most `statespace.limits.MAX_MODES`.
"""

import importlib
import sys
from collections import OrderedDict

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
Variable = support.Variable

MODEL = "FlexsatPlant"
MAX_MODES = limits.MAX_MODES    # flexible modes the FMU accepts (the project's bound on a plant)
CACHE_SIZE = 16          # step sizes whose exact update is kept

_ATS_D = statespace.Satellite.ats_d().to_si()
SATELLITE_PARAMETERS = signals.SATELLITE_QUANTITIES
INPUT_NAMES = tuple(signals.INPUTS)
OUTPUT_NAMES = tuple(signals.OUTPUTS)

VARIABLES = (
    *(Variable(name, "parameter", f"{text} ({unit.replace('.', ' ')}; default ATS-D)", unit=unit,
               start=getattr(_ATS_D, name), minimum=0.0)
      for name, unit, text in SATELLITE_PARAMETERS),
    Variable("n_modes", "parameter", "number of flexible modes kept, in frequency order (1 .. "
             f"{MAX_MODES})", kind="Integer", start=10, minimum=1, maximum=MAX_MODES),
    Variable("zeta", "parameter", "viscous damping ratio of every flexible mode, in [0, 1)", unit="1",
             start=1e-3, minimum=0.0),
    *(Variable(name, "input", signals.signal_description(name) + " (held over each step)",
               unit=signals.fmi_unit(name), start=0.0)
      for name in INPUT_NAMES),
    *(Variable(name, "output", signals.signal_description(name),
               unit=signals.fmi_unit(name))
      for name in OUTPUT_NAMES),
)
PARAMETER_NAMES = tuple(v.name for v in VARIABLES if v.causality == "parameter")


def build_plant(values):
    """The continuous plant (`control.StateSpace`) for parameter `values`; ValueError names a bad one."""
    n_modes = values["n_modes"]
    if isinstance(n_modes, bool) or int(n_modes) != n_modes or not 1 <= n_modes <= MAX_MODES:
        raise ValueError(f"n_modes = {n_modes!r} is out of range: accepted range is 1 .. {MAX_MODES} "
                         f"flexible modes (an integer)")
    zeta = support.finite("zeta", values["zeta"], "1", low=0.0, high=1.0)
    satellite = statespace.Satellite(units="SI", name="FMU satellite",
                                     **{name: float(values[name]) for name, _, _ in SATELLITE_PARAMETERS})
    return statespace.plant(satellite, modes=int(n_modes), zeta=zeta)


@support.standard_slave(MODEL)
class FlexsatPlant(Fmi2Slave):
    author = "flexsat"
    description = "Truncated modal model of a satellite with two flexible booms, exact zero-order-hold steps"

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
