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
from typing import TYPE_CHECKING, Callable

import numpy as np

from ..labels import COL_CODE, COL_T, COL_X, code_element
from .convert import as_model
from .spec import Structure

if TYPE_CHECKING:
    import sympy as sp


def symbolic_model(structure):
    """:func:`gearsym.model.clearance.symbolic_model` (imported on use: it needs SymPy)."""
    from .clearance import symbolic_model as derive

    return derive(structure)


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
    import sympy as sp

    sm = symbolic_model(structure)
    ss = sm.subset(subset)
    bd = sm.boundary(ss.boundary)
    Fm = sm.region(ss.source).field.subs(sm.x[0], bd.value)
    Fp = sm.region(ss.target).field.subs(sm.x[0], bd.value)
    return sp.simplify(saltation_formula(Fm, Fp, bd.h, sm.STATE))


@dataclass(frozen=True)
class Liouville:
    """Derived pieces of the invariant: ``trace[r]`` = tr A_r (SymPy), ``det_s[code]`` = det S.

    ``uniform``: tr A is one constant (of the parameters) in every region and every det S = 1,
    so log det = tr A * duration; ``constant[r]``: tr A_r depends on neither t nor the state.
    """

    trace: tuple[sp.Expr, ...]
    det_s: dict[int, sp.Expr]
    trace_fn: tuple[Callable, ...]
    det_fn: dict[int, Callable]
    uniform: bool = False
    constant: tuple[bool, ...] = ()


class _StoredLiouville(Liouville):
    """A :class:`Liouville` from a store entry: functions and flags as data; ``trace`` and
    ``det_s`` (SymPy expressions) derived on first access."""

    def __getattr__(self, name: str):
        d = object.__getattribute__(self, "__dict__")
        if name in ("trace", "det_s") and "_structure" in d:
            real = _derive_liouville(d["_structure"])
            object.__setattr__(self, "trace", real.trace)
            object.__setattr__(self, "det_s", real.det_s)
            return d[name]
        raise AttributeError(name)


def liouville_payload(L: Liouville, structure: Structure, values: tuple[float, ...]) -> dict | None:
    """The part of a store entry (:mod:`gearsym.model.stored`) that restores ``L`` without SymPy;
    None when a restored function would not give the same bits at ``values``."""
    from .stored import generated_source, same_function

    args = (0.3, *(0.1 * (k + 1) for k in range(2 * structure.n)), *values)
    trace = [generated_source(f) for f in L.trace_fn]
    det = {str(c): generated_source(f) for c, f in L.det_fn.items()}
    if not all(same_function(f, r, args) for f, r in zip(L.trace_fn, trace)):
        return None
    if not all(same_function(L.det_fn[int(c)], r, args) for c, r in det.items()):
        return None
    return {"trace_fn": trace, "det_fn": det, "uniform": L.uniform, "constant": list(L.constant)}


def _restore_liouville(structure: Structure, data: dict) -> Liouville:
    from .stored import function_from_source

    L = object.__new__(_StoredLiouville)
    object.__setattr__(L, "trace_fn", tuple(function_from_source(r, "trace") for r in data["trace_fn"]))
    object.__setattr__(L, "det_fn", {int(c): function_from_source(r, "det S") for c, r in data["det_fn"].items()})
    object.__setattr__(L, "uniform", bool(data["uniform"]))
    object.__setattr__(L, "constant", tuple(bool(c) for c in data["constant"]))
    L.__dict__["_structure"] = structure
    return L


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
    stored = structure.__dict__.get("_stored")
    if stored is not None:
        return _restore_liouville(structure, stored["liouville"])
    return _derive_liouville(structure)


def _derive_liouville(structure: Structure) -> Liouville:
    import sympy as sp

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
    uniform = (len(set(trace)) == 1 and not trace[0].free_symbols - set(structure.symbols)
               and all(d == 1 for d in det_s.values()))
    constant = tuple(not tr.has(sm.t) and not any(tr.has(x) for x in sm.x) for tr in trace)
    return Liouville(trace, det_s, tfn, dfn, uniform, constant)


def _region_index_nd(sm, labels) -> int:
    """Index in ``sm.regions`` (products of ``+``, ``0``, ``-`` in element order) of a label tuple."""
    k = 0
    for lab in labels:
        k = 3 * k + "+0-".index(lab)
    return k


