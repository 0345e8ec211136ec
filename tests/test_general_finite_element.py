"""Tests of the general finite-element model `statespace.general_finite_element`.

Every expected value comes from a source independent of the code under test:
the clamped-free beam roots (Blevins, *Formulas for Natural Frequency and
Mode Shape* (1979), Table 8-1, and its tip-mass frequency equation), the
torsion of a cantilever with a tip inertia (closed form solved by brentq),
the exact paper-case solver `statespace.natural_modes` (frequency equations,
Wittrick-Williams counts), the rigid-body mass properties of the satellite
summed by hand, the known h^4 convergence of cubic elements, symmetry, and
dense eigenvalues of the assembled pencil (for the inertia count).
"""

from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np
import pytest
import scipy.linalg
from scipy.optimize import brentq

from statespace import Satellite, natural_modes
from statespace import general_finite_element as gfe
from statespace.general_finite_element import (assemble_general_system, count_below,
                                               general_finite_element_modes,
                                               hermite_element_matrices)
from statespace.limits import MAX_ELEMENTS_PER_BOOM

#: roots of 1 + cos(b) cosh(b) = 0, Blevins (1979) Table 8-1, clamped-free
CANTILEVER_BETA = np.array([1.87510407, 4.69409113, 7.85475744])


# -- stand-in descriptions (the attribute names of statespace.general_satellite) --
@dataclass(frozen=True)
class Body:
    mass: float
    inertia: np.ndarray


@dataclass(frozen=True)
class Boom:
    root: np.ndarray
    axes: np.ndarray
    length: float = 2.0
    mass_per_length: float = 0.7
    bending_stiffness: tuple = (3.0, 11.0)
    torsional_stiffness: object = None
    polar_inertia_per_length: float = 0.0
    tip_mass: float = 0.0
    tip_inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))
    name: str = "boom"


@dataclass(frozen=True)
class Sat:
    body: Body
    booms: tuple


def _rotation(angles):
    """A proper rotation matrix from three angles (rad) about x, y, z."""
    a, b, c = angles
    rx = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    ry = np.array([[np.cos(b), 0, np.sin(b)], [0, 1, 0], [-np.sin(b), 0, np.cos(b)]])
    rz = np.array([[np.cos(c), -np.sin(c), 0], [np.sin(c), np.cos(c), 0], [0, 0, 1]])
    return rz @ ry @ rx


def _axes(e, a1):
    """Rows (e, a1, e x a1)."""
    e, a1 = np.asarray(e, float), np.asarray(a1, float)
    return np.array([e, a1, np.cross(e, a1)])


#: an oblique boom: root off the centre of mass, axes not aligned with the body
OBLIQUE_AXES = _rotation((0.3, 0.7, -0.4)).T
OBLIQUE_ROOT = np.array([0.3, -0.2, 0.5])


def _on_heavy_body(boom, factor=1e9):
    """`boom` alone on a body of `factor` times its mass and inertia: a clamped root."""
    boom_mass = boom.mass_per_length * boom.length + boom.tip_mass
    arm = np.linalg.norm(boom.root) + boom.length
    return Sat(Body(factor * boom_mass, factor * boom_mass * arm**2 * np.eye(3)), (boom,))


def _cantilever_beta(tip_ratio, count):
    """Roots of the clamped-free beam with a tip point mass, Blevins (1979) Table 8-1 case 3:
    1 + cos b cosh b + mu b (cos b sinh b - sin b cosh b) = 0, mu = m_tip / (rho L).

    Divided by cosh b to stay well scaled; brackets from a fine sign scan.
    """
    def equation(b):
        return (1 / np.cosh(b) + np.cos(b)
                + tip_ratio * b * (np.cos(b) * np.tanh(b) - np.sin(b)))
    grid = np.linspace(0.1, (count + 1) * np.pi, 20000)
    values = equation(grid)
    brackets = np.nonzero(np.sign(values[:-1]) != np.sign(values[1:]))[0][:count]
    return np.array([brentq(equation, grid[i], grid[i + 1], xtol=1e-15, rtol=1e-15) for i in brackets])


