"""flexsat attitude-controller, sensor and microthruster models.

- `controllers.attitude`: PD and PID attitude laws designed on the rigid
  inertia, continuous and discrete, with optional roll-off and notch filters;
- `controllers.sensors`: attitude and rate sensors (bias, white noise, quantization);
- `controllers.thrusters`: thruster, Schmitt-trigger and pulse-width
  pulse-frequency (PWPF) modulator models;
- `controllers.closed_loop`: the fixed-step closed-loop simulator of a plant
  from `statespace.plant` with these models.
"""
