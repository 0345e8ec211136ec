"""Helpers shared by the scenario scripts: the main wrapper, option types, the output folder, strict JSON, figures.

Every scenario validates all its options while parsing them (the ``type=``
functions below), before any work, so a bad option is reported by argparse
as ``error: argument --zeta: must be in (0, 1), got 0`` (exit status 2).
What can only fail later -- a satellite the library refuses, an output
folder the system will not create -- raises ValueError (bad input) or
OSError (environment), which `scenario_main` turns into one line on stderr.
"""

import argparse
import functools
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

#: what `scenario_main` returns for an expected failure: bad input, or the environment (disk, permissions)
EXIT_BAD_INPUT = 2
EXIT_ENVIRONMENT = 1
EXIT_INTERRUPTED = 130                          # 128 + SIGINT, as a shell reports it

RUN_EPILOG = ("Every option is checked before any work: a bad one is reported in one line, exit status 2 "
              "(1 when the system refuses, e.g. an unwritable folder).")
OUTPUT_HELP = ("output folder (default: %(default)s); a run replaces its own files there (its figures and "
               "results.json) all at once when it succeeds, and leaves the folder as it was when it fails")


class OneLineParser(argparse.ArgumentParser):
    """argparse that reports a bad option in one line on stderr, exit status 2."""

    def error(self, message):
        print(f"error: {message}", file=sys.stderr)
        sys.exit(EXIT_BAD_INPUT)


def one_line(error):
    """The message of `error` on one line (a multi-line library message would break the one-line contract)."""
    lines = [line.strip() for line in str(error).splitlines() if line.strip()]
    return "; ".join(lines) or type(error).__name__


def scenario_main(main):
    """Wrap a scenario's ``main(argv)``: an expected failure is one line on stderr, never a traceback.

    ValueError means bad input (exit status 2), OSError the environment
    (exit status 1: an unwritable disk, a missing permission), Ctrl-C
    "interrupted" (exit status 130).  Anything else is a bug and keeps its
    traceback.
    """
    @functools.wraps(main)
    def wrapper(argv=None):
        try:
            return main(argv)
        except ValueError as error:
            print(f"error: {one_line(error)}", file=sys.stderr)
            return EXIT_BAD_INPUT
        except OSError as error:
            print(f"error: {one_line(error)}", file=sys.stderr)
            return EXIT_ENVIRONMENT
        except KeyboardInterrupt:              # Ctrl-C: --out is left as it was (OutputFolder)
            print("error: interrupted", file=sys.stderr)
            return EXIT_INTERRUPTED
    return wrapper


# -- option types: each returns the parsed value or raises ArgumentTypeError, which argparse
# -- prints as "argument --name: <message>"

def _interval(low, high, low_open, high_open):
    left = "(" if low_open or low == -math.inf else "["
    right = ")" if high_open or high == math.inf else "]"
    return f"{left}{low:g}, {high:g}{right}"


def real(low=-math.inf, high=math.inf, low_open=False, high_open=False, unit=""):
    """Option type: a finite number in the interval [low, high] (ends excluded with `low_open`, `high_open`).

    NaN and inf are refused whatever the interval: no option has a use for them.
    """
    accepted = _interval(low, high, low_open, high_open) + (f" {unit}" if unit else "")

    def parse(text):
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be a number in {accepted}, got {text!r}") from None
        inside = (low < value if low_open else low <= value) and (value < high if high_open else value <= high)
        if not (math.isfinite(value) and inside):
            raise argparse.ArgumentTypeError(f"must be in {accepted}, got {text}")
        return value
    return parse


def real_list(low, high, low_open=False, high_open=False, most=20):
    """Option type: 1 to `most` comma-separated numbers, each as for `real`."""
    item = real(low, high, low_open, high_open)

    def parse(text):
        # a trailing comma is harmless; an empty value between two others is a typo
        parts = [part.strip() for part in text.strip().removesuffix(",").split(",")]
        if "" in parts:
            raise argparse.ArgumentTypeError(f"has an empty value in {text!r} (comma-separated numbers)")
        if not 1 <= len(parts) <= most:
            raise argparse.ArgumentTypeError(
                f"must be 1 to {most} comma-separated numbers, got {len(parts)} in {text!r}")
        values = []
        for part in parts:
            try:
                values.append(item(part))
            except argparse.ArgumentTypeError as error:
                raise argparse.ArgumentTypeError(f"each value {error}") from None
        return values
    return parse


def count(low, high, what=""):
    """Option type: an integer in [low, high]."""
    accepted = f"an integer in [{low}, {high}]" + (f" ({what})" if what else "")

    def parse(text):
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be {accepted}, got {text!r}") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"must be {accepted}, got {value}")
        return value
    return parse


def simulation_steps(hours, dt):
    """Fixed steps of `dt` seconds in `hours` (rounded: 3 h at 0.1 s is 108000 steps)."""
    return int(round(hours * 3600 / dt))


