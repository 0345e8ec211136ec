"""Benchmark: the exact modal solver against the finite-element model.

    python benchmarks/modes.py

Prints, measured in this run (median of repeated timings):
- the time to compute the first 100 modes of each family of ATS-D with
  their shapes (and to evaluate them on 201 stations per boom), against the
  target of 200 modes in under 20 ms;
- the smallest finite-element mesh that reaches 1e-6 on the 10th mode of
  each family, its time and accuracy, and the ratio to the exact solver for
  the same modes (target: exact at least 100 times faster);
- the same comparison at the 100th mode of each family.
BLAS is pinned to one thread: the machines are shared, and threading adds noise.
"""

from timing import median_time  # noqa: E402  (importing timing pins BLAS to one thread)


import numpy as np  # noqa: E402

from statespace import Satellite, natural_modes  # noqa: E402
from statespace.finite_element import finite_element_modes  # noqa: E402



def family_errors(sat, exact, fe, per_family):
    """Largest relative frequency error of FE over the first `per_family` modes of each family."""
    worst = 0.0
    for family in ("symmetric", "antisymmetric"):
        e = exact.lambda_L0[exact.family == family][:per_family]
        f = fe.family_lambda_L0(family)[:per_family]
        worst = max(worst, float(np.max(np.abs(f**2 / e**2 - 1))))   # omega ~ lambda^2
    return worst


def main():
    sat = Satellite.ats_d()
    z = np.linspace(0.0, sat.boom_length, 201)

    def exact_200_with_shapes():
        modes = natural_modes(sat, 200)
        modes.boom_displacement(z)
        modes.bending_moment(z)
        return modes

    t_200 = median_time(lambda: natural_modes(sat, 200))
    t_200_shapes = median_time(exact_200_with_shapes)
    modes = natural_modes(sat, 200)
    print("Exact solver, ATS-D")
    print(f"  first 100 modes of each family (200 modes):        {t_200 * 1e3:8.2f} ms "
          f"(target < 20 ms: {'met' if t_200 < 0.02 else 'NOT met'})")
    print(f"  ... and shapes evaluated at 201 stations per boom: {t_200_shapes * 1e3:8.2f} ms")
    print(f"  families: {int(np.sum(modes.family == 'symmetric'))} symmetric, "
          f"{int(np.sum(modes.family == 'antisymmetric'))} antisymmetric")

    reference = natural_modes(sat, 40)
    print("\nFinite elements at the mesh that reaches 1e-6 on mode 10 of each family")
    mesh = None
    for n in range(50, 401, 10):
        error = family_errors(sat, reference, finite_element_modes(sat, 20, n), 10)
        if error < 1e-6:
            mesh = n
            break
    if mesh is None:
        print("  no mesh up to 400 elements per boom reaches 1e-6")
        return
    t_fe = median_time(lambda: finite_element_modes(sat, 20, mesh))
    t_exact = median_time(lambda: natural_modes(sat, 20))
    print(f"  finite elements, {mesh} elements per boom, 20 modes: {t_fe * 1e3:8.2f} ms, "
          f"largest error {error:.2e}")
    print(f"  exact solver, same 20 modes (error ~1e-15):        {t_exact * 1e3:8.2f} ms")
    print(f"  ratio finite elements / exact: {t_fe / t_exact:.1f} (target >= 100: "
          f"{'met' if t_fe / t_exact >= 100 else 'NOT met'})")

    print("\nThe same at mode 100 of each family")
    exact_200 = natural_modes(sat, 204)
    n = int(np.ceil(5.5 * exact_200.lambda_L0[199]))      # about 1e-6 on mode 100 (h^4 law)
    fe = finite_element_modes(sat, 200, n)
    error = family_errors(sat, exact_200, fe, 100)
    t_fe = median_time(lambda: finite_element_modes(sat, 200, n), repeats=3, number=1)
    t_exact = median_time(lambda: natural_modes(sat, 200))
    print(f"  finite elements, {n} elements per boom, 200 modes: {t_fe * 1e3:8.1f} ms, "
          f"largest error {error:.2e}")
    print(f"  exact solver, same 200 modes:                      {t_exact * 1e3:8.1f} ms")
    print(f"  ratio finite elements / exact: {t_fe / t_exact:.0f}")


if __name__ == "__main__":
    main()
