"""Kernels of the frequency equation, each against an independent computation.

- basis derivatives against central finite differences;
- the closed-form Gram matrix against Gauss-Legendre quadrature;
- the member dynamic stiffness against the textbook static beam stiffness
  (Przemieniecki, Theory of Matrix Structural Analysis, Eq. 5.29) in the
  low-frequency limit, and against its consistent-mass correction;
- the clamped-clamped count J0 against roots of cos b cosh b = 1.
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from statespace.frequency_equation import (
    family_roots,
    BoomBoundary, _end_derivatives, basis_derivatives, clamped_clamped_count,
    member_dynamic_stiffness)
from statespace.mode_shapes import basis_gram_matrix


@pytest.mark.parametrize("beta", [0.7, 4.0, 37.0])
def test_basis_derivatives_by_finite_differences(beta):
    xi = np.linspace(0.05, 0.95, 7)
    h = 1e-5
    d = basis_derivatives(beta, xi)
    for k in range(3):
        numeric = (basis_derivatives(beta, xi + h)[:, k] - basis_derivatives(beta, xi - h)[:, k]) / (2 * h)
        np.testing.assert_allclose(numeric / beta, d[:, k + 1], atol=1e-8)


def test_end_values_fast_path():
    beta = np.array([0.01, 1.0, 50.0, 800.0])
    root, tip = _end_derivatives(beta)
    np.testing.assert_array_equal(root, basis_derivatives(beta, 0.0))
    np.testing.assert_array_equal(tip, basis_derivatives(beta, 1.0))


@pytest.mark.parametrize("beta", [0.05, 1.3, 9.0, 320.0])
def test_gram_matrix_by_quadrature(beta):
    nodes, weights = np.polynomial.legendre.leggauss(400)
    xi, w = 0.5 * (nodes + 1), 0.5 * weights
    phi = basis_derivatives(beta, xi)[:, 0, :]
    numeric = (phi * w[:, None]).T @ phi
    np.testing.assert_allclose(basis_gram_matrix(np.array([beta]))[0], numeric, atol=2e-11)


def test_member_stiffness_static_limit():
    """beta -> 0: EI/l^3 [[12, 6l, -12, 6l], [6l, 4l^2, -6l, 2l^2], ...] in (y, y'/lambda)."""
    beta = 1e-2
    k = member_dynamic_stiffness(np.array([beta]))[0]
    static = np.array([[12, 6, -12, 6], [6, 4, -6, 2], [-12, -6, 12, -6], [6, 2, -6, 4]], float)
    scale = np.array([beta**-1.5, beta**-0.5, beta**-1.5, beta**-0.5])
    np.testing.assert_allclose(k, static * np.outer(scale, scale), rtol=1e-4)
    assert np.allclose(k, k.T)


def test_member_stiffness_consistent_mass_correction():
    """K(beta) = K_static - beta^4 M + O(beta^8), M the consistent mass 1/420 [156, 22, ...]."""
    beta = 0.2
    k = member_dynamic_stiffness(np.array([beta]))[0]
    static = np.array([[12, 6, -12, 6], [6, 4, -6, 2], [-12, -6, 12, -6], [6, 2, -6, 4]], float)
    mass = np.array([[156, 22, 54, -13], [22, 4, 13, -3], [54, 13, 156, -22], [-13, -3, -22, 4]]) / 420
    scale = np.outer(*2 * [np.array([beta**-1.5, beta**-0.5, beta**-1.5, beta**-0.5])])
    correction = (k / scale - static) / beta**4
    np.testing.assert_allclose(correction, -mass, atol=1e-4)


def test_clamped_clamped_count():
    roots = [brentq(lambda b: math.cos(b) - 1 / math.cosh(b), a, a + 1.5)
             for a in (4.0, 7.0, 10.3, 13.5, 16.6)]
    np.testing.assert_allclose(roots[:2], [4.730040745, 7.853204624], rtol=1e-9)
    for k, root in enumerate(roots):
        assert clamped_clamped_count(root * (1 - 1e-9)) == k
        assert clamped_clamped_count(root * (1 + 1e-9)) == k + 1
    assert clamped_clamped_count(1.0) == 0


def test_boundary_validation():
    with pytest.raises(ValueError, match="family"):
        BoomBoundary("radial")
    with pytest.raises(ValueError, match="tip_mass_ratio"):
        BoomBoundary("symmetric", tip_mass_ratio=-1.0)
    with pytest.raises(ValueError, match="root_inertia_ratio"):
        BoomBoundary("antisymmetric", root_inertia_ratio=math.nan)


def test_shape_derivatives_agree_with_the_basis():
    from statespace.mode_shapes import shape_derivatives
    beta = np.array([0.9, 12.0, 300.0])
    coefficients = np.array([[1.0, -2.0, 0.5, 0.25], [0.3, 0.1, -1.0, 2.0], [1.0, 1.0, 1.0, 1.0]])
    xi = np.linspace(0, 1, 11)
    for order in range(4):
        direct = np.einsum("nmj,nj->nm", basis_derivatives(beta[:, None], xi[None, :])[..., order, :],
                           coefficients)
        np.testing.assert_allclose(shape_derivatives(beta, coefficients, xi, order), direct,
                                   rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("tip_mass_ratio", [1e4, 1e8, 1e11])
def test_heavy_tip_root_against_its_asymptote(tip_mass_ratio):
    """A cantilever (clamped root) with a tip mass mu_T boom masses: w^2 = 3 EI / (L^3 m_T (1 + 33/(140 mu_T))).

    The Rayleigh-Ritz result with the static tip-load shape, exact to O(1/mu_T^2); the root is
    (3 / (mu_T + 33/140))^(1/4), down to 3e-3 at mu_T = 1e11.
    """
    boundary = BoomBoundary("symmetric", tip_mass_ratio=tip_mass_ratio, root_mass_ratio=np.inf)
    expected = (3.0 / (tip_mass_ratio + 33.0 / 140.0)) ** 0.25
    assert family_roots(boundary, 1)[0] == pytest.approx(expected, rel=1e-9 + 1.0 / tip_mass_ratio**2)


def test_a_root_below_the_resolved_range_is_refused():
    """mu_T = 1e14 puts the lowest root at 4.2e-4, below SMALLEST_RESOLVED_ROOT = 1e-3."""
    from statespace.frequency_equation import SMALLEST_RESOLVED_ROOT
    assert (3.0 / 1e14) ** 0.25 < SMALLEST_RESOLVED_ROOT
    boundary = BoomBoundary("symmetric", tip_mass_ratio=1e14, root_mass_ratio=np.inf)
    with pytest.raises(ValueError, match="flexible root below lambda\\*L0 = 0.001"):
        family_roots(boundary, 1)
