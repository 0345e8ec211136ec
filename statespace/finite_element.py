"""A finite-element model of the whole double-beam satellite: a second opinion.

This module is independent of the exact solver (`statespace.modes`): it does
not use the frequency equations, the per-family root conditions, or the
closed-form mode shapes.  It models the complete free-free system at once;
the families come out of the solution, they are not put in.

The model
---------
- The rigid hub has two degrees of freedom at its centre of mass: the
  transverse translation ``v`` (length) and the rotation ``theta`` (rad).
  The body's mass and rotational inertia are lumped there.
- Each boom is ``n = elements_per_boom`` equal Euler-Bernoulli beam
  elements, Hermite cubic interpolation, consistent mass.  A boom is
  described in its own coordinate ``z`` (0 at the root, L0 at the tip), with
  the nodal unknowns ``(y, dy/dz)``.  Both booms use the global transverse
  direction for ``y``.
- The boom roots are tied kinematically to the hub (the tied unknowns are
  eliminated, no penalty).  Boom 1 runs along ``u = R + z``, boom 2 along
  ``u = -(R + z)``, so a rigid hub motion ``w(u) = v + theta u`` gives

      boom 1 root:  y1 = v + R theta,   dy1/dz = +theta
      boom 2 root:  y2 = v - R theta,   dy2/dz = -theta

- Each tip mass sits on its boom's tip displacement.

The free unknowns, in order, are ``[v, theta, boom 1 nodes 1..n, boom 2
nodes 1..n]`` with ``(y, dy/dz)`` at each node: ``2 + 4 n`` in all.  The
stiffness matrix is singular (translation and rotation), so the lowest modes
come from a shift-invert Lanczos solve with a negative shift.  Each
eigenvalue is then refined by its Rayleigh quotient, with the strain energy
summed element by element as EI times the integral of the squared curvature
(a sum of positive terms): the assembled quadratic form ``x^T K x`` loses
about ``eps (L0/h)^4`` of relative precision to cancellation for the nearly
rigid lowest mode (docs/model.md).

The flexible eigenvectors are made exactly M-orthogonal to the two rigid
motions (known exactly: every mesh represents them without error) before
the Rayleigh quotient is taken; the factorization of the nearly singular
shifted matrix leaves a small rigid part in them that would bias it low.

Symmetric and antisymmetric frequencies pair up very closely high in the
spectrum or with a heavy hub (ATS-D: within 1e-5 relative from mode 40 on;
a hub of 1000 boom masses with R = 0: 1e-4 from mode 3, 2e-6 by mode 22),
and the solver may then return mixtures of the two modes of a pair (the mix
grows with the mesh).  The model itself is exactly mirror symmetric, so the
computed flexible subspace is split into its mirror-symmetric and
mirror-antisymmetric parts and a small Rayleigh-Ritz problem is solved in
each (no boundary condition of either family is imposed: the mirror image
of a vector is just the vector with the booms swapped and the hub rotation
reversed).  Each flexible mode is then labelled ``"symmetric"`` (boom 2
deflects like boom 1, the hub translates without rotating) or
``"antisymmetric"`` (boom 2 deflects opposite to boom 1, the hub rotates
about its fixed centre of mass) by comparing the nodal norms of ``y1 - y2``
and ``y1 + y2``.

Units are those of the `Satellite` (slug, ft, lb, s or kg, m, N, s).  The
discretization error of the frequencies falls as ``h^4`` (h = L0 / n) and
they converge from above; about ``n >= 5 (lambda L0)`` elements per boom
give 1e-6 relative accuracy on a mode of root ``lambda L0``.

Examples
--------
>>> from statespace import Satellite
>>> from statespace.finite_element import finite_element_modes
>>> fe = finite_element_modes(Satellite.ats_d(), 4, elements_per_boom=100)
>>> [str(f) for f in fe.family]
['symmetric', 'antisymmetric', 'symmetric', 'antisymmetric']
"""

