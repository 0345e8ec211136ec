"""What a campaign computes for each sample: linear margins, a closed-loop run, or the buckling question.

Each evaluation takes a block of samples (a Dask task's share) and returns
one row of figures per sample; a sample whose dispersed parameters are
invalid, or whose evaluation raises, gets its error message instead, and
the others go on.  The modes of a block are solved together
(`statespace.batch_modes`); the closed-loop runs of a block are stepped
together (`controllers.batch_loop`).

Figures (units: the satellite's unit system for moments and impulse; SI
for angles and time):

``margins`` (the PD controller of the design, on the rigid inertia it was
designed for, against each sample's flexible plant; continuous, or sampled
at ``design.dt_s`` with ``design.delay_steps`` of computation delay: see
`statespace.analyze_loop` and `statespace.analyze_sampled_loop`):
    phase_margin_deg, gain_margin_db, delay_margin_s, sensitivity_peak,
    complementary_sensitivity_peak, gain_crossovers, closed_loop_stable.
    For a general satellite, each figure's worst over the axes analysed
    (``design.axis``; the controller designed on each axis's nominal
    inertia), and ``worst_axis`` (an unstable one, else the one of least
    phase margin).  The grid starts a decade below the rigid-body crossover;
    a sample the design does not control at all (no gain crossover) is an
    error.
``closed_loop`` (the paper's satellite: PD, PWPF modulator, on-off
thrusters, the microthruster disturbance, for ``design.steps`` steps):
    peak_root_moment_1, peak_root_moment_2, peak_attitude_error_rad,
    overshoot_rad (NaN for a hold), settling_time_s (inf: outside the band
    at the end of the run or ending in a limit cycle; NaN for a hold, which
    has nothing to settle), limit_cycle_amplitude_rad, limit_cycle_period_s
    (NaN without a sustained or growing cycle), total_impulse, firings,
    propellant_mass (at ``design.isp_s``).  Details: `campaigns.closed_loop`.
    A NaN figure does not apply to the sample: a requirement on it holds.
``buckling`` (the paper's satellite: Frisch's triangular microthruster force
at the root of boom 1, each of the first ``design.resonances`` modes driven
at its own period, ``design.model_modes`` modes summed):
    worst_moment (the largest steady-state bending moment over those
    resonances, at the roots of both booms with ``design.buckling_stations =
    "root"``, the default, or anywhere along them with ``"boom"``: 401
    stations per boom and refinement, about 20 times slower; for ATS-D the
    peak of mode 2 lies 45 ft out, 1.5 times its root moment),
    worst_moment_from_root (where: distance from the boom's root),
    worst_moment_boom (1 or 2), worst_resonance (the mode driven),
    buckling_ratio = worst_moment / design.buckling_moment.
"""

__all__ = ["EVALUATIONS", "Evaluation", "evaluate_samples", "check_evaluation"]

import functools
import math
from dataclasses import dataclass, replace

import numpy as np

from statespace import GeneralSatellite, Satellite

from .design import DESIGN_QUANTITIES, SatelliteQuantities


@dataclass(frozen=True)
class Evaluation:
    """One kind of evaluation.

    Attributes
    ----------
    name : str
    figures : tuple of str
        The figures of each row.
    primary : str
        The figure the worst cases are ranked by.
    worst : {"min", "max"}
        Whether a small or a large `primary` is bad.
    general : bool
        Whether it takes a `GeneralSatellite`.
    """

    name: str
    figures: tuple
    primary: str
    worst: str
    general: bool

    def badness(self, values):
        """`primary` values ordered so that larger is worse (NaN, a failed sample, is worst)."""
        values = np.asarray(values, float)
        bad = -values if self.worst == "min" else values
        return np.where(np.isnan(bad), np.inf, bad)


EVALUATIONS = {
    "margins": Evaluation("margins", ("phase_margin_deg", "gain_margin_db", "delay_margin_s", "sensitivity_peak",
                                      "complementary_sensitivity_peak", "gain_crossovers", "closed_loop_stable"),
                          "phase_margin_deg", "min", True),
    "closed_loop": Evaluation("closed_loop", ("peak_root_moment_1", "peak_root_moment_2", "peak_attitude_error_rad",
                                              "overshoot_rad", "settling_time_s", "limit_cycle_amplitude_rad",
                                              "limit_cycle_period_s", "total_impulse", "firings",
                                              "propellant_mass"),
                              "peak_root_moment_1", "max", False),
    "buckling": Evaluation("buckling", ("worst_moment", "worst_moment_from_root", "worst_moment_boom",
                                        "worst_resonance", "buckling_ratio"), "buckling_ratio", "max", False),
}


