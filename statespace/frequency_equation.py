"""Frequency equations of one boom and the count of roots below a frequency.

Every natural mode of the symmetric double-beam system is symmetric or
antisymmetric, and each family is the eigenproblem of ONE boom with its own
root conditions (Frisch 1968, Eqs. 2.4-2.16; restated in docs/model.md).
This module holds the pure kernels, in the dimensionless coordinate
xi = z / L0 and the dimensionless root beta = lambda * L0:

    Y(xi) = C1 cos(beta xi) + C2 sin(beta xi)
            + C3 exp(-beta xi) + C4 exp(-beta (1 - xi))

This basis spans the same functions as the paper's cosh/sinh/cos/sin, but
every entry stays in [-1, 1] for all beta, so the boundary determinant stays
well conditioned far up the spectrum (the paper's form overflows near
beta ~ 710 and loses all precision long before).

The boundary conditions, with derivatives taken in xi:

- tip (xi = 1): Y'' = 0 and Y''' + mu_T beta^4 Y = 0, mu_T = m_tip / (rho L0);
  mu_T = inf pins the tip (Y = 0).
- symmetric root (xi = 0): Y' = 0 and Y''' - (mu_s / 2) beta^4 Y = 0,
  mu_s = m_body / (rho L0); mu_s = inf clamps the root.
- antisymmetric root: Y = r Y' (r = R / L0) and
  r Y''' - Y'' - (iota / 2) beta^4 Y' = 0, iota = I_body / (rho L0^3);
  iota = inf clamps the root.

Roots are counted by the Wittrick-Williams algorithm (Wittrick & Williams,
Q. J. Mech. Appl. Math. 24, 1971): the number of natural frequencies below
omega is J0(omega) + s{K(omega)}, with K the boom's dynamic stiffness matrix
reduced by the root and tip conditions, s{} its count of negative
eigenvalues, and J0 the number of clamped-clamped frequencies of the boom
below omega.  The count is independent of the sign changes of the
determinant, so a bracket can never hide a pair of roots.
"""

__all__ = [
    "BoomBoundary",
    "frequency_determinant",
    "boundary_matrix",
    "basis_derivatives",
    "clamped_clamped_count",
    "member_dynamic_stiffness",
    "roots_below",
    "rigid_mode_count",
    "family_roots",
    "mode_coefficients",
]

import math
from dataclasses import dataclass

import numpy as np

from .validation import count_at_least

FAMILIES = ("symmetric", "antisymmetric")


@dataclass(frozen=True)
class BoomBoundary:
    """Root and tip conditions of one boom, in dimensionless form.

    Attributes
    ----------
    family : {"symmetric", "antisymmetric"}
        Which root conditions apply.
    tip_mass_ratio : float
        mu_T = m_tip / (rho L0), in [0, inf]; inf pins the tip.
    root_mass_ratio : float
        mu_s / 2 = (m_body / 2) / (rho L0), half the body per boom; used by
        the symmetric family; inf clamps the root.
    root_inertia_ratio : float
        iota / 2 = (I_body / 2) / (rho L0^3); used by the antisymmetric
        family; inf clamps the root.
    radius_ratio : float
        r = R / L0; used by the antisymmetric family.
    """

    family: str
    tip_mass_ratio: float = 0.0
    root_mass_ratio: float = 0.0
    root_inertia_ratio: float = 0.0
    radius_ratio: float = 0.0

    def __post_init__(self):
        if self.family not in FAMILIES:
            raise ValueError(f"family must be one of {FAMILIES}, got {self.family!r}")
        for name in ("tip_mass_ratio", "root_mass_ratio", "root_inertia_ratio",
                     "radius_ratio"):
            value = getattr(self, name)
            if math.isnan(value) or value < 0:
                raise ValueError(f"{name} must be in [0, inf], got {value!r}")
        if math.isinf(self.radius_ratio):
            raise ValueError("radius_ratio must be finite")

    def describe(self):
        """The ratios in one line, for error messages."""
        return (f"{self.family} family, tip mass ratio {self.tip_mass_ratio:.3g}, root mass ratio "
                f"{self.root_mass_ratio:.3g}, root inertia ratio {self.root_inertia_ratio:.3g}, "
                f"radius ratio {self.radius_ratio:.3g}")

    @property
    def root_clamped(self):
        """True when the root cannot move (infinite body mass or inertia)."""
        if self.family == "symmetric":
            return math.isinf(self.root_mass_ratio)
        return math.isinf(self.root_inertia_ratio)

    @property
    def tip_pinned(self):
        """True when the tip cannot move (infinite tip mass)."""
        return math.isinf(self.tip_mass_ratio)


