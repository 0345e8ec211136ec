"""Tests written against surviving mutants of statespace/general_satellite.py (docs/mutation.md).

Each test names its independent reference: the documented accepted ranges
and the one-line error messages (which must name the part, the key, the
value and the range), the documented rule of `_brief` (a value shown by its
repr, cut to 80 characters with "..."), unit conversions by their exact
definitions (1 ft = 0.3048 m, 1 lb = 0.45359237 kg, g0 = 9.80665 m/s^2, so
1 lbf = 4.4482216152605 N and 1 slug = 4.4482216152605 / 0.3048 kg), JSON
round trips, and the hash/equality contract (equal objects hash equal).
"""

import json
from fractions import Fraction

import numpy as np
import pytest

from statespace import Satellite
from statespace.general_satellite import Boom, GeneralSatellite, RigidBody, Thruster
from statespace.limits import MAX_BOOMS

FT_M = 0.3048                                  # m per ft, exact
LBF_N = 0.45359237 * 9.80665                   # N per lbf, exact: 4.4482216152605
SLUG_KG = LBF_N / FT_M                         # kg per slug: 1 lbf s^2 / ft

BODY = {"mass": 1.0, "inertia": [1.0, 1.0, 1.0]}
BOOM = {"root": [0, 0, 0], "direction": [1, 0, 0], "length": 1.0, "mass_per_length": 1.0,
        "bending_stiffness": 1.0}


def a_boom(**changes):
    return Boom(**{"root": [0.5, 0, 0], "direction": [1, 0, 0], "length": 2.0, "mass_per_length": 0.1,
                   "bending_stiffness": 5.0, **changes})


def a_satellite(**changes):
    return GeneralSatellite(**{"body": RigidBody(10.0, [1.0, 1.0, 1.0]), "booms": [a_boom(name="mast")],
                               **changes})


def message_of(call, *args, **kwargs):
    with pytest.raises(ValueError) as error:
        call(*args, **kwargs)
    return str(error.value)


# -- _brief: a value in a message is its repr cut to 80 characters ---------------------------------

def test_a_value_in_a_message_is_its_repr_cut_to_80_characters():
    """Reference: the documented rule of `_brief` (repr, at most 80 characters, cut ones end in "...")
    and Python's repr of bytes, b'...' (the length plus 3)."""
    def shown(name):
        text = message_of(a_satellite, name=name)
        prefix = f"name must be a string, got {type(name).__name__} "
        assert text.startswith(prefix)
        return text[len(prefix):]

    assert shown(b"ab") == "b'ab'"                                        # short: whole
    assert shown(b"x" * 77) == "b'" + "x" * 77 + "'"                      # 80 characters: whole
    assert shown(b"x" * 78) == "b'" + "x" * 75 + "..."                    # 81: cut to 80
    assert shown(b"y" * 500) == "b'" + "y" * 75 + "..."
    assert len(shown(b"y" * 500)) == 80
    assert shown(10 ** 5000) == "<int too large to show>"                 # no repr beyond 4300 digits


# -- equality and hashing field by field -----------------------------------------------------------

def test_equality_looks_into_tuple_fields():
    """Reference: the description itself: booms of different stiffness, satellites of different booms,
    are different descriptions."""
    soft = a_boom(bending_stiffness=[1.0, 2.0], lateral=[0, 1, 0])
    stiff = a_boom(bending_stiffness=[1.0, 3.0], lateral=[0, 1, 0])
    assert soft != stiff and soft == a_boom(bending_stiffness=[1.0, 2.0], lateral=[0, 1, 0])
    assert a_satellite(booms=[soft]) != a_satellite(booms=[stiff])
    assert a_satellite(booms=[soft]) == a_satellite(booms=[soft])


def test_equal_descriptions_hash_equal_and_different_ones_apart():
    """Reference: the hash contract (a == b implies hash(a) == hash(b)), and that the hash of the
    fields tells different descriptions apart (a set of distinct booms has distinct hashes)."""
    booms = [a_boom(length=length) for length in (1.0, 2.0, 3.0, 4.0)]
    assert hash(booms[0]) == hash(a_boom(length=1.0))
    assert len({hash(boom) for boom in booms}) == 4
    assert len(set(booms + [a_boom(length=1.0)])) == 4
    bodies = [RigidBody(m, [1.0, 2.0, 2.5]) for m in (1.0, 2.0)]
    assert hash(bodies[0]) == hash(RigidBody(1.0, [1.0, 2.0, 2.5])) and hash(bodies[0]) != hash(bodies[1])
    sats = [a_satellite(), a_satellite(booms=[a_boom(name="mast", length=3.0)])]
    assert hash(sats[0]) == hash(a_satellite()) and hash(sats[0]) != hash(sats[1])
    jets = [Thruster([1, 0, 0], thrust, position=[0, 0, 0]) for thrust in (1.0, 2.0)]
    assert hash(jets[0]) == hash(Thruster([1, 0, 0], 1.0, position=[0, 0, 0])) and hash(jets[0]) != hash(jets[1])


