"""``python -m statespace plant`` and ``bode``: the exported plant and Bode table against the library.

In process through `statespace.__main__.main` (the function the command runs); two subprocess runs check
the real command line.
"""

import csv
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.io import loadmat, whosmat

from statespace import Satellite, plant
from statespace.__main__ import main
from statespace.frequency_response import anti_resonances, evaluate, frequency_grid
from statespace.general_plant import general_signals
from statespace.plant import modal_parameters
from statespace.signals import INPUTS, OUTPUTS, signal_unit, unit_of_kind

REPO = Path(__file__).resolve().parents[1]
SAIL = REPO / "examples" / "sail_cross.toml"

#: (satellite argv, the satellite, modes) of the paper schema and of a [[boom]] example
CASES = {
    "paper": (["--preset", "ats-d"], Satellite.ats_d, 6),
    "general": (["--satellite", str(SAIL)], lambda: Satellite.from_toml(SAIL), 4),
}


def run_main(argv, capsys):
    """(exit status, stdout, stderr) of main(argv); argparse's errors exit through SystemExit."""
    try:
        status = main(argv)
    except SystemExit as error:
        status = error.code
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def expected_units(sat, system):
    if isinstance(sat, Satellite):
        return ([signal_unit(n, sat.units) for n in system.input_labels],
                [signal_unit(n, sat.units) for n in system.output_labels])
    inputs, outputs = general_signals(sat)
    return ([unit_of_kind(inputs[n][0], sat.units) for n in system.input_labels],
            [unit_of_kind(outputs[n][0], sat.units) for n in system.output_labels])


def expected_state_units(sat, system):
    u = sat.unit_system
    return [f"sqrt({u.mass}) {u.length}/s" if n.startswith("dq_") else f"sqrt({u.mass}) {u.length}"
            for n in system.state_labels]


@pytest.fixture(params=sorted(CASES))
def case(request):
    argv, make, modes = CASES[request.param]
    sat = make()
    return argv, sat, modes, plant(sat, modes=modes, zeta=2e-3)


def test_npz_round_trip_is_the_library_plant(case, tmp_path, capsys):
    argv, sat, modes, g = case
    out = tmp_path / "plant.npz"
    status, stdout, err = run_main(["plant", *argv, "--modes", str(modes), "--zeta", "2e-3", "--out", str(out)],
                                   capsys)
    assert status == 0, err
    assert str(out) in stdout
    with np.load(out) as f:                                  # no pickles: plain numeric and unicode arrays
        for key in "ABCD":
            np.testing.assert_array_equal(f[key], np.asarray(getattr(g, key)))
            assert f[key].dtype == np.float64
        assert list(f["input_names"]) == list(g.input_labels)
        assert list(f["output_names"]) == list(g.output_labels)
        assert list(f["state_names"]) == list(g.state_labels)
        inputs, outputs = expected_units(sat, g)
        assert list(f["input_units"]) == inputs and list(f["output_units"]) == outputs
        assert list(f["state_units"]) == expected_state_units(sat, g)
        assert len(f["input_descriptions"]) == g.ninputs and all(f["output_descriptions"])
        assert str(f["satellite"]) == sat.name and str(f["unit_system"]) == sat.units
        assert int(f["modes"]) == modes and float(f["zeta"]) == 2e-3 and not bool(f["static_correction"])
        assert f"{sat.units} units" in str(f["description"])
    assert list(tmp_path.iterdir()) == [out]                 # no temporary left beside it


def test_npz_carries_the_static_correction(tmp_path, capsys):
    out = tmp_path / "plant.npz"
    assert run_main(["plant", "--modes", "3", "--static-correction", "--out", str(out)], capsys)[0] == 0
    g = plant(Satellite.ats_d(), modes=3, zeta=1e-3, static_correction=True)
    with np.load(out) as f:
        np.testing.assert_array_equal(f["D"], np.asarray(g.D))
        assert np.any(f["D"] != 0) and bool(f["static_correction"])


