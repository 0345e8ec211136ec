"""Attitude controllers, thruster models, sensors and the fixed-step closed loop.

Independent sources used here (no expected value comes from the code under
test):

* python-control's own machinery: ``control.c2d`` (matrix-exponential ZOH) of
  the plant, ``control.interconnect`` of the discrete plant and the negated
  discrete controller, ``control.forced_response`` of that loop; and
  ``control.feedback`` / ``control.damp`` for the PD design;
* the characteristic polynomial J s^2 + Kd s + Kp of a PD loop around a rigid
  inertia, solved by the quadratic formula by hand;
* the PWPF modulator's static characteristic, derived by hand below from the
  exact exponential charge / discharge of its first-order filter between the
  trigger's thresholds;
* hand-computed Schmitt trigger thresholds (U_on, U_on - h);
* the exact per-step mean of thrust (1 - exp(-t / tau)) over [t_k, t_k + dt],
  integrated by hand;
* elementary statistics (standard error of a mean, of a standard deviation).
"""

import math

import control
import numpy as np
import pytest

from controllers.attitude import (LinearController, discrete_controller, pd_controller, pd_gains,
                                  pid_controller, pid_gains)
from controllers.closed_loop import ClosedLoop
from controllers.sensors import Sensor
from controllers.thrusters import (OnOffThruster, PWPFModulator, SchmittTrigger, TriangularIntensity,
                                   pwpf_duty_cycle)
from statespace import Satellite, plant

ATS_D_PERIOD_S = 68.97


# ---------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------

class ArrayDisturbance:
    """A block that plays back a precomputed array on the ``thruster`` input, one sample per step."""

    def __init__(self, samples, output="thruster"):
        self.samples = np.asarray(samples, float)
        self.output = output
        self.k = 0

    def reset(self):
        self.k = 0

    def step(self, dt, signals):
        value = float(self.samples[self.k])
        self.k += 1
        return {self.output: value}


@pytest.fixture(scope="module")
def satellite():
    return Satellite.ats_d()


@pytest.fixture(scope="module")
def flexible_plant(satellite):
    return plant(satellite, modes=10, zeta=1e-3)


def python_control_loop(g, controller, dt, outputs):
    """The same loop built only with python-control: c2d(g) in feedback with -controller."""
    gd = control.c2d(g, dt, "zoh")
    negated = control.ss(-1 * controller, inputs=["attitude"], outputs=["torque"], name="negated")
    return control.interconnect([gd, negated], inplist=["thruster"], outlist=list(outputs),
                                check_unused=False)


# ---------------------------------------------------------------------------
# 1. linear closed loop vs python-control
# ---------------------------------------------------------------------------

def _triangle(n, dt):
    return TriangularIntensity(1e-6, ATS_D_PERIOD_S / 3, ATS_D_PERIOD_S).value(np.arange(n) * dt)


def _random(n, dt):
    return 1e-6 * np.random.default_rng(20240601).standard_normal(n)


@pytest.mark.parametrize("kind, delay, disturbance", [
    ("pd", False, _triangle),
    ("pd", True, _triangle),
    ("pid", False, _triangle),
    ("pd", False, _random),
    ("pid", True, _random),
])
def test_linear_closed_loop_matches_python_control(satellite, flexible_plant, kind, delay, disturbance):
    """ClosedLoop(plant, [LinearController, disturbance]) equals python-control's own loop.

    Source: python-control. The discrete plant is ``control.c2d(g, dt, 'zoh')``
    (a matrix exponential, not `statespace.discretize`), the controller enters
    negated (LinearController applies torque = -K attitude), the two are joined
    by ``control.interconnect`` and simulated with ``control.forced_response``
    on the same disturbance samples.  In both, at step k: y_k = C x_k, then
    u_k = Cc xc_k + Dc y_k, then the states update.  Agreement to 1e-10 of the
    largest |signal|.  (With delay=True this loop is mildly unstable at
    dt = 0.5 s -- a pole |z| ~ 1.0017 near 0.28 rad/s, spillover into a
    flexible mode -- which only makes the comparison stricter.)
    """
    dt, n = 0.5, 4000
    j = satellite.total_inertia
    continuous = (pd_controller(j, 0.003, 0.7) if kind == "pd" else pid_controller(j, 0.003, 0.7))
    controller = discrete_controller(continuous, dt, delay=delay)
    d = disturbance(n, dt)
    names = ["attitude", "root_moment_1", "tip_deflection_1", "torque"]

    result = ClosedLoop(flexible_plant, dt, [LinearController(controller), ArrayDisturbance(d)],
                        record=names).run(n)

    loop = python_control_loop(flexible_plant, controller, dt, names)
    reference = control.forced_response(loop, T=np.arange(n) * dt, U=d)
    np.testing.assert_allclose(result.time, np.arange(n) * dt, rtol=0, atol=1e-12)
    for i, name in enumerate(names):
        expected = reference.outputs[i]
        scale = np.max(np.abs(expected))
        assert scale > 0
        error = np.max(np.abs(result[name] - expected)) / scale
        assert error < 1e-10, f"{name}: relative error {error:.3e}"


