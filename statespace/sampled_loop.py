"""Margins of the loop that flies: a discrete controller on the exactly sampled plant.

The controller runs at sample time T: it reads the plant's output at t_k,
and its command, `delay_steps` samples later, is held over a step by the
zero-order hold.  The plant seen by the controller is then exactly the
plant's zero-order-hold discretization, mode by mode (`zoh_blocks`):

    G_d(z) = D + sum_j c_j^T (z I - Phi_j)^-1 Gamma_j b_j,

and the loop L(z) = z^-d K(z) G_d(z) is evaluated on the unit circle
z = exp(j w T), 0 < w <= pi / T, in closed form per 2 x 2 block (no
polynomial of high order is ever formed).  Modes above the Nyquist
frequency fold back into the band: the grid holds every aliased modal
frequency, its half-power points and the folded anti-resonances, so no
resonance peak falls between grid points.  Crossovers are bracketed on the
grid and refined with Brent's method on the exact loop, as for the
continuous loop (`statespace.loop_analysis`); stability is decided from the
eigenvalues of the discrete closed loop (|lambda| < 1).

Each block's factors are written about z = 1 ((z - 1), 1 - Phi_11, ...), so
a mode far below the sample rate (w T ~ 1e-3) keeps its accuracy.
"""

__all__ = ["sampled_frequency_response", "sampled_frequency_grid", "analyze_sampled_loop"]

import control
import numpy as np

from .discretization import zoh_blocks
from .frequency_response import _modal_data, anti_resonances, check_frequencies, check_signal
from .loop_analysis import _analysis, _coupled_blocks, check_damped_pair, enclosing_decades
from .plant import check_modal_plant, modal_parameters
from .validation import count_at_least, positive_number


def _pair_data(pair):
    omega, zeta = modal_parameters(pair)
    b = np.asarray(pair.B, float)[1::2, 0]
    c = np.asarray(pair.C, float)[0]
    return omega, zeta, c[0::2] * b, c[1::2] * b, float(np.asarray(pair.D, float)[0, 0])


def _sampled_response(pair, dt, omega):
    """G_d(exp(j omega dt)) of a SISO modal plant, shape (n,)."""
    return _sampled_evaluator(pair, dt)(omega)


def _sampled_evaluator(pair, dt):
    """`_sampled_response` bound to `pair` and `dt`: the blocks' hold discretization computed once,
    for the loop analysis that evaluates the loop a few dozen times.

    Returns
    -------
    callable
        omega (rad/s, array_like, shape (n,)) -> G_d(exp(j omega dt)), shape (n,), complex.
    """
    w_n, zeta, position, velocity, direct = _pair_data(pair)
    phi, gamma = zoh_blocks(w_n, zeta, dt)
    # 1 - Phi_11 = w^2 Gamma_1 (exact for the flexible blocks), and Phi_11 - Phi_22 as computed
    one_minus_11 = np.where(w_n > 0, w_n**2 * gamma[:, 0], 0.0)
    one_minus_22 = one_minus_11 + (phi[:, 0, 0] - phi[:, 1, 1])

    def response(omega):
        z_minus_1 = np.expm1(1j * np.asarray(omega, float) * dt)[:, None]
        det = (z_minus_1**2 + z_minus_1 * (one_minus_11 + one_minus_22)
               + (one_minus_11 * one_minus_22 - phi[:, 0, 1] * phi[:, 1, 0]))
        first = (z_minus_1 + one_minus_22) * gamma[:, 0] + phi[:, 0, 1] * gamma[:, 1]
        second = phi[:, 1, 0] * gamma[:, 0] + (z_minus_1 + one_minus_11) * gamma[:, 1]
        return direct + np.sum((position * first + velocity * second) / det, axis=1)
    return response


def sampled_frequency_response(plant_system, dt, omega, output="attitude", input="torque"):
    """The frequency response of one pair of the plant sampled with a zero-order hold at `dt`.

    Parameters
    ----------
    plant_system : control.StateSpace
        A continuous plant from `statespace.plant`.
    dt : float
        Sample time T (s), > 0.
    omega : array_like
        Frequencies (rad/s), 0 < w <= pi / T (the response repeats beyond).
    output, input : str

    Returns
    -------
    ndarray of complex
        G_d(exp(j w T)), output per input (the plant's units).
    """
    check_modal_plant(plant_system, "plant_system")
    dt = positive_number("dt", dt, unit="s")
    omega = check_frequencies(omega)
    pair = plant_system[check_signal(plant_system, "output", output), check_signal(plant_system, "input", input)]
    return _sampled_response(pair, dt, omega)


def _folded(omega, dt):
    """Frequencies folded into [0, pi / dt] (aliasing of a sampled signal)."""
    period = 2 * np.pi / dt
    folded = np.mod(omega, period)
    return np.minimum(folded, period - folded)


