"""scenarios/bode_analysis.py: the fragile PD loop and the robust design beside it, for ATS-D and an SI satellite.

The script runs in a subprocess (as tests/test_plant.py's scenario tests);
its results.json is checked against independent sources:

- the stated targets (phase margin >= 30 deg, every phase crossover >= 6 dB
  from |L| = 1, |L| < -6 dB at every antisymmetric mode), read from the
  robust design's own crossovers and modal margins;
- the closed loop rebuilt here from the controller parameters written to
  results.json (`pd_controller`, `structural_filter`) and a fresh plant:
  stable by `analyze_loop`'s eigenvalue test and by numpy eigenvalues of
  python-control's `feedback`;
- python-control's own state-space evaluation of K P (`frequency_response`)
  at the reported gain and phase crossovers: |L| = 1 there, L real and
  negative at the phase crossovers, with the reported phase and gain.
"""

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import control
import numpy as np
import pytest

from controllers.attitude import pd_controller, structural_filter
from statespace import Satellite, natural_modes, plant
from statespace.loop_analysis import analyze_loop

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "scenarios" / "bode_analysis.py"
ZETA = 1e-3                  # the scenario's default --zeta
MODES = 20

#: a paper-schema satellite in SI units, stiffer and lighter than ATS-D (first antisymmetric mode 1.47 rad/s)
SI_SATELLITE = """\
name = "SI test satellite"
units = "SI"

[body]
mass = 300.0                      # kg
inertia = 40.0                    # kg m^2
radius = 0.6                      # m

[booms]
length = 30.0                     # m
mass_per_length = 0.1             # kg/m
bending_stiffness = 2000.0        # N m^2
tip_mass = 5.0                    # kg
"""
SI_BANDWIDTH = 0.05               # rad/s: about 1/30 of its first antisymmetric mode, as ATS-D's default


def run(*args, timeout=120):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-W", "ignore::FutureWarning", str(SCRIPT), *map(str, args)],
                          cwd=ROOT, env=env, capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module", params=["ats_d", pytest.param("si", marks=pytest.mark.slow)])
def case(request, tmp_path_factory):
    """(satellite, out folder, results, stdout) of one scenario run (its time: benchmarks/scenarios.py)."""
    out = tmp_path_factory.mktemp(f"bode_{request.param}")
    if request.param == "ats_d":
        sat, args = Satellite.ats_d(), ()
    else:
        toml = out.parent / f"{out.name}_si.toml"
        toml.write_text(SI_SATELLITE)
        sat, args = Satellite.from_toml(toml), ("--satellite", toml, "--bandwidth", SI_BANDWIDTH)
    result = run("--out", out, *args)
    assert result.returncode == 0, result.stderr
    return sat, out, json.loads((out / "results.json").read_text()), result.stdout


@pytest.fixture(scope="module")
def rebuilt(case):
    """The robust loop rebuilt from results.json: (controller, torque -> attitude pair, analysis)."""
    sat, _, results, _ = case
    c = results["robust_design"]["controller"]
    k = pd_controller(c["inertia"], c["bandwidth_rad_s"], c["damping"], derivative_filter=c["derivative_filter"]) \
        * structural_filter(c["rolloff_rad_s"], c["rolloff_damping"], c["notches_rad_s"], c["notch_width"],
                            c["notch_depth"])
    controller = control.tf(k, inputs=["attitude"], outputs=["torque"])
    g = plant(sat, modes=MODES, zeta=ZETA)
    pair = g[g.output_labels.index("attitude"), g.input_labels.index("torque")]
    analysis = analyze_loop(g, controller, "attitude", "torque", band=tuple(results["robust_design"]["band_rad_s"]))
    return controller, pair, analysis


def loop_of(controller, pair, omega):
    """python-control's own evaluation of K(j w) P(j w)."""
    system = control.ss(controller) * pair
    return np.asarray(control.frequency_response(system, np.atleast_1d(np.asarray(omega, float))).frdata)[0, 0]


