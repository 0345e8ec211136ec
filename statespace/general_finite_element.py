"""A finite-element model of a general satellite: the second opinion in 3-D.

This module is independent of the exact general solver (dynamic stiffness
condensed at the boom roots, Wittrick-Williams counts): it does not use the
frequency equations of the members, only element matrices, and models the
whole free-free satellite at once.

The model
---------
- The rigid body has six degrees of freedom at its centre of mass (the
  origin of body axes), ``q_b = (X, Theta)`` in body axes, with the mass
  matrix ``[[m I, 0], [0, J_b]]``.
- Each boom k is ``n = elements_per_boom`` equal elements in its own axes
  ``R = [e; a1; a2]``, coordinate x from the root (0) to the tip (L).  Every
  element carries three uncoupled fields, each with Hermite cubic
  interpolation and a consistent mass matrix:

  * bending along a1: ``u1`` and its slope ``u1' = theta_2`` (EI_1, rho);
  * bending along a2: ``u2`` and its slope ``u2' = -theta_1`` (EI_2, rho),
    mind the sign;
  * torsion: the twist ``phi = theta_e`` and its rate ``phi'`` (GJ,
    rho_Ip).  Cubic twist elements make the eigenvalue error fall as h^6
    (linear ones: h^2); ``phi'`` is continuous, which the exact smooth
    twist is too.

  The boom is axially inextensible: every point of it (and its tip) moves
  along e with the root, so ``rho L`` and the tip mass load the root's axial
  motion, i.e. the body.
- The tip body sits at x = L: its mass on the tip displacement
  ``(u_e, u1(L), u2(L))``, its 3x3 inertia (about the tip point, in
  ``(e, a1, a2)`` axes) on the tip rotations ``(phi, -u2', u1')(L)``.
- A boom's root is clamped to the body: its local 6-vector is
  ``q_r = T_k q_b`` with ``T_k = blockdiag(R, R) [[I, -skew(r)], [0, I]]``.

Unknowns relative to the body
-----------------------------
Each boom's nodal values are written as the rigid motion carried by its root
plus an elastic part that vanishes at the clamp (``w = w' = 0`` and
``psi = 0`` at x = 0; the root twist rate ``psi'(0)`` is free):

    u1(x) = q_r1 + x q_r5 + w1(x),   u2(x) = q_r2 - x q_r4 + w2(x),
    phi(x) = q_r3 + psi(x).

This is the same finite-element space as tying the root node to the body
(a change of variables), but the stiffness now acts on the elastic unknowns
alone: the six rigid-body motions are *exactly* its null space (``q_b``
alone, elastic part zero), so nothing cancels in ``x^T K x`` for the nearly
rigid modes.  The free unknowns, in order, are ``[q_b (6), boom 0 elastic,
boom 1 elastic, ...]``; per boom ``psi'(0)`` first (when the twist is
meshed), then per node 1..n the values ``(w1, w1', w2, w2'[, psi, psi'])``.

Torsion has three forms per boom: meshed (GJ given and rho_Ip > 0);
torsionally rigid (``torsional_stiffness`` None: ``phi(x) = theta_e`` of the
root everywhere, so ``rho_Ip L`` and the tip's ``J_ee`` act on the body
rotation about e, and the tip inertia products couple it to the tip's
bending rotations); and a massless torsion spring (GJ given, rho_Ip = 0,
tip ``J_ee`` > 0: the exact twist is linear in x, one unknown ``psi(L)``, the
element interpolation represents it exactly).  GJ given with no torsional
inertia at all (rho_Ip = 0 and ``J_ee`` = 0) is statically rigid and is
modelled as rigid.

Solution
--------
Shift-invert Lanczos (`scipy.sparse.linalg.eigsh`) with a small negative
shift (K is singular), or a dense solve for small systems; the six rigid
modes are checked and separated exactly, and the flexible eigenvalues are
refined by a Rayleigh-Ritz solve in the computed subspace with the strain
energy summed at the Gauss points of every element (a sum of squares:
`GeneralFiniteElementSystem.strain_operator`).  The Ritz solve keeps
repeated frequencies (symmetric arrangements) with their multiplicity and
returns mass-orthonormal shapes inside each eigenspace.  Completeness is
checked by Sylvester's law of inertia (`count_below`): the number of
negative pivots of ``K - omega^2 M`` at a frequency inside a gap of the
computed spectrum must equal the number of computed modes below it.

Units are those of the satellite description.  The discretization error of
the bending frequencies falls as ``h^4`` (h = L / n) and they converge from
above, as in `statespace.finite_element`.

Examples
--------
>>> from types import SimpleNamespace as NS
>>> import numpy as np
>>> boom = NS(root=np.zeros(3), axes=np.eye(3), length=1.0, mass_per_length=1.0,
...           bending_stiffness=(1.0, 1.0), torsional_stiffness=None,
...           polar_inertia_per_length=0.0, tip_mass=0.0, tip_inertia=np.zeros((3, 3)),
...           name="boom")
>>> sat = NS(body=NS(mass=1e9, inertia=1e9 * np.eye(3)), booms=[boom])
>>> modes = general_finite_element_modes(sat, 2, elements_per_boom=20)
>>> np.round(modes.omega_rad_s, 4)        # cantilever: 1.8751^2, twice (EI_1 = EI_2)
array([3.516, 3.516])
"""

