"""What the three flexsat FMU slaves share: variable tables, model description, errors, state.

Each FMU carries a copy of this module as ``flexsat_fmu_support__<tag>``
(see `fmu.build`); the slave scripts import it, like the project packages,
through their ``_bundled`` function.

- `Variable`: one row of a slave's variable table (name, causality, unit,
  description, start, direct dependencies); `register` turns the table into
  pythonfmu variables with checked setters.
- `model_description`: rewrites pythonfmu's modelDescription.xml so that it
  is complete: ``UnitDefinitions``, a unit on every Real, ``initial``,
  start values written to round trip exactly (``repr``), ``min``/``max``
  bounds (`POSITIVE` stands for "> 0"), display units (deg for the
  attitude inputs and outputs, deg/s for the rates: `DISPLAY_UNITS`), a
  ``DefaultExperiment`` (startTime, stopTime, stepSize), ``ModelStructure``
  with ``Outputs`` (with ``dependencies``: only real direct feed-through
  is listed) and ``InitialUnknowns``.  `fmu.build` then writes the GUID
  (a fingerprint of the FMU) and ``generationTool``.
- Errors: `guarded` wraps a slave method so that any exception becomes a
  message logged with status fmi2Error naming the cause, the instance enters
  an error state, and the call returns normally.  The FMU's binary (the
  status shim, `fmu/shim/status_shim.c`) then returns fmi2Error for that
  call.  No Python exception ever reaches pythonfmu, which would report
  fmi2Fatal.
- State: `encode_state` / `decode_state` serialize an FMU state as JSON
  (floats written with ``repr``, so they round trip bit for bit, and the
  encoding is canonical: ``encode(decode(b)) == b`` for every ``b`` it
  wrote; the status shim checks deserialized states with that).
- Checks every slave shares: value references (`check_references`: a bad
  one is named with the valid range), values (non-finite Real values are
  refused, nothing of a refused call is taken), the FMI 2.0 calling
  sequence (`require_phase`), and outputs (a non-finite output is an error,
  never fmi2OK).
- pythonfmu 0.7.0's reference counting (`balance_find_class`,
  `tidy_sys_path`): see fmu/slaves/flexsat_plant.py.
"""

import ctypes
import functools
import importlib
import json
import math
import sys
import threading
from dataclasses import dataclass
from pathlib import Path
from xml.etree.ElementTree import Element, SubElement

from pythonfmu.enums import Fmi2Causality, Fmi2Status, Fmi2Variability
from pythonfmu.variables import Integer, Real

#: the project's signal definitions, from the statespace package bundled with this FMU
#: (``statespace__<tag>``, the tag of this module's own name), or the installed one at build time
_TAG = __name__.partition("__")[2]
signals = importlib.import_module(f"statespace__{_TAG}.signals" if _TAG else "statespace.signals")

#: unit name -> exponents of the SI base units (FMI 2.0 BaseUnit attributes): one table for every FMU
UNITS = signals.FMI_BASE_UNITS

#: the inclusive ``min`` that stands for "> 0": the smallest normal double (a subnormal one would make
#: C importers' strtod report an underflow)
POSITIVE = sys.float_info.min
#: the largest double below 1: the inclusive ``max`` of an interval open at 1 (``zeta`` in [0, 1))
BELOW_ONE = math.nextafter(1.0, 0.0)
#: largest FMI 2.0 Integer (fmi2Integer is a 32-bit int)
MAX_INTEGER = 2**31 - 1
#: unit -> (display unit, factor, offset): display value = factor * value + offset (FMI 2.0 DisplayUnit);
#: used by the attitude inputs and outputs (rad -> deg) and the rates (rad/s -> deg/s)
DISPLAY_UNITS = {"rad": ("deg", 180.0 / math.pi, 0.0), "rad/s": ("deg/s", 180.0 / math.pi, 0.0)}
#: stopTime of every FMU's DefaultExperiment (s)
DEFAULT_STOP_TIME = 100.0

STATE_FORMAT = "flexsat-fmu-state"
STATE_VERSION = 1

#: FMI function of each slave method, for messages (the importer calls the FMI functions)
FMI_NAMES = {"real": "fmi2{}Real", "integer": "fmi2{}Integer", "boolean": "fmi2{}Boolean",
             "string": "fmi2{}String"}


