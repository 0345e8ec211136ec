"""What a campaign's table says: a summary, the worst cases, and the figures engineers read first.

- `summarize`: per figure the count, min, max, mean and percentiles; the
  number of failed samples (an error, or a requirement missed) by cause.
- `worst_cases`: the samples with the worst primary figure, their parameters.
- `plot_histograms`, `plot_worst_scatter`, `plot_bode_envelope`.
"""

__all__ = ["summarize", "worst_cases", "plot_histograms", "plot_worst_scatter", "plot_bode_envelope"]

import math

import numpy as np

from .design import quantity_unit
from .evaluations import EVALUATIONS

PERCENTILES = (1, 5, 50, 95, 99)


def _numeric(frame, column):
    values = frame[column]
    if values.dtype == object:
        return None
    return values.astype(float).to_numpy()


def _plain(value):
    """A float for JSON: an infinite margin (no crossover of that kind) as the string "inf"."""
    value = float(value)
    return value if math.isfinite(value) else ("inf" if value > 0 else "-inf")


def summarize(campaign, frame):
    """The summary written to summary.json (plain types only).

    Returns
    -------
    dict
        ``samples``, ``evaluation``, ``figures`` ({figure: {count, min, max, mean,
        p1, p5, p50, p95, p99}} over the samples that have it), ``failures``
        ({"total", "errors", "unstable", one entry per requirement}), the
        requirements and the dispersions as text.  An infinite value (a
        margin without a crossover of its kind) is the string "inf".
    """
    evaluation = EVALUATIONS[campaign.evaluation]
    figures = {}
    for figure in evaluation.figures:
        values = _numeric(frame, figure)
        if values is None or figure == "closed_loop_stable":      # a yes/no: counted in failures
            continue
        known = np.sort(values[~np.isnan(values)])
        finite = known[np.isfinite(known)]
        entry = {"count": int(known.size), "finite": int(finite.size),
                 "min": _plain(known[0]) if known.size else None, "max": _plain(known[-1]) if known.size else None,
                 "mean": float(finite.mean()) if finite.size else None}
        for p in PERCENTILES:
            # a sample's own value (no interpolation), so an infinite margin stays "inf"
            entry[f"p{p}"] = _plain(np.percentile(known, p, method="inverted_cdf")) if known.size else None
        figures[figure] = entry
    errors = frame["error"] != ""
    failures = {"total": int(np.count_nonzero(~frame["passed"].to_numpy())), "errors": int(errors.sum())}
    if "closed_loop_stable" in frame:
        failures["unstable"] = int((frame["closed_loop_stable"] == False).sum())     # noqa: E712 (nullable)
    for requirement in campaign.applied_requirements:
        values = frame[requirement.figure].astype(float).to_numpy()
        failures[requirement.describe()] = int(np.count_nonzero(~requirement.holds(values) & ~errors.to_numpy()))
    messages = frame.loc[errors, "error"].value_counts().head(10)
    return {
        "evaluation": campaign.evaluation, "samples": int(len(frame)), "seed": campaign.seed,
        "satellite": campaign.satellite.name, "modes": campaign.design.modes,
        "dispersions": [d.describe() for d in campaign.dispersions],
        "requirements": [r.describe() for r in campaign.applied_requirements],
        "figures": figures, "failures": failures,
        "most_common_errors": {str(k): int(v) for k, v in messages.items()},
    }