__all__ = [
    "GeneralFiniteElementSystem",
    "GeneralFiniteElementModes",
    "assemble_general_system",
    "general_finite_element_modes",
    "count_below",
    "hermite_element_matrices",
    "root_transformation",
    "solve_general_modes",
]

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse
import scipy.sparse.linalg

from .finite_element import hermite_shape_functions
from .limits import MAX_ELEMENTS_PER_BOOM
from .validation import count_at_least, positive_number

RIGID_BODY_MODES = 6

# Below this many unknowns a dense generalized eigen-solver is used instead
# of shift-invert Lanczos (ARPACK needs more unknowns than requested modes,
# and a dense solve of a small system is cheaper anyway).
_DENSE_LIMIT = 150
# Above this many unknowns a dense fallback (eigen-solver or inertia count)
# would take minutes: it is refused.
_DENSE_MAXIMUM = 4000

# Two computed eigenvalues closer than this (relative) are one cluster: the
# completeness check by inertia counts only in a wider gap.
_CLUSTER = 1e-6

# Torsion forms of one boom (see the module docstring).
_MESHED, _RIGID, _SPRING = "meshed", "rigid", "spring"

# Per-node layout of a boom's full nodal vector (after the axial entry 0).
_U1, _U1X, _U2, _U2X, _PHI, _PHIX = range(6)
_PER_NODE = 6


# -- one element ---------------------------------------------------------------
def _hermite(xi, length):
    """Hermite cubics on one element and their first and second x-derivatives.

    Returns three arrays of shape (len(xi), 4) for the element unknowns
    ``(f_a, f'_a, f_b, f'_b)`` at the ends a (xi = 0) and b (xi = 1): the
    shape functions of the planar model, `finite_element.hermite_shape_functions`.
    """
    return hermite_shape_functions(xi, length)


def _gauss(points, length):
    """Gauss-Legendre points xi in [0, 1] and weights for dx = length d xi."""
    p, w = np.polynomial.legendre.leggauss(points)
    return 0.5 * (p + 1.0), 0.5 * w * length


def hermite_element_matrices(length):
    """The three integrals of one Hermite cubic element.

    Four-point Gauss-Legendre quadrature, exact for these polynomials.

    Parameters
    ----------
    length : float
        Element length h (length unit), > 0.

    Returns
    -------
    curvature : ndarray, shape (4, 4)
        ``integral N''^T N'' dx`` (1 / length^3 on the values): times EI, the
        bending stiffness.
    gradient : ndarray, shape (4, 4)
        ``integral N'^T N' dx`` (1 / length): times GJ, the torsional stiffness.
    value : ndarray, shape (4, 4)
        ``integral N^T N dx`` (length): times rho (bending) or rho_Ip
        (torsion), the consistent mass.

    All on the unknowns ``(f_a, f'_a, f_b, f'_b)``.
    """
    xi, w = _gauss(4, length)
    n, n_x, n_xx = _hermite(xi, length)
    return tuple(np.einsum("q,qi,qj->ij", w, f, f) for f in (n_xx, n_x, n))


def _chain(element, elements, first, stride):
    """COO triplets of a chain of equal elements on a boom's full nodal vector.

    Node i's value and derivative sit at ``first + stride i`` and
    ``first + stride i + 1``.
    """
    node = np.arange(elements)
    local = np.array([0, 1, stride, stride + 1])
    index = first + stride * node[:, None] + local[None, :]        # (n, 4)
    rows = np.repeat(index, 4, axis=1).ravel()
    cols = np.tile(index, (1, 4)).ravel()
    return rows, cols, np.tile(element.ravel(), elements)


def _skew(r):
    """skew(r) @ v = r x v."""
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def root_transformation(root, axes):
    """T_k: body 6-vector q_b -> the root's local 6-vector q_r, shape (6, 6).

    ``q_r = blockdiag(R, R) [[I, -skew(r)], [0, I]] q_b``: the root
    displacement is ``X + Theta x r``, its rotation ``Theta``, both in boom
    axes ``(e, a1, a2)``.
    """
    offset = np.eye(6)
    offset[:3, 3:] = -_skew(np.asarray(root, float))
    return scipy.linalg.block_diag(axes, axes) @ offset


# -- the satellite description -------------------------------------------------
@dataclass(frozen=True)
class _BoomData:
    """One boom's numbers, checked, and its torsion form."""

    name: str
    root: np.ndarray
    axes: np.ndarray
    length: float
    rho: float
    ei: tuple
    gj: float
    rho_ip: float
    tip_mass: float
    tip_inertia: np.ndarray
    torsion: str


