"""Every command-line entry point against hostile input: one clear line, a non-zero exit, nothing clobbered.

The entry points are the five scenarios and ``python -m statespace
modes/plot`` (``python -m fmu`` is tested with the FMUs).  Each case runs
the entry point in a subprocess and asserts

* exit status 2 for bad input, 1 where the system refuses (an unwritable
  folder), as `scenarios.common.scenario_main` promises;
* exactly one line on stderr, ``error: ...``, naming the option or the
  satellite file's key (or the file itself) that is wrong;
* no "Traceback" in stdout or stderr;
* nothing clobbered: the output folder of a previous good run (its
  results.json and a figure) is byte for byte as it was, a file given as
  --out is unchanged, and no folder, staging folder or partial figure is
  left behind;
* and the failure comes before any heavy work: each case takes about the
  start-up time of the interpreter and its imports, so a ceiling of
  `FAST_S` s catches a case that starts computing (a run of 10**5 modes
  would take hours).

The output folder mechanism itself
(`scenarios/common.py`, `OutputFolder`) is tested in-process at the end.
"""

import importlib.util
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from markers import first_of_each, slow_except

ROOT = Path(__file__).resolve().parents[1]
FAST_S = 30          # s: start-up takes 1-3 s (more on a busy machine); the heavy cases would run for hours
TIMEOUT_S = 120

ENTRY_POINTS = {
    **{name: [str(ROOT / "scenarios" / f"{name}.py")]
       for name in ("ats_d_thruster", "bode_analysis", "closed_loop", "closed_loop_fmu", "design_charts")},
    "modes": ["-m", "statespace", "modes"],
    "plot": ["-m", "statespace", "plot"],
}
SCENARIOS = ("ats_d_thruster", "bode_analysis", "closed_loop", "closed_loop_fmu", "design_charts")
#: a figure of each scenario's previous good run, left in the output folder beside its results.json
PREVIOUS_FIGURE = {
    "ats_d_thruster": "figure_29_resonant_root_moments.png",
    "bode_analysis": "loop_pd_attitude.png",
    "closed_loop": "closed_loop_slew.png",
    "closed_loop_fmu": "closed_loop_fmu.png",
    "design_charts": "figure_3_symmetric.png",
}

SATELLITE = """\
name = "hostile test satellite"
units = "US"

[body]
weight = 641.4
inertia = 76.9
radius = 2.0

[booms]
length = 123.5
mass_per_length = 0.8125e-3
bending_stiffness = 26.0
tip_weight = 16.0
"""


def satellite_with(old, new):
    text = SATELLITE.replace(old, new)
    assert text != SATELLITE
    return text


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """The hostile files, shared by the cases: {name: path} for the placeholders of CASES."""
    root = tmp_path_factory.mktemp("hostile_files")
    paths = {"missing": root / "no_such_satellite.toml", "folder": root / "a_folder.toml",
             "binary": root / "binary.toml", "length": root / "length_1e300.toml",
             "tip_weight": root / "tip_weight_negative.toml", "not_toml": root / "not_toml.toml",
             "unknown_key": root / "unknown_key.toml", "a_file": root / "a_file.txt",
             "length_1e100": root / "length_1e100.toml",
             "empty_folder": root / "empty_folder"}
    paths["folder"].mkdir()
    paths["empty_folder"].mkdir()
    paths["binary"].write_bytes(b"\xff\xfe\x00name = 1\n")
    paths["length"].write_text(satellite_with("length = 123.5", "length = 1e300"))
    paths["length_1e100"].write_text(satellite_with("length = 123.5", "length = 1e100"))
    paths["tip_weight"].write_text(satellite_with("tip_weight = 16.0", "tip_weight = -1"))
    paths["not_toml"].write_text("this is [not toml\n")
    paths["unknown_key"].write_text(satellite_with("radius = 2.0", "radius = 2.0\ncolour = 3"))
    paths["a_file"].write_text("a file that is not a folder\n")
    return {name: str(path) for name, path in paths.items()}


def case(entry, args, names, status=2, marks=()):
    """One hostile input: `entry` run with `args` must exit with `status`, its message naming `names`.

    `args` and `names` may hold placeholders ``{missing}``, ``{folder}`` ...
    (the `files` fixture).  Without --out in `args`, a scenario writes to a
    folder holding a previous good run, which must stay as it was.
    """
    names = (names,) if isinstance(names, str) else tuple(names)
    return pytest.param(entry, list(args), names, status, marks=marks, id=f"{entry} {' '.join(args)}")


def numeric(entry, option, values, names=None):
    return [case(entry, [option, value], names or option) for value in values]


