"""The exact-switching engine against closed forms, invariants and the mpmath reference."""

import math

import numpy as np
import pytest
import scipy.linalg

from gearsym import GearParams, InputError
from gearsym.labels import COL_CODE
from gearsym.numeric.engine.flow import detect_period, mapping_structure, motion_class, run_batch, simulate
from gearsym.numeric.engine.propagator import build_tables


def free_flight(p: GearParams, u0, v0, t):
    """Closed form of u'' + 2 xi u' = f_av + f_e w^2 cos(w t + phi) (region D2) from t = 0."""
    w, z = p.omega, 2 * p.xi
    C = p.f_e * w**2 / (-(w**2) + 1j * z * w)  # particular solution Re(C e^{i(wt+phi)})
    up = lambda s: p.f_av * s / z + (C * np.exp(1j * (w * s + p.phi))).real
    vp = lambda s: p.f_av / z + (1j * w * C * np.exp(1j * (w * s + p.phi))).real
    # u = a + b e^{-z t} + up(t)
    b = -(v0 - vp(0.0)) / z
    a = u0 - up(0.0) - b
    return a + b * np.exp(-z * t) + up(t), -z * b * np.exp(-z * t) + vp(t)


def test_free_flight_matches_closed_form():
    p = GearParams(f_av=0.002, phi=0.7)
    res = run_batch(p, (0.0, 0.01), n_transient=0, n_record=1, dense_output=True)
    assert res.regions[0] == 0b010  # stayed in D2
    assert res.branches[0] == 0b010  # the mesh stayed in its gap
    t, u, v = res.dense[0].T
    ue, ve = free_flight(p, 0.0, 0.01, t)
    assert np.max(np.abs(u - ue)) < 1e-13
    assert np.max(np.abs(v - ve)) < 1e-13


def test_propagator_D2_equals_matrix_exponential():
    p = GearParams()
    tab = build_tables(p)
    s = tab.h ** np.arange(tab.order + 1)
    Phi = np.einsum("k,kab->ab", s, tab.phi_t[1, 5])
    A = np.array([[0.0, 1.0], [0.0, -2 * p.xi]])
    assert np.max(np.abs(Phi - scipy.linalg.expm(A * tab.h))) < 1e-15


@pytest.mark.parametrize("fav,guess,n", [(0.25, (1.3, 0.0), 1), (0.08, None, 1), (0.1, None, 1), (0.078, (0.13, 0.06), 2)])
def test_monodromy_determinant(fav, guess, n):
    from gearsym.numeric.maps.orbits import find_periodic_orbit

    orb = find_periodic_orbit(GearParams(f_av=fav), n, guess)
    assert orb.converged
    p = orb.params
    assert orb.determinant == pytest.approx(math.exp(-2 * p.xi * n * p.period), rel=1e-10)


def test_engine_matches_mpmath_on_double_sided_trajectory():
    from gearsym.numeric.reference.precise import precise_poincare

    from gearsym.verification.numeric import double_sided_start

    p = GearParams(f_av=0.058)
    start = double_sided_start(p, 10)
    fast = run_batch(p, start, n_transient=0, n_record=10, cross_capacity=200)
    codes = fast.rows(0)[:, COL_CODE].astype(int)
    assert {2, 3} <= set(codes.tolist())  # double-sided: crosses u = -1
    ref = np.array([[float(a), float(b)] for a, b in precise_poincare(p, tuple(start), 10)])[1:]
    assert np.max(np.abs(fast.poincare[0] - ref)) <= 1e-9


def test_crossing_times_match_mpmath():
    from gearsym.numeric.reference.precise import precise_flow

    p = GearParams(f_av=0.08)
    T = p.period
    fast = run_batch(p, (1.2, 0.0), n_transient=0, n_record=3, cross_capacity=50)
    ref = precise_flow(p, (1.2, 0.0), 0.0, [3 * T])
    cr = fast.rows(0)
    assert [c.subset for c in ref.crossings] == [("dD12", "dD21", "dD23", "dD32")[int(k)] for k in cr[:, COL_CODE]]
    assert np.max(np.abs(cr[:, 0] - np.array([float(c.t) for c in ref.crossings]))) < 1e-12