def test_the_run_writes_every_owned_file_and_keeps_the_existing_keys(case):
    sat, out, results, stdout = case
    # the three figures of before at the top level (tests/test_plant.py lists them), the loop plots beside
    assert sorted(p.name for p in out.glob("*.png")) == ["bode_thruster_root_moment.png",
                                                         "bode_torque_attitude.png", "loop_pd_attitude.png"]
    loop_plots = sorted(p.name for p in (out / "loop_plots").glob("*.png"))
    assert loop_plots == sorted([*(f"{d}_{k}.png" for d in ("fragile", "robust")
                                   for k in ("loop", "sensitivity", "nichols", "nyquist")), "plant_pole_zero.png"])
    for name in results["figures"]:
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(results["figures"]) == sorted([*(p.name for p in out.glob("*.png")),
                                                 *(f"loop_plots/{n}" for n in loop_plots)])
    sys.path.insert(0, str(ROOT / "scenarios"))
    try:
        import bode_analysis
    finally:
        sys.path.remove(str(ROOT / "scenarios"))
    written = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    assert written == {name for name in bode_analysis.OWNED}           # OWNED lists every file written
    for key in ("satellite", "zeta", "orders", "poles_rad_s", "zeros_torque_attitude_rad_s",
                "clamped_root_frequencies_rad_s", "controller", "gain_crossovers", "phase_crossovers",
                "gain_margin_db", "phase_margin_deg", "delay_margin_s", "sensitivity_peak",
                "sensitivity_peak_rad_s", "modal_margins", "closed_loop_stable", "figures"):
        assert key in results
    assert "robust_design" in results and "Is the PD loop fragile? Yes." in stdout
    assert results["satellite"]["units"] == sat.units


def test_the_fragile_design_is_fragile_and_says_why(case):
    _, _, results, _ = case
    fragile = results["robust_design"]["comparison"]["fragile"]
    assert fragile["phase_margin_deg"] == results["phase_margin_deg"] < 10
    assert len(fragile["flexible_gain_crossovers_rad_s"]) >= 2
    reason = results["robust_design"]["comparison"]["why_fragile"]
    assert f"{results['phase_margin_deg']:.3g} deg" in reason and "flexible" in reason


def test_the_robust_design_meets_the_stated_targets(case):
    sat, _, results, _ = case
    robust = results["robust_design"]
    targets = robust["targets"]
    assert targets == {"phase_margin_deg": 30.0, "gain_margin_db": 6.0, "antisymmetric_modal_gain_db": -6.0}
    assert robust["met_targets"] is True and all(robust["checks"].values())
    # from the robust design's own crossovers and modal margins
    assert min(c["margin"] for c in robust["gain_crossovers"]) >= 30.0
    assert robust["phase_margin_deg"] >= 30.0
    assert all(abs(c["margin"]) >= 6.0 for c in robust["phase_crossovers"])
    modes = natural_modes(sat, MODES)
    anti = modes.omega_rad_s[modes.family == "antisymmetric"]
    at_anti = [m for m in robust["modal_margins"] if m["n"] in robust["antisymmetric_modes"]]
    np.testing.assert_allclose([m["omega_rad_s"] for m in at_anti], anti, rtol=1e-12)
    assert max(m["gain_db"] for m in at_anti) < -6.0
    # every flexible crossover gone: one gain crossover, the rigid-body one, below the first mode
    assert len(robust["gain_crossovers"]) == 1 and robust["flexible_gain_crossovers_rad_s"] == []
    assert robust["gain_crossovers"][0]["omega_rad_s"] < 0.1 * anti[0]
    # the rule's parameters come from the satellite
    c = robust["controller"]
    assert c["rolloff_rad_s"] == pytest.approx(c["rolloff_fraction_of_first_antisymmetric_mode"] * anti[0],
                                               rel=1e-12)
    np.testing.assert_allclose(c["notches_rad_s"], anti[:len(c["notches_rad_s"])], rtol=1e-12)
    assert c["inertia"] == pytest.approx(sat.total_inertia, rel=1e-12)
    assert c["bandwidth_rad_s"] <= results["controller"]["bandwidth_rad_s"]
    # and with every natural frequency 10 % off
    assert [check["frequency_error"] for check in robust["frequency_error_checks"]] == [-0.1, 0.1]
    for check in robust["frequency_error_checks"]:
        assert check["met"] is True and check["phase_margin_deg"] >= 30.0
        assert check["max_antisymmetric_modal_gain_db"] < -6.0


