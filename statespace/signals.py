"""The names, units and descriptions of every plant signal, in one place.

The same names are used by the python-control plant, the FMU variables and
the result files.  Units are given per unit system; FMU variables are SI.
"""

__all__ = ["INPUTS", "OUTPUTS", "signal_unit", "signal_description"]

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
