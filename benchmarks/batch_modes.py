"""Benchmark: the batched exact solver against one `natural_modes` call per satellite.

    python benchmarks/batch_modes.py [--satellites N] [--loop M] [--count K]

For N (default 10,000) dispersed ATS-D satellites (EI, rho and tip mass
uniform within +-10 %, body inertia within +-5 %), K (default 20) modes
each, prints, measured in this run:
- the time of the roots only (the ratios gathered from the satellites and
  `batch_modes._lowest_roots`: both families, the K lowest per satellite;
  target < 2 s for 10,000 x 20, scaled linearly otherwise) and of the full
  `batch_natural_modes` (NaturalModes objects with mass-normalized shapes),
  each the shortest of a few calls;
- the time of `natural_modes` looped over the first M (default 300)
  satellites, extrapolated to N (said so), and the ratio loop / batch;
- the largest relative difference of the batch roots from the loop's, and
  the largest difference of the coefficients and omega, over those M.

Each target is reported PASS or FAIL; the exit status is 0 either way (a
measurement).  BLAS is pinned to one thread (the machines are shared).
"""

from timing import best_of  # noqa: E402  (importing timing pins BLAS to one thread)

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from statespace import Satellite, natural_modes  # noqa: E402
from statespace.batch_modes import _lowest_roots, _RATIO_NAMES, batch_natural_modes  # noqa: E402
from statespace.modes import boom_boundary  # noqa: E402

TARGET_ROOTS_S = 2.0
TARGETS = dict(beta=1e-13, coefficients=1e-10, omega=1e-12)


def dispersed_satellites(number, seed=2026):
    """ATS-D with EI, rho, tip mass within +-10 % and body inertia within +-5 % (uniform)."""
    rng = np.random.default_rng(seed)
    base = Satellite.ats_d()
    factors = rng.uniform([0.9, 0.9, 0.9, 0.95], [1.1, 1.1, 1.1, 1.05], size=(number, 4))
    return [dataclasses.replace(base, boom_bending_stiffness=base.boom_bending_stiffness * f[0],
                                boom_mass_per_length=base.boom_mass_per_length * f[1],
                                tip_mass=base.tip_mass * f[2], body_inertia=base.body_inertia * f[3],
                                name=f"ATS-D dispersed {i}")
            for i, f in enumerate(factors)]


def verdict(passed):
    return "PASS" if passed else "FAIL"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--satellites", type=int, default=10_000, help="dispersed satellites (default 10000)")
    parser.add_argument("--loop", type=int, default=300, help="satellites of the natural_modes loop (default 300)")
    parser.add_argument("--count", type=int, default=20, help="flexible modes per satellite (default 20)")
    args = parser.parse_args()
    n, count = args.satellites, args.count
    loop = min(args.loop, n)
    satellites = dispersed_satellites(n)
    print(f"Batched exact solver: {n} dispersed ATS-D satellites, {count} modes each")

    def roots():
        boundaries = [boom_boundary(s, "symmetric") for s in satellites]
        ratios = tuple(np.array([getattr(b, name) for b in boundaries]) for name in _RATIO_NAMES)
        return _lowest_roots(ratios, count)

    repeats = 3 if n >= 2000 else 5
    t_roots = best_of(roots, repeats=repeats)
    _, _, ok = roots()
    t_batch = best_of(lambda: batch_natural_modes(satellites, count), repeats=repeats)
    batch = batch_natural_modes(satellites, count)

    start = time.perf_counter()
    reference = [natural_modes(s, count) for s in satellites[:loop]]
    t_loop = (time.perf_counter() - start) / loop
    errors = dict(beta=0.0, coefficients=0.0, omega=0.0)
    families_equal = True
    for modes, ref in zip(batch[:loop], reference):
        families_equal &= list(modes.family) == list(ref.family)
        errors["beta"] = max(errors["beta"], float(np.max(np.abs(modes.lambda_L0 / ref.lambda_L0 - 1))))
        errors["omega"] = max(errors["omega"], float(np.max(np.abs(modes.omega_rad_s / ref.omega_rad_s - 1))))
        errors["coefficients"] = max(errors["coefficients"],
                                     float(np.max(np.abs(modes._coefficients - ref._coefficients))))

    print(f"  satellites on the vectorized path: {int(ok.sum())} of {n} (the rest via natural_modes)")
    # the target is for 10,000 x 20 modes; the work grows linearly with both
    target = TARGET_ROOTS_S * (n / 10_000) * (count / 20)
    print(f"  [{verdict(t_roots < target)}] roots of {n} x {count} modes (ratios gathered included): "
          f"{t_roots:.3f} s (target < {target:.2f} s: {TARGET_ROOTS_S} s for 10,000 x 20, scaled linearly)")
    print(f"  batch_natural_modes, full NaturalModes objects: {t_batch:.3f} s "
          f"({t_batch / n * 1e6:.1f} us per satellite)")
    print(f"  natural_modes loop over {loop} satellites: {t_loop * 1e3:.2f} ms per satellite, "
          f"extrapolated to {n}: {t_loop * n:.1f} s")
    print(f"  ratio loop / batch: {t_loop * n / t_batch:.0f} x (full objects), "
          f"{t_loop * n / t_roots:.0f} x (roots only)")
    print(f"  [{verdict(families_equal)}] families equal to natural_modes on the {loop} looped satellites")
    for key, label in (("beta", "lambda L0, relative"), ("omega", "omega, relative"),
                       ("coefficients", "coefficients, absolute")):
        print(f"  [{verdict(errors[key] <= TARGETS[key])}] largest difference of {label}: {errors[key]:.1e} "
              f"(target <= {TARGETS[key]:.0e})")


if __name__ == "__main__":
    main()
