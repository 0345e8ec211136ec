"""A campaign: the nominal satellite, its fixed design, the dispersions, what each sample is judged by.

A dispersion file (TOML)::

    [campaign]
    seed = 1968              # the campaign's random streams
    samples = 1000           # random samples (per grid point); --samples overrides
    evaluate = "margins"     # margins | closed_loop | buckling; --evaluate overrides

    [design]                 # campaigns.design.Design: controller, sensor, thrusters, settings
    modes = 20
    controller_bandwidth_rad_s = 0.003

    [requirements]           # a sample fails when a figure is outside its bounds
    phase_margin_deg = { min = 30.0 }

    [disperse.satellite.boom_bending_stiffness]      # one table per dispersed quantity
    distribution = "uniform"
    relative = 0.10

    [disperse.zeta]
    distribution = "log_uniform"
    low = 1e-4
    high = 1e-2

The quantities and their units: `campaigns.design`; the distributions:
`campaigns.dispersions`; each evaluation's figures: `campaigns.evaluations`.
"""

__all__ = ["Campaign", "Requirement", "read_campaign"]

import math
import numbers
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from statespace.satellite import read_satellite_document
from statespace.validation import count_at_least

from .design import DESIGN_QUANTITIES, Design, SatelliteQuantities
from .dispersions import dispersion_from_spec, sample_table
from .evaluations import EVALUATIONS, check_evaluation

#: random samples per grid point a campaign may ask for
MAX_SAMPLES = 10_000_000


@dataclass(frozen=True)
class Requirement:
    """Bounds on one figure of a sample; outside them (or NaN) the sample fails.

    Attributes
    ----------
    figure : str
    minimum, maximum : float
        -inf / inf where unbounded.
    """

    figure: str
    minimum: float = -math.inf
    maximum: float = math.inf

    def holds(self, value):
        """True where `value` (float or array) lies within the bounds, or is NaN.

        NaN is a figure that does not apply to the sample (a hold has no settling time, a hold no
        overshoot); a sample whose evaluation failed fails by its error, not here.
        """
        value = np.asarray(value, float)
        return np.isnan(value) | ((value >= self.minimum) & (value <= self.maximum))

    def describe(self):
        bounds = []
        if self.minimum > -math.inf:
            bounds.append(f">= {self.minimum:g}")
        if self.maximum < math.inf:
            bounds.append(f"<= {self.maximum:g}")
        return f"{self.figure} {' and '.join(bounds)}"


def _requirements(table):
    if not isinstance(table, dict):
        raise ValueError(f"[requirements] must be a table, got {table!r}")
    every = sorted({f for e in EVALUATIONS.values() for f in e.figures})
    found = []
    for figure, bounds in table.items():
        if figure not in every:
            raise ValueError(f"[requirements]: {figure!r} is not a figure of any evaluation; the figures: "
                             f"{', '.join(every)}")
        if not isinstance(bounds, dict) or not bounds or set(bounds) - {"min", "max"}:
            raise ValueError(f"[requirements]: {figure} takes a table {{ min = ..., max = ... }} (either or "
                             f"both), got {bounds!r}")
        for key, value in bounds.items():
            if isinstance(value, bool) or not isinstance(value, numbers.Real) or math.isnan(value):
                raise ValueError(f"[requirements]: {figure}.{key} must be a number, got {value!r}")
        low, high = float(bounds.get("min", -math.inf)), float(bounds.get("max", math.inf))
        if low > high:
            raise ValueError(f"[requirements]: {figure} has min {low:g} > max {high:g}: no value can pass")
        found.append(Requirement(figure, low, high))
    return tuple(found)


def _dispersion_tables(table, prefix=""):
    """(quantity, spec) for each table with a 'distribution' key, at any depth of [disperse]."""
    if not isinstance(table, dict):
        raise ValueError(f"[disperse{'.' + prefix if prefix else ''}] must be a table, got {table!r}")
    for key, value in table.items():
        name = f"{prefix}.{key}" if prefix else key
        if isinstance(value, dict) and "distribution" not in value:
            yield from _dispersion_tables(value, name)
        else:
            yield name, value


