"""Tests written against surviving mutants of ``statespace/general_plant.py`` (mutmut).

Each test's docstring names its independent reference: the finite-element
modal model (`statespace.general_finite_element`), a hand computation
(rigid mass matrix, inertia tensor, r x F), or the documented contract of
an error message.
"""

import re
from pathlib import Path

import numpy as np
import pytest

from statespace import Boom, GeneralSatellite, RigidBody, Satellite, plant
from statespace.frequency_response import evaluate
from statespace.general_finite_element import general_finite_element_modes
from statespace.general_plant import (BoomStation, _most_modes, axis_inertias, first_torque_frequency,
                                      rigid_body_compliance)
from statespace.general_satellite import Thruster
from statespace.limits import MAX_GENERAL_MODE_WORK, MAX_MODES
from test_general_plant import finite_element_response, probe_frequencies

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
ATS_D_GENERAL = EXAMPLES / "ats_d_general.toml"
SCIENCE = EXAMPLES / "science_satellite.toml"


def _hand_satellite(thrusters=()):
    # body 2 kg, inertia diag(1, 2, 3); a rod of 1 kg from x = 1 to x = 3 with 1 kg at its tip
    body = RigidBody(mass=2.0, inertia=[1.0, 2.0, 3.0])
    boom = Boom(root=[1.0, 0.0, 0.0], direction=[1.0, 0.0, 0.0], length=2.0, mass_per_length=0.5,
                bending_stiffness=[40.0, 60.0], lateral=[0.0, 1.0, 0.0], tip_mass=1.0, name="mast")
    return GeneralSatellite(name="hand", units="SI", body=body, booms=(boom,), thrusters=tuple(thrusters))


# a skew boom: root (1, 0.5, 0.2), along (1, 1, 0)/sqrt(2), 2 m of 0.5 kg/m, 1 kg at its tip
SKEW_ROOT = np.array([1.0, 0.5, 0.2])
SKEW_DIRECTION = np.array([1.0, 1.0, 0.0]) / np.sqrt(2.0)


def _skew_satellite():
    body = RigidBody(mass=2.0, inertia=[1.0, 2.0, 3.0])
    boom = Boom(root=SKEW_ROOT.tolist(), direction=SKEW_DIRECTION.tolist(), length=2.0, mass_per_length=0.5,
                bending_stiffness=[40.0, 60.0], lateral=[0.0, 0.0, 1.0], tip_mass=1.0, name="skew")
    return GeneralSatellite(name="skew", units="SI", body=body, booms=(boom,))


def _skew_by_hand():
    """(mass, centre of mass, inertia about the body's origin) of `_skew_satellite`, by quadrature."""
    # 3-point Gauss-Legendre on [0, 2] integrates the rod's quadratic moments exactly
    nodes, weights = np.polynomial.legendre.leggauss(3)
    s, w = 1.0 + nodes, weights                      # [0, 2], weights sum to 2
    points = SKEW_ROOT + s[:, None] * SKEW_DIRECTION
    masses = 0.5 * w
    tip = SKEW_ROOT + 2.0 * SKEW_DIRECTION
    points, masses = np.vstack([points, tip]), np.concatenate([masses, [1.0]])
    m = 2.0 + masses.sum()
    centre = (masses[:, None] * points).sum(axis=0) / m
    inertia = np.diag([1.0, 2.0, 3.0]) + sum(mi * (p @ p * np.eye(3) - np.outer(p, p))
                                              for mi, p in zip(masses, points))
    return m, centre, inertia


