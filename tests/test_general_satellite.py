"""The general satellite description (issue 10): validation, TOML input, units, mass properties.

Expected mass properties are hand computations written out below: a uniform
rod from r to r + L e (mass rho L, midpoint m = r + L/2 e) has, about the
origin, the inertia rho L (|m|^2 I - m m^T) + rho L^3/12 (I - e e^T)
(parallel-axis theorem plus its own inertia about its midpoint), plus
rho I_p L e e^T from its polar inertia; a point mass M at p has
M (|p|^2 I - p p^T); the inertia about the centre of mass c follows by the
parallel-axis theorem J_c = J_O - m_total (|c|^2 I - c c^T).  The kinetic
energy check integrates 1/2 rho |X + Theta x p(x)|^2 along each boom by
Gauss-Legendre quadrature, independently of the closed forms.
"""

import json
import math
from fractions import Fraction as F
from pathlib import Path

import numpy as np
import pytest

from statespace import Satellite
from statespace.general_satellite import Boom, GeneralSatellite, RigidBody
from statespace.limits import MAX_BOOMS

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
G0_FT = 9.80665 / 0.3048          # standard gravity, ft/s^2 (exact definition)


def as_float(matrix):
    return np.array([[float(x) for x in row] for row in matrix])


# -- hand-worked mass properties -----------------------------------------------------------------

def two_boom_satellite():
    body = RigidBody(10.0, [4.0, 5.0, 6.0])
    along_x = Boom(root=[1, 0, 0], direction=[1, 0, 0], length=2.0, mass_per_length=0.5,
                   bending_stiffness=3.0, tip_mass=0.5, name="x")
    along_z = Boom(root=[0, 0, 1], direction=[0, 0, 3], length=4.0, mass_per_length=0.25,
                   bending_stiffness=3.0, torsional_stiffness=2.0, polar_inertia_per_length=0.1,
                   tip_mass=1.0, name="z")
    return GeneralSatellite(body, [along_x, along_z], units="SI")


def test_two_booms_mass_centre_and_inertia_by_hand():
    sat = two_boom_satellite()
    # boom x: rod mass 0.5 * 2 = 1 at midpoint (2, 0, 0), tip 0.5 at (3, 0, 0)
    # boom z: rod mass 0.25 * 4 = 1 at midpoint (0, 0, 3), tip 1 at (0, 0, 5)
    assert sat.total_mass == 13.5                                   # 10 + 1 + 0.5 + 1 + 1
    # first moment (2 + 1.5, 0, 3 + 5) = (3.5, 0, 8); c = (7/27, 0, 16/27)
    np.testing.assert_allclose(sat.centre_of_mass, [7 / 27, 0.0, 16 / 27], rtol=1e-15, atol=1e-16)
    # about the origin:
    #   boom x: rod 1 * diag(0, 4, 4) + 0.5 * 8 / 12 diag(0, 1, 1) = diag(0, 13/3, 13/3)
    #           tip 0.5 * diag(0, 9, 9) = diag(0, 4.5, 4.5)             -> diag(0, 53/6, 53/6)
    #   boom z: rod 1 * diag(9, 9, 0) + 0.25 * 64 / 12 diag(1, 1, 0) + polar 0.1 * 4 diag(0, 0, 1)
    #           tip 1 * diag(25, 25, 0)                               -> diag(106/3, 106/3, 2/5)
    j_o = [F(4) + F(106, 3), F(5) + F(53, 6) + F(106, 3), F(6) + F(53, 6) + F(2, 5)]
    np.testing.assert_allclose(sat.inertia_about_origin, np.diag([float(x) for x in j_o]), rtol=1e-14)
    # about c: subtract 13.5 (|c|^2 I - c c^T); 13.5 c_x^2 = 49/54, 13.5 c_z^2 = 128/27, 13.5 c_x c_z = 56/27
    mx, mz, mxz = F(49, 54), F(128, 27), F(56, 27)
    j_c = [[j_o[0] - mz, 0, mxz],
           [0, j_o[1] - mx - mz, 0],
           [mxz, 0, j_o[2] - mx]]
    assert j_c[0][0] == F(934, 27) and j_c[1][1] == F(1175, 27) and j_c[2][2] == F(1934, 135)
    np.testing.assert_allclose(sat.inertia_about_centre_of_mass, as_float(j_c), rtol=1e-14, atol=1e-14)


