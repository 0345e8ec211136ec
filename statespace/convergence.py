"""How many modes a truncated plant needs for a given accuracy in a band."""

__all__ = ["truncation_error", "modes_needed"]

import numpy as np

from .frequency_response import evaluate
from .plant import plant


def truncation_error(satellite, output, input, band, modes, reference_modes=200, zeta=1e-3,
                     static_correction=False, points=400):
    """Largest relative error of the N-mode response of one pair against a converged one.

    The converged reference has `reference_modes` modes plus the static
    correction of the modes above them.

    The error max |G_N / G_ref - 1| is taken on a log grid over `band`
    (rad/s) together with the reference's modal frequencies in the band.
    """
    # the reference carries the static correction of its own truncated modes
    reference = plant(satellite, modes=reference_modes, zeta=zeta, static_correction=True,
                      reference_modes=max(1000, 5 * reference_modes))
    o, i = reference.output_labels.index(output), reference.input_labels.index(input)
    w_ref = np.sqrt(-np.asarray(reference.A)[1::2, 0::2].diagonal())
    grid = np.unique(np.concatenate([np.geomspace(band[0], band[1], points),
                                     w_ref[(w_ref >= band[0]) & (w_ref <= band[1])]]))
    g_ref = evaluate(reference[o, i], grid)[0, 0]
    truncated = plant(satellite, modes=modes, zeta=zeta, static_correction=static_correction,
                      reference_modes=max(1000, reference_modes))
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
    if not 0 < tolerance < 1:
        raise ValueError(f"tolerance must be in (0, 1), got {tolerance!r}")
    if not (0 < band[0] < band[1]):
        raise ValueError(f"band must be (low, high) with 0 < low < high rad/s, got {band}")
    for modes in range(0, max_modes + 1):
        error = truncation_error(satellite, output, input, band, modes, reference_modes, zeta,
                                 static_correction)
        if error <= tolerance:
            return modes
    return None
