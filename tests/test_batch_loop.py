"""The batch simulator `controllers.batch_loop.BatchClosedLoop` against ClosedLoop and python-control."""

import dataclasses
import doctest

import control
import numpy as np
import pytest

import controllers.batch_loop as batch_loop
from controllers.attitude import LinearController, discrete_controller, pd_controller
from controllers.batch_loop import BatchClosedLoop
from controllers.closed_loop import ClosedLoop
from controllers.metrics import firing_summary
from controllers.sensors import Sensor
from controllers.thrusters import OnOffThruster, PWPFModulator, TorqueCommand, TriangularIntensity
from statespace import Satellite, natural_modes, plant

DT = 0.1
MODES = 8
PWPF = dict(gain=4.5, time_constant_s=1.0, on_threshold=0.45, hysteresis=0.36)
MAX_TORQUE = 1e-4
RECORDED = ["attitude", "rate", "root_moment_1", "root_moment_2", "firing", "torque"]


def dispersed_satellites():
    """ATS-D and two dispersed copies (boom stiffness, boom mass, tip mass, body inertia)."""
    base = Satellite.ats_d()
    return [base,
            dataclasses.replace(base, boom_bending_stiffness=31.0, tip_mass=0.42),
            dataclasses.replace(base, boom_mass_per_length=0.00095, tip_mass=0.56, body_inertia=71.0)]


@pytest.fixture(scope="module")
def flexible():
    sats = dispersed_satellites()
    return sats, [plant(s, modes=MODES, zeta=z) for s, z in zip(sats, (1e-3, 2e-3, 5e-4))]


def _relative(a, b):
    return np.max(np.abs(np.asarray(a) - np.asarray(b))) / np.max(np.abs(b))


def test_consistency_with_closed_loop(flexible):
    """Three different satellites in one batch, each against ClosedLoop with the scalar blocks of the scenario."""
    sats, plants = flexible
    steps = 6000
    bandwidth = [0.004, 0.006, 0.004]
    slew = [5e-3, 0.0, -1e-3]
    bias, noise, quantization, seeds = [2e-5, 0.0, -1e-5], [1e-6, 0.0, 3e-6], [0.0, 0.0, 1e-7], [1, 2, 3]
    thrust, min_on, arm = [2.5e-5, 3e-5, 2.2e-5], [0.05, 0.1, 0.25], [4.0, 4.0, 4.5]
    period = [float(natural_modes(s, 2).period_s[1]) for s in sats]
    peak = [1e-6, 2e-6, 1.5e-6]
    controllers = [discrete_controller(pd_controller(s.total_inertia, w, 0.7), DT) for s, w in zip(sats, bandwidth)]
    loop = BatchClosedLoop(plants, DT, controllers, reference=slew,
                           sensor=dict(bias=bias, noise_std=noise, quantization=quantization, seed=seeds),
                           max_torque=MAX_TORQUE, pwpf=PWPF, thruster=dict(thrust=thrust, min_on_time_s=min_on,
                                                                           lever_arm=arm),
                           disturbance=dict(peak=peak, rise_time_s=[p / 3 for p in period], period_s=period),
                           record=RECORDED + ["thruster", "measured_attitude", "command"])
    result = loop.run(steps)
    assert result.finite.all()
    for i in range(3):
        thrusters = OnOffThruster(thrust=thrust[i], min_on_time_s=min_on[i], lever_arm=arm[i], output="torque")
        blocks = [TriangularIntensity(peak[i], period[i] / 3, period[i], output="thruster"),
                  Sensor("attitude", bias=bias[i], noise_std=noise[i], quantization=quantization[i], seed=seeds[i]),
                  LinearController(controllers[i], measurement="measured_attitude",
                                   reference=(lambda t, r=slew[i]: r) if slew[i] else None, output="torque_command"),
                  TorqueCommand(MAX_TORQUE), PWPFModulator(**PWPF), thrusters]
        single = ClosedLoop(plants[i], DT, blocks, record=RECORDED + ["thruster", "measured_attitude", "command"])
        scalar = single.run(steps, progress=False)
        for name in ("attitude", "rate", "root_moment_1", "root_moment_2", "measured_attitude", "command"):
            assert _relative(result[name][i], scalar[name]) < 1e-12, (i, name, _relative(result[name][i],
                                                                                          scalar[name]))
        np.testing.assert_array_equal(result["thruster"][i], scalar["thruster"])
        np.testing.assert_array_equal(result["firing"][i], scalar["firing"])
        np.testing.assert_array_equal(result["torque"][i], scalar["torque"])
        assert result.firing_count[i] == thrusters.firings > 10
        assert result.total_impulse[i] == pytest.approx(thrusters.impulse, rel=1e-14)
        assert result.peak_root_moment_1[i] == pytest.approx(np.max(np.abs(scalar["root_moment_1"])), rel=1e-12)
        assert result.peak_root_moment_2[i] == pytest.approx(np.max(np.abs(scalar["root_moment_2"])), rel=1e-12)
        assert result.peak_attitude_error[i] == pytest.approx(np.max(np.abs(scalar["attitude"] - slew[i])),
                                                              rel=1e-12)
        assert _relative(result.final_state[i], single.final_state) < 1e-11
        if min_on[i] <= DT:       # the thruster follows the modulator: on-time is firing_summary's
            summary = firing_summary(scalar["firing"], DT)
            assert result.on_time_s[i] == pytest.approx(summary.on_time_s)
            assert result.firing_count[i] == summary.firings
        else:                     # held to its minimum on-time: longer than the modulator's pulses
            assert result.on_time_s[i] > firing_summary(scalar["firing"], DT).on_time_s
    # the replay blocks of the batch reproduce the same run
    replay = ClosedLoop(plants[2], DT, loop.scalar_blocks(2), record=["attitude", "firing"]).run(steps, progress=False)
    assert _relative(result["attitude"][2], replay["attitude"]) < 1e-12
    np.testing.assert_array_equal(result["firing"][2], replay["firing"])


