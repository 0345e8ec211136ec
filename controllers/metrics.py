"""Closed-loop metrics: pure functions on sampled signals, with their definitions.

Every function takes plain arrays (a `controllers.closed_loop.SimulationResult`
gives them as ``result.time`` and ``result[name]``) and returns numbers in the
units of its inputs: times in seconds, errors in the unit of the error
(rad for an attitude), forces and impulses in the satellite's unit system.
A signal is either one channel, shape (n,), or k channels sampled together,
shape (n, k) (the three axes of an attitude error); where a function speaks of
"the magnitude" of a sample it is |e| for one channel and the Euclidean norm
over the row for several.

- `settling_time`: when the error enters a band for good (or why there is none).
- `overshoot`: the peak excursion past the command, in the command's direction.
- `steady_error`: mean, largest and mean signed error over the last window.
- `limit_cycle`: amplitude, period and trend of an oscillation that persists
  to the end of the run (`LimitCycle`).
- `peak_magnitude`: the largest |value| (peak boom moments, side forces).
- `firing_summary`: firings, on-time and duty cycle of an on/off firing signal
  (`FiringSummary`).
- `propellant_mass`: m = I / (Isp g0).

>>> import numpy as np
>>> t = np.arange(0.0, 100.0, 0.01)
>>> lc = limit_cycle(t, 0.3 + 2e-3 * np.sin(2 * np.pi * t / 5.0))
>>> lc.state, round(lc.amplitude, 6), round(lc.period_s, 4)
('sustained', 0.002, 5.0)
>>> round(propellant_mass(70.0, 70.0), 6)          # 70 N s at Isp 70 s, kg
0.101972
"""

__all__ = ["settling_time", "overshoot", "steady_error", "SteadyError", "limit_cycle", "LimitCycle",
           "peak_magnitude", "firing_summary", "FiringSummary", "propellant_mass", "STANDARD_GRAVITY",
           "LIMIT_CYCLE_STATES"]

import math
from dataclasses import dataclass

import numpy as np

from statespace.units import SI

#: g0, m/s^2 (exact by definition); a US customary satellite uses ``US.standard_gravity`` (ft/s^2)
STANDARD_GRAVITY = SI.standard_gravity

#: the verdicts of `limit_cycle`, from quiet to diverging
LIMIT_CYCLE_STATES = ("none", "decaying", "sustained", "growing")

# an oscillation smaller than this fraction of the window's largest |value| is round-off
_ROUND_OFF = 64 * np.finfo(float).eps


# ---------------------------------------------------------------------------------------------------
# checks


def _time(t, minimum=1):
    try:
        time = np.asarray(t, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"t must be an array of sample times (s), got {t!r}") from None
    if time.ndim != 1 or time.size < minimum:
        raise ValueError(f"t must be one-dimensional with at least {minimum} sample(s), got shape {time.shape}")
    if not np.all(np.isfinite(time)):
        raise ValueError("t must be finite (NaN or inf found)")
    if time.size > 1 and not np.all(np.diff(time) > 0):
        raise ValueError("t must be strictly increasing")
    return time


def _signal(name, value, size, one_dimensional=False):
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of numbers, got {value!r}") from None
    if one_dimensional and array.ndim != 1:
        raise ValueError(f"{name} must have shape (n,) (one channel), got shape {array.shape}")
    if array.ndim not in (1, 2) or array.shape[0] != size:
        raise ValueError(f"{name} must have shape ({size},) or ({size}, k), one row per sample time, "
                         f"got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite (NaN or inf found)")
    return array


def _magnitude(error):
    """|e| per sample: the absolute value of one channel, the Euclidean norm of a row of several."""
    return np.abs(error) if error.ndim == 1 else np.linalg.norm(error, axis=1)


