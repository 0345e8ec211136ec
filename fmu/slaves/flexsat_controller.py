"""FMI entry module of the flexsat controller FMU: the discrete PD attitude controller.

pythonfmu imports this module (its name is in resources/slavemodule.txt)
and instantiates the Fmi2Slave subclass it finds in it.  The model itself is
`flexsat_controller_model`: fmu/slaves/flexsat_controller_model.py, or, in
the FMU of a general satellite,
fmu/slaves/flexsat_controller_three_axis_model.py (the discrete three-axis
PD of `controllers.three_axis`), which `fmu.build` stages under the same
name.

This module is kept tiny, and its body has two branches, for pythonfmu
0.7.0's findClass: its reference counting (one ownerless Py_IncRef each
time findClass executes the body) and its leaks (no class bound then).
fmu/slaves/flexsat_plant.py explains both.

All of this depends on pythonfmu 0.7.0's binary, which the FMU carries;
`fmu.build` refuses any other pythonfmu version.
"""

import importlib

_model = importlib.import_module(__name__.replace("flexsat_controller", "flexsat_controller_model", 1))
if locals() is not globals():           # executed by pythonfmu's findClass: see above
    _model.support.balance_find_class(globals())
else:                                   # the import
    FlexsatController = _model.FlexsatController
    globals()[""] = FlexsatController
