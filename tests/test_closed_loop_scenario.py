"""scenarios/closed_loop.py: the rigid-body PD design flown against the flexible ATS-D plant."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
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


@pytest.mark.parametrize("args", [["--zeta", "-1"], ["--satellite", "/nope.toml"],
                                  *(pytest.param(a, marks=pytest.mark.slow)
                                    for a in (["--bandwidth", "0"], ["--modes", "x"], ["--isp", "0"], ["--isp", "nan"]))])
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


# ---------------------------------------------------------------------------------------------------
# the disturbance's unit, the modulator's settings, the slew profile, the reaction wheel


def _import_scenario():
    import importlib.util
    folder = str(REPO / "scenarios")
    sys.path.insert(0, folder)
    try:
        spec = importlib.util.spec_from_file_location("closed_loop_scenario", REPO / "scenarios" / "closed_loop.py")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(folder)
    return module


@pytest.fixture(scope="module")
def scenario():
    """scenarios/closed_loop.py imported in process (its option errors are checked without a start-up each)."""
    return _import_scenario()


SI_SATELLITE = """\
name = "SI satellite"
units = "SI"

[body]
mass = 100.0
inertia = 10.0
radius = 1.0

[booms]
length = 20.0
mass_per_length = 0.05
bending_stiffness = 30.0
tip_mass = 0.5
"""


def test_the_default_disturbance_is_one_micropound_in_the_satellites_unit(results, scenario, tmp_path):
    doc, _ = results
    # ATS-D (US customary): exactly Frisch's 1e-6 lb, as before
    assert doc["disturbance_peak"] == 1e-6 and doc["disturbance_unit"] == "lb"
    assert doc["actuator"] == "thrusters" and doc["profile"]["type"] == "step"
    assert doc["pwpf"] == {"gain": 4.5, "time_constant_s": 1.0, "on_threshold": 0.45, "hysteresis": 0.36}
    # an SI satellite: 1 lb = 4.4482216152605 N (0.45359237 kg times g0 = 9.80665 m/s^2)
    toml = tmp_path / "si.toml"
    toml.write_text(SI_SATELLITE)
    from statespace import Satellite
    assert scenario.frisch_disturbance(Satellite.from_toml(toml)) == pytest.approx(4.4482216152605e-6, rel=1e-15)
    result = run("--out", str(tmp_path / "si"), "--satellite", str(toml), "--hours", "0.05", "--modes", "2")
    assert result.returncode == 0, result.stderr
    si = json.loads((tmp_path / "si" / "results.json").read_text())
    assert si["disturbance_peak"] == pytest.approx(4.4482216152605e-6, rel=1e-15) and si["disturbance_unit"] == "N"
    # and an explicit force is taken as given, in the satellite's unit
    args = scenario.parse_arguments(["--disturbance-force", "2e-6"])
    assert args.disturbance_force == 2e-6
    assert "satellite's force unit" in run("--help").stdout


def test_the_modulator_settings_reach_the_dead_band(scenario, tmp_path):
    result = run("--out", str(tmp_path), "--hours", "0.05", "--modes", "0", "--pwpf-gain", "9",
                 "--pwpf-on-threshold", "0.3", "--pwpf-hysteresis", "0.1", "--pwpf-time-constant", "2")
    assert result.returncode == 0, result.stderr
    doc = json.loads((tmp_path / "results.json").read_text())
    assert doc["pwpf"] == {"gain": 9.0, "time_constant_s": 2.0, "on_threshold": 0.3, "hysteresis": 0.1}
    # dead band by hand: U_on / Km * max torque / Kp, Kp = J w^2
    from statespace import Satellite
    kp = Satellite.ats_d().total_inertia * 0.002**2
    assert doc["runs"]["hold"]["dead_band_rad"] == pytest.approx(0.3 / 9 * 1e-4 / kp, rel=1e-12)


@pytest.mark.parametrize("profile", [pytest.param("bang-coast-bang", marks=pytest.mark.slow), "smooth"])
def test_a_profiled_slew_reports_its_modal_excitation(profile, tmp_path):
    from controllers.slew import make_profile
    from statespace import Satellite, natural_modes
    result = run("--out", str(tmp_path), "--hours", "1.5", "--modes", "4", "--profile", profile,
                 "--max-rate", "1e-5")
    assert result.returncode == 0, result.stderr
    doc = json.loads((tmp_path / "results.json").read_text())
    sat = Satellite.ats_d()
    accel = 0.5 * 1e-4 / sat.total_inertia                     # default: half the torque over the inertia
    expected = make_profile(profile, 5e-3, 1e-5, accel)
    got = doc["profile"]
    assert got["type"] == ("versine" if profile == "smooth" else profile)
    assert got["max_acceleration_rad_s2"] == pytest.approx(accel, rel=1e-15)
    assert got["duration_s"] == pytest.approx(expected.duration_s, rel=1e-12)
    modes = natural_modes(sat, 4)
    rows = got["modal_excitation"]
    assert [r["n"] for r in rows] == [1, 2, 3, 4]
    np.testing.assert_allclose([r["spectrum_rad_s"] for r in rows], expected.spectrum(modes.omega_rad_s), rtol=1e-12)
    # far below the step's |angle| w at every mode: the profile's whole point
    for r in rows:
        assert r["spectrum_rad_s"] < 1e-2 * 5e-3 * r["omega_rad_s"]
    # the symmetric modes do not turn the hub: a body torque cannot drive them
    assert [r["effective_inertia"] > 0 for r in rows] == [False, True, False, True]
    slew = doc["runs"]["slew"]
    assert slew["peak_root_moment_1"] < 1e-2 and abs(slew["steady_error"]["mean_rad"]) < slew["settling_band_rad"]


def test_a_reaction_wheel_replaces_the_thrusters(tmp_path):
    result = run("--out", str(tmp_path), "--hours", "1.5", "--modes", "4", "--actuator", "wheel")
    assert result.returncode == 0, result.stderr
    doc = json.loads((tmp_path / "results.json").read_text())
    assert doc["actuator"] == "wheel" and doc["wheel"]["max_torque"] == doc["max_torque"]
    for label in ("hold", "slew"):
        run_ = doc["runs"][label]
        assert "firing_count" not in run_ and "total_impulse" not in run_
        assert run_["wheel_peak_momentum"] == pytest.approx(doc["wheel"]["inertia"] * run_["wheel_peak_speed_rad_s"],
                                                            rel=1e-12)
        assert 0 < run_["wheel_peak_speed_rad_s"] < doc["wheel"]["max_speed_rad_s"]
        assert run_["momentum_unit"] == "ft lb s"
    slew = doc["runs"]["slew"]
    assert slew["settling_note"].startswith("settled")
    # the slew's rigid momentum passes through the wheel: at most J times the peak rate, a few times J w slew
    j = 16812.632070529602
    assert slew["wheel_peak_momentum"] < 2 * j * 0.002 * 5e-3
    assert "wheel peak speed" in result.stdout


@pytest.mark.parametrize("args, option", [
    (["--disturbance-force", "0"], "--disturbance-force"), (["--disturbance-force", "nan"], "--disturbance-force"),
    (["--pwpf-gain", "0"], "--pwpf-gain"), (["--pwpf-time-constant", "-1"], "--pwpf-time-constant"),
    (["--pwpf-on-threshold", "5"], "--pwpf-on-threshold"), (["--pwpf-hysteresis", "0.45"], "--pwpf-hysteresis"),
    (["--pwpf-hysteresis", "-0.1"], "--pwpf-hysteresis"), (["--profile", "ramp"], "--profile"),
    (["--max-rate", "0"], "--max-rate"), (["--max-acceleration", "2"], "--max-acceleration"),
    (["--actuator", "jets"], "--actuator"), (["--wheel-inertia", "0"], "--wheel-inertia"),
    (["--wheel-max-speed", "1e5"], "--wheel-max-speed"),
    (["--wheel-viscous-friction", "-1"], "--wheel-viscous-friction"),
    (["--actuator", "wheel", "--wheel-coulomb-friction", "1e-4"], "--wheel-coulomb-friction"),
    (["--actuator", "wheel", "--max-torque", "1e-8"], "--wheel-coulomb-friction")])
def test_bad_new_options_are_one_line_naming_the_option_and_its_range(scenario, capsys, args, option):
    with pytest.raises(SystemExit) as exit_:
        scenario.parse_arguments(args)
    assert exit_.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and option in err
    assert "must be in" in err or "invalid choice" in err


def test_the_wheels_friction_is_not_checked_against_the_thrusters_torque(scenario):
    # the thrusters' --max-torque below the (unused) wheel's default Coulomb friction is no error
    assert scenario.parse_arguments(["--max-torque", "1e-8"]).max_torque == 1e-8


def test_a_bad_new_option_from_the_command_line():
    result = run("--pwpf-hysteresis", "0.5")
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert result.stderr.strip() == "error: argument --pwpf-hysteresis: must be in [0, 0.45) (below " \
                                    "--pwpf-on-threshold), got 0.5"


def test_plot_axes_follow_the_span():
    """Time in s up to 20 min, min up to 5 h, h beyond; angles in arcsec below 0.05 deg, else deg."""
    import importlib.util
    root = Path(__file__).resolve().parents[1] / "scenarios"
    sys.path.insert(0, str(root))
    try:
        spec = importlib.util.spec_from_file_location("closed_loop_scenario", root / "closed_loop.py")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(str(root))
    assert module.time_axis(600) == (1.0, "s") and module.time_axis(3 * 3600) == (60.0, "min")
    assert module.time_axis(10 * 3600) == (3600.0, "h")
    scale, unit = module.angle_axis(1e-4)
    assert unit == "arcsec" and scale == pytest.approx(206264.806247, rel=1e-9)
    assert module.angle_axis(5e-3) == (pytest.approx(57.29577951), "deg")
