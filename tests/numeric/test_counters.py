"""The kernels' work counters (``run_batch(..., counters=True)``) against truths they do not
compute: the crossing rows the kernel records, the step count the tables fix, the saltation
matrix being the identity exactly when the field has no jump, and the trajectory of the
uncounted kernel (counting must not change a bit)."""

import math

import numpy as np
import pytest

from gearsym import GearParams
from gearsym.numeric.engine.flow import run_batch
from gearsym.numeric.engine.kernel import COUNTER_NAMES
from gearsym.numeric.engine.propagator import build_tables

from general_models import three_harmonic_model

ARRAYS = ("poincare", "crossings", "n_cross", "final", "tangent", "status", "delta_min", "delta_max",
          "branches", "regions", "lyap_sums")


def _same_bits(a, b):
    for name in ARRAYS:
        x, y = np.asarray(getattr(a, name)), np.asarray(getattr(b, name))
        assert x.shape == y.shape and x.tobytes() == y.tobytes(), name


def _check_invariants(c, B, periods, M, n_cross_total):
    assert set(c) == set(COUNTER_NAMES)
    assert c["steps"] == B * periods * M                       # the tables' sub-steps, all taken
    assert c["steps"] == c["steps_fast"] + c["steps_poly"] + c["steps_cross"]
    assert c["crossings"] == n_cross_total                     # every located crossing recorded
    assert c["restarts"] == c["crossings"]                     # one virtual-state restart each
    assert c["steps_cross"] <= c["crossings"]
    assert c["newton_iterations"] >= c["root_brackets"] >= c["crossings"]


@pytest.mark.parametrize("fav", [0.1, 0.08])
def test_paper_counts_match_the_recorded_crossings(fav):
    p = [GearParams(f_av=fav + 0.001 * i) for i in range(4)]
    x0 = np.array([[0.5, 0.0]] * 4)
    kw = dict(n_transient=0, n_record=40, cross_capacity=2000, tangent=True)
    plain = run_batch(p, x0, **kw)
    res = run_batch(p, x0, counters=True, **kw)
    assert plain.counters is None
    _same_bits(plain, res)
    assert res.status.tolist() == [0] * 4 and res.n_cross.sum() > 40
    c = res.counters
    _check_invariants(c, 4, 40, build_tables(p[0]).steps, int(res.n_cross.sum()))
    # the paper's field is continuous (no jump tables): S = I exactly, never applied
    assert c["saltations"] == 0
    # one coordinate: the segment loop runs once per sub-step and once more after each crossing
    passes = (c["fast"] + c["cheap_proved"] + c["early_exit"] + c["bound_proved"] + c["search_none"]
              + c["crossings"])
    assert passes == c["steps"] + c["crossings"]
    assert c["steps_fast"] == c["fast"] + c["cheap_proved"]
    # recorded from the first step: no transient sub-step, so the end-value bound never runs
    assert c["cheap_proved"] == 0
    # a polynomial is built for the coefficient bound, which every search follows, except where
    # u leaves the region by the step's end (a crossing is certain: no bound is tested)
    assert c["poly_builds"] == c["bound_proved"] + c["search_none"] + c["crossings"]
    assert c["bound_proved"] + c["search_none"] <= c["bound_tests"] <= c["poly_builds"]
    # every bracketed root is a crossing, a split of the step (at a root of u'', of u') or the
    # exact extreme of a step proved crossing-free
    assert c["root_brackets"] == c["crossings"] + c["split_a"] + c["split_v"] + c["extreme_roots"]


def test_free_flight_counts_no_crossing():
    p = GearParams(f_av=0.002, phi=0.7)
    res = run_batch(p, (0.0, 0.01), n_transient=0, n_record=1, cross_capacity=10, counters=True)
    assert res.regions[0] == 0b010 and res.n_cross[0] == 0
    c = res.counters
    assert c["crossings"] == c["steps_cross"] == c["restarts"] == 0
    assert c["steps"] == build_tables(p).steps


