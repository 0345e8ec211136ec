"""flexsat attitude-controller, sensor and microthruster models.

- `controllers.attitude`: PD and PID attitude laws designed on the rigid
  inertia, continuous and discrete, with optional roll-off and notch filters;
- `controllers.three_axis`: the three-axis PD / PID of any rigid body (full
  inertia, gain matrices), continuous and discrete, the attitude error of
  finite rotations, and its fixed-step block `ThreeAxisController`;
- `controllers.sensors`: attitude and rate sensors (bias, white noise, quantization);
- `controllers.thrusters`: thruster, Schmitt-trigger and pulse-width
  pulse-frequency (PWPF) modulator models;
- `controllers.thruster_selection`: a three-axis torque command to the
  forces of one-sided on/off thrusters (exact torque, least force and side
  force), and the chain selection -> PWPF -> thrusters as blocks;
- `controllers.slew`: slew commands (step, bang-coast-bang, versine) with
  their spectra at the modal frequencies;
- `controllers.reaction_wheel`: a reaction wheel (torque and speed limits,
  viscous and Coulomb friction, stepped exactly);
- `controllers.closed_loop`: the fixed-step closed-loop simulator of a plant
  from `statespace.plant` with these models;
- `controllers.batch_loop`: many single-axis loops stepped together (Monte Carlo);
- `controllers.metrics`: closed-loop figures with stated definitions (settling
  time, overshoot, steady error, limit cycles, firings, propellant mass).

The three-axis names are also importable from `controllers` itself
(``from controllers import three_axis_pd``); they load on first use
(PEP 562), so ``import controllers.closed_loop`` costs no more than before.
"""

_LAZY = {name: ".three_axis" for name in
         ("AXES", "axis_names", "attitude_error", "three_axis_gains", "gain_matrix_controller", "three_axis_pd",
          "three_axis_pid", "discrete_three_axis", "ThreeAxisController")}
_LAZY.update({name: ".thruster_selection" for name in
              ("thruster_torque_matrix", "missing_torque_axes", "SelectionResult", "ThrusterSelection",
               "select_thrusters", "OneSidedPWPFModulator", "thruster_chain")})

__all__ = list(_LAZY)


def __getattr__(name):
    if name in _LAZY:
        import importlib
        value = getattr(importlib.import_module(_LAZY[name], __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
