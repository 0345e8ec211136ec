"""The symmetric double-beam satellite: description, validation, totals.

A rigid central body (mass, rotational inertia about its centre of mass,
radius R) carries two identical, diametrically opposed, uniform
Euler-Bernoulli booms (length L0, mass per length rho, bending stiffness EI),
each with a point tip mass (Frisch 1968, section 1).  All quantities are in
the satellite's own unit system (``"US"``: slug, ft, lb, s as in the paper;
``"SI"``: kg, m, N, s).
"""

__all__ = ["Satellite", "SatelliteRatios", "read_satellite_document"]

import math
import stat
import tomllib
from dataclasses import dataclass, fields, replace
from pathlib import Path

from .limits import MAX_SATELLITE_FILE_BYTES
from .units import SI, unit_system
from .validation import positive_number


@dataclass(frozen=True)
class SatelliteRatios:
    """The dimensionless groups on which the roots lambda*L0 depend.

    Attributes
    ----------
    tip_to_boom_mass : float
        WT/WB = m_tip / (rho L0).
    body_to_boom_mass : float
        Ws/WB = m_body / (rho L0).
    body_to_boom_pair_inertia : float
        Is/IB with IB = rho (2 L0)^3 / 12, the inertia of one beam of length
        2 L0 about its centroid (the paper's definition).
    radius_ratio : float
        R* = R / L0.
    """

    tip_to_boom_mass: float
    body_to_boom_mass: float
    body_to_boom_pair_inertia: float
    radius_ratio: float


#: rad/s: sqrt(EI/rho)/L0^2 of every satellite lies here, so that w^2 = (lambda L0)^4 scale^2 of
#: each of up to 10,000 modes ((lambda L0)^4 < 1e18) neither underflows to a rigid mode nor overflows
FREQUENCY_SCALE_RANGE = (1e-60, 1e60)

# (name, unit attribute of UnitSystem, may be zero)
_PARAMETERS = (
    ("body_mass", "mass", True),
    ("body_inertia", "inertia", True),
    ("body_radius", "length", True),
    ("boom_length", "length", False),
    ("boom_mass_per_length", "mass_per_length", False),
    ("boom_bending_stiffness", "bending_stiffness", False),
    ("tip_mass", "mass", True),
)


def _check_parameter(name, value, may_be_zero, unit):
    return positive_number(name, value, allow_zero=may_be_zero, unit=unit)


def read_satellite_document(path):
    """Parse a satellite description file into a nested mapping, with the file-reading guards.

    Shared by both schemas (`Satellite.from_toml`, `GeneralSatellite.from_toml`).

    Parameters
    ----------
    path : str or Path
        The TOML file.

    Returns
    -------
    dict
        The parsed TOML document.

    Raises
    ------
    ValueError
        One line naming the file: not a file name, not found, a directory,
        not a regular file (a FIFO would block, /dev/zero never end), more
        than `MAX_SATELLITE_FILE_BYTES`, unreadable, not UTF-8, not TOML.
    """
    if not isinstance(path, (str, Path)):
        raise ValueError(f"path must be a file name (str or Path), got {path!r}")
    path = Path(path)
    try:
        info = path.stat()
        if stat.S_ISREG(info.st_mode) and info.st_size > MAX_SATELLITE_FILE_BYTES:
            raise ValueError(f"satellite file {path} has {info.st_size} bytes, more than the "
                             f"{MAX_SATELLITE_FILE_BYTES} a satellite description may have")
        if not stat.S_ISREG(info.st_mode) and not stat.S_ISDIR(info.st_mode):
            # a FIFO would block and /dev/zero never end
            raise ValueError(f"satellite file {path} is not a regular file")
        with path.open("rb") as handle:
            try:
                document = tomllib.load(handle)
            except (tomllib.TOMLDecodeError, UnicodeDecodeError):
                raise
            except ValueError as error:     # an integer of more than 4300 digits: int() refuses it
                raise ValueError(f"{path}: not valid TOML: {error}") from None
    except FileNotFoundError:
        raise ValueError(f"satellite file not found: {path}") from None
    except IsADirectoryError:
        raise ValueError(f"satellite file {path} is a directory, not a TOML file") from None
    except OSError as error:
        raise ValueError(f"satellite file {path} cannot be read: {error.strerror or error}") from None
    except UnicodeDecodeError as error:
        raise ValueError(f"{path}: not a UTF-8 text file (byte {error.start}: {error.reason}); "
                         f"TOML files are UTF-8") from None
    except tomllib.TOMLDecodeError as error:
        raise ValueError(f"{path}: not valid TOML: {error}") from None
    return document


