"""Grazing curves of a model of several coordinates, double-grazing and resonant-grazing (issue 22
items 1 and 2, the nonsmooth codimension-two points).

The truth: the linear steady state of the bearing model with k1 = 0 (:mod:`linear_steady`, from
the model's SymPy structure and numpy.linalg.solve, no engine); the element's mean is affine in
f_av, so the grazing value of f_av solves a linear equation.
"""

from __future__ import annotations

import numpy as np
import pytest
from linear_steady import bearing_model, grazing_fav, grazing_time, linear_guess, margin_cf

import gearsym as gs
from gearsym.numeric.maps import curves_grazing as cg
from gearsym.numeric.maps.curves import continue_curve
from gearsym.params import GearParams

pytestmark = pytest.mark.xdist_group("numeric/test_curves_grazing")

ELEMENTS = ("mesh", "bearing_p", "bearing_g")


def _bearing_curve(kappa_g, param, start, stop, step):
    """The pinion bearing's back-side grazing curve in (param, f_av), started from the linear
    orbit at f_av = 0.03 continued toward 0.02."""
    m = bearing_model(kappa_g=kappa_g)
    return m, continue_curve(m, "grazing", param, start, stop, "f_av", (0.03, 0.02), step=step,
                             element="bearing_p", side="back", guess=linear_guess(m))


@pytest.fixture(scope="module")
def omega_curve():
    return _bearing_curve(3.0, "omega", 0.61, 0.64, 0.01)


def test_nd_grazing_curve_is_the_linear_closed_form(omega_curve):
    """The pinion bearing's back-side grazing curve in (omega, f_av): f_av, t* and the margins of
    the five other boundaries at every point against the linear steady state."""
    m, r = omega_curve
    assert r.status == "ok" and len(r.points) >= 3, r.message
    assert r.points[0].params["omega"] == 0.61 and r.points[-1].params["omega"] == 0.64
    worst = 0.0
    for p in r.points:
        q = m.with_(**p.params)
        assert (p.element, p.side) == ("bearing_p", "back")
        worst = max(worst, abs(p.params["f_av"] - grazing_fav(q, 1, "back")))
        assert abs(p.t_star - grazing_time(q, 1, "back")) < 1e-7
        assert abs(p.tests["distance"]) < 1e-10 and abs(p.tests["velocity"]) < 1e-10
        for e, name in enumerate(ELEMENTS):
            for side in ("drive", "back"):
                key = f"margin({name}:{side})"
                if (name, side) == ("bearing_p", "back"):
                    assert key not in p.tests
                elif key in p.tests:
                    assert abs(p.tests[key] - margin_cf(q, e, side)) < 1e-8, key
        assert {"margin(mesh:drive)", "margin(bearing_g:drive)"} <= set(p.tests)
    assert worst < 1e-8, worst
    assert r.codim2 == []  # the other margins keep their signs: no double grazing here


@pytest.fixture(scope="module")
def kappa_curve():
    return _bearing_curve(2.4, "kappa_g", 2.4, 1.9, 0.1)


def test_double_grazing_where_the_two_bearings_are_alike(kappa_curve):
    """The bearing equations are u''/mu + 2 zeta u'/mu + (kappa/mu) g(u) = -+F_m: with the same
    kappa and zeta both bearings' deflections are -mu_p s(t) and mu_g s(t) of one response s, and
    their margins are in the ratio of the masses -- both zero at once.  So along the pinion
    bearing's grazing curve in (kappa_g, f_av) the gear bearing's drive side is grazed as well
    exactly at kappa_g = kappa_p = 2; f_av there and the two grazing times from the closed form."""
    m, r = kappa_curve
    before = [p for p in r.points if p.params["kappa_g"] > 2.0]
    assert len(before) >= 2
    for p in before:  # the linear closed form holds up to the double grazing
        assert abs(p.params["f_av"] - grazing_fav(m.with_(**p.params), 1, "back")) < 1e-8
    (c,) = [c for c in r.codim2 if c["type"] == "double-grazing"]
    assert abs(c["params"]["kappa_g"] - m.kappa_p) < 1e-8, c["params"]
    q = m.with_(**c["params"])
    assert abs(c["params"]["f_av"] - grazing_fav(q, 1, "back")) < 1e-8
    assert abs(c["params"]["f_av"] - grazing_fav(q, 2, "drive")) < 1e-8
    got = {(b["element"], b["side"]): b["t_star"] for b in c["boundaries"]}
    assert set(got) == {("bearing_p", "back"), ("bearing_g", "drive")}
    assert abs(got[("bearing_p", "back")] - grazing_time(q, 1, "back")) < 1e-7
    assert abs(got[("bearing_g", "drive")] - grazing_time(q, 2, "drive")) < 1e-7
    assert abs(c["test_value"]) < 1e-8 and c["test"] == "margin(bearing_g:drive)"


