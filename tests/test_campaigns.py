"""Robustness campaigns: distributions, the reproducible table, evaluations, a real Dask cluster.

The Dask tests start real `LocalCluster`s of worker processes (not mocks): one
kills a worker mid-campaign and finds every sample exactly once.
"""

import json
import math
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

from dataclasses import replace

import numpy as np
import pytest
from scipy import stats

from campaigns import Campaign, Design, read_campaign, run_campaign, summarize, worst_cases
from campaigns.dispersions import Dispersion, dispersion_from_spec, sample_table
from campaigns.evaluations import evaluate_samples
from campaigns.runner import local_client, results_frame
from statespace import Satellite

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "ats_d_dispersions.toml"


def write(tmp_path, text, name="d.toml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


# -- distributions: sample statistics against the distributions' own moments -------------------------

def _draws(dispersion, n=40_000, seed=7):
    names, values, _ = sample_table([dispersion], n, seed)
    return values[:, 0]


def test_uniform_relative_mean_and_bounds_within_their_confidence_interval():
    d = dispersion_from_spec("x", {"distribution": "uniform", "relative": 0.1}, 26.0)
    assert (d.low, d.high) == pytest.approx((23.4, 28.6))
    x = _draws(d)
    assert x.min() >= 23.4 and x.max() <= 28.6
    sigma = (28.6 - 23.4) / math.sqrt(12)
    assert abs(x.mean() - 26.0) < 4 * sigma / math.sqrt(x.size)
    assert x.std() == pytest.approx(sigma, rel=0.02)


def test_log_uniform_is_uniform_in_the_logarithm():
    d = dispersion_from_spec("zeta", {"distribution": "log_uniform", "low": 1e-4, "high": 1e-2}, 1e-3)
    x = _draws(d)
    u = np.log10(x)
    assert u.min() >= -4 and u.max() <= -2
    assert abs(u.mean() + 3.0) < 4 * (2 / math.sqrt(12)) / math.sqrt(x.size)
    # each decade holds half the samples
    assert abs(np.mean(x < 1e-3) - 0.5) < 4 * 0.5 / math.sqrt(x.size)


def test_normal_mean_and_sigma():
    d = dispersion_from_spec("x", {"distribution": "normal", "relative_sigma": 0.05}, 76.9)
    x = _draws(d)
    assert abs(x.mean() - 76.9) < 4 * 76.9 * 0.05 / math.sqrt(x.size)
    assert x.std() == pytest.approx(76.9 * 0.05, rel=0.02)


def test_truncated_normal_against_scipy_truncnorm():
    d = dispersion_from_spec("x", {"distribution": "truncated_normal", "mean": 1.0, "sigma": 0.2, "low": 0.9,
                                   "high": 1.5}, 1.0)
    x = _draws(d)
    reference = stats.truncnorm((0.9 - 1.0) / 0.2, (1.5 - 1.0) / 0.2, loc=1.0, scale=0.2)
    assert x.min() >= 0.9 and x.max() <= 1.5
    assert abs(x.mean() - reference.mean()) < 4 * reference.std() / math.sqrt(x.size)
    assert x.std() == pytest.approx(reference.std(), rel=0.02)
    assert stats.kstest(x, reference.cdf).pvalue > 1e-3


def test_grid_sweeps_every_combination_with_the_first_grid_slowest():
    a = Dispersion("a", "grid", values=(1.0, 2.0))
    b = Dispersion("b", "grid", values=(10.0, 20.0, 30.0))
    r = dispersion_from_spec("r", {"distribution": "uniform", "low": 0.0, "high": 1.0}, 0.5)
    names, values, _ = sample_table([a, b, r], 2, 3)
    assert names == ["a", "b", "r"]
    assert values.shape == (12, 3)
    assert values[:, 0].tolist() == [1.0] * 6 + [2.0] * 6
    assert values[:4, 1].tolist() == [10.0, 10.0, 20.0, 20.0]


def test_each_sample_has_its_own_stream():
    """Sample i's values do not depend on how many samples the campaign has (nor on any worker)."""
    ds = [dispersion_from_spec("x", {"distribution": "uniform", "low": 0.0, "high": 1.0}, 0.5),
          dispersion_from_spec("y", {"distribution": "normal", "mean": 0.0, "sigma": 1.0}, 0.0)]
    _, small, seeds_small = sample_table(ds, 10, 42)
    _, large, seeds_large = sample_table(ds, 50, 42)
    np.testing.assert_array_equal(small, large[:10])
    np.testing.assert_array_equal(seeds_small, seeds_large[:10])
    _, other, _ = sample_table(ds, 10, 43)
    assert not np.any(other == small)
    assert len(set(seeds_large.tolist())) == 50


@pytest.mark.parametrize("spec, message", [
    ({"distribution": "gaussian", "sigma": 1}, "distribution must be one of"),
    ({"distribution": "uniform"}, "needs low and high, or relative"),
    ({"distribution": "uniform", "low": 2, "high": 1}, "low must be < high"),
    ({"distribution": "uniform", "relative": 0.1, "low": 1}, "not both"),
    ({"distribution": "normal"}, "exactly one of sigma or relative_sigma"),
    ({"distribution": "normal", "sigma": -1}, "sigma must be > 0"),
    ({"distribution": "log_uniform", "low": 0, "high": 1}, "0 < low < high"),
    ({"distribution": "log_uniform", "factor": 0.5}, "factor must be > 1"),
    ({"distribution": "grid", "values": []}, "non-empty list"),
    ({"distribution": "uniform", "low": float("nan"), "high": 1}, "low must be a finite number"),
    ({"distribution": "uniform", "low": 0, "high": 1, "mean": 3}, "unknown keys ['mean']"),
    ({"low": 0}, "a table with a 'distribution' key"),
])
def test_bad_dispersions_name_the_quantity_and_the_key(spec, message):
    with pytest.raises(ValueError, match="dispersion of x") as error:
        dispersion_from_spec("x", spec, 1.0)
    assert message in str(error.value)


# -- the dispersion file -------------------------------------------------------------------------------

def test_example_file_reads_as_the_issue_describes():
    campaign = read_campaign(EXAMPLE)
    described = {d.quantity: d for d in campaign.dispersions}
    sat = Satellite.ats_d()
    for name, fraction in (("boom_bending_stiffness", 0.1), ("boom_mass_per_length", 0.1), ("tip_mass", 0.1),
                           ("body_inertia", 0.05)):
        d = described[f"satellite.{name}"]
        nominal = getattr(sat, name)
        assert (d.low, d.high) == pytest.approx((nominal * (1 - fraction), nominal * (1 + fraction)))
    assert (described["zeta"].distribution, described["zeta"].low, described["zeta"].high) == \
        ("log_uniform", 1e-4, 1e-2)
    assert campaign.evaluation == "margins" and campaign.design.modes == 20
    assert [r.describe() for r in campaign.applied_requirements] == ["phase_margin_deg >= 5"]
    assert [r.figure for r in campaign.with_options(evaluation="buckling").applied_requirements] == \
        ["buckling_ratio"]


@pytest.mark.parametrize("text, message", [
    ("[disperse.satellite.boom_lenght]\ndistribution = 'uniform'\nrelative = 0.1\n", "'satellite.boom_lenght' is not"),
    ("[design]\nmodez = 3\n[disperse.zeta]\ndistribution = 'uniform'\nrelative = 0.1\n", "unknown keys ['modez']"),
    ("[design]\nmodes = 0\n[disperse.zeta]\ndistribution = 'uniform'\nrelative = 0.1\n", "design.modes must be"),
    ("[campaign]\nseed = -1\n[disperse.zeta]\ndistribution = 'uniform'\nrelative = 0.1\n", "seed must be"),
    ("[campaign]\nevaluate = 'fast'\n[disperse.zeta]\ndistribution = 'uniform'\nrelative = 0.1\n",
     "evaluate must be one of"),
    ("[requirements]\nphase_margin = { min = 3 }\n[disperse.zeta]\ndistribution = 'uniform'\nrelative = 0.1\n",
     "'phase_margin' is not a figure"),
    ("[campaign]\nseed = 1\n", "no [disperse.<quantity>] table"),
    ("[dispersions.zeta]\ndistribution = 'uniform'\n", "unknown tables ['dispersions']"),
    ("[campaign]\nevaluate = 'buckling'\n[disperse.zeta]\ndistribution = 'uniform'\nrelative = 0.1\n",
     "needs design.buckling_moment"),
])
def test_bad_dispersion_files_are_one_line_naming_the_file(tmp_path, text, message):
    path = write(tmp_path, text)
    with pytest.raises(ValueError) as error:
        read_campaign(path)
    assert str(path) in str(error.value) and message in str(error.value)
    assert "\n" not in str(error.value)


def test_general_satellite_quantities_per_boom(tmp_path):
    from statespace import GeneralSatellite
    sat = GeneralSatellite.from_toml(ROOT / "examples" / "four_booms_3d.toml")
    path = write(tmp_path, """
        [disperse.satellite.boom."*".bending_stiffness]
        distribution = "uniform"
        relative = 0.1
        [disperse.satellite.body.mass]
        distribution = "uniform"
        relative = 0.05
    """)
    campaign = read_campaign(path, sat)
    names = [b.name for b in sat.booms]
    assert campaign.quantities == [f"satellite.boom.{n}.bending_stiffness" for n in names] + ["satellite.body.mass"]
    # a factor of the nominal pair, each boom drawn on its own
    d = campaign.dispersions[0]
    assert (d.low, d.high) == pytest.approx((0.9, 1.1))
    columns, values, _ = campaign.table()
    assert len(set(values[0, :len(names)].tolist())) == len(names)
    from campaigns.design import SatelliteQuantities
    sample = SatelliteQuantities(sat).sample(dict(zip(columns, values[0])))
    k = columns.index(f"satellite.boom.{names[1]}.bending_stiffness")
    assert np.allclose(sample.booms[1].bending_stiffness, np.asarray(sat.booms[1].bending_stiffness) * values[0, k])
    with pytest.raises(ValueError, match="takes the paper's satellite"):
        read_campaign(path, sat, evaluation="buckling")


# -- evaluations against independent references -------------------------------------------------------

def _campaign(dispersions, evaluation="margins", **design):
    return Campaign(Satellite.ats_d(), tuple(dispersions), evaluation, Design(**design), samples=4, seed=5)


def test_margins_row_against_python_control_margins_of_the_same_loop():
    """An independent margin finder: python-control's stability_margins on its own dense FRD of K P.

    Moderately damped (zeta = 0.02) so that a dense grid resolves every crossover for python-control.
    """
    import control
    from controllers.attitude import pd_controller
    from statespace import plant
    stiffness = Dispersion("satellite.boom_bending_stiffness", "grid", values=(24.0,))
    campaign = _campaign([stiffness], modes=6, zeta=0.02).with_options(samples=1)
    names, values, seeds = campaign.table()
    [row] = evaluate_samples(campaign, [0], names, values, seeds)
    assert row["error"] == ""
    from dataclasses import replace
    sat = replace(Satellite.ats_d(), boom_bending_stiffness=24.0)
    loop = control.ss(pd_controller(Satellite.ats_d().total_inertia, 0.003)) * plant(sat, 6, 0.02)["attitude", "torque"]
    # python-control's own response of its own interconnection, on a dense grid (1.2e-4 relative
    # spacing); the smallest phase margin over the gain crossovers found by sign change
    omega = np.geomspace(1e-4, 10, 100_000)
    response = loop.frequency_response(omega)
    magnitude, phase = np.abs(response.complex).ravel(), np.angle(response.complex).ravel()
    crossings = np.flatnonzero(np.diff(np.sign(magnitude - 1)) != 0)
    margins = [180.0 - abs(np.degrees(phase[k])) for k in crossings]
    assert len(crossings) == row["gain_crossovers"]
    assert row["phase_margin_deg"] == pytest.approx(min(margins), abs=0.05)
    assert row["closed_loop_stable"] is True
    # the translation block is neither driven by torque nor seen in attitude: its two poles stay at 0
    poles = control.poles(control.feedback(loop, 1))
    assert np.count_nonzero(poles == 0) == 2 and np.all(poles[poles != 0].real < 0)


def test_buckling_row_against_the_periodic_response_of_the_resonance_survey():
    """The nominal satellite's worst resonant root moment: the campaign's against resonance_survey's."""
    from statespace import resonance_survey
    campaign = _campaign([Dispersion("zeta", "grid", values=(1e-3,))], "buckling", buckling_moment=1e-3,
                         resonances=4, model_modes=12).with_options(samples=1)
    names, values, seeds = campaign.table()
    [row] = evaluate_samples(campaign, [0], names, values, seeds)
    peaks = resonance_survey(Satellite.ats_d(), 4, 12, 1e-3, 1e-6)
    worst = max(peaks, key=lambda p: p.root_moment_total)
    assert row["worst_moment"] == pytest.approx(worst.root_moment_total, rel=1e-9)
    assert row["worst_resonance"] == worst.n and row["worst_moment_from_root"] == 0.0
    assert row["buckling_ratio"] == pytest.approx(worst.root_moment_total / 1e-3, rel=1e-9)
    # anywhere along the booms: mode 2's moment peaks 45 ft out (Frisch), larger than at any root
    along = campaign.with_options(design=replace(campaign.design, buckling_stations="boom"))
    [row] = evaluate_samples(along, [0], names, values, seeds)
    worst = max(peaks, key=lambda p: p.peak_moment_total)
    assert row["worst_moment"] == pytest.approx(worst.peak_moment_total, rel=1e-9)
    assert row["worst_moment_from_root"] == pytest.approx(worst.peak_location_total_from_root, rel=1e-6)


def test_nominal_buckling_row_against_the_hand_computation():
    """ATS-D's worst resonant root moment, 6.21e-4 ft lb at zeta = 1e-3 (mode 1 driven at resonance):
    the closed-form first harmonic of the triangular wave times |H| = 1/(2 zeta w^2) on the
    finite-element mode 1, as tests/test_ats_d_scenario.py computes it by hand."""
    campaign = _campaign([Dispersion("zeta", "grid", values=(1e-3,))], "buckling", buckling_moment=1.0,
                         resonances=10, model_modes=40).with_options(samples=1)
    names, values, seeds = campaign.table()
    [row] = evaluate_samples(campaign, [0], names, values, seeds)
    assert row["worst_moment"] == pytest.approx(6.21e-4, rel=0.01) and row["worst_resonance"] == 1


def test_invalid_samples_are_rows_with_their_error_and_the_campaign_goes_on():
    # a stiffness sweep through zero: Satellite refuses the samples <= 0
    d = Dispersion("satellite.boom_bending_stiffness", "grid", values=(26.0, -1.0, 20.0, 0.0, float("nan"), 30.0))
    campaign = _campaign([d], modes=4).with_options(samples=2)
    names, values, seeds = campaign.table()
    frame = results_frame(campaign, evaluate_samples(campaign, list(range(12)), names, values, seeds))
    bad = ~(values[:, 0] > 0)
    assert bad.sum() == 6
    assert all("boom_bending_stiffness" in e and "invalid sample" in e for e in frame["error"][bad])
    assert (frame["error"][~bad] == "").all()
    assert not frame["passed"][bad].any()
    assert frame["phase_margin_deg"][bad].isna().all() and frame["phase_margin_deg"][~bad].notna().all()
    summary = summarize(campaign, frame)
    assert summary["failures"]["errors"] == int(bad.sum())
    assert worst_cases(campaign, frame, 3)[0]["error"] != ""        # failed samples rank worst


# -- a real Dask cluster -----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def two_workers():
    with local_client(2) as client:
        yield client


def _small_campaign(samples=40):
    return read_campaign(EXAMPLE, samples=samples).with_options(design=Design(modes=4))


def test_tables_identical_with_one_and_two_workers(two_workers):
    campaign = _small_campaign(30)
    two = run_campaign(campaign, two_workers, samples_per_task=4)
    assert len(set(two_workers.run(os.getpid).values())) == 2
    with local_client(1) as one_client:
        one = run_campaign(campaign, one_client, samples_per_task=7)
    assert one.equals(two)
    assert two["sample"].tolist() == list(range(30))
    assert (two["error"] == "").all()


def test_a_worker_killed_mid_campaign_loses_no_sample(two_workers):
    campaign = _small_campaign(48)
    killed = []

    def kill_one(done):
        if not killed:
            pid = sorted(two_workers.run(os.getpid).values())[0]
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    frame = run_campaign(campaign, two_workers, samples_per_task=2, on_result=kill_one)
    assert killed
    assert frame["sample"].tolist() == list(range(48))
    assert (frame["error"] == "").all()
    reference = run_campaign(campaign, two_workers, samples_per_task=48)
    assert frame.equals(reference)


# -- the command line ------------------------------------------------------------------------------------

def _scenario(*args, cwd=ROOT):
    return subprocess.run([sys.executable, str(ROOT / "scenarios" / "campaign.py"), *args], capture_output=True,
                          text=True, cwd=cwd, timeout=300)


def test_scenario_writes_the_table_summary_and_figures(tmp_path):
    import pandas as pd
    out = tmp_path / "run"
    result = _scenario("--samples", "24", "--workers", "1", "--no-progress", "--out", str(out),
                       "--evaluate", "margins")
    assert result.returncode == 0, result.stderr
    frame = pd.read_parquet(out / "results.parquet")
    assert len(frame) == 24 and "phase_margin_deg" in frame and "satellite.tip_mass" in frame
    summary = json.loads((out / "summary.json").read_text())
    assert summary["samples"] == 24 and len(summary["worst_cases"]) == 10
    assert summary["figures"]["phase_margin_deg"]["min"] == pytest.approx(frame["phase_margin_deg"].min())
    for name in summary["plots"]:
        assert (out / name).stat().st_size > 1000


@pytest.mark.parametrize("args, message", [
    (["--samples", "0"], "argument --samples"),
    (["--scheduler", "localhost"], "argument --scheduler: must be a Dask scheduler address"),
    (["--workers", "2", "--scheduler", "tcp://x:1"], "not allowed with argument"),
    (["--dispersions", "missing.toml"], "not found"),
    (["--evaluate", "quick"], "argument --evaluate"),
])
def test_scenario_bad_options_are_one_line(tmp_path, args, message):
    result = _scenario(*args, "--out", str(tmp_path / "x"))
    assert result.returncode == 2
    assert message in result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "x").exists()


