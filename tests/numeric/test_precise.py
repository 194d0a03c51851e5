"""Tests of the mpmath Taylor-series reference integrator (gearsym.numeric.reference.precise)."""

from __future__ import annotations

import random

import mpmath
import numpy as np
import pytest
import sympy as sp
from mpmath import mp, mpf

from gearsym import PAPER, GearParams, InputError
from gearsym.store import numeric_system
from gearsym.numeric.reference import precise as P
from gearsym.numeric.reference.baseline import baseline_trajectory
from gearsym.numeric.reference.precise import PreciseCrossing, PreciseResult, precise_field, precise_flow, precise_poincare
from gearsym.symbolic import paper as M

from general_models import general_model, three_harmonic_model, two_element_model


def _period(p):
    return 2 * mp.pi / mpf(p.omega)


# ---------------------------------------------------------------------------------------------
# The right-hand side is the symbolic model's.


def test_field_equals_codegen_mp_fields_at_random_points():
    ns = numeric_system()
    rng = random.Random(7)
    for _ in range(4):
        p = GearParams(
            xi=rng.uniform(0, 0.2), k1=rng.uniform(0, 0.5), omega=rng.uniform(0.2, 2.0),
            f_e=rng.uniform(-1, 1), f_av=rng.uniform(-0.5, 0.5), phi=rng.uniform(-3, 3),
        )
        args = (p.xi, p.k1, p.omega, p.f_e, p.f_av, p.phi)
        for r in range(3):
            for _ in range(3):
                t, u, v = rng.uniform(-50, 50), rng.uniform(-3, 3), rng.uniform(-2, 2)
                mine = precise_field(p, r, t, (u, v), dps=40)
                with mp.workdps(50):
                    ref = ns.mp_fields[r](mpf(t), mpf(u), mpf(v), *(mpf(a) for a in args))
                    for a, b in zip(mine, ref):
                        assert abs(a - b) < mpf(10) ** -35 * (1 + abs(b))


def test_tables_match_codegen_split_and_model_branches():
    A, W = numeric_system().tables(PAPER.with_(phi=0.4))
    with mp.workdps(30):
        Am, Wm = P.region_tables(PAPER.with_(phi=0.4))
        np.testing.assert_allclose(np.array(Am, dtype=float), A, rtol=0, atol=1e-15)
        np.testing.assert_allclose(np.array(Wm, dtype=float), W, rtol=0, atol=1e-15)
    for (kappa, d), region in zip(P.BRANCHES, M.REGIONS):
        assert sp.simplify(region.branch - kappa * (M.x1 - d)) == 0
    for s in M.BOUNDARY_SUBSETS:
        i, j = M.REGIONS.index(M.REGION_BY_NAME[s.source]), M.REGIONS.index(M.REGION_BY_NAME[s.target])
        assert P.SUBSET_OF[(i, j)] == s.name


# ---------------------------------------------------------------------------------------------
# Free flight in D2: u'' + 2 xi u' = f_av + F cos(w t + phi), F = f_e w^2.


def _free_flight(p, x0, t0):
    """Closed form u(t), v(t) in D2 (mpmath at the current precision)."""
    xi, w, fav, phi = (mpf(getattr(p, n)) for n in ("xi", "omega", "f_av", "phi"))
    F = mpf(p.f_e) * w**2
    a = -F / (w**2 + 4 * xi**2)
    b = 2 * xi * F / (w * (w**2 + 4 * xi**2))
    u0, v0, t0 = mpf(x0[0]), mpf(x0[1]), mpf(t0)
    c0, s0 = mpmath.cos(w * t0 + phi), mpmath.sin(w * t0 + phi)
    B = (fav / (2 * xi) + w * (-a * s0 + b * c0) - v0) / (2 * xi)  # coefficient of e^{-2 xi (t - t0)}
    C = u0 - B - fav * t0 / (2 * xi) - a * c0 - b * s0

    def u(t):
        e = mpmath.exp(-2 * xi * (t - t0))
        return C + B * e + fav * t / (2 * xi) + a * mpmath.cos(w * t + phi) + b * mpmath.sin(w * t + phi)

    def v(t):
        e = mpmath.exp(-2 * xi * (t - t0))
        return -2 * xi * B * e + fav / (2 * xi) + w * (-a * mpmath.sin(w * t + phi) + b * mpmath.cos(w * t + phi))

    return u, v