def test_closed_loop_rejects_unknown_record_name(flexible_plant):
    """record=['attitude', 'bogus']: a ValueError that quotes 'bogus' (project style: named signals)."""
    loop = ClosedLoop(flexible_plant, 0.5, [], record=["attitude", "bogus"])
    with pytest.raises(ValueError, match="bogus"):
        loop.run(3)


def test_linear_controller_rejects_other_step(satellite, flexible_plant):
    """A controller designed at 0.5 s stepped at 0.25 s is an error (hand: 0.25 != 0.5)."""
    controller = LinearController(discrete_controller(pd_controller(satellite.total_inertia, 0.003), 0.5))
    with pytest.raises(ValueError, match="sample time"):
        ClosedLoop(flexible_plant, 0.25, [controller]).run(2)


# ---------------------------------------------------------------------------
# 2. PD / PID design
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("inertia, w_c, zeta_c", [
    (16812.632070529602, 0.003, 0.7),   # ATS-D total inertia
    (1.0, 0.01, 0.3),
    (250.0, 2.0, 0.9),
])
def test_pd_gains_place_the_rigid_body_poles(inertia, w_c, zeta_c):
    """J s^2 + Kd s + Kp has natural frequency w_c and damping zeta_c.

    Source: the quadratic formula by hand, s = (-Kd +- sqrt(Kd^2 - 4 J Kp)) / (2 J),
    whence |s| = sqrt(Kp / J) and -Re s / |s| = Kd / (2 sqrt(J Kp)); and
    numpy.roots of the same 2nd-order polynomial.  Also the hand gains
    Kp = J w^2, Kd = 2 zeta J w.
    """
    kp, kd = pd_gains(inertia, w_c, zeta_c)
    assert kp == pytest.approx(inertia * w_c**2, rel=1e-14)
    assert kd == pytest.approx(2 * zeta_c * inertia * w_c, rel=1e-14)
    disc = complex(kd**2 - 4 * inertia * kp)
    roots = [(-kd + s * disc**0.5) / (2 * inertia) for s in (1, -1)]
    for r in list(roots) + list(np.roots([inertia, kd, kp])):
        assert abs(r) == pytest.approx(w_c, rel=1e-12)
        assert -r.real / abs(r) == pytest.approx(zeta_c, rel=1e-12)


@pytest.mark.parametrize("w_c, zeta_c", [(0.003, 0.7), (0.01, 0.3), (0.5, 0.9)])
def test_pd_controller_closed_loop_poles_with_python_control(satellite, w_c, zeta_c):
    """control.damp of feedback(K(s)/(J s^2), 1): dominant poles at w_c, zeta_c to ~1e-4.

    Source: python-control (feedback, damp).  With derivative_filter = 1e6 the
    filter pole at 1e6 w_c shifts the dominant pair by O(1e-6); the third pole
    is that filter pole.
    """
    j = satellite.total_inertia
    k = pd_controller(j, w_c, zeta_c, derivative_filter=1e6)
    closed = control.feedback(k * control.tf(1, [j, 0, 0]), 1)
    wn, zeta, poles = control.damp(closed, doprint=False)
    dominant = np.argsort(wn)[:2]
    np.testing.assert_allclose(wn[dominant], w_c, rtol=1e-4)
    np.testing.assert_allclose(zeta[dominant], zeta_c, rtol=1e-4)
    assert np.min(np.delete(wn, dominant)) > 1e5 * w_c