def test_noise_is_the_sensor_sequence_drawn_in_chunks():
    """Drawing the Generator's normals a chunk at a time gives the sequence Sensor draws one per step."""
    steps = 2 * 1024 + 77                      # over two chunks of the batch loop
    for seed in (0, 7, 12345):
        one_by_one = np.random.default_rng(seed)
        chunked = np.random.default_rng(seed)
        singles = np.array([one_by_one.standard_normal() for _ in range(steps)])
        chunks = np.concatenate([chunked.standard_normal(n) for n in (1024, 1024, 77)])
        np.testing.assert_array_equal(singles, chunks)
    # and what the batch's sensor measures is what Sensor measures, step by step
    sat = Satellite.ats_d()
    g = plant(sat, modes=2)
    k = discrete_controller(pd_controller(sat.total_inertia, 0.01, 0.7), DT)
    loop = BatchClosedLoop([g, g], DT, k, sensor=dict(noise_std=[1e-6, 2e-6], bias=[0.0, 1e-6], seed=[5, 9]),
                           actuator="linear", record=("attitude", "measured_attitude"))
    result = loop.run(steps)
    for i, (std, bias, seed) in enumerate(((1e-6, 0.0, 5), (2e-6, 1e-6, 9))):
        sensor = Sensor("attitude", bias=bias, noise_std=std, seed=seed)
        expected = [sensor.measure(float(a)) for a in result["attitude"][i]]
        np.testing.assert_array_equal(result["measured_attitude"][i], expected)


def test_decimated_records_are_the_full_records_subsampled(flexible):
    _, plants = flexible
    k = discrete_controller(pd_controller(Satellite.ats_d().total_inertia, 0.01, 0.7), DT)
    common = dict(reference=[1e-3, -2e-3, 0.0], sensor=dict(noise_std=1e-6, seed=[1, 2, 3]), max_torque=MAX_TORQUE,
                  pwpf=PWPF, thruster=dict(thrust=2.5e-5, lever_arm=4.0))
    full = BatchClosedLoop(plants, DT, k, record=("attitude", "firing"), **common).run(1000)
    every = BatchClosedLoop(plants, DT, k, record=("attitude", "firing"), record_every=7, **common).run(1000)
    assert every["attitude"].shape == (3, 143)
    np.testing.assert_array_equal(every.time, full.time[::7])
    np.testing.assert_array_equal(every["attitude"], full["attitude"][:, ::7])
    np.testing.assert_array_equal(every["firing"], full["firing"][:, ::7])
    np.testing.assert_array_equal(every.peak_attitude_error, full.peak_attitude_error)
    nothing = BatchClosedLoop(plants, DT, k, **common).run(1000)
    assert nothing.signals == {}
    np.testing.assert_array_equal(nothing.firing_count, full.firing_count)


