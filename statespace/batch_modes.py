"""Exact natural modes of many symmetric double-beam satellites at once.

`statespace.natural_modes` solves one satellite; a robustness campaign
solves thousands of dispersed ones, where the Python overhead of one call per
satellite (and per bracket) dominates.  This module runs the same method
with every step vectorized over satellites:

1. Count.  The Wittrick-Williams count of flexible roots below beta,
   J0(beta) + s{K(beta)} - 1 (`statespace.frequency_equation.roots_below`),
   is evaluated for all satellites and all points at once.  The member
   dynamic stiffness depends on beta only, so on the common bracketing grid
   it is computed once and shared by every satellite; only the reduction by
   the root and tip conditions (a few entries carrying the satellite's
   ratios) is per satellite.  The one-member or two-member layout is chosen
   per point exactly as `roots_below` chooses it.  The negative eigenvalues
   s{K} of the small (3x3 or 5x5) equilibrated matrices are counted as the
   negative pivots of an LDL^T factorization without pivoting (Sylvester's
   law of inertia), vectorized over all matrices; where a pivot is small
   against the matrix or a multiplier is large (the factorization is then
   not a reliable witness of the inertia), the count is redone with
   `numpy.linalg.eigvalsh` on the same equilibrated matrix, as `roots_below`
   does.

2. Bracket.  Every satellite is counted on the grid of `family_roots`
   (spacing pi/4, offset 0.3 pi/4), up to a beta below which its two
   families hold at least `count` roots.  A cell whose counts differ by
   more than 1 is split in 8 (all such cells of all satellites together)
   until every bracket has counts differing by exactly 1 *for its own
   satellite*: each bracket holds exactly one root, and no root is missed
   or found twice, whatever the spacing of the roots.

3. Refine.  Anderson-Bjorck regula falsi on the row-normalized boundary
   determinant, as `statespace.frequency_equation._refine`, vectorized over
   all brackets of all satellites, each with its own ratios.  On the same
   bracket it performs the same floating-point operations as the scalar
   solver, so the roots agree with `natural_modes` to round-off.

4. Shapes.  The mass-normalized coefficients are the null vectors of the
   boundary matrices (a column of the adjugate, checked by its residual,
   else the SVD's as in `mode_coefficients`), normalized as
   `statespace.modes._normalized_coefficients`, vectorized over all roots.

Satellites outside the vectorized path (an infinite ratio: clamped root or
pinned tip; a flexible root below the first grid point; a count that
decreases or does not separate; a non-finite root) are solved by
`natural_modes` itself, so they get exactly its result or its error.

Ratios follow `statespace.frequency_equation.BoomBoundary`:
tip mass ratio mu_T = m_tip / (rho L0), root mass ratio (m_body / 2) /
(rho L0), root inertia ratio (I_body / 2) / (rho L0^3), radius ratio R / L0;
all dimensionless.  Roots are beta = lambda L0 (dimensionless); the natural
frequency is omega = beta^2 sqrt(EI / rho) / L0^2 (rad/s).
"""

__all__ = ["batch_roots_below", "batch_family_roots", "batch_natural_modes"]

from collections.abc import Sequence

import numpy as np

from .frequency_equation import (FAMILIES, _SPLIT, _pole_distance, clamped_clamped_count,
                                 family_roots, BoomBoundary, member_dynamic_stiffness)
from .limits import MAX_MODE_SET
from .mode_shapes import basis_gram_matrix, shape_derivatives
from .modes import ANTISYMMETRIC, SYMMETRIC, NaturalModes, boom_boundary, check_satellite, natural_modes
from .satellite import Satellite
from .validation import count_at_least

ERROR_MODES = ("raise", "return")

#: LDL^T pivots smaller than this times the largest entry of the equilibrated matrix, or
#: multipliers larger than _MAX_MULTIPLIER, send the matrix to eigvalsh: beyond them the
#: unpivoted factorization's backward error could reach the matrix's smallest eigenvalue
_PIVOT_TOLERANCE = 1e-6
_MAX_MULTIPLIER = 1e2
#: satellites counted together on the grid: about 50 grid points each, so a block of
#: matrices stays within a few MB
_BLOCK = 1024
_STEP = np.pi / 4
_RATIO_NAMES = ("tip_mass_ratio", "root_mass_ratio", "root_inertia_ratio", "radius_ratio")


# -- counting ------------------------------------------------------------------------------

