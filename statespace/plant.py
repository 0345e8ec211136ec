"""The damped state-space plant of the truncated modal model (python-control).

States come in pairs (q_j, dq_j/dt) of modal coordinates: the rigid-body
translation and rotation (undamped, unrestrained), then the first N flexible
modes in frequency order, each with viscous damping zeta_j:

    q_j'' + 2 zeta_j w_j q_j' + w_j^2 q_j = sum_i b_ji u_i,

with b_ji the generalized force of unit input i on the mass-normalized mode
j.  A is block diagonal, so exact discretization and frequency response can
work mode by mode (`statespace.discretize`, `statespace.frequency_response`).

Inputs (satellite units): ``torque`` about the centre of mass, ``force`` at
the centre of mass, ``thruster`` on the body at the root of boom 1.
Outputs: ``attitude`` and ``rate`` of the body, ``translation`` of the body
centre, ``tip_deflection_1``/``_2`` (elastic, from the body-fixed axis),
``root_moment_1``/``_2``; optionally displacements or bending moments at
named stations.  See `statespace.signals` for units.
"""

__all__ = ["plant", "modal_parameters", "Station"]

from dataclasses import dataclass

import control
import numpy as np

from .forced_response import check_damping
from .modes import natural_modes, rigid_body_modes
from .signals import INPUTS, OUTPUTS


@dataclass(frozen=True)
class Station:
    """An extra output: the displacement at station u, or the bending moment at z on a boom.

    Attributes
    ----------
    name : str
        Output name.
    quantity : {"displacement", "bending_moment"}
    position : float
        u from the centre of mass (displacement) or z from the root (bending moment).
    boom : int
        1 or 2 (bending moment only).
    """

    name: str
    quantity: str
    position: float
    boom: int = 1

    def __post_init__(self):
        if self.quantity not in ("displacement", "bending_moment"):
            raise ValueError(f"Station quantity must be 'displacement' or 'bending_moment', "
                             f"got {self.quantity!r}")
        if self.name in INPUTS or self.name in OUTPUTS:
            raise ValueError(f"Station name {self.name!r} clashes with a standard signal")


def _select_modes(satellite, modes, omega_max):
    if (modes is None) == (omega_max is None):
        raise ValueError("give exactly one of modes (a count) or omega_max (a cut-off in rad/s)")
    if modes is not None:
        if isinstance(modes, bool) or not isinstance(modes, (int, np.integer)) or modes < 0:
            raise ValueError(f"modes must be an integer >= 0 (flexible modes kept), got {modes!r}")
        return natural_modes(satellite, modes) if modes > 0 else None
    if not (np.isfinite(omega_max) and omega_max > 0):
        raise ValueError(f"omega_max must be a finite number > 0 rad/s, got {omega_max!r}")
    count = 8
    while True:
        found = natural_modes(satellite, count)
        if found.omega_rad_s[-1] > omega_max:
            keep = int(np.count_nonzero(found.omega_rad_s <= omega_max))
            return found[:keep] if keep else None
        count *= 2


def _output_rows(modes, stations):
    """Output gains on the modal displacements, shape (outputs, modes)."""
    sat = modes.satellite
    tip = sat.body_radius + sat.boom_length
    theta, hub = modes.hub_rotation, modes.hub_translation
    w_tips = modes.displacement([tip, -tip])
    rows = {
        "attitude": theta,
        "translation": hub,
        "tip_deflection_1": w_tips[:, 0] - hub - theta * tip,
        "tip_deflection_2": w_tips[:, 1] - hub + theta * tip,
        "root_moment_1": modes.bending_moment([0.0], boom=1)[:, 0],
        "root_moment_2": modes.bending_moment([0.0], boom=2)[:, 0],
    }
    for station in stations:
        if station.quantity == "displacement":
            rows[station.name] = modes.displacement([station.position])[:, 0]
        else:
            rows[station.name] = modes.bending_moment([station.position], boom=station.boom)[:, 0]
    return rows


def _input_columns(modes):
    """Generalized forces of unit inputs, shape (modes, inputs)."""
    sat = modes.satellite
    return np.column_stack([modes.hub_rotation, modes.displacement([0.0])[:, 0],
                            modes.displacement([sat.body_radius])[:, 0]])


