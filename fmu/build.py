"""Build the three flexsat FMUs: ``python -m fmu build --out DIR``.

Each FMU is built with pythonfmu's `FmuBuilder.build_FMU` from a staged copy
of its slave script and carries everything it needs to run, in
``resources/``:

- the entry module pythonfmu loads, named ``<stem>__<tag>`` (e.g.
  ``flexsat_plant__plant_1a2b3c4d5e``), and the model ``<stem>_model__<tag>``
  (see `fmu/slaves/flexsat_plant.py` for why the two are separate),
- the shared helper ``flexsat_fmu_support__<tag>``,
- the project packages it uses, renamed ``statespace__<tag>`` and
  ``controllers__<tag>``; their relative imports work unchanged, and their
  absolute imports of each other (``from statespace.validation import ...``
  in ``controllers``) are rewritten to the renamed packages (`rewrite_imports`),
- ``requirements.txt`` (numpy, scipy, control: the importer's Python must
  have them; ``pythonfmu deploy`` installs them).

``<tag>`` is the FMU's short name and a hash of all the source code the
FMUs carry (``plant_1a2b3c4d5e``).  pythonfmu imports FMU code by module
name through ``sys.modules``, so in one process two FMUs whose modules share
a name run the first one's code.  With the tag, each FMU runs its own copy
of the project code; instances of one FMU share modules that are identical
by construction; FMUs built from different sources cannot collide; and no
FMU ever picks up the repository's own ``statespace`` (or the reverse), even
in a process that imported it.  (Sharing one copy between the three FMUs
would work while all their extraction folders exist, but a package loaded
from a folder that was since deleted -- ``simulate_fmu`` deletes its folder
when done -- cannot import its remaining submodules.)  Every slave imports
all the project code it uses when its module is first imported, so later
instances need no files from any earlier extraction folder.

The binary: pythonfmu reports every Python exception as fmi2Fatal and has
no way to return fmi2Error.  Each FMU's binary is therefore the small status
shim compiled from ``fmu/shim/status_shim.c`` (needs a C compiler: ``$CC``
or ``cc``), which loads the unmodified pythonfmu binary shipped beside it
(``binaries/<platform>/pythonfmu-export.so``) and returns fmi2Error for a
call during which the slave logged an error.  The shim is built for the
build machine's platform only; other platforms' pythonfmu binaries are left
out, so an FMU never claims a platform whose status semantics differ.

pythonfmu version: the slaves compensate for the reference counting of
pythonfmu 0.7.0's binary (see fmu/slaves/flexsat_plant.py), which every FMU
carries; the build refuses any other version (`SUPPORTED_PYTHONFMU`).

Writing: every FMU is built in a private staging folder and moved into
``out`` in one `os.replace` of a file with a unique temporary name in the
same folder, removed if anything fails.  So an FMU in ``out`` is always
complete, and two builds into the same folder at once do not collide
(each file is the complete result of one of them).
"""

__all__ = ["build_fmus", "FMUS", "source_tag", "SUPPORTED_PYTHONFMU"]

import ast
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
SLAVES = HERE / "slaves"
SHIM_SOURCE = HERE / "shim" / "status_shim.c"
INNER_LIBRARY = "pythonfmu-export"
SUPPORT = "flexsat_fmu_support"

#: FMU file stem -> (entry script, modelIdentifier, project packages carried,
#: canHandleVariableCommunicationStepSize); the model is ``<stem>_model.py`` beside the entry
FMUS = {
    "flexsat_plant": ("flexsat_plant.py", "FlexsatPlant", ("statespace",), True),
    "flexsat_controller": ("flexsat_controller.py", "FlexsatController", ("statespace", "controllers"), False),
    "flexsat_thruster": ("flexsat_thruster.py", "FlexsatThruster", ("statespace", "controllers"), False),
}

REQUIREMENTS = "numpy>=1.26\nscipy>=1.11\ncontrol>=0.10.1\n"

#: the pythonfmu whose binary the slaves' reference-count compensation is written for
SUPPORTED_PYTHONFMU = "0.7.0"


class BuildError(RuntimeError):
    """A build step failed (message fit for one line)."""


def _package_files(package):
    root = REPO / package
    return sorted(p for p in root.rglob("*.py") if "__pycache__" not in p.parts)


