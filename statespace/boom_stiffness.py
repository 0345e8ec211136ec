"""Exact dynamic stiffness of one general boom, and the fields of its motion.

A boom (issue 10) is a straight uniform Euler-Bernoulli beam clamped at its
root to the rigid body, axially inextensible, with a tip body at x = L.  In
its own axes (e, a1, a2) it is three uncoupled exact members:

- bending along a1: u1(x), stiffness EI_1, slope u1' = theta_2;
- bending along a2: u2(x), stiffness EI_2, slope u2' = -theta_1;
- torsion about e: phi(x) = theta_e, stiffness GJ, polar inertia rho_Ip
  (GJ = None: torsionally rigid, phi(x) = theta_e of the root);

plus the rigid axial motion u_e (mass rho L) and the tip body (mass m_t at
the tip point, inertia J_t about it).  The members' matrices are the exact
dynamic stiffness K(omega) = stiffness - omega^2 mass of the
Euler-Bernoulli and Saint-Venant equations (Przemieniecki, Theory of Matrix
Structural Analysis, 1968, ch. 12; Williams & Wittrick 1970), with poles at
the members' clamped-clamped frequencies.

Numerics.  With beta = lambda L, lambda^4 = rho omega^2 / EI, the textbook
closed form is a ratio of trigonometric-hyperbolic combinations over
1 - cos(beta) cosh(beta), which cancels to beta^4 / 6 as beta -> 0 and
overflows past beta ~ 710.  Below `SERIES_LIMIT` every combination is
summed as its own power series in beta^4 (the Krylov-Duncan functions
T/b, U/b^2, V/b^3, all positive, and three alternating products whose
terms fall off like 4 beta^4 / (4k)^4), so the static limit comes out
exactly; above it, numerator and denominator are divided by cosh(beta),
which keeps every entry finite up to any beta.  Both branches agree with
40-digit mpmath to 4e-16 of the matrix norm for 1e-6 <= beta <= 1e4
(tests/test_boom_stiffness.py).  Forming beta from omega in float64 rounds
it by a few ulp, which moves K by about beta * eps of its norm at large
beta: the conditioning of K(omega) itself, as K varies on delta beta ~ 1.

Assembly and speed.  `boom_assembly` checks a boom once and splits its nodal
matrix into constant parts, K(omega) = -omega^2 mass + sum_m G_m^T k_m G_m
(`BoomAssembly`, `Member`); `nodal_dynamic_stiffness` and
`member_clamped_count` take an array of frequencies and evaluate every
member at all of them in a fixed number of array operations (the series
of all entries in one Estrin pass, the nodal matrix by a precomputed
scatter), so a frequency costs about a microsecond in an array of 1000,
and the result is the same, bit for bit, alone or in an array.
`nodal_mass_matrix` is the exact -dK/d(omega^2) the same way (analytic
derivatives of the series and of the closed form): q^T M q is the kinetic
mass of the exact shape through q (Wittrick-Williams), without quadrature.

Counting.  By Wittrick-Williams, the number of natural frequencies of the
boom with its root clamped below omega is the members' clamped-clamped
counts plus the number of negative eigenvalues of the tip block K_tt(omega)
(`clamped_root_count`): the J0 of the boom in the assembly count.

Conventions are those of the issue-10 design: root DOFs
(u_e, u_1, u_2, theta_e, theta_1, theta_2), tip DOFs `tip_dof_names`, forces
conjugate (force along a displacement, moment about a rotation axis), units
those of the satellite (rad/s; slug, ft, lb or kg, m, N).
"""

__all__ = [
    "SERIES_LIMIT",
    "bending_entries",
    "bending_entry_rates",
    "torsion_entries",
    "torsion_entry_rates",
    "BoomFields",
    "bending_dynamic_stiffness",
    "bending_clamped_count",
    "torsion_dynamic_stiffness",
    "torsion_clamped_count",
    "tip_dof_names",
    "Member",
    "BoomAssembly",
    "boom_assembly",
    "nodal_dynamic_stiffness",
    "nodal_mass_matrix",
    "member_clamped_count",
    "root_dynamic_stiffness",
    "clamped_root_count",
    "tip_response",
    "boom_fields",
    "boom_mass_product",
    "boom_stiffness_product",
]

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from .frequency_equation import clamped_clamped_count
from .validation import positive_number

#: Below this beta = lambda L the bending members are summed as power series
#: in beta^4; at and above it the cosh-scaled closed form (and the
#: cos, sin, exp basis for the shapes) is used.  At 1.5 the series' terms fall
#: by a factor >= 5 each and the closed form's denominator sech - cos is 0.35,
#: so both sides are accurate to round-off.
SERIES_LIMIT = 1.5

# Terms of the series in w = beta^4: at w <= SERIES_LIMIT^4 (about 5) the
# largest neglected term, w^8 / 32! (Krylov) or 4 (4 w)^8 / 36!, is below 2e-30
# of a sum of order 1: eight terms are exact to round-off (the Estrin scheme
# of `_bending_series_entries` is written for eight).
_TERMS = 8

# Gauss-Legendre panel: points per panel, and the phase (rad of lambda x or
# k x) one panel may span.  32 points integrate a product of two shapes of
# 2 rad each (4 rad of oscillation) to round-off.
_GAUSS_POINTS = 32
_PANEL_PHASE = 2.0
_GAUSS_NODES, _GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(_GAUSS_POINTS)

# Root DOF indices (boom-local): displacement first, then small rotation.
_U_E, _U_1, _U_2, _THETA_E, _THETA_1, _THETA_2 = range(6)


def _series_coefficients(offset, factor, alternating):
    """Coefficients c_k = factor * (+-4)^k / (4k + offset)! (or 1/(4k+offset)!) of a series in w."""
    coefficients = []
    for k in range(_TERMS):
        scale = factor * (-4) ** k if alternating else 1
        coefficients.append(scale / math.factorial(4 * k + offset))
    return np.array(coefficients)


# Krylov-Duncan functions of z, scaled: S(z), T(z)/z, U(z)/z^2, V(z)/z^3, as
# series in w = z^4 with positive coefficients 1/(4k + m)!.
_KRYLOV = tuple(_series_coefficients(m, 1, alternating=False) for m in range(4))
# (cos z sinh z + sin z cosh z) / z = 2 sum (-4)^k w^k / (4k+1)!
_SUM_CS = _series_coefficients(1, 2, alternating=True)
# sin z sinh z / z^2 = 2 sum (-4)^k w^k / (4k+2)!
_PRODUCT_SS = _series_coefficients(2, 2, alternating=True)
# (sin z cosh z - cos z sinh z) / z^3 = 4 sum (-4)^k w^k / (4k+3)!
_DIFFERENCE_CS = _series_coefficients(3, 4, alternating=True)
# (1 - cos z cosh z) / z^4 = 4 sum (-4)^k w^k / (4k+4)!
_DENOMINATOR = _series_coefficients(4, 4, alternating=True)


# the same as columns of one table (_TERMS x 4), summed together by `_horner`
_KRYLOV_TABLE = np.stack(_KRYLOV, axis=-1)


def _horner(coefficients, w):
    """sum_k coefficients[k] w^k, elementwise (coefficients (terms, ...) broadcast against w)."""
    result = np.empty(np.broadcast_shapes(np.shape(w), np.shape(coefficients[-1])))
    result[...] = coefficients[-1]
    for c in coefficients[-2::-1]:
        result = result * w + c
    return result


def _check_frequency(omega, name="omega"):
    """`omega` as a float array, refused unless every value is finite and >= 0 (rad/s)."""
    omega = np.asarray(omega, float)
    if omega.ndim == 0:
        valid = 0.0 <= float(omega) < math.inf
    else:
        # min and max propagate NaN, which fails both comparisons
        valid = omega.size == 0 or (omega.min() >= 0.0 and omega.max() < math.inf)
    if not valid:
        raise ValueError(f"{name} must be finite and >= 0 rad/s, got {omega!r}")
    return omega


def _wavenumber(omega, mass_per_length, bending_stiffness):
    """lambda = (rho omega^2 / EI)^(1/4), 1/length, without forming omega^2."""
    return np.sqrt(omega) * (mass_per_length / bending_stiffness) ** 0.25


def _member_parameters(length, mass_per_length, bending_stiffness):
    """Validated (L, rho, EI) of one bending member."""
    length = positive_number("length", length)
    mass_per_length = positive_number("mass_per_length", mass_per_length, allow_zero=True)
    bending_stiffness = positive_number("bending_stiffness", bending_stiffness)
    return length, mass_per_length, bending_stiffness


# The six series of `_bending_entries` and their common denominator, columns of
# one table (_TERMS x 7) so that one pass sums all of them.  The factors -2
# and 2 of t, u, v are folded into the coefficients (exact: powers of two).
_BENDING_SERIES = np.stack([_SUM_CS, _PRODUCT_SS, -2.0 * _KRYLOV[1], 2.0 * _KRYLOV[2], _DIFFERENCE_CS,
                            2.0 * _KRYLOV[3], _DENOMINATOR], axis=-1)
