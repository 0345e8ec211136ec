"""Single-axis attitude command profiles: angle, rate and acceleration as functions of time, with spectra.

Each profile is a callable of time t (s) returning the commanded angle (rad),
so it is directly the ``reference`` of `controllers.attitude.LinearController`;
``rate``, ``acceleration`` and ``jerk`` give its derivatives (rad/s, rad/s^2,
rad/s^3).  All of them take a float or an array of times, shape (n,), and
return the same shape.

- `Step`: the angle at t >= t0 (what a bare set-point change commands).
- `BangCoastBang`: rest-to-rest, constant acceleration to the maximum rate,
  a coast, constant deceleration; triangular (no coast) when the angle is too
  small to reach the rate.
- `VersineSlew`: the smooth profile.  The same rest-to-rest structure, but
  each acceleration pulse is a versine (Hann) pulse a(t) = A (1 - cos 2 pi t / tau)
  on [0, tau], peak 2 A.  Chosen over the jerk-limited S-curve because its
  acceleration is not only continuous but has a continuous derivative (the
  jerk A (2 pi / tau) sin 2 pi t / tau is zero at both ends of the pulse), so
  the acceleration's spectrum falls as w^-3, where the S-curve's (a jump in
  jerk) falls as w^-2 and bang-coast-bang's (a jump in acceleration) as w^-1.
  With lightly damped flexible modes (ATS-D: zeta ~ 1e-3) what is left in a
  mode after the slew is proportional to that spectrum at the mode, so the
  faster fall is what matters; the price is a peak jerk pi a_max / tau and a
  slew longer than bang-coast-bang's for the same rate and acceleration limits.

Spectrum.  ``profile.spectrum(omega)`` is |A(w)|, the magnitude of the
Fourier transform A(w) = integral a(t) exp(-i w t) dt of the commanded
acceleration (rad/s: rad/s^2 times s), in closed form.  An undamped mode
q'' + w^2 q = a(t) (a flexible mode driven by the body's angular
acceleration, per unit of its participation) starting at rest oscillates
after the profile with amplitude |A(w)| / w (rad): `residual_vibration`.
For a rest-to-rest profile A(0) = 0 (the rate starts and ends at zero), the
angle's transform is A(w) / (i w)^2 away from w = 0, and at low frequency
|A(w)| -> |angle| w, the step's spectrum (a step is the limit of infinite
rate and acceleration).  `modal_excitation` evaluates a profile's spectrum at
a set of modal frequencies.

>>> p = BangCoastBang(0.01, max_rate=1e-3, max_acceleration=1e-4)
>>> p.pulse_s, p.coast_s, p.duration_s
(10.0, 0.0, 20.0)
>>> float(p(20.0)), float(p.rate(10.0))
(0.01, 0.001)
"""

__all__ = ["Step", "BangCoastBang", "VersineSlew", "PROFILES", "make_profile", "modal_excitation",
           "residual_vibration"]

import math
import numbers

import numpy as np


def _finite(name, value, unit=""):
    unit = f" {unit}" if unit else ""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
        raise ValueError(f"{name} must be a finite real number{unit}, got {value!r}")
    return float(value)


def _positive(name, value, unit=""):
    value = _finite(name, value, unit)
    if not value > 0:
        raise ValueError(f"{name} = {value!r} {unit} is out of range: accepted range is (0, inf) {unit}".rstrip())
    return value


def _frequencies(omega):
    try:
        w = np.asarray(omega, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"omega must be frequencies in rad/s, got {omega!r}") from None
    if not np.all(np.isfinite(w)):
        raise ValueError("omega must be finite frequencies in rad/s (got NaN or inf)")
    return np.abs(w)