# -- Thruster: direct construction -----------------------------------------------------------------

def test_a_thruster_made_directly_holds_checked_values():
    """Reference: the documented attributes (direction a read-only unit array, position a read-only
    array, thrust and distance floats), the documented range of distance, [0, length] (0: the root),
    and a JSON round trip of `as_dict` ("a JSON-ready nested dict")."""
    jet = Thruster([0, 0, -2], Fraction(1, 2), position=(0, -0.5, 1), name="roll")
    assert isinstance(jet.direction, np.ndarray) and jet.direction.tolist() == [0.0, 0.0, -1.0]
    assert isinstance(jet.position, np.ndarray) and jet.position.tolist() == [0.0, -0.5, 1.0]
    assert not jet.direction.flags.writeable and not jet.position.flags.writeable
    assert type(jet.thrust) is float and jet.thrust == 0.5
    at_root = Thruster([0, 1, 0], 2, boom="mast", distance=Fraction(0), name="at_root")
    assert type(at_root.distance) is float and at_root.distance == 0.0
    assert type(Thruster([0, 1, 0], 2, boom="mast", distance=Fraction(3, 2)).distance) is float
    sat = a_satellite(thrusters=[jet, at_root])
    np.testing.assert_array_equal(at_root.point(sat), [0.5, 0.0, 0.0])          # the root of "mast"
    document = json.loads(json.dumps(sat.as_dict()))
    assert document["thruster"][0]["thrust"] == 0.5 and document["thruster"][1]["distance"] == 0.0
    assert GeneralSatellite.from_mapping(document) == sat


@pytest.mark.parametrize("kwargs, message", [
    (dict(position=[0, 0, 0], name=3), "thruster: key 'name' must be a string, got int 3"),
    (dict(position=[0, 0, 0], name="jet 1"),
     "thruster 'jet 1': key 'name' must be a Python identifier (letters, digits and underscores, not starting with "
     "a digit, e.g. 'antenna_plus_y'): signal names are built from it"),
    (dict(position=[0, 0, 0], name="torque_x"),
     "thruster 'torque_x': key 'name' is one of the plant's fixed signal names (torque_x, torque_y, torque_z, "
     "force_x, force_y, force_z, attitude_x, attitude_y, attitude_z, rate_x, rate_y, rate_z, translation_x, "
     "translation_y, translation_z); choose another"),
    (dict(direction=[0, 0, 0], position=[0, 0, 0], name="a"),
     "thruster 'a': key 'direction' = [0.0, 0.0, 0.0] is zero: it must be a nonzero vector"),
    (dict(thrust=0.0, position=[0, 0, 0], name="a"),
     "thruster 'a': key 'thrust' = 0.0 is out of range: accepted range is (0, inf), finite"),
    (dict(name="a"), "thruster 'a': missing key 'position' (a point on the body) or keys 'boom' and 'distance' "
                     "(a point on a boom)"),
    (dict(position=[0, 0, 0]), None),
    (dict(position=[0, 0, 0], boom="mast", distance=0.0, name="a"),
     "thruster 'a': give either key 'position' (on the body) or keys 'boom' and 'distance' (on a boom), "
     "not both ('position' and 'boom' given)"),
    (dict(position=[0, 0, 0], distance=0.0, name="a"),
     "thruster 'a': give either key 'position' (on the body) or keys 'boom' and 'distance' (on a boom), "
     "not both ('position' and 'distance' given)"),
    (dict(position=[0, 0], name="a"), "thruster 'a': key 'position' must be 3 numbers [x, y, z], got 2 values"),
    (dict(boom=3, distance=1.0, name="a"), "thruster 'a': key 'boom' must be the name of a boom (a string), got int 3"),
    (dict(boom="mast", distance=-1.0, name="a"),
     "thruster 'a': key 'distance' = -1.0 is out of range: accepted range is [0, inf), finite"),
    (dict(boom="mast", name="a"), "thruster 'a': key 'boom' needs key 'distance', from the root of boom 'mast' "
                                  "along it"),
    (dict(distance=1.0, name="a"), "thruster 'a': key 'distance' needs key 'boom', the name of the boom it is "
                                   "measured along"),
])
def test_a_bad_thruster_is_one_exact_line(kwargs, message):
    """Reference: the module's rule for messages: one line naming the thruster, the key, the value
    given and what is accepted."""
    arguments = {"direction": [1, 0, 0], "thrust": 1.0, **kwargs}
    if message is None:                                           # the control: a good thruster
        assert Thruster(**arguments).thrust == 1.0
    else:
        assert message_of(Thruster, **arguments) == message


