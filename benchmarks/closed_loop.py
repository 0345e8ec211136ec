"""Benchmark: steps per second of the closed-loop simulator.

    python benchmarks/closed_loop.py

The same linear loop (ATS-D plant with 10 flexible modes, stepped exactly
at dt = 0.1 s; discrete PD controller; the triangular thruster disturbance)
is run by
- the project's simulator (`controllers.closed_loop.ClosedLoop`),
- python-control's `input_output_response` on the `interconnect` of the
  same discrete parts (and `forced_response`, its linear fast path),
- a bare numpy loop doing the same exact update: the floor.
Printed as steps per second and as ratios to the floor (target: the
simulator within 3 times the floor), with each run's largest attitude
difference to the floor loop (the check that all four run the same loop).
BLAS pinned to one thread.
"""

from timing import best_of  # importing timing pins BLAS to one thread

import warnings  # noqa: E402

import control  # noqa: E402
import numpy as np  # noqa: E402

from controllers.attitude import LinearController, discrete_controller, pd_controller  # noqa: E402
from controllers.closed_loop import ClosedLoop  # noqa: E402
from controllers.thrusters import TriangularIntensity  # noqa: E402
from statespace import Satellite, discretize, plant  # noqa: E402

DT = 0.1
MODES = 10



def main():
    warnings.simplefilter("ignore")
    sat = Satellite.ats_d()
    g = plant(sat, modes=MODES, zeta=1e-3)
    gd = discretize(g, DT)
    k = discrete_controller(pd_controller(sat.total_inertia, 0.002, 0.7), DT)
    disturbance = TriangularIntensity(1e-6, 23.0, 69.0)
    steps = 20_000
    d = disturbance.value(np.arange(steps) * DT)

    loop = ClosedLoop(g, DT, [disturbance, LinearController(k)], record=["attitude", "root_moment_1"])
    t_project = best_of(lambda: loop.run(steps, progress=False))

    ad, bd, c = gd.A, gd.B, gd.C
    ka, kb, kc, kd = k.A, k.B[:, 0], k.C[0], float(k.D[0, 0])

    def bare():
        x = np.zeros(ad.shape[0])
        xc = np.zeros(ka.shape[0])
        u = np.zeros(3)
        out = np.empty((steps, 2))
        for i in range(steps):
            y = c @ x
            e = y[0]
            u[0] = -(kc @ xc + kd * e)
            xc = ka @ xc + kb * e
            u[2] = d[i]
            out[i] = y[0], y[5]
            x = ad @ x + bd @ u
        return out
    t_floor = best_of(bare)

    # the controller's sign by its matrices: `-1 * k` would drop its signal names, and interconnect
    # would then leave the loop open (the plant driven by the thruster alone)
    feedback = control.ss(k.A, k.B, -k.C, -k.D, DT, inputs=["attitude"], outputs=["torque"], name="controller")
    closed = control.interconnect([gd, feedback], inplist=["thruster"], outlist=["attitude", "root_moment_1"])
    t_grid = np.arange(steps) * DT
    t_forced = best_of(lambda: control.forced_response(closed, T=t_grid, U=d), repeats=3)
    t_io = best_of(lambda: control.input_output_response(closed, T=t_grid, U=d), repeats=2)

    reference = bare()[:, 0]

    def difference(attitude):
        return np.max(np.abs(np.asarray(attitude) - reference)) / np.max(np.abs(reference))

    agreement = {"project": difference(loop.run(steps, progress=False)["attitude"]),
                 "forced": difference(control.forced_response(closed, T=t_grid, U=d).outputs[0]),
                 "io": difference(control.input_output_response(closed, T=t_grid, U=d).outputs[0])}

    print(f"closed loop, {MODES} modes, dt = {DT} s, {steps} steps (best of repeats); "
          f"last column: largest attitude difference to the floor loop, relative")
    for label, t, key in (("bare numpy loop (floor)", t_floor, None), ("project simulator", t_project, "project"),
                          ("control.forced_response", t_forced, "forced"),
                          ("control.input_output_response", t_io, "io")):
        same = f"{agreement[key]:9.1e}" if key else f"{'-':>9s}"
        print(f"  {label:<32} {steps / t:12,.0f} steps/s   {t / steps * 1e6:8.2f} us/step   "
              f"{t / t_floor:6.2f} x floor   {same}")
    ratio = t_project / t_floor
    print(f"project simulator / floor = {ratio:.2f} (target <= 3: {'met' if ratio <= 3 else 'NOT met'}); "
          f"attitude agrees with the floor loop to {agreement['project']:.1e}")


if __name__ == "__main__":
    main()
