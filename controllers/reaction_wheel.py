"""A single-axis reaction wheel: torque and speed limits, Coulomb and viscous friction, stepped exactly.

Sign convention.  The input ``torque_command`` is the torque wanted *on the
body* (what a controller asks for).  The motor applies the opposite torque to
the wheel, tau_m = -clip(torque_command, +-max_torque), and the body receives
the reaction -tau_m: the commanded torque, when neither limit acts and the
wheel has no friction.  Friction f(w) = c w + tau_c sign(w) opposes the wheel's
speed w relative to the body; it brakes the wheel and its reaction +f drives
the body.  So

    I_w w' = tau_m - f(w),        torque on the body = -(tau_m - f(w)) = -I_w w',

and the body's angular momentum plus the wheel's, h = I_w w, is constant
under no external torque, whatever the limits and the friction.

Limits.  |torque_command| is clipped to `max_torque`.  At the speed limit
|w| = `max_speed_rad_s`, when the motor would drive the wheel further, the
wheel is held at the limit (the motor supplies only the friction) and the
body receives no torque.  At rest, Coulomb friction holds the wheel (static
friction up to `coulomb_friction`): a command of magnitude <= coulomb_friction
does not start it and passes no torque.

Stepping.  The command is held over a step of dt and the wheel's speed is
advanced exactly: between events the equation is linear (with c > 0, an
exponential approach to (tau_m - tau_c sign w) / c with time constant I_w / c;
with c = 0, a ramp), and the events -- the wheel stopping (Coulomb friction),
reversing, reaching the speed limit -- are found in closed form within the
step.  The output ``torque`` is the mean torque on the body over the step,
-(h_{k+1} - h_k) / dt, so a plant stepped with it held (zero-order hold)
receives exactly the wheel's angular impulse.

Units are those of the satellite: inertia in mass length^2 (slug ft^2 or
kg m^2), torques in force length (ft lb or N m), momentum in force length s,
speeds in rad/s.
"""

__all__ = ["ReactionWheel"]

import math
import numbers

from statespace.validation import positive_number


