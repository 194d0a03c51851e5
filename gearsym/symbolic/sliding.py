"""Sliding along the separation boundaries: Filippov convex combination (23)-(31).

On a boundary with normal ``n`` between an input field ``F^alpha`` and an output field
``F^beta`` the Filippov field is ``F^0 = lambda F^beta + (1 - lambda) F^alpha`` (eq. (25)) with
``n^T F^0 = 0``, i.e.

    lambda = n^T F^alpha / (n^T (F^alpha - F^beta))                                  (eq. (26))

For ``x1 = +-1`` (``n = (1, 0)``) both fields have first component ``x2``: the denominator is
*identically* 0, so lambda is undefined: ``0/0`` at ``x2 = 0`` and ``x2/0`` (unbounded) for
``x2 != 0``; the paper's "lambda -> infinity" is loose.  For the perturbed boundary
``x1 + delta x2 = +-1`` with ``n = (1, delta)`` (eq. (28)) ``n^T F^(r) = x2 + delta F^(r)_2 != x2``
(so the "= x2" of (29) is wrong), lambda(delta) is finite, and ``n^T F^0 = 0`` with
``F^0_1 = x2`` gives ``F^0 = (x2, -x2/delta)``: eq. (30).  Its solution with
``x(0) = (+-1, x20)`` is ``x1 = +-1 + delta x20 (1 - exp(-t/delta))``; the paper's (31)
``x1 = +-1 - delta x20 exp(-t/delta)`` solves (30) with ``x1(0) = +-1 - delta x20`` instead
(a start on the perturbed boundary, on which it stays).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from . import model as M

delta = sp.Symbol("delta", real=True, nonzero=True)
x20 = sp.Symbol("x_20", real=True)
lam = sp.Symbol("lambda", real=True)


def filippov_lambda(n: sp.Matrix, F_alpha: sp.Matrix, F_beta: sp.Matrix) -> tuple[sp.Expr, sp.Expr]:
    """Numerator and denominator of lambda = n^T F^alpha / n^T (F^alpha - F^beta) (eq. (26)).

    Returned separately (both simplified) so that a vanishing denominator can be seen.

    Parameters
    ----------
    n : boundary normal (column).
    F_alpha, F_beta : input and output fields (columns).

    >>> num, den = filippov_lambda(sp.Matrix([1, 0]), M.REGIONS[1].field, M.REGIONS[0].field)
    >>> num, den
    (x2, 0)
    """
    n = sp.Matrix(n)
    num = sp.simplify((n.T * F_alpha)[0, 0])
    den = sp.simplify((n.T * (F_alpha - F_beta))[0, 0])
    return num, den


def filippov_field(lmbda: sp.Expr, F_alpha: sp.Matrix, F_beta: sp.Matrix) -> sp.Matrix:
    """F^0 = lambda F^beta + (1 - lambda) F^alpha (eq. (25)).

    >>> filippov_field(sp.Rational(1, 2), sp.Matrix([0, 2]), sp.Matrix([2, 0])).T
    Matrix([[1, 1]])
    """
    return lmbda * sp.Matrix(F_beta) + (1 - lmbda) * sp.Matrix(F_alpha)


@dataclass(frozen=True)
class UnperturbedSliding:
    """lambda on x1 = +-1 with n = (1, 0): the numerator x2 over an identically zero denominator."""

    boundary: str
    numerator: sp.Expr
    denominator: sp.Expr
    value_at_x2_zero: sp.Expr
    value_for_x2_nonzero: sp.Expr


@lru_cache(maxsize=2)
def unperturbed_sliding(boundary: str = "D12") -> UnperturbedSliding:
    """Eq. (26)-(27) for n = (1, 0): the denominator is identically 0 (even off the boundary).

    Input field: D2's, output: D1's (D12) or D3's (D23).  ``value_at_x2_zero`` is ``nan``
    (0/0), ``value_for_x2_nonzero`` is ``zoo`` (complex infinity, x2/0).

    >>> u = unperturbed_sliding("D12")
    >>> u.denominator, u.value_at_x2_zero, u.value_for_x2_nonzero
    (0, nan, zoo)
    """
    B = M.BOUNDARY_BY_NAME[boundary]
    other = B.plus if B.minus == "D2" else B.minus
    Fa, Fb = M.REGION_BY_NAME["D2"].field, M.REGION_BY_NAME[other].field
    n = sp.Matrix([B.h]).jacobian(M.STATE).T
    num, den = filippov_lambda(n, Fa, Fb)
    ub = sp.solve(B.h, M.x1)[0]
    num_b, den_b = num.subs(M.x1, ub), den.subs(M.x1, ub)
    at_zero = sp.Mul(num_b.subs(M.x2, 0), sp.Pow(den_b, -1, evaluate=True))
    nonzero = sp.Mul(num_b.subs(M.x2, 1), sp.Pow(den_b, -1, evaluate=True))
    return UnperturbedSliding(boundary, num, den, at_zero, nonzero)


@dataclass(frozen=True)
class PerturbedSliding:
    """Sliding on the delta-perturbed boundary x1 + delta x2 = +-1, eqs. (28)-(30).

    Attributes
    ----------
    boundary, sign : "D12"/"D23" and its +-1.
    normal : (1, delta).
    nF_alpha, nF_beta : n^T F of the input (D2) and output fields (neither equals x2).
    lam : lambda(delta) from eq. (26), on the perturbed boundary.
    F0_convex : the convex combination (25) with that lambda, simplified.
    F0 : the field solved from n^T F0 = 0 with F0_1 = x2: (x2, -x2/delta).
    matrix : the system matrix of eq. (30), F0 = matrix * x.
    """

    boundary: str
    sign: int
    normal: sp.Matrix
    nF_alpha: sp.Expr
    nF_beta: sp.Expr
    lam: sp.Expr
    F0_convex: sp.Matrix
    F0: sp.Matrix
    matrix: sp.Matrix


@lru_cache(maxsize=2)
def perturbed_sliding(boundary: str = "D12") -> PerturbedSliding:
    """Derive lambda(delta) and the sliding field F0 on x1 + delta x2 = +-1 (eqs. (28)-(30)).

    >>> p = perturbed_sliding("D12")
    >>> p.F0.T
    Matrix([[x2, -x2/delta]])
    """
    B = M.BOUNDARY_BY_NAME[boundary]
    sign = int(sp.solve(B.h, M.x1)[0])
    other = B.plus if B.minus == "D2" else B.minus
    Fa, Fb = M.REGION_BY_NAME["D2"].field, M.REGION_BY_NAME[other].field
    n = sp.Matrix([1, delta])
    on_b = {M.x1: sign - delta * M.x2}
    nFa = sp.expand((n.T * Fa)[0, 0])
    nFb = sp.expand((n.T * Fb)[0, 0])
    num, den = filippov_lambda(n, Fa, Fb)
    lam_d = sp.simplify((num / den).subs(on_b))
    F0c = sp.simplify(filippov_field(lam_d, Fa, Fb).subs(on_b))
    y = sp.Symbol("y")
    F0_2 = sp.solve(sp.Eq((n.T * sp.Matrix([M.x2, y]))[0, 0], 0), y)[0]
    F0 = sp.Matrix([M.x2, F0_2])
    A = F0.jacobian(M.STATE)
    return PerturbedSliding(boundary, sign, n, nFa, nFb, lam_d, F0c, F0, A)


@dataclass(frozen=True)
class SlidingSolutions:
    """Solutions of eq. (30) x' = A x with A = [[0, 1], [0, -1/delta]].

    Attributes
    ----------
    sign : +1 or -1 (the boundary x1 = +-1).
    dsolve : sp.dsolve's solution with x(0) = (sign, x20): x1 = sign + delta x20 (1 - exp(-t/delta)),
        written in that grouped form (checked equal to dsolve's output).
    paper : the paper's (31): x1 = sign - delta x20 exp(-t/delta), x2 = x20 exp(-t/delta).
    paper_residual : the paper's (31) substituted into (30) (zero: it solves the ODE).
    paper_initial : its value at t = 0: (sign - delta x20, x20), not (sign, x20).
    paper_on_perturbed_boundary : x1 + delta x2 - sign along (31) (zero: it stays on it).
    dsolve_residual : the dsolve solution substituted into (30) (zero).
    dsolve_initial : its value at t = 0: (sign, x20).
    """

    sign: int
    dsolve: tuple[sp.Eq, sp.Eq]
    paper: tuple[sp.Eq, sp.Eq]
    paper_residual: sp.Matrix
    paper_initial: tuple[sp.Expr, sp.Expr]
    paper_on_perturbed_boundary: sp.Expr
    dsolve_residual: sp.Matrix
    dsolve_initial: tuple[sp.Expr, sp.Expr]
    dsolve_paper_start: tuple[sp.Eq, sp.Eq]


def _residual(X1: sp.Expr, X2: sp.Expr, A: sp.Matrix) -> sp.Matrix:
    X = sp.Matrix([X1, X2])
    return sp.simplify(X.diff(M.t) - A * X)


@lru_cache(maxsize=2)
def sliding_solutions(sign: int = 1) -> SlidingSolutions:
    """Solve eq. (30) by sp.dsolve and test the paper's (31) by substitution.

    Also solves (30) from the paper's implied start ``(sign - delta x20, x20)`` (``dsolve_paper_start``),
    which reproduces (31).

    >>> s = sliding_solutions(1)
    >>> sp.simplify(s.dsolve[0].rhs - (1 + delta*x20*(1 - sp.exp(-M.t/delta))))
    0
    >>> s.paper_initial
    (-delta*x_20 + 1, x_20)
    """
    if sign not in (1, -1):
        raise ValueError("sign must be +1 or -1")
    A = perturbed_sliding("D12" if sign == 1 else "D23").matrix
    y1, y2 = sp.Function("x1"), sp.Function("x2")
    Y = sp.Matrix([y1(M.t), y2(M.t)])
    odes = [sp.Eq(lhs, rhs) for lhs, rhs in zip(Y.diff(M.t), A * Y)]

    def solve(x1_0):
        sol = sp.dsolve(odes, [y1(M.t), y2(M.t)], ics={y1(0): x1_0, y2(0): x20})
        sol = {s.lhs: sp.expand(sp.simplify(s.rhs)) for s in sol}
        return sp.Eq(y1(M.t), sol[y1(M.t)]), sp.Eq(y2(M.t), sol[y2(M.t)])

    ds = solve(sp.Integer(sign))
    grouped = sp.Add(
        sp.Integer(sign), sp.Mul(delta, x20, 1 - sp.exp(-M.t / delta), evaluate=False), evaluate=False
    )
    if sp.simplify(grouped - ds[0].rhs) != 0:  # pragma: no cover - would be a SymPy change
        raise AssertionError("grouped form of the sliding solution differs from dsolve's")
    ds = (sp.Eq(y1(M.t), grouped), ds[1])
    ds_paper = solve(sign - delta * x20)
    p1 = sign - delta * x20 * sp.exp(-M.t / delta)
    p2 = x20 * sp.exp(-M.t / delta)
    paper = (sp.Eq(y1(M.t), p1), sp.Eq(y2(M.t), p2))
    return SlidingSolutions(
        sign=sign,
        dsolve=ds,
        paper=paper,
        paper_residual=_residual(p1, p2, A),
        paper_initial=(sp.expand(p1.subs(M.t, 0)), p2.subs(M.t, 0)),
        paper_on_perturbed_boundary=sp.simplify(p1 + delta * p2 - sign),
        dsolve_residual=_residual(ds[0].rhs, ds[1].rhs, A),
        dsolve_initial=(ds[0].rhs.subs(M.t, 0), ds[1].rhs.subs(M.t, 0)),
        dsolve_paper_start=ds_paper,
    )
