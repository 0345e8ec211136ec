"""Shared test configuration.

HYPOTHESIS_PROFILE=thorough runs the property-based tests with fresh random
examples, ten times as many (see the SCALE of each test module); the default
is derandomized, so CI is reproducible.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import settings

REPO = Path(__file__).resolve().parents[1]
FMU_ROLES = ("plant", "controller", "thruster")
#: CI (the CI variable set): a tool a test needs must be there, .ci/run installs it
IN_CI = bool(os.environ.get("CI"))


def missing_tool(reason):
    """Skip a test that needs a tool this machine lacks; in CI, fail it instead (no silent skip)."""
    if IN_CI:
        pytest.fail(f"{reason}; CI must have it (.ci/run installs it)", pytrace=False)
    pytest.skip(reason)


def require_tool(name, *alternatives):
    """The path of the command `name` (or of the first alternative found), else `missing_tool`."""
    import shutil
    for candidate in (name, *alternatives):
        path = shutil.which(candidate)
        if path:
            return path
    missing_tool(f"{name} is not installed")

settings.register_profile("default", derandomize=True)
settings.register_profile("thorough", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory):
    """The three pythonfmu FMUs, built once per session by the documented command in a separate process."""
    out = tmp_path_factory.mktemp("fmus")
    result = subprocess.run([sys.executable, "-m", "fmu", "build", "--out", str(out)], cwd=REPO,
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    written = [Path(line) for line in result.stdout.split()]
    assert sorted(p.name for p in written) == [f"flexsat_{role}.fmu" for role in sorted(FMU_ROLES)]
    return out


@pytest.fixture(scope="module")
def loaded(fmu_dir):
    """The three FMUs opened with fmpy (per test module: each module frees its instances)."""
    from fmu.master import open_fmu
    fmus = {role: open_fmu(fmu_dir / f"flexsat_{role}.fmu") for role in FMU_ROLES}
    yield fmus
    for fmu in fmus.values():
        fmu.close()
