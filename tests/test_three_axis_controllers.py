"""Three-axis attitude controllers and thruster selection, against analytic cases.

Independent sources (no expected value comes from the code under test):

* the closed-loop characteristic polynomial of a rigid body J theta'' = u
  under u = -J (W^2 theta + 2 Z W theta'), by hand: s^2 + 2 zeta w s + w^2
  per axis for any full inertia J (J cancels); with the filtered derivative
  s w_d / (s + w_d) the cubic s^3 + w_d s^2 + (w^2 + 2 zeta w w_d) s + w^2 w_d,
  solved by ``numpy.roots``; the loop itself built and solved by
  python-control (``control.ss``, ``control.interconnect``, ``control.poles``);
* the single-axis designs of `controllers.attitude` (``pd_controller``,
  ``pid_controller``, ``discrete_controller``), already checked against the
  quadratic formula in tests/test_controllers.py;
* rotations: the Baker-Campbell-Hausdorff formula log(e^A e^B) = A + B +
  [A, B] / 2 + O(3), and a 120 degree rotation about (-1, 1, 1) / sqrt(3)
  composed by hand from two 90 degree rotations;
* thruster geometry by hand (r x d), forces of pure couples by hand, and the
  Karush-Kuhn-Tucker conditions of the convex selection problem;
* the PWPF static characteristic `pwpf_duty_cycle` (checked against a hand
  derivation in tests/test_controllers.py), and the bound of the duty cycle
  from the filter's zero mean drift over a cycle, derived below.
"""

import doctest
import math

import control
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import controllers.three_axis
import controllers.thruster_selection
from controllers.attitude import discrete_controller, pd_controller, pid_controller
from controllers.closed_loop import ClosedLoop
from controllers.three_axis import (ThreeAxisController, attitude_error, axis_names, discrete_three_axis,
                                    gain_matrix_controller, three_axis_gains, three_axis_pd, three_axis_pid)
from controllers.thruster_selection import (OneSidedPWPFModulator, ThrusterSelection, missing_torque_axes,
                                            select_thrusters, thruster_chain, thruster_torque_matrix)
from controllers.thrusters import PWPFModulator, pwpf_duty_cycle

DIAGONAL = np.diag([120.0, 250.0, 310.0])
#: a full inertia (symmetric, positive definite, products of inertia ~ 10 %)
FULL = np.array([[120.0, -12.0, 8.0],
                 [-12.0, 250.0, 20.0],
                 [8.0, 20.0, 310.0]])


# ---------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------

def rigid_body(inertia, thruster_torques=None, thruster_names=()):
    """J theta'' = torque (+ A f of thrusters), in the plant's modal form, built by hand.

    States (theta_x, omega_x, theta_y, omega_y, theta_z, omega_z): rigid-body
    blocks [[0, 1], [0, 0]], inputs on the rate rows only (J^-1), outputs
    ``attitude_x/_y/_z`` and ``rate_x/_y/_z``.
    """
    j_inverse = np.linalg.inv(inertia)
    columns = [j_inverse] if thruster_torques is None else [j_inverse, j_inverse @ thruster_torques]
    b_rate = np.hstack(columns)
    a = np.zeros((6, 6))
    a[0, 1] = a[2, 3] = a[4, 5] = 1.0
    b = np.zeros((6, b_rate.shape[1]))
    b[1::2] = b_rate
    c = np.zeros((6, 6))
    c[0:3, 0::2] = np.eye(3)
    c[3:6, 1::2] = np.eye(3)
    return control.ss(a, b, c, 0, inputs=axis_names("torque") + list(thruster_names),
                      outputs=axis_names("attitude") + axis_names("rate"), name="rigid_body")


def closed_loop_poles(inertia, controller):
    """Poles of plant + controller with attitude_error = -attitude (python-control interconnect)."""
    negate = control.ss([], [], [], -np.eye(3), inputs=axis_names("attitude"),
                        outputs=axis_names("attitude_error"), name="negate")
    renamed = control.ss(controller.A, controller.B, controller.C, controller.D,
                         inputs=controller.input_labels, outputs=axis_names("torque"), name="k")
    loop = control.interconnect([rigid_body(inertia), renamed, negate], inplist=[],
                                outlist=axis_names("attitude"), check_unused=False)
    return np.sort_complex(control.poles(loop))


def couples(arm=0.5):
    """Twelve thrusters as six pure couples, two per signed axis, at +-arm, firing opposite ways.

    Couple (axis i, sign s): thrusters at +arm e_b and -arm e_b with
    directions s e_c and -s e_c, (i, b, c) cyclic: each gives torque
    s arm e_i per unit force (hand: e_b x e_c = e_i), the pair no net force.
    Order: +x, -x, +y, -y, +z, -z, two thrusters each.
    """
    points, directions = [], []
    for i in range(3):
        b, c = (i + 1) % 3, (i + 2) % 3
        for sign in (1.0, -1.0):
            for side in (1.0, -1.0):
                p, d = np.zeros(3), np.zeros(3)
                p[b] = arm * side
                d[c] = sign * side
                points.append(p)
                directions.append(d)
    return np.array(points), np.array(directions)


