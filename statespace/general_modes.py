"""Exact natural modes of a general satellite: a rigid body and K booms in three dimensions.

Each boom talks to the body only through its root, so the satellite is a
substructure problem (restated in `docs/model.md`):

- `statespace.boom_stiffness` gives each boom's exact dynamic stiffness in its
  own axes, root DOFs (u_e, u_1, u_2, theta_e, theta_1, theta_2) and tip DOFs;
- the root DOFs are carried to the body's 6-vector q_b = (X, Theta) by the
  rigid offset, q_root = T_k q_b with T_k = blockdiag(R_k, R_k) [[I, -skew(r_k)], [0, I]];
- the assembled nodal dynamic stiffness (body 6 DOFs and every boom's tip
  DOFs) is K(w) = -w^2 M_body + sum_k (boom k's nodal matrix carried by T_k).

Keeping the tip DOFs (instead of condensing them into a 6 x 6 matrix)
keeps K(w) free of poles at the booms' clamped-root frequencies, where a
symmetric set of booms has modes in which the body stands still; the only
poles left are the members' clamped-clamped frequencies.

Roots are counted by Wittrick-Williams: the number of natural frequencies
below w is J(w) = sum over members of their clamped-clamped counts + the
number of negative eigenvalues of K(w), read off its Bunch-Kaufman LDL^T
factorization (Sylvester's law of inertia).  Each root is isolated by
bisection on J, never on sign changes; a bracket with a jump of m > 1 that
survives bisection to a relative width of 1e-9 is an m-fold (repeated)
frequency.  Inside an isolating bracket free of member poles the (s+1)-th
eigenvalue of D K(w) D (s = negative eigenvalues at the lower end, D a
fixed diagonal equilibration) changes sign exactly at the root, once, for
simple and repeated roots alike: safeguarded Newton on it gives the root to
round-off.  The count must rise at each simple root so found, and a root
that round-off in K could move by more than `ROOT_ROUNDOFF_LIMIT` is
refused.  The shapes are the null space of K at the root,
mass-orthonormalized inside each eigenspace.
"""

__all__ = ["GeneralModes", "GeneralMode", "general_natural_modes", "count_modes_below",
           "nodal_dynamic_stiffness", "root_transform"]

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import lapack as _lapack

from . import boom_stiffness as bs
from .frequency_equation import clamped_clamped_count
from .limits import MAX_GENERAL_MODE_WORK, MAX_MODE_SET
from .validation import count_at_least

#: Relative width of the window around a root within which m roots are one m-fold frequency: a
#: symmetric pair is split by round-off by up to about 1e-11 (a root 100 lengths off the centre
#: of mass), so two distinct roots closer than this are reported as one repeated frequency.
REPEATED_ROOT_WIDTH = 1e-9
RIGID_BODY_MODE_COUNT = 6
#: A cell narrower than this (relative) still holding a member's pole: the root sits on the pole.
POLE_WIDTH = 1e-13
#: A boom (with its tip) lighter than this fraction of the satellite: the body's terms swamp the
#: boom's in floating point (at 1e-16 the roots came out wrong); its modes are then those of a
#: boom clamped to an immovable body.
LIGHTEST_BOOM_FRACTION = 1e-10

#: The largest first-order round-off bound accepted on a root's relative omega^2: eps |q|^T |K| |q| /
#: (omega^2 q^T M q) at the root (the examples: below 1e-14; random satellites with booms 10^5 apart
#: in stiffness: up to 1e-7, their roots off by 0.1 to 0.4 of it; a 1 mm stub of EI / L^3 = 1e11
#: beside a 10 m boom: 4e-6, its roots 1.5e-6 off).
ROOT_ROUNDOFF_LIMIT = 1e-7
#: The count is checked below and above each simple root at this relative distance (or the root's
#: round-off bound, if wider): it must rise in between, by one.  Not closer: near a root the count
#: itself may flicker by round-off (a body 1e5 times heavier than its boom: within 1e-9 of the root).
ROOT_CHECK_WIDTH = 1e-7
#: Components of a shape (weighted as for its sign) this close, relative, to the largest tie with it: the
#: first of them is made positive.
SIGN_TIE = 1e-9

_SYTRF = _lapack.dsytrf
_SYEVR = _lapack.dsyevr
_SYTRS = _lapack.dsytrs
#: Newton has converged when its next step is below this (relative; the step's own round-off at the
#: root, eps |D K D| over the slope, is 1e-15 to 5e-15, so a root may take a step or two more)
NEWTON_TOLERANCE = 1e-15
#: Newton's last move below this (relative): the next eigenpair by one step of inverse iteration
#: from the last eigenvector (`_inverse_eigenpairs`) rather than by bisection
INVERSE_ITERATION_MOVE = 1e-3


@functools.lru_cache(maxsize=None)
def _triangle(n):
    """The row and column indices of the upper triangle of an n x n matrix (np.triu_indices), read-only."""
    rows, columns = np.triu_indices(n)
    rows.setflags(write=False)
    columns.setflags(write=False)
    return rows, columns


