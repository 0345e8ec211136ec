"""The ATS-D microthruster scenario (scenarios/ats_d_thruster.py), end to end.

Independent sources:

* Frisch (1968) Table 2 as printed (statespace/paper.py), to 1%: the exact
  roots differ from it by up to about 1% (shared/docs/model.md);
* the paper's stated findings on ATS-D (section 6, observations 1-3 and the
  conclusion after Figure 29): peak curvature at the boom root in every mode
  but the first antisymmetric (n = 2), whose peak is about 45 ft from the
  root and about 1.5 times the root value; the buckling moment (about
  1 ft lb) is not exceeded even at resonance;
* the hand formula for a mode driven at resonance, root moment
  ~ |EI y_n''(0)| |P_n| |2 c_1| / (2 zeta w_n^2), with c_1 of the triangular
  wave by quadrature (the paper's Eq. 6.12 approximation: the resonant
  harmonic dominates);
* the command-line contract of the issue (keys of results.json, one-line
  errors, --help).

One default run is shared by the whole module.
"""

import json
import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad

from fe_reference import modal_rows
from statespace import Satellite, natural_modes
from statespace.paper import TABLE_2     # Frisch (1968) Table 2, as printed

ROOT = Path(__file__).parents[1]
SCRIPT = ROOT / "scenarios" / "ats_d_thruster.py"
GRID_STEP_FT = 123.5 / 400               # the default station grid of the peak search


def run_scenario(*args, timeout=300):
    started = time.perf_counter()
    result = subprocess.run([sys.executable, str(SCRIPT), *map(str, args)], cwd=ROOT,
                            capture_output=True, text=True, timeout=timeout)
    return result, time.perf_counter() - started


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("ats_d_default")
    result, _ = run_scenario("--out", out)
    assert result.returncode == 0, result.stderr
    return {"out": out, "stdout": result.stdout, "stderr": result.stderr,
            "results": json.loads((out / "results.json").read_text())}


# ---------------------------------------------------------------------------
# the default run
# ---------------------------------------------------------------------------

def test_results_have_the_required_keys(default_run):
    """Source: the issue's list of results.json keys."""
    results = default_run["results"]
    for key in ("modes", "resonance", "zeta", "buckling_moment_ft_lb", "verdict"):
        assert key in results
    assert len(results["modes"]) == 10
    assert len(results["resonance"]) == 10
    for row in results["modes"]:
        for key in ("n", "family", "lambda_L0", "lambda_L0_paper", "omega_rad_s", "period_s"):
            assert key in row
    for row in results["resonance"]:
        for key in ("n", "period_s", "root_moment_mode_ft_lb", "peak_moment_mode_ft_lb",
                    "peak_location_from_root_ft", "root_moment_total_ft_lb"):
            assert key in row
    assert results["zeta"] == 1e-3
    assert results["buckling_moment_ft_lb"] == 1.0


def test_modes_against_table_2(default_run):
    """Source: Frisch (1968) Table 2 as printed, to 1% (model.md: the exact roots
    differ from it by up to about 1%)."""
    rows = default_run["results"]["modes"]
    for row, (n, family, lam, omega, period) in zip(rows, TABLE_2):
        assert (row["n"], row["family"]) == (n, family)
        assert row["lambda_L0_paper"] == lam
        assert row["lambda_L0"] == pytest.approx(lam, rel=0.01)
        # omega ~ lambda^2, so 1% in lambda is 2% in omega and period
        assert row["omega_rad_s"] == pytest.approx(omega, rel=0.02)
        assert row["period_s"] == pytest.approx(period, rel=0.02)
        assert row["period_s"] == pytest.approx(2 * math.pi / row["omega_rad_s"], rel=1e-12)
    for row, resonance in zip(rows, default_run["results"]["resonance"]):
        assert resonance["n"] == row["n"]
        assert resonance["period_s"] == pytest.approx(row["period_s"], rel=1e-12)


