"""Thrusters of the general satellite description: the [[thruster]] schema, names, units, the examples.

Expected values are written out by hand: a thruster on a boom acts at
r + d e (the boom's root plus the distance along its unit direction); a
force F at a point p has the moment p x F = (p_y F_z - p_z F_y,
p_z F_x - p_x F_z, p_x F_y - p_y F_x) about the body's centre of mass; and
1 lb = 0.45359237 kg * 9.80665 m/s^2 = 4.4482216152605 N, 1 ft = 0.3048 m
(exact by definition).
"""

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from statespace import Satellite
from statespace.general_satellite import (MAX_THRUSTERS, RESERVED_SIGNAL_NAMES, Boom, GeneralSatellite, RigidBody,
                                          Thruster)

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
GENERAL_EXAMPLES = ("science_satellite", "sail_cross", "four_booms_3d", "ats_d_general")
LB_N = 4.4482216152605           # N per lb (exact by definition)
FT_M = 0.3048

BASE = """\
name = "test satellite"
units = "SI"
[body]
mass = 100.0
inertia = [50.0, 60.0, 70.0]
[[boom]]
name = "mast"
root = [0.5, 0.0, 0.0]
direction = [1.0, 0.0, 0.0]
length = 4.0
mass_per_length = 0.2
bending_stiffness = 100.0
[[boom]]
name = "whip"
root = [0.0, 0.5, 0.0]
direction = [0.0, 3.0, 4.0]
length = 2.0
mass_per_length = 0.1
bending_stiffness = 50.0
"""
ON_BODY = """\
[[thruster]]
name = "jet"
position = [0.0, 0.9, 0.4]
direction = [0.0, 0.0, 2.0]
thrust = 0.5
"""
ON_BOOM = """\
[[thruster]]
name = "tip_jet"
boom = "whip"
distance = 1.5
direction = [1.0, 0.0, 0.0]
thrust = 0.25
"""
TEXT = BASE + ON_BODY + ON_BOOM
JET = "thruster 'jet': "
TIP = "thruster 'tip_jet': "


def read(tmp_path, text, name="sat.toml"):
    path = tmp_path / name
    path.write_text(text)
    return Satellite.from_toml(path)


def edited(old, new, text=TEXT):
    changed = text.replace(old, new, 1)
    assert changed != text
    return changed


def cross(p, f):
    """p x f, component by component."""
    return np.array([p[1] * f[2] - p[2] * f[1], p[2] * f[0] - p[0] * f[2], p[0] * f[1] - p[1] * f[0]])


# -- the schema ------------------------------------------------------------------------------------

def test_thrusters_are_read_on_the_body_and_on_a_boom(tmp_path):
    sat = read(tmp_path, TEXT)
    assert isinstance(sat, GeneralSatellite) and sat.thruster_names == ("jet", "tip_jet")
    jet, tip = sat.thrusters
    np.testing.assert_array_equal(jet.position, [0.0, 0.9, 0.4])
    np.testing.assert_array_equal(jet.direction, [0.0, 0.0, 1.0])          # made unit
    assert (jet.thrust, jet.boom, jet.distance, jet.on_boom) == (0.5, None, None, False)
    np.testing.assert_array_equal(jet.force, [0.0, 0.0, 0.5])
    assert jet.point(sat) is jet.position and jet.point() is jet.position
    assert (tip.position, tip.boom, tip.distance, tip.thrust, tip.on_boom) == (None, "whip", 1.5, 0.25, True)
    # on "whip": root (0, 0.5, 0), unit direction (0, 3, 4)/5 = (0, 0.6, 0.8), so 1.5 along it is
    # (0, 0.5 + 0.9, 1.2) = (0, 1.4, 1.2)
    np.testing.assert_allclose(tip.point(sat), [0.0, 1.4, 1.2], rtol=1e-15)
    with pytest.raises(ValueError, match="read-only"):
        jet.position[0] = 1.0
    with pytest.raises(ValueError, match="read-only"):
        tip.point(sat)[0] = 1.0