def source_tag():
    """Hash (10 hex digits) of every source file an FMU carries: the module-name tag."""
    digest = hashlib.sha256()
    files = [SHIM_SOURCE, SLAVES / f"{SUPPORT}.py"]
    for stem, (script, *_) in FMUS.items():
        files += [SLAVES / script, SLAVES / f"{stem}_model.py"]
    for package in ("statespace", "controllers"):
        files += _package_files(package)
    for path in files:
        digest.update(str(path.relative_to(REPO)).encode())
        digest.update(path.read_bytes())
    import pythonfmu
    digest.update(pythonfmu.__version__.encode())
    return digest.hexdigest()[:10]


def _platform():
    import pythonfmu.osutil as osutil
    return osutil.get_platform(), osutil.get_lib_extension()


def compile_shim(dest, compiler=None):
    """Compile the status shim to `dest` (a shared library); raise BuildError without a compiler."""
    import fmpy
    headers = Path(fmpy.__file__).parent / "c-code"
    platform, extension = _platform()
    if platform == "win64":
        raise BuildError("the status shim is built with a POSIX C compiler; building FMUs on Windows "
                         "is not supported")
    compiler = compiler or os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if not compiler:
        raise BuildError("no C compiler found (set CC): it is needed to build the FMUs' status shim")
    command = [compiler, "-std=c99", "-O2", "-Wall", "-fPIC", "-shared", "-pthread", "-fvisibility=hidden",
               f"-I{headers}", f'-DINNER_LIBRARY="{INNER_LIBRARY}.{extension}"', str(SHIM_SOURCE),
               "-o", str(dest)]
    if platform.startswith("linux"):
        command.append("-ldl")
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise BuildError(f"compiling the status shim failed: {result.stderr.strip() or result.stdout.strip()}")
    return Path(dest)


def rewrite_imports(source, packages, tag, where="<source>"):
    """`source` with every absolute ``from <package>... import`` of `packages` renamed ``<package>__<tag>``.

    Only real import statements are touched (found with `ast`, so text in
    docstrings stays as it is).  ``import <package>`` statements cannot be
    renamed without changing the names the code uses: they raise BuildError.
    """
    lines = source.splitlines(keepends=True)
    for node in ast.walk(ast.parse(source, filename=where)):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] in packages:
                    raise BuildError(f"{where}:{node.lineno}: 'import {alias.name}' cannot be bundled; use "
                                     f"'from {alias.name} import ...' or a relative import")
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module \
                and node.module.split(".")[0] in packages:
            line = lines[node.lineno - 1]
            top = node.module.split(".")[0]
            head, keyword, rest = line[:node.col_offset], line[node.col_offset:node.col_offset + 4], \
                line[node.col_offset + 4:]
            if keyword != "from" or not rest.lstrip().startswith(top):
                raise BuildError(f"{where}:{node.lineno}: cannot rewrite the import of {node.module}")
            spaces = rest[:len(rest) - len(rest.lstrip())]
            lines[node.lineno - 1] = f"{head}from{spaces}{top}__{tag}{rest.lstrip()[len(top):]}"
    return "".join(lines)


def _copy_package(package, target, packages, tag):
    for path in _package_files(package):
        destination = target / path.relative_to(REPO / package)
        destination.parent.mkdir(parents=True, exist_ok=True)
        text = path.read_text(encoding="utf-8")
        destination.write_text(rewrite_imports(text, packages, tag, str(path.relative_to(REPO))),
                               encoding="utf-8")


def _stage(staging, stem, tag):
    """Copy the entry, the model, the helper and the packages into `staging` under tagged names."""
    script, _, packages, _ = FMUS[stem]
    folder = staging / stem
    folder.mkdir()
    slave = folder / f"{stem}__{tag}.py"
    shutil.copy2(SLAVES / script, slave)
    files = [folder / f"{stem}_model__{tag}.py", folder / f"{SUPPORT}__{tag}.py"]
    shutil.copy2(SLAVES / f"{stem}_model.py", files[0])
    shutil.copy2(SLAVES / f"{SUPPORT}.py", files[1])
    for package in packages:
        target = folder / f"{package}__{tag}"
        _copy_package(package, target, packages, tag)
        files.append(target)
    requirements = folder / "requirements.txt"
    requirements.write_text(REQUIREMENTS)
    files.append(requirements)
    return slave, files


def _temporary_beside(path):
    """A new empty file with a unique name in the folder of `path` (for an atomic os.replace onto it)."""
    handle, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(handle)
    return Path(name)