def test_closed_loop_row_against_the_scalar_loop_built_by_hand():
    """One dispersed sample (stiffness, noise, misaligned thrusters) flown by ClosedLoop with blocks built here.

    The blocks are written out from the physical description (thrust = pair torque cos(tilt) / 2R at a
    2R lever arm, the disturbance at the first antisymmetric period), not taken from the campaign code,
    so a wiring error there (a wrong arm, thrust, seed or period) shows.
    """
    from controllers.attitude import LinearController, discrete_controller, pd_controller
    from controllers.closed_loop import ClosedLoop
    from controllers.metrics import firing_summary
    from controllers.sensors import Sensor
    from controllers.thrusters import OnOffThruster, PWPFModulator, TorqueCommand, TriangularIntensity
    from dataclasses import replace
    from statespace import natural_modes, plant
    dispersions = [Dispersion("satellite.boom_bending_stiffness", "grid", values=(24.5,)),
                   Dispersion("thruster.misalignment_rad", "grid", values=(0.3,)),
                   Dispersion("sensor.noise_rad", "grid", values=(2e-6,))]
    campaign = _campaign(dispersions, "closed_loop", modes=4, steps=3000, slew_rad=2e-3).with_options(samples=1)
    names, values, seeds = campaign.table()
    [row] = evaluate_samples(campaign, [0], names, values, seeds)
    assert row["error"] == ""
    sat = replace(Satellite.ats_d(), boom_bending_stiffness=24.5)
    d = campaign.design
    modes = natural_modes(sat, 4)
    period = float(modes.period_s[list(modes.family).index("antisymmetric")])
    arm = 2 * sat.body_radius
    thrusters = OnOffThruster(d.max_torque * math.cos(0.3) / arm, min_on_time_s=d.min_on_time_s, lever_arm=arm,
                              output="torque")
    blocks = [TriangularIntensity(1e-6, period / 3, period, output="thruster"),
              Sensor("attitude", noise_std=2e-6, seed=int(seeds[0])),
              LinearController(discrete_controller(pd_controller(Satellite.ats_d().total_inertia, 0.003), 0.1),
                               measurement="measured_attitude", reference=lambda t: 2e-3, output="torque_command"),
              TorqueCommand(d.max_torque),
              PWPFModulator(d.pwpf_gain, d.pwpf_time_constant_s, d.pwpf_on_threshold, d.pwpf_hysteresis),
              thrusters]
    result = ClosedLoop(plant(sat, 4, d.zeta), 0.1, blocks,
                        record=["attitude", "firing", "root_moment_1", "root_moment_2"]).run(3000)
    assert row["peak_root_moment_1"] == pytest.approx(np.abs(result["root_moment_1"]).max(), rel=1e-9)
    assert row["peak_root_moment_2"] == pytest.approx(np.abs(result["root_moment_2"]).max(), rel=1e-9)
    assert row["peak_attitude_error_rad"] == pytest.approx(np.abs(result["attitude"] - 2e-3).max(), rel=1e-9)
    assert row["firings"] == firing_summary(result["firing"], 0.1).firings == thrusters.firings
    assert row["total_impulse"] == pytest.approx(thrusters.impulse, rel=1e-12)
    # propellant at the design's 70 s: impulse / (Isp g0), g0 in ft/s^2 for the US satellite
    assert row["propellant_mass"] == pytest.approx(thrusters.impulse / (70.0 * 9.80665 / 0.3048), rel=1e-12)