def _skew(vector):
    x, y, z = vector
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def _cross(a, b):
    """a x b of two 3-vectors, as `np.cross` computes it (without its overhead)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def root_transform(boom):
    """T_k (6 x 6): the boom's root 6-vector in its own axes from the body's 6-vector q_b.

    Root displacement X + Theta x r, root rotation Theta, both rotated into
    (e, a1, a2) by the boom's axes R.
    """
    axes = np.asarray(boom.axes, float)
    offset = np.eye(6)
    offset[:3, 3:] = -_skew(np.asarray(boom.root, float))
    rotate = np.zeros((6, 6))
    rotate[:3, :3] = rotate[3:, 3:] = axes
    return rotate @ offset


class _Assembly:
    """Index bookkeeping and the assembled nodal matrix of one satellite, vectorized over frequency."""

    def __init__(self, satellite):
        self.satellite = satellite
        self.booms = tuple(satellite.booms)
        self.parts = [bs.boom_assembly(b) for b in self.booms]
        self.transforms = [root_transform(b) for b in self.booms]
        self.tip_sizes = [len(p.tip_dof_names) for p in self.parts]
        self.offsets = [int(o) for o in 6 + np.concatenate([[0], np.cumsum(self.tip_sizes)[:-1]])]
        self.size = 6 + int(sum(self.tip_sizes))
        body = satellite.body
        self.body_mass_matrix = np.zeros((6, 6))
        self.body_mass_matrix[:3, :3] = body.mass * np.eye(3)
        self.body_mass_matrix[3:, 3:] = np.asarray(body.inertia, float)
        # P_k: boom k's nodal vector (root in its axes, then its tip DOFs) from the assembled vector
        self.gathers = []
        for t, start, nt in zip(self.transforms, self.offsets, self.tip_sizes):
            gather = np.zeros((6 + nt, self.size))
            gather[:6, :6] = t
            gather[6:, start:start + nt] = np.eye(nt)
            self.gathers.append(gather)
        self._fuse_members()

    def _fuse_members(self):
        """Every member of every boom as one linear map from its dimensionless entries to K.

        Each boom's K is sum_j entry_j(omega) B_j - omega^2 M with constant
        B_j and M (`statespace.boom_stiffness.BoomAssembly`); carried to the
        body by P_k, K(omega) = e(omega) . C - omega^2 M_total with
        C_j = P_k^T B_j P_k, so the entries of all members of all booms are
        computed together, in one pass for any number of frequencies.

        Only the places of the upper triangle that some C_j or M_total
        reaches are kept (`_upper`, flat indices into the size x size
        matrix): the body block, each boom's body-tip and tip blocks (the tip
        blocks of different booms never meet).  The factorizations read the
        upper triangle alone; `_symmetric` gives the whole matrix.  P_k is
        T_k on the body's 6 DOFs and the identity on the boom's tip DOFs, so
        the body-body block of C_j is T_k^T B_rr T_k (made symmetric), its
        body-tip block T_k^T B_rt and its tip block B_tt.
        """
        body_rows, body_columns = _triangle(6)
        rows, columns, blocks = [body_rows], [body_columns], []
        place = body_rows.size
        for start, nt in zip(self.offsets, self.tip_sizes):
            cross = np.arange(6 * nt)
            tip_rows, tip_columns = _triangle(nt)
            rows += [cross // nt, start + tip_rows]
            columns += [start + cross % nt, start + tip_columns]
            blocks.append((slice(place, place + cross.size), slice(place + cross.size,
                                                                   place + cross.size + tip_rows.size),
                           (tip_rows, tip_columns)))
            place += cross.size + tip_rows.size
        rows, columns = np.concatenate(rows), np.concatenate(columns)

        def carried(local, k):
            """The upper places (..., places) of P_k^T local P_k, local (..., 6 + nt, 6 + nt)."""
            t = self.transforms[k]
            cross, tip, (tip_rows, tip_columns) = blocks[k]
            out = np.zeros(local.shape[:-2] + (place,))
            body = t.T @ local[..., :6, :6] @ t
            body = 0.5 * (body + np.swapaxes(body, -1, -2))
            out[..., :body_rows.size] = body[..., body_rows, body_columns]
            out[..., cross] = (t.T @ local[..., :6, 6:]).reshape(local.shape[:-2] + (-1,))
            out[..., tip] = local[..., 6 + tip_rows, 6 + tip_columns]
            return out

        n_bending = sum(len(p.bending_lengths) for p in self.parts)
        n_torsion = sum(p.torsion is not None for p in self.parts)
        entries = 6 * n_bending + 2 * n_torsion
        stiffness = np.empty((entries, place))
        rates = np.empty((entries, place))
        constant = np.zeros(place)
        constant[:body_rows.size] = self.body_mass_matrix[body_rows, body_columns]
        lengths, scales, twists = [], [], []
        b = t = 0
        for k, part in enumerate(self.parts):
            local_k, local_m, mass = part.entry_basis()
            # the boom's stiffness and rate bases and its mass, carried together
            both = carried(np.concatenate([local_k, local_m, mass[None]]), k)
            count = local_k.shape[0]
            local_k, local_m = both[:count], both[count:2 * count]
            nb = len(part.bending_lengths)
            bending = slice(6 * b, 6 * (b + nb))
            stiffness[bending] = local_k[:6 * nb]
            rates[bending] = local_m[:6 * nb]
            if part.torsion is not None:
                torsion = slice(6 * n_bending + 2 * t, 6 * n_bending + 2 * t + 2)
                stiffness[torsion] = local_k[6 * nb:]
                rates[torsion] = local_m[6 * nb:]
                twists.append(part.torsion)
                t += 1
            b += nb
            lengths += list(part.bending_lengths)
            scales += list(part.bending_scales)
            constant += both[-1]
        self._bending = (np.array(lengths), np.array(scales))
        self._twists = np.array(twists).reshape(-1, 2)
        self._upper_rows, self._upper_columns = rows, columns
        self._upper = rows * self.size + columns
        self._upper_weight = np.where(rows == columns, 1.0, 2.0)     # q^T A q from the upper triangle
        diagonal = np.flatnonzero(rows == columns)
        self._upper_diagonal = diagonal[np.argsort(rows[diagonal])]  # the places of A_00, A_11, ...
        self._upper_stiffness, self._upper_rates, self._upper_constant = stiffness, rates, constant

    def _beta_theta(self, omega):
        """beta = L sqrt(omega) (rho / EI)^(1/4) of every bending member and theta = omega L sqrt(rho_Ip / GJ)
        of every torsion member at the frequencies `omega` (n,): shapes (n, members)."""
        lengths, scales = self._bending
        beta = lengths * (np.sqrt(omega)[:, None] * scales)
        theta = omega[:, None] * self._twists[:, 0] * self._twists[:, 1]
        return beta, theta

    def _entries(self, omega, rates=False):
        beta, theta = self._beta_theta(omega)
        if rates:
            parts = [bs.bending_entry_rates(beta), bs.torsion_entry_rates(theta)]
        else:
            parts = [bs.bending_entries(beta), bs.torsion_entries(theta)]
        return np.concatenate([p.reshape(omega.size, -1) for p in parts], axis=1)

    def _entries_and_rates(self, omega):
        """`_entries` and `_entries(rates=True)` in one pass (the trigonometry shared)."""
        beta, theta = self._beta_theta(omega)
        bending, bending_rates = bs._bending_entries_and_rates(beta)
        twist, twist_rates = bs._torsion_entries_and_rates(theta)
        n = omega.size
        return (np.concatenate([bending.reshape(n, -1), twist.reshape(n, -1)], axis=1),
                np.concatenate([bending_rates.reshape(n, -1), twist_rates.reshape(n, -1)], axis=1))

    def _upper_stiffness_matrix(self, flat, entries=None):
        """K at the frequencies `flat` (n,), shape (n, size, size), its upper triangle only (the rest 0)."""
        if entries is None:
            entries = self._entries(flat)
        upper = entries @ self._upper_stiffness
        upper -= (flat * flat)[:, None] * self._upper_constant
        k = np.zeros((flat.size, self.size * self.size))
        k[:, self._upper] = upper
        return k.reshape(flat.size, self.size, self.size)

    def _upper_mass(self, rates):
        """-dK/d(omega^2) on the upper triangle's places `_upper`, shape (n, places), from the entries' rates."""
        upper = rates @ self._upper_rates
        upper += self._upper_constant
        return upper

    def _symmetric(self, upper):
        """The symmetric matrices (n, size, size) whose upper triangles are `upper` (n, places)."""
        full = np.zeros((upper.shape[0], self.size * self.size))
        full[:, self._upper_columns * self.size + self._upper_rows] = upper
        full[:, self._upper] = upper
        return full.reshape(-1, self.size, self.size)

    def _quadratic(self, upper, a, b):
        """a_n^T A_n b_n for symmetric A_n given by their upper triangles (n, places); a, b (n, size)."""
        return np.einsum("np,np->n", upper * self._upper_weight,
                         a[:, self._upper_rows] * b[:, self._upper_columns])

    def matrix(self, omega):
        """The assembled nodal dynamic stiffness, shape (size, size), or (n, size, size) for n frequencies."""
        omega = np.asarray(omega, float)
        flat = np.atleast_1d(omega)
        upper = self._entries(flat) @ self._upper_stiffness
        upper -= (flat * flat)[:, None] * self._upper_constant
        k = self._symmetric(upper)
        return k if omega.ndim else k[0]

    def mass_matrix(self, omega):
        """-dK/d(omega^2): the exact mass of the dynamic shapes, (size, size) or (n, size, size).

        For exact dynamic stiffness, q^T (-dK/d omega^2) q is the kinetic-energy
        mass of the exact motion with nodal values q, booms included (the
        identity behind Wittrick-Williams); the quadrature of
        `GeneralModes.generalized_mass` computes the same mass independently.
        """
        omega = np.asarray(omega, float)
        flat = np.atleast_1d(omega)
        m = self._symmetric(self._upper_mass(self._entries(flat, rates=True)))
        return m if omega.ndim else m[0]

    def member_count(self, omega):
        """Clamped-clamped frequencies of every member below `omega` (the J0 of Wittrick-Williams)."""
        omega = np.asarray(omega, float)
        flat = np.atleast_1d(omega)
        beta, theta = self._beta_theta(flat)
        # below pi there is no bending root (the first is 4.73); the general formula's sign of
        # sech - cos is round-off there for tiny beta (as `statespace.boom_stiffness.member_clamped_count`)
        total = np.where(beta < np.pi, 0, clamped_clamped_count(beta)).sum(axis=-1)
        total = total + np.where(theta > 0, np.ceil(theta / np.pi) - 1, 0).astype(int).sum(axis=-1)
        return total if omega.ndim else int(total[0])

    @staticmethod
    def _equilibration(diagonal):
        """D = diag(1/sqrt|K_ii|), floored at 1e-12 of the largest |K_ii|: shape of `diagonal` (..., size)."""
        diagonal = np.abs(diagonal)
        floor = 1e-300 + 1e-12 * diagonal.max(axis=-1, keepdims=True)
        return 1.0 / np.sqrt(np.maximum(diagonal, floor))

    def _equilibrated(self, flat):
        """D K D and D at the frequencies `flat` (n,), the upper triangle only (the factorizations read it)."""
        k = self._upper_stiffness_matrix(flat)
        scale = self._equilibration(np.diagonal(k, axis1=-2, axis2=-1))
        k *= scale[:, :, None]
        k *= scale[:, None, :]
        return k, scale

    def equilibrated(self, omega):
        """D K D with D = diag(1/sqrt|K_ii|): the same inertia (Sylvester), tamer magnitudes."""
        k = self.matrix(omega)
        scale = self._equilibration(np.diagonal(k, axis1=-2, axis2=-1))
        return k * scale[..., :, None] * scale[..., None, :], scale

    def equilibration(self, omega):
        """D of `equilibrated` at the frequencies `omega` (n,), from the diagonal of K alone."""
        flat = np.atleast_1d(np.asarray(omega, float))
        diagonal = self._entries(flat) @ self._upper_stiffness[:, self._upper_diagonal]
        diagonal -= (flat * flat)[:, None] * self._upper_constant[self._upper_diagonal]
        return self._equilibration(diagonal)

    def _counts(self, flat):
        """(modes below, members' clamped-clamped frequencies below) at the frequencies `flat` (n,)."""
        kd, _ = self._equilibrated(flat)
        members = self.member_count(flat)
        return members + _negative_eigenvalues(kd), members

    def count(self, omega):
        """Modes (rigid ones included) with natural frequency strictly below `omega` (scalar or array)."""
        total, _ = self._counts(np.atleast_1d(np.asarray(omega, float)))
        return total if np.ndim(omega) else int(total[0])

    def nodal_of_boom(self, vector, index):
        """Boom `index`'s nodal vector (root in its own axes, then its tip DOFs) from an assembled vector."""
        return self.gathers[index] @ vector

    def mass_product(self, omega_a, a, omega_b, b):
        """The kinetic-energy bilinear form of two assembled motions (whole satellite)."""
        total = a[:6] @ self.body_mass_matrix @ b[:6]
        for i, part in enumerate(self.parts):
            total += bs.boom_mass_product(omega_a, self.nodal_of_boom(a, i),
                                          omega_b, self.nodal_of_boom(b, i), part)
        return float(total)


def _negative_eigenvalues(matrices):
    """Negative eigenvalues of each symmetric matrix (n, N, N) given by its upper triangle, by LDL^T.

    Bunch-Kaufman (LAPACK dsytrf): P A P^T = L D L^T with D block diagonal,
    so A has the inertia of D (Sylvester); normwise backward stable, like a
    symmetric eigensolver, at a few times less work for the count of
    Wittrick-Williams.  A 1 x 1 block is a pivot d_k (ipiv > 0); a 2 x 2
    block (a pair of negative ipiv) has one negative eigenvalue and one
    positive: Bunch-Kaufman takes one only where |a_kk a_rr| < alpha^2 a_rk^2
    (alpha = 0.64), so its determinant is negative.  `matrices` is
    overwritten.  A matrix that is not finite (at a member's pole) is counted
    from its eigenvalues (NaN counts as not negative).
    """
    n, size = matrices.shape[:2]
    pivots = np.ones((n, size), np.int64)
    finite = np.isfinite(matrices).all(axis=(1, 2))
    for j in np.flatnonzero(finite).tolist():
        # the C-ordered matrix transposed is the Fortran-ordered same matrix, its lower triangle the
        # upper one here: factorized in place
        a = matrices[j].T
        factor, pivots[j], _ = _SYTRF(a, lower=1, overwrite_a=1)
        if factor is not a:
            a[...] = factor
    d = np.diagonal(matrices, axis1=1, axis2=2)
    negative = np.count_nonzero((d < 0.0) & (pivots > 0), axis=1) + np.count_nonzero(pivots < 0, axis=1) // 2
    if not finite.all():
        bad = np.flatnonzero(~finite)
        negative[bad] = np.count_nonzero(np.linalg.eigvalsh(matrices[bad], UPLO="U") < 0.0, axis=-1)
    return negative


def _eigenpairs(matrices, first, number, width):
    """Eigenpairs first .. first + number - 1 (ascending, 0-based) of each symmetric matrix (n, N, N).

    LAPACK dsyevr on the wanted ones only (bisection and inverse iteration:
    a few times less work than the whole decomposition).  Returns values
    (n, width), inf past `number`, and vectors (n, N, width), 0 past it.
    `matrices` is overwritten; only its upper triangle is read.  A matrix
    that is not finite gets NaN, as from a whole decomposition.
    """
    n, size = matrices.shape[:2]
    values = np.full((n, width), np.inf)
    vectors = np.zeros((n, size, width))
    finite = np.isfinite(matrices).all(axis=(1, 2))
    for j, s, k in zip(range(n), first.tolist(), number.tolist()):
        if s < 0 or s + k > size:
            raise RuntimeError(f"the count asks for eigenvalue {s + k} of a matrix of order {size}")
        if not finite[j]:
            w, z = np.linalg.eigh(matrices[j], UPLO="U")
            values[j, :k], vectors[j, :, :k] = w[s:s + k], z[:, s:s + k]
            continue
        w, z, found, _, info = _SYEVR(matrices[j].T, compute_v=1, range="I", lower=1, il=s + 1, iu=s + k,
                                      overwrite_a=1)
        if info != 0 or found != k:
            raise RuntimeError(f"the symmetric eigensolver failed (LAPACK dsyevr info {info})")
        values[j, :k], vectors[j, :, :k] = w[:k], z[:, :k]
    return values, vectors


def _inverse_eigenpairs(matrices, start):
    """One step of inverse iteration on each symmetric matrix (n, N, N) given by its upper triangle.

    Near a root the wanted eigenvalue of D K D is the one nearest zero and
    the eigenvector of the step before is within a small angle of its own,
    so y = A^-1 start is that eigenvector to within (that angle) x
    |mu| / |the next eigenvalue|, and the Rayleigh quotient start^T y / y^T y
    its eigenvalue: the Bunch-Kaufman factorization (`_negative_eigenvalues`)
    and one solve, a few times less work than bisection on the
    tridiagonal form (`_eigenpairs`).  Returns mu (n,), the unit vectors
    (n, N), the negative eigenvalues of each matrix (its inertia, as the
    count has it) and whether each factorization was nonsingular (where not,
    mu is NaN).  `matrices` is overwritten.
    """
    n, size = matrices.shape[:2]
    solved = np.zeros((n, size))
    pivots = np.ones((n, size), np.int64)
    regular = np.ones(n, bool)
    for j in range(n):
        a = matrices[j].T
        factor, ipiv, info = _SYTRF(a, lower=1, overwrite_a=1)
        if factor is not a:
            a[...] = factor
        pivots[j] = ipiv
        if info != 0:
            regular[j] = False
            continue
        y, info = _SYTRS(factor, ipiv, start[j], lower=1)
        solved[j] = y
        regular[j] = info == 0
    d = np.diagonal(matrices, axis1=1, axis2=2)
    negative = np.count_nonzero((d < 0.0) & (pivots > 0), axis=1) + np.count_nonzero(pivots < 0, axis=1) // 2
    with np.errstate(divide="ignore", invalid="ignore"):
        square = np.einsum("ni,ni->n", solved, solved)
        mu = np.where(regular, np.einsum("ni,ni->n", solved, start) / square, np.nan)
        vectors = solved / np.sqrt(square)[:, None]
    return mu, vectors, negative, regular & np.isfinite(mu) & np.all(np.isfinite(vectors), axis=1)


def nodal_dynamic_stiffness(satellite, omega):
    """The assembled exact dynamic stiffness: the body's 6 DOFs, then each boom's tip DOFs.

    Parameters
    ----------
    satellite : GeneralSatellite
    omega : float or array_like, shape (n,)
        Frequency (rad/s), >= 0.

    Returns
    -------
    ndarray, shape (N, N) or (n, N, N), N = 6 + the booms' tip DOFs
        Symmetric; forces and moments in the satellite's unit system.
    """
    return _Assembly(satellite).matrix(omega)


def count_modes_below(satellite, omega):
    """Number of natural modes of `satellite` (its 6 rigid-body modes included) below `omega` (rad/s).

    The Wittrick-Williams count: exact, whatever the spacing of the roots.
    """
    omega = float(omega)
    if not (math.isfinite(omega) and omega > 0):
        raise ValueError(f"omega must be a finite frequency > 0 rad/s, got {omega!r}")
    return _Assembly(satellite).count(omega)


def _cantilever_frequency_scale(satellite):
    """The lowest clamped-free bending frequency 3.516 sqrt(EI/(rho L^4)) over all booms (rad/s).

    Only a starting point of the search: the count decides.
    """
    return min(3.516 * math.sqrt(min(b.bending_stiffness) / (b.mass_per_length * b.length**4))
               for b in satellite.booms)


def _member_wavenumbers(satellite, omega):
    """Sum over members of lambda L / pi at `omega` (array): about how many roots each has below it."""
    omega = np.asarray(omega, float)
    root = np.sqrt(omega)
    total = np.zeros_like(omega)
    for b in satellite.booms:
        for ei in b.bending_stiffness:
            # (L sqrt(omega)) (rho / EI)^(1/4) / pi, in that order
            total += (b.length * root) * ((b.mass_per_length / ei)**0.25 / math.pi)
        if b.torsional_stiffness is not None:
            total += (omega * b.length) * (math.sqrt(b.polar_inertia_per_length / b.torsional_stiffness) / math.pi)
    return total


def _upper_estimate(satellite, target):
    """A frequency below which the members alone hold at least `target` clamped-clamped roots.

    Each member has about lambda L / pi - 1/2 of them below omega, so where
    sum (lambda L / pi - 1) reaches `target` the Wittrick-Williams count,
    which is at least the members' count, reaches it too; the count checks.
    """
    members = sum(2 + (b.torsional_stiffness is not None) for b in satellite.booms)
    scale = _cantilever_frequency_scale(satellite)
    # a geometric grid of ratio 2^(1/8) (the estimate may end 9 % high), 8 decades per try
    for decades in range(8, 800, 8):
        candidates = scale * 2.0 ** np.arange(0.0, 3.33 * decades, 1.0 / 8)
        enough = np.flatnonzero(_member_wavenumbers(satellite, candidates) - members >= target)
        if enough.size:
            return float(candidates[enough[0]])
    raise ValueError("no upper bound on the frequencies found")


def _initial_cells(assembly, count):
    """Cells of a grid uniform in sqrt(omega) from below the first flexible root to above root `count`.

    Each member's roots are about evenly spaced in lambda ~ sqrt(omega).
    Returns lo, hi and the counts and member counts at both ends.
    """
    sat = assembly.satellite
    target = RIGID_BODY_MODE_COUNT + count
    low = 1e-3 * _cantilever_frequency_scale(sat)
    high = max(_upper_estimate(sat, target), 4 * low)
    points = 2 * count + 16
    raised = False
    for _ in range(60):
        grid = np.linspace(math.sqrt(low), math.sqrt(high), points + 1)**2
        grid[0], grid[-1] = low, high
        counts, members = assembly._counts(grid)
        if counts[0] > RIGID_BODY_MODE_COUNT:
            if raised:
                raise ValueError(f"the rigid-body modes of {sat.name!r} are not resolved below {low / 4:.3g} "
                                 f"rad/s, and a flexible mode lies below {low:.3g} rad/s: its booms' "
                                 f"stiffnesses and lengths are too far apart for the exact solver")
            low /= 8.0                        # a flexible root below the start: start lower
            if low < 1e-36 * _cantilever_frequency_scale(sat):
                raise ValueError("a flexible mode below 1e-36 times the lowest cantilever frequency: "
                                 "this satellite's parameters are beyond what the exact solver resolves")
            continue
        if counts[0] < RIGID_BODY_MODE_COUNT:
            # at so low a frequency -omega^2 M of the rigid motions drowns in the round-off of a much
            # stiffer boom's static stiffness: start higher
            raised = True
            low *= 4.0
            if low >= grid[1]:
                raise ValueError(f"fewer than 6 rigid-body modes resolved below {low:.3g} rad/s for "
                                 f"{sat.name!r}: the exact solver cannot resolve this satellite")
            continue
        if counts[-1] < target:
            high *= 2.0
            continue
        return grid[:-1], grid[1:], counts[:-1], counts[1:], members[:-1], members[1:]
    raise ValueError("could not bracket the requested modes")


def _newton_roots(assembly, lo, hi, index, window):
    """The root in each pole-free bracket holding one (possibly m-fold) root.

    Safeguarded Newton in omega^2 on the (s+1)-th eigenvalue mu of
    D K(omega) D, s = `index` the negative eigenvalues at lo (from the
    count) and D the equilibration at lo, held fixed (a
    congruence: mu >= 0 before the root, < 0 after, and zero only there).
    d mu / d omega^2 = -v^T D M D v with M = -dK/d omega^2 exact; a step
    leaving the bracket, or not shrinking fast enough, is replaced by
    bisection.  The eigenpair comes from bisection on the tridiagonal form
    (`_eigenpairs`: only the pairs s .. s + `window` - 1, the only
    eigenvalues that can cross zero in a cell holding `window` roots) or,
    once Newton's moves are small, from one step of inverse iteration
    (`_inverse_eigenpairs`), whose factorization then also decides the
    side of the root by its inertia, as the count does.

    Returns the roots and, per cell, those eigenpairs of D K D (values
    (n, w), vectors (n, size, w), w = the largest window, padded with inf
    and 0), D, the mass -dK/d omega^2 (its upper triangle, `_Assembly._upper`)
    at the last step (the shapes come from them) and the round-off bound
    of the root (`ROOT_ROUNDOFF_LIMIT`).
    """
    n = lo.size
    size = assembly.size
    width = int(window.max()) if n else 1
    last = dict(values=np.full((n, width), np.inf), vectors=np.zeros((n, size, width)),
                scale=np.empty((n, size)), mass=np.empty((n, assembly._upper.size)), roundoff=np.empty(n))
    if n == 0:
        return lo.copy(), last
    a, b = lo.copy(), hi.copy()
    x = 0.5 * (a + b)
    scale = assembly.equilibration(lo)
    last["scale"][:] = scale
    # mu at the bracket's ends (not yet known: the first step that lands below or above sets them)
    fa, fb = np.full(n, np.nan), np.full(n, np.nan)
    active = np.arange(n)
    # the last two moves of each iterate (the bracket's width before the first): each move must be
    # less than half the one before the last, as in Numerical Recipes' rtsafe
    moved, moved_before = b - a, b - a
    # |D K D| at each iterate's last step, for the round-off bound
    magnitude = np.empty((n, assembly._upper.size))
    eps = np.finfo(float).eps
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        for _ in range(200):
            i = active
            if i.size == 0:
                break
            xi, d, s_i = x[i], scale[i], index[i]
            entries, rates = assembly._entries_and_rates(xi)
            k = assembly._upper_stiffness_matrix(xi, entries)
            k *= d[:, :, None]
            k *= d[:, None, :]
            mass = assembly._upper_mass(rates)
            magnitude[i] = np.abs(k.reshape(i.size, -1)[:, assembly._upper])
            values, vectors = last["values"][i], last["vectors"][i]
            mu_before = values[:, 0]
            below = np.empty(i.size, bool)
            # close to the root (the last move tiny, one root in the cell): inverse iteration from the
            # last eigenvector, kept where mu at least halved and the factorization's inertia agrees
            # with its sign (or mu is round-off); bisection for the eigenpair elsewhere
            near = (moved[i] <= INVERSE_ITERATION_MOVE * xi) & (window[i] == 1) & np.isfinite(mu_before)
            if near.any():
                j = np.flatnonzero(near)
                mu, w, negative, regular = _inverse_eigenpairs(k[j], vectors[j, :, 0])
                side = negative - s_i[j]                 # 0 below the root, 1 above
                limit = np.abs(mu_before[j])
                agree = regular & (np.abs(mu) <= 0.5 * limit) & (
                    ((side == 0) & (mu >= 0.0)) | ((side == 1) & (mu < 0.0))
                    | (((side == 0) | (side == 1)) & (np.abs(mu) <= 1e-3 * limit)))
                j, mu, w, side = j[agree], mu[agree], w[agree], side[agree]
                values[j, 0], vectors[j, :, 0], below[j] = mu, w, side == 0
                near[:] = False
                near[j] = True
            far = np.flatnonzero(~near)
            if far.size:
                values[far], vectors[far] = _eigenpairs(k[far], s_i[far], window[i][far], width)
                below[far] = values[far, 0] >= 0.0
            last["values"][i], last["vectors"][i], last["mass"][i] = values, vectors, mass
            mu = values[:, 0]
            v = vectors[:, :, 0] * d
            slope = -assembly._quadratic(mass, v, v)
            ai, bi = np.where(below, xi, a[i]), np.where(below, b[i], xi)
            fai, fbi = np.where(below, mu, fa[i]), np.where(below, fb[i], mu)
            a[i], b[i], fa[i], fb[i] = ai, bi, fai, fbi
            square = xi * xi - mu / slope
            step = np.sqrt(np.where(square > 0, square, np.nan))
            # where Newton leaves the bracket, the secant of mu over omega^2 across it
            chord = ai**2 + fai * (bi**2 - ai**2) / (fai - fbi)
            secant = np.sqrt(np.where(chord > 0, chord, np.nan))
            inside = (step > ai) & (step < bi)                   # (False where NaN)
            chord_inside = (secant > ai) & (secant < bi)
            middle = 0.5 * (ai + bi)
            new = np.where(inside, step, np.where(chord_inside, secant, middle))
            # slow progress (a near-double root, a pole nearby): bisect this time.  (Not on the bracket:
            # Newton converging from one side leaves the far end where it is.)
            new = np.where(np.abs(new - xi) > 0.5 * moved_before[i], middle, new)
            moved_before[i] = moved[i]
            # converged: Newton's target is within a few ulps of this point or of an end of the bracket
            # (one end converges onto the root while Newton from the other end lands just past it)
            tolerance = NEWTON_TOLERANCE * xi
            end = np.where(np.abs(step - ai) <= np.abs(step - bi), ai, bi)
            at_end = np.abs(step - end) <= tolerance             # (False where NaN)
            converged = np.abs(step - xi) <= tolerance
            new = np.where(converged, np.clip(step, ai, bi), np.where(at_end, end, new))
            new = np.where(mu == 0.0, xi, new)
            moved[i] = np.abs(new - xi)
            x[i] = new
            settled = (mu == 0.0) | converged | at_end | (bi - ai <= 4e-16 * bi)
            active = i[~settled]
        if active.size:
            raise RuntimeError(f"the root search did not converge near {x[active][0]:.15g} rad/s")
        # the first-order bound on the relative change of omega^2 that a relative eps in each entry of
        # K makes: eps |w|^T |D K D| |w| / (omega^2 |d mu / d omega^2|), at the last step
        w = last["vectors"][:, :, 0]
        v = w * scale
        w = np.abs(w)
        last["roundoff"] = (eps * assembly._quadratic(magnitude, w, w)
                            / (x * x * np.abs(assembly._quadratic(last["mass"], v, v))))
    return x, last


class _Unresolved(RuntimeError):
    """A root where the Wittrick-Williams count does not rise (round-off): `omega` (rad/s)."""

    def __init__(self, omega):
        super().__init__(f"the count does not rise at the root found near {omega:.15g} rad/s")
        self.omega = omega


def _isolated_roots(assembly, count):
    """The lowest `count` flexible roots with their multiplicities.

    Cells of the initial grid are split into 8 (one batched count) wherever
    a member's clamped-clamped frequency (a pole of K) lies inside, and where
    a cell holds several roots, twice at most; then one batched
    `_newton_roots` finds the lowest root of every cell.  In a cell that
    still holds several roots, the counts just below and above that root
    give its multiplicity m (a jump of m within a relative
    `REPEATED_ROOT_WIDTH`: an m-fold frequency), and the rest of the cell
    goes round again; at a cell's only root the count must rise by one
    within `ROOT_CHECK_WIDTH` or the root's round-off bound (else
    `_Unresolved`).  The counts of both
    checks are one batched evaluation.
    """
    target = RIGID_BODY_MODE_COUNT + count
    lo, hi, clo, chi, mlo, mhi = _initial_cells(assembly, count)
    splits = np.zeros(lo.size, int)
    roots, multiplicities, below, decompositions = [], [], [], []
    pieces = 8
    for _ in range(400):
        wanted = (chi > clo) & (clo < target)
        lo, hi, clo, chi, mlo, mhi, splits = (c[wanted] for c in (lo, hi, clo, chi, mlo, mhi, splits))
        if lo.size == 0:
            break
        poles = mlo != mhi
        split = poles | ((chi - clo > 1) & (splits < 2))
        if np.any(split):
            p_lo, p_hi, p_clo, p_chi, p_mlo, p_mhi, p_s = (c[split] for c in (lo, hi, clo, chi, mlo, mhi, splits))
            if np.any(p_hi - p_lo <= POLE_WIDTH * p_hi):
                raise RuntimeError("a natural frequency coincides with a member's clamped-clamped frequency")
            edges = p_lo[:, None] + (p_hi - p_lo)[:, None] * np.linspace(0.0, 1.0, pieces + 1)
            inner_counts, inner_members = assembly._counts(edges[:, 1:-1].ravel())
            counts = np.concatenate([p_clo[:, None], inner_counts.reshape(-1, pieces - 1), p_chi[:, None]], axis=1)
            members = np.concatenate([p_mlo[:, None], inner_members.reshape(-1, pieces - 1), p_mhi[:, None]],
                                     axis=1)
            keep = ~split
            lo = np.concatenate([lo[keep], edges[:, :-1].ravel()])
            hi = np.concatenate([hi[keep], edges[:, 1:].ravel()])
            clo = np.concatenate([clo[keep], counts[:, :-1].ravel()])
            chi = np.concatenate([chi[keep], counts[:, 1:].ravel()])
            mlo = np.concatenate([mlo[keep], members[:, :-1].ravel()])
            mhi = np.concatenate([mhi[keep], members[:, 1:].ravel()])
            splits = np.concatenate([splits[keep], np.repeat(p_s + 1, pieces)])
            continue
        root, last = _newton_roots(assembly, lo, hi, clo - mlo, chi - clo)
        single = chi - clo == 1
        many = ~single
        r, m_lo, m_hi, m_clo, m_chi, m_m = (c[many] for c in (root, lo, hi, clo, chi, mlo))
        minus = np.maximum(r * (1 - REPEATED_ROOT_WIDTH), m_lo)
        plus = np.minimum(r * (1 + REPEATED_ROOT_WIDTH), m_hi)
        # the count just below and above each single root must rise there (the root search follows
        # an eigenvalue, the count its own factorization: where round-off makes them disagree, as
        # for booms far apart in stiffness, the root is not resolved); one count for both checks
        s_root, s_lo, s_hi, s_clo = (c[single] for c in (root, lo, hi, clo))
        # (within the root's own round-off bound where that is wider: the count and the eigenvalue
        # followed may then differ by as much)
        s_width = np.fmax(ROOT_CHECK_WIDTH, last["roundoff"][single])
        checks = [np.maximum(s_root * (1 - s_width), s_lo), np.minimum(s_root * (1 + s_width), s_hi)]
        around, _ = assembly._counts(np.concatenate(checks + [minus, plus]))
        ns = s_root.size
        unresolved = (around[:ns] > s_clo) | (around[ns:2 * ns] < s_clo + 1)
        if np.any(unresolved):
            raise _Unresolved(float(s_root[np.flatnonzero(unresolved)[0]]))
        roots.append(s_root)
        multiplicities.append(np.ones(ns, int))
        below.append(s_clo)
        decompositions.append({k: v[single] for k, v in last.items()})
        if not np.any(many):
            break
        c_minus, c_plus = around[2 * ns:2 * ns + r.size], around[2 * ns + r.size:]
        jump = c_plus - c_minus
        # the window around r holds `jump` roots (an m-fold frequency when jump > 1), all of them if
        # none lies below it in the cell: r is the lowest root
        found = (jump >= 1) & (c_minus == m_clo)
        roots.append(r[found])
        multiplicities.append(jump[found])
        below.append(c_minus[found])
        decompositions.append({k: v[many][found] for k, v in last.items()})
        # the rest of each cell: below the window (round-off may leave roots there), the window
        # itself unless its roots were taken, and above it
        window = ~found
        lo = np.concatenate([m_lo, minus[window], plus])
        hi = np.concatenate([minus, plus[window], m_hi])
        clo = np.concatenate([m_clo, c_minus[window], c_plus])
        chi = np.concatenate([c_minus, c_plus[window], m_chi])
        mlo = mhi = np.concatenate([m_m, m_m[window], m_m])
        splits = np.full(lo.size, 2)          # found roots are isolated; no more splitting on the count
    else:
        raise RuntimeError("could not isolate the natural frequencies")
    roots, multiplicities, below = (np.concatenate(v) for v in (roots, multiplicities, below))
    # the rounds kept eigenpair windows of different widths: pad to the widest (inf values, 0 vectors)
    width = max(d["values"].shape[1] for d in decompositions)
    pad = {"values": np.inf, "vectors": 0.0}
    last = {k: np.concatenate([np.pad(d[k], [(0, 0)] * (d[k].ndim - 1) + [(0, width - d["values"].shape[1])],
                                      constant_values=pad[k]) if k in pad else d[k] for d in decompositions])
            for k in decompositions[0]}
    order = np.argsort(below)
    return roots[order], multiplicities[order], {k: v[order] for k, v in last.items()}


def _mass_orthonormal(mass, vectors):
    """Vectors (m, size) of one eigenspace made orthonormal in `mass` (Cholesky of their Gram matrix)."""
    vectors = np.asarray(vectors)
    gram = vectors @ mass @ vectors.T
    lower = np.linalg.cholesky(0.5 * (gram + gram.T))
    return np.linalg.solve(lower, vectors)


def _rigid_body_vectors(assembly):
    """The six rigid-body modes as assembled vectors, mass-normalized, and their labels.

    Translations along the body axes, scaled 1/sqrt(total mass); rotations
    about the principal axes of the system's inertia through its centre of
    mass, scaled 1/sqrt(principal moment).  Every boom moves rigidly.
    """
    sat = assembly.satellite
    centre = np.asarray(sat.centre_of_mass, float)
    moments, axes = np.linalg.eigh(np.asarray(sat.inertia_about_centre_of_mass, float))
    body = np.zeros((6, 6))
    labels = []
    for j in range(3):
        body[j, j] = 1.0 / math.sqrt(sat.total_mass)
        labels.append(f"translation {'xyz'[j]}")
    for j in range(3):
        p = axes[:, j]
        if p[np.argmax(np.abs(p))] < 0:
            p = -p
        body[3 + j, :3] = -_cross(p, centre) / math.sqrt(moments[j])
        body[3 + j, 3:] = p / math.sqrt(moments[j])
        labels.append(f"rotation about principal axis {j + 1}")
    vectors = np.zeros((6, assembly.size))
    vectors[:, :6] = body
    for i, boom in enumerate(assembly.booms):
        tip = _rigid_tip_dofs(boom, assembly.transforms[i])
        start, nt = assembly.offsets[i], assembly.tip_sizes[i]
        vectors[:, start:start + nt] = body @ tip.T
    return vectors, tuple(labels)


def _rigid_tip_dofs(boom, transform):
    """Matrix (nt, 6): the tip DOFs of a boom moving rigidly with the body's 6-vector."""
    # the tip point moves as a root point r + L e; in local axes, rotation unchanged,
    # displacement (root displacement) + theta x (L e)
    local = np.zeros((6, 6))
    local[:3, :3] = np.eye(3)
    local[:3, 3:] = -_skew(np.array([boom.length, 0.0, 0.0]))
    local[3:, 3:] = np.eye(3)
    full = local @ transform                  # tip 6-vector (local axes) from q_b
    names = bs.tip_dof_names(boom)
    rows = {"u_1": 1, "u_2": 2, "theta_e": 3, "theta_1": 4, "theta_2": 5}
    return full[[rows[n] for n in names]]


def _unit_rigid_motions(centre):
    """Columns: the body 6-vectors of unit translations along x, y, z and unit rotations about x, y, z
    through `centre` (the system's centre of mass)."""
    rigid = np.zeros((6, 6))
    rigid[:3, :3] = np.eye(3)
    for j in range(3):
        axis = np.eye(3)[j]
        rigid[:3, 3 + j] = -_cross(axis, centre)
        rigid[3:, 3 + j] = axis
    return rigid


def _participation(assembly, body_vectors):
    """Participation of a flexible mode in the rigid translations and rotations about the centre of mass.

    A flexible mode of the free satellite carries no net momentum, so its
    participation in each rigid-body motion is shared between body and
    booms with opposite signs; the booms' and tips' share, -q_b^T M_body
    R_j, is the one that tends to the cantilever (hub-fixed) participation
    as the body grows heavy.  `body_vectors` (N, 6); returns (N, 6): 3 translations, 3 rotations.
    """
    rigid = _unit_rigid_motions(np.asarray(assembly.satellite.centre_of_mass, float))
    return -(np.asarray(body_vectors).reshape(-1, 6) @ assembly.body_mass_matrix @ rigid)


@dataclass(frozen=True)
class GeneralMode:
    """One natural mode of a general satellite, mass-normalized over the whole system.

    Attributes
    ----------
    n : int
        Mode number: 1 = lowest flexible mode; 0 for a rigid-body mode.
    omega_rad_s, frequency_hz, period_s : float
    body : ndarray, shape (6,)
        The body's translation (length unit) and rotation (rad) per unit
        modal coordinate, body axes, at the body's centre of mass.
    effective_mass : ndarray, shape (3,)
        Effective mass along x, y, z (mass unit); see `GeneralModes`.
    effective_inertia : ndarray, shape (3,)
        Effective inertia about x, y, z through the system's centre of mass.
    label : str
    """

    modes: "GeneralModes"
    index: int

    @property
    def n(self):
        return int(self.modes.n[self.index])

    @property
    def omega_rad_s(self):
        return float(self.modes.omega_rad_s[self.index])

    @property
    def frequency_hz(self):
        return float(self.modes.frequency_hz[self.index])

    @property
    def period_s(self):
        return float(self.modes.period_s[self.index])

    @property
    def body(self):
        return self.modes.body[self.index]

    @property
    def effective_mass(self):
        return self.modes.effective_mass[self.index]

    @property
    def effective_inertia(self):
        return self.modes.effective_inertia[self.index]

    @property
    def label(self):
        return self.modes.labels[self.index]

    def fields(self, boom, x):
        """`statespace.boom_stiffness.BoomFields` of boom `boom` (index or name) at stations x (length unit)."""
        return self.modes.boom_fields(self.index, boom, x)

    def __repr__(self):
        return f"<GeneralMode {self.n} ({self.label}): {self.frequency_hz:.6g} Hz>"


class GeneralModes:
    """Natural modes of a general satellite, with their shapes.

    Attributes
    ----------
    satellite : GeneralSatellite
    n : ndarray of int, shape (N,)
        1 = lowest flexible mode; 0 for the rigid-body modes.
    omega_rad_s, frequency_hz, period_s : ndarray, shape (N,)
        Natural frequency (rad/s and Hz) and period (s; inf for rigid modes).
    body : ndarray, shape (N, 6)
        The body's 6-vector (translation, rotation) of each mass-normalized mode.
    effective_mass : ndarray, shape (N, 3)
        For a flexible mode, the square of the booms' participation factor
        in a rigid translation along x, y, z: what the mode adds to the
        apparent mass the booms present to the body.  For the heavy-body
        limit it is the cantilever modal effective mass (61.3 % of a plain
        boom's mass in its first mode).  For a rigid mode, its
        participation over the whole satellite.
    effective_inertia : ndarray, shape (N, 3)
        The same for rigid rotations about x, y, z through the system's
        centre of mass (mass * length^2).
    labels : tuple of str
    rigid_body_modes : GeneralModes
        The six rigid-body modes (translations along x, y, z; rotations
        about the principal axes through the centre of mass).

    Indexing with an int gives a `GeneralMode`.
    """

    def __init__(self, assembly, n, omega, vectors, labels, participation, rigid=None):
        self._assembly = assembly
        self.satellite = assembly.satellite
        self.n = np.asarray(n, int)
        self.omega_rad_s = np.asarray(omega, float)
        self.frequency_hz = self.omega_rad_s / (2 * np.pi)
        with np.errstate(divide="ignore"):
            self.period_s = 2 * np.pi / self.omega_rad_s
        self._vectors = np.asarray(vectors, float).reshape(len(self.n), assembly.size)
        self.body = self._vectors[:, :6].copy()
        self.labels = tuple(labels)
        participation = np.asarray(participation, float).reshape(len(self.n), 6)
        self.effective_mass = participation[:, :3]**2
        self.effective_inertia = participation[:, 3:]**2
        self._rigid = rigid

    @property
    def rigid_body_modes(self):
        if self._rigid is None:
            return self
        return self._rigid

    def __len__(self):
        return self.n.size

    def __getitem__(self, index):
        if not isinstance(index, (int, np.integer)):
            raise TypeError("index a GeneralModes with an int")
        index = range(len(self))[index]
        return GeneralMode(self, index)

    def __iter__(self):
        return (self[i] for i in range(len(self)))

    def __repr__(self):
        return f"<GeneralModes of {self.satellite.name!r}: {len(self)} modes>"

    def boom_index(self, boom):
        """The index of boom `boom` (an index or a name)."""
        booms = self._assembly.booms
        if isinstance(boom, str):
            names = [b.name for b in booms]
            if boom not in names:
                raise ValueError(f"boom must be one of {names}, got {boom!r}")
            return names.index(boom)
        if isinstance(boom, bool) or not isinstance(boom, (int, np.integer)) or not 0 <= boom < len(booms):
            raise ValueError(f"boom must be a name or an index in [0, {len(booms) - 1}], got {boom!r}")
        return int(boom)

    def boom_fields(self, mode, boom, x):
        """Deflections, slopes, curvatures, moments and twist of mode `mode` along boom `boom`.

        Parameters
        ----------
        mode : int
            Index into this set.
        boom : int or str
        x : array_like, shape (n,)
            Stations from the root (length unit), 0 <= x <= the boom's length.

        Returns
        -------
        statespace.boom_stiffness.BoomFields
        """
        k = self.boom_index(boom)
        b = self._assembly.booms[k]
        try:
            x = np.atleast_1d(np.asarray(x, float))
        except (TypeError, ValueError):
            raise ValueError(f"stations x must be real numbers on boom {b.name!r}: in [0, {b.length!r}], "
                             f"got {x!r}"[:300]) from None
        slack = 1e-12 * b.length
        if not np.all(np.isfinite(x)) or np.any(x < -slack) or np.any(x > b.length + slack):
            raise ValueError(f"stations x must lie on boom {b.name!r}: in [0, {b.length!r}]")
        x = np.clip(x, 0.0, b.length)
        nodal = self._assembly.nodal_of_boom(self._vectors[mode], k)
        return bs.boom_fields(float(self.omega_rad_s[mode]), b, nodal, x)

    def generalized_mass(self):
        """Mass inner products of the modes over the whole satellite, shape (N, N), by quadrature."""
        n = len(self)
        gram = np.empty((n, n))
        for i in range(n):
            for j in range(i, n):
                gram[i, j] = gram[j, i] = self._assembly.mass_product(
                    self.omega_rad_s[i], self._vectors[i], self.omega_rad_s[j], self._vectors[j])
        return gram


def _mode_shapes(assembly, roots, multiplicity, last, count):
    """The first `count` frequencies (each root once per multiplicity) and mass-normalized shapes (count, size).

    The null space of each root: the m eigenvectors of D K D nearest zero at
    the last Newton step, times D; mass-normalized with the exact mass
    -dK/d omega^2 there (mass-orthonormalized inside an m-fold eigenspace).
    Sign: the largest component of D_c^-1 q positive, D_c the equilibration
    at the lowest cantilever frequency (a fixed, frequency-independent
    weighting of the DOFs); of components tied with it within `SIGN_TIE`
    (the equal amplitudes of symmetric booms), the first.
    """
    values, eigenvectors, scale, mass = (last[k] for k in ("values", "vectors", "scale", "mass"))
    nearest = np.argsort(np.abs(values), axis=1)
    rows = np.arange(roots.size)
    shapes = eigenvectors[rows, :, nearest[:, 0]] * scale
    generalized = assembly._quadratic(mass, shapes, shapes)
    if not np.all(generalized > 0):            # (the exact mass is positive definite: round-off)
        raise np.linalg.LinAlgError("a shape's generalized mass is not positive")
    shapes /= np.sqrt(generalized)[:, None]
    if np.any(multiplicity > 1):
        mass = assembly._symmetric(mass)
        blocks = [shapes[j:j + 1] if m == 1 else
                  _mass_orthonormal(mass[j], (eigenvectors[j][:, nearest[j, :m]] * scale[j][:, None]).T)
                  for j, m in enumerate(multiplicity)]
        shapes = np.concatenate(blocks)
    omegas = np.repeat(roots, multiplicity)[:count]
    shapes = shapes[:count]
    scaled = shapes / assembly.equilibration(_cantilever_frequency_scale(assembly.satellite))[0]
    size = np.abs(scaled)
    # the largest component; of components equal to it within SIGN_TIE (a symmetric satellite's, whose
    # order round-off would decide), the first
    largest = np.argmax(size >= (1.0 - SIGN_TIE) * size.max(axis=1, keepdims=True), axis=1)
    shapes = np.where((scaled[np.arange(len(shapes)), largest] >= 0)[:, None], shapes, -shapes)
    return omegas, shapes


def general_natural_modes(satellite, count):
    """The first `count` flexible modes of a general satellite, in increasing frequency.

    Parameters
    ----------
    satellite : GeneralSatellite
    count : int
        Number of flexible modes, 1 .. `statespace.limits.MAX_MODE_SET`.

    Returns
    -------
    GeneralModes
        Modes n = 1..count, mass-normalized; a repeated frequency appears
        once per multiplicity, with mass-orthonormal shapes spanning its
        eigenspace.  `.rigid_body_modes` holds the six rigid-body modes.
    """
    count = count_at_least("count", count, 1, "flexible modes", MAX_MODE_SET)
    for boom in satellite.booms:
        fraction = (boom.mass_per_length * boom.length + boom.tip_mass) / satellite.total_mass
        if fraction < LIGHTEST_BOOM_FRACTION:
            raise ValueError(f"boom {boom.name!r} with its tip is {fraction:.3g} of the satellite's mass, below "
                             f"{LIGHTEST_BOOM_FRACTION:g}: beyond what the exact solver resolves (the body's terms "
                             f"swamp the boom's); model it as a cantilever on a fixed base instead")
    assembly = _Assembly(satellite)
    most = MAX_GENERAL_MODE_WORK // assembly.size**2
    if count > most:
        raise ValueError(f"count must be an integer in [1, {most}] for {satellite.name!r}: its {len(assembly.booms)} "
                         f"booms make an assembled matrix of order {assembly.size}, and count x order^2 is "
                         f"bounded by {MAX_GENERAL_MODE_WORK:.3g} (statespace.limits.MAX_GENERAL_MODE_WORK, "
                         f"about 1 GB of memory); got {count}")
    try:
        roots, multiplicity, last = _isolated_roots(assembly, count)
    except _Unresolved as error:
        raise ValueError(f"the Wittrick-Williams count of {satellite.name!r} does not rise at {error.omega:.6g} "
                         f"rad/s, where the root search converged (round-off: its booms' stiffnesses or "
                         f"lengths are too far apart): beyond what the exact solver resolves") from None
    except RuntimeError as error:
        raise ValueError(f"the exact solver broke down for {satellite.name!r} ({error}): its parameters are "
                         f"beyond what it resolves") from None
    if np.any(np.diff(roots) < 0):
        # the count flickered near a root: round-off, as when one boom is far stiffer than another
        raise ValueError(f"the Wittrick-Williams count of {satellite.name!r} is not monotone near "
                         f"{roots[np.flatnonzero(np.diff(roots) < 0)[0]]:.6g} rad/s (round-off: its booms' "
                         f"stiffnesses or lengths are too far apart): beyond what the exact solver resolves")
    if np.any(~(last["roundoff"] <= ROOT_ROUNDOFF_LIMIT)):
        # round-off in K moves the root by more than the solver resolves (a boom far stiffer than
        # another: a 1 mm stub beside a 10 m boom came out 1.5e-6 off)
        worst = int(np.argmax(np.where(np.isfinite(last["roundoff"]), last["roundoff"], np.inf)))
        raise ValueError(f"the root of {satellite.name!r} at {roots[worst]:.6g} rad/s is sensitive to round-off "
                         f"(bound {last['roundoff'][worst]:.2g} on its relative change of omega^2, above "
                         f"{ROOT_ROUNDOFF_LIMIT:g}: its booms' stiffnesses or lengths are too far apart): "
                         f"beyond what the exact solver resolves")
    if multiplicity.sum() < count:
        raise ValueError(f"the exact solver found {multiplicity.sum()} of the {count} modes of "
                         f"{satellite.name!r}: its parameters are beyond what it resolves")
    try:
        omegas, vectors = _mode_shapes(assembly, roots, multiplicity, last, count)
    except np.linalg.LinAlgError:
        # a shape's mass, or the Gram matrix of a repeated frequency's shapes, is not positive: a light
        # boom on a very heavy body (1 kg on 1e8 kg) loses the shapes of its repeated roots to round-off
        raise ValueError(f"the mode shapes of {satellite.name!r} are lost to round-off (a generalized mass that is "
                         f"not positive; a boom far lighter than the body does this): beyond what the exact "
                         f"solver resolves") from None
    rigid_vectors, rigid_labels = _rigid_body_vectors(assembly)
    # a rigid mode's participation is over the whole satellite, which moves rigidly
    whole = (rigid_vectors[:, :6] @ np.asarray(satellite.rigid_mass_matrix, float)
             @ _unit_rigid_motions(np.asarray(satellite.centre_of_mass, float)))
    rigid = GeneralModes(assembly, np.zeros(6, int), np.zeros(6), rigid_vectors, rigid_labels, whole)
    labels = tuple(f"flexible {i + 1}" for i in range(len(omegas)))
    participation = _participation(assembly, vectors[:, :6])
    return GeneralModes(assembly, np.arange(1, len(omegas) + 1), omegas, vectors, labels,
                        participation, rigid=rigid)
