"""Force distributions on the satellite and their modal (generalized) forces.

A distribution is a set of transverse point forces at stations u (measured
from the centre of mass, positive toward boom 1) and couples about the
centre of mass, in the satellite's units.  A force on the body at a boom
root is a force at the centre of mass plus a couple of that force times R;
the generalized force on a mode, integral F(x) w_n(x) dx, handles that by
itself, because the body's displacement at u = R is w_n(0) + R theta_n.
"""

__all__ = ["ForceDistribution"]

import math
from dataclasses import dataclass

import numpy as np


def _finite(name, value):
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return value


@dataclass(frozen=True)
class ForceDistribution:
    """Point forces and couples per unit of the forcing intensity f(t).

    Attributes
    ----------
    stations : tuple of float
        Stations u of the point forces (length unit).
    forces : tuple of float
        Transverse forces at those stations (force unit).
    couple : float
        Total couple about the centre of mass (force * length).
    """

    stations: tuple = ()
    forces: tuple = ()
    couple: float = 0.0

    def __post_init__(self):
        stations = tuple(_finite("station", u) for u in self.stations)
        forces = tuple(_finite("force", f) for f in self.forces)
        if len(stations) != len(forces):
            raise ValueError(f"{len(stations)} stations but {len(forces)} forces")
        object.__setattr__(self, "stations", stations)
        object.__setattr__(self, "forces", forces)
        object.__setattr__(self, "couple", _finite("couple", self.couple))

    @classmethod
    def point(cls, station, force):
        """A transverse point force `force` at station u = `station`."""
        return cls((station,), (force,))

    @classmethod
    def couple_about_centre(cls, moment):
        """A couple `moment` (force * length) on the body about the centre of mass."""
        return cls(couple=moment)

    @classmethod
    def at_boom_root(cls, satellite, force, boom=1):
        """A force on the body at the root of `boom` (u = +R or -R): the ATS-D microthruster."""
        if boom not in (1, 2):
            raise ValueError(f"boom must be 1 or 2, got {boom!r}")
        return cls.point(satellite.body_radius if boom == 1 else -satellite.body_radius, force)

    def __add__(self, other):
        return ForceDistribution(self.stations + other.stations, self.forces + other.forces,
                                 self.couple + other.couple)

    def scaled(self, factor):
        """The distribution times `factor`."""
        return ForceDistribution(self.stations, tuple(factor * f for f in self.forces),
                                 factor * self.couple)

    @property
    def resultant_force(self):
        """Sum of the transverse forces."""
        return math.fsum(self.forces)

    @property
    def resultant_moment(self):
        """Moment about the centre of mass: sum u_j F_j plus the couple."""
        return math.fsum(u * f for u, f in zip(self.stations, self.forces)) + self.couple

    def symmetric_part(self):
        """Half of each force at u and half at -u: excites only symmetric modes."""
        stations = self.stations + tuple(-u for u in self.stations)
        forces = tuple(0.5 * f for f in self.forces) * 2
        return ForceDistribution(stations, forces, 0.0)

    def antisymmetric_part(self):
        """Half of each force at u, minus half at -u, and the couple: excites only
        antisymmetric modes.  The two parts add up to the distribution."""
        stations = self.stations + tuple(-u for u in self.stations)
        forces = tuple(0.5 * f for f in self.forces) + tuple(-0.5 * f for f in self.forces)
        return ForceDistribution(stations, forces, self.couple)

    def generalized_forces(self, modes):
        """integral F w_n over the system for each mode, shape (N,).

        Parameters
        ----------
        modes : NaturalModes
            Flexible and/or rigid-body modes (mass-normalized).
        """
        total = np.zeros(len(modes))
        if self.stations:
            total += modes.displacement(np.array(self.stations)) @ np.array(self.forces)
        if self.couple:
            total += self.couple * modes.hub_rotation
        return total
