"""Building the pythonfmu FMUs: concurrent builds into one folder, nothing half-written, the pythonfmu version.

- two builds into the same folder (``python -m fmu build --out`` and
  `fmu.build.build_fmus`), held so that both have written their plant FMU
  and move it into place at the same moment, both succeed and leave exactly
  the three FMUs, each complete and valid, and no temporary file;
- a write that fails leaves the previous FMU as it was and no temporary
  file;
- the build refuses a pythonfmu other than the one whose binary the slaves'
  reference counting is written for.
"""

import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

pytest.importorskip("fmpy")
from fmpy.validation import validate_fmu  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
NAMES = ["flexsat_controller.fmu", "flexsat_plant.fmu", "flexsat_thruster.fmu"]


#: ``python -m fmu build`` whose os.replace onto flexsat_plant.fmu waits until every build has reached it:
#: the builds are then all between writing their temporary plant FMU and moving it into place
SYNCHRONIZED_BUILD = """
import os, runpy, sys, time
from pathlib import Path
out, barrier, parties = Path(sys.argv[1]).resolve(), Path(sys.argv[2]), int(sys.argv[3])
replace = os.replace

def synchronized_replace(source, target, *args, **kwargs):
    target_path = Path(os.fsdecode(target))
    if target_path.name == "flexsat_plant.fmu" and target_path.parent.resolve() == out:
        (barrier / str(os.getpid())).touch()
        deadline = time.monotonic() + 60      # a build that failed early never arrives
        while len(list(barrier.iterdir())) < parties and time.monotonic() < deadline:
            time.sleep(0.01)
    return replace(source, target, *args, **kwargs)

os.replace = synchronized_replace
if sys.argv[4] == "cli":
    sys.argv = ["python -m fmu", "build", "--out", str(out)]
    runpy.run_module("fmu", run_name="__main__")
else:                                  # the Python API the scenarios and benchmarks call
    from fmu.build import build_fmus
    print("\\n".join(str(path) for path in build_fmus(out).values()))
"""


@pytest.mark.slow
@pytest.mark.parametrize("entry", ["cli", "build_fmus"])
def test_concurrent_builds_into_one_folder_do_not_collide(tmp_path, entry):
    out, barrier = tmp_path / "fmus", tmp_path / "barrier"
    barrier.mkdir()
    command = [sys.executable, "-c", SYNCHRONIZED_BUILD, str(out), str(barrier), "2", entry]
    runs = [subprocess.Popen(command, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            for _ in range(2)]
    results = [(run.wait(timeout=600), *run.communicate()) for run in runs]
    assert len(list(barrier.iterdir())) == 2                            # both met at the same moment
    for status, stdout, stderr in results:
        assert status == 0, stderr
        assert sorted(Path(line).name for line in stdout.split()) == NAMES
    assert sorted(p.name for p in out.iterdir()) == NAMES              # no temporary file left
    for name in NAMES:
        with zipfile.ZipFile(out / name) as archive:
            assert archive.testzip() is None                             # complete, every CRC right
            names = archive.namelist()
        identifier = {"flexsat_plant.fmu": "FlexsatPlant", "flexsat_controller.fmu": "FlexsatController",
                      "flexsat_thruster.fmu": "FlexsatThruster"}[name]
        assert f"binaries/linux64/{identifier}.so" in names and "binaries/linux64/pythonfmu-export.so" in names
        assert validate_fmu(str(out / name)) == []


def test_a_failed_write_leaves_the_previous_fmu_and_no_temporary_file(tmp_path):
    from fmu.build import BuildError, _install_shim
    dest = tmp_path / "flexsat_plant.fmu"
    dest.write_bytes(b"the previous build")
    built = tmp_path / "staging" / "flexsat_plant.fmu"
    built.parent.mkdir()
    with zipfile.ZipFile(built, "w") as archive:                         # pythonfmu wrote no binary
        archive.writestr("modelDescription.xml", "<fmiModelDescription/>")
    shim = tmp_path / "staging" / "status_shim.so"
    shim.write_bytes(b"\x7fELF")
    with pytest.raises(BuildError, match="wrote no binaries/linux64/FlexsatPlant.so"):
        _install_shim(built, dest, "FlexsatPlant", shim)
    assert dest.read_bytes() == b"the previous build"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["flexsat_plant.fmu", "staging"]


def test_the_build_refuses_another_pythonfmu_version(tmp_path):
    script = ("import sys, pythonfmu; pythonfmu.__version__ = '0.7.1'\n"
              "from fmu.build import BuildError, build_fmus\n"
              "try:\n    build_fmus(sys.argv[1])\nexcept BuildError as error:\n    print(error)\n")
    run = subprocess.run([sys.executable, "-c", script, str(tmp_path / "out")], cwd=REPO, capture_output=True,
                         text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert "pythonfmu 0.7.1 is installed; the FMUs are written for pythonfmu 0.7.0" in run.stdout
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())