def test_pid_gains_by_hand():
    """Kp = J w^2, Ki = J w^3 / ratio, Kd = 2 zeta J w (hand, J = 16812.6, w = 0.003, ratio = 10 and 4)."""
    j, w, z = 16812.632070529602, 0.003, 0.7
    for ratio in (10.0, 4.0):
        kp, ki, kd = pid_gains(j, w, z, ratio)
        assert kp == pytest.approx(j * 9e-6, rel=1e-14)
        assert ki == pytest.approx(j * 2.7e-8 / ratio, rel=1e-14)
        assert kd == pytest.approx(2 * 0.7 * j * 0.003, rel=1e-14)


# ---------------------------------------------------------------------------
# 3. PWPF static duty cycle
# ---------------------------------------------------------------------------

PWPF = dict(gain=4.5, time_constant_s=0.15, on_threshold=0.45, hysteresis=0.36)


def hand_pwpf_duty(e, km, tau, u_on, h):
    """Static PWPF characteristic derived by hand.

    Filter f' = (Km (E - firing) - f) / tau.  Off (firing 0): f rises from
    U_off towards Km E and reaches U_on after T_off = tau ln[(Km E - U_off) /
    (Km E - U_on)].  On (firing 1): f falls from U_on towards Km (E - 1) and
    reaches U_off after T_on = tau ln[(U_on - Km (E - 1)) / (U_off - Km (E - 1))].
    duty = T_on / (T_on + T_off); U_off = U_on - h.
    """
    u_off = u_on - h
    t_on = tau * math.log((u_on - km * (e - 1)) / (u_off - km * (e - 1)))
    t_off = tau * math.log((km * e - u_off) / (km * e - u_on))
    return t_on / (t_on + t_off)


def _run_pwpf(command, dt, steps):
    modulator = PWPFModulator(**PWPF)
    firing = np.empty(steps)
    inputs = {"command": command}
    for k in range(steps):
        firing[k] = modulator.step(dt, inputs)["firing"]
    return firing


@pytest.mark.parametrize("command", [0.15, 0.3, 0.5, 0.8, 0.95, -0.5])
def test_pwpf_static_duty_cycle(command):
    """Measured firing duty of PWPFModulator (dt = 1e-4 s, 20 s) = the hand characteristic to 1e-2.

    Source: `hand_pwpf_duty` (derived in its docstring).  The duty is measured
    over whole cycles: from the second firing onset to the last one.  The
    sign of the command selects the sign of the firing.
    """
    dt, steps = 1e-4, 200_000
    firing = _run_pwpf(command, dt, steps)
    assert set(np.unique(firing)) == {0.0, math.copysign(1.0, command)}
    onsets = np.nonzero((firing[1:] != 0) & (firing[:-1] == 0))[0] + 1
    assert len(onsets) > 50
    measured = np.mean(np.abs(firing[onsets[1]:onsets[-1]]))
    expected = hand_pwpf_duty(abs(command), PWPF["gain"], PWPF["time_constant_s"],
                              PWPF["on_threshold"], PWPF["hysteresis"])
    assert measured == pytest.approx(expected, rel=1e-2)


def test_pwpf_no_firing_below_dead_band():
    """Km E = 4.5 * 0.09 = 0.405 < U_on = 0.45: the filter settles below U_on, never fires (hand)."""
    firing = _run_pwpf(0.09, 1e-4, 200_000)
    assert not np.any(firing)
    assert pwpf_duty_cycle(0.09, **PWPF) == 0.0


