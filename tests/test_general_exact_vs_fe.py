"""The exact general solver against the finite-element model.

Issue 10, "Checked against independent sources".

The two models share nothing but the description of the satellite:
`statespace.general_modes` condenses each boom's exact dynamic stiffness at
its root and counts roots by Wittrick-Williams; `statespace.general_finite_element`
meshes the whole free-free satellite with Hermite cubic frame elements and
counts eigenvalues by Sylvester's law of inertia.  Checked here:

- the finite-element frequencies of a four-boom satellite in three
  dimensions (torsion, tip bodies with full inertia tensors, booms off the
  centre line and in no common plane) converge to the exact ones from
  above at the h^4 rate of cubic elements, and agree to 1e-6 (directly and,
  tighter, after Richardson extrapolation);
- the mode shapes agree: body 6-vectors and tip motions of the simple modes,
  up to sign;
- over random satellites (hypothesis): the Wittrick-Williams count equals
  the finite-element inertia count at frequencies between consecutive
  distinct exact roots, and both equal the number of exact roots found
  below (so the solver misses and doubles none); the exact modes are
  mass-orthonormal by quadrature;
- the ATS-D satellite written in the general schema (examples/ats_d_general.toml).
"""

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from statespace.general_finite_element import (assemble_general_system, count_below,
                                               general_finite_element_modes)
from statespace.general_modes import count_modes_below, general_natural_modes
from statespace.general_satellite import Boom, GeneralSatellite, RigidBody
from statespace.satellite import Satellite

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
RIGID = 6
#: modes compared in frequency
COMPARED = 12
#: the meshes of the convergence study (elements per boom), each the double of the one before
MESHES = (6, 12, 24)
#: Hermite cubic elements: eigenvalue error ~ h^4, so 16 per halving of h (asymptotically)
H4_RATIO = 16.0


def four_boom_satellite():
    """Four unequal booms in 3-D, torsion, full tip inertia tensors: examples/four_booms_3d.toml."""
    from pathlib import Path
    from statespace import Satellite
    return Satellite.from_toml(Path(__file__).resolve().parents[1] / "examples" / "four_booms_3d.toml")


@pytest.fixture(scope="module")
def four_booms():
    """(satellite, exact modes, {mesh: finite-element modes}) of `four_boom_satellite`."""
    sat = four_boom_satellite()
    exact = general_natural_modes(sat, COMPARED)
    fe = {n: general_finite_element_modes(sat, COMPARED, elements_per_boom=n) for n in MESHES}
    return sat, exact, fe


def test_the_four_boom_satellite_couples_bending_twist_and_the_body(four_booms):
    """The case is not a disguised simple one: among the compared modes some twist a boom
    noticeably, and the body moves in all six directions."""
    sat, exact, _ = four_booms
    twist = [max(abs(exact.boom_fields(i, k, [b.length]).twist[0]) for k, b in enumerate(sat.booms))
             for i in range(COMPARED)]
    tip = [max(np.abs(exact.boom_fields(i, k, [b.length]).deflection[0]).max()
               for k, b in enumerate(sat.booms)) for i in range(COMPARED)]
    assert max(t / d for t, d in zip(twist, tip)) > 0.1           # rad per length of tip deflection
    assert np.all(np.abs(exact.body).max(axis=0) > 1e-3 * np.abs(exact.body).max())


def test_finite_elements_converge_to_the_exact_frequencies_as_h4_from_above(four_booms):
    _, exact, fe = four_booms
    errors = {n: fe[n].omega_rad_s / exact.omega_rad_s - 1.0 for n in MESHES}
    for n in MESHES:
        assert np.all(errors[n] > 0), (n, errors[n])              # Rayleigh-Ritz: from above
    for coarse, fine in zip(MESHES[:-1], MESHES[1:]):
        ratio = errors[coarse] / errors[fine]
        np.testing.assert_allclose(ratio, H4_RATIO, rtol=0.15, err_msg=f"meshes {coarse} -> {fine}")


def test_finite_elements_agree_with_the_exact_frequencies_to_1e_6(four_booms):
    _, exact, fe = four_booms
    finest, before = fe[MESHES[-1]].omega_rad_s, fe[MESHES[-2]].omega_rad_s
    np.testing.assert_allclose(finest, exact.omega_rad_s, rtol=1e-6)
    # Richardson: the h^4 term removed, what is left is far below the 1e-6 asked
    extrapolated = (H4_RATIO * finest - before) / (H4_RATIO - 1.0)
    np.testing.assert_allclose(extrapolated, exact.omega_rad_s, rtol=2e-8)


def _tip_motions(sat, exact, fe, mode):
    """(exact, finite-element) tip motions (u1, u2, phi, theta_1, theta_2) of every boom, flattened."""
    exact_tip, fe_tip = [], []
    for k, boom in enumerate(sat.booms):
        f = exact.boom_fields(mode, k, [boom.length])
        exact_tip.append([f.deflection[0, 0], f.deflection[0, 1], f.twist[0], -f.slope[0, 1], f.slope[0, 0]])
        fe_tip.append(fe.system.boom_nodal_values(fe.vectors[:, mode], k)[-1])
    return np.ravel(exact_tip), np.ravel(fe_tip)


