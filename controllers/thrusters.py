"""Microthruster models: periodic intensity, on-off thrusters and command modulators.

Each model is a plain object with ``reset()`` and ``step(dt, inputs)``
(inputs and outputs are dicts keyed by signal name) for fast fixed-step
loops, and has a `control.nlsys` form (`as_nlsys`) with the same signal
names for python-control.

- `TriangularIntensity`: Frisch's periodic triangular thrust (peak, rise time,
  period), the ATS-D disturbance.
- `SchmittTrigger`: three-level (-1, 0, +1) relay with dead band and hysteresis.
- `PWPFModulator`: pulse-width pulse-frequency modulation (first-order filter
  on command minus output, into a Schmitt trigger).
- `OnOffThruster`: thrust level, minimum on-time (minimum impulse bit),
  optional first-order rise.
- `saturation`: clip a command.
"""

__all__ = ["TriangularIntensity", "SchmittTrigger", "PWPFModulator", "OnOffThruster", "saturation",
           "pwpf_duty_cycle", "discrete_nlsys", "TorqueCommand"]

import math

import control
import numpy as np

from statespace.validation import positive_number


_positive = positive_number


def saturation(value, limit):
    """`value` clipped to [-limit, limit]."""
    return min(max(value, -limit), limit)


def discrete_nlsys(model, state_names, dt, name):
    """A discrete `control.nlsys` (sample time `dt`) of a model with ``step(dt, inputs)``.

    The model's memory is the tuple of attributes `state_names`; the update
    and output functions restore it from x, take one step on a copy, and
    return the new memory or the step's output, so the nlsys follows exactly
    the same equations as ``step``.
    """
    import copy

    def restored(x):
        twin = copy.deepcopy(model)
        for attribute, value in zip(state_names, x):
            _set_path(twin, attribute, float(value))
        return twin

    def update(t, x, u, params):
        twin = restored(x)
        twin.step(dt, {model.input: float(u[0])})
        return np.array([_get_path(twin, a) for a in state_names])

    def output(t, x, u, params):
        return np.array([restored(x).step(dt, {model.input: float(u[0])})[model.output]])

    return control.nlsys(update, output, inputs=[model.input], outputs=[model.output],
                         states=list(state_names), dt=dt, name=name)


def _get_path(obj, path):
    for part in path.split(".")[:-1]:
        obj = getattr(obj, part)
    return getattr(obj, path.split(".")[-1])


def _set_path(obj, path, value):
    for part in path.split(".")[:-1]:
        obj = getattr(obj, part)
    setattr(obj, path.split(".")[-1], value)


class TorqueCommand:
    """Normalize a torque command by the thrusters' torque, saturated to [-1, 1].

    Input ``torque_command`` (torque unit), output ``command`` (a modulator's
    input, dimensionless).
    """

    def __init__(self, max_torque, input="torque_command", output="command"):
        self.max_torque = _positive("max_torque", max_torque)
        self.input, self.output = input, output

    def step(self, dt, inputs):
        return {self.output: saturation(inputs[self.input] / self.max_torque, 1.0)}


class TriangularIntensity:
    """Periodic triangular thrust: 0 -> peak over `rise_time_s`, back to 0 at `period_s`.

    Output ``thruster`` (force unit).  The value at the start of each step is
    held over the step (zero-order hold).
    """

    def __init__(self, peak, rise_time_s, period_s, output="thruster"):
        self.peak = _positive("peak", peak)
        self.period_s = _positive("period_s", period_s)
        self.rise_time_s = _positive("rise_time_s", rise_time_s)
        if not self.rise_time_s < self.period_s:
            raise ValueError(f"rise_time_s must be in (0, period_s) = (0, {self.period_s}), "
                             f"got {self.rise_time_s}")
        self.output = output
        self.reset()

    def value(self, t):
        """The intensity at time(s) `t` (s)."""
        phase = np.mod(t, self.period_s)
        rising = phase < self.rise_time_s
        return np.where(rising, self.peak * phase / self.rise_time_s,
                        self.peak * (self.period_s - phase) / (self.period_s - self.rise_time_s))

    def reset(self):
        self.time = 0.0
        self._origin, self._steps, self._dt = 0.0, 0, None

    def step(self, dt, inputs=None):
        out = {self.output: float(self.value(self.time))}
        # t_k = origin + k dt, not a running sum of dt (which drifts by ~1e-9 s
        # over 1e5 steps, enough to shift a resonant response)
        if dt != self._dt:
            self._origin, self._steps, self._dt = self.time, 0, dt
        self._steps += 1
        self.time = self._origin + self._steps * dt
        return out

    def as_nlsys(self, name="disturbance"):
        """A `control.nlsys` with no inputs and output ``thruster``: f(t)."""
        return control.nlsys(None, lambda t, x, u, params: np.atleast_1d(self.value(t)),
                             inputs=0, outputs=[self.output], name=name)