def test_peak_moment_location_paper_findings(default_run):
    """Source: Frisch (1968) section 6, observation 3: the peak curvature is at the
    boom root in every mode but the first antisymmetric (n = 2), whose peak is
    about 45 ft from the root and about 1.5 times the root curvature."""
    for row in default_run["results"]["resonance"]:
        root, peak, z = (row["root_moment_mode_ft_lb"], row["peak_moment_mode_ft_lb"],
                         row["peak_location_from_root_ft"])
        assert root > 0 and peak >= root * (1 - 1e-12)
        if row["n"] == 2:
            assert 35 <= z <= 55
            assert 1.3 <= peak / root <= 1.7
        else:
            assert 0 <= z <= GRID_STEP_FT
            assert peak == pytest.approx(root, rel=1e-6)


def finite_element_mode_1_resonance_ft_lb(zeta=1e-3, peak_lb=1e-6, rise_fraction=1 / 3):
    """The peak root moment of mode 1 at its own resonance, by hand on the finite-element mode.

    Sources: the finite-element model (no code shared with the exact modes
    or the forced response; `tests/fe_reference.py` reads its root moment
    from element end forces and the thruster's generalized force off the
    root node), and the triangular wave's first Fourier coefficient in
    closed form: for a rise over a fraction a of the period,
    |c_1| = F 2 sin(pi a) / (4 pi^2 a (1 - a)) (from the jumps of f'').
    At resonance |H(w_1)| = 1 / (2 zeta w_1^2) and f(t) holds 2 |c_1|
    cos(w_1 t + phi), so the root moment swings by
    |M_1 P_1| 2 |c_1| / (2 zeta w_1^2).  Off-resonance harmonics and the mean
    force add O(zeta) (about 0.3 %).
    """
    fe = modal_rows(Satellite.ats_d(), 200, 2)
    c1 = peak_lb * 2 * math.sin(math.pi * rise_fraction) / (4 * math.pi**2 * rise_fraction * (1 - rise_fraction))
    w = fe.omega_rad_s[0]
    return abs(fe.rows["root_moment_1"][0] * fe.columns["thruster"][0]) * 2 * c1 / (2 * zeta * w**2)


def test_verdict_safe_with_one_ft_lb(default_run):
    """Source: Frisch (1968), conclusion after Figure 29: even at resonance the
    critical buckling moment, about 1 ft lb, is not exceeded.  The worst
    resonance is mode 1's, whose size the finite-element hand computation
    gives independently (6.2e-4 ft lb)."""
    results = default_run["results"]
    assert results["verdict"] == "safe"
    worst = max(r["peak_moment_total_ft_lb"] for r in results["resonance"])
    hand = finite_element_mode_1_resonance_ft_lb()
    assert hand < 1.0
    assert worst == pytest.approx(hand, rel=1e-2)
    assert "SAFE" in default_run["stdout"]


def test_resonant_root_moment_hand_formula(default_run):
    """Source: hand formula at resonance (the paper's Eq. 6.12 approximation):
    mode n alone, driven at w_n by the triangular wave, has amplitude
    ~ |P_n| |2 c_1| / (2 zeta w_n^2), c_1 by quadrature, P_n = F w_n(R) (the
    thruster on the body at the boom root), root moment EI y_n''(0) times it.
    The other harmonics are off resonance and change this by O(zeta)."""
    results = default_run["results"]
    zeta, peak = results["zeta"], 1e-6
    modes = natural_modes(Satellite.ats_d(), 10)
    root_shape = modes.root_bending_moment
    p = modes.boom_displacement([0.0])[:, 0]
    for i, row in enumerate(results["resonance"]):
        t2 = float(modes.period_s[i])
        t1 = t2 / 3
        omega = 2 * math.pi / t2
        f = lambda t: peak * t / t1 if t < t1 else peak * (t2 - t) / (t2 - t1)   # noqa: E731
        c1 = (quad(lambda t: f(t) * math.cos(omega * t), 0, t1)[0]
              + quad(lambda t: f(t) * math.cos(omega * t), t1, t2)[0]
              - 1j * (quad(lambda t: f(t) * math.sin(omega * t), 0, t1)[0]
                      + quad(lambda t: f(t) * math.sin(omega * t), t1, t2)[0])) / t2
        w = float(modes.omega_rad_s[i])
        expected = abs(root_shape[i] * p[i]) * 2 * abs(c1) / (2 * zeta * w**2)
        assert row["root_moment_mode_ft_lb"] == pytest.approx(expected, rel=1e-2)