def _negative_pivots(matrices):
    """Negative eigenvalues of symmetric matrices from unpivoted LDL^T pivots.

    Parameters
    ----------
    matrices : ndarray, shape (..., n, n), symmetric

    Returns
    -------
    count : ndarray of int, shape (...)
        Number of negative pivots (= negative eigenvalues, by Sylvester's law
        of inertia, where the factorization is reliable).
    doubtful : ndarray of bool, shape (...)
        True where a pivot is small or a multiplier large: the count there
        must be taken from an eigenvalue solver instead.
    """
    # entries first: each entry of all matrices is one contiguous vector
    a = np.moveaxis(np.asarray(matrices, float), (-2, -1), (0, 1)).copy()
    size = a.shape[0]
    scale = np.abs(a).max(axis=(0, 1))
    count = np.zeros(a.shape[2:], int)
    doubtful = np.zeros(a.shape[2:], bool)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for k in range(size):
            pivot = a[k, k]
            # written as a negated > so that NaN pivots are doubtful too
            doubtful |= ~(np.abs(pivot) > _PIVOT_TOLERANCE * scale)
            count += pivot < 0
            if k + 1 < size:
                column = a[k + 1:, k]
                multiplier = column / pivot
                doubtful |= ~(np.abs(multiplier) <= _MAX_MULTIPLIER).all(axis=0)
                a[k + 1:, k + 1:] -= multiplier[:, None] * column[None, :]
    return count, doubtful


def _negative_eigenvalue_count(matrices):
    """Negative eigenvalues of the equilibrated matrices (as `roots_below` equilibrates them).

    The congruence D K D, D = diag(1 / sqrt(max(|K_ii|, 1))), keeps the count
    and tames the large diagonal terms of a heavy body or tip.
    """
    scale = 1.0 / np.sqrt(np.maximum(np.abs(np.diagonal(matrices, axis1=-2, axis2=-1)), 1.0))
    equilibrated = matrices * scale[..., :, None] * scale[..., None, :]
    count, doubtful = _negative_pivots(equilibrated)
    if np.any(doubtful):
        count[doubtful] = np.count_nonzero(np.linalg.eigvalsh(equilibrated[doubtful]) < 0.0, axis=-1)
    return count


def _reduced_stiffness(beta, family, ratios, split):
    """The boom's dynamic stiffness reduced by the root and tip conditions, for finite ratios.

    The same matrix as `statespace.frequency_equation._reduced_dynamic_stiffness`:
    unknowns (root unknown, interior node (y, y'/lambda), tip y, tip y'/lambda),
    scaled by 1 / (EI lambda^3).

    Parameters
    ----------
    beta : ndarray, shape B
        lambda L0; the member stiffness is computed once per entry of `beta`.
    family : {"symmetric", "antisymmetric"}
    ratios : tuple of 4 ndarrays, each broadcastable with `beta` to shape S
        Tip mass, root mass, root inertia and radius ratios (all finite).
    split : bool
        Two members joined at xi = _SPLIT instead of one.

    Returns
    -------
    ndarray, shape S + (m, m), m = 3 (one member) or 5 (two)
    """
    tip, root_mass, root_inertia, radius = ratios
    if split:
        k = np.zeros(beta.shape + (6, 6))
        k[..., :4, :4] += member_dynamic_stiffness(_SPLIT * beta)
        k[..., 2:, 2:] += member_dynamic_stiffness((1.0 - _SPLIT) * beta)
    else:
        k = member_dynamic_stiffness(beta)
    size = k.shape[-1]
    shape = np.broadcast_shapes(beta.shape, *(np.shape(r) for r in ratios))
    reduced = np.empty(shape + (size - 1, size - 1))
    # every unknown but the root's is one nodal unknown: copy the block
    reduced[..., 1:, 1:] = k[..., 2:, 2:]
    if family == SYMMETRIC:
        # y(0) free, y'(0) = 0
        reduced[..., 0, 1:] = k[..., 0, 2:]
        reduced[..., 1:, 0] = k[..., 2:, 0]
        reduced[..., 0, 0] = k[..., 0, 0] - root_mass * beta
    else:
        # y'(0) / lambda free, y(0) = R y'(0) = r beta (y'(0) / lambda): the same sums as
        # T^T K T with T's column (r beta, 1, 0, ...)
        rb = radius * beta
        row = (rb[..., None] * k[..., 0, 2:] + k[..., 1, 2:])
        reduced[..., 0, 1:] = row
        reduced[..., 1:, 0] = row
        reduced[..., 0, 0] = ((rb * k[..., 0, 0] + k[..., 1, 0]) * rb + (rb * k[..., 0, 1] + k[..., 1, 1])
                              - root_inertia * beta**3)
    reduced[..., size - 3, size - 3] -= tip * beta
    return reduced


def _layout_count(beta, family, ratios, split):
    """J0 + s{K} on one layout (flexible and rigid roots below beta), shape S."""
    if split:
        j0 = clamped_clamped_count(_SPLIT * beta) + clamped_clamped_count((1.0 - _SPLIT) * beta)
    else:
        j0 = clamped_clamped_count(beta)
    return j0 + _negative_eigenvalue_count(_reduced_stiffness(beta, family, ratios, split))


def _split_layout(beta):
    """Where `roots_below` counts on the two-member layout (farther from its poles)."""
    return _pole_distance(beta) < np.minimum(_pole_distance(_SPLIT * beta), _pole_distance((1.0 - _SPLIT) * beta))