def test_mode_shapes_agree_up_to_sign(four_booms):
    """Body 6-vectors and tip motions of the simple modes, both mass-normalized over the whole satellite."""
    sat, exact, fe = four_booms
    fine = fe[MESHES[-1]]
    omega = exact.omega_rad_s
    gaps = np.diff(omega) / omega[1:]
    simple = [i for i in range(COMPARED - 1) if gaps[i] > 1e-2 and (i == 0 or gaps[i - 1] > 1e-2)]
    assert len(simple) >= 8
    for i in simple:
        exact_tip, fe_tip = _tip_motions(sat, exact, fine, i)
        exact_all = np.concatenate([exact.body[i], exact_tip])
        fe_all = np.concatenate([fine.body[i], fe_tip])
        sign = np.sign(exact_all @ fe_all)
        np.testing.assert_allclose(sign * fine.body[i], exact.body[i],
                                   atol=1e-5 * np.abs(exact.body[i]).max(), err_msg=f"body, mode {i + 1}")
        np.testing.assert_allclose(sign * fe_tip, exact_tip, atol=1e-5 * np.abs(exact_tip).max(),
                                   err_msg=f"tips, mode {i + 1}")


def _midpoints(omega, gap):
    """Frequencies halfway between consecutive distinct roots (and below the first), where the
    roots are at least `gap` (relative) apart: a finite-element error below gap / 2 cannot cross them."""
    distinct = [omega[0]]
    for w in omega[1:]:
        if w > distinct[-1] * (1 + 1e-9):
            distinct.append(w)
    points = [0.5 * distinct[0]]
    for lower, upper in zip(distinct[:-1], distinct[1:]):
        if upper > lower * (1 + gap):
            points.append(0.5 * (lower + upper))
    return points


def _assert_each_root_is_where_the_count_jumps(sat, omega, relative=1e-10):
    """Each reported root (with its multiplicity m) lies where the Wittrick-Williams count rises
    from its index to its index + m: the count, not the root finder, decides where the roots are."""
    distinct, first = np.unique(omega, return_index=True)
    multiplicity = np.diff(np.append(first, omega.size))
    for w, index, m in zip(distinct, first, multiplicity):
        assert count_modes_below(sat, w * (1 - relative)) <= RIGID + index, (w, omega)
        assert count_modes_below(sat, w * (1 + relative)) >= RIGID + index + m, (w, omega)


def test_the_counts_agree_between_the_roots_of_the_four_boom_satellite(four_booms):
    sat, exact, fe = four_booms
    system = fe[MESHES[-1]].system
    for w in _midpoints(exact.omega_rad_s, 1e-3):
        below = RIGID + int(np.count_nonzero(exact.omega_rad_s < w))
        assert count_modes_below(sat, w) == below
        assert count_below(system, w) == below


# -- random satellites ------------------------------------------------------------------------------

def _inertia(draw, scale):
    """A random inertia tensor: principal moments in [scale, 10 scale] that satisfy the triangle
    inequality (strictly), turned by a random rotation."""
    i1 = draw(st.floats(1.0, 10.0)) * scale
    i2 = draw(st.floats(1.0, 10.0)) * scale
    low, high = abs(i1 - i2), i1 + i2
    i3 = low + draw(st.floats(0.1, 0.9)) * (high - low)
    turn = Rotation.from_euler("zyx", draw(st.lists(st.floats(-math.pi, math.pi), min_size=3,
                                                    max_size=3))).as_matrix()
    tensor = turn @ np.diag([i1, i2, i3]) @ turn.T
    return 0.5 * (tensor + tensor.T)


def _vector(draw, bound):
    return np.array(draw(st.lists(st.floats(-bound, bound), min_size=3, max_size=3)))


@st.composite
def satellites(draw):
    """1 to 4 booms with random roots, directions and laterals, stiffnesses over a decade,
    with or without torsion (meshed, or a massless torsion spring) and tip bodies."""
    booms = []
    for k in range(draw(st.integers(1, 4))):
        direction = _vector(draw, 1.0)
        if np.linalg.norm(direction) < 0.3:
            direction = np.eye(3)[k % 3] + 0.1 * direction
        e = direction / np.linalg.norm(direction)
        lateral = _vector(draw, 1.0)
        if np.linalg.norm(lateral - (lateral @ e) * e) < 0.3:
            lateral = np.cross(e, np.eye(3)[np.argmin(np.abs(e))])
        parameters = dict(root=_vector(draw, 0.8), direction=direction, lateral=lateral,
                          length=draw(st.floats(2.0, 8.0)), mass_per_length=draw(st.floats(0.05, 0.3)),
                          bending_stiffness=[draw(st.floats(100.0, 1000.0)), draw(st.floats(100.0, 1000.0))],
                          name=f"boom_{k}")
        tip = draw(st.booleans())
        if tip:
            parameters.update(tip_mass=draw(st.floats(0.1, 1.5)),
                              tip_inertia=_inertia(draw, draw(st.floats(1e-3, 1e-2))))
        if draw(st.booleans()):
            torsion_inertia = draw(st.sampled_from(["meshed", "spring"])) if tip else "meshed"
            parameters.update(torsional_stiffness=draw(st.floats(5.0, 50.0)),
                              polar_inertia_per_length=(draw(st.floats(1e-3, 1e-2))
                                                        if torsion_inertia == "meshed" else 0.0))
        booms.append(Boom(**parameters))
    body = RigidBody(mass=draw(st.floats(10.0, 200.0)), inertia=_inertia(draw, draw(st.floats(2.0, 20.0))))
    return GeneralSatellite(body=body, booms=booms, units="SI", name="random")


