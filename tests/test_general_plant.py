"""The three-axis plant of a general satellite against independent references.

- the paper's pair written as two ``[[boom]]`` tables: its in-plane and
  out-of-plane channels equal the planar plant of the paper schema (a
  separate solver, separate shapes) to 1e-12;
- the rigid-body asymptote against the mass matrix of a satellite computed
  by hand;
- the 6 x 6 transfer [force; torque] -> [translation; attitude] against the
  finite-element modal model truncated at the same modes;
- the static correction against the planar plant's;
- collocated reciprocity, stations against the standard outputs.
"""

import control
import numpy as np
import pytest

from controllers.attitude import pd_controller
from statespace import Boom, GeneralSatellite, RigidBody, Satellite, discretize, plant
from statespace.loop_analysis import analyze_loop
from statespace.frequency_response import evaluate
from statespace.general_finite_element import general_finite_element_modes
from statespace.general_plant import BoomStation, general_signals
from statespace.plant import Station, truncate

ATS_D_GENERAL = "examples/ats_d_general.toml"
BODY_SIGNALS = ["translation_x", "translation_y", "translation_z", "attitude_x", "attitude_y", "attitude_z"]
BODY_INPUTS = ["force_x", "force_y", "force_z", "torque_x", "torque_y", "torque_z"]


@pytest.fixture(scope="module")
def ats_d_pair():
    general = plant(Satellite.from_toml(ATS_D_GENERAL), modes=12, zeta=1e-3)
    planar = plant(Satellite.ats_d(), modes=6, zeta=1e-3)
    return general, planar


def _transfer(system, output, input, omega):
    return evaluate(system[output, input], omega)[0, 0]


# in plane: boom 1 along +x bends along a1 = y, rotation about z; out of plane: along a2 = z,
# rotation about y: a2 = e x a1 is +z for boom 1 (along +x), where a positive rotation moves the
# tip along -z, and -z for boom 2 (along -x), where a force along z moves it along -a2
IN_PLANE = [("attitude_z", "torque_z", "attitude", "torque", 1),
            ("translation_y", "force_y", "translation", "force", 1),
            ("boom_1_tip_deflection_1", "torque_z", "tip_deflection_1", "torque", 1),
            ("boom_2_tip_deflection_1", "force_y", "tip_deflection_2", "force", 1),
            ("boom_1_root_moment_1", "torque_z", "root_moment_1", "torque", 1),
            ("boom_2_root_moment_1", "force_y", "root_moment_2", "force", 1),
            ("attitude_y", "torque_y", "attitude", "torque", 1),
            ("translation_z", "force_z", "translation", "force", 1),
            ("boom_1_tip_deflection_2", "torque_y", "tip_deflection_1", "torque", -1),
            ("boom_1_root_moment_2", "torque_y", "root_moment_1", "torque", -1),
            ("boom_2_root_moment_2", "force_z", "root_moment_2", "force", -1)]


@pytest.mark.parametrize("general_pair, planar_pair, sign",
                         [((g_o, g_i), (p_o, p_i), s) for g_o, g_i, p_o, p_i, s in IN_PLANE],
                         ids=[f"{g_o}/{g_i}" for g_o, g_i, *_ in IN_PLANE])
def test_paper_pair_as_booms_equals_the_planar_plant(ats_d_pair, general_pair, planar_pair, sign):
    general, planar = ats_d_pair
    # each planar mode appears twice (in plane, out of plane): its residue c_j b_j is shared by the pair
    w_general = np.sqrt(-general.A[1::2, 0::2].diagonal()[6:])
    w_planar = np.sqrt(-planar.A[1::2, 0::2].diagonal()[2:])
    np.testing.assert_allclose(w_general[0::2], w_planar, rtol=1e-13)
    np.testing.assert_allclose(w_general[1::2], w_planar, rtol=1e-13)

    def residues(system, output, input, rigid):
        o, i = system.output_labels.index(output), system.input_labels.index(input)
        return system.C[o, 0::2] * system.B[1::2, i], rigid

    g, _ = residues(general, *general_pair, 6)
    p, _ = residues(planar, *planar_pair, 2)
    scale = np.abs(p).max()
    assert abs(g[:6].sum() - sign * p[:2].sum()) <= 1e-12 * scale
    np.testing.assert_allclose(g[6::2] + g[7::2], sign * p[2:], rtol=0, atol=1e-12 * scale)
    # and the responses themselves, on a log grid between 1e-3 and 30 rad/s
    omega = np.geomspace(1e-3, 30.0, 25)
    g = _transfer(general, *general_pair, omega)
    p = _transfer(planar, *planar_pair, omega)
    assert np.max(np.abs(g - sign * p) / np.abs(p)) < 1e-10


