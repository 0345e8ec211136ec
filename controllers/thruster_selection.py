"""Thruster selection: a three-axis torque command to the forces of one-sided on/off thrusters.

Thruster k at point p_k (body axes, from the reference point `centre`, in
practice the centre of mass) pushes the body with force f_k >= 0 along the
unit direction d_k: torque (p_k - c) x d_k f_k and force d_k f_k.  Stacked,
torque = A f and net force = B f with A, B of shape (3, K)
(`thruster_torque_matrix`).

Selection rule (`ThrusterSelection.select`): the forces f solve

    minimize  |f|^2 + w^2 |B f|^2   subject to   A f = torque_command,  f >= 0,

the exact torque with the least (force squared plus weighted side force
squared); w = `force_weight` (dimensionless, default 1).  The cost is
strictly convex, so f is unique and continuous in the command (no chattering
between equivalent thruster sets, unlike a bare non-negative least squares
on A f = torque, which returns some vertex of the set of solutions and may
fire one thruster of a couple alone).  With w = 0 it is the minimum-norm
non-negative solution; w > 0 prefers combinations without net force (for
pure couples both thrusters of a couple share the load and the net force is
zero for any w).  It is a least-distance problem solved exactly by
non-negative least squares (Lawson & Hanson, *Solving Least Squares
Problems*, 1974, ch. 23, algorithm LDP, with ``scipy.optimize.nnls``).  The
problem is feasible for every command when the thrusters' torques
positively span R^3, which is checked on construction (`missing_torque_axes`).

Thrust limits are applied afterwards: ``saturation="clip"`` clips each f_k
to [0, thrust_k]; ``"scale"`` scales all forces by one factor (the torque
keeps its direction, with a smaller magnitude).  The achieved torque, its
error and the net force (the side effect on translation) are reported.

Fixed-step chain of blocks (`thruster_chain`), per thruster ``name``:

    torque_command_x/_y/_z -> ThrusterSelection -> name_force_command (N, in [0, thrust])
    -> TorqueCommand(thrust) -> name_command (in [0, 1])
    -> OneSidedPWPFModulator -> name_firing (0 or 1)
    -> OnOffThruster(thrust) -> name (N, the plant's input of that thruster)
"""

__all__ = ["thruster_torque_matrix", "missing_torque_axes", "SelectionResult", "ThrusterSelection",
           "select_thrusters", "OneSidedPWPFModulator", "thruster_chain"]

import math
import numbers
from typing import NamedTuple

import control
import numpy as np
from scipy.optimize import nnls

from statespace.validation import positive_number

from .three_axis import AXES, axis_names
from .thrusters import OnOffThruster, PWPFModulator, SchmittTrigger, TorqueCommand

#: a residual below this (of a unit torque, normalized matrix) counts as reached
_SPAN_TOLERANCE = 1e-9


def _finite(name, value, shape_text, ndim, last=None):
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of finite numbers of shape {shape_text}, got {value!r}") \
            from None
    if array.ndim != ndim or (last is not None and array.shape[-1] != last):
        raise ValueError(f"{name} must have shape {shape_text}, got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite, got {array.tolist()} (NaN or inf)")
    return array


def thruster_torque_matrix(points, directions, centre=(0.0, 0.0, 0.0)):
    """Torque and force per unit thrust of each thruster.

    Parameters
    ----------
    points : array_like, shape (K, 3)
        Point of application of each thruster's force, body axes (length).
    directions : array_like, shape (K, 3)
        Direction of each force on the body (normalized here; nonzero).
    centre : array_like, shape (3,)
        The point the torques are taken about (length), e.g. the centre of mass.

    Returns
    -------
    torque_matrix : ndarray, shape (3, K)
        Column k = (p_k - c) x d_k (torque per unit force: length).
    force_matrix : ndarray, shape (3, K)
        Column k = d_k (dimensionless).

    Examples
    --------
    >>> a, b = thruster_torque_matrix([[0, 0.5, 0]], [[0, 0, 2.0]])
    >>> a[:, 0].tolist(), b[:, 0].tolist()
    ([0.5, 0.0, 0.0], [0.0, 0.0, 1.0])
    """
    p = _finite("points", points, "(K, 3)", 2, 3)
    d = _finite("directions", directions, "(K, 3)", 2, 3)
    if d.shape != p.shape:
        raise ValueError(f"directions must have the shape of points {p.shape}, got shape {d.shape}")
    if p.shape[0] == 0:
        raise ValueError("points must hold at least one thruster, got shape (0, 3)")
    c = _finite("centre", centre, "(3,)", 1, 3)
    norm = np.linalg.norm(d, axis=1)
    if np.any(norm == 0):
        k = int(np.argmin(norm))
        raise ValueError(f"directions[{k}] must be a nonzero vector, got {d[k].tolist()}")
    d = d / norm[:, None]
    return np.cross(p - c, d).T, d.T