# Estrin's scheme for the 8 (= _TERMS) terms: (c0 + c1 w) + w^2 (c2 + c3 w)
# + w^4 (...): 9 array operations instead of Horner's 16, as accurate here
# (every term is below the one before, by 5 or more at the largest w).
_ESTRIN_EVEN = _BENDING_SERIES[0::2].copy()         # (4, 7): c0, c2, c4, c6
_ESTRIN_ODD = _BENDING_SERIES[1::2].copy()          # (4, 7): c1, c3, c5, c7
# For `nodal_mass_matrix`: the seven series and their derivatives in w,
# (k + 1) c_{k+1} (the eighth derivative term, 8 c_8 w^7, is below 1e-28 at
# w = SERIES_LIMIT^4 like the series' own neglected terms): 14 columns.
_BENDING_RATE_SERIES = np.concatenate(
    [_BENDING_SERIES, np.vstack([np.arange(1, _TERMS)[:, None] * _BENDING_SERIES[1:],
                                 np.zeros((1, _BENDING_SERIES.shape[1]))])], axis=-1)
_RATE_EVEN = _BENDING_RATE_SERIES[0::2].copy()      # (4, 14)
_RATE_ODD = _BENDING_RATE_SERIES[1::2].copy()

# The member matrix from the six entries: entry index, sign and power of L of
# each of its 16 places (see `_bending_entries`).
_BENDING_PATTERN = np.array([[0, 1, 2, 3], [1, 4, 3, 5], [2, 3, 0, 1], [3, 5, 1, 4]])
_BENDING_SIGN = np.array([[1, 1, 1, 1], [1, 1, -1, 1], [1, -1, 1, -1], [1, 1, -1, 1]], float)
_BENDING_POWER = np.array([[0, 1, 0, 1], [1, 2, 1, 2], [0, 1, 0, 1], [1, 2, 1, 2]])
# the torsion matrix from its two entries (ratio cos, ratio): [[d, -r], [-r, d]]
_TORSION_PATTERN = np.array([[0, 1], [1, 0]])
_TORSION_SIGN = np.array([[1.0, -1.0], [-1.0, 1.0]])


def _bending_length_factors(length):
    """(4, 4): sign times L^p of each place of the member matrix (L**2 as the closed form writes it)."""
    return _BENDING_SIGN * np.array([1.0, length, length**2])[_BENDING_POWER]


def _estrin(even, odd, w):
    """The eight-term series of each column of a table at w (m,): (m, columns), by Estrin's scheme."""
    w = w.reshape(-1, 1, 1)
    pairs = odd * w                                     # (m, 4, columns)
    pairs += even
    w = w * w
    quads = pairs[:, 1::2] * w                          # (m, 2, columns)
    quads += pairs[:, 0::2]
    w = w[:, 0] * w[:, 0]
    result = quads[:, 1] * w                            # (m, columns)
    result += quads[:, 0]
    return result


def _bending_series_entries(beta):
    """The six entries below `SERIES_LIMIT`, shape beta.shape + (6,): the table's series in w = beta^4."""
    result = _estrin(_ESTRIN_EVEN, _ESTRIN_ODD, beta.reshape(-1) ** 4)
    entries = result[:, :6]
    entries /= result[:, 6:]
    return entries.reshape(beta.shape + (6,))


def _closed_trigonometry(b):
    """cos, sin, tanh, sech of b and the products c th, s th, c sech, s sech: the closed form's basis."""
    c, s, th = np.cos(b), np.sin(b), np.tanh(b)
    e = np.exp(-b)
    sc = 2.0 * e / (1.0 + e * e)                    # sech, underflows to 0 cleanly
    return c, s, th, sc, c * th, s * th, c * sc, s * sc


def _bending_closed_entries(b):
    """The six entries at and above `SERIES_LIMIT`, cosh-scaled, shape b.shape + (6,)."""
    c, s, th, sc, cth, sth, csc, ssc = _closed_trigonometry(b)
    denominator = sc - c                            # (1 - c ch) / ch
    b2, b3 = b**2, b**3
    values = np.empty(b.shape + (6,))
    values[..., 0] = b3 * (cth + s)
    values[..., 1] = b2 * sth
    values[..., 2] = -b3 * (ssc + th)
    values[..., 3] = b2 * (1.0 - csc)
    values[..., 4] = b * (s - cth)
    values[..., 5] = b * (th - ssc)
    values /= denominator[..., None]
    return values


def _bending_entries(beta):
    """Dimensionless entries (k11, k12, k13, k14, k22, k24) of the member matrix, shape beta.shape + (6,).

    The physical matrix is EI / L^3 times [[k11, k12 L, k13, k14 L],
    [., k22 L^2, -k14 L, k24 L^2], [., ., k11, -k12 L], [., ., ., k22 L^2]].
    Vectorized: every operation acts on the whole array (the series as one
    Horner pass over a 7-column table), so an array of frequencies costs
    about as many numpy calls as one frequency.
    """
    beta = np.asarray(beta, float)
    small = beta < SERIES_LIMIT
    if small.all():
        return _bending_series_entries(beta)
    if not small.any():
        return _bending_closed_entries(beta)
    entries = np.empty(beta.shape + (6,))
    entries[small] = _bending_series_entries(beta[small])
    large = ~small
    entries[large] = _bending_closed_entries(beta[large])
    return entries


def bending_entries(beta):
    """The six dimensionless entries of a bending member's matrix at beta = lambda L, shape beta.shape + (6,).

    (k11, k12, k13, k14, k22, k24): the physical matrix is EI / L^3 times
    [[k11, k12 L, k13, k14 L], [., k22 L^2, -k14 L, k24 L^2], [., ., k11, -k12 L],
    [., ., ., k22 L^2]]; any array shape of beta >= 0.
    """
    return _bending_entries(beta)


def bending_entry_rates(beta):
    """d/d(beta^4) of `bending_entries`, shape beta.shape + (6,)."""
    return _bending_rates(np.asarray(beta, float))


def torsion_entries(theta):
    """(theta cot theta, theta / sin theta) at theta = omega L sqrt(rho_Ip / GJ), shape theta.shape + (2,).

    The physical matrix is GJ / L [[e0, -e1], [-e1, e0]].
    """
    return _torsion_entries(theta)


def torsion_entry_rates(theta):
    """d/d(theta^2) of `torsion_entries`, shape theta.shape + (2,)."""
    return _torsion_rates(theta)


def _torsion_entries(theta):
    """(theta cos(theta) / sin(theta), theta / sin(theta)), shape theta.shape + (2,); (1, 1) at theta = 0."""
    theta = np.asarray(theta, float)
    entries = np.empty(theta.shape + (2,))
    ratio = entries[..., 1]
    ratio[...] = 1.0
    # theta / sin(theta) is accurate down to the smallest theta; 1 at 0
    np.divide(theta, np.sin(theta), out=ratio, where=theta > 0)
    np.multiply(ratio, np.cos(theta), out=entries[..., 0])
    return entries


def _bending_series_rates(beta):
    """d/dw of the six entries below `SERIES_LIMIT` (w = beta^4), shape beta.shape + (6,).

    (N_i / D)' = (N_i' - (N_i / D) D') / D, every series and derivative
    summed in one Estrin pass; at w = 0 exactly -1/420 (156, 22, 54, -13, 4, -3).
    """
    result = _estrin(_RATE_EVEN, _RATE_ODD, beta.reshape(-1) ** 4)
    denominator, rate = result[:, 6:7], result[:, 13:14]
    entries = result[:, :6] / denominator
    rates = result[:, 7:13] - entries * rate
    rates /= denominator
    return rates.reshape(beta.shape + (6,))


def _bending_closed_rates(b):
    """d/dw of the six entries at and above `SERIES_LIMIT` (w = b^4), shape b.shape + (6,).

    Entry i of the cosh-scaled closed form is b^p g / den (p = 3, 2, 3, 2, 1, 1;
    g and den = sech - cos of `_bending_closed_entries`), so with
    cos' = -sin, sin' = cos, tanh' = sech^2, sech' = -sech tanh,
    d/dw = d/db / (4 b^3) = b^(p-3) ((p / b - den' / den) g + g') / (4 den).
    """
    c, s, th, sc, cth, sth, csc, ssc = _closed_trigonometry(b)
    sc2 = sc * sc
    denominator = sc - c
    g = np.stack([cth + s, sth, -(ssc + th), 1.0 - csc, s - cth, th - ssc], axis=-1)
    g_rate = np.stack([c * sc2 - sth + c, cth + s * sc2, ssc * th - csc - sc2, ssc + csc * th,
                       c + sth - c * sc2, sc2 - csc + ssc * th], axis=-1)
    # (p / b - den' / den) g + g', then times b^(p - 3) / (4 den)
    rates = _CLOSED_POWER / b[..., None] - ((s - sc * th) / denominator)[..., None]
    rates *= g
    rates += g_rate
    rates *= b[..., None] ** (_CLOSED_POWER - 3.0)
    rates /= (4.0 * denominator)[..., None]
    return rates


# the power p of b in each closed-form entry
_CLOSED_POWER = np.array([3.0, 2.0, 3.0, 2.0, 1.0, 1.0])


def _bending_rates(beta):
    """d/d(beta^4) of the six `_bending_entries`, shape beta.shape + (6,).

    Both branches at every beta (each clamped to its side of `SERIES_LIMIT`),
    then the right one chosen: cheaper than gathering the two sets for the
    few dozen frequencies of a mode set, and elementwise, so each beta's
    result is the same alone or in an array.
    """
    beta = np.asarray(beta, float)
    small = (beta < SERIES_LIMIT)[..., None]
    if small.all():
        return _bending_series_rates(beta)
    if not small.any():
        return _bending_closed_rates(beta)
    return np.where(small, _bending_series_rates(np.minimum(beta, SERIES_LIMIT)),
                    _bending_closed_rates(np.maximum(beta, SERIES_LIMIT)))


