"""Tests of the finite-element model `statespace.finite_element`.

Every expected value comes from a source independent of the code under test:
textbook element matrices, hand-derived closed forms, the classical
free-free beam, the exact solver `statespace.natural_modes` (a different
method: frequency equations counted by Wittrick-Williams), and the known
convergence rate of cubic elements.
"""

from dataclasses import replace

import numpy as np
import pytest
from scipy.optimize import brentq

from statespace import Satellite, natural_modes
from statespace import finite_element as fe_module
from statespace.finite_element import (assemble_system, beam_element_matrices,
                                       bending_strain_energy, finite_element_modes)

SYMMETRIC, ANTISYMMETRIC = "symmetric", "antisymmetric"


def _textbook_matrices(h, ei, rho):
    """Hermite beam element, typed in from the textbooks.

    Stiffness: Przemieniecki, *Theory of Matrix Structural Analysis* (1968),
    ch. 5.  Consistent mass: Archer, "Consistent mass matrix for distributed
    mass systems", J. Struct. Div. ASCE 89 (1963); also Przemieniecki ch. 11
    and Petyt, *Introduction to Finite Element Vibration Analysis*.
    Unknowns (y_a, theta_a, y_b, theta_b).
    """
    k = ei / h**3 * np.array([[12, 6 * h, -12, 6 * h],
                              [6 * h, 4 * h**2, -6 * h, 2 * h**2],
                              [-12, -6 * h, 12, -6 * h],
                              [6 * h, 2 * h**2, -6 * h, 4 * h**2]])
    m = rho * h / 420 * np.array([[156, 22 * h, 54, -13 * h],
                                  [22 * h, 4 * h**2, 13 * h, -3 * h**2],
                                  [54, 13 * h, 156, -22 * h],
                                  [-13 * h, -3 * h**2, -22 * h, 4 * h**2]])
    return k, m


def _free_free_roots(count):
    """Roots b of cos(b) cosh(b) = 1, the free-free uniform beam (b = lambda * length).

    Source: the classical frequency equation, e.g. Blevins, *Formulas for
    Natural Frequency and Mode Shape* (1979), Table 8-1: b = 4.730040745,
    7.853204624, 10.99560784, ...  Written as cos(b) - sech(b) = 0 so that
    it stays well scaled; the m-th root lies within 0.02 of (m + 1/2) pi.
    """
    def equation(b):
        return np.cos(b) - 1.0 / np.cosh(b)
    return np.array([brentq(equation, (m + 0.5) * np.pi - 0.5, (m + 0.5) * np.pi + 0.5,
                            xtol=1e-15, rtol=1e-15) for m in range(1, count + 1)])


def _satellites():
    """ATS-D and two others: no tip mass; zero radius with a very heavy hub.

    The heavy hub (1000 boom masses, 1000 boom-pair inertias) pairs each
    symmetric root with an antisymmetric one, 1e-4 apart (relative) from
    mode 3 and 2e-6 apart by mode 22 (exact solver), so the families must
    be told apart by their shapes, not by their order.
    """
    ats = Satellite.ats_d()
    boom_pair_inertia = ats.boom_mass_per_length * (2 * ats.boom_length)**3 / 12
    return {
        "ats_d": ats,
        "no_tip_mass": replace(ats, tip_mass=0.0, name="no tip mass"),
        "heavy_hub_zero_radius": replace(ats, body_radius=0.0, body_mass=1e3 * ats.boom_mass,
                                         body_inertia=1e3 * boom_pair_inertia,
                                         name="heavy hub, R = 0"),
    }


# -- 1. the element --------------------------------------------------------------
@pytest.mark.parametrize("h, ei, rho", [(1.0, 1.0, 1.0), (0.6175, 26.0, 0.8125e-3),
                                        (3.7, 2.1e5, 12.5)])
def test_element_matrices_are_the_textbook_ones(h, ei, rho):
    """Quadrature of the shape functions reproduces the textbook matrices."""
    k, m = beam_element_matrices(h, ei, rho)
    k_book, m_book = _textbook_matrices(h, ei, rho)
    np.testing.assert_allclose(k, k_book, rtol=1e-13, atol=1e-13 * np.abs(k_book).max())
    np.testing.assert_allclose(m, m_book, rtol=1e-13, atol=1e-13 * np.abs(m_book).max())


def test_element_rigid_motions_carry_no_strain_energy():
    """Translation (1, 0, 1, 0) and rotation (0, 1, h, 1) are strain-free (statics)."""
    h, ei, rho = 2.5, 7.0, 0.3
    k, m = beam_element_matrices(h, ei, rho)
    for motion in (np.array([1.0, 0.0, 1.0, 0.0]), np.array([0.0, 1.0, h, 1.0])):
        np.testing.assert_allclose(k @ motion, 0.0, atol=1e-13 * np.abs(k).max())
    # mass of the translation is the element's mass, rho h (Newton)
    translation = np.array([1.0, 0.0, 1.0, 0.0])
    assert translation @ m @ translation == pytest.approx(rho * h, rel=1e-14)