def test_paper_pair_static_correction_equals_the_planar_one():
    general = plant(Satellite.from_toml(ATS_D_GENERAL), modes=4, static_correction=True, reference_modes=200)
    planar = plant(Satellite.ats_d(), modes=2, static_correction=True, reference_modes=100)
    for g_o, g_i, p_o, p_i, sign in IN_PLANE:
        g = general.D[general.output_labels.index(g_o), general.input_labels.index(g_i)]
        p = planar.D[planar.output_labels.index(p_o), planar.input_labels.index(p_i)]
        assert g == pytest.approx(sign * p, rel=1e-10, abs=1e-14 * np.abs(planar.D).max())


def _hand_satellite():
    # body 2 kg, inertia diag(1, 2, 3); a rod of 1 kg from x = 1 to x = 3 with 1 kg at its tip
    body = RigidBody(mass=2.0, inertia=[1.0, 2.0, 3.0])
    boom = Boom(root=[1.0, 0.0, 0.0], direction=[1.0, 0.0, 0.0], length=2.0, mass_per_length=0.5,
                bending_stiffness=[40.0, 60.0], lateral=[0.0, 1.0, 0.0], tip_mass=1.0, name="mast")
    return GeneralSatellite(name="hand", units="SI", body=body, booms=(boom,))


def test_rigid_body_asymptote_is_the_inverse_mass_matrix_by_hand():
    g = plant(_hand_satellite(), modes=6)
    # m = 4 kg, centre at x = (1 * 2 + 1 * 3) / 4 = 5/4 m; about the origin
    # Jy = 2 + int_1^3 0.5 x^2 dx + 1 * 9 = 2 + 13/3 + 9, Jz = 3 + 13/3 + 9, Jx = 1
    m, c = 4.0, np.array([1.25, 0.0, 0.0])
    skew = np.array([[0, -c[2], c[1]], [c[2], 0, -c[0]], [-c[1], c[0], 0]])
    mass = np.zeros((6, 6))
    mass[:3, :3] = m * np.eye(3)
    mass[:3, 3:] = -m * skew
    mass[3:, :3] = m * skew
    mass[3:, 3:] = np.diag([1.0, 2 + 13 / 3 + 9, 3 + 13 / 3 + 9])
    first = np.sqrt(-g.A[13, 12])
    omega = 1e-5 * first
    response = evaluate(g[BODY_SIGNALS, BODY_INPUTS], [omega])[:, :, 0]
    np.testing.assert_allclose(-omega**2 * response.real, np.linalg.inv(mass), rtol=0, atol=1e-9)
    # the rigid blocks alone carry it exactly
    rigid = sum(np.outer(g.C[[g.output_labels.index(o) for o in BODY_SIGNALS], 2 * j],
                         g.B[2 * j + 1, [g.input_labels.index(i) for i in BODY_INPUTS]]) for j in range(6))
    np.testing.assert_allclose(rigid, np.linalg.inv(mass), rtol=0, atol=1e-12)