def _torsion_roots(ratio, count):
    """Roots z = kL of z tan z = ratio (= rho_Ip L / I_tip): torsion of a cantilever with a
    tip inertia (phi = sin kx; GJ phi'(L) = omega^2 I_tip phi(L)); one in each (j pi, j pi + pi/2)."""
    return np.array([brentq(lambda z: z * np.tan(z) - ratio, j * np.pi + 1e-12,
                            j * np.pi + np.pi / 2 - 1e-12, xtol=1e-15, rtol=1e-15)
                     for j in range(count)])


def _paper_pair(sat):
    """The paper's satellite as two opposed booms at (+-R, 0, 0), lateral axis y."""
    booms = tuple(Boom(root=np.array([s * sat.body_radius, 0.0, 0.0]),
                       axes=_axes((s, 0, 0), (0, 1, 0)), length=sat.boom_length,
                       mass_per_length=sat.boom_mass_per_length,
                       bending_stiffness=(sat.boom_bending_stiffness,) * 2,
                       tip_mass=sat.tip_mass, name=name)
                  for s, name in ((1.0, "+x"), (-1.0, "-x")))
    return Sat(Body(sat.body_mass, sat.body_inertia * np.eye(3)), booms)


def _cross(radius=0.4, length=2.0, rho=0.7, ei=3.0, tip_mass=0.3, body_mass=2.0,
           inertia=(1.5, 1.5, 2.5)):
    """Four equal booms along +x, +y, -x, -y from roots at distance `radius`, lateral z."""
    booms = []
    for angle in np.arange(4) * np.pi / 2:
        e = np.array([np.cos(angle), np.sin(angle), 0.0]).round(15)
        booms.append(Boom(root=radius * e, axes=_axes(e, (0, 0, 1)), length=length,
                          mass_per_length=rho, bending_stiffness=(ei, ei), tip_mass=tip_mass,
                          name=f"boom at {np.degrees(angle):.0f} deg"))
    return Sat(Body(body_mass, np.diag(inertia)), tuple(booms))


def _rotated(sat, rotation):
    """The same satellite described in body axes rotated by `rotation`."""
    booms = tuple(Boom(root=rotation @ b.root, axes=b.axes @ rotation.T, length=b.length,
                       mass_per_length=b.mass_per_length, bending_stiffness=b.bending_stiffness,
                       torsional_stiffness=b.torsional_stiffness,
                       polar_inertia_per_length=b.polar_inertia_per_length, tip_mass=b.tip_mass,
                       tip_inertia=b.tip_inertia, name=b.name) for b in sat.booms)
    return Sat(Body(sat.body.mass, rotation @ sat.body.inertia @ rotation.T), booms)


def _general_satellite():
    """Three unequal booms in general directions, with torsion, tip bodies and inertia products."""
    tip_inertia = np.array([[0.04, 0.01, -0.005], [0.01, 0.03, 0.002], [-0.005, 0.002, 0.05]])
    booms = (
        Boom(root=OBLIQUE_ROOT, axes=OBLIQUE_AXES, torsional_stiffness=1.5,
             polar_inertia_per_length=0.02, tip_mass=0.2, tip_inertia=tip_inertia, name="a"),
        Boom(root=np.array([-0.4, 0.1, 0.0]), axes=_rotation((1.1, -0.2, 2.0)).T, length=1.3,
             mass_per_length=0.5, bending_stiffness=(5.0, 2.0), tip_mass=0.1,
             tip_inertia=np.diag([0.01, 0.02, 0.02]), name="b_torsionally_rigid"),
        Boom(root=np.array([0.0, 0.0, -0.5]), axes=_rotation((-0.5, 0.4, 0.9)).T, length=1.7,
             mass_per_length=0.4, bending_stiffness=(4.0, 4.5), torsional_stiffness=0.8,
             tip_mass=0.05, tip_inertia=np.diag([0.03, 0.015, 0.02]), name="c_torsion_spring"),
    )
    return Sat(Body(3.0, np.array([[2.0, 0.1, 0.0], [0.1, 1.5, -0.2], [0.0, -0.2, 2.5]])), booms)


