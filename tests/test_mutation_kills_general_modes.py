"""General modes: tests written against the mutants of statespace/general_modes.py that mutation
testing left alive (docs/mutation.md).

Independent sources: the rigid-body modes by hand (the centre of mass, the inertia about it and
its principal axes from the booms' line integrals, the motion of a rotation about the centre of
mass), the classical clamped-free beam (1 + cos b cosh b = 0, its mode shape and modal mass), the
textbook clamped-clamped roots (1 - cos b cosh b = 0), the symmetric two-boom satellite of the
paper solved by `statespace.natural_modes` (the family solver, a separate code path), the end
dynamic stiffness of an Euler-Bernoulli member derived here from its four wave solutions (for the
documented sign rule of a shape), the derivative identity M = -dK/d omega^2 checked by finite
differences of K, Sylvester's law of inertia, and the documented interface (types, messages,
the stations' slack, no warnings).  Each test says which.
"""

import math
import warnings

import numpy as np
import pytest

from statespace import Satellite, natural_modes
from statespace.general_modes import _Assembly, count_modes_below, general_natural_modes, nodal_dynamic_stiffness
from statespace.general_satellite import Boom, GeneralSatellite, RigidBody
from test_mutation_kills_frequency_equation import sign_change_roots


CLAMPED_FREE = sign_change_roots(lambda b: 1 + math.cos(b) * math.cosh(b), 14.0)
CLAMPED_CLAMPED = sign_change_roots(lambda b: 1 - math.cos(b) * math.cosh(b), 14.0)

LENGTH, RHO = 2.0, 0.5


def _cantilever(bending_stiffness=(30.0, 3e5), name="arm"):
    """A boom along x on a body 1e9 times heavier: its modes are the clamped-free ones."""
    return GeneralSatellite(body=RigidBody(mass=1e9, inertia=[1e9, 1e9, 1e9]),
                            booms=[Boom(root=[0.0, 0.0, 0.0], direction=[1.0, 0.0, 0.0], lateral=[0.0, 1.0, 0.0],
                                        length=LENGTH, mass_per_length=RHO,
                                        bending_stiffness=list(bending_stiffness), name=name)],
                            units="SI", name="heavy-body cantilever")


@pytest.fixture(scope="module")
def cantilever_modes():
    return general_natural_modes(_cantilever(), 4)


# ---- rigid-body modes, by hand ----------------------------------------------------------------

BODY_MASS, BODY_INERTIA = 20.0, np.array([[6.0, 0.4, -0.3], [0.4, 9.0, 0.7], [-0.3, 0.7, 8.0]])
#: (root, direction, length, rho, tip mass): no torsion, no tip inertia, so each boom is a line mass
#: and a point mass
BOOMS = [([0.3, 0.2, -0.1], [1.0, 0.3, 0.2], 3.0, 0.4, 0.7),
         ([-0.2, 0.4, 0.3], [-0.2, 1.0, 0.5], 2.0, 0.6, 0.0),
         ([0.1, -0.3, 0.4], [0.1, -0.4, 1.0], 2.5, 0.3, 0.5)]


def _offset_satellite():
    booms = [Boom(root=r, direction=d, length=length, mass_per_length=rho, bending_stiffness=50.0,
                  tip_mass=tip, name=f"b{k}") for k, (r, d, length, rho, tip) in enumerate(BOOMS)]
    return GeneralSatellite(body=RigidBody(mass=BODY_MASS, inertia=BODY_INERTIA), booms=booms, units="SI",
                            name="off-centre")


def _by_hand():
    """Total mass, centre of mass and inertia about it of `_offset_satellite`, from the line integrals."""
    mass, moment, inertia = BODY_MASS, np.zeros(3), BODY_INERTIA.copy()
    eye = np.eye(3)
    for r, d, length, rho, tip in BOOMS:
        r, e = np.array(r), np.array(d) / np.linalg.norm(d)
        m = rho * length
        mass += m + tip
        moment += m * (r + 0.5 * length * e) + tip * (r + length * e)
        # int_0^L rho (|x|^2 I - x x^T) ds, x = r + s e
        inertia += rho * (length * (r @ r * eye - np.outer(r, r))
                          + length**2 / 2 * (2 * (r @ e) * eye - np.outer(r, e) - np.outer(e, r))
                          + length**3 / 3 * (eye - np.outer(e, e)))
        p = r + length * e
        inertia += tip * (p @ p * eye - np.outer(p, p))
    c = moment / mass
    return mass, c, inertia - mass * (c @ c * eye - np.outer(c, c))


