"""`python -m fmu build [--native]` with hostile inputs, and concurrent native builds (fmu/__main__.py, fmu/native.py).

- every bad option value (counts past statespace.limits, NaN, inf, ranges,
  station names that are duplicated, clash or are not variable names,
  stations off the booms, satellite files that are missing, folders, FIFOs,
  not UTF-8, not TOML or hold bad values, a missing compiler, an --out that
  is a file or cannot be written): non-zero exit, one line on stderr naming
  the option (and the key or station), no traceback, nothing written or
  removed in --out, no folder left behind;
- a build that fails late (the compiler, the disk) leaves neither a partial
  FMU nor the folder it created, and an existing FMU untouched;
- builds into one --out at the same time do not collide.
"""

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy import read_model_description  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

import fmu.native  # noqa: E402
from fmu.native import build_native_fmu  # noqa: E402
from statespace import Satellite, Station  # noqa: E402
from statespace.limits import MAX_MODES, MAX_STATIONS  # noqa: E402

from conftest import IN_CI  # noqa: E402
from markers import slow_except  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
CC = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
needs_cc = pytest.mark.skipif(CC is None and not IN_CI, reason="no C compiler (cc) on this machine")

# ATS-D in SI (Frisch 1968 Table 1, US units: R = 2 ft, L0 = 123.5 ft): the satellite spans |u| <= R + L0
FOOT = 0.3048
HALF_SPAN = 2.0 * FOOT + 123.5 * FOOT
BOOM = 123.5 * FOOT

GOOD_TOML = ('name = "test"\nunits = "SI"\n[body]\nmass = 290.0\ninertia = 104.0\nradius = 0.61\n'
             '[booms]\nlength = 37.6\nmass_per_length = 0.039\nbending_stiffness = 10.7\ntip_mass = 7.26\n')

SATELLITE_FILES = {
    "not_utf8.toml": b"\xff\xfe name = 1\n",
    "not_toml.toml": b'units = "SI"\n[body\n',
    "negative_mass.toml": GOOD_TOML.replace("mass = 290.0", "mass = -1.0").encode(),
    "text_value.toml": GOOD_TOML.replace("radius = 0.61", 'radius = "big"').encode(),
    "unknown_key.toml": GOOD_TOML.replace("[body]\n", "[body]\ncolour = 1\n").encode(),
    "huge_integer.toml": GOOD_TOML.replace("inertia = 104.0", "inertia = 1" + "0" * 400).encode(),
    "infinite_length.toml": GOOD_TOML.replace("length = 37.6", "length = inf").encode(),
    "empty.toml": b"",
}


def st(name="s", quantity="displacement", position="5.0", boom=None):
    return ["--station", ":".join([name, quantity, position] + ([boom] if boom else []))]


