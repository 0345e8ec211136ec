"""Exact modes of general satellites (statespace.general_modes) against independent references.

References: the paper satellite's exact family roots (a different solver,
statespace.frequency_equation), closed-form cantilever limits (clamped-free
roots, the torsion equation kL tan kL = rho I_p L / I_tip, the cantilever's
modal effective masses 4 sigma_n^2 / beta_n^2), invariance under a rigid
rotation of the description, the multiplicities a symmetric cross must
have, and the finite-element model of statespace.general_finite_element.
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.spatial.transform import Rotation

from statespace import Satellite, natural_modes
from statespace.general_modes import count_modes_below, general_natural_modes
from statespace.general_satellite import Boom, GeneralSatellite, RigidBody

CLAMPED_FREE = np.array([1.8751040687119611, 4.6940911329741746, 7.8547574382376126,
                         10.995540734875467])


def moderate_paper_satellite():
    """A double-beam satellite with ordinary ratios (SI)."""
    return Satellite.from_si(body_mass=50.0, body_inertia=20.0, body_radius=0.5, boom_length=8.0,
                             boom_mass_per_length=0.3, boom_bending_stiffness=400.0, tip_mass=1.5)


def heavy_body():
    return RigidBody(mass=1e9, inertia=[1e9, 1e9, 1e9])


def cantilever(**boom):
    parameters = dict(root=[0.0, 0.0, 0.0], direction=[1.0, 0.0, 0.0], lateral=[0.0, 1.0, 0.0],
                      length=2.0, mass_per_length=0.5, bending_stiffness=[30.0, 30.0])
    parameters.update(boom)
    return GeneralSatellite(body=heavy_body(), booms=[Boom(**parameters)], units="SI")


def cross(torsion=True):
    """Four identical booms in the body x-y plane, with torsion and tip bodies."""
    booms = []
    for k in range(4):
        angle = k * math.pi / 2
        e = np.array([math.cos(angle), math.sin(angle), 0.0])
        booms.append(Boom(root=0.4 * e, direction=e, lateral=[0.0, 0.0, 1.0], length=5.0,
                          mass_per_length=0.2, bending_stiffness=[150.0, 90.0],
                          torsional_stiffness=60.0 if torsion else None,
                          polar_inertia_per_length=1e-3, tip_mass=0.3,
                          tip_inertia=[2e-3, 1e-3, 1e-3], name=f"sail_{k + 1}"))
    return GeneralSatellite(body=RigidBody(mass=40.0, inertia=[12.0, 12.0, 20.0]), booms=booms,
                            units="SI", name="sail cross")


def test_the_paper_satellite_gives_each_exact_root_twice():
    """In plane and out of plane (body inertia [Is, Is, Is]): the family solver's roots, each twice."""
    sat = moderate_paper_satellite()
    exact = natural_modes(sat, 8).omega_rad_s
    general = general_natural_modes(GeneralSatellite.from_satellite(sat), 16)
    np.testing.assert_allclose(general.omega_rad_s, np.repeat(exact, 2), rtol=1e-10)


def test_ats_d_in_the_general_schema():
    """Frisch's ATS-D (Table 1) through the general solver: its exact roots, twice each."""
    sat = Satellite.ats_d()
    exact = natural_modes(sat, 5).omega_rad_s
    general = general_natural_modes(GeneralSatellite.from_satellite(sat), 10)
    np.testing.assert_allclose(general.omega_rad_s, np.repeat(exact, 2), rtol=1e-10)


def test_cantilever_on_a_heavy_body_has_the_clamped_free_roots_in_both_planes():
    ei = (30.0, 70.0)
    sat = cantilever(bending_stiffness=list(ei))
    scale = [math.sqrt(e / (0.5 * 2.0**4)) for e in ei]
    expected = np.sort(np.concatenate([CLAMPED_FREE**2 * s for s in scale]))
    modes = general_natural_modes(sat, 6)
    np.testing.assert_allclose(modes.omega_rad_s, expected[:6], rtol=1e-8)


def test_torsion_of_a_cantilever_with_a_tip_inertia():
    """kL tan kL = rho I_p L / I_tip, k = omega sqrt(rho I_p / GJ); bending far stiffer."""
    length, rho_ip, gj, i_tip = 2.0, 4e-3, 5.0, 2e-3
    sat = cantilever(bending_stiffness=[1e7, 1e7], torsional_stiffness=gj,
                     polar_inertia_per_length=rho_ip, tip_inertia=[i_tip, i_tip / 2, i_tip / 2])
    ratio = rho_ip * length / i_tip
    roots = [brentq(lambda q: q * math.tan(q) - ratio, n * math.pi + 1e-12, n * math.pi + math.pi / 2 - 1e-12)
             for n in range(3)]
    expected = np.array(roots) / length * math.sqrt(gj / rho_ip)
    modes = general_natural_modes(sat, 3)
    assert expected[-1] < modes.omega_rad_s.max() * 1.0001
    np.testing.assert_allclose(modes.omega_rad_s, expected, rtol=1e-8)


