"""The pythonfmu FMUs as every importer reads them: GUIDs, bounds, units, experiment, step requirement.

- GUIDs are fingerprints (`fmu.build.fingerprint_guid`): ``{8-4-4-4-12}``
  hex digits; two identical builds give the same GUID; another satellite
  or other parameter start values give another one (of the FMUs that
  carry them); and the GUID is the hash of the FMU's own model
  description (without GUID and date) and files, recomputed here from the
  FMU;
- the model description: ``generationTool`` names flexsat and its version;
  ``min``/``max`` of ``n_modes`` (1 .. MAX_MODES), ``zeta`` ([0, 1)), the
  satellite quantities (> 0 where `statespace.Satellite` needs it) and the
  controller and thruster parameters; a ``DefaultExperiment`` with
  startTime, stopTime and stepSize (the controller's and thruster's ``dt``);
  display units deg and deg/s on the attitudes and rates;
- the controller and thruster FMUs declare their one step size
  (``canHandleVariableCommunicationStepSize="false"``, stepSize = dt) and
  a doStep of another size is fmi2Error naming the required step;
- `fmpy.validation.validate_fmu` finds no problem in any FMU (ATS-D, a
  paper-schema satellite file, a general satellite's three-axis loop).
"""

import math
import re
import subprocess
import sys
import zipfile

import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy import read_model_description  # noqa: E402
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

from fmu.build import INNER_LIBRARY, SHIM_SOURCE, fingerprint_guid, flexsat_version  # noqa: E402
from fmu.master import LogCapture, instantiate  # noqa: E402
from statespace.limits import MAX_MODES  # noqa: E402
from conftest import FMU_ROLES, REPO  # noqa: E402

FMI_ERROR = 3
GUID = re.compile(r"^\{[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}\}$")
SMALLEST_POSITIVE = sys.float_info.min
#: a paper-schema satellite: ATS-D with other booms
PAPER_TOML = ('name = "conformance satellite"\nunits = "US"\n[body]\nweight = 500.0\ninertia = 80.0\n'
              'radius = 1.5\n[booms]\nlength = 90.0\nmass_per_length = 0.8e-3\nbending_stiffness = 30.0\n'
              'tip_weight = 10.0\n')