CASES = [
    # -- numbers out of range, 0, negative, NaN, inf, 1e300, wrong types: each option at least once
    *numeric("ats_d_thruster", "--zeta", ["0", "nan"]),
    *numeric("ats_d_thruster", "--sweep-zeta", ["abc", "1e-3,inf", "1e-3,,1e-4"]),
    *numeric("ats_d_thruster", "--modes", ["100000", "2.5"]),
    *numeric("ats_d_thruster", "--model-modes", ["5"]),
    *numeric("bode_analysis", "--zeta", ["0", "1e300"]),
    *numeric("bode_analysis", "--bandwidth", ["inf", "1e-9"]),
    *numeric("closed_loop", "--modes", ["100000", "-1"]),
    *numeric("closed_loop", "--zeta", ["1"]),
    *numeric("closed_loop", "--bandwidth", ["1e300"]),
    *numeric("closed_loop", "--max-torque", ["nan"]),
    *numeric("closed_loop", "--slew", ["nan", "1e300"]),
    *numeric("closed_loop", "--hours", ["1e300", "1e-9"]),
    *numeric("closed_loop_fmu", "--hours", ["nan"]),
    *numeric("closed_loop_fmu", "--modes", ["100000", "abc"]),
    *numeric("closed_loop_fmu", "--bandwidth", ["0"]),
    *numeric("modes", "--count", ["0", "100000"]),
    *numeric("plot", "--count", ["1000"]),
    case("modes", ["--preset", "xyz"], "--preset"),
    case("closed_loop", ["--no-such-option"], "--no-such-option"),
    # -- a new --out: a failed run must not leave it (nor its new parents) behind
    case("ats_d_thruster", ["--buckling-moment", "0", "--out", "{new_out}"], "--buckling-moment"),
    case("bode_analysis", ["--bandwidth", "0", "--out", "{new_out}"], "--bandwidth"),
    case("closed_loop", ["--sensor-noise", "-1", "--out", "{new_out}"], "--sensor-noise"),
    case("closed_loop_fmu", ["--hours", "1e300", "--out", "{new_out}"], "--hours"),
    case("design_charts", ["--satellite", "{folder}", "--out", "{new_out}"], "{folder}"),
    # -- missing and hostile satellite files
    *[case(entry, ["--satellite", "{missing}"], "{missing}")
      for entry in ("design_charts", "plot")],
    case("modes", ["--satellite", "{folder}"], "{folder}"),
    *[case(entry, ["--satellite", "{binary}"], "{binary}") for entry in ("bode_analysis", "modes")],
    case("plot", ["--satellite", "{length}"], ("{length}", "boom_length")),
    *[case(entry, ["--satellite", "{tip_weight}"], ("{tip_weight}", "tip_weight"))
      for entry in ("ats_d_thruster", "modes")],
    case("closed_loop", ["--satellite", "{not_toml}"], "{not_toml}"),
    case("modes", ["--satellite", "{unknown_key}"], "body.colour"),
    case("closed_loop_fmu", ["--fmu-dir", "{missing}"], "--fmu-dir"),
    case("closed_loop_fmu", ["--fmu-dir", "{empty_folder}"], "--fmu-dir"),
    # -- unwritable outputs, and --out an existing file (which must stay as it was)
    *[case(entry, ["--out", "{a_file}"], "--out") for entry in SCENARIOS],
    case("bode_analysis", ["--out", "{a_file}/sub"], "--out"),
    *[case(entry, ["--out", "/proc/flexsat_out"], "--out", status=1) for entry in SCENARIOS],
    case("design_charts", ["--out", "/proc"], "--out", status=1),
    case("closed_loop", ["--out", ""], "--out"),
    case("plot", ["--out", "{empty_folder}"], "--out"),
    case("plot", ["--out", "{missing}/modes.png"], "--out"),
    case("plot", ["--out", "modes.unknown_format"], "--out"),
    case("plot", ["--out", "/proc/flexsat_modes.png"], "--out", status=1),
    # -- accepted by the scripts, refused by the library: the previous run stays
    case("ats_d_thruster", ["--satellite", "{length_1e100}", "--modes", "2", "--model-modes", "4"],
         "boom_length"),
]


def previous_run(folder, entry):
    """An output folder as a previous good run left it; returns {name: bytes} of what it holds."""
    folder.mkdir()
    (folder / "results.json").write_text('{"previous": "good run"}')
    (folder / PREVIOUS_FIGURE[entry]).write_bytes(b"\x89PNG previous figure")
    (folder / "notes.txt").write_text("the user's own file")
    return snapshot(folder)


def snapshot(folder):
    return {p.name: p.read_bytes() for p in folder.iterdir()} if folder.is_dir() else None