def basis_derivatives(beta, xi):
    """Scaled derivatives of the four basis functions.

    Parameters
    ----------
    beta : array_like, shape (...)
        lambda * L0, > 0.
    xi : array_like, broadcastable with `beta`
        z / L0 in [0, 1].

    Returns
    -------
    ndarray, shape (..., 4, 4)
        ``[..., k, j]`` is d^k phi_j / d xi^k divided by beta^k, for
        k = 0..3 and phi = (cos, sin, exp(-beta xi), exp(-beta (1 - xi))).
    """
    beta, xi = np.broadcast_arrays(np.asarray(beta, float), np.asarray(xi, float))
    t = beta * xi
    c, s = np.cos(t), np.sin(t)
    e3, e4 = np.exp(-t), np.exp(-(beta - t))
    return np.stack([
        np.stack([c, s, e3, e4], axis=-1),
        np.stack([-s, c, -e3, e4], axis=-1),
        np.stack([-c, -s, e3, e4], axis=-1),
        np.stack([s, -c, -e3, e4], axis=-1),
    ], axis=-2)


def _end_derivatives(beta):
    """`basis_derivatives` at the root (xi = 0) and the tip (xi = 1), filled directly.

    Returns two arrays of shape (..., 4, 4); the fast path of the root solver.
    """
    beta = np.asarray(beta, float)
    c, s, e = np.cos(beta), np.sin(beta), np.exp(-beta)
    root = np.empty(beta.shape + (4, 4))
    root[..., :, 0] = (1.0, 0.0, -1.0, 0.0)
    root[..., :, 1] = (0.0, 1.0, 0.0, -1.0)
    root[..., :, 2] = (1.0, -1.0, 1.0, -1.0)
    root[..., :, 3] = e[..., None]
    tip = np.empty(beta.shape + (4, 4))
    tip[..., 0, 0], tip[..., 0, 1] = c, s
    tip[..., 1, 0], tip[..., 1, 1] = -s, c
    tip[..., 2, 0], tip[..., 2, 1] = -c, -s
    tip[..., 3, 0], tip[..., 3, 1] = s, -c
    tip[..., :, 2] = e[..., None] * np.array([1.0, -1.0, 1.0, -1.0])
    tip[..., :, 3] = 1.0
    return root, tip


def boundary_matrix(beta, boundary, normalize=True):
    """The 4x4 boundary-condition matrix M(beta), rows normalized to unit length.

    ``M @ C = 0`` are the root (rows 0, 1) and tip (rows 2, 3) conditions on
    the basis coefficients C; a natural frequency is a beta > 0 where M is
    singular.

    Parameters
    ----------
    beta : array_like, shape (...)
    boundary : BoomBoundary
    normalize : bool
        Scale each row to unit length (default).  Unnormalized rows are
        affine in the mass ratios they carry (used by the design charts).

    Returns
    -------
    ndarray, shape (..., 4, 4)
    """
    beta = np.asarray(beta, float)
    b = beta[..., None]
    root, tip = _end_derivatives(beta)
    rows = np.empty(beta.shape + (4, 4))
    if boundary.family == "symmetric":
        rows[..., 0, :] = root[..., 1, :]
        if boundary.root_clamped:
            rows[..., 1, :] = root[..., 0, :]
        else:
            rows[..., 1, :] = root[..., 3, :] - boundary.root_mass_ratio * b * root[..., 0, :]
    else:
        r = boundary.radius_ratio
        rows[..., 0, :] = root[..., 0, :] - r * b * root[..., 1, :]
        if boundary.root_clamped:
            rows[..., 1, :] = root[..., 1, :]
        else:
            rows[..., 1, :] = (r * b * root[..., 3, :] - root[..., 2, :]
                               - boundary.root_inertia_ratio * b**3 * root[..., 1, :])
    rows[..., 2, :] = tip[..., 2, :]
    if boundary.tip_pinned:
        rows[..., 3, :] = tip[..., 0, :]
    else:
        rows[..., 3, :] = tip[..., 3, :] + boundary.tip_mass_ratio * b * tip[..., 0, :]
    if not normalize:
        return rows
    return rows / np.linalg.norm(rows, axis=-1, keepdims=True)


