"""The closed-loop evaluation: a block of samples flown together by `controllers.batch_loop`.

Each sample flies the loop of ``scenarios/closed_loop.py``: the design's PD
controller (designed on the nominal rigid inertia, Tustin at
``design.dt_closed_loop_s``), the attitude sensor (noise from the sample's own
stream, bias), the PWPF modulator and the on-off thruster pair at +-R, and
Frisch's triangular microthruster force at the root of boom 1 at the period
of the sample's first antisymmetric mode, commanded to ``design.slew_rad``
from t = 0.  The torque command is normalized by the design's pair torque
(``design.max_torque``, what the controller believes); the pair delivers
the sample's ``thruster.max_torque`` times cos(``thruster.misalignment_rad``):
both thrusters of the couple tilted alike keep a zero net force.

Settling is judged as the scenario does: the band is the larger of 10 % of
the slew and twice the modulator's dead band seen as attitude error; the
residual limit cycle (`controllers.metrics.limit_cycle`) over the last
quarter of the run, counted above half the dead band; a run that ends in a
sustained or growing cycle has no settling time.
"""

__all__ = ["closed_loop_figures"]

import math

import numpy as np

from controllers.attitude import discrete_controller, pd_controller
from controllers.batch_loop import BatchClosedLoop
from controllers.metrics import limit_cycle, overshoot, propellant_mass, settling_time
from statespace import plant
from statespace.units import unit_system


def _first_antisymmetric_period(modes):
    anti = np.flatnonzero(modes.family == "antisymmetric")
    return float(modes.period_s[anti[0]]) if anti.size else float(modes.period_s[0])


def closed_loop_figures(campaign, cases):
    """{sample: figures or {"error": ...}} for a block of cases, flown in one batch."""
    from .evaluations import _modes
    nominal = campaign.design
    solved = _modes([c.satellite for c in cases], max(c.design.modes for c in cases))
    rows, flown = {}, []
    for case, modes in zip(cases, solved):
        if isinstance(modes, Exception):
            rows[case.index] = {"error": f"{type(modes).__name__}: {modes}"}
        else:
            flown.append((case, modes[:case.design.modes]))
    if not flown:
        return rows
    dt = nominal.dt_closed_loop_s
    plants, controllers, periods = [], [], []
    designed = {}       # one discretization per distinct controller (most campaigns do not disperse it)
    for case, modes in flown:
        d = case.design
        plants.append(plant(case.satellite, modes, d.zeta))
        gains = (d.controller_inertia_for(campaign.satellite), d.controller_bandwidth_rad_s, d.controller_damping,
                 d.controller_derivative_filter)
        if gains not in designed:
            designed[gains] = discrete_controller(pd_controller(*gains), dt)
        controllers.append(designed[gains])
        periods.append(_first_antisymmetric_period(modes))
    designs = [case.design for case, _ in flown]
    sats = [case.satellite for case, _ in flown]
    arm = np.array([2 * max(s.body_radius, 1e-9) for s in sats])
    delivered = np.array([d.max_torque * math.cos(d.misalignment_rad) for d in designs])
    periods = np.array(periods)
    loop = BatchClosedLoop(
        plants, dt, controllers, reference=nominal.slew_rad,
        sensor={"bias": [d.sensor_bias_rad for d in designs], "noise_std": [d.sensor_noise_rad for d in designs],
                "seed": [case.noise_seed for case, _ in flown]},
        actuator="pwpf", max_torque=nominal.max_torque,
        pwpf={"gain": nominal.pwpf_gain, "time_constant_s": nominal.pwpf_time_constant_s,
              "on_threshold": nominal.pwpf_on_threshold, "hysteresis": nominal.pwpf_hysteresis},
        thruster={"thrust": delivered / arm, "min_on_time_s": nominal.min_on_time_s, "lever_arm": arm},
        disturbance={"peak": [d.peak_force_for(s) for d, s in zip(designs, sats)],
                     "rise_time_s": nominal.rise_fraction * periods,
                     "period_s": periods},
        record=("attitude",))
    result = loop.run(nominal.steps)
    time = result.time
    for k, (case, _) in enumerate(flown):
        if not result.finite[k]:
            rows[case.index] = {"error": "the loop diverged: a signal became NaN or infinite"}
            continue
        rows[case.index] = _figures(case, campaign, time, result, k)
    return rows


def _figures(case, campaign, time, result, k):
    d, nominal = case.design, campaign.design
    attitude = result["attitude"][k]
    slew = nominal.slew_rad
    error = attitude - slew
    kp = _kp(campaign, d)
    dead_band = nominal.pwpf_on_threshold / nominal.pwpf_gain * nominal.max_torque / kp
    band = max(0.1 * abs(slew), 2 * dead_band)
    settled = settling_time(time, error, band)
    amplitude = period = math.nan
    try:
        cycle = limit_cycle(time, error, min_amplitude=0.5 * dead_band)
    except ValueError:              # a run too short for two windows
        cycle = None
    if cycle is not None and cycle.is_limit_cycle:
        amplitude, period = cycle.amplitude, (math.nan if cycle.period_s is None else cycle.period_s)
        if settled is not None:
            settled = math.inf          # inside the band or not, a run ending in a limit cycle has not settled
    g0 = unit_system(case.satellite.units).standard_gravity
    return {
        "peak_root_moment_1": float(result.peak_root_moment_1[k]),
        "peak_root_moment_2": float(result.peak_root_moment_2[k]),
        "peak_attitude_error_rad": float(result.peak_attitude_error[k]),
        "overshoot_rad": overshoot(time, attitude, slew) if slew else math.nan,
        "settling_time_s": math.nan if settled is None else float(settled),
        "limit_cycle_amplitude_rad": amplitude, "limit_cycle_period_s": period,
        "total_impulse": float(result.total_impulse[k]), "firings": int(result.firing_count[k]),
        "propellant_mass": propellant_mass(float(result.total_impulse[k]), d.isp_s, g0),
    }


def _kp(campaign, design):
    return design.controller_inertia_for(campaign.satellite) * design.controller_bandwidth_rad_s**2