# -- element and assembly ------------------------------------------------------------
def test_element_integrals_are_the_textbook_matrices():
    """Przemieniecki (1968) ch. 5 and 11: Hermite stiffness, consistent mass, and the
    'geometric' matrix integral N'^T N' = 1/(30 h) [[36, 3h, -36, 3h], ...]."""
    h = 0.37
    curvature, gradient, value = hermite_element_matrices(h)
    k = 1 / h**3 * np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h**2, -6 * h, 2 * h**2],
                             [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h**2, -6 * h, 4 * h**2]])
    m = h / 420 * np.array([[156, 22 * h, 54, -13 * h], [22 * h, 4 * h**2, 13 * h, -3 * h**2],
                            [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h**2, -22 * h, 4 * h**2]])
    g = 1 / (30 * h) * np.array([[36, 3 * h, -36, 3 * h], [3 * h, 4 * h**2, -3 * h, -h**2],
                                 [-36, -3 * h, 36, -3 * h], [3 * h, -h**2, -3 * h, 4 * h**2]])
    np.testing.assert_allclose(curvature, k, rtol=1e-13)
    np.testing.assert_allclose(value, m, rtol=1e-13, atol=1e-16)
    np.testing.assert_allclose(gradient, g, rtol=1e-13, atol=1e-15)


def test_rigid_body_mass_matrix_is_the_mass_properties_summed_by_hand():
    """The 6x6 mass matrix of the rigid motions: body, line booms (plus rho_Ip about e),
    tip points and tip inertias (rotated to body axes)."""
    sat = _general_satellite()
    system = assemble_general_system(sat, 3)
    expected = np.zeros((6, 6))
    expected[:3, :3] = sat.body.mass * np.eye(3)
    expected[3:, 3:] = sat.body.inertia

    def point(mass, p):
        s = np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
        return mass * np.block([[np.eye(3), -s], [s, -s @ s]])

    for b in sat.booms:
        e = b.axes[0]
        x, w = np.polynomial.legendre.leggauss(6)            # exact for the quadratic moments
        for xi, wi in zip(0.5 * b.length * (x + 1), 0.5 * b.length * w):
            expected += point(b.mass_per_length * wi, b.root + xi * e)
        expected[3:, 3:] += b.polar_inertia_per_length * b.length * np.outer(e, e)
        expected += point(b.tip_mass, b.root + b.length * e)
        expected[3:, 3:] += b.axes.T @ b.tip_inertia @ b.axes
    np.testing.assert_allclose(system.mass[:6, :6].toarray(), expected, rtol=1e-12, atol=1e-14)


def test_matrices_are_symmetric_and_stiffness_is_the_strain_sum_of_squares():
    system = assemble_general_system(_general_satellite(), 4)
    k, m = system.stiffness.toarray(), system.mass.toarray()
    assert system.size == 6 + (6 * 4 + 1) + 4 * 4 + (4 * 4 + 1)
    assert system.boom_offsets[0] == 6 and system.boom_offsets[-1] == system.size
    np.testing.assert_array_equal(k, k.T)
    np.testing.assert_array_equal(m, m.T)
    strain = system.strain_operator.toarray()
    np.testing.assert_allclose(strain.T @ strain, k, atol=1e-10 * np.abs(k).max())
    assert np.linalg.eigvalsh(m).min() > 0
    # the rigid motions are exactly the null space of K
    np.testing.assert_array_equal(k @ system.rigid_body_vectors(), 0.0)
    assert np.sum(np.linalg.eigvalsh(k) < 1e-9 * np.abs(k).max()) == 6


def test_nodal_values_of_a_rigid_motion_are_its_displacement_field():
    """A body rotation Theta about the origin moves boom point r + x e by Theta x (r + x e)."""
    sat = _general_satellite()
    system = assemble_general_system(sat, 5)
    theta = np.array([0.3, -0.7, 0.2])
    velocity = np.array([0.1, 0.4, -0.9])
    vector = system.rigid_body_vectors() @ np.concatenate([velocity, theta])
    for k, b in enumerate(sat.booms):
        x = system.node_positions(k)
        np.testing.assert_allclose(x, np.linspace(0, b.length, 6))
        points = b.root + x[:, None] * b.axes[0]
        local = (velocity + np.cross(theta, points)) @ b.axes.T       # (n+1, 3) in (e, a1, a2)
        values = system.boom_nodal_values(vector, k)                  # (n+1, 5)
        np.testing.assert_allclose(values[:, :2], local[:, 1:], atol=1e-14)
        np.testing.assert_allclose(values[:, 2:], np.tile(b.axes @ theta, (6, 1)), atol=1e-14)
        np.testing.assert_allclose(system.boom_axial_values(vector, k), local[0, 0], atol=1e-14)
    assert system.boom_nodal_values(np.stack([vector] * 3, axis=1), 1).shape == (3, 6, 5)


