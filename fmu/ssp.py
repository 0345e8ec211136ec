"""The flexsat closed loop as an SSP file (System Structure and Parameterization 1.0).

`write_ssp` packs the three FMUs into an ``.ssp`` (a zip: ``SystemStructure.ssd``
and ``resources/*.fmu``) with the system structure (three components, their
connectors with units), the connections (thruster -> plant.thruster,
plant.attitude -> controller.attitude, controller.torque -> plant.torque)
and inline parameter bindings of a `fmu.master.LoopSpec` (an
``ssv:ParameterSet`` per component, all of one name, `PARAMETER_SET`, so an
importer that applies one named set applies them all).  The master's step is
in two annotations of the default experiment: the Open Simulation Platform's
``osp:FixedStepAlgorithm`` (which libcosim needs) and flexsat's own, with
the stepping order.  Any SSP 1.0 tool can load the whole loop;
``python -m fmu ssp`` writes it from the command line, ``--native`` with
the compiled C FMUs (`fmu.native_loop.NATIVE_FMUS`, the same connectors),
a loop that runs without Python.

`simulate` runs it with `fmpy.ssp.simulation.simulate_ssp`.  Two things to
know about that master:

- it does not apply the parameter bindings found in the file by itself: it
  takes a ``parameter_set`` argument, which `simulate` builds from the
  bindings it reads back from the file (``fmpy.ssp.ssd.read_ssd``);
- it connects an input connector that no connection reaches to the source
  of the connector listed before it (fmpy.ssp.ssd.get_connections reuses a
  loop variable), so the file declares only connected inputs; the plant's
  ``force`` keeps its start value 0;
- it is a Jacobi master: every FMU steps with the connector values of the
  previous step (which start at 0), so each connection adds one step of
  delay, and the loop is not the discrete closed loop that
  `fmu.master.cosimulate` (Gauss-Seidel) and python-control compute; the
  difference is measured, not hidden (see the tests and the benchmark).
"""

__all__ = ["write_ssp", "binding_parameter_set", "simulate", "CONNECTIONS", "CONNECTORS"]

import zipfile
from pathlib import Path
from xml.etree.ElementTree import Element, SubElement, register_namespace, tostring

import numpy as np

from statespace.signals import FMI_BASE_UNITS

from .master import FMUS, PLANT_OUTPUTS, SIGNALS, _result

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}
ANNOTATION_NS = "urn:flexsat:cosimulation"
#: the Open Simulation Platform's annotations: libcosim reads the master's fixed step only from
#: <osp:FixedStepAlgorithm baseStepSize=.../> in an annotation of type com.opensimulationplatform (matching
#: the "osp" prefix literally), and has no master without it
OSP_NS = "http://opensimulationplatform.com/SSP/OSPAnnotations"
OSP_ANNOTATION_TYPE = "com.opensimulationplatform"
#: the name of the one parameter set every component's bindings belong to: importers that apply one
#: named ssv:ParameterSet at initialization (ecos) then apply all of them
PARAMETER_SET = "flexsat_loop"
for _prefix, _uri in {**NS, "flexsat": ANNOTATION_NS, "osp": OSP_NS}.items():
    register_namespace(_prefix, _uri)

#: component -> [(connector, kind, unit)]; every input connector is connected (the plant's
#: ``force`` is left out: fmpy 0.3.32 wires an unconnected input connector to the source of the
#: connector before it, see `simulate`)
CONNECTORS = {
    "thruster": [("thruster", "output", "N")],
    "plant": [("torque", "input", "N.m"), ("thruster", "input", "N")]
    + [(name, "output", unit) for name, unit in zip(PLANT_OUTPUTS, ("rad", "rad/s", "m", "m", "m", "N.m", "N.m"))],
    "controller": [("attitude", "input", "rad"), ("torque", "output", "N.m")],
}
#: (start element, start connector, end element, end connector)
CONNECTIONS = (
    ("thruster", "thruster", "plant", "thruster"),
    ("plant", "attitude", "controller", "attitude"),
    ("controller", "torque", "plant", "torque"),
)
UNITS = FMI_BASE_UNITS


def _q(prefix, tag):
    return f"{{{NS[prefix]}}}{tag}"