def test_closed_loop_campaign_on_the_cluster(two_workers):
    campaign = read_campaign(EXAMPLE, samples=8, evaluation="closed_loop").with_options(
        design=Design(modes=4, steps=2000))
    frame = run_campaign(campaign, two_workers, samples_per_task=3)
    assert (frame["error"] == "").all() and frame["sample"].tolist() == list(range(8))
    assert (frame["firings"] > 0).all() and (frame["peak_root_moment_1"] > 0).all()


def test_general_satellite_margins_are_the_worst_axis():
    """Each axis's row against analyze_loop on that axis of the same dispersed plant."""
    from statespace import GeneralSatellite, analyze_loop, plant
    from statespace.general_plant import axis_inertias
    from controllers.attitude import pd_controller
    from campaigns.design import SatelliteQuantities
    sat = GeneralSatellite.from_toml(ROOT / "examples" / "ats_d_general.toml")
    names = [b.name for b in sat.booms]
    d = Dispersion(f"satellite.boom.{names[0]}.mass_per_length", "grid", values=(0.9e-3,))
    campaign = Campaign(sat, (d,), "margins", Design(modes=6), samples=1)
    columns, values, seeds = campaign.table()
    [row] = evaluate_samples(campaign, [0], columns, values, seeds)
    assert row["error"] == ""
    sample = SatelliteQuantities(sat).sample({d.quantity: 0.9e-3})
    g = plant(sample, 6, 1e-3)
    inertias = axis_inertias(sat)
    margins = {axis: analyze_loop(g, pd_controller(inertias[k], 0.003), f"attitude_{axis}", f"torque_{axis}")
               for k, axis in enumerate("xyz")}
    worst = min(margins, key=lambda a: margins[a].phase_margin_deg)
    assert row["worst_axis"] == worst
    assert row["phase_margin_deg"] == pytest.approx(margins[worst].phase_margin_deg, rel=1e-12)


