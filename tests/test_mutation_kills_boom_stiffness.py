"""Boom stiffness: tests written against the mutants of statespace/boom_stiffness.py that mutation
testing left alive (docs/mutation.md).

Each test names its independent reference: the series of the Krylov-Duncan and
trigonometric-hyperbolic products summed term by term in exact rational
arithmetic (and their closed forms in mpmath); the member matrices of the
ODE solved in mpmath (the helpers of tests/test_boom_stiffness.py); the static
Hermite stiffness and consistent mass matrices (Przemieniecki Eqs. 5.116,
11.30); the kinetic energy of the exact torsion shape integrated by hand; the
documented rules of the input checks (np.allclose for the symmetry of the tip
inertia, `positive_number`'s messages).
"""

import math
from dataclasses import dataclass, replace
from fractions import Fraction

import mpmath as mp
import numpy as np
import pytest

from statespace import boom_stiffness as bs
from statespace.boom_stiffness import (
    bending_clamped_count, bending_dynamic_stiffness, boom_assembly, boom_fields, boom_mass_product,
    boom_stiffness_product, nodal_dynamic_stiffness, tip_dof_names, tip_response, torsion_dynamic_stiffness)
from test_boom_stiffness import BARE, Boom, mp_bending, mp_bending_of_square, mp_mass, relative_error

EPS = np.finfo(float).eps


# ---------------------------------------------------------------- the series tables

def exact_series(offset, factor, alternating, terms=8):
    """factor (-4)^k / (4k + offset)! (or 1 / (4k + offset)!) as exact fractions, k = 0 .. terms - 1."""
    return [Fraction(factor * (-4) ** k if alternating else 1, math.factorial(4 * k + offset)) for k in range(terms)]


SERIES = {
    # name: (offset, factor, alternating, closed form of z as an mpmath function)
    "_SUM_CS": (1, 2, True, lambda z: (mp.cos(z) * mp.sinh(z) + mp.sin(z) * mp.cosh(z)) / z),
    "_PRODUCT_SS": (2, 2, True, lambda z: mp.sin(z) * mp.sinh(z) / z**2),
    "_DIFFERENCE_CS": (3, 4, True, lambda z: (mp.sin(z) * mp.cosh(z) - mp.cos(z) * mp.sinh(z)) / z**3),
    "_DENOMINATOR": (4, 4, True, lambda z: (1 - mp.cos(z) * mp.cosh(z)) / z**4),
}
# Krylov-Duncan S, T/z, U/z^2, V/z^3: (cosh z + cos z) / 2, (sinh z + sin z) / (2 z), ...
KRYLOV = [lambda z: (mp.cosh(z) + mp.cos(z)) / 2, lambda z: (mp.sinh(z) + mp.sin(z)) / (2 * z),
          lambda z: (mp.cosh(z) - mp.cos(z)) / (2 * z**2), lambda z: (mp.sinh(z) - mp.sin(z)) / (2 * z**3)]


def test_series_coefficients_are_the_factorial_series_of_the_closed_forms():
    """`_series_coefficients`, called here (it otherwise runs only at import): each coefficient is the
    correctly rounded float of factor (-4)^k / (4k + m)! (or 1 / (4k + m)!) computed in exact
    fractions; the module's tables are those; and the eight-term series at z = 1.2 (w = z^4) is
    each product's closed form evaluated in 40-digit mpmath (the neglected term is below 1e-30)."""
    z = 1.2
    w = Fraction(z) ** 4
    with mp.workdps(40):
        for m in range(4):
            got = bs._series_coefficients(m, 1, alternating=False)
            exact = exact_series(m, 1, False)
            assert isinstance(got, np.ndarray) and got.shape == (8,)
            assert got.tolist() == [float(c) for c in exact]
            np.testing.assert_array_equal(bs._KRYLOV[m], got)
            np.testing.assert_array_equal(bs._KRYLOV_TABLE[:, m], got)
            total = sum(c * w**k for k, c in enumerate(exact))
            assert math.isclose(float(total), float(KRYLOV[m](mp.mpf(z))), rel_tol=1e-15)
        for name, (offset, factor, alternating, closed) in SERIES.items():
            got = bs._series_coefficients(offset, factor, alternating=alternating)
            exact = exact_series(offset, factor, alternating)
            assert got.tolist() == [float(c) for c in exact], name
            np.testing.assert_array_equal(getattr(bs, name), got)
            total = sum(c * w**k for k, c in enumerate(exact))
            assert math.isclose(float(total), float(closed(mp.mpf(z))), rel_tol=1e-15), name