def test_short_excursion_inside_one_step_is_caught():
    """A D2 trajectory peaking at u = 1 + 1e-6 mid-step: both step ends are below 1."""
    p = GearParams(f_av=0.0, f_e=0.25)
    tab = build_tables(p)
    h = tab.h
    # free flight with zero velocity at t_g and u(t_g) = 1 + d; pick t_g where u'' = q(t_g) < 0
    j = 12
    t_g = (j + 0.5) * h
    q = p.f_av + p.f_e * p.omega**2 * math.cos(p.omega * t_g + p.phi)
    assert q < 0
    d = 1e-6
    # state at t_j of the D2 trajectory through (1 + d, 0) at t_g (closed form, run backwards)
    w, z = p.omega, 2 * p.xi
    C = p.f_e * w**2 / (-(w**2) + 1j * z * w)
    up = lambda s: (C * np.exp(1j * (w * s + p.phi))).real
    vp = lambda s: (1j * w * C * np.exp(1j * (w * s + p.phi))).real
    b = -(0.0 - vp(t_g)) / z * math.exp(z * t_g)
    a = 1 + d - up(t_g) - b * math.exp(-z * t_g)
    u_j = a + b * math.exp(-z * j * h) + up(j * h)
    v_j = -z * b * math.exp(-z * j * h) + vp(j * h)
    u_end = a + b * math.exp(-z * (j + 1) * h) + up((j + 1) * h)
    assert u_j < 1 and u_end < 1  # a per-step sign check sees nothing
    res = run_batch(p, (u_j, v_j), n_transient=0, n_record=1, cross_capacity=10,
                    start_time=np.array([j * h]))
    cr = res.rows(0)
    assert cr[:2, COL_CODE].tolist() == [1.0, 0.0]  # dD21 then dD12
    # first crossing time: root of the closed-form D2 solution u(t) = 1 before t_g
    from scipy.optimize import brentq

    t1 = brentq(lambda t: a + b * math.exp(-z * t) + up(t) - 1, j * h, t_g, xtol=1e-15)
    assert abs(cr[0, 0] - t1) < 1e-11
    assert j * h < cr[0, 0] < t_g < cr[1, 0] < (j + 1) * h


def test_lyapunov_sum_is_minus_two_xi():
    from gearsym.numeric.maps.lyapunov import lyapunov_spectrum

    for fav in (0.058, 0.08, 0.25):
        r = lyapunov_spectrum(GearParams(f_av=fav), transient=200, periods=2000)
        assert abs(r.sum + 2 * r.params.xi) <= 1e-6


def test_lyapunov_matches_floquet_on_periodic_orbit():
    """On a stable period-1 orbit, lambda_i = log|mu_i| / T (a second method)."""
    from gearsym.numeric.maps.lyapunov import lyapunov_spectrum
    from gearsym.numeric.maps.orbits import find_periodic_orbit

    p = GearParams(f_av=0.08)
    orb = find_periodic_orbit(p)
    r = lyapunov_spectrum(p, orb.fixed_point, transient=0, periods=4000)
    expected = np.sort(np.log(np.abs(orb.multipliers)) / p.period)[::-1]
    assert np.max(np.abs(r.exponents - expected)) < 2e-4


def test_shooting_converges_from_poor_guess():
    from gearsym.numeric.maps.orbits import find_periodic_orbit

    good = find_periodic_orbit(GearParams(f_av=0.08))
    guess = np.array([-0.5, 0.3])
    assert np.linalg.norm(guess - good.fixed_point) > 0.6
    poor = find_periodic_orbit(GearParams(f_av=0.08), guess=guess)
    assert poor.converged and poor.iterations >= 3
    assert np.max(np.abs(poor.fixed_point - good.fixed_point)) < 1e-9


def test_chain_rule_eigenvalues_equal_floquet_multipliers():
    from gearsym.numeric.maps.orbits import find_periodic_orbit, mapping_chain

    orb = find_periodic_orbit(GearParams(f_av=0.1))
    ch = mapping_chain(orb)
    assert ch.names == ("P1", "P5")
    assert np.allclose(np.sort_complex(ch.eigenvalues), np.sort_complex(orb.multipliers), atol=1e-9)


