"""What the three flexsat FMU slaves share: variable tables, model description, errors, state.

Each FMU carries a copy of this module as ``flexsat_fmu_support__<tag>``
(see `fmu.build`); the slave scripts import it, like the project packages,
through their ``_bundled`` function.

- `Variable`: one row of a slave's variable table (name, causality, unit,
  description, start, direct dependencies); `register` turns the table into
  pythonfmu variables with checked setters.
- `model_description`: rewrites pythonfmu's modelDescription.xml so that it
  is complete: ``UnitDefinitions``, a unit on every Real, ``initial``,
  start values written to round trip exactly (``repr``), ``min`` bounds,
  ``ModelStructure`` with ``Outputs`` (with ``dependencies``: only real
  direct feed-through is listed) and ``InitialUnknowns``.
- Errors: `guarded` wraps a slave method so that any exception becomes a
  message logged with status fmi2Error naming the cause, the instance enters
  an error state, and the call returns normally.  The FMU's binary (the
  status shim, `fmu/shim/status_shim.c`) then returns fmi2Error for that
  call.  No Python exception ever reaches pythonfmu, which would report
  fmi2Fatal.
- State: `encode_state` / `decode_state` serialize an FMU state as JSON
  (floats written with ``repr``, so they round trip bit for bit).
"""

import functools
import importlib
import json
import math
import sys
from dataclasses import dataclass
from xml.etree.ElementTree import Element, SubElement

from pythonfmu.enums import Fmi2Causality, Fmi2Status, Fmi2Variability
from pythonfmu.variables import Integer, Real

#: the project's signal definitions, from the statespace package bundled with this FMU
#: (``statespace__<tag>``, the tag of this module's own name), or the installed one at build time
_TAG = __name__.partition("__")[2]
signals = importlib.import_module(f"statespace__{_TAG}.signals" if _TAG else "statespace.signals")

#: unit name -> exponents of the SI base units (FMI 2.0 BaseUnit attributes): one table for every FMU
UNITS = signals.FMI_BASE_UNITS

STATE_FORMAT = "flexsat-fmu-state"

#: references to the FMI entry modules' namespaces, one per re-execution of their body by pythonfmu
#: 0.7.0, which releases one reference it never took each time (see fmu/slaves/flexsat_plant.py)
PYTHONFMU_RELEASED_REFERENCES = []
STATE_VERSION = 1


def tidy_sys_path(resources):
    """Remove the duplicates of `resources` that pythonfmu adds to sys.path on every instantiation."""
    if resources and sys.path.count(resources) > 1:
        first = sys.path.index(resources)
        sys.path[:] = [p for i, p in enumerate(sys.path) if p != resources or i == first]


@dataclass(frozen=True)
class Variable:
    """One FMU variable.

    Attributes
    ----------
    name : str
    causality : {"parameter", "input", "output"}
    description : str
    unit : str or None
        A key of `UNITS` (Real variables); None for Integer.
    start : float or int, optional
        Parameters and inputs.
    kind : {"Real", "Integer"}
    minimum : float, optional
        Inclusive lower bound written as ``min`` (a necessary condition; the
        slave checks the exact range and reports an error naming the variable).
    depends_on : tuple of str
        Outputs: the inputs with direct feed-through (empty when D = 0).
    initial_depends_on : tuple of str
        Outputs: the inputs and parameters the output depends on in
        initialization mode (``InitialUnknowns``).
    """

    name: str
    causality: str
    description: str
    unit: str = None
    start: object = None
    kind: str = "Real"
    minimum: float = None
    depends_on: tuple = ()
    initial_depends_on: tuple = ()

    @property
    def variability(self):
        return "fixed" if self.causality == "parameter" else "continuous"


def register(slave, table, values, output_getter):
    """Register the variables of `table` on `slave` (value references in table order).

    Parameters and inputs read and write ``values[name]``; outputs call
    ``output_getter(name)``.  A fixed parameter set after initialization is
    refused with an error naming it.
    """
    for var in table:
        if var.causality == "output":
            getter = functools.partial(output_getter, var.name)
            setter = None
        else:
            getter = functools.partial(values.__getitem__, var.name)
            setter = functools.partial(_set_checked, slave, var, values)
        cls = Integer if var.kind == "Integer" else Real
        slave.register_variable(cls(var.name, causality=getattr(Fmi2Causality, var.causality),
                                    variability=getattr(Fmi2Variability, var.variability),
                                    description=var.description, getter=getter, setter=setter))


def _set_checked(slave, var, values, value):
    if var.causality == "parameter" and slave.phase not in ("instantiated", "initialization"):
        raise ValueError(f"{var.name} is a fixed parameter: it cannot be set after initialization "
                         f"(phase {slave.phase!r}); free or reset the instance to change it")
    values[var.name] = int(value) if var.kind == "Integer" else float(value)


