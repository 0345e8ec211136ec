"""The damped three-axis plant of a general satellite (python-control).

The modal form is the planar plant's (`statespace.plant`): states in pairs
(q_j, dq_j/dt) of mass-normalized modal coordinates, the six rigid-body
modes first (undamped, unrestrained), then the first N flexible modes of
`statespace.general_modes.general_natural_modes` in frequency order,

    q_j'' + 2 zeta_j w_j q_j' + w_j^2 q_j = sum_i b_ji u_i,

so that A is block diagonal and `statespace.discretize`,
`statespace.frequency_response` and the loop analysis work mode by mode.

Each input's column b_j is the work of a unit input on mode j: a torque
or a force on the body takes the body's 6-vector (X, Theta) of the mode;
a thruster of force f along d at a point p of the body works through
d . (X + Theta x p); one on a boom through d . (the boom's total
displacement at its station).  Each output row is a linear functional of
the mode's exact shape (`statespace.boom_stiffness.boom_fields`).

Signals (the satellite's unit system; see `general_signals`):

- inputs ``torque_x/_y/_z`` (on the body, body axes), ``force_x/_y/_z``
  (at the body's centre of mass), then one per thruster of the satellite
  file, named by the thruster: its force along its direction;
- outputs ``attitude_x/_y/_z`` (the body's small rotation vector),
  ``rate_x/_y/_z``, ``translation_x/_y/_z`` (the body's centre of mass),
  and per boom ``<boom>_tip_deflection_1/_2`` (elastic, from the
  body-fixed line, along the boom's lateral axis a1 and a2 = e x a1),
  ``<boom>_root_moment_1/_2`` (EI_1 u_1'' and EI_2 u_2'' at the root) and,
  where the boom twists, ``<boom>_root_torque`` (GJ phi' at the root);
  then the stations' (`BoomStation`).
"""

__all__ = ["general_plant", "general_signals", "BoomStation", "rigid_body_compliance", "axis_inertias",
           "first_torque_frequency"]

import math
import numbers
from dataclasses import dataclass

import control
import numpy as np

from . import boom_stiffness as bs
from .forced_response import check_damping
from .general_modes import count_modes_below, general_natural_modes, RIGID_BODY_MODE_COUNT
from .limits import MAX_MODE_SET, MAX_MODES, MAX_STATIONS
from .validation import count_at_least, positive_number

AXES = ("x", "y", "z")
_STATION_QUANTITIES = {
    # quantity -> (output suffixes, kind, description of each output)
    "deflection": (("_1", "_2"), "length", ("elastic deflection from the body-fixed line along a1",
                                            "elastic deflection from the body-fixed line along a2")),
    "bending_moment": (("_1", "_2"), "moment", ("bending moment EI_1 u_1''", "bending moment EI_2 u_2''")),
    "twist": (("",), "angle", ("elastic twist of the cross-section from the root's rotation about the boom",)),
    "torsional_moment": (("",), "moment", ("torsional moment GJ phi'",)),
}


@dataclass(frozen=True)
class BoomStation:
    """Extra outputs of a general plant at a distance along one boom.

    Attributes
    ----------
    name : str
        Output name (an identifier); ``deflection`` and ``bending_moment``
        give two outputs, ``<name>_1`` and ``<name>_2`` (along the boom's
        a1 and a2), ``twist`` and ``torsional_moment`` one, ``<name>``.
    boom : str
        The boom's name.
    distance : float
        From the boom's root along it (ft | m), 0 .. its length.
    quantity : {"deflection", "bending_moment", "twist", "torsional_moment"}
        The elastic deflection from the body-fixed line (length), the
        bending moment (force length), the elastic twist (rad) or the
        torsional moment (force length).
    """

    name: str
    boom: str
    distance: float
    quantity: str = "deflection"

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise ValueError(f"station name must be an identifier (letters, digits, _), got {self.name!r}")
        if not isinstance(self.boom, str):
            raise ValueError(f"station {self.name!r}: boom must be a boom's name, got {self.boom!r}")
        if isinstance(self.distance, bool) or not isinstance(self.distance, numbers.Real) \
                or not math.isfinite(self.distance):
            raise ValueError(f"station {self.name!r}: distance must be a finite number, got {self.distance!r}")
        if self.quantity not in _STATION_QUANTITIES:
            raise ValueError(f"station {self.name!r}: quantity must be one of {list(_STATION_QUANTITIES)}, "
                             f"got {self.quantity!r}")

    @property
    def outputs(self):
        """The output names of this station (tuple of str)."""
        return tuple(self.name + suffix for suffix in _STATION_QUANTITIES[self.quantity][0])


