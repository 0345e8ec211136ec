"""Root counting and bracketing over wide parameter ranges (property-based).

Independent checks: Rayleigh's theorem and the constraint (interlacing)
theorem bound every root by the limiting cases of Frisch's Figure 8 (adding
mass lowers every frequency; clamping the root or pinning the tip is a
constraint); a dense scan for sign changes of the determinant finds the same
roots; the Wittrick-Williams count steps by one exactly at each root.
"""

import math
import os

import numpy as np
from hypothesis import given, settings, strategies as st

from statespace.frequency_equation import (
    BoomBoundary, family_roots, frequency_determinant, roots_below)

INF = math.inf
# HYPOTHESIS_PROFILE=thorough: ten times the examples
SCALE = 10 if os.environ.get("HYPOTHESIS_PROFILE") == "thorough" else 1
COUNT = 12
ratio = st.one_of(st.just(0.0), st.floats(1e-3, 1e3))
radius = st.one_of(st.just(0.0), st.floats(1e-3, 2.0))


def boundaries(family, tip, root_mass, root_inertia, r):
    return BoomBoundary(family, tip, root_mass, root_inertia, r)


@settings(max_examples=60 * SCALE, deadline=None)
@given(family=st.sampled_from(["symmetric", "antisymmetric"]),
       tip=ratio, root_mass=ratio, root_inertia=ratio, r=radius)
def test_roots_positive_increasing_counted_without_gaps(family, tip, root_mass, root_inertia, r):
    boundary = boundaries(family, tip, root_mass, root_inertia, r)
    roots = family_roots(boundary, count=COUNT)
    assert roots.shape == (COUNT,)
    assert np.all(roots > 0) and np.all(np.diff(roots) > 0)
    below = roots_below(roots * (1 - 1e-9), boundary)
    above = roots_below(roots * (1 + 1e-9), boundary)
    np.testing.assert_array_equal(below, np.arange(COUNT))
    np.testing.assert_array_equal(above, np.arange(1, COUNT + 1))
    np.testing.assert_array_less(np.abs(frequency_determinant(roots, boundary)), 1e-11)


@settings(max_examples=40 * SCALE, deadline=None)
@given(tip=ratio, root_mass=ratio)
def test_symmetric_roots_between_clamped_and_guided(tip, root_mass):
    """0 < body mass < inf: clamped-root roots <= roots <= massless-guided-root roots."""
    roots = family_roots(BoomBoundary("symmetric", tip, root_mass), count=COUNT)
    clamped = family_roots(BoomBoundary("symmetric", tip, INF), count=COUNT)
    guided = family_roots(BoomBoundary("symmetric", tip, 0.0), count=COUNT + 1)
    assert np.all(clamped * (1 - 1e-12) <= roots) and np.all(roots <= guided[:COUNT] * (1 + 1e-12))
    assert np.all(guided[:COUNT - 1] <= clamped[1:] * (1 + 1e-12))     # interlacing


@settings(max_examples=40 * SCALE, deadline=None)
@given(tip=ratio, root_inertia=ratio, r=radius)
def test_antisymmetric_roots_between_clamped_and_inertialess(tip, root_inertia, r):
    roots = family_roots(BoomBoundary("antisymmetric", tip, 0.0, root_inertia, r), count=COUNT)
    clamped = family_roots(BoomBoundary("antisymmetric", tip, 0.0, INF, r), count=COUNT)
    light = family_roots(BoomBoundary("antisymmetric", tip, 0.0, 0.0, r), count=COUNT)
    assert np.all(clamped * (1 - 1e-12) <= roots) and np.all(roots <= light * (1 + 1e-12))
    assert np.all(light[:COUNT - 1] <= clamped[1:] * (1 + 1e-12))


@settings(max_examples=40 * SCALE, deadline=None)
@given(family=st.sampled_from(["symmetric", "antisymmetric"]), tip=ratio,
       root_mass=ratio, root_inertia=ratio, r=radius)
def test_roots_between_pinned_and_free_tip(family, tip, root_mass, root_inertia, r):
    roots = family_roots(boundaries(family, tip, root_mass, root_inertia, r), count=COUNT)
    free = family_roots(boundaries(family, 0.0, root_mass, root_inertia, r), count=COUNT)
    pinned = family_roots(boundaries(family, INF, root_mass, root_inertia, r), count=COUNT)
    assert np.all(pinned * (1 - 1e-12) <= roots) and np.all(roots <= free * (1 + 1e-12))


@settings(max_examples=15 * SCALE, deadline=None)
@given(family=st.sampled_from(["symmetric", "antisymmetric"]), tip=ratio,
       root_mass=ratio, root_inertia=ratio, r=radius)
def test_dense_sign_scan_finds_the_same_roots(family, tip, root_mass, root_inertia, r):
    """A second method: sign changes of the determinant on a grid of step 1e-3."""
    boundary = boundaries(family, tip, root_mass, root_inertia, r)
    roots = family_roots(boundary, upper=25.0)
    grid = np.arange(1e-3, 25.0, 1e-3)
    values = frequency_determinant(grid, boundary)
    changes = np.nonzero(np.sign(values[:-1]) != np.sign(values[1:]))[0]
    assert changes.size == roots.size
    np.testing.assert_allclose(grid[changes], roots, atol=1.1e-3)
    assert roots_below(25.0, boundary) == roots.size
