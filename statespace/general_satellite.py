"""Any satellite: a rigid body with K >= 1 straight uniform booms in three dimensions.

The description of issue 10 (docs/model.md, "Beyond the paper"): a rigid body
(mass, inertia tensor about its centre of mass in body axes, centre of mass at
the origin of the body axes) and booms clamped at root points ``r``, each along
a unit ``direction`` e with a ``lateral`` cross-section axis a1 (a2 = e x a1),
two bending stiffnesses, optional torsion, and a tip body (mass at the tip
point, inertia tensor about the tip point in the boom's (e, a1, a2) axes).
Thrusters (forces of fixed direction and magnitude at a point of the body or
at a distance along a boom, the plant's inputs) are part of the description.
This module validates a description and gives its rigid-body mass
properties; the modes are elsewhere.  All quantities are in the satellite's
own unit system (``"US"``: slug, ft, lb, s; ``"SI"``: kg, m, N, s).

Every error is one `ValueError` line naming the boom or thruster and the TOML
key, the value and the accepted range.  Boom and thruster names become signal
names, so each is a Python identifier, unique among the booms and thrusters
together and none of `RESERVED_SIGNAL_NAMES`.
"""

__all__ = ["RigidBody", "Boom", "Thruster", "GeneralSatellite"]

import math
import numbers
from dataclasses import dataclass, fields, replace
from functools import cached_property

import numpy as np

from .limits import MAX_BOOMS
from .satellite import FREQUENCY_SCALE_RANGE, Satellite, read_satellite_document
from .units import unit_system
from .validation import positive_number

#: an inertia tensor may be unsymmetric by this much of its largest entry (rounding in a user's tool)
SYMMETRY_TOLERANCE = 1e-9
#: principal moments may break >= 0 and I1 + I2 >= I3 by this much of the largest (a thin rod: I1 = 0)
INERTIA_TOLERANCE = 1e-10
#: a lateral whose part perpendicular to the boom is below this fraction of its length is along the boom
ALONG_BOOM_TOLERANCE = 1e-6
#: a vector whose squared length is 1 to this many machine epsilons is kept as given, already unit (so
#: that a direction written by `GeneralSatellite.as_dict` reads back to the last bit)
UNIT_TOLERANCE_EPS = 8
#: the inertia about the centre of mass is positive definite if its smallest principal moment exceeds
#: this fraction of the largest (rounding of an exactly zero moment stays well below it)
DEFINITE_TOLERANCE = 1e-12

#: thrusters of one satellite (a real one has 8 to 24)
MAX_THRUSTERS = 100
#: the plant's fixed signal names, which no boom or thruster may take
RESERVED_SIGNAL_NAMES = ("torque_x", "torque_y", "torque_z", "force_x", "force_y", "force_z",
                         "attitude_x", "attitude_y", "attitude_z", "rate_x", "rate_y", "rate_z",
                         "translation_x", "translation_y", "translation_z")
#: a thruster on a boom may lie this fraction of the boom's length beyond its tip (rounding of units)
DISTANCE_TOLERANCE = 1e-12

_BODY_KEYS = ("mass", "weight", "inertia")
_BOOM_KEYS = ("name", "root", "direction", "lateral", "length", "mass_per_length", "bending_stiffness",
              "torsional_stiffness", "polar_inertia_per_length", "tip_mass", "tip_weight", "tip_inertia")
_REQUIRED_BOOM_KEYS = ("root", "direction", "length", "mass_per_length", "bending_stiffness")
_THRUSTER_KEYS = ("name", "position", "boom", "distance", "direction", "thrust")
_REQUIRED_THRUSTER_KEYS = ("direction", "thrust")


# -- checks of one value, shared by the dataclasses and the file reader (which adds unit names) ---------

def _unit(unit):
    return f" {unit}" if unit else ""


def _brief(value, most=80):
    """repr(value) cut to `most` characters: a message stays one short line whatever was given."""
    try:
        text = repr(value)
    except ValueError:                       # an int of more than 4300 digits has no repr
        return f"<{type(value).__name__} too large to show>"
    return text if len(text) <= most else text[:most - 3] + "..."


def _real(label, value, unit=""):
    """`value` as a finite float of any sign, else `ValueError` naming `label`."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{label} must be a finite real number{_unit(unit)}, got "
                         f"{type(value).__name__} {_brief(value)}")
    try:
        number = float(value)
    except OverflowError:                   # an int beyond floating point, e.g. 10**400 from TOML
        digits = len(str(abs(int(value))))
        raise ValueError(f"{label} = an integer of {digits} digits{_unit(unit)} is out of range: "
                         f"it must be a finite real number") from None
    if not math.isfinite(number):
        raise ValueError(f"{label} = {number!r}{_unit(unit)} is out of range: it must be a finite real number")
    return number


def _sequence(label, value, length, what):
    """`value` as a list of `length` items, else `ValueError` saying `what` was expected."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, (list, tuple)):
        raise ValueError(f"{label} must be {what}, got {type(value).__name__} {_brief(value)}")
    if len(value) != length:
        raise ValueError(f"{label} must be {what}, got {len(value)} values")
    return list(value)


def _read_only(array):
    array = np.array(array, dtype=float)
    array.setflags(write=False)
    return array


def _vector(label, value, unit=""):
    """A 3-vector of finite floats (read-only array, shape (3,))."""
    items = _sequence(label, value, 3, f"3 numbers [x, y, z]{_unit(unit)}")
    return _read_only([_real(f"{label} entry {i + 1}", item, unit) for i, item in enumerate(items)])


def _is_unit(vector):
    """True when |vector|^2 is 1 to `UNIT_TOLERANCE_EPS` machine epsilons (rounding of a normalized vector)."""
    return abs(float(np.dot(vector, vector)) - 1.0) <= UNIT_TOLERANCE_EPS * np.finfo(float).eps


def _unit_vector(label, value):
    """A nonzero 3-vector made of length 1 (scaled first, so that 1e300 or 1e-320 entries work).

    One already of length 1 (to rounding, `_is_unit`) is returned as given.
    """
    vector = _vector(label, value)
    if _is_unit(vector):
        return vector
    scale = np.max(np.abs(vector))
    if scale == 0:
        raise ValueError(f"{label} = {vector.tolist()} is zero: it must be a nonzero vector")
    vector = vector / scale
    return vector / np.linalg.norm(vector)


def _format(values):
    return "[" + ", ".join(f"{v:.9g}" for v in values) + "]"


def _signal_name(label, name):
    """Refuse a boom or thruster `name` (a str) that cannot become a signal name; `label` names the part."""
    if not name.isidentifier():
        raise ValueError(f"{label}: key 'name' must be a Python identifier (letters, digits and underscores, "
                         f"not starting with a digit, e.g. 'antenna_plus_y'): signal names are built from it")
    if name in RESERVED_SIGNAL_NAMES:
        raise ValueError(f"{label}: key 'name' is one of the plant's fixed signal names "
                         f"({', '.join(RESERVED_SIGNAL_NAMES)}); choose another")