def test_scenario_runs_on_an_existing_scheduler(two_workers, tmp_path):
    """--scheduler: the same campaign on a cluster the scenario did not start, by its address."""
    import pandas as pd
    out = tmp_path / "remote"
    address = two_workers.scheduler.address
    result = _scenario("--samples", "6", "--scheduler", address, "--no-progress", "--out", str(out),
                       "--evaluate", "buckling")
    assert result.returncode == 0, result.stderr
    assert "on 2 workers" in result.stdout
    frame = pd.read_parquet(out / "results.parquet")
    assert (frame["error"] == "").all() and (frame["buckling_ratio"] > 0).all()


@pytest.mark.slow
def test_scenario_reports_a_scheduler_that_is_not_there(tmp_path):
    result = _scenario("--samples", "2", "--scheduler", "tcp://127.0.0.1:9", "--out", str(tmp_path / "x"))
    assert result.returncode == 1
    assert "no Dask scheduler at tcp://127.0.0.1:9" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_a_slow_controller_has_its_rigid_crossover_found():
    """A bandwidth far below the first mode: the crossover of PD on the rigid body 1/(J s^2), by hand.

    (The plant's default grid starts a decade below the first mode: the sample would otherwise read
    infinite margins and pass.)
    """
    from scipy.optimize import brentq
    from controllers.attitude import pd_controller
    campaign = _campaign([Dispersion("controller.bandwidth_rad_s", "grid", values=(1e-4,))], modes=6)
    campaign = campaign.with_options(samples=1)
    names, values, seeds = campaign.table()
    [row] = evaluate_samples(campaign, [0], names, values, seeds)
    assert row["error"] == ""
    inertia = Satellite.ats_d().total_inertia
    k = pd_controller(inertia, 1e-4)
    rigid = lambda w: complex(np.asarray(k(1j * w)).ravel()[0]) / (inertia * (1j * w)**2)
    w_c = brentq(lambda w: abs(rigid(w)) - 1, 1e-6, 1e-2, xtol=1e-16)
    # the flexible modes add their static compliance, about (w_c / w_1)^2 = 1e-4 of the rigid term at
    # the crossover: a few thousandths of a degree of phase
    assert row["phase_margin_deg"] == pytest.approx(180 + np.degrees(np.angle(rigid(w_c))), abs=0.01)
    assert row["gain_crossovers"] >= 1


