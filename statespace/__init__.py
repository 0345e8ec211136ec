"""flexsat physics: exact natural modes, damped plant and analysis of satellites with flexible booms.

Public API::

    from statespace import Satellite, natural_modes, rigid_body_modes     # the paper's satellite
    from statespace import GeneralSatellite, RigidBody, Boom              # any rigid body with booms in 3-D
    from statespace import finite_element_modes      # the independent second opinion
    from statespace import plant, Station, discretize                     # the modal state-space plant
    from statespace import frequency_response, frequency_grid, plot_bode  # its exact frequency response
    from statespace import analyze_loop, modes_needed                     # crossovers, margins, truncation
    from statespace import periodic_response, resonance_survey, critical_damping_ratio   # forced response
"""
from .satellite import Satellite
from .general_satellite import Boom, GeneralSatellite, RigidBody
from .modes import Mode, NaturalModes, natural_modes, rigid_body_modes
from .finite_element import finite_element_modes

__all__ = ["Satellite", "GeneralSatellite", "RigidBody", "Boom", "natural_modes", "rigid_body_modes",
           "NaturalModes", "Mode", "finite_element_modes"]
from .plant import plant, Station
from .discretization import discretize
from .frequency_response import frequency_response, frequency_grid

__all__ += ["plant", "Station", "discretize", "frequency_response", "frequency_grid"]
from .bode import plot_bode
from .loop_analysis import analyze_loop
from .convergence import modes_needed
from .forced_response import periodic_response
from .resonance import resonance_survey, critical_damping_ratio

__all__ += ["plot_bode", "analyze_loop", "modes_needed", "periodic_response", "resonance_survey",
            "critical_damping_ratio"]
