"""flexsat FMUs and co-simulation.

- ``python -m fmu build --out DIR [--satellite F.toml] [--modes N] [--zeta Z]``
  (`fmu.build`): the plant, controller and thruster FMUs (FMI 2.0
  co-simulation, pythonfmu), each carrying its code and a requirements
  file: flexsat_plant.fmu (of the satellite of either schema; a general
  satellite's three-axis plant), flexsat_controller.fmu,
  flexsat_thruster.fmu.  The slave code is in ``fmu/slaves/``; the FMUs'
  binary is the status shim of ``fmu/shim/status_shim.c`` in front of
  pythonfmu's, so that bad parameters give fmi2Error, not fmi2Fatal.
- `fmu.master`: the Gauss-Seidel co-simulation of the closed loop over fmpy
  (`fmu.master.cosimulate`) and the python-control run of the same loop
  (`fmu.master.python_control_loop`).
- `fmu.ssp`: the same loop as an SSP 1.0 file, run by fmpy's SSP master.
"""
