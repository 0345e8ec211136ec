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

__all__ = ["plant", "modal_parameters", "check_modal_plant", "modes_below", "Station", "truncate"]

import math
import numbers
from dataclasses import dataclass, replace

import control
import numpy as np

from .forced_response import check_damping
from .frequency_equation import roots_below
from .limits import MAX_MODE_SET, MAX_MODES, MAX_STATIONS
from .modes import NaturalModes, boom_boundary, check_satellite, natural_modes, rigid_body_modes
from .signals import INPUTS, OUTPUTS
from .validation import count_at_least, positive_number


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
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise ValueError(f"Station name must be an identifier (letters, digits, _), got {self.name!r}")
        if isinstance(self.position, bool) or not isinstance(self.position, numbers.Real) \
                or not math.isfinite(self.position):
            raise ValueError(f"Station {self.name!r}: position must be a finite number, got {self.position!r}")
        if self.boom not in (1, 2) or isinstance(self.boom, bool):
            raise ValueError(f"Station {self.name!r}: boom must be 1 or 2, got {self.boom!r}")
        if self.quantity not in ("displacement", "bending_moment"):
            raise ValueError(f"Station quantity must be 'displacement' or 'bending_moment', "
                             f"got {self.quantity!r}")
        if self.name in INPUTS or self.name in OUTPUTS:
            raise ValueError(f"Station name {self.name!r} clashes with a standard signal")


def _select_modes(satellite, modes, omega_max):
    if (modes is None) == (omega_max is None):
        raise ValueError("give exactly one of modes (a count) or omega_max (a cut-off in rad/s)")
    if isinstance(modes, NaturalModes):
        # modes solved already (e.g. by statespace.batch_modes for a whole campaign at once)
        if modes.satellite is not satellite:
            raise ValueError("modes: these NaturalModes belong to another satellite object; give the "
                             "satellite they were solved for, or a mode count")
        if len(modes) > MAX_MODES or np.any(modes.lambda_L0 <= 0) or np.any(np.diff(modes.omega_rad_s) < 0):
            raise ValueError(f"modes: give at most {MAX_MODES} flexible modes in increasing frequency (as "
                             f"natural_modes returns them), got {len(modes)}")
        return modes if len(modes) else None
    if modes is not None:
        modes = count_at_least("modes", modes, 0, "flexible modes kept", maximum=MAX_MODES)
        return natural_modes(satellite, modes) if modes > 0 else None
    omega_max = positive_number("omega_max", omega_max, unit="rad/s")
    # counted just above the cut-off first (a root at omega_max itself is
    # counted either way), so that no mode is computed for an absurd cut-off
    upper = modes_below(satellite, omega_max * (1 + 1e-9))
    if upper > MAX_MODES:
        raise ValueError(f"omega_max = {omega_max!r} rad/s keeps about {upper} flexible modes, more than "
                         f"the {MAX_MODES} a plant may have (statespace.limits.MAX_MODES)")
    found = natural_modes(satellite, upper + 1)
    keep = int(np.count_nonzero(found.omega_rad_s <= omega_max))
    return found[:keep] if keep else None


def modes_below(satellite, omega_rad_s):
    """The number of flexible modes with w < `omega_rad_s`, counted (Wittrick-Williams).

    Counts far beyond `MAX_MODES` are estimated from the asymptote (each
    family has one root per pi of lambda*L0) rather than counted.
    """
    beta = np.sqrt(omega_rad_s / satellite.frequency_scale)
    if beta > (MAX_MODES + 8) * np.pi:
        return int(2 * beta / np.pi)
    return sum(int(roots_below(beta, boom_boundary(satellite, family)))
               for family in ("symmetric", "antisymmetric"))