# ---------------------------------------------------------------- the input checks

def test_a_scalar_infinite_frequency_is_refused():
    """omega must be finite (the documented range [0, inf)): a scalar inf, as the arrays are."""
    for call in (lambda: bending_dynamic_stiffness(math.inf, 1.0, 1.0, 1.0),
                 lambda: torsion_dynamic_stiffness(math.inf, 1.0, 1.0, 1.0),
                 lambda: bending_clamped_count(math.inf, 1.0, 1.0, 1.0),
                 lambda: nodal_dynamic_stiffness(math.inf, Boom())):
        with pytest.raises(ValueError, match="^omega must be finite and >= 0"):
            call()


@pytest.mark.parametrize("function, arguments, name", [
    (bending_dynamic_stiffness, (-1.0, 1.0, 1.0), "length"),
    (bending_dynamic_stiffness, (1.0, -1.0, 1.0), "mass_per_length"),
    (bending_dynamic_stiffness, (1.0, 1.0, -1.0), "bending_stiffness"),
    (bending_clamped_count, (1.0, -1.0, 1.0), "mass_per_length"),
    (torsion_dynamic_stiffness, (-1.0, 1.0, 1.0), "length"),
    (torsion_dynamic_stiffness, (1.0, -1.0, 1.0), "torsional_stiffness"),
    (torsion_dynamic_stiffness, (1.0, 1.0, -1.0), "polar_inertia_per_length"),
])
def test_member_parameter_messages_name_the_parameter(function, arguments, name):
    """The message of `positive_number` (validation.py) starts with the parameter's own name."""
    with pytest.raises(ValueError, match=rf"^{name} = -1\.0 is out of range"):
        function(1.0, *arguments)


