"""The batched exact solver (statespace.batch_modes) against the scalar one, and by hand.

The batch must reproduce `natural_modes` per satellite (families identical,
roots to 1e-13, coefficients to 1e-10, omega to 1e-12); its vectorized
Wittrick-Williams count must equal `roots_below` point for point, also next
to roots and next to the clamped-clamped poles of both layouts; and one
limiting case is checked against the classical beam equation solved here
independently.
"""

import dataclasses
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from statespace import Satellite, natural_modes
from statespace.batch_modes import (
    _RATIO_NAMES, _cell_roots, _lowest_roots, _negative_pivots, _normalized_coefficients, _null_vectors,
    batch_family_roots, batch_natural_modes, batch_roots_below)
from statespace.frequency_equation import (
    _SPLIT, BoomBoundary, boundary_matrix, family_roots, roots_below)
from statespace.limits import MAX_MODE_SET
from statespace.modes import _normalized_coefficients as scalar_normalized_coefficients
from statespace.modes import boom_boundary

FAMILIES = ("symmetric", "antisymmetric")
INF = math.inf


def dispersed(number, seed):
    """ATS-D with EI, rho, tip mass within +-10 % and body inertia within +-5 % (uniform)."""
    rng = np.random.default_rng(seed)
    base = Satellite.ats_d()
    factors = rng.uniform([0.9, 0.9, 0.9, 0.95], [1.1, 1.1, 1.1, 1.05], size=(number, 4))
    return [dataclasses.replace(base, boom_bending_stiffness=base.boom_bending_stiffness * f[0],
                                boom_mass_per_length=base.boom_mass_per_length * f[1],
                                tip_mass=base.tip_mass * f[2], body_inertia=base.body_inertia * f[3])
            for f in factors]


def other_shapes():
    ats = Satellite.ats_d()
    return [
        Satellite.from_si(body_mass=300.0, body_inertia=40.0, body_radius=0.8, boom_length=30.0,
                          boom_mass_per_length=0.12, boom_bending_stiffness=900.0, tip_mass=2.0, name="SI"),
        dataclasses.replace(ats, body_mass=0.05, body_inertia=0.02, name="light hub"),
        dataclasses.replace(ats, tip_mass=40 * ats.boom_mass, name="heavy tip"),
        dataclasses.replace(ats, tip_mass=0.0, name="no tip mass"),
        dataclasses.replace(ats, body_radius=0.0, name="no body radius"),
        Satellite(body_mass=0.0, body_inertia=0.0, body_radius=0.0, boom_length=10.0,
                  boom_mass_per_length=2.0, boom_bending_stiffness=300.0, tip_mass=0.0, name="free beam"),
    ]


def ratios_of(satellites):
    boundaries = [boom_boundary(s, "symmetric") for s in satellites]
    return tuple(np.array([getattr(b, name) for b in boundaries]) for name in _RATIO_NAMES)


def assert_same_modes(batch, reference):
    assert batch.satellite is reference.satellite
    np.testing.assert_array_equal(batch.n, reference.n)
    assert list(batch.family) == list(reference.family)
    np.testing.assert_allclose(batch.lambda_L0, reference.lambda_L0, rtol=1e-13, atol=0)
    np.testing.assert_allclose(batch.omega_rad_s, reference.omega_rad_s, rtol=1e-12, atol=0)
    np.testing.assert_allclose(batch._coefficients, reference._coefficients, rtol=0, atol=1e-10)


# -- equal to natural_modes -----------------------------------------------------------------

@pytest.mark.parametrize("count", [1, 2, 20, 41])
def test_batch_equals_natural_modes(count):
    satellites = dispersed(50, seed=count) + other_shapes()
    results = batch_natural_modes(satellites, count)
    assert len(results) == len(satellites)
    for satellite, modes in zip(satellites, results):
        assert_same_modes(modes, natural_modes(satellite, count))


def test_vectorized_path_is_taken():
    """The comparison above is of the vectorized solver, not of its scalar fallback."""
    satellites = dispersed(20, seed=7) + other_shapes()
    _, _, ok = _lowest_roots(ratios_of(satellites), 20)
    assert ok.all()


