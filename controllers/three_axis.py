"""Three-axis attitude controllers for any rigid body with booms, continuous and discrete.

The rigid body J theta'' = u (J the 3x3 inertia about the centre of mass,
theta the small rotation vector, u the body-axis torque) closed by the PD law

    u = Kp e + Kd e',    e = theta_ref - theta,

with the gain matrices

    Kp = J W^2,    Kd = J 2 Z W,    W = diag(w_x, w_y, w_z),  Z = diag(zeta_x, ...)

("full" gains) gives, for a constant reference, J (e'' + 2 Z W e' + W^2 e) = 0:
J cancels, and the loops are three decoupled s^2 + 2 zeta_i w_i s + w_i^2 for
any full inertia (the gains are the single-axis ones of
`controllers.attitude.pd_gains` with the matrix J in front).  "per_axis"
gains use only the diagonal of J, Kp = diag(J_ii w_i^2) (the single-axis
design applied axis by axis), which is exact only for a diagonal J (body axes
along the principal axes).  A PID adds Ki = J W^3 / integral_ratio.

The derivative is either a filtered derivative of the attitude error,
s / (1 + s / w_d) with w_d = derivative_filter w_i (as in
`controllers.attitude.pd_controller`), or, with ``rate_feedback=True``, the
measured body rate (Kd e' replaced by -Kd omega, the law is then static
apart from the integral and the filters).  The structural filter F(s) of
`controllers.attitude.structural_filter` (roll-off, notches) is in series on
each torque channel.  `gain_matrix_controller` takes any 3x3 gain matrices.

Signals: inputs ``attitude_error_x/_y/_z`` (rad, the error e = commanded -
measured, see `attitude_error`), with rate feedback also ``rate_x/_y/_z``
(rad/s, the plant's rate outputs); outputs ``torque_command_x/_y/_z``
(body axes, torque unit).  The sign is the one of
`controllers.attitude.LinearController`: the command is K (reference -
measurement), the torque that drives the measurement towards the reference.
"""

__all__ = ["AXES", "axis_names", "attitude_error", "three_axis_gains", "gain_matrix_controller",
           "three_axis_pd", "three_axis_pid", "discrete_three_axis", "ThreeAxisController"]

import numbers

import control
import numpy as np
from scipy.spatial.transform import Rotation

from statespace.validation import positive_number

from .attitude import pd_gains, structural_filter

#: the body axes, in the order of every vector and signal triple
AXES = ("x", "y", "z")


def axis_names(prefix):
    """The three signal names ``prefix_x``, ``prefix_y``, ``prefix_z``.

    Examples
    --------
    >>> axis_names("torque_command")
    ['torque_command_x', 'torque_command_y', 'torque_command_z']
    """
    return [f"{prefix}_{axis}" for axis in AXES]


# ---------------------------------------------------------------------------
# validation of arrays
# ---------------------------------------------------------------------------

def _finite_array(name, value, shape):
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of finite numbers of shape {shape}, got {value!r}") from None
    if array.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite, got {array.tolist()} (NaN or inf)")
    return array


def _axis_values(name, value, unit=""):
    """A positive scalar or a (3,) array of positive numbers, as a (3,) array."""
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return np.full(3, positive_number(name, value, unit=unit))
    array = _finite_array(name, value, (3,))
    for axis, v in zip(AXES, array):
        positive_number(f"{name}[{axis}]", float(v), unit=unit)
    return array


def _inertia_matrix(inertia):
    """A symmetric positive-definite (3, 3) inertia from a (3, 3) matrix or (3,) principal moments."""
    array = np.array(inertia, dtype=float) if not isinstance(inertia, numbers.Real) else None
    if array is not None and array.shape == (3,):
        j = np.diag(_axis_values("inertia", array))
    else:
        j = _finite_array("inertia", inertia, (3, 3))
        scale = np.max(np.abs(j))
        if not np.allclose(j, j.T, rtol=0, atol=1e-12 * scale):
            raise ValueError(f"inertia must be symmetric, got {j.tolist()}")
        j = (j + j.T) / 2
    eigenvalues = np.linalg.eigvalsh(j)
    if not eigenvalues[0] > 0:
        raise ValueError(f"inertia must be positive definite (principal moments > 0), got principal "
                         f"moments {eigenvalues.tolist()}")
    return j


