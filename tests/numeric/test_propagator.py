"""The Taylor propagator tables: truncation against higher order, and exact invariants."""

import math

import numpy as np
import pytest

from gearsym import GearParams
from gearsym.numeric.engine.propagator import ORDER, build_tables


def _at_h(tab, K):
    s = tab.h ** np.arange(K + 1)
    return np.einsum("k,rjkab->rjab", s, tab.phi_t), np.einsum("k,rjkqab->rjqab", s, tab.resp_t)


@pytest.mark.parametrize("seed", range(6))
def test_order_is_enough_over_a_wide_parameter_range(seed):
    rng = np.random.default_rng(seed)
    p = GearParams(xi=rng.uniform(0, 0.5), k1=rng.uniform(0, 0.95), omega=rng.uniform(0.1, 3.0))
    lo, hi = build_tables(p), build_tables(p, order=22)
    (pa, ra), (pb, rb) = _at_h(lo, ORDER), _at_h(hi, 22)
    assert np.max(np.abs(pa - pb)) < 5e-15
    assert np.max(np.abs(ra - rb)) < 5e-15


def test_step_determinant_is_exp_minus_2xi_h():
    p = GearParams(xi=0.3, k1=0.5, omega=1.7)
    tab = build_tables(p)
    phi, _ = _at_h(tab, ORDER)
    det = phi[..., 0, 0] * phi[..., 1, 1] - phi[..., 0, 1] * phi[..., 1, 0]
    assert np.max(np.abs(det / math.exp(-2 * p.xi * tab.h) - 1)) < 1e-14
