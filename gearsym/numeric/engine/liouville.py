"""The Liouville invariant along a recorded trajectory: log det Y of the tangent flow from the
crossings the engine recorded, with tr A_r and det S from :mod:`gearsym.symbolic.liouville`
(``det M = exp(int tr A dt) * prod det S_i``).  An independent check of the tangent propagation
(orbits' multipliers, Lyapunov sums): it shares the derivation, not the numerics.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from ...codegen import compiled
from ...labels import COL_CODE, COL_T, COL_X, code_element
from ...model.convert import as_model
from ...symbolic.liouville import liouville


def _region_index_nd(sm, labels) -> int:
    """Index in ``sm.regions`` (products of ``+``, ``0``, ``-`` in element order) of a label tuple."""
    k = 0
    for lab in labels:
        k = 3 * k + "+0-".index(lab)
    return k


def _log_det_nd(model, L, sm, x0, t0: float, t1: float, crossings: np.ndarray) -> float:
    """:func:`expected_log_det` for n coordinates: the engine's crossing rows (code = 4 e + offset);
    every crossing changes one element's branch (the region follows), det S at the crossing state."""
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