class SchmittTrigger:
    """Relay with dead band and hysteresis: output -1, 0 or +1.

    Turns on (+1 or -1) when |input| >= `on_threshold`, and off again when
    |input| < `on_threshold - hysteresis`.

    Parameters
    ----------
    on_threshold : float
        The dead band, > 0.
    hysteresis : float
        h in [0, on_threshold] (the off threshold stays >= 0).
    """

    def __init__(self, on_threshold, hysteresis, input="command", output="firing"):
        self.on_threshold = _positive("on_threshold", on_threshold)
        self.hysteresis = _positive("hysteresis", hysteresis, allow_zero=True)
        if self.hysteresis > self.on_threshold:
            raise ValueError(f"hysteresis ({self.hysteresis}) must not exceed the dead band "
                             f"on_threshold ({self.on_threshold})")
        self.off_threshold = self.on_threshold - self.hysteresis
        self.input, self.output = input, output
        self.state = 0.0

    def reset(self):
        self.state = 0.0

    def update(self, value):
        """The new output for input `value`, given the current one."""
        if self.state == 0.0:
            if value >= self.on_threshold:
                self.state = 1.0
            elif value <= -self.on_threshold:
                self.state = -1.0
        elif self.state * value < self.off_threshold:
            self.state = 0.0
            if value >= self.on_threshold:
                self.state = 1.0
            elif value <= -self.on_threshold:
                self.state = -1.0
        return self.state

    def step(self, dt, inputs):
        return {self.output: self.update(inputs[self.input])}

    def as_nlsys(self, dt, name="schmitt_trigger"):
        """A discrete `control.nlsys` (sample time `dt`): state = the relay output."""
        return discrete_nlsys(self, ("state",), dt, name)


class PWPFModulator:
    """Pulse-width pulse-frequency modulator.

    A first-order filter f' = (Km (command - firing) - f) / tau drives a
    `SchmittTrigger`; its output ``firing`` in {-1, 0, +1} is fed back.  The
    filter is stepped exactly (exponential of the step) with the firing held.

    Parameters
    ----------
    gain : float
        Km, filter gain, > 0.
    time_constant_s : float
        tau, > 0.
    on_threshold, hysteresis : float
        Of the trigger; see `SchmittTrigger`.
    """

    def __init__(self, gain, time_constant_s, on_threshold, hysteresis, input="command", output="firing"):
        self.gain = _positive("gain", gain)
        self.time_constant_s = _positive("time_constant_s", time_constant_s)
        self.trigger = SchmittTrigger(on_threshold, hysteresis, input, output)
        self.input, self.output = input, output
        self.filter = 0.0

    def reset(self):
        self.filter = 0.0
        self.trigger.reset()

    def step(self, dt, inputs):
        firing = self.trigger.update(self.filter)
        target = self.gain * (inputs[self.input] - firing)
        self.filter = target + (self.filter - target) * math.exp(-dt / self.time_constant_s)
        return {self.output: firing}

    def as_nlsys(self, dt, name="pwpf"):
        """A discrete `control.nlsys` (sample time `dt`): states filter and trigger output."""
        return discrete_nlsys(self, ("filter", "trigger.state"), dt, name)