def test_boom_messages_name_the_attribute():
    """The boom's messages start with boom.<attribute> (as documented in `boom_assembly`)."""
    pair = r"^boom\.bending_stiffness must be a pair \(EI_1, EI_2\), got \(1\.0, 2\.0, 3\.0\)"
    with pytest.raises(ValueError, match=pair):
        boom_assembly(Boom(bending_stiffness=(1.0, 2.0, 3.0)))
    with pytest.raises(ValueError, match=r"^boom\.bending_stiffness\[1\] = -1\.0 is out of range"):
        boom_assembly(Boom(bending_stiffness=(3.0, -1.0)))
    with pytest.raises(ValueError, match=r"^boom\.tip_inertia must be symmetric"):
        boom_assembly(Boom(tip_inertia=np.array([[1.0, 0.1, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])))


@pytest.mark.parametrize("value, shown", [((True, 2.0), "True"), (("3", "7"), "'3'"), ((1 + 1j, 2.0), r"\(1\+1j\)"),
                                           ((None, 2.0), "None")])
def test_a_bending_stiffness_that_is_not_a_real_number_is_refused(value, shown):
    """Each EI is checked as given, like every other quantity: a bool, a string, a complex number or None
    is refused by name (they were read through float() first, so True became 1.0 and "3" became 3.0)."""
    with pytest.raises(ValueError, match=rf"^boom\.bending_stiffness\[0\] must be a real number in \(0, inf\), got {shown}"):
        boom_assembly(Boom(bending_stiffness=value))


def test_call_messages_name_the_argument():
    """Each shape error names the argument that is wrong."""
    boom = Boom()
    q = np.zeros(11)
    with pytest.raises(ValueError, match=r"^omega must be a scalar frequency in rad/s, got shape \(2,\)"):
        boom_fields([1.0, 2.0], boom, q, [0.0])
    with pytest.raises(ValueError, match=r"^root_dofs must have shape \(6,\), got \(5,\)"):
        tip_response(1.0, boom, np.zeros(5))
    with pytest.raises(ValueError, match=r"^nodal_dofs must have shape \(11,\)"):
        boom_fields(1.0, boom, np.zeros(10), [0.0])
    for product in (boom_mass_product, boom_stiffness_product):
        with pytest.raises(ValueError, match=r"^nodal_a must have shape \(11,\)"):
            product(1.0, np.zeros(10), 1.0, q, boom)
        with pytest.raises(ValueError, match=r"^nodal_b must have shape \(11,\)"):
            product(1.0, q, 1.0, np.zeros(12), boom)


def test_tip_inertia_symmetry_is_the_documented_allclose():
    """The symmetry check is np.allclose(J, J.T, rtol=1e-12, atol=1e-14 max|J|) (its comment): a small
    tip inertia (max 0.01) refused with a 1e-13 asymmetry, accepted with 5e-16, as np.allclose says."""
    base = np.array([[0.01, 0.001, 0.0], [0.001, 0.008, 0.0005], [0.0, 0.0005, 0.009]])
    for delta in (1e-13, 3e-15, 5e-16, 0.0):
        tip_inertia = base.copy()
        tip_inertia[0, 1] += delta
        accepted = np.allclose(tip_inertia, tip_inertia.T, rtol=1e-12, atol=1e-14 * np.abs(tip_inertia).max())
        assert accepted == (delta < 1e-15)
        if accepted:
            assembly = boom_assembly(Boom(tip_inertia=tip_inertia))
            np.testing.assert_array_equal(assembly.tip_inertia, 0.5 * (tip_inertia + tip_inertia.T))
        else:
            with pytest.raises(ValueError, match="must be symmetric"):
                boom_assembly(Boom(tip_inertia=tip_inertia))


def test_assembly_keeps_the_name_and_its_members_dofs_are_read_only():
    """`BoomAssembly.name` is the boom's name; `Member.dofs` is documented read-only like `gather`."""
    @dataclass(frozen=True)
    class NamedBoom(Boom):
        name: str = "antenna"

    assembly = boom_assembly(NamedBoom())
    assert assembly.name == "antenna"
    for member in assembly.members:
        with pytest.raises(ValueError):
            member.dofs[0] = 0
        with pytest.raises(ValueError):
            member.signs[0] = 0.0


# ---------------------------------------------------------------- float32 inputs

# float32 values: exact in float64, and their squares too (48 significant bits)
BETAS_32 = np.array([0.3, 1.1, 2.7, 9.3], dtype=np.float32)


def mp_entries(beta):
    """(k11, k12, k13, k14, k22, k24) of the mpmath member matrix with L = rho = EI = 1 (omega = beta^2)."""
    k = mp_bending(float(beta) ** 2, 1.0, 1.0, 1.0)
    return np.array([k[0, 0], k[0, 1], k[0, 2], k[0, 3], k[1, 1], k[1, 3]])


def mp_rates(beta):
    """d/d(beta^4) of `mp_entries`: the mpmath mass matrix -dK/d(omega^2), negated (L = rho = EI = 1)."""
    beta = float(beta)
    rate = -mp_mass(mp_bending_of_square, beta**2, int(40 + 0.87 * beta + 6 * max(0.0, -math.log10(beta))),
                    1.0, 1.0, 1.0)
    return np.array([rate[0, 0], rate[0, 1], rate[0, 2], rate[0, 3], rate[1, 1], rate[1, 3]])


def mp_torsion_entries(theta):
    with mp.workdps(40):
        t = mp.mpf(float(theta))
        return np.array([float(t * mp.cot(t)), float(t / mp.sin(t))])


def mp_torsion_rates(theta):
    with mp.workdps(50):
        t2 = mp.mpf(float(theta)) ** 2
        return np.array([float(mp.diff(lambda t: mp.sqrt(t) * mp.cot(mp.sqrt(t)), t2)),
                         float(mp.diff(lambda t: mp.sqrt(t) / mp.sin(mp.sqrt(t)), t2))])


def test_float32_betas_are_computed_in_float64():
    """A float32 beta or theta is a number like any other: the entries and their rates at its (exact)
    value are the mpmath ones to float64 accuracy, not to float32's 6e-8."""
    for beta in BETAS_32:
        tolerance = 4e-15 + 8 * float(beta) * EPS
        assert relative_error(bs.bending_entries(beta), mp_entries(beta)) < tolerance
        assert relative_error(bs.bending_entry_rates(beta), mp_rates(beta)) < tolerance
        entries, rates = bs._bending_entries_and_rates(np.array([beta]))
        assert relative_error(entries[0], mp_entries(beta)) < tolerance
        assert relative_error(rates[0], mp_rates(beta)) < tolerance
    for theta in np.array([0.3, 1.1, 2.7, 40.3], dtype=np.float32):
        assert relative_error(bs.torsion_entries(theta), mp_torsion_entries(theta)) < 4e-15
        assert relative_error(bs.torsion_entry_rates(theta), mp_torsion_rates(theta)) < 4e-15
        entries, rates = bs._torsion_entries_and_rates(np.array([theta]))
        assert relative_error(entries[0], mp_torsion_entries(theta)) < 4e-15
        assert relative_error(rates[0], mp_torsion_rates(theta)) < 4e-15


def test_float32_frequencies_are_computed_in_float64():
    """bending_dynamic_stiffness and Member.matrix / mass_matrix at a float32 omega are the mpmath
    member matrices at that (exact) omega: L = rho = EI = 1, beta = sqrt(omega)."""
    member = boom_assembly(replace(BARE, bending_stiffness=(1.0, 1.0))).members[0]
    for beta in BETAS_32:
        omega = np.float32(float(beta) ** 2)            # rounded to float32, then exact from here on
        beta = math.sqrt(float(omega))
        tolerance = 4e-15 + 8 * beta * EPS
        reference = mp_bending(float(omega), 1.0, 1.0, 1.0)
        assert relative_error(bending_dynamic_stiffness(omega, 1.0, 1.0, 1.0), reference) < tolerance
        assert relative_error(bending_dynamic_stiffness(np.array([omega]), 1.0, 1.0, 1.0)[0], reference) < tolerance
        assert relative_error(member.matrix(omega), reference) < tolerance
        digits = int(40 + 0.87 * beta + 6 * max(0.0, -math.log10(beta)))
        mass = mp_mass(mp_bending_of_square, float(omega), digits, 1.0, 1.0, 1.0)
        assert relative_error(member.mass_matrix(omega), mass) < tolerance


def test_float32_amplitudes_and_stations_are_computed_in_float64():
    """A float32 nodal vector: a rigid axial translation u_e = 1 has mass rho L + m_t = 2 (by hand);
    float32 stations at omega = 0: the deflection is the cubic Hermite interpolant of the ends."""
    boom = Boom()                                       # rho L = 1.6, m_t = 0.4
    q = np.zeros(11, dtype=np.float32)
    q[0] = 1.0
    assert math.isclose(boom_mass_product(0.7, q, 0.7, q, boom), 2.0, rel_tol=4 * EPS)
    q = np.array([0.1, 0.3, -0.2, 0.4, -0.6, 0.5, -0.7, 0.8, 0.35, -0.45, 0.25])
    x = np.array([0.0, 0.3, 0.7, 1.1, 1.9], dtype=np.float32)
    fields = boom_fields(0.0, boom, q.astype(np.float32), x)
    t, L = x.astype(float) / boom.length, boom.length
    u0, s0, ul, sl = (float(np.float32(v)) for v in (q[1], q[5], q[6], q[10]))      # plane 1: u_1, theta_2
    want = ((2 * t**3 - 3 * t**2 + 1) * u0 + (t**3 - 2 * t**2 + t) * L * s0
            + (-2 * t**3 + 3 * t**2) * ul + (t**3 - t**2) * L * sl)
    assert np.abs(fields.deflection[:, 0] - want).max() < 4e-15


# ---------------------------------------------------------------- one-pass entries and rates, the entry basis

def test_entries_and_rates_of_mixed_betas_in_one_pass():
    """`_bending_entries_and_rates` of an array with betas on both sides of SERIES_LIMIT: each its
    mpmath entries and rates (the series below, the closed form above)."""
    betas = np.array([1e-3, 0.05, 0.7, 1.5, 2.0, 40.0])
    entries, rates = bs._bending_entries_and_rates(betas)
    for beta, e, r in zip(betas, entries, rates):
        tolerance = 4e-15 + 8 * beta * EPS
        assert relative_error(e, mp_entries(beta)) < tolerance, beta
        assert relative_error(r, mp_rates(beta)) < tolerance, beta


def hermite(length, ei):
    L = length
    return ei / L**3 * np.array([[12, 6 * L, -12, 6 * L], [6 * L, 4 * L**2, -6 * L, 2 * L**2],
                                 [-12, -6 * L, 12, -6 * L], [6 * L, 2 * L**2, -6 * L, 4 * L**2]])


def consistent_mass(length, rho):
    L = length
    return rho * L / 420 * np.array([[156, 22 * L, 54, -13 * L], [22 * L, 4 * L**2, 13 * L, -3 * L**2],
                                     [54, 13 * L, 156, -22 * L], [-13 * L, -3 * L**2, -22 * L, 4 * L**2]])


@pytest.mark.parametrize("torsional_stiffness", [5.0, None])
def test_entry_basis_gives_the_static_stiffness_and_the_consistent_mass(torsional_stiffness):
    """`BoomAssembly.entry_basis` with the entries at omega = 0 typed in by hand, (12, 6, -12, 6, 4, 2)
    per bending member and (1, 1) for torsion, and their rates -(156, 22, 54, -13, 4, -3) / 420 and
    (-1/3, 1/6): the Hermite stiffness and consistent mass of each plane (plane 2 on (u_2, -theta_1))
    and GJ / L [[1, -1], [-1, 1]], rho_Ip L / 6 [[2, 1], [1, 2]] for the twist."""
    boom = Boom(torsional_stiffness=torsional_stiffness)
    assembly = boom_assembly(boom)
    stiffness, rates, mass = assembly.entry_basis()
    size = 6 + len(tip_dof_names(boom))
    count = 12 + (0 if torsional_stiffness is None else 2)
    assert stiffness.shape == rates.shape == (count, size, size)
    e = [12, 6, -12, 6, 4, 2] * 2
    r = [-v / 420 for v in (156, 22, 54, -13, 4, -3)] * 2
    if torsional_stiffness is not None:
        e, r = e + [1, 1], r + [-1 / 3, 1 / 6]
    tip = {name: 6 + i for i, name in enumerate(tip_dof_names(boom))}
    L, rho = boom.length, boom.mass_per_length
    k0, m0 = np.zeros((size, size)), np.array(assembly.mass)
    for dofs, sign, ei in (([1, 5, tip["u_1"], tip["theta_2"]], np.ones(4), 3.0),
                           ([2, 4, tip["u_2"], tip["theta_1"]], np.array([1.0, -1.0, 1.0, -1.0]), 7.0)):
        k0[np.ix_(dofs, dofs)] += sign[:, None] * hermite(L, ei) * sign
        m0[np.ix_(dofs, dofs)] += sign[:, None] * consistent_mass(L, rho) * sign
    if torsional_stiffness is not None:
        twist = [3, tip["theta_e"]]
        k0[np.ix_(twist, twist)] += torsional_stiffness / L * np.array([[1.0, -1.0], [-1.0, 1.0]])
        m0[np.ix_(twist, twist)] += boom.polar_inertia_per_length * L / 6 * np.array([[2.0, 1.0], [1.0, 2.0]])
    assert relative_error(np.tensordot(e, stiffness, axes=1), k0) < 1e-15
    assert relative_error(np.tensordot(r, rates, axes=1) + mass, m0) < 1e-15


# ---------------------------------------------------------------- fields and quadrature

@pytest.mark.parametrize("omega, polar", [(0.0, 0.05), (3.0, 0.0)])
def test_static_and_massless_twist_is_linear(omega, polar):
    """kL = 0 (omega = 0, or no polar inertia): phi(x) = phi0 + (phiL - phi0) x / L and
    GJ phi' = GJ (phiL - phi0) / L, the static Saint-Venant solution by hand."""
    boom = Boom(polar_inertia_per_length=polar)
    q = np.zeros(11)
    q[3], q[8] = 0.3, -0.5                              # root and tip twist
    x = np.array([0.0, 0.4, 1.0, 1.7, 2.0])
    fields = boom_fields(omega, boom, q, x)
    np.testing.assert_allclose(fields.twist, 0.3 + (-0.5 - 0.3) * x / 2.0, rtol=0, atol=1e-15)
    np.testing.assert_allclose(fields.torsional_moment, np.full(5, 5.0 * (-0.5 - 0.3) / 2.0), rtol=1e-15)


def test_mass_product_of_a_long_boom_bending_far_up():
    """L = 10, beta = 100.5 (50 panels): q^T M q of the bending plane, M = -dK/d(omega^2) of the
    mpmath member matrix (Wittrick-Williams: the kinetic mass of the exact shape)."""
    boom = replace(BARE, length=10.0, bending_stiffness=(1.0, 1.0))
    beta = 100.5
    omega = (beta / 10.0) ** 2
    q = np.zeros(10)
    plane = [1, 5, 6, 9]                                # u_1, theta_2 at the root, u_1, theta_2 at the tip
    q[plane] = [0.3, -0.05, 0.7, 0.02]
    reference = mp_mass(mp_bending_of_square, omega, int(40 + 0.87 * beta), 10.0, 1.0, 1.0)
    expected = q[plane] @ reference @ q[plane]
    assert math.isclose(boom_mass_product(omega, q, omega, q, boom), expected, rel_tol=1e-9)


def test_mass_product_of_a_soft_long_torsion_member():
    """L = 10, sqrt(rho_Ip / GJ) = 10, kL = 60.5 (31 panels), bending stiff: rho_Ip int phi^2 of
    phi = (a sin k(L - x) + b sin kx) / sin kL, integrated by hand:
    (a^2 + b^2) (L/2 - sin 2kL / 4k) + 2ab (sin kL - kL cos kL) / 2k, over sin^2 kL."""
    boom = replace(BARE, length=10.0, mass_per_length=0.8, bending_stiffness=(1e6, 1e6), torsional_stiffness=0.01,
                   polar_inertia_per_length=1.0)
    kl, length = 60.5, 10.0
    omega = kl / length / 10.0
    a, b = 0.3, -0.5
    q = np.zeros(11)
    q[3], q[6 + tip_dof_names(boom).index("theta_e")] = a, b
    with mp.workdps(30):
        theta = mp.mpf(omega) * length * 10
        k = theta / length
        integral = ((a**2 + b**2) * (length / 2 - mp.sin(2 * theta) / (4 * k))
                    + 2 * a * b * (mp.sin(theta) - theta * mp.cos(theta)) / (2 * k)) / mp.sin(theta) ** 2
        expected = float(integral)                      # rho_Ip = 1
    assert math.isclose(boom_mass_product(omega, q, omega, q, boom), expected, rel_tol=1e-12)


def test_member_count_at_a_float32_frequency_just_above_a_pole():
    """Member.clamped_count of a torsion member (L = 1, rho_Ip = GJ: kL = omega) at omega = float32(pi),
    which is above pi (3.14159274 > 3.14159265): the fixed-fixed frequency kL = pi is strictly below it,
    one; 1 ulp of float32 lower, none; at twice it, two (kL = n pi, by hand)."""
    torsion = boom_assembly(Boom(length=1.0, torsional_stiffness=2.3, polar_inertia_per_length=2.3)).members[2]
    above = np.float32(np.pi)
    below = np.nextafter(above, np.float32(0.0))
    assert float(below) < math.pi < float(above)
    assert torsion.clamped_count(above) == 1 and torsion.clamped_count(below) == 0
    # and 2 pi < 2 float32(pi): two
    np.testing.assert_array_equal(torsion.clamped_count(np.array([below, above, 2 * above])), [0, 1, 2])