def sampled_frequency_grid(plant_system, dt, output="attitude", input="torque", points=4000, low=None):
    """A grid on (0, pi / T] holding every aliased resonance, its half-power points and the folded
    anti-resonances of one pair, on a log grid from `low` (default a decade below the first mode).
    """
    check_modal_plant(plant_system, "plant_system")
    dt = positive_number("dt", dt, unit="s")
    points = count_at_least("points", points, 2, "log-spaced frequencies")
    pair = plant_system[check_signal(plant_system, "output", output), check_signal(plant_system, "input", input)]
    w_n, zeta = modal_parameters(pair)
    nyquist = np.pi / dt
    flexible, z = w_n[w_n > 0], zeta[w_n > 0]
    if low is None:
        low = 0.1 * min(flexible.min(), nyquist) if flexible.size else 1e-3 * nyquist
    low = positive_number("low", low, unit="rad/s")
    if low >= nyquist:
        raise ValueError(f"low = {low!r} rad/s must lie below the Nyquist frequency pi / dt = {nyquist:.6g} rad/s")
    damped = flexible * np.sqrt(1 - z**2)
    special = [damped[:, None] + np.outer(flexible * z, np.arange(-3, 4))]
    special.append(anti_resonances(pair, pair.output_labels[0], pair.input_labels[0]))
    special = _folded(np.concatenate([np.ravel(s) for s in special]), dt)
    base = np.geomspace(low, nyquist, points)
    grid = np.unique(np.concatenate([base, np.sqrt(base[1:] * base[:-1]), special]))
    return grid[(grid >= low) & (grid <= nyquist)]


def analyze_sampled_loop(plant_system, controller, output="attitude", input="torque", delay_steps=0,
                         omega=None, low=None):
    """Every crossover and margin of the sampled loop: discrete controller, hold, exact sampled plant.

    Parameters
    ----------
    plant_system : control.StateSpace
        A continuous plant from `statespace.plant`.
    controller : control.LTI
        Discrete SISO controller (its ``dt`` is the sample time T) from the
        sampled `output` to the commanded `input`, u = -K y (e.g.
        `controllers.attitude.discrete_controller` without its delay).
    output, input : str
        The plant pair in the loop.
    delay_steps : int
        Whole samples of computation delay between the reading and the
        command (0: the command of sample k acts from t_k; 1: from t_k+1).
    omega : array_like, optional
        Grid in (0, pi / T]; default `sampled_frequency_grid`.
    low : float, optional
        Lowest frequency of the default grid (rad/s).

    Returns
    -------
    statespace.loop_analysis.LoopAnalysis
        On (0, pi / T]; the delay margin is the extra pure delay (s) the
        sampled loop tolerates; `closed_loop_stable` from the eigenvalues of
        the discrete closed loop.
    """
    check_modal_plant(plant_system, "plant_system")
    if not isinstance(controller, control.LTI) or not control.isdtime(controller, strict=True) \
            or controller.ninputs != 1 or controller.noutputs != 1 or controller.dt is True:
        raise ValueError(f"controller must be a discrete-time SISO control.LTI system with a sample time "
                         f"dt > 0 (for example controllers.attitude.discrete_controller), got {controller!r}")
    dt = positive_number("controller.dt", controller.dt, unit="s")
    delay_steps = count_at_least("delay_steps", delay_steps, 0, "whole samples of computation delay",
                                 maximum=1000)
    o, i = check_signal(plant_system, "output", output), check_signal(plant_system, "input", input)
    pair = plant_system[o, i]
    check_damped_pair(_modal_data(pair), "plant_system", output, input)
    default_grid = omega is None
    if omega is None:
        omega = sampled_frequency_grid(plant_system, dt, output, input, low=low)
    else:
        omega = check_frequencies(omega)
        if np.any(omega > np.pi / dt * (1 + 1e-12)):
            raise ValueError(f"omega must lie in (0, pi / dt] = (0, {np.pi / dt:.6g}] rad/s for dt = {dt!r} s")

    pair_at = _sampled_evaluator(pair, dt)

    def loop_at(w):
        w = np.atleast_1d(np.asarray(w, float))
        z = np.exp(1j * w * dt)
        return (pair_at(w) * np.asarray(controller(z)).reshape(-1) * z**-delay_steps)

    if default_grid:       # below the grid: a slow controller's rigid-body crossover (nothing lies above pi / T)
        omega = np.unique(np.concatenate([omega, enclosing_decades(loop_at, omega[0], omega[-1],
                                                                   upper_limit=np.pi / dt)]))
    w_n, zeta = modal_parameters(pair)
    aliased = _folded(w_n[w_n > 0] * np.sqrt(1 - zeta[w_n > 0]**2), dt)
    return _analysis(loop_at, omega, aliased, _sampled_stable(pair, controller, dt, delay_steps))


def _sampled_stable(pair, controller, dt, delay_steps):
    """All eigenvalues of the discrete closed loop strictly inside the unit circle."""
    coupled = _coupled_blocks(pair)
    w_n, zeta = modal_parameters(coupled)
    phi, gamma = zoh_blocks(w_n, zeta, dt)
    n = w_n.size
    ad, bd = np.zeros((2 * n, 2 * n)), np.zeros((2 * n, 1))
    for j in range(n):
        ad[2 * j:2 * j + 2, 2 * j:2 * j + 2] = phi[j]
        bd[2 * j:2 * j + 2, 0] = gamma[j] * np.asarray(coupled.B, float)[2 * j + 1, 0]
    plant = control.ss(ad, bd, coupled.C, coupled.D, dt)
    delay = control.ss(np.eye(delay_steps, k=-1), np.eye(delay_steps, 1), np.eye(1, delay_steps, delay_steps - 1),
                       0, dt) if delay_steps else control.ss([], [], [], 1, dt)
    closed = control.feedback(plant * delay * control.ss(controller), 1)
    poles = np.linalg.eigvals(np.asarray(closed.A, float))
    return bool(np.all(np.abs(poles) < 1))