__all__ = [
    "FiniteElementModes",
    "FiniteElementSystem",
    "beam_element_matrices",
    "assemble_system",
    "bending_strain_energy",
    "solve_modes",
    "finite_element_modes",
]

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse
import scipy.sparse.linalg

from .limits import MAX_ELEMENTS_PER_BOOM
from .modes import check_satellite
from .validation import count_at_least

SYMMETRIC, ANTISYMMETRIC = "symmetric", "antisymmetric"
FAMILIES = (SYMMETRIC, ANTISYMMETRIC)

# Below this many unknowns a dense generalized eigen-solver is used instead
# of the sparse shift-invert Lanczos one (ARPACK needs more unknowns than
# requested modes, and a dense solve of a small system is cheaper anyway).
_DENSE_LIMIT = 120


# -- one element ---------------------------------------------------------------
def hermite_shape_functions(xi, length):
    """Hermite cubics N(xi) on one element and their first and second derivatives in z = xi length.

    Returns three arrays of shape (len(xi), 4) for the element unknowns
    (y_a, dy/dz_a, y_b, dy/dz_b) at the element's ends a (xi = 0), b (xi = 1).
    """
    xi = np.asarray(xi, float)
    h = length
    n = np.stack([1 - 3 * xi**2 + 2 * xi**3,
                  h * (xi - 2 * xi**2 + xi**3),
                  3 * xi**2 - 2 * xi**3,
                  h * (-xi**2 + xi**3)], axis=-1)
    n_z = np.stack([(-6 * xi + 6 * xi**2) / h,
                    1 - 4 * xi + 3 * xi**2,
                    (6 * xi - 6 * xi**2) / h,
                    -2 * xi + 3 * xi**2], axis=-1)
    n_zz = np.stack([(-6 + 12 * xi) / h**2,
                     (-4 + 6 * xi) / h,
                     (6 - 12 * xi) / h**2,
                     (-2 + 6 * xi) / h], axis=-1)
    return n, n_z, n_zz


def _hermite_shape_functions(xi, length):
    """N(xi) and its second z-derivative (`hermite_shape_functions` without the first)."""
    n, _, n_zz = hermite_shape_functions(xi, length)
    return n, n_zz


def beam_element_matrices(length, ei, rho):
    """Stiffness and consistent mass matrices of one Euler-Bernoulli element.

    Built from the Hermite cubic shape functions by 4-point Gauss-Legendre
    quadrature (exact for these polynomial integrands):
    ``K = EI * integral N''^T N'' dz`` and ``M = rho * integral N^T N dz``.
    The result is the textbook pair

        K = EI/h^3 [[ 12,   6h,  -12,   6h ],      M = rho h/420 [[156,  22h,  54, -13h ],
                    [ 6h, 4h^2,  -6h, 2h^2 ],                     [22h, 4h^2, 13h, -3h^2],
                    [-12,  -6h,   12,  -6h ],                     [ 54,  13h, 156, -22h ],
                    [ 6h, 2h^2,  -6h, 4h^2 ]]                     [-13h,-3h^2,-22h, 4h^2]]

    Parameters
    ----------
    length : float
        Element length h (length unit), > 0.
    ei : float
        Bending stiffness EI (force * length^2).
    rho : float
        Mass per length (mass / length).

    Returns
    -------
    stiffness : ndarray, shape (4, 4)
        Force / length units on the unknowns (y_a, dy/dz_a, y_b, dy/dz_b).
    mass : ndarray, shape (4, 4)
        Mass units on the same unknowns.
    """
    points, weights = np.polynomial.legendre.leggauss(4)
    xi = 0.5 * (points + 1.0)
    w = 0.5 * weights * length                      # dz = length d xi
    n, n_zz = _hermite_shape_functions(xi, length)
    stiffness = ei * np.einsum("q,qi,qj->ij", w, n_zz, n_zz)
    mass = rho * np.einsum("q,qi,qj->ij", w, n, n)
    return stiffness, mass


