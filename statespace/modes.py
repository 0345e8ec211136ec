"""Exact natural modes of the symmetric double-beam satellite.

`natural_modes` returns the first flexible modes of both families in
increasing frequency, numbered n = 1, 2, ... as Frisch (1968) does, each
mass-normalized to generalized mass 1 over the whole mass distribution (both
booms, both tip masses, and the body: its mass in a symmetric mode, its
inertia in an antisymmetric one).  `rigid_body_modes` gives the translation
and rotation modes, normalized the same way, which are orthogonal to every
flexible mode.

Stations are positions ``u`` along the undeformed satellite axis, measured
from the centre of mass, positive toward boom 1 (length unit of the
satellite): the body spans |u| <= R, boom 1 is u in [R, R + L0] and boom 2
u in [-(R + L0), -R].  A point on a boom can also be named by its distance
``z`` from that boom's root.  The displacement ``w(u)`` is transverse, in
length / sqrt(mass) for a mass-normalized shape.
"""

__all__ = ["natural_modes", "rigid_body_modes", "boom_boundary", "NaturalModes", "Mode"]

from dataclasses import dataclass

import numpy as np

from .frequency_equation import BoomBoundary, family_roots, mode_coefficients, roots_below
from .mode_shapes import basis_gram_matrix, shape_derivatives
from .limits import MAX_MODE_SET
from .satellite import Satellite
from .validation import count_at_least

SYMMETRIC, ANTISYMMETRIC = "symmetric", "antisymmetric"
TRANSLATION, ROTATION = "translation", "rotation"


def boom_boundary(satellite, family):
    """The dimensionless boundary conditions of one family for `satellite`."""
    rho_l0 = satellite.boom_mass
    return BoomBoundary(
        family=family,
        tip_mass_ratio=satellite.tip_mass / rho_l0,
        root_mass_ratio=0.5 * satellite.body_mass / rho_l0,
        root_inertia_ratio=0.5 * satellite.body_inertia
        / (satellite.boom_mass_per_length * satellite.boom_length**3),
        radius_ratio=satellite.body_radius / satellite.boom_length,
    )


def _check_count(count):
    return count_at_least("count", count, 1, "number of flexible modes", maximum=MAX_MODE_SET)


