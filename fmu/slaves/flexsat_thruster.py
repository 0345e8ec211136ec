"""FMI entry module of the flexsat thruster FMU: the microthruster disturbance and the control thrusters.

pythonfmu imports this module (its name is in resources/slavemodule.txt)
and instantiates the Fmi2Slave subclass it finds in it.  The model itself is
`flexsat_thruster_model`: fmu/slaves/flexsat_thruster_model.py, or, in the
FMU of a general satellite, fmu/slaves/flexsat_thruster_three_axis_model.py
(the thruster chain of the satellite's thrusters), which `fmu.build` stages
under the same name.

This module is kept tiny, and its body has two branches, for pythonfmu
0.7.0's findClass: its reference counting (one ownerless Py_IncRef each
time findClass executes the body) and its leaks (no class bound then).
fmu/slaves/flexsat_plant.py explains both.

All of this depends on pythonfmu 0.7.0's binary, which the FMU carries;
`fmu.build` refuses any other pythonfmu version.
"""

import importlib

_model = importlib.import_module(__name__.replace("flexsat_thruster", "flexsat_thruster_model", 1))
if locals() is not globals():           # executed by pythonfmu's findClass: see above
    _model.support.balance_find_class(globals())
else:                                   # the import
    FlexsatThruster = _model.FlexsatThruster
    globals()[""] = FlexsatThruster
