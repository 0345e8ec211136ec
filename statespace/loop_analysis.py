"""Loop analysis of a flexible plant from its dense, resonance-aware frequency response.

A lightly damped plant has several gain and phase crossovers; margins found
from polynomial roots of a high-order transfer function (python-control's
`stability_margins` for continuous systems) are unreliable, and `margin`
reports only the first crossover.  Here every crossover is bracketed on the
plant's modal grid (`statespace.frequency_grid`, which holds every modal
frequency and anti-resonance) and refined with Brent's method on the exact
loop gain.  Closed-loop stability is decided from the eigenvalues of the
closed-loop state matrix.
"""

__all__ = ["LoopAnalysis", "analyze_loop", "Crossover", "ModalMargin"]

from dataclasses import dataclass

import control
import numpy as np
from scipy.optimize import brentq, minimize_scalar

from .frequency_response import check_signal, check_frequencies, evaluate, frequency_grid
from .plant import check_modal_plant, modal_parameters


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
    return control.ss(a_min, b_min, c_min, system.D)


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
        Grid; default the plant's modal grid over `band`, densified.

    Returns
    -------
    LoopAnalysis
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
    if omega is None:
        base = frequency_grid(pair, band, points=4000)
        omega = check_frequencies(np.unique(np.concatenate([base, np.sqrt(base[1:] * base[:-1])])), limit=None)
    else:
        omega = check_frequencies(omega)

    def loop_at(w):
        w = np.atleast_1d(np.asarray(w, float))
        return evaluate(pair, w)[0, 0] * np.asarray(controller(1j * w)).reshape(-1)

    closed = control.feedback(_coupled_blocks(pair) * controller, 1)
    poles = np.linalg.eigvals(control.ss(closed).A)
    w_n, _ = modal_parameters(plant_system)
    return _analysis(loop_at, omega, w_n[w_n > 0], bool(np.all(poles.real < 0)))


def _analysis(loop_at, omega, modal_frequencies, stable):
    """Every crossover and margin of the loop `loop_at` (rad/s -> complex array), bracketed on `omega`."""
    loop = loop_at(omega)
    magnitude = np.abs(loop)

    gain_crossovers = []
    log_gain = np.log(magnitude)
    for k in np.nonzero(np.sign(log_gain[:-1]) != np.sign(log_gain[1:]))[0]:
        w = brentq(lambda x: np.log(np.abs(loop_at(x)[0])), omega[k], omega[k + 1], xtol=1e-14 * omega[k])
        value = loop_at(w)[0]
        phase = _wrap_deg(np.angle(value))
        # the phase distance to -180 degrees, whichever way is shorter
        gain_crossovers.append(Crossover(w, abs(value), phase, 180.0 - abs(phase)))
    phase_crossovers = []
    imag = loop.imag
    for k in np.nonzero((np.sign(imag[:-1]) != np.sign(imag[1:])) & (loop.real[:-1] < 0)
                        & (loop.real[1:] < 0))[0]:
        w = brentq(lambda x: loop_at(x)[0].imag, omega[k], omega[k + 1], xtol=1e-14 * omega[k])
        value = loop_at(w)[0]
        phase_crossovers.append(Crossover(w, abs(value), _wrap_deg(np.angle(value)),
                                          -20 * np.log10(abs(value))))

    gm = min((c.margin for c in phase_crossovers), key=abs, default=np.inf)
    pm = min((c.margin for c in gain_crossovers), default=np.inf)
    # a delay only adds lag: at a crossover of phase p it reaches -180 degrees
    # after a lag of (p + 180) mod 360
    delays = [np.radians((c.phase_deg + 180.0) % 360.0) / c.omega_rad_s for c in gain_crossovers]
    dm = min(delays, default=np.inf)

    def peak_of(function):
        values = function(loop)
        k = int(np.argmax(values))
        peak_w, peak = omega[k], values[k]
        if 0 < k < omega.size - 1:
            result = minimize_scalar(lambda x: -function(loop_at(x))[0], bounds=(omega[k - 1], omega[k + 1]),
                                     method="bounded", options={"xatol": 1e-12 * omega[k]})
            if -result.fun > peak:
                peak_w, peak = float(result.x), float(-result.fun)
        return float(peak), float(peak_w)

    peak, peak_w = peak_of(lambda value: 1 / np.abs(1 + value))
    complementary, complementary_w = peak_of(lambda value: np.abs(value / (1 + value)))
    at_modes = loop_at(modal_frequencies) if modal_frequencies.size else np.zeros(0, complex)
    modal = tuple(ModalMargin(n + 1, float(modal_frequencies[n]), float(20 * np.log10(abs(at_modes[n]))),
                              _wrap_deg(np.angle(at_modes[n])), float(abs(1 + at_modes[n])))
                  for n in range(modal_frequencies.size))
    return LoopAnalysis(omega, loop, tuple(gain_crossovers), tuple(phase_crossovers), float(gm), float(pm),
                        float(dm), peak, peak_w, modal, stable, complementary, complementary_w)
