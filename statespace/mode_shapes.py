"""Mode-shape kernels of one boom: evaluation and mass integrals.

Pure functions on arrays, in the dimensionless basis of
`statespace.frequency_equation` (xi = z / L0, beta = lambda L0).
"""

__all__ = ["shape_derivatives", "basis_gram_matrix"]

import numpy as np



def shape_derivatives(beta, coefficients, xi, order):
    """Scaled derivative d^k Y / d xi^k / beta^k of shapes at points xi.

    Parameters
    ----------
    beta : array_like, shape (n,)
    coefficients : array_like, shape (n, 4)
    xi : array_like, shape (m,)
        Points z / L0 in [0, 1].
    order : int
        k in 0..3.

    Returns
    -------
    ndarray, shape (n, m)
    """
    beta = np.asarray(beta, float)[:, None]
    xi = np.asarray(xi, float)[None, :]
    c = np.asarray(coefficients, float)
    t = beta * xi
    # the k-th scaled derivative of cos t and sin t is cos, sin of t + k pi/2
    shift = order * np.pi / 2
    return (c[:, 0:1] * np.cos(t + shift) + c[:, 1:2] * np.sin(t + shift)
            + (-1.0)**order * c[:, 2:3] * np.exp(-t) + c[:, 3:4] * np.exp(t - beta))


def basis_gram_matrix(beta):
    """G[j, k] = integral_0^1 phi_j(xi) phi_k(xi) d xi, in closed form.

    phi = (cos(beta xi), sin(beta xi), exp(-beta xi), exp(-beta (1 - xi))).
    Every term is bounded for large beta; for beta below about 1e-4 the
    1/beta terms lose digits to cancellation (no flexible root is that low
    for any satellite the `Satellite` class accepts in practice).

    Parameters
    ----------
    beta : array_like, shape (n,), > 0

    Returns
    -------
    ndarray, shape (n, 4, 4)
    """
    b = np.asarray(beta, float)
    c, s, e = np.cos(b), np.sin(b), np.exp(-b)
    cc = 0.5 + np.sin(2 * b) / (4 * b)
    ss = 0.5 - np.sin(2 * b) / (4 * b)
    cs = s**2 / (2 * b)
    ee = -np.expm1(-2 * b) / (2 * b)
    e3e4 = e
    # integrals of cos(b xi) exp(-b xi) and sin(b xi) exp(-b xi) over [0, 1]
    ic = (1 + e * (s - c)) / (2 * b)
    is_ = (1 - e * (s + c)) / (2 * b)
    c3, s3 = ic, is_
    # exp(-b (1 - xi)): substitute eta = 1 - xi
    c4 = c * ic + s * is_
    s4 = s * ic - c * is_
    g = np.empty(b.shape + (4, 4))
    entries = {
        (0, 0): cc, (1, 1): ss, (0, 1): cs, (2, 2): ee, (3, 3): ee, (2, 3): e3e4,
        (0, 2): c3, (1, 2): s3, (0, 3): c4, (1, 3): s4,
    }
    for (j, k), value in entries.items():
        g[..., j, k] = value
        g[..., k, j] = value
    return g
