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


def sign_change_roots(f, upper):
    """The roots of f in [0.5, upper] by brentq in each sign change of a 4000-point grid."""
    grid = np.linspace(0.5, upper, 4000)
    values = [f(b) for b in grid]
    return np.array([brentq(f, a, b, xtol=1e-15) for a, b, fa, fb in zip(grid, grid[1:], values, values[1:])
                     if fa * fb < 0])


CLAMPED_FREE = sign_change_roots(lambda b: 1 + math.cos(b) * math.cosh(b), 14.0)
# tan b = tanh b, written without the poles of tan
CLAMPED_PINNED = sign_change_roots(lambda b: math.sin(b) * math.cosh(b) - math.cos(b) * math.sinh(b), 14.0)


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


def test_a_bracket_holding_many_roots_is_split_into_single_root_brackets():
    """_isolate handed one wide cell [0.5, 14] holding the four clamped-free roots.

    The family solver's grid of pi/4 never hands it more than one root per
    cell for ordinary satellites, so its subdivision branch is checked here
    directly: every bracket it returns holds exactly one of the textbook
    roots (by brentq on 1 + cos b cosh b), with the right count below it.
    """
    from statespace.frequency_equation import _isolate, roots_below
    boundary = BoomBoundary("symmetric", root_mass_ratio=math.inf)
    lo, hi, below = _isolate(boundary, np.array([0.5]), np.array([14.0]),
                             roots_below(np.array([0.5]), boundary), roots_below(np.array([14.0]), boundary))
    assert list(below) == [0, 1, 2, 3]
    for a, b, root in zip(lo, hi, CLAMPED_FREE):
        assert a < root < b
        assert b - a <= (14.0 - 0.5) / 8             # split at least once, into eighths
    np.testing.assert_array_equal(roots_below(lo, boundary), below)
    np.testing.assert_array_equal(roots_below(hi, boundary), below + 1)


def test_two_cells_of_several_roots_each_are_isolated_and_sorted():
    """Two cells given out of order, [8, 14] (roots 3, 4) before [0.5, 8] (roots 1, 2): sorted output."""
    from statespace.frequency_equation import _isolate, roots_below
    boundary = BoomBoundary("antisymmetric", root_inertia_ratio=math.inf)
    lower, upper = np.array([8.0, 0.5]), np.array([14.0, 8.0])
    lo, hi, below = _isolate(boundary, lower, upper, roots_below(lower, boundary), roots_below(upper, boundary))
    assert list(below) == [0, 1, 2, 3]
    assert np.all((lo < CLAMPED_FREE) & (CLAMPED_FREE < hi))


@pytest.mark.parametrize("value", [math.inf, -math.inf])
def test_an_infinite_radius_ratio_is_refused(value):
    """inf is a legal mass or inertia ratio (a clamp), not a radius: refused with its own message."""
    message = "radius_ratio must be finite" if value > 0 else "radius_ratio must be in \\[0, inf\\]"
    with pytest.raises(ValueError, match=message):
        BoomBoundary("antisymmetric", radius_ratio=value)
    with pytest.raises(ValueError, match="^radius_ratio must be finite$"):
        BoomBoundary("symmetric", radius_ratio=math.inf)


def test_ends_of_one_sign_fall_back_to_bisection_on_the_count(monkeypatch):
    """_refine's fallback: when round-off at a bracket's end gives both ends the determinant's sign,
    the root is bisected on the Wittrick-Williams count instead.  Forced here by making the first
    evaluation (the bracket's ends) return |det|; the roots must still be the textbook ones."""
    import statespace.frequency_equation as fe
    boundary = BoomBoundary("symmetric", root_mass_ratio=math.inf)
    lo, hi = np.array([1.0, 4.0, 7.0]), np.array([2.5, 5.5, 8.5])
    real = fe.frequency_determinant
    calls = []

    def same_sign_at_the_ends(beta, b):
        calls.append(1)
        value = real(beta, b)
        return np.abs(value) if len(calls) <= 2 else value

    monkeypatch.setattr(fe, "frequency_determinant", same_sign_at_the_ends)
    roots = fe._refine(boundary, lo, hi)
    np.testing.assert_allclose(roots, CLAMPED_FREE[:3], rtol=4e-15)


def test_a_cell_of_exactly_two_roots_is_split():
    """[1, 5.5] holds the first two clamped-free roots: both come back, each in its own bracket."""
    from statespace.frequency_equation import _isolate, roots_below
    boundary = BoomBoundary("symmetric", root_mass_ratio=math.inf)
    lower, upper = np.array([1.0]), np.array([5.5])
    assert list(roots_below(upper, boundary) - roots_below(lower, boundary)) == [2]
    lo, hi, below = _isolate(boundary, lower, upper, roots_below(lower, boundary), roots_below(upper, boundary))
    assert list(below) == [0, 1]
    assert np.all((lo < CLAMPED_FREE[:2]) & (CLAMPED_FREE[:2] < hi))


@pytest.mark.parametrize("arguments", [{}, {"count": 3, "upper": 10.0}])
def test_family_roots_wants_exactly_one_of_count_and_upper(arguments):
    boundary = BoomBoundary("symmetric", root_mass_ratio=math.inf)
    with pytest.raises(ValueError, match="^give exactly one of count or upper$"):
        family_roots(boundary, **arguments)


@pytest.mark.parametrize("count", [0, -2, 1.5, True])
def test_family_roots_names_a_bad_count(count):
    boundary = BoomBoundary("symmetric", root_mass_ratio=math.inf)
    with pytest.raises(ValueError, match="^count must be an integer >= 1"):
        family_roots(boundary, count=count)


