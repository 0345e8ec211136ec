"""Mode shapes over the whole satellite: tests added for the mutants mutation testing left alive (docs/mutation.md).

Independent sources: the rigid-body modes by hand (translation
w = 1/sqrt(M), rotation w = u/sqrt(J), with M and J summed here from
Frisch's mass distribution), the kinematics of the model (a rigid body
does not bend; the boom root is clamped to it; boom 2 is boom 1 reflected
by the family's symmetry) and the orthogonality of natural modes with
respect to the mass (Rayleigh), checked by `generalized_mass`'s quadrature.
"""

import math

import numpy as np
import pytest

from statespace import Satellite, natural_modes
from statespace.modes import rigid_body_modes

SAT = Satellite.from_si(body_mass=20.0, body_inertia=4.0, body_radius=1.5, boom_length=12.0,
                        boom_mass_per_length=0.3, boom_bending_stiffness=150.0, tip_mass=2.5)
R, L0, RHO, TIP = 1.5, 12.0, 0.3, 2.5
M = 20.0 + 2 * (RHO * L0 + TIP)
J = 4.0 + 2 * (RHO * ((R + L0)**3 - R**3) / 3 + TIP * (R + L0)**2)
HALF = R + L0


def test_rigid_modes_by_hand():
    """Mode-level accessors of the rigid modes: w = 1/sqrt(M); w = u/sqrt(J), boom 2 the point reflection."""
    translation, rotation = rigid_body_modes(SAT)
    assert (translation.n, rotation.n) == (0, 0)
    np.testing.assert_allclose(rigid_body_modes(SAT).n, [0, 0])
    u = np.array([-HALF, -5.0, -R, 0.3, R, 7.0, HALF])
    z = np.array([0.0, 4.0, L0])
    np.testing.assert_allclose(translation.displacement(u), 1 / math.sqrt(M), rtol=1e-14)
    np.testing.assert_allclose(translation.slope(u), 0.0, atol=0)
    np.testing.assert_allclose(translation.curvature(u), 0.0, atol=0)
    np.testing.assert_allclose(translation.boom_displacement(z, boom=2), 1 / math.sqrt(M), rtol=1e-14)
    np.testing.assert_allclose(rotation.displacement(u), u / math.sqrt(J), rtol=1e-14)
    np.testing.assert_allclose(rotation.slope(u), 1 / math.sqrt(J), rtol=1e-14)
    np.testing.assert_allclose(rotation.curvature(u), 0.0, atol=0)
    np.testing.assert_allclose(rotation.boom_displacement(z), (R + z) / math.sqrt(J), rtol=1e-14)
    np.testing.assert_allclose(rotation.boom_displacement(z, boom=2), -(R + z) / math.sqrt(J), rtol=1e-14)
    for boom in (None, 1, 2):
        args = () if boom is None else (boom,)
        np.testing.assert_allclose(rotation.boom_curvature(z, *args), 0.0, atol=0)
        np.testing.assert_allclose(rotation.bending_moment(z, *args), 0.0, atol=0)


def test_default_boom_is_boom_1():
    """boom defaults to 1 (u = R + z), on a set and on one mode: the antisymmetric shapes tell the booms apart."""
    modes = natural_modes(SAT, 4)
    z = np.array([0.0, 3.0, L0])
    rotation = rigid_body_modes(SAT)
    np.testing.assert_allclose(rotation.boom_displacement(z)[1], (R + z) / math.sqrt(J), rtol=1e-14)
    np.testing.assert_array_equal(modes.boom_displacement(z), modes.displacement(R + z))
    np.testing.assert_array_equal(modes.boom_curvature(z), modes.curvature(R + z))
    np.testing.assert_array_equal(modes.bending_moment(z), SAT.boom_bending_stiffness * modes.curvature(R + z))
    for k in range(4):
        mode = modes[k]
        np.testing.assert_array_equal(mode.boom_displacement(z), modes.displacement(R + z)[k])
        np.testing.assert_array_equal(mode.boom_curvature(z), modes.curvature(R + z)[k])
        np.testing.assert_array_equal(mode.bending_moment(z), modes.bending_moment(z, 1)[k])
        np.testing.assert_array_equal(mode.displacement(-(R + z)), modes.displacement(-(R + z))[k])
        np.testing.assert_array_equal(mode.slope(R + z), modes.slope(R + z)[k])
        np.testing.assert_array_equal(mode.curvature(-(R + z)), modes.curvature(-(R + z))[k])


def test_the_body_does_not_bend_and_the_root_is_the_boom_root():
    """Curvature is 0 on the body (|u| < R) and, at u = +-R, the boom's root curvature (nonzero)."""
    modes = natural_modes(SAT, 4)
    np.testing.assert_array_equal(modes.curvature([-1.0, 0.0, 0.7]), 0.0)
    root = modes.boom_curvature([0.0])[:, 0]
    assert np.all(np.abs(root) > 0)
    np.testing.assert_array_equal(modes.curvature([R])[:, 0], root)
    np.testing.assert_array_equal(modes.curvature([-R])[:, 0], modes.boom_curvature([0.0], boom=2)[:, 0])
    # the body translates (symmetric) or rotates (antisymmetric) rigidly
    slope = modes.slope([-1.0, 0.0, 0.7])
    symmetric = modes.family == "symmetric"
    np.testing.assert_array_equal(slope[symmetric], 0.0)
    np.testing.assert_allclose(slope[~symmetric], modes.hub_rotation[~symmetric, None] * np.ones(3), rtol=1e-14)