@dataclass(frozen=True)
class Satellite:
    """A symmetric double-beam satellite in one consistent unit system.

    Parameters
    ----------
    body_mass : float
        Mass of the rigid body without booms and tips (slug | kg), >= 0.
    body_inertia : float
        Rotational inertia of the rigid body about its centre of mass, normal
        to the plane of vibration (slug ft^2 | kg m^2), >= 0.
    body_radius : float
        R, distance from the centre of mass to each boom root (ft | m), >= 0.
    boom_length : float
        L0, length of one boom (ft | m), > 0.
    boom_mass_per_length : float
        rho (slug/ft | kg/m), > 0.
    boom_bending_stiffness : float
        EI (lb ft^2 | N m^2), > 0.
    tip_mass : float
        Point mass at each boom tip (slug | kg), >= 0.
    units : {"US", "SI"}
        The unit system of every quantity above.
    name : str
        A label for tables and plots.

    Zero body mass, inertia, radius or tip mass are legal: they are the
    limiting cases of Frisch's Figure 8.  Anything else out of range raises
    `ValueError` naming the parameter, its value and the accepted range; so
    do parameters whose derived quantities leave floating point (the total
    inertia, the mass ratios) and a frequency scale sqrt(EI/rho)/L0^2
    outside [1e-60, 1e60] rad/s.

    Examples
    --------
    >>> sat = Satellite.ats_d()
    >>> round(sat.ratios.tip_to_boom_mass, 4)
    4.9559
    """

    body_mass: float
    body_inertia: float
    body_radius: float
    boom_length: float
    boom_mass_per_length: float
    boom_bending_stiffness: float
    tip_mass: float
    units: str = "US"
    name: str = "satellite"

    def __post_init__(self):
        system = unit_system(self.units)
        for attr, unit_attr, may_be_zero in _PARAMETERS:
            value = _check_parameter(attr, getattr(self, attr), may_be_zero,
                                     getattr(system, unit_attr))
            object.__setattr__(self, attr, value)
        if not isinstance(self.name, str):
            raise ValueError(f"name must be a string, got {self.name!r}")
        self._check_representable()

    def _check_representable(self):
        """Refuse parameters whose derived quantities overflow or vanish in floating point.

        Each parameter may be finite and in range while, say, L0 = 1e300
        makes the system inertia (R + L0)^3 overflow, or L0 = 1e-300 makes
        sqrt(EI/rho)/L0^2 infinite: every later number would be inf or NaN.
        """
        system = self.unit_system
        derived = (("boom mass rho L0", lambda: self.boom_mass, system.mass),
                   ("total mass", lambda: self.total_mass, system.mass),
                   ("total inertia", lambda: self.total_inertia, system.inertia),
                   ("frequency scale sqrt(EI/rho)/L0^2", lambda: self.frequency_scale, "rad/s"),
                   ("R/L0", lambda: self.ratios.radius_ratio, ""),
                   ("WT/WB", lambda: self.ratios.tip_to_boom_mass, ""),
                   ("Ws/WB", lambda: self.ratios.body_to_boom_mass, ""),
                   ("Is/IB", lambda: self.ratios.body_to_boom_pair_inertia, ""),
                   ("I_body/(rho L0^3)", lambda: self.body_inertia / (self.boom_mass_per_length
                                                                       * self.boom_length**3), ""))
        for label, compute, unit in derived:
            try:
                value = compute()
            except (OverflowError, ZeroDivisionError):
                value = math.inf
            positive = label in ("boom mass rho L0", "total mass", "total inertia",
                                 "frequency scale sqrt(EI/rho)/L0^2")
            if not math.isfinite(value) or (positive and value <= 0):
                given = ", ".join(f"{attr} = {getattr(self, attr)!r}" for attr, _, _ in _PARAMETERS)
                unit = f" {unit}" if unit else ""
                raise ValueError(f"parameters too extreme for floating point: the {label} is {value!r}"
                                 f"{unit} (it must be finite{' and > 0' if positive else ''}); "
                                 f"given {given} ({self.units} units)")
        scale = self.frequency_scale
        if not FREQUENCY_SCALE_RANGE[0] <= scale <= FREQUENCY_SCALE_RANGE[1]:
            low, high = FREQUENCY_SCALE_RANGE
            raise ValueError(f"parameters too extreme for floating point: the frequency scale "
                             f"sqrt(EI/rho)/L0^2 is {scale!r} rad/s; accepted range is [{low:g}, {high:g}] "
                             f"rad/s, where w^2 of every mode stays in floating-point range (given "
                             f"boom_length = {self.boom_length!r}, boom_mass_per_length = "
                             f"{self.boom_mass_per_length!r}, boom_bending_stiffness = "
                             f"{self.boom_bending_stiffness!r}, {self.units} units)")

    # -- construction -----------------------------------------------------
    @classmethod
    def ats_d(cls):
        """The double-beam model of ATS-D, Frisch (1968) Table 1 (US units).

        Body weight 641.4 lb, body inertia 76.9 slug ft^2, R = 2 ft,
        L0 = 123.5 ft, rho = 0.8125e-3 slug/ft, EI = 26 lb ft^2, tip weight
        16 lb; weights become masses with standard gravity.
        """
        return cls.from_weights(
            body_weight=641.4, body_inertia=76.9, body_radius=2.0,
            boom_length=123.5, boom_mass_per_length=0.8125e-3,
            boom_bending_stiffness=26.0, tip_weight=16.0, units="US",
            name="ATS-D double-beam model")

    @classmethod
    def from_weights(cls, *, body_weight, tip_weight, units="US", **kwargs):
        """Build from weights (lb in US, N in SI) instead of masses, m = W/g0."""
        system = unit_system(units)
        masses = {}
        for key, weight in (("body_weight", body_weight), ("tip_weight", tip_weight)):
            w = _check_parameter(key, weight, True, system.force)
            masses[key.replace("weight", "mass")] = w / system.standard_gravity
        return cls(units=units, **masses, **kwargs)

    @classmethod
    def from_si(cls, **kwargs):
        """Build from SI quantities (kg, m, N); keywords as for `Satellite`."""
        return cls(units="SI", **kwargs)

    @classmethod
    def from_toml(cls, path):
        """Read a satellite from a TOML file.

        The file has ``name`` (optional), ``units`` (``"US"`` or ``"SI"``), a
        ``[body]`` table with ``mass`` or ``weight``, ``inertia``, ``radius``,
        and a ``[booms]`` table with ``length``, ``mass_per_length``,
        ``bending_stiffness`` and ``tip_mass`` or ``tip_weight``.  Weights are
        in lb (US) or N (SI).  An unknown key, a missing key or a wrong type
        raises `ValueError` naming the key.  A file of the general schema
        (``[[boom]]`` tables) gives a
        `statespace.general_satellite.GeneralSatellite` (see `from_mapping`).
        """
        document = read_satellite_document(path)
        return cls.from_mapping(document, source=str(path))

    @classmethod
    def from_mapping(cls, document, source="satellite description"):
        """Build from a nested mapping of the TOML layout (see `from_toml`).

        A document with a ``boom`` key (an array of ``[[boom]]`` tables) is
        the general schema and gives a
        `statespace.general_satellite.GeneralSatellite`; one with ``booms``
        is the paper's schema and gives a `Satellite`; both keys in one
        document raise `ValueError`, and so does a ``thruster`` key
        (``[[thruster]]`` tables) in the paper's schema.
        """
        def fail(message):
            raise ValueError(f"{source}: {message}")

        if not isinstance(document, dict):
            fail(f"must be a mapping of the TOML layout, got {type(document).__name__}")
        if "boom" in document:
            if "booms" in document:
                fail("both schemas in one file: give either [[boom]] tables (the general schema) "
                     "or one [booms] table (the paper's symmetric pair), not both")
            from .general_satellite import GeneralSatellite      # imports this module
            return GeneralSatellite.from_mapping(document, source=source)

        def take_table(mapping, key, where):
            if key not in mapping:
                fail(f"missing key '{where}{key}'")
            value = mapping[key]
            if not isinstance(value, dict):
                fail(f"key '{where}{key}' must be a table, got {type(value).__name__}")
            return value

        def check_keys(mapping, allowed, where):
            for key in mapping:
                if key not in allowed:
                    fail(f"unknown key '{where}{key}' (allowed: {', '.join(sorted(allowed))})")

        def number(mapping, key, where, may_be_zero, unit):
            if key not in mapping:
                fail(f"missing key '{where}{key}'")
            value = mapping[key]
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                fail(f"key '{where}{key}' must be a number, got {type(value).__name__} {value!r}")
            try:
                return _check_parameter(f"key '{where}{key}'", value, may_be_zero, unit)
            except ValueError as error:
                fail(str(error))

        def one_of(mapping, mass_key, weight_key, where):
            has_mass, has_weight = mass_key in mapping, weight_key in mapping
            if has_mass and has_weight:
                fail(f"give either '{where}{mass_key}' or '{where}{weight_key}', not both")
            if not (has_mass or has_weight):
                fail(f"missing key '{where}{mass_key}' (or '{where}{weight_key}')")
            if has_mass:
                return number(mapping, mass_key, where, True, system.mass)
            return number(mapping, weight_key, where, True, system.force) / system.standard_gravity

        if "thruster" in document:
            fail("[[thruster]] tables belong to the general schema ([[boom]] tables; "
                 "GeneralSatellite.from_satellite converts the paper's satellite to it): the paper's schema "
                 "([body] with radius, [booms]) has no thrusters, its plant's single 'thruster' input acts at "
                 "the root of boom 1")
        check_keys(document, {"name", "units", "body", "booms"}, "")
        units = document.get("units")
        if units is None:
            fail("missing key 'units' (\"US\" or \"SI\")")
        if units not in ("US", "SI"):
            fail(f"key 'units' must be \"US\" or \"SI\", got {units!r}")
        system = unit_system(units)
        name = document.get("name", "satellite")
        if not isinstance(name, str):
            fail(f"key 'name' must be a string, got {type(name).__name__}")
        body = take_table(document, "body", "")
        if "booms" not in document:
            fail("missing key 'booms' (the paper's [booms] table; or [[boom]] tables for the general schema)")
        booms = take_table(document, "booms", "")
        check_keys(body, {"mass", "weight", "inertia", "radius"}, "body.")
        check_keys(booms, {"length", "mass_per_length", "bending_stiffness",
                           "tip_mass", "tip_weight"}, "booms.")
        values = dict(
            body_mass=one_of(body, "mass", "weight", "body."),
            body_inertia=number(body, "inertia", "body.", True, system.inertia),
            body_radius=number(body, "radius", "body.", True, system.length),
            boom_length=number(booms, "length", "booms.", False, system.length),
            boom_mass_per_length=number(booms, "mass_per_length", "booms.", False, system.mass_per_length),
            boom_bending_stiffness=number(booms, "bending_stiffness", "booms.", False,
                                          system.bending_stiffness),
            tip_mass=one_of(booms, "tip_mass", "tip_weight", "booms."),
            units=units, name=name)
        try:
            return cls(**values)
        except ValueError as error:          # derived quantities out of floating-point range
            fail(str(error))

    def in_units(self, units):
        """The same satellite in another unit system (``"US"`` or ``"SI"``)."""
        target = unit_system(units)
        if target.name == self.units:
            return self
        s = unit_system(self.units)
        kg = s.kg_per_mass / target.kg_per_mass
        m = s.m_per_length / target.m_per_length
        n = s.n_per_force / target.n_per_force
        return replace(
            self, units=target.name,
            body_mass=self.body_mass * kg,
            body_inertia=self.body_inertia * kg * m**2,
            body_radius=self.body_radius * m,
            boom_length=self.boom_length * m,
            boom_mass_per_length=self.boom_mass_per_length * kg / m,
            boom_bending_stiffness=self.boom_bending_stiffness * n * m**2,
            tip_mass=self.tip_mass * kg)

    def to_si(self):
        """The same satellite in SI units (kg, m, N)."""
        return self.in_units(SI.name)

    def as_dict(self):
        """The parameters as a plain dict (for JSON and FMU start values)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    # -- derived quantities ------------------------------------------------
    @property
    def unit_system(self):
        """The `UnitSystem` of this description."""
        return unit_system(self.units)

    @property
    def boom_mass(self):
        """Mass of one boom, rho L0 (mass unit)."""
        return self.boom_mass_per_length * self.boom_length

    @property
    def total_mass(self):
        """Mass of the whole system: body, both booms, both tips (mass unit)."""
        return self.body_mass + 2.0 * (self.boom_mass + self.tip_mass)

    @property
    def total_inertia(self):
        """Rotational inertia of the whole system about its centre of mass.

        Body, both booms (uniform rods from R to R + L0) and both tip point
        masses at R + L0, in mass * length^2.
        """
        r, l0 = self.body_radius, self.boom_length
        boom = self.boom_mass_per_length * ((r + l0)**3 - r**3) / 3.0
        return self.body_inertia + 2.0 * (boom + self.tip_mass * (r + l0)**2)

    @property
    def frequency_scale(self):
        """sqrt(EI/rho)/L0^2 (rad/s): omega_n = (lambda_n L0)^2 * this."""
        return math.sqrt(self.boom_bending_stiffness
                         / self.boom_mass_per_length) / self.boom_length**2

    @property
    def ratios(self):
        """The paper's dimensionless ratios WT/WB, Ws/WB, Is/IB, R*."""
        boom_pair_inertia = self.boom_mass_per_length * (2.0 * self.boom_length)**3 / 12.0
        return SatelliteRatios(
            tip_to_boom_mass=self.tip_mass / self.boom_mass,
            body_to_boom_mass=self.body_mass / self.boom_mass,
            body_to_boom_pair_inertia=self.body_inertia / boom_pair_inertia,
            radius_ratio=self.body_radius / self.boom_length)