def missing_torque_axes(torque_matrix):
    """The signed body axes ("+x", ..., "-z") that no non-negative combination of thrusts produces.

    The columns positively span R^3 (any torque is A f with f >= 0) exactly
    when each of the six signed unit axes is; each is tested by
    ``scipy.optimize.nnls`` (residual below 1e-9 of the unit torque, with A
    scaled to a largest entry of 1).

    Parameters
    ----------
    torque_matrix : array_like, shape (3, K)

    Returns
    -------
    list of str
        Empty when every torque can be produced.

    Examples
    --------
    >>> missing_torque_axes([[1, -1, 0, 0, 0], [0, 0, 1, -1, 0], [0, 0, 0, 0, 1]])
    ['-z']
    """
    a = _finite("torque_matrix", torque_matrix, "(3, K)", 2)
    if a.shape[0] != 3:
        raise ValueError(f"torque_matrix must have shape (3, K), got shape {a.shape}")
    scale = np.max(np.abs(a))
    if scale == 0:
        return [f"{sign}{axis}" for axis in AXES for sign in "+-"]
    a = a / scale
    missing = []
    for i, axis in enumerate(AXES):
        for sign, value in (("+", 1.0), ("-", -1.0)):
            target = np.zeros(3)
            target[i] = value
            if nnls(a, target)[1] > _SPAN_TOLERANCE:
                missing.append(f"{sign}{axis}")
    return missing


class SelectionResult(NamedTuple):
    """The thrusters' forces for a torque command and what they achieve.

    Attributes
    ----------
    forces : ndarray, shape (K,)
        Force command of each thruster, in [0, thrust_k] (force unit).
    torque : ndarray, shape (3,)
        Torque the forces produce, A f (body axes, torque unit).
    force : ndarray, shape (3,)
        Net force, B f: the side effect on translation (body axes).
    torque_error : ndarray, shape (3,)
        torque - torque_command (0 unless saturated, to round-off).
    saturated : bool
        Whether a thrust limit was applied.
    """

    forces: np.ndarray
    torque: np.ndarray
    force: np.ndarray
    torque_error: np.ndarray
    saturated: bool