def _thrusters(satellite):
    return tuple(getattr(satellite, "thrusters", ()) or ())


def general_signals(satellite, stations=()):
    """The inputs and outputs of the plant of `satellite`, with kind and description.

    Returns
    -------
    inputs, outputs : dict
        name -> (kind, description); the unit of a kind in a unit system is
        `statespace.signals.unit_of_kind`.
    """
    inputs = {f"torque_{a}": ("moment", f"torque on the body about the body's {a} axis") for a in AXES}
    inputs |= {f"force_{a}": ("force", f"force on the body at its centre of mass along {a}") for a in AXES}
    for thruster in _thrusters(satellite):
        inputs[thruster.name] = ("force", f"force of thruster {thruster.name!r} along its direction "
                                          f"(rated {thruster.thrust:g})")
    outputs = {f"attitude_{a}": ("angle", f"small rotation of the body about {a}") for a in AXES}
    outputs |= {f"rate_{a}": ("angular_rate", f"rotation rate of the body about {a}") for a in AXES}
    outputs |= {f"translation_{a}": ("length", f"displacement of the body's centre of mass along {a}")
                for a in AXES}
    for boom in satellite.booms:
        for i in (1, 2):
            outputs[f"{boom.name}_tip_deflection_{i}"] = (
                "length", f"elastic deflection of the tip of {boom.name} along a{i}, from the body-fixed line")
        for i in (1, 2):
            outputs[f"{boom.name}_root_moment_{i}"] = (
                "moment", f"bending moment EI_{i} u_{i}'' at the root of {boom.name}")
        if not boom.torsionally_rigid:
            outputs[f"{boom.name}_root_torque"] = ("moment", f"torsional moment GJ phi' at the root of {boom.name}")
    for station in stations:
        _, kind, descriptions = _STATION_QUANTITIES[station.quantity]
        for part, output in zip(descriptions, station.outputs):
            outputs[output] = (kind, f"{part} of {station.boom} at {station.distance:g} "
                                     f"{satellite.unit_system.length} from its root")
    return inputs, outputs


def _check_stations(satellite, stations):
    if isinstance(stations, (str, bytes, BoomStation)):
        raise ValueError(f"stations must be a sequence of BoomStation, got {stations!r}")
    try:
        stations = tuple(stations)
    except TypeError:
        raise ValueError(f"stations must be a sequence of BoomStation, got {stations!r}") from None
    if len(stations) > MAX_STATIONS:
        raise ValueError(f"stations: at most {MAX_STATIONS} stations (statespace.limits.MAX_STATIONS), "
                         f"got {len(stations)}")
    booms = {b.name: b for b in satellite.booms}
    taken = set(general_signals(satellite)[0]) | set(general_signals(satellite)[1])
    checked = []
    for station in stations:
        if not isinstance(station, BoomStation):
            raise ValueError(f"stations of a general satellite must be BoomStation objects, got {station!r}")
        if station.boom not in booms:
            raise ValueError(f"station {station.name!r}: boom must be one of {list(booms)}, got {station.boom!r}")
        boom = booms[station.boom]
        if boom.torsionally_rigid and station.quantity in ("twist", "torsional_moment"):
            raise ValueError(f"station {station.name!r}: boom {boom.name!r} is torsionally rigid (no "
                             f"torsional_stiffness): its twist is the root's and its torsional moment is not "
                             f"modelled; quantity must be 'deflection' or 'bending_moment'")
        slack = 1e-12 * boom.length
        if not -slack <= station.distance <= boom.length + slack:
            raise ValueError(f"station {station.name!r}: distance = {station.distance!r} is off boom "
                             f"{boom.name!r}: accepted range is [0, {boom.length!r}] {satellite.unit_system.length}")
        clash = taken.intersection(station.outputs)
        if clash:
            raise ValueError(f"station {station.name!r}: output {sorted(clash)[0]!r} clashes with another signal")
        taken.update(station.outputs)
        checked.append(BoomStation(station.name, station.boom, min(max(float(station.distance), 0.0), boom.length),
                                   station.quantity))
    return tuple(checked)


