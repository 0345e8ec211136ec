"""Margins of the sampled loop against independent references.

- the sampled plant against the rigid body's zero-order-hold transfer by
  hand, T^2 (z + 1) / (2 J (z - 1)^2), and against a dense solve of the
  discretized plant, (zI - Ad)^-1 Bd;
- the margins of a low-order loop against python-control's own
  `stability_margins` (reliable there: a rigid body and a PD);
- the sample time at which the eigenvalues of the discrete closed loop
  leave the unit circle (found by bisection on the eigenvalues alone) is
  where the frequency response's margins go to zero and |S| blows up.
"""

import control
import numpy as np
import pytest

from controllers.attitude import discrete_controller, pd_controller
from statespace import Satellite, discretize, plant
from statespace.plant import truncate
from statespace.sampled_loop import (_sampled_stable, analyze_sampled_loop, sampled_frequency_grid,
                                     sampled_frequency_response)

ATS_D = Satellite.ats_d()
J = ATS_D.total_inertia


@pytest.fixture(scope="module")
def ats_d_plant():
    return plant(ATS_D, modes=6)


def test_rigid_body_sampled_by_hand():
    g = plant(ATS_D, modes=0)
    dt = 0.7
    omega = np.array([1e-4, 1e-2, 0.5, 2.0, np.pi / dt])
    z = np.exp(1j * omega * dt)
    hand = dt**2 * (z + 1) / (2 * J * (z - 1)**2)
    np.testing.assert_allclose(sampled_frequency_response(g, dt, omega), hand, rtol=1e-12)


@pytest.mark.parametrize("dt", [0.05, 0.5, 7.0])
def test_sampled_plant_against_a_dense_solve(ats_d_plant, dt):
    d = discretize(ats_d_plant, dt)
    o, i = d.output_labels.index("root_moment_1"), d.input_labels.index("thruster")
    omega = np.geomspace(1e-3, np.pi / dt, 9)
    dense = [d.C[o] @ np.linalg.solve(np.exp(1j * w * dt) * np.eye(d.nstates) - d.A, d.B[:, i]) for w in omega]
    exact = sampled_frequency_response(ats_d_plant, dt, omega, "root_moment_1", "thruster")
    np.testing.assert_allclose(exact, dense, rtol=1e-9)


def test_low_order_margins_equal_python_control():
    g = plant(ATS_D, modes=0)
    dt = 2.0
    k = discrete_controller(pd_controller(J, 0.05), dt)
    ours = analyze_sampled_loop(g, k, low=1e-4)
    rigid = control.tf([dt**2, dt**2], [2 * J, -4 * J, 2 * J], dt)
    gm, pm, _, wpc, wgc, _ = control.stability_margins(rigid * k)
    assert ours.closed_loop_stable
    assert ours.phase_margin_deg == pytest.approx(pm, rel=1e-7)
    assert ours.gain_crossovers[0].omega_rad_s == pytest.approx(wgc, rel=1e-7)
    assert ours.gain_margin_db == pytest.approx(20 * np.log10(gm), rel=1e-6)
    assert ours.phase_crossovers[0].omega_rad_s == pytest.approx(wpc, rel=1e-7)


def test_the_margins_vanish_where_the_eigenvalues_leave_the_unit_circle(ats_d_plant):
    pair = ats_d_plant["attitude", "torque"]

    def controller(dt):
        return discrete_controller(pd_controller(J, 0.002), dt)

    lo, hi = 0.1, 1.0
    assert _sampled_stable(pair, controller(lo), lo, 1) and not _sampled_stable(pair, controller(hi), hi, 1)
    for _ in range(45):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _sampled_stable(pair, controller(mid), mid, 1) else (lo, mid)
    at_boundary = analyze_sampled_loop(ats_d_plant, controller(lo), delay_steps=1)
    assert at_boundary.sensitivity_peak > 1e5
    assert abs(at_boundary.phase_margin_deg) < 1e-6 or abs(at_boundary.gain_margin_db) < 1e-6
    # away from it the margins are finite and the verdicts differ on either side
    inside = analyze_sampled_loop(ats_d_plant, controller(0.9 * lo), delay_steps=1)
    outside = analyze_sampled_loop(ats_d_plant, controller(1.1 * lo), delay_steps=1)
    assert inside.closed_loop_stable and not outside.closed_loop_stable
    assert inside.sensitivity_peak < 1e3


