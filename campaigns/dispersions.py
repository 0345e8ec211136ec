"""Distributions of the dispersed quantities, and the reproducible draw of a campaign's samples.

A dispersion gives one quantity (a satellite parameter, ``zeta``, a
controller gain, a sensor or thruster figure; see `campaigns.quantities`)
a distribution:

==================== ==========================================================================
``normal``           ``mean`` (default the nominal value) and ``sigma`` or ``relative_sigma``
``truncated_normal`` as ``normal``, cut to [``low``, ``high``] (default ``mean`` +- 3 sigma)
``uniform``          [``low``, ``high``], or ``relative = r``: nominal x [1 - r, 1 + r]
``log_uniform``      [``low``, ``high``], both > 0, or ``factor = f``: nominal x [1/f, f]
``grid``             ``values = [...]`` or ``relative_values = [...]`` (times the nominal): a sweep
==================== ==========================================================================

Random quantities are drawn per sample; grid quantities multiply the
campaign: every combination of the grids' values (the first grid varying
slowest) gets ``samples`` random samples.  Sample i draws from its own
stream, ``numpy.random.SeedSequence(seed).spawn(...)[i]`` (the same as
``SeedSequence(seed, spawn_key=(i,))``), one value per random quantity in
the sorted order of their names: the table depends on the seed and the
dispersions only, never on the workers or the order they finish in.  Without
grids, sample i is the same in a campaign of any size; with grids, i counts
grid point by grid point (i = point x samples + k).
"""

__all__ = ["Dispersion", "DISTRIBUTIONS", "dispersion_from_spec", "sample_table", "sample_stream"]

import itertools
import math
import numbers
from dataclasses import dataclass

import numpy as np
from scipy.special import ndtr, ndtri

DISTRIBUTIONS = ("normal", "truncated_normal", "uniform", "log_uniform", "grid")
_KEYS = {
    "normal": {"mean", "sigma", "relative_sigma"},
    "truncated_normal": {"mean", "sigma", "relative_sigma", "low", "high"},
    "uniform": {"low", "high", "relative"},
    "log_uniform": {"low", "high", "factor"},
    "grid": {"values", "relative_values"},
}
#: at most this many grid points in one campaign (every combination of the grids' values)
MAX_GRID_POINTS = 100_000
#: at most this many samples in one campaign (its table is drawn in the driver: 10^7 rows take minutes)
MAX_TOTAL_SAMPLES = 10_000_000


@dataclass(frozen=True)
class Dispersion:
    """The distribution of one quantity, in absolute values (the relative forms resolved).

    Attributes
    ----------
    quantity : str
        Its name (e.g. ``"satellite.boom_bending_stiffness"``), in the unit
        of the quantity (the satellite's unit system for its parameters).
    distribution : str
        One of `DISTRIBUTIONS`.
    low, high : float
        Bounds (uniform, log-uniform, truncated normal); NaN where unused.
    mean, sigma : float
        Of the normal and truncated normal; NaN where unused.
    values : tuple of float
        The grid's values; empty for the random distributions.
    """

    quantity: str
    distribution: str
    low: float = math.nan
    high: float = math.nan
    mean: float = math.nan
    sigma: float = math.nan
    values: tuple = ()

    @property
    def is_grid(self):
        return self.distribution == "grid"

    def draw(self, rng, size=None):
        """Values drawn from `rng` (a `numpy.random.Generator`): a float, or an array of `size`."""
        kind = self.distribution
        if kind == "normal":
            return rng.normal(self.mean, self.sigma, size)
        if kind == "uniform":
            return rng.uniform(self.low, self.high, size)
        if kind == "log_uniform":
            return np.exp(rng.uniform(math.log(self.low), math.log(self.high), size))
        if kind == "truncated_normal":
            # inverse transform: exact, one uniform per value, and no rejection loop whose length
            # would depend on the draw
            a, b = ndtr((self.low - self.mean) / self.sigma), ndtr((self.high - self.mean) / self.sigma)
            value = self.mean + self.sigma * ndtri(a + (b - a) * rng.uniform(size=size))
            return np.clip(value, self.low, self.high)
        raise ValueError(f"{self.quantity}: a grid is not drawn, it is swept")

    def describe(self):
        """One line, for reports."""
        if self.is_grid:
            return f"{self.quantity}: grid of {len(self.values)} values {list(self.values)}"
        if self.distribution in ("normal", "truncated_normal"):
            text = f"{self.quantity}: {self.distribution}, mean {self.mean:.6g}, sigma {self.sigma:.6g}"
            return text + (f", in [{self.low:.6g}, {self.high:.6g}]" if self.distribution != "normal" else "")
        return f"{self.quantity}: {self.distribution} in [{self.low:.6g}, {self.high:.6g}]"