def _number(value):
    return repr(float(value)) if not isinstance(value, int) else str(value)


def model_description(root, table, description, default_step=None):
    """Complete pythonfmu's model description `root` (an Element) from the variable `table`."""
    root.set("description", description)
    for tag in ("ModelVariables", "ModelStructure", "UnitDefinitions", "DefaultExperiment"):
        for node in root.findall(tag):
            root.remove(node)
    used = sorted({v.unit for v in table if v.unit is not None})
    units = Element("UnitDefinitions")
    for name in used:
        unit = SubElement(units, "Unit", name=name)
        SubElement(unit, "BaseUnit", {k: str(e) for k, e in UNITS[name].items()})
    children = list(root)
    after = next(i for i, node in enumerate(children) if node.tag == "CoSimulation") + 1
    root.insert(after, units)
    position = [node.tag for node in root].index("LogCategories") + 1 \
        if root.find("LogCategories") is not None else after + 1
    experiment = Element("DefaultExperiment", startTime="0.0")
    if default_step is not None:
        experiment.set("stepSize", _number(default_step))
    root.insert(position, experiment)

    variables = SubElement(root, "ModelVariables")
    index = {}
    for k, var in enumerate(table):
        index[var.name] = k + 1
        attributes = {"name": var.name, "valueReference": str(k), "description": var.description,
                      "causality": var.causality, "variability": var.variability}
        if var.causality == "parameter":
            attributes["initial"] = "exact"
        elif var.causality == "output":
            attributes["initial"] = "calculated"
        node = SubElement(variables, "ScalarVariable", attributes)
        typed = {}
        if var.kind == "Real" and var.unit is not None:
            typed["unit"] = var.unit
        if var.minimum is not None:
            typed["min"] = _number(var.minimum) if var.kind == "Real" else str(int(var.minimum))
        if var.causality != "output":
            typed["start"] = _number(var.start) if var.kind == "Real" else str(int(var.start))
        SubElement(node, var.kind, typed)

    structure = SubElement(root, "ModelStructure")
    outputs = [v for v in table if v.causality == "output"]
    if outputs:
        node = SubElement(structure, "Outputs")
        for var in outputs:
            SubElement(node, "Unknown", index=str(index[var.name]),
                       dependencies=" ".join(str(i) for i in sorted(index[n] for n in var.depends_on)))
        node = SubElement(structure, "InitialUnknowns")
        for var in outputs:
            SubElement(node, "Unknown", index=str(index[var.name]),
                       dependencies=" ".join(str(i) for i in sorted(index[n] for n in var.initial_depends_on)))
    return root


# -- errors --------------------------------------------------------------------

def fail(slave, error):
    """Log `error` with status fmi2Error and put `slave` in its error state."""
    if isinstance(error, (ValueError, TypeError, KeyError)):
        text = str(error)
    else:
        text = f"{type(error).__name__}: {error}"
    message = f"{slave.modelName} {slave.instance_name!r}: {text}"
    if slave.phase != "error":
        slave.failed_in = slave.phase
    slave.phase = "error"
    slave.error_message = message
    slave.log(message, Fmi2Status.error)


def guarded(default=None):
    """Decorate a slave method: an exception is logged as fmi2Error and `default(*args)` is returned.

    With ``default=None`` the method returns None (pythonfmu ignores it,
    except for ``do_step``, where a false value means fmi2Discard; the shim
    turns the logged error into fmi2Error either way).
    """
    def decorate(method):
        @functools.wraps(method)
        def wrapper(self, *args):
            try:
                return method(self, *args)
            except Exception as error:          # noqa: BLE001 -- every failure becomes fmi2Error
                fail(self, error)
                return None if default is None else default(*args)
        return wrapper
    return decorate


def refuse_in_error(slave, action):
    """Raise if `slave` is in its error state (FMI 2.0: only free, reset or set state are allowed)."""
    if slave.phase == "error":
        raise RuntimeError(f"cannot {action}: the instance is in its error state after: "
                           f"{slave.error_message}; free it, reset it or set a saved FMU state")


# -- FMU state -------------------------------------------------------------------

def encode_state(state):
    """Serialize a state dict (numbers, lists, strings) to bytes; floats round trip exactly."""
    return json.dumps(state, allow_nan=True, separators=(",", ":")).encode("utf-8")


def decode_state(data, model):
    """The state dict of `data` (bytes), or ``{"invalid": message}`` if it is not a state of `model`."""
    try:
        state = json.loads(bytes(data).decode("utf-8"))
    except (UnicodeDecodeError, ValueError) as error:
        return {"invalid": f"not a serialized FMU state: {error}"}
    if not isinstance(state, dict) or state.get("format") != STATE_FORMAT \
            or state.get("model") != model or state.get("version") != STATE_VERSION:
        return {"invalid": f"not a serialized {model} state (format {STATE_FORMAT} version {STATE_VERSION})"}
    return state