# -- the assembled system --------------------------------------------------------
@dataclass(frozen=True, eq=False)
class FiniteElementSystem:
    """The assembled finite-element model of one satellite.

    Attributes
    ----------
    satellite : Satellite
    elements_per_boom : int
        n, the number of equal elements on each boom.
    element_length : float
        h = L0 / n (length unit).
    stiffness : scipy.sparse.csc_matrix, shape (2 + 4n, 2 + 4n)
        K on the free unknowns ``[v, theta, boom 1 nodes 1..n, boom 2 nodes
        1..n]``, ``(y, dy/dz)`` per node.  Singular: two rigid-body modes.
    mass : scipy.sparse.csc_matrix, shape (2 + 4n, 2 + 4n)
        M on the same unknowns: both booms (consistent), the body's mass on
        ``v`` and inertia on ``theta``, the tip masses on the tip ``y``.
    tie : scipy.sparse.csr_matrix, shape (4(n + 1), 2 + 4n)
        Maps the free unknowns to every node of both booms including the
        roots: row ``2 (n + 1) b + 2 i + d`` is unknown ``d`` (0: y, 1:
        dy/dz) of node ``i`` (0 = root .. n = tip) of boom ``b + 1``.
    """

    satellite: object
    elements_per_boom: int
    element_length: float
    stiffness: object
    mass: object
    tie: object

    @property
    def size(self):
        """Number of free unknowns, 2 + 4n."""
        return self.stiffness.shape[0]

    def boom_index(self, boom, node, derivative=0):
        """Index in the free unknowns of ``y`` (0) or ``dy/dz`` (1) at a node.

        ``node`` counts from 1 (first node past the root) to n (the tip);
        the root nodes (0) are not free unknowns.
        """
        n = self.elements_per_boom
        return 2 + 2 * n * (boom - 1) + 2 * (node - 1) + derivative

    def nodal_values(self, vectors):
        """Every nodal unknown of both booms, root included.

        Parameters
        ----------
        vectors : ndarray, shape (2 + 4n,) or (2 + 4n, k)

        Returns
        -------
        ndarray, shape (2, n + 1, 2) or (2, n + 1, 2, k)
            ``[boom - 1, node, (y, dy/dz)]``.
        """
        full = self.tie @ vectors
        return full.reshape((2, self.elements_per_boom + 1, 2) + full.shape[1:])

    def rigid_body_vectors(self):
        """The two rigid-body motions, exactly, as free-unknown vectors.

        Returns
        -------
        ndarray, shape (2 + 4n, 2)
            Column 0: unit translation (v = 1, every y = 1, every slope 0).
            Column 1: unit rotation about the centre of mass (theta = 1,
            y = +-(R + z), slope +-1 on boom 1 / boom 2).  Not normalized.
        """
        n = self.elements_per_boom
        z = self.element_length * np.arange(1, n + 1)
        arm = self.satellite.body_radius + z
        vectors = np.zeros((self.size, 2))
        vectors[0, 0] = 1.0
        vectors[1, 1] = 1.0
        for boom, sign in ((1, 1.0), (2, -1.0)):
            y = self.boom_index(boom, 1) + 2 * np.arange(n)
            vectors[y, 0] = 1.0
            vectors[y, 1] = sign * arm
            vectors[y + 1, 1] = sign
        return vectors

    def reflect(self, vectors):
        """The mirror image u -> -u of free-unknown vectors, same shape.

        Swaps the booms and reverses the hub rotation.  A symmetric mode is
        its own mirror image; an antisymmetric one changes sign.
        """
        vectors = np.asarray(vectors, float)
        n2 = 2 * self.elements_per_boom
        out = np.empty_like(vectors)
        out[0] = vectors[0]
        out[1] = -vectors[1]
        out[2:2 + n2] = vectors[2 + n2:]
        out[2 + n2:] = vectors[2:2 + n2]
        return out


