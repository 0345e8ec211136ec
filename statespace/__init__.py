"""flexsat physics: exact natural modes of satellites with flexible booms.

Public API::

    from statespace import Satellite, natural_modes, rigid_body_modes
    from statespace import finite_element_modes      # the independent second opinion
    from statespace import GeneralSatellite          # any rigid body with booms in 3-D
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