# -- pythonfmu 0.7.0's reference counting -----------------------------------------------------
#
# pythonfmu's constructor (PySlaveInstance, once per fmi2Instantiate) inserts the resources
# folder at sys.path[0] with a reference it never releases, then calls findClass, which
# re-executes the entry module's body and releases one reference to the module's globals that
# it never took.  `balance_find_class` takes that reference: the entry module calls it only when
# findClass executes its body.  Py_IncRef is called through ctypes: a reference that no Python
# object owns, which no shutdown clean-up releases again -- the exact counterpart of pythonfmu's
# ownerless release.  (A list holding the references cannot balance it: a list's references are
# released when the list is, at interpreter shutdown, which then frees the namespace of a live
# module.)  The constructor then creates the slave, whose __init__ calls `tidy_sys_path`.

_INCREF = ctypes.PYFUNCTYPE(None, ctypes.py_object)(("Py_IncRef", ctypes.pythonapi))
_DECREF = ctypes.PYFUNCTYPE(None, ctypes.py_object)(("Py_DecRef", ctypes.pythonapi))
_CONSTRUCTORS_LOCK = threading.Lock()
_constructors = 0                   # findClass runs whose sys.path entry is not yet released


def _count_of_an_item_only_a_list_holds():
    """sys.getrefcount of a list item held by that list only, read as `tidy_sys_path` reads sys.path[0].

    2 in CPython 3.11 (the list, getrefcount's argument); measured rather
    than assumed, since interpreters differ in the temporary references
    getrefcount sees.
    """
    items = ["".join(("flexsat", " probe"))]          # a new string: nothing else holds it
    return sys.getrefcount(items[0])


#: sys.getrefcount of a sys.path entry held by sys.path and by pythonfmu's leaked reference only
_LEAKED_ENTRY_REFERENCES = _count_of_an_item_only_a_list_holds() + 1


def balance_find_class(namespace):
    """Take the reference to `namespace` that pythonfmu 0.7.0's findClass releases without owning it.

    Call it from the entry module's body exactly when findClass executes
    it (``locals() is not globals()``), once per execution, before anything
    that can fail.
    """
    global _constructors
    _INCREF(namespace)
    with _CONSTRUCTORS_LOCK:
        _constructors += 1


def tidy_sys_path(resources):
    """Release pythonfmu's leaked reference to sys.path[0] and remove the duplicates of `resources`.

    Only inside pythonfmu's constructor (after `balance_find_class`) is
    sys.path[0] the string that constructor inserted and leaked.  It is
    released only if nothing but sys.path and the leak holds it (under a
    lock, so two constructors never release one string twice); a string
    some cache also holds keeps its leaked reference (the first
    instantiation from a folder: the import system caches it).  Then
    pythonfmu's insertions of the same folder are removed but one, which
    frees the released strings.
    """
    global _constructors
    if not resources:
        return
    with _CONSTRUCTORS_LOCK:
        if _constructors > 0:
            _constructors -= 1
            if sys.path and type(sys.path[0]) is str and sys.path[0] == resources \
                    and sys.getrefcount(sys.path[0]) == _LEAKED_ENTRY_REFERENCES:
                _DECREF(sys.path[0])
        if sys.path.count(resources) > 1:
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
    minimum, maximum : float, optional
        Inclusive bounds written as ``min`` and ``max`` (necessary conditions;
        the slave checks the exact range and reports an error naming the
        variable).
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
    maximum: float = None
    depends_on: tuple = ()
    initial_depends_on: tuple = ()

    @property
    def variability(self):
        if self.causality == "parameter":
            return "fixed"
        return "discrete" if self.kind == "Integer" else "continuous"

    @property
    def display_unit(self):
        """The display unit (a key of the unit's `DISPLAY_UNITS` entry) or None: deg for an attitude input
        or output, deg/s for a rate output."""
        if self.causality == "parameter" or self.unit not in DISPLAY_UNITS:
            return None
        return DISPLAY_UNITS[self.unit][0] if self.name.startswith(("attitude", "rate")) else None