def test_rigid_body_modes_are_the_translations_and_principal_rotations_by_hand():
    """Translations 1/sqrt(m) along x, y, z; rotations about the principal axes through the centre
    of mass (largest component of the axis positive), 1/sqrt(I_j), the body's reference point then
    moving as c x Theta; labels as documented.  Reference: the masses and inertias by hand."""
    mass, c, inertia = _by_hand()
    assert np.all(np.abs(c) > 0.02)                  # the centre of mass is off in every direction
    moments, axes = np.linalg.eigh(inertia)
    rigid = general_natural_modes(_offset_satellite(), 1).rigid_body_modes
    np.testing.assert_allclose(rigid.body[:3], np.hstack([np.eye(3) / math.sqrt(mass), np.zeros((3, 3))]),
                               atol=1e-14)
    for j in range(3):
        p = axes[:, j] * np.sign(axes[np.argmax(np.abs(axes[:, j])), j])
        theta = p / math.sqrt(moments[j])
        np.testing.assert_allclose(rigid.body[3 + j, 3:], theta, rtol=1e-10, atol=1e-13)
        np.testing.assert_allclose(rigid.body[3 + j, :3], np.cross(c, theta), rtol=1e-10, atol=1e-13)
    np.testing.assert_array_equal(rigid.omega_rad_s, np.zeros(6))
    np.testing.assert_array_equal(rigid.n, np.zeros(6, int))
    assert rigid.labels == ("translation x", "translation y", "translation z", "rotation about principal axis 1",
                            "rotation about principal axis 2", "rotation about principal axis 3")
    # the sign convention matters here: some axis has its first component and its largest one of
    # opposite signs
    signed = axes * np.sign(axes[np.argmax(np.abs(axes), axis=0), range(3)])
    assert np.any(signed[0] < 0)


def test_rigid_body_participation_is_the_mass_and_the_principal_inertias():
    """A rigid translation carries the whole mass along its axis and no angular momentum about the
    centre of mass; a rotation about principal axis p_j carries I_j p_j[i]^2 of the inertia about
    axis i through the centre of mass, and no momentum.  Reference: by hand."""
    mass, c, inertia = _by_hand()
    moments, axes = np.linalg.eigh(inertia)
    rigid = general_natural_modes(_offset_satellite(), 1).rigid_body_modes
    np.testing.assert_allclose(rigid.effective_mass[:3], mass * np.eye(3), rtol=1e-10, atol=1e-10 * mass)
    np.testing.assert_allclose(rigid.effective_mass[3:], 0.0, atol=1e-10 * mass)
    scale = moments.max()
    np.testing.assert_allclose(rigid.effective_inertia[:3], 0.0, atol=1e-10 * scale)
    np.testing.assert_allclose(rigid.effective_inertia[3:], (moments[:, None] * axes.T**2), rtol=1e-9,
                               atol=1e-10 * scale)


# ---- the modes' interface -------------------------------------------------------------------

def test_frequencies_periods_labels_and_satellite_of_the_cantilever(cantilever_modes):
    """Hz and seconds from the clamped-free roots b^2 sqrt(EI / (rho L^4)); rigid periods infinite,
    without a division warning; labels and the satellite kept."""
    omega = CLAMPED_FREE[:4]**2 * math.sqrt(30.0 / (RHO * LENGTH**4))
    modes = cantilever_modes
    np.testing.assert_allclose(modes.frequency_hz, omega / (2 * math.pi), rtol=1e-8)
    np.testing.assert_allclose(modes.period_s, 2 * math.pi / omega, rtol=1e-8)
    assert modes.labels == ("flexible 1", "flexible 2", "flexible 3", "flexible 4")
    assert modes.satellite.name == "heavy-body cantilever"
    assert repr(modes) == "<GeneralModes of 'heavy-body cantilever': 4 modes>"
    assert np.all(modes.rigid_body_modes.period_s == np.inf)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        again = general_natural_modes(_cantilever(), 1)
    assert np.all(again.rigid_body_modes.period_s == np.inf)