def test_four_boom_cross_by_hand():
    body = RigidBody(20.0, [10.0, 10.0, 16.0])
    booms = [Boom(root=root, direction=root, length=3.0, mass_per_length=2.0, bending_stiffness=5.0,
                  torsional_stiffness=1.0, polar_inertia_per_length=0.05, tip_mass=1.0,
                  tip_inertia=[0.2, 0.1, 0.1])
             for root in ([1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0])]
    sat = GeneralSatellite(body, booms)
    assert sat.boom_names == ("boom_1", "boom_2", "boom_3", "boom_4")
    assert sat.total_mass == 48.0                                   # 20 + 4 (2 * 3 + 1)
    np.testing.assert_array_equal(sat.centre_of_mass, np.zeros(3))
    # one boom along x: about y and z, rod 6 * 2.5^2 = 37.5, own 2 * 27 / 12 = 4.5, tip 1 * 16,
    # tip inertia 0.1 -> 58.1; about x, polar 0.05 * 3 = 0.15 and tip inertia 0.2 -> 0.35.
    # Two along x, two along y: diag(10 + 0.7 + 116.2, 10 + 116.2 + 0.7, 16 + 4 * 58.1)
    np.testing.assert_allclose(sat.inertia_about_centre_of_mass, np.diag([126.9, 126.9, 248.4]),
                               rtol=1e-14, atol=1e-13)


def test_tip_inertia_is_turned_from_boom_axes_to_body_axes():
    # e = y, a1 = z, a2 = e x a1 = x: local (e, a1, a2) moments (1, 2, 3) are body (x, y, z) = (3, 1, 2);
    # the local (e, a1) product 0.5 is the body (y, z) product
    boom = Boom(root=[0, 0, 0], direction=[0, 1, 0], lateral=[0, 0, 1], length=1.0, mass_per_length=1.0,
                bending_stiffness=1.0, tip_inertia=[[1.0, 0.5, 0.0], [0.5, 2.0, 0.0], [0.0, 0.0, 3.0]])
    np.testing.assert_array_equal(boom.axes, [[0, 1, 0], [0, 0, 1], [1, 0, 0]])
    np.testing.assert_allclose(boom.tip_inertia_in_body_axes,
                               [[3.0, 0.0, 0.0], [0.0, 1.0, 0.5], [0.0, 0.5, 2.0]], atol=1e-15)


def test_boom_axes_and_default_lateral():
    along_z = Boom(root=[0, 0, 0], direction=[0, 0, 2], length=1.0, mass_per_length=1.0, bending_stiffness=1.0)
    np.testing.assert_array_equal(along_z.axes, [[0, 0, 1], [1, 0, 0], [0, 1, 0]])     # a1 = x, a2 = y
    assert along_z.torsionally_rigid and along_z.mass == 1.0
    along_x = replace_boom(along_z, direction=[-3, 0, 0], lateral=None)    # the old lateral is along x
    np.testing.assert_array_equal(along_x.lateral, [0, 1, 0])
    tilted = Boom(root=[1, 2, 3], direction=[1, 1, 0], lateral=[0, 1, 1], length=2.0, mass_per_length=1.0,
                  bending_stiffness=[1.0, 2.0], torsional_stiffness=4.0)
    axes = tilted.axes
    np.testing.assert_allclose(axes @ axes.T, np.eye(3), atol=1e-15)
    assert np.linalg.det(axes) == pytest.approx(1.0)                  # right-handed: a2 = e x a1
    # (0, 1, 1) - ((0, 1, 1) . e) e = (0, 1, 1) - (1/2, 1/2, 0) = (-1/2, 1/2, 1), of length sqrt(3/2)
    np.testing.assert_allclose(tilted.lateral, np.array([-1.0, 1.0, 2.0]) / math.sqrt(6), rtol=1e-15)
    np.testing.assert_allclose(tilted.tip_point, [1 + math.sqrt(2), 2 + math.sqrt(2), 3], rtol=1e-15)
    assert not tilted.torsionally_rigid and tilted.bending_stiffness == (1.0, 2.0)
    with pytest.raises(ValueError, match="read-only"):
        tilted.root[0] = 5.0


