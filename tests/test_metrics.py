"""controllers.metrics against analytic cases: a second-order step, sinusoids, pulse trains, propellant by hand."""

import doctest
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from controllers import metrics
from controllers.metrics import (firing_summary, limit_cycle, overshoot, peak_magnitude, propellant_mass,
                                 settling_time, steady_error)
from controllers.thrusters import OnOffThruster
from statespace.units import SI, US

ZETA, OMEGA = 0.5, 1.3          # damping ratio, natural frequency (rad/s) of the second-order step


def second_order_step(t, zeta=ZETA, omega=OMEGA):
    """Unit step response of w^2 / (s^2 + 2 zeta w s + w^2), closed form."""
    wd = omega * math.sqrt(1 - zeta**2)
    phi = math.acos(zeta)
    return 1 - np.exp(-zeta * omega * t) / math.sqrt(1 - zeta**2) * np.sin(wd * t + phi)


def exact_settling(band, zeta=ZETA, omega=OMEGA):
    """The last time |y - 1| = band, from the closed form (not from the code under test).

    The extrema of y are at t_k = k pi / wd, where |y - 1| = exp(-zeta w t_k) = Mp^k; after the last k
    with Mp^k > band the error falls through the band before the next zero of y - 1 at
    (pi (k + 1) - phi) / wd, never to reach it again (the next extremum is Mp^(k+1) < band).
    """
    wd = omega * math.sqrt(1 - zeta**2)
    phi = math.acos(zeta)
    mp = math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2))
    k = math.floor(math.log(band) / math.log(mp))
    assert mp**k > band > mp**(k + 1)
    error = lambda t: abs(second_order_step(np.array(t)) - 1) - band
    return brentq(error, k * math.pi / wd, ((k + 1) * math.pi - phi) / wd, xtol=1e-14)


# ---------------------------------------------------------------------------------------------------
# step response


def test_overshoot_of_a_second_order_step_is_the_textbook_value():
    t = np.arange(0.0, 30.0, 1e-3)
    expected = math.exp(-math.pi * ZETA / math.sqrt(1 - ZETA**2))        # 0.1630 for zeta 0.5
    # the sampled peak misses the true one (at pi / wd) by at most y'' dt^2 / 8
    assert overshoot(t, second_order_step(t), 1.0) == pytest.approx(expected, abs=1e-6)
    # a step of -2 from 0.5: the same relative overshoot, in the step's direction, in its unit
    response = 0.5 - 2.5 * second_order_step(t)
    assert overshoot(t, response, -2.0) == pytest.approx(2.5 * expected, abs=1e-5)


def test_overshoot_is_zero_without_one_and_per_axis_with_a_still_axis():
    t = np.linspace(0.0, 10.0, 1001)
    assert overshoot(t, 1 - np.exp(-t), 1.0) == 0.0          # a first-order step never passes its target
    y = np.column_stack([second_order_step(t), -0.5 * (1 - np.exp(-t)), 0.01 * np.sin(t)])
    value = overshoot(t, y, [1.0, -0.5, 0.0])
    assert value.shape == (3,)
    # zeta 0.5 overshoots (over 10 s: the peak at pi / wd = 2.79 s is inside), the first order does
    # not, and a still axis reports its largest excursion either way
    assert value[0] == pytest.approx(math.exp(-math.pi * ZETA / math.sqrt(1 - ZETA**2)), abs=1e-5)
    assert value[1] == 0.0
    assert value[2] == pytest.approx(0.01, rel=1e-4)


@pytest.mark.parametrize("dt", [1e-3, 1e-2, 0.05])
def test_two_percent_settling_time_of_a_second_order_step(dt):
    exact = exact_settling(0.02)
    # a fine grid of the closed form agrees with the root (independent check of the hand derivation)
    fine = np.arange(0.0, 20.0, 1e-5)
    assert fine[np.flatnonzero(np.abs(second_order_step(fine) - 1) > 0.02)[-1]] == pytest.approx(exact, abs=2e-5)
    t = np.arange(0.0, 30.0, dt)
    found = settling_time(t, second_order_step(t) - 1, 0.02)
    # linear interpolation of |e| across the band: second order in the step
    assert found == pytest.approx(exact, abs=max(2e-7, 0.1 * dt**2))
    # and never earlier than the last sample outside the band, nor past the first inside after it
    outside = np.flatnonzero(np.abs(second_order_step(t) - 1) > 0.02)[-1]
    assert t[outside] <= found <= t[outside + 1]


