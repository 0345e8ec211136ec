"""Periodic forcing intensities f(t) as Fourier series (Frisch 1968, Eqs. 4.10-4.12).

    f(t) = a0 / 2 + sum_{k=1..K} [a_k cos(k Omega t) + b_k sin(k Omega t)],
    Omega = 2 pi / period

held as the complex coefficients c_k = (a_k - i b_k) / 2, k = 0..K
(c_0 = a0 / 2, the mean), so that f(t) = Re(c_0 + 2 sum c_k exp(i k Omega t)).
"""

__all__ = ["FourierSeries", "triangular_wave", "fourier_series_from_samples",
           "fourier_series_from_function"]

import math
from dataclasses import dataclass

import numpy as np

from .limits import MAX_HARMONICS
from .validation import count_at_least, positive_number


@dataclass(frozen=True)
class FourierSeries:
    """A periodic intensity truncated to harmonics 0..K.

    Attributes
    ----------
    period_s : float
        t2, the period (s).
    coefficients : ndarray of complex, shape (K + 1,)
        c_k as above; c_0 real (the mean).
    truncation : str
        How the coefficients were obtained and what the truncation means.
    """

    period_s: float
    coefficients: np.ndarray
    truncation: str = ""

    @property
    def harmonics(self):
        """K, the highest harmonic kept."""
        return self.coefficients.size - 1

    @property
    def fundamental_rad_s(self):
        """Omega = 2 pi / period (rad/s)."""
        return 2 * math.pi / self.period_s

    @property
    def cosine_coefficients(self):
        """a_k, k = 0..K (a_0 is twice the mean, as in the paper)."""
        return 2 * self.coefficients.real

    @property
    def sine_coefficients(self):
        """b_k, k = 0..K (b_0 = 0)."""
        return -2 * self.coefficients.imag

    def __call__(self, t):
        """The partial sum at times `t` (s), same shape as `t`."""
        t = np.asarray(t, float)
        k = np.arange(1, self.coefficients.size)
        phase = np.exp(1j * self.fundamental_rad_s * np.multiply.outer(t, k))
        return self.coefficients[0].real + 2 * (phase @ self.coefficients[1:]).real


def _check_positive(name, value):
    return positive_number(name, value)


def _check_harmonics(harmonics):
    return count_at_least("harmonics", harmonics, 1, "Fourier harmonics kept", maximum=MAX_HARMONICS)


def triangular_wave(peak, rise_time_s, period_s, harmonics=60):
    """Frisch's triangular intensity, in closed form.

    f rises linearly from 0 at t = 0 to `peak` at t1 = `rise_time_s`, falls
    linearly back to 0 at t2 = `period_s`, and repeats.

    Since f'' is a pair of impulses, J (delta(t) - delta(t - t1)) with
    J = peak t2 / (t1 (t2 - t1)), the coefficients are exactly

        c_0 = peak / 2,
        c_k = -J (1 - exp(-i k Omega t1)) / (t2 (k Omega)^2),

    which vanish for every k t1 / t2 that is an integer (every third
    harmonic when t1 = t2/3).  They fall as 1/k^2; the truncation error of
    the partial sum is at most sum_{k>K} 2|c_k| <= 4 J / (t2 Omega^2 K).

    Parameters
    ----------
    peak : float
        Peak intensity (force unit).
    rise_time_s : float
        t1, 0 < t1 < t2 (s).
    period_s : float
        t2 (s).
    harmonics : int
        K, highest harmonic kept.

    Returns
    -------
    FourierSeries
    """
    peak = _check_positive("peak", peak)
    t2 = _check_positive("period_s", period_s)
    t1 = _check_positive("rise_time_s", rise_time_s)
    if not t1 < t2:
        raise ValueError(f"rise_time_s must be in (0, period_s) = (0, {t2}), got {t1}")
    harmonics = _check_harmonics(harmonics)
    omega = 2 * math.pi / t2
    jump = peak * t2 / (t1 * (t2 - t1))
    k = np.arange(1, harmonics + 1)
    c = np.empty(harmonics + 1, complex)
    c[0] = peak / 2
    c[1:] = -jump * (1 - np.exp(-1j * k * omega * t1)) / (t2 * (k * omega)**2)
    bound = 4 * jump / (t2 * omega**2 * harmonics)
    return FourierSeries(t2, c, f"closed form, harmonics 0..{harmonics}; "
                                f"|f - partial sum| <= {bound:.3g}")


def fourier_series_from_samples(samples, period_s, harmonics=None):
    """Coefficients of a periodic intensity given as N equally spaced samples over one period.

    Samples at t = j period / N, j = 0..N-1.  The FFT gives the exact
    coefficients of the trigonometric interpolant; harmonics above N/2 are
    aliased into the kept ones, so keep K < N/2 (the default is the largest
    such K).
    """
    samples = np.asarray(samples, float)
    if samples.ndim != 1 or samples.size < 3 or not np.all(np.isfinite(samples)):
        raise ValueError("samples must be a 1-D array of at least 3 finite values")
    t2 = _check_positive("period_s", period_s)
    n = samples.size
    limit = (n - 1) // 2
    harmonics = limit if harmonics is None else _check_harmonics(harmonics)
    if harmonics > limit:
        raise ValueError(f"harmonics must be <= {limit} for {n} samples (Nyquist), got {harmonics}")
    c = np.fft.rfft(samples)[:harmonics + 1] / n
    return FourierSeries(t2, c, f"FFT of {n} samples, harmonics 0..{harmonics}; "
                                "coefficients of the trigonometric interpolant")


def fourier_series_from_function(function, period_s, harmonics=60, samples_per_harmonic=16):
    """Coefficients of a periodic intensity given as a callable f(t), t in s.

    The rectangle rule on a periodic function is spectrally accurate for
    smooth f; for f with kinks the coefficients converge as the sampling is
    refined (error falls as 1/N^2).  N = samples_per_harmonic * harmonics
    samples over one period.
    """
    t2 = _check_positive("period_s", period_s)
    harmonics = _check_harmonics(harmonics)
    n = max(int(samples_per_harmonic) * harmonics, 2 * harmonics + 1)
    t = np.arange(n) * t2 / n
    values = np.asarray([function(x) for x in t], float)
    series = fourier_series_from_samples(values, t2, harmonics)
    return FourierSeries(t2, series.coefficients,
                         f"rectangle-rule quadrature with {n} samples, harmonics 0..{harmonics}")