def replace_boom(boom, **changes):
    from dataclasses import replace
    return replace(boom, **changes)


def test_the_paper_satellite_as_two_booms_keeps_its_totals():
    paper = Satellite.ats_d()
    sat = GeneralSatellite.from_satellite(paper)
    assert (sat.units, sat.name, sat.boom_names) == ("US", paper.name, ("boom_1", "boom_2"))
    assert sat.total_mass == pytest.approx(paper.total_mass, rel=1e-15)
    np.testing.assert_array_equal(sat.centre_of_mass, np.zeros(3))
    inertia = sat.inertia_about_centre_of_mass
    assert inertia[2, 2] == pytest.approx(paper.total_inertia, rel=1e-14)
    assert inertia[1, 1] == pytest.approx(paper.total_inertia, rel=1e-14)     # out of plane: same
    assert inertia[0, 0] == pytest.approx(76.9, rel=1e-15)                   # body only: booms along x
    np.testing.assert_array_equal(sat.booms[1].root, [-2.0, 0.0, 0.0])
    np.testing.assert_array_equal(sat.booms[1].direction, [-1.0, 0.0, 0.0])
    assert GeneralSatellite.from_satellite(paper, axial_inertia=10.0).body.inertia[0, 0] == 10.0
    # the example file is the same satellite (with thrusters, which the paper has not), and the paper
    # file is read as the paper schema
    assert replace_boom(GeneralSatellite.from_toml(EXAMPLES / "ats_d_general.toml"), thrusters=()) == sat
    assert replace_boom(Satellite.from_toml(EXAMPLES / "ats_d_general.toml"), thrusters=()) == sat
    # and examples/ats_d.toml, in the paper's schema, is the paper's Table 1
    assert Satellite.from_toml(EXAMPLES / "ats_d.toml") == paper
    with pytest.raises(ValueError, match="triangle inequality"):
        GeneralSatellite.from_satellite(paper, axial_inertia=200.0)            # > 2 Is
    zero_body = Satellite.from_si(body_mass=1.0, body_inertia=0.0, body_radius=1.0, boom_length=2.0,
                                  boom_mass_per_length=1.0, boom_bending_stiffness=1.0, tip_mass=0.0)
    with pytest.raises(ValueError, match="not positive definite.*about the axis \\[1, 0, 0\\]"):
        GeneralSatellite.from_satellite(zero_body)


# -- invariants ----------------------------------------------------------------------------------

def random_inertia(rng, scale=1.0):
    """A physical inertia tensor: that of a random cloud of point masses about its origin."""
    points, masses = rng.normal(size=(5, 3)) * scale, rng.uniform(0.1, 1.0, 5)
    return sum(m * (p @ p * np.eye(3) - np.outer(p, p)) for m, p in zip(masses, points))


def random_satellite(rng, count=3):
    booms = []
    for k in range(count):
        booms.append(Boom(root=rng.normal(size=3), direction=rng.normal(size=3), lateral=rng.normal(size=3),
                          length=rng.uniform(1, 5), mass_per_length=rng.uniform(0.1, 1),
                          bending_stiffness=list(rng.uniform(1, 3, 2)), torsional_stiffness=1.0,
                          polar_inertia_per_length=rng.uniform(0, 0.1), tip_mass=rng.uniform(0, 2),
                          tip_inertia=random_inertia(rng, 0.2)))
    return GeneralSatellite(RigidBody(rng.uniform(5, 10), random_inertia(rng)), booms)