@pytest.mark.parametrize("example", ["examples/science_satellite.toml", "examples/four_booms_3d.toml"])
def test_body_transfer_matches_the_finite_element_modal_model(example):
    sat = Satellite.from_toml(example)
    count, zeta = 10, 1e-3
    g = plant(sat, modes=count, zeta=zeta)
    fe = general_finite_element_modes(sat, count, elements_per_boom=60)
    exact = np.sqrt(-g.A[1::2, 0::2].diagonal()[6:])
    np.testing.assert_allclose(fe.omega_rad_s, exact, rtol=1e-6)
    # between resonances: geometric midpoints of distinct neighbours, and below the first
    distinct = exact[np.concatenate([[True], np.diff(exact) > 1e-6 * exact[1:]])]
    omega = np.concatenate([[0.3 * distinct[0]], np.sqrt(distinct[1:] * distinct[:-1])])
    response = evaluate(g[BODY_SIGNALS, BODY_INPUTS], omega)
    rigid = fe.rigid_vectors[:6].T
    for k, w in enumerate(omega):
        reference = rigid.T @ rigid / -w**2
        for wj, shape in zip(fe.omega_rad_s, fe.body):
            reference = reference + np.outer(shape, shape) / (wj**2 - w**2 + 2j * zeta * wj * w)
        error = np.linalg.norm(response[:, :, k] - reference) / np.linalg.norm(reference)
        assert error < 1e-5, (w, error)
        # collocated inputs and outputs: the transfer matrix is symmetric (reciprocity)
        np.testing.assert_allclose(response[:, :, k], response[:, :, k].T, rtol=1e-12,
                                   atol=1e-12 * np.abs(response[:, :, k]).max())


def test_signal_names_and_state_count():
    sat = Satellite.from_toml("examples/science_satellite.toml")
    g = plant(sat, modes=5)
    inputs, outputs = general_signals(sat)
    assert g.nstates == 2 * (6 + 5)
    assert g.input_labels == list(inputs)
    assert g.output_labels == list(outputs)
    assert g.input_labels[:6] == ["torque_x", "torque_y", "torque_z", "force_x", "force_y", "force_z"]
    assert g.output_labels[:9] == ["attitude_x", "attitude_y", "attitude_z", "rate_x", "rate_y", "rate_z",
                                   "translation_x", "translation_y", "translation_z"]
    torsion = [b.name for b in sat.booms if not b.torsionally_rigid]
    assert torsion and all(f"{name}_root_torque" in outputs for name in torsion)
    rigid = [b.name for b in sat.booms if b.torsionally_rigid]
    assert rigid and not any(f"{name}_root_torque" in outputs for name in rigid)
    # the rate is the derivative of the attitude
    omega = np.array([0.01, 0.7, 3.0])
    np.testing.assert_allclose(_transfer(g, "rate_y", "torque_x", omega),
                               1j * omega * _transfer(g, "attitude_y", "torque_x", omega), rtol=1e-12)


def test_stations_agree_with_the_standard_outputs():
    sat = _hand_satellite()
    stations = [BoomStation("tip", "mast", 2.0, "deflection"), BoomStation("root", "mast", 0.0, "bending_moment"),
                BoomStation("middle", "mast", 1.0, "deflection")]
    g = plant(sat, modes=6, stations=stations)
    for a, b in [("tip_1", "mast_tip_deflection_1"), ("tip_2", "mast_tip_deflection_2"),
                 ("root_1", "mast_root_moment_1"), ("root_2", "mast_root_moment_2")]:
        np.testing.assert_allclose(g.C[g.output_labels.index(a)], g.C[g.output_labels.index(b)], rtol=1e-13,
                                   atol=1e-13 * np.abs(g.C[g.output_labels.index(b)]).max())
    # a rigid motion deflects nothing: the rigid blocks' station rows are zero
    middle = g.C[g.output_labels.index("middle_1"), :12:2]
    assert np.abs(middle).max() < 1e-14


def test_omega_max_keeps_the_modes_below_it():
    sat = Satellite.from_toml("examples/science_satellite.toml")
    g = plant(sat, modes=8)
    omega = np.sqrt(-g.A[1::2, 0::2].diagonal()[6:])
    cut = plant(sat, omega_max=float(omega[4]))
    assert cut.nstates == 2 * (6 + np.count_nonzero(omega <= omega[4]))