def _check_family(family):
    if family not in FAMILIES:
        raise ValueError(f"family must be one of {FAMILIES}, got {family!r}")


def _ratio_arrays(tip_mass_ratio, root_mass_ratio, root_inertia_ratio, radius_ratio):
    """The four ratios as float arrays of one shape (n,), checked as BoomBoundary checks them."""
    arrays = [np.asarray(r, float) for r in (tip_mass_ratio, root_mass_ratio, root_inertia_ratio, radius_ratio)]
    try:
        arrays = np.broadcast_arrays(*arrays)
    except ValueError:
        raise ValueError("the four ratios must have one shape (n,), got shapes "
                         f"{[a.shape for a in arrays]}") from None
    if arrays[0].ndim != 1:
        raise ValueError(f"the ratios must be 1-D arrays of shape (n,), got shape {arrays[0].shape}")
    for name, value in zip(_RATIO_NAMES, arrays):
        if np.any(np.isnan(value) | (value < 0)):
            raise ValueError(f"{name} must be in [0, inf], got {value[np.isnan(value) | (value < 0)][0]!r}")
    if np.any(np.isinf(arrays[3])):
        raise ValueError("radius_ratio must be finite")
    return tuple(np.ascontiguousarray(a) for a in arrays)


def batch_roots_below(beta, family, tip_mass_ratio, root_mass_ratio, root_inertia_ratio, radius_ratio):
    """Wittrick-Williams count of flexible roots below `beta`, for many satellites at once.

    Equal to ``roots_below(beta[i], BoomBoundary(family, ratios[i]))`` for every
    satellite i, for finite ratios.

    Parameters
    ----------
    beta : array_like, shape (m,) or (n, m), > 0
        lambda L0 (dimensionless): one grid shared by every satellite (its
        member stiffness is then computed once), or one row per satellite.
    family : {"symmetric", "antisymmetric"}
    tip_mass_ratio, root_mass_ratio, root_inertia_ratio, radius_ratio : array_like, shape (n,)
        Dimensionless ratios of each satellite (see `BoomBoundary`), finite.

    Returns
    -------
    ndarray of int, shape (n, m)
        Flexible roots strictly below each beta (the rigid-body mode is not counted).
    """
    _check_family(family)
    ratios = _ratio_arrays(tip_mass_ratio, root_mass_ratio, root_inertia_ratio, radius_ratio)
    if any(np.any(np.isinf(r)) for r in ratios):
        raise ValueError("batch_roots_below takes finite ratios only; count a clamped root or a pinned tip "
                         "with statespace.frequency_equation.roots_below")
    beta = np.asarray(beta, float)
    n = ratios[0].size
    if beta.ndim == 1:
        return _grid_counts(beta, family, ratios)
    if beta.ndim != 2 or beta.shape[0] != n:
        raise ValueError(f"beta must have shape (m,) or (n, m) = ({n}, m), got {beta.shape}")
    if np.any(~(beta > 0)):
        raise ValueError("beta must be > 0")
    rows = np.repeat(np.arange(n), beta.shape[1])
    return _point_counts(beta.ravel(), family, tuple(r[rows] for r in ratios)).reshape(beta.shape)


def _grid_counts(grid, family, ratios):
    """Counts of every satellite on one shared grid, shape (n, m); finite ratios."""
    if np.any(~(grid > 0)):
        raise ValueError("beta must be > 0")
    n = ratios[0].size
    counts = np.empty((n, grid.size), int)
    split = _split_layout(grid)
    for start in range(0, n, _BLOCK):
        block = tuple(r[start:start + _BLOCK, None] for r in ratios)
        for layout in (False, True):
            columns = split == layout
            if np.any(columns):
                counts[start:start + _BLOCK, columns] = _layout_count(grid[columns], family, block, layout)
    # a finite root and tip leave the family one rigid-body mode
    return counts - 1


def _point_counts(beta, family, ratios):
    """Counts at points beta (P,) each with its own ratios (P,), shape (P,); finite ratios."""
    counts = np.empty(beta.shape, int)
    split = _split_layout(beta)
    for layout in (False, True):
        points = split == layout
        if np.any(points):
            counts[points] = _layout_count(beta[points], family, tuple(r[points] for r in ratios), layout)
    return counts - 1


# -- bracketing and refinement ---------------------------------------------------------------

def _grid(points):
    """The bracketing grid of `family_roots` (avoids beta = (k + 1/2) pi, where poles crowd)."""
    return 0.3 * _STEP + _STEP * np.arange(points)


