"""scenarios/closed_loop.py: the rigid-body PD design flown against the flexible ATS-D plant."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def run(*args):
    return subprocess.run([sys.executable, "scenarios/closed_loop.py", *args], cwd=REPO,
                          capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    out = tmp_path_factory.mktemp("closed_loop")
    result = run("--out", str(out), "--hours", "1.5")
    assert result.returncode == 0, result.stderr
    return json.loads((out / "results.json").read_text()), out


def test_results_carry_the_summary(results):
    doc, out = results
    for label in ("hold", "slew"):
        run_ = doc["runs"][label]
        for key in ("peak_root_moment_1", "peak_root_moment_2", "settling_time_s", "total_impulse",
                    "firing_count"):
            assert key in run_
        assert run_["firing_count"] > 0 and run_["total_impulse"] > 0
    for name in doc["figures"]:
        assert (out / name).read_bytes()[:4] == b"\x89PNG"


def test_slew_settles_and_stays_far_below_buckling(results):
    doc, _ = results
    slew = doc["runs"]["slew"]
    # a slew to within 10% (or twice the modulator dead band) in well under the run
    assert slew["settling_time_s"] < 0.5 * slew["duration_s"]
    # the booms' critical buckling moment is about 1 ft lb (Frisch section 6)
    assert slew["peak_root_moment_1"] < 1e-2 and slew["peak_root_moment_2"] < 1e-2
    # total impulse bounded by thrust * time (hand bound): thrust = max_torque / (2 R)
    thrust = doc["max_torque"] / (2 * doc["satellite"]["body_radius"])
    assert slew["total_impulse"] <= thrust * slew["duration_s"]


@pytest.mark.parametrize("args", [["--zeta", "-1"], ["--bandwidth", "0"], ["--satellite", "/nope.toml"],
                                  ["--modes", "x"]])
def test_bad_options_one_line(args):
    result = run(*args)
    assert result.returncode != 0
    assert "Traceback" not in result.stderr and len(result.stderr.strip().splitlines()) == 1


def test_results_are_strict_json(results):
    """No Infinity or NaN tokens (RFC 8259): strict parsers elsewhere must read results.json."""
    _, out = results
    def refuse(token):
        raise ValueError(f"non-standard JSON token {token}")
    json.loads((out / "results.json").read_text(), parse_constant=refuse)