def _install_shim(built, dest, model_identifier, shim):
    """Write `dest` from the FMU `built`: the shim becomes the binary, pythonfmu's binary moves beside it.

    Written to a unique temporary file beside `dest`, then moved onto it in
    one step; the temporary file is removed if anything fails.
    """
    platform, extension = _platform()
    binary = f"binaries/{platform}/{model_identifier}.{extension}"
    rewritten = _temporary_beside(dest)
    try:
        with zipfile.ZipFile(built) as source, zipfile.ZipFile(rewritten, "w", zipfile.ZIP_DEFLATED) as target:
            names = source.namelist()
            if binary not in names:
                raise BuildError(f"pythonfmu wrote no {binary} into {built.name} (platform {platform})")
            for item in source.infolist():
                if item.filename.startswith("binaries/"):
                    continue
                target.writestr(item, source.read(item.filename))
            target.writestr(f"binaries/{platform}/{INNER_LIBRARY}.{extension}", source.read(binary))
            target.write(shim, binary)
        os.chmod(rewritten, 0o644)
        os.replace(rewritten, dest)
    except BaseException:
        rewritten.unlink(missing_ok=True)
        raise
    return dest


def _pythonfmu_usable():
    """True if the pythonfmu imported in this process is an installed one (it has its binaries).

    pythonfmu FMUs carry a copy of the pythonfmu package in ``resources/``,
    and pythonfmu puts that folder first on sys.path: in a process that
    loaded such an FMU before importing pythonfmu itself, ``pythonfmu`` is
    the FMU's copy, which has no binaries to build with.
    """
    import pythonfmu
    return (Path(pythonfmu.__file__).parent / "resources" / "binaries").is_dir()


def _build_in_subprocess(out, compiler):
    command = [sys.executable, "-m", "fmu", "build", "--out", str(out)]
    if compiler:
        command += ["--cc", compiler]
    result = subprocess.run(command, cwd=REPO, capture_output=True, text=True)
    if result.returncode != 0:
        raise BuildError(result.stderr.strip().splitlines()[-1] if result.stderr.strip() else
                         f"python -m fmu build failed with status {result.returncode}")
    return {Path(line).stem: Path(line) for line in result.stdout.split()}


def build_fmus(out, compiler=None):
    """Build flexsat_plant.fmu, flexsat_controller.fmu and flexsat_thruster.fmu into `out`.

    Parameters
    ----------
    out : str or Path
        Output folder (created).
    compiler : str, optional
        C compiler for the status shim (default ``$CC``, else ``cc``).

    Returns
    -------
    dict
        FMU stem -> path of the written ``.fmu``.

    Notes
    -----
    In a process where ``pythonfmu`` was imported from an FMU's resources
    (see `_pythonfmu_usable`) the build runs in a fresh ``python -m fmu
    build`` process.
    """
    if not _pythonfmu_usable():
        return _build_in_subprocess(out, compiler)
    import pythonfmu
    if pythonfmu.__version__ != SUPPORTED_PYTHONFMU:
        raise BuildError(f"pythonfmu {pythonfmu.__version__} is installed; the FMUs are written for pythonfmu "
                         f"{SUPPORTED_PYTHONFMU}, whose binary they carry and whose reference counting the "
                         f"slaves compensate: pip install pythonfmu=={SUPPORTED_PYTHONFMU}")
    from pythonfmu.builder import FmuBuilder

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    digest = source_tag()
    written = {}
    saved_path = list(sys.path)
    saved_modules = set(sys.modules)
    try:
        with tempfile.TemporaryDirectory(prefix="flexsat_fmu_build_") as tmp:
            staging = Path(tmp)
            shim = compile_shim(staging / "status_shim.so", compiler)
            for stem, (_, model_identifier, _, variable_step) in FMUS.items():
                tag = f"{stem.partition('_')[2]}_{digest}"
                slave, files = _stage(staging, stem, tag)
                built = FmuBuilder.build_FMU(
                    slave, dest=staging / f"{stem}.fmu", project_files=files,
                    canGetAndSetFMUstate=True, canSerializeFMUstate=True,
                    canHandleVariableCommunicationStepSize=variable_step)
                written[stem] = _install_shim(Path(built), out / f"{stem}.fmu", model_identifier, shim)
    finally:
        # the builder imports the staged modules and leaves their folder on sys.path
        sys.path[:] = saved_path
        for name in set(sys.modules) - saved_modules:
            if f"_{digest}" in name:
                del sys.modules[name]
    return written
