"""Attractor finder on f_av = 0.25: a no-impact, a single-sided and a double-sided period-1 attractor."""

import numpy as np
import pytest

from gearsym.numeric.maps.attractors import find_attractors
from gearsym.numeric.engine.periods import detect_periods
from gearsym.numeric.maps.poincare import StroboscopicMap
from gearsym.params import GearParams


# all of this module's tests run on one pytest-xdist worker (--dist loadgroup), so that
# the module-scoped fixture `aset` is computed once, not once per worker
pytestmark = pytest.mark.xdist_group("numeric/test_attractors")


@pytest.fixture(scope="module")
def aset():
    return find_attractors(GearParams(f_av=0.25), grid=24, transient=400, record=32)


def test_known_attractors(aset):
    motions = sorted(a.motion for a in aset.attractors)
    assert motions == ["double-sided", "no-impact", "single-sided"]
    assert all(a.period == 1 for a in aset.attractors)
    assert abs(sum(a.basin_fraction for a in aset.attractors) - 1) < 1e-12
    assert aset.labels.shape == (24, 24) and aset.labels.min() >= 0


def test_each_attractor_is_a_fixed_point(aset):
    P = StroboscopicMap(GearParams(f_av=0.25))
    for a in aset.attractors:
        assert a.fixed_point is not None
        assert np.linalg.norm(P(a.fixed_point) - a.fixed_point) < 1e-10
        assert np.linalg.norm(a.points[-1] - a.fixed_point) < 1e-6
        assert np.all(np.abs(a.multipliers) < 1) and a.max_lyapunov < 0


def test_no_impact_orbit_is_in_d1(aset):
    (a,) = [a for a in aset.attractors if a.motion == "no-impact"]
    assert a.mapping == "" and a.fixed_point[0] > 1


def test_seeded_random_and_period_detection():
    s1 = find_attractors(GearParams(f_av=0.25), grid=6, transient=300, record=16, seed=3)
    s2 = find_attractors(GearParams(f_av=0.25), grid=6, transient=300, record=16, seed=3)
    assert np.array_equal(s1.labels, s2.labels) and s1.labels.shape == (36,)
    pts = np.array([[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]] * 3, [[0.5, 0.5]] * 9])
    assert detect_periods(pts).tolist() == [3, 1]
    d = s1.to_dict()
    assert set(d["attractors"][0]) >= {"period", "motion", "basin_fraction", "max_lyapunov", "points"}