# -- against closed forms ------------------------------------------------------------
def test_heavy_body_gives_the_cantilever_in_both_planes():
    """Blevins Table 8-1: omega = beta^2 sqrt(EI / (rho L^4)), EI_1 != EI_2; Richardson from
    meshes n and 2n removes the h^4 term."""
    boom = Boom(root=OBLIQUE_ROOT, axes=OBLIQUE_AXES)
    sat = _on_heavy_body(boom)
    omega = []
    for ei in boom.bending_stiffness:
        omega.append(CANTILEVER_BETA**2 * np.sqrt(ei / (boom.mass_per_length * boom.length**4)))
    exact = np.sort(np.concatenate(omega))
    coarse = general_finite_element_modes(sat, 6, elements_per_boom=16)
    fine = general_finite_element_modes(sat, 6, elements_per_boom=32)
    assert np.all(fine.omega_rad_s > exact * (1 - 1e-9))                # from above
    np.testing.assert_allclose(fine.omega_rad_s, exact, rtol=3e-6)
    richardson = (16 * fine.omega_rad_s - coarse.omega_rad_s) / 15
    np.testing.assert_allclose(richardson, exact, rtol=5e-8)
    # the deflection plane: EI_1 modes move along a1 only, EI_2 ones along a2 only
    values = fine.system.boom_nodal_values(fine.vectors, 0)            # (6, n+1, 5)
    along_a1 = np.abs(values[:, -1, 0]) > np.abs(values[:, -1, 1])
    np.testing.assert_array_equal(along_a1, np.isin(exact, omega[0]))


def test_cantilever_with_tip_mass():
    boom = Boom(root=np.zeros(3), axes=_axes((0, 0, 1), (1, 0, 0)), tip_mass=0.9,
                bending_stiffness=(4.0, 4.0))
    beta = _cantilever_beta(boom.tip_mass / (boom.mass_per_length * boom.length), 3)
    exact = np.repeat(beta**2 * np.sqrt(4.0 / (boom.mass_per_length * boom.length**4)), 2)
    modes = general_finite_element_modes(_on_heavy_body(boom), 6, elements_per_boom=40)
    np.testing.assert_allclose(modes.omega_rad_s, exact, rtol=1e-6)


def _cantilever_with_tip_body_beta(tip_ratio, rotary_ratio, count):
    """Roots b = lambda L of the clamped-free beam with a tip mass m and rotary inertia J.

    Derived here from u = A (cosh - cos) + B (sinh - sin) (clamped root) and the tip
    conditions EI u''(L) = omega^2 J u'(L), EI u'''(L) = -omega^2 m u(L) (stationary
    V - omega^2 T): the 2x2 determinant, divided by cosh^2 b; mu = m / (rho L),
    j = J / (rho L^3).  At mu = j = 0 it is 2 (1 + cos b cosh b) / cosh^2 b.
    """
    def equation(b):
        ch, sh, c, s = 1.0, np.tanh(b), np.cos(b) / np.cosh(b), np.sin(b) / np.cosh(b)
        j, mu = rotary_ratio * b**3, tip_ratio * b
        return ((ch + c - j * (sh + s)) * (ch + c + mu * (sh - s))
                - (sh + s - j * (ch - c)) * (sh - s + mu * (ch - c)))
    grid = np.linspace(0.1, (count + 1) * np.pi, 20000)
    values = equation(grid)
    brackets = np.nonzero(np.sign(values[:-1]) != np.sign(values[1:]))[0][:count]
    return np.array([brentq(equation, grid[i], grid[i + 1], xtol=1e-15, rtol=1e-15) for i in brackets])