# (id, options after `build --native`, what the one-line message must contain)
NATIVE_CASES = [
    # counts: statespace.limits bounds, checked before any work
    ("modes-0", ["--modes", "0"], [f"--modes must be an integer in [1, {MAX_MODES}]", "got 0"]),
    ("modes-negative", ["--modes", "-1"], [f"--modes must be an integer in [1, {MAX_MODES}]", "got -1"]),
    ("modes-text", ["--modes", "abc"], [f"--modes must be an integer in [1, {MAX_MODES}]", "'abc'"]),
    ("modes-fraction", ["--modes", "2.5"], ["--modes must be an integer", "'2.5'"]),
    ("modes-empty", ["--modes", ""], ["--modes must be an integer", "''"]),
    ("modes-100000", ["--modes", "100000"], [f"--modes must be an integer in [1, {MAX_MODES}]", "got 100000"]),
    ("modes-past-limit", ["--modes", str(MAX_MODES + 1)], [f"[1, {MAX_MODES}]", f"got {MAX_MODES + 1}"]),
    ("modes-huge", ["--modes", "1" + "0" * 30], ["--modes must be an integer", "got 1000000000000"]),
    ("stations-past-limit", sum((st(f"s{k}", position=str(k % 30)) for k in range(MAX_STATIONS + 1)), []),
     [f"--station: {MAX_STATIONS + 1} stations, at most {MAX_STATIONS}"]),
    # zeta and the nominal input
    ("zeta-nan", ["--zeta", "nan"], ["--zeta = nan out of range [0, 1)"]),
    ("zeta-inf", ["--zeta", "inf"], ["--zeta = inf out of range [0, 1)"]),
    ("zeta-minus-inf", ["--zeta=-inf"], ["--zeta = -inf out of range [0, 1)"]),
    ("zeta-negative", ["--zeta", "-0.01"], ["--zeta = -0.01 out of range [0, 1)"]),
    ("zeta-one", ["--zeta", "1"], ["--zeta = 1.0 out of range [0, 1)"]),
    ("zeta-above-one", ["--zeta", "1.5"], ["--zeta = 1.5 out of range [0, 1)"]),
    ("zeta-text", ["--zeta", "damped"], ["--zeta must be a number in [0, 1)", "'damped'"]),
    ("nominal-zero", ["--nominal-input", "0"], ["--nominal-input = 0.0 out of range", "(0, inf)"]),
    ("nominal-nan", ["--nominal-input", "nan"], ["--nominal-input = nan out of range", "(0, inf)"]),
    ("nominal-inf", ["--nominal-input", "inf"], ["--nominal-input = inf out of range", "(0, inf)"]),
    ("nominal-overflows", ["--modes", "2", "--nominal-input", "1e308"],   # fails after the modes: still one line
     ["--nominal-input = 1e+308 N makes the nominal value of q_1 inf", "finite normal numbers > 0"]),
    ("nominal-underflows", ["--modes", "2", "--nominal-input", "1e-320"],
     ["--nominal-input = 1e-320 N makes the nominal value of q_translation", "finite normal numbers > 0"]),
    ("name-too-long", ["--name", "native" + "x" * 300], ["--name must be a C identifier", "(306 characters)"]),
    ("name-without-native", ["--name", "plant"], ["--name must be a C identifier", "containing 'native'", "'plant'"]),
    ("name-not-identifier", ["--name", "my-native"], ["--name must be a C identifier", "'my-native'"]),
    # station names: unique, variable names, no clash with the FMU's other variables
    ("station-duplicate", st("mid") + st("mid", position="6.0"),
     ["--station 'mid:displacement:6.0': name 'mid' is already used by --station 'mid:displacement:5.0'",
      "unique"]),
    ("station-duplicate-other-kind", st("x") + st("x", "bending_moment", "1.0", "2"),
     ["--station 'x:bending_moment:1.0:2': name 'x' is already used"]),
    ("station-clashes-output", st("attitude"), ["--station 'attitude:displacement:5.0'", "standard output"]),
    ("station-clashes-output-2", st("root_moment_2", "bending_moment", "1.0"), ["'root_moment_2'", "standard output"]),
    ("station-clashes-input", st("thruster"), ["'thruster'", "clashes with the FMU's input"]),
    ("station-clashes-zeta", st("zeta"), ["'zeta'", "clashes with the FMU's parameter"]),
    ("station-clashes-constant", st("tip_mass"), ["'tip_mass'", "clashes with the FMU's constant"]),
    ("station-clashes-n-modes", st("n_modes"), ["'n_modes'", "clashes with the FMU's parameter"]),
    ("station-clashes-state", st("q_1"), ["'q_1'", "clashes with the FMU's state"]),
    ("station-clashes-rigid-state", st("dq_rotation"), ["'dq_rotation'", "clashes with the FMU's state"]),
    ("station-name-digit", st("1st"), ["--station '1st:displacement:5.0': name '1st' is not a valid variable name"]),
    ("station-name-dash", st("mid-boom"), ["name 'mid-boom' is not a valid variable name"]),
    ("station-name-space", st("mid boom"), ["name 'mid boom' is not a valid variable name"]),
    ("station-name-empty", st(""), ["name '' is not a valid variable name"]),
    ("station-name-not-ascii", st("na\u00efve"), ["is not a valid variable name", "ASCII"]),
    ("station-name-quote", st('a"b'), ["is not a valid variable name"]),
    # station quantities, positions (m, on the booms), booms
    ("station-quantity", st("s", "torsion"), ["--station 's:torsion:5.0': quantity 'torsion'"]),
    ("station-position-nan", st(position="nan"), ["--station 's:displacement:nan': position nan is not a finite number",
                                                  "accepted range"]),
    ("station-position-inf", st(position="inf"), ["position inf is not a finite number", "accepted range"]),
    ("station-position-minus-inf", st(position="-inf"), ["position -inf is not a finite number"]),
    ("station-position-text", st(position="tip"), ["argument --station", "POSITION 'tip' is not a number"]),
    ("station-beyond-tip-1", st(position=repr(HALF_SPAN * 1.001)),
     ["is off the satellite", f"[{-HALF_SPAN:.12g}, {HALF_SPAN:.12g}] m"]),
    ("station-beyond-tip-2", st(position=repr(-HALF_SPAN * 1.001)), ["is off the satellite"]),
    ("station-moment-before-root", st("m", "bending_moment", "-0.1"),
     ["--station 'm:bending_moment:-0.1': position -0.1 is off the satellite", f"[0, {BOOM:.12g}] m"]),
    ("station-moment-beyond-tip", st("m", "bending_moment", repr(BOOM + 0.01), "2"), ["is off the satellite"]),
    ("station-boom-3", st("m", "bending_moment", "1.0", "3"),
     ["--station 'm:bending_moment:1.0:3': boom 3 must be 1 or 2"]),
    ("station-boom-0", st("m", "bending_moment", "1.0", "0"), ["boom 0 must be 1 or 2"]),
    ("station-boom-text", st("m", "bending_moment", "1.0", "left"),
     ["argument --station", "BOOM 'left' must be 1 or 2"]),
    ("station-boom-on-displacement", st("d", "displacement", "1.0", "2"),
     ["argument --station", "BOOM is given for a bending_moment station only"]),
    ("station-syntax", ["--station", "mid:displacement"], ["argument --station", "NAME:QUANTITY:POSITION[:BOOM]"]),
    # the satellite file
    ("satellite-missing", ["--satellite", "{tmp}/missing.toml"], ["--satellite", "missing.toml", "no such file"]),
    ("satellite-folder", ["--satellite", "{tmp}"], ["--satellite", "is a folder"]),
    ("satellite-empty-path", ["--satellite", ""], ["--satellite", "empty path"]),
    ("satellite-fifo", ["--satellite", "{tmp}/fifo.toml"], ["--satellite", "fifo.toml", "not a regular file"]),
    ("satellite-not-utf8", ["--satellite", "{tmp}/not_utf8.toml"], ["--satellite", "not_utf8.toml", "UTF-8"]),
    ("satellite-not-toml", ["--satellite", "{tmp}/not_toml.toml"], ["--satellite", "not valid TOML"]),
    ("satellite-negative-mass", ["--satellite", "{tmp}/negative_mass.toml"], ["--satellite", "mass", "-1.0"]),
    ("satellite-text-value", ["--satellite", "{tmp}/text_value.toml"], ["--satellite", "body.radius", "number"]),
    ("satellite-unknown-key", ["--satellite", "{tmp}/unknown_key.toml"], ["--satellite", "body.colour"]),
    ("satellite-huge-integer", ["--satellite", "{tmp}/huge_integer.toml"], ["--satellite", "huge_integer.toml"]),
    ("satellite-infinite-length", ["--satellite", "{tmp}/infinite_length.toml"], ["--satellite", "inf"]),
    ("satellite-empty-file", ["--satellite", "{tmp}/empty.toml"], ["--satellite", "units"]),
    # a station off a satellite given in US units: positions are m (the FMU is SI)
    ("station-off-us-satellite", ["--satellite", "{tmp}/us.toml"] + st(position="40.0"),
     ["is off the satellite", f"{HALF_SPAN!r}] m"]),
    # the compiler and the output folder
    ("cc-missing-path", ["--cc", "{tmp}/no_such_cc"], ["--cc", "no_such_cc", "no such C compiler"]),
    ("cc-not-on-path", ["--cc", "flexsat-no-such-compiler"], ["--cc 'flexsat-no-such-compiler'", "no such C compiler"]),
    ("cc-not-executable", ["--cc", "{tmp}/not_executable_cc"], ["--cc", "no such C compiler"]),
    ("out-is-a-file", ["--out", "{tmp}/existing/keep.txt"], ["--out", "keep.txt", "exists and is not a folder"]),
    ("out-under-a-file", ["--out", "{tmp}/existing/keep.txt/sub"], ["--out", "keep.txt' is not a folder"]),
    ("out-empty", ["--out", ""], ["--out", "non-empty path"]),
]
if Path("/proc/self").is_dir():
    NATIVE_CASES.append(("out-not-creatable", ["--out", "/proc/flexsat_no_such_folder/out"],
                         ["--out '/proc/flexsat_no_such_folder/out'", "cannot write there"]))
