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


def test_paper_json_and_table_carry_the_frequency_in_hz():
    doc = json.loads(run("modes", "--preset", "ats-d", "--count", "2", "--json").stdout)
    for m in doc["modes"]:
        assert m["frequency_hz"] == pytest.approx(m["omega_rad_s"] / (2 * 3.141592653589793), rel=1e-15)
        assert m["effective_mass"] >= 0 and m["effective_inertia"] >= 0
    table = run("modes", "--preset", "ats-d", "--count", "2").stdout
    assert "freq. Hz" in table


def test_general_satellite_json_carries_the_documented_fields():
    """A general file through the CLI; totals against the library's own reading of the same file."""
    from statespace.general_modes import general_natural_modes
    path = REPO / "examples" / "science_satellite.toml"
    result = run("modes", "--satellite", str(path), "--count", "6", "--json")
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    sat = Satellite.from_toml(path)
    assert doc["total_mass"] == pytest.approx(sat.total_mass, rel=1e-15)
    assert doc["centre_of_mass"] == pytest.approx(list(sat.centre_of_mass), rel=1e-15, abs=1e-300)
    assert len(doc["inertia_about_centre_of_mass"]) == 3
    assert len(doc["rigid_body_modes"]) == 6
    assert [m["n"] for m in doc["modes"]] == [1, 2, 3, 4, 5, 6]
    expected = general_natural_modes(sat, 6)
    for m, omega in zip(doc["modes"], expected.omega_rad_s):
        assert set(m) >= {"n", "omega_rad_s", "frequency_hz", "period_s", "effective_mass",
                          "effective_inertia"}
        assert m["omega_rad_s"] == pytest.approx(omega, rel=1e-15)
        assert len(m["effective_mass"]) == 3 and len(m["effective_inertia"]) == 3
    table = run("modes", "--satellite", str(path), "--count", "3").stdout
    assert "science satellite (SI units): a rigid body and" in table


def test_general_satellite_plot(tmp_path):
    out = tmp_path / "cross.png"
    result = run("plot", "--satellite", str(REPO / "examples" / "sail_cross.toml"), "--count", "2",
                 "--out", str(out))
    assert result.returncode == 0, result.stderr
    assert out.stat().st_size > 10_000


def test_a_general_file_given_to_a_paper_only_command_is_a_one_line_error():
    result = subprocess.run([sys.executable, "scenarios/ats_d_thruster.py", "--satellite",
                             "examples/science_satellite.toml", "--out", "/tmp/never"],
                            cwd=REPO, capture_output=True, text=True, timeout=120)
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    assert "GeneralSatellite" in result.stderr


GOOD_BOOM = ('[[boom]]\nname = "mast"\nroot = [0.5, 0.0, 0.0]\ndirection = [1.0, 0.0, 0.0]\n'
             'lateral = [0.0, 1.0, 0.0]\nlength = 5.0\nmass_per_length = 0.2\nbending_stiffness = [100.0, 80.0]\n')


@pytest.mark.parametrize("text, words", [
    ('units = "SI"\n[body]\nmass = 10.0\ninertia = [1.0, 1.0, 1.0]\n' + GOOD_BOOM
     + '[booms]\nlength = 1.0\n', ["boom", "booms"]),
    ('units = "SI"\n[body]\nmass = 10.0\ninertia = [1.0, 1.0, 1.0]\n' + GOOD_BOOM + 'colour = "red"\n',
     ["mast", "colour"]),
    ('units = "SI"\n[body]\nmass = 10.0\ninertia = [1.0, 1.0, 1.0]\n'
     + GOOD_BOOM.replace("direction = [1.0, 0.0, 0.0]", "direction = [0.0, 0.0, 0.0]"), ["mast", "direction"]),
    ('units = "SI"\n[body]\nmass = 10.0\ninertia = [1.0, 1.0, 1.0]\n'
     + GOOD_BOOM.replace("lateral = [0.0, 1.0, 0.0]", "lateral = [2.0, 0.0, 0.0]"), ["mast", "lateral"]),
    ('units = "SI"\n[body]\nmass = 10.0\ninertia = [[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]\n'
     + GOOD_BOOM, ["body.inertia", "symmetric"]),
    ('units = "SI"\n[body]\nmass = 10.0\ninertia = [1.0, 1.0, 5.0]\n' + GOOD_BOOM, ["body.inertia", "triangle"]),
    ('units = "SI"\n[body]\nmass = 10.0\ninertia = [1.0, 1.0, 1.0]\n'
     + GOOD_BOOM.replace("length = 5.0", "length = nan"), ["mast", "length"]),
    ('units = "SI"\n[body]\nmass = 10.0\ninertia = [1.0, 1.0, 1.0]\n'
     + GOOD_BOOM.replace("mass_per_length = 0.2", "mass_per_length = -0.2"), ["mast", "mass_per_length"]),
    ('units = "SI"\n[body]\nmass = 10.0\ninertia = [1.0, 1.0, 1.0]\n' + GOOD_BOOM + GOOD_BOOM, ["mast", "unique"]),
], ids=["both schemas", "unknown key", "zero direction", "lateral along the boom", "unsymmetric inertia",
        "triangle inequality", "NaN length", "negative mass", "duplicate names"])
def test_a_bad_general_file_is_one_line_naming_the_boom_and_key(tmp_path, capsys, text, words):
    """In process (the same `main` the command runs; its subprocess path is covered above)."""
    from statespace.__main__ import main
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(SystemExit) as exit_status:
        main(["modes", "--satellite", str(path), "--count", "2"])
    assert exit_status.value.code == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "Traceback" not in captured.err
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    for word in words:
        assert word in lines[0], lines[0]