def test_cantilever_effective_masses_are_the_closed_form_fractions():
    """Heavy body: the booms' participation tends to the cantilever's, 4 sigma_n^2 / beta_n^2 of rho L.

    sigma_n = (sinh b - sin b) / (cosh b + cos b): 61.3 %, 18.8 %, 6.5 %, 3.3 % of the boom's mass.
    """
    sat = cantilever(bending_stiffness=[30.0, 3e5])
    modes = general_natural_modes(sat, 4)
    b = CLAMPED_FREE
    sigma = (np.sinh(b) - np.sin(b)) / (np.cosh(b) + np.cos(b))
    fractions = 4 * sigma**2 / b**2
    boom_mass = 0.5 * 2.0
    # the four softest modes bend along a1 = y
    np.testing.assert_allclose(modes.effective_mass[:, 1] / boom_mass, fractions[:4], rtol=1e-6)
    np.testing.assert_allclose(modes.effective_mass[:, [0, 2]], 0.0, atol=1e-9 * boom_mass)


def test_a_rigid_rotation_of_the_description_leaves_every_frequency_unchanged():
    sat = cross()
    rotation = Rotation.from_euler("zyx", [0.3, -1.1, 0.7]).as_matrix()
    booms = [Boom(root=rotation @ b.root, direction=rotation @ b.axes[0], lateral=rotation @ b.axes[1],
                  length=b.length, mass_per_length=b.mass_per_length,
                  bending_stiffness=list(b.bending_stiffness), torsional_stiffness=b.torsional_stiffness,
                  polar_inertia_per_length=b.polar_inertia_per_length, tip_mass=b.tip_mass,
                  tip_inertia=np.asarray(b.tip_inertia), name=b.name) for b in sat.booms]
    turned = GeneralSatellite(body=RigidBody(mass=sat.body.mass,
                                             inertia=rotation @ np.asarray(sat.body.inertia) @ rotation.T),
                              booms=booms, units="SI")
    np.testing.assert_allclose(general_natural_modes(turned, 24).omega_rad_s,
                               general_natural_modes(sat, 24).omega_rad_s, rtol=1e-10)


def test_a_symmetric_cross_has_repeated_pairs_with_orthonormal_shapes():
    sat = cross()
    modes = general_natural_modes(sat, 30)
    omega = modes.omega_rad_s
    close = np.isclose(omega[1:], omega[:-1], rtol=1e-10)
    assert close.sum() >= 6, omega
    # every frequency of the cross is simple or double (the C4 symmetry has 1- and 2-dimensional irreps)
    for i in np.flatnonzero(close):
        assert not (i + 1 < close.size and close[i + 1])
    np.testing.assert_allclose(modes.generalized_mass(), np.eye(len(modes)), atol=1e-9)


def test_modes_are_mass_orthogonal_to_each_other_and_to_the_rigid_modes():
    """Orthogonality across different frequencies is not imposed by the normalization: a check."""
    sat = GeneralSatellite.from_mapping({
        "units": "SI", "body": {"mass": 30.0, "inertia": [[9.0, 0.5, 0.0], [0.5, 7.0, -0.3], [0.0, -0.3, 8.0]]},
        "boom": [
            {"root": [0.5, 0.1, 0.0], "direction": [1.0, 0.2, 0.1], "lateral": [0.0, 0.0, 1.0], "length": 4.0,
             "mass_per_length": 0.2, "bending_stiffness": [80.0, 50.0], "torsional_stiffness": 20.0,
             "polar_inertia_per_length": 1e-3, "tip_mass": 0.4, "tip_inertia": [3e-3, 2e-3, 2e-3]},
            {"root": [-0.4, 0.0, 0.3], "direction": [-1.0, 0.0, 0.5], "length": 6.0, "mass_per_length": 0.1,
             "bending_stiffness": 40.0},
            {"root": [0.0, 0.6, -0.2], "direction": [0.0, 1.0, -0.3], "length": 2.5, "mass_per_length": 0.3,
             "bending_stiffness": 120.0, "tip_mass": 1.0},
        ]})
    modes = general_natural_modes(sat, 15)
    gram = modes.generalized_mass()
    np.testing.assert_allclose(gram, np.eye(15), atol=1e-9)
    # no net momentum: a flexible mode is orthogonal to the rigid translations
    rigid = modes.rigid_body_modes
    for mode in range(len(modes)):
        momentum = modes._assembly.mass_product(
            modes.omega_rad_s[mode], modes._vectors[mode], 0.0, rigid._vectors[0])
        assert abs(momentum) < 1e-9


