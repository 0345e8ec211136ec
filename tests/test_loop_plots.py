"""statespace.loop_plots: the loop, sensitivity, Nichols, Nyquist and pole-zero plots of a LoopAnalysis.

No expected value comes from the code under test.  Independent sources, cited
at each test:

- the analysis itself (`analyze_loop`): the critical crossover is the gain
  crossover whose margin is ``analysis.phase_margin_deg``;
- python-control's own state-space evaluation of K P (`frequency_response`):
  |L| = 1 at every gain crossover the curves are drawn through;
- the exact root solver applied to a *different* boundary problem, one boom
  clamped at the root with its tip mass (`family_roots` with an infinite root
  mass): the zeros of torque -> attitude of ATS-D (as scenarios/bode_analysis.py);
- the natural frequencies of `natural_modes`: the poles;
- hand-made frequency lists for the label-collision rule.
"""

import math

import control
import numpy as np
import pytest

from controllers.attitude import discrete_controller, pd_controller
from statespace import Satellite, natural_modes, plant
from statespace import loop_plots
from statespace.frequency_equation import BoomBoundary, family_roots
from statespace.loop_analysis import analyze_loop
from statespace.loop_plots import (critical_crossover, mode_labels, plot_loop, plot_nichols, plot_nyquist,
                                   plot_pole_zero, plot_sensitivity, pole_zero)
from statespace.sampled_loop import analyze_sampled_loop

PNG = b"\x89PNG\r\n\x1a\n"
ZETA = 1e-3
MODES = 20


@pytest.fixture(scope="module")
def sat():
    return Satellite.ats_d()


@pytest.fixture(scope="module")
def modes(sat):
    return natural_modes(sat, MODES)


@pytest.fixture(scope="module")
def plant20(sat):
    return plant(sat, modes=MODES, zeta=ZETA)


@pytest.fixture(scope="module")
def controller(sat):
    # the fragile default of scenarios/bode_analysis.py: seven gain crossovers, the critical one flexible
    return pd_controller(sat.total_inertia, 0.003, 0.7)


@pytest.fixture(scope="module")
def analysis(plant20, controller, modes):
    band = (0.1 * modes.omega_rad_s[0], 1.5 * modes.omega_rad_s[-1])
    return analyze_loop(plant20, controller, "attitude", "torque", band=band)


@pytest.fixture(scope="module")
def sampled(plant20, controller):
    return analyze_sampled_loop(plant20, discrete_controller(controller, 0.5), delay_steps=1)


@pytest.fixture
def captured(monkeypatch):
    """The figures the plot functions save, kept open for inspection."""
    figures = []

    def keep(fig, path):
        figures.append(fig)
        fig.savefig(path, dpi=40)
        return path
    monkeypatch.setattr(loop_plots, "_save", keep)
    yield figures
    import matplotlib.pyplot as plt
    for fig in figures:
        plt.close(fig)


def lines_by_gid(fig, gid):
    return [line for ax in fig.axes for line in ax.get_lines() if line.get_gid() == gid]


def loop_of(controller, pair, omega):
    """python-control's own evaluation of K(j w) P(j w) (state space, LU solves)."""
    system = control.ss(controller) * pair
    return np.asarray(control.frequency_response(system, np.atleast_1d(omega)).frdata)[0, 0]


def pair(system):
    return system[system.output_labels.index("attitude"), system.input_labels.index("torque")]


# ---------------------------------------------------------------------------
# every plot writes a PNG, for a continuous and a sampled analysis

@pytest.mark.parametrize("kind", ["continuous", "sampled"])
def test_each_loop_plot_writes_a_png(tmp_path, analysis, sampled, kind):
    result = analysis if kind == "continuous" else sampled
    for function, options in ((plot_loop, {}), (plot_loop, {"db": False, "hz": True}), (plot_sensitivity, {}),
                              (plot_sensitivity, {"hz": True}), (plot_nichols, {}), (plot_nyquist, {})):
        path = tmp_path / f"{function.__name__}_{len(list(tmp_path.iterdir()))}.png"
        returned = function(result, path, title=f"{kind} {function.__name__}", **options)
        assert returned == path
        data = path.read_bytes()
        assert data[:8] == PNG and len(data) > 1000