def test_the_point_of_a_thruster_on_a_boom_messages():
    """Reference: the documented errors of `Thruster.point` (no satellite, or one without that boom),
    naming what was given and the booms there are, as a comma-separated list."""
    tip = Thruster([0, 0, 1], 1.0, boom="whip", distance=1.0, name="tip_jet")
    assert message_of(tip.point, 3) == ("thruster 'tip_jet' is on boom 'whip': its point needs the GeneralSatellite "
                                        "that carries it, got int")
    sat = a_satellite(booms=[a_boom(name="mast"), a_boom(name="aerial", root=[0, 0.5, 0], direction=[0, 1, 0])])
    assert message_of(tip.point, sat) == ("thruster 'tip_jet': key 'boom' = 'whip' names no boom of 'satellite' "
                                          "(booms: mast, aerial)")
    # on "aerial": root (0, 0.5, 0) + 1.5 (0, 1, 0)
    on_aerial = Thruster([0, 0, 1], 1.0, boom="aerial", distance=1.5)
    np.testing.assert_array_equal(on_aerial.point(sat), [0.0, 2.0, 0.0])


# -- GeneralSatellite.from_satellite ---------------------------------------------------------------

def test_from_satellite_refusals_name_the_argument_and_its_range():
    """Reference: the documented range of axial_inertia, >= 0 (US units: slug ft^2), and the
    documented refusal of a body with no inertia about the boom axis x (a singular mass matrix)."""
    assert message_of(GeneralSatellite.from_satellite, a_satellite()) == \
        "satellite must be a Satellite, got GeneralSatellite"
    paper = Satellite.ats_d()
    assert message_of(GeneralSatellite.from_satellite, paper, axial_inertia=-1.0) == \
        "axial_inertia = -1.0 slug ft^2 is out of range: accepted range is [0, inf) slug ft^2, finite"
    text = message_of(GeneralSatellite.from_satellite, paper, axial_inertia=0.0)      # in range, but singular
    assert text.startswith("the rigid-body mass matrix is not positive definite: ")
    assert "the smallest about the axis [1, 0, 0]" in text


# -- GeneralSatellite.from_mapping: exact messages, defaults, bounds -------------------------------

def document(**changes):
    return {"units": "SI", "body": dict(BODY), "boom": [dict(BOOM)], **changes}


@pytest.mark.parametrize("given, message", [
    ([], "must be a mapping of the TOML layout, got list"),
    ({"booms": {}, "boom": []}, "both schemas in one file: give either [[boom]] tables (the general schema) or one "
                                "[booms] table (the paper's symmetric pair), not both"),
    ({"booms": {}}, "key 'booms' is the paper's schema (read it with Satellite.from_mapping, convert it with "
                    "GeneralSatellite.from_satellite); the general schema has [[boom]] tables"),
    (document(colour=1), "unknown key 'colour' (allowed: body, boom, name, thruster, units)"),
    (document(body={**BODY, "radius": 1.0}),
     "unknown key 'body.radius' (allowed: inertia, mass, weight); in the general schema each [[boom]] has its "
     "own 'root'"),
    (document(body={**BODY, "colour": 1.0}), "unknown key 'body.colour' (allowed: inertia, mass, weight)"),
    (document(boom=[{**BOOM, "radius": 1.0}]),
     "boom 'boom_1': unknown key 'radius' (allowed: bending_stiffness, direction, lateral, length, mass_per_length, "
     "name, polar_inertia_per_length, root, tip_inertia, tip_mass, tip_weight, torsional_stiffness)"),
    ({"body": BODY, "boom": [BOOM]}, "missing key 'units' (\"US\" or \"SI\")"),
    (document(units="metric"), "key 'units' must be \"US\" or \"SI\", got 'metric'"),
    (document(name=7), "key 'name' must be a string, got int"),
    ({"units": "SI", "boom": [BOOM]}, "missing key 'body' (a [body] table with mass or weight, and inertia)"),
    (document(body=[1.0]), "key 'body' must be a table, got list"),
    (document(body={"inertia": [1.0, 1.0, 1.0]}), "missing key 'body.mass' (or 'body.weight')"),
    (document(body={**BODY, "weight": 1.0}), "give either 'body.mass' or 'body.weight', not both"),
    (document(body={"mass": -1.0, "inertia": [1.0, 1.0, 1.0]}),
     "key 'body.mass' = -1.0 kg is out of range: accepted range is [0, inf) kg, finite"),
    (document(units="US", body={"weight": -1.0, "inertia": [1.0, 1.0, 1.0]}),
     "key 'body.weight' = -1.0 lb is out of range: accepted range is [0, inf) lb, finite"),
    (document(body={"mass": 1.0}), "missing key 'body.inertia' (3 principal moments or a 3x3 table)"),
    (document(body={"mass": 1.0, "inertia": [1.0, -1.0, 1.0]}),
     "key 'body.inertia' entry 2 = -1.0 kg m^2 is out of range: accepted range is [0, inf) kg m^2, finite"),
    ({"units": "SI", "body": BODY}, "missing key 'boom': the general schema has one [[boom]] table per boom"),
    (document(boom=BOOM), "key 'boom' must be an array of tables ([[boom]]), got dict"),
    (document(boom=[]), "no boom: a satellite of the general schema has at least 1 [[boom]] table"),
    (document(boom=[BOOM] * (MAX_BOOMS + 1)),
     f"{MAX_BOOMS + 1} [[boom]] tables: accepted range is 1 to {MAX_BOOMS} booms (statespace.limits.MAX_BOOMS)"),
])
def test_a_bad_mapping_is_one_exact_line(given, message):
    """Reference: the module's rule for messages (one line: the source, the key, the value given and
    what is accepted), the documented schema (its keys, sorted) and accepted ranges (masses, weights
    and moments >= 0 in kg | lb | kg m^2, 1 to MAX_BOOMS booms)."""
    assert message_of(GeneralSatellite.from_mapping, given, source="here") == f"here: {message}"


