"""The plant's checks and counts: tests added for the mutants mutation testing left alive (docs/mutation.md).

Independent sources: the definition of the modal form of A (2x2 blocks
[[0, 1], [-w^2, -2 zeta w]] on the diagonal, zeros elsewhere), built by
hand here; python-control's own timebase convention (dt = None is
"unspecified", not continuous); the exact root solver `natural_modes`
(bracketing and refinement, not the Wittrick-Williams count that
`modes_below` uses); the documented asymptote of `modes_below` computed
by hand.
"""

import math
import warnings

import control
import numpy as np
import pytest

from statespace import Satellite, Station, natural_modes, plant
from statespace.limits import MAX_MODES
from statespace.plant import check_modal_plant, modal_parameters, modes_below

ATS_D = Satellite.ats_d()


def _modal(omega, zeta):
    """A modal-form plant built by hand from (w_j, zeta_j): one input on each velocity, C = I."""
    n = len(omega)
    a = np.zeros((2 * n, 2 * n))
    for j, (w, z) in enumerate(zip(omega, zeta)):
        a[2 * j:2 * j + 2, 2 * j:2 * j + 2] = [[0.0, 1.0], [-w**2, -2 * z * w]]
    b = np.zeros((2 * n, 1))
    b[1::2, 0] = 1.0
    return a, b, np.eye(2 * n), np.zeros((2 * n, 1))


OMEGA, ZETA = [0.0, 2.0, 3.0], [0.0, 0.1, 0.25]


def test_modal_parameters_of_a_hand_built_plant():
    omega, zeta = modal_parameters(control.ss(*_modal(OMEGA, ZETA)))
    np.testing.assert_allclose(omega, OMEGA, rtol=1e-15)
    np.testing.assert_allclose(zeta, ZETA, rtol=1e-15)