def _matrix3(name, value, symmetric):
    """A finite 3x3 (or 3-vector) array, checked."""
    array = np.asarray(value, float)
    shape = (3, 3) if symmetric is not None else (3,)
    if array.shape != shape or not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be a finite array of shape {shape}, got {value!r}")
    if symmetric:
        scale = max(np.abs(array).max(), np.finfo(float).tiny)
        if np.abs(array - array.T).max() > 1e-9 * scale:
            raise ValueError(f"{name} must be symmetric, got {array.tolist()}")
        array = 0.5 * (array + array.T)
        if np.linalg.eigvalsh(array).min() < -1e-9 * scale:
            raise ValueError(f"{name} must be positive semi-definite, got {array.tolist()}")
    return array


def _boom_data(boom, index):
    """Read and check boom `index` of a satellite description."""
    name = str(getattr(boom, "name", f"boom {index}"))
    where = f"boom {index} ({name!r})"
    axes = _matrix3(f"{where} axes", boom.axes, symmetric=False)
    if np.abs(axes @ axes.T - np.eye(3)).max() > 1e-9 or np.linalg.det(axes) < 0:
        raise ValueError(f"{where} axes must be orthonormal rows (e, a1, a2) with a2 = e x a1, "
                         f"got {axes.tolist()}")
    try:
        ei = tuple(boom.bending_stiffness)
    except TypeError:
        raise ValueError(f"{where} bending_stiffness must be a pair (EI_1, EI_2), "
                         f"got {boom.bending_stiffness!r}") from None
    if len(ei) != 2:
        raise ValueError(f"{where} bending_stiffness must be a pair (EI_1, EI_2), got {ei!r}")
    ei = tuple(positive_number(f"{where} bending_stiffness[{i}]", v) for i, v in enumerate(ei))
    gj = boom.torsional_stiffness
    if gj is not None:
        gj = positive_number(f"{where} torsional_stiffness", gj)
    rho_ip = positive_number(f"{where} polar_inertia_per_length", boom.polar_inertia_per_length,
                             allow_zero=True)
    tip_inertia = _matrix3(f"{where} tip_inertia", boom.tip_inertia, symmetric=True)
    if gj is None or (rho_ip == 0.0 and tip_inertia[0, 0] == 0.0):
        torsion = _RIGID            # no stiffness, or no inertia: the twist follows the root
    elif rho_ip == 0.0:
        torsion = _SPRING
    else:
        torsion = _MESHED
    return _BoomData(
        name=name,
        root=_matrix3(f"{where} root", boom.root, symmetric=None),
        axes=axes,
        length=positive_number(f"{where} length", boom.length),
        rho=positive_number(f"{where} mass_per_length", boom.mass_per_length),
        ei=ei, gj=gj, rho_ip=rho_ip,
        tip_mass=positive_number(f"{where} tip_mass", boom.tip_mass, allow_zero=True),
        tip_inertia=tip_inertia, torsion=torsion)


def _satellite_data(satellite):
    """(body mass, body inertia 3x3, [_BoomData]) of a description, checked."""
    body = satellite.body
    mass = positive_number("body.mass", body.mass, allow_zero=True)
    inertia = _matrix3("body.inertia", body.inertia, symmetric=True)
    booms = list(satellite.booms)
    if not booms:
        raise ValueError("the satellite must have at least one boom, got none")
    return mass, inertia, [_boom_data(b, k) for k, b in enumerate(booms)]


# -- one boom --------------------------------------------------------------------
def _elastic_size(boom, n):
    """Number of elastic unknowns of one boom with n elements."""
    return 4 * n + {_MESHED: 2 * n + 1, _SPRING: 1, _RIGID: 0}[boom.torsion]