def test_indexing_a_mode_set(cantilever_modes):
    """An int (negative from the end) gives that mode; out of range IndexError; not an int TypeError."""
    modes = cantilever_modes
    assert modes[-1].n == 4 and modes[1].n == 2
    assert modes[-1].omega_rad_s == modes.omega_rad_s[3]
    with pytest.raises(IndexError):
        modes[4]
    with pytest.raises(TypeError, match="^index a GeneralModes with an int$"):
        modes[1.0]


def test_cantilever_shapes_are_the_clamped_free_shapes_tip_up(cantilever_modes):
    """The four lowest modes (bending along y): phi_n(x) / sqrt(rho L), phi_n the clamped-free shape
    cosh - cos - sigma (sinh - sin) (whose square integrates to L); sign: the tip deflection and the
    tip slope have one sign in every clamped-free mode, so the documented rule (the largest
    weighted component positive) makes the tip deflection positive.  Stations include the root."""
    x = np.array([0.0, 0.4, 1.3, LENGTH])
    for i, b in enumerate(CLAMPED_FREE[:4]):
        sigma = (math.sinh(b) - math.sin(b)) / (math.cosh(b) + math.cos(b))
        s = b * x / LENGTH
        phi = np.cosh(s) - np.cos(s) - sigma * (np.sinh(s) - np.sin(s))
        expected = phi * np.sign(phi[-1]) / math.sqrt(RHO * LENGTH)
        fields = cantilever_modes[i].fields("arm", x)
        np.testing.assert_allclose(fields.deflection[:, 0], expected, atol=1e-7 * np.abs(expected).max())
        np.testing.assert_allclose(fields.deflection[:, 1], 0.0, atol=1e-7 * np.abs(expected).max())


def test_boom_indices_that_are_not_an_index_are_refused(cantilever_modes):
    modes = cantilever_modes
    for bad in (True, 1.5, 1, -1):
        with pytest.raises(ValueError, match=r"^boom must be a name or an index in \[0, 0\], got "):
            modes.boom_fields(0, bad, [1.0])
    assert modes.boom_index(0) == 0 and modes.boom_index("arm") == 0
    from tests.test_general_modes import cross
    four = general_natural_modes(cross(), 1)
    for bad in (True, False, 2.0, 4):
        with pytest.raises(ValueError, match=r"^boom must be a name or an index in \[0, 3\], got "):
            four.boom_index(bad)
    assert four.boom_index(np.int64(3)) == 3 and type(four.boom_index(np.int64(3))) is int


def test_stations_within_the_slack_of_the_boom_s_ends_are_accepted():
    """Stations may overshoot the ends by 1e-12 of the length (round-off), no more; 0 and L are stations."""
    modes = general_natural_modes(_cantilever(), 1)
    at_ends = modes.boom_fields(0, 0, [0.0, LENGTH]).deflection[:, 0]
    slack = 1e-12 * LENGTH
    np.testing.assert_allclose(modes.boom_fields(0, 0, [-0.5 * slack, LENGTH + 0.5 * slack]).deflection[:, 0],
                               at_ends, rtol=1e-9, atol=1e-12)
    modes.boom_fields(0, 0, [-slack, LENGTH + slack])
    for bad in ([-1.0], [-3 * slack], [LENGTH + 3 * slack], [math.nan], [0.5, math.inf]):
        with pytest.raises(ValueError, match="stations x must lie on boom 'arm'"):
            modes.boom_fields(0, 0, bad)


def test_the_message_for_stations_that_are_not_numbers_is_cut_at_300_characters():
    modes = general_natural_modes(_cantilever(), 1)
    with pytest.raises(ValueError, match="stations x must be real numbers") as error:
        modes.boom_fields(0, 0, ["x" * 1000])
    assert len(str(error.value)) == 300


# ---- counts ----------------------------------------------------------------------------------

@pytest.mark.parametrize("omega", [0.0, -1.0, -math.inf, math.inf, math.nan])
def test_a_frequency_that_is_not_positive_and_finite_is_refused(omega):
    with pytest.raises(ValueError, match=r"^omega must be a finite frequency > 0 rad/s, got "):
        count_modes_below(_cantilever(), omega)


