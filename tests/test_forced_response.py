"""Forced, damped response: Fourier forcing, loads, closed-form modal response.

Independent sources used here (no expected value comes from the code under
test):

* adaptive quadrature (scipy.integrate.quad) of the exact piecewise-linear
  triangular wave, split at its kink t1, for the Fourier coefficients;
* the exact wave itself, evaluated on a dense grid, for the partial sums;
* hand-written trigonometric polynomials, whose coefficients are known;
* the symmetry of the mode families (shared/docs/model.md, "Modes: two
  families") and the statics of a rigid body (a force off the centre is the
  same force at the centre plus a couple) for the generalized forces;
* an independent time integration (scipy.integrate.solve_ivp, DOP853) of the
  single modal ODE a'' + 2 zeta w a' + w^2 a = P f(t), with the exact
  piecewise-linear wave, for the steady state and the response from rest;
* the hand formula for resonant amplification |a| = P |2 c_1| / (2 zeta w^2);
* Newton's second law for the rigid body, q(t) = int_0^t (t - s) f(s) ds,
  evaluated exactly at whole periods, and its asymptote F_mean t^2 / 2.
"""

import math
import re

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

from statespace import Satellite, natural_modes, rigid_body_modes
from statespace.forced_response import PeriodicResponse, check_damping
from statespace.forcing import (FourierSeries, fourier_series_from_function,
                                fourier_series_from_samples, triangular_wave)
from statespace.loads import ForceDistribution


# ---------------------------------------------------------------------------
# independent references
# ---------------------------------------------------------------------------

def exact_wave(t, peak, t1, t2):
    """The triangular wave itself: 0 -> peak linearly on [0, t1], back to 0 on [t1, t2]."""
    s = np.mod(np.asarray(t, float), t2)
    return np.where(s < t1, peak * s / t1, peak * (t2 - s) / (t2 - t1))


def quad_coefficients(peak, t1, t2, harmonics):
    """c_k = (1/t2) int_0^t2 f(t) exp(-i k Omega t) dt by adaptive quadrature, split at t1.

    On each piece f is linear, so the integrand is smooth and quad converges
    to round-off.
    """
    omega = 2 * math.pi / t2
    rise = lambda t: peak * t / t1                      # noqa: E731
    fall = lambda t: peak * (t2 - t) / (t2 - t1)        # noqa: E731
    out = np.empty(harmonics + 1, complex)
    for k in range(harmonics + 1):
        re_, im_ = 0.0, 0.0
        for f, a, b in ((rise, 0.0, t1), (fall, t1, t2)):
            re_ += quad(lambda t: f(t) * math.cos(k * omega * t), a, b,
                        epsabs=1e-14 * peak * t2, epsrel=1e-12, limit=200)[0]
            im_ -= quad(lambda t: f(t) * math.sin(k * omega * t), a, b,
                        epsabs=1e-14 * peak * t2, epsrel=1e-12, limit=200)[0]
        out[k] = complex(re_, im_) / t2
    return out


def stated_bound(series):
    """The number after '<=' in `FourierSeries.truncation`."""
    match = re.search(r"<=\s*([0-9.eE+-]+)", series.truncation)
    assert match, series.truncation
    return float(match.group(1))


ATS_D = Satellite.ats_d()
MODES = natural_modes(ATS_D, 10)
RIGID = rigid_body_modes(ATS_D)


# ---------------------------------------------------------------------------
# triangular wave: closed form vs quadrature
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("peak, t2, ratio", [(1.0, 1.0, 1 / 3), (1e-6, 68.97, 1 / 3),
                                             (2.5, 7.0, 0.2), (1e-6, 686.2, 0.2)])