def _inertia(label, value, unit=""):
    """An inertia tensor (read-only (3, 3)) from 3 principal moments or a 3x3 table.

    Symmetric (to `SYMMETRY_TOLERANCE`, then symmetrized), positive
    semi-definite and satisfying the triangle inequality of its principal
    moments, I1 + I2 >= I3 (both to `INERTIA_TOLERANCE` of the largest).
    """
    what = f"3 numbers (principal moments) or a 3x3 table [[.., .., ..], ..] of numbers{_unit(unit)}"
    if isinstance(value, np.ndarray):
        value = value.tolist()
    items = _sequence(label, value, 3, what)
    if all(not isinstance(item, (list, tuple)) for item in items):
        tensor = np.diag([positive_number(f"{label} entry {i + 1}", item, allow_zero=True, unit=unit)
                          for i, item in enumerate(items)])
    elif all(isinstance(item, (list, tuple)) for item in items):
        rows = [_sequence(f"{label} row {i + 1}", row, 3, "3 numbers") for i, row in enumerate(items)]
        tensor = np.array([[_real(f"{label} entry ({i + 1}, {j + 1})", x, unit) for j, x in enumerate(row)]
                           for i, row in enumerate(rows)])
    else:
        raise ValueError(f"{label} must be {what}, got {_brief(value)}")
    scale = float(np.max(np.abs(tensor)))
    if scale == 0:
        return _read_only(tensor)
    scaled = tensor / scale                  # entries in [-1, 1]: nothing below overflows
    asymmetry = np.abs(scaled - scaled.T)
    if np.max(asymmetry) > SYMMETRY_TOLERANCE:
        i, j = np.unravel_index(np.argmax(asymmetry), asymmetry.shape)
        raise ValueError(f"{label} is not symmetric: entry ({i + 1}, {j + 1}) = {float(tensor[i, j])!r} but "
                         f"({j + 1}, {i + 1}) = {float(tensor[j, i])!r}{_unit(unit)}; an inertia tensor is symmetric")
    scaled = 0.5 * (scaled + scaled.T)
    moments = np.linalg.eigvalsh(scaled)     # ascending
    with np.errstate(over="ignore"):        # only the message may show inf
        shown = _format(moments * scale)
    if moments[0] < -INERTIA_TOLERANCE * moments[2]:
        raise ValueError(f"{label} is not positive semi-definite: its principal moments are {shown}"
                         f"{_unit(unit)}; a moment of inertia is >= 0")
    if moments[0] + moments[1] < moments[2] * (1.0 - INERTIA_TOLERANCE):
        raise ValueError(f"{label} breaks the triangle inequality of principal moments: {shown}{_unit(unit)} "
                         f"has I1 + I2 < I3, which no rigid body has")
    if np.array_equal(tensor, tensor.T):
        return _read_only(tensor)            # as given, to the last bit
    return _read_only(0.5 * tensor + 0.5 * tensor.T)


def _bending_stiffness(label, value, unit=""):
    """(EI_1, EI_2) from one number (both planes) or two."""
    if isinstance(value, (list, tuple, np.ndarray)):
        items = _sequence(label, value, 2, f"one number (both planes) or two [EI_1, EI_2] (along lateral, "
                                           f"along direction x lateral){_unit(unit)}")
        return tuple(positive_number(f"{label} entry {i + 1}", item, unit=unit) for i, item in enumerate(items))
    stiffness = positive_number(label, value, unit=unit)
    return (stiffness, stiffness)


def _default_lateral(direction):
    """The body axis least aligned with `direction` (x before y before z on ties), made perpendicular."""
    axis = np.zeros(3)
    axis[int(np.argmin(np.abs(direction)))] = 1.0
    return _perpendicular_part(axis, direction)


def _perpendicular_part(vector, direction):
    """`vector` without its component along the unit `direction` (Gram-Schmidt, twice), normalized."""
    for _ in range(2):                       # the second pass removes what rounding left along e
        vector = vector - np.dot(vector, direction) * direction
    return vector / np.linalg.norm(vector)


def _point_inertia(mass, offset):
    """Inertia of a point `mass` at `offset` about the origin: m (|d|^2 I - d d^T), shape (3, 3)."""
    offset = np.asarray(offset, float)
    return mass * (np.dot(offset, offset) * np.eye(3) - np.outer(offset, offset))


def _skew(vector):
    """The cross-product matrix: skew(a) @ b = a x b."""
    x, y, z = vector
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


# -- equality of frozen dataclasses holding numpy arrays -------------------------------------------

def _frozen(value):
    if isinstance(value, np.ndarray):
        return (value.shape, tuple(value.ravel().tolist()))
    if isinstance(value, tuple):
        return tuple(_frozen(item) for item in value)
    return value


class _CompareFields:
    """Equality and hashing field by field, arrays by value (dataclass ``eq`` fails on arrays)."""

    def __eq__(self, other):
        if type(other) is not type(self):
            return NotImplemented
        return all(_frozen(getattr(self, f.name)) == _frozen(getattr(other, f.name)) for f in fields(self))

    def __hash__(self):
        return hash(tuple(_frozen(getattr(self, f.name)) for f in fields(self)))


# -- the description -------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class RigidBody(_CompareFields):
    """The satellite's rigid central body; its centre of mass is the origin of the body axes.

    Parameters
    ----------
    mass : float
        Mass (slug | kg), >= 0.
    inertia : array_like, shape (3,) or (3, 3)
        Inertia tensor about the body's centre of mass in body axes
        (slug ft^2 | kg m^2): 3 numbers are the principal moments on the
        diagonal.  Symmetric, positive semi-definite, principal moments
        satisfying I1 + I2 >= I3 (to a relative 1e-10).

    Attributes
    ----------
    mass : float
    inertia : ndarray, shape (3, 3)
        Read-only, symmetric.

    Examples
    --------
    >>> RigidBody(100.0, [30.0, 40.0, 50.0]).inertia.diagonal().tolist()
    [30.0, 40.0, 50.0]
    """

    mass: float
    inertia: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "mass", positive_number("key 'body.mass'", self.mass, allow_zero=True))
        object.__setattr__(self, "inertia", _inertia("key 'body.inertia'", self.inertia))