def _isolate(family, ratios, owner, lower, upper, count_lower, count_upper):
    """Split cells until each holds exactly one root of its own satellite.

    Parameters
    ----------
    family : str
    ratios : tuple of 4 ndarrays, shape (n,)
    owner : ndarray of int, shape (c,)
        The satellite of each cell.
    lower, upper : ndarray, shape (c,)
        Cell ends (beta).
    count_lower, count_upper : ndarray of int, shape (c,)
        The satellite's counts at the ends.

    Returns
    -------
    owner, lower, upper, index : ndarrays, shape (b,)
        Brackets whose counts differ by exactly 1; `index` is the number of
        roots below `lower` (the 0-based number of the root inside).
    ok : ndarray of bool, shape (n,)
        False for satellites whose roots did not separate (left to the scalar solver).
    """
    ok = np.ones(ratios[0].size, bool)
    found = []
    sat, lo, hi, clo, chi = owner, lower, upper, count_lower, count_upper
    for _ in range(60):
        jump = chi - clo
        # a count that falls across a cell is a numerical breakdown (family_roots refuses it)
        ok[sat[jump < 0]] = False
        single = jump == 1
        found.append((sat[single], lo[single], hi[single], clo[single]))
        many = jump > 1
        if not np.any(many):
            break
        sat, lo, hi, clo, chi = sat[many], lo[many], hi[many], clo[many], chi[many]
        pieces = 8
        edges = lo[:, None] + (hi - lo)[:, None] * np.linspace(0.0, 1.0, pieces + 1)
        inner = edges[:, 1:-1]
        rows = np.repeat(sat, pieces - 1)
        counts = _point_counts(inner.ravel(), family, tuple(r[rows] for r in ratios)).reshape(inner.shape)
        counts = np.concatenate([clo[:, None], counts, chi[:, None]], axis=1)
        sat = np.repeat(sat, pieces)
        lo, hi = edges[:, :-1].ravel(), edges[:, 1:].ravel()
        clo, chi = counts[:, :-1].ravel(), counts[:, 1:].ravel()
    else:
        # a multiple root, or round-off at a near-multiple one: the scalar solver reports it
        ok[sat[chi - clo > 1]] = False
    owner, lo, hi, index = (np.concatenate(parts) for parts in zip(*found))
    return owner, lo, hi, index, ok


def _boundary_determinant(beta, family, ratios):
    """det of the row-normalized boundary matrix, each point with its own ratios.

    The same operations as `statespace.frequency_equation.boundary_matrix`
    and `frequency_determinant` for finite ratios; all arrays shape (P,).
    """
    return np.linalg.det(_boundary_matrices(beta, family, ratios))


def _boundary_matrices(beta, family, ratios):
    """Row-normalized boundary matrices M(beta), shape (P, 4, 4), per-point finite ratios (P,).

    `statespace.frequency_equation.boundary_matrix` entry by entry: the rows
    are written out from the basis derivatives at the ends (most entries are
    0 or +-1) with the same floating-point operations, so that the
    determinant, and the root it brackets, are those of the scalar solver.
    """
    tip, root_mass, root_inertia, radius = ratios
    c, s, e = np.cos(beta), np.sin(beta), np.exp(-beta)
    one = np.ones_like(beta)
    if family == SYMMETRIC:
        # Y' = 0 and Y''' - mu beta Y = 0 at the root (derivatives scaled by beta^k)
        mb = root_mass * beta
        rows = [(0.0 * one, one, -one, e),
                (0.0 - mb, -one, -1.0 - mb, e - mb * e)]
    else:
        # Y - r beta Y' = 0 and r beta Y''' - Y'' - iota beta^3 Y' = 0 at the root
        rb = radius * beta
        ib = root_inertia * beta**3
        rows = [(one, 0.0 - rb, 1.0 + rb, e - rb * e),
                (one, -rb - ib, (-rb - 1.0) + ib, (rb * e - e) - ib * e)]
    # Y'' = 0 and Y''' + mu_T beta Y = 0 at the tip
    tb = tip * beta
    rows += [(-c, -s, e, one),
             (s + tb * c, -c + tb * s, -e + tb * e, 1.0 + tb)]
    matrices = np.empty(beta.shape + (4, 4))
    for i, row in enumerate(rows):
        # the sum of squares in numpy.linalg.norm's order
        norm = np.sqrt(((row[0] * row[0] + row[1] * row[1]) + row[2] * row[2]) + row[3] * row[3])
        for j, entry in enumerate(row):
            matrices[:, i, j] = entry / norm
    return matrices