def _check_stations(satellite, stations):
    """`stations` as a tuple of `Station`, each on the satellite (clipped to it within 1e-12), with distinct names."""
    if isinstance(stations, (str, bytes, Station)):
        raise ValueError(f"stations must be a sequence of Station, got {stations!r}")
    try:
        stations = tuple(stations)
    except TypeError:
        raise ValueError(f"stations must be a sequence of Station, got {stations!r}") from None
    if len(stations) > MAX_STATIONS:
        raise ValueError(f"stations: at most {MAX_STATIONS} stations (statespace.limits.MAX_STATIONS), "
                         f"got {len(stations)}")
    seen, checked = set(), []
    half = satellite.body_radius + satellite.boom_length
    length = satellite.unit_system.length
    for station in stations:
        if not isinstance(station, Station):
            raise ValueError(f"stations must be Station objects, got {station!r}")
        if station.name in seen:
            raise ValueError(f"two stations are named {station.name!r}: station names must be distinct")
        seen.add(station.name)
        if station.quantity == "displacement":
            low, high, what = -half, half, "u from the centre of mass"
        else:
            low, high, what = 0.0, satellite.boom_length, "z from the boom root"
        # a tip typed as R + L0 may differ from the sum computed here by an ulp
        slack = 1e-12 * high
        if not low - slack <= station.position <= high + slack:
            raise ValueError(f"station {station.name!r}: position = {station.position!r} {length} is "
                             f"off the satellite: accepted range is [{low:g}, {high:g}] {length} ({what})")
        checked.append(replace(station, position=min(max(station.position, low), high)))
    return tuple(checked)


def _output_rows(modes, stations):
    """Output gains on the modal displacements, shape (outputs, modes)."""
    sat = modes.satellite
    # the tips, named by their distance from each root: u = +-(R + L0) - R
    # can land an ulp beyond L0
    tip = sat.body_radius + sat.boom_length
    theta, hub = modes.hub_rotation, modes.hub_translation
    rows = {
        "attitude": theta,
        "translation": hub,
        "tip_deflection_1": modes.boom_displacement([sat.boom_length], boom=1)[:, 0] - hub - theta * tip,
        "tip_deflection_2": modes.boom_displacement([sat.boom_length], boom=2)[:, 0] - hub + theta * tip,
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
          stations=(), reference_modes=None, name="plant"):
    """The truncated modal model of `satellite` as a `control.StateSpace`.

    Parameters
    ----------
    satellite : Satellite or GeneralSatellite
    modes : int or NaturalModes, optional
        Number of flexible modes kept, 0 .. `statespace.limits.MAX_MODES`
        (2000), in frequency order; or those modes, solved already for
        this `satellite` (``natural_modes(satellite, n)``, or
        `statespace.batch_modes` for many satellites at once).
    zeta : float or array_like, shape (N,)
        Viscous damping ratio of every flexible mode, or one per mode, [0, 1).
    omega_max : float, optional
        Instead of `modes`: keep every flexible mode with w <= omega_max
        (rad/s), at most `MAX_MODES` of them (counted exactly before any
        mode is computed).
    static_correction : bool
        Add the quasi-static contribution of the truncated modes (residual
        flexibility, the mode-acceleration method) as a feed-through D, so
        that the low-frequency response matches the converged model.  It is
        summed over modes N+1 .. `reference_modes`.
    stations : sequence of Station
        Extra outputs, at most `statespace.limits.MAX_STATIONS`, with
        distinct names, each on the satellite.
    reference_modes : int, optional
        Modes summed for the static correction, more than `modes` and at
        most `statespace.limits.MAX_MODE_SET` (10,000); default 1000.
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

    A `GeneralSatellite` gets its three-axis plant
    (`statespace.general_plant.general_plant`, with `BoomStation` stations).
    """
    from .general_satellite import GeneralSatellite
    if isinstance(satellite, GeneralSatellite):
        from .general_plant import general_plant
        return general_plant(satellite, modes=modes, zeta=zeta, omega_max=omega_max,
                             static_correction=static_correction, stations=stations,
                             reference_modes=reference_modes, name=name)
    check_satellite(satellite)
    if reference_modes is None:
        reference_modes = 1000
    if not isinstance(static_correction, (bool, np.bool_)):
        raise ValueError(f"static_correction must be True or False, got {static_correction!r}")
    if not isinstance(name, str) or not name:
        raise ValueError(f"name must be a non-empty string, got {name!r}")
    stations = _check_stations(satellite, stations)
    flexible = _select_modes(satellite, modes, omega_max)
    count = 0 if flexible is None else len(flexible)
    zeta = check_damping(zeta, count)
    if static_correction:
        reference_modes = count_at_least("reference_modes", reference_modes, count + 1,
                                         f"modes summed for the static correction, more than the "
                                         f"{count} kept", maximum=MAX_MODE_SET)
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
    truncated = natural_modes(satellite, reference_modes)[count:]
    rows = _output_rows(truncated, stations)
    columns = _input_columns(truncated) / truncated.omega_rad_s[:, None]**2
    d = np.zeros((len(output_names), 3))
    for k, output in enumerate(output_names):
        if output != "rate":
            d[k] = rows[output] @ columns
    return d