def test_poincare_points_are_periodic_and_stroboscopic():
    tr = simulate(GearParams(f_av=0.25), (1.5, 0.0), transient=200, periods=10)
    assert tr.motion == "no-impact" and tr.u_min > 1 and tr.crossings.shape[0] == 0
    assert detect_period(tr.poincare) == 1


def test_mapping_and_motion_names():
    assert mapping_structure([1, 0]) == "P5·P1"
    assert mapping_structure([0, 2, 3, 1]) == "P4·P3·P2·P1"
    assert mapping_structure([3, 2]) == "P3·P6"
    assert motion_class(0b001) == "no-impact"
    assert motion_class(0b111) == "double-sided"
    assert motion_class(0b010) == "no-contact"
    assert motion_class(0b110) == "back-side"


def test_unbounded_growth_is_reported():
    # no damping, forcing at resonance with the stiffness: response grows without bound
    p = GearParams(xi=0.0, k1=0.0, omega=1.0, f_e=10.0, f_av=2.0)
    tr = simulate(p, (2.0, 0.0), transient=0, periods=50000)
    assert tr.status == "diverged"


@pytest.mark.parametrize("bad", [(np.nan, 0.0), (0.0,), "x", (np.inf, 1.0)])
def test_bad_initial_state(bad):
    with pytest.raises(InputError):
        simulate(GearParams(), bad)


def test_bad_counts():
    with pytest.raises(InputError):
        simulate(GearParams(), periods=0)
    with pytest.raises(InputError):
        simulate(GearParams(), transient=-1)


def test_one_kernel_specialisation_for_single_runs_and_batches(monkeypatch):
    """A single run and a batch pass the kernel arguments of the same numba types.

    A read-only table for one parameter set and a writable one for a batch are two
    specialisations: every worker process would load (or compile) the second on its first
    sweep chunk, after the warm-up had loaded only the first.
    """
    from gearsym.numeric.engine import kernel

    real = kernel.integrate_batch
    seen = []

    def spy(*args):
        seen.append(tuple(real.typeof_pyval(a) for a in args))
        return real(*args)

    monkeypatch.setattr(kernel, "integrate_batch", spy)
    p = GearParams()
    run_batch(p, (0.0, 0.0), n_transient=1, n_record=2)
    run_batch([p.with_(f_av=f) for f in (0.05, 0.07, 0.09)], (0.0, 0.0), n_transient=1, n_record=2)
    run_batch(p, np.zeros((3, 2)), n_transient=1, n_record=2)
    assert len(seen) == 3 and seen[0] == seen[1] == seen[2]


def test_trajectory_samples_follow_the_printed_chaotic_trajectory():
    """The bearing model from rest has a chaotic transient (rounding differences grow ~e^0.9
    per period), so a run with finer sub-steps ends elsewhere; the samples integrate each
    recorded period again from its own start with 200 sub-steps per period instead of the
    engine's 65, and each segment's end meets the next Poincaré point of the printed run."""
    from gearsym.numeric.bench import bearing_model
    from gearsym.numeric.engine.flow import trajectory_samples

    m = bearing_model()
    if m is None:
        pytest.skip("the bearing example is not shipped")
    x0 = np.zeros(6)
    tr = simulate(m, x0, transient=100, periods=12)
    fine = simulate(m, x0, transient=100, periods=12, samples_per_period=200)
    assert np.max(np.abs(fine.poincare - tr.poincare)) > 1e-3     # the drift the samples avoid
    s = trajectory_samples(tr, x0, transient=100, samples_per_period=200)
    T = m.period
    t0 = 100 * T
    assert np.all(np.diff(s[:, 0]) >= 0) and s[0, 0] == t0 and s[-1, 0] == pytest.approx(t0 + 12 * T)
    for k in range(1, 13):   # the last sample of segment k-1, at t0 + k T
        seg = s[(s[:, 0] > t0 + (k - 1) * T) & (s[:, 0] <= t0 + k * T + 1e-9)]
        assert seg[-1, 0] == pytest.approx(t0 + k * T, abs=1e-9)
        assert np.max(np.abs(seg[-1, 1:] - tr.poincare[k - 1])) < 1e-11


