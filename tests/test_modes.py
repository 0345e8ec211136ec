"""Exact natural modes of ATS-D and of general satellites.

Independent sources: Frisch (1968) Table 2 (to about 1%, see
shared/docs/model.md: the paper's 1968 roots run high); the boundary
conditions written in the paper's cosh/sinh/cos/sin basis and solved in
50-digit arithmetic (mpmath); mass-orthogonality, an invariant of any exact
set of modes, evaluated by quadrature.
"""

import math

import mpmath
import numpy as np
import pytest

from statespace import Satellite, natural_modes, rigid_body_modes
from statespace.mode_shapes import shape_derivatives
from statespace.modes import boom_boundary
from statespace.paper import TABLE_2   # Frisch (1968) Table 2, as printed



def test_ats_d_against_table_2():
    modes = natural_modes(Satellite.ats_d(), 10)
    for mode, (n, family, lam, omega, period) in zip(modes, TABLE_2):
        assert (mode.n, mode.family) == (n, family)
        assert mode.lambda_L0 == pytest.approx(lam, rel=0.01)
        # omega ~ lambda^2: the 1% in lambda is 2% in omega and period
        assert mode.omega_rad_s == pytest.approx(omega, rel=0.02)
        assert mode.period_s == pytest.approx(period, rel=0.02)


def paper_basis_determinant(beta, boundary):
    """det of the boundary conditions in the paper's basis (cosh, sinh, cos, sin), mpmath."""
    b = mpmath.mpf(beta)

    def derivs(x):
        ch, sh, c, s = mpmath.cosh(b * x), mpmath.sinh(b * x), mpmath.cos(b * x), mpmath.sin(b * x)
        # d^k/dxi^k of (cosh, sinh, cos, sin), k = 0..3
        return [[ch, sh, c, s], [b * sh, b * ch, -b * s, b * c],
                [b**2 * ch, b**2 * sh, -b**2 * c, -b**2 * s],
                [b**3 * sh, b**3 * ch, b**3 * s, -b**3 * c]]

    r0, r1 = derivs(0), derivs(1)
    mu_t = mpmath.mpf(boundary.tip_mass_ratio)
    if boundary.family == "symmetric":
        mu_s = mpmath.mpf(boundary.root_mass_ratio)
        root = [r0[1], [r0[3][j] - mu_s * b**4 * r0[0][j] for j in range(4)]]
    else:
        r, iota = mpmath.mpf(boundary.radius_ratio), mpmath.mpf(boundary.root_inertia_ratio)
        root = [[r0[0][j] - r * r0[1][j] for j in range(4)],
                [r * r0[3][j] - r0[2][j] - iota * b**4 * r0[1][j] for j in range(4)]]
    tip = [r1[2], [r1[3][j] + mu_t * b**4 * r1[0][j] for j in range(4)]]
    return mpmath.det(mpmath.matrix(root + tip))


def extended_precision_root(boundary, beta):
    """The root of `paper_basis_determinant` next to `beta`, good to 30+ digits, checked.

    The paper's basis cancels terms growing like e^beta, losing about
    beta / ln 10 digits: at a fixed 50 digits the determinant is exactly 0
    at the double-precision roots from mode ~25 on, and findroot returns its
    start unchanged (a check that could not fail).  So the precision is 40
    digits above that loss, the determinant must change sign within 1e-25
    of the root, and a solve 30 digits higher must agree to 1e-30.
    """
    digits = 40 + math.ceil(beta / math.log(10))
    roots = []
    for dps in (digits, digits + 30):
        with mpmath.workdps(dps):
            def det(x):
                return paper_basis_determinant(x, boundary)
            root = mpmath.findroot(det, mpmath.mpf(beta), verify=False)
            delta = abs(root) * mpmath.mpf(10) ** -25
            assert det(root - delta) * det(root + delta) < 0, (boundary.family, beta, dps)
            roots.append(root)
    with mpmath.workdps(digits + 30):
        assert abs(roots[0] / roots[1] - 1) < mpmath.mpf(10) ** -30, (boundary.family, beta)
    return float(roots[1])


@pytest.mark.parametrize("family", ["symmetric", "antisymmetric"])
def test_high_modes_exact_in_extended_precision(family):
    """Modes 1 to 10, 50 and 100 of each family solve the paper-basis equation (1e-14).

    (Table 2 agrees only to 1 %, the paper's own deviation: modes 1-10 are
    checked here.)"""
    sat = Satellite.ats_d()
    modes = natural_modes(sat, 200)
    boundary = boom_boundary(sat, family)
    roots = modes.lambda_L0[modes.family == family]
    assert roots.size >= 100
    for k in (*range(1, 11), 50, 100):
        beta = roots[k - 1]
        assert beta == pytest.approx(extended_precision_root(boundary, beta), rel=1e-14), k


def test_mass_orthonormality_with_rigid_modes():
    """Flexible and rigid modes are mass-orthonormal (hub and tips included) to 1e-10."""
    for sat in (Satellite.ats_d(),
                Satellite(body_mass=5.0, body_inertia=0.0, body_radius=3.0, boom_length=40.0,
                          boom_mass_per_length=0.2, boom_bending_stiffness=1e4, tip_mass=0.0),
                Satellite(body_mass=0.0, body_inertia=40.0, body_radius=0.0, boom_length=7.0,
                          boom_mass_per_length=1.5, boom_bending_stiffness=50.0, tip_mass=30.0,
                          units="SI")):
        modes = rigid_body_modes(sat) + natural_modes(sat, 30)
        gram = modes.generalized_mass()
        np.testing.assert_allclose(gram, np.eye(len(modes)), atol=1e-10)