class NaturalModes:
    """A set of modes of one satellite, with their shapes.

    Attributes
    ----------
    satellite : Satellite
    n : ndarray of int, shape (N,)
        The paper's mode number (1 = lowest flexible mode); 0 for rigid modes.
    family : ndarray of str, shape (N,)
        ``"symmetric"``, ``"antisymmetric"``, or for rigid-body modes
        ``"translation"``, ``"rotation"``.
    lambda_L0 : ndarray, shape (N,)
        Dimensionless root lambda * L0 (0 for rigid modes).
    omega_rad_s : ndarray, shape (N,)
        Natural frequency (rad/s).
    frequency_hz : ndarray, shape (N,)
        Natural frequency omega / (2 pi) (Hz).
    period_s : ndarray, shape (N,)
        Natural period 2 pi / omega (s); inf for rigid modes.

    Indexing with an int gives a `Mode`; with a slice or index array, a
    `NaturalModes` subset.  Iteration yields `Mode` objects.
    """

    def __init__(self, satellite, n, family, lambda_l0, coefficients):
        self.satellite = satellite
        self.n = np.asarray(n, int)
        self.family = np.asarray(family, dtype=object)
        self.lambda_L0 = np.asarray(lambda_l0, float)
        # coefficients: flexible modes, basis coefficients of the
        # mass-normalized boom-1 shape; rigid modes, the translation (or
        # rotation) amplitude in column 0
        self._coefficients = np.asarray(coefficients, float).reshape(-1, 4)
        self.omega_rad_s = self.lambda_L0**2 * satellite.frequency_scale
        self.frequency_hz = self.omega_rad_s / (2 * np.pi)
        with np.errstate(divide="ignore"):
            self.period_s = 2 * np.pi / self.omega_rad_s

    def __len__(self):
        return self.n.size

    def __getitem__(self, index):
        if isinstance(index, (int, np.integer)):
            return Mode(self[np.array([index])])
        return NaturalModes(self.satellite, self.n[index], self.family[index],
                            self.lambda_L0[index], self._coefficients[index])

    def __iter__(self):
        for i in range(len(self)):
            yield self[i]

    def __add__(self, other):
        if other.satellite is not self.satellite:
            raise ValueError("can only join modes of the same satellite")
        return NaturalModes(self.satellite, np.concatenate([self.n, other.n]),
                            np.concatenate([self.family, other.family]),
                            np.concatenate([self.lambda_L0, other.lambda_L0]),
                            np.concatenate([self._coefficients, other._coefficients]))

    def __repr__(self):
        return f"<NaturalModes of {self.satellite.name!r}: {len(self)} modes>"

    # -- shapes on one boom ---------------------------------------------------
    def _boom_derivative(self, z, order):
        """d^k y / dz^k on boom 1 at distance z from its root, shape (N, m)."""
        sat = self.satellite
        z = np.atleast_1d(np.asarray(z, float))
        if np.any((z < 0) | (z > sat.boom_length)) or np.any(~np.isfinite(z)):
            raise ValueError(f"z must be in [0, {sat.boom_length}] {sat.unit_system.length} "
                             f"(distance from the boom root), got {z}")
        out = np.zeros((len(self), z.size))
        flexible = self.lambda_L0 > 0
        if np.any(flexible):
            beta = self.lambda_L0[flexible]
            scaled = shape_derivatives(beta, self._coefficients[flexible], z / sat.boom_length, order)
            out[flexible] = scaled * (beta[:, None] / sat.boom_length)**order
        amplitude = self._coefficients[:, 0]
        translation = self.family == TRANSLATION
        rotation = self.family == ROTATION
        if order == 0:
            out[translation] = amplitude[translation, None]
            out[rotation] = amplitude[rotation, None] * (sat.body_radius + z)
        elif order == 1:
            out[rotation] = amplitude[rotation, None]
        return out

    def _reflection(self):
        """+1 where boom 2 mirrors boom 1 (symmetric, translation), -1 where it
        is the point reflection (antisymmetric, rotation)."""
        return np.where((self.family == SYMMETRIC) | (self.family == TRANSLATION), 1.0, -1.0)

    def _check_boom(self, boom):
        if boom not in (1, 2):
            raise ValueError(f"boom must be 1 or 2, got {boom!r}")

    def boom_displacement(self, z, boom=1):
        """Transverse displacement at distance `z` from the root of `boom`, shape (N, m).

        Sign convention: positive in the same global transverse direction on
        both booms.
        """
        self._check_boom(boom)
        y = self._boom_derivative(z, 0)
        return y if boom == 1 else self._reflection()[:, None] * y

    def boom_curvature(self, z, boom=1):
        """Curvature d^2 w / du^2 (1 / (length sqrt(mass))), shape (N, m)."""
        self._check_boom(boom)
        y = self._boom_derivative(z, 2)
        return y if boom == 1 else self._reflection()[:, None] * y

    def bending_moment(self, z, boom=1):
        """Bending moment EI d^2 w / du^2 of the mass-normalized shape, shape (N, m).

        In force * length / sqrt(mass) (ft lb / sqrt(slug) in US units).
        """
        return self.satellite.boom_bending_stiffness * self.boom_curvature(z, boom)

    # -- shapes over the whole system ----------------------------------------
    def _station_derivative(self, u, order):
        sat = self.satellite
        u = np.atleast_1d(np.asarray(u, float))
        half = sat.body_radius + sat.boom_length
        if np.any(~np.isfinite(u)) or np.any(np.abs(u) > half * (1 + 1e-12)):
            raise ValueError(f"u must be in [-{half}, {half}] {sat.unit_system.length}, got {u}")
        u = np.clip(u, -half, half)
        out = np.zeros((len(self), u.size))
        on_1 = u >= sat.body_radius
        on_2 = u <= -sat.body_radius
        body = ~(on_1 | on_2)
        # |u| - R may land an ulp beyond L0 at the tips ((R + L0) - R != L0
        # in floating point): the distance from the root is clipped to the boom
        if np.any(on_1):
            out[:, on_1] = self._boom_derivative(np.minimum(u[on_1] - sat.body_radius, sat.boom_length),
                                                 order)
        if np.any(on_2):
            # boom 2 is boom 1 reflected: w(-u) = +-w(u), so each derivative
            # order flips sign once more
            sign = self._reflection()[:, None] * (-1.0)**order
            out[:, on_2] = sign * self._boom_derivative(np.minimum(-u[on_2] - sat.body_radius,
                                                                   sat.boom_length), order)
        if np.any(body) and order < 2:
            root = self._boom_derivative([0.0], 0)[:, 0]
            slope = self._boom_derivative([0.0], 1)[:, 0]
            translating = (self.family == SYMMETRIC) | (self.family == TRANSLATION)
            if order == 0:
                out[:, body] = np.where(translating[:, None], root[:, None], slope[:, None] * u[body])
            else:
                out[:, body] = np.where(translating[:, None], 0.0, slope[:, None])
        return out

    def displacement(self, u):
        """Transverse displacement w(u) at stations `u` (see module docstring), shape (N, m)."""
        return self._station_derivative(u, 0)

    def slope(self, u):
        """Slope dw/du at stations `u` (1 / sqrt(mass)), shape (N, m)."""
        return self._station_derivative(u, 1)

    def curvature(self, u):
        """Curvature d^2w/du^2 at stations `u`; 0 on the rigid body, shape (N, m)."""
        return self._station_derivative(u, 2)

    # -- the numbers an engineer looks at ------------------------------------
    @property
    def hub_translation(self):
        """Translation of the body's centre of mass, shape (N,)."""
        translating = (self.family == SYMMETRIC) | (self.family == TRANSLATION)
        return np.where(translating, self._boom_derivative([0.0], 0)[:, 0], 0.0)

    @property
    def hub_rotation(self):
        """Rotation of the body (rad / sqrt(mass length^2)), shape (N,)."""
        rotating = (self.family == ANTISYMMETRIC) | (self.family == ROTATION)
        return np.where(rotating, self._boom_derivative([0.0], 1)[:, 0], 0.0)

    @property
    def effective_mass(self):
        """The booms' and tips' share of each flexible mode's participation in translation, squared.

        (m_body * hub translation)^2, shape (N,) (mass unit): a free
        satellite's flexible mode carries no net momentum, so the booms'
        share is minus the body's; for a heavy body it tends to the
        cantilever modal effective mass (`docs/model.md`).  0 for
        antisymmetric modes; the total mass for the translation mode.
        """
        rigid = self.family == TRANSLATION
        share = self.satellite.body_mass * self.hub_translation
        return np.where(rigid, self.satellite.total_mass, share**2)

    @property
    def effective_inertia(self):
        """The same for rotation about the centre of mass: (I_body * hub rotation)^2, shape (N,).

        mass * length^2; 0 for symmetric modes; the total inertia for the rotation mode.
        """
        rigid = self.family == ROTATION
        share = self.satellite.body_inertia * self.hub_rotation
        return np.where(rigid, self.satellite.total_inertia, share**2)

    @property
    def tip_deflection(self):
        """Displacement of the tip of boom 1, shape (N,)."""
        return self._boom_derivative([self.satellite.boom_length], 0)[:, 0]

    @property
    def root_bending_moment(self):
        """EI times the curvature at the root of boom 1, shape (N,)."""
        return self.bending_moment([0.0], boom=1)[:, 0]

    def generalized_mass(self, other=None):
        """Mass inner products over the whole system, shape (N, N) (or (N, M)).

        Computed by quadrature over both booms (independently of the closed
        form used to normalize), plus tip masses and the body.  For
        mass-normalized, mutually orthogonal modes this is the identity.
        """
        other = self if other is None else other
        sat = self.satellite
        nodes, weights = np.polynomial.legendre.leggauss(64)
        panels = max(4, int(np.ceil(max(self.lambda_L0.max(), other.lambda_L0.max(), 1.0) / 2)))
        edges = np.linspace(0.0, sat.boom_length, panels + 1)
        half = np.diff(edges)[:, None] / 2
        z = ((edges[:-1, None] + edges[1:, None]) / 2 + half * nodes).ravel()
        w = (half * weights).ravel()
        total = np.zeros((len(self), len(other)))
        for boom in (1, 2):
            a, b = self.boom_displacement(z, boom), other.boom_displacement(z, boom)
            total += sat.boom_mass_per_length * (a * w) @ b.T
            ta = self.boom_displacement([sat.boom_length], boom)
            tb = other.boom_displacement([sat.boom_length], boom)
            total += sat.tip_mass * ta @ tb.T
        total += sat.body_mass * np.outer(self.hub_translation, other.hub_translation)
        total += sat.body_inertia * np.outer(self.hub_rotation, other.hub_rotation)
        return total