def frequency_determinant(beta, boundary):
    """The frequency equation: det M(beta), zero at each natural frequency.

    Entire in beta (no poles, unlike the paper's tan/sec form); each simple
    root is a sign change.  Row normalization keeps |det| <= 1.
    """
    return np.linalg.det(boundary_matrix(beta, boundary))


def clamped_clamped_count(beta):
    """Number of clamped-clamped boom frequencies below beta (J0 of Wittrick-Williams).

    The clamped-clamped roots solve cos(beta) cosh(beta) = 1; with
    i = floor(beta / pi), J0 = i - (1 - (-1)^i sgn(1 - cos beta cosh beta)) / 2
    (Williams & Wittrick 1970), evaluated as sgn(sech beta - cos beta).
    """
    beta = np.asarray(beta, float)
    i = np.floor(beta / np.pi)
    sign = np.sign(1.0 / np.cosh(np.minimum(beta, 700.0)) - np.cos(beta))
    parity = np.where(i % 2 == 0, 1.0, -1.0)
    return (i - (1.0 - parity * sign) / 2.0).astype(int)


def rigid_mode_count(boundary):
    """Zero-frequency modes of the family: 1 (translation or rotation) or 0.

    A clamped root or a pinned tip removes the family's rigid-body mode.
    """
    return 0 if (boundary.root_clamped or boundary.tip_pinned) else 1


def member_dynamic_stiffness(beta):
    """Dynamic stiffness of one uniform beam member, scaled.

    Nodal unknowns (y(0), y'(0)/lambda, y(l), y'(l)/lambda) of a member of
    length l with beta = lambda l; the physical matrix is EI lambda^3 times
    the returned one, so members of different lengths assemble directly.
    Poles at the member's clamped-clamped frequencies.

    Parameters
    ----------
    beta : ndarray, shape (...)

    Returns
    -------
    ndarray, shape (..., 4, 4), symmetric
    """
    root, tip = _end_derivatives(beta)
    # nodal displacements from coefficients, and the nodal forces conjugate to
    # them (the boundary terms of the strain-energy variation)
    nodal = np.stack([root[..., 0, :], root[..., 1, :], tip[..., 0, :], tip[..., 1, :]], axis=-2)
    forces = np.stack([root[..., 3, :], -root[..., 2, :], -tip[..., 3, :], tip[..., 2, :]], axis=-2)
    # K = F A^-1  <=>  K^T = A^-T F^T
    k = np.swapaxes(np.linalg.solve(np.swapaxes(nodal, -1, -2),
                                    np.swapaxes(forces, -1, -2)), -1, -2)
    return 0.5 * (k + np.swapaxes(k, -1, -2))


def _boundary_transform(beta, boundary, nodes):
    """Map the independent unknowns onto (y, y'/lambda) at `nodes` nodes.

    Returns the transform, shape (..., 2 nodes, n), and the indices of the
    root and tip unknowns in the reduced set (None where removed).
    """
    columns, root_index, tip_index = [], None, None
    size = 2 * nodes
    if not boundary.root_clamped:
        column = np.zeros(size)
        if boundary.family == "symmetric":
            column[0] = 1.0                       # y(0) free, y'(0) = 0
        else:
            column[1] = 1.0                       # y'(0) free, y(0) = R y'(0)
        columns.append(column)
        root_index = 0
    for j in range(2, size - 2):                  # interior nodes are free
        column = np.zeros(size)
        column[j] = 1.0
        columns.append(column)
    if not boundary.tip_pinned:
        column = np.zeros(size)
        column[size - 2] = 1.0
        tip_index = len(columns)
        columns.append(column)
    column = np.zeros(size)
    column[size - 1] = 1.0
    columns.append(column)
    transform = np.broadcast_to(np.array(columns).T, beta.shape + (size, len(columns))).copy()
    if root_index is not None and boundary.family == "antisymmetric":
        # y(0) = R y'(0) = r beta (y'(0) / lambda)
        transform[..., 0, 0] = boundary.radius_ratio * beta
    return transform, root_index, tip_index