def test_discretization_and_frequency_response_work_mode_by_mode():
    g = plant(Satellite.from_toml("examples/four_booms_3d.toml"), modes=6, zeta=2e-3)
    exact = discretize(g, 0.05)
    reference = control.c2d(g, 0.05, "zoh")
    np.testing.assert_allclose(exact.A, reference.A, atol=1e-12)
    np.testing.assert_allclose(exact.B, reference.B, atol=1e-12)


@pytest.mark.parametrize("kwargs, message", [
    ({"modes": -1}, "modes"),
    ({"modes": 3, "stations": [Station("s", "displacement", 1.0)]}, "BoomStation"),
    ({"modes": 3, "stations": [BoomStation("s", "nope", 1.0)]}, "boom must be one of"),
    ({"modes": 3, "stations": [BoomStation("s", "mast", 2.5)]}, "off boom 'mast'"),
    ({"modes": 3, "stations": [BoomStation("mast_tip_deflection", "mast", 1.0)]}, "clashes"),
    ({"modes": 3, "zeta": 1.0}, "zeta"),
    ({"modes": 3, "omega_max": 1.0}, "exactly one"),
])
def test_bad_input_is_a_named_error(kwargs, message):
    with pytest.raises(ValueError, match=message):
        plant(_hand_satellite(), **kwargs)


def test_bad_station_definitions():
    with pytest.raises(ValueError, match="identifier"):
        BoomStation("a b", "mast", 1.0)
    with pytest.raises(ValueError, match="quantity"):
        BoomStation("s", "mast", 1.0, "slope")
    with pytest.raises(ValueError, match="finite"):
        BoomStation("s", "mast", float("nan"))


def test_truncate_equals_a_plant_built_with_fewer_modes():
    sat = Satellite.from_toml("examples/four_booms_3d.toml")
    full = plant(sat, modes=8, zeta=2e-3)
    few = plant(sat, modes=3, zeta=2e-3)
    cut = truncate(full, 3)
    # the same modes, found by two runs of the solver: equal to its round-off
    for m in ("A", "B", "C", "D"):
        np.testing.assert_allclose(getattr(cut, m), getattr(few, m), rtol=1e-11, atol=1e-13)
    assert cut.input_labels == few.input_labels and cut.output_labels == few.output_labels
    # the static correction of the dropped blocks: the quasi-static response of modes 4..8
    corrected = truncate(full, 3, static_correction=True)
    o, i = full.output_labels.index("a_root_moment_1"), full.input_labels.index("torque_z")
    dropped = full.C[o, 18::2] * full.B[19::2, i] / -full.A[19::2, 18::2].diagonal()
    assert corrected.D[o, i] == pytest.approx(dropped.sum(), rel=1e-13)
    with pytest.raises(ValueError, match="modes"):
        truncate(full, 9)


def test_loop_analysis_of_one_axis_sees_one_rigid_body():
    # the three rigid rotations all couple into torque_x -> attitude_x; the loop can move only
    # their sum, 1 / (J_eff s^2) with 1 / J_eff = (J^-1)_xx about the centre of mass
    sat = Satellite.from_toml("examples/science_satellite.toml")
    g = plant(sat, modes=0)
    compliance = np.linalg.inv(np.asarray(sat.inertia_about_centre_of_mass, float))
    controller = pd_controller(1 / compliance[0, 0], 0.05)
    analysis = analyze_loop(g, controller, output="attitude_x", input="torque_x", band=(1e-3, 10.0))
    rigid = control.tf([compliance[0, 0]], [1, 0, 0])
    _, pm, _, wc = control.margin(rigid * controller)
    assert analysis.closed_loop_stable
    assert analysis.phase_margin_deg == pytest.approx(pm, rel=1e-6)
    assert analysis.gain_crossovers[0].omega_rad_s == pytest.approx(wc, rel=1e-6)


def _with_thrusters(thrusters):
    from dataclasses import replace
    return replace(_hand_satellite(), thrusters=tuple(thrusters))


