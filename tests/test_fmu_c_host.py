"""The pythonfmu FMUs in a C importer without Python (fmu/shim/python_host.c).

The status shim starts the Python the FMU was built with, from the record
in its resources (fmu/shim/status_shim.c, "Python runtime";
`fmu.build.python_runtime_record`).  Checked here:

- the plant FMU in the C host (no libpython mapped before fmi2Instantiate)
  against the same FMU run by fmpy in this process, 300 steps of switching
  inputs, every output: to 1e-12 of each output's largest magnitude.  A
  consistency check (both run the same slave code);
- an independent check: with the booms 1e8 times stiffer the attitude under
  a constant torque T is the rigid body's 0.5 T/J t^2, J the closed-form
  inertia of hub, booms and tip masses, to 1e-6; the residual is the
  elastic part, which falls as 1/EI (100 times from 1e6 to 1e8 times EI);
- the controller and thruster FMUs in the C host, against fmpy to 1e-12;
- the importer's PYTHONHOME and PYTHONPATH (here: of no Python) neither stop
  the shim nor are changed for the importer;
- where the recorded runtime is gone (libpython, the record, its standard
  library, its site-packages) or the record is garbage: fmi2Instantiate
  returns NULL, the process survives, and the logged message names the
  path and what to install or rebuild;
- the record describes the Python that built the FMU, and it is part of the
  GUID; the shim compiles warning-free under -Wall -Wextra -pedantic.
- under valgrind (slow): the plant run, a bad parameter's fmi2Error and the
  broken runtimes give no error and no definite leak in the shim's or the
  host's own frames (CPython's, numpy's and scipy's are filtered and counted).
"""

import math
import os
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

from conftest import REPO, missing_tool, require_tool

HOST_SOURCE = REPO / "fmu" / "shim" / "python_host.c"
SHIM_SOURCE = REPO / "fmu" / "shim" / "status_shim.c"
RECORD = "flexsat_python_runtime.txt"
CC = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
STRICT = ["-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic", "-Werror"]
PYTHON = f"{sys.version_info[0]}.{sys.version_info[1]}"
DT = 0.1
STEPS = 300
#: the importer's own Python variables, which the FMU's Python must not take
FOREIGN_ENVIRONMENT = {"PYTHONHOME": "/nonexistent/other-python", "PYTHONPATH": "/nonexistent/other-site-packages"}


def fmi_headers():
    import fmpy
    return Path(fmpy.__file__).parent / "c-code"


