"""Exact frequency response of the modal plant, on a grid that cannot miss a peak.

In modal form each block contributes in closed form,

    G(s) = D + sum_j (c_j + s v_j) b_j^T / (s^2 + 2 zeta_j w_j s + w_j^2),

(c_j, v_j the output gains on q_j and dq_j, b_j the input gains), so the
cost of one frequency grows linearly with the number of modes.  The default
grid is log spaced over the band and always contains every modal frequency,
its half-power points and every anti-resonance of every input/output pair,
where a lightly damped response has its extremes.
"""

__all__ = ["frequency_response", "frequency_grid", "anti_resonances"]

import math

import control
import numpy as np

from .limits import MAX_FREQUENCY_POINTS, MAX_RESPONSE_VALUES
from .plant import check_modal_plant, modal_parameters
from .validation import count_at_least

#: modal blocks x frequencies evaluated at once (bounds the temporary arrays to about 80 MB each)
_CHUNK_VALUES = 10_000_000


def _modal_data(system):
    omega, zeta = modal_parameters(system)
    b = np.asarray(system.B, float)[1::2]            # (blocks, inputs)
    c = np.asarray(system.C, float)
    return omega, zeta, c[:, 0::2], c[:, 1::2], b, np.asarray(system.D, float)


def evaluate(system, omega):
    """G(j omega) for every pair, shape (outputs, inputs, len(omega)), complex.

    Evaluated in chunks of frequencies, so that the temporary arrays stay
    bounded whatever the number of modes and frequencies.
    """
    return _evaluate_modal(_modal_data(system), omega)


def seen_blocks(data):
    """The modal blocks a SISO pair drives and sees, from its `_modal_data`.

    Returns (mask of the blocks with a non-zero residue, position residues
    c_j b_j, velocity residues v_j b_j), each of shape (blocks,).
    """
    _, _, c_pos, c_vel, b, _ = data
    position, velocity = c_pos[0] * b[:, 0], c_vel[0] * b[:, 0]
    return (position != 0) | (velocity != 0), position, velocity


