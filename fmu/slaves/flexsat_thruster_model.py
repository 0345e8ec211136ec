"""The flexsat thruster FMU: Frisch's periodic triangular microthruster disturbance.

FMI 2.0 co-simulation slave (pythonfmu) of `controllers.thrusters.TriangularIntensity`:
the thrust rises linearly from 0 to ``peak`` (N) over ``rise_time`` (s), falls
back to 0 at ``period`` (s), and repeats.  Defaults: the ATS-D
microthruster, 1 micropound (4.448e-6 N) at the period of the first
antisymmetric mode, rising over a third of it.  Output ``thruster`` (N) is a
function of time only: at each communication point t it is the intensity at
t, held by the importer over the next step (zero-order hold).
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
PARAMETERS = ("peak", "rise_time", "period")
_PERIOD = float(statespace.natural_modes(statespace.Satellite.ats_d().to_si(), 2).period_s[1])
VARIABLES = (
    Variable("peak", "parameter", "peak thrust (N; default 1 micropound, the ATS-D microthruster)", unit="N",
             start=1e-6 * units.US.n_per_force, minimum=0.0),
    Variable("rise_time", "parameter", "time from 0 to the peak, in (0, period) (s)", unit="s",
             start=_PERIOD / 3, minimum=0.0),
    Variable("period", "parameter", "period of the triangular wave (s; default the ATS-D first "
             "antisymmetric mode's)", unit="s", start=_PERIOD, minimum=0.0),
    Variable("thruster", "output", "thrust at the current communication point (held over the next step)",
             unit="N", initial_depends_on=PARAMETERS),
)


def build_intensity(values):
    """The `TriangularIntensity` of parameter `values`; ValueError names a bad one."""
    peak = support.finite("peak", values["peak"], "N", low=0.0, low_open=True, high=None)
    period = support.finite("period", values["period"], "s", low=0.0, low_open=True, high=None)
    rise = support.finite("rise_time", values["rise_time"], "s", low=0.0, low_open=True, high=period)
    return thrusters.TriangularIntensity(peak, rise, period, output="thruster")


@support.standard_slave(MODEL)
class FlexsatThruster(Fmi2Slave):
    author = "flexsat"
    description = "Periodic triangular microthruster thrust (Frisch 1968), a function of time"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.intensity = None
        self.built_from = None
        support.init_slave(self, VARIABLES, self._output)

    def to_xml(self, model_options=None):
        """The complete model description (runs at build time)."""
        root = super().to_xml(model_options or {})
        return support.model_description(root, VARIABLES, type(self).description, default_step=0.1)

    @support.guarded()
    def exit_initialization_mode(self):
        support.refuse_in_error(self, "exit initialization mode")
        self._build()
        self.phase = "step"

    @support.guarded(default=lambda t, h: False)
    def do_step(self, current_time, step_size):
        support.require_step_phase(self)
        h = support.finite("communicationStepSize", step_size, "s", low=0.0, low_open=True, high=None)
        self.time = float(current_time) + h
        return True

    @support.guarded(default=lambda: {"invalid": "the FMU state could not be taken"})
    def _get_fmu_state(self):
        return support.base_state(self, MODEL)

    @support.guarded()
    def _set_fmu_state(self, state):
        support.restore_base(self, state, MODEL)

    def _build(self):
        parameters = tuple(self.values[name] for name in PARAMETERS)
        if self.intensity is None or parameters != self.built_from:
            self.intensity = build_intensity(self.values)
            self.built_from = parameters

    def _output(self, name):
        self._build()
        return float(self.intensity.value(self.time))