def _parameter_units(fmu_path):
    """FMU parameter name -> (type, unit) from the model description."""
    from fmpy import read_model_description
    md = read_model_description(str(fmu_path))
    return {v.name: (v.type, v.unit) for v in md.modelVariables if v.causality == "parameter"}


def write_ssp(path, fmu_folder, spec, stop_time=None, fmus=None):
    """Write the closed loop of `spec` as an SSP file.

    Parameters
    ----------
    path : str or Path
        The ``.ssp`` to write.
    fmu_folder : str or Path
        Folder with the FMUs of `fmus` (``python -m fmu build``).
    spec : fmu.master.LoopSpec
        Parameters of the bindings; ``spec.dt`` is recorded as the step size
        in an annotation (SSD 1.0 has no place for it).  For the native FMUs,
        a `fmu.native_loop.NativeLoopSpec` (the native plant's parameters are
        ``n_modes`` and ``zeta``).
    stop_time : float, optional
        ``DefaultExperiment/@stopTime`` (s).
    fmus : dict, optional
        role (plant, controller, thruster) -> FMU file name in `fmu_folder`;
        default `fmu.master.FMUS` (the pythonfmu ones);
        `fmu.native_loop.NATIVE_FMUS` packs the native (compiled C) loop.

    Returns
    -------
    Path
    """
    if spec.actuated or spec.slew:
        raise ValueError("write_ssp writes the linear attitude hold (the controller's torque on the body, no "
                         "slew): the SSP file has no connectors for the thruster chain or the attitude "
                         "reference; run the actuated loop with fmu.master.cosimulate")
    path, fmu_folder = Path(path), Path(fmu_folder)
    fmus = FMUS if fmus is None else fmus
    if set(fmus) != set(FMUS):
        raise ValueError(f"fmus must name the FMU of each of {', '.join(FMUS)}, got {sorted(fmus)}")
    sources = {role: fmu_folder / name for role, name in fmus.items()}
    for role, source in sources.items():
        if not source.is_file():
            raise ValueError(f"{role} FMU not found: {source} (build the FMUs with `python -m fmu build`)")
    parameters = spec.parameters()
    root = Element(_q("ssd", "SystemStructureDescription"),
                   {"version": "1.0", "name": "flexsat_closed_loop", "generationTool": "flexsat fmu.ssp"})
    system = SubElement(root, _q("ssd", "System"),
                        {"name": "closed_loop",
                         "description": "flexible satellite under PD attitude control, microthruster disturbance"})
    elements = SubElement(system, _q("ssd", "Elements"))
    used_units = set()
    for role in ("thruster", "plant", "controller"):
        component = SubElement(elements, _q("ssd", "Component"),
                               {"name": role, "type": "application/x-fmu-sharedlibrary",
                                "source": f"resources/{fmus[role]}"})
        connectors = SubElement(component, _q("ssd", "Connectors"))
        for name, kind, unit in CONNECTORS[role]:
            connector = SubElement(connectors, _q("ssd", "Connector"), {"name": name, "kind": kind})
            SubElement(connector, _q("ssc", "Real"), {"unit": unit})
            used_units.add(unit)
        bindings = SubElement(component, _q("ssd", "ParameterBindings"))
        binding = SubElement(bindings, _q("ssd", "ParameterBinding"),
                             {"type": "application/x-ssp-parameter-set"})
        values = SubElement(binding, _q("ssd", "ParameterValues"))
        parameter_set = SubElement(values, _q("ssv", "ParameterSet"), {"version": "1.0", "name": PARAMETER_SET})
        container = SubElement(parameter_set, _q("ssv", "Parameters"))
        declared = _parameter_units(sources[role])
        for name, value in parameters[role].items():
            if name not in declared:
                raise ValueError(f"{sources[role].name} has no parameter {name!r}")
            kind, unit = declared[name]
            parameter = SubElement(container, _q("ssv", "Parameter"), {"name": name})
            if kind == "Integer":
                SubElement(parameter, _q("ssv", "Integer"), {"value": str(int(value))})
            else:
                attributes = {"value": repr(float(value))}
                if unit is not None and unit != "1":
                    attributes["unit"] = unit
                    used_units.add(unit)
                SubElement(parameter, _q("ssv", "Real"), attributes)
        if any(u.get("unit") for u in parameter_set.iter(_q("ssv", "Real"))):
            units = SubElement(parameter_set, _q("ssv", "Units"))
            for unit in sorted({u.get("unit") for u in parameter_set.iter(_q("ssv", "Real")) if u.get("unit")}):
                node = SubElement(units, _q("ssc", "Unit"), {"name": unit})
                SubElement(node, _q("ssc", "BaseUnit"), {k: str(e) for k, e in UNITS[unit].items()})
    connections = SubElement(system, _q("ssd", "Connections"))
    for start_element, start_connector, end_element, end_connector in CONNECTIONS:
        SubElement(connections, _q("ssd", "Connection"),
                   {"startElement": start_element, "startConnector": start_connector,
                    "endElement": end_element, "endConnector": end_connector})
    units = SubElement(root, _q("ssd", "Units"))
    for unit in sorted(used_units):
        node = SubElement(units, _q("ssc", "Unit"), {"name": unit})
        SubElement(node, _q("ssc", "BaseUnit"), {k: str(e) for k, e in UNITS[unit].items()})
    experiment = SubElement(root, _q("ssd", "DefaultExperiment"), {"startTime": "0.0"})
    if stop_time is not None:
        experiment.set("stopTime", repr(float(stop_time)))
    annotations = SubElement(experiment, _q("ssd", "Annotations"))
    osp = SubElement(annotations, _q("ssc", "Annotation"), {"type": OSP_ANNOTATION_TYPE})
    SubElement(SubElement(osp, f"{{{OSP_NS}}}Algorithm"), f"{{{OSP_NS}}}FixedStepAlgorithm",
               {"baseStepSize": repr(float(spec.dt))})
    annotation = SubElement(annotations, _q("ssc", "Annotation"), {"type": "org.flexsat.cosimulation"})
    SubElement(annotation, f"{{{ANNOTATION_NS}}}FixedStepMaster",
               {"stepSize": repr(float(spec.dt)), "order": "thruster plant controller",
                "note": "the controller FMU requires communication steps equal to its dt parameter"})
    path.parent.mkdir(parents=True, exist_ok=True)
    xml = b'<?xml version="1.0" encoding="UTF-8"?>\n' + tostring(root, encoding="unicode").encode("utf-8")
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("SystemStructure.ssd", xml)
        for role, source in sources.items():
            archive.write(source, f"resources/{fmus[role]}")
    return path