def test_rigid_mass_matrix_gives_the_kinetic_energy_summed_over_the_parts():
    rng = np.random.default_rng(10)
    sat = random_satellite(rng)
    nodes, weights = np.polynomial.legendre.leggauss(6)                # exact for the quadratic |v|^2
    for _ in range(3):
        motion = rng.normal(size=6)
        velocity, spin = motion[:3], motion[3:]
        energy = 0.5 * sat.body.mass * velocity @ velocity + 0.5 * spin @ sat.body.inertia @ spin
        for boom in sat.booms:
            x = 0.5 * boom.length * (nodes + 1.0)
            points = boom.root + np.outer(x, boom.direction)
            speeds = velocity + np.cross(spin, points)
            energy += 0.5 * boom.mass_per_length * 0.5 * boom.length * weights @ np.sum(speeds**2, axis=1)
            energy += 0.5 * boom.polar_inertia_per_length * boom.length * (spin @ boom.direction)**2
            tip_speed = velocity + np.cross(spin, boom.root + boom.length * boom.direction)
            local_spin = np.array([spin @ boom.direction, spin @ boom.lateral,
                                   spin @ np.cross(boom.direction, boom.lateral)])
            energy += 0.5 * boom.tip_mass * tip_speed @ tip_speed + 0.5 * local_spin @ boom.tip_inertia @ local_spin
        assert 0.5 * motion @ sat.rigid_mass_matrix @ motion == pytest.approx(energy, rel=1e-12)
    np.testing.assert_array_equal(sat.rigid_mass_matrix, sat.rigid_mass_matrix.T)
    assert np.linalg.eigvalsh(sat.rigid_mass_matrix).min() > 0


def test_rotating_the_whole_description_rotates_the_mass_properties():
    rng = np.random.default_rng(3)
    sat = random_satellite(rng, count=4)
    turn, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    turned = GeneralSatellite(
        RigidBody(sat.body.mass, turn @ sat.body.inertia @ turn.T),
        [replace_boom(b, root=turn @ b.root, direction=turn @ b.direction, lateral=turn @ b.lateral)
         for b in sat.booms])
    assert turned.total_mass == pytest.approx(sat.total_mass, rel=1e-15)
    np.testing.assert_allclose(turned.centre_of_mass, turn @ sat.centre_of_mass, atol=1e-13)
    np.testing.assert_allclose(turned.inertia_about_centre_of_mass,
                               turn @ sat.inertia_about_centre_of_mass @ turn.T, rtol=1e-12, atol=1e-11)
    block = np.kron(np.eye(2), turn)
    np.testing.assert_allclose(turned.rigid_mass_matrix, block @ sat.rigid_mass_matrix @ block.T,
                               rtol=1e-12, atol=1e-11)


# -- files, both schemas, units --------------------------------------------------------------------

def test_the_example_files_load():
    science = Satellite.from_toml(EXAMPLES / "science_satellite.toml")
    assert isinstance(science, GeneralSatellite) and science.units == "SI"
    assert science.boom_names[0] == "magnetometer"
    magnetometer = science.booms[0]
    assert magnetometer.bending_stiffness == (2000.0, 1500.0) and magnetometer.torsional_stiffness == 300.0
    np.testing.assert_array_equal(science.body.inertia, [[300, 5, 0], [5, 250, -3], [0, -3, 200]])
    cross = GeneralSatellite.from_toml(EXAMPLES / "sail_cross.toml")
    assert len(cross.booms) == 4 and all(not b.torsionally_rigid and b.tip_mass > 0 for b in cross.booms)
    np.testing.assert_array_equal(cross.centre_of_mass, np.zeros(3))
    j = cross.inertia_about_centre_of_mass
    assert j[0, 0] == pytest.approx(j[1, 1], rel=1e-15)                # the cross's 90 degree symmetry
    assert np.all(np.array([b.direction[2] for b in cross.booms]) == 0)
    four = GeneralSatellite.from_toml(EXAMPLES / "four_booms_3d.toml")
    assert four.boom_names == ("a", "b", "c", "d") and all(not b.torsionally_rigid for b in four.booms)
    directions = np.array([b.direction for b in four.booms])
    assert np.all(np.abs(directions @ directions.T - np.eye(4)) < 0.99)   # no two booms parallel