def check_evaluation(campaign):
    """Raise ValueError where the campaign's evaluation cannot judge its satellite or lacks a setting."""
    evaluation = EVALUATIONS[campaign.evaluation]
    if isinstance(campaign.satellite, GeneralSatellite) and not evaluation.general:
        raise ValueError(f"the {evaluation.name} evaluation takes the paper's satellite (statespace.Satellite); "
                         f"{campaign.satellite.name!r} is a general satellite, which takes the margins evaluation")
    if evaluation.name == "buckling" and campaign.design.buckling_moment is None:
        raise ValueError("the buckling evaluation needs design.buckling_moment, the critical root moment of a "
                         "boom in the satellite's moment unit (ft lb for ATS-D)")
    if evaluation.name == "margins" and isinstance(campaign.satellite, Satellite) and campaign.design.axis != "all":
        raise ValueError("design.axis is for general satellites; the paper's satellite has one attitude axis")
    used = _USED_DESIGN_QUANTITIES[evaluation.name]
    for d in campaign.dispersions:
        if d.quantity in DESIGN_QUANTITIES and d.quantity not in used:
            raise ValueError(f"the {evaluation.name} evaluation does not use {d.quantity}: dispersing it would "
                             f"change nothing; it uses {', '.join(sorted(used))} and the satellite's quantities")
        if d.quantity == "controller.inertia" and isinstance(campaign.satellite, GeneralSatellite):
            raise ValueError("controller.inertia is the paper satellite's design inertia; a general satellite's "
                             "controller is designed on each axis's nominal inertia")


#: the design quantities each evaluation's result depends on
_USED_DESIGN_QUANTITIES = {
    "margins": {"zeta", "controller.bandwidth_rad_s", "controller.damping", "controller.derivative_filter",
                "controller.inertia"},
    "closed_loop": set(DESIGN_QUANTITIES),
    "buckling": {"zeta", "disturbance.peak_force"},
}


@dataclass(frozen=True)
class _Case:
    index: int
    satellite: object
    design: object
    noise_seed: int


def _cases(campaign, indices, names, values, noise_seeds):
    """Each sample's satellite and design, or its error message."""
    quantities = SatelliteQuantities(campaign.satellite)
    cases, errors = [], {}
    for index, row, seed in zip(indices, values, noise_seeds):
        sample = dict(zip(names, (float(v) for v in row)))
        try:
            design = replace(campaign.design, **{DESIGN_QUANTITIES[q]: v for q, v in sample.items()
                                                 if q in DESIGN_QUANTITIES})
            satellite = quantities.sample({q: v for q, v in sample.items() if q not in DESIGN_QUANTITIES})
        except (ValueError, TypeError) as error:
            errors[int(index)] = f"invalid sample: {error}"
            continue
        cases.append(_Case(int(index), satellite, design, int(seed)))
    return cases, errors


def _modes(satellites, count):
    """The first `count` flexible modes of each paper satellite, solved together; errors in place."""
    from statespace.batch_modes import batch_natural_modes
    return batch_natural_modes(satellites, count, errors="return")


def _loop_figures(analysis):
    return {"phase_margin_deg": analysis.phase_margin_deg, "gain_margin_db": analysis.gain_margin_db,
            "delay_margin_s": analysis.delay_margin_s, "sensitivity_peak": analysis.sensitivity_peak,
            "complementary_sensitivity_peak": analysis.complementary_sensitivity_peak,
            "gain_crossovers": len(analysis.gain_crossovers),
            "closed_loop_stable": bool(analysis.closed_loop_stable)}