def test_fallback_to_natural_modes_off_the_vectorized_path():
    """A first root below the first grid point (tips of 1e4 boom masses on a heavy hub): scalar solver."""
    ats = Satellite.ats_d()
    low = dataclasses.replace(ats, tip_mass=1e4 * ats.boom_mass, body_mass=1e6 * ats.boom_mass, name="low root")
    satellites = dispersed(3, seed=5) + [low]
    _, _, ok = _lowest_roots(ratios_of(satellites), 10)
    np.testing.assert_array_equal(ok, [True, True, True, False])
    for satellite, modes in zip(satellites, batch_natural_modes(satellites, 10)):
        assert_same_modes(modes, natural_modes(satellite, 10))


def test_mixed_units_and_order_preserved():
    si = Satellite.ats_d().to_si()
    satellites = [Satellite.ats_d(), si, Satellite.ats_d()]
    results = batch_natural_modes(satellites, 6)
    assert [r.satellite for r in results] == satellites
    # the same satellite in other units: the same roots, the same frequencies
    np.testing.assert_allclose(results[1].lambda_L0, results[0].lambda_L0, rtol=1e-12)
    np.testing.assert_allclose(results[1].omega_rad_s, results[0].omega_rad_s, rtol=1e-12)


def test_closely_spaced_roots_each_found_once():
    """A very heavy, very stiff hub: each symmetric root lies within 1e-9 of an antisymmetric one.

    Every root is reported once, in the order and family of natural_modes.
    """
    ats = Satellite.ats_d()
    heavy = dataclasses.replace(ats, body_mass=1e8 * ats.boom_mass, body_inertia=1e8 * ats.boom_mass
                                * ats.boom_length**2, body_radius=0.0, tip_mass=0.3 * ats.boom_mass)
    modes = batch_natural_modes([heavy, ats], 30)[0]
    reference = natural_modes(heavy, 30)
    assert_same_modes(modes, reference)
    pairs = modes.lambda_L0.reshape(-1, 2)
    assert np.all(np.diff(pairs, axis=1) < 1e-6 * pairs[:, :1])      # the pairs are close
    assert np.all(np.diff(modes.lambda_L0) > 0)                        # and none repeated


@pytest.mark.parametrize("family", FAMILIES)
def test_isolation_of_many_roots_in_one_cell(family):
    """Cells holding up to a dozen roots are split until each holds one, per satellite."""
    satellites = dispersed(5, seed=11) + other_shapes()[:3]
    ratios = ratios_of(satellites)
    grid = np.array([0.3 * np.pi / 4, 9.1, 40.3])      # 0.24 .. 40: up to 13 roots a cell
    counts = batch_roots_below(grid, family, *ratios)
    assert counts[:, 0].max() == 0 and np.diff(counts, axis=1).max() > 5
    owner, index, roots, ok = _cell_roots(family, ratios, grid, counts, np.full(len(satellites), 2))
    assert ok.all()
    for i, ratio in enumerate(zip(*ratios)):
        expected = family_roots(BoomBoundary(family, *ratio), upper=40.3)
        mine = roots[owner == i][np.argsort(index[owner == i])]
        np.testing.assert_array_equal(np.sort(index[owner == i]), np.arange(expected.size))
        np.testing.assert_allclose(mine, expected, rtol=1e-13)


# -- the vectorized count -------------------------------------------------------------------

def random_ratios(rng, number):
    """Wide ranges, with exact zeros, as tests/test_root_counting.py draws them."""
    def draw(low, high):
        values = 10 ** rng.uniform(low, high, number)
        values[rng.random(number) < 0.15] = 0.0
        return values
    return draw(-3, 3), draw(-3, 3), draw(-3, 3), np.where(rng.random(number) < 0.2, 0.0,
                                                           rng.uniform(0, 2, number))


