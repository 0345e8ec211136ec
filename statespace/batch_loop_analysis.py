"""Loop analysis of many plants under one controller, every search of every plant run together.

A robustness campaign flies one controller against thousands of dispersed
plants.  One `analyze_loop` call spends most of its time in Python-level
rounds of its searches (the anti-resonances that build the grid, the band
widened decade by decade, the crossovers and the |S| and |T| peaks refined
by Brent's method), each round evaluating the loop at a few points.  Here
the rounds are shared: every plant's searches advance side by side, and
one vectorized evaluation per round serves them all.  The grid, the
searches and their tolerances are those of `analyze_loop`, so each result
is `analyze_loop`'s on that plant, to rounding (the sums over modes are
taken in another order).
"""

__all__ = ["batch_analyze_loop"]

import control
import numpy as np

from .frequency_response import _modal_data, _pole_brackets, _undamped_sum, _undamped_terms, brentq_all, \
    check_signal, seen_blocks, siso_evaluator
from .loop_analysis import _batch_analysis, check_damped_pair, _closed_loop_of, _coupled_matrices, \
    _decades_between, _default_grid, _realization, _response_of, _widened_edges
from .plant import check_modal_plant

#: padded modal blocks x frequencies of one evaluation chunk (complex temporaries of about 4 MB)
_CHUNK_VALUES = 1 << 18


def batch_analyze_loop(plants, controller, output="attitude", input="torque"):
    """`analyze_loop(p, controller, output, input)` for every plant p, computed together.

    Parameters
    ----------
    plants : sequence of control.StateSpace
        Continuous plants from `statespace.plant` (any numbers of modes).
    controller : control.LTI
        Continuous SISO controller from the measured `output` to the
        commanded `input` (u = -K y), the same for every plant.
    output, input : str
        The plant pair in the loop, a signal of every plant.

    Returns
    -------
    list of LoopAnalysis
        One per plant, in order, each on `analyze_loop`'s default grid.

    Examples
    --------
    >>> from statespace import Satellite, plant
    >>> from statespace.batch_loop_analysis import batch_analyze_loop
    >>> from controllers.attitude import pd_controller
    >>> sat = Satellite.ats_d()
    >>> plants = [plant(sat, 10, zeta) for zeta in (1e-4, 1e-3, 1e-2)]
    >>> analyses = batch_analyze_loop(plants, pd_controller(sat.total_inertia, 0.003))
    """
    plants = list(plants)
    if not isinstance(controller, control.LTI) or not control.isctime(controller) \
            or controller.ninputs != 1 or controller.noutputs != 1:
        raise ValueError(f"controller must be a continuous-time SISO control.LTI system, got {controller!r}")
    pairs = []
    for n, system in enumerate(plants):
        label = f"plants[{n}]"
        if isinstance(system, control.StateSpace) and not control.isctime(system, strict=True):
            raise ValueError(f"{label} is discrete-time (dt = {system.dt!r} s): batch_analyze_loop takes "
                             f"continuous plants")
        check_modal_plant(system, label)
        pairs.append(system[check_signal(system, "output", output), check_signal(system, "input", input)])
    if not pairs:
        return []
    data = [_modal_data(pair) for pair in pairs]
    for n, pair_data in enumerate(data):
        check_damped_pair(pair_data, f"plants[{n}]", output, input)
    pair_at = _batch_siso_evaluator(data)
    controller_at = _response_of(controller)

    def loop_at(w, sample):
        w = np.atleast_1d(np.asarray(w, float))
        return pair_at(w, np.broadcast_to(sample, w.shape)) * controller_at(1j * w)

    anti = _batch_anti_resonances(data)
    omegas = _widened(loop_at, [_default_grid(d, None, zeros) for d, zeros in zip(data, anti)])
    controller_matrices = _realization(controller)
    stable = _stable([_closed_loop_of(_coupled_matrices(pair), controller_matrices) for pair in pairs])
    flexible = [d[0][d[0] > 0] for d in data]
    return _batch_analysis(loop_at, omegas, flexible, stable)


