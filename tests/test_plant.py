"""The damped state-space plant, its exact discretization, frequency response and loop analysis.

No expected value comes from the code under test.  Independent sources, cited
at each test:

- Table 1 of Frisch (1968) (shared/docs/model.md), turned into total mass and
  inertia by hand: rigid-body asymptotes, the inertia-relief static moment;
- the exact root solver applied to a *different* boundary problem, one boom
  clamped at the root with its tip mass (`family_roots` with an infinite root
  mass): the zeros of the collocated torque -> attitude (and force ->
  translation) pairs are the natural frequencies with the body held still;
- closed forms: the undamped rational function in w^2 of a collocated modal
  sum, the isolated-mode resonance r_n / (2 zeta w_n^2), the rigid PD loop's
  crossover and phase margin, the undamped harmonic oscillator;
- python-control's own algorithms: `frequency_response` (state-space
  evaluation), `c2d` (matrix exponential), `stability_margins`,
  `interconnect`, `feedback`, `forced_response`, `bode_plot`;
- numpy linear algebra: eigenvalues of A, a hand-stepped discrete loop, a
  hand-built closed loop.
"""

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import control
import matplotlib
import numpy as np
import pytest

from controllers.attitude import pd_controller
from statespace import Satellite, discretize, frequency_grid, frequency_response, natural_modes, plant
from statespace.convergence import modes_needed, truncation_error
from statespace.frequency_equation import BoomBoundary, family_roots
from statespace.frequency_response import anti_resonances
from statespace.loop_analysis import analyze_loop

ROOT = Path(__file__).resolve().parents[1]

# ---------------------------------------------------------------------------
# Table 1 of Frisch (1968), by hand (US units: slug, ft, lb, s)
G0 = 9.80665 / 0.3048            # standard gravity, ft/s^2
RHO = 0.8125e-3                  # slug/ft
EI = 26.0                        # lb ft^2
L0 = 123.5                       # ft
R = 2.0                          # ft
M_TIP = 16.0 / G0                # slug
M_BODY = 641.4 / G0              # slug
I_BODY = 76.9                    # slug ft^2

TOTAL_MASS = M_BODY + 2 * (RHO * L0 + M_TIP)
TOTAL_INERTIA = I_BODY + 2 * RHO * ((R + L0)**3 - R**3) / 3 + 2 * M_TIP * (R + L0)**2
FREQUENCY_SCALE = math.sqrt(EI / RHO) / L0**2     # w = (lambda L0)^2 * this
ZETA = 1e-3


def clamped_boom_frequencies(count):
    """Natural frequencies (rad/s) of one boom clamped at the root, with its tip mass.

    A different boundary problem from the satellite's: the body held still.
    """
    boundary = BoomBoundary("symmetric", M_TIP / (RHO * L0), math.inf)
    return family_roots(boundary, count=count)**2 * FREQUENCY_SCALE


def pair(system, output, input):
    return system[system.output_labels.index(output), system.input_labels.index(input)]


def control_response(system, omega):
    """python-control's own evaluation of C (j w I - A)^-1 B + D."""
    return np.asarray(control.frequency_response(system, omega).frdata)


def hand_response(a, b, c, d, omega):
    """C (j w I - A)^-1 B + D by dense numpy solves, shape (outputs, inputs, len(omega))."""
    a, b, c, d = (np.asarray(x, float) for x in (a, b, c, d))
    n = a.shape[0]
    out = np.empty((c.shape[0], b.shape[1], len(omega)), complex)
    for k, w in enumerate(omega):
        out[:, :, k] = c @ np.linalg.solve(1j * w * np.eye(n) - a, b) + d
    return out


@pytest.fixture(scope="module")
def sat():
    return Satellite.ats_d()


@pytest.fixture(scope="module")
def modes20(sat):
    return natural_modes(sat, 20)


@pytest.fixture(scope="module")
def plant20(sat):
    return plant(sat, modes=20, zeta=ZETA)


def test_hand_totals_describe_the_same_satellite(sat):
    """Guard: the hand-computed Table 1 totals are those of Satellite.ats_d()."""
    assert sat.total_mass == pytest.approx(TOTAL_MASS, rel=1e-14)
    assert sat.total_inertia == pytest.approx(TOTAL_INERTIA, rel=1e-14)
    assert sat.frequency_scale == pytest.approx(FREQUENCY_SCALE, rel=1e-14)


# ---------------------------------------------------------------------------
# 1. rigid-body asymptotes

@pytest.mark.parametrize("output, input, rigid", [("attitude", "torque", TOTAL_INERTIA),
                                                   ("translation", "force", TOTAL_MASS)])
def test_rigid_body_asymptote(plant20, output, input, rigid):
    """G(j w) -> -1/(J w^2) (torque -> attitude) and -1/(M w^2) (force -> translation).

    Source: Table 1 totals by hand.  The flexible modes change G by the
    relative amount w^2 sum_k (1/z_k^2 - 1/p_k^2) (see the next test), about
    (w / z_1)^2 = 1.3e-6 at w = 1e-5 rad/s (z_1 = 8.9e-3 rad/s, the first
    clamped-boom frequency), so the 1e-6 check is made at w <= 1e-6 rad/s
    where that term is <= 1.3e-8.
    """
    w = np.geomspace(1e-7, 1e-6, 7)
    g = frequency_response(pair(plant20, output, input), w).frdata[0, 0]
    np.testing.assert_allclose(g * (-rigid * w**2), 1.0, rtol=1e-6, atol=0)


@pytest.mark.parametrize("output, input, rigid, family", [
    ("attitude", "torque", TOTAL_INERTIA, "antisymmetric"),
    ("translation", "force", TOTAL_MASS, "symmetric")])