class ThrusterSelection:
    """Thruster selection for K one-sided thrusters, a block with ``step(dt, inputs)``.

    Parameters
    ----------
    points : array_like, shape (K, 3)
        Point of each thruster's force, body axes (length).
    directions : array_like, shape (K, 3)
        Direction of each force on the body (normalized).
    thrust : float or array_like, shape (K,)
        Maximum force of each thruster (force unit), > 0.
    names : sequence of str, optional
        Thruster names, unique (default ``thruster_1 .. thruster_K``): the
        plant input of each thruster has its name.
    centre : array_like, shape (3,)
        The point torques are about (the centre of mass), length.
    force_weight : float
        w >= 0, the weight of the net force in the cost; see the module.
    saturation : {"clip", "scale"}
        Thrust limit by clipping each force, or by one common scale factor.
    input : str
        Prefix of the torque command signals (``torque_command_x/_y/_z``).
    suffix : str
        Output ``name + suffix`` per thruster (default ``_force_command``;
        ``""`` drives the plant's thruster inputs directly: ideal throttled
        thrusters).

    Raises
    ------
    ValueError
        For bad shapes, NaN, a non-positive thrust, duplicate names, and when
        the thrusters cannot produce torque along some signed axis (named,
        e.g. ``-z``).

    Notes
    -----
    Signals: inputs ``torque_command_x/_y/_z`` (torque unit); outputs
    ``<name>_force_command`` per thruster (force unit, in [0, thrust]),
    ``side_force_x/_y/_z`` (the net force of those commands) and
    ``torque_error_x/_y/_z`` (achieved - commanded torque).

    Examples
    --------
    >>> points = [[0, 0.5, 0], [0, -0.5, 0], [0, 0.5, 0], [0, -0.5, 0],
    ...           [0.5, 0, 0], [-0.5, 0, 0], [0.5, 0, 0], [-0.5, 0, 0],
    ...           [0.5, 0, 0], [-0.5, 0, 0], [0.5, 0, 0], [-0.5, 0, 0]]
    >>> directions = [[0, 0, 1], [0, 0, -1], [0, 0, -1], [0, 0, 1],
    ...               [0, 0, -1], [0, 0, 1], [0, 0, 1], [0, 0, -1],
    ...               [0, 1, 0], [0, -1, 0], [0, -1, 0], [0, 1, 0]]
    >>> selection = ThrusterSelection(points, directions, thrust=1.0)
    >>> np.round(selection.select([0.1, 0, 0]).forces, 12).tolist()
    [0.1, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    """

    def __init__(self, points, directions, thrust, names=None, centre=(0.0, 0.0, 0.0), force_weight=1.0,
                 saturation="clip", input="torque_command", suffix="_force_command"):
        self.torque_matrix, self.force_matrix = thruster_torque_matrix(points, directions, centre)
        k = self.torque_matrix.shape[1]
        if isinstance(thrust, numbers.Real) and not isinstance(thrust, bool):
            self.thrust = np.full(k, positive_number("thrust", thrust))
        else:
            self.thrust = _finite("thrust", thrust, f"({k},)", 1)
            if self.thrust.shape != (k,):
                raise ValueError(f"thrust must have shape ({k},) (one per thruster), got shape "
                                 f"{self.thrust.shape}")
            for j, value in enumerate(self.thrust):
                positive_number(f"thrust[{j}]", float(value))
        if names is None:
            names = [f"thruster_{j + 1}" for j in range(k)]
        names = list(names)
        if len(names) != k or not all(isinstance(n, str) and n for n in names) or len(set(names)) != k:
            raise ValueError(f"names must be {k} unique non-empty strings (one per thruster), got {names!r}")
        self.names = names
        self.force_weight = positive_number("force_weight", force_weight, allow_zero=True)
        if saturation not in ("clip", "scale"):
            raise ValueError(f"saturation must be 'clip' or 'scale', got {saturation!r}")
        self.saturation = saturation
        missing = missing_torque_axes(self.torque_matrix)
        if missing:
            raise ValueError(f"the thrusters cannot produce torque along {', '.join(missing)} (no "
                             f"non-negative combination of their torques): points and directions must "
                             f"give torque about every axis, both signs")
        self.input_names = axis_names(input)
        self.output_names = [n + suffix for n in names]
        self.side_force_names = axis_names("side_force")
        self.torque_error_names = axis_names("torque_error")
        # least distance: x = L f with L^T L = I + w^2 B^T B; A f = t and f >= 0 become
        # G x >= h with G = [A L^-1; -A L^-1; L^-1], h = [t; -t; 0]
        metric = np.eye(k) + self.force_weight**2 * self.force_matrix.T @ self.force_matrix
        self._l_inverse = np.linalg.inv(np.linalg.cholesky(metric).T)
        a_l = self.torque_matrix @ self._l_inverse
        self._g_transpose = np.vstack([a_l, -a_l, self._l_inverse]).T
        self._e_matrix = np.vstack([self._g_transpose, np.zeros(6 + k)])   # last row: h, set per command
        self._e = np.zeros(k + 1)
        self._e[-1] = 1.0
        self._last = None                              # (command, outputs) of the last step

    def reset(self):
        """Nothing to reset: the selection is static."""

    def _unsaturated(self, torque_command):
        """The forces of the selection rule before thrust limits, shape (K,)."""
        size = math.sqrt(float(torque_command @ torque_command))
        k = self.torque_matrix.shape[1]
        if size == 0:
            return np.zeros(k)
        t = torque_command / size                      # scale-free: the solution is linear in the size
        e_matrix = self._e_matrix
        e_matrix[-1, :3], e_matrix[-1, 3:6] = t, -t    # h = [t; -t; 0]
        u, _ = nnls(e_matrix, self._e, maxiter=50 * e_matrix.shape[1])
        r = e_matrix @ u - self._e
        if not abs(r[-1]) > 1e-12:                     # cannot happen once the torques span R^3
            raise ValueError(f"no non-negative thrusts give the torque {torque_command.tolist()}")
        forces = self._l_inverse @ (-r[:k] / r[-1])
        # round-off: -1e-16 or 1e-17 for a thruster that is off is off
        forces[forces <= 1e-13 * np.max(forces)] = 0.0
        return forces * size

    def _select(self, t):
        """`select` without the checks of `t` (finite, shape (3,))."""
        forces = self._unsaturated(t)
        over = forces > self.thrust
        saturated = bool(np.any(over))
        if saturated:
            if self.saturation == "clip":
                forces = np.minimum(forces, self.thrust)
            else:
                forces = np.minimum(forces * np.min(self.thrust[over] / forces[over]), self.thrust)
        torque = self.torque_matrix @ forces
        return SelectionResult(forces, torque, self.force_matrix @ forces, torque - t, saturated)

    @classmethod
    def from_satellite(cls, satellite, **options):
        """The selection of a `statespace.GeneralSatellite`'s thrusters, torques about its centre of mass.

        Each thruster acts at `Thruster.point` along its direction with its
        rated thrust, named as the plant's input; `options` as for the
        constructor (``force_weight``, ``saturation``, ...).
        """
        thrusters = satellite.thrusters
        return cls([t.point(satellite) for t in thrusters], [t.direction for t in thrusters],
                   [t.thrust for t in thrusters], names=[t.name for t in thrusters],
                   centre=satellite.centre_of_mass, **options)

    def select(self, torque_command):
        """The thrusters' forces for `torque_command` (body axes, torque unit), shape (3,).

        Returns
        -------
        SelectionResult
        """
        return self._select(_finite("torque_command", torque_command, "(3,)", 1, 3))

    def step(self, dt, inputs):
        """One step: {<name>_force_command..., side_force_x/_y/_z, torque_error_x/_y/_z}."""
        t = np.array([inputs[n] for n in self.input_names], float)
        if not np.all(np.isfinite(t)):
            raise ValueError(f"{self.input_names} must be finite, got {t.tolist()}")
        if self._last is not None and np.array_equal(t, self._last[0]):
            return dict(self._last[1])                 # the same command as the last step
        result = self._select(t)
        out = dict(zip(self.output_names, result.forces.tolist()))
        out.update(zip(self.side_force_names, result.force.tolist()))
        out.update(zip(self.torque_error_names, result.torque_error.tolist()))
        self._last = (t, out)
        return dict(out)

    def as_nlsys(self, name="thruster_selection"):
        """A static `control.nlsys` with the same inputs and outputs as ``step``."""
        outputs = self.output_names + self.side_force_names + self.torque_error_names

        def output(t, x, u, params):
            r = self.select(np.asarray(u, float))
            return np.concatenate([r.forces, r.force, r.torque_error])

        return control.nlsys(None, output, inputs=self.input_names, outputs=outputs, name=name)