def clamped_clamped_roots(upper):
    """Roots of cos b cosh b = 1 below `upper` (the poles of one member)."""
    roots = [brentq(lambda b: math.cos(b) - 1 / math.cosh(b), (k + 0.5) * math.pi - 0.5,
                    (k + 0.5) * math.pi + 0.5, xtol=1e-15) for k in range(1, int(upper / math.pi) + 1)]
    return np.array(roots)


@pytest.mark.parametrize("family", FAMILIES)
def test_count_equals_roots_below(family):
    rng = np.random.default_rng(5 if family == "symmetric" else 6)
    number = 30
    ratios = random_ratios(rng, number)
    ratios = tuple(np.concatenate([r, d]) for r, d in zip(ratios, ratios_of(dispersed(10, seed=3))))
    number = ratios[0].size
    poles = clamped_clamped_roots(60.0)
    # the poles of the two-member layout: of split * beta and (1 - split) * beta
    poles = np.concatenate([poles, poles / _SPLIT, poles / (1 - _SPLIT)])
    poles = poles[poles < 60.0]
    columns = [rng.uniform(1e-3, 60.0, (number, 40)),
               np.broadcast_to(np.concatenate([poles * (1 - 1e-12), poles, poles * (1 + 1e-9)]),
                               (number, 3 * poles.size))]
    near_roots = []
    for i in range(number):
        roots = family_roots(BoomBoundary(family, *(r[i] for r in ratios)), count=12)
        # 1e-12 from a root the last pivot is at round-off: only the eigvalsh fallback gets it right
        offsets = np.array([-1e-6, -1e-9, -1e-12, 1e-12, 1e-9, 1e-6])
        near_roots.append((roots[:, None] * (1 + offsets)).ravel())
    columns.append(np.array(near_roots))
    beta = np.concatenate(columns, axis=1)
    counts = batch_roots_below(beta, family, *ratios)
    for i in range(number):
        expected = roots_below(beta[i], BoomBoundary(family, *(r[i] for r in ratios)))
        np.testing.assert_array_equal(counts[i], expected, err_msg=f"satellite {i}")
    # and the counts are right: k roots just below root k, k + 1 just above
    near = counts[:, -72:].reshape(number, 12, 6)
    np.testing.assert_array_equal(near[:, :, :3], np.broadcast_to(np.arange(12)[:, None], (number, 12, 3)))
    np.testing.assert_array_equal(near[:, :, 3:], np.broadcast_to(np.arange(1, 13)[:, None], (number, 12, 3)))
    # one grid shared by every satellite: the same counts
    grid = np.sort(rng.uniform(1e-3, 60.0, 50))
    shared = batch_roots_below(grid, family, *ratios)
    np.testing.assert_array_equal(shared, batch_roots_below(np.broadcast_to(grid, (number, 50)), family,
                                                            *ratios))
    for i in range(0, number, 7):
        np.testing.assert_array_equal(shared[i], roots_below(grid, BoomBoundary(family,
                                                                                *(r[i] for r in ratios))))


def test_ldlt_count_equals_eigenvalue_count_where_trusted():
    rng = np.random.default_rng(9)
    for size in (1, 3, 5):
        a = rng.normal(size=(4000, size, size)) * 10 ** rng.uniform(-3, 3, (4000, 1, 1))
        a = a + np.swapaxes(a, -1, -2)
        count, doubtful = _negative_pivots(a)
        exact = np.count_nonzero(np.linalg.eigvalsh(a) < 0, axis=-1)
        np.testing.assert_array_equal(count[~doubtful], exact[~doubtful])
        assert doubtful.mean() < 0.5
    # a zero pivot is never trusted
    singular = np.array([[[0.0, 1.0], [1.0, 0.0]]])
    assert _negative_pivots(singular)[1][0]


# -- the roots of one family ----------------------------------------------------------------

@pytest.mark.parametrize("family", FAMILIES)
def test_batch_family_roots_equals_family_roots(family):
    rng = np.random.default_rng(12)
    ratios = random_ratios(rng, 25)
    # infinite ratios (clamped root, pinned tip) go to the scalar solver
    ratios = tuple(np.concatenate([r, extra]) for r, extra in
                   zip(ratios, ([INF, 0.0, INF], [INF, INF, 1.0], [INF, INF, 1.0], [0.0, 0.3, 0.1])))
    roots = batch_family_roots(family, *ratios, count=15)
    assert roots.shape == (28, 15)
    for i in range(28):
        expected = family_roots(BoomBoundary(family, *(r[i] for r in ratios)), count=15)
        np.testing.assert_allclose(roots[i], expected, rtol=1e-13, atol=0)