#: flexible modes of each random satellite
RANDOM_MODES = 8
#: elements per boom of the finite-element count: its relative error on these modes is below
#: (lambda h)^4 / 1440 ~ 1e-4 (lambda L < 13 for the 8th mode), far below half the gap kept
RANDOM_MESH = 16
RANDOM_GAP = 1e-2


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(sat=satellites())
def test_wittrick_williams_count_is_the_finite_element_count(sat):
    exact = general_natural_modes(sat, RANDOM_MODES)
    omega = exact.omega_rad_s
    assert np.all(np.diff(omega) >= 0)
    system = assemble_general_system(sat, RANDOM_MESH)
    for w in _midpoints(omega, RANDOM_GAP):
        below = RIGID + int(np.count_nonzero(omega < w))     # the exact roots found below w
        assert count_modes_below(sat, w) == below, (w, omega)
        assert count_below(system, w) == below, (w, omega)
    _assert_each_root_is_where_the_count_jumps(sat, omega)
    np.testing.assert_allclose(exact.generalized_mass(), np.eye(RANDOM_MODES), atol=1e-8)


def test_a_root_next_to_a_near_crossing_of_the_eigenvalues_is_located():
    """Found by the property test above (random seed): one boom with soft torsion and no tip body.

    Near its 9th torsion mode (162.65 rad/s) the eigenvalue of D K D whose
    zero is the root stays at about +3e-4 over most of the isolating bracket
    and drops steeply only within ~1e-3 rad/s of the root (another eigenvalue
    branch passes there).  The root must still be where the count jumps and
    agree with the finite elements, and its shape must be mass-orthogonal to
    the next mode's.
    """
    body = RigidBody(mass=165.8, inertia=[[59.0, -3.24, -2.02], [-3.24, 46.13, -9.07], [-2.02, -9.07, 54.95]])
    boom = Boom(root=[0.3, -0.6, 0.7], direction=[0.0, -0.4756, 0.8796], lateral=[-0.714, 0.616, 0.333],
                length=2.465, mass_per_length=0.25, bending_stiffness=[770.0, 507.3], torsional_stiffness=6.0,
                polar_inertia_per_length=7.46e-3)
    sat = GeneralSatellite(body=body, booms=[boom], units="SI")
    exact = general_natural_modes(sat, RANDOM_MODES)
    _assert_each_root_is_where_the_count_jumps(sat, exact.omega_rad_s)
    fe = general_finite_element_modes(sat, RANDOM_MODES, elements_per_boom=32)
    np.testing.assert_allclose(fe.omega_rad_s, exact.omega_rad_s, rtol=1e-6)
    np.testing.assert_allclose(exact.generalized_mass(), np.eye(RANDOM_MODES), atol=1e-8)


# -- ATS-D in the general schema ----------------------------------------------------------------------

ATS_D_MODES = 10
ATS_D_MESH = 60


@pytest.fixture(scope="module")
def ats_d():
    sat = Satellite.from_toml(EXAMPLES / "ats_d_general.toml")
    return sat, general_natural_modes(sat, ATS_D_MODES)


def test_ats_d_file_is_the_general_schema(ats_d):
    sat, _ = ats_d
    assert isinstance(sat, GeneralSatellite)
    assert len(sat.booms) == 2 and sat.units == "US"


def test_ats_d_exact_against_finite_elements(ats_d):
    """Both models: the same frequencies to 1e-6, each twice (in plane and out of plane: the body's
    inertia is the same about every axis), and the same counts between them."""
    sat, exact = ats_d
    fe = general_finite_element_modes(sat, ATS_D_MODES, elements_per_boom=ATS_D_MESH)
    np.testing.assert_allclose(fe.omega_rad_s, exact.omega_rad_s, rtol=1e-6)
    np.testing.assert_allclose(exact.omega_rad_s[1::2], exact.omega_rad_s[0::2], rtol=1e-10)
    system = fe.system
    for w in _midpoints(exact.omega_rad_s, 1e-3):
        below = RIGID + int(np.count_nonzero(exact.omega_rad_s < w))
        assert count_modes_below(sat, w) == below
        assert count_below(system, w) == below