class ReactionWheel:
    """A reaction wheel with ``step(dt, signals) -> dict`` and ``reset()`` for `controllers.closed_loop`.

    Parameters
    ----------
    inertia : float
        I_w, the wheel's spin inertia (mass length^2), > 0.
    max_torque : float
        Motor torque limit (force length), > 0.
    max_speed_rad_s : float
        Speed limit (rad/s), > 0.
    viscous_friction : float
        c, friction torque per unit speed (force length per rad/s), >= 0.
    coulomb_friction : float
        tau_c, constant friction torque (force length), in [0, max_torque).
    initial_speed_rad_s : float
        Speed after `reset` (rad/s), in [-max_speed_rad_s, max_speed_rad_s].
    input : str
        The command signal (torque on the body), default ``"torque_command"``.
    output : str
        The body torque signal, default ``"torque"`` (the plant's torque input).
    speed_output, momentum_output : str
        Signals of the wheel's speed (rad/s) and momentum at the end of the step.

    Attributes
    ----------
    speed_rad_s : float
        Current wheel speed (rad/s).
    momentum : float
        I_w speed_rad_s (force length s).
    peak_speed_rad_s : float
        Largest |speed| since `reset` (each step's extremes are at its ends).
    peak_momentum : float
        I_w peak_speed_rad_s.
    """

    def __init__(self, inertia, max_torque, max_speed_rad_s, viscous_friction=0.0, coulomb_friction=0.0,
                 initial_speed_rad_s=0.0, input="torque_command", output="torque", speed_output="wheel_speed",
                 momentum_output="wheel_momentum"):
        self.inertia = positive_number("inertia", inertia, unit="mass length^2")
        self.max_torque = positive_number("max_torque", max_torque, unit="force length")
        self.max_speed_rad_s = positive_number("max_speed_rad_s", max_speed_rad_s, unit="rad/s")
        self.viscous_friction = positive_number("viscous_friction", viscous_friction, allow_zero=True,
                                                unit="force length per rad/s")
        self.coulomb_friction = positive_number("coulomb_friction", coulomb_friction, allow_zero=True,
                                                unit="force length")
        if not self.coulomb_friction < self.max_torque:
            raise ValueError(f"coulomb_friction = {self.coulomb_friction!r} is out of range: accepted range is "
                             f"[0, max_torque) = [0, {self.max_torque!r}) force length (the motor must be "
                             f"able to start the wheel)")
        if isinstance(initial_speed_rad_s, bool) or not isinstance(initial_speed_rad_s, numbers.Real) \
                or not math.isfinite(initial_speed_rad_s) or abs(initial_speed_rad_s) > self.max_speed_rad_s:
            raise ValueError(f"initial_speed_rad_s = {initial_speed_rad_s!r} is out of range: accepted range is "
                             f"[-{self.max_speed_rad_s!r}, {self.max_speed_rad_s!r}] rad/s (the speed limit)")
        self.initial_speed_rad_s = float(initial_speed_rad_s)
        self.input, self.output = input, output
        self.speed_output, self.momentum_output = speed_output, momentum_output
        self.reset()

    def reset(self):
        self.speed_rad_s = self.initial_speed_rad_s
        self.peak_speed_rad_s = abs(self.speed_rad_s)
        self.body_torque = 0.0

    @property
    def momentum(self):
        """The wheel's angular momentum I_w w (force length s)."""
        return self.inertia * self.speed_rad_s

    @property
    def peak_momentum(self):
        return self.inertia * self.peak_speed_rad_s

    def friction_torque(self, speed_rad_s):
        """f(w) = c w + tau_c sign(w) (force length): the friction braking the wheel at speed w."""
        return self.viscous_friction * speed_rad_s + math.copysign(self.coulomb_friction, speed_rad_s) \
            if speed_rad_s else 0.0

    def step(self, dt, signals):
        """Hold the command over `dt` s; returns the mean body torque and the wheel's state at the end."""
        command = float(signals[self.input])
        command = min(max(command, -self.max_torque), self.max_torque)
        before = self.speed_rad_s
        self.speed_rad_s = self._advance(before, -command, float(dt))
        self.peak_speed_rad_s = max(self.peak_speed_rad_s, abs(self.speed_rad_s))
        self.body_torque = -self.inertia * (self.speed_rad_s - before) / dt
        return {self.output: self.body_torque, self.speed_output: self.speed_rad_s,
                self.momentum_output: self.momentum}

    def _advance(self, w, motor, remaining):
        """The speed after `remaining` s from `w` with the motor torque `motor` on the wheel, exactly."""
        c, coulomb, limit = self.viscous_friction, self.coulomb_friction, self.max_speed_rad_s
        for _ in range(6):                     # at most: stop, restart the other way, reach the limit
            if remaining <= 0:
                return w
            if w == 0.0:
                if abs(motor) <= coulomb:      # static friction holds the wheel
                    return 0.0
                sign = math.copysign(1.0, motor)
            else:
                sign = math.copysign(1.0, w)
            drive = motor - coulomb * sign     # w' = (drive - c w) / I_w while the sign holds
            if abs(w) >= limit and (drive - c * w) * sign > 0:
                return sign * limit            # held at the limit: the motor balances the friction
            end = self._linear(w, drive, remaining)
            if w != 0.0 and end * sign <= 0:   # stops within the step
                remaining -= self._time_to(w, 0.0, drive)
                w = 0.0
                continue
            if abs(end) > limit:               # reaches the limit within the step, held there after
                return sign * limit
            return end
        return w

    def _linear(self, w, drive, t):
        c, inertia = self.viscous_friction, self.inertia
        if c == 0.0:
            return w + drive * t / inertia
        equilibrium = drive / c
        return equilibrium + (w - equilibrium) * math.exp(-c * t / inertia)

    def _time_to(self, w, target, drive):
        """Time from `w` to `target` under w' = (drive - c w) / I_w (target on the way)."""
        c, inertia = self.viscous_friction, self.inertia
        if c == 0.0:
            return (target - w) * inertia / drive
        equilibrium = drive / c
        return -inertia / c * math.log((target - equilibrium) / (w - equilibrium))

    def as_dict(self):
        """Parameters for results files."""
        return {"inertia": self.inertia, "max_torque": self.max_torque, "max_speed_rad_s": self.max_speed_rad_s,
                "viscous_friction": self.viscous_friction, "coulomb_friction": self.coulomb_friction,
                "initial_speed_rad_s": self.initial_speed_rad_s}