def _analyzed(loops):
    """The analysis of each loop, or the exception it raised, in order.

    `loops`: (plant, controller, design, output, input) tuples.  Continuous
    loops of one controller and pair are analysed together
    (`statespace.batch_loop_analysis`: the same figures as `analyze_loop`,
    about twice as fast); sampled loops one by one
    (`statespace.analyze_sampled_loop`).  The grid widens to hold the
    rigid-body crossover.
    """
    from controllers.attitude import discrete_controller
    from statespace import analyze_sampled_loop
    from statespace.batch_loop_analysis import batch_analyze_loop
    results = [None] * len(loops)
    batches = {}
    for n, (g, controller, design, output, input) in enumerate(loops):
        if design.dt_s is None:
            batches.setdefault((id(controller), output, input), []).append(n)
            continue
        try:
            results[n] = analyze_sampled_loop(g, discrete_controller(controller, design.dt_s), output, input,
                                              delay_steps=design.delay_steps)
        except Exception as error:      # noqa: BLE001 - that sample's result
            results[n] = error
    for (_, output, input), members in batches.items():
        controller = loops[members[0]][1]
        try:
            analyses = batch_analyze_loop([loops[n][0] for n in members], controller, output, input)
        except Exception:               # noqa: BLE001 - one sample's failure: find which, alone
            analyses = []
            for n in members:
                try:
                    analyses.append(batch_analyze_loop([loops[n][0]], controller, output, input)[0])
                except Exception as error:      # noqa: BLE001
                    analyses.append(error)
        for n, analysis in zip(members, analyses):
            results[n] = analysis
    for n, analysis in enumerate(results):
        if not isinstance(analysis, Exception) and not analysis.gain_crossovers:
            output, input = loops[n][3], loops[n][4]
            results[n] = ValueError(f"the loop {output}/{input} has no gain crossover: the design does not "
                                    f"control this sample (its margins would read infinite)")
    return results


def _margins(campaign, cases):
    from controllers.attitude import pd_controller
    from statespace import plant
    rows, loops, owners = {}, [], []        # owners: (case, axis) of each loop
    if isinstance(campaign.satellite, Satellite):
        solved = _modes([c.satellite for c in cases], max(c.design.modes for c in cases))
        for case, modes in zip(cases, solved):
            try:
                if isinstance(modes, Exception):
                    raise modes
                d = case.design
                g = plant(case.satellite, modes[:d.modes], d.zeta)
                controller = _designed(pd_controller, d.controller_inertia_for(campaign.satellite), d)
            except Exception as error:      # noqa: BLE001 - that sample's result
                rows[case.index] = _error_row(error)
                continue
            loops.append((g, controller, d, "attitude", "torque"))
            owners.append((case, None))
    else:
        from statespace.general_plant import axis_inertias
        nominal = axis_inertias(campaign.satellite)
        for case in cases:
            d = case.design
            try:
                g = plant(case.satellite, d.modes, d.zeta)
                controllers = {axis: _designed(pd_controller, nominal["xyz".index(axis)], d)
                               for axis in ("xyz" if d.axis == "all" else d.axis)}
            except Exception as error:      # noqa: BLE001
                rows[case.index] = _error_row(error)
                continue
            for axis, controller in controllers.items():
                loops.append((g, controller, d, f"attitude_{axis}", f"torque_{axis}"))
                owners.append((case, axis))
    per_axis = {}
    for (case, axis), analysis in zip(owners, _analyzed(loops)):
        if case.index in rows:
            continue                        # an axis of this sample failed already
        if isinstance(analysis, Exception):
            rows[case.index] = _error_row(analysis)
            per_axis.pop(case.index, None)
        elif axis is None:
            rows[case.index] = _loop_figures(analysis)
        else:
            per_axis.setdefault(case.index, {})[axis] = _loop_figures(analysis)
    for index, figures in per_axis.items():
        rows[index] = _worst_over_axes(figures)
    return rows


@functools.lru_cache(maxsize=64)
def _designed_cached(pd_controller, inertia, bandwidth, damping, derivative_filter):
    return pd_controller(inertia, bandwidth, damping, derivative_filter)


def _designed(pd_controller, inertia, design):
    """The design's PD controller, built once per distinct set of gains (a transfer function's
    arithmetic costs more than the loop analysis it feeds)."""
    return _designed_cached(pd_controller, float(inertia), design.controller_bandwidth_rad_s,
                            design.controller_damping, design.controller_derivative_filter)


#: how the worst of several axes is taken, figure by figure
_WORST = {"phase_margin_deg": min, "gain_margin_db": min, "delay_margin_s": min, "sensitivity_peak": max,
          "complementary_sensitivity_peak": max, "gain_crossovers": max, "closed_loop_stable": all}