def test_contact_damping_applies_a_saltation_at_every_crossing():
    """With mesh damping only in contact the field jumps by -+ c u' on the boundary, u' != 0 at a
    transversal crossing, so S != I at every one (with the tangent carried)."""
    m = three_harmonic_model(0.1)
    kw = dict(n_transient=0, n_record=30, cross_capacity=2000)
    res = run_batch(m, (0.5, 0.0), tangent=True, counters=True, **kw)
    _same_bits(run_batch(m, (0.5, 0.0), tangent=True, **kw), res)
    c = res.counters
    assert res.n_cross[0] > 10
    _check_invariants(c, 1, 30, build_tables(m).steps, int(res.n_cross[0]))
    assert c["saltations"] == c["crossings"]
    assert run_batch(m, (0.5, 0.0), counters=True, **kw).counters["saltations"] == 0   # no tangent


def test_bearing_counts_match_the_recorded_crossings():
    from gearsym.numeric.bench import bearing_model

    m = bearing_model()
    if m is None:
        pytest.skip("the bearing example is not shipped")
    x0 = np.zeros((2, 6))
    x0[1, 0] = 0.3
    kw = dict(n_transient=0, n_record=20, cross_capacity=5000, tangent=True)
    plain = run_batch([m, m], x0, **kw)
    res = run_batch([m, m], x0, counters=True, **kw)
    _same_bits(plain, res)
    c = res.counters
    assert res.status.tolist() == [0, 0] and res.n_cross.sum() > 20
    _check_invariants(c, 2, 20, build_tables(m).steps, int(res.n_cross.sum()))
    assert c["saltations"] == c["crossings"]                   # the tangent goes through each
    E = len(m.structure.element_names)
    _check_nd_passes(c, E)
    assert c["cheap_proved"] == 0                              # recorded from the first step


def _check_nd_passes(c, E):
    # n-D: every pass of the segment loop (one per sub-step, one more after each crossing) tests
    # each of the E elements once; a test ends on the fast path, the deflection bound tables
    # (transient only), the early exit, the bound, a search without crossing or a crossing found
    # (the earliest of a pass is the one located)
    tests = E * (c["steps"] + c["crossings"])
    found = tests - (c["fast"] + c["cheap_proved"] + c["early_exit"] + c["bound_proved"]
                     + c["search_none"])
    assert found >= c["crossings"]
    assert c["poly_builds"] == tests - c["fast"] - c["cheap_proved"]
    assert c["bound_tests"] == c["bound_proved"] + c["search_none"] + found


def test_phase_fit_recovers_known_unit_costs():
    """Times made from known unit costs and mixes spread like the kernel's (sub-steps ~1e5, the
    rest 10-1000 times fewer): the fit gives those costs back, with zero residual."""
    from gearsym.numeric.bench.phases import fit_phase_costs

    rng = np.random.default_rng(3)
    counts = rng.uniform(0.5, 1.5, (10, 4)) * np.array([1e5, 1e4, 3e4, 5e3])
    cost = np.array([20e-9, 35e-9, 30e-9, 600e-9])
    c, res = fit_phase_costs(counts, counts @ cost)
    assert np.max(np.abs(c / cost - 1)) < 1e-9 and res < 1e-12


def test_transient_end_value_bound_changes_no_bit():
    """The transient's sub-steps take the end-value tables' bound (no polynomial); recording the
    same trajectory from its first step takes the polynomial path on every one of them.  Both
    must give the same states to the bit: the bound only ever skips work whose outcome is 'no
    crossing', and it must actually skip some here."""
    p = [GearParams(f_av=0.06 + 0.01 * i) for i in range(4)]
    x0 = np.array([[0.0, 0.0]] * 4)
    n_tr, n_rec = 30, 10
    late = run_batch(p, x0, n_transient=n_tr, n_record=n_rec, counters=True)
    full = run_batch(p, x0, n_transient=0, n_record=n_tr + n_rec, counters=True, cross_capacity=4000)
    assert late.counters["cheap_proved"] > 0 and full.counters["cheap_proved"] == 0
    for i in range(4):
        assert late.poincare[i].tobytes() == full.poincare[i][n_tr:].tobytes()
    assert late.final.tobytes() == full.final.tobytes()
    _check_invariants(late.counters, 4, n_tr + n_rec, build_tables(p[0]).steps, int(full.n_cross.sum()))


