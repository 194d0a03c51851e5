"""Period-by-period impact classification of a trajectory: single-sided, double-sided, none.

Period k of the recorded part is ``[t_start + k T, t_start + (k + 1) T)``.  It is *double-sided*
when a crossing of ``u = -1`` (subset dD23 or dD32, codes 2 and 3) falls in it, *single-sided*
when it has crossings of ``u = +1`` only (dD12, dD21: codes 0 and 1), and *without impact* when it
has none.  A *switch* is a change between single- and double-sided in the sequence of periods
with impacts (periods without impact are skipped).  This is the count behind the paper's
"single- and double-sided impacts occur alternately" (Sec. 6; REPORT claim C26), printed by
``gearsym simulate``.
"""

from __future__ import annotations

import numpy as np

from ..labels import COL_ELEMENT, COL_SIDE, COL_T, COL_X, SIDES, SIDE_BACK

#: The ``side`` column's value of an element's back side (for the paper u = -1: dD23, dD32).
BACK_SIDE = SIDES.index(SIDE_BACK)


def _rows(crossings) -> np.ndarray:
    rows = np.asarray(crossings, dtype=float)
    return rows.reshape(-1, rows.shape[-1]) if rows.size else np.zeros((0, COL_X))


def impact_alternation(crossings, t_start: float, period: float, n: int) -> dict:
    """Classify ``n`` periods from ``t_start`` by the crossing rows (the engine contract's
    ``(t, element, side, direction, code, x)``, :mod:`gearsym.labels`) that fall in them.

    Returns ``{"periods": n, "single_periods", "double_periods", "no_impact_periods", "switches"}``.

    >>> cr = [(0.5, 0, 0, 1, 1), (0.7, 0, 0, 0, 0), (1.2, 0, 1, 1, 2), (2.5, 0, 0, 1, 1)]
    >>> d = impact_alternation(cr, 0.0, 1.0, 4)
    >>> d["single_periods"], d["double_periods"], d["no_impact_periods"], d["switches"]
    (2, 1, 1, 2)
    """
    rows = _rows(crossings)
    return _classify(rows[:, COL_T], rows[:, COL_SIDE] == BACK_SIDE, t_start, period, n)


def element_impact_alternation(crossings, names, t_start: float, period: float, n: int) -> dict:
    """:func:`impact_alternation` for every clearance element: element e's periods are
    classified by its own crossings (the ``element`` column).  Returns ``{name: {...}}`` in
    element order.

    >>> cr = [(0.5, 0, 0, 1, 1), (1.2, 0, 1, 1, 2), (1.5, 1, 1, 0, 7)]
    >>> d = element_impact_alternation(cr, ["mesh", "bearing"], 0.0, 1.0, 2)
    >>> d["mesh"]["single_periods"], d["mesh"]["double_periods"], d["bearing"]["back_only_periods"]
    (1, 1, 1)
    """
    rows = _rows(crossings)
    elem, back = rows[:, COL_ELEMENT].astype(int), rows[:, COL_SIDE] == BACK_SIDE
    return {name: _classify(rows[elem == e, COL_T], back[elem == e], t_start, period, n)
            for e, name in enumerate(names)}


def trajectory_impacts(tr, transient: int) -> dict:
    """The impacts of a :class:`~gearsym.numeric.engine.flow.Trajectory` period by period over its
    recorded periods (``gearsym simulate --json`` key ``"impacts"``).

    The recorded part starts at ``t = theta / omega + transient T``; the crossings are classified
    by the sides of the model's own elements: a model of one element (the paper's form) gives
    :func:`impact_alternation`, a model of several elements :func:`element_impact_alternation`
    (per element; also for one element of an n-coordinate model, whose ``--json`` schema is per
    element).
    """
    T = tr.params.period
    t_rec = tr.theta / tr.params.omega + transient * T
    names = list(tr.element_classes or tr.elements or {})
    if len(names) > 1 or tr.elements is not None:
        return element_impact_alternation(tr.crossings, names, t_rec, T, len(tr.poincare))
    return impact_alternation(tr.crossings, t_rec, T, len(tr.poincare))


def _classify(times, back, t_start: float, period: float, n: int) -> dict:
    """Period kinds from crossing times and whether each is at the element's back side.

    Besides the counts of :func:`impact_alternation`, ``back_only_periods``: periods whose
    crossings are all at the back-side boundary (an element that touches only its back side,
    e.g. a bearing pressed to one side of its clearance; counted among ``double_periods``).
    """
    t = np.asarray(times, dtype=float).reshape(-1)
    back = np.asarray(back, dtype=bool).reshape(-1)
    k = np.floor((t - t_start) / period).astype(int)
    inside = (k >= 0) & (k < n)
    imp = np.zeros(n, dtype=bool)
    dbl = np.zeros(n, dtype=bool)
    front = np.zeros(n, dtype=bool)
    imp[k[inside]] = True
    dbl[k[inside & back]] = True
    front[k[inside & ~back]] = True
    kinds = np.where(dbl, 2, np.where(imp, 1, 0))
    seq = kinds[kinds > 0]
    switches = int(np.sum(seq[1:] != seq[:-1])) if seq.size > 1 else 0
    return {"periods": int(n), "single_periods": int((kinds == 1).sum()), "double_periods": int(dbl.sum()),
            "no_impact_periods": int((kinds == 0).sum()), "switches": switches,
            "back_only_periods": int((dbl & ~front).sum())}