def build(out, *options):
    result = subprocess.run([sys.executable, "-m", "fmu", "build", "--out", str(out), *options], cwd=REPO,
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    return out


@pytest.fixture(scope="module")
def builds(fmu_dir, tmp_path_factory):
    """name -> folder: the session's ATS-D build, a second identical one, other start values, other satellites."""
    root = tmp_path_factory.mktemp("conformance")
    satellite = root / "paper.toml"
    satellite.write_text(PAPER_TOML)
    return {"default": fmu_dir, "again": build(root / "again"),
            "modes": build(root / "modes", "--modes", "6", "--zeta", "0.002"),
            "paper": build(root / "paper", "--satellite", str(satellite)),
            "general": build(root / "general", "--satellite", str(REPO / "examples" / "science_satellite.toml"),
                             "--modes", "4")}


def description(folder, role):
    return read_model_description(str(folder / f"flexsat_{role}.fmu"))


def variables(md):
    return {v.name: v for v in md.modelVariables}


@pytest.mark.parametrize("name", ["default", "paper", "general"])
def test_validate_fmu_finds_no_problem(builds, name):
    for role in FMU_ROLES:
        assert validate_fmu(str(builds[name] / f"flexsat_{role}.fmu")) == [], (name, role)


def test_guids_are_fingerprints_of_the_build(builds):
    guid = {name: {role: description(folder, role).guid for role in FMU_ROLES} for name, folder in builds.items()}
    for name, roles in guid.items():
        for role, value in roles.items():
            assert GUID.match(value), (name, role, value)
    assert guid["again"] == guid["default"]                                  # identical builds
    for name in ("modes", "paper"):      # another plant GUID; the controller and thruster FMUs are the ATS-D ones
        assert guid[name]["plant"] != guid["default"]["plant"]
        assert {guid[name][r] for r in ("controller", "thruster")} == \
            {guid["default"][r] for r in ("controller", "thruster")}
    assert all(guid["general"][role] != guid["default"][role] for role in FMU_ROLES)


def test_guid_is_the_hash_of_the_model_description_and_the_files(fmu_dir):
    for role in FMU_ROLES:
        with zipfile.ZipFile(fmu_dir / f"flexsat_{role}.fmu") as fmu:
            text = fmu.read("modelDescription.xml").decode("utf-8")
            binary = next(n for n in fmu.namelist() if n.startswith("binaries/") and INNER_LIBRARY in n)
            inputs = [(n, fmu.read(n)) for n in fmu.namelist()
                      if not n.startswith("binaries/") and n != "modelDescription.xml"]
            inputs += [(binary, fmu.read(binary)), (str(SHIM_SOURCE.relative_to(REPO)), SHIM_SOURCE.read_bytes())]
        guid = re.search(r'\sguid="([^"]*)"', text).group(1)
        assert fingerprint_guid(text, inputs) == guid
        changed = [(n, data + b"\n" if n.endswith(".py") else data) for n, data in inputs]
        assert fingerprint_guid(text, changed) != guid                       # any source counts
        assert fingerprint_guid(text.replace('stepSize="0.1"', 'stepSize="0.2"'), inputs) != guid


def test_generation_tool_names_flexsat_and_its_version(builds):
    for name in ("default", "general"):
        for role in FMU_ROLES:
            tool = description(builds[name], role).generationTool
            assert tool.startswith(f"flexsat {flexsat_version()} "), tool


def test_plant_bounds(builds):
    for name in ("default", "paper"):
        v = variables(description(builds[name], "plant"))
        assert (int(v["n_modes"].min), int(v["n_modes"].max)) == (1, MAX_MODES)
        assert float(v["zeta"].min) == 0.0 and float(v["zeta"].max) == math.nextafter(1.0, 0.0)
        for quantity in ("boom_length", "boom_mass_per_length", "boom_bending_stiffness"):
            assert float(v[quantity].min) == SMALLEST_POSITIVE, quantity          # > 0
        for quantity in ("body_mass", "body_inertia", "body_radius", "tip_mass"):
            assert float(v[quantity].min) == 0.0, quantity                        # >= 0
        for var in v.values():
            if var.causality == "parameter" and var.type == "Real":
                assert var.min is not None and float(var.min) <= float(var.start), var.name
    general = variables(description(builds["general"], "plant"))
    assert int(general["n_modes"].min) == 1 and 1 <= int(general["n_modes"].max) <= MAX_MODES
    assert float(general["zeta"].max) < 1.0


def test_controller_and_thruster_bounds(builds):
    v = variables(description(builds["default"], "controller"))
    for name in ("inertia", "bandwidth", "damping", "derivative_filter", "dt"):
        assert float(v[name].min) == SMALLEST_POSITIVE, name
    assert float(v["noise_std"].min) == 0.0
    assert (int(v["seed"].min), int(v["seed"].max)) == (0, 2**31 - 1)
    v = variables(description(builds["default"], "thruster"))
    for name in ("peak", "rise_time", "period", "max_torque", "pwpf_gain", "pwpf_time_constant",
                 "pwpf_on_threshold", "lever_arm", "dt"):
        assert float(v[name].min) == SMALLEST_POSITIVE, name
    assert float(v["pwpf_hysteresis"].min) == 0.0 and float(v["min_on_time"].min) == 0.0
    for name in ("general",):
        for role in ("controller", "thruster"):
            for var in variables(description(builds[name], role)).values():
                if var.causality == "parameter":
                    assert var.min is not None, (role, var.name)


def test_default_experiment(builds):
    for name in ("default", "general"):
        for role in FMU_ROLES:
            md = description(builds[name], role)
            experiment = md.defaultExperiment
            assert experiment is not None and float(experiment.startTime) == 0.0
            assert float(experiment.stopTime) > 0.0 and float(experiment.stepSize) > 0.0
            if role != "plant":                                   # the step the FMU requires: its dt
                assert float(experiment.stepSize) == float(variables(md)["dt"].start)


def test_display_units_deg_for_attitudes_and_rates(builds):
    for name in ("default", "general"):
        for role in FMU_ROLES:
            md = description(builds[name], role)
            units = {u.name: u for u in md.unitDefinitions}
            for var in md.modelVariables:
                if var.causality == "parameter" or not var.name.startswith(("attitude", "rate")):
                    assert var.displayUnit is None, var.name
                    continue
                expected = {"rad": "deg", "rad/s": "deg/s"}[var.unit]
                assert var.displayUnit == expected, var.name
                (display,) = [d for d in units[var.unit].displayUnits if d.name == expected]
                assert display.factor == pytest.approx(180 / math.pi, rel=1e-15) and display.offset == 0.0
    v = variables(description(builds["default"], "plant"))
    assert v["attitude"].displayUnit == "deg" and v["rate"].displayUnit == "deg/s"
    assert variables(description(builds["default"], "controller"))["attitude"].displayUnit == "deg"


@pytest.mark.parametrize("role", ["controller", "thruster"])
def test_fixed_step_is_declared_and_another_step_is_an_error_naming_it(loaded, role):
    fmu = loaded[role]
    md = fmu.model_description
    assert md.coSimulation.canHandleVariableCommunicationStepSize is False
    assert float(md.defaultExperiment.stepSize) == float(fmu.variables["dt"].start) == 0.1
    capture = LogCapture()
    slave = instantiate(fmu, "wrong step", {"dt": 0.2}, callbacks=capture.callbacks)
    try:
        slave.doStep(0.0, 0.2)                                     # the step it was set to
        with pytest.raises(FMICallException) as caught:
            slave.doStep(0.2, 0.1)
        assert caught.value.status == FMI_ERROR
        messages = [message for _, status, _, message in capture.errors() if status == FMI_ERROR]
        assert any("communicationStepSize = 0.1 s" in m and "dt = 0.2 s" in m for m in messages), messages
    finally:
        slave.freeInstance()
