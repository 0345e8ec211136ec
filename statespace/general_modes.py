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
number of negative eigenvalues of K(w).  Each root is isolated by bisection
on J, never on sign changes; a bracket with a jump of m > 1 that survives
bisection to a relative width of 1e-12 is an m-fold (repeated) frequency.
Inside an isolating bracket free of member poles the (s+1)-th eigenvalue of
K(w) (s = negative eigenvalues at the lower end) changes sign exactly at the
root, once, for simple and repeated roots alike: Brent's method on it gives
the root to round-off.  The shapes are the null space of K at the root,
mass-orthonormalized inside each eigenspace.
"""

__all__ = ["GeneralModes", "GeneralMode", "general_natural_modes", "count_modes_below",
           "nodal_dynamic_stiffness", "root_transform"]

import math
from dataclasses import dataclass

import numpy as np

from . import boom_stiffness as bs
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


def _skew(vector):
    x, y, z = vector
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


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
        self.tip_sizes = [len(bs.tip_dof_names(b)) for b in self.booms]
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
        """
        n_bending = sum(len(p.bending_lengths) for p in self.parts)
        n_torsion = sum(p.torsion is not None for p in self.parts)
        entries = 6 * n_bending + 2 * n_torsion
        stiffness = np.zeros((entries, self.size, self.size))
        rates = np.zeros((entries, self.size, self.size))
        constant = np.zeros((self.size, self.size))
        constant[:6, :6] = self.body_mass_matrix
        lengths, scales, twists = [], [], []
        b = t = 0
        for part, gather in zip(self.parts, self.gathers):
            local_k, local_m, mass = part.entry_basis()
            nb = len(part.bending_lengths)
            index = list(range(6 * b, 6 * (b + nb)))
            if part.torsion is not None:
                index += [6 * n_bending + 2 * t, 6 * n_bending + 2 * t + 1]
                twists.append(part.torsion)
                t += 1
            b += nb
            lengths += list(part.bending_lengths)
            scales += list(part.bending_scales)
            stiffness[index] += gather.T @ local_k @ gather
            rates[index] += gather.T @ local_m @ gather
            constant += gather.T @ mass @ gather
        self._bending = (np.array(lengths), np.array(scales))
        self._twists = np.array(twists).reshape(-1, 2)
        self._stiffness_basis = stiffness.reshape(entries, -1)
        self._rate_basis = rates.reshape(entries, -1)
        self._constant_mass = constant

    def _entries(self, omega, rates=False):
        lengths, scales = self._bending
        beta = lengths * (np.sqrt(omega)[:, None] * scales)
        theta = omega[:, None] * (self._twists[:, 0] * self._twists[:, 1])
        if rates:
            parts = [bs.bending_entry_rates(beta), bs.torsion_entry_rates(theta)]
        else:
            parts = [bs.bending_entries(beta), bs.torsion_entries(theta)]
        return np.concatenate([p.reshape(omega.size, -1) for p in parts], axis=1)

    def matrix(self, omega):
        """The assembled nodal dynamic stiffness, shape (size, size), or (n, size, size) for n frequencies."""
        omega = np.asarray(omega, float)
        flat = np.atleast_1d(omega)
        k = (self._entries(flat) @ self._stiffness_basis).reshape(flat.size, self.size, self.size)
        k -= (flat * flat)[:, None, None] * self._constant_mass
        k = 0.5 * (k + np.swapaxes(k, -1, -2))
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
        m = (self._entries(flat, rates=True) @ self._rate_basis).reshape(flat.size, self.size, self.size)
        m += self._constant_mass
        m = 0.5 * (m + np.swapaxes(m, -1, -2))
        return m if omega.ndim else m[0]

    def member_count(self, omega):
        """Clamped-clamped frequencies of every member below `omega` (the J0 of Wittrick-Williams)."""
        omega = np.asarray(omega, float)
        total = sum(np.asarray(bs.member_clamped_count(np.atleast_1d(omega), part), int)
                    for part in self.parts)
        return total if omega.ndim else int(total[0])

    def equilibrated(self, omega):
        """D K D with D = diag(1/sqrt|K_ii|): the same inertia (Sylvester), tamer magnitudes."""
        k = self.matrix(omega)
        diagonal = np.abs(np.diagonal(k, axis1=-2, axis2=-1))
        floor = 1e-300 + 1e-12 * diagonal.max(axis=-1, keepdims=True)
        scale = 1.0 / np.sqrt(np.maximum(diagonal, floor))
        return k * scale[..., :, None] * scale[..., None, :], scale

    def count(self, omega):
        """Modes (rigid ones included) with natural frequency strictly below `omega` (scalar or array)."""
        kd, _ = self.equilibrated(omega)
        negative = np.count_nonzero(np.linalg.eigvalsh(kd) < 0.0, axis=-1)
        total = self.member_count(omega) + negative
        return total if np.ndim(omega) else int(total)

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
    total = np.zeros_like(omega)
    for b in satellite.booms:
        for ei in b.bending_stiffness:
            total += b.length * np.sqrt(omega) * (b.mass_per_length / ei)**0.25 / math.pi
        if b.torsional_stiffness is not None:
            total += omega * b.length * math.sqrt(b.polar_inertia_per_length / b.torsional_stiffness) / math.pi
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
        counts, members = assembly.count(grid), assembly.member_count(grid)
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