def run(entry, args, cwd):
    started = time.perf_counter()
    result = subprocess.run([sys.executable, *ENTRY_POINTS[entry], *args], cwd=cwd, capture_output=True,
                            text=True, timeout=TIMEOUT_S,
                            env={**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"})
    return result, time.perf_counter() - started


@pytest.mark.parametrize("entry, args, names, status",
                         slow_except(CASES, first_of_each(CASES, key=lambda case: case.values[0])))
def test_hostile_input(entry, args, names, status, files, tmp_path):
    new_out = tmp_path / "new" / "nested" / "out"
    args = [arg.format(new_out=new_out, **files) for arg in args]
    names = [name.format(**files) for name in names]
    watched = {Path(files["a_file"]): Path(files["a_file"]).read_bytes()}
    previous = None
    if entry in SCENARIOS and "--out" not in args:
        out = tmp_path / "previous_run"
        previous = previous_run(out, entry)
        args += ["--out", str(out)]
    elif entry == "plot" and "--out" not in args:
        out = tmp_path / "previous_modes.png"
        out.write_bytes(b"\x89PNG previous figure")
        watched[out] = out.read_bytes()
        args += ["--out", str(out)]
    work = tmp_path / "cwd"              # relative outputs land here: it must stay empty
    work.mkdir()

    result, elapsed = run(entry, args, work)

    # nothing clobbered, nothing left behind
    if previous is not None:
        assert snapshot(out) == previous, "the previous run's folder changed"
    for path, content in watched.items():
        assert path.read_bytes() == content, f"{path} was clobbered"
    assert list(work.iterdir()) == []
    assert not (tmp_path / "new").exists(), "a failed run left the folders it created"
    assert list(Path(files["empty_folder"]).iterdir()) == []
    assert not Path(files["missing"]).exists()
    assert leftovers(tmp_path) == []
    # one line naming what is wrong, the promised exit status, and no work before it
    assert "Traceback" not in result.stdout + result.stderr, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: "), lines[0]
    for name in names:
        assert name in lines[0], f"{name!r} not named in: {lines[0]}"
    assert result.returncode == status, (result.returncode, lines[0])
    assert elapsed < FAST_S, f"{elapsed:.1f} s: the failure came after work began"


def leftovers(folder):
    """Staging folders of `OutputFolder` and partial figures of ``plot`` anywhere under `folder`."""
    return [p for p in folder.rglob(".*") if p.name.startswith(".incomplete-") or ".partial" in p.name]


# ---------------------------------------------------------------------------
# in-process: the scenarios' --help, the output folder mechanism, the option types
# ---------------------------------------------------------------------------

def load(name):
    """A module of scenarios/ (they import `common` as a top-level module, as when run as scripts)."""
    spec = importlib.util.spec_from_file_location(name, ROOT / "scenarios" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


common = sys.modules["common"] = load("common")


@pytest.mark.parametrize("entry", SCENARIOS)
def test_help_documents_the_output_folder(entry, capsys):
    """--help says what a run does to --out: replaced whole on success, untouched on failure."""
    with pytest.raises(SystemExit) as exit_:
        load(entry).parse_arguments(["--help"])
    assert exit_.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "when it succeeds" in text and "as it was when it fails" in text
    assert "checked before any work" in text


OWNED = ("mode_*_shape.png", "summary.png", "results.json")


def fill(folder, names):
    for name in names:
        (folder / name).write_text(f"new {name}")


def test_success_replaces_the_owned_files_and_keeps_the_others(tmp_path):
    """Stale figures of a previous run (mode_07 of 7 modes, now 3) go; the user's files stay."""
    out = tmp_path / "out"
    out.mkdir()
    for name in ("mode_01_shape.png", "mode_07_shape.png", "summary.png", "results.json", "notes.txt"):
        (out / name).write_text(f"old {name}")
    with common.OutputFolder(out, OWNED) as staging:
        assert staging.parent == out and staging.name.startswith(".")
        fill(staging, ["mode_01_shape.png", "mode_02_shape.png", "results.json"])
    assert sorted(p.name for p in out.iterdir()) == ["mode_01_shape.png", "mode_02_shape.png", "notes.txt",
                                                     "results.json"]
    assert (out / "mode_01_shape.png").read_text() == "new mode_01_shape.png"
    assert (out / "notes.txt").read_text() == "old notes.txt"


def test_failure_leaves_the_previous_run_as_it_was(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    fill(out, ["mode_01_shape.png", "results.json"])
    before = snapshot(out)
    with pytest.raises(ValueError, match="mid-run"):
        with common.OutputFolder(out, OWNED) as staging:
            fill(staging, ["mode_01_shape.png", "mode_02_shape.png"])
            raise ValueError("mid-run failure")
    assert snapshot(out) == before


def test_failure_removes_the_folders_it_created(tmp_path):
    out = tmp_path / "a" / "b" / "out"
    with pytest.raises(KeyboardInterrupt):
        with common.OutputFolder(out, OWNED) as staging:
            fill(staging, ["results.json"])
            raise KeyboardInterrupt
    assert list(tmp_path.iterdir()) == []


def test_failure_keeps_a_created_folder_someone_else_filled(tmp_path):
    """Only empty folders are removed: a file another process put in a new parent stays."""
    out = tmp_path / "a" / "out"
    with pytest.raises(ValueError):
        with common.OutputFolder(out, OWNED):
            (tmp_path / "a" / "other.txt").write_text("not ours")
            raise ValueError("late failure")
    assert not out.exists() and (tmp_path / "a" / "other.txt").exists()


def test_a_rebuilt_subfolder_replaces_its_files_and_keeps_the_users(tmp_path):
    """closed_loop_fmu rebuilds OUT/fmus: its FMUs are replaced, a user's notes there stay."""
    out = tmp_path / "out"
    (out / "fmus").mkdir(parents=True)
    (out / "fmus" / "flexsat_plant.fmu").write_text("old")
    (out / "fmus" / "my_notes.txt").write_text("mine")
    with common.OutputFolder(out, OWNED) as staging:
        (staging / "fmus").mkdir()
        (staging / "fmus" / "flexsat_plant.fmu").write_text("new")
    assert sorted(p.name for p in (out / "fmus").iterdir()) == ["flexsat_plant.fmu", "my_notes.txt"]
    assert (out / "fmus" / "flexsat_plant.fmu").read_text() == "new"
    assert (out / "fmus" / "my_notes.txt").read_text() == "mine"


def test_ctrl_c_is_one_line_with_the_shell_status(capsys):
    @common.scenario_main
    def interrupted(argv=None):
        raise KeyboardInterrupt
    assert interrupted([]) == 130
    assert capsys.readouterr().err == "error: interrupted\n"


def test_unwritable_folder_is_an_environment_error_naming_out():
    with pytest.raises(OSError, match="--out /proc/flexsat_out: cannot write"):
        with common.OutputFolder(Path("/proc/flexsat_out"), OWNED):
            pass


@pytest.mark.parametrize("make, message", [
    (lambda p: p.write_text("x"), "is not a folder"),
    (lambda p: None, None),
])
def test_output_folder_option(tmp_path, make, message):
    path = tmp_path / "out"
    make(path)
    if message is None:
        assert common.output_folder(str(path)) == path
        assert not path.exists()            # nothing is created while the options are parsed
    else:
        with pytest.raises(common.argparse.ArgumentTypeError, match=message):
            common.output_folder(str(path))


@pytest.mark.parametrize("factory, text, message", [
    (lambda: common.real(0, 1, low_open=True, high_open=True), "0", r"must be in \(0, 1\), got 0"),
    (lambda: common.real(0, 1, high_open=True), "nan", r"must be in \[0, 1\), got nan"),
    (lambda: common.real(0, 1, high_open=True), "abc", r"must be a number in \[0, 1\), got 'abc'"),
    (lambda: common.real(-1, 1, unit="rad"), "-inf", r"must be in \[-1, 1\] rad, got -inf"),
    (lambda: common.count(1, 10), "11", r"must be an integer in \[1, 10\], got 11"),
    (lambda: common.count(1, 10), "2.0", r"must be an integer in \[1, 10\], got '2.0'"),
    (lambda: common.real_list(0, 1, most=2), "0.1,0.2,0.3", "must be 1 to 2 comma-separated numbers, got 3"),
    (lambda: common.real_list(0, 1), "0.1,x", r"each value must be a number in \[0, 1\], got 'x'"),
    (lambda: common.duration_hours(0.1), "1e-6", r"must give 1 to \d+ steps of 0.1 s"),
])
def test_option_types_name_the_accepted_range(factory, text, message):
    with pytest.raises(common.argparse.ArgumentTypeError, match=message):
        factory()(text)


def test_option_types_accept_the_range():
    assert common.real(0, 1, low_open=True, high_open=True)("0.5") == 0.5
    assert common.real(-1, 1)("1") == 1.0
    assert common.count(0, 10)("0") == 0
    assert common.real_list(0, 1)("1e-3, 1e-4,") == [1e-3, 1e-4]
    assert common.duration_hours(0.1)("3") == 3.0
    assert common.simulation_steps(3.0, 0.1) == 108000


@pytest.mark.parametrize("error, status", [(ValueError("bad\ninput"), 2), (OSError("disk full"), 1)])
def test_scenario_main_turns_expected_errors_into_one_line(error, status, capsys):
    @common.scenario_main
    def main(argv=None):
        raise error
    assert main([]) == status
    captured = capsys.readouterr()
    assert captured.err.strip().splitlines() == [f"error: {common.one_line(error)}"]
    assert "\n" not in common.one_line(error)


def test_scenario_main_keeps_the_traceback_of_a_bug():
    @common.scenario_main
    def main(argv=None):
        raise KeyError("a bug")
    with pytest.raises(KeyError):
        main([])