def test_free_flight_matches_closed_form():
    p = PAPER.with_(f_av=0.01, phi=0.3)
    x0, t0 = ("0.1", "0.05"), "0.7"
    with mp.workdps(50):
        T = _period(p)
        times = [mpf(t0) + k * T / 4 for k in range(9)]  # two periods
        res = precise_flow(p, x0, t0, times)
        u, v = _free_flight(p, x0, t0)
        assert res.crossings == []
        for t, (uu, vv) in zip(times, res.states):
            assert abs(uu - u(t)) < mpf(10) ** -30
            assert abs(vv - v(t)) < mpf(10) ** -30
            assert abs(uu) < 1  # the closed form is valid: the motion stayed in D2


def test_precision_is_consistent_across_dps():
    with mp.workdps(70):
        T = _period(PAPER)
        a = precise_flow(PAPER, (1.2, 0), 0, [T], dps=40).states[0]
        b = precise_flow(PAPER, (1.2, 0), 0, [T], dps=60).states[0]
        assert max(abs(a[0] - b[0]), abs(a[1] - b[1])) < mpf(10) ** -38


# ---------------------------------------------------------------------------------------------
# Tangent: trace A_r = -2 xi and S = I, so det Y(t) = exp(-2 xi (t - t0)).


def test_tangent_determinant_with_crossings():
    p = PAPER.with_(f_av=0.08)
    with mp.workdps(50):
        T = _period(p)
        times = [k * T / 2 for k in range(1, 7)]  # 3 periods
        res = precise_flow(p, (1.2, 0), 0, times, tangent=True)
        assert len(res.crossings) >= 4
        assert {c.subset for c in res.crossings} >= {"dD12", "dD21"}
        for t, Y in zip(res.times, res.tangent):
            assert abs(mpmath.det(Y) - mpmath.exp(-2 * mpf(p.xi) * t)) < mpf(10) ** -30


def test_tangent_matches_finite_differences():
    p = PAPER
    with mp.workdps(50):
        T = _period(p)
        res = precise_flow(p, ("1.2", 0), 0, [T], tangent=True)
        eps = mpf(10) ** -15
        for j in range(2):
            xp = [mpf("1.2"), mpf(0)]
            xm = list(xp)
            xp[j] += eps
            xm[j] -= eps
            sp_ = precise_flow(p, xp, 0, [T]).states[0]
            sm_ = precise_flow(p, xm, 0, [T]).states[0]
            for i in range(2):
                fd = (sp_[i] - sm_[i]) / (2 * eps)
                assert abs(fd - res.tangent[0][i, j]) < mpf(10) ** -20


# ---------------------------------------------------------------------------------------------
# Second method: SciPy DOP853 (rtol = atol = 1e-12) with terminal events.


def test_agrees_with_scipy_dop853_with_events():
    p = PAPER.with_(f_av=0.08)
    T = p.period
    ref = baseline_trajectory(p, (1.2, 0.0), 0.0, 3 * T, rtol=1e-12, atol=1e-12)
    with mp.workdps(50):
        res = precise_flow(p, (1.2, 0.0), 0, [3 * T])
    assert [c.subset for c in res.crossings] == [c[3] for c in ref["crossings"]]
    for c, (tc, _, vc, _) in zip(res.crossings, ref["crossings"]):
        assert abs(float(c.t) - tc) < 1e-9
        assert abs(float(c.x[1]) - vc) < 1e-9
    np.testing.assert_allclose([float(v) for v in res.states[0]], ref["x"][-1], rtol=0, atol=1e-9)


# ---------------------------------------------------------------------------------------------
# A short excursion across u = 1 and back, inside what is one Taylor step.


def _grazing_start(p, t0, depth):
    """Velocity v0 at u0 = 1 - 1e-6 so that the D2 closed form peaks at 1 + depth (at 60 digits)."""
    u0 = mpf(1) - mpf(10) ** -6

    def peak_excess(v0):
        u, v = _free_flight(p, (u0, v0), t0)
        tm = mpmath.findroot(v, t0 + 2 * (1 - u0) / v0)
        return u(tm) - 1 - depth

    v0 = mpmath.findroot(peak_excess, mpf("1.6e-4"))
    return (u0, v0)