def _bending_series_entries_and_rates(beta):
    """`_bending_series_entries` and `_bending_series_rates` from one Estrin pass (the same, value for value)."""
    result = _estrin(_RATE_EVEN, _RATE_ODD, beta.reshape(-1) ** 4)
    denominator, rate = result[:, 6:7], result[:, 13:14]
    entries = result[:, :6] / denominator
    rates = result[:, 7:13] - entries * rate
    rates /= denominator
    return entries.reshape(beta.shape + (6,)), rates.reshape(beta.shape + (6,))


def _bending_closed_entries_and_rates(b):
    """`_bending_closed_entries` and `_bending_closed_rates` in one pass (the same to round-off).

    Entry i is b^p g_i / den (`_bending_closed_rates`): the trigonometry, g,
    b^p and 1 / den serve both.
    """
    c, s, th, sc, cth, sth, csc, ssc = _closed_trigonometry(b)
    reciprocal = (1.0 / (sc - c))[..., None]        # 1 / den
    g = np.stack([cth + s, sth, -(ssc + th), 1.0 - csc, s - cth, th - ssc], axis=-1)
    b = b[..., None]
    power = b ** _CLOSED_POWER
    entries = g * power
    entries *= reciprocal
    sc2 = sc * sc
    g_rate = np.stack([c * sc2 - sth + c, cth + s * sc2, ssc * th - csc - sc2, ssc + csc * th,
                       c + sth - c * sc2, sc2 - csc + ssc * th], axis=-1)
    # ((p / b - den' / den) g + g') b^(p - 3) / (4 den)
    rates = _CLOSED_POWER / b - (s - sc * th)[..., None] * reciprocal
    rates *= g
    rates += g_rate
    rates *= power
    rates *= reciprocal / (4.0 * b**3)
    return entries, rates


def _bending_entries_and_rates(beta):
    """(`_bending_entries`, `_bending_rates`) of beta in one pass, the same to round-off.

    For the Newton steps of the general solver, which need K and -dK/d(omega^2)
    at the same frequencies: one series pass and one set of trigonometric
    functions serve both.
    """
    beta = np.asarray(beta, float)
    small = beta < SERIES_LIMIT
    if small.all():
        return _bending_series_entries_and_rates(beta)
    if not small.any():
        return _bending_closed_entries_and_rates(beta)
    series = _bending_series_entries_and_rates(np.minimum(beta, SERIES_LIMIT))
    closed = _bending_closed_entries_and_rates(np.maximum(beta, SERIES_LIMIT))
    small = small[..., None]
    return np.where(small, series[0], closed[0]), np.where(small, series[1], closed[1])


#: Below this theta = kL the torsion rates are summed as series in theta^2
#: (the closed form's 2 theta - sin 2 theta cancels like theta^3; at 0.5 it
#: loses a factor 6, and nine terms of the series are exact to round-off).
_TORSION_SERIES_LIMIT = 0.5
_TORSION_TERMS = 9
# (2 theta - sin 2 theta) / (4 theta^3) = sum_k>=1 (-1)^(k+1) 2^(2k-1) x^(k-1) / (2k+1)!, x = theta^2
_TORSION_DIAGONAL = np.array([(-1) ** (k + 1) * 2.0 ** (2 * k - 1) / math.factorial(2 * k + 1)
                              for k in range(1, _TORSION_TERMS + 1)])
# (sin theta - theta cos theta) / (2 theta^3) = sum_k>=1 (-1)^(k+1) k x^(k-1) / (2k+1)!
_TORSION_COUPLING = np.array([(-1) ** (k + 1) * k / math.factorial(2 * k + 1)
                              for k in range(1, _TORSION_TERMS + 1)])
_TORSION_RATE_TABLE = np.stack([_TORSION_DIAGONAL, _TORSION_COUPLING], axis=-1)


def _torsion_rates(theta):
    """d/d(theta^2) of the two `_torsion_entries`, shape theta.shape + (2,); (-1/3, 1/6) at theta = 0.

    d(theta cot theta)/d(theta^2) = -(theta - sin cos) / (2 theta sin^2) and
    d(theta / sin theta)/d(theta^2) = (sin - theta cos) / (2 theta sin^2):
    each (its series / theta^3 below `_TORSION_SERIES_LIMIT`) times (theta / sin)^2.
    """
    theta = np.asarray(theta, float)
    return _torsion_rates_with(theta, _torsion_entries(theta))


def _torsion_entries_and_rates(theta):
    """(`_torsion_entries`, `_torsion_rates`) of theta, the entries computed once."""
    theta = np.asarray(theta, float)
    entries = _torsion_entries(theta)
    return entries, _torsion_rates_with(theta, entries)


def _torsion_rates_with(theta, entries):
    """`_torsion_rates` of theta given its `_torsion_entries` (whose theta / sin theta it uses)."""
    small = (theta < _TORSION_SERIES_LIMIT)[..., None]
    if small.all():
        scaled = _horner(_TORSION_RATE_TABLE, (theta**2)[..., None])
    elif not small.any():
        scaled = _torsion_closed_rates(theta)
    else:
        # both branches, each on its side of the limit (as in `_bending_rates`)
        below = np.minimum(theta, _TORSION_SERIES_LIMIT)
        scaled = np.where(small, _horner(_TORSION_RATE_TABLE, (below * below)[..., None]),
                          _torsion_closed_rates(np.maximum(theta, _TORSION_SERIES_LIMIT)))
    ratio = entries[..., 1:]
    rates = scaled * (ratio * ratio)
    rates[..., 0] = -rates[..., 0]
    return rates


def _torsion_closed_rates(t):
    """((t - sin cos) / (2 t^3), (sin - t cos) / (2 t^3)), shape t.shape + (2,), t >= `_TORSION_SERIES_LIMIT`."""
    s, c = np.sin(t), np.cos(t)
    scaled = np.empty(t.shape + (2,))
    scaled[..., 0] = t - s * c
    scaled[..., 1] = s - t * c
    scaled /= (2.0 * t**3)[..., None]
    return scaled


def bending_dynamic_stiffness(omega, length, mass_per_length, bending_stiffness):
    """Exact dynamic stiffness of one uniform Euler-Bernoulli bending member.

    Parameters
    ----------
    omega : float or array_like, shape (...)
        Frequency, rad/s, >= 0.
    length : float
        Member length L (ft or m), > 0.
    mass_per_length : float
        rho (slug/ft or kg/m), >= 0.
    bending_stiffness : float
        EI (lb ft^2 or N m^2), > 0.

    Returns
    -------
    ndarray, shape (..., 4, 4), symmetric
        K such that K @ (u(0), u'(0), u(L), u'(L)) are the end forces
        (shear force along u, moment conjugate to the slope) applied to the
        member, for a motion u(x) cos(omega t) of the free beam.  Physical
        units (force/length, force, force x length).  Poles at the
        clamped-clamped frequencies (1 - cos(beta) cosh(beta) = 0).

    Notes
    -----
    beta = L (rho omega^2 / EI)^(1/4).  Accurate to about 4e-16 of the
    matrix norm at a given beta (series below `SERIES_LIMIT`, cosh-scaled
    closed form above), plus about beta * eps from rounding beta; finite
    for any beta.  Below `SERIES_LIMIT` the entries are
    EI / L^3 times A/d, C L/d, -2t/d, 2u L/d, B L^2/d, 2v L^2/d, with
    d = (1 - c ch)/b^4, A = (c sh + s ch)/b, B = (s ch - c sh)/b^3,
    C = s sh / b^2 and t, u, v the scaled Krylov-Duncan functions T/b,
    U/b^2, V/b^3; each sums its own series in b^4 (12, 6L, -12, 6L, 4L^2,
    2L^2 at b = 0).

    Examples
    --------
    >>> k = bending_dynamic_stiffness(0.0, 2.0, 1.0, 8.0)     # EI / L^3 = 1
    >>> print(k.round(12))
    [[ 12.  12. -12.  12.]
     [ 12.  16. -12.   8.]
     [-12. -12.  12. -12.]
     [ 12.   8. -12.  16.]]
    """
    omega = _check_frequency(omega)
    return _bending_matrix(omega, *_member_parameters(length, mass_per_length, bending_stiffness))


def _bending_matrix(omega, length, rho, ei):
    """`bending_dynamic_stiffness` of validated arguments, shape omega.shape + (4, 4)."""
    beta = length * _wavenumber(omega, rho, ei)
    entries = _bending_entries(beta)
    return (ei / length**3) * (entries[..., _BENDING_PATTERN] * _bending_length_factors(length))


def _bending_mass(omega, length, rho, ei):
    """-dk/d(omega^2) of `_bending_matrix`, shape omega.shape + (4, 4): rho L times -d(entries)/d(beta^4)."""
    beta = length * _wavenumber(omega, rho, ei)
    rates = _bending_rates(beta)
    return -(rho * length) * (rates[..., _BENDING_PATTERN] * _bending_length_factors(length))


def bending_clamped_count(omega, length, mass_per_length, bending_stiffness):
    """Clamped-clamped natural frequencies of a bending member strictly below omega.

    Parameters
    ----------
    omega : float
        rad/s, >= 0.
    length, mass_per_length, bending_stiffness : float
        L, rho, EI as in `bending_dynamic_stiffness`.

    Returns
    -------
    int
        The member's J0 in the Wittrick-Williams count: the number of
        roots of cos(beta) cosh(beta) = 1, beta > 0, below
        beta = L (rho omega^2 / EI)^(1/4).

    Examples
    --------
    >>> bending_clamped_count(4.8**2, 1.0, 1.0, 1.0)           # first root 4.7300
    1
    """
    omega = _check_frequency(omega)
    return _bending_count(omega, *_member_parameters(length, mass_per_length, bending_stiffness))


