"""Exact zero-order hold: checks added for the mutants mutation testing left alive (docs/mutation.md).

Independent sources: the matrix exponential of the augmented block
[[A_j, b_j], [0, 0]] h in 40-digit mpmath (mpmath.expm, its own Pade /
Taylor algorithm), the defining expressions 1 - e^-a (1 + a) and
1 - sin(c)/c in 40-digit mpmath (no cancellation at that precision), the
w -> 0 limit of the block by hand ([[1, h], [0, 1]], [h^2/2, h]) and
python-control's own ``control.c2d`` and ``control.forced_response``.
"""

import warnings

import control
import mpmath
import numpy as np
import pytest

from statespace import Satellite, discretize, plant
from statespace.discretization import ModalStepper, _one_minus_exp_times_one_plus, _one_minus_sinc, zoh_blocks

DIGITS = 40


@mpmath.workdps(DIGITS)
def _mp_zoh(omega, zeta, dt):
    """exp([[0, 1, 0], [-w^2, -2 zeta w, 1], [0, 0, 0]] dt) in mpmath: (Phi, Gamma) as floats."""
    w, z, h = mpmath.mpf(omega), mpmath.mpf(zeta), mpmath.mpf(dt)
    m = mpmath.matrix([[0, 1, 0], [-w**2, -2 * z * w, 1], [0, 0, 0]]) * h
    e = mpmath.expm(m)
    phi = np.array([[float(e[0, 0]), float(e[0, 1])], [float(e[1, 0]), float(e[1, 1])]])
    return phi, np.array([float(e[0, 2]), float(e[1, 2])])


# (omega rad/s, zeta, dt s): c = w_d dt = 1 exactly, slow and fast modes, heavy and light damping,
# a = zeta w dt on both sides of the 0.1 switch of the series, w dt up to 40
BLOCKS = [(1.0, 0.0, 1.0), (2.0, 0.0, 0.5), (1e-4, 1e-3, 1.0), (0.3, 0.02, 0.01), (5.0, 1e-3, 0.7),
          (1.0, 0.5, 0.5), (1.0, 0.6, 1.0), (3.0, 0.9, 2.0), (10.0, 0.3, 4.0), (0.02, 0.05, 0.1)]


@pytest.mark.parametrize("omega, zeta, dt", BLOCKS)
def test_zoh_block_is_the_matrix_exponential(omega, zeta, dt):
    """Phi and Gamma of one block = mpmath.expm of the augmented matrix, each entry to 1e-13 of its size."""
    phi, gamma = zoh_blocks([omega], [zeta], dt)
    phi_ref, gamma_ref = _mp_zoh(omega, zeta, dt)
    np.testing.assert_allclose(phi[0], phi_ref, rtol=1e-13, atol=1e-300)
    np.testing.assert_allclose(gamma[0], gamma_ref, rtol=1e-13, atol=1e-300)


def test_zoh_blocks_several_blocks_in_order():
    """A rigid block and flexible ones in one call: each one its own matrix exponential, in order."""
    omega, zeta, dt = [0.0, 1.0, 0.0, 3.0, 0.5], [0.0, 0.0, 0.0, 0.9, 0.02], 0.8
    phi, gamma = zoh_blocks(omega, zeta, dt)
    assert phi.shape == (5, 2, 2) and gamma.shape == (5, 2)
    for j in range(5):
        phi_ref, gamma_ref = _mp_zoh(omega[j], zeta[j], dt)
        np.testing.assert_allclose(phi[j], phi_ref, rtol=1e-13, atol=1e-300)
        np.testing.assert_allclose(gamma[j], gamma_ref, rtol=1e-13, atol=1e-300)


def test_zoh_blocks_accepts_integer_frequencies():
    """omega given as Python ints (array_like): no integer overflow of w^2 (w = 4e9 rad/s, w^2 > 2^63)."""
    w = 4_000_000_000
    dt = 1e-10
    phi, gamma = zoh_blocks([w], [0], dt)
    phi_ref, gamma_ref = _mp_zoh(w, 0, dt)
    np.testing.assert_allclose(phi[0], phi_ref, rtol=1e-13)
    np.testing.assert_allclose(gamma[0], gamma_ref, rtol=1e-13)


def test_zoh_block_whose_phase_underflows_is_the_rigid_limit():
    """w = 1e-150 rad/s, dt = 1e-200 s: w_d dt underflows to 0; the block is [[1, dt], [0, 1]], Gamma = [0, dt]."""
    w, dt = 1e-150, 1e-200
    phi, gamma = zoh_blocks([w], [0.5], dt)
    np.testing.assert_array_equal(phi[0], [[1.0, dt], [-(w**2) * dt, 1.0]])
    np.testing.assert_array_equal(gamma[0], [dt**2 / 2, dt])
    phi_ref, gamma_ref = _mp_zoh(w, 0.5, dt)
    np.testing.assert_allclose(phi[0], phi_ref, rtol=1e-15, atol=0)
    np.testing.assert_allclose(gamma[0], gamma_ref, rtol=1e-15, atol=0)