def _number(quantity, key, value, positive=False):
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value) \
            or (positive and not value > 0):
        accepted = "a finite number > 0" if positive else "a finite number"
        raise ValueError(f"dispersion of {quantity}: {key} must be {accepted}, got {value!r}")
    return float(value)


def dispersion_from_spec(quantity, spec, nominal):
    """A `Dispersion` from its table in the dispersion file, its relative forms resolved on `nominal`.

    Parameters
    ----------
    quantity : str
        The quantity's name (for messages).
    spec : dict
        ``{"distribution": ..., parameters}`` as in the module docstring.
    nominal : float
        The quantity's nominal value (the satellite's, or the design's).

    Raises
    ------
    ValueError
        One line naming the quantity and the offending key.
    """
    if not isinstance(spec, dict) or "distribution" not in spec:
        raise ValueError(f"dispersion of {quantity}: a table with a 'distribution' key (one of "
                         f"{', '.join(DISTRIBUTIONS)}) is required, got {spec!r}")
    kind = spec["distribution"]
    if kind not in DISTRIBUTIONS:
        raise ValueError(f"dispersion of {quantity}: distribution must be one of {', '.join(DISTRIBUTIONS)}, "
                         f"got {kind!r}")
    unknown = set(spec) - _KEYS[kind] - {"distribution"}
    if unknown:
        raise ValueError(f"dispersion of {quantity}: unknown keys {sorted(unknown)} for a {kind} distribution "
                         f"(accepted: {sorted(_KEYS[kind])})")
    get = {key: _number(quantity, key, spec[key]) for key in spec
           if key not in ("distribution", "values", "relative_values")}
    relative = [key for key in ("relative", "relative_sigma", "relative_values", "factor") if key in spec]
    if relative and not (math.isfinite(nominal) and nominal != 0):
        raise ValueError(f"dispersion of {quantity}: {relative[0]} is relative to the nominal value, which is "
                         f"{nominal!r} here; give absolute values (low and high, mean and sigma, values)")
    if kind in ("normal", "truncated_normal") and "mean" not in spec and not math.isfinite(nominal):
        raise ValueError(f"dispersion of {quantity}: the mean defaults to the nominal value, which is "
                         f"{nominal!r} here; give the mean")

    def exactly_one(*keys):
        given = [k for k in keys if k in get]
        if len(given) != 1:
            raise ValueError(f"dispersion of {quantity}: give exactly one of {' or '.join(keys)} for a {kind} "
                             f"distribution, got {given or 'none'}")
        return given[0]

    if kind == "grid":
        key = "values" if "values" in spec else "relative_values"
        if ("values" in spec) == ("relative_values" in spec):
            raise ValueError(f"dispersion of {quantity}: give exactly one of values or relative_values for a grid")
        values = spec[key]
        if not isinstance(values, list) or not values:
            raise ValueError(f"dispersion of {quantity}: {key} must be a non-empty list of numbers, got {values!r}")
        values = [_number(quantity, key, v) for v in values]
        scale = nominal if key == "relative_values" else 1.0
        return Dispersion(quantity, kind, values=tuple(v * scale for v in values))
    if kind in ("normal", "truncated_normal"):
        mean = get.get("mean", nominal)
        which = exactly_one("sigma", "relative_sigma")
        sigma = get[which] * (abs(nominal) if which == "relative_sigma" else 1.0)
        if not sigma > 0:
            raise ValueError(f"dispersion of {quantity}: sigma must be > 0, got {sigma!r}")
        if kind == "normal":
            return Dispersion(quantity, kind, mean=mean, sigma=sigma)
        low, high = get.get("low", mean - 3 * sigma), get.get("high", mean + 3 * sigma)
        if not low < high or not low <= mean <= high:
            raise ValueError(f"dispersion of {quantity}: the truncation needs low < high around the mean, got "
                             f"low {low!r}, mean {mean!r}, high {high!r}")
        return Dispersion(quantity, kind, low=low, high=high, mean=mean, sigma=sigma)
    if kind == "uniform":
        if "relative" in get:
            if "low" in get or "high" in get:
                raise ValueError(f"dispersion of {quantity}: give relative or low and high, not both")
            r = get["relative"]
            if not 0 < r:
                raise ValueError(f"dispersion of {quantity}: relative must be > 0, got {r!r}")
            low, high = sorted((nominal * (1 - r), nominal * (1 + r)))
        else:
            if "low" not in get or "high" not in get:
                raise ValueError(f"dispersion of {quantity}: a uniform distribution needs low and high, or relative")
            low, high = get["low"], get["high"]
        if not low < high:
            raise ValueError(f"dispersion of {quantity}: low must be < high, got [{low!r}, {high!r}]")
        return Dispersion(quantity, kind, low=low, high=high)
    # log-uniform
    if "factor" in get:
        if "low" in get or "high" in get:
            raise ValueError(f"dispersion of {quantity}: give factor or low and high, not both")
        factor = get["factor"]
        if not factor > 1 or not nominal > 0:
            raise ValueError(f"dispersion of {quantity}: factor must be > 1 and the nominal value > 0, got "
                             f"factor {factor!r}, nominal {nominal!r}")
        low, high = nominal / factor, nominal * factor
    else:
        if "low" not in get or "high" not in get:
            raise ValueError(f"dispersion of {quantity}: a log_uniform distribution needs low and high, or factor")
        low, high = get["low"], get["high"]
    if not 0 < low < high:
        raise ValueError(f"dispersion of {quantity}: a log_uniform distribution needs 0 < low < high, got "
                         f"[{low!r}, {high!r}]")
    return Dispersion(quantity, kind, low=low, high=high)