def _bending_count(omega, length, rho, ei):
    """`bending_clamped_count` of validated arguments."""
    beta = np.asarray(length * _wavenumber(omega, rho, ei))
    # below pi there is no root (the first is 4.73); the general formula's
    # sign of sech - cos is round-off there for tiny beta
    count = np.where(beta < np.pi, 0, clamped_clamped_count(beta))
    return int(count) if count.ndim == 0 else count


def _torsion_parameters(length, torsional_stiffness, polar_inertia_per_length):
    length = positive_number("length", length)
    gj = positive_number("torsional_stiffness", torsional_stiffness)
    rho_ip = positive_number("polar_inertia_per_length", polar_inertia_per_length, allow_zero=True)
    return length, gj, rho_ip


def torsion_dynamic_stiffness(omega, length, torsional_stiffness, polar_inertia_per_length):
    """Exact dynamic stiffness of one uniform Saint-Venant torsion member.

    Parameters
    ----------
    omega : float or array_like, shape (...)
        rad/s, >= 0.
    length : float
        L, > 0.
    torsional_stiffness : float
        GJ (lb ft^2 or N m^2), > 0.
    polar_inertia_per_length : float
        rho_Ip, polar mass moment of inertia per length (slug ft or kg m), >= 0.

    Returns
    -------
    ndarray, shape (..., 2, 2), symmetric
        On (phi(0), phi(L)), torques about e:
        GJ k / sin(kL) [[cos kL, -1], [-1, cos kL]], k = omega sqrt(rho_Ip / GJ);
        GJ / L [[1, -1], [-1, 1]] at kL = 0.  Poles at kL = n pi.

    Examples
    --------
    >>> print(torsion_dynamic_stiffness(0.0, 2.0, 4.0, 1.0))
    [[ 2. -2.]
     [-2.  2.]]
    """
    omega = _check_frequency(omega)
    return _torsion_matrix(omega, *_torsion_parameters(length, torsional_stiffness, polar_inertia_per_length))


def _torsion_mass(omega, length, gj, rho_ip):
    """-dk/d(omega^2) of `_torsion_matrix`, shape omega.shape + (2, 2)."""
    theta = omega * length * math.sqrt(rho_ip / gj)
    rates = _torsion_rates(theta)
    return -(rho_ip * length) * (rates[..., _TORSION_PATTERN] * _TORSION_SIGN)


def _torsion_matrix(omega, length, gj, rho_ip):
    """`torsion_dynamic_stiffness` of validated arguments, shape omega.shape + (2, 2)."""
    theta = omega * length * math.sqrt(rho_ip / gj)
    entries = _torsion_entries(theta)
    return (gj / length) * (entries[..., _TORSION_PATTERN] * _TORSION_SIGN)


def torsion_clamped_count(omega, length, torsional_stiffness, polar_inertia_per_length):
    """Fixed-fixed torsion frequencies (kL = n pi, n >= 1) strictly below omega.

    Parameters
    ----------
    omega : float
        rad/s, >= 0.
    length, torsional_stiffness, polar_inertia_per_length : float
        As in `torsion_dynamic_stiffness`.

    Returns
    -------
    int

    Examples
    --------
    >>> torsion_clamped_count(3.5, 1.0, 1.0, 1.0)             # pi < 3.5
    1
    """
    omega = _check_frequency(omega)
    return _torsion_count(omega, *_torsion_parameters(length, torsional_stiffness, polar_inertia_per_length))


def _torsion_count(omega, length, gj, rho_ip):
    """`torsion_clamped_count` of validated arguments."""
    theta = omega * length * math.sqrt(rho_ip / gj)
    count = np.where(theta > 0, np.ceil(theta / np.pi) - 1, 0).astype(int)
    return int(count) if count.ndim == 0 else count


def _torsionally_rigid(boom):
    return boom.torsional_stiffness is None


def tip_dof_names(boom):
    """Names of the tip DOFs of `boom`, in the order of the nodal matrix.

    Parameters
    ----------
    boom : object
        With attribute `torsional_stiffness` (None = torsionally rigid).

    Returns
    -------
    tuple of str
        ("u_1", "u_2", "theta_e", "theta_1", "theta_2"), without "theta_e"
        when the boom is torsionally rigid (its twist is the root's).

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> tip_dof_names(SimpleNamespace(torsional_stiffness=None))
    ('u_1', 'u_2', 'theta_1', 'theta_2')
    """
    if _torsionally_rigid(boom):
        return ("u_1", "u_2", "theta_1", "theta_2")
    return ("u_1", "u_2", "theta_e", "theta_1", "theta_2")


@dataclass(frozen=True, eq=False)
class Member:
    """One exact member of a boom and where it sits in the boom's nodal matrix.

    Attributes
    ----------
    kind : str
        "bending" (end DOFs (u(0), u'(0), u(L), u'(L))) or "torsion"
        ((phi(0), phi(L))).
    length : float
        L (ft or m).
    inertia_per_length : float
        rho (bending, slug/ft or kg/m) or rho_Ip (torsion, slug ft or kg m).
    stiffness : float
        EI or GJ (lb ft^2 or N m^2).
    gather : ndarray, shape (d, 6 + nt), read-only
        The member's end DOFs from the boom's nodal vector (d = 4 or 2):
        one +-1 per row; plane 2's slopes u2' = -theta_1 carry the minus.
    dofs, signs : ndarray, shape (d,), read-only
        The same as nodal indices and signs: gather[i, dofs[i]] = signs[i].
    """
    kind: str
    length: float
    inertia_per_length: float
    stiffness: float
    gather: np.ndarray = field(repr=False)
    dofs: np.ndarray = field(repr=False)
    signs: np.ndarray = field(repr=False)

    def matrix(self, omega):
        """The member's exact dynamic stiffness k(omega), shape omega.shape + (d, d) (no check of omega)."""
        omega = np.asarray(omega, float)
        if self.kind == "bending":
            return _bending_matrix(omega, self.length, self.inertia_per_length, self.stiffness)
        return _torsion_matrix(omega, self.length, self.stiffness, self.inertia_per_length)

    def mass_matrix(self, omega):
        """-dk/d(omega^2) of `matrix`, shape omega.shape + (d, d) (no check of omega); the consistent mass at 0."""
        omega = np.asarray(omega, float)
        if self.kind == "bending":
            return _bending_mass(omega, self.length, self.inertia_per_length, self.stiffness)
        return _torsion_mass(omega, self.length, self.stiffness, self.inertia_per_length)

    def clamped_count(self, omega):
        """The member's clamped-clamped frequencies strictly below omega: int, or int array of omega's shape."""
        omega = np.asarray(omega, float)
        if self.kind == "bending":
            return _bending_count(omega, self.length, self.inertia_per_length, self.stiffness)
        return _torsion_count(omega, self.length, self.stiffness, self.inertia_per_length)


def _read_only(array):
    array = np.array(array, float)
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class BoomAssembly:
    """One boom, checked once, with its nodal dynamic stiffness split into constant parts.

    K(omega) = -omega^2 `mass` + sum over `members` of G_m^T k_m(omega) G_m,
    on the nodal DOFs: root (u_e, u_1, u_2, theta_e, theta_1, theta_2), then
    `tip_dof_names`.  Built by `boom_assembly`; every function of this
    module that takes a boom also takes its assembly (and then checks
    nothing of the boom again).

    Attributes
    ----------
    name : str or None
        The boom's name, if it has one.
    length, mass_per_length, bending_stiffness, torsional_stiffness,
    polar_inertia_per_length, tip_mass, tip_inertia
        The boom's validated attributes (bending_stiffness a pair of floats,
        torsional_stiffness None when torsionally rigid, tip_inertia a
        symmetric read-only 3x3 array): an assembly reads as its boom.
    tip_dof_names : tuple of str
        As `tip_dof_names` of the boom.
    mass : ndarray, shape (6 + nt, 6 + nt), symmetric, read-only
        Every -omega^2 term outside the members: the axial rigid mass rho L
        (with the tip mass) on u_e, the rigid twist's rho_Ip L on the root's
        theta_e when torsionally rigid, and the tip body blockdiag(m_t I3, J_t)
        on the tip's (u_e, u_1, u_2, theta_e, theta_1, theta_2).
    members : tuple of Member
        Bending in plane 1 (u_1, theta_2), bending in plane 2 (u_2, -theta_1),
        then torsion (theta_e) unless torsionally rigid.
    """
    name: object
    length: float
    mass_per_length: float
    bending_stiffness: tuple
    torsional_stiffness: object
    polar_inertia_per_length: float
    tip_mass: float
    tip_inertia: np.ndarray = field(repr=False)
    tip_dof_names: tuple = ()
    mass: np.ndarray = field(default=None, repr=False)
    members: tuple = field(default=(), repr=False)
    # tip DOF name -> nodal index; the tip's twist index (the root's when rigid)
    tip_index: dict = field(default=None, repr=False)
    tip_twist_index: int = field(default=_THETA_E, repr=False)
    # the fast path of `nodal_dynamic_stiffness`: see `_scatter_tables`
    _tables: tuple = field(default=None, repr=False)

    @property
    def size(self):
        """6 + nt, the order of the nodal matrix."""
        return 6 + len(self.tip_dof_names)

    @property
    def bending_lengths(self):
        """L of each bending member, shape (nb,) (ft or m)."""
        return self._tables.bending_length

    @property
    def bending_scales(self):
        """(rho / EI)^(1/4) of each bending member, shape (nb,): beta = L sqrt(omega) times this."""
        return self._tables.bending_scale

    @property
    def torsion(self):
        """(L, sqrt(rho_Ip / GJ)) of the torsion member (theta = omega times their product), or None."""
        return self._tables.twist

    def entry_basis(self):
        """The nodal matrices as linear maps of the members' dimensionless entries.

        Returns
        -------
        stiffness : ndarray, shape (E, 6 + nt, 6 + nt)
            K(omega) = sum_j e_j(omega) stiffness[j] - omega^2 mass, with
            e = (`bending_entries` of each bending member, then
            `torsion_entries` of the torsion member), E = 6 nb (+ 2).
        rates : ndarray, shape (E, 6 + nt, 6 + nt)
            -dK/d(omega^2) = sum_j r_j(omega) rates[j] + mass, with r the
            `bending_entry_rates` and `torsion_entry_rates` in the same order.
        mass : ndarray, shape (6 + nt, 6 + nt)
            As the attribute `mass`.
        """
        t = self._tables
        count = 6 * len(t.bending_length) + (2 if t.twist is not None else 0)
        stiffness = np.zeros((count, self.size * self.size))
        rates = np.zeros((count, self.size * self.size))
        np.add.at(stiffness, (t.source, t.positions), t.factor * t.coefficient)
        np.add.at(rates, (t.source, t.positions), t.factor * t.rate_coefficient)
        shape = (count, self.size, self.size)
        return stiffness.reshape(shape), rates.reshape(shape), np.array(self.mass)