def test_from_mapping_defaults_and_the_edges_of_its_ranges():
    """Reference: the documented defaults (source "satellite description", name "satellite") and
    ranges: a body mass or weight of 0 is in [0, inf); exactly MAX_BOOMS booms are accepted; a
    weight W is a mass W / g0."""
    assert message_of(GeneralSatellite.from_mapping, {}) == \
        "satellite description: missing key 'units' (\"US\" or \"SI\")"
    assert GeneralSatellite.from_mapping(document()).name == "satellite"
    massless = GeneralSatellite.from_mapping(document(body={"mass": 0.0, "inertia": [1.0, 1.0, 1.0]}))
    assert massless.body.mass == 0.0 and massless.total_mass == 1.0                 # the boom only
    weightless = GeneralSatellite.from_mapping(document(body={"weight": 0.0, "inertia": [1.0, 1.0, 1.0]}))
    assert weightless.body.mass == 0.0
    tip_weightless = GeneralSatellite.from_mapping(document(boom=[{**BOOM, "tip_weight": 0.0}]))
    assert tip_weightless.booms[0].tip_mass == 0.0
    heavy = GeneralSatellite.from_mapping(document(body={"weight": 2 * 9.80665, "inertia": [1.0, 1.0, 1.0]}))
    assert heavy.body.mass == pytest.approx(2.0, rel=1e-15)
    most = GeneralSatellite.from_mapping(document(boom=[BOOM] * MAX_BOOMS))
    assert most.boom_names == tuple(f"boom_{k}" for k in range(1, MAX_BOOMS + 1))


# -- in_units and as_dict against hand values ------------------------------------------------------

def a_full_si_satellite():
    boom = Boom(root=[0.5, 0.25, 0.0], direction=[0, 1, 0], lateral=[1, 0, 0], length=2.0, mass_per_length=0.5,
                bending_stiffness=[3.0, 4.0], torsional_stiffness=5.0, polar_inertia_per_length=0.1, tip_mass=1.5,
                tip_inertia=[[0.2, 0.01, 0.0], [0.01, 0.3, 0.0], [0.0, 0.0, 0.4]], name="mast")
    jets = [Thruster([0, 0, 1], 2.0, position=[1.0, -0.5, 0.25], name="jet"),
            Thruster([1, 0, 0], 0.5, boom="mast", distance=1.5, name="tip_jet")]
    return GeneralSatellite(RigidBody(10.0, [[1.0, 0.1, 0.0], [0.1, 2.0, 0.0], [0.0, 0.0, 2.5]]), [boom],
                            units="SI", thrusters=jets)


