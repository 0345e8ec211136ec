"""The names, units and descriptions of every plant signal, in one place.

The same names are used by the python-control plant, the FMU variables and
the result files.  Units are given per unit system; FMU variables are SI.
"""

__all__ = ["INPUTS", "OUTPUTS", "signal_unit", "signal_description", "FMI_BASE_UNITS", "fmi_unit",
           "SATELLITE_QUANTITIES", "unit_of_kind"]

#: name -> (kind, description); kind selects the unit.
INPUTS = {
    "torque": ("moment", "torque on the body about the centre of mass"),
    "force": ("force", "transverse force on the body at the centre of mass"),
    "thruster": ("force", "transverse force on the body at the root of boom 1 (the ATS-D microthruster)"),
}

OUTPUTS = {
    "attitude": ("angle", "rotation of the body (rigid-body and elastic)"),
    "rate": ("angular_rate", "rotation rate of the body"),
    "translation": ("length", "transverse displacement of the body's centre"),
    "tip_deflection_1": ("length", "elastic deflection of the tip of boom 1 from the body-fixed axis"),
    "tip_deflection_2": ("length", "elastic deflection of the tip of boom 2 from the body-fixed axis"),
    "root_moment_1": ("moment", "bending moment at the root of boom 1"),
    "root_moment_2": ("moment", "bending moment at the root of boom 2"),
}

_UNITS = {
    "US": {"moment": "ft lb", "force": "lb", "angle": "rad", "angular_rate": "rad/s", "length": "ft"},
    "SI": {"moment": "N m", "force": "N", "angle": "rad", "angular_rate": "rad/s", "length": "m"},
}


#: SI unit names as FMI 2.0 and SSP spell them -> exponents of the SI base
#: units (the attributes of a BaseUnit element); covers every FMU variable.
FMI_BASE_UNITS = {
    "1": {},
    "kg": {"kg": 1},
    "kg.m2": {"kg": 1, "m": 2},
    "m": {"m": 1},
    "kg/m": {"kg": 1, "m": -1},
    "N": {"kg": 1, "m": 1, "s": -2},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "N.m2": {"kg": 1, "m": 3, "s": -2},
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
    "s": {"s": 1},
}


#: the `Satellite` quantities as FMU variables: (attribute, SI unit in FMI
#: spelling, description), shared by the pythonfmu and the native plant FMUs
SATELLITE_QUANTITIES = (
    ("body_mass", "kg", "mass of the rigid body without booms and tips"),
    ("body_inertia", "kg.m2", "rotational inertia of the rigid body about its centre of mass"),
    ("body_radius", "m", "distance from the centre of mass to each boom root"),
    ("boom_length", "m", "length of one boom"),
    ("boom_mass_per_length", "kg/m", "mass per unit length of each boom"),
    ("boom_bending_stiffness", "N.m2", "bending stiffness EI of each boom"),
    ("tip_mass", "kg", "point mass at each boom tip"),
)


def unit_of_kind(kind, units="SI"):
    """The unit of a signal kind ("moment", "force", "angle", "angular_rate", "length") in `units`."""
    return _UNITS[units][kind]


def fmi_unit(name):
    """The SI unit of signal `name` as FMI spells it ("N.m" for N m)."""
    return signal_unit(name, "SI").replace(" ", ".")


def signal_unit(name, units="SI"):
    """The unit of input or output `name` in unit system `units`."""
    table = INPUTS if name in INPUTS else OUTPUTS
    if name not in table:
        raise ValueError(f"unknown signal {name!r}; inputs: {list(INPUTS)}, outputs: {list(OUTPUTS)}")
    return _UNITS[units][table[name][0]]


def signal_description(name):
    """One line describing input or output `name`."""
    table = INPUTS if name in INPUTS else OUTPUTS
    if name not in table:
        raise ValueError(f"unknown signal {name!r}; inputs: {list(INPUTS)}, outputs: {list(OUTPUTS)}")
    return table[name][1]