def sample_stream(seed, index):
    """The `numpy.random.SeedSequence` of sample `index`: child `index` of ``SeedSequence(seed)``."""
    return np.random.SeedSequence(seed, spawn_key=(int(index),))


def sample_table(dispersions, samples, seed):
    """Every sample's values: grid combinations times `samples` random draws.

    Parameters
    ----------
    dispersions : sequence of Dispersion
    samples : int
        Random samples per grid point (per campaign if there is no grid), >= 1.
    seed : int
        The campaign's seed, >= 0.

    Returns
    -------
    names : list of str
        The quantities: grid ones first (in the given order), then the random ones sorted.
    values : ndarray, shape (total samples, len(names))
        Row i is sample i.
    noise_seeds : ndarray of uint64, shape (total samples,)
        A seed per sample for the models that draw noise during the run
        (sensor noise), from the sample's own stream.
    """
    grid = [d for d in dispersions if d.is_grid]
    random = sorted((d for d in dispersions if not d.is_grid), key=lambda d: d.quantity)
    points = math.prod(len(d.values) for d in grid)
    if points > MAX_GRID_POINTS:
        raise ValueError(f"the grids make {points} combinations, more than the {MAX_GRID_POINTS} a campaign takes")
    total = points * samples
    if total > MAX_TOTAL_SAMPLES:
        raise ValueError(f"samples x grid points = {samples} x {points} = {total} samples, more than the "
                         f"{MAX_TOTAL_SAMPLES} a campaign takes: fewer samples or a coarser grid")
    values = np.empty((total, len(grid) + len(random)))
    noise_seeds = np.empty(total, np.uint64)
    combinations = itertools.product(*(d.values for d in grid)) if grid else [()]
    i = 0
    for combination in combinations:
        for _ in range(samples):
            stream = sample_stream(seed, i)
            rng = np.random.default_rng(stream)
            values[i, :len(grid)] = combination
            values[i, len(grid):] = [d.draw(rng) for d in random]
            noise_seeds[i] = stream.spawn(1)[0].generate_state(1, np.uint64)[0]
            i += 1
    return [d.quantity for d in grid] + [d.quantity for d in random], values, noise_seeds