class Step:
    """A step command: 0 before `t0`, `angle` from `t0` on.

    Parameters
    ----------
    angle : float
        Commanded angle (rad), finite.
    t0 : float
        Time of the step (s), finite.

    Notes
    -----
    The rate and acceleration are impulsive (angle delta(t - t0) and
    angle delta'(t - t0)); `rate`, `acceleration` and `jerk` return their
    regular part, 0.  The spectrum of the acceleration is |angle| w: it
    grows with frequency, every mode is left with a residual amplitude
    |angle| (`residual_vibration`).
    """

    kind = "step"

    def __init__(self, angle, t0=0.0):
        self.angle = _finite("angle", angle, "rad")
        self.t0 = _finite("t0", t0, "s")
        self.duration_s = 0.0
        self.peak_rate = math.inf if self.angle else 0.0
        self.peak_acceleration = math.inf if self.angle else 0.0
        self.peak_jerk = math.inf if self.angle else 0.0

    def __call__(self, t):
        return self.position(t)

    def position(self, t):
        """The commanded angle (rad) at time(s) `t` (s)."""
        t = np.asarray(t, dtype=float)
        out = np.where(t >= self.t0, self.angle, 0.0)
        return float(out) if out.ndim == 0 else out

    def _zero(self, t):
        out = np.zeros_like(np.asarray(t, dtype=float))
        return float(out) if out.ndim == 0 else out

    rate = acceleration = jerk = _zero

    def spectrum(self, omega):
        """|A(w)| = |angle| w (rad/s) at `omega` (rad/s), shape of `omega`."""
        return abs(self.angle) * _frequencies(omega)

    def as_dict(self):
        return {"type": self.kind, "angle_rad": self.angle, "t0_s": self.t0}


class _RestToRest:
    """A rest-to-rest profile a(t) = s [p(t') - p(t' - tau - coast)], t' = t - t0, s = sign(angle).

    p is one acceleration pulse of width tau and velocity gain v (the peak
    rate); subclasses give p, its first two integrals and its derivative on
    [0, tau], and |P(w)|.
    """

    kind = None

    def __init__(self, angle, max_rate, max_acceleration, t0=0.0):
        self.angle = _finite("angle", angle, "rad")
        self.max_rate = _positive("max_rate", max_rate, "rad/s")
        self.max_acceleration = _positive("max_acceleration", max_acceleration, "rad/s^2")
        self.t0 = _finite("t0", t0, "s")
        self.sign = math.copysign(1.0, self.angle) if self.angle else 0.0
        size = abs(self.angle)
        # the pulse reaching max_rate has width tau_v and covers (with its mirror) max_rate * tau_v
        tau_v = self._pulse_for_rate(self.max_rate)
        if size >= self.max_rate * tau_v:
            self.pulse_s, self.coast_s = tau_v, size / self.max_rate - tau_v
        else:                                    # triangular: the rate is never reached, no coast
            self.pulse_s = self._pulse_for_angle(size)
            self.coast_s = 0.0
        self.duration_s = 2 * self.pulse_s + self.coast_s
        self.peak_rate = self._velocity_gain(self.pulse_s)
        self.peak_acceleration = self.max_acceleration if size else 0.0
        self._shift = self.pulse_s + self.coast_s       # start of the deceleration pulse

    # profile values ---------------------------------------------------------------------------------

    def __call__(self, t):
        return self.position(t)

    def _evaluate(self, t, which):
        t = np.asarray(t, dtype=float)
        tau = self.pulse_s
        if tau == 0.0:
            out = np.where(t >= self.t0, self.angle, 0.0) if which == 0 else np.zeros_like(t)
            return float(out) if out.ndim == 0 else out
        u = t - self.t0
        v = u - self._shift
        out = self.sign * (self._integral(u, which) - self._integral(v, which))
        if which == 0:                            # exactly the angle once the slew is over
            out = np.where(u >= self.duration_s, self.angle, out)
        else:
            out = np.where(u >= self.duration_s, 0.0, out)
        return float(out) if out.ndim == 0 else out

    def _integral(self, u, which):
        """Of one pulse starting at u = 0: which = 0 angle, 1 rate, 2 acceleration, 3 jerk."""
        tau = self.pulse_s
        inside = np.clip(u, 0.0, tau)
        gain = self._velocity_gain(tau)
        if which == 0:
            # past the pulse the rate stays at the gain: angle = P2(tau) + gain (u - tau)
            return np.where(u <= 0, 0.0, self._pulse(inside, 0) + gain * np.maximum(u - tau, 0.0))
        if which == 1:
            return np.where(u <= 0, 0.0, self._pulse(inside, 1))
        return np.where((u < 0) | (u >= tau), 0.0, self._pulse(inside, which))

    def position(self, t):
        """The commanded angle (rad) at time(s) `t` (s)."""
        return self._evaluate(t, 0)

    def rate(self, t):
        """The commanded rate (rad/s)."""
        return self._evaluate(t, 1)

    def acceleration(self, t):
        """The commanded acceleration (rad/s^2); on a jump, the value just after it."""
        return self._evaluate(t, 2)

    def jerk(self, t):
        """The commanded jerk (rad/s^3), its regular part (bang-coast-bang's is impulsive: 0)."""
        return self._evaluate(t, 3)

    def spectrum(self, omega):
        """|A(w)| (rad/s), the Fourier transform magnitude of the acceleration, at `omega` (rad/s).

        |A(w)| = |P(w)| 2 |sin(w (tau + coast) / 2)|: one pulse, and its
        negative delayed by tau + coast.
        """
        w = _frequencies(omega)
        if self.pulse_s == 0.0:
            return np.zeros_like(w)
        return self._pulse_spectrum(w) * 2 * np.abs(np.sin(w * self._shift / 2))

    @property
    def bandwidth_rad_s(self):
        """2 pi / tau (rad/s): the first zero of the pulse's spectrum; above it the spectrum falls."""
        return 2 * math.pi / self.pulse_s if self.pulse_s else math.inf

    def as_dict(self):
        return {"type": self.kind, "angle_rad": self.angle, "t0_s": self.t0, "max_rate_rad_s": self.max_rate,
                "max_acceleration_rad_s2": self.max_acceleration, "pulse_s": self.pulse_s,
                "coast_s": self.coast_s, "duration_s": self.duration_s, "peak_rate_rad_s": self.peak_rate,
                "peak_acceleration_rad_s2": self.peak_acceleration, "peak_jerk_rad_s3": self.peak_jerk,
                "bandwidth_rad_s": self.bandwidth_rad_s}


