"""controllers/slew.py: attitude command profiles and their spectra, against analytic cases.

Independent sources (no expected value comes from the code under test):

* the rest-to-rest kinematics by hand: t_a = v/a, t_c = theta/v - v/a, or
  t_a = sqrt(theta/a) with no coast (bang-coast-bang); tau = 2 v / a_max,
  t_c = theta/v - tau, or tau = sqrt(2 theta / a_max) (versine, mean
  acceleration a_max / 2), peak jerk pi a_max / tau;
* Gauss-Legendre quadrature of the sampled acceleration, segment by segment
  (numpy.polynomial.legendre), and a plain FFT of the finely sampled
  acceleration, for the Fourier transform magnitude;
* the zeros of 4 a sin(w t_a / 2) sin(w (t_a + t_c) / 2) / w by hand;
* the residual amplitude of an undamped mode q'' + w^2 q = a(t), integrated
  by scipy's solve_ivp.
"""

import math

import numpy as np
import pytest

from controllers.attitude import LinearController, discrete_controller, pd_controller
from controllers.slew import (BangCoastBang, Step, VersineSlew, make_profile, modal_excitation,
                              residual_vibration)

KINDS = (BangCoastBang, VersineSlew)


def test_step_is_the_angle_from_t0_on_and_its_spectrum_grows_as_w():
    p = Step(0.2, t0=3.0)
    assert p(2.999) == 0.0 and p(3.0) == 0.2 and p(1e6) == 0.2
    np.testing.assert_array_equal(p(np.array([0.0, 3.0, 4.0])), [0.0, 0.2, 0.2])
    assert p.rate(3.0) == 0.0 and p.acceleration(3.0) == 0.0
    np.testing.assert_allclose(p.spectrum([0.0, 1.0, 10.0]), [0.0, 0.2, 2.0], rtol=1e-15)
    # every mode is left ringing with the step's amplitude
    np.testing.assert_allclose(residual_vibration(p, [0.01, 1.0, 100.0]), 0.2, rtol=1e-15)


@pytest.mark.parametrize("angle, expected", [(0.3, (10.0, 290.0)), (-0.3, (10.0, 290.0)),
                                             (0.01, (10.0, 0.0)), (5e-3, (math.sqrt(50.0), 0.0))])
def test_bang_coast_bang_timing_and_peaks_by_hand(angle, expected):
    v, a = 1e-3, 1e-4                        # v^2 / a = 0.01 rad: below it, triangular
    p = BangCoastBang(angle, v, a, t0=2.0)
    ta, tc = expected
    assert p.pulse_s == pytest.approx(ta, rel=1e-14) and p.coast_s == pytest.approx(tc, abs=1e-12)
    assert p.duration_s == pytest.approx(2 * ta + tc, rel=1e-14)
    assert p.peak_rate == pytest.approx(min(v, a * ta), rel=1e-14) and p.peak_jerk == math.inf
    t = np.linspace(0.0, p.duration_s + 10.0, 100_001)
    assert p(p.duration_s + 2.0) == angle and p(1.999) == 0.0
    assert np.max(np.abs(p.rate(t))) == pytest.approx(p.peak_rate, rel=1e-3)
    assert np.max(np.abs(p.acceleration(t))) == a
    # the three phases: +a, 0, -a in the slew's direction
    s = math.copysign(1.0, angle)
    assert p.acceleration(2.0 + 0.5 * ta) == s * a
    assert p.acceleration(2.0 + 1.5 * ta + tc) == -s * a
    if tc:
        assert p.acceleration(2.0 + ta + 0.5 * tc) == 0.0
        assert p.rate(2.0 + ta + 0.5 * tc) == pytest.approx(s * v, rel=1e-14)
    # angle at the end of the acceleration phase: a ta^2 / 2
    assert p(2.0 + ta) == pytest.approx(s * a * ta**2 / 2, rel=1e-12)


@pytest.mark.parametrize("angle, expected", [(0.3, (20.0, 280.0)), (0.02, (20.0, 0.0)),
                                             (-5e-3, (10.0, 0.0))])
