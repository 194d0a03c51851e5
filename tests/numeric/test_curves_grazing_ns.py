"""grazing-ns points of the bearing example's Neimark-Sacker curve (issue 22): the zero of
det(M^[2] - I) along the grazed boundary's grazing curve, and the direct grazing solve of a
curve's last point for a model of several coordinates.

Truths: SciPy's ``solve_ivp`` (the baseline, no engine code) from the reported grazing state --
one period returns to it and the grazed deflection's extreme there equals the boundary
(``test_curves._scipy_extreme_near``); the pair's modulus from the reported multipliers; the
same point from two arclength steps and from two routes (the crossing-structure bracket between
two curve points, and the direct solve from one curve point).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_curves import _scipy_extreme_near

from gearsym.numeric.bench.bearing import NS_FAV, NS_GUESS
from gearsym.numeric.maps.curves import _CurveSystem, continue_curve
from gearsym.numeric.maps.curves_grazing import grazing_point
from gearsym.physical.files import EXAMPLES, load_model

pytestmark = pytest.mark.xdist_group("numeric/test_curves_grazing_ns")

#: omega from 0.595 down to 0.574 passes the grazings of the gear bearing's drive side near
#: 0.5876 and of the mesh's drive side near 0.5780 (before, both were reported unrefined at a
#: bracket end, 0.5904 and 0.5772); two arclength steps.
START, STOP, STEPS = 0.595, 0.574, (0.0025, 0.01)
GRAZED = [("bearing_g", "drive"), ("mesh", "drive")]


@pytest.fixture(scope="module")
def bearing():
    return load_model(EXAMPLES / "bearing_clearance.toml")


@pytest.fixture(scope="module")
def ns_runs(bearing):
    return [continue_curve(bearing, "ns", "omega", START, STOP, "f_av", NS_FAV, step=h, guess=NS_GUESS)
            for h in STEPS]


def _pair(c):
    """The reported multipliers' complex pair nearest the unit circle (upper one)."""
    mu = np.array([complex(*z) for z in c["multipliers"]])
    up = mu[mu.imag > 1e-12]
    return up[np.argmin(np.abs(np.abs(up) - 1))]


def _grazings(r):
    return [c for c in r.codim2 if c["type"] == "grazing-ns"]


def test_grazing_ns_is_refined_on_the_grazing_curve(bearing, ns_runs):
    """Each run's two grazing-ns points (the gear bearing's drive side at omega 0.5876067023,
    f_av 0.0978692205; the mesh's drive side at 0.5779590587, 0.0987963384) are refined: SciPy
    from the grazing state returns after one period to 1e-8 and the grazed deflection's extreme
    there is its boundary to 1e-8 (measured <= 7e-11 and <= 5e-15); the complex pair has
    |mu| = 1 to 1e-8 (measured 3e-12 to 4e-10 at the two steps, whose points differ by 3e-11: at a grazing orbit the monodromy is ill-conditioned, the map's
    square-root term -- moving the grazing state by 1e-9 moves a test determinant by ~2e-4, see
    test_bearing_grazing_fold_points_do_not_move_with_the_step -- and the up-going curve's
    grazing-ns at omega 0.7162 has 1.8e-9; a smooth NS point's 1e-14 is not reached), its angle
    (reported as ns_angle, 1.8396 and 1.7454) is that of the pair and the pair is complex (not a
    neutral saddle); each point lies between the curve's points, not at one."""
    for r in ns_runs:
        assert r.status == "ok", r.message
        gs = _grazings(r)
        assert [(c["element"], c["side"]) for c in gs] == GRAZED
        w = [p.params["omega"] for p in r.points]
        for c in gs:
            assert c["continued"] is True and "refined" not in c and "state" in c
            q = bearing.with_(**c["params"])
            ext, back = _scipy_extreme_near(q, f"{c['element']}:{c['side']}", c["state"], c["theta"],
                                            2 * math.pi / q.omega)
            assert back < 1e-8 and abs(ext) < 1e-8, (c["element"], ext, back)
            z = _pair(c)
            assert abs(abs(z) - 1) < 1e-8, c["multipliers"]
            assert z.imag > 0.1 and abs(c["ns_angle"] - np.angle(z)) < 1e-12
            assert min(w) < c["params"]["omega"] < max(w) and c["params"]["omega"] not in w


def test_grazing_ns_does_not_move_with_the_step(ns_runs):
    """Steps 0.0025 and 0.01 bracket the grazings between different curve points; each
    grazing-ns point is the same to 1e-8 in both parameters (measured <= 2.6e-11)."""
    for a, b in zip(*(_grazings(r) for r in ns_runs)):
        for k in ("omega", "f_av"):
            assert abs(a["params"][k] - b["params"][k]) < 1e-8, (a["params"], b["params"])


def test_direct_grazing_solve_of_an_ns_curve_point(bearing, ns_runs):
    """The direct solve (used where the corrector cannot pass a grazing), from the curve point
    just before the grazing, finds the boundary the orbit comes nearest itself (any element) and
    gives the same grazing-ns point as the crossing-structure bracket, to 1e-8 (measured 2e-11):
    here the square system's Newton converges (step ratio ~0.25), a route that shares only the
    final search along the grazing curve with the bracket's."""
    r = ns_runs[0]
    c = _grazings(r)[0]
    before = [p for p in r.points if p.params["omega"] > c["params"]["omega"]][-1]
    sysm = _CurveSystem(bearing, "ns", "omega", "f_av", 1)
    y = np.concatenate([before.fixed_point, [before.params["omega"], before.params["f_av"]]])
    g = grazing_point(sysm, y)
    assert g is not None and g["type"] == "grazing-ns" and g["continued"] is False
    assert (g["element"], g["side"]) == ("bearing_g", "drive")
    for k in ("omega", "f_av"):
        assert abs(g["params"][k] - c["params"][k]) < 1e-8, (g["params"], c["params"])
    assert abs(abs(_pair(g)) - 1) < 1e-8