def _boom_matrix(element_matrix, elements):
    """Assemble one boom's (2(n+1) x 2(n+1)) matrix from equal elements."""
    first = 2 * np.arange(elements)                      # element e: unknowns 2e .. 2e+3
    index = first[:, None] + np.arange(4)[None, :]
    rows = np.repeat(index, 4, axis=1).ravel()
    cols = np.tile(index, (1, 4)).ravel()
    values = np.tile(element_matrix.ravel(), elements)
    size = 2 * (elements + 1)
    return scipy.sparse.coo_matrix((values, (rows, cols)), shape=(size, size)).tocsr()


def _tie_matrix(elements, radius):
    """Sparse map from the free unknowns to every nodal unknown of both booms."""
    n = elements
    per_boom = 2 * (n + 1)
    rows, cols, values = [], [], []
    for boom, sign in ((0, 1.0), (1, -1.0)):
        root = boom * per_boom
        # y_root = v +- R theta, dy/dz_root = +- theta
        rows += [root, root, root + 1]
        cols += [0, 1, 1]
        values += [1.0, sign * radius, sign]
        # the other nodes are free unknowns themselves
        nodal = root + 2 + np.arange(2 * n)
        rows += list(nodal)
        cols += list(2 + 2 * n * boom + np.arange(2 * n))
        values += [1.0] * (2 * n)
    return scipy.sparse.coo_matrix((values, (rows, cols)),
                                   shape=(2 * per_boom, 2 + 4 * n)).tocsr()


def assemble_system(satellite, elements_per_boom):
    """Assemble K and M of the whole satellite.

    Parameters
    ----------
    satellite : Satellite
    elements_per_boom : int
        Number of equal beam elements on each boom, >= 1.

    Returns
    -------
    FiniteElementSystem
    """
    n = count_at_least("elements_per_boom", elements_per_boom, 1, "number of beam elements per boom",
                       maximum=MAX_ELEMENTS_PER_BOOM)
    sat = satellite
    h = sat.boom_length / n
    k_element, m_element = beam_element_matrices(h, sat.boom_bending_stiffness,
                                                 sat.boom_mass_per_length)
    k_boom = _boom_matrix(k_element, n)
    m_boom = _boom_matrix(m_element, n)
    k_both = scipy.sparse.block_diag([k_boom, k_boom], format="csr")
    m_both = scipy.sparse.block_diag([m_boom, m_boom], format="csr")
    tie = _tie_matrix(n, sat.body_radius)
    stiffness = (tie.T @ k_both @ tie).tocsc()
    # lumped masses on free unknowns: body on (v, theta), tips on tip y
    lumped = np.zeros(2 + 4 * n)
    lumped[0] = sat.body_mass
    lumped[1] = sat.body_inertia
    lumped[2 + 2 * (n - 1)] += sat.tip_mass             # boom 1 tip y
    lumped[2 + 2 * n + 2 * (n - 1)] += sat.tip_mass     # boom 2 tip y
    mass = (tie.T @ m_both @ tie + scipy.sparse.diags(lumped)).tocsc()
    # exact symmetry (the triple products can differ by round-off)
    stiffness = ((stiffness + stiffness.T) * 0.5).tocsc()
    mass = ((mass + mass.T) * 0.5).tocsc()
    return FiniteElementSystem(satellite=sat, elements_per_boom=n, element_length=h,
                               stiffness=stiffness, mass=mass, tie=tie)


def _element_curvatures(system, vectors):
    """Mean curvature and curvature change of every element, shape (2, n, k).

    The curvature of a Hermite element is linear in z: its mean over the
    element is ``(s_b - s_a) / h`` and its change from end a to end b is
    ``6 (2 (y_a - y_b) + h (s_a + s_b)) / h^2`` (y, s = dy/dz at the ends).
    """
    vectors = np.asarray(vectors, float).reshape(system.size, -1)
    nodes = system.nodal_values(vectors)                     # (2, n+1, 2, k)
    y, s = nodes[:, :, 0], nodes[:, :, 1]
    h = system.element_length
    mean = (s[:, 1:] - s[:, :-1]) / h
    change = 6.0 * (2.0 * (y[:, :-1] - y[:, 1:]) + h * (s[:, :-1] + s[:, 1:])) / h**2
    return mean, change