def test_first_flexible_correction_to_the_rigid_asymptote(plant20, modes20, output, input, rigid, family):
    """-J w^2 G(w) - 1 = -w^2 sum_k (1/z_k^2 - 1/p_k^2) + O(w^4).

    Source: closed form.  For a collocated modal sum with one rigid term,
    -J w^2 G is a rational function of w^2 equal to 1 at w = 0, with the
    pair's zeros z_k^2 and poles p_k^2: prod(1 - w^2/z_k^2) / prod(1 - w^2/p_k^2).
    The zeros are the clamped-boom frequencies (body held still, the same
    problem for both families); the poles are the family's natural
    frequencies.  The O(w^4) rest is below 1.1e-3 of the correction for
    w <= 3e-4 rad/s.
    """
    w = np.geomspace(1e-5, 3e-4, 9)
    poles = modes20.omega_rad_s[modes20.family == family]
    zeros = clamped_boom_frequencies(poles.size)
    g = frequency_response(pair(plant20, output, input), w).frdata[0, 0]
    deviation = (-rigid * w**2 * g - 1).real
    expected = -w**2 * np.sum(1 / zeros**2 - 1 / poles**2)
    np.testing.assert_allclose(deviation, expected, rtol=2e-3, atol=0)


# ---------------------------------------------------------------------------
# 2. poles

def test_poles_are_the_damped_natural_frequencies(plant20, modes20):
    """eig(A): -zeta w_n +- j w_n sqrt(1 - zeta^2), and four rigid-body zeros.

    Source: numpy eigenvalues of A against natural_modes (the exact roots,
    validated in test_modes.py) and the damped-oscillator closed form.
    """
    eig = np.linalg.eigvals(np.asarray(plant20.A))
    rigid = eig[np.argsort(np.abs(eig))[:4]]
    assert np.all(np.abs(rigid) < 1e-12)
    upper = eig[eig.imag > 0]
    upper = upper[np.argsort(upper.imag)]
    w = modes20.omega_rad_s
    assert upper.size == w.size
    np.testing.assert_allclose(upper.imag / math.sqrt(1 - ZETA**2), w, rtol=1e-10)
    np.testing.assert_allclose(upper.real, -ZETA * w, rtol=1e-10)


# ---------------------------------------------------------------------------
# 3. zeros of torque -> attitude

def test_zeros_are_clamped_boom_frequencies(sat):
    """Anti-resonances of torque -> attitude = frequencies of one boom clamped at the root.

    Source: the exact root solver on the clamped-root boundary problem.
    Accuracy reached (first 8 zeros, worst relative error, ATS-D, zeta 1e-3):
    N =  20: 1.3e-7 (2.4e-8 with static correction)
    N =  50: 3.9e-10 (1.7e-12 with)
    N = 100: 7.5e-12 (2e-15 with)
    N = 200: 1.8e-13 (7e-16 with)
    so 1e-8 is met from N = 50 on; the converged plant here meets 1e-12.
    """
    g = plant(sat, modes=200, zeta=ZETA, static_correction=True)
    zeros = anti_resonances(g, "attitude", "torque")
    assert zeros.size == 100                      # one per antisymmetric mode
    exact = clamped_boom_frequencies(10)
    np.testing.assert_allclose(zeros[:10], exact, rtol=1e-12)


@pytest.mark.parametrize("modes, static_correction, tolerance", [
    (20, False, 3e-7), (20, True, 5e-8), (50, False, 1e-9), (50, True, 1e-11), (100, False, 2e-11)])
def test_zeros_converge_with_modes(sat, modes, static_correction, tolerance):
    """The truncated plant's zeros approach the clamped-boom frequencies (table above)."""
    g = plant(sat, modes=modes, zeta=ZETA, static_correction=static_correction)
    zeros = anti_resonances(g, "attitude", "torque")[:8]
    error = np.abs(zeros / clamped_boom_frequencies(8) - 1).max()
    assert error < tolerance


def test_poles_and_zeros_interlace(sat):
    """0 < z_1 < p_1 < z_2 < p_2 < ... on the collocated torque -> attitude pair.

    Source: interlacing of a collocated undamped modal sum (the rational
    function of w^2 above is monotone between poles); zeros from the
    clamped-boom solver, poles from the antisymmetric natural frequencies.
    """
    g = plant(sat, modes=200, zeta=ZETA, static_correction=True)
    m = natural_modes(sat, 200)
    poles = m.omega_rad_s[m.family == "antisymmetric"]
    zeros = anti_resonances(g, "attitude", "torque")
    assert zeros.size == poles.size
    merged = np.column_stack([zeros, poles]).ravel()
    assert merged[0] > 0 and np.all(np.diff(merged) > 0)
    clamped = clamped_boom_frequencies(poles.size)
    assert clamped[0] > 0 and np.all(np.diff(np.column_stack([clamped, poles]).ravel()) > 0)


# ---------------------------------------------------------------------------
# 4. resonance peaks and the frequency grid

def _antisymmetric(modes):
    anti = modes.family == "antisymmetric"
    return modes.omega_rad_s[anti], modes.hub_rotation[anti]


def test_quadrature_response_at_resonance_is_the_modal_value(plant20, modes20):
    """Im G(j w_n) = -theta_n^2 / (2 zeta w_n^2) within 0.1 dB, every antisymmetric mode.

    Source: closed form of the resonant term r_n / (w_n^2 - w^2 + 2 j zeta w_n w)
    at w = w_n, with r_n = c_n b_n = theta_n^2 (torque enters and attitude
    leaves through the hub rotation theta_n of the mass-normalized mode).
    The other modes add only real parts there (up to O(zeta)).
    """
    w, theta = _antisymmetric(modes20)
    g = frequency_response(pair(plant20, "attitude", "torque"), w).frdata[0, 0]
    modal = theta**2 / (2 * ZETA * w**2)
    assert np.all(g.imag < 0)
    assert np.abs(20 * np.log10(-g.imag / modal)).max() < 0.1
    # the magnitude adds the non-resonant background in quadrature
    assert np.all(np.abs(g) >= modal * (1 - 1e-3))