def test_settling_time_of_a_vector_error_uses_its_norm_and_counts_from_the_first_sample():
    t = np.arange(5.0, 35.0, 1e-3)               # the step at t = 5 s
    tau = t - 5.0
    direction = np.array([0.6, -0.8, 0.0])       # unit vector
    error = (second_order_step(tau) - 1)[:, None] * direction * 3.0
    # |e| = 3 |y - 1|: a band of 0.06 is the 2 % band of the unit response
    assert settling_time(t, error, 0.06) == pytest.approx(exact_settling(0.02), abs=1e-6)


def test_settling_time_none_when_the_band_holds_the_initial_error_and_inf_when_it_ends_outside():
    t = np.linspace(0.0, 10.0, 101)
    # a hold: the error starts inside the band (here it even stays there): no settling to speak of
    assert settling_time(t, 1e-3 * np.sin(t), 0.01) is None
    # starting inside and leaving it later is still no step to settle from
    assert settling_time(t, 0.02 * np.sin(t), 0.01) is None
    # ends outside: never settles
    assert settling_time(t, 1 + 0 * t, 0.5) == math.inf
    # the initial error on the band's edge is inside it
    assert settling_time(t, 0.5 * np.exp(-t), 0.5) is None


def test_steady_error_by_hand():
    t = np.arange(0.0, 10.0, 0.5)                     # 20 samples, the last at 9.5 s
    e = np.where(t >= 8.0, np.where(np.arange(t.size) % 2 == 0, 0.1, -0.3), 5.0)
    s = steady_error(t, e, 1.5)                       # samples at 8, 8.5, 9, 9.5: 0.1, -0.3, 0.1, -0.3
    assert s.samples == 4 and s.window_s == pytest.approx(1.5)
    assert s.mean == pytest.approx(0.2) and s.max == pytest.approx(0.3) and s.bias == pytest.approx(-0.1)
    vector = steady_error(t, np.column_stack([3 * np.ones_like(t), 4 * np.ones_like(t)]), 2.0)
    assert vector.mean == pytest.approx(5.0) and vector.max == pytest.approx(5.0)
    np.testing.assert_allclose(vector.bias, [3.0, 4.0])


def test_peak_magnitude():
    assert peak_magnitude([1.0, -3.0, 2.0]) == 3.0
    np.testing.assert_array_equal(peak_magnitude([[1.0, -3.0], [-2.0, 0.5]]), [2.0, 3.0])
    assert peak_magnitude([[1.0, -3.0], [-2.0, 0.5]], norm=True) == pytest.approx(math.sqrt(10.0))


# ---------------------------------------------------------------------------------------------------
# limit cycles


def test_a_constant_amplitude_sinusoid_is_a_sustained_limit_cycle_of_its_amplitude_and_period():
    amplitude, period = 3e-3, 7.3
    t = np.arange(0.0, 200.0, 0.01)
    lc = limit_cycle(t, 0.1 + amplitude * np.sin(2 * math.pi * t / period + 0.4))
    assert lc.state == "sustained" and lc.is_limit_cycle
    assert lc.amplitude == pytest.approx(amplitude, rel=1e-3)
    assert lc.period_s == pytest.approx(period, rel=1e-3)
    assert lc.mean == pytest.approx(0.1, abs=amplitude * 0.05)
    assert lc.growth == pytest.approx(1.0, abs=0.02)
    assert lc.window_s == pytest.approx(50.0, abs=0.01)
    assert 6 <= lc.cycles <= 7                         # 50 s / 7.3 s = 6.8 periods


def test_ripple_near_the_mean_does_not_count_as_crossings():
    # a 5 % ripple at 13 times the frequency crosses zero again near each main crossing; the
    # hysteresis counts each swing once, so the period stays that of the main oscillation
    t = np.arange(0.0, 120.0, 0.002)
    x = np.sin(2 * math.pi * t / 4.0) + 0.05 * np.sin(2 * math.pi * 13 * t / 4.0 + 1.0)
    lc = limit_cycle(t, x)
    assert lc.period_s == pytest.approx(4.0, rel=1e-3)
    assert lc.state == "sustained"


def test_a_decaying_sinusoid_is_not_a_limit_cycle():
    t = np.arange(0.0, 200.0, 0.01)
    sigma = 0.03                      # RMS ratio of consecutive 50 s windows: exp(-1.5) = 0.22
    lc = limit_cycle(t, np.exp(-sigma * t) * np.sin(2 * math.pi * t / 5.0))
    assert lc.state == "decaying" and not lc.is_limit_cycle
    assert lc.growth == pytest.approx(math.exp(-sigma * 50.0), rel=2e-2)
    assert lc.period_s == pytest.approx(5.0, rel=1e-3)      # zero crossings of a damped sine: exact spacing