class BangCoastBang(_RestToRest):
    """Rest-to-rest: +a_max to the rate limit, coast, -a_max to rest (triangular when the coast vanishes).

    Parameters
    ----------
    angle : float
        Slew angle (rad), finite (0 gives no motion).
    max_rate : float
        v_max (rad/s), > 0.
    max_acceleration : float
        a_max (rad/s^2), > 0.
    t0 : float
        Start of the slew (s).

    Attributes
    ----------
    pulse_s : float
        t_a = v_max / a_max, or sqrt(|angle| / a_max) when |angle| < v_max^2 / a_max.
    coast_s : float
        |angle| / v_max - v_max / a_max, or 0.
    duration_s : float
        2 t_a + t_c.
    peak_rate, peak_acceleration, peak_jerk : float
        a_max t_a (rad/s), a_max (rad/s^2), inf (the acceleration jumps).

    Notes
    -----
    |A(w)| = 4 a_max |sin(w t_a / 2) sin(w (t_a + t_c) / 2)| / w: zeros at
    w = 2 pi k / t_a and w = 2 pi k / (t_a + t_c), an envelope 4 a_max / w.
    """

    kind = "bang-coast-bang"

    def _pulse_for_rate(self, rate):
        return rate / self.max_acceleration

    def _pulse_for_angle(self, size):
        return math.sqrt(size / self.max_acceleration)

    def _velocity_gain(self, tau):
        return self.max_acceleration * tau

    @property
    def peak_jerk(self):
        return math.inf if self.angle else 0.0

    def _pulse(self, u, which):
        a = self.max_acceleration
        if which == 0:
            return a * u**2 / 2
        if which == 1:
            return a * u
        if which == 2:
            return np.full_like(u, a)
        return np.zeros_like(u)

    def _pulse_spectrum(self, w):
        tau = self.pulse_s
        return self.max_acceleration * tau * np.abs(np.sinc(w * tau / (2 * math.pi)))