def test_stations_off_the_satellite_are_refused_and_tips_clipped():
    modes = natural_modes(SAT, 2)
    for u in ([math.nan], [HALF * 1.01], [-HALF * 1.6], [math.inf]):
        with pytest.raises(ValueError, match="u must be in"):
            modes.displacement(u)
    for z in ([math.nan], [-0.1], [L0 * 1.01]):
        with pytest.raises(ValueError, match="z must be in"):
            modes.boom_displacement(z)
    np.testing.assert_array_equal(modes.displacement([HALF * (1 + 5e-13), -HALF * (1 + 5e-13)]),
                                  modes.displacement([HALF, -HALF]))


def test_joining_modes_of_two_satellites_is_refused():
    with pytest.raises(ValueError, match="^can only join modes of the same satellite$"):
        natural_modes(SAT, 1) + natural_modes(Satellite.ats_d(), 1)


def test_flexible_modes_are_mass_orthogonal_to_the_rigid_modes():
    """generalized_mass(other) uses `other`: the cross products vanish, each set's own is the identity."""
    flexible, rigid = natural_modes(SAT, 6), rigid_body_modes(SAT)
    np.testing.assert_allclose(flexible.generalized_mass(rigid), 0.0, atol=1e-12)
    np.testing.assert_allclose(rigid.generalized_mass(), np.eye(2), atol=1e-13)
    np.testing.assert_allclose(rigid.generalized_mass(flexible), 0.0, atol=1e-12)


def test_the_mode_count_is_named_in_its_message():
    with pytest.raises(ValueError, match=r"^count must be an integer in \[1, 10000\] \(number of flexible modes\), "
                                         r"got 0$"):
        natural_modes(SAT, 0)


def test_sign_convention_tip_of_boom_1_deflects_positively():
    """Each mode's sign: the tip of boom 1 deflects positively (200 modes of two satellites)."""
    for sat in (SAT, Satellite.ats_d()):
        assert np.all(natural_modes(sat, 200).tip_deflection > 0)


def test_sign_convention_where_the_tip_is_still():
    """A tip mass 1e9 times the boom's: the tips barely move (|w_tip| < 1e-8 of the shape), so the sign is
    set by the tip slope, positive; the modes are still mass-normalized and orthogonal."""
    heavy = Satellite.from_si(body_mass=20.0, body_inertia=4.0, body_radius=1.5, boom_length=12.0,
                              boom_mass_per_length=0.3, boom_bending_stiffness=150.0, tip_mass=0.3 * 12.0 * 1e9)
    modes = natural_modes(heavy, 6)
    tip = np.abs(modes.boom_displacement([L0])[:, 0])
    assert np.all(tip < 1e-8 * np.abs(modes.boom_displacement(np.linspace(0, L0, 50))).max(axis=1))
    assert np.all(modes.slope([HALF])[:, 0] > 0)
    np.testing.assert_allclose(modes.generalized_mass(), np.eye(6), atol=1e-9)


def test_a_satellite_that_is_not_one_is_named():
    with pytest.raises(ValueError, match="^satellite must be a statespace.Satellite, got str$"):
        natural_modes("ATS-D", 2)
    with pytest.raises(ValueError, match="^satellite must be a statespace.Satellite, got NoneType$"):
        natural_modes(None, 2)


def test_one_mode_passes_its_boom_on():
    """Mode.boom_curvature / bending_moment on boom 2: an antisymmetric mode bends boom 2 oppositely (Frisch 2)."""
    modes = natural_modes(SAT, 2)
    assert modes.family[1] == "antisymmetric"
    z = np.array([0.0, 3.0, 6.0])
    mode = modes[1]
    np.testing.assert_allclose(mode.boom_curvature(z, boom=2), -modes.boom_curvature(z)[1], rtol=1e-14)
    np.testing.assert_allclose(mode.bending_moment(z, boom=2), -modes.bending_moment(z)[1], rtol=1e-14)
    assert np.all(np.abs(mode.bending_moment(z[:2])) > 0)


@pytest.mark.parametrize("failure", ["linalg", "nan", "zero"])
def test_a_breakdown_of_the_root_solver_is_a_named_error(monkeypatch, failure):
    """No satellite is known that makes the exact solver break down, so the breakdown is forced:
    a LinAlgError, or non-finite or non-positive roots, must become a ValueError naming the ratios."""
    import statespace.modes as modes_module

    def broken(boundaries, count):
        if failure == "linalg":
            raise np.linalg.LinAlgError("Singular matrix")
        value = np.nan if failure == "nan" else 0.0
        return np.full(count, value), np.array(["symmetric"] * count, dtype=object)

    monkeypatch.setattr(modes_module, "_lowest_roots", broken)
    reason = "Singular matrix" if failure == "linalg" else "non-finite or non-positive roots"
    with pytest.raises(ValueError) as raised:
        modes_module.natural_modes(Satellite.ats_d(), 3)
    message = str(raised.value)
    assert message.startswith(f"the exact solver broke down ({reason}) for the ratios of this satellite (")
    assert "symmetric family, tip mass ratio" in message and "; antisymmetric family" in message
    assert message.endswith("they are beyond what it resolves")
