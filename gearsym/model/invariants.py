"""The Liouville invariant of a model with saltation: det M = exp(int tr A dt) * prod det S_i.

For the tangent flow of a piecewise-linear model the determinant of the fundamental matrix
obeys Liouville's formula ``d/dt det Y = tr A_r(t) det Y`` inside region r, and jumps by
``det S`` at a crossing, with the saltation matrix (general formula)

    S = I + (F+ - F-) grad(h)^T / (grad(h) . F-),

F- and F+ the fields before and after the crossing evaluated at the crossing point.  This module
derives with SymPy, for any model, ``tr A_r`` per region and ``det S`` per boundary subset, and
evaluates the invariant along a recorded trajectory piece (its crossings).  For the paper's model
``tr A_r = -2 xi`` in every region and ``S = I``: ``det M = exp(-2 xi t)``; with damping only in
contact ``tr A = -2 xi`` in contact, 0 in the gap, and ``S`` is a shear with ``det S = 1``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import numpy as np
import sympy as sp

from .clearance import symbolic_model
from .convert import as_model
from .spec import Structure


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

    >>> a, b1, b2 = sp.symbols("a b1 b2")
    >>> X = sp.Matrix(sp.symbols("y1 y2"))
    >>> sp.simplify(saltation_formula(sp.Matrix([a, 0]), sp.Matrix([b1, b2]), X[0], X))
    Matrix([
    [b1/a, 0],
    [b2/a, 1]])
    """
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
def saltation_matrix(structure: Structure, subset: str) -> sp.Matrix:
    """S of a boundary subset from the general formula (:func:`saltation_formula`) on its boundary.

    The fields of the source and target regions are evaluated on the boundary, then the formula
    is applied and simplified (n = 1).  For n > 1 it is the element crossing's matrix of
    :func:`gearsym.symbolic.nd.crossings` (the other elements in their gaps; the jump, hence S,
    does not depend on their branches).

    >>> from gearsym.model import paper_model
    >>> saltation_matrix(paper_model().structure, "dD21")
    Matrix([
    [1, 0],
    [0, 1]])
    """
    if structure.n > 1:
        from ..symbolic.nd import crossings

        return next(c.S for c in crossings(structure) if c.name == subset)
    sm = symbolic_model(structure)
    ss = sm.subset(subset)
    bd = sm.boundary(ss.boundary)
    Fm = sm.region(ss.source).field.subs(sm.x[0], bd.value)
    Fp = sm.region(ss.target).field.subs(sm.x[0], bd.value)
    return sp.simplify(saltation_formula(Fm, Fp, bd.h, sm.STATE))


@dataclass(frozen=True)
class Liouville:
    """Derived pieces of the invariant: ``trace[r]`` = tr A_r (SymPy), ``det_s[code]`` = det S."""

    trace: tuple[sp.Expr, ...]
    det_s: dict[int, sp.Expr]
    trace_fn: tuple[Callable, ...]
    det_fn: dict[int, Callable]


@lru_cache(maxsize=32)
def liouville(structure: Structure) -> Liouville:
    """tr A_r per region and det S per subset code, derived and lambdified (args: t, x1 .. x2n, p).

    For n > 1, det S is taken by the matrix determinant lemma, ``det(I + u v^T) = 1 + v^T u``
    (S - I has rank one): ``det S = 1 + grad h . (F+ - F-) / (grad h . F-)``, exact, and no
    2n x 2n symbolic determinant.

    >>> from gearsym.model import gear_model
    >>> L = liouville(gear_model(damping="contact").structure)
    >>> L.trace, sorted(set(L.det_s.values()))
    ((-2*xi, 0, -2*xi), [1])
    """
    sm = symbolic_model(structure)
    args = (sm.t, *sm.x, *structure.symbols)
    if structure.n > 1:  # the n-D layer's (same definitions, computed per element crossing)
        from ..symbolic.nd import crossings, liouville_rates

        trace = liouville_rates(structure)[0]
        det_s = {c.code: c.det for c in crossings(structure)}
    else:
        trace = tuple(sp.simplify(r.jacobian.trace()) for r in sm.regions)
        det_s = {ss.code: sp.simplify(saltation_matrix(structure, ss.name).det()) for ss in sm.subsets}
    tfn = tuple(sp.lambdify(args, tr, modules="math") for tr in trace)
    dfn = {c: sp.lambdify(args, d, modules="math") for c, d in det_s.items()}
    return Liouville(trace, det_s, tfn, dfn)