class VersineSlew(_RestToRest):
    """Rest-to-rest with versine acceleration pulses: a = A (1 - cos 2 pi t / tau), coast, the mirror.

    Parameters
    ----------
    angle, max_rate, max_acceleration, t0 : float
        As for `BangCoastBang`; the pulse's peak 2 A is `max_acceleration`.

    Attributes
    ----------
    pulse_s : float
        tau = 2 v_max / a_max (the pulse's mean acceleration is a_max / 2),
        or sqrt(2 |angle| / a_max) when |angle| < 2 v_max^2 / a_max.
    coast_s : float
        |angle| / v_max - tau, or 0.
    peak_rate, peak_acceleration, peak_jerk : float
        a_max tau / 2, a_max, pi a_max / tau.

    Notes
    -----
    Acceleration and jerk are continuous (both zero at the ends of each
    pulse); the snap jumps.  One pulse's transform has magnitude
    |P(w)| = A tau |sinc(x)| / |1 - x^2|, x = w tau / (2 pi) (sinc(x) =
    sin(pi x) / (pi x), the Hann window's transform), finite at x = 1
    (A tau / 2) and falling as 2 A tau / (pi x)^3 ... ~ w^-3.
    """

    kind = "versine"

    def _pulse_for_rate(self, rate):
        return 2 * rate / self.max_acceleration

    def _pulse_for_angle(self, size):
        return math.sqrt(2 * size / self.max_acceleration)

    def _velocity_gain(self, tau):
        return self.max_acceleration * tau / 2

    @property
    def peak_jerk(self):
        return math.pi * self.max_acceleration / self.pulse_s if self.angle else 0.0

    def _pulse(self, u, which):
        a = self.max_acceleration / 2
        w0 = 2 * math.pi / self.pulse_s
        if which == 0:
            return a * (u**2 / 2 - (1 - np.cos(w0 * u)) / w0**2)
        if which == 1:
            return a * (u - np.sin(w0 * u) / w0)
        if which == 2:
            return a * (1 - np.cos(w0 * u))
        return a * w0 * np.sin(w0 * u)

    def _pulse_spectrum(self, w):
        tau = self.pulse_s
        x = w * tau / (2 * math.pi)
        # sinc(x) / (1 - x^2) = sinc(1 - x) / (x (1 + x)): the second form has no 0/0 at x = 1
        with np.errstate(divide="ignore", invalid="ignore"):
            shape = np.where(x < 0.5, np.sinc(x) / (1 - x**2), np.sinc(1 - x) / (x * (1 + x)))
        return self.max_acceleration / 2 * tau * np.abs(shape)


#: the profiles by the name the scenarios give them ("smooth" is the versine)
PROFILES = {"step": Step, "bang-coast-bang": BangCoastBang, "smooth": VersineSlew}


def make_profile(kind, angle, max_rate=None, max_acceleration=None, t0=0.0):
    """The profile called `kind` (a key of `PROFILES`) for a slew of `angle` rad starting at `t0` s."""
    if kind not in PROFILES:
        raise ValueError(f"profile must be one of {sorted(PROFILES)}, got {kind!r}")
    if kind == "step":
        return Step(angle, t0)
    return PROFILES[kind](angle, max_rate, max_acceleration, t0)


def modal_excitation(profile, modes_omega_rad_s):
    """The profile's acceleration spectrum |A(w)| (rad/s) at each modal frequency.

    Parameters
    ----------
    profile : Step, BangCoastBang or VersineSlew
        Anything with ``spectrum(omega)``.
    modes_omega_rad_s : array_like, shape (N,)
        Modal frequencies (rad/s), finite, >= 0.

    Returns
    -------
    ndarray, shape (N,)
        |A(w_n)|; divided by w_n it is the residual amplitude of the mode
        (`residual_vibration`).
    """
    w = np.atleast_1d(np.asarray(modes_omega_rad_s, dtype=float))
    if w.ndim != 1 or not np.all(np.isfinite(w)) or np.any(w < 0):
        raise ValueError(f"modes_omega_rad_s must be finite frequencies >= 0 rad/s, shape (N,), got "
                         f"{modes_omega_rad_s!r}")
    return np.asarray(profile.spectrum(w), dtype=float)


def residual_vibration(profile, modes_omega_rad_s):
    """|A(w_n)| / w_n (rad): the amplitude left in an undamped mode q'' + w_n^2 q = a(t) after the profile.

    Frequencies must be > 0, shape (N,).
    """
    w = np.atleast_1d(np.asarray(modes_omega_rad_s, dtype=float))
    if w.ndim != 1 or not np.all(np.isfinite(w)) or np.any(w <= 0):
        raise ValueError(f"modes_omega_rad_s must be finite frequencies > 0 rad/s, shape (N,), got "
                         f"{modes_omega_rad_s!r}")
    return modal_excitation(profile, w) / w
