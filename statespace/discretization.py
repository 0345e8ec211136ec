"""The one exact discretization of the modal plant: zero-order hold, mode by mode.

With the input held over a step of h seconds, each 2x2 block
[[0, 1], [-w^2, -2 zeta w]] with input row [0, b] steps exactly as

    Phi = exp(-a) [[cos c + (a/c) sin c,      sin c / w_d],
                   [-w^2 sin c / w_d,         cos c - (a/c) sin c]],
    Gamma = [(1 - Phi_11) / w^2, Phi_12] b,

a = zeta w h, c = w_d h, w_d = w sqrt(1 - zeta^2); rigid blocks (w = 0) step
as [[1, h], [0, 1]] and Gamma = [h^2/2, h] b.  1 - Phi_11 is evaluated
without cancellation, so a slow mode stepped with a short h (w h ~ 1e-4)
keeps full precision.  Every simulator of the project uses this function.
"""

__all__ = ["discretize", "zoh_blocks", "ModalStepper"]

import math

import control
import numpy as np

from .plant import check_modal_plant, modal_parameters
from .validation import positive_number


#: 1 - e^-a (1 + a) = sum_{n >= 2} (-1)^n (n - 1) a^n / n!; to a^16 the rest is below 1e-17 relative for a < 0.1
_SERIES = [(n, (-1)**n * (n - 1) / math.factorial(n)) for n in range(2, 17)]


def _one_minus_exp_times_one_plus(a):
    """1 - exp(-a) (1 + a), for a >= 0, without cancellation."""
    a = np.asarray(a, float)
    small = a < 0.1
    s = np.where(small, a, 0.0)
    series = sum(coefficient * s**n for n, coefficient in _SERIES)
    return np.where(small, series, -np.expm1(-a) - a * np.exp(-a))


def _one_minus_sinc(c):
    """1 - sin(c)/c, without cancellation (1 - 1 = 0 at c = 0)."""
    c = np.asarray(c, float)
    small = np.abs(c) < 0.1
    s = np.where(small, c, 0.0)
    series = s**2 / 6 - s**4 / 120 + s**6 / 5040 - s**8 / 362880
    large = np.where(small, 1.0, c)
    return np.where(small, series, 1 - np.sin(large) / large)


def zoh_blocks(omega, zeta, dt):
    """Exact zero-order-hold transition and input factors of each modal block.

    Parameters
    ----------
    omega : array_like, shape (n,)
        Natural frequencies (rad/s), 0 for rigid-body blocks.
    zeta : array_like, shape (n,)
        Damping ratios in [0, 1).
    dt : float
        Step (s), > 0.

    Returns
    -------
    phi : ndarray, shape (n, 2, 2)
        exp(A_j dt).
    gamma : ndarray, shape (n, 2)
        integral_0^dt exp(A_j s) ds [0, 1]^T.
    """
    dt = positive_number("dt", dt, unit="s")
    omega = np.asarray(omega, float)
    zeta = np.asarray(zeta, float)
    n = omega.size
    phi = np.zeros((n, 2, 2))
    gamma = np.zeros((n, 2))
    # an absurd dt overflows somewhere below; the result is checked as a whole
    with np.errstate(over="ignore", invalid="ignore"):
        rigid = omega == 0
        phi[rigid] = [[1.0, dt], [0.0, 1.0]]
        gamma[rigid] = [np.float64(dt)**2 / 2, dt]
        w, z = omega[~rigid], zeta[~rigid]
        wd = w * np.sqrt(1 - z**2)
        a, c = z * w * dt, wd * dt
        decay = np.exp(-a)
        cos = np.cos(c)
        sinc = np.sin(c) / np.where(c == 0, 1.0, c)
        sinc = np.where(c == 0, 1.0, sinc)
        # (a/c) sin c = a * sinc(c)
        phi11 = decay * (cos + a * sinc)
        phi12 = decay * dt * sinc              # sin(c) / w_d
        phi21 = -w**2 * phi12
        phi22 = decay * (cos - a * sinc)
        # 1 - phi11 = [1 - e^-a (1 + a)] + a e^-a (1 - sinc c) + 2 e^-a sin^2(c/2)
        one_minus_phi11 = (_one_minus_exp_times_one_plus(a) + a * decay * _one_minus_sinc(c)
                           + 2 * decay * np.sin(c / 2)**2)
        phi[~rigid] = np.stack([np.stack([phi11, phi12], -1), np.stack([phi21, phi22], -1)], -2)
        gamma[~rigid] = np.stack([one_minus_phi11 / w**2, phi12], -1)
    if not (np.all(np.isfinite(phi)) and np.all(np.isfinite(gamma))):
        raise ValueError(f"dt = {dt!r} s is too long: the exact step overflows floating point "
                         f"(the rigid-body term dt^2/2, or w dt of the fastest mode)")
    return phi, gamma