def _reduced_dynamic_stiffness(beta, boundary, split=None):
    """The boom's dynamic stiffness with the root and tip conditions applied.

    The boom is one member, or two members joined at xi = `split`; each
    layout has its poles at its own members' clamped-clamped frequencies.
    Unknowns are (y, y'/lambda) at the nodes, stiffness scaled by
    1/(EI lambda^3): a congruence of the physical matrix, so the count of
    negative eigenvalues is the same.  Returns shape (..., n, n).
    """
    beta = np.asarray(beta, float)
    if split is None:
        k = member_dynamic_stiffness(beta)
        nodes = 2
    else:
        k = np.zeros(beta.shape + (6, 6))
        k[..., :4, :4] += member_dynamic_stiffness(split * beta)
        k[..., 2:, 2:] += member_dynamic_stiffness((1.0 - split) * beta)
        nodes = 3
    transform, root_index, tip_index = _boundary_transform(beta, boundary, nodes)
    reduced = np.swapaxes(transform, -1, -2) @ k @ transform
    # the body and the tip mass: -m omega^2 / (EI lambda^3)
    if root_index is not None:
        if boundary.family == "symmetric":
            reduced[..., 0, 0] -= boundary.root_mass_ratio * beta
        else:
            reduced[..., 0, 0] -= boundary.root_inertia_ratio * beta**3
    if tip_index is not None:
        reduced[..., tip_index, tip_index] -= boundary.tip_mass_ratio * beta
    return reduced


# The one-member layout has poles at the clamped-clamped roots of beta; the
# two-member layout, split at an irrational point, has them at those of
# split * beta and (1 - split) * beta.  Counting each beta on the layout
# farther from its poles keeps the small eigenvalues above round-off.
_SPLIT = (math.sqrt(5.0) - 1.0) / 2.0

#: Below this lambda*L0 the basis cos, sin, exp(-beta xi), exp(-beta (1 - xi)) is nearly dependent
#: and the count and the determinant lose precision: a root at 1.3e-3 (tip mass 1e12 boom masses on a
#: clamped root) is still right to 1e-8 against the heavy-tip asymptote, one at 1.3e-5 is 2 % off,
#: and near 4e-6 the count itself fails.  A satellite with a root below it is refused.
SMALLEST_RESOLVED_ROOT = 1e-3


def _pole_distance(beta):
    """|cos b - sech b| for b past the first clamped-clamped root's neighbourhood, else 1."""
    distance = np.abs(np.cos(beta) - 1.0 / np.cosh(np.minimum(beta, 700.0)))
    return np.where(beta < 4.0, 1.0, distance)


def _negative_eigenvalue_count(matrices):
    """Negative eigenvalues of symmetric matrices, after diagonal equilibration.

    The congruence D K D with D = diag(1/sqrt(max(|K_ii|, 1))) keeps the
    count (Sylvester's law of inertia) and tames the large diagonal terms of
    a heavy body or tip.
    """
    scale = 1.0 / np.sqrt(np.maximum(np.abs(np.diagonal(matrices, axis1=-2, axis2=-1)), 1.0))
    equilibrated = matrices * scale[..., :, None] * scale[..., None, :]
    return np.count_nonzero(np.linalg.eigvalsh(equilibrated) < 0.0, axis=-1)