def test_si_to_us_by_the_exact_definitions_of_the_units():
    """Reference: 1 ft = 0.3048 m, 1 lbf = 0.45359237 kg * 9.80665 m/s^2, 1 slug = 1 lbf s^2/ft,
    so kg -> slug / SLUG_KG, m -> ft / 0.3048, N m^2 -> lb ft^2 / (LBF_N 0.3048^2),
    kg m -> slug ft / (SLUG_KG 0.3048), kg m^2 -> slug ft^2 / (SLUG_KG 0.3048^2), kg/m -> slug/ft
    * 0.3048 / SLUG_KG."""
    si = a_full_si_satellite()
    us = si.in_units("US")
    boom, = us.booms
    close = dict(rtol=1e-14, atol=0)
    assert us.units == "US" and boom.name == "mast"
    assert us.body.mass == pytest.approx(10.0 / SLUG_KG, rel=1e-14)
    np.testing.assert_allclose(us.body.inertia, si.body.inertia / (SLUG_KG * FT_M ** 2), **close)
    np.testing.assert_allclose(boom.root, np.array([0.5, 0.25, 0.0]) / FT_M, **close)
    assert boom.length == pytest.approx(2.0 / FT_M, rel=1e-14)
    assert boom.mass_per_length == pytest.approx(0.5 * FT_M / SLUG_KG, rel=1e-14)
    np.testing.assert_allclose(boom.bending_stiffness, np.array([3.0, 4.0]) / (LBF_N * FT_M ** 2), **close)
    assert boom.torsional_stiffness == pytest.approx(5.0 / (LBF_N * FT_M ** 2), rel=1e-14)
    assert boom.polar_inertia_per_length == pytest.approx(0.1 / (SLUG_KG * FT_M), rel=1e-14)
    assert boom.tip_mass == pytest.approx(1.5 / SLUG_KG, rel=1e-14)
    np.testing.assert_allclose(boom.tip_inertia, si.booms[0].tip_inertia / (SLUG_KG * FT_M ** 2), **close)
    np.testing.assert_array_equal(boom.direction, [0.0, 1.0, 0.0])
    np.testing.assert_array_equal(boom.lateral, [1.0, 0.0, 0.0])
    jet, tip_jet = us.thrusters
    np.testing.assert_allclose(jet.position, np.array([1.0, -0.5, 0.25]) / FT_M, **close)
    assert jet.thrust == pytest.approx(2.0 / LBF_N, rel=1e-14) and tip_jet.thrust == pytest.approx(0.5 / LBF_N,
                                                                                                  rel=1e-14)
    assert tip_jet.on_boom and tip_jet.distance == pytest.approx(1.5 / FT_M, rel=1e-14)
    # and back: US -> SI by the inverse factors
    back = us.to_si()
    assert back.booms[0].torsional_stiffness == pytest.approx(5.0, rel=1e-14)
    assert back.booms[0].polar_inertia_per_length == pytest.approx(0.1, rel=1e-14)


def test_as_dict_holds_every_boom_quantity_and_reads_back():
    """Reference: the documented layout of `as_dict` (the TOML keys, inertias as 3x3 lists) and a
    JSON round trip through `from_mapping` to an equal satellite."""
    sat = a_full_si_satellite()
    entry = json.loads(json.dumps(sat.as_dict()))["boom"][0]
    assert entry["polar_inertia_per_length"] == 0.1 and entry["tip_mass"] == 1.5
    assert entry["tip_inertia"] == [[0.2, 0.01, 0.0], [0.01, 0.3, 0.0], [0.0, 0.0, 0.4]]
    assert entry["torsional_stiffness"] == 5.0 and entry["bending_stiffness"] == [3.0, 4.0]
    assert GeneralSatellite.from_mapping(sat.as_dict()) == sat


# -- from_mapping: booms and thrusters tables, and the checks of the whole -------------------------

JET = {"name": "jet", "position": [0.0, 0.5, 0.0], "direction": [0, 0, 1], "thrust": 1.0}
ON_BOOM = {"name": "tip_jet", "boom": "boom_1", "distance": 1.0, "direction": [0, 1, 0], "thrust": 0.5}