@dataclass(frozen=True, eq=False)
class Boom(_CompareFields):
    """A straight uniform Euler-Bernoulli boom clamped to the body, with a tip body.

    Parameters
    ----------
    root : array_like, shape (3,)
        Root point r, in body axes from the body's centre of mass (ft | m).
    direction : array_like, shape (3,)
        Direction e from root to tip (body axes), nonzero; made unit.
    length : float
        L (ft | m), > 0.
    mass_per_length : float
        rho (slug/ft | kg/m), > 0.
    bending_stiffness : float or (float, float)
        EI_1 for deflection along `lateral` (bending in the (e, a1) plane)
        and EI_2 for deflection along a2 = e x a1 (lb ft^2 | N m^2), > 0;
        one number is both.
    lateral : array_like, shape (3,), optional
        The cross-section axis a1, in body axes.  Required when EI_1 != EI_2
        or the tip inertia is not axisymmetric about e (an off-diagonal
        entry or unequal transverse moments); its component along e is
        removed and it is made unit; one along e is refused.  Omitted: the
        body axis least aligned with e (x before y before z on ties) made
        perpendicular to e, e.g. y for a boom along x, x for one along y or z.
    torsional_stiffness : float or None, optional
        GJ (lb ft^2 | N m^2), > 0; None: torsionally rigid.
    polar_inertia_per_length : float, optional
        rho I_p, mass moment of inertia per length about e (slug ft | kg m), >= 0.
    tip_mass : float, optional
        Mass of the tip body, its centre of mass at the tip point (slug | kg), >= 0.
    tip_inertia : array_like, shape (3,) or (3, 3), optional
        Inertia tensor of the tip body about the tip point in (e, a1, a2)
        axes (slug ft^2 | kg m^2), as for `RigidBody.inertia`; default 0.
    name : str or None, optional
        A Python identifier (signal names are built from it), unique among
        the satellite's booms and thrusters, none of `RESERVED_SIGNAL_NAMES`;
        None gets ``boom_k`` from `GeneralSatellite`.

    Attributes
    ----------
    root, direction, lateral : ndarray, shape (3,)
        Read-only; `direction` and `lateral` unit and perpendicular.
    bending_stiffness : (float, float)
        (EI_1, EI_2).
    tip_inertia : ndarray, shape (3, 3)
        Read-only, in (e, a1, a2) axes.
    length, mass_per_length, torsional_stiffness, polar_inertia_per_length, tip_mass, name

    Notes
    -----
    The stored `lateral` is the resolved a1, so ``dataclasses.replace(boom,
    direction=...)`` keeps it: give ``lateral=None`` (or a new one) with a
    new direction.  Messages name the parameter as its TOML key, e.g.
    ``boom 'mag': key 'length' = -1.0 is out of range: ...``.

    Examples
    --------
    >>> boom = Boom(root=[1, 0, 0], direction=[2, 0, 0], length=10.0, mass_per_length=0.1,
    ...             bending_stiffness=[50.0, 80.0], lateral=[1, 0, 1])
    >>> boom.axes.tolist()
    [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]
    >>> boom.tip_point.tolist(), boom.mass
    ([11.0, 0.0, 0.0], 1.0)
    """

    root: np.ndarray
    direction: np.ndarray
    length: float
    mass_per_length: float
    bending_stiffness: tuple
    lateral: np.ndarray = None
    torsional_stiffness: float = None
    polar_inertia_per_length: float = 0.0
    tip_mass: float = 0.0
    tip_inertia: np.ndarray = (0.0, 0.0, 0.0)
    name: str = None

    def __post_init__(self):
        if self.name is not None and not isinstance(self.name, str):
            raise ValueError(f"boom: key 'name' must be a string, got {type(self.name).__name__} {_brief(self.name)}")
        label = self.label
        if self.name is not None:
            _signal_name(label, self.name)

        def key(name):
            return f"{label}: key '{name}'"

        def put(name, value):
            object.__setattr__(self, name, value)

        direction = _unit_vector(key("direction"), self.direction)
        put("root", _vector(key("root"), self.root))
        put("length", positive_number(key("length"), self.length))
        put("mass_per_length", positive_number(key("mass_per_length"), self.mass_per_length))
        put("bending_stiffness", _bending_stiffness(key("bending_stiffness"), self.bending_stiffness))
        if self.torsional_stiffness is not None:
            put("torsional_stiffness", positive_number(key("torsional_stiffness"), self.torsional_stiffness))
        put("polar_inertia_per_length", positive_number(key("polar_inertia_per_length"),
                                                        self.polar_inertia_per_length, allow_zero=True))
        put("tip_mass", positive_number(key("tip_mass"), self.tip_mass, allow_zero=True))
        tip = _inertia(key("tip_inertia"), self.tip_inertia)
        put("tip_inertia", tip)
        if self.lateral is None:
            ei_1, ei_2 = self.bending_stiffness
            if ei_1 != ei_2:
                raise ValueError(f"{key('lateral')} is needed: the bending stiffnesses differ ({ei_1!r} and "
                                 f"{ei_2!r}), so the orientation of the cross-section matters")
            if tip[0, 1] != 0 or tip[0, 2] != 0 or tip[1, 2] != 0 or tip[1, 1] != tip[2, 2]:
                raise ValueError(f"{key('lateral')} is needed: the tip inertia {tip.tolist()} is not "
                                 f"axisymmetric about the boom, so the orientation of its axes matters")
            lateral = _default_lateral(direction)
        else:
            given = _vector(key("lateral"), self.lateral)
            shown = given.tolist()
            scale = np.max(np.abs(given))
            if scale == 0:
                raise ValueError(f"{key('lateral')} = {given.tolist()} is zero: it must be a nonzero vector "
                                 f"perpendicular to the boom")
            if _is_unit(given) and abs(float(np.dot(given, direction))) <= UNIT_TOLERANCE_EPS * np.finfo(float).eps:
                lateral = given              # already resolved (e.g. written by as_dict): kept to the last bit
            else:
                given = given / scale
                across = given - np.dot(given, direction) * direction
                if np.linalg.norm(across) <= ALONG_BOOM_TOLERANCE * np.linalg.norm(given):
                    raise ValueError(f"{key('lateral')} = {shown} is along the boom (direction "
                                     f"{_format(direction)}): it must have a part perpendicular to the direction")
                lateral = _perpendicular_part(given, direction)
        put("direction", _read_only(direction))
        put("lateral", _read_only(lateral))

    @property
    def label(self):
        """``boom 'name'`` for messages (``boom`` while unnamed)."""
        return "boom" if self.name is None else f"boom {self.name!r}"

    @property
    def axes(self):
        """Rows (e, a1, a2), shape (3, 3): v_local = axes @ v_body (read-only)."""
        return _read_only([self.direction, self.lateral, np.cross(self.direction, self.lateral)])

    @property
    def torsionally_rigid(self):
        """True when no torsional stiffness is given: the twist is the root's rotation about e."""
        return self.torsional_stiffness is None

    @property
    def mass(self):
        """rho L, the boom's own mass without the tip (slug | kg)."""
        return self.mass_per_length * self.length

    @property
    def tip_point(self):
        """r + L e, the tip in body axes (ft | m), shape (3,)."""
        return _read_only(self.root + self.length * self.direction)

    @property
    def tip_inertia_in_body_axes(self):
        """R^T J_t R: the tip inertia about the tip point in body axes (slug ft^2 | kg m^2), shape (3, 3)."""
        axes = self.axes
        return _read_only(axes.T @ self.tip_inertia @ axes)

    def inertia_about(self, point):
        """Inertia of the boom and its tip body about `point` (body axes), shape (3, 3).

        The boom is a uniform rod from r to r + L e: rho L (|d|^2 I - d d^T)
        with d the midpoint minus `point`, plus rho L^3/12 (I - e e^T), plus
        its polar inertia rho I_p L e e^T; the tip is a point mass at the tip
        plus the tip inertia in body axes (slug ft^2 | kg m^2).
        """
        e = self.direction
        midpoint = self.root + 0.5 * self.length * e
        rod = (_point_inertia(self.mass, midpoint - point)
               + self.mass * self.length * self.length / 12.0 * (np.eye(3) - np.outer(e, e))
               + self.polar_inertia_per_length * self.length * np.outer(e, e))
        return rod + _point_inertia(self.tip_mass, self.tip_point - point) + self.tip_inertia_in_body_axes

    def first_moment(self):
        """Sum of mass times position of the boom and its tip, body axes (slug ft | kg m), shape (3,)."""
        return self.mass * (self.root + 0.5 * self.length * self.direction) + self.tip_mass * self.tip_point


