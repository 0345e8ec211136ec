"""Loop analysis of a flexible plant from its dense, resonance-aware frequency response.

A lightly damped plant has several gain and phase crossovers; margins found
from polynomial roots of a high-order transfer function (python-control's
`stability_margins` for continuous systems) are unreliable, and `margin`
reports only the first crossover.  Here every crossover is bracketed on the
plant's modal grid (`statespace.frequency_grid`, which holds every modal
frequency and anti-resonance) and refined with Brent's method on the exact
loop gain, all crossovers of one kind at once (`brentq_all`: scipy's
brentq step for step on every bracket, the loop evaluated once per step for
all of them); the |S| and |T| peaks likewise, with scipy's bounded scalar
minimization.  Closed-loop stability is decided from the eigenvalues of the
closed-loop state matrix.
"""

__all__ = ["enclosing_decades", "LoopAnalysis", "analyze_loop", "Crossover", "ModalMargin"]

from dataclasses import dataclass

import control
import numpy as np

from .frequency_response import _frequency_grid, _modal_data, brentq_all, check_signal, check_frequencies, \
    in_lockstep, seen_blocks, siso_evaluator
from .plant import check_modal_plant


@dataclass(frozen=True)
class Crossover:
    """A gain crossover (|L| = 1) or phase crossover (L real and negative).

    Attributes
    ----------
    omega_rad_s : float
    gain : float
        |L| there.
    phase_deg : float
        Phase of L, wrapped to (-180, 180].
    margin : float
        Phase margin in degrees (gain crossover: 180 - |phase|, the phase
        change either way that reaches -180) or gain margin in dB (phase
        crossover: -20 log10 |L|, negative where a gain decrease would reach -1).
    """

    omega_rad_s: float
    gain: float
    phase_deg: float
    margin: float


@dataclass(frozen=True)
class ModalMargin:
    """The loop at one flexible mode's natural frequency.

    Attributes
    ----------
    n : int
        Flexible mode number (1 = lowest of the plant).
    omega_rad_s : float
    gain_db : float
        20 log10 |L(j w_n)|; negative means the mode is gain stabilized by that much.
    phase_deg : float
    distance_to_critical : float
        |1 + L(j w_n)|.
    """

    n: int
    omega_rad_s: float
    gain_db: float
    phase_deg: float
    distance_to_critical: float


@dataclass(frozen=True)
class LoopAnalysis:
    """Margins of a SISO loop L = K P (negative feedback).

    Attributes
    ----------
    omega : ndarray
        The frequency grid used (rad/s).
    loop : ndarray of complex
        L(j omega) on it.
    gain_crossovers, phase_crossovers : tuple of Crossover
    gain_margin_db : float
        Smallest gain margin over the phase crossovers (inf if none).
    phase_margin_deg : float
        Smallest phase margin over the gain crossovers (inf if none).
    delay_margin_s : float
        Smallest pure time delay that brings a gain crossover to -180
        degrees: min over crossovers of ((phase + 180) mod 360) / w_c, in
        radians per rad/s (inf if none).
    sensitivity_peak : float
        max |1 / (1 + L)| and `sensitivity_peak_omega` where it occurs.
    complementary_sensitivity_peak : float
        max |L / (1 + L)| and `complementary_sensitivity_peak_omega` where it occurs.
    modal_margins : tuple of ModalMargin
    closed_loop_stable : bool
        From the eigenvalues of the closed-loop state matrix.
    """

    omega: np.ndarray
    loop: np.ndarray
    gain_crossovers: tuple
    phase_crossovers: tuple
    gain_margin_db: float
    phase_margin_deg: float
    delay_margin_s: float
    sensitivity_peak: float
    sensitivity_peak_omega: float
    modal_margins: tuple
    closed_loop_stable: bool
    complementary_sensitivity_peak: float = np.nan
    complementary_sensitivity_peak_omega: float = np.nan


def _wrap_deg(phase_rad):
    """Phase in degrees, wrapped to [-180, 180)."""
    return float((np.degrees(phase_rad) + 180.0) % 360.0 - 180.0)


