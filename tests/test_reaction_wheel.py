"""controllers/reaction_wheel.py: the reaction wheel against hand-solved cases.

Independent sources (no expected value comes from the code under test):

* a rigid body J theta'' = torque stepped exactly with the torque held
  (H += torque dt, theta += H dt / J + torque dt^2 / (2 J)): its momentum
  plus the wheel's must stay what it was;
* the speed ramp w = tau t / I_w to the limit by hand (frictionless), the
  viscous spin-down w0 exp(-c t / I_w), and the Coulomb stop at
  t = I_w w0 / tau_c, by hand;
* the viscous spin-up toward (tau - tau_c) / c, by hand.
"""

import math

import numpy as np
import pytest

from controllers.closed_loop import ClosedLoop
from controllers.reaction_wheel import ReactionWheel


def run(wheel, commands, dt):
    out = [wheel.step(dt, {"torque_command": c}) for c in commands]
    return (np.array([o["torque"] for o in out]), np.array([o["wheel_speed"] for o in out]),
            np.array([o["wheel_momentum"] for o in out]))


def test_the_body_receives_the_command_when_no_limit_acts():
    wheel = ReactionWheel(inertia=0.02, max_torque=1e-2, max_speed_rad_s=600.0)
    torque, speed, momentum = run(wheel, [3e-3, -1e-3, 0.0, 2e-3], dt=0.5)
    np.testing.assert_allclose(torque, [3e-3, -1e-3, 0.0, 2e-3], rtol=1e-12, atol=1e-18)
    # the wheel turns the other way: w = -integral tau dt / I_w
    np.testing.assert_allclose(speed, -np.cumsum([3e-3, -1e-3, 0.0, 2e-3]) * 0.5 / 0.02, rtol=1e-12)
    np.testing.assert_allclose(momentum, 0.02 * speed, rtol=1e-15)
    assert wheel.momentum == momentum[-1] and wheel.speed_rad_s == speed[-1]


def test_torque_limit():
    wheel = ReactionWheel(inertia=0.02, max_torque=1e-2, max_speed_rad_s=600.0)
    torque, speed, _ = run(wheel, [5.0, -5.0, -5.0], dt=1.0)
    np.testing.assert_allclose(torque, [1e-2, -1e-2, -1e-2], rtol=1e-12)
    np.testing.assert_allclose(speed, [-0.5, 0.0, 0.5], atol=1e-12)