def test_cantilever_with_tip_mass_and_rotary_inertia_in_each_plane():
    """The tip inertia about a2 loads the slope u1' = theta_2 (bending along a1), the one
    about a1 loads -u2' = theta_1 (bending along a2)."""
    ei, tip, j_a1, j_a2 = (3.0, 11.0), 0.3, 0.02, 0.05
    boom = Boom(root=OBLIQUE_ROOT, axes=OBLIQUE_AXES, bending_stiffness=ei, tip_mass=tip,
                tip_inertia=np.diag([0.0, j_a1, j_a2]))
    rho, length = boom.mass_per_length, boom.length
    mu = tip / (rho * length)
    along_a1 = (_cantilever_with_tip_body_beta(mu, j_a2 / (rho * length**3), 6)**2
                * np.sqrt(ei[0] / (rho * length**4)))
    along_a2 = (_cantilever_with_tip_body_beta(mu, j_a1 / (rho * length**3), 6)**2
                * np.sqrt(ei[1] / (rho * length**4)))
    np.testing.assert_allclose(_cantilever_with_tip_body_beta(0.0, 0.0, 3), CANTILEVER_BETA, rtol=1e-8)
    modes = general_finite_element_modes(_on_heavy_body(boom), 6, elements_per_boom=60)
    np.testing.assert_allclose(modes.omega_rad_s, np.sort(np.concatenate([along_a1, along_a2]))[:6],
                               rtol=1e-6)


def test_torsion_of_a_cantilever_with_tip_inertia():
    """kL tan(kL) = rho_Ip L / I_tip, omega = k sqrt(GJ / rho_Ip); bending made stiff so the
    lowest modes are the torsional ones."""
    gj, rho_ip, tip = 1.5, 0.02, 0.05
    boom = Boom(root=OBLIQUE_ROOT, axes=OBLIQUE_AXES, bending_stiffness=(3e4, 1.1e5),
                torsional_stiffness=gj, polar_inertia_per_length=rho_ip,
                tip_inertia=np.diag([tip, 0.0, 0.0]))
    exact = _torsion_roots(rho_ip * boom.length / tip, 3) / boom.length * np.sqrt(gj / rho_ip)
    modes = general_finite_element_modes(_on_heavy_body(boom), 3, elements_per_boom=16)
    np.testing.assert_allclose(modes.omega_rad_s, exact, rtol=1e-7)
    values = modes.system.boom_nodal_values(modes.vectors, 0)
    assert np.all(np.abs(values[:, :, 2]).max(axis=1) > 1e3 * np.abs(values[:, :, :2]).max(axis=(1, 2)))


def test_massless_torsion_spring_with_tip_inertia():
    """rho_Ip = 0: a spring GJ/L on the tip inertia, omega = sqrt(GJ / (L I_tip)), exactly."""
    gj, tip = 0.8, 0.03
    boom = Boom(root=OBLIQUE_ROOT, axes=OBLIQUE_AXES, bending_stiffness=(3e4, 1.1e5),
                torsional_stiffness=gj, tip_inertia=np.diag([tip, 0.0, 0.0]))
    modes = general_finite_element_modes(_on_heavy_body(boom), 1, elements_per_boom=3)
    np.testing.assert_allclose(modes.omega_rad_s, [np.sqrt(gj / (boom.length * tip))], rtol=1e-8)


def test_convergence_rates():
    """Cubic elements: bending eigenvalue error ~ h^4 (ratio 16 per halving); cubic twist
    elements converge faster still (~h^6)."""
    bending = Boom(root=OBLIQUE_ROOT, axes=OBLIQUE_AXES, bending_stiffness=(3.0, 3.0))
    exact = np.repeat(CANTILEVER_BETA**2 * np.sqrt(3.0 / (0.7 * 2.0**4)), 2)
    errors = [general_finite_element_modes(_on_heavy_body(bending), 6, n).omega_rad_s / exact - 1
              for n in (8, 16)]
    ratio = errors[0][2:] / errors[1][2:]                 # modes 2 and 3 (mode 1 is too accurate)
    assert np.all((ratio > 14) & (ratio < 17)), ratio

    gj, rho_ip, tip = 1.5, 0.02, 0.05
    torsion = Boom(root=OBLIQUE_ROOT, axes=OBLIQUE_AXES, bending_stiffness=(3e4, 1.1e5),
                   torsional_stiffness=gj, polar_inertia_per_length=rho_ip,
                   tip_inertia=np.diag([tip, 0.0, 0.0]))
    exact = _torsion_roots(rho_ip * 2.0 / tip, 3) / 2.0 * np.sqrt(gj / rho_ip)
    errors = [general_finite_element_modes(_on_heavy_body(torsion), 3, n).omega_rad_s / exact - 1
              for n in (4, 8)]
    assert np.all(errors[1][1:] > 0)
    assert np.all(errors[0][1:] / errors[1][1:] > 30), errors