@pytest.mark.parametrize("command", [0.11, 0.15, 0.3, 0.5, 0.8, 0.95, 0.999, -0.3])
def test_pwpf_duty_cycle_function_matches_hand_formula(command):
    """controllers.thrusters.pwpf_duty_cycle = `hand_pwpf_duty` to 1e-12 (the sign of E is irrelevant)."""
    expected = hand_pwpf_duty(abs(command), PWPF["gain"], PWPF["time_constant_s"],
                              PWPF["on_threshold"], PWPF["hysteresis"])
    assert pwpf_duty_cycle(command, **PWPF) == pytest.approx(expected, rel=1e-12, abs=0)


# ---------------------------------------------------------------------------
# 4. Schmitt trigger on a slow ramp
# ---------------------------------------------------------------------------

def _ramp(step):
    """0 -> 2 -> -2 -> 2 in increments of `step`."""
    up = np.arange(0, round(2 / step) + 1) * step
    down = 2 - np.arange(1, round(4 / step) + 1) * step
    up_again = -2 + np.arange(1, round(4 / step) + 1) * step
    return np.concatenate([up, down, up_again])


def test_schmitt_trigger_switching_thresholds():
    """On a ramp 0 -> 2 -> -2 -> 2 (step 1e-3), U_on = 1.0, h = 0.4, the output switches at

    +1.0 (on, rising), 0.6 (off, falling), -1.0 (on negative, falling),
    -0.6 (off, rising), +1.0 (on, rising), each within one ramp step.
    Source: the hand thresholds U_on and U_off = U_on - h.
    """
    step = 1e-3
    ramp = _ramp(step)
    trigger = SchmittTrigger(1.0, 0.4)
    out = np.array([trigger.step(0.01, {"command": v})["firing"] for v in ramp])
    changes = np.nonzero(np.diff(np.concatenate([[0.0], out])))[0]
    assert [out[i] for i in changes] == [1.0, 0.0, -1.0, 0.0, 1.0]
    np.testing.assert_allclose(ramp[changes], [1.0, 0.6, -1.0, -0.6, 1.0], rtol=0, atol=step * 1.0001)
    # and on the correct side of each threshold
    assert ramp[changes[0]] >= 1.0 and ramp[changes[1]] < 0.6
    assert ramp[changes[2]] <= -1.0 and ramp[changes[3]] > -0.6


# ---------------------------------------------------------------------------
# 5. on-off thruster
# ---------------------------------------------------------------------------

def _pulse_response(thruster, dt, steps, command=1.0):
    return np.array([thruster.step(dt, {"firing": command if k == 0 else 0.0})["force"]
                     for k in range(steps)])


def test_thruster_minimum_on_time_three_samples():
    """A one-sample command with min_on_time_s = 3 dt holds the force for 3 samples (count, by hand).

    Impulse = thrust * min_on_time = 2 * 0.3 = 0.6; one firing counted.
    """
    dt = 0.1
    thruster = OnOffThruster(2.0, min_on_time_s=3 * dt)
    force = _pulse_response(thruster, dt, 10)
    np.testing.assert_array_equal(force, [2.0, 2.0, 2.0, 0, 0, 0, 0, 0, 0, 0])
    assert thruster.impulse == pytest.approx(2.0 * 3 * dt, rel=1e-12)
    assert thruster.firings == 1


@pytest.mark.parametrize("dt, samples", [(0.01, 10), (0.1, 10), (0.05, 6)])
def test_thruster_minimum_on_time_exact_multiple(dt, samples):
    """min_on_time_s = samples * dt (an exact multiple) holds exactly `samples` samples (hand count)."""
    thruster = OnOffThruster(1.0, min_on_time_s=samples * dt)
    force = _pulse_response(thruster, dt, samples + 5)
    assert np.count_nonzero(force) == samples
    assert thruster.impulse == pytest.approx(samples * dt, rel=1e-12)