def _boom_matrices(boom, n):
    """One boom's matrices on its full nodal vector.

    The full vector is ``[u_e, node 0 (6), ..., node n (6)]`` with
    ``(u1, u1', u2, u2', phi, phi')`` per node, totals (rigid + elastic).

    Returns
    -------
    stiffness, mass : scipy.sparse.csr_matrix, shape (1 + 6 (n + 1),) * 2
    rigid : ndarray, shape (1 + 6 (n + 1), 6)
        Full vector of the rigid motion carried by a root 6-vector q_r.
    elastic : scipy.sparse.csr_matrix, shape (1 + 6 (n + 1), n_elastic)
        Full vector of the elastic unknowns (module docstring order).
    strain : scipy.sparse.csr_matrix, shape (samples, 1 + 6 (n + 1))
        Square-root-weighted strains at the Gauss points of every element:
        ``|strain @ full|^2`` is twice the strain energy.
    """
    h = boom.length / n
    size = 1 + _PER_NODE * (n + 1)
    curvature, gradient, value = hermite_element_matrices(h)
    first = {field: 1 + field for field in range(_PER_NODE)}

    k_parts, m_parts = [], []
    for field, ei in ((_U1, boom.ei[0]), (_U2, boom.ei[1])):
        k_parts.append(_chain(ei * curvature, n, first[field], _PER_NODE))
        m_parts.append(_chain(boom.rho * value, n, first[field], _PER_NODE))
    if boom.torsion != _RIGID:
        k_parts.append(_chain(boom.gj * gradient, n, first[_PHI], _PER_NODE))
    if boom.rho_ip > 0.0:
        m_parts.append(_chain(boom.rho_ip * value, n, first[_PHI], _PER_NODE))

    # lumped: axial mass of the inextensible boom on u_e, the tip body
    tip = 1 + _PER_NODE * n
    translation = [0, tip + _U1, tip + _U2]                  # (u_e, u1, u2)(L)
    rotation_index = [tip + _PHI, tip + _U2X, tip + _U1X]     # (phi, theta_1, theta_2)(L)
    sign = np.array([1.0, -1.0, 1.0])                         # theta_1 = -u2', theta_2 = +u1'
    lumped_rows = [0] + translation + list(np.repeat(rotation_index, 3))
    lumped_cols = [0] + translation + list(np.tile(rotation_index, 3))
    lumped_vals = ([boom.rho * boom.length] + [boom.tip_mass] * 3
                   + list((sign[:, None] * boom.tip_inertia * sign[None, :]).ravel()))
    m_parts.append((np.array(lumped_rows), np.array(lumped_cols), np.array(lumped_vals)))

    def assembled(parts):
        rows, cols, vals = (np.concatenate(p) for p in zip(*parts))
        return scipy.sparse.coo_matrix((vals, (rows, cols)), shape=(size, size)).tocsr()

    stiffness, mass = assembled(k_parts), assembled(m_parts)

    # rigid motion of the root: u1 = q1 + x q5, u2 = q2 - x q4, phi = q3
    x = np.linspace(0.0, boom.length, n + 1)
    rigid = np.zeros((size, 6))
    rigid[0, 0] = 1.0
    node = 1 + _PER_NODE * np.arange(n + 1)
    rigid[node + _U1, 1] = 1.0
    rigid[node + _U1, 5] = x
    rigid[node + _U1X, 5] = 1.0
    rigid[node + _U2, 2] = 1.0
    rigid[node + _U2, 4] = -x
    rigid[node + _U2X, 4] = -1.0
    rigid[node + _PHI, 3] = 1.0

    # elastic unknowns: [psi'(0)], then per node 1..n (w1, w1', w2, w2'[, psi, psi'])
    fields = [_U1, _U1X, _U2, _U2X] + ([_PHI, _PHIX] if boom.torsion == _MESHED else [])
    start = 1 if boom.torsion == _MESHED else 0                # psi'(0) first
    rows = list((1 + _PER_NODE * np.arange(1, n + 1)[:, None] + np.array(fields)[None, :]).ravel())
    cols = list(start + np.arange(len(fields) * n))
    vals = [1.0] * len(rows)
    column = start + len(fields) * n
    if boom.torsion == _MESHED:
        rows.append(1 + _PHIX)
        cols.append(0)
        vals.append(1.0)
    if boom.torsion == _SPRING:                   # psi(x) = (x / L) psi(L), exact
        rows += list(node + _PHI) + list(node + _PHIX)
        cols += [column] * (2 * (n + 1))
        vals += list(x / boom.length) + [1.0 / boom.length] * (n + 1)
        column += 1
    elastic = scipy.sparse.coo_matrix((vals, (rows, cols)), shape=(size, column)).tocsr()

    # strains at Gauss points: 2 points for the linear curvature, 3 for the
    # quadratic twist rate (exact for their squares)
    s_rows, s_cols, s_vals = [], [], []
    sample = 0
    element = np.arange(n)
    for field, stiffness_value, points, derivative in (
            (_U1, boom.ei[0], 2, 2), (_U2, boom.ei[1], 2, 2),
            (_PHI, boom.gj if boom.torsion != _RIGID else 0.0, 3, 1)):
        if stiffness_value == 0.0:
            continue
        xi, w = _gauss(points, h)
        shape = _hermite(xi, h)[derivative] * np.sqrt(stiffness_value * w)[:, None]   # (q, 4)
        index = (1 + _PER_NODE * element[:, None] + field
                 + np.array([0, 1, _PER_NODE, _PER_NODE + 1])[None, :])                # (n, 4)
        row = sample + points * element[:, None] + np.arange(points)[None, :]          # (n, q)
        s_rows.append(np.repeat(row.ravel(), 4))
        s_cols.append(np.repeat(index, points, axis=0).ravel())
        s_vals.append(np.tile(shape.ravel(), n))
        sample += points * n
    s_rows, s_cols, s_vals = (np.concatenate(v) for v in (s_rows, s_cols, s_vals))
    strain = scipy.sparse.coo_matrix((s_vals, (s_rows, s_cols)), shape=(sample, size)).tocsr()
    return stiffness, mass, rigid, elastic, strain