def _coupled_blocks(system):
    """A minimal modal realization of the SISO `system`: blocks it neither drives nor sees dropped,
    blocks of one natural frequency and damping merged into one.

    In modal form such a block is decoupled exactly (a symmetric mode in the
    torque -> attitude pair, the rigid translation); its undamped or lightly
    damped poles would otherwise decide the closed loop's stability.  Blocks
    with the same (w, zeta) (the three rigid rotations of a three-axis
    plant, a repeated frequency of a symmetric satellite) act as one: their
    residues add, and the copies a single loop cannot reach would otherwise
    stay at their open-loop poles.
    """
    return control.ss(*_coupled_matrices(system))


def _coupled_matrices(system):
    """The matrices A, B, C, D of `_coupled_blocks(system)`."""
    a = np.asarray(system.A, float)
    b = np.asarray(system.B, float)[1::2, 0]
    c = np.asarray(system.C, float)[0]
    position, velocity = c[0::2] * b, c[1::2] * b
    residue = np.abs(position) + np.abs(velocity)
    coupled = residue > 1e-12 * residue.max()
    stiffness, damping = -a[1::2, 0::2].diagonal(), -a[1::2, 1::2].diagonal()
    groups = {}
    for j in np.flatnonzero(coupled):
        groups.setdefault((stiffness[j], damping[j]), []).append(j)
    n = len(groups)
    a_min, b_min, c_min = np.zeros((2 * n, 2 * n)), np.zeros((2 * n, 1)), np.zeros((1, 2 * n))
    for k, ((w2, two_zeta_w), members) in enumerate(groups.items()):
        a_min[2 * k, 2 * k + 1] = 1.0
        a_min[2 * k + 1, 2 * k], a_min[2 * k + 1, 2 * k + 1] = -w2, -two_zeta_w
        b_min[2 * k + 1, 0] = 1.0
        c_min[0, 2 * k], c_min[0, 2 * k + 1] = position[members].sum(), velocity[members].sum()
    return a_min, b_min, c_min, np.asarray(system.D, float)


def check_damped_pair(data, label, output, input):
    """Refuse a pair that sees an undamped flexible mode (zeta = 0): its loop gain is infinite at
    that mode's frequency, where every grid of the analysis has a point.  `data`: the pair's
    `_modal_data`."""
    w_n, zeta = data[0], data[1]
    seen, _, _ = seen_blocks(data)
    undamped = seen & (w_n > 0) & (zeta == 0)
    if np.any(undamped):
        raise ValueError(f"{label}: the {output}/{input} pair has undamped flexible modes (zeta = 0 at "
                         f"{', '.join(f'{w:.6g}' for w in w_n[undamped][:3])} rad/s"
                         f"{', ...' if undamped.sum() > 3 else ''}): the loop gain is infinite at their "
                         f"frequencies and the margins are not defined there; accepted zeta is > 0 for a "
                         f"loop analysis (1e-6 is enough)")


def _closed_loop_matrix(pair, controller):
    """State matrix of the loop `controller` -> `pair` closed by unit negative feedback.

    That of ``control.feedback(_coupled_blocks(pair) * controller, 1)``, entry for
    entry: the same series and feedback formulas of python-control (controller
    states first), written out for SISO systems without building the
    intermediate systems.
    """
    return _closed_loop_of(_coupled_matrices(pair), _realization(controller))


def _realization(controller):
    """(A, B, C, D) of the controller as python-control's series connection realizes it."""
    k = control.ss(controller)
    return tuple(np.asarray(m, float) for m in (k.A, k.B, k.C, k.D))


def _closed_loop_of(plant_matrices, controller_matrices):
    """`_closed_loop_matrix` from the pair's `_coupled_matrices` and the controller's `_realization`."""
    a_p, b_p, c_p, d_p = plant_matrices
    a_k, b_k, c_k, d_k = controller_matrices
    # series P K: x = (x_K, x_P), u_P = y_K
    a = np.block([[a_k, np.zeros((a_k.shape[0], a_p.shape[1]))], [b_p @ c_k, a_p]])
    b = np.concatenate((b_k, b_p @ d_k), axis=0)
    c = np.concatenate((d_p @ c_k, c_p), axis=1)
    d = d_p @ d_k
    # u = r - y: A - B (1 + D)^-1 C
    f = np.eye(1) + np.ones((1, 1)) @ d
    if not f[0, 0]:
        raise ValueError("I - sign * D2 * D1 is singular to working precision.")     # as python-control
    gain = np.linalg.solve(f, np.ones((1, 1)))
    return a + -1 * b @ gain @ c        # python-control's A1 + sign * B1 @ E_D2 @ C1, operation for operation


