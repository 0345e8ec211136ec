"""The exact dynamic stiffness of one general boom (statespace/boom_stiffness.py).

Every check is against an independent source:

- the member matrices against the ODE solved in mpmath (cosh, sinh, cos, sin
  basis, K = F A^-1 at 40 significant digits after the cancellation), and
  omega = 0 against the textbook static matrices (Przemieniecki 1968, Eq. 5.116);
- the clamped-free cantilever against its frequency equation
  1 + cos b cosh b = 0 (Blevins, Formulas for Natural Frequency and Mode
  Shape, Table 8-1: 1.87510407, 4.69409113, 7.85475744);
- a cantilever with a tip mass and rotary inertia against the classical 4x4
  boundary determinant, and torsion with a tip inertia against
  kL tan kL = rho_Ip L / I_tip (Blevins Table 8-19);
- the count with a full (non-diagonal) tip inertia against a Hermite
  finite-element cantilever built here;
- the energy identities of an exact dynamic stiffness (Wittrick & Williams
  1971; Williams & Kennedy 1988): -d(q^T K q)/d(omega^2) = kinetic mass of
  the exact shape, and q^T K q = strain - omega^2 mass;
- the mass matrix -dK/d(omega^2) against a 100-digit mpmath central
  difference of the mpmath member matrices, at omega = 0 against the
  consistent mass matrices (Przemieniecki Eq. 11.30; rho_Ip L / 6 [[2, 1],
  [1, 2]]), and its quadratic form against the quadrature kinetic energy
  of the exact shape;
- statics by hand: a tip moment about a1 bends u2 negative (theta_1 = -u2').
"""

import doctest
import math
from dataclasses import FrozenInstanceError, dataclass, field, replace

import mpmath as mp
import numpy as np
import pytest
import scipy.linalg
from scipy.optimize import brentq

from statespace import boom_stiffness
from statespace.boom_stiffness import (
    SERIES_LIMIT, BoomAssembly, bending_clamped_count, bending_dynamic_stiffness, boom_assembly, boom_fields,
    boom_mass_product, boom_stiffness_product, clamped_root_count, member_clamped_count, nodal_dynamic_stiffness,
    nodal_mass_matrix,
    root_dynamic_stiffness, tip_dof_names, tip_response, torsion_clamped_count, torsion_dynamic_stiffness)


@dataclass(frozen=True)
class Boom:
    """Stand-in with the attributes of statespace.general_satellite.Boom."""
    length: float = 2.0
    mass_per_length: float = 0.8
    bending_stiffness: tuple = (3.0, 7.0)
    torsional_stiffness: object = 5.0
    polar_inertia_per_length: float = 0.05
    tip_mass: float = 0.4
    tip_inertia: np.ndarray = field(default_factory=lambda: np.array(
        [[0.3, 0.05, -0.04], [0.05, 0.2, 0.03], [-0.04, 0.03, 0.25]]))


BARE = Boom(length=1.0, mass_per_length=1.0, bending_stiffness=(1.0, 1.0e4), torsional_stiffness=None,
            polar_inertia_per_length=0.0, tip_mass=0.0, tip_inertia=np.zeros((3, 3)))


# ---------------------------------------------------------------- member matrices

def mp_bending(omega, length, rho, ei):
    """K = F A^-1 of the ODE EI u'''' = rho omega^2 u in mpmath, physical units.

    Basis cosh, sinh, cos, sin of lambda x; the precision grows with the
    cancellation (e^beta at large beta, beta^-4 of 1 - cos cosh at small beta)
    so that 40 significant digits survive.
    """
    beta_estimate = length * (rho * omega**2 / ei) ** 0.25
    mp.mp.dps = int(40 + 0.87 * beta_estimate + 6 * max(0.0, -math.log10(max(beta_estimate, 1e-30))))
    lam = (mp.mpf(rho) * mp.mpf(omega) ** 2 / mp.mpf(ei)) ** mp.mpf(0.25)
    L, EI = mp.mpf(length), mp.mpf(ei)

    def derivative(k, x):
        z = lam * x
        ch, sh, c, s = mp.cosh(z), mp.sinh(z), mp.cos(z), mp.sin(z)
        table = [[ch, sh, c, s], [sh, ch, -s, c], [ch, sh, -c, -s], [sh, ch, s, -c]]
        return [lam**k * value for value in table[k]]

    nodal = mp.matrix([derivative(0, 0), derivative(1, 0), derivative(0, L), derivative(1, L)])
    # end forces on the member: V(0) = EI u'''(0), M(0) = -EI u''(0), V(L) = -EI u'''(L), M(L) = EI u''(L)
    forces = mp.matrix([derivative(3, 0), [-v for v in derivative(2, 0)],
                        [-v for v in derivative(3, L)], derivative(2, L)]) * EI
    k = forces * mp.inverse(nodal)
    return np.array([[float(k[i, j]) for j in range(4)] for i in range(4)])


def relative_error(a, b):
    return np.abs(a - b).max() / np.abs(b).max()


LENGTH, RHO, EI = 2.5, 0.7, 3.1


def omega_of(beta, length=LENGTH, rho=RHO, ei=EI):
    return (beta / length) ** 2 * math.sqrt(ei / rho)


@pytest.mark.parametrize("beta", [1e-6, 1e-4, 1e-2, 0.3, 1.0, 1.4, SERIES_LIMIT * (1 - 1e-9), SERIES_LIMIT,
                                  SERIES_LIMIT * (1 + 1e-9), 1.7, 2.0, 3.0, 4.0])
def test_bending_small_beta_matches_mpmath(beta):
    omega = omega_of(beta)
    k = bending_dynamic_stiffness(omega, LENGTH, RHO, EI)
    assert relative_error(k, mp_bending(omega, LENGTH, RHO, EI)) < 2e-15
    assert np.array_equal(k, k.T)


@pytest.mark.parametrize("beta", [7.0, 50.0, 123.375, 333.25, 709.0, 711.0, 1000.0, 1.0e4])
def test_bending_large_beta_matches_mpmath(beta):
    # rho = EI and L = 2 with a dyadic beta: omega = (beta / 2)^2 and the
    # beta the code forms from it are exact, so this measures the algorithm
    # alone (an input rounding of beta moves K by about beta * eps, below)
    omega = (beta / 2.0) ** 2
    k = bending_dynamic_stiffness(omega, 2.0, 3.1, 3.1)
    assert np.all(np.isfinite(k))
    assert relative_error(k, mp_bending(omega, 2.0, 3.1, 3.1)) < 2e-15


@pytest.mark.parametrize("beta", [50.0, 123.4, 1000.0])
def test_bending_large_beta_general_parameters(beta):
    # K varies on the scale delta beta ~ 1, so forming beta = L (rho omega^2 / EI)^(1/4)
    # in float64 (a few ulp) costs about beta * eps of the norm: the conditioning of K(omega)
    omega = omega_of(beta)
    k = bending_dynamic_stiffness(omega, LENGTH, RHO, EI)
    assert relative_error(k, mp_bending(omega, LENGTH, RHO, EI)) < 2e-15 + 8 * beta * np.finfo(float).eps