def test_unnamed_thrusters_are_numbered_and_none_is_the_default(tmp_path):
    text = BASE + ON_BODY.replace('name = "jet"\n', "") + ON_BOOM.replace('name = "tip_jet"\n', "")
    assert read(tmp_path, text).thruster_names == ("thruster_1", "thruster_2")
    plain = read(tmp_path, BASE)
    assert plain.thrusters == () and plain.thruster_names == ()
    assert GeneralSatellite.from_satellite(Satellite.ats_d()).thrusters == ()
    body = RigidBody(10.0, [1.0, 1.0, 1.0])
    boom = Boom(root=[0.5, 0, 0], direction=[1, 0, 0], length=2.0, mass_per_length=0.1, bending_stiffness=5.0)
    sat = GeneralSatellite(body, [boom], "SI", "s", [Thruster([0, 1, 0], 1.0, boom="boom_1", distance=2.0)])
    assert sat.thruster_names == ("thruster_1",)
    np.testing.assert_array_equal(sat.thrusters[0].point(sat), [2.5, 0.0, 0.0])     # at the tip, exactly
    assert GeneralSatellite(body, [boom]).thrusters == ()                           # the old calls still work


def test_a_thruster_on_a_boom_needs_its_satellite_for_its_point():
    tip = Thruster([0, 0, 1], 1.0, boom="mast", distance=1.0, name="tip_jet")
    with pytest.raises(ValueError, match="thruster 'tip_jet' is on boom 'mast': its point needs the GeneralSatellite"):
        tip.point()
    body = RigidBody(10.0, [1.0, 1.0, 1.0])
    other = GeneralSatellite(body, [Boom(root=[0.5, 0, 0], direction=[1, 0, 0], length=2.0, mass_per_length=0.1,
                                         bending_stiffness=5.0, name="other")])
    with pytest.raises(ValueError, match="key 'boom' = 'mast' names no boom of 'satellite' \\(booms: other\\)"):
        tip.point(other)


# -- errors: one line naming the thruster and the key ---------------------------------------------