# -- against the exact paper-case solver ----------------------------------------------
def test_paper_satellite_gives_each_exact_frequency_twice():
    """ATS-D as two opposed torsionally rigid booms, body inertia Is about every axis: the
    in-plane and the out-of-plane modes are both the paper's (`natural_modes`)."""
    sat = Satellite.ats_d()
    exact = natural_modes(sat, 6).omega_rad_s
    modes = general_finite_element_modes(_paper_pair(sat), 12, elements_per_boom=100)
    np.testing.assert_allclose(modes.omega_rad_s, np.repeat(exact, 2), rtol=1e-6)
    assert np.abs(modes.rigid_omega_rad_s).max() < 1e-6 * modes.omega_rad_s[0]


def test_cross_of_four_booms_has_the_predicted_repeated_modes():
    """Symmetry splits the cross (lateral axis z, no torsion) into paper-case problems:

    - out of plane, body translating along z: the paper's symmetric family with half the
      body mass per opposed pair;
    - out of plane, body rotating about x (or y, same inertia): one opposed pair bends
      antisymmetrically with the body inertia, the other pair only twists rigidly: the
      paper's antisymmetric family, TWICE;
    - in plane, body rotating about z: the antisymmetric family with half the inertia;
    - in plane, body translating along x (or y): one pair bends symmetrically, the other
      rides axially: the symmetric family with body mass m + 2 (rho L + m_tip), TWICE;
    - body at rest, adjacent booms opposite: the clamped-free cantilever, in plane and
      out of plane (EI_1 = EI_2): TWICE.
    """
    radius, length, rho, ei, tip, mass, inertia = 0.4, 2.0, 0.7, 3.0, 0.3, 2.0, (1.5, 1.5, 2.5)
    cross = _cross(radius, length, rho, ei, tip, mass, inertia)
    count = 8

    def family(body_mass, body_inertia, which):
        pair = Satellite(body_mass=body_mass, body_inertia=body_inertia, body_radius=radius,
                         boom_length=length, boom_mass_per_length=rho, boom_bending_stiffness=ei,
                         tip_mass=tip, units="SI")
        modes = natural_modes(pair, 2 * count + 2)
        return modes.omega_rad_s[np.asarray(modes.family) == which][:count]

    scale = np.sqrt(ei / (rho * length**4))
    expected = np.sort(np.concatenate([
        family(mass / 2, inertia[0], "symmetric"),
        np.repeat(family(mass, inertia[0], "antisymmetric"), 2),
        family(mass, inertia[2] / 2, "antisymmetric"),
        np.repeat(family(mass + 2 * (rho * length + tip), inertia[2], "symmetric"), 2),
        np.repeat(_cantilever_beta(tip / (rho * length), count)**2 * scale, 2)]))[:count * 2]
    modes = general_finite_element_modes(cross, count * 2, elements_per_boom=30)
    np.testing.assert_allclose(modes.omega_rad_s, expected, rtol=2e-6)
    # multiplicity by the inertia count, just above and below each pair
    for omega in np.unique(expected.round(6)):
        jump = (count_below(modes.system, omega * (1 + 1e-5))
                - count_below(modes.system, omega * (1 - 1e-5)))
        assert jump == np.sum(np.isclose(expected, omega, rtol=1e-6))


def test_rigid_rotation_of_the_description_leaves_the_frequencies():
    sat = _general_satellite()
    reference = general_finite_element_modes(sat, 10, elements_per_boom=8)
    rotation = _rotation((0.9, -1.3, 2.2))
    turned = general_finite_element_modes(_rotated(sat, rotation), 10, elements_per_boom=8)
    np.testing.assert_allclose(turned.omega_rad_s, reference.omega_rad_s, rtol=1e-10)
    # the body motions turn with the description
    np.testing.assert_allclose(np.abs(turned.body[:, :3]), np.abs(reference.body[:, :3] @ rotation.T),
                               atol=1e-8 * np.abs(reference.body).max())