def test_versine_timing_and_peaks_by_hand(angle, expected):
    v, a = 1e-3, 1e-4                        # tau_v = 2 v / a = 20 s; below 2 v^2 / a = 0.02 rad, no coast
    p = VersineSlew(angle, v, a)
    tau, tc = expected
    assert p.pulse_s == pytest.approx(tau, rel=1e-14) and p.coast_s == pytest.approx(tc, abs=1e-12)
    assert p.peak_rate == pytest.approx(a * tau / 2, rel=1e-14)
    assert p.peak_jerk == pytest.approx(math.pi * a / tau, rel=1e-14)
    t = np.linspace(0.0, p.duration_s, 200_001)
    assert p(p.duration_s) == angle and p(1e9) == angle
    assert np.max(np.abs(p.rate(t))) == pytest.approx(p.peak_rate, rel=1e-9)
    assert np.max(np.abs(p.acceleration(t))) == pytest.approx(a, rel=1e-9)
    assert np.max(np.abs(p.jerk(t))) == pytest.approx(p.peak_jerk, rel=1e-9)
    s = math.copysign(1.0, angle)
    assert p.acceleration(tau / 2) == pytest.approx(s * a, rel=1e-14)   # the pulse's peak, 2 A


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("angle", [0.3, -0.01, 5e-3])
def test_derivatives_agree_and_the_smooth_profile_is_continuous(kind, angle):
    p = kind(angle, 1e-3, 1e-4, t0=1.0)
    t = np.linspace(0.0, p.duration_s + 5.0, 400_001)
    h = t[1] - t[0]
    # the rate is the derivative of the angle, the acceleration of the rate (central differences)
    theta, rate, acc = p(t), p.rate(t), p.acceleration(t)
    # (next to a jump of the acceleration a central difference is off by up to a h / 4)
    jump = p.peak_acceleration * h / 2 if kind is BangCoastBang else 0.0
    np.testing.assert_allclose(np.gradient(theta, h)[1:-1], rate[1:-1], atol=1e-6 * p.peak_rate + jump)
    np.testing.assert_allclose(np.cumsum((acc[1:] + acc[:-1]) / 2) * h, rate[1:], atol=2e-3 * p.peak_rate)
    # rest to rest, angle and rate continuous everywhere (largest sample to sample change ~ slope * h)
    assert theta[0] == 0 and rate[0] == 0 and theta[-1] == angle and rate[-1] == 0
    assert np.max(np.abs(np.diff(theta))) <= 1.01 * p.peak_rate * h
    assert np.max(np.abs(np.diff(rate))) <= 1.01 * p.peak_acceleration * h
    if kind is VersineSlew:
        # acceleration and jerk continuous: sample-to-sample changes bounded by the jerk and the snap
        assert np.max(np.abs(np.diff(acc))) <= 1.01 * p.peak_jerk * h
        snap = p.peak_jerk * 2 * math.pi / p.pulse_s
        assert np.max(np.abs(np.diff(p.jerk(t)))) <= 1.01 * snap * h
    else:
        # the bangs jump: by a_max into and out of the coast, by 2 a_max when there is none
        jump = p.peak_acceleration * (1 if p.coast_s else 2)
        assert np.max(np.abs(np.diff(acc))) == pytest.approx(jump)


def _quadrature_spectrum(p, omega, nodes=64):
    """|integral a(t) exp(-i w t) dt| by Gauss-Legendre on each smooth segment of the profile."""
    x, wts = np.polynomial.legendre.leggauss(nodes)
    edges = [p.t0, p.t0 + p.pulse_s, p.t0 + p.pulse_s + p.coast_s, p.t0 + p.duration_s]
    total = np.zeros(len(omega), complex)
    for lo, hi in zip(edges[:-1], edges[1:]):
        if hi <= lo:
            continue
        # 40 panels per segment keep each panel's phase w dt small at the highest frequency tested
        for a_, b_ in zip(np.linspace(lo, hi, 41)[:-1], np.linspace(lo, hi, 41)[1:]):
            t = (b_ - a_) / 2 * x + (a_ + b_) / 2
            # evaluate just inside the panel so the bangs' jumps are on the correct side
            acc = p.acceleration(np.clip(t, a_ + 1e-12 * (b_ - a_), b_ - 1e-12 * (b_ - a_)))
            total += (b_ - a_) / 2 * (np.exp(-1j * np.outer(omega, t)) * acc * wts).sum(axis=1)
    return np.abs(total)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("angle", [0.3, 5e-3])
def test_spectrum_against_quadrature_of_the_acceleration(kind, angle):
    p = kind(angle, 1e-3, 1e-4, t0=7.0)
    omega = np.linspace(0.0, 40 * p.bandwidth_rad_s, 801)
    # include the versine's removable 0/0 at w = 2 pi / tau
    omega = np.append(omega, [p.bandwidth_rad_s, p.bandwidth_rad_s * (1 + 1e-9)])
    closed = p.spectrum(omega)
    numeric = _quadrature_spectrum(p, omega)
    peak = closed.max()
    np.testing.assert_allclose(closed, numeric, atol=1e-6 * peak, rtol=0)


@pytest.mark.parametrize("kind", KINDS)
def test_spectrum_against_an_fft_of_the_sampled_acceleration(kind):
    p = kind(0.3, 1e-3, 1e-4)                       # pulses 10 or 20 s, coast 290 or 280 s
    h = 1e-3
    n = int(round(p.duration_s / h))
    assert abs(n * h - p.duration_s) < 1e-9
    t = np.arange(n + 1) * h
    acc = p.acceleration(t)
    # trapezoid: a jump counts half on each side (the samples at the jumps take the mean of both values)
    for edge in (p.pulse_s, p.pulse_s + p.coast_s):
        k = int(round(edge / h))
        acc[k] = 0.5 * (p.acceleration(edge - 1e-9) + p.acceleration(edge + 1e-9))
    acc[0] *= 0.5                                    # trapezoid ends, the last from the left: -a_max / 2
    acc[-1] = 0.5 * p.acceleration(p.duration_s - 1e-9)
    padded = 1 << 20
    spectrum = np.abs(np.fft.rfft(acc, padded)) * h
    omega = 2 * math.pi * np.fft.rfftfreq(padded, h)
    keep = omega < 20 * p.bandwidth_rad_s
    closed = p.spectrum(omega[keep])
    np.testing.assert_allclose(spectrum[keep], closed, atol=1e-6 * closed.max(), rtol=0)


