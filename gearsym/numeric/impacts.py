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

#: Subset codes of the crossings of u = -1 (dD23, dD32).
BACK_SIDE_CODES = (2, 3)


def impact_alternation(crossings, t_start: float, period: float, n: int) -> dict:
    """Classify ``n`` periods from ``t_start`` by the crossings ``(t, u, u', code)`` that fall in them.

    Returns ``{"periods": n, "single_periods", "double_periods", "no_impact_periods", "switches"}``.

    >>> cr = [(0.5, 1, -1, 1), (0.7, 1, 1, 0), (1.2, -1, -1, 2), (2.5, 1, -1, 1)]
    >>> d = impact_alternation(cr, 0.0, 1.0, 4)
    >>> d["single_periods"], d["double_periods"], d["no_impact_periods"], d["switches"]
    (2, 1, 1, 2)
    """
    cr = np.asarray(crossings, dtype=float).reshape(-1, 4)
    k = np.floor((cr[:, 0] - t_start) / period).astype(int)
    dbl = np.zeros(n, dtype=bool)
    imp = np.zeros(n, dtype=bool)
    for kk, code in zip(k, cr[:, 3].astype(int)):
        if 0 <= kk < n:
            imp[kk] = True
            if code in BACK_SIDE_CODES:
                dbl[kk] = True
    kinds = np.where(dbl, 2, np.where(imp, 1, 0))
    seq = kinds[kinds > 0]
    switches = int(np.sum(seq[1:] != seq[:-1])) if seq.size > 1 else 0
    return {"periods": int(n), "single_periods": int((kinds == 1).sum()), "double_periods": int(dbl.sum()),
            "no_impact_periods": int((kinds == 0).sum()), "switches": switches}
