"""Helpers shared by the scenario scripts: one-line option errors, strict JSON, opening figures."""

import argparse
import json
import math
import subprocess
import sys


class OneLineParser(argparse.ArgumentParser):
    """argparse that reports a bad option in one line on stderr, exit status 2."""

    def error(self, message):
        print(f"error: {message}", file=sys.stderr)
        sys.exit(2)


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