def _refine(family, ratios, owner, lo, hi, index):
    """Roots in brackets holding exactly one root each, vectorized over all brackets.

    Anderson-Bjorck (modified regula falsi) on the determinant, step for
    step the scalar `statespace.frequency_equation._refine`; brackets without
    a sign change at their ends (round-off at an end) are bisected on the
    Wittrick-Williams count instead.  Returns the roots, shape (b,).
    """
    lo, hi = lo.copy(), hi.copy()
    point_ratios = tuple(r[owner] for r in ratios)
    flo = _boundary_determinant(lo, family, point_ratios)
    fhi = _boundary_determinant(hi, family, point_ratios)
    no_change = np.sign(flo) == np.sign(fhi)
    if np.any(no_change):
        sub = tuple(r[no_change] for r in point_ratios)
        a, b = lo[no_change], hi[no_change]
        below = index[no_change]
        for _ in range(64):
            mid = 0.5 * (a + b)
            above = _point_counts(mid, family, sub) > below
            b = np.where(above, mid, b)
            a = np.where(above, a, mid)
        lo[no_change] = hi[no_change] = 0.5 * (a + b)
        flo[no_change] = fhi[no_change] = 0.0
    # b is the newest estimate, a the other end; when f(c) keeps the sign of f(b), the stale
    # end's value is scaled by m = 1 - f(c)/f(b) (no one-sided, linear convergence)
    a, fa, b, fb = lo, flo, hi, fhi
    active = np.abs(b - a) > 8e-16 * np.maximum(a, b)
    for _ in range(100):
        if not np.any(active):
            break
        with np.errstate(invalid="ignore", divide="ignore"):
            step = fb * (b - a) / (fb - fa)
        # converged: the next secant step would move b by less than an ulp
        settled = active & ((fb == 0) | (np.abs(step) <= 4e-16 * b))
        active &= ~settled
        if not np.any(active):
            break
        where = np.flatnonzero(active)
        ai, fai, bi, fbi = a[where], fa[where], b[where], fb[where]
        c = bi - step[where]
        low, high = np.minimum(ai, bi), np.maximum(ai, bi)
        c = np.where((c > low) & (c < high), c, 0.5 * (ai + bi))
        fc = _boundary_determinant(c, family, tuple(r[where] for r in point_ratios))
        crossed = np.sign(fc) != np.sign(fbi)
        with np.errstate(invalid="ignore", divide="ignore"):
            m = 1.0 - fc / fbi
        m = np.where(m > 0, m, 0.5)
        a[where] = np.where(crossed, bi, ai)
        fa[where] = np.where(crossed, fbi, fai * m)
        b[where] = c
        fb[where] = fc
        done = np.abs(b[where] - a[where]) <= 4e-16 * c
        active[where[done]] = False
    return b


def _cell_roots(family, ratios, grid, counts, limit):
    """The roots of every satellite in the grid cells below `limit`.

    Parameters
    ----------
    counts : ndarray of int, shape (n, m)
        Counts on `grid` (0 at grid[0], non-decreasing).
    limit : ndarray of int, shape (n,)
        Cells j < limit[i] of satellite i are solved.

    Returns
    -------
    owner, index, roots : ndarrays, shape (r,)
        Satellite, 0-based root number and root beta of each root found.
    ok : ndarray of bool, shape (n,)
    """
    jump = np.diff(counts, axis=1) > 0
    jump &= np.arange(grid.size - 1)[None, :] < limit[:, None]
    owner, cell = np.nonzero(jump)
    owner, lo, hi, index, ok = _isolate(family, ratios, owner, grid[cell], grid[cell + 1],
                                        counts[owner, cell], counts[owner, cell + 1])
    roots = _refine(family, ratios, owner, lo, hi, index)
    return owner, index, roots, ok


def _scanned_counts(families, ratios, enough, points):
    """Grid counts of each family for every satellite, the grid extended until `enough` holds.

    `enough(counts_by_family)` -> bool (n,) says which satellites' grids reach
    far enough; those that do not are recounted on a grid 1.25 times longer.
    Returns the grid and the counts (dict family -> (n, m)), where a row
    counted on a shorter grid is padded with its last count.
    """
    n = ratios[0].size
    grid = _grid(points)
    counts = {f: _grid_counts(grid, f, ratios) for f in families}
    short = ~enough(counts)
    while np.any(short):
        points = int(np.ceil(points * 1.25))
        grid = _grid(points)
        rows = np.flatnonzero(short)
        sub = tuple(r[rows] for r in ratios)
        extra = {f: _grid_counts(grid, f, sub) for f in families}
        for f in families:
            old = counts[f]
            padded = np.concatenate([old, np.repeat(old[:, -1:], points - old.shape[1], axis=1)], axis=1)
            padded[rows] = extra[f]
            counts[f] = padded
        short = np.zeros(n, bool)
        short[rows] = ~enough({f: extra[f] for f in families})
    return grid, counts


def _regular(counts):
    """Satellites whose grid counts start at 0 and never decrease (the vectorized path's premise)."""
    return (counts[:, 0] == 0) & np.all(np.diff(counts, axis=1) >= 0, axis=1)