def test_the_robust_closed_loop_is_stable(case, rebuilt):
    """Sources: analyze_loop's eigenvalue test and numpy eigenvalues of python-control's feedback."""
    _, _, results, _ = case
    controller, pair, analysis = rebuilt
    assert analysis.closed_loop_stable is True
    assert analysis.phase_margin_deg == pytest.approx(results["robust_design"]["phase_margin_deg"], rel=1e-9)
    closed = control.feedback(control.ss(controller) * pair, 1)
    eigenvalues = np.linalg.eigvals(np.asarray(closed.A, float))
    # only the rigid translation, which torque -> attitude neither drives nor sees, stays at s = 0
    marginal = eigenvalues[eigenvalues.real >= 0]
    assert marginal.size <= 2 and np.all(np.abs(marginal) < 1e-6)
    assert np.all(eigenvalues[np.abs(eigenvalues) >= 1e-6].real < 0)


def test_python_control_agrees_at_the_robust_crossovers(case, rebuilt):
    """Source: python-control's state-space evaluation of K P at the reported crossover frequencies."""
    _, _, results, _ = case
    controller, pair, _ = rebuilt
    robust = results["robust_design"]
    gain = robust["gain_crossovers"]
    values = loop_of(controller, pair, [c["omega_rad_s"] for c in gain])
    np.testing.assert_allclose(np.abs(values), 1.0, rtol=1e-7)
    np.testing.assert_allclose(np.exp(1j * np.angle(values)), np.exp(1j * np.radians([c["phase_deg"] for c in gain])),
                               atol=1e-7)
    np.testing.assert_allclose([180 - abs(np.degrees(np.angle(v))) for v in values], [c["margin"] for c in gain],
                               atol=1e-5)
    phase = robust["phase_crossovers"]
    assert phase, "the roll-off and notches bring L through -180 deg below |L| = 1"
    values = loop_of(controller, pair, [c["omega_rad_s"] for c in phase])
    assert np.all(values.real < 0)
    np.testing.assert_allclose(values.imag / np.abs(values), 0.0, atol=1e-6)
    np.testing.assert_allclose(np.abs(values), [c["gain"] for c in phase], rtol=1e-6)
    np.testing.assert_allclose(-20 * np.log10(np.abs(values)), [c["margin"] for c in phase], atol=1e-5)
    assert robust["gain_margin_db"] == pytest.approx(min((c["margin"] for c in phase), key=abs))
    assert math.isfinite(robust["delay_margin_s"])


def test_a_fast_pd_has_its_rigid_crossover_analysed_and_an_unmet_design_says_so(tmp_path):
    """--bandwidth near the top of its range: the rigid-body crossover (1.3-1.6 x the bandwidth) lies
    above the plotted band, and must still be found (it once read 'no crossover, infinite margins')."""
    out = tmp_path / "fast"
    result = run("--bandwidth", "14", "--out", out)
    assert result.returncode == 0, result.stderr
    data = json.loads((out / "results.json").read_text())
    assert data["gain_crossovers"] and data["gain_crossovers"][-1]["omega_rad_s"] > 14
    assert data["phase_margin_deg"] is not None
    if not data["robust_design"]["met_targets"]:
        assert "targets NOT met" in result.stdout and "robust:" not in result.stdout