def roots_below(beta, boundary):
    """Number of flexible roots lambda*L0 strictly below `beta` (Wittrick-Williams).

    Parameters
    ----------
    beta : array_like, shape (...), > 0
    boundary : BoomBoundary

    Returns
    -------
    ndarray of int, shape (...)
        Flexible modes only: the family's rigid-body mode is not counted.
    """
    beta = np.asarray(beta, float)
    shape = beta.shape
    beta = beta.reshape(-1)
    count = np.empty(beta.shape, int)
    split = _pole_distance(beta) < np.minimum(_pole_distance(_SPLIT * beta),
                                              _pole_distance((1.0 - _SPLIT) * beta))
    one = ~split
    if np.any(one):
        b = beta[one]
        count[one] = (clamped_clamped_count(b)
                      + _negative_eigenvalue_count(_reduced_dynamic_stiffness(b, boundary)))
    if np.any(split):
        b = beta[split]
        count[split] = (clamped_clamped_count(_SPLIT * b)
                        + clamped_clamped_count((1.0 - _SPLIT) * b)
                        + _negative_eigenvalue_count(_reduced_dynamic_stiffness(b, boundary, _SPLIT)))
    return (count - rigid_mode_count(boundary)).reshape(shape)


def _isolate(boundary, lower, upper, count_lower, count_upper):
    """Split the cells [lower, upper] until each bracket holds exactly one root.

    Returns the brackets' ends and the number of roots below each, sorted.
    """
    brackets = []
    lo, hi = np.asarray(lower, float), np.asarray(upper, float)
    clo, chi = np.asarray(count_lower), np.asarray(count_upper)
    for _ in range(60):
        jump = chi - clo
        single = jump == 1
        brackets.append((lo[single], hi[single], clo[single]))
        many = jump > 1
        if not np.any(many):
            break
        lo, hi, clo, chi = lo[many], hi[many], clo[many], chi[many]
        pieces = 8
        edges = lo[:, None] + (hi - lo)[:, None] * np.linspace(0.0, 1.0, pieces + 1)
        counts = roots_below(edges[:, 1:-1], boundary)
        counts = np.concatenate([clo[:, None], counts, chi[:, None]], axis=1)
        lo, hi = edges[:, :-1].ravel(), edges[:, 1:].ravel()
        clo, chi = counts[:, :-1].ravel(), counts[:, 1:].ravel()
    else:
        raise RuntimeError("could not separate the roots: multiple root?")
    lo = np.concatenate([b[0] for b in brackets])
    hi = np.concatenate([b[1] for b in brackets])
    index = np.concatenate([b[2] for b in brackets])
    order = np.argsort(index)
    return lo[order], hi[order], index[order]


def _refine(boundary, lo, hi):
    """Roots of the determinant in brackets holding exactly one root each.

    Vectorized Anderson-Bjorck (modified regula falsi), which keeps every
    root bracketed and converges superlinearly; brackets whose ends show no sign
    change (only possible through round-off at a bracket end) are bisected
    on the Wittrick-Williams count instead.
    """
    lo, hi = lo.copy(), hi.copy()
    flo, fhi = frequency_determinant(lo, boundary), frequency_determinant(hi, boundary)
    no_change = np.sign(flo) == np.sign(fhi)
    if np.any(no_change):
        index = roots_below(lo[no_change], boundary)
        a, b = lo[no_change], hi[no_change]
        for _ in range(64):
            mid = 0.5 * (a + b)
            above = roots_below(mid, boundary) > index
            b = np.where(above, mid, b)
            a = np.where(above, a, mid)
        lo[no_change] = hi[no_change] = 0.5 * (a + b)
        flo[no_change] = fhi[no_change] = 0.0
    # Anderson-Bjorck: b is the newest estimate, a the other end of the
    # bracket; when the new value keeps its sign the stale end's value is
    # scaled down by m = 1 - f(c)/f(b), which avoids the one-sided, linear
    # convergence of plain regula falsi.
    a, fa, b, fb = lo, flo, hi, fhi
    active = np.abs(b - a) > 8e-16 * np.maximum(a, b)
    for _ in range(100):
        if not np.any(active):
            break
        # converged: the next secant step would move b by less than an ulp
        with np.errstate(invalid="ignore", divide="ignore"):
            step = fb * (b - a) / (fb - fa)
        settled = active & ((fb == 0) | (np.abs(step) <= 4e-16 * b))
        active &= ~settled
        if not np.any(active):
            break
        ai, fai, bi, fbi = a[active], fa[active], b[active], fb[active]
        c = bi - step[active]
        low, high = np.minimum(ai, bi), np.maximum(ai, bi)
        c = np.where((c > low) & (c < high), c, 0.5 * (ai + bi))
        fc = frequency_determinant(c, boundary)
        crossed = np.sign(fc) != np.sign(fbi)          # root between c and b
        with np.errstate(invalid="ignore", divide="ignore"):
            m = 1.0 - fc / fbi
        m = np.where(m > 0, m, 0.5)
        a[active] = np.where(crossed, bi, ai)
        fa[active] = np.where(crossed, fbi, fai * m)
        b[active] = c
        fb[active] = fc
        done = np.abs(b[active] - a[active]) <= 4e-16 * c
        active[np.flatnonzero(active)[done]] = False
    return b