def test_a_body_thruster_works_through_the_force_and_the_torque_of_its_lever_arm():
    from statespace.general_satellite import Thruster
    point, direction = np.array([0.3, -0.4, 0.5]), np.array([0.0, 0.6, 0.8])
    g = plant(_with_thrusters([Thruster(direction=direction, thrust=0.1, position=point, name="jet")]), modes=5)
    column = g.B[:, g.input_labels.index("jet")]
    force = g.B[:, [g.input_labels.index(f"force_{a}") for a in "xyz"]]
    torque = g.B[:, [g.input_labels.index(f"torque_{a}") for a in "xyz"]]
    np.testing.assert_allclose(column, force @ direction + torque @ np.cross(point, direction), atol=1e-14)


def test_a_boom_thruster_at_the_root_is_a_body_thruster_there_and_moves_with_the_tip():
    from statespace.general_satellite import Thruster
    sat = _with_thrusters([
        Thruster(direction=[0.0, 0.3, 1.0], thrust=0.1, boom="mast", distance=0.0, name="at_root"),
        Thruster(direction=[0.0, 0.3, 1.0], thrust=0.1, position=[1.0, 0.0, 0.0], name="on_body"),
        Thruster(direction=[0.0, 1.0, 0.0], thrust=0.1, boom="mast", distance=2.0, name="at_tip")])
    g = plant(sat, modes=6)
    b = {name: g.B[:, g.input_labels.index(name)] for name in ("at_root", "on_body", "at_tip")}
    np.testing.assert_allclose(b["at_root"], b["on_body"], atol=1e-13)
    # a force along y at the tip drives each mode through the tip's y displacement, i.e. through
    # the mode's rigid tip motion plus its elastic tip deflection along a1 = y (reciprocity)
    tip = g.C[g.output_labels.index("mast_tip_deflection_1"), 0::2]
    rigid_y = (g.C[g.output_labels.index("translation_y"), 0::2]
               + 3.0 * g.C[g.output_labels.index("attitude_z"), 0::2])
    np.testing.assert_allclose(b["at_tip"][1::2], tip + rigid_y, atol=1e-12)


def test_example_thrusters_are_inputs_in_file_order():
    sat = Satellite.from_toml("examples/science_satellite.toml")
    g = plant(sat, modes=2)
    assert g.input_labels[6:] == [t.name for t in sat.thrusters]


def _finite_element_rows(sat, fe):
    """Output rows and input columns of the finite-element modes (rigid first), from its nodal values."""
    from statespace.finite_element import hermite_shape_functions
    system = fe.system
    n = system.elements_per_boom
    vectors = np.hstack([fe.rigid_vectors, fe.vectors])
    body = vectors[:6]
    rows = {f"attitude_{a}": body[3 + i] for i, a in enumerate("xyz")}
    rows |= {f"translation_{a}": body[i] for i, a in enumerate("xyz")}
    columns = {f"torque_{a}": body[3 + i] for i, a in enumerate("xyz")}
    columns |= {f"force_{a}": body[i] for i, a in enumerate("xyz")}
    for t in sat.thrusters:
        if t.boom is None:
            d = np.asarray(t.direction, float)
            columns[t.name] = d @ body[:3] + np.cross(np.asarray(t.position, float), d) @ body[3:]
    for k, boom in enumerate(sat.booms):
        full = system._ties[k] @ vectors
        axial, nodes = full[0], full[1:].reshape(n + 1, 6, -1)
        length, h = boom.length, boom.length / n
        u1, u1x, u2, u2x, _, phix = (nodes[:, j] for j in range(6))
        # elastic tip deflection: the tip minus the line clamped at the root
        rows[f"{boom.name}_tip_deflection_1"] = u1[-1] - u1[0] - length * u1x[0]
        rows[f"{boom.name}_tip_deflection_2"] = u2[-1] - u2[0] - length * u2x[0]
        _, _, curvature = hermite_shape_functions(np.array([0.0]), h)
        ei = boom.bending_stiffness
        rows[f"{boom.name}_root_moment_1"] = ei[0] * (curvature[0] @ np.array([u1[0], u1x[0], u1[1], u1x[1]]))
        rows[f"{boom.name}_root_moment_2"] = ei[1] * (curvature[0] @ np.array([u2[0], u2x[0], u2[1], u2x[1]]))
        if not boom.torsionally_rigid:
            rows[f"{boom.name}_root_torque"] = boom.torsional_stiffness * phix[0]
        for t in sat.thrusters:
            if t.boom == boom.name:
                j = int(round(t.distance / h))
                local = np.asarray(boom.axes) @ np.asarray(t.direction, float)
                columns[t.name] = local @ np.array([axial, u1[j], u2[j]])
    return rows, columns