def test_single_element_cantilever():
    """One clamped-free element: the hand-derived 2x2 frequencies.

    Clamping the root leaves (y_b, theta_b).  With mu = omega^2 rho h^4 /
    (420 EI), det(K - omega^2 M) = 0 is, by hand from the textbook matrices,
    (12 - 156 mu)(4 - 4 mu) - (22 mu - 6)^2 = 140 mu^2 - 408 mu + 12 = 0, so
    omega sqrt(rho h^4 / EI) = sqrt(420 mu) = 3.5327 and 34.807, the
    classical one-element result (e.g. Petyt: 3.533, 34.81), above the exact
    cantilever's 1.8751^2 = 3.5160 (Blevins, Table 8-1).
    """
    h, ei, rho = 1.3, 4.0, 0.7
    k, m = beam_element_matrices(h, ei, rho)
    free = [2, 3]
    omega2 = np.sort(np.linalg.eigvals(np.linalg.solve(m[np.ix_(free, free)],
                                                       k[np.ix_(free, free)])).real)
    mu = np.sort(np.roots([140.0, -408.0, 12.0]))
    expected = np.sqrt(420 * mu)
    np.testing.assert_allclose(np.sqrt(omega2 * rho * h**4 / ei), expected, rtol=1e-12)
    np.testing.assert_allclose(expected, [3.5327, 34.807], rtol=2e-5)
    assert expected[0] > 1.875104**2


def test_strain_energy_sum_equals_the_quadratic_form():
    """sum EI int y''^2 = x^T K x for any deformation (energy definition of K)."""
    system = assemble_system(Satellite.ats_d(), 7)
    rng = np.random.default_rng(3)
    x = rng.standard_normal((system.size, 3))
    quadratic = np.einsum("ik,ik->k", x, system.stiffness @ x)
    np.testing.assert_allclose(bending_strain_energy(system, x), quadratic, rtol=1e-11)
    np.testing.assert_allclose(bending_strain_energy(system, x, x), x.T @ (system.stiffness @ x),
                               rtol=1e-10, atol=1e-11 * quadratic.max())


def test_whole_system_rigid_motions_carry_no_strain_energy():
    """The hub tie lets the whole satellite translate and rotate freely (statics)."""
    system = assemble_system(Satellite.ats_d(), 12)
    rigid = system.rigid_body_vectors()
    scale = abs(system.stiffness).max() * np.abs(rigid).max()
    np.testing.assert_allclose(system.stiffness @ rigid, 0.0, atol=1e-12 * scale)
    assert np.all(bending_strain_energy(system, rigid) < 1e-20 * scale)


# -- 2. an analytic limiting case ----------------------------------------------------
def test_free_free_beam_of_length_twice_the_boom():
    """No body, no radius, no tips: one uniform free-free beam of length 2 L0.

    Its frequencies are omega = (b / (2 L0))^2 sqrt(EI / rho) with
    cos(b) cosh(b) = 1 (Blevins, Table 8-1); the modes alternate symmetric
    and antisymmetric about the middle.  At 200 elements per boom the
    cubic-element error (lambda h)^4 / 1440 is below 5e-9 for mode 6.
    """
    ats = Satellite.ats_d()
    beam = replace(ats, body_mass=0.0, body_inertia=0.0, body_radius=0.0, tip_mass=0.0)
    fe = finite_element_modes(beam, 6, elements_per_boom=200)
    b = _free_free_roots(6)
    np.testing.assert_allclose(b[:3], [4.730040745, 7.853204624, 10.99560784], rtol=1e-9)
    expected = (b / (2 * beam.boom_length))**2 * np.sqrt(
        beam.boom_bending_stiffness / beam.boom_mass_per_length)
    np.testing.assert_allclose(fe.omega_rad_s, expected, rtol=1e-7)
    assert list(fe.family) == [SYMMETRIC, ANTISYMMETRIC] * 3
    # the two rigid modes: zero frequency, normalized by the beam's mass 2 rho L0
    assert np.all(fe.rigid_omega_rad_s < 1e-6 * fe.omega_rad_s[0])
    assert fe.rigid_hub_translation[0] == pytest.approx(1 / np.sqrt(2 * beam.boom_mass), rel=1e-12)
    inertia = beam.boom_mass_per_length * (2 * beam.boom_length)**3 / 12     # rod about its middle
    assert fe.rigid_hub_rotation[1] == pytest.approx(1 / np.sqrt(inertia), rel=1e-12)