# -- the assembled system ----------------------------------------------------------
@dataclass(frozen=True, eq=False)
class GeneralFiniteElementSystem:
    """The assembled finite-element model of one general satellite.

    Attributes
    ----------
    satellite : object
        The description it was built from.
    elements_per_boom : int
        n, equal elements on every boom.
    stiffness : scipy.sparse.csr_matrix, shape (size, size)
        K on the free unknowns ``[q_b, boom 0 elastic, boom 1 elastic, ...]``
        (module docstring).  Symmetric; its null space is exactly the six
        rigid-body motions (``q_b`` alone).
    mass : scipy.sparse.csr_matrix, shape (size, size)
        M on the same unknowns: body, booms (consistent), axial boom masses,
        tip bodies.  Symmetric positive definite.
    strain_operator : scipy.sparse.csr_matrix, shape (samples, size)
        Square-root-weighted strains (curvatures, twist rates) at the Gauss
        points of every element: ``K = S^T S`` exactly in exact arithmetic,
        and ``|S x|^2`` is the strain energy without cancellation.
    boom_offsets : tuple of int
        Index of each boom's first elastic unknown; the last entry is `size`.
    """

    satellite: object
    elements_per_boom: int
    stiffness: object
    mass: object
    strain_operator: object
    boom_offsets: tuple
    _booms: tuple
    _ties: tuple

    @property
    def size(self):
        """Number of free unknowns, 6 + the elastic unknowns of every boom."""
        return self.stiffness.shape[0]

    @property
    def boom_count(self):
        """K, the number of booms."""
        return len(self._booms)

    def _check_boom(self, boom_index):
        return count_at_least("boom_index", boom_index, 0, "index of a boom", maximum=self.boom_count - 1)

    def node_positions(self, boom_index):
        """Node coordinates x from the root (0) to the tip (L) of one boom.

        Returns
        -------
        ndarray, shape (n + 1,)
            Length unit.
        """
        boom = self._booms[self._check_boom(boom_index)]
        return np.linspace(0.0, boom.length, self.elements_per_boom + 1)

    def _full(self, vectors, boom_index):
        vectors = np.asarray(vectors, float)
        if vectors.shape[0] != self.size or vectors.ndim not in (1, 2):
            raise ValueError(f"vectors must have shape ({self.size},) or ({self.size}, k), "
                             f"got {vectors.shape}")
        k = self._check_boom(boom_index)
        return self._ties[k] @ vectors.reshape(self.size, -1), vectors.ndim == 1

    def boom_nodal_values(self, vectors, boom_index):
        """Total nodal motion of one boom in its own axes.

        Parameters
        ----------
        vectors : ndarray, shape (size, k) or (size,)
            Free-unknown vectors (modes as columns).
        boom_index : int

        Returns
        -------
        ndarray, shape (k, n + 1, 5), or (n + 1, 5) for a 1-D `vectors`
            ``(u1, u2, phi, theta_1, theta_2)`` at every node, root (0) to
            tip (n), including the rigid motion carried by the root
            (lengths and radians per unit of the vectors).  The axial
            displacement of every node is the root's: `boom_axial_values`.
        """
        full, single = self._full(vectors, boom_index)
        nodes = full[1:].reshape(self.elements_per_boom + 1, _PER_NODE, -1)
        values = np.stack([nodes[:, _U1], nodes[:, _U2], nodes[:, _PHI],
                           -nodes[:, _U2X], nodes[:, _U1X]], axis=1)      # (n+1, 5, k)
        values = np.moveaxis(values, -1, 0)
        return values[0] if single else values

    def boom_axial_values(self, vectors, boom_index):
        """Axial displacement u_e of one boom (all its points), shape (k,) or ()."""
        full, single = self._full(vectors, boom_index)
        return full[0, 0] if single else full[0]

    def rigid_body_vectors(self):
        """The six rigid-body motions, exactly: q_b = unit vectors, elastic parts 0.

        Returns
        -------
        ndarray, shape (size, 6)
            Not normalized.
        """
        vectors = np.zeros((self.size, RIGID_BODY_MODES))
        vectors[:RIGID_BODY_MODES] = np.eye(RIGID_BODY_MODES)
        return vectors

    def strain_energy(self, left, right=None):
        """Twice the strain energy: ``(S x)^T (S y)`` summed at Gauss points.

        Parameters
        ----------
        left : ndarray, shape (size, k)
        right : ndarray, shape (size, j), optional
            Default: the diagonal for `left` alone.

        Returns
        -------
        ndarray, shape (k,) without `right`, else (k, j)
            Force * length (per unit of the vectors squared).
        """
        strains = self.strain_operator @ left
        if right is None:
            return np.einsum("sk,sk->k", strains, strains)
        return strains.T @ (self.strain_operator @ right)


