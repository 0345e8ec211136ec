"""Tests of the general-satellite assembly (statespace.general_modes._Assembly) and of the functions
that mutation testing found untested.

The assembled nodal dynamic stiffness K(omega), the exact mass -dK/d omega^2 and the
equilibration D K D are checked against references that share nothing with them but the
satellite's description:

- the finite-element model (`statespace.general_finite_element`): with ONE Hermite element per
  boom its K and M are the static stiffness and the consistent mass of the exact static shapes,
  i.e. the first two terms of K(omega) = K_0 - omega^2 M_0 + O(omega^4), so the pencil
  (K(w) + w^2 M(w), M(w)) at a tiny w has the one-element model's eigenvalues (a congruence: the
  two DOF sets differ by an invertible change of variables); with many elements, its inertia count
  is the number of natural frequencies below omega, which Wittrick-Williams says is the number of
  negative eigenvalues of K(omega) plus the members' clamped-clamped frequencies below omega
  (closed form: cos b cosh b = 1, theta = n pi);
- the kinetic-energy quadrature of `statespace.boom_stiffness.boom_mass_product` (the exact mass);
- Sylvester's law of inertia for the equilibration (a positive diagonal congruence, unit diagonal);
- closed-form cantilever roots (cos b cosh b = -1) for the iteration over the modes;
- the documented limits and messages of `general_natural_modes`.
"""

import math

import numpy as np
import pytest
import scipy.linalg

import statespace.general_modes as gm
from statespace.general_finite_element import assemble_general_system, general_finite_element_modes
from statespace.general_modes import _Assembly, _Unresolved, general_natural_modes, nodal_dynamic_stiffness
from statespace.general_satellite import Boom, GeneralSatellite, RigidBody

#: roots of cos b cosh b = -1 (clamped-free) and of cos b cosh b = 1 (clamped-clamped)
CLAMPED_FREE = np.array([1.8751040687119611, 4.6940911329741746, 7.8547574382376126, 10.995540734875467])
CLAMPED_CLAMPED = np.array([4.7300407448627040, 7.8532046240958376, 10.995607838001671,
                            14.137165491257464, 17.278759657399480, 20.420352245626059])


def bending_pair():
    """Two bending booms in no common plane, off the centre of mass, one with a tip body; a full
    body inertia tensor (no torsion: the one-element model then has exactly the exact DOFs)."""
    return GeneralSatellite(RigidBody(mass=50.0, inertia=[[10.0, 0.5, 0.0], [0.5, 12.0, 0.3], [0.0, 0.3, 9.0]]), [
        Boom(root=[0.5, 0.2, 0.1], direction=[1.0, 0.2, 0.0], lateral=[0.0, 0.0, 1.0], length=4.0,
             mass_per_length=0.3, bending_stiffness=[100.0, 60.0], tip_mass=0.7, tip_inertia=[1e-2, 2e-2, 3e-2],
             name="a"),
        Boom(root=[-0.5, 0.0, 0.3], direction=[-1.0, 0.0, 0.3], lateral=[0.0, 1.0, 0.0], length=3.0,
             mass_per_length=0.2, bending_stiffness=[80.0, 80.0], name="b")], units="SI", name="pair")


def with_torsion():
    """`bending_pair` and a third boom with torsion and a tip body."""
    sat = bending_pair()
    booms = list(sat.booms) + [
        Boom(root=[0.0, -0.4, 0.0], direction=[0.0, -1.0, 0.2], lateral=[1.0, 0.0, 0.0], length=2.5,
             mass_per_length=0.25, bending_stiffness=[120.0, 90.0], torsional_stiffness=40.0,
             polar_inertia_per_length=2e-3, tip_mass=0.2, tip_inertia=[3e-3, 2e-3, 2e-3], name="c")]
    return GeneralSatellite(sat.body, booms, units="SI", name="three")


def members_below(sat, omega):
    """Clamped-clamped frequencies of every member (each bending plane, torsion) below omega, closed form."""
    total = 0
    for b in sat.booms:
        for ei in b.bending_stiffness:
            total += int(np.count_nonzero((CLAMPED_CLAMPED / b.length)**2 * math.sqrt(ei / b.mass_per_length)
                                          < omega))
        if b.torsional_stiffness is not None:
            theta = omega * b.length * math.sqrt(b.polar_inertia_per_length / b.torsional_stiffness)
            total += max(math.ceil(theta / math.pi) - 1, 0)
    return total