def truncate(system, modes, static_correction=False):
    """The plant of the first `modes` flexible modes of a modal plant, its rigid-body modes kept.

    Mode by mode: the blocks are those of `system`, so a family of truncated
    plants costs one modal solution.

    Parameters
    ----------
    system : control.StateSpace
        A continuous plant in the modal form of `plant` (rigid-body blocks first).
    modes : int
        Flexible modes kept, 0 .. those of `system`.
    static_correction : bool
        False: D = 0.  True: D = the D of `system` (its own static
        correction, if any) plus the quasi-static contribution
        c_j b_j^T / w_j^2 of each dropped block (c_j its position gains).

    Returns
    -------
    control.StateSpace
        With the signal names of `system`.
    """
    check_modal_plant(system, "system")
    omega, _ = modal_parameters(system)
    rigid = int(np.count_nonzero(omega == 0))
    if np.any(omega[:rigid] != 0):
        raise ValueError("system: the rigid-body blocks (w = 0) must come first")
    flexible = omega.size - rigid
    modes = count_at_least("modes", modes, 0, f"flexible modes kept, at most the {flexible} of system",
                           maximum=flexible)
    if not isinstance(static_correction, (bool, np.bool_)):
        raise ValueError(f"static_correction must be True or False, got {static_correction!r}")
    keep = 2 * (rigid + modes)
    a, b, c = (np.asarray(m, float) for m in (system.A, system.B, system.C))
    d = np.zeros_like(np.asarray(system.D, float))
    if static_correction:
        # a rate output reads velocities only: its position gains, and so its static part, are zero
        d = np.asarray(system.D, float) + (c[:, keep::2] / omega[rigid + modes:]**2) @ b[keep + 1::2]
    return control.ss(a[:keep, :keep], b[:keep], c[:, :keep], d, inputs=list(system.input_labels),
                      outputs=list(system.output_labels), states=list(system.state_labels[:keep]),
                      name=system.name)


def check_modal_plant(system, name="system"):
    """Raise ValueError unless `system` is a continuous-time plant in the modal form of `plant`."""
    if not isinstance(system, control.StateSpace):
        raise ValueError(f"{name} must be a control.StateSpace from statespace.plant, "
                         f"got {type(system).__name__}")
    if not control.isctime(system, strict=True):
        raise ValueError(f"{name} must be continuous-time (dt = 0), got dt = {system.dt!r}: pass the "
                         f"continuous plant of statespace.plant")
    modal_parameters(system)
    return system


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
    if np.any((omega == 0) & (two_zeta_omega != 0)):
        raise ValueError("A has a block [[0, 1], [0, -c]] with c != 0 (damping without stiffness): not a "
                         "rigid-body mode of the plant's modal form")
    with np.errstate(divide="ignore", invalid="ignore"):
        zeta = np.where(omega > 0, two_zeta_omega / (2 * omega), 0.0)
    return omega, zeta