def check_state(state, model):
    """Raise ValueError unless `state` is a state dict of `model`."""
    if not isinstance(state, dict):
        raise ValueError("not an FMU state of this model")
    if "invalid" in state:
        raise ValueError(state["invalid"])
    if state.get("format") != STATE_FORMAT or state.get("model") != model:
        raise ValueError(f"not a {model} FMU state")


def finite(name, value, unit, low=None, high=None, low_open=False, high_open=True):
    """`value` as a float, or ValueError naming `name` and the accepted range (`unit` "1": none)."""
    value = float(value)
    ok = math.isfinite(value)
    if ok and low is not None:
        ok = value > low if low_open else value >= low
    if ok and high is not None:
        ok = value < high if high_open else value <= high
    if not ok:
        u = "" if unit == "1" else f" {unit}"
        interval = (("(" if low_open else "[") + ("-inf" if low is None else f"{low:g}") + ", "
                    + ("inf" if high is None else f"{high:g}") + (")" if high_open else "]"))
        raise ValueError(f"{name} = {value!r}{u} is out of range: accepted range is {interval}{u}, finite")
    return value


# -- the parts every slave shares --------------------------------------------------

def _getter(kind, empty):
    from pythonfmu import Fmi2Slave
    base = getattr(Fmi2Slave, f"get_{kind}")

    @guarded(default=lambda vrs: [empty] * len(vrs))
    def get(self, vrs):
        return base(self, vrs)
    get.__name__ = f"get_{kind}"
    return get


def _setter(kind):
    from pythonfmu import Fmi2Slave
    base = getattr(Fmi2Slave, f"set_{kind}")

    @guarded()
    def set_(self, vrs, values):
        refuse_in_error(self, f"set {kind} variables")
        base(self, vrs, values)
    set_.__name__ = f"set_{kind}"
    return set_


@guarded()
def _setup_experiment(self, start_time, stop_time=None, tolerance=None):
    refuse_in_error(self, "set up the experiment")
    self.time = float(start_time)


@guarded()
def _enter_initialization_mode(self):
    refuse_in_error(self, "enter initialization mode")
    self.phase = "initialization"


@guarded()
def _terminate(self):
    self.phase = "terminated"


def standard_slave(model):
    """Class decorator: the FMI calls every flexsat slave handles the same way.

    Adds guarded ``get_*``/``set_*`` (errors become fmi2Error; setting a
    variable in the error state is refused), ``setup_experiment`` (records
    the start time), ``enter_initialization_mode``, ``terminate``, and the
    JSON serialization of FMU states for `model`.  The class keeps its own
    ``exit_initialization_mode``, ``do_step`` and ``_get_fmu_state`` /
    ``_set_fmu_state``.
    """
    def decorate(cls):
        for kind, empty in (("real", 0.0), ("integer", 0), ("boolean", False), ("string", "")):
            setattr(cls, f"get_{kind}", _getter(kind, empty))
            setattr(cls, f"set_{kind}", _setter(kind))
        for name, method in (("setup_experiment", _setup_experiment),
                             ("enter_initialization_mode", _enter_initialization_mode),
                             ("terminate", _terminate)):
            if name not in cls.__dict__:
                setattr(cls, name, method)
        cls._fmu_state_to_bytes = staticmethod(encode_state)
        cls._fmu_state_from_bytes = staticmethod(functools.partial(decode_state, model=model))
        return cls
    return decorate


def init_slave(slave, table, output_getter):
    """The common part of a slave's ``__init__``: values, phase, registration."""
    tidy_sys_path(slave.resources)
    slave.values = {v.name: v.start for v in table if v.causality != "output"}
    slave.phase = "instantiated"
    slave.failed_in = None
    slave.error_message = None
    slave.time = 0.0
    register(slave, table, slave.values, output_getter)


def base_state(slave, model, **extra):
    """The FMU state dict of `slave`: format, phase, time, every parameter and input, plus `extra`."""
    return {"format": STATE_FORMAT, "version": STATE_VERSION, "model": model, "phase": slave.phase,
            "failed_in": slave.failed_in, "error_message": slave.error_message, "time": slave.time,
            "values": dict(slave.values), **extra}


def restore_base(slave, state, model):
    """Restore the common part of `state` (checked) into `slave`."""
    check_state(state, model)
    unknown = set(state["values"]) - set(slave.values)
    if unknown:
        raise ValueError(f"the state has unknown variables {sorted(unknown)}")
    slave.values.update(state["values"])
    slave.time = float(state["time"])
    slave.phase, slave.failed_in, slave.error_message = state["phase"], state["failed_in"], state["error_message"]


def require_step_phase(slave):
    """Raise unless `slave` may step (initialized, not in error)."""
    refuse_in_error(slave, "step")
    if slave.phase != "step":
        raise RuntimeError(f"doStep in phase {slave.phase!r}: call exitInitializationMode first")