def negative_eigenvalues(matrix):
    return int(np.count_nonzero(np.linalg.eigvalsh(matrix) < 0.0))


def test_the_low_frequency_pencil_is_the_one_element_finite_element_model():
    """Reference: the one-element-per-boom finite-element K and M (static stiffness and consistent mass,
    Hermite cubics: the exact static shapes).  K(w) + w^2 M(w) -> K_0 and M(w) -> M_0 as w -> 0 (errors
    O(w^2) relative, w = 1e-4 here), and the two DOF sets differ by a congruence, so the generalized
    eigenvalues agree: six zeros (rigid motions) and the one-element model's flexible ones."""
    sat = bending_pair()
    fe = assemble_general_system(sat, 1)
    reference = scipy.linalg.eigh(fe.stiffness.toarray(), fe.mass.toarray(), eigvals_only=True)
    w = 1e-4
    k = nodal_dynamic_stiffness(sat, w)
    m = _Assembly(sat).mass_matrix(w)
    assert k.shape == m.shape == (14, 14)
    np.testing.assert_array_equal(k, k.T)
    np.testing.assert_array_equal(m, m.T)
    values = scipy.linalg.eigh(k + w * w * m, m, eigvals_only=True)
    np.testing.assert_allclose(values[:6], 0.0, atol=1e-9 * reference[-1])
    np.testing.assert_allclose(values[6:], reference[6:], rtol=1e-9)
    # K(w) + w^2 M(w) -> K_0: positive semi-definite (a strain energy)
    stiff = scipy.linalg.eigh(k + w * w * m, eigvals_only=True)
    assert np.count_nonzero(stiff < -1e-9 * stiff[-1]) == 0


def test_a_stack_of_frequencies_gives_a_stack_of_matrices():
    """Reference: the matrices at each frequency on its own (the vectorized assembly must not mix them)."""
    sat = with_torsion()
    assembly = _Assembly(sat)
    omega = np.array([0.3, 2.0, 7.5])
    k = assembly.matrix(omega)
    m = assembly.mass_matrix(omega)
    assert k.shape == m.shape == (3, assembly.size, assembly.size)
    for j, w in enumerate(omega):
        kj, mj = assembly.matrix(float(w)), assembly.mass_matrix(float(w))
        assert kj.shape == mj.shape == (assembly.size, assembly.size)
        np.testing.assert_allclose(k[j], kj, rtol=1e-14, atol=0)
        np.testing.assert_allclose(m[j], mj, rtol=1e-14, atol=0)
    np.testing.assert_allclose(nodal_dynamic_stiffness(sat, omega), k, rtol=1e-14, atol=0)


def test_the_frequency_is_taken_in_double_precision_whatever_its_type():
    """Consistency check (an invariance, not an outside reference): the same frequency as a Python float
    (a float32 value is exact in float64); a float32 or integer frequency must not be computed in lower
    precision."""
    sat = with_torsion()
    assembly = _Assembly(sat)
    w32 = np.float32(3.7)
    for got, want in [(assembly.matrix(w32), assembly.matrix(float(w32))),
                      (assembly.mass_matrix(w32), assembly.mass_matrix(float(w32))),
                      (assembly.matrix(np.array([w32, w32])), assembly.matrix(np.array([float(w32)] * 2))),
                      (assembly.mass_matrix(np.array([w32])), assembly.mass_matrix(np.array([float(w32)]))),
                      (assembly.matrix(2), assembly.matrix(2.0)),
                      (assembly.mass_matrix([2]), assembly.mass_matrix([2.0]))]:
        np.testing.assert_allclose(got, want, rtol=1e-14, atol=1e-14 * np.abs(want).max())


def fe_gaps(sat, modes):
    """Frequencies halfway (geometrically) between consecutive finite-element natural frequencies, with
    the number of natural frequencies (rigid ones included) below each: the reference count."""
    fe = general_finite_element_modes(sat, modes, elements_per_boom=40).omega_rad_s
    middles = np.sqrt(fe[:-1] * fe[1:])
    distinct = fe[1:] > fe[:-1] * (1 + 1e-6)
    return [(float(w), 6 + i + 1) for i, w in enumerate(middles) if distinct[i]] + [(0.5 * fe[0], 6)]


