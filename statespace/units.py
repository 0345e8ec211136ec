"""Unit systems a satellite description may use.

A satellite lives in one consistent unit system: US customary as in Frisch
(1968) (slug, ft, lb, s) or SI (kg, m, N, s).  FMU variables are always SI;
the conversion factors here are the one place they are defined.
"""

__all__ = ["UNIT_SYSTEMS", "UnitSystem", "unit_system"]

from dataclasses import dataclass


@dataclass(frozen=True)
class UnitSystem:
    """Names and SI conversion factors of one consistent unit system.

    Attributes
    ----------
    name : str
        ``"US"`` or ``"SI"``.
    mass, length, force, inertia, mass_per_length, bending_stiffness, moment : str
        Unit names, for messages, tables and plot labels.
    standard_gravity : float
        g0 in length/s^2, used to turn a weight into a mass (m = W/g0).
    kg_per_mass, m_per_length, n_per_force : float
        SI value of one unit of mass, length and force.
    """

    name: str
    mass: str
    length: str
    force: str
    inertia: str
    mass_per_length: str
    bending_stiffness: str
    moment: str
    standard_gravity: float
    kg_per_mass: float
    m_per_length: float
    n_per_force: float


# Exact by definition: 1 ft = 0.3048 m, g0 = 9.80665 m/s^2, 1 lbf = 1 lb * g0,
# and 1 slug = 1 lbf s^2 / ft.
_FT_M = 0.3048
_G0_SI = 9.80665
_LBF_N = 0.45359237 * _G0_SI
_SLUG_KG = _LBF_N / _FT_M

US = UnitSystem(
    name="US", mass="slug", length="ft", force="lb", inertia="slug ft^2",
    mass_per_length="slug/ft", bending_stiffness="lb ft^2", moment="ft lb",
    standard_gravity=_G0_SI / _FT_M,
    kg_per_mass=_SLUG_KG, m_per_length=_FT_M, n_per_force=_LBF_N,
)
SI = UnitSystem(
    name="SI", mass="kg", length="m", force="N", inertia="kg m^2",
    mass_per_length="kg/m", bending_stiffness="N m^2", moment="N m",
    standard_gravity=_G0_SI,
    kg_per_mass=1.0, m_per_length=1.0, n_per_force=1.0,
)

UNIT_SYSTEMS = {"US": US, "SI": SI}


def unit_system(name):
    """Return the `UnitSystem` called `name` (``"US"`` or ``"SI"``)."""
    try:
        return UNIT_SYSTEMS[name]
    except (KeyError, TypeError):
        raise ValueError(
            f"units must be one of {sorted(UNIT_SYSTEMS)}, got {name!r}") from None