def _newton_roots(assembly, lo, hi):
    """The root in each pole-free bracket holding one (possibly m-fold) root.

    Safeguarded Newton in omega^2 on the (s+1)-th eigenvalue mu of
    D K(omega) D, s the negative eigenvalues at lo and D the equilibration
    at lo, held fixed (a congruence: mu >= 0 before the root, < 0 after, and
    zero only there).  d mu / d omega^2 = -v^T D M D v with M = -dK/d
    omega^2 exact; a step leaving the bracket is replaced by bisection.

    Returns the roots and, per cell, the eigen-decomposition of D K D, D and
    the mass -dK/d omega^2 at the last step (the shapes come from them).
    """
    n = lo.size
    size = assembly.size
    last = dict(values=np.empty((n, size)), vectors=np.empty((n, size, size)),
                scale=np.empty((n, size)), mass=np.empty((n, size, size)))
    if n == 0:
        return lo.copy(), last
    rows = np.arange(n)
    kd, scale = assembly.equilibrated(lo)
    start = np.linalg.eigvalsh(kd)
    index = np.count_nonzero(start < 0.0, axis=-1)
    a, b = lo.copy(), hi.copy()
    fa, fb = start[rows, index], np.full(n, np.nan)     # mu at the bracket's ends (fb: not yet known)
    x = 0.5 * (a + b)
    active = np.ones(n, bool)
    width = b - a                             # the bracket two steps ago: Newton must halve it
    for step_number in range(200):
        i = np.flatnonzero(active)
        if i.size == 0:
            break
        xi, d = x[i], scale[i]
        values, vectors = np.linalg.eigh(assembly.matrix(xi) * d[:, :, None] * d[:, None, :])
        mass = assembly.mass_matrix(xi)
        # kept: at the last step, within an ulp or two of the root, they give the shapes and their mass
        last["values"][i], last["vectors"][i], last["scale"][i], last["mass"][i] = values, vectors, d, mass
        mu = values[rows[:i.size], index[i]]
        v = vectors[rows[:i.size], :, index[i]] * d
        slope = -np.einsum("ni,nij,nj->n", v, mass, v)
        below = mu >= 0.0
        a[i] = np.where(below, xi, a[i])
        b[i] = np.where(below, b[i], xi)
        fa[i] = np.where(below, mu, fa[i])
        fb[i] = np.where(below, fb[i], mu)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            square = xi * xi - mu / slope
            step = np.sqrt(np.where(square > 0, square, np.nan))
            # where Newton leaves the bracket, the secant of mu over omega^2 across it
            chord = a[i]**2 + fa[i] * (b[i]**2 - a[i]**2) / (fa[i] - fb[i])
            secant = np.sqrt(np.where(chord > 0, chord, np.nan))
        inside = np.isfinite(step) & (step > a[i]) & (step < b[i])
        chord_inside = np.isfinite(secant) & (secant > a[i]) & (secant < b[i])
        new = np.where(inside, step, np.where(chord_inside, secant, 0.5 * (a[i] + b[i])))
        if step_number % 2:
            # slow progress (a near-double root, a pole nearby): bisect this time
            slow = (b[i] - a[i]) > 0.5 * width[i]
            new = np.where(slow, 0.5 * (a[i] + b[i]), new)
            width[i] = b[i] - a[i]
        # converged: Newton's target is within a few ulps of this point or of an end of the bracket
        # (one end converges onto the root while Newton from the other end lands just past it)
        tolerance = 1e-15 * xi
        with np.errstate(invalid="ignore"):
            end = np.where(np.abs(step - a[i]) <= np.abs(step - b[i]), a[i], b[i])
            at_end = np.isfinite(step) & (np.abs(step - end) <= tolerance)
            converged = np.isfinite(step) & (np.abs(step - xi) <= tolerance)
        new = np.where(converged, np.clip(step, a[i], b[i]), np.where(at_end, end, new))
        settled = (mu == 0.0) | converged | at_end | (b[i] - a[i] <= 4e-16 * b[i])
        x[i] = np.where(mu == 0.0, xi, new)
        active[i[settled]] = False
    if np.any(active):
        raise RuntimeError(f"the root search did not converge near {x[active][0]:.15g} rad/s")
    return x, last


