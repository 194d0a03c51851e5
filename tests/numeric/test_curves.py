"""Two-parameter curves (issue 22 item 5): every check against a truth the curve solver does not
compute -- a closed form, the Liouville invariant det M = exp(-2 xi T), the paper's one-parameter
period doubling, or a one-parameter ``continue_orbit`` run (Brent on det(M + I) along a branch,
not the bordered Newton system of the curve)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gearsym.errors import InputError
from gearsym.numeric.maps.continuation import continue_orbit
from gearsym.numeric.maps.curves import continue_curve
from gearsym.numeric.maps.orbits import find_periodic_orbit
from gearsym.params import GearParams

XI, FE = 0.024, 0.25


# all of this module's tests run on one pytest-xdist worker (--dist loadgroup), so that
# the module-scoped fixtures `pd_curve` and `fold_curve` are computed once, not once per worker
pytestmark = pytest.mark.xdist_group("numeric/test_curves")


@pytest.fixture(scope="module")
def pd_curve():
    return continue_curve(GearParams(), "pd", "omega", 0.61, 0.64, "f_av", (0.1, 0.07), step=0.005)


@pytest.fixture(scope="module")
def fold_curve():
    # the single-sided orbit at omega = 0.61 folds near f_av = 0.316 (test_continuation)
    return continue_curve(GearParams(), "fold", "omega", 0.61, 0.62, "f_av", (0.25, 0.4), step=0.005)


def test_k1_zero_grazing_curve_is_the_closed_form():
    """With k1 = 0 the permanent-contact orbit is u = 1 + f_av + A cos(w t - delta), A = f_e w^2 /
    sqrt((1 - w^2)^2 + (2 xi w)^2), tan delta = 2 xi w / (1 - w^2): it grazes u = 1 where f_av = A,
    at its minimum w t* = delta + pi."""
    r = continue_curve(GearParams(k1=0.0), "grazing", "omega", 0.61, 0.7, "f_av", (0.3, 0.1),
                       guess=(1.3, 0.0))
    assert r.status == "ok" and len(r.points) >= 5
    assert r.points[0].params["omega"] == 0.61 and r.points[-1].params["omega"] == 0.7
    for p in r.points:
        w = p.params["omega"]
        amp = FE * w * w / math.sqrt((1 - w * w) ** 2 + (2 * XI * w) ** 2)
        assert abs(p.params["f_av"] - amp) < 1e-8, p.params
        delta = math.atan2(2 * XI * w, 1 - w * w)
        assert abs(p.t_star - (delta + math.pi) / w) < 1e-7
        assert (p.element, p.side) == ("mesh", "drive")


def test_pd_curve_passes_through_the_one_parameter_pd(pd_curve):
    r = pd_curve
    assert r.status == "ok" and len(r.points) >= 3
    first, last = r.points[0], r.points[-1]
    assert first.params["omega"] == 0.61 and abs(first.params["f_av"] - 0.0784315101) < 1e-8
    assert last.params["omega"] == 0.64  # the end is a corrector solve at omega fixed


@pytest.mark.parametrize("which,mu", [("pd", -1.0), ("fold", 1.0)])
def test_critical_multiplier_along_the_curve(which, mu, pd_curve, fold_curve):
    """Along a PD curve a multiplier is -1 to 1e-9 (fold: +1), and the other is mu exp(-2 xi T)
    (Liouville: det M = exp(-2 xi T) for the paper's model, whose saltation matrices are I); the
    multipliers from a fresh shooting run at each point's parameters."""
    r = pd_curve if which == "pd" else fold_curve
    assert r.status == "ok" and len(r.points) >= 3
    for p in r.points:
        q = GearParams(**p.params)
        o = find_periodic_orbit(q, 1, guess=p.fixed_point, tol=1e-12)
        assert o.converged and np.linalg.norm(o.fixed_point - p.fixed_point) < 1e-9
        m = np.sort_complex(o.multipliers)
        crit = m[np.argmin(np.abs(m - mu))]
        other = m[np.argmax(np.abs(m - mu))]
        assert abs(crit - mu) < 1e-9, (p.params, m)
        assert abs(other - mu * math.exp(-2 * XI * 2 * math.pi / q.omega)) < 1e-8


def test_curve_points_restart_as_one_parameter_continuation(pd_curve, fold_curve):
    """Each curve point, continued in Q at its fixed P, is the same event to 1e-7 in Q."""
    for p in pd_curve.points[1:]:
        q = GearParams(**p.params)
        f = p.params["f_av"]
        o = find_periodic_orbit(q.with_(f_av=f + 2e-3), 1, guess=p.fixed_point)
        res = continue_orbit(q, "f_av", f + 2e-3, f - 2e-3, guess=o.fixed_point, step=1e-3)
        pds = [e.value for e in res.events if e.type == "period-doubling"]
        assert len(pds) == 1 and abs(pds[0] - f) < 1e-7, (p.params, pds)
    for p in fold_curve.points[1:]:
        q = GearParams(**p.params)
        f = p.params["f_av"]
        o = find_periodic_orbit(q.with_(f_av=f - 5e-3), 1, guess=p.fixed_point)
        res = continue_orbit(q, "f_av", f - 5e-3, f + 5e-3, guess=o.fixed_point, step=1e-3)
        folds = [e.value for e in res.events if e.type == "fold"]
        assert len(folds) == 1 and abs(folds[0] - f) < 1e-7, (p.params, folds)


def test_turned_back_and_no_event():
    """The k1 = 0 grazing curve in (f_av, omega) turns back at the resonance peak of A(w) (max
    f_e / (2 xi sqrt(1 - xi^2)) at w = 1 / sqrt(1 - 2 xi^2)); no PD between f_av = 0.2 and 0.19."""
    r = continue_curve(GearParams(k1=0.0), "grazing", "f_av", 0.15, 10.0, "omega", (0.61, 0.62),
                       guess=(1.3, 0.0), step=0.05)
    peak = FE / (2 * XI * math.sqrt(1 - XI**2))
    assert r.status == "turned-back" and "covers f_av in [0.15, " in r.message
    assert abs(max(r.values("f_av")) - peak) < 0.02 * peak
    n = continue_curve(GearParams(), "pd", "omega", 0.61, 0.62, "f_av", (0.2, 0.19))
    assert n.status == "no-event" and n.points == [] and "period-doubling" in n.message


@pytest.mark.parametrize("kw,what", [
    (dict(kind="hopf"), "kind"), (dict(kind="ns"), "two or more"), (dict(param2="omega"), "both"), (dict(stop=0.61), "interval"),
    (dict(search=(0.1, 0.1)), "two different"), (dict(side="drive"), "grazing only"),
    (dict(kind="grazing", element="mesh", side="left"), "drive or back"),
    (dict(kind="grazing", element="nope", side="drive"), "nope"),
])
def test_bad_input_names_the_value(kw, what):
    args = dict(kind="pd", param="omega", start=0.61, stop=0.62, param2="f_av", search=(0.1, 0.07))
    args.update(kw)
    with pytest.raises(InputError, match=what):
        continue_curve(GearParams(), **args)


def test_pd_curve_stops_at_its_grazing_pd_point():
    """The paper's PD curve in (f_e, f_av) reaches a grazing of the back flank (u = -1) near
    f_e = 0.5724, where the map has its square-root term and the curve a corner: the solver
    reports the grazing-pd point and stops there (status lost).  Checked by a fresh shooting run at
    the reported parameters and the orbit's extrema refined with the mpmath reference flow."""
    from gearsym.numeric.maps.grazing_orbits import orbit_extrema

    r = continue_curve(GearParams(), "pd", "f_e", 0.25, 0.6, "f_av", (0.1, 0.07))
    assert r.status == "lost" and "grazing-pd" in r.message
    (c,) = r.codim2
    assert c["type"] == "grazing-pd" and (c["element"], c["side"]) == ("mesh", "back")
    assert c["continued"] is False
    q = GearParams(**c["params"])
    o = find_periodic_orbit(q, 1, guess=c["fixed_point"], tol=1e-12)
    assert o.converged
    assert np.min(np.abs(o.multipliers + 1)) < 1e-5  # the square-root term limits the test function
    ext = orbit_extrema(q, o.fixed_point)
    low = min(e["u"] for e in ext)
    assert abs(low + 1) < 1e-8
    tmin = min(ext, key=lambda e: e["u"])["t"]
    assert abs(tmin - c["t_star"]) < 1e-6
    # the last point of the curve lies just before the grazing, the orbit not yet touching
    assert r.points[-1].params["f_e"] < c["params"]["f_e"]


def test_pd_curve_of_a_three_coordinate_model():
    """n = 3 (the rigid-bearing model of test_orbits_nd, 6 states): the curve's points have a
    multiplier at -1 to 1e-9 by a fresh shooting run, its end is at omega exactly, and its last
    point restarted as a one-parameter continuation in f_av finds the PD there to 1e-7."""
    import tomllib

    from test_orbits_nd import RIGID
    from gearsym.model.toml import model_from_table

    m = model_from_table(tomllib.loads(RIGID)["model"]).with_(k=200.0)
    r = continue_curve(m, "pd", "omega", 0.61, 0.612, "f_av", (0.085, 0.075), step=0.005)
    assert r.status == "ok" and r.points[-1].params["omega"] == 0.612 and len(r.points) >= 2
    for p in r.points:
        o = find_periodic_orbit(m.with_(**p.params), 1, guess=p.fixed_point, tol=1e-12)
        assert o.converged and np.min(np.abs(o.multipliers + 1)) < 1e-9
    p = r.points[-1]
    f = p.params["f_av"]
    q = m.with_(**p.params)
    o = find_periodic_orbit(q.with_(f_av=f + 2e-3), 1, guess=p.fixed_point)
    res = continue_orbit(q, "f_av", f + 2e-3, f - 2e-3, guess=o.fixed_point, step=1e-3)
    pds = [e.value for e in res.events if e.type == "period-doubling"]
    assert len(pds) == 1 and abs(pds[0] - f) < 1e-7


def test_ns_curve_of_two_coupled_linear_oscillators_is_the_eigenvalue_prediction():
    """The two forced oscillators of test_orbits_nd never reach the stop, so M = exp(A T): a pair
    is on the unit circle where max Re eig(A(c)) = 0 (brentq on numpy's eigenvalues), for every
    omega -- the NS curve in (omega, c) is the line c = c*, its angle |Im lambda| T (mod 2 pi)."""
    import tomllib

    from scipy.optimize import brentq
    from test_orbits_nd import NS_MODEL, _linear_A
    from gearsym.model.toml import model_from_table

    m = model_from_table(tomllib.loads(NS_MODEL)["model"])
    c_star = brentq(lambda c: np.linalg.eigvals(_linear_A(c)).real.max(), -0.05, 0.05, xtol=1e-15)
    lam = np.linalg.eigvals(_linear_A(c_star))
    crit = lam[np.argmax(lam.real)]
    r = continue_curve(m, "ns", "omega", 0.61, 0.7, "c", (0.05, -0.02), step=0.02)
    assert r.status == "ok" and len(r.points) >= 4 and r.points[-1].params["omega"] == 0.7
    for p in r.points:
        assert abs(p.params["c"] - c_star) < 1e-9
        ang = abs(crit.imag) * 2 * math.pi / p.params["omega"] % (2 * math.pi)
        assert abs(p.theta - min(ang, 2 * math.pi - ang)) < 1e-8
        assert p.to_dict()["theta"] == p.theta


def test_ns_needs_two_coordinates():
    with pytest.raises(InputError, match="two or more coordinates"):
        continue_curve(GearParams(), "ns", "omega", 0.61, 0.62, "f_av", (0.1, 0.07))


def test_flip_coefficient_against_the_period_two_orbit():
    """The generalized-flip test function c (the flip normal-form coefficient, from finite
    differences of P) against the period-2 orbit it predicts: the map on its centre manifold is
    eta -> mu eta + c eta^3, so just past the PD the period-2 points are at eta^2 = -(1 + mu) / c,
    eta the half-difference of the two points projected on the left eigenvector p (p.q = 1).
    The period-2 orbit by shooting, mu by a fresh period-1 shooting run: no derivative of P is
    differenced.  The relative error is O(1 + mu) (1e-5 here)."""
    r = continue_curve(GearParams(), "pd", "omega", 0.61, 0.6102, "f_av", (0.1, 0.07))
    p0 = r.points[0]
    c = p0.tests["flip-coefficient"]
    assert c > 0  # supercritical: the period-2 orbit is born stable where the period-1 turns unstable
    f = p0.params["f_av"]
    q = GearParams(**p0.params).with_(f_av=f - 1e-5)
    o1 = find_periodic_orbit(q, 1, guess=p0.fixed_point, tol=1e-13)
    mu = o1.multipliers[np.argmin(np.abs(o1.multipliers + 1))].real
    e2 = -(1 + mu) / c
    assert 0 < e2 < 1e-3
    w, V = np.linalg.eig(o1.monodromy)
    qv = V[:, np.argmin(np.abs(w + 1))].real
    w, V = np.linalg.eig(o1.monodromy.T)
    pv = V[:, np.argmin(np.abs(w + 1))].real
    pv = pv / (pv @ qv)
    o2 = find_periodic_orbit(q, 2, guess=o1.fixed_point + math.sqrt(e2) * qv, tol=1e-13)
    assert o2.converged
    from gearsym.numeric.engine.flow import run_batch

    xb = run_batch(q, o2.fixed_point, n_record=1).final[0, :2]
    eta = pv @ (o2.fixed_point - xb) / 2
    assert abs(eta**2 / e2 - 1) < 3e-3, (eta**2, e2)
    assert r.codim2 == []  # c stays positive: no generalized flip on this piece


def test_strong_resonances_on_the_ns_curve_of_two_coupled_oscillators():
    """Along the coupled oscillators' NS curve (c = c*) the pair's angle is theta(omega) =
    |Im lambda| 2 pi / omega (mod 2 pi): the strong resonances 1:2, 1:3, 1:4 (theta = pi, 2 pi/3,
    pi/2) are at omega = |Im lambda| / (m + 1/2), |Im lambda| / (m + 1/3), |Im lambda| / (m + 1/4)
    -- the eigenvalue prediction -- and the multipliers there are exp(lambda T)."""
    import tomllib

    from scipy.optimize import brentq
    from test_orbits_nd import NS_MODEL, _linear_A
    from gearsym.model.toml import model_from_table

    m = model_from_table(tomllib.loads(NS_MODEL)["model"])
    c_star = brentq(lambda c: np.linalg.eigvals(_linear_A(c)).real.max(), -0.05, 0.05, xtol=1e-15)
    lam = np.linalg.eigvals(_linear_A(c_star))
    om = abs(lam[np.argmax(lam.real)].imag)
    want = {"1:2": om / 1.5, "1:3": om / (1 + 1 / 3), "1:4": om / 1.25}
    assert all(0.64 < v < 0.8 for v in want.values()), want
    r = continue_curve(m, "ns", "omega", 0.64, 0.8, "c", (0.05, -0.02), step=0.04)
    assert r.status == "ok"
    got = {c["type"]: c for c in r.codim2}
    assert sorted(got) == sorted(want), r.codim2
    for typ, w in want.items():
        c = got[typ]
        assert abs(c["params"]["omega"] - w) < 1e-8, (typ, c["params"], w)
        assert abs(c["params"]["c"] - c_star) < 1e-9
        T = 2 * math.pi / c["params"]["omega"]
        mu = np.array([complex(*z) for z in c["multipliers"]])
        pred = np.exp(lam * T)
        assert max(np.min(np.abs(mu - z)) for z in pred) < 1e-8
    assert abs(got["1:2"]["theta"] - math.pi) < 1e-7


def _line_coefficients(q, x, M, mu, half=2e-3):
    """p.(P(x + s q) - x) on a line through the fixed point x along the eigenvector q of
    multiplier mu (p the left one, p.q = 1), fitted by a quintic in s over [-half, half]: its
    coefficients, lowest first.  np.polyfit of 41 engine runs, no differencing."""
    from gearsym.numeric.engine.flow import run_batch

    w, V = np.linalg.eig(M)
    qv = V[:, np.argmin(np.abs(w - mu))].real
    w, V = np.linalg.eig(M.T)
    pv = V[:, np.argmin(np.abs(w - mu))].real
    pv = pv / (pv @ qv)
    s = np.linspace(-half, half, 41)
    F = run_batch([q] * len(s), np.array([x + si * qv for si in s]), n_record=1).final[:, :2]
    return np.polyfit(s, (F - x) @ pv, 5)[::-1]


def test_cusp_on_the_fold_curve_against_a_line_fit_of_the_map():
    """The paper's fold curve in (f_e, f_av) from f_e = 0.25 (the jump of the single-sided orbit at
    f_av ~ 0.316) meets a cusp, where two folds meet and the hysteresis closes.  Truth: on the
    line x + s q through the fixed point the map's q-component is s + a s^2 + ..., a the fold
    normal-form coefficient; fitted by polyfit it matches the size of the solver's coefficient at the start to
    1e-3 and vanishes at the reported cusp (|a| below 1e-4 of the start's); the cusp is the tip of
    the curve in f_av (no curve point above it) and its multiplier is +1."""
    r = continue_curve(GearParams(), "fold", "f_e", 0.25, 0.18, "f_av", (0.25, 0.4), step=0.02)
    assert r.status == "ok"
    (c,) = [c for c in r.codim2 if c["type"] == "cusp"]
    p0 = r.points[0]
    a0 = _line_coefficients(GearParams(**p0.params), p0.fixed_point,
                            find_periodic_orbit(GearParams(**p0.params), 1, guess=p0.fixed_point,
                                                tol=1e-13).monodromy, 1.0)[2]
    # a's sign is the orientation of q (q -> -q takes p -> -p and a -> -a): the solver's q is an
    # SVD's, the fit's numpy.linalg.eig's, so only |a| is compared (a rounding-level change of M
    # once flipped eig's vector)
    assert abs(abs(a0) / abs(p0.tests["fold-coefficient"]) - 1) < 1e-3, (a0, p0.tests)
    q = GearParams(**c["params"])
    o = find_periodic_orbit(q, 1, guess=c["fixed_point"], tol=1e-13)
    assert o.converged and np.min(np.abs(o.multipliers - 1)) < 1e-9
    a = _line_coefficients(q, o.fixed_point, o.monodromy, 1.0)[2]
    assert abs(a) < 1e-4 * abs(a0), (a, a0)
    assert max(r.values("f_av")) <= c["params"]["f_av"] + 1e-9


def test_grazing_pd_found_on_the_grazing_curve():
    """The back-flank grazing curve of the paper's model in (f_e, f_av) crosses the PD curve where
    det(M + I) changes sign along it: the grazing-pd point, located by brentq in arclength.  Truth
    by a fresh shooting run at its parameters: the orbit's lowest point (refined with the mpmath
    reference flow) on u = -1 to 1e-8, and a multiplier -1 to 1e-5 (at a grazing orbit the
    map's square-root term makes the multiplier ill-conditioned: an orbit 1e-12 into the contact
    moves it by ~1e-6, as in test_pd_curve_stops_at_its_grazing_pd_point).  Found again on the
    other curve: the PD curve in (f_e, f_av), lost at its corner, reports the same point to 1e-6
    in both parameters."""
    from gearsym.numeric.maps.grazing_orbits import orbit_extrema

    r = continue_curve(GearParams(), "grazing", "f_e", 0.57, 0.575, "f_av", (0.175, 0.185),
                       element="mesh", side="back", step=0.002, guess=(-0.978, 0.129))
    assert r.status == "ok"
    (c,) = [c for c in r.codim2 if c["type"] == "grazing-pd"]
    q = GearParams(**c["params"])
    pd = [p for p in r.points if p.tests["det(M+I)"] > 0][-1]
    o = find_periodic_orbit(q, 1, guess=pd.fixed_point, tol=1e-12)
    assert o.converged and np.min(np.abs(o.multipliers + 1)) < 1e-5, o.multipliers
    low = min(orbit_extrema(q, o.fixed_point), key=lambda e: e["u"])
    assert abs(low["u"] + 1) < 1e-8
    for step in (0.01, 0.02):  # the PD curve's last point before the corner depends on the step
        pd = continue_curve(GearParams(), "pd", "f_e", 0.25, 0.6, "f_av", (0.1, 0.07), step=step)
        (c2,) = pd.codim2
        assert c2["type"] == "grazing-pd" and (c2["element"], c2["side"]) == ("mesh", "back")
        for k in ("f_e", "f_av"):
            assert abs(c2["params"][k] - c["params"][k]) < 1e-6, (step, c2["params"], c["params"])


def test_regimes_curves_lie_on_the_map_period_boundaries():
    """regime_chart(curves=("pd", ...)): the PD located on the first locus row (omega = 0.6) starts
    a curve continued in omega across the plane; on every grid row the map's attractor (simulated,
    its period detected: no curve code) has period 1 in every cell more than one f_av spacing
    above the curve, and period 2 in the cells one to three spacings below it."""
    from gearsym.numeric.sweeps.regimes import regime_chart

    fav = np.linspace(0.07, 0.09, 10)
    om = np.linspace(0.6, 0.64, 5)
    ch = regime_chart(GearParams(), "f_av", fav, "omega", om, periods=100, transient=300, loci=1,
                      curves=("pd", "fold", "grazing"))
    (c,) = ch.two_param
    assert (c.kind, c.param, c.param2, c.status) == ("pd", "omega", "f_av", "ok")
    assert c.points[0].params["omega"] == 0.6 and c.points[-1].params["omega"] == 0.64
    h = fav[1] - fav[0]
    w, f = c.values("omega"), c.values("f_av")
    for j, o in enumerate(om):
        fc = np.interp(o, w, f)
        col = ch.period[:, j]
        assert np.all(col[fav > fc + h] == 1), (o, fc, col)
        below = (fav < fc - h) & (fav > fc - 3 * h)
        assert below.any() and np.all(col[below] == 2), (o, fc, col)
    assert ch.to_dict()["curves"][0]["kind"] == "pd"


def _flip_from_period_two(q, f_pd, x_pd, df=2e-6):
    """(side, c) from the period-2 orbit near the PD at f_av = f_pd (found by a one-parameter
    run): at f_av = f_pd + side * df the period-2 points are at eta^2 = -(1 + mu) / c, so
    c = -(1 + mu) / eta^2 on the side where a small period-2 orbit exists (shooting only)."""
    from gearsym.numeric.engine.flow import run_batch

    for side in (1, -1):
        qq = q.with_(f_av=f_pd + side * df)
        o1 = find_periodic_orbit(qq, 1, guess=x_pd, tol=1e-13)
        mu = o1.multipliers[np.argmin(np.abs(o1.multipliers + 1))].real
        w, V = np.linalg.eig(o1.monodromy)
        qv = V[:, np.argmin(np.abs(w + 1))].real
        w, V = np.linalg.eig(o1.monodromy.T)
        pv = V[:, np.argmin(np.abs(w + 1))].real
        pv = pv / (pv @ qv)
        for s in (3e-3, 1e-2, 3e-2, 0.1):
            o2 = find_periodic_orbit(qq, 2, guess=o1.fixed_point + s * qv, tol=1e-13)
            if o2.converged:
                eta = pv @ (o2.fixed_point - run_batch(qq, o2.fixed_point, n_record=1).final[0, :2]) / 2
                if abs(eta) > 1e-7:
                    return side, -(1 + mu) / eta**2
    return None, None


def test_generalized_flip_on_the_pd_curve_in_k1():
    """The paper's PD curve in (k1, f_av) -- the stiffness variation against the load -- has a
    generalized flip near k1 = 0.421: below it the doubling is supercritical (the small period-2
    orbit exists where the period-1 orbit is unstable, mu < -1), above it subcritical (it exists
    where the period-1 orbit is still stable).  Truth: at k1* -+ 0.01 the PD by a one-parameter
    run, then c = -(1 + mu) / eta^2 from the period-2 orbit found by shooting (no derivative of
    the map): its sign flips across k1*, and its linear zero is k1* to 1e-4 (the error O(eta^2)
    of the amplitude relation, ~1e-3 of c, over the slope dc/dk1 ~ -21)."""
    r = continue_curve(GearParams(k1=0.38), "pd", "k1", 0.38, 0.46, "f_av", (0.07, 0.04), step=0.02)
    assert r.status == "ok"
    (g,) = [c for c in r.codim2 if c["type"] == "generalized-flip"]
    k1s = g["params"]["k1"]
    assert abs(min(abs(complex(*z) + 1) for z in g["multipliers"])) < 1e-9
    cs = []
    for k1 in (k1s - 0.01, k1s + 0.01):
        q = GearParams(k1=k1, f_av=g["params"]["f_av"] + 0.004)
        o = find_periodic_orbit(q, 1, guess=g["fixed_point"], tol=1e-12)
        res = continue_orbit(q, "f_av", q.f_av, q.f_av - 0.008, guess=o.fixed_point, step=1e-3)
        (e,) = [e for e in res.events if e.type == "period-doubling"]
        side, c = _flip_from_period_two(q, e.value, e.fixed_point)
        assert side is not None
        cs.append((side, c))
    (s_lo, c_lo), (s_hi, c_hi) = cs
    assert c_lo > 0 > c_hi  # super- then subcritical
    # the f_av side of the period-2 orbit: mu < -1 there (f_av below the PD) for c > 0, above for c < 0
    assert (s_lo, s_hi) == (-1, 1)
    zero = k1s - 0.01 + 0.02 * c_lo / (c_lo - c_hi)
    assert abs(zero - k1s) < 1e-4, (zero, k1s, cs)


def _scipy_extreme_near(q, which, x, theta, T):
    """The extreme of the element's deflection minus its boundary, ``delta - b``, near one period
    after the state x on the section omega t = theta: SciPy's ``solve_ivp`` (the baseline, no part
    of the engine) from x over [t0, t0 + T + 0.2], max_step 2e-3, a degree-8 fit of the samples
    within 0.1 of t0 + T and Newton on its derivative; returned with P(x) - x by the baseline."""
    from gearsym.numeric.maps.curves_grazing import boundary_geometry
    from gearsym.numeric.reference.baseline import baseline_poincare, baseline_trajectory

    lv, b = boundary_geometry(q, which)
    t0 = theta / q.omega
    tr = baseline_trajectory(q, x, t0, t0 + T + 0.2, max_step=2e-3)
    t = tr["t"] - (t0 + T)
    w = np.abs(t) <= 0.1
    poly = np.polynomial.Polynomial.fit(t[w], tr["x"][w, :len(lv)] @ lv - b, 8)
    d1, d2, s = poly.deriv(), poly.deriv(2), 0.0
    for _ in range(30):
        s -= d1(s) / d2(s)
    back = baseline_poincare(q, x, 0, 2, theta)[-1]
    return float(poly(s)), float(np.max(np.abs(back - np.asarray(x))))


@pytest.fixture(scope="module")
def bearing_fold_runs():
    """The bearing example and its fold curve in (omega, f_av) from 0.61 to 0.64 at steps 0.02 and 0.005."""
    from gearsym.physical.files import EXAMPLES, load_model

    bearing = load_model(EXAMPLES / "bearing_clearance.toml")
    return bearing, [continue_curve(bearing, "fold", "omega", 0.61, 0.64, "f_av", (0.1, 0.12), step=h)
                     for h in (0.02, 0.005)]


def test_bearing_grazing_fold_points_do_not_move_with_the_step(bearing_fold_runs):
    """The bearing example's fold curve in (omega, f_av) crosses two grazing curves between
    omega = 0.62 and 0.64: the mesh leaves contact (drive side) and the gear bearing's deflection
    gains a local extremum touching its drive side.  Each grazing-fold point is solved for on its
    grazing curve (the fold corrector fails between the curve points there, and at step 0.02 both
    grazings lie in one step), so steps 0.02 and 0.005 give the same points to 1e-8 -- before,
    each was reported at a curve point (omega 0.62168 / 0.62390, a bracket end).  Truth at each
    point: SciPy's solve_ivp from the reported state returns to it after one period to 1e-8 and
    the grazed deflection's extreme there equals the boundary to 1e-8; the engine's monodromy of
    that state has a multiplier at +1 to 1e-7 (the fold; measured 3e-8: at a grazing orbit the
    map's square-root term makes the monodromy ill-conditioned -- moving the grazing state by
    1e-9 moves det(M - I) by ~2e-4 -- as in test_grazing_pd_found_on_the_grazing_curve)."""
    bearing, runs = bearing_fold_runs
    pts = []
    for r in runs:
        assert r.status == "ok"
        g = [c for c in r.codim2 if c["type"] == "grazing-fold"]
        assert [(c["element"], c["side"]) for c in g] == [("mesh", "drive"), ("bearing_g", "drive")]
        pts.append(g)
    for a, b in zip(*pts):
        for k in ("omega", "f_av"):
            assert abs(a["params"][k] - b["params"][k]) < 1e-8, (a["params"], b["params"])
    for c in pts[1]:
        q = bearing.with_(**c["params"])
        T = 2 * math.pi / q.omega
        assert c["params"]["omega"] not in [p.params["omega"] for p in runs[1].points]
        ext, back = _scipy_extreme_near(q, f"{c['element']}:{c['side']}", c["state"], c["theta"], T)
        assert back < 1e-8 and abs(ext) < 1e-8, (c["element"], ext, back)
        mu = np.array([complex(*z) for z in c["multipliers"]])
        assert np.min(np.abs(mu - 1)) < 1e-7, mu


def test_direct_grazing_solve_on_the_bearing_fold_curve(bearing_fold_runs):
    """The direct grazing solve (used where a curve's corrector cannot pass a grazing), from the
    fold curve point two points before the mesh's grazing-fold (omega ~0.617, 0.011 before it):
    the square system's Newton stalls there (step ratio ~0.985, the map's square-root term), so
    the zero of det(M - I) is searched for along the mesh's grazing curve from the orbit's
    extremum -- the boundary chosen by the solve itself, the one whose local extremum comes
    nearest.  It is the grazing-fold point the crossing-structure bracket found, to 1e-8 (a
    different start of the same search: measured 1.6e-9 in omega, 2e-10 in f_av, the
    ill-conditioned monodromy at the grazing orbit), SciPy's solve_ivp from its state returns
    after a period to 1e-8 with the mesh's deflection extreme on its boundary to 1e-8 (measured
    7e-12, 5e-15) and its monodromy has a multiplier at +1 to 1e-7 (measured 2.8e-8, as in
    test_bearing_grazing_fold_points_do_not_move_with_the_step)."""
    from gearsym.numeric.maps.curves import _CurveSystem
    from gearsym.numeric.maps.curves_grazing import grazing_point

    bearing, runs = bearing_fold_runs
    r = runs[1]
    (c,) = [c for c in r.codim2 if c["type"] == "grazing-fold" and c["element"] == "mesh"]
    p = [p for p in r.points if p.params["omega"] < c["params"]["omega"]][-2]
    y = np.concatenate([p.fixed_point, [p.params["omega"], p.params["f_av"]]])
    g = grazing_point(_CurveSystem(bearing, "fold", "omega", "f_av", 1), y)
    assert g is not None and (g["type"], g["element"], g["side"], g["continued"]) == (
        "grazing-fold", "mesh", "drive", False)
    for k in ("omega", "f_av"):
        assert abs(g["params"][k] - c["params"][k]) < 1e-8, (g["params"], c["params"])
    q = bearing.with_(**g["params"])
    ext, back = _scipy_extreme_near(q, "mesh:drive", g["state"], g["theta"], 2 * math.pi / q.omega)
    assert back < 1e-8 and abs(ext) < 1e-8, (ext, back)
    mu = np.array([complex(*z) for z in g["multipliers"]])
    assert np.min(np.abs(mu - 1)) < 1e-7, mu


def test_bearing_fold_curve_ends_at_its_stop_next_to_a_grazing():
    """The bearing example's fold curve from omega 0.61 to 0.625 at step 0.002: the step after the
    last point before 0.625 lands past the mesh's grazing (omega ~0.6279, the curve's corner),
    so the interpolation between the two is off the curve and the corrector at omega = 0.625
    failed from it (status lost, 0.0008 short of the stop); from the point before, it converges.
    Truth: the last point restarted as a one-parameter continuation in f_av at omega = 0.625
    finds the fold there to 1e-7."""
    from gearsym.physical.files import EXAMPLES, load_model

    bearing = load_model(EXAMPLES / "bearing_clearance.toml")
    r = continue_curve(bearing, "fold", "omega", 0.61, 0.625, "f_av", (0.1, 0.12), step=0.002)
    assert r.status == "ok", r.message
    p = r.points[-1]
    assert p.params["omega"] == 0.625
    f = p.params["f_av"]
    q = bearing.with_(**p.params)
    o = find_periodic_orbit(q.with_(f_av=f - 2e-3), 1, guess=p.fixed_point)
    res = continue_orbit(q, "f_av", f - 2e-3, f + 2e-3, guess=o.fixed_point, step=5e-4)
    folds = [e.value for e in res.events if e.type == "fold"]
    assert len(folds) == 1 and abs(folds[0] - f) < 1e-7, (f, folds)