def test_modes_are_mass_orthonormal_and_orthogonal_to_the_rigid_modes():
    modes = general_finite_element_modes(_general_satellite(), 12, elements_per_boom=20)
    system = modes.system
    m = system.mass
    v = modes.vectors
    np.testing.assert_allclose(v.T @ (m @ v), np.eye(12), atol=1e-10)
    np.testing.assert_allclose(modes.rigid_vectors.T @ (m @ modes.rigid_vectors), np.eye(6), atol=1e-12)
    np.testing.assert_allclose(modes.rigid_vectors.T @ (m @ v), 0.0, atol=1e-10)
    # eigen-residual, and the body 6-vectors are the first six unknowns
    residual = system.stiffness @ v - (m @ v) * modes.omega_rad_s**2
    assert np.abs(residual).max() < 1e-7 * np.abs(system.stiffness @ v).max()
    np.testing.assert_array_equal(modes.body, v[:6].T)
    assert np.all(np.diff(modes.omega_rad_s) >= 0)
    assert np.abs(modes.rigid_omega_rad_s).max() < 1e-6 * modes.omega_rad_s[0]
    with pytest.raises(ValueError):
        modes.omega_rad_s[0] = 1.0


def test_sparse_and_dense_solutions_agree():
    """Shift-invert Lanczos + Ritz refinement against a dense solve of the same pencil
    (float64 conditioning of the pencil limits the agreement to about 1e-8)."""
    sat = _general_satellite()
    sparse = general_finite_element_modes(sat, 10, elements_per_boom=12)
    assert sparse.system.size > gfe._DENSE_LIMIT
    dense_values = scipy.linalg.eigh(sparse.system.stiffness.toarray(), sparse.system.mass.toarray(),
                                     eigvals_only=True, subset_by_index=[6, 15])
    np.testing.assert_allclose(sparse.omega_rad_s, np.sqrt(dense_values), rtol=1e-7)


def test_a_mode_missed_by_the_solver_is_detected_and_recovered(monkeypatch):
    """Drop one flexible eigenpair from the first solve: the inertia count must notice and the
    retry (more vectors, another start) must restore it."""
    sat = _general_satellite()
    reference = general_finite_element_modes(sat, 8, elements_per_boom=12).omega_rad_s
    solve = gfe._lowest_eigenpairs
    attempts = []

    def lossy(system, k, sigma, attempt):
        attempts.append(attempt)
        values, vectors = solve(system, k, sigma, attempt)
        if attempt == 0:
            return np.delete(values, 9), np.delete(vectors, 9, axis=1)
        return values, vectors

    monkeypatch.setattr(gfe, "_lowest_eigenpairs", lossy)
    recovered = general_finite_element_modes(sat, 8, elements_per_boom=12).omega_rad_s
    assert attempts == [0, 1]
    np.testing.assert_allclose(recovered, reference, rtol=1e-9)


def test_count_below_is_the_number_of_eigenvalues_below():
    system = assemble_general_system(_general_satellite(), 6)
    values = scipy.linalg.eigh(system.stiffness.toarray(), system.mass.toarray(), eigvals_only=True)
    omega = np.sqrt(np.maximum(values, 0.0))
    assert count_below(system, 0.0) == 0
    assert count_below(system, 1e-3 * omega[6]) == 6
    for i in (6, 7, 11, 30, system.size - 1):
        middle = 0.5 * (omega[i] + omega[i + 1]) if i + 1 < system.size else 2 * omega[i]
        assert count_below(system, middle) == i + 1


# -- validation -----------------------------------------------------------------------
@pytest.mark.parametrize("count, elements, match", [
    (0, 4, "count"), (1.5, 4, "count"), (True, 4, "count"), (10**6, 4, "count"),
    (3, 0, "elements_per_boom"), (3, MAX_ELEMENTS_PER_BOOM + 1, "elements_per_boom"),
    (3, 2.0, "elements_per_boom")])
def test_bad_counts_are_refused(count, elements, match):
    with pytest.raises(ValueError, match=match):
        general_finite_element_modes(_general_satellite(), count, elements_per_boom=elements)


def test_count_up_to_the_unknowns_available():
    sat = _on_heavy_body(Boom(root=np.zeros(3), axes=np.eye(3)), factor=1e3)
    system = assemble_general_system(sat, 2)
    general_finite_element_modes(sat, system.size - 6, elements_per_boom=2)
    with pytest.raises(ValueError, match=f"count must be an integer in \\[1, {system.size - 6}\\]"):
        general_finite_element_modes(sat, system.size - 5, elements_per_boom=2)


