"""Damped response of the modal model to a periodic load (Frisch 1968, section 4).

With viscous damping proportional to mass every mode decouples:

    a_n'' + 2 zeta_n w_n a_n' + w_n^2 a_n = P_n f(t),   P_n = integral F w_n,

for mass-normalized shapes w_n.  With f(t) = Re(c_0 + 2 sum c_k exp(i k Omega t)),
the steady state is, in closed form (the paper's Eq. 4.22),

    a_n(t) = P_n Re(c_0 H_n(0) + 2 sum c_k H_n(k Omega) exp(i k Omega t)),
    H_n(w) = 1 / (w_n^2 - w^2 + 2 i zeta_n w_n w),

and the response from rest adds the free vibration that cancels the steady
state's displacement and velocity at t = 0 (the paper's Eq. 4.17).
Displacement is sum a_n w_n(u), bending moment EI sum a_n w_n''(u).  The
rigid-body modes (w = 0) are reported apart: the mean force drifts them
quadratically, and they carry no bending moment.
"""

__all__ = ["PeriodicResponse", "periodic_response", "check_damping"]

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

from .modes import rigid_body_modes


def check_damping(zeta, count):
    """Viscous modal damping ratios as an array of shape (count,), each in [0, 1).

    `zeta` is one number for all modes or one per mode.
    """
    accepted = "a number in [0, 1) (viscous modal damping ratio) or one per mode"
    if zeta is None or isinstance(zeta, (str, bytes, bool)):
        raise ValueError(f"zeta must be {accepted}, got {zeta!r}")
    try:
        values = np.asarray(zeta, float)
    except (TypeError, ValueError):
        raise ValueError(f"zeta must be {accepted}, got {zeta!r}") from None
    bad = ~np.isfinite(values) | (values < 0) | (values >= 1)
    if np.any(bad):
        raise ValueError(f"zeta must be in [0, 1) (viscous modal damping ratio), got {float(values[bad].flat[0])!r}")
    if values.ndim == 0:
        values = np.full(count, float(values))
    if values.shape != (count,):
        raise ValueError(f"zeta must be a number or have shape ({count},), got shape {values.shape}")
    return values


@dataclass(frozen=True)
class PeakMoment:
    """Where and when a bending moment peaks over one period.

    Attributes
    ----------
    moment : float
        |M| at the peak (force * length).
    signed_moment : float
        M at the peak.
    boom : int
        1 or 2.
    z : float
        Distance of the peak from the boom root (length).
    t_s : float
        Time of the peak within the period (s).
    """

    moment: float
    signed_moment: float
    boom: int
    z: float
    t_s: float