@pytest.mark.parametrize("given, message", [
    (document(boom=[3.0]), "boom 1: must be a [[boom]] table, got float"),
    (document(boom=[{**BOOM, "name": 2}]), "boom 1: key 'name' must be a string, got int 2"),
    (document(boom=[{**BOOM, "tip_inertia": [1.0, -1.0, 1.0]}]),
     "boom 'boom_1': key 'tip_inertia' entry 2 = -1.0 kg m^2 is out of range: accepted range is [0, inf) kg m^2, "
     "finite"),
    (document(boom=[{**BOOM, "name": "a", "bending_stiffness": [1.0, 2.0]}]),
     "boom 'a': key 'lateral' is needed: the bending stiffnesses differ (1.0 and 2.0), so the orientation of the "
     "cross-section matters"),
    (document(boom=[{**BOOM, "name": "a"}, {**BOOM, "name": "a"}]),
     "boom 'a': key 'name' is not unique (booms 1 and 2); boom and thruster names must be unique together"),
    (document(thruster={}), "key 'thruster' must be an array of tables ([[thruster]]), got dict"),
    (document(thruster=[JET] * 101),
     "101 [[thruster]] tables: accepted range is 0 to 100 thrusters (statespace.general_satellite.MAX_THRUSTERS)"),
    (document(thruster=[2.0]), "thruster 1: must be a [[thruster]] table, got float"),
    (document(thruster=[{**JET, "name": 7}]), "thruster 1: key 'name' must be a string, got int 7"),
    (document(thruster=[{**JET, "colour": 1}]),
     "thruster 'jet': unknown key 'colour' (allowed: boom, direction, distance, name, position, thrust)"),
    (document(thruster=[{"name": "jet", "position": [0, 0, 0], "thrust": 1.0}]),
     "thruster 'jet': missing key 'direction'"),
    (document(thruster=[{**JET, "direction": [0, 0]}]),
     "thruster 'jet': key 'direction' must be 3 numbers [x, y, z], got 2 values"),
    (document(thruster=[{**JET, "position": [0, 0]}]),
     "thruster 'jet': key 'position' must be 3 numbers [x, y, z] m, got 2 values"),
    (document(thruster=[{**JET, "thrust": 0.0}]),
     "thruster 'jet': key 'thrust' = 0.0 N is out of range: accepted range is (0, inf) N, finite"),
    (document(units="US", thruster=[{**JET, "thrust": -1.0}]),
     "thruster 'jet': key 'thrust' = -1.0 lb is out of range: accepted range is (0, inf) lb, finite"),
    (document(thruster=[{**ON_BOOM, "distance": -1.0}]),
     "thruster 'tip_jet': key 'distance' = -1.0 m is out of range: accepted range is [0, inf) m, finite"),
    (document(thruster=[{**JET, "boom": "boom_1"}]),
     "thruster 'jet': give either key 'position' (on the body) or keys 'boom' and 'distance' (on a boom), not both "
     "('position' and 'boom' given)"),
    (document(thruster=[{**ON_BOOM, "distance": 1.5}]),
     "thruster 'tip_jet': key 'distance' = 1.5 m is off boom 'boom_1': accepted range is [0, 1.0] m, its length"),
    (document(body={"mass": 1.0, "inertia": [0.0, 1.0, 1.0]}),
     "the rigid-body mass matrix is not positive definite: the principal moments of inertia about the centre of "
     "mass are [0, 1.20833333, 1.20833333] kg m^2, the smallest about the axis [1, 0, 0] (body axes), and each must "
     "exceed 1e-12 of the largest; give the body (key 'body.inertia') or the booms (polar_inertia_per_length, "
     "tip_inertia) inertia about that axis"),
])
def test_a_bad_boom_or_thruster_table_is_one_exact_line(given, message):
    """Reference: the module's rule for messages (one line: the source, the boom or thruster, the key,
    the value and the accepted range with its unit: m, N | lb, kg m^2; 0 to MAX_THRUSTERS = 100
    thrusters; a distance in [0, length]).  The singular case by hand: body 1 kg, inertia (0, 1, 1),
    and a unit rod of 1 kg along x from the origin: centre of mass (1/4, 0, 0); about it, around y and
    z, 1 + 1 (1/4)^2 + 1 (1/4)^2 + 1/12 = 29/24 = 1.20833333, around x 0."""
    assert message_of(GeneralSatellite.from_mapping, given, source="here") == f"here: {message}"


def test_from_mapping_reads_thrusters_named_and_numbered():
    """Reference: the documented schema: thrusters named by key 'name', default ``thruster_k`` (k from
    1, the place in the list), up to MAX_THRUSTERS = 100; a distance of 0 (the root) in [0, length]."""
    sat = GeneralSatellite.from_mapping(document(thruster=[JET, {**ON_BOOM, "distance": 0.0},
                                                           {k: v for k, v in JET.items() if k != "name"}]))
    assert sat.thruster_names == ("jet", "tip_jet", "thruster_3")
    assert sat.thrusters[1].distance == 0.0 and sat.thrusters[1].boom == "boom_1"
    np.testing.assert_array_equal(sat.thrusters[1].point(sat), [0.0, 0.0, 0.0])
    unnamed = {k: v for k, v in JET.items() if k != "name"}
    assert GeneralSatellite.from_mapping(document(thruster=[unnamed])).thruster_names == ("thruster_1",)
    most = GeneralSatellite.from_mapping(document(thruster=[unnamed] * 100))
    assert most.thruster_names[-1] == "thruster_100" and len(most.thrusters) == 100