def pwpf_duty_cycle(command, gain, time_constant_s, on_threshold, hysteresis):
    """Static duty cycle of an ideal (continuous-time) PWPF modulator for a constant command.

    Closed form (e.g. Wie, Space Vehicle Dynamics and Control, section 7.3):
    on-time T_on = tau ln[(U_on - Km (E - 1)) / (U_off - Km (E - 1))],
    off-time T_off = tau ln[(Km E - U_off) / (Km E - U_on)]; duty = T_on / (T_on + T_off).
    0 below the dead band (Km E <= U_on), 1 when the filter cannot fall to
    U_off while firing (Km (E - 1) >= U_off).
    """
    e = abs(command)
    u_on, u_off = on_threshold, on_threshold - hysteresis
    if gain * e <= u_on:
        return 0.0
    if gain * (e - 1) >= u_off:
        return 1.0
    t_on = time_constant_s * math.log((u_on - gain * (e - 1)) / (u_off - gain * (e - 1)))
    t_off = time_constant_s * math.log((gain * e - u_off) / (gain * e - u_on))
    return t_on / (t_on + t_off)


class OnOffThruster:
    """An on-off thruster pair: thrust level, minimum on-time, optional first-order rise.

    Input ``firing`` in {-1, 0, +1} (sign selects the thruster of the pair),
    output ``force`` (force unit) times `lever_arm` (default 1: a force; give
    the arm to get a torque).  A firing lasts at least `min_on_time_s` (the
    minimum impulse bit); with `rise_time_constant_s` the force follows the
    command through a first-order lag, stepped exactly.
    """

    def __init__(self, thrust, min_on_time_s=0.0, rise_time_constant_s=None, lever_arm=1.0,
                 sample_time_s=None, input="firing", output="force"):
        self.thrust = _positive("thrust", thrust)
        self.min_on_time_s = _positive("min_on_time_s", min_on_time_s, allow_zero=True)
        if sample_time_s is not None:
            sample = _positive("sample_time_s", sample_time_s)
            if self.min_on_time_s > sample:
                raise ValueError(f"min_on_time_s ({self.min_on_time_s}) must not exceed the sample period "
                                 f"sample_time_s ({sample}): a firing commanded at one sample must end by "
                                 f"the next")
        self.rise = None if rise_time_constant_s is None else _positive("rise_time_constant_s",
                                                                          rise_time_constant_s)
        self.lever_arm = float(lever_arm)
        self.input, self.output = input, output
        self.reset()

    def reset(self):
        self.level = 0.0          # commanded level, -1, 0, +1
        self.on_for = 0.0         # time since the current firing began
        self.force = 0.0
        self.impulse = 0.0        # total impulse delivered (force * s)
        self.firings = 0

    def step(self, dt, inputs):
        command = float(np.sign(inputs[self.input]))
        if command != self.level:
            # (a tolerance: on_for is a sum of steps, 10 x 0.01 < 0.1 in floating point)
            if self.level != 0.0 and self.on_for < self.min_on_time_s - 1e-9 * dt:
                command = self.level          # hold the firing to its minimum on-time
            else:
                if command != 0.0:
                    self.firings += 1
                self.level, self.on_for = command, 0.0
        if self.level != 0.0:
            self.on_for += dt
        target = self.level * self.thrust
        if self.rise is None:
            start = self.force = target
            mean = target
        else:
            start = self.force
            decay = math.exp(-dt / self.rise)
            self.force = target + (start - target) * decay
            # mean force over the step of the exact first-order response
            mean = target + (start - target) * self.rise / dt * (1 - decay)
        self.impulse += abs(mean) * dt
        return {self.output: mean * self.lever_arm}

    def as_nlsys(self, dt, name="thruster"):
        """A discrete `control.nlsys` (sample time `dt`): states level, on-time and force.

        Its output is the mean force (times the lever arm) over each step.
        """
        return discrete_nlsys(self, ("level", "on_for", "force"), dt, name)