@dataclass(frozen=True)
class Mode:
    """One natural mode: its numbers, and its shape through the owning set.

    Shape methods return 1-D arrays over the requested stations.
    """

    _modes: NaturalModes

    n = property(lambda self: int(self._modes.n[0]), doc="Mode number (0 for rigid modes).")
    family = property(lambda self: str(self._modes.family[0]), doc="Mode family.")
    lambda_L0 = property(lambda self: float(self._modes.lambda_L0[0]), doc="lambda * L0.")
    omega_rad_s = property(lambda self: float(self._modes.omega_rad_s[0]), doc="rad/s.")
    frequency_hz = property(lambda self: float(self._modes.frequency_hz[0]), doc="Hz.")
    period_s = property(lambda self: float(self._modes.period_s[0]), doc="s.")
    hub_translation = property(lambda self: float(self._modes.hub_translation[0]))
    hub_rotation = property(lambda self: float(self._modes.hub_rotation[0]))
    tip_deflection = property(lambda self: float(self._modes.tip_deflection[0]))
    effective_mass = property(lambda self: float(self._modes.effective_mass[0]), doc="mass unit.")
    effective_inertia = property(lambda self: float(self._modes.effective_inertia[0]),
                                 doc="mass * length^2.")
    root_bending_moment = property(lambda self: float(self._modes.root_bending_moment[0]))

    def displacement(self, u):
        return self._modes.displacement(u)[0]

    def slope(self, u):
        return self._modes.slope(u)[0]

    def curvature(self, u):
        return self._modes.curvature(u)[0]

    def boom_displacement(self, z, boom=1):
        return self._modes.boom_displacement(z, boom)[0]

    def boom_curvature(self, z, boom=1):
        return self._modes.boom_curvature(z, boom)[0]

    def bending_moment(self, z, boom=1):
        return self._modes.bending_moment(z, boom)[0]

    def __repr__(self):
        return (f"<Mode {self.n} {self.family}: lambda*L0 = {self.lambda_L0:.6g}, "
                f"omega = {self.omega_rad_s:.6g} rad/s>")