def _skew(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def test_rigid_body_compliance_is_the_inverse_of_the_hand_mass_matrix():
    """Reference: the 6 x 6 rigid mass matrix of a skew-boom satellite computed by hand (quadrature)."""
    m, c, inertia = _skew_by_hand()
    mass = np.zeros((6, 6))
    mass[:3, :3] = m * np.eye(3)
    mass[:3, 3:] = -m * _skew(c)
    mass[3:, :3] = m * _skew(c)
    mass[3:, 3:] = inertia
    np.testing.assert_allclose(rigid_body_compliance(_skew_satellite()), np.linalg.inv(mass), rtol=1e-12,
                               atol=1e-12)


def test_axis_inertias_are_one_over_the_diagonal_of_the_inverse_inertia_about_the_centre():
    """Reference: the hand inertia tensor about the centre of mass (parallel-axis theorem), inverted."""
    m, c, inertia = _skew_by_hand()
    about_centre = inertia - m * (c @ c * np.eye(3) - np.outer(c, c))
    expected = 1.0 / np.diag(np.linalg.inv(about_centre))
    assert np.abs(about_centre[0, 1]) > 0.1                         # a coupled tensor: not its diagonal
    np.testing.assert_allclose(axis_inertias(_skew_satellite()), expected, rtol=1e-12)
    assert not np.allclose(expected, np.diag(about_centre), rtol=1e-3)


def test_most_modes_is_the_work_budget_over_the_squared_assembly_size():
    """Reference: hand count of the exact assembly's unknowns: 6 body + 4 per torsionally rigid boom tip."""
    sat = Satellite.from_toml(ATS_D_GENERAL)            # two torsionally rigid booms: 6 + 2 * 4 = 14
    most = _most_modes(sat)
    assert type(most) is int
    assert most == MAX_GENERAL_MODE_WORK // 14**2


def test_first_torque_frequency_skips_the_symmetric_modes_of_ats_d():
    """Reference: the finite-element modes of ATS-D: the first with a body rotation (the antisymmetric pair)."""
    sat = Satellite.from_toml(ATS_D_GENERAL)
    fe = general_finite_element_modes(sat, 6, elements_per_boom=60)
    rotation = np.abs(fe.body[:, 3:]).max(axis=1)
    expected = fe.omega_rad_s[np.argmax(rotation > 1e-6 * rotation.max())]
    assert expected > 1.5 * fe.omega_rad_s[0]                      # not the first, symmetric mode
    assert first_torque_frequency(sat, modes=6) == pytest.approx(expected, rel=1e-6)


def test_first_torque_frequency_of_a_heavy_satellite():
    """Reference: the finite-element modes: a heavy body (tiny residues) must not hide the coupled mode."""
    body = RigidBody(mass=2.0e4, inertia=[1.0e8, 2.0e8, 3.0e8])
    boom = Boom(root=[1.0, 0.0, 0.0], direction=[1.0, 0.0, 0.0], length=2.0, mass_per_length=0.5,
                bending_stiffness=[40.0, 60.0], lateral=[0.0, 1.0, 0.0], tip_mass=1.0, name="mast")
    sat = GeneralSatellite(name="heavy", units="SI", body=body, booms=(boom,))
    fe = general_finite_element_modes(sat, 2, elements_per_boom=40)
    assert first_torque_frequency(sat, modes=2) == pytest.approx(fe.omega_rad_s[0], rel=1e-6)


def test_first_torque_frequency_names_the_uncoupled_case():
    """Reference: the documented ValueError; ATS-D's first mode is symmetric (finite elements: body still)."""
    with pytest.raises(ValueError, match="none of the first 1 flexible modes of 'ATS-D"):
        first_torque_frequency(Satellite.from_toml(ATS_D_GENERAL), modes=1)


def test_two_thrusters_on_one_boom_each_work_at_their_own_station():
    """Reference: r x F by hand: a boom thruster at the root is the force and the torque of its lever arm."""
    direction = np.array([0.0, 0.3, 1.0]) / np.hypot(0.3, 1.0)
    sat = _hand_satellite([Thruster(direction=[0.0, 1.0, 0.0], thrust=0.1, boom="mast", distance=1.0, name="mid"),
                           Thruster(direction=direction, thrust=0.1, boom="mast", distance=0.0, name="root")])
    g = plant(sat, modes=6, stations=[BoomStation("s", "mast", 1.5)])
    force = g.B[:, [g.input_labels.index(f"force_{a}") for a in "xyz"]]
    torque = g.B[:, [g.input_labels.index(f"torque_{a}") for a in "xyz"]]
    point = np.array([1.0, 0.0, 0.0])                                   # the root of the mast
    expected = force @ direction + torque @ np.cross(point, direction)
    np.testing.assert_allclose(g.B[:, g.input_labels.index("root")], expected, atol=1e-12)


def _finite_element_station_rows(sat, fe, boom_index, node):
    """Rigid-then-flexible rows of the elastic twist and torsional moment at `node` of a boom, from FE."""
    system = fe.system
    n = system.elements_per_boom
    vectors = np.hstack([fe.rigid_vectors, fe.vectors])
    full = system._ties[boom_index] @ vectors
    nodes = full[1:].reshape(n + 1, 6, -1)
    phi, phix = nodes[:, 4], nodes[:, 5]
    boom = sat.booms[boom_index]
    body = vectors[:6]
    columns = np.vstack([body[3:], body[:3]])                           # torque_x..z, force_x..z
    return {"twist": phi[node] - phi[0], "torsional_moment": boom.torsional_stiffness * phix[node],
            "root_torsional_moment": boom.torsional_stiffness * phix[0]}, columns


def test_twist_and_torsional_moment_stations_match_the_finite_element_model():
    """Reference: the finite-element modes (cubic twist elements): phi(x) - phi(0) and GJ phi'(x) at nodes."""
    sat = Satellite.from_toml(SCIENCE)
    k = [b.name for b in sat.booms].index("magnetometer")
    count, zeta, elements = 8, 1e-3, 50
    h = sat.booms[k].length / elements
    stations = [BoomStation("tw", "magnetometer", 10.0, "twist"),
                BoomStation("tm", "magnetometer", 10.0, "torsional_moment"),
                BoomStation("tw_tip", "magnetometer", 20.0, "twist"),
                BoomStation("tm_root", "magnetometer", 0.0, "torsional_moment")]
    g = plant(sat, modes=count, zeta=zeta, stations=stations)
    fe = general_finite_element_modes(sat, count, elements_per_boom=elements)
    mid, _ = _finite_element_station_rows(sat, fe, k, int(round(10.0 / h)))
    tip, columns = _finite_element_station_rows(sat, fe, k, elements)
    rows = {"tw": mid["twist"], "tm": mid["torsional_moment"], "tw_tip": tip["twist"],
            "tm_root": tip["root_torsional_moment"]}
    inputs = ["torque_x", "torque_y", "torque_z", "force_x", "force_y", "force_z"]
    exact = np.sqrt(-g.A[1::2, 0::2].diagonal()[6:])
    np.testing.assert_allclose(fe.omega_rad_s, exact, rtol=1e-6)
    omega = probe_frequencies(g)
    names = list(rows)
    r = np.array([rows[o] for o in names])
    response = evaluate(g[names, inputs], omega)
    for j, w in enumerate(omega):
        reference = finite_element_response(fe, zeta, r, columns, w)
        for o, output in enumerate(names):
            scale = np.abs(reference[o]).max()
            assert scale > 0
            assert np.abs(response[o, :, j] - reference[o]).max() <= 1e-5 * scale, (output, w)
    # a rigid motion twists nothing elastically: the rigid blocks' twist rows are zero
    for name in ("tw", "tw_tip"):
        row = g.C[g.output_labels.index(name), :12:2]
        assert np.abs(row).max() <= 1e-12 * np.abs(g.C[g.output_labels.index(name)]).max()


def test_station_with_a_bool_distance_is_refused():
    """Reference: BoomStation's contract: distance is a finite number (a bool is not)."""
    with pytest.raises(ValueError, match="distance must be a finite number"):
        BoomStation("s", "mast", True)


def test_station_with_a_non_string_boom_names_the_boom():
    """Reference: BoomStation's contract: the message names the station and asks for a boom's name."""
    with pytest.raises(ValueError, match=r"^station 's': boom must be a boom's name, got 3$"):
        BoomStation("s", 3, 1.0)


def test_mode_selection_messages():
    """Reference: the documented messages of `general_plant`'s modes / omega_max checks."""
    sat = _hand_satellite()
    with pytest.raises(ValueError, match=r"^give exactly one of modes \(a count\) or omega_max"):
        plant(sat, modes=3, omega_max=1.0)
    expected = f"modes must be an integer in [0, {MAX_MODES}] (flexible modes kept), got -1"
    with pytest.raises(ValueError, match="^" + re.escape(expected) + "$"):
        plant(sat, modes=-1)


def test_omega_max_messages():
    """Reference: the documented messages: omega_max a positive number; at most MAX_MODES modes kept."""
    sat = _hand_satellite()
    expected = "omega_max = -1.0 rad/s is out of range: accepted range is (0, inf) rad/s, finite"
    with pytest.raises(ValueError, match="^" + re.escape(expected) + "$"):
        plant(sat, omega_max=-1.0)
    # a 2 m rod: thousands of bending modes lie below 1e8 rad/s (counted, never computed)
    with pytest.raises(ValueError, match=r"^omega_max = 100000000\.0 rad/s keeps \d{4,} flexible modes, more "
                                         rf"than the {MAX_MODES} a plant may have \(statespace\.limits\.MAX_MODES\)$"):
        plant(sat, omega_max=1e8)