def test_rigid_modes_normalized_by_total_mass_and_inertia():
    """Mass-normalized rigid modes: v = 1/sqrt(total mass), theta = 1/sqrt(total inertia).

    Totals by hand (Frisch 1968 Table 1 data): body + 2 booms + 2 tips, and
    I_body + 2 [rho ((R + L0)^3 - R^3) / 3 + m_tip (R + L0)^2].
    """
    sat = Satellite.ats_d()
    fe = finite_element_modes(sat, 2, elements_per_boom=50)
    r, l0, rho, tip = sat.body_radius, sat.boom_length, sat.boom_mass_per_length, sat.tip_mass
    total_mass = sat.body_mass + 2 * (rho * l0 + tip)
    total_inertia = sat.body_inertia + 2 * (rho * ((r + l0)**3 - r**3) / 3 + tip * (r + l0)**2)
    assert fe.rigid_hub_translation[0] == pytest.approx(1 / np.sqrt(total_mass), rel=1e-12)
    assert fe.rigid_tip_deflection[0] == pytest.approx(1 / np.sqrt(total_mass), rel=1e-12)
    assert fe.rigid_hub_rotation == pytest.approx([0.0, 1 / np.sqrt(total_inertia)], rel=1e-12)
    assert fe.rigid_tip_deflection[1] == pytest.approx((r + l0) / np.sqrt(total_inertia), rel=1e-12)
    assert np.all(fe.rigid_omega_rad_s < 1e-5 * fe.omega_rad_s[0])


# -- 3. against the exact solver ---------------------------------------------------
@pytest.mark.parametrize("name", list(_satellites()))
def test_first_ten_modes_of_each_family_match_the_exact_solver(name):
    """FE (200 elements per boom) against `natural_modes`, family by family, to 1e-6.

    The exact solver is a different method (boundary-value frequency
    equations, one boom per family).  The mesh's own error on the 10th mode
    of a family (lambda L0 ~ 30) is about 3e-7.
    """
    sat = _satellites()[name]
    count = 24
    fe = finite_element_modes(sat, count, elements_per_boom=200)
    exact = natural_modes(sat, count)
    for family in (SYMMETRIC, ANTISYMMETRIC):
        fe_lambda = fe.family_lambda_L0(family)
        exact_omega = exact.omega_rad_s[exact.family == family]
        assert fe_lambda.size >= 10 and exact_omega.size >= 10
        fe_omega = fe.omega_rad_s[fe.family == family]
        np.testing.assert_allclose(fe_omega[:10], exact_omega[:10], rtol=1e-6)
        np.testing.assert_allclose(fe_lambda[:10], exact.lambda_L0[exact.family == family][:10],
                                   rtol=1e-6)
    # finite elements converge from above (Rayleigh-Ritz upper bounds)
    assert np.all(fe.omega_rad_s[:20] >= np.sort(exact.omega_rad_s)[:20] * (1 - 1e-12))


def test_many_modes_with_close_pairs_match_the_exact_solver():
    """60 modes of ATS-D at 400 elements per boom: every family label and frequency.

    High up, symmetric and antisymmetric roots of ATS-D pair up (within
    2e-6 relative at modes 59-60); the labels must still agree one by one
    with the exact solver, and frequencies to the mesh error
    (lambda h)^4 / 1440 ~ 2e-6.
    """
    sat = Satellite.ats_d()
    fe = finite_element_modes(sat, 60, elements_per_boom=400)
    exact = natural_modes(sat, 60)
    assert list(fe.family) == list(exact.family)
    np.testing.assert_allclose(fe.omega_rad_s, exact.omega_rad_s, rtol=5e-6)


# -- 4. convergence rate ------------------------------------------------------------
def test_frequency_error_falls_as_h_to_the_fourth():
    """Mode 10 of ATS-D at 10, 20, 40 elements: observed order in [3.5, 4.5].

    Cubic (k = 3) elements for a fourth-order (m = 2) operator: eigenvalue
    error O(h^(2(k + 1 - m))) = O(h^4) (Strang & Fix, *An Analysis of the
    Finite Element Method*, 1973, ch. 6).  Reference: the exact solver.
    """
    sat = Satellite.ats_d()
    exact = natural_modes(sat, 10).omega_rad_s[9]
    errors = np.array([finite_element_modes(sat, 10, n).omega_rad_s[9] / exact - 1
                       for n in (10, 20, 40)])
    assert np.all(errors > 0)                                # upper bounds
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all((orders > 3.5) & (orders < 4.5)), orders