def test_general_satellite_figures_are_each_the_worst_over_the_axes():
    from statespace import GeneralSatellite, analyze_loop, plant
    from statespace.general_plant import axis_inertias
    from controllers.attitude import pd_controller
    sat = GeneralSatellite.from_toml(ROOT / "examples" / "four_booms_3d.toml")
    d = Dispersion("zeta", "grid", values=(2e-3,))
    campaign = Campaign(sat, (d,), "margins", Design(modes=6), samples=1)
    names, values, seeds = campaign.table()
    [row] = evaluate_samples(campaign, [0], names, values, seeds)
    assert row["error"] == ""
    g = plant(sat, 6, 2e-3)
    first = min(abs(np.linalg.eigvals(np.asarray(g.A)))[abs(np.linalg.eigvals(np.asarray(g.A))) > 1e-9])
    band = (0.1 * min(0.003, first), 1e3)
    axes = {a: analyze_loop(g, pd_controller(j, 0.003), f"attitude_{a}", f"torque_{a}", band=band)
            for a, j in zip("xyz", axis_inertias(sat))}
    assert all(a.gain_crossovers and a.gain_crossovers[0].omega_rad_s < 0.01 for a in axes.values())
    assert row["phase_margin_deg"] == pytest.approx(min(a.phase_margin_deg for a in axes.values()), rel=1e-9)
    assert row["delay_margin_s"] == pytest.approx(min(a.delay_margin_s for a in axes.values()), rel=1e-9)
    assert row["sensitivity_peak"] == pytest.approx(max(a.sensitivity_peak for a in axes.values()), rel=1e-9)
    assert row["gain_crossovers"] == max(len(a.gain_crossovers) for a in axes.values())


