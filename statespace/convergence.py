"""How many modes a truncated plant needs for a given accuracy in a band."""

__all__ = ["truncation_error", "modes_needed"]

import numbers

import numpy as np

from .frequency_response import check_band, check_signal, evaluate
from .limits import MAX_FREQUENCY_POINTS, MAX_MODE_SET, MAX_MODES
from .plant import plant
from .validation import count_at_least


def truncation_error(satellite, output, input, band, modes, reference_modes=200, zeta=1e-3,
                     static_correction=False, points=400):
    """Largest relative error of the N-mode response of one pair against a converged one.

    The converged reference has `reference_modes` modes plus the static
    correction of the modes above them.

    The error max |G_N / G_ref - 1| is taken on a log grid over `band`
    (rad/s) together with the reference's modal frequencies in the band.
    """
    reference_modes = count_at_least("reference_modes", reference_modes, 1, "modes of the converged "
                                     "reference", maximum=MAX_MODES)
    band = check_band(band)
    points = count_at_least("points", points, 2, "log-spaced frequencies", maximum=MAX_FREQUENCY_POINTS)
    # the reference carries the static correction of its own truncated modes
    reference = plant(satellite, modes=reference_modes, zeta=zeta, static_correction=True,
                      reference_modes=min(max(1000, 5 * reference_modes), MAX_MODE_SET))
    o, i = check_signal(reference, "output", output), check_signal(reference, "input", input)
    w_ref = np.sqrt(-np.asarray(reference.A)[1::2, 0::2].diagonal())
    grid = np.unique(np.concatenate([np.geomspace(band[0], band[1], points),
                                     w_ref[(w_ref >= band[0]) & (w_ref <= band[1])]]))
    g_ref = evaluate(reference[o, i], grid)[0, 0]
    truncated = plant(satellite, modes=modes, zeta=zeta, static_correction=static_correction,
                      reference_modes=min(max(1000, reference_modes), MAX_MODE_SET))
    g = evaluate(truncated[o, i], grid)[0, 0]
    return float(np.max(np.abs(g / g_ref - 1)))


def modes_needed(satellite, output, input, band, tolerance=0.01, zeta=1e-3, static_correction=False,
                 max_modes=100, reference_modes=200):
    """The smallest number of flexible modes whose response of `input` -> `output`
    stays within `tolerance` (relative) of the converged one over `band`.

    Returns
    -------
    int or None
        None if even `max_modes` modes miss the tolerance.
    """
    if isinstance(tolerance, bool) or not isinstance(tolerance, numbers.Real) or not 0 < tolerance < 1:
        raise ValueError(f"tolerance must be in (0, 1), got {tolerance!r}")
    band = check_band(band)
    max_modes = count_at_least("max_modes", max_modes, 0, "most flexible modes tried",
                               maximum=MAX_MODES)
    for modes in range(0, max_modes + 1):
        error = truncation_error(satellite, output, input, band, modes, reference_modes, zeta,
                                 static_correction)
        if error <= tolerance:
            return modes
    return None