def _isolated_roots(assembly, count):
    """The lowest `count` flexible roots with their multiplicities.

    Cells of the initial grid are split into 8 (one batched count) wherever
    a member's clamped-clamped frequency (a pole of K) lies inside, and where
    a cell holds several roots, twice at most; then one batched
    `_newton_roots` finds the lowest root of every cell.  In a cell that
    still holds several roots, the counts just below and above that root
    give its multiplicity m (a jump of m within a relative 1e-12: an m-fold
    frequency), and the rest of the cell goes round again.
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
            inner = edges[:, 1:-1].ravel()
            counts = np.concatenate([p_clo[:, None], assembly.count(inner).reshape(-1, pieces - 1),
                                     p_chi[:, None]], axis=1)
            members = np.concatenate([p_mlo[:, None], assembly.member_count(inner).reshape(-1, pieces - 1),
                                      p_mhi[:, None]], axis=1)
            keep = ~split
            lo = np.concatenate([lo[keep], edges[:, :-1].ravel()])
            hi = np.concatenate([hi[keep], edges[:, 1:].ravel()])
            clo = np.concatenate([clo[keep], counts[:, :-1].ravel()])
            chi = np.concatenate([chi[keep], counts[:, 1:].ravel()])
            mlo = np.concatenate([mlo[keep], members[:, :-1].ravel()])
            mhi = np.concatenate([mhi[keep], members[:, 1:].ravel()])
            splits = np.concatenate([splits[keep], np.repeat(p_s + 1, pieces)])
            continue
        root, last = _newton_roots(assembly, lo, hi)
        single = chi - clo == 1
        roots.append(root[single])
        multiplicities.append(np.ones(np.count_nonzero(single), int))
        below.append(clo[single])
        decompositions.append({k: v[single] for k, v in last.items()})
        many = ~single
        if not np.any(many):
            break
        r, m_lo, m_hi, m_clo, m_chi, m_m = (c[many] for c in (root, lo, hi, clo, chi, mlo))
        minus = np.maximum(r * (1 - REPEATED_ROOT_WIDTH), m_lo)
        plus = np.minimum(r * (1 + REPEATED_ROOT_WIDTH), m_hi)
        around = assembly.count(np.concatenate([minus, plus]))
        c_minus, c_plus = around[:r.size], around[r.size:]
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
    last = {k: np.concatenate([d[k] for d in decompositions]) for k in decompositions[0]}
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
        body[3 + j, :3] = -np.cross(p, centre) / math.sqrt(moments[j])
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
        rigid[:3, 3 + j] = -np.cross(axis, centre)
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
    except RuntimeError as error:
        raise ValueError(f"the exact solver broke down for {satellite.name!r} ({error}): its parameters are "
                         f"beyond what it resolves") from None
    if np.any(np.diff(roots) < 0):
        # the count flickered near a root: round-off, as when one boom is far stiffer than another
        raise ValueError(f"the Wittrick-Williams count of {satellite.name!r} is not monotone near "
                         f"{roots[np.flatnonzero(np.diff(roots) < 0)[0]]:.6g} rad/s (round-off: its booms' "
                         f"stiffnesses or lengths are too far apart): beyond what the exact solver resolves")
    if multiplicity.sum() < count:
        raise ValueError(f"the exact solver found {multiplicity.sum()} of the {count} modes of "
                         f"{satellite.name!r}: its parameters are beyond what it resolves")
    _, sign_scale = assembly.equilibrated(_cantilever_frequency_scale(satellite))
    omegas, vectors = [], []
    for j, (omega, m) in enumerate(zip(roots, multiplicity)):
        # the null space: the m eigenvectors of D K D nearest zero at the last Newton step
        nearest = np.argsort(np.abs(last["values"][j]))[:m]
        shapes = (last["vectors"][j][:, nearest] * last["scale"][j][:, None]).T
        if m == 1:
            shapes = shapes / math.sqrt(shapes[0] @ last["mass"][j] @ shapes[0])
        else:
            shapes = _mass_orthonormal(last["mass"][j], shapes)
        for shape in shapes:
            omegas.append(float(omega))
            scaled = shape / sign_scale
            vectors.append(shape if scaled[np.argmax(np.abs(scaled))] >= 0 else -shape)
    omegas, vectors = omegas[:count], vectors[:count]
    rigid_vectors, rigid_labels = _rigid_body_vectors(assembly)
    # a rigid mode's participation is over the whole satellite, which moves rigidly
    whole = (rigid_vectors[:, :6] @ np.asarray(satellite.rigid_mass_matrix, float)
             @ _unit_rigid_motions(np.asarray(satellite.centre_of_mass, float)))
    rigid = GeneralModes(assembly, np.zeros(6, int), np.zeros(6), rigid_vectors, rigid_labels, whole)
    labels = tuple(f"flexible {i + 1}" for i in range(len(omegas)))
    participation = _participation(assembly, np.asarray(vectors).reshape(len(omegas), -1)[:, :6])
    return GeneralModes(assembly, np.arange(1, len(omegas) + 1), omegas, vectors, labels,
                        participation, rigid=rigid)