def test_bending_static_is_the_textbook_matrix():
    L = LENGTH
    textbook = EI / L**3 * np.array([[12, 6 * L, -12, 6 * L], [6 * L, 4 * L**2, -6 * L, 2 * L**2],
                                     [-12, -6 * L, 12, -6 * L], [6 * L, 2 * L**2, -6 * L, 4 * L**2]])
    assert relative_error(bending_dynamic_stiffness(0.0, L, RHO, EI), textbook) < 1e-15
    # a massless member is static at any frequency
    assert relative_error(bending_dynamic_stiffness(50.0, L, 0.0, EI), textbook) < 1e-15
    # the leading frequency term is minus omega^2 times the consistent mass
    # matrix rho L / 420 [[156, 22L, 54, -13L], ...] (Przemieniecki Eq. 11.30)
    mass = RHO * L / 420 * np.array([[156, 22 * L, 54, -13 * L], [22 * L, 4 * L**2, 13 * L, -3 * L**2],
                                     [54, 13 * L, 156, -22 * L], [-13 * L, -3 * L**2, -22 * L, 4 * L**2]])
    def mass_estimate(omega):
        return (bending_dynamic_stiffness(omega, L, RHO, EI) - textbook) / -omega**2

    # (K - K0) / -omega^2 = M - omega^2 M2 + ...; one Richardson step removes M2
    omega = omega_of(0.2)
    assert relative_error(2 * mass_estimate(omega / math.sqrt(2)) - mass_estimate(omega), mass) < 1e-9


def test_bending_vectorized_over_omega():
    omegas = omega_of(np.array([0.0, 0.5, 1.5, 20.0, 800.0]))
    stacked = bending_dynamic_stiffness(omegas, LENGTH, RHO, EI)
    assert stacked.shape == (5, 4, 4)
    for omega, k in zip(omegas, stacked):
        assert np.array_equal(k, bending_dynamic_stiffness(omega, LENGTH, RHO, EI))


def mp_torsion(omega, length, gj, rho_ip):
    """phi = A cos kx + B sin kx in mpmath; torques T(0) = -GJ phi'(0), T(L) = GJ phi'(L)."""
    mp.mp.dps = 40
    k = mp.mpf(omega) * mp.sqrt(mp.mpf(rho_ip) / mp.mpf(gj))
    L, GJ = mp.mpf(length), mp.mpf(gj)
    nodal = mp.matrix([[1, 0], [mp.cos(k * L), mp.sin(k * L)]])
    forces = GJ * mp.matrix([[0, -k], [-k * mp.sin(k * L), k * mp.cos(k * L)]])
    result = forces * mp.inverse(nodal)
    return np.array([[float(result[i, j]) for j in range(2)] for i in range(2)])


@pytest.mark.parametrize("kl", [1e-8, 1e-3, 0.5, 3.0, 3.2, 40.0, 1.0e3, 1.0e4])
def test_torsion_matches_mpmath(kl):
    # L = 1 and rho_Ip = GJ: kL = omega exactly, so this measures the formula alone
    k = torsion_dynamic_stiffness(kl, 1.0, 2.3, 2.3)
    assert relative_error(k, mp_torsion(kl, 1.0, 2.3, 2.3)) < 2e-15


@pytest.mark.parametrize("kl", [1e-8, 0.5, 3.0, 40.0, 1.0e3])
def test_torsion_general_parameters(kl):
    # forming kL = omega L sqrt(rho_Ip / GJ) rounds by a few ulp: about kL * eps of the norm
    length, gj, rho_ip = 1.7, 2.3, 0.4
    omega = kl / length / math.sqrt(rho_ip / gj)
    k = torsion_dynamic_stiffness(omega, length, gj, rho_ip)
    assert relative_error(k, mp_torsion(omega, length, gj, rho_ip)) < 2e-15 + 8 * kl * np.finfo(float).eps


def test_torsion_static_and_massless():
    static = 2.3 / 1.7 * np.array([[1.0, -1.0], [-1.0, 1.0]])
    assert np.array_equal(torsion_dynamic_stiffness(0.0, 1.7, 2.3, 0.4), static)
    assert np.array_equal(torsion_dynamic_stiffness(9.0, 1.7, 2.3, 0.0), static)


def test_member_clamped_counts():
    # clamped-clamped bending roots cos b cosh b = 1: 4.7300407, 7.8532046 (Blevins Table 8-1)
    counts = [bending_clamped_count(omega_of(b), LENGTH, RHO, EI) for b in (0.0, 1e-7, 4.7300, 4.7301, 7.8532, 7.8533)]
    assert counts == [0, 0, 0, 1, 1, 2]
    # roots near beta = (n + 1/2) pi far up: n - 1 below (n + 1/2) pi - 0.1
    assert bending_clamped_count(omega_of(500.5 * np.pi - 0.1), LENGTH, RHO, EI) == 499
    kl = np.array([0.0, 3.14, 3.15, 6.28, 6.29])
    counts = [torsion_clamped_count(v / 1.7 / math.sqrt(0.4 / 2.3), 1.7, 2.3, 0.4) for v in kl]
    assert counts == [0, 0, 1, 1, 2]


# ---------------------------------------------------------------- counting: cantilevers

def nth_root(count, n, lower, upper):
    """The n-th frequency (1-based) of a count of frequencies strictly below omega, by bisection."""
    assert count(lower) < n <= count(upper)
    for _ in range(200):
        middle = 0.5 * (lower + upper)
        if count(middle) >= n:
            upper = middle
        else:
            lower = middle
        if upper - lower <= 4e-16 * upper:
            break
    return 0.5 * (lower + upper)


def test_clamped_free_cantilever_roots():
    boom = replace(BARE, length=1.3, mass_per_length=0.6, bending_stiffness=(2.2, 2.2e5))
    scale = math.sqrt(2.2 / 0.6) / 1.3**2           # omega = scale * beta^2

    def count(omega):
        return clamped_root_count(omega, boom)

    assert count(0.0) == 0 and count(1e-9) == 0
    roots = [math.sqrt(nth_root(count, n, 0.0, scale * 100.0) / scale) for n in (1, 2, 3)]
    blevins = [1.87510407, 4.69409113, 7.85475744]
    assert np.allclose(roots, blevins, rtol=0, atol=6e-9)
    # the frequency equation 1 + cos b cosh b = 0, bracketed around each root
    equation = [brentq(lambda b: 1 + math.cos(b) * math.cosh(b), b0 - 0.3, b0 + 0.3, xtol=1e-15)
                for b0 in blevins]
    assert np.allclose(roots, equation, rtol=1e-13)


def plane_frequencies(ei, rho, length, tip_mass, rotary, upper):
    """Cantilever with a tip mass and rotary inertia: roots of the classical determinant below `upper`.

    u = A cosh + B sinh + C cos + D sin (lambda x), u(0) = u'(0) = 0,
    EI u''(L) = J omega^2 u'(L), EI u'''(L) = -M omega^2 u(L).
    """
    def determinant(omega):
        lam = (rho * omega**2 / ei) ** 0.25
        z = lam * length
        ch, sh, c, s = math.cosh(z), math.sinh(z), math.cos(z), math.sin(z)
        rows = np.array([
            [1.0, 0.0, 1.0, 0.0],
            [0.0, 1.0, 0.0, 1.0],
            [ei * lam**2 * ch - rotary * omega**2 * lam * sh, ei * lam**2 * sh - rotary * omega**2 * lam * ch,
             -ei * lam**2 * c + rotary * omega**2 * lam * s, -ei * lam**2 * s - rotary * omega**2 * lam * c],
            [ei * lam**3 * sh + tip_mass * omega**2 * ch, ei * lam**3 * ch + tip_mass * omega**2 * sh,
             ei * lam**3 * s + tip_mass * omega**2 * c, -ei * lam**3 * c + tip_mass * omega**2 * s],
        ])
        rows /= np.linalg.norm(rows, axis=1, keepdims=True)
        return np.linalg.det(rows)

    grid = np.linspace(1e-3, upper, 4000)
    values = [determinant(w) for w in grid]
    return [brentq(determinant, a, b, xtol=1e-14, rtol=1e-15)
            for a, b, fa, fb in zip(grid[:-1], grid[1:], values[:-1], values[1:]) if fa * fb < 0]


