"""Property-based tests (hypothesis) over random valid parameters and states.

Invariants: det of the tangent = exp(-2 xi t); lambda1 + lambda2 = -2 xi; the odd symmetry of the
unloaded model; agreement with the mpmath reference; no crossing missed that it sees.
"""

import math

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from gearsym.labels import COL_CODE
from gearsym import GearParams
from gearsym.numeric.engine.flow import run_batch

SETTINGS = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])

params_st = st.builds(
    GearParams,
    xi=st.floats(0.0, 0.2),
    k1=st.floats(0.0, 0.5),
    omega=st.floats(0.2, 2.5),
    f_e=st.floats(-0.5, 0.5),
    f_av=st.floats(-0.3, 0.3),
    phi=st.floats(-math.pi, math.pi),
)
state_st = st.tuples(st.floats(-2.5, 2.5), st.floats(-1.5, 1.5))


@SETTINGS
@given(params_st, state_st, st.integers(1, 6))
def test_tangent_determinant_is_exp_minus_2xi_t(p, x0, n):
    res = run_batch(p, x0, n_transient=0, n_record=n, tangent=True)
    assert res.status[0] == 0
    det = np.linalg.det(res.tangent[0])
    expected = math.exp(-2 * p.xi * n * p.period)
    # the tangent's entries can grow; compare relative to their size (cancellation bound)
    scale = max(1.0, float(np.max(np.abs(res.tangent[0]))) ** 2)
    assert abs(det - expected) <= 1e-12 * scale + 1e-13 * expected


@SETTINGS
@given(params_st, state_st)
def test_lyapunov_exponents_sum_to_minus_2xi(p, x0):
    res = run_batch(p, x0, n_transient=5, n_record=200, tangent=True, qr=True)
    # a run that grows without bound (parametric resonance, small xi) stops early: the sums cover
    # the periods it completed, which the cumulative history tells
    n = int(np.count_nonzero(np.any(res.lyap_hist[0] != 0.0, axis=1)))
    assume(n >= 1)  # a run that diverges within its first recorded period has no exponent
    total = res.lyap_hist[0, n - 1].sum() / (n * p.period)
    assert abs(total + 2 * p.xi) <= 1e-9


@SETTINGS
@given(st.floats(0.0, 0.2), st.floats(0.0, 0.5), st.floats(0.2, 2.5), state_st, st.integers(1, 5))
def test_unloaded_map_commutes_with_reflection(xi, k1, omega, x0, n):
    p = GearParams(xi=xi, k1=k1, omega=omega, f_e=0.0, f_av=0.0)
    a = run_batch(p, x0, n_transient=0, n_record=n).poincare[0]
    b = run_batch(p, (-x0[0], -x0[1]), n_transient=0, n_record=n).poincare[0]
    assert np.max(np.abs(a + b)) <= 1e-12 * max(1.0, float(np.max(np.abs(a))))


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(params_st.filter(lambda p: p.period < 15), state_st)
def test_engine_agrees_with_reference_and_misses_no_crossing(p, x0):
    from gearsym.numeric.reference.precise import precise_flow

    T = p.period
    fast = run_batch(p, x0, n_transient=0, n_record=2, cross_capacity=200)
    ref = precise_flow(p, x0, 0.0, [T, 2 * T], dps=30)
    got = np.array([[float(a), float(b)] for a, b in ref.states])
    assert np.max(np.abs(fast.poincare[0] - got)) <= 1e-9 * max(1.0, float(np.max(np.abs(got))))
    cr = fast.rows(0)
    names = ("dD12", "dD21", "dD23", "dD32")
    assert [names[int(c)] for c in cr[:, COL_CODE]] == [c.subset for c in ref.crossings]
    if ref.crossings:
        assert np.max(np.abs(cr[:, 0] - np.array([float(c.t) for c in ref.crossings]))) <= 1e-9