if hasattr(os, "geteuid") and os.geteuid() != 0:      # root writes anywhere
    NATIVE_CASES.append(("out-read-only", ["--out", "{tmp}/read_only/out"], ["--out", "cannot write there"]))

# without --native: the same checks of --out, --cc, --satellite, --modes; the native-only options are refused
PYTHONFMU_CASES = [
    ("modes-0-without-native", ["--modes", "0"], ["--modes must be an integer in [1, 2000]"]),
    ("station-without-native", st("mid"), ["--station applies only with --native"]),
    ("satellite-missing-without-native", ["--satellite", "{tmp}/no_such.toml"], ["--satellite", "no such file"]),
    ("cc-missing", ["--cc", "{tmp}/no_such_cc"], ["--cc", "no such C compiler"]),
    ("out-is-a-file", ["--out", "{tmp}/existing/keep.txt"], ["--out", "exists and is not a folder"]),
    ("out-under-a-file", ["--out", "{tmp}/existing/keep.txt/sub"], ["--out", "is not a folder"]),
]


def tree(folder):
    """Every entry under `folder` (hidden ones too) -> a file's bytes, "folder", or "other" (a FIFO: not read)."""
    folder = Path(folder)
    if not folder.exists():
        return None
    return {str(p.relative_to(folder)): p.read_bytes() if p.is_file() and not p.is_symlink() else
            "folder" if p.is_dir() else "other" for p in sorted(folder.rglob("*"))}


