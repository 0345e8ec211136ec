"""Attitude and rate sensor models: bias, white noise, quantization (each optional, seeded).

measured = quantize(true + bias + noise), quantize(x) = step * round(x / step).
"""

__all__ = ["Sensor"]

import math
import numbers

import numpy as np


class Sensor:
    """A sensor of one signal with ``step(dt, inputs)``.

    Parameters
    ----------
    input : str
        The true signal's name (e.g. ``"attitude"``).
    output : str, optional
        The measurement's name (default ``"measured_" + input``).
    bias : float
        Constant bias, in the signal's unit.
    noise_std : float
        Standard deviation of the white noise sample added each step, >= 0.
    quantization : float
        Quantization step (0 for none), >= 0.
    seed : int, optional
        Seed of the noise generator (runs are reproducible).
    """

    def __init__(self, input, output=None, bias=0.0, noise_std=0.0, quantization=0.0, seed=None):
        for name, value in (("bias", bias), ("noise_std", noise_std), ("quantization", quantization)):
            if isinstance(value, bool) or not (isinstance(value, numbers.Real) and math.isfinite(value)):
                raise ValueError(f"{name} must be a finite number, got {value!r}")
        if noise_std < 0:
            raise ValueError(f"noise_std must be >= 0, got {noise_std!r}")
        if quantization < 0:
            raise ValueError(f"quantization must be >= 0, got {quantization!r}")
        self.input, self.output = input, output or f"measured_{input}"
        self.bias, self.noise_std, self.quantization = float(bias), float(noise_std), float(quantization)
        self.seed = seed
        self.reset()

    def reset(self):
        self.rng = np.random.default_rng(self.seed)

    def measure(self, value):
        value = value + self.bias
        if self.noise_std:
            value += self.noise_std * self.rng.standard_normal()
        if self.quantization:
            value = self.quantization * round(value / self.quantization)
        return value

    def step(self, dt, inputs):
        return {self.output: self.measure(inputs[self.input])}

    def as_nlsys(self, dt, steps, name="sensor"):
        """A discrete `control.nlsys` (sample time `dt`) over `steps` samples.

        The noise sequence is drawn once from the seeded generator, so the
        output at sample k is the same however often python-control
        evaluates it, and equal to the k-th ``step`` after ``reset()``.
        """
        import control
        rng = np.random.default_rng(self.seed)
        noise = self.noise_std * rng.standard_normal(int(steps)) if self.noise_std else np.zeros(int(steps))

        def output(t, x, u, params):
            k = min(int(round(t / dt)), noise.size - 1)
            value = float(u[0]) + self.bias + noise[k]
            if self.quantization:
                value = self.quantization * round(value / self.quantization)
            return np.array([value])

        return control.nlsys(None, output, inputs=[self.input], outputs=[self.output], dt=dt, name=name)