@dataclass(frozen=True, eq=False)
class Thruster(_CompareFields):
    """A thruster: a force of fixed direction and magnitude on the satellite, at a body point or on a boom.

    Parameters
    ----------
    direction : array_like, shape (3,)
        Direction of the force on the satellite (body axes; the exhaust
        leaves the opposite way), nonzero; made unit.
    thrust : float
        Magnitude of the force (lb | N), > 0.
    position : array_like, shape (3,), optional
        Point of application in body axes, from the body's centre of mass
        (ft | m): a thruster on the rigid body.
    boom : str, optional
        Instead of `position`: the name of the boom that carries the
        thruster, with `distance`.
    distance : float, optional
        With `boom`: the distance from the boom's root along it (ft | m),
        in [0, length] (checked by `GeneralSatellite`, which knows the boom).
    name : str or None, optional
        A Python identifier (the plant's input is named by it), unique among
        the satellite's booms and thrusters, none of `RESERVED_SIGNAL_NAMES`;
        None gets ``thruster_k`` from `GeneralSatellite`.

    Exactly one of `position` and (`boom` with `distance`) is given.

    Attributes
    ----------
    direction : ndarray, shape (3,)
        Read-only, unit.
    position : ndarray, shape (3,), or None
        Read-only; None for a thruster on a boom.
    boom : str or None
    distance : float or None
    thrust : float
    name : str or None

    Notes
    -----
    Messages name the parameter as its TOML key, e.g. ``thruster 'roll_plus_a':
    key 'thrust' = 0.0 is out of range: ...``.

    Examples
    --------
    >>> jet = Thruster(direction=[0, 0, -2], thrust=0.5, position=[0.0, -0.5, 1.0], name="roll_plus_a")
    >>> jet.direction.tolist(), jet.force.tolist(), jet.point().tolist()
    ([0.0, 0.0, -1.0], [0.0, 0.0, -0.5], [0.0, -0.5, 1.0])
    """

    direction: np.ndarray
    thrust: float
    position: np.ndarray = None
    boom: str = None
    distance: float = None
    name: str = None

    def __post_init__(self):
        if self.name is not None and not isinstance(self.name, str):
            raise ValueError(f"thruster: key 'name' must be a string, got {type(self.name).__name__} "
                             f"{_brief(self.name)}")
        label = self.label
        if self.name is not None:
            _signal_name(label, self.name)

        def key(name):
            return f"{label}: key '{name}'"

        def put(name, value):
            object.__setattr__(self, name, value)

        put("direction", _read_only(_unit_vector(key("direction"), self.direction)))
        put("thrust", positive_number(key("thrust"), self.thrust))
        on_boom = self.boom is not None or self.distance is not None
        if self.position is not None and on_boom:
            given = "'boom'" if self.boom is not None else "'distance'"
            raise ValueError(f"{label}: give either key 'position' (on the body) or keys 'boom' and 'distance' "
                             f"(on a boom), not both ('position' and {given} given)")
        if self.position is not None:
            put("position", _vector(key("position"), self.position))
            return
        if not on_boom:
            raise ValueError(f"{label}: missing key 'position' (a point on the body) or keys 'boom' and "
                             f"'distance' (a point on a boom)")
        if self.boom is None:
            raise ValueError(f"{key('distance')} needs key 'boom', the name of the boom it is measured along")
        if not isinstance(self.boom, str):
            raise ValueError(f"{key('boom')} must be the name of a boom (a string), got "
                             f"{type(self.boom).__name__} {_brief(self.boom)}")
        if self.distance is None:
            raise ValueError(f"{key('boom')} needs key 'distance', from the root of boom {self.boom!r} along it")
        put("distance", positive_number(key("distance"), self.distance, allow_zero=True))

    @property
    def label(self):
        """``thruster 'name'`` for messages (``thruster`` while unnamed)."""
        return "thruster" if self.name is None else f"thruster {self.name!r}"

    @property
    def on_boom(self):
        """True for a thruster carried by a boom (`boom`, `distance`), False for one on the body."""
        return self.position is None

    @property
    def force(self):
        """thrust * direction, the force on the satellite in body axes (lb | N), shape (3,), read-only."""
        return _read_only(self.thrust * self.direction)

    def point(self, satellite=None):
        """The point of application in body axes of the undeformed satellite (ft | m), shape (3,), read-only.

        Parameters
        ----------
        satellite : GeneralSatellite, optional
            The satellite that carries the thruster; needed for a thruster
            on a boom (its point is root + distance * direction of that
            boom), ignored for one on the body.

        Raises
        ------
        ValueError
            For a thruster on a boom without a satellite, or with one that
            has no boom of that name.
        """
        if self.position is not None:
            return self.position
        if not isinstance(satellite, GeneralSatellite):
            raise ValueError(f"{self.label} is on boom {self.boom!r}: its point needs the GeneralSatellite "
                             f"that carries it, got {type(satellite).__name__}")
        for boom in satellite.booms:
            if boom.name == self.boom:
                return _read_only(boom.root + self.distance * boom.direction)
        raise ValueError(f"{self.label}: key 'boom' = {self.boom!r} names no boom of {satellite.name!r} "
                         f"(booms: {', '.join(satellite.boom_names)})")