def bending_strain_energy(system, vectors, others=None):
    """Twice the strain energy: the sum over elements of EI * integral y''^2 dz.

    With the element curvature written as its mean plus a linear change
    (see `_element_curvatures`), ``integral y''^2 dz = h (mean^2 +
    change^2 / 12)`` per element: every term is non-negative and nothing
    cancels in the sum, unlike the assembled quadratic form ``x^T K x``,
    to which it is equal in exact arithmetic.

    Parameters
    ----------
    system : FiniteElementSystem
    vectors : ndarray, shape (2 + 4n,) or (2 + 4n, k)
        Free unknowns of one or k deformations.
    others : ndarray, shape (2 + 4n, m), optional
        If given, return the bilinear form between every column of
        `vectors` and every column of `others` instead.

    Returns
    -------
    ndarray, shape (k,) (a float for one vector), or shape (k, m) with `others`
        Force * length, times the product of the vectors' scales.
    """
    ei_h = system.satellite.boom_bending_stiffness * system.element_length
    mean, change = _element_curvatures(system, vectors)
    if others is None:
        energy = ei_h * (mean**2 + change**2 / 12.0).sum(axis=(0, 1))
        return energy[0] if np.ndim(vectors) == 1 else energy
    mean_b, change_b = _element_curvatures(system, others)
    return ei_h * (np.einsum("bek,bem->km", mean, mean_b)
                   + np.einsum("bek,bem->km", change, change_b) / 12.0)


# -- the eigenproblem ------------------------------------------------------------
def _lowest_eigenpairs(system, k):
    """The k lowest eigenpairs of K x = lambda M x, eigenvalues increasing.

    Sparse shift-invert Lanczos (ARPACK) about a negative shift, below the
    two zero eigenvalues of the rigid-body modes, so that K - sigma M is
    positive definite; a dense solver for small systems.
    """
    sat = system.satellite
    size = system.size
    if size <= _DENSE_LIMIT or k >= size - 1:
        values, vectors = scipy.linalg.eigh(system.stiffness.toarray(), system.mass.toarray(),
                                            subset_by_index=[0, k - 1])
    else:
        scale = sat.frequency_scale**2            # EI / (rho L0^4), 1/s^2
        values, vectors = scipy.sparse.linalg.eigsh(
            system.stiffness, k=k, M=system.mass, sigma=-0.01 * scale, which="LM")
    order = np.argsort(values)
    return values[order], vectors[:, order]


def _symmetry_adapted_ritz(system, vectors):
    """Split the computed flexible modes into exactly mirror-symmetric ones.

    The model is exactly mirror symmetric, so each mode is either its own
    mirror image (symmetric) or minus it (antisymmetric).  Where a symmetric
    and an antisymmetric frequency lie close together, round-off in the
    solver mixes the two eigenvectors (the mix grows with the mesh).  The
    subspace spanned by `vectors` (M-orthonormal columns) is therefore split
    into its mirror-symmetric and mirror-antisymmetric parts, and a
    Rayleigh-Ritz solve in each part, with the cancellation-free strain
    energy, gives pure modes.

    Returns
    -------
    values : ndarray, shape (k',)
        Ritz values (1/s^2), increasing within each family, not sorted
        across families.
    vectors : ndarray, shape (2 + 4n, k')
        M-orthonormal Ritz vectors.
    """
    mirrored = system.reflect(vectors)
    values, ritz_vectors = [], []
    for part in (0.5 * (vectors + mirrored), 0.5 * (vectors - mirrored)):
        # For an invariant subspace the Gram matrix of the part has
        # eigenvalues 1 (directions of this family) and 0 (the other one).
        g_values, g_vectors = np.linalg.eigh(part.T @ (system.mass @ part))
        keep = g_values > 0.5
        if not np.any(keep):
            continue
        basis = part @ (g_vectors[:, keep] / np.sqrt(g_values[keep]))
        basis = _mass_normalized(system, basis)
        r_values, r_vectors = np.linalg.eigh(bending_strain_energy(system, basis, basis))
        values.append(r_values)
        ritz_vectors.append(basis @ r_vectors)
    return np.concatenate(values), np.hstack(ritz_vectors)