def _triangle(t, peak, rise, period):
    """The triangular intensity, written out again (independent of TriangularIntensity)."""
    phase = t - period * np.floor(t / period)
    return np.where(phase < rise, peak * phase / rise, peak * (period - phase) / (period - rise))


@pytest.mark.filterwarnings("ignore:Unused (input|output)")     # the plant's force input, its other outputs
def test_linear_loop_against_python_control(flexible):
    """actuator='linear' against forced_response of python-control's own interconnection (c2d zoh plant)."""
    sats, plants = flexible
    steps = 4000
    bandwidth, slew, bias = [0.005, 0.008, 0.012], [2e-3, 0.0, -1e-3], [0.0, 3e-5, -2e-5]
    peak, period = [1e-6, 3e-6, 2e-6], [70.0, 45.0, 120.0]
    rise = [23.0, 30.0, 10.0]
    controllers = [discrete_controller(pd_controller(s.total_inertia, w, 0.7), DT) for s, w in zip(sats, bandwidth)]
    result = BatchClosedLoop(plants, DT, controllers, reference=slew, sensor=dict(bias=bias), actuator="linear",
                             disturbance=dict(peak=peak, rise_time_s=rise, period_s=period),
                             record=("attitude", "rate", "root_moment_1", "torque")).run(steps)
    t = np.arange(steps) * DT
    for i in range(3):
        gd = control.c2d(plants[i], DT, "zoh")
        k = controllers[i]
        feedback = control.ss(k.A, k.B, -k.C, -k.D, DT, inputs=["error"], outputs=["torque"], name="controller")
        junction = control.summing_junction(inputs=["attitude", "bias", "-reference"], output="error",
                                            name="junction")
        closed = control.interconnect([gd, feedback, junction], inplist=["thruster", "bias", "reference"],
                                      outlist=["attitude", "rate", "root_moment_1", "torque"])
        u = np.vstack([_triangle(t, peak[i], rise[i], period[i]), np.full(steps, bias[i]), np.full(steps, slew[i])])
        reference = control.forced_response(closed, T=t, U=u).outputs
        for j, name in enumerate(("attitude", "rate", "root_moment_1", "torque")):
            assert _relative(result[name][i], reference[j]) < 1e-9, (i, name)
    assert np.all(result.total_impulse == 0) and np.all(result.firing_count == 0)


def test_diverging_sample_is_flagged_and_spoils_no_other(flexible):
    sats, plants = flexible
    good = [discrete_controller(pd_controller(s.total_inertia, 0.01, 0.7), DT) for s in sats]
    k = good[1]
    absurd = control.ss(k.A, k.B, 1e9 * k.C, 1e9 * k.D, DT)           # a loop gain far past stability
    common = dict(reference=[1e-3, 2e-3, -1e-3], sensor=dict(noise_std=1e-6, seed=[1, 2, 3]), actuator="linear",
                  disturbance=dict(peak=1e-6, rise_time_s=20.0, period_s=69.0), record=("attitude",))
    steps = 3000
    with np.errstate(all="raise"):      # the loop keeps its own overflow quiet
        result = BatchClosedLoop(plants, DT, [good[0], absurd, good[2]], **common).run(steps)
    reference = BatchClosedLoop(plants, DT, good, **common).run(steps)
    np.testing.assert_array_equal(result.finite, [True, False, True])
    assert not np.all(np.isfinite(result["attitude"][1]))
    for i in (0, 2):
        assert _relative(result["attitude"][i], reference["attitude"][i]) < 1e-14
        assert result.peak_attitude_error[i] == reference.peak_attitude_error[i]
    assert reference.finite.all()


def _valid(plants):
    k = discrete_controller(pd_controller(Satellite.ats_d().total_inertia, 0.01, 0.7), DT)
    return dict(plants=plants, dt=DT, controllers=k, max_torque=MAX_TORQUE, pwpf=PWPF,
                thruster=dict(thrust=2.5e-5, lever_arm=4.0))