@pytest.mark.parametrize("signal", [lambda t: np.exp(-t / 20.0), lambda t: 2.0 - np.exp(-t / 30.0),
                                    lambda t: (1 + t) * np.exp(-t / 10.0)])
def test_a_decay_without_oscillation_is_no_limit_cycle(signal):
    t = np.arange(0.0, 200.0, 0.05)
    lc = limit_cycle(t, signal(t))
    assert lc.state == "none" and not lc.is_limit_cycle
    assert lc.period_s is None


def test_a_growing_sinusoid_is_growing():
    t = np.arange(0.0, 160.0, 0.01)
    sigma = 0.02                     # windows of 40 s: growth exp(0.8) = 2.2
    lc = limit_cycle(t, 1e-4 * np.exp(sigma * t) * np.sin(2 * math.pi * t / 3.0))
    assert lc.state == "growing" and lc.is_limit_cycle
    assert lc.growth == pytest.approx(math.exp(sigma * 40.0), rel=2e-2)
    assert lc.period_s == pytest.approx(3.0, rel=1e-3)
    # the half peak-to-peak of the last window: the envelope near its end
    assert lc.amplitude == pytest.approx(1e-4 * math.exp(sigma * 160.0), rel=0.03)


def test_a_constant_is_none():
    t = np.arange(0.0, 100.0, 0.1)
    for value in (0.0, 0.1234567, -3e5):
        lc = limit_cycle(t, np.full(t.size, value))
        assert lc.state == "none" and lc.amplitude == 0.0 and lc.period_s is None
    # round-off on a constant is no oscillation either
    lc = limit_cycle(t, 0.3 + 1e-17 * np.sin(t))
    assert lc.state == "none"


def test_the_floor_the_factor_and_the_window():
    t = np.arange(0.0, 100.0, 0.01)
    x = 1e-3 * np.sin(2 * math.pi * t / 2.0)
    below = limit_cycle(t, x, min_amplitude=2e-3)
    assert below.state == "none"
    # still measured
    assert below.amplitude == pytest.approx(1e-3, rel=1e-3) and below.period_s == pytest.approx(2.0, rel=1e-3)
    # a window of 3.5 s holds 1.75 periods, fewer than the 2 asked
    short = limit_cycle(t, x, window_s=3.5)
    assert short.state == "none" and 0.75 <= short.cycles <= 1.75
    assert limit_cycle(t, x, window_s=3.5, min_cycles=0.5).state == "sustained"
    # growth 1.3 per window: sustained for the default factor, growing for a tighter one
    growing = np.exp(math.log(1.3) / 25.0 * t) * x
    assert limit_cycle(t, growing).state == "sustained"
    assert limit_cycle(t, growing, factor=1.2).state == "growing"


def test_detrending_finds_a_fast_cycle_riding_on_a_slow_swing():
    # a 2.9 s cycle of 4e-5 on a 700 s swing of 3e-4 (a flexible limit cycle on the first mode's swing)
    t = np.arange(0.0, 3000.0, 0.1)
    slow_amplitude, fast_amplitude = 3e-4, 4e-5
    x = slow_amplitude * np.sin(2 * math.pi * t / 700.0) + fast_amplitude * np.sin(2 * math.pi * t / 2.9 + 0.3)
    # the swing sets the crossings: under two of its periods in a 750 s window, no cycle
    assert limit_cycle(t, x).state == "none"
    # a moving average over 20 periods of the fast cycle (58 s) keeps it whole and cuts the swing to
    # (pi 58 / 700)^2 / 6 = 1.1 % of its amplitude (the documented bound)
    lc = limit_cycle(t, x, detrend_s=58.0)
    assert lc.state == "sustained"
    assert lc.period_s == pytest.approx(2.9, rel=1e-3)
    residual = (math.pi * 58.0 / 700.0)**2 / 6 * slow_amplitude
    assert fast_amplitude - 1e-3 * fast_amplitude <= lc.amplitude <= fast_amplitude + residual
    # the windows are those of the run the average leaves: 29 s off either end
    assert lc.window_s == pytest.approx((3000.0 - 0.1 - 58.0) / 4, abs=0.2)
    # and a sinusoid alone is kept whole when the average spans whole periods
    # (but for the sampled peaks, low by at most 1 - cos(pi dt / P) = 0.6 % at 0.1 s)
    alone = limit_cycle(t, fast_amplitude * np.sin(2 * math.pi * t / 2.9), detrend_s=29.0)
    assert fast_amplitude * math.cos(math.pi * 0.1 / 2.9) <= alone.amplitude <= fast_amplitude * (1 + 1e-9)
    fine = np.arange(0.0, 300.0, 0.001)
    alone = limit_cycle(fine, fast_amplitude * np.sin(2 * math.pi * fine / 2.9), detrend_s=29.0)
    assert alone.amplitude == pytest.approx(fast_amplitude, rel=1e-6)