def _rayleigh_quotients(system, vectors):
    """(sum of EI integral y''^2) / (x^T M x) for each column, (1/s^2)."""
    kinetic = np.einsum("ik,ik->k", vectors, system.mass @ vectors)
    return bending_strain_energy(system, vectors) / kinetic


def _mass_normalized(system, vectors):
    """Columns scaled to x^T M x = 1."""
    kinetic = np.einsum("ik,ik->k", vectors, system.mass @ vectors)
    return vectors / np.sqrt(kinetic)


def _remove_rigid_components(system, rigid, vectors):
    """Make `vectors` M-orthogonal to the mass-normalized rigid modes `rigid`.

    Exact flexible modes are; the computed ones carry a small rigid part
    from the nearly singular shifted factorization, which would bias their
    Rayleigh quotients low.  Rigid parts carry no strain energy.
    """
    return vectors - rigid @ (rigid.T @ (system.mass @ vectors))


def _check_rigid_pair(system, rigid, vectors):
    """The solver's two lowest eigenvectors must span the rigid-body motions."""
    vectors = _mass_normalized(system, vectors)
    outside = _remove_rigid_components(system, rigid, vectors)
    error = np.sqrt(np.einsum("ik,ik->k", outside, system.mass @ outside)).max()
    if error > 1e-3:
        raise ValueError("the two lowest finite-element modes are not the rigid-body "
                         f"modes (flexible part {error:.2g}): a flexible frequency too "
                         "close to zero for this model (fewer elements_per_boom condition it better)")
    # the two zero eigenvalues are repeated: the solver returns any mix of
    # translation and rotation; recover the pure ones, (v, theta) = (1, 0), (0, 1)
    pure = vectors @ np.linalg.solve(vectors[:2, :], np.eye(2))
    return _rayleigh_quotients(system, pure)


def _classify(system, vectors):
    """Family of each column: compare |y1 - y2| and |y1 + y2| over the nodes."""
    y = system.nodal_values(vectors)[:, :, 0]                # (2, n+1, k)
    difference = np.linalg.norm(y[0] - y[1], axis=0)
    total = np.linalg.norm(y[0] + y[1], axis=0)
    families = np.where(difference < total, SYMMETRIC, ANTISYMMETRIC).astype(object)
    purity = np.minimum(difference, total) / np.maximum(difference, total)
    return families, purity


