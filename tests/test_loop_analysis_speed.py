"""The vectorized refinements of `statespace.loop_analysis` against the scalar scipy routines they replace.

`analyze_loop` refines every crossover of one kind together (`brentq_all`,
scipy's brentq step for step, the loop evaluated once per round for all
brackets) and both sensitivity peaks together (`_bounded_minimum`, scipy's
bounded minimize_scalar step for step).  Given the same function values,
the results must be scipy's bit for bit; the plant and controller
evaluators must agree with `evaluate` and python-control to rounding, and
the closed-loop matrix must be python-control's entry for entry.
"""

import numpy as np
import control
import pytest
from scipy.optimize import brentq, minimize_scalar

from controllers.attitude import pd_controller
from statespace import Satellite, analyze_loop, plant
from statespace.frequency_response import _modal_data, brentq_all, evaluate, in_lockstep, siso_evaluator
from statespace.loop_analysis import _bounded_minimum, _closed_loop_matrix, _coupled_blocks, _response_of

FUNCTIONS = [
    lambda x: np.log(np.abs(np.sin(3 * x) + 0.3 * np.cos(17 * x) + 1.2)) - 0.1,
    lambda x: x**3 - 2 * x - 5,
    lambda x: np.tanh(40 * (x - 0.3)) + 0.01 * x,
    lambda x: np.floor(x * 4) - 3.0,                 # exact zeros, flat steps
    lambda x: np.clip(x - 0.33, -0.1, 0.1),          # equal values at distinct x
    lambda x: np.sign(x - 0.7) * np.abs(x - 0.7)**0.2,
]


@pytest.mark.parametrize("f", FUNCTIONS)
@pytest.mark.parametrize("xtol", [1e-14, 1e-6])
def test_brentq_all_is_brentq_bit_for_bit(f, xtol):
    grid = np.linspace(-3, 8, 997)
    values = f(grid)
    k = np.flatnonzero(np.sign(values[:-1]) != np.sign(values[1:]))
    wide_a, wide_b = np.array([-3.0, 0.1, 0.25]), np.array([8.0, 1.9, 0.75])
    wide = np.sign(f(wide_a)) != np.sign(f(wide_b))
    a = np.concatenate([grid[k], wide_a[wide]])
    b = np.concatenate([grid[k + 1], wide_b[wide]])
    expected = [brentq(f, lo, hi, xtol=xtol) for lo, hi in zip(a, b)]
    np.testing.assert_array_equal(brentq_all(f, a, b, f(a), f(b), xtol), expected)


def test_brentq_all_fails_as_brentq():
    with pytest.raises(ValueError, match="different signs"):
        brentq_all(lambda x: x - 5, [0.0], [1.0], [-5.0], [-4.0], 1e-12)
    with pytest.raises(ValueError, match="NaN"):
        brentq_all(lambda x: np.full_like(x, np.nan), [0.0], [1.0], [-1.0], [1.0], 1e-12)
    with pytest.raises(RuntimeError, match="Failed to converge"):
        # (x - 1)^3 is so flat at its root that brentq too runs out of its 100 steps on (-2, 3)
        brentq_all(lambda x: (x - 1.0)**3, [-2.0], [3.0], [-27.0], [8.0], 1e-14)
    assert brentq_all(lambda x: x, [], [], [], [], 1e-12).shape == (0,)


def test_bounded_minimum_is_minimize_scalar_bit_for_bit():
    rng = np.random.default_rng(3)
    functions = [lambda x: -1 / np.abs(1 + 0.9 * np.exp(1j * x) / (1 + 0.1j * x)), lambda x: (x - 0.3)**2 * np.cos(x),
                 lambda x: np.abs(x - 1.1), lambda x: np.sin(5 * x) + 0.01 * x]
    for f in functions:
        problems = []
        for _ in range(10):
            lo = np.float64(rng.uniform(-3, 2))
            problems.append((lo, lo + rng.uniform(1e-6, 3), 10.0**rng.uniform(-14, -3) * abs(lo)))
        found = in_lockstep([_bounded_minimum(*p) for p in problems], lambda x, which: f(x))
        for (lo, hi, xatol), (x, fun) in zip(problems, found):
            expected = minimize_scalar(lambda x: f(np.atleast_1d(x))[0], bounds=(lo, hi), method="bounded",
                                       options={"xatol": xatol})
            assert (x, fun) == (expected.x, expected.fun)


@pytest.fixture(scope="module")
def ats_d():
    satellite = Satellite.ats_d()
    return plant(satellite, 20, 1e-3), pd_controller(satellite.total_inertia, 0.003), satellite


def test_controller_response_is_python_controls(ats_d):
    _, k, satellite = ats_d
    s = 1j * np.geomspace(1e-5, 1e2, 500)
    notched = pd_controller(satellite.total_inertia, 0.01, rolloff_rad_s=0.5)
    for controller in (k, notched):
        np.testing.assert_array_equal(_response_of(controller)(s), controller(s))
    state_space = control.ss(k)
    np.testing.assert_array_equal(_response_of(state_space)(s), state_space(s))


def test_pair_evaluator_is_evaluate_to_rounding(ats_d):
    g, _, _ = ats_d
    w = np.geomspace(1e-4, 1e3, 3000)
    for pair in (g["attitude", "torque"], g[g.output_labels[-1], "torque"]):
        expected = evaluate(pair, w)[0, 0]
        # relative to the largest term of the modal sum (values can cancel near anti-resonances)
        scale = np.abs(evaluate(pair, w)[0, 0]).max()
        np.testing.assert_allclose(siso_evaluator(_modal_data(pair))(w), expected, rtol=1e-12, atol=1e-13 * scale)


def test_closed_loop_matrix_is_python_controls(ats_d):
    g, k, satellite = ats_d
    pair = g["attitude", "torque"]
    for controller in (k, pd_controller(satellite.total_inertia, 0.01, rolloff_rad_s=0.5), control.ss(k)):
        expected = control.ss(control.feedback(_coupled_blocks(pair) * controller, 1)).A
        np.testing.assert_array_equal(_closed_loop_matrix(pair, controller), expected)


def test_paper_loop_unchanged(ats_d):
    """ATS-D, 20 modes, zeta 1e-3, 0.003 rad/s: the margins recorded before the refinements were vectorized."""
    g, k, _ = ats_d
    a = analyze_loop(g, k)
    assert len(a.gain_crossovers) == 7 and not a.phase_crossovers and a.closed_loop_stable
    assert a.phase_margin_deg == pytest.approx(6.117702475021673, rel=1e-10)