@pytest.mark.parametrize("omega, zeta, dt", [([1e200], [0.5], 1e200), ([1e200], [0.0], 1e200),
                                             ([0.0, 1.0], [0.0, 1e-3], 1e300)])
def test_an_overflowing_step_is_one_value_error_and_no_warning(omega, zeta, dt):
    """The documented refusal of an absurd dt: ValueError, without floating-point warnings on the way."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match="too long: the exact step overflows"):
            zoh_blocks(omega, zeta, dt)


A_GRID = [1e-8, 1e-6, 1e-4, 1e-3, 0.01, 0.03, 0.05, 0.08, 0.0999, 0.1, 0.1000001, 0.2, 0.5, 1.0, 1.09, 3.0, 20.0]


@pytest.mark.parametrize("a", A_GRID)
def test_one_minus_exp_times_one_plus_against_mpmath(a):
    """1 - e^-a (1 + a) against its 40-digit value.

    1e-14 outside [0.01, 0.1); inside, 1e-9: the series used there
    stops at a^7 and is off by up to 3.7e-10 just below a = 0.1 (reported,
    docs/mutation.md: the code is not changed by the mutation work).
    """
    with mpmath.workdps(DIGITS):
        exact = float(1 - mpmath.exp(-mpmath.mpf(a)) * (1 + mpmath.mpf(a)))
    tolerance = 1e-9 if 0.01 <= a < 0.1 else 1e-14
    assert _one_minus_exp_times_one_plus(np.array([a]))[0] == pytest.approx(exact, rel=tolerance, abs=0)


@pytest.mark.parametrize("c", [1e-8, 1e-6, 1e-4, 1e-3, 0.01, 0.05, 0.0999, -0.0999, 0.1, 0.2, 1.0, -2.0, 7.0])
def test_one_minus_sinc_against_mpmath(c):
    """1 - sin(c)/c against its 40-digit value, to 2e-15 (3e-14 at |c| >= 0.1, where 1 - sin(c)/c is direct)."""
    with mpmath.workdps(DIGITS):
        exact = float(1 - mpmath.sin(mpmath.mpf(c)) / mpmath.mpf(c))
    tolerance = 3e-14 if abs(c) >= 0.1 else 2e-15
    assert _one_minus_sinc(np.array([c]))[0] == pytest.approx(exact, rel=tolerance, abs=0)


def test_one_minus_sinc_at_zero_is_zero_without_a_division_by_zero():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert _one_minus_sinc(np.array([0.0, 1e-300]))[0] == 0.0
        assert _one_minus_exp_times_one_plus(np.array([0.0]))[0] == 0.0


@pytest.fixture(scope="module")
def g():
    return plant(Satellite.ats_d(), modes=4, zeta=0.05, name="g")


def test_discretize_names_the_discrete_system(g):
    gd = discretize(g, 0.2)
    assert gd.name == "g_discrete"
    assert gd.dt == 0.2
    assert gd.input_labels == g.input_labels and gd.output_labels == g.output_labels
    assert gd.state_labels == g.state_labels


def test_discretize_refuses_an_input_on_a_position_state(g):
    """The modal form has B only on the velocity rows; a B on a position row is refused by name."""
    b = np.array(g.B)
    b[2, 0] = 1.0
    bad = control.ss(g.A, b, g.C, g.D)
    with pytest.raises(ValueError, match=r"^B must act on the velocity states only \(the plant's modal form\)$"):
        discretize(bad, 0.2)


def test_a_new_stepper_starts_at_rest(g):
    """From rest, the first steps equal control.forced_response of control.c2d(g) from x0 = 0."""
    dt = 0.3
    stepper = ModalStepper(g, dt)
    np.testing.assert_array_equal(stepper.state, np.zeros(g.nstates))
    np.testing.assert_array_equal(stepper.output(), np.zeros(g.noutputs))
    reference = control.c2d(g, dt, "zoh")
    u = np.array([[1.0, 0.0, -0.5], [0.2, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]]).T
    y_ref = control.forced_response(reference, U=u).outputs
    y = []
    for k in range(u.shape[1]):
        y.append(stepper.output())
        stepper.step(u[:, k])
    y = np.array(y).T
    np.testing.assert_allclose(y, y_ref, rtol=1e-12, atol=1e-12 * np.abs(y_ref).max())