@dataclass(frozen=True)
class Campaign:
    """Everything that defines a campaign's table of samples and how each sample is judged.

    Build it with `read_campaign` (a dispersion file) or directly.

    Attributes
    ----------
    satellite : Satellite or GeneralSatellite
        The nominal satellite.
    dispersions : tuple of campaigns.dispersions.Dispersion
        One per dispersed quantity (``boom.*`` expanded), absolute values.
    evaluation : str
        One of ``campaigns.evaluations.EVALUATIONS``.
    design : Design
    requirements : tuple of Requirement
        On any evaluation's figures; those of `evaluation` apply (`applied_requirements`), so
        one file serves every evaluation.
    samples : int
        Random samples per grid point.
    seed : int
    """

    satellite: object
    dispersions: tuple
    evaluation: str = "margins"
    design: Design = field(default_factory=Design)
    requirements: tuple = ()
    samples: int = 100
    seed: int = 0

    def __post_init__(self):
        if self.evaluation not in EVALUATIONS:
            raise ValueError(f"evaluation must be one of {', '.join(EVALUATIONS)}, got {self.evaluation!r}")
        count_at_least("samples", self.samples, 1, "random samples per grid point", maximum=MAX_SAMPLES)
        count_at_least("seed", self.seed, 0, "the campaign's seed")
        quantities = SatelliteQuantities(self.satellite)
        names = [d.quantity for d in self.dispersions]
        if not names:
            raise ValueError("dispersions: a campaign disperses at least one quantity (a grid of one value "
                             "runs the nominal case)")
        if len(set(names)) != len(names):
            raise ValueError(f"a quantity is dispersed twice: {sorted(n for n in names if names.count(n) > 1)}")
        for name in names:
            if name not in DESIGN_QUANTITIES:
                quantities.check(name)
        check_evaluation(self)

    @property
    def applied_requirements(self):
        """The requirements on the figures of this campaign's evaluation."""
        figures = EVALUATIONS[self.evaluation].figures
        return tuple(r for r in self.requirements if r.figure in figures)

    @property
    def quantities(self):
        return [d.quantity for d in self.dispersions]

    def table(self):
        """(names, values (samples, quantities), noise seeds): see `campaigns.dispersions.sample_table`."""
        return sample_table(self.dispersions, self.samples, self.seed)

    def with_options(self, **changes):
        """A copy with some attributes changed (e.g. ``samples``, ``evaluation``), checked again."""
        return replace(self, **changes)


def read_campaign(path, satellite=None, evaluation=None, samples=None):
    """A `Campaign` from a dispersion file.

    Parameters
    ----------
    path : str or Path
        The dispersion file (TOML; layout in the module docstring).
    satellite : Satellite or GeneralSatellite, optional
        The nominal satellite; default the paper's ATS-D (``Satellite.ats_d()``).
    evaluation, samples : optional
        Override the file's ``[campaign]`` evaluate and samples.

    Raises
    ------
    ValueError
        One line naming the file and what is wrong in it.
    """
    from statespace import Satellite
    document = read_satellite_document(path)
    satellite = Satellite.ats_d() if satellite is None else satellite
    try:
        return _campaign_from_document(document, satellite, evaluation, samples)
    except ValueError as error:
        raise ValueError(f"{Path(path)}: {error}") from None


def _campaign_from_document(document, satellite, evaluation, samples):
    unknown = sorted(set(document) - {"campaign", "design", "requirements", "disperse"})
    if unknown:
        raise ValueError(f"unknown tables {unknown}; a dispersion file has [campaign], [design], [requirements] "
                         f"and [disperse.<quantity>]")
    head = document.get("campaign", {})
    if not isinstance(head, dict) or set(head) - {"seed", "samples", "evaluate"}:
        raise ValueError(f"[campaign] takes seed, samples and evaluate, got {head!r}")
    design = Design.from_table(document.get("design", {}))
    evaluation = evaluation or head.get("evaluate", "margins")
    if evaluation not in EVALUATIONS:
        raise ValueError(f"evaluate must be one of {', '.join(EVALUATIONS)}, got {evaluation!r}")
    quantities = SatelliteQuantities(satellite)
    dispersions = []
    for quantity, spec in _dispersion_tables(document.get("disperse", {})):
        for name in quantities.expand(quantity):
            if name in DESIGN_QUANTITIES:
                value = getattr(design, DESIGN_QUANTITIES[name])
                nominal = math.nan if value is None else float(value)
                if name == "controller.inertia":
                    nominal = design.controller_inertia_for(satellite)
                if name == "disturbance.peak_force" and value is None:
                    nominal = design.peak_force_for(satellite)
            else:
                nominal = quantities.nominal(name)
            dispersions.append(dispersion_from_spec(name, spec, nominal))
    if not dispersions:
        raise ValueError("no [disperse.<quantity>] table: a campaign disperses at least one quantity")
    return Campaign(satellite, tuple(dispersions), evaluation, design,
                    _requirements(document.get("requirements", {})),
                    head.get("samples", 100) if samples is None else samples, head.get("seed", 0))