@pytest.mark.parametrize("order", [6, 14])
def test_the_crossing_state_is_the_tables_state_at_the_crossing(order):
    """A crossing row's (u*, u'*) is the tables' polynomial Phi_{r,j}(s*) y + c_{r,j}(s*), both
    rows to their full order K, formed here with numpy from the tables and the state y at the
    step's start (the dense output, steps with no earlier crossing).  At a low order the
    derivative of the position polynomial alone (one order less) misses u' by ~ v_K s*^K,
    far above the 1e-13 asked."""
    from gearsym.labels import COL_X
    from gearsym.model.convert import as_model
    from gearsym.numeric.engine.flow import _forcing_arrays, compiled
    from gearsym.numeric.engine.kernel import combine_forcing

    p = GearParams(f_av=0.06)
    tab = build_tables(p, steps=36, order=order)
    m = as_model(p)
    ct = combine_forcing(tab.resp_t, _forcing_arrays(compiled(m), m, [m])[0][0])
    run = run_batch(p, (1.2, 0.0), n_transient=0, n_record=12, tables=tab, dense_output=True,
                    cross_capacity=400)
    rows, dense = run.rows(0), run.dense[0]
    M, K = tab.phi_t.shape[1], tab.phi_t.shape[2] - 1
    checked, worst_u, worst_v = 0, 0.0, 0.0
    for i, row in enumerate(rows):
        tc = row[0]
        before = np.nonzero(dense[:, 0] < tc)[0]
        if not len(before):
            continue
        tj, y = dense[before[-1], 0], dense[before[-1], 1:3]
        if i and rows[i - 1, 0] > tj:          # an earlier crossing in this step
            continue
        g = int(round((tj - tab.t_off) / tab.h))
        r = int(y[0] < 1.0) + int(y[0] < -1.0)  # the region y is in, counted from the top
        s = tc - tj
        pw = s ** np.arange(K + 1)
        coef = tab.phi_t[r, g % M] @ y + ct[r, g % M]          # (K + 1, 2) Taylor coefficients
        u, v = pw @ coef[:, 0], pw @ coef[:, 1]
        worst_u = max(worst_u, abs(row[COL_X] - u))
        worst_v = max(worst_v, abs(row[COL_X + 1] - v))
        checked += 1
    assert checked >= 10
    assert worst_u < 1e-13 and worst_v < 1e-13, (worst_u, worst_v)


def test_forcing_combination_is_the_full_sum_bit_for_bit():
    """ct[r, j, k, a] = sum over q of (t_a0 w0 + t_a1 w1), each term formed and added in the order
    of q from +0.0, summed here in plain Python floats (the same IEEE operations): the kernel
    leaves out W's zero products, which must leave every bit as it is, signs of zero included.
    W has every pattern per term (both factors nonzero, one zero, both zero, -0.0)."""
    from gearsym.numeric.engine.kernel import combine_forcing

    rng = np.random.default_rng(7)
    R, M, K1, Q = 3, 5, 6, 5
    resp = rng.standard_normal((R, M, K1, Q, 2, 2)) * 10.0 ** rng.integers(-8, 3, (R, M, K1, Q, 2, 2))
    resp[0, 0, 0, :, 1, 1] = 0.0            # zero products against nonzero W
    W = rng.standard_normal((R, Q, 2))
    W[:, 0, 0] = 0.0                         # a velocity-row forcing term
    W[:, 1, :] = 0.0                         # a harmonic with no forcing
    W[1, 2, 1] = -0.0
    W[2, 3, 0] = -0.0
    W[0, 4, :] = (-0.0, 0.0)
    ct = combine_forcing(resp, W)
    ref = np.empty_like(ct)
    for r in range(R):
        for j in range(M):
            for k in range(K1):
                for a in range(2):
                    acc = 0.0
                    for q in range(Q):
                        t = resp[r, j, k, q, a]
                        acc += float(t[0]) * float(W[r, q, 0]) + float(t[1]) * float(W[r, q, 1])
                    ref[r, j, k, a] = acc
    assert np.array_equal(ct.view(np.uint64), ref.view(np.uint64))
    assert np.count_nonzero(ct) > 0.9 * ct.size