def test_counts_at_one_frequency_are_plain_ints():
    """Between the 2nd and 3rd clamped-free roots of the soft plane: 6 rigid + 2 (the stiff plane's
    first root is 100 times higher); the member (a clamped-clamped beam, soft plane) has 1 root below
    (4.730 < b < 7.853)."""
    sat = _cantilever()
    scale = math.sqrt(30.0 / (RHO * LENGTH**4))
    omega = 0.5 * (CLAMPED_FREE[1] + CLAMPED_FREE[2])**2 / 2 * scale
    beta = math.sqrt(omega / scale)
    assert CLAMPED_CLAMPED[0] < beta < CLAMPED_CLAMPED[1]
    count = count_modes_below(sat, omega)
    assert type(count) is int and count == 8
    assembly = _Assembly(sat)
    assert type(assembly.count(omega)) is int and assembly.count(omega) == 8
    members = assembly.member_count(omega)
    assert type(members) is int and members == 1
    np.testing.assert_array_equal(assembly.member_count(np.array([omega, 1.0])), [1, 0])


# ---- the exact mass ---------------------------------------------------------------------------

def test_the_mass_matrix_is_minus_the_derivative_of_the_stiffness_in_omega_squared():
    """Against central differences of K in omega^2 (relative step 1e-4: error ~1e-8), on a satellite
    with torsion and tip bodies; and at a low frequency a rigid translation carries the total mass."""
    from tests.test_general_modes import cross
    sat = cross()
    assembly = _Assembly(sat)
    omega, h = 7.3, 1e-4
    upper, lower = omega * math.sqrt(1 + h), omega * math.sqrt(1 - h)
    difference = -(nodal_dynamic_stiffness(sat, upper) - nodal_dynamic_stiffness(sat, lower)) / (2 * h * omega**2)
    mass = assembly.mass_matrix(omega)
    np.testing.assert_allclose(mass, difference, atol=1e-6 * np.abs(mass).max())
    # a translation along the body z axis (normal to the cross): every tip moves by it too, its
    # tip DOFs u_1, u_2 (along the boom's a1, a2) the components of z
    q = np.zeros(assembly.size)
    q[2] = 1.0
    for start, boom in zip(assembly.offsets, sat.booms):
        q[start:start + 2] = np.asarray(boom.axes)[1:] @ [0.0, 0.0, 1.0]
    total = 40.0 + 4 * (0.2 * 5.0 + 0.3)
    assert q @ assembly.mass_matrix(1e-6) @ q == pytest.approx(total, rel=1e-9)
    np.testing.assert_allclose(assembly.mass_matrix(np.array([omega, 1e-6]))[0], mass, rtol=1e-12,
                               atol=1e-13 * np.abs(mass).max())


# ---- the search's start -----------------------------------------------------------------------

def test_flexible_modes_far_below_the_boom_s_own_cantilever_frequency():
    """Tips and body of 1e7 kg on booms of 2.4 kg: the lowest pair lies at 4e-4 of the cantilever
    frequency 3.516 sqrt(EI / (rho L^4)), below where the search starts (1e-3 of it), which must
    then start lower.  Reference: the paper's family solver (`natural_modes`), each root twice."""
    sat = Satellite.from_si(body_mass=1e7, body_inertia=1e7, body_radius=0.5, boom_length=8.0,
                            boom_mass_per_length=0.3, boom_bending_stiffness=400.0, tip_mass=1e7)
    exact = natural_modes(sat, 3).omega_rad_s
    assert exact[0] < 1e-3 * 3.516 * math.sqrt(400.0 / (0.3 * 8.0**4))
    general = general_natural_modes(GeneralSatellite.from_satellite(sat), 6)
    np.testing.assert_allclose(general.omega_rad_s, np.repeat(exact, 2), rtol=1e-9)


# ---- the sign of a shape ----------------------------------------------------------------------

def _tip_stiffness(beta, ei, length):
    """|K_uu|, |K_theta theta| at the free end of a uniform Euler-Bernoulli member (other end DOFs
    held), from w = A cos kx + B sin kx + C cosh kx + D sinh kx, k = beta / L: the end shear
    EI w''' and moment EI w'' of the unit end displacement and unit end rotation."""
    k = beta / length

    def derivatives(x, order):
        c, s, ch, sh = math.cos(k * x), math.sin(k * x), math.cosh(k * x), math.sinh(k * x)
        rows = [[c, s, ch, sh], [-s, c, sh, ch], [-c, -s, ch, sh], [s, -c, sh, ch]]
        return np.array(rows[order % 4]) * k**order

    ends = np.array([derivatives(0.0, 0), derivatives(0.0, 1), derivatives(length, 0), derivatives(length, 1)])
    displacement = np.linalg.solve(ends, [0.0, 0.0, 1.0, 0.0])
    rotation = np.linalg.solve(ends, [0.0, 0.0, 0.0, 1.0])
    return abs(ei * derivatives(length, 3) @ displacement), abs(ei * derivatives(length, 2) @ rotation)