def test_mirrored_bearings_graze_together_without_a_double_grazing_point():
    """With the example's equal bearings (mu, zeta, kappa, beta alike) the gear bearing mirrors
    the pinion's, u_g = -u_p (the symmetry of the equations, checked on every point's state to
    1e-12), so the pinion bearing's back-side grazing curve in (omega, f_e) grazes the gear
    bearing's drive side at every point: that margin is rounding (|margin| < 1e-12 where the point
    carries it) and its sign changes are not double-grazing points (with no MARGIN_FLOOR this
    curve reported one, at omega = 0.5097)."""
    m = gs.load_model(gs.EXAMPLES / "bearing_clearance.toml").with_(zeta_p=0.15, zeta_g=0.15)
    r = continue_curve(m.with_(omega=0.5, f_e=0.22), "grazing", "omega", 0.5, 0.52, "f_e", (0.22, 0.24),
                       element="bearing_p", side="back", step=0.01)
    assert r.status == "ok" and len(r.points) >= 3, r.message
    mirrored = []
    for p in r.points:
        x = p.fixed_point
        assert abs(x[1] + x[2]) < 1e-12 and abs(x[4] + x[5]) < 1e-12, x
        mirrored += [v for k, v in p.tests.items() if k == "margin(bearing_g:drive)"]
    assert mirrored and max(map(abs, mirrored)) < cg.MARGIN_FLOOR, mirrored
    assert r.codim2 == []


def test_grazing_curve_element_is_checked():
    with pytest.raises(gs.InputError, match="bearing_p:back"):
        continue_curve(bearing_model(kappa_g=3.0), "grazing", "omega", 0.61, 0.62, "f_av", (0.03, 0.02),
                       element="shaft", side="back")


class _LineCurve:
    """A stand-in curve system: points y = (x1, x2, P, Q) on a straight line in P (its corrector
    returns the prediction), the paper model's parameters (for the boundary names)."""

    P, Q, iP, iQ, d, k, graze = "omega", "f_av", 2, 3, 2, 1, False

    def params_at(self, y):
        return GearParams(omega=0.61, f_av=0.1)

    def theta(self, y):
        return 0.0

    def correct(self, y_pred, anchor=None, direction=None, ds=0.0):
        return np.array(y_pred, float), None, np.eye(2)


@pytest.mark.parametrize("offset,found", [(0.0, True), (1e-3, False)])
def test_resonant_grazing_detector_on_a_synthetic_margin(monkeypatch, offset, found):
    """No model of the test suite has a fold curve tangent to a grazing curve, so the detector is
    checked on a curve whose margin is (P - 0.3)^2 + offset: touching zero at P = 0.3 (reported
    there, to 1e-8) or missing it by 1e-3 (not reported)."""
    monkeypatch.setattr(cg, "_margin_at", lambda sysm, y, key, beyond: ((y[2] - 0.3) ** 2 + offset, 1.0, beyond))
    t = np.array([0.0, 0.0, 1.0, 0.0])
    pts = [np.array([0.0, 0.0, s, 0.1]) for s in (0.1, 0.25, 0.45)]
    hist = [[pts[0], t, 0.15, {"margin(mesh:back)": 0.04 + offset}],
            [pts[1], t, 0.2, {"margin(mesh:back)": 0.0025 + offset}],
            [pts[2], None, None, {"margin(mesh:back)": 0.0225 + offset}]]
    out: list = []
    cg.resonant_grazing(_LineCurve(), hist, out)
    if not found:
        assert out == []
        return
    (ev,) = out
    assert ev["type"] == "resonant-grazing" and abs(ev["params"]["omega"] - 0.3) < 1e-8
    assert ev["boundaries"][0]["element"] == "mesh" and ev["boundaries"][0]["side"] == "back"


def test_touching_zero_needs_a_turning_margin():
    """A margin that crosses zero (a grazing, not a tangency) or keeps its slope is not reported;
    (s - 0.7)^2 is, at 0.7."""
    assert cg.touching_zero(lambda s: s - 0.3, 0.0, 1.0) is None
    assert cg.touching_zero(lambda s: (s + 1.0) ** 2, 0.0, 1.0) is None
    s, v = cg.touching_zero(lambda s: (s - 0.7) ** 2, 0.0, 1.0)
    assert abs(s - 0.7) < 1e-8 and v < 1e-8