def assemble_general_system(satellite, elements_per_boom):
    """Assemble K and M of a general satellite.

    Parameters
    ----------
    satellite : object
        With ``body.mass``, ``body.inertia`` (3x3, about the centre of mass,
        body axes) and ``booms``, each with ``root`` (3,), ``axes`` (3x3, rows
        e, a1, a2), ``length``, ``mass_per_length``, ``bending_stiffness``
        (EI_1, EI_2), ``torsional_stiffness`` (None: torsionally rigid),
        ``polar_inertia_per_length``, ``tip_mass``, ``tip_inertia`` (3x3, about
        the tip point, boom axes) and ``name``, in one unit system.
    elements_per_boom : int
        Equal elements on every boom, 1 .. `statespace.limits.MAX_ELEMENTS_PER_BOOM`.

    Returns
    -------
    GeneralFiniteElementSystem

    Raises
    ------
    ValueError
        If `elements_per_boom` is out of range, or a body or boom quantity
        is (naming it and the accepted range), or the mass matrix of the
        rigid-body motions is singular (a massless rigid motion).
    """
    n = count_at_least("elements_per_boom", elements_per_boom, 1, "number of elements per boom",
                       maximum=MAX_ELEMENTS_PER_BOOM)
    body_mass, body_inertia, booms = _satellite_data(satellite)
    sizes = [_elastic_size(b, n) for b in booms]
    offsets = tuple(int(v) for v in RIGID_BODY_MODES + np.concatenate([[0], np.cumsum(sizes)]))
    size = offsets[-1]

    mass = scipy.sparse.coo_matrix(
        (np.concatenate([[body_mass] * 3, body_inertia.ravel()]),
         (np.r_[0:3, 3 + np.repeat(np.arange(3), 3)], np.r_[0:3, 3 + np.tile(np.arange(3), 3)])),
        shape=(size, size)).tocsr()
    stiffness = scipy.sparse.csr_matrix((size, size))
    strains, ties = [], []
    for k, boom in enumerate(booms):
        k_full, m_full, rigid, elastic, strain = _boom_matrices(boom, n)
        transform = root_transformation(boom.root, boom.axes)
        # the tie: full boom vector = rigid(T_k q_b) + elastic(own unknowns)
        place = scipy.sparse.coo_matrix(
            (np.ones(sizes[k]), (np.arange(sizes[k]), offsets[k] + np.arange(sizes[k]))),
            shape=(sizes[k], size))
        body_columns = scipy.sparse.hstack([scipy.sparse.csr_matrix(rigid @ transform),
                                            scipy.sparse.csr_matrix((rigid.shape[0], size - 6))])
        elastic_tie = (elastic @ place).tocsr()
        tie = (body_columns + elastic_tie).tocsr()
        ties.append(tie)
        mass = mass + tie.T @ m_full @ tie
        # strain energy of the rigid part is zero: K acts on the elastic unknowns only
        stiffness = stiffness + elastic_tie.T @ k_full @ elastic_tie
        strains.append(strain @ elastic_tie)
    # exact symmetry (the triple products can differ by round-off)
    stiffness = ((stiffness + stiffness.T) * 0.5).tocsr()
    mass = ((mass + mass.T) * 0.5).tocsr()
    rigid_mass = mass[:6, :6].toarray()
    if np.linalg.eigvalsh(rigid_mass).min() <= 1e-12 * np.abs(rigid_mass).max():
        raise ValueError("the satellite has a rigid-body motion without inertia (body mass or "
                         f"inertia too small for its booms): rigid-body mass matrix {rigid_mass.tolist()}")
    return GeneralFiniteElementSystem(
        satellite=satellite, elements_per_boom=n, stiffness=stiffness, mass=mass,
        strain_operator=scipy.sparse.vstack(strains).tocsr(), boom_offsets=offsets,
        _booms=tuple(booms), _ties=tuple(ties))


# -- counting ------------------------------------------------------------------------
def count_below(system, omega):
    """Number of eigenvalues of (K, M) with omega_i < omega, rigid modes included.

    Sylvester's law of inertia: M is positive definite, so the count is the
    number of negative eigenvalues of ``K - omega^2 M``, read from the signs
    of the pivots of its symmetric sparse LU factorization (no row
    interchanges, so it is an ``L D L^T``); a dense eigvalsh if the
    factorization did interchange rows.

    Parameters
    ----------
    system : GeneralFiniteElementSystem
    omega : float
        Frequency (rad/s), >= 0.  The six rigid modes count below any
        omega > 0.

    Returns
    -------
    int
    """
    omega = positive_number("omega", omega, allow_zero=True, unit="rad/s")
    if omega == 0.0:
        return 0
    shifted = (system.stiffness - omega**2 * system.mass).tocsc()
    try:
        lu = scipy.sparse.linalg.splu(shifted, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                                      options=dict(SymmetricMode=True))
    except RuntimeError:                      # an exactly singular pivot: omega is an eigenvalue
        lu = None
    if lu is not None and np.array_equal(lu.perm_r, lu.perm_c):
        pivots = lu.U.diagonal()
        if np.all(np.isfinite(pivots)) and np.all(pivots != 0.0):
            return int(np.count_nonzero(pivots < 0.0))
    if system.size > _DENSE_MAXIMUM:
        raise RuntimeError(f"no symmetric factorization of K - omega^2 M at omega = {omega!r} rad/s "
                           f"(an eigenvalue there?) and {system.size} unknowns are too many for a "
                           "dense count: try a slightly different omega")
    return int(np.count_nonzero(np.linalg.eigvalsh(shifted.toarray()) < 0.0))