@pytest.mark.parametrize("text, message", [
    (edited("thrust = 0.5", "thrust = 0.5\ncolour = 1"), JET + r"unknown key 'colour' \(allowed: boom, direction"),
    (edited("direction = [0.0, 0.0, 2.0]", "direction = [0.0, 0.0, 0.0]"),
     JET + r"key 'direction' = \[0.0, 0.0, 0.0\] is zero: it must be a nonzero vector"),
    (edited("direction = [0.0, 0.0, 2.0]", "direction = [0.0, 2.0]"), JET + "key 'direction' must be 3 numbers"),
    (edited("direction = [0.0, 0.0, 2.0]", "direction = [0.0, nan, 1.0]"), JET + "key 'direction' entry 2 = nan"),
    (edited("thrust = 0.5", "thrust = nan"), JET + "key 'thrust' = nan N is out of range: accepted range is "
                                               r"\(0, inf\) N"),
    (edited("thrust = 0.5", "thrust = -0.5"), JET + "key 'thrust' = -0.5 N is out of range"),
    (edited("thrust = 0.5", "thrust = 0.0"), JET + "key 'thrust' = 0.0 N is out of range"),
    (edited("thrust = 0.5", "thrust = inf"), JET + "key 'thrust' = inf N is out of range"),
    (edited("thrust = 0.5", 'thrust = "strong"'), JET + "key 'thrust' must be a real number in .* N"),
    (edited("thrust = 0.5\n", ""), JET + "missing key 'thrust'"),
    (edited("direction = [0.0, 0.0, 2.0]\n", ""), JET + "missing key 'direction'"),
    (edited("position = [0.0, 0.9, 0.4]", "position = [0.0, 0.9]"), JET + r"key 'position' must be 3 numbers .* m"),
    (edited("position = [0.0, 0.9, 0.4]", "position = [0.0, inf, 0.4]"), JET + "key 'position' entry 2 = inf m"),
    (edited("position = [0.0, 0.9, 0.4]\n", ""), JET + "missing key 'position' .* or keys 'boom' and 'distance'"),
    (edited("position = [0.0, 0.9, 0.4]", 'position = [0.0, 0.9, 0.4]\nboom = "mast"\ndistance = 1.0'),
     JET + "give either key 'position' .* or keys 'boom' and 'distance' .*, not both"),
    (edited("position = [0.0, 0.9, 0.4]", "position = [0.0, 0.9, 0.4]\ndistance = 1.0"),
     JET + "give either key 'position' .* not both"),
    (edited("distance = 1.5\n", ""), TIP + "key 'boom' needs key 'distance'"),
    (edited('boom = "whip"\n', ""), TIP + "key 'distance' needs key 'boom'"),
    (edited('boom = "whip"', 'boom = "mats"'), TIP + r"key 'boom' = 'mats' names no boom \(booms: mast, whip\)"),
    (edited('boom = "whip"', "boom = 3"), TIP + "key 'boom' must be the name of a boom"),
    (edited("distance = 1.5", "distance = 2.1"), TIP + r"key 'distance' = 2.1 m is off boom 'whip': accepted range "
                                                      r"is \[0, 2.0\] m"),
    (edited("distance = 1.5", "distance = -0.1"), TIP + r"key 'distance' = -0.1 m is out of range: accepted range "
                                                       r"is \[0, inf\) m"),
    (edited('name = "tip_jet"', 'name = "jet"'), JET + r"key 'name' is not unique \(thrusters 1 and 2\); boom and "
                                                      "thruster names must be unique together"),
    (edited('name = "tip_jet"', 'name = "mast"'), "thruster 'mast': " + r"key 'name' is not unique \(boom 1 and "
                                                                         r"thruster 2\)"),
    (edited('name = "tip_jet"', "name = 7"), "thruster 2: key 'name' must be a string"),
    (edited('name = "jet"', 'name = "jet 1"'), "thruster 'jet 1': key 'name' must be a Python identifier"),
    (edited('name = "jet"', 'name = "1jet"'), "thruster '1jet': key 'name' must be a Python identifier"),
    (edited('name = "jet"', 'name = "torque_x"'), "thruster 'torque_x': key 'name' is one of the plant's fixed "
                                                  "signal names"),
    (edited('name = "mast"', 'name = "rate_y"'), "boom 'rate_y': key 'name' is one of the plant's fixed signal"),
    (edited('name = "mast"', 'name = "antenna +y"'), "boom 'antenna \\+y': key 'name' must be a Python identifier "
                                                     ".* e.g. 'antenna_plus_y'"),
    (edited('name = "mast"', 'name = ""'), "boom '': key 'name' must be a Python identifier"),
])
def test_a_bad_thruster_is_one_line_naming_the_thruster_and_the_key(tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ValueError, match=f"^{path}: .*{message}") as error:
        Satellite.from_toml(path)
    assert "\n" not in str(error.value)


BODY = {"mass": 1.0, "inertia": [1.0, 1.0, 1.0]}
BOOM = {"root": [0, 0, 0], "direction": [1, 0, 0], "length": 1.0, "mass_per_length": 1.0, "bending_stiffness": 1.0}
THRUSTER = {"position": [0, 0, 0], "direction": [1, 0, 0], "thrust": 1.0}


@pytest.mark.parametrize("document, message", [
    ({"units": "SI", "body": BODY, "boom": [BOOM], "thruster": THRUSTER},
     r"key 'thruster' must be an array of tables \(\[\[thruster\]\]\)"),
    ({"units": "SI", "body": BODY, "boom": [BOOM], "thruster": [3.0]}, "thruster 1: must be a .* table"),
    ({"units": "SI", "body": BODY, "boom": [BOOM], "thruster": [THRUSTER] * (MAX_THRUSTERS + 1)},
     f"accepted range is 0 to {MAX_THRUSTERS} thrusters"),
])
def test_a_bad_thruster_list_is_one_line(document, message):
    with pytest.raises(ValueError, match=f"^here: .*{message}") as error:
        GeneralSatellite.from_mapping(document, source="here")
    assert "\n" not in str(error.value)


def test_the_paper_schema_refuses_thrusters_naming_the_general_schema(tmp_path):
    text = ('units = "US"\n[body]\nweight = 641.4\ninertia = 76.9\nradius = 2.0\n[booms]\nlength = 123.5\n'
            'mass_per_length = 0.8125e-3\nbending_stiffness = 26.0\ntip_weight = 16.0\n' + ON_BODY)
    with pytest.raises(ValueError, match=r"paper.toml: \[\[thruster\]\] tables belong to the general schema "
                                         r"\(\[\[boom\]\] tables.*single 'thruster' input acts at the root of "
                                         "boom 1") as error:
        read(tmp_path, text, "paper.toml")
    assert "\n" not in str(error.value)