def test_count_below_midpoints_is_the_index():
    sat = cross()
    omega = general_natural_modes(sat, 12).omega_rad_s
    distinct = np.unique(np.round(omega, 9))
    for lower, upper in zip(distinct[:-1], distinct[1:]):
        below = np.count_nonzero(omega < upper - 1e-9 * upper)
        assert count_modes_below(sat, 0.5 * (lower + upper)) == 6 + below


def test_rigid_body_modes_are_mass_normalized():
    sat = cross()
    rigid = general_natural_modes(sat, 1).rigid_body_modes
    assert len(rigid) == 6
    np.testing.assert_allclose(rigid.generalized_mass(), np.eye(6), atol=1e-12)
    np.testing.assert_allclose(rigid.effective_mass[:3].sum(axis=0), sat.total_mass, rtol=1e-12)


@pytest.mark.parametrize("count", [0, -1, 2.5, True])
def test_a_bad_count_is_a_named_error(count):
    with pytest.raises(ValueError, match="count must be an integer"):
        general_natural_modes(cross(), count)


def test_stations_off_the_boom_are_refused():
    modes = general_natural_modes(cross(), 2)
    with pytest.raises(ValueError, match="stations x must lie on boom 'sail_1'"):
        modes[0].fields("sail_1", [6.0])
    with pytest.raises(ValueError, match="boom must be one of"):
        modes[0].fields("mast", [1.0])


def test_no_root_missed_or_doubled_up_to_100_modes():
    """The 100 lowest modes of the cross (pairs, torsion, tip bodies): each distinct frequency sits
    where the Wittrick-Williams count rises by exactly its multiplicity, and the count between
    neighbours equals the number of frequencies listed below (6 rigid modes included)."""
    from statespace.general_modes import _Assembly
    sat = cross()
    omega = general_natural_modes(sat, 100).omega_rad_s
    assert omega.size == 100 and np.all(np.diff(omega) >= 0)
    distinct, first = np.unique(omega, return_index=True)
    multiplicity = np.diff(np.append(first, omega.size))
    counts = _Assembly(sat).count(np.concatenate([distinct * (1 - 1e-9), distinct * (1 + 1e-9)]))
    below, above = counts[:distinct.size], counts[distinct.size:]
    np.testing.assert_array_equal(below, 6 + first)
    np.testing.assert_array_equal(above - below, multiplicity)
    assert multiplicity.max() == 2 and (multiplicity == 2).sum() >= 10