def test_triangular_wave_coefficients_match_quadrature(peak, t2, ratio):
    """Source: adaptive quadrature of the exact wave (split at t1), harmonics 0..20."""
    t1 = ratio * t2
    series = triangular_wave(peak, t1, t2, harmonics=20)
    reference = quad_coefficients(peak, t1, t2, 20)
    assert series.coefficients.shape == (21,)
    assert series.period_s == t2
    np.testing.assert_allclose(series.coefficients, reference, rtol=0, atol=1e-10 * peak)
    # also the cosine/sine form of the paper: a_k = (2/t2) int f cos, b_k = (2/t2) int f sin
    np.testing.assert_allclose(series.cosine_coefficients, 2 * reference.real, rtol=0, atol=2e-10 * peak)
    np.testing.assert_allclose(series.sine_coefficients, -2 * reference.imag, rtol=0, atol=2e-10 * peak)
    # the mean is peak / 2 (area of the triangle over the period)
    assert series.coefficients[0] == pytest.approx(peak / 2, rel=1e-14)


def test_every_third_harmonic_vanishes_for_rise_time_a_third():
    """Source: quadrature; analytically c_k ~ 1 - exp(-2 pi i k/3) = 0 for k = 3m (model.md)."""
    peak, t2 = 1.0, 3.0
    series = triangular_wave(peak, t2 / 3, t2, harmonics=30)
    reference = quad_coefficients(peak, t2 / 3, t2, 30)
    k = np.arange(31)
    third = (k % 3 == 0) & (k > 0)
    assert np.all(np.abs(reference[third]) < 1e-12 * peak)
    assert np.all(np.abs(series.coefficients[third]) < 1e-14 * peak)
    # and the others do not vanish: they fall as 1/k^2, no faster
    others = (k % 3 != 0)
    assert np.all(np.abs(series.coefficients[others]) * k[others]**2 > 0.1 * peak)
    # for another ratio (t1 = 0.2 t2) the third harmonic does not vanish, every fifth does
    other = triangular_wave(peak, 0.2 * t2, t2, harmonics=30)
    assert abs(other.coefficients[3]) > 1e-3 * peak
    assert np.all(np.abs(other.coefficients[5::5]) < 1e-14 * peak)


@pytest.mark.parametrize("ratio", [1 / 3, 0.2])
def test_partial_sums_converge_to_the_wave(ratio):
    """Source: the exact piecewise-linear wave on a dense grid (kinks included).

    The bound: |c_k| <= 2 J / (t2 (k Omega)^2) with J = peak t2 / (t1 (t2 - t1))
    (|1 - e^{i phi}| <= 2), and sum_{k>K} 1/k^2 <= 1/K, so
    |f - S_K| <= 4 J / (t2 Omega^2 K), derived here by hand.
    """
    peak, t2 = 1.0, 10.0
    t1 = ratio * t2
    t = np.union1d(np.linspace(0.0, t2, 20001), [t1])
    f = exact_wave(t, peak, t1, t2)
    omega = 2 * math.pi / t2
    jump = peak * t2 / (t1 * (t2 - t1))
    errors = []
    for K in (10, 40, 160):
        series = triangular_wave(peak, t1, t2, harmonics=K)
        error = np.max(np.abs(series(t) - f))
        hand_bound = 4 * jump / (t2 * omega**2 * K)
        assert error < hand_bound
        assert error < stated_bound(series)
        errors.append(error)
    # the error falls like 1/K (kinks): a factor of 4 in K gives at least ~3x
    assert errors[1] < errors[0] / 3
    assert errors[2] < errors[1] / 3


# ---------------------------------------------------------------------------
# Fourier series from samples / from a function
# ---------------------------------------------------------------------------

def trig_polynomial(t, t2):
    """0.3 + cos(Omega t) + 0.5 sin(3 Omega t): c_0 = 0.3, c_1 = 1/2, c_3 = -i/4."""
    omega = 2 * math.pi / t2
    return 0.3 + np.cos(omega * t) + 0.5 * np.sin(3 * omega * t)


TRIG_COEFFICIENTS = np.array([0.3, 0.5, 0.0, -0.25j, 0.0, 0.0, 0.0])


