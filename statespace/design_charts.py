"""The paper's design charts (Frisch 1968, Figures 3-7), from the exact equations.

Each boundary row of the frequency equation is linear in the mass ratio it
carries, so for a given lambda*L0 the ratio that makes it a root follows
from two determinants: with the tip row T = T0 + mu_T T1,

    det[..., T0 + mu_T T1] = 0   =>   mu_T = -det[..., T0] / det[..., T1],

and likewise for the body inertia in the antisymmetric root row.  A chart
is that ratio plotted against lambda*L0; where it is negative there is no
root for any positive ratio.
"""

__all__ = ["tip_to_boom_mass_at_root", "body_to_boom_pair_inertia_at_root"]

import numpy as np

from .frequency_equation import BoomBoundary, boundary_matrix


def _linear_solution(beta, row, zero_ratio, unit_ratio):
    """The ratio r with det M(beta; r) = 0, where `row` of M is affine in r.

    `zero_ratio` and `unit_ratio` are the boundaries with r = 0 and r = 1.
    """
    beta = np.asarray(beta, float)
    base = boundary_matrix(beta, zero_ratio, normalize=False)
    slope = boundary_matrix(beta, unit_ratio, normalize=False) - base
    with_base, with_slope = base.copy(), base.copy()
    with_slope[..., row, :] = slope[..., row, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        return -np.linalg.det(with_base) / np.linalg.det(with_slope)


def tip_to_boom_mass_at_root(beta, family, body_to_boom_mass=0.0, body_to_boom_pair_inertia=0.0,
                             radius_ratio=0.0):
    """WT/WB for which lambda*L0 = `beta` is a root (Figures 3, 6, 7).

    Parameters
    ----------
    beta : array_like
        lambda * L0.
    family : {"symmetric", "antisymmetric"}
    body_to_boom_mass : float
        Ws/WB (symmetric family); may be inf (clamped root).
    body_to_boom_pair_inertia : float
        Is/IB (antisymmetric family); may be inf.
    radius_ratio : float
        R* (antisymmetric family).

    Returns
    -------
    ndarray
        WT/WB; negative or non-finite where no positive tip mass gives that root.
    """
    def boundary(tip):
        return BoomBoundary(family, tip, 0.5 * body_to_boom_mass,
                            body_to_boom_pair_inertia / 3.0, radius_ratio)
    return _linear_solution(beta, 3, boundary(0.0), boundary(1.0))


def body_to_boom_pair_inertia_at_root(beta, tip_to_boom_mass, radius_ratio):
    """Is/IB for which lambda*L0 = `beta` is an antisymmetric root (Figures 4, 5).

    `tip_to_boom_mass` = inf pins the tip (Figure 4); 0 frees it (Figure 5).
    """
    def boundary(inertia_ratio):
        return BoomBoundary("antisymmetric", tip_to_boom_mass, 0.0, inertia_ratio / 3.0, radius_ratio)
    return _linear_solution(beta, 1, boundary(0.0), boundary(1.0))
