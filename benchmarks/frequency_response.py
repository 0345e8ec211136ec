"""Benchmark: exact modal frequency response and exact discrete steps.

    python benchmarks/frequency_response.py

Prints, measured in this run:
- the time to evaluate the exact response of every input/output pair (7 x 3)
  at 10,000 frequencies for a 100-mode ATS-D plant, against
  `control.frequency_response` of the same system, as a ratio
  (target: at least 20 times faster), and their largest difference;
- the time of one exact discrete step, mode by mode (`ModalStepper`) and as
  the dense matrix-vector product x = Ad x + Bd u, for 10 to 2000 flexible
  modes (2000: the plant's limit), each the shortest of interleaved batches,
  and the exponent p of a fit cost = a + b n^p to each over all the counts
  (least squares on log cost; n = modes stepped, rigid ones included).
  The constant a is needed: the fixed cost of a call (about 4 us of Python
  and numpy dispatch) is most of the mode-by-mode step at every count up
  to 1000 modes, so a plain log-log slope would read near 0.5 there and
  tell nothing.  Target: the mode-by-mode step linear, p <= 1.3, while the
  dense product, fitted the same way, shows p >= 1.7.  The bands: the two
  hypotheses are p = 1 and p = 2; noise on a shared machine gives p an
  uncertainty of about 0.1 (printed), and the vectors outgrowing the L1
  cache near 1000 modes raise the per-mode cost a little, so 1.3 keeps
  clear of both noise and 1.5; the dense product reads above 2 once its
  matrix leaves the caches (8 MB at 500 modes), hence only a lower bound.
BLAS pinned to one thread.
"""

from timing import best_of, best_per_call  # importing timing pins BLAS to one thread

import warnings  # noqa: E402

import control  # noqa: E402
import numpy as np  # noqa: E402
from scipy.optimize import least_squares  # noqa: E402

from statespace import Satellite, discretize, frequency_response, plant  # noqa: E402
from statespace.discretization import ModalStepper  # noqa: E402

DT = 0.1
RESPONSE_MODES = 100
STEP_MODES = (10, 20, 50, 100, 200, 500, 1000, 2000)   # flexible modes; 2000 = statespace.limits.MAX_MODES
STEP_REPEATS = 9
LINEAR_AT_MOST = 1.3      # a linear cost's exponent, allowing for noise and the vectors leaving L1 cache
QUADRATIC_AT_LEAST = 1.7  # the dense product's (memory traffic can lift it above 2)


def fit_cost(n, t):
    """Fit t = a + b n^p by least squares on log t: (a, b, p, standard error of p).

    The constant a is the per-call overhead (Python, numpy dispatch), which
    dominates the mode-by-mode step at every count a plant allows; fitting it
    leaves p as the growth of the part of the cost that depends on n.
    """
    n, t = np.asarray(n, float), np.asarray(t, float)

    def residual(x):
        return np.log(np.exp(x[0]) + np.exp(x[1]) * n**x[2]) - np.log(t)

    p0 = np.log(t[-1] / t[-2]) / np.log(n[-1] / n[-2])
    start = [np.log(0.5 * t[0]), np.log(max(t[-1] - t[0], 0.1 * t[-1])) - max(p0, 0.5) * np.log(n[-1]),
             max(p0, 0.5)]
    fit = least_squares(residual, start)
    dof = max(n.size - 3, 1)
    covariance = np.linalg.pinv(fit.jac.T @ fit.jac) * (2 * fit.cost / dof)
    return np.exp(fit.x[0]), np.exp(fit.x[1]), fit.x[2], float(np.sqrt(covariance[2, 2]))


def step_runs(sat, flexible_modes):
    """(modes stepped, mode-by-mode run, dense run) for a plant with `flexible_modes`; run(k) makes k steps."""
    g = plant(sat, modes=flexible_modes, zeta=1e-3)
    stepper = ModalStepper(g, DT)
    gd = discretize(g, DT)
    ad, bd = np.ascontiguousarray(gd.A), np.ascontiguousarray(gd.B)
    u = np.array([1e-3, 0.0, 1e-6])

    def modal(k):
        for _ in range(k):
            stepper.step(u)

    def dense(k):
        x = np.zeros(ad.shape[0])
        for _ in range(k):
            x = ad @ x + bd @ u

    return stepper.position.size, modal, dense