def test_short_excursion_inside_one_step_is_found():
    p = PAPER.with_(f_av=0.08)
    with mp.workdps(60):
        t0 = mp.pi / mpf(p.omega)  # cos(w t0) = -1: u'' < 0 near u = 1 in D2
        depth = mpf(10) ** -20
        x0 = _grazing_start(p, t0, depth)
        t1 = t0 + mpf("0.5")
        res = precise_flow(p, x0, t0, [t1])
        u, _ = _free_flight(p, x0, t0)
        # both ends of the interval are in D2: an endpoint sign test would see nothing
        assert x0[0] < 1 and res.states[0][0] < 1 and u(t1) < 1
        assert [c.subset for c in res.crossings] == ["dD21", "dD12"]
        t_in, t_out = res.crossings[0].t, res.crossings[1].t
        assert 0 < t_out - t_in < mpf(10) ** -8  # the excursion lasts ~2.5e-9
        # the interval took a single step apart from the two restarts at the crossings
        assert res.n_steps == 3
        # crossing times agree with the closed form (D1 differs by O(depth) only inside)
        assert abs(u(t_in) - 1) < mpf(10) ** -38
        assert abs(mpmath.findroot(lambda t: u(t) - 1, t_in) - t_in) < mpf(10) ** -30
        assert abs(mpmath.findroot(lambda t: u(t) - 1, t_out) - t_out) < mpf(10) ** -25
        for c in res.crossings:
            assert c.x[0] == 1


def test_touch_without_crossing_and_start_on_boundary():
    p = PAPER.with_(f_av=0.08)
    with mp.workdps(50):
        # on the boundary with u' = 0 and u'' > 0 (t = 0): heads into D1, leaves it later via dD12
        res = precise_flow(p, (1, 0), 0, [mpf(10)])
        assert res.crossings and res.crossings[0].subset == "dD12"
        # u' = 0 and u'' < 0 (t = pi/w): heads into D2 at once, so no crossing is recorded at t0
        t0 = mp.pi / mpf(p.omega)
        res = precise_flow(p, (1, 0), t0, [t0 + 1])
        assert res.crossings == [] and res.states[0][0] < 1


# ---------------------------------------------------------------------------------------------
# Poincaré points and the API.


def test_precise_poincare_matches_flow():
    with mp.workdps(50):
        pts = precise_poincare(PAPER, (1.2, 0), 2, theta=0.5, dps=30)
        T = _period(PAPER)
        t0 = mpf("0.5") / mpf(PAPER.omega)
        flow = precise_flow(PAPER, (1.2, 0), t0, [t0, t0 + T, t0 + 2 * T], dps=30)
        assert len(pts) == 3 and pts[0] == (mpf(1.2), mpf(0))
        for a, b in zip(pts, flow.states):
            assert abs(a[0] - b[0]) < mpf(10) ** -28 and abs(a[1] - b[1]) < mpf(10) ** -28


def test_result_types():
    res = precise_flow(PAPER, (0.5, 0.1), 0, [0, 5, 5, 30], dps=20, tangent=True)
    assert isinstance(res, PreciseResult) and len(res.states) == len(res.tangent) == 4
    assert res.states[1] == res.states[2]
    assert res.states[0] == (mpf("0.5"), mpf("0.1"))
    assert all(isinstance(c, PreciseCrossing) for c in res.crossings)
    assert all(isinstance(v, mpf) for s in res.states for v in s)
    assert mp.dps == 15  # global precision untouched


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"times": [2, 1]}, r"times\[1\]=1 .*sorted"),
        ({"times": [-1]}, r"times\[0\]=-1 is before t0"),
        ({"times": [float("nan")]}, r"times\[0\]=nan is not finite"),
        ({"times": []}, r"empty"),
        ({"x0": (1, 2, 3)}, r"x0=.*pair"),
        ({"x0": (1, float("inf"))}, r"x0\[1\]=inf"),
        ({"x0": (1, "abc")}, r"x0\[1\]='abc'"),
        ({"dps": 5}, r"dps=5"),
        ({"tangent": 1}, r"tangent=1"),
        ({"max_step": 0}, r"max_step=0"),
    ],
)
def test_input_errors(kwargs, match):
    args = {"x0": (0.0, 0.0), "times": [1.0]}
    args.update(kwargs)
    x0, times = args.pop("x0"), args.pop("times")
    with pytest.raises(InputError, match=match):
        precise_flow(PAPER, x0, 0, times, **args)


def test_poincare_input_errors():
    with pytest.raises(InputError, match="n_periods=-1"):
        precise_poincare(PAPER, (0, 0), -1)
    with pytest.raises(InputError, match="params="):
        precise_poincare({"xi": 0.1}, (0, 0), 1)


# ---------------------------------------------------------------------------------------------
# General one-coordinate models: harmonics, asymmetric gaps, contact damping, several elements.


GENERAL = {"gear_general": general_model, "three_harmonic": three_harmonic_model, "two_elements": two_element_model}