def plant(satellite, modes=None, zeta=1e-3, omega_max=None, static_correction=False,
          stations=(), reference_modes=1000, name="plant"):
    """The truncated modal model of `satellite` as a `control.StateSpace`.

    Parameters
    ----------
    satellite : Satellite
    modes : int, optional
        Number of flexible modes kept (>= 0), in frequency order.
    zeta : float or array_like, shape (N,)
        Viscous damping ratio of every flexible mode, or one per mode, [0, 1).
    omega_max : float, optional
        Instead of `modes`: keep every flexible mode with w <= omega_max (rad/s).
    static_correction : bool
        Add the quasi-static contribution of the truncated modes (residual
        flexibility, the mode-acceleration method) as a feed-through D, so
        that the low-frequency response matches the converged model.  It is
        summed over modes N+1 .. `reference_modes`.
    stations : sequence of Station
        Extra outputs.
    reference_modes : int
        Modes summed for the static correction.
    name : str
        System name (for `control.interconnect`).

    Returns
    -------
    control.StateSpace
        2 (N + 2) states, inputs ``torque, force, thruster``, outputs
        ``attitude, rate, translation, tip_deflection_1, tip_deflection_2,
        root_moment_1, root_moment_2`` and the stations'.

    Examples
    --------
    >>> from statespace import Satellite, plant
    >>> g = plant(Satellite.ats_d(), modes=6, zeta=1e-3)
    >>> g.nstates, g.input_labels
    (16, ['torque', 'force', 'thruster'])
    """
    stations = tuple(stations)
    flexible = _select_modes(satellite, modes, omega_max)
    count = 0 if flexible is None else len(flexible)
    zeta = check_damping(zeta, count) if count else np.zeros(0)
    kept = rigid_body_modes(satellite) if flexible is None else rigid_body_modes(satellite) + flexible
    omega = kept.omega_rad_s
    damping = np.concatenate([[0.0, 0.0], zeta])
    n = len(kept)
    a = np.zeros((2 * n, 2 * n))
    for j in range(n):
        a[2 * j, 2 * j + 1] = 1.0
        a[2 * j + 1, 2 * j] = -omega[j]**2
        a[2 * j + 1, 2 * j + 1] = -2 * damping[j] * omega[j]
    columns = _input_columns(kept)
    b = np.zeros((2 * n, 3))
    b[1::2, :] = columns
    rows = _output_rows(kept, stations)
    output_names = list(OUTPUTS) + [s.name for s in stations]
    c = np.zeros((len(output_names), 2 * n))
    for k, output in enumerate(output_names):
        if output == "rate":
            c[k, 1::2] = rows["attitude"]
        else:
            c[k, 0::2] = rows[output]
    d = np.zeros((len(output_names), 3))
    if static_correction:
        d = _residual_flexibility(satellite, count, stations, output_names, reference_modes)
    states = []
    for j in range(n):
        label = ("translation", "rotation")[j] if j < 2 else str(j - 1)
        states += [f"q_{label}", f"dq_{label}"]
    return control.ss(a, b, c, d, inputs=list(INPUTS), outputs=output_names, states=states, name=name)


def _residual_flexibility(satellite, count, stations, output_names, reference_modes):
    """sum over modes count+1 .. reference_modes of c_j b_j^T / w_j^2 (rate row zero)."""
    if reference_modes <= count:
        raise ValueError(f"reference_modes must exceed the modes kept ({count}), got {reference_modes}")
    truncated = natural_modes(satellite, reference_modes)[count:]
    rows = _output_rows(truncated, stations)
    columns = _input_columns(truncated) / truncated.omega_rad_s[:, None]**2
    d = np.zeros((len(output_names), 3))
    for k, output in enumerate(output_names):
        if output != "rate":
            d[k] = rows[output] @ columns
    return d


def modal_parameters(system):
    """Natural frequencies and damping ratios of the 2x2 modal blocks of a plant's A.

    Raises `ValueError` if A is not block diagonal in the plant's modal form.

    Returns
    -------
    omega : ndarray, shape (n_blocks,)
        rad/s (0 for rigid-body blocks).
    zeta : ndarray, shape (n_blocks,)
    """
    a = np.asarray(system.A, float)
    n = a.shape[0]
    if n % 2:
        raise ValueError("A must be made of 2x2 modal blocks (an even number of states)")
    blocks = n // 2
    mask = np.zeros_like(a, bool)
    for j in range(blocks):
        mask[2 * j:2 * j + 2, 2 * j:2 * j + 2] = True
    upper = a[0::2, 0::2].diagonal(), a[0::2, 1::2].diagonal()
    if np.any(a[~mask] != 0) or np.any(upper[0] != 0) or np.any(upper[1] != 1):
        raise ValueError("A is not in modal form: blocks [[0, 1], [-w^2, -2 zeta w]] on the diagonal")
    omega = np.sqrt(-a[1::2, 0::2].diagonal())
    two_zeta_omega = -a[1::2, 1::2].diagonal()
    with np.errstate(divide="ignore", invalid="ignore"):
        zeta = np.where(omega > 0, two_zeta_omega / (2 * omega), 0.0)
    return omega, zeta
