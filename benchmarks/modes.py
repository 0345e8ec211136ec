"""Benchmark: the exact modal solver against the finite-element model.

    python benchmarks/modes.py

Prints, measured in this run (median of repeated timings):
- the time to compute the first 100 modes of each family of ATS-D with
  their shapes (and to evaluate them on 201 stations per boom), against the
  target of 200 modes in under 20 ms;
- the exact solver's worst relative error over modes 1 to 100 of each
  family, against roots of the boundary conditions written independently
  in the paper's cosh/sinh/cos/sin basis and solved by mpmath in enough
  digits (target: round-off, below 1e-15 in frequency);
- the smallest finite-element mesh that reaches 1e-6 on the 10th mode of
  each family, its time and accuracy, and the ratio to the exact solver for
  the same modes (target: exact at least 100 times faster);
- the same comparison at the 100th mode of each family.
BLAS is pinned to one thread: the machines are shared, and threading adds noise.
"""

from timing import median_time  # noqa: E402  (importing timing pins BLAS to one thread)

import math  # noqa: E402

import numpy as np  # noqa: E402

try:
    import mpmath  # noqa: E402
except ImportError:                                    # a test dependency, not a runtime one
    raise SystemExit("benchmarks/modes.py needs mpmath for its reference roots: "
                     "pip install mpmath (or pip install -e '.[test]')") from None

from statespace import Satellite, natural_modes  # noqa: E402
from statespace.finite_element import finite_element_modes  # noqa: E402
from statespace.modes import boom_boundary  # noqa: E402

ERROR_MODES = 100          # modes per family checked against the mpmath roots
ERROR_TARGET = 1e-15       # round-off: a few times eps = 2.2e-16 (the frequency doubles the root's error)


def paper_basis_determinant(beta, boundary):
    """det of the boundary conditions in the paper's basis (cosh, sinh, cos, sin), in mpmath.

    The same equations as tests/test_modes.py, written in another basis than
    the solver's: the root rows (symmetric: zero slope, shear balancing half
    the hub mass; antisymmetric: the rigid hub of radius r, the moment
    balancing half its inertia) and the tip rows (zero moment, shear
    balancing the tip mass), in x = z / L0.
    """
    b = mpmath.mpf(beta)

    def derivs(x):
        ch, sh, c, s = mpmath.cosh(b * x), mpmath.sinh(b * x), mpmath.cos(b * x), mpmath.sin(b * x)
        # d^k/dx^k of (cosh, sinh, cos, sin), k = 0..3
        return [[ch, sh, c, s], [b * sh, b * ch, -b * s, b * c],
                [b**2 * ch, b**2 * sh, -b**2 * c, -b**2 * s],
                [b**3 * sh, b**3 * ch, b**3 * s, -b**3 * c]]

    r0, r1 = derivs(0), derivs(1)
    mu_t = mpmath.mpf(boundary.tip_mass_ratio)
    if boundary.family == "symmetric":
        mu_s = mpmath.mpf(boundary.root_mass_ratio)
        root = [r0[1], [r0[3][j] - mu_s * b**4 * r0[0][j] for j in range(4)]]
    else:
        r, iota = mpmath.mpf(boundary.radius_ratio), mpmath.mpf(boundary.root_inertia_ratio)
        root = [[r0[0][j] - r * r0[1][j] for j in range(4)],
                [r * r0[3][j] - r0[2][j] - iota * b**4 * r0[1][j] for j in range(4)]]
    tip = [r1[2], [r1[3][j] + mu_t * b**4 * r1[0][j] for j in range(4)]]
    return mpmath.det(mpmath.matrix(root + tip))


def reference_root(boundary, beta):
    """The root of `paper_basis_determinant` next to `beta`, as an mpmath number good to 30+ digits.

    In this basis the determinant cancels terms that grow like e^beta, so it
    loses about beta / ln 10 digits.  At a fixed 50 digits it evaluates to
    exactly 0 at the double-precision roots from mode ~25 of each family on
    (beta ~ 76), and findroot started there returns its start unchanged: a
    check that cannot fail (70 of the first 100 modes of each family).  The
    precision is therefore 40 digits above that loss, and the root is kept
    only if the determinant changes sign within 1e-25 of it and a second
    solve 30 digits higher agrees to 1e-30; otherwise this raises.
    """
    digits = 40 + math.ceil(beta / math.log(10))
    roots = []
    for dps in (digits, digits + 30):
        with mpmath.workdps(dps):
            def f(x):
                return paper_basis_determinant(x, boundary)
            root = mpmath.findroot(f, mpmath.mpf(beta), verify=False)
            delta = abs(root) * mpmath.mpf(10) ** -25
            if not f(root - delta) * f(root + delta) < 0:
                raise RuntimeError(f"{boundary.family} root near {beta!r}: no sign change at {dps} digits")
            roots.append(root)
    with mpmath.workdps(digits + 30):
        if abs(roots[0] / roots[1] - 1) > mpmath.mpf(10) ** -30:
            raise RuntimeError(f"{boundary.family} root near {beta!r} differs at {digits} and {digits + 30} digits")
    return roots[1]


def exact_errors(sat, modes, per_family):
    """Relative errors of lambda L0 and of the frequency (~ lambda^2) of the first `per_family`
    modes of each family, against `reference_root`: {family: (lambda errors, frequency errors)}."""
    errors = {}
    for family in ("symmetric", "antisymmetric"):
        boundary = boom_boundary(sat, family)
        roots = modes.lambda_L0[modes.family == family][:per_family]
        if roots.size < per_family:
            raise RuntimeError(f"only {roots.size} {family} modes, {per_family} asked")
        lam, freq = [], []
        for beta in roots:
            reference = reference_root(boundary, float(beta))
            with mpmath.workdps(40):
                ratio = mpmath.mpf(float(beta)) / reference
                lam.append(float(abs(ratio - 1)))
                freq.append(float(abs(ratio**2 - 1)))
        errors[family] = (np.array(lam), np.array(freq))
    return errors


def worst(errors, per_family, kind=1):
    """(largest error, family, mode number within the family) over the first `per_family` of each family."""
    return max((float(e[kind][:per_family].max()), family, int(np.argmax(e[kind][:per_family])) + 1)
               for family, e in errors.items())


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
    errors = exact_errors(sat, modes, ERROR_MODES)
    lam_error, lam_family, lam_mode = worst(errors, ERROR_MODES, kind=0)
    freq_error, freq_family, freq_mode = worst(errors, ERROR_MODES)
    print(f"  error against mpmath roots of the paper-basis equations, modes 1-{ERROR_MODES} of each family:")
    print(f"    worst relative error of lambda L0 {lam_error:.1e} ({lam_family} mode {lam_mode}), "
          f"of the frequency {freq_error:.1e} ({freq_family} mode {freq_mode}); "
          f"double precision eps = {np.finfo(float).eps:.1e}")
    print(f"    (target < {ERROR_TARGET:.0e}: {'met' if freq_error < ERROR_TARGET else 'NOT met'})")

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
    print(f"  exact solver, same 20 modes:                       {t_exact * 1e3:8.2f} ms, "
          f"largest error {worst(errors, 10)[0]:.2e}")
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
    print(f"  exact solver, same 200 modes:                      {t_exact * 1e3:8.1f} ms, "
          f"largest error {worst(errors, 100)[0]:.2e}")
    print(f"  ratio finite elements / exact: {t_fe / t_exact:.0f}")


if __name__ == "__main__":
    main()