def test_from_samples_reproduces_a_trig_polynomial_exactly():
    """Source: the hand-known coefficients of 0.3 + cos + 0.5 sin 3."""
    t2, n = 5.0, 16
    samples = trig_polynomial(np.arange(n) * t2 / n, t2)
    series = fourier_series_from_samples(samples, t2)
    assert series.harmonics == 7                      # (16 - 1) // 2
    np.testing.assert_allclose(series.coefficients, np.pad(TRIG_COEFFICIENTS, (0, 1)), rtol=0, atol=1e-14)
    t = np.linspace(-3.0, 11.0, 777)
    np.testing.assert_allclose(series(t), trig_polynomial(t, t2), rtol=0, atol=1e-13)
    # fewer harmonics asked: the first ones
    short = fourier_series_from_samples(samples, t2, harmonics=3)
    np.testing.assert_allclose(short.coefficients, TRIG_COEFFICIENTS[:4], rtol=0, atol=1e-14)


def test_from_function_reproduces_a_trig_polynomial_exactly():
    """Source: the hand-known coefficients of 0.3 + cos + 0.5 sin 3."""
    t2 = 2.5
    series = fourier_series_from_function(lambda t: trig_polynomial(t, t2), t2, harmonics=6)
    np.testing.assert_allclose(series.coefficients, TRIG_COEFFICIENTS, rtol=0, atol=1e-14)
    assert series.period_s == t2


def test_from_function_converges_on_the_triangular_wave():
    """Source: quadrature coefficients of the exact wave; rectangle rule error ~ 1/N^2."""
    peak, t2, t1 = 1.0, 4.0, 4.0 / 3
    reference = quad_coefficients(peak, t1, t2, 20)
    errors = []
    for per in (8, 32, 128):
        series = fourier_series_from_function(lambda t: float(exact_wave(t, peak, t1, t2)), t2,
                                              harmonics=20, samples_per_harmonic=per)
        errors.append(np.max(np.abs(series.coefficients - reference)))
    assert errors[1] < errors[0] / 10            # 1/N^2: 16x per 4x in N
    assert errors[2] < errors[1] / 10
    assert errors[2] < 1e-5 * peak


def test_fourier_bad_input():
    samples = np.ones(16)
    fourier_series_from_samples(samples, 1.0, harmonics=7)          # Nyquist limit: fine
    with pytest.raises(ValueError, match="harmonics"):
        fourier_series_from_samples(samples, 1.0, harmonics=8)      # above Nyquist
    for period in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="period"):
            fourier_series_from_samples(samples, period)
        with pytest.raises(ValueError, match="period"):
            fourier_series_from_function(math.cos, period)
        with pytest.raises(ValueError, match="period"):
            triangular_wave(1.0, 0.1, period)
    with pytest.raises(ValueError):
        fourier_series_from_samples(np.ones((4, 4)), 1.0)
    with pytest.raises(ValueError):
        fourier_series_from_samples([1.0, np.nan, 2.0, 3.0], 1.0)
    with pytest.raises(ValueError, match="harmonics"):
        fourier_series_from_function(math.cos, 1.0, harmonics=0)


# ---------------------------------------------------------------------------
# loads: generalized forces
# ---------------------------------------------------------------------------

def general_distribution():
    tip = ATS_D.body_radius + ATS_D.boom_length
    return ForceDistribution((3.0, -50.0, 100.0, tip, 0.7, -tip), (1.0, -0.4, 2.0, 0.3, 0.9, -1.1),
                             couple=1.7)