def test_direct_construction_errors_name_the_thruster_and_the_key():
    with pytest.raises(ValueError, match="thruster 'a': key 'thrust' = 0.0 is out of range"):
        Thruster([1, 0, 0], 0.0, position=[0, 0, 0], name="a")
    with pytest.raises(ValueError, match="thruster: key 'direction' = .* is zero"):
        Thruster([0, 0, 0], 1.0, position=[0, 0, 0])
    with pytest.raises(ValueError, match="thruster 'a': give either key 'position'"):
        Thruster([1, 0, 0], 1.0, position=[0, 0, 0], boom="b", distance=0.0, name="a")
    with pytest.raises(ValueError, match="thruster: key 'name' must be a string"):
        Thruster([1, 0, 0], 1.0, position=[0, 0, 0], name=3)
    body = RigidBody(10.0, [1.0, 1.0, 1.0])
    boom = Boom(root=[0.5, 0, 0], direction=[1, 0, 0], length=2.0, mass_per_length=0.1, bending_stiffness=5.0)
    jet = Thruster([1, 0, 0], 1.0, position=[0, 0, 0])
    with pytest.raises(ValueError, match="thrusters must be a sequence of Thruster, got Thruster"):
        GeneralSatellite(body, [boom], thrusters=jet)
    with pytest.raises(ValueError, match="thruster 2 must be a Thruster, got dict"):
        GeneralSatellite(body, [boom], thrusters=[jet, {}])
    with pytest.raises(ValueError, match=r"thruster 'boom_1': key 'name' is not unique \(boom 1 and thruster 1\)"):
        GeneralSatellite(body, [boom], thrusters=[replace(jet, name="boom_1")])
    # the slack of DISTANCE_TOLERANCE at the tip: 1e-13 of the length beyond it is on the boom, 1e-11 is not
    GeneralSatellite(body, [boom], thrusters=[Thruster([0, 1, 0], 1.0, boom="boom_1", distance=2.0 * (1 + 1e-13))])
    with pytest.raises(ValueError, match="thruster 'thruster_1': key 'distance' = .* is off boom 'boom_1'"):
        GeneralSatellite(body, [boom], thrusters=[Thruster([0, 1, 0], 1.0, boom="boom_1", distance=2.0 * (1 + 1e-11))])
    assert len(RESERVED_SIGNAL_NAMES) == 15 and all(name.isidentifier() for name in RESERVED_SIGNAL_NAMES)


# -- units and export ------------------------------------------------------------------------------

def test_us_and_si_against_hand_values(tmp_path):
    us = read(tmp_path, edited('units = "SI"', 'units = "US"'))
    assert us.units == "US"
    si = us.to_si()
    jet, tip = si.thrusters
    assert jet.thrust == pytest.approx(0.5 * LB_N, rel=1e-15)                       # 2.22411080763025 N
    assert tip.thrust == pytest.approx(0.25 * LB_N, rel=1e-15)
    np.testing.assert_allclose(jet.position, [0.0, 0.9 * FT_M, 0.4 * FT_M], rtol=1e-15)
    assert tip.distance == pytest.approx(1.5 * FT_M, rel=1e-15) and tip.boom == "whip"
    np.testing.assert_array_equal(jet.direction, [0.0, 0.0, 1.0])
    np.testing.assert_allclose(tip.point(si), np.array([0.0, 1.4, 1.2]) * FT_M, rtol=1e-15)
    back = si.in_units("US")
    for mine, theirs in zip(back.thrusters, us.thrusters):
        assert mine.thrust == pytest.approx(theirs.thrust, rel=1e-15)
        np.testing.assert_allclose(mine.point(back), theirs.point(us), rtol=1e-15)
    # SI to US: 1 N = 1/4.4482216152605 lb
    si_file = read(tmp_path, TEXT)
    assert si_file.in_units("US").thrusters[0].thrust == pytest.approx(0.5 / LB_N, rel=1e-15)
    # a thruster at the very tip stays on its boom through the conversion
    at_tip = read(tmp_path, edited("distance = 1.5", "distance = 2.0"))
    for units in ("US", "SI"):
        assert at_tip.in_units("US").in_units(units).thrusters[1].distance == pytest.approx(
            2.0 if units == "SI" else 2.0 / FT_M, rel=1e-15)