def register(slave, table, values, output_getter):
    """Register the variables of `table` on `slave` (value references in table order).

    Parameters and inputs read and write ``values[name]``; outputs call
    ``output_getter(name)`` and have no setter.  The checks (value
    references, types, phases, finite values) are in `set_values` and
    `get_values`.
    """
    for var in table:
        if var.causality == "output":
            getter = functools.partial(output_getter, var.name)
        else:
            getter = functools.partial(values.__getitem__, var.name)
        cls = Integer if var.kind == "Integer" else Real
        slave.register_variable(cls(var.name, causality=getattr(Fmi2Causality, var.causality),
                                    variability=getattr(Fmi2Variability, var.variability),
                                    description=var.description, getter=getter, setter=None))
    slave.table = {k: var for k, var in enumerate(table)}


def _article(kind):
    return "an" if kind[0] in "AEIOU" else "a"


def check_references(slave, kind, vrs, function):
    """The `Variable` of each value reference in `vrs` (FMI type `kind`); ValueError names a bad one.

    pythonfmu passes value references as C ints: one above 2^31 - 1 arrives
    negative and is shown as the unsigned value the importer passed.
    """
    table = slave.table
    kinds = sorted({var.kind for var in table.values()})
    wanted = kind.capitalize()
    found = []
    for k, vr in enumerate(vrs):
        var = table.get(vr)
        if var is None:
            raise ValueError(f"{function}: vr[{k}] = {vr % 2**32} is not a value reference of "
                             f"{slave.modelName}: its value references are 0 .. {len(table) - 1}")
        if var.kind != wanted:
            hint = (f"use {function[:7]}{var.kind}" if wanted in kinds else
                    f"{slave.modelName} has no {wanted} variables (only {' and '.join(kinds)})")
            raise ValueError(f"{function}: vr[{k}] = {vr} is {var.name}, {_article(var.kind)} {var.kind} "
                             f"variable: {hint}")
        found.append(var)
    return found


def set_values(slave, kind, vrs, values):
    """Check every value of an fmi2Set<kind> call, then take them all (a refused call takes nothing)."""
    function = FMI_NAMES[kind].format("Set")
    variables = check_references(slave, kind, vrs, function)
    taken = []
    for k, (var, value) in enumerate(zip(variables, values)):
        if var.causality == "output":
            raise ValueError(f"{function}: vr[{k}] = {vrs[k]} is {var.name}, an output: it is computed by "
                             f"the FMU and cannot be set")
        if var.causality == "parameter" and slave.phase not in ("instantiated", "initialization"):
            raise ValueError(f"{function}: {var.name} is a fixed parameter: it can be set only before "
                             f"fmi2ExitInitializationMode, not in phase {slave.phase!r}; free or reset the "
                             f"instance to change it")
        if slave.phase == "terminated":
            raise ValueError(f"{function}: {var.name} cannot be set after fmi2Terminate; reset the instance")
        if var.kind == "Integer":
            taken.append(int(value))
            continue
        value = float(value)
        if not math.isfinite(value):
            unit = "" if var.unit in (None, "1") else f" {var.unit}"
            raise ValueError(f"{function}: {var.name} = {value!r}{unit} is not a finite number: accepted "
                             f"range is finite numbers (value not taken)")
        taken.append(value)
    for var, value in zip(variables, taken):
        slave.values[var.name] = value


def get_values(slave, kind, vrs):
    """The values of an fmi2Get<kind> call; a non-finite output is an error, never returned."""
    function = FMI_NAMES[kind].format("Get")
    check_references(slave, kind, vrs, function)
    values = []
    for vr in vrs:
        var, value = slave.table[vr], slave.vars[vr].getter()
        if var.kind == "Integer":
            values.append(int(value))
            continue
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"{function}: {var.name} = {value!r} is not finite (the state or the inputs "
                             f"overflowed); it is not returned")
        values.append(value)
    return values


def _number(value):
    return repr(float(value)) if not isinstance(value, int) else str(value)


