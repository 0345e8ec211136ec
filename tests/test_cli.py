"""The command line ``python -m statespace``: output formats and one-line errors."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from statespace import Satellite

REPO = Path(__file__).resolve().parents[1]


def run(*args, cwd=REPO):
    return subprocess.run([sys.executable, "-m", "statespace", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=120)


def test_modes_json_carries_the_documented_fields():
    result = run("modes", "--preset", "ats-d", "--count", "4", "--json")
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    sat = Satellite.ats_d()
    assert doc["total_mass"] == pytest.approx(sat.total_mass)
    assert doc["total_inertia"] == pytest.approx(sat.total_inertia)
    assert [m["n"] for m in doc["modes"]] == [1, 2, 3, 4]
    assert [m["family"] for m in doc["modes"]] == ["symmetric", "antisymmetric"] * 2
    for m in doc["modes"]:
        assert set(m) >= {"n", "family", "lambda_L0", "omega_rad_s", "period_s", "hub_translation",
                          "hub_rotation", "tip_deflection", "root_bending_moment"}
    # Frisch Table 2, mode 1, to 1%
    assert doc["modes"][0]["lambda_L0"] == pytest.approx(0.88243, rel=0.01)


def test_modes_table_from_a_toml_file(tmp_path):
    path = tmp_path / "sat.toml"
    path.write_text('name = "test boom"\nunits = "SI"\n[body]\nmass = 50\ninertia = 5\nradius = 0.5\n'
                    '[booms]\nlength = 10\nmass_per_length = 0.1\nbending_stiffness = 20\ntip_mass = 0\n')
    result = run("modes", "--satellite", str(path), "--count", "3")
    assert result.returncode == 0, result.stderr
    assert "test boom (SI units)" in result.stdout
    assert len([line for line in result.stdout.splitlines() if "symmetric" in line]) == 3


@pytest.mark.parametrize("args, message", [
    (["modes", "--count", "0"], "count"),
    (["modes", "--satellite", "/nonexistent/sat.toml"], "not found"),
])
def test_bad_input_is_one_line_without_traceback(args, message):
    result = run(*args)
    assert result.returncode != 0
    assert "Traceback" not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0]


def test_bad_toml_value(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('units = "US"\n[body]\nmass = 1\ninertia = 1\nradius = 1\n'
                    '[booms]\nlength = -5\nmass_per_length = 1\nbending_stiffness = 1\ntip_mass = 0\n')
    result = run("modes", "--satellite", str(path))
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "booms.length" in result.stderr and "-5.0" in result.stderr


def test_plot_writes_a_png(tmp_path):
    out = tmp_path / "modes.png"
    result = run("plot", "--count", "4", "--out", str(out))
    assert result.returncode == 0, result.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_failed_plot_leaves_the_previous_figure(tmp_path, monkeypatch, capsys):
    """``plot`` writes beside --out and renames: a plot that fails half-way changes nothing."""
    from statespace import __main__ as cli
    from statespace import plotting

    def fail_half_way(modes, path):
        Path(path).write_bytes(b"half a figure")
        raise ValueError("the plot failed")

    out = tmp_path / "modes.png"
    out.write_bytes(b"the previous figure")
    monkeypatch.setattr(plotting, "plot_mode_shapes", fail_half_way)
    assert cli.main(["plot", "--count", "2", "--out", str(out)]) == 2
    assert capsys.readouterr().err == "error: the plot failed\n"
    assert out.read_bytes() == b"the previous figure"
    assert list(tmp_path.iterdir()) == [out]