def test_negative_eigenvalues_plus_member_frequencies_count_the_natural_frequencies():
    """Reference: the finite-element model's natural frequencies (40 cubic elements a boom: converged
    to 1e-6 or better, far closer than the gaps used) and the members' clamped-clamped frequencies in
    closed form (Wittrick-Williams: J(w) = J_0(w) + the negative eigenvalues of K(w))."""
    sat = with_torsion()
    assembly = _Assembly(sat)
    cases = fe_gaps(sat, 14)
    omega = np.array([w for w, _ in cases])
    stack = nodal_dynamic_stiffness(sat, omega)
    for (w, expected), k in zip(cases, stack):
        single = nodal_dynamic_stiffness(sat, w)
        assert negative_eigenvalues(single) + members_below(sat, w) == expected, w
        assert negative_eigenvalues(k) + members_below(sat, w) == expected, w
        # the equilibrated matrix: a congruence, so the same inertia
        kd, d = assembly.equilibrated(w)
        assert negative_eigenvalues(kd) + members_below(sat, w) == expected, w


def test_the_exact_mass_is_the_kinetic_energy_of_the_exact_motion():
    """Reference: the kinetic-energy quadrature over body, booms and tips (`boom_mass_product`): for exact
    dynamic stiffness q^T (-dK/d omega^2) q is the mass of the exact motion with nodal values q.  And
    -dK/d omega^2 by central differences of K."""
    sat = with_torsion()
    assembly = _Assembly(sat)
    rng = np.random.default_rng(7)
    for w in (0.8, 6.0, 30.0):
        m = assembly.mass_matrix(w)
        for _ in range(3):
            q = rng.standard_normal(assembly.size)
            np.testing.assert_allclose(q @ m @ q, assembly.mass_product(w, q, w, q), rtol=1e-8)
        h = 1e-5 * w
        difference = -(assembly.matrix(w + h) - assembly.matrix(w - h)) / ((w + h)**2 - (w - h)**2)
        np.testing.assert_allclose(difference, m, rtol=1e-5, atol=1e-6 * np.abs(m).max())


@pytest.mark.parametrize("omega", [2.5, [0.4, 2.5, 9.0, 31.0, 47.0]])
def test_equilibration_is_a_positive_diagonal_congruence_with_unit_diagonal(omega):
    """Reference: its definition, D = diag(1/sqrt|K_ii|) > 0, so D K D has |diagonal| = 1 and, by
    Sylvester's law of inertia, the inertia of K; K from the public `nodal_dynamic_stiffness`."""
    sat = with_torsion()
    assembly = _Assembly(sat)
    k = nodal_dynamic_stiffness(sat, omega)
    kd, d = assembly.equilibrated(omega)
    assert kd.shape == k.shape and d.shape == k.shape[:-1]
    assert np.all(d > 0)
    diagonal = np.diagonal(k, axis1=-2, axis2=-1)
    np.testing.assert_allclose(d, 1.0 / np.sqrt(np.abs(diagonal)), rtol=1e-14)
    np.testing.assert_allclose(np.abs(np.diagonal(kd, axis1=-2, axis2=-1)), 1.0, rtol=1e-13)
    np.testing.assert_allclose(kd, d[..., :, None] * k * d[..., None, :], rtol=1e-14, atol=0)
    for a, b in zip(np.reshape(k, (-1,) + k.shape[-2:]), np.reshape(kd, (-1,) + k.shape[-2:])):
        assert negative_eigenvalues(a) == negative_eigenvalues(b)


def test_the_unresolved_error_carries_its_frequency():
    """Reference: its docstring (a RuntimeError naming the frequency, `omega` in rad/s)."""
    error = _Unresolved(2.718281828459045)
    assert isinstance(error, RuntimeError)
    assert error.omega == 2.718281828459045
    assert str(error) == "the count does not rise at the root found near 2.71828182845905 rad/s"