@pytest.fixture
def workspace(tmp_path):
    """tmp_path with the satellite files, a FIFO, an --out folder holding a file and an older FMU."""
    for name, content in SATELLITE_FILES.items():
        (tmp_path / name).write_bytes(content)
    (tmp_path / "good.toml").write_text(GOOD_TOML)
    (tmp_path / "us.toml").write_text('units = "US"\n[body]\nweight = 641.4\ninertia = 76.9\nradius = 2.0\n'
                                      '[booms]\nlength = 123.5\nmass_per_length = 0.8125e-3\n'
                                      'bending_stiffness = 26.0\ntip_weight = 16.0\n')
    if hasattr(os, "mkfifo"):
        os.mkfifo(tmp_path / "fifo.toml")
    script = tmp_path / "not_executable_cc"
    script.write_text("#!/bin/sh\nexit 0\n")
    script.chmod(0o644)
    existing = tmp_path / "existing"
    existing.mkdir()
    (existing / "keep.txt").write_text("not an FMU: must survive every failed build\n")
    (existing / "flexsat_native_plant.fmu").write_bytes(b"an older FMU: must not be replaced by a failed build")
    read_only = tmp_path / "read_only"
    read_only.mkdir()
    read_only.chmod(0o555)
    yield tmp_path
    read_only.chmod(0o755)


def run_build(arguments, timeout=120):
    return subprocess.run([sys.executable, "-m", "fmu", "build", *arguments], cwd=REPO, capture_output=True,
                          text=True, timeout=timeout)


def check_refused(workspace, head, options, needles):
    options = [o.replace("{tmp}", str(workspace)) for o in options]
    out = str(workspace / "existing")
    if "--out" not in options:
        options = ["--out", out, *options]
    before = tree(workspace)
    result = run_build([*head, *options])
    assert result.returncode != 0
    assert "Traceback" not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    assert result.stdout == ""
    assert tree(workspace) == before, "a refused build wrote, replaced or removed something"


# `make test` runs one or two cases of each kind; CI all of them (tests/markers.py)
FAST_NATIVE_CASES = ("modes-0", "zeta-nan", "nominal-nan", "name-not-identifier", "station-duplicate",
                     "station-beyond-tip-1", "satellite-negative-mass", "satellite-not-toml", "cc-missing-path",
                     "out-is-a-file")


@pytest.mark.parametrize("options, needles", slow_except([pytest.param(*c[1:], id=c[0]) for c in NATIVE_CASES],
                                                         FAST_NATIVE_CASES))
def test_hostile_native_build_options_are_one_line_errors(workspace, options, needles):
    if "{tmp}/fifo.toml" in options and not hasattr(os, "mkfifo"):
        pytest.skip("no FIFOs on this platform")
    check_refused(workspace, ["--native"], options, needles)