# -- solving --------------------------------------------------------------------------
def _shift(system):
    """A negative shift well below the lowest flexible eigenvalue (1/s^2).

    Each boom's lowest clamped-root eigenvalue is estimated on a 2-element
    mesh (an upper bound, within a few per cent); the lowest flexible
    eigenvalue of the free satellite is at least the lowest clamped one
    (the body's inertia made infinite only lowers the eigenvalues).
    """
    lowest = np.inf
    for boom in system._booms:
        k_full, m_full, _, elastic, _ = _boom_matrices(boom, 2)
        k = (elastic.T @ k_full @ elastic).toarray()
        m = (elastic.T @ m_full @ elastic).toarray()
        lowest = min(lowest, scipy.linalg.eigh(k, m, eigvals_only=True)[0])
    return -1e-2 * lowest


def _lowest_eigenpairs(system, k, sigma, attempt):
    """The k lowest eigenpairs of (K, M), unsorted order fixed to increasing."""
    if system.size <= _DENSE_LIMIT or k >= system.size - 1:
        values, vectors = scipy.linalg.eigh(system.stiffness.toarray(), system.mass.toarray(),
                                            subset_by_index=[0, min(k, system.size) - 1])
    else:
        v0 = np.random.default_rng(attempt).standard_normal(system.size)
        values, vectors = scipy.sparse.linalg.eigsh(
            system.stiffness.tocsc(), k=k, M=system.mass.tocsc(), sigma=sigma, which="LM",
            v0=v0, tol=1e-13)
    order = np.argsort(values)
    return values[order], vectors[:, order]


def _mass_normalized(system, vectors):
    kinetic = np.einsum("ik,ik->k", vectors, system.mass @ vectors)
    return vectors / np.sqrt(kinetic)


def _rigid_modes(system):
    """The six rigid motions, M-orthonormal: q_b = M_bb^(-1/2) e_j."""
    rigid_mass = system.mass[:6, :6].toarray()
    values, basis = np.linalg.eigh(rigid_mass)
    vectors = system.rigid_body_vectors()
    vectors[:6] = basis @ np.diag(values**-0.5) @ basis.T
    return vectors


def _remove_rigid(system, rigid, vectors):
    """Make `vectors` M-orthogonal to the M-orthonormal rigid modes."""
    return vectors - rigid @ (rigid.T @ (system.mass @ vectors))


def _complete(system, values, wanted):
    """Whether the computed spectrum holds every eigenvalue up to index `wanted`.

    Looks for a gap (wider than `_CLUSTER`) in the computed eigenvalues at or
    past `wanted`, and counts by inertia below its middle.
    """
    scale = max(values[-1], np.finfo(float).tiny)
    for j in range(max(wanted, RIGID_BODY_MODES + 1), values.size):
        low, high = values[j - 1], values[j]
        if high - low > _CLUSTER * max(abs(high), 1e-300) and high > 1e-12 * scale:
            middle = np.sqrt(max(low, 0.0) * high) if low > 0 else 0.5 * high
            return count_below(system, np.sqrt(middle)) == j
    return False