def couple_forces(torque, arm=0.5):
    """Forces of `couples` for `torque` by hand: arm (f1 + f2) = |t_i|, shared equally."""
    forces = np.zeros(12)
    for i, t in enumerate(torque):
        pair = 4 * i + (0 if t >= 0 else 2)
        forces[pair:pair + 2] = abs(t) / (2 * arm)
    return forces


# ---------------------------------------------------------------------------
# 1. continuous design
# ---------------------------------------------------------------------------

FREQUENCIES = [1e-3, 0.03, 0.1, 0.5, 3.0]


@pytest.mark.parametrize("kind", ["pd", "pid"])
@pytest.mark.parametrize("filters", [{}, dict(rolloff_rad_s=0.8, notches=(0.4, 1.7))])
@pytest.mark.parametrize("gains", ["full", "per_axis"])
def test_diagonal_inertia_gives_the_single_axis_controllers(kind, filters, gains):
    """With a diagonal inertia, K(s) = diag(k_i(s)) with k_i the single-axis PD / PID of axis i.

    Source: `controllers.attitude.pd_controller` / `pid_controller` of each
    principal moment, evaluated at 5 frequencies; the off-diagonal terms are 0.
    """
    w, zeta = np.array([0.05, 0.1, 0.2]), np.array([0.5, 0.7, 0.9])
    if kind == "pd":
        k = three_axis_pd(DIAGONAL, w, zeta, derivative_filter=8.0, gains=gains, **filters)
        single = [pd_controller(DIAGONAL[i, i], w[i], zeta[i], derivative_filter=8.0, **filters)
                  for i in range(3)]
    else:
        k = three_axis_pid(DIAGONAL, w, zeta, integral_ratio=6.0, derivative_filter=8.0, gains=gains, **filters)
        single = [pid_controller(DIAGONAL[i, i], w[i], zeta[i], integral_ratio=6.0, derivative_filter=8.0,
                                 **filters) for i in range(3)]
    assert k.input_labels == axis_names("attitude_error")
    assert k.output_labels == axis_names("torque_command")
    for f in FREQUENCIES:
        response = k(1j * f)
        expected = np.diag([complex(s(1j * f)) for s in single])
        np.testing.assert_allclose(response, expected, rtol=1e-12, atol=1e-12 * np.max(np.abs(expected)))


def test_gain_matrix_controller_transfer_matrix_by_hand():
    """K(j w) = (Kp + Ki / (j w) + Kd diag(j w w_d / (j w + w_d))) F(j w) for arbitrary full gains.

    Source: the formula evaluated by hand with numpy, F the roll-off
    w_r^2 / (s^2 + 2 zeta_r w_r s + w_r^2) written out.
    """
    rng = np.random.default_rng(4)
    kp, kd, ki = (rng.standard_normal((3, 3)) for _ in range(3))
    wd, wr, zr = np.array([2.0, 3.0, 5.0]), 4.0, 0.6
    k = gain_matrix_controller(kp, kd, ki, wd, rolloff_rad_s=wr, rolloff_damping=zr)
    for f in FREQUENCIES:
        s = 1j * f
        filt = wr**2 / (s**2 + 2 * zr * wr * s + wr**2)
        expected = (kp + ki / s + kd @ np.diag(s * wd / (s + wd))) * filt
        np.testing.assert_allclose(k(s), expected, rtol=1e-11, atol=1e-13)


def test_gain_matrix_controller_with_diagonal_gains_is_per_axis():
    """Diagonal Kp, Kd (the pd_gains of each axis): each axis is `pd_controller`, no coupling."""
    j, w, zeta = np.diag(DIAGONAL), 0.1, 0.7
    kp, kd = np.diag(j * w**2), np.diag(2 * zeta * j * w)
    k = gain_matrix_controller(kp, kd, derivative_filter_rad_s=10 * w)
    for f in FREQUENCIES:
        expected = np.diag([complex(pd_controller(ji, w, zeta)(1j * f)) for ji in j])
        np.testing.assert_allclose(k(1j * f), expected, rtol=1e-12, atol=1e-12 * np.max(np.abs(expected)))


def test_three_axis_gains_by_hand():
    """Kp = J W^2, Kd = 2 J Z W, Ki = J W^3 / ratio (full) and the same with diag(J) (per axis)."""
    w, z = np.array([0.1, 0.2, 0.3]), np.array([0.5, 0.6, 0.7])
    kp, kd, ki = three_axis_gains(FULL, w, z, integral_ratio=5.0)
    np.testing.assert_allclose(kp, FULL * w**2, rtol=1e-15)            # column j scaled by w_j^2
    np.testing.assert_allclose(kd, FULL * (2 * z * w), rtol=1e-15)
    np.testing.assert_allclose(ki, FULL * w**3 / 5.0, rtol=1e-15)
    kp, kd = three_axis_gains(FULL, w, z, gains="per_axis")
    np.testing.assert_allclose(kp, np.diag(np.diag(FULL) * w**2), rtol=1e-15)
    np.testing.assert_allclose(kd, np.diag(np.diag(FULL) * 2 * z * w), rtol=1e-15)


