"""Limiting cases of Frisch (1968) Figure 8, against the classical beam equations.

Each limiting case of the double-beam system is one uniform beam with
textbook end conditions; its characteristic equation (e.g. Blevins, Formulas
for Natural Frequency and Mode Shape, Table 8-1) is solved here
independently with `scipy.optimize.brentq` and compared with the exact
solver to 1e-9.  The Figure 8 table values are checked to their 3 printed
decimals.
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from statespace import Satellite, natural_modes
from statespace.frequency_equation import BoomBoundary, family_roots

INF = math.inf


def classical_roots(equation, count, start=1e-3, step=0.05):
    """Roots of a characteristic equation by scanning for sign changes and brentq."""
    roots, x = [], start
    f_prev = equation(x)
    while len(roots) < count:
        x_next = x + step
        f_next = equation(x_next)
        if f_prev * f_next < 0 and abs(f_prev - f_next) < 10:   # not a tan() pole
            roots.append(brentq(equation, x, x_next, xtol=1e-15, rtol=1e-15))
        x, f_prev = x_next, f_next
    return np.array(roots)


# (root/tip, boundary, characteristic equation in beta, Figure 8 values of the
# flexible roots, large-m formula of Figure 8 for flexible root number k)
CASES = [
    ("guided/free", BoomBoundary("symmetric", 0.0, 0.0),
     lambda b: math.tan(b) + math.tanh(b), [2.365, 5.498], lambda k: (4 * k - 1) * math.pi / 4),
    ("guided/hinged", BoomBoundary("symmetric", INF, 0.0),
     lambda b: math.cos(b), [1.571, 4.712, 7.854], lambda k: (2 * k - 1) * math.pi / 2),
    ("hinged/free", BoomBoundary("antisymmetric", 0.0, root_inertia_ratio=0.0, radius_ratio=0.0),
     lambda b: math.tan(b) - math.tanh(b), [3.927, 7.069], lambda k: (4 * k + 1) * math.pi / 4),
    ("hinged/hinged", BoomBoundary("antisymmetric", INF, root_inertia_ratio=0.0, radius_ratio=0.0),
     lambda b: math.sin(b), [3.142, 6.283, 9.425], lambda k: k * math.pi),
    # cos b cosh b = -1, divided by cosh b
    ("clamped/free", BoomBoundary("symmetric", 0.0, INF),
     lambda b: math.cos(b) + 1 / math.cosh(b), [1.875, 4.694, 7.855], lambda k: (2 * k - 1) * math.pi / 2),
    ("clamped/hinged", BoomBoundary("symmetric", INF, INF),
     lambda b: math.tan(b) - math.tanh(b), [3.927, 7.069, 10.210], lambda k: (4 * k + 1) * math.pi / 4),
]


@pytest.mark.parametrize("name, boundary, equation, figure8, asymptote", CASES, ids=[c[0] for c in CASES])
def test_limiting_case_against_classical_equation(name, boundary, equation, figure8, asymptote):
    exact = family_roots(boundary, count=8)
    reference = classical_roots(equation, 8)
    np.testing.assert_allclose(exact, reference, rtol=1e-9)
    np.testing.assert_allclose(exact[:len(figure8)], figure8, atol=6e-4)
    # far up the spectrum the large-m formula is exact to exp(-beta)
    k = np.arange(95, 101)
    np.testing.assert_allclose(family_roots(boundary, count=100)[94:], asymptote(k), rtol=1e-12)


def test_clamped_root_antisymmetric_is_clamped_free():
    # Is -> infinity clamps the antisymmetric root too (Frisch Figure 8)
    anti = family_roots(BoomBoundary("antisymmetric", 0.0, root_inertia_ratio=INF, radius_ratio=0.3), count=6)
    sym = family_roots(BoomBoundary("symmetric", 0.0, INF), count=6)
    np.testing.assert_allclose(anti, sym, rtol=1e-12)


def test_free_free_beam_through_the_satellite_api():
    """No body, no tips: one free-free beam of length 2 L0 (Blevins: cos b cosh b = 1).

    Its symmetric modes are the guided/free roots and its antisymmetric ones
    the hinged/free roots of one half; in terms of the whole beam,
    b = 2 lambda L0.
    """
    sat = Satellite(body_mass=0.0, body_inertia=0.0, body_radius=0.0, boom_length=10.0,
                    boom_mass_per_length=2.0, boom_bending_stiffness=300.0, tip_mass=0.0)
    modes = natural_modes(sat, 8)
    whole = classical_roots(lambda b: math.cos(b) - 1 / math.cosh(b), 8, start=1.0)
    np.testing.assert_allclose(2 * modes.lambda_L0, whole, rtol=1e-9)
    assert list(modes.family) == ["symmetric", "antisymmetric"] * 4
    omega = (whole / 20.0)**2 * math.sqrt(300.0 / 2.0)
    np.testing.assert_allclose(modes.omega_rad_s, omega, rtol=1e-9)