class PeriodicResponse:
    """Steady-state and from-rest response of a set of modes to a periodic load.

    Parameters
    ----------
    modes : NaturalModes
        Flexible modes (mass-normalized).
    load : ForceDistribution
        Load per unit intensity.
    forcing : FourierSeries
        Intensity f(t).
    zeta : float or array_like, shape (N,)
        Viscous modal damping ratios, in [0, 1).
    """

    def __init__(self, modes, load, forcing, zeta):
        if np.any(modes.lambda_L0 <= 0):
            raise ValueError("modes must be flexible modes; rigid-body motion is reported apart")
        self.modes = modes
        self.load = load
        self.forcing = forcing
        self.zeta = check_damping(zeta, len(modes))
        self.generalized_forces = load.generalized_forces(modes)
        w = modes.omega_rad_s[:, None]
        k = np.arange(forcing.coefficients.size)
        nu = k * forcing.fundamental_rad_s
        denominator = w**2 - nu**2 + 2j * self.zeta[:, None] * w * nu
        if np.any(denominator == 0):
            raise ValueError("an undamped mode (zeta = 0) is driven exactly at its natural frequency")
        weights = np.where(k == 0, 1.0, 2.0)
        # complex harmonic amplitudes of each modal coordinate, shape (N, K + 1)
        self.harmonic_amplitudes = (self.generalized_forces[:, None] * weights
                                    * forcing.coefficients / denominator)
        self._nu = nu

    # -- modal coordinates --------------------------------------------------
    def modal_coordinates(self, t, from_rest=False):
        """a_n(t), shape (N, len(t)): the steady state, or the response from rest."""
        t = np.atleast_1d(np.asarray(t, float))
        steady = (self.harmonic_amplitudes @ np.exp(1j * np.outer(self._nu, t))).real
        if not from_rest:
            return steady
        return steady + self._free_vibration(t)

    def _free_vibration(self, t):
        w, z = self.modes.omega_rad_s[:, None], self.zeta[:, None]
        a0 = self.harmonic_amplitudes.real.sum(axis=1)[:, None]
        v0 = (1j * self._nu * self.harmonic_amplitudes).real.sum(axis=1)[:, None]
        wd = w * np.sqrt(1 - z**2)
        amplitude_cos = -a0
        amplitude_sin = (z * w * amplitude_cos - v0) / wd
        return np.exp(-z * w * t) * (amplitude_cos * np.cos(wd * t) + amplitude_sin * np.sin(wd * t))

    # -- physical responses -------------------------------------------------
    def _moment_harmonics(self, z, boom, modes_mask=None):
        shapes = self.modes.bending_moment(z, boom)          # (N, Z)
        amplitudes = self.harmonic_amplitudes
        if modes_mask is not None:
            amplitudes = amplitudes * np.asarray(modes_mask, float)[:, None]
        return shapes.T @ amplitudes                         # (Z, K + 1)

    def bending_moment(self, z, t, boom=1, from_rest=False, modes_mask=None):
        """Bending moment at distance `z` from the root of `boom`, shape (len(z), len(t)).

        `modes_mask` (shape (N,), 0/1) keeps only some modes' contributions.
        """
        a = self.modal_coordinates(t, from_rest)
        if modes_mask is not None:
            a = a * np.asarray(modes_mask, float)[:, None]
        return self.modes.bending_moment(z, boom).T @ a

    def displacement(self, u, t, from_rest=False):
        """Elastic displacement (no rigid-body part) at stations `u`, shape (len(u), len(t))."""
        return self.modes.displacement(u).T @ self.modal_coordinates(t, from_rest)

    def peak_bending_moment(self, z=None, booms=(1, 2), modes_mask=None, samples=None):
        """The largest steady-state |M| over the given stations, booms and one period.

        Parameters
        ----------
        z : array_like, optional
            Candidate stations from the root (default: 401 stations over the
            boom); the peak is refined between stations.
        booms : tuple of int
        modes_mask : array_like, shape (N,), optional
            Keep only some modes' contributions (e.g. one mode's own share).
        samples : int, optional
            Time samples per period before refinement (default 8 per harmonic,
            at least 128).

        Returns
        -------
        PeakMoment
        """
        sat = self.modes.satellite
        if z is None:
            z = np.linspace(0.0, sat.boom_length, 401)
        z = np.asarray(z, float)
        # the best sample is refined by Newton's method, so a few samples per
        # period of the highest harmonic suffice
        samples = samples or max(128, 8 * self.forcing.harmonics)
        best = None
        for boom in booms:
            harmonics = self._moment_harmonics(z, boom, modes_mask)
            peaks, times = self._peak_over_period(harmonics, samples)
            i = int(np.argmax(np.abs(peaks)))
            if best is None or abs(peaks[i]) > abs(best[0]):
                best = (peaks[i], boom, i, times[i])
        value, boom, i, t_peak = best
        z_peak = float(z[i])
        if len(z) > 1 and 0 < i < len(z) - 1:
            # refine the station between its neighbours
            def negative_peak(x):
                h = self._moment_harmonics([x], boom, modes_mask)
                return -abs(self._peak_over_period(h, samples)[0][0])
            result = minimize_scalar(negative_peak, bounds=(z[i - 1], z[i + 1]), method="bounded",
                                     options={"xatol": 1e-9 * sat.boom_length})
            if -result.fun > abs(value):
                z_peak = float(result.x)
                h = self._moment_harmonics([z_peak], boom, modes_mask)
                peaks, times = self._peak_over_period(h, samples)
                value, t_peak = peaks[0], times[0]
        return PeakMoment(abs(float(value)), float(value), boom, z_peak, float(t_peak))

    def _peak_over_period(self, harmonics, samples):
        """Signed value and time of max |Re sum h_k exp(i k Omega t)| over one period, per row."""
        omega = self.forcing.fundamental_rad_s
        k = np.arange(harmonics.shape[1])
        t = np.arange(samples) * self.forcing.period_s / samples
        phase = np.outer(k * omega, t)
        values = harmonics.real @ np.cos(phase) - harmonics.imag @ np.sin(phase)
        index = np.argmax(np.abs(values), axis=1)
        tp = t[index]
        # Newton on the derivative from the best sample
        for _ in range(4):
            phase = np.exp(1j * np.outer(tp, k * omega))
            d1 = (harmonics * phase * (1j * k * omega)).sum(axis=1).real
            d2 = (harmonics * phase * -(k * omega)**2).sum(axis=1).real
            step = np.where(d2 != 0, d1 / np.where(d2 != 0, d2, 1), 0.0)
            step = np.clip(step, -0.5 * t[1], 0.5 * t[1])
            tp = tp - step
        refined = (harmonics * np.exp(1j * np.outer(tp, k * omega))).sum(axis=1).real
        sampled = values[np.arange(values.shape[0]), index]
        better = np.abs(refined) >= np.abs(sampled)
        return np.where(better, refined, sampled), np.where(better, tp, t[index]) % self.forcing.period_s

    # -- rigid-body motion --------------------------------------------------
    def rigid_body_motion(self, t):
        """Centre-of-mass translation (length) and body rotation (rad) from rest.

        The rigid-body modes are undamped and unrestrained: the mean force
        c_0 drifts them as c_0 t^2 / 2; the harmonics add a bounded
        oscillation and a constant velocity.  Returns (translation, rotation),
        each of shape (len(t),).
        """
        t = np.atleast_1d(np.asarray(t, float))
        rigid = rigid_body_modes(self.modes.satellite)
        forces = self.load.generalized_forces(rigid)                   # (2,)
        c = self.forcing.coefficients
        nu = self._nu[1:]
        # q'' = Re(c0 + 2 sum c_k e^{i nu t}); particular periodic part
        # -2 c_k e^{i nu t} / nu^2, plus the line that starts it from rest
        periodic = (-2 * c[1:] / nu**2 @ np.exp(1j * np.outer(nu, t))).real
        q0 = (-2 * c[1:] / nu**2).real.sum()
        v0 = (-2j * c[1:] / nu).real.sum()
        unit = c[0].real * t**2 / 2 + periodic - q0 - v0 * t
        q = np.outer(forces, unit)
        translation = q[0] * rigid.hub_translation[0]
        rotation = q[1] * rigid.hub_rotation[1]
        return translation, rotation


def periodic_response(modes, load, forcing, zeta):
    """Build a `PeriodicResponse`; see its docstring."""
    return PeriodicResponse(modes, load, forcing, zeta)