def test_iterating_yields_every_mode_in_order():
    """Reference: a cantilever on a body 1e9 times heavier, the clamped-free roots cos b cosh b = -1 in
    both planes (EI and 4 EI: b^2 sqrt(EI / (rho L^4)) times 1 and 2); modes n = 1.. labelled
    'flexible n'; the six rigid-body modes at zero frequency, infinite period."""
    length, rho, ei = 2.0, 0.5, 8.0            # sqrt(EI / (rho L^4)) = 1 rad/s
    sat = GeneralSatellite(RigidBody(mass=1e9, inertia=[1e9, 1e9, 1e9]), [
        Boom(root=[0.0, 0.0, 0.0], direction=[1.0, 0.0, 0.0], lateral=[0.0, 1.0, 0.0], length=length,
             mass_per_length=rho, bending_stiffness=[ei, 4 * ei])], units="SI")
    modes = general_natural_modes(sat, 5)
    expected = np.sort(np.concatenate([CLAMPED_FREE**2, 2 * CLAMPED_FREE**2]))[:5]
    listed = list(modes)
    assert len(listed) == 5
    assert [m.n for m in listed] == [1, 2, 3, 4, 5]
    assert [m.label for m in listed] == [f"flexible {i}" for i in range(1, 6)]
    assert modes.labels == tuple(f"flexible {i}" for i in range(1, 6))
    np.testing.assert_allclose([m.omega_rad_s for m in listed], expected, rtol=1e-8)
    rigid = modes.rigid_body_modes
    assert len(list(rigid)) == 6
    assert rigid.omega_rad_s.shape == rigid.frequency_hz.shape == rigid.period_s.shape == (6,)
    np.testing.assert_array_equal(rigid.omega_rad_s, 0.0)
    assert np.all(np.isinf(rigid.period_s))
    assert rigid.n.dtype.kind == "i" and np.all(rigid.n == 0)


def eight_torsion_booms():
    """Eight booms with torsion: an assembled order of 6 + 8 x 5 = 46, a memory bound of 16e6 / 46^2 = 7561."""
    booms = [Boom(root=[0.3 * math.cos(k), 0.3 * math.sin(k), 0.0], direction=[math.cos(k), math.sin(k), 0.0],
                  lateral=[0.0, 0.0, 1.0], length=3.0, mass_per_length=0.2, bending_stiffness=[50.0, 40.0],
                  torsional_stiffness=20.0, polar_inertia_per_length=1e-3, name=f"b{k}") for k in range(8)]
    return GeneralSatellite(body=RigidBody(mass=40.0, inertia=[12.0, 12.0, 20.0]), booms=booms, units="SI")


@pytest.mark.parametrize("count", [0, 10_001])
def test_the_count_is_checked_against_the_documented_range_by_name(count):
    """Reference: the documented range 1 .. MAX_MODE_SET = 10000 (flexible modes), checked before the
    memory bound (7561 here) that would otherwise refuse 10001 with another message."""
    sat = eight_torsion_booms()
    assert _Assembly(sat).size == 46
    with pytest.raises(ValueError, match=rf"^count must be an integer in \[1, 10000\] \(flexible modes\), "
                                         rf"got {count}$"):
        general_natural_modes(sat, count)


def test_the_memory_bound_admits_its_own_limit(monkeypatch):
    """Reference: the documented range [1, MAX_GENERAL_MODE_WORK // order^2] is inclusive: with the bound
    set to 3 x 14^2 (order 14), 3 modes are computed (the one-element model's lowest three flexible
    frequencies are an upper bound within 1 %) and 4 refused by name."""
    sat = bending_pair()
    monkeypatch.setattr(gm, "MAX_GENERAL_MODE_WORK", 3 * 14**2)
    modes = general_natural_modes(sat, 3)
    fe = general_finite_element_modes(sat, 3, elements_per_boom=40).omega_rad_s
    np.testing.assert_allclose(modes.omega_rad_s, fe, rtol=1e-6)
    with pytest.raises(ValueError, match=r"^count must be an integer in \[1, 3\] for 'pair'"):
        general_natural_modes(sat, 4)


def whisker(boom_mass, length, body_mass):
    """A body and one plain boom of mass `boom_mass` (no tip), EI = rho L^4 (so sqrt(EI / (rho L^4)) = 1 rad/s)
    in one plane and 4 EI in the other."""
    rho = boom_mass / length
    ei = rho * length**4
    return GeneralSatellite(RigidBody(mass=body_mass, inertia=[body_mass] * 3), [
        Boom(root=[0.0, 0.0, 0.0], direction=[1.0, 0.0, 0.0], lateral=[0.0, 1.0, 0.0], length=length,
             mass_per_length=rho, bending_stiffness=[ei, 4 * ei], name="whisker")], units="SI")


