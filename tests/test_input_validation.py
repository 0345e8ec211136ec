"""The Python API refuses bad input with a named ValueError before any work, and ordinary satellites work.

Sources: the bounds documented in `statespace.limits`; the accepted ranges
in the docstrings; for the station arithmetic, the identity that the tip of
boom 1 is both u = R + L0 from the centre of mass and z = L0 from its root.
"""

import math
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from statespace import Satellite, Station, discretize, frequency_grid, frequency_response, natural_modes, plant
from statespace.convergence import modes_needed, truncation_error
from statespace.finite_element import finite_element_modes
from statespace.forcing import triangular_wave
from statespace.limits import (MAX_ELEMENTS_PER_BOOM, MAX_FREQUENCY_POINTS, MAX_HARMONICS, MAX_MODE_SET,
                               MAX_MODES, MAX_STATIONS)
from statespace.loop_analysis import analyze_loop
from statespace.resonance import critical_damping_ratio, resonance_survey

ATS_D = Satellite.ats_d()


def si_satellite(radius, length):
    return Satellite.from_si(body_mass=120.0, body_inertia=60.0, body_radius=radius, boom_length=length,
                             boom_mass_per_length=0.15, boom_bending_stiffness=80.0, tip_mass=0.8)


# -- ordinary satellites: the tips are on the booms whatever (R + L0) - R rounds to -----------------

def test_the_reported_radius_and_length_work():
    """R = 2.2 m, L0 = 10.1 m: (R + L0) - R is one ulp above L0; it used to be refused."""
    assert (2.2 + 10.1) - 2.2 > 10.1
    sat = si_satellite(2.2, 10.1)
    g = plant(sat, modes=4, stations=[Station("tip_1", "displacement", 2.2 + 10.1),
                                      Station("tip_2", "displacement", -(2.2 + 10.1))])
    assert np.all(np.isfinite(g.C))


@settings(max_examples=150, deadline=None)
@given(radius=st.integers(0, 500).map(lambda k: k / 10), length=st.integers(1, 2000).map(lambda k: k / 10))
def test_tips_by_station_and_by_root_distance_agree_for_any_radius_and_length(radius, length):
    sat = si_satellite(radius, length)
    modes = natural_modes(sat, 3)
    tip = radius + length
    by_station = modes.displacement([tip, -tip])
    by_root = np.column_stack([modes.boom_displacement([length], boom=1)[:, 0],
                               modes.boom_displacement([length], boom=2)[:, 0]])
    # u = R + L0 is itself rounded: z = u - R differs from L0 by up to an ulp of R + L0
    np.testing.assert_allclose(by_station, by_root, rtol=0, atol=1e-9 * np.abs(by_root).max())
    g = plant(sat, modes=3, stations=[Station("tip_1", "displacement", tip)])
    c = np.asarray(g.C)[:, 0::2]
    labels = g.output_labels
    # the station is the total displacement of the tip; tip_deflection_1 is its elastic part
    theta, hub = c[labels.index("attitude")], c[labels.index("translation")]
    np.testing.assert_allclose(c[labels.index("tip_1")] - hub - theta * tip,
                               c[labels.index("tip_deflection_1")], rtol=1e-9, atol=1e-12)


# -- counts and sizes: refused before any work --------------------------------------------------