def test_both_schemas_through_satellite_from_toml(tmp_path):
    paper = tmp_path / "paper.toml"
    paper.write_text('units = "US"\n[body]\nweight = 641.4\ninertia = 76.9\nradius = 2.0\n[booms]\n'
                     'length = 123.5\nmass_per_length = 0.8125e-3\nbending_stiffness = 26.0\n'
                     'tip_weight = 16.0\n')
    assert Satellite.from_toml(paper) == Satellite.ats_d().__class__.from_weights(
        body_weight=641.4, tip_weight=16.0, body_inertia=76.9, body_radius=2.0, boom_length=123.5,
        boom_mass_per_length=0.8125e-3, boom_bending_stiffness=26.0, name="satellite")
    assert type(Satellite.from_toml(paper)) is Satellite
    general = tmp_path / "general.toml"
    general.write_text(GENERAL)
    assert isinstance(Satellite.from_toml(general), GeneralSatellite)
    both = tmp_path / "both.toml"
    both.write_text(GENERAL + "\n[booms]\nlength = 1.0\n")
    for reader in (Satellite.from_toml, GeneralSatellite.from_toml):
        with pytest.raises(ValueError, match="both.toml: both schemas in one file"):
            reader(both)
    with pytest.raises(ValueError, match="paper's schema"):
        GeneralSatellite.from_toml(paper)
    with pytest.raises(ValueError, match="missing key 'booms'.*\\[\\[boom\\]\\]"):
        Satellite.from_mapping({"units": "SI", "body": {}})


def test_file_guards_are_those_of_the_paper_schema(tmp_path):
    with pytest.raises(ValueError, match="not found"):
        GeneralSatellite.from_toml(tmp_path / "nope.toml")
    with pytest.raises(ValueError, match="is a directory"):
        GeneralSatellite.from_toml(tmp_path)
    with pytest.raises(ValueError, match="/dev/zero is not a regular file"):
        GeneralSatellite.from_toml("/dev/zero")
    broken = tmp_path / "broken.toml"
    broken.write_text("[[boom]\n")
    with pytest.raises(ValueError, match="not valid TOML"):
        GeneralSatellite.from_toml(broken)


def test_us_si_round_trip_and_json():
    science = GeneralSatellite.from_toml(EXAMPLES / "science_satellite.toml")
    us = science.in_units("US")
    assert us.units == "US" and us.in_units("US") is us and science.to_si() is science
    assert us.total_mass == pytest.approx(science.total_mass / 14.593902937206364, rel=1e-14)
    assert us.booms[0].length == pytest.approx(20.0 / 0.3048, rel=1e-15)
    back = us.to_si()
    for mine, theirs in zip(flatten(back.as_dict()), flatten(science.as_dict())):
        assert mine == (theirs if isinstance(theirs, str) else pytest.approx(theirs, rel=1e-13, abs=1e-15))
    np.testing.assert_allclose(back.inertia_about_centre_of_mass, science.inertia_about_centre_of_mass,
                               rtol=1e-13)
    paper_si = Satellite.ats_d().to_si()
    general_si = GeneralSatellite.from_satellite(Satellite.ats_d()).to_si()
    assert general_si.total_mass == pytest.approx(paper_si.total_mass, rel=1e-14)
    assert general_si.inertia_about_centre_of_mass[2, 2] == pytest.approx(paper_si.total_inertia, rel=1e-14)
    document = json.loads(json.dumps(science.as_dict()))
    assert "torsional_stiffness" not in document["boom"][1]               # the antenna is torsionally rigid
    again = GeneralSatellite.from_mapping(document)
    for mine, theirs in zip(flatten(again.as_dict()), flatten(science.as_dict())):
        assert mine == (theirs if isinstance(theirs, str) else pytest.approx(theirs, rel=1e-15, abs=1e-16))