def test_peak_magnitude_of_isolated_modes(plant20, modes20):
    """|G(j w_n)| = theta_n^2 / (2 zeta w_n^2) within 0.1 dB for modes 2, 4, 6, 8.

    Source: the isolated-mode closed form.  It holds only while the
    resonant term dominates the rest of the modal sum: for the higher
    antisymmetric modes the pole p_k and the zero z_k crowd together (the
    hub barely rotates), the residue theta_n^2 shrinks and the background
    dominates (mode 10: +0.3 dB, mode 20: +12.6 dB).
    """
    w, theta = _antisymmetric(modes20)
    g = frequency_response(pair(plant20, "attitude", "torque"), w[:4]).frdata[0, 0]
    modal = theta[:4]**2 / (2 * ZETA * w[:4]**2)
    assert np.abs(20 * np.log10(np.abs(g) / modal)).max() < 0.1


def test_default_grid_holds_every_modal_frequency(plant20, modes20):
    """frequency_grid contains w_n (both families) and w_n (1 +- zeta) bit for bit."""
    grid = frequency_grid(plant20)
    w = modes20.omega_rad_s
    assert np.all(np.isin(w, grid))
    assert np.all(np.isin(w * (1 - ZETA), grid)) and np.all(np.isin(w * (1 + ZETA), grid))
    # and the anti-resonances, to the clamped-boom accuracy of a 20-mode plant
    grid_zero_distance = [np.min(np.abs(grid / z - 1)) for z in clamped_boom_frequencies(10)]
    assert max(grid_zero_distance) < 3e-7


def test_default_grid_finds_the_peaks_a_plain_log_grid_misses(plant20, modes20):
    """The point of the design: sampled peaks within 0.1 dB on the modal grid,
    more than 1 dB low on a plain 1000-point log grid over the same band.

    Source: the isolated-mode peak theta_n^2 / (2 zeta w_n^2), modes 2, 4, 6, 8.
    """
    g = pair(plant20, "attitude", "torque")
    grid = frequency_grid(g)
    plain = np.geomspace(grid[0], grid[-1], 1000)
    on_grid = np.abs(frequency_response(g, grid).frdata[0, 0])
    on_plain = np.abs(frequency_response(g, plain).frdata[0, 0])
    w, theta = _antisymmetric(modes20)
    for wn, th in zip(w[:4], theta[:4]):
        modal = th**2 / (2 * ZETA * wn**2)
        near_grid = np.abs(grid / wn - 1) < 0.02
        near_plain = np.abs(plain / wn - 1) < 0.02
        grid_db = 20 * np.log10(on_grid[near_grid].max() / modal)
        plain_db = 20 * np.log10(on_plain[near_plain].max() / modal)
        assert abs(grid_db) < 0.1
        assert plain_db < -1.0, (wn, plain_db)


# ---------------------------------------------------------------------------
# 5. against python-control's evaluation

def test_frequency_response_matches_python_control(plant20, modes20):
    """Every pair, on the modal grid (resonances included) and a log grid: 1e-10 relative.

    Source: control.frequency_response (python-control's state-space evaluation).
    """
    w = np.unique(np.concatenate([frequency_grid(plant20), np.geomspace(1e-4, 1e2, 300)]))
    ours = frequency_response(plant20, w).frdata
    theirs = control_response(plant20, w)
    assert ours.shape == theirs.shape == (7, 3, w.size)
    for o in range(7):
        for i in range(3):
            scale = np.abs(theirs[o, i]).max()
            if scale < 1e-20:        # structurally zero pairs, e.g. force -> attitude
                assert np.abs(ours[o, i]).max() < 1e-20
                continue
            np.testing.assert_allclose(ours[o, i], theirs[o, i], rtol=1e-10, atol=0,
                                       err_msg=f"{plant20.output_labels[o]} / {plant20.input_labels[i]}")
    # structurally zero pairs exist and are the expected ones (family symmetry)
    zero = [(plant20.output_labels[o], plant20.input_labels[i]) for o in range(7) for i in range(3)
            if np.abs(theirs[o, i]).max() < 1e-20]
    assert set(zero) == {("attitude", "force"), ("rate", "force"), ("translation", "torque")}


# ---------------------------------------------------------------------------
# 6. exact discretization against python-control's matrix exponential

@pytest.mark.parametrize("static_correction", [False, True])
@pytest.mark.parametrize("dt", [0.01, 0.5, 10.0])
def test_discretize_matches_c2d(sat, dt, static_correction):
    """discretize(g, dt) = control.c2d(g, dt, 'zoh') to 1e-12 of each matrix's max.

    Source: python-control's c2d (scipy matrix exponential of the augmented matrix).
    """
    g = plant(sat, modes=20, zeta=ZETA, static_correction=static_correction)
    ours, theirs = discretize(g, dt), control.c2d(g, dt, "zoh")
    assert ours.dt == theirs.dt == dt
    for name in "ABCD":
        a, b = np.asarray(getattr(ours, name)), np.asarray(getattr(theirs, name))
        scale = max(np.abs(b).max(), 1e-300)
        assert np.abs(a - b).max() <= 1e-12 * scale, name
    if static_correction:
        assert np.any(np.asarray(ours.D) != 0)
        np.testing.assert_array_equal(ours.D, g.D)
    assert ours.input_labels == g.input_labels and ours.output_labels == g.output_labels
    assert ours.state_labels == g.state_labels


# ---------------------------------------------------------------------------
# 7. energy of the undamped discrete plant