@pytest.mark.parametrize("kwargs, message", [
    (dict(window_s=60.0), "at most half the run"),
    (dict(detrend_s=200.0), "shorter than the run"),
    (dict(window_s=0.0), "window_s"),
    (dict(factor=1.0), "factor must be > 1"),
    (dict(min_amplitude=-1.0), "min_amplitude"),
])
def test_limit_cycle_refuses_bad_options(kwargs, message):
    t = np.arange(0.0, 100.0, 0.1)
    with pytest.raises(ValueError, match=message):
        limit_cycle(t, np.sin(t), **kwargs)


def test_bad_arrays_are_refused_by_name():
    t = np.arange(0.0, 10.0, 1.0)
    with pytest.raises(ValueError, match="strictly increasing"):
        settling_time(t[::-1], t, 1.0)
    with pytest.raises(ValueError, match="error must have shape"):
        settling_time(t, t[:-1], 1.0)
    with pytest.raises(ValueError, match="finite"):
        settling_time(t, np.where(t > 5, np.nan, 1.0), 1.0)
    with pytest.raises(ValueError, match="band"):
        settling_time(t, t, 0.0)
    with pytest.raises(ValueError, match=r"shape \(n,\)"):
        limit_cycle(t, np.column_stack([t, t]))
    with pytest.raises(ValueError, match="one value per channel"):
        overshoot(t, np.column_stack([t, t]), [1.0, 2.0, 3.0])


# ---------------------------------------------------------------------------------------------------
# thrusters and propellant


def test_firings_of_a_hand_built_pulse_train():
    dt = 0.1
    # 10 pulses of 3 samples on, 7 off; then a pair switching straight from +1 to -1 (two firings)
    train = np.tile([1, 1, 1, 0, 0, 0, 0, 0, 0, 0], 10).astype(float)
    train = np.concatenate([train, [1, 1, -1, -1, -1, 0]])
    s = firing_summary(train, dt, thrust=0.5)
    assert s.firings == 12
    assert s.on_time_s == pytest.approx(dt * (30 + 5))
    assert s.duty_cycle == pytest.approx(35 / 106)
    assert s.impulse == pytest.approx(0.5 * 3.5)
    # one that starts on counts its first firing; all off: nothing
    assert firing_summary([1, 1, 0], dt).firings == 1
    quiet = firing_summary(np.zeros(50), dt)
    assert quiet.firings == 0 and quiet.on_time_s == 0.0 and quiet.duty_cycle == 0.0 and quiet.impulse is None


def test_firings_and_impulse_agree_with_the_on_off_thruster():
    dt = 0.1
    rng = np.random.default_rng(3)
    train = rng.choice([-1.0, 0.0, 0.0, 1.0], size=500)
    thruster = OnOffThruster(thrust=0.25, min_on_time_s=0.05, sample_time_s=dt)
    for value in train:
        thruster.step(dt, {"firing": value})
    s = firing_summary(train, dt, thrust=0.25)
    assert s.firings == thruster.firings
    assert s.impulse == pytest.approx(thruster.impulse, rel=1e-12)


def test_propellant_mass_by_hand():
    # SI: 70 N s at 70 s: 70 / (70 x 9.80665) = 0.1019716 kg
    assert propellant_mass(70.0, 70.0) == pytest.approx(1 / 9.80665, rel=1e-12)
    assert propellant_mass(0.0, 220.0) == 0.0
    # US: 1 lb s at 200 s is 1 / (200 x 32.17405) slug; the same propellant as 4.448222 N s in SI
    slug = propellant_mass(1.0, 200.0, g0=US.standard_gravity)
    assert slug == pytest.approx(1 / (200 * 32.174049), rel=1e-7)
    kg = propellant_mass(US.n_per_force, 200.0, g0=SI.standard_gravity)
    assert slug * US.kg_per_mass == pytest.approx(kg, rel=1e-12)
    for bad in (dict(total_impulse=-1.0, specific_impulse_s=70.0), dict(total_impulse=1.0, specific_impulse_s=0.0),
                dict(total_impulse=1.0, specific_impulse_s=70.0, g0=math.nan)):
        with pytest.raises(ValueError):
            propellant_mass(**bad)


def test_docstring_examples():
    assert doctest.testmod(metrics, optionflags=doctest.ELLIPSIS).failed == 0