def batch_family_roots(family, tip_mass_ratio, root_mass_ratio, root_inertia_ratio, radius_ratio, count):
    """The first `count` flexible roots lambda L0 of one family, for many satellites.

    Parameters
    ----------
    family : {"symmetric", "antisymmetric"}
    tip_mass_ratio, root_mass_ratio, root_inertia_ratio, radius_ratio : array_like, shape (n,)
        Dimensionless ratios of each satellite (see `BoomBoundary`), in [0, inf]
        (the radius ratio finite).
    count : int
        Roots per satellite, >= 1.

    Returns
    -------
    ndarray, shape (n, count)
        Row i: the roots of satellite i in increasing order, each bracketed
        by two points whose Wittrick-Williams counts for that satellite
        differ by exactly 1.

    Raises
    ------
    ValueError
        As `family_roots` for a satellite it refuses (a root below
        `SMALLEST_RESOLVED_ROOT`); such satellites, and those with infinite
        ratios, are solved by `family_roots` one at a time.
    """
    _check_family(family)
    count = count_at_least("count", count)
    ratios = _ratio_arrays(tip_mass_ratio, root_mass_ratio, root_inertia_ratio, radius_ratio)
    n = ratios[0].size
    out = np.empty((n, count))
    finite = np.all(np.isfinite(np.stack(ratios)), axis=0)
    fast = np.flatnonzero(finite)
    if fast.size:
        sub = tuple(r[fast] for r in ratios)
        points = int(np.ceil((count + 2) * np.pi / _STEP)) + 2
        grid, counts = _scanned_counts((family,), sub, lambda c: c[family][:, -1] >= count, points)
        c = counts[family]
        limit = np.argmax(c >= count, axis=1)
        owner, index, roots, ok = _cell_roots(family, sub, grid, c, limit)
        ok &= _regular(c)
        keep = ok[owner] & (index < count)
        rows = np.zeros((fast.size, count))
        rows[owner[keep], index[keep]] = roots[keep]
        ok &= np.all(np.isfinite(rows) & (rows > 0), axis=1)
        out[fast[ok]] = rows[ok]
        finite[fast[~ok]] = False
    for i in np.flatnonzero(~finite):
        boundary = BoomBoundary(family, *(float(r[i]) for r in ratios))
        out[i] = family_roots(boundary, count=count)
    return out


# -- the natural modes ---------------------------------------------------------------------

def _lowest_roots(ratios, count):
    """The `count` lowest roots of both families of every satellite, on the vectorized path.

    Parameters
    ----------
    ratios : tuple of 4 ndarrays, shape (n,), finite
    count : int

    Returns
    -------
    beta : ndarray, shape (n, count)
    symmetric : ndarray of bool, shape (n, count)
        True for a symmetric mode; ties between the families put the
        symmetric mode first, as `natural_modes` does.
    ok : ndarray of bool, shape (n,)
        False where the satellite must go to the scalar solver.
    """
    n = ratios[0].size
    families = (SYMMETRIC, ANTISYMMETRIC)
    points = int(np.ceil((count / 2 + 2) * np.pi / _STEP)) + 2

    def enough(counts):
        # a satellite that will fall back anyway must not extend the grid forever
        total = counts[SYMMETRIC] + counts[ANTISYMMETRIC]
        irregular = ~(_regular(counts[SYMMETRIC]) & _regular(counts[ANTISYMMETRIC]))
        return (total[:, -1] >= count) | irregular

    grid, counts = _scanned_counts(families, ratios, enough, points)
    ok = _regular(counts[SYMMETRIC]) & _regular(counts[ANTISYMMETRIC])
    total = counts[SYMMETRIC] + counts[ANTISYMMETRIC]
    # below grid[limit] both families together hold at least `count` roots
    limit = np.where(ok, np.argmax(total >= count, axis=1), 0)
    owners, betas, codes = [], [], []
    for code, family in enumerate(families):
        owner, _, roots, family_ok = _cell_roots(family, ratios, grid, counts[family], limit)
        ok &= family_ok
        owners.append(owner)
        betas.append(roots)
        codes.append(np.full(owner.size, code))
    owner, beta, code = np.concatenate(owners), np.concatenate(betas), np.concatenate(codes)
    # per satellite: increasing beta, symmetric first on a tie (natural_modes' stable sort)
    order = np.lexsort((code, beta, owner))
    owner, beta, code = owner[order], beta[order], code[order]
    start = np.searchsorted(owner, np.arange(n))
    rank = np.arange(owner.size) - start[owner]
    found = np.bincount(owner, minlength=n)
    ok &= found >= count
    keep = ok[owner] & (rank < count)
    out = np.zeros((n, count))
    symmetric = np.zeros((n, count), bool)
    out[owner[keep], rank[keep]] = beta[keep]
    symmetric[owner[keep], rank[keep]] = code[keep] == 0
    ok &= np.all(np.isfinite(out) & (out > 0), axis=1)
    return out, symmetric, ok


