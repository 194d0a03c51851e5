"""The diffrax peer (gearsym.numeric.reference.peers) and the bench's peer rows and work-precision run.

The peer's field is checked in its numpy form against gearsym's SymPy-generated fields (runs
everywhere); the JAX solve itself against the mpmath reference (needs the ``peers`` extra); the
"not installed" rows without it.  No timing is asserted.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from gearsym import PAPER, InputError
from gearsym.codegen import compiled
from gearsym.numeric import bench
from gearsym.numeric.bench import work_precision
from gearsym.numeric.reference import peers
from gearsym.numeric.reference.precise import precise_poincare


def _states(rng, n):
    t = rng.uniform(-50.0, 50.0, n)
    u = rng.uniform(-3.0, 3.0, n)
    v = rng.uniform(-2.0, 2.0, n)
    return t, u, v


@pytest.mark.parametrize("f_av", [0.08, 0.3, -0.2])
def test_piecewise_field_matches_generated_fields(f_av):
    p = PAPER.with_(f_av=f_av, phi=0.7)
    cm = compiled(p)
    vals = tuple(float(x) for x in (p.xi, p.k1, p.omega, p.f_e, p.f_av, p.phi))
    rng = np.random.default_rng(1)
    t, u, v = _states(rng, 300)
    d1, d2 = peers.paper_field(t, u, v, vals)
    for i in range(t.size):
        r = 0 if u[i] > 1 else (2 if u[i] < -1 else 1)
        g1, g2 = cm.fields[r](t[i], u[i], v[i], *vals)
        assert d1[i] == pytest.approx(g1, abs=1e-14)
        assert d2[i] == pytest.approx(g2, rel=1e-13, abs=1e-14)


@pytest.mark.parametrize("r", [0, 1, 2])
def test_region_field_is_the_generated_field_of_that_region_everywhere(r):
    p = PAPER.with_(f_av=0.1)
    cm = compiled(p)
    vals = (p.xi, p.k1, p.omega, p.f_e, p.f_av, p.phi)
    t, u, v = _states(np.random.default_rng(2), 200)
    d1, d2 = peers.region_field(t, u, v, vals, r)
    g = np.array([cm.fields[r](t[i], u[i], v[i], *vals) for i in range(t.size)], dtype=float)
    np.testing.assert_allclose(d1, g[:, 0], rtol=0, atol=1e-14)
    np.testing.assert_allclose(d2, g[:, 1], rtol=1e-13, atol=1e-14)


def test_peer_rejects_other_models_and_mixed_omega():
    with pytest.raises(InputError, match="paper's model"):
        peers.diffrax_poincare([bench.general_model()], (0.0, 0.0), 0, 1)
    with pytest.raises(InputError, match="one omega"):
        peers.diffrax_poincare([PAPER, PAPER.with_(omega=0.7)], (0.0, 0.0), 0, 1)


def test_rows_say_not_installed_without_diffrax(monkeypatch):
    monkeypatch.setattr(peers, "peer_versions", lambda: None)
    notes: list[str] = []
    loads = [PAPER.with_(f_av=0.08)]
    rows = bench.peer_rows(PAPER, np.linspace(0.05, 0.1, 7), 2, 3, loads, np.zeros((1, 2)),
                           np.zeros((1, 2, 2)), 1.0, 1e-14, False, True, notes)
    assert [w.name for w in rows] == ["peer-diffrax-7", "peer-diffrax-events-7"]
    for w in rows:
        assert w.check == "not installed" and "not installed" in w.notes
        j = w.as_json()
        assert j["seconds"] is None and j["compile_seconds"] is None and j["speedup"] is None
    with pytest.raises(InputError, match="not installed"):
        peers.diffrax_poincare([PAPER], (0.0, 0.0), 0, 1)


@pytest.mark.skipif(peers.peer_versions() is None, reason="needs the peers extra (jax, diffrax)")
@pytest.mark.parametrize("events", [False, True])
def test_diffrax_points_agree_with_mpmath(events):
    loads = [PAPER.with_(f_av=0.08), PAPER.with_(f_av=0.1)]
    x0 = np.array([[1.2, 0.0], [0.5, 0.1]])
    run = peers.diffrax_poincare(loads, x0, 0, 3, rtol=1e-10, atol=1e-12, events=events)
    ref = np.array([[[float(c) for c in pt] for pt in precise_poincare(p, tuple(x), 3, dps=30)[1:]]
                    for p, x in zip(loads, x0)])
    assert run.points.shape == (2, 3, 2)
    np.testing.assert_allclose(run.points, ref, rtol=0, atol=1e-6)
    # rows after a transient are the later points of the same trajectory
    later = peers.diffrax_poincare(loads, x0, 1, 2, rtol=1e-10, atol=1e-12, events=events)
    np.testing.assert_allclose(later.points, ref[:, 1:], rtol=0, atol=1e-6)


def test_work_precision_errors_follow_the_order(monkeypatch):
    """gearsym's error against mpmath falls with the Taylor order; SciPy's with rtol."""
    monkeypatch.setattr(peers, "peer_versions", lambda: None)
    monkeypatch.setattr(work_precision, "WP_GEARSYM", ((36, 4), (36, 8), (36, 14)))
    monkeypatch.setattr(work_precision, "WP_RTOLS", (1e-5, 1e-7, 1e-11))
    monkeypatch.setattr(work_precision, "WP_PERIODS", 2)
    monkeypatch.setattr(work_precision, "WP_CHAOTIC_PERIODS", 1)
    monkeypatch.setattr(work_precision, "WP_TRANSIENT", 20)
    monkeypatch.setattr(work_precision, "WP_CHAOTIC_WINDOWS", 4)
    wp = bench.run_work_precision(quick=True, dps=25)
    assert wp["chaotic_windows"] == 2 and wp["trajectories"] == 5
    g = wp["curves"]["gearsym"]
    errs = [q["error"] for q in g]
    assert errs[0] > errs[1] > errs[2]
    assert errs[0] > 1e-6   # order 4 at h scale 0.3: local error ~ 0.3^5 / 5! ~ 2e-5
    assert errs[2] <= 1e-12
    sc = wp["curves"]["SciPy DOP853 + events"]
    assert [q["setting"] for q in sc] == ["rtol=1e-05", "rtol=1e-11"]
    assert sc[1]["error"] < sc[0]["error"]
    assert wp["missing"] == ["diffrax (not installed)"]
    assert all(math.isfinite(q["seconds_per_period"]) and q["seconds_per_period"] > 0 for q in g + sc)
    v = bench.work_precision_verdict(wp)
    assert set(v) == {"SciPy DOP853 + events"}


def test_work_precision_starts_come_from_the_baseline_and_chain_along_one_orbit(monkeypatch):
    """The work-precision start points are the SciPy baseline's (not the engine's) after the
    transient, and every chaotic window starts at the reference's last point of the one before."""
    from gearsym.numeric.reference.baseline import baseline_poincare

    monkeypatch.setattr(work_precision, "WP_TRANSIENT", 15)
    monkeypatch.setattr(work_precision, "WP_PERIODS", 2)
    monkeypatch.setattr(work_precision, "WP_CHAOTIC_PERIODS", 2)
    monkeypatch.setattr(work_precision, "WP_CHAOTIC_WINDOWS", 3)
    w = work_precision.wp_starts(dps=20)
    loads, starts, cref = w["loads"], w["starts"], w["chaotic_ref"]
    assert len(loads) == 6 and cref.shape == (3, 2, 2) and w["periodic_ref"].shape == (3, 2, 2)
    for b in (0, 3):
        want = baseline_poincare(loads[b], (0.0, 0.0), 15, 1, rtol=work_precision.WP_START_RTOL,
                                 atol=work_precision.WP_START_RTOL / 100)[-1]
        assert np.array_equal(starts[b], want)
    for i in range(2):
        assert np.array_equal(starts[4 + i], cref[i, -1])
    assert not np.allclose(starts[3], starts[4])   # the windows move along the orbit