def model_description(root, table, description, default_step, stop_time=DEFAULT_STOP_TIME):
    """Complete pythonfmu's model description `root` (an Element) from the variable `table`.

    `default_step` is the DefaultExperiment's stepSize (s): the step the
    controller and thruster FMUs require (their ``dt``), the plant's
    default step.
    """
    root.set("description", description)
    for tag in ("ModelVariables", "ModelStructure", "UnitDefinitions", "DefaultExperiment"):
        for node in root.findall(tag):
            root.remove(node)
    used = sorted({v.unit for v in table if v.unit is not None})
    shown = {v.unit for v in table if v.display_unit is not None}
    units = Element("UnitDefinitions")
    for name in used:
        unit = SubElement(units, "Unit", name=name)
        SubElement(unit, "BaseUnit", {k: str(e) for k, e in UNITS[name].items()})
        if name in shown:
            display, factor, offset = DISPLAY_UNITS[name]
            SubElement(unit, "DisplayUnit", name=display, factor=_number(factor), offset=_number(offset))
    children = list(root)
    after = next(i for i, node in enumerate(children) if node.tag == "CoSimulation") + 1
    root.insert(after, units)
    position = [node.tag for node in root].index("LogCategories") + 1 \
        if root.find("LogCategories") is not None else after + 1
    experiment = Element("DefaultExperiment", startTime="0.0", stopTime=_number(stop_time),
                         stepSize=_number(default_step))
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
            if var.display_unit is not None:
                typed["displayUnit"] = var.display_unit
        for attribute, bound in (("min", var.minimum), ("max", var.maximum)):
            if bound is not None:
                typed[attribute] = _number(bound) if var.kind == "Real" else str(int(bound))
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

#: the category of error messages: one string for all of them, since pythonfmu 0.7.0 never releases
#: the category (and the text) of a message it forwards (clearLogBuffer); Fmi2Slave.log would make a
#: new category string for every message
ERROR_CATEGORY = "logStatusError"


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
    slave.log(message, Fmi2Status.error, ERROR_CATEGORY)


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


def refuse_in_error(slave, function):
    """Raise if `slave` is in its error state (FMI 2.0: only free, reset or set state are allowed)."""
    if slave.phase == "error":
        raise RuntimeError(f"{function} is refused: the instance is in its error state after: "
                           f"{slave.error_message}; free it, reset it or set a saved FMU state")


#: the phases of a slave (FMI 2.0 co-simulation states), as messages name them
PHASES = {"instantiated": "instantiated (before fmi2EnterInitializationMode)",
          "initialization": "initialization mode", "step": "step mode (after fmi2ExitInitializationMode)",
          "terminated": "terminated (after fmi2Terminate)"}


def require_phase(slave, function, allowed, hint):
    """Raise unless `slave` is in one of the phases `allowed` (the FMI 2.0 calling sequence)."""
    refuse_in_error(slave, function)
    if slave.phase not in allowed:
        where = " or ".join(PHASES[p] for p in allowed)
        raise RuntimeError(f"{function} is not allowed when the instance is {PHASES[slave.phase]}: only "
                           f"when it is {where} (illegal call sequence); {hint}")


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
    if state.get("phase") not in (*PHASES, "error"):
        raise ValueError(f"the state's phase {state.get('phase')!r} is none of {sorted((*PHASES, 'error'))}")


def finite_list(name, values, count=None):
    """`values` as a list of floats; ValueError if it is not `count` finite numbers (a restored state)."""
    if not isinstance(values, list) or (count is not None and len(values) != count) \
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                       for v in values):
        size = "" if count is None else f"{count} "
        raise ValueError(f"the state's {name} must be a list of {size}finite numbers")
    return [float(v) for v in values]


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
    @guarded(default=lambda vrs: [empty] * len(vrs))
    def get(self, vrs):
        return get_values(self, kind, vrs)
    get.__name__ = f"get_{kind}"
    return get


def _setter(kind):
    @guarded()
    def set_(self, vrs, values):
        refuse_in_error(self, FMI_NAMES[kind].format("Set"))
        set_values(self, kind, vrs, values)
    set_.__name__ = f"set_{kind}"
    return set_


@guarded()
def _setup_experiment(self, start_time, stop_time=None, tolerance=None):
    require_phase(self, "fmi2SetupExperiment", ("instantiated",),
                  "the experiment is set up once, before fmi2EnterInitializationMode")
    start = finite("fmi2SetupExperiment: startTime", start_time, "s")
    if stop_time is not None:
        finite("fmi2SetupExperiment: stopTime", stop_time, "s", low=start)
    if tolerance is not None:
        finite("fmi2SetupExperiment: tolerance", tolerance, "1", low=0.0, low_open=True)
    self.time = start


