"""Satellite description: validation, TOML input, units, totals.

Expected values are hand computations from Frisch (1968) Table 1.
"""

import re
import math

import pytest

from statespace import Satellite
from statespace.units import SI, US

G0_FT = 9.80665 / 0.3048          # standard gravity, ft/s^2 (exact definition)

ATS_D = dict(body_mass=641.4 / G0_FT, body_inertia=76.9, body_radius=2.0,
             boom_length=123.5, boom_mass_per_length=0.8125e-3,
             boom_bending_stiffness=26.0, tip_mass=16.0 / G0_FT)


def test_ats_d_preset_is_table_1():
    sat = Satellite.ats_d()
    assert sat.units == "US"
    for key, value in ATS_D.items():
        assert getattr(sat, key) == pytest.approx(value, rel=1e-15)


def test_totals_by_hand():
    sat = Satellite.ats_d()
    mass = (641.4 + 2 * 16.0) / G0_FT + 2 * 0.8125e-3 * 123.5
    assert sat.total_mass == pytest.approx(mass, rel=1e-14)
    # body + two rods from R = 2 to 125.5 ft + two tip masses at 125.5 ft
    inertia = 76.9 + 2 * (0.8125e-3 * (125.5**3 - 2.0**3) / 3 + 16.0 / G0_FT * 125.5**2)
    assert sat.total_inertia == pytest.approx(inertia, rel=1e-14)


def test_paper_ratios_by_hand():
    r = Satellite.ats_d().ratios
    wb = 0.8125e-3 * G0_FT * 123.5                 # boom weight, lb
    assert r.tip_to_boom_mass == pytest.approx(16.0 / wb, rel=1e-14)
    assert r.body_to_boom_mass == pytest.approx(641.4 / wb, rel=1e-14)
    assert r.body_to_boom_pair_inertia == pytest.approx(
        76.9 / (0.8125e-3 * 247.0**3 / 12), rel=1e-14)
    assert r.radius_ratio == pytest.approx(2.0 / 123.5, rel=1e-15)


def test_si_conversion_preserves_frequencies_and_totals():
    us = Satellite.ats_d()
    si = us.to_si()
    assert si.units == "SI"
    slug = 14.5939029372
    assert si.total_mass == pytest.approx(us.total_mass * slug, rel=1e-9)
    assert si.total_inertia == pytest.approx(us.total_inertia * slug * 0.3048**2, rel=1e-9)
    assert si.frequency_scale == pytest.approx(us.frequency_scale, rel=1e-13)
    assert vars(si.ratios) == pytest.approx(vars(us.ratios), rel=1e-13)
    back = si.in_units("US")
    for key in ATS_D:
        assert getattr(back, key) == pytest.approx(getattr(us, key), rel=1e-14)


def test_unit_constants():
    assert US.kg_per_mass == pytest.approx(14.5939029372, rel=1e-11)
    assert US.n_per_force == pytest.approx(4.4482216152605, rel=1e-14)
    assert SI.standard_gravity == 9.80665


@pytest.mark.parametrize("name", ["boom_length", "boom_mass_per_length", "boom_bending_stiffness"])
@pytest.mark.parametrize("value", [0.0, -1.0])
def test_strictly_positive_parameters(name, value):
    with pytest.raises(ValueError, match=rf"{name} = {value!r}.*\(0, inf\)"):
        Satellite(**{**ATS_D, name: value})


@pytest.mark.parametrize("name", ["body_mass", "body_inertia", "body_radius", "tip_mass"])
def test_non_negative_parameters(name):
    Satellite(**{**ATS_D, name: 0.0})          # the paper's limiting cases are legal
    with pytest.raises(ValueError, match=rf"{name} = -0.5.*\[0, inf\)"):
        Satellite(**{**ATS_D, name: -0.5})


@pytest.mark.parametrize("name", list(ATS_D))
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_parameters(name, value):
    with pytest.raises(ValueError, match=name):
        Satellite(**{**ATS_D, name: value})


@pytest.mark.parametrize("value", ["1.0", None, True, [1.0]])
def test_wrong_types(value):
    with pytest.raises(ValueError, match="boom_length"):
        Satellite(**{**ATS_D, "boom_length": value})


def test_unknown_unit_system():
    with pytest.raises(ValueError, match="units"):
        Satellite(**ATS_D, units="cgs")


def test_from_weights_and_from_si():
    sat = Satellite.from_weights(body_weight=9.80665 * 2, tip_weight=9.80665, units="SI",
                                 body_inertia=1.0, body_radius=0.5, boom_length=10.0,
                                 boom_mass_per_length=0.1, boom_bending_stiffness=5.0)
    assert sat.body_mass == pytest.approx(2.0, rel=1e-15)
    assert sat.tip_mass == pytest.approx(1.0, rel=1e-15)
    si = Satellite.from_si(body_mass=2.0, body_inertia=1.0, body_radius=0.5, boom_length=10.0,
                           boom_mass_per_length=0.1, boom_bending_stiffness=5.0, tip_mass=1.0)
    assert si.units == "SI" and si.total_mass == pytest.approx(2.0 + 2 * (1.0 + 1.0))
    with pytest.raises(ValueError, match="tip_weight"):
        Satellite.from_weights(body_weight=1.0, tip_weight=-1.0, body_inertia=1.0,
                               body_radius=0.5, boom_length=10.0,
                               boom_mass_per_length=0.1, boom_bending_stiffness=5.0)