def test_nd_transient_deflection_bound_changes_no_bit():
    """The n-D kernel's transient sub-steps try each element's deflection bound tables before
    building its polynomial; recording the same bearing trajectories from their first step
    takes the polynomial path for every element off the fast path.  Both must give the same
    states to the bit, and the bound must actually prove some elements here."""
    from gearsym.numeric.bench import bearing_model

    m = bearing_model()
    if m is None:
        pytest.skip("the bearing example is not shipped")
    x0 = np.zeros((3, 6))
    x0[1, 0] = 0.3
    x0[2, 1] = -0.2
    n_tr, n_rec = 30, 10
    late = run_batch([m] * 3, x0, n_transient=n_tr, n_record=n_rec, counters=True, cross_capacity=5000)
    full = run_batch([m] * 3, x0, n_transient=0, n_record=n_tr + n_rec, counters=True,
                     cross_capacity=5000)
    assert late.status.tolist() == full.status.tolist() == [0, 0, 0]
    assert late.counters["cheap_proved"] > 0 and full.counters["cheap_proved"] == 0
    assert late.counters["poly_builds"] < full.counters["poly_builds"]
    for i in range(3):
        assert late.poincare[i].tobytes() == full.poincare[i][n_tr:].tobytes()
    assert late.final.tobytes() == full.final.tobytes()
    E = len(m.structure.element_names)
    M = build_tables(m).steps
    _check_invariants(late.counters, 3, n_tr + n_rec, M, int(full.n_cross.sum()))
    _check_nd_passes(late.counters, E)
    # the counted work is the same but for the elements the bound proved: on sub-steps that start
    # at s = 0 in place of the polynomial's bound test, and after a crossing (s > 0) before its
    # monotone test too -- where it must have proved some here
    lc, fc = late.counters, full.counters
    for name in ("steps", "crossings", "restarts", "fast"):
        assert lc[name] == fc[name], name
    assert lc["early_exit"] < fc["early_exit"]
    assert (lc["cheap_proved"] + lc["early_exit"] + lc["bound_proved"] + lc["search_none"]
            == fc["early_exit"] + fc["bound_proved"] + fc["search_none"])


def test_the_slope_certificate_holds_against_the_roots_of_u_prime():
    """kernel._slope_keeps_sign: where it says u' keeps its sign on [s0, h], numpy's roots of the
    derivative polynomial (companion matrix, no code shared) have none there; and on the paper's
    diagram loads it replaces every split of a crossing search at a root of u''."""
    from gearsym.numeric.engine.kernel import _slope_keeps_sign

    rng = np.random.default_rng(7)
    K, h = 14, 0.3
    proved = refuted = 0
    for _ in range(4000):
        c = rng.normal(size=K + 1) / np.array([math.factorial(k) for k in range(K + 1)])
        c[1] *= rng.uniform(0.0, 2.0)
        s0 = rng.choice([0.0, rng.uniform(0.0, h)])
        v0 = float(np.polyval(np.polyder(c[::-1]), s0))
        ok = _slope_keeps_sign(c, K, s0, h, v0)
        roots = np.roots(np.polyder(c[::-1]))
        real = roots[abs(roots.imag) < 1e-9].real
        inside = real[(real >= s0) & (real <= h)]
        if ok:
            proved += 1
            assert inside.size == 0, (c, s0, inside)
        elif inside.size:
            refuted += 1
    assert proved > 1000 and refuted > 200      # both outcomes are exercised
    p = [GearParams(f_av=f) for f in np.linspace(0.05, 0.1, 8)]
    c = run_batch(p, (0.0, 0.0), n_transient=100, n_record=20, counters=True).counters
    assert c["split_a"] == 0 and c["crossings"] > 8 * 100


