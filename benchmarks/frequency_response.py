"""Benchmark: exact modal frequency response and exact discrete steps.

    python benchmarks/frequency_response.py

Prints, measured in this run:
- the time to evaluate the exact response of all 21 input/output pairs at
  10,000 frequencies for a 100-mode ATS-D plant, against
  `control.frequency_response` of the same system, as a ratio
  (target: at least 20 times faster), and their largest difference;
- the time of one exact discrete step for 10 and 200 modes, mode by mode
  (`ModalStepper`) and as a dense matrix-vector product
  (target: cost at most linear in the number of modes).
"""

from timing import best_of  # importing timing pins BLAS to one thread

import warnings  # noqa: E402

import control  # noqa: E402
import numpy as np  # noqa: E402

from statespace import Satellite, discretize, frequency_response, plant  # noqa: E402
from statespace.discretization import ModalStepper  # noqa: E402



def main():
    warnings.simplefilter("ignore")
    sat = Satellite.ats_d()
    g = plant(sat, modes=100, zeta=1e-3)
    omega = np.geomspace(1e-3, 1e3, 10_000)
    t_exact = best_of(lambda: frequency_response(g, omega))
    t_control = best_of(lambda: control.frequency_response(g, omega), repeats=3)
    ours = frequency_response(g, omega).frdata
    theirs = control.frequency_response(g, omega).frdata
    difference = np.max(np.abs(ours - theirs) / np.maximum(np.abs(theirs), 1e-300))
    print("frequency response, 100 modes, 10,000 frequencies, 7 x 3 pairs")
    print(f"  exact modal evaluation     {t_exact * 1e3:9.1f} ms")
    print(f"  control.frequency_response {t_control * 1e3:9.1f} ms")
    print(f"  ratio {t_control / t_exact:.1f} (target >= 20: {'met' if t_control / t_exact >= 20 else 'NOT met'}); "
          f"largest relative difference {difference:.1e}")

    print("\none exact discrete step (dt = 0.1 s)")
    per_step = {}
    for modes in (10, 200):
        gm = plant(sat, modes=modes, zeta=1e-3)
        stepper = ModalStepper(gm, 0.1)
        u = np.array([1e-3, 0.0, 1e-6])
        n = 20_000
        def modal():
            for _ in range(n):
                stepper.step(u)
        gd = discretize(gm, 0.1)
        ad, bd = np.ascontiguousarray(gd.A), np.ascontiguousarray(gd.B)
        def dense():
            x = np.zeros(ad.shape[0])
            for _ in range(n):
                x = ad @ x + bd @ u
        per_step[modes] = (best_of(modal, 3) / n, best_of(dense, 3) / n)
        print(f"  {modes:>3} modes: mode by mode {per_step[modes][0] * 1e6:6.2f} us, "
              f"dense {per_step[modes][1] * 1e6:6.2f} us")
    growth = per_step[200][0] / per_step[10][0]
    print(f"  mode-by-mode cost grows {growth:.2f} x for 20 x the modes "
          f"(linear would be <= 20: {'met' if growth <= 20 else 'NOT met'}); dense grows "
          f"{per_step[200][1] / per_step[10][1]:.1f} x")


if __name__ == "__main__":
    main()