ISSUE_TOML = """
name = "ATS-D double-beam model"
units = "US"
[body]
weight = 641.4
inertia = 76.9
radius = 2.0
[booms]
length = 123.5
mass_per_length = 0.8125e-3
bending_stiffness = 26.0
tip_weight = 16.0
"""


def test_toml_of_the_issue_is_the_preset(tmp_path):
    path = tmp_path / "ats_d.toml"
    path.write_text(ISSUE_TOML)
    assert Satellite.from_toml(path) == Satellite.ats_d()


def test_toml_with_masses_in_si(tmp_path):
    path = tmp_path / "si.toml"
    path.write_text('units = "SI"\n[body]\nmass = 100\ninertia = 10\nradius = 1\n'
                    '[booms]\nlength = 20\nmass_per_length = 0.05\nbending_stiffness = 30\n'
                    'tip_mass = 0.5\n')
    sat = Satellite.from_toml(path)
    assert (sat.units, sat.body_mass, sat.tip_mass, sat.name) == ("SI", 100.0, 0.5, "satellite")


@pytest.mark.parametrize("edit, key", [
    (lambda t: t.replace("radius = 2.0", "radius = 2.0\ncolour = 3"), "body.colour"),
    (lambda t: t.replace("length = 123.5\n", ""), "booms.length"),
    (lambda t: t.replace("inertia = 76.9", 'inertia = "76.9"'), "body.inertia"),
    (lambda t: t.replace("tip_weight = 16.0", "tip_weight = 16.0\ntip_mass = 0.5"), "booms.tip_mass"),
    (lambda t: t.replace('units = "US"', 'units = "imperial"'), "units"),
    (lambda t: t.replace('units = "US"\n', ""), "units"),
    (lambda t: t + "\nextra = 1\n", "extra"),
    (lambda t: t.replace("weight = 641.4\n", ""), "body.mass"),
    (lambda t: t.replace("length = 123.5", "length = -1.0"), "booms.length"),
    (lambda t: t.replace("tip_weight = 16.0", "tip_weight = -1.0"), "booms.tip_weight"),
    (lambda t: t.replace("length = 123.5", "length = 1e300"), "total inertia"),
])
def test_toml_errors_name_the_key(tmp_path, edit, key):
    path = tmp_path / "bad.toml"
    path.write_text(edit(ISSUE_TOML))
    with pytest.raises(ValueError, match=key.replace(".", r"\.")):
        Satellite.from_toml(path)


def test_toml_missing_file_and_bad_syntax(tmp_path):
    with pytest.raises(ValueError, match="not found"):
        Satellite.from_toml(tmp_path / "nope.toml")
    path = tmp_path / "broken.toml"
    path.write_text("units = \n")
    with pytest.raises(ValueError, match="TOML"):
        Satellite.from_toml(path)


def test_toml_file_that_is_not_a_file_or_not_utf8_names_the_file(tmp_path):
    with pytest.raises(ValueError, match="is a directory"):
        Satellite.from_toml(tmp_path)
    path = tmp_path / "latin1.toml"
    path.write_bytes(ISSUE_TOML.replace("ATS-D", "ATS-D \xe9t\xe9").encode("latin-1"))
    with pytest.raises(ValueError, match="latin1.toml: not a UTF-8"):
        Satellite.from_toml(path)
    with pytest.raises(ValueError, match="path must be a file name"):
        Satellite.from_toml(None)


@pytest.mark.parametrize("attribute, value, derived", [
    ("boom_length", 1e300, "total inertia"),          # (R + L0)^3 overflows
    ("boom_length", 1e-300, "frequency scale"),       # sqrt(EI/rho)/L0^2 overflows
    ("boom_mass_per_length", 1e-320, "frequency scale"),  # EI/rho overflows
    ("body_radius", 1e300, "total inertia"),
    ("boom_length", 1e100, "frequency scale sqrt(EI/rho)/L0^2 is 3.162"),
])
def test_parameters_whose_derived_quantities_overflow_are_refused(attribute, value, derived):
    parameters = dict(body_mass=100.0, body_inertia=50.0, body_radius=1.0, boom_length=10.0,
                      boom_mass_per_length=0.1, boom_bending_stiffness=100.0, tip_mass=1.0)
    parameters[attribute] = value
    with pytest.raises(ValueError, match=f"too extreme.*{re.escape(derived)}"):
        Satellite.from_si(**parameters)


def test_an_integer_beyond_floating_point_names_the_key(tmp_path):
    path = tmp_path / "huge.toml"
    path.write_text(ISSUE_TOML.replace("length = 123.5", "length = 1" + "0" * 400))
    with pytest.raises(ValueError, match="key 'booms.length' = an integer of 401 digits ft is out of range"):
        Satellite.from_toml(path)