@pytest.mark.parametrize("name", sorted(GENERAL))
def test_general_field_equals_codegen_mp_fields_at_random_points(name):
    from gearsym.codegen import compile_model

    model = GENERAL[name]()
    cm = compile_model(model.structure)
    rng = random.Random(11)
    for r in range(cm.regions):
        for _ in range(4):
            t, u, v = rng.uniform(-50, 50), rng.uniform(-3, 3), rng.uniform(-2, 2)
            mine = precise_field(model, r, t, (u, v), dps=40)
            with mp.workdps(50):
                ref = cm.mp_fields[r](mpf(t), mpf(u), mpf(v), *(mpf(a) for a in model.values))
                for a, b in zip(mine, ref):
                    assert abs(a - b) < mpf(10) ** -35 * (1 + abs(b))


@pytest.mark.parametrize("name", sorted(GENERAL))
def test_general_tables_bounds_and_branches_match_codegen_and_symbolic_layer(name):
    from gearsym.codegen import compile_model

    model = GENERAL[name]()
    cm = compile_model(model.structure)
    A, W = cm.tables(model)
    with mp.workdps(30):
        tab = P.precise_tables(model)
        assert (tab.regions, 2 * tab.H + 1) == A.shape[:2]
        np.testing.assert_allclose(np.array(tab.A, dtype=float), A, rtol=1e-14, atol=1e-15)
        np.testing.assert_allclose(np.array(tab.W, dtype=float), W, rtol=1e-14, atol=1e-15)
        np.testing.assert_array_equal([float(b) for b in tab.bounds], cm.bounds(model))
        # each element's branch per region: the symbolic layer's label '+', '0', '-'
        values = dict(zip(model.structure.symbols, model.values))
        for region, branches in zip(cm.symbolic.regions, tab.branches):
            for e, lab, (kappa, d) in zip(model.structure.elements, region.branches, branches):
                want = {"+": (1, float(e.gap_drive.subs(values))), "0": (0, 0.0),
                        "-": (1, -float(e.gap_back.subs(values)))}[lab]
                assert (kappa, float(d)) == want


def test_contact_damped_tangent_matches_finite_differences_and_liouville():
    """S = I + (F+ - F-) e1^T / u' is a shear here; the tangent it gives equals central
    differences of the flow itself, and det Y = exp(-2 xi * time in contact) (S has det 1)."""
    model = three_harmonic_model()
    x0 = ("-1.0", "-1.2")
    with mp.workdps(50):
        T = 2 * mp.pi / mpf(model.omega)
        res = precise_flow(model, x0, 0, [T], tangent=True)
        assert {c.subset for c in res.crossings} == {"dD12", "dD21", "dD23", "dD32"}
        eps = mpf(10) ** -15
        columns = []
        for du, dv in ((eps, 0), (0, eps)):
            plus = precise_flow(model, (mpf(x0[0]) + du, mpf(x0[1]) + dv), 0, [T]).states[0]
            minus = precise_flow(model, (mpf(x0[0]) - du, mpf(x0[1]) - dv), 0, [T]).states[0]
            columns.append([(a - b) / (2 * eps) for a, b in zip(plus, minus)])
        fd = mpmath.matrix(columns).T
        assert mpmath.mnorm(fd - res.tangent[0], 1) < mpf(10) ** -20
        assert mpmath.mnorm(res.tangent[0] - mpmath.eye(2), 1) > mpf("0.1")  # a real test
        # time spent in the gap D2: from each crossing into D2 to the next crossing (or T)
        ts = [c.t for c in res.crossings] + [T]
        gap = sum(ts[i + 1] - ts[i] for i, c in enumerate(res.crossings) if c.subset in ("dD12", "dD32"))
        assert mpf(x0[0]) < -0.6  # starts in contact (D3)
        expected = mpmath.exp(-2 * mpf(model.xi) * (T - gap))
        assert abs(mpmath.det(res.tangent[0]) - expected) < mpf(10) ** -30


def test_general_crossing_codes_and_values():
    model = two_element_model()
    with mp.workdps(40):
        res = precise_flow(model, (2.5, 0.0), 0, [mpf(20)], dps=30)
    names = [c.subset for c in res.crossings]
    assert names[0] == "dD12"  # from u = 2.5 (D1, the stop engaged) down through u = 2
    for c in res.crossings:
        i, j = int(c.subset[2]) - 1, int(c.subset[3]) - 1
        b = min(i, j)
        assert c.code == 2 * b + (1 if j < i else 0)
        assert float(c.x[0]) == [2.0, 1.0, -0.625, -1.5][b]


def test_general_region_and_model_errors():
    with pytest.raises(InputError, match=r"region=5 must be an integer 0..4 \(D1, D2, D3, D4, D5\)"):
        precise_field(two_element_model(), 5, 0, (0, 0))
    with pytest.raises(InputError, match=r"region=3 must be an integer 0..2"):
        precise_field(PAPER, 3, 0, (0, 0))