def test_the_crossing_root_gives_u_prime_and_u_second_from_its_last_evaluation():
    """kernel._crossing_root: the same root as kernel._bracket_root, and u', u'' there (from the
    Taylor coefficients of its last evaluation) equal numpy's polyval of the derivative
    polynomials at that root to rounding (relative 1e-14)."""
    from gearsym.numeric.engine.kernel import _bracket_root, _crossing_root

    rng = np.random.default_rng(11)
    K, h = 14, 0.3
    checked = 0
    for _ in range(2000):
        c = rng.normal(size=K + 1) / np.array([math.factorial(k) for k in range(K + 1)])
        target = float(np.polyval(c[::-1], rng.uniform(0.0, h)))
        g0, gh = float(np.polyval(c[::-1], 0.0)) - target, float(np.polyval(c[::-1], h)) - target
        if g0 * gh >= 0.0:
            continue
        tay = np.empty(2)
        s = _crossing_root(c, K, 0.0, h, g0, target, g0, gh, None, tay)
        assert s == _bracket_root(c, K, 0.0, h, g0, 0, target, g0, gh, None, True)
        d1 = float(np.polyval(np.polyder(c[::-1]), s))
        d2 = float(np.polyval(np.polyder(c[::-1], 2), s))
        scale = np.abs(c).sum()
        assert abs(tay[0] - d1) <= 1e-14 * scale and abs(tay[1] - d2) <= 1e-14 * scale, (tay, d1, d2)
        checked += 1
    assert checked > 500


def test_side_by_side_horner_chains_give_the_bits_of_separate_passes():
    """kernel._horner01/_horner_dd/_horner012 run several Horner chains in one loop; each
    chain must be the separate pass's arithmetic: bit for bit equal to kernel._horner and
    kernel._horner_d on random polynomials and points (signed zeros included), and within
    rounding of numpy's polyval of the derivative polynomials."""
    from gearsym.numeric.engine.kernel import _horner, _horner01, _horner012, _horner_d, _horner_dd

    rng = np.random.default_rng(5)
    K = 14
    for _ in range(500):
        c = rng.normal(size=K + 1) / np.array([math.factorial(k) for k in range(K + 1)])
        for s in (0.0, float(rng.uniform(0.0, 0.3)), float(rng.uniform(0.0, 2.0))):
            sep = [_horner(c, K, s)] + [_horner_d(c, K, s, d) for d in (1, 2, 3)]
            got = [*_horner012(c, K, s), _horner_dd(c, K, s, 2)[1]]
            assert np.array(got).tobytes() == np.array(sep).tobytes()
            assert np.array(_horner01(c, K, s)).tobytes() == np.array(sep[:2]).tobytes()
            assert np.array(_horner_dd(c, K, s, 1)).tobytes() == np.array(sep[1:3]).tobytes()
            assert np.array(_horner_dd(c, K, s, 2)).tobytes() == np.array(sep[2:4]).tobytes()
            ref = [np.polyval(np.polyder(c[::-1], d) if d else c[::-1], s) for d in range(4)]
            assert np.allclose(sep, ref, rtol=1e-13, atol=1e-15 * np.abs(c).sum() * (1 + s) ** K)


def test_polynomial_builds_from_the_contiguous_rows_are_the_tables_coefficients():
    """kernel._u_rows_into / _coef_rows (the build the one-coordinate kernel makes at every
    polynomial sub-step): on the paper model's tables and a trajectory's forcing coefficients,
    the coefficients are numpy's Phi_k,00 y0 + Phi_k,01 y1 + c_k,0 formed from the tables
    themselves, to the bit, for every region and sub-step."""
    from gearsym.numeric.engine.kernel import _coef_rows, _u_rows_into, combine_forcing
    from gearsym.model.convert import as_model
    from gearsym.numeric.engine.flow import _forcing_arrays, compiled

    p = as_model(GearParams(f_av=0.07))
    tab = build_tables(p)
    W = _forcing_arrays(compiled(p), p, [p])[0][0]
    ct = combine_forcing(tab.resp_t, W)
    R, M, K1 = tab.phi_t.shape[:3]
    urow = np.full((R, M, 3, K1), np.nan)
    _u_rows_into(tab.phi_t, ct, urow, True)
    rng = np.random.default_rng(5)
    uc = np.empty(K1)
    for r in range(R):
        for j in range(M):
            y0, y1 = rng.normal(size=2)
            _coef_rows(urow, r, j, y0, y1, K1 - 1, uc)
            want = tab.phi_t[r, j, :, 0, 0] * y0 + tab.phi_t[r, j, :, 0, 1] * y1 + ct[r, j, :, 0]
            assert uc.tobytes() == want.tobytes(), (r, j)
    # a second trajectory's forcing rewrites only the forcing row
    W2 = _forcing_arrays(compiled(p), p, [p.with_(f_av=0.2)])[0][0]
    ct2 = combine_forcing(tab.resp_t, W2)
    _u_rows_into(tab.phi_t, ct2, urow, False)
    assert np.array_equal(urow[:, :, 2], ct2[:, :, :, 0])
    assert np.array_equal(urow[:, :, 0], tab.phi_t[:, :, :, 0, 0])