def _positive(name, value, unit="", allow_zero=False):
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(number) or number < 0 or (number == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be finite and {bound}{' ' + unit if unit else ''}, got {value!r}")
    return number


# ---------------------------------------------------------------------------------------------------
# step-response metrics


def settling_time(t, error, band):
    """When the error enters the band ``|e| <= band`` for good, measured from ``t[0]``.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times, s, strictly increasing; ``t[0]`` is the instant of the
        step (the command).
    error : array_like, shape (n,) or (n, k)
        Error (response minus command) at each sample; for k channels its
        magnitude is the Euclidean norm of the row.
    band : float
        Half-width of the band, > 0, in the unit of `error` (for a 2 % settling
        time of a step of size s: ``0.02 * abs(s)``).

    Returns
    -------
    float, inf or None
        - ``None`` when the band already contains the initial error,
          ``|e(t[0])| <= band``: there is no transient to settle from (an
          attitude hold, a command inside the band), and a "settling time
          of 0 s" would be a claim about nothing; judge such runs by
          `steady_error`, `peak_magnitude` and `limit_cycle` instead.
        - ``inf`` when the last sample lies outside the band: the run ends
          unsettled.
        - Otherwise ``T_s - t[0]``: with k the last sample outside the band,
          T_s is where the magnitude, linearly interpolated between samples
          k and k + 1, comes down to `band` (within one step of the first
          sample time after which every sample is inside the band; exact to
          second order in the step for a smooth error).

    Notes
    -----
    Only the samples are seen: an excursion between two samples inside the
    band is missed, and a run cannot say whether the error would leave the
    band after its end (a residual oscillation that grows is the telltale:
    see `limit_cycle`).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 10.0, 1001)
    >>> round(settling_time(t, np.exp(-t), 0.05), 3)     # exp(-T) = 0.05: T = ln 20 = 2.996
    2.996
    >>> settling_time(t, 0.01 * np.ones_like(t), 0.05) is None
    True
    """
    time = _time(t)
    magnitude = _magnitude(_signal("error", error, time.size))
    band = _positive("band", band)
    if magnitude[0] <= band:
        return None
    outside = np.flatnonzero(magnitude > band)
    last = int(outside[-1])
    if last == time.size - 1:
        return math.inf
    high, low = magnitude[last], magnitude[last + 1]
    fraction = (high - band) / (high - low)
    return float(time[last] + fraction * (time[last + 1] - time[last]) - time[0])


def overshoot(t, response, command):
    """Peak excursion of the response past the command, in the command's direction.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times, s, strictly increasing (checked against `response`; the
        overshoot does not depend on them).
    response : array_like, shape (n,) or (n, k)
        The commanded quantity (an attitude, rad), starting at ``response[0]``.
    command : float or array_like, shape (k,)
        The commanded final value of each channel.

    Returns
    -------
    float or ndarray, shape (k,)
        Per channel, in the unit of the response (divide by the step
        ``command - response[0]`` for the relative overshoot):
        ``max(0, max_t d (response - command))`` with
        ``d = sign(command - response[0])`` the direction of the step; 0 when
        the response never passes the command.  For a channel commanded to
        stay where it is (``command == response[0]``) there is no direction,
        and the overshoot is the largest excursion either way,
        ``max_t |response - command|`` (the cross-axis disturbance of a slew
        about another axis).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 5)
    >>> round(overshoot(t, [0.0, 0.8, 1.1, 1.05, 1.0], 1.0), 12)
    0.1
    >>> overshoot(t, [[0, 0], [-0.6, 0.02], [-1.2, -0.03], [-1.1, 0.0], [-1.0, 0.0]], [-1.0, 0.0]).round(3).tolist()
    [0.2, 0.03]
    """
    time = _time(t)
    y = _signal("response", response, time.size)
    channels = 1 if y.ndim == 1 else y.shape[1]
    target = np.asarray(command, dtype=float)
    if target.ndim > 1 or (target.ndim == 1 and target.size != channels):
        raise ValueError(f"command must be a number or have one value per channel ({channels}), "
                         f"got shape {target.shape}")
    if not np.all(np.isfinite(target)):
        raise ValueError("command must be finite (NaN or inf found)")
    y2 = y.reshape(time.size, channels)
    target = np.broadcast_to(target, (channels,))
    excursion = y2 - target
    direction = np.sign(target - y2[0])
    past = np.where(direction != 0, np.max(direction * excursion, axis=0), np.max(np.abs(excursion), axis=0))
    value = np.maximum(past, 0.0)
    return float(value[0]) if y.ndim == 1 else value


@dataclass(frozen=True)
class SteadyError:
    """Error statistics over the last `window_s` of a run (see `steady_error`).

    Attributes
    ----------
    mean : float
        Mean magnitude of the error over the window.
    max : float
        Largest magnitude over the window.
    bias : float or ndarray, shape (k,)
        Mean signed error of each channel over the window (the offset a
        constant disturbance leaves against a dead band).
    window_s : float
        The window actually used, s (from its first sample to the last).
    samples : int
        Samples in the window.
    """

    mean: float
    max: float
    bias: object
    window_s: float
    samples: int


def steady_error(t, error, window_s):
    """Mean and largest |error| over the last `window_s` seconds of the run.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times, s, strictly increasing.
    error : array_like, shape (n,) or (n, k)
        Error at each sample (magnitude: |e|, or the row's Euclidean norm).
    window_s : float
        Length of the window, s, > 0: the samples with
        ``t >= t[-1] - window_s`` (at least the last sample).

    Returns
    -------
    SteadyError
        ``mean`` and ``max`` of the magnitude and the per-channel mean
        signed error ``bias`` over those samples.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0.0, 10.0, 1.0)
    >>> s = steady_error(t, np.where(t >= 8, -0.5, 3.0), 1.0)
    >>> s.mean, s.max, s.bias, s.samples
    (0.5, 0.5, -0.5, 2)
    """
    time = _time(t)
    e = _signal("error", error, time.size)
    window = _positive("window_s", window_s, "s")
    keep = time >= time[-1] - window
    magnitude = _magnitude(e[keep])
    bias = np.mean(e[keep], axis=0)
    return SteadyError(mean=float(np.mean(magnitude)), max=float(np.max(magnitude)),
                       bias=float(bias) if e.ndim == 1 else bias,
                       window_s=float(time[-1] - time[keep][0]), samples=int(np.count_nonzero(keep)))


def peak_magnitude(signal, norm=False):
    """The largest |value| of a signal over the run (peak boom root moments, side forces).

    Parameters
    ----------
    signal : array_like, shape (n,) or (n, k)
        Samples.
    norm : bool
        For k channels: False (default) gives each channel's peak |value|;
        True the peak of the row's Euclidean norm (the peak of a vector such
        as a boom's two bending moments together).

    Returns
    -------
    float or ndarray, shape (k,)

    Examples
    --------
    >>> peak_magnitude([0.1, -0.4, 0.3])
    0.4
    >>> peak_magnitude([[3.0, 0.0], [0.0, -4.0], [3.0, 4.0]], norm=True)
    5.0
    """
    try:
        x = np.asarray(signal, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"signal must be an array of numbers, got {signal!r}") from None
    if x.ndim not in (1, 2) or x.shape[0] == 0:
        raise ValueError(f"signal must have shape (n,) or (n, k) with n >= 1, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError("signal must be finite (NaN or inf found)")
    if x.ndim == 1:
        return float(np.max(np.abs(x)))
    return float(np.max(_magnitude(x))) if norm else np.max(np.abs(x), axis=0)


# ---------------------------------------------------------------------------------------------------
# residual oscillation


@dataclass(frozen=True)
class LimitCycle:
    """A residual oscillation at the end of a run (see `limit_cycle` for the definitions).

    Attributes
    ----------
    state : str
        ``"none"`` (no oscillation in the last window), ``"decaying"``,
        ``"sustained"`` or ``"growing"``.
    amplitude : float
        Half the peak-to-peak of the last window, mean removed (unit of the
        signal), as measured whatever the state.
    period_s : float or None
        Mean period from the zero crossings of the last window, s, as measured
        whatever the state; None when the window has fewer than two
        crossings in the same direction (a constant, a monotonic decay).
    mean : float
        Mean of the signal (not detrended) over the last window: the level
        the oscillation rides on.
    growth : float
        RMS of the last window over the RMS of the window before it (both
        mean removed); inf when the window before was exactly flat.
    cycles : float
        Periods spanned by the zero crossings counted in the last window,
        (crossings - 1) / 2 (a crossing counts from the first full swing on,
        so a window of p periods shows about p - 1 to p).
    window_s : float
        Length of each of the two windows, s.
    """

    state: str
    amplitude: float
    period_s: object
    mean: float
    growth: float
    cycles: float
    window_s: float

    @property
    def is_limit_cycle(self):
        """True for an oscillation that does not die out: state ``"sustained"`` or ``"growing"``."""
        return self.state in ("sustained", "growing")

    def as_dict(self, unit="rad"):
        """The JSON form: state, ``amplitude_<unit>``, period_s, mean, growth, cycles, window_s."""
        return {"state": self.state, f"amplitude_{unit}": self.amplitude, "period_s": self.period_s,
                f"mean_{unit}": self.mean, "growth": self.growth, "cycles": self.cycles, "window_s": self.window_s}


def _crossings(time, x, hysteresis):
    """Zero crossings of `x`, each counted once the signal has swung from beyond -h to beyond +h (or back).

    Returns the up-crossing and down-crossing times, each the linear interpolation of the last sign
    change of `x` before the swing completed.
    """
    up, down = [], []
    side = 0                 # -1 below -h, +1 above +h, 0 not yet either
    last_change = None       # index i with x[i], x[i + 1] on either side of (or at) zero
    for i in range(x.size):
        if i > 0 and (x[i - 1] <= 0 < x[i] or x[i - 1] >= 0 > x[i]):
            last_change = i - 1
        if x[i] > hysteresis and side <= 0 or x[i] < -hysteresis and side >= 0:
            new = 1 if x[i] > hysteresis else -1
            if side != 0 and last_change is not None:
                a, b = x[last_change], x[last_change + 1]
                crossing = time[last_change] + a / (a - b) * (time[last_change + 1] - time[last_change])
                (up if new > 0 else down).append(crossing)
            side = new
    return up, down


def _detrended(time, x, length):
    """`x` minus its centred moving average over `length` s, where that average is defined.

    The average is that of the piecewise-linear interpolant of the samples (trapezoidal integral), so
    uneven steps are handled; it is defined for t in [t[0] + length / 2, t[-1] - length / 2].
    Returns the times, the detrended samples and the original samples there.
    """
    integral = np.concatenate(([0.0], np.cumsum(np.diff(time) * (x[1:] + x[:-1]) / 2)))
    keep = (time >= time[0] + length / 2) & (time <= time[-1] - length / 2)
    if np.count_nonzero(keep) < 2:
        raise ValueError(f"detrend_s ({length:g} s) must be shorter than the run ({time[-1] - time[0]:g} s)")
    centre = time[keep]
    average = (np.interp(centre + length / 2, time, integral) - np.interp(centre - length / 2, time, integral)) / length
    return centre, x[keep] - average, x[keep]


def limit_cycle(t, signal, window_s=None, factor=1.5, min_cycles=2.0, min_amplitude=0.0, detrend_s=None):
    """Detect a residual oscillation that persists to the end of the run: amplitude, period, trend.

    The last `window_s` of the run (the *last window*) is compared with the
    `window_s` just before it (the *previous window*).

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times, s, strictly increasing.
    signal : array_like, shape (n,)
        One channel (an attitude error, a root moment); call once per axis.
    window_s : float, optional
        Length of each window, s; default a quarter of the run,
        ``(t[-1] - t[0]) / 4`` (of what `detrend_s` leaves of it).  The run
        must last at least two windows, each of at least three samples.
        Choose it to hold at least ``min_cycles + 1`` periods of the
        oscillation sought.
    factor : float
        Growth factor, > 1, separating the trends (default 1.5).
    min_cycles : float
        Periods the last window must show to count as oscillating, > 0
        (default 2).
    min_amplitude : float
        Amplitude at or below which the oscillation does not count, >= 0, in
        the unit of the signal: what the application can neglect (default 0;
        a round-off floor of 64 eps times the window's largest |value|
        always applies).  The amplitude and period are still measured and
        returned.
    detrend_s : float, optional
        When given, > 0, s: first subtract from the signal its centred moving
        average over `detrend_s` (the mean of its piecewise-linear
        interpolant over [t - detrend_s / 2, t + detrend_s / 2]), so that
        what is slower than `detrend_s` counts as trend: an oscillation of
        period P much shorter than `detrend_s` riding on a slower one (a
        flexible limit cycle on a rigid-body drift) is seen alone.  The
        average exists only from ``t[0] + detrend_s / 2`` to
        ``t[-1] - detrend_s / 2``, which then is the run the windows are
        taken from.  A sinusoid of period P keeps its zero crossings and is
        scaled by 1 - sinc(detrend_s / P) (sinc(u) = sin(pi u) / (pi u)):
        exactly 1 when detrend_s is a whole number of periods, within
        P / (pi detrend_s) of 1 otherwise; one of period P_slow is cut to
        about (pi detrend_s / P_slow)^2 / 6 of its amplitude.

    Returns
    -------
    LimitCycle
        With these definitions, x being the signal minus its mean over the
        window considered:

        - ``amplitude = (max x - min x) / 2`` over the last window (half the
          peak-to-peak; the sampled peaks, low by at most a fraction
          1 - cos(pi dt / period) of a sinusoid's amplitude);
        - zero crossings of x are counted with hysteresis: a crossing counts
          once x has swung from below -h to above +h (or back), with
          ``h = amplitude / 4``, so ripple near zero is not counted twice;
          its time is the linear interpolation of the last sign change;
        - ``period_s``: the mean spacing of successive up-crossings and of
          successive down-crossings (the two means averaged, so an offset
          of the mean shifts nothing), not an FFT peak: it is the period
          of the oscillation as it crosses its mean, resolved well below
          the sample time; of several superposed oscillations it is that
          of the largest (a slower one of larger amplitude hides a faster
          one from the crossings: see `detrend_s`);
        - ``growth``: RMS of x over the last window divided by RMS of x over
          the previous window (the RMS rather than the peak-to-peak: it is
          steadier for the irregular cycles of on/off thrusters);
        - ``state``: ``"none"`` when the amplitude is at or below the floor
          (`min_amplitude`, or round-off) or the last window shows fewer
          than `min_cycles` periods (a constant; a non-oscillating decay,
          whose mean-removed window crosses zero once; a drift slower than
          the window); otherwise ``"growing"`` when
          ``growth > factor``, ``"decaying"`` when ``growth < 1 / factor``,
          and ``"sustained"`` in between.  ``"sustained"`` and
          ``"growing"`` are limit cycles (`LimitCycle.is_limit_cycle`).  A lightly
          damped free oscillation decaying by less than the factor over one
          window is reported ``"sustained"``: over the run it has not died
          out; a longer window, or a smaller factor, tells it apart.

    Notes
    -----
    The detector sees a signal, not its cause: the steady response to a
    periodic disturbance is reported like a self-sustained (thruster or
    flexible) limit cycle, with the disturbance's period.  A slow drift
    across the last window is not an oscillation, but it widens the
    peak-to-peak that `amplitude` reports.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0.0, 200.0, 0.05)
    >>> limit_cycle(t, np.exp(-0.05 * t) * np.sin(t)).state
    'decaying'
    >>> limit_cycle(t, np.exp(-0.05 * t)).state
    'none'
    """
    time = _time(t, minimum=2)
    x = _signal("signal", signal, time.size, one_dimensional=True)
    level = x
    if detrend_s is not None:
        time, x, level = _detrended(time, x, _positive("detrend_s", detrend_s, "s"))
    duration = float(time[-1] - time[0]) if time.size else 0.0
    window = duration / 4 if window_s is None else _positive("window_s", window_s, "s")
    if 2 * window > duration * (1 + 1e-12):
        raise ValueError(f"window_s ({window:g} s) must be at most half the run ({duration:g} s"
                         + (f" once detrend_s ({detrend_s:g} s) is taken off" if detrend_s is not None else "")
                         + "): the last window is compared with the one before it")
    factor = _positive("factor", factor)
    if not factor > 1:
        raise ValueError(f"factor must be > 1, got {factor!r}")
    min_cycles = _positive("min_cycles", min_cycles)
    floor = _positive("min_amplitude", min_amplitude, allow_zero=True)
    end = time[-1]
    last = time >= end - window
    previous = (time >= end - 2 * window) & ~last
    if np.count_nonzero(last) < 3 or np.count_nonzero(previous) < 3:
        raise ValueError(f"window_s ({window:g} s) must hold at least three samples in each window")
    recent = x[last]
    mean = float(np.mean(level[last]))
    centred = recent - np.mean(recent)
    before = x[previous] - np.mean(x[previous])
    amplitude = float(np.ptp(centred) / 2)
    rms_last, rms_before = float(np.sqrt(np.mean(centred**2))), float(np.sqrt(np.mean(before**2)))
    growth = rms_last / rms_before if rms_before > 0 else (math.inf if rms_last > 0 else 1.0)
    round_off = amplitude <= _ROUND_OFF * float(np.max(np.abs(level[last])))
    up, down = ([], []) if round_off else _crossings(time[last], centred, amplitude / 4)
    cycles = max(0.0, (len(up) + len(down) - 1) / 2)
    spacings = [(c[-1] - c[0]) / (len(c) - 1) for c in (up, down) if len(c) >= 2]
    period = float(np.mean(spacings)) if spacings else None
    if round_off or amplitude <= floor or cycles < min_cycles:
        state = "none"
    else:
        state = "growing" if growth > factor else "decaying" if growth < 1 / factor else "sustained"
    return LimitCycle(state, amplitude, period, mean, growth, cycles, window)


# ---------------------------------------------------------------------------------------------------
# thrusters and propellant


@dataclass(frozen=True)
class FiringSummary:
    """What an on/off firing signal did (see `firing_summary`).

    Attributes
    ----------
    firings : int
        Number of firings (onsets).
    on_time_s : float
        Total time firing, s.
    duty_cycle : float
        on_time_s over the run's length, in [0, 1].
    impulse : float or None
        thrust x on_time_s (force unit x s) when a thrust was given.
    """

    firings: int
    on_time_s: float
    duty_cycle: float
    impulse: object = None


def firing_summary(firing_signal, dt, thrust=None):
    """Firings, on-time and duty cycle of a sampled on/off firing signal.

    Parameters
    ----------
    firing_signal : array_like, shape (n,)
        The firing command at each sample, held over the step that follows
        it (zero-order hold): 0 off, nonzero on; for a thruster pair
        -1 / +1 select the thruster (``firing`` of `PWPFModulator`,
        ``<name>_firing`` of `thruster_chain`).
    dt : float
        Sample step, s, > 0; the run lasts ``n dt``.
    thrust : float, optional
        Force of the thruster (each of a pair), >= 0: then ``impulse`` is
        ``thrust * on_time_s``, the impulse of an ideal thruster (no rise
        lag; `OnOffThruster.impulse` integrates its lag exactly).

    Returns
    -------
    FiringSummary
        ``firings``: the samples where the signal is nonzero and differs from
        the sample before (its rising edges; a switch straight from +1 to -1
        fires the other thruster of a pair and counts; the first sample
        counts when it is nonzero), as `OnOffThruster.firings` counts them
        when its minimum on-time does not exceed the step;
        ``on_time_s = dt * (samples nonzero)``;
        ``duty_cycle = on_time_s / (n dt)``.

    Examples
    --------
    >>> s = firing_summary([0, 1, 1, 0, 0, 1, -1, 0], 0.1, thrust=2.0)
    >>> s.firings, round(s.on_time_s, 12), round(s.duty_cycle, 12), round(s.impulse, 12)
    (3, 0.4, 0.5, 0.8)
    """
    try:
        firing = np.asarray(firing_signal, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"firing_signal must be an array of numbers, got {firing_signal!r}") from None
    if firing.ndim != 1 or firing.size == 0:
        raise ValueError(f"firing_signal must have shape (n,) with n >= 1, got shape {firing.shape}")
    if not np.all(np.isfinite(firing)):
        raise ValueError("firing_signal must be finite (NaN or inf found)")
    step = _positive("dt", dt, "s")
    level = np.sign(firing)
    on = level != 0
    onsets = on & np.concatenate(([True], level[1:] != level[:-1]))
    on_time = step * float(np.count_nonzero(on))
    impulse = None if thrust is None else _positive("thrust", thrust, allow_zero=True) * on_time
    return FiringSummary(firings=int(np.count_nonzero(onsets)), on_time_s=on_time,
                         duty_cycle=on_time / (step * firing.size), impulse=impulse)


def propellant_mass(total_impulse, specific_impulse_s, g0=STANDARD_GRAVITY):
    """Propellant mass that delivers `total_impulse` at specific impulse `specific_impulse_s`.

    m = I / (Isp g0): the specific impulse in seconds is the impulse per unit
    weight (at standard gravity) of propellant, so the exhaust velocity is
    Isp g0 and m = I / (Isp g0) in any consistent unit system.

    Parameters
    ----------
    total_impulse : float
        I, >= 0: N s for SI, lb s for US customary.
    specific_impulse_s : float
        Isp, s, > 0 (cold-gas nitrogen about 70 s, hydrazine monopropellant
        about 220 s).
    g0 : float
        Standard gravity in the length unit of `total_impulse`'s system:
        9.80665 m/s^2 (default, `STANDARD_GRAVITY`) for SI, giving kg;
        9.80665 / 0.3048 = 32.174 ft/s^2 (``statespace.units.US.standard_gravity``)
        for US customary, giving slug (lb s / (s ft/s^2) = lb s^2 / ft).

    Returns
    -------
    float
        m, kg (SI) or slug (US).

    Examples
    --------
    >>> from statespace.units import US
    >>> round(propellant_mass(1.0, 70.0, g0=US.standard_gravity), 8)    # 1 lb s at 70 s, slug
    0.00044401
    """
    impulse = _positive("total_impulse", total_impulse, allow_zero=True)
    isp = _positive("specific_impulse_s", specific_impulse_s, "s")
    gravity = _positive("g0", g0)
    return impulse / (isp * gravity)