def family_roots(boundary, count=None, upper=None):
    """The first flexible roots lambda*L0 of one family, in increasing order.

    Parameters
    ----------
    boundary : BoomBoundary
    count : int, optional
        How many roots (>= 1).
    upper : float, optional
        Instead of `count`, every root below this beta.

    Returns
    -------
    ndarray, shape (count,)

    Notes
    -----
    Brackets come from the Wittrick-Williams count on a grid of spacing
    pi/4 (the roots of each family are about pi apart), subdivided wherever
    a cell holds more than one root; each bracket is then refined on the
    determinant to round-off.
    """
    if (count is None) == (upper is None):
        raise ValueError("give exactly one of count or upper")
    if count is not None:
        count = count_at_least("count", count)
        upper = (count + 2) * np.pi
        while roots_below(upper, boundary) < count:
            upper *= 1.5
    elif not upper > 0:
        raise ValueError(f"upper must be > 0, got {upper!r}")
    # The grid avoids beta = (k + 1/2) pi, where the clamped-clamped poles of
    # the dynamic stiffness lie within round-off for large k.  Its lowest
    # point must have no flexible root below it.
    step = np.pi / 4
    grid = 0.3 * step + step * np.arange(int(np.ceil(upper / step)) + 2)
    counts = roots_below(grid, boundary)
    while counts[0] > 0:
        if grid[0] <= SMALLEST_RESOLVED_ROOT:
            raise ValueError(f"a flexible root below lambda*L0 = {SMALLEST_RESOLVED_ROOT:g}: the ratios of "
                             f"this satellite ({boundary.describe()}) are beyond what the exact solver "
                             f"resolves (its roots lose accuracy as 1/(lambda L0)^4 below that)")
        lower = max(grid[0] * 0.25, SMALLEST_RESOLVED_ROOT)
        grid = np.concatenate([[lower], grid])
        counts = np.concatenate([roots_below([lower], boundary), counts])
    if np.any(np.diff(counts) < 0):
        raise RuntimeError("root count decreased with frequency: numerical breakdown")
    cells = np.nonzero(np.diff(counts) > 0)[0]
    if cells.size == 0:
        return np.empty(0)
    lo, hi, _ = _isolate(boundary, grid[cells], grid[cells + 1], counts[cells], counts[cells + 1])
    roots = _refine(boundary, lo, hi)
    if count is not None:
        return roots[:count]
    return roots[roots < upper]


def mode_coefficients(beta, boundary):
    """Basis coefficients C (unit length) of the mode shape at each root.

    Parameters
    ----------
    beta : array_like, shape (n,)
        Roots of the frequency equation.
    boundary : BoomBoundary

    Returns
    -------
    ndarray, shape (n, 4)
        The right singular vector of M(beta) for its smallest singular value.
    """
    matrices = boundary_matrix(np.asarray(beta, float), boundary)
    _, _, vh = np.linalg.svd(matrices)
    return vh[..., -1, :]
