"""Exact frequency response of the modal plant, on a grid that cannot miss a peak.

In modal form each block contributes in closed form,

    G(s) = D + sum_j (c_j + s v_j) b_j^T / (s^2 + 2 zeta_j w_j s + w_j^2),

(c_j, v_j the output gains on q_j and dq_j, b_j the input gains), so the
cost of one frequency grows linearly with the number of modes.  The default
grid is log spaced over the band and always contains every modal frequency,
its half-power points and every anti-resonance of every input/output pair,
where a lightly damped response has its extremes.
"""

__all__ = ["frequency_response", "frequency_grid", "anti_resonances"]

import control
import numpy as np
from scipy.optimize import brentq

from .limits import MAX_FREQUENCY_POINTS, MAX_RESPONSE_VALUES
from .plant import check_modal_plant, modal_parameters
from .validation import count_at_least

#: modal blocks x frequencies evaluated at once (bounds the temporary arrays to about 80 MB each)
_CHUNK_VALUES = 10_000_000


def _modal_data(system):
    omega, zeta = modal_parameters(system)
    b = np.asarray(system.B, float)[1::2]            # (blocks, inputs)
    c = np.asarray(system.C, float)
    return omega, zeta, c[:, 0::2], c[:, 1::2], b, np.asarray(system.D, float)