def analyze_loop(plant_system, controller, output="attitude", input="torque", omega=None, band=None):
    """Loop gain, all crossovers and margins of the loop controller -> plant.

    Parameters
    ----------
    plant_system : control.StateSpace
        A continuous plant from `statespace.plant`.
    controller : control.LTI
        Continuous SISO controller from the measured `output` to the
        commanded `input` (u = -K y), e.g. PD with roll-off.
    output, input : str
        The plant pair in the loop.
    omega : array_like, optional
        Grid; default the plant's modal grid over `band`, densified, and
        widened by whole decades beyond it where |L| is still near 1 at its
        edges (`enclosing_decades`): a slow controller's rigid-body crossover
        below the first mode, or a fast one's above the last, is never left
        outside the grid.
    band : (float, float), optional
        rad/s; default a decade below the first flexible mode to a decade above the last.

    Returns
    -------
    LoopAnalysis

    Raises
    ------
    ValueError
        For bad arguments, and for a flexible mode of the pair with zeta = 0
        (its loop gain is infinite at a grid point: give zeta > 0).
    """
    if isinstance(plant_system, control.StateSpace) and not control.isctime(plant_system, strict=True):
        raise ValueError(f"plant_system is discrete-time (dt = {plant_system.dt!r} s): analyze_loop takes "
                         f"the continuous plant and controller; for the sampled loop give the continuous "
                         f"plant and a discrete controller to statespace.sampled_loop.analyze_sampled_loop")
    check_modal_plant(plant_system, "plant_system")
    if not isinstance(controller, control.LTI) or not control.isctime(controller) \
            or controller.ninputs != 1 or controller.noutputs != 1:
        raise ValueError(f"controller must be a continuous-time SISO control.LTI system, got {controller!r}")
    o = check_signal(plant_system, "output", output)
    i = check_signal(plant_system, "input", input)
    pair = plant_system[o, i]
    data = _modal_data(pair)       # the pair's modal form, read once (the plant is checked above)
    check_damped_pair(data, "plant_system", output, input)
    default_grid = omega is None
    if omega is None:
        omega = _default_grid(data, band)
    else:
        omega = check_frequencies(omega)

    pair_at = siso_evaluator(data)      # the refinements evaluate the loop a few dozen times
    controller_at = _response_of(controller)

    def loop_at(w):
        w = np.atleast_1d(np.asarray(w, float))
        return pair_at(w) * controller_at(1j * w)

    if default_grid:
        omega = np.unique(np.concatenate([omega, enclosing_decades(loop_at, omega[0], omega[-1])]))
    poles = np.linalg.eigvals(_closed_loop_matrix(pair, controller))
    w_n = data[0]
    return _analysis(loop_at, omega, w_n[w_n > 0], bool(np.all(poles.real < 0)))


def _default_grid(data, band, anti=None):
    """The plant's modal grid (4000 log-spaced points) over `band`, with the midpoint of each interval.

    `data`: the SISO pair's `_modal_data`; `anti`: its anti-resonances, when found already."""
    base = _frequency_grid(data, band, points=4000, anti=anti)
    return check_frequencies(np.unique(np.concatenate([base, np.sqrt(base[1:] * base[:-1])])), limit=None)


#: |L| beyond which a band edge cannot have a gain crossover beyond it nearby: the loop's gain must
#: change by this factor (20 dB) between the edge and any crossover outside
_EDGE_GAIN = 10.0
#: decades a band is widened at most, each way
_MOST_DECADES = 12
#: log-spaced points per decade of the widening
_POINTS_PER_DECADE = 200