@pytest.mark.parametrize("name", GENERAL_EXAMPLES)
def test_as_dict_reads_back_to_an_equal_satellite(name):
    sat = Satellite.from_toml(EXAMPLES / f"{name}.toml")
    document = json.loads(json.dumps(sat.as_dict()))
    assert GeneralSatellite.from_mapping(document) == sat
    entries = document["thruster"]
    assert [entry["name"] for entry in entries] == list(sat.thruster_names)
    on_boom = [entry for entry in entries if "boom" in entry]
    assert all(set(entry) == {"name", "boom", "distance", "direction", "thrust"} for entry in on_boom)
    assert all(set(entry) == {"name", "position", "direction", "thrust"} for entry in entries if "boom" not in entry)
    other = "US" if sat.units == "SI" else "SI"
    assert GeneralSatellite.from_mapping(json.loads(json.dumps(sat.in_units(other).as_dict()))) == sat.in_units(other)


def test_as_dict_round_trip_with_a_boom_thruster(tmp_path):
    sat = read(tmp_path, TEXT)
    document = sat.as_dict()
    assert document["thruster"][1] == {"name": "tip_jet", "boom": "whip", "distance": 1.5,
                                       "direction": [1.0, 0.0, 0.0], "thrust": 0.25}
    assert GeneralSatellite.from_mapping(document) == sat
    assert GeneralSatellite.from_mapping(read(tmp_path, BASE).as_dict()).thrusters == ()
    assert hash(sat) == hash(GeneralSatellite.from_mapping(document))


# -- the examples ------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", GENERAL_EXAMPLES)
def test_each_example_has_six_body_couples_of_pure_torque(name):
    sat = Satellite.from_toml(EXAMPLES / f"{name}.toml")
    assert all(boom.name.isidentifier() for boom in sat.booms)
    thrusters = {t.name: t for t in sat.thrusters}
    low, high = (1e-3, 1e-2) if sat.units == "US" else (0.1, 1.0)                 # lb | N
    for axis, index in (("roll", 0), ("pitch", 1), ("yaw", 2)):
        for sign, value in (("plus", 1.0), ("minus", -1.0)):
            a, b = thrusters.pop(f"{axis}_{sign}_a"), thrusters.pop(f"{axis}_{sign}_b")
            assert not a.on_boom and not b.on_boom
            assert low <= a.thrust == b.thrust <= high
            fa, fb = a.thrust * a.direction, b.thrust * b.direction
            assert np.all(fa + fb == 0), (a.name, fa, fb)                              # forces cancel exactly
            torque = cross(a.position, fa) + cross(b.position, fb)
            assert torque[index] * value > 0, (a.name, torque)
            others = [torque[i] for i in range(3) if i != index]
            assert np.all(np.abs(others) <= 1e-15 * abs(torque[index])), (a.name, torque)
    if name == "science_satellite":
        # the 13th: on the magnetometer's tip, firing along +z
        extra, = thrusters.values()
        assert (extra.name, extra.boom, extra.distance) == ("magnetometer_tip_z", "magnetometer", 20.0)
        # root (0.7, 0, 0.1) + 20 (1, 0, 0)
        np.testing.assert_array_equal(extra.point(sat), [20.7, 0.0, 0.1])
        np.testing.assert_array_equal(extra.direction, [0.0, 0.0, 1.0])
    else:
        assert thrusters == {}


def test_example_thrusters_sit_on_the_body_surface():
    """Each body thruster of an example sits on a face of the body's box (the axis of its largest
    coordinate) and exhausts outward from it: its force never points out of that face."""
    for name in GENERAL_EXAMPLES:
        sat = Satellite.from_toml(EXAMPLES / f"{name}.toml")
        for thruster in sat.thrusters:
            if thruster.on_boom:
                continue
            p = thruster.position
            face = int(np.argmax(np.abs(p)))
            assert np.abs(p[face]) >= np.max(np.abs(np.delete(p, face))), (name, thruster.name)
            assert thruster.direction[face] * np.sign(p[face]) <= 0, (name, thruster.name)