@dataclass(frozen=True, eq=False)
class FiniteElementModes:
    """Lowest modes of the finite-element model of one satellite.

    Flexible modes are numbered together in increasing frequency, as the
    exact solver and Frisch (1968) do.  Shapes are mass-normalized with the
    finite-element mass matrix (generalized mass 1 over both booms, both tip
    masses and the body), signed so that the tip of boom 1 deflects
    positively (its slope, where the tip stands still).  Arrays are
    read-only.

    Attributes
    ----------
    omega_rad_s : ndarray, shape (count,)
        Flexible natural frequencies (rad/s), increasing.
    family : ndarray of str (object), shape (count,)
        ``"symmetric"`` or ``"antisymmetric"``.
    lambda_L0 : ndarray, shape (count,)
        ``L0 (omega^2 rho / EI)^(1/4)``, comparable with the exact roots.
    hub_translation : ndarray, shape (count,)
        Transverse translation v of the body's centre of mass
        (length / sqrt(mass)).
    hub_rotation : ndarray, shape (count,)
        Rotation theta of the body (rad / sqrt(mass length^2)).
    tip_deflection : ndarray, shape (count,)
        Transverse deflection of the tip of boom 1 (length / sqrt(mass)).
    node_z : ndarray, shape (n + 1,)
        Node positions along each boom from its root (length unit).
    boom_deflection : ndarray, shape (count, 2, n + 1)
        Nodal transverse deflection ``[mode, boom - 1, node]`` in the global
        transverse direction on both booms (length / sqrt(mass)).
    rigid_omega_rad_s : ndarray, shape (2,)
        The two rigid-body "frequencies" found by the eigen-solver, zero up
        to round-off (rad/s): the Rayleigh quotients of the pure translation
        and the pure rotation recovered from its two lowest eigenvectors, in
        that order.  Their size shows the solver's round-off.
    rigid_hub_translation, rigid_hub_rotation, rigid_tip_deflection : ndarray, shape (2,)
        The same numbers as the flexible ones for the translation and the
        rotation mode, in that order.  These shapes are the exact rigid
        motions of the mesh, mass-normalized with its mass matrix, so
        translation gives 1/sqrt(total mass) and rotation
        theta = 1/sqrt(total inertia) when the mass matrix is right.
    elements_per_boom : int
        n, the mesh.
    """

    omega_rad_s: np.ndarray
    family: np.ndarray
    lambda_L0: np.ndarray
    hub_translation: np.ndarray
    hub_rotation: np.ndarray
    tip_deflection: np.ndarray
    node_z: np.ndarray
    boom_deflection: np.ndarray
    rigid_omega_rad_s: np.ndarray
    rigid_hub_translation: np.ndarray
    rigid_hub_rotation: np.ndarray
    rigid_tip_deflection: np.ndarray
    elements_per_boom: int

    def __post_init__(self):
        for name, value in vars(self).items():
            if isinstance(value, np.ndarray):
                value.flags.writeable = False

    def __len__(self):
        return self.omega_rad_s.size

    def family_lambda_L0(self, family):
        """The roots lambda*L0 of one family, increasing.

        Parameters
        ----------
        family : {"symmetric", "antisymmetric"}

        Returns
        -------
        ndarray, shape (k,)
            Those of the `count` modes that belong to `family`.
        """
        if family not in FAMILIES:
            raise ValueError(f"family must be one of {FAMILIES}, got {family!r}")
        return self.lambda_L0[self.family == family]

    def __repr__(self):
        return (f"<FiniteElementModes: {len(self)} flexible modes, "
                f"{self.elements_per_boom} elements per boom>")