@pytest.mark.parametrize("soft, length, rho", [(30.0, LENGTH, RHO), (3e-3, 0.5, 50.0)],
                         ids=["SI", "small numbers"])
def test_the_sign_of_a_shape_follows_its_largest_weighted_component(soft, length, rho):
    """Bending along a2 = z (the soft plane): the tip DOFs u_2 and theta_1 = -u_2' have opposite
    signs in every clamped-free mode, so the sign is decided by which is larger weighted by
    sqrt|K_ii| at the lowest cantilever frequency (the documented D_c^-1, the body's DOFs
    negligible on a body 1e9 times heavier): the deflection in mode 1 and the slope in modes 2-4,
    a choice that does not depend on the units (the second case: every |K_ii| of the boom below 1,
    and mode 1's largest weighted component).  Reference: the clamped-free shapes and the member's end
    stiffness, both by hand."""
    omega_c = 3.516 * math.sqrt(soft / (rho * length**4))
    beta_c = length * (rho * omega_c**2 / soft)**0.25
    k_uu, k_tt = _tip_stiffness(beta_c, soft, length)
    sat = GeneralSatellite(body=RigidBody(mass=1e9, inertia=[1e9, 1e9, 1e9]),
                           booms=[Boom(root=[0.0, 0.0, 0.0], direction=[1.0, 0.0, 0.0], lateral=[0.0, 1.0, 0.0],
                                       length=length, mass_per_length=rho, bending_stiffness=[1e4 * soft, soft])],
                           units="SI")
    modes = general_natural_modes(sat, 4)
    x = np.array([0.0, 0.35 * length, length])
    slope_decides, largest_weighted = [], []
    for i, b in enumerate(CLAMPED_FREE[:4]):
        sigma = (math.sinh(b) - math.sin(b)) / (math.cosh(b) + math.cos(b))
        s = b * x / length
        norm = math.sqrt(rho * length)
        phi = (np.cosh(s) - np.cos(s) - sigma * (np.sinh(s) - np.sin(s))) / norm
        slope = (b / length * (math.sinh(b) + math.sin(b) - sigma * (math.cosh(b) - math.cos(b)))
                 / norm)
        weighted = np.array([math.sqrt(k_uu) * phi[-1], math.sqrt(k_tt) * -slope])   # u_2, theta_1 at the tip
        assert weighted[0] * weighted[1] < 0
        largest = np.argmax(np.abs(weighted))
        slope_decides.append(largest == 1)
        largest_weighted.append(abs(weighted[largest]))
        expected = phi * np.sign(weighted[largest])
        fields = modes[i].fields(0, x)
        np.testing.assert_allclose(fields.deflection[:, 1], expected, atol=1e-7 * np.abs(expected).max())
    assert slope_decides == [False, True, True, True], slope_decides
    if soft < 1:
        assert max(k_uu, k_tt) < 1 and largest_weighted[0] < 1


# ---- the equilibration -------------------------------------------------------------------------

def test_the_equilibration_is_one_over_the_square_root_of_the_diagonal():
    """D = diag(1/sqrt|K_ii|) (no K_ii of the cross below the 1e-12 floor): D K D has a unit
    diagonal and the inertia of K (Sylvester), for one frequency and for several; `equilibration`
    gives the same D from the diagonal alone.  Reference: K from `nodal_dynamic_stiffness` and
    numpy's symmetric eigenvalues."""
    from tests.test_general_modes import cross
    sat = cross()
    assembly = _Assembly(sat)
    omega = np.array([0.9, 7.3, 23.0])
    k = nodal_dynamic_stiffness(sat, omega)
    diagonal = np.abs(np.diagonal(k, axis1=-2, axis2=-1))
    assert diagonal.min() > 1e-12 * diagonal.max()
    for j, w in enumerate(omega):
        kd, d = assembly.equilibrated(w)
        np.testing.assert_allclose(d, 1.0 / np.sqrt(diagonal[j]), rtol=1e-12)
        np.testing.assert_allclose(np.abs(np.diagonal(kd)), 1.0, rtol=1e-12)
        assert np.count_nonzero(np.linalg.eigvalsh(kd) < 0) == np.count_nonzero(np.linalg.eigvalsh(k[j]) < 0)
    kd, d = assembly.equilibrated(omega)
    np.testing.assert_allclose(d, 1.0 / np.sqrt(diagonal), rtol=1e-12)
    np.testing.assert_allclose(assembly.equilibration(omega), d, rtol=1e-12)