def test_undamped_discrete_plant_conserves_energy(sat):
    """zeta = 0, dt = 0.1 s, 10^6 steps from a nonzero state, zero input.

    Source: the undamped oscillator's invariant (dq^2 + w^2 q^2)/2 (w from
    natural_modes), conserved to 1e-9; the rigid blocks keep dq exactly and
    move q by dq dt per step; and the exact solution q0 cos(w t) + (v0/w)
    sin(w t) at t = 10^5 s (ZOH with zero input is exact), to 1e-8.
    """
    dt, steps = 0.1, 1_000_000
    g = discretize(plant(sat, modes=20, zeta=0.0), dt)
    a = np.asarray(g.A)
    blocks = a.shape[0] // 2
    mask = np.kron(np.eye(blocks, dtype=bool), np.ones((2, 2), bool))
    assert np.all(a[~mask] == 0)                 # block diagonal: step block by block
    p11, p12 = a[0::2, 0::2].diagonal().copy(), a[0::2, 1::2].diagonal().copy()
    p21, p22 = a[1::2, 0::2].diagonal().copy(), a[1::2, 1::2].diagonal().copy()
    w = np.concatenate([[0.0, 0.0], natural_modes(sat, 20).omega_rad_s])
    q0 = np.linspace(1.0, 2.0, blocks)
    v0 = np.linspace(0.3, -0.5, blocks)
    # the block stepping is the dense stepping (a few steps)
    x = np.ravel(np.column_stack([q0, v0]))
    q, v = q0.copy(), v0.copy()
    for _ in range(5):
        x = a @ x
        q, v = p11 * q + p12 * v, p21 * q + p22 * v
    np.testing.assert_allclose(np.ravel(np.column_stack([q, v])), x, rtol=1e-14, atol=1e-14)
    q, v = q0.copy(), v0.copy()
    for _ in range(steps):
        q, v = p11 * q + p12 * v, p21 * q + p22 * v
    energy0 = (v0**2 + w**2 * q0**2) / 2
    energy = (v**2 + w**2 * q**2) / 2
    np.testing.assert_allclose(energy[2:], energy0[2:], rtol=1e-9, atol=0)
    np.testing.assert_array_equal(v[:2], v0[:2])
    t = steps * dt
    np.testing.assert_allclose(q[:2], q0[:2] + v0[:2] * t, rtol=1e-9)
    wf = w[2:]
    exact_q = q0[2:] * np.cos(wf * t) + v0[2:] / wf * np.sin(wf * t)
    exact_v = -q0[2:] * wf * np.sin(wf * t) + v0[2:] * np.cos(wf * t)
    amplitude = np.sqrt(2 * energy0[2:])
    np.testing.assert_allclose(wf * q[2:] / amplitude, wf * exact_q / amplitude, rtol=0, atol=1e-8)
    np.testing.assert_allclose(v[2:] / amplitude, exact_v / amplitude, rtol=0, atol=1e-8)


# ---------------------------------------------------------------------------
# 8. python-control integration

def _hand_closed_loop(g, kp, kd, wd):
    """Torque = torque_cmd - K(s) attitude, K = Kp + Kd s / (1 + s / wd), built by hand.

    K(s) = (Kp + Kd wd) - Kd wd^2 / (s + wd): one state, Ak = -wd, Bk = 1,
    Ck = -Kd wd^2, Dk = Kp + Kd wd.  Inputs torque_cmd, thruster; outputs
    attitude, root_moment_1 (the plant has D = 0).
    """
    a, b, c = (np.asarray(x, float) for x in (g.A, g.B, g.C))
    ia, ir = g.output_labels.index("attitude"), g.output_labels.index("root_moment_1")
    it, ith = g.input_labels.index("torque"), g.input_labels.index("thruster")
    ak, bk, ck, dk = -wd, 1.0, -kd * wd**2, kp + kd * wd
    n = a.shape[0]
    acl = np.zeros((n + 1, n + 1))
    acl[:n, :n] = a - dk * np.outer(b[:, it], c[ia])
    acl[:n, n] = -ck * b[:, it]
    acl[n, :n] = bk * c[ia]
    acl[n, n] = ak
    bcl = np.zeros((n + 1, 2))
    bcl[:n, 0], bcl[:n, 1] = b[:, it], b[:, ith]
    ccl = np.zeros((2, n + 1))
    ccl[0, :n], ccl[1, :n] = c[ia], c[ir]
    return acl, bcl, ccl, np.zeros((2, 2))


def test_interconnect_by_signal_name(sat):
    """A PD loop closed by name (summing junction) equals the loop built by hand.

    Source: the hand-built closed-loop matrices, evaluated with numpy solves,
    and their eigenvalues.
    """
    g = plant(sat, modes=6, zeta=ZETA)
    J, wb, zc = TOTAL_INERTIA, 0.003, 0.7
    kp, kd, wd = J * wb**2, 2 * zc * J * wb, 10 * wb
    k = pd_controller(J, wb, zc)
    assert k.input_labels == ["attitude"] and k.output_labels == ["torque"]
    feedback = control.tf(k, inputs=["attitude"], outputs=["u_fb"], name="pd")
    junction = control.summing_junction(inputs=["torque_cmd", "-u_fb"], output="torque", name="sum")
    closed = control.interconnect([g, feedback, junction], inplist=["torque_cmd", "thruster"],
                                  outlist=["attitude", "root_moment_1"], inputs=["torque_cmd", "thruster"],
                                  outputs=["attitude", "root_moment_1"], check_unused=False)
    hand = _hand_closed_loop(g, kp, kd, wd)
    w = np.concatenate([np.geomspace(1e-4, 10, 40), natural_modes(sat, 6).omega_rad_s])
    ours = hand_response(closed.A, closed.B, closed.C, closed.D, w)
    np.testing.assert_allclose(ours, hand_response(*hand, w), rtol=1e-9, atol=0)
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(closed.A)),
                               np.sort_complex(np.linalg.eigvals(hand[0])), rtol=1e-9, atol=1e-12)
    assert closed.input_labels == ["torque_cmd", "thruster"]
    assert closed.output_labels == ["attitude", "root_moment_1"]