def test_paper_effective_masses_equal_the_general_solver_s_over_each_pair():
    """The family solver's effective mass and inertia (body mass or inertia times the hub motion, squared)
    against the general solver's on the same satellite, summed over each in-plane/out-of-plane pair
    (the pair's basis is arbitrary, its total in each direction is not: the in-plane copy carries
    the paper's value along y and about z, the out-of-plane copy along z and about y)."""
    sat = moderate_paper_satellite()
    paper = natural_modes(sat, 6)
    general = general_natural_modes(GeneralSatellite.from_satellite(sat), 12)
    mass = general.effective_mass.reshape(6, 2, 3).sum(axis=1)
    inertia = general.effective_inertia.reshape(6, 2, 3).sum(axis=1)
    for axis in (1, 2):
        np.testing.assert_allclose(mass[:, axis], paper.effective_mass, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(inertia[:, axis], paper.effective_inertia, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(mass[:, 0], 0.0, atol=1e-12)
    np.testing.assert_allclose(inertia[:, 0], 0.0, atol=1e-12)
    assert np.all(paper.effective_mass[1::2] == 0) and np.all(paper.effective_inertia[0::2] == 0)


def test_a_mode_count_beyond_the_memory_bound_is_refused_before_any_work():
    """20 torsion booms (MAX_BOOMS): an assembled order of 106, so at most 16e6 / 106^2 = 1423 modes."""
    import time
    from statespace.limits import MAX_GENERAL_MODE_WORK
    boom = cross().booms[0]
    booms = [Boom(root=boom.root, direction=boom.axes[0], lateral=boom.axes[1], length=boom.length,
                  mass_per_length=boom.mass_per_length, bending_stiffness=list(boom.bending_stiffness),
                  torsional_stiffness=boom.torsional_stiffness, polar_inertia_per_length=1e-3,
                  tip_mass=0.3, tip_inertia=[2e-3, 1e-3, 1e-3], name=f"b{k}") for k in range(20)]
    sat = GeneralSatellite(body=RigidBody(mass=40.0, inertia=[12.0, 12.0, 20.0]), booms=booms, units="SI")
    assert MAX_GENERAL_MODE_WORK // 106**2 == 1423
    start = time.perf_counter()
    with pytest.raises(ValueError, match=r"count must be an integer in \[1, 1423\] .* order 106"):
        general_natural_modes(sat, 1424)
    assert time.perf_counter() - start < 5.0


@pytest.mark.parametrize("offset", [0.0, 100.0, 1e3, 1e6])
def test_pairs_of_a_boom_far_off_the_centre_of_mass_all_come_out(offset):
    """One boom at (offset, 0, 0): every bending frequency is a pair (in and out of plane), split by
    round-off by up to ~1e-11 far off the centre of mass; each must come out twice, none lost
    (a 1e-12 window once lost one of the 124 rad/s pair).  Against the finite-element model."""
    from statespace.general_finite_element import general_finite_element_modes
    sat = GeneralSatellite(RigidBody(mass=50.0, inertia=[10.0, 10.0, 10.0]),
                           [Boom(root=[offset, 0, 0], direction=[1, 0, 0], length=5.0, mass_per_length=0.2,
                                 bending_stiffness=100.0)])
    modes = general_natural_modes(sat, 17)
    assert len(modes) == 17
    omega = modes.omega_rad_s
    np.testing.assert_allclose(omega[0:16:2], omega[1:16:2], rtol=1e-9)
    fe = general_finite_element_modes(sat, 16, elements_per_boom=200).omega_rad_s
    np.testing.assert_allclose(omega[:16], fe, rtol=1e-6)


@pytest.mark.parametrize("boom, match", [
    (dict(mass_per_length=1e-15, bending_stiffness=1e-13), "below 1e-10: beyond what the exact solver"),
    (dict(mass_per_length=1e-300, bending_stiffness=1e-300), "below 1e-10: beyond what the exact solver"),
])
def test_a_boom_too_light_for_the_solver_is_refused_by_name(boom, match):
    """A boom of 1e-16 of the satellite's mass came out with frequencies wrong by factors of 3 to 6."""
    sat = GeneralSatellite(RigidBody(mass=50.0, inertia=[10.0, 10.0, 10.0]),
                           [Boom(root=[0.5, 0, 0], direction=[1, 0, 0], length=5.0, name="whisker", **boom)])
    with pytest.raises(ValueError, match=f"boom 'whisker' .*{match}"):
        general_natural_modes(sat, 6)


def test_booms_too_far_apart_in_stiffness_are_refused_not_answered_wrongly():
    """A 1 mm stub (EI / L^3 = 1e11) beside a 10 m boom: the count flickers by round-off near each
    root; a named error, not a list of spurious roots."""
    sat = GeneralSatellite(RigidBody(mass=50.0, inertia=[10.0, 10.0, 10.0]), [
        Boom(root=[0.5, 0, 0], direction=[1, 0, 0], length=1e-3, mass_per_length=0.2, bending_stiffness=100.0),
        Boom(root=[-0.5, 0, 0], direction=[-1, 0, 0], length=10.0, mass_per_length=0.2, bending_stiffness=100.0)])
    with pytest.raises(ValueError, match="beyond what the exact solver resolves"):
        general_natural_modes(sat, 8)


@pytest.mark.parametrize("x", ["a", [1j], [[1.0, "b"]]])
def test_stations_that_are_not_numbers_are_refused_by_name(x):
    modes = general_natural_modes(cross(), 1)
    with pytest.raises(ValueError, match="stations x must be real numbers on boom 'sail_1'"):
        modes[0].fields("sail_1", x)


def test_repeated_roots_lost_to_round_off_are_a_named_error():
    """A 1 kg boom bending alike in both planes on a 1e8 kg body: its repeated roots' shapes are lost to
    round-off (the Gram matrix of an eigenspace is not positive definite); refused by name, not a bare
    LinAlgError from the Cholesky factorization."""
    sat = GeneralSatellite(body=RigidBody(mass=1e8, inertia=[1e8, 1e8, 1e8]), units="SI",
                           booms=[Boom(root=[0.0, 0.0, 0.0], direction=[1.0, 0.0, 0.0], lateral=[0.0, 1.0, 0.0],
                                       length=2.0, mass_per_length=0.5, bending_stiffness=[30.0, 30.0])])
    with pytest.raises(ValueError, match="beyond what the exact solver resolves"):
        general_natural_modes(sat, 20)