def select_thrusters(torque_command, points, directions, thrust, centre=(0.0, 0.0, 0.0), force_weight=1.0,
                     saturation="clip"):
    """Forces of K one-sided thrusters giving `torque_command`; see `ThrusterSelection`.

    Parameters
    ----------
    torque_command : array_like, shape (3,)
        Body-axis torque (torque unit).
    points, directions : array_like, shape (K, 3)
        Thruster points (length) and force directions, body axes.
    thrust : float or array_like, shape (K,)
        Maximum force of each thruster, > 0.
    centre : array_like, shape (3,)
        Point the torques are about.
    force_weight : float
        Weight of the net force in the cost, >= 0.
    saturation : {"clip", "scale"}
        How thrust limits are applied.

    Returns
    -------
    SelectionResult
        forces (K,), torque (3,), force (3,), torque_error (3,), saturated.

    Examples
    --------
    Six single thrusters, one per signed axis: a torque about z comes with
    a net force along y.

    >>> points = [[0, 0.5, 0], [0, 0.5, 0], [0, 0, 0.5], [0, 0, 0.5], [0.5, 0, 0], [0.5, 0, 0]]
    >>> directions = [[0, 0, 1], [0, 0, -1], [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]]
    >>> r = select_thrusters([0, 0, 0.2], points, directions, 1.0)
    >>> np.round(r.forces, 12).tolist(), np.round(r.force, 12).tolist()
    ([0.0, 0.0, 0.0, 0.0, 0.4, 0.0], [0.0, 0.4, 0.0])
    """
    return ThrusterSelection(points, directions, thrust, centre=centre, force_weight=force_weight,
                             saturation=saturation).select(torque_command)


