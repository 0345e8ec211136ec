"""flexsat physics: exact natural modes, damped plant and analysis of satellites with flexible booms.

Public API::

    from statespace import Satellite, natural_modes, rigid_body_modes     # the paper's satellite
    from statespace import GeneralSatellite, RigidBody, Boom, Thruster    # any rigid body with booms in 3-D
    from statespace import finite_element_modes      # the independent second opinion
    from statespace import plant, Station, BoomStation, discretize        # the modal state-space plant
    from statespace import frequency_response, frequency_grid, plot_bode  # its exact frequency response
    from statespace import analyze_loop, modes_needed                     # crossovers, margins, truncation
    from statespace import analyze_sampled_loop      # margins of the discrete loop on the exact sampled plant
    from statespace import plot_loop, plot_sensitivity, plot_nichols, plot_nyquist, plot_pole_zero   # loop views
    from statespace import periodic_response, resonance_survey, critical_damping_ratio   # forced response
"""
from .satellite import Satellite
from .general_satellite import Boom, GeneralSatellite, RigidBody, Thruster
from .modes import Mode, NaturalModes, natural_modes, rigid_body_modes
from .finite_element import finite_element_modes

__all__ = ["Satellite", "GeneralSatellite", "RigidBody", "Boom", "Thruster", "natural_modes", "rigid_body_modes",
           "NaturalModes", "Mode", "finite_element_modes"]
from .plant import plant, Station
from .general_plant import BoomStation
from .discretization import discretize
from .frequency_response import frequency_response, frequency_grid

__all__ += ["plant", "Station", "BoomStation", "discretize", "frequency_response", "frequency_grid"]
# The analysis helpers load on first use (PEP 562): they pull in scipy.optimize, which would add
# about 0.7 s to every `import statespace` (every command line and FMU start).
_LAZY = {"plot_bode": ".bode", "analyze_loop": ".loop_analysis", "modes_needed": ".convergence",
         "analyze_sampled_loop": ".sampled_loop",
         "plot_loop": ".loop_plots", "plot_sensitivity": ".loop_plots", "plot_nichols": ".loop_plots",
         "plot_nyquist": ".loop_plots", "plot_pole_zero": ".loop_plots",
         "periodic_response": ".forced_response", "resonance_survey": ".resonance",
         "critical_damping_ratio": ".resonance"}
__all__ += list(_LAZY)


def __getattr__(name):
    if name in _LAZY:
        import importlib
        value = getattr(importlib.import_module(_LAZY[name], __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