# -- the positive definiteness of the inertia about the centre of mass -----------------------------

def test_definiteness_is_relative_to_the_largest_principal_moment():
    """Reference: the documented rule, each principal moment about the centre of mass must exceed
    1e-12 of the largest, whatever the satellite's size.  By hand: a body of 1 kg with inertia
    (I - n n^T) + eps n n^T, n = (1, 1, 1)/sqrt(3), and a unit rod of 1 kg from the origin along n: all
    mass on the line n, centre of mass 0.25 n, transverse moments 1 + 2 (1/4)^2 + 1/12 = 29/24 and
    eps about n.  eps = 0.7e-12 (29/24) is refused, 1.3e-12 (29/24) accepted; a satellite whose
    inertia entries are all below 1 is judged the same way."""
    n = np.ones(3) / np.sqrt(3.0)
    transverse = 29.0 / 24.0

    def rod_satellite(ratio):
        inertia = (np.eye(3) - np.outer(n, n)) + ratio * transverse * np.outer(n, n)
        return GeneralSatellite(RigidBody(1.0, inertia), [Boom(root=[0, 0, 0], direction=[1, 1, 1], length=1.0,
                                                               mass_per_length=1.0, bending_stiffness=1.0)])

    moments = np.linalg.eigvalsh(rod_satellite(1.3e-12).inertia_about_centre_of_mass)
    np.testing.assert_allclose(moments, [1.3e-12 * transverse, transverse, transverse], rtol=1e-3)
    text = message_of(rod_satellite, 0.7e-12)
    assert text.startswith("the rigid-body mass matrix is not positive definite: the principal moments of inertia "
                           "about the centre of mass are [8.45")
    assert "1.20833333, 1.20833333] kg m^2, the smallest about the axis [" in text
    assert "0.577350269, 0.577350269, 0.577350269] (body axes)" in text
    small = GeneralSatellite(RigidBody(0.1, [0.01, 0.01, 0.01]),
                             [Boom(root=[0.1, 0, 0], direction=[1, 0, 0], length=0.5, mass_per_length=0.1,
                                   bending_stiffness=1.0)])
    assert np.abs(small.inertia_about_centre_of_mass).max() < 1.0         # all entries below 1, accepted


def test_a_satellite_with_no_inertia_at_all_is_refused():
    """Reference: the documented refusal of a singular inertia about the centre of mass.  By hand: no
    body (mass 0, inertia 0) and one boom of mass 1e-310 kg (rho 1e-300 kg/m, L 1e-10 m) whose own
    inertia rho L^3/12 = 1e-330 underflows to 0 kg m^2: the inertia is exactly 0, its three moments 0."""
    boom = Boom(root=[0, 0, 0], direction=[1, 0, 0], length=1e-10, mass_per_length=1e-300, bending_stiffness=1e-300)
    text = message_of(GeneralSatellite, RigidBody(0.0, [0.0, 0.0, 0.0]), [boom])
    assert text.startswith("the rigid-body mass matrix is not positive definite: the principal moments of inertia "
                           "about the centre of mass are [0, 0, 0] kg m^2, the smallest about the axis [1, 0, 0] "
                           "(body axes), and each must exceed 1e-12 of the largest")


# -- GeneralSatellite: the thrusters given directly ------------------------------------------------