def main():
    warnings.simplefilter("ignore")
    sat = Satellite.ats_d()
    g = plant(sat, modes=RESPONSE_MODES, zeta=1e-3)
    omega = np.geomspace(1e-3, 1e3, 10_000)
    t_exact = best_of(lambda: frequency_response(g, omega))
    t_control = best_of(lambda: control.frequency_response(g, omega), repeats=3)
    ours = frequency_response(g, omega).frdata
    theirs = control.frequency_response(g, omega).frdata
    difference = np.max(np.abs(ours - theirs) / np.maximum(np.abs(theirs), 1e-300))
    print(f"frequency response, {RESPONSE_MODES} flexible modes ({g.nstates} states), {omega.size:,} frequencies, "
          f"{g.noutputs} x {g.ninputs} pairs")
    print(f"  exact modal evaluation     {t_exact * 1e3:9.1f} ms")
    print(f"  control.frequency_response {t_control * 1e3:9.1f} ms")
    print(f"  ratio {t_control / t_exact:.1f} (target >= 20: {'met' if t_control / t_exact >= 20 else 'NOT met'}); "
          f"largest relative difference {difference:.1e}")

    runs = [step_runs(sat, flexible) for flexible in STEP_MODES]
    counts = [n for n, _, _ in runs]
    times = best_per_call([run for _, modal, dense in runs for run in (modal, dense)], repeats=STEP_REPEATS)
    modal, dense = times[0::2], times[1::2]
    print(f"\none exact discrete step (dt = {DT} s), shortest of {STEP_REPEATS} interleaved batches "
          f"of >= 50 ms each")
    print(f"  {'flexible modes':>14s} {'modes stepped':>14s} {'mode by mode':>14s} {'dense Ad x + Bd u':>18s}")
    for flexible, n, t_modal, t_dense in zip(STEP_MODES, counts, modal, dense):
        print(f"  {flexible:14d} {n:14d} {t_modal * 1e6:11.2f} us {t_dense * 1e6:15.2f} us")
    a_m, b_m, p_m, e_m = fit_cost(counts, modal)
    a_d, b_d, p_d, e_d = fit_cost(counts, dense)
    raw_m = np.log(modal[-1] / modal[-3]) / np.log(counts[-1] / counts[-3])
    raw_d = np.log(dense[-1] / dense[-3]) / np.log(counts[-1] / counts[-3])
    print(f"  fit cost = a + b n^p over n = {counts[0]}..{counts[-1]} modes stepped (least squares on log cost):")
    print(f"    mode by mode: p = {p_m:.2f} +- {e_m:.2f}  (a = {a_m * 1e6:.2f} us per call, "
          f"{a_m / modal[-1]:.0%} of the cost at {counts[-1]} modes, where b n^p = "
          f"{b_m * counts[-1]**p_m * 1e6:.2f} us)")
    print(f"    dense:        p = {p_d:.2f} +- {e_d:.2f}  (a = {a_d * 1e6:.2f} us per call)")
    print(f"  plain log-log slope from {counts[-3]} to {counts[-1]} modes, overhead included: "
          f"mode by mode {raw_m:.2f}, dense {raw_d:.2f}")
    linear, resolved = p_m <= LINEAR_AT_MOST, p_d >= QUADRATIC_AT_LEAST
    verdict = ("linear" if linear and resolved else
               "NOT shown linear" if resolved else "inconclusive (the dense fit does not show quadratic growth)")
    print(f"  mode-by-mode step: {verdict} (accepted: p <= {LINEAR_AT_MOST} for the mode-by-mode step, "
          f"p >= {QUADRATIC_AT_LEAST} for the dense product)")


if __name__ == "__main__":
    main()
