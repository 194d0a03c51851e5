"""Filippov sliding and the solutions of eq. (30)."""

import sympy as sp

from gearsym.symbolic import paper as M
from gearsym.symbolic import sliding as SL

t, delta, x20 = M.t, SL.delta, SL.x20


def test_unperturbed_lambda_undefined():
    for b in ("D12", "D23"):
        u = SL.unperturbed_sliding(b)
        assert u.numerator == M.x2 and u.denominator == 0
        assert u.value_at_x2_zero is sp.nan


def test_perturbed_field():
    for b in ("D12", "D23"):
        p = SL.perturbed_sliding(b)
        assert p.F0 == sp.Matrix([M.x2, -M.x2 / delta])
        assert sp.simplify(p.F0_convex - p.F0) == sp.zeros(2, 1)
        assert sp.simplify(p.nF_alpha - M.x2) != 0


def _satisfies_30(x1, x2):
    return sp.simplify(sp.diff(x1, t) - x2) == 0 and sp.simplify(sp.diff(x2, t) + x2 / delta) == 0


def test_both_variants_of_31_satisfy_30():
    for sign in (1, -1):
        paper = (sign - delta * x20 * sp.exp(-t / delta), x20 * sp.exp(-t / delta))
        ours = (sign + delta * x20 * (1 - sp.exp(-t / delta)), x20 * sp.exp(-t / delta))
        assert _satisfies_30(*paper) and _satisfies_30(*ours)
        assert ours[0].subs(t, 0) == sign
        assert sp.simplify(paper[0].subs(t, 0) - (sign - delta * x20)) == 0
        s = SL.sliding_solutions(sign)
        assert sp.simplify(s.dsolve[0].rhs - ours[0]) == 0
        assert sp.simplify(s.dsolve_paper_start[0].rhs - paper[0]) == 0
        assert s.paper_on_perturbed_boundary == 0