def solve_modes(system, count):
    """The lowest flexible and the rigid-body modes of an assembled system.

    Steps: the ``count + 2`` lowest eigenpairs (plus a few spare, which help
    the Lanczos iteration converge); the two lowest are checked to span the
    rigid-body motions; the flexible eigenvectors are made M-orthogonal to
    the exact rigid motions, split into pure symmetric and antisymmetric
    modes (`_symmetry_adapted_ritz`), and each eigenvalue is replaced by the
    Rayleigh quotient of its eigenvector with the element-by-element strain
    energy (`bending_strain_energy`).

    Parameters
    ----------
    system : FiniteElementSystem
    count : int
        Number of flexible modes, in [1, 4 n].

    Returns
    -------
    eigenvalues : ndarray, shape (count,)
        omega^2 (1/s^2), increasing.
    vectors : ndarray, shape (2 + 4n, count)
        Free unknowns of each mode, x^T M x = 1, boom-1 tip deflection
        positive (its tip slope where the tip stands still).
    family : ndarray of str (object), shape (count,)
    rigid_eigenvalues : ndarray, shape (2,)
        Rayleigh quotients of the pure translation and rotation recovered
        from the solver's two lowest eigenvectors, clipped at 0 (1/s^2).
    rigid_vectors : ndarray, shape (2 + 4n, 2)
        The exact translation and rotation, x^T M x = 1.
    """
    wanted = count + 2
    spare = min(max(4, wanted // 4), system.size - wanted)
    _, vectors = _lowest_eigenpairs(system, wanted + spare)

    rigid = _mass_normalized(system, system.rigid_body_vectors())
    rigid_values = np.maximum(_check_rigid_pair(system, rigid, vectors[:, :2]), 0.0)

    vectors = _mass_normalized(system, _remove_rigid_components(system, rigid, vectors[:, 2:]))
    _, vectors = _symmetry_adapted_ritz(system, vectors)
    if vectors.shape[1] < count:
        raise RuntimeError("lost modes while separating the families: "
                           "request more spare modes")
    vectors = _mass_normalized(system, vectors)
    refined = _rayleigh_quotients(system, vectors)
    order = np.argsort(refined, kind="stable")[:count]
    refined, vectors = refined[order], vectors[:, order]
    family, purity = _classify(system, vectors)
    if np.any(purity > 1e-6):
        raise RuntimeError("a finite-element mode is neither symmetric nor antisymmetric "
                           f"(mixing {purity.max():.2g})")

    # sign: boom 1 tip deflects positively (tip slope if the tip is at rest)
    nodes = system.nodal_values(vectors)                      # (2, n+1, 2, count)
    tip, tip_slope = nodes[0, -1, 0], nodes[0, -1, 1]
    y_scale = np.abs(nodes[:, :, 0]).max(axis=(0, 1))
    reference = np.where(np.abs(tip) > 1e-8 * y_scale, tip, tip_slope)
    vectors = vectors * np.where(reference < 0, -1.0, 1.0)
    return refined, vectors, family, rigid_values, rigid


def finite_element_modes(satellite, count, elements_per_boom=200):
    """The lowest flexible modes of `satellite` by finite elements.

    Parameters
    ----------
    satellite : Satellite
        A validated satellite (any unit system; results are in its units).
    count : int
        Number of flexible modes, in [1, 4 * elements_per_boom].  Only modes
        with ``lambda L0`` well below ``elements_per_boom`` are accurate.
    elements_per_boom : int, default 200
        Number of equal elements on each boom, 1 ..
        `statespace.limits.MAX_ELEMENTS_PER_BOOM` (2000; past a few
        thousand the stiffness matrix, growing as 1/h^3, is too ill
        conditioned to resolve the rigid-body modes).

    Returns
    -------
    FiniteElementModes
        Flexible modes 1..count (both families together, increasing) and the
        two rigid-body modes.

    Raises
    ------
    ValueError
        If `count` or `elements_per_boom` is not an integer in range.

    Notes
    -----
    See `assemble_system` and `solve_modes` for the two steps.  The
    discretization error of omega is about ``(lambda h)^4 / 1440`` relative
    (h = L0 / elements_per_boom), from above.
    """
    check_satellite(satellite)
    n = count_at_least("elements_per_boom", elements_per_boom, 1, "number of beam elements per boom",
                       maximum=MAX_ELEMENTS_PER_BOOM)
    count = count_at_least("count", count, 1, "number of flexible modes; at most "
                           "4 * elements_per_boom", maximum=4 * n)
    system = assemble_system(satellite, n)
    values, vectors, family, rigid_values, rigid = solve_modes(system, count)

    sat = satellite
    nodes = system.nodal_values(vectors)                      # (2, n+1, 2, count)
    rigid_nodes = system.nodal_values(rigid)
    lambda_l0 = sat.boom_length * (values * sat.boom_mass_per_length
                                   / sat.boom_bending_stiffness)**0.25
    return FiniteElementModes(
        omega_rad_s=np.sqrt(values),
        family=family,
        lambda_L0=lambda_l0,
        hub_translation=vectors[0] + 0.0,         # + 0.0: no negative zeros
        hub_rotation=vectors[1] + 0.0,
        tip_deflection=nodes[0, -1, 0] + 0.0,
        node_z=np.linspace(0.0, sat.boom_length, n + 1),
        boom_deflection=np.moveaxis(nodes[:, :, 0], -1, 0) + 0.0,
        rigid_omega_rad_s=np.sqrt(rigid_values),
        rigid_hub_translation=rigid[0] + 0.0,
        rigid_hub_rotation=rigid[1] + 0.0,
        rigid_tip_deflection=rigid_nodes[0, -1, 0] + 0.0,
        elements_per_boom=n,
    )