def _normalized_coefficients(satellite, family, beta):
    """Coefficients of the boom-1 shape, mass-normalized over the whole system."""
    boundary = boom_boundary(satellite, family)
    coefficients = mode_coefficients(beta, boundary)
    l0 = satellite.boom_length
    gram = basis_gram_matrix(beta)
    boom_integral = np.einsum("nj,njk,nk->n", coefficients, gram, coefficients)
    tip = shape_derivatives(beta, coefficients, [1.0], 0)[:, 0]
    root = shape_derivatives(beta, coefficients, [0.0], 0)[:, 0]
    root_slope = shape_derivatives(beta, coefficients, [0.0], 1)[:, 0] * beta / l0
    mass = 2 * satellite.boom_mass * boom_integral + 2 * satellite.tip_mass * tip**2
    if family == SYMMETRIC:
        mass += satellite.body_mass * root**2
    else:
        mass += satellite.body_inertia * root_slope**2
    # sign: tip of boom 1 deflects positively (tip slope where the tip is still)
    tip_slope = shape_derivatives(beta, coefficients, [1.0], 1)[:, 0]
    reference = np.where(np.abs(tip) > 1e-8 * np.abs(coefficients).max(axis=1), tip, tip_slope)
    sign = np.where(reference < 0, -1.0, 1.0)
    return coefficients * (sign / np.sqrt(mass))[:, None]