def _worst_over_axes(per_axis):
    """Each figure's worst over the axes; ``worst_axis``: the unstable axis, else the one of least phase margin."""
    worst = {figure: pick(f[figure] for f in per_axis.values()) for figure, pick in _WORST.items()}
    worst["closed_loop_stable"] = bool(worst["closed_loop_stable"])
    worst["worst_axis"] = min(per_axis, key=lambda a: (per_axis[a]["closed_loop_stable"],
                                                       per_axis[a]["phase_margin_deg"]))
    return worst


def _buckling(campaign, cases):
    rows = {}
    solved = _modes([c.satellite for c in cases], max(c.design.model_modes for c in cases))
    for case, modes in zip(cases, solved):
        rows[case.index] = _guarded(lambda: _worst_resonance(case, modes))
    return rows


def _worst_resonance(case, modes):
    from statespace.forced_response import PeriodicResponse
    from statespace.forcing import triangular_wave
    from statespace.resonance import thruster_load
    if isinstance(modes, Exception):
        raise modes
    d = case.design
    modes = modes[:d.model_modes]
    load = thruster_load(case.satellite, 1.0)
    peak_force = d.peak_force_for(case.satellite)
    stations = [0.0] if d.buckling_stations == "root" else None      # None: 401 stations along each boom
    worst = None
    for i in range(d.resonances):
        period = float(modes.period_s[i])
        forcing = triangular_wave(peak_force, d.rise_fraction * period, period, d.harmonics)
        peak = PeriodicResponse(modes, load, forcing, d.zeta).peak_bending_moment(z=stations)
        if worst is None or peak.moment > worst[0].moment:
            worst = (peak, int(modes.n[i]))
    peak, n = worst
    return {"worst_moment": peak.moment, "worst_moment_from_root": peak.z, "worst_moment_boom": peak.boom,
            "worst_resonance": n, "buckling_ratio": peak.moment / d.buckling_moment}


def _guarded(compute):
    """The figures of one sample, or its error (the campaign goes on)."""
    try:
        return compute()
    except Exception as error:      # noqa: BLE001 - any failure of one sample is that sample's result
        return _error_row(error)


def _error_row(error):
    return {"error": f"{type(error).__name__}: {error}"}


_RUNNERS = {"margins": _margins, "buckling": _buckling}


def evaluate_samples(campaign, indices, names, values, noise_seeds):
    """The rows of a block of samples: parameters, figures and error (empty when none).

    Parameters
    ----------
    campaign : campaigns.Campaign
    indices : sequence of int
        The samples' numbers.
    names : sequence of str
        The dispersed quantities.
    values : ndarray, shape (len(indices), len(names))
        Their values.
    noise_seeds : sequence of int
        A seed per sample for the noise drawn during a run.

    Returns
    -------
    list of dict
        One per sample, in the order of `indices`: ``sample``, the quantities,
        the evaluation's figures (NaN where the sample failed) and ``error``.
    """
    evaluation = EVALUATIONS[campaign.evaluation]
    cases, errors = _cases(campaign, indices, names, values, noise_seeds)
    figures = {}
    if cases:
        try:
            figures = _runner(campaign.evaluation)(campaign, cases)
        except Exception:      # noqa: BLE001 - a failure of the block: judge each sample alone
            figures = {}
            for case in cases:
                try:
                    figures.update(_runner(campaign.evaluation)(campaign, [case]))
                except Exception as single:     # noqa: BLE001
                    figures[case.index] = {"error": f"{type(single).__name__}: {single}"}
    rows = []
    for index, row in zip(indices, values):
        index = int(index)
        result = {"sample": index, **dict(zip(names, (float(v) for v in row)))}
        found = figures.get(index, {"error": errors.get(index, "not evaluated")})
        for figure in evaluation.figures:
            result[figure] = found.get(figure, math.nan)
        if evaluation.general and isinstance(campaign.satellite, GeneralSatellite):
            result["worst_axis"] = found.get("worst_axis", "")
        result["error"] = found.get("error", "")
        rows.append(result)
    return rows


def _runner(name):
    if name == "closed_loop":
        from .closed_loop import closed_loop_figures
        return closed_loop_figures
    return _RUNNERS[name]