def test_pole_zero_plot_writes_a_png_for_a_pair_a_plant_and_a_closed_loop(tmp_path, plant20, controller):
    for name, args in (("pair", (pair(plant20),)), ("plant", (plant20,)),
                       ("closed", (control.feedback(control.ss(controller) * pair(plant20), 1),))):
        kwargs = {"output": "attitude", "input": "torque"} if name == "plant" else {}
        path = plot_pole_zero(*args, tmp_path / f"{name}.png", title=name, **kwargs)
        data = path.read_bytes()
        assert data[:8] == PNG and len(data) > 1000


def test_plots_refuse_what_is_not_an_analysis(tmp_path, plant20):
    for function in (plot_loop, plot_sensitivity, plot_nichols, plot_nyquist):
        with pytest.raises(ValueError, match="LoopAnalysis"):
            function(plant20, tmp_path / "x.png")
    with pytest.raises(ValueError, match="both output and input"):
        pole_zero(plant20, output="attitude")
    with pytest.raises(ValueError, match="SISO"):
        pole_zero(plant20)


# ---------------------------------------------------------------------------
# the critical crossover

def test_critical_crossover_is_the_one_setting_the_phase_margin(tmp_path, analysis, captured):
    """Source: analyze_loop's phase margin (the smallest over all gain crossovers)."""
    critical = critical_crossover(analysis)
    assert len(analysis.gain_crossovers) >= 3
    assert critical.margin == analysis.phase_margin_deg
    # the fragile loop's critical crossover is a flexible one, not the first (rigid-body) crossover
    assert critical is not analysis.gain_crossovers[0]
    plot_loop(analysis, tmp_path / "loop.png")
    (highlighted,) = lines_by_gid(captured[0], "critical_crossover")
    np.testing.assert_allclose(highlighted.get_xdata(), [critical.omega_rad_s], rtol=0)
    np.testing.assert_allclose(highlighted.get_ydata(), [0.0], atol=0)     # on the 0 dB line
    (marked,) = lines_by_gid(captured[0], "gain_crossovers")
    np.testing.assert_allclose(marked.get_xdata(), [c.omega_rad_s for c in analysis.gain_crossovers], rtol=0)


def test_critical_crossover_in_hz(tmp_path, analysis, captured):
    plot_loop(analysis, tmp_path / "loop.png", hz=True, db=False)
    (highlighted,) = lines_by_gid(captured[0], "critical_crossover")
    np.testing.assert_allclose(highlighted.get_xdata(), [critical_crossover(analysis).omega_rad_s / (2 * np.pi)])
    np.testing.assert_allclose(highlighted.get_ydata(), [1.0])              # |L| = 1 on a magnitude axis


def test_no_gain_crossover_no_critical_one(plant20, sat, modes):
    """A loop gain far below 1 on the grid given: no gain crossover, an infinite phase margin.

    (The loop does cross at 1e-6 rad/s, where 1e-12 / w^2 = 1; an explicit grid is analysed as given,
    while the default grid would be widened down to it.)
    """
    tiny = control.tf([1e-12 * sat.total_inertia], [1], inputs=["attitude"], outputs=["torque"])
    grid = np.geomspace(modes.omega_rad_s[0], modes.omega_rad_s[-1], 4000)
    result = analyze_loop(plant20, tiny, omega=grid)
    assert result.gain_crossovers == () and math.isinf(result.phase_margin_deg)
    assert critical_crossover(result) is None


# ---------------------------------------------------------------------------
# modal labels: the collision rule as a pure function