def test_batch_family_roots_checks_its_arguments():
    with pytest.raises(ValueError, match="family must be one of"):
        batch_family_roots("torsion", [1.0], [1.0], [1.0], [0.1], count=3)
    with pytest.raises(ValueError, match="tip_mass_ratio must be in"):
        batch_family_roots("symmetric", [-1.0], [1.0], [1.0], [0.1], count=3)
    with pytest.raises(ValueError, match="radius_ratio must be finite"):
        batch_family_roots("antisymmetric", [1.0], [1.0], [1.0], [INF], count=3)
    with pytest.raises(ValueError, match="count must be an integer"):
        batch_family_roots("symmetric", [1.0], [1.0], [1.0], [0.1], count=0)
    with pytest.raises(ValueError, match="finite ratios only"):
        batch_roots_below([1.0], "symmetric", [INF], [1.0], [1.0], [0.1])


# -- the shapes -----------------------------------------------------------------------------

def test_vectorized_coefficients_equal_the_scalar_ones():
    satellites = dispersed(6, seed=4) + other_shapes()
    beta, symmetric = [], []
    for satellite in satellites:
        modes = natural_modes(satellite, 12)
        beta.append(modes.lambda_L0)
        symmetric.append(modes.family == "symmetric")
    beta, symmetric = np.concatenate(beta), np.concatenate(symmetric).astype(bool)
    owner = np.repeat(np.arange(len(satellites)), 12)
    props = {name: np.array([getattr(s, name) for s in satellites])[owner]
             for name in ("boom_mass", "tip_mass", "body_mass", "body_inertia", "boom_length")}
    ratios = tuple(r[owner] for r in ratios_of(satellites))
    mine = _normalized_coefficients(beta, symmetric, ratios, **props)
    for i, satellite in enumerate(satellites):
        for family in FAMILIES:
            mask = (owner == i) & (symmetric == (family == "symmetric"))
            expected = scalar_normalized_coefficients(satellite, family, beta[mask])
            np.testing.assert_allclose(mine[mask], expected, rtol=0, atol=1e-12)


def test_null_vectors_match_the_svd():
    rng = np.random.default_rng(2)
    a = rng.normal(size=(500, 4, 4))
    u, s, vh = np.linalg.svd(a)
    s[:, -1] = 0.0
    singular = (u * s[:, None, :]) @ vh
    singular /= np.linalg.norm(singular, axis=-1, keepdims=True)
    mine = _null_vectors(singular)
    reference = np.linalg.svd(singular)[2][:, -1, :]
    sign = np.sign(np.sum(mine * reference, axis=1))[:, None]
    np.testing.assert_allclose(mine * sign, reference, atol=1e-11)
    # boundary matrices at the roots of ATS-D
    boundary = boom_boundary(Satellite.ats_d(), "antisymmetric")
    roots = family_roots(boundary, count=30)
    matrices = boundary_matrix(roots, boundary)
    mine, reference = _null_vectors(matrices), np.linalg.svd(matrices)[2][:, -1, :]
    sign = np.sign(np.sum(mine * reference, axis=1))[:, None]
    np.testing.assert_allclose(mine * sign, reference, atol=1e-13)


# -- errors ---------------------------------------------------------------------------------

def refused_satellite():
    """Body and tips of 1e14 boom masses: the first root lies below what the exact solver resolves."""
    ats = Satellite.ats_d()
    return dataclasses.replace(ats, tip_mass=1e14 * ats.boom_mass, body_mass=1e14 * ats.boom_mass,
                               name="refused")