def enclosing_decades(loop_at, low, high, upper_limit=None):
    """The extra frequencies, below `low` and above `high`, that hold every gain crossover outside them.

    The band is widened a decade at a time until |L| > 10 at its lower edge
    and |L| < 1/10 at its upper edge (or `upper_limit`, or 12 decades, is
    reached): outside the modes the loop's gain varies smoothly (the
    rigid-body 1/(J w^2) below, the plant's and controller's roll-off above),
    so a crossover there lies within the decades added.

    Parameters
    ----------
    loop_at : callable
        omega (rad/s, array) -> L(j omega) (complex array).
    low, high : float
        The band, rad/s.
    upper_limit : float, optional
        No frequency above it (the Nyquist frequency of a sampled loop).

    Returns
    -------
    ndarray
        Log-spaced frequencies (200 per decade) in the decades added; empty when none is needed.
    """
    lowest, highest = _widened_edges(lambda w, sample: loop_at(w), np.array([low], float),
                                     np.array([high], float), upper_limit)
    return _decades_between(low, high, lowest[0], highest[0])


def _widened_edges(loop_at, low, high, upper_limit=None):
    """`enclosing_decades`' widened bands of many loops, every band widened in the same rounds.

    `loop_at(omega, sample)`: the loop of `sample[k]` at `omega[k]`; `low`,
    `high`: each loop's band (arrays).  Returns (lowest, highest), arrays.
    """
    lowest, highest = low.copy(), high.copy()
    widening = np.arange(low.size)
    for _ in range(_MOST_DECADES):
        # NaN keeps widening, as a failed test of the edge would
        widening = widening[~(np.abs(loop_at(lowest[widening], widening)) > _EDGE_GAIN)]
        if not widening.size:
            break
        lowest[widening] /= 10
    widening = np.arange(high.size)
    for _ in range(_MOST_DECADES):
        gain = np.abs(loop_at(highest[widening], widening))
        below = highest[widening] < upper_limit if upper_limit is not None else True
        widening = widening[~(gain < 1 / _EDGE_GAIN) & below]
        if not widening.size:
            break
        highest[widening] *= 10
    if upper_limit is not None:
        highest = np.minimum(highest, upper_limit)
    return lowest, highest


def _decades_between(low, high, lowest, highest):
    """`enclosing_decades`' frequencies once the band [low, high] is widened to [lowest, highest]."""
    parts = []
    if lowest < low:
        parts.append(np.geomspace(lowest, low, int(_POINTS_PER_DECADE * np.log10(low / lowest)) + 2))
    if highest > high:
        parts.append(np.geomspace(high, highest, int(_POINTS_PER_DECADE * np.log10(highest / high)) + 2))
    return np.concatenate(parts) if parts else np.empty(0)


def _response_of(controller):
    """s (complex array) -> K(s), shape like s: the SISO `controller`'s response.

    A transfer function is evaluated as python-control evaluates it (Horner
    on numerator and denominator, the same operations in the same order, so
    the same values), without the per-call overhead of ``controller(s)``.
    """
    if not isinstance(controller, control.TransferFunction):
        return lambda s: np.asarray(controller(s)).reshape(-1)
    numerator, denominator = controller.num_array[0, 0], controller.den_array[0, 0]

    def horner(coefficients, s):
        # numpy.polyval's loop (y = y * s + c), in place: the same operations, no temporaries
        y = np.zeros_like(s)
        for c in coefficients:
            y *= s
            y += c
        return y

    def response(s):
        s = np.atleast_1d(s).astype(complex, copy=False)
        with np.errstate(all="warn"):        # python-control warns at a pole
            return horner(numerator, s) / horner(denominator, s)
    return response