def test_thrusters_given_directly_are_checked_and_numbered():
    """Reference: the documented parameter: 0 to MAX_THRUSTERS = 100 Thruster objects in a sequence,
    an unnamed one named ``thruster_k`` (k from 1, its place), names unique among booms and thrusters,
    one on a boom naming an existing boom with a distance in [0, length] to DISTANCE_TOLERANCE = 1e-12
    of the length."""
    jet = Thruster([0, 0, 1], 1.0, position=[0, 0, 0])
    booms = [a_boom(name="mast"), a_boom(name="aerial", root=[0, 0.5, 0], direction=[0, 1, 0])]
    sat = a_satellite(booms=booms, thrusters=(jet, Thruster([0, 0, 1], 1.0, boom="aerial", distance=2.0)))
    assert sat.thruster_names == ("thruster_1", "thruster_2")
    assert sat.thrusters[0] == Thruster([0, 0, 1], 1.0, position=[0, 0, 0], name="thruster_1")
    np.testing.assert_array_equal(sat.thrusters[1].point(sat), [0.0, 2.5, 0.0])        # the tip of "aerial"
    at_bound = Thruster([0, 0, 1], 1.0, boom="mast", distance=2.0 * (1.0 + 1e-12), name="edge")
    assert a_satellite(thrusters=[at_bound]).thrusters[0].distance == 2.0 * (1.0 + 1e-12)
    assert a_satellite(thrusters=[jet] * 100).thruster_names[-1] == "thruster_100"
    cases = [
        (dict(thrusters={}), "thrusters must be a sequence of Thruster, got dict"),
        (dict(thrusters=jet), "thrusters must be a sequence of Thruster, got Thruster"),
        (dict(thrusters=[jet] * 101),
         "101 thrusters: accepted range is 0 to 100 thrusters (statespace.general_satellite.MAX_THRUSTERS)"),
        (dict(thrusters=[jet, {}]), "thruster 2 must be a Thruster, got dict"),
        (dict(thrusters=[Thruster([0, 0, 1], 1.0, position=[0, 0, 0], name="jet")] * 2),
         "thruster 'jet': key 'name' is not unique (thrusters 1 and 2); boom and thruster names must be unique "
         "together"),
        (dict(booms=booms, thrusters=[jet, Thruster([0, 0, 1], 1.0, position=[0, 0, 0], name="aerial")]),
         "thruster 'aerial': key 'name' is not unique (boom 2 and thruster 2); boom and thruster names must be "
         "unique together"),
        (dict(booms=booms, thrusters=[Thruster([0, 0, 1], 1.0, boom="whip", distance=1.0, name="a")]),
         "thruster 'a': key 'boom' = 'whip' names no boom (booms: mast, aerial)"),
        (dict(thrusters=[Thruster([0, 0, 1], 1.0, boom="mast", distance=2.1, name="a")]),
         "thruster 'a': key 'distance' = 2.1 m is off boom 'mast': accepted range is [0, 2.0] m, its length"),
    ]
    for changes, message in cases:
        assert message_of(a_satellite, **changes) == message


def test_the_parts_given_directly_are_checked_and_the_booms_numbered():
    """Reference: the documented parameters: body a RigidBody, booms a sequence of 1 to MAX_BOOMS = 20
    Boom objects, an unnamed one named ``boom_k`` (k from 1, its place); units "SI" or "US", kept as
    the plain str of that name."""
    body, boom = RigidBody(10.0, [1.0, 1.0, 1.0]), a_boom()
    assert GeneralSatellite(body, [boom, a_boom(name="mast"), boom]).boom_names == ("boom_1", "mast", "boom_3")
    si = GeneralSatellite(body, [boom], units=np.array(["SI"])[0])                  # a numpy str_
    assert type(si.units) is str and si.units == "SI"
    cases = [
        (({"mass": 1.0}, [boom]), "body must be a RigidBody, got dict"),
        ((body, {"a": boom}), "booms must be a sequence of Boom, got dict"),
        ((body, boom), "booms must be a sequence of Boom, got Boom"),
        ((body, []), "no boom: a satellite of the general schema has at least 1 boom ([[boom]] table)"),
        ((body, [boom] * (MAX_BOOMS + 1)),
         f"{MAX_BOOMS + 1} booms: accepted range is 1 to {MAX_BOOMS} booms (statespace.limits.MAX_BOOMS)"),
        ((body, [boom, {}]), "boom 2 must be a Boom, got dict"),
    ]
    for args, message in cases:
        assert message_of(GeneralSatellite, *args) == message


def test_a_unit_direction_is_kept_to_the_last_bit():
    """Reference: the documented rule: a vector whose squared length is 1 to 8 machine epsilons is
    kept as given (so that a direction written by `as_dict` reads back to the last bit), others are
    made unit.  (1 + 2^-50)^2 rounds to 1 + 2^-49 = 1 + 8 eps, on the bound; a normalized random
    vector whose re-normalization would move its last bits is kept too."""
    edge = 1.0 + 2.0 ** -50
    assert a_boom(direction=[edge, 0, 0]).direction.tolist() == [edge, 0.0, 0.0]
    unit = [0.18881711923692265, -0.19839032737660414, 0.9617636786063786]
    assert a_boom(direction=unit).direction.tolist() == unit
    assert a_boom(direction=[0, 3, 4]).direction.tolist() == [0.0, 0.6, 0.8]


def test_a_vector_of_the_wrong_kind_is_named_with_its_type_and_value():
    """Reference: the module's rule for messages: the key, what is accepted, and the value given
    (its type and repr)."""
    assert message_of(a_boom, direction=1.5, name="a") == \
        "boom 'a': key 'direction' must be 3 numbers [x, y, z], got float 1.5"