class _Tables(NamedTuple):
    """The constants of `_nodal`: see `_scatter_tables`."""
    bending_length: np.ndarray      # (nb,) L of each bending member
    bending_scale: np.ndarray       # (nb,) (rho / EI)^(1/4): beta = L (sqrt(omega) scale)
    twist: object                   # (L, sqrt(rho_Ip / GJ)) of the torsion member, or None
    positions: np.ndarray           # flat places of the member entries in the nodal matrix
    source: np.ndarray              # their entry in (bending entries of each member, torsion entries)
    factor: np.ndarray              # sign L^p of the place in the member matrix
    coefficient: np.ndarray         # sign sign EI / L^3 (bending) or GJ / L (torsion)
    rate_coefficient: np.ndarray    # -sign sign rho L (bending) or -rho_Ip L (torsion): of the mass matrix
    mass_positions: np.ndarray      # flat places of the nonzero mass entries
    mass_values: np.ndarray         # and their values


def _scatter_tables(members, mass):
    """Flat positions and factors that build K(omega) from the members' entries.

    Each member matrix is a fixed pattern of a few entries (6 for bending,
    2 for torsion) times constants; the members' DOFs are disjoint, so each
    place of the nodal matrix holds at most one member entry.  K is then
    entries[:, source] * factor * coefficient written at `positions`, plus
    -omega^2 times the mass at its nonzero places: a handful of array
    operations for any number of frequencies, and the same rounding as
    sign (EI / L^3) (k L^p) sign of G^T k G.
    """
    size = mass.shape[0]
    bending = [m for m in members if m.kind == "bending"]
    torsion = [m for m in members if m.kind == "torsion"]
    positions, source, factor, coefficient, rate_coefficient = [], [], [], [], []
    for number, member in enumerate(bending):
        d = member.dofs
        positions.append((d[:, None] * size + d[None, :]).ravel())
        source.append((6 * number + _BENDING_PATTERN).ravel())
        factor.append(_bending_length_factors(member.length).ravel())
        signs = member.signs[:, None] * member.signs[None, :]
        coefficient.append((signs * (member.stiffness / member.length**3)).ravel())
        rate_coefficient.append((signs * -(member.inertia_per_length * member.length)).ravel())
    for member in torsion:
        d = member.dofs
        positions.append((d[:, None] * size + d[None, :]).ravel())
        source.append((6 * len(bending) + _TORSION_PATTERN).ravel())
        factor.append(_TORSION_SIGN.ravel())
        coefficient.append(np.full(4, member.stiffness / member.length))
        rate_coefficient.append(np.full(4, -(member.inertia_per_length * member.length)))
    flat_mass = mass.ravel()
    mass_positions = np.flatnonzero(flat_mass)
    twist = None if not torsion else (torsion[0].length, math.sqrt(torsion[0].inertia_per_length
                                                                   / torsion[0].stiffness))
    return _Tables(np.array([m.length for m in bending]),
                   np.array([(m.inertia_per_length / m.stiffness) ** 0.25 for m in bending]),
                   twist, np.concatenate(positions), np.concatenate(source), np.concatenate(factor),
                   np.concatenate(coefficient), np.concatenate(rate_coefficient), mass_positions,
                   flat_mass[mass_positions].copy())


def boom_assembly(boom):
    """Check a boom's attributes once and split its nodal dynamic stiffness into constant parts.

    Parameters
    ----------
    boom : object
        Attributes `length`, `mass_per_length`, `bending_stiffness`
        (EI_1, EI_2), `torsional_stiffness` (GJ or None),
        `polar_inertia_per_length`, `tip_mass`, `tip_inertia` (3x3, about
        the tip point, (e, a1, a2) axes), optionally `name`; or a
        `BoomAssembly` (returned as it is).

    Returns
    -------
    BoomAssembly
        Frozen; K(omega) = -omega^2 mass + sum_m G_m^T k_m(omega) G_m.

    Raises
    ------
    ValueError
        Naming the attribute (and the boom, if named) and the accepted range.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> boom = SimpleNamespace(length=2.0, mass_per_length=0.5, bending_stiffness=(3.0, 7.0),
    ...                        torsional_stiffness=None, polar_inertia_per_length=0.0,
    ...                        tip_mass=0.25, tip_inertia=np.zeros((3, 3)))
    >>> assembly = boom_assembly(boom)
    >>> [m.kind for m in assembly.members], assembly.tip_dof_names, float(assembly.mass[0, 0])
    (['bending', 'bending'], ('u_1', 'u_2', 'theta_1', 'theta_2'), 1.25)
    >>> assembly.members[1].gather[:, [2, 4, 7, 8]]       # plane 2: (u_2, -theta_1) at root and tip
    array([[ 1.,  0.,  0.,  0.],
           [ 0., -1.,  0.,  0.],
           [ 0.,  0.,  1.,  0.],
           [ 0.,  0.,  0., -1.]])
    """
    if isinstance(boom, BoomAssembly):
        return boom
    label = getattr(boom, "name", None)

    def quantity(attribute):
        return f"{attribute} of boom {label!r}" if label else f"boom.{attribute}"

    def number(attribute, allow_zero=False):
        return positive_number(quantity(attribute), getattr(boom, attribute), allow_zero=allow_zero)

    length = number("length")
    rho = number("mass_per_length", allow_zero=True)
    try:
        stiffness = np.asarray(boom.bending_stiffness, object)
    except (TypeError, ValueError):
        stiffness = np.empty(0, object)
    if stiffness.shape != (2,):
        raise ValueError(f"{quantity('bending_stiffness')} must be a pair (EI_1, EI_2), got {boom.bending_stiffness!r}")
    # each value as given, so that a bool, a string or a complex number is refused like any other quantity's
    ei = tuple(positive_number(quantity(f"bending_stiffness[{i}]"), value) for i, value in enumerate(stiffness))
    gj = None if _torsionally_rigid(boom) else number("torsional_stiffness")
    rho_ip = number("polar_inertia_per_length", allow_zero=True)
    tip_mass = number("tip_mass", allow_zero=True)
    tip_inertia = np.asarray(boom.tip_inertia, float)
    if tip_inertia.shape != (3, 3) or not np.all(np.isfinite(tip_inertia)):
        raise ValueError(f"{quantity('tip_inertia')} must be a finite 3x3 array, got {boom.tip_inertia!r}")
    # np.allclose(tip_inertia, tip_inertia.T, rtol=1e-12, atol=1e-14 max|J|) of a finite array, written out
    transposed = np.abs(tip_inertia.T)
    if not np.all(np.abs(tip_inertia - tip_inertia.T) <= 1e-14 * transposed.max() + 1e-12 * transposed):
        raise ValueError(f"{quantity('tip_inertia')} must be symmetric, got {boom.tip_inertia!r}")
    tip_inertia = _read_only(0.5 * (tip_inertia + tip_inertia.T))

    names = tip_dof_names(boom)
    tip = {name: 6 + i for i, name in enumerate(names)}
    theta_e_tip = tip.get("theta_e", _THETA_E)
    size = 6 + len(names)

    def member(kind, inertia, member_stiffness, dofs, signs):
        dofs = np.array(dofs)
        gather = np.zeros((len(dofs), size))
        gather[np.arange(len(dofs)), dofs] = signs
        dofs.setflags(write=False)
        return Member(kind, length, inertia, member_stiffness, _read_only(gather), dofs, _read_only(signs))

    # plane 1 (u1, EI_1): u1' = theta_2; plane 2 (u2, EI_2): u2' = -theta_1
    members = [member("bending", rho, ei[0], [_U_1, _THETA_2, tip["u_1"], tip["theta_2"]], [1.0, 1.0, 1.0, 1.0]),
               member("bending", rho, ei[1], [_U_2, _THETA_1, tip["u_2"], tip["theta_1"]], [1.0, -1.0, 1.0, -1.0])]
    mass = np.zeros((size, size))
    if gj is None:
        # the whole boom twists with the root
        mass[_THETA_E, _THETA_E] = rho_ip * length
    else:
        members.append(member("torsion", rho_ip, gj, [_THETA_E, tip["theta_e"]], [1.0, 1.0]))
    # inextensible: every point moves axially with the root
    mass[_U_E, _U_E] = rho * length
    # tip body, centre of mass at the tip point: no translation-rotation coupling
    translation = np.array([_U_E, tip["u_1"], tip["u_2"]])
    rotation = np.array([theta_e_tip, tip["theta_1"], tip["theta_2"]])
    mass[translation, translation] += tip_mass                      # tip_mass I3 on the translations
    mass[rotation[:, None], rotation[None, :]] += tip_inertia
    mass = _read_only(mass)
    members = tuple(members)
    return BoomAssembly(label, length, rho, ei, gj, rho_ip, tip_mass, tip_inertia, names, mass, members,
                        tip, theta_e_tip, _scatter_tables(members, mass))