def _null_vectors(matrices):
    """Unit null vectors of nearly singular 4x4 matrices, shape (P, 4) from (P, 4, 4).

    Column j of the adjugate, the generalized cross product of the rows
    other than j, lies in the null space of a singular matrix (M adj(M) =
    det(M) I); the column of largest norm is taken.  That is 16 3x3 minors
    per matrix instead of an SVD.  Where it is not accurate (the column is
    small: the matrix is nearly of rank 2; or the residual |M v| is not at
    round-off) the right singular vector of the smallest singular value is
    taken, as `statespace.frequency_equation.mode_coefficients` takes it.
    The sign is arbitrary, as the SVD's.
    """
    m = np.moveaxis(matrices, (-2, -1), (0, 1))
    adjugate = np.empty((4, 4) + matrices.shape[:-2])
    for j in range(4):
        r0, r1, r2 = (r for r in range(4) if r != j)
        for i in range(4):
            c0, c1, c2 = (c for c in range(4) if c != i)
            minor = (m[r0, c0] * (m[r1, c1] * m[r2, c2] - m[r1, c2] * m[r2, c1])
                     - m[r0, c1] * (m[r1, c0] * m[r2, c2] - m[r1, c2] * m[r2, c0])
                     + m[r0, c2] * (m[r1, c0] * m[r2, c1] - m[r1, c1] * m[r2, c0]))
            adjugate[i, j] = minor if (i + j) % 2 == 0 else -minor
    norms = np.sqrt(np.einsum("ij...,ij...->j...", adjugate, adjugate))
    best = np.argmax(norms, axis=0)
    take = np.arange(best.size)
    vectors = adjugate[:, best, take].T / norms[best, take][:, None]
    residual = np.abs(np.einsum("pij,pj->pi", matrices, vectors)).max(axis=1)
    # rows of M have unit length: |M v| is at round-off for an accurate null vector
    doubtful = ~((norms[best, take] > 1e-6) & (residual < 1e-13))
    if np.any(doubtful):
        vectors[doubtful] = np.linalg.svd(matrices[doubtful])[2][..., -1, :]
    return vectors


def _normalized_coefficients(beta, symmetric, ratios, boom_mass, tip_mass, body_mass, body_inertia,
                             boom_length):
    """Mass-normalized boom-1 shape coefficients, vectorized over roots of many satellites.

    The same computation as `statespace.modes._normalized_coefficients`
    (null vector of M(beta), `_null_vectors`, generalized mass of both booms, both tips
    and the body, sign by the tip deflection), each root with its own
    satellite's data.

    Parameters
    ----------
    beta : ndarray, shape (P,)
        Roots lambda L0.
    symmetric : ndarray of bool, shape (P,)
        Family of each root.
    ratios : tuple of 4 ndarrays, shape (P,)
        The satellite's ratios, finite.
    boom_mass, tip_mass, body_mass : ndarray, shape (P,)
        rho L0, m_tip and m_body (mass unit of each satellite).
    body_inertia : ndarray, shape (P,)
        I_body (mass * length^2).
    boom_length : ndarray, shape (P,)
        L0 (length unit).

    Returns
    -------
    ndarray, shape (P, 4)
        Basis coefficients (1 / sqrt(mass) units).
    """
    coefficients = np.empty((beta.size, 4))
    for family, mask in ((SYMMETRIC, symmetric), (ANTISYMMETRIC, ~symmetric)):
        if np.any(mask):
            matrices = _boundary_matrices(beta[mask], family, tuple(r[mask] for r in ratios))
            coefficients[mask] = _null_vectors(matrices)
    gram = basis_gram_matrix(beta)
    boom_integral = np.einsum("nj,njk,nk->n", coefficients, gram, coefficients)
    tip = shape_derivatives(beta, coefficients, [1.0], 0)[:, 0]
    root = shape_derivatives(beta, coefficients, [0.0], 0)[:, 0]
    root_slope = shape_derivatives(beta, coefficients, [0.0], 1)[:, 0] * beta / boom_length
    mass = 2 * boom_mass * boom_integral + 2 * tip_mass * tip**2
    mass += np.where(symmetric, body_mass * root**2, body_inertia * root_slope**2)
    # sign: tip of boom 1 deflects positively (tip slope where the tip is still)
    tip_slope = shape_derivatives(beta, coefficients, [1.0], 1)[:, 0]
    reference = np.where(np.abs(tip) > 1e-8 * np.abs(coefficients).max(axis=1), tip, tip_slope)
    sign = np.where(reference < 0, -1.0, 1.0)
    return coefficients * (sign / np.sqrt(mass))[:, None]


def _check_arguments(satellites, count, errors):
    if errors not in ERROR_MODES:
        raise ValueError(f"errors must be one of {ERROR_MODES}, got {errors!r}")
    count = count_at_least("count", count, 1, "number of flexible modes per satellite", maximum=MAX_MODE_SET)
    if isinstance(satellites, (Satellite, str, bytes)) or not isinstance(satellites, (Sequence, np.ndarray)):
        raise ValueError(f"satellites must be a sequence (list or tuple) of statespace.Satellite, got "
                         f"{type(satellites).__name__}")
    if isinstance(satellites, np.ndarray) and satellites.ndim != 1:
        raise ValueError(f"satellites must be a 1-D sequence, got an array of shape {satellites.shape}")
    if len(satellites) == 0:
        raise ValueError("satellites must be a non-empty sequence of statespace.Satellite, got an empty one")
    return count