def test_labels_of_nearly_coincident_modes_merge():
    """Two modes 1e-4 apart (relative) share one label; a third a decade away keeps its own."""
    labels = mode_labels([1.0, 1.0001, 10.0], [3, 4, 5])
    assert [text for _, text, _ in labels] == ["modes 3,4", "mode 5"]
    assert [members for _, _, members in labels] == [(3, 4), (5,)]
    assert labels[0][0] == pytest.approx(math.sqrt(1.0001))
    assert labels[1][0] == 10.0


def test_labels_a_decade_apart_stay_separate_whatever_the_order():
    labels = mode_labels([10.0, 1.0])
    assert [text for _, text, _ in labels] == ["mode 2", "mode 1"]
    assert [f for f, _, _ in labels] == [1.0, 10.0]


def test_label_tolerance_is_relative_and_chains():
    assert len(mode_labels([1.0, 1.04], tolerance=0.05)) == 1
    assert len(mode_labels([1.0, 1.06], tolerance=0.05)) == 2
    assert len(mode_labels([100.0, 100.01])) == 1            # scale-free: 1e-4 apart at 100 rad/s as well
    # each mode joins the group of the one below it
    assert [t for _, t, _ in mode_labels([1.0, 1.03, 1.06, 1.09])] == ["modes 1,2,3,4"]
    assert len(mode_labels([1.0, 1.0001], tolerance=0.0)) == 2


def test_labels_refuse_bad_input():
    with pytest.raises(ValueError, match="one mode number per frequency"):
        mode_labels([1.0, 2.0], [1])
    with pytest.raises(ValueError, match="> 0"):
        mode_labels([0.0, 2.0])


def test_the_loop_plot_writes_one_label_per_group(tmp_path, analysis, modes, captured):
    """ATS-D's symmetric and antisymmetric modes 15, 16 (and 17, 18; 19, 20) lie within 0.1 %: merged."""
    plot_loop(analysis, tmp_path / "loop.png")
    texts = [t.get_text() for ax in captured[0].axes for t in ax.texts if t.get_gid() == "mode_label"]
    w = modes.omega_rad_s
    assert (w[15] - w[14]) / w[14] < 1e-3
    assert "modes 15,16" in texts and "mode 1" in texts
    numbers = [int(n) for text in texts for n in text.split(" ")[1].split(",")]
    assert sorted(numbers) == list(range(1, MODES + 1))


# ---------------------------------------------------------------------------
# Nichols and Nyquist pass through the crossovers found

def test_nichols_passes_through_every_gain_crossover(tmp_path, analysis, plant20, controller, captured):
    """Source: python-control's evaluation of K P at the crossover frequencies (|L| = 1)."""
    w_c = np.array([c.omega_rad_s for c in analysis.gain_crossovers])
    np.testing.assert_allclose(np.abs(loop_of(controller, pair(plant20), w_c)), 1.0, rtol=1e-7)
    plot_nichols(analysis, tmp_path / "nichols.png")
    (curve,) = lines_by_gid(captured[0], "loop")
    phase, gain = np.asarray(curve.get_xdata(), float), np.asarray(curve.get_ydata(), float)
    expected = loop_of(controller, pair(plant20), w_c)
    for value in expected:
        wrapped = np.degrees(np.angle(value)) % 360 - 360
        distance = np.hypot(phase - wrapped, gain - 20 * np.log10(abs(value)))
        assert np.nanmin(distance) < 1e-5               # a point of the curve at (phase, 0 dB)
    (marked,) = lines_by_gid(captured[0], "gain_crossovers")
    np.testing.assert_allclose(marked.get_ydata(), 0.0, atol=1e-9)
    (critical_point,) = lines_by_gid(captured[0], "critical_point")
    assert (critical_point.get_xdata()[0], critical_point.get_ydata()[0]) == (-180.0, 0.0)


