"""scenarios/three_axis.py: modes, three-axis Bode, per-axis PD and a slew on the satellite's thrusters."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]


def run(*args):
    return subprocess.run([sys.executable, "scenarios/three_axis.py", *args], cwd=REPO,
                          capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    out = tmp_path_factory.mktemp("three_axis")
    result = run("--out", str(out), "--modes", "8", "--seconds", "150", "--isp", "220")
    assert result.returncode == 0, result.stderr
    return json.loads((out / "results.json").read_text()), out


def test_results_and_figures(results):
    doc, out = results
    assert len(doc["modes"]) == 8
    assert [m["n"] for m in doc["modes"]] == list(range(1, 9))
    for name in doc["figures"]:
        assert (out / name).read_bytes()[:4] == b"\x89PNG"
    assert set(doc["design"]["axes"]) == {"x", "y", "z"}


def test_each_axis_crosses_over_near_its_design_and_the_loops_are_stable(results):
    doc, _ = results
    design = doc["design"]
    assert design["three_loops_closed_stable"]
    # PD on 1 / (J s^2) with w_b and zeta 0.7: the rigid loop |L| = 1 near 1.5 w_b (hand: the
    # crossover of (2 zeta w s + w^2) / s^2 is at w_c^4 = w^4 + 4 zeta^2 w^2 w_c^2, w_c = 1.55 w_b
    # before the derivative filter's lag)
    w_b = design["bandwidth_rad_s"]
    for axis in design["axes"].values():
        first = axis["gain_crossovers"][0]["omega_rad_s"]
        assert 1.2 * w_b < first < 1.8 * w_b
        assert axis["closed_loop_stable"]
        assert len(axis["modal_margins"]) == 8
    # the axis inertias are 1 / (J^-1)_ii about the centre of mass
    inertia = np.linalg.inv(np.array(doc["satellite"]["inertia_about_centre_of_mass"]))
    np.testing.assert_allclose([design["axis_inertia"][a] for a in "xyz"], 1 / np.diag(inertia), rtol=1e-12)


def test_the_slew_settles_on_the_thrusters(results):
    doc, _ = results
    slew = doc["slew"]
    assert slew["settling_time_s"] < 0.5 * slew["duration_s"]
    assert slew["final_error_rad"] <= slew["settling_band_rad"]
    assert slew["total_impulse"] == pytest.approx(sum(slew["impulse"].values()), rel=1e-12)
    assert sum(slew["firings"].values()) > 0
    # each thruster's impulse is at most its thrust for the whole run (hand bound)
    assert all(i <= 0.5 * slew["duration_s"] + 1e-9 for i in slew["impulse"].values())
    assert slew["settling_note"].startswith("settled")


def test_the_slew_metrics(results):
    doc, _ = results
    slew = doc["slew"]
    # propellant by hand: m = I / (Isp g0), SI (N s, kg), Isp 220 s as asked
    assert slew["specific_impulse_s"] == 220.0 and slew["propellant_mass_unit"] == "kg"
    assert slew["propellant_mass"] == pytest.approx(slew["total_impulse"] / (220.0 * 9.80665), rel=1e-12)
    # every thruster's on-time and duty cycle: impulse = thrust x on-time (no rise lag)
    import tomllib
    thrust = {t["name"]: t["thrust"]
              for t in tomllib.loads((REPO / "examples" / "science_satellite.toml").read_text())["thruster"]}
    assert set(thrust) == set(slew["impulse"])
    for name, impulse in slew["impulse"].items():
        assert slew["on_time_s"][name] == pytest.approx(slew["duty_cycle"][name] * slew["duration_s"], rel=1e-9)
        assert impulse == pytest.approx(thrust[name] * slew["on_time_s"][name], abs=1e-9)
    for table in ("limit_cycle", "fast_limit_cycle"):
        assert set(slew[table]) == {"x", "y", "z"}
        for axis, cycle in slew[table].items():
            assert cycle["state"] == "none"        # nothing left above half the axis' dead band
            assert cycle["threshold_rad"] == pytest.approx(0.5 * slew["dead_band_rad"]["xyz".index(axis)])
    assert slew["residual_oscillation_rad"] == [slew["limit_cycle"][a]["amplitude_rad"] for a in "xyz"]
    assert all(0 <= o < slew["settling_band_rad"] for o in slew["peak_overshoot_rad"])
    assert slew["steady_error"]["max_rad"] <= slew["settling_band_rad"]


@pytest.mark.parametrize("args, message", [
    (["--satellite", "examples/../tests/no_such.toml"], "--satellite"),
    (["--slew", "0.1,0.2"], "three comma-separated"),
    (["--bandwidth", "0"], "--bandwidth"),
    (["--modes", "0"], "--modes"),
])
def test_bad_options_are_one_line_errors(args, message):
    result = run(*args, "--out", "/tmp/never_written_three_axis")
    assert result.returncode == 2
    assert message in result.stderr and "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_a_paper_schema_file_is_refused_with_a_pointer(tmp_path):
    path = tmp_path / "paper.toml"
    path.write_text('name = "p"\nunits = "US"\n[body]\nweight = 600.0\nradius = 2.0\ninertia = 70.0\n'
                    '[booms]\nlength = 100.0\nmass_per_length = 1e-3\nbending_stiffness = 26.0\ntip_weight = 16.0\n')
    result = run("--satellite", str(path), "--out", str(tmp_path / "out"))
    assert result.returncode == 2
    assert "[[thruster]]" in result.stderr


def test_help():
    result = run("--help")
    assert result.returncode == 0 and "--slew" in result.stdout


def test_the_sampled_margins_predict_what_the_slew_does(tmp_path):
    # with one sample of computation delay the yaw loop's sampled margins go negative; the slew flown
    # on thrusters then does not settle: two independent verdicts (frequency response, time run)
    result = run("--out", str(tmp_path), "--modes", "8", "--seconds", "200", "--computation-delay")
    assert result.returncode == 0, result.stderr
    doc = json.loads((tmp_path / "results.json").read_text())
    sampled = doc["design"]["sampled_axes"]
    unstable = [a for a, axis in sampled.items() if not axis["closed_loop_stable"]]
    assert unstable and not doc["design"]["sampled_loops_stable"]
    assert doc["slew"]["residual_oscillation_growing"]
    # the limit cycle grows on an unstable axis, and the run claims no settling (JSON null for inf)
    assert any(doc["slew"][table][a]["state"] == "growing" for a in unstable
               for table in ("limit_cycle", "fast_limit_cycle"))
    assert doc["slew"]["settling_time_s"] is None and "limit cycle" in doc["slew"]["settling_note"]
    assert "unstable" in result.stdout
    # and without the delay every sampled loop is stable and the slew settles (the module's run)


def test_without_delay_the_sampled_loops_are_stable(results):
    doc, _ = results
    assert doc["design"]["sampled_loops_stable"]
    assert not doc["slew"]["residual_oscillation_growing"]
    for axis in doc["design"]["sampled_axes"].values():
        assert axis["phase_margin_deg"] > 0 and axis["delay_margin_s"] > 0