def _scalar_solve(satellite, count):
    """`natural_modes` for one satellite; a breakdown it reports as another exception becomes ValueError."""
    try:
        return natural_modes(satellite, count)
    except ValueError as error:
        return error
    except (RuntimeError, np.linalg.LinAlgError) as error:
        ratios = "; ".join(boom_boundary(satellite, f).describe() for f in (SYMMETRIC, ANTISYMMETRIC))
        failure = ValueError(f"the exact solver broke down ({error}) for the ratios of this satellite "
                             f"({ratios}): they are beyond what it resolves")
        failure.__cause__ = error
        return failure


def batch_natural_modes(satellites, count, errors="raise"):
    """The first `count` flexible modes of each satellite: `natural_modes` for many at once.

    Parameters
    ----------
    satellites : sequence of Satellite, length S >= 1
        Each in its own unit system.
    count : int
        Flexible modes per satellite, 1 .. `statespace.limits.MAX_MODE_SET`.
    errors : {"raise", "return"}
        "raise": an entry that is not a `Satellite` raises its ValueError at
        once; otherwise the first satellite (in order) that the solver
        refuses or breaks down on raises the ValueError `natural_modes`
        gives.  "return": such an entry's place in the result holds that
        ValueError instance, and every other satellite is solved.

    Returns
    -------
    list of NaturalModes (or ValueError), length S
        Entry i equals ``natural_modes(satellites[i], count)``: modes
        n = 1..count of both families in increasing frequency, roots
        lambda L0 (dimensionless), omega (rad/s), mass-normalized coefficients
        (1 / sqrt(mass) in the satellite's units).

    Raises
    ------
    ValueError
        For invalid arguments (naming the parameter), and with
        errors="raise" for the first satellite that fails.

    Notes
    -----
    Roots, brackets and shapes are computed for all satellites together
    (module docstring); a satellite outside the vectorized path is passed to
    `natural_modes` itself.  A breakdown that `natural_modes` raises as
    RuntimeError is reported here as ValueError (chained to it).
    """
    count = _check_arguments(satellites, count, errors)
    satellites = list(satellites)
    results = [None] * len(satellites)
    valid = []
    for i, satellite in enumerate(satellites):
        try:
            check_satellite(satellite)
        except ValueError as error:
            if errors == "raise":
                raise
            results[i] = error
        else:
            valid.append(i)
    if valid:
        _solve_valid(satellites, valid, count, results)
    if errors == "raise":
        for result in results:
            if isinstance(result, ValueError):
                raise result
    return results


def _solve_valid(satellites, valid, count, results):
    """Fill ``results[i]`` for each index i in `valid` (the entries that are `Satellite`)."""
    chosen = [satellites[i] for i in valid]
    # the four ratios of boom_boundary do not depend on the family
    boundaries = [boom_boundary(s, SYMMETRIC) for s in chosen]
    ratios = tuple(np.array([getattr(b, name) for b in boundaries], float) for name in _RATIO_NAMES)
    solved = np.zeros(len(chosen), bool)
    # a Satellite's ratios are finite (it refuses the others); the guard keeps the kernel's premise
    fast = np.flatnonzero(np.all(np.isfinite(np.stack(ratios)), axis=0))
    if fast.size:
        beta, symmetric, fast_ok = _lowest_roots(tuple(r[fast] for r in ratios), count)
        rows = np.flatnonzero(fast_ok)
        which = fast[rows]
        # one entry per root, satellite-major: each root with its own satellite's data
        owner = np.repeat(which, count)
        data = {name: np.array([getattr(s, name) for s in chosen], float)[owner]
                for name in ("boom_mass", "tip_mass", "body_mass", "body_inertia", "boom_length")}
        coefficients = _normalized_coefficients(beta[rows].ravel(), symmetric[rows].ravel(),
                                                tuple(r[owner] for r in ratios), **data)
        coefficients = coefficients.reshape(rows.size, count, 4)
        finite = np.all(np.isfinite(coefficients), axis=(1, 2))
        numbers = np.arange(1, count + 1)
        labels = np.array([ANTISYMMETRIC, SYMMETRIC], dtype=object)
        for j, i in enumerate(which):
            if finite[j]:
                row = rows[j]
                results[valid[i]] = NaturalModes(chosen[i], numbers, labels[symmetric[row].astype(int)],
                                                 beta[row], coefficients[j])
                solved[i] = True
    for i in np.flatnonzero(~solved):
        results[valid[i]] = _scalar_solve(chosen[i], count)
