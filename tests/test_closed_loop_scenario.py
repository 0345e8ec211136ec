"""scenarios/closed_loop.py: the rigid-body PD design flown against the flexible ATS-D plant."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def run(*args):
    return subprocess.run([sys.executable, "scenarios/closed_loop.py", *args], cwd=REPO,
                          capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    out = tmp_path_factory.mktemp("closed_loop")
    result = run("--out", str(out), "--hours", "1.5")
    assert result.returncode == 0, result.stderr
    return json.loads((out / "results.json").read_text()), out


def test_results_carry_the_summary(results):
    doc, out = results
    for label in ("hold", "slew"):
        run_ = doc["runs"][label]
        for key in ("peak_root_moment_1", "peak_root_moment_2", "settling_time_s", "total_impulse",
                    "firing_count"):
            assert key in run_
        assert run_["firing_count"] > 0 and run_["total_impulse"] > 0
    for name in doc["figures"]:
        assert (out / name).read_bytes()[:4] == b"\x89PNG"


def test_slew_settles_and_stays_far_below_buckling(results):
    doc, _ = results
    slew = doc["runs"]["slew"]
    # a slew to within 10% (or twice the modulator dead band) in well under the run
    assert slew["settling_time_s"] < 0.5 * slew["duration_s"]
    # the booms' critical buckling moment is about 1 ft lb (Frisch section 6)
    assert slew["peak_root_moment_1"] < 1e-2 and slew["peak_root_moment_2"] < 1e-2
    # total impulse bounded by thrust * time (hand bound): thrust = max_torque / (2 R)
    thrust = doc["max_torque"] / (2 * doc["satellite"]["body_radius"])
    assert slew["total_impulse"] <= thrust * slew["duration_s"]


def test_the_hold_has_no_settling_time_and_the_metrics_are_in_the_results(results):
    doc, _ = results
    hold, slew = doc["runs"]["hold"], doc["runs"]["slew"]
    # a hold starts inside its band: no transient, no settling time (it used to say 0 s), and why
    assert hold["settling_time_s"] is None and "no transient to settle" in hold["settling_note"]
    assert slew["settling_note"].startswith("settled")
    for run_ in (hold, slew):
        for name in ("limit_cycle", "fast_limit_cycle"):
            cycle = run_[name]
            assert {"amplitude_rad", "period_s", "state", "threshold_rad"} <= set(cycle)
            assert cycle["state"] in ("none", "decaying", "sustained", "growing")
        # the ripple left at the end of the default runs is far inside half the dead band
        assert run_["limit_cycle"]["state"] == "none" and run_["limit_cycle"]["threshold_rad"] > 0
        assert run_["steady_error"]["max_rad"] <= run_["peak_attitude_error_rad"]
        assert 0 < run_["duty_cycle"] < 1
        assert run_["on_time_s"] == pytest.approx(run_["duty_cycle"] * run_["duration_s"], rel=1e-9)
    # propellant by hand: m = I / (Isp g0), US customary (lb s, slug), g0 = 9.80665 / 0.3048 ft/s^2, Isp 70 s
    assert doc["specific_impulse_s"] == 70.0 and doc["propellant_mass_unit"] == "slug"
    for run_ in (hold, slew):
        assert run_["propellant_mass"] == pytest.approx(run_["total_impulse"] / (70.0 * 9.80665 / 0.3048),
                                                        rel=1e-12)
    # the slew overshoots its 5 mrad target by less than the band
    assert 0 < slew["overshoot_rad"] < slew["settling_band_rad"]


def test_a_slew_ending_in_a_flexible_limit_cycle_claims_no_settling(tmp_path):
    # a bandwidth above the first flexible modes and strong thrusters: the attitude error enters the
    # 0.5 mrad band within a minute (the old report: "settling 52 s"), but the thrusters keep firing
    # on a ~3 s flexible cycle (ATS-D's ninth and tenth modes, 3.0 s) to the end of the run
    result = run("--out", str(tmp_path), "--hours", "1", "--bandwidth", "0.1", "--max-torque", "1e-2",
                 "--isp", "220")
    assert result.returncode == 0, result.stderr
    doc = json.loads((tmp_path / "results.json").read_text())
    slew = doc["runs"]["slew"]
    assert slew["settling_time_s"] is None
    assert "not settled" in slew["settling_note"] and "limit cycle" in slew["settling_note"]
    fast = slew["fast_limit_cycle"]
    assert fast["state"] == "sustained"
    assert 2.5 < fast["period_s"] < 3.2
    assert fast["threshold_rad"] < fast["amplitude_rad"] < slew["settling_band_rad"]
    assert "limit cycle" in result.stdout
    assert slew["propellant_mass"] == pytest.approx(slew["total_impulse"] / (220.0 * 9.80665 / 0.3048), rel=1e-12)


def test_a_hold_without_firings_claims_no_settling(tmp_path):
    # thrusters so strong that the disturbance never reaches the dead band: the old report "settling 0 s"
    result = run("--out", str(tmp_path), "--hours", "0.5", "--max-torque", "1e-2")
    assert result.returncode == 0, result.stderr
    hold = json.loads((tmp_path / "results.json").read_text())["runs"]["hold"]
    assert hold["firing_count"] == 0 and hold["total_impulse"] == 0 and hold["propellant_mass"] == 0
    assert hold["settling_time_s"] is None and "no settling time" in hold["settling_note"]
    assert "settling 0 s" not in result.stdout


@pytest.mark.parametrize("args", [["--zeta", "-1"], ["--bandwidth", "0"], ["--satellite", "/nope.toml"],
                                  ["--modes", "x"], ["--isp", "0"], ["--isp", "nan"]])
def test_bad_options_one_line(args):
    result = run(*args)
    assert result.returncode != 0
    assert "Traceback" not in result.stderr and len(result.stderr.strip().splitlines()) == 1


def test_results_are_strict_json(results):
    """No Infinity or NaN tokens (RFC 8259): strict parsers elsewhere must read results.json."""
    _, out = results
    def refuse(token):
        raise ValueError(f"non-standard JSON token {token}")
    json.loads((out / "results.json").read_text(), parse_constant=refuse)