def test_mat_round_trip_is_the_library_plant(case, tmp_path, capsys):
    argv, sat, modes, g = case
    out = tmp_path / "plant.mat"
    status, _, err = run_main(["plant", *argv, "--modes", str(modes), "--zeta", "2e-3", "--out", str(out)], capsys)
    assert status == 0, err
    classes = {name: (shape, kind) for name, shape, kind in whosmat(out)}
    # what MATLAB's load makes of them: double matrices and column cell arrays of char
    assert classes["A"] == ((g.nstates, g.nstates), "double")
    for name, count in (("InputName", g.ninputs), ("OutputName", g.noutputs), ("StateName", g.nstates),
                        ("InputUnit", g.ninputs), ("OutputUnit", g.noutputs)):
        assert classes[name] == ((count, 1), "cell"), name
    assert classes["Description"][1] == "char"
    m = loadmat(out)
    for key in "ABCD":
        np.testing.assert_array_equal(m[key], np.asarray(getattr(g, key)))

    def cellstr(name):
        return [str(cell[0]) for cell in m[name][:, 0]]
    assert cellstr("InputName") == list(g.input_labels)
    assert cellstr("OutputName") == list(g.output_labels)
    assert cellstr("StateName") == list(g.state_labels)
    inputs, outputs = expected_units(sat, g)
    assert cellstr("InputUnit") == inputs and cellstr("OutputUnit") == outputs
    assert cellstr("StateUnit") == expected_state_units(sat, g)
    assert str(m["UnitSystem"][0]) == sat.units and str(m["Satellite"][0]) == sat.name
    assert float(m["Modes"][0, 0]) == modes and float(m["Zeta"][0, 0]) == 2e-3
    description = str(m["Description"][0])
    assert f"{sat.units} units" in description and "ss(A, B, C, D" in description


def test_csv_files_read_back_with_numpy_equal_the_matrices(case, tmp_path, capsys):
    argv, sat, modes, g = case
    out = tmp_path / "plant.csv"
    status, _, err = run_main(["plant", *argv, "--modes", str(modes), "--zeta", "2e-3", "--out", str(out)], capsys)
    assert status == 0, err
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "plant_A.csv", "plant_B.csv", "plant_C.csv", "plant_D.csv", "plant_signals.csv"]
    names = {"state": list(g.state_labels), "input": list(g.input_labels), "output": list(g.output_labels)}
    axes = {"A": ("state", "state"), "B": ("state", "input"), "C": ("output", "state"), "D": ("output", "input")}
    for key, (rows, columns) in axes.items():
        path = tmp_path / f"plant_{key}.csv"
        matrix = np.loadtxt(path, delimiter=",", skiprows=1, usecols=range(1, len(names[columns]) + 1), ndmin=2)
        np.testing.assert_array_equal(matrix, np.asarray(getattr(g, key)))
        with open(path, newline="") as file:
            table = list(csv.reader(file))
        assert table[0][1:] == names[columns]
        assert [row[0] for row in table[1:]] == names[rows]
    with open(tmp_path / "plant_signals.csv", newline="") as file:
        signals = list(csv.DictReader(file))
    assert [s["name"] for s in signals] == names["input"] + names["output"] + names["state"]
    assert [s["kind"] for s in signals] == (["input"] * g.ninputs + ["output"] * g.noutputs
                                            + ["state"] * g.nstates)
    inputs, outputs = expected_units(sat, g)
    assert [s["unit"] for s in signals] == inputs + outputs + expected_state_units(sat, g)
    assert all(s["description"] for s in signals)


def read_bode(path):
    with open(path, newline="") as file:
        header = next(csv.reader(file))
    return header, np.loadtxt(path, delimiter=",", skiprows=1)