def test_interconnect_with_explicit_signed_connections(sat):
    """The unchanged controller (attitude -> torque), connected with a minus sign."""
    g = plant(sat, modes=6, zeta=ZETA)
    J, wb = TOTAL_INERTIA, 0.003
    k = pd_controller(J, wb, 0.7)
    closed = control.interconnect([g, k], connections=[["plant.torque", "-controller.torque"],
                                                       ["controller.attitude", "plant.attitude"]],
                                  inplist=["plant.thruster"], outlist=["plant.attitude"], check_unused=False)
    acl, bcl, ccl, dcl = _hand_closed_loop(g, J * wb**2, 2 * 0.7 * J * wb, 10 * wb)
    w = np.geomspace(1e-4, 10, 40)
    np.testing.assert_allclose(hand_response(closed.A, closed.B, closed.C, closed.D, w),
                               hand_response(acl, bcl[:, 1:], ccl[:1], dcl[:1, 1:], w), rtol=1e-9, atol=0)


def test_static_gain_by_name(sat):
    """A static gain closes the loop by name: A_cl = A - k B_torque C_attitude."""
    g = plant(sat, modes=4, zeta=ZETA)
    gain = control.ss([], [], [], [[-2.5]], inputs=["attitude"], outputs=["torque"], name="gain")
    closed = control.interconnect([g, gain], inplist=["thruster"], outlist=["attitude"], check_unused=False)
    a, b, c = (np.asarray(x, float) for x in (g.A, g.B, g.C))
    expected = a + (-2.5) * np.outer(b[:, 0], c[0])
    w = np.geomspace(1e-3, 10, 30)
    np.testing.assert_allclose(hand_response(closed.A, closed.B, closed.C, closed.D, w),
                               hand_response(expected, b[:, 2:], c[:1], np.zeros((1, 1)), w), rtol=1e-10)


def test_bode_plot(plant20):
    """control.bode_plot draws |G| and the phase of a pair as evaluated by hand.

    Source: numpy solves of C (j w I - A)^-1 B.
    """
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    g = pair(plant20, "attitude", "torque")
    w = np.geomspace(1e-3, 10, 200)
    expected = hand_response(g.A, g.B, g.C, g.D, w)[0, 0]
    try:
        plot = control.bode_plot(g, w)
        magnitude = plot.lines[0, 0][0].get_ydata()
        np.testing.assert_allclose(magnitude, np.abs(expected), rtol=1e-9)
        phase = plot.lines[1, 0][0].get_ydata()
        np.testing.assert_allclose(np.exp(1j * np.radians(phase)), np.exp(1j * np.angle(expected)),
                                   rtol=0, atol=1e-8)
        plt.close("all")
        plot = control.bode_plot(frequency_response(g, w))       # our FRD is plottable too
        np.testing.assert_allclose(plot.lines[0, 0][0].get_ydata(), np.abs(expected), rtol=1e-9)
    finally:
        plt.close("all")


def test_forced_response_of_discrete_plant(sat):
    """control.forced_response of a thruster step on discretize(g) = a hand-stepped loop.

    Source: x_{k+1} = Ad x_k + Bd u_k, y_k = C x_k + D u_k stepped in numpy.
    """
    g = plant(sat, modes=20, zeta=ZETA, static_correction=True)
    dt, n = 0.5, 2000
    gd = discretize(g, dt)
    t = np.arange(n) * dt
    u = np.zeros((3, n))
    u[2] = 1e-6                      # 1 micropound thruster step
    response = control.forced_response(gd, t, u)
    ad, bd, c, d = (np.asarray(x, float) for x in (gd.A, gd.B, gd.C, gd.D))
    x = np.zeros(ad.shape[0])
    y = np.empty((c.shape[0], n))
    for k in range(n):
        y[:, k] = c @ x + d @ u[:, k]
        x = ad @ x + bd @ u[:, k]
    scale = np.abs(y).max(axis=1, keepdims=True)
    assert np.all(scale > 0)
    assert np.abs(response.outputs - y).max() <= 1e-12 * scale.max()
    np.testing.assert_allclose(response.outputs / scale, y / scale, rtol=0, atol=1e-12)


# ---------------------------------------------------------------------------
# 9. static correction

@pytest.fixture(scope="module")
def thruster_root_moment_reference(sat):
    return pair(plant(sat, modes=800, zeta=ZETA), "root_moment_1", "thruster")


def test_static_correction_at_low_frequency(sat, thruster_root_moment_reference):
    """4 modes + static correction match an 800-mode plant at 1e-4..1e-3 rad/s; 4 modes alone do not.

    Source: the converged plant (800 modes: its own truncation error is
    1.2e-7 against the inertia-relief closed form below; 200 modes would be
    2e-6 off).  root_moment_1 has no rigid part, so this is the elastic response.
    """
    w = np.geomspace(1e-4, 1e-3, 20)
    reference = frequency_response(thruster_root_moment_reference, w).frdata[0, 0]
    corrected = pair(plant(sat, modes=4, zeta=ZETA, static_correction=True), "root_moment_1", "thruster")
    bare = pair(plant(sat, modes=4, zeta=ZETA), "root_moment_1", "thruster")
    error_with = np.abs(frequency_response(corrected, w).frdata[0, 0] / reference - 1).max()
    error_without = np.abs(frequency_response(bare, w).frdata[0, 0] / reference - 1).max()
    assert error_with < 1e-3
    assert error_without > 20 * error_with
    assert error_with < 1e-6          # measured 7.5e-8 (error_without 2.8e-2)