@pytest.mark.parametrize("options, needles", slow_except([pytest.param(*c[1:], id=c[0]) for c in PYTHONFMU_CASES],
                                                         ("modes-0-without-native", "cc-missing")))
def test_hostile_pythonfmu_build_options_are_one_line_errors(workspace, options, needles):
    check_refused(workspace, [], options, needles)


def test_no_folder_is_left_where_a_refused_build_would_have_created_one(workspace):
    fresh = workspace / "new" / "deeper" / "out"
    for head, options in ((["--native"], ["--modes", "0"]), (["--native"], ["--zeta", "nan"]),
                          (["--native"], ["--cc", str(workspace / "no_such_cc")]), ([], ["--cc", "no-such-cc"])):
        result = run_build([*head, "--out", str(fresh), *options])
        assert result.returncode != 0 and len(result.stderr.strip().splitlines()) == 1, result.stderr
        assert not (workspace / "new").exists()


@needs_cc
@pytest.mark.parametrize("fresh", [True, False], ids=["new-folder", "existing-folder"])
def test_a_build_that_fails_at_compile_time_leaves_nothing(workspace, fresh):
    # a compiler that fails after writing a partial binary; the modes are computed first: a late failure
    compiler = workspace / "failing_cc"
    compiler.write_text('#!/bin/sh\nfor a; do case "$prev" in -o) echo partial > "$a";; esac; prev=$a; done\n'
                        'echo "flexsat.c:1:1: error: this compiler always fails" >&2\necho second line >&2\nexit 1\n')
    compiler.chmod(0o755)
    out = workspace / "new" / "out" if fresh else workspace / "existing"
    before = tree(workspace)
    result = run_build(["--native", "--out", str(out), "--modes", "2", "--cc", str(compiler)])
    assert result.returncode == 1 and "Traceback" not in result.stderr
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith(f"error: compiling the native FMU with {compiler} (--cc) failed (exit status 1): ")
    assert "error: this compiler always fails (and 1 more lines)" in line
    assert tree(workspace) == before


@needs_cc
def test_a_failure_while_writing_the_fmu_leaves_the_older_fmu_and_no_partial_file(workspace, monkeypatch):
    out = workspace / "existing"
    before = tree(workspace)
    real_write = zipfile.ZipFile.write

    def disk_full(archive, filename, arcname=None, *args, **kwargs):
        if arcname == "modelDescription.xml":
            raise OSError(28, "No space left on device")
        return real_write(archive, filename, arcname, *args, **kwargs)

    monkeypatch.setattr(zipfile.ZipFile, "write", disk_full)
    with pytest.raises(OSError, match="No space left on device"):
        build_native_fmu(modes=2, out_dir=out)
    assert tree(workspace) == before
    with pytest.raises(OSError):
        build_native_fmu(modes=2, out_dir=workspace / "fresh" / "out")
    assert tree(workspace) == before, "the folder the failed build created is left"


def test_build_native_fmu_checks_its_parameters_before_any_work(tmp_path, monkeypatch):
    def no_work(*args, **kwargs):
        raise AssertionError("the modal data were computed for a request that is refused")

    monkeypatch.setattr(fmu.native, "_modal_data", no_work)
    sat = Satellite.ats_d()
    for kwargs, needle in ((dict(modes=0), "modes must be an integer in [1, 2000]"),
                           (dict(modes=100_000), "modes must be an integer in [1, 2000]"),
                           (dict(modes=True), "modes must be an integer"),
                           (dict(zeta=float("nan")), "zeta = nan out of range [0, 1)"),
                           (dict(nominal_input=-1.0), "nominal_input = -1.0 out of range"),
                           (dict(stations=[Station("a", "displacement", 1.0), Station("a", "displacement", 2.0)]),
                            "stations[1]: name 'a' is already used by stations[0]"),
                           (dict(stations=[Station("a", "bending_moment", 40.0)]),
                            "stations[0]: position 40.0 is off the satellite"),
                           (dict(stations=[Station(f"s{k}", "displacement", 1.0) for k in range(MAX_STATIONS + 1)]),
                            f"at most {MAX_STATIONS}"),
                           (dict(compiler=str(tmp_path / "no_cc")), "compiler"),
                           (dict(out_dir=tmp_path / "file.txt"), "out_dir")):
        (tmp_path / "file.txt").write_text("x")
        with pytest.raises(ValueError) as caught:
            build_native_fmu(sat, out_dir=kwargs.pop("out_dir", tmp_path / "out"), **kwargs)
        assert needle in str(caught.value), (needle, str(caught.value))
        assert not (tmp_path / "out").exists()