@pytest.mark.parametrize("argv, sat, output, input, band", [
    (["--preset", "ats-d"], Satellite.ats_d, "attitude", "torque", None),
    (["--preset", "ats-d"], Satellite.ats_d, "root_moment_1", "thruster", (0.01, 2.0)),
    (["--satellite", str(SAIL)], lambda: Satellite.from_toml(SAIL), "attitude_z", "torque_z", None),
], ids=["paper", "paper band", "general"])
def test_bode_table_is_the_exact_response_on_the_modal_grid(tmp_path, capsys, argv, sat, output, input, band):
    sat = sat()
    extra = ["--band", f"{band[0]!r},{band[1]!r}"] if band else []
    status, stdout, err = run_main(["bode", *argv, "--modes", "8", "--zeta", "0.01", "--input", input,
                                    "--output", output, "--db", "--hz", *extra, "--out", str(tmp_path / "b")],
                                   capsys)
    assert status == 0, err
    stem = tmp_path / "b" / f"bode_{output}_{input}"
    assert Path(f"{stem}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    header, table = read_bode(f"{stem}.csv")
    omega, hz, magnitude, db, phase = table.T
    g = plant(sat, modes=8, zeta=0.01)
    pair = g[g.output_labels.index(output), g.input_labels.index(input)]
    np.testing.assert_array_equal(omega, frequency_grid(pair, band))
    values = evaluate(pair, omega)[0, 0]
    np.testing.assert_array_equal(magnitude, np.abs(values))
    # the derived columns by hand
    np.testing.assert_allclose(hz, omega / (2 * np.pi), rtol=1e-15)
    np.testing.assert_allclose(db, 20 * np.log10(magnitude), rtol=1e-14)
    np.testing.assert_allclose(phase, np.degrees(np.unwrap(np.angle(values))), rtol=1e-14, atol=1e-12)
    # every mode of the pair, its half-power points and its anti-resonances in the band are grid points
    w_n, zeta = modal_parameters(g)
    b = np.asarray(g.B)[1::2, g.input_labels.index(input)]
    c = np.asarray(g.C)[g.output_labels.index(output)]
    residue = np.abs(b * (c[0::2] + c[1::2]))
    low, high = band or (omega[0], omega[-1])
    keep = (w_n > 0) & (residue > 1e-12 * residue.max()) & (w_n >= low) & (w_n <= high)
    coupled = w_n[keep]
    assert coupled.size >= 1
    assert np.isin(coupled, omega).all()
    half_power = np.concatenate([coupled * (1 - zeta[keep]), coupled * (1 + zeta[keep])])
    assert np.isin(half_power[(half_power >= low) & (half_power <= high)], omega).all()
    assert np.isin(anti_resonances(g, output, input, (low, high)), omega).all()
    if band:
        assert omega[0] == band[0] and omega[-1] == band[1]
    # the header names the units: output unit per input unit
    units = expected_units(sat, g)
    out_unit, in_unit = units[1][g.output_labels.index(output)], units[0][g.input_labels.index(input)]
    assert header[0] == "omega [rad/s]" and header[1] == "frequency [Hz]" and header[3] == "magnitude [dB]"
    assert out_unit in header[2] and in_unit in header[2] and header[4] == "phase [deg]"


def test_plot_bode_db_and_hz_axes_and_default_unchanged():
    """The figure's curves: 20 log10 |G| against w / 2 pi with db and hz; |G| against w by default."""
    from statespace.bode import plot_bode
    g = plant(Satellite.ats_d(), modes=4)
    pair = g[g.output_labels.index("attitude"), g.input_labels.index("torque")]
    omega = frequency_grid(pair)
    magnitude = np.abs(evaluate(pair, omega)[0, 0])
    import matplotlib.pyplot as plt
    fig = plot_bode(g, "attitude", "torque", db=True, hz=True, unit="rad/(ft lb)")
    ax_mag, ax_phase = fig.axes
    np.testing.assert_allclose(ax_mag.lines[0].get_xdata(), omega / (2 * np.pi), rtol=1e-15)
    np.testing.assert_allclose(ax_mag.lines[0].get_ydata(), 20 * np.log10(magnitude), rtol=1e-14)
    assert ax_mag.get_yscale() == "linear" and "dB" in ax_mag.get_ylabel()
    assert ax_phase.get_xlabel() == "frequency (Hz)"
    plt.close(fig)
    fig = plot_bode(g, "attitude", "torque")
    ax_mag, ax_phase = fig.axes
    np.testing.assert_array_equal(ax_mag.lines[0].get_xdata(), omega)
    np.testing.assert_array_equal(ax_mag.lines[0].get_ydata(), magnitude)
    assert ax_mag.get_yscale() == "log" and ax_mag.get_ylabel() == "|attitude / torque|"
    assert ax_phase.get_xlabel() == "frequency (rad/s)"
    plt.close(fig)


def test_plot_bode_numbers_the_flexible_modes_of_a_general_plant_from_1():
    """Six rigid-body blocks, not the planar two: mode labels are the flexible modes' numbers."""
    from statespace.bode import plot_bode
    import matplotlib.pyplot as plt
    g = plant(Satellite.from_toml(REPO / "examples" / "science_satellite.toml"), modes=6)
    fig = plot_bode(g, "attitude_x", "torque_x")
    labels = {int(text.get_text()): text.xy[0] for text in fig.axes[0].texts}
    plt.close(fig)
    w_n, _ = modal_parameters(g)
    flexible = w_n[6:]
    assert 1 in labels and all(w == flexible[n - 1] for n, w in labels.items()), labels


@pytest.mark.parametrize("argv, words", [
    (["plant", "--out", "{tmp}/plant.txt"], ["--out", ".npz, .mat, .csv", "plant.txt"]),
    (["plant", "--out", "{tmp}"], ["--out", "folder"]),
    (["plant", "--out", "{tmp}/missing/plant.npz"], ["--out", "not an existing folder"]),
    (["plant", "--modes", "0", "--out", "{tmp}/plant.npz"], ["--modes", "[1, 2000]", "0"]),
    (["plant", "--zeta", "1.5", "--out", "{tmp}/plant.npz"], ["--zeta", "[0, 1)"]),
    (["plant", "--zeta", "nan", "--out", "{tmp}/plant.npz"], ["--zeta", "[0, 1)"]),
    (["plant", "--satellite", "{tmp}/missing.toml", "--out", "{tmp}/plant.npz"], ["--satellite", "not found"]),
    (["plant"], ["--out"]),
    (["bode", "--input", "torq", "--output", "attitude", "--out", "{tmp}/b"],
     ["--input", "'torq'", "torque, force, thruster"]),
    (["bode", "--satellite", str(SAIL), "--input", "torque", "--output", "attitude_x", "--out", "{tmp}/b"],
     ["--input", "'torque'", "torque_x, torque_y"]),
    (["bode", "--input", "torque", "--output", "tip", "--out", "{tmp}/b"],
     ["--output", "'tip'", "attitude, rate, translation"]),
    (["bode", "--modes", "0", "--input", "torque", "--output", "attitude", "--out", "{tmp}/b"], ["--modes"]),
    (["bode", "--satellite", "{tmp}/missing.toml", "--input", "torque", "--output", "attitude", "--out",
      "{tmp}/b"], ["--satellite", "not found"]),
    (["bode", "--zeta", "0", "--input", "torque", "--output", "attitude", "--out", "{tmp}/b"], ["--zeta", "> 0"]),
    (["bode", "--band", "10,1", "--input", "torque", "--output", "attitude", "--out", "{tmp}/b"],
     ["--band", "LOW < HIGH"]),
    (["bode", "--band", "1", "--input", "torque", "--output", "attitude", "--out", "{tmp}/b"], ["--band"]),
    (["bode", "--band", "1,inf", "--input", "torque", "--output", "attitude", "--out", "{tmp}/b"], ["--band"]),
    (["bode", "--input", "force", "--output", "attitude", "--out", "{tmp}/b"], ["does not respond"]),
    (["bode", "--input", "torque", "--out", "{tmp}/b"], ["--output"]),
], ids=["unknown suffix", "folder for plant", "missing folder", "modes 0", "zeta 1.5", "zeta nan",
        "missing satellite", "no out", "unknown input", "paper name on a general satellite", "unknown output",
        "bode modes 0", "bode missing satellite", "bode zeta 0", "band reversed", "band one number",
        "band infinite", "uncoupled pair", "no output"])
def test_a_bad_option_is_one_line_and_writes_nothing(tmp_path, capsys, argv, words):
    argv = [arg.replace("{tmp}", str(tmp_path)) for arg in argv]
    status, stdout, err = run_main(argv, capsys)
    assert status == 2
    assert stdout == "" and "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    for word in words:
        assert word in lines[0], lines[0]
    assert list(tmp_path.iterdir()) == []


def test_bode_out_an_existing_file_is_refused(tmp_path, capsys):
    file = tmp_path / "taken"
    file.write_text("mine")
    status, _, err = run_main(["bode", "--input", "torque", "--output", "attitude", "--out", str(file)], capsys)
    assert status == 2 and len(err.strip().splitlines()) == 1 and "--out" in err and "folder" in err
    assert file.read_text() == "mine"


def test_a_failed_write_leaves_the_previous_file(tmp_path, monkeypatch, capsys):
    """The plant is written beside --out and renamed: a write that fails changes nothing (exit 1)."""
    import scipy.io

    def fail(file, *args, **kwargs):
        file.write(b"half a file")
        raise OSError(28, "No space left on device")

    out = tmp_path / "plant.mat"
    out.write_bytes(b"the previous plant")
    monkeypatch.setattr(scipy.io, "savemat", fail)
    status, _, err = run_main(["plant", "--modes", "2", "--out", str(out)], capsys)
    assert status == 1
    assert err == f"error: --out {out}: cannot write: No space left on device\n"
    assert out.read_bytes() == b"the previous plant" and list(tmp_path.iterdir()) == [out]


def run(*args):
    return subprocess.run([sys.executable, "-m", "statespace", *args], cwd=REPO, capture_output=True, text=True,
                          timeout=120)


def test_the_command_line_writes_a_mat_file(tmp_path):
    out = tmp_path / "plant.mat"
    result = run("plant", "--satellite", str(REPO / "examples" / "ats_d.toml"), "--modes", "5", "--out", str(out))
    assert result.returncode == 0, result.stderr
    m = loadmat(out)
    g = plant(Satellite.from_toml(REPO / "examples" / "ats_d.toml"), modes=5, zeta=1e-3)
    np.testing.assert_array_equal(m["B"], np.asarray(g.B))
    assert [str(c[0]) for c in m["InputName"][:, 0]] == list(INPUTS)
    assert [str(c[0]) for c in m["OutputName"][:, 0]] == list(OUTPUTS)


def test_the_command_line_reports_an_unknown_suffix_in_one_line(tmp_path):
    result = run("plant", "--out", str(tmp_path / "plant.xlsx"))
    assert result.returncode == 2 and result.stdout == ""
    assert "Traceback" not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "--out" in lines[0] and ".npz, .mat, .csv" in lines[0]


def test_modes_takes_modes_as_well_as_count(capsys):
    from statespace.__main__ import main
    assert main(["modes", "--modes", "3", "--json"]) == 0
    by_modes = capsys.readouterr().out
    assert main(["modes", "--count", "3", "--json"]) == 0
    assert capsys.readouterr().out == by_modes
