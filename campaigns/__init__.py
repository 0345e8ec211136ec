"""Robustness campaigns: Monte Carlo and parameter sweeps of a satellite's control design, on Dask.

Public API::

    from campaigns import read_campaign, Campaign, Design    # a dispersion file, or built in Python
    from campaigns import run_campaign, local_client         # run on a dask.distributed.Client
    from campaigns import summarize, worst_cases             # what the table says

    campaign = read_campaign("examples/ats_d_dispersions.toml", samples=1000)
    with local_client(workers=2) as client:
        table = run_campaign(campaign, client)              # pandas.DataFrame, one row per sample

The library sits above `statespace` and `controllers` (it uses them, they do
not know it); `scenarios/campaign.py` is its command line.
"""

from .campaign import Campaign, Requirement, read_campaign
from .design import Design
from .dispersions import DISTRIBUTIONS, Dispersion
from .evaluations import EVALUATIONS
from .report import summarize, worst_cases
from .runner import local_client, run_campaign

__all__ = ["Campaign", "Requirement", "read_campaign", "Design", "Dispersion", "DISTRIBUTIONS", "EVALUATIONS",
           "run_campaign", "local_client", "summarize", "worst_cases"]