def test_symmetric_and_antisymmetric_parts_add_up_and_separate():
    """Source: symmetry of the two mode families (model.md, "Modes: two families").

    A load symmetric about the centre does no work on a point-reflected
    (antisymmetric) shape, and vice versa; the two parts sum to the load.
    """
    load = general_distribution()
    for modes in (MODES, RIGID):
        whole = load.generalized_forces(modes)
        sym = load.symmetric_part().generalized_forces(modes)
        anti = load.antisymmetric_part().generalized_forces(modes)
        scale = np.max(np.abs(whole))
        assert scale > 0
        np.testing.assert_allclose(sym + anti, whole, rtol=0, atol=1e-14 * scale)
        is_sym = np.isin(modes.family, ["symmetric", "translation"])
        assert np.all(np.abs(sym[~is_sym]) <= 1e-14 * scale)
        assert np.all(np.abs(anti[is_sym]) <= 1e-14 * scale)
        # and neither part is trivially zero where it should act
        assert np.all(np.abs(sym[is_sym]) > 1e-6 * scale)
        assert np.all(np.abs(anti[~is_sym]) > 1e-6 * scale)


@pytest.mark.parametrize("boom, sign", [(1, 1.0), (2, -1.0)])
def test_force_at_boom_root_is_force_at_centre_plus_couple(boom, sign):
    """Source: rigid-body statics (model.md, "The ATS-D problem"): a force F on the
    body at u = +-R equals F at the centre of mass plus a couple +-F R."""
    force, r = 1e-6, ATS_D.body_radius
    root = ForceDistribution.at_boom_root(ATS_D, force, boom=boom)
    equivalent = ForceDistribution.point(0.0, force) + ForceDistribution.couple_about_centre(sign * force * r)
    for modes in (MODES, RIGID):
        a, b = root.generalized_forces(modes), equivalent.generalized_forces(modes)
        np.testing.assert_allclose(a, b, rtol=1e-13, atol=1e-16 * np.max(np.abs(a)))
    # hand values on the rigid-body modes: w = 1/sqrt(M) and w = u/sqrt(J)
    np.testing.assert_allclose(root.generalized_forces(RIGID),
                               [force / math.sqrt(ATS_D.total_mass),
                                sign * force * r / math.sqrt(ATS_D.total_inertia)], rtol=1e-13)
    assert root.resultant_force == force
    assert root.resultant_moment == pytest.approx(sign * force * r, rel=1e-15)


def test_couple_equals_a_force_pair_on_the_body():
    """Source: rigid-body statics: a couple C on the (rigid) body is the pair
    +-C/(2d) at u = +-d, |d| < R, for every mode."""
    c, d = 0.37, 0.5 * ATS_D.body_radius
    couple = ForceDistribution.couple_about_centre(c)
    pair = ForceDistribution((d, -d), (c / (2 * d), -c / (2 * d)))
    for modes in (MODES, RIGID):
        a, b = couple.generalized_forces(modes), pair.generalized_forces(modes)
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-15 * np.max(np.abs(a)))


# ---------------------------------------------------------------------------
# closed-form modal response vs direct integration
# ---------------------------------------------------------------------------

def integrate_modal_ode(omega, zeta, p, peak, t1, t2, periods, sample_times, amplitude):
    """a'' + 2 zeta w a' + w^2 a = p f(t) from rest, f the exact triangular wave.

    Integrated piece by piece (f is linear on each piece, so the right-hand
    side is smooth inside each call and the kinks are segment ends).
    Returns a at `sample_times` (sorted, away from kinks, within the span).
    """
    sample_times = np.asarray(sample_times, float)
    out = np.full(sample_times.size, np.nan)
    y = np.zeros(2)
    atol = 1e-12 * amplitude

    def rhs(t, state, slope, intercept):
        return [state[1], p * (intercept + slope * t) - 2 * zeta * omega * state[1] - omega**2 * state[0]]

    for j in range(periods):
        start = j * t2
        pieces = ((start, start + t1, peak / t1, -peak * start / t1),
                  (start + t1, start + t2, -peak / (t2 - t1), peak * (start + t2) / (t2 - t1)))
        for s0, s1, slope, intercept in pieces:
            inside = (sample_times >= s0) & (sample_times < s1)
            sol = solve_ivp(rhs, (s0, s1), y, method="DOP853", rtol=1e-10, atol=atol,
                            args=(slope, intercept), dense_output=bool(np.any(inside)))
            assert sol.success
            if np.any(inside):
                out[inside] = sol.sol(sample_times[inside])[0]
            y = sol.y[:, -1]
    assert np.all(np.isfinite(out))
    return out