def binding_parameter_set(path):
    """The parameter bindings of every component of the SSP at `path`, as one fmpy ParameterSet.

    Names are ``<component>.<parameter>``, as `fmpy.ssp.simulation.simulate_ssp`
    expects them.
    """
    from fmpy.ssp.ssd import Parameter, ParameterSet, find_components, read_ssd
    ssd = read_ssd(str(path))
    merged = ParameterSet(name="bindings")
    for component in find_components(ssd.system):
        for binding in component.parameterBindings:
            for parameter_set in binding.parameterValues:
                for p in parameter_set.parameters:
                    merged.parameters.append(Parameter(name=f"{component.name}.{p.name}", type=p.type,
                                                       value=p.value, unit=p.unit))
    return merged


def simulate(path, steps, dt):
    """Run the SSP at `path` for `steps` steps of `dt` (s) with fmpy's SSP master.

    Returns
    -------
    controllers.closed_loop.SimulationResult
        The `fmu.master.SIGNALS` at t_k = (k + 1) dt, k = 0 .. steps - 1:
        fmpy records the outputs read after the step from k dt.
    """
    from fmpy.ssp.simulation import simulate_ssp
    steps = int(steps)
    # fmpy steps `while time < stop_time` with time accumulated step by step:
    # half a step of margin gives exactly `steps` steps
    rows = simulate_ssp(str(path), start_time=0.0, stop_time=(steps - 0.5) * dt, step_size=dt,
                        parameter_set=binding_parameter_set(path))
    if len(rows) != steps:
        raise RuntimeError(f"fmpy's SSP master ran {len(rows)} steps, expected {steps}")
    columns = {name: f"plant.{name}" for name in PLANT_OUTPUTS}
    columns.update(torque="controller.torque", thruster="thruster.thruster")
    data = np.column_stack([rows[columns[name]] for name in SIGNALS])
    return _result(rows["time"] + dt, data)
