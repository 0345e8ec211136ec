"""statespace.batch_loop_analysis: many plants' loops analysed together.

References:
- the closed form of PD on a rigid body (crossover and phase margin), per
  plant of a batch of different inertias;
- python-control's own frequency response of its own interconnection K P on
  a dense grid (crossover count and phase margin), and python-control's
  closed-loop poles (stability), for batches of plants of different mode
  counts;
- consistency checks (named so: the same grid and searches): each result
  against `analyze_loop` on that plant alone, and a campaign block's rows
  against the same samples evaluated one by one.
"""

import math
from dataclasses import replace

import control
import numpy as np
import pytest

from campaigns import Campaign, Design
from campaigns.dispersions import Dispersion
from campaigns.evaluations import evaluate_samples
from controllers.attitude import pd_controller
from statespace import GeneralSatellite, Satellite, analyze_loop, plant
from statespace.batch_loop_analysis import batch_analyze_loop

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
ATS_D = Satellite.ats_d()
J = ATS_D.total_inertia


def _rigid_pd_closed_form(kp, kd, j):
    """L = (Kp + j Kd w) / (-J w^2): |L| = 1 and the phase margin, in closed form."""
    wc = math.sqrt((kd**2 + math.sqrt(kd**4 + 4 * j**2 * kp**2)) / (2 * j**2))
    return wc, math.degrees(math.atan(kd * wc / kp))


def test_rigid_plants_of_different_inertias_against_the_closed_form():
    """A derivative filter at 1e6 w_b shifts crossover and margin by O(w_c / w_d): 2e-6 relative."""
    wb, zc = 0.003, 0.7
    k = pd_controller(J, wb, zc, derivative_filter=1e6)
    kp, kd = J * wb**2, 2 * zc * J * wb
    inertias = (0.5, 1.0, 2.0)
    sats = [replace(ATS_D, body_inertia=ATS_D.body_inertia * f) for f in inertias]
    analyses = batch_analyze_loop([plant(s, modes=0) for s in sats], k)
    for s, a in zip(sats, analyses):
        wc, pm = _rigid_pd_closed_form(kp, kd, s.total_inertia)
        assert len(a.gain_crossovers) == 1
        assert a.gain_crossovers[0].omega_rad_s == pytest.approx(wc, rel=2e-6)
        assert a.phase_margin_deg == pytest.approx(pm, rel=2e-6)
        assert a.closed_loop_stable and a.gain_margin_db == math.inf


def test_flexible_batch_against_python_controls_dense_response_and_poles():
    """Moderately damped (zeta = 0.02) so that a dense grid resolves every crossover for python-control;
    plants of 4, 6 and 8 modes in one batch (padded blocks)."""
    k = pd_controller(J, 0.003)
    cases = [(24.0, 4), (26.0, 6), (30.0, 8)]
    plants = [plant(replace(ATS_D, boom_bending_stiffness=ei), n, 0.02) for ei, n in cases]
    analyses = batch_analyze_loop(plants, k)
    omega = np.geomspace(1e-4, 10, 100_000)
    for g, a in zip(plants, analyses):
        loop = control.ss(k) * g["attitude", "torque"]
        response = loop.frequency_response(omega).complex.ravel()
        crossings = np.flatnonzero(np.diff(np.sign(np.abs(response) - 1)) != 0)
        margins = [180.0 - abs(np.degrees(np.angle(response[j]))) for j in crossings]
        assert len(a.gain_crossovers) == len(crossings)
        assert a.phase_margin_deg == pytest.approx(min(margins), abs=0.05)
        poles = control.poles(control.feedback(loop, 1))
        # the translation block is neither driven by torque nor seen in attitude: its poles stay at 0
        assert a.closed_loop_stable == bool(np.all(poles[poles != 0].real < 0))
        assert a.closed_loop_stable


def test_an_unstable_loop_is_found_unstable_as_python_controls_poles_say():
    """Positive feedback of a PD (the sign flipped): the rigid body diverges."""
    k = -pd_controller(J, 0.003)
    plants = [plant(ATS_D, n, 0.01) for n in (2, 3)]
    for g, a in zip(plants, batch_analyze_loop(plants, k)):
        poles = control.poles(control.feedback(control.ss(k) * g["attitude", "torque"], 1))
        assert np.any(poles.real > 1e-9) and not a.closed_loop_stable