def flatten(value):
    """The numbers of a nested document in a fixed order (strings compared exactly, as themselves)."""
    if isinstance(value, dict):
        return [x for key in sorted(value) for x in flatten(value[key])]
    if isinstance(value, list):
        return [x for item in value for x in flatten(item)]
    return [value]


# -- errors: one line, naming the boom and the key -----------------------------------------------

GENERAL = """\
name = "test satellite"
units = "SI"
[body]
mass = 500.0
inertia = [[300.0, 5.0, 0.0], [5.0, 250.0, -3.0], [0.0, -3.0, 200.0]]
[[boom]]
name = "magnetometer"
root = [0.7, 0.0, 0.1]
direction = [1.0, 0.0, 0.0]
lateral = [0.0, 1.0, 0.0]
length = 20.0
mass_per_length = 0.15
bending_stiffness = [2000.0, 1500.0]
torsional_stiffness = 300.0
polar_inertia_per_length = 2e-4
tip_mass = 2.0
tip_inertia = [[0.02, 0, 0], [0, 0.01, 0], [0, 0, 0.01]]
[[boom]]
name = "antenna"
root = [0.0, 0.6, 0.0]
direction = [0.0, 1.0, 0.0]
length = 10.0
mass_per_length = 0.1
bending_stiffness = 500.0
"""
MAG = "boom 'magnetometer': "


def edited(old, new):
    text = GENERAL.replace(old, new, 1)
    assert text != GENERAL
    return text