def _boom_data(boom):
    """The `BoomAssembly` of `boom` (checked once; an assembly passes through)."""
    return boom if isinstance(boom, BoomAssembly) else boom_assembly(boom)


def _bending_maps(data):
    """Per bending plane: nodal indices and signs of (u(0), u'(0), u(L), u'(L))."""
    return [(m.dofs, m.signs) for m in data.members if m.kind == "bending"]


def _scalar_frequency(omega):
    omega = _check_frequency(omega)
    if omega.ndim != 0:
        raise ValueError(f"omega must be a scalar frequency in rad/s, got shape {omega.shape}")
    return float(omega)


def _scatter(omega, data, rates):
    """K (rates False) or -dK/d(omega^2) (rates True) of an assembly at checked omega.

    Shape omega.shape + (size, size): the members' dimensionless entries (or
    their rates) for all frequencies at once, written at their places with
    their constants, plus the assembly's constant mass (times -omega^2 in K).
    """
    tables = data._tables
    omega = np.asarray(omega, float)
    flat = omega.reshape(-1)
    n, size = flat.size, data.size
    # the bending members together: beta = L (sqrt(omega) (rho / EI)^(1/4)), shape (n, nb)
    beta = tables.bending_length * (np.sqrt(flat)[:, None] * tables.bending_scale)
    entries = (_bending_rates if rates else _bending_entries)(beta).reshape(n, 6 * beta.shape[1])
    if tables.twist is not None:
        # theta = omega L sqrt(rho_Ip / GJ), in the order of `_torsion_matrix`
        length, rate = tables.twist
        twist = (_torsion_rates if rates else _torsion_entries)(flat * length * rate)
        entries = np.concatenate([entries, twist], axis=-1)
    coefficient = tables.rate_coefficient if rates else tables.coefficient
    k = np.zeros((n, size * size))
    k[:, tables.positions] = (entries[:, tables.source] * tables.factor) * coefficient
    if rates:
        k[:, tables.mass_positions] += tables.mass_values
    else:
        k[:, tables.mass_positions] += (-(flat * flat))[:, None] * tables.mass_values
    return k.reshape(omega.shape + (size, size))


def _nodal(omega, data):
    """The nodal dynamic stiffness of an assembly at checked omega, shape omega.shape + (size, size)."""
    return _scatter(omega, data, rates=False)


def _nodal_mass(omega, data):
    """-dK/d(omega^2) of `_nodal` at checked omega, shape omega.shape + (size, size)."""
    return _scatter(omega, data, rates=True)


def nodal_dynamic_stiffness(omega, boom):
    """Dynamic stiffness of one boom on its root and tip DOFs, boom-local axes.

    Parameters
    ----------
    omega : float or array_like, shape (n,)
        rad/s, >= 0.
    boom : object or BoomAssembly
        Attributes `length`, `mass_per_length`, `bending_stiffness`
        (EI_1, EI_2), `torsional_stiffness` (GJ or None),
        `polar_inertia_per_length`, `tip_mass`, `tip_inertia` (3x3, about
        the tip point, (e, a1, a2) axes); or its `boom_assembly` (faster
        when called many times: the boom is checked once).

    Returns
    -------
    ndarray, shape (6 + nt, 6 + nt) or (n, 6 + nt, 6 + nt), symmetric
        -omega^2 mass + sum_m G_m^T k_m(omega) G_m (`BoomAssembly`).
        Rows and columns: root (u_e, u_1, u_2, theta_e, theta_1, theta_2),
        then the nt tip DOFs of `tip_dof_names`.  Bending members on
        (u_1, theta_2) and (u_2, -theta_1), the torsion member on theta_e
        (or the rigid twist's polar inertia on the root's theta_e), the
        axial mass rho L on u_e, and the tip body -omega^2 blockdiag(m_t I3, J_t)
        on the tip's (u_e = root u_e, u_1, u_2, theta_e, theta_1, theta_2).

    Notes
    -----
    Vectorized over omega: all members at all frequencies in a fixed number
    of array operations; each frequency's matrix is the same, bit for bit,
    whether it is computed alone or in an array.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> boom = SimpleNamespace(length=2.0, mass_per_length=0.5, bending_stiffness=(3.0, 7.0),
    ...                        torsional_stiffness=None, polar_inertia_per_length=0.0,
    ...                        tip_mass=0.25, tip_inertia=np.zeros((3, 3)))
    >>> k = nodal_dynamic_stiffness(2.0, boom)
    >>> k.shape, float(k[0, 0])                     # -omega^2 (rho L + m_t)
    ((10, 10), -5.0)
    >>> nodal_dynamic_stiffness([0.0, 1.0, 2.0], boom_assembly(boom)).shape
    (3, 10, 10)
    """
    return _nodal(_check_frequency(omega), _boom_data(boom))


def nodal_mass_matrix(omega, boom):
    """The boom's exact frequency-dependent mass matrix -dK/d(omega^2) on its root and tip DOFs.

    Parameters
    ----------
    omega : float or array_like, shape (n,)
        rad/s, >= 0.
    boom : object or BoomAssembly
        As in `nodal_dynamic_stiffness`.

    Returns
    -------
    ndarray, shape (6 + nt, 6 + nt) or (n, 6 + nt, 6 + nt), symmetric
        M(omega) = mass - sum_m G_m^T dk_m/d(omega^2) G_m, the exact
        derivative of `nodal_dynamic_stiffness` (mass x length^2 per unit
        amplitude product, in its rows and columns).  q^T M(omega) q is the
        kinetic-energy mass of the exact dynamic shape with nodal values q
        at omega, `boom_mass_product(omega, q, omega, q, boom)` (Wittrick &
        Williams 1971), without quadrature.  At omega = 0 each member's
        block is its consistent mass matrix (rho L / 420 [[156, 22 L, 54,
        -13 L], ...], rho_Ip L / 6 [[2, 1], [1, 2]]).  inf or nan at a
        member's clamped-clamped frequency, like K.

    Notes
    -----
    Analytic derivatives d/d(beta^4) of every entry: below `SERIES_LIMIT`
    the series and their term-by-term derivatives in one Estrin pass, above
    it the derivative of the cosh-scaled closed form; torsion as a series in
    (kL)^2 below kL = 0.5.  About 1e-15 of the matrix norm against mpmath
    (plus beta * eps from rounding beta).  Vectorized over omega like
    `nodal_dynamic_stiffness`: each frequency's matrix is the same, bit for
    bit, alone or in an array.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> boom = SimpleNamespace(length=2.0, mass_per_length=0.5, bending_stiffness=(3.0, 7.0),
    ...                        torsional_stiffness=None, polar_inertia_per_length=0.0,
    ...                        tip_mass=0.25, tip_inertia=np.zeros((3, 3)))
    >>> m = nodal_mass_matrix(0.0, boom)
    >>> float(m[0, 0]), round(float(m[1, 1]), 12)       # rho L + m_t; 156 rho L / 420
    (1.25, 0.371428571429)
    >>> q = np.zeros(10); q[1] = 1.0; q[6] = 1.0         # ends translated along a1
    >>> round(float(q @ nodal_mass_matrix(3.0, boom) @ q), 12) == round(boom_mass_product(3.0, q, 3.0, q, boom), 12)
    True
    """
    return _nodal_mass(_check_frequency(omega), _boom_data(boom))


def member_clamped_count(omega, boom):
    """The boom's members' clamped-clamped frequencies strictly below omega (J0 of Wittrick-Williams).

    Parameters
    ----------
    omega : float or array_like, shape (n,)
        rad/s, >= 0.
    boom : object or BoomAssembly
        As in `nodal_dynamic_stiffness`.

    Returns
    -------
    int or ndarray of int, shape (n,)
        Sum over the members (two bending planes, torsion unless rigid) of
        `bending_clamped_count` and `torsion_clamped_count`.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> boom = SimpleNamespace(length=1.0, mass_per_length=1.0, bending_stiffness=(1.0, 4.0),
    ...                        torsional_stiffness=None, polar_inertia_per_length=0.0,
    ...                        tip_mass=0.0, tip_inertia=np.zeros((3, 3)))
    >>> member_clamped_count([4.72**2, 4.74**2, 2 * 4.74**2], boom)   # first root beta = 4.7300
    array([0, 1, 2])
    """
    omega = _check_frequency(omega)
    data = _boom_data(boom)
    tables = data._tables
    flat = omega.reshape(-1)
    beta = tables.bending_length * (np.sqrt(flat)[:, None] * tables.bending_scale)
    # below pi there is no root (the first is 4.73); the general formula's
    # sign of sech - cos is round-off there for tiny beta
    count = np.where(beta < np.pi, 0, clamped_clamped_count(beta)).sum(axis=-1)
    if tables.twist is not None:
        length, rate = tables.twist
        count = count + _torsion_count(flat * length * rate, 1.0, 1.0, 1.0)
    count = count.reshape(omega.shape)
    return int(count) if count.ndim == 0 else count