# -- 5. mode shapes ---------------------------------------------------------------
def test_mass_normalized_shapes_match_the_exact_solver():
    """Hub translation, hub rotation, tip deflection of modes 1-4 to 1e-4.

    Both normalize to generalized mass 1 over booms, tips and body, with the
    boom-1 tip deflection positive; the exact shapes are closed-form.
    """
    sat = Satellite.ats_d()
    fe = finite_element_modes(sat, 4, elements_per_boom=200)
    exact = natural_modes(sat, 4)
    assert list(fe.family) == list(exact.family)
    assert np.all(fe.tip_deflection > 0)
    for name in ("hub_translation", "hub_rotation", "tip_deflection"):
        expected = getattr(exact, name)
        np.testing.assert_allclose(getattr(fe, name), expected, rtol=1e-4,
                                   atol=1e-4 * np.abs(expected).max(), err_msg=name)
    # nodal deflections along both booms, mirrored or point-reflected
    for boom in (1, 2):
        expected = exact.boom_displacement(fe.node_z, boom=boom)
        np.testing.assert_allclose(fe.boom_deflection[:, boom - 1], expected,
                                   atol=1e-4 * np.abs(expected).max())


def test_shapes_are_mass_orthonormal_in_the_model():
    """Generalized mass 1 with the FE mass matrix, orthogonal to each other."""
    sat = Satellite.ats_d()
    system = assemble_system(sat, 40)
    _, vectors, _, _, rigid = fe_module.solve_modes(system, 8)
    every = np.hstack([rigid, vectors])
    np.testing.assert_allclose(every.T @ (system.mass @ every), np.eye(10), atol=1e-10)


# -- other properties ---------------------------------------------------------------
def test_results_do_not_depend_on_the_unit_system():
    """lambda L0 is dimensionless: ATS-D in SI gives the same roots."""
    us = finite_element_modes(Satellite.ats_d(), 6, elements_per_boom=60)
    si = finite_element_modes(Satellite.ats_d().to_si(), 6, elements_per_boom=60)
    np.testing.assert_allclose(si.lambda_L0, us.lambda_L0, rtol=1e-9)
    np.testing.assert_allclose(si.omega_rad_s, us.omega_rad_s, rtol=1e-9)


def test_sparse_and_dense_solvers_agree(monkeypatch):
    """The shift-invert Lanczos path and the dense path give the same modes."""
    sat = Satellite.ats_d()
    sparse = finite_element_modes(sat, 8, elements_per_boom=40)   # 162 unknowns: sparse
    monkeypatch.setattr(fe_module, "_DENSE_LIMIT", 10**6)
    dense = finite_element_modes(sat, 8, elements_per_boom=40)
    np.testing.assert_allclose(sparse.omega_rad_s, dense.omega_rad_s, rtol=1e-12)
    np.testing.assert_allclose(sparse.tip_deflection, dense.tip_deflection, rtol=1e-9)
    assert list(sparse.family) == list(dense.family)


def test_result_shapes_and_read_only_arrays():
    fe = finite_element_modes(Satellite.ats_d(), 5, elements_per_boom=30)
    for name in ("omega_rad_s", "family", "lambda_L0", "hub_translation", "hub_rotation",
                 "tip_deflection"):
        assert getattr(fe, name).shape == (5,), name
    assert fe.rigid_omega_rad_s.shape == (2,)
    assert fe.boom_deflection.shape == (5, 2, 31)
    assert fe.elements_per_boom == 30 and len(fe) == 5
    assert np.all(np.diff(fe.omega_rad_s) > 0)
    np.testing.assert_array_equal(
        np.sort(np.concatenate([fe.family_lambda_L0(SYMMETRIC), fe.family_lambda_L0(ANTISYMMETRIC)])),
        fe.lambda_L0)
    with pytest.raises(ValueError):
        fe.omega_rad_s[0] = 1.0


# -- 6. bad input -------------------------------------------------------------------
@pytest.mark.parametrize("kwargs, parameter", [
    ({"count": 0}, "count"),
    ({"count": -3}, "count"),
    ({"count": 2.0}, "count"),
    ({"count": True}, "count"),
    ({"count": 41, "elements_per_boom": 10}, "count"),       # more than 4 n unknowns
    ({"count": 4, "elements_per_boom": 0}, "elements_per_boom"),
    ({"count": 4, "elements_per_boom": 12.5}, "elements_per_boom"),
])
def test_bad_input_names_the_parameter(kwargs, parameter):
    kwargs = {"count": 4, **kwargs}
    with pytest.raises(ValueError, match=parameter):
        finite_element_modes(Satellite.ats_d(), **kwargs)


def test_unknown_family_is_rejected():
    fe = finite_element_modes(Satellite.ats_d(), 2, elements_per_boom=20)
    with pytest.raises(ValueError, match="family"):
        fe.family_lambda_L0("sym")