def _bounded_minimum(a, b, xatol, maxiter=500):
    """scipy's ``minimize_scalar(method="bounded")`` (Brent's fminbound: golden section with
    parabolic steps), statement for statement, as a generator for `in_lockstep`.

    Yields each abscissa to evaluate and is sent the objective there; returns
    (x, f(x)) of the minimum, as minimize_scalar's ``x`` and ``fun``.
    """
    sqrt_eps = np.sqrt(2.2e-16)
    golden_mean = 0.5 * (3.0 - np.sqrt(5.0))
    fulc = a + golden_mean * (b - a)
    nfc, xf = fulc, fulc
    rat = e = 0.0
    x = xf
    fx = yield x
    num = 1
    ffulc = fnfc = fx
    xm = 0.5 * (a + b)
    tol1 = sqrt_eps * np.abs(xf) + xatol / 3.0
    tol2 = 2.0 * tol1
    while np.abs(xf - xm) > (tol2 - 0.5 * (b - a)):
        golden = 1
        # a parabola through the three best points, once the steps are large enough
        if np.abs(e) > tol1:
            golden = 0
            r = (xf - nfc) * (fx - ffulc)
            q = (xf - fulc) * (fx - fnfc)
            p = (xf - fulc) * q - (xf - nfc) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = np.abs(q)
            r = e
            e = rat
            # its minimum, if well inside the interval and a smaller step than the one before last
            if (np.abs(p) < np.abs(0.5 * q * r)) and (p > q * (a - xf)) and (p < q * (b - xf)):
                rat = (p + 0.0) / q
                x = xf + rat
                if ((x - a) < tol2) or ((b - x) < tol2):
                    si = np.sign(xm - xf) + ((xm - xf) == 0)
                    rat = tol1 * si
            else:
                golden = 1
        if golden:      # a golden-section step into the larger part
            if xf >= xm:
                e = a - xf
            else:
                e = b - xf
            rat = golden_mean * e

        si = np.sign(rat) + (rat == 0)
        x = xf + si * np.maximum(np.abs(rat), tol1)
        fu = yield x
        num += 1

        if fu <= fx:
            if x >= xf:
                a = xf
            else:
                b = xf
            fulc, ffulc = nfc, fnfc
            nfc, fnfc = xf, fx
            xf, fx = x, fu
        else:
            if x < xf:
                a = x
            else:
                b = x
            if (fu <= fnfc) or (nfc == xf):
                fulc, ffulc = nfc, fnfc
                nfc, fnfc = x, fu
            elif (fu <= ffulc) or (fulc == xf) or (fulc == nfc):
                fulc, ffulc = x, fu

        xm = 0.5 * (a + b)
        tol1 = sqrt_eps * np.abs(xf) + xatol / 3.0
        tol2 = 2.0 * tol1
        if num >= maxiter:
            break
    return xf, fx


def _analysis(loop_at, omega, modal_frequencies, stable):
    """Every crossover and margin of the loop `loop_at` (rad/s -> complex array), bracketed on `omega`."""
    return _batch_analysis(lambda x, sample: loop_at(x), [omega], [modal_frequencies], [stable])[0]


#: the |S| and |T| peaks as functions of L
_PEAKS = (lambda value: 1 / np.abs(1 + value), lambda value: np.abs(value / (1 + value)))