@pytest.fixture(scope="module")
def host(tmp_path_factory):
    if CC is None:
        missing_tool("no C compiler (cc): the C host is compiled by the test")
    exe = tmp_path_factory.mktemp("python_host") / "python_host"
    result = subprocess.run([CC, *STRICT, f"-I{fmi_headers()}", "-o", str(exe), str(HOST_SOURCE), "-ldl"],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    return exe


@pytest.fixture(scope="module")
def extracted(fmu_dir, tmp_path_factory):
    """role -> the extracted FMU folder."""
    root = tmp_path_factory.mktemp("c_host_fmus")
    folders = {}
    for role in ("plant", "controller", "thruster"):
        folders[role] = root / role
        with zipfile.ZipFile(fmu_dir / f"flexsat_{role}.fmu") as archive:
            archive.extractall(folders[role])
    return folders


def description(folder):
    from fmpy import read_model_description
    return read_model_description(str(folder / "modelDescription.xml"))


def binary(folder):
    md = description(folder)
    return folder / "binaries" / "linux64" / f"{md.coSimulation.modelIdentifier}.so"


def run_host(host, folder, parameters=None, inputs=None, switch=0, outputs=(), steps=STEPS, environment=None,
             wrapper=(), timeout=120):
    """Run the C host on the FMU in `folder`; (exit status, parsed output, raw stdout, stderr).

    `parameters`, `inputs`: name -> value; `outputs`: names.  The host
    process gets no Python from its environment: no LD_PRELOAD, and
    PYTHONHOME / PYTHONPATH only as `environment` gives them.  `wrapper`: a
    command the host runs under (valgrind and its options).
    """
    md = description(folder)
    vr = {v.name: v.valueReference for v in md.modelVariables}

    def pairs(values):
        return ",".join(f"{vr[name]}={value!r}" for name, value in values.items()) if values else "-"

    env = {k: v for k, v in os.environ.items() if k not in ("LD_PRELOAD", "PYTHONHOME", "PYTHONPATH")}
    env.update(environment or {})
    command = [*wrapper, str(host), str(binary(folder)), (folder / "resources").as_uri(), md.guid, str(steps), repr(DT),
               pairs(parameters), pairs(inputs), str(switch), ",".join(str(vr[name]) for name in outputs) or "-"]
    result = subprocess.run(command, capture_output=True, text=True, env=env, timeout=timeout, cwd=folder.parent)
    parsed = {"python_in_process": [], "environment": {}, "log": [], "y": []}
    for line in result.stdout.splitlines():
        key, _, rest = line.partition(" ")
        if key == "python_in_process":
            parsed[key].append(int(rest))
        elif key == "environment":
            name, _, value = rest.partition(" ")
            parsed[key][name] = value
        elif key == "log":
            parsed[key].append(rest)
        elif key == "y":
            parsed[key].append([float(x) for x in rest.split()[2:]])
    return result.returncode, parsed, result.stdout, result.stderr


def run_fmpy(fmu_path, parameters=None, inputs=None, switch=0, outputs=(), steps=STEPS):
    """The same run as `run_host`, in this process with fmpy: the outputs after every step."""
    from fmu.master import instantiate, open_fmu
    fmu = open_fmu(fmu_path)
    try:
        slave = instantiate(fmu, "fmpy_run", parameters=parameters)
        in_vr = [fmu.vr(name) for name in (inputs or {})]
        out_vr = [fmu.vr(name) for name in outputs]
        rows = []
        for k in range(steps):
            flip = switch > 0 and (k // switch) % 2 == 1
            if in_vr:
                slave.setReal(in_vr, [-v if flip else v for v in inputs.values()])
            slave.doStep(k * DT, DT)
            rows.append(list(slave.getReal(out_vr)))
        slave.terminate()
        slave.freeInstance()
    finally:
        fmu.close()
    return rows


def worst_relative_difference(a, b):
    """The largest |a - b| of each column over that column's largest |value|, over all columns."""
    assert len(a) == len(b) and a
    worst = 0.0
    for column in range(len(a[0])):
        scale = max(max(abs(row[column]) for row in a), 1e-300)
        worst = max(worst, max(abs(x[column] - y[column]) for x, y in zip(a, b)) / scale)
    return worst


def assert_ran_without_python_until_instantiate(code, parsed, stdout, stderr):
    assert code == 0, (stdout, stderr)
    assert parsed["python_in_process"] == [0, 1], stdout           # the shim brought libpython
    assert parsed["log"] == [], parsed["log"]


PLANT_INPUTS = {"torque": 1e-3, "force": 5e-4, "thruster": 2e-3}
PLANT_OUTPUTS = ("attitude", "rate", "translation", "tip_deflection_1", "tip_deflection_2", "root_moment_1",
                 "root_moment_2")


def test_plant_in_a_c_host_matches_fmpy(host, extracted, fmu_dir):
    code, parsed, stdout, stderr = run_host(host, extracted["plant"], inputs=PLANT_INPUTS, switch=50,
                                            outputs=PLANT_OUTPUTS, environment=FOREIGN_ENVIRONMENT)
    assert_ran_without_python_until_instantiate(code, parsed, stdout, stderr)
    assert parsed["environment"] == FOREIGN_ENVIRONMENT                 # restored once Python started
    c_rows = parsed["y"]
    assert len(c_rows) == STEPS and all(math.isfinite(x) for row in c_rows for x in row)
    fmpy_rows = run_fmpy(fmu_dir / "flexsat_plant.fmu", inputs=PLANT_INPUTS, switch=50, outputs=PLANT_OUTPUTS)
    assert worst_relative_difference(c_rows, fmpy_rows) <= 1e-12
    assert max(abs(row[0]) for row in c_rows) > 1e-6                    # the inputs moved the plant


def rigid_body_attitude_error(host, folder, stiffening):
    md = description(folder)
    start = {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter"}
    r, length = start["body_radius"], start["boom_length"]
    inertia = (start["body_inertia"] + 2 * start["boom_mass_per_length"] * ((r + length) ** 3 - r ** 3) / 3
               + 2 * start["tip_mass"] * (r + length) ** 2)
    torque = 1e-3
    code, parsed, stdout, stderr = run_host(
        host, folder, parameters={"boom_bending_stiffness": start["boom_bending_stiffness"] * stiffening},
        inputs={"torque": torque}, outputs=("attitude",))
    assert_ran_without_python_until_instantiate(code, parsed, stdout, stderr)
    rigid = [0.5 * torque / inertia * ((k + 1) * DT) ** 2 for k in range(STEPS)]
    return max(abs(row[0] - exact) for row, exact in zip(parsed["y"], rigid)) / rigid[-1]


def test_plant_in_a_c_host_tends_to_the_rigid_body(host, extracted):
    stiff = rigid_body_attitude_error(host, extracted["plant"], 1e8)
    softer = rigid_body_attitude_error(host, extracted["plant"], 1e6)
    assert stiff < 1e-6, stiff
    assert 50 < softer / stiff < 200, (softer, stiff)                  # the elastic part, ~1/EI


@pytest.mark.parametrize("role, inputs, outputs", [
    ("controller", {"attitude": 1e-3, "attitude_reference": 2e-4}, ("torque",)),
    ("thruster", {"torque_command": 1e-4}, ("thruster", "torque")),
])
def test_controller_and_thruster_in_a_c_host_match_fmpy(host, extracted, fmu_dir, role, inputs, outputs):
    code, parsed, stdout, stderr = run_host(host, extracted[role], inputs=inputs, switch=30, outputs=outputs,
                                            steps=100)
    assert_ran_without_python_until_instantiate(code, parsed, stdout, stderr)
    assert parsed["environment"] == {"PYTHONHOME": "(unset)", "PYTHONPATH": "(unset)"}
    fmpy_rows = run_fmpy(fmu_dir / f"flexsat_{role}.fmu", inputs=inputs, switch=30, outputs=outputs, steps=100)
    assert worst_relative_difference(parsed["y"], fmpy_rows) <= 1e-12
    assert any(row[0] != 0 for row in parsed["y"]), parsed["y"][:3]


def read_record(folder):
    return (folder / "resources" / RECORD).read_text(encoding="utf-8")


def replace_line(folder, key, value):
    lines = read_record(folder).splitlines()
    index = next(i for i, line in enumerate(lines) if line.startswith(f"{key} "))
    lines[index] = f"{key} {value}"
    (folder / "resources" / RECORD).write_text("\n".join(lines) + "\n", encoding="utf-8")


def break_library(folder):
    gone = folder.parent / "gone" / Path(sysconfig.get_config_var("INSTSONAME")).name
    replace_line(folder, "library", gone)
    return [f"{gone.name} not found at {gone}", f"install Python {PYTHON} with a shared libpython",
            "python -m fmu build", str(folder / "resources" / RECORD)]


def remove_record(folder):
    (folder / "resources" / RECORD).unlink()
    return [str(folder / "resources" / RECORD), "cannot be read", "No such file", "python -m fmu build"]


def garble_record(folder):
    (folder / "resources" / RECORD).write_text("libpython somewhere\n", encoding="utf-8")
    return [str(folder / "resources" / RECORD), "is not valid", "line 1", "format flexsat-python-runtime 1",
            "python -m fmu build"]


def break_stdlib(folder):
    gone = folder.parent / "no-stdlib"
    replace_line(folder, "stdlib", gone)
    return [f"no {gone}/os.py", f"install Python {PYTHON} there", "python -m fmu build"]


def break_site_packages(folder):
    gone = folder.parent / "no-venv" / "site-packages"
    replace_line(folder, "path", gone)
    return [f"path entry {gone}", "is not a folder", "pip install numpy scipy control", "python -m fmu build"]


def link_to_a_non_python_library(folder):
    libc = next(Path(p) for p in ("/lib/x86_64-linux-gnu/libc.so.6", "/usr/lib/x86_64-linux-gnu/libc.so.6",
                                  "/lib64/libc.so.6", "/usr/lib64/libc.so.6") if Path(p).is_file())
    replace_line(folder, "library", libc)
    return [f"{libc} (recorded in", "is not a Python runtime", "lacks Py_InitializeEx"]


@pytest.mark.parametrize("damage", [break_library, remove_record, garble_record, break_stdlib,
                                    break_site_packages, link_to_a_non_python_library])
def test_without_the_recorded_runtime_instantiate_fails_with_a_message(host, extracted, tmp_path, damage):
    folder = tmp_path / "plant"
    shutil.copytree(extracted["plant"], folder)
    expected = damage(folder)
    code, parsed, stdout, stderr = run_host(host, folder, inputs={"torque": 1e-3}, outputs=("attitude",), steps=1)
    assert code == 2 and "instantiate NULL" in stdout, (code, stdout, stderr)   # NULL, and the host lives on
    assert len(parsed["log"]) == 1, parsed["log"]
    status, category, message = parsed["log"][0].split(" ", 2)
    assert (status, category) == ("3", "logStatusError")
    for text in expected:
        assert text in message, (text, message)
    assert parsed["python_in_process"] == [0, 0]                        # no libpython was loaded


def test_the_record_names_the_building_python_and_counts_in_the_guid(extracted):
    from fmu.build import fingerprint_guid
    records = {role: read_record(folder) for role, folder in extracted.items()}
    assert len(set(records.values())) == 1
    fields = {}
    for line in records["plant"].splitlines():
        if line and not line.startswith("#"):
            key, _, value = line.partition(" ")
            fields.setdefault(key, []).append(value)
    assert fields["format"] == ["flexsat-python-runtime 1"]
    assert fields["version"] == [PYTHON]
    library = Path(fields["library"][0])
    assert library.is_file() and library.name == sysconfig.get_config_var("INSTSONAME")
    assert fields["home"] == [sys.base_prefix] and fields["stdlib"] == [sysconfig.get_path("stdlib")]
    assert sysconfig.get_path("purelib") in fields["path"]              # the venv's numpy, scipy, control

    folder = extracted["plant"]
    text = (folder / "modelDescription.xml").read_text(encoding="utf-8")
    guid = description(folder).guid
    inputs = [(p.relative_to(folder).as_posix(), p.read_bytes()) for p in sorted(folder.rglob("*"))
              if p.is_file() and p.parts[len(folder.parts)] != "binaries" and p.name != "modelDescription.xml"]
    inner = next(folder.glob("binaries/*/pythonfmu-export.so"))
    inputs += [(inner.relative_to(folder).as_posix(), inner.read_bytes()),
               (str(SHIM_SOURCE.relative_to(REPO)), SHIM_SOURCE.read_bytes())]
    assert fingerprint_guid(text, inputs) == guid
    other = [(n, d.replace(b"home ", b"home /elsewhere") if n.endswith(RECORD) else d) for n, d in inputs]
    assert fingerprint_guid(text, other) != guid


def test_the_shim_compiles_warning_free(tmp_path):
    if CC is None:
        missing_tool("no C compiler (cc)")
    result = subprocess.run([CC, *STRICT, "-fPIC", "-shared", "-pthread", f"-I{fmi_headers()}",
                             '-DINNER_LIBRARY="pythonfmu-export.so"', str(SHIM_SOURCE), "-o",
                             str(tmp_path / "shim.so"), "-ldl"], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


# -- the shim under valgrind ---------------------------------------------------------------------

#: the C runtime: a frame here is the callee of whoever called it (malloc, free, memcpy, strlen, dlopen,
#: operator new), so it is looked through to the code that called it
C_RUNTIME = ("vgpreload_", "libc.so", "libc-", "libdl.so", "libpthread.so", "libstdc++.so", "libgcc_s.so")
DYNAMIC_LOADER = ("ld-linux", "ld64.so", "ld-2.")
#: error kinds of valgrind's memcheck that are a wrong access or a wrong free (not a leak)
MEMCHECK_ERRORS = ("InvalidRead", "InvalidWrite", "InvalidFree", "MismatchedFree", "Overlap", "UninitCondition",
                   "UninitValue", "SyscallParam", "ClientCheck", "InvalidJump", "InvalidMemPool", "FishyValue")


def valgrind_python_suppressions():
    """CPython's valgrind-python.supp, where this Python ships one (CPython installs none by default)."""
    candidates = [Path(sys.base_prefix) / "lib" / f"python{PYTHON}" / "valgrind-python.supp",
                  Path(sys.base_prefix) / "share" / "doc" / f"python{PYTHON}" / "valgrind-python.supp",
                  Path("/usr/share/doc") / f"python{PYTHON}" / "valgrind-python.supp",
                  Path(sys.base_prefix) / "Misc" / "valgrind-python.supp"]
    return [p for p in candidates if p.is_file()][:1]


def valgrind_wrapper(xml_file):
    command = [require_tool("valgrind"), "--xml=yes", f"--xml-file={xml_file}", "--leak-check=full",
               "--show-leak-kinds=definite", "--num-callers=50"]
    return command + [f"--suppressions={p}" for p in valgrind_python_suppressions()]


def frames(stack):
    return [(os.path.realpath(f.findtext("obj") or "?"), f.findtext("fn") or "?") for f in stack.findall("frame")]


def responsible_frame(kind, stack_frames):
    """The frame whose code an error or leak belongs to: the innermost one outside the C runtime.

    A leak whose block the dynamic loader itself allocated (its scope and path tables, kept for every
    library loaded for good) is the loader's, whoever called dlopen; None for it.
    """
    rest = list(stack_frames)
    if kind.startswith("Leak_"):
        while rest and Path(rest[0][0]).name.startswith("vgpreload_"):
            rest.pop(0)                                          # the allocator valgrind replaced
        if rest and Path(rest[0][0]).name.startswith(DYNAMIC_LOADER):
            return None
    for obj, fn in rest:
        name = Path(obj).name
        if not name.startswith(C_RUNTIME) and not name.startswith(DYNAMIC_LOADER):
            return obj, fn
    return None


def valgrind_findings(xml_file, ours):
    """valgrind's XML report -> (errors and definite leaks in `ours`, other errors, other definite leaks, seen).

    `ours`: the real paths of the objects counted as ours (the shim's .so, python_host).  A finding is ours
    when its responsible frame (`responsible_frame`) is in one of them.  Each finding: (kind, what, top
    frames as "object:function").  `seen`: how many of the reports have a frame of `ours` anywhere in
    their stack (the paths matched: for a run that started Python, CPython's reports do).
    """
    import xml.etree.ElementTree as ET
    root = ET.parse(xml_file).getroot()
    assert [s.findtext("state") for s in root.iter("status")][-1] == "FINISHED", xml_file
    mine, other_errors, other_leaks, seen = [], [], [], 0
    for error in root.iter("error"):
        kind = error.findtext("kind")
        if kind not in MEMCHECK_ERRORS and kind != "Leak_DefinitelyLost":
            continue
        stack = frames(error.find("stack"))
        what = error.findtext("xwhat/text") or error.findtext("what")
        finding = (kind, what, [f"{Path(obj).name}:{fn}" for obj, fn in stack[:8]])
        frame = responsible_frame(kind, stack)
        seen += any(obj in ours for obj, _ in stack)
        if frame is not None and frame[0] in ours:
            mine.append(finding)
        elif kind.startswith("Leak_"):
            other_leaks.append(finding)
        else:
            other_errors.append(finding)
    return mine, other_errors, other_leaks, seen


def test_the_filter_tells_our_frames_from_cpythons(tmp_path):
    """The classifier of `valgrind_findings` on a made-up report: what is ours and what is not."""
    shim, host = "/fmu/binaries/linux64/FlexsatPlant.so", "/tmp/python_host"
    frame = "<frame><obj>{}</obj><fn>{}</fn></frame>".format
    stacks = {
        "InvalidRead": [frame(shim, "fmi2DoStep"), frame(host, "main")],                       # ours
        "Overlap": [frame("/vg/vgpreload_memcheck-amd64-linux.so", "memcpy"), frame(shim, "copy")],  # ours
        "UninitValue": [frame("/py/libpython3.11.so.1.0", "Py_INCREF"), frame(shim, "fmi2Instantiate"),
                        frame(host, "main")],                                                  # CPython's
        "Leak_DefinitelyLost": [frame("/vg/vgpreload_memcheck-amd64-linux.so", "malloc"),
                                frame("/lib/ld-linux-x86-64.so.2", "resize_scopes"),
                                frame("/lib/libc.so.6", "dlopen"), frame(shim, "load")],       # the loader's
    }
    leak = [frame("/vg/vgpreload_memcheck-amd64-linux.so", "malloc"), frame("/lib/libc.so.6", "strdup"),
            frame(host, "main")]                                                               # ours
    body = "".join(f"<error><kind>{kind}</kind><what>w</what><stack>{''.join(s)}</stack></error>"
                   for kind, s in [*stacks.items(), ("Leak_DefinitelyLost", leak)])
    report = tmp_path / "report.xml"
    report.write_text(f"<valgrindoutput><status><state>FINISHED</state></status>{body}</valgrindoutput>")
    mine, other_errors, other_leaks, seen = valgrind_findings(report, {shim, host})
    assert [m[0] for m in mine] == ["InvalidRead", "Overlap", "Leak_DefinitelyLost"]
    assert [e[0] for e in other_errors] == ["UninitValue"] and len(other_leaks) == 1 and seen == 5


@pytest.mark.slow
def test_the_shim_runs_clean_under_valgrind(host, extracted, tmp_path):
    """The shim and the C host under valgrind's memcheck, without Python in the host process.

    Runs: the plant, instantiate (the shim starts Python), 30 steps of switching inputs with outputs
    read, terminate, free; a bad parameter (negative boom stiffness), whose
    fmi2ExitInitializationMode the shim turns into fmi2Error, then fmi2FreeInstance; and each broken
    runtime record of `test_without_the_recorded_runtime_instantiate_fails_with_a_message`, where
    fmi2Instantiate returns NULL.  (python_host makes no FMU-state calls; test_fmu_robustness.py checks
    those in fmpy.)  PYTHONMALLOC=malloc, so that CPython's allocator does not hide its blocks from
    valgrind; CPython's valgrind-python.supp is used where this Python ships one (pyenv's does not).

    Fails on any invalid read or write, use of an uninitialised value, invalid or mismatched free,
    overlapping copy (...) and any definitely lost block whose responsible frame is in the shim's .so or
    in python_host: the innermost frame outside the C runtime (malloc, free, memcpy, strlen and dlopen
    are looked through to their caller; a block the dynamic loader allocated for its own tables is the
    loader's).  The filter is needed because embedding CPython 3.11, numpy and scipy makes valgrind
    report errors in their own code (uninitialised digits of _PyLong_New read by maybe_small_long;
    ld.so's strncmp reading past a string while loading extension modules; blocks scipy's modules
    lose at import), and every one of those has the shim's fmi2Instantiate at the bottom of its stack,
    since the shim started Python: "has a frame of the shim anywhere" would blame the shim for
    CPython's errors.  Their number is reported, not checked.
    """
    cases = {"plant": dict(inputs=PLANT_INPUTS, switch=10, outputs=PLANT_OUTPUTS, steps=30),
             "bad_parameter": dict(parameters={"boom_bending_stiffness": -1.0}, inputs={"torque": 1e-3},
                                   outputs=("attitude",), steps=30)}
    folders = {name: extracted["plant"] for name in cases}
    for damage in (break_library, remove_record, garble_record, break_stdlib, break_site_packages,
                   link_to_a_non_python_library):
        folder = tmp_path / damage.__name__ / "plant"
        shutil.copytree(extracted["plant"], folder)
        damage(folder)
        folders[damage.__name__] = folder
        cases[damage.__name__] = dict(inputs={"torque": 1e-3}, outputs=("attitude",), steps=1)

    def run(name):
        xml_file = tmp_path / f"{name}.xml"
        result = run_host(host, folders[name], **cases[name], environment={"PYTHONMALLOC": "malloc"},
                          wrapper=valgrind_wrapper(xml_file), timeout=900)
        return name, result, xml_file

    from concurrent.futures import ThreadPoolExecutor
    with ThreadPoolExecutor(max_workers=2) as pool:                     # the two runs with Python first
        results = list(pool.map(run, cases))

    ours_everywhere, noise = [], {}
    for name, (code, parsed, stdout, stderr), xml_file in results:
        if name == "plant":
            assert code == 0 and len(parsed["y"]) == 30, (code, stdout[-2000:], stderr[-2000:])
            assert parsed["python_in_process"] == [0, 1] and parsed["log"] == [], stdout[-2000:]
        elif name == "bad_parameter":
            assert code == 4 and "freed after status 3" in stdout, (code, stdout[-2000:], stderr[-2000:])
            assert len(parsed["log"]) == 1 and "boom_bending_stiffness" in parsed["log"][0], parsed["log"]
        else:
            assert code == 2 and "instantiate NULL" in stdout, (name, code, stdout, stderr[-2000:])
            assert parsed["python_in_process"] == [0, 0], (name, stdout)
        ours = {os.path.realpath(host), os.path.realpath(binary(folders[name]))}
        mine, other_errors, other_leaks, seen = valgrind_findings(xml_file, ours)
        ours_everywhere += [(name, *finding) for finding in mine]
        if other_errors or other_leaks:
            assert seen > 0, (name, ours)                               # our objects' paths were recognised
        noise[name] = (len(other_errors), len(other_leaks))
    print(f"valgrind: errors and definite leaks in our frames {len(ours_everywhere)}; "
          f"elsewhere (errors, definite leaks) per run: {noise}")
    assert ours_everywhere == [], "\n".join(f"{name}: {kind}: {what}\n    " + " <- ".join(top)
                                            for name, kind, what, top in ours_everywhere)