@pytest.mark.parametrize("evaluation, quantity, message", [
    ("margins", "sensor.noise_rad", "does not use sensor.noise_rad"),
    ("buckling", "controller.bandwidth_rad_s", "does not use controller.bandwidth_rad_s"),
])
def test_a_design_quantity_the_evaluation_ignores_is_refused(evaluation, quantity, message):
    d = Dispersion(quantity, "grid", values=(1e-3,))
    with pytest.raises(ValueError, match=message):
        Campaign(Satellite.ats_d(), (d,), evaluation, Design(buckling_moment=1.0))


def test_relative_dispersions_of_a_zero_or_missing_nominal_say_so(tmp_path):
    path = write(tmp_path, "[disperse.sensor.bias_rad]\ndistribution = 'uniform'\nrelative = 0.1\n"
                           "[campaign]\nevaluate = 'closed_loop'\n")
    with pytest.raises(ValueError, match="relative is relative to the nominal value, which is 0.0 here"):
        read_campaign(path)
    from statespace import GeneralSatellite
    sat = GeneralSatellite.from_toml(ROOT / "examples" / "four_booms_3d.toml")
    path = write(tmp_path, "[disperse.controller.inertia]\ndistribution = 'uniform'\nlow = 1\nhigh = 2\n")
    with pytest.raises(ValueError, match="designed on each axis's nominal inertia"):
        read_campaign(path, sat)