@pytest.mark.parametrize("text, message", [
    (GENERAL + "[booms]\nlength = 1.0\n", "both schemas in one file"),
    ("colour = 3\n" + GENERAL, "unknown key 'colour'"),
    (edited("mass = 500.0", "mass = 500.0\nradius = 1.0"), "unknown key 'body.radius'.*own 'root'"),
    (edited("length = 20.0", "length = 20.0\ndiameter = 0.1"), MAG + "unknown key 'diameter'"),
    (edited("direction = [1.0, 0.0, 0.0]", "direction = [0.0, 0.0, 0.0]"),
     MAG + r"key 'direction' = \[0.0, 0.0, 0.0\] is zero"),
    (edited("lateral = [0.0, 1.0, 0.0]", "lateral = [-2.0, 0.0, 1e-9]"), MAG + "key 'lateral' = .* is along the boom"),
    (edited("lateral = [0.0, 1.0, 0.0]", "lateral = [0.0, 0.0, 0.0]"), MAG + "key 'lateral' = .* is zero"),
    (edited('lateral = [0.0, 1.0, 0.0]\n', ""), MAG + "key 'lateral' is needed: the bending stiffnesses differ"),
    (edited("bending_stiffness = 500.0", "bending_stiffness = 500.0\ntip_inertia = [1.0, 2.0, 2.5]"),
     "boom 'antenna': key 'lateral' is needed: the tip inertia"),
    (edited("[5.0, 250.0, -3.0]", "[5.5, 250.0, -3.0]"), r"key 'body.inertia' is not symmetric: entry \(1, 2\)"),
    (edited("[[0.02, 0, 0], [0, 0.01, 0]", "[[0.02, 0.03, 0], [0.03, 0.01, 0]"),
     MAG + "key 'tip_inertia' is not positive semi-definite"),
    (edited("inertia = [[300.0, 5.0, 0.0], [5.0, 250.0, -3.0], [0.0, -3.0, 200.0]]", "inertia = [1.0, 1.0, 3.0]"),
     "key 'body.inertia' breaks the triangle inequality"),
    (edited("inertia = [[300.0, 5.0, 0.0], [5.0, 250.0, -3.0], [0.0, -3.0, 200.0]]", "inertia = [1.0, -1.0, 1.0]"),
     r"key 'body.inertia' entry 2 = -1.0 kg m\^2 is out of range: accepted range is \[0, inf\)"),
    (edited("inertia = [[300.0, 5.0, 0.0], [5.0, 250.0, -3.0], [0.0, -3.0, 200.0]]", "inertia = [1.0, 1.0]"),
     "key 'body.inertia' must be 3 numbers"),
    (edited("length = 20.0", "length = -1.0"),
     MAG + r"key 'length' = -1.0 m is out of range: accepted range is \(0, inf\) m"),
    (edited("length = 20.0", "length = nan"), MAG + "key 'length' = nan m is out of range"),
    (edited("mass_per_length = 0.15", 'mass_per_length = "heavy"'),
     MAG + "key 'mass_per_length' must be a real number .* kg/m"),
    (edited("tip_mass = 2.0", "tip_mass = true"), MAG + "key 'tip_mass' must be a real number"),
    (edited("tip_mass = 2.0", "tip_mass = 2.0\ntip_weight = 19.6"), MAG + "give either 'tip_mass' or 'tip_weight'"),
    (edited("root = [0.7, 0.0, 0.1]", "root = [0.7, 0.0]"), MAG + r"key 'root' must be 3 numbers \[x, y, z\] m, got 2"),
    (edited("root = [0.7, 0.0, 0.1]", "root = [0.7, nan, 0.1]"), MAG + "key 'root' entry 2 = nan m is out of range"),
    (edited("root = [0.7, 0.0, 0.1]", "root = [0.7, 1" + "0" * 400 + ", 0.1]"),
     MAG + "key 'root' entry 2 = an integer of 401 digits m is out of range"),
    (edited("direction = [1.0, 0.0, 0.0]", "direction = [true, 0.0, 0.0]"),
     MAG + "key 'direction' entry 1 must be a finite real"),
    (edited("bending_stiffness = [2000.0, 1500.0]", "bending_stiffness = [2000.0, 0.0]"),
     MAG + r"key 'bending_stiffness' entry 2 = 0.0 N m\^2 is out of range"),
    (edited("bending_stiffness = [2000.0, 1500.0]", "bending_stiffness = [2000.0, 1500.0, 1.0]"),
     MAG + "key 'bending_stiffness' must be one number .* or two"),
    (edited("torsional_stiffness = 300.0", "torsional_stiffness = -300.0"),
     MAG + r"key 'torsional_stiffness' = -300.0 N m\^2 is out of range"),
    (edited("polar_inertia_per_length = 2e-4", "polar_inertia_per_length = -2e-4"),
     MAG + r"key 'polar_inertia_per_length' = -0.0002 kg m is out of range: accepted range is \[0, inf\) kg m"),
    (edited('name = "antenna"', 'name = "magnetometer"'), MAG + r"key 'name' is not unique \(booms 1 and 2\)"),
    (edited('name = "antenna"', "name = 2"), "boom 2: key 'name' must be a string"),
    (edited("length = 10.0\n", ""), "boom 'antenna': missing key 'length'"),
    (edited("length = 20.0", "length = 1e300"), MAG + "parameters too extreme for floating point"),
    (edited("mass_per_length = 0.15", "mass_per_length = 1e-300"),
     MAG + r"parameters too extreme .* frequency scale sqrt\(EI_1/rho\)/L\^2 is"),
    (edited('units = "SI"', 'units = "metric"'), "key 'units' must be"),
    (edited('units = "SI"\n', ""), "missing key 'units'"),
    (edited("mass = 500.0\n", ""), "missing key 'body.mass' \\(or 'body.weight'\\)"),
    (edited('units = "SI"', 'units = "US"').replace("tip_mass = 2.0", "tip_weight = -2.0"),
     MAG + "key 'tip_weight' = -2.0 lb is out of range"),
])
def test_a_bad_file_is_one_line_naming_the_boom_and_the_key(tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ValueError, match=f"^{path}: .*{message}") as error:
        Satellite.from_toml(path)
    assert "\n" not in str(error.value)


