"""Benchmark: the exact general solver (issue 10) against the finite-element model.

    python benchmarks/general_modes.py

For four unequal booms in three dimensions with torsion and tip bodies with
full inertia tensors (`satellite`, below; no symmetry), prints, measured in
this run:
- the time of the first 20 flexible modes with their shapes (target < 20 ms),
  and of the first 200 (target < 0.5 s), each the shortest of a few calls;
- the log-log slope of that time against the mode count, fitted over 20, 50,
  100 and 200 modes (target: close to linear, slope <= 1.2);
- the smallest finite-element mesh that reaches 1e-6 on each of the first
  20 frequencies, its time against the exact solver's (target: exact at least
  100 times faster), and the exact solver's error against a finite-element
  reference extrapolated (Richardson, h^4) from two much finer meshes;
- checks of the 200-mode set: every reported root lies where the
  Wittrick-Williams count rises (no root missed, doubled or misplaced).

Each target is reported PASS or FAIL; the exit status is 0 either way (a
measurement), unless the script itself fails.  BLAS is pinned to one thread
(the machines are shared, and threading adds noise).
"""

from timing import best_of, median_time  # noqa: E402  (importing timing pins BLAS to one thread)

import math  # noqa: E402

import numpy as np  # noqa: E402

from statespace.general_finite_element import general_finite_element_modes  # noqa: E402
from statespace.general_modes import count_modes_below, general_natural_modes  # noqa: E402

COUNTS = (20, 50, 100, 200)
FE_MODES = 20
FE_TARGET = 1e-6
#: meshes of the Richardson (h^4) reference; the first two give a second extrapolation that
#: measures the reference's own error
REFERENCE_MESHES = (32, 64, 128)
TARGETS = dict(t20=0.020, t200=0.5, slope=1.2, ratio=100.0)


def satellite():
    """Four unequal booms in 3-D, torsion, full tip inertia tensors: examples/four_booms_3d.toml."""
    from pathlib import Path
    from statespace import Satellite
    return Satellite.from_toml(Path(__file__).resolve().parents[1] / "examples" / "four_booms_3d.toml")


def verdict(passed):
    return "PASS" if passed else "FAIL"


def relative_error(values, reference):
    return float(np.max(np.abs(np.asarray(values) / np.asarray(reference) - 1.0)))


def misplaced_roots(sat, omega, relative=1e-10):
    """Indices of reported roots where the Wittrick-Williams count does not rise by their multiplicity."""
    distinct, first = np.unique(omega, return_index=True)
    multiplicity = np.diff(np.append(first, omega.size))
    bad = []
    for w, index, m in zip(distinct, first, multiplicity):
        if (count_modes_below(sat, w * (1 - relative)) > 6 + index
                or count_modes_below(sat, w * (1 + relative)) < 6 + index + m):
            bad.append(int(index) + 1)
    return bad


def fe_error(sat, mesh, exact):
    return relative_error(general_finite_element_modes(sat, FE_MODES, elements_per_boom=mesh).omega_rad_s,
                          exact)


def smallest_mesh(sat, exact):
    """The smallest mesh (elements per boom) whose first FE_MODES frequencies are within FE_TARGET.

    Starts from the h^4 law fitted at 16 elements and walks to the boundary.
    """
    start = 16
    error = fe_error(sat, start, exact)
    mesh = max(2, int(math.floor(start * (error / FE_TARGET) ** 0.25)))
    error = fe_error(sat, mesh, exact)
    if error < FE_TARGET:
        while mesh > 1:
            below = fe_error(sat, mesh - 1, exact)
            if below >= FE_TARGET:
                break
            mesh, error = mesh - 1, below
    else:
        while error >= FE_TARGET:
            mesh += 1
            error = fe_error(sat, mesh, exact)
    return mesh, error