@pytest.mark.parametrize("zeta", [1e-3, 1e-2])
@pytest.mark.parametrize("index", [0, 1])
def test_steady_state_and_from_rest_match_direct_integration(index, zeta):
    """Source: independent DOP853 integration of the modal ODE with the exact wave.

    ATS-D mode 1 (symmetric) and 2 (antisymmetric), each driven at its own
    natural period by the paper's thruster, triangular_wave(1e-6, T/3, T).
    The integration runs from rest for an integer number of periods until the
    transient exp(-zeta w t) < 1e-4; the closed-form steady state must then
    agree over the last period.  The from-rest closed form must agree with the
    same integration at early times.
    """
    peak = 1e-6
    omega = float(MODES.omega_rad_s[index])
    t2 = 2 * math.pi / omega
    t1 = t2 / 3
    load = ForceDistribution.at_boom_root(ATS_D, 1.0)
    # P = int F w_n = 1 * w_n(u = R): the mode's displacement at the boom root
    p = float(MODES.boom_displacement([0.0])[index, 0])
    # hand estimate of the resonant amplitude, |c_1| of the wave by quadrature
    c1 = quad_coefficients(peak, t1, t2, 1)[1]
    amplitude = abs(p) * 2 * abs(c1) / (2 * zeta * omega**2)

    periods = math.ceil(9.5 / (zeta * omega) / t2) + 1
    assert math.exp(-zeta * omega * (periods - 1) * t2) < 1e-4
    last = (periods - 1 + (np.arange(600) + 0.5) / 600) * t2
    early = np.array([0.05, 0.25, 0.5, 0.9, 1.7, 3.2, 10.45]) * t2
    times = np.concatenate([early, last])
    numeric = integrate_modal_ode(omega, zeta, p, peak, t1, t2, periods, times, amplitude)

    forcing = triangular_wave(peak, t1, t2)
    response = PeriodicResponse(MODES, load, forcing, zeta)
    steady = response.modal_coordinates(last)[index]
    numeric_last = numeric[early.size:]
    peak_numeric = np.max(np.abs(numeric_last))
    peak_closed = np.max(np.abs(steady))
    # sanity of the hand estimate (off-resonant harmonics add a few zeta)
    assert peak_numeric == pytest.approx(amplitude, rel=5 * zeta)
    assert peak_closed == pytest.approx(peak_numeric, rel=1e-3)
    # the whole waveform, not only its peak (transient residue exp(-9.5) ~ 7.5e-5)
    assert np.max(np.abs(steady - numeric_last)) < 2e-4 * peak_numeric

    from_rest = response.modal_coordinates(early, from_rest=True)[index]
    np.testing.assert_allclose(from_rest, numeric[:early.size], rtol=0, atol=1e-3 * peak_numeric)
    # the from-rest closed form carries the exact decaying transient: over the
    # last period it matches the integration far better than the steady state
    late = response.modal_coordinates(last, from_rest=True)[index]
    assert np.max(np.abs(late - numeric_last)) < 1e-6 * peak_numeric