def test_figures_exist_as_png(default_run):
    figures = default_run["results"]["figures"]
    assert "figure_29_resonant_root_moments.png" in figures
    assert len(figures) >= 11
    for name in figures:
        path = default_run["out"] / name
        assert path.is_file(), name
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name


# ---------------------------------------------------------------------------
# other runs
# ---------------------------------------------------------------------------

def test_low_buckling_moment_exceeds(tmp_path, default_run):
    """The worst resonance is about 6e-4 ft lb (mode 1, zeta = 1e-3, by the
    finite-element hand computation): a buckling moment of 1e-4 ft lb is exceeded."""
    worst = max(r["peak_moment_total_ft_lb"] for r in default_run["results"]["resonance"])
    assert finite_element_mode_1_resonance_ft_lb() > 1e-4
    assert worst == pytest.approx(finite_element_mode_1_resonance_ft_lb(), rel=1e-2)
    # mode 1 is the worst resonance, so a shorter survey (3 resonances, 10
    # model modes, no extra damping sweep) reaches the same verdict faster;
    # the folder holds a figure of an earlier 10-mode run, which must go
    (tmp_path / "mode_07_shape_curvature.png").write_bytes(b"stale figure of an earlier run")
    result, _ = run_scenario("--out", tmp_path, "--buckling-moment", "1e-4", "--modes", "3",
                             "--model-modes", "10", "--sweep-zeta", "1e-3")
    assert result.returncode == 0, result.stderr
    results = json.loads((tmp_path / "results.json").read_text())
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(results["figures"] + ["results.json"])
    assert results["verdict"] == "exceeds"
    assert results["buckling_moment_ft_lb"] == 1e-4
    assert max(r["peak_moment_total_ft_lb"] for r in results["resonance"]) == pytest.approx(worst, rel=1e-2)


@pytest.mark.parametrize("option", [["--zeta", "-0.1"],
                                    *(pytest.param(o, marks=pytest.mark.slow)
                                      for o in (["--zeta", "1.0"], ["--zeta", "abc"], ["--satellite", "/nonexistent.toml"]))])
def test_bad_options_fail_in_one_line(tmp_path, option):
    result, _ = run_scenario("--out", tmp_path, *option)
    assert result.returncode != 0
    assert "Traceback" not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].strip()


def test_help_lists_the_options():
    result, _ = run_scenario("--help")
    assert result.returncode == 0
    for option in ("--out", "--zeta", "--modes", "--buckling-moment", "--satellite", "--show"):
        assert option in result.stdout


SI_SATELLITE = """\
name = "test satellite"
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


@pytest.mark.slow
def test_other_satellite_from_toml(tmp_path):
    """A non-ATS-D satellite: no paper values, the asked number of resonances."""
    toml = tmp_path / "satellite.toml"
    toml.write_text(SI_SATELLITE)
    out = tmp_path / "out"
    result, _ = run_scenario("--out", out, "--satellite", toml, "--modes", "4", "--model-modes", "10")
    assert result.returncode == 0, result.stderr
    results = json.loads((out / "results.json").read_text())
    assert len(results["resonance"]) == 4
    assert len(results["modes"]) == 4
    assert all(row["lambda_L0_paper"] is None for row in results["modes"])
    assert [r["n"] for r in results["resonance"]] == [1, 2, 3, 4]
    assert results["verdict"] in ("safe", "exceeds")
    # the periods are reported in s whatever the units: same as the SI model's own
    modes = natural_modes(Satellite.from_toml(toml), 4)
    np.testing.assert_allclose([r["period_s"] for r in results["resonance"]], modes.period_s, rtol=1e-9)
