"""Reduction (3)-(4) -> (5) -> (7) compared with hand-derived expectations."""

import sympy as sp

from gearsym.symbolic import paper as M
from gearsym.symbolic import reduction as R


def test_effective_mass_and_forces():
    r = R.relative_reduction()
    assert r.closed and r.residual == 0
    m_e = R.I_p * R.I_g / (R.I_g * R.R_p**2 + R.I_p * R.R_g**2)
    assert sp.simplify(r.m_e - m_e) == 0
    assert sp.simplify(r.F_av - m_e * (R.R_p * R.T_p / R.I_p + R.R_g * R.T_g / R.I_g)) == 0
    assert sp.simplify(r.F_e + m_e * R.e(R.t).diff(R.t, 2)) == 0


def test_printed_eq4_does_not_reduce():
    r = R.relative_reduction(printed=True)
    assert not r.closed
    assert r.xdd.has(R.theta_g)


def test_nondimensional_forcing_and_stiffness():
    n = R.nondimensional_reduction(1)
    assert sp.simplify(n.forcing - (M.f_av + M.f_e * M.omega**2 * sp.cos(M.omega * M.t + M.phi))) == 0
    assert sp.simplify(n.stiffness - (1 + M.k1 * sp.cos(M.omega * M.t))) == 0


def test_fields_equal_model():
    ok, diffs = R.fields_match_model()
    assert ok
    for F, region in zip(R.region_fields(1), M.REGIONS):
        assert sp.simplify(F - region.field) == sp.zeros(2, 1)


def test_two_harmonics():
    n = R.nondimensional_reduction(2, paper_stiffness_phase=False)
    H = n.harmonics
    expected_q = (
        M.f_av
        + M.f_e * M.omega**2 * sp.cos(M.omega * M.t + M.phi)
        + 4 * H.f_e_dimless[1] * M.omega**2 * sp.cos(2 * M.omega * M.t + H.e_phase[1])
    )
    assert sp.simplify(n.forcing - expected_q) == 0
    expected_k = 1 + M.k1 * sp.cos(M.omega * M.t + H.psi[0]) + H.k_dimless[1] * sp.cos(2 * M.omega * M.t + H.psi[1])
    assert sp.simplify(n.stiffness - expected_k) == 0


def test_scaled_dead_zone():
    assert sp.simplify(R.scaled_dead_zone() - M.dead_zone(M.x1)) == 0


def test_bad_harmonic_count():
    import pytest

    with pytest.raises(ValueError):
        R.harmonics(0)