def test_requirements_nan_does_not_apply_and_failed_samples_rank_first():
    from campaigns import Requirement
    requirement = Requirement("settling_time_s", maximum=100.0)
    assert requirement.holds(np.array([50.0, np.nan, 150.0, np.inf])).tolist() == [True, True, False, False]
    d = Dispersion("satellite.boom_bending_stiffness", "grid", values=(26.0, -1.0, 20.0))
    campaign = _campaign([d], modes=4).with_options(samples=1, requirements=(
        Requirement("phase_margin_deg", minimum=6.0),))
    names, values, seeds = campaign.table()
    frame = results_frame(campaign, evaluate_samples(campaign, [0, 1, 2], names, values, seeds))
    assert str(frame["gain_crossovers"].dtype) == "Int64"
    ranked = [r["sample"] for r in worst_cases(campaign, frame, 3)]
    failed = frame["sample"][~frame["passed"]].tolist()
    assert ranked[:len(failed)] == sorted(failed, key=ranked.index) and set(ranked[:len(failed)]) == set(failed)


@pytest.mark.parametrize("total, workers", [(10_000, 2), (10**6, 64), (10**6, 8), (1000, 64), (100, 2)])
def test_default_task_size_keeps_the_overheads_small_and_every_worker_busy(total, workers):
    """The rule against its two 5 % conditions (hand computation with the module's cost figures):
    a task's overhead against its compute, and the one scheduler's time for all the tasks against the
    run's wall time, wherever the campaign is large enough to give every worker such a task."""
    from campaigns.runner import SAMPLE_S, TASK_OVERHEAD_S, default_samples_per_task
    size = default_samples_per_task("margins", total, workers)
    tasks = math.ceil(total / size)
    assert tasks >= workers or size == math.ceil(total / workers)      # no worker left without a task
    if total / workers >= 20 * workers:                               # large enough for both conditions
        assert TASK_OVERHEAD_S <= 0.05 * size * SAMPLE_S
        assert tasks * TASK_OVERHEAD_S <= 0.05 * total * SAMPLE_S / workers
    assert default_samples_per_task("closed_loop", total, workers) <= 500
