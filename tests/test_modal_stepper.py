"""ModalStepper (mode-by-mode exact update) against the dense discrete plant of python-control."""

import control
import numpy as np

from statespace import Satellite, plant
from statespace.discretization import ModalStepper


def test_modal_stepper_matches_c2d():
    """Same trajectory as the dense matrices of control.c2d(g, dt, 'zoh'), to 1e-12."""
    g = plant(Satellite.ats_d(), modes=12, zeta=2e-3)
    dt = 0.7
    reference = control.c2d(g, dt, "zoh")
    stepper = ModalStepper(g, dt)
    rng = np.random.default_rng(3)
    x = rng.standard_normal(g.nstates) * 1e-3
    stepper.state = x
    for _ in range(300):
        u = rng.standard_normal(3) * 1e-4
        y_ref = reference.C @ x
        np.testing.assert_allclose(stepper.output(), y_ref, rtol=1e-12, atol=1e-12 * np.abs(y_ref).max())
        x = reference.A @ x + reference.B @ u
        stepper.step(u)
    np.testing.assert_allclose(stepper.state, x, rtol=1e-11, atol=1e-12 * np.abs(x).max())