@pytest.mark.parametrize("length", [0.2, 5.0])
def test_the_lightest_boom_is_its_mass_rho_L_over_the_satellite_s(length):
    """Reference: the documented threshold LIGHTEST_BOOM_FRACTION = 1e-10 of the satellite's mass, on the
    boom's mass rho L (plus tip): 5e-11 refused by name, 1e-9 solved (its two lowest roots the first
    clamped-free root in each plane, b_1^2 times 1 and 2, the body being 1e9 times heavier); the
    boom's length (0.2 and 5) must not matter."""
    body = 50.0
    light = whisker(5e-11 * body / (1 - 5e-11), length, body)
    with pytest.raises(ValueError,
                       match="^boom 'whisker' with its tip is 5e-11 of the satellite's mass, below 1e-10"):
        general_natural_modes(light, 2)
    heavier = whisker(1e-9 * body / (1 - 1e-9), length, body)
    np.testing.assert_allclose(general_natural_modes(heavier, 2).omega_rad_s,
                               CLAMPED_FREE[0]**2 * np.array([1.0, 2.0]), rtol=1e-6)


def test_a_boom_of_exactly_the_lightest_fraction_is_solved():
    """Reference: the threshold is strict ("lighter than 1e-10 of the satellite"): rho L = 1 on a body of
    1e10 - 1 (total exactly 1e10, the fraction exactly the float 1e-10) is solved: the clamped-free roots."""
    sat = whisker(1.0, 2.0, 1e10 - 1.0)
    assert sat.total_mass == 1e10 and 1.0 / sat.total_mass == gm.LIGHTEST_BOOM_FRACTION
    np.testing.assert_allclose(general_natural_modes(sat, 2).omega_rad_s,
                               CLAMPED_FREE[0]**2 * np.array([1.0, 2.0]), rtol=1e-6)


# -- the guards of the root search, exercised by fault injection ---------------------------------------
# Each guard refuses a result the search could only produce by round-off; on ordinary satellites it never
# fires, so the faults are injected: a root search returning a point 1e-3 off the true root (the
# Wittrick-Williams count is exact there and does not rise across it), or roots handed back out of order,
# too few, or with a round-off bound past the limit.  The references are the closed-form cantilever roots
# and the documented behaviour of each guard.

def split_cantilever():
    """A cantilever on a body 1e9 times heavier, EI and 1.2 EI: roots b_n^2 and b_n^2 sqrt(1.2) rad/s,
    all simple (1.8751^2 = 3.516, 3.852, 22.03, 24.14, ...)."""
    length, rho, ei = 2.0, 0.5, 8.0            # sqrt(EI / (rho L^4)) = 1 rad/s
    return GeneralSatellite(RigidBody(mass=1e9, inertia=[1e9, 1e9, 1e9]), [
        Boom(root=[0.0, 0.0, 0.0], direction=[1.0, 0.0, 0.0], lateral=[0.0, 1.0, 0.0], length=length,
             mass_per_length=rho, bending_stiffness=[ei, 1.2 * ei])], units="SI", name="split")


SPLIT_ROOTS = np.sort(np.concatenate([CLAMPED_FREE**2, math.sqrt(1.2) * CLAMPED_FREE**2]))


@pytest.mark.parametrize("factor", [1 + 1e-3, 1 - 1e-3])
def test_a_root_the_count_does_not_rise_across_is_refused_by_name(monkeypatch, factor):
    """A root search landing 1e-3 above (below) the true root 3.516 rad/s: the count just below and just
    above that point is the same (7 above; 6 below), so the root is refused, named ('does not rise'),
    at the point found."""
    search = gm._newton_roots

    def off(assembly, lo, hi, index, window):
        roots, last = search(assembly, lo, hi, index, window)
        return roots * factor, last

    monkeypatch.setattr(gm, "_newton_roots", off)
    point = SPLIT_ROOTS[0] * factor
    with pytest.raises(ValueError, match=rf"^the Wittrick-Williams count of 'split' does not rise at {point:.6g} "
                                         r"rad/s, where the root search converged"):
        general_natural_modes(split_cantilever(), 1)


