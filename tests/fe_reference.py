"""The finite-element model's modes read as a plant's rows: the tests' reference that shares no code with the plant.

Everything comes from `statespace.finite_element` (Hermite beam elements and
its own eigen-solver), read directly off its mode vectors:

- translation v and attitude theta: the body's unknowns;
- elastic tip deflections: the tip node's y minus the rigid motion of the
  body-fixed axis there, y - v -+ theta (R + L0) on boom 1 / boom 2;
- bending moments M = EI y'' at a node: from the end forces of the element
  that starts there, f = (K_e - w^2 M_e) u_e; by virtual work
  (dU = [EI y'' dy']_0^h - ...) the generalized force on that element's
  first rotation is -EI y'', so M = -f[1];
- generalized forces of the inputs: the torque works on theta, the force on
  v, the thruster on the deflection at the root of boom 1 (u = R).
"""

from dataclasses import dataclass

import numpy as np

from statespace.finite_element import assemble_system, beam_element_matrices, solve_modes


@dataclass(frozen=True)
class ModalRows:
    """The modes of one finite-element mesh as output rows and input columns.

    Attributes
    ----------
    omega_rad_s : ndarray, shape (m,)
    rows : dict of str -> ndarray, shape (m,)
        Output gain on each mode's coordinate.
    columns : dict of str -> ndarray, shape (m,)
        Generalized force of a unit input on each mode.
    """

    omega_rad_s: np.ndarray
    rows: dict
    columns: dict


def modal_rows(satellite, elements, count, rigid=False, moment_nodes=()):
    """The `count` lowest flexible modes (after the two rigid ones if `rigid`) of a mesh of `elements` per boom.

    `moment_nodes`: (name, boom, node) of extra bending-moment rows at nodes;
    the rows ``w_<boom>_<node>`` give the deflection at every node asked for.
    """
    system = assemble_system(satellite, elements)
    omega2, vectors, _, _, rigid_vectors = solve_modes(system, count)
    if rigid:
        vectors = np.hstack([rigid_vectors, vectors])
        omega2 = np.concatenate([[0.0, 0.0], omega2])
    nodes = system.nodal_values(vectors)                # (boom, node, (y, y'), mode)
    k_e, m_e = beam_element_matrices(satellite.boom_length / elements, satellite.boom_bending_stiffness,
                                     satellite.boom_mass_per_length)
    v, theta = vectors[0], vectors[1]
    arm = satellite.body_radius + satellite.boom_length

    def moment(boom, node):
        u_e = np.concatenate([nodes[boom - 1, node], nodes[boom - 1, node + 1]])   # (4, modes)
        return -(k_e @ u_e - omega2 * (m_e @ u_e))[1]

    rows = {"attitude": theta, "translation": v,
            "tip_deflection_1": nodes[0, -1, 0] - v - theta * arm,
            "tip_deflection_2": nodes[1, -1, 0] - v + theta * arm,
            "root_moment_1": moment(1, 0), "root_moment_2": moment(2, 0)}
    for name, boom, node in moment_nodes:
        rows[name] = moment(boom, node)
        rows[f"w_{boom}_{node}"] = nodes[boom - 1, node, 0]
    columns = {"torque": theta, "force": v, "thruster": nodes[0, 0, 0]}
    return ModalRows(np.sqrt(omega2), rows, columns)