def test_validation_messages(flexible):
    sats, plants = flexible
    valid = _valid(plants)
    BatchClosedLoop(**valid)

    def refused(match, **changes):
        with pytest.raises(ValueError, match=match):
            BatchClosedLoop(**{**valid, **changes})

    refused(r"dt = 0\.0 s is out of range: accepted range is \(0, inf\)", dt=0.0)
    refused(r"dt = -0\.1 s", dt=-0.1)
    refused(r"reference must be a number or an array of shape \(3,\) \(one per sample\), got shape \(2,\)",
            reference=[0.0, 1.0])
    refused(r"sensor bias = nan rad \(sample 1\) is out of range: accepted range is finite",
            sensor=dict(bias=[0.0, np.nan, 0.0]))
    refused(r"sensor noise_std = -1e-06 rad \(sample 0\) .* accepted range is in \[0, inf\) rad",
            sensor=dict(noise_std=-1e-6))
    refused(r"max_torque = inf \(sample 2\)", max_torque=[1.0, 1.0, np.inf])
    refused(r"sample 1: hysteresis \(0\.5\) must not exceed the dead band on_threshold \(0\.45\)",
            pwpf={**PWPF, "hysteresis": [0.36, 0.5, 0.36]})
    refused(r"pwpf: missing parameters \['hysteresis'\]", pwpf={k: v for k, v in PWPF.items() if k != "hysteresis"})
    refused(r"thruster: unknown parameters \['thrustt'\]", thruster=dict(thrustt=1.0))
    refused(r"max_torque is required with actuator='pwpf'", max_torque=None)
    refused(r"actuator must be one of", actuator="bang-bang")
    refused(r"pwpf is given but actuator='linear'", actuator="linear", max_torque=None, thruster=None)
    refused(r"sample 0: rise_time_s must be in \(0, period_s\)",
            disturbance=dict(peak=1e-6, rise_time_s=80.0, period_s=69.0))
    refused(r"sensor seed must be None or a sequence of 3 seeds", sensor=dict(noise_std=1e-6, seed=4))
    refused(r"sensor seed\[1\] must be an integer >= 0 or None", sensor=dict(seed=[1, -2, 3]))
    refused(r"plants must all have the same number of modes: plants\[1\] has 6 modal blocks, plants\[0\] has 10",
            plants=[plants[0], plant(sats[1], modes=4), plants[2]])
    refused(r"plants\[2\] has feed-through \(D != 0\)",
            plants=[plants[0], plants[1], plant(sats[2], modes=MODES, static_correction=True)])
    refused(r"plants must hold at least one plant", plants=[])
    refused(r"plants must be a sequence of control.StateSpace", plants=plants[0])
    refused(r"controllers must be one control.StateSpace or 3 of them", controllers=[valid["controllers"]] * 2)
    refused(r"controllers\[0\] has sample time 0\.2 s, the loop's dt is 0\.1 s",
            controllers=discrete_controller(pd_controller(100.0, 0.01, 0.7), 0.2))
    refused(r"controllers must all be of the same order",
            controllers=[valid["controllers"], valid["controllers"],
                         discrete_controller(pd_controller(100.0, 0.01, 0.7, rolloff_rad_s=0.5), DT)])
    refused(r"unknown signals to record: \['attitud'\]", record=("attitud",))
    refused(r"record_every must be an integer in \[1, ", record_every=0)
    loop = BatchClosedLoop(**valid)
    for steps, match in ((0, r"steps must be an integer in \[1, "), (2.5, "steps must be an integer"),
                         (10**8, r"steps must be an integer in \[1, 10000000\]")):
        with pytest.raises(ValueError, match=match):
            loop.run(steps)
    with pytest.raises(ValueError, match=r"x0 must be an array of shape \(3, 20\) or \(20,\)"):
        loop.run(10, x0=np.zeros(5))


def test_x0_and_higher_order_controller(flexible):
    """A second-order controller (roll-off) and an initial state, against ClosedLoop."""
    sats, plants = flexible
    k = discrete_controller(pd_controller(sats[0].total_inertia, 0.01, 0.7, rolloff_rad_s=0.3), DT)
    x0 = np.zeros(plants[0].nstates)
    x0[3] = 1e-5                      # an initial rate
    x0[5] = 1e-3                      # and a flexible velocity
    result = BatchClosedLoop(plants[:2], DT, k, actuator="linear", record=("attitude",)).run(2000, x0=x0)
    for i in range(2):
        scalar = ClosedLoop(plants[i], DT, [Sensor("attitude"), LinearController(k, measurement="measured_attitude")],
                            record=["attitude"]).run(2000, x0=x0, progress=False)
        assert _relative(result["attitude"][i], scalar["attitude"]) < 1e-12


def test_docstring_example():
    assert doctest.testmod(batch_loop, optionflags=doctest.ELLIPSIS).failed == 0
