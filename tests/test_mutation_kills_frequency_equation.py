"""Frequency equation: tests added for the mutants mutation testing left alive (docs/mutation.md).

Independent source: the classical clamped-free (1 + cos b cosh b = 0) and
clamped-pinned (tan b = tanh b) beam equations (Blevins, Table 8-1),
solved here with scipy's brentq.
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from statespace.frequency_equation import BoomBoundary, family_roots


def _roots(f, upper):
    grid = np.linspace(0.5, upper, 4000)
    values = [f(b) for b in grid]
    return np.array([brentq(f, a, b, xtol=1e-15) for a, b, fa, fb in zip(grid, grid[1:], values, values[1:])
                     if fa * fb < 0])


CLAMPED_FREE = _roots(lambda b: 1 + math.cos(b) * math.cosh(b), 14.0)
# tan b = tanh b, written without the poles of tan
CLAMPED_PINNED = _roots(lambda b: math.sin(b) * math.cosh(b) - math.cos(b) * math.sinh(b), 14.0)


@pytest.mark.parametrize("boundary, expected", [
    (BoomBoundary("antisymmetric", root_inertia_ratio=math.inf), CLAMPED_FREE),
    (BoomBoundary("symmetric", root_mass_ratio=math.inf), CLAMPED_FREE),
    (BoomBoundary("antisymmetric", root_inertia_ratio=math.inf, tip_mass_ratio=math.inf), CLAMPED_PINNED),
    (BoomBoundary("symmetric", root_mass_ratio=math.inf, tip_mass_ratio=math.inf), CLAMPED_PINNED),
], ids=["anti clamped-free", "sym clamped-free", "anti clamped-pinned", "sym clamped-pinned"])
def test_clamped_roots_are_the_beam_tables(boundary, expected):
    """A clamped root (infinite body mass or inertia, r = 0) and a free or pinned tip: the textbook roots."""
    roots = family_roots(boundary, upper=14.0)
    np.testing.assert_allclose(roots, expected, rtol=1e-10)
    assert len(expected) == 4


@pytest.mark.parametrize("family, ratio", [("antisymmetric", "root_inertia_ratio"), ("symmetric", "root_mass_ratio")])
@pytest.mark.parametrize("pinned", [False, True])
def test_clamped_mode_shapes_meet_their_boundary_conditions(family, ratio, pinned):
    """The shapes of a clamped root satisfy y(0) = y'(0) = 0 and, at the tip, y'' = 0 and y''' = 0 (free)
    or y = 0 (pinned): the conditions themselves, evaluated on the returned coefficients."""
    from statespace.frequency_equation import mode_coefficients
    from statespace.mode_shapes import shape_derivatives
    boundary = BoomBoundary(family, tip_mass_ratio=math.inf if pinned else 0.0, **{ratio: math.inf})
    beta = CLAMPED_PINNED if pinned else CLAMPED_FREE
    c = mode_coefficients(beta, boundary)
    size = np.abs(c).max(axis=1)
    at = lambda xi, k: shape_derivatives(beta, c, [xi], k)[:, 0] / size
    np.testing.assert_allclose(at(0.0, 0), 0.0, atol=1e-9)
    np.testing.assert_allclose(at(0.0, 1), 0.0, atol=1e-9)
    np.testing.assert_allclose(at(1.0, 2), 0.0, atol=1e-9)
    np.testing.assert_allclose(at(1.0, 0 if pinned else 3), 0.0, atol=1e-9)