def test_thruster_firing_count_sign_and_lever_arm():
    """Firings count each new firing; sign(firing) selects the direction; lever_arm scales the output.

    Hand: commands +1, +1, 0, -0.3, 0, +5 with thrust 2 and arm 1.5 give
    force 3, 3, 0, -3, 0, 3 and three firings; impulse = 2 * 4 dt (without the arm).
    """
    dt = 0.5
    thruster = OnOffThruster(2.0, lever_arm=1.5)
    commands = [1.0, 1.0, 0.0, -0.3, 0.0, 5.0]
    force = [thruster.step(dt, {"firing": c})["force"] for c in commands]
    assert force == [3.0, 3.0, 0.0, -3.0, 0.0, 3.0]
    assert thruster.firings == 3
    assert thruster.impulse == pytest.approx(2.0 * 4 * dt, rel=1e-14)
    # direct reversal +1 -> -1 is a new firing
    thruster.reset()
    force = [thruster.step(dt, {"firing": c})["force"] for c in (1.0, -1.0)]
    assert force == [3.0, -3.0] and thruster.firings == 2


def test_thruster_first_order_rise():
    """With rise_time_constant_s = tau, the per-step mean force is that of thrust (1 - exp(-t/tau)).

    Hand: (1/dt) int_{t_k}^{t_k+dt} F (1 - e^{-t/tau}) dt
          = F [1 - (tau/dt)(e^{-t_k/tau} - e^{-(t_k+dt)/tau})];
    impulse over T = n dt: F [T - tau (1 - e^{-T/tau})]; the mean over a long
    firing approaches F (e^{-20/0.3} ~ 1e-29 left).  Output scaled by the arm 1.5.
    """
    thrust, tau, dt, n, arm = 2.0, 0.3, 0.05, 400, 1.5
    thruster = OnOffThruster(thrust, rise_time_constant_s=tau, lever_arm=arm)
    force = np.array([thruster.step(dt, {"firing": 1.0})["force"] for _ in range(n)])
    t = np.arange(n) * dt
    expected = thrust * arm * (1 - tau / dt * (np.exp(-t / tau) - np.exp(-(t + dt) / tau)))
    np.testing.assert_allclose(force, expected, rtol=1e-12, atol=1e-14)
    assert force[-1] == pytest.approx(thrust * arm, rel=1e-14)
    total = n * dt
    assert thruster.impulse == pytest.approx(thrust * (total - tau * (1 - math.exp(-total / tau))), rel=1e-12)


# ---------------------------------------------------------------------------
# 6. invalid parameters
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("build, name", [
    (lambda: pd_gains(-1, 0.003), "inertia"),
    (lambda: pd_gains(100.0, -0.003), "bandwidth_rad_s"),
    (lambda: pd_gains(100.0, 0.003, -0.7), "damping"),
    (lambda: pid_gains(100.0, 0.003, 0.7, -10.0), "integral_ratio"),
    (lambda: SchmittTrigger(1.0, 1.5), "hysteresis"),
    (lambda: OnOffThruster(1.0, min_on_time_s=2.0, sample_time_s=1.0), "min_on_time_s"),
    (lambda: OnOffThruster(-1.0), "thrust"),
    (lambda: Sensor("attitude", noise_std=-1.0), "noise_std"),
    (lambda: Sensor("attitude", quantization=-0.1), "quantization"),
    (lambda: TriangularIntensity(1e-6, ATS_D_PERIOD_S, ATS_D_PERIOD_S), "rise_time_s"),
    (lambda: TriangularIntensity(1e-6, 70.0, ATS_D_PERIOD_S), "rise_time_s"),
    (lambda: PWPFModulator(0.0, 0.15, 0.45, 0.36), "gain"),
    (lambda: discrete_controller(pd_controller(1.0, 0.003), -0.5), "dt"),
])
def test_invalid_parameters_raise_naming_them(build, name):
    """Invalid values raise ValueError whose message names the parameter (project style, rule 5)."""
    with pytest.raises(ValueError, match=name):
        build()


def test_closed_loop_rejects_feed_through(satellite):
    """A plant built with static_correction=True has D != 0: ClosedLoop refuses it, naming D."""
    g = plant(satellite, modes=4, zeta=1e-3, static_correction=True)
    assert np.any(np.asarray(g.D) != 0)
    with pytest.raises(ValueError, match=r"feed-through \(D = 0\)"):
        ClosedLoop(g, 0.5, [])