def evaluate(system, omega):
    """G(j omega) for every pair, shape (outputs, inputs, len(omega)), complex.

    Evaluated in chunks of frequencies, so that the temporary arrays stay
    bounded whatever the number of modes and frequencies.
    """
    w_n, zeta, c_pos, c_vel, b, d = _modal_data(system)
    w = np.asarray(omega, float)
    outputs, inputs = d.shape
    # residues of each block on each pair, shape (blocks, outputs * inputs)
    r_pos = (c_pos.T[:, :, None] * b[:, None, :]).reshape(w_n.size, -1)
    r_vel = (c_vel.T[:, :, None] * b[:, None, :]).reshape(w_n.size, -1)
    response = np.empty((outputs * inputs, w.size), complex)
    chunk = max(1, _CHUNK_VALUES // max(w_n.size, outputs * inputs, 1))
    for start in range(0, w.size, chunk):
        part = w[start:start + chunk]
        # 1 / (w_j^2 - w^2 + 2 i zeta_j w_j w): numpy's complex division scales
        # the denominator, so 1 / (i 1e-300) near an undamped-like resonance
        # stays finite where re / (re^2 + im^2) would underflow to 0 / 0
        f = 1.0 / ((w_n**2)[:, None] - part[None, :]**2 + 2j * (zeta * w_n)[:, None] * part[None, :])
        f_re, f_im = f.real, f.imag
        # position part r_pos (f_re + i f_im); velocity part r_vel i w (f_re + i f_im)
        response[:, start:start + chunk].real = r_pos.T @ f_re - r_vel.T @ (f_im * part)
        response[:, start:start + chunk].imag = r_pos.T @ f_im + r_vel.T @ (f_re * part)
    return response.reshape(outputs, inputs, w.size) + d[:, :, None]


def check_band(band):
    """`band` as (low, high) floats with 0 < low < high < inf (rad/s)."""
    try:
        lo, hi = (float(x) for x in band)
    except (TypeError, ValueError):
        raise ValueError(f"band must be (low, high) with 0 < low < high rad/s, got {band!r}") from None
    if not (0 < lo < hi < np.inf):
        raise ValueError(f"band must be (low, high) with 0 < low < high < inf rad/s, got {band!r}")
    return lo, hi


def check_signal(system, kind, name):
    labels = system.output_labels if kind == "output" else system.input_labels
    if name not in labels:
        raise ValueError(f"{kind} {name!r} is not an {kind} of {system.name!r}; its {kind}s are "
                         f"{', '.join(labels)}")
    return labels.index(name)


def anti_resonances(system, output, input, band=None):
    """Real zeros (rad/s) of the undamped response of one pair, between its poles.

    The undamped response D + sum_j r_j / (w_j^2 - w^2) (r_j = c_j b_j) is
    monotone between consecutive contributing poles, so each sign change
    brackets one anti-resonance; found with Brent's method.
    """
    check_modal_plant(system)
    o, i = check_signal(system, "output", output), check_signal(system, "input", input)
    w_n, _, c_pos, c_vel, b, d = _modal_data(system)
    residues = (c_pos[o] + c_vel[o]) * b[:, i]      # rate outputs: zeros where the position's are
    scale = np.abs(residues).max() if residues.size else 0.0
    keep = (np.abs(residues) > 1e-12 * scale) & (w_n > 0)
    poles, r = w_n[keep], residues[keep]
    rigid = np.sum(((np.abs(residues) > 1e-12 * scale) & (w_n == 0)).astype(float) * residues)
    order = np.argsort(poles)
    poles, r = poles[order], r[order]
    direct = d[o, i] if not np.any(c_vel[o]) else 0.0

    def undamped(w):
        return direct - rigid / w**2 + np.sum(r / (poles**2 - w**2))

    zeros = []
    edges = np.concatenate([[poles[0] * 1e-3] if rigid else [], poles]) if poles.size else []
    for lo, hi in zip(edges[:-1], edges[1:]):
        a, bb = lo * (1 + 1e-12), hi * (1 - 1e-12)
        if hi - lo <= 1e-12 * hi:
            continue
        fa, fb = undamped(a), undamped(bb)
        if np.sign(fa) != np.sign(fb):
            zeros.append(brentq(undamped, a, bb, xtol=1e-15 * hi, rtol=4 * np.finfo(float).eps))
    zeros = np.array(zeros)
    if band is not None:
        zeros = zeros[(zeros >= band[0]) & (zeros <= band[1])]
    return zeros


def frequency_grid(system, band=None, points=1000):
    """Log-spaced grid over `band` plus every modal frequency, half-power point and anti-resonance.

    Parameters
    ----------
    system : control.StateSpace
        A plant from `statespace.plant`.
    band : (float, float), optional
        rad/s; default a decade below the first flexible mode to a decade
        above the last.
    points : int
        Log-spaced points before the modal ones are added, 2 ..
        `statespace.limits.MAX_FREQUENCY_POINTS`.
    """
    check_modal_plant(system)
    points = count_at_least("points", points, 2, "log-spaced frequencies", maximum=MAX_FREQUENCY_POINTS)
    w_n, zeta = modal_parameters(system)
    flexible = w_n[w_n > 0]
    if band is None:
        band = (0.1 * flexible.min(), 10 * flexible.max()) if flexible.size else (1e-3, 1e3)
    lo, hi = check_band(band)
    special = [flexible, flexible * (1 - zeta[w_n > 0]), flexible * (1 + zeta[w_n > 0])]
    for output in system.output_labels:
        for input in system.input_labels:
            special.append(anti_resonances(system, output, input))
    grid = np.concatenate([np.geomspace(lo, hi, points)] + special)
    grid = np.unique(grid[(grid >= lo) & (grid <= hi)])
    return grid


def check_frequencies(omega, limit=MAX_FREQUENCY_POINTS):
    """`omega` as a 1-D float array of finite frequencies > 0 (rad/s), at most `limit` of them.

    The default grid (`points` log-spaced plus every modal frequency, its
    half-power points and anti-resonances) may hold more than
    MAX_FREQUENCY_POINTS; it is checked with ``limit=None``, the response's
    size being bounded by MAX_RESPONSE_VALUES.
    """
    try:
        omega = np.asarray(omega, float)
    except (TypeError, ValueError):
        raise ValueError(f"omega must be a 1-D array of finite frequencies > 0 rad/s, got {omega!r}") from None
    if omega.ndim != 1 or omega.size == 0 or np.any(~np.isfinite(omega)) or np.any(omega <= 0):
        raise ValueError("omega must be a non-empty 1-D array of finite frequencies > 0 rad/s")
    if limit is not None and omega.size > limit:
        raise ValueError(f"omega has {omega.size} frequencies, more than {limit} "
                         f"(statespace.limits.MAX_FREQUENCY_POINTS)")
    return omega


def frequency_response(system, omega=None, band=None, points=1000):
    """The exact frequency response of a modal plant.

    Parameters
    ----------
    system : control.StateSpace
        A continuous plant from `statespace.plant` (any outputs and inputs).
    omega : array_like, optional
        Frequencies (rad/s), 1-D, finite, > 0.  Default:
        `frequency_grid(system, band, points)`.  At most
        `statespace.limits.MAX_RESPONSE_VALUES` complex values (outputs x
        inputs x frequencies) in all.

    Returns
    -------
    control.FrequencyResponseData
        Response of every pair, with the system's signal names.

    Examples
    --------
    >>> from statespace import Satellite, plant, frequency_response
    >>> g = plant(Satellite.ats_d(), modes=4)
    >>> response = frequency_response(g)
    >>> response.frdata.shape[:2]
    (7, 3)
    """
    check_modal_plant(system)
    omega = check_frequencies(frequency_grid(system, band, points), limit=None) if omega is None \
        else check_frequencies(omega)
    pairs = system.noutputs * system.ninputs
    if pairs * omega.size > MAX_RESPONSE_VALUES:
        raise ValueError(f"omega: {omega.size} frequencies x {pairs} input/output pairs is more than the "
                         f"{MAX_RESPONSE_VALUES} values one response may hold "
                         f"(statespace.limits.MAX_RESPONSE_VALUES); select fewer pairs or frequencies")
    values = evaluate(system, omega)
    return control.FrequencyResponseData(values, omega, inputs=system.input_labels,
                                         outputs=system.output_labels, name=system.name)
