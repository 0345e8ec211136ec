"""Every input and output row of the plant, per boom, against the finite-element model.

Source: the Hermite finite-element model of the whole system
(`statespace.finite_element`, shares no code with the exact modes or the
plant), read directly from its mode vectors (`tests/fe_reference.py`: tip
nodes, element end forces at the roots and stations, the body's unknowns).

Each mode's contribution to input i -> output o is the residue c_oj b_ji,
invariant to each source's sign and normalization of its shapes (both are
mass-normalized), so it is compared mode by mode.  The finite-element
error is measured, not assumed: the residues are checked to converge
toward the plant's at the rate of the elements, and the tolerance is the
finite-element model's own change between two meshes.

Also checked against the families' symmetry (Frisch section 2): in a
symmetric mode both booms deflect and bend alike, in an antisymmetric mode
oppositely.
"""

import numpy as np
import pytest

from statespace import Satellite, Station, plant
from fe_reference import modal_rows

MODES = 6

SATELLITES = {
    "ATS-D": Satellite.ats_d(),
    # SI, unequal proportions: a light hub, a long radius, heavy tips
    "light hub": Satellite.from_si(body_mass=20.0, body_inertia=4.0, body_radius=1.5, boom_length=12.0,
                                   boom_mass_per_length=0.3, boom_bending_stiffness=150.0, tip_mass=2.5),
}


def station_nodes(elements):
    """Station nodes at one third of each boom (a node for both meshes)."""
    return elements // 3


def station_list(sat, elements):
    z = sat.boom_length * station_nodes(elements) / elements
    return [Station("w_boom2_third", "displacement", -(sat.body_radius + z)),
            Station("m_boom2_third", "bending_moment", z, boom=2),
            Station("m_boom1_third", "bending_moment", z, boom=1)]


def fe_rows(sat, elements):
    """Output rows (modes,) and input columns (modes,) of the FE model's flexible modes, with the stations."""
    third = station_nodes(elements)
    fe = modal_rows(sat, elements, MODES, moment_nodes=[("m_boom2_third", 2, third),
                                                        ("m_boom1_third", 1, third)])
    rows = dict(fe.rows)
    rows["w_boom2_third"] = rows.pop(f"w_2_{third}")
    del rows[f"w_1_{third}"]
    return rows, fe.columns, fe.omega_rad_s


def plant_rows(sat, elements):
    g = plant(sat, modes=MODES, zeta=0.0, stations=station_list(sat, elements))
    c = np.asarray(g.C)[:, 2 * 2::2]                    # position gains of the flexible modes
    b = np.asarray(g.B)[2 * 2 + 1::2]                   # input gains of the flexible modes
    rows = {name: c[k] for k, name in enumerate(g.output_labels) if name != "rate"}
    columns = {name: b[:, k] for k, name in enumerate(g.input_labels)}
    omega = np.sqrt(-np.asarray(g.A)[5::2, 4::2].diagonal())
    return rows, columns, omega, g


def residues(rows, columns):
    return {(o, i): rows[o] * columns[i] for o in rows for i in columns}


def scales(rows, columns):
    """The size of each pair's residues: largest output gain x largest input gain.

    A pair whose residues vanish in every mode by symmetry (the torque on a
    symmetric mode) is compared against this size, not against zero.
    """
    return {(o, i): np.abs(rows[o]).max() * np.abs(columns[i]).max() for o in rows for i in columns}


@pytest.fixture(scope="module", params=list(SATELLITES))
def compared(request):
    sat = SATELLITES[request.param]
    coarse_elements, fine_elements = 60, 120
    exact_rows, exact_columns, exact_omega, g = plant_rows(sat, fine_elements)
    fine = fe_rows(sat, fine_elements)
    coarse = fe_rows(sat, coarse_elements)
    # the station on a node of both meshes: the plant's stations are those of the fine mesh
    assert station_nodes(coarse_elements) * fine_elements == station_nodes(fine_elements) * coarse_elements
    return sat, residues(exact_rows, exact_columns), residues(*fine[:2]), residues(*coarse[:2]), \
        exact_omega, fine[2], g, scales(exact_rows, exact_columns)


def test_the_same_modes_are_compared(compared):
    _, _, _, _, exact_omega, fe_omega, _, _ = compared
    np.testing.assert_allclose(fe_omega, exact_omega, rtol=1e-6)


def test_every_input_output_residue_matches_the_finite_element_model(compared):
    """Mode by mode, every pair: within the FE model's own mesh error, and converging to the plant."""
    _, exact, fine, coarse, _, _, _, scale_of = compared
    assert set(exact) == set(fine)
    for pair, value in exact.items():
        scale = scale_of[pair]
        fe_error = np.abs(fine[pair] - value).max() / scale
        mesh_change = np.abs(fine[pair] - coarse[pair]).max() / scale
        # h^4 convergence: halving h divides the error by about 16, so the
        # fine mesh's error is about mesh_change / 15; allow 3x that, and
        # never less than 1e-9 (round-off of the two solvers)
        assert fe_error <= max(3 * mesh_change / 15, 1e-9), (pair, fe_error, mesh_change)
        assert fe_error < 1e-6, (pair, fe_error)


def test_both_booms_follow_the_family_symmetry(compared):
    """Symmetric modes: equal tip deflections and root moments; antisymmetric: opposite."""
    sat, _, _, _, _, _, g, _ = compared
    from statespace import natural_modes
    family = natural_modes(sat, MODES).family
    sign = np.where(family == "symmetric", 1.0, -1.0)
    c = np.asarray(g.C)[:, 4::2]
    row = {name: c[k] for k, name in enumerate(g.output_labels)}
    np.testing.assert_allclose(row["tip_deflection_2"], sign * row["tip_deflection_1"], rtol=1e-12, atol=0)
    np.testing.assert_allclose(row["root_moment_2"], sign * row["root_moment_1"], rtol=1e-12, atol=0)
    np.testing.assert_allclose(row["m_boom2_third"], sign * row["m_boom1_third"], rtol=1e-12, atol=0)
    assert np.all(np.abs(row["tip_deflection_1"]) > 0) and np.all(np.abs(row["root_moment_1"]) > 0)
