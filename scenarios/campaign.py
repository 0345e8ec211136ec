"""A robustness campaign: dispersed satellites and designs, each judged, on a Dask cluster.

    python scenarios/campaign.py [--satellite FILE.toml] [--dispersions D.toml] [--samples N]
        [--evaluate margins|closed_loop|buckling] [--workers K | --scheduler tcp://host:8786]
        [--samples-per-task M] [--out DIR] [--no-progress]

Draws every sample's values from the dispersion file (default
examples/ats_d_dispersions.toml: ATS-D with its boom stiffness, boom mass and
tip weight within +-10 %, body inertia +-5 %, zeta log-uniform in
[1e-4, 1e-2]), evaluates each sample (``margins``: every crossover and
margin of the design's PD loop; ``closed_loop``: a run with the PWPF
thrusters and the microthruster disturbance; ``buckling``: the worst
resonant root moment against the buckling moment) on a local cluster of
--workers processes, or on the Dask cluster at --scheduler.  Writes to --out
(default out/campaign): results.parquet (one row per sample: its values,
figures, error and pass/fail), summary.json (percentiles, failure counts,
the worst cases with their parameters), histograms.png, worst_scatter.png
and, for margins of a paper satellite, bode_envelope.png.  The table is the
same whatever the number of workers.
"""

import sys
import time
from pathlib import Path

from common import (OUTPUT_HELP, RUN_EPILOG, OneLineParser, OutputFolder, count, one_line, output_folder,
                    scenario_main, write_results)

DEFAULT_DISPERSIONS = Path(__file__).resolve().parent.parent / "examples" / "ats_d_dispersions.toml"
OWNED = ("results.parquet", "summary.json", "histograms.png", "worst_scatter.png", "bode_envelope.png")
MAX_WORKERS = 256


def _satellite(text):
    import argparse
    from statespace import Satellite
    try:
        return Satellite.from_toml(text)        # either schema
    except ValueError as error:
        raise argparse.ArgumentTypeError(one_line(error)) from None


def _scheduler(text):
    import argparse
    if "://" not in text:
        raise argparse.ArgumentTypeError(f"must be a Dask scheduler address such as tcp://host:8786, got {text!r}")
    return text


def parse_arguments(argv):
    from campaigns.evaluations import EVALUATIONS
    parser = OneLineParser(description=__doc__.split("\n\n")[0], epilog=RUN_EPILOG)
    parser.add_argument("--satellite", metavar="FILE.toml", type=_satellite,
                        help="nominal satellite, either schema (default: ATS-D)")
    parser.add_argument("--dispersions", metavar="D.toml", type=Path, default=DEFAULT_DISPERSIONS,
                        help="dispersion file (default: examples/ats_d_dispersions.toml)")
    parser.add_argument("--samples", type=count(1, 10_000_000), default=None,
                        help="random samples (per grid point), 1 to 10000000 (default: the file's)")
    parser.add_argument("--evaluate", choices=sorted(EVALUATIONS), default=None,
                        help="what each sample is judged by (default: the file's)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=count(1, MAX_WORKERS), default=None,
                       help=f"worker processes of the local Dask cluster, 1 to {MAX_WORKERS} (default: the cores)")
    where.add_argument("--scheduler", type=_scheduler, default=None,
                       help="address of an existing Dask scheduler (tcp://host:8786) to run on instead")
    parser.add_argument("--samples-per-task", type=count(1, 100_000), default=None,
                        help="samples per Dask task (default: margins and buckling 20 to 100; closed loop as large as "
                             "the workers allow, at most 500: its samples are stepped together)")
    parser.add_argument("--out", type=output_folder, default="out/campaign", help=OUTPUT_HELP)
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    return parser.parse_args(argv)


def report(campaign, frame, out, elapsed_s, workers):
    from campaigns.report import plot_bode_envelope, plot_histograms, plot_worst_scatter, summarize, worst_cases
    from statespace import Satellite
    summary = summarize(campaign, frame)
    summary["worst_cases"] = worst_cases(campaign, frame)
    summary["elapsed_s"] = elapsed_s
    summary["workers"] = workers
    frame.to_parquet(out / "results.parquet", index=False)
    plot_histograms(campaign, frame, out / "histograms.png")
    plot_worst_scatter(campaign, frame, out / "worst_scatter.png")
    figures = ["histograms.png", "worst_scatter.png"]
    if campaign.evaluation == "margins" and isinstance(campaign.satellite, Satellite):
        plot_bode_envelope(campaign, frame, out / "bode_envelope.png")
        figures.append("bode_envelope.png")
    summary["plots"] = figures
    write_results(out / "summary.json", summary)
    return summary


def _run(campaign, client, args):
    """(table, workers, seconds): timed from a running cluster, so the local cluster's start is not counted."""
    from campaigns import run_campaign
    workers = len(client.scheduler_info().get("workers", {}))
    start = time.perf_counter()
    frame = run_campaign(campaign, client, args.samples_per_task, progress=not args.no_progress)
    return frame, workers, time.perf_counter() - start


@scenario_main
def main(argv=None):
    args = parse_arguments(argv)
    from campaigns import local_client, read_campaign
    campaign = read_campaign(args.dispersions, args.satellite, args.evaluate, args.samples)
    if args.scheduler:
        from dask.distributed import Client
        try:
            client = Client(args.scheduler, timeout="10s")
        except (OSError, TimeoutError) as error:
            raise OSError(f"no Dask scheduler at {args.scheduler}: {one_line(error)}") from None
        with client:
            frame, workers, elapsed = _run(campaign, client, args)
    else:
        with local_client(args.workers) as client:
            frame, workers, elapsed = _run(campaign, client, args)
    with OutputFolder(args.out, OWNED) as out:
        summary = report(campaign, frame, out, elapsed, workers)
    failures = summary["failures"]
    print(f"{campaign.satellite.name}: {campaign.evaluation} of {len(frame)} samples on {workers} workers in "
          f"{elapsed:.1f} s; {failures['total']} failed ({failures['errors']} with an error)")
    for figure, entry in summary["figures"].items():
        shown = {key: float("nan") if entry[key] is None else float(entry[key]) for key in ("min", "p5", "p50", "max")}
        print(f"  {figure:32s} min {shown['min']:11.4g}  p5 {shown['p5']:11.4g}  p50 {shown['p50']:11.4g}  "
              f"max {shown['max']:11.4g}")
    print(f"wrote results.parquet, summary.json and {len(summary['plots'])} figures to {args.out}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