def _split(k):
    """Root-root, root-tip and tip-tip blocks (of the last two axes)."""
    return k[..., :6, :6], k[..., :6, 6:], k[..., 6:, 6:]


def _transpose(k):
    return np.swapaxes(k, -1, -2)


def root_dynamic_stiffness(omega, boom):
    """The boom's 6x6 dynamic stiffness at its root, the tip condensed exactly.

    Parameters
    ----------
    omega : float or array_like, shape (n,)
        rad/s, >= 0.
    boom : object or BoomAssembly
        As in `nodal_dynamic_stiffness`.

    Returns
    -------
    ndarray, shape (6, 6) or (n, 6, 6), symmetric
        K_rr - K_rt K_tt^-1 K_tr on the root DOFs (u_e, u_1, u_2, theta_e,
        theta_1, theta_2): the forces the boom needs at its root to move
        harmonically with the tip free.  Poles at the clamped-root
        frequencies (those counted by `clamped_root_count`).

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> boom = SimpleNamespace(length=1.0, mass_per_length=1.0, bending_stiffness=(1.0, 1.0),
    ...                        torsional_stiffness=None, polar_inertia_per_length=0.0,
    ...                        tip_mass=0.0, tip_inertia=np.zeros((3, 3)))
    >>> bool(np.allclose(root_dynamic_stiffness(0.0, boom), 0.0))   # a free boom is a rigid body
    True
    """
    k = nodal_dynamic_stiffness(omega, boom)
    k_rr, k_rt, k_tt = _split(k)
    condensed = k_rr - k_rt @ np.linalg.solve(k_tt, _transpose(k_rt))
    return 0.5 * (condensed + _transpose(condensed))


def _negative_eigenvalues(matrix):
    """Negative eigenvalues of symmetric matrices (..., m, m), after a positive diagonal equilibration.

    D K D with D = diag(1 / sqrt(|K_ii|)) (1 where K_ii = 0) has the same
    inertia (Sylvester) and entries of comparable size.
    """
    diagonal = np.abs(np.diagonal(matrix, axis1=-2, axis2=-1))
    scale = 1.0 / np.sqrt(np.where(diagonal > 0, diagonal, 1.0))
    equilibrated = matrix * scale[..., :, None] * scale[..., None, :]
    return np.count_nonzero(np.linalg.eigvalsh(equilibrated) < 0, axis=-1)


def clamped_root_count(omega, boom):
    """Natural frequencies of the boom with its root clamped, strictly below omega.

    Parameters
    ----------
    omega : float or array_like, shape (n,)
        rad/s, >= 0.
    boom : object or BoomAssembly
        As in `nodal_dynamic_stiffness`.

    Returns
    -------
    int or ndarray of int, shape (n,)
        J0 of the boom for the assembly's Wittrick-Williams count: the
        members' clamped-clamped counts plus the number of negative
        eigenvalues of the tip block K_tt(omega).

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> boom = SimpleNamespace(length=1.0, mass_per_length=1.0, bending_stiffness=(1.0, 1.0e4),
    ...                        torsional_stiffness=None, polar_inertia_per_length=0.0,
    ...                        tip_mass=0.0, tip_inertia=np.zeros((3, 3)))
    >>> [clamped_root_count(b**2, boom) for b in (1.87, 1.88, 4.69, 4.70)]   # 1.8751, 4.6941
    [0, 1, 1, 2]
    """
    omega = _check_frequency(omega)
    data = _boom_data(boom)
    _, _, k_tt = _split(_nodal(omega, data))
    count = member_clamped_count(omega, data) + _negative_eigenvalues(k_tt)
    return int(count) if np.ndim(count) == 0 else count


def _nodal_vector(nodal_dofs, data, name="nodal_dofs"):
    q = np.asarray(nodal_dofs, float)
    size = data.size
    if q.shape != (size,):
        raise ValueError(f"{name} must have shape ({size},) (root 6 then tip {data.tip_dof_names}), "
                         f"got {q.shape}")
    return q


def tip_response(omega, boom, root_dofs):
    """Tip DOFs of the boom driven harmonically at its root, the tip free.

    Parameters
    ----------
    omega : float or array_like, shape (n,)
        rad/s, >= 0; not a clamped-root frequency.
    boom : object or BoomAssembly
        As in `nodal_dynamic_stiffness`.
    root_dofs : array_like, shape (6,)
        Root amplitudes (u_e, u_1, u_2, theta_e, theta_1, theta_2), local axes.

    Returns
    -------
    ndarray, shape (nt,) or (n, nt)
        Tip amplitudes in the order of `tip_dof_names`: the solution of
        K_tt q_t = -K_tr q_r.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> boom = SimpleNamespace(length=2.0, mass_per_length=0.5, bending_stiffness=(3.0, 7.0),
    ...                        torsional_stiffness=None, polar_inertia_per_length=0.0,
    ...                        tip_mass=0.25, tip_inertia=np.zeros((3, 3)))
    >>> tip_response(0.0, boom, [0, 0, 0, 0, 0, 1.0]).round(12)     # rigid rotation theta_2 = 1
    array([2., 0., 0., 1.])
    """
    q_r = np.asarray(root_dofs, float)
    if q_r.shape != (6,):
        raise ValueError(f"root_dofs must have shape (6,), got {q_r.shape}")
    k = nodal_dynamic_stiffness(omega, boom)
    _, k_rt, k_tt = _split(k)
    return np.linalg.solve(k_tt, (-_transpose(k_rt) @ q_r)[..., None])[..., 0]


class BoomFields(NamedTuple):
    """Fields along one boom at stations x (boom-local axes).

    Attributes
    ----------
    deflection : ndarray, shape (n, 2)
        (u1, u2), total lateral displacements (length).
    slope : ndarray, shape (n, 2)
        (u1', u2').
    curvature : ndarray, shape (n, 2)
        (u1'', u2''), 1/length.
    bending_moment : ndarray, shape (n, 2)
        (EI_1 u1'', EI_2 u2''), force x length.
    twist : ndarray, shape (n,)
        phi, rad.
    torsional_moment : ndarray, shape (n,)
        GJ phi' (0 when torsionally rigid), force x length.
    axial : ndarray, shape (n,)
        u_e, the same at every station (inextensible).
    """
    deflection: np.ndarray
    slope: np.ndarray
    curvature: np.ndarray
    bending_moment: np.ndarray
    twist: np.ndarray
    torsional_moment: np.ndarray
    axial: np.ndarray


def _bending_shape(omega, length, rho, ei, ends, x):
    """u, u', u'' at x of the exact member shape with end values `ends` = (u0, u0', uL, uL').

    Below `SERIES_LIMIT` the initial-value form u = u0 S + u0' x T + u0'' x^2 U
    + u0''' x^3 V (scaled Krylov-Duncan functions of w = lambda^4 x^4, a cubic
    at omega = 0), with u0'', u0''' from the end forces of the exact member;
    above it the coefficients of cos, sin, exp(-lambda x), exp(-lambda (L - x)),
    whose end-value matrix stays well conditioned there.
    """
    lam = float(_wavenumber(omega, rho, ei))
    beta = lam * length
    if beta < SERIES_LIMIT:
        forces = _bending_matrix(omega, length, rho, ei) @ ends
        a, b = ends[0], ends[1]
        c, d = -forces[1] / ei, forces[0] / ei          # u''(0), u'''(0)
        lam4 = lam**4
        w = lam4 * x**4
        s, t, u, v = _horner(_KRYLOV_TABLE, w[:, None]).T        # the four series in one pass
        x2, x3 = x * x, x**3
        value = a * s + b * x * t + c * x2 * u + d * x3 * v
        slope = a * lam4 * x3 * v + b * s + c * x * t + d * x2 * u
        curvature = a * lam4 * x2 * u + b * lam4 * x3 * v + c * s + d * x * t
        return value, slope, curvature
    # the basis (cos, sin, exp(-t), exp(-(beta - t))) of t = beta x / L, its
    # values and first derivatives / lambda at the root (t = 0) and the tip
    c, s, e = math.cos(beta), math.sin(beta), math.exp(-beta)
    nodal = np.array([[1.0, 0.0, 1.0, e], [0.0, 1.0, -1.0, e], [c, s, e, 1.0], [-s, c, -e, 1.0]])
    a0, a1, a2, a3 = np.linalg.solve(nodal, np.array([ends[0], ends[1] / lam, ends[2], ends[3] / lam]))
    t = beta * (x / length)
    cos, sin = a0 * np.cos(t), a1 * np.sin(t)
    decay, rise = a2 * np.exp(-t), a3 * np.exp(-(beta - t))
    value = (cos + sin) + (decay + rise)
    slope = (a1 * np.cos(t) - a0 * np.sin(t)) + (rise - decay)        # derivative / lambda
    curvature = (decay + rise) - (cos + sin)                           # second derivative / lambda^2
    return value, lam * slope, lam**2 * curvature