def _inertia_relief_root_moment():
    """Quasi-static root moment of boom 1 per unit thruster force (ft lb / lb).

    A slow force F at u = R accelerates the free satellite rigidly:
    a(u) = F/M + (F R / J) u.  Boom 1 carries the d'Alembert loads
    -rho a(R + z) and -m_tip a(R + L0); with EI y'' = 0 at the free tip,
    EI y''(0) = -[rho int_0^L0 z a(R + z) dz + m_tip L0 a(R + L0)].
    """
    m, j = TOTAL_MASS, TOTAL_INERTIA
    boom = RHO * ((1 / m + R * R / j) * L0**2 / 2 + (R / j) * L0**3 / 3)
    tip = M_TIP * L0 * (1 / m + R * (R + L0) / j)
    return -(boom + tip)


@pytest.mark.parametrize("modes, reference_modes, tolerance", [(4, 1000, 2e-7), (20, 1000, 2e-7),
                                                                (4, 4000, 1e-8)])
def test_static_correction_gives_the_inertia_relief_moment(sat, modes, reference_modes, tolerance):
    """G(j 1e-7) of thruster -> root_moment_1 with static correction = the inertia-relief closed form.

    Source: the closed form above (Table 1 by hand).  The modal sum's tail
    falls as N^-2 (7.9e-8 left beyond 1000 modes, 5e-9 beyond 4000); the
    dynamic part at 1e-7 rad/s is (w / w_1)^2 ~ 1e-10.
    """
    g = plant(sat, modes=modes, zeta=ZETA, static_correction=True, reference_modes=reference_modes)
    value = frequency_response(pair(g, "root_moment_1", "thruster"), [1e-7]).frdata[0, 0, 0]
    assert value.real == pytest.approx(_inertia_relief_root_moment(), rel=tolerance)


def test_uncorrected_static_moment_converges_as_n_squared(sat):
    """Without correction the static moment's error falls as N^-2 (so the closed form is the limit)."""
    exact = _inertia_relief_root_moment()
    errors = []
    for n in (200, 800):
        g = plant(sat, modes=n, zeta=ZETA)
        value = frequency_response(pair(g, "root_moment_1", "thruster"), [1e-7]).frdata[0, 0, 0]
        errors.append(abs(value.real / exact - 1))
    assert 12 < errors[0] / errors[1] < 20          # (800/200)^2 = 16
    assert errors[1] < 2e-7


# ---------------------------------------------------------------------------
# 10. mode selection and bad input

def test_omega_max_selects_the_same_modes_as_a_count(sat):
    """omega_max keeps the modes with w <= omega_max: same A, B, C as the count.

    Source: the count of natural_modes frequencies below the cut-off.
    """
    w = natural_modes(sat, 60).omega_rad_s
    for cutoff in (1.0, w[5], np.nextafter(w[5], 0), 50.0):
        count = int(np.count_nonzero(w <= cutoff))
        by_cutoff, by_count = plant(sat, omega_max=cutoff), plant(sat, modes=count)
        for name in "ABCD":
            np.testing.assert_array_equal(getattr(by_cutoff, name), getattr(by_count, name))
    assert plant(sat, omega_max=w[5]).nstates == 2 * (6 + 2)
    assert plant(sat, omega_max=np.nextafter(w[5], 0)).nstates == 2 * (5 + 2)
    assert plant(sat, omega_max=1e-3).nstates == 4             # below every flexible mode: rigid only


@pytest.mark.parametrize("kwargs, name", [
    (dict(modes=-1), "modes"), (dict(modes=2.5), "modes"), (dict(modes=True), "modes"),
    (dict(modes=4, zeta=-0.1), "zeta"), (dict(modes=4, zeta=1.0), "zeta"),
    (dict(modes=4, zeta=float("nan")), "zeta"), (dict(modes=4, zeta=[1e-3, 1e-3]), "zeta"),
    (dict(omega_max=0.0), "omega_max"), (dict(omega_max=-1.0), "omega_max"),
    (dict(omega_max=float("inf")), "omega_max"), (dict(), "modes"), (dict(modes=4, omega_max=1.0), "modes")])
def test_bad_plant_input(sat, kwargs, name):
    with pytest.raises(ValueError, match=name):
        plant(sat, **kwargs)


@pytest.mark.parametrize("dt", [0.0, -0.1, float("nan"), float("inf")])
def test_bad_discretization_step(plant20, dt):
    with pytest.raises(ValueError, match="dt"):
        discretize(plant20, dt)


def test_discretize_rejects_discrete_system(plant20):
    with pytest.raises(ValueError, match="continuous"):
        discretize(discretize(plant20, 0.1), 0.1)


# ---------------------------------------------------------------------------
# 11. loop analysis

def _rigid_pd_closed_form(kp, kd, j):
    """L = (Kp + j Kd w) / (-J w^2): |L| = 1 and the phase margin, in closed form."""
    wc = math.sqrt((kd**2 + math.sqrt(kd**4 + 4 * j**2 * kp**2)) / (2 * j**2))
    return wc, math.degrees(math.atan(kd * wc / kp))