def natural_modes(satellite, count):
    """The first `count` flexible modes of `satellite`, in increasing frequency.

    Parameters
    ----------
    satellite : Satellite or GeneralSatellite
    count : int
        Number of flexible modes, 1 .. `statespace.limits.MAX_MODE_SET` (10,000).

    Returns
    -------
    NaturalModes
        Modes n = 1..count of both families together, mass-normalized.
        For a `GeneralSatellite`, a `statespace.general_modes.GeneralModes`
        (`general_natural_modes`).

    Examples
    --------
    >>> from statespace import Satellite, natural_modes
    >>> modes = natural_modes(Satellite.ats_d(), 4)
    >>> [str(f) for f in modes.family]
    ['symmetric', 'antisymmetric', 'symmetric', 'antisymmetric']
    """
    from .general_satellite import GeneralSatellite
    if isinstance(satellite, GeneralSatellite):
        from .general_modes import general_natural_modes
        return general_natural_modes(satellite, count)
    count = _check_count(count)
    check_satellite(satellite)
    boundaries = {f: boom_boundary(satellite, f) for f in (SYMMETRIC, ANTISYMMETRIC)}
    try:
        beta, family = _lowest_roots(boundaries, count)
    except np.linalg.LinAlgError as error:
        beta = None
        reason = str(error)
    else:
        reason = "non-finite or non-positive roots"
    if beta is None or not np.all(np.isfinite(beta) & (beta > 0)):
        ratios = "; ".join(b.describe() for b in boundaries.values())
        raise ValueError(f"the exact solver broke down ({reason}) for the ratios of this satellite "
                         f"({ratios}): they are beyond what it resolves")
    coefficients = np.empty((count, 4))
    for f in (SYMMETRIC, ANTISYMMETRIC):
        mask = family == f
        if np.any(mask):
            coefficients[mask] = _normalized_coefficients(satellite, f, beta[mask])
    return NaturalModes(satellite, np.arange(1, count + 1), family, beta, coefficients)


def _lowest_roots(boundaries, count):
    """The `count` lowest roots lambda*L0 of both families, and their families."""
    # find a beta below which the two families hold at least `count` roots
    upper = (count / 2 + 2) * np.pi
    while sum(int(roots_below(upper, b)) for b in boundaries.values()) < count:
        upper *= 1.25
    families, betas = [], []
    for family, boundary in boundaries.items():
        roots = family_roots(boundary, upper=upper)
        betas.append(roots)
        families.append(np.full(roots.size, family, dtype=object))
    beta = np.concatenate(betas)
    family = np.concatenate(families)
    order = np.argsort(beta, kind="stable")[:count]
    return beta[order], family[order]


def check_satellite(satellite):
    """Raise ValueError unless `satellite` is a `Satellite` (the entry points' first check)."""
    if not isinstance(satellite, Satellite):
        from .general_satellite import GeneralSatellite
        if isinstance(satellite, GeneralSatellite):
            raise ValueError(f"satellite must be a statespace.Satellite (the symmetric double-beam satellite): "
                             f"{satellite.name!r} is a GeneralSatellite, which takes natural_modes, plant, the "
                             f"plant FMUs and scenarios/three_axis.py; this function takes the paper's satellite")
        raise ValueError(f"satellite must be a statespace.Satellite, got {type(satellite).__name__}")


def rigid_body_modes(satellite):
    """The translation and rotation modes, mass-normalized.

    Translation: w = 1 / sqrt(total_mass) everywhere.  Rotation about the
    centre of mass: w = u / sqrt(total_inertia).
    """
    amplitudes = np.zeros((2, 4))
    amplitudes[0, 0] = 1 / np.sqrt(satellite.total_mass)
    amplitudes[1, 0] = 1 / np.sqrt(satellite.total_inertia)
    return NaturalModes(satellite, [0, 0], np.array([TRANSLATION, ROTATION], dtype=object),
                        [0.0, 0.0], amplitudes)
