"""Grazing conditions and the 3/2-law coefficient."""

import math

import pytest
import sympy as sp

from gearsym.params import PAPER
from gearsym.symbolic import grazing as G
from gearsym.symbolic import paper as M

q = M.f_av + M.f_e * M.omega**2 * sp.cos(M.omega * M.t + M.phi)


def test_second_lie_derivative_is_q_at_grazing_points():
    conds = G.all_grazing_conditions()
    assert len(conds) == 4
    for g in conds:
        assert g.Lh == M.x2
        assert sp.simplify(g.L2h_at_point - q) == 0


def test_time_dependent_lie_derivative():
    h = M.x1 - sp.cos(M.t)
    assert sp.simplify(G.lie_derivative(h, M.REGIONS[1].field) - (M.x2 + sp.sin(M.t))) == 0


def test_touching_side():
    assert G.touching_side("D12", 0.1) == "D1"
    assert G.touching_side("D23", -0.1) == "D3"
    with pytest.raises(ValueError):
        G.touching_side("D12", 0.0)


def test_degenerate_grazing_phases():
    phases = G.degenerate_grazing_phases()
    assert len(phases) == 2
    for p in phases:
        assert sp.simplify(q.subs(M.phi, p)) == 0
    assert G.degenerate_grazing_existence() == sp.Le(sp.Abs(M.f_av), sp.Abs(M.f_e) * M.omega**2)


def test_second_derivative_formula():
    assert G.check_second_derivative() == 0


def test_three_halves_law():
    gc = G.grazing_correction()
    d, a, k = G.d, G.a, G.k_g
    assert sp.simplify(gc.delta_v + k * 4 * sp.sqrt(2) / 3 * d ** sp.Rational(3, 2) / sp.sqrt(-a)) == 0
    assert sp.simplify(gc.excursion_time - 2 * sp.sqrt(2 * d / -a)) == 0
    assert sp.simplify(gc.delta_u - 8 * k * d**2 / (3 * a)) == 0
    # Independent check: the integral of -k (d + a s^2/2) between the roots.
    s = sp.Symbol("s")
    r = sp.sqrt(2 * d / -a)
    assert sp.simplify(sp.integrate(-k * (d + a * s**2 / 2), (s, -r, r)) - gc.delta_v) == 0


def test_numeric_coefficient():
    tg = math.pi / PAPER.omega
    k = 1 + PAPER.k1 * math.cos(math.pi)
    a = PAPER.f_av - PAPER.f_e * PAPER.omega**2
    expected = -k * 4 * math.sqrt(2) / 3 / math.sqrt(-a)
    assert G.velocity_correction_coefficient(tg, PAPER) == pytest.approx(expected, rel=1e-12)
    with pytest.raises(ValueError):
        G.velocity_correction_coefficient(0.0, PAPER)