def test_a_breakdown_of_the_root_search_is_a_named_error(monkeypatch):
    """A RuntimeError inside the search becomes a ValueError naming the satellite and the cause."""
    def broken(*args):
        raise RuntimeError("injected")

    monkeypatch.setattr(gm, "_newton_roots", broken)
    with pytest.raises(ValueError, match=r"^the exact solver broke down for 'split' \(injected\): its parameters"):
        general_natural_modes(split_cantilever(), 1)


def test_a_cell_narrower_than_the_pole_width_is_refused_by_name(monkeypatch):
    """POLE_WIDTH set to 1: every cell the search splits (one holding a member's pole, or several roots)
    is 'narrower' than that, relative, so the first split refuses: a natural frequency on a pole.  With
    the real width (1e-13) the same satellite solves: its closed-form roots."""
    np.testing.assert_allclose(general_natural_modes(split_cantilever(), 6).omega_rad_s, SPLIT_ROOTS[:6],
                               rtol=1e-8)
    monkeypatch.setattr(gm, "POLE_WIDTH", 1.0)
    with pytest.raises(ValueError, match=r"^the exact solver broke down for 'split' \(a natural frequency "
                                         r"coincides with a member's clamped-clamped frequency\)"):
        general_natural_modes(split_cantilever(), 6)


def rearranged(monkeypatch, change):
    """`_isolated_roots` with its result passed through `change(roots, multiplicities, last)`."""
    isolate = gm._isolated_roots

    def changed(assembly, count):
        return change(*isolate(assembly, count))

    monkeypatch.setattr(gm, "_isolated_roots", changed)


def test_roots_out_of_order_are_refused_naming_the_first_descent(monkeypatch):
    """Roots handed back as [r0, r1, r3, r2, r4]: not monotone, first at r3 = 24.14 rad/s (the first
    gap, 0.34 rad/s, is below 1 rad/s: the descent, not the first small step, is named)."""
    order = np.array([0, 1, 3, 2, 4])
    rearranged(monkeypatch, lambda r, m, last: (r[order], m[order], {k: v[order] for k, v in last.items()}))
    with pytest.raises(ValueError, match=rf"^the Wittrick-Williams count of 'split' is not monotone near "
                                         rf"{SPLIT_ROOTS[3]:.6g} rad/s \(round-off"):
        general_natural_modes(split_cantilever(), 5)


def test_too_few_roots_are_refused_by_name(monkeypatch):
    """Three simple roots where four were asked: named, with how many were found."""
    rearranged(monkeypatch, lambda r, m, last: (r[:3], m[:3], {k: v[:3] for k, v in last.items()}))
    with pytest.raises(ValueError, match=r"^the exact solver found 3 of the 4 modes of 'split': its parameters"):
        general_natural_modes(split_cantilever(), 4)


def with_roundoff(bounds):
    def change(r, m, last):
        last = dict(last)
        last["roundoff"] = np.array(bounds, float)
        return r, m, last
    return change


@pytest.mark.parametrize("bound, shown", [(5e-6, "5e-06"), (np.nan, "nan")])
def test_a_root_sensitive_to_round_off_is_refused_naming_the_worst(monkeypatch, bound, shown):
    """Round-off bounds [1e-9, bound, 1e-8]: the second root (3.852 rad/s) is named with its bound, the
    largest (a NaN bound counts as the worst)."""
    rearranged(monkeypatch, with_roundoff([1e-9, bound, 1e-8]))
    with pytest.raises(ValueError, match=rf"^the root of 'split' at {SPLIT_ROOTS[1]:.6g} rad/s is sensitive to "
                                         rf"round-off \(bound {shown} on its relative change"):
        general_natural_modes(split_cantilever(), 3)


def test_a_round_off_bound_at_the_limit_is_accepted(monkeypatch):
    """Only a bound above ROOT_ROUNDOFF_LIMIT is refused ('more than' it, the module's docstring)."""
    rearranged(monkeypatch, with_roundoff([gm.ROOT_ROUNDOFF_LIMIT] * 3))
    np.testing.assert_allclose(general_natural_modes(split_cantilever(), 3).omega_rad_s, SPLIT_ROOTS[:3],
                               rtol=1e-8)