@guarded()
def _enter_initialization_mode(self):
    require_phase(self, "fmi2EnterInitializationMode", ("instantiated",),
                  "initialization is entered once after fmi2Instantiate (or fmi2Reset)")
    self.phase = "initialization"


@guarded()
def _terminate(self):
    require_phase(self, "fmi2Terminate", ("step",), "terminate after fmi2ExitInitializationMode; an "
                  "instance that was never initialized is simply freed")
    self.phase = "terminated"


def standard_slave(model):
    """Class decorator: the FMI calls every flexsat slave handles the same way.

    Adds guarded ``get_*``/``set_*`` (value references, types, phases and
    finite values checked; errors become fmi2Error; setting a variable in
    the error state is refused), ``setup_experiment`` (checks its arguments
    and records the start time), ``enter_initialization_mode``,
    ``terminate`` (each in the FMI 2.0 calling sequence), and the JSON
    serialization of FMU states for `model`.  The class keeps its own
    ``exit_initialization_mode`` (which calls `begin_exit_initialization`),
    ``do_step`` (`check_step`) and ``_get_fmu_state`` / ``_set_fmu_state``.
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
    """Restore the common part of `state` (checked: nothing is restored from a bad one) into `slave`."""
    check_state(state, model)
    values = state.get("values")
    if not isinstance(values, dict) or set(values) != set(slave.values):
        raise ValueError(f"the state's values must name exactly the variables {sorted(slave.values)}")
    checked = {}
    for var in slave.table.values():
        if var.name in values:
            value = values[var.name]
            if var.kind == "Integer":
                if isinstance(value, bool) or not isinstance(value, int):
                    raise ValueError(f"the state's {var.name} = {value!r} is not an integer")
                checked[var.name] = value
            else:
                checked[var.name] = finite_list(var.name, [value])[0]
    time = finite_list("time", [state.get("time")])[0]
    slave.values.update(checked)
    slave.time = time
    slave.phase, slave.failed_in, slave.error_message = state["phase"], state["failed_in"], state["error_message"]


def begin_exit_initialization(slave):
    """Raise unless fmi2ExitInitializationMode may be called now (in initialization mode)."""
    require_phase(slave, "fmi2ExitInitializationMode", ("initialization",),
                  "call fmi2EnterInitializationMode first")


def check_step(slave, current_time, step_size):
    """(t, h) of an fmi2DoStep call, checked: in step mode, both finite, h > 0, t + h finite."""
    require_phase(slave, "fmi2DoStep", ("step",), "call fmi2EnterInitializationMode and "
                  "fmi2ExitInitializationMode first")
    t = finite("fmi2DoStep: currentCommunicationPoint", current_time, "s")
    h = finite("fmi2DoStep: communicationStepSize", step_size, "s", low=0.0, low_open=True)
    if not math.isfinite(t + h):
        raise ValueError(f"fmi2DoStep: currentCommunicationPoint + communicationStepSize = {t!r} + {h!r} s "
                         f"overflows: accepted are steps whose end time is finite")
    return t, h


#: the satellite file `fmu.build` writes into a configured FMU's resources (PLANT_RESOURCE there)
CONFIGURATION_FILE = "flexsat_plant_satellite.json"
CONFIGURATION_FORMAT, CONFIGURATION_VERSION = "flexsat-plant-satellite", 1


def read_configuration(path, general=False):
    """The configuration document at `path` (a dict); ValueError if it is not one of this version
    (with `general`, not one of a general satellite)."""
    document = json.loads(Path(path).read_text(encoding="utf-8"))
    if document.get("format") != CONFIGURATION_FORMAT or document.get("version") != CONFIGURATION_VERSION \
            or (general and document.get("schema") != "general"):
        raise ValueError(f"resources/{CONFIGURATION_FILE} is not a {CONFIGURATION_FORMAT} file of version "
                         f"{CONFIGURATION_VERSION}" + (" of a general satellite" if general else ""))
    return document


def read_general_satellite(path, statespace):
    """The general satellite (SI) of the configuration file at `path`, built by the (bundled) `statespace`."""
    document = read_configuration(path, general=True)
    return statespace.GeneralSatellite.from_mapping(document["satellite"], source=f"resources/{CONFIGURATION_FILE}")
