"""Design charts (Frisch Figures 3-7) against the limiting cases of Figure 8.

On a chart of WT/WB against lambda*L0, WT/WB = 0 is a free tip and
WT/WB -> inf a hinged tip, so each curve must cross zero at the free-tip
roots and diverge at the hinged-tip roots of its root condition (Blevins,
Table 8-1, as in tests/test_limiting_cases.py).
"""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from statespace import Satellite, natural_modes
from statespace.design_charts import body_to_boom_pair_inertia_at_root, tip_to_boom_mass_at_root

REPO = Path(__file__).resolve().parents[1]


def zero_of(function, a, b):
    return brentq(function, a, b, xtol=1e-14)


def test_guided_root_chart_crosses_zero_at_guided_free_roots():
    # guided/free: tan b + tanh b = 0 -> 2.365, 5.498 (Figure 8)
    chart = lambda b: float(tip_to_boom_mass_at_root([b], "symmetric", 0.0)[0])
    for a, b, expected in ((2.0, 2.6, 2.365020372), (5.2, 5.8, 5.497803919)):
        assert zero_of(chart, a, b) == pytest.approx(expected, rel=1e-9)
    # guided/hinged: cos b = 0 -> the chart diverges at pi/2
    assert abs(chart(math.pi / 2 * (1 + 1e-9))) > 1e6


def test_clamped_root_chart_crosses_zero_at_clamped_free_roots():
    chart = lambda b: float(tip_to_boom_mass_at_root([b], "symmetric", math.inf)[0])
    assert zero_of(chart, 1.7, 2.0) == pytest.approx(1.875104069, rel=1e-9)
    assert zero_of(chart, 4.5, 4.9) == pytest.approx(4.694091133, rel=1e-9)
    assert abs(chart(3.926602312 * (1 + 1e-10))) > 1e6    # clamped/hinged


def test_hinged_root_inertia_chart():
    # Figure 5 (free tip), R* = 0: Is/IB = 0 at the hinged/free roots tan b = tanh b
    chart = lambda b: float(body_to_boom_pair_inertia_at_root([b], 0.0, 0.0)[0])
    assert zero_of(chart, 3.7, 4.1) == pytest.approx(3.926602312, rel=1e-9)
    # and it diverges at the clamped/free roots (Is/IB -> inf clamps the root)
    assert abs(chart(1.875104069 * (1 + 1e-10))) > 1e6


def test_charts_pass_through_the_exact_roots_of_ats_d():
    sat = Satellite.ats_d()
    r = sat.ratios
    modes = natural_modes(sat, 6)
    sym = modes.lambda_L0[modes.family == "symmetric"]
    anti = modes.lambda_L0[modes.family == "antisymmetric"]
    np.testing.assert_allclose(tip_to_boom_mass_at_root(sym, "symmetric", r.body_to_boom_mass),
                               r.tip_to_boom_mass, rtol=1e-7)
    np.testing.assert_allclose(
        tip_to_boom_mass_at_root(anti, "antisymmetric", body_to_boom_pair_inertia=r.body_to_boom_pair_inertia,
                                 radius_ratio=r.radius_ratio), r.tip_to_boom_mass, rtol=1e-7)
    np.testing.assert_allclose(body_to_boom_pair_inertia_at_root(anti, r.tip_to_boom_mass, r.radius_ratio),
                               r.body_to_boom_pair_inertia, rtol=1e-7)


def test_design_charts_script(tmp_path):
    """A run replaces what it owns: a stale chart of an earlier run goes, the user's own file stays."""
    (tmp_path / "figure_6_antisymmetric_R0.05.png").write_bytes(b"stale chart of an earlier run")
    (tmp_path / "notes.txt").write_text("the user's")
    result = subprocess.run([sys.executable, "scenarios/design_charts.py", "--out", str(tmp_path)],
                            cwd=REPO, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    pngs = sorted(tmp_path.glob("figure_*.png"))
    assert len(pngs) == 5 and all(p.read_bytes()[:4] == b"\x89PNG" for p in pngs)
    assert sorted(json.loads((tmp_path / "results.json").read_text())["figures"]) == [p.name for p in pngs]
    assert (tmp_path / "notes.txt").read_text() == "the user's"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([p.name for p in pngs] + ["notes.txt", "results.json"])
