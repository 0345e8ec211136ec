"""Fixed-step closed-loop simulation of plant, sensors, controller and thrusters.

The plant is stepped with its one exact zero-order-hold discretization
(`statespace.discretize`); the other blocks are stepped in the order given
(Gauss-Seidel), each reading the signals computed before it in the same
step.  One step k:

1. plant outputs y_k = C x_k (the plant must have no feed-through, D = 0);
2. each block in order: outputs = block.step(dt, signals);
3. x_{k+1} = Ad x_k + Bd u_k with u_k the plant inputs found in the signals
   (missing inputs are 0), held over the step.
"""

__all__ = ["ClosedLoop", "SimulationResult"]

from dataclasses import dataclass

import numpy as np

from statespace.discretization import discretize
from statespace.limits import MAX_SIMULATION_STEPS
from statespace.plant import check_modal_plant
from statespace.validation import count_at_least, positive_number


@dataclass(frozen=True)
class SimulationResult:
    """Recorded signals of a run.

    Attributes
    ----------
    time : ndarray, shape (steps,)
        Sample times t_k (s).
    signals : numpy structured array, shape (steps,)
        One field per recorded signal, the value at t_k.
    """

    time: np.ndarray
    signals: np.ndarray

    def __getitem__(self, name):
        return self.signals[name]


class ClosedLoop:
    """A fixed-step loop around a modal plant.

    Parameters
    ----------
    plant : control.StateSpace
        Continuous plant from `statespace.plant` (D must be 0).
    dt : float
        Step (s): the controller's sample time.
    blocks : sequence
        Objects with ``step(dt, signals) -> dict`` (sensors, controller,
        modulators, thrusters, disturbances), stepped in this order.
    record : sequence of str, optional
        Signals to record (default: every plant output and every block output
        seen in the first step).
    """

    def __init__(self, plant, dt, blocks, record=None):
        check_modal_plant(plant, "plant")
        if np.any(np.asarray(plant.D) != 0):
            raise ValueError("the closed-loop simulator needs a plant without feed-through (D = 0): "
                             "build it without static_correction")
        self.plant = plant
        self.dt = positive_number("dt", dt, unit="s")
        self.discrete = discretize(plant, self.dt)
        self.ad = np.ascontiguousarray(self.discrete.A)
        self.bd = np.ascontiguousarray(self.discrete.B)
        self.c = np.ascontiguousarray(self.discrete.C)
        self.blocks = list(blocks)
        for block in self.blocks:
            if not callable(getattr(block, "step", None)):
                raise ValueError(f"blocks must have a step(dt, signals) method, got {block!r}")
        self.record = None if record is None else list(record)
        self.inputs = list(plant.input_labels)
        self.outputs = list(plant.output_labels)

    def run(self, steps, x0=None, progress=None):
        """Run `steps` steps from state `x0` (default rest).

        Parameters
        ----------
        steps : int
            1 .. `statespace.limits.MAX_SIMULATION_STEPS`.
        x0 : array_like, optional
            Initial plant state, shape (plant states,), finite.
        progress : bool, optional
            Show a progress bar (tqdm); default for runs over 200,000 steps.

        Returns
        -------
        SimulationResult

        Raises
        ------
        ValueError
            For bad arguments, and when a signal of the loop becomes NaN or
            infinite (a block fed a non-finite value, or a loop diverging past
            floating point): the result would be meaningless.
        """
        steps = count_at_least("steps", steps, 1, "fixed steps of the run", maximum=MAX_SIMULATION_STEPS)
        x = np.zeros(self.ad.shape[0]) if x0 is None else self._check_state(x0)
        for block in self.blocks:
            if hasattr(block, "reset"):
                block.reset()
        ad, bd, c, dt = self.ad, self.bd, self.c, self.dt
        outputs, inputs, blocks = self.outputs, self.inputs, self.blocks
        u = np.zeros(len(inputs))
        iterator = range(steps)
        if progress or (progress is None and steps > 200_000):
            from tqdm import tqdm
            iterator = tqdm(iterator, desc="closed loop", unit="step", mininterval=0.5)
        names = None
        data = None
        for k in iterator:
            y = c @ x
            signals = dict(zip(outputs, y.tolist()))
            for block in blocks:
                signals.update(block.step(dt, signals))
            for j, name in enumerate(inputs):
                u[j] = signals.get(name, 0.0)
            if data is None:
                names = self.record if self.record is not None else list(signals)
                missing = [n for n in names if n not in signals]
                if missing:
                    raise ValueError(f"unknown signals to record: {missing}; available: {sorted(signals)}")
                data = np.empty((steps, len(names)))
            data[k] = [signals[n] for n in names]
            x = ad @ x + bd @ u
        self.final_state = x
        self._check_finite(data, names, x)
        record = np.empty(steps, dtype=[(n, float) for n in names])
        for j, n in enumerate(names):
            record[n] = data[:, j]
        return SimulationResult(np.arange(steps) * dt, record)

    def _check_state(self, x0):
        try:
            x = np.array(x0, float)
        except (TypeError, ValueError):
            raise ValueError(f"x0 must be an array of {self.ad.shape[0]} finite numbers, got {x0!r}") from None
        if x.shape != (self.ad.shape[0],) or not np.all(np.isfinite(x)):
            raise ValueError(f"x0 must be an array of {self.ad.shape[0]} finite numbers (the plant state), "
                             f"got shape {x.shape}" + ("" if np.all(np.isfinite(x)) else " with NaN or inf"))
        return x

    def _check_finite(self, data, names, x):
        """Checked once at the end: the loop itself stays as fast as the bare update."""
        finite = np.isfinite(data)
        if finite.all() and np.all(np.isfinite(x)):
            return
        if finite.all():
            raise ValueError("the plant state became NaN or infinite in the last step")
        k, j = np.argwhere(~finite)[0]
        raise ValueError(f"signal {names[j]!r} became {float(data[k, j])!r} at step {k} (t = {k * self.dt:g} s): "
                         f"a block was fed a non-finite value or the loop diverged past floating point")