# ---------------------------------------------------------------------------
# 2. closed-loop poles with a rigid body built by hand
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("inertia", [DIAGONAL, FULL], ids=["diagonal", "full"])
def test_rate_feedback_pd_places_the_rigid_body_poles_exactly(inertia):
    """u = Kp e - Kd omega with Kp = J W^2, Kd = 2 J Z W around J theta'' = u: the poles are the
    roots of s^2 + 2 zeta_i w_i s + w_i^2, axis by axis, for a full inertia too.

    Source: by hand, J theta'' + J 2 Z W theta' + J W^2 theta = 0, J invertible; roots by the
    quadratic formula; the loop built and solved by python-control.
    """
    w, zeta = np.array([0.05, 0.1, 0.2]), np.array([0.5, 0.7, 0.9])
    poles = closed_loop_poles(inertia, three_axis_pd(inertia, w, zeta, rate_feedback=True))
    expected = []
    for wi, zi in zip(w, zeta):
        root = complex(-zi * wi, wi * math.sqrt(1 - zi**2))
        expected += [root, root.conjugate()]
    np.testing.assert_allclose(poles, np.sort_complex(np.array(expected)), rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("inertia", [DIAGONAL, FULL], ids=["diagonal", "full"])
def test_filtered_derivative_pd_poles_are_the_hand_cubic(inertia):
    """With the filtered derivative, J^-1 K(s) = diag(w^2 + 2 zeta w s w_d / (s + w_d)): each axis'
    characteristic polynomial is s^3 + w_d s^2 + (w^2 + 2 zeta w w_d) s + w^2 w_d (hand, J cancels).

    Source: numpy.roots of the three hand cubics vs control.poles of the interconnected loop.
    """
    w, zeta, ratio = np.array([0.05, 0.1, 0.2]), 0.7, 6.0
    poles = closed_loop_poles(inertia, three_axis_pd(inertia, w, zeta, derivative_filter=ratio))
    expected = np.concatenate([np.roots([1.0, ratio * wi, wi**2 + 2 * zeta * wi * ratio * wi, wi**3 * ratio])
                               for wi in w])
    np.testing.assert_allclose(poles, np.sort_complex(expected), rtol=1e-8, atol=1e-12)


def test_per_axis_gains_on_a_full_inertia_miss_the_design():
    """gains='per_axis' on a full inertia couples the axes: some closed-loop pole leaves the design
    (the reason gains='full' is the default); with J diagonal both coincide (tested above)."""
    w, zeta = np.array([0.05, 0.1, 0.2]), 0.7
    poles = closed_loop_poles(FULL, three_axis_pd(FULL, w, zeta, gains="per_axis", rate_feedback=True))
    design = np.concatenate([np.roots([1.0, 2 * zeta * wi, wi**2]) for wi in w])
    distance = [np.min(np.abs(design - p)) / abs(p) for p in poles]
    assert max(distance) > 1e-3


def test_pid_rate_feedback_poles_by_hand():
    """PID with rate feedback: per axis s^3 + 2 zeta w s^2 + w^2 s + w^3 / ratio (hand, J cancels)."""
    w, zeta, ratio = np.array([0.05, 0.1, 0.2]), 0.7, 8.0
    poles = closed_loop_poles(FULL, three_axis_pid(FULL, w, zeta, integral_ratio=ratio, rate_feedback=True))
    expected = np.concatenate([np.roots([1.0, 2 * zeta * wi, wi**2, wi**3 / ratio]) for wi in w])
    np.testing.assert_allclose(poles, np.sort_complex(expected), rtol=1e-8, atol=1e-12)


# ---------------------------------------------------------------------------
# 3. discrete controller and the fixed-step block
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("delay", [False, True])
def test_discrete_three_axis_matches_discrete_controller_per_axis(delay):
    """Diagonal inertia: each axis of discrete_three_axis is discrete_controller(pd_controller(J_ii)),
    compared at 4 points of the unit circle z = exp(j w dt)."""
    dt, w = 0.5, 0.1
    k = discrete_three_axis(three_axis_pd(DIAGONAL, w, rolloff_rad_s=0.6), dt, delay=delay)
    assert k.dt == dt and k.output_labels == axis_names("torque_command")
    single = [discrete_controller(pd_controller(DIAGONAL[i, i], w, rolloff_rad_s=0.6), dt, delay=delay)
              for i in range(3)]
    for f in (1e-3, 0.05, 0.5, 2.0):
        z = np.exp(1j * f * dt)
        expected = np.diag([complex(s(z)) for s in single])
        np.testing.assert_allclose(k(z), expected, rtol=1e-10, atol=1e-10 * np.max(np.abs(expected)))


@pytest.mark.parametrize("rate_feedback", [False, True])
def test_three_axis_controller_in_closed_loop_matches_python_control(rate_feedback):
    """ClosedLoop(rigid body, [ThreeAxisController]) from an initial attitude = python-control's loop.

    Source: control.c2d (ZOH matrix exponential) of the hand-built rigid body,
    joined to the discrete controller and a -1 gain (attitude_error = -attitude)
    by control.interconnect, simulated by control.initial_response: agreement
    to 1e-10 of the largest attitude.  The block writes ``torque_x/_y/_z``
    directly (an ideal torque actuator).
    """
    dt, n = 0.5, 300
    k = discrete_three_axis(three_axis_pd(FULL, 0.1, 0.7, rate_feedback=rate_feedback), dt, delay=True)
    x0 = np.array([0.01, 0.0, -0.02, 0.001, 0.015, 0.0])
    result = ClosedLoop(rigid_body(FULL), dt, [ThreeAxisController(k, output="torque")],
                        record=axis_names("attitude") + axis_names("torque")).run(n, x0=x0)

    plant_d = control.c2d(rigid_body(FULL), dt, "zoh")
    negate = control.ss([], [], [], -np.eye(3), dt, inputs=axis_names("attitude"),
                        outputs=axis_names("attitude_error"))
    renamed = control.ss(k.A, k.B, k.C, k.D, dt, inputs=k.input_labels, outputs=axis_names("torque"))
    loop = control.interconnect([plant_d, renamed, negate], inplist=[], outlist=axis_names("attitude"),
                                check_unused=False)
    # the loop's states: the plant's first, then the controller's (at rest)
    reference = control.initial_response(loop, T=np.arange(n) * dt, X0=np.concatenate([x0, np.zeros(k.nstates)]))
    scale = float(np.max(np.abs(reference.outputs)))
    for i, name in enumerate(axis_names("attitude")):
        assert np.max(np.abs(result[name] - reference.outputs[i])) < 1e-10 * scale
    assert np.max(np.abs(result["attitude_x"][-20:])) < 1e-3 * scale          # and it settles


@pytest.mark.parametrize("error", ["rotation", "difference"])
def test_three_axis_controller_tracks_a_constant_reference(error):
    """A PD loop commanded to a constant rotation settles on it (the error tends to 0, hand)."""
    dt = 0.5
    target = np.array([0.02, -0.01, 0.03])
    k = discrete_three_axis(three_axis_pd(FULL, 0.1, 0.8, rate_feedback=True), dt)
    block = ThreeAxisController(k, reference=lambda t: target, output="torque", error=error)
    result = ClosedLoop(rigid_body(FULL), dt, [block], record=axis_names("attitude")).run(1200)
    final = np.array([result[name][-1] for name in axis_names("attitude")])
    np.testing.assert_allclose(final, target, rtol=0, atol=1e-7)


# ---------------------------------------------------------------------------
# 4. attitude error
# ---------------------------------------------------------------------------

def test_attitude_error_of_small_rotations_is_the_difference_to_second_order():
    """|c|, |m| ~ eps: e_body = c - m + c x m / 2 + O(eps^3), e_reference = c - m - c x m / 2 + O(eps^3).

    Source: Baker-Campbell-Hausdorff, log(e^A e^B) = A + B + [A, B] / 2 + ...,
    with [a^, b^] = (a x b)^: body e = log(R(-m) R(c)), reference log(R(c) R(-m)).
    """
    rng = np.random.default_rng(7)
    for eps in (1e-2, 1e-3):
        c, m = eps * rng.standard_normal(3), eps * rng.standard_normal(3)
        body = attitude_error(c, m)
        reference = attitude_error(c, m, frame="reference")
        second = np.cross(c, m) / 2
        assert np.max(np.abs(body - (c - m))) < 2 * eps**2                 # the difference, to 1st order
        assert np.max(np.abs(body - (c - m) - second)) < 2 * eps**3
        assert np.max(np.abs(reference - (c - m) + second)) < 2 * eps**3


def test_attitude_error_of_a_finite_rotation_by_hand():
    """Measured: 90 deg about x; commanded: 90 deg about z.  R_x(-90) R_z(90) = [[0, -1, 0], [0, 0, 1],
    [-1, 0, 0]] by hand: trace 0 (angle 120 deg), axis from the skew part (-1, 1, 1) / sqrt(3)."""
    e = attitude_error([0, 0, math.pi / 2], [math.pi / 2, 0, 0])
    np.testing.assert_allclose(e, 2 * math.pi / 3 * np.array([-1.0, 1.0, 1.0]) / math.sqrt(3), rtol=1e-14)
    by_hand = np.array([[0, -1, 0], [0, 0, 1], [-1, 0, 0]], float)
    np.testing.assert_allclose(Rotation.from_rotvec(e).as_matrix(), by_hand, atol=1e-15)
    # from rest, the error is the commanded rotation itself
    np.testing.assert_allclose(attitude_error([0, 0, math.pi / 2], [0, 0, 0]), [0, 0, math.pi / 2], rtol=1e-15)


def test_attitude_error_frames_and_inputs():
    """R_cmd = R_meas R(e_body) = R(e_ref) R_meas; e_ref = R_meas e_body; quaternions via Rotation;
    (N, 3) arrays row by row."""
    rng = np.random.default_rng(2)
    c, m = rng.uniform(-1, 1, 3), rng.uniform(-1, 1, 3)
    body, reference = attitude_error(c, m), attitude_error(c, m, frame="reference")
    r_c, r_m = Rotation.from_rotvec(c), Rotation.from_rotvec(m)
    np.testing.assert_allclose((r_m * Rotation.from_rotvec(body)).as_matrix(), r_c.as_matrix(), atol=1e-14)
    np.testing.assert_allclose((Rotation.from_rotvec(reference) * r_m).as_matrix(), r_c.as_matrix(), atol=1e-14)
    np.testing.assert_allclose(r_m.apply(body), reference, atol=1e-14)
    np.testing.assert_allclose(attitude_error(Rotation.from_quat(r_c.as_quat()), r_m), body, atol=1e-14)
    many = attitude_error(np.vstack([c, m]), np.vstack([m, c]))
    np.testing.assert_allclose(many[0], body, atol=1e-15)
    np.testing.assert_allclose(many[1], attitude_error(m, c), atol=1e-15)


# ---------------------------------------------------------------------------
# 5. thruster geometry and selection
# ---------------------------------------------------------------------------

def test_thruster_torque_matrix_by_hand():
    """(p - c) x d with d normalized: p = (1, 2, 0), c = (0, 1, 0), d = (0, 0, 3) -> (1, 1, 0) x (0, 0, 1)
    = (1, -1, 0) by hand; force column (0, 0, 1)."""
    a, b = thruster_torque_matrix([[1.0, 2.0, 0.0], [0.0, 0.0, 1.0]], [[0.0, 0.0, 3.0], [1.0, 0.0, 0.0]],
                                  centre=[0.0, 1.0, 0.0])
    np.testing.assert_allclose(a[:, 0], [1.0, -1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(b[:, 0], [0.0, 0.0, 1.0], atol=1e-15)
    # (0, -1, 1) x (1, 0, 0) = (0, 1, 1)
    np.testing.assert_allclose(a[:, 1], [0.0, 1.0, 1.0], atol=1e-15)
    points, directions = couples()
    a, b = thruster_torque_matrix(points, directions)
    np.testing.assert_allclose(a, np.kron(np.eye(3), [0.5, 0.5, -0.5, -0.5]), atol=1e-15)
    np.testing.assert_allclose(b @ np.kron(np.eye(6), [1.0, 1.0]).T, 0.0, atol=1e-15)   # couples: no force


@pytest.mark.parametrize("force_weight", [0.0, 1.0, 10.0])
@pytest.mark.parametrize("torque", [[0.03, -0.05, 0.07], [-0.1, 0.0, 0.02], [0.0, 0.0, -0.15], [0.0, 0.0, 0.0]])
def test_twelve_couples_give_the_hand_forces(torque, force_weight):
    """Pure couples: exact torque, zero net force and the forces by hand (`couple_forces`)."""
    points, directions = couples()
    r = select_thrusters(torque, points, directions, thrust=0.5, force_weight=force_weight)
    np.testing.assert_allclose(r.forces, couple_forces(torque), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(r.torque, torque, rtol=0, atol=1e-15)
    np.testing.assert_allclose(r.force, 0.0, atol=1e-15)
    np.testing.assert_allclose(r.torque_error, 0.0, atol=1e-15)
    assert not r.saturated


def test_clipping_and_scaling_at_the_thrust():
    """Thrust 0.2 N, arm 0.5 m (couple torque <= 0.2 N m); command (0.3, 0.1, 0): hand forces
    0.3 / 0.1 per thruster of the x / y couples.  clip: (0.2, 0.1, 0), error (-0.1, 0, 0);
    scale by 0.2 / 0.3: (0.2, 0.0667, 0), parallel to the command."""
    points, directions = couples()
    command = np.array([0.3, 0.1, 0.0])
    clip = select_thrusters(command, points, directions, 0.2)
    assert clip.saturated
    np.testing.assert_allclose(clip.forces, np.minimum(couple_forces(command), 0.2), atol=1e-15)
    np.testing.assert_allclose(clip.torque, [0.2, 0.1, 0.0], atol=1e-15)
    np.testing.assert_allclose(clip.torque_error, [-0.1, 0.0, 0.0], atol=1e-15)
    scale = select_thrusters(command, points, directions, 0.2, saturation="scale")
    np.testing.assert_allclose(scale.torque, command * 2 / 3, atol=1e-15)
    np.testing.assert_allclose(scale.torque_error, -command / 3, atol=1e-15)
    assert np.max(scale.forces) == pytest.approx(0.2, rel=1e-15)


def _spanning_random_set(k, seed):
    rng = np.random.default_rng(seed)
    while True:
        points, directions = rng.uniform(-1, 1, (k, 3)), rng.standard_normal((k, 3))
        if not missing_torque_axes(thruster_torque_matrix(points, directions)[0]):
            return points, directions


@pytest.mark.parametrize("force_weight", [0.0, 1.0, 5.0])
def test_selection_satisfies_the_optimality_conditions(force_weight):
    """On a random 8-thruster set the forces solve min |f|^2 + w^2 |B f|^2, A f = t, f >= 0.

    Source: the Karush-Kuhn-Tucker conditions, sufficient for this convex
    problem: A f = t, f >= 0, and M f = A^T y + mu with M = I + w^2 B^T B,
    mu >= 0, mu_k = 0 where f_k > 0 (y from the rows where f_k > 0).
    """
    points, directions = _spanning_random_set(8, seed=11)
    a, b = thruster_torque_matrix(points, directions)
    metric = np.eye(8) + force_weight**2 * b.T @ b
    rng = np.random.default_rng(5)
    for _ in range(5):
        t = rng.standard_normal(3)
        r = select_thrusters(t, points, directions, thrust=1e3, force_weight=force_weight)
        f = r.forces
        assert np.all(f >= 0)
        np.testing.assert_allclose(a @ f, t, rtol=0, atol=1e-12)
        active = f > 1e-12
        gradient = metric @ f
        y = np.linalg.lstsq(a[:, active].T, gradient[active], rcond=None)[0]
        mu = gradient - a.T @ y
        np.testing.assert_allclose(mu[active], 0.0, atol=1e-10)
        assert np.all(mu[~active] >= -1e-10)


def test_force_weight_reduces_the_side_force():
    """The larger the weight of the net force, the smaller it is (same exact torque)."""
    points, directions = _spanning_random_set(8, seed=11)
    t = np.array([0.3, -0.2, 0.5])
    sides = [np.linalg.norm(select_thrusters(t, points, directions, 1e3, force_weight=w).force)
             for w in (0.0, 1.0, 10.0)]
    assert sides[0] > sides[1] > sides[2]


def test_six_single_thrusters_side_force_by_hand():
    """One thruster per signed axis: torque 0.2 about z needs f = 0.2 / 0.5 = 0.4 N of the thruster at
    (0.5, 0, 0) along +y, whose net force (0, 0.4, 0) no other thruster can cancel without torque."""
    points = [[0, 0.5, 0], [0, 0.5, 0], [0, 0, 0.5], [0, 0, 0.5], [0.5, 0, 0], [0.5, 0, 0]]
    directions = [[0, 0, 1], [0, 0, -1], [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]]
    selection = ThrusterSelection(points, directions, 1.0, force_weight=10.0)
    out = selection.step(0.1, {"torque_command_x": 0.0, "torque_command_y": 0.0, "torque_command_z": 0.2})
    assert out["thruster_5_force_command"] == pytest.approx(0.4, rel=1e-12)
    assert [out[n] for n in axis_names("side_force")] == pytest.approx([0.0, 0.4, 0.0], abs=1e-12)


def test_a_set_without_negative_z_torque_is_refused_naming_the_axis():
    """The twelve couples without the -z couple cannot produce -z torque (and only that axis)."""
    points, directions = couples()
    keep = list(range(10))
    assert missing_torque_axes(thruster_torque_matrix(points[keep], directions[keep])[0]) == ["-z"]
    with pytest.raises(ValueError, match=r"cannot produce torque along -z \("):
        ThrusterSelection(points[keep], directions[keep], 1.0)
    with pytest.raises(ValueError, match=r"along \+x, -x, \+y, -y, \+z, -z"):
        select_thrusters([0, 0, 1.0], [[1, 0, 0]] * 4, [[1, 0, 0]] * 4, 1.0)    # no torque at all


# ---------------------------------------------------------------------------
# 6. the selection block and the thruster chain
# ---------------------------------------------------------------------------

def test_thruster_selection_block_round_trip():
    """step(): the force commands rebuild the commanded torque through A (hand matrix of `couples`),
    no side force, no torque error; its nlsys gives the same outputs."""
    points, directions = couples()
    names = [f"jet_{i}" for i in range(12)]
    selection = ThrusterSelection(points, directions, 0.5, names=names)
    command = {"torque_command_x": 0.04, "torque_command_y": -0.02, "torque_command_z": 0.01}
    out = selection.step(0.1, command)
    assert sorted(out) == sorted([n + "_force_command" for n in names] + axis_names("side_force")
                                 + axis_names("torque_error"))
    forces = np.array([out[n + "_force_command"] for n in names])
    hand_a = np.kron(np.eye(3), [0.5, 0.5, -0.5, -0.5])
    np.testing.assert_allclose(hand_a @ forces, [0.04, -0.02, 0.01], atol=1e-15)
    assert all(0 <= f <= 0.5 for f in forces)
    np.testing.assert_allclose([out[n] for n in axis_names("side_force") + axis_names("torque_error")], 0.0,
                               atol=1e-15)
    assert selection.step(0.1, command) == out                     # same command, same outputs
    system = selection.as_nlsys()
    np.testing.assert_allclose(system.output(0.0, [], [0.04, -0.02, 0.01]),
                               [out[n] for n in system.output_labels], atol=1e-15)


def test_one_sided_modulator_never_fires_negative():
    """Km = 4.5, tau = 0.15 s, U_on = 0.45, h = 0.36, E = 0.2, dt = 0.1 s (hand, decay e^{-2/3}):
    filter 0 -> 0.9 (1 - e^{-2/3}) = 0.438 -> 0.663 (fires) -> -3.6 + 4.263 e^{-2/3} = -1.411 <= -U_on:
    the two-sided modulator fires -1 at step 4, the one-sided one stays off."""
    parameters = (4.5, 0.15, 0.45, 0.36)
    two, one = PWPFModulator(*parameters), OneSidedPWPFModulator(*parameters)
    firing_two = [two.step(0.1, {"command": 0.2})["firing"] for _ in range(4)]
    firing_one = [one.step(0.1, {"command": 0.2})["firing"] for _ in range(40)]
    assert firing_two == [0.0, 0.0, 1.0, -1.0]
    assert firing_one[:4] == [0.0, 0.0, 1.0, 0.0]
    assert set(firing_one) == {0.0, 1.0}


def test_thruster_chain_mean_torque_follows_the_command():
    """A constant torque command through selection -> PWPF -> on/off thrusters, 20 s at 2 ms.

    Sources: each firing thruster's duty over whole cycles (second to last
    firing onset) = pwpf_duty_cycle(f / thrust) to 2 % (tau = 1.5 s: ~250
    steps a cycle); and, by hand, over a cycle the filter returns to its value,
    so mean(Km (E - firing) - f) = 0 with f between U_off and U_on: the duty is
    in [E - U_on / Km, E - U_off / Km].  So the mean couple torque is within
    arm * 2 thrust * U_on / Km of the command, and each couple fires in step
    (no net force).
    """
    points, directions = couples()
    thrust, pwpf = 0.1, dict(gain=4.5, time_constant_s=1.5, on_threshold=0.45, hysteresis=0.36)
    selection = ThrusterSelection(points, directions, thrust)
    blocks = thruster_chain(selection, **pwpf)
    assert len(blocks) == 1 + 3 * 12
    command = {"torque_command_x": 0.03, "torque_command_y": -0.05, "torque_command_z": 0.07}
    dt, n = 2e-3, 10_000
    forces = np.empty((n, 12))
    side = np.empty((n, 3))
    for k in range(n):
        signals = dict(command)
        for block in blocks:
            signals.update(block.step(dt, signals))
        forces[k] = [signals[name] for name in selection.names]
        side[k] = selection.force_matrix @ forces[k]
    assert set(np.unique(forces)) == {0.0, thrust}                  # one-sided on/off
    np.testing.assert_allclose(side, 0.0, atol=1e-15)
    e = selection.select([0.03, -0.05, 0.07]).forces / thrust
    assert sorted(np.round(e, 12)) == [0.0] * 6 + [0.3] * 2 + [0.5] * 2 + [0.7] * 2
    duty = np.zeros(12)
    for j in np.nonzero(e)[0]:
        on = forces[:, j] > 0
        onsets = np.nonzero(on[1:] & ~on[:-1])[0] + 1
        assert len(onsets) > 10
        duty[j] = np.mean(on[onsets[1]:onsets[-1]])
        assert duty[j] == pytest.approx(pwpf_duty_cycle(e[j], **pwpf), rel=2e-2)
        assert e[j] - 0.45 / 4.5 - 0.01 < duty[j] < e[j] - 0.09 / 4.5 + 0.01
    torque = selection.torque_matrix @ (thrust * duty)
    np.testing.assert_allclose(torque, [0.03, -0.05, 0.07], rtol=0, atol=0.5 * 2 * thrust * 0.45 / 4.5)


def test_thruster_chain_holds_a_rigid_body_in_closed_loop():
    """Rigid body + PD (rate feedback) + selection + PWPF + twelve on/off thrusters, from 0.05 rad per
    axis: the body comes to rest inside the modulators' dead band.

    Source, by hand: a constant error theta_i gives the couple torque Kp theta_i = J_ii w^2 theta_i,
    i.e. E = J_ii w^2 theta_i / (2 arm thrust) per thruster, which never fires while Km E < U_on:
    rest is possible only for |theta_i| < 2 arm thrust U_on / (Km J_ii w^2) (1, 0.83, 0.71 mrad).
    """
    points, directions = couples()
    thrust, w, km, u_on = 0.1, 1.0, 4.5, 0.45
    selection = ThrusterSelection(points, directions, thrust)
    inertia = np.diag([10.0, 12.0, 14.0])
    dt = 0.02
    body = rigid_body(inertia, selection.torque_matrix, selection.names)
    k = discrete_three_axis(three_axis_pd(inertia, w, 0.8, rate_feedback=True), dt)
    blocks = [ThreeAxisController(k)] + thruster_chain(selection, km, 0.1, u_on, 0.36)
    x0 = np.array([0.05, 0.0, -0.05, 0.0, 0.05, 0.0])
    result = ClosedLoop(body, dt, blocks, record=axis_names("attitude") + axis_names("rate")).run(3000, x0=x0)
    for i, (name, rate) in enumerate(zip(axis_names("attitude"), axis_names("rate"))):
        dead_band = 2 * 0.5 * thrust * u_on / (km * inertia[i, i] * w**2)
        assert np.max(np.abs(result[name][-500:])) < dead_band
        assert np.max(np.abs(result[rate][-500:])) < 1e-12                 # at rest


# ---------------------------------------------------------------------------
# 7. invalid parameters and docstring examples
# ---------------------------------------------------------------------------

POINTS, DIRECTIONS = couples()


@pytest.mark.parametrize("build, name", [
    (lambda: three_axis_pd([[1, 0, 0], [0.5, 1, 0], [0, 0, 1]], 0.1), "symmetric"),
    (lambda: three_axis_pd([[1, 2, 0], [2, 1, 0], [0, 0, 1]], 0.1), "positive definite"),
    (lambda: three_axis_pd(np.eye(2), 0.1), r"inertia must have shape \(3, 3\)"),
    (lambda: three_axis_pd([1.0, -1.0, 1.0], 0.1), r"inertia\[y\]"),
    (lambda: three_axis_pd(np.eye(3), [0.1, -0.1, 0.1]), r"bandwidth_rad_s\[y\]"),
    (lambda: three_axis_pd(np.eye(3), 0.1, damping=0.0), "damping"),
    (lambda: three_axis_pd(np.eye(3), 0.1, gains="diag"), "gains"),
    (lambda: three_axis_pd(np.eye(3), 0.1, derivative_filter=-1.0), "derivative_filter"),
    (lambda: three_axis_pid(np.eye(3), 0.1, integral_ratio=0.0), "integral_ratio"),
    (lambda: gain_matrix_controller(np.eye(3), np.eye(3)), "derivative_filter_rad_s"),
    (lambda: gain_matrix_controller(np.eye(3), [[np.nan] * 3] * 3, rate_feedback=True), "kd"),
    (lambda: discrete_three_axis(three_axis_pd(np.eye(3), 0.1), 0.0), "dt"),
    (lambda: ThreeAxisController(three_axis_pd(np.eye(3), 0.1)), "discrete-time"),
    (lambda: attitude_error([0, 0], [0, 0, 0]), "commanded"),
    (lambda: attitude_error([0, 0, 0], [0, np.nan, 0]), "measured"),
    (lambda: attitude_error([0, 0, 0], [0, 0, 0], frame="inertial"), "frame"),
    (lambda: ThrusterSelection(POINTS[:, :2], DIRECTIONS, 1.0), "points"),
    (lambda: ThrusterSelection(POINTS, DIRECTIONS[:5], 1.0), "directions"),
    (lambda: ThrusterSelection(POINTS, np.where(np.arange(12)[:, None] == 2, 0.0, DIRECTIONS), 1.0),
     r"directions\[2\]"),
    (lambda: ThrusterSelection(POINTS, DIRECTIONS, -1.0), "thrust"),
    (lambda: ThrusterSelection(POINTS, DIRECTIONS, [1.0] * 3 + [0.0] + [1.0] * 8), r"thrust\[3\]"),
    (lambda: ThrusterSelection(POINTS, DIRECTIONS, [1.0] * 11), "thrust"),
    (lambda: ThrusterSelection(POINTS, DIRECTIONS, 1.0, names=["a"] * 12), "names"),
    (lambda: ThrusterSelection(POINTS, DIRECTIONS, 1.0, force_weight=-1.0), "force_weight"),
    (lambda: ThrusterSelection(POINTS, DIRECTIONS, 1.0, saturation="none"), "saturation"),
    (lambda: ThrusterSelection(POINTS, DIRECTIONS, 1.0, centre=[0, np.inf, 0]), "centre"),
    (lambda: ThrusterSelection(POINTS, DIRECTIONS, 1.0).select([0.0, 1.0]), "torque_command"),
    (lambda: thruster_chain(ThrusterSelection(POINTS, DIRECTIONS, 1.0, suffix=""), 4.5, 0.15, 0.45, 0.36),
     "suffix"),
])
def test_invalid_parameters_raise_naming_them(build, name):
    """Invalid values raise ValueError whose message names the parameter (project style, rule 5)."""
    with pytest.raises(ValueError, match=name):
        build()


def test_three_axis_controller_rejects_other_step():
    """A controller designed at 0.5 s stepped at 0.25 s is an error, as for LinearController."""
    block = ThreeAxisController(discrete_three_axis(three_axis_pd(np.eye(3), 0.1), 0.5))
    with pytest.raises(ValueError, match="sample time"):
        block.step(0.25, dict.fromkeys(axis_names("attitude"), 0.0))


@pytest.mark.parametrize("module", [controllers.three_axis, controllers.thruster_selection])
def test_docstring_examples(module):
    """The examples in the docstrings run and give what they print."""
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0


def test_package_exports_the_three_axis_names():
    """`controllers` lists and resolves every public name of the two modules (lazily)."""
    import controllers
    expected = set(controllers.three_axis.__all__) | set(controllers.thruster_selection.__all__)
    assert set(controllers.__all__) == expected
    for name in expected:
        assert getattr(controllers, name) is getattr(
            controllers.three_axis if name in controllers.three_axis.__all__ else controllers.thruster_selection,
            name)


def test_a_non_finite_measurement_is_a_named_error():
    from controllers.three_axis import ThreeAxisController, discrete_three_axis, three_axis_pd
    block = ThreeAxisController(discrete_three_axis(three_axis_pd([1.0, 2.0, 3.0], 0.1), 0.5))
    with pytest.raises(ValueError, match="attitude_y"):
        block.step(0.5, {"attitude_x": 0.0, "attitude_y": float("nan"), "attitude_z": 0.0})