def duration_hours(dt):
    """Option type: a simulated time in hours that gives 1 to MAX_SIMULATION_STEPS steps of `dt` s."""
    from statespace.limits import MAX_SIMULATION_STEPS
    number = real(0, math.inf, low_open=True, unit="h")

    def parse(text):
        hours = number(text)
        if not 1 <= simulation_steps(hours, dt) <= MAX_SIMULATION_STEPS:
            raise argparse.ArgumentTypeError(
                f"must give 1 to {MAX_SIMULATION_STEPS} steps of {dt:g} s, i.e. be in "
                f"[{dt / 3600:.3g}, {MAX_SIMULATION_STEPS * dt / 3600:.4g}] h, got {text}")
        return hours
    return parse


def satellite_file(text):
    """Option type: the `Satellite` read from a TOML file; the library's ValueError names the file or key."""
    from statespace import Satellite
    from statespace.modes import check_satellite
    try:
        satellite = Satellite.from_toml(text)
        check_satellite(satellite)          # the scenarios take the paper's two-boom satellite
        return satellite
    except ValueError as error:
        raise argparse.ArgumentTypeError(one_line(error)) from None


def output_folder(text):
    """Option type: a folder path that is, or can become, a folder (nothing is created yet).

    An existing file as --out is refused here, so it is never touched; the
    folder is created by `OutputFolder` once every other option is valid.
    """
    if not text:
        raise argparse.ArgumentTypeError("must be a folder path, got ''")
    path = Path(text)
    try:
        missing = _missing_folders(path)
        place = path.parents[len(missing) - 1] if missing else path
        if not place.is_dir():
            where = "" if place == path else f" ({place} is not a folder)"
            raise argparse.ArgumentTypeError(f"{path} is not a folder{where}")
    except OSError as error:
        raise argparse.ArgumentTypeError(f"{path}: cannot be looked up: {error.strerror or error}") from None
    return path


class OutputFolder:
    """The --out folder of one run: filled all at once when the run succeeds, left as it was when it fails.

    ``with OutputFolder(out, owned) as staging:`` creates `out` if need be
    and gives a hidden staging folder inside it, where the run writes
    everything.  On success the previous run's files matching `owned` (glob
    patterns: the scenario's figures and results.json) are deleted, results.json
    first, and the new files moved in, results.json last -- so the folder
    never shows figures of one run beside the results.json of another, and a
    results.json is only there with all its figures.  On failure, Ctrl-C
    included, the staging folder is deleted, and so is every folder this run
    created, so a failed run leaves neither half its output nor an empty
    folder.  Files in `out` that match no pattern are never touched.  Only a
    run killed outright (SIGKILL, power loss) can leave its staging folder,
    ``out/.incomplete-*``, which is then safe to delete.
    """

    def __init__(self, path, owned):
        self.path = Path(path)
        self.owned = tuple(owned)
        self._created = []
        self._staging = None

    def __enter__(self):
        try:
            self._created = _missing_folders(self.path)
            self.path.mkdir(parents=True, exist_ok=True)
            self._staging = Path(tempfile.mkdtemp(prefix=".incomplete-", dir=self.path))
        except OSError as error:
            self._remove_created()
            raise OSError(f"--out {self.path}: cannot write the output folder: "
                          f"{error.strerror or error}") from None
        return self._staging

    def __exit__(self, kind, error, traceback):
        try:
            if kind is None:
                self._commit()
        finally:
            shutil.rmtree(self._staging, ignore_errors=True)
            if kind is not None:
                self._remove_created()
        return False

    def _commit(self):
        results_last = lambda p: (p.name == "results.json", p.name)   # noqa: E731
        old = {p for pattern in self.owned for p in self.path.glob(pattern)
               if p.is_file() or p.is_symlink()}
        for path in sorted(old, key=results_last, reverse=True):
            path.unlink()
        for entry in sorted(self._staging.iterdir(), key=results_last):
            _move_into(entry, self.path / entry.name)

    def _remove_created(self):
        for folder in self._created:           # deepest first; stop at the first that is not empty
            try:
                folder.rmdir()
            except OSError:
                break


def _move_into(entry, target):
    """Move `entry` to `target`; a folder the run rebuilt (closed_loop_fmu's fmus/) is merged file by file,
    replacing the files it wrote again and keeping the user's other files there."""
    if entry.is_dir() and target.is_dir() and not target.is_symlink():
        for child in entry.iterdir():
            _move_into(child, target / child.name)
        entry.rmdir()
        return
    if target.is_dir() and not target.is_symlink():
        shutil.rmtree(target)              # a folder where the run writes a file of that name
    os.replace(entry, target)


def _missing_folders(path):
    """`path` and those of its parents that do not exist yet, deepest first."""
    missing = []
    for place in (path, *path.parents):
        if place.exists() or place.is_symlink():
            break
        missing.append(place)
    return missing


def _strict(value):
    """Non-finite floats become None (JSON null): strict JSON has no Infinity or NaN."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _strict(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_strict(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):
        return _strict(value.item())
    return value


def write_results(path, results):
    """Write `results` as strict JSON (infinite margins and times as null)."""
    path.write_text(json.dumps(_strict(results), indent=2, allow_nan=False))


def open_figures(paths):
    """Open each figure with the desktop's viewer (``--show``)."""
    for path in paths:
        subprocess.Popen(["xdg-open", str(path)])


def save_figure(fig, path):
    """Lay out, save at 120 dpi and close a matplotlib figure; returns `path`."""
    import matplotlib.pyplot as plt
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
