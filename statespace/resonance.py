"""Resonant excitation by a periodic thruster: Frisch (1968) section 6 for any satellite.

For each flexible mode n the satellite is driven by the triangular thruster
intensity with period equal to that mode's natural period; the steady-state
bending moment is then dominated by mode n (the paper's Eq. 6.12).  This
module computes, for each such resonance, mode n's own peak root moment (the
paper's Figure 29), its peak anywhere on the booms and where, and the total
from all modes of the model, and the damping ratio at which the worst
resonance would reach a given buckling moment.
"""

__all__ = ["ResonancePeak", "resonance_survey", "critical_damping_ratio"]

import math
import numbers
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from .forced_response import PeriodicResponse, check_damping
from .forcing import triangular_wave
from .loads import ForceDistribution
from .limits import MAX_MODE_SET
from .modes import natural_modes
from .validation import count_at_least, positive_number


@dataclass(frozen=True)
class ResonancePeak:
    """Steady-state bending moments when mode `n` is driven at its natural period.

    Moments are in the satellite's moment unit, stations in its length unit.

    Attributes
    ----------
    n : int
        The resonant mode.
    family : str
    period_s : float
        Forcing period t2 = 2 pi / omega_n (s).
    root_moment_mode : float
        Peak over a period of mode n's own contribution at the boom root.
    peak_moment_mode : float
        Peak over a period and over both booms of mode n's own contribution.
    peak_location_from_root : float
        Where `peak_moment_mode` occurs, distance from the boom root.
    root_moment_total : float
        Peak over a period of the root moment of all modes of the model.
    peak_moment_total : float
        Peak over a period and both booms of the moment of all modes.
    peak_location_total_from_root : float
    """

    n: int
    family: str
    period_s: float
    root_moment_mode: float
    peak_moment_mode: float
    peak_location_from_root: float
    root_moment_total: float
    peak_moment_total: float
    peak_location_total_from_root: float


def thruster_load(satellite, peak_force):
    """The microthruster: a transverse force on the body at the root of boom 1."""
    return ForceDistribution.at_boom_root(satellite, peak_force, boom=1)


def _check_counts(resonances, model_modes):
    """(resonances, model_modes) checked; the model keeps at least the modes it drives."""
    resonances = count_at_least("resonances", resonances, 1, "modes driven at resonance",
                                maximum=MAX_MODE_SET)
    model_modes = count_at_least("model_modes", model_modes, 1, "flexible modes of the modal model",
                                 maximum=MAX_MODE_SET)
    return resonances, max(model_modes, resonances)


def resonance_survey(satellite, resonances=10, model_modes=40, zeta=1e-3, peak_force=1e-6,
                     rise_fraction=1 / 3, harmonics=60, modes=None):
    """Drive each of the first `resonances` modes at its natural period.

    Parameters
    ----------
    satellite : Satellite
    resonances : int
        How many modes to drive at resonance (the first ones).
    model_modes : int
        Flexible modes in the modal model that sums the total (>= resonances).
    zeta : float or array_like
        Viscous modal damping ratio(s), [0, 1).
    peak_force : float
        Peak thruster force (force unit of the satellite; 1e-6 lb in the paper).
    rise_fraction : float
        t1 / t2 of the triangular wave, in (0, 1).
    harmonics : int
        Fourier harmonics kept.
    modes : NaturalModes, optional
        Precomputed modes (at least `model_modes` of them).

    Returns
    -------
    list of ResonancePeak
    """
    resonances, model_modes = _check_counts(resonances, model_modes)
    if isinstance(rise_fraction, bool) or not isinstance(rise_fraction, numbers.Real) \
            or not 0 < rise_fraction < 1:
        raise ValueError(f"rise_fraction must be in (0, 1), got {rise_fraction!r}")
    if modes is None:
        modes = natural_modes(satellite, model_modes)
    modes = modes[:model_modes]
    zeta = check_damping(zeta, len(modes))
    load = thruster_load(satellite, 1.0)
    peaks = []
    for i in range(resonances):
        period = float(modes.period_s[i])
        forcing = triangular_wave(peak_force, rise_fraction * period, period, harmonics)
        response = PeriodicResponse(modes, load, forcing, zeta)
        own = np.zeros(len(modes))
        own[i] = 1.0
        root_own = response.peak_bending_moment(z=[0.0], modes_mask=own)
        peak_own = response.peak_bending_moment(modes_mask=own)
        root_all = response.peak_bending_moment(z=[0.0])
        peak_all = response.peak_bending_moment()
        peaks.append(ResonancePeak(
            n=int(modes.n[i]), family=str(modes.family[i]), period_s=period,
            root_moment_mode=root_own.moment, peak_moment_mode=peak_own.moment,
            peak_location_from_root=peak_own.z, root_moment_total=root_all.moment,
            peak_moment_total=peak_all.moment, peak_location_total_from_root=peak_all.z))
    return peaks


def critical_damping_ratio(satellite, buckling_moment, resonances=10, model_modes=40,
                           peak_force=1e-6, rise_fraction=1 / 3, harmonics=60, modes=None,
                           bracket=(1e-12, 0.5)):
    """The uniform zeta below which the worst resonance's peak moment exceeds `buckling_moment`.

    The peak moment anywhere on the booms, all modes of the model summed,
    maximized over the first `resonances` resonances, falls monotonically as
    zeta grows; the root of peak(zeta) = buckling_moment is found on log zeta.
    Returns 0.0 if even `bracket[0]` stays below the buckling moment and
    `bracket[1]` if the buckling moment is exceeded already there.
    """
    buckling_moment = positive_number("buckling_moment", buckling_moment)
    resonances, model_modes = _check_counts(resonances, model_modes)
    if modes is None:
        modes = natural_modes(satellite, model_modes)

    def worst(log_zeta):
        peaks = resonance_survey(satellite, resonances, model_modes, math.exp(log_zeta), peak_force,
                                 rise_fraction, harmonics, modes)
        return max(p.peak_moment_total for p in peaks)

    low, high = (math.log(b) for b in bracket)
    f_low, f_high = worst(low) - buckling_moment, worst(high) - buckling_moment
    if f_low < 0:
        return 0.0
    if f_high > 0:
        return bracket[1]
    return math.exp(brentq(lambda x: worst(x) - buckling_moment, low, high, xtol=1e-4))