def test_rigid_modes_by_hand():
    sat = Satellite.ats_d()
    rigid = rigid_body_modes(sat)
    assert rigid.hub_translation[0] == pytest.approx(1 / math.sqrt(sat.total_mass), rel=1e-15)
    assert rigid.hub_rotation[1] == pytest.approx(1 / math.sqrt(sat.total_inertia), rel=1e-15)
    tip = sat.body_radius + sat.boom_length
    np.testing.assert_allclose(rigid.displacement([-tip, 0.0, tip])[1],
                               np.array([-tip, 0.0, tip]) / math.sqrt(sat.total_inertia))
    np.testing.assert_array_equal(rigid.omega_rad_s, [0.0, 0.0])


def test_shapes_satisfy_the_boundary_conditions():
    """Tip: zero moment, shear balances the tip mass; root: the family's body equations."""
    sat = Satellite.ats_d()
    modes = natural_modes(sat, 12)
    l0, ei = sat.boom_length, sat.boom_bending_stiffness
    for mode in modes:
        w2 = mode.omega_rad_s**2
        lam = mode.lambda_L0 / l0
        coefficients = modes._coefficients[mode.n - 1:mode.n]
        def y(order, xi):
            return shape_derivatives([mode.lambda_L0], coefficients, [xi], order)[0, 0] * lam**order
        scale = abs(ei * y(3, 0.0)) + abs(ei * y(2, 0.0)) + 1e-30
        assert abs(ei * y(2, 1.0)) < 1e-10 * scale
        assert ei * y(3, 1.0) == pytest.approx(-sat.tip_mass * w2 * y(0, 1.0), rel=1e-9)
        if mode.family == "symmetric":
            assert abs(y(1, 0.0)) < 1e-10 * abs(y(0, 0.0))
            assert ei * y(3, 0.0) == pytest.approx(0.5 * sat.body_mass * w2 * y(0, 0.0), rel=1e-8)
        else:
            assert y(0, 0.0) == pytest.approx(sat.body_radius * y(1, 0.0), rel=1e-9)
            moment = ei * y(2, 0.0) - sat.body_radius * ei * y(3, 0.0)
            assert moment == pytest.approx(-0.5 * sat.body_inertia * w2 * y(1, 0.0), rel=1e-8)


def test_reflection_to_boom_2_and_continuity_over_the_body():
    sat = Satellite.ats_d()
    modes = natural_modes(sat, 6)
    z = np.linspace(0, sat.boom_length, 9)
    sign = np.where(modes.family == "symmetric", 1.0, -1.0)[:, None]
    np.testing.assert_allclose(modes.boom_displacement(z, 2), sign * modes.boom_displacement(z, 1))
    np.testing.assert_allclose(modes.displacement(-(sat.body_radius + z)), modes.boom_displacement(z, 2))
    r = sat.body_radius
    eps = 1e-9
    np.testing.assert_allclose(modes.displacement([r - eps]), modes.displacement([r]), atol=1e-9)
    np.testing.assert_allclose(modes.slope([-r + eps]), modes.slope([-r]), atol=1e-9)


def test_paper_observations_on_ats_d():
    """Frisch section 6: peak curvature at the root for every mode but the first
    antisymmetric, whose peak is about 45 ft out at about 1.5 times the root value;
    body almost still in inertial space in every mode but the first symmetric."""
    sat = Satellite.ats_d()
    modes = natural_modes(sat, 10)
    z = np.linspace(0, sat.boom_length, 4001)
    kappa = np.abs(modes.boom_curvature(z))
    peak_at = z[np.argmax(kappa, axis=1)]
    ratio = kappa.max(axis=1) / kappa[:, 0]
    for mode in modes:
        if mode.n == 2:
            assert 35 < peak_at[1] < 55
            assert 1.3 < ratio[1] < 1.7
        else:
            assert peak_at[mode.n - 1] == 0.0
    peak = np.abs(modes.boom_displacement(z)).max(axis=1)
    tips, hub = np.abs(modes.tip_deflection), np.abs(modes.hub_translation)
    assert tips[0] == pytest.approx(peak[0])          # mode 1 swings the tips most
    assert np.all(tips[1:] < 0.1 * peak[1:]) and np.all(hub[1:] < 0.1 * peak[1:])
    # the first three antisymmetric modes rotate the body significantly
    rotation = np.abs(modes.hub_rotation) * sat.boom_length
    assert np.all(rotation[[1, 3, 5]] > peak[[1, 3, 5]])
    assert np.all(rotation[[7, 9]] < peak[[7, 9]])


@pytest.mark.parametrize("count", [0, -3, 1.5, True, "4", None])
def test_bad_mode_count(count):
    with pytest.raises(ValueError, match="count"):
        natural_modes(Satellite.ats_d(), count)


def test_bad_stations():
    modes = natural_modes(Satellite.ats_d(), 2)
    with pytest.raises(ValueError, match="z must be in"):
        modes.boom_displacement([-1.0])
    with pytest.raises(ValueError, match="u must be in"):
        modes.displacement([1e4])
    with pytest.raises(ValueError, match="boom must be 1 or 2"):
        modes.bending_moment([0.0], boom=3)


def test_modes_in_frequency_order_across_families():
    # a satellite whose lowest modes are not alternating: heavy hub inertia,
    # no hub mass
    sat = Satellite(body_mass=0.0, body_inertia=1e6, body_radius=0.5, boom_length=10.0,
                    boom_mass_per_length=1.0, boom_bending_stiffness=100.0, tip_mass=0.0, units="SI")
    modes = natural_modes(sat, 20)
    assert np.all(np.diff(modes.lambda_L0) > 0)
    families = list(modes.family)
    assert families[:2] == ["antisymmetric", "symmetric"]  # clamped-free 1.875 < guided-free 2.365
    assert families.count("symmetric") + families.count("antisymmetric") == 20