# ---------------------------------------------------------------------------
# attitude error
# ---------------------------------------------------------------------------

def _rotation(name, value):
    if isinstance(value, Rotation):
        return value
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a rotation vector of shape (3,) or (N, 3) (rad) or a "
                         f"scipy Rotation, got {value!r}") from None
    if array.shape[-1:] != (3,) or array.ndim > 2:
        raise ValueError(f"{name} must be a rotation vector of shape (3,) or (N, 3) (rad), got shape "
                         f"{array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite, got {array.tolist()} (NaN or inf)")
    return Rotation.from_rotvec(array)


def attitude_error(commanded, measured, frame="body"):
    """The rotation vector from the measured to the commanded attitude (rad).

    An attitude is the rotation R(phi) = exp(phi^) that takes the reference
    (inertial) axes to the body axes: a vector of body coordinates v_b has
    reference coordinates R v_b (scipy's ``Rotation.apply``).  The error is
    the rotation left to do:

    * ``frame="body"`` (default): e with R_cmd = R_meas R(e), i.e.
      e = rotvec(R_meas^-1 R_cmd), components in the measured body axes --
      the one to compare with body-axis torques;
    * ``frame="reference"``: e with R_cmd = R(e) R_meas, i.e.
      e = rotvec(R_cmd R_meas^-1), components in the reference axes
      (= R_meas applied to the body-frame error).

    Both are the proper (finite-angle) error, angle in [0, pi].  For small
    rotations they equal the small-angle difference ``commanded - measured``
    to first order; the second-order term is +1/2 c x m (body) or
    -1/2 c x m (reference), by the Baker-Campbell-Hausdorff formula.

    Parameters
    ----------
    commanded, measured : array_like, shape (3,) or (N, 3), or scipy.spatial.transform.Rotation
        Rotation vectors (rad) or rotations (a quaternion attitude enters as
        ``Rotation.from_quat(q)``).
    frame : {"body", "reference"}
        Axes of the components of the error.

    Returns
    -------
    ndarray, shape (3,) or (N, 3)
        The error rotation vector (rad).

    Raises
    ------
    ValueError
        For a bad shape, NaN or infinite component, or an unknown `frame`.

    Examples
    --------
    >>> import numpy as np
    >>> np.round(attitude_error([0, 0, np.pi / 2], [0, 0, 0]), 12).tolist()
    [0.0, 0.0, 1.570796326795]
    >>> e = attitude_error([0, 0, np.pi / 2], [np.pi / 2, 0, 0])   # 120 deg about (-1, 1, 1)
    >>> np.round(e / (2 * np.pi / 3 / np.sqrt(3)), 12).tolist()
    [-1.0, 1.0, 1.0]
    """
    r_cmd = _rotation("commanded", commanded)
    r_meas = _rotation("measured", measured)
    if frame == "body":
        error = r_meas.inv() * r_cmd
    elif frame == "reference":
        error = r_cmd * r_meas.inv()
    else:
        raise ValueError(f"frame must be 'body' or 'reference', got {frame!r}")
    return error.as_rotvec()


# ---------------------------------------------------------------------------
# continuous controllers
# ---------------------------------------------------------------------------