def _twist_shape(omega, data, ends, x):
    """phi and phi' at x of the exact torsion member with end twists `ends`."""
    k = omega * math.sqrt(data.polar_inertia_per_length / data.torsional_stiffness)
    theta = k * data.length
    if theta == 0:
        return ends[0] + (ends[1] - ends[0]) * x / data.length, np.full(x.shape, (ends[1] - ends[0]) / data.length)
    sine = math.sin(theta)
    twist = (ends[0] * np.sin(k * (data.length - x)) + ends[1] * np.sin(k * x)) / sine
    rate = (theta / sine / data.length) * (-ends[0] * np.cos(k * (data.length - x)) + ends[1] * np.cos(k * x))
    return twist, rate


def _fields(omega, data, q, x):
    values, slopes, curvatures = [], [], []
    for (index, sign), ei in zip(_bending_maps(data), data.bending_stiffness):
        value, slope, curvature = _bending_shape(omega, data.length, data.mass_per_length, ei, sign * q[index], x)
        values.append(value)
        slopes.append(slope)
        curvatures.append(curvature)
    curvature = np.stack(curvatures, axis=-1)
    if data.torsional_stiffness is None:
        twist, torque = np.full(x.shape, q[_THETA_E]), np.zeros(x.shape)
    else:
        twist, rate = _twist_shape(omega, data, q[[_THETA_E, data.tip_index["theta_e"]]], x)
        torque = data.torsional_stiffness * rate
    return BoomFields(np.stack(values, axis=-1), np.stack(slopes, axis=-1), curvature,
                      curvature * np.array(data.bending_stiffness), twist, torque, np.full(x.shape, q[_U_E]))


def boom_fields(omega, boom, nodal_dofs, x):
    """Displacements, slopes, curvatures and moments along the boom.

    Parameters
    ----------
    omega : float
        rad/s, >= 0; not a clamped-clamped frequency of a member (there the
        shape is not fixed by the end values).
    boom : object
        As in `nodal_dynamic_stiffness`.
    nodal_dofs : array_like, shape (6 + nt,)
        Root then tip amplitudes at omega (a mode, or a forced response).
    x : array_like, shape (n,)
        Stations, 0 <= x <= L (length).

    Returns
    -------
    BoomFields
        Each member's exact dynamic shape at omega through its end values:
        total displacements (the root's rigid motion included).

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> boom = SimpleNamespace(length=2.0, mass_per_length=0.5, bending_stiffness=(3.0, 7.0),
    ...                        torsional_stiffness=None, polar_inertia_per_length=0.0,
    ...                        tip_mass=0.25, tip_inertia=np.zeros((3, 3)))
    >>> k_tt = nodal_dynamic_stiffness(0.0, boom)[6:, 6:]
    >>> tip = np.linalg.solve(k_tt, [1.0, 0, 0, 0])             # unit tip force along a1
    >>> fields = boom_fields(0.0, boom, np.concatenate([np.zeros(6), tip]), [0.0, 2.0])
    >>> fields.deflection[:, 0].round(12), fields.bending_moment[:, 0].round(12)   # P L^3/(3 EI); P L, 0
    (array([0.        , 0.88888889]), array([2., 0.]))
    """
    omega = _scalar_frequency(omega)
    data = _boom_data(boom)
    q = _nodal_vector(nodal_dofs, data)
    x = np.atleast_1d(np.asarray(x, float))
    if x.ndim != 1 or not np.all((x >= 0) & (x <= data.length)):
        raise ValueError(f"x must be stations in [0, {data.length!r}] (the boom length), got {x!r}")
    return _fields(omega, data, q, x)


def _quadrature(data, omegas):
    """Gauss-Legendre stations and weights on [0, L], panels of at most `_PANEL_PHASE` rad."""
    phase = 0.0
    for omega in omegas:
        for ei in data.bending_stiffness:
            phase = max(phase, float(_wavenumber(omega, data.mass_per_length, ei)) * data.length)
        if data.torsional_stiffness is not None:
            phase = max(phase, omega * math.sqrt(data.polar_inertia_per_length / data.torsional_stiffness) * data.length)
    panels = max(1, math.ceil(phase / _PANEL_PHASE))
    edges = np.linspace(0.0, data.length, panels + 1)
    half = 0.5 * np.diff(edges)
    middle = 0.5 * (edges[1:] + edges[:-1])
    x = (middle[:, None] + half[:, None] * _GAUSS_NODES[None, :]).ravel()
    weights = (half[:, None] * _GAUSS_WEIGHTS[None, :]).ravel()
    return x, weights


def _pair(omega_a, nodal_a, omega_b, nodal_b, boom):
    omega_a, omega_b = _scalar_frequency(omega_a), _scalar_frequency(omega_b)
    data = _boom_data(boom)
    q_a = _nodal_vector(nodal_a, data, "nodal_a")
    q_b = _nodal_vector(nodal_b, data, "nodal_b")
    x, weights = _quadrature(data, (omega_a, omega_b))
    return data, q_a, q_b, weights, _fields(omega_a, data, q_a, x), _fields(omega_b, data, q_b, x)


def boom_mass_product(omega_a, nodal_a, omega_b, nodal_b, boom):
    """Kinetic-energy (mass) bilinear form of two harmonic motions of the boom.

    Parameters
    ----------
    omega_a, omega_b : float
        Frequencies of the two motions, rad/s.
    nodal_a, nodal_b : array_like, shape (6 + nt,)
        Their root-then-tip amplitudes.
    boom : object
        As in `nodal_dynamic_stiffness`.

    Returns
    -------
    float
        int rho (u_a . u_b) dx over the three translations (axial: rho L u_e u_e)
        + rho_Ip int phi_a phi_b dx + m_t (tip translations) + (tip rotations)^T J_t
        (tip rotations), mass x length^2 per unit amplitude product.  With
        a = b this is -d(q^T K(omega) q)/d(omega^2) at fixed nodal q.

    Notes
    -----
    Gauss-Legendre quadrature, 32 points per panel of at most 2 rad of the
    largest wavenumber times x: round-off accurate.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> boom = SimpleNamespace(length=2.0, mass_per_length=0.5, bending_stiffness=(3.0, 7.0),
    ...                        torsional_stiffness=None, polar_inertia_per_length=0.0,
    ...                        tip_mass=0.25, tip_inertia=np.zeros((3, 3)))
    >>> q = np.zeros(10); q[1] = 1.0; q[6] = 1.0                 # ends translated along a1
    >>> round(boom_mass_product(0.0, q, 0.0, q, boom), 12)        # static shape rigid: rho L + m_t
    1.25
    """
    data, q_a, q_b, weights, a, b = _pair(omega_a, nodal_a, omega_b, nodal_b, boom)
    lateral = data.mass_per_length * np.sum(weights * np.sum(a.deflection * b.deflection, axis=-1))
    axial = data.mass_per_length * data.length * q_a[_U_E] * q_b[_U_E]
    if data.torsional_stiffness is None:
        polar = data.polar_inertia_per_length * data.length * q_a[_THETA_E] * q_b[_THETA_E]
    else:
        polar = data.polar_inertia_per_length * np.sum(weights * a.twist * b.twist)
    translation = np.array([_U_E, data.tip_index["u_1"], data.tip_index["u_2"]])
    rotation = np.array([data.tip_twist_index, data.tip_index["theta_1"], data.tip_index["theta_2"]])
    tip = (data.tip_mass * q_a[translation] @ q_b[translation]
           + q_a[rotation] @ data.tip_inertia @ q_b[rotation])
    return float(lateral + axial + polar + tip)


def boom_stiffness_product(omega_a, nodal_a, omega_b, nodal_b, boom):
    """Strain-energy bilinear form of two harmonic motions of the boom.

    Parameters
    ----------
    omega_a, omega_b : float
        Frequencies of the two motions, rad/s.
    nodal_a, nodal_b : array_like, shape (6 + nt,)
        Their root-then-tip amplitudes.
    boom : object
        As in `nodal_dynamic_stiffness`.

    Returns
    -------
    float
        EI_1 int u1a'' u1b'' dx + EI_2 int u2a'' u2b'' dx + GJ int phi_a' phi_b' dx
        (force x length per unit amplitude product).  With a = b at omega,
        q^T K(omega) q = strain - omega^2 `boom_mass_product`.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> boom = SimpleNamespace(length=2.0, mass_per_length=0.5, bending_stiffness=(3.0, 7.0),
    ...                        torsional_stiffness=None, polar_inertia_per_length=0.0,
    ...                        tip_mass=0.25, tip_inertia=np.zeros((3, 3)))
    >>> q = np.zeros(10); q[6] = 1.0                              # static tip deflection 1 along a1
    >>> round(boom_stiffness_product(0.0, q, 0.0, q, boom), 12)   # 12 EI / L^3 (Hermite cubic)
    4.5
    """
    data, _, _, weights, a, b = _pair(omega_a, nodal_a, omega_b, nodal_b, boom)
    bending = np.sum(weights * np.sum(a.curvature * b.curvature * np.array(data.bending_stiffness), axis=-1))
    torsion = 0.0
    if data.torsional_stiffness is not None:
        torsion = np.sum(weights * a.torsional_moment * b.torsional_moment) / data.torsional_stiffness
    return float(bending + torsion)