@pytest.mark.parametrize("derivative_filter, tolerance", [(1e6, 2e-6), (1e9, 1e-8)])
def test_rigid_loop_margins_closed_form(sat, derivative_filter, tolerance):
    """Single gain crossover, phase and delay margins of PD on the rigid plant.

    Source: closed form for the unfiltered PD.  The derivative filter at
    w_d = derivative_filter * w_b shifts crossover and margin by O(w_c / w_d):
    measured 5e-7 and 9.5e-7 relative with 1e6 (hence 2e-6), 1e-9 with 1e9.
    """
    g = plant(sat, modes=0)
    j, wb, zc = TOTAL_INERTIA, 0.003, 0.7
    kp, kd = j * wb**2, 2 * zc * j * wb
    analysis = analyze_loop(g, pd_controller(j, wb, zc, derivative_filter=derivative_filter))
    wc, pm = _rigid_pd_closed_form(kp, kd, j)
    assert len(analysis.gain_crossovers) == 1
    assert analysis.gain_crossovers[0].omega_rad_s == pytest.approx(wc, rel=tolerance)
    assert analysis.phase_margin_deg == pytest.approx(pm, rel=tolerance)
    assert analysis.delay_margin_s == pytest.approx(math.radians(pm) / wc, rel=2 * tolerance)
    assert analysis.phase_crossovers == () and analysis.gain_margin_db == math.inf
    assert analysis.closed_loop_stable            # J s^2 + Kd s + Kp, filter far away


def test_rigid_loop_against_stability_margins(sat):
    """Same loop: python-control's stability_margins (fine on a 3-state loop)."""
    g = plant(sat, modes=0)
    k = pd_controller(TOTAL_INERTIA, 0.003, 0.7, derivative_filter=1e6)
    analysis = analyze_loop(g, k)
    _, pm, _, _, wgc, _ = control.stability_margins(pair(g, "attitude", "torque") * k)
    assert analysis.phase_margin_deg == pytest.approx(pm, rel=1e-8)
    assert analysis.gain_crossovers[0].omega_rad_s == pytest.approx(wgc, rel=1e-8)
    assert analysis.delay_margin_s == pytest.approx(math.radians(pm) / wgc, rel=1e-8)


@pytest.fixture(scope="module")
def flexible_loop(plant20, modes20):
    k = pd_controller(TOTAL_INERTIA, 0.003, 0.7)
    analysis = analyze_loop(plant20, k)
    loop = pair(plant20, "attitude", "torque") * k
    return analysis, loop, k


def test_flexible_loop_crossovers_have_unit_gain(flexible_loop):
    """Every reported gain crossover: |L| = 1 to 1e-9 and its phase, by python-control."""
    analysis, loop, _ = flexible_loop
    w = np.array([c.omega_rad_s for c in analysis.gain_crossovers])
    assert w.size >= 3                           # a flexible plant crosses several times
    value = control_response(loop, w)[0, 0]
    np.testing.assert_allclose(np.abs(value), 1.0, rtol=0, atol=1e-9)
    phase = np.degrees(np.angle(value))
    reported = np.array([c.phase_deg for c in analysis.gain_crossovers])
    np.testing.assert_allclose(np.exp(1j * np.radians(reported)), np.exp(1j * np.radians(phase)), atol=1e-8)
    np.testing.assert_allclose([c.margin for c in analysis.gain_crossovers], 180 - np.abs(phase), atol=1e-6)
    assert analysis.phase_margin_deg == pytest.approx(np.min(180 - np.abs(phase)), abs=1e-6)


@pytest.mark.slow
def test_flexible_loop_crossover_count_on_a_dense_grid(flexible_loop, modes20):
    """The number of gain crossovers = sign changes of log|L| on 200k log points + modal frequencies.

    Source: python-control's evaluation of L = plant[attitude, torque] * K on
    an independent dense grid (17 points per half-power bandwidth at zeta 1e-3);
    each reported crossover lies in its own dense-grid bracket.
    """
    analysis, loop, _ = flexible_loop
    w = np.unique(np.concatenate([np.geomspace(analysis.omega[0], analysis.omega[-1], 200_000),
                                  modes20.omega_rad_s]))
    log_gain = np.log(np.abs(control_response(loop, w)[0, 0]))
    changes = np.nonzero(np.sign(log_gain[:-1]) != np.sign(log_gain[1:]))[0]
    reported = np.sort([c.omega_rad_s for c in analysis.gain_crossovers])
    assert reported.size == changes.size
    for k, wc in zip(changes, reported):
        assert w[k] <= wc <= w[k + 1]


def _coupled_closed_loop_poles(system, controller, modes):
    """Closed-loop poles of the torque -> attitude loop without the blocks torque cannot reach.

    The symmetric modes and the rigid translation are exactly uncoupled by
    symmetry (the family of each mode, from natural_modes): removing them is
    the minimal realization (slycot's minreal leaves 42 of the 44 states here).
    """
    g = pair(system, "attitude", "torque")
    coupled = np.concatenate([[False, True], modes.family == "antisymmetric"])
    keep = np.repeat(coupled, 2)
    reduced = control.ss(g.A[np.ix_(keep, keep)], g.B[keep], g.C[:, keep], g.D)
    return np.linalg.eigvals(control.feedback(reduced * controller, 1).A)


def test_flexible_loop_stability_flag(flexible_loop, plant20, modes20):
    """closed_loop_stable agrees with the eigenvalues of control.feedback, stable and unstable cases.

    Source: eigenvalues of the reduced closed loop built with control.feedback.
    """
    analysis, _, k = flexible_loop
    poles = _coupled_closed_loop_poles(plant20, k, modes20)
    assert np.all(poles.real < 0) and analysis.closed_loop_stable
    # a second-order roll-off at 0.05 rad/s lags the first antisymmetric mode into instability
    rolled = pd_controller(TOTAL_INERTIA, 0.003, 0.7, rolloff_rad_s=0.05)
    poles = _coupled_closed_loop_poles(plant20, rolled, modes20)
    assert np.any(poles.real > 0)
    assert not analyze_loop(plant20, rolled).closed_loop_stable
    # positive feedback of the same PD: the rigid mode diverges
    poles = _coupled_closed_loop_poles(plant20, -k, modes20)
    assert np.any(poles.real > 0)
    assert not analyze_loop(plant20, -k).closed_loop_stable


# ---------------------------------------------------------------------------
# 12. convergence