def main():
    sat = satellite()
    print(f"Exact general solver: {sat.name}, {len(sat.booms)} booms, torsion, full tip inertia tensors")

    # the shortest of a few calls (load from other users only adds time): the slope over the
    # counts is then less at the mercy of a burst of load during one of them
    times = {}
    for count in COUNTS:
        general_natural_modes(sat, count)
        times[count] = best_of(lambda: general_natural_modes(sat, count), repeats=7 if count <= 50 else 3)
    stations = {k: np.linspace(0.0, b.length, 51) for k, b in enumerate(sat.booms)}

    def twenty_with_fields():
        modes = general_natural_modes(sat, 20)
        for i in range(len(modes)):
            for k, x in stations.items():
                modes.boom_fields(i, k, x)

    t_fields = median_time(twenty_with_fields, repeats=5)
    slope = float(np.polyfit(np.log(COUNTS), np.log([times[c] for c in COUNTS]), 1)[0])
    for count in COUNTS:
        print(f"  {count:4d} modes with shapes: {times[count] * 1e3:9.2f} ms "
              f"({times[count] / count * 1e3:.3f} ms per mode)")
    print(f"  20 modes, fields evaluated at 51 stations on every boom: {t_fields * 1e3:.2f} ms")
    print(f"  [{verdict(times[20] < TARGETS['t20'])}] 20 modes in {times[20] * 1e3:.2f} ms "
          f"(target < {TARGETS['t20'] * 1e3:.0f} ms)")
    print(f"  [{verdict(times[200] < TARGETS['t200'])}] 200 modes in {times[200]:.3f} s "
          f"(target < {TARGETS['t200']} s)")
    print(f"  [{verdict(slope <= TARGETS['slope'])}] log-log slope of time against mode count over "
          f"{list(COUNTS)}: {slope:.2f} (target close to linear, <= {TARGETS['slope']})")

    modes_200 = general_natural_modes(sat, 200)
    bad = misplaced_roots(sat, modes_200.omega_rad_s)
    print(f"  [{verdict(not bad)}] 200-mode set: every root where the Wittrick-Williams count rises"
          + ("" if not bad else f"; misplaced: modes {bad}"))
    gram = general_natural_modes(sat, FE_MODES).generalized_mass()
    orthonormal = float(np.abs(gram - np.eye(FE_MODES)).max())
    print(f"  [{verdict(orthonormal < 1e-8)}] first {FE_MODES} modes mass-orthonormal by quadrature: "
          f"largest |G - I| = {orthonormal:.1e} (target < 1e-8)")

    exact = general_natural_modes(sat, FE_MODES).omega_rad_s
    coarsest, coarse, fine = (general_finite_element_modes(sat, FE_MODES, elements_per_boom=n).omega_rad_s
                              for n in REFERENCE_MESHES)
    reference = (16.0 * fine - coarse) / 15.0
    rougher = (16.0 * coarse - coarsest) / 15.0
    print(f"\nFinite elements, first {FE_MODES} modes")
    print(f"  reference: Richardson (h^4) from {REFERENCE_MESHES[1]} and {REFERENCE_MESHES[2]} elements "
          f"per boom; it moved the {REFERENCE_MESHES[2]}-element result by {relative_error(reference, fine):.1e}, "
          f"and differs from the extrapolation of {REFERENCE_MESHES[0]} and {REFERENCE_MESHES[1]} by "
          f"{relative_error(reference, rougher):.1e} (an upper estimate of its own error)")
    exact_error = relative_error(exact, reference)
    print(f"  exact solver against the reference: largest relative error {exact_error:.1e}")
    mesh, error = smallest_mesh(sat, exact)
    t_fe = median_time(lambda: general_finite_element_modes(sat, FE_MODES, elements_per_boom=mesh),
                       repeats=5, number=1)
    t_exact = median_time(lambda: general_natural_modes(sat, FE_MODES), repeats=7)
    ratio = t_fe / t_exact
    print(f"  smallest mesh reaching {FE_TARGET:.0e}: {mesh} elements per boom, largest error {error:.2e}, "
          f"{t_fe * 1e3:.1f} ms")
    print(f"  exact solver, same {FE_MODES} modes: {t_exact * 1e3:.2f} ms, error {exact_error:.1e}")
    print(f"  [{verdict(ratio >= TARGETS['ratio'])}] finite elements / exact = {ratio:.1f} "
          f"(target >= {TARGETS['ratio']:.0f})")


if __name__ == "__main__":
    main()
