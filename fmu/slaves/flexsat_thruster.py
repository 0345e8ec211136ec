"""FMI entry module of the flexsat thruster FMU: the microthruster disturbance and the control thrusters.

pythonfmu imports this module (its name is in resources/slavemodule.txt)
and instantiates the Fmi2Slave subclass it finds in it.  The model itself
is `flexsat_thruster_model`.

This module is kept tiny, and its body has two branches, because of what
pythonfmu 0.7.0's binary does at every fmi2Instantiate (findClass in
PySlaveInstance.cpp): it imports this module, executes its body again with
the module's globals and a fresh dict as locals, looks in those locals for
a subclass of Fmi2Slave, takes the class of that name from the module, and
then releases one reference to the module's globals that it never took
(a ``Py_DECREF`` of the borrowed ``PyModule_GetDict``).

- Reference counting: each such release must be balanced by exactly one
  reference that nothing ever releases.  When findClass executes the body
  -- the only time ``locals() is not globals()``; an import uses one dict
  for both -- the body calls `balance_find_class`, a ``Py_IncRef`` of the
  globals through ctypes, and does nothing else (``_model`` is then in
  sys.modules already, so that line cannot fail).  The import itself,
  which no release follows, takes nothing.  The count of the globals is
  then the same after any number of instances, and equal to the number of
  their owners.  (Keeping one reference per execution of the body in a
  list, as before, takes one too many -- at the import -- and a list
  releases its references when it goes, at interpreter shutdown: the
  namespace was then freed while its module lived, and the final garbage
  collection read freed memory, exit status 139 under PYTHONMALLOC=debug.
  Without any compensation the namespace is freed after the first
  instance.)
- Memory: for every class in those locals findClass leaks the repr of each
  class in its MRO, the repr's UTF-8 bytes and a list of the MRO, and the
  bytes of the name it found: 11 objects, about 740 bytes per
  fmi2Instantiate for this class.  So the findClass branch binds no class
  at all; findClass then finds no name and takes the module's attribute
  named "" (its default), which the import binds to the slave class.  The
  builder and other tools find the class under its own name, as usual.
  pythonfmu's constructor also leaks the string it inserts into sys.path
  (about 80 bytes); the slave's __init__ releases it (`tidy_sys_path`).
  Together: 12 objects, about 860 bytes per instance before, none now.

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