@dataclass(frozen=True, eq=False)
class GeneralSatellite(_CompareFields):
    """A rigid body with K >= 1 booms in three dimensions, in one consistent unit system.

    Parameters
    ----------
    body : RigidBody
    booms : sequence of Boom
        1 to `statespace.limits.MAX_BOOMS` booms; an unnamed one becomes
        ``boom_k`` (k from 1, its place in the sequence).
    units : {"SI", "US"}
        The unit system of every quantity (SI: kg, m, N; US: slug, ft, lb).
    name : str
        A label for tables and plots.
    thrusters : sequence of Thruster, optional
        0 to `MAX_THRUSTERS` thrusters (default none); an unnamed one
        becomes ``thruster_k``.  One on a boom names an existing boom and
        lies on it: distance in [0, length] (to `DISTANCE_TOLERANCE` of the
        length).  Boom and thruster names are unique together.

    Attributes
    ----------
    body : RigidBody
    booms : tuple of Boom
    units, name : str
    thrusters : tuple of Thruster

    Notes
    -----
    Parameters whose derived quantities leave floating point (a boom mass or
    an inertia that overflows, a frequency scale sqrt(EI/rho)/L^2 or
    sqrt(GJ/(rho I_p))/L outside [1e-60, 1e60] rad/s) and a satellite whose
    inertia about its centre of mass is singular (so that the rigid-body
    mass matrix is not positive definite) raise `ValueError`.

    Examples
    --------
    >>> sat = GeneralSatellite.from_satellite(Satellite.ats_d())
    >>> [boom.name for boom in sat.booms], round(sat.total_mass, 4)
    (['boom_1', 'boom_2'], 21.1306)
    >>> bool(abs(sat.inertia_about_centre_of_mass[2, 2] - Satellite.ats_d().total_inertia) < 1e-9)
    True
    """

    body: RigidBody
    booms: tuple
    units: str = "SI"
    name: str = "satellite"
    thrusters: tuple = ()

    def __post_init__(self):
        system = unit_system(self.units)
        if not isinstance(self.name, str):
            raise ValueError(f"name must be a string, got {type(self.name).__name__} {_brief(self.name)}")
        if not isinstance(self.body, RigidBody):
            raise ValueError(f"body must be a RigidBody, got {type(self.body).__name__}")
        if isinstance(self.booms, Boom) or not isinstance(self.booms, (list, tuple)):
            raise ValueError(f"booms must be a sequence of Boom, got {type(self.booms).__name__}")
        if not self.booms:
            raise ValueError("no boom: a satellite of the general schema has at least 1 boom ([[boom]] table)")
        if len(self.booms) > MAX_BOOMS:
            raise ValueError(f"{len(self.booms)} booms: accepted range is 1 to {MAX_BOOMS} booms "
                             f"(statespace.limits.MAX_BOOMS)")
        booms, seen = [], {}
        for k, boom in enumerate(self.booms, start=1):
            if not isinstance(boom, Boom):
                raise ValueError(f"boom {k} must be a Boom, got {type(boom).__name__}")
            if boom.name is None:
                boom = replace(boom, name=f"boom_{k}")
            if boom.name in seen:
                raise ValueError(f"{boom.label}: key 'name' is not unique (booms {seen[boom.name][1]} and {k}); "
                                 f"boom and thruster names must be unique together")
            seen[boom.name] = ("boom", k)
            booms.append(boom)
        object.__setattr__(self, "units", system.name)
        object.__setattr__(self, "booms", tuple(booms))
        object.__setattr__(self, "thrusters", self._checked_thrusters(seen))
        self._check_representable()
        self._check_definite()

    # -- checks ------------------------------------------------------------
    def _checked_thrusters(self, seen):
        """The thrusters as a tuple, named, each on the body or on one of the booms; `seen`: name -> (kind, k)."""
        if isinstance(self.thrusters, Thruster) or not isinstance(self.thrusters, (list, tuple)):
            raise ValueError(f"thrusters must be a sequence of Thruster, got {type(self.thrusters).__name__}")
        if len(self.thrusters) > MAX_THRUSTERS:
            raise ValueError(f"{len(self.thrusters)} thrusters: accepted range is 0 to {MAX_THRUSTERS} thrusters "
                             f"(statespace.general_satellite.MAX_THRUSTERS)")
        booms = {boom.name: boom for boom in self.booms}
        length_unit = self.unit_system.length
        thrusters = []
        for k, thruster in enumerate(self.thrusters, start=1):
            if not isinstance(thruster, Thruster):
                raise ValueError(f"thruster {k} must be a Thruster, got {type(thruster).__name__}")
            if thruster.name is None:
                thruster = replace(thruster, name=f"thruster_{k}")
            if thruster.name in seen:
                kind, j = seen[thruster.name]
                where = f"thrusters {j} and {k}" if kind == "thruster" else f"boom {j} and thruster {k}"
                raise ValueError(f"{thruster.label}: key 'name' is not unique ({where}); "
                                 f"boom and thruster names must be unique together")
            seen[thruster.name] = ("thruster", k)
            if thruster.on_boom:
                if thruster.boom not in booms:
                    raise ValueError(f"{thruster.label}: key 'boom' = {_brief(thruster.boom)} names no boom "
                                     f"(booms: {', '.join(booms)})")
                boom = booms[thruster.boom]
                if thruster.distance > boom.length * (1.0 + DISTANCE_TOLERANCE):
                    raise ValueError(f"{thruster.label}: key 'distance' = {thruster.distance!r} {length_unit} is "
                                     f"off boom {boom.name!r}: accepted range is [0, {boom.length!r}] "
                                     f"{length_unit}, its length")
            thrusters.append(thruster)
        return tuple(thrusters)

    def _check_representable(self):
        """Refuse parameters whose derived quantities overflow or vanish in floating point."""
        u = self.unit_system

        def refuse(where, what, value, unit, positive):
            raise ValueError(f"{where}parameters too extreme for floating point: the {what} is {value!r}"
                             f"{_unit(unit)} (it must be finite{' and > 0' if positive else ''}; "
                             f"{self.units} units)")

        def check(where, what, compute, unit, positive=False):
            try:
                with np.errstate(all="ignore"):
                    value = compute()
            except (OverflowError, ZeroDivisionError):
                value = math.inf
            array = np.asarray(value, float)
            if not np.all(np.isfinite(array)) or (positive and not np.all(array > 0)):
                shown = float(value) if array.ndim == 0 else array.tolist()
                refuse(where, what, shown, unit, positive)

        low, high = FREQUENCY_SCALE_RANGE
        for boom in self.booms:
            where = f"{boom.label}: "
            check(where, "boom mass rho L", lambda: boom.mass, u.mass, positive=True)
            check(where, "rod inertia rho L^3/12", lambda: boom.mass * boom.length * boom.length / 12,
                  u.inertia)
            check(where, "tip point r + L e", lambda: boom.tip_point, u.length)
            check(where, "inertia about the body's centre of mass", lambda: boom.inertia_about(np.zeros(3)),
                  u.inertia)
            scales = [(f"frequency scale sqrt(EI_{i}/rho)/L^2", ei, boom.mass_per_length, boom.length * boom.length,
                       f"bending_stiffness = {list(boom.bending_stiffness)!r}")
                      for i, ei in enumerate(boom.bending_stiffness, start=1)]
            if not boom.torsionally_rigid and boom.polar_inertia_per_length > 0:
                scales.append(("frequency scale sqrt(GJ/(rho I_p))/L", boom.torsional_stiffness,
                               boom.polar_inertia_per_length, boom.length,
                               f"torsional_stiffness = {boom.torsional_stiffness!r}, "
                               f"polar_inertia_per_length = {boom.polar_inertia_per_length!r}"))
            for what, stiffness, inertia, length, given in scales:
                with np.errstate(all="ignore"):
                    scale = float(np.sqrt(np.float64(stiffness) / inertia) / length)
                if not low <= scale <= high:
                    raise ValueError(
                        f"{where}parameters too extreme for floating point: the {what} is {scale!r} rad/s; "
                        f"accepted range is [{low:g}, {high:g}] rad/s, where w^2 of every mode stays in "
                        f"floating-point range (given length = {boom.length!r}, mass_per_length = "
                        f"{boom.mass_per_length!r}, {given}, {self.units} units)")
        check("", "total mass", lambda: self.total_mass, u.mass, positive=True)
        check("", "centre of mass", lambda: self.centre_of_mass, u.length)
        check("", "inertia about the centre of mass", lambda: self.inertia_about_centre_of_mass, u.inertia)
        check("", "inertia about the body's centre of mass", lambda: self.inertia_about_origin, u.inertia)

    def _check_definite(self):
        inertia = self.inertia_about_centre_of_mass
        scale = float(np.max(np.abs(inertia)))
        moments, axes = np.linalg.eigh(inertia / scale) if scale > 0 else (np.zeros(3), np.eye(3))
        if moments[0] <= DEFINITE_TOLERANCE * moments[2]:
            raise ValueError(
                f"the rigid-body mass matrix is not positive definite: the principal moments of inertia "
                f"about the centre of mass are {_format(moments * scale)} {self.unit_system.inertia}, the "
                f"smallest about the axis {_format(axes[:, 0])} (body axes), and each must exceed "
                f"{DEFINITE_TOLERANCE:g} of the largest; give the body (key 'body.inertia') or the booms "
                f"(polar_inertia_per_length, tip_inertia) inertia about that axis")

    # -- construction ------------------------------------------------------
    @classmethod
    def from_satellite(cls, satellite, axial_inertia=None):
        """The paper's symmetric double-beam satellite as two opposed booms.

        Parameters
        ----------
        satellite : Satellite
            Body radius R, identical booms, point tips.
        axial_inertia : float, optional
            Body inertia about x, the boom axis (slug ft^2 | kg m^2), >= 0
            and <= 2 Is (triangle inequality); default Is, the paper's body
            inertia, which is also used about y and z.

        Returns
        -------
        GeneralSatellite
            Booms ``boom_1`` at (R, 0, 0) along (1, 0, 0) and ``boom_2`` at
            (-R, 0, 0) along (-1, 0, 0), lateral (0, 1, 0), EI in both
            planes, torsionally rigid, point tips; body inertia
            diag(axial_inertia, Is, Is); same units and name.

        Raises
        ------
        ValueError
            When the body inertia is 0: nothing then has inertia about the
            boom axis and the rigid-body mass matrix is singular.
        """
        if not isinstance(satellite, Satellite):
            raise ValueError(f"satellite must be a Satellite, got {type(satellite).__name__}")
        inertia = satellite.body_inertia
        if axial_inertia is not None:
            axial_inertia = positive_number("axial_inertia", axial_inertia, allow_zero=True,
                                            unit=satellite.unit_system.inertia)
        else:
            axial_inertia = inertia
        radius = satellite.body_radius
        common = dict(length=satellite.boom_length, mass_per_length=satellite.boom_mass_per_length,
                      bending_stiffness=(satellite.boom_bending_stiffness,) * 2, lateral=(0.0, 1.0, 0.0),
                      tip_mass=satellite.tip_mass)
        booms = (Boom(root=(radius, 0.0, 0.0), direction=(1.0, 0.0, 0.0), name="boom_1", **common),
                 Boom(root=(-radius, 0.0, 0.0), direction=(-1.0, 0.0, 0.0), name="boom_2", **common))
        return cls(RigidBody(satellite.body_mass, (axial_inertia, inertia, inertia)), booms,
                   units=satellite.units, name=satellite.name)

    @classmethod
    def from_toml(cls, path):
        """Read a satellite file of the general schema (see `from_mapping`), with `Satellite.from_toml`'s guards."""
        return cls.from_mapping(read_satellite_document(path), source=str(path))

    @classmethod
    def from_mapping(cls, document, source="satellite description"):
        """Build from a nested mapping of the general TOML layout.

        Parameters
        ----------
        document : dict
            Top level: ``name`` (optional), ``units`` ("US" or "SI"),
            ``body`` with ``mass`` or ``weight`` and ``inertia`` (3 numbers
            or 3x3), ``boom``: a list of tables with ``name`` (optional),
            ``root``, ``direction``, ``lateral`` (optional), ``length``,
            ``mass_per_length``, ``bending_stiffness`` (1 or 2 numbers),
            ``torsional_stiffness`` (optional), ``polar_inertia_per_length``
            (default 0), ``tip_mass`` or ``tip_weight`` (default 0),
            ``tip_inertia`` (default 0); ``thruster`` (optional): a list of
            tables with ``name`` (optional, default ``thruster_k``),
            ``position`` or ``boom`` with ``distance``, ``direction`` and
            ``thrust`` (lb | N).  Weights are in lb (US) or N (SI), made
            masses with standard gravity.
        source : str
            Names the document in messages (the file name).

        Returns
        -------
        GeneralSatellite

        Raises
        ------
        ValueError
            One line ``{source}: boom 'name': key 'length' = ...`` naming
            the boom or thruster and the key, the value and the accepted
            range with unit names: both schemas, an unknown or missing key,
            a wrong type or vector length, an out-of-range number, a zero
            direction, a lateral along the boom, an inertia that is
            unsymmetric, not positive semi-definite or breaks the triangle
            inequality, a name that is not an identifier, reserved or not
            unique among booms and thrusters, no boom, too many booms or
            thrusters, a thruster with both a position and a boom, on an
            unknown boom or off its boom, derived quantities beyond floating
            point.
        """
        def fail(message):
            raise ValueError(f"{source}: {message}")

        def guarded(where, build):
            try:
                return build()
            except ValueError as error:
                fail(f"{where}{error}")

        if not isinstance(document, dict):
            fail(f"must be a mapping of the TOML layout, got {type(document).__name__}")
        if "booms" in document:
            if "boom" in document:
                fail("both schemas in one file: give either [[boom]] tables (the general schema) "
                     "or one [booms] table (the paper's symmetric pair), not both")
            fail("key 'booms' is the paper's schema (read it with Satellite.from_mapping, convert it with "
                 "GeneralSatellite.from_satellite); the general schema has [[boom]] tables")

        def check_keys(mapping, allowed, where, prefix=""):
            for key in mapping:
                if key not in allowed:
                    hint = ("; in the general schema each [[boom]] has its own 'root'"
                            if (prefix, key) == ("body.", "radius") else "")
                    fail(f"{where}unknown key '{prefix}{key}' (allowed: {', '.join(sorted(allowed))}){hint}")

        check_keys(document, ("name", "units", "body", "boom", "thruster"), "")
        units = document.get("units")
        if units is None:
            fail("missing key 'units' (\"US\" or \"SI\")")
        if units not in ("US", "SI"):
            fail(f"key 'units' must be \"US\" or \"SI\", got {_brief(units)}")
        system = unit_system(units)
        name = document.get("name", "satellite")
        if not isinstance(name, str):
            fail(f"key 'name' must be a string, got {type(name).__name__}")

        def one_of(mapping, mass_key, weight_key, where, prefix, default=None):
            has_mass, has_weight = mass_key in mapping, weight_key in mapping
            if has_mass and has_weight:
                fail(f"{where}give either '{prefix}{mass_key}' or '{prefix}{weight_key}', not both")
            if has_mass:
                return guarded(where, lambda: positive_number(f"key '{prefix}{mass_key}'", mapping[mass_key],
                                                              allow_zero=True, unit=system.mass))
            if has_weight:
                weight = guarded(where, lambda: positive_number(f"key '{prefix}{weight_key}'",
                                                                mapping[weight_key], allow_zero=True,
                                                                unit=system.force))
                return weight / system.standard_gravity
            if default is None:
                fail(f"{where}missing key '{prefix}{mass_key}' (or '{prefix}{weight_key}')")
            return default

        if "body" not in document:
            fail("missing key 'body' (a [body] table with mass or weight, and inertia)")
        body_table = document["body"]
        if not isinstance(body_table, dict):
            fail(f"key 'body' must be a table, got {type(body_table).__name__}")
        check_keys(body_table, _BODY_KEYS, "", "body.")
        body_mass = one_of(body_table, "mass", "weight", "", "body.")
        if "inertia" not in body_table:
            fail("missing key 'body.inertia' (3 principal moments or a 3x3 table)")
        body_inertia = guarded("", lambda: _inertia("key 'body.inertia'", body_table["inertia"], system.inertia))
        body = guarded("", lambda: RigidBody(body_mass, body_inertia))

        if "boom" not in document:
            fail("missing key 'boom': the general schema has one [[boom]] table per boom")
        tables = document["boom"]
        if not isinstance(tables, list):
            fail(f"key 'boom' must be an array of tables ([[boom]]), got {type(tables).__name__}")
        if not tables:
            fail("no boom: a satellite of the general schema has at least 1 [[boom]] table")
        if len(tables) > MAX_BOOMS:
            fail(f"{len(tables)} [[boom]] tables: accepted range is 1 to {MAX_BOOMS} booms "
                 f"(statespace.limits.MAX_BOOMS)")
        polar_unit = f"{system.mass} {system.length}"
        booms = []
        for k, table in enumerate(tables, start=1):
            if not isinstance(table, dict):
                fail(f"boom {k}: must be a [[boom]] table, got {type(table).__name__}")
            boom_name = table.get("name", f"boom_{k}")
            if not isinstance(boom_name, str):
                fail(f"boom {k}: key 'name' must be a string, got {type(boom_name).__name__} {_brief(boom_name)}")
            where = f"boom {boom_name!r}: "
            check_keys(table, _BOOM_KEYS, where)
            for key in _REQUIRED_BOOM_KEYS:
                if key not in table:
                    fail(f"{where}missing key '{key}'")

            def value(key, check, *args):
                return guarded(where, lambda: check(f"key '{key}'", table[key], *args))

            def positive(key, unit, allow_zero=False):
                return guarded(where, lambda: positive_number(f"key '{key}'", table[key], allow_zero, unit))

            parameters = dict(
                name=boom_name,
                root=value("root", _vector, system.length),
                direction=value("direction", _unit_vector),
                length=positive("length", system.length),
                mass_per_length=positive("mass_per_length", system.mass_per_length),
                bending_stiffness=value("bending_stiffness", _bending_stiffness, system.bending_stiffness),
                tip_mass=one_of(table, "tip_mass", "tip_weight", where, "", default=0.0))
            if "lateral" in table:
                parameters["lateral"] = value("lateral", _vector)
            if "torsional_stiffness" in table:
                parameters["torsional_stiffness"] = positive("torsional_stiffness", system.bending_stiffness)
            if "polar_inertia_per_length" in table:
                parameters["polar_inertia_per_length"] = positive("polar_inertia_per_length", polar_unit,
                                                                  allow_zero=True)
            if "tip_inertia" in table:
                parameters["tip_inertia"] = value("tip_inertia", _inertia, system.inertia)
            booms.append(guarded("", lambda: Boom(**parameters)))

        tables = document.get("thruster", [])
        if not isinstance(tables, list):
            fail(f"key 'thruster' must be an array of tables ([[thruster]]), got {type(tables).__name__}")
        if len(tables) > MAX_THRUSTERS:
            fail(f"{len(tables)} [[thruster]] tables: accepted range is 0 to {MAX_THRUSTERS} thrusters "
                 f"(statespace.general_satellite.MAX_THRUSTERS)")
        thrusters = []
        for k, table in enumerate(tables, start=1):
            if not isinstance(table, dict):
                fail(f"thruster {k}: must be a [[thruster]] table, got {type(table).__name__}")
            thruster_name = table.get("name", f"thruster_{k}")
            if not isinstance(thruster_name, str):
                fail(f"thruster {k}: key 'name' must be a string, got {type(thruster_name).__name__} "
                     f"{_brief(thruster_name)}")
            where = f"thruster {thruster_name!r}: "
            check_keys(table, _THRUSTER_KEYS, where)
            for key in _REQUIRED_THRUSTER_KEYS:
                if key not in table:
                    fail(f"{where}missing key '{key}'")

            def value(key, check, *args):
                return guarded(where, lambda: check(f"key '{key}'", table[key], *args))

            parameters = dict(
                name=thruster_name,
                direction=value("direction", _unit_vector),
                thrust=guarded(where, lambda: positive_number("key 'thrust'", table["thrust"], unit=system.force)))
            if "position" in table:
                parameters["position"] = value("position", _vector, system.length)
            if "boom" in table:
                parameters["boom"] = table["boom"]
            if "distance" in table:
                parameters["distance"] = guarded(where, lambda: positive_number(
                    "key 'distance'", table["distance"], allow_zero=True, unit=system.length))
            thrusters.append(guarded("", lambda: Thruster(**parameters)))
        return guarded("", lambda: cls(body, booms, units=units, name=name, thrusters=thrusters))

    # -- units and export --------------------------------------------------
    def in_units(self, units):
        """The same satellite in another unit system (``"US"`` or ``"SI"``)."""
        target = unit_system(units)
        if target.name == self.units:
            return self
        s = self.unit_system
        kg = s.kg_per_mass / target.kg_per_mass
        m = s.m_per_length / target.m_per_length
        n = s.n_per_force / target.n_per_force
        body = RigidBody(self.body.mass * kg, self.body.inertia * (kg * m * m))
        booms = tuple(replace(
            boom, root=boom.root * m, length=boom.length * m,
            mass_per_length=boom.mass_per_length * kg / m,
            bending_stiffness=tuple(ei * n * m * m for ei in boom.bending_stiffness),
            torsional_stiffness=None if boom.torsionally_rigid else boom.torsional_stiffness * n * m * m,
            polar_inertia_per_length=boom.polar_inertia_per_length * kg * m,
            tip_mass=boom.tip_mass * kg, tip_inertia=boom.tip_inertia * (kg * m * m))
            for boom in self.booms)
        thrusters = tuple(replace(
            thruster, position=None if thruster.on_boom else thruster.position * m,
            distance=thruster.distance * m if thruster.on_boom else None, thrust=thruster.thrust * n)
            for thruster in self.thrusters)
        return GeneralSatellite(body, booms, units=target.name, name=self.name, thrusters=thrusters)

    def to_si(self):
        """The same satellite in SI units (kg, m, N)."""
        return self.in_units("SI")

    def as_dict(self):
        """The description as a JSON-ready nested dict in the TOML layout (`from_mapping` reads it back).

        The lateral of each boom is the resolved unit a1; ``torsional_stiffness``
        is absent for a torsionally rigid boom; inertias are 3x3 lists.  Key
        ``thruster`` is a list (empty without thrusters) of tables with
        ``name``, ``position`` or ``boom`` and ``distance``, the unit
        ``direction`` and ``thrust``.
        """
        booms = []
        for boom in self.booms:
            entry = {"name": boom.name, "root": boom.root.tolist(), "direction": boom.direction.tolist(),
                     "lateral": boom.lateral.tolist(), "length": boom.length,
                     "mass_per_length": boom.mass_per_length,
                     "bending_stiffness": list(boom.bending_stiffness)}
            if not boom.torsionally_rigid:
                entry["torsional_stiffness"] = boom.torsional_stiffness
            entry.update(polar_inertia_per_length=boom.polar_inertia_per_length, tip_mass=boom.tip_mass,
                         tip_inertia=boom.tip_inertia.tolist())
            booms.append(entry)
        thrusters = []
        for thruster in self.thrusters:
            entry = {"name": thruster.name}
            if thruster.on_boom:
                entry.update(boom=thruster.boom, distance=thruster.distance)
            else:
                entry["position"] = thruster.position.tolist()
            entry.update(direction=thruster.direction.tolist(), thrust=thruster.thrust)
            thrusters.append(entry)
        return {"name": self.name, "units": self.units,
                "body": {"mass": self.body.mass, "inertia": self.body.inertia.tolist()},
                "boom": booms, "thruster": thrusters}

    # -- derived quantities ------------------------------------------------
    @property
    def unit_system(self):
        """The `statespace.units.UnitSystem` of this description."""
        return unit_system(self.units)

    @property
    def boom_names(self):
        """The booms' names, in order (tuple of str)."""
        return tuple(boom.name for boom in self.booms)

    @property
    def thruster_names(self):
        """The thrusters' names, in order (tuple of str; empty without thrusters)."""
        return tuple(thruster.name for thruster in self.thrusters)

    @cached_property
    def total_mass(self):
        """Body, booms and tip bodies (slug | kg)."""
        return self.body.mass + sum(boom.mass + boom.tip_mass for boom in self.booms)

    @cached_property
    def centre_of_mass(self):
        """The system's centre of mass in body axes, from the body's (ft | m), shape (3,), read-only."""
        first = sum((boom.first_moment() for boom in self.booms), np.zeros(3))
        return _read_only(first / self.total_mass)

    @cached_property
    def inertia_about_origin(self):
        """Inertia of the whole system about the body's centre of mass, body axes (slug ft^2 | kg m^2), (3, 3)."""
        origin = np.zeros(3)
        return _read_only(self.body.inertia + sum(boom.inertia_about(origin) for boom in self.booms))

    @cached_property
    def inertia_about_centre_of_mass(self):
        """Inertia of the whole system about its centre of mass, body axes (slug ft^2 | kg m^2), (3, 3).

        Each part is taken about the centre of mass directly (not by the
        parallel-axis theorem from the origin), so a moment that is zero
        stays zero instead of a difference of large numbers.
        """
        c = self.centre_of_mass
        parts = [self.body.inertia, _point_inertia(self.body.mass, -c)]
        parts += [boom.inertia_about(c) for boom in self.booms]
        total = sum(parts)
        return _read_only(0.5 * (total + total.T))

    @cached_property
    def rigid_mass_matrix(self):
        """The 6 x 6 mass matrix of rigid motions (X, Theta) of the body axes origin, (translation, rotation).

        A point p moves with X + Theta x p = X - skew(p) Theta, so the kinetic
        energy 1/2 q^T M q has M = [[m I, -m skew(c)], [m skew(c), J_O]],
        with m the total mass, c the centre of mass and J_O the inertia about
        the origin (mass | mass length | mass length^2 blocks); positive
        definite.
        """
        m, c = self.total_mass, self.centre_of_mass
        matrix = np.zeros((6, 6))
        matrix[:3, :3] = m * np.eye(3)
        matrix[:3, 3:] = -m * _skew(c)
        matrix[3:, :3] = m * _skew(c)
        matrix[3:, 3:] = self.inertia_about_origin
        return _read_only(matrix)