def test_a_mode_above_nyquist_folds_into_the_band(ats_d_plant):
    dt = 10.0                                  # Nyquist 0.314 rad/s: modes 5 and 6 lie above it
    w_n = np.sqrt(-np.asarray(ats_d_plant.A)[1::2, 0::2].diagonal())
    o, i = ats_d_plant.output_labels.index("attitude"), ats_d_plant.input_labels.index("torque")
    coupled = np.abs(ats_d_plant.C[o, 0::2] * ats_d_plant.B[1::2, i]) > 0     # the antisymmetric modes
    above = w_n[coupled & (w_n > np.pi / dt)]
    assert above.size
    grid = sampled_frequency_grid(ats_d_plant, dt)
    period = 2 * np.pi / dt
    below = truncate(ats_d_plant, int(np.count_nonzero(w_n[2:] <= np.pi / dt)))
    for w in above:
        folded = min(w % period, period - w % period)
        near = [folded - 20 * 1e-3 * w, folded]          # 20 half-power widths (zeta w) away, and on it
        # what the modes above Nyquist add: a resonance peak at the folded frequency
        added = np.abs(sampled_frequency_response(ats_d_plant, dt, near) - sampled_frequency_response(below, dt, near))
        assert added[1] > 10 * added[0]
        assert np.min(np.abs(grid - folded)) < 1e-3 * folded


@pytest.mark.parametrize("call, message", [
    (lambda g: analyze_sampled_loop(g, pd_controller(J, 0.002)), "discrete-time SISO"),
    (lambda g: analyze_sampled_loop(g, discrete_controller(pd_controller(J, 0.002), 0.1), delay_steps=-1),
     "delay_steps"),
    (lambda g: analyze_sampled_loop(g, discrete_controller(pd_controller(J, 0.002), 0.1), omega=[1.0, 40.0]),
     "pi / dt"),
    (lambda g: sampled_frequency_response(g, 0.0, [1.0]), "dt"),
])
def test_bad_input_is_a_named_error(ats_d_plant, call, message):
    with pytest.raises(ValueError, match=message):
        call(ats_d_plant)


def test_the_default_grid_is_widened_to_hold_a_slow_or_fast_controllers_crossover():
    """Below the first mode (a slow PD) and above the last (a fast one, whose crossover the hub's own
    inertia sets): each crossover found where 1 = |K(jw)| / (J w^2), J the total inertia below the
    modes and the hub's above them (the body alone moves at high frequency), to 1e-3."""
    from scipy.optimize import brentq
    from controllers.attitude import discrete_controller, pd_controller
    from statespace import Satellite, analyze_loop, analyze_sampled_loop, plant
    sat = Satellite.ats_d()
    g = plant(sat, 6, 1e-3)
    for bandwidth, inertia in ((1e-4, sat.total_inertia), (14.0, None)):
        k = pd_controller(sat.total_inertia, bandwidth)
        analysis = analyze_loop(g, k)
        w_c = analysis.gain_crossovers[0 if inertia else -1].omega_rad_s
        if inertia is None:
            # above every mode torque -> attitude is 1 / (J_hf s^2), J_hf from the plant's own residues
            inertia = 1 / float(np.sum(np.asarray(g.C)[0, 0::2] * np.asarray(g.B)[1::2, 0]))
        gain = lambda w: abs(complex(np.asarray(k(1j * w)).ravel()[0])) / (inertia * w**2) - 1
        assert w_c == pytest.approx(brentq(gain, w_c / 3, w_c * 3), rel=1e-3)
    sampled = analyze_sampled_loop(g, discrete_controller(pd_controller(sat.total_inertia, 1e-4), 0.5))
    assert sampled.gain_crossovers and sampled.gain_crossovers[0].omega_rad_s < 1e-3