def test_errors_return_keeps_the_good_satellites():
    good = dispersed(4, seed=8)
    bad = refused_satellite()
    with pytest.raises(ValueError) as scalar:
        natural_modes(bad, 5)
    results = batch_natural_modes([good[0], bad, good[1], "not a satellite", good[2]], 5, errors="return")
    assert isinstance(results[1], ValueError) and str(results[1]) == str(scalar.value)
    assert isinstance(results[3], ValueError) and "must be a statespace.Satellite" in str(results[3])
    for index, satellite in ((0, good[0]), (2, good[1]), (4, good[2])):
        assert_same_modes(results[index], natural_modes(satellite, 5))


def test_errors_raise_raises_the_first_error():
    good = dispersed(2, seed=8)
    bad = refused_satellite()
    with pytest.raises(ValueError) as scalar:
        natural_modes(bad, 5)
    with pytest.raises(ValueError) as batch:
        batch_natural_modes([good[0], bad, good[1]], 5)
    assert str(batch.value) == str(scalar.value)
    with pytest.raises(ValueError, match="must be a statespace.Satellite, got int"):
        batch_natural_modes([good[0], 3, bad], 5)


def test_all_satellites_refused():
    results = batch_natural_modes([refused_satellite(), refused_satellite()], 3, errors="return")
    assert all(isinstance(r, ValueError) and "below lambda*L0 = 0.001" in str(r) for r in results)


@pytest.mark.parametrize("kwargs, message", [
    (dict(count=0), r"count must be an integer in \[1, 10000\]"),
    (dict(count=MAX_MODE_SET + 1), r"count must be an integer in \[1, 10000\]"),
    (dict(count=2.0), "count must be an integer"),
    (dict(count=True), "count must be an integer"),
    (dict(count=3, errors="ignore"), "errors must be one of"),
    (dict(count=3, satellites=[]), "satellites must be a non-empty sequence"),
    (dict(count=3, satellites=Satellite.ats_d()), "satellites must be a sequence"),
    (dict(count=3, satellites=None), "satellites must be a sequence"),
    (dict(count=3, satellites="ats-d"), "satellites must be a sequence"),
])
def test_argument_validation(kwargs, message):
    kwargs.setdefault("satellites", [Satellite.ats_d()])
    with pytest.raises(ValueError, match=message):
        batch_natural_modes(**kwargs)


# -- by hand --------------------------------------------------------------------------------

def test_heavy_body_no_tip_is_a_clamped_free_cantilever():
    """Body mass and inertia 1e9 boom masses, no tip, no radius: both families clamped-free.

    cos b cosh b = -1 (Blevins Table 8-1), solved here with brentq: 1.87510407,
    4.69409113, 7.85475744, ...; the body's finite mass moves each root by
    about 1 / mu, 1e-9 relative.
    """
    ats = Satellite.ats_d()
    heavy = dataclasses.replace(ats, body_mass=1e9 * ats.boom_mass, body_radius=0.0, tip_mass=0.0,
                                body_inertia=1e9 * ats.boom_mass * ats.boom_length**2)
    _, _, ok = _lowest_roots(ratios_of([heavy]), 8)
    assert ok.all()                                   # the vectorized path, not the fallback
    modes = batch_natural_modes([heavy], 8)[0]
    cantilever = [brentq(lambda b: math.cos(b) + 1 / math.cosh(b), (k - 0.5) * math.pi - 1,
                         (k - 0.5) * math.pi + 1, xtol=1e-15) for k in range(1, 5)]
    np.testing.assert_allclose(cantilever[0], 1.87510407, atol=1e-8)
    np.testing.assert_allclose(modes.lambda_L0, np.repeat(cantilever, 2), rtol=1e-8)
    # one root of each family in each pair (which is the lower depends on the hub's 1e-9)
    assert all(set(pair) == set(FAMILIES) for pair in modes.family.reshape(-1, 2))
    # omega = beta^2 sqrt(EI / rho) / L0^2
    omega = np.repeat(cantilever, 2)**2 * math.sqrt(ats.boom_bending_stiffness / ats.boom_mass_per_length) \
        / ats.boom_length**2
    np.testing.assert_allclose(modes.omega_rad_s, omega, rtol=2e-8)