def _batch_analysis(loop_at, omegas, modal_frequencies, stable):
    """`_analysis` of many loops at once, every search of every loop refined together.

    Parameters
    ----------
    loop_at : callable
        (omega, sample) -> L: omega (rad/s) and sample (int) arrays of one
        shape, the loop of `sample[k]` at `omega[k]` (complex array).
    omegas, modal_frequencies : list of ndarray
        Each loop's grid and flexible modal frequencies (rad/s).
    stable : list of bool
        Each closed loop's stability.

    Returns
    -------
    list of LoopAnalysis
    """
    count = len(omegas)
    sizes = np.array([w.size for w in omegas], int)
    starts = np.concatenate([[0], np.cumsum(sizes)])
    sample = np.repeat(np.arange(count), sizes)
    omega = np.concatenate(omegas) if count else np.zeros(0)
    loop = loop_at(omega, sample)
    within = sample[:-1] == sample[1:]          # neighbours on one loop's grid

    # |L| = 1 between grid points where log |L| changes sign; all refined together
    log_gain = np.log(np.abs(loop))
    k = np.nonzero(within & (np.sign(log_gain[:-1]) != np.sign(log_gain[1:])))[0]
    owner = sample[k]
    gain_w = brentq_all(lambda x, which: np.log(np.abs(loop_at(x, owner[which]))), omega[k], omega[k + 1],
                        log_gain[k], log_gain[k + 1], xtol=1e-14 * omega[k], indexed=True)
    gain_crossovers = [[] for _ in range(count)]
    for s, w, value in zip(owner.tolist(), gain_w, loop_at(gain_w, owner) if k.size else ()):
        phase = _wrap_deg(np.angle(value))
        # the phase distance to -180 degrees, whichever way is shorter
        gain_crossovers[s].append(Crossover(float(w), abs(value), phase, 180.0 - abs(phase)))
    imag = loop.imag
    k = np.nonzero(within & (np.sign(imag[:-1]) != np.sign(imag[1:])) & (loop.real[:-1] < 0)
                   & (loop.real[1:] < 0))[0]
    owner_phase = sample[k]
    phase_w = brentq_all(lambda x, which: loop_at(x, owner_phase[which]).imag, omega[k], omega[k + 1],
                         imag[k], imag[k + 1], xtol=1e-14 * omega[k], indexed=True)
    phase_crossovers = [[] for _ in range(count)]
    for s, w, value in zip(owner_phase.tolist(), phase_w, loop_at(phase_w, owner_phase) if k.size else ()):
        phase_crossovers[s].append(Crossover(float(w), abs(value), _wrap_deg(np.angle(value)),
                                             -20 * np.log10(abs(value))))

    # the |S| and |T| peaks: the grid's largest value, refined between its neighbours
    # (every search side by side, one loop evaluation per step for all)
    results = [[None, None] for _ in range(count)]
    searches, searched = [], []
    for n, function in enumerate(_PEAKS):
        values = function(loop)
        for s in range(count):
            w, v = omega[starts[s]:starts[s + 1]], values[starts[s]:starts[s + 1]]
            j = int(np.argmax(v))
            results[s][n] = (w[j], v[j])
            if 0 < j < w.size - 1:
                searches.append(_bounded_minimum(w[j - 1], w[j + 1], 1e-12 * w[j]))
                searched.append((s, n))
    search_sample = np.array([s for s, _ in searched], int)
    search_peak = np.array([n for _, n in searched], int)

    def objective(x, which):
        value = loop_at(x, search_sample[which])
        return np.where(search_peak[which] == 0, -_PEAKS[0](value), -_PEAKS[1](value))

    for (s, n), (w, minimum) in zip(searched, in_lockstep(searches, objective)):
        if -minimum > results[s][n][1]:
            results[s][n] = (w, -minimum)

    modal_sizes = [w.size for w in modal_frequencies]
    modal_sample = np.repeat(np.arange(count), modal_sizes)
    all_modes = np.concatenate(modal_frequencies) if count else np.zeros(0)
    at_modes = loop_at(all_modes, modal_sample) if all_modes.size else np.zeros(0, complex)
    modal_starts = np.concatenate([[0], np.cumsum(modal_sizes)])

    analyses = []
    for s in range(count):
        gains, phases = tuple(gain_crossovers[s]), tuple(phase_crossovers[s])
        gm = min((c.margin for c in phases), key=abs, default=np.inf)
        pm = min((c.margin for c in gains), default=np.inf)
        # a delay only adds lag: at a crossover of phase p it reaches -180 degrees
        # after a lag of (p + 180) mod 360
        dm = min((np.radians((c.phase_deg + 180.0) % 360.0) / c.omega_rad_s for c in gains), default=np.inf)
        (peak_w, peak), (complementary_w, complementary) = ((float(w), float(v)) for w, v in results[s])
        at = at_modes[modal_starts[s]:modal_starts[s + 1]]
        gain_db = 20 * np.log10(np.abs(at))
        phase_deg = (np.degrees(np.angle(at)) + 180.0) % 360.0 - 180.0      # as _wrap_deg
        distance = np.abs(1 + at)
        modal = tuple(ModalMargin(n + 1, w, g, p, r) for n, (w, g, p, r) in enumerate(zip(
            modal_frequencies[s].tolist(), gain_db.tolist(), phase_deg.tolist(), distance.tolist())))
        seg = slice(starts[s], starts[s + 1])
        analyses.append(LoopAnalysis(omega[seg].copy(), loop[seg].copy(), gains, phases, float(gm), float(pm),
                                     float(dm), peak, peak_w, modal, bool(stable[s]), complementary,
                                     complementary_w))
    return analyses