def _log_det_nd(model, L, sm, x0, t0: float, t1: float, crossings: np.ndarray) -> float:
    """:func:`expected_log_det` for n coordinates: the engine's crossing rows (code = 4 e + offset);
    every crossing changes one element's branch (the region follows), det S at the crossing state."""
    from ..codegen import compiled

    s = model.structure
    n = s.n
    L_dir, gaps = compiled(model).geometry(model)
    q0 = np.asarray(x0, dtype=float)[:n]
    labels = []
    for e in range(len(s.element_names)):
        dl = float(L_dir[e] @ q0)
        labels.append("+" if dl > gaps[e, 0] else ("-" if dl < -gaps[e, 1] else "0"))
    if len(crossings):  # a start on a boundary: the first crossing's source tells the branch
        c0 = int(crossings[0, COL_CODE])
        labels[code_element(c0)] = sm.subset_by_code(c0).source
    p = model.values
    total, t = 0.0, t0
    for row in list(crossings) + [None]:
        tc = t1 if row is None else float(row[COL_T])
        r = _region_index_nd(sm, labels)
        total += _integral(L.constant[r], L.trace_fn[r], 2 * model.structure.n, t, tc, p)
        if row is None:
            break
        code = int(row[COL_CODE])
        total += math.log(abs(L.det_fn[code](tc, *row[COL_X:COL_X + 2 * n], *p)))
        labels[code_element(code)] = sm.subset_by_code(code).target
        t = tc
    return total


def expected_log_det(params, x0, t0: float, duration: float, crossings: np.ndarray) -> float:
    """log det Y(t0 + duration) of the tangent flow from t0 along a trajectory with these crossings.

    ``crossings`` the engine's crossing rows (t, element, side, direction, code, x) in time order
    inside the interval (:mod:`gearsym.labels` columns); ``x0`` the state at t0.
    For n > 1 the region at t0 is found from the element deflections ``l_e . q`` (an element
    exactly on a face takes the branch its first crossing leaves, else its gap) and each crossing
    changes its element's branch.  tr A_r is integrated exactly when it does not depend on t
    (the whole model class here), else by 64-point Gauss-Legendre per piece.  When tr A is the
    same constant in every region and every det S = 1 (the paper's model) the result is
    ``tr A * duration`` with no crossing needed.  For an n-coordinate model the region is
    tracked element by element.

    >>> from gearsym import GearParams
    >>> expected_log_det(GearParams(), (0.0, 0.0), 0.0, 2.0, np.zeros((0, 4)))
    -0.096
    """
    model = as_model(params)
    L = liouville(model.structure)
    if L.uniform:
        return float(L.trace_fn[0](t0, *_zeros(model), *model.values)) * duration
    t1 = t0 + duration
    from ..codegen import compiled

    sm = compiled(model).symbolic  # the tables of names (from the store: no SymPy)
    if model.structure.n > 1:
        return _log_det_nd(model, L, sm, x0, t0, t1, np.asarray(crossings))
    bvals = compiled(model).bounds(model)
    u0 = float(x0[0])
    r = int(np.searchsorted(-bvals, -u0, side="right"))
    if any(u0 == b for b in bvals):  # on a boundary: the first crossing's source tells the region
        if len(crossings):
            r = [reg.name for reg in sm.regions].index(sm.subset_by_code(int(crossings[0, COL_CODE])).source)
    p = model.values
    total = 0.0
    t = t0
    pieces = [(float(c[COL_T]), int(c[COL_CODE]), float(c[COL_X]), float(c[COL_X + 1])) for c in crossings]
    pieces.append((t1, -1, 0.0, 0.0))
    names = [reg.name for reg in sm.regions]
    for tc, code, uc, vc in pieces:
        total += _integral(L.constant[r], L.trace_fn[r], 2 * model.structure.n, t, tc, p)
        if code < 0:
            break
        total += math.log(abs(L.det_fn[code](tc, uc, vc, *p)))
        r = names.index(sm.subset_by_code(code).target)
        t = tc
    return total


def _zeros(model) -> tuple[float, ...]:
    """A zero state (2n values) for the state arguments of a lambdified trace."""
    return (0.0,) * (2 * model.structure.n)


def _integral(constant: bool, fn: Callable, d: int, a: float, b: float, p) -> float:
    """int_a^b tr A_r dt (``fn`` of t, the 2n = ``d`` state values and p): exact when the trace is
    ``constant`` (free of t and the state), else 64-point Gauss-Legendre."""
    if b <= a:
        return 0.0
    z = (0.0,) * d
    if constant:
        return float(fn(a, *z, *p)) * (b - a)
    xg, wg = np.polynomial.legendre.leggauss(64)
    ts = 0.5 * (b - a) * xg + 0.5 * (a + b)
    return float(0.5 * (b - a) * sum(w * fn(tt, *z, *p) for tt, w in zip(ts, wg)))