def probe_frequencies(g):
    """Frequencies away from every resonance of the plant `g` (rad/s): one at 0.3 times its first flexible
    frequency, then the geometric mean of each pair of neighbouring distinct ones."""
    exact = np.sqrt(-g.A[1::2, 0::2].diagonal()[6:])
    distinct = exact[np.concatenate([[True], np.diff(exact) > 1e-6 * exact[1:]])]
    return np.concatenate([[0.3 * distinct[0]], np.sqrt(distinct[1:] * distinct[:-1])])


def finite_element_response(fe, zeta, rows, columns, w):
    """The finite-element modal model's response at `w` (rad/s), shape (outputs, inputs): `rows` (outputs,
    modes) and `columns` (inputs, modes) of the six rigid-body and the flexible modes of `fe`."""
    stiffness = np.concatenate([np.zeros(6), fe.omega_rad_s**2])
    damping = np.concatenate([np.zeros(6), 2 * zeta * fe.omega_rad_s])
    return (rows / (stiffness - w**2 + 1j * damping * w)) @ columns.T


def test_every_output_and_input_matches_the_finite_element_model():
    # the finite-element modes share no code with the exact plant; root moments converge as h^2
    # (element curvature at a node), the rest much faster
    sat = Satellite.from_toml("examples/science_satellite.toml")
    count, zeta = 10, 1e-3
    g = plant(sat, modes=count, zeta=zeta)
    fe = general_finite_element_modes(sat, count, elements_per_boom=100)
    rows, columns = _finite_element_rows(sat, fe)
    omega = probe_frequencies(g)
    outputs = [o for o in g.output_labels if o in rows]
    inputs = [i for i in g.input_labels if i in columns]
    assert len(inputs) == len(g.input_labels) and len(outputs) == len(g.output_labels) - 3      # not the rates
    r = np.array([rows[o] for o in outputs])
    b = np.array([columns[i] for i in inputs])
    response = evaluate(g[outputs, inputs], omega)
    for k, w in enumerate(omega):
        reference = finite_element_response(fe, zeta, r, b, w)
        for o, output in enumerate(outputs):
            scale = np.abs(reference[o]).max()
            tolerance = 5e-4 if "root_moment" in output else 1e-6       # root moments: 2.1e-4 measured
            assert np.abs(response[o, :, k] - reference[o]).max() <= tolerance * scale, (output, w)


def test_twist_stations_on_a_torsionally_rigid_boom_are_refused():
    with pytest.raises(ValueError, match="torsionally rigid"):
        plant(_hand_satellite(), modes=2, stations=[BoomStation("t", "mast", 1.0, "twist")])


def test_station_descriptions_name_each_direction_and_the_unit():
    _, outputs = general_signals(_hand_satellite(), [BoomStation("s", "mast", 1.5, "deflection")])
    assert outputs["s_1"][1] == "elastic deflection from the body-fixed line along a1 of mast at 1.5 m from its root"
    assert outputs["s_2"][1] == "elastic deflection from the body-fixed line along a2 of mast at 1.5 m from its root"


def test_modes_needed_on_the_three_axis_plant():
    from statespace.convergence import modes_needed, truncation_error
    sat = Satellite.from_toml("examples/four_booms_3d.toml")
    band = (0.05, 3.0)
    n = modes_needed(sat, "attitude_x", "torque_x", band, 0.01, max_modes=30, reference_modes=40)
    assert n is not None and n > 0
    assert truncation_error(sat, "attitude_x", "torque_x", band, n, reference_modes=40) <= 0.01
    assert truncation_error(sat, "attitude_x", "torque_x", band, n - 1, reference_modes=40) > 0.01