@pytest.mark.parametrize("system", [
    pd_controller(1.0, 0.003),
    control.ss(pd_controller(1.0, 0.003)),
])
def test_linear_controller_rejects_continuous_system(system):
    """LinearController needs a discrete system (dt set): a continuous one is a ValueError."""
    with pytest.raises(ValueError, match="discrete-time"):
        LinearController(system)


# ---------------------------------------------------------------------------
# 7. sensor
# ---------------------------------------------------------------------------

def _measure(sensor, true_values):
    return np.array([sensor.step(0.1, {"attitude": v})["measured_attitude"] for v in true_values])


def test_sensor_seed_reproducible():
    """Same seed: identical noise, also after reset(); another seed: different noise."""
    truth = np.linspace(0, 1, 1000)
    a = _measure(Sensor("attitude", noise_std=0.01, seed=7), truth)
    sensor = Sensor("attitude", noise_std=0.01, seed=7)
    b = _measure(sensor, truth)
    sensor.reset()
    c = _measure(sensor, truth)
    d = _measure(Sensor("attitude", noise_std=0.01, seed=8), truth)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(a, c)
    assert np.any(a != d)


def test_sensor_bias_and_noise_statistics():
    """Over n = 1e5 samples: mean(measured - true) = bias within 4 sigma/sqrt(n); std = sigma within 2%.

    Source: the standard error of a mean (sigma/sqrt(n) = 3.2e-5 here) and of a
    standard deviation (sigma/sqrt(2n) ~ 0.22 %, so 2 % is ~9 standard errors).
    """
    n, bias, sigma = 100_000, 0.05, 0.01
    truth = np.sin(np.arange(n) * 1e-3)
    error = _measure(Sensor("attitude", bias=bias, noise_std=sigma, seed=11), truth) - truth
    assert abs(np.mean(error) - bias) < 4 * sigma / math.sqrt(n)
    assert np.std(error) == pytest.approx(sigma, rel=0.02)


def test_sensor_quantization():
    """Measurements are integer multiples of the step; without noise, round(x / q) q by hand."""
    q = 1e-3
    truth = np.random.default_rng(3).uniform(-1, 1, 10_000)
    measured = _measure(Sensor("attitude", bias=0.1, noise_std=0.01, quantization=q, seed=5), truth)
    ratio = measured / q
    np.testing.assert_allclose(ratio, np.round(ratio), rtol=0, atol=1e-6)
    sensor = Sensor("attitude", quantization=0.01, output="theta")
    assert sensor.step(0.1, {"attitude": 0.12345})["theta"] == pytest.approx(0.12, abs=1e-15)
    assert sensor.step(0.1, {"attitude": -0.0371})["theta"] == pytest.approx(-0.04, abs=1e-15)
    assert sensor.step(0.1, {"attitude": 0.004})["theta"] == 0.0


# ---------------------------------------------------------------------------
# 8. python-control forms
# ---------------------------------------------------------------------------

def test_triangular_intensity_as_nlsys():
    """control.input_output_response of as_nlsys() on 0..150 s equals value(t) (and the hand
    triangle: 0 at t = 0, the peak at T/3, 0 at T)."""
    wave = TriangularIntensity(1e-6, ATS_D_PERIOD_S / 3, ATS_D_PERIOD_S)
    t = np.linspace(0, 150, 301)
    response = control.input_output_response(wave.as_nlsys(), t)
    np.testing.assert_allclose(np.ravel(response.outputs), wave.value(t), rtol=0, atol=1e-20)
    assert wave.value(ATS_D_PERIOD_S / 3) == pytest.approx(1e-6, rel=1e-12)
    assert wave.value(0.0) == 0.0


def test_schmitt_trigger_as_nlsys_matches_step():
    """A discrete ramp through control.input_output_response of as_nlsys(dt) fires exactly as step()."""
    dt = 0.01
    ramp = _ramp(1e-2)
    trigger = SchmittTrigger(1.0, 0.4)
    response = control.input_output_response(trigger.as_nlsys(dt), np.arange(ramp.size) * dt, ramp)
    trigger.reset()
    expected = [trigger.step(dt, {"command": v})["firing"] for v in ramp]
    np.testing.assert_array_equal(np.ravel(response.outputs), expected)
    assert set(expected) == {-1.0, 0.0, 1.0}