def test_saturation_at_the_speed_limit_by_hand():
    # frictionless: w = -tau t / I_w reaches -100 rad/s at t = 100 * 0.02 / 1e-2 = 200 s, i.e. 0.3 s into step 133
    wheel = ReactionWheel(inertia=0.02, max_torque=1e-2, max_speed_rad_s=100.0)
    dt = 1.5
    torque, speed, _ = run(wheel, [1e-2] * 200, dt)
    k = int(200 // dt)                                        # the step in which the limit is reached
    np.testing.assert_allclose(torque[:k], 1e-2, rtol=1e-12)
    assert torque[k] == pytest.approx(1e-2 * (200 - k * dt) / dt, rel=1e-9)      # part of the step
    np.testing.assert_array_equal(torque[k + 1:], 0.0)
    assert speed[-1] == -100.0 and wheel.peak_speed_rad_s == 100.0
    assert wheel.peak_momentum == pytest.approx(2.0, rel=1e-15)
    # commanding further does nothing; commanding back unloads it at once
    t_more, _, _ = run(wheel, [5e-3], dt)
    t_back, s_back, _ = run(wheel, [-4e-3], dt)
    assert t_more[0] == 0.0 and t_back[0] == pytest.approx(-4e-3, rel=1e-9)
    assert s_back[0] == pytest.approx(-100.0 + 4e-3 * dt / 0.02, rel=1e-12)


def test_at_the_limit_with_friction_the_wheel_is_held_and_the_body_gets_nothing():
    wheel = ReactionWheel(inertia=0.02, max_torque=1e-2, max_speed_rad_s=50.0, viscous_friction=1e-5,
                          coulomb_friction=1e-4, initial_speed_rad_s=-50.0)
    torque, speed, _ = run(wheel, [5e-3] * 10, 0.1)
    np.testing.assert_array_equal(speed, -50.0)
    np.testing.assert_array_equal(torque, 0.0)
    # with a command too weak to hold the speed against friction (5e-4 + 1e-4 > 5e-4), it slows down
    wheel.reset()
    torque, speed, _ = run(wheel, [5e-4], 0.1)
    assert -50.0 < speed[0] and torque[0] < 0


def test_viscous_spin_down_by_hand():
    inertia, c, w0 = 0.02, 1e-4, 300.0
    wheel = ReactionWheel(inertia, 1e-2, 600.0, viscous_friction=c, initial_speed_rad_s=w0)
    dt = 7.3                                                    # long steps: the stepping is exact
    _, speed, momentum = run(wheel, [0.0] * 50, dt)
    t = dt * np.arange(1, 51)
    np.testing.assert_allclose(speed, w0 * np.exp(-c * t / inertia), rtol=1e-12)
    # its momentum goes into the body: body torque = -dh/dt, positive for a wheel slowing from +w
    wheel.reset()
    torque, _, _ = run(wheel, [0.0], dt)
    assert torque[0] == pytest.approx(inertia * w0 * (1 - math.exp(-c * dt / inertia)) / dt, rel=1e-12)


def test_coulomb_stop_time_by_hand_and_the_wheel_stays_stopped():
    inertia, coulomb, w0 = 0.02, 1e-3, 30.0
    wheel = ReactionWheel(inertia, 1e-2, 600.0, coulomb_friction=coulomb, initial_speed_rad_s=w0)
    stop = inertia * w0 / coulomb                               # 600 s
    dt = 7.0                                                    # the stop falls 5 s into step 86
    _, speed, _ = run(wheel, [0.0] * 100, dt)
    t = dt * np.arange(1, 101)
    np.testing.assert_allclose(speed, np.maximum(w0 - coulomb * t / inertia, 0.0), rtol=1e-12, atol=1e-12)
    assert speed[int(stop // dt)] == 0.0 and np.all(speed[int(stop // dt):] == 0.0)
    # static friction: a command up to tau_c leaves it stopped and passes no torque; above it, it starts
    torque, speed, _ = run(wheel, [coulomb, -coulomb], dt)
    np.testing.assert_array_equal(speed, 0.0)
    np.testing.assert_array_equal(torque, 0.0)
    torque, speed, _ = run(wheel, [3 * coulomb], 1.0)
    assert speed[0] == pytest.approx(-2 * coulomb / inertia, rel=1e-12)
    assert torque[0] == pytest.approx(2 * coulomb, rel=1e-12)   # the body gets command minus friction


def test_viscous_and_coulomb_spin_up_and_reversal_by_hand():
    inertia, c, coulomb, tau = 0.02, 1e-4, 1e-3, 4e-3
    wheel = ReactionWheel(inertia, 1e-2, 600.0, viscous_friction=c, coulomb_friction=coulomb,
                          initial_speed_rad_s=5.0)
    # from +5 rad/s, motor torque -4e-3 on the wheel: w' = (-tau - tau_c - c w) / I_w until it stops at
    # t1 = I_w / c ln((w0 + (tau + tau_c) / c) / ((tau + tau_c) / c)); then w' = (-tau + tau_c - c w) / I_w
    w_eq1, w_eq2 = -(tau + coulomb) / c, -(tau - coulomb) / c
    t1 = inertia / c * math.log((5.0 - w_eq1) / (0.0 - w_eq1))
    dt = 1.0 + t1
    _, speed, _ = run(wheel, [tau], dt)
    assert speed[0] == pytest.approx(w_eq2 * (1 - math.exp(-c * (dt - t1) / inertia)), rel=1e-12)


@pytest.mark.parametrize("friction", [(0.0, 0.0), (2e-5, 3e-4)])
def test_momentum_is_conserved_with_a_rigid_body(friction):
    # J theta'' = torque, stepped exactly with the wheel's mean torque held over each step
    inertia_body, dt = 50.0, 0.25
    wheel = ReactionWheel(inertia=0.02, max_torque=1e-2, max_speed_rad_s=40.0, viscous_friction=friction[0],
                          coulomb_friction=friction[1], initial_speed_rad_s=12.0)
    rng = np.random.default_rng(3)
    commands = np.concatenate([rng.uniform(-2e-2, 2e-2, 500), np.full(800, 9e-3), np.full(300, -9e-3),
                               np.zeros(400)])       # random, through both the torque and speed limits, coast
    h_body, theta = 0.0, 0.0
    total = []
    hit_limit = False
    for command in commands:
        out = wheel.step(dt, {"torque_command": command})
        torque = out["torque"]
        theta += h_body / inertia_body * dt + torque * dt**2 / (2 * inertia_body)
        h_body += torque * dt
        total.append(h_body + wheel.momentum)
        hit_limit |= abs(wheel.speed_rad_s) == 40.0
    assert hit_limit
    np.testing.assert_allclose(total, 0.02 * 12.0, rtol=0, atol=1e-13)


def test_in_the_closed_loop_a_wheel_drives_the_plant():
    from controllers.attitude import LinearController, discrete_controller, pd_controller
    from statespace import Satellite, plant
    sat = Satellite.ats_d()
    g = plant(sat, modes=0)
    dt = 0.5
    wheel = ReactionWheel(inertia=2e-3, max_torque=1e-3, max_speed_rad_s=600.0)
    control = LinearController(discrete_controller(pd_controller(sat.total_inertia, 0.01), dt),
                               reference=lambda t: 1e-3, output="torque_command")
    result = ClosedLoop(g, dt, [control, wheel], record=["attitude", "torque", "wheel_momentum"]).run(4000)
    assert abs(result["attitude"][-1] - 1e-3) < 2e-5
    # the rigid body's momentum J theta' and the wheel's add to zero
    rate = np.gradient(result["attitude"], dt)
    assert abs(sat.total_inertia * rate[-2] + result["wheel_momentum"][-2]) < 1e-3 * np.max(
        np.abs(result["wheel_momentum"]))


@pytest.mark.parametrize("kwargs, name", [
    (dict(inertia=0.0), "inertia"), (dict(max_torque=-1.0), "max_torque"), (dict(max_speed_rad_s=math.nan),
                                                                            "max_speed_rad_s"),
    (dict(viscous_friction=-1e-3), "viscous_friction"), (dict(coulomb_friction=2.0), "coulomb_friction"),
    (dict(initial_speed_rad_s=700.0), "initial_speed_rad_s")])
def test_bad_parameters_name_themselves_and_their_range(kwargs, name):
    args = dict(inertia=0.02, max_torque=1.0, max_speed_rad_s=600.0) | kwargs
    with pytest.raises(ValueError, match=f"{name}.*range"):
        ReactionWheel(**args)