def test_the_quadratic_bound_holds_against_the_polynomials_extremes():
    """kernel._quadratic_inside (the transient's bound where the motion turns in a step): where it
    says the polynomial stays inside (lo, hi) on [0, h], its extremes there -- the ends and the
    real roots of its derivative (numpy's companion matrix, no code shared) -- are inside; and it
    proves many turning polynomials the first-order bound |g - g(0)| <= sum |c_k| h^k cannot."""
    from gearsym.numeric.engine.kernel import _quadratic_inside

    rng = np.random.default_rng(11)
    K, h = 14, 0.3
    fact = np.array([math.factorial(k) for k in range(K + 1)], dtype=float)
    proved = first_order = 0
    for _ in range(4000):
        c = rng.normal(size=K + 1) / fact
        c[1] *= rng.uniform(0.0, 0.6)          # slow: the motion turns inside the step
        lo = c[0] - rng.uniform(0.0, 0.1)
        hi = c[0] + rng.uniform(0.0, 0.1)
        hk = h ** np.arange(K + 1)
        rest = float(np.sum(np.abs(c[3:]) * hk[3:]))
        if not _quadratic_inside(c[0], c[1], c[2], h, rest, lo, hi):
            continue
        proved += 1
        dev = float(np.sum(np.abs(c[1:]) * hk[1:]))
        first_order += c[0] - dev > lo and c[0] + dev < hi
        poly = np.polynomial.Polynomial(c)
        pts = [0.0, h] + [z.real for z in poly.deriv().roots() if abs(z.imag) < 1e-12 and 0.0 < z.real < h]
        vals = poly(np.array(pts))
        assert np.all(vals > lo) and np.all(vals < hi), (c, lo, hi)
    assert proved > 400 and first_order < proved / 2, (proved, first_order)


def test_the_extreme_root_is_the_bracket_roots_with_the_value_from_its_last_evaluation():
    """kernel._extreme_root: the same root as kernel._bracket_root (d = 1, Halley), to the bit,
    and u there from its last evaluation's Taylor coefficients: within 1e-15 of a Horner pass at
    the root, and of the polynomial's least or greatest value (numpy's roots of u', no code
    shared)."""
    from gearsym.numeric.engine.kernel import _bracket_root, _extreme_root, _horner, _horner_d

    rng = np.random.default_rng(13)
    K, h = 14, 0.3
    fact = np.array([math.factorial(k) for k in range(K + 1)], dtype=float)
    tested = 0
    for _ in range(2000):
        c = rng.normal(size=K + 1) / fact
        c[1] *= 0.2                            # slow: u' changes sign in the step more often
        v0, vh = _horner_d(c, K, 0.0, 1), _horner_d(c, K, h, 1)
        if v0 * vh >= 0.0:
            continue
        s_ref = _bracket_root(c, K, 0.0, h, v0, 1, 0.0, v0, vh, None, True)
        s, ue = _extreme_root(c, K, 0.0, h, v0, v0, vh, None)
        assert s == s_ref
        scale = max(1.0, abs(c[0]))
        assert abs(ue - _horner(c, K, s)) <= 1e-15 * scale
        roots = [z.real for z in np.polynomial.Polynomial(c).deriv().roots()
                 if abs(z.imag) < 1e-9 and 0.0 < z.real < h]
        assert min(abs(ue - np.polynomial.Polynomial(c)(z)) for z in roots) <= 1e-14 * scale
        tested += 1
    assert tested > 200