def _select_modes(satellite, modes, omega_max):
    if (modes is None) == (omega_max is None):
        raise ValueError("give exactly one of modes (a count) or omega_max (a cut-off in rad/s)")
    if modes is not None:
        return count_at_least("modes", modes, 0, "flexible modes kept", maximum=MAX_MODES)
    omega_max = positive_number("omega_max", omega_max, unit="rad/s")
    # a root at omega_max itself is kept: count just above it
    found = count_modes_below(satellite, omega_max * (1 + 1e-9)) - RIGID_BODY_MODE_COUNT
    if found > MAX_MODES:
        raise ValueError(f"omega_max = {omega_max!r} rad/s keeps {found} flexible modes, more than the "
                         f"{MAX_MODES} a plant may have (statespace.limits.MAX_MODES)")
    return found


def _lateral_from_root(root_local, distance):
    """The lateral displacement (a1, a2) at `distance` of a boom moving rigidly with its root.

    The root 6-vector (u_e, u_1, u_2, theta_e, theta_1, theta_2) in the boom's
    axes carries a point x e to u + theta x (x e) = u + x (0, theta_2, -theta_1).
    """
    return np.array([root_local[1] + distance * root_local[5], root_local[2] - distance * root_local[4]])


class _ModeFunctionals:
    """Input columns and output rows of a set of modes (rigid or flexible): the plant's B and C."""

    def __init__(self, satellite, stations):
        self.satellite = satellite
        self.stations = stations
        self.booms = tuple(satellite.booms)
        self.thrusters = _thrusters(satellite)
        names = [b.name for b in self.booms]
        # per boom, the distances at which the exact shape is needed: root, tip, stations, thrusters
        self.distances = []
        for boom in self.booms:
            extra = [s.distance for s in stations if s.boom == boom.name]
            extra += [t.distance for t in self.thrusters if t.boom == boom.name]
            self.distances.append(np.array([0.0, boom.length] + extra))
        self.station_slots = []
        counters = [2] * len(self.booms)
        for s in stations:
            k = names.index(s.boom)
            self.station_slots.append((k, counters[k]))
            counters[k] += 1
        self.thruster_slots = []
        for t in self.thrusters:
            if t.boom is None:
                self.thruster_slots.append(None)
            else:
                k = names.index(t.boom)
                self.thruster_slots.append((k, counters[k]))
                counters[k] += 1

    def evaluate(self, modes, start=0, stop=None):
        """(columns (n, inputs), rows: dict output -> (n,)) of modes start .. stop - 1 of a GeneralModes."""
        stop = len(modes) if stop is None else stop
        n = stop - start
        body = modes.body[start:stop]                       # (n, 6): X, Theta
        vectors = modes._vectors[start:stop]
        omegas = modes.omega_rad_s[start:stop]
        assembly = modes._assembly
        rows = {f"attitude_{a}": body[:, 3 + i] for i, a in enumerate(AXES)}
        rows |= {f"translation_{a}": body[:, i] for i, a in enumerate(AXES)}
        columns = [body[:, 3:], body[:, :3]]
        thruster_columns = np.zeros((n, len(self.thrusters)))
        for t_index, (thruster, slot) in enumerate(zip(self.thrusters, self.thruster_slots)):
            if slot is None:
                point = np.asarray(thruster.point(self.satellite), float)
                direction = np.asarray(thruster.direction, float)
                thruster_columns[:, t_index] = body[:, :3] @ direction + body[:, 3:] @ np.cross(point, direction)
        fields = {}
        for k, boom in enumerate(self.booms):
            moment = np.zeros((n, 2))
            tip = np.zeros((n, 2))
            torque = np.zeros(n)
            for j in range(n):
                nodal = assembly.nodal_of_boom(vectors[j], k)
                f = bs.boom_fields(float(omegas[j]), boom, nodal, self.distances[k])
                fields[k, j] = (nodal[:6], f)
                moment[j] = f.bending_moment[0]
                torque[j] = f.torsional_moment[0]
                tip[j] = f.deflection[1] - _lateral_from_root(nodal[:6], boom.length)
            for i in (1, 2):
                rows[f"{boom.name}_tip_deflection_{i}"] = tip[:, i - 1]
            for i in (1, 2):
                rows[f"{boom.name}_root_moment_{i}"] = moment[:, i - 1]
            if not boom.torsionally_rigid:
                rows[f"{boom.name}_root_torque"] = torque
        for t_index, (thruster, slot) in enumerate(zip(self.thrusters, self.thruster_slots)):
            if slot is not None:
                k, at = slot
                local_direction = np.asarray(self.booms[k].axes, float) @ np.asarray(thruster.direction, float)
                for j in range(n):
                    _, f = fields[k, j]
                    displacement = np.array([f.axial[at], f.deflection[at, 0], f.deflection[at, 1]])
                    thruster_columns[j, t_index] = local_direction @ displacement
        columns.append(thruster_columns)
        for station, (k, at) in zip(self.stations, self.station_slots):
            values = np.zeros((n, 2))
            for j in range(n):
                root, f = fields[k, j]
                if station.quantity == "deflection":
                    values[j] = f.deflection[at] - _lateral_from_root(root, station.distance)
                elif station.quantity == "bending_moment":
                    values[j] = f.bending_moment[at]
                elif station.quantity == "twist":
                    values[j, 0] = f.twist[at] - root[3]
                else:
                    values[j, 0] = f.torsional_moment[at]
            for i, output in enumerate(station.outputs):
                rows[output] = values[:, i]
        return np.column_stack(columns), rows