def solve_general_modes(system, count):
    """The lowest flexible modes and the rigid modes of an assembled system.

    Parameters
    ----------
    system : GeneralFiniteElementSystem
    count : int
        Number of flexible modes, 1 .. size - 6.

    Returns
    -------
    eigenvalues : ndarray, shape (count,)
        omega^2 (1/s^2), increasing: Ritz values with the cancellation-free
        strain energy.
    vectors : ndarray, shape (size, count)
        x^T M x = 1, M-orthogonal to each other and to the rigid modes.
    rigid_eigenvalues : ndarray, shape (6,)
        The six lowest eigenvalues returned by the solver (1/s^2): zero up to
        its round-off.
    rigid_vectors : ndarray, shape (size, 6)
        The exact rigid motions, M-orthonormal.

    Raises
    ------
    RuntimeError
        If the solver's six lowest modes are not the rigid ones, or modes
        were missed (inertia count) even after enlarging the search.
    """
    count = count_at_least("count", count, 1, "number of flexible modes; at most the "
                           "elastic unknowns", maximum=system.size - RIGID_BODY_MODES)
    wanted = count + RIGID_BODY_MODES
    sigma = _shift(system)
    k = min(wanted + max(6, wanted // 3), system.size)
    rigid = _rigid_modes(system)
    complete = False
    for attempt in range(4):
        values, vectors = _lowest_eigenpairs(system, k, sigma, attempt)
        complete = k == system.size or _complete(system, values, wanted)
        following = min(2 * k, system.size)
        if complete or (following >= system.size - 1 and system.size > _DENSE_MAXIMUM):
            break
        k = following                 # missed modes, or a cluster at the top: more vectors
    if not complete:
        raise RuntimeError(f"the eigen-solver missed modes below the {count}-th flexible one "
                           "(the inertia count disagrees, or no gap in the spectrum past it) even "
                           "with more spare vectors")

    lowest = _mass_normalized(system, vectors[:, :RIGID_BODY_MODES])
    outside = _remove_rigid(system, rigid, lowest)
    error = np.sqrt(np.einsum("ik,ik->k", outside, system.mass @ outside)).max()
    if error > 1e-6:
        raise ValueError("the six lowest finite-element modes are not the rigid-body modes "
                         f"(flexible part {error:.2g}): a flexible frequency too close to zero for "
                         f"the finite-element model of this satellite (its dimensions span too many "
                         f"decades for the mesh in double precision)")

    # Rayleigh-Ritz in the computed flexible subspace: cancellation-free
    # strain energy; keeps repeated frequencies with their multiplicity
    basis = _mass_normalized(system, _remove_rigid(system, rigid, vectors[:, RIGID_BODY_MODES:]))
    projected_mass = basis.T @ (system.mass @ basis)
    projected_stiffness = system.strain_energy(basis, basis)
    ritz_values, ritz = scipy.linalg.eigh(0.5 * (projected_stiffness + projected_stiffness.T),
                                          0.5 * (projected_mass + projected_mass.T))
    flexible = _mass_normalized(system, basis @ ritz[:, :count])
    # a deterministic sign: the largest body or boom component positive
    peak = flexible[np.argmax(np.abs(flexible), axis=0), np.arange(count)]
    flexible = flexible * np.where(peak < 0, -1.0, 1.0)
    return ritz_values[:count], flexible, values[:RIGID_BODY_MODES], rigid


@dataclass(frozen=True, eq=False)
class GeneralFiniteElementModes:
    """Lowest modes of the finite-element model of a general satellite.

    Arrays are read-only.

    Attributes
    ----------
    omega_rad_s : ndarray, shape (count,)
        Flexible natural frequencies (rad/s), increasing; a repeated
        frequency appears with its multiplicity.
    body : ndarray, shape (count, 6)
        Body 6-vector ``(X, Theta)`` of each mass-normalized mode (length or
        rad per sqrt(mass)), body axes.
    vectors : ndarray, shape (size, count)
        The modes on the free unknowns, ``V^T M V = I``, M-orthogonal to the
        rigid modes.  Read boom motions with
        ``system.boom_nodal_values(vectors, k)``.
    rigid_omega_rad_s : ndarray, shape (6,)
        Signed square roots of the six lowest eigenvalues from the solver,
        zero up to its round-off (rad/s).
    rigid_vectors : ndarray, shape (size, 6)
        The exact rigid motions, mass-orthonormal.
    system : GeneralFiniteElementSystem
    elements_per_boom : int
    """

    omega_rad_s: np.ndarray
    body: np.ndarray
    vectors: np.ndarray
    rigid_omega_rad_s: np.ndarray
    rigid_vectors: np.ndarray
    system: GeneralFiniteElementSystem
    elements_per_boom: int

    def __post_init__(self):
        for value in vars(self).values():
            if isinstance(value, np.ndarray):
                value.flags.writeable = False

    def __len__(self):
        return self.omega_rad_s.size

    def __repr__(self):
        return (f"<GeneralFiniteElementModes: {len(self)} flexible modes, "
                f"{self.system.boom_count} booms, {self.elements_per_boom} elements per boom>")


def general_finite_element_modes(satellite, count, elements_per_boom=100):
    """The lowest flexible modes of a general satellite by finite elements.

    Parameters
    ----------
    satellite : object
        A general satellite description (see `assemble_general_system`).
    count : int
        Number of flexible modes, 1 .. the number of elastic unknowns (about
        6 n per boom).  Only modes well below the mesh's resolution are
        accurate.
    elements_per_boom : int, default 100
        Equal elements on each boom, 1 .. `statespace.limits.MAX_ELEMENTS_PER_BOOM`.

    Returns
    -------
    GeneralFiniteElementModes

    Raises
    ------
    ValueError
        If `count` or `elements_per_boom` is not an integer in range, or the
        description is not valid.

    Notes
    -----
    The relative discretization error of a bending frequency is about
    ``(lambda h)^4 / 1440`` (h = L / n, lambda^4 = omega^2 rho / EI), from
    above; float64 round-off limits the lowest ones to about 1e-9..1e-7.
    """
    n = count_at_least("elements_per_boom", elements_per_boom, 1, "number of elements per boom",
                       maximum=MAX_ELEMENTS_PER_BOOM)
    count_at_least("count", count, 1, "number of flexible modes")
    system = assemble_general_system(satellite, n)
    values, vectors, rigid_values, rigid = solve_general_modes(system, count)
    return GeneralFiniteElementModes(
        omega_rad_s=np.sqrt(np.maximum(values, 0.0)),
        body=vectors[:RIGID_BODY_MODES].T + 0.0,
        vectors=vectors,
        rigid_omega_rad_s=np.sign(rigid_values) * np.sqrt(np.abs(rigid_values)),
        rigid_vectors=rigid,
        system=system,
        elements_per_boom=n)
