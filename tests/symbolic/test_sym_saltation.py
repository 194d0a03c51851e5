"""Saltation matrices: identity on the boundary, inverse relation, Jacobian jump, chains."""

import sympy as sp

from gearsym.symbolic import paper as M
from gearsym.symbolic import saltation as S


def test_model_saltations_are_identity():
    for s in M.BOUNDARY_SUBSETS:
        assert sp.simplify(S.model_saltation(s.name) - sp.eye(2)) == sp.zeros(2, 2)
        assert S.field_jump(s.name) == sp.zeros(2, 1)


def test_off_boundary_not_identity():
    assert S.model_saltation("dD21", evaluate_on_boundary=False) != sp.eye(2)


def test_jacobian_jump():
    k = 1 + M.k1 * sp.cos(M.omega * M.t)
    assert sp.simplify(S.jacobian_jump("D1", "D2") - sp.Matrix([[0, 0], [-k, 0]])) == sp.zeros(2, 2)
    assert sp.simplify(S.jacobian_jump("D3", "D2") - sp.Matrix([[0, 0], [-k, 0]])) == sp.zeros(2, 2)


def test_general_formula_and_inverse():
    y = sp.Matrix(sp.symbols("y1 y2 y3"))
    fm = sp.Matrix(sp.symbols("a1 a2 a3"))
    fp = sp.Matrix(sp.symbols("b1 b2 b3"))
    h = y[0] ** 2 + y[1] - y[2]
    Sf = S.saltation_matrix(fm, fp, h, y)
    grad = sp.Matrix([h]).jacobian(y)
    expected = sp.eye(3) + (fp - fm) * grad / (grad * fm)[0, 0]
    assert sp.simplify(Sf - expected) == sp.zeros(3, 3)
    # delta x+ = S delta x- maps the field before to the field after: S f- = f+.
    assert sp.simplify(Sf * fm - fp) == sp.zeros(3, 1)
    assert S.inverse_relation_general()[2] == sp.eye(2)


def test_periodic_chains():
    f, breaks = S.periodic_mapping_chain(["P1", "P5"])
    assert f == ["S21", "P5", "S12", "P1"] and not breaks  # eq. (39)
    f, breaks = S.periodic_mapping_chain(["P1", "P2", "P3", "P4"])
    assert f == ["S21", "P4", "S32", "P3", "S23", "P2", "S12", "P1"] and not breaks
    _, breaks = S.periodic_mapping_chain(["P1", "P2", "P3", "P4"], paper=True)
    assert breaks