def general_plant(satellite, modes=None, zeta=1e-3, omega_max=None, static_correction=False,
                  stations=(), reference_modes=None, name="plant"):
    """The truncated three-axis modal model of a general satellite as a `control.StateSpace`.

    Parameters
    ----------
    satellite : GeneralSatellite
    modes : int, optional
        Flexible modes kept, 0 .. `statespace.limits.MAX_MODES`, in
        frequency order; a repeated frequency counts once per multiplicity.
    zeta : float or array_like, shape (N,)
        Viscous damping ratio of every flexible mode, or one per mode, [0, 1).
    omega_max : float, optional
        Instead of `modes`: keep every flexible mode with w <= omega_max
        (rad/s), counted exactly (Wittrick-Williams) before any is computed.
    static_correction : bool
        Add the quasi-static contribution of modes N+1 .. `reference_modes`
        (residual flexibility) as a feed-through D.
    stations : sequence of BoomStation
        Extra outputs along the booms.
    reference_modes : int, optional
        Modes summed for the static correction, more than the kept ones
        and at most `statespace.limits.MAX_MODE_SET`; default 1000 (or the
        most the general solver takes for this satellite, if fewer).
    name : str

    Returns
    -------
    control.StateSpace
        2 (6 + N) states; inputs and outputs as `general_signals` lists
        them, in the satellite's unit system.

    Examples
    --------
    >>> from statespace import Satellite, plant
    >>> sat = Satellite.from_toml("examples/sail_cross.toml")
    >>> g = plant(sat, modes=8)
    >>> g.nstates, g.input_labels[:6]
    (28, ['torque_x', 'torque_y', 'torque_z', 'force_x', 'force_y', 'force_z'])
    """
    if not isinstance(static_correction, (bool, np.bool_)):
        raise ValueError(f"static_correction must be True or False, got {static_correction!r}")
    if not isinstance(name, str) or not name:
        raise ValueError(f"name must be a non-empty string, got {name!r}")
    stations = _check_stations(satellite, stations)
    count = _select_modes(satellite, modes, omega_max)
    zeta = check_damping(zeta, count)
    if static_correction:
        if reference_modes is None:
            reference_modes = min(1000, _most_modes(satellite))
        reference_modes = count_at_least("reference_modes", reference_modes, count + 1,
                                         f"modes summed for the static correction, more than the "
                                         f"{count} kept", maximum=MAX_MODE_SET)
    found = general_natural_modes(satellite, max(count, reference_modes if static_correction else 1))
    functionals = _ModeFunctionals(satellite, stations)
    rigid_columns, rigid_rows = functionals.evaluate(found.rigid_body_modes)
    flexible_columns, flexible_rows = functionals.evaluate(found, 0, count) if count else (None, None)
    inputs, outputs = general_signals(satellite, stations)
    input_names, output_names = list(inputs), list(outputs)
    omega = np.concatenate([np.zeros(RIGID_BODY_MODE_COUNT), found.omega_rad_s[:count]])
    damping = np.concatenate([np.zeros(RIGID_BODY_MODE_COUNT), zeta])
    n = omega.size
    a = np.zeros((2 * n, 2 * n))
    a[0::2, 1::2] = np.eye(n)
    a[1::2, 0::2] = np.diag(-omega**2)
    a[1::2, 1::2] = np.diag(-2 * damping * omega)
    columns = rigid_columns if not count else np.vstack([rigid_columns, flexible_columns])
    b = np.zeros((2 * n, len(input_names)))
    b[1::2, :] = columns
    c = np.zeros((len(output_names), 2 * n))
    for k, output in enumerate(output_names):
        if output.startswith("rate_"):
            source = "attitude_" + output[-1]
            c[k, 1::2] = _stack(rigid_rows, flexible_rows, source)
        else:
            c[k, 0::2] = _stack(rigid_rows, flexible_rows, output)
    d = np.zeros((len(output_names), len(input_names)))
    if static_correction:
        t_columns, t_rows = functionals.evaluate(found, count, reference_modes)
        t_columns = t_columns / found.omega_rad_s[count:reference_modes, None]**2
        for k, output in enumerate(output_names):
            if not output.startswith("rate_"):
                d[k] = t_rows[output] @ t_columns
    states = []
    for label in [m.split()[0] + "_" + m.split()[-1] for m in found.rigid_body_modes.labels] + \
            [str(j + 1) for j in range(count)]:
        states += [f"q_{label}", f"dq_{label}"]
    return control.ss(a, b, c, d, inputs=input_names, outputs=output_names, states=states, name=name)