def torsion_frequencies(gj, rho_ip, length, inertia, upper):
    """kL tan kL = rho_Ip L / I: roots of kL sin kL - mu cos kL in (n pi, n pi + pi/2)."""
    mu = rho_ip * length / inertia
    roots = []
    for n in range(1000):
        kl = brentq(lambda t: t * math.sin(t) - mu * math.cos(t), n * math.pi, n * math.pi + math.pi / 2,
                    xtol=1e-15)
        omega = kl / length / math.sqrt(rho_ip / gj)
        if omega > upper:
            return roots
        roots.append(omega)


def test_tip_mass_rotary_inertia_and_torsion_against_frequency_equations():
    # diagonal tip inertia: the planes and the twist decouple; J_22 acts on
    # plane 1 (theta_2 = u1'), J_11 on plane 2 (theta_1 = -u2'), J_ee on the twist
    boom = Boom(tip_inertia=np.diag([0.3, 0.2, 0.45]))
    upper = 60.0
    expected = sorted(
        plane_frequencies(3.0, 0.8, 2.0, 0.4, 0.45, upper)
        + plane_frequencies(7.0, 0.8, 2.0, 0.4, 0.2, upper)
        + torsion_frequencies(5.0, 0.05, 2.0, 0.3, upper))
    assert len(expected) >= 10
    assert clamped_root_count(upper, boom) == len(expected)
    found = [nth_root(lambda w: clamped_root_count(w, boom), n, 0.0, upper) for n in range(1, len(expected) + 1)]
    assert np.allclose(found, expected, rtol=1e-11)