@pytest.mark.parametrize("call, match", [
    (lambda: plant(ATS_D, modes=10**5), rf"modes must be an integer in \[0, {MAX_MODES}\]"),
    (lambda: plant(ATS_D, omega_max=1e300), "omega_max = 1e\\+300 rad/s keeps about"),
    (lambda: plant(ATS_D, omega_max=1e6), "more than the 2000 a plant may have"),
    (lambda: plant(ATS_D, modes=4, static_correction=True, reference_modes=10**6),
     rf"reference_modes must be an integer in \[5, {MAX_MODE_SET}\]"),
    (lambda: plant(ATS_D, modes=2, stations=[Station(f"s{k}", "displacement", 0.0)
                                             for k in range(MAX_STATIONS + 1)]), "at most 100 stations"),
    (lambda: natural_modes(ATS_D, 10**7), rf"count must be an integer in \[1, {MAX_MODE_SET}\]"),
    (lambda: frequency_response(plant(ATS_D, modes=2), points=10**8),
     rf"points must be an integer in \[2, {MAX_FREQUENCY_POINTS}\]"),
    (lambda: frequency_response(plant(ATS_D, modes=2), omega=np.ones(2 * MAX_FREQUENCY_POINTS)),
     "more than 1000000"),
    (lambda: finite_element_modes(ATS_D, 4, elements_per_boom=10**6),
     rf"elements_per_boom must be an integer in \[1, {MAX_ELEMENTS_PER_BOOM}\]"),
    (lambda: triangular_wave(1.0, 1.0, 10.0, harmonics=10**9),
     rf"harmonics must be an integer in \[1, {MAX_HARMONICS}\]"),
    (lambda: resonance_survey(ATS_D, resonances=10**6), "resonances must be an integer in"),
    (lambda: resonance_survey(ATS_D, model_modes=10**6), "model_modes must be an integer in"),
    (lambda: truncation_error(ATS_D, "attitude", "torque", (0.01, 1.0), 2, reference_modes=10**5),
     "reference_modes must be an integer in"),
    (lambda: modes_needed(ATS_D, "attitude", "torque", (0.01, 1.0), max_modes=10**5),
     "max_modes must be an integer in"),
])
def test_counts_beyond_their_bound_are_refused_at_once(call, match):
    start = time.perf_counter()
    with pytest.raises(ValueError, match=match):
        call()
    assert time.perf_counter() - start < 5.0     # before any work (the work would take hours or TiB)


# -- wrong types and values: the project's ValueError naming the parameter -------------------------

G = plant(ATS_D, modes=4)