def three_axis_gains(inertia, bandwidth_rad_s, damping=0.7, integral_ratio=None, gains="full"):
    """Gain matrices Kp, Kd (and Ki) of the three-axis PD / PID for the rigid inertia.

    Parameters
    ----------
    inertia : array_like, shape (3, 3) or (3,)
        Inertia about the centre of mass in body axes (mass length^2),
        symmetric positive definite; (3,) = principal moments (diagonal).
    bandwidth_rad_s : float or array_like, shape (3,)
        Closed-loop natural frequency w of each axis (rad/s), > 0.
    damping : float or array_like, shape (3,)
        Closed-loop damping ratio zeta of each axis, > 0.
    integral_ratio : float, optional
        With it, Ki = J W^3 / integral_ratio (a PID), > 0.
    gains : {"full", "per_axis"}
        "full": Kp = J W^2, Kd = 2 J Z W (decoupled loops for any J);
        "per_axis": the same with J replaced by diag(J) (the single-axis
        design `controllers.attitude.pd_gains` of each axis).

    Returns
    -------
    kp : ndarray, shape (3, 3)
        torque / rad.
    kd : ndarray, shape (3, 3)
        torque / (rad/s).
    ki : ndarray, shape (3, 3)
        torque / (rad s); only when `integral_ratio` is given.

    Examples
    --------
    >>> kp, kd = three_axis_gains([100.0, 200.0, 300.0], 0.1, 0.5)
    >>> np.diag(kp).round(12).tolist(), np.diag(kd).round(12).tolist()
    ([1.0, 2.0, 3.0], [10.0, 20.0, 30.0])
    """
    j = _inertia_matrix(inertia)
    w = _axis_values("bandwidth_rad_s", bandwidth_rad_s, "rad/s")
    z = _axis_values("damping", damping)
    if gains == "full":
        kp, kd = j @ np.diag(w**2), j @ np.diag(2 * z * w)
    elif gains == "per_axis":
        kp_kd = np.array([pd_gains(j[i, i], w[i], z[i]) for i in range(3)])
        kp, kd = np.diag(kp_kd[:, 0]), np.diag(kp_kd[:, 1])
    else:
        raise ValueError(f"gains must be 'full' or 'per_axis', got {gains!r}")
    if integral_ratio is None:
        return kp, kd
    ratio = positive_number("integral_ratio", integral_ratio)
    j_used = j if gains == "full" else np.diag(np.diag(j))
    return kp, kd, j_used @ np.diag(w**3) / ratio


def gain_matrix_controller(kp, kd, ki=None, derivative_filter_rad_s=None, rate_feedback=False,
                           rolloff_rad_s=None, rolloff_damping=0.7, notches=(), notch_width=0.5,
                           notch_depth=0.01, name="controller"):
    """Continuous three-axis controller with full gain matrices, as a `control.StateSpace`.

    u = F(s) [Kp e + Ki e / s + Kd D(s) e]   (filtered derivative), or
    u = F(s) [Kp e + Ki e / s - Kd omega]    (``rate_feedback=True``),

    with D(s) = diag(s / (1 + s / w_d,i)) and F(s) the scalar structural
    filter of `controllers.attitude.structural_filter` on each channel.

    Parameters
    ----------
    kp, kd : array_like, shape (3, 3)
        Proportional (torque/rad) and derivative (torque/(rad/s)) gains.
    ki : array_like, shape (3, 3), optional
        Integral gain (torque/(rad s)); none if omitted.
    derivative_filter_rad_s : float or array_like, shape (3,)
        w_d of each axis' derivative filter (rad/s); required unless
        `rate_feedback`.
    rate_feedback : bool
        Take the derivative from the measured rate (inputs ``rate_x/_y/_z``).
    rolloff_rad_s, rolloff_damping, notches, notch_width, notch_depth
        The structural filter; see `controllers.attitude.structural_filter`.
    name : str
        System name.

    Returns
    -------
    control.StateSpace
        Inputs ``attitude_error_x/_y/_z`` (rad) [and ``rate_x/_y/_z`` (rad/s)],
        outputs ``torque_command_x/_y/_z``.

    Examples
    --------
    >>> k = gain_matrix_controller(np.eye(3), 2 * np.eye(3), rate_feedback=True)
    >>> k.input_labels
    ['attitude_error_x', 'attitude_error_y', 'attitude_error_z', 'rate_x', 'rate_y', 'rate_z']
    >>> k.nstates
    0
    """
    kp = _finite_array("kp", kp, (3, 3))
    kd = _finite_array("kd", kd, (3, 3))
    ki = None if ki is None else _finite_array("ki", ki, (3, 3))
    eye, zero = np.eye(3), np.zeros((3, 3))
    # the law v = L(s) [e; omega]: states, in order, integral (3) then derivative filter (3)
    a_blocks, b_rows, c_cols = [], [], []
    if ki is not None:                       # x_i' = e, v += Ki x_i
        a_blocks.append(zero)
        b_rows.append(eye)
        c_cols.append(ki)
    d_law = kp.copy()
    if rate_feedback:
        d_rate = -kd
    else:
        if derivative_filter_rad_s is None:
            raise ValueError("derivative_filter_rad_s is required without rate_feedback (a derivative "
                             "of the attitude error must be filtered)")
        wd = _axis_values("derivative_filter_rad_s", derivative_filter_rad_s, "rad/s")
        # s / (1 + s / w_d) = w_d - w_d^2 / (s + w_d): x_d' = -w_d x_d + e, d = w_d e - w_d^2 x_d
        a_blocks.append(-np.diag(wd))
        b_rows.append(eye)
        c_cols.append(-kd @ np.diag(wd**2))
        d_law = d_law + kd @ np.diag(wd)
    n = 3 * len(a_blocks)
    a = np.zeros((n, n))
    for i, block in enumerate(a_blocks):
        a[3 * i:3 * i + 3, 3 * i:3 * i + 3] = block
    b = np.vstack(b_rows) if b_rows else np.zeros((0, 3))
    c = np.hstack(c_cols) if c_cols else np.zeros((3, 0))
    inputs = axis_names("attitude_error")
    if rate_feedback:
        inputs += axis_names("rate")
        b = np.hstack([b, np.zeros((n, 3))])
        d_law = np.hstack([d_law, d_rate])
    law = control.ss(a, b, c, d_law)
    f = structural_filter(rolloff_rad_s, rolloff_damping, notches, notch_width, notch_depth)
    if np.asarray(f.num[0][0]).size > 1 or np.asarray(f.den[0][0]).size > 1:
        single = control.ss(f)
        law = control.append(single, single, single) * law
    return control.ss(law.A, law.B, law.C, law.D, 0, inputs=inputs, outputs=axis_names("torque_command"),
                      name=name)