def siso_evaluator(data):
    """``evaluate`` of a SISO plant, for a loop analysis that evaluates it a few dozen times.

    The same sum over modal blocks as `evaluate`, with the blocks the pair
    neither drives nor sees left out (their terms are exactly zero) and each
    block's 1 / (w_j^2 - w^2 + 2 i zeta_j w_j w) summed by one real
    matrix-vector product over its (real, imaginary) pairs.  Equal to
    `evaluate` to rounding.

    Parameters
    ----------
    data : tuple
        `_modal_data` of the checked SISO plant (read once by the caller).

    Returns
    -------
    callable
        omega (rad/s, array_like, shape (m,)) -> G(j omega), shape (m,), complex.
    """
    w_n, zeta, *_, d = data
    seen, position, velocity = seen_blocks(data)
    stiffness, damping = w_n[seen]**2, 2 * (zeta * w_n)[seen]
    position, velocity, direct = position[seen], velocity[seen], float(d[0, 0])
    has_velocity = bool(np.any(velocity))
    chunk = max(1, _CHUNK_VALUES // max(stiffness.size, 1))

    def response(omega):
        w = np.atleast_1d(np.asarray(omega, float))
        out = np.empty(w.size, complex)
        for start in range(0, w.size, chunk):
            part = w[start:start + chunk]
            denominator = np.empty((stiffness.size, part.size), complex)
            denominator.real = stiffness[:, None] - part**2
            denominator.imag = damping[:, None] * part
            # complex division, as in `evaluate` (it scales the denominator), in place; viewed
            # as (re, im) pairs, one product sums every block for every frequency
            f = np.divide(1.0, denominator, out=denominator).view(float)
            value = (position @ f).view(complex)
            if has_velocity:
                # the velocity part: i w sum_j v_j f_j
                value = value + 1j * part * (velocity @ f).view(complex)
            out[start:start + chunk] = value + direct
        return out
    return response


def _evaluate_modal(data, omega):
    w_n, zeta, c_pos, c_vel, b, d = data
    w = np.asarray(omega, float)
    outputs, inputs = d.shape
    # residues of each block on each pair, shape (blocks, outputs * inputs)
    r_pos = (c_pos.T[:, :, None] * b[:, None, :]).reshape(w_n.size, -1)
    r_vel = (c_vel.T[:, :, None] * b[:, None, :]).reshape(w_n.size, -1)
    response = np.empty((outputs * inputs, w.size), complex)
    chunk = max(1, _CHUNK_VALUES // max(w_n.size, outputs * inputs, 1))
    for start in range(0, w.size, chunk):
        part = w[start:start + chunk]
        # 1 / (w_j^2 - w^2 + 2 i zeta_j w_j w): numpy's complex division scales
        # the denominator, so 1 / (i 1e-300) near an undamped-like resonance
        # stays finite where re / (re^2 + im^2) would underflow to 0 / 0
        f = 1.0 / ((w_n**2)[:, None] - part[None, :]**2 + 2j * (zeta * w_n)[:, None] * part[None, :])
        f_re, f_im = f.real, f.imag
        # position part r_pos (f_re + i f_im); velocity part r_vel i w (f_re + i f_im)
        response[:, start:start + chunk].real = r_pos.T @ f_re - r_vel.T @ (f_im * part)
        response[:, start:start + chunk].imag = r_pos.T @ f_im + r_vel.T @ (f_re * part)
    return response.reshape(outputs, inputs, w.size) + d[:, :, None]


#: scipy.optimize.brentq's defaults: relative tolerance 4 eps and 100 iterations
_BRENT_RTOL = 4 * np.finfo(float).eps
_BRENT_MAXITER = 100


def brentq_all(f, a, b, fa, fb, xtol, rtol=_BRENT_RTOL, maxiter=_BRENT_MAXITER, indexed=False):
    """Brent's root finder on many brackets at once: scipy.optimize.brentq, step for step.

    A loop with many crossovers (or a plant with many anti-resonances) has
    one bracket per root.  Here every bracket runs its own copy of scipy's
    brentq (`_brent_search`, a transcription of scipy/optimize/Zeros/brentq.c:
    inverse quadratic or secant step when it stays well inside the bracket,
    bisection otherwise), and `f` is called once per round for all the
    brackets still open, where brentq calls it once per bracket and step.
    The roots are those of brentq, to its tolerance.

    Parameters
    ----------
    f : callable
        x (1-D float array) -> f(x), real, same shape.
    a, b : array_like
        Bracket ends, shape (n,).
    fa, fb : array_like
        f at `a` and `b`, of opposite signs (a zero at an end is that root).
    xtol : float or array_like
        Absolute tolerance of each root; the search stops once the bracket
        is narrower than xtol + rtol |x|, as brentq's.
    rtol : float
    maxiter : int
        As brentq's.
    indexed : bool
        Call ``f(x, which)`` instead, `which` (int array, shape like x) the
        index of the bracket each abscissa belongs to: the brackets of many
        functions (one per sample of a batch) searched together.

    Returns
    -------
    ndarray
        The roots, shape (n,).

    Raises
    ------
    ValueError
        If an end does not bracket a root, or `f` returns nan (as brentq).
    RuntimeError
        If a bracket is not narrowed within `maxiter` iterations (as brentq).
    """
    a, b, fa, fb = (np.array(v, float, ndmin=1) for v in (a, b, fa, fb))
    xtol = np.broadcast_to(np.asarray(xtol, float), a.shape)
    _check_brent_values(a, fa)
    _check_brent_values(b, fb)

    def values(x, which):
        fx = np.asarray(f(x, which) if indexed else f(x), float)
        _check_brent_values(x, fx)
        return fx

    searches = [_brent_search(*ends, rtol, maxiter) for ends in zip(a.tolist(), b.tolist(), fa.tolist(),
                                                                     fb.tolist(), xtol.tolist())]
    return np.array(in_lockstep(searches, values), float)


def _brent_search(xpre, xcur, fpre, fcur, xtol, rtol, maxiter):
    """scipy's brentq on one bracket [xpre, xcur] (f = fpre, fcur there), statement for statement
    scipy/optimize/Zeros/brentq.c, as a generator for `in_lockstep`: it yields each abscissa, is sent
    f there, and returns the root.
    """
    if fpre == 0:
        return xpre
    if fcur == 0:
        return xcur
    if math.copysign(1.0, fpre) == math.copysign(1.0, fcur):
        raise ValueError("f(a) and f(b) must have different signs")
    xblk = fblk = spre = scur = 0.0
    for _ in range(maxiter):
        # the root lies between xcur (the best estimate) and xblk; brentq.c's
        # signbit test, for values already known to be nonzero (and not nan)
        if fpre != 0 and fcur != 0 and (fpre < 0) != (fcur < 0):
            xblk, fblk = xpre, fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = (xtol + rtol * abs(xcur)) / 2
        sbis = (xblk - xcur) / 2
        if fcur == 0 or abs(sbis) < delta:
            return xcur
        abs_spre = abs(spre)
        if abs_spre > delta and abs(fcur) < abs(fpre):
            try:
                if xpre == xblk:
                    stry = -fcur * (xcur - xpre) / (fcur - fpre)      # secant
                else:                                                 # inverse quadratic
                    dpre = (fpre - fcur) / (xpre - xcur)
                    dblk = (fblk - fcur) / (xblk - xcur)
                    stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            except ZeroDivisionError:
                # C's inf or nan there fails the test below: brentq bisects
                stry = math.inf
            bound = 3 * abs(sbis) - delta
            if 2 * abs(stry) < (abs_spre if abs_spre < bound else bound):
                spre, scur = scur, stry         # a good short step
            else:
                spre = scur = sbis              # bisect
        else:
            spre = scur = sbis                  # bisect
        xpre, fpre = xcur, fcur
        if abs(scur) > delta:
            xcur += scur
        else:
            xcur += delta if sbis > 0 else -delta
        fcur = yield xcur
    raise RuntimeError(f"Failed to converge after {maxiter} iterations.")


def _check_brent_values(x, fx):
    """Raise as brentq does on a nan value of f."""
    bad = np.isnan(fx)
    if bad.any():
        raise ValueError(f"The function value at x={x[bad][0]:f} is NaN; solver cannot continue.")


def in_lockstep(searches, function):
    """Run scalar searches side by side, `function` evaluated once per round for all of them.

    Each search is the scalar algorithm written as a generator, so that it
    reads (and computes, in the same floating-point operations) as the
    original; only the function evaluations are gathered.

    Parameters
    ----------
    searches : list of generator
        Each yields the abscissa it needs next, is sent the value there, and
        returns its result.
    function : callable
        (x, which) -> values: x a 1-D float array of abscissae, which (int
        array) the index in `searches` of the search that asked for each.

    Returns
    -------
    list
        Each search's result.
    """
    results = [None] * len(searches)
    asked = {}
    for n, search in enumerate(searches):
        try:
            asked[n] = next(search)
        except StopIteration as stop:
            results[n] = stop.value
    while asked:
        which = list(asked)
        values = function(np.array([asked[n] for n in which], float), np.array(which, int))
        for n, value in zip(which, np.asarray(values, float).tolist()):
            try:
                asked[n] = searches[n].send(value)
            except StopIteration as stop:
                results[n] = stop.value
                del asked[n]
    return results


def check_band(band):
    """`band` as (low, high) floats with 0 < low < high < inf (rad/s)."""
    try:
        lo, hi = (float(x) for x in band)
    except (TypeError, ValueError):
        raise ValueError(f"band must be (low, high) with 0 < low < high rad/s, got {band!r}") from None
    if not (0 < lo < hi < np.inf):
        raise ValueError(f"band must be (low, high) with 0 < low < high < inf rad/s, got {band!r}")
    return lo, hi


def check_signal(system, kind, name):
    labels = system.output_labels if kind == "output" else system.input_labels
    if name not in labels:
        raise ValueError(f"{kind} {name!r} is not an {kind} of {system.name!r}; its {kind}s are "
                         f"{', '.join(labels)}")
    return labels.index(name)


def anti_resonances(system, output, input, band=None):
    """Real zeros (rad/s) of the undamped response of one pair, between its poles.

    The undamped response D + sum_j r_j / (w_j^2 - w^2) (r_j = c_j b_j) is
    monotone between consecutive contributing poles, so each sign change
    brackets one anti-resonance; found with Brent's method.
    """
    check_modal_plant(system)
    o, i = check_signal(system, "output", output), check_signal(system, "input", input)
    return _anti_resonances(_modal_data(system), o, i, band)


def _anti_resonances(data, o, i, band=None):
    """`anti_resonances` of pair (o, i) of the checked plant whose `_modal_data` is `data`."""
    poles, r, rigid, direct = _undamped_terms(data, o, i)
    squared = poles**2

    def undamped(w):
        # one row per frequency, each summed as for one frequency alone (w^2 as w * w: an
        # anti-resonance may differ in its last bit from a scalar search's, which squares by pow)
        w = np.asarray(w, float)
        out = np.empty(w.size)
        rows = max(1, _CHUNK_VALUES // max(squared.size, 1))
        for start in range(0, w.size, rows):
            out[start:start + rows] = _undamped_sum(w[start:start + rows], squared, r, rigid, direct)
        return out

    a, bb, hi = _pole_brackets(poles, rigid)
    fa, fb = undamped(a), undamped(bb)
    signed = np.sign(fa) != np.sign(fb)
    zeros = brentq_all(undamped, a[signed], bb[signed], fa[signed], fb[signed], xtol=1e-15 * hi[signed],
                       rtol=4 * np.finfo(float).eps) if np.any(signed) else np.zeros(0)
    if band is not None:
        zeros = zeros[(zeros >= band[0]) & (zeros <= band[1])]
    return zeros


def _undamped_terms(data, o, i):
    """The undamped response of pair (o, i): D + sum_j r_j / (w_j^2 - w^2) - rigid / w^2.

    Returns (w_j in increasing order, r_j, rigid, D); only the poles the
    pair drives and sees (|r_j| above 1e-12 of the largest).
    """
    w_n, _, c_pos, c_vel, b, d = data
    residues = (c_pos[o] + c_vel[o]) * b[:, i]      # rate outputs: zeros where the position's are
    scale = np.abs(residues).max() if residues.size else 0.0
    keep = (np.abs(residues) > 1e-12 * scale) & (w_n > 0)
    poles, r = w_n[keep], residues[keep]
    rigid = np.sum(((np.abs(residues) > 1e-12 * scale) & (w_n == 0)).astype(float) * residues)
    order = np.argsort(poles)
    direct = d[o, i] if not np.any(c_vel[o]) else 0.0
    return poles[order], r[order], rigid, direct


def _undamped_sum(w, squared, r, rigid, direct):
    """The undamped response at frequencies `w` (n,): `squared` and `r` of shape (P,) or (n, P)
    (one row per frequency: a batch of plants), `rigid` and `direct` scalars or (n,)."""
    return direct - rigid / w**2 + np.sum(r / (squared - w[:, None]**2), axis=1)


def _pole_brackets(poles, rigid):
    """The brackets between consecutive `poles` (increasing; from 1e-3 of the first, with a rigid
    term), a hair inside them, each holding at most one anti-resonance: (low ends, high ends, upper
    poles)."""
    edges = np.concatenate([[poles[0] * 1e-3] if rigid else [], poles]) if poles.size else np.zeros(0)
    lo, hi = edges[:-1], edges[1:]
    apart = hi - lo > 1e-12 * hi
    lo, hi = lo[apart], hi[apart]
    return lo * (1 + 1e-12), hi * (1 - 1e-12), hi


def frequency_grid(system, band=None, points=1000):
    """Log-spaced grid over `band` plus every modal frequency, half-power point and anti-resonance.

    Parameters
    ----------
    system : control.StateSpace
        A plant from `statespace.plant`.
    band : (float, float), optional
        rad/s; default a decade below the first flexible mode to a decade
        above the last.
    points : int
        Log-spaced points before the modal ones are added, 2 ..
        `statespace.limits.MAX_FREQUENCY_POINTS`.
    """
    check_modal_plant(system)
    points = count_at_least("points", points, 2, "log-spaced frequencies", maximum=MAX_FREQUENCY_POINTS)
    return _frequency_grid(_modal_data(system), band, points)


def _frequency_grid(data, band, points, anti=None):
    """`frequency_grid` of the checked plant whose `_modal_data` is `data` (`points` checked).

    `anti`: the anti-resonances of a SISO plant, when already found (a batch finds them together).
    """
    w_n, zeta, *_, d = data
    flexible = w_n[w_n > 0]
    if band is None:
        band = (0.1 * flexible.min(), 10 * flexible.max()) if flexible.size else (1e-3, 1e3)
    lo, hi = check_band(band)
    special = [flexible, flexible * (1 - zeta[w_n > 0]), flexible * (1 + zeta[w_n > 0])]
    outputs, inputs = d.shape
    if anti is not None:
        special.append(anti)
    else:
        for o in range(outputs):
            for i in range(inputs):
                special.append(_anti_resonances(data, o, i))
    grid = np.concatenate([np.geomspace(lo, hi, points)] + special)
    grid = np.unique(grid[(grid >= lo) & (grid <= hi)])
    return grid


def check_frequencies(omega, limit=MAX_FREQUENCY_POINTS):
    """`omega` as a 1-D float array of finite frequencies > 0 (rad/s), at most `limit` of them.

    The default grid (`points` log-spaced plus every modal frequency, its
    half-power points and anti-resonances) may hold more than
    MAX_FREQUENCY_POINTS; it is checked with ``limit=None``, the response's
    size being bounded by MAX_RESPONSE_VALUES.
    """
    try:
        omega = np.asarray(omega, float)
    except (TypeError, ValueError):
        raise ValueError(f"omega must be a 1-D array of finite frequencies > 0 rad/s, got {omega!r}") from None
    if omega.ndim != 1 or omega.size == 0 or np.any(~np.isfinite(omega)) or np.any(omega <= 0):
        raise ValueError("omega must be a non-empty 1-D array of finite frequencies > 0 rad/s")
    if limit is not None and omega.size > limit:
        raise ValueError(f"omega has {omega.size} frequencies, more than {limit} "
                         f"(statespace.limits.MAX_FREQUENCY_POINTS)")
    return omega


def frequency_response(system, omega=None, band=None, points=1000):
    """The exact frequency response of a modal plant.

    Parameters
    ----------
    system : control.StateSpace
        A continuous plant from `statespace.plant` (any outputs and inputs).
    omega : array_like, optional
        Frequencies (rad/s), 1-D, finite, > 0.  Default:
        `frequency_grid(system, band, points)`.  At most
        `statespace.limits.MAX_RESPONSE_VALUES` complex values (outputs x
        inputs x frequencies) in all.

    Returns
    -------
    control.FrequencyResponseData
        Response of every pair, with the system's signal names.

    Examples
    --------
    >>> from statespace import Satellite, plant, frequency_response
    >>> g = plant(Satellite.ats_d(), modes=4)
    >>> response = frequency_response(g)
    >>> response.frdata.shape[:2]
    (7, 3)
    """
    check_modal_plant(system)
    omega = check_frequencies(frequency_grid(system, band, points), limit=None) if omega is None \
        else check_frequencies(omega)
    pairs = system.noutputs * system.ninputs
    if pairs * omega.size > MAX_RESPONSE_VALUES:
        raise ValueError(f"omega: {omega.size} frequencies x {pairs} input/output pairs is more than the "
                         f"{MAX_RESPONSE_VALUES} values one response may hold "
                         f"(statespace.limits.MAX_RESPONSE_VALUES); select fewer pairs or frequencies")
    values = evaluate(system, omega)
    return control.FrequencyResponseData(values, omega, inputs=system.input_labels,
                                         outputs=system.output_labels, name=system.name)