@pytest.mark.parametrize("call, match", [
    (lambda: discretize(G, "0.1"), "dt must be a real number"),
    (lambda: discretize(G, None), "dt must be a real number"),
    (lambda: discretize(G, [0.1]), "dt must be a real number"),
    (lambda: discretize(G, math.nan), "dt = nan s is out of range"),
    (lambda: discretize(G, -1.0), "dt = -1.0 s is out of range"),
    (lambda: discretize(G, 1e300), "dt = 1e\\+300 s is too long"),
    (lambda: discretize("plant", 0.1), "system must be a control.StateSpace"),
    (lambda: discretize(discretize(G, 0.1), 0.1), "must be continuous-time"),
    (lambda: plant(ATS_D, modes=4, zeta=None), "zeta must be a number in \\[0, 1\\)"),
    (lambda: plant(ATS_D, modes=4, zeta="0.01"), "zeta must be a number in \\[0, 1\\)"),
    (lambda: plant(ATS_D, modes=4, zeta=math.nan), "zeta must be in \\[0, 1\\)"),
    (lambda: plant(ATS_D, modes=0, zeta=-1.0), "zeta must be in \\[0, 1\\)"),
    (lambda: plant(ATS_D, modes=4.0), "modes must be an integer"),
    (lambda: plant("ATS-D", modes=4), "satellite must be a statespace.Satellite"),
    (lambda: plant(ATS_D, omega_max="1"), "omega_max must be a real number"),
    (lambda: plant(ATS_D, omega_max=math.inf), "omega_max = inf rad/s is out of range"),
    (lambda: plant(ATS_D, modes=2, stations="tip"), "stations must be a sequence of Station"),
    (lambda: plant(ATS_D, modes=2, stations=[("tip", "displacement", 1.0)]), "must be Station objects"),
    (lambda: plant(ATS_D, modes=2, stations=[Station("a", "displacement", 1.0),
                                             Station("a", "bending_moment", 2.0)]),
     "two stations are named 'a'"),
    (lambda: plant(ATS_D, modes=2, stations=[Station("a", "displacement", 200.0)]),
     "station 'a': position = 200.0 ft is off the satellite"),
    (lambda: plant(ATS_D, modes=2, stations=[Station("a", "bending_moment", 124.0)]),
     "station 'a': position = 124.0 ft is off the satellite"),
    (lambda: Station("a", "displacement", math.nan), "position must be a finite number"),
    (lambda: Station("a", "bending_moment", 1.0, boom=3), "boom must be 1 or 2"),
    (lambda: Station("two words", "displacement", 1.0), "must be an identifier"),
    (lambda: Station("attitude", "displacement", 1.0), "clashes with a standard signal"),
    (lambda: frequency_response(G, omega="fast"), "omega must be a 1-D array"),
    (lambda: frequency_response(G, omega=[1.0, -1.0]), "omega must be a non-empty 1-D array"),
    (lambda: frequency_response(G, band="ab"), "band must be \\(low, high\\)"),
    (lambda: frequency_response(G, band=(2.0, 1.0)), "band must be \\(low, high\\)"),
    (lambda: frequency_response("plant"), "system must be a control.StateSpace"),
    (lambda: frequency_grid(G, points=2.5), "points must be an integer"),
    (lambda: analyze_loop(G, "pd"), "controller must be a continuous-time SISO"),
    (lambda: analyze_loop(G, G[0, 0] * 0 + 1, output="tip"), "output 'tip' is not an output"),
    (lambda: analyze_loop(discretize(G, 0.1), G[0, 0]), "discrete-time .*analyze_sampled_loop"),
    (lambda: critical_damping_ratio(ATS_D, -1.0), "buckling_moment = -1.0 is out of range"),
    (lambda: modes_needed(ATS_D, "attitude", "torque", "band"), "band must be \\(low, high\\)"),
    (lambda: natural_modes("ATS-D", 4), "satellite must be a statespace.Satellite"),
    (lambda: finite_element_modes("ATS-D", 4), "satellite must be a statespace.Satellite"),
])
def test_bad_arguments_raise_a_named_value_error(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_ratios_beyond_the_solver_are_a_named_error():
    """A boom of 1e-200 kg/m (EI 1e-200 N m^2) with ordinary tips: mass ratios of 1e200, roots below 1e-6."""
    sat = Satellite.from_si(body_mass=100.0, body_inertia=50.0, body_radius=1.0, boom_length=10.0,
                            boom_mass_per_length=1e-200, boom_bending_stiffness=1e-200, tip_mass=1.0)
    with pytest.raises(ValueError, match="beyond what the exact solver resolves"):
        natural_modes(sat, 4)


# -- the closed-loop simulator: bounded runs, and no NaN reported as a result -----------------------

def _loop(reference=None):
    from controllers.attitude import LinearController, discrete_controller, pd_controller
    from controllers.closed_loop import ClosedLoop
    controller = LinearController(discrete_controller(pd_controller(ATS_D.total_inertia, 0.002), 0.1),
                                  reference=reference)
    return ClosedLoop(plant(ATS_D, modes=4), 0.1, [controller])


@pytest.mark.parametrize("call, match", [
    (lambda: _loop().run(10**9), "steps must be an integer in \\[1, 10000000\\]"),
    (lambda: _loop().run(0), "steps must be an integer"),
    (lambda: _loop().run(10, x0=[0.0] * 3), "x0 must be an array of 12 finite numbers"),
    (lambda: _loop().run(10, x0=[math.nan] * 12), "with NaN or inf"),
    (lambda: _loop(reference=lambda t: math.nan).run(10), "signal 'torque' became nan at step 0"),
])
def test_closed_loop_refuses_bad_runs_and_non_finite_signals(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_closed_loop_refuses_a_plant_it_cannot_step():
    from controllers.closed_loop import ClosedLoop
    with pytest.raises(ValueError, match="plant must be a control.StateSpace"):
        ClosedLoop("plant", 0.1, [])
    with pytest.raises(ValueError, match="dt must be a real number"):
        ClosedLoop(plant(ATS_D, modes=2), "0.1", [])
    with pytest.raises(ValueError, match="blocks must have a step"):
        ClosedLoop(plant(ATS_D, modes=2), 0.1, [object()])


def test_frequency_response_stays_finite_for_a_vanishing_damping():
    """zeta = 1e-300: |G(j w_n)| = |c b| / (2 zeta w_n^2) is about 1e300, finite (no 0/0 at the peak)."""
    g = plant(ATS_D, modes=2, zeta=1e-300)
    response = frequency_response(g["attitude", "torque"])
    assert np.all(np.isfinite(response.fresp))
    w_n = np.sqrt(-np.asarray(g.A)[5::2, 4::2].diagonal())
    peak = np.abs(frequency_response(g["attitude", "torque"], omega=w_n).fresp[0, 0])
    c, b = np.asarray(g.C)[0, 4::2], np.asarray(g.B)[5::2, 0]
    driven = np.abs(c * b) > 0                        # the antisymmetric mode; the symmetric one is not driven
    assert driven.sum() == 1
    np.testing.assert_allclose(peak[driven], np.abs(c * b)[driven] / (2e-300 * w_n[driven]**2), rtol=1e-6)


# -- found by an adversarial review --------------------------------------------------------------

def test_a_satellite_file_that_is_not_a_regular_file_or_too_large_is_refused(tmp_path):
    import os
    with pytest.raises(ValueError, match="/dev/zero is not a regular file"):
        Satellite.from_toml("/dev/zero")             # would read forever
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    with pytest.raises(ValueError, match="pipe.toml is not a regular file"):
        Satellite.from_toml(fifo)                    # would block
    big = tmp_path / "big.toml"
    big.write_bytes(b"# " + b"x" * (1 << 20) + b"\n")
    with pytest.raises(ValueError, match="more than the 1048576 a satellite description may have"):
        Satellite.from_toml(big)


@pytest.mark.parametrize("radius, length", [(0.1, 0.7), (2.2, 10.1), (0.3, 0.6)])
def test_a_tip_station_typed_as_a_decimal_is_on_the_satellite(radius, length):
    """0.1 + 0.7 = 0.7999999999999999: a user's 0.8 is the tip, not off the satellite."""
    typed = round(radius + length, 10)
    sat = si_satellite(radius, length)
    g = plant(sat, modes=2, stations=[Station("tip_1", "displacement", typed),
                                      Station("tip_2", "displacement", -typed),
                                      Station("m_tip", "bending_moment", length)])
    c = np.asarray(g.C)[:, 0::2]
    expected = natural_modes(sat, 2).boom_displacement([length], boom=1)[:, 0]
    np.testing.assert_allclose(c[g.output_labels.index("tip_1"), 2:], expected, rtol=1e-9)


def test_the_largest_documented_point_count_is_accepted():
    g = plant(ATS_D, modes=2)["attitude", "torque"]
    response = frequency_response(g, points=MAX_FREQUENCY_POINTS)
    assert response.omega.size > MAX_FREQUENCY_POINTS       # the modal points come on top


def test_static_correction_must_be_a_boolean():
    with pytest.raises(ValueError, match="static_correction must be True or False, got 'no'"):
        plant(ATS_D, modes=2, static_correction="no")


def test_a_file_that_is_not_an_fmu_is_a_named_error(tmp_path):
    from fmu.master import open_fmu
    path = tmp_path / "flexsat_plant.fmu"
    path.write_text("not a zip")
    with pytest.raises(ValueError, match="is not an FMU \\(not a zip archive\\)"):
        open_fmu(path)


def test_a_damped_block_without_stiffness_is_not_taken_for_a_rigid_mode():
    """[[0, 1], [0, -0.5]] would be stepped as [[1, h], [0, 1]] where control.c2d gives e^-0.5 decay."""
    import control
    g = control.ss([[0.0, 1.0], [0.0, -0.5]], [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]])
    with pytest.raises(ValueError, match="damping without stiffness"):
        discretize(g, 1.0)


def test_the_modal_stepper_refuses_an_input_on_a_position_state():
    import control
    from statespace.discretization import ModalStepper
    g = control.ss([[0.0, 1.0], [-4.0, -0.4]], [[1.0], [1.0]], [[1.0, 0.0]], [[0.0]])
    with pytest.raises(ValueError, match="B must act on the velocity states only"):
        ModalStepper(g, 0.1)


def test_the_zoh_series_keeps_full_precision_below_its_switch():
    """1 - e^-a (1 + a) at a just below 0.1, against 40-digit mpmath (the a^7 series was off by 3.7e-10)."""
    import mpmath
    from statespace.discretization import _one_minus_exp_times_one_plus
    a = np.array([0.01, 0.05, 0.0999, 0.09999999])
    with mpmath.workdps(40):
        exact = np.array([float(1 - mpmath.exp(-mpmath.mpf(x)) * (1 + mpmath.mpf(x))) for x in a])
    np.testing.assert_allclose(_one_minus_exp_times_one_plus(a), exact, rtol=2e-15)


def test_plot_bode_takes_one_plant_or_a_dict_and_names_anything_else(tmp_path):
    from statespace import plant, plot_bode
    g = plant(Satellite.ats_d(), modes=2)
    figure = plot_bode(g, "attitude", "torque", path=tmp_path / "bode.png")
    assert (tmp_path / "bode.png").stat().st_size > 0 and figure is not None
    for bad in ([g], {}, "plant"):
        with pytest.raises(ValueError, match="systems must be a control.StateSpace or a non-empty dict"):
            plot_bode(bad, "attitude", "torque")