def _dispersed(count, seed=3):
    rng = np.random.default_rng(seed)
    sats = [replace(ATS_D, boom_bending_stiffness=ATS_D.boom_bending_stiffness * rng.uniform(0.9, 1.1),
                    tip_mass=ATS_D.tip_mass * rng.uniform(0.9, 1.1),
                    body_inertia=ATS_D.body_inertia * rng.uniform(0.95, 1.05)) for _ in range(count)]
    return [plant(s, n, z) for s, n, z in zip(sats, rng.choice([6, 10, 20], count), 10**rng.uniform(-4, -2, count))]


@pytest.mark.parametrize("output", ["attitude", "rate"])
def test_each_result_is_analyze_loops_on_that_plant(output):
    """Consistency check: the same grid and searches, the sums over modes in another order.

    The anti-resonances in the grid differ in their last bits (the padded
    sums): L there by up to (1e-16 / zeta) relative, 1e-12 at zeta = 1e-4,
    hence 1e-10 on the grid's values.  Crossovers are refined to 1e-14
    relative (brentq).  The |S| and |T| peak values agree to rounding, but
    the frequency of a flat maximum is only defined to about sqrt(eps): a
    change of 1e-16 in L moves it by up to ~1e-8 relative (measured 4e-8 on
    the general satellites below), so 1e-7 there.
    """
    k = pd_controller(J, 0.003)
    if output == "rate":
        k = pd_controller(J, 0.003) / control.tf([1, 0], [1])     # the same loop through the rate output
    plants = _dispersed(12)
    batch = batch_analyze_loop(plants, k, output, "torque")
    for g, b in zip(plants, batch):
        a = analyze_loop(g, k, output, "torque")
        assert b.omega.size == a.omega.size
        np.testing.assert_allclose(b.omega, a.omega, rtol=1e-14)
        np.testing.assert_allclose(b.loop, a.loop, rtol=1e-10)
        assert len(b.gain_crossovers) == len(a.gain_crossovers) > 0
        assert len(b.phase_crossovers) == len(a.phase_crossovers)
        for x, y in zip(b.gain_crossovers + b.phase_crossovers, a.gain_crossovers + a.phase_crossovers):
            assert x.omega_rad_s == pytest.approx(y.omega_rad_s, rel=1e-12)
            assert x.margin == pytest.approx(y.margin, rel=1e-10, abs=1e-10)
        _assert_same_figures(b, a)
        assert [m.omega_rad_s for m in b.modal_margins] == [m.omega_rad_s for m in a.modal_margins]
        np.testing.assert_allclose([m.distance_to_critical for m in b.modal_margins],
                                   [m.distance_to_critical for m in a.modal_margins], rtol=1e-10)


def _assert_same_figures(b, a):
    """The batch's margins, peaks and stability against analyze_loop's (tolerances sized above)."""
    for figure in ("phase_margin_deg", "gain_margin_db", "delay_margin_s", "sensitivity_peak",
                   "complementary_sensitivity_peak"):
        assert getattr(b, figure) == pytest.approx(getattr(a, figure), rel=1e-10)
    for figure in ("sensitivity_peak_omega", "complementary_sensitivity_peak_omega"):
        assert getattr(b, figure) == pytest.approx(getattr(a, figure), rel=1e-7)
    assert b.closed_loop_stable == a.closed_loop_stable


@pytest.mark.parametrize("example, axis", [("sail_cross.toml", "x"), ("four_booms_3d.toml", "y")])
def test_general_satellites_with_repeated_frequencies_as_analyze_loop(example, axis):
    """Consistency check on three-axis plants (repeated pairs of modes): tolerances as above."""
    sat = GeneralSatellite.from_toml(ROOT / "examples" / example)
    from statespace.general_plant import axis_inertias
    k = pd_controller(axis_inertias(sat)["xyz".index(axis)], 0.003)
    plants = [plant(sat, n, z) for n, z in ((6, 1e-3), (9, 3e-4))]
    pair = (f"attitude_{axis}", f"torque_{axis}")
    for g, b in zip(plants, batch_analyze_loop(plants, k, *pair)):
        a = analyze_loop(g, k, *pair)
        assert len(b.gain_crossovers) == len(a.gain_crossovers) > 0
        _assert_same_figures(b, a)


