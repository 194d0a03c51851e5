"""Continuation: PD identical to bisection on the multiplier, a fold of the gear model, cascade."""

import numpy as np
import pytest

from gearsym.errors import InputError
from gearsym.verification.analysis import pd_by_bisection
from gearsym.numeric.maps.continuation import continue_orbit
from gearsym.numeric.maps.orbits import find_periodic_orbit
from gearsym.params import GearParams


# all of this module's tests run on one pytest-xdist worker (--dist loadgroup), so that
# the module-scoped fixture `pd_run` is computed once, not once per worker
pytestmark = pytest.mark.xdist_group("numeric/test_continuation")


@pytest.fixture(scope="module")
def pd_run():
    return continue_orbit(GearParams(), "f_av", 0.1, 0.07)


def test_pd_near_0_0785_and_equal_to_bisection(pd_run):
    pds = pd_run.period_doublings()
    assert pd_run.status == "ok"
    assert len(pds) == 1
    assert 0.078 < pds[0].value < 0.079
    assert abs(pds[0].value - pd_by_bisection()) <= 1e-7
    mu = pds[0].multipliers
    assert abs(mu[0] + 1) < 1e-6 and abs(mu[0].imag) == 0


def test_determinant_and_no_neimark_sacker(pd_run):
    p = pd_run.base
    for b in pd_run.branch:
        expect = np.exp(-2 * p.xi * b.period * p.period)
        assert abs((b.multipliers[0] * b.multipliers[1]).real / expect - 1) < 1e-9
    assert not [e for e in pd_run.events if e.type == "neimark-sacker"]


def test_to_dict_schema(pd_run):
    d = pd_run.to_dict()
    assert set(d) >= {"branch", "events", "status"}
    b0 = d["branch"][0]
    assert set(b0) >= {"f_av", "fixed_point", "multipliers", "stable", "mapping"}
    assert d["events"][0]["type"] == "period-doubling" and "f_av" in d["events"][0]


def test_fold_of_the_impacting_branch():
    # the single-sided orbit from (0, 0) at f_av = 0.25 grazes u = -1 and folds near f_av = 0.316
    r = continue_orbit(GearParams(), "f_av", 0.25, 0.4)
    folds = [e for e in r.events if e.type == "fold"]
    assert len(folds) == 1
    f = folds[0]
    # second method 1: a real multiplier is +1 there
    assert abs(f.multipliers[0] - 1) < 1e-6
    # second method 2: the parameter has its maximum along the arclength at the fold
    vals = np.array([b.value for b in r.branch])
    k = int(np.argmax(vals))
    assert 0 < k < len(vals) - 1  # the branch turned around
    assert abs(vals[k] - f.value) < 2e-4 and f.value >= vals.max() - 1e-9
    # the branch continues back below the fold on the unstable side
    assert any((not b.stable) for b in r.branch[k + 1:])
    # no period-1 orbit near the fold point just beyond it: shooting escapes far away
    o = find_periodic_orbit(GearParams(f_av=f.value + 2e-3), 1, guess=f.fixed_point)
    assert (not o.converged) or np.linalg.norm(o.fixed_point - f.fixed_point) > 0.05


def test_cascade_finds_period_two_doubling():
    r = continue_orbit(GearParams(), "f_av", 0.1, 0.06, cascade=1)
    pds = r.period_doublings()
    assert [e.period for e in pds] == [1, 2]
    assert 0.064 < pds[1].value < 0.065
    two = [b for b in r.branch if b.period == 2]
    assert two and all(b.mapping == "P5·P1·P5·P1" for b in two[:5])


def test_inputs():
    with pytest.raises(InputError):
        continue_orbit(GearParams(), "nope", 0.1, 0.07)
    with pytest.raises(InputError):
        continue_orbit(GearParams(), "f_av", 0.1, 0.1)