@pytest.mark.parametrize("angle", [0.3, 0.01, 5e-3])
def test_bang_coast_bang_spectrum_zeros_by_hand(angle):
    p = BangCoastBang(angle, 1e-3, 1e-4)
    ta, tc = p.pulse_s, p.coast_s
    zeros = [2 * math.pi * k / ta for k in (1, 2, 3)] + [2 * math.pi * k / (ta + tc) for k in (1, 2, 5)]
    peak = 4 * 1e-4 / (2 * math.pi / p.duration_s)
    np.testing.assert_allclose(p.spectrum(zeros), 0.0, atol=1e-12 * peak)
    # and the closed form by hand in between
    w = np.linspace(1e-4, 3.0, 997)
    np.testing.assert_allclose(p.spectrum(w), 4e-4 * np.abs(np.sin(w * ta / 2) * np.sin(w * (ta + tc) / 2)) / w,
                               rtol=1e-12, atol=1e-15)
    # low frequency: the step's |theta| w
    assert p.spectrum(1e-7) == pytest.approx(abs(angle) * 1e-7, rel=1e-6)


def _envelope_slope(p, w_low):
    """log-log slope of the spectrum's envelope (the largest value over an octave) over one decade."""
    def envelope(w):
        return np.max(p.spectrum(np.linspace(w, 2 * w, 20_001)))
    return math.log10(envelope(10 * w_low) / envelope(w_low))


def test_smooth_spectrum_falls_as_w_cubed_and_bang_bang_as_w():
    bang, smooth = BangCoastBang(0.3, 1e-3, 1e-4), VersineSlew(0.3, 1e-3, 1e-4)
    for p, expected in ((bang, -1.0), (smooth, -3.0)):
        slope = _envelope_slope(p, 20 * p.bandwidth_rad_s)
        assert slope == pytest.approx(expected, abs=0.05)
    # so at a mode well above the bandwidth the smooth profile leaves orders of magnitude less
    w = 10.3                                       # rad/s, 33 times the smooth profile's 2 pi / tau
    assert residual_vibration(smooth, [w])[0] < 1e-3 * residual_vibration(bang, [w])[0]


@pytest.mark.parametrize("kind", KINDS)
def test_residual_vibration_of_an_undamped_mode(kind):
    from scipy.integrate import solve_ivp
    p = kind(0.01, 1e-3, 1e-4)
    w = 0.7
    edges = [0.0, p.pulse_s, p.pulse_s + p.coast_s, p.duration_s]
    y = np.zeros(2)
    for lo, hi in zip(edges[:-1], edges[1:]):
        if hi > lo:
            mid = (lo + hi) / 2
            s = solve_ivp(lambda t, y: [y[1], p.acceleration(t if t != hi else mid) - w**2 * y[0]], (lo, hi), y,
                          rtol=1e-11, atol=1e-14, method="DOP853")
            y = s.y[:, -1]
    amplitude = math.hypot(y[0], y[1] / w)
    assert amplitude == pytest.approx(residual_vibration(p, [w])[0], rel=1e-7)


def test_modal_excitation_and_the_profiles_as_a_reference():
    p = make_profile("smooth", 5e-3, 1e-5, 3e-9)
    modes = np.array([0.0, 0.00916, 0.0911, 0.183])
    np.testing.assert_array_equal(modal_excitation(p, modes), p.spectrum(modes))
    assert modal_excitation(p, modes)[0] == 0.0          # rest to rest: no net rate
    assert make_profile("step", 0.1).kind == "step" and make_profile("bang-coast-bang", 0.1, 1, 1).kind == \
        "bang-coast-bang"
    # usable as LinearController's reference: the error it sees is measurement - r(k dt)
    c = LinearController(discrete_controller(pd_controller(1.0, 0.1), 0.1), reference=p)
    out = [c.step(0.1, {"attitude": 0.0}) for _ in range(3)]
    assert all(math.isfinite(o["torque"]) for o in out)


@pytest.mark.parametrize("call, name", [
    (lambda: BangCoastBang(0.1, 0.0, 1.0), "max_rate"), (lambda: BangCoastBang(0.1, 1.0, -1.0), "max_acceleration"),
    (lambda: VersineSlew(math.nan, 1.0, 1.0), "angle"), (lambda: Step(0.1, t0=math.inf), "t0"),
    (lambda: make_profile("ramp", 0.1), "profile"), (lambda: modal_excitation(Step(1.0), [-1.0]), "modes_omega"),
    (lambda: residual_vibration(Step(1.0), [0.0]), "modes_omega")])
def test_bad_parameters_are_named(call, name):
    with pytest.raises(ValueError, match=name):
        call()


def test_docstring_examples():
    import doctest

    import controllers.slew
    assert doctest.testmod(controllers.slew).failed == 0