def three_axis_pd(inertia, bandwidth_rad_s, damping=0.7, derivative_filter=10.0, rolloff_rad_s=None,
                  rolloff_damping=0.7, notches=(), notch_width=0.5, notch_depth=0.01, gains="full",
                  rate_feedback=False, name="controller"):
    """Continuous three-axis PD designed on the rigid inertia; see `three_axis_gains`.

    K(s) = (Kp + Kd D(s)) F(s), D(s) = diag(s / (1 + s / w_d,i)),
    w_d,i = derivative_filter w_i: with a diagonal inertia and ``gains`` either
    way, each axis is `controllers.attitude.pd_controller` of that axis.

    Parameters
    ----------
    inertia : array_like, shape (3, 3) or (3,)
        Rigid inertia about the centre of mass, body axes (mass length^2).
    bandwidth_rad_s : float or array_like, shape (3,)
        Closed-loop natural frequency per axis (rad/s).
    damping : float or array_like, shape (3,)
        Closed-loop damping ratio per axis.
    derivative_filter : float
        w_d / w (dimensionless), > 0; unused with `rate_feedback`.
    rolloff_rad_s, rolloff_damping, notches, notch_width, notch_depth
        The structural filter; see `controllers.attitude.structural_filter`.
    gains : {"full", "per_axis"}
        Gain matrices J W^2 ... or diag(J) W^2 ...; see `three_axis_gains`.
    rate_feedback : bool
        Derivative from the measured rate (inputs ``rate_x/_y/_z``).
    name : str
        System name.

    Returns
    -------
    control.StateSpace
        Inputs ``attitude_error_x/_y/_z`` [``rate_x/_y/_z``], outputs
        ``torque_command_x/_y/_z``; see `gain_matrix_controller`.

    Examples
    --------
    >>> k = three_axis_pd(np.diag([100.0, 200.0, 300.0]), 0.1)
    >>> k.output_labels, k.nstates
    (['torque_command_x', 'torque_command_y', 'torque_command_z'], 3)
    """
    kp, kd = three_axis_gains(inertia, bandwidth_rad_s, damping, gains=gains)
    w = _axis_values("bandwidth_rad_s", bandwidth_rad_s, "rad/s")
    wd = positive_number("derivative_filter", derivative_filter) * w
    return gain_matrix_controller(kp, kd, None, wd, rate_feedback, rolloff_rad_s, rolloff_damping, notches,
                                  notch_width, notch_depth, name)