def test_resonant_amplification_hand_formula():
    """Source: the hand formula at resonance, H(w_n) = 1 / (2 i zeta w_n^2):
    a pure harmonic f = Re(2 c_1 e^{i w_n t}) gives a = Re(A e^{i w_n t}),
    A = P 2 c_1 / (2 i zeta w_n^2), so |a| = P |2 c_1| / (2 zeta w_n^2)."""
    zeta, c1 = 1e-3, 0.3 - 0.2j
    load = ForceDistribution.at_boom_root(ATS_D, 1.0)
    p_all = MODES.boom_displacement([0.0])[:, 0]
    for i in range(len(MODES)):
        w = float(MODES.omega_rad_s[i])
        t2 = float(MODES.period_s[i])
        forcing = FourierSeries(t2, np.array([0.0, c1]))
        response = PeriodicResponse(MODES, load, forcing, zeta)
        # a(t) = Re(A e^{i w t}): Re A = a(0), Im A = -a(T/4)
        a0, aq = response.modal_coordinates([0.0, t2 / 4])[i]
        A = complex(a0, -aq)
        expected = p_all[i] * 2 * c1 / (2j * zeta * w**2)
        assert abs(A) == pytest.approx(abs(p_all[i]) * 2 * abs(c1) / (2 * zeta * w**2), rel=1e-12)
        assert abs(A - expected) <= 1e-12 * abs(expected)


def test_rigid_body_motion_from_rest():
    """Source: Newton's second law for the rigid satellite.

    With f from rest, q(t) = int_0^t (t - s) f(s) ds; at whole periods
    q(N T) = T I0 N (N + 1) / 2 - N I1, I0 = int_0^T f, I1 = int_0^T s f (by
    quadrature).  Translation = F q / M_total, rotation = F R q / J_total.
    For t >> T this approaches F_mean t^2 / 2 (F_mean = peak / 2).
    """
    peak, t2 = 1e-6, 68.97
    t1 = t2 / 3
    load = ForceDistribution.at_boom_root(ATS_D, 1.0)
    response = PeriodicResponse(MODES, load, triangular_wave(peak, t1, t2), 1e-3)
    m, j, r = ATS_D.total_mass, ATS_D.total_inertia, ATS_D.body_radius
    f = lambda s: float(exact_wave(s, peak, t1, t2))   # noqa: E731
    i0 = quad(f, 0, t1)[0] + quad(f, t1, t2)[0]
    i1 = quad(lambda s: s * f(s), 0, t1)[0] + quad(lambda s: s * f(s), t1, t2)[0]
    whole = np.array([1, 2, 5, 37])
    q = t2 * i0 * whole * (whole + 1) / 2 - whole * i1
    translation, rotation = response.rigid_body_motion(whole * t2)
    np.testing.assert_allclose(translation, q / m, rtol=1e-6)   # limited by the 60-harmonic series
    np.testing.assert_allclose(rotation, r * q / j, rtol=1e-6)

    # asymptote for t >> T
    t = np.array([2000.0, 5000.5]) * t2
    translation, rotation = response.rigid_body_motion(t)
    mean = peak / 2
    np.testing.assert_allclose(translation, mean / m * t**2 / 2, rtol=1e-3)
    np.testing.assert_allclose(rotation, mean * r / j * t**2 / 2, rtol=1e-3)


# ---------------------------------------------------------------------------
# bad input
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("zeta", [-0.1, -1e-12, 1.0, 1.5, float("nan"), float("inf"),
                                  np.full(3, 1e-3), np.full((10, 1), 1e-3),
                                  np.r_[np.full(9, 1e-3), -1e-3]])
def test_bad_damping_raises_naming_zeta(zeta):
    load = ForceDistribution.at_boom_root(ATS_D, 1.0)
    forcing = triangular_wave(1e-6, 10.0, 30.0)
    with pytest.raises(ValueError, match="zeta"):
        PeriodicResponse(MODES, load, forcing, zeta)
    with pytest.raises(ValueError, match="zeta"):
        check_damping(zeta, 10)


def test_good_damping_accepted():
    assert check_damping(0.0, 3).tolist() == [0.0, 0.0, 0.0]
    assert check_damping([0.1, 0.2], 2).tolist() == [0.1, 0.2]


@pytest.mark.parametrize("rise", [30.0, 31.0, 0.0, -1.0])
def test_bad_rise_time_raises(rise):
    with pytest.raises(ValueError, match="rise_time"):
        triangular_wave(1e-6, rise, 30.0)
