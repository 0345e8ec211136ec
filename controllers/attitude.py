"""Attitude controllers designed for the rigid inertia, continuous and discrete.

A PD law on attitude, u = -(Kp theta + Kd theta'), closed around a rigid
body of inertia J gives J s^2 + Kd s + Kp: a closed loop of natural
frequency w_c and damping ratio zeta_c when

    Kp = J w_c^2,    Kd = 2 zeta_c J w_c;

a PID adds Ki = J w_c^3 / `integral_ratio` (slow integral action).  The
derivative is taken from the measured rate when one is given (the law is
then static), else from a filtered derivative of attitude.  Optional
structural filters in series: a second-order roll-off and notches at chosen
flexible modes.  A discrete version is the Tustin map of the continuous one
at the sample time, optionally with one sample of computational delay.
"""

__all__ = ["pd_gains", "pid_gains", "pd_controller", "pid_controller", "structural_filter",
           "discrete_controller", "LinearController"]


import control
import numpy as np

from statespace.validation import positive_number


_positive = positive_number


def pd_gains(inertia, bandwidth_rad_s, damping=0.7):
    """Kp (torque/rad), Kd (torque/(rad/s)) for a rigid inertia J (mass length^2)."""
    j = _positive("inertia", inertia)
    w = _positive("bandwidth_rad_s", bandwidth_rad_s)
    z = _positive("damping", damping)
    return j * w**2, 2 * z * j * w


def pid_gains(inertia, bandwidth_rad_s, damping=0.7, integral_ratio=10.0):
    """Kp, Ki, Kd: the PD gains plus Ki = J w_c^3 / integral_ratio."""
    kp, kd = pd_gains(inertia, bandwidth_rad_s, damping)
    ratio = _positive("integral_ratio", integral_ratio)
    return kp, inertia * bandwidth_rad_s**3 / ratio, kd


def structural_filter(rolloff_rad_s=None, rolloff_damping=0.7, notches=(), notch_width=0.5,
                      notch_depth=0.01):
    """Series structural filter F(s): a second-order low-pass and notches.

    Parameters
    ----------
    rolloff_rad_s : float, optional
        w_r of w_r^2 / (s^2 + 2 zeta_r w_r s + w_r^2).
    notches : sequence of float
        Notch centre frequencies (rad/s), e.g. a flexible mode's.
    notch_width : float
        Damping of the notch poles (width).
    notch_depth : float
        Ratio of zero to pole damping (depth at the centre), in (0, 1).

    Returns
    -------
    control.TransferFunction (1 if no filter)
    """
    s = control.tf("s")
    f = control.tf(1, 1)
    if rolloff_rad_s is not None:
        wr = _positive("rolloff_rad_s", rolloff_rad_s)
        zr = _positive("rolloff_damping", rolloff_damping)
        f = f * wr**2 / (s**2 + 2 * zr * wr * s + wr**2)
    for wn in notches:
        wn = _positive("notch frequency", wn)
        width = _positive("notch_width", notch_width)
        depth = _positive("notch_depth", notch_depth)
        if depth >= 1:
            raise ValueError(f"notch_depth must be in (0, 1), got {depth}")
        f = f * (s**2 + 2 * depth * width * wn * s + wn**2) / (s**2 + 2 * width * wn * s + wn**2)
    return f


def pd_controller(inertia, bandwidth_rad_s, damping=0.7, derivative_filter=10.0, rolloff_rad_s=None,
                  rolloff_damping=0.7, notches=(), name="controller"):
    """Continuous PD on measured attitude, K(s) = (Kp + Kd s/(1 + s/w_d)) F(s).

    w_d = derivative_filter * w_c.  Input ``attitude`` (rad), output ``torque``;
    the loop closes as torque = -K attitude.  Returns a `control.TransferFunction`.
    """
    kp, kd = pd_gains(inertia, bandwidth_rad_s, damping)
    wd = _positive("derivative_filter", derivative_filter) * bandwidth_rad_s
    s = control.tf("s")
    k = (kp + kd * s / (1 + s / wd)) * structural_filter(rolloff_rad_s, rolloff_damping, notches)
    return control.tf(k, inputs=["attitude"], outputs=["torque"], name=name)