OFF_BLOCK = [(i, k) for i in range(6) for k in range(6) if i // 2 != k // 2]


@pytest.mark.parametrize("i, k", OFF_BLOCK)
def test_any_coupling_between_blocks_is_refused(i, k):
    """Every entry of A outside the 2x2 diagonal blocks (3 blocks: 24 entries), one at a time."""
    a, b, c, d = _modal(OMEGA, ZETA)
    a[i, k] = 1e-3
    with pytest.raises(ValueError, match=r"^A is not in modal form: blocks \[\[0, 1\], \[-w\^2, -2 zeta w\]\]"):
        modal_parameters(control.ss(a, b, c, d))


@pytest.mark.parametrize("j", range(3))
@pytest.mark.parametrize("entry, value", [((0, 0), 1e-3), ((0, 1), 1.5), ((0, 1), 0.0)])
def test_a_wrong_upper_row_of_a_block_is_refused(j, entry, value):
    """The position row of each block must be exactly [0, 1] (the other checks pass on these)."""
    a, b, c, d = _modal(OMEGA, ZETA)
    a[2 * j + entry[0], 2 * j + entry[1]] = value
    with pytest.raises(ValueError, match="A is not in modal form"):
        modal_parameters(control.ss(a, b, c, d))


def test_an_odd_number_of_states_is_refused():
    a = np.zeros((3, 3))
    with pytest.raises(ValueError, match=r"^A must be made of 2x2 modal blocks \(an even number of states\)$"):
        modal_parameters(control.ss(a, np.ones((3, 1)), np.ones((1, 3)), 0))


def test_check_modal_plant_names_the_wrong_type():
    with pytest.raises(ValueError, match=r"must be a control.StateSpace from statespace.plant, got str$"):
        check_modal_plant("plant")
    with pytest.raises(ValueError, match=r"^g must be a control.StateSpace .* got TransferFunction$"):
        check_modal_plant(control.tf([1], [1, 0, 0]), name="g")


def test_an_unspecified_timebase_is_not_continuous():
    """python-control's dt = None means 'unspecified'; the exact ZOH needs a plant declared continuous."""
    s = control.ss(*_modal(OMEGA, ZETA), None)
    assert s.dt is None
    with pytest.raises(ValueError, match=r"must be continuous-time \(dt = 0\), got dt = None"):
        check_modal_plant(s)
    assert check_modal_plant(control.ss(*_modal(OMEGA, ZETA))) is not None


def test_a_boolean_position_is_refused():
    for position in (True, False):
        with pytest.raises(ValueError, match="position must be a finite number, got "):
            Station("s", "displacement", position)


def test_an_unknown_quantity_is_refused_by_name():
    with pytest.raises(ValueError, match=r"^Station quantity must be 'displacement' or 'bending_moment', "
                                         r"got 'slope'$"):
        Station("s", "slope", 1.0)


def test_modes_below_counts_beyond_the_first_hundreds():
    """Between modes 440 and 460 of ATS-D (lambda L0 ~ 700): the count = the modes the root solver finds below.

    Here the count is 1 more than the asymptote int(2 beta / pi), which must therefore not be used.
    """
    w = natural_modes(ATS_D, 462).omega_rad_s
    for k in (440, 445, 451, 456):
        omega = (w[k - 1] + w[k]) / 2                  # between mode k and mode k + 1
        assert modes_below(ATS_D, omega) == k
    low = math.sqrt(w[440] * w[441])
    assert modes_below(ATS_D, low) == 441


def test_modes_below_is_counted_up_to_the_limit():
    """Between modes 4000 and 4001 (lambda L0 ~ 1999.75 pi, below the (MAX_MODES + 8) pi switch): counted."""
    w = natural_modes(ATS_D, 4002).omega_rad_s
    assert modes_below(ATS_D, (w[3999] + w[4000]) / 2) == 4000


def test_modes_below_far_up_is_the_documented_asymptote():
    """Past beta = (MAX_MODES + 8) pi, the count is int(2 beta / pi) (by hand), not counted."""
    for beta in ((MAX_MODES + 8.5) * np.pi, (MAX_MODES + 8) * np.pi * (1 + 1e-12), 1e5):
        omega = beta**2 * ATS_D.frequency_scale
        expected = int(2 * math.sqrt(omega / ATS_D.frequency_scale) / math.pi)
        assert modes_below(ATS_D, omega) == expected
    assert modes_below(ATS_D, ((MAX_MODES + 8.5) * np.pi)**2 * ATS_D.frequency_scale) == 2 * MAX_MODES + 17


# ---------------------------------------------------------------------------
# mode selection and the plant's arguments

def test_one_flexible_mode_is_kept():
    """modes=1: 2 (N + 2) = 6 states (the docstring), the flexible one at the first root of the solver."""
    g = plant(ATS_D, modes=1, zeta=0.0)
    assert g.nstates == 6
    omega, _ = modal_parameters(g)
    np.testing.assert_allclose(omega[2:], natural_modes(ATS_D, 1).omega_rad_s, rtol=1e-15)


def test_omega_max_at_the_upper_mode_of_a_close_pair_keeps_both():
    """Modes 1291 and 1292 of ATS-D (by the root solver) differ by 5e-10 relative, within the 1e-9 margin
    of the count: omega_max = w_1292 keeps 1292 modes (w <= omega_max), omega_max = w_1291 keeps 1291."""
    w = natural_modes(ATS_D, 1294).omega_rad_s
    assert 0 < w[1291] / w[1290] - 1 < 1e-9
    g = plant(ATS_D, omega_max=float(w[1291]), zeta=0.0)
    assert g.nstates == 2 * (1292 + 2)
    g = plant(ATS_D, omega_max=float(w[1290]), zeta=0.0)
    assert g.nstates == 2 * (1291 + 2)


def test_omega_max_may_keep_exactly_max_modes():
    """Between modes MAX_MODES and MAX_MODES + 1 (by the root solver): all MAX_MODES kept, none refused."""
    w = natural_modes(ATS_D, MAX_MODES + 2).omega_rad_s
    g = plant(ATS_D, omega_max=float((w[MAX_MODES - 1] + w[MAX_MODES]) / 2), zeta=0.0)
    assert g.nstates == 2 * (MAX_MODES + 2)
    with pytest.raises(ValueError, match=f"more than the {MAX_MODES} a plant may have"):
        plant(ATS_D, omega_max=float((w[MAX_MODES] + w[MAX_MODES + 1]) / 2), zeta=0.0)


def test_mode_count_and_selection_messages():
    with pytest.raises(ValueError, match=r"^give exactly one of modes \(a count\) or omega_max \(a cut-off in rad/s\)$"):
        plant(ATS_D, modes=2, omega_max=1.0)
    with pytest.raises(ValueError, match=r"^modes must be an integer in \[0, 2000\] \(flexible modes kept\), got -1$"):
        plant(ATS_D, modes=-1)
    with pytest.raises(ValueError, match=r"^reference_modes must be an integer in \[5, 10000\] \(modes summed for "
                                         r"the static correction, more than the 4 kept\), got 4$"):
        plant(ATS_D, modes=4, static_correction=True, reference_modes=4)


def test_a_rigid_only_plant_takes_no_damping_ratios():
    """modes=0: no flexible mode, so zeta has shape (0,); the static correction may sum from mode 1."""
    g = plant(ATS_D, modes=0, zeta=[])
    assert g.nstates == 4
    g = plant(ATS_D, modes=0, static_correction=True, reference_modes=1)
    assert g.nstates == 4


def test_the_documented_default_of_reference_modes():
    """reference_modes=1000 is the default (the signature and docstring)."""
    default = plant(ATS_D, modes=4, static_correction=True)
    explicit = plant(ATS_D, modes=4, static_correction=True, reference_modes=1000)
    np.testing.assert_array_equal(default.D, explicit.D)
    other = plant(ATS_D, modes=4, static_correction=True, reference_modes=1001)
    assert np.any(other.D != default.D)


@pytest.mark.parametrize("name", ["", 5, None])
def test_the_system_name_must_be_a_non_empty_string(name):
    with pytest.raises(ValueError, match=f"^name must be a non-empty string, got {name!r}$"):
        plant(ATS_D, modes=1, name=name)


def test_state_labels_follow_the_modal_order():
    """Pairs (q_j, dq_j): rigid translation, rigid rotation, then flexible modes 1.. in frequency order."""
    g = plant(ATS_D, modes=2)
    assert g.state_labels == ["q_translation", "dq_translation", "q_rotation", "dq_rotation",
                              "q_1", "dq_1", "q_2", "dq_2"]


def test_modal_parameters_of_rigid_blocks_raise_no_warning():
    """omega = 0 blocks: zeta reported 0 without a 0/0 warning on the way."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        omega, zeta = modal_parameters(plant(ATS_D, modes=2, zeta=0.01))
    np.testing.assert_array_equal(omega[:2], 0.0)
    np.testing.assert_array_equal(zeta, [0.0, 0.0, 0.01, 0.01])


# ---------------------------------------------------------------------------
# stations

def test_stations_that_are_not_a_sequence_are_named():
    with pytest.raises(ValueError, match=r"^stations must be a sequence of Station, got 5$"):
        plant(ATS_D, modes=1, stations=5)


def test_max_stations_are_accepted():
    from statespace.limits import MAX_STATIONS
    stations = [Station(f"s{k}", "displacement", 0.0) for k in range(MAX_STATIONS)]
    g = plant(ATS_D, modes=1, stations=stations)
    assert g.noutputs == 7 + MAX_STATIONS


def test_a_root_station_is_the_root_moment():
    """A bending-moment station at z = 0 (the root, in range) is the root moment's row, on each boom."""
    g = plant(ATS_D, modes=3, stations=[Station("m1", "bending_moment", 0.0),
                                        Station("m2", "bending_moment", 0.0, boom=2),
                                        Station("m_half", "bending_moment", 0.5)])
    c = {name: np.asarray(g.C)[k] for k, name in enumerate(g.output_labels)}
    np.testing.assert_array_equal(c["m1"], c["root_moment_1"])
    np.testing.assert_array_equal(c["m2"], c["root_moment_2"])


def test_out_of_range_stations_name_the_coordinate():
    half = ATS_D.body_radius + ATS_D.boom_length
    with pytest.raises(ValueError, match=r"position = 1000.0 ft is off the satellite: accepted range is "
                                         rf"\[{-half:g}, {half:g}\] ft \(u from the centre of mass\)$"):
        plant(ATS_D, modes=1, stations=[Station("a", "displacement", 1000.0)])
    with pytest.raises(ValueError, match=r"position = -1.0 ft is off the satellite: accepted range is "
                                         rf"\[0, {ATS_D.boom_length:g}\] ft \(z from the boom root\)$"):
        plant(ATS_D, modes=1, stations=[Station("a", "bending_moment", -1.0)])


def test_stations_within_the_rounding_slack_are_clipped_onto_the_satellite():
    """A station up to 1e-12 (relative) beyond a boom end is on it: moved to the end, not evaluated outside.

    Checked against the boundary conditions: the bending moment at the free tip is zero (a point tip
    mass, Frisch's model), at z = 0 it is the root moment; beyond the slack the station is refused.
    """
    length = ATS_D.boom_length
    g = plant(ATS_D, modes=3, stations=[Station("tip", "bending_moment", length * (1 + 5e-13)),
                                        Station("root", "bending_moment", -length * 5e-13),
                                        Station("tip_u", "displacement", -(ATS_D.body_radius + length) * (1 + 5e-13))])
    c = {name: np.asarray(g.C)[k] for k, name in enumerate(g.output_labels)}
    np.testing.assert_array_equal(c["root"], c["root_moment_1"])
    assert np.abs(c["tip"][4::2]).max() <= 1e-9 * np.abs(c["root_moment_1"][4::2]).max()
    exact = plant(ATS_D, modes=3, stations=[Station("tip_u", "displacement", -(ATS_D.body_radius + length))])
    np.testing.assert_array_equal(c["tip_u"], np.asarray(exact.C)[-1])
    for position in (length * (1 + 2e-12), -length * 2e-12):
        with pytest.raises(ValueError, match="is off the satellite"):
            plant(ATS_D, modes=1, stations=[Station("m", "bending_moment", position)])
