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

from .plant import modal_parameters


def _modal_data(system):
    omega, zeta = modal_parameters(system)
    b = np.asarray(system.B, float)[1::2]            # (blocks, inputs)
    c = np.asarray(system.C, float)
    return omega, zeta, c[:, 0::2], c[:, 1::2], b, np.asarray(system.D, float)


def evaluate(system, omega):
    """G(j omega) for every pair, shape (outputs, inputs, len(omega)), complex."""
    w_n, zeta, c_pos, c_vel, b, d = _modal_data(system)
    w = np.asarray(omega, float)
    outputs, inputs = d.shape
    # residues of each block on each pair, shape (blocks, outputs * inputs)
    r_pos = (c_pos.T[:, :, None] * b[:, None, :]).reshape(w_n.size, -1)
    r_vel = (c_vel.T[:, :, None] * b[:, None, :]).reshape(w_n.size, -1)
    # 1 / (w_j^2 - w^2 + 2 i zeta_j w_j w), split into real and imaginary parts
    re = (w_n**2)[:, None] - w[None, :]**2
    im = 2 * (zeta * w_n)[:, None] * w[None, :]
    norm = re**2 + im**2
    f_re, f_im = re / norm, -im / norm
    # position part r_pos (f_re + i f_im); velocity part r_vel i w (f_re + i f_im)
    real = r_pos.T @ f_re - r_vel.T @ (f_im * w)
    imag = r_pos.T @ f_im + r_vel.T @ (f_re * w)
    response = (real + 1j * imag).reshape(outputs, inputs, w.size)
    return response + d[:, :, None]


def anti_resonances(system, output, input, band=None):
    """Real zeros (rad/s) of the undamped response of one pair, between its poles.

    The undamped response D + sum_j r_j / (w_j^2 - w^2) (r_j = c_j b_j) is
    monotone between consecutive contributing poles, so each sign change
    brackets one anti-resonance; found with Brent's method.
    """
    w_n, _, c_pos, c_vel, b, d = _modal_data(system)
    o, i = system.output_labels.index(output), system.input_labels.index(input)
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
        Log-spaced points before the modal ones are added.
    """
    w_n, zeta = modal_parameters(system)
    flexible = w_n[w_n > 0]
    if band is None:
        band = (0.1 * flexible.min(), 10 * flexible.max()) if flexible.size else (1e-3, 1e3)
    lo, hi = band
    if not (0 < lo < hi):
        raise ValueError(f"band must be (low, high) with 0 < low < high rad/s, got {band}")
    special = [flexible, flexible * (1 - zeta[w_n > 0]), flexible * (1 + zeta[w_n > 0])]
    for output in system.output_labels:
        for input in system.input_labels:
            special.append(anti_resonances(system, output, input))
    grid = np.concatenate([np.geomspace(lo, hi, points)] + special)
    grid = np.unique(grid[(grid >= lo) & (grid <= hi)])
    return grid


def frequency_response(system, omega=None, band=None, points=1000):
    """The exact frequency response of a modal plant.

    Parameters
    ----------
    system : control.StateSpace
        A continuous plant from `statespace.plant` (any outputs and inputs).
    omega : array_like, optional
        Frequencies (rad/s).  Default: `frequency_grid(system, band, points)`.

    Returns
    -------
    control.FrequencyResponseData
        Response of every pair, with the system's signal names.

    Examples
    --------
    >>> from statespace import Satellite, plant, frequency_response
    >>> g = plant(Satellite.ats_d(), modes=4)
    >>> response = frequency_response(g)
    >>> response.fresp.shape[:2]
    (7, 3)
    """
    if omega is None:
        omega = frequency_grid(system, band, points)
    omega = np.asarray(omega, float)
    if omega.ndim != 1 or np.any(~np.isfinite(omega)) or np.any(omega <= 0):
        raise ValueError("omega must be a 1-D array of finite frequencies > 0 rad/s")
    values = evaluate(system, omega)
    return control.FrequencyResponseData(values, omega, inputs=system.input_labels,
                                         outputs=system.output_labels, name=system.name)
