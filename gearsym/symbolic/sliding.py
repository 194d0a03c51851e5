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

Every function takes a ``model`` (None: the paper's) and works on its boundaries ``x1 = u_b``
(for an asymmetric gap ``u_b = -backlash_back`` at the back side), with the gap region's field as
input and the contact region's as output.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from . import paper as M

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


def _sides(boundary: str, model=None):
    """(SymbolicModel, boundary, input field (gap side), output field (contact side), u_b)."""
    from .saltation import gap_and_contact

    sm = M.resolve(model)
    B = sm.boundary(boundary)
    gap, contact = gap_and_contact(boundary, sm)
    ub = sp.solve(B.h, sm.x[0])[0]
    return sm, B, sm.region(gap).field, sm.region(contact).field, ub


def unperturbed_sliding(boundary: str = "D12", model=None) -> UnperturbedSliding:
    """Eq. (26)-(27) for n = (1, 0): the denominator is identically 0 (even off the boundary).

    Input field: the gap region's (paper: D2's), output: the contact region's (D1's for D12,
    D3's for D23).  ``value_at_x2_zero`` is ``nan`` (0/0), ``value_for_x2_nonzero`` is ``zoo``
    (complex infinity, x2/0), for every model of the class (both first components are x2).

    >>> u = unperturbed_sliding("D12")
    >>> u.denominator, u.value_at_x2_zero, u.value_for_x2_nonzero
    (0, nan, zoo)
    """
    return _unperturbed_sliding(boundary, M.resolve(model).structure)


@lru_cache(maxsize=16)
def _unperturbed_sliding(boundary: str, structure) -> UnperturbedSliding:
    sm, B, Fa, Fb, ub = _sides(boundary, structure)
    n = sp.Matrix([B.h]).jacobian(sm.STATE).T
    num, den = filippov_lambda(n, Fa, Fb)
    num_b, den_b = num.subs(sm.x[0], ub), den.subs(sm.x[0], ub)
    at_zero = sp.Mul(num_b.subs(sm.x[1], 0), sp.Pow(den_b, -1, evaluate=True))
    nonzero = sp.Mul(num_b.subs(sm.x[1], 1), sp.Pow(den_b, -1, evaluate=True))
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


def perturbed_sliding(boundary: str = "D12", model=None) -> PerturbedSliding:
    """Derive lambda(delta) and the sliding field F0 on x1 + delta x2 = u_b (eqs. (28)-(30)).

    ``u_b`` is the boundary's value (paper: +-1; ``sign`` holds it).  F0 does not depend on the
    fields: ``n^T F0 = 0`` with ``F0_1 = x2`` forces ``F0 = (x2, -x2/delta)`` for every model.

    >>> p = perturbed_sliding("D12")
    >>> p.F0.T
    Matrix([[x2, -x2/delta]])
    """
    return _perturbed_sliding(boundary, M.resolve(model).structure)


@lru_cache(maxsize=16)
def _perturbed_sliding(boundary: str, structure) -> PerturbedSliding:
    sm, B, Fa, Fb, ub = _sides(boundary, structure)
    x1, x2 = sm.x
    sign = int(ub) if ub.is_Integer else ub
    n = sp.Matrix([1, delta])
    on_b = {x1: sign - delta * x2}
    nFa = sp.expand((n.T * Fa)[0, 0])
    nFb = sp.expand((n.T * Fb)[0, 0])
    num, den = filippov_lambda(n, Fa, Fb)
    lam_d = sp.simplify((num / den).subs(on_b))
    F0c = sp.simplify(filippov_field(lam_d, Fa, Fb).subs(on_b))
    y = sp.Symbol("y")
    F0_2 = sp.solve(sp.Eq((n.T * sp.Matrix([x2, y]))[0, 0], 0), y)[0]
    F0 = sp.Matrix([x2, F0_2])
    A = F0.jacobian(sm.STATE)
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


def sliding_boundary(sign: int = 1, model=None) -> str:
    """The boundary of ``sign``: +1 the top one (paper D12, u = 1), -1 the bottom one (D23).

    >>> sliding_boundary(-1)
    'D23'
    """
    if sign not in (1, -1):
        raise ValueError("sign must be +1 or -1")
    bs = M.resolve(model).boundaries
    return (bs[0] if sign == 1 else bs[-1]).name


def sliding_solutions(sign: int = 1, model=None) -> SlidingSolutions:
    """Solve eq. (30) by sp.dsolve and test the paper's (31) by substitution.

    ``sign`` picks the boundary (:func:`sliding_boundary`); its value u_b (paper: +-1,
    ``-backlash_back`` for the back side of an asymmetric gap) is the start ``x1(0) = u_b`` and
    the result's ``sign``.  Also solves (30) from the paper's implied start
    ``(u_b - delta x20, x20)`` (``dsolve_paper_start``), which reproduces (31).

    >>> s = sliding_solutions(1)
    >>> sp.simplify(s.dsolve[0].rhs - (1 + delta*x20*(1 - sp.exp(-M.t/delta))))
    0
    >>> s.paper_initial
    (-delta*x_20 + 1, x_20)
    """
    return _sliding_solutions(sliding_boundary(sign, model), M.resolve(model).structure)


@lru_cache(maxsize=16)
def _sliding_solutions(boundary: str, structure) -> SlidingSolutions:
    p = perturbed_sliding(boundary, structure)
    A = p.matrix
    ub = p.sign
    t = M.t
    y1, y2 = sp.Function("x1"), sp.Function("x2")
    Y = sp.Matrix([y1(t), y2(t)])
    odes = [sp.Eq(lhs, rhs) for lhs, rhs in zip(Y.diff(t), A * Y)]

    def solve(x1_0):
        sol = sp.dsolve(odes, [y1(t), y2(t)], ics={y1(0): x1_0, y2(0): x20})
        sol = {s.lhs: sp.expand(sp.simplify(s.rhs)) for s in sol}
        return sp.Eq(y1(t), sol[y1(t)]), sp.Eq(y2(t), sol[y2(t)])

    ds = solve(sp.sympify(ub))
    grouped = sp.Add(
        sp.sympify(ub), sp.Mul(delta, x20, 1 - sp.exp(-t / delta), evaluate=False), evaluate=False
    )
    if sp.simplify(grouped - ds[0].rhs) != 0:  # pragma: no cover - would be a SymPy change
        raise AssertionError("grouped form of the sliding solution differs from dsolve's")
    ds = (sp.Eq(y1(t), grouped), ds[1])
    ds_paper = solve(ub - delta * x20)
    p1 = ub - delta * x20 * sp.exp(-t / delta)
    p2 = x20 * sp.exp(-t / delta)
    paper = (sp.Eq(y1(t), p1), sp.Eq(y2(t), p2))
    return SlidingSolutions(
        sign=ub,
        dsolve=ds,
        paper=paper,
        paper_residual=_residual(p1, p2, A),
        paper_initial=(sp.expand(p1.subs(t, 0)), p2.subs(t, 0)),
        paper_on_perturbed_boundary=sp.simplify(p1 + delta * p2 - ub),
        dsolve_residual=_residual(ds[0].rhs, ds[1].rhs, A),
        dsolve_initial=(ds[0].rhs.subs(t, 0), ds[1].rhs.subs(t, 0)),
        dsolve_paper_start=ds_paper,
    )