def test_rigid_modes_drowned_at_every_start_are_a_named_error():
    """A 5 cm stub of EI 1e12 beside a 10 m boom of EI 100: -omega^2 M of the rigid motions is lost
    in the round-off of the stub's static stiffness at every frequency the search may start from
    (below the first flexible root): refused by name (the count there has 4 of the 6 rigid modes)."""
    sat = GeneralSatellite(RigidBody(mass=50.0, inertia=[10.0, 10.0, 10.0]), [
        Boom(root=[0.5, 0, 0], direction=[1, 0, 0], length=0.05, mass_per_length=0.2, bending_stiffness=1e12),
        Boom(root=[-0.5, 0, 0], direction=[-1, 0, 0], length=10.0, mass_per_length=0.2, bending_stiffness=100.0)],
        name="stub")
    assert _Assembly(sat).count(1e-3 * 3.516 * math.sqrt(100.0 / (0.2 * 10.0**4))) == 4
    with pytest.raises(ValueError, match="^fewer than 6 rigid-body modes resolved below .* for 'stub'"):
        general_natural_modes(sat, 4)


@pytest.mark.parametrize("count", [0, 10_001])
def test_the_mode_count_is_checked_against_its_documented_range_first(count):
    """1 .. MAX_MODE_SET = 10000 flexible modes, named as such, even where the memory bound (here
    16e6 / 46^2 = 7561 for eight booms with torsion) is lower."""
    booms = [Boom(root=[0.3 * math.cos(k), 0.3 * math.sin(k), 0.0], direction=[math.cos(k), math.sin(k), 0.0],
                  lateral=[0.0, 0.0, 1.0], length=3.0, mass_per_length=0.2, bending_stiffness=[50.0, 40.0],
                  torsional_stiffness=20.0, polar_inertia_per_length=1e-3, name=f"b{k}") for k in range(8)]
    sat = GeneralSatellite(body=RigidBody(mass=40.0, inertia=[12.0, 12.0, 20.0]), booms=booms, units="SI")
    assert _Assembly(sat).size == 46
    message = rf"^count must be an integer in \[1, 10000\] \(flexible modes\), got {count}$"
    with pytest.raises(ValueError, match=message):
        general_natural_modes(sat, count)


@pytest.mark.parametrize("fraction, refused", [(5e-11, True), (1e-9, False)])
def test_the_lightest_boom_is_judged_by_its_mass_over_the_satellite_s(fraction, refused):
    """A boom of rho L = fraction x the satellite's mass (no tip): refused below 1e-10, solved above,
    its two lowest roots the first clamped-free root in each plane (EI and 4 EI: b^2 sqrt(EI / (rho L^4))
    times 1 and 2; the body is 1e9 times heavier).  Reference:
    the documented threshold and the clamped-free roots."""
    length, body = 5.0, 50.0
    rho = fraction * body / (1 - fraction) / length
    ei = rho * length**4              # sqrt(EI / (rho L^4)) = 1 rad/s
    sat = GeneralSatellite(RigidBody(mass=body, inertia=[body, body, body]),
                           [Boom(root=[0.0, 0, 0], direction=[1, 0, 0], lateral=[0, 1, 0], length=length,
                                 mass_per_length=rho, bending_stiffness=[ei, 4 * ei], name="whisker")], units="SI")
    if refused:
        with pytest.raises(ValueError, match="boom 'whisker' with its tip is 5e-11 of the satellite's mass, below"):
            general_natural_modes(sat, 2)
    else:
        omega = general_natural_modes(sat, 2).omega_rad_s
        np.testing.assert_allclose(omega, CLAMPED_FREE[0]**2 * np.array([1.0, 2.0]), rtol=1e-6)