def three_axis_pid(inertia, bandwidth_rad_s, damping=0.7, integral_ratio=10.0, derivative_filter=10.0,
                   rolloff_rad_s=None, rolloff_damping=0.7, notches=(), notch_width=0.5, notch_depth=0.01,
                   gains="full", rate_feedback=False, name="controller"):
    """Continuous three-axis PID: (Kp + Ki/s + Kd D(s)) F(s), Ki = J W^3 / integral_ratio.

    With a diagonal inertia each axis is `controllers.attitude.pid_controller`
    of that axis (with the same roll-off damping).

    Parameters
    ----------
    inertia, bandwidth_rad_s, damping, derivative_filter, gains, rate_feedback, name
        See `three_axis_pd`.
    integral_ratio : float
        > 0; Ki = J W^3 / integral_ratio (slow integral action for >> 1).
    rolloff_rad_s, rolloff_damping, notches, notch_width, notch_depth
        The structural filter; see `controllers.attitude.structural_filter`.

    Returns
    -------
    control.StateSpace
        As `three_axis_pd`, with three more (integral) states.

    Examples
    --------
    >>> three_axis_pid([100.0, 200.0, 300.0], 0.1).nstates
    6
    """
    kp, kd, ki = three_axis_gains(inertia, bandwidth_rad_s, damping, integral_ratio, gains)
    w = _axis_values("bandwidth_rad_s", bandwidth_rad_s, "rad/s")
    wd = positive_number("derivative_filter", derivative_filter) * w
    return gain_matrix_controller(kp, kd, ki, wd, rate_feedback, rolloff_rad_s, rolloff_damping, notches,
                                  notch_width, notch_depth, name)


# ---------------------------------------------------------------------------
# discrete controller and the fixed-step block
# ---------------------------------------------------------------------------

def discrete_three_axis(continuous, dt, delay=False, name=None):
    """The Tustin discretization of a continuous three-axis controller, as a `control.StateSpace`.

    The multi-input form of `controllers.attitude.discrete_controller` (which
    is single-input, single-output): the same Tustin map (element by element
    the same transfer functions) and the same optional one-sample delay, on
    each output.

    Parameters
    ----------
    continuous : control.StateSpace
        From `three_axis_pd`, `three_axis_pid` or `gain_matrix_controller`.
    dt : float
        Sample time (s), > 0.
    delay : bool
        One sample of computational delay (the command computed from sample
        k is applied at k + 1): three more states.
    name : str, optional
        Default ``continuous.name + "_discrete"``.

    Returns
    -------
    control.StateSpace
        Discrete (``dt`` set), the signal names of `continuous`.

    Examples
    --------
    >>> k = discrete_three_axis(three_axis_pd([1.0, 2.0, 3.0], 0.1), 0.5, delay=True)
    >>> k.dt, k.nstates
    (0.5, 6)
    """
    dt = positive_number("dt", dt, unit="s")
    if not isinstance(continuous, control.StateSpace) or not control.isctime(continuous):
        raise ValueError(f"continuous must be a continuous-time control.StateSpace, got {continuous!r}")
    outputs = continuous.output_labels
    if continuous.noutputs != 3:
        raise ValueError(f"continuous must have the three outputs {axis_names('torque_command')}, got "
                         f"{outputs}")
    system = control.c2d(continuous, dt, method="tustin")
    if delay:
        z_inverse = control.ss(np.zeros((3, 3)), np.eye(3), np.eye(3), np.zeros((3, 3)), dt)
        system = z_inverse * system
    return control.ss(system.A, system.B, system.C, system.D, dt, inputs=continuous.input_labels,
                      outputs=outputs, name=name or f"{continuous.name}_discrete")