BODY = {"mass": 1.0, "inertia": [1.0, 1.0, 1.0]}
BOOM = {"root": [0, 0, 0], "direction": [1, 0, 0], "length": 1.0, "mass_per_length": 1.0,
        "bending_stiffness": 1.0}


@pytest.mark.parametrize("document, message", [
    ({"units": "SI", "body": BODY, "boom": []}, "no boom"),
    ({"units": "SI", "body": BODY, "boom": BOOM}, r"key 'boom' must be an array of tables \(\[\[boom\]\]\)"),
    ({"units": "SI", "body": BODY, "boom": [BOOM] * (MAX_BOOMS + 1)}, f"accepted range is 1 to {MAX_BOOMS} booms"),
    ({"units": "SI", "body": BODY}, "missing key 'boom'"),
    ({"units": "SI", "boom": [BOOM]}, "missing key 'body'"),
    ({"units": "SI", "body": {"mass": 1.0}, "boom": [BOOM]}, "missing key 'body.inertia'"),
    ({"units": "SI", "body": BODY, "boom": [3.0]}, "boom 1: must be a .* table"),
    ({"units": "SI", "body": {"mass": 1.0, "inertia": [0.0, 1.0, 1.0]}, "boom": [BOOM]},
     r"rigid-body mass matrix is not positive definite: .* kg m\^2, the smallest about the axis \[1, 0, 0\]"),
])
def test_a_bad_mapping_is_one_line(document, message):
    with pytest.raises(ValueError, match=f"^here: .*{message}") as error:
        GeneralSatellite.from_mapping(document, source="here")
    assert "\n" not in str(error.value)


def test_direct_construction_errors_name_the_boom_and_the_key():
    boom = dict(root=[0, 0, 0], direction=[1, 0, 0], length=1.0, mass_per_length=1.0, bending_stiffness=1.0)
    with pytest.raises(ValueError, match="boom 'a': key 'lateral' is needed"):
        Boom(**{**boom, "bending_stiffness": [1.0, 2.0]}, name="a")
    with pytest.raises(ValueError, match="boom 'a': key 'length' = 0.0 is out of range"):
        Boom(**{**boom, "length": 0.0}, name="a")
    with pytest.raises(ValueError, match="boom 'a': key 'direction' must be 3 numbers"):
        Boom(**{**boom, "direction": 1.0}, name="a")
    with pytest.raises(ValueError, match="key 'body.inertia' breaks the triangle inequality"):
        RigidBody(1.0, [[1.0, 0, 0], [0, 1.0, 0], [0, 0, 2.5]])
    with pytest.raises(ValueError, match="key 'body.mass' must be a real number"):
        RigidBody(True, [1.0, 1.0, 1.0])
    body = RigidBody(1.0, [1.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="no boom"):
        GeneralSatellite(body, [])
    with pytest.raises(ValueError, match="units must be one of"):
        GeneralSatellite(body, [Boom(**boom)], units="metric")
    with pytest.raises(ValueError, match="boom 'boom_2': key 'name' is not unique"):
        GeneralSatellite(body, [Boom(**boom, name="boom_2"), Boom(**boom)])
    # a thin rod's inertia [0, I, I] is on the edge of the triangle inequality, and legal
    assert RigidBody(1.0, [0.0, 2.0, 2.0]).inertia[0, 0] == 0.0
    # a nearly, but not exactly, symmetric tensor from a user's tool is accepted and symmetrized
    body = RigidBody(1.0, [[2.0, 0.1 + 1e-12, 0], [0.1, 2.0, 0], [0, 0, 3.0]])
    np.testing.assert_array_equal(body.inertia, body.inertia.T)


def test_an_integer_too_long_for_python_names_the_file(tmp_path):
    path = tmp_path / "digits.toml"
    path.write_text(GENERAL.replace("length = 20.0", "length = 1" + "0" * 5000))
    with pytest.raises(ValueError, match="digits.toml: not valid TOML: Exceeds the limit"):
        Satellite.from_toml(path)
