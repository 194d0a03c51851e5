"""The saltation matrix of a crossing, general formula: S = I + (f+ - f-) grad(h)^T / (grad(h) . f-).

One implementation for every layer: the paper's eq. (16) (:mod:`gearsym.symbolic.saltation`), the
one-coordinate boundary subsets (:func:`boundary_saltation`), the element crossings of an
n-coordinate model (:mod:`gearsym.symbolic.nd`) and the Liouville invariant
(:mod:`gearsym.symbolic.liouville`).
"""

from __future__ import annotations

from functools import lru_cache
from typing import TYPE_CHECKING

from ..model.spec import Structure

if TYPE_CHECKING:
    import sympy as sp


def saltation_formula(
    f_minus: sp.Matrix,
    f_plus: sp.Matrix,
    h: sp.Expr,
    state: sp.Matrix | tuple[sp.Symbol, ...],
    time: sp.Symbol | None = None,
) -> sp.Matrix:
    """The general saltation matrix S = I + (f+ - f-) grad h / (grad h . f- + dh/dt), any dimension.

    ``f_minus``/``f_plus`` are the fields (columns) before and after the crossing of ``h = 0``,
    ``state`` the state symbols; ``time`` (if given and ``h`` depends on it) adds ``dh/dt`` to the
    denominator, for a moving boundary.  Not simplified.  A ValueError when ``grad h . f-`` is
    identically zero (no transversal crossing).

    >>> import sympy as sp
    >>> a, b1, b2 = sp.symbols("a b1 b2")
    >>> X = sp.Matrix(sp.symbols("y1 y2"))
    >>> sp.simplify(saltation_formula(sp.Matrix([a, 0]), sp.Matrix([b1, b2]), X[0], X))
    Matrix([
    [b1/a, 0],
    [b2/a, 1]])
    """
    import sympy as sp

    X = sp.Matrix(state)
    fm, fp = sp.Matrix(f_minus), sp.Matrix(f_plus)
    n = X.shape[0]
    if fm.shape != (n, 1) or fp.shape != (n, 1):
        raise ValueError(f"fields must be {n}x1 column vectors, got {fm.shape} and {fp.shape}")
    grad = sp.Matrix([h]).jacobian(X)
    denom = (grad * fm)[0, 0]
    if time is not None:
        denom += sp.diff(h, time)
    if denom == 0:
        raise ValueError("grad(h) . f- is identically zero: the crossing is not transversal")
    return sp.eye(n) + (fp - fm) * grad / denom


@lru_cache(maxsize=64)
def boundary_saltation(structure: Structure, subset: str) -> sp.Matrix:
    """S of a boundary subset of a one-coordinate model: :func:`saltation_formula` with the fields
    of its source and target regions evaluated on its boundary, simplified.  (An element crossing
    of an n-coordinate model: :func:`gearsym.symbolic.nd.crossings`.)

    >>> from gearsym.model import gear_model
    >>> boundary_saltation(gear_model(damping="contact").structure, "dD21").tolist()
    [[1, 0], [-2*xi, 1]]
    """
    import sympy as sp

    from .regions import symbolic_model

    if structure.n > 1:
        raise ValueError(f"model {structure.name!r} has {structure.n} coordinates: its crossings' "
                         "saltation matrices are gearsym.symbolic.nd.crossings")
    sm = symbolic_model(structure)
    ss = sm.subset(subset)
    bd = sm.boundary(ss.boundary)
    Fm = sm.region(ss.source).field.subs(sm.x[0], bd.value)
    Fp = sm.region(ss.target).field.subs(sm.x[0], bd.value)
    return sp.simplify(saltation_formula(Fm, Fp, bd.h, sm.STATE))