def test_the_inverse_hermite_start_is_next_to_the_root_and_changes_only_the_start():
    """kernel._inverse_hermite_start: on monotone pieces of random polynomials it lies far nearer
    the crossing than the secant point does, and a crossing search from it finds the root the
    search from the secant point finds (numpy's roots agree with both; no code shared), with
    fewer evaluations."""
    from gearsym.numeric.engine.kernel import (
        _crossing_root, _horner, _horner_d, _inverse_hermite_start)

    rng = np.random.default_rng(17)
    K, h = 14, 0.3
    fact = np.array([math.factorial(k) for k in range(K + 1)], dtype=float)
    ratios, evals = [], {True: 0, False: 0}
    tay = np.empty(2)
    for _ in range(3000):
        c = rng.normal(size=K + 1) / fact
        c[1] = rng.choice([-1.0, 1.0]) * rng.uniform(0.3, 1.5)   # a crossing, not a grazing
        v = [_horner_d(c, K, s, 1) for s in np.linspace(0.0, h, 31)]
        if min(v) * max(v) <= 0.0:
            continue                                              # not monotone
        target = _horner(c, K, rng.uniform(0.05, 0.25))
        g0, gh = _horner(c, K, 0.0) - target, _horner(c, K, h) - target
        s0 = _inverse_hermite_start(0.0, h, g0, gh, _horner_d(c, K, 0.0, 1), _horner_d(c, K, h, 1),
                                    _horner_d(c, K, 0.0, 2), _horner_d(c, K, h, 2))
        p = np.polynomial.Polynomial(c) - target
        root = min((z.real for z in p.roots() if abs(z.imag) < 1e-9 and 0.0 <= z.real <= h),
                   key=lambda z: abs(p(z)))
        for _ in range(2):                                        # polish numpy's root
            root -= p(root) / p.deriv()(root)
        secant = g0 / (g0 - gh) * h
        ratios.append(abs(s0 - root) / max(abs(secant - root), 1e-300))
        sign = -1.0 if g0 < 0.0 else 1.0
        found = []
        for start in (True, False):
            cnt = np.zeros(len(COUNTER_NAMES), dtype=np.int64)
            found.append(_crossing_root(c, K, 0.0, h, sign, target, g0, gh, cnt, tay,
                                        s0 if start else -1.0))
            assert abs(found[-1] - root) <= 1e-14
            evals[start] += int(cnt[COUNTER_NAMES.index("newton_iterations")])
        # both are the polynomial's root to the rounding of g near it (a few ulps of s)
        assert abs(found[0] - found[1]) <= 2e-15
    assert len(ratios) > 500
    assert np.median(ratios) < 1e-2
    # on these random polynomials (larger high derivatives than a model's) about 0.7 of the
    # secant start's evaluations; on the paper diagram the counters give 1.0 against 2.0
    assert evals[True] < 0.8 * evals[False], evals


def test_a_crossing_from_rest_falls_back_to_the_secant_start():
    """A trajectory at rest just inside the gap crosses in its first sub-step with u' = 0 at the
    step's start, where the inverse Hermite start has no derivative to invert: it says so (-1) and
    the search starts from the secant point.  The points agree with SciPy's event-driven
    integration (the baseline, no code shared) from the same start, with and without tangent."""
    from gearsym.numeric.engine.kernel import _inverse_hermite_start
    from gearsym.numeric.reference.baseline import baseline_poincare

    assert _inverse_hermite_start(0.0, 0.3, -1e-4, 2e-3, 0.0, 0.1, 0.2, 0.2) == -1.0
    p = GearParams(f_av=0.1)
    x0 = (0.9999, 0.0)
    ref = baseline_poincare(p, x0, n_transient=0, n_record=6)[1:]  # its first point is x0
    for tangent in (False, True):
        res = run_batch([p], x0, n_transient=0, n_record=5, tangent=tangent)
        assert res.status.tolist() == [0]
        assert np.max(np.abs(res.poincare[0] - ref)) < 1e-7