def discretize(system, dt):
    """The exact zero-order-hold discretization of a modal plant.

    Parameters
    ----------
    system : control.StateSpace
        A continuous plant from `statespace.plant` (block-diagonal modal A,
        input rows only on the velocity states).
    dt : float
        Sample time (s), > 0.

    Returns
    -------
    control.StateSpace
        Discrete time, ``dt`` set, same signal names; C and D unchanged.

    Notes
    -----
    Matches ``control.c2d(system, dt, 'zoh')`` (a matrix exponential) to
    round-off, at a cost linear in the number of modes.
    """
    check_modal_plant(system)
    omega, zeta = modal_parameters(system)
    b = np.asarray(system.B, float)
    if np.any(b[0::2] != 0):
        raise ValueError("B must act on the velocity states only (the plant's modal form)")
    phi, gamma = zoh_blocks(omega, zeta, dt)
    n = omega.size
    ad = np.zeros((2 * n, 2 * n))
    bd = np.zeros_like(b)
    for j in range(n):
        ad[2 * j:2 * j + 2, 2 * j:2 * j + 2] = phi[j]
        bd[2 * j:2 * j + 2] = np.outer(gamma[j], b[2 * j + 1])
    return control.ss(ad, bd, system.C, system.D, dt, inputs=system.input_labels,
                      outputs=system.output_labels, states=system.state_labels,
                      name=f"{system.name}_discrete")


class ModalStepper:
    """The exact discrete update x_{k+1} = Ad x_k + Bd u_k, mode by mode (cost linear in modes).

    Built from the same `zoh_blocks` as `discretize`; holds the state.

    Parameters
    ----------
    system : control.StateSpace
        A continuous plant from `statespace.plant`.
    dt : float
        Step (s).
    """

    def __init__(self, system, dt):
        check_modal_plant(system)
        if np.any(np.asarray(system.B, float)[0::2] != 0):
            raise ValueError("B must act on the velocity states only (the plant's modal form)")
        omega, zeta = modal_parameters(system)
        self.phi, gamma = zoh_blocks(omega, zeta, dt)
        b = np.asarray(system.B, float)[1::2]            # (modes, inputs)
        self.gamma_b_position = gamma[:, 0:1] * b
        self.gamma_b_velocity = gamma[:, 1:2] * b
        self.c_position = np.asarray(system.C, float)[:, 0::2]
        self.c_velocity = np.asarray(system.C, float)[:, 1::2]
        self.position = np.zeros(omega.size)
        self.velocity = np.zeros(omega.size)

    @property
    def state(self):
        """The state in the plant's order (q_1, dq_1, q_2, ...)."""
        x = np.empty(2 * self.position.size)
        x[0::2], x[1::2] = self.position, self.velocity
        return x

    @state.setter
    def state(self, x):
        x = np.asarray(x, float)
        self.position, self.velocity = x[0::2].copy(), x[1::2].copy()

    def output(self):
        """y = C x."""
        return self.c_position @ self.position + self.c_velocity @ self.velocity

    def step(self, u):
        """Advance one step with input `u` (shape (inputs,)) held over it."""
        phi = self.phi
        q, v = self.position, self.velocity
        self.position = phi[:, 0, 0] * q + phi[:, 0, 1] * v + self.gamma_b_position @ u
        self.velocity = phi[:, 1, 0] * q + phi[:, 1, 1] * v + self.gamma_b_velocity @ u