def expected_log_det(params, x0, t0: float, duration: float, crossings: np.ndarray) -> float:
    """log det Y(t0 + duration) of the tangent flow from t0 along a trajectory with these crossings.

    ``crossings`` rows (t, u, u', code) in time order inside the interval (as the engine records
    them; for n > 1 rows (t, x_1 .. x_2n, code), code = 4 e + offset); ``x0`` the state at t0.
    For n > 1 the region at t0 is found from the element deflections ``l_e . q`` (an element
    exactly on a face takes the branch its first crossing leaves, else its gap) and each crossing
    changes its element's branch.  tr A_r is integrated exactly when it does not depend on t
    (the whole model class here), else by 64-point Gauss-Legendre per piece.  When tr A is the
    same constant in every region and every det S = 1 (the paper's model) the result is
    ``tr A * duration`` with no crossing needed.

    >>> from gearsym import GearParams
    >>> expected_log_det(GearParams(), (0.0, 0.0), 0.0, 2.0, np.zeros((0, 4)))
    -0.096
    """
    model = as_model(params)
    L = liouville(model.structure)
    zeros = (0.0,) * (2 * model.structure.n)
    if len(set(L.trace)) == 1 and not L.trace[0].free_symbols - set(model.structure.symbols) \
            and all(d == 1 for d in L.det_s.values()):
        return float(L.trace_fn[0](t0, *zeros, *model.values)) * duration
    if model.structure.n > 1:
        return _expected_log_det_nd(model, L, x0, t0, duration, np.asarray(crossings, dtype=float))
    t1 = t0 + duration
    sm = symbolic_model(model.structure)
    from ..codegen import compiled

    bvals = compiled(model).bounds(model)
    u0 = float(x0[0])
    r = int(np.searchsorted(-bvals, -u0, side="right"))
    if any(u0 == b for b in bvals):  # on a boundary: the first crossing's source tells the region
        if len(crossings):
            r = [reg.name for reg in sm.regions].index(sm.subset_by_code(int(crossings[0, 3])).source)
    p = model.values
    total = 0.0
    t = t0
    pieces = [(float(c[0]), int(c[3]), float(c[1]), float(c[2])) for c in crossings] + [(t1, -1, 0.0, 0.0)]
    names = [reg.name for reg in sm.regions]
    for tc, code, uc, vc in pieces:
        total += _integral(L.trace[r], L.trace_fn[r], sm, t, tc, p)
        if code < 0:
            break
        total += math.log(abs(L.det_fn[code](tc, uc, vc, *p)))
        r = names.index(sm.subset_by_code(code).target)
        t = tc
    return total


#: n > 1: the branch an element takes by a crossing of code offset 0 .. 3 (0 '+', 1 '0', 2 '-').
_NEW_BRANCH = (1, 0, 2, 1)
_OLD_BRANCH = (0, 1, 1, 2)


def _expected_log_det_nd(model, L: Liouville, x0, t0: float, duration: float, crossings) -> float:
    """expected_log_det for n > 1: regions r = sum_e b_e 3^(E-1-e) tracked through the codes."""
    from ..codegen import compiled

    sm = symbolic_model(model.structure)
    n = model.structure.n
    dirs, gaps = compiled(model).geometry(model)
    E = len(dirs)
    delta = dirs @ np.asarray(x0, dtype=float)[:n]
    branch = []
    for e in range(E):
        bp, bm = gaps[e]
        b = 0 if delta[e] > bp else (2 if delta[e] < -bm else 1)
        if delta[e] in (bp, -bm):  # on a face: the branch its first crossing leaves
            first = [int(c[-1]) % 4 for c in crossings if int(c[-1]) // 4 == e]
            b = _OLD_BRANCH[first[0]] if first else 1
        branch.append(b)
    p = model.values
    total, t = 0.0, t0
    rows = [(float(c[0]), int(c[-1]), tuple(float(v) for v in c[1:-1])) for c in crossings]
    for tc, code, xc in rows + [(t0 + duration, -1, ())]:
        r = sum(b * 3 ** (E - 1 - e) for e, b in enumerate(branch))
        total += _integral(L.trace[r], L.trace_fn[r], sm, t, tc, p)
        if code < 0:
            break
        total += math.log(abs(L.det_fn[code](tc, *xc, *p)))
        branch[code // 4] = _NEW_BRANCH[code % 4]
        t = tc
    return total


def _integral(expr: sp.Expr, fn: Callable, sm, a: float, b: float, p) -> float:
    if b <= a:
        return 0.0
    zeros = (0.0,) * len(sm.x)
    if not expr.has(sm.t) and not any(expr.has(x) for x in sm.x):
        return float(fn(a, *zeros, *p)) * (b - a)
    xg, wg = np.polynomial.legendre.leggauss(64)
    ts = 0.5 * (b - a) * xg + 0.5 * (a + b)
    return float(0.5 * (b - a) * sum(w * fn(tt, *zeros, *p) for tt, w in zip(ts, wg)))
