"""FMI entry module of the flexsat thruster FMU: the microthruster disturbance and the control thrusters.

pythonfmu imports this module (its name is in resources/slavemodule.txt)
and instantiates the Fmi2Slave subclass it finds in it.  The model itself
is `flexsat_thruster_model`.

This module is kept tiny on purpose.  pythonfmu 0.7.0 re-executes the body
of this module at every fmi2Instantiate (to find the class) and then
releases one reference to the module's namespace that it never took.  A
module that defines classes or functions hides that by leaking the copies
the re-execution creates (about 30 kB per instance for the model); this
one defines nothing, so instead it takes the reference that pythonfmu will
release, each time it runs.  Without that line the namespace is freed
after the first instance and the second one crashes the process.
"""

import importlib

_model = importlib.import_module(__name__.replace("flexsat_thruster", "flexsat_thruster_model", 1))
_model.support.PYTHONFMU_RELEASED_REFERENCES.append(globals())
FlexsatThruster = _model.FlexsatThruster