def worst_cases(campaign, frame, count=10):
    """The `count` samples with the worst primary figure (failed samples first), as a list of dicts."""
    import pandas as pd
    evaluation = EVALUATIONS[campaign.evaluation]
    badness = evaluation.badness(frame[evaluation.primary].astype(float).to_numpy())
    failed = ~frame["passed"].to_numpy()
    # failed samples first (an error, instability or any requirement missed), each group by badness
    order = np.lexsort((-badness, ~failed))[:count]
    columns = (["sample"] + campaign.quantities + list(evaluation.figures)
               + [c for c in ("worst_axis",) if c in frame] + ["error", "passed"])
    rows = []
    for k in order:
        row = {}
        for column in columns:
            value = frame[column].iloc[k]
            if hasattr(value, "item"):
                value = value.item()
            if isinstance(value, float) and not math.isfinite(value):
                value = None if math.isnan(value) else ("inf" if value > 0 else "-inf")
            row[column] = None if value is pd.NA else value
        rows.append(row)
    return rows


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot_histograms(campaign, frame, path):
    """One histogram per numeric figure of the evaluation (finite values), requirements marked."""
    plt = _pyplot()
    evaluation = EVALUATIONS[campaign.evaluation]
    columns = [f for f in evaluation.figures if _numeric(frame, f) is not None and f != "closed_loop_stable"]
    rows = math.ceil(len(columns) / 3)
    fig, axes = plt.subplots(rows, 3, figsize=(11, 3 * rows), squeeze=False)
    for ax, column in zip(axes.flat, columns):
        values = _numeric(frame, column)
        finite = values[np.isfinite(values)]
        if finite.size:
            ax.hist(finite, bins=min(50, max(5, int(math.sqrt(finite.size)))), color="C0")
        for r in campaign.applied_requirements:
            if r.figure == column:
                for bound in (r.minimum, r.maximum):
                    if math.isfinite(bound):
                        ax.axvline(bound, color="r", ls="--", lw=1)
        hidden = values.size - finite.size
        ax.set_title(column + (f" ({hidden} not finite)" if hidden else ""), fontsize=8)
        ax.set_ylabel("samples", fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[len(columns):]:
        ax.set_visible(False)
    fig.suptitle(f"{campaign.satellite.name}: {campaign.evaluation} over {len(frame)} samples", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_worst_scatter(campaign, frame, path):
    """The primary figure against each dispersed quantity; failed samples in red."""
    plt = _pyplot()
    evaluation = EVALUATIONS[campaign.evaluation]
    quantities = campaign.quantities
    cols = min(3, len(quantities))
    rows = math.ceil(len(quantities) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.7 * cols, 3 * rows), squeeze=False)
    primary = frame[evaluation.primary].astype(float).to_numpy()
    failed = ~frame["passed"].to_numpy()
    for ax, quantity in zip(axes.flat, quantities):
        x = frame[quantity].to_numpy()
        ax.plot(x[~failed], primary[~failed], ".", ms=2, color="C0", label="passed")
        if failed.any():
            ax.plot(x[failed], primary[failed], ".", ms=3, color="r", label="failed")
        if any(d.distribution == "log_uniform" for d in campaign.dispersions if d.quantity == quantity):
            ax.set_xscale("log")
        else:
            ax.ticklabel_format(axis="x", style="sci", scilimits=(-3, 4))
        unit = quantity_unit(campaign.satellite, quantity)
        ax.set_xlabel(quantity + (f" ({unit})" if unit else ""), fontsize=7)
        ax.set_ylabel(evaluation.primary, fontsize=7)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[len(quantities):]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=6)
    fig.suptitle(f"{campaign.satellite.name}: {evaluation.primary} against each dispersed quantity "
                 f"({int(failed.sum())} of {len(frame)} failed)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_bode_envelope(campaign, frame, path, samples=100, output="attitude", input="torque"):
    """|G| of torque -> attitude: min-max envelope over up to `samples` samples and the nominal.

    The grid is log spaced and holds every sample's modal frequencies and
    their half-power points, so no sample's resonance peak falls between
    points.  Paper satellites only.
    """
    from .evaluations import _cases
    from statespace import plant
    from statespace.frequency_response import evaluate
    plt = _pyplot()
    chosen = frame[frame["error"] == ""]
    if len(chosen) > samples:
        chosen = chosen.iloc[np.linspace(0, len(chosen) - 1, samples).astype(int)]
    names = campaign.quantities
    cases, _ = _cases(campaign, chosen["sample"].tolist(), names, chosen[names].to_numpy(),
                      np.zeros(len(chosen), np.uint64))
    d = campaign.design
    systems = [plant(campaign.satellite, d.modes, d.zeta)]
    for case in cases:
        systems.append(plant(case.satellite, case.design.modes, case.design.zeta))
    peaks = []
    for g in systems:
        from statespace.plant import modal_parameters
        w_n, zeta = modal_parameters(g)
        w_n, zeta = w_n[w_n > 0], zeta[w_n > 0]
        peaks.append(np.concatenate([w_n, w_n * (1 - np.maximum(zeta, 1e-6)), w_n * (1 + np.maximum(zeta, 1e-6))]))
    peaks = np.concatenate(peaks)
    omega = np.unique(np.concatenate([np.geomspace(0.1 * peaks.min(), 3 * peaks.max(), 3000), peaks]))
    magnitude = np.array([np.abs(evaluate(g[output, input], omega)[0, 0]) for g in systems])
    fig, ax = plt.subplots(figsize=(8, 4.5))
    if len(systems) > 1:
        ax.fill_between(omega, magnitude[1:].min(axis=0), magnitude[1:].max(axis=0), color="C0", alpha=0.3,
                        lw=0, label=f"envelope of {len(systems) - 1} samples")
    ax.loglog(omega, magnitude[0], color="k", lw=0.8, label="nominal")
    units = campaign.satellite.unit_system
    ax.set_xlabel("frequency (rad/s)")
    ax.set_ylabel(f"|{output} / {input}| (rad / {units.moment})")
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=7)
    ax.set_title(f"{campaign.satellite.name}: {input} -> {output}, {d.modes} modes", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