# ---------------------------------------------------------------------------
# python-control forms of the nonlinear models follow their step() exactly
# ---------------------------------------------------------------------------

def _step_sequence(model, dt, inputs):
    model.reset()
    return np.array([model.step(dt, {model.input: u})[model.output] for u in inputs])


@pytest.mark.parametrize("make", [
    lambda: PWPFModulator(4.5, 0.5, 0.45, 0.36),
    lambda: OnOffThruster(2.0, min_on_time_s=0.3, rise_time_constant_s=0.2, lever_arm=1.5),
])
def test_nonlinear_models_as_nlsys_match_step(make):
    """control.input_output_response of as_nlsys(dt) reproduces the step() sequence exactly."""
    dt = 0.1
    t = np.arange(120) * dt
    command = 0.8 * np.sin(0.4 * t) + 0.1
    if isinstance(make(), OnOffThruster):
        command = np.sign(np.round(np.sin(0.7 * t)))
    model = make()
    expected = _step_sequence(model, dt, command)
    response = control.input_output_response(make().as_nlsys(dt), T=t, U=command)
    np.testing.assert_allclose(response.outputs, expected, rtol=0, atol=1e-15)


def test_sensor_as_nlsys_matches_step():
    """Same seed, same noise: the nlsys output at sample k equals the k-th step()."""
    dt, n = 0.5, 50
    t = np.arange(n) * dt
    truth = 1e-3 * np.cos(t)
    sensor = Sensor("attitude", bias=2e-5, noise_std=1e-5, quantization=1e-6, seed=11)
    expected = _step_sequence(sensor, dt, truth)
    response = control.input_output_response(sensor.as_nlsys(dt, n), T=t, U=truth)
    np.testing.assert_allclose(response.outputs, expected, rtol=0, atol=1e-18)


def test_notch_attenuates_its_mode_and_passes_elsewhere():
    """F(j w_n) = depth at the notch centre; |F| -> 1 a decade away (hand evaluation of the
    biquad (s^2 + 2 d z w s + w^2) / (s^2 + 2 z w s + w^2))."""
    from controllers.attitude import structural_filter
    w_n = 0.0911
    f = structural_filter(notches=[w_n], notch_width=0.5, notch_depth=0.02)
    assert abs(f(1j * w_n)) == pytest.approx(0.02, rel=1e-9)
    assert abs(f(1j * w_n / 10)) == pytest.approx(1.0, abs=0.02)
    assert abs(f(1j * w_n * 10)) == pytest.approx(1.0, abs=0.02)
    low = structural_filter(rolloff_rad_s=1.0, rolloff_damping=0.7)
    assert abs(low(1j * 1.0)) == pytest.approx(1 / (2 * 0.7), rel=1e-12)


def test_triangular_intensity_keeps_sample_times_without_drift():
    """After k steps of dt the wave is at t_k = k dt exactly (a running sum of dt drifts by ~1e-9 s
    over 1e5 steps, enough to shift a resonant response)."""
    wave = TriangularIntensity(1.0, 1.0, 3.0)
    for _ in range(100_000):
        wave.step(0.1)
    assert wave.time == 100_000 * 0.1
    sampled = wave.step(0.1)["thruster"]
    assert sampled == float(wave.value(100_000 * 0.1))


def test_torque_command_scales_and_saturates():
    """command = clip(torque_command / max_torque, -1, 1) (hand values)."""
    from controllers.thrusters import TorqueCommand
    scaler = TorqueCommand(2e-4)
    assert scaler.step(0.1, {"torque_command": 1e-4})["command"] == pytest.approx(0.5, rel=1e-15)
    assert scaler.step(0.1, {"torque_command": -1.0})["command"] == -1.0
    with pytest.raises(ValueError, match="max_torque"):
        TorqueCommand(0.0)
