"""Grazing: located where the closed-form condition of the symbolic layer says."""

import math

import pytest

from gearsym.numeric.maps.continuation import continue_orbit
from gearsym.numeric.maps.grazing_orbits import paper_grazing_cases, q_of_t, solve_grazing
from gearsym.params import GearParams
from gearsym.symbolic import paper as M
from gearsym.symbolic.grazing import grazing_conditions, touching_side


def _q_symbolic(p: GearParams, t: float) -> float:
    expr = grazing_conditions("D12", "D1").L2h_at_point
    vals = {s: getattr(p, s.name) for s in M.PARAMS}
    return float(expr.subs(vals).subs(M.t, t))


# all of this module's tests run on one pytest-xdist worker (--dist loadgroup), so that
# the module-scoped fixture `no_impact_grazing` is computed once, not once per worker
pytestmark = pytest.mark.xdist_group("numeric/test_grazing_orbits")


@pytest.fixture(scope="module")
def no_impact_grazing():
    return solve_grazing(GearParams(), "f_av", (0.2, 0.125), guess=(1.5, 0.0), which=1, extremum="min")


def test_grazing_point_satisfies_closed_form(no_impact_grazing):
    g = no_impact_grazing
    pt = g.point
    assert abs(pt.u - 1) < 1e-8 and abs(pt.v) < 1e-8
    q = _q_symbolic(g.params, pt.t)
    assert abs(pt.a - q) < 1e-8 and abs(q - q_of_t(g.params, pt.t)) < 1e-12
    # a minimum touching u = 1 from D1: L_F^2 h > 0
    assert q > 0 and touching_side("D12", q) == "D1" == pt.side and pt.consistent


def test_continuation_grazing_matches_solver(no_impact_grazing):
    r = continue_orbit(GearParams(), "f_av", 0.2, 0.125, guess=(1.5, 0.0))
    gz = [e for e in r.events if e.type == "grazing"]
    assert gz and gz[0].detail["mapping_before"] == "" and gz[0].detail["mapping_after"] == "P5·P1"
    assert abs(gz[0].value - no_impact_grazing.value) < 1e-7
    assert abs(gz[0].detail["grazing_u"] - 1) < 1e-8


def test_double_sided_grazing_at_minus_one():
    g = solve_grazing(GearParams(), "f_av", (0.3, 0.315), guess=(-0.57, 0.3), which=-1, extremum="min")
    pt = g.point
    assert abs(pt.u + 1) < 1e-8 and abs(pt.v) < 1e-8
    expr = grazing_conditions("D23", "D2").L2h_at_point
    q = float(expr.subs({s: getattr(g.params, s.name) for s in M.PARAMS}).subs(M.t, pt.t))
    assert abs(pt.a - q) < 1e-8 and q > 0 and touching_side("D23", q) == "D2"
    assert 0.314 < g.value < 0.315


def test_paper_cases_extrema_are_tangencies():
    rows = paper_grazing_cases(duration_periods=2)
    assert len(rows) == 5
    for r in rows:
        for g in r["grazings"]:
            assert abs(g["v"]) < 1e-9 and g["consistent"]
    assert not math.isnan(rows[0]["closest_extremum"]["u"])