class ThreeAxisController:
    """A discrete three-axis controller with ``step(dt, inputs)`` for fixed-step loops.

    Each step reads the measured attitude (and rate), forms the error
    e = `attitude_error` (reference(t_k), measured) (or the small-angle
    difference), and returns the command u_k = C x_k + D e_k, then
    x_{k+1} = A x_k + B e_k.  The multi-input counterpart of
    `controllers.attitude.LinearController`, with the same sign: the output
    is K (reference - measurement).

    Parameters
    ----------
    system : control.StateSpace
        Discrete (`discrete_three_axis`), inputs ``attitude_error_x/_y/_z``
        [``rate_x/_y/_z``], three outputs.
    reference : callable, optional
        t (s) -> commanded rotation vector, shape (3,) (rad); default 0.
    measurement : str
        Prefix of the measured attitude signals (``attitude`` reads
        ``attitude_x/_y/_z``).
    rate : str
        Prefix of the measured rate signals (read with rate feedback only).
    output : str
        Prefix of the written signals (``torque_command`` writes
        ``torque_command_x/_y/_z``; ``torque`` would drive the plant's torque
        inputs directly, an ideal torque actuator).
    error : {"rotation", "difference"}
        The proper error rotation vector of `attitude_error` (body axes) or
        the small-angle difference reference - measured.

    Examples
    --------
    >>> block = ThreeAxisController(discrete_three_axis(three_axis_pd([1.0, 1.0, 1.0], 0.1), 0.5))
    >>> out = block.step(0.5, {"attitude_x": 0.0, "attitude_y": 0.0, "attitude_z": 0.01})
    >>> sorted(out), out["torque_command_z"] < 0
    (['torque_command_x', 'torque_command_y', 'torque_command_z'], True)
    """

    def __init__(self, system, reference=None, measurement="attitude", rate="rate", output="torque_command",
                 error="rotation"):
        if not isinstance(system, control.StateSpace) or not control.isdtime(system, strict=True):
            raise ValueError("system must be a discrete-time control.StateSpace (use discrete_three_axis)")
        labels = list(system.input_labels)
        if labels[:3] != axis_names("attitude_error") or labels[3:] not in ([], axis_names("rate")) \
                or system.noutputs != 3:
            raise ValueError(f"system must have inputs {axis_names('attitude_error')} [+ {axis_names('rate')}] "
                             f"and three outputs, got inputs {labels}, {system.noutputs} outputs")
        if error not in ("rotation", "difference"):
            raise ValueError(f"error must be 'rotation' or 'difference', got {error!r}")
        if reference is not None and not callable(reference):
            raise ValueError(f"reference must be a callable t -> rotation vector, got {reference!r}")
        self.system = system
        self.reference = reference
        self.error = error
        self.measurement_names = axis_names(measurement)
        self.rate_names = axis_names(rate) if len(labels) == 6 else []
        self.output_names = axis_names(output)
        self.a = np.asarray(system.A, float)
        self.b = np.asarray(system.B, float)
        self.c = np.asarray(system.C, float)
        self.d = np.asarray(system.D, float)
        self.reset()

    def reset(self):
        self.state = np.zeros(self.a.shape[0])
        self.steps = 0

    def step(self, dt, inputs):
        """Advance one sample: returns {output_x/_y/_z: K (reference - measurement)}."""
        if abs(dt - self.system.dt) > 1e-12 * self.system.dt:
            raise ValueError(f"dt = {dt} differs from the controller's sample time {self.system.dt}")
        measured = np.array([inputs[n] for n in self.measurement_names], float)
        if self.reference is None:
            e = -measured                     # = the rotation error to zero, for |measured| <= pi
        else:
            # t_k = k dt, not a running sum of dt (see LinearController)
            commanded = np.asarray(self.reference(self.steps * self.system.dt), float)
            e = attitude_error(commanded, measured) if self.error == "rotation" else commanded - measured
        if self.rate_names:
            e = np.concatenate([e, [inputs[n] for n in self.rate_names]])
        if not np.all(np.isfinite(e)):
            names = self.measurement_names + self.rate_names
            bad = [n for n, v in zip(names, np.concatenate([measured, e[3:]])) if not np.isfinite(v)]
            raise ValueError(f"ThreeAxisController: input {bad[0] if bad else 'reference'} is not finite "
                             f"at step {self.steps}: a command from it would be meaningless")
        u = self.c @ self.state + self.d @ e
        self.state = self.a @ self.state + self.b @ e
        self.steps += 1
        return dict(zip(self.output_names, u.tolist()))