def _most_modes(satellite):
    from .general_modes import _Assembly
    from .limits import MAX_GENERAL_MODE_WORK
    return MAX_GENERAL_MODE_WORK // _Assembly(satellite).size**2


def _stack(rigid_rows, flexible_rows, output):
    if flexible_rows is None:
        return rigid_rows[output]
    return np.concatenate([rigid_rows[output], flexible_rows[output]])


def rigid_body_compliance(satellite):
    """The rigid-body part of the plant's [force; torque] -> [translation; attitude] transfer, times -w^2.

    Returns
    -------
    ndarray, shape (6, 6)
        The inverse of the 6 x 6 rigid mass matrix of the whole satellite
        about the body's centre of mass (`GeneralSatellite.rigid_mass_matrix`):
        at frequencies far below the first flexible mode the transfer is
        -(this) / w^2.  Rows and columns (translation x, y, z, rotation x, y, z).
    """
    return np.linalg.inv(np.asarray(satellite.rigid_mass_matrix, float))


def axis_inertias(satellite):
    """The rigid inertia each body axis sees about the centre of mass, 1 / (J^-1)_ii, shape (3,).

    The attitude response about axis i to a torque about i, far below the
    first flexible mode, is -(J^-1)_ii / w^2: a single-axis design uses this
    inertia (slug ft^2 | kg m^2).
    """
    return 1.0 / np.diag(np.linalg.inv(np.asarray(satellite.inertia_about_centre_of_mass, float)))


def first_torque_frequency(satellite, modes=20):
    """The lowest flexible frequency (rad/s) that a body torque excites and the attitude sees.

    A symmetric satellite's lowest modes may leave the body still (ATS-D's
    first, symmetric mode): they do not bound an attitude loop's bandwidth.
    Searched among the first `modes` flexible modes; ValueError if none.
    """
    g = general_plant(satellite, modes=modes)
    attitude = [g.output_labels.index(f"attitude_{a}") for a in AXES]
    torque = [g.input_labels.index(f"torque_{a}") for a in AXES]
    c = np.asarray(g.C, float)[attitude][:, 0::2]                  # (3, blocks)
    b = np.asarray(g.B, float)[1::2][:, torque]                    # (blocks, 3)
    residue = np.abs(c.T[:, :, None] * b[:, None, :]).max(axis=(1, 2))
    omega = np.sqrt(-np.asarray(g.A, float)[1::2, 0::2].diagonal())
    coupled = (omega > 0) & (residue > 1e-12 * residue.max())
    if not np.any(coupled):
        raise ValueError(f"none of the first {modes} flexible modes of {satellite.name!r} is excited by a body "
                         f"torque")
    return float(omega[coupled].min())