def test_warnings_during_a_command_line_build_are_one_line(capsys):
    import warnings
    with fmu.native.one_line_warnings():
        warnings.warn("first line\nsecond line", RuntimeWarning)
    assert capsys.readouterr().err == "warning: first line | second line (RuntimeWarning)\n"


# -- a satellite name is text, not code ------------------------------------------------------

@needs_cc
def test_a_satellite_name_cannot_break_the_generated_code_or_the_model_description(tmp_path):
    name = 'evil */ int x = ; /* \u00c4 "quoted" \x01 end'
    satellite = Satellite(**{**Satellite.ats_d().to_si().as_dict(), "name": name})
    path = build_native_fmu(satellite, modes=2, out_dir=tmp_path)
    assert validate_fmu(str(path)) == []
    assert "evil */ int x = ; /* \u00c4 \"quoted\" \\x01 end" in read_model_description(str(path)).description
    with zipfile.ZipFile(path) as archive:
        archive.extractall(tmp_path / "fmu")
    result = subprocess.run([CC, "-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", "-fsyntax-only",
                             str(tmp_path / "fmu" / "sources" / "flexsat_native_plant.c")], capture_output=True,
                            text=True)
    assert result.returncode == 0, result.stderr


# -- concurrent builds -----------------------------------------------------------------------

@pytest.mark.slow
@needs_cc
def test_concurrent_native_builds_into_one_folder_do_not_collide(tmp_path):
    out = tmp_path / "shared"
    zetas = ("0.001", "0.002", "0.003")
    processes = [subprocess.Popen([sys.executable, "-m", "fmu", "build", "--native", "--out", str(out), "--modes", "2",
                                   "--zeta", zeta], cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                 for zeta in zetas]
    results = [(p.wait(timeout=300), p.stdout.read(), p.stderr.read()) for p in processes]
    for p in processes:
        p.stdout.close()
        p.stderr.close()
    for status, stdout, stderr in results:
        assert status == 0, stderr
        # the native plant, controller and thruster FMUs, one path each
        assert stdout.strip().splitlines() == [str(out / f"flexsat_native_{role}.fmu")
                                               for role in ("plant", "controller", "thruster")]
    assert sorted(p.name for p in out.iterdir()) == [f"flexsat_native_{role}.fmu" for role in
                                                     ("controller", "plant", "thruster")], "partial files left"
    path = out / "flexsat_native_plant.fmu"
    assert validate_fmu(str(path)) == []
    start = {v.name: v.start for v in read_model_description(str(path)).modelVariables}
    assert start["zeta"] in {repr(float(z)) for z in zetas}


@needs_cc
def test_a_build_started_while_another_writes_its_fmu_does_not_collide(tmp_path, monkeypatch):
    # deterministic: the second build runs to completion between the first one's zip and its rename
    out = tmp_path / "shared"
    real_replace = os.replace
    nested = []

    def replace_after_another_build(source, target, *args, **kwargs):
        if not nested:
            nested.append("running")
            nested[0] = build_native_fmu(modes=2, zeta=0.002, out_dir=out)
        return real_replace(source, target, *args, **kwargs)

    monkeypatch.setattr(os, "replace", replace_after_another_build)
    first = build_native_fmu(modes=2, zeta=0.001, out_dir=out)
    monkeypatch.undo()
    assert nested == [first] == [out / "flexsat_native_plant.fmu"]
    assert sorted(p.name for p in out.iterdir()) == ["flexsat_native_plant.fmu"]
    start = {v.name: v.start for v in read_model_description(str(first)).modelVariables}
    assert start["zeta"] == "0.001"          # the build that renamed last
    assert validate_fmu(str(first)) == []


@needs_cc
def test_the_pythonfmu_build_command_still_writes_its_three_fmus(tmp_path):
    out = tmp_path / "new" / "out"
    result = run_build(["--out", str(out)], timeout=600)
    assert result.returncode == 0, result.stderr
    written = sorted(Path(line).name for line in result.stdout.split())
    assert written == ["flexsat_controller.fmu", "flexsat_plant.fmu", "flexsat_thruster.fmu"]
    assert sorted(p.name for p in out.iterdir()) == written, "the staging folder is left"