@pytest.mark.parametrize("upper", [0.0, -1.0, math.nan])
def test_family_roots_names_a_bad_upper(upper):
    boundary = BoomBoundary("symmetric", root_mass_ratio=math.inf)
    with pytest.raises(ValueError, match="^upper must be > 0"):
        family_roots(boundary, upper=upper)


def test_family_roots_below_a_small_upper_is_empty_or_the_lowest():
    """upper = 0.5 and 2.0 on the clamped-free beam: no root, then the first (1.8751)."""
    boundary = BoomBoundary("symmetric", root_mass_ratio=math.inf)
    assert family_roots(boundary, upper=0.5).size == 0
    np.testing.assert_allclose(family_roots(boundary, upper=2.0), CLAMPED_FREE[:1], rtol=1e-13)


def test_a_count_that_jumps_by_two_at_one_frequency_is_a_named_error():
    """What a double root presents to _isolate: a cell whose count rises by two, no subdivision of it
    separating the two.  Here a cell [15, 16] of the clamped-free boom (no root: the fourth is at
    10.996, the fifth at 14.137 and the sixth at 17.279) handed with counts 5 and 7: every split
    leaves the jump of two in its last piece, and after 60 rounds _isolate says why it gave up."""
    from statespace.frequency_equation import _isolate, roots_below
    boundary = BoomBoundary("symmetric", root_mass_ratio=math.inf)
    assert list(roots_below(np.array([15.0, 16.0]), boundary)) == [5, 5]
    with pytest.raises(RuntimeError, match=r"^could not separate the roots: multiple root\?$"):
        _isolate(boundary, np.array([15.0]), np.array([16.0]), np.array([5]), np.array([7]))


# the member's clamped-clamped poles (cos b cosh b = 1), where its dynamic stiffness is infinite
CLAMPED_CLAMPED = sign_change_roots(lambda b: math.cos(b) * math.cosh(b) - 1, 45.0)
FREE_ROOTS_TO_60 = sign_change_roots(lambda b: 1 + math.cos(b) * math.cosh(b), 60.0)


@pytest.mark.parametrize("offset", [0.0, 1e-13, -1e-13, 1e-10, -1e-10, 1e-7, -1e-7])
def test_the_count_is_right_at_and_beside_the_clamped_clamped_poles_of_either_layout(offset):
    """roots_below at the poles of the whole member (cos b cosh b = 1) and of its two pieces (the split
    layout's, at those poles over the split ratio): the clamped-free count, from the textbook roots.

    Near a pole of one layout the count comes from the other (`_pole_distance` picks it): a wrong
    pick there reads an infinite or round-off-dominated stiffness.  Poles below b = 26 only: beyond,
    a clamped-clamped pole and a clamped-free root (cos b = +-sech b) come within round-off of each
    other (2 sech b / |sin b|: 5e-11 at 25, 8e-16 at 36), and no count can tell them apart."""
    from statespace.frequency_equation import _SPLIT, roots_below
    boundary = BoomBoundary("symmetric", root_mass_ratio=math.inf)
    poles = np.concatenate([CLAMPED_CLAMPED, CLAMPED_CLAMPED / _SPLIT, CLAMPED_CLAMPED / (1 - _SPLIT)])
    beta = poles[poles < 26.0] * (1 + offset)
    expected = np.searchsorted(FREE_ROOTS_TO_60, beta)
    np.testing.assert_array_equal(roots_below(beta, boundary), expected)


def test_counts_are_integers():
    """The count is a number of roots (used as an index by the solvers), whatever the input's type."""
    from statespace.frequency_equation import roots_below
    boundary = BoomBoundary("symmetric", root_mass_ratio=math.inf)
    for beta in (3.0, [3.0, 9.0], np.array([[3.0], [9.0]]), 5):
        count = roots_below(beta, boundary)
        assert np.issubdtype(np.asarray(count).dtype, np.integer)
        assert np.shape(count) == np.shape(beta)
    assert roots_below(5, boundary) == roots_below(5.0, boundary) == 2


def test_the_refinement_converges_superlinearly():
    """Anderson-Bjorck from the pi/4 grid's brackets: the first 40 roots of each ATS-D family, and of a
    heavy-tip and a light-hub boundary, to full precision within 8 rounds of determinant evaluations
    (both ends, then at most 6 rounds; measured: 5).  Bisection alone would need about 50; plain regula
    falsi converges linearly from one side."""
    import statespace.frequency_equation as fe
    from statespace import Satellite
    from statespace.modes import boom_boundary
    sat = Satellite.ats_d()
    boundaries = [boom_boundary(sat, family) for family in ("symmetric", "antisymmetric")]
    boundaries += [BoomBoundary("antisymmetric", root_inertia_ratio=2.0, tip_mass_ratio=50.0),
                   BoomBoundary("symmetric", root_mass_ratio=0.05, tip_mass_ratio=0.2)]
    original = fe.frequency_determinant
    for boundary in boundaries:
        rounds = []

        def counting(beta, b):
            rounds.append(np.size(beta))
            return original(beta, b)
        fe.frequency_determinant = counting
        try:
            roots = fe.family_roots(boundary, count=40)
        finally:
            fe.frequency_determinant = original
        assert len(rounds) <= 8, (boundary, rounds)
        # full precision: the determinant changes sign across one ulp at each root
        below, above = np.nextafter(roots, 0), np.nextafter(roots, np.inf)
        f_below, f_above = original(below, boundary), original(above, boundary)
        close = np.abs(f_below) < 1e-9 * np.abs(original(roots * 1.01, boundary)) + 1e-300
        assert np.all((np.sign(f_below) != np.sign(f_above)) | close)