def pid_controller(inertia, bandwidth_rad_s, damping=0.7, integral_ratio=10.0, derivative_filter=10.0,
                   rolloff_rad_s=None, notches=(), name="controller"):
    """Continuous PID on attitude: (Kp + Ki/s + Kd s/(1 + s/w_d)) F(s); see `pd_controller`."""
    kp, ki, kd = pid_gains(inertia, bandwidth_rad_s, damping, integral_ratio)
    wd = _positive("derivative_filter", derivative_filter) * bandwidth_rad_s
    s = control.tf("s")
    k = (kp + ki / s + kd * s / (1 + s / wd)) * structural_filter(rolloff_rad_s, 0.7, notches)
    return control.tf(k, inputs=["attitude"], outputs=["torque"], name=name)


def discrete_controller(continuous, dt, delay=False, name=None):
    """The Tustin discretization of a continuous controller, as a `control.StateSpace`.

    Parameters
    ----------
    continuous : control.LTI
        SISO, input ``attitude``, output ``torque``.
    dt : float
        Sample time (s).
    delay : bool
        Add one sample of computational delay (the command computed from
        sample k is applied at k + 1).
    """
    dt = _positive("dt", dt)
    system = control.ss(control.c2d(control.ss(continuous), dt, method="tustin"))
    if delay:
        z_inverse = control.ss([[0.0]], [[1.0]], [[1.0]], [[0.0]], dt)
        system = z_inverse * system
    return control.ss(system.A, system.B, system.C, system.D, dt, inputs=["attitude"], outputs=["torque"],
                      name=name or f"{continuous.name}_discrete")


class LinearController:
    """A discrete SISO state-space controller with ``step(dt, inputs)`` for fixed-step loops.

    Parameters
    ----------
    system : control.StateSpace
        Discrete (``system.dt`` set), one input, one output.
    measurement : str, optional
        The signal it reads (default: the system's input name).
    reference : callable, optional
        r(t), subtracted from the measurement (a slew command), t in s.
    output : str, optional
        The signal it writes (default: the system's output name); the value
        is -K (measurement - reference): negative feedback.
    """

    def __init__(self, system, measurement=None, reference=None, output=None):
        if not control.isdtime(system, strict=True):
            raise ValueError("system must be discrete-time (use discrete_controller)")
        if system.ninputs != 1 or system.noutputs != 1:
            raise ValueError(f"controller must be SISO, got {system.noutputs}x{system.ninputs}")
        self.system = system
        self.input_name = measurement or system.input_labels[0]
        self.output_name = output or system.output_labels[0]
        self.reference = reference
        self.a = np.asarray(system.A, float)
        self.b = np.asarray(system.B, float)[:, 0]
        self.c = np.asarray(system.C, float)[0]
        self.d = float(np.asarray(system.D)[0, 0])
        self.reset()

    def reset(self):
        self.state = np.zeros(self.a.shape[0])
        self.steps = 0

    def step(self, dt, inputs):
        """Advance one sample: returns {output: -K (measurement - reference)}."""
        if abs(dt - self.system.dt) > 1e-12 * self.system.dt:
            raise ValueError(f"dt = {dt} differs from the controller's sample time {self.system.dt}")
        e = inputs[self.input_name]
        if self.reference is not None:
            # t_k = k dt, not a running sum of dt (which drifts over long runs)
            e -= self.reference(self.steps * self.system.dt)
        u = self.c @ self.state + self.d * e
        self.state = self.a @ self.state + self.b * e
        self.steps += 1
        return {self.output_name: -u}