def test_nyquist_passes_through_every_gain_crossover(tmp_path, analysis, plant20, controller, captured):
    """Source: python-control's evaluation of K P at the crossover frequencies."""
    plot_nyquist(analysis, tmp_path / "nyquist.png")
    (curve,) = lines_by_gid(captured[0], "loop")
    points = np.asarray(curve.get_xdata(), float) + 1j * np.asarray(curve.get_ydata(), float)
    expected = loop_of(controller, pair(plant20), [c.omega_rad_s for c in analysis.gain_crossovers])
    np.testing.assert_allclose(np.abs(expected), 1.0, rtol=1e-7)
    for value in expected:
        assert np.min(np.abs(points - value)) < 1e-6     # on the unit circle, unclipped
    (marked,) = lines_by_gid(captured[0], "gain_crossovers")
    np.testing.assert_allclose(np.hypot(marked.get_xdata(), marked.get_ydata()), 1.0, rtol=1e-9)
    # clipped at radius 3, the curve never leaves the zoomed view
    assert np.max(np.abs(points)) <= 3.0 * (1 + 1e-12)


def test_nyquist_refuses_a_clip_inside_the_unit_circle(tmp_path, analysis):
    with pytest.raises(ValueError, match="clip"):
        plot_nyquist(analysis, tmp_path / "n.png", clip=0.5)


def test_sensitivity_peaks_are_marked_where_the_analysis_found_them(tmp_path, analysis, captured):
    plot_sensitivity(analysis, tmp_path / "s.png")
    (peak,) = lines_by_gid(captured[0], "sensitivity_peak")
    assert peak.get_xdata()[0] == analysis.sensitivity_peak_omega
    assert peak.get_ydata()[0] == pytest.approx(20 * np.log10(analysis.sensitivity_peak))
    (curve,) = lines_by_gid(captured[0], "sensitivity")
    assert np.nanmax(curve.get_ydata()) <= 20 * np.log10(analysis.sensitivity_peak) + 1e-9


# ---------------------------------------------------------------------------
# poles and zeros of torque -> attitude

def test_poles_are_the_modal_frequencies_and_zeros_the_clamped_boom_frequencies(sat, modes, plant20):
    """Sources: natural_modes (poles); one boom clamped at the root with its tip mass (zeros)."""
    poles, zeros = pole_zero(plant20, "attitude", "torque")
    assert np.count_nonzero(poles == 0) == 2                                  # the rigid rotation
    flexible = poles[poles != 0]
    anti = modes.omega_rad_s[modes.family == "antisymmetric"]
    np.testing.assert_allclose(np.abs(flexible), anti, rtol=1e-12)            # |s| = w_n
    np.testing.assert_allclose(-flexible.real / np.abs(flexible), ZETA, rtol=1e-9)
    boundary = BoomBoundary("symmetric", sat.tip_mass / sat.boom_mass, math.inf)
    clamped = family_roots(boundary, count=zeros.size)**2 * sat.frequency_scale
    assert zeros.size == anti.size
    np.testing.assert_allclose(zeros.real, 0.0, atol=0)
    np.testing.assert_allclose(zeros.imag, clamped, rtol=3e-7)
    # the SISO pair gives the same
    p2, z2 = pole_zero(pair(plant20))
    np.testing.assert_array_equal(p2, poles)
    np.testing.assert_array_equal(z2, zeros)


def test_closed_loop_poles_are_the_eigenvalues(plant20, controller):
    """Source: numpy eigenvalues of the closed-loop A (upper half-plane and real ones)."""
    closed = control.feedback(control.ss(controller) * pair(plant20), 1)
    poles, _ = pole_zero(closed)
    eigenvalues = np.linalg.eigvals(np.asarray(closed.A, float))
    upper = np.sort_complex(eigenvalues[eigenvalues.imag >= 0])
    np.testing.assert_allclose(np.sort_complex(poles), upper, rtol=1e-12, atol=1e-14)


def test_label_rows_leave_a_label_out_rather_than_overlap():
    from statespace.loop_plots import _label_rows
    assert _label_rows([0.0, 0.01, 0.02, 0.03, 1.0], gap=0.1) == [0, 1, 2, None, 0]