def _batch_siso_evaluator(data):
    """(omega, sample) -> G_sample(j omega): `siso_evaluator` of many SISO plants at once.

    A long run of one plant's frequencies (its grid) is evaluated by that
    plant's `siso_evaluator`, so the grid values are `analyze_loop`'s; the
    few scattered points of a search round by one gathered evaluation, each
    plant's blocks that the pair drives or sees padded to one count with
    blocks of zero residue (w^2 = 1, 2 zeta w = 1: finite, adding exactly
    zero).
    """
    evaluators = [siso_evaluator(d) for d in data]
    blocks = []
    for pair_data in data:
        w_n, zeta, *_, d = pair_data
        seen, position, velocity = seen_blocks(pair_data)
        blocks.append((w_n[seen]**2, 2 * (zeta * w_n)[seen], position[seen], velocity[seen], float(d[0, 0])))
    width = max(len(b[0]) for b in blocks)
    stiffness, damping = np.ones((len(data), width)), np.ones((len(data), width))
    position, velocity = np.zeros((len(data), width)), np.zeros((len(data), width))
    direct = np.array([b[4] for b in blocks])
    for s, (k, c, p, v, _) in enumerate(blocks):
        stiffness[s, :k.size], damping[s, :k.size], position[s, :k.size], velocity[s, :k.size] = k, c, p, v
    has_velocity = bool(np.any(velocity))
    chunk = max(1, _CHUNK_VALUES // max(width, 1))

    def gathered(omega, sample):
        out = np.empty(omega.size, complex)
        for start in range(0, omega.size, chunk):
            w, s = omega[start:start + chunk], sample[start:start + chunk]
            denominator = np.empty((w.size, width), complex)
            denominator.real = stiffness[s] - (w**2)[:, None]
            denominator.imag = damping[s] * w[:, None]
            f = np.divide(1.0, denominator, out=denominator)
            value = np.sum(f * position[s], axis=1)
            if has_velocity:
                value = value + 1j * w * np.sum(f * velocity[s], axis=1)
            out[start:start + chunk] = value + direct[s]
        return out

    def response(omega, sample):
        starts = np.flatnonzero(sample[1:] != sample[:-1]) + 1
        if omega.size < _RUN_POINTS * (starts.size + 1):
            return gathered(omega, sample)
        edges = np.concatenate([[0], starts, [omega.size]])
        out = np.empty(omega.size, complex)
        for lo, hi in zip(edges[:-1], edges[1:]):
            out[lo:hi] = evaluators[sample[lo]](omega[lo:hi])
        return out
    return response


#: points per plant, on average, from which an evaluation goes plant by plant (a grid) rather
#: than gathered (a search round: a point or two per plant)
_RUN_POINTS = 32


def _batch_anti_resonances(data):
    """`_anti_resonances(d, 0, 0)` of every SISO plant's `_modal_data` d, all refined together."""
    terms = [_undamped_terms(d, 0, 0) for d in data]
    width = max(t[0].size for t in terms)
    # padding: r = 0 over w_j^2 = -1 (never zero), adding exactly zero
    squared, residues = np.full((len(data), width), -1.0), np.zeros((len(data), width))
    rigid, direct = np.array([t[2] for t in terms], float), np.array([t[3] for t in terms], float)
    lows, highs, uppers, owners = [], [], [], []
    for s, (poles, r, has_rigid, _) in enumerate(terms):
        squared[s, :poles.size], residues[s, :poles.size] = poles**2, r
        a, b, hi = _pole_brackets(poles, has_rigid)
        lows.append(a), highs.append(b), uppers.append(hi), owners.append(np.full(a.size, s))
    a, b, hi, owner = (np.concatenate(v) for v in (lows, highs, uppers, owners))

    def undamped(w, sample):
        return _undamped_sum(w, squared[sample], residues[sample], rigid[sample], direct[sample])

    fa, fb = undamped(a, owner), undamped(b, owner)
    signed = np.sign(fa) != np.sign(fb)
    inside = owner[signed]
    zeros = brentq_all(lambda w, which: undamped(w, inside[which]), a[signed], b[signed], fa[signed], fb[signed],
                       xtol=1e-15 * hi[signed], rtol=4 * np.finfo(float).eps, indexed=True)
    return np.split(zeros, np.cumsum(np.bincount(inside, minlength=len(data)))[:-1])


def _widened(loop_at, omegas):
    """Each grid with `enclosing_decades`' frequencies added, every band widened in the same rounds."""
    low, high = np.array([w[0] for w in omegas]), np.array([w[-1] for w in omegas])
    lowest, highest = _widened_edges(loop_at, low, high)
    return [np.unique(np.concatenate([w, _decades_between(lo, hi, a, b)]))
            for w, lo, hi, a, b in zip(omegas, low, high, lowest, highest)]


def _stable(closed_loop_matrices):
    """Whether every eigenvalue of each matrix has a negative real part; matrices of one size solved
    as one stack."""
    stable = np.zeros(len(closed_loop_matrices), bool)
    by_size = {}
    for n, a in enumerate(closed_loop_matrices):
        by_size.setdefault(a.shape[0], []).append(n)
    for size, members in by_size.items():
        if size == 0:
            stable[members] = True
            continue
        poles = np.linalg.eigvals(np.stack([closed_loop_matrices[n] for n in members]))
        stable[members] = np.all(poles.real < 0, axis=1)
    return stable.tolist()