def test_an_undamped_mode_in_the_loop_is_refused_by_name():
    """zeta = 0: the loop gain is infinite at the mode's frequency (a grid point); the margins there
    are not defined.  Refused naming zeta, by both analyses and the sampled one; a mode the pair does
    not see may be undamped."""
    from controllers.attitude import discrete_controller
    from statespace.sampled_loop import analyze_sampled_loop
    k = pd_controller(J, 0.003)
    undamped = plant(ATS_D, 4, 0.0)
    with pytest.raises(ValueError, match=r"plants\[1\]: the attitude/torque pair has undamped flexible modes "
                                         r"\(zeta = 0 at 0\.0911"):
        batch_analyze_loop([plant(ATS_D, 4), undamped], k)
    with pytest.raises(ValueError, match="accepted zeta is > 0"):
        analyze_loop(undamped, k)
    with pytest.raises(ValueError, match="undamped flexible modes"):
        analyze_sampled_loop(undamped, discrete_controller(k, 0.5))
    # the first (symmetric) mode is neither driven by torque nor seen in attitude
    assert analyze_loop(plant(ATS_D, 4, [0.0, 1e-3, 1e-3, 1e-3]), k).closed_loop_stable


def test_a_loop_that_is_nan_at_the_band_edges_widens_to_the_last_decade():
    """enclosing_decades: an edge whose gain cannot be judged (NaN) is widened, as a failed test is:
    12 decades each way, 200 points per decade and both ends."""
    from statespace.loop_analysis import enclosing_decades
    extra = enclosing_decades(lambda w: np.full(np.shape(w), np.nan), 1.0, 10.0)
    assert extra.size == 2 * (200 * 12 + 2)
    assert extra.min() == pytest.approx(1e-12) and extra.max() == pytest.approx(1e13)


def test_bad_input_names_the_plant_and_the_accepted_kind():
    k = pd_controller(J, 0.003)
    g = plant(ATS_D, 2)
    assert batch_analyze_loop([], k) == []
    with pytest.raises(ValueError, match=r"plants\[1\] is discrete-time"):
        batch_analyze_loop([g, control.c2d(g, 0.1)], k)
    with pytest.raises(ValueError, match="continuous-time SISO"):
        batch_analyze_loop([g], control.ss(np.zeros((1, 1)), np.zeros((1, 2)), np.zeros((2, 1)), np.zeros((2, 2))))
    with pytest.raises(ValueError, match="output 'pitch' is not an output"):
        batch_analyze_loop([g], k, "pitch")


def test_a_campaign_block_gives_the_rows_of_its_samples_one_by_one():
    """Consistency check of the batching in campaigns.evaluations: one block of 8 samples (one of
    them invalid) against each sample evaluated alone."""
    stiffness = Dispersion("satellite.boom_bending_stiffness", "grid", values=(22.0, 25.0, -1.0, 28.0))
    zeta = Dispersion("zeta", "grid", values=(1e-4, 1e-2))
    campaign = Campaign(ATS_D, (stiffness, zeta), "margins", Design(modes=8), samples=1, seed=2)
    names, values, seeds = campaign.table()
    block = evaluate_samples(campaign, list(range(len(values))), names, values, seeds)
    assert sum(row["error"] != "" for row in block) == 2
    for n, row in enumerate(block):
        [alone] = evaluate_samples(campaign, [n], names, values[n:n + 1], seeds[n:n + 1])
        assert row.keys() == alone.keys() and row["error"] == alone["error"]
        for key, value in row.items():
            if isinstance(value, float) and not math.isnan(value):
                assert value == pytest.approx(alone[key], rel=1e-12), key


def test_a_general_satellite_block_gives_the_rows_of_its_samples_one_by_one():
    sat = GeneralSatellite.from_toml(ROOT / "examples" / "ats_d_general.toml")
    boom = sat.booms[0].name
    d = Dispersion(f"satellite.boom.{boom}.mass_per_length", "grid", values=(0.8e-3, 0.9e-3, 1.0e-3))
    campaign = Campaign(sat, (d,), "margins", Design(modes=6), samples=1)
    names, values, seeds = campaign.table()
    block = evaluate_samples(campaign, [0, 1, 2], names, values, seeds)
    for n, row in enumerate(block):
        [alone] = evaluate_samples(campaign, [n], names, values[n:n + 1], seeds[n:n + 1])
        assert row["error"] == alone["error"] == "" and row["worst_axis"] == alone["worst_axis"]
        assert row["phase_margin_deg"] == pytest.approx(alone["phase_margin_deg"], rel=1e-12)
        assert row["sensitivity_peak"] == pytest.approx(alone["sensitivity_peak"], rel=1e-12)