def hermite_cantilever_frequencies(boom, elements=40, modes=10):
    """Natural frequencies of the clamped-root boom by Hermite cubic finite elements.

    Node DOFs (u1, u1', u2, u2', phi, phi'); Hermite cubics for the twist too
    (stiffness int GJ N' N', mass int rho_Ip N N).  Tip body on
    (u1, u2) and on the rotations (theta_e, theta_1, theta_2) = (phi, -u2', u1').
    """
    L = boom.length
    h = L / elements
    ei_1, ei_2 = boom.bending_stiffness
    k_bend = np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                       [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]]) / h**3
    m_cubic = h / 420 * np.array([[156, 22 * h, 54, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                                  [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]])
    k_twist = np.array([[36, 3 * h, -36, 3 * h], [3 * h, 4 * h * h, -3 * h, -h * h],
                        [-36, -3 * h, 36, -3 * h], [3 * h, -h * h, -3 * h, 4 * h * h]]) / (30 * h)
    size = 6 * (elements + 1)
    K, M = np.zeros((size, size)), np.zeros((size, size))
    for e in range(elements):
        for offset, k_el, m_el in ((0, ei_1 * k_bend, boom.mass_per_length * m_cubic),
                                   (2, ei_2 * k_bend, boom.mass_per_length * m_cubic),
                                   (4, boom.torsional_stiffness * k_twist, boom.polar_inertia_per_length * m_cubic)):
            index = [6 * e + offset, 6 * e + offset + 1, 6 * (e + 1) + offset, 6 * (e + 1) + offset + 1]
            K[np.ix_(index, index)] += k_el
            M[np.ix_(index, index)] += m_el
    tip = 6 * elements
    M[tip, tip] += boom.tip_mass
    M[tip + 2, tip + 2] += boom.tip_mass
    rotations = np.zeros((3, size))
    rotations[0, tip + 4] = 1.0          # theta_e = phi
    rotations[1, tip + 3] = -1.0         # theta_1 = -u2'
    rotations[2, tip + 1] = 1.0          # theta_2 = u1'
    M += rotations.T @ np.asarray(boom.tip_inertia) @ rotations
    free = [i for i in range(size) if i not in (0, 1, 2, 3, 4)]     # clamp u1, u1', u2, u2', phi at the root
    # "gv" (Cholesky, then the standard problem) is the most accurate here: the
    # expert driver's subset loses ~5e-7 on the lowest frequency
    eigenvalues = scipy.linalg.eigh(K[np.ix_(free, free)], M[np.ix_(free, free)], eigvals_only=True, driver="gv")
    return np.sqrt(eigenvalues[:modes])


def test_count_with_coupled_tip_inertia_against_finite_elements():
    boom = Boom()                                     # full tip inertia: products couple the three
    fe = hermite_cantilever_frequencies(boom)
    # the count jumps by one between consecutive FE frequencies
    midpoints = np.concatenate([[0.5 * fe[0]], 0.5 * (fe[1:] + fe[:-1])])
    assert [clamped_root_count(w, boom) for w in midpoints] == list(range(10))
    exact = [nth_root(lambda w: clamped_root_count(w, boom), n, 0.0, fe[9] * 1.01) for n in range(1, 11)]
    # 40 elements: the tenth frequency to about 1.1e-6 (error ~ h^4), the lowest to ~1e-8
    assert np.allclose(exact, fe, rtol=2e-6)
    assert np.allclose(exact[:5], fe[:5], rtol=5e-8)
    # its frequencies come from above (Rayleigh-Ritz), up to its round-off (~1e-8)
    assert np.all(fe >= np.array(exact) * (1 - 1e-7))


def test_torsionally_rigid_tip_products_on_the_root_twist():
    boom = Boom(torsional_stiffness=None)
    names = tip_dof_names(boom)
    assert names == ("u_1", "u_2", "theta_1", "theta_2")
    omega = 1.3
    k = nodal_dynamic_stiffness(omega, boom)
    tip = {name: 6 + i for i, name in enumerate(names)}
    J = boom.tip_inertia
    assert math.isclose(k[3, 3], -omega**2 * (boom.polar_inertia_per_length * boom.length + J[0, 0]), rel_tol=1e-15)
    assert math.isclose(k[3, tip["theta_1"]], -omega**2 * J[0, 1], rel_tol=1e-15)
    assert math.isclose(k[3, tip["theta_2"]], -omega**2 * J[0, 2], rel_tol=1e-15)
    # the root twist is no member DOF: nothing else couples to it
    others = [i for i in range(k.shape[0]) if i not in (3, tip["theta_1"], tip["theta_2"])]
    assert np.all(k[3, others] == 0.0)
    # axial: boom and tip mass on u_e, nothing else
    assert math.isclose(k[0, 0], -omega**2 * (boom.mass_per_length * boom.length + boom.tip_mass), rel_tol=1e-15)
    assert np.all(k[0, 1:] == 0.0)


def test_unequal_bending_stiffness_splits_the_planes():
    # with EI_1 != EI_2 and no tip inertia products the nodal matrix holds the
    # two members, plane 2 with its slope DOF of opposite sign
    boom = Boom(tip_mass=0.0, tip_inertia=np.zeros((3, 3)))
    omega = 2.0
    k = nodal_dynamic_stiffness(omega, boom)
    tip = {name: 6 + i for i, name in enumerate(tip_dof_names(boom))}
    plane_1 = [1, 5, tip["u_1"], tip["theta_2"]]
    plane_2 = [2, 4, tip["u_2"], tip["theta_1"]]
    member_1 = mp_bending(omega, 2.0, 0.8, 3.0)
    member_2 = mp_bending(omega, 2.0, 0.8, 7.0)
    sign = np.array([1.0, -1.0, 1.0, -1.0])
    assert relative_error(k[np.ix_(plane_1, plane_1)], member_1) < 2e-15
    assert relative_error(k[np.ix_(plane_2, plane_2)], sign[:, None] * member_2 * sign) < 2e-15
    assert np.all(k[np.ix_(plane_1, plane_2)] == 0.0)
    # cantilever counts: plane 1 at beta = 1.8751 (omega = beta^2 sqrt(EI / rho) / L^2), plane 2 higher
    first_1 = 1.87510407**2 * math.sqrt(3.0 / 0.8) / 4.0
    first_2 = 1.87510407**2 * math.sqrt(7.0 / 0.8) / 4.0
    rigid = replace(boom, torsional_stiffness=None)
    assert [clamped_root_count(w, rigid) for w in (first_1 * 0.999, first_1 * 1.001, first_2 * 0.999,
                                                   first_2 * 1.001)] == [0, 1, 1, 2]


# ---------------------------------------------------------------- statics and limits

def test_tip_moment_about_a1_bends_u2_negative():
    boom = Boom(torsional_stiffness=None, tip_mass=0.0)
    ei_2 = boom.bending_stiffness[1]
    L = boom.length
    k = nodal_dynamic_stiffness(0.0, boom)
    names = tip_dof_names(boom)
    force = np.zeros(len(names))
    moment = 0.9
    force[names.index("theta_1")] = moment        # static moment about a1 at the tip, root clamped
    q_tip = np.linalg.solve(k[6:, 6:], force)
    # cantilever with an end moment: theta = M L / EI, deflection M L^2 / (2 EI) (Roark Table 8.1)
    assert math.isclose(q_tip[names.index("theta_1")], moment * L / ei_2, rel_tol=1e-14)
    assert math.isclose(q_tip[names.index("u_2")], -moment * L**2 / (2 * ei_2), rel_tol=1e-14)
    assert abs(q_tip[names.index("u_1")]) < 1e-15
    fields = boom_fields(0.0, boom, np.concatenate([np.zeros(6), q_tip]), np.linspace(0.0, L, 7))
    x = np.linspace(0.0, L, 7)
    assert np.allclose(fields.deflection[:, 1], -moment * x**2 / (2 * ei_2), rtol=0, atol=1e-15)
    assert np.allclose(fields.slope[:, 1], -moment * x / ei_2, rtol=0, atol=1e-15)
    assert np.allclose(fields.bending_moment[:, 1], -moment, rtol=1e-14)
    # a tip force along a1: u1 = P L^3 / (3 EI_1), theta_2 = u1' = P L^2 / (2 EI_1)
    force = np.zeros(len(names))
    force[names.index("u_1")] = 1.0
    q_tip = np.linalg.solve(k[6:, 6:], force)
    assert math.isclose(q_tip[names.index("u_1")], L**3 / (3 * boom.bending_stiffness[0]), rel_tol=1e-14)
    assert math.isclose(q_tip[names.index("theta_2")], L**2 / (2 * boom.bending_stiffness[0]), rel_tol=1e-14)


def rigid_mass_matrix(boom):
    """6x6 rigid-body mass matrix of boom + tip about the root point, local axes, by hand.

    A point at x e moves by u + theta x (x e); mass dm = rho dx, tip m_t at L,
    rotary: rho_Ip L about e, J_t at the tip.
    """
    L, rho, m_t = boom.length, boom.mass_per_length, boom.tip_mass
    mass = rho * L + m_t
    first = rho * L**2 / 2 + m_t * L                 # int x dm
    second = rho * L**3 / 3 + m_t * L**2             # int x^2 dm
    M = np.zeros((6, 6))
    M[:3, :3] = mass * np.eye(3)
    # u_1 += x theta_2, u_2 -= x theta_1
    M[1, 5] = M[5, 1] = first
    M[2, 4] = M[4, 2] = -first
    M[4, 4] += second
    M[5, 5] += second
    M[3, 3] += boom.polar_inertia_per_length * L
    M[3:, 3:] += np.asarray(boom.tip_inertia)
    return M


@pytest.mark.parametrize("torsional_stiffness", [5.0, None])
def test_root_stiffness_tends_to_minus_omega_squared_rigid_mass(torsional_stiffness):
    boom = Boom(torsional_stiffness=torsional_stiffness)
    assert np.abs(root_dynamic_stiffness(0.0, boom)).max() < 1e-12
    omega = 1e-3
    # K_root = -omega^2 M_rigid + O(omega^4)
    assert relative_error(root_dynamic_stiffness(omega, boom) / -omega**2, rigid_mass_matrix(boom)) < 1e-5


def test_tip_follows_rigid_root_motion_at_zero_frequency():
    boom = Boom()
    L = boom.length
    names = tip_dof_names(boom)
    # root rotation theta_2 = 1: tip u_1 = L, theta_2 = 1; theta_1 = 1: tip u_2 = -L
    expected = {3: {"theta_e": 1.0}, 4: {"u_2": -L, "theta_1": 1.0}, 5: {"u_1": L, "theta_2": 1.0},
                1: {"u_1": 1.0}, 2: {"u_2": 1.0}, 0: {}}
    for dof, tip in expected.items():
        root = np.zeros(6)
        root[dof] = 1.0
        want = np.array([tip.get(name, 0.0) for name in names])
        assert np.allclose(tip_response(0.0, boom, root), want, rtol=0, atol=1e-13)


def test_root_stiffness_is_the_condensed_nodal_matrix():
    boom = Boom()
    omega = 3.7
    root = np.array([0.2, -0.5, 0.3, 0.7, -0.1, 0.4])
    q_tip = tip_response(omega, boom, root)
    q = np.concatenate([root, q_tip])
    forces = nodal_dynamic_stiffness(omega, boom) @ q
    assert np.abs(forces[6:]).max() < 1e-12 * np.abs(forces).max()     # the tip is free
    assert np.allclose(root_dynamic_stiffness(omega, boom) @ root, forces[:6], rtol=1e-12, atol=0)


# ---------------------------------------------------------------- shapes and energies

def mp_shape(omega, length, rho, ei, ends, x):
    """u, u', u'' at x of the exact member through the end values, in mpmath."""
    mp.mp.dps = int(60 + 0.87 * length * (rho * omega**2 / ei) ** 0.25)
    lam = (mp.mpf(rho) * mp.mpf(omega) ** 2 / mp.mpf(ei)) ** mp.mpf(0.25)

    def row(k, x):
        z = lam * x
        ch, sh, c, s = mp.cosh(z), mp.sinh(z), mp.cos(z), mp.sin(z)
        table = [[ch, sh, c, s], [sh, ch, -s, c], [ch, sh, -c, -s]]
        return [lam**k * value for value in table[k]]

    nodal = mp.matrix([row(0, 0), row(1, 0), row(0, length), row(1, length)])
    coefficients = mp.lu_solve(nodal, mp.matrix([mp.mpf(v) for v in ends]))
    return np.array([[float(sum(a * b for a, b in zip(row(k, mp.mpf(xi)), coefficients))) for k in range(3)]
                     for xi in x])


@pytest.mark.parametrize("beta", [0.0, 0.05, 1.0, 1.4990234375, 1.5009765625, 3.0, 30.0, 300.0])
def test_fields_match_mpmath_shape(beta):
    # L = 2, rho = EI_1 and a dyadic beta (either side of SERIES_LIMIT = 1.5):
    # omega = (beta / 2)^2 is exact, so the shapes measure the algorithm alone
    boom = Boom(mass_per_length=3.0, torsional_stiffness=None)
    ei_1 = boom.bending_stiffness[0]
    omega = (beta / 2.0) ** 2
    names = tip_dof_names(boom)
    q = np.array([0.1, 0.3, -0.2, 0.4, -0.6, 0.5, -0.7, 0.8, 0.35, -0.45])
    x = np.linspace(0.0, boom.length, 9)
    fields = boom_fields(omega, boom, q, x)
    tip = {name: 6 + i for i, name in enumerate(names)}
    for plane, (u0, s0, ul, sl), ei in ((0, (q[1], q[5], q[tip["u_1"]], q[tip["theta_2"]]), ei_1),
                                        (1, (q[2], -q[4], q[tip["u_2"]], -q[tip["theta_1"]]),
                                         boom.bending_stiffness[1])):
        if omega == 0:
            # the cubic Hermite interpolant
            t = x / boom.length
            L = boom.length
            want = ((2 * t**3 - 3 * t**2 + 1) * u0 + (t**3 - 2 * t**2 + t) * L * s0
                    + (-2 * t**3 + 3 * t**2) * ul + (t**3 - t**2) * L * sl)
            assert np.abs(fields.deflection[:, plane] - want).max() < 2e-15
            continue
        reference = mp_shape(omega, boom.length, boom.mass_per_length, ei, (u0, s0, ul, sl), x)
        # plane 2 (EI_2 != rho) forms a rounded beta, and every phase lambda x is
        # rounded: about beta * eps, the conditioning of the shape at large beta
        plane_beta = boom.length * (boom.mass_per_length * omega**2 / ei) ** 0.25
        tolerance = 5e-15 + 8 * plane_beta * np.finfo(float).eps
        for k, got in enumerate((fields.deflection[:, plane], fields.slope[:, plane], fields.curvature[:, plane])):
            assert np.abs(got - reference[:, k]).max() <= tolerance * np.abs(reference[:, k]).max()
        assert np.allclose(fields.bending_moment[:, plane], ei * fields.curvature[:, plane], rtol=1e-15)
    assert np.all(fields.twist == q[3]) and np.all(fields.torsional_moment == 0.0)
    assert np.all(fields.axial == q[0])


def test_twist_field_is_the_exact_torsion_shape():
    boom = Boom()
    gj, rho_ip, L = 5.0, 0.05, 2.0
    k = 2.6 / L                                         # kL = 2.6
    omega = k / math.sqrt(rho_ip / gj)
    q = np.zeros(11)
    q[3], q[8] = 0.3, -0.5                              # root and tip twist
    x = np.linspace(0.0, L, 5)
    fields = boom_fields(omega, boom, q, x)
    want = (0.3 * np.sin(k * (L - x)) - 0.5 * np.sin(k * x)) / np.sin(k * L)
    assert np.allclose(fields.twist, want, rtol=0, atol=1e-15)
    rate = k * (-0.3 * np.cos(k * (L - x)) - 0.5 * np.cos(k * x)) / np.sin(k * L)
    assert np.allclose(fields.torsional_moment, gj * rate, rtol=0, atol=1e-14)


def central_mass(boom, omega, q):
    """-d(q^T K q)/d(omega^2) by a Richardson-extrapolated central difference."""
    def quadratic(w2):
        return q @ nodal_dynamic_stiffness(math.sqrt(w2), boom) @ q

    w2 = omega**2
    phase = boom.length * (boom.mass_per_length * w2 / min(boom.bending_stiffness)) ** 0.25
    if boom.torsional_stiffness is not None:
        phase = max(phase, omega * boom.length * math.sqrt(boom.polar_inertia_per_length / boom.torsional_stiffness))
    # K varies on a phase (beta or kL) change of ~1: keep the step's phase change near 1e-3
    step = 4e-3 * w2 / max(phase, 1.0)

    def difference(h):
        return -(quadratic(w2 + h) - quadratic(w2 - h)) / (2 * h)

    return (4 * difference(step / 2) - difference(step)) / 3


@pytest.mark.parametrize("torsional_stiffness", [5.0, None])
@pytest.mark.parametrize("omega", [0.4, 1.6, 3.0, 25.0, 400.0, 6000.0])
def test_mass_product_is_minus_the_frequency_derivative(omega, torsional_stiffness):
    boom = Boom(torsional_stiffness=torsional_stiffness)
    q = np.random.default_rng(7).standard_normal(6 + len(tip_dof_names(boom)))
    mass = boom_mass_product(omega, q, omega, q, boom)
    assert mass > 0
    assert math.isclose(mass, central_mass(boom, omega, q), rel_tol=1e-8)


@pytest.mark.parametrize("torsional_stiffness", [5.0, None])
@pytest.mark.parametrize("omega", [0.0, 0.4, 1.6, 3.0, 25.0, 400.0, 6000.0])
def test_quadratic_form_is_strain_minus_kinetic(omega, torsional_stiffness):
    boom = Boom(torsional_stiffness=torsional_stiffness)
    q = np.random.default_rng(11).standard_normal(6 + len(tip_dof_names(boom)))
    strain = boom_stiffness_product(omega, q, omega, q, boom)
    mass = boom_mass_product(omega, q, omega, q, boom)
    quadratic = q @ nodal_dynamic_stiffness(omega, boom) @ q
    assert abs(quadratic - (strain - omega**2 * mass)) < 1e-13 * (abs(strain) + omega**2 * mass)


def test_products_are_symmetric_bilinear_forms():
    boom = Boom()
    rng = np.random.default_rng(3)
    qa, qb = rng.standard_normal(11), rng.standard_normal(11)
    for product in (boom_mass_product, boom_stiffness_product):
        ab = product(2.0, qa, 9.0, qb, boom)
        assert math.isclose(ab, product(9.0, qb, 2.0, qa, boom), rel_tol=1e-14)
        assert math.isclose(product(2.0, 2 * qa, 9.0, qb, boom), 2 * ab, rel_tol=1e-14)


def test_modes_of_the_clamped_boom_are_orthogonal():
    # two natural modes of the clamped-root boom (root fixed, tip from the null
    # vector of K_tt at the root of the count) are orthogonal in mass and stiffness
    boom = Boom()
    count = lambda w: clamped_root_count(w, boom)                           # noqa: E731
    modes = []
    for n in (1, 2):
        omega = nth_root(count, n, 0.0, 30.0)
        k_tt = nodal_dynamic_stiffness(omega, boom)[6:, 6:]
        _, vectors = np.linalg.eigh(k_tt)
        eigenvalues = np.linalg.eigvalsh(k_tt)
        vector = vectors[:, np.argmin(np.abs(eigenvalues))]
        modes.append((omega, np.concatenate([np.zeros(6), vector])))
    (wa, qa), (wb, qb) = modes
    scale = math.sqrt(boom_mass_product(wa, qa, wa, qa, boom) * boom_mass_product(wb, qb, wb, qb, boom))
    assert abs(boom_mass_product(wa, qa, wb, qb, boom)) < 1e-9 * scale
    stiffness_scale = math.sqrt(boom_stiffness_product(wa, qa, wa, qa, boom)
                                * boom_stiffness_product(wb, qb, wb, qb, boom))
    assert abs(boom_stiffness_product(wa, qa, wb, qb, boom)) < 1e-9 * stiffness_scale
    # Rayleigh quotient of a mode is its frequency squared
    assert math.isclose(boom_stiffness_product(wa, qa, wa, qa, boom) / boom_mass_product(wa, qa, wa, qa, boom),
                        wa**2, rel_tol=1e-9)


# ---------------------------------------------------------------- the assembly, vectorized over omega

# both sides of SERIES_LIMIT for both planes, near member poles, and far up
VECTOR_OMEGAS = np.concatenate([[0.0, 1e-9, 0.3], np.geomspace(0.5, 3.0e4, 61), [28.0, 28.01]])


@pytest.mark.parametrize("torsional_stiffness", [5.0, None])
def test_vectorized_nodal_equals_scalar_and_the_member_sum(torsional_stiffness):
    boom = Boom(torsional_stiffness=torsional_stiffness)
    assembly = boom_assembly(boom)
    stacked = nodal_dynamic_stiffness(VECTOR_OMEGAS, assembly)
    size = 6 + len(tip_dof_names(boom))
    assert stacked.shape == (VECTOR_OMEGAS.size, size, size)
    assert np.array_equal(stacked, np.swapaxes(stacked, -1, -2))
    for omega, k in zip(VECTOR_OMEGAS, stacked):
        # the same bits alone or in an array, from the boom or its assembly
        assert np.array_equal(k, nodal_dynamic_stiffness(omega, assembly))
        assert np.array_equal(k, nodal_dynamic_stiffness(float(omega), boom))
    # K = -omega^2 mass + sum G^T k G with the public member matrices
    members = sum(m.gather.T @ m.matrix(VECTOR_OMEGAS) @ m.gather for m in assembly.members)
    expected = -VECTOR_OMEGAS[:, None, None] ** 2 * assembly.mass + members
    scale = np.abs(expected).max(axis=(1, 2))
    assert np.all(np.abs(stacked - expected).max(axis=(1, 2)) <= 4e-16 * scale)
    # and each member matrix is the public bending / torsion function's
    for m in assembly.members:
        function = bending_dynamic_stiffness if m.kind == "bending" else torsion_dynamic_stiffness
        args = ((m.length, m.inertia_per_length, m.stiffness) if m.kind == "bending"
                else (m.length, m.stiffness, m.inertia_per_length))
        assert np.array_equal(m.matrix(VECTOR_OMEGAS), function(VECTOR_OMEGAS, *args))


@pytest.mark.parametrize("torsional_stiffness", [5.0, None])
def test_assembly_parts_by_hand(torsional_stiffness):
    boom = Boom(torsional_stiffness=torsional_stiffness)
    assembly = boom_assembly(boom)
    names = tip_dof_names(boom)
    assert assembly.tip_dof_names == names
    tip = {name: 6 + i for i, name in enumerate(names)}
    L, rho, m_t, J = boom.length, boom.mass_per_length, boom.tip_mass, boom.tip_inertia
    mass = np.zeros((6 + len(names),) * 2)
    mass[0, 0] = rho * L + m_t                          # axial: boom and tip move with the root's u_e
    mass[tip["u_1"], tip["u_1"]] = mass[tip["u_2"], tip["u_2"]] = m_t
    twist = tip.get("theta_e", 3)
    rotations = [twist, tip["theta_1"], tip["theta_2"]]
    mass[np.ix_(rotations, rotations)] += J
    if torsional_stiffness is None:
        mass[3, 3] += boom.polar_inertia_per_length * L  # the rigid twist
    assert np.allclose(assembly.mass, mass, rtol=1e-15, atol=0)
    kinds = [m.kind for m in assembly.members]
    assert kinds == ["bending", "bending"] + ([] if torsional_stiffness is None else ["torsion"])
    # gathers: plane 1 (u_1, theta_2), plane 2 (u_2, -theta_1), torsion (theta_e)
    plane_1, plane_2 = assembly.members[:2]
    assert [(m.length, m.inertia_per_length, m.stiffness) for m in (plane_1, plane_2)] == [(L, rho, 3.0), (L, rho, 7.0)]
    expected_1 = np.zeros((4, mass.shape[0]))
    expected_1[[0, 1, 2, 3], [1, 5, tip["u_1"], tip["theta_2"]]] = 1.0
    expected_2 = np.zeros((4, mass.shape[0]))
    expected_2[[0, 1, 2, 3], [2, 4, tip["u_2"], tip["theta_1"]]] = [1.0, -1.0, 1.0, -1.0]
    assert np.array_equal(plane_1.gather, expected_1) and np.array_equal(plane_2.gather, expected_2)
    if torsional_stiffness is not None:
        torsion = assembly.members[2]
        assert (torsion.length, torsion.inertia_per_length, torsion.stiffness) == (L, 0.05, 5.0)
        assert np.flatnonzero(torsion.gather[0]).tolist() == [3] and torsion.gather[1, tip["theta_e"]] == 1.0
    # static K is the textbook Hermite stiffness in each plane (Przemieniecki Eq. 5.116)
    k0 = nodal_dynamic_stiffness(0.0, assembly)
    hermite = np.array([[12, 6 * L, -12, 6 * L], [6 * L, 4 * L**2, -6 * L, 2 * L**2],
                        [-12, -6 * L, 12, -6 * L], [6 * L, 2 * L**2, -6 * L, 4 * L**2]]) / L**3
    assert relative_error(plane_2.gather @ k0 @ plane_2.gather.T, 7.0 * hermite) < 1e-15


def test_assembly_is_frozen_and_passes_through():
    assembly = boom_assembly(Boom())
    assert isinstance(assembly, BoomAssembly) and boom_assembly(assembly) is assembly
    with pytest.raises(FrozenInstanceError):
        assembly.length = 3.0
    with pytest.raises(ValueError):
        assembly.mass[0, 0] = 1.0                       # read-only
    with pytest.raises(ValueError):
        assembly.members[0].gather[0, 0] = 1.0
    # an assembly reads as its boom
    assert tip_dof_names(assembly) == tip_dof_names(Boom())


@pytest.mark.parametrize("torsional_stiffness", [5.0, None])
def test_vectorized_counts_equal_the_scalar_ones(torsional_stiffness):
    boom = Boom(torsional_stiffness=torsional_stiffness)
    assembly = boom_assembly(boom)
    omegas = np.linspace(0.0, 400.0, 801)
    members = member_clamped_count(omegas, assembly)
    assert members.shape == omegas.shape and members.dtype.kind == "i"
    by_member = [sum(bending_clamped_count(w, boom.length, boom.mass_per_length, ei) for ei in boom.bending_stiffness)
                 + (0 if torsional_stiffness is None else
                    torsion_clamped_count(w, boom.length, torsional_stiffness, boom.polar_inertia_per_length))
                 for w in omegas]
    assert members.tolist() == by_member
    assert members[-1] > 10                             # the range holds many member poles
    assert isinstance(member_clamped_count(omegas[-1], boom), int)
    assert member_clamped_count(omegas[-1], boom) == by_member[-1]
    counts = clamped_root_count(omegas, assembly)
    assert counts.tolist() == [clamped_root_count(float(w), boom) for w in omegas]
    assert np.all(np.diff(counts) >= 0)


def test_condensed_functions_take_arrays_and_assemblies():
    boom = Boom()
    assembly = boom_assembly(boom)
    omegas = np.array([0.5, 3.7, 40.0])
    root = np.array([0.2, -0.5, 0.3, 0.7, -0.1, 0.4])
    stacked = root_dynamic_stiffness(omegas, assembly)
    tips = tip_response(omegas, assembly, root)
    assert stacked.shape == (3, 6, 6) and tips.shape == (3, 5)
    for omega, k, q_tip in zip(omegas, stacked, tips):
        assert np.allclose(k, root_dynamic_stiffness(omega, boom), rtol=1e-13, atol=0)
        assert np.allclose(q_tip, tip_response(omega, boom, root), rtol=1e-13, atol=0)
    q = np.random.default_rng(5).standard_normal(11)
    x = np.linspace(0.0, boom.length, 5)
    assert np.array_equal(boom_fields(3.7, assembly, q, x).deflection, boom_fields(3.7, boom, q, x).deflection)
    assert boom_mass_product(3.7, q, 9.0, q, assembly) == boom_mass_product(3.7, q, 9.0, q, boom)
    assert boom_stiffness_product(3.7, q, 9.0, q, assembly) == boom_stiffness_product(3.7, q, 9.0, q, boom)


def test_vectorized_bad_frequency_names_omega():
    assembly = boom_assembly(Boom())
    for omegas in ([1.0, -1.0], [1.0, float("nan")], [float("inf")]):
        with pytest.raises(ValueError, match="omega must be finite and >= 0"):
            nodal_dynamic_stiffness(omegas, assembly)
        with pytest.raises(ValueError, match="omega must be finite and >= 0"):
            member_clamped_count(omegas, assembly)
    assert nodal_dynamic_stiffness(np.zeros(0), assembly).shape == (0, 11, 11)


# ---------------------------------------------------------------- the exact mass matrix -dK/d(omega^2)

def mp_bending_of_square(w2, length, rho, ei):
    """K = F A^-1 of EI u'''' = rho w2 u as an mpmath matrix at the caller's precision (w2 = omega^2 > 0)."""
    lam = (mp.mpf(rho) * w2 / mp.mpf(ei)) ** mp.mpf(0.25)
    L = mp.mpf(length)

    def derivative(k, x):
        z = lam * x
        ch, sh, c, s = mp.cosh(z), mp.sinh(z), mp.cos(z), mp.sin(z)
        table = [[ch, sh, c, s], [sh, ch, -s, c], [ch, sh, -c, -s], [sh, ch, s, -c]]
        return [lam**k * value for value in table[k]]

    nodal = mp.matrix([derivative(0, 0), derivative(1, 0), derivative(0, L), derivative(1, L)])
    forces = mp.matrix([derivative(3, 0), [-v for v in derivative(2, 0)],
                        [-v for v in derivative(3, L)], derivative(2, L)]) * mp.mpf(ei)
    return forces * mp.inverse(nodal)


def mp_torsion_of_square(w2, length, gj, rho_ip):
    """GJ k / sin kL [[cos kL, -1], [-1, cos kL]], k^2 = rho_Ip w2 / GJ, as an mpmath matrix."""
    k = mp.sqrt(mp.mpf(rho_ip) * w2 / mp.mpf(gj))
    kl = k * mp.mpf(length)
    scale = mp.mpf(gj) * k / mp.sin(kl)
    return mp.matrix([[scale * mp.cos(kl), -scale], [-scale, scale * mp.cos(kl)]])


def mp_mass(matrix_of_square, omega, digits, *parameters):
    """-dK/d(omega^2) by a central difference of step 1e-30 omega^2 at `digits` + 70 digits (error ~1e-60)."""
    with mp.workdps(digits + 70):
        w2 = mp.mpf(omega) ** 2
        h = w2 * mp.mpf(10) ** -30
        difference = (matrix_of_square(w2 + h, *parameters) - matrix_of_square(w2 - h, *parameters)) / (2 * h)
        n = difference.rows
        return np.array([[-float(difference[i, j]) for j in range(n)] for i in range(n)])


def consistent_bending_mass(length, rho):
    L = length
    return rho * L / 420 * np.array([[156, 22 * L, 54, -13 * L], [22 * L, 4 * L**2, 13 * L, -3 * L**2],
                                     [54, 13 * L, 156, -22 * L], [-13 * L, -3 * L**2, -22 * L, 4 * L**2]])


@pytest.mark.parametrize("beta", [1e-4, 1e-2, 0.5, 1.0, 1.4, SERIES_LIMIT * (1 - 1e-9), SERIES_LIMIT,
                                  SERIES_LIMIT * (1 + 1e-9), 1.7, 3.0, 7.0, 50.0, 123.375, 300.0, 1000.0])
def test_bending_mass_matches_mpmath_derivative(beta):
    # L = 2 and rho = EI with a dyadic beta: omega = (beta / 2)^2 and the beta formed from it are exact
    member = boom_assembly(replace(BARE, length=2.0, mass_per_length=3.1, bending_stiffness=(3.1, 9.0))).members[0]
    omega = (beta / 2.0) ** 2
    digits = int(40 + 0.87 * beta + 6 * max(0.0, -math.log10(beta)))
    reference = mp_mass(mp_bending_of_square, omega, digits, 2.0, 3.1, 3.1)
    got = member.mass_matrix(omega)
    assert relative_error(got, reference) < 2e-15
    assert np.array_equal(got, got.T)


@pytest.mark.parametrize("beta", [0.3, 1.2, 2.0, 40.0, 300.0])
def test_bending_mass_general_parameters(beta):
    # a rounded beta (a few ulp, delta beta ~ beta eps) moves the matrix by its
    # conditioning: K's beta * eps, and M ~ 1 / (sech - cos)^2 adds 2 |tan beta|
    # per unit delta beta (cos beta = -0.022 at beta = 300)
    member = boom_assembly(replace(BARE, length=LENGTH, mass_per_length=RHO, bending_stiffness=(EI, 1.0))).members[0]
    omega = omega_of(beta)
    digits = int(40 + 0.87 * beta + 6 * max(0.0, -math.log10(beta)))
    reference = mp_mass(mp_bending_of_square, omega, digits, LENGTH, RHO, EI)
    conditioning = 8 * beta * np.finfo(float).eps * (1 + 2 * abs(math.tan(beta)))
    assert relative_error(member.mass_matrix(omega), reference) < 2e-15 + conditioning


@pytest.mark.parametrize("kl", [1e-6, 0.3, 0.5 * (1 - 1e-9), 0.5, 0.7, 3.0, 3.2, 40.0, 1.0e3])
def test_torsion_mass_matches_mpmath_derivative(kl):
    # L = 1 and rho_Ip = GJ: kL = omega exactly
    torsion = boom_assembly(Boom(length=1.0, torsional_stiffness=2.3, polar_inertia_per_length=2.3)).members[2]
    assert torsion.kind == "torsion"
    reference = mp_mass(mp_torsion_of_square, kl, 40, 1.0, 2.3, 2.3)
    assert relative_error(torsion.mass_matrix(kl), reference) < 2e-15


def test_mass_at_zero_frequency_is_the_consistent_mass():
    boom = Boom()
    assembly = boom_assembly(boom)
    m0 = nodal_mass_matrix(0.0, assembly)
    L = boom.length
    # Przemieniecki Eq. 11.30 in each plane, and rho_Ip L / 6 [[2, 1], [1, 2]] for the twist
    for plane in assembly.members[:2]:
        assert relative_error(plane.gather @ m0 @ plane.gather.T - plane.gather @ assembly.mass @ plane.gather.T,
                              consistent_bending_mass(L, boom.mass_per_length)) < 1e-15
    torsion = assembly.members[2]
    twist = torsion.gather @ (m0 - assembly.mass) @ torsion.gather.T
    assert relative_error(twist, boom.polar_inertia_per_length * L / 6 * np.array([[2.0, 1.0], [1.0, 2.0]])) < 1e-15
    # the whole matrix: the members' consistent masses plus the constant inertia
    expected = assembly.mass + sum(m.gather.T @ m.mass_matrix(0.0) @ m.gather for m in assembly.members)
    assert relative_error(m0, expected) <= 1e-16
    # a rigid translation along a1 of root and tip: rho L + m_t (the Hermite cubic's shape is rigid)
    q = np.zeros(11)
    q[[1, 6]] = 1.0
    assert math.isclose(q @ m0 @ q, boom.mass_per_length * L + boom.tip_mass, rel_tol=1e-15)
    # a massless boom has only its tip body at any frequency
    massless = replace(boom, mass_per_length=0.0, polar_inertia_per_length=0.0)
    assert np.array_equal(nodal_mass_matrix(37.0, massless), boom_assembly(massless).mass)


# plane 1 (EI_1 = 3, rho = 0.8, L = 2): beta = L (rho / EI)^(1/4) sqrt(omega); plane 2 and torsion on other scales
MASS_BETAS = [1e-4, 0.05, 0.9, 1.49, 1.51, 2.5, 6.0, 20.0, 90.0, 300.0]


@pytest.mark.parametrize("torsional_stiffness", [5.0, None])
def test_mass_quadratic_form_is_the_kinetic_energy_of_the_exact_shape(torsional_stiffness):
    # Wittrick-Williams / Rayleigh: q^T (-dK/d omega^2) q = mass of the exact dynamic shape (by quadrature)
    boom = Boom(torsional_stiffness=torsional_stiffness)
    assembly = boom_assembly(boom)
    scale = boom.length * (boom.mass_per_length / boom.bending_stiffness[0]) ** 0.25
    omegas = (np.array(MASS_BETAS) / scale) ** 2
    twist = omegas * boom.length * math.sqrt(boom.polar_inertia_per_length / 5.0)
    assert twist.min() < 0.5 < twist.max()                   # both torsion branches
    rng = np.random.default_rng(17)
    masses = nodal_mass_matrix(omegas, assembly)
    for omega, m in zip(omegas, masses):
        for _ in range(2):
            q = rng.standard_normal(assembly.size)
            quadrature = boom_mass_product(omega, q, omega, q, assembly)
            assert quadrature > 0
            assert math.isclose(q @ m @ q, quadrature, rel_tol=1e-12)
        # and the bilinear form between two nodal vectors at one frequency
        qa, qb = rng.standard_normal((2, assembly.size))
        scale_ab = math.sqrt(boom_mass_product(omega, qa, omega, qa, assembly)
                             * boom_mass_product(omega, qb, omega, qb, assembly))
        assert abs(qa @ m @ qb - boom_mass_product(omega, qa, omega, qb, assembly)) < 1e-12 * scale_ab


@pytest.mark.parametrize("torsional_stiffness", [5.0, None])
def test_vectorized_mass_equals_scalar_and_the_member_sum(torsional_stiffness):
    boom = Boom(torsional_stiffness=torsional_stiffness)
    assembly = boom_assembly(boom)
    omegas = VECTOR_OMEGAS
    stacked = nodal_mass_matrix(omegas, assembly)
    assert stacked.shape == (omegas.size, assembly.size, assembly.size)
    assert np.array_equal(stacked, np.swapaxes(stacked, -1, -2))
    for omega, m in zip(omegas, stacked):
        assert np.array_equal(m, nodal_mass_matrix(omega, assembly))
        assert np.array_equal(m, nodal_mass_matrix(float(omega), boom))
    members = sum(m.gather.T @ m.mass_matrix(omegas) @ m.gather for m in assembly.members)
    expected = assembly.mass + members
    scale = np.abs(expected).max(axis=(1, 2))
    assert np.all(np.abs(stacked - expected).max(axis=(1, 2)) <= 4e-16 * scale)
    # all frequencies on one side of each limit take the fast paths; the same bits
    for part in (omegas[omegas < 0.2], omegas[omegas > 40.0]):
        assert np.array_equal(nodal_mass_matrix(part, assembly), nodal_mass_matrix(list(part), boom))
        assert np.array_equal(nodal_mass_matrix(part, assembly), stacked[np.isin(omegas, part)])


def test_mass_at_a_member_pole_is_not_finite_and_bad_omega_is_refused():
    # torsion pole kL = pi (L = 1, rho_Ip = GJ: kL = omega)
    boom = Boom(length=1.0, torsional_stiffness=2.3, polar_inertia_per_length=2.3)
    near = nodal_mass_matrix(math.pi * (1 - 1e-12), boom)
    assert np.abs(near).max() > 1e10
    assert nodal_mass_matrix(np.zeros(0), boom).shape == (0, 11, 11)
    for omegas in (-1.0, [1.0, float("nan")]):
        with pytest.raises(ValueError, match="omega must be finite and >= 0"):
            nodal_mass_matrix(omegas, boom)


# ---------------------------------------------------------------- interface

def test_docstring_examples():
    result = doctest.testmod(boom_stiffness, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0


def test_bad_input_names_the_quantity():
    with pytest.raises(ValueError, match="omega"):
        bending_dynamic_stiffness(-1.0, 1.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="bending_stiffness"):
        bending_dynamic_stiffness(1.0, 1.0, 1.0, 0.0)
    with pytest.raises(ValueError, match="length"):
        torsion_dynamic_stiffness(1.0, -2.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="boom.tip_inertia"):
        nodal_dynamic_stiffness(1.0, Boom(tip_inertia=np.eye(2)))
    with pytest.raises(ValueError, match="boom.mass_per_length"):
        clamped_root_count(1.0, Boom(mass_per_length=float("nan")))
    with pytest.raises(ValueError, match="nodal_dofs"):
        boom_fields(1.0, Boom(), np.zeros(10), [0.0])
    with pytest.raises(ValueError, match="x must be"):
        boom_fields(1.0, Boom(), np.zeros(11), [2.5])


def test_bad_boom_attribute_names_the_boom():
    @dataclass(frozen=True)
    class NamedBoom(Boom):
        name: str = "antenna"

    with pytest.raises(ValueError, match="tip_mass of boom 'antenna'"):
        root_dynamic_stiffness(1.0, NamedBoom(tip_mass=-1.0))
    with pytest.raises(ValueError, match="torsional_stiffness of boom 'antenna'"):
        root_dynamic_stiffness(1.0, NamedBoom(torsional_stiffness=0.0))


# ---------------------------------------------------------------- the entries' rates, a member's count

@pytest.mark.parametrize("beta", [2.0**-10, 0.5, 1.5, 3.0, 7.0, 50.0])
def test_bending_entry_rates_are_the_mpmath_derivative_of_the_entries(beta):
    """d/d(beta^4) of the six entries: with L = rho = EI = 1, beta^4 = omega^2 (exact for these dyadic
    beta), so the rates are dK/d(omega^2), the mpmath member matrix differentiated at 40+ digits."""
    digits = int(40 + 0.87 * beta + 6 * max(0.0, -math.log10(beta)))
    rate = -mp_mass(mp_bending_of_square, beta**2, digits, 1.0, 1.0, 1.0)
    expected = np.array([rate[0, 0], rate[0, 1], rate[0, 2], rate[0, 3], rate[1, 1], rate[1, 3]])
    got = boom_stiffness.bending_entry_rates(np.array([beta, beta]))
    assert got.shape == (2, 6) and np.array_equal(got[0], got[1])
    assert relative_error(got[0], expected) < 4e-15
    assert boom_stiffness.bending_entry_rates(np.full((2, 3), beta)).shape == (2, 3, 6)


@pytest.mark.parametrize("theta", [1e-4, 0.5, 1.0, 3.0, 10.0, 100.0])
def test_torsion_entry_rates_are_the_mpmath_derivative_of_the_entries(theta):
    """d/d(theta^2) of (theta cot theta, theta / sin theta), by mpmath at 50 digits."""
    with mp.workdps(50):
        t2 = mp.mpf(theta) ** 2
        expected = [float(mp.diff(lambda t: mp.sqrt(t) * mp.cot(mp.sqrt(t)), t2)),
                    float(mp.diff(lambda t: mp.sqrt(t) / mp.sin(mp.sqrt(t)), t2))]
    got = boom_stiffness.torsion_entry_rates(np.array([theta]))[0]
    assert relative_error(got, np.array(expected)) < 4e-15


def test_member_clamped_count_is_the_textbook_count():
    """Member.clamped_count: a bending member's clamped-clamped frequencies (cos b cosh b = 1:
    b = 4.730, 7.853, 10.996, ..., by brentq) and a torsion member's fixed-fixed ones (kL = n pi)
    strictly below omega, for scalars and arrays."""
    from scipy.optimize import brentq
    roots = [brentq(lambda b: math.cos(b) * math.cosh(b) - 1, (k + 0.5) * math.pi - 0.4, (k + 0.5) * math.pi + 0.4)
             for k in range(1, 14)]
    boom = Boom(length=2.0, mass_per_length=0.8, bending_stiffness=(3.0, 7.0), torsional_stiffness=5.0,
                polar_inertia_per_length=0.05)
    bending, _, torsion = boom_assembly(boom).members
    assert (bending.kind, torsion.kind) == ("bending", "torsion")
    # beta = L (rho omega^2 / EI)^(1/4), the first plane's EI = 3; theta = omega L sqrt(rho_Ip / GJ)
    omega = np.array([0.1, 5.0, 20.0, 60.0, 150.0, 400.0])
    beta = boom.length * (boom.mass_per_length * omega**2 / 3.0) ** 0.25
    np.testing.assert_array_equal(bending.clamped_count(omega), np.searchsorted(roots, beta))
    theta = omega * boom.length * math.sqrt(boom.polar_inertia_per_length / boom.torsional_stiffness)
    np.testing.assert_array_equal(torsion.clamped_count(omega), np.floor(theta / math.pi).astype(int))
    assert int(bending.clamped_count(60.0)) == int(np.searchsorted(roots, beta[3]))