@pytest.mark.parametrize("change, match", [
    (dict(axes=np.diag([1.0, 1.0, -1.0])), "axes"),
    (dict(axes=2 * np.eye(3)), "axes"),
    (dict(length=-1.0), "length"),
    (dict(mass_per_length=0.0), "mass_per_length"),
    (dict(bending_stiffness=(1.0,)), "bending_stiffness"),
    (dict(bending_stiffness=(1.0, -2.0)), r"bending_stiffness\[1\]"),
    (dict(torsional_stiffness=0.0), "torsional_stiffness"),
    (dict(tip_inertia=np.array([[1.0, 2.0, 0], [0, 1.0, 0], [0, 0, 1.0]])), "symmetric"),
    (dict(tip_inertia=-np.eye(3)), "semi-definite"),
    (dict(root=np.array([np.nan, 0, 0])), "root")])
def test_bad_booms_are_refused_naming_the_boom(change, match):
    fields = dict(root=np.zeros(3), axes=np.eye(3), name="probe")
    fields.update(change)
    sat = Sat(Body(1.0, np.eye(3)), (Boom(root=np.ones(3), axes=np.eye(3)), Boom(**fields)))
    with pytest.raises(ValueError, match=match) as error:
        assemble_general_system(sat, 2)
    assert "boom 1 ('probe')" in str(error.value)


def test_massless_rigid_motion_is_refused():
    """No body inertia, one torsionally rigid boom through the centre of mass, no rho_Ip:
    spinning about the boom costs no kinetic energy."""
    sat = Sat(Body(1.0, np.zeros((3, 3))), (Boom(root=np.zeros(3), axes=np.eye(3)),))
    with pytest.raises(ValueError, match="without inertia"):
        assemble_general_system(sat, 2)
    with pytest.raises(ValueError, match="at least one boom"):
        assemble_general_system(Sat(Body(1.0, np.eye(3)), ()), 2)


def test_simple_namespace_descriptions_work():
    boom = SimpleNamespace(root=[0.0, 0.0, 0.0], axes=np.eye(3).tolist(), length=1.0,
                           mass_per_length=1.0, bending_stiffness=[1.0, 1.0], torsional_stiffness=None,
                           polar_inertia_per_length=0, tip_mass=0, tip_inertia=np.zeros((3, 3)), name="b")
    sat = SimpleNamespace(body=SimpleNamespace(mass=1e9, inertia=1e9 * np.eye(3)), booms=[boom])
    modes = general_finite_element_modes(sat, 2, elements_per_boom=20)
    np.testing.assert_allclose(modes.omega_rad_s, CANTILEVER_BETA[0]**2, rtol=1e-6)


# -- with the real description classes ------------------------------------------------------
def test_real_general_satellite_of_the_paper_gives_each_exact_frequency_twice():
    general = pytest.importorskip("statespace.general_satellite")
    sat = Satellite.ats_d()
    description = general.GeneralSatellite.from_satellite(sat)
    modes = general_finite_element_modes(description, 6, elements_per_boom=60)
    np.testing.assert_allclose(modes.omega_rad_s, np.repeat(natural_modes(sat, 3).omega_rad_s, 2),
                               rtol=1e-6)


def test_real_general_satellite_matches_the_stand_in_and_its_mass_properties():
    """The same satellite through `GeneralSatellite` (its own rigid-body mass matrix, summed
    independently) and through the stand-in classes of this file."""
    general = pytest.importorskip("statespace.general_satellite")
    stand_in = _general_satellite()
    booms = tuple(general.Boom(root=b.root, direction=b.axes[0], lateral=b.axes[1], length=b.length,
                               mass_per_length=b.mass_per_length, bending_stiffness=b.bending_stiffness,
                               torsional_stiffness=b.torsional_stiffness,
                               polar_inertia_per_length=b.polar_inertia_per_length, tip_mass=b.tip_mass,
                               tip_inertia=b.tip_inertia, name=b.name) for b in stand_in.booms)
    real = general.GeneralSatellite(general.RigidBody(stand_in.body.mass, stand_in.body.inertia), booms)
    system = assemble_general_system(real, 3)
    np.testing.assert_allclose(system.mass[:6, :6].toarray(), real.rigid_mass_matrix,
                               rtol=1e-12, atol=1e-13)
    ours = general_finite_element_modes(real, 8, elements_per_boom=8).omega_rad_s
    theirs = general_finite_element_modes(stand_in, 8, elements_per_boom=8).omega_rad_s
    np.testing.assert_allclose(ours, theirs, rtol=1e-12)