@pytest.mark.parametrize("output, input, band, tolerance, static_correction", [
    ("attitude", "torque", (1e-3, 0.3), 0.01, False),
    ("attitude", "torque", (1e-3, 0.3), 0.1, False),
    ("root_moment_1", "thruster", (1e-3, 0.3), 0.01, False),
    ("root_moment_1", "thruster", (1e-3, 0.3), 0.01, True)])
def test_modes_needed_is_the_first_count_within_tolerance(sat, output, input, band, tolerance,
                                                          static_correction):
    """truncation_error(N) <= tol < truncation_error(N - 1)."""
    n = modes_needed(sat, output, input, band, tolerance, static_correction=static_correction)
    assert n is not None and n >= 1
    assert truncation_error(sat, output, input, band, n, static_correction=static_correction) <= tolerance
    assert truncation_error(sat, output, input, band, n - 1, static_correction=static_correction) > tolerance


def test_static_correction_reduces_modes_needed(sat):
    band = (1e-3, 0.3)
    bare = modes_needed(sat, "root_moment_1", "thruster", band, 0.01)
    corrected = modes_needed(sat, "root_moment_1", "thruster", band, 0.01, static_correction=True)
    assert corrected < bare / 3                 # measured 6 against 54


def test_truncation_error_value(sat):
    """truncation_error recomputed with python-control's evaluation on the documented grid."""
    band, n = (1e-3, 0.3), 6
    reference = pair(plant(sat, modes=200, zeta=ZETA), "attitude", "torque")
    w_ref = natural_modes(sat, 200).omega_rad_s
    grid = np.unique(np.concatenate([np.geomspace(*band, 400), w_ref[(w_ref >= band[0]) & (w_ref <= band[1])]]))
    truncated = pair(plant(sat, modes=n, zeta=ZETA), "attitude", "torque")
    expected = np.max(np.abs(control_response(truncated, grid)[0, 0] / control_response(reference, grid)[0, 0] - 1))
    assert truncation_error(sat, "attitude", "torque", band, n) == pytest.approx(expected, rel=1e-6)


def test_modes_needed_bad_tolerance(sat):
    for tolerance in (0.0, 1.0, -0.1):
        with pytest.raises(ValueError, match="tolerance"):
            modes_needed(sat, "attitude", "torque", (1e-3, 0.3), tolerance)
    with pytest.raises(ValueError, match="band"):
        modes_needed(sat, "attitude", "torque", (0.3, 1e-3), 0.01)


# ---------------------------------------------------------------------------
# 13. the Bode analysis scenario

SCRIPT = ROOT / "scenarios" / "bode_analysis.py"


def _run(*args, timeout=120):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-W", "ignore::FutureWarning", str(SCRIPT), *map(str, args)],
                          cwd=ROOT, env=env, capture_output=True, text=True, timeout=timeout)


@pytest.mark.slow
def test_bode_analysis_scenario(tmp_path):
    result = _run("--out", tmp_path)
    assert result.returncode == 0, result.stderr
    pngs = sorted(p.name for p in tmp_path.glob("*.png"))
    assert pngs == ["bode_thruster_root_moment.png", "bode_torque_attitude.png", "loop_pd_attitude.png"]
    for name in pngs:
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    results = json.loads((tmp_path / "results.json").read_text())
    for key in ("poles_rad_s", "zeros_torque_attitude_rad_s", "gain_crossovers", "phase_crossovers",
                "gain_margin_db", "phase_margin_deg", "delay_margin_s", "closed_loop_stable"):
        assert key in results
    sat = Satellite.ats_d()
    m = natural_modes(sat, 20)
    np.testing.assert_allclose(results["poles_rad_s"]["antisymmetric"],
                               m.omega_rad_s[m.family == "antisymmetric"], rtol=1e-12)
    np.testing.assert_allclose(results["zeros_torque_attitude_rad_s"], clamped_boom_frequencies(10), rtol=3e-7)
    assert len(results["gain_crossovers"]) >= 1
    for crossover in results["gain_crossovers"]:
        assert crossover["gain"] == pytest.approx(1.0, abs=1e-9)
    assert results["closed_loop_stable"] is True
    assert results["phase_margin_deg"] == pytest.approx(
        min(c["margin"] for c in results["gain_crossovers"]))


@pytest.mark.parametrize("zeta", ["-0.1", "1.0", "abc"])
def test_bode_analysis_bad_zeta(tmp_path, zeta):
    result = _run("--out", tmp_path / "out", "--zeta", zeta)
    assert result.returncode != 0
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and "zeta" in lines[0]
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "out" / "results.json").exists()


def test_plant_of_modes_solved_already_equals_the_plant_of_a_count():
    """plant(sat, NaturalModes) (the campaigns' batched modes) builds the same matrices as plant(sat, n)."""
    from statespace import natural_modes
    from statespace.batch_modes import batch_natural_modes
    sat = Satellite.ats_d()
    by_count = plant(sat, 8, 1e-3)
    given = plant(sat, natural_modes(sat, 8), 1e-3)
    for m in "ABCD":
        np.testing.assert_array_equal(getattr(given, m), getattr(by_count, m))
    # the batch's null vectors come from the adjugate, not the SVD: the same to round-off
    batched = plant(sat, batch_natural_modes([sat], 8)[0], 1e-3)
    for m in "ABCD":
        np.testing.assert_allclose(getattr(batched, m), getattr(by_count, m), rtol=1e-11, atol=1e-14)
    assert plant(sat, natural_modes(sat, 8)[:0], 1e-3).nstates == 4       # no flexible mode: rigid only
    with pytest.raises(ValueError, match="belong to another satellite object"):
        plant(Satellite.ats_d(), natural_modes(sat, 3))
    with pytest.raises(ValueError, match="flexible modes in increasing frequency"):
        plant(sat, natural_modes(sat, 4)[::-1])