class _OneSidedTrigger(SchmittTrigger):
    """A `SchmittTrigger` that never fires negative: -1 becomes 0 (a one-sided thruster)."""

    def update(self, value):
        if super().update(value) < 0:
            self.state = 0.0
        return self.state


class OneSidedPWPFModulator(PWPFModulator):
    """A `controllers.thrusters.PWPFModulator` whose trigger fires 0 or +1 only.

    For one thruster of a selection, command in [0, 1].  The two-sided
    modulator can fire -1 for a positive command when the filter overshoots
    below -on_threshold in one step (a step not small against
    `time_constant_s`); a one-sided thruster cannot, so here that firing is
    0 and the filter is fed back with what the thruster does.  For a constant
    command the duty cycle is `controllers.thrusters.pwpf_duty_cycle`.

    Parameters
    ----------
    gain, time_constant_s, on_threshold, hysteresis, input, output
        See `controllers.thrusters.PWPFModulator`.
    """

    def __init__(self, gain, time_constant_s, on_threshold, hysteresis, input="command", output="firing"):
        super().__init__(gain, time_constant_s, on_threshold, hysteresis, input, output)
        self.trigger = _OneSidedTrigger(on_threshold, hysteresis, input, output)


def thruster_chain(selection, gain, time_constant_s, on_threshold, hysteresis, min_on_time_s=0.0,
                   rise_time_constant_s=None, sample_time_s=None):
    """The blocks from a torque command to the thrusters' forces, for `ClosedLoop`.

    ``[selection]`` then, for each thruster ``name`` of `selection`:
    ``TorqueCommand(thrust)`` (``name_force_command`` -> ``name_command`` in
    [0, 1]), ``OneSidedPWPFModulator`` (-> ``name_firing`` in {0, 1}) and
    ``OnOffThruster(thrust)`` (-> ``name``, the force along the thruster's
    direction, the plant's input), with the modulator and thruster
    parameters shared by all thrusters.

    Parameters
    ----------
    selection : ThrusterSelection
        With the default suffix ``_force_command``.
    gain, time_constant_s, on_threshold, hysteresis : float
        Of each modulator; see `controllers.thrusters.PWPFModulator`.
    min_on_time_s, rise_time_constant_s, sample_time_s : float
        Of each thruster; see `controllers.thrusters.OnOffThruster`.

    Returns
    -------
    list
        1 + 3 K blocks, in stepping order.

    Examples
    --------
    >>> points = [[0, 0.5, 0], [0, 0.5, 0], [0, 0, 0.5], [0, 0, 0.5], [0.5, 0, 0], [0.5, 0, 0]]
    >>> directions = [[0, 0, 1], [0, 0, -1], [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]]
    >>> blocks = thruster_chain(ThrusterSelection(points, directions, 1.0), 4.5, 0.15, 0.45, 0.36)
    >>> len(blocks), [b.output for b in blocks[1:4]]
    (19, ['thruster_1_command', 'thruster_1_firing', 'thruster_1'])
    """
    if not isinstance(selection, ThrusterSelection):
        raise ValueError(f"selection must be a ThrusterSelection, got {selection!r}")
    blocks = [selection]
    for name, command, thrust in zip(selection.names, selection.output_names, selection.thrust):
        if command == name:
            raise ValueError("selection must output force commands (a nonempty suffix), not the thrusters' "
                             "forces themselves")
        blocks.append(TorqueCommand(float(thrust), input=command, output=f"{name}_command"))
        blocks.append(OneSidedPWPFModulator(gain, time_constant_s, on_threshold, hysteresis,
                                            input=f"{name}_command", output=f"{name}_firing"))
        blocks.append(OnOffThruster(float(thrust), min_on_time_s, rise_time_constant_s,
                                    sample_time_s=sample_time_s, input=f"{name}_firing", output=name))
    return blocks
