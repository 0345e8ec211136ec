"""How many modes a truncated plant needs for a given accuracy in a band."""

__all__ = ["truncation_error", "modes_needed"]

import numbers

import numpy as np

from .frequency_response import check_band, check_signal, evaluate
from .limits import MAX_FREQUENCY_POINTS, MAX_MODE_SET, MAX_MODES
from .plant import modal_parameters, plant, truncate
from .validation import count_at_least


def truncation_error(satellite, output, input, band, modes, reference_modes=200, zeta=1e-3,
                     static_correction=False, points=400):
    """Largest relative error of the N-mode response of one pair against a converged one.

    The converged reference has `reference_modes` modes plus the static
    correction of the modes above them.

    The error max |G_N / G_ref - 1| is taken on a log grid over `band`
    (rad/s) together with the reference's modal frequencies in the band.
    """
    return _truncation_errors(satellite, output, input, band, [modes], reference_modes, zeta,
                              static_correction, points)[0]


def _truncation_errors(satellite, output, input, band, counts, reference_modes, zeta, static_correction,
                       points=400):
    """`truncation_error` for each mode count in `counts`, from one modal solution (`truncate`)."""
    reference_modes = count_at_least("reference_modes", reference_modes, 1, "modes of the converged "
                                     "reference", maximum=MAX_MODES)
    band = check_band(band)
    points = count_at_least("points", points, 2, "log-spaced frequencies", maximum=MAX_FREQUENCY_POINTS)
    counts = [count_at_least("modes", n, 0, "flexible modes kept", maximum=MAX_MODES) for n in counts]
    # the reference carries the static correction of its own truncated modes
    source = plant(satellite, modes=max([reference_modes] + counts), zeta=zeta, static_correction=True,
                   reference_modes=min(max(1000, 5 * reference_modes), MAX_MODE_SET))
    o, i = check_signal(source, "output", output), check_signal(source, "input", input)
    pair = source[o, i]
    reference = truncate(pair, reference_modes, static_correction=True)
    w_ref, _ = modal_parameters(reference)
    grid = np.unique(np.concatenate([np.geomspace(band[0], band[1], points),
                                     w_ref[(w_ref >= band[0]) & (w_ref <= band[1])]]))
    g_ref = evaluate(reference, grid)[0, 0]
    errors = []
    for n in counts:
        g = evaluate(truncate(pair, n, static_correction=static_correction), grid)[0, 0]
        errors.append(float(np.max(np.abs(g / g_ref - 1))))
    return errors


def modes_needed(satellite, output, input, band, tolerance=0.01, zeta=1e-3, static_correction=False,
                 max_modes=100, reference_modes=200):
    """The smallest number of flexible modes whose response of `input` -> `output`
    stays within `tolerance` (relative) of the converged one over `band`.

    One modal solution serves every count tried (`statespace.plant.truncate`).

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
    errors = _truncation_errors(satellite, output, input, band, range(max_modes + 1), reference_modes, zeta,
                                static_correction)
    for modes, error in enumerate(errors):
        if error <= tolerance:
            return modes
    return None
