"""Tests of the SciPy baseline (gearsym.numeric.reference.baseline) against the mpmath reference."""

from __future__ import annotations

import time

import numpy as np
import pytest
from mpmath import mp

from gearsym import PAPER, InputError
from gearsym.numeric.reference.baseline import baseline_poincare, baseline_trajectory
from gearsym.numeric.reference.precise import precise_flow, precise_poincare


def _floats(states):
    return np.array([[float(a), float(b)] for a, b in states])


@pytest.mark.parametrize(("f_av", "x0", "theta"), [(0.08, (1.2, 0.0), 0.0), (0.065, (0.0, 0.0), 1.0)])
def test_poincare_agrees_with_precise_reference(f_av, x0, theta):
    p = PAPER.with_(f_av=f_av)
    n = 5
    base = baseline_poincare(p, x0, n_transient=0, n_record=n + 1, theta=theta)
    ref = _floats(precise_poincare(p, x0, n, theta=theta, dps=30))
    assert base.shape == (n + 1, 2)
    np.testing.assert_allclose(base, ref, rtol=0, atol=1e-8)


def test_transient_offset_of_rows():
    p = PAPER
    a = baseline_poincare(p, (1.2, 0.0), n_transient=0, n_record=4)
    b = baseline_poincare(p, (1.2, 0.0), n_transient=2, n_record=2)
    np.testing.assert_array_equal(a[2:], b)


def test_crossings_agree_with_precise_reference():
    p = PAPER.with_(f_av=0.07)
    T = p.period
    tr = baseline_trajectory(p, (0.0, 0.0), 0.0, 2 * T)
    with mp.workdps(40):
        ref = precise_flow(p, (0.0, 0.0), 0, [2 * T], dps=30)
    assert [c[3] for c in tr["crossings"]] == [c.subset for c in ref.crossings]
    for (t, u, v, _), c in zip(tr["crossings"], ref.crossings):
        assert abs(t - float(c.t)) < 1e-8 and u == float(c.x[0]) and abs(v - float(c.x[1])) < 1e-8
    np.testing.assert_allclose(tr["x"][-1], [float(v) for v in ref.states[0]], rtol=0, atol=1e-8)
    assert tr["t"][0] == 0.0 and tr["t"][-1] == 2 * T
    assert np.all(np.diff(tr["t"]) >= 0) and tr["x"].shape == (len(tr["t"]), 2)


def test_no_impact_period_one_attractor():
    """f_av = 0.25 (paper Section 4.1): u >= 1 always, a period-1 'no-impact' motion."""
    p = PAPER.with_(f_av=0.25)
    pts = baseline_poincare(p, (1.25, 0.0), n_transient=100, n_record=4)
    assert np.max(np.abs(pts - pts[0])) < 1e-8
    tr = baseline_trajectory(p, pts[-1], 0.0, 2 * p.period)
    assert tr["crossings"] == [] and tr["x"][:, 0].min() > 1
    np.testing.assert_allclose(tr["x"][-1], pts[0], rtol=0, atol=1e-8)


def test_grazing_restart_uses_sign_of_acceleration():
    p = PAPER.with_(f_av=0.08)
    # u = 1, u' = 0 at t = 0 where u'' = f_av + f_e w^2 > 0: the motion enters D1
    tr = baseline_trajectory(p, (1.0, 0.0), 0.0, 10.0, max_step=0.5)
    assert tr["x"][1, 0] > 1 and tr["crossings"][0][3] == "dD12"
    # at t = pi/w, u'' < 0: it enters D2, so no crossing at the start
    t0 = np.pi / p.omega
    tr = baseline_trajectory(p, (1.0, 0.0), t0, t0 + 1.0)
    assert tr["crossings"] == [] and tr["x"][-1, 0] < 1
    with mp.workdps(40):
        ref = precise_flow(p, (1.0, 0.0), t0, [t0 + 1.0], dps=30)
    np.testing.assert_allclose(tr["x"][-1], [float(v) for v in ref.states[0]], rtol=0, atol=1e-9)


def test_baseline_cost_400_periods(capsys):
    p = PAPER.with_(f_av=0.08)
    start = time.perf_counter()
    pts = baseline_poincare(p, (0.0, 0.0), n_transient=300, n_record=100)
    elapsed = time.perf_counter() - start
    assert pts.shape == (100, 2) and np.all(np.isfinite(pts))
    with capsys.disabled():
        print(f"\n[baseline] solve_ivp DOP853 + events, 399 periods (300 transient + 100 recorded): {elapsed:.2f} s")


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: baseline_poincare(PAPER, (0, 0), n_transient=-1), "n_transient=-1"),
        (lambda: baseline_poincare(PAPER, (0, 0), n_record=0), "n_record=0"),
        (lambda: baseline_poincare(PAPER, (0, float("nan"))), r"x0\[1\]=nan"),
        (lambda: baseline_poincare(PAPER, (0, 0, 0)), "x0="),
        (lambda: baseline_poincare(PAPER, theta=float("inf")), "theta=inf"),
        (lambda: baseline_poincare(PAPER, rtol=0), "rtol=0"),
        (lambda: baseline_poincare("paper"), "params="),
        (lambda: baseline_trajectory(PAPER, (0, 0), 1.0, 0.5), "t1=0.5 is before t0=1.0"),
        (lambda: baseline_trajectory(PAPER, (0, 0), 0.0, 1.0, max_step=-1), "max_step=-1"),
    ],
)
def test_input_errors(call, match):
    with pytest.raises(InputError, match=match):
        call()
